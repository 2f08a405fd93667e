# SPDX-License-Identifier: MIT
#
# End-to-end: a real primd on loopback and real clients of it, under node. test-client.mjs
# drives web/src/prim-client.js; test-preview.mjs drives the built preview client (web/) in
# Debian's chromium through playwright-core (npm ci --prefix tests/e2e) and leaves its
# screenshots in this build folder's preview/. tools/dev.sh installs chromium and both
# lockfiles' packages.
e2e_node = find_program('node', 'nodejs', required: false)
if e2e_node.found()
  test('e2e-client', e2e_node,
    args: ['--experimental-websocket', files('test-client.mjs'), primd_exe,
      meson.project_source_root(), meson.current_build_dir() / 'client'],
    suite: 'e2e', timeout: 120)
  test('e2e-preview', e2e_node,
    args: [files('test-preview.mjs'), primd_exe, meson.project_source_root(), web_root,
      meson.current_build_dir() / 'preview'],
    depends: web_dist,
    suite: 'e2e', timeout: 300)
else
  warning('node not found: the e2e suite is not run')
endif
