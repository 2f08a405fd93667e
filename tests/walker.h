/* SPDX-License-Identifier: MIT */
/*
 * walker.h - a synthetic actor for the tests: clips built by hand on a small symmetric
 * skeleton (tests/walker.c), the legs posed by two-bone IK so that the ankles are exactly where
 * a plan of footprints puts them, the arms hanging or the right one raised sideways. What the
 * segmenter should find in them is known by construction (tests/unit/lib/test-segment.c), and
 * the trainer learns from them without any real take (tests/unit/lib/test-train.c). A failed
 * construction ends the test (harness.h).
 */
#ifndef PRIM_WALKER_H
#define PRIM_WALKER_H

#include <stddef.h>

#include "clip.h"

#define PRIM_TEST_STRIDE_M 1.2 /* the default walk: a gait cycle's travel */
#define PRIM_TEST_PERIOD_S 1.1 /* and its duration */
#define PRIM_TEST_AHEAD_M 0.30 /* a foot lands this far ahead of the hips */

/* Where a foot is: footprints z[i] (m, along +Z), landed at land[i], lifted at lift[i] (s;
 * the last one: never lifted). */
struct prim_test_foot_plan {
    int n;
    double z[32], land[32], lift[32];
};

/* The actor's skeleton in its rest pose at every one of n frames at fps Hz (the caller frees it
 * with prim_clip_free()). */
struct prim_clip *prim_test_actor_new(size_t n, double fps);

/* Poses frame f: the hips at root_z (m) along +Z at a fixed height, each foot where its plan
 * puts it at that time (plan[0] the left, plan[1] the right), the right arm raised by
 * right_arm_rad from hanging (pi: straight up); checks the IK put the ankles there. */
void prim_test_actor_pose(struct prim_clip *c, size_t f, double root_z,
                          const struct prim_test_foot_plan plan[2], double right_arm_rad);

/* A walk's plans: left heel strikes at t0 + k period_s, the right half a cycle later, from two
 * cycles before 0 to past t_end, each foot landing ahead of hips moving at stride / period. */
void prim_test_walk_plans(struct prim_test_foot_plan plan[2], double t0, double t_end,
                          double stride_m, double period_s);

/* A steady walk along +Z of t_end seconds at fps Hz, gait cycles of stride_m in period_s, its
 * first left heel strike at 0.3 s; its plans into plan if not NULL. */
struct prim_clip *prim_test_walk(double fps, double t_end, double stride_m, double period_s,
                                 struct prim_test_foot_plan plan[2]);

/* When the walk that stops and reaches does what (s). */
struct prim_test_stop_reach {
    double t_stop;  /* the last left heel strike */
    double t_close; /* the right foot lands beside the left */
    double t_arm;   /* the right arm starts up: up in 1 s, held 0.5 s, down in 1 s */
};

/* The default walk at fps Hz that stops (the hips coming to rest over the feet as the right
 * foot closes beside the left) and reaches up with the right hand: steps, an adaptive step, a
 * reach. Its times into times if not NULL. */
struct prim_clip *prim_test_walk_stop_reach(double fps, struct prim_test_stop_reach *times);

/* The highest point of the right hand's bone end over the clip (m), at *frame. */
double prim_test_right_hand_top(const struct prim_clip *c, size_t *frame);

#endif /* PRIM_WALKER_H */
