/* SPDX-License-Identifier: MIT */
/*
 * test-acclaim.c - the Acclaim ASF/AMC importer (lib/import/acclaim.c).
 *
 * Data-driven first: every NAME.asf + NAME.amc in tests/data/valid/acclaim loads, and its
 * optional NAME.facts holds (lines "joints N", "frames N", "fps X", "unit_m X", "units W",
 * "rest_frame_dropped 0|1", "names A B ...", "parents -1 0 ...", "pos F JOINT x y z" and
 * "end F JOINT x y z": the world position of a joint or of its bone's end at frame F, in
 * source units, from prim__take_fk). Every NAME.asf + NAME.amc in tests/data/invalid/acclaim
 * fails as its NAME.err says: status name, line, a substring of the message, and the file at
 * fault ("asf" or "amc").
 *
 * Then the real HDM05 takes under prim_test_mocap_dir()/hdm05-cut (skipped with exit 77
 * when absent, after everything else has run): each loads with its actor's ASF, has the
 * README's 31 joints, 120 fps and frame count, and physical figures that only come out right
 * when the rotation conventions are: the right hand's extreme height above the clip's floor,
 * its time, the root's path, head and root heights.
 */
#include <dirent.h>
#include <stdbool.h>
#include <stdint.h>
#include <time.h>

#include "harness.h"
#include "kinematics.h"
#include "private.h"
#include "take.h"

#define MAX_NAMES 256

/* ---- small helpers -------------------------------------------------------------------- */

static char *
read_text(const char *path)
{
    char *text = NULL;
    size_t len = 0;
    struct prim_error err;
    if (prim__file_read(path, &text, &len, &err) != 0)
        FAIL("cannot read %s: %s", path, err.text);
    return text;
}

/* dir/stem.ext into buf, which must hold it. */
static void
path_of(char *buf, size_t size, const char *dir, const char *stem, const char *ext)
{
    int n = snprintf(buf, size, "%s/%s%s", dir, stem, ext);
    if (n < 0 || (size_t)n >= size)
        FAIL("path too long: %s/%s%s", dir, stem, ext);
}

static int
cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The names in dir ending in suffix, without it, sorted; returns how many. */
static size_t
list_stems(const char *dir, const char *suffix, char **names, size_t max)
{
    DIR *d = opendir(dir);
    if (d == NULL)
        FAIL("cannot open directory %s", dir);
    size_t n = 0, m = strlen(suffix);
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (len <= m || strcmp(e->d_name + len - m, suffix) != 0)
            continue;
        ASSERT(n < max);
        names[n] = malloc(len - m + 1);
        ASSERT(names[n] != NULL);
        memcpy(names[n], e->d_name, len - m);
        names[n][len - m] = '\0';
        n++;
    }
    closedir(d);
    qsort(names, n, sizeof(*names), cmp_str);
    return n;
}

static void
free_names(char **names, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(names[i]);
}

static bool
ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

static int
status_of(const char *name)
{
    static const struct {
        const char *name;
        int status;
    } table[] = {
        {"ENOMEM", PRIM_ENOMEM},     {"EINVAL", PRIM_EINVAL},     {"EIO", PRIM_EIO},
        {"EFORMAT", PRIM_EFORMAT},   {"ENUMERIC", PRIM_ENUMERIC}, {"ERANGE", PRIM_ERANGE},
        {"EVERSION", PRIM_EVERSION},
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(table); i++)
        if (strcmp(table[i].name, name) == 0)
            return table[i].status;
    FAIL("unknown status name \"%s\"", name);
}

static struct prim_take *
load_pair(const char *dir, const char *stem)
{
    char asf[4096], amc[4096];
    path_of(asf, sizeof(asf), dir, stem, ".asf");
    path_of(amc, sizeof(amc), dir, stem, ".amc");
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__acclaim_load(asf, amc, &take, &err);
    if (rc != 0)
        FAIL("%s: %s (%s:%ld: %s)", stem, prim_strerror(rc), err.path, err.line, err.text);
    return take;
}

/* World positions and bone ends at one frame, in source units: n_joints * 3 each. */
static void
fk(const struct prim_take *take, size_t frame, double *pos, double *end)
{
    double *rot = malloc(take->n_joints * 4 * sizeof(double));
    ASSERT(rot != NULL);
    prim__take_fk(take, frame, rot, pos, end);
    free(rot);
}

static int
joint_or_fail(const struct prim_take *take, const char *name)
{
    int j = prim__take_find_joint(take, name);
    if (j < 0)
        FAIL("%s: no joint \"%s\"", take->path, name);
    return j;
}

/* ---- valid data ----------------------------------------------------------------------- */

static void
check_facts(const struct prim_take *take, const char *path)
{
    char *text = read_text(path);
    char *save = NULL;
    size_t nj = take->n_joints;
    double *pos = malloc(nj * 3 * sizeof(double)), *end = malloc(nj * 3 * sizeof(double));
    ASSERT(pos != NULL && end != NULL);
    for (char *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        char key[32], name[64];
        double v[3];
        long f;
        int used = 0;
        if (sscanf(line, "%31s%n", key, &used) != 1)
            continue;
        const char *rest = line + used;
        if (strcmp(key, "joints") == 0) {
            ASSERT_EQ(take->n_joints, atol(rest));
        } else if (strcmp(key, "frames") == 0) {
            ASSERT_EQ(take->n_frames, atol(rest));
        } else if (strcmp(key, "fps") == 0) {
            ASSERT_NEAR(take->fps, atof(rest), 1e-9);
        } else if (strcmp(key, "unit_m") == 0) {
            ASSERT_NEAR(take->unit_m, atof(rest), 1e-9);
        } else if (strcmp(key, "units") == 0) {
            ASSERT(sscanf(rest, "%63s", name) == 1);
            ASSERT_STR_EQ(take->units, name);
        } else if (strcmp(key, "rest_frame_dropped") == 0) {
            ASSERT_EQ(take->rest_frame_dropped, atoi(rest));
        } else if (strcmp(key, "names") == 0 || strcmp(key, "parents") == 0) {
            size_t j = 0;
            int n = 0;
            while (sscanf(rest, "%63s%n", name, &n) == 1) {
                ASSERT(j < nj);
                if (key[0] == 'n')
                    ASSERT_STR_EQ(take->joints[j].name, name);
                else
                    ASSERT_EQ(take->joints[j].parent, atoi(name));
                j++;
                rest += n;
            }
            ASSERT_EQ(j, nj);
        } else if (strcmp(key, "pos") == 0 || strcmp(key, "end") == 0) {
            ASSERT(sscanf(rest, "%ld %63s %lf %lf %lf", &f, name, &v[0], &v[1], &v[2]) == 5);
            ASSERT(f >= 0 && (size_t)f < take->n_frames);
            fk(take, (size_t)f, pos, end);
            int j = joint_or_fail(take, name);
            const double *got = key[0] == 'p' ? &pos[j * 3] : &end[j * 3];
            fprintf(stderr, "   %s %ld %s: %.9g %.9g %.9g\n", key, f, name, got[0], got[1], got[2]);
            for (int k = 0; k < 3; k++)
                ASSERT_NEAR(got[k], v[k], 1e-6);
        } else {
            FAIL("%s: unknown fact \"%s\"", path, key);
        }
    }
    free(pos);
    free(end);
    free(text);
}

static void
test_valid_data(void)
{
    char dir[4096];
    snprintf(dir, sizeof(dir), "%s/valid/acclaim", PRIM_TEST_DATA);
    char *stems[MAX_NAMES];
    size_t n = list_stems(dir, ".asf", stems, MAX_NAMES);
    ASSERT(n >= 5);
    for (size_t i = 0; i < n; i++) {
        fprintf(stderr, "  valid %s\n", stems[i]);
        struct prim_take *take = load_pair(dir, stems[i]);
        ASSERT_STR_EQ(take->format, "amc");
        ASSERT_STR_EQ(take->joints[0].name, "root");
        ASSERT(ends_with(take->path, ".amc"));
        char facts[4096];
        path_of(facts, sizeof(facts), dir, stems[i], ".facts");
        FILE *f = fopen(facts, "r");
        if (f != NULL) {
            fclose(f);
            check_facts(take, facts);
        }
        prim_take_free(take);
    }
    fprintf(stderr, "  %zu valid cases\n", n);
    free_names(stems, n);
}

/* ---- invalid data --------------------------------------------------------------------- */

static void
test_invalid_data(void)
{
    char dir[4096];
    snprintf(dir, sizeof(dir), "%s/invalid/acclaim", PRIM_TEST_DATA);
    char *stems[MAX_NAMES];
    size_t n = list_stems(dir, ".err", stems, MAX_NAMES);
    ASSERT(n >= 20);
    for (size_t i = 0; i < n; i++) {
        char path[4096], asf[4096], amc[4096];
        path_of(path, sizeof(path), dir, stems[i], ".err");
        path_of(asf, sizeof(asf), dir, stems[i], ".asf");
        path_of(amc, sizeof(amc), dir, stems[i], ".amc");
        char *text = read_text(path);
        char *save = NULL;
        const char *status = strtok_r(text, "\n", &save);
        const char *line = strtok_r(NULL, "\n", &save);
        const char *needle = strtok_r(NULL, "\n", &save);
        const char *fault = strtok_r(NULL, "\n", &save);
        if (!status || !line || !needle || !fault)
            FAIL("%s: expected four lines: status, line, text, asf|amc", path);
        ASSERT(strcmp(fault, "asf") == 0 || strcmp(fault, "amc") == 0);

        struct prim_take *take = NULL;
        struct prim_error err = {0};
        int rc = prim__acclaim_load(asf, amc, &take, &err);
        fprintf(stderr, "  invalid %s: %s:%ld: %s\n", stems[i], err.path, err.line, err.text);
        if (rc == 0)
            FAIL("%s loaded, expected %s", stems[i], status);
        ASSERT(take == NULL);
        ASSERT_EQ(rc, status_of(status));
        ASSERT_EQ(err.line, atol(line));
        if (strstr(err.text, needle) == NULL)
            FAIL("%s: message \"%s\" lacks \"%s\"", stems[i], err.text, needle);
        ASSERT(ends_with(err.path, fault[1] == 's' ? ".asf" : ".amc"));
        /* The same result without an error struct. */
        ASSERT_EQ(prim__acclaim_load(asf, amc, &take, NULL), rc);
        free(text);
    }
    fprintf(stderr, "  %zu invalid cases\n", n);
    free_names(stems, n);
}

/* ---- the API around the parser -------------------------------------------------------- */

static const char tiny_asf[] = ":root\n order TX TY TZ RX RY RZ\n axis XYZ\n"
                               ":bonedata\n begin\n name a\n direction 0 1 0\n length 2\n"
                               " axis 0 0 0 XYZ\n dof rx\n end\n"
                               ":hierarchy\n begin\n root a\n end\n";
static const char tiny_amc[] = "1\nroot 0 0 0 0 0 0\na 5\n";

static double
fps_for(const char *amc_name)
{
    struct prim_take *take = NULL;
    int rc = prim__acclaim_parse("t.asf", tiny_asf, strlen(tiny_asf), amc_name, tiny_amc,
                                 strlen(tiny_amc), &take, NULL);
    ASSERT_EQ(rc, 0);
    double fps = take->fps;
    prim_take_free(take);
    return fps;
}

static void
test_frame_rate_from_name(void)
{
    ASSERT_NEAR(fps_for("/x/HDM_bd_grabHighR_001_120.amc"), 120, 0);
    ASSERT_NEAR(fps_for("walk_60.AMC"), 60, 0);
    ASSERT_NEAR(fps_for("C:\\takes\\run_240.amc"), 240, 0);
    ASSERT_NEAR(fps_for("take_24"), 24, 0);
    ASSERT_NEAR(fps_for("take_10000.amc"), 10000, 0);
    /* Not a rate: a take number with a leading zero, out of range, no underscore. */
    ASSERT_NEAR(fps_for("HDM_bd_grabHighR_001.amc"), 120, 0);
    ASSERT_NEAR(fps_for("take_0.amc"), 120, 0);
    ASSERT_NEAR(fps_for("take_20000.amc"), 120, 0);
    ASSERT_NEAR(fps_for("take_99999999999999999999.amc"), 120, 0);
    ASSERT_NEAR(fps_for("take60.amc"), 120, 0);
    ASSERT_NEAR(fps_for("dir_30/take.amc"), 120, 0);
    ASSERT_NEAR(fps_for("_50.amc"), 50, 0);
    ASSERT_NEAR(fps_for(""), 120, 0);
    ASSERT_NEAR(fps_for(NULL), 120, 0);
}

static void
test_api(void)
{
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    /* The texts need not be NUL-terminated: parse from a buffer with junk after it. */
    char asf[sizeof(tiny_asf) + 8], amc[sizeof(tiny_amc) + 8];
    memcpy(asf, tiny_asf, sizeof(tiny_asf) - 1);
    memcpy(amc, tiny_amc, sizeof(tiny_amc) - 1);
    memset(asf + sizeof(tiny_asf) - 1, 'x', 9);
    memset(amc + sizeof(tiny_amc) - 1, 'x', 9);
    ASSERT_EQ(prim__acclaim_parse("t.asf", asf, sizeof(tiny_asf) - 1, "t.amc", amc,
                                  sizeof(tiny_amc) - 1, &take, &err),
              0);
    ASSERT_EQ(take->n_joints, 2);
    ASSERT_EQ(take->n_frames, 1);
    ASSERT_STR_EQ(take->joints[0].channels, "TX TY TZ RX RY RZ");
    ASSERT_STR_EQ(take->joints[1].channels, "rx");
    ASSERT_STR_EQ(prim_take_format(take), "amc");
    ASSERT_STR_EQ(prim_take_units(take), "asf-unit");
    ASSERT_NEAR(prim_take_unit_m(take), 0.0254, 1e-15);
    ASSERT(take->joints[1].has_end && !take->joints[0].has_end);
    ASSERT_NEAR(take->joints[1].end[1], 2.0, 1e-12);
    prim_take_free(take);

    take = NULL;
    ASSERT_EQ(prim__acclaim_parse("t.asf", tiny_asf, strlen(tiny_asf), "t.amc", tiny_amc,
                                  strlen(tiny_amc), NULL, &err),
              PRIM_EINVAL);
    ASSERT_EQ(
        prim__acclaim_parse("t.asf", NULL, 5, "t.amc", tiny_amc, strlen(tiny_amc), &take, &err),
        PRIM_EINVAL);
    ASSERT_EQ(prim__acclaim_parse("t.asf", NULL, 0, "t.amc", NULL, 0, &take, &err), PRIM_EFORMAT);
    ASSERT(strstr(err.text, "empty") != NULL);
    ASSERT_STR_EQ(err.path, "t.asf");
    ASSERT(take == NULL);

    ASSERT_EQ(prim__acclaim_load(NULL, "x.amc", &take, &err), PRIM_EINVAL);
    ASSERT_EQ(prim__acclaim_load("/nonexistent/x.asf", "/nonexistent/x.amc", &take, &err),
              PRIM_EIO);
    ASSERT_STR_EQ(err.path, "/nonexistent/x.asf");

    /* The public entry point dispatches an AMC with its ASF here. */
    char dir[4096], asf_path[4096], amc_path[4096];
    snprintf(dir, sizeof(dir), "%s/valid/acclaim", PRIM_TEST_DATA);
    path_of(asf_path, sizeof(asf_path), dir, "three-bones", ".asf");
    path_of(amc_path, sizeof(amc_path), dir, "three-bones", ".amc");
    ASSERT_EQ(prim_take_load(amc_path, asf_path, &take, &err), 0);
    ASSERT_EQ(prim_take_joint_count(take), 4);
    ASSERT_EQ(prim_take_frame_count(take), 3);
    ASSERT_STR_EQ(prim_take_joint_name(take, 3), "shin");
    ASSERT_EQ(prim_take_joint_parent(take, 3), 2);
    prim_take_free(take);
    ASSERT_EQ(prim_take_load(amc_path, NULL, &take, &err), PRIM_EINVAL);
}

/*
 * The conventions against hand-computed rotations: thigh has axis 0 0 20 XYZ, so
 * L = Rz(20) Rx(a) Rz(-20); in the first frame (AMC frame 1, a = 10 degrees) the shin's
 * start is the hip's end plus L applied to the thigh's 7 units down.
 */
static void
test_three_bones_analytic(void)
{
    char dir[4096];
    snprintf(dir, sizeof(dir), "%s/valid/acclaim", PRIM_TEST_DATA);
    struct prim_take *take = load_pair(dir, "three-bones");
    double pos[4 * 3], end[4 * 3];
    fk(take, 0, pos, end);
    /* Rz(20) Rx(10) Rz(-20) (0, -7, 0), expanded by hand. */
    double c = cos(20 * PRIM_DEG), s = sin(20 * PRIM_DEG), ca = cos(10 * PRIM_DEG),
           sa = sin(10 * PRIM_DEG);
    double v[3] = {-7 * s, -7 * c, 0};                              /* Rz(-20) (0 -7 0) */
    double w[3] = {v[0], ca * v[1], sa * v[1]};                     /* Rx(10) */
    double u[3] = {c * w[0] - s * w[1], s * w[0] + c * w[1], w[2]}; /* Rz(20) */
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(pos[3 * 3 + k], (k == 1 ? 14.0 : 0.0) + u[k], 1e-9);
    prim_take_free(take);
}

/* An ASF of n_bones bones in one chain, each 1 unit along +x with dof rz, and one frame. */
static int
parse_chain(size_t n_bones, struct prim_take **out, struct prim_error *err)
{
    size_t cap = 200 + n_bones * 120;
    char *asf = malloc(cap), *amc = malloc(64 + n_bones * 24);
    ASSERT(asf != NULL && amc != NULL);
    size_t o = (size_t)snprintf(asf, cap, ":root\n order TX TY TZ RX RY RZ\n:bonedata\n");
    for (size_t i = 0; i < n_bones; i++)
        o += (size_t)snprintf(asf + o, cap - o,
                              "begin\n name b%zu\n direction 1 0 0\n length 1\n"
                              " axis 0 0 0 XYZ\n dof rz\nend\n",
                              i);
    o += (size_t)snprintf(asf + o, cap - o, ":hierarchy\nbegin\nroot b0\n");
    for (size_t i = 1; i < n_bones; i++)
        o += (size_t)snprintf(asf + o, cap - o, "b%zu b%zu\n", i - 1, i);
    o += (size_t)snprintf(asf + o, cap - o, "end\n");
    ASSERT(o < cap);
    size_t a = (size_t)sprintf(amc, "1\nroot 0 0 0 0 0 0\n");
    for (size_t i = 0; i < n_bones; i++)
        a += (size_t)sprintf(amc + a, "b%zu %d\n", i, i == 0 ? 90 : 0);
    int rc = prim__acclaim_parse("chain.asf", asf, o, "chain.amc", amc, a, out, err);
    free(asf);
    free(amc);
    return rc;
}

static void
test_limits(void)
{
    /* The deepest chain a take holds loads, ordered, with the first bone's 90 degrees. */
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    ASSERT_EQ(parse_chain(PRIM__TAKE_MAX_JOINTS - 1, &take, &err), 0);
    ASSERT_EQ(take->n_joints, PRIM__TAKE_MAX_JOINTS);
    for (size_t j = 1; j < take->n_joints; j++)
        ASSERT_EQ(take->joints[j].parent, (int)j - 1);
    double *pos = malloc(take->n_joints * 3 * sizeof(double));
    double *end = malloc(take->n_joints * 3 * sizeof(double));
    ASSERT(pos != NULL && end != NULL);
    fk(take, 0, pos, end);
    ASSERT_NEAR(end[(take->n_joints - 1) * 3 + 1], (double)(take->n_joints - 1), 1e-6);
    free(pos);
    free(end);
    prim_take_free(take);

    take = NULL;
    ASSERT_EQ(parse_chain(PRIM__TAKE_MAX_JOINTS, &take, &err), PRIM_ERANGE);
    ASSERT(strstr(err.text, "more than 1023 bones") != NULL);
    ASSERT(take == NULL);

    /* A NUL byte can hide in a name (the texts are lengths, not C strings). */
    static const char nul_asf[] = ":root\n:bonedata\nbegin\n name a\0b\n direction 1 0 0\n"
                                  " length 1\n axis 0 0 0 XYZ\nend\n:hierarchy\nbegin\n"
                                  "root a\nend\n";
    ASSERT_EQ(prim__acclaim_parse("nul.asf", nul_asf, sizeof(nul_asf) - 1, "nul.amc", "1\n", 2,
                                  &take, &err),
              PRIM_EFORMAT);
    ASSERT(strstr(err.text, "NUL") != NULL);
    ASSERT_EQ(err.line, 4);
}

/* ---- the real HDM05 takes ------------------------------------------------------------- */

struct hdm_row {
    const char *file;
    size_t frames;
    double path_m;  /* root path over the clip, horizontal */
    int extreme;    /* +1: the right hand's maximum height matters, -1: its minimum */
    double hand_cm; /* that extreme above the clip's floor */
    double at_s;
};

/* From /work/shared/mocap/hdm05-cut/README.md, "Files". */
static const struct hdm_row hdm_rows[] = {
    {"HDM_bd_grabHighR_001_120.amc", 253, 0.39, +1, 165, 1.54},
    {"HDM_bd_grabHighR_002_120.amc", 246, 0.87, +1, 166, 1.32},
    {"HDM_bd_grabHighR_003_120.amc", 255, 0.12, +1, 164, 0.71},
    {"HDM_bd_grabHighR_004_120.amc", 238, 0.17, +1, 161, 0.65},
    {"HDM_bk_grabHighR_005_120.amc", 223, 0.99, +1, 185, 1.34},
    {"HDM_bk_grabHighR_006_120.amc", 260, 1.23, +1, 180, 0.78},
    {"HDM_bk_grabHighR_007_120.amc", 257, 1.22, +1, 187, 1.47},
    {"HDM_bk_grabHighR_008_120.amc", 170, 0.13, +1, 172, 0.88},
    {"HDM_bk_grabHighR_009_120.amc", 243, 0.08, +1, 172, 0.56},
    {"HDM_bk_grabHighR_010_120.amc", 174, 0.07, +1, 173, 0.69},
    {"HDM_dg_grabHighR_011_120.amc", 253, 0.26, +1, 163, 1.38},
    {"HDM_dg_grabHighR_012_120.amc", 262, 1.37, +1, 166, 1.43},
    {"HDM_dg_grabHighR_013_120.amc", 258, 0.57, +1, 164, 0.57},
    {"HDM_dg_grabHighR_014_120.amc", 241, 0.09, +1, 162, 0.69},
    {"HDM_dg_grabHighR_015_120.amc", 340, 0.06, +1, 164, 0.89},
    {"HDM_dg_grabHighR_016_120.amc", 206, 0.13, +1, 162, 0.73},
    {"HDM_bd_depositFloorR_001_120.amc", 301, 0.53, -1, 1, 1.35},
    {"HDM_bd_depositFloorR_002_120.amc", 370, 0.61, -1, 6, 1.96},
    {"HDM_bd_depositFloorR_003_120.amc", 321, 0.90, -1, 4, 1.42},
    {"HDM_bd_depositFloorR_004_120.amc", 447, 1.07, -1, 9, 2.51},
    {"HDM_bd_depositFloorR_005_120.amc", 254, 1.20, -1, 4, 1.14},
    {"HDM_bd_depositFloorR_006_120.amc", 381, 1.29, -1, 9, 1.75},
    {"HDM_bk_depositFloorR_007_120.amc", 390, 0.63, -1, 4, 1.57},
    {"HDM_bk_depositFloorR_008_120.amc", 432, 0.72, -1, 9, 1.34},
    {"HDM_bk_depositFloorR_009_120.amc", 361, 0.53, -1, 9, 1.45},
    {"HDM_bk_depositFloorR_010_120.amc", 461, 0.90, -1, 13, 1.90},
    {"HDM_bk_depositFloorR_011_120.amc", 281, 0.45, -1, 4, 1.18},
    {"HDM_bk_depositFloorR_012_120.amc", 361, 0.74, -1, 8, 1.76},
    {"HDM_dg_depositFloorR_013_120.amc", 273, 0.86, -1, 4, 1.18},
    {"HDM_dg_depositFloorR_014_120.amc", 381, 1.04, -1, 2, 1.81},
    {"HDM_dg_depositFloorR_015_120.amc", 281, 0.40, -1, 0, 1.29},
    {"HDM_dg_depositFloorR_016_120.amc", 361, 0.80, -1, 2, 2.07},
    {"HDM_dg_depositFloorR_017_120.amc", 301, 0.52, -1, 4, 1.29},
    {"HDM_dg_depositFloorR_018_120.amc", 401, 0.92, -1, 9, 1.88},
    {"HDM_bd_sneak2StepsLStart_001_120.amc", 232, 1.23, +1, 84, 0.36},
    {"HDM_bd_sneak2StepsLStart_002_120.amc", 254, 1.43, +1, 85, 0.43},
    {"HDM_bd_sneak2StepsLStart_003_120.amc", 261, 1.43, +1, 82, 0.87},
    {"HDM_bk_sneak2StepsLStart_004_120.amc", 308, 1.18, +1, 99, 1.50},
    {"HDM_bk_sneak2StepsLStart_005_120.amc", 297, 1.31, +1, 94, 1.44},
    {"HDM_bk_sneak2StepsLStart_006_120.AMC", 290, 1.32, +1, 106, 1.45},
    {"HDM_dg_sneak2StepsLStart_007_120.amc", 258, 1.47, +1, 78, 1.34},
    {"HDM_dg_sneak2StepsLStart_008_120.amc", 223, 1.59, +1, 89, 1.07},
    {"HDM_dg_sneak2StepsLStart_009_120.amc", 215, 1.67, +1, 86, 1.04},
    {"HDM_dg_sneak2StepsLStart_010_120.amc", 228, 1.60, +1, 96, 1.23},
};

/* What the checks measure of one take, in centimetres, metres and seconds. */
struct measures {
    double rhand_max_cm, rhand_max_s, rhand_min_cm, rhand_min_s;
    double lhand_max_cm;
    double head_median_cm, root_median_cm;
    double path_m;
};

static int
cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void
measure(const struct prim_take *take, struct measures *m)
{
    size_t nj = take->n_joints, nf = take->n_frames;
    double *pos = malloc(nj * 3 * sizeof(double)), *end = malloc(nj * 3 * sizeof(double));
    double *head = malloc(nf * sizeof(double)), *root = malloc(nf * sizeof(double));
    double *rhand = malloc(nf * sizeof(double)), *lhand = malloc(nf * sizeof(double));
    double *root_xz = malloc(nf * 2 * sizeof(double));
    ASSERT(pos && end && head && root && rhand && lhand && root_xz);
    const char *foot_names[] = {"lfoot", "ltoes", "rfoot", "rtoes"};
    int feet[4];
    for (int i = 0; i < 4; i++)
        feet[i] = joint_or_fail(take, foot_names[i]);
    int rh = joint_or_fail(take, "rhand"), lh = joint_or_fail(take, "lhand");
    int hd = joint_or_fail(take, "head");
    double floor = HUGE_VAL;
    for (size_t f = 0; f < nf; f++) {
        fk(take, f, pos, end);
        for (int i = 0; i < 4; i++) {
            floor = fmin(floor, pos[feet[i] * 3 + 1]);
            floor = fmin(floor, end[feet[i] * 3 + 1]);
        }
        head[f] = end[hd * 3 + 1];
        root[f] = pos[1];
        rhand[f] = end[rh * 3 + 1];
        lhand[f] = end[lh * 3 + 1];
        root_xz[f * 2] = pos[0];
        root_xz[f * 2 + 1] = pos[2];
    }
    double cm = take->unit_m * 100.0;
    memset(m, 0, sizeof(*m));
    m->rhand_max_cm = -HUGE_VAL;
    m->rhand_min_cm = HUGE_VAL;
    m->lhand_max_cm = -HUGE_VAL;
    for (size_t f = 0; f < nf; f++) {
        double r = (rhand[f] - floor) * cm, l = (lhand[f] - floor) * cm;
        if (r > m->rhand_max_cm) {
            m->rhand_max_cm = r;
            m->rhand_max_s = (double)f / take->fps;
        }
        if (r < m->rhand_min_cm) {
            m->rhand_min_cm = r;
            m->rhand_min_s = (double)f / take->fps;
        }
        m->lhand_max_cm = fmax(m->lhand_max_cm, l);
        head[f] = (head[f] - floor) * cm;
        root[f] = (root[f] - floor) * cm;
        if (f > 0)
            m->path_m += hypot(root_xz[f * 2] - root_xz[f * 2 - 2],
                               root_xz[f * 2 + 1] - root_xz[f * 2 - 1]) *
                         take->unit_m;
    }
    qsort(head, nf, sizeof(double), cmp_double);
    qsort(root, nf, sizeof(double), cmp_double);
    m->head_median_cm = head[nf / 2];
    m->root_median_cm = root[nf / 2];
    free(pos);
    free(end);
    free(head);
    free(root);
    free(rhand);
    free(lhand);
    free(root_xz);
}

static const struct hdm_row *
hdm_row(const char *file)
{
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(hdm_rows); i++)
        if (strcmp(hdm_rows[i].file, file) == 0)
            return &hdm_rows[i];
    return NULL;
}

static struct prim_take *
load_hdm(const char *dir, const char *file)
{
    char asf[4096], amc[4096], actor[16] = "";
    /* HDM_<actor>_<class>_<take>_120.amc uses HDM_<actor>.asf. */
    if (sscanf(file, "HDM_%15[^_]_", actor) != 1)
        FAIL("%s: no actor code in the name", file);
    char stem[64];
    snprintf(stem, sizeof(stem), "HDM_%s", actor);
    path_of(asf, sizeof(asf), dir, stem, ".asf");
    path_of(amc, sizeof(amc), dir, file, "");
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__acclaim_load(asf, amc, &take, &err);
    if (rc != 0)
        FAIL("%s: %s (%s:%ld: %s)", file, prim_strerror(rc), err.path, err.line, err.text);
    return take;
}

static int
test_hdm05(void)
{
    const char *mocap = prim_test_mocap_dir();
    if (mocap == NULL) {
        fprintf(stderr, "skip: no real takes (set PRIM_MOCAP or put ../shared/mocap beside "
                        "the source tree)\n");
        return PRIM_TEST_SKIP;
    }
    char dir[4096];
    snprintf(dir, sizeof(dir), "%s/hdm05-cut", mocap);
    char *stems[MAX_NAMES];
    size_t n_lower = list_stems(dir, ".amc", stems, MAX_NAMES);
    size_t n = n_lower + list_stems(dir, ".AMC", stems + n_lower, MAX_NAMES - n_lower);
    if (n == 0) {
        fprintf(stderr, "skip: no AMC files in %s\n", dir);
        return PRIM_TEST_SKIP;
    }
    size_t checked = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (size_t i = 0; i < n; i++) {
        char file[512];
        snprintf(file, sizeof(file), "%s.%s", stems[i], i < n_lower ? "amc" : "AMC");
        struct prim_take *take = load_hdm(dir, file);
        ASSERT_EQ(take->n_joints, 31);
        ASSERT_NEAR(take->fps, 120.0, 0);
        ASSERT_NEAR(take->unit_m, 0.0254 / 0.45, 1e-12);
        ASSERT(!take->rest_frame_dropped);
        const struct hdm_row *row = hdm_row(file);
        if (row == NULL) {
            fprintf(stderr, "  %s: loads, not in the README table\n", file);
            prim_take_free(take);
            continue;
        }
        ASSERT_EQ(take->n_frames, row->frames);
        struct measures m;
        measure(take, &m);
        double cm = row->extreme > 0 ? m.rhand_max_cm : m.rhand_min_cm;
        double at = row->extreme > 0 ? m.rhand_max_s : m.rhand_min_s;
        fprintf(stderr,
                "  %-38s %3zu frames: right hand %s %5.1f cm @ %.2f s (README %3.0f @ %.2f), "
                "path %.2f m (%.2f), head %.0f cm, root %.0f cm\n",
                file, take->n_frames, row->extreme > 0 ? "max" : "min", cm, at, row->hand_cm,
                row->at_s, m.path_m, row->path_m, m.head_median_cm, m.root_median_cm);
        /* The README rounds to whole cm and 10 ms; a wrong convention misses by decimetres. */
        ASSERT_NEAR(cm, row->hand_cm, 1.0);
        ASSERT_NEAR(at, row->at_s, 0.02);
        ASSERT_NEAR(m.path_m, row->path_m, 0.01);
        checked++;
        prim_take_free(take);
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    fprintf(stderr, "  %zu takes loaded and measured in %.2f s\n", n,
            (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    ASSERT_EQ(checked, PRIM_ARRAY_SIZE(hdm_rows));

    /*
     * The brief's physical checks, in the README's words. bd grabHighR 001: the right hand
     * (end of rhand) peaks at about 165 cm near 1.54 s while the left hand stays low and the
     * head is at bd's standing 162 cm; bk reaches higher (185 cm); a floor deposit brings the
     * right hand within 10 cm of the floor while the head drops well below standing.
     */
    struct measures m;
    struct prim_take *take = load_hdm(dir, "HDM_bd_grabHighR_001_120.amc");
    measure(take, &m);
    ASSERT_NEAR(m.rhand_max_cm, 165.0, 3.0);
    ASSERT_NEAR(m.rhand_max_s, 1.54, 0.05);
    ASSERT(m.lhand_max_cm < 100.0);
    ASSERT_NEAR(m.head_median_cm, 162.0, 3.0);
    ASSERT_NEAR(m.root_median_cm, 96.5, 2.0);
    prim_take_free(take);

    take = load_hdm(dir, "HDM_bd_grabHighR_003_120.amc");
    measure(take, &m);
    ASSERT_NEAR(m.head_median_cm, 162.0, 3.0);
    ASSERT(m.rhand_max_cm > m.head_median_cm - 3.0);
    prim_take_free(take);

    take = load_hdm(dir, "HDM_bk_grabHighR_005_120.amc");
    measure(take, &m);
    ASSERT_NEAR(m.rhand_max_cm, 185.0, 3.0);
    ASSERT_NEAR(m.head_median_cm, 183.0, 3.0);
    ASSERT_NEAR(m.root_median_cm, 114.0, 3.0);
    prim_take_free(take);

    take = load_hdm(dir, "HDM_dg_depositFloorR_015_120.amc");
    measure(take, &m);
    ASSERT(m.rhand_min_cm >= -1.0 && m.rhand_min_cm < 10.0);
    ASSERT(m.head_median_cm < 150.0);
    prim_take_free(take);

    take = load_hdm(dir, "HDM_bd_depositFloorR_001_120.amc");
    measure(take, &m);
    ASSERT(m.rhand_min_cm < 10.0);
    ASSERT_NEAR(m.rhand_min_s, 1.35, 0.05);
    prim_take_free(take);

    free_names(stems, n);
    return 0;
}

int
main(void)
{
    RUN(test_valid_data);
    RUN(test_invalid_data);
    RUN(test_frame_rate_from_name);
    RUN(test_api);
    RUN(test_three_bones_analytic);
    RUN(test_limits);
    fprintf(stderr, "-- test_hdm05\n");
    return test_hdm05();
}
