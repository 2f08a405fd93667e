/* SPDX-License-Identifier: MIT */
/*
 * trial.h - an action instance as the model sees it: its signals time-normalized
 * (signals.h) in the one frame every action is learned and scored in, gait cycles from left
 * heel strike to left heel strike and reaches while standing with the right hand.
 *
 * This is the one mirror rule: training (train.c) takes its trials from here and so does
 * evaluation (quality.c), so a take and its mirror image are the same trials to both, and a
 * right-foot cycle is never scored against the delays learned for the other leg. Pure, any
 * thread.
 */
#ifndef PRIM_TRIAL_H
#define PRIM_TRIAL_H

#include <stdbool.h>
#include <stddef.h>

#include "prim.h"
#include "segment.h"

/*
 * Whether an action is seen mirrored: a gait cycle (any action with a chain foot, the
 * adaptive step included) bounded by right heel strikes, or a reach while standing with the
 * left hand. The chain foot is either, take by take; without one frame a map would average
 * cycles half a period apart.
 */
bool prim__trial_mirrored(const struct prim__action *a);

/*
 * The signals of action a of clip at n samples (prim__clip_sample_signals), mirrored
 * (prim__signals_mirror) where prim__trial_mirrored says: out[i * n + k] for signal i.
 * Returns 0 or PRIM_EINVAL (frames out of range, n < 4).
 */
int prim__trial_sample(const struct prim_clip *clip, const struct prim__action *a, size_t n,
                       double *out);

#endif /* PRIM_TRIAL_H */
