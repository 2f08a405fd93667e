/* SPDX-License-Identifier: MIT */
/*
 * body.c - an agent's body from its signals (see body.h): the exponential maps to local
 * quaternions, forward kinematics over the whole body or the legs alone, and the points where
 * the body meets the world (the heels, the toes, the palm). Pure, any thread; on every frame
 * of every agent.
 */
#include <math.h>
#include <string.h>

#include "body.h"
#include "private.h"
#include "quat.h"

/* GCC's and Clang's vectors: SSE2 on x86-64, NEON on arm64, the same arithmetic per lane. */
typedef double double2 __attribute__((vector_size(16)));

_Static_assert(PRIM_JOINT_R_ANKLE == PRIM_JOINT_COUNT - 1 &&
                   PRIM_JOINT_L_HIP + 5 == PRIM_JOINT_R_ANKLE,
               "the legs are the last six joints");

const struct prim__body_part prim__body_whole = {
    1,
    {{0, PRIM__SIGNALS}},
    PRIM_JOINT_COUNT,
    {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}};
const struct prim__body_part prim__body_legs = {
    2,
    {{3 * PRIM_JOINT_HIPS, 3}, {3 * PRIM_JOINT_L_HIP, PRIM__SIGNALS - 3 * PRIM_JOINT_L_HIP}},
    7,
    {PRIM_JOINT_HIPS, PRIM_JOINT_L_HIP, PRIM_JOINT_L_KNEE, PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_HIP,
     PRIM_JOINT_R_KNEE, PRIM_JOINT_R_ANKLE}};

_Static_assert(PRIM_JOINT_L_SHOULDER + 5 == PRIM_JOINT_R_WRIST, "the arms are six joints in a row");

const struct prim__body_part prim__body_all_but_arms = {
    2,
    {{0, 3 * PRIM_JOINT_L_SHOULDER}, {3 * PRIM_JOINT_L_HIP, PRIM__SIGNALS - 3 * PRIM_JOINT_L_HIP}},
    11,
    {PRIM_JOINT_HIPS, PRIM_JOINT_SPINE, PRIM_JOINT_CHEST, PRIM_JOINT_NECK, PRIM_JOINT_HEAD,
     PRIM_JOINT_L_HIP, PRIM_JOINT_L_KNEE, PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_HIP, PRIM_JOINT_R_KNEE,
     PRIM_JOINT_R_ANKLE}};

const struct prim__body_part prim__body_arms = {1,
                                                {{3 * PRIM_JOINT_L_SHOULDER, 3 * 6}},
                                                6,
                                                {PRIM_JOINT_L_SHOULDER, PRIM_JOINT_L_ELBOW,
                                                 PRIM_JOINT_L_WRIST, PRIM_JOINT_R_SHOULDER,
                                                 PRIM_JOINT_R_ELBOW, PRIM_JOINT_R_WRIST}};

/*
 * prim__quat_from_expmap for a frame's joints: sin(x) / x and cos(x), x = |v| / 2, are even
 * in x, so both are power series in u = x^2, and the quaternion (v sin(x) / |v|, cos(x))
 * needs no square root, division or trigonometry (libm's sincos took a tenth of a frame).
 * Truncated at u^10 they are within 2e-17 of the series up to |v| = pi and within 4.5e-16
 * of libm; beyond pi, libm.
 */
static void
expmap_to_quat(double q[4], const double v[3])
{
    double u = 0.25 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(u <= 0.25 * PRIM_PI * PRIM_PI)) {
        prim__quat_from_expmap(q, v);
        return;
    }
    /* (-1)^k / (2k + 1)! and (-1)^k / (2k)!, k = 10 .. 1: the two series side by side, as
     * the two lanes of one vector */
    static const double2 coef[10] = {
        {1.0 / 51090942171709440000.0, 1.0 / 2432902008176640000.0},
        {-1.0 / 121645100408832000.0, -1.0 / 6402373705728000.0},
        {1.0 / 355687428096000.0, 1.0 / 20922789888000.0},
        {-1.0 / 1307674368000.0, -1.0 / 87178291200.0},
        {1.0 / 6227020800.0, 1.0 / 479001600.0},
        {-1.0 / 39916800.0, -1.0 / 3628800.0},
        {1.0 / 362880.0, 1.0 / 40320.0},
        {-1.0 / 5040.0, -1.0 / 720.0},
        {1.0 / 120.0, 1.0 / 24.0},
        {-1.0 / 6.0, -1.0 / 2.0},
    };
    double2 sc = {0.0, 0.0}, uu = {u, u};
    for (int k = 0; k < 10; k++)
        sc = (sc + coef[k]) * uu;
    double half_sinc = 0.5 * (sc[0] + 1.0); /* sin(x) / |v| */
    q[0] = v[0] * half_sinc;
    q[1] = v[1] * half_sinc;
    q[2] = v[2] * half_sinc;
    q[3] = sc[1] + 1.0;
}

/* The part's local rotations from its signals, the hips turned to heading psi_rad (as
 * prim__signals_to_pose does for the whole body). */
void
prim__body_pose(const struct prim__body_part *part, const double sig[PRIM__SIGNALS], double psi_rad,
                double rot[PRIM_JOINT_COUNT * 4])
{
    for (size_t k = 0; k < part->n_joints; k++) {
        int j = part->joint[k];
        expmap_to_quat(&rot[j * 4], &sig[3 * j]);
    }
    double turn[4];
    prim__quat_from_axis_angle(turn, (const double[3]){0.0, 1.0, 0.0}, psi_rad);
    prim__quat_mul(&rot[PRIM_JOINT_HIPS * 4], turn, &rot[PRIM_JOINT_HIPS * 4]);
}

/* World rotations and positions relative to the hips of the part's joints (hips at the
 * origin), as prim__fk computes them for all. */
void
prim__body_fk(const struct prim_model *m, const struct prim__body_part *part,
              const double rot[PRIM_JOINT_COUNT * 4], double world_rot[PRIM_JOINT_COUNT * 4],
              double pos[PRIM_JOINT_COUNT * 3])
{
    for (size_t k = 0; k < part->n_joints; k++) {
        int j = part->joint[k], p = prim_joint_parent(j);
        if (p < 0) {
            memcpy(&world_rot[j * 4], &rot[j * 4], 4 * sizeof(double));
            memcpy(&pos[j * 3], m->offsets[j], 3 * sizeof(double));
            continue;
        }
        double d[3];
        prim__quat_mul(&world_rot[j * 4], &world_rot[p * 4], &rot[j * 4]);
        prim__quat_rotate(d, &world_rot[p * 4], m->offsets[j]);
        for (int c = 0; c < 3; c++)
            pos[j * 3 + c] = pos[p * 3 + c] + d[c];
    }
}

/* Sole point p (foot * 2 + 0 heel, 1 toe) relative to the hips. */
void
prim__body_sole(const struct prim_model *m, const double world_rot[PRIM_JOINT_COUNT * 4],
                const double pos[PRIM_JOINT_COUNT * 3], int p, double out[3])
{
    int ankle = p / 2 == 0 ? PRIM_JOINT_L_ANKLE : PRIM_JOINT_R_ANKLE;
    const double *v = p % 2 ? m->ends[ankle] : m->heels[p / 2];
    double w[3];
    prim__quat_rotate(w, &world_rot[ankle * 4], v);
    for (int k = 0; k < 3; k++)
        out[k] = pos[ankle * 3 + k] + w[k];
}

/* A palm relative to the hips. */
void
prim__body_palm(const struct prim_model *m, const double world_rot[PRIM_JOINT_COUNT * 4],
                const double pos[PRIM_JOINT_COUNT * 3], int wrist, double out[3])
{
    const double *end = m->ends[wrist];
    double len = sqrt(end[0] * end[0] + end[1] * end[1] + end[2] * end[2]);
    double scale = len > PRIM__PALM_M ? PRIM__PALM_M / len : 1.0, v[3], w[3];
    for (int k = 0; k < 3; k++)
        v[k] = scale * end[k];
    prim__quat_rotate(w, &world_rot[wrist * 4], v);
    for (int k = 0; k < 3; k++)
        out[k] = pos[wrist * 3 + k] + w[k];
}

/* Heights of the sole points; the lowest index. */
int
prim__body_soles(const struct prim_model *m, const double world_rot[PRIM_JOINT_COUNT * 4],
                 const double pos[PRIM_JOINT_COUNT * 3], double soles[4][3])
{
    int low = 0;
    for (int p = 0; p < 4; p++) {
        prim__body_sole(m, world_rot, pos, p, soles[p]);
        if (soles[p][1] < soles[low][1])
            low = p;
    }
    return low;
}
