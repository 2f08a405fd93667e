/* SPDX-License-Identifier: MIT */
/*
 * signals.h - the 51 joint-angle signals the learning works on, and back.
 *
 * A pose becomes 17 exponential maps (3 numbers a joint, the paper's representation,
 * section 2.2) of the local quaternions, joint-major: signal 3 j + k is component k of joint
 * j. The hips' rotation is taken relative to a heading frame (a rotation about +Y by the
 * heading angle psi), so that the walking direction is not learned: psi is the root track's
 * business. Pure functions, any thread.
 */
#ifndef PRIM_SIGNALS_H
#define PRIM_SIGNALS_H

#include <stddef.h>

#include "prim.h"

#define PRIM__SIGNALS (PRIM_JOINT_COUNT * 3)

/* The heading (rad, about +Y, 0 = facing +Z, positive turns left towards +X) of a hips
 * rotation: the direction its +Z axis points, projected on the floor. */
double prim__heading(const double hips[4]);

/*
 * Signals of one pose with the hips seen from heading psi_rad. prev, if not NULL, is the
 * previous sample's signals: every exponential map is unwrapped towards it (continuous
 * trajectories across the |v| = pi boundary).
 */
void prim__pose_to_signals(const double rot[PRIM_JOINT_COUNT * 4], double psi_rad,
                           const double *prev, double out[PRIM__SIGNALS]);

/* The inverse: 17 unit quaternions from signals, the hips turned back by psi_rad. */
void prim__signals_to_pose(const double sig[PRIM__SIGNALS], double psi_rad,
                           double rot[PRIM_JOINT_COUNT * 4]);

/* How far the hips turn from clip frame first to last (rad, + to the left), the shorter way
 * round: the heading line prim__clip_sample_signals removes turns by this much. */
double prim__clip_turn(const struct prim_clip *clip, size_t first, size_t last);

/*
 * Time normalization: the signals of clip frames [first, last] resampled at n points,
 * sample k at frame first + (last - first) k / n (so phase 2 pi k / n of one period; the
 * frame `last` itself is the next period's sample 0). Rotations are interpolated by slerp;
 * the heading removed is the line from the heading at `first` to the one at `last`, so a
 * turning step keeps the pelvis' own sway, turned so that its middle points along the
 * root's travel when the action travels (see signals.c). out[i * n + k] for signal i.
 * Returns 0 or PRIM_EINVAL (frames out of range, last <= first, n < 4).
 */
int prim__clip_sample_signals(const struct prim_clip *clip, size_t first, size_t last, size_t n,
                              double *out);

/*
 * The mirror image across the sagittal plane (x -> -x in glTF axes), in place, of n samples
 * laid out x[i * n + k]: left and right joints change places and every exponential map
 * (vx, vy, vz) becomes (vx, -vy, -vz), which is exact for the canonical rest pose (local
 * frames aligned with the world's, left and right bones mirror images). A gait cycle from
 * right heel strike to right heel strike becomes one from left to left.
 */
void prim__signals_mirror(double *x, size_t n);

/* The joint on the other side (itself for the trunk). */
int prim__joint_mirror(int joint);

#endif /* PRIM_SIGNALS_H */
