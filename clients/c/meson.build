# SPDX-License-Identifier: MIT
# libprim-client: the C client of primd's stream (prim-client.h). Its objects are built once,
# with every symbol hidden but the header's (PRIM_CLIENT_EXPORT), into a static library the
# shared one takes whole and the unit tests link for the internals.
prim_client_internal = static_library('prim-client-internal',
  'client.c', 'command.c', 'error.c', 'frame.c', 'message.c', 'ws.c',
  c_args: ['-DPRIM_CLIENT_VERSION="@0@"'.format(meson.project_version())],
  gnu_symbol_visibility: 'hidden',
  dependencies: [websockets_dep, jansson_dep],
  pic: true,
)
prim_client_internal_dep = declare_dependency(link_with: prim_client_internal,
  include_directories: '.', dependencies: [websockets_dep, jansson_dep])

libprim_client = shared_library('prim-client',
  link_whole: prim_client_internal,
  dependencies: [websockets_dep, jansson_dep],
  version: meson.project_version(),
  soversion: '0',
  install: true,
)
install_headers('prim-client.h')
import('pkgconfig').generate(libprim_client,
  name: 'prim-client',
  filebase: 'prim-client',
  description: 'C client of the prim daemon\'s WebSocket stream (protocol prim.v1)',
)
libprim_client_dep = declare_dependency(link_with: libprim_client, include_directories: '.')

# The README's example, built so that it keeps compiling.
executable('prim-client-example', 'example.c',
  dependencies: libprim_client_dep)
