/* SPDX-License-Identifier: MIT */
/*
 * bench-import - how fast prim imports motion capture: loads every take under a folder
 * (default: the test motion capture), retargets each, and prints seconds, frames and MB/s
 * for the parse and for the retargeting, best of --repeat runs (default 5).
 *
 *   build/tests/bench-import [--repeat N] [DIR]
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "harness.h"
#include "prim.h"

struct totals {
    int takes;
    long frames;
    double bytes, load_s, retarget_s;
};

static void
import_one(struct totals *t, const char *path, const char *asf)
{
    struct stat sb;
    struct prim_error err = {0};
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    double t0 = prim_test_seconds();
    if (prim_take_load(path, asf, &take, &err) != 0) {
        fprintf(stderr, "bench-import: %s:%ld: %s\n", err.path, err.line, err.text);
        exit(1);
    }
    double t1 = prim_test_seconds();
    if (prim_clip_from_take(take, &clip, &err) != 0) {
        fprintf(stderr, "bench-import: %s: %s\n", path, err.text);
        exit(1);
    }
    double t2 = prim_test_seconds();
    stat(path, &sb);
    t->takes++;
    t->frames += (long)prim_take_frame_count(take);
    t->bytes += (double)sb.st_size;
    t->load_s += t1 - t0;
    t->retarget_s += t2 - t1;
    prim_clip_free(clip);
    prim_take_free(take);
}

static void
import_tree(struct totals *t, const char *dir_path)
{
    DIR *dir = opendir(dir_path);
    if (dir == NULL)
        return;
    struct dirent *e;
    while ((e = readdir(dir)) != NULL) {
        char path[4096], asf[4096 + 64];
        struct stat sb;
        if (e->d_name[0] == '.')
            continue;
        snprintf(path, sizeof(path), "%s/%s", dir_path, e->d_name);
        if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) {
            import_tree(t, path);
        } else if (prim_test_has_suffix(e->d_name, ".bvh")) {
            import_one(t, path, NULL);
        } else if (prim_test_has_suffix(e->d_name, ".amc")) {
            prim_test_asf_for(asf, sizeof(asf), dir_path, e->d_name);
            import_one(t, path, asf);
        }
    }
    closedir(dir);
}

int
main(int argc, char **argv)
{
    int repeat = 5;
    const char *dir = NULL;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else
            dir = argv[i];
    }
    if (dir == NULL)
        dir = prim_test_mocap_dir();
    if (dir == NULL || repeat < 1) {
        fprintf(stderr, "usage: bench-import [--repeat N] [DIR]  (no motion capture found)\n");
        return 2;
    }
    struct totals best = {0};
    for (int r = 0; r < repeat; r++) {
        struct totals t = {0};
        import_tree(&t, dir);
        if (r == 0 || t.load_s + t.retarget_s < best.load_s + best.retarget_s)
            best = t;
    }
    printf("{\"dir\": \"%s\", \"takes\": %d, \"frames\": %ld, \"megabytes\": %.1f, "
           "\"load_s\": %.3f, \"retarget_s\": %.3f, \"total_s\": %.3f, "
           "\"load_mb_per_s\": %.0f, \"runs\": %d}\n",
           dir, best.takes, best.frames, best.bytes / 1e6, best.load_s, best.retarget_s,
           best.load_s + best.retarget_s, best.bytes / 1e6 / best.load_s, repeat);
    return 0;
}
