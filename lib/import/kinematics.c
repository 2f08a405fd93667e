/* SPDX-License-Identifier: MIT */
/*
 * kinematics.c - forward kinematics (see kinematics.h).
 */
#include <string.h>

#include "kinematics.h"
#include "private.h"
#include "quat.h"

void
prim__fk(size_t n, const int *parents, const double *trans, const double *rot, double *world_rot,
         double *world_pos)
{
    assert(world_rot != NULL);
    for (size_t j = 0; j < n; j++) {
        int p = parents[j];
        assert(p < (int)j);
        if (p < 0) {
            memcpy(&world_rot[j * 4], &rot[j * 4], 4 * sizeof(double));
            if (world_pos)
                memcpy(&world_pos[j * 3], &trans[j * 3], 3 * sizeof(double));
            continue;
        }
        prim__quat_mul(&world_rot[j * 4], &world_rot[p * 4], &rot[j * 4]);
        if (world_pos) {
            double d[3];
            prim__quat_rotate(d, &world_rot[p * 4], &trans[j * 3]);
            for (int k = 0; k < 3; k++)
                world_pos[j * 3 + k] = world_pos[p * 3 + k] + d[k];
        }
    }
}

void
prim__take_fk(const struct prim_take *take, size_t frame, double *world_rot, double *world_pos,
              double *end_pos)
{
    size_t n = take->n_joints;
    assert(frame < take->n_frames);
    const double *trans = &take->trans[frame * n * 3];
    const double *rot = &take->rot[frame * n * 4];
    for (size_t j = 0; j < n; j++) {
        const double *q = &rot[j * 4];
        int p = take->joints[j].parent;
        if (p < 0) {
            memcpy(&world_rot[j * 4], q, 4 * sizeof(double));
            memcpy(&world_pos[j * 3], &trans[j * 3], 3 * sizeof(double));
        } else {
            double d[3];
            prim__quat_mul(&world_rot[j * 4], &world_rot[p * 4], q);
            prim__quat_rotate(d, &world_rot[p * 4], &trans[j * 3]);
            for (int k = 0; k < 3; k++)
                world_pos[j * 3 + k] = world_pos[p * 3 + k] + d[k];
        }
        if (end_pos) {
            double e[3] = {0, 0, 0};
            if (take->joints[j].has_end)
                prim__quat_rotate(e, &world_rot[j * 4], take->joints[j].end);
            for (int k = 0; k < 3; k++)
                end_pos[j * 3 + k] = world_pos[j * 3 + k] + e[k];
        }
    }
}
