/* SPDX-License-Identifier: MIT */
/*
 * demix.h - anechoic demixing (the paper's Eq. 1) of time-normalized action trials.
 *
 *     x_ri(k) = sum_j w_rij s_j(k - tau_ij)            (constrained: delays shared by trials)
 *     x_ri(k) = sum_j w_rij s_j(k - tau_rij)           (unconstrained: delays per trial)
 *
 * for trial r, signal i, sample k of n (phase 2 pi k / n: each trial is one period of the
 * leading oscillator, so sources are periodic and delays are circular, in samples, not
 * necessarily whole). Means and the non-periodic source s0 = cos(phi / 2) are removed first
 * (prim__demix_remove_nonperiodic), as the paper's step-wise regression does.
 *
 * Fitted in the Fourier domain, after Omlor and Giese (2011) and Chiovetto, d'Avella and
 * Giese (2013): alternating least squares for the weights (real, per trial and signal), the
 * sources' Fourier coefficients (complex, per harmonic, over all trials and signals) and the
 * delays (a grid search over the cross-spectrum, refined below one sample); each step can
 * only lower the cost, so the cost never rises. Several restarts; the best is kept with its
 * seed. LAPACK does every solve (the small Cholesky inverses in LAPACK's own arithmetic,
 * cholesky.h). Single-threaded, any thread; no global state.
 */
#ifndef PRIM_DEMIX_H
#define PRIM_DEMIX_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "prim.h"

/* Trials to demix: x[(r * n_signals + i) * n_samples + k]. Borrowed. */
struct prim__demix_data {
    size_t n_trials, n_signals, n_samples;
    const double *x;
};

struct prim__demix_options {
    size_t n_sources;     /* >= 1 */
    bool shared_delays;   /* the paper's constraint: tau_ij the same for every trial */
    int max_iterations;   /* per restart; 0 = default (300) */
    double tolerance;     /* stop when an iteration lowers the cost by less than this
                           * fraction of it; 0 = default (1e-6) */
    int restarts;         /* 0 = default (4) */
    uint64_t seed;        /* of the random starts; the same seed, the same result */
    /* Optional progress: called once an iteration. */
    void (*progress)(void *ctx, int restart, int iteration, double cost);
    void *progress_ctx;
};

struct prim__demix_model {
    size_t n_sources, n_signals, n_samples, n_trials;
    bool shared_delays;
    double *sources;   /* owned, n_sources * n_samples; each of unit norm */
    double *delays;    /* owned, samples: shared n_signals * n_sources [i * J + j];
                        * else n_trials * n_signals * n_sources [(r * I + i) * J + j] */
    double *weights;   /* owned, n_trials * n_signals * n_sources [(r * I + i) * J + j] */
    double cost;       /* |X - Xhat|_F^2 */
    double q;          /* 1 - cost / |X|_F^2 */
    int iterations;    /* of the kept restart */
    int restart;       /* which restart was kept */
    uint64_t seed;     /* the seed that restart started from */
    double *history;   /* owned, cost after each iteration of the kept restart */
    size_t n_history;
};

/* Fits a model. Returns 0, PRIM_EINVAL, PRIM_ENUMERIC (a solve failed) or PRIM_ENOMEM. */
int prim__demix_fit(const struct prim__demix_data *data, const struct prim__demix_options *opt,
                    struct prim__demix_model *out);

void prim__demix_model_fini(struct prim__demix_model *model);

/*
 * Least-squares weights of given sources with given shared delays (n_signals * n_sources)
 * for (new) trials, with a small ridge (a signal's delayed sources can be nearly dependent):
 * weights[(r * I + i) * J + j]. Held-out evaluation and the step-wise re-fits of actions 2
 * and 3 use it. Returns 0, PRIM_EINVAL, PRIM_ENUMERIC or PRIM_ENOMEM.
 */
int prim__demix_fit_weights(const struct prim__demix_data *data, size_t n_sources,
                            const double *sources, const double *delays, double *weights);

/*
 * For the unconstrained model on new trials: delays and weights per trial (delays
 * [(r * I + i) * J + j] as in the model), sources fixed.
 */
int prim__demix_fit_weights_delays(const struct prim__demix_data *data, size_t n_sources,
                                   const double *sources, double *delays, double *weights);

/*
 * The same with a stated budget: at most `rounds` (> 0) rounds of delays then weights, the
 * first a matching pursuit over the lag grid, once (thorough false) or once with each source
 * first and once freely (thorough true, what prim__demix_fit_weights_delays does, with 20
 * rounds). A smaller budget never gives a lower cost than the greedy first round's.
 */
int prim__demix_fit_weights_delays_budget(const struct prim__demix_data *data, size_t n_sources,
                                          const double *sources, int rounds, bool thorough,
                                          double *delays, double *weights);

/*
 * Xhat from sources, delays and weights; shared_delays says which delay layout. xhat has
 * n_trials * n_signals * n_samples entries.
 */
void prim__demix_reconstruct(size_t n_trials, size_t n_signals, size_t n_samples,
                             size_t n_sources, const double *sources, const double *delays,
                             bool shared_delays, const double *weights, double *xhat);

/* A periodic signal of n samples delayed by tau samples (band-limited, via its DFT). */
void prim__demix_shift(const double *s, size_t n, double tau, double *out);

/*
 * The step-wise regression's first step: for every trial and signal, m + w0 s0(k) with
 * s0(k) = cos(pi k / n) (the paper's cos(phi / 2): 1 at the start, -1 at the end of the
 * period), w0 the weight that closes the residual into a period (its start meets its end,
 * each extrapolated by a line through its first or last 6 samples) and m its mean. Writes
 * means and w0 (n_trials * n_signals) and, if residual is not NULL, x minus the fit.
 */
void prim__demix_remove_nonperiodic(const struct prim__demix_data *data, double *means,
                                    double *w0, double *residual);

/* Q = 1 - |x - xhat|^2 / |x|^2 over n numbers (1 when x is all zero and xhat equals it). */
double prim__quality(const double *x, const double *xhat, size_t n);

#endif /* PRIM_DEMIX_H */
