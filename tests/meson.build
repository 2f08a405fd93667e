# SPDX-License-Identifier: MIT
test_env = environment()
test_env.set('PRIM_SOURCE_ROOT', meson.project_source_root())

# harness.c: the tests' shared helpers (harness.h); segment-check.c: the invariants every
# segmentation keeps, for the segmenter's synthetic cases and its real takes alike;
# take-check.c: a take's joints for the importers' tests, synthetic and real; clip-fixture.c:
# the writers' synthetic clip (BVH and glTF); walker.c:
# the synthetic actor whose walks and reaches the segmenter cuts and the trainer learns from.
# A program built with harness_dep links it, includes harness.h and has PRIM_SOURCE_ROOT and
# PRIM_TEST_DATA (tests/data).
harness_args = ['-DPRIM_SOURCE_ROOT="@0@"'.format(meson.project_source_root()),
  '-DPRIM_TEST_DATA="@0@"'.format(meson.current_source_dir() / 'data')]
harness = static_library('harness', 'harness.c', 'clip-fixture.c', 'segment-check.c', 'take-check.c',
  'walker.c',
  c_args: harness_args,
  dependencies: libprim_dep,
)
harness_dep = declare_dependency(link_with: harness, include_directories: include_directories('.'),
  compile_args: harness_args)

# Unit tests: tests/unit/lib/test-<module>.c mirror lib/'s files; tests/unit/daemon/,
# tests/unit/clients/ and tests/unit/tools/ hold the daemon's, the client library's and the
# tools'. They read what is in the tree (tests/data, cases made in memory or written to
# $TMPDIR, like train's synthetic takes; the parsers' and the segmenter's cases on the real
# takes are tests/mocap/'s), but for runtime, agent and quality, which train a model of their
# own on the ACCAD takes (prim_test_trained_model()) and are skipped without them.
unit_tests = [
  'acclaim',
  'cholesky',
  'quat',
  'bvh',
  'gltf',
  'clip',
  'lexer',
  'retarget',
  'demix',
  'pca',
  'segment',
  'svr',
  'lwlr',
  'model',
  'hopf',
  'source-table',
  'signals',
  'planner',
  'runtime',
  'agent',
  'quality',
  'error',
  'train',
]

# Those that train a model first (runtime, agent and quality on the ACCAD takes, train on its
# synthetic takes, twice): they start first, and have the time training takes under the
# sanitizers.
unit_training = {'runtime': 600, 'agent': 600, 'quality': 600, 'train': 600}

foreach name : unit_tests
  exe = executable('test-' + name, 'unit/lib/test-' + name + '.c',
    dependencies: [harness_dep, libprim_dep])
  test(name, exe, suite: 'unit', env: test_env, timeout: unit_training.get(name, 300),
    priority: name in unit_training ? 1 : 0)
endforeach

# The daemon's and the client library's parts, tests/unit/daemon/ and tests/unit/clients/:
# [source, dependency, timeout in s].
parts_unit_tests = {
  # The daemon's configuration (daemon/config.c).
  'config': ['daemon/test-config.c', primd_dep, 60],
  # The daemon's float32 numbers for JSON frames (daemon/number.c).
  'number': ['daemon/test-number.c', primd_dep, 120],
  # Clients' addresses as primd's per-address limits group them (daemon/address.c).
  'address': ['daemon/test-address.c', primd_dep, 60],
  # libprim-client's WebSocket framing (clients/c/ws.c).
  'client-ws': ['clients/test-client-ws.c', prim_client_internal_dep, 60],
  # libprim-client's decoding of the server's messages (clients/c/frame.c, message.c).
  'client-messages': ['clients/test-client-messages.c', prim_client_internal_dep, 60],
}
foreach name, t : parts_unit_tests
  exe = executable('test-' + name, 'unit/' + t[0], dependencies: [harness_dep, t[1]])
  test(name, exe, suite: 'unit', env: test_env, timeout: t[2])
endforeach

# The tools' pure functions, tests/unit/tools/test-<file>.c: prim's argument parsing
# (tools/options.c) and primload's command line (tools/primload/options.c).
tools_unit_tests = {
  'tool-options': ['options', prim_tool_dep],
  'primload-options': ['primload-options', primload_dep],
}
foreach name, t : tools_unit_tests
  exe = executable('test-' + name, 'unit/tools/test-' + t[0] + '.c',
    dependencies: [harness_dep, t[1]])
  test(name, exe, suite: 'unit', env: test_env, timeout: 60)
endforeach

# Fuzz targets: tests/fuzz/fuzz-<parser>.c defines LLVMFuzzerTestOneInput. Every build
# replays its corpus (the parser's valid and invalid test data plus tests/fuzz/corpus/<parser>)
# with a plain main; -Dfuzzing=true with clang also builds the libFuzzer binaries.
fuzz_targets = {
  'model': [meson.current_source_dir() / 'fuzz/corpus/model'],
  'acclaim': [meson.current_source_dir() / 'data/valid/acclaim', meson.current_source_dir() / 'data/invalid/acclaim',
    meson.current_source_dir() / 'fuzz/corpus/acclaim'],
  'bvh': [meson.current_source_dir() / 'data/valid/bvh', meson.current_source_dir() / 'data/invalid/bvh'],
  'proto': [meson.project_source_root() / 'proto/examples', meson.project_source_root() / 'proto/examples/invalid',
    meson.current_source_dir() / 'fuzz/corpus/proto'],
  'client': [meson.project_source_root() / 'proto/examples', meson.project_source_root() / 'proto/examples/invalid',
    meson.current_source_dir() / 'fuzz/corpus/client'],
}
fuzz_deps = {'proto': primd_dep, 'client': prim_client_internal_dep}

foreach name, corpus : fuzz_targets
  fuzz_dep = fuzz_deps.get(name, libprim_dep)
  replay = executable('fuzz-' + name + '-replay',
    'fuzz/fuzz-' + name + '.c', 'fuzz/replay.c',
    dependencies: fuzz_dep,
  )
  test('fuzz-' + name, replay, args: corpus, suite: 'fuzz', timeout: 300)
  if get_option('fuzzing')
    executable('fuzz-' + name, 'fuzz/fuzz-' + name + '.c',
      dependencies: fuzz_dep,
      c_args: ['-fsanitize=fuzzer'],
      link_args: ['-fsanitize=fuzzer'],
    )
  endif
endforeach

# The real takes of ../shared/mocap: suite 'mocap', skipped without them (tests/mocap/).
subdir('mocap')
subdir('integration')
subdir('interop')
subdir('bench')
subdir('e2e')
