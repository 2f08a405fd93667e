/* SPDX-License-Identifier: MIT */
/*
 * info.c - `prim info [--asf SKELETON.asf] FILE`: a take as JSON on stdout: its source
 * joints, frames, rate and units, how retargeting maps and fits it to the 17 contract
 * joints, and the actions it is cut into.
 */
#include <jansson.h>
#include <stdio.h>

#include "prim.h"
#include "tool.h"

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
                                a->length_m, "duration_s", a->duration_s, "turn_rad", a->turn_rad);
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

int
prim_tool_info(int argc, char **argv)
{
    const char *asf;
    char *file;
    if (prim_tool_take_args(argc, argv, &asf, &file, 1) != 0)
        return prim_tool_usage(stderr);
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
            joints,
            json_pack("{s:s, s:o}", "name", prim_take_joint_name(take, j), "parent",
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
