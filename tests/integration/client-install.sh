#!/bin/sh
# SPDX-License-Identifier: MIT
#
# libprim-client as a user gets it: `meson install --destdir` into OUT_DIR, then a program
# outside the tree that includes only <prim-client.h> is compiled and linked with what
# `pkg-config --cflags --libs prim-client` says there, and run: the library's version must be
# the project's. The installed library must export the header's functions and nothing else.
# Usage: client-install.sh BUILD_ROOT PREFIX LIBDIR VERSION OUT_DIR
set -eu
build=$1 prefix=$2 libdir=$3 version=$4 out=$5
rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
dest=$out/destdir
case $libdir in
/*) lib=$libdir ;;
*) lib=$prefix/$libdir ;;
esac

meson install -C "$build" --destdir "$dest" --no-rebuild --quiet
test -f "$dest$prefix/include/prim-client.h"

# Only the installed .pc, its paths under the destdir.
export PKG_CONFIG_LIBDIR="$dest$lib/pkgconfig" PKG_CONFIG_PATH="" PKG_CONFIG_SYSROOT_DIR="$dest"
test "$(pkg-config --modversion prim-client)" = "$version"
flags=$(pkg-config --cflags --libs prim-client)
echo "pkg-config --cflags --libs prim-client: $flags"

# Nothing but the library's header: its version must be the one given at compile time.
cat > "$out/outside.c" <<'PROGRAM'
#include <prim-client.h>

int
main(void)
{
    const char *got = prim_client_version(), *want = EXPECTED_VERSION;
    while (*got != '\0' && *got == *want) {
        got++;
        want++;
    }
    return *got == *want ? 0 : 1;
}
PROGRAM
# shellcheck disable=SC2086 # the flags are words
cc -std=c17 -Wall -Wextra -Wpedantic -Werror -DEXPECTED_VERSION="\"$version\"" \
  -o "$out/outside" "$out/outside.c" $flags
LD_LIBRARY_PATH="$dest$lib" "$out/outside" || {
  echo "the outside program: prim_client_version() is not \"$version\""
  exit 1
}

others=$(nm -D --defined-only "$dest$lib/libprim-client.so" | awk '{print $3}' |
  grep -v '^prim_client_' || true)
if [ -n "$others" ]; then
  echo "libprim-client exports more than prim-client.h declares:" $others
  exit 1
fi
echo "libprim-client $version: installed, found by pkg-config, linked and run"
