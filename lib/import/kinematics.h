/* SPDX-License-Identifier: MIT */
/*
 * kinematics.h - forward kinematics over a parent-before-child joint array.
 *
 * A joint's world rotation is its parent's times its local one, G_j = G_p(j) L_j, and its
 * world position P_j = P_p(j) + G_p(j) t_j with t_j its translation from the parent. The
 * root's translation is its world position and its local rotation its world rotation.
 * Pure functions, any thread.
 */
#ifndef PRIM_KINEMATICS_H
#define PRIM_KINEMATICS_H

#include <stddef.h>

#include "take.h"

/*
 * World rotations (n * 4) and positions (n * 3) of n joints from their parents (parents[0]
 * is -1 and parents[j] < j), translations trans (n * 3) and local rotations rot (n * 4).
 * world_pos may be NULL when only rotations are wanted.
 */
void prim__fk(size_t n, const int *parents, const double *trans, const double *rot,
              double *world_rot, double *world_pos);

/*
 * FK of one frame of a take, in source units: world_rot (n_joints * 4), world_pos
 * (n_joints * 3), and, when end_pos is not NULL, the end of every joint's bone
 * (n_joints * 3; a joint without an End Site gets its own position).
 */
void prim__take_fk(const struct prim_take *take, size_t frame, double *world_rot, double *world_pos,
                   double *end_pos);

#endif /* PRIM_KINEMATICS_H */
