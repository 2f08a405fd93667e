# SPDX-License-Identifier: MIT
# The real takes (suite 'mocap'): the motion capture under ../shared/mocap next to the source
# tree, or $PRIM_MOCAP. Each program exits 77 (skipped) when there is none. The parsers' and
# the segmenter's cases on the takes (test-<module>-takes.c; their synthetic cases are the unit
# tests'), and every take through the whole import path (test-mocap.c).
mocap_tests = {
  'bvh-takes': 300,
  'acclaim-takes': 300,
  'segment-takes': 300,
  'mocap': 600,
}

foreach name, timeout : mocap_tests
  exe = executable('test-' + name, 'test-' + name + '.c', dependencies: [harness_dep, libprim_dep])
  test(name, exe, suite: 'mocap', env: test_env, timeout: timeout)
endforeach
