# SPDX-License-Identifier: MIT
libprim_sources = files(
  'acclaim.c',
  'agent.c',
  'bvh.c',
  'clip.c',
  'demix.c',
  'error.c',
  'eval.c',
  'evaluator.c',
  'hopf.c',
  'lexer.c',
  'lwlr.c',
  'model.c',
  'pca.c',
  'planner.c',
  'quat.c',
  'retarget.c',
  'runtime.c',
  'segment.c',
  'signals.c',
  'skeleton.c',
  'svr.c',
  'take.c',
  'train.c',
)

libprim_inc = include_directories('include', '.')

libprim = static_library('prim', libprim_sources,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
)

# Tests link the same objects and may include the internal headers.
libprim_dep = declare_dependency(
  link_with: libprim,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
)
