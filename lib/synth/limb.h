/* SPDX-License-Identifier: MIT */
/*
 * limb.h - two-bone inverse kinematics on a limb (shoulder, elbow, wrist or hip, knee,
 * ankle), and the small vector helpers it and its callers share. Positions relative to the
 * hips; rotations [x, y, z, w]. Pure, any thread.
 */
#ifndef PRIM_LIMB_H
#define PRIM_LIMB_H

#include <math.h>
#include <stdbool.h>

#include "prim.h"

static inline double
prim__norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static inline void
prim__cross3(double out[3], const double a[3], const double b[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/*
 * The middle joint after `top` bends in the limb's plane so that top-to-effector spans the
 * distance to want, then `top` swings the effector onto it. effector is a point carried by
 * the limb's last bone. rot (local) and world_rot are updated; keep_end keeps the last
 * joint's world rotation (a foot stays as it was on the floor); pos is not.
 */
void prim__limb_ik(double rot[PRIM_JOINT_COUNT * 4], double world_rot[PRIM_JOINT_COUNT * 4],
                   const double pos[PRIM_JOINT_COUNT * 3], int top, const double effector[3],
                   const double want[3], bool keep_end);

#endif /* PRIM_LIMB_H */
