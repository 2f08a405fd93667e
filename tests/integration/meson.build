# SPDX-License-Identifier: MIT
test('default-model', find_program('default-model.sh'),
  args: [prim_exe, meson.project_source_root(), meson.current_build_dir()],
  suite: 'integration', env: test_env, timeout: 900)

test('synth', find_program('synth.sh'),
  args: [prim_exe, meson.project_source_root(), meson.current_build_dir()],
  suite: 'integration', env: test_env, timeout: 600)

test_gait = executable('test-gait', 'test-gait.c', dependencies: [harness_dep, libprim_dep])
test('gait', test_gait, suite: 'integration', env: test_env, timeout: 600)

test_turns = executable('test-turns', 'test-turns.c', dependencies: [harness_dep, libprim_dep])
test('turns', test_turns, suite: 'integration', env: test_env, timeout: 300)

# Debian's own interpreter: the one python3-jsonschema and python3-websockets install into.
debian_python = find_program('/usr/bin/python3', 'python3')

test('proto-examples', debian_python,
  args: [files('proto-examples.py'), meson.project_source_root()],
  suite: 'integration', env: test_env, timeout: 60)

test('model-report', debian_python,
  args: [files('model-report.py'), meson.project_source_root()],
  suite: 'integration', env: test_env, timeout: 60)

# Tests of a real primd in Python: [name, script, timeout in s]; each is given the daemon, the
# source root and a build folder of its own.
primd_tests = [
  ['primd', 'primd-test.py', 300],
  # The retargeting contract of proto/engines.md: streamed frames in Unity's, Unreal's and
  # Godot's conventions, and onto a rig of its own bone lengths and bind pose.
  ['engines', 'engines-test.py', 120],
  # The Godot client (clients/godot) run headless by Debian's godot3-server against a real
  # primd: its bones' global transforms against the stream's own forward kinematics.
  ['godot', 'godot-test.py', 180],
  ['security-sessions', 'security-sessions.py', 300],
  # A build without the preview client's node or node_modules says what is missing, and primd
  # serves a page at / that says the same (web/build-page.py).
  ['web-page', 'web-page.py', 60],
]
foreach t : primd_tests
  test(t[0], debian_python,
    args: [files(t[1]), primd_exe, meson.project_source_root(), meson.current_build_dir() / t[0]],
    suite: 'integration', env: test_env, timeout: t[2])
endforeach

test('systemd', find_program('systemd.sh'),
  args: [primd_exe, meson.project_source_root(), meson.current_build_dir() / 'systemd'],
  suite: 'integration', env: test_env, timeout: 60)

test('primload', debian_python,
  args: [files('primload-test.py'), primd_exe, primload_exe, meson.current_build_dir() / 'primload'],
  suite: 'integration', env: test_env, timeout: 120)

# Alone: its floods would cost the timing checks of tests running beside it.
test('security-transport', debian_python,
  args: [files('security-transport.py'), primd_exe, meson.project_source_root(),
    meson.current_build_dir() / 'security-transport'],
  suite: 'integration', env: test_env, timeout: 180, is_parallel: false)

test('install-libprim', find_program('install-libprim.sh'),
  args: [meson.project_build_root(), meson.project_source_root(), meson.current_build_dir()],
  suite: 'integration', env: test_env, timeout: 300)

test('include-order', debian_python,
  args: [files('include-order.py'), meson.project_source_root()],
  suite: 'integration', env: test_env, timeout: 60)

# libprim-client (clients/c) against a real primd, through its header only.
test_client = executable('test-client', 'test-client.c',
  dependencies: [harness_dep, libprim_client_dep, libprim_dep])
test('client', debian_python,
  args: [files('client-test.py'), test_client, primd_exe, meson.current_build_dir() / 'client'],
  suite: 'integration', env: test_env, timeout: 120)

# libprim-client installed into a folder of its own, then used as a program outside would.
test('client-install', find_program('client-install.sh'),
  args: [meson.project_build_root(), get_option('prefix'), get_option('libdir'),
    meson.project_version(), meson.current_build_dir() / 'client-install'],
  suite: 'integration', timeout: 120)

# libprim in a host program of a comma-decimal locale.
test_locale = executable('test-locale', 'test-locale.c', dependencies: [harness_dep, libprim_dep])
test('locale', find_program('locale-test.sh'),
  args: [test_locale, meson.project_source_root(), meson.current_build_dir()],
  suite: 'integration', env: test_env, timeout: 120)
