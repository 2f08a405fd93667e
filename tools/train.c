/* SPDX-License-Identifier: MIT */
/*
 * train.c - `prim train --data DIR... --out MODEL.json [--report R.json] [--plots DIR]
 * [--seed N] [--samples N]`: finds the takes in the folders, says who performed each and
 * under which licence, runs prim_train() with progress on stderr, writes the model, the
 * report and the plots.
 *
 * Takes are every .bvh and .amc file directly in each folder, in byte order of their names,
 * folders in the order given, so the same command gives the same model. An AMC takes the
 * ASF of its actor (HDM_<actor>_... uses HDM_<actor>.asf), or the folder's only ASF.
 */
#include <dirent.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plots.h"
#include "prim.h"
#include "tool.h"

struct take_list {
    struct prim_train_take *takes;
    size_t n, cap;
    char **owned; /* strings to free */
    size_t n_owned;
};

static char *
keep(struct take_list *l, char *s)
{
    char **grown = realloc(l->owned, (l->n_owned + 1) * sizeof(*grown));
    if (s == NULL || grown == NULL) {
        fprintf(stderr, "prim: out of memory\n");
        exit(1);
    }
    l->owned = grown;
    l->owned[l->n_owned++] = s;
    return s;
}

static char *
join(const char *a, const char *b)
{
    size_t n = strlen(a) + strlen(b) + 2;
    char *s = malloc(n);
    if (s != NULL)
        snprintf(s, n, "%s/%s", a, b);
    return s;
}

static const char *
basename_of(const char *path)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/')
        n--;
    const char *end = path + n, *p = end;
    while (p > path && p[-1] != '/')
        p--;
    static char buf[256];
    snprintf(buf, sizeof(buf), "%.*s", (int)(end - p), p);
    return buf;
}

/* The licence of a data folder, from the sources prim knows (../shared/mocap/README.md). */
static const char *
licence_of(const char *folder)
{
    char lower[256];
    size_t i = 0;
    for (; folder[i] && i + 1 < sizeof(lower); i++)
        lower[i] = (char)(folder[i] >= 'A' && folder[i] <= 'Z' ? folder[i] + 32 : folder[i]);
    lower[i] = '\0';
    if (strstr(lower, "accad"))
        return "CC BY 3.0; ACCAD, The Ohio State University";
    if (strstr(lower, "cmu"))
        return "CMU Graphics Lab Motion Capture Database (mocap.cs.cmu.edu): free to use, "
               "not to resell; NSF EIA-0196217";
    if (strstr(lower, "hdm05"))
        return "CC BY-SA 3.0; HDM05, Universitaet Bonn (tech. report CG-2007-2)";
    return "unknown: see the data's own README";
}

/*
 * Who performed a take, from its file name: HDM05 "HDM_bd_..." -> "hdm05-bd", CMU
 * "07_01.bvh" -> "cmu-07", ACCAD "Female1_B03_Walk1.bvh" -> "accad-Female1".
 */
static char *
actor_of(const char *file)
{
    char actor[128];
    if (strncmp(file, "HDM_", 4) == 0) {
        snprintf(actor, sizeof(actor), "hdm05-%.*s", (int)strcspn(file + 4, "_"), file + 4);
    } else if (file[0] >= '0' && file[0] <= '9') {
        snprintf(actor, sizeof(actor), "cmu-%.*s", (int)strcspn(file, "_"), file);
    } else {
        snprintf(actor, sizeof(actor), "accad-%.*s", (int)strcspn(file, "_"), file);
    }
    return strdup(actor);
}

static int
by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The ASF for an AMC in dir: the actor's own, else the folder's only one. */
static char *
asf_for(const char *dir, const char *amc, char **names, size_t n)
{
    const char *only = NULL;
    size_t n_asf = 0;
    for (size_t i = 0; i < n; i++) {
        if (!prim_tool_has_extension(names[i], ".asf"))
            continue;
        n_asf++;
        only = names[i];
        size_t stem = strlen(names[i]) - 4;
        if (strncmp(amc, names[i], stem) == 0 && amc[stem] == '_')
            return join(dir, names[i]);
    }
    return n_asf == 1 ? join(dir, only) : NULL;
}

static int
add_folder(struct take_list *l, const char *dir)
{
    DIR *d = opendir(dir);
    if (d == NULL) {
        fprintf(stderr, "prim: %s: cannot open the data folder\n", dir);
        return PRIM_TOOL_EXIT_INPUT;
    }
    char **names = NULL;
    size_t n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        char **grown = realloc(names, (n + 1) * sizeof(*names));
        if (grown == NULL)
            exit(1);
        names = grown;
        names[n++] = strdup(e->d_name);
    }
    closedir(d);
    if (n > 0)
        qsort(names, n, sizeof(*names), by_name);
    const char *folder = keep(l, strdup(basename_of(dir)));
    size_t before = l->n;
    int rc = 0;
    for (size_t i = 0; i < n && rc == 0; i++) {
        bool bvh = prim_tool_has_extension(names[i], ".bvh"),
             amc = prim_tool_has_extension(names[i], ".amc");
        if (!bvh && !amc)
            continue;
        struct prim_train_take t = {0};
        t.path = keep(l, join(dir, names[i]));
        t.name = keep(l, join(folder, names[i]));
        t.actor = keep(l, actor_of(names[i]));
        t.licence = licence_of(folder);
        if (amc) {
            char *asf = asf_for(dir, names[i], names, n);
            if (asf == NULL) {
                fprintf(stderr, "prim: %s: no ASF skeleton for this AMC in %s\n", t.path, dir);
                rc = PRIM_TOOL_EXIT_INPUT;
                break;
            }
            t.asf = keep(l, asf);
        }
        if (l->n == l->cap) {
            l->cap = l->cap ? 2 * l->cap : 64;
            struct prim_train_take *grown = realloc(l->takes, l->cap * sizeof(*grown));
            if (grown == NULL)
                exit(1);
            l->takes = grown;
        }
        l->takes[l->n++] = t;
    }
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    if (rc == 0 && l->n == before) {
        fprintf(stderr, "prim: %s: no .bvh or .amc takes in this folder\n", dir);
        rc = PRIM_TOOL_EXIT_INPUT;
    }
    return rc;
}

static void
on_progress(void *ctx, const char *stage, const char *detail, size_t done, size_t total)
{
    (void)ctx;
    fprintf(stderr, "prim: train: %s %zu/%zu %s\n", stage, done, total, detail);
}

/*
 * The arguments that decide the model (--data, --seed, --samples), as typed, for the
 * provenance: `prim train ARGUMENTS --out FILE` run from the same folder makes the same
 * file. Where the outputs go is left out, so the model does not depend on it.
 */
/* Appends word to s, after a space unless s is empty, quoted if it holds blanks or quotes. */
static void
append_word(char *s, const char *word)
{
    bool quote = strpbrk(word, " \t\"'") != NULL;
    if (s[0])
        strcat(s, " ");
    if (quote)
        strcat(s, "'");
    strcat(s, word);
    if (quote)
        strcat(s, "'");
}

static char *
model_arguments(int argc, char **argv)
{
    size_t n = 1;
    for (int i = 0; i < argc; i++)
        n += strlen(argv[i]) + 3;
    char *s = malloc(n);
    if (s == NULL)
        exit(1);
    s[0] = '\0';
    for (int i = 0; i + 1 < argc; i++) {
        if (strcmp(argv[i], "--data") == 0 || strcmp(argv[i], "--seed") == 0 ||
            strcmp(argv[i], "--samples") == 0) {
            append_word(s, argv[i]);
            append_word(s, argv[++i]);
        }
    }
    return s;
}

static int
write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f == NULL || fputs(text, f) < 0 || fputc('\n', f) < 0 || fclose(f) != 0) {
        fprintf(stderr, "prim: %s: cannot write\n", path);
        return 1;
    }
    return 0;
}

/*
 * Every fold of the cross-validation allocates and frees some 16 MB of work arrays; glibc's
 * allocator would hand them back to the kernel after each (its trim threshold follows the
 * largest block freed) and fault them in again, zeroed, for the next: a few per cent of
 * training's time, most of it in the kernel. Kept within the process instead, they are
 * reused (the peak stays some tens of MB a thread). Values are untouched: the same model.
 */
static void
keep_freed_memory(void)
{
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

int
prim_tool_train(int argc, char **argv)
{
    struct take_list list = {0};
    const char *out = NULL, *report_path = NULL, *plots = NULL;
    struct prim_train_options opt = PRIM_TRAIN_OPTIONS_INIT;
    int rc = 0;
    for (int i = 0; i < argc && rc == 0; i++) {
        bool more = i + 1 < argc;
        if (strcmp(argv[i], "--data") == 0 && more) {
            rc = add_folder(&list, argv[++i]);
        } else if (strcmp(argv[i], "--out") == 0 && more) {
            out = argv[++i];
        } else if (strcmp(argv[i], "--report") == 0 && more) {
            report_path = argv[++i];
        } else if (strcmp(argv[i], "--plots") == 0 && more) {
            plots = argv[++i];
        } else if (strcmp(argv[i], "--seed") == 0 && more) {
            opt.seed = strtoul(argv[++i], NULL, 10);
        } else if (strcmp(argv[i], "--samples") == 0 && more) {
            opt.samples = strtoul(argv[++i], NULL, 10);
        } else {
            fprintf(stderr, "prim: train: unexpected argument %s\n", argv[i]);
            rc = PRIM_TOOL_EXIT_INPUT;
        }
    }
    if (rc == 0 && (out == NULL || list.n == 0)) {
        fprintf(stderr, "prim: train expects --data DIR (one or more) and --out MODEL.json\n");
        rc = PRIM_TOOL_EXIT_INPUT;
    }
    char *args = NULL, *report = NULL;
    struct prim_model *model = NULL;
    if (rc == 0) {
        keep_freed_memory();
        args = model_arguments(argc, argv);
        opt.takes = list.takes;
        opt.n_takes = list.n;
        opt.arguments = args;
        opt.progress = on_progress;
        fprintf(stderr, "prim: train: %zu takes\n", list.n);
        struct prim_error err = {0};
        int st = prim_train(&opt, &model, &report, &err);
        if (st == 0)
            st = prim_model_save(model, out, &err);
        if (st != 0)
            rc = prim_tool_report(st, &err);
    }
    if (rc == 0 && report_path != NULL)
        rc = write_text(report_path, report);
    if (rc == 0 && plots != NULL)
        rc = prim_tool_plots(report, plots);
    if (rc == 0)
        fprintf(stderr, "prim: train: wrote %s\n", out);
    prim_model_unref(model);
    prim_free(report);
    free(args);
    for (size_t i = 0; i < list.n_owned; i++)
        free(list.owned[i]);
    free(list.owned);
    free(list.takes);
    return rc;
}
