# SPDX-License-Identifier: MIT
prim_exe = executable('prim', 'prim.c',
  dependencies: [libprim_dep, jansson_dep],
  install: true,
)
