# SPDX-License-Identifier: MIT
# libprim in five folders, each using only those before it (tests/integration/include-order.py
# checks it): core, import, learn, model, synth; one library of them all.
libprim_sources = []
libprim_folders = ['core', 'import', 'learn', 'model', 'synth']
foreach folder : libprim_folders
  subdir(folder)
endforeach

libprim_inc = include_directories('include', libprim_folders)

# prim.h's version macros are the project's version.
prim_h = fs.read('include/prim.h')
foreach part : [['MAJOR', 0], ['MINOR', 1], ['PATCH', 2]]
  want = '#define PRIM_VERSION_@0@ @1@\n'.format(part[0], meson.project_version().split('.')[part[1]])
  if not prim_h.contains(want)
    error('lib/include/prim.h: expected "@0@" (the project version is @1@)'.format(want.strip(), meson.project_version()))
  endif
endforeach
if not prim_h.contains('#define PRIM_VERSION "@0@"\n'.format(meson.project_version()))
  error('lib/include/prim.h: expected PRIM_VERSION "@0@"'.format(meson.project_version()))
endif

# Every object is built with hidden symbols: the shared library exports prim.h's PRIM_API
# functions only, and the static one (for the tools and the tests, which use the internals)
# is the same code. At -O3: gcc then vectorizes the per-frame loops over the 51 signals, fewer
# instructions an agent-frame than at -O2 (tests/bench/README.md); no fast-math, so the model
# and every synthesized frame are the same bits at either level.
libprim = static_library('prim', libprim_sources,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
  override_options: ['optimization=3'],
  gnu_symbol_visibility: 'hidden',
)

# What `meson install` gives a second program: libprim.so, prim.h and prim.pc.
libprim_shared = shared_library('prim',
  link_whole: libprim,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
  version: meson.project_version(),
  soversion: meson.project_version().split('.')[0],
  install: true,
)
install_headers('include/prim.h')
import('pkgconfig').generate(libprim_shared,
  name: 'prim',
  description: 'Movement primitives learned from motion capture; walking and reaching synthesized from them',
)

# Tests link the same objects and may include the internal headers.
libprim_dep = declare_dependency(
  link_with: libprim,
  include_directories: libprim_inc,
  dependencies: [m_dep, threads_dep, lapacke_dep, svm_dep, jansson_dep],
)
