/* SPDX-License-Identifier: MIT */
/*
 * test-segment.c - cutting clips into actions (lib/import/segment.c).
 *
 * Synthetic clips first, built by hand on a small skeleton with two-bone IK for the legs:
 * a walk at a known cadence and stride at 120 and 30 Hz (every heel strike found within a
 * frame of where it was put, every cycle its stride and period), a walk that stops and reaches up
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

/* ---- a synthetic actor ---------------------------------------------------------------- */

#define THIGH_M 0.45
#define SHIN_M 0.45
#define ANKLE_H_M 0.08  /* ankle above the floor with the foot flat */
#define HIP_DROP_M 0.05 /* hip joints below the root */
#define STRIDE_M 1.2
#define PERIOD_S 1.1
#define STANCE 0.62 /* fraction of a cycle a foot is down */
#define LIFT_M 0.10
#define AHEAD_M 0.30 /* a foot lands this far ahead of the hips */
#define ROOT_ABOVE_ANKLE_M 0.80

static const double x_axis[3] = {1.0, 0.0, 0.0};
static const double z_axis[3] = {0.0, 0.0, 1.0};

static struct prim_clip *
actor_new(size_t n, double fps)
{
    struct prim_clip *c = prim__clip_new(n, fps);
    ASSERT(c != NULL);
    static const double off[PRIM_JOINT_COUNT][3] = {
        [PRIM_JOINT_SPINE] = {0.0, 0.10, 0.0},
        [PRIM_JOINT_CHEST] = {0.0, 0.20, 0.0},
        [PRIM_JOINT_NECK] = {0.0, 0.20, 0.0},
        [PRIM_JOINT_HEAD] = {0.0, 0.10, 0.0},
        [PRIM_JOINT_L_SHOULDER] = {0.18, 0.15, 0.0},
        [PRIM_JOINT_L_ELBOW] = {0.28, 0.0, 0.0},
        [PRIM_JOINT_L_WRIST] = {0.25, 0.0, 0.0},
        [PRIM_JOINT_R_SHOULDER] = {-0.18, 0.15, 0.0},
        [PRIM_JOINT_R_ELBOW] = {-0.28, 0.0, 0.0},
        [PRIM_JOINT_R_WRIST] = {-0.25, 0.0, 0.0},
        [PRIM_JOINT_L_HIP] = {0.09, -HIP_DROP_M, 0.0},
        [PRIM_JOINT_L_KNEE] = {0.0, -THIGH_M, 0.0},
        [PRIM_JOINT_L_ANKLE] = {0.0, -SHIN_M, 0.0},
        [PRIM_JOINT_R_HIP] = {-0.09, -HIP_DROP_M, 0.0},
        [PRIM_JOINT_R_KNEE] = {0.0, -THIGH_M, 0.0},
        [PRIM_JOINT_R_ANKLE] = {0.0, -SHIN_M, 0.0},
    };
    memcpy(c->offsets, off, sizeof(off));
    const double head[3] = {0.0, 0.12, 0.0}, lhand[3] = {0.08, 0.0, 0.0},
                 rhand[3] = {-0.08, 0.0, 0.0}, toe[3] = {0.0, -ANKLE_H_M, 0.14};
    memcpy(c->ends[PRIM_JOINT_HEAD], head, sizeof(head));
    memcpy(c->ends[PRIM_JOINT_L_WRIST], lhand, sizeof(lhand));
    memcpy(c->ends[PRIM_JOINT_R_WRIST], rhand, sizeof(rhand));
    memcpy(c->ends[PRIM_JOINT_L_ANKLE], toe, sizeof(toe));
    memcpy(c->ends[PRIM_JOINT_R_ANKLE], toe, sizeof(toe));
    for (size_t f = 0; f < n; f++)
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            prim__quat_identity(&c->rot[(f * PRIM_JOINT_COUNT + (size_t)j) * 4]);
    return c;
}

static double *
rot_of(struct prim_clip *c, size_t f, int joint)
{
    return &c->rot[(f * PRIM_JOINT_COUNT + (size_t)joint) * 4];
}

/* Arms hanging; the right one raised by a_rad from hanging, sideways (a = pi: straight up). */
static void
arms(struct prim_clip *c, size_t f, double right_rad)
{
    prim__quat_from_axis_angle(rot_of(c, f, PRIM_JOINT_L_SHOULDER), z_axis, -0.5 * PRIM_PI);
    prim__quat_from_axis_angle(rot_of(c, f, PRIM_JOINT_R_SHOULDER), z_axis,
                               0.5 * PRIM_PI - right_rad);
}

/*
 * Two-bone IK in the sagittal plane: the ankle at (dy, dz) from the hip joint, knee forward,
 * foot flat. Rx(a) turns the leg's -Y towards -Z for a > 0, so forward pitch is -a.
 */
static void
leg(struct prim_clip *c, size_t f, int foot, double dy, double dz)
{
    double d = hypot(dy, dz);
    ASSERT(d < THIGH_M + SHIN_M);
    double phi = atan2(dz, -dy);
    double alpha = acos((THIGH_M * THIGH_M + d * d - SHIN_M * SHIN_M) / (2.0 * THIGH_M * d));
    double beta =
        PRIM_PI - acos((THIGH_M * THIGH_M + SHIN_M * SHIN_M - d * d) / (2.0 * THIGH_M * SHIN_M));
    double theta = phi + alpha;
    int hip = foot == 0 ? PRIM_JOINT_L_HIP : PRIM_JOINT_R_HIP;
    prim__quat_from_axis_angle(rot_of(c, f, hip), x_axis, -theta);
    prim__quat_from_axis_angle(rot_of(c, f, hip + 1), x_axis, beta);
    prim__quat_from_axis_angle(rot_of(c, f, hip + 2), x_axis, theta - beta);
}

/* Where a foot is: footprints z[i], landed at land[i], lifted at lift[i] (last: never). */
struct foot_plan {
    int n;
    double z[32], land[32], lift[32];
};

static void
foot_at(const struct foot_plan *p, double t, double *y, double *z)
{
    int i = 0;
    while (i + 1 < p->n && p->land[i + 1] <= t)
        i++;
    ASSERT(p->land[i] <= t);
    if (t < p->lift[i] || i + 1 >= p->n) {
        *y = ANKLE_H_M;
        *z = p->z[i];
        return;
    }
    double u = (t - p->lift[i]) / (p->land[i + 1] - p->lift[i]);
    *y = ANKLE_H_M + LIFT_M * sin(PRIM_PI * u);
    *z = p->z[i] + (p->z[i + 1] - p->z[i]) * 0.5 * (1.0 - cos(PRIM_PI * u));
}

/* Poses frame f from the root's z and the two plans; checks the IK put the ankles there. */
static void
pose(struct prim_clip *c, size_t f, double root_z, const struct foot_plan plan[2],
     double right_arm_rad)
{
    double t = (double)f / c->fps;
    double root[3] = {0.0, ANKLE_H_M + ROOT_ABOVE_ANKLE_M, root_z};
    memcpy(&c->root[f * 3], root, sizeof(root));
    double want[2][2];
    for (int foot = 0; foot < 2; foot++) {
        double y, z;
        foot_at(&plan[foot], t, &y, &z);
        leg(c, f, foot, y - (root[1] - HIP_DROP_M), z - root_z);
        want[foot][0] = y;
        want[foot][1] = z;
    }
    arms(c, f, right_arm_rad);
    double p[PRIM_JOINT_COUNT][3];
    ASSERT_EQ(prim_clip_positions(c, f, p), 0);
    ASSERT_NEAR(p[PRIM_JOINT_L_ANKLE][1], want[0][0], 1e-9);
    ASSERT_NEAR(p[PRIM_JOINT_L_ANKLE][2], want[0][1], 1e-9);
    ASSERT_NEAR(p[PRIM_JOINT_R_ANKLE][1], want[1][0], 1e-9);
    ASSERT_NEAR(p[PRIM_JOINT_R_ANKLE][2], want[1][1], 1e-9);
}

/* The highest point of the right hand's bone end over the clip (the segmenter's palm here). */
static double
right_hand_top(const struct prim_clip *c, size_t *frame)
{
    double best = -INFINITY;
    for (size_t f = 0; f < c->n_frames; f++) {
        double p[PRIM_JOINT_COUNT][3], world[4], e[3];
        ASSERT_EQ(prim_clip_positions(c, f, p), 0);
        /* the arm's joints below the shoulder are identity: its world rotation is the
         * shoulder's (the chest's is identity) */
        memcpy(world, &c->rot[(f * PRIM_JOINT_COUNT + PRIM_JOINT_R_SHOULDER) * 4], sizeof(world));
        prim__quat_rotate(e, world, c->ends[PRIM_JOINT_R_WRIST]);
        if (p[PRIM_JOINT_R_WRIST][1] + e[1] > best) {
            best = p[PRIM_JOINT_R_WRIST][1] + e[1];
            *frame = f;
        }
    }
    return best;
}

/* Gait plans: left heel strikes at t0 + k T, right half a cycle later, from the past on. */
static void
walk_plans(struct foot_plan plan[2], double t0, double t_end)
{
    double v = STRIDE_M / PERIOD_S;
    for (int foot = 0; foot < 2; foot++) {
        struct foot_plan *p = &plan[foot];
        p->n = 0;
        for (double t = t0 + 0.5 * PERIOD_S * foot - 2.0 * PERIOD_S; t < t_end + PERIOD_S;
             t += PERIOD_S) {
            ASSERT(p->n < 32);
            p->land[p->n] = t;
            p->lift[p->n] = t + STANCE * PERIOD_S;
            p->z[p->n] = v * t + AHEAD_M;
            p->n++;
        }
    }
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
        size_t n = (size_t)(t_end * fps) + 1;
        struct prim_clip *c = actor_new(n, fps);
        struct foot_plan plan[2];
        walk_plans(plan, 0.3, t_end);
        for (size_t f = 0; f < n; f++)
            pose(c, f, STRIDE_M / PERIOD_S * (double)f / fps, plan, 0.0);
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
                double t = (double)(end ? a->last : a->first) / fps, best = INFINITY;
                for (int k = 0; k < plan[a->foot].n; k++)
                    if (fabs(plan[a->foot].land[k] - t) < fabs(best))
                        best = plan[a->foot].land[k] - t;
                worst = fmax(worst, fabs(best) * fps);
                if (!(fabs(best) * fps <= tol))
                    FAIL("%.0f Hz: strike at %.3f s, %.1f frames from the nearest put at "
                         "%.3f s",
                         fps, t, best * fps, t + best);
            }
            ASSERT_NEAR(a->duration_s, PERIOD_S, 1.5 / fps);
            ASSERT_NEAR(a->length_m, STRIDE_M, 0.02);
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
    double fps = 120.0, v = STRIDE_M / PERIOD_S;
    double t_stop = 3.6;                      /* the last left heel strike */
    double t_close = t_stop + 0.5 * PERIOD_S; /* the right foot lands beside it */
    double t_arm = t_close + 0.3, t_end = t_arm + 4.0;
    size_t n = (size_t)(t_end * fps) + 1;
    struct prim_clip *c = actor_new(n, fps);
    struct foot_plan plan[2];
    walk_plans(plan, 0.3, t_stop);
    /* cut both plans at the stop: left stays at its last strike, right closes on it */
    double z_stop = 0.0;
    for (int k = 0; k < plan[0].n; k++)
        if (fabs(plan[0].land[k] - t_stop) < 1e-9) {
            plan[0].lift[k] = INFINITY;
            plan[0].n = k + 1;
            z_stop = plan[0].z[k];
        }
    for (int k = 0; k < plan[1].n; k++)
        if (plan[1].land[k] > t_stop) {
            plan[1].land[k] = t_close;
            plan[1].lift[k] = INFINITY;
            plan[1].z[k] = z_stop;
            plan[1].n = k + 1;
            break;
        }
    /* the root decelerates evenly from t_stop and stops over the feet at t_close */
    double tau = t_close - t_stop;
    ASSERT_NEAR(v * tau / 2.0, AHEAD_M, 0.01);
    for (size_t f = 0; f < n; f++) {
        double t = (double)f / fps, z;
        if (t < t_stop)
            z = v * t;
        else if (t < t_close)
            z = v * t_stop + v * ((t - t_stop) - (t - t_stop) * (t - t_stop) / (2.0 * tau));
        else
            z = v * t_stop + v * tau / 2.0;
        double arm = 0.0;
        if (t > t_arm && t < t_arm + 2.5) /* up in 1 s, hold 0.5 s, down in 1 s */
            arm = t < t_arm + 1.0   ? 0.5 * (1.0 - cos(PRIM_PI * (t - t_arm)))
                  : t < t_arm + 1.5 ? 1.0
                                    : 0.5 * (1.0 + cos(PRIM_PI * (t - t_arm - 1.5)));
        pose(c, f, z, plan, arm * 150.0 * PRIM_DEG);
    }
    size_t top_frame = 0;
    double top = right_hand_top(c, &top_frame);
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
    ASSERT_NEAR((double)adapt->last / fps, t_close, 2.0 / fps);
    ASSERT_EQ(reach->first, adapt->last);
    ASSERT_NEAR(adapt->length_m, STRIDE_M / 2.0 + AHEAD_M, 0.02);
    ASSERT_EQ(reach->hand, 1);
    ASSERT_EQ(adapt->hand, 1);
    ASSERT_NEAR(reach->reach_height_m, top, 0.01);
    ASSERT_NEAR(adapt->reach_height_m, top, 0.01);
    ASSERT_NEAR((double)reach->extreme, (double)top_frame, 0.6 * fps); /* the hold */
    /* the hand comes back down by t_arm + 2.5 */
    ASSERT(reach->last < n - 1 && (double)reach->last / fps < t_arm + 2.6);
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
    struct prim_clip *c = actor_new(n, fps);
    struct foot_plan plan[2] = {{.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {INFINITY}},
                                {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {INFINITY}}};
    for (size_t f = 0; f < n; f++) {
        double t = (double)f / fps;
        double arm = t > 1.0 && t < 3.0 ? 0.5 * (1.0 - cos(PRIM_PI * (t - 1.0))) : 0.0;
        pose(c, f, 0.0, plan, arm * 160.0 * PRIM_DEG);
    }
    size_t top_frame = 0;
    double top = right_hand_top(c, &top_frame);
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
    struct foot_plan still[2] = {{.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {INFINITY}},
                                 {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {INFINITY}}};
    struct prim__segmentation seg;
    /* standing still */
    struct prim_clip *c = actor_new(240, 60.0);
    for (size_t f = 0; f < c->n_frames; f++)
        pose(c, f, 0.0, still, 0.0);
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
    c = actor_new(5, 120.0);
    for (size_t f = 0; f < c->n_frames; f++)
        pose(c, f, 0.0, still, 0.0);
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
