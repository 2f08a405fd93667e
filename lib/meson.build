# SPDX-License-Identifier: MIT
libprim_sources = files(
  'acclaim.c',
  'bvh.c',
  'clip.c',
  'error.c',
  'lexer.c',
  'quat.c',
  'retarget.c',
  'skeleton.c',
  'take.c',
)

libprim_inc = include_directories('include', '.')

libprim = static_library('prim', libprim_sources,
  include_directories: libprim_inc,
  dependencies: [m_dep],
)

# Tests link the same objects and may include the internal headers.
libprim_dep = declare_dependency(
  link_with: libprim,
  include_directories: libprim_inc,
  dependencies: [m_dep],
)
