/* SPDX-License-Identifier: MIT */
/*
 * planner.c - actions and step lengths to the comfort distance (see planner.h).
 */
#include <math.h>

#include "planner.h"

/* Cycles are planned this far below the longest the data has, so that the agent can still
 * lengthen the last one when it calibrates it. */
#define HEADROOM 0.9
/* Cycles are planned to turn this far below the most the data's turn. */
#define TURN_HEADROOM 0.9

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
        out[*n].duration_s = prim__runtime_duration(rt, type, length_m, 0.0);
        out[*n].height_m =
            type == PRIM__ACTION_ADAPT || type == PRIM__ACTION_REACH ? height_m : 0.0;
        out[*n].turn_rad = 0.0;
    }
    (*n)++;
}

/* A gait cycle p turns turn_rad: no longer than the data's cycles that turn so far, and as
 * slow. */
static void
set_turn(const struct prim__runtime *rt, struct prim__planned *p, double turn_rad)
{
    p->turn_rad = turn_rad;
    p->length_m = fmin(p->length_m, prim__runtime_turn_length(rt, p->type, turn_rad));
    p->duration_s = prim__runtime_duration(rt, p->type, p->length_m, turn_rad);
}

/* What the adaptive step travels: at least *lo, at most *hi; *fit: the longest its map is
 * asked for (see plan_ahead). */
static void
adapt_span(const struct prim__runtime *rt, double *lo, double *hi, double *fit)
{
    const struct prim__action_range *adapt = &rt->range[PRIM__ACTION_ADAPT];
    const double *at = rt->travel[PRIM__ACTION_ADAPT];
    *lo = at[0] > 0.0 ? at[0] : adapt->length_lo_m;
    *hi = at[PRIM__RUNTIME_GRID - 1] > *lo ? at[PRIM__RUNTIME_GRID - 1] : adapt->length_hi_m;
    *hi = fmin(*hi, adapt->length_hi_m);
    /* Its map holds a handful of instances (five in the shipped model) and swings between
     * them past their median length: it is asked no longer than that. */
    *fit = fmin(*hi, adapt->length_typ_m);
}

static size_t plan_ahead(const struct prim__runtime *rt, bool standing, double walk_m,
                         double height_m, size_t keep_cycles, size_t extra_cycles,
                         struct prim__planned *out, size_t max);

size_t
prim__plan(const struct prim__runtime *rt, bool standing, double walk_m, double turn_rad,
           double height_m, size_t keep_cycles, size_t extra_cycles, struct prim__planned *out,
           size_t max)
{
    /*
     * Turning cycles first while more is left than the adaptive step aims by, each as far as
     * its type turns in the data, as long as its turning cycles are and no longer than the
     * walk left (but for the type's shortest cycle in the data). What they walk counts
     * towards the goal by how far their mean heading points at it (a turn away from a goal
     * behind takes the hips further off).
     */
    size_t n = 0;
    double left = turn_rad;
    while (fabs(left) > PRIM__PLAN_AIM_RAD && n < PRIM__PLAN_MAX / 2) {
        enum prim__action_type type = n == 0 && standing ? PRIM__ACTION_START : PRIM__ACTION_STEP;
        const struct prim__action_range *r = &rt->range[type];
        if (!(r->turn_hi_rad > 0.0))
            break;
        double cap = TURN_HEADROOM * r->turn_hi_rad, t = fmax(-cap, fmin(cap, left));
        /* No longer than the walk left, but for the data's shortest cycle of the type. */
        struct prim__planned p = {.type = type, .length_m = fmax(walk_m, r->input_lo[0])};
        set_turn(rt, &p, t);
        /* How far towards the goal it takes the hips: along its mean heading. */
        double towards = cos(fabs(left) - 0.5 * fabs(t));
        /* The last of them shorter if what it leaves is too long for the adaptive step alone
         * and too short for a cycle before it. */
        double a_lo, a_hi, a_fit, after = walk_m - p.length_m * towards;
        adapt_span(rt, &a_lo, &a_hi, &a_fit);
        if (fabs(left - t) <= PRIM__PLAN_AIM_RAD && after > a_fit &&
            after < rt->travel[PRIM__ACTION_STEP][0] + a_lo && towards > 0.1) {
            p.length_m = fmax(r->input_lo[0], p.length_m - (after - a_fit) / towards);
            set_turn(rt, &p, t);
        }
        walk_m -= p.length_m * towards;
        left -= t;
        if (n < max)
            out[n] = p;
        n++;
        keep_cycles = 0;
    }
    bool started = standing && n == 0;
    size_t rest = plan_ahead(rt, started, walk_m, height_m, keep_cycles, extra_cycles,
                             n < max ? out + n : out, n < max ? max - n : 0);
    /* The rest of the turn: the next gait cycle's. */
    if (n < max && rest > 0 && fabs(left) > 1e-9 &&
        (out[n].type == PRIM__ACTION_START || out[n].type == PRIM__ACTION_STEP))
        set_turn(rt, &out[n], left);
    return n + rest;
}

/* prim__plan without the turn: the cycles, the adaptive step and the reach. */
static size_t
plan_ahead(const struct prim__runtime *rt, bool standing, double walk_m, double height_m,
           size_t keep_cycles, size_t extra_cycles, struct prim__planned *out, size_t max)
{
    const struct prim__action_range *step = &rt->range[PRIM__ACTION_STEP];
    const struct prim__action_range *start = &rt->range[PRIM__ACTION_START];
    const struct prim__action_range *reach = &rt->range[PRIM__ACTION_REACH];
    double g = prim__plan_share(rt), rho = (1.0 - g) / g; /* L_adapt = rho L_last */
    double a_lo, a_hi, a_fit; /* the adaptive step's travel: adapt_span */
    adapt_span(rt, &a_lo, &a_hi, &a_fit);
    size_t n = 0;
    /* From standing, a start and the adaptive step as soon as both fit: the adaptive step
     * alone sets off at walking speed. */
    const double *sst = rt->travel[PRIM__ACTION_START];
    bool start_fits = standing && sst[0] > 0.0 && walk_m >= sst[0] + a_lo;

    /* The adaptive step alone within what its map holds, or further where no gait cycle fits
     * before it. */
    double shortest_cycle = standing ? sst[0] : rt->travel[PRIM__ACTION_STEP][0];
    bool alone = walk_m <= a_fit || (walk_m <= a_hi && walk_m < shortest_cycle + a_lo);

    if (walk_m > 0.5 * a_lo) {
        if (alone && !start_fits) {
            put(out, max, &n, rt, PRIM__ACTION_ADAPT, walk_m, height_m);
        } else {
            /* c gait cycles of length L, then the adaptive step: walk = (c + rho) L, the
             * adaptive step kept within what it can travel; from standing, the first cycle
             * (the start) no longer than the data's starts, the others taking the rest. */
            double hi = HEADROOM * step->length_hi_m;
            double first_hi = standing ? HEADROOM * start->length_hi_m : hi;
            double c_min = ceil(fmax(walk_m / hi, walk_m * rho / a_fit) - rho);
            /* ... and no more than the shortest cycles the maps can travel fit. */
            const double *st = rt->travel[PRIM__ACTION_STEP];
            double shortest = fmax(st[0], standing ? sst[0] : 0.0);
            double c_max = shortest > 0.0 ? floor((walk_m - a_lo) / shortest) : HUGE_VAL;
            if (c_max >= 1.0 && c_min > c_max)
                c_min = c_max;
            /* The cycles the plan had, while they still fit within the data's lengths: up to
             * its longest, without the headroom a new plan leaves. */
            bool kept = false;
            if (keep_cycles >= 1 && (double)keep_cycles <= c_max) {
                double keep_len = walk_m / ((double)keep_cycles + rho);
                double keep_last = fmin(fmax(rho * keep_len, a_lo), a_fit);
                keep_len = (walk_m - keep_last) / (double)keep_cycles;
                if (keep_len >= shortest && keep_len * HEADROOM <= hi) {
                    c_min = (double)keep_cycles;
                    kept = extra_cycles == 0;
                }
            }
            size_t c = (c_min < 1.0 ? 1 : (size_t)c_min) + extra_cycles;
            if (c == 1 && standing && walk_m / (1.0 + rho) > first_hi && c_max >= 2.0)
                c = 2; /* a start alone would be longer than the data's */
            if (c > PRIM__PLAN_MAX)
                c = PRIM__PLAN_MAX;
            double len, first;
            for (;;) { /* a shorter start leaves more to the others: one more if need be */
                len = walk_m / ((double)c + rho);
                first = len;
                if (first > first_hi) {
                    first = first_hi;
                    len = c > 1 ? (walk_m - first) / ((double)(c - 1) + rho) : first;
                }
                if (len <= (kept ? hi / HEADROOM : hi) || (double)c >= c_max || c >= PRIM__PLAN_MAX)
                    break;
                c++;
            }
            /* Cycles no longer than the maps travel: the adaptive step takes the rest. */
            double longest = st[PRIM__RUNTIME_GRID - 1];
            double first_longest = standing ? sst[PRIM__RUNTIME_GRID - 1] : longest;
            double capped_first = first_longest > 0.0 ? fmin(first, first_longest) : first;
            double capped = longest > 0.0 ? fmin(len, longest) : len;
            if (walk_m - capped_first - (double)(c - 1) * capped <= a_fit) {
                first = capped_first;
                len = capped;
            }
            double last = walk_m - first - (double)(c - 1) * len;
            /* Outside the adaptive step's span: the cycles make up the difference, in
             * proportion. */
            if (last < a_lo || last > a_fit) {
                last = fmin(fmax(last, a_lo), a_fit);
                double k = (walk_m - last) / (first + (double)(c - 1) * len);
                first *= k;
                len *= k;
            }
            for (size_t i = 0; i < c; i++)
                put(out, max, &n, rt, i == 0 && standing ? PRIM__ACTION_START : PRIM__ACTION_STEP,
                    i == 0 ? first : len, 0.0);
            put(out, max, &n, rt, PRIM__ACTION_ADAPT, last, height_m);
        }
    }
    put(out, max, &n, rt, PRIM__ACTION_REACH, reach->length_typ_m, height_m);
    return n;
}
