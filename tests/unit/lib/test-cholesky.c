/* SPDX-License-Identifier: MIT */
/*
 * test-cholesky.c - the small Cholesky factor and inverse (cholesky.h) against analytic
 * truths (a 2 x 2 factor and inverse, a diagonal matrix), dpotrf's info for matrices that are
 * not positive definite, and LAPACK itself on random Grams of every order to 16: the same
 * factor and inverse to rounding (to the bit where LAPACK is the reference one, which the
 * shipped model's byte-for-byte retraining also shows).
 */
#include <lapacke.h>
#include <stdint.h>

#include "cholesky.h"
#include "harness.h"

static void
test_two_by_two(void)
{
    /* [4 2; 2 3] = U^T U with U = [2 1; 0 sqrt 2]; its inverse [3 -2; -2 4] / 8. */
    double a[4] = {4.0, 2.0, 2.0, 3.0};
    ASSERT_EQ(prim__cholesky_factor(2, a), 0);
    ASSERT_NEAR(a[0], 2.0, 0.0);
    ASSERT_NEAR(a[2], 1.0, 0.0);
    ASSERT_NEAR(a[3], sqrt(2.0), 1e-15);
    ASSERT_NEAR(a[1], 2.0, 0.0); /* the lower triangle is left alone */
    ASSERT_EQ(prim__cholesky_invert(2, a), 0);
    ASSERT_NEAR(a[0], 3.0 / 8.0, 1e-15);
    ASSERT_NEAR(a[2], -2.0 / 8.0, 1e-15);
    ASSERT_NEAR(a[3], 4.0 / 8.0, 1e-15);
}

static void
test_diagonal(void)
{
    double a[9] = {4.0, 0.0, 0.0, 0.0, 9.0, 0.0, 0.0, 0.0, 0.25};
    ASSERT_EQ(prim__cholesky_factor(3, a), 0);
    ASSERT_EQ(prim__cholesky_invert(3, a), 0);
    ASSERT_NEAR(a[0], 0.25, 0.0);
    ASSERT_NEAR(a[4], 1.0 / 9.0, 1e-16);
    ASSERT_NEAR(a[8], 4.0, 0.0);
    ASSERT_NEAR(a[3], 0.0, 0.0);
    ASSERT_NEAR(a[6], 0.0, 0.0);
    ASSERT_NEAR(a[7], 0.0, 0.0);
}

static void
test_not_positive_definite(void)
{
    /* Leading minors 1, 1 - 4 < 0: info 2, as dpotrf says. */
    double a[4] = {1.0, 2.0, 2.0, 1.0};
    ASSERT_EQ(prim__cholesky_factor(2, a), 2);
    double b[9] = {2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0};
    ASSERT_EQ(prim__cholesky_factor(3, b), 3);
    double c[1] = {(double)NAN};
    ASSERT_EQ(prim__cholesky_factor(1, c), 1);
    /* A zero on the factor's diagonal: dpotri's info. */
    double u[4] = {1.0, 0.0, 5.0, 0.0};
    ASSERT_EQ(prim__cholesky_invert(2, u), 2);
}

static void
test_like_lapack(void)
{
    uint64_t rng = 7;
    double g[16 * 16], a[16 * 16], b[16 * 16], x[20 * 16];
    for (int t = 0; t < 2000; t++) {
        size_t n = 1 + (size_t)t % 16, k = n + (size_t)t % 4;
        for (size_t e = 0; e < k * n; e++)
            x[e] = prim_test_normal(&rng);
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < n; j++) {
                double s = 0.0;
                for (size_t l = 0; l < k; l++)
                    s += x[l * n + i] * x[l * n + j];
                g[i + j * n] = s;
            }
        memcpy(a, g, n * n * sizeof(double));
        memcpy(b, g, n * n * sizeof(double));
        lapack_int info =
            LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'U', (lapack_int)n, a, (lapack_int)n);
        ASSERT_EQ(prim__cholesky_factor(n, b), info);
        ASSERT_EQ(info, 0);
        for (size_t e = 0; e < n * n; e++)
            ASSERT_NEAR(b[e], a[e], 1e-12 * (1.0 + fabs(a[e])));
        info = LAPACKE_dpotri_work(LAPACK_COL_MAJOR, 'U', (lapack_int)n, a, (lapack_int)n);
        ASSERT_EQ(prim__cholesky_invert(n, b), info);
        for (size_t e = 0; e < n * n; e++)
            ASSERT_NEAR(b[e], a[e], 1e-9 * (1.0 + fabs(a[e])));
    }
}

int
main(void)
{
    RUN(test_two_by_two);
    RUN(test_diagonal);
    RUN(test_not_positive_definite);
    RUN(test_like_lapack);
    return 0;
}
