# SPDX-License-Identifier: MIT
prim_exe = executable('prim', 'prim.c', 'options.c', 'output.c', 'info.c', 'convert.c',
  'train.c', 'plots.c', 'eval.c', 'synth.c', 'bench.c',
  dependencies: [libprim_dep, jansson_dep, threads_dep, m_dep],
  c_args: ['-DPRIM_DEFAULT_MODEL="@0@"'.format(meson.project_source_root() / 'models' / 'default.json')],
  install: true,
)

# The load generator for primd (proto/README.md's protocol, from the client's side).
primload_exe = executable('primload', 'primload.c',
  dependencies: [libprim_client_dep, jansson_dep, m_dep, threads_dep],
  install: true,
)
