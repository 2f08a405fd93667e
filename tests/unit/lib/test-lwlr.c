/* SPDX-License-Identifier: MIT */
/*
 * test-lwlr.c - locally weighted linear regression against analytic truths: exactly linear
 * data is reproduced at every bandwidth, in one, two and three inputs; leave-one-out picks a
 * bandwidth that beats both ends of the ladder on a noisy nonlinear function; one sample is
 * a constant; queries far from the data stay finite; a model rebuilt from its numbers
 * evaluates to the same bits; bad arguments are refused.
 */
#include <stdint.h>

#include "harness.h"
#include "lwlr.h"
#include "private.h"

/* A deterministic uniform in [0, 1): the tests must not depend on rand(). */
static double
uniform(uint64_t *state)
{
    *state = *state * UINT64_C(6364136223846793005) + UINT64_C(1442695040888963407);
    return (double)(*state >> 11) * 0x1.0p-53;
}

/* y_o = a_o + sum_k b_ok x_k, for output o. */
static double
linear(size_t o, const double *x, size_t d_in)
{
    double v = 0.3 - 0.7 * (double)o;
    for (size_t k = 0; k < d_in; k++)
        v += (0.5 + (double)k - 0.25 * (double)o) * x[k];
    return v;
}

/*
 * Exactly linear data is reproduced exactly at every bandwidth whose neighbourhoods hold
 * d_in + 1 samples with weight (h from a third of the sample spacing up to a global fit):
 * the intercept is free and the ridge (1e-10 of the inputs' variance) shrinks slopes by
 * ridge / spread^2 only. Narrower bandwidths leave one sample with the weight, and the fit
 * degrades towards it; that is checked to stay finite and near the data.
 */
static void
test_linear_exact(void)
{
    /* Step-parameter-like inputs: length 0.3..0.9 m, duration 0.4..1.2 s, height 0.6..1.4 m;
     * jittered grids of 40, 12 x 12 and 6 x 6 x 6 samples. */
    const double lo[3] = {0.3, 0.4, 0.6}, span[3] = {0.6, 0.8, 0.8};
    const size_t per_axis[4] = {0, 40, 12, 6};
    enum { D_OUT = 4, MAX_N = 216 };
    static double x[MAX_N * 3], y[MAX_N * D_OUT];
    const double ladder[] = {0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4, 12.8};
    for (size_t d_in = 1; d_in <= 3; d_in++) {
        size_t n = 1;
        for (size_t k = 0; k < d_in; k++)
            n *= per_axis[d_in];
        uint64_t rng = 42 + d_in;
        for (size_t i = 0; i < n; i++) {
            size_t rest = i;
            for (size_t k = 0; k < d_in; k++) {
                double cell = (double)(rest % per_axis[d_in]);
                rest /= per_axis[d_in];
                x[i * d_in + k] = lo[k] + span[k] * (cell + uniform(&rng)) / per_axis[d_in];
            }
            for (size_t o = 0; o < D_OUT; o++)
                y[i * D_OUT + o] = linear(o, &x[i * d_in], d_in);
        }
        /* Spacing in standard deviations: a uniform spread's range is sqrt(12) sd. */
        double spacing = sqrt(12.0) / (double)per_axis[d_in];
        double worst = 0.0, worst_narrow = 0.0;
        for (size_t b = 0; b < PRIM_ARRAY_SIZE(ladder); b++) {
            bool resolved = ladder[b] >= spacing;
            struct prim__lwlr m;
            double loo;
            ASSERT_EQ(prim__lwlr_fit(x, y, n, d_in, D_OUT, &ladder[b], 1, &m, &loo), 0);
            ASSERT(m.bandwidth == ladder[b]);
            if (resolved)
                ASSERT(loo < 1e-8);
            /* At the samples, between them, and a little outside their box. */
            for (size_t t = 0; t < 300; t++) {
                double q[3] = {0}, out[D_OUT];
                for (size_t k = 0; k < d_in; k++)
                    q[k] = lo[k] - 0.1 * span[k] + 1.2 * span[k] * uniform(&rng);
                if (t < n && t < 50)
                    memcpy(q, &x[t * d_in], d_in * sizeof(double));
                ASSERT_EQ(prim__lwlr_eval(&m, q, out), 0);
                for (size_t o = 0; o < D_OUT; o++) {
                    double e = fabs(out[o] - linear(o, q, d_in));
                    if (resolved) {
                        worst = fmax(worst, e);
                        ASSERT(e < 1e-7);
                    } else {
                        /* Towards the nearest samples: off by about slope x distance. */
                        worst_narrow = fmax(worst_narrow, e);
                        ASSERT(e < 2.0);
                    }
                }
            }
            prim__lwlr_fini(&m);
        }
        /* With the default ladder every bandwidth fits; the widest wins the tie. */
        struct prim__lwlr global;
        ASSERT_EQ(prim__lwlr_fit(x, y, n, d_in, D_OUT, NULL, 0, &global, NULL), 0);
        ASSERT(global.bandwidth == 12.8);
        prim__lwlr_fini(&global);
        fprintf(stderr,
                "   d_in %zu, n %zu: worst error on linear data %.2e for h >= %.2f sd"
                " (%.2e below)\n",
                d_in, n, worst, spacing, worst_narrow);
    }
}

static double
wiggly(const double *x)
{
    return sin(3.0 * x[0]) + 0.5 * cos(2.0 * x[1]);
}

/* Held-out RMSE against the noiseless function on a grid. */
static double
grid_rmse(const struct prim__lwlr *m)
{
    double se = 0.0;
    int count = 0;
    for (int i = 0; i < 25; i++) {
        for (int j = 0; j < 25; j++) {
            double q[2] = {0.1 + 1.8 * i / 24.0, 0.1 + 1.8 * j / 24.0}, out;
            ASSERT_EQ(prim__lwlr_eval(m, q, &out), 0);
            se += (out - wiggly(q)) * (out - wiggly(q));
            count++;
        }
    }
    return sqrt(se / count);
}

static void
test_loo_bandwidth(void)
{
    enum { N = 150 };
    double x[N * 2], y[N];
    uint64_t rng = 7;
    for (size_t i = 0; i < N; i++) {
        x[2 * i] = 2.0 * uniform(&rng);
        x[2 * i + 1] = 2.0 * uniform(&rng);
        y[i] = wiggly(&x[2 * i]) + 0.2 * (uniform(&rng) - 0.5);
    }
    struct prim__lwlr m, lo, hi;
    double loo, loo_lo, loo_hi;
    ASSERT_EQ(prim__lwlr_fit(x, y, N, 2, 1, NULL, 0, &m, &loo), 0);
    const double narrow = 0.1, wide = 12.8;
    ASSERT_EQ(prim__lwlr_fit(x, y, N, 2, 1, &narrow, 1, &lo, &loo_lo), 0);
    ASSERT_EQ(prim__lwlr_fit(x, y, N, 2, 1, &wide, 1, &hi, &loo_hi), 0);
    double e = grid_rmse(&m), e_lo = grid_rmse(&lo), e_hi = grid_rmse(&hi);
    fprintf(stderr, "   h %.3g: loo %.4f, held-out %.4f; h %.3g: %.4f, %.4f; h %.3g: %.4f, %.4f\n",
            m.bandwidth, loo, e, narrow, loo_lo, e_lo, wide, loo_hi, e_hi);
    ASSERT(m.bandwidth > narrow && m.bandwidth < wide);
    ASSERT(loo < loo_lo && loo < loo_hi);
    ASSERT(e < e_lo && e < e_hi);
    /* The noise is uniform with sd 0.058; the fit's error is below it. */
    ASSERT(e < 0.058);
    prim__lwlr_fini(&hi);
    prim__lwlr_fini(&lo);
    prim__lwlr_fini(&m);
}

static void
test_one_sample(void)
{
    const double x[2] = {0.5, 0.8}, y[3] = {1.0, -2.0, 0.25};
    struct prim__lwlr m;
    double loo = 0.0;
    ASSERT_EQ(prim__lwlr_fit(x, y, 1, 2, 3, NULL, 0, &m, &loo), 0);
    ASSERT(isnan(loo));
    ASSERT(m.scale[0] == 1.0 && m.scale[1] == 1.0);
    const double qs[][2] = {{0.5, 0.8}, {0.0, 0.0}, {10.0, -3.0}, {1e9, 1e9}};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(qs); i++) {
        double out[3];
        ASSERT_EQ(prim__lwlr_eval(&m, qs[i], out), 0);
        for (int o = 0; o < 3; o++)
            ASSERT_NEAR(out[o], y[o], 1e-12);
    }
    prim__lwlr_fini(&m);

    /* Two samples at one input: their mean, with LOO leaving the other. */
    const double x2[2] = {0.4, 0.4}, y2[2] = {1.0, 3.0};
    ASSERT_EQ(prim__lwlr_fit(x2, y2, 2, 1, 1, NULL, 0, &m, &loo), 0);
    ASSERT_NEAR(loo, 2.0, 1e-12);
    double out;
    const double q = 0.9;
    ASSERT_EQ(prim__lwlr_eval(&m, &q, &out), 0);
    ASSERT_NEAR(out, 2.0, 1e-12);
    prim__lwlr_fini(&m);
}

/*
 * A neighbourhood that determines no slope in some direction (inputs on a line in 2-D)
 * degrades to the weighted mean across it instead of failing; far queries stay finite.
 */
static void
test_degenerate_and_far(void)
{
    enum { N = 12 };
    double x[N * 2], y[N * 2];
    for (size_t i = 0; i < N; i++) {
        x[2 * i] = 0.1 * (double)i;
        x[2 * i + 1] = 0.5 + 0.2 * (double)i; /* collinear */
        y[2 * i] = 2.0 * x[2 * i] + 1.0;
        y[2 * i + 1] = sin(5.0 * x[2 * i]);
    }
    struct prim__lwlr m;
    ASSERT_EQ(prim__lwlr_fit(x, y, N, 2, 2, NULL, 0, &m, NULL), 0);
    double out[2];
    /* Off the line: the fit along the line, nothing across it. */
    const double q[2] = {0.55, 1.6 + 0.7};
    ASSERT_EQ(prim__lwlr_eval(&m, q, out), 0);
    ASSERT(isfinite(out[0]) && isfinite(out[1]));
    ASSERT(fabs(out[0]) < 10.0);

    const double far[][2] = {{1e3, -1e3}, {-1e8, 3.0}, {1e12, 1e12}, {-1e150, 1e150}};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(far); i++) {
        int status = prim__lwlr_eval(&m, far[i], out);
        if (status == 0) {
            ASSERT(isfinite(out[0]) && isfinite(out[1]));
        } else {
            ASSERT_EQ(status, PRIM_ENUMERIC);
        }
    }
    /* Far enough that one sample has all the weight: its value. */
    ASSERT_EQ(prim__lwlr_eval(&m, far[2], out), 0);
    ASSERT_NEAR(out[0], y[2 * (N - 1)], 1e-9);
    ASSERT_NEAR(out[1], y[2 * (N - 1) + 1], 1e-9);
    prim__lwlr_fini(&m);

    /* The same in 1-D and 3-D, from a fitted nonlinear model. */
    for (size_t d_in = 1; d_in <= 3; d_in += 2) {
        double xs[20 * 3], ys[20];
        uint64_t rng = 99;
        for (size_t i = 0; i < 20; i++) {
            for (size_t k = 0; k < d_in; k++)
                xs[i * d_in + k] = uniform(&rng);
            ys[i] = exp(xs[i * d_in]) + (d_in > 1 ? xs[i * d_in + 2] * xs[i * d_in + 1] : 0.0);
        }
        ASSERT_EQ(prim__lwlr_fit(xs, ys, 20, d_in, 1, NULL, 0, &m, NULL), 0);
        for (double dist = 1.0; dist < 1e15; dist *= 10.0) {
            double qq[3] = {dist, -dist, 0.5 * dist}, o;
            ASSERT_EQ(prim__lwlr_eval(&m, qq, &o), 0);
            ASSERT(isfinite(o));
        }
        prim__lwlr_fini(&m);
    }
}

static void
test_parts_round_trip(void)
{
    enum { N = 30, D_OUT = 5 };
    double x[N * 3], y[N * D_OUT];
    uint64_t rng = 3;
    for (size_t i = 0; i < N * 3; i++)
        x[i] = uniform(&rng);
    for (size_t i = 0; i < N * D_OUT; i++)
        y[i] = sin(7.0 * x[(i / D_OUT) * 3]) + (double)(i % D_OUT);
    struct prim__lwlr m, copy;
    ASSERT_EQ(prim__lwlr_fit(x, y, N, 3, D_OUT, NULL, 0, &m, NULL), 0);
    ASSERT_EQ(
        prim__lwlr_from_parts(m.x, m.y, m.n, m.d_in, m.d_out, m.scale, m.bandwidth, m.ridge, &copy),
        0);
    for (int t = 0; t < 100; t++) {
        double q[3] = {1.4 * uniform(&rng) - 0.2, uniform(&rng), uniform(&rng)};
        double a[D_OUT], b[D_OUT];
        ASSERT_EQ(prim__lwlr_eval(&m, q, a), 0);
        ASSERT_EQ(prim__lwlr_eval(&copy, q, b), 0);
        ASSERT(memcmp(a, b, sizeof(a)) == 0);
    }
    /* Fitting is deterministic, and copies its samples. */
    struct prim__lwlr again;
    ASSERT_EQ(prim__lwlr_fit(x, y, N, 3, D_OUT, NULL, 0, &again, NULL), 0);
    ASSERT(again.bandwidth == m.bandwidth && again.ridge == m.ridge);
    ASSERT(memcmp(again.scale, m.scale, sizeof(m.scale)) == 0);
    ASSERT(again.x != x && again.y != y && memcmp(again.x, x, sizeof(x)) == 0);
    prim__lwlr_fini(&again);
    prim__lwlr_fini(&copy);
    prim__lwlr_fini(&m);
    prim__lwlr_fini(&m); /* fini leaves an empty model; again is a no-op */
    prim__lwlr_fini(NULL);
}

/* All weights and means of an action type: n = 200, d_out = 300. Figures, not limits. */
static void
test_size(void)
{
    enum { N = 200, D_IN = 2, D_OUT = 300 };
    double *x = prim__calloc(N * D_IN, sizeof(double));
    double *y = prim__calloc(N * D_OUT, sizeof(double));
    ASSERT(x != NULL && y != NULL);
    uint64_t rng = 11;
    for (size_t i = 0; i < N; i++) {
        x[i * D_IN] = 0.3 + 0.6 * uniform(&rng);
        x[i * D_IN + 1] = 0.4 + 0.8 * uniform(&rng);
        for (size_t o = 0; o < D_OUT; o++)
            y[i * D_OUT + o] = sin((double)o * x[i * D_IN]) * x[i * D_IN + 1];
    }
    struct prim__lwlr m;
    double loo, t0 = prim_test_seconds();
    ASSERT_EQ(prim__lwlr_fit(x, y, N, D_IN, D_OUT, NULL, 0, &m, &loo), 0);
    double t1 = prim_test_seconds();
    double out[D_OUT];
    const double q[2] = {0.61, 0.83};
    const int reps = 2000;
    for (int r = 0; r < reps; r++)
        ASSERT_EQ(prim__lwlr_eval(&m, q, out), 0);
    double t2 = prim_test_seconds();
    fprintf(stderr,
            "   n %d, d_out %d: fit (LOO over the ladder) %.0f ms, h %.3g, loo %.3g; "
            "eval %.1f us\n",
            N, D_OUT, 1e3 * (t1 - t0), m.bandwidth, loo, 1e6 * (t2 - t1) / reps);
    prim__lwlr_fini(&m);
    free(y);
    free(x);
}

static void
test_bad_arguments(void)
{
    const double x[4] = {0.0, 1.0, 2.0, 3.0}, y[4] = {1.0, 2.0, 3.0, 4.0};
    const double bad_bw[2] = {1.0, -1.0}, zero_bw = 0.0, inf_bw = HUGE_VAL;
    struct prim__lwlr m;
    ASSERT_EQ(prim__lwlr_fit(NULL, y, 4, 1, 1, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, NULL, 4, 1, 1, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 1, NULL, 0, NULL, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 0, 1, 1, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 0, 1, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 1, 4, 1, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 0, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 1, bad_bw, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 1, bad_bw, 2, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 1, &zero_bw, 1, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 1, &inf_bw, 1, &m, NULL), PRIM_EINVAL);
    const double x_nan[4] = {0.0, (double)NAN, 2.0, 3.0}, y_inf[4] = {1.0, 2.0, -HUGE_VAL, 4.0};
    ASSERT_EQ(prim__lwlr_fit(x_nan, y, 4, 1, 1, NULL, 0, &m, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_fit(x, y_inf, 4, 1, 1, NULL, 0, &m, NULL), PRIM_EINVAL);

    const double scale[3] = {1.0, 1.0, 1.0}, bad_scale[1] = {0.0};
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, scale, 1.0, 1e-8, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, NULL, 1.0, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, bad_scale, 1.0, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, scale, 0.0, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, scale, (double)NAN, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, scale, 1.0, 0.0, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 4, 1, 1, scale, 1.0, -1.0, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 0, 1, 1, scale, 1.0, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 1, 4, 1, scale, 1.0, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(NULL, y, 4, 1, 1, scale, 1.0, 1e-8, &m), PRIM_EINVAL);
    ASSERT_EQ(prim__lwlr_from_parts(x_nan, y, 4, 1, 1, scale, 1.0, 1e-8, &m), PRIM_EINVAL);

    /* A query that is not a number: PRIM_ENUMERIC, and the output untouched. */
    ASSERT_EQ(prim__lwlr_fit(x, y, 4, 1, 1, NULL, 0, &m, NULL), 0);
    double out = 42.0;
    const double q_nan = (double)NAN, q_inf = HUGE_VAL;
    ASSERT_EQ(prim__lwlr_eval(&m, &q_nan, &out), PRIM_ENUMERIC);
    ASSERT_EQ(prim__lwlr_eval(&m, &q_inf, &out), PRIM_ENUMERIC);
    ASSERT(out == 42.0);
    prim__lwlr_fini(&m);
}

int
main(void)
{
    RUN(test_linear_exact);
    RUN(test_loo_bandwidth);
    RUN(test_one_sample);
    RUN(test_degenerate_and_far);
    RUN(test_parts_round_trip);
    RUN(test_size);
    RUN(test_bad_arguments);
    return 0;
}
