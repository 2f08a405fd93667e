/* SPDX-License-Identifier: MIT */
/*
 * shared_fit.h - the steps of the shared-delay fit (demix.c), the paper's constraint: tau_ij
 * the same for every trial. It never needs the trials themselves: its delays and weights
 * steps work on the signals' Grams C_i (fit.h), and its weights are held implicitly, as
 * Y_i = W_i^T X_i and P_i = W_i^T W_i, until the explicit least-squares weights at the end.
 * One thread at a time (the steps work in the fit's scratch).
 */
#ifndef PRIM_SHARED_FIT_H
#define PRIM_SHARED_FIT_H

#include <stdbool.h>
#include <stddef.h>

#include "fit.h"

/* The weights step, implicitly: Y, P and the cost. Returns 0 or PRIM_ENUMERIC. */
int prim__shared_fit_weights(struct prim__fit *f, double *cost);

/*
 * The cost with the weights that Y and P stand for, fixed: sum_i C_i's trace - 2 <Y_i, A_i>
 * + <P_i, A_i A_i^T>, where the sources step left it (clamped at 0).
 */
double prim__shared_fit_cost(struct prim__fit *f);

/* The sources step from Y and P. Returns 0 or PRIM_ENUMERIC. */
int prim__shared_fit_sources(struct prim__fit *f);

/*
 * The delays step of shared delays, signal by signal (prim__delay_search_unit; global as
 * there), each signal's followed by its weights step (Y, P). Needs only the Grams, the sources
 * and the delays. Returns 0 or PRIM_ENUMERIC.
 */
int prim__shared_fit_delays(struct prim__fit *f, bool global);

/*
 * The weights for shared delays, weights[(r I + i) J + j], by least squares per signal,
 * ridge-regularised by `ridge` times the mean energy of the signal's delayed sources (0:
 * none); needs only the rows, the sources and the delays. Returns 0 or PRIM_ENUMERIC.
 */
int prim__shared_fit_final_weights(struct prim__fit *f, double ridge, double *weights);

#endif /* PRIM_SHARED_FIT_H */
