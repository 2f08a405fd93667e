# SPDX-License-Identifier: MIT
test_mocap = executable('test-mocap', 'test-mocap.c',
  link_with: harness,
  include_directories: harness_inc,
  dependencies: libprim_dep,
)
test('mocap', test_mocap, suite: 'integration', env: test_env, timeout: 600)

test('default-model', find_program('default-model.sh'),
  args: [prim_exe, meson.project_source_root(), meson.current_build_dir()],
  suite: 'integration', env: test_env, timeout: 900)

test('synth', find_program('synth.sh'),
  args: [prim_exe, meson.project_source_root(), meson.current_build_dir()],
  suite: 'integration', env: test_env, timeout: 600)

test_gait = executable('test-gait', 'test-gait.c',
  link_with: harness,
  include_directories: harness_inc,
  dependencies: libprim_dep,
  c_args: ['-DPRIM_SOURCE_ROOT="@0@"'.format(meson.project_source_root())],
)
test('gait', test_gait, suite: 'integration', env: test_env, timeout: 600)
