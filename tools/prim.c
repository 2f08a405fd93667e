/* SPDX-License-Identifier: MIT */
/*
 * prim - the command-line tool: inspect and convert motion-capture takes (DESIGN.md,
 * "Command-line tool prim"). Human-readable progress goes to stderr, JSON to stdout.
 * Exit codes: 0 success, 1 a failure of the machine (memory, writing output), 2 bad input
 * or bad usage, with a one-line message naming the file, the line and what was expected.
 */
#include <jansson.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "prim.h"
#include "tool.h"


static int
usage(FILE *out)
{
    fputs("usage: prim COMMAND [ARGS]\n"
          "\n"
          "commands:\n"
          "  info [--asf SKELETON.asf] FILE       JSON: source joints, frames, fps, units,\n"
          "                                       retargeting, detected actions\n"
          "  convert [--asf SKELETON.asf] IN OUT.bvh|OUT.glb\n"
          "                                       retarget a take to the 17 contract joints\n"
          "                                       and write it as BVH in metres, or as glTF\n"
          "                                       binary (skin, mesh, animation)\n"
          "  train --data DIR... --out MODEL.json [--report REPORT.json] [--plots DIR]\n"
          "        [--seed N] [--samples N]      learn a model from every take in the folders\n"
          "  eval --model MODEL.json [--asf SKELETON.asf] FILE...\n"
          "                                       JSON: Q of each take with the model and PCA\n"
          "  synth --model MODEL.json --distance D [--target-height H] [--target X,Y,Z]\n"
          "        [--jump T:DX] [--rate HZ] --out OUT.bvh|OUT.glb [--metrics M.json]\n"
          "                                       walk from the origin towards +Z and reach\n"
          "                                       for the target; BVH or glTF, metrics JSON\n"
          "  bench [--agents N] [--seconds S] [--threads T] [--model MODEL.json]\n"
          "                                       JSON: the per-frame cost of N agents, with\n"
          "                                       the fast evaluator and with libsvm\n"
          "  help                                 this text\n",
          out);
    return out == stdout ? 0 : PRIM_TOOL_EXIT_INPUT;
}

static double
seconds_since(const struct timespec *start)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)(now.tv_sec - start->tv_sec) + 1e-9 * (double)(now.tv_nsec - start->tv_nsec);
}

/* The actions a clip is cut into, as prim info lists them. */
static json_t *
actions_summary(const struct prim_clip *clip, json_t *info)
{
    struct prim_action_info *acts = NULL;
    size_t n = 0;
    char note[256] = "";
    json_t *list = json_array();
    if (prim_clip_actions(clip, &acts, &n, note) != 0)
        return list;
    for (size_t i = 0; i < n; i++) {
        const struct prim_action_info *a = &acts[i];
        json_t *one = json_pack("{s:s, s:I, s:I, s:f, s:f, s:f}", "type", a->type, "first",
                                (json_int_t)a->first, "last", (json_int_t)a->last, "length_m",
                                a->length_m, "duration_s", a->duration_s, "turn_rad",
                                a->turn_rad);
        if (a->foot >= 0)
            json_object_set_new(one, "foot", json_string(a->foot ? "right" : "left"));
        if (a->hand >= 0) {
            json_object_set_new(one, "hand", json_string(a->hand ? "right" : "left"));
            json_object_set_new(one, "reach_height_m", json_real(a->reach_height_m));
        }
        json_array_append_new(list, one);
    }
    if (note[0])
        json_object_set_new(info, "actions_note", json_string(note));
    prim_free(acts);
    return list;
}

/* Retargeting's map and fit, and the detected actions, added to info. */
static void
retarget_summary(const struct prim_take *take, json_t *info)
{
    struct prim_error err = {0};
    struct prim_clip *clip = NULL;
    if (prim_clip_from_take(take, &clip, &err) != 0) {
        json_object_set_new(info, "retarget", json_pack("{s:b, s:s}", "ok", 0, "error", err.text));
        return;
    }
    json_t *out = json_pack("{s:b}", "ok", 1);
    json_t *map = json_object();
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        json_object_set_new(map, prim_joint_name(j), json_string(prim_clip_source_name(clip, j)));
    json_object_set_new(out, "source_joints", map);
    double fit[PRIM_JOINT_COUNT];
    if (prim_clip_fit_error(clip, take, fit) == 0) {
        json_t *errs = json_object();
        for (int j = 1; j < PRIM_JOINT_COUNT; j++)
            json_object_set_new(errs, prim_joint_name(j), json_real(fit[j]));
        json_object_set_new(out, "fit_error_m", errs);
    }
    json_object_set_new(info, "retarget", out);
    json_object_set_new(info, "actions", actions_summary(clip, info));
    prim_clip_free(clip);
}

static int
cmd_info(int argc, char **argv)
{
    const char *asf;
    char *file;
    if (prim_tool_take_args(argc, argv, &asf, &file, 1) != 0)
        return usage(stderr);
    struct prim_error err = {0};
    struct prim_take *take = NULL;
    int rc = prim_take_load(file, asf, &take, &err);
    if (rc != 0)
        return prim_tool_report(rc, &err);
    json_t *joints = json_array();
    size_t nj = prim_take_joint_count(take);
    for (size_t j = 0; j < nj; j++) {
        int parent = prim_take_joint_parent(take, j);
        json_array_append_new(
            joints, json_pack("{s:s, s:o}", "name", prim_take_joint_name(take, j), "parent",
                              parent < 0 ? json_null()
                                         : json_string(prim_take_joint_name(take, (size_t)parent))));
    }
    size_t frames = prim_take_frame_count(take);
    json_t *info = json_pack(
        "{s:s, s:s, s:I, s:o, s:I, s:f, s:f, s:s, s:f, s:b}", "file", file, "format",
        prim_take_format(take), "joint_count", (json_int_t)nj, "joints", joints, "frames",
        (json_int_t)frames, "fps", prim_take_fps(take), "duration_s",
        (double)(frames - 1) / prim_take_fps(take), "units", prim_take_units(take), "unit_m",
        prim_take_unit_m(take), "rest_frame_dropped", prim_take_rest_frame_dropped(take));
    retarget_summary(take, info);
    if (asf != NULL)
        json_object_set_new(info, "asf", json_string(asf));
    json_dumpf(info, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9));
    fputc('\n', stdout);
    json_decref(info);
    prim_take_free(take);
    return 0;
}

static int
cmd_convert(int argc, char **argv)
{
    const char *asf;
    char *files[2];
    if (prim_tool_take_args(argc, argv, &asf, files, 2) != 0)
        return usage(stderr);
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

static void
eval_one(json_t *takes, const struct prim_model *model, const char *file, const char *asf,
         int *worst)
{
    struct prim_error err = {0};
    double q, q_pca;
    size_t actions;
    int rc = prim_eval(model, file, asf, &q, &q_pca, &actions, &err);
    if (rc != 0) {
        int code = prim_tool_report(rc, &err);
        *worst = code > *worst ? code : *worst;
        json_array_append_new(takes, json_pack("{s:s, s:s}", "file", file, "error", err.text));
        return;
    }
    fprintf(stderr, "prim: %s: %zu actions, Q %.4f (PCA %.4f)\n", file, actions, q, q_pca);
    json_array_append_new(takes, json_pack("{s:s, s:I, s:f, s:f}", "file", file, "actions",
                                           (json_int_t)actions, "q", q, "q_pca", q_pca));
}

static int
cmd_eval(int argc, char **argv)
{
    const char *model_path = NULL, *asf = NULL;
    int first = -1;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--model") == 0 && i + 1 < argc) {
            model_path = argv[++i];
        } else if (strcmp(argv[i], "--asf") == 0 && i + 1 < argc) {
            asf = argv[++i];
        } else if (argv[i][0] == '-') {
            fprintf(stderr, "prim: unknown option %s\n", argv[i]);
            return usage(stderr);
        } else if (first < 0) {
            first = i;
        }
    }
    if (model_path == NULL || first < 0) {
        fprintf(stderr, "prim: eval expects --model MODEL.json and at least one take\n");
        return usage(stderr);
    }
    struct prim_error err = {0};
    struct prim_model *model = NULL;
    int rc = prim_model_load(model_path, &model, &err);
    if (rc != 0)
        return prim_tool_report(rc, &err);
    json_t *takes = json_array();
    int worst = 0;
    for (int i = first; i < argc; i++) {
        if (strcmp(argv[i], "--model") == 0 || strcmp(argv[i], "--asf") == 0) {
            i++;
            continue;
        }
        eval_one(takes, model, argv[i], asf, &worst);
    }
    json_t *doc = json_pack("{s:s, s:o}", "model", model_path, "takes", takes);
    json_dumpf(doc, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(6));
    fputc('\n', stdout);
    json_decref(doc);
    prim_model_unref(model);
    return worst;
}

int
main(int argc, char **argv)
{
    if (argc < 2)
        return usage(stderr);
    const char *cmd = argv[1];
    if (strcmp(cmd, "info") == 0)
        return cmd_info(argc - 2, argv + 2);
    if (strcmp(cmd, "convert") == 0)
        return cmd_convert(argc - 2, argv + 2);
    if (strcmp(cmd, "train") == 0)
        return prim_tool_train(argc - 2, argv + 2);
    if (strcmp(cmd, "eval") == 0)
        return cmd_eval(argc - 2, argv + 2);
    if (strcmp(cmd, "synth") == 0)
        return prim_tool_synth(argc - 2, argv + 2);
    if (strcmp(cmd, "bench") == 0)
        return prim_tool_bench(argc - 2, argv + 2);
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0)
        return usage(stdout);
    fprintf(stderr, "prim: unknown command \"%s\"\n", cmd);
    return usage(stderr);
}
