/* SPDX-License-Identifier: MIT */
/*
 * lwlr.h - locally weighted linear regression (Atkeson, Moore and Schaal 1997; the paper's
 * section 2.5): from a few step parameters (step length, duration, reach height) to the
 * weights and means of an action, so that steps never seen in the data are synthesized.
 *
 * A query q gets the linear fit y = b0 + B (x - q) to the samples weighted by
 * exp(-|D (x - q)|^2 / (2 h^2)), D scaling each input by its spread in the data, with a
 * small ridge so that a neighbourhood with too few samples degrades to their weighted mean
 * instead of failing. The bandwidth h is chosen by leave-one-out. Evaluation allocates
 * nothing (inputs are at most PRIM__LWLR_MAX_IN) and may run from any thread.
 */
#ifndef PRIM_LWLR_H
#define PRIM_LWLR_H

#include <stddef.h>

#include "prim.h"

#define PRIM__LWLR_MAX_IN 3

struct prim__lwlr {
    size_t n, d_in, d_out;
    double *x;       /* owned, n * d_in */
    double *y;       /* owned, n * d_out */
    double scale[PRIM__LWLR_MAX_IN]; /* 1 / spread of each input, > 0 */
    double bandwidth; /* h, in scaled units, > 0 */
    double ridge;     /* > 0; slope penalty in scaled units, relative to the weight sum */
};

/*
 * Copies the samples and chooses h among the candidates (NULL: a default ladder) by
 * leave-one-out RMSE over all outputs, written to *loo_rmse if not NULL. n >= 1.
 * Returns 0, PRIM_EINVAL or PRIM_ENOMEM.
 */
int prim__lwlr_fit(const double *x, const double *y, size_t n, size_t d_in, size_t d_out,
                   const double *bandwidths, size_t n_bandwidths, struct prim__lwlr *out,
                   double *loo_rmse);

/* A model from stored numbers (a loaded model file): copies them. */
int prim__lwlr_from_parts(const double *x, const double *y, size_t n, size_t d_in,
                          size_t d_out, const double *scale, double bandwidth, double ridge,
                          struct prim__lwlr *out);

/* y_out (d_out) at query q (d_in). Returns 0 or PRIM_ENUMERIC. */
int prim__lwlr_eval(const struct prim__lwlr *m, const double *q, double *y_out);

void prim__lwlr_fini(struct prim__lwlr *m);

#endif /* PRIM_LWLR_H */
