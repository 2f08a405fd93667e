# SPDX-License-Identifier: MIT
"""blender-gltf-check.py - does a glTF binary written by prim import into Blender as a rigged
character and show the motion prim meant?

    blender -b --factory-startup --python-exit-code 1 \\
        --python tests/interop/blender-gltf-check.py -- OUT.glb OUT.json

OUT.glb and OUT.json come from run-check.py (export-expected --glb, or prim synth with the
same walk's BVH as the truth). The file goes through Blender's own glTF importer
(bpy.ops.import_scene.gltf) with its default options, as a user would import it, after the
scene's frame rate is set to the file's: the importer places keys at time x scene fps and
does not set the rate itself. For every frame the scene is set to it and each pose bone's
head is taken in world space (matrix_world @ pose_bone.head of the evaluated armature),
then turned back from Blender's axes to glTF's: (x, y, z)_gltf = (x, z, -y)_blender.

What must hold:
  - one armature with 17 bones of the contract names and parents, and one mesh parented to
    it, deformed by it (an Armature modifier) through 17 vertex groups named after them;
  - one action on the armature spanning frames 0 .. frames - 1, a key a frame on every curve;
  - every joint within 1 mm of prim's own forward kinematics of the clip (OUT.json "clip");
  - against the source (OUT.json "source"), as blender-bvh-check.py: knees and ankles within
    2 cm, head and wrists 6 cm, root travel 1 cm.
Prints the worst figure of each group; exits 1 when a check fails, 2 on bad usage.
"""
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from blender_truth import check_action, check_bones, compare_frames, report, run  # noqa: E402


def work_around_np_bool():
    """Debian 12's Blender 3.4.1 imports glTF meshes with numpy's `np.bool`, an alias that
    numpy 1.24 (Debian 12's python3-numpy) removed, so every glTF file with a mesh fails with
    "module 'numpy' has no attribute 'bool'" under the importer's default shading option
    (Blender's own builds of 3.4 bundle numpy 1.23, where the alias still exists). Putting
    the alias back (it was the builtin bool) leaves the importer's work exactly as written;
    a user of Debian's Blender gets the same by choosing Shading "Flat" or "Smooth".

    numpy itself is Debian's python3-numpy, in /usr/lib/python3/dist-packages. Blender's
    embedded Python takes its prefix from the first python3.11 on PATH, so when another one
    comes first (pyenv's, a virtualenv's) that folder is not on sys.path: it is added back,
    as Debian's Blender is built against Debian's Python."""
    debian = "/usr/lib/python3/dist-packages"
    if debian not in sys.path:
        sys.path.append(debian)
    import numpy

    if "bool" not in numpy.__dict__:
        numpy.bool = bool
        print("blender-gltf-check: numpy %s has no np.bool: the alias is put back for the "
              "importer" % numpy.__version__)


def import_gltf(path, fps, check):
    """Imports the file; returns (armature, mesh), or None after reporting why."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    work_around_np_bool()
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1.0
    before = set(bpy.data.objects)
    try:
        result = bpy.ops.import_scene.gltf(filepath=path)
    except Exception as e:  # the operator raises RuntimeError with the importer's error
        check.fail("import_scene.gltf raised: %s" % e)
        return None
    if result != {"FINISHED"}:
        check.fail("import_scene.gltf returned %s" % sorted(result))
        return None
    new = [o for o in bpy.data.objects if o not in before]
    arms = [o for o in new if o.type == "ARMATURE"]
    meshes = [o for o in new if o.type == "MESH"]
    if len(arms) != 1 or len(meshes) != 1 or len(new) != 2:
        check.fail("expected one new armature and one mesh, found %s"
                   % [(o.name, o.type) for o in new])
        return None
    return arms[0], meshes[0]


def main(glb_path, expected, check):
    fps = round(expected["fps"])
    if abs(fps - expected["fps"]) > 1e-6 * fps:
        check.fail("a take at %g Hz: Blender's scene rate (and the importer's keys) are "
                   "whole frames per second" % expected["fps"])
        return 1
    imported = import_gltf(glb_path, fps, check)
    if imported is None:
        return 1
    arm, mesh = imported
    names = expected["joints"]

    # Skeleton: bones in joint order, with the contract names and parents.
    if not check_bones(arm, expected, check):
        return 1
    bones = arm.data.bones
    # The mesh: deformed by the armature through one vertex group a joint.
    mods = [m for m in mesh.modifiers if m.type == "ARMATURE"]
    if mesh.parent != arm or len(mods) != 1 or mods[0].object != arm:
        check.fail("mesh %s: parent %s, armature modifiers %s" % (
            mesh.name, mesh.parent.name if mesh.parent else None,
            [m.object.name if m.object else None for m in mods]))
    groups = sorted(g.name for g in mesh.vertex_groups)
    if groups != sorted(names):
        check.fail("vertex groups %s, expected one a joint" % groups)
    if check.failures:
        return 1

    # Frames: one action, keys on frames 0 .. frames - 1, one a frame on every curve.
    frames = expected["frames"]
    action = check_action(arm, frames, check)
    if action is None:
        return 1
    first, last = action.frame_range
    if frames > 1 and (abs(first) > 1e-3 or abs(last - (frames - 1)) > 1e-3):
        check.fail("action frames %g..%g, expected 0..%d" % (first, last, frames - 1))
        return 1

    worst = compare_frames(arm, expected, 0)

    print("Blender %s %s: armature %s with %d bones, mesh %s with %d vertices; action %s, "
          "frames %g..%g at %d fps (%d keys a curve, %.6f s)" % (
              bpy.app.version_string, glb_path, arm.name, len(bones), mesh.name,
              len(mesh.data.vertices), action.name, first, last, fps, frames,
              (last - first) / fps))

    report(worst, check)
    return 1 if check.failures else 0


if __name__ == "__main__":
    run(main, "blender -b --python blender-gltf-check.py -- OUT.glb OUT.json")
