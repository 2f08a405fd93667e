/* SPDX-License-Identifier: MIT */
/*
 * test-bvh.c - the BVH parser and writer.
 *
 * (a) Data-driven, after jansson: every tests/data/valid/bvh/NAME.bvh must load, and the
 *     facts in NAME.expect must hold; every tests/data/invalid/bvh/NAME.bvh must fail as
 *     NAME.err says. NAME.err has three lines: the status name (EFORMAT, ENUMERIC, ...),
 *     the line number, and a substring of the message. NAME.expect has one fact a line
 *     ('#' starts a comment; F is a frame after any dropped rest frame, J a joint index,
 *     lengths in the file's units):
 *         joints N | frames N | fps HZ | units WORD | unit_m M | rest_frame_dropped 0|1
 *         name J NAME... | parent J P | channels J [TEXT...] | has_end J 0|1
 *         offset J X Y Z | end J X Y Z
 *         trans F J X Y Z                  take->trans, the translation from the parent
 *         world F J X Y Z                  world position by forward kinematics
 *         rotate F J VX VY VZ WX WY WZ     the local rotation takes V to W
 * (b) The writer: a hand-made clip saved and parsed back gives the same world positions.
 * Nothing here reads the real takes: tests/mocap/test-bvh-takes.c does.
 */
#include <errno.h>
#include <stdbool.h>
#include <stdint.h>
#include <sys/stat.h>
#include <unistd.h>

#include "clip.h"
#include "clip-fixture.h"
#include "harness.h"
#include "kinematics.h"
#include "private.h"
#include "quat.h"
#include "take.h"

#define TOL 1e-6

/* PATH with ".bvh" replaced by suffix, opened for reading, or NULL if absent. */
static FILE *
open_sidecar(const char *bvh, const char *suffix)
{
    char path[4096];
    snprintf(path, sizeof(path), "%.*s%s", (int)(strlen(bvh) - 4), bvh, suffix);
    return fopen(path, "rb");
}

static const char *
status_name(int status)
{
    switch (status) {
    case PRIM_OK:
        return "OK";
    case PRIM_ENOMEM:
        return "ENOMEM";
    case PRIM_EINVAL:
        return "EINVAL";
    case PRIM_EIO:
        return "EIO";
    case PRIM_EFORMAT:
        return "EFORMAT";
    case PRIM_ENUMERIC:
        return "ENUMERIC";
    case PRIM_ERANGE:
        return "ERANGE";
    case PRIM_EVERSION:
        return "EVERSION";
    }
    return "?";
}

static void
chomp(char *s)
{
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r'))
        s[--n] = '\0';
}

static size_t
frame_joint(const struct prim_take *take, const char *where, long f, long j)
{
    if (f < 0 || (size_t)f >= take->n_frames || j < 0 || (size_t)j >= take->n_joints)
        FAIL("%s: frame %ld / joint %ld out of range (%zu frames, %zu joints)", where, f, j,
             take->n_frames, take->n_joints);
    return (size_t)f * take->n_joints + (size_t)j;
}

static void
check_expect(const struct prim_take *take, const char *bvh, FILE *fp)
{
    char line[1024];
    int lineno = 0;
    double *wrot = malloc(take->n_joints * 4 * sizeof(double));
    double *wpos = malloc(take->n_joints * 3 * sizeof(double));
    ASSERT(wrot != NULL && wpos != NULL);
    while (fgets(line, sizeof(line), fp)) {
        lineno++;
        chomp(line);
        char key[32];
        int used = 0;
        if (line[0] == '#' || sscanf(line, "%31s %n", key, &used) < 1)
            continue;
        const char *rest = line + used;
        char where[4200];
        snprintf(where, sizeof(where), "%.*s.expect:%d", (int)(strlen(bvh) - 4), bvh, lineno);
        long f, j, n;
        double v[6];
        if (strcmp(key, "joints") == 0 && sscanf(rest, "%ld", &n) == 1) {
            if ((long)take->n_joints != n)
                FAIL("%s: %zu joints, expected %ld", where, take->n_joints, n);
        } else if (strcmp(key, "frames") == 0 && sscanf(rest, "%ld", &n) == 1) {
            if ((long)take->n_frames != n)
                FAIL("%s: %zu frames, expected %ld", where, take->n_frames, n);
        } else if (strcmp(key, "fps") == 0 && sscanf(rest, "%lf", &v[0]) == 1) {
            /* A whole number must come out exactly: the snapping rule. */
            double tol = v[0] == floor(v[0]) ? 0.0 : 1e-6 * v[0];
            if (!(fabs(take->fps - v[0]) <= tol))
                FAIL("%s: %.17g fps, expected %.17g", where, take->fps, v[0]);
        } else if (strcmp(key, "units") == 0) {
            if (strcmp(take->units, rest) != 0)
                FAIL("%s: units %s, expected %s", where, take->units, rest);
        } else if (strcmp(key, "unit_m") == 0 && sscanf(rest, "%lf", &v[0]) == 1) {
            if (!(fabs(take->unit_m - v[0]) <= 1e-12))
                FAIL("%s: unit_m %.17g, expected %.17g", where, take->unit_m, v[0]);
        } else if (strcmp(key, "rest_frame_dropped") == 0 && sscanf(rest, "%ld", &n) == 1) {
            if (take->rest_frame_dropped != (n != 0))
                FAIL("%s: rest_frame_dropped %d, expected %ld", where,
                     take->rest_frame_dropped, n);
        } else if (strcmp(key, "name") == 0 && sscanf(rest, "%ld %n", &j, &used) == 1) {
            frame_joint(take, where, 0, j);
            if (strcmp(take->joints[j].name, rest + used) != 0)
                FAIL("%s: joint %ld is \"%s\", expected \"%s\"", where, j, take->joints[j].name,
                     rest + used);
        } else if (strcmp(key, "parent") == 0 && sscanf(rest, "%ld %ld", &j, &n) == 2) {
            frame_joint(take, where, 0, j);
            if (take->joints[j].parent != n)
                FAIL("%s: joint %ld's parent is %d, expected %ld", where, j,
                     take->joints[j].parent, n);
        } else if (strcmp(key, "channels") == 0 && sscanf(rest, "%ld %n", &j, &used) >= 1) {
            frame_joint(take, where, 0, j);
            const char *want = used ? rest + used : "";
            if (strcmp(take->joints[j].channels, want) != 0)
                FAIL("%s: joint %ld's channels are \"%s\", expected \"%s\"", where, j,
                     take->joints[j].channels, want);
        } else if (strcmp(key, "has_end") == 0 && sscanf(rest, "%ld %ld", &j, &n) == 2) {
            frame_joint(take, where, 0, j);
            if (take->joints[j].has_end != (n != 0))
                FAIL("%s: joint %ld has_end %d, expected %ld", where, j, take->joints[j].has_end,
                     n);
        } else if ((strcmp(key, "offset") == 0 || strcmp(key, "end") == 0) &&
                   sscanf(rest, "%ld %lf %lf %lf", &j, &v[0], &v[1], &v[2]) == 4) {
            frame_joint(take, where, 0, j);
            const double *got = key[0] == 'o' ? take->joints[j].offset : take->joints[j].end;
            for (int k = 0; k < 3; k++)
                if (!(fabs(got[k] - v[k]) <= TOL))
                    FAIL("%s: joint %ld %s[%d] = %.17g, expected %.17g", where, j, key, k,
                         got[k], v[k]);
        } else if ((strcmp(key, "trans") == 0 || strcmp(key, "world") == 0) &&
                   sscanf(rest, "%ld %ld %lf %lf %lf", &f, &j, &v[0], &v[1], &v[2]) == 5) {
            size_t i = frame_joint(take, where, f, j);
            const double *got = &take->trans[i * 3];
            if (key[0] == 'w') {
                prim__take_fk(take, (size_t)f, wrot, wpos, NULL);
                got = &wpos[j * 3];
            }
            for (int k = 0; k < 3; k++)
                if (!(fabs(got[k] - v[k]) <= TOL))
                    FAIL("%s: frame %ld joint %ld %s = (%.12g %.12g %.12g), expected "
                         "(%.12g %.12g %.12g)",
                         where, f, j, key, got[0], got[1], got[2], v[0], v[1], v[2]);
        } else if (strcmp(key, "rotate") == 0 &&
                   sscanf(rest, "%ld %ld %lf %lf %lf %lf %lf %lf", &f, &j, &v[0], &v[1], &v[2],
                          &v[3], &v[4], &v[5]) == 8) {
            size_t i = frame_joint(take, where, f, j);
            double out[3];
            prim__quat_rotate(out, &take->rot[i * 4], v);
            for (int k = 0; k < 3; k++)
                if (!(fabs(out[k] - v[3 + k]) <= 1e-12))
                    FAIL("%s: frame %ld joint %ld takes (%g %g %g) to (%.15g %.15g %.15g), "
                         "expected (%g %g %g)",
                         where, f, j, v[0], v[1], v[2], out[0], out[1], out[2], v[3], v[4],
                         v[5]);
        } else {
            FAIL("%s: cannot read \"%s\"", where, line);
        }
    }
    free(wrot);
    free(wpos);
}

static void
check_valid_file(const char *dir, const char *stem, void *ctx)
{
    size_t *with_expect = ctx;
    char path[4096];
    prim_test_path(path, sizeof(path), dir, stem, ".bvh");
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__bvh_load(path, &take, &err);
    if (rc != 0)
        FAIL("%s:%ld: %s (%s)", path, err.line, err.text, status_name(rc));
    ASSERT_STR_EQ(take->format, "bvh");
    ASSERT_STR_EQ(take->path, path);
    FILE *fp = open_sidecar(path, ".expect");
    if (fp != NULL) {
        check_expect(take, path, fp);
        fclose(fp);
        (*with_expect)++;
    }
    prim_take_free(take);
}

static void
test_valid_files(void)
{
    size_t with_expect = 0;
    size_t n = prim_test_each_case("valid/bvh", ".bvh", check_valid_file, &with_expect);
    fprintf(stderr, "   %zu with .expect\n", with_expect);
    ASSERT(n >= 19);
}

static void
check_invalid_file(const char *dir, const char *stem, void *ctx)
{
    (void)ctx;
    char path[4096];
    prim_test_path(path, sizeof(path), dir, stem, ".bvh");
    FILE *fp = open_sidecar(path, ".err");
    if (fp == NULL)
        FAIL("%s: no .err sidecar", path);
    char want_status[64] = "", want_line[64] = "", want_text[512] = "";
    bool ok = fgets(want_status, sizeof(want_status), fp) &&
              fgets(want_line, sizeof(want_line), fp) && fgets(want_text, sizeof(want_text), fp);
    fclose(fp);
    if (!ok)
        FAIL("%s: its .err needs three lines: status, line, text", path);
    chomp(want_status);
    chomp(want_line);
    chomp(want_text);

    struct prim_take *take = (struct prim_take *)(uintptr_t)0x1;
    struct prim_error err = {0};
    int rc = prim__bvh_load(path, &take, &err);
    if (rc == 0)
        FAIL("%s: loaded, expected %s", path, want_status);
    ASSERT(take == (struct prim_take *)(uintptr_t)0x1); /* untouched on failure */
    if (strcmp(status_name(rc), want_status) != 0 || err.line != atol(want_line) ||
        strstr(err.text, want_text) == NULL)
        FAIL("%s: got %s line %ld \"%s\", expected %s line %s \"...%s...\"", path, status_name(rc),
             err.line, err.text, want_status, want_line, want_text);
    ASSERT_STR_EQ(err.path, path);
    ASSERT(strchr(err.text, '\n') == NULL);
}

static void
test_invalid_files(void)
{
    ASSERT(prim_test_each_case("invalid/bvh", ".bvh", check_invalid_file, NULL) >= 20);
}

static const char minimal[] = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Yrotation\n"
                              "End Site\n{\nOFFSET 0 1.7 0\n}\n}\nMOTION\nFrames: 1\n"
                              "Frame Time: 0.01\n90\n";

static void
test_api(void)
{
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    ASSERT_EQ(prim__bvh_parse("x", minimal, sizeof(minimal) - 1, NULL, &err), PRIM_EINVAL);
    ASSERT_EQ(prim__bvh_parse("x", NULL, 10, &take, &err), PRIM_EINVAL);
    ASSERT_EQ(prim__bvh_load(NULL, &take, &err), PRIM_EINVAL);
    ASSERT_EQ(prim__bvh_load("/nonexistent/take.bvh", &take, &err), PRIM_EIO);
    ASSERT_STR_EQ(err.path, "/nonexistent/take.bvh");
    ASSERT(take == NULL);
    /* A NULL err is allowed everywhere. */
    ASSERT_EQ(prim__bvh_parse("x", "HIERARCHY", 9, &take, NULL), PRIM_EFORMAT);
    ASSERT_EQ(prim__bvh_parse(NULL, minimal, sizeof(minimal) - 1, &take, NULL), 0);
    ASSERT_STR_EQ(take->path, "");
    ASSERT_EQ(take->n_frames, 1);
    ASSERT_NEAR(take->fps, 100.0, 0);
    ASSERT_STR_EQ(take->units, "m");
    prim_take_free(take);

    /* The text need not be NUL-terminated: parse an exact-size copy (ASan sees overreads). */
    size_t len = sizeof(minimal) - 1;
    char *copy = malloc(len);
    ASSERT(copy != NULL);
    memcpy(copy, minimal, len);
    ASSERT_EQ(prim__bvh_parse("copy", copy, len, &take, &err), 0);
    double x[3] = {1, 0, 0}, out[3];
    prim__quat_rotate(out, take->rot, x);
    ASSERT_NEAR(out[2], -1.0, 1e-15);
    prim_take_free(take);
    /* Cut anywhere, it must fail cleanly (or, cut after the last digit, still load). */
    for (size_t cut = 0; cut < len; cut++) {
        take = NULL;
        int rc = prim__bvh_parse("cut", copy, cut, &take, &err);
        if (cut >= len - 2) {
            ASSERT_EQ(rc, 0);
            prim_take_free(take);
        } else {
            ASSERT(rc == PRIM_EFORMAT || rc == PRIM_ERANGE); /* "Frame Time: 0" */
            ASSERT(take == NULL);
        }
    }
    free(copy);

    /* The public entry point reaches the same parser. */
    char path[4096];
    snprintf(path, sizeof(path), "%s/valid/bvh/cmu-rest-frame.bvh", PRIM_TEST_DATA);
    ASSERT_EQ(prim_take_load(path, NULL, &take, &err), 0);
    ASSERT_STR_EQ(prim_take_format(take), "bvh");
    ASSERT(prim_take_rest_frame_dropped(take));
    ASSERT_EQ(prim_take_joint_count(take), 8);
    ASSERT_STR_EQ(prim_take_joint_name(take, 7), "rFoot");
    prim_take_free(take);
}

/* A long take built in memory: the frame-count bound, many frames, and values on every line. */
static void
test_many_frames(void)
{
    const char *head = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition "
                       "Zposition Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 170 0\n}\n"
                       "}\nMOTION\nFrames: 5000\nFrame Time: 0.0083333\n";
    size_t cap = strlen(head) + 5000 * 64;
    char *text = malloc(cap);
    ASSERT(text != NULL);
    size_t n = (size_t)sprintf(text, "%s", head);
    for (int f = 0; f < 5000; f++)
        n += (size_t)sprintf(text + n, "%d 90 %d.5 %d 0 0\n", f, -f, 10 + f % 300);
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__bvh_parse("long", text, n, &take, &err);
    if (rc != 0)
        FAIL("line %ld: %s", err.line, err.text);
    ASSERT_EQ(take->n_frames, 5000);
    ASSERT_NEAR(take->fps, 120.0, 0);
    ASSERT_NEAR(take->trans[4999 * 3 + 0], 4999.0, 0);
    ASSERT_NEAR(take->trans[4999 * 3 + 2], -4999.5, 0);
    prim_take_free(take);
    /* The same with "Frames:" claiming more than the bytes could hold. */
    char *p = strstr(text, "Frames: 5000");
    memcpy(p, "Frames: 9999", 12);
    ASSERT_EQ(prim__bvh_parse("long", text, n, &take, &err), PRIM_EFORMAT);
    ASSERT(strstr(err.text, "file ends after 5000 of 9999 frames") != NULL);
    free(text);
}

/*
 * Frame values must read exactly as strtod reads them (the parser has a fast path for plain
 * decimals): a one-channel take whose translation is 0 + value, one value a frame.
 */
static void
test_numbers_like_strtod(void)
{
    static const char *const fixed[] = {
        "0", "-0", "+1", "1.", ".5", "-.5", "1e3", "1E-5", "00012.5000", "9007199254740992e-13",
        "9007199254740993e-13", "0.1", "0.30000000000000004", "123456789012345678901e-20",
        "1e-30", "7.62852e-016", "-2.47945e-15", "1234.5678901234567890", "1e-400",
        "0.000000000000000000000000000000000000001",
    };
    size_t n_random = 20000, n = PRIM_ARRAY_SIZE(fixed) + n_random;
    char (*values)[40] = malloc(n * sizeof(*values));
    char *text = malloc(256 + n * 41);
    ASSERT(values != NULL && text != NULL);
    size_t len = (size_t)sprintf(text,
                                 "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n"
                                 "End Site\n{\nOFFSET 0 1.7 0\n}\n}\nMOTION\nFrames: %zu\n"
                                 "Frame Time: 0.01\n",
                                 n);
    uint64_t s = 99;
    for (size_t i = 0; i < n; i++) {
        if (i < PRIM_ARRAY_SIZE(fixed)) {
            snprintf(values[i], sizeof(values[i]), "%s", fixed[i]);
        } else {
            s = s * 6364136223846793005u + 1442695040888963407u;
            double u = (double)(s >> 11) / 9007199254740992.0 - 0.5;
            double x = u * pow(10.0, (double)((int)((s >> 3) % 25) - 20));
            int prec = (int)((s >> 7) % 18);
            switch ((s >> 13) % 3) {
            case 0:
                snprintf(values[i], sizeof(values[i]), "%.*g", prec, x);
                break;
            case 1:
                snprintf(values[i], sizeof(values[i]), "%.*f", prec, x);
                break;
            default:
                snprintf(values[i], sizeof(values[i]), "%.*e", prec, x);
                break;
            }
        }
        len += (size_t)sprintf(text + len, "%s\n", values[i]);
    }
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__bvh_parse("numbers", text, len, &take, &err);
    if (rc != 0)
        FAIL("line %ld: %s", err.line, err.text);
    ASSERT_EQ(take->n_frames, n);
    for (size_t i = 0; i < n; i++)
        if (take->trans[i * 3] != strtod(values[i], NULL))
            FAIL("\"%s\" read as %.17g, strtod says %.17g", values[i], take->trans[i * 3],
                 strtod(values[i], NULL));
    prim_take_free(take);
    free(text);
    free(values);
}

/* ---- (b) the writer ------------------------------------------------------------------- */

static void
clip_fk(const struct prim_clip *clip, size_t f, double pos[PRIM_JOINT_COUNT][3],
        double ends[PRIM_JOINT_COUNT][3])
{
    int parents[PRIM_JOINT_COUNT];
    double trans[PRIM_JOINT_COUNT][3], wrot[PRIM_JOINT_COUNT][4];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        parents[j] = prim_joint_parent(j);
        for (int k = 0; k < 3; k++)
            trans[j][k] = j == 0 ? clip->root[f * 3 + k] : clip->offsets[j][k];
    }
    prim__fk(PRIM_JOINT_COUNT, parents, &trans[0][0], &clip->rot[f * PRIM_JOINT_COUNT * 4],
             &wrot[0][0], &pos[0][0]);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        double e[3];
        prim__quat_rotate(e, wrot[j], clip->ends[j]);
        for (int k = 0; k < 3; k++)
            ends[j][k] = pos[j][k] + e[k];
    }
}

/* The synthetic clip (clip-fixture.h), its rotations made unit; deterministic. */
static struct prim_clip *
make_clip(size_t n_frames, double fps)
{
    struct prim_clip *clip = prim_test_synthetic_clip(n_frames, fps);
    for (size_t r = 0; r < n_frames * PRIM_JOINT_COUNT; r++)
        prim__quat_normalize(&clip->rot[r * 4]);
    /* Gimbal lock of Z-X-Y (X = 90 degrees) and the identity must survive too. */
    const double ax[3] = {1, 0, 0};
    prim__quat_from_axis_angle(&clip->rot[(0 * PRIM_JOINT_COUNT + 2) * 4], ax, 0.5 * PRIM_PI);
    prim__quat_identity(&clip->rot[(1 * PRIM_JOINT_COUNT + 3) * 4]);
    return clip;
}

static void
round_trip(double fps)
{
    char dir[PRIM_TEST_PATH_MAX];
    prim_test_temp_dir(dir, "bvh");
    char path[PRIM_TEST_PATH_MAX + 64], tmp[PRIM_TEST_PATH_MAX + 128];
    snprintf(path, sizeof(path), "%s/clip.bvh", dir);
    snprintf(tmp, sizeof(tmp), "%s/clip.bvh.tmp", dir);
    struct prim_clip *clip = make_clip(40, fps);
    struct prim_error err = {0};
    int rc = prim_clip_save_bvh(clip, path, &err);
    if (rc != 0)
        FAIL("%s: %s", err.path, err.text);
    ASSERT(access(tmp, F_OK) != 0);

    char *text;
    size_t len;
    ASSERT_EQ(prim__file_read(path, &text, &len, NULL), 0);
    ASSERT(memchr(text, '\r', len) == NULL);
    const char *head = "HIERARCHY\nROOT hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition "
                       "Yposition Zposition Zrotation Xrotation Yrotation\n\tJOINT spine\n\t{\n"
                       "\t\tOFFSET 0 0.1 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n";
    ASSERT(strncmp(text, head, strlen(head)) == 0);
    ASSERT(strstr(text, "\nMOTION\nFrames: 40\nFrame Time: ") != NULL);
    ASSERT(strstr(text, "-0 ") == NULL);

    struct prim_take *take = NULL;
    rc = prim__bvh_parse(path, text, len, &take, &err);
    if (rc != 0)
        FAIL("%s:%ld: %s", err.path, err.line, err.text);
    free(text);
    ASSERT_EQ(take->n_joints, PRIM_JOINT_COUNT);
    ASSERT_EQ(take->n_frames, 40);
    ASSERT_STR_EQ(take->units, "m");
    if (fps == floor(fps))
        ASSERT_NEAR(take->fps, fps, 0);
    else
        ASSERT_NEAR(take->fps, fps, 1e-7 * fps);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        ASSERT_STR_EQ(take->joints[j].name, prim_joint_name(j));
        ASSERT_EQ(take->joints[j].parent, prim_joint_parent(j));
        bool leaf = j == PRIM_JOINT_HEAD || j == PRIM_JOINT_L_WRIST ||
                    j == PRIM_JOINT_R_WRIST || j == PRIM_JOINT_L_ANKLE ||
                    j == PRIM_JOINT_R_ANKLE;
        ASSERT_EQ(take->joints[j].has_end, leaf);
    }
    double wrot[PRIM_JOINT_COUNT * 4], wpos[PRIM_JOINT_COUNT * 3], wend[PRIM_JOINT_COUNT * 3];
    double pos[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3];
    for (size_t f = 0; f < 40; f++) {
        prim__take_fk(take, f, wrot, wpos, wend);
        clip_fk(clip, f, pos, ends);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            for (int k = 0; k < 3; k++) {
                ASSERT_NEAR(wpos[j * 3 + k] * take->unit_m, pos[j][k], 1e-6);
                ASSERT_NEAR(wend[j * 3 + k] * take->unit_m, ends[j][k], 1e-6);
            }
    }
    prim_take_free(take);

    /* Failures: bad arguments, and a folder that does not exist (nothing is left behind). */
    ASSERT_EQ(prim_clip_save_bvh(NULL, path, &err), PRIM_EINVAL);
    ASSERT_EQ(prim_clip_save_bvh(clip, NULL, &err), PRIM_EINVAL);
    char missing[PRIM_TEST_PATH_MAX + 64];
    snprintf(missing, sizeof(missing), "%s/no/such/dir/clip.bvh", dir);
    ASSERT_EQ(prim_clip_save_bvh(clip, missing, &err), PRIM_EIO);
    ASSERT_STR_EQ(err.path, missing);
    ASSERT(strstr(err.text, "clip.bvh.tmp") != NULL);
    /* A directory in the way of the rename: EIO, the temporary file removed. */
    char blocked[PRIM_TEST_PATH_MAX + 64];
    snprintf(blocked, sizeof(blocked), "%s/blocked", dir);
    ASSERT_EQ(mkdir(blocked, 0700), 0);
    char inner[PRIM_TEST_PATH_MAX + 128];
    snprintf(inner, sizeof(inner), "%s/x", blocked);
    FILE *fp = fopen(inner, "w");
    ASSERT(fp != NULL);
    fclose(fp);
    ASSERT_EQ(prim_clip_save_bvh(clip, blocked, &err), PRIM_EIO);
    snprintf(tmp, sizeof(tmp), "%s.tmp", blocked);
    ASSERT(access(tmp, F_OK) != 0);
    remove(inner);
    remove(blocked);
    prim_clip_free(clip);
    remove(path);
    ASSERT_EQ(rmdir(dir), 0);
}

static void
test_writer(void)
{
    round_trip(30.0);
    round_trip(120.0);
    round_trip(29.97);
    round_trip(24.0);
}

int
main(void)
{
    RUN(test_valid_files);
    RUN(test_invalid_files);
    RUN(test_api);
    RUN(test_many_frames);
    RUN(test_numbers_like_strtod);
    RUN(test_writer);
    return 0;
}
