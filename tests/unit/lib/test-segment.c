/* SPDX-License-Identifier: MIT */
/*
 * test-segment.c - cutting clips into actions (lib/import/segment.c).
 *
 * Synthetic clips, built by hand on the tests' small skeleton with two-bone IK for the legs
 * (walker.h): a walk at a known cadence and stride at 120 and 30 Hz (every heel strike found within
 * a frame of where it was put, every cycle its stride and period), a walk that stops and reaches up
 * (steps, the ADAPT step, a REACH at the height forward kinematics gives), a standing reach,
 * and takes that cannot be cut (standing still, lying, too short). Every segmentation keeps
 * the invariants of segment-check.h. The real takes are tests/mocap/test-segment-takes.c's.
 */
#include <stdio.h>
#include <string.h>

#include "clip.h"
#include "harness.h"
#include "prim.h"
#include "private.h"
#include "quat.h"
#include "segment-check.h"
#include "segment.h"
#include "walker.h"

static const double x_axis[3] = {1.0, 0.0, 0.0};

static double *
rot_of(struct prim_clip *c, size_t f, int joint)
{
    return &c->rot[(f * PRIM_JOINT_COUNT + (size_t)joint) * 4];
}

/* ---- synthetic tests ------------------------------------------------------------------ */

/* The heel strikes of a steady walk, at 120 and 30 Hz: each cycle from one strike to the
 * next of the same foot, within a frame or two, its stride and period as built. */
static void
test_walk_cadence(void)
{
    static const double rates[] = {120.0, 30.0};
    for (size_t r = 0; r < PRIM_ARRAY_SIZE(rates); r++) {
        double fps = rates[r], t_end = 6.0;
        struct prim_test_foot_plan plan[2];
        struct prim_clip *c =
            prim_test_walk(fps, t_end, PRIM_TEST_STRIDE_M, PRIM_TEST_PERIOD_S, plan);
        struct prim__segmentation seg;
        prim_test_segment_ok(c, &seg, "synthetic walk");
        /* the foot lands softly (its speed goes to zero at the strike), and the smoothing
         * spreads over 3 frames at 120 Hz: still within a frame */
        double tol = 1.0, worst = 0.0;
        ASSERT(seg.n_actions >= 4);
        ASSERT_EQ(prim_test_count_actions(&seg, PRIM__ACTION_STEP), seg.n_actions);
        for (size_t i = 0; i < seg.n_actions; i++) {
            const struct prim__action *a = &seg.actions[i];
            /* the nearest designed strike of this foot to each end */
            for (int end = 0; end < 2; end++) {
                double t = (double)(end ? a->last : a->first) / fps, best = HUGE_VAL;
                for (int k = 0; k < plan[a->foot].n; k++)
                    if (fabs(plan[a->foot].land[k] - t) < fabs(best))
                        best = plan[a->foot].land[k] - t;
                worst = fmax(worst, fabs(best) * fps);
                if (!(fabs(best) * fps <= tol))
                    FAIL("%.0f Hz: strike at %.3f s, %.1f frames from the nearest put at "
                         "%.3f s",
                         fps, t, best * fps, t + best);
            }
            ASSERT_NEAR(a->duration_s, PRIM_TEST_PERIOD_S, 1.5 / fps);
            ASSERT_NEAR(a->length_m, PRIM_TEST_STRIDE_M, 0.02);
            ASSERT_NEAR(a->turn_rad, 0.0, 1e-6);
        }
        ASSERT(seg.floor_m > -0.01 && seg.floor_m < 0.01);
        fprintf(stderr, "%.0f Hz: %zu cycles, heel strikes within %.1f frames of where put\n", fps,
                seg.n_actions, worst);
        prim__segmentation_fini(&seg);
        prim_clip_free(c);
    }
}

/* Walk, stop with the right foot closing beside the left, reach up: STEP.., ADAPT, REACH. */
static void
test_walk_stop_reach(void)
{
    double fps = 120.0;
    struct prim_test_stop_reach at;
    struct prim_clip *c = prim_test_walk_stop_reach(fps, &at);
    size_t n = prim_clip_frame_count(c);
    size_t top_frame = 0;
    double top = prim_test_right_hand_top(c, &top_frame);
    struct prim__segmentation seg;
    prim_test_segment_ok(c, &seg, "synthetic walk, stop, reach");
    ASSERT(seg.n_actions >= 3);
    const struct prim__action *reach = &seg.actions[seg.n_actions - 1];
    const struct prim__action *adapt = &seg.actions[seg.n_actions - 2];
    ASSERT_EQ(reach->type, PRIM__ACTION_REACH);
    ASSERT_EQ(adapt->type, PRIM__ACTION_ADAPT);
    for (size_t i = 0; i + 2 < seg.n_actions; i++)
        ASSERT_EQ(seg.actions[i].type, PRIM__ACTION_STEP);
    /* the ADAPT ends with the closing step, and the REACH begins there */
    ASSERT_EQ(adapt->foot, 1);
    ASSERT_NEAR((double)adapt->last / fps, at.t_close, 2.0 / fps);
    ASSERT_EQ(reach->first, adapt->last);
    ASSERT_NEAR(adapt->length_m, PRIM_TEST_STRIDE_M / 2.0 + PRIM_TEST_AHEAD_M, 0.02);
    ASSERT_EQ(reach->hand, 1);
    ASSERT_EQ(adapt->hand, 1);
    ASSERT_NEAR(reach->reach_height_m, top, 0.01);
    ASSERT_NEAR(adapt->reach_height_m, top, 0.01);
    ASSERT_NEAR((double)reach->extreme, (double)top_frame, 0.6 * fps); /* the hold */
    /* the hand comes back down by t_arm + 2.5 */
    ASSERT(reach->last < n - 1 && (double)reach->last / fps < at.t_arm + 2.6);
    ASSERT(reach->length_m < 0.01);
    prim__segmentation_fini(&seg);
    prim_clip_free(c);
}

/* Standing, the right arm goes up and down: one REACH, at the height FK gives. */
static void
test_standing_reach(void)
{
    double fps = 60.0, t_end = 5.0;
    size_t n = (size_t)(t_end * fps) + 1;
    struct prim_clip *c = prim_test_actor_new(n, fps);
    struct prim_test_foot_plan plan[2] = {{.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {HUGE_VAL}},
                                          {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {HUGE_VAL}}};
    for (size_t f = 0; f < n; f++) {
        double t = (double)f / fps;
        double arm = t > 1.0 && t < 3.0 ? 0.5 * (1.0 - cos(PRIM_PI * (t - 1.0))) : 0.0;
        prim_test_actor_pose(c, f, 0.0, plan, arm * 160.0 * PRIM_DEG);
    }
    size_t top_frame = 0;
    double top = prim_test_right_hand_top(c, &top_frame);
    struct prim__segmentation seg;
    prim_test_segment_ok(c, &seg, "synthetic standing reach");
    ASSERT_EQ(seg.n_actions, 1);
    const struct prim__action *a = &seg.actions[0];
    ASSERT_EQ(a->type, PRIM__ACTION_REACH);
    ASSERT_EQ(a->hand, 1);
    ASSERT_NEAR(a->reach_height_m, top, 0.005);
    ASSERT_NEAR((double)a->extreme, (double)top_frame, 2.0);
    /* onset near the arm leaving its hanging, return near its arrival back */
    ASSERT_NEAR((double)a->first / fps, 1.0, 0.35);
    ASSERT_NEAR((double)a->last / fps, 3.0, 0.35);
    ASSERT_NEAR(seg.floor_m, 0.0, 0.005);
    prim__segmentation_fini(&seg);
    prim_clip_free(c);
}

/* Takes that cannot be cut get no actions and a note, and no error. */
static void
test_uncuttable(void)
{
    struct prim_test_foot_plan still[2] = {
        {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {HUGE_VAL}},
        {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {HUGE_VAL}}};
    struct prim__segmentation seg;
    /* standing still */
    struct prim_clip *c = prim_test_actor_new(240, 60.0);
    for (size_t f = 0; f < c->n_frames; f++)
        prim_test_actor_pose(c, f, 0.0, still, 0.0);
    prim_test_segment_ok(c, &seg, "standing");
    ASSERT_EQ(seg.n_actions, 0);
    ASSERT(seg.actions == NULL);
    fprintf(stderr, "standing: %s\n", seg.note);
    prim__segmentation_fini(&seg);
    /* lying on its back: the whole body turned about X */
    double lie[4], q[4];
    prim__quat_from_axis_angle(lie, x_axis, -0.5 * PRIM_PI);
    for (size_t f = 0; f < c->n_frames; f++) {
        memcpy(q, rot_of(c, f, PRIM_JOINT_HIPS), sizeof(q));
        prim__quat_mul(rot_of(c, f, PRIM_JOINT_HIPS), lie, q);
        c->root[f * 3 + 1] = 0.15;
    }
    prim_test_segment_ok(c, &seg, "lying");
    ASSERT_EQ(seg.n_actions, 0);
    ASSERT(strstr(seg.note, "not above the feet") != NULL);
    fprintf(stderr, "lying: %s\n", seg.note);
    prim__segmentation_fini(&seg);
    prim_clip_free(c);
    /* too short */
    c = prim_test_actor_new(5, 120.0);
    for (size_t f = 0; f < c->n_frames; f++)
        prim_test_actor_pose(c, f, 0.0, still, 0.0);
    prim_test_segment_ok(c, &seg, "short");
    ASSERT_EQ(seg.n_actions, 0);
    fprintf(stderr, "short: %s\n", seg.note);
    prim__segmentation_fini(&seg);
    /* arguments */
    ASSERT_EQ(prim__segment_clip(NULL, &seg), PRIM_EINVAL);
    ASSERT_EQ(prim__segment_clip(c, NULL), PRIM_EINVAL);
    prim__segmentation_fini(NULL);
    prim_clip_free(c);
    ASSERT_STR_EQ(prim__action_name(PRIM__ACTION_STEP), "step");
    ASSERT_STR_EQ(prim__action_name(PRIM__ACTION_ADAPT), "adapt");
    ASSERT_STR_EQ(prim__action_name(PRIM__ACTION_REACH), "reach");
    ASSERT_STR_EQ(prim__action_name(PRIM__ACTION_START), "start");
    ASSERT_STR_EQ(prim__action_name(PRIM__ACTION_STOP), "stop");
}
int
main(void)
{
    RUN(test_walk_cadence);
    RUN(test_walk_stop_reach);
    RUN(test_standing_reach);
    RUN(test_uncuttable);
    return 0;
}
