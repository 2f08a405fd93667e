/* SPDX-License-Identifier: MIT */
/*
 * clip.h - a take retargeted to the 17-joint contract skeleton (see prim.h, struct prim_clip).
 *
 * Invariants: n_frames >= 1, fps > 0, every quaternion unit and finite, offsets in metres in
 * the canonical rest pose (every joint's rest world rotation is the identity).
 */
#ifndef PRIM_CLIP_H
#define PRIM_CLIP_H

#include <stddef.h>

#include "prim.h"

struct prim_clip {
    double fps;                              /* Hz, > 0 */
    size_t n_frames;                         /* >= 1 */
    double offsets[PRIM_JOINT_COUNT][3];     /* metres, from the parent; hips' is zero */
    double ends[PRIM_JOINT_COUNT][3];        /* metres: a leaf joint's bone end (head top,
                                              * hand, toe) from the joint; zero elsewhere */
    char source[PRIM_JOINT_COUNT][64];       /* the source joint each contract joint plays */
    double *root;                            /* owned, n_frames * 3: hips position, metres */
    double *rot;                             /* owned, n_frames * 17 * 4: local [x y z w] */
};

/* For a writer: a clip and a file name given, the clip with frames at 1 to 10000 Hz. Returns
 * 0 or PRIM_EINVAL, err saying which. */
int prim__clip_check_frames(const struct prim_clip *clip, const char *path,
                            struct prim_error *err);

/* A clip with room for n_frames frames (contents zero); NULL on allocation failure. */
struct prim_clip *prim__clip_new(size_t n_frames, double fps);

#endif /* PRIM_CLIP_H */
