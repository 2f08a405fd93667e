/* SPDX-License-Identifier: MIT */
/*
 * test-segment.c - cutting clips into actions (lib/import/segment.c).
 *
 * Synthetic clips first, built by hand on a small skeleton with two-bone IK for the legs:
 * a walk at a known cadence and stride at 120 and 30 Hz (every heel strike found within a
 * frame of where it was put, every cycle its stride and period), a walk that stops and reaches up
 * (steps, the ADAPT step, a REACH at the height forward kinematics gives), a standing reach,
 * and takes that cannot be cut (standing still, lying, too short).
 *
 * Then every real take in ../shared/mocap (skipped with 77 when it is absent): the
 * invariants of a segmentation on all of them, and what the takes' READMEs say on the ones
 * they describe. A table of every take's segmentation goes to stderr for review.
 */
#include <dirent.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "clip.h"
#include "harness.h"
#include "prim.h"
#include "private.h"
#include "quat.h"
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

static void
check_invariants(const struct prim_clip *clip, const struct prim__segmentation *seg,
                 const char *name)
{
    if (seg->n_actions == 0 && seg->note[0] == '\0')
        FAIL("%s: no actions and no note", name);
    for (size_t i = 0; i < seg->n_actions; i++) {
        const struct prim__action *a = &seg->actions[i];
        if (!(a->first < a->last && a->last < clip->n_frames))
            FAIL("%s: action %zu spans %zu..%zu of %zu frames", name, i, a->first, a->last,
                 clip->n_frames);
        if (i > 0 && a->first < seg->actions[i - 1].last)
            FAIL("%s: action %zu starts at %zu before %zu ends at %zu", name, i, a->first, i - 1,
                 seg->actions[i - 1].last);
        ASSERT(a->type >= PRIM__ACTION_STEP && a->type <= PRIM__ACTION_STOP);
        ASSERT_NEAR(a->duration_s, (double)(a->last - a->first) / clip->fps, 1e-9);
        ASSERT(a->duration_s > 0.0 && a->length_m >= 0.0 && isfinite(a->turn_rad));
        bool reach = a->type == PRIM__ACTION_REACH, adapt = a->type == PRIM__ACTION_ADAPT;
        if (reach) {
            ASSERT_EQ(a->foot, -1);
        } else {
            ASSERT(a->foot == 0 || a->foot == 1);
            /* plausible gait cycles: a stride of up to 2.5 m in 0.3 to 3 s */
            if (!(a->duration_s >= 0.3 && a->duration_s <= 3.0 && a->length_m <= 2.5))
                FAIL("%s: %s of %.2f m in %.2f s", name, prim__action_name(a->type), a->length_m,
                     a->duration_s);
        }
        if (reach || adapt) {
            ASSERT(a->hand == 0 || a->hand == 1);
            ASSERT(a->reach_height_m > -0.1 && a->reach_height_m < 2.6);
            ASSERT(a->extreme < clip->n_frames);
            if (reach)
                ASSERT(a->extreme >= a->first);
        } else {
            ASSERT_EQ(a->hand, -1);
        }
    }
}

static size_t
count_type(const struct prim__segmentation *seg, enum prim__action_type type)
{
    size_t n = 0;
    for (size_t i = 0; i < seg->n_actions; i++)
        n += seg->actions[i].type == type;
    return n;
}

static void
segment_ok(const struct prim_clip *clip, struct prim__segmentation *seg, const char *name)
{
    ASSERT_EQ(prim__segment_clip(clip, seg), 0);
    check_invariants(clip, seg, name);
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
        segment_ok(c, &seg, "synthetic walk");
        /* the foot lands softly (its speed goes to zero at the strike), and the smoothing
         * spreads over 3 frames at 120 Hz: still within a frame */
        double tol = 1.0, worst = 0.0;
        ASSERT(seg.n_actions >= 4);
        ASSERT_EQ(count_type(&seg, PRIM__ACTION_STEP), seg.n_actions);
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
    segment_ok(c, &seg, "synthetic walk, stop, reach");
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
    segment_ok(c, &seg, "synthetic standing reach");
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
    segment_ok(c, &seg, "standing");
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
    segment_ok(c, &seg, "lying");
    ASSERT_EQ(seg.n_actions, 0);
    ASSERT(strstr(seg.note, "not above the feet") != NULL);
    fprintf(stderr, "lying: %s\n", seg.note);
    prim__segmentation_fini(&seg);
    prim_clip_free(c);
    /* too short */
    c = actor_new(5, 120.0);
    for (size_t f = 0; f < c->n_frames; f++)
        pose(c, f, 0.0, still, 0.0);
    segment_ok(c, &seg, "short");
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

/* ---- real takes ----------------------------------------------------------------------- */

struct take_seg {
    char name[128];
    struct prim_clip *clip;
    struct prim__segmentation seg;
};

static bool
has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcasecmp(s + n - m, suffix) == 0;
}

static bool
starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* One line a take: counts by type, stride and duration ranges of the gait cycles, reaches. */
static void
print_row(const struct take_seg *t)
{
    const struct prim__segmentation *s = &t->seg;
    double lmin = INFINITY, lmax = 0.0, dmin = INFINITY, dmax = 0.0;
    char reaches[160] = "";
    for (size_t i = 0; i < s->n_actions; i++) {
        const struct prim__action *a = &s->actions[i];
        if (a->type == PRIM__ACTION_REACH) {
            size_t len = strlen(reaches);
            if (len + 12 < sizeof(reaches))
                snprintf(reaches + len, sizeof(reaches) - len, "%s%.2f%c@%.2f", len ? " " : "",
                         a->reach_height_m, "LR"[a->hand], (double)a -> extreme / t -> clip -> fps);
            continue;
        }
        lmin = fmin(lmin, a->length_m);
        lmax = fmax(lmax, a->length_m);
        dmin = fmin(dmin, a->duration_s);
        dmax = fmax(dmax, a->duration_s);
    }
    char cycles[64] = "-";
    if (lmax > 0.0)
        snprintf(cycles, sizeof(cycles), "%.2f-%.2f m %.2f-%.2f s", lmin, lmax, dmin, dmax);
    fprintf(stderr, "%-40s %5zu %3.0f | %2zu %2zu %2zu %2zu %2zu | %-26s | %s%s%s\n", t->name,
            t->clip->n_frames, t->clip->fps, count_type(s, PRIM__ACTION_STEP),
            count_type(s, PRIM__ACTION_ADAPT), count_type(s, PRIM__ACTION_REACH),
            count_type(s, PRIM__ACTION_START), count_type(s, PRIM__ACTION_STOP), cycles, reaches,
            reaches[0] && s->note[0] ? "; " : "", s->note);
}

static void
load_take(struct take_seg *t, const char *path, const char *asf, const char *name)
{
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    if (prim_take_load(path, asf, &take, &err) != 0)
        FAIL("%s:%ld: %s", err.path, err.line, err.text);
    if (prim_clip_from_take(take, &t->clip, &err) != 0)
        FAIL("%s: %s", path, err.text);
    prim_take_free(take);
    snprintf(t->name, sizeof(t->name), "%s", name);
    segment_ok(t->clip, &t->seg, name);
}

static size_t
load_folder(const char *mocap, const char *folder, struct take_seg *takes, size_t at, size_t cap)
{
    char dir_path[4096];
    snprintf(dir_path, sizeof(dir_path), "%s/%s", mocap, folder);
    DIR *dir = opendir(dir_path);
    ASSERT(dir != NULL);
    struct dirent *e;
    while ((e = readdir(dir)) != NULL) {
        char path[4096 + 256], asf[4096 + 256];
        const char *a = NULL;
        snprintf(path, sizeof(path), "%s/%s", dir_path, e->d_name);
        if (has_suffix(e->d_name, ".amc")) {
            char actor[64] = "";
            sscanf(e->d_name, "HDM_%63[^_]_", actor);
            snprintf(asf, sizeof(asf), "%s/HDM_%s.asf", dir_path, actor);
            a = asf;
        } else if (!has_suffix(e->d_name, ".bvh")) {
            continue;
        }
        ASSERT(at < cap);
        load_take(&takes[at++], path, a, e->d_name);
    }
    closedir(dir);
    return at;
}

static int
cmp_take(const void *a, const void *b)
{
    return strcmp(((const struct take_seg *)a)->name, ((const struct take_seg *)b)->name);
}

static const struct take_seg *
find_take(const struct take_seg *takes, size_t n, const char *prefix)
{
    for (size_t i = 0; i < n; i++)
        if (starts_with(takes[i].name, prefix))
            return &takes[i];
    fprintf(stderr, "note: %s is not in the data, its check is skipped\n", prefix);
    return NULL;
}

/* The highest (dir +1) or lowest (-1) REACH of a take, NULL if none. */
static const struct prim__action *
extreme_reach(const struct take_seg *t, int dir)
{
    const struct prim__action *best = NULL;
    for (size_t i = 0; i < t->seg.n_actions; i++) {
        const struct prim__action *a = &t->seg.actions[i];
        if (a->type == PRIM__ACTION_REACH &&
            (best == NULL || dir * a->reach_height_m > dir * best->reach_height_m))
            best = a;
    }
    return best;
}

static void
check_cmu_walks(const struct take_seg *takes, size_t n)
{
    /* the CMU index: these trials are "walk"; 07_04, 07_05, 08_04 "slow walk", 08_05
     * "walk/stride", 08_07 "walk, exaggerated stride", 08_11 "slow walk/stride" */
    static const char *const walks[] = {"02_01", "02_02", "05_01", "06_01", "07_01", "07_02",
                                        "07_03", "07_06", "07_07", "07_08", "07_09", "07_11",
                                        "08_01", "08_02", "08_03", "08_06", "08_08", "08_10",
                                        "10_04", "12_01", "12_02", "12_03"};
    static const char *const slow[] = {"07_04", "07_05", "08_04", "08_05", "08_07", "08_11"};
    for (size_t w = 0; w < PRIM_ARRAY_SIZE(walks) + PRIM_ARRAY_SIZE(slow); w++) {
        bool normal = w < PRIM_ARRAY_SIZE(walks);
        const char *name = normal ? walks[w] : slow[w - PRIM_ARRAY_SIZE(walks)];
        const struct take_seg *t = find_take(takes, n, name);
        if (t == NULL)
            continue;
        size_t steps = count_type(&t->seg, PRIM__ACTION_STEP);
        if (steps < 1 || steps > 3)
            FAIL("%s: %zu STEP cycles, expected 1 to 3", name, steps);
        ASSERT_EQ(count_type(&t->seg, PRIM__ACTION_REACH) + count_type(&t->seg, PRIM__ACTION_ADAPT),
                  0);
        /* normal walks: strides 1.0-1.8 m in 0.8-1.4 s, give or take (07_11 walks at 1.6 m/s
         * in 1.82 m strides, subject 12 at 0.8 m/s in 1.42 s cycles); slow walks up to 1.7 s,
         * the exaggerated strides up to 2.3 m */
        double lmax = normal ? 1.85 : 2.3, dmax = normal ? 1.45 : 1.7;
        for (size_t i = 0; i < t->seg.n_actions; i++) {
            const struct prim__action *a = &t->seg.actions[i];
            if (a->type != PRIM__ACTION_STEP)
                continue;
            if (!(a->length_m >= 1.0 && a->length_m <= lmax && a->duration_s >= 0.8 &&
                  a->duration_s <= dmax))
                FAIL("%s: a STEP of %.2f m in %.2f s", name, a->length_m, a->duration_s);
        }
    }
}

/*
 * HDM05 is used here for evaluation only: the shipped model never trains on it (it is CC
 * BY-SA). Its README's grabHighR table: right hand (end of rhand) above the floor, cm, and
 * when. That floor is the lowest toe-tip point over the take; in the takes that step in, the
 * toes dip at push-off up to 8 cm (actor bk) below where the feet stand, so there the README
 * is higher than the height above the standing floor by that much; elsewhere within 3.5 cm.
 */
static void
check_hdm_grabs(const struct take_seg *takes, size_t n)
{
    static const struct {
        const char *name;
        double cm, at_s;
        bool steps_in;
    } table[] = {
        {"HDM_bd_grabHighR_001", 165, 1.54, true},  {"HDM_bd_grabHighR_002", 166, 1.32, true},
        {"HDM_bd_grabHighR_003", 164, 0.71, false}, {"HDM_bd_grabHighR_004", 161, 0.65, false},
        {"HDM_bk_grabHighR_005", 185, 1.34, true},  {"HDM_bk_grabHighR_006", 180, 0.78, true},
        {"HDM_bk_grabHighR_007", 187, 1.47, true},  {"HDM_bk_grabHighR_008", 172, 0.88, false},
        {"HDM_bk_grabHighR_009", 172, 0.56, false}, {"HDM_bk_grabHighR_010", 173, 0.69, false},
        {"HDM_dg_grabHighR_011", 163, 1.38, false}, {"HDM_dg_grabHighR_012", 166, 1.43, true},
        {"HDM_dg_grabHighR_013", 164, 0.57, false}, {"HDM_dg_grabHighR_014", 162, 0.69, false},
        {"HDM_dg_grabHighR_015", 164, 0.89, false}, {"HDM_dg_grabHighR_016", 162, 0.73, false},
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(table); i++) {
        const struct take_seg *t = find_take(takes, n, table[i].name);
        if (t == NULL)
            continue;
        const struct prim__action *r = extreme_reach(t, +1);
        if (r == NULL)
            FAIL("%s: no REACH", table[i].name);
        ASSERT_EQ(r->hand, 1);
        double want = table[i].cm / 100.0, tol = table[i].steps_in ? 0.09 : 0.035;
        if (!(r->reach_height_m <= want + 0.01 && r->reach_height_m >= want - tol))
            FAIL("%s: REACH to %.3f m, README %.2f m", table[i].name, r->reach_height_m, want);
        /* the hand may hold at the top for half a second (dg 013): the README's moment lies
         * in the REACH, and the extreme near it or on that plateau */
        double fps = t->clip->fps;
        ASSERT((double)r->first / fps <= table[i].at_s && (double)r->last / fps >= table[i].at_s);
        ASSERT_NEAR((double)r->extreme / fps, table[i].at_s, 0.6);
    }
    /* depositFloorR: the right hand down to 0-17 cm (README), the take's lowest REACH */
    for (size_t i = 0; i < n; i++) {
        if (strstr(takes[i].name, "depositFloorR") == NULL)
            continue;
        const struct prim__action *r = extreme_reach(&takes[i], -1);
        if (r == NULL)
            FAIL("%s: no REACH", takes[i].name);
        ASSERT_EQ(r->hand, 1);
        if (!(r->reach_height_m < 0.17))
            FAIL("%s: REACH down to %.3f m", takes[i].name, r->reach_height_m);
    }
}

static void
check_accad(const struct take_seg *takes, size_t n)
{
    /* walks to a box on the floor: steps, the ADAPT step, then the REACH down (README: the
     * hand lowest at 5.0 s, 19 cm above the lowest foot point of the whole take; the floor
     * under the box is 5 cm higher than that, and the palm 2-8 cm lower than the hand joint) */
    const struct take_seg *t = find_take(takes, n, "Female1_B19_WalkToPickUpBox");
    if (t != NULL) {
        const struct prim__segmentation *s = &t->seg;
        ASSERT(s->n_actions >= 3);
        const struct prim__action *reach = &s->actions[s->n_actions - 1];
        const struct prim__action *adapt = &s->actions[s->n_actions - 2];
        ASSERT_EQ(reach->type, PRIM__ACTION_REACH);
        ASSERT_EQ(adapt->type, PRIM__ACTION_ADAPT);
        ASSERT_EQ(reach->first, adapt->last);
        ASSERT(count_type(s, PRIM__ACTION_STEP) >= 1);
        ASSERT_EQ(s->actions[0].type, PRIM__ACTION_STEP);
        ASSERT(reach->reach_height_m < 0.25);
        ASSERT_NEAR((double)reach->extreme / t->clip->fps, 5.0, 0.25);
        /* the paper's shortened adaptive step */
        ASSERT(adapt->length_m < s->actions[0].length_m);
    }
    /* from rest, and to rest */
    static const char *const starts[] = {"Female1_B01_StandToWalk", "Male1_B1_StandToWalk"};
    static const char *const stops[] = {"Female1_B02_WalkToStand.", "Female1_B02_WalkToStandT2",
                                        "Male1_B2_WalkToStand"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(starts) + PRIM_ARRAY_SIZE(stops); i++) {
        bool start = i < PRIM_ARRAY_SIZE(starts);
        const char *name = start ? starts[i] : stops[i - PRIM_ARRAY_SIZE(starts)];
        t = find_take(takes, n, name);
        if (t == NULL)
            continue;
        if (t->seg.n_actions == 0) {
            /* see Male1 in the report: its clips come out lying on their side */
            fprintf(stderr, "note: %s not cut: %s\n", name, t->seg.note);
            continue;
        }
        const struct prim__action *a = &t->seg.actions[start ? 0 : t->seg.n_actions - 1];
        ASSERT_EQ(a->type, start ? PRIM__ACTION_START : PRIM__ACTION_STOP);
    }
    /* turns: left is positive */
    static const struct {
        const char *name;
        double deg;
    } turns[] = {{"Female1_B09_WalkTurnLeft90", 90},   {"Female1_B10_WalkTurnLeft45", 45},
                 {"Female1_B11_WalkTurnLeft135", 135}, {"Female1_B12_WalkTurnRight90", -90},
                 {"Female1_B13_WalkTurnRight45", -45}, {"Female1_B14_WalkTurnRight135", -135}};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(turns); i++) {
        t = find_take(takes, n, turns[i].name);
        if (t == NULL)
            continue;
        double sum = 0.0;
        for (size_t k = 0; k < t->seg.n_actions; k++)
            sum += t->seg.actions[k].turn_rad;
        if (!(fabs(sum / PRIM_DEG - turns[i].deg) < 30.0))
            FAIL("%s: turns %.0f degrees over its cycles", turns[i].name, sum / PRIM_DEG);
    }
    /* the standing pick-ups and lifts are REACHes, no walking */
    static const char *const standing[] = {"Female1_A05_PickUpBox", "Female1_A06_LiftBox.",
                                           "Female1_A06_LiftBoxT2"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(standing); i++) {
        t = find_take(takes, n, standing[i]);
        if (t == NULL)
            continue;
        ASSERT(t->seg.n_actions >= 1);
        ASSERT_EQ(count_type(&t->seg, PRIM__ACTION_REACH), t->seg.n_actions);
    }
}

static void
check_cmu_reaches(const struct take_seg *takes, size_t n)
{
    /* "jump up to grab, reach for, tiptoe": several reaches to about 1.9-2 m */
    static const char *const names[] = {"13_10", "14_07", "14_08"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(names); i++) {
        const struct take_seg *t = find_take(takes, n, names[i]);
        if (t == NULL)
            continue;
        size_t reaches = count_type(&t->seg, PRIM__ACTION_REACH);
        if (reaches < 3)
            FAIL("%s: %zu REACHes", names[i], reaches);
        for (size_t k = 0; k < t->seg.n_actions; k++) {
            const struct prim__action *a = &t->seg.actions[k];
            if (a->type == PRIM__ACTION_REACH &&
                !(a->reach_height_m > 1.8 && a->reach_height_m < 2.15))
                FAIL("%s: a REACH to %.2f m", names[i], a->reach_height_m);
        }
    }
}

static void
test_real_takes(const char *mocap)
{
    enum { CAP = 512 };
    static struct take_seg takes[CAP];
    size_t n = 0;
    DIR *dir = opendir(mocap);
    ASSERT(dir != NULL);
    struct dirent *e;
    while ((e = readdir(dir)) != NULL) {
        char path[4096 + 256];
        struct stat sb;
        snprintf(path, sizeof(path), "%s/%s", mocap, e->d_name);
        if (e->d_name[0] == '.' || stat(path, &sb) != 0 || !S_ISDIR(sb.st_mode))
            continue;
        n = load_folder(mocap, e->d_name, takes, n, CAP);
    }
    closedir(dir);
    ASSERT(n > 0);
    qsort(takes, n, sizeof(*takes), cmp_take);
    fprintf(stderr, "%-40s %5s %3s | %2s %2s %2s %2s %2s | %-26s | %s\n", "take", "frms", "Hz",
            "st", "ad", "re", "sa", "so", "gait cycles: length, time", "reaches: m hand@s; note");
    for (size_t i = 0; i < n; i++)
        print_row(&takes[i]);
    check_cmu_walks(takes, n);
    check_cmu_reaches(takes, n);
    check_accad(takes, n);
    check_hdm_grabs(takes, n);
    for (size_t i = 0; i < n; i++) {
        prim__segmentation_fini(&takes[i].seg);
        prim_clip_free(takes[i].clip);
    }
}

int
main(void)
{
    RUN(test_walk_cadence);
    RUN(test_walk_stop_reach);
    RUN(test_standing_reach);
    RUN(test_uncuttable);
    const char *mocap = prim_test_mocap_dir();
    if (mocap == NULL) {
        fprintf(stderr, "skip: no motion capture (set PRIM_MOCAP or put it at ../shared/mocap)\n");
        return PRIM_TEST_SKIP;
    }
    fprintf(stderr, "-- test_real_takes (%s)\n", mocap);
    test_real_takes(mocap);
    return 0;
}
