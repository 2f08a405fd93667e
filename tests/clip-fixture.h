/* SPDX-License-Identifier: MIT */
/*
 * clip-fixture.h - the writers' synthetic clip (tests/unit/lib/test-bvh.c and test-gltf.c):
 * the contract skeleton in its canonical rest pose, with bone ends at the head, the wrists and
 * the feet, the root moving forward with a bob, and every joint's quaternion four seeded
 * uniform numbers in [-0.5, 0.5) each frame, not normalized (each test makes of them what it
 * checks). A failure ends the test (harness.h).
 */
#ifndef PRIM_CLIP_FIXTURE_H
#define PRIM_CLIP_FIXTURE_H

#include <stddef.h>

#include "clip.h"

struct prim_clip *prim_test_synthetic_clip(size_t n_frames, double fps);

#endif /* PRIM_CLIP_FIXTURE_H */
