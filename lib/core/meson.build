# SPDX-License-Identifier: MIT
# core: what every other part uses: errors, the library's version and prim_free, quaternions,
# small Cholesky solves, writing a file whole, the text lexer, numbers in the C locale, the
# random number generator.
libprim_sources += files(
  'action.c',
  'c_numbers.c',
  'cholesky.c',
  'error.c',
  'file.c',
  'lexer.c',
  'library.c',
  'quat.c',
  'random.c',
)
