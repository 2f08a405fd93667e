/* SPDX-License-Identifier: MIT */
/*
 * planner.c - actions and step lengths to the comfort distance (see planner.h).
 */
#include <math.h>

#include "planner.h"

/* Cycles are planned this far below the longest the data has, so that the agent can still
 * lengthen the last one when it calibrates it. */
#define HEADROOM 0.9

double
prim__plan_share(const struct prim__runtime *rt)
{
    double step = rt->range[PRIM__ACTION_STEP].length_typ_m;
    double adapt = rt->range[PRIM__ACTION_ADAPT].length_typ_m;
    return step > 0.0 && adapt > 0.0 ? step / (step + adapt) : 0.385;
}

static void
put(struct prim__planned *out, size_t max, size_t *n, const struct prim__runtime *rt,
    enum prim__action_type type, double length_m, double height_m)
{
    if (*n < max) {
        out[*n].type = type;
        out[*n].length_m = length_m;
        out[*n].duration_s = prim__runtime_duration(rt, type, length_m);
        out[*n].height_m =
            type == PRIM__ACTION_ADAPT || type == PRIM__ACTION_REACH ? height_m : 0.0;
    }
    (*n)++;
}

size_t
prim__plan(const struct prim__runtime *rt, bool standing, double walk_m, double height_m,
           size_t extra_cycles, struct prim__planned *out, size_t max)
{
    const struct prim__action_range *step = &rt->range[PRIM__ACTION_STEP];
    const struct prim__action_range *start = &rt->range[PRIM__ACTION_START];
    const struct prim__action_range *adapt = &rt->range[PRIM__ACTION_ADAPT];
    const struct prim__action_range *reach = &rt->range[PRIM__ACTION_REACH];
    double g = prim__plan_share(rt), rho = (1.0 - g) / g; /* L_adapt = rho L_last */
    /* The adaptive step's travel: what its map gives over the lengths in the data. */
    const double *at = rt->travel[PRIM__ACTION_ADAPT];
    double a_lo = at[0] > 0.0 ? at[0] : adapt->length_lo_m;
    double a_hi =
        at[PRIM__RUNTIME_GRID - 1] > a_lo ? at[PRIM__RUNTIME_GRID - 1] : adapt->length_hi_m;
    a_hi = fmin(a_hi, adapt->length_hi_m);
    size_t n = 0;

    if (walk_m > 0.5 * a_lo) {
        if (walk_m <= a_hi) {
            put(out, max, &n, rt, PRIM__ACTION_ADAPT, walk_m, height_m);
        } else {
            /* c gait cycles of length L, then the adaptive step: walk = (c + rho) L, the
             * adaptive step kept within what it can travel. */
            double hi = HEADROOM * (standing ? fmin(step->length_hi_m, start->length_hi_m)
                                             : step->length_hi_m);
            double c_min = ceil(fmax(walk_m / hi, walk_m * rho / a_hi) - rho);
            /* ... and no more than the shortest cycles the maps can travel fit. */
            const double *st = rt->travel[PRIM__ACTION_STEP], *sst = rt->travel[PRIM__ACTION_START];
            double shortest = fmax(st[0], standing ? sst[0] : 0.0);
            double c_max = shortest > 0.0 ? floor((walk_m - a_lo) / shortest) : HUGE_VAL;
            if (c_max >= 1.0 && c_min > c_max)
                c_min = c_max;
            size_t c = (c_min < 1.0 ? 1 : (size_t)c_min) + extra_cycles;
            if (c > PRIM__PLAN_MAX)
                c = PRIM__PLAN_MAX;
            double len = walk_m / ((double)c + rho), last = rho * len;
            if (last < a_lo || last > a_hi) {
                last = fmin(fmax(last, a_lo), a_hi);
                len = (walk_m - last) / (double)c;
            }
            for (size_t i = 0; i < c; i++)
                put(out, max, &n, rt, i == 0 && standing ? PRIM__ACTION_START : PRIM__ACTION_STEP,
                    len, 0.0);
            put(out, max, &n, rt, PRIM__ACTION_ADAPT, last, height_m);
        }
    }
    put(out, max, &n, rt, PRIM__ACTION_REACH, reach->length_typ_m, height_m);
    return n;
}
