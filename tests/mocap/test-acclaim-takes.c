/* SPDX-License-Identifier: MIT */
/*
 * test-acclaim-takes.c - the Acclaim ASF/AMC importer on the real HDM05 takes under
 * prim_test_mocap_dir()/hdm05-cut (exit 77, skipped, when they are absent): each loads with
 * its actor's ASF, has the README's 31 joints, 120 fps and frame count, and physical figures
 * that only come out right when the rotation conventions are: the right hand's extreme height
 * above the clip's floor, its time, the root's path, head and root heights. The importer's
 * synthetic cases are tests/unit/lib/test-acclaim.c.
 */
#include <stdbool.h>

#include "harness.h"
#include "take-check.h"
#include "private.h"
#include "take.h"

/* ---- small helpers -------------------------------------------------------------------- */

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
        feet[i] = prim_test_take_joint(take, foot_names[i]);
    int rh = prim_test_take_joint(take, "rhand"), lh = prim_test_take_joint(take, "lhand");
    int hd = prim_test_take_joint(take, "head");
    double floor = HUGE_VAL;
    for (size_t f = 0; f < nf; f++) {
        prim_test_take_fk(take, f, pos, end);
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
    char asf[4096], amc[4096];
    prim_test_asf_for(asf, sizeof(asf), dir, file);
    prim_test_path(amc, sizeof(amc), dir, file, "");
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__acclaim_load(asf, amc, &take, &err);
    if (rc != 0)
        FAIL("%s: %s (%s:%ld: %s)", file, prim_strerror(rc), err.path, err.line, err.text);
    return take;
}

/* What measure() found of a take of the README's table, all[] in the table's order. */
static const struct measures *
measured(const struct measures *all, const char *file)
{
    const struct hdm_row *row = hdm_row(file);
    ASSERT(row != NULL);
    return &all[row - hdm_rows];
}

static int
test_hdm05(void)
{
    const char *mocap = prim_test_mocap_dir_or_skip();
    char dir[4096];
    snprintf(dir, sizeof(dir), "%s/hdm05-cut", mocap);
    char **files = prim_test_list_files(dir, ".amc", PRIM_TEST_NAMES); /* and .AMC */
    size_t n = 0;
    while (files[n] != NULL)
        n++;
    if (n == 0) {
        fprintf(stderr, "skip: no AMC files in %s\n", dir);
        return PRIM_TEST_SKIP;
    }
    size_t checked = 0;
    struct measures all[PRIM_ARRAY_SIZE(hdm_rows)];
    double t0 = prim_test_seconds();
    for (size_t i = 0; i < n; i++) {
        const char *file = files[i];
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
        all[row - hdm_rows] = m;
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
    fprintf(stderr, "  %zu takes loaded and measured in %.2f s\n", n, prim_test_seconds() - t0);
    ASSERT_EQ(checked, PRIM_ARRAY_SIZE(hdm_rows));

    /*
     * The brief's physical checks, in the README's words. bd grabHighR 001: the right hand
     * (end of rhand) peaks at about 165 cm near 1.54 s while the left hand stays low and the
     * head is at bd's standing 162 cm; bk reaches higher (185 cm); a floor deposit brings the
     * right hand within 10 cm of the floor while the head drops well below standing. The
     * right hand's heights and times are the table's, held above to a centimetre and 20 ms;
     * here the rest of the body.
     */
    const struct measures *m = measured(all, "HDM_bd_grabHighR_001_120.amc");
    ASSERT(m->lhand_max_cm < 100.0);
    ASSERT_NEAR(m->head_median_cm, 162.0, 3.0);
    ASSERT_NEAR(m->root_median_cm, 96.5, 2.0);
    m = measured(all, "HDM_bd_grabHighR_003_120.amc");
    ASSERT_NEAR(m->head_median_cm, 162.0, 3.0);
    m = measured(all, "HDM_bk_grabHighR_005_120.amc");
    ASSERT_NEAR(m->head_median_cm, 183.0, 3.0);
    ASSERT_NEAR(m->root_median_cm, 114.0, 3.0);
    m = measured(all, "HDM_dg_depositFloorR_015_120.amc");
    ASSERT(m->head_median_cm < 150.0);

    prim_test_free_names(files);
    return 0;
}
int
main(void)
{
    fprintf(stderr, "-- test_hdm05\n");
    return test_hdm05();
}
