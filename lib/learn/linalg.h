/* SPDX-License-Identifier: MIT */
/*
 * linalg.h - the small dense algebra of demixing's least squares: dot products in a fixed
 * order, Grams of delayed sources, small products, and the inverse of a symmetric positive
 * semi-definite matrix that still gives a minimizer when the matrix is singular. Row-major
 * m x m matrices unless said otherwise. Pure functions of their arguments; any thread.
 */
#ifndef PRIM_LINALG_H
#define PRIM_LINALG_H

#include <stddef.h>

/* <a, b> over n: four partial sums, so the order and with it the bits are always the same. */
double prim__linalg_dot(const double *a, const double *b, size_t n);

/* y += a x over n. */
static inline void
prim__linalg_axpy(double a, const double *x, double *y, size_t n)
{
    for (size_t k = 0; k < n; k++)
        y[k] += a * x[k];
}

/* y = a x, a m x m symmetric. */
void prim__linalg_sym_mul(size_t m, const double *a, const double *x, double *y);

/*
 * G[q m + r] = G[r m + q] = <a_q, b_r> for r <= q < m, with a_q = a + rows[q] n and b_r =
 * b + rows[r] n (rows NULL: rows q and r): the Gram of the rows when a is b, else the
 * symmetric A C A^T of the rows of a and b = C a, the lower triangle's products written to
 * both triangles.
 */
void prim__linalg_gram(const double *a, const double *b, const size_t *rows, size_t m, size_t n,
                       double *G);

/* out = a b, all m x m. */
void prim__linalg_mat_mul(size_t m, const double *a, const double *b, double *out);

/* The trace of the n x n a. */
double prim__linalg_trace(const double *a, size_t n);

/*
 * The eigen-decomposition of the n x n symmetric a (column-major, its triangle uplo) by
 * LAPACK's dsyevd: the eigenvectors into a's columns, their eigenvalues ascending into
 * lambda. Returns 0, PRIM_ENUMERIC or PRIM_ENOMEM.
 */
int prim__linalg_sym_eigen(char uplo, size_t n, double *a, double *lambda);

/* Scratch doubles prim__linalg_psd_inverse needs for an m x m matrix. */
size_t prim__linalg_psd_work_size(size_t m);

/*
 * a (m x m, symmetric) <- its inverse by Cholesky, or when it is singular or nearly so its
 * eigen-decomposition's pseudo-inverse, which keeps least squares solutions exact minimizers.
 * work: prim__linalg_psd_work_size(m) doubles. Returns 0 or PRIM_ENUMERIC.
 */
int prim__linalg_psd_inverse(size_t m, double *a, double *work);

#endif /* PRIM_LINALG_H */
