# SPDX-License-Identifier: MIT
"""blender_truth.py - what blender-bvh-check.py and blender-gltf-check.py both check once
Blender has imported prim's file: the armature's bones against the contract joints, a key a
frame on every curve of its action, and each frame's joint positions against the truth in
OUT.json ("source", the take; "clip", prim's own forward kinematics).

Both files import the same armature the same way, so one definition of the limits, of the
measurement (pose bone heads of the evaluated armature in world space, turned back from
Blender's axes to the file's: (x, y, z)_file = (x, z, -y)_blender) and of the report keeps
the two checks saying the same thing about the same motion.
"""
import json
import math
import sys

import bpy

LIMITS = {"legs": 0.02, "ends": 0.06, "root": 0.01, "reader": 0.001}
LEGS = ("l_knee", "l_ankle", "r_knee", "r_ankle")
ENDS = ("head", "l_wrist", "r_wrist")


def dist(a, b):
    return math.sqrt(sum((a[k] - b[k]) ** 2 for k in range(3)))


def sub(a, b):
    return [a[k] - b[k] for k in range(3)]


class Checker:
    def __init__(self):
        self.failures = []

    def fail(self, text):
        self.failures.append(text)
        print("FAIL: " + text)


def check_bones(arm, expected, check):
    """The armature's bones in joint order with the contract names and parents; False when
    the names differ (nothing further can be compared), True otherwise (a wrong parent is
    reported in check)."""
    names = expected["joints"]
    bones = arm.data.bones
    got_names = [b.name for b in bones]
    if got_names != names:
        check.fail("bones %s, expected %s" % (got_names, names))
        return False
    for j, name in enumerate(names):
        p = expected["parents"][j]
        want = names[p] if p >= 0 else None
        got = bones[name].parent.name if bones[name].parent else None
        if got != want:
            check.fail("%s: parent %s, expected %s" % (name, got, want))
    return True


def check_action(arm, frames, check):
    """The armature's action, with one keyframe a frame on every curve; None after reporting
    that there is none or the first curve that has another count."""
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        check.fail("the armature has no action")
        return None
    for fc in action.fcurves:
        n = len(fc.keyframe_points)
        if n != frames:
            check.fail("%s[%d]: %d keyframes, expected %d" % (fc.data_path, fc.array_index,
                                                              n, frames))
            return None
    return action


def compare_frames(arm, expected, first_frame):
    """Sets the scene to each frame (take frame f is scene frame first_frame + f) and
    measures every joint; returns the worst error of each group as (metres, joint, frame)."""
    scene = bpy.context.scene
    names = expected["joints"]
    worst = {g: (0.0, "", 0) for g in ("legs", "ends", "root", "reader", "other")}

    def note(group, e, joint, frame):
        if e > worst[group][0]:
            worst[group] = (e, joint, frame)

    hips = names.index("hips")
    got0 = None
    for f in range(expected["frames"]):
        scene.frame_set(first_frame + f)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        ev = arm.evaluated_get(depsgraph)
        mw = ev.matrix_world
        got = []
        for name in names:
            b = mw @ ev.pose.bones[name].head
            got.append([b.x, b.z, -b.y])  # Blender Z-up, -Y forward -> glTF Y-up, +Z forward
        if f == 0:
            got0 = got[hips]
        src, fk = expected["source"][f], expected["clip"][f]
        for j, name in enumerate(names):
            note("reader", dist(got[j], fk[j]), name, f)
            if j == hips:
                continue
            e = dist(sub(got[j], got[hips]), sub(src[j], src[hips]))
            note("legs" if name in LEGS else "ends" if name in ENDS else "other", e, name, f)
        note("root", dist(sub(got[hips], got0), sub(src[hips], expected["source"][0][hips])),
             "hips", f)
    return worst


def report(worst, check):
    """Prints the worst figure of each group against its limit; a group over its limit is
    a failure in check."""

    def line(label, group, limit=None):
        e, joint, frame = worst[group]
        verdict = "info" if limit is None else "ok" if e <= limit else "FAIL"
        lim = "" if limit is None else " (limit %.3f mm)" % (1000 * limit)
        print("Blender %s: %.3f mm at %s, frame %d%s %s" % (label, 1000 * e, joint, frame,
                                                          lim, verdict))
        if verdict == "FAIL":
            check.failures.append(label)

    line("knees/ankles vs source, relative to hips", "legs", LIMITS["legs"])
    line("head/wrists vs source, relative to hips", "ends", LIMITS["ends"])
    line("root travel vs source", "root", LIMITS["root"])
    line("other joints vs source, relative to hips", "other")
    line("all joints vs prim FK of the clip", "reader", LIMITS["reader"])


def run(main, usage):
    """The script's entry: main(path, expected, check) on the two arguments after "--", the
    file and OUT.json (loaded), with a new Checker; exits with its status, 2 on bad usage."""
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        print("usage: " + usage, file=sys.stderr)
        code = 2
    else:
        with open(argv[1], encoding="utf-8") as f:
            expected = json.load(f)
        code = main(argv[0], expected, Checker())
    sys.stdout.flush()
    if code != 0:
        sys.exit(code)
