/* SPDX-License-Identifier: MIT */
/*
 * test-signals.c - poses to signals and back, and the mirror image.
 *
 * On a random left-right symmetric skeleton in random poses: signals give the pose back;
 * the mirrored signals, through forward kinematics, put every joint where the original
 * pose's other-side joint is, reflected across x = 0; mirroring twice is the identity.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "kinematics.h"
#include "private.h"
#include "signals.h"

static void
random_symmetric_skeleton(uint64_t *rng, double offsets[PRIM_JOINT_COUNT][3])
{
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int m = prim__joint_mirror(j);
        if (m < j)
            continue;
        for (int k = 0; k < 3; k++)
            offsets[j][k] = 0.3 * (prim_test_uniform(rng) - 0.5);
        if (m == j)
            offsets[j][0] = 0.0;
        else
            for (int k = 0; k < 3; k++)
                offsets[m][k] = k == 0 ? -offsets[j][k] : offsets[j][k];
    }
    memset(offsets[PRIM_JOINT_HIPS], 0, sizeof(offsets[0]));
}

static void
positions(double offsets[PRIM_JOINT_COUNT][3], const double sig[PRIM__SIGNALS],
          double pos[PRIM_JOINT_COUNT * 3])
{
    int parents[PRIM_JOINT_COUNT];
    double rot[PRIM_JOINT_COUNT * 4], world[PRIM_JOINT_COUNT * 4];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        parents[j] = prim_joint_parent(j);
    prim__signals_to_pose(sig, 0.0, rot);
    prim__fk(PRIM_JOINT_COUNT, parents, &offsets[0][0], rot, world, pos);
}

static void
test_mirror(void)
{
    uint64_t rng = 7;
    double worst = 0.0, worst_twice = 0.0, worst_back = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        double offsets[PRIM_JOINT_COUNT][3], sig[PRIM__SIGNALS], mirrored[PRIM__SIGNALS];
        random_symmetric_skeleton(&rng, offsets);
        for (size_t i = 0; i < PRIM__SIGNALS; i++)
            sig[i] = 2.0 * (prim_test_uniform(&rng) - 0.5);
        memcpy(mirrored, sig, sizeof(sig));
        prim__signals_mirror(mirrored, 1);

        double pos[PRIM_JOINT_COUNT * 3], mpos[PRIM_JOINT_COUNT * 3];
        positions(offsets, sig, pos);
        positions(offsets, mirrored, mpos);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            const double *p = &pos[3 * prim__joint_mirror(j)], *q = &mpos[3 * j];
            worst = fmax(worst, fabs(q[0] + p[0]) + fabs(q[1] - p[1]) + fabs(q[2] - p[2]));
        }

        double rot[PRIM_JOINT_COUNT * 4], again[PRIM__SIGNALS];
        prim__signals_to_pose(sig, 0.0, rot);
        prim__pose_to_signals(rot, 0.0, sig, again);
        prim__signals_mirror(mirrored, 1);
        for (size_t i = 0; i < PRIM__SIGNALS; i++) {
            worst_twice = fmax(worst_twice, fabs(mirrored[i] - sig[i]));
            worst_back = fmax(worst_back, fabs(again[i] - sig[i]));
        }
    }
    ASSERT_NEAR(worst, 0.0, 1e-12);
    ASSERT(worst_twice == 0.0);
    ASSERT_NEAR(worst_back, 0.0, 1e-12);
}

/* Series of n samples mirror sample by sample. */
static void
test_mirror_series(void)
{
    enum { N = 5 };
    double x[PRIM__SIGNALS * N], one[PRIM__SIGNALS];
    for (size_t i = 0; i < PRIM__SIGNALS * N; i++)
        x[i] = (double)i;
    prim__signals_mirror(x, N);
    for (size_t k = 0; k < N; k++) {
        for (size_t i = 0; i < PRIM__SIGNALS; i++)
            one[i] = (double)(i * N + k);
        prim__signals_mirror(one, 1);
        for (size_t i = 0; i < PRIM__SIGNALS; i++)
            ASSERT(x[i * N + k] == one[i]);
    }
    ASSERT(prim__joint_mirror(PRIM_JOINT_L_WRIST) == PRIM_JOINT_R_WRIST);
    ASSERT(prim__joint_mirror(PRIM_JOINT_R_ANKLE) == PRIM_JOINT_L_ANKLE);
    ASSERT(prim__joint_mirror(PRIM_JOINT_HEAD) == PRIM_JOINT_HEAD);
}

int
main(void)
{
    RUN(test_mirror);
    RUN(test_mirror_series);
    return 0;
}
