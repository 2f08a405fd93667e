/* SPDX-License-Identifier: MIT */
/*
 * demix.c - anechoic demixing of periodic trials (demix.h), the paper's Eq. 1 without the
 * means and the non-periodic source (section 2.3's step-wise regression removes those first,
 * nonperiodic.c):
 *
 *     x_ri(k) = sum_j w_rij s_j(k - tau_ij)      shared delays (the paper's constraint)
 *     x_ri(k) = sum_j w_rij s_j(k - tau_rij)     free delays (Omlor and Giese 2011)
 *
 * (r trial, i signal, j source, k sample of n), minimizing the cost |X - Xhat|_F^2 of Fig. 4's
 * Q = 1 - |X - Xhat|^2 / |X|^2: prim__demix_fit, its restarts, their starts and iterations.
 * The rest of demix.h is refit.c's (the weights and delays of new trials) and
 * reconstruct.c's (shifts, Xhat and Q).
 *
 * Alternating least squares after Chiovetto, d'Avella and Giese (2013), every step an exact
 * minimization (or at least a decrease) of the cost with the other unknowns fixed, all of it
 * in spectral coordinates (spectral.c), where a delay by tau is a rotation R(tau) of each
 * harmonic. One iteration (in the order 3, 1, 2 for free delays, after the start's weights):
 *   1. delays, one at a time with the weights it touches re-fitted exactly (delay_search.c,
 *      the cost of one delay delay_cost.c): in the global iterations (the first
 *      PRIM__FIT_GRID_FIRST and every PRIM__FIT_GRID_EVERY-th) the lag grid is searched and
 *      each unit's delays are re-assigned greedily first; the others refine around the
 *      current delays;
 *   2. weights, per trial and signal, real least squares on the J delayed sources (for
 *      shared delays implicitly, shared_fit.c; for free delays free_fit.c);
 *   3. sources, per harmonic the complex least squares over all rows by its normal
 *      equations (shared_fit.c, free_fit.c), over-relaxed, then each source scaled to unit
 *      norm, the scale moved into the weights (fit.c, which holds the state of a fit and the
 *      steps both fits take alike).
 * Every solve is linalg.c's: LAPACK's Cholesky, or where normal equations are singular or
 * nearly so a pseudo-inverse, which still gives a minimizer.
 *
 * Starts, restart by restart, the lowest final cost kept (with its index and seed):
 *   0  the principal components of all rows (the eigenvectors of X^T X, prim__pca_fit's
 *      components), zero delays: the first cost is PCA's with as many components, so the fit
 *      never does worse than PCA;
 *   1  shared delays: greedy deflation, one source at a time fitted (single-source, from the
 *      first principal component) to what the sources before leave; free delays: the
 *      shared-delay fit (restarts 0 and 1) with its delays copied to every trial;
 *   2  shared delays: the whitened greedy start, sources found one at a time as the best
 *      single source of the projectors onto each signal's top J principal directions (where
 *      every true delayed source explains everything), from WHITE_TRIES starts each;
 *   3.. (and 2 for free delays) Gaussian spectral coordinates from the library's generator
 *      (random.h), its seed the stream of opt->seed for the restart index (never rand()).
 * Stopping rule: a restart stops after max_iterations, or once an iteration lowers the cost by
 * no more than tolerance times the cost before it, or when rounding makes an iteration raise
 * it (the iteration is then undone, so the history never rises). The history holds the cost
 * of the state after each iteration: for shared delays the new sources with the weights of
 * step 2 (re-fitted in the next iteration), for free delays after step 2.
 * The model's cost is recomputed from the final least-squares weights (<= the last entry).
 *
 * Single-threaded, any thread, no global state; the same seed gives bit-identical results.
 */
#include <math.h>
#include <string.h>

#include "demix.h"
#include "fit.h"
#include "free_fit.h"
#include "linalg.h"
#include "private.h"
#include "random.h"
#include "shared_fit.h"
#include "spectral.h"

#define DEFAULT_MAX_ITERATIONS 300
#define DEFAULT_TOLERANCE 1e-6
#define DEFAULT_RESTARTS 4

/* Starts of each single-source fit of the whitened start. */
#define WHITE_TRIES 4

static int
fit_weights_step(struct prim__fit *f, double *cost)
{
    return f->shared ? prim__shared_fit_weights(f, cost) : prim__free_fit_weights(f, cost);
}

/* Runs one restart from f->S and zero delays (or f->tau); its history into f->hist. */
static int
fit_restart(struct prim__fit *f, const struct prim__demix_options *opt, int restart, int max_it,
            double tol, bool keep_tau, double *cost_out, size_t *n_hist)
{
    double cost;
    size_t nh = 0;
    if (!keep_tau)
        memset(f->tau, 0, prim__fit_tau_count(f) * sizeof(*f->tau));
    int status = fit_weights_step(f, &cost);
    if (status)
        return status;
    for (int it = 1; it <= max_it; it++) {
        prim__fit_save(f, f->S_prev, f->tau_prev, f->w_prev);
        double c;
        if (f->shared) {
            /* Delays first (they need only the Grams) with the weights the sources step
             * needs; the cost is that of the new sources with those weights. */
            if ((status = prim__shared_fit_delays(f, prim__fit_global_iteration(it))) ||
                (status = prim__shared_fit_sources(f)))
                return status;
            prim__fit_over_relax(f);
            prim__fit_normalize(f);
            c = prim__shared_fit_cost(f);
        } else {
            if ((status = prim__free_fit_sources(f)))
                return status;
            prim__fit_over_relax(f);
            prim__fit_normalize(f);
            if ((status = prim__free_fit_delays(f, prim__fit_global_iteration(it), false)) ||
                (status = prim__free_fit_weights(f, &c)))
                return status;
        }
        if (!(c <= cost)) {
            /* Rounding (or a non-finite value): undo the iteration and stop. */
            prim__fit_restore(f, f->S_prev, f->tau_prev, f->w_prev);
            break;
        }
        f->hist[nh++] = c;
        if (opt->progress)
            opt->progress(opt->progress_ctx, restart, it, c);
        bool done = cost - c <= tol * cost;
        cost = c;
        if (done)
            break;
    }
    *cost_out = cost;
    *n_hist = nh;
    return 0;
}

/* Source j of f and its delays (in every unit) those of the single-source fit g. */
static void
take_source(struct prim__fit *f, size_t j, const struct prim__fit *g)
{
    size_t n = f->n, J = f->J;
    memcpy(f->S + j * n, g->S, n * sizeof(double));
    for (size_t k = 0; k < prim__fit_tau_count(g); k++)
        f->tau[k * J + j] = g->tau[k];
}

/*
 * The greedy start of restart 1: one source at a time, each the single-source fit (from
 * the first principal component) of what the sources before it leave, the residual then
 * reduced by that source's least-squares contribution. Writes f->S and f->tau.
 */
static int
deflation_start(struct prim__fit *f, int max_it, double tol)
{
    size_t n = f->n, J = f->J, I = f->I, R = f->R, rows = R * I;
    struct prim__fit g;
    struct prim__demix_options quiet = {0};
    int status = prim__fit_init(&g, R, I, n, 1, f->shared, (size_t)max_it);
    if (status)
        goto out;
    if (f->shared) {
        memcpy(g.C, f->C, I * n * n * sizeof(double));
        memcpy(g.Ci, f->Ci, I * sizeof(double));
    } else {
        memcpy(g.xs, f->xs, rows * n * sizeof(double));
        memcpy(g.xx, f->xx, rows * sizeof(double));
    }
    for (size_t j = 0; j < J; j++) {
        if ((status = prim__fit_pca_start(&g)))
            goto out;
        memcpy(g.S, g.start, n * sizeof(double));
        double cost;
        size_t nh;
        if ((status = fit_restart(&g, &quiet, 0, max_it, tol, false, &cost, &nh)))
            goto out;
        take_source(f, j, &g);
        if (j + 1 == J)
            break;
        /* The weights of the state kept (Y and P, or w), then the residual. */
        if ((status = fit_weights_step(&g, &cost)))
            goto out;
        if (f->shared) {
            /* C' = (X - w a)^T (X - w a) = C - y^T a - a^T y + p a^T a, y = w^T X. */
            for (size_t i = 0; i < I; i++) {
                double *C = g.C + i * n * n, *a = g.A;
                const double *y = g.Y + i * n;
                double p = g.P[i];
                prim__fit_delayed(&g, i, a);
                for (size_t u = 0; u < n; u++)
                    for (size_t v = 0; v < n; v++)
                        C[u * n + v] += p * a[u] * a[v] - y[u] * a[v] - a[u] * y[v];
                g.Ci[i] = prim__linalg_trace(C, n);
            }
        } else {
            for (size_t row = 0; row < rows; row++) {
                double *x = g.xs + row * n;
                prim__fit_delayed(&g, row, g.A);
                prim__linalg_axpy(-g.w[row], g.A, x, n);
                g.xx[row] = prim__linalg_dot(x, x, n);
            }
        }
    }
out:
    prim__fit_fini(&g);
    return status;
}

/* Random unit sources, drawn from a generator seeded with seed. */
static void
random_start(struct prim__fit *f, uint64_t seed)
{
    struct prim__random g;
    prim__random_seed(&g, seed);
    size_t n = f->n;
    for (size_t j = 0; j < f->J; j++) {
        double *s = f->S + j * n;
        for (size_t k = 0; k < n; k++)
            s[k] = prim__random_normal(&g);
        double nu = sqrt(prim__linalg_dot(s, s, n));
        for (size_t k = 0; k < n; k++)
            s[k] /= nu;
    }
}

/*
 * The start of a free-delay fit's restart 1: the shared-delay fit of the same data (its
 * PCA and deflation restarts), its delays copied to every trial. Writes f->S and f->tau.
 */
static int
shared_start(struct prim__fit *f, const struct prim__demix_data *data,
             const struct prim__demix_options *opt)
{
    struct prim__demix_options o = *opt;
    o.shared_delays = true;
    o.restarts = 2;
    o.progress = NULL;
    struct prim__demix_model m;
    int status = prim__demix_fit(data, &o, &m);
    if (status)
        return status;
    size_t n = f->n, IJ = f->I * f->J;
    for (size_t j = 0; j < f->J; j++)
        prim__spectral_forward(&f->d, m.sources + j * n, f->S + j * n);
    for (size_t r = 0; r < f->R; r++)
        memcpy(f->tau + r * IJ, m.delays, IJ * sizeof(double));
    prim__demix_model_fini(&m);
    return 0;
}

/*
 * The whitened greedy start (shared delays): each signal's Gram replaced by the projector
 * onto its top J principal directions, so that every true delayed source lies in every
 * signal's subspace and each is a best single source; the sources found one at a time, each
 * single-source fit followed by removing its delayed source from every subspace. Writes
 * f->S and f->tau. Returns 0, PRIM_ENUMERIC or PRIM_ENOMEM.
 */
static int
whitened_start(struct prim__fit *f, int max_it, double tol, uint64_t seed)
{
    size_t n = f->n, J = f->J, I = f->I, R = f->R;
    struct prim__fit g;
    struct prim__demix_options quiet = {0};
    double *V = prim__calloc2(n, n, sizeof(double)), *lambda = prim__calloc(n, sizeof(double));
    int status = prim__fit_init(&g, R, I, n, 1, true, (size_t)max_it);
    if (!status && (!V || !lambda))
        status = PRIM_ENOMEM;
    if (status)
        goto out;
    for (size_t i = 0; i < I; i++) {
        memcpy(V, f->C + i * n * n, n * n * sizeof(double));
        if ((status = prim__linalg_sym_eigen('U', n, V, lambda)))
            goto out;
        double *P = g.C + i * n * n;
        for (size_t k = 0; k < J; k++) {
            const double *v = V + (n - 1 - k) * n;
            for (size_t u = 0; u < n; u++)
                prim__linalg_axpy(v[u], v, P + u * n, n);
        }
        g.Ci[i] = (double)J;
    }
    for (size_t j = 0; j < J; j++) {
        /* Several starts, the best kept: the single-source problem has local maxima. */
        double best = HUGE_VAL;
        for (int t = 0; t < WHITE_TRIES; t++) {
            if (t == 0) {
                if ((status = prim__fit_pca_start(&g)))
                    goto out;
                memcpy(g.S, g.start, n * sizeof(double));
            } else {
                random_start(&g, prim__random_stream_seed(seed, j * WHITE_TRIES + (size_t)t));
            }
            double cost;
            size_t nh;
            if ((status = fit_restart(&g, &quiet, 0, max_it, tol, false, &cost, &nh)))
                goto out;
            if (cost < best) {
                best = cost;
                take_source(f, j, &g);
            }
        }
        if (j + 1 == J)
            break;
        memcpy(g.S, f->S + j * n, n * sizeof(double));
        for (size_t i = 0; i < I; i++)
            g.tau[i] = f->tau[i * J + j];
        /* P' = P - q q^T, q the unit projection of the delayed source on P's subspace. */
        for (size_t i = 0; i < I; i++) {
            double *P = g.C + i * n * n, *a = g.A, *q = g.E;
            prim__fit_delayed(&g, i, a);
            prim__linalg_sym_mul(n, P, a, q);
            double nq = sqrt(prim__linalg_dot(q, q, n));
            if (!(nq > 1e-12))
                continue;
            for (size_t u = 0; u < n; u++)
                q[u] /= nq;
            for (size_t u = 0; u < n; u++)
                prim__linalg_axpy(-q[u], q, P + u * n, n);
            g.Ci[i] = prim__linalg_trace(P, n);
        }
    }
out:
    prim__fit_fini(&g);
    free(lambda);
    free(V);
    return status;
}

int
prim__demix_fit(const struct prim__demix_data *data, const struct prim__demix_options *opt,
                struct prim__demix_model *out)
{
    if (!data || !opt || !out || !data->x)
        return PRIM_EINVAL;
    if (opt->max_iterations < 0 || opt->restarts < 0 || !(opt->tolerance >= 0.0) ||
        !isfinite(opt->tolerance))
        return PRIM_EINVAL;
    size_t R = data->n_trials, I = data->n_signals, n = data->n_samples, J = opt->n_sources, nw;
    int status = prim__fit_check_data(data, J, &nw);
    if (status)
        return status;
    int max_it = opt->max_iterations ? opt->max_iterations : DEFAULT_MAX_ITERATIONS;
    int restarts = opt->restarts ? opt->restarts : DEFAULT_RESTARTS;
    double tol = opt->tolerance > 0.0 ? opt->tolerance : DEFAULT_TOLERANCE;

    struct prim__fit f;
    struct prim__demix_model m = {0};
    if ((status = prim__fit_init(&f, R, I, n, J, opt->shared_delays, (size_t)max_it)))
        goto fail;
    prim__fit_load(&f, data->x);
    if ((status = prim__fit_pca_start(&f)))
        goto fail;

    double best = HUGE_VAL;
    size_t best_hist = 0;
    for (int r = 0; r < restarts; r++) {
        uint64_t seed = prim__random_stream_seed(opt->seed, (uint64_t)r);
        bool keep_tau = false;
        if (r == 0) {
            memcpy(f.S, f.start, J * n * sizeof(*f.S));
        } else if (r == 2 && J > 1 && f.shared) {
            if ((status = whitened_start(&f, max_it, tol, seed)))
                goto fail;
            keep_tau = true;
        } else if (r == 1 && !f.shared) {
            if ((status = shared_start(&f, data, opt)))
                goto fail;
            keep_tau = true;
        } else if (r == 1 && J > 1) {
            if ((status = deflation_start(&f, max_it, tol)))
                goto fail;
            keep_tau = true;
        } else {
            random_start(&f, seed);
        }
        double cost;
        size_t nh;
        if ((status = fit_restart(&f, opt, r, max_it, tol, keep_tau, &cost, &nh)))
            goto fail;
        if (cost < best || r == 0) {
            best = cost;
            prim__fit_save(&f, f.S_best, f.tau_best, f.w_best);
            memcpy(f.hist_best, f.hist, nh * sizeof(*f.hist));
            best_hist = nh;
            m.restart = r;
            m.seed = seed;
        }
    }
    prim__fit_restore(&f, f.S_best, f.tau_best, f.w_best);

    size_t ntau = prim__fit_tau_count(&f);
    m.n_sources = J;
    m.n_signals = I;
    m.n_samples = n;
    m.n_trials = R;
    m.shared_delays = opt->shared_delays;
    m.sources = prim__calloc2(J, n, sizeof(double));
    m.delays = prim__calloc(ntau, sizeof(double));
    m.weights = prim__calloc(nw, sizeof(double));
    m.history = prim__calloc(best_hist, sizeof(double));
    if (!m.sources || !m.delays || !m.weights || !m.history) {
        status = PRIM_ENOMEM;
        goto fail;
    }
    for (size_t j = 0; j < J; j++)
        prim__spectral_inverse(&f.d, f.S + j * n, m.sources + j * n);
    for (size_t k = 0; k < ntau; k++)
        m.delays[k] = prim__spectral_wrap_delay(f.tau[k], n);
    if (f.shared) {
        if ((status = prim__shared_fit_final_weights(&f, 0.0, m.weights)))
            goto fail;
    } else {
        memcpy(m.weights, f.w, nw * sizeof(double));
    }
    m.cost = prim__fit_cost(&f, m.weights);
    m.q = f.total > 0.0 ? 1.0 - m.cost / f.total : 1.0;
    memcpy(m.history, f.hist_best, best_hist * sizeof(double));
    m.n_history = best_hist;
    m.iterations = (int)best_hist;
    if (!prim__all_finite(m.sources, J * n) || !prim__all_finite(m.weights, nw) ||
        !isfinite(m.cost)) {
        status = PRIM_ENUMERIC;
        goto fail;
    }
    prim__fit_fini(&f);
    *out = m;
    return 0;
fail:
    prim__demix_model_fini(&m);
    prim__fit_fini(&f);
    return status;
}

void
prim__demix_model_fini(struct prim__demix_model *model)
{
    if (!model)
        return;
    free(model->sources);
    free(model->delays);
    free(model->weights);
    free(model->history);
    memset(model, 0, sizeof(*model));
}
