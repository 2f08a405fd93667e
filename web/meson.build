# SPDX-License-Identifier: MIT
#
# The preview client (web/README.md), built by web/build.mjs into this build folder, where
# primd finds it by default. It needs node and web/node_modules (npm ci --prefix web, which
# tools/dev.sh runs). build-page.py looks for both each time the page is built, not when the
# build is configured: without them it says what is missing and how to get it, on every
# build, and leaves a page at primd's / that says the same; with them it runs build.mjs, so a
# build configured before npm ci builds the real page on the next ninja.
web_python = import('python').find_installation()
web_outputs = ['index.html', 'style.css', 'inspector.html', 'inspector.css', 'prim-client.js',
  'preview.js', 'preview.js.map', 'inspector.js', 'inspector.js.map']

web_dist = custom_target('web',
  command: [web_python, files('build-page.py'), '@OUTDIR@', '@DEPFILE@',
    meson.project_build_root(), '@OUTPUT@'],
  output: web_outputs,
  depfile: 'web.d',
  build_by_default: true,
  install: true,
  install_dir: get_option('datadir') / 'prim' / 'web',
)
if not fs.is_dir('node_modules/esbuild')
  warning('web/node_modules is missing (npm ci --prefix web): until it is there, the build ' +
    'makes a stand-in page that says so, and builds the preview client once it is')
endif
web_root = meson.current_build_dir()
