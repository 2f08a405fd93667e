/* SPDX-License-Identifier: MIT */
/*
 * free_fit.h - the steps of the free-delay fit (demix.c; Omlor and Giese 2011): tau_rij of
 * every trial, signal and source, and the weights w_rij explicit, row by row. One thread at
 * a time (the steps work in the fit's scratch).
 */
#ifndef PRIM_FREE_FIT_H
#define PRIM_FREE_FIT_H

#include <stdbool.h>
#include <stddef.h>

#include "fit.h"

/* The weights step, row by row, and the cost. Returns 0 or PRIM_ENUMERIC. */
int prim__free_fit_weights(struct prim__fit *f, double *cost);

/* The sources step over all rows, each with its own delays. Returns 0 or PRIM_ENUMERIC. */
int prim__free_fit_sources(struct prim__fit *f);

/*
 * The delays step of free delays, row by row (prim__delay_search_unit): from the lag grid,
 * after each row's greedy re-assignment (J + 1 of them when thorough is set), when global is
 * set, else by refinement. The weights are stale afterwards. Returns 0 or PRIM_ENUMERIC.
 */
int prim__free_fit_delays(struct prim__fit *f, bool global, bool thorough);

#endif /* PRIM_FREE_FIT_H */
