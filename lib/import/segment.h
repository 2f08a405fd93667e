/* SPDX-License-Identifier: MIT */
/*
 * segment.h - cutting a retargeted take into the paper's actions from its own kinematics.
 *
 * Action types (the paper's section 2.1 and 2.3, plus the start and stop of a walk):
 * a normal step is one gait cycle, heel strike to heel strike of the same foot (one period
 * of the leading oscillator); the adaptive step is the gait cycle in which a reach begins;
 * the reach is the reach while standing, from the end of the walk to the hand's return.
 * Each action keeps what the planner and the LWLR maps need: root travel, duration, turn,
 * and for reaches the hand and the height of its extreme above the floor. Pure, any thread.
 */
#ifndef PRIM_SEGMENT_H
#define PRIM_SEGMENT_H

#include <stddef.h>

#include "action.h"
#include "prim.h"

struct prim__action {
    enum prim__action_type type;
    size_t first, last;    /* clip frames: the action spans [first, last]; the next starts
                            * at last */
    int foot;              /* the foot whose heel strikes bound a gait cycle: 0 left, 1 right;
                            * -1 for a reach */
    int hand;              /* the reaching hand for ADAPT and REACH: 0 left, 1 right; else -1 */
    double length_m;       /* horizontal root travel from first to last, >= 0 (the
                            * straight distance, as a stride is measured) */
    double duration_s;     /* (last - first) / fps, > 0 */
    double turn_rad;       /* heading change from first to last, + = to the left */
    double reach_height_m; /* ADAPT and REACH: height of the hand's extreme above the floor
                            * (the hand is its palm, at most 8 cm out from the wrist joint;
                            * the floor is the track under the feet at that moment) */
    size_t extreme;        /* ADAPT and REACH: the frame of that extreme (an ADAPT's reach
                            * peaks in the REACH after it); 0 otherwise. Added for review and
                            * tests: where the hand was when reach_height_m was measured */
};

struct prim__segmentation {
    size_t n_actions;
    struct prim__action *actions; /* owned; in time order, contiguous where the take is
                                   * cut; gaps where nothing is (standing without a reach,
                                   * a take's partial first and last cycles, cycles left
                                   * out), never overlaps */
    double floor_m;               /* floor height the contacts were measured against: the
                                   * median of the floor track, which follows the feet's
                                   * low points over time (capture floors tilt) */
    double heel_m[2][3];          /* each foot's heel (left, right) in its ankle's frame:
                                   * where the foot meets the floor under the ankle when it
                                   * stands flat, the mean over the frames it does */
    size_t heel_frames[2];        /* those frames; 0: no flat stance seen, heel_m is 0 */
    unsigned char *contact;       /* owned, 2 series of n_frames: each foot (left, right) on
                                   * the floor (its heel or toe planted) frame by frame, as
                                   * the cuts were made from; NULL when n_frames is 0 */
    size_t n_frames;
    char note[256];               /* when n_actions is 0: why the take could not be cut;
                                   * otherwise empty, or what was left out (running cycles,
                                   * stepping in place) */
};

/*
 * Cuts a clip. A take without a usable action (no two heel strikes of one foot and no
 * reach) is not an error: it gets n_actions 0 and a note saying why, so training can skip
 * it and say so. Returns 0, PRIM_EINVAL or PRIM_ENOMEM. clip: borrowed; out: written on
 * success only, its actions owned by the caller (prim__segmentation_fini). The rules and
 * thresholds are described in segment.c.
 */
int prim__segment_clip(const struct prim_clip *clip, struct prim__segmentation *out);

void prim__segmentation_fini(struct prim__segmentation *seg);

#endif /* PRIM_SEGMENT_H */
