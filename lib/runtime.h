/* SPDX-License-Identifier: MIT */
/*
 * runtime.h - what the online half derives from a model once, when it is loaded or trained:
 * the fast source evaluator, the delays as rotation angles, and for each action type the
 * step lengths and durations the data supports, so that the planner and the agents never
 * look at the training samples on the per-frame path. Immutable once built; any thread may
 * read it.
 */
#ifndef PRIM_RUNTIME_H
#define PRIM_RUNTIME_H

#include <stddef.h>

#include "evaluator.h"
#include "prim.h"
#include "segment.h"
#include "signals.h"

#define PRIM__RUNTIME_MAX_SOURCES 8

/* What the data says about one action type's steps. */
struct prim__action_range {
    double length_lo_m, length_hi_m; /* the 10th and 90th percentile of its lengths */
    double length_typ_m;             /* the median */
    double duration_typ_s;           /* the median */
    double duration_lo_s, duration_hi_s;
    double duration_slope;           /* least squares: duration = typ + slope (length - typ) */
    double height_lo_m, height_hi_m; /* ADAPT, REACH: target heights trained on */
};

struct prim__runtime {
    struct prim__source_table *table; /* owned */
    size_t n_sources;
    /* delta_ij = 2 pi tau_ij / n_samples: the rotation of follower j's state that gives
     * source j delayed for signal i, [j * PRIM__SIGNALS + i] (source-major for the loops) */
    double delta[PRIM__RUNTIME_MAX_SOURCES * PRIM__SIGNALS];
    struct prim__action_range range[PRIM__ACTION_TYPES];
};

/* Builds the runtime of a model (tabulates the SVR maps). Returns 0, PRIM_EINVAL or
 * PRIM_ENOMEM. */
int prim__runtime_build(const struct prim_model *model, struct prim__runtime **out);

void prim__runtime_free(struct prim__runtime *rt);

/* The duration the data gives a step of this length, within the type's range. */
double prim__runtime_duration(const struct prim__runtime *rt, enum prim__action_type type,
                              double length_m);

#endif /* PRIM_RUNTIME_H */
