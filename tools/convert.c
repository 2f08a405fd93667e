/* SPDX-License-Identifier: MIT */
/*
 * convert.c - `prim convert [--asf SKELETON.asf] IN OUT.bvh|OUT.glb`: a take retargeted to
 * the 17 contract joints and written as BVH in metres at the take's own rate, or as glTF
 * binary; how well the retargeting fits is said on stderr.
 */
#include <stdio.h>
#include <time.h>

#include "prim.h"
#include "tool.h"

static double
seconds_since(const struct timespec *start)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)(now.tv_sec - start->tv_sec) + 1e-9 * (double)(now.tv_nsec - start->tv_nsec);
}

int
prim_tool_convert(int argc, char **argv)
{
    const char *asf;
    char *files[2];
    if (prim_tool_take_args(argc, argv, &asf, files, 2) != 0)
        return prim_tool_usage(stderr);
    if (prim_tool_check_clip_path("convert", files[1]) != 0)
        return PRIM_TOOL_EXIT_INPUT;
    struct timespec start;
    clock_gettime(CLOCK_MONOTONIC, &start);
    struct prim_error err = {0};
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    int rc = prim_take_load(files[0], asf, &take, &err);
    if (rc != 0)
        return prim_tool_report(rc, &err);
    fprintf(stderr, "prim: read %s: %zu joints, %zu frames at %g Hz, units %s%s\n", files[0],
            prim_take_joint_count(take), prim_take_frame_count(take), prim_take_fps(take),
            prim_take_units(take),
            prim_take_rest_frame_dropped(take) ? " (rest-pose frame 0 dropped)" : "");
    rc = prim_clip_from_take(take, &clip, &err);
    if (rc != 0) {
        prim_take_free(take);
        return prim_tool_report(rc, &err);
    }
    double fit[PRIM_JOINT_COUNT];
    if (prim_clip_fit_error(clip, take, fit) == 0) {
        double legs = 0.0, ends = 0.0;
        const int leg_joints[] = {PRIM_JOINT_L_KNEE, PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_KNEE,
                                  PRIM_JOINT_R_ANKLE};
        const int end_joints[] = {PRIM_JOINT_HEAD, PRIM_JOINT_L_WRIST, PRIM_JOINT_R_WRIST};
        for (size_t i = 0; i < sizeof(leg_joints) / sizeof(leg_joints[0]); i++)
            legs = fit[leg_joints[i]] > legs ? fit[leg_joints[i]] : legs;
        for (size_t i = 0; i < sizeof(end_joints) / sizeof(end_joints[0]); i++)
            ends = fit[end_joints[i]] > ends ? fit[end_joints[i]] : ends;
        fprintf(stderr,
                "prim: retargeted to 17 joints; largest error relative to the hips: "
                "knees and ankles %.1f cm, head and wrists %.1f cm\n",
                100.0 * legs, 100.0 * ends);
    }
    rc = prim_tool_save_clip(clip, files[1], &err);
    int code = 0;
    if (rc != 0) {
        prim_tool_report(rc, &err);
        /* The input was good and writing failed, unless the take is more than a GLB holds. */
        code = rc == PRIM_ERANGE ? PRIM_TOOL_EXIT_INPUT : 1;
    } else
        fprintf(stderr, "prim: wrote %s (%.2f s)\n", files[1], seconds_since(&start));
    prim_clip_free(clip);
    prim_take_free(take);
    return code;
}
