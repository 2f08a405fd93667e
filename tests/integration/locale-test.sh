#!/bin/sh
# SPDX-License-Identifier: MIT
#
# A comma-decimal locale made for the test (localedef, from Debian's locales data), then
# test-locale in it: libprim writes and reads BVH and the model as in the C locale.
# Usage: locale-test.sh TEST_LOCALE SOURCE_ROOT OUT_DIR
set -eu
test=$1
root=$2
out=$(cd "$3" && pwd)/locale
rm -rf "$out"
mkdir -p "$out/locales"
# de_DE writes 0,5; localedef warns about the charmap's details on stderr and still makes it.
localedef -i de_DE -f UTF-8 "$out/locales/de_DE.UTF-8" 2>"$out/localedef.log" || {
  cat "$out/localedef.log" >&2
  echo "FAIL: localedef could not make de_DE.UTF-8 (Debian's locales package)" >&2
  exit 1
}
LOCPATH="$out/locales" "$test" de_DE.UTF-8 "$root/models/default.json" "$out"
