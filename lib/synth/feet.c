/* SPDX-License-Identifier: MIT */
/*
 * feet.c - an agent's feet and where they put its hips (prim_agent_step, step 5; see
 * agent.h). A foot meets the floor at its heel (learned from the data) and its toe; each of
 * them on the floor keeps the place it was put down at (heel strike, foot flat, heel off,
 * toe off as the pose rolls the foot), the data's contacts saying when a foot holds the body
 * where the primitives put the heel down late. The root moves as those points say, at the
 * height that puts them on the floor, and the legs bend by IK (limb.c) to take up the rest.
 * The per-frame path of every agent: no allocation, no lock.
 */
#include <math.h>
#include <string.h>

#include "agent.h"
#include "body.h"
#include "limb.h"
#include "quat.h"

#define CONTACT_BAND_M 0.02     /* a foot this far above the lower one no longer holds the body */
#define SUPPORT_MIN 0.2         /* the feet hold the body at least this much between them */
#define SWING_SPEED_M_S 0.3     /* nor one swinging forward this fast, relative to the hips */
/* The start's: its blend of takes, whose weight shifts before the first lift-off last
 * differently long, glides the first swing foot forward at up to 0.31 m/s (relative to the
 * hips, at 1 to 2 cm) before it lifts; held only to SWING_SPEED_M_S, that foot was let go
 * and slid 9 to 22 cm along the floor in two shuffles. */
#define START_SWING_SPEED_M_S 0.5
#define SWING_CLEARANCE_M 0.012 /* a foot in swing stays this far above the floor */
#define TOE_OFF_BAND_M 0.03     /* a foot let go this near the floor is still leaving it */
#define LEG_REACH 0.995 /* a leg on the floor stretches no further than this of its length */
#define SETTLE_S 0.2    /* s: the hips settle to where the feet say this fast */
/* The data holds a foot from where more than this share of its instances has it down (fully
 * where all do): a share in between is instances that disagree (starts of one or two swings). */
#define DATA_HOLD_LO 0.7
/* The data holds a foot the legs keep within this of the pose's (and less up to twice it):
 * a blend from a long cycle into a short one (into the adaptive step) brings the pose's
 * trailing foot 6 to 10 cm towards the hips while that foot still stands. */
#define HOLD_REACH_M 0.15
#define DROP_MAX_M 0.05   /* the hips are lowered at most this for a foot on the floor */
#define POINT_BAND_M 0.02 /* a sole point this far above its foot's lower one is off the floor */
#define RELEASE_S 0.10    /* s: a foot let go returns to the pose's swing this fast */
/* s: in the start: let go late (START_SWING_SPEED_M_S), up to 22 cm behind the pose, the
 * first swing foot came down 12 cm short of it at RELEASE_S, and the hips sank 10 cm to
 * reach it */
#define START_RELEASE_S 0.05
/* s: over the reach's first this, both feet come to stand fully on the floor */
#define PLANT_S 0.25
/* A foot on the floor is pitched towards flat by up to about this much heel-over-toe height
 * (the primitives put it down a few degrees off the data's flat stance, the heel in the air). */
#define FLATTEN_M 0.01

/* A sole point on the floor, the lowest of them (0 if none is). */
int
prim__feet_held_point(const struct prim_agent *a)
{
    int held = 0;
    for (int p = 1; p < 4; p++)
        if (a->locked[p] && (!a->locked[held] || a->soles_prev[p][1] < a->soles_prev[held][1]))
            held = p;
    return held;
}

/* Where locked point p, at `sole` relative to the hips, puts the hips: axis 0 x, 1 z. */
double
prim__feet_root_from(const struct prim_agent *a, int p, const double sole[3], int axis)
{
    return a->lock_xz[p][axis] - a->lock_offset[p][axis] - sole[axis == 0 ? 0 : 2] +
           a->root_shift * a->approach_dir[axis];
}

/* How often the data has foot f on the floor at phase phi of slot s (0 where it does not say). */
double
prim__feet_slot_contact(const struct prim_agent *a, const struct slot *s, double phi, int f)
{
    if (s->contact == NULL)
        return 0.0;
    size_t n = a->model->n_samples;
    double x = phi / PRIM_TAU * (double)n;
    size_t k = (size_t)x % n;
    double u = x - floor(x);
    const double *c = &s->contact[(size_t)(s->mirrored ? 1 - f : f) * n]; /* its feet swapped */
    return (1.0 - u) * c[k] + u * c[(k + 1) % n];
}

/*
 * How often the data has each foot on the floor at phase phi of the action in play, blended with
 * the next or the previous one as their weights are (Eq. 2). The cycles begin at heel strike
 * in the data, but the primitives put the heel down up to an eighth of a cycle later: this
 * says when the foot holds the body.
 */
static void
data_contacts(const struct prim_agent *a, double phi, double out[2])
{
    const struct slot *from, *to;
    double signed_phi = prim__agent_blend_window(a, phi, &from, &to);
    double alpha = from == NULL ? 1.0 : prim__agent_blend_alpha(signed_phi);
    for (int f = 0; f < 2; f++) {
        out[f] = prim__feet_slot_contact(a, to, phi, f);
        if (from != NULL)
            out[f] = (1.0 - alpha) * prim__feet_slot_contact(a, from, phi, f) + alpha * out[f];
    }
}

/* How much a foot the data has on the floor this often holds the body, 0 to 1. */
double
prim__feet_data_hold(double contact)
{
    double u = fmin(1.0, fmax(0.0, (contact - DATA_HOLD_LO) / (1.0 - DATA_HOLD_LO)));
    return u * u * (3.0 - 2.0 * u);
}

/*
 * How much foot f holds the body by the pose, 0 to 1: full on the floor (its lowest sole
 * point within CONTACT_BAND_M of the other foot's, whichever is lower holds fully), none when
 * it swings forward (relative to the hips, along the heading: the unit (x, z) `ahead`) faster
 * than SWING_SPEED_M_S (START_SWING_SPEED_M_S in the start; measured on pose_soles, the soles
 * before flattening); *still: that second factor alone (1: not swinging forward).
 */
static double
contact_weight(const struct prim_agent *a, double dt, double soles[4][3], double pose_soles[4][3],
               int f, double floor_y, const double ahead[2], double *still)
{
    int p = prim__body_lower_point(soles, f);
    double u = (soles[p][1] - floor_y) / CONTACT_BAND_M;
    double w = u <= 0.0 ? 1.0 : u >= 1.0 ? 0.0 : 1.0 - u * u * (3.0 - 2.0 * u);
    *still = 1.0;
    if (a->placed) {
        double forward = (ahead[0] * (pose_soles[p][0] - a->pose_soles_prev[p][0]) +
                          ahead[1] * (pose_soles[p][2] - a->pose_soles_prev[p][2])) /
                         dt;
        double swing =
            a->slot[a->cur].type == PRIM__ACTION_START ? START_SWING_SPEED_M_S : SWING_SPEED_M_S;
        *still = fmax(0.0, 1.0 - fmax(0.0, forward) / swing);
    }
    return w * *still;
}

/* A critically damped spring of rate w (1/s) from (x, v) towards 0, over dt; e = exp(-w dt). */
static void
spring_to_rest(double *x, double *v, double w, double e, double dt)
{
    double c = *v + w * *x;
    *x = (*x + c * dt) * e;
    *v = (*v - w * c * dt) * e;
}

/* v turned about the vertical by the angle whose cosine and sine are c and s. */
static void
rotate_y(double out[3], double c, double s, const double v[3])
{
    out[0] = c * v[0] + s * v[2];
    out[1] = v[1];
    out[2] = -s * v[0] + c * v[2];
}

/*
 * What the leg adds to foot f's pose this frame (foot_shift): with a point held, the turn
 * and the move that keep the held points where they were put down; else the return to the
 * pose's swing. ahead: the unit (x, z) of the heading.
 */
static void
hold_foot(struct prim_agent *a, int f, double dt, double soles[4][3],
          const double pos[PRIM_JOINT_COUNT * 3], const double point_w[4], const double ahead[2])
{
    int heel = 2 * f, toe = heel + 1;
    const double *ankle = &pos[(f == 0 ? PRIM_JOINT_L_ANKLE : PRIM_JOINT_R_ANKLE) * 3];
    double *fs = a->foot_shift[f], *rate = a->foot_shift_rate[f], was[3];
    bool start = a->slot[a->cur].type == PRIM__ACTION_START;
    double spring = 1.0 / (start ? START_RELEASE_S : RELEASE_S), fade = exp(-dt * spring);
    memcpy(was, fs, sizeof(was));
    if (a->locked[heel] || a->locked[toe]) {
        /* From foot flat on, turned so that heel-to-toe points as the locks do (each where
         * it was last put down), on the toe alone and on the heel alone too: a stance foot
         * the pose rolls up onto either point does not spin about it. Before flat, on the
         * heel at strike, the turn it had is kept. Then moved so that the held points are
         * where they were put down, as much as each holds the foot. */
        a->flat[f] = a->flat[f] || (a->locked[heel] && a->locked[toe]);
        if (a->flat[f]) {
            double pose_dir = atan2(soles[toe][0] - soles[heel][0], soles[toe][2] - soles[heel][2]);
            double lock_dir = atan2(a->lock_xz[toe][0] - a->lock_xz[heel][0],
                                    a->lock_xz[toe][1] - a->lock_xz[heel][1]);
            fs[2] = remainder(lock_dir - pose_dir, PRIM_TAU);
        }
        double c = cos(fs[2]), sn = sin(fs[2]), mx = 0.0, mz = 0.0, mw = 0.0;
        for (int p = heel; p <= toe; p++) {
            if (!a->locked[p])
                continue;
            double arm[3] = {soles[p][0] - ankle[0], 0.0, soles[p][2] - ankle[2]}, turned[3];
            rotate_y(turned, c, sn, arm);
            mx += point_w[p] * (a->lock_xz[p][0] - a->root[0] - ankle[0] - turned[0]);
            mz += point_w[p] * (a->lock_xz[p][1] - a->root[2] - ankle[2] - turned[2]);
            mw += point_w[p];
        }
        fs[0] = mx / mw;
        fs[1] = mz / mw;
        for (int k = 0; k < 3; k++)
            rate[k] = (fs[k] - was[k]) / dt;
    } else {
        a->flat[f] = false;
        for (int k = 0; k < 3; k++)
            spring_to_rest(&fs[k], &rate[k], spring, fade, dt);
        /* Near the floor, a foot let go does not move back on its way to the pose's swing:
         * one springing back to a pose that trails it slid back along the floor (the heel,
         * from strike to flat, at 30 Hz). */
        int low = prim__body_lower_point(soles, f);
        if (a->placed && a->root[1] + soles[low][1] < TOE_OFF_BAND_M) {
            double back = -(ahead[0] * (a->root[0] + ankle[0] + fs[0] - a->ankle_prev[f][0]) +
                            ahead[1] * (a->root[2] + ankle[2] + fs[1] - a->ankle_prev[f][1]));
            if (back > 0.0) {
                fs[0] += back * ahead[0];
                fs[1] += back * ahead[1];
            }
        }
    }
    a->ankle_prev[f][0] = a->root[0] + ankle[0] + fs[0];
    a->ankle_prev[f][1] = a->root[2] + ankle[2] + fs[1];
}

/*
 * How much both feet stand on the floor whatever the pose says, 0 to 1: fully while standing,
 * and over the reach from PLANT_S in. The steps of the reach's takes are their actors'
 * shuffles to a box where the planner's final stance already is: in the blend of them they
 * are a foot sliding at the floor, not a step.
 */
static double
planted(const struct prim_agent *a)
{
    const struct slot *s = &a->slot[a->cur];
    if (s->type == PRIM__AGENT_STAND)
        return 1.0;
    if (s->type != PRIM__ACTION_REACH)
        return 0.0;
    double u = fmin(1.0, a->phase_prev / PRIM_TAU * s->duration_s / PLANT_S);
    return u * u * (3.0 - 2.0 * u);
}

/*
 * Foot f, as much as it held the body the frame before (or as much as plant), pitched about the
 * ankle towards a level sole: a heel-over-toe height d becomes d - FLATTEN_M tanh(d / FLATTEN_M),
 * flat while d is small and rising at the pose's own rate once the heel (or the toe) is well off.
 * Its sole points and world rotation are turned with it; returns the pitch (rad).
 */
static double
flatten_foot(const struct prim_agent *a, int f, double plant, double soles[4][3],
             double wr[PRIM_JOINT_COUNT * 4], const double pos[PRIM_JOINT_COUNT * 3])
{
    int ankle = f == 0 ? PRIM_JOINT_L_ANKLE : PRIM_JOINT_R_ANKLE;
    double *heel = soles[2 * f], *toe = soles[2 * f + 1];
    double dx = toe[0] - heel[0], dz = toe[2] - heel[2], flat = hypot(dx, dz);
    double d = heel[1] - toe[1], length = hypot(flat, d);
    double held = fmax(a->placed ? a->foot_w[f] : 0.0, plant);
    if (held == 0.0 || flat < 1e-6)
        return 0.0;
    double want = d - held * FLATTEN_M * tanh(d / FLATTEN_M);
    double pitch =
        asin(fmax(-1.0, fmin(1.0, d / length))) - asin(fmax(-1.0, fmin(1.0, want / length)));
    /* About the foot's left-right axis: a positive turn raises the toe. */
    double axis[3] = {-dz / flat, 0.0, dx / flat}, q[4], turned[4];
    prim__quat_from_axis_angle(q, axis, pitch);
    for (int p = 2 * f; p <= 2 * f + 1; p++) {
        double arm[3], moved[3];
        for (int k = 0; k < 3; k++)
            arm[k] = soles[p][k] - pos[ankle * 3 + k];
        prim__quat_rotate(moved, q, arm);
        for (int k = 0; k < 3; k++)
            soles[p][k] = pos[ankle * 3 + k] + moved[k];
    }
    prim__quat_mul(turned, q, &wr[ankle * 4]);
    memcpy(&wr[ankle * 4], turned, sizeof(turned));
    return pitch;
}

/*
 * The root from the feet (prim_agent_step, step 5). A sole point of a foot on the floor
 * (within POINT_BAND_M of the foot's lower point) is held where it was put down: the heel
 * from heel strike, both from foot flat, the toe alone from heel off to toe off. The hips
 * go where the held points, seen from the pose, say, weighted by how much each foot holds
 * the body and each point its foot, at the height that puts the feet on the floor. Then the
 * legs take up what is left: each foot with a point held is moved (and, flat, turned about
 * the vertical) so that its points are where they were put down and it stands on the floor
 * as much as it holds the body; a foot let go returns to the pose's swing (spring_to_rest);
 * no foot goes below the floor, and a foot swinging forward stays clear of it. A foot that
 * held the body is first pitched towards flat (flatten_foot); standing and reaching, both
 * feet hold (planted). Every weight is smooth in the pose, so nothing moves in a jump when
 * a contact begins or ends.
 */
void
prim__feet_place(struct prim_agent *a, double dt, double soles[4][3],
                 double rot[PRIM_JOINT_COUNT * 4], double wr[PRIM_JOINT_COUNT * 4],
                 const double pos[PRIM_JOINT_COUNT * 3])
{
    /* How fast a foot swings forward is the pose's: measured on the flattened soles, it
     * would change with the flattening that depends on it, and the two flipped each other
     * from one frame to the next (a foot put down and lifted every other frame). */
    double pose_soles[4][3];
    memcpy(pose_soles, soles, sizeof(pose_soles));
    double plant = planted(a);
    double pitch[2] = {flatten_foot(a, 0, plant, soles, wr, pos),
                       flatten_foot(a, 1, plant, soles, wr, pos)};
    double floor_y = fmin(fmin(soles[0][1], soles[1][1]), fmin(soles[2][1], soles[3][1]));
    /* w: how much each foot stands on the floor by the pose; hold: how much it holds the
     * body, by the pose or by the data's contacts at this phase. */
    double w[2], hold[2], still[2], sum = 0.0, ahead[2] = {sin(a->heading), cos(a->heading)};
    int lower[2];
    for (int f = 0; f < 2; f++) {
        lower[f] = prim__body_lower_point(soles, f);
        w[f] = contact_weight(a, dt, soles, pose_soles, f, floor_y, ahead, &still[f]);
        w[f] = fmax(w[f], plant);
        still[f] = fmax(still[f], plant);
        sum += w[f];
    }
    /* Both (nearly) swinging: the lower foot, lower as the pose has it, takes up what the
     * feet hold below SUPPORT_MIN, fully when neither holds (a switch at none would hand the
     * body from one foot to the other and back, frame by frame, as they hover). */
    if (sum < SUPPORT_MIN) {
        int left = prim__body_lower_point(pose_soles, 0);
        int right = prim__body_lower_point(pose_soles, 1);
        int f = pose_soles[left][1] < pose_soles[right][1] ? 0 : 1;
        w[f] = fmax(w[f], 1.0 - sum / SUPPORT_MIN);
        sum = w[0] + w[1];
    }
    /* The data holds a foot only near where the pose has it: one the pose has moved far
     * from where it was put down is the pose's to swing. */
    double contact[2];
    data_contacts(a, a->phase_prev, contact);
    for (int f = 0; f < 2; f++) {
        double apart = hypot(a->foot_shift[f][0], a->foot_shift[f][1]) / HOLD_REACH_M;
        double near = apart >= 2.0 ? 0.0 : apart <= 1.0 ? 1.0 : 2.0 - apart;
        hold[f] = fmax(w[f], near * prim__feet_data_hold(contact[f]));
    }
    /* How much each point holds its foot: the lower fully, the other less as it rises. */
    double point_w[4];
    for (int p = 0; p < 4; p++) {
        double u = (soles[p][1] - soles[lower[p / 2]][1]) / POINT_BAND_M;
        point_w[p] = hold[p / 2] == 0.0 || u >= 1.0 ? 0.0 : 1.0 - u * u * (3.0 - 2.0 * u);
    }
    /*
     * What calibration left over is made up by the hips over the adaptive step, the feet
     * held: the body is `shift` further along approach_dir than the feet say. A lock keeps
     * the shift of its moment, so a foot put down meanwhile does not count it twice.
     */
    int type = a->slot[a->cur].type;
    double shift = 0.0;
    if (type == PRIM__ACTION_ADAPT || type == PRIM__ACTION_REACH) {
        double u = type == PRIM__ACTION_REACH ? 1.0 : a->phase_prev / PRIM_TAU;
        shift = a->approach_miss * u * u * (3.0 - 2.0 * u);
    } else {
        /* Made up (the stand after the reach) or given up (a new plan): kept by the locks,
         * so that the hips stay where the shift had put them. */
        for (int p = 0; p < 4; p++)
            for (int k = 0; k < 2 && a->locked[p]; k++)
                a->lock_offset[p][k] -= a->root_shift * a->approach_dir[k];
    }
    /*
     * The hips move as the points held before this frame say they moved: each foot as much
     * as it holds the body, each point its foot; and they settle, over SETTLE_S, to where
     * those points say they are. So a change of weights (a foot put down or lifted) moves
     * them smoothly, never in a jump. Their height, that which puts the feet on the floor,
     * the same way.
     */
    a->root_shift = shift;
    double move_x = 0.0, move_z = 0.0, at_x = 0.0, at_z = 0.0, held = 0.0;
    for (int f = 0; f < 2; f++) {
        double fx = 0.0, fz = 0.0, ax = 0.0, az = 0.0, fw = 0.0;
        for (int p = 2 * f; p < 2 * f + 2; p++) {
            if (point_w[p] == 0.0)
                a->locked[p] = false;
            if (!a->locked[p])
                continue;
            double said[2] = {prim__feet_root_from(a, p, soles[p], 0),
                              prim__feet_root_from(a, p, soles[p], 1)};
            fx += point_w[p] * (said[0] - a->said_root[p][0]);
            fz += point_w[p] * (said[1] - a->said_root[p][1]);
            ax += point_w[p] * said[0];
            az += point_w[p] * said[1];
            fw += point_w[p];
            memcpy(a->said_root[p], said, sizeof(said));
        }
        if (fw > 0.0) {
            /* A foot the data holds while the pose still swings it forward is not yet what
             * carries the body. */
            double carries = hold[f] * still[f];
            move_x += carries * fx / fw;
            move_z += carries * fz / fw;
            at_x += carries * ax / fw;
            at_z += carries * az / fw;
            held += carries;
        }
    }
    double settle = 1.0 - exp(-dt / SETTLE_S);
    if (held > 0.0) {
        a->root[0] += move_x / held;
        a->root[2] += move_z / held;
        a->root[0] += (at_x / held - a->root[0]) * settle;
        a->root[2] += (at_z / held - a->root[2]) * settle;
    }
    double on_floor = 0.0, moved = 0.0, held_before = 0.0;
    for (int f = 0; f < 2; f++) {
        double low = fmin(soles[2 * f][1], soles[2 * f + 1][1]);
        on_floor -= w[f] * low / sum;
        if (a->placed) {
            moved -=
                a->foot_w[f] * (low - fmin(a->soles_prev[2 * f][1], a->soles_prev[2 * f + 1][1]));
            held_before += a->foot_w[f];
        }
        a->foot_w[f] = w[f];
    }
    if (held_before > 0.0)
        a->root[1] += moved / held_before + (on_floor - a->root[1] - moved / held_before) * settle;
    else
        a->root[1] = on_floor;
    for (int f = 0; f < 2; f++)
        hold_foot(a, f, dt, soles, pos, point_w, ahead);
    for (int p = 0; p < 4; p++) {
        if (point_w[p] == 0.0 || a->locked[p])
            continue;
        const double *ankle = &pos[(p / 2 == 0 ? PRIM_JOINT_L_ANKLE : PRIM_JOINT_R_ANKLE) * 3];
        const double *fs = a->foot_shift[p / 2];
        double arm[3] = {soles[p][0] - ankle[0], 0.0, soles[p][2] - ankle[2]}, turned[3];
        rotate_y(turned, cos(fs[2]), sin(fs[2]), arm);
        double shown[2] = {ankle[0] + fs[0] + turned[0], ankle[2] + fs[1] + turned[2]};
        a->locked[p] = true;
        for (int k = 0; k < 2; k++) {
            a->lock_xz[p][k] = a->root[2 * k] + shown[k];
            a->lock_offset[p][k] = shown[k] - soles[p][2 * k] + shift * a->approach_dir[k];
            a->said_root[p][k] = a->root[2 * k];
        }
    }
    a->placed = true;
    memcpy(a->soles_prev, soles, sizeof(a->soles_prev));
    memcpy(a->pose_soles_prev, pose_soles, sizeof(a->pose_soles_prev));
    if (a->predicting) /* the legs bend for the pose alone: a copy run ahead needs the root */
        return;

    double want[2][3]; /* each ankle's place, world */
    double drop = 0.0; /* m: the hips are lowered so that every foot on the floor is reached */
    for (int f = 0; f < 2; f++) {
        int hip = f == 0 ? PRIM_JOINT_L_HIP : PRIM_JOINT_R_HIP;
        const double *ankle = &pos[(hip + 2) * 3], *fs = a->foot_shift[f];
        /* On the floor as much as the foot holds the body; never under it; clear of it
         * when it swings. */
        double height = a->root[1] + soles[lower[f]][1], lift = -w[f] * height;
        double clear = (1.0 - hold[f]) * SWING_CLEARANCE_M;
        if (height + lift < clear)
            lift = clear - height;
        want[f][0] = a->root[0] + ankle[0] + fs[0];
        want[f][1] = a->root[1] + ankle[1] + lift;
        want[f][2] = a->root[2] + ankle[2] + fs[1];
        if (hold[f] > 0.0) {
            const double *top = &pos[hip * 3];
            double leg = LEG_REACH * (prim__norm3(a->model->offsets[hip + 1]) +
                                      prim__norm3(a->model->offsets[hip + 2]));
            double dx = want[f][0] - (a->root[0] + top[0]), dz = want[f][2] - (a->root[2] + top[2]);
            double below = a->root[1] + top[1] - want[f][1], reach = leg * leg - dx * dx - dz * dz;
            if (reach > 0.0 && below > sqrt(reach))
                drop = fmax(drop, below - sqrt(reach));
        }
    }
    a->root[1] -= fmin(drop, DROP_MAX_M);
    for (int f = 0; f < 2; f++) {
        int hip = f == 0 ? PRIM_JOINT_L_HIP : PRIM_JOINT_R_HIP;
        const double *ankle = &pos[(hip + 2) * 3];
        const double *fs = a->foot_shift[f];
        double target[3];
        for (int k = 0; k < 3; k++)
            target[k] = want[f][k] - a->root[k];
        if (fabs(target[0] - ankle[0]) + fabs(target[1] - ankle[1]) + fabs(target[2] - ankle[2]) +
                fabs(fs[2]) + fabs(pitch[f]) <
            1e-6)
            continue;
        if (fs[2] != 0.0) {
            double turn[4], q[4];
            prim__quat_from_axis_angle(turn, (const double[3]){0.0, 1.0, 0.0}, fs[2]);
            prim__quat_mul(q, turn, &wr[(hip + 2) * 4]);
            memcpy(&wr[(hip + 2) * 4], q, sizeof(q));
        }
        prim__limb_ik(rot, wr, pos, hip, ankle, target, true);
    }
}

void
prim_agent_contacts(const struct prim_agent *agent, bool contacts[4])
{
    /* Held points are those on the floor: each keeps the place it was put down at. */
    for (int p = 0; p < 4; p++)
        contacts[p] = agent->locked[p];
}
