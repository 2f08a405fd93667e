/* SPDX-License-Identifier: MIT */
/*
 * test-svr.c - the oscillator-state-to-source maps: a smooth periodic function of the phase
 * atan2(y, x), with a few harmonics and unit-norm-like amplitudes, is learned from points on
 * and around the unit circle and predicted at held-out phases and radii; the kept numbers
 * rebuild a model that predicts the same bits; training is deterministic; CV picks an
 * interior setting; bad arguments are refused.
 */
#include <limits.h>

#include "harness.h"
#include "private.h"
#include "svr.h"

/* A source-like signal: a few harmonics of the phase, amplitude of order 0.1 - 0.3. */
static double
source(double theta)
{
    return 0.2 * cos(theta) + 0.1 * sin(2.0 * theta + 1.0) + 0.05 * cos(4.0 * theta - 0.5);
}

#define TARGET_RANGE 0.585 /* max - min of source(), measured below */

/* n_phase phases on each of n_radius radii in [0.7, 1.3] (1 radius: the unit circle). */
static size_t
make_data(size_t n_phase, size_t n_radius, double **xy, double **target)
{
    size_t n = n_phase * n_radius;
    *xy = prim__calloc(n, 2 * sizeof(double));
    *target = prim__calloc(n, sizeof(double));
    ASSERT(*xy != NULL && *target != NULL);
    for (size_t r = 0; r < n_radius; r++) {
        double radius = n_radius == 1 ? 1.0 : 0.7 + 0.6 * (double)r / (double)(n_radius - 1);
        for (size_t p = 0; p < n_phase; p++) {
            size_t t = r * n_phase + p;
            double theta = PRIM_TAU * (double)p / (double)n_phase;
            (*xy)[2 * t] = radius * cos(theta);
            (*xy)[2 * t + 1] = radius * sin(theta);
            (*target)[t] = source(theta);
        }
    }
    return n;
}

/* RMSE and largest error at 1000 phases between the training phases, on a radius. */
static double
rmse_on_radius(const struct prim__svr *svr, double radius, double *max_error)
{
    double se = 0.0, worst = 0.0;
    const int count = 1000;
    for (int i = 0; i < count; i++) {
        double theta = PRIM_TAU * (i + 0.37) / count;
        double e = prim__svr_predict(svr, radius * cos(theta), radius * sin(theta)) - source(theta);
        se += e * e;
        worst = fmax(worst, fabs(e));
    }
    *max_error = worst;
    return sqrt(se / count);
}

static void
test_range(void)
{
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < 100000; i++) {
        double s = source(PRIM_TAU * i / 100000);
        lo = fmin(lo, s);
        hi = fmax(hi, s);
    }
    ASSERT_NEAR(hi - lo, TARGET_RANGE, 0.01);
}

static void
test_learns_phase_function(void)
{
    double *xy, *target;
    size_t n = make_data(256, 5, &xy, &target);
    struct prim__svr *svr = NULL;
    struct prim__svr_report rep;
    double t0 = prim_test_seconds();
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &svr, &rep), 0);
    double t1 = prim_test_seconds();
    fprintf(stderr,
            "   1280 points: %.0f ms; C %g gamma %g epsilon %g, cv rmse %.2e, "
            "train rmse %.2e, %zu SVs\n",
            1e3 * (t1 - t0), rep.c, rep.gamma, rep.epsilon, rep.cv_rmse, rep.train_rmse, rep.n_sv);

    /*
     * On the cycle, between the radii, and at the extreme radii: RMSE < 0.5 % and the
     * largest error < 2 % of the target's range.
     */
    const double radii[] = {1.0, 0.775, 0.925, 1.075, 1.225, 0.7, 1.3};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(radii); i++) {
        double worst, e = rmse_on_radius(svr, radii[i], &worst);
        fprintf(stderr, "   r = %.3f: rmse %.2e (%.3f %% of range), max %.2e (%.3f %%)\n", radii[i],
                e, 100.0 * e / TARGET_RANGE, worst, 100.0 * worst / TARGET_RANGE);
        ASSERT(e < 0.005 * TARGET_RANGE);
        ASSERT(worst < 0.02 * TARGET_RANGE);
    }
    ASSERT(rep.cv_rmse < 0.005 * TARGET_RANGE);
    ASSERT(rep.train_rmse < 0.005 * TARGET_RANGE);
    ASSERT(rep.n_sv > 0 && rep.n_sv <= n);
    ASSERT_EQ(prim__svr_parts(svr).n_sv, rep.n_sv);
    prim__svr_free(svr);
    free(target);
    free(xy);
}

/*
 * Cross-validation lands inside the grid for this target: kernels much wider than a quarter
 * of its shortest period underfit, much narrower ones ripple between the radii; a C too
 * small to let the fit reach the target loses.
 */
static void
test_cv_interior(void)
{
    double *xy, *target;
    size_t n = make_data(128, 5, &xy, &target);
    const double gammas[] = {0.5, 2.0, 8.0, 32.0, 128.0};
    const double cs[] = {0.005, 0.05, 0.5};
    const double eps[] = {0.001};
    struct prim__svr_options opt = {
        .c_grid = cs,
        .n_c = PRIM_ARRAY_SIZE(cs),
        .gamma_grid = gammas,
        .n_gamma = PRIM_ARRAY_SIZE(gammas),
        .epsilon_grid = eps,
        .n_epsilon = PRIM_ARRAY_SIZE(eps),
    };
    struct prim__svr *svr = NULL;
    struct prim__svr_report rep;
    double t0 = prim_test_seconds();
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, &rep), 0);
    fprintf(stderr, "   wide grid: C %g gamma %g, cv rmse %.2e (%.0f ms)\n", rep.c, rep.gamma,
            rep.cv_rmse, 1e3 * (prim_test_seconds() - t0));
    ASSERT(rep.gamma > gammas[0] && rep.gamma < gammas[PRIM_ARRAY_SIZE(gammas) - 1]);
    ASSERT(rep.c > cs[0]);
    ASSERT(rep.epsilon == eps[0]);
    prim__svr_free(svr);

    /* The default grid (gamma 2 .. 32). */
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &svr, &rep), 0);
    fprintf(stderr, "   default grid: C %g gamma %g epsilon %g, cv rmse %.2e\n", rep.c, rep.gamma,
            rep.epsilon, rep.cv_rmse);
    ASSERT(rep.gamma > 2.0 && rep.gamma < 32.0);
    prim__svr_free(svr);
    free(target);
    free(xy);
}

static void
test_parts_round_trip(void)
{
    double *xy, *target;
    size_t n = make_data(64, 3, &xy, &target);
    struct prim__svr *svr = NULL, *copy = NULL;
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &svr, NULL), 0);
    struct prim__svr_parts p = prim__svr_parts(svr);
    ASSERT_EQ(prim__svr_from_parts(p.gamma, p.rho, p.n_sv, p.sv_xy, p.coef, &copy), 0);
    ASSERT_EQ(prim__svr_parts(copy).n_sv, p.n_sv);
    for (int i = 0; i < 500; i++) {
        double theta = 0.0123 * i, radius = 0.6 + 0.0015 * i;
        double x = radius * cos(theta), y = radius * sin(theta);
        double a = prim__svr_predict(svr, x, y), b = prim__svr_predict(copy, x, y);
        ASSERT(memcmp(&a, &b, sizeof(a)) == 0);
        ASSERT(isfinite(a));
    }
    prim__svr_free(copy);

    /* The plain numbers are the decision function: sum coef K - rho. */
    double x = 0.3, y = -0.9, sum = 0.0;
    for (size_t i = 0; i < p.n_sv; i++) {
        double dx = x - p.sv_xy[2 * i], dy = y - p.sv_xy[2 * i + 1];
        sum += p.coef[i] * exp(-p.gamma * (dx * dx + dy * dy));
    }
    ASSERT_NEAR(sum - p.rho, prim__svr_predict(svr, x, y), 1e-12);

    /* No support vectors: the constant -rho. */
    ASSERT_EQ(prim__svr_from_parts(2.0, -0.25, 0, NULL, NULL, &copy), 0);
    ASSERT_EQ(prim__svr_predict(copy, 0.1, 0.2) == 0.25, 1);
    prim__svr_free(copy);
    prim__svr_free(svr);
    free(target);
    free(xy);
}

static void
test_deterministic(void)
{
    double *xy, *target;
    size_t n = make_data(64, 5, &xy, &target);
    struct prim__svr *a = NULL, *b = NULL;
    struct prim__svr_report ra, rb;
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &a, &ra), 0);
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &b, &rb), 0);
    struct prim__svr_parts pa = prim__svr_parts(a), pb = prim__svr_parts(b);
    ASSERT_EQ(pa.n_sv, pb.n_sv);
    ASSERT(memcmp(pa.sv_xy, pb.sv_xy, 2 * pa.n_sv * sizeof(double)) == 0);
    ASSERT(memcmp(pa.coef, pb.coef, pa.n_sv * sizeof(double)) == 0);
    ASSERT(memcmp(&pa.rho, &pb.rho, sizeof(pa.rho)) == 0);
    ASSERT(memcmp(&ra, &rb, sizeof(ra)) == 0);
    prim__svr_free(b);
    prim__svr_free(a);
    free(target);
    free(xy);
}

/* A constant target is fitted by the constant, with or without support vectors. */
static void
test_constant(void)
{
    double *xy, *target;
    size_t n = make_data(32, 2, &xy, &target);
    for (size_t t = 0; t < n; t++)
        target[t] = 0.125;
    struct prim__svr *svr = NULL;
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &svr, NULL), 0);
    ASSERT_NEAR(prim__svr_predict(svr, 0.5, 0.5), 0.125, 0.01 * 0.125);
    prim__svr_free(svr);
    free(target);
    free(xy);
}

static void
test_bad_arguments(void)
{
    double *xy, *target;
    size_t n = make_data(16, 1, &xy, &target);
    struct prim__svr *svr = NULL;
    const double zero = 0.0, neg = -1.0, one = 1.0;
    ASSERT_EQ(prim__svr_train(NULL, target, n, NULL, &svr, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_train(xy, NULL, n, NULL, &svr, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, NULL, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_train(xy, target, 4, NULL, &svr, NULL), PRIM_EINVAL); /* < 5 folds */
    struct prim__svr_options opt = {.folds = 1};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    opt = (struct prim__svr_options){.folds = -2};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    opt = (struct prim__svr_options){.c_grid = &one, .n_c = 0};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    opt = (struct prim__svr_options){.c_grid = &zero, .n_c = 1};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    opt = (struct prim__svr_options){.gamma_grid = &neg, .n_gamma = 1};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    opt = (struct prim__svr_options){.epsilon_grid = &neg, .n_epsilon = 1};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    opt = (struct prim__svr_options){.cv_points = 3};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    double nan = (double)NAN;
    opt = (struct prim__svr_options){.gamma_grid = &nan, .n_gamma = 1};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), PRIM_EINVAL);
    /* A zero epsilon is a valid tube. */
    opt = (struct prim__svr_options){.epsilon_grid = &zero, .n_epsilon = 1, .folds = 2};
    ASSERT_EQ(prim__svr_train(xy, target, n, &opt, &svr, NULL), 0);
    prim__svr_free(svr);
    svr = NULL;

    target[3] = (double)NAN;
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &svr, NULL), PRIM_ENUMERIC);
    target[3] = 0.0;
    xy[5] = HUGE_VAL;
    ASSERT_EQ(prim__svr_train(xy, target, n, NULL, &svr, NULL), PRIM_ENUMERIC);
    ASSERT(svr == NULL);

    const double sv[2] = {1.0, 0.0}, coef[1] = {0.5};
    ASSERT_EQ(prim__svr_from_parts(1.0, 0.0, 1, sv, coef, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_from_parts(0.0, 0.0, 1, sv, coef, &svr), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_from_parts(-1.0, 0.0, 1, sv, coef, &svr), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_from_parts(1.0, 0.0, 1, NULL, coef, &svr), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_from_parts(1.0, 0.0, 1, sv, NULL, &svr), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_from_parts(1.0, 0.0, (size_t)INT_MAX + 1, sv, coef, &svr), PRIM_EINVAL);
    ASSERT_EQ(prim__svr_from_parts((double)NAN, 0.0, 1, sv, coef, &svr), PRIM_ENUMERIC);
    ASSERT_EQ(prim__svr_from_parts(1.0, HUGE_VAL, 1, sv, coef, &svr), PRIM_ENUMERIC);
    ASSERT(svr == NULL);
    prim__svr_free(NULL);
    free(target);
    free(xy);
}

int
main(void)
{
    RUN(test_range);
    RUN(test_learns_phase_function);
    RUN(test_cv_interior);
    RUN(test_parts_round_trip);
    RUN(test_deterministic);
    RUN(test_constant);
    RUN(test_bad_arguments);
    return 0;
}
