/* SPDX-License-Identifier: MIT */
/*
 * retarget.h - from a take's source skeleton to the 17 contract joints.
 *
 * Which source joint plays which contract joint is found from names (ACCAD, CMU, Acclaim,
 * Mixamo, Blender and SMPL spellings) for the limbs and from the hierarchy for the trunk:
 * hips = lowest common ancestor of the thighs, chest = that of the upper arms, neck = the
 * chest's child towards the head, spine = the hips' child towards the chest. A source that
 * faces another way or has another up axis is turned by a fixed
 * rotation W (a signed axis permutation) into glTF's +Y up, +Z forward.
 */
#ifndef PRIM_RETARGET_H
#define PRIM_RETARGET_H

#include "prim.h"
#include "take.h"

struct prim__retarget_map {
    int source[PRIM_JOINT_COUNT]; /* source joint index for each contract joint */
    double facing[4];             /* W: source world -> glTF world, a quaternion */
    long reference;               /* the frame whose pose stands in for a rest pose that does
                                   * not stand (ACCAD Male1's lies), or -1 for the rest pose */
};

/* Finds the map; PRIM_EFORMAT with the missing contract joint named when there is none. */
int prim__retarget_map_build(const struct prim_take *take, struct prim__retarget_map *map,
                             struct prim_error *err);

/*
 * World positions in metres, in glTF axes, of the source joints the map picked, at one
 * frame: what a retargeted clip should reproduce. scratch holds 7 doubles a source joint.
 */
void prim__retarget_source_positions(const struct prim_take *take,
                                     const struct prim__retarget_map *map, size_t frame,
                                     double *scratch, double pos_m[PRIM_JOINT_COUNT][3]);

#endif /* PRIM_RETARGET_H */
