/* SPDX-License-Identifier: MIT */
/*
 * svr.c - the maps f_j(x, y) from the Hopf oscillator's state to the source values s_j (the
 * paper's section 2.2: "learned by support vector regression using a radial basis function
 * kernel and the LIBSVM library"). The only file that includes libsvm.
 *
 * A model is f(x, y) = sum_i coef_i exp(-gamma |(x, y) - sv_i|^2) - rho, libsvm's
 * epsilon-SVR decision function. Training chooses (C, gamma, epsilon) by k-fold
 * cross-validation over a grid, on at most a few hundred well-spread points (farthest-point
 * sampling) with folds from a fixed-seed local shuffle (libsvm's own svm_cross_validation()
 * calls rand()), then trains once on all points and keeps only the numbers: libsvm's
 * training structures are freed, and a struct svm_model inside struct prim__svr points at
 * our own arrays so that libsvm evaluates it. A model rebuilt by prim__svr_from_parts() from
 * those numbers holds the same bits and predicts the same bits. The same inputs give the
 * same model, bit for bit.
 *
 * Threads: training runs on the caller's thread and touches no global state except the one
 * libsvm print hook, set once under pthread_once(). A model is immutable after creation;
 * prediction only reads it (svm_predict_values() allocates nothing for regression models)
 * and may run from any number of threads at once.
 */
#include <libsvm/svm.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <string.h>

#include "private.h"
#include "random.h"
#include "svr.h"

struct prim__svr {
    double gamma;               /* RBF gamma, 1 / (state units)^2, > 0 */
    double rho;                 /* the decision function's offset (subtracted) */
    size_t n_sv;                /* <= INT_MAX; may be 0 (f is then -rho) */
    double *sv;                 /* owned, n_sv * 2: x, y of each support vector */
    double *coef;               /* owned, n_sv: alpha_i - alpha_i^* */
    struct svm_node *nodes;     /* owned, n_sv * 3: (1, x), (2, y), (-1, terminator) */
    struct svm_node **sv_nodes; /* owned, n_sv pointers into nodes */
    double *sv_coef[1];         /* libsvm's sv_coef[0] = coef */
    double rho_array[1];        /* libsvm's rho[0] = rho */
    struct svm_model model;     /* points at the fields above; never freed by libsvm */
};

/*
 * Default grids, for inputs that are oscillator states in the annulus 0.7 <= r <= 1.3 and
 * targets that are smooth periodic functions of the phase with a few harmonics.
 *
 * gamma is in state units: length scales 1 / sqrt(gamma) from 0.71 (a function of one or
 * two harmonics) down to 0.18, about the spacing of the radii a training set samples (five
 * radii over 0.6); narrower kernels ripple between radii. C and epsilon scale with the spread
 * s (standard deviation) of the targets, which makes the defaults independent of how the
 * sources are normalized: training on y with (C, epsilon) is training on y / s with
 * (C / s, epsilon / s). With exact targets a larger C never fits worse, but it makes wide
 * kernels on wiggly targets slow to train (up to a second at 30 s, seconds at 100 s), so
 * the grid stops at 30 s; at the gamma that suits a target, a larger C changes little.
 * Cross-validation on exact targets always prefers the narrowest tube, so epsilon is one
 * value that trades accuracy for support vectors: 0.005 s gives an RMSE of about 0.15 % of
 * the target's range with a third to a half of the points as support vectors. Pass grids of
 * your own for noisy targets.
 */
static const double default_gamma[] = {2.0, 4.0, 8.0, 16.0, 32.0};
static const double default_c_rel[] = {3.0, 30.0};
static const double default_epsilon_rel[] = {0.005};
#define DEFAULT_FOLDS 5
/*
 * Cross-validating on all of ~1000 points would take seconds a setting: fits cost O(n^2)
 * and up. 256 well-spread points (folds of about 205) rank settings much as the full set
 * would, at some 15 - 40 ms a setting; a random subset of that size leaves gaps and prefers
 * kernels that are too wide (and slow to fit).
 */
#define DEFAULT_CV_POINTS 256
/*
 * libsvm's stopping tolerance on the dual gradient, which is in target units: relative to
 * the spread, looser for the many cross-validation fits (which only rank settings) than for
 * the final one. libsvm's own default is 1e-3 for its default tube 0.1.
 */
#define TOLERANCE_CV_REL 5e-3
#define TOLERANCE_REL 2e-3
#define CACHE_MB 40.0
#define SHUFFLE_SEED UINT64_C(0x5eed5eed2015)

static pthread_once_t print_once = PTHREAD_ONCE_INIT;

static void
print_nothing(const char *s)
{
    (void)s;
}

static void
install_print_hook(void)
{
    svm_set_print_string_function(print_nothing);
}

/*
 * Farthest-point sampling: pos[0 .. m-1] are m of the n points, each the farthest from
 * those before it, starting from the point farthest from the centroid; ties go to the
 * lower index. dist2 is scratch for n values.
 */
static void
farthest_points(const double *xy, size_t n, size_t m, size_t *pos, double *dist2)
{
    double cx = 0.0, cy = 0.0;
    for (size_t t = 0; t < n; t++) {
        cx += xy[2 * t];
        cy += xy[2 * t + 1];
    }
    cx /= (double)n;
    cy /= (double)n;
    for (size_t t = 0; t < n; t++) {
        double dx = xy[2 * t] - cx, dy = xy[2 * t + 1] - cy;
        dist2[t] = dx * dx + dy * dy;
    }
    for (size_t j = 0; j < m; j++) {
        size_t far = 0;
        for (size_t t = 1; t < n; t++) {
            if (dist2[t] > dist2[far])
                far = t;
        }
        pos[j] = far;
        /* Chosen points have distance 0 to themselves, so they are never chosen again
         * unless every point coincides with a chosen one; -1 excludes them outright. */
        dist2[far] = -1.0;
        for (size_t t = 0; t < n; t++) {
            if (dist2[t] < 0.0)
                continue;
            double dx = xy[2 * t] - xy[2 * far], dy = xy[2 * t + 1] - xy[2 * far + 1];
            double d2 = dx * dx + dy * dy;
            if (j == 0 || d2 < dist2[t])
                dist2[t] = d2;
        }
    }
}

static void
set_parameter(struct svm_parameter *p, double c, double gamma, double epsilon, double tolerance)
{
    memset(p, 0, sizeof(*p));
    p->svm_type = EPSILON_SVR;
    p->kernel_type = RBF;
    p->gamma = gamma;
    p->cache_size = CACHE_MB;
    p->eps = tolerance;
    p->C = c;
    p->p = epsilon;
    p->shrinking = 1;
    p->probability = 0;
}

static double
predict_node(const struct svm_model *model, double x, double y)
{
    struct svm_node q[3] = {{1, x}, {2, y}, {-1, 0.0}};
    double value;
    /*
     * svm_predict() would malloc() one double for the decision value and then call this;
     * for a regression model the two return the same number.
     */
    return svm_predict_values(model, q, &value);
}

/* Builds a model around copies of the numbers; the inverse of the accessors. */
static int
assemble(double gamma, double rho, size_t n_sv, const double *sv_xy, const double *coef,
         struct prim__svr **out)
{
    int status = PRIM_ENOMEM;
    struct prim__svr *svr = prim__calloc(1, sizeof(*svr));
    if (svr == NULL)
        goto fail;
    svr->sv = prim__calloc(n_sv, 2 * sizeof(double));
    svr->coef = prim__calloc(n_sv, sizeof(double));
    svr->nodes = prim__calloc(n_sv, 3 * sizeof(struct svm_node));
    svr->sv_nodes = prim__calloc(n_sv, sizeof(struct svm_node *));
    if (svr->sv == NULL || svr->coef == NULL || svr->nodes == NULL || svr->sv_nodes == NULL)
        goto fail_arrays;

    svr->gamma = gamma;
    svr->rho = rho;
    svr->n_sv = n_sv;
    if (n_sv > 0) {
        memcpy(svr->sv, sv_xy, n_sv * 2 * sizeof(double));
        memcpy(svr->coef, coef, n_sv * sizeof(double));
    }
    for (size_t i = 0; i < n_sv; i++) {
        struct svm_node *node = &svr->nodes[3 * i];
        node[0] = (struct svm_node){1, svr->sv[2 * i]};
        node[1] = (struct svm_node){2, svr->sv[2 * i + 1]};
        node[2] = (struct svm_node){-1, 0.0};
        svr->sv_nodes[i] = node;
    }
    svr->sv_coef[0] = svr->coef;
    svr->rho_array[0] = rho;

    /* Only what svm_predict_values() reads for an EPSILON_SVR model. */
    struct svm_model *m = &svr->model;
    m->param.svm_type = EPSILON_SVR;
    m->param.kernel_type = RBF;
    m->param.gamma = gamma;
    m->nr_class = 2;
    m->l = (int)n_sv;
    m->SV = svr->sv_nodes;
    m->sv_coef = svr->sv_coef;
    m->rho = svr->rho_array;
    m->free_sv = 0;

    *out = svr;
    return 0;

fail_arrays:
    prim__svr_free(svr);
fail:
    return status;
}

/* Copies a trained libsvm model's numbers into a model of ours. */
static int
assemble_from_libsvm(const struct svm_model *trained, struct prim__svr **out)
{
    size_t n_sv = (size_t)trained->l;
    double *sv = prim__calloc(n_sv, 2 * sizeof(double));
    if (sv == NULL)
        return PRIM_ENOMEM;
    for (size_t i = 0; i < n_sv; i++) {
        /* Our training nodes always carry index 1 then 2 (svm_train keeps the pointers). */
        const struct svm_node *node = trained->SV[i];
        assert(node[0].index == 1 && node[1].index == 2 && node[2].index == -1);
        sv[2 * i] = node[0].value;
        sv[2 * i + 1] = node[1].value;
    }
    int status =
        assemble(trained->param.gamma, trained->rho[0], n_sv, sv, trained->sv_coef[0], out);
    free(sv);
    return status;
}

static bool
grid_ok(const double *grid, size_t n, bool zero_ok)
{
    if (grid == NULL)
        return true;
    if (n == 0)
        return false;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(grid[i]) || grid[i] < 0.0 || (!zero_ok && grid[i] == 0.0))
            return false;
    }
    return true;
}

/*
 * k-fold cross-validation of one setting on the points pos[0 .. m-1] (indices into prob);
 * position j belongs to fold j mod k. Writes the mean squared held-out error to *mse.
 */
static int
cross_validate(const struct svm_problem *prob, const size_t *pos, size_t m, int k,
               const struct svm_parameter *param, struct svm_node **sub_x, double *sub_y,
               double *mse)
{
    double se = 0.0;
    for (int fold = 0; fold < k; fold++) {
        int l = 0;
        for (size_t j = 0; j < m; j++) {
            if (j % (size_t)k != (size_t)fold) {
                sub_x[l] = prob->x[pos[j]];
                sub_y[l] = prob->y[pos[j]];
                l++;
            }
        }
        struct svm_problem sub = {l, sub_y, sub_x};
        assert(svm_check_parameter(&sub, param) == NULL);
        struct svm_model *model = svm_train(&sub, param);
        if (model == NULL)
            return PRIM_ENOMEM;
        for (size_t j = (size_t)fold; j < m; j += (size_t)k) {
            double e = predict_node(model, prob->x[pos[j]][0].value, prob->x[pos[j]][1].value) -
                       prob->y[pos[j]];
            se += e * e;
        }
        svm_free_and_destroy_model(&model);
    }
    *mse = se / (double)m;
    return 0;
}

/*
 * Returns 0, PRIM_EINVAL (NULL xy, target or out; n < folds or n > INT_MAX; folds == 1 or
 * < 0; cv_points < folds; a grid given with no values, or with a value that is not finite
 * and > 0, epsilon >= 0),
 * PRIM_ENUMERIC (a point or target that is not finite, or a model that predicts non-finite
 * values) or PRIM_ENOMEM. opt and report may be NULL. libsvm itself does not check its
 * allocations, so exhaustion inside svm_train() is not reported but fatal.
 */
int
prim__svr_train(const double *xy, const double *target, size_t n,
                const struct prim__svr_options *opt, struct prim__svr **out,
                struct prim__svr_report *report)
{
    static const struct prim__svr_options defaults = {0};
    if (opt == NULL)
        opt = &defaults;
    if (xy == NULL || target == NULL || out == NULL)
        return PRIM_EINVAL;
    if (opt->folds < 0 || opt->folds == 1)
        return PRIM_EINVAL;
    int k = opt->folds == 0 ? DEFAULT_FOLDS : opt->folds;
    if (n < (size_t)k || n > (size_t)INT_MAX)
        return PRIM_EINVAL;
    if (!grid_ok(opt->c_grid, opt->n_c, false) || !grid_ok(opt->gamma_grid, opt->n_gamma, false) ||
        !grid_ok(opt->epsilon_grid, opt->n_epsilon, true))
        return PRIM_EINVAL;
    size_t cv_points = opt->cv_points == 0 ? DEFAULT_CV_POINTS : opt->cv_points;
    if (cv_points < (size_t)k)
        return PRIM_EINVAL;

    double mean = 0.0;
    for (size_t t = 0; t < n; t++) {
        if (!isfinite(xy[2 * t]) || !isfinite(xy[2 * t + 1]) || !isfinite(target[t]))
            return PRIM_ENUMERIC;
        mean += target[t];
    }
    mean /= (double)n;
    double var = 0.0;
    for (size_t t = 0; t < n; t++)
        var += (target[t] - mean) * (target[t] - mean);
    double spread = sqrt(var / (double)n);
    /* A constant target: any positive scale gives the same (constant) model. */
    if (!(spread > 1e-300))
        spread = fabs(mean) > 1e-300 ? fabs(mean) : 1.0;

    /* Grids, in the caller's units; the defaults scaled by the spread. */
    size_t n_c = opt->c_grid ? opt->n_c : PRIM_ARRAY_SIZE(default_c_rel);
    size_t n_gamma = opt->gamma_grid ? opt->n_gamma : PRIM_ARRAY_SIZE(default_gamma);
    size_t n_eps = opt->epsilon_grid ? opt->n_epsilon : PRIM_ARRAY_SIZE(default_epsilon_rel);

    pthread_once(&print_once, install_print_hook);

    int status = PRIM_ENOMEM;
    struct svm_node *nodes = prim__calloc(n, 3 * sizeof(*nodes));
    struct svm_node **x = prim__calloc(n, sizeof(*x));
    double *y = prim__calloc(n, sizeof(*y));
    struct svm_node **sub_x = prim__calloc(n, sizeof(*sub_x));
    double *sub_y = prim__calloc(n, sizeof(*sub_y));
    size_t *pos = prim__calloc(n, sizeof(*pos));
    double *grid = prim__calloc(n_c + n_gamma + n_eps, sizeof(*grid));
    if (!nodes || !x || !y || !sub_x || !sub_y || !pos || !grid)
        goto done;

    double *c_grid = grid, *gamma_grid = grid + n_c, *eps_grid = grid + n_c + n_gamma;
    for (size_t i = 0; i < n_c; i++)
        c_grid[i] = opt->c_grid ? opt->c_grid[i] : default_c_rel[i] * spread;
    for (size_t i = 0; i < n_gamma; i++)
        gamma_grid[i] = opt->gamma_grid ? opt->gamma_grid[i] : default_gamma[i];
    for (size_t i = 0; i < n_eps; i++)
        eps_grid[i] = opt->epsilon_grid ? opt->epsilon_grid[i] : default_epsilon_rel[i] * spread;

    for (size_t t = 0; t < n; t++) {
        nodes[3 * t] = (struct svm_node){1, xy[2 * t]};
        nodes[3 * t + 1] = (struct svm_node){2, xy[2 * t + 1]};
        nodes[3 * t + 2] = (struct svm_node){-1, 0.0};
        x[t] = &nodes[3 * t];
        y[t] = target[t];
    }
    struct svm_problem prob = {(int)n, y, x};

    /*
     * Cross-validation points: at most cv_points of them, spread evenly over the inputs by
     * farthest-point sampling (a random subset would leave gaps that favour wide kernels),
     * then shuffled with a fixed seed so that fold j mod k is a random sample of them.
     */
    size_t m = n < cv_points ? n : cv_points;
    farthest_points(xy, n, m, pos, sub_y);
    uint64_t rng = SHUFFLE_SEED;
    for (size_t j = m - 1; j > 0; j--) {
        size_t r = (size_t)(prim__splitmix64(&rng) % (uint64_t)(j + 1));
        size_t tmp = pos[j];
        pos[j] = pos[r];
        pos[r] = tmp;
    }

    /* The first setting with the lowest CV error wins: ties resolve by grid order. */
    double best_mse = HUGE_VAL, best_c = c_grid[0], best_gamma = gamma_grid[0];
    double best_eps = eps_grid[0];
    for (size_t ig = 0; ig < n_gamma; ig++) {
        for (size_t ic = 0; ic < n_c; ic++) {
            for (size_t ie = 0; ie < n_eps; ie++) {
                struct svm_parameter param;
                set_parameter(&param, c_grid[ic], gamma_grid[ig], eps_grid[ie],
                              TOLERANCE_CV_REL * spread);
                double mse;
                status = cross_validate(&prob, pos, m, k, &param, sub_x, sub_y, &mse);
                if (status < 0)
                    goto done;
                if (mse < best_mse) {
                    best_mse = mse;
                    best_c = c_grid[ic];
                    best_gamma = gamma_grid[ig];
                    best_eps = eps_grid[ie];
                }
            }
        }
    }
    if (!isfinite(best_mse)) {
        status = PRIM_ENUMERIC;
        goto done;
    }

    struct svm_parameter param;
    set_parameter(&param, best_c, best_gamma, best_eps, TOLERANCE_REL * spread);
    assert(svm_check_parameter(&prob, &param) == NULL);
    struct svm_model *trained = svm_train(&prob, &param);
    if (trained == NULL) {
        status = PRIM_ENOMEM;
        goto done;
    }
    struct prim__svr *svr = NULL;
    status = assemble_from_libsvm(trained, &svr);
    svm_free_and_destroy_model(&trained);
    if (status < 0)
        goto done;

    double train_se = 0.0;
    for (size_t t = 0; t < n; t++) {
        double e = prim__svr_predict(svr, xy[2 * t], xy[2 * t + 1]) - target[t];
        train_se += e * e;
    }
    if (!isfinite(train_se)) {
        prim__svr_free(svr);
        status = PRIM_ENUMERIC;
        goto done;
    }
    if (report != NULL) {
        report->c = best_c;
        report->gamma = best_gamma;
        report->epsilon = best_eps;
        report->cv_rmse = sqrt(best_mse);
        report->train_rmse = sqrt(train_se / (double)n);
        report->n_sv = svr->n_sv;
    }
    *out = svr;
    status = 0;

done:
    free(grid);
    free(pos);
    free(sub_y);
    free(sub_x);
    free(y);
    free(x);
    free(nodes);
    return status;
}

/*
 * Returns 0, PRIM_EINVAL (NULL out; gamma <= 0; n_sv > INT_MAX; n_sv > 0 with NULL sv_xy or
 * coef), PRIM_ENUMERIC (a number that is not finite) or PRIM_ENOMEM.
 */
int
prim__svr_from_parts(double gamma, double rho, size_t n_sv, const double *sv_xy, const double *coef,
                     struct prim__svr **out)
{
    if (out == NULL || n_sv > (size_t)INT_MAX)
        return PRIM_EINVAL;
    if (n_sv > 0 && (sv_xy == NULL || coef == NULL))
        return PRIM_EINVAL;
    if (!isfinite(gamma) || !isfinite(rho))
        return PRIM_ENUMERIC;
    if (gamma <= 0.0)
        return PRIM_EINVAL;
    for (size_t i = 0; i < n_sv; i++) {
        if (!isfinite(sv_xy[2 * i]) || !isfinite(sv_xy[2 * i + 1]) || !isfinite(coef[i]))
            return PRIM_ENUMERIC;
    }
    return assemble(gamma, rho, n_sv, sv_xy, coef, out);
}

void
prim__svr_free(struct prim__svr *svr)
{
    if (svr == NULL)
        return;
    free(svr->sv_nodes);
    free(svr->nodes);
    free(svr->coef);
    free(svr->sv);
    free(svr);
}

double
prim__svr_predict(const struct prim__svr *svr, double x, double y)
{
    assert(svr != NULL);
    return predict_node(&svr->model, x, y);
}

struct prim__svr_parts
prim__svr_parts(const struct prim__svr *svr)
{
    return (struct prim__svr_parts){.gamma = svr->gamma,
                                    .rho = svr->rho,
                                    .n_sv = svr->n_sv,
                                    .sv_xy = svr->sv,
                                    .coef = svr->coef};
}
