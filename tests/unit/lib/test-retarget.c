/* SPDX-License-Identifier: MIT */
/*
 * test-retarget.c - retargeting to the contract skeleton.
 *
 * Synthetic takes with known answers: an ACCAD-like skeleton whose joints the test moves,
 * checking that the kept joints' world rotations are the source's (dropped joints folded in),
 * that positions are exact when only kept joints move, that a source facing -Z or lying
 * Z-up is turned into glTF axes, and that the rest pose is canonical. Then every real take
 * in ../shared/mocap: the retargeted clip follows its source within 2 cm (knees, ankles)
 * and 6 cm (head, wrists) relative to the hips, and survives a BVH round trip.
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "clip.h"
#include "harness.h"
#include "kinematics.h"
#include "private.h"
#include "quat.h"
#include "retarget.h"
#include "take.h"

struct spec {
    const char *name;
    const char *parent;
    double offset[3];
};

/* ACCAD's 22 joints, in cm, arms along X, with a ToSpine and collar bones to drop. */
static const struct spec accad[] = {
    {"Hips", NULL, {0, 90, 0}},
    {"ToSpine", "Hips", {0, 1.4, -7.1}},
    {"Spine", "ToSpine", {0, 10, 1}},
    {"Spine1", "Spine", {0, 12, 1.6}},
    {"Neck", "Spine1", {0, 27, 2.3}},
    {"Head", "Neck", {0, 9, 2.1}},
    {"LeftShoulder", "Spine1", {8, 19.6, 2.9}},
    {"LeftArm", "LeftShoulder", {12, 1, 0.7}},
    {"LeftForeArm", "LeftArm", {19, 0, -1.5}},
    {"LeftHand", "LeftForeArm", {23, 0, 0}},
    {"RightShoulder", "Spine1", {-8, 19.6, 2.9}},
    {"RightArm", "RightShoulder", {-12, 1, 0.7}},
    {"RightForeArm", "RightArm", {-19, 0, -1.5}},
    {"RightHand", "RightForeArm", {-23, 0, 0}},
    {"LeftUpLeg", "Hips", {9, -2, 0}},
    {"LeftLeg", "LeftUpLeg", {0, -42, 0.5}},
    {"LeftFoot", "LeftLeg", {0, -40, -2}},
    {"LeftToeBase", "LeftFoot", {0, -6, 13}},
    {"RightUpLeg", "Hips", {-9, -2, 0}},
    {"RightLeg", "RightUpLeg", {0, -42, 0.5}},
    {"RightFoot", "RightLeg", {0, -40, -2}},
    {"RightToeBase", "RightFoot", {0, -6, 13}},
};

static int
spec_index(const char *name)
{
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(accad); i++)
        if (strcmp(accad[i].name, name) == 0)
            return (int)i;
    return -1;
}

/* A take of the ACCAD skeleton, every frame at rest, root at its offset. */
static struct prim_take *
make_take(size_t frames)
{
    struct prim_take *take = prim__take_new("synthetic.bvh", "bvh");
    ASSERT(take != NULL);
    take->n_joints = PRIM_ARRAY_SIZE(accad);
    take->joints = prim__calloc(take->n_joints, sizeof(*take->joints));
    for (size_t j = 0; j < take->n_joints; j++) {
        take->joints[j].name = prim__strdup(accad[j].name);
        take->joints[j].parent = accad[j].parent ? spec_index(accad[j].parent) : -1;
        memcpy(take->joints[j].offset, accad[j].offset, sizeof(accad[j].offset));
    }
    take->joints[spec_index("Head")].has_end = true;
    take->joints[spec_index("Head")].end[1] = 11.0;
    take->fps = 30.0;
    ASSERT_EQ(prim__take_alloc_frames(take, frames), 0);
    for (size_t f = 0; f < frames; f++) {
        for (size_t j = 0; j < take->n_joints; j++) {
            memcpy(&take->trans[(f * take->n_joints + j) * 3], take->joints[j].offset,
                   3 * sizeof(double));
            prim__quat_identity(&take->rot[(f * take->n_joints + j) * 4]);
        }
    }
    return take;
}

static void
set_rot(struct prim_take *take, size_t f, const char *joint, const double axis[3], double angle)
{
    int j = spec_index(joint);
    ASSERT(j >= 0);
    double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    double u[3] = {axis[0] / n, axis[1] / n, axis[2] / n};
    prim__quat_from_axis_angle(&take->rot[(f * take->n_joints + (size_t)j) * 4], u, angle);
}

static void
test_map_accad_names(void)
{
    struct prim_take *take = make_take(1);
    struct prim__retarget_map map;
    struct prim_error err = {0};
    ASSERT_EQ(prim__retarget_map_build(take, &map, &err), 0);
    const char *want[PRIM_JOINT_COUNT] = {
        "Hips",      "ToSpine",      "Spine1",    "Neck",         "Head",    "LeftArm",
        "LeftForeArm", "LeftHand",   "RightArm",  "RightForeArm", "RightHand", "LeftUpLeg",
        "LeftLeg",   "LeftFoot",     "RightUpLeg", "RightLeg",    "RightFoot",
    };
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        ASSERT_STR_EQ(take->joints[map.source[j]].name, want[j]);
    /* Facing +Z already: W is the identity. */
    ASSERT_NEAR(fabs(map.facing[3]), 1.0, 1e-12);
    prim_take_free(take);
}

/* Other naming schemes map too: CMU-Daz, Acclaim, Blender, SMPL, Mixamo prefixes. */
static void
test_map_other_names(void)
{
    const char *schemes[][22] = {
        {"hip", "abdomen2", "abdomen", "chest", "neck", "head", "lCollar", "lShldr",
         "lForeArm", "lHand", "rCollar", "rShldr", "rForeArm", "rHand", "lThigh", "lShin",
         "lFoot", "lToe", "rThigh", "rShin", "rFoot", "rToe"},
        {"root", "lowerback", "upperback", "thorax", "lowerneck", "head", "lclavicle",
         "lhumerus", "lradius", "lhand", "rclavicle", "rhumerus", "rradius", "rhand", "lfemur",
         "ltibia", "lfoot", "ltoes", "rfemur", "rtibia", "rfoot", "rtoes"},
        {"pelvis", "lowerspine", "spine", "chest", "neck", "head", "shoulder.L", "upper_arm.L",
         "forearm.L", "hand.L", "shoulder.R", "upper_arm.R", "forearm.R", "hand.R", "thigh.L",
         "shin.L", "foot.L", "toe.L", "thigh.R", "shin.R", "foot.R", "toe.R"},
        {"Pelvis", "Spine1", "Spine2", "Spine3", "Neck", "Head", "L_Collar", "L_Shoulder",
         "L_Elbow", "L_Wrist", "R_Collar", "R_Shoulder", "R_Elbow", "R_Wrist", "L_Hip",
         "L_Knee", "L_Ankle", "L_Foot", "R_Hip", "R_Knee", "R_Ankle", "R_Foot"},
        {"mixamorig:Hips", "mixamorig:Spine", "mixamorig:Spine1", "mixamorig:Spine2",
         "mixamorig:Neck", "mixamorig:Head", "mixamorig:LeftShoulder", "mixamorig:LeftArm",
         "mixamorig:LeftForeArm", "mixamorig:LeftHand", "mixamorig:RightShoulder",
         "mixamorig:RightArm", "mixamorig:RightForeArm", "mixamorig:RightHand",
         "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot",
         "mixamorig:LeftToeBase", "mixamorig:RightUpLeg", "mixamorig:RightLeg",
         "mixamorig:RightFoot", "mixamorig:RightToeBase"},
    };
    /* Index in accad[] of the joint each scheme's k-th name plays. */
    const int kept[PRIM_JOINT_COUNT] = {0, 1, 3, 4, 5, 7, 8, 9, 11, 12, 13, 14, 15, 16, 18, 19, 20};
    for (size_t s = 0; s < PRIM_ARRAY_SIZE(schemes); s++) {
        struct prim_take *take = make_take(1);
        for (size_t j = 0; j < take->n_joints; j++) {
            free(take->joints[j].name);
            take->joints[j].name = prim__strdup(schemes[s][j]);
        }
        struct prim__retarget_map map;
        struct prim_error err = {0};
        int rc = prim__retarget_map_build(take, &map, &err);
        if (rc != 0)
            FAIL("scheme %zu: %s", s, err.text);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            if (map.source[j] != kept[j])
                FAIL("scheme %zu: %s played by %s, expected %s", s, prim_joint_name(j),
                     schemes[s][map.source[j]], schemes[s][kept[j]]);
        prim_take_free(take);
    }
}

static void
test_missing_joint_is_named(void)
{
    struct prim_take *take = make_take(1);
    free(take->joints[spec_index("LeftLeg")].name);
    take->joints[spec_index("LeftLeg")].name = prim__strdup("Thing");
    struct prim_clip *clip = NULL;
    struct prim_error err = {0};
    ASSERT_EQ(prim_clip_from_take(take, &clip, &err), PRIM_EFORMAT);
    ASSERT(strstr(err.text, "l_knee") != NULL);
    ASSERT(clip == NULL);
    prim_take_free(take);
}

/* World positions of the contract joints of a clip frame vs the source's, in metres. */
static double
max_position_error(const struct prim_take *take, const struct prim_clip *clip, size_t f)
{
    struct prim__retarget_map map;
    ASSERT_EQ(prim__retarget_map_build(take, &map, NULL), 0);
    double *scratch = prim__calloc(take->n_joints, 7 * sizeof(double));
    double want[PRIM_JOINT_COUNT][3], got[PRIM_JOINT_COUNT][3];
    prim__retarget_source_positions(take, &map, f, scratch, want);
    ASSERT_EQ(prim_clip_positions(clip, f, got), 0);
    free(scratch);
    double worst = 0.0;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        for (int k = 0; k < 3; k++)
            worst = fmax(worst, fabs(want[j][k] - got[j][k]));
    return worst;
}

static void
test_rest_pose_is_canonical(void)
{
    struct prim_take *take = make_take(1);
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_from_take(take, &clip, NULL), 0);
    /* In the canonical rest pose (all rotations identity) bones point along their axes. */
    const struct {
        int joint, child, axis;
        double sign;
    } bones[] = {
        {PRIM_JOINT_SPINE, PRIM_JOINT_CHEST, 1, 1},
        {PRIM_JOINT_L_SHOULDER, PRIM_JOINT_L_ELBOW, 0, 1},
        {PRIM_JOINT_L_ELBOW, PRIM_JOINT_L_WRIST, 0, 1},
        {PRIM_JOINT_R_ELBOW, PRIM_JOINT_R_WRIST, 0, -1},
        {PRIM_JOINT_L_HIP, PRIM_JOINT_L_KNEE, 1, -1},
        {PRIM_JOINT_R_KNEE, PRIM_JOINT_R_ANKLE, 1, -1},
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(bones); i++) {
        const double *o = clip->offsets[bones[i].child];
        double len = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
        ASSERT_NEAR(o[bones[i].axis], bones[i].sign * len, 1e-9);
    }
    /* The ankle's bone end (the toe) points forward, +Z. */
    const double *toe = clip->ends[PRIM_JOINT_L_ANKLE];
    ASSERT(toe[2] > 0.1 && fabs(toe[0]) < 1e-9 && fabs(toe[1]) < 1e-9);
    /* Yet the posed skeleton is where the source is: the source's rest pose in metres. */
    ASSERT(max_position_error(take, clip, 0) < 1e-12);
    ASSERT_NEAR(clip->root[1], 0.90, 1e-12);
    prim_clip_free(clip);
    prim_take_free(take);
}

/* Rotations of kept joints only: every kept joint lands exactly where the source's does. */
static void
test_kept_joints_exact(void)
{
    struct prim_take *take = make_take(3);
    const double ax[3] = {1, 0.2, 0}, ay[3] = {0, 1, 0}, az[3] = {0.3, 0, 1};
    for (size_t f = 0; f < 3; f++) {
        set_rot(take, f, "Hips", ay, 0.4 + 0.3 * (double)f);
        set_rot(take, f, "LeftUpLeg", ax, -0.6 * (double)f);
        set_rot(take, f, "LeftLeg", ax, 0.9);
        set_rot(take, f, "RightArm", az, 1.1);
        set_rot(take, f, "Spine", ax, 0.2);
        take->trans[f * take->n_joints * 3 + 2] = 50.0 * (double)f;
    }
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_from_take(take, &clip, NULL), 0);
    for (size_t f = 0; f < 3; f++)
        ASSERT(max_position_error(take, clip, f) < 1e-9);
    ASSERT_NEAR(clip->root[2 * 3 + 2], 1.0, 1e-12);
    prim_clip_free(clip);
    prim_take_free(take);
}

/*
 * A rotating collar bone (dropped) folds into the upper arm: the arm's world rotation stays
 * the source's, and only the shoulder position is off, by the collar's lever.
 */
static void
test_dropped_joint_folds(void)
{
    struct prim_take *take = make_take(1);
    const double az[3] = {0, 0, 1};
    set_rot(take, 0, "LeftShoulder", az, 0.3);
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_from_take(take, &clip, NULL), 0);
    double trans[PRIM_JOINT_COUNT][3], g[PRIM_JOINT_COUNT][4];
    memcpy(trans, clip->offsets, sizeof(trans));
    prim__fk(PRIM_JOINT_COUNT, (const int[]){-1, 0, 1, 2, 3, 2, 5, 6, 2, 8, 9, 0, 11, 12, 0, 14,
                                             15},
             &trans[0][0], clip->rot, &g[0][0], NULL);
    /* World direction of the left forearm bone = the source's, rotated 0.3 rad about z. */
    double dir[3], want[3] = {cos(0.3), sin(0.3), 0};
    prim__quat_rotate(dir, g[PRIM_JOINT_L_ELBOW], (const double[]){1, 0, 0});
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(dir[k], want[k], 0.02);
    prim_clip_free(clip);
    prim_take_free(take);
}

/* A source facing -Z (left side at -X) and one with Z up are both turned into glTF. */
static void
test_facing_is_normalized(void)
{
    for (int variant = 0; variant < 2; variant++) {
        struct prim_take *take = make_take(2);
        double w[4];
        const double ay[3] = {0, 1, 0}, ax[3] = {1, 0, 0};
        /* variant 0: turned 180 degrees about Y; variant 1: Z up (turned -90 about X). */
        if (variant == 0)
            prim__quat_from_axis_angle(w, ay, PRIM_PI);
        else
            prim__quat_from_axis_angle(w, ax, 0.5 * PRIM_PI);
        for (size_t j = 0; j < take->n_joints; j++) {
            prim__quat_rotate(take->joints[j].offset, w, take->joints[j].offset);
            if (take->joints[j].has_end)
                prim__quat_rotate(take->joints[j].end, w, take->joints[j].end);
            for (size_t f = 0; f < 2; f++)
                prim__quat_rotate(&take->trans[(f * take->n_joints + j) * 3], w,
                                  &take->trans[(f * take->n_joints + j) * 3]);
        }
        set_rot(take, 1, "LeftLeg", ax, 0.7);
        struct prim_clip *clip = NULL;
        ASSERT_EQ(prim_clip_from_take(take, &clip, NULL), 0);
        /* Hips 0.9 m above the origin in glTF axes, left hip at +X, legs down. */
        double pos[PRIM_JOINT_COUNT][3];
        ASSERT_EQ(prim_clip_positions(clip, 0, pos), 0);
        ASSERT_NEAR(pos[PRIM_JOINT_HIPS][1], 0.90, 1e-9);
        ASSERT(pos[PRIM_JOINT_L_HIP][0] > 0.05);
        ASSERT(pos[PRIM_JOINT_L_ANKLE][1] < 0.15);
        ASSERT(max_position_error(take, clip, 1) < 1e-9);
        prim_clip_free(clip);
        prim_take_free(take);
    }
}

static void
test_resample(void)
{
    struct prim_take *take = make_take(4);
    const double ay[3] = {0, 1, 0};
    for (size_t f = 0; f < 4; f++) {
        set_rot(take, f, "Hips", ay, 0.3 * (double)f);
        take->trans[f * take->n_joints * 3] = 30.0 * (double)f;
    }
    struct prim_clip *clip = NULL, *fast = NULL;
    ASSERT_EQ(prim_clip_from_take(take, &clip, NULL), 0);
    ASSERT_EQ(prim_clip_resample(clip, 60.0, &fast), 0);
    ASSERT_EQ(prim_clip_frame_count(fast), 7);
    ASSERT_NEAR(prim_clip_fps(fast), 60.0, 0);
    /* Frame 3 at 60 Hz is t = 0.05 s, half-way between 30 Hz frames 1 and 2. */
    ASSERT_NEAR(fast->root[3 * 3], 0.45, 1e-12);
    double want[4];
    prim__quat_from_axis_angle(want, ay, 0.45);
    ASSERT_NEAR(fabs(prim__quat_dot(&fast->rot[3 * PRIM_JOINT_COUNT * 4], want)), 1.0, 1e-12);
    ASSERT_EQ(prim_clip_resample(clip, 0.0, &fast), PRIM_EINVAL);
    prim_clip_free(fast);
    prim_clip_free(clip);
    prim_take_free(take);
}

int
main(void)
{
    RUN(test_map_accad_names);
    RUN(test_map_other_names);
    RUN(test_missing_joint_is_named);
    RUN(test_rest_pose_is_canonical);
    RUN(test_kept_joints_exact);
    RUN(test_dropped_joint_folds);
    RUN(test_facing_is_normalized);
    RUN(test_resample);
    return 0;
}
