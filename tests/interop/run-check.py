#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""run-check.py - one interoperability test: export a real take with prim, then check the
BVH prim wrote in an independent reader (three.js or Blender); or, with --format glb, the
glTF binary prim wrote, in the Khronos glTF-Validator, three.js, Blender or Godot. meson runs
it, see meson.build; by hand:

    python3 tests/interop/run-check.py --tool three --program "$(command -v node)" \\
        --export build/tests/interop/export-expected --source-root . \\
        --out build/tests/interop/out --take cmu-daz/07_01.bvh
    python3 tests/interop/run-check.py --format glb --tool validator \\
        --program "$(command -v node)" --export build/tests/interop/export-expected \\
        --prim build/tools/prim --source-root . --out build/tests/interop/out --synth

--take (and --asf) are relative to the motion-capture folder: $PRIM_MOCAP, else
SOURCE_ROOT/../shared/mocap, as tests/harness.c finds it. With --format glb the glTF comes
from the prim command, as a user makes it: `prim convert TAKE OUT.glb`, or with --synth
`prim synth --out walk.glb` (the shipped model, SYNTH_ARGS below) and the same walk as BVH,
which export-expected reads back as the truth the glTF is compared with. Exit codes as
meson reads them: 0 pass, 1 fail, 77 skipped (no motion capture, no node or node_modules,
no blender, no godot3-server).
"""
import argparse
import os
import subprocess
import sys

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))
SYNTH_ARGS = ["--distance", "3"]  # as tools/dev.sh run synthesizes its walk
NODE_PACKAGES = {"three": "three", "validator": "gltf-validator"}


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
    ap.add_argument("--format", choices=("bvh", "glb"), default="bvh")
    ap.add_argument("--tool", choices=("three", "blender", "validator", "godot"), required=True)
    ap.add_argument("--program", default="",
                    help="node, blender or godot3-server; empty when not found")
    ap.add_argument("--export", required=True, help="the export-expected program")
    ap.add_argument("--source-root", required=True)
    ap.add_argument("--out", required=True, help="folder for OUT.bvh, OUT.glb and OUT.json")
    what = ap.add_mutually_exclusive_group(required=True)
    what.add_argument("--take")
    what.add_argument("--synth", action="store_true", help="check a synthesized walk (glb)")
    ap.add_argument("--asf")
    ap.add_argument("--prim", help="the prim program, which writes the glTF")
    args = ap.parse_args()
    if args.format == "bvh" and args.tool in ("validator", "godot"):
        ap.error("the validator and Godot check glTF: --format glb")
    if args.synth and args.format != "glb":
        ap.error("--synth checks the glTF prim synth writes: --format glb")
    if args.format == "glb" and not args.prim:
        ap.error("--format glb needs --prim")

    if args.tool in NODE_PACKAGES:
        if not args.program:
            skip("node not found (Debian: apt-get install nodejs npm)")
        package = NODE_PACKAGES[args.tool]
        if not os.path.isfile(os.path.join(HERE, "node_modules", package, "package.json")):
            skip("%s not installed: run npm ci --prefix tests/interop" % package)
    elif not args.program and args.tool == "godot":
        skip("godot3-server not found (Debian: apt-get install godot3-server)")
    elif not args.program:
        skip("blender not found (Debian: apt-get install --no-install-recommends blender)")

    os.makedirs(args.out, exist_ok=True)
    if args.synth:
        return check_glb(args, synthesize(args))
    mocap = mocap_dir(args.source_root)
    take = os.path.join(mocap, args.take)
    name = os.path.splitext(os.path.basename(args.take))[0]
    bvh = os.path.join(args.out, name + ".bvh")
    expected = os.path.join(args.out, name + ".json")
    export = [args.export]
    if args.asf:
        export += ["--asf", os.path.join(mocap, args.asf)]
    if run(export + [take, bvh, expected]) != 0:
        return 1
    if args.format == "glb":
        glb = os.path.join(args.out, name + ".glb")
        convert = [args.prim, "convert"] + (export[1:] if args.asf else [])
        if run(convert + [take, glb]) != 0:
            return 1
        return check_glb(args, (glb, expected))

    if args.tool == "three":
        check = [args.program, os.path.join(HERE, "check-three.mjs"), bvh, expected]
    else:
        check = [args.program, "-b", "--factory-startup", "--python-exit-code", "1",
                 "--python", os.path.join(HERE, "blender-bvh-check.py"), "--", bvh, expected]
    rc = run(check)
    return 0 if rc == 0 else 1


def synthesize(args):
    """walk.glb from prim synth, and walk.json: the truth, from the same walk written as
    BVH (prim synth is deterministic) and read back by export-expected. Returns the two
    paths, or None after a failure."""
    model = os.path.join(args.source_root, "models", "default.json")
    glb = os.path.join(args.out, "walk.glb")
    synth_bvh = os.path.join(args.out, "walk-synth.bvh")
    expected = os.path.join(args.out, "walk.json")
    for out in (glb, synth_bvh):
        if run([args.prim, "synth", "--model", model] + SYNTH_ARGS + ["--out", out]) != 0:
            return None
    if run([args.export, synth_bvh, os.path.join(args.out, "walk.bvh"), expected]) != 0:
        return None
    return glb, expected


def check_glb(args, files):
    if files is None:
        return 1
    glb, expected = files
    if args.tool == "validator":
        check = [args.program, os.path.join(HERE, "validate-gltf.mjs"), glb, expected]
    elif args.tool == "three":
        check = [args.program, os.path.join(HERE, "check-three-gltf.mjs"), glb, expected]
    elif args.tool == "godot":
        work = os.path.join(args.out, os.path.splitext(os.path.basename(glb))[0])
        check = [sys.executable, os.path.join(HERE, "godot-gltf-check.py"), args.program, glb,
                 expected, work]
    else:
        check = [args.program, "-b", "--factory-startup", "--python-exit-code", "1",
                 "--python", os.path.join(HERE, "blender-gltf-check.py"), "--", glb, expected]
    return 0 if run(check) == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
