# SPDX-License-Identifier: MIT
prim_exe = executable('prim', 'prim.c', 'train.c', 'plots.c',
  dependencies: [libprim_dep, jansson_dep],
  install: true,
)
