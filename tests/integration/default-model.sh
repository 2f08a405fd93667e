#!/bin/sh
# SPDX-License-Identifier: MIT
#
# models/default.json is reproducible: `prim train` with the arguments recorded in its
# provenance, run from the source root, writes the same file byte for byte.
# Usage: default-model.sh PRIM SOURCE_ROOT OUT_DIR
set -eu
prim=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
root=$2
out=$(cd "$3" && pwd)
cd "$root"
mocap=${PRIM_MOCAP:-$root/../shared/mocap}
if [ ! -d "$mocap" ]; then
  echo "skip: no motion capture at $mocap" >&2
  exit 77
fi
args=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["provenance"]["arguments"])' models/default.json)
echo "prim train $args --out $out/default-again.json" >&2
# The recorded arguments are shell words, as typed.
eval "\"$prim\" train $args --out \"$out/default-again.json\""
cmp models/default.json "$out/default-again.json"
echo "models/default.json reproduced byte for byte" >&2
