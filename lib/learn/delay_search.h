/* SPDX-License-Identifier: MIT */
/*
 * delay_search.h - the delays step of a demixing fit for one unit (fit.h), a signal of the
 * shared-delay fit or a row of the free-delay fit: each delay in turn the one that explains
 * the most of the unit with all of its weights re-fitted. One thread at a time (it works in
 * the fit's scratch).
 */
#ifndef PRIM_DELAY_SEARCH_H
#define PRIM_DELAY_SEARCH_H

#include <stdbool.h>
#include <stddef.h>

#include "fit.h"

/*
 * The delays step of one unit (a signal or a row, fit.h), one source at a time: the delay
 * that explains the most of the unit with all of its weights re-fitted (the cost with the
 * weights eliminated, exactly): when global is set, first the unit's greedy re-assignment
 * (with thorough, J + 1 of them: once with each source first, then the free choice), then
 * each delay on the lag grid and by refinement; else by refinement alone. Needs only the sources,
 * the delays and the unit's Gram (shared delays) or row (free delays); leaves the unit's delayed
 * sources in A and, for shared delays, C times them in CA. Returns 0 or PRIM_ENUMERIC.
 */
int prim__delay_search_unit(struct prim__fit *f, size_t unit, double *A, double *CA, bool global,
                            bool thorough);

#endif /* PRIM_DELAY_SEARCH_H */
