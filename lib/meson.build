# SPDX-License-Identifier: MIT
libprim_sources = files(
  'acclaim.c',
  'bvh.c',
  'cholesky.c',
  'clip.c',
  'demix.c',
  'error.c',
  'eval.c',
  'file.c',
  'gltf.c',
  'lexer.c',
  'lwlr.c',
  'model.c',
  'pca.c',
  'retarget.c',
  'segment.c',
  'signals.c',
  'skeleton.c',
  'svr.c',
  'take.c',
  'train.c',
  'trial.c',
)

# What runs every frame of every agent (prim_agent_step and what it calls), at -O3: gcc then
# vectorizes the loops over the 51 signals, 15 % fewer instructions an agent-frame than at -O2
# (callgrind). No fast-math: the results are the same bits.
libprim_frame_sources = files(
  'agent.c',
  'approach.c',
  'body.c',
  'evaluator.c',
  'feet.c',
  'hopf.c',
  'limb.c',
  'mix.c',
  'planner.c',
  'quat.c',
  'reach.c',
  'runtime.c',
  'slot.c',
)

libprim_inc = include_directories('include', '.')

libprim_frame = static_library('prim-frame', libprim_frame_sources,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, svm_dep, jansson_dep],
  override_options: ['optimization=3'],
)

libprim = static_library('prim', libprim_sources,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
  link_whole: libprim_frame,
)

# Tests link the same objects and may include the internal headers.
libprim_dep = declare_dependency(
  link_with: libprim,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
)
