# SPDX-License-Identifier: MIT
# Benchmarks print figures; they are built, never run as tests.
executable('bench-import', 'bench-import.c', dependencies: [harness_dep, libprim_dep])
executable('bench-demix', 'bench-demix.c', dependencies: [harness_dep, libprim_dep])
executable('bench-source-table', 'bench-source-table.c', dependencies: [harness_dep, libprim_dep])
executable('bench-frames', 'bench-frames.c', dependencies: [harness_dep, primd_dep])
