/* SPDX-License-Identifier: MIT */
/*
 * test-clip.c - a clip made from poses (prim_clip_new, prim_clip_set_pose) and read back
 * (prim_clip_pose, prim_clip_positions, prim_clip_point), against forward kinematics done by
 * hand on a skeleton whose every bone is 0.1 m along +Y from its parent.
 */
#include "harness.h"
#include "prim.h"

static double offsets[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3];

static void
skeleton(void)
{
    for (int j = 1; j < PRIM_JOINT_COUNT; j++)
        offsets[j][1] = 0.1;
    ends[PRIM_JOINT_L_ANKLE][2] = 0.2; /* a toe 0.2 m ahead of the ankle */
}

/* How many bones lie between a joint and the hips. */
static int
depth(int j)
{
    int d = 0;
    for (; j > 0; j = prim_joint_parent(j))
        d++;
    return d;
}

static void
test_rest_pose_at_origin(void)
{
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_new(3, 60.0, &offsets[0][0], &ends[0][0], &clip), 0);
    ASSERT_EQ(prim_clip_frame_count(clip), 3);
    ASSERT_NEAR(prim_clip_fps(clip), 60.0, 0.0);
    double pos[PRIM_JOINT_COUNT][3];
    ASSERT_EQ(prim_clip_positions(clip, 2, pos), 0);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        ASSERT_NEAR(pos[j][0], 0.0, 1e-15);
        ASSERT_NEAR(pos[j][1], 0.1 * depth(j), 1e-15);
        ASSERT_NEAR(pos[j][2], 0.0, 1e-15);
    }
    prim_clip_free(clip);
}

static void
test_pose_round_trip_and_points(void)
{
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_new(2, 30.0, &offsets[0][0], &ends[0][0], &clip), 0);
    /* Frame 1: the hips at (1, 0.9, 2), turned a quarter to the left (+Z to +X). */
    double root[3] = {1.0, 0.9, 2.0}, rot[PRIM_JOINT_COUNT][4] = {{0}};
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        rot[j][3] = 1.0;
    rot[PRIM_JOINT_HIPS][1] = sqrt(0.5);
    rot[PRIM_JOINT_HIPS][3] = sqrt(0.5);
    ASSERT_EQ(prim_clip_set_pose(clip, 1, root, &rot[0][0]), 0);
    double back_root[3], back_rot[PRIM_JOINT_COUNT][4];
    ASSERT_EQ(prim_clip_pose(clip, 1, back_root, back_rot), 0);
    ASSERT(memcmp(back_root, root, sizeof(root)) == 0);
    ASSERT(memcmp(back_rot, rot, sizeof(rot)) == 0);
    /* The toe: the ankle 0.1 m up the chain from the hips (every bone +Y, the turn about Y
     * leaves them), its end 0.2 m along the turned +Z, that is +X. */
    double pos[PRIM_JOINT_COUNT][3], toe[3];
    ASSERT_EQ(prim_clip_positions(clip, 1, pos), 0);
    ASSERT_EQ(prim_clip_point(clip, 1, PRIM_JOINT_L_ANKLE, ends[PRIM_JOINT_L_ANKLE], toe), 0);
    double ankle_y = 0.9 + 0.1 * depth(PRIM_JOINT_L_ANKLE);
    ASSERT_NEAR(pos[PRIM_JOINT_L_ANKLE][1], ankle_y, 1e-15);
    ASSERT_NEAR(toe[0], 1.2, 1e-15);
    ASSERT_NEAR(toe[1], ankle_y, 1e-15);
    ASSERT_NEAR(toe[2], 2.0, 1e-15);
    prim_clip_free(clip);
}

static void
test_bad_input(void)
{
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_new(0, 60.0, &offsets[0][0], &ends[0][0], &clip), PRIM_EINVAL);
    ASSERT_EQ(prim_clip_new(1, 0.5, &offsets[0][0], &ends[0][0], &clip), PRIM_EINVAL);
    ASSERT_EQ(prim_clip_new(1, 20000.0, &offsets[0][0], &ends[0][0], &clip), PRIM_EINVAL);
    double bad[PRIM_JOINT_COUNT][3];
    memcpy(bad, offsets, sizeof(bad));
    bad[5][1] = (double)NAN;
    ASSERT_EQ(prim_clip_new(1, 60.0, &bad[0][0], &ends[0][0], &clip), PRIM_EINVAL);
    ASSERT(clip == NULL);
    ASSERT_EQ(prim_clip_new(1, 60.0, &offsets[0][0], &ends[0][0], &clip), 0);
    double root[3] = {0.0, 0.0, 0.0}, rot[PRIM_JOINT_COUNT][4] = {{0}};
    ASSERT_EQ(prim_clip_set_pose(clip, 1, root, &rot[0][0]), PRIM_EINVAL);
    rot[3][2] = HUGE_VAL;
    ASSERT_EQ(prim_clip_set_pose(clip, 0, root, &rot[0][0]), PRIM_EINVAL);
    double p[3];
    ASSERT_EQ(prim_clip_point(clip, 0, PRIM_JOINT_COUNT, root, p), PRIM_EINVAL);
    ASSERT_EQ(prim_clip_point(clip, 0, -1, root, p), PRIM_EINVAL);
    ASSERT_EQ(prim_clip_point(clip, 1, 0, root, p), PRIM_EINVAL);
    prim_clip_free(clip);
}

int
main(void)
{
    skeleton();
    RUN(test_rest_pose_at_origin);
    RUN(test_pose_round_trip_and_points);
    RUN(test_bad_input);
    return 0;
}
