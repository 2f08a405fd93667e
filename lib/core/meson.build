# SPDX-License-Identifier: MIT
# core: what every other part uses: errors, the library's version and prim_free, quaternions,
# small Cholesky solves, writing a file whole, the text lexer with its locale-free numbers.
libprim_sources += files(
  'cholesky.c',
  'error.c',
  'file.c',
  'lexer.c',
  'library.c',
  'quat.c',
)
