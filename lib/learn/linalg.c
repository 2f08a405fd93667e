/* SPDX-License-Identifier: MIT */
/*
 * linalg.c - the fits' dense algebra (linalg.h). Every solve is LAPACK's Cholesky
 * (dpotrf/dpotri, for orders up to 64 as cholesky.c computes them, LAPACK's arithmetic
 * without its calls); singular or nearly singular normal equations fall back to the
 * eigen-decomposition's pseudo-inverse (dsyev), which still gives a minimizer. Of demixing's
 * files the only one that calls LAPACK.
 */
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "cholesky.h"
#include "lanes.h"
#include "linalg.h"
#include "private.h"

/* Eigenvalues below this fraction of the largest are dropped from a pseudo-inverse. */
#define PINV_RCOND 1e-13

/* Four partial sums: the dependency chain of one would bound the speed (and the order is
 * fixed, so results stay bit-identical run to run); the four share a vector. */
PRIM__KERNEL static double
prim__linalg_dot_kernel(const double *a, const double *b, size_t n)
{
    prim__v4d s = {0.0, 0.0, 0.0, 0.0};
    size_t k = 0;
    for (; k + 4 <= n; k += 4)
        s += PRIM__LOAD4(a + k) * PRIM__LOAD4(b + k);
    double s0 = s[0];
    for (; k < n; k++)
        s0 += a[k] * b[k];
    return (s0 + s[1]) + (s[2] + s[3]);
}

/* The kernel for the other files: they would not find its versions (see lanes.h). */
double
prim__linalg_dot(const double *a, const double *b, size_t n)
{
    return prim__linalg_dot_kernel(a, b, n);
}

size_t
prim__linalg_psd_work_size(size_t m)
{
    return m * m + 4 * m + 1;
}

/* The two steps of the inverse: LAPACK's dpotrf, then dpotri, of f (m x m, upper). */
enum cholesky_step { CHOLESKY_FACTOR, CHOLESKY_INVERT };

/* A step of f: cholesky.c's for the small ones, LAPACK's for the others. */
static lapack_int
cholesky(enum cholesky_step step, size_t m, double *f)
{
    if (m <= PRIM__CHOLESKY_MAX)
        return (lapack_int)(step == CHOLESKY_FACTOR ? prim__cholesky_factor(m, f)
                                                    : prim__cholesky_invert(m, f));
    lapack_int mi = (lapack_int)m;
    lapack_int info = step == CHOLESKY_FACTOR
                          ? LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', mi, f, mi)
                          : LAPACKE_dpotri_work(LAPACK_COL_MAJOR, 'U', mi, f, mi);
    assert(info >= 0);
    return info;
}

int
prim__linalg_psd_inverse(size_t m, double *a, double *work)
{
    lapack_int mi = (lapack_int)m;
    double *f = work;
    memcpy(f, a, m * m * sizeof(*f));
    lapack_int info = cholesky(CHOLESKY_FACTOR, m, f);
    if (info == 0) {
        double dmin = HUGE_VAL, dmax = 0.0;
        for (size_t k = 0; k < m; k++) {
            double v = f[k * m + k];
            dmin = fmin(dmin, v);
            dmax = fmax(dmax, v);
        }
        /* cond(a) = (dmax / dmin)^2 roughly; beyond 1 / PINV_RCOND use the pseudo-inverse. */
        if (dmin * dmin > PINV_RCOND * dmax * dmax) {
            info = cholesky(CHOLESKY_INVERT, m, f);
            if (info == 0) {
                for (size_t c = 0; c < m; c++)
                    for (size_t r = 0; r <= c; r++)
                        a[c * m + r] = a[r * m + c] = f[c * m + r];
                return 0;
            }
        }
    }
    memcpy(f, a, m * m * sizeof(*f));
    double *lambda = work + m * m, *ev_work = lambda + m;
    info = LAPACKE_dsyev_work(LAPACK_COL_MAJOR, 'V', 'U', mi, f, mi, lambda, ev_work,
                              (lapack_int)(3 * m + 1));
    assert(info >= 0);
    if (info > 0)
        return PRIM_ENUMERIC;
    double lmax = m > 0 ? lambda[m - 1] : 0.0;
    memset(a, 0, m * m * sizeof(*a));
    for (size_t k = 0; k < m; k++) {
        if (!(lambda[k] > PINV_RCOND * lmax) || !(lambda[k] > 0.0))
            continue;
        const double *v = f + k * m;
        double inv = 1.0 / lambda[k];
        for (size_t c = 0; c < m; c++)
            for (size_t r = 0; r < m; r++)
                a[c * m + r] += inv * v[r] * v[c];
    }
    return 0;
}

void
prim__linalg_sym_mul(size_t m, const double *a, const double *x, double *y)
{
    for (size_t r = 0; r < m; r++)
        y[r] = prim__linalg_dot_kernel(a + r * m, x, m);
}

void
prim__linalg_gram(const double *a, const double *b, const size_t *rows, size_t m, size_t n,
                  double *G)
{
    for (size_t q = 0; q < m; q++) {
        const double *aq = a + (rows ? rows[q] : q) * n;
        for (size_t r = 0; r <= q; r++)
            G[q * m + r] = G[r * m + q] =
                prim__linalg_dot_kernel(aq, b + (rows ? rows[r] : r) * n, n);
    }
}

void
prim__linalg_mat_mul(size_t m, const double *a, const double *b, double *out)
{
    for (size_t q = 0; q < m; q++) {
        for (size_t r = 0; r < m; r++) {
            double v = 0.0;
            for (size_t t = 0; t < m; t++)
                v += a[q * m + t] * b[t * m + r];
            out[q * m + r] = v;
        }
    }
}

double
prim__linalg_trace(const double *a, size_t n)
{
    double tr = 0.0;
    for (size_t k = 0; k < n; k++)
        tr += a[k * n + k];
    return tr;
}

int
prim__linalg_sym_eigen(char uplo, size_t n, double *a, double *lambda)
{
    lapack_int info =
        LAPACKE_dsyevd(LAPACK_COL_MAJOR, 'V', uplo, (lapack_int)n, a, (lapack_int)n, lambda);
    if (info == LAPACK_WORK_MEMORY_ERROR)
        return PRIM_ENOMEM;
    assert(info >= 0);
    return info > 0 ? PRIM_ENUMERIC : 0;
}
