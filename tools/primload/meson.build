# SPDX-License-Identifier: MIT
# primload, the load generator for primd (proto/README.md's protocol, from the client's side),
# built on libprim-client (clients/c). primload.h says which file does what. All but main.c
# are a library the unit tests link too (tests/unit/tools).
primload_lib = static_library('primload', 'options.c', 'conn.c', 'run.c', 'report.c',
  dependencies: [libprim_client_dep, jansson_dep, m_dep, threads_dep],
)
primload_dep = declare_dependency(link_with: primload_lib,
  include_directories: include_directories('.'),
  dependencies: [libprim_client_dep, jansson_dep, m_dep, threads_dep])

primload_exe = executable('primload', 'main.c',
  dependencies: primload_dep,
  install: true,
)
