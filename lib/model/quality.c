/* SPDX-License-Identifier: MIT */
/*
 * quality.c - `prim eval`: how well a model reconstructs a take, against PCA.
 *
 * The take is cut into actions like a training take, and each action is seen in the frame
 * training saw it in (trial.h: a gait cycle from left heel strike to left heel strike, a
 * standing reach with the right hand), so a take and its mirror image score the same. Each
 * action's signals lose their means and s0 weights as in training (the Fig. 4 kind of
 * residual), then are rebuilt from the model's sources with its delays, weights re-fitted,
 * and from as many of the model's PCA components (learned from the same training takes),
 * weights re-fitted: the fair comparison on data neither has seen.
 * Q = 1 - |R - Rhat|^2 / |R|^2 over all the actions.
 */
#include <math.h>
#include <string.h>

#include "clip.h"
#include "demix.h"
#include "model.h"
#include "pca.h"
#include "private.h"
#include "segment.h"
#include "signals.h"
#include "trial.h"

/* Squared errors of one action's residual rebuilt by the model and by PCA. */
static int
eval_action(const struct prim_model *m, const struct prim_clip *clip, const struct prim__action *a,
            double *err, double *err_pca, double *energy)
{
    const struct prim__action_model *am = &m->actions[a->type];
    size_t n = m->n_samples, len = PRIM__SIGNALS * n;
    size_t k = am->present ? am->n_sources : m->n_sources;
    if (k > m->n_pca)
        k = m->n_pca;
    double *x = prim__reallocarray(NULL, 4 * len, sizeof(double));
    double *w = prim__reallocarray(NULL, PRIM__SIGNALS, (k ? k : 1) * sizeof(double));
    double *delays = prim__reallocarray(NULL, PRIM__SIGNALS, (k ? k : 1) * sizeof(double));
    double means[PRIM__SIGNALS], w0[PRIM__SIGNALS];
    int rc = x && w && delays ? 0 : PRIM_ENOMEM;
    if (rc == 0)
        rc = prim__trial_sample(clip, a, n, x);
    if (rc != 0)
        goto out;
    double *res = x + len, *xhat = x + 2 * len, *phat = x + 3 * len;
    struct prim__demix_data d = {1, PRIM__SIGNALS, n, x};
    prim__demix_remove_nonperiodic(&d, means, w0, res);
    for (size_t i = 0; i < PRIM__SIGNALS; i++)
        for (size_t j = 0; j < k; j++)
            delays[i * k + j] = m->delays[i * m->n_sources + j];
    struct prim__demix_data r = {1, PRIM__SIGNALS, n, res};
    rc = prim__demix_fit_weights(&r, k, m->sources, delays, w);
    if (rc != 0)
        goto out;
    prim__demix_reconstruct(1, PRIM__SIGNALS, n, k, m->sources, delays, true, w, xhat);
    prim__pca_project(res, PRIM__SIGNALS, n, k, m->pca, phat);
    for (size_t i = 0; i < len; i++) {
        *err += (res[i] - xhat[i]) * (res[i] - xhat[i]);
        *err_pca += (res[i] - phat[i]) * (res[i] - phat[i]);
        *energy += res[i] * res[i];
    }
out:
    free(x);
    free(w);
    free(delays);
    return rc;
}

static int
eval_take(const struct prim_model *model, const char *path, const char *asf, double *q,
          double *q_pca, size_t *actions, struct prim_error *err)
{
    if (model == NULL || path == NULL || q == NULL || q_pca == NULL || actions == NULL)
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a model, a take and outputs");
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    struct prim__segmentation seg = {0};
    int rc = prim_take_load(path, asf, &take, err);
    if (rc == 0)
        rc = prim_clip_from_take(take, &clip, err);
    if (rc == 0)
        rc = prim__segment_clip(clip, &seg);
    if (rc == 0 && seg.n_actions == 0)
        rc = prim__error(err, PRIM_ERANGE, path, 0, "nothing to evaluate: %s", seg.note);
    double e = 0.0, ep = 0.0, energy = 0.0;
    for (size_t i = 0; rc == 0 && i < seg.n_actions; i++)
        rc = eval_action(model, clip, &seg.actions[i], &e, &ep, &energy);
    if (rc == 0) {
        *q = energy > 0.0 ? 1.0 - e / energy : 1.0;
        *q_pca = energy > 0.0 ? 1.0 - ep / energy : 1.0;
        *actions = seg.n_actions;
    }
    prim__segmentation_fini(&seg);
    prim_clip_free(clip);
    prim_take_free(take);
    return rc;
}

int
prim_eval(const struct prim_model *model, const char *path, const char *asf, double *q,
          double *q_pca, size_t *actions, struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, eval_take(model, path, asf, q, q_pca, actions, err), path);
}
