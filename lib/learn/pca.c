/* SPDX-License-Identifier: MIT */
/*
 * pca.c - principal components of time courses (pca.h), Fig. 4's synchronous baseline: the
 * anechoic model of Eq. 1 with every delay zero,
 *
 *     x_r(k) = sum_c a_rc v_c(k),   v_c orthonormal,
 *
 * fitted by the truncated SVD X = U S V^T (Eckart-Young: the top k right singular vectors
 * minimize |X - Xhat|_F^2 over all rank-k reconstructions). The SVD is LAPACK's dgesvd of
 * X^T, which is the row-major X read as column-major, so no transpose is copied and only the
 * left singular vectors of X^T (the components) are computed. Each component's sign is fixed
 * so that its largest-magnitude sample is positive, making the result independent of the
 * LAPACK build. Projection is least squares, which for orthonormal components is x V^T V.
 * xhat must not overlap x. Any thread; no global state.
 */
#include <math.h>
#include <lapacke.h>
#include <string.h>

#include "pca.h"
#include "private.h"

int
prim__pca_fit(const double *x, size_t rows, size_t n, size_t k, double *components)
{
    if (!x || !components || rows == 0 || n == 0 || k == 0)
        return PRIM_EINVAL;
    size_t mn = rows < n ? rows : n;
    if (k > mn || rows > (size_t)INT32_MAX || n > (size_t)INT32_MAX)
        return PRIM_EINVAL;
    if (n > SIZE_MAX / rows)
        return PRIM_ENOMEM;
    if (!prim__all_finite(x, rows * n))
        return PRIM_ENUMERIC;

    int status = 0;
    double *a = prim__calloc2(rows, n, sizeof(*a));
    double *s = prim__calloc(mn, sizeof(*s));
    double *u = prim__calloc2(n, mn, sizeof(*u));
    double *superb = prim__calloc(mn, sizeof(*superb));
    if (!a || !s || !u || !superb) {
        status = PRIM_ENOMEM;
        goto out;
    }
    memcpy(a, x, rows * n * sizeof(*a));
    /* a is X^T, n x rows column-major: its left singular vectors are X's right ones. */
    lapack_int info = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'S', 'N', (lapack_int)n, (lapack_int)rows, a,
                                     (lapack_int)n, s, u, (lapack_int)n, NULL, 1, superb);
    if (info == LAPACK_WORK_MEMORY_ERROR) {
        status = PRIM_ENOMEM;
        goto out;
    }
    assert(info >= 0);
    if (info > 0) {
        status = PRIM_ENUMERIC;
        goto out;
    }
    for (size_t c = 0; c < k; c++) {
        const double *v = u + c * n;
        size_t big = 0;
        for (size_t t = 1; t < n; t++)
            if (fabs(v[t]) > fabs(v[big]))
                big = t;
        double sign = v[big] < 0.0 ? -1.0 : 1.0;
        for (size_t t = 0; t < n; t++)
            components[c * n + t] = sign * v[t];
    }
out:
    free(superb);
    free(u);
    free(s);
    free(a);
    return status;
}

void
prim__pca_project(const double *x, size_t rows, size_t n, size_t k, const double *components,
                  double *xhat)
{
    assert(x && components && xhat && x != xhat);
    for (size_t r = 0; r < rows; r++) {
        const double *xr = x + r * n;
        double *out = xhat + r * n;
        memset(out, 0, n * sizeof(*out));
        for (size_t c = 0; c < k; c++) {
            const double *v = components + c * n;
            double a = 0.0;
            for (size_t t = 0; t < n; t++)
                a += xr[t] * v[t];
            for (size_t t = 0; t < n; t++)
                out[t] += a * v[t];
        }
    }
}
