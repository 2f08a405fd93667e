/* SPDX-License-Identifier: MIT */
/*
 * test-demix.c - anechoic demixing (the paper's Eq. 1) against mixtures made here with known
 * smooth periodic sources, weights and delays, shifted analytically (sums of cosines), plus
 * 1 % noise (noise RMS 1 % of the signal RMS), all from fixed seeds:
 *   one source and its shared delays recovered (up to sign and the global circular shift);
 *   three sources from the algorithm's own start beat PCA and come near the truth's Q;
 *   the cost never rises, shared and free; free delays fit per-trial-delay data better;
 *   held-out weights, the non-periodic step, shifts, determinism, argument checks.
 * Figures worth reporting are printed to stderr.
 */
#include <stdint.h>

#include "demix.h"
#include "harness.h"
#include "pca.h"
#include "private.h"

#define N 64
#define MAX_H 4

/* ---- Deterministic numbers ---------------------------------------------------------------- */

/* ---- Known mixtures ------------------------------------------------------------------------ */

/*
 * A smooth periodic source: harmonics 1 .. MAX_H, s(t) = sum a_h cos(2 pi h t / n + p_h),
 * amplitudes uniform in [0.1, 1), so that different sources have different spectral shapes
 * (sources that are nearly delayed copies of one another are not identifiable).
 */
struct source {
    double a[MAX_H + 1], p[MAX_H + 1];
};

static void
source_random(struct source *src, uint64_t *rng)
{
    double norm = 0.0;
    for (int h = 1; h <= MAX_H; h++) {
        src->a[h] = 0.1 + 0.9 * prim_test_uniform(rng);
        src->p[h] = PRIM_TAU * prim_test_uniform(rng);
        norm += src->a[h] * src->a[h];
    }
    /* Unit norm over n samples: each cosine has energy n / 2. */
    double scale = 1.0 / sqrt(norm * N / 2.0);
    for (int h = 1; h <= MAX_H; h++)
        src->a[h] *= scale;
}

/* s(t - tau) at t = 0 .. n - 1, analytically. */
static void
source_eval(const struct source *src, size_t n, double tau, double *out)
{
    for (size_t k = 0; k < n; k++) {
        double v = 0.0;
        for (int h = 1; h <= MAX_H; h++)
            v += src->a[h] * cos(PRIM_TAU * h * ((double)k - tau) / (double)n + src->p[h]);
        out[k] = v;
    }
}

struct mixture {
    size_t R, I, J;
    struct source src[8];
    double *tau; /* shared: I J; per trial: R I J */
    bool per_trial;
    double *w; /* R I J */
    double *x; /* R I N, with noise */
    double *clean;
};

static void
mixture_free(struct mixture *m)
{
    free(m->tau);
    free(m->w);
    free(m->x);
    free(m->clean);
}

/* Weights and (unless given) delays, then x = sum_j w s_j(t - tau) + 1 % noise. jitter > 0
 * makes per-trial delays tau_ij + U(-jitter, jitter). */
static void
mixture_make(struct mixture *m, size_t R, size_t I, size_t J, double jitter, uint64_t seed,
             const struct mixture *like)
{
    uint64_t rng = seed;
    memset(m, 0, sizeof(*m));
    m->R = R;
    m->I = I;
    m->J = J;
    m->per_trial = jitter > 0.0;
    if (like) {
        memcpy(m->src, like->src, sizeof(m->src));
    } else {
        for (size_t j = 0; j < J; j++)
            source_random(&m->src[j], &rng);
    }
    size_t ntau = m->per_trial ? R * I * J : I * J;
    m->tau = calloc(ntau, sizeof(double));
    m->w = calloc(R * I * J, sizeof(double));
    m->x = calloc(R * I * N, sizeof(double));
    m->clean = calloc(R * I * N, sizeof(double));
    ASSERT(m->tau && m->w && m->x && m->clean);
    double base[64 * 8];
    ASSERT(I * J <= PRIM_ARRAY_SIZE(base));
    for (size_t ij = 0; ij < I * J; ij++)
        base[ij] = like ? like->tau[ij] : N * prim_test_uniform(&rng);
    for (size_t k = 0; k < ntau; k++)
        m->tau[k] =
            m->per_trial ? base[k % (I * J)] + jitter * (2.0 * prim_test_uniform(&rng) - 1.0) : base[k];
    for (size_t k = 0; k < R * I * J; k++)
        m->w[k] = prim_test_normal(&rng);
    double s[N], energy = 0.0;
    for (size_t r = 0; r < R; r++) {
        for (size_t i = 0; i < I; i++) {
            double *row = m->clean + (r * I + i) * N;
            for (size_t j = 0; j < J; j++) {
                size_t t = m->per_trial ? (r * I + i) * J + j : i * J + j;
                source_eval(&m->src[j], N, m->tau[t], s);
                for (size_t k = 0; k < N; k++)
                    row[k] += m->w[(r * I + i) * J + j] * s[k];
            }
        }
    }
    for (size_t k = 0; k < R * I * N; k++)
        energy += m->clean[k] * m->clean[k];
    double sigma = 0.01 * sqrt(energy / (double)(R * I * N));
    for (size_t k = 0; k < R * I * N; k++)
        m->x[k] = m->clean[k] + sigma * prim_test_normal(&rng);
}

static struct prim__demix_data
mixture_data(const struct mixture *m)
{
    struct prim__demix_data d = {m->R, m->I, N, m->x};
    return d;
}

/* Q of the truth: the true sources, delays and weights. */
static double
truth_quality(const struct mixture *m)
{
    return prim__quality(m->x, m->clean, m->R * m->I * N);
}

static double
model_quality(const struct prim__demix_model *model, const double *x)
{
    size_t count = model->n_trials * model->n_signals * model->n_samples;
    double *xhat = calloc(count, sizeof(double));
    ASSERT(xhat);
    prim__demix_reconstruct(model->n_trials, model->n_signals, model->n_samples, model->n_sources,
                            model->sources, model->delays, model->shared_delays, model->weights,
                            xhat);
    double q = prim__quality(x, xhat, count);
    free(xhat);
    return q;
}

static double
pca_quality(const double *x, size_t rows, size_t k)
{
    double *comp = calloc(k * N, sizeof(double)), *xhat = calloc(rows * N, sizeof(double));
    ASSERT(comp && xhat);
    ASSERT_EQ(prim__pca_fit(x, rows, N, k, comp), 0);
    prim__pca_project(x, rows, N, k, comp, xhat);
    double q = prim__quality(x, xhat, rows * N);
    free(comp);
    free(xhat);
    return q;
}

static double
dot_self(const double *a, size_t n)
{
    double s = 0.0;
    for (size_t k = 0; k < n; k++)
        s += a[k] * a[k];
    return s;
}

static double
pearson(const double *a, const double *b, size_t n)
{
    double ma = 0.0, mb = 0.0, ab = 0.0, aa = 0.0, bb = 0.0;
    for (size_t k = 0; k < n; k++) {
        ma += a[k];
        mb += b[k];
    }
    ma /= (double)n;
    mb /= (double)n;
    for (size_t k = 0; k < n; k++) {
        ab += (a[k] - ma) * (b[k] - mb);
        aa += (a[k] - ma) * (a[k] - ma);
        bb += (b[k] - mb) * (b[k] - mb);
    }
    return ab / sqrt(aa * bb);
}

/* The circular shift c (and sign) that best aligns the truth with an estimate: the largest
 * |corr(est, truth(t - c))| over a fine grid, then golden-section refinement. */
static double
align(const struct source *truth, const double *est, double *corr)
{
    double s[N], best_c = 0.0, best = -1.0;
    for (int k = 0; k < 8 * N; k++) {
        double c = k / 8.0;
        source_eval(truth, N, c, s);
        double v = fabs(pearson(est, s, N));
        if (v > best) {
            best = v;
            best_c = c;
        }
    }
    double lo = best_c - 0.125, hi = best_c + 0.125, g = 0.5 * (sqrt(5.0) - 1.0);
    for (int it = 0; it < 60; it++) {
        double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
        source_eval(truth, N, a, s);
        double fa = fabs(pearson(est, s, N));
        source_eval(truth, N, b, s);
        double fb = fabs(pearson(est, s, N));
        if (fa > fb)
            hi = b;
        else
            lo = a;
    }
    best_c = 0.5 * (lo + hi);
    source_eval(truth, N, best_c, s);
    *corr = pearson(est, s, N);
    return best_c;
}

static double
circular(double d)
{
    d = fmod(d, (double)N);
    if (d < -N / 2.0)
        d += N;
    if (d >= N / 2.0)
        d -= N;
    return d;
}

static struct prim__demix_options
options(size_t J, bool shared, uint64_t seed)
{
    struct prim__demix_options o = {0};
    o.n_sources = J;
    o.shared_delays = shared;
    o.seed = seed;
    return o;
}

/* ---- 1. One source and its delays ----------------------------------------------------------- */

static void
test_one_source(void)
{
    struct mixture m;
    mixture_make(&m, 40, 10, 1, 0.0, 11, NULL);
    struct prim__demix_data d = mixture_data(&m);
    struct prim__demix_options o = options(1, true, 1);
    struct prim__demix_model model;
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);
    ASSERT_EQ(model.n_sources, 1);
    ASSERT_NEAR(sqrt(dot_self(model.sources, N)), 1.0, 1e-12);

    double corr;
    double c = align(&m.src[0], model.sources, &corr);
    /* est(t) = +-truth(t - c), so est(t - tau_hat) = +-truth(t - c - tau_hat): tau = c + tau_hat.
     */
    double worst = 0.0;
    for (size_t i = 0; i < m.I; i++) {
        double e = fabs(circular(m.tau[i] - model.delays[i] - c));
        worst = fmax(worst, e);
    }
    fprintf(stderr,
            "   one source: |corr| %.6f, worst delay error %.4f samples, Q %.6f "
            "(truth %.6f), %d iterations\n",
            fabs(corr), worst, model.q, truth_quality(&m), model.iterations);
    ASSERT(fabs(corr) > 0.999);
    ASSERT(worst < 0.05);
    prim__demix_model_fini(&model);
    mixture_free(&m);
}

/* ---- 2. Three sources from the algorithm's own start ------------------------------------- */

static void
test_three_sources(void)
{
    struct mixture m;
    mixture_make(&m, 40, 12, 3, 0.0, 22, NULL);
    struct prim__demix_data d = mixture_data(&m);
    struct prim__demix_options o = options(3, true, 2);
    struct prim__demix_model model;
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);
    double q_pca = pca_quality(m.x, m.R * m.I, 3), q_truth = truth_quality(&m);
    double q_rec = model_quality(&model, m.x);
    fprintf(stderr,
            "   three sources: Q %.6f (reconstructed %.6f), truth %.6f, PCA-3 %.6f, "
            "restart %d kept, %d iterations\n",
            model.q, q_rec, q_truth, q_pca, model.restart, model.iterations);
    ASSERT(q_truth > 0.9998);
    ASSERT(model.q > 0.99);
    ASSERT(model.q > q_pca);
    /* The model's cost is the reconstruction's. */
    ASSERT_NEAR(q_rec, model.q, 1e-9);
    /* Every source has unit norm. */
    for (size_t j = 0; j < 3; j++)
        ASSERT_NEAR(dot_self(model.sources + j * N, N), 1.0, 1e-12);
    prim__demix_model_fini(&model);
    mixture_free(&m);
}

/* ---- 3. The cost never rises ----------------------------------------------------------------- */

struct trace {
    int restart, iteration, calls;
    double last;
    bool rose;
};

static void
trace_progress(void *ctx, int restart, int iteration, double cost)
{
    struct trace *t = ctx;
    if (restart == t->restart && iteration > 1 && cost > t->last)
        t->rose = true;
    if (restart == t->restart && iteration != t->iteration + 1)
        t->rose = true; /* iterations are reported in order */
    if (restart != t->restart && iteration != 1)
        t->rose = true;
    t->restart = restart;
    t->iteration = iteration;
    t->last = cost;
    t->calls++;
}

static void
test_monotone(void)
{
    struct {
        size_t R, I, J;
        double jitter;
        bool shared;
    } cases[] = {
        {30, 8, 1, 0.0, true},  {30, 8, 2, 0.0, true},  {30, 8, 4, 0.0, true},
        {20, 6, 2, 2.0, false}, {20, 6, 3, 0.0, false}, {12, 5, 5, 4.0, false},
    };
    for (size_t c = 0; c < PRIM_ARRAY_SIZE(cases); c++) {
        struct mixture m;
        mixture_make(&m, cases[c].R, cases[c].I, cases[c].J, cases[c].jitter, 100 + c, NULL);
        struct prim__demix_data d = mixture_data(&m);
        struct prim__demix_options o = options(cases[c].J, cases[c].shared, 7 + c);
        o.restarts = 3;
        /* Ask for many iterations so the history is long. */
        o.tolerance = 1e-12;
        o.max_iterations = 80;
        struct trace t = {.restart = -1};
        o.progress = trace_progress;
        o.progress_ctx = &t;
        struct prim__demix_model model;
        ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);
        ASSERT(!t.rose);
        ASSERT(model.n_history >= 2);
        ASSERT_EQ(model.iterations, (long long)model.n_history);
        for (size_t k = 1; k < model.n_history; k++)
            ASSERT(model.history[k] <= model.history[k - 1]);
        /* The final cost, with the weights re-fitted, is at most the history's last entry
         * (which is |X|^2 minus what is explained, so good to rounding of |X|^2) and close to
         * it. */
        double last = model.history[model.n_history - 1];
        double xx = dot_self(m.x, m.R * m.I * N);
        if (!(model.cost <= last + 1e-12 * xx))
            FAIL("case %zu: cost %.17g, last %.17g", c, model.cost, last);
        ASSERT(model.cost >= last * (1.0 - 1e-3));
        ASSERT_NEAR(model_quality(&model, m.x), model.q, 1e-9);
        fprintf(stderr, "   case %zu (%s, J %zu): %d calls, %zu iterations kept, Q %.6f\n", c,
                cases[c].shared ? "shared" : "free", cases[c].J, t.calls, model.n_history, model.q);
        prim__demix_model_fini(&model);
        mixture_free(&m);
    }
}

/* ---- 4. Free delays on per-trial-delay data -------------------------------------------------- */

static void
test_free_delays(void)
{
    struct mixture m;
    mixture_make(&m, 30, 8, 2, 3.0, 33, NULL);
    struct prim__demix_data d = mixture_data(&m);
    struct prim__demix_options o = options(2, false, 3);
    struct prim__demix_model free_model, shared_model;
    ASSERT_EQ(prim__demix_fit(&d, &o, &free_model), 0);
    o.shared_delays = true;
    ASSERT_EQ(prim__demix_fit(&d, &o, &shared_model), 0);
    double q_free_rec = model_quality(&free_model, m.x);
    fprintf(stderr,
            "   per-trial delays (+-3 samples): free Q %.6f (reconstructed %.6f), "
            "shared Q %.6f, truth %.6f, PCA-2 %.6f\n",
            free_model.q, q_free_rec, shared_model.q, truth_quality(&m),
            pca_quality(m.x, m.R * m.I, 2));
    ASSERT(free_model.q > 0.99);
    ASSERT(free_model.q > shared_model.q);
    ASSERT_NEAR(q_free_rec, free_model.q, 1e-9);
    prim__demix_model_fini(&free_model);
    prim__demix_model_fini(&shared_model);
    mixture_free(&m);
}

/* ---- 5. Held-out weights, the non-periodic step, shifts ------------------------------------ */

static void
test_held_out(void)
{
    struct mixture train, test;
    mixture_make(&train, 40, 10, 3, 0.0, 44, NULL);
    mixture_make(&test, 15, 10, 3, 0.0, 45, &train);
    struct prim__demix_data d = mixture_data(&train), dt = mixture_data(&test);
    struct prim__demix_options o = options(3, true, 4);
    struct prim__demix_model model;
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);

    size_t nw = test.R * test.I * 3;
    double *w = calloc(nw, sizeof(double)), *xhat = calloc(test.R * test.I * N, sizeof(double));
    ASSERT(w && xhat);
    ASSERT_EQ(prim__demix_fit_weights(&dt, 3, model.sources, model.delays, w), 0);
    prim__demix_reconstruct(test.R, test.I, N, 3, model.sources, model.delays, true, w, xhat);
    double q_held = prim__quality(test.x, xhat, test.R * test.I * N);

    /* The truth's sources and delays with the re-fit's (ridge-regularised) weights. */
    double truth_src[3 * N];
    for (size_t j = 0; j < 3; j++)
        source_eval(&test.src[j], N, 0.0, truth_src + j * N);
    ASSERT_EQ(prim__demix_fit_weights(&dt, 3, truth_src, test.tau, w), 0);
    prim__demix_reconstruct(test.R, test.I, N, 3, truth_src, test.tau, true, w, xhat);
    double q_truth_ls = prim__quality(test.x, xhat, test.R * test.I * N);
    fprintf(stderr,
            "   held out: Q %.6f with the fitted sources (train Q %.6f), %.6f with the "
            "truth's, %.6f truth's weights\n",
            q_held, model.q, q_truth_ls, truth_quality(&test));
    /* The re-fit's ridge costs the truth's sources a little of their quality. */
    ASSERT(q_truth_ls >= truth_quality(&test) - 3e-4);
    ASSERT(q_held > q_truth_ls - 2e-4);

    /* Free delays of held-out trials, sources fixed: from the truth's sources, better than
     * the shared delays can do on them. (Not as good as the truth: each row's delays are a
     * multimodal search, and the greedy re-assignments plus the coordinate sweeps end some
     * rows a little short.) */
    struct mixture jit;
    mixture_make(&jit, 10, 6, 3, 5.0, 46, &train);
    struct prim__demix_data dj = mixture_data(&jit);
    size_t njw = jit.R * jit.I * 3;
    double *tau = calloc(njw, sizeof(double)), *wj = calloc(njw, sizeof(double));
    double *xj = calloc(jit.R * jit.I * N, sizeof(double));
    ASSERT(tau && wj && xj);
    ASSERT_EQ(prim__demix_fit_weights_delays(&dj, 3, truth_src, tau, wj), 0);
    prim__demix_reconstruct(jit.R, jit.I, N, 3, truth_src, tau, false, wj, xj);
    double q_free = prim__quality(jit.x, xj, jit.R * jit.I * N);
    ASSERT_EQ(prim__demix_fit_weights(&dj, 3, truth_src, train.tau, wj), 0);
    prim__demix_reconstruct(jit.R, jit.I, N, 3, truth_src, train.tau, true, wj, xj);
    double q_shared = prim__quality(jit.x, xj, jit.R * jit.I * N);
    fprintf(stderr,
            "   held out, +-5 sample jitter, the true sources: free delays Q %.6f, "
            "shared delays %.6f, truth %.6f\n",
            q_free, q_shared, truth_quality(&jit));
    ASSERT(q_free > 0.99);
    ASSERT(q_free > q_shared);
    /* The stated budget: the default is 20 rounds from the thorough pursuit, bit for bit;
     * the single pursuit (the training curves') does nearly as well on these trials. */
    double *tau2 = calloc(njw, sizeof(double)), *wj2 = calloc(njw, sizeof(double));
    ASSERT(tau2 && wj2);
    ASSERT_EQ(prim__demix_fit_weights_delays(&dj, 3, truth_src, tau, wj), 0);
    ASSERT_EQ(prim__demix_fit_weights_delays_budget(&dj, 3, truth_src, 20, true, tau2, wj2), 0);
    ASSERT(memcmp(tau, tau2, njw * sizeof(double)) == 0);
    ASSERT(memcmp(wj, wj2, njw * sizeof(double)) == 0);
    ASSERT_EQ(prim__demix_fit_weights_delays_budget(&dj, 3, truth_src, 20, false, tau2, wj2), 0);
    prim__demix_reconstruct(jit.R, jit.I, N, 3, truth_src, tau2, false, wj2, xj);
    double q_quick = prim__quality(jit.x, xj, jit.R * jit.I * N);
    fprintf(stderr, "   the same, one matching pursuit then 20 rounds: Q %.6f\n", q_quick);
    ASSERT(q_quick > q_shared);
    ASSERT(q_quick > q_free - 0.01);
    ASSERT_EQ(prim__demix_fit_weights_delays_budget(&dj, 3, truth_src, 0, false, tau2, wj2),
              PRIM_EINVAL);
    free(tau2);
    free(wj2);
    free(tau);
    free(wj);
    free(xj);
    mixture_free(&jit);

    free(w);
    free(xhat);
    prim__demix_model_fini(&model);
    mixture_free(&train);
    mixture_free(&test);
}

static void
test_remove_nonperiodic(void)
{
    size_t R = 3, I = 4, n = 50;
    double x[3 * 4 * 50], res[3 * 4 * 50], means[12], w0[12], m_true[12], w_true[12];
    uint64_t rng = 55;
    for (size_t row = 0; row < R * I; row++) {
        m_true[row] = 3.0 * prim_test_normal(&rng);
        w_true[row] = prim_test_normal(&rng);
        for (size_t k = 0; k < n; k++)
            x[row * n + k] = m_true[row] + w_true[row] * cos(PRIM_PI * (double)k / (double)n);
    }
    struct prim__demix_data d = {R, I, n, x};
    prim__demix_remove_nonperiodic(&d, means, w0, res);
    for (size_t row = 0; row < R * I; row++) {
        ASSERT_NEAR(means[row], m_true[row], 1e-12);
        ASSERT_NEAR(w0[row], w_true[row], 1e-12);
        for (size_t k = 0; k < n; k++)
            ASSERT_NEAR(res[row * n + k], 0.0, 1e-12);
    }
    /* A periodic part is left in the residual, its mean aside (least squares would take
     * some of it into s0, leaving the trial's seam in the residual): the weight and the
     * residual within 6 % of its amplitude, what its cubic term at the seam makes of the
     * two ends' lines. */
    double periodic[3 * 4 * 50];
    for (size_t row = 0; row < R * I; row++)
        for (size_t k = 0; k < n; k++) {
            double phase = 2.0 * PRIM_PI * (double)k / (double)n + (double)row;
            periodic[row * n + k] = 0.5 * sin(phase) + 0.2 * sin(2.0 * phase + 1.0);
            x[row * n + k] += periodic[row * n + k];
        }
    prim__demix_remove_nonperiodic(&d, means, w0, res);
    double worst_w0 = 0.0, worst_res = 0.0;
    for (size_t row = 0; row < R * I; row++) {
        double mean = 0.0;
        for (size_t k = 0; k < n; k++)
            mean += periodic[row * n + k] / (double)n;
        worst_w0 = fmax(worst_w0, fabs(w0[row] - w_true[row]));
        for (size_t k = 0; k < n; k++)
            worst_res = fmax(worst_res, fabs(res[row * n + k] - (periodic[row * n + k] - mean)));
    }
    fprintf(stderr, "   periodic part: w0 off by %.2e, residual by %.2e\n", worst_w0, worst_res);
    ASSERT(worst_w0 < 0.03);
    ASSERT(worst_res < 0.03);
    prim__demix_remove_nonperiodic(&d, means, w0, NULL);
}

static void
test_shift(void)
{
    uint64_t rng = 66;
    double s[N], out[N], back[N];
    for (size_t k = 0; k < N; k++)
        s[k] = prim_test_normal(&rng);
    /* Integer delays are rotations, bit for bit, whatever the content. */
    for (int t = -70; t <= 70; t += 7) {
        prim__demix_shift(s, N, (double)t, out);
        for (int k = 0; k < N; k++)
            ASSERT(out[k] == s[(((k - t) % N) + N) % N]);
    }
    /* Band-limited signals: tau then -tau is the identity, and a delay is the analytic one. */
    struct source src;
    source_random(&src, &rng);
    source_eval(&src, N, 0.0, s);
    for (int c = 0; c < 20; c++) {
        double tau = 64.0 * prim_test_uniform(&rng) - 16.0;
        double want[N];
        prim__demix_shift(s, N, tau, out);
        source_eval(&src, N, tau, want);
        for (int k = 0; k < N; k++)
            ASSERT_NEAR(out[k], want[k], 1e-13);
        prim__demix_shift(out, N, -tau, back);
        for (int k = 0; k < N; k++)
            ASSERT_NEAR(back[k], s[k], 1e-13);
    }
    /* A white signal (full band, Nyquist included) comes back exactly after tau then -tau
     * only without its Nyquist harmonic, which the delay scales by cos(pi tau). */
    for (size_t k = 0; k < N; k++)
        s[k] = prim_test_normal(&rng);
    double nyq = 0.0;
    for (size_t k = 0; k < N; k++)
        nyq += s[k] * ((k & 1) ? -1.0 : 1.0);
    for (size_t k = 0; k < N; k++)
        s[k] -= nyq / N * ((k & 1) ? -1.0 : 1.0);
    prim__demix_shift(s, N, 3.3, out);
    prim__demix_shift(out, N, -3.3, back);
    for (int k = 0; k < N; k++)
        ASSERT_NEAR(back[k], s[k], 1e-12);
    /* Long and odd signals: the kernel path (n > 256) and the odd-length spectrum. */
    size_t lens[] = {300, 301, 63};
    for (size_t c = 0; c < PRIM_ARRAY_SIZE(lens); c++) {
        size_t n = lens[c];
        double *a = calloc(n, sizeof(double)), *b = calloc(n, sizeof(double));
        double *want = calloc(n, sizeof(double));
        ASSERT(a && b && want);
        for (size_t k = 0; k < n; k++) {
            double t = (double)k;
            a[k] = cos(PRIM_TAU * 3.0 * t / (double)n + 0.4) +
                   0.5 * sin(PRIM_TAU * 17.0 * t / (double)n);
            want[k] = cos(PRIM_TAU * 3.0 * (t - 2.7) / (double)n + 0.4) +
                      0.5 * sin(PRIM_TAU * 17.0 * (t - 2.7) / (double)n);
        }
        prim__demix_shift(a, n, 2.7, b);
        for (size_t k = 0; k < n; k++)
            ASSERT_NEAR(b[k], want[k], 1e-11);
        free(a);
        free(b);
        free(want);
    }
}

/* ---- 6. Determinism ------------------------------------------------------------------------- */

static void
test_determinism(void)
{
    struct mixture m;
    mixture_make(&m, 20, 6, 2, 0.0, 77, NULL);
    struct prim__demix_data d = mixture_data(&m);
    for (int shared = 0; shared <= 1; shared++) {
        struct prim__demix_options o = options(2, shared, 99);
        o.restarts = 3;
        struct prim__demix_model a, b;
        ASSERT_EQ(prim__demix_fit(&d, &o, &a), 0);
        ASSERT_EQ(prim__demix_fit(&d, &o, &b), 0);
        size_t ntau = shared ? m.I * 2 : m.R * m.I * 2;
        ASSERT(memcmp(a.sources, b.sources, 2 * N * sizeof(double)) == 0);
        ASSERT(memcmp(a.delays, b.delays, ntau * sizeof(double)) == 0);
        ASSERT(memcmp(a.weights, b.weights, m.R * m.I * 2 * sizeof(double)) == 0);
        ASSERT_EQ(a.n_history, b.n_history);
        ASSERT(memcmp(a.history, b.history, a.n_history * sizeof(double)) == 0);
        ASSERT(a.cost == b.cost);
        ASSERT_EQ(a.restart, b.restart);
        ASSERT(a.seed == b.seed);
        prim__demix_model_fini(&a);
        prim__demix_model_fini(&b);
    }
    mixture_free(&m);
}

/* ---- Contract ------------------------------------------------------------------------------- */

static void
test_arguments(void)
{
    double x[2 * 3 * 8] = {0};
    struct prim__demix_data d = {2, 3, 8, x};
    struct prim__demix_options o = options(1, true, 0);
    struct prim__demix_model model = {0};
    ASSERT_EQ(prim__demix_fit(NULL, &o, &model), PRIM_EINVAL);
    ASSERT_EQ(prim__demix_fit(&d, NULL, &model), PRIM_EINVAL);
    ASSERT_EQ(prim__demix_fit(&d, &o, NULL), PRIM_EINVAL);
    o.n_sources = 0;
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), PRIM_EINVAL);
    o.n_sources = 9;
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), PRIM_EINVAL);
    o.n_sources = 1;
    o.tolerance = -1.0;
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), PRIM_EINVAL);
    o.tolerance = 0.0;
    struct prim__demix_data bad = {2, 3, 3, x};
    ASSERT_EQ(prim__demix_fit(&bad, &o, &model), PRIM_EINVAL);
    ASSERT(model.sources == NULL);
    /* All-zero data: nothing to explain, Q = 1, weights zero. */
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);
    ASSERT(model.q == 1.0);
    for (size_t k = 0; k < 6; k++)
        ASSERT(model.weights[k] == 0.0);
    prim__demix_model_fini(&model);
    prim__demix_model_fini(&model);
    prim__demix_model_fini(NULL);
    /* A NaN is PRIM_ENUMERIC and leaves the out-parameter alone. */
    x[5] = nan("");
    ASSERT_EQ(prim__demix_fit(&d, &o, &model), PRIM_ENUMERIC);
    double w[6] = {0}, s[8] = {1, 0, 0, 0, 0, 0, 0, 0}, tau[3] = {0};
    ASSERT_EQ(prim__demix_fit_weights(&d, 1, s, tau, w), PRIM_ENUMERIC);
    ASSERT_EQ(prim__demix_fit_weights_delays(&d, 1, s, tau, w), PRIM_ENUMERIC);
    x[5] = 0.0;
    ASSERT_EQ(prim__demix_fit_weights(&d, 0, s, tau, w), PRIM_EINVAL);
    ASSERT_EQ(prim__demix_fit_weights(&d, 1, NULL, tau, w), PRIM_EINVAL);
    ASSERT_EQ(prim__demix_fit_weights_delays(&d, 1, s, NULL, w), PRIM_EINVAL);
    /* Q's edge cases. */
    double z[3] = {0}, one[3] = {1, 1, 1};
    ASSERT(prim__quality(z, z, 3) == 1.0);
    ASSERT(prim__quality(z, one, 3) < -1e300);
    ASSERT(prim__quality(one, one, 3) == 1.0);
    ASSERT_NEAR(prim__quality(one, z, 3), 0.0, 0.0);
}

/* Odd n, a non-power-of-two even n: the direct DFT paths fit exactly too, shared and free
 * (checked through the time-domain reconstruction). */
static void
test_other_lengths(void)
{
    size_t lens[] = {50, 51};
    for (size_t c = 0; c < PRIM_ARRAY_SIZE(lens); c++) {
        size_t n = lens[c], R = 15, I = 5;
        double *x = calloc(R * I * n, sizeof(double)), *xh = calloc(R * I * n, sizeof(double));
        ASSERT(x && xh);
        uint64_t rng = 88 + c;
        double tau[5];
        for (size_t i = 0; i < I; i++)
            tau[i] = (double)n * prim_test_uniform(&rng);
        for (size_t r = 0; r < R; r++) {
            for (size_t i = 0; i < I; i++) {
                double w = prim_test_normal(&rng);
                for (size_t k = 0; k < n; k++) {
                    double t = ((double)k - tau[i]) / (double)n;
                    x[(r * I + i) * n + k] =
                        w * (cos(PRIM_TAU * t) + 0.4 * sin(2.0 * PRIM_TAU * t + 1.0));
                }
            }
        }
        struct prim__demix_data d = {R, I, n, x};
        for (int shared = 1; shared >= 0; shared--) {
            struct prim__demix_options o = options(1, shared, 5);
            o.restarts = 2;
            struct prim__demix_model model;
            ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);
            prim__demix_reconstruct(R, I, n, 1, model.sources, model.delays, shared, model.weights,
                                    xh);
            double q = prim__quality(x, xh, R * I * n);
            fprintf(stderr, "   n = %zu, noiseless one source, %s delays: Q %.12f\n", n,
                    shared ? "shared" : "free", model.q);
            ASSERT(model.q > 1.0 - 1e-9);
            ASSERT_NEAR(q, model.q, 1e-9);
            prim__demix_model_fini(&model);
        }
        free(x);
        free(xh);
    }
}

int
main(void)
{
    RUN(test_one_source);
    RUN(test_three_sources);
    RUN(test_monotone);
    RUN(test_free_delays);
    RUN(test_held_out);
    RUN(test_remove_nonperiodic);
    RUN(test_shift);
    RUN(test_determinism);
    RUN(test_arguments);
    RUN(test_other_lengths);
    return 0;
}
