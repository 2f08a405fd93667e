#!/bin/sh
# SPDX-License-Identifier: MIT
#
# libprim as a second program gets it: `meson install` into a temporary root, then a program
# of its own (outside-program.c) compiled and linked with nothing but `pkg-config prim` on the
# installed files, run against the installed libprim.so. The shared library exports prim.h's
# functions and nothing else.
# Usage: install-libprim.sh BUILD_DIR SOURCE_ROOT OUT_DIR
set -eu
build=$1
root=$2
out=$(cd "$3" && pwd)
dest="$out/install-root"
rm -rf "$dest"
DESTDIR="$dest" meson install -C "$build" --no-rebuild --quiet >"$out/install.log" 2>&1 || {
  cat "$out/install.log" >&2
  echo "FAIL: meson install" >&2
  exit 1
}

pc=$(find "$dest" -name prim.pc | head -n 1)
[ -n "$pc" ] || { echo "FAIL: no prim.pc installed" >&2; exit 1; }
export PKG_CONFIG_PATH="$(dirname "$pc")" PKG_CONFIG_SYSROOT_DIR="$dest"
version=$(pkg-config --modversion prim)
cc -std=c17 -Wall -Werror "$root/tests/integration/outside-program.c" -o "$out/outside-program" \
  $(pkg-config --cflags --libs prim) -lm

lib=$(find "$dest" -name 'libprim.so.*.*.*' | head -n 1)
[ -n "$lib" ] || { echo "FAIL: no libprim.so installed" >&2; exit 1; }
others=$(nm -D --defined-only "$lib" | awk '{print $3}' | grep -v '^prim_' || true)
if [ -n "$others" ]; then
  echo "FAIL: libprim.so exports more than prim.h's functions:" $others >&2
  exit 1
fi
echo "libprim.so exports $(nm -D --defined-only "$lib" | grep -c ' prim_') functions, all prim_" >&2

# A real walk where the motion capture is (its actions then handed back with prim_free()),
# else a small take of the parser's test data.
take="${PRIM_MOCAP:-$root/../shared/mocap}/accad-female1/Female1_B03_Walk1.bvh"
[ -f "$take" ] || take="$root/tests/data/valid/bvh/accad-crlf.bvh"
LD_LIBRARY_PATH="$(dirname "$lib")" "$out/outside-program" "$root/models/default.json" "$take" \
  >"$out/outside-program.out"
cat "$out/outside-program.out" >&2
grep -qx "version $version" "$out/outside-program.out" || {
  echo "FAIL: prim_version() is not pkg-config's $version" >&2
  exit 1
}
case $take in
*Walk1.bvh) grep -q '^actions [1-9]' "$out/outside-program.out" || {
  echo "FAIL: no actions cut from $take" >&2
  exit 1
} ;;
esac
echo "an outside program built with pkg-config prim $version runs against the installed libprim" >&2
