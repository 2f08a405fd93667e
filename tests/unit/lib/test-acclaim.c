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
 * fault ("asf" or "amc"). Then the API around the parser, hand-computed rotations and the
 * limits, on texts made here. The real HDM05 takes are tests/mocap/test-acclaim-takes.c's.
 */
#include <stdbool.h>
#include <stdint.h>

#include "harness.h"
#include "take-check.h"
#include "kinematics.h"
#include "private.h"
#include "take.h"

/* ---- small helpers -------------------------------------------------------------------- */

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
    prim_test_path(asf, sizeof(asf), dir, stem, ".asf");
    prim_test_path(amc, sizeof(amc), dir, stem, ".amc");
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__acclaim_load(asf, amc, &take, &err);
    if (rc != 0)
        FAIL("%s: %s (%s:%ld: %s)", stem, prim_strerror(rc), err.path, err.line, err.text);
    return take;
}

/* ---- valid data ----------------------------------------------------------------------- */

static void
check_facts(const struct prim_take *take, const char *path)
{
    char *text = prim_test_read_file(path, NULL);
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
            prim_test_take_fk(take, (size_t)f, pos, end);
            int j = prim_test_take_joint(take, name);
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
check_valid_case(const char *dir, const char *stem, void *ctx)
{
    (void)ctx;
    fprintf(stderr, "  valid %s\n", stem);
    struct prim_take *take = load_pair(dir, stem);
    ASSERT_STR_EQ(take->format, "amc");
    ASSERT_STR_EQ(take->joints[0].name, "root");
    ASSERT(ends_with(take->path, ".amc"));
    char facts[4096];
    prim_test_path(facts, sizeof(facts), dir, stem, ".facts");
    FILE *f = fopen(facts, "r");
    if (f != NULL) {
        fclose(f);
        check_facts(take, facts);
    }
    prim_take_free(take);
}

static void
test_valid_data(void)
{
    ASSERT(prim_test_each_case("valid/acclaim", ".asf", check_valid_case, NULL) >= 5);
}

/* ---- invalid data --------------------------------------------------------------------- */

static void
check_invalid_case(const char *dir, const char *stem, void *ctx)
{
    (void)ctx;
    char path[4096], asf[4096], amc[4096];
    prim_test_path(path, sizeof(path), dir, stem, ".err");
    prim_test_path(asf, sizeof(asf), dir, stem, ".asf");
    prim_test_path(amc, sizeof(amc), dir, stem, ".amc");
    char *text = prim_test_read_file(path, NULL);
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
    fprintf(stderr, "  invalid %s: %s:%ld: %s\n", stem, err.path, err.line, err.text);
    if (rc == 0)
        FAIL("%s loaded, expected %s", stem, status);
    ASSERT(take == NULL);
    ASSERT_EQ(rc, status_of(status));
    ASSERT_EQ(err.line, atol(line));
    if (strstr(err.text, needle) == NULL)
        FAIL("%s: message \"%s\" lacks \"%s\"", stem, err.text, needle);
    ASSERT(ends_with(err.path, fault[1] == 's' ? ".asf" : ".amc"));
    /* The same result without an error struct. */
    ASSERT_EQ(prim__acclaim_load(asf, amc, &take, NULL), rc);
    free(text);
}

static void
test_invalid_data(void)
{
    ASSERT(prim_test_each_case("invalid/acclaim", ".err", check_invalid_case, NULL) >= 20);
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
    static const struct {
        const char *amc_name;
        double fps;
    } names[] = {
        {"/x/HDM_bd_grabHighR_001_120.amc", 120},
        {"walk_60.AMC", 60},
        {"C:\\takes\\run_240.amc", 240},
        {"take_24", 24},
        {"take_10000.amc", 10000},
        /* Not a rate: a take number with a leading zero, out of range, no underscore. */
        {"HDM_bd_grabHighR_001.amc", 120},
        {"take_0.amc", 120},
        {"take_20000.amc", 120},
        {"take_99999999999999999999.amc", 120},
        {"take60.amc", 120},
        {"dir_30/take.amc", 120},
        {"_50.amc", 50},
        {"", 120},
        {NULL, 120},
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(names); i++) {
        double fps = fps_for(names[i].amc_name);
        if (fps != names[i].fps)
            FAIL("AMC name \"%s\": %g Hz, expected %g",
                 names[i].amc_name ? names[i].amc_name : "(NULL)", fps, names[i].fps);
    }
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
    prim_test_path(asf_path, sizeof(asf_path), dir, "three-bones", ".asf");
    prim_test_path(amc_path, sizeof(amc_path), dir, "three-bones", ".amc");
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
    prim_test_take_fk(take, 0, pos, end);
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
    prim_test_take_fk(take, 0, pos, end);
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

int
main(void)
{
    RUN(test_valid_data);
    RUN(test_invalid_data);
    RUN(test_frame_rate_from_name);
    RUN(test_api);
    RUN(test_three_bones_analytic);
    RUN(test_limits);
    return 0;
}
