/* SPDX-License-Identifier: MIT */
/*
 * reach.c - an agent's reach (agent.h): the stance it is planned from (where the learned
 * reach, its map asked for the height that brings the palm there, brings the palm to the
 * goal), the moment the primitives bring the hand closest, and in the reach the arm (and the
 * spine, for a target beyond it) drawn onto the target by two-bone IK, fully from that moment
 * for HOLD_S (prim_agent_step, step 6).
 */
#include <math.h>
#include <string.h>

#include "agent.h"
#include "body.h"
#include "limb.h"
#include "quat.h"

#define REACH_HEIGHT_STEPS 4    /* secant steps on the height the reach's map is asked for */
#define REACH_HEIGHT_TOL_M 0.01 /* ... until the palm comes this near the goal's height */
#define REACH_SPAN 0.97 /* the spine bends until the arm need stretch no further than this */
#define HOLD_S 0.6      /* s: the hand stays on the target this long */

/* The wrist of the hand reach slot s reaches with. */
static int
reach_wrist(const struct slot *s)
{
    return s->mirrored ? PRIM_JOINT_L_WRIST : PRIM_JOINT_R_WRIST;
}

/* Reach slot s posed alone at phase phi, facing heading: its sole points and the reaching
 * palm, hips-relative; returns the lowest sole point. */
static int
reach_pose(const struct prim_agent *a, const struct slot *s, double phi, double heading,
           double soles[4][3], double palm[3])
{
    double sig[PRIM__SIGNALS];
    double rot[PRIM_JOINT_COUNT * 4], wr[PRIM_JOINT_COUNT * 4], pos[PRIM_JOINT_COUNT * 3];
    prim__mix_slot_at(a, s, &prim__body_whole, phi, sig);
    prim__body_pose(&prim__body_whole, sig, heading, rot);
    prim__body_fk(a->model, &prim__body_whole, rot, wr, pos);
    prim__body_palm(a->model, wr, pos, reach_wrist(s), palm);
    return prim__body_soles(a->model, wr, pos, soles);
}

/* The reach begins: where would the primitives alone take the hand, and when? */
void
prim__reach_plan(struct prim_agent *a)
{
    const struct slot *s = &a->slot[a->cur];
    double best = HUGE_VAL, best_phase = PRIM_PI;
    enum { N = 64 };
    for (int n = 0; n < N; n++) {
        /* The hand is drawn to the target over the reach's middle half, never in a snap. */
        double phi = PRIM_TAU * (0.25 + 0.5 * (n + 0.5) / N);
        double soles[4][3], palm[3];
        int low = reach_pose(a, s, phi, a->heading, soles, palm);
        /* The body where the points on the floor say (the feet stand through the reach: all
         * of them, as feet.c plants them), its lowest point on the floor. */
        double root[2] = {0.0, 0.0}, held = 0.0;
        for (int p = 0; p < 4; p++)
            if (a->locked[p]) {
                root[0] += prim__feet_root_from(a, p, soles[p], 0);
                root[1] += prim__feet_root_from(a, p, soles[p], 1);
                held += 1.0;
            }
        if (held == 0.0) { /* none yet: the lowest */
            int p = prim__feet_held_point(a);
            root[0] = prim__feet_root_from(a, p, soles[p], 0);
            root[1] = prim__feet_root_from(a, p, soles[p], 1);
            held = 1.0;
        }
        double world[3] = {root[0] / held + palm[0], palm[1] - soles[low][1],
                           root[1] / held + palm[2]};
        double d = sqrt((world[0] - a->goal[0]) * (world[0] - a->goal[0]) +
                        (world[1] - a->goal[1]) * (world[1] - a->goal[1]) +
                        (world[2] - a->goal[2]) * (world[2] - a->goal[2]));
        if (d < best) {
            best = d;
            best_phase = phi;
        }
    }
    a->reach_phase = best_phase;
    a->reach_miss = best;
    a->reach_active = true;
}

/*
 * The learned reach asked for height h: at its extreme (the phase of its middle half whose
 * palm is highest, or lowest for a goal below where the palm begins), the palm's height
 * above the floor and where it lies from where the hips were when the reach began,
 * (forward, right) of the heading, posed with both feet where they stand (they do: feet.c
 * plants them). Returns that height.
 */
static double
reach_palm(const struct prim_agent *a, double h, double want_h, double at[2])
{
    double length = a->rt->range[PRIM__ACTION_REACH].length_typ_m;
    struct prim__planned p = {PRIM__ACTION_REACH, length,
                              prim__runtime_duration(a->rt, PRIM__ACTION_REACH, length, 0.0), h,
                              0.0};
    struct slot s;
    prim__slot_fill(a, &p, &s);
    double feet0[2] = {0.0, 0.0}, best = -HUGE_VAL, best_h = want_h, up = 1.0;
    enum { N = 64 };
    for (int n = -1; n < N; n++) {
        /* n = -1: the reach's first pose, where the feet are put */
        double phi = n < 0 ? 0.0 : PRIM_TAU * (0.25 + 0.5 * (n + 0.5) / N);
        double soles[4][3], palm[3], feet[2] = {0.0, 0.0};
        int low = reach_pose(a, &s, phi, 0.0, soles, palm);
        for (int q = 0; q < 4; q++) {
            feet[0] += 0.25 * soles[q][0];
            feet[1] += 0.25 * soles[q][2];
        }
        double height = palm[1] - soles[low][1];
        if (n < 0) {
            memcpy(feet0, feet, sizeof(feet0));
            up = want_h >= height ? 1.0 : -1.0;
            continue;
        }
        if (up * height > best) { /* heading 0: forward +z, right -x */
            best = up * height;
            best_h = height;
            at[0] = palm[2] + feet0[1] - feet[1];
            at[1] = -(palm[0] + feet0[0] - feet[0]);
        }
    }
    return best_h;
}

/*
 * The reach for the goal: the height to ask its map for, so that the palm comes to the
 * goal's height (the map's reaches stop 10-17 cm above the heights they are asked for: a
 * few secant steps, within the heights trained on and PRIM__REACH_BELOW_M below), and where the goal must lie from the
 * hips when the reach begins for the primitives alone to bring the palm to it (stance):
 * not where the data's actors stood from theirs (the comfort distance), since the learned
 * reach reaches further.
 */
void
prim__reach_stance(struct prim_agent *a)
{
    const struct prim__action_range *r = &a->rt->range[PRIM__ACTION_REACH];
    double lo = r->height_lo_m - PRIM__REACH_BELOW_M, hi = r->height_hi_m, want = a->goal[1];
    double asked[2] = {want, 0.0}, got[2] = {0.0, 0.0}, at[2] = {a->model->comfort_m, 0.0};
    got[0] = reach_palm(a, asked[0], want, at);
    a->reach_height = asked[0];
    memcpy(a->stance, at, sizeof(at));
    double best = fabs(got[0] - want);
    for (int it = 0; it < REACH_HEIGHT_STEPS && best > REACH_HEIGHT_TOL_M; it++) {
        double next = it == 0 || fabs(got[1] - got[0]) < 1e-6
                          ? asked[0] + (want - got[0])
                          : asked[1] + (want - got[1]) * (asked[1] - asked[0]) / (got[1] - got[0]);
        next = fmin(fmax(next, lo), hi);
        if (it > 0) {
            asked[0] = asked[1];
            got[0] = got[1];
        }
        asked[1] = next;
        got[1] = reach_palm(a, next, want, at);
        if (fabs(got[1] - want) < best) {
            best = fabs(got[1] - want);
            a->reach_height = next;
            memcpy(a->stance, at, sizeof(at));
        }
    }
    a->stance_height = want;
}

/*
 * A target beyond the reach of the arm (its wrist given; shoulder, elbow and wrist follow
 * each other in the contract's joints) from where the primitives put the shoulder: the spine
 * bends towards it (about the axis across the spine-to-shoulder and spine-to-target lines)
 * until the shoulder is within REACH_SPAN of the arm's length from it (or, for a target
 * further than that, until the shoulder points at it), times b. Updates
 * rot, world_rot and pos (hips-relative) of the whole pose.
 */
_Static_assert(PRIM_JOINT_L_WRIST == PRIM_JOINT_L_SHOULDER + 2 &&
                   PRIM_JOINT_R_WRIST == PRIM_JOINT_R_SHOULDER + 2,
               "an arm's joints follow each other");
static void
bend_to_reach(const struct prim_model *m, double rot[PRIM_JOINT_COUNT * 4],
              double world_rot[PRIM_JOINT_COUNT * 4], double pos[PRIM_JOINT_COUNT * 3], int wrist,
              const double target[3], double b)
{
    const double *shoulder = &pos[(wrist - 2) * 3], *pivot = &pos[PRIM_JOINT_SPINE * 3];
    double arm = prim__norm3(m->offsets[wrist - 1]) + prim__norm3(m->offsets[wrist]) +
                 fmin(prim__norm3(m->ends[wrist]), PRIM__PALM_M);
    double span = REACH_SPAN * arm, st[3], v[3], t[3];
    for (int k = 0; k < 3; k++) {
        st[k] = target[k] - shoulder[k];
        v[k] = shoulder[k] - pivot[k];
        t[k] = target[k] - pivot[k];
    }
    double nv = prim__norm3(v), nt = prim__norm3(t);
    /* A target further than the bent spine can bring the shoulder within span of it: the
     * spine bends all the way towards it (then is 0), as it does the moment it comes in. */
    if (prim__norm3(st) <= span || nv < 1e-6 || nt < 1e-6)
        return;
    double now = acos(fmax(-1.0, fmin(1.0, (v[0] * t[0] + v[1] * t[1] + v[2] * t[2]) / (nv * nt))));
    double then = acos(fmax(-1.0, fmin(1.0, (nv * nv + nt * nt - span * span) / (2.0 * nv * nt))));
    double axis[3], turn[4], q[4], inv[4];
    prim__cross3(axis, v, t);
    double na = prim__norm3(axis);
    if (!(now > then) || na < 1e-9)
        return;
    for (int k = 0; k < 3; k++)
        axis[k] /= na;
    prim__quat_from_axis_angle(turn, axis, b * (now - then));
    prim__quat_mul(q, turn, &world_rot[PRIM_JOINT_SPINE * 4]);
    prim__quat_conj(inv, &world_rot[PRIM_JOINT_HIPS * 4]);
    prim__quat_mul(&rot[PRIM_JOINT_SPINE * 4], inv, q);
    prim__quat_normalize(&rot[PRIM_JOINT_SPINE * 4]);
    prim__body_fk(m, &prim__body_whole, rot, world_rot, pos);
}

/* How much of the arm's correction applies at phase phi of the reach: 0 at its ends, 1 from
 * reach_phase for HOLD_S (the hand takes hold of the target; at most half of the way to the
 * end), smooth. */
static double
reach_blend(const struct prim_agent *a, double phi)
{
    double r = a->reach_phase, hold = PRIM_TAU * HOLD_S / a->slot[a->cur].duration_s;
    double lo = r, hi = fmin(r + hold, r + 0.5 * (PRIM_TAU - r));
    double u = phi < lo ? phi / lo : phi > hi ? (PRIM_TAU - phi) / (PRIM_TAU - hi) : 1.0;
    u = fmax(0.0, fmin(1.0, u));
    return u * u * (3.0 - 2.0 * u);
}

void
prim__reach_arm(const struct prim_agent *a, double phi, double rot[PRIM_JOINT_COUNT * 4],
                double wr[PRIM_JOINT_COUNT * 4], double pos[PRIM_JOINT_COUNT * 3])
{
    const struct prim_model *m = a->model;
    double palm[3], want[3], b = reach_blend(a, phi);
    double target[3] = {a->goal[0] - a->root[0], a->goal[1] - a->root[1], a->goal[2] - a->root[2]};
    int wrist = reach_wrist(&a->slot[a->cur]);
    bend_to_reach(m, rot, wr, pos, wrist, target, b);
    prim__body_palm(m, wr, pos, wrist, palm);
    for (int k = 0; k < 3; k++)
        want[k] = palm[k] + b * (target[k] - palm[k]);
    prim__limb_ik(rot, wr, pos, wrist - 2, palm, want, false);
}
