# SPDX-License-Identifier: MIT
project('prim', 'c',
  version: '0.2.0',
  license: 'MIT',
  meson_version: '>= 1.0.0',
  default_options: [
    'c_std=c17',
    'warning_level=3',
    'buildtype=debugoptimized',
  ])

cc = meson.get_compiler('c')

add_project_arguments(cc.get_supported_arguments([
  '-D_POSIX_C_SOURCE=200809L',
  '-Wshadow',
  '-Wstrict-prototypes',
  '-Wmissing-prototypes',
  '-Wpointer-arith',
  '-Wcast-qual',
  '-Wwrite-strings',
  '-Wdouble-promotion',
  '-Wformat=2',
  '-Wundef',
  '-Wvla',
  '-Werror=implicit-function-declaration',
  '-Werror=return-type',
  '-Werror=incompatible-pointer-types',
  '-Werror=int-conversion',
  '-Werror=array-bounds',
]), language: 'c')

# With -Dfuzzing=true (clang) the library is instrumented for coverage too; the fuzz targets
# themselves link with -fsanitize=fuzzer (tests/meson.build).
if get_option('fuzzing')
  add_project_arguments('-fsanitize=fuzzer-no-link', language: 'c')
endif

# The five dependencies the design fixes. libsvm ships no pkg-config file.
m_dep = cc.find_library('m')
threads_dep = dependency('threads')
jansson_dep = dependency('jansson')
lapacke_dep = dependency('lapacke')
svm_dep = cc.find_library('svm', has_headers: ['libsvm/svm.h'])
microhttpd_dep = dependency('libmicrohttpd')
websockets_dep = dependency('libwebsockets')

fs = import('fs')

subdir('lib')
subdir('clients')
subdir('tools')
subdir('web')
subdir('daemon')
subdir('tests')
