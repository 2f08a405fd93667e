/* SPDX-License-Identifier: MIT */
/*
 * harness.c - what the tests share beyond harness.h's macros.
 */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <strings.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "harness.h"
#include "prim.h"
#include "private.h"

const char *
prim_test_mocap_dir(void)
{
    static char path[4096];
    struct stat st;
    const char *env = getenv("PRIM_MOCAP");
    if (env != NULL && env[0] != '\0')
        return stat(env, &st) == 0 && S_ISDIR(st.st_mode) ? env : NULL;
    snprintf(path, sizeof(path), "%s/../shared/mocap", PRIM_SOURCE_ROOT);
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode) ? path : NULL;
}

const char *
prim_test_mocap_dir_or_skip(void)
{
    const char *mocap = prim_test_mocap_dir();
    if (mocap == NULL) {
        fprintf(stderr, "skip: no motion capture (set PRIM_MOCAP or put it at ../shared/mocap)\n");
        exit(PRIM_TEST_SKIP);
    }
    return mocap;
}

static uint64_t
splitmix64(uint64_t *s)
{
    uint64_t z = (*s += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

double
prim_test_uniform(uint64_t *state)
{
    return (double)(splitmix64(state) >> 11) * 0x1.0p-53;
}

double
prim_test_normal(uint64_t *state)
{
    double u = 1.0 - prim_test_uniform(state), v = prim_test_uniform(state);
    return sqrt(-2.0 * log(u)) * cos(2.0 * 3.14159265358979323846 * v);
}

double
prim_test_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

bool
prim_test_has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcasecmp(s + n - m, suffix) == 0;
}

static int
by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Whether NAME in dir is a folder. */
static bool
is_folder(const char *dir, const char *name)
{
    char path[PRIM_TEST_PATH_MAX + 256];
    struct stat st;
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

/* The entries of dir but hidden ones, sorted: the files ending in suffix, or (suffix NULL)
 * the folders. */
static char **
list(const char *dir, const char *suffix, enum prim_test_listing as)
{
    DIR *d = opendir(dir);
    if (d == NULL)
        FAIL("cannot open the folder %s: %s", dir, strerror(errno));
    size_t n = 0, cap = 16, m = suffix != NULL ? strlen(suffix) : 0;
    char **names = malloc(cap * sizeof(*names));
    if (names == NULL)
        FAIL("out of memory");
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.' ||
            !(suffix != NULL ? prim_test_has_suffix(e->d_name, suffix) : is_folder(dir, e->d_name)))
            continue;
        if (n + 1 == cap) {
            cap *= 2;
            names = realloc(names, cap * sizeof(*names));
            if (names == NULL)
                FAIL("out of memory");
        }
        size_t len = strlen(e->d_name) - (as == PRIM_TEST_STEMS ? m : 0);
        size_t room = (as == PRIM_TEST_PATHS ? strlen(dir) + 1 : 0) + len + 1;
        char *name = malloc(room);
        if (name == NULL)
            FAIL("out of memory");
        if (as == PRIM_TEST_PATHS)
            snprintf(name, room, "%s/%s", dir, e->d_name);
        else
            snprintf(name, room, "%.*s", (int)len, e->d_name);
        names[n++] = name;
    }
    closedir(d);
    names[n] = NULL;
    qsort(names, n, sizeof(*names), by_name);
    return names;
}

char **
prim_test_list_files(const char *dir, const char *suffix, enum prim_test_listing as)
{
    return list(dir, suffix, as);
}

char **
prim_test_list_folders(const char *dir)
{
    return list(dir, NULL, PRIM_TEST_NAMES);
}

void
prim_test_free_names(char **names)
{
    for (size_t i = 0; names != NULL && names[i] != NULL; i++)
        free(names[i]);
    free(names);
}

size_t
prim_test_each_case(const char *sub, const char *suffix,
                    void (*check)(const char *dir, const char *stem, void *ctx), void *ctx)
{
    char dir[PRIM_TEST_PATH_MAX];
    prim_test_path(dir, sizeof(dir), PRIM_TEST_DATA, sub, "");
    char **stems = prim_test_list_files(dir, suffix, PRIM_TEST_STEMS);
    size_t n = 0;
    for (; stems[n] != NULL; n++)
        check(dir, stems[n], ctx);
    fprintf(stderr, "   %zu cases in %s\n", n, sub);
    prim_test_free_names(stems);
    return n;
}

void
prim_test_path(char *out, size_t size, const char *dir, const char *stem, const char *ext)
{
    int n = snprintf(out, size, "%s/%s%s", dir, stem, ext);
    if (n < 0 || (size_t)n >= size)
        FAIL("path too long: %s/%s%s", dir, stem, ext);
}

char *
prim_test_read_file(const char *path, size_t *len)
{
    char *text = NULL;
    size_t n = 0;
    struct prim_error err = {0};
    int rc = prim__file_read(path, &text, &n, &err);
    if (rc != 0)
        FAIL("cannot read %s: %s (%s)", path, err.text, prim_strerror(rc));
    if (len != NULL)
        *len = n;
    return text;
}

void
prim_test_asf_for(char *out, size_t size, const char *dir, const char *amc)
{
    char actor[64] = "";
    sscanf(amc, "HDM_%63[^_]_", actor);
    snprintf(out, size, "%s/HDM_%s.asf", dir, actor);
}

struct prim_model *
prim_test_shipped_model(void)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/models/default.json", PRIM_SOURCE_ROOT);
    struct prim_model *model = NULL;
    struct prim_error err;
    if (prim_model_load(path, &model, &err) != 0)
        FAIL("%s: %s", path, err.text);
    return model;
}

/* The folders of prim_test_mocap_dir() the trained model learns from, and their licence. */
static const char *const trained_folders[] = {"accad-female1", "accad-male1"};
#define TRAINED_LICENCE "CC BY 3.0; ACCAD, The Ohio State University"

/* Adds the .bvh files of mocap/folder, sorted, as folder/NAME to names (grown as needed);
 * how many (none without that folder). */
static size_t
add_takes(const char *mocap, const char *folder, char ***names, size_t *n, size_t *cap)
{
    if (!is_folder(mocap, folder))
        return 0;
    char dir_path[PRIM_TEST_PATH_MAX];
    prim_test_path(dir_path, sizeof(dir_path), mocap, folder, "");
    char **files = prim_test_list_files(dir_path, ".bvh", PRIM_TEST_NAMES);
    size_t first = *n;
    for (size_t i = 0; files[i] != NULL; i++) {
        if (*n == *cap) {
            *cap = *cap ? 2 * *cap : 64;
            *names = realloc(*names, *cap * sizeof(**names));
            if (*names == NULL)
                FAIL("out of memory");
        }
        size_t len = strlen(folder) + strlen(files[i]) + 2;
        char *name = malloc(len);
        if (name == NULL)
            FAIL("out of memory");
        snprintf(name, len, "%s/%s", folder, files[i]);
        (*names)[(*n)++] = name;
    }
    prim_test_free_names(files);
    return *n - first;
}

struct prim_model *
prim_test_trained_model(size_t samples)
{
    static struct prim_model *trained;
    static size_t trained_samples;
    if (trained != NULL) {
        if (samples != trained_samples)
            FAIL("a model trained at %zu samples is asked for at %zu", trained_samples, samples);
        return prim_model_ref(trained);
    }
    const char *mocap = prim_test_mocap_dir();
    if (mocap == NULL) {
        fprintf(stderr, "no motion capture (set PRIM_MOCAP or put it at ../shared/mocap): "
                        "no model to train\n");
        return NULL;
    }
    char **names = NULL;
    size_t n = 0, cap = 0;
    for (size_t i = 0; i < sizeof(trained_folders) / sizeof(trained_folders[0]); i++)
        if (add_takes(mocap, trained_folders[i], &names, &n, &cap) == 0) {
            fprintf(stderr, "%s/%s: no BVH takes: no model to train\n", mocap, trained_folders[i]);
            for (size_t k = 0; k < n; k++)
                free(names[k]);
            free(names);
            return NULL;
        }
    struct prim_train_take *takes = calloc(n, sizeof(*takes));
    struct {
        char path[PRIM_TEST_PATH_MAX], actor[64];
    } *strings = calloc(n, sizeof(*strings));
    if (takes == NULL || strings == NULL)
        FAIL("out of memory");
    for (size_t i = 0; i < n; i++) {
        /* "accad-female1/Female1_B03_Walk1.bvh" was performed by "accad-Female1" */
        const char *file = strchr(names[i], '/') + 1;
        char *path = strings[i].path, *actor = strings[i].actor;
        snprintf(path, sizeof(strings[i].path), "%s/%s", mocap, names[i]);
        snprintf(actor, sizeof(strings[i].actor), "accad-%.*s", (int)strcspn(file, "_"), file);
        takes[i] = (struct prim_train_take){path, NULL, names[i], actor, TRAINED_LICENCE};
    }
    struct prim_train_options opt = PRIM_TRAIN_OPTIONS_INIT;
    opt.takes = takes;
    opt.n_takes = n;
    opt.samples = samples;
    opt.arguments = "(a test's own model)";
    struct prim_error err = {0};
    double t0 = prim_test_seconds();
    int rc = prim_train(&opt, &trained, NULL, &err);
    if (rc != 0)
        FAIL("training the test model: %s (%s: %s)", prim_strerror(rc), err.path, err.text);
    trained_samples = samples;
    fprintf(stderr, "a model trained on the %zu ACCAD takes (samples %zu) in %.1f s\n", n, samples,
            prim_test_seconds() - t0);
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    free(takes);
    free(strings);
    return prim_model_ref(trained);
}

/* mkdtemp(3) and mkstemp(3) take a name whose last six characters are all 'X' (POSIX) and
 * replace them with the part that makes the name unique. */
#define UNIQUE_PART_LEN 6

/* out: the pattern of a temporary name under $TMPDIR, for mkdtemp and mkstemp. */
static void
temp_pattern(char out[PRIM_TEST_PATH_MAX], const char *name)
{
    const char *dir = getenv("TMPDIR");
    if (dir == NULL || dir[0] == '\0')
        dir = "/tmp";
    int len = snprintf(out, PRIM_TEST_PATH_MAX, "%s/prim-test-%s-", dir, name);
    if (len < 0 || len + UNIQUE_PART_LEN >= PRIM_TEST_PATH_MAX)
        FAIL("temporary path for %s too long under %s", name, dir);
    memset(out + len, 'X', UNIQUE_PART_LEN);
    out[len + UNIQUE_PART_LEN] = '\0';
}

void
prim_test_temp_dir(char out[PRIM_TEST_PATH_MAX], const char *name)
{
    temp_pattern(out, name);
    if (mkdtemp(out) == NULL)
        FAIL("cannot make a temporary folder %s", out);
}

void
prim_test_temp_file(char out[PRIM_TEST_PATH_MAX], const char *name)
{
    temp_pattern(out, name);
    int fd = mkstemp(out);
    if (fd < 0 || close(fd) != 0)
        FAIL("cannot make a temporary file %s", out);
}

static struct {
    char path[PRIM_TEST_PATH_MAX];
    int saved; /* the stream's own descriptor while it is captured, else -1 */
} capture = {.saved = -1};

void
prim_test_capture_begin(FILE *stream)
{
    if (capture.saved >= 0)
        FAIL("a capture is already going on");
    prim_test_temp_file(capture.path, "capture");
    fflush(stream);
    int fd = open(capture.path, O_WRONLY);
    capture.saved = dup(fileno(stream));
    if (fd < 0 || capture.saved < 0 || dup2(fd, fileno(stream)) < 0)
        FAIL("cannot send the stream to %s", capture.path);
    close(fd);
}

const char *
prim_test_capture_end(FILE *stream)
{
    static char text[16384];
    fflush(stream);
    if (capture.saved < 0 || dup2(capture.saved, fileno(stream)) < 0)
        FAIL("no capture to end");
    close(capture.saved);
    capture.saved = -1;
    FILE *f = fopen(capture.path, "r");
    if (f == NULL)
        FAIL("cannot read the capture %s", capture.path);
    size_t n = fread(text, 1, sizeof(text) - 1, f);
    text[n] = '\0';
    fclose(f);
    remove(capture.path);
    return text;
}
