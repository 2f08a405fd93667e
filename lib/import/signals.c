/* SPDX-License-Identifier: MIT */
/*
 * signals.c - poses to exponential-map signals and back (see signals.h).
 */
#include <math.h>
#include <string.h>

#include "clip.h"
#include "private.h"
#include "quat.h"
#include "signals.h"

static const double up[3] = {0.0, 1.0, 0.0};

/* Root travel (m) above which an action's heading line follows its travel ... */
#define TRAVEL_HEADING_M 0.3
/* ... less as it turns, not at all from this turn (rad) on. */
#define TRAVEL_HEADING_TURN_RAD 0.6

double
prim__heading(const double hips[4])
{
    const double forward[3] = {0.0, 0.0, 1.0};
    double f[3];
    prim__quat_rotate(f, hips, forward);
    return atan2(f[0], f[2]);
}

void
prim__pose_to_signals(const double rot[PRIM_JOINT_COUNT * 4], double psi_rad, const double *prev,
                      double out[PRIM__SIGNALS])
{
    double unturn[4], hips[4];
    prim__quat_from_axis_angle(unturn, up, -psi_rad);
    prim__quat_mul(hips, unturn, &rot[PRIM_JOINT_HIPS * 4]);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        double *v = &out[3 * j];
        prim__quat_to_expmap(v, j == PRIM_JOINT_HIPS ? hips : &rot[j * 4]);
        if (prev != NULL)
            prim__expmap_unwrap(v, &prev[3 * j]);
    }
}

void
prim__signals_to_pose(const double sig[PRIM__SIGNALS], double psi_rad,
                      double rot[PRIM_JOINT_COUNT * 4])
{
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        prim__quat_from_expmap(&rot[j * 4], &sig[3 * j]);
    double turn[4];
    prim__quat_from_axis_angle(turn, up, psi_rad);
    prim__quat_mul(&rot[PRIM_JOINT_HIPS * 4], turn, &rot[PRIM_JOINT_HIPS * 4]);
}

double
prim__clip_turn(const struct prim_clip *clip, size_t first, size_t last)
{
    double psi0 = prim__heading(&clip->rot[first * PRIM_JOINT_COUNT * 4]);
    double psi1 = prim__heading(&clip->rot[last * PRIM_JOINT_COUNT * 4]);
    return remainder(psi1 - psi0, PRIM_TAU); /* the shorter way round */
}

int
prim__clip_sample_signals(const struct prim_clip *clip, size_t first, size_t last, size_t n,
                          double *out)
{
    if (clip == NULL || out == NULL || last <= first || last >= clip->n_frames || n < 4)
        return PRIM_EINVAL;
    double psi0 = prim__heading(&clip->rot[first * PRIM_JOINT_COUNT * 4]);
    double turn = prim__clip_turn(clip, first, last);
    /*
     * A step's heading line runs along its travel: the pelvis of some actors faces up to
     * 30 degrees off the way they walk (ACCAD Male1), and synthesis walks where the
     * heading points. Reaches and steps on the spot keep the pelvis' own heading, and so,
     * more as they turn, do turning steps: their travel's chord is off their mean heading
     * by how the turn is spread over the cycle (a start that turns late heads off the
     * way it first goes), and a line shifted by that would start the cycle's hips off the
     * heading the cycle before left them at.
     */
    const double *r0 = &clip->root[first * 3], *r1 = &clip->root[last * 3];
    double dx = r1[0] - r0[0], dz = r1[2] - r0[2];
    double follow = fmax(0.0, 1.0 - fabs(turn) / TRAVEL_HEADING_TURN_RAD);
    if (hypot(dx, dz) > TRAVEL_HEADING_M)
        psi0 += follow * remainder(atan2(dx, dz) - (psi0 + 0.5 * turn), PRIM_TAU);
    double prev[PRIM__SIGNALS], cur[PRIM__SIGNALS];
    for (size_t k = 0; k < n; k++) {
        double u = (double)k / (double)n;
        double x = (double)first + u * (double)(last - first);
        size_t a = (size_t)floor(x);
        double t = x - (double)a;
        double pose[PRIM_JOINT_COUNT * 4];
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            prim__quat_slerp(&pose[j * 4], &clip->rot[(a * PRIM_JOINT_COUNT + j) * 4],
                             &clip->rot[((a + 1) * PRIM_JOINT_COUNT + j) * 4], t);
        prim__pose_to_signals(pose, psi0 + u * turn, k > 0 ? prev : NULL, cur);
        for (size_t i = 0; i < PRIM__SIGNALS; i++)
            out[i * n + k] = cur[i];
        memcpy(prev, cur, sizeof(cur));
    }
    return 0;
}

int
prim__joint_mirror(int joint)
{
    if (joint >= PRIM_JOINT_L_SHOULDER && joint <= PRIM_JOINT_L_WRIST)
        return joint + (PRIM_JOINT_R_SHOULDER - PRIM_JOINT_L_SHOULDER);
    if (joint >= PRIM_JOINT_R_SHOULDER && joint <= PRIM_JOINT_R_WRIST)
        return joint - (PRIM_JOINT_R_SHOULDER - PRIM_JOINT_L_SHOULDER);
    if (joint >= PRIM_JOINT_L_HIP && joint <= PRIM_JOINT_L_ANKLE)
        return joint + (PRIM_JOINT_R_HIP - PRIM_JOINT_L_HIP);
    if (joint >= PRIM_JOINT_R_HIP && joint <= PRIM_JOINT_R_ANKLE)
        return joint - (PRIM_JOINT_R_HIP - PRIM_JOINT_L_HIP);
    return joint;
}

void
prim__signals_mirror(double *x, size_t n)
{
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int m = prim__joint_mirror(j);
        if (m < j)
            continue;
        for (size_t c = 0; c < 3; c++) {
            double *a = &x[(size_t)(3 * j + (int)c) * n], *b = &x[(size_t)(3 * m + (int)c) * n];
            double sign = c == 0 ? 1.0 : -1.0;
            for (size_t k = 0; k < n; k++) {
                double t = a[k];
                a[k] = sign * b[k];
                b[k] = sign * t;
            }
        }
    }
}
