/* SPDX-License-Identifier: MIT */
/*
 * cholesky.h - the Cholesky factor and inverse of a small symmetric positive definite
 * matrix, computed operation for operation as reference LAPACK's dpotrf and dpotri compute
 * them (with the reference BLAS), without their cost of calling: demixing inverts hundreds
 * of millions of Grams of 1 to 16 delayed sources, where a 5 x 5 inverse through LAPACKE
 * spent most of its time in ilaenv, lsame and the recursion's calls. Column-major, upper
 * triangle, leading dimension n. Any thread; no global state.
 */
#ifndef PRIM_CHOLESKY_H
#define PRIM_CHOLESKY_H

#include <stddef.h>

/* Up to this order: reference LAPACK's block size, below which it runs the unblocked code
 * these functions follow. */
#define PRIM__CHOLESKY_MAX 64

/*
 * a = U^T U: U into the upper triangle of a (n x n, n <= PRIM__CHOLESKY_MAX), the lower left
 * as it was. Returns 0, or k > 0 when the leading minor of order k is not positive definite
 * (dpotrf's info; a is then partly overwritten).
 */
size_t prim__cholesky_factor(size_t n, double *a);

/*
 * From U (prim__cholesky_factor's), the upper triangle of a^-1 = U^-1 U^-T into the upper
 * triangle of a. Returns 0, or k > 0 when U's k-th diagonal element is 0 (dpotri's info).
 */
size_t prim__cholesky_invert(size_t n, double *a);

#endif /* PRIM_CHOLESKY_H */
