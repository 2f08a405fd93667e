/* SPDX-License-Identifier: MIT */
/*
 * export-expected - the truth the interoperability checks compare independent BVH readers
 * against. For one take it writes
 *   OUT.bvh   the take retargeted to the 17 contract joints (prim_clip_save_bvh), and
 *   OUT.json  per frame the world positions, in metres and glTF axes, of the SOURCE joints
 *             the retargeting map picked for the 17 contract joints (what the clip should
 *             reproduce), plus the clip's own forward kinematics, the frame count and rate.
 *
 *   export-expected [--asf SKELETON.asf] TAKE OUT.bvh OUT.json
 *
 * The JSON object (all lengths in metres, glTF axes: +Y up, +Z forward):
 *   take, asf (or null), bvh     the files involved
 *   frames, fps                  the take's, which the BVH must keep
 *   joints, parents              the 17 contract names and parent indices (-1 for hips)
 *   source[frame][joint] [x,y,z] the source take's joints (prim__retarget_source_positions)
 *   clip[frame][joint] [x,y,z]   prim's forward kinematics of the clip it wrote
 *   fit_error_m[joint]           prim_clip_fit_error: clip vs source, relative to the hips
 *
 * Exit codes: 0 success, 1 a failure of the machine (memory, writing), 2 bad input or usage.
 */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "prim.h"
#include "retarget.h"
#include "take.h"

#define EXIT_INPUT 2

static int
usage(void)
{
    fputs("usage: export-expected [--asf SKELETON.asf] TAKE OUT.bvh OUT.json\n", stderr);
    return EXIT_INPUT;
}

static int
report(const char *what, int status, const struct prim_error *err)
{
    const char *text = err->text[0] ? err->text : prim_strerror(status);
    if (err->path[0] && err->line > 0)
        fprintf(stderr, "export-expected: %s: %s:%ld: %s\n", what, err->path, err->line, text);
    else if (err->path[0])
        fprintf(stderr, "export-expected: %s: %s: %s\n", what, err->path, text);
    else
        fprintf(stderr, "export-expected: %s: %s\n", what, text);
    return status == PRIM_ENOMEM ? 1 : EXIT_INPUT;
}

static json_t *
positions_json(double pos[PRIM_JOINT_COUNT][3])
{
    json_t *frame = json_array();
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        json_array_append_new(frame, json_pack("[f, f, f]", pos[j][0], pos[j][1], pos[j][2]));
    return frame;
}

/* Builds the JSON document; NULL when memory runs out. */
static json_t *
expected_json(const struct prim_take *take, const struct prim_clip *clip,
              const struct prim__retarget_map *map, double *scratch, const char *take_path,
              const char *asf_path, const char *bvh_path)
{
    size_t nf = prim_take_frame_count(take);
    json_t *joints = json_array(), *parents = json_array(), *fit = json_array();
    json_t *source = json_array(), *fk = json_array();
    double err_m[PRIM_JOINT_COUNT];
    int fit_rc = prim_clip_fit_error(clip, take, err_m);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        json_array_append_new(joints, json_string(prim_joint_name(j)));
        json_array_append_new(parents, json_integer(prim_joint_parent(j)));
        json_array_append_new(fit, fit_rc == 0 ? json_real(err_m[j]) : json_null());
    }
    for (size_t f = 0; f < nf; f++) {
        double want[PRIM_JOINT_COUNT][3], got[PRIM_JOINT_COUNT][3];
        prim__retarget_source_positions(take, map, f, scratch, want);
        if (prim_clip_positions(clip, f, got) != 0)
            memset(got, 0, sizeof(got)); /* not reached: the clip has the take's frames */
        if (json_array_append_new(source, positions_json(want)) != 0 ||
            json_array_append_new(fk, positions_json(got)) != 0)
            break;
    }
    json_t *doc = json_pack("{s:s, s:o, s:s, s:I, s:f, s:o, s:o, s:o, s:o, s:o}", "take", take_path,
                            "asf", asf_path ? json_string(asf_path) : json_null(), "bvh", bvh_path,
                            "frames", (json_int_t)nf, "fps", prim_take_fps(take), "joints", joints,
                            "parents", parents, "source", source, "clip", fk, "fit_error_m", fit);
    if (doc != NULL && (json_array_size(source) != nf || json_array_size(fk) != nf)) {
        json_decref(doc);
        return NULL;
    }
    return doc;
}

int
main(int argc, char **argv)
{
    const char *asf = NULL, *pos[3];
    int npos = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--asf") == 0 && i + 1 < argc)
            asf = argv[++i];
        else if (argv[i][0] == '-' || npos == 3)
            return usage();
        else
            pos[npos++] = argv[i];
    }
    if (npos != 3)
        return usage();
    const char *take_path = pos[0], *bvh_path = pos[1], *json_path = pos[2];

    int code = 0;
    struct prim_error err = {0};
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    double *scratch = NULL;
    json_t *doc = NULL;
    struct prim__retarget_map map;
    int rc = prim_take_load(take_path, asf, &take, &err);
    if (rc != 0) {
        code = report("cannot load the take", rc, &err);
        goto out;
    }
    rc = prim_clip_from_take(take, &clip, &err);
    if (rc == 0)
        rc = prim__retarget_map_build(take, &map, &err);
    if (rc != 0) {
        code = report("cannot retarget", rc, &err);
        goto out;
    }
    rc = prim_clip_save_bvh(clip, bvh_path, &err);
    if (rc != 0) {
        report("cannot write the BVH", rc, &err);
        code = 1;
        goto out;
    }
    scratch = calloc(prim_take_joint_count(take), 7 * sizeof(double));
    if (scratch == NULL ||
        (doc = expected_json(take, clip, &map, scratch, take_path, asf, bvh_path)) == NULL) {
        fprintf(stderr, "export-expected: out of memory\n");
        code = 1;
        goto out;
    }
    if (json_dump_file(doc, json_path,
                       JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9)) != 0) {
        fprintf(stderr, "export-expected: cannot write %s\n", json_path);
        code = 1;
        goto out;
    }
    fprintf(stderr, "export-expected: %s -> %s, %s (%zu frames at %g Hz)\n", take_path, bvh_path,
            json_path, prim_take_frame_count(take), prim_take_fps(take));
out:
    json_decref(doc);
    free(scratch);
    prim_clip_free(clip);
    prim_take_free(take);
    return code;
}
