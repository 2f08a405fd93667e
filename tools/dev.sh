#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
#
# The README's two commands. On a fresh Debian 12 machine, as root (or with sudo), each one
# installs the packages it needs, builds, and then
#   run   - builds the preview client (web/, npm with its lockfile) with the rest,
#           synthesizes a walk with the shipped model (build/run/walk.bvh), then runs primd
#           in the foreground with it: WebSocket ws://localhost:8081/v1/stream, HTTP
#           http://localhost:8080/ (healthz, metrics, the model, the preview client); extra
#           arguments go to primd (bash tools/dev.sh run --bind 0.0.0.0)
#   test  - builds with gcc -Dwerror=true and runs every suite, then builds with clang and
#           AddressSanitizer + UndefinedBehaviorSanitizer and runs the unit and fuzz suites.
# Build folders: build/ (gcc) and build-asan/ (clang), both inside the checkout.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"

packages=(
  build-essential pkg-config meson ninja-build python3
  python3-jsonschema python3-websockets
  clang libclang-rt-14-dev
  libjansson-dev libsvm-dev liblapacke-dev liblapack-dev libblas-dev
  libmicrohttpd-dev libwebsockets-dev
  systemd
  blender
  python3-numpy  # Blender's glTF importer imports it; Debian's blender does not pull it in
  chromium
  godot3-server  # runs the Godot client (clients/godot) headless in its test
  locales        # de_DE, made with localedef by the locale test (a comma decimal point)
)

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

install_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  # Node.js builds the preview client (web/) and runs the e2e and interoperability tests;
  # any nodejs already installed (e.g. from NodeSource, which bundles npm) is kept.
  if ! command -v node >/dev/null 2>&1; then missing+=(nodejs); fi
  if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi
  if [ ${#missing[@]} -gt 0 ]; then
    echo "dev.sh: installing ${missing[*]}" >&2
    as_root apt-get update
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
  fi
  # JavaScript packages, exactly as the lockfiles pin them (again whenever a lockfile is
  # newer than what was installed from it).
  local lock dir
  for lock in web/package-lock.json tests/e2e/package-lock.json tests/interop/package-lock.json; do
    dir=$(dirname "$lock")
    if [ ! -f "$dir/node_modules/.package-lock.json" ] || [ "$lock" -nt "$dir/node_modules/.package-lock.json" ]; then
      npm ci --prefix "$dir" --no-audit --no-fund
    fi
  done
}

# setup DIR [meson options...]: configure DIR, or reconfigure it if it exists.
setup() {
  local dir=$1; shift
  if [ -f "$dir/build.ninja" ]; then
    meson setup --reconfigure "$dir" "$@" >/dev/null
  else
    meson setup "$dir" "$@" >/dev/null
  fi
}

cmd_run() {
  install_packages
  setup build -Dwerror=true
  ninja -C build
  mkdir -p build/run
  ./build/tools/prim synth --model models/default.json --distance 3 --out build/run/walk.bvh \
    --metrics build/run/walk.json
  echo "dev.sh: wrote build/run/walk.bvh and walk.json; starting primd (Ctrl-C stops it)" >&2
  exec ./build/daemon/primd --model models/default.json "$@"
}

cmd_test() {
  install_packages
  setup build -Dwerror=true
  ninja -C build
  meson test -C build --print-errorlogs
  CC=clang setup build-asan -Db_sanitize=address,undefined -Db_lundef=false
  ninja -C build-asan
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    meson test -C build-asan --suite unit --suite fuzz --print-errorlogs
}

case "${1:-}" in
  run) shift; cmd_run "$@" ;;
  test) cmd_test ;;
  *) echo "usage: bash tools/dev.sh run|test" >&2; exit 2 ;;
esac
