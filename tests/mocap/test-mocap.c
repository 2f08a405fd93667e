/* SPDX-License-Identifier: MIT */
/*
 * test-mocap.c - every real take in ../shared/mocap through the whole import path:
 * load, retarget, write BVH, read that BVH back, retarget it again.
 *
 * Holds the retargeting to the contract's accuracy (positions relative to the hips: knees
 * and ankles within 2 cm of the source's over the whole take, head and wrists within 6 cm;
 * root travel within 1 cm) and the written BVH to the clip it came from. Prints the worst
 * figures of each source family, so the note on an issue quotes measured numbers.
 */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "clip.h"
#include "harness.h"
#include "prim.h"
#include "private.h"
#include "quat.h"

#define LEGS_TOL_M 0.02
#define ENDS_TOL_M 0.06
#define ROOT_TOL_M 0.01

struct family_stats {
    const char *name;
    int takes;
    long frames;
    double legs, ends, trunk, root, reread;
    long walking, facing; /* one-second windows of walking; those the hips face along */
};

static const int leg_joints[] = {PRIM_JOINT_L_KNEE, PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_KNEE,
                                 PRIM_JOINT_R_ANKLE};
static const int end_joints[] = {PRIM_JOINT_HEAD, PRIM_JOINT_L_WRIST, PRIM_JOINT_R_WRIST};

static double
worst_of(const double fit[PRIM_JOINT_COUNT], const int *joints, size_t n)
{
    double w = 0.0;
    for (size_t i = 0; i < n; i++)
        w = fmax(w, fit[joints[i]]);
    return w;
}

/* The written BVH, read back, must be the clip again: 17 contract joints, same frames. */
static double
reread_error(const struct prim_clip *clip, const char *bvh_path)
{
    struct prim_take *take = NULL;
    struct prim_clip *again = NULL;
    struct prim_error err = {0};
    if (prim_take_load(bvh_path, NULL, &take, &err) != 0)
        FAIL("%s:%ld: %s", err.path, err.line, err.text);
    ASSERT_EQ(prim_take_joint_count(take), PRIM_JOINT_COUNT);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        ASSERT_STR_EQ(prim_take_joint_name(take, (size_t)j), prim_joint_name(j));
    ASSERT_STR_EQ(prim_take_units(take), "m");
    ASSERT_EQ(prim_take_frame_count(take), prim_clip_frame_count(clip));
    ASSERT_NEAR(prim_take_fps(take), prim_clip_fps(clip), 1e-6);
    if (prim_clip_from_take(take, &again, &err) != 0)
        FAIL("%s: %s", bvh_path, err.text);
    double worst = 0.0;
    for (size_t f = 0; f < prim_clip_frame_count(clip); f++) {
        double a[PRIM_JOINT_COUNT][3], b[PRIM_JOINT_COUNT][3];
        prim_clip_positions(clip, f, a);
        prim_clip_positions(again, f, b);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            for (int k = 0; k < 3; k++)
                worst = fmax(worst, fabs(a[j][k] - b[j][k]));
    }
    prim_clip_free(again);
    prim_take_free(take);
    return worst;
}

static void
check_take(struct family_stats *st, const char *path, const char *asf, const char *out_dir)
{
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    struct prim_error err = {0};
    if (prim_take_load(path, asf, &take, &err) != 0)
        FAIL("%s:%ld: %s", err.path, err.line, err.text);
    if (prim_clip_from_take(take, &clip, &err) != 0)
        FAIL("%s: %s", path, err.text);
    double fit[PRIM_JOINT_COUNT];
    ASSERT_EQ(prim_clip_fit_error(clip, take, fit), 0);
    double legs = worst_of(fit, leg_joints, PRIM_ARRAY_SIZE(leg_joints));
    double ends = worst_of(fit, end_joints, PRIM_ARRAY_SIZE(end_joints));
    double trunk = fmax(fit[PRIM_JOINT_SPINE], fmax(fit[PRIM_JOINT_CHEST], fit[PRIM_JOINT_NECK]));
    if (legs > LEGS_TOL_M || ends > ENDS_TOL_M)
        FAIL("%s: knees/ankles off by %.1f cm (limit %.0f), head/wrists by %.1f cm (limit %.0f)",
             path, 100 * legs, 100 * LEGS_TOL_M, 100 * ends, 100 * ENDS_TOL_M);

    const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    char out[4096];
    snprintf(out, sizeof(out), "%s/%s.bvh", out_dir, base);
    if (prim_clip_save_bvh(clip, out, &err) != 0)
        FAIL("%s: %s", out, err.text);
    double reread = reread_error(clip, out);
    if (!(reread < 1e-4))
        FAIL("%s: the written BVH, read back, is off by %.3g m", path, reread);

    /*
     * Upright in glTF axes (+Y up): on average over the take the hips are well above the
     * ankles and the head higher still, even in the takes that bend down to the floor.
     */
    double head_up = 0.0, hips_up = 0.0;
    for (size_t f = 0; f < prim_clip_frame_count(clip); f++) {
        double p[PRIM_JOINT_COUNT][3];
        prim_clip_positions(clip, f, p);
        double ankles = 0.5 * (p[PRIM_JOINT_L_ANKLE][1] + p[PRIM_JOINT_R_ANKLE][1]);
        head_up += p[PRIM_JOINT_HEAD][1] - ankles;
        hips_up += p[PRIM_JOINT_HIPS][1] - ankles;
    }
    head_up /= (double)prim_clip_frame_count(clip);
    hips_up /= (double)prim_clip_frame_count(clip);
    if (!(hips_up > 0.4 && head_up > hips_up))
        FAIL("%s: not upright: hips %.2f m and head %.2f m above the ankles", path, hips_up,
             head_up);

    /* Root travel: the clip's root is the source hips, so it must be exact to rounding. */
    double root = 0.0;
    for (size_t f = 0; f < prim_clip_frame_count(clip); f++) {
        double r[3], q[PRIM_JOINT_COUNT][4], p[PRIM_JOINT_COUNT][3];
        prim_clip_pose(clip, f, r, q);
        prim_clip_positions(clip, f, p);
        for (int k = 0; k < 3; k++)
            root = fmax(root, fabs(r[k] - p[PRIM_JOINT_HIPS][k]));
    }
    ASSERT(root < ROOT_TOL_M);
    unlink(out);

    /*
     * The hips face the way the body walks: over every second in which the root travels
     * 0.5 m or more, the heading at its middle within 60 degrees of the travel (side steps
     * and turns on the spot are the exceptions; a take whose hips face backwards has none).
     */
    size_t window = (size_t)prim_clip_fps(clip);
    for (size_t f = 0; f + window < prim_clip_frame_count(clip); f += window / 2) {
        double r0[3], r1[3], rm[3], q[PRIM_JOINT_COUNT][4], forward[3];
        prim_clip_pose(clip, f, r0, q);
        prim_clip_pose(clip, f + window, r1, q);
        prim_clip_pose(clip, f + window / 2, rm, q);
        double dx = r1[0] - r0[0], dz = r1[2] - r0[2], d = hypot(dx, dz);
        if (d < 0.5)
            continue;
        prim__quat_rotate(forward, q[PRIM_JOINT_HIPS], (const double[3]){0, 0, 1});
        double h = hypot(forward[0], forward[2]);
        st->walking++;
        st->facing += h > 0 && (forward[0] * dx + forward[2] * dz) / (h * d) > 0.5;
    }

    st->takes++;
    st->frames += (long)prim_clip_frame_count(clip);
    st->legs = fmax(st->legs, legs);
    st->ends = fmax(st->ends, ends);
    st->trunk = fmax(st->trunk, trunk);
    st->root = fmax(st->root, root);
    st->reread = fmax(st->reread, reread);
    prim_clip_free(clip);
    prim_take_free(take);
}

static void
check_folder(const char *mocap, const char *folder, const char *out_dir)
{
    char dir_path[4096];
    snprintf(dir_path, sizeof(dir_path), "%s/%s", mocap, folder);
    DIR *dir = opendir(dir_path);
    if (dir == NULL)
        FAIL("cannot open %s", dir_path);
    struct family_stats st = {.name = folder};
    struct dirent *e;
    while ((e = readdir(dir)) != NULL) {
        char path[4096 + 256], asf[4096 + 256];
        snprintf(path, sizeof(path), "%s/%s", dir_path, e->d_name);
        if (prim_test_has_suffix(e->d_name, ".bvh")) {
            check_take(&st, path, NULL, out_dir);
        } else if (prim_test_has_suffix(e->d_name, ".amc")) {
            prim_test_asf_for(asf, sizeof(asf), dir_path, e->d_name);
            check_take(&st, path, asf, out_dir);
        }
    }
    closedir(dir);
    ASSERT(st.takes > 0);
    printf("%-14s %3d takes %7ld frames: worst error relative to hips: knees/ankles %.2f cm, "
           "head/wrists %.2f cm, spine/chest/neck %.2f cm; root %.1e m; BVH re-read %.1e m; "
           "hips facing the walk in %ld of %ld walking seconds\n",
           st.name, st.takes, st.frames, 100 * st.legs, 100 * st.ends, 100 * st.trunk, st.root,
           st.reread, st.facing, st.walking);
    if (st.facing < st.walking * 9 / 10)
        FAIL("%s: the hips face the walk in only %ld of %ld walking seconds", folder, st.facing,
             st.walking);
}

int
main(void)
{
    const char *mocap = prim_test_mocap_dir_or_skip();
    char out_dir[PRIM_TEST_PATH_MAX];
    prim_test_temp_dir(out_dir, "mocap");
    /* Every folder of takes, whatever it is called: unseen takes are checked as well. */
    char **names = prim_test_list_folders(mocap);
    int folders = 0;
    for (; names[folders] != NULL; folders++)
        check_folder(mocap, names[folders], out_dir);
    prim_test_free_names(names);
    ASSERT(folders > 0);
    rmdir(out_dir);
    return 0;
}
