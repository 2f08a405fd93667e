/* SPDX-License-Identifier: MIT */
/*
 * walker.c - the tests' synthetic actor (walker.h).
 */
#include <math.h>
#include <string.h>

#include "harness.h"
#include "prim.h"
#include "private.h"
#include "quat.h"
#include "walker.h"

#define THIGH_M 0.45
#define SHIN_M 0.45
#define ANKLE_H_M 0.08  /* ankle above the floor with the foot flat */
#define HIP_DROP_M 0.05 /* hip joints below the root */
#define STANCE 0.62     /* fraction of a cycle a foot is down */
#define LIFT_M 0.10
#define ROOT_ABOVE_ANKLE_M 0.80

static const double x_axis[3] = {1.0, 0.0, 0.0};
static const double z_axis[3] = {0.0, 0.0, 1.0};

struct prim_clip *
prim_test_actor_new(size_t n, double fps)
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

static void
foot_at(const struct prim_test_foot_plan *p, double t, double *y, double *z)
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

void
prim_test_actor_pose(struct prim_clip *c, size_t f, double root_z,
                     const struct prim_test_foot_plan plan[2], double right_arm_rad)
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

/* The right hand's bone end is the segmenter's palm here. */
double
prim_test_right_hand_top(const struct prim_clip *c, size_t *frame)
{
    double best = -HUGE_VAL;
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

void
prim_test_walk_plans(struct prim_test_foot_plan plan[2], double t0, double t_end, double stride_m,
                     double period_s)
{
    double v = stride_m / period_s;
    for (int foot = 0; foot < 2; foot++) {
        struct prim_test_foot_plan *p = &plan[foot];
        p->n = 0;
        for (double t = t0 + 0.5 * period_s * foot - 2.0 * period_s; t < t_end + period_s;
             t += period_s) {
            ASSERT(p->n < 32);
            p->land[p->n] = t;
            p->lift[p->n] = t + STANCE * period_s;
            p->z[p->n] = v * t + PRIM_TEST_AHEAD_M;
            p->n++;
        }
    }
}

struct prim_clip *
prim_test_walk(double fps, double t_end, double stride_m, double period_s,
               struct prim_test_foot_plan plan[2])
{
    size_t n = (size_t)(t_end * fps) + 1;
    struct prim_clip *c = prim_test_actor_new(n, fps);
    struct prim_test_foot_plan own[2];
    if (plan == NULL)
        plan = own;
    prim_test_walk_plans(plan, 0.3, t_end, stride_m, period_s);
    for (size_t f = 0; f < n; f++)
        prim_test_actor_pose(c, f, stride_m / period_s * (double)f / fps, plan, 0.0);
    return c;
}

struct prim_clip *
prim_test_walk_stop_reach(double fps, struct prim_test_stop_reach *times)
{
    double v = PRIM_TEST_STRIDE_M / PRIM_TEST_PERIOD_S;
    double t_stop = 3.6;                                /* the last left heel strike */
    double t_close = t_stop + 0.5 * PRIM_TEST_PERIOD_S; /* the right foot lands beside it */
    double t_arm = t_close + 0.3, t_end = t_arm + 4.0;
    size_t n = (size_t)(t_end * fps) + 1;
    struct prim_clip *c = prim_test_actor_new(n, fps);
    struct prim_test_foot_plan plan[2];
    prim_test_walk_plans(plan, 0.3, t_stop, PRIM_TEST_STRIDE_M, PRIM_TEST_PERIOD_S);
    /* cut both plans at the stop: left stays at its last strike, right closes on it */
    double z_stop = 0.0;
    for (int k = 0; k < plan[0].n; k++)
        if (fabs(plan[0].land[k] - t_stop) < 1e-9) {
            plan[0].lift[k] = HUGE_VAL;
            plan[0].n = k + 1;
            z_stop = plan[0].z[k];
        }
    for (int k = 0; k < plan[1].n; k++)
        if (plan[1].land[k] > t_stop) {
            plan[1].land[k] = t_close;
            plan[1].lift[k] = HUGE_VAL;
            plan[1].z[k] = z_stop;
            plan[1].n = k + 1;
            break;
        }
    /* the root decelerates evenly from t_stop and stops over the feet at t_close */
    double tau = t_close - t_stop;
    ASSERT_NEAR(v * tau / 2.0, PRIM_TEST_AHEAD_M, 0.01);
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
        prim_test_actor_pose(c, f, z, plan, arm * 150.0 * PRIM_DEG);
    }
    if (times != NULL)
        *times = (struct prim_test_stop_reach){t_stop, t_close, t_arm};
    return c;
}
