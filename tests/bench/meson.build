# SPDX-License-Identifier: MIT
# Benchmarks print figures; they are built, never run as tests.
executable('bench-import', 'bench-import.c',
  link_with: harness,
  include_directories: harness_inc,
  dependencies: libprim_dep,
)
executable('bench-demix', 'bench-demix.c',
  link_with: harness,
  include_directories: harness_inc,
  dependencies: libprim_dep,
)
executable('bench-source-table', 'bench-source-table.c',
  link_with: harness,
  include_directories: harness_inc,
  dependencies: libprim_dep,
  c_args: ['-DPRIM_SOURCE_ROOT="@0@"'.format(meson.project_source_root())],
)
executable('bench-frames', 'bench-frames.c',
  link_with: harness,
  include_directories: harness_inc,
  dependencies: primd_dep,
)
