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

#include <pthread.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "prim.h"
#include "action.h"
#include "signals.h"
#include "source_table.h"

#define PRIM__RUNTIME_MAX_SOURCES 8

/* What the data says about one action type's steps. */
struct prim__action_range {
    double length_lo_m, length_hi_m; /* the 10th and 90th percentile of its lengths */
    double length_typ_m;             /* the median */
    double duration_typ_s;           /* the median */
    double duration_lo_s, duration_hi_s;
    /* least squares: duration = typ + slope (length - typ) + turn_slope (|turn| - turn_typ) */
    double duration_slope, duration_turn_slope;
    double height_lo_m, height_hi_m; /* ADAPT, REACH: target heights trained on */
    /* START, STEP: the largest turn in the data (either way; 0: the map has no turn input),
     * the median |turn|, and the longest a cycle that turns is planned: the data's sharpest
     * turns are its shortest cycles (runtime.c) */
    double turn_hi_rad, turn_typ_rad;
    double turn_length_m[2]; /* length = [0] + [1] |turn| */
    /* START, STEP: the way the data's shortest sharp turn (at least half the largest) turns:
     * 1 left, -1 right, 0 none; the other way, a short turning cycle is the mirror of one */
    int short_turn_side;
    double input_lo[3], input_hi[3]; /* LWLR inputs' extremes in the data: maps are asked
                                      * within them, never extrapolated */
};

#define PRIM__RUNTIME_GRID 16

struct prim__runtime {
    struct prim__source_table *table; /* owned */
    size_t n_sources;
    /* delta_ij = 2 pi tau_ij / n_samples: the rotation of follower j's state that gives
     * source j delayed for signal i, [j * PRIM__SIGNALS + i] (source-major for the loops) */
    double delta[PRIM__RUNTIME_MAX_SOURCES * PRIM__SIGNALS];
    uint32_t delta_turns[PRIM__RUNTIME_MAX_SOURCES * PRIM__SIGNALS]; /* the same, in turns
                                                                      * (source_table.h) */
    struct prim__action_range range[PRIM__ACTION_TYPES];
    /* What the hips travel in a gait cycle whose map is asked for length asked[k]: the
     * maps give the data's poses at a length, and the skeleton is the actors' mean, so
     * travel and length differ by up to a quarter. START, STEP, ADAPT; a grid over the
     * lengths in the data. Only an agent's own stance rule can tell it (synth/approach.c):
     * the first agent of a model fills them, under lock, and sets travel_ready, and then
     * asks prim__runtime_finish for what depends on them. */
    double asked[PRIM__ACTION_TYPES][PRIM__RUNTIME_GRID];
    double travel[PRIM__ACTION_TYPES][PRIM__RUNTIME_GRID];
    pthread_mutex_t lock;
    bool travel_ready;
    /* START and STEP: their LWLR maps along the lengths in the data at one duration a length,
     * the only ways the agent asks them, tabulated at PRIM__RUNTIME_MAP_GRID lengths; owned,
     * [k * outputs + o], or NULL. map[0]: at the duration the data gives the length asked (a
     * calibration's candidates); map[1]: at the one it gives the travel that length makes
     * (every planned cycle: its duration is its travel's). A gait cycle then costs a few
     * hundred multiply-adds instead of a weighted regression over every instance (a
     * thousand times more; tests/bench/README.md); the tables' linear interpolation is
     * within 1e-2 rad of it. */
    double *map[2][PRIM__ACTION_TYPES];
};

#define PRIM__RUNTIME_MAP_GRID 256

/* Builds the runtime of a model (tabulates the SVR maps), all but the travel tables. Returns
 * 0, PRIM_EINVAL or PRIM_ENOMEM. */
int prim__runtime_build(struct prim_model *model, struct prim__runtime **out);

/* With asked[] and travel[] filled: the maps as a planned cycle asks them (map[1]). Returns
 * 0 or PRIM_ENOMEM. */
int prim__runtime_finish(const struct prim_model *model, struct prim__runtime *rt);

void prim__runtime_free(struct prim__runtime *rt);

/*
 * The map of a START or STEP at (length, duration) from a table, into y (the action's
 * outputs), if the duration is one a table was made at for that length: returns true; false
 * when no table can answer (ask the LWLR map itself).
 */
bool prim__runtime_map(const struct prim__runtime *rt, const struct prim_model *model,
                       enum prim__action_type type, double length_m, double duration_s, double *y);

/* The length to ask a gait cycle's map for so that the hips travel travel_m. */
double prim__runtime_asked_length(const struct prim__runtime *rt, enum prim__action_type type,
                                  double travel_m);

/* The duration the data gives a step of this length that turns turn_rad (0 for an action
 * that cannot), within the type's range. */
double prim__runtime_duration(const struct prim__runtime *rt, enum prim__action_type type,
                              double length_m, double turn_rad);

/* The longest a cycle of the type that turns turn_rad is in the data, or HUGE_VAL. */
double prim__runtime_turn_length(const struct prim__runtime *rt, enum prim__action_type type,
                                 double turn_rad);

#endif /* PRIM_RUNTIME_H */
