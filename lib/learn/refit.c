/* SPDX-License-Identifier: MIT */
/*
 * refit.c - the weights, and for free delays the delays, of trials given their sources
 * (demix.h), for held-out evaluation and the step-wise re-fits of actions 2 and 3: for
 * shared delays ridge-regularised least squares per signal (REFIT_RIDGE says why), for free
 * delays rounds of the free-delay fit's delays and weights steps with the sources fixed, the
 * first a matching pursuit over the lag grid. Any thread; each call has its own fit.
 */
#include <string.h>

#include "demix.h"
#include "fit.h"
#include "free_fit.h"
#include "private.h"
#include "shared_fit.h"
#include "spectral.h"

/* Sources fitted to one action, delayed as it had them, can be nearly dependent for another
 * action's signal (a Gram's determinant 1e-4 of its diagonal's product): least squares then
 * gives that signal weights of 100 that cancel and vary wildly from trial to trial, and the
 * weights' maps over length and duration (LWLR) become noise. The re-fit's ridge, relative
 * to the signal's sources' energy, keeps its weights the small ones that explain the trial
 * (at a cost of some 1e-4 in Q where the sources are independent). */
#define REFIT_RIDGE 1e-2

/* prim__demix_fit_weights_delays: at most this many rounds of delays then weights. */
#define FREE_FIT_ROUNDS 20
#define FREE_FIT_TOLERANCE 1e-8

/* The sources' spectral coordinates into f->S, checked finite. */
static int
load_sources(struct prim__fit *f, const double *sources)
{
    if (!prim__all_finite(sources, f->J * f->n))
        return PRIM_ENUMERIC;
    for (size_t j = 0; j < f->J; j++)
        prim__spectral_forward(&f->d, sources + j * f->n, f->S + j * f->n);
    return 0;
}

int
prim__demix_fit_weights(const struct prim__demix_data *data, size_t n_sources,
                        const double *sources, const double *delays, double *weights)
{
    if (!data || !data->x || !sources || !delays || !weights)
        return PRIM_EINVAL;
    size_t R = data->n_trials, I = data->n_signals, n = data->n_samples, J = n_sources, nw;
    int status = prim__fit_check_data(data, J, &nw);
    if (status)
        return status;
    if (!prim__all_finite(delays, I * J))
        return PRIM_ENUMERIC;
    struct prim__fit f;
    double *w = NULL;
    if ((status = prim__fit_init(&f, R, I, n, J, true, 0)))
        goto out;
    if ((status = load_sources(&f, sources)))
        goto out;
    for (size_t k = 0; k < I * J; k++)
        f.tau[k] = delays[k];
    /* The rows' spectral coordinates (the Grams are not needed). */
    for (size_t row = 0; row < R * I; row++)
        prim__spectral_forward(&f.d, data->x + row * n, f.xs + row * n);
    w = prim__calloc(nw, sizeof(*w));
    if (!w) {
        status = PRIM_ENOMEM;
        goto out;
    }
    if ((status = prim__shared_fit_final_weights(&f, REFIT_RIDGE, w)))
        goto out;
    if (!prim__all_finite(w, nw)) {
        status = PRIM_ENUMERIC;
        goto out;
    }
    memcpy(weights, w, nw * sizeof(*w));
out:
    free(w);
    prim__fit_fini(&f);
    return status;
}

int
prim__demix_fit_weights_delays(const struct prim__demix_data *data, size_t n_sources,
                               const double *sources, double *delays, double *weights)
{
    return prim__demix_fit_weights_delays_budget(data, n_sources, sources, FREE_FIT_ROUNDS, true,
                                                 delays, weights);
}

int
prim__demix_fit_weights_delays_budget(const struct prim__demix_data *data, size_t n_sources,
                                      const double *sources, int rounds, bool thorough,
                                      double *delays, double *weights)
{
    if (!data || !data->x || !sources || !delays || !weights || rounds <= 0)
        return PRIM_EINVAL;
    size_t R = data->n_trials, I = data->n_signals, n = data->n_samples, J = n_sources, nw;
    int status = prim__fit_check_data(data, J, &nw);
    if (status)
        return status;
    struct prim__fit f;
    if ((status = prim__fit_init(&f, R, I, n, J, false, 0)))
        goto out;
    if ((status = load_sources(&f, sources)))
        goto out;
    prim__fit_load(&f, data->x);
    /* From zero weights the first delays step is a matching pursuit over the lag grid; then
     * weights and delays alternate, each round lowering the cost. */
    double cost = f.total;
    for (int round = 0; round < rounds; round++) {
        prim__fit_save(&f, f.S_prev, f.tau_prev, f.w_prev);
        double c;
        bool global = round == 0 || round % PRIM__FIT_GRID_EVERY == 0;
        if ((status = prim__free_fit_delays(&f, global, thorough && round == 0)) ||
            (status = prim__free_fit_weights(&f, &c)))
            goto out;
        if (!(c <= cost)) {
            prim__fit_restore(&f, f.S_prev, f.tau_prev, f.w_prev);
            break;
        }
        bool done = cost - c <= FREE_FIT_TOLERANCE * cost;
        cost = c;
        if (done)
            break;
    }
    if (!prim__all_finite(f.w, nw)) {
        status = PRIM_ENUMERIC;
        goto out;
    }
    for (size_t k = 0; k < nw; k++)
        delays[k] = prim__spectral_wrap_delay(f.tau[k], n);
    memcpy(weights, f.w, nw * sizeof(*weights));
out:
    prim__fit_fini(&f);
    return status;
}
