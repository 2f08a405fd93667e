#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""cli-gltf.py - the prim command picks the output format by the file's extension: .glb
(any letter case) is glTF binary, anything else BVH as before, and .gltf, which would need
its buffer in a second file, is refused with exit code 2 and a line that says to use .glb,
before any work and leaving no file. Needs no motion capture (a take from tests/data).

    python3 tests/interop/cli-gltf.py PRIM SOURCE_ROOT OUT_DIR
"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
from checks import check, failures  # noqa: E402


def prim(argv):
    print("+ prim " + " ".join(argv), flush=True)
    p = subprocess.run([PRIM] + argv, capture_output=True, text=True, check=False)
    sys.stdout.write(p.stderr)
    return p


def head(path, n):
    with open(path, "rb") as f:
        return f.read(n)


PRIM, ROOT, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(OUT, exist_ok=True)
take = os.path.join(ROOT, "tests", "data", "valid", "bvh", "joints-21.bvh")
model = os.path.join(ROOT, "models", "default.json")

for name in ("take.glb", "take.GLB"):
    out = os.path.join(OUT, name)
    if os.path.exists(out):
        os.remove(out)
    p = prim(["convert", take, out])
    if check(p.returncode == 0, "convert %s: exit %d" % (name, p.returncode)):
        h = head(out, 8)
        check(h[:4] == b"glTF" and h[4:8] == b"\x02\x00\x00\x00",
              "%s starts with %r, not a GLB version 2 header" % (name, h))

out = os.path.join(OUT, "take.bvh")
p = prim(["convert", take, out])
check(p.returncode == 0 and head(out, 9) == b"HIERARCHY", "convert to .bvh: not a BVH")

for argv in (["convert", take, os.path.join(OUT, "take.gltf")],
             ["synth", "--model", model, "--distance", "3", "--out",
              os.path.join(OUT, "walk.gltf")]):
    p = prim(argv)
    lines = p.stderr.strip().splitlines()
    check(p.returncode == 2, "%s to .gltf: exit %d, expected 2" % (argv[0], p.returncode))
    check(len(lines) == 1 and ".glb" in lines[0] and ".gltf" in lines[0],
          "%s to .gltf: expected one line naming the file and .glb, got %r" % (argv[0], lines))
    check(not os.path.exists(argv[-1]), "%s to .gltf left %s" % (argv[0], argv[-1]))

print("%d failures" % len(failures))
sys.exit(1 if failures else 0)
