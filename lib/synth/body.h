/* SPDX-License-Identifier: MIT */
/*
 * body.h - an agent's body from its signals: local rotations from the 51 exponential-map
 * signals (the hips turned to a heading), world rotations and positions relative to the
 * hips by forward kinematics on the model's skeleton, and the sole points and the palm.
 * Joints parent before child; rotations [x, y, z, w]. Pure, any thread.
 */
#ifndef PRIM_BODY_H
#define PRIM_BODY_H

#include "model.h"

/* The hand is its palm, this far along the wrist's bone (or the bone's end if shorter), m. */
#define PRIM__PALM_M 0.08

/*
 * What a pose is computed for: the whole body, or only what sets where the feet come down
 * (the hips and the legs), which is all a copy run ahead (predict_distance) or a gait cycle
 * simulated alone (simulate_travel) needs: the root follows the soles alone. Signals in
 * spans [first, first + n); joints parent before child.
 */
struct prim__body_part {
    size_t n_spans;
    struct {
        size_t first, n;
    } span[2];
    size_t n_joints;
    int joint[PRIM_JOINT_COUNT];
};

extern const struct prim__body_part prim__body_whole; /* every signal and joint */
extern const struct prim__body_part prim__body_legs;  /* the hips and the legs */
extern const struct prim__body_part prim__body_arms;  /* both arms, closed under the mirror */
extern const struct prim__body_part prim__body_all_but_arms; /* the hips, trunk, head and legs */

/* The part's local rotations from its signals, the hips turned to heading psi_rad (as
 * prim__signals_to_pose does for the whole body). */
void prim__body_pose(const struct prim__body_part *part, const double sig[PRIM__SIGNALS],
                     double psi_rad, double rot[PRIM_JOINT_COUNT * 4]);

/* World rotations and positions relative to the hips of the part's joints (hips at the
 * origin), as prim__fk computes them for all. */
void prim__body_fk(const struct prim_model *m, const struct prim__body_part *part,
                   const double rot[PRIM_JOINT_COUNT * 4], double world_rot[PRIM_JOINT_COUNT * 4],
                   double pos[PRIM_JOINT_COUNT * 3]);

/* Sole point p (foot * 2 + 0 heel, 1 toe) relative to the hips. */
void prim__body_sole(const struct prim_model *m, const double world_rot[PRIM_JOINT_COUNT * 4],
                     const double pos[PRIM_JOINT_COUNT * 3], int p, double out[3]);

/* The palm of the hand whose wrist is given (PRIM_JOINT_R_WRIST, PRIM_JOINT_L_WRIST)
 * relative to the hips. */
void prim__body_palm(const struct prim_model *m, const double world_rot[PRIM_JOINT_COUNT * 4],
                     const double pos[PRIM_JOINT_COUNT * 3], int wrist, double out[3]);

/* Foot f's lower sole point of soles (as prim__body_soles gives them): 2 f heel, 2 f + 1 toe. */
static inline int
prim__body_lower_point(double soles[4][3], int f)
{
    return soles[2 * f][1] < soles[2 * f + 1][1] ? 2 * f : 2 * f + 1;
}

/* The four sole points relative to the hips; returns the lowest one's index. */
int prim__body_soles(const struct prim_model *m, const double world_rot[PRIM_JOINT_COUNT * 4],
                     const double pos[PRIM_JOINT_COUNT * 3], double soles[4][3]);

#endif /* PRIM_BODY_H */
