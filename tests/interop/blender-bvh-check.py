# SPDX-License-Identifier: MIT
"""blender-bvh-check.py - does a BVH file written by prim import into Blender and show the
source take's motion?

    blender -b --factory-startup --python-exit-code 1 \\
        --python tests/interop/blender-bvh-check.py -- OUT.bvh OUT.json

OUT.bvh and OUT.json come from export-expected. The file goes through Blender's own BVH
importer (bpy.ops.import_anim.bvh) as a user would import it: armature, native Euler
orders, scale 1, the scene's frame rate set from the file, and the usual Y-up to Blender
Z-up conversion (axis_forward='-Z', axis_up='Y': a character facing the file's +Z faces
Blender's -Y, as glTF files import). For every frame the scene is set to it and each pose
bone's head is taken in world space (matrix_world @ pose_bone.head of the evaluated
armature), then turned back from Blender's axes to the file's (glTF) axes:
(x, y, z)_file = (x, z, -y)_blender.

What must hold (the same as check-three.mjs):
  - 17 bones with the contract names and parents;
  - the frame count and the frame rate of the take;
  - knees and ankles relative to the hips within 2 cm of the source, every frame;
  - head and wrists relative to the hips within 6 cm;
  - root travel (hips displacement from frame 0) within 1 cm;
  - every joint within 1 mm of prim's own forward kinematics of the clip (OUT.json "clip").
Prints the worst figure of each group; exits 1 when a check fails, 2 on bad usage.

Blender's importer treats position channels as absolute (it subtracts the joint's rest
head from them), unlike the BVH convention of OFFSET + channels; the two agree only
because prim writes the root OFFSET as 0. A nonzero root OFFSET would leave the root
travel right but shift every joint by minus the OFFSET: the check against prim's forward
kinematics catches that (tried: OFFSET 0 0.1 0 gives a 100 mm error here, none in three.js).
"""
import builtins
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_truth import check_action, check_bones, compare_frames, report, run  # noqa: E402


def work_around_rU():
    """Debian 12's Blender 3.4.1 runs on the system's Python 3.11, which removed the 'U'
    open mode (bpo-37330), while its BVH importer still opens files with 'rU' and so fails
    on every file with "ValueError: invalid mode: 'rU'" (Blender's own builds of 3.4 bundle
    Python 3.10, where 'U' is a deprecated no-op). Shadowing open() in the importer's module
    with one that drops the 'U' keeps its reading otherwise exactly as written; text mode
    has universal newlines anyway."""
    from io_anim_bvh import import_bvh as importer

    def open_without_u(file, mode="r", *args, **kwargs):
        return builtins.open(file, mode.replace("U", ""), *args, **kwargs)

    try:
        builtins.open(__file__, "rU").close()
    except ValueError:
        importer.open = open_without_u
        print("blender-bvh-check: Python %d.%d rejects open(..., 'rU'): the BVH importer's "
              "open() drops the 'U'" % sys.version_info[:2])


def import_bvh(path, check):
    """Imports the file; returns the armature object, or None after reporting why."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    work_around_rU()  # after the reset, which may reload the add-on's modules
    before = set(bpy.data.objects)
    try:
        result = bpy.ops.import_anim.bvh(
            filepath=path,
            target="ARMATURE",
            global_scale=1.0,
            frame_start=1,
            use_fps_scale=False,
            update_scene_fps=True,
            update_scene_duration=True,
            use_cyclic=False,
            rotate_mode="NATIVE",
            axis_forward="-Z",
            axis_up="Y",
        )
    except Exception as e:  # the operator raises RuntimeError with the importer's error
        check.fail("import_anim.bvh raised: %s" % e)
        return None
    if result != {"FINISHED"}:
        check.fail("import_anim.bvh returned %s" % sorted(result))
        return None
    new = [o for o in bpy.data.objects if o not in before]
    arms = [o for o in new if o.type == "ARMATURE"]
    if len(arms) != 1 or len(new) != 1:
        check.fail("expected one new armature, found %s" % [(o.name, o.type) for o in new])
        return None
    return arms[0]


def main(bvh_path, expected, check):
    arm = import_bvh(bvh_path, check)
    if arm is None:
        return 1
    scene = bpy.context.scene
    names = expected["joints"]

    # Skeleton: bones in file order, with the contract names and parents.
    if not check_bones(arm, expected, check) or check.failures:
        return 1

    # Frames and rate: one keyframe per BVH frame, on scene frames 1..N.
    frames = expected["frames"]
    fps = scene.render.fps / scene.render.fps_base
    if abs(fps / expected["fps"] - 1.0) > 1e-5:
        check.fail("scene frame rate %.6f Hz, expected %.6f Hz" % (fps, expected["fps"]))
    action = check_action(arm, frames, check)
    if action is None:
        return 1
    first, last = action.frame_range
    if (first, last) != (1.0, float(frames)) and frames > 1:
        check.fail("action frames %g..%g, expected 1..%d" % (first, last, frames))
        return 1

    worst = compare_frames(arm, expected, 1)

    print("Blender %s %s: %d bones, %d frames at %.3f Hz" % (
        bpy.app.version_string, bvh_path, len(names), frames, fps))

    report(worst, check)
    return 1 if check.failures else 0


if __name__ == "__main__":
    run(main, "blender -b --python blender-bvh-check.py -- OUT.bvh OUT.json")
