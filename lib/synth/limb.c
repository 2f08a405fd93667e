/* SPDX-License-Identifier: MIT */
/*
 * limb.c - two-bone inverse kinematics on a limb of the contract skeleton (see limb.h): the
 * arm drawn onto a target, a leg onto its foot's place on the floor. Pure, any thread.
 */
#include <math.h>
#include <string.h>

#include "limb.h"
#include "quat.h"

/*
 * Two-bone IK on a limb (shoulder, elbow, wrist or hip, knee, ankle: `top` and the two
 * joints after it): the middle joint bends in the limb's plane so that top-to-effector
 * spans the distance to want, then the top joint swings the effector onto it. effector is
 * a point carried by the limb's last bone; positions relative to the hips. rot (local) and
 * world_rot are updated; keep_end keeps the last joint's world rotation (a foot stays as
 * it was on the floor).
 */
void
prim__limb_ik(double rot[PRIM_JOINT_COUNT * 4], double world_rot[PRIM_JOINT_COUNT * 4],
              const double pos[PRIM_JOINT_COUNT * 3], int top, const double effector[3],
              const double want[3], bool keep_end)
{
    int mid = top + 1, end = top + 2, parent = prim_joint_parent(top);
    const double *s = &pos[top * 3], *e = &pos[mid * 3];
    double se[3], eh[3], st[3], es[3];
    for (int k = 0; k < 3; k++) {
        se[k] = e[k] - s[k];
        eh[k] = effector[k] - e[k];
        es[k] = s[k] - e[k];
        st[k] = want[k] - s[k];
    }
    double l1 = prim__norm3(se), l2 = prim__norm3(eh), d = prim__norm3(st);
    if (l1 < 1e-6 || l2 < 1e-6 || d < 1e-6)
        return;
    d = fmin(fmax(d, fabs(l1 - l2) + 1e-6), l1 + l2 - 1e-6);
    double cur =
        acos(fmax(-1.0, fmin(1.0, (es[0] * eh[0] + es[1] * eh[1] + es[2] * eh[2]) / (l1 * l2))));
    double goal = acos(fmax(-1.0, fmin(1.0, (l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2))));
    double axis[3], bend[4], q[4], inv[4], end_world[4];
    memcpy(end_world, &world_rot[end * 4], sizeof(end_world));
    prim__cross3(axis, es, eh);
    double na = prim__norm3(axis);
    if (na < 1e-9) { /* a straight limb bends about its parent's left-right axis */
        prim__quat_rotate(axis, &world_rot[parent * 4], (const double[3]){1, 0, 0});
        na = 1.0;
    }
    for (int k = 0; k < 3; k++)
        axis[k] /= na;
    prim__quat_from_axis_angle(bend, axis, goal - cur);
    double new_eh[3], new_end[3];
    prim__quat_rotate(new_eh, bend, eh);
    for (int k = 0; k < 3; k++)
        new_end[k] = e[k] + new_eh[k] - s[k];
    double *gm = &world_rot[mid * 4], *gt = &world_rot[top * 4];
    prim__quat_mul(q, bend, gm);
    memcpy(gm, q, sizeof(q));
    /* Swing: the top joint turns the whole limb. */
    double swing[4];
    prim__quat_from_to(swing, new_end, st);
    prim__quat_mul(q, swing, gt);
    memcpy(gt, q, sizeof(q));
    prim__quat_mul(q, swing, gm);
    memcpy(gm, q, sizeof(q));
    /* Back to local rotations: top under its parent, middle under top. */
    prim__quat_conj(inv, &world_rot[parent * 4]);
    prim__quat_mul(&rot[top * 4], inv, gt);
    prim__quat_conj(inv, gt);
    prim__quat_mul(&rot[mid * 4], inv, gm);
    prim__quat_normalize(&rot[top * 4]);
    prim__quat_normalize(&rot[mid * 4]);
    if (keep_end) {
        prim__quat_conj(inv, gm);
        prim__quat_mul(&rot[end * 4], inv, end_world);
        prim__quat_normalize(&rot[end * 4]);
    } else {
        prim__quat_mul(q, gm, &rot[end * 4]);
        memcpy(&world_rot[end * 4], q, sizeof(q));
    }
}
