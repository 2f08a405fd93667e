/* SPDX-License-Identifier: MIT */
/*
 * planner.h - the predictive planner (the paper's section 2.5 and 3): which actions, of
 * which lengths, bring the hips to the comfort distance from the target, where the reach
 * begins.
 *
 * The distance left, walk = D - d_c, is split so that the last normal gait cycle and the
 * adaptive step share the end as the data's do: L_last = g P, L_adapt = (1 - g) P (the
 * paper's D1 and D2), with g from the medians of our steps and adaptive steps (the paper's
 * 0.385 was fitted the same way to its data, where the first action starts from standing),
 * and the gait cycles before them as long as the last, but for a start from standing, which
 * is kept within the data's starts (the cycles after it taking the rest). As many cycles are
 * inserted as keep every length within 90 % of the data's 90th percentile (far goals; the
 * margin lets the agent lengthen the last when it calibrates it), but never more than the
 * shortest cycle the maps travel leaves room for (then fewer, longer cycles), and none is
 * longer than the maps travel where the adaptive step can take the rest; the adaptive step
 * within the travel its map can give, and no longer than the median of its few instances
 * where a gait cycle fits before it; a walk too short for one cycle is a single adaptive
 * step (near goals), but from standing a start and the adaptive step as soon as the
 * shortest start fits before it (the adaptive step alone sets off at walking speed); one
 * shorter than half the shortest adaptive step is reached for without stepping. A plan remade on the way keeps its number of cycles while they fit.
 * Lengths are the hips' travel; the runtime's tables say what to ask the maps for. The
 * agent replans at every gait cycle from where the hips really are, so a moved goal
 * inserts or drops steps online. Pure, any thread.
 */
#ifndef PRIM_PLANNER_H
#define PRIM_PLANNER_H

#include <stdbool.h>
#include <stddef.h>

#include "runtime.h"
#include "action.h"

#define PRIM__PLAN_MAX 64
/* The most an action whose map has no turn turns (rad): the adaptive step, aiming. */
#define PRIM__PLAN_AIM_RAD 0.35

struct prim__planned {
    enum prim__action_type type;
    double length_m;   /* hips' horizontal travel it should make */
    double duration_s; /* one period of the leading oscillator */
    double height_m;   /* ADAPT, REACH: the target's height above the floor; else 0 */
    double turn_rad;   /* START, STEP: how far the hips turn over it, + to the left; else 0 */
};

/*
 * The actions left, the reach last, for hips that must still travel walk_m before the
 * reach (negative: the target is nearer than the comfort distance), facing turn_rad to the
 * right of the way there (+: it lies to the left). standing: the walk
 * starts from standing (a START first). keep_cycles: the gait cycles the plan had (0: a new
 * plan), kept while they fit, so that a plan remade on the way does not swing between two
 * counts. extra_cycles: gait cycles to add to those (the agent asks when the last one could
 * not be calibrated). At most max
 * (>= 1) are written; returns how many the plan has in all (> max: the tail was cut, the
 * reach with it).
 */
size_t prim__plan(const struct prim__runtime *rt, bool standing, double walk_m, double turn_rad,
                  double height_m, size_t keep_cycles, size_t extra_cycles,
                  struct prim__planned *out, size_t max);

/* The share g of the last gait cycle in the distance it and the adaptive step cover. */
double prim__plan_share(const struct prim__runtime *rt);

#endif /* PRIM_PLANNER_H */
