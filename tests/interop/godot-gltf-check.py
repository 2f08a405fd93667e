#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""godot-gltf-check.py - does a glTF binary written by prim import into Godot (Debian 12's
godot3-server, Godot 3.2.3) as a skinned character and show the motion prim meant?

    python3 tests/interop/godot-gltf-check.py GODOT OUT.glb OUT.json WORK_DIR

OUT.glb and OUT.json come from run-check.py (export-expected --glb, or prim synth with the
same walk's BVH as the truth). Godot 3.2 reads glTF only through its editor's import (outside
the editor it has no glTF loader: ClassDB knows neither PackedSceneGLTF nor
EditorSceneImporterGLTF), so the file is put in a project of its own in WORK_DIR and the
editor is run headless (godot3-server --editor), which imports it on its first scan into
.import/; it does not exit by itself (neither on --quit nor on SceneTree.quit from a plugin),
so it is stopped once the import has written its last file (the .md5 beside the scene). Then
godot-gltf-check.gd loads the imported scene in a plain run, plays its animation a frame at a
time and writes each bone's world position.

It is imported twice: with the editor's defaults, as a user dropping the file into a project
gets, and with the import set to the file's rate (Animation > FPS, 15 by default: the importer
bakes every track at that rate) and without the animation optimizer (on by default: it drops
keys within 0.05 linear and 0.01 angular error).

What must hold:
  - both: one Skeleton with the 17 contract bones and their parents, a skinned mesh bound to
    it, one animation of 17 tracks (a bone each) lasting (frames - 1) / fps;
  - at the file's rate without the optimizer: a key a frame on every track, and every joint
    within 1 mm of prim's own forward kinematics of the clip (OUT.json "clip");
  - with the defaults the same distance is printed, not judged: it is Godot's resampling.
Exits 1 when a check fails, 2 on bad usage.
"""
import glob
import json
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
READER_LIMIT_M = 0.001
IMPORT_TIMEOUT_S = 120


def project(work, variant, glb, fps):
    """A Godot project in WORK/VARIANT holding the glTF file and the check script; for
    "exact", with the import of the file set to its rate and without the optimizer."""
    path = os.path.join(work, variant)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    with open(os.path.join(path, "project.godot"), "w") as f:
        f.write('config_version=4\n\n[application]\n\nconfig/name="prim %s"\n' % variant)
    shutil.copy(glb, path)
    shutil.copy(os.path.join(HERE, "godot-gltf-check.gd"), path)
    if variant == "exact":
        with open(os.path.join(path, os.path.basename(glb) + ".import"), "w") as f:
            f.write('[remap]\n\nimporter="scene"\n\n[params]\n\n'
                    "animation/fps=%d\nanimation/optimizer/enabled=false\n" % round(fps))
    return path


def godot_env(path):
    home = os.path.join(path, ".home")  # the editor's settings and user://, not the user's own
    os.makedirs(home, exist_ok=True)
    # LANG: Godot knows no locale "C" and says so.
    return dict(os.environ, HOME=home, XDG_DATA_HOME=home, XDG_CONFIG_HOME=home,
                XDG_CACHE_HOME=home, LANG="en_US.UTF-8")


def import_in_editor(godot, path, name):
    """Runs the editor headless until it has imported NAME; True when it did."""
    log = open(os.path.join(path, "editor.log"), "w")
    editor = subprocess.Popen([godot, "--path", path, "--editor"], stdout=log,
                              stderr=subprocess.STDOUT, env=godot_env(path))
    done = os.path.join(path, ".import", name + "-*.md5")
    try:
        editor.wait(timeout=1)
    except subprocess.TimeoutExpired:
        pass
    for _ in range(IMPORT_TIMEOUT_S * 4):
        if glob.glob(done) or editor.poll() is not None:
            break
        try:
            editor.wait(timeout=0.25)
        except subprocess.TimeoutExpired:
            pass
    imported = bool(glob.glob(done))
    if editor.poll() is None:
        editor.terminate()
        try:
            editor.wait(timeout=10)
        except subprocess.TimeoutExpired:
            editor.kill()
            editor.wait()
    log.close()
    if not imported:
        print("FAIL: the editor did not import %s within %d s; its log %s:\n%s"
              % (name, IMPORT_TIMEOUT_S, log.name, open(log.name).read()[-4000:]))
    return imported


def inspect(godot, path, name, expected):
    """What godot-gltf-check.gd found in the imported scene, or None."""
    out = os.path.join(path, "godot.json")
    argv = [godot, "--path", path, "-s", "res://godot-gltf-check.gd", "--", "res://" + name,
            str(expected["frames"]), repr(float(expected["fps"])), out]
    print("+ " + " ".join(argv), flush=True)
    run = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         env=godot_env(path), timeout=300)
    if run.returncode != 0 or not os.path.exists(out):
        print("FAIL: godot-gltf-check.gd exited %d:\n%s" % (run.returncode, run.stdout[-4000:]))
        return None
    with open(out) as f:
        doc, *frames = [json.loads(line) for line in f]
    doc["frames"] = frames
    return doc


def judge(variant, doc, expected, failures):
    def fail(text):
        failures.append(text)
        print("FAIL: %s: %s" % (variant, text))

    joints, frames, fps = expected["joints"], expected["frames"], expected["fps"]
    if len(doc["skeletons"]) != 1:
        fail("%d skeletons, expected 1" % len(doc["skeletons"]))
        return
    skeleton = doc["skeletons"][0]
    if skeleton["bones"] != joints or skeleton["parents"] != expected["parents"]:
        fail("bones %s with parents %s, expected %s with %s"
             % (skeleton["bones"], skeleton["parents"], joints, expected["parents"]))
        return
    bound = [m["name"] for m in doc["meshes"] if m["skeleton"] == skeleton["name"]]
    if not bound:
        fail("no skinned mesh bound to the skeleton (meshes: %s)" % doc["meshes"])
    if len(doc["animations"]) != 1:
        fail("%d animations, expected 1" % len(doc["animations"]))
        return
    animation = doc["animations"][0]
    want = (frames - 1) / fps
    if abs(animation["length"] - want) > 1e-3:
        fail("animation %s lasts %.6f s, expected %.6f s" % (animation["name"],
                                                              animation["length"], want))
    if len(animation["tracks"]) != len(joints):
        fail("%d tracks, expected %d (a bone each)" % (len(animation["tracks"]), len(joints)))
    keys = [t["keys"] for t in animation["tracks"]] or [0]
    if variant == "exact" and set(keys) != {frames}:
        fail("keys a track %d to %d, expected %d (a frame each)" % (min(keys), max(keys), frames))

    worst, at = 0.0, None
    for f, (got, fk) in enumerate(zip(doc["frames"], expected["clip"])):
        for j, name in enumerate(joints):
            e = math.dist(got[j], fk[j])
            if e > worst:
                worst, at = e, (name, f)
    if len(doc["frames"]) != frames:
        fail("%d frames played, expected %d" % (len(doc["frames"]), frames))
    print("Godot %s import: skeleton %s with %d bones, meshes bound to it %s; animation %s "
          "%.6f s, %d tracks, %d to %d keys a track"
          % (variant, skeleton["name"], len(skeleton["bones"]), bound, animation["name"],
             animation["length"], len(animation["tracks"]), min(keys), max(keys)))
    if variant == "default":
        verdict = "info"
    else:
        verdict = "(limit %.3f mm) %s" % (1000 * READER_LIMIT_M,
                                          "ok" if worst <= READER_LIMIT_M else "FAIL")
    print("Godot %s import: joints vs prim's FK of the clip: %.3f mm at %s, frame %d %s"
          % (variant, 1000 * worst, at[0] if at else "-", at[1] if at else 0, verdict))
    if variant != "default" and worst > READER_LIMIT_M:
        failures.append("%s: joints %.3f mm from prim's FK" % (variant, 1000 * worst))


def main(argv):
    if len(argv) != 4:
        print("usage: godot-gltf-check.py GODOT OUT.glb OUT.json WORK_DIR", file=sys.stderr)
        return 2
    godot, glb, expected_path, work = argv
    with open(expected_path) as f:
        expected = json.load(f)
    name = os.path.basename(glb)
    failures = []
    for variant in ("default", "exact"):
        path = project(work, variant, glb, expected["fps"])
        if not import_in_editor(godot, path, name):
            failures.append("%s: not imported" % variant)
            continue
        doc = inspect(godot, path, name, expected)
        if doc is None:
            failures.append("%s: not inspected" % variant)
            continue
        judge(variant, doc, expected, failures)
    print("%d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
