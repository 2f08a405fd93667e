/* SPDX-License-Identifier: MIT */
/*
 * take-check.c - a take's joints for the importers' tests (take-check.h).
 */
#include <stdlib.h>

#include "harness.h"
#include "kinematics.h"
#include "take-check.h"

void
prim_test_take_fk(const struct prim_take *take, size_t frame, double *pos, double *end)
{
    double *rot = malloc(take->n_joints * 4 * sizeof(double));
    ASSERT(rot != NULL);
    prim__take_fk(take, frame, rot, pos, end);
    free(rot);
}

int
prim_test_take_joint(const struct prim_take *take, const char *name)
{
    int j = prim__take_find_joint(take, name);
    if (j < 0)
        FAIL("%s: no joint \"%s\"", take->path, name);
    return j;
}
