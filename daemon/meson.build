# SPDX-License-Identifier: MIT
primd_defines = [
  '-DPRIMD_SOURCE_MODEL="@0@"'.format(meson.project_source_root() / 'models' / 'default.json'),
  '-DPRIMD_SOURCE_WEB="@0@"'.format(web_root),
  '-DPRIMD_DATA_DIR="@0@"'.format(get_option('prefix') / get_option('datadir') / 'prim'),
]

# The daemon's pieces as a library, so that tests link the decoder and the configuration.
primd_lib = static_library('primd', 'access.c', 'address.c', 'backoff.c', 'config.c', 'http.c',
  'log.c', 'number.c', 'proto.c', 'secret.c', 'session.c', 'status.c', 'ws.c',
  c_args: primd_defines,
  dependencies: [libprim_dep, jansson_dep, microhttpd_dep, websockets_dep, threads_dep, m_dep],
)
primd_dep = declare_dependency(link_with: primd_lib, include_directories: include_directories('.'),
  dependencies: [libprim_dep, jansson_dep, microhttpd_dep, websockets_dep, threads_dep, m_dep])

primd_exe = executable('primd', 'main.c',
  c_args: primd_defines,
  dependencies: primd_dep,
  install: true,
)
