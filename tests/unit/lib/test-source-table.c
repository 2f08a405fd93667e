/* SPDX-License-Identifier: MIT */
/*
 * test-source-table.c - the tabulated source maps against the reference evaluator: an SVR
 * trained as train_svr() trains one (a smooth periodic unit-norm source of 64 samples, four
 * phases a sample on the radii 0.7 .. 1.3), and the shipped model's maps, agree with
 * prim__svr_predict() to PRIM__SOURCE_TABLE_TOLERANCE at dense random states of the band;
 * the delayed evaluation is the evaluation at the rotated states, across the seam at 0 /
 * 2 pi and for angles of any sign and size; the radius is clamped; bad arguments are
 * refused.
 */
#include "harness.h"
#include "model.h"
#include "private.h"
#include "source_table.h"
#include "svr.h"

#define N_SAMPLES 64
#define N_DELAYS 51
#define N_CHECK 20000

/*
 * A source-like signal of the phase: the first n_harmonics of these, scaled to unit norm
 * over 64 samples as demixing scales its sources (values of order 0.1 - 0.3, like the real
 * ones).
 */
static const double harmonic_amp[] = {1.0, 0.6, 0.35, 0.25, 0.15, 0.1, 0.1, 0.08, 0.06, 0.05};
static const double harmonic_phase[] = {0.3, -1.1, 2.0, 0.7, -2.5, 1.4, 0.2, -0.9, 2.8, -1.7};
static size_t n_harmonics = 6;
static double source_scale = 1.0;

static double
source(double phi)
{
    double v = 0.0;
    for (size_t h = 0; h < n_harmonics; h++)
        v += harmonic_amp[h] * cos((double)(h + 1) * phi + harmonic_phase[h]);
    return source_scale * v;
}

/*
 * train_svr()'s training set for the source of n harmonics: 4 x 64 phases on five radii.
 * gamma 0: cross-validated over svr.c's default grid; else that gamma.
 */
static struct prim__svr *
train_synthetic(size_t harmonics, double gamma)
{
    double norm2 = 0.0;
    n_harmonics = harmonics;
    source_scale = 1.0;
    for (int k = 0; k < N_SAMPLES; k++)
        norm2 += source(PRIM_TAU * k / N_SAMPLES) * source(PRIM_TAU * k / N_SAMPLES);
    source_scale = 1.0 / sqrt(norm2);

    static const double radii[] = {1.0, 0.7, 0.85, 1.15, 1.3};
    size_t n_phase = 4 * N_SAMPLES, n = n_phase * PRIM_ARRAY_SIZE(radii);
    double *xy = prim__calloc(n, 2 * sizeof(double)), *target = prim__calloc(n, sizeof(double));
    ASSERT(xy != NULL && target != NULL);
    for (size_t r = 0; r < PRIM_ARRAY_SIZE(radii); r++) {
        for (size_t p = 0; p < n_phase; p++) {
            double phi = PRIM_TAU * (double)p / (double)n_phase;
            size_t at = r * n_phase + p;
            xy[2 * at] = radii[r] * cos(phi);
            xy[2 * at + 1] = radii[r] * sin(phi);
            target[at] = source(phi);
        }
    }
    struct prim__svr *svr = NULL;
    struct prim__svr_report rep;
    double t0 = prim_test_seconds();
    struct prim__svr_options opt = {.gamma_grid = &gamma, .n_gamma = 1};
    ASSERT_EQ(prim__svr_train(xy, target, n, gamma > 0.0 ? &opt : NULL, &svr, &rep), 0);
    fprintf(stderr, "   synthetic source, %zu harmonics: trained in %.0f ms, gamma %g, %zu SVs\n",
            harmonics, 1e3 * (prim_test_seconds() - t0), rep.gamma, rep.n_sv);
    free(target);
    free(xy);
    return svr;
}

/* Largest |table - libsvm| over N_CHECK random states with r in [0.7, 1.3]. */
static double
max_error(const struct prim__source_table *t, size_t j, const struct prim__svr *svr, uint64_t seed,
          double *range)
{
    uint64_t rng = seed;
    double worst = 0.0, lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int q = 0; q < N_CHECK; q++) {
        double r = 0.7 + 0.6 * prim_test_uniform(&rng);
        double theta = PRIM_TAU * prim_test_uniform(&rng);
        double x = r * cos(theta), y = r * sin(theta);
        double want = prim__svr_predict(svr, x, y);
        double got = prim__source_table_eval(t, j, x, y);
        worst = fmax(worst, fabs(got - want));
        lo = fmin(lo, want);
        hi = fmax(hi, want);
    }
    /* And the band's edges, where the radial cells end. */
    for (int q = 0; q < 2000; q++) {
        double r = q % 2 ? 1.3 : 0.7, theta = PRIM_TAU * prim_test_uniform(&rng);
        double x = r * cos(theta), y = r * sin(theta);
        worst =
            fmax(worst, fabs(prim__source_table_eval(t, j, x, y) - prim__svr_predict(svr, x, y)));
    }
    *range = hi - lo;
    return worst;
}

/*
 * eval_delayed at (r, theta) with 51 delays is eval at the rotated states. The two paths
 * reach the angle differently (theta - delta directly, or through cos, sin and atan2), so
 * they agree to rounding times the slope, not bit for bit.
 */
static void
check_delayed(const struct prim__source_table *t, size_t j, uint64_t seed)
{
    uint64_t rng = seed;
    double delta[N_DELAYS], out[N_DELAYS];
    for (int trial = 0; trial < 200; trial++) {
        double r = 0.6 + 0.8 * prim_test_uniform(&rng);
        double theta = PRIM_TAU * prim_test_uniform(&rng);
        if (trial % 4 == 1)
            theta = 1e-3 * prim_test_uniform(&rng); /* theta - delta mostly negative */
        if (trial % 4 == 2)
            theta = PRIM_TAU - 1e-3 * prim_test_uniform(&rng);
        if (trial % 4 == 3)
            theta = -50.0 + 100.0 * prim_test_uniform(&rng); /* many turns, both signs */
        for (int i = 0; i < N_DELAYS; i++)
            delta[i] = i % 5 == 0 ? 40.0 * (prim_test_uniform(&rng) - 0.5)
                                  : PRIM_TAU * prim_test_uniform(&rng);
        prim__source_table_eval_delayed(t, j, r, theta, delta, N_DELAYS, out);
        for (int i = 0; i < N_DELAYS; i++) {
            double a = theta - delta[i];
            ASSERT_NEAR(out[i], prim__source_table_eval(t, j, r * cos(a), r * sin(a)), 1e-11);
        }
    }
}

/*
 * The cycle path (angles in turns, float) is the general path at r = 1 to within float's
 * rounding and the turns' step, and gives the same bits eight angles at a time (AVX2), four
 * (SSE2) and one by one: the trials take each count of angles up to N_DELAYS in turn, so
 * that every path and every remainder is taken.
 */
static void
check_cycle(const struct prim__source_table *t, size_t j, uint64_t seed)
{
    uint64_t rng = seed;
    double delta[N_DELAYS], want[N_DELAYS];
    float got[N_DELAYS], one;
    uint32_t turns[N_DELAYS];
    for (int trial = 0; trial < 200; trial++) {
        double theta = -50.0 + 100.0 * prim_test_uniform(&rng);
        for (int i = 0; i < N_DELAYS; i++) {
            delta[i] = i % 5 == 0 ? 40.0 * (prim_test_uniform(&rng) - 0.5)
                                  : PRIM_TAU * prim_test_uniform(&rng);
            turns[i] = prim__source_table_turns(delta[i]);
        }
        int n = 1 + trial % N_DELAYS;
        prim__source_table_eval_delayed(t, j, 1.0, theta, delta, (size_t)n, want);
        uint32_t at = prim__source_table_turns(theta);
        prim__source_table_eval_cycle(t, j, at, turns, (size_t)n, got);
        for (int i = 0; i < n; i++) {
            ASSERT_NEAR((double)got[i], want[i], 1e-6);
            prim__source_table_eval_cycle(t, j, at, &turns[i], 1, &one);
            ASSERT(one == got[i]);
        }
    }
    /* Whole turns away are the same angle; half a turn is pi. */
    ASSERT(prim__source_table_turns(0.0) == 0 && prim__source_table_turns(PRIM_TAU) == 0);
    ASSERT(prim__source_table_turns(-3.0 * PRIM_TAU) == 0);
    ASSERT(prim__source_table_turns(PRIM_PI) == 0x80000000u);
    ASSERT(prim__source_table_turns(-0.5 * PRIM_PI) == 0xC0000000u);
}

/* The seam at 0 = 2 pi, negative angles and nodes. */
static void
check_wrap(const struct prim__source_table *t, size_t j, const struct prim__svr *svr)
{
    double at_zero, v;
    const double zero = 0.0;
    prim__source_table_eval_delayed(t, j, 1.0, 0.0, &zero, 1, &at_zero);
    ASSERT_NEAR(at_zero, prim__svr_predict(svr, 1.0, 0.0), 1e-7); /* a node: float rounding */
    /* Just either side of the seam, reached from both ends of the circle. */
    const double near[] = {
        1e-12,          -1e-12,         PRIM_TAU - 1e-12, PRIM_TAU + 1e-12, -PRIM_TAU + 1e-9,
        4.0 * PRIM_TAU, -3.0 * PRIM_TAU};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(near); i++) {
        prim__source_table_eval_delayed(t, j, 1.0, near[i], &zero, 1, &v);
        ASSERT_NEAR(v, at_zero, 1e-8); /* offsets up to 1e-9 rad times a slope of a few */
    }
    /* theta - delta < 0, and beyond 2 pi, against the reference at the same angle. */
    const double thetas[] = {0.1, 0.0, 6.2, 1e-9, 3.0};
    const double deltas[] = {0.3, 2.0, -1.5, 6.28, 25.0};
    double out[PRIM_ARRAY_SIZE(deltas)];
    for (size_t a = 0; a < PRIM_ARRAY_SIZE(thetas); a++) {
        prim__source_table_eval_delayed(t, j, 0.95, thetas[a], deltas, PRIM_ARRAY_SIZE(deltas),
                                        out);
        for (size_t b = 0; b < PRIM_ARRAY_SIZE(deltas); b++) {
            double phi = thetas[a] - deltas[b];
            ASSERT_NEAR(out[b], prim__svr_predict(svr, 0.95 * cos(phi), 0.95 * sin(phi)),
                        PRIM__SOURCE_TABLE_TOLERANCE);
        }
    }
    /* Every node of the r = 1 row (node 12 of 25): exact there up to float rounding. */
    for (int m = 0; m < PRIM__SOURCE_TABLE_ANGLES; m++) {
        double a = PRIM_TAU * m / PRIM__SOURCE_TABLE_ANGLES;
        prim__source_table_eval_delayed(t, j, 1.0, a, &zero, 1, &v);
        ASSERT_NEAR(v, prim__svr_predict(svr, cos(a), sin(a)), 1e-7);
    }
}

/* Radii outside the band are clamped; a non-finite angle gives NaN. */
static void
check_clamp(const struct prim__source_table *t, size_t j)
{
    double inner, outer, v;
    const double d = 0.4;
    prim__source_table_eval_delayed(t, j, 0.7, 1.0, &d, 1, &inner);
    prim__source_table_eval_delayed(t, j, 1.3, 1.0, &d, 1, &outer);
    const double below[] = {0.69, 0.1, 0.0, -1.0, (double)NAN, -HUGE_VAL};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(below); i++) {
        prim__source_table_eval_delayed(t, j, below[i], 1.0, &d, 1, &v);
        ASSERT(v == inner);
    }
    const double above[] = {1.31, 2.0, 1e300, HUGE_VAL};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(above); i++) {
        prim__source_table_eval_delayed(t, j, above[i], 1.0, &d, 1, &v);
        ASSERT(v == outer);
    }
    double out[3] = {0.0, 0.0, 0.0}, deltas[3] = {0.0, 1.0, 2.0};
    prim__source_table_eval_delayed(t, j, 1.0, (double)NAN, deltas, 3, out);
    ASSERT(isnan(out[0]) && isnan(out[1]) && isnan(out[2]));
    prim__source_table_eval_delayed(t, j, 1.0, HUGE_VAL, deltas, 3, out);
    ASSERT(isnan(out[2]));
    prim__source_table_eval_delayed(t, j, 1.0, 0.5, NULL, 0, NULL); /* n = 0: nothing */
}

static void synthetic_case(size_t harmonics, double gamma);

/*
 * Six harmonics with the default grid (which picks a smooth map), and ten with the
 * sharpest kernel of the grid (gamma 32, as the default model's sharpest map): the
 * tolerance must hold for both without the shipped model.
 */
static void
test_synthetic(void)
{
    const size_t harmonics[] = {6, 10};
    const double gammas[] = {0.0, 32.0};
    for (size_t c = 0; c < PRIM_ARRAY_SIZE(harmonics); c++)
        synthetic_case(harmonics[c], gammas[c]);
}

static void
synthetic_case(size_t harmonics, double gamma)
{
    struct prim__svr *svr = train_synthetic(harmonics, gamma);
    struct prim__source_table *t = NULL;
    double t0 = prim_test_seconds();
    ASSERT_EQ(prim__source_table_build(&svr, 1, &t), 0);
    double build_s = prim_test_seconds() - t0;
    ASSERT_EQ(prim__source_table_count(t), 1);
    double range, e = max_error(t, 0, svr, 1, &range);
    fprintf(stderr, "   table %zu bytes, built in %.0f ms; max error %.2e (range %.3f)\n",
            prim__source_table_bytes(t), 1e3 * build_s, e, range);
    ASSERT(e < PRIM__SOURCE_TABLE_TOLERANCE);
    /* The SVR follows the source: the table is compared with something real. */
    ASSERT_NEAR(prim__source_table_eval(t, 0, cos(1.0), sin(1.0)), source(1.0), 0.01 * range);
    check_delayed(t, 0, 2);
    check_cycle(t, 0, 3);
    check_wrap(t, 0, svr);
    check_clamp(t, 0);
    prim__source_table_free(t);
    prim__svr_free(svr);
}

static void
test_default_model(void)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/models/default.json", PRIM_SOURCE_ROOT);
    struct prim_model *model = NULL;
    struct prim_error err = {0};
    if (prim_model_load(path, &model, &err) != 0) {
        fprintf(stderr, "   %s: %s; skipped\n", path, err.text);
        return;
    }
    ASSERT(model->n_sources >= 1);
    struct prim__source_table *t = NULL;
    double t0 = prim_test_seconds();
    ASSERT_EQ(prim__source_table_build(model->svr, model->n_sources, &t), 0);
    double build_s = prim_test_seconds() - t0;
    ASSERT_EQ(prim__source_table_count(t), model->n_sources);
    fprintf(stderr, "   default model: %zu sources, %zu bytes, built in %.0f ms\n",
            model->n_sources, prim__source_table_bytes(t), 1e3 * build_s);
    for (size_t j = 0; j < model->n_sources; j++) {
        double range, e = max_error(t, j, model->svr[j], 100 + j, &range);
        struct prim__svr_parts p = prim__svr_parts(model->svr[j]);
        fprintf(stderr, "   source %zu (gamma %g, %zu SVs): max error %.2e (range %.3f)\n", j,
                p.gamma, p.n_sv, e, range);
        ASSERT(e < PRIM__SOURCE_TABLE_TOLERANCE);
        check_delayed(t, j, 200 + j);
        check_cycle(t, j, 300 + j);
        check_wrap(t, j, model->svr[j]);
    }
    check_clamp(t, model->n_sources - 1);
    prim__source_table_free(t);
    prim_model_unref(model);
}

static void
test_bad_arguments(void)
{
    struct prim__svr *svr[2] = {NULL, NULL};
    const double sv[2] = {1.0, 0.0}, coef[1] = {0.5};
    ASSERT_EQ(prim__svr_from_parts(2.0, 0.1, 1, sv, coef, &svr[0]), 0);
    struct prim__source_table *t = NULL;
    ASSERT_EQ(prim__source_table_build(NULL, 1, &t), PRIM_EINVAL);
    ASSERT_EQ(prim__source_table_build(svr, 0, &t), PRIM_EINVAL);
    ASSERT_EQ(prim__source_table_build(svr, 1, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__source_table_build(svr, 2, &t), PRIM_EINVAL); /* svr[1] is NULL */
    ASSERT(t == NULL);
    ASSERT_EQ(prim__source_table_build(svr, 1, &t), 0);
    /* One Gaussian: smooth enough for the table to be exact to float rounding and h^3. */
    double range, e = max_error(t, 0, svr[0], 3, &range);
    ASSERT(e < 1e-5);
    prim__source_table_free(t);
    prim__source_table_free(NULL);
    prim__svr_free(svr[0]);
}

int
main(void)
{
    RUN(test_synthetic);
    RUN(test_default_model);
    RUN(test_bad_arguments);
    return 0;
}
