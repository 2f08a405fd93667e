/* SPDX-License-Identifier: MIT */
/*
 * take-check.h - a take's joints for the importers' tests (tests/unit/lib/test-acclaim.c and
 * its real-take twin tests/mocap/test-acclaim-takes.c): where they are at a frame, and one
 * looked up by name. A failure ends the test (harness.h).
 */
#ifndef PRIM_TAKE_CHECK_H
#define PRIM_TAKE_CHECK_H

#include <stddef.h>

#include "take.h"

/* World positions and bone ends at one frame, in source units: n_joints * 3 each. */
void prim_test_take_fk(const struct prim_take *take, size_t frame, double *pos, double *end);

/* The index of the joint called name; FAILs naming the take when it has none. */
int prim_test_take_joint(const struct prim_take *take, const char *name);

#endif /* PRIM_TAKE_CHECK_H */
