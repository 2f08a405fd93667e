# SPDX-License-Identifier: MIT
prim_tool_defines = [
  '-DPRIM_DEFAULT_MODEL="@0@"'.format(meson.project_source_root() / 'models' / 'default.json'),
]

# What the subcommands share (options.c, output.c), as a library the unit tests link too
# (tests/unit/tools).
prim_tool_lib = static_library('prim-tool', 'options.c', 'output.c',
  c_args: prim_tool_defines,
  dependencies: libprim_dep,
)
prim_tool_dep = declare_dependency(link_with: prim_tool_lib,
  include_directories: include_directories('.'), dependencies: libprim_dep)

# prim: main and the table of subcommands (prim.c), then a file a subcommand.
prim_exe = executable('prim', 'prim.c', 'info.c', 'convert.c', 'train.c', 'plots.c', 'eval.c',
  'synth.c', 'bench.c',
  dependencies: [prim_tool_dep, jansson_dep, threads_dep, m_dep],
  install: true,
)

# The load generator for primd, a folder of its own.
subdir('primload')
