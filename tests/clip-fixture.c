/* SPDX-License-Identifier: MIT */
/*
 * clip-fixture.c - the writers' synthetic clip (clip-fixture.h).
 */
#include <math.h>
#include <string.h>

#include "clip-fixture.h"
#include "harness.h"

struct prim_clip *
prim_test_synthetic_clip(size_t n_frames, double fps)
{
    struct prim_clip *clip = prim__clip_new(n_frames, fps);
    ASSERT(clip != NULL);
    static const double offsets[PRIM_JOINT_COUNT][3] = {
        {0, 0, 0},       {0, 0.1, 0},   {0, 0.25, 0},  {0, 0.2, 0},      {0, 0.1, 0},
        {0.18, 0.15, 0}, {0.28, 0, 0},  {0.25, 0, 0},  {-0.18, 0.15, 0}, {-0.28, 0, 0},
        {-0.25, 0, 0},   {0.09, 0, 0},  {0, -0.45, 0}, {0, -0.43, 0},    {-0.09, 0, 0},
        {0, -0.45, 0},   {0, -0.43, 0},
    };
    memcpy(clip->offsets, offsets, sizeof(offsets));
    memset(clip->ends, 0, sizeof(clip->ends));
    clip->ends[PRIM_JOINT_HEAD][1] = 0.2;
    clip->ends[PRIM_JOINT_L_WRIST][0] = 0.18;
    clip->ends[PRIM_JOINT_R_WRIST][0] = -0.18;
    clip->ends[PRIM_JOINT_L_ANKLE][1] = -0.06;
    clip->ends[PRIM_JOINT_L_ANKLE][2] = 0.15;
    clip->ends[PRIM_JOINT_R_ANKLE][1] = -0.06;
    clip->ends[PRIM_JOINT_R_ANKLE][2] = 0.15;
    uint64_t s = 12345;
    for (size_t f = 0; f < n_frames; f++) {
        clip->root[f * 3 + 0] = 0.01 * (double)f;
        clip->root[f * 3 + 1] = 0.95 + 0.02 * sin(0.3 * (double)f);
        clip->root[f * 3 + 2] = -1.5 + 0.013 * (double)f;
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            double *q = &clip->rot[(f * PRIM_JOINT_COUNT + (size_t)j) * 4];
            for (int k = 0; k < 4; k++)
                q[k] = prim_test_uniform(&s) - 0.5;
        }
    }
    return clip;
}
