/* SPDX-License-Identifier: MIT */
/*
 * test-planner.c - the predictive planner on a runtime made by hand.
 *
 * Over walks from nothing to 20 m, from standing and mid-walk: the plan ends in the reach;
 * a walk too short for a step is a reach alone; one the adaptive step can do alone is that
 * step, but from standing where the shortest START fits before it; longer ones start with a
 * START from standing, then steps, then the adaptive step,
 * whose lengths add up to the walk, each cycle within the data's lengths and the adaptive
 * step within what it travels; farther walks never take fewer actions; an extra cycle adds
 * one and keeps the sum; a plan cut short still says how long it is; a replan keeps its cycles
 * up to the data's longest. A goal to the side or
 * behind is turned to in the first cycles, each within the turn its type has in the data and
 * no longer than the data's cycles that turn so far; the rest of the plan is the straight one.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "planner.h"

static void
range(struct prim__runtime *rt, enum prim__action_type t, double lo, double hi, double typ)
{
    struct prim__action_range *r = &rt->range[t];
    r->length_lo_m = lo;
    r->length_hi_m = hi;
    r->length_typ_m = typ;
    r->duration_typ_s = 1.2;
    r->duration_lo_s = 0.9;
    r->duration_hi_s = 1.6;
    r->duration_slope = 0.2;
    r->input_lo[0] = lo;
    r->input_hi[0] = hi;
    for (int k = 0; k < PRIM__RUNTIME_GRID; k++) {
        rt->asked[t][k] = lo + (hi - lo) * k / (PRIM__RUNTIME_GRID - 1);
        rt->travel[t][k] = 0.9 * rt->asked[t][k];
    }
}

/* Cycles of type t turn up to turn_hi in the data, the sharpest in its shortest. */
static void
turns(struct prim__runtime *rt, enum prim__action_type t, double turn_hi)
{
    struct prim__action_range *r = &rt->range[t];
    r->turn_hi_rad = turn_hi;
    r->turn_length_m[0] = r->length_hi_m;
    r->turn_length_m[1] = -(r->length_hi_m - r->input_lo[0]) / turn_hi;
    r->input_hi[1] = 1.8;
}

static void
make_runtime(struct prim__runtime *rt)
{
    memset(rt, 0, sizeof(*rt));
    range(rt, PRIM__ACTION_STEP, 1.1, 1.6, 1.35);
    range(rt, PRIM__ACTION_START, 0.4, 1.2, 0.9);
    turns(rt, PRIM__ACTION_STEP, 3.0);
    turns(rt, PRIM__ACTION_START, 1.0);
    range(rt, PRIM__ACTION_ADAPT, 0.4, 0.9, 0.6);
    range(rt, PRIM__ACTION_REACH, 0.05, 0.3, 0.13);
}

static double
cycles_and_sum(const struct prim__planned *p, size_t n, size_t *cycles)
{
    double sum = 0.0;
    *cycles = 0;
    for (size_t i = 0; i + 1 < n; i++) {
        sum += p[i].length_m;
        *cycles += p[i].type == PRIM__ACTION_START || p[i].type == PRIM__ACTION_STEP;
    }
    return sum;
}

static void
test_sweep(void)
{
    struct prim__runtime rt;
    make_runtime(&rt);
    const double a_lo = rt.travel[PRIM__ACTION_ADAPT][0];
    const double a_hi = fmin(rt.travel[PRIM__ACTION_ADAPT][PRIM__RUNTIME_GRID - 1],
                             rt.range[PRIM__ACTION_ADAPT].length_hi_m);
    for (int standing = 0; standing < 2; standing++) {
        size_t prev = 0;
        for (double walk = -0.5; walk < 20.0; walk += 0.01) {
            struct prim__planned p[PRIM__PLAN_MAX];
            size_t n = prim__plan(&rt, standing, walk, 0.0, 1.0, 0, 0, p, PRIM__PLAN_MAX);
            ASSERT(n >= 1 && n <= PRIM__PLAN_MAX);
            ASSERT_EQ(p[n - 1].type, PRIM__ACTION_REACH);
            ASSERT_NEAR(p[n - 1].height_m, 1.0, 0.0);
            ASSERT(n >= prev);
            prev = n;
            if (walk <= 0.5 * a_lo) {
                ASSERT_EQ(n, 1);
                continue;
            }
            ASSERT_EQ(p[n - 2].type, PRIM__ACTION_ADAPT);
            bool start_fits = standing && walk >= rt.travel[PRIM__ACTION_START][0] + a_lo;
            if (walk <= a_hi && !start_fits) {
                ASSERT_EQ(n, 2);
                ASSERT_NEAR(p[0].length_m, walk, 1e-12);
                continue;
            }
            size_t cycles;
            ASSERT_NEAR(cycles_and_sum(p, n, &cycles), walk, 1e-9);
            ASSERT_EQ(cycles, n - 2);
            ASSERT_EQ(p[0].type, standing ? PRIM__ACTION_START : PRIM__ACTION_STEP);
            double hi = rt.range[PRIM__ACTION_STEP].length_hi_m;
            double start_hi = rt.range[PRIM__ACTION_START].length_hi_m;
            /* Cycles beyond the data's long ones only where one more of the shortest
             * cycles the maps travel would not fit. */
            double shortest = fmax(rt.travel[PRIM__ACTION_STEP][0],
                                   standing ? rt.travel[PRIM__ACTION_START][0] : 0.0);
            bool crowded = (double)(cycles + 1) * shortest + a_lo > walk;
            for (size_t i = 0; i + 2 < n; i++) {
                ASSERT(i == 0 || p[i].type == PRIM__ACTION_STEP);
                double most = i == 0 && standing ? start_hi : hi;
                ASSERT(p[i].length_m > 0.0 && (p[i].length_m <= most + 1e-9 || crowded));
                ASSERT(p[i].duration_s >= 0.9 && p[i].duration_s <= 1.6);
            }
            ASSERT(p[n - 2].length_m >= a_lo - 1e-12 && p[n - 2].length_m <= a_hi + 1e-12);
        }
    }
}

/* The plan of a walk of walk_m under way, keeping `keep` cycles and adding `extra`: its
 * actions in p, their count in *n; returns its gait cycles, whose lengths and the adaptive
 * step's add up to the walk. */
static size_t
plan_cycles(const struct prim__runtime *rt, double walk_m, size_t keep, size_t extra,
            struct prim__planned p[PRIM__PLAN_MAX], size_t *n)
{
    *n = prim__plan(rt, false, walk_m, 0.0, 1.0, keep, extra, p, PRIM__PLAN_MAX);
    size_t cycles;
    ASSERT_NEAR(cycles_and_sum(p, *n, &cycles), walk_m, 1e-9);
    return cycles;
}

static void
test_extra_cycle_and_cut(void)
{
    struct prim__runtime rt;
    make_runtime(&rt);
    struct prim__planned p[PRIM__PLAN_MAX], q[PRIM__PLAN_MAX];
    size_t n, m;
    size_t cp = plan_cycles(&rt, 6.0, 0, 0, p, &n), cq = plan_cycles(&rt, 6.0, 0, 1, q, &m);
    ASSERT_EQ(m, n + 1);
    ASSERT_EQ(cq, cp + 1);

    struct prim__planned few[2];
    ASSERT_EQ(prim__plan(&rt, false, 6.0, 0.0, 1.0, 0, 0, few, 2), n);
    ASSERT_EQ(few[0].type, p[0].type);
    ASSERT_NEAR(few[1].length_m, p[1].length_m, 0.0);
}

/* A replan keeps the plan's cycles while they stay within the data's longest, though a new
 * plan of that walk leaves headroom and takes one more: the walk does not drop from long
 * strides to short ones near its end. */
static void
test_replan_keeps_cycles(void)
{
    struct prim__runtime rt;
    make_runtime(&rt);
    struct prim__planned fresh[PRIM__PLAN_MAX], kept[PRIM__PLAN_MAX];
    size_t n, m;
    ASSERT_EQ(plan_cycles(&rt, 3.6, 0, 0, fresh, &n), 3);
    ASSERT_EQ(plan_cycles(&rt, 3.6, 2, 0, kept, &m), 2);
    double longest = rt.range[PRIM__ACTION_STEP].length_hi_m;
    for (size_t i = 0; i + 2 < m; i++)
        ASSERT(kept[i].length_m > 0.9 * longest && kept[i].length_m <= longest + 1e-9);
}

static void
test_turns(void)
{
    struct prim__runtime rt;
    make_runtime(&rt);
    const double goal_turns[] = {-3.1, -2.0, -1.0, -0.3, 0.0, 0.2, 0.5, 1.5, 3.1};
    for (int standing = 0; standing < 2; standing++)
        for (size_t g = 0; g < sizeof(goal_turns) / sizeof(goal_turns[0]); g++) {
            double want = goal_turns[g];
            struct prim__planned p[PRIM__PLAN_MAX];
            size_t n = prim__plan(&rt, standing, 3.0, want, 1.0, 0, 0, p, PRIM__PLAN_MAX);
            double turned = 0.0;
            size_t turning = 0, first_straight = n;
            for (size_t i = 0; i < n; i++) {
                const struct prim__action_range *r = &rt.range[p[i].type];
                if (p[i].turn_rad == 0.0) {
                    if (first_straight == n)
                        first_straight = i;
                    continue;
                }
                ASSERT(p[i].type == PRIM__ACTION_START || p[i].type == PRIM__ACTION_STEP);
                ASSERT(first_straight == n); /* the turning cycles come first */
                ASSERT(fabs(p[i].turn_rad) <= r->turn_hi_rad);
                ASSERT(p[i].turn_rad * want > 0.0);
                ASSERT(p[i].length_m <=
                       r->turn_length_m[0] + r->turn_length_m[1] * fabs(p[i].turn_rad) + 1e-9);
                turned += p[i].turn_rad;
                turning++;
            }
            ASSERT_NEAR(turned, want, 1e-9);
            /* As few turning cycles as the data's turns allow: a step or two to face the goal. */
            ASSERT(turning <= (fabs(want) > 0.9 * 1.0 + 0.9 * 3.0 ? 3u : 2u));
            if (standing)
                ASSERT_EQ(p[0].type, PRIM__ACTION_START);
            ASSERT_EQ(p[n - 1].type, PRIM__ACTION_REACH);
        }
}

int
main(void)
{
    RUN(test_sweep);
    RUN(test_extra_cycle_and_cut);
    RUN(test_replan_keeps_cycles);
    RUN(test_turns);
    return 0;
}
