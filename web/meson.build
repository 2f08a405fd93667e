# SPDX-License-Identifier: MIT
#
# The preview client (web/README.md), built by web/build.mjs into this build folder, where
# primd finds it by default. It needs node and web/node_modules (npm ci --prefix web, which
# tools/dev.sh runs); without them the page is not built and primd's / answers 404.
web_node = find_program('node', 'nodejs', required: false)
web_outputs = ['index.html', 'style.css', 'inspector.html', 'inspector.css', 'prim-client.js',
  'preview.js', 'preview.js.map', 'inspector.js', 'inspector.js.map']

if web_node.found() and fs.is_dir('node_modules/esbuild')
  web_dist = custom_target('web',
    command: [web_node, files('build.mjs'), '@OUTDIR@', '@DEPFILE@'],
    output: web_outputs,
    depfile: 'web.d',
    build_by_default: true,
    install: true,
    install_dir: get_option('datadir') / 'prim' / 'web',
  )
else
  warning('web/node_modules is missing (npm ci --prefix web): the preview client is not built')
  web_dist = []
endif
web_root = meson.current_build_dir()
