/* SPDX-License-Identifier: MIT */
/*
 * segment-check.h - what every segmentation must be, whatever the clip: the checks the
 * segmenter's synthetic cases (tests/unit/lib/test-segment.c) and its real takes
 * (tests/mocap/test-segment-takes.c) share. A failed check ends the test (harness.h).
 */
#ifndef PRIM_SEGMENT_CHECK_H
#define PRIM_SEGMENT_CHECK_H

#include <stddef.h>

#include "clip.h"
#include "segment.h"

/*
 * Cuts clip into seg (prim__segment_clip must succeed) and checks the invariants: a note when
 * nothing was cut; actions in order, inside the clip, not overlapping; durations their frames'
 * and positive; gait cycles plausible strides of a foot; reaches and adaptive steps a hand's,
 * at a person's heights, with their extreme in the clip. name says which clip in a failure.
 */
void prim_test_segment_ok(const struct prim_clip *clip, struct prim__segmentation *seg,
                          const char *name);

/* How many of seg's actions are of a type. */
size_t prim_test_count_actions(const struct prim__segmentation *seg, enum prim__action_type type);

#endif /* PRIM_SEGMENT_CHECK_H */
