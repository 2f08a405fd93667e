# SPDX-License-Identifier: MIT
# primload, the load generator for primd (proto/README.md's protocol, from the client's side),
# built on libprim-client (clients/c).
primload_exe = executable('primload', 'primload.c',
  dependencies: [libprim_client_dep, jansson_dep, m_dep, threads_dep],
  install: true,
)
