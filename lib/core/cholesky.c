/* SPDX-License-Identifier: MIT */
/*
 * cholesky.c - the Cholesky factor and inverse of a small SPD matrix (cholesky.h), the way
 * reference LAPACK 3.x computes them for orders below its block size of 64:
 *
 *   dpotrf -> dpotrf2: recursive, A11 = U11^T U11 of the first n / 2, then U12 = U11^-T A12
 *             (dtrsm), A22 - U12^T U12 (dsyrk), and the rest the same way;
 *   dpotri -> dtrtri (a zero on the diagonal is info) -> dtrti2: U^-1 column by column
 *             (dtrmv, dscal); then dlauum -> dlauu2: U^-1 U^-T row by row (ddot, dgemv).
 *
 * Every loop below is the reference BLAS loop those routines call, in its order (sums left
 * to right from zero, alpha and beta of 1 and -1 dropped where they change no bit, dtrmv's
 * skip of zero entries kept), and C in ISO mode contracts nothing into fused multiply-adds,
 * so the results are LAPACK's to the bit where LAPACK is the reference one. Indices 0-based,
 * A(i, j) = a[i + j n].
 */
#include <math.h>

#include "cholesky.h"

#define A(i, j) a[(i) + (j)*lda]

/* dtrsm('L', 'U', 'T', 'N', m, n, 1, A, lda, B, lda): B = A^-T B, A upper. */
static void
trsm_upper_t(size_t m, size_t n, const double *a, size_t lda, double *b)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i < m; i++) {
            double temp = b[i + j * lda];
            for (size_t k = 0; k < i; k++)
                temp = temp - A(k, i) * b[k + j * lda];
            b[i + j * lda] = temp / A(i, i);
        }
}

/* dsyrk('U', 'T', n, k, -1, A, lda, 1, C, lda): C = C - A^T A, upper triangle. */
static void
syrk_upper_t_minus(size_t n, size_t k, const double *a, size_t lda, double *c)
{
    for (size_t j = 0; j < n; j++)
        for (size_t i = 0; i <= j; i++) {
            double temp = 0.0;
            for (size_t l = 0; l < k; l++)
                temp = temp + A(l, i) * A(l, j);
            c[i + j * lda] = -temp + c[i + j * lda];
        }
}

/* dpotrf2('U', n, A, lda). */
static size_t
potrf2_upper(size_t n, double *a, size_t lda)
{
    if (n == 0)
        return 0;
    if (n == 1) {
        if (a[0] <= 0.0 || isnan(a[0]))
            return 1;
        a[0] = sqrt(a[0]);
        return 0;
    }
    size_t n1 = n / 2, n2 = n - n1;
    size_t info = potrf2_upper(n1, a, lda);
    if (info != 0)
        return info;
    trsm_upper_t(n1, n2, a, lda, a + n1 * lda);
    syrk_upper_t_minus(n2, n1, a + n1 * lda, lda, a + n1 + n1 * lda);
    info = potrf2_upper(n2, a + n1 + n1 * lda, lda);
    return info != 0 ? info + n1 : 0;
}

size_t
prim__cholesky_factor(size_t n, double *a)
{
    return potrf2_upper(n, a, n);
}

/* dtrmv('U', 'N', 'N', n, A, lda, x, 1): x = A x, A upper. */
static void
trmv_upper(size_t n, const double *a, size_t lda, double *x)
{
    for (size_t j = 0; j < n; j++) {
        if (x[j] == 0.0)
            continue;
        double temp = x[j];
        for (size_t i = 0; i < j; i++)
            x[i] = x[i] + temp * A(i, j);
        x[j] = x[j] * A(j, j);
    }
}

size_t
prim__cholesky_invert(size_t n, double *a)
{
    size_t lda = n;
    /* dtrtri: a zero on the diagonal is info; then dtrti2. */
    for (size_t i = 0; i < n; i++)
        if (A(i, i) == 0.0)
            return i + 1;
    for (size_t j = 0; j < n; j++) {
        A(j, j) = 1.0 / A(j, j);
        double ajj = -A(j, j);
        trmv_upper(j, a, lda, &A(0, j));
        for (size_t i = 0; i < j; i++) /* dscal */
            A(i, j) = ajj * A(i, j);
    }
    /* dlauu2: row i of U^-1 U^-T. */
    for (size_t i = 0; i < n; i++) {
        double aii = A(i, i);
        if (i + 1 == n) {
            for (size_t r = 0; r <= i; r++) /* dscal */
                A(r, i) = aii * A(r, i);
            break;
        }
        double dtemp = 0.0; /* ddot along row i */
        for (size_t k = i; k < n; k++)
            dtemp = dtemp + A(i, k) * A(i, k);
        A(i, i) = dtemp;
        if (i == 0)
            continue; /* dgemv with no rows returns at once */
        /* dgemv('N', i, n - i - 1, 1, A(0, i + 1), lda, row i from i + 1, aii, column i, 1) */
        if (aii == 0.0)
            for (size_t r = 0; r < i; r++)
                A(r, i) = 0.0;
        else
            for (size_t r = 0; r < i; r++)
                A(r, i) = aii * A(r, i);
        for (size_t c = i + 1; c < n; c++) {
            double temp = A(i, c);
            for (size_t r = 0; r < i; r++)
                A(r, i) = A(r, i) + temp * A(r, c);
        }
    }
    return 0;
}
