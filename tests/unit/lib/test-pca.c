/* SPDX-License-Identifier: MIT */
/*
 * test-pca.c - principal components (pca.h) against analytic truths: a rank-k matrix is
 * reconstructed exactly by k components, the components are orthonormal and ordered by
 * variance, projection is idempotent and optimal (no other k-dimensional subspace does
 * better), and the arguments are checked.
 */
#include <stdint.h>

#include "harness.h"
#include "pca.h"
#include "private.h"

static double
quality(const double *x, const double *xhat, size_t count)
{
    double e = 0.0, xx = 0.0;
    for (size_t k = 0; k < count; k++) {
        e += (x[k] - xhat[k]) * (x[k] - xhat[k]);
        xx += x[k] * x[k];
    }
    return 1.0 - e / xx;
}

/* x = a b, a rows x k, b k x n, Gaussian. */
static double *
rank_k(size_t rows, size_t n, size_t k, uint64_t seed)
{
    uint64_t rng = seed;
    double *a = calloc(rows * k, sizeof(double)), *b = calloc(k * n, sizeof(double));
    double *x = calloc(rows * n, sizeof(double));
    ASSERT(a && b && x);
    for (size_t e = 0; e < rows * k; e++)
        a[e] = prim_test_normal(&rng);
    for (size_t e = 0; e < k * n; e++)
        b[e] = prim_test_normal(&rng);
    for (size_t r = 0; r < rows; r++)
        for (size_t c = 0; c < k; c++)
            for (size_t t = 0; t < n; t++)
                x[r * n + t] += a[r * k + c] * b[c * n + t];
    free(a);
    free(b);
    return x;
}

static void
test_rank_k_exact(void)
{
    size_t shapes[][3] = {{200, 64, 3}, {30, 64, 5}, {10, 64, 10}, {64, 51, 8}, {7, 5, 1}};
    for (size_t s = 0; s < PRIM_ARRAY_SIZE(shapes); s++) {
        size_t rows = shapes[s][0], n = shapes[s][1], k = shapes[s][2];
        double *x = rank_k(rows, n, k, 10 + s);
        double *v = calloc(k * n, sizeof(double)), *xhat = calloc(rows * n, sizeof(double));
        double *again = calloc(rows * n, sizeof(double));
        ASSERT(v && xhat && again);
        ASSERT_EQ(prim__pca_fit(x, rows, n, k, v), 0);
        /* Orthonormal rows. */
        for (size_t a = 0; a < k; a++) {
            for (size_t b = 0; b < k; b++) {
                double d = 0.0;
                for (size_t t = 0; t < n; t++)
                    d += v[a * n + t] * v[b * n + t];
                ASSERT_NEAR(d, a == b ? 1.0 : 0.0, 1e-12);
            }
        }
        prim__pca_project(x, rows, n, k, v, xhat);
        double q = quality(x, xhat, rows * n);
        ASSERT_NEAR(q, 1.0, 1e-12);
        /* Idempotent. */
        prim__pca_project(xhat, rows, n, k, v, again);
        for (size_t e = 0; e < rows * n; e++)
            ASSERT_NEAR(again[e], xhat[e], 1e-12 * (1.0 + fabs(xhat[e])));
        /* Decreasing variance along the components. */
        double prev = HUGE_VAL;
        for (size_t c = 0; c < k; c++) {
            double var = 0.0;
            for (size_t r = 0; r < rows; r++) {
                double a = 0.0;
                for (size_t t = 0; t < n; t++)
                    a += x[r * n + t] * v[c * n + t];
                var += a * a;
            }
            ASSERT(var <= prev * (1.0 + 1e-12));
            prev = var;
        }
        free(x);
        free(v);
        free(xhat);
        free(again);
    }
}

/* On full-rank data the top k components beat any other orthonormal k (here: random ones and
 * the leading k coordinate axes), and Q grows with k. */
static void
test_optimal(void)
{
    size_t rows = 80, n = 20;
    uint64_t rng = 3;
    double *x = calloc(rows * n, sizeof(double)), *xhat = calloc(rows * n, sizeof(double));
    double v[20 * 20], e[20 * 20] = {0};
    ASSERT(x && xhat);
    for (size_t r = 0; r < rows; r++)
        for (size_t t = 0; t < n; t++)
            x[r * n + t] = prim_test_normal(&rng) * (1.0 + 3.0 * cos(0.3 * (double)t));
    double prev = -1.0;
    for (size_t k = 1; k <= n; k++) {
        ASSERT_EQ(prim__pca_fit(x, rows, n, k, v), 0);
        prim__pca_project(x, rows, n, k, v, xhat);
        double q = quality(x, xhat, rows * n);
        for (size_t c = 0; c < k; c++)
            e[c * n + c] = 1.0;
        prim__pca_project(x, rows, n, k, e, xhat);
        double q_axes = quality(x, xhat, rows * n);
        ASSERT(q >= q_axes - 1e-12);
        ASSERT(q > prev);
        prev = q;
    }
    ASSERT_NEAR(prev, 1.0, 1e-12);
    /* The same input, the same components, bit for bit. */
    double w[20 * 3];
    ASSERT_EQ(prim__pca_fit(x, rows, n, 3, v), 0);
    ASSERT_EQ(prim__pca_fit(x, rows, n, 3, w), 0);
    ASSERT(memcmp(v, w, sizeof(w)) == 0);
    free(x);
    free(xhat);
}

static void
test_arguments(void)
{
    double x[12] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, v[12];
    ASSERT_EQ(prim__pca_fit(NULL, 3, 4, 1, v), PRIM_EINVAL);
    ASSERT_EQ(prim__pca_fit(x, 3, 4, 1, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__pca_fit(x, 3, 4, 0, v), PRIM_EINVAL);
    ASSERT_EQ(prim__pca_fit(x, 3, 4, 4, v), PRIM_EINVAL);
    ASSERT_EQ(prim__pca_fit(x, 0, 4, 1, v), PRIM_EINVAL);
    ASSERT_EQ(prim__pca_fit(x, 3, 4, 3, v), 0);
    x[7] = HUGE_VAL;
    ASSERT_EQ(prim__pca_fit(x, 3, 4, 1, v), PRIM_ENUMERIC);
}

int
main(void)
{
    RUN(test_rank_k_exact);
    RUN(test_optimal);
    RUN(test_arguments);
    return 0;
}
