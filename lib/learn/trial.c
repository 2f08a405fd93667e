/* SPDX-License-Identifier: MIT */
/*
 * trial.c - an action instance in the model's one frame (see trial.h).
 */
#include "trial.h"
#include "signals.h"

bool
prim__trial_mirrored(const struct prim__action *a)
{
    return a->foot == 1 || (a->foot < 0 && a->hand == 0);
}

int
prim__trial_sample(const struct prim_clip *clip, const struct prim__action *a, size_t n,
                   double *out)
{
    int rc = prim__clip_sample_signals(clip, a->first, a->last, n, out);
    if (rc == 0 && prim__trial_mirrored(a))
        prim__signals_mirror(out, n);
    return rc;
}
