#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""run-check.py - one interoperability test: export a real take with prim, then check the
BVH prim wrote in an independent reader (three.js or Blender). meson runs it, see
meson.build; by hand:

    python3 tests/interop/run-check.py --tool three --program "$(command -v node)" \\
        --export build/tests/interop/export-expected --source-root . \\
        --out build/tests/interop/out --take cmu-daz/07_01.bvh

--take (and --asf) are relative to the motion-capture folder: $PRIM_MOCAP, else
SOURCE_ROOT/../shared/mocap, as tests/harness.c finds it. Exit codes as meson reads them:
0 pass, 1 fail, 77 skipped (no motion capture, no node or node_modules, no blender).
"""
import argparse
import os
import subprocess
import sys

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))


def skip(text):
    print("SKIP: " + text)
    sys.exit(SKIP)


def mocap_dir(source_root):
    env = os.environ.get("PRIM_MOCAP", "")
    path = env if env else os.path.join(source_root, "..", "shared", "mocap")
    if not os.path.isdir(path):
        skip("no motion capture at %s (set PRIM_MOCAP)" % path)
    return path


def run(argv):
    print("+ " + " ".join(argv), flush=True)
    return subprocess.run(argv, check=False).returncode


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tool", choices=("three", "blender"), required=True)
    ap.add_argument("--program", default="", help="node or blender; empty when not found")
    ap.add_argument("--export", required=True, help="the export-expected program")
    ap.add_argument("--source-root", required=True)
    ap.add_argument("--out", required=True, help="folder for OUT.bvh and OUT.json")
    ap.add_argument("--take", required=True)
    ap.add_argument("--asf")
    args = ap.parse_args()

    mocap = mocap_dir(args.source_root)
    if args.tool == "three":
        if not args.program:
            skip("node not found (Debian: apt-get install nodejs npm)")
        if not os.path.isfile(os.path.join(HERE, "node_modules", "three", "package.json")):
            skip("three.js not installed: run npm ci --prefix tests/interop")
    elif not args.program:
        skip("blender not found (Debian: apt-get install --no-install-recommends blender)")

    take = os.path.join(mocap, args.take)
    name = os.path.splitext(os.path.basename(args.take))[0]
    os.makedirs(args.out, exist_ok=True)
    bvh = os.path.join(args.out, name + ".bvh")
    expected = os.path.join(args.out, name + ".json")
    export = [args.export]
    if args.asf:
        export += ["--asf", os.path.join(mocap, args.asf)]
    if run(export + [take, bvh, expected]) != 0:
        return 1

    if args.tool == "three":
        check = [args.program, os.path.join(HERE, "check-three.mjs"), bvh, expected]
    else:
        check = [args.program, "-b", "--factory-startup", "--python-exit-code", "1",
                 "--python", os.path.join(HERE, "blender-bvh-check.py"), "--", bvh, expected]
    rc = run(check)
    return 0 if rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
