# SPDX-License-Identifier: MIT
# import: takes (BVH, ASF/AMC) read, retargeted to the 17-joint clip and cut into actions;
# clips written as BVH and glTF; poses as the signals the model learns from.
libprim_sources += files(
  'acclaim.c',
  'bvh.c',
  'clip.c',
  'gltf.c',
  'kinematics.c',
  'retarget.c',
  'segment.c',
  'signals.c',
  'take.c',
)
