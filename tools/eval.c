/* SPDX-License-Identifier: MIT */
/*
 * eval.c - `prim eval --model MODEL.json [--asf SKELETON.asf] FILE...`: JSON on stdout with,
 * for each take, Q of its reconstruction with the model's sources and delays and Q of PCA
 * with as many components (prim_eval). A take that cannot be read gets an "error" entry, and
 * the exit code is the worst of the takes'.
 */
#include <jansson.h>
#include <stdio.h>
#include <string.h>

#include "prim.h"
#include "tool.h"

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

int
prim_tool_eval(int argc, char **argv)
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
            return prim_tool_usage(stderr);
        } else if (first < 0) {
            first = i;
        }
    }
    if (model_path == NULL || first < 0) {
        fprintf(stderr, "prim: eval expects --model MODEL.json and at least one take\n");
        return prim_tool_usage(stderr);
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
