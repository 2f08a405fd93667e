/* SPDX-License-Identifier: MIT */
/*
 * test-segment-takes.c - cutting the real takes into actions (lib/import/segment.c): every
 * take under prim_test_mocap_dir() (exit 77, skipped, when there is none) keeps the
 * invariants of a segmentation (segment-check.h), and the takes the READMEs describe are cut
 * as they say. A table of every take's segmentation goes to stderr for review. The
 * segmenter's synthetic cases are tests/unit/lib/test-segment.c.
 */
#include <stdio.h>
#include <string.h>

#include "clip.h"
#include "harness.h"
#include "prim.h"
#include "private.h"
#include "segment-check.h"
#include "segment.h"

struct take_seg {
    char name[128];
    struct prim_clip *clip;
    struct prim__segmentation seg;
};

static bool
starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* One line a take: counts by type, stride and duration ranges of the gait cycles, reaches. */
static void
print_row(const struct take_seg *t)
{
    const struct prim__segmentation *s = &t->seg;
    double lmin = HUGE_VAL, lmax = 0.0, dmin = HUGE_VAL, dmax = 0.0;
    char reaches[160] = "";
    for (size_t i = 0; i < s->n_actions; i++) {
        const struct prim__action *a = &s->actions[i];
        if (a->type == PRIM__ACTION_REACH) {
            size_t len = strlen(reaches);
            if (len + 12 < sizeof(reaches))
                snprintf(reaches + len, sizeof(reaches) - len, "%s%.2f%c@%.2f", len ? " " : "",
                         a->reach_height_m, "LR"[a->hand], (double)a -> extreme / t -> clip -> fps);
            continue;
        }
        lmin = fmin(lmin, a->length_m);
        lmax = fmax(lmax, a->length_m);
        dmin = fmin(dmin, a->duration_s);
        dmax = fmax(dmax, a->duration_s);
    }
    char cycles[64] = "-";
    if (lmax > 0.0)
        snprintf(cycles, sizeof(cycles), "%.2f-%.2f m %.2f-%.2f s", lmin, lmax, dmin, dmax);
    fprintf(stderr, "%-40s %5zu %3.0f | %2zu %2zu %2zu %2zu %2zu | %-26s | %s%s%s\n", t->name,
            t->clip->n_frames, t->clip->fps, prim_test_count_actions(s, PRIM__ACTION_STEP),
            prim_test_count_actions(s, PRIM__ACTION_ADAPT),
            prim_test_count_actions(s, PRIM__ACTION_REACH),
            prim_test_count_actions(s, PRIM__ACTION_START),
            prim_test_count_actions(s, PRIM__ACTION_STOP), cycles, reaches,
            reaches[0] && s->note[0] ? "; " : "", s->note);
}

static void
load_take(struct take_seg *t, const char *path, const char *asf, const char *name)
{
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    if (prim_take_load(path, asf, &take, &err) != 0)
        FAIL("%s:%ld: %s", err.path, err.line, err.text);
    if (prim_clip_from_take(take, &t->clip, &err) != 0)
        FAIL("%s: %s", path, err.text);
    prim_take_free(take);
    snprintf(t->name, sizeof(t->name), "%s", name);
    prim_test_segment_ok(t->clip, &t->seg, name);
}

/* The BVH takes of mocap/folder, and its AMC takes with their actors' ASFs, into takes. */
static size_t
load_folder(const char *mocap, const char *folder, struct take_seg *takes, size_t at, size_t cap)
{
    char dir_path[PRIM_TEST_PATH_MAX];
    prim_test_path(dir_path, sizeof(dir_path), mocap, folder, "");
    static const char *const suffixes[] = {".bvh", ".amc"};
    for (size_t k = 0; k < PRIM_ARRAY_SIZE(suffixes); k++) {
        char **names = prim_test_list_files(dir_path, suffixes[k], PRIM_TEST_NAMES);
        for (size_t i = 0; names[i] != NULL; i++) {
            char path[PRIM_TEST_PATH_MAX + 256], asf[PRIM_TEST_PATH_MAX + 256];
            bool amc = strcmp(suffixes[k], ".amc") == 0;
            prim_test_path(path, sizeof(path), dir_path, names[i], "");
            if (amc)
                prim_test_asf_for(asf, sizeof(asf), dir_path, names[i]);
            ASSERT(at < cap);
            load_take(&takes[at++], path, amc ? asf : NULL, names[i]);
        }
        prim_test_free_names(names);
    }
    return at;
}

static int
cmp_take(const void *a, const void *b)
{
    return strcmp(((const struct take_seg *)a)->name, ((const struct take_seg *)b)->name);
}

static const struct take_seg *
find_take(const struct take_seg *takes, size_t n, const char *prefix)
{
    for (size_t i = 0; i < n; i++)
        if (starts_with(takes[i].name, prefix))
            return &takes[i];
    fprintf(stderr, "note: %s is not in the data, its check is skipped\n", prefix);
    return NULL;
}

/* The highest (dir +1) or lowest (-1) REACH of a take, NULL if none. */
static const struct prim__action *
extreme_reach(const struct take_seg *t, int dir)
{
    const struct prim__action *best = NULL;
    for (size_t i = 0; i < t->seg.n_actions; i++) {
        const struct prim__action *a = &t->seg.actions[i];
        if (a->type == PRIM__ACTION_REACH &&
            (best == NULL || dir * a->reach_height_m > dir * best->reach_height_m))
            best = a;
    }
    return best;
}

static void
check_cmu_walks(const struct take_seg *takes, size_t n)
{
    /* the CMU index: these trials are "walk"; 07_04, 07_05, 08_04 "slow walk", 08_05
     * "walk/stride", 08_07 "walk, exaggerated stride", 08_11 "slow walk/stride" */
    static const char *const walks[] = {"02_01", "02_02", "05_01", "06_01", "07_01", "07_02",
                                        "07_03", "07_06", "07_07", "07_08", "07_09", "07_11",
                                        "08_01", "08_02", "08_03", "08_06", "08_08", "08_10",
                                        "10_04", "12_01", "12_02", "12_03"};
    static const char *const slow[] = {"07_04", "07_05", "08_04", "08_05", "08_07", "08_11"};
    for (size_t w = 0; w < PRIM_ARRAY_SIZE(walks) + PRIM_ARRAY_SIZE(slow); w++) {
        bool normal = w < PRIM_ARRAY_SIZE(walks);
        const char *name = normal ? walks[w] : slow[w - PRIM_ARRAY_SIZE(walks)];
        const struct take_seg *t = find_take(takes, n, name);
        if (t == NULL)
            continue;
        size_t steps = prim_test_count_actions(&t->seg, PRIM__ACTION_STEP);
        if (steps < 1 || steps > 3)
            FAIL("%s: %zu STEP cycles, expected 1 to 3", name, steps);
        ASSERT_EQ(prim_test_count_actions(&t->seg, PRIM__ACTION_REACH) +
                      prim_test_count_actions(&t->seg, PRIM__ACTION_ADAPT),
                  0);
        /* normal walks: strides 1.0-1.8 m in 0.8-1.4 s, give or take (07_11 walks at 1.6 m/s
         * in 1.82 m strides, subject 12 at 0.8 m/s in 1.42 s cycles); slow walks up to 1.7 s,
         * the exaggerated strides up to 2.3 m */
        double lmax = normal ? 1.85 : 2.3, dmax = normal ? 1.45 : 1.7;
        for (size_t i = 0; i < t->seg.n_actions; i++) {
            const struct prim__action *a = &t->seg.actions[i];
            if (a->type != PRIM__ACTION_STEP)
                continue;
            if (!(a->length_m >= 1.0 && a->length_m <= lmax && a->duration_s >= 0.8 &&
                  a->duration_s <= dmax))
                FAIL("%s: a STEP of %.2f m in %.2f s", name, a->length_m, a->duration_s);
        }
    }
}

/*
 * HDM05 is used here for evaluation only: the shipped model never trains on it (it is CC
 * BY-SA). Its README's grabHighR table: right hand (end of rhand) above the floor, cm, and
 * when. That floor is the lowest toe-tip point over the take; in the takes that step in, the
 * toes dip at push-off up to 8 cm (actor bk) below where the feet stand, so there the README
 * is higher than the height above the standing floor by that much; elsewhere within 3.5 cm.
 */
static void
check_hdm_grabs(const struct take_seg *takes, size_t n)
{
    static const struct {
        const char *name;
        double cm, at_s;
        bool steps_in;
    } table[] = {
        {"HDM_bd_grabHighR_001", 165, 1.54, true},  {"HDM_bd_grabHighR_002", 166, 1.32, true},
        {"HDM_bd_grabHighR_003", 164, 0.71, false}, {"HDM_bd_grabHighR_004", 161, 0.65, false},
        {"HDM_bk_grabHighR_005", 185, 1.34, true},  {"HDM_bk_grabHighR_006", 180, 0.78, true},
        {"HDM_bk_grabHighR_007", 187, 1.47, true},  {"HDM_bk_grabHighR_008", 172, 0.88, false},
        {"HDM_bk_grabHighR_009", 172, 0.56, false}, {"HDM_bk_grabHighR_010", 173, 0.69, false},
        {"HDM_dg_grabHighR_011", 163, 1.38, false}, {"HDM_dg_grabHighR_012", 166, 1.43, true},
        {"HDM_dg_grabHighR_013", 164, 0.57, false}, {"HDM_dg_grabHighR_014", 162, 0.69, false},
        {"HDM_dg_grabHighR_015", 164, 0.89, false}, {"HDM_dg_grabHighR_016", 162, 0.73, false},
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(table); i++) {
        const struct take_seg *t = find_take(takes, n, table[i].name);
        if (t == NULL)
            continue;
        const struct prim__action *r = extreme_reach(t, +1);
        if (r == NULL)
            FAIL("%s: no REACH", table[i].name);
        ASSERT_EQ(r->hand, 1);
        double want = table[i].cm / 100.0, tol = table[i].steps_in ? 0.09 : 0.035;
        if (!(r->reach_height_m <= want + 0.01 && r->reach_height_m >= want - tol))
            FAIL("%s: REACH to %.3f m, README %.2f m", table[i].name, r->reach_height_m, want);
        /* the hand may hold at the top for half a second (dg 013): the README's moment lies
         * in the REACH, and the extreme near it or on that plateau */
        double fps = t->clip->fps;
        ASSERT((double)r->first / fps <= table[i].at_s && (double)r->last / fps >= table[i].at_s);
        ASSERT_NEAR((double)r->extreme / fps, table[i].at_s, 0.6);
    }
    /* depositFloorR: the right hand down to 0-17 cm (README), the take's lowest REACH */
    for (size_t i = 0; i < n; i++) {
        if (strstr(takes[i].name, "depositFloorR") == NULL)
            continue;
        const struct prim__action *r = extreme_reach(&takes[i], -1);
        if (r == NULL)
            FAIL("%s: no REACH", takes[i].name);
        ASSERT_EQ(r->hand, 1);
        if (!(r->reach_height_m < 0.17))
            FAIL("%s: REACH down to %.3f m", takes[i].name, r->reach_height_m);
    }
}

static void
check_accad(const struct take_seg *takes, size_t n)
{
    /* walks to a box on the floor: steps, the ADAPT step, then the REACH down (README: the
     * hand lowest at 5.0 s, 19 cm above the lowest foot point of the whole take; the floor
     * under the box is 5 cm higher than that, and the palm 2-8 cm lower than the hand joint) */
    const struct take_seg *t = find_take(takes, n, "Female1_B19_WalkToPickUpBox");
    if (t != NULL) {
        const struct prim__segmentation *s = &t->seg;
        ASSERT(s->n_actions >= 3);
        const struct prim__action *reach = &s->actions[s->n_actions - 1];
        const struct prim__action *adapt = &s->actions[s->n_actions - 2];
        ASSERT_EQ(reach->type, PRIM__ACTION_REACH);
        ASSERT_EQ(adapt->type, PRIM__ACTION_ADAPT);
        ASSERT_EQ(reach->first, adapt->last);
        ASSERT(prim_test_count_actions(s, PRIM__ACTION_STEP) >= 1);
        ASSERT_EQ(s->actions[0].type, PRIM__ACTION_STEP);
        ASSERT(reach->reach_height_m < 0.25);
        ASSERT_NEAR((double)reach->extreme / t->clip->fps, 5.0, 0.25);
        /* the paper's shortened adaptive step */
        ASSERT(adapt->length_m < s->actions[0].length_m);
    }
    /* from rest, and to rest */
    static const char *const starts[] = {"Female1_B01_StandToWalk", "Male1_B1_StandToWalk"};
    static const char *const stops[] = {"Female1_B02_WalkToStand.", "Female1_B02_WalkToStandT2",
                                        "Male1_B2_WalkToStand"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(starts) + PRIM_ARRAY_SIZE(stops); i++) {
        bool start = i < PRIM_ARRAY_SIZE(starts);
        const char *name = start ? starts[i] : stops[i - PRIM_ARRAY_SIZE(starts)];
        t = find_take(takes, n, name);
        if (t == NULL)
            continue;
        if (t->seg.n_actions == 0) {
            /* see Male1 in the report: its clips come out lying on their side */
            fprintf(stderr, "note: %s not cut: %s\n", name, t->seg.note);
            continue;
        }
        const struct prim__action *a = &t->seg.actions[start ? 0 : t->seg.n_actions - 1];
        ASSERT_EQ(a->type, start ? PRIM__ACTION_START : PRIM__ACTION_STOP);
    }
    /* turns: left is positive */
    static const struct {
        const char *name;
        double deg;
    } turns[] = {{"Female1_B09_WalkTurnLeft90", 90},   {"Female1_B10_WalkTurnLeft45", 45},
                 {"Female1_B11_WalkTurnLeft135", 135}, {"Female1_B12_WalkTurnRight90", -90},
                 {"Female1_B13_WalkTurnRight45", -45}, {"Female1_B14_WalkTurnRight135", -135}};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(turns); i++) {
        t = find_take(takes, n, turns[i].name);
        if (t == NULL)
            continue;
        double sum = 0.0;
        for (size_t k = 0; k < t->seg.n_actions; k++)
            sum += t->seg.actions[k].turn_rad;
        if (!(fabs(sum / PRIM_DEG - turns[i].deg) < 30.0))
            FAIL("%s: turns %.0f degrees over its cycles", turns[i].name, sum / PRIM_DEG);
    }
    /* the standing pick-ups and lifts are REACHes, no walking */
    static const char *const standing[] = {"Female1_A05_PickUpBox", "Female1_A06_LiftBox.",
                                           "Female1_A06_LiftBoxT2"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(standing); i++) {
        t = find_take(takes, n, standing[i]);
        if (t == NULL)
            continue;
        ASSERT(t->seg.n_actions >= 1);
        ASSERT_EQ(prim_test_count_actions(&t->seg, PRIM__ACTION_REACH), t->seg.n_actions);
    }
}

static void
check_cmu_reaches(const struct take_seg *takes, size_t n)
{
    /* "jump up to grab, reach for, tiptoe": several reaches to about 1.9-2 m */
    static const char *const names[] = {"13_10", "14_07", "14_08"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(names); i++) {
        const struct take_seg *t = find_take(takes, n, names[i]);
        if (t == NULL)
            continue;
        size_t reaches = prim_test_count_actions(&t->seg, PRIM__ACTION_REACH);
        if (reaches < 3)
            FAIL("%s: %zu REACHes", names[i], reaches);
        for (size_t k = 0; k < t->seg.n_actions; k++) {
            const struct prim__action *a = &t->seg.actions[k];
            if (a->type == PRIM__ACTION_REACH &&
                !(a->reach_height_m > 1.8 && a->reach_height_m < 2.15))
                FAIL("%s: a REACH to %.2f m", names[i], a->reach_height_m);
        }
    }
}

static void
test_real_takes(const char *mocap)
{
    enum { CAP = 512 };
    static struct take_seg takes[CAP];
    size_t n = 0;
    char **folders = prim_test_list_folders(mocap);
    for (size_t i = 0; folders[i] != NULL; i++)
        n = load_folder(mocap, folders[i], takes, n, CAP);
    prim_test_free_names(folders);
    ASSERT(n > 0);
    qsort(takes, n, sizeof(*takes), cmp_take);
    fprintf(stderr, "%-40s %5s %3s | %2s %2s %2s %2s %2s | %-26s | %s\n", "take", "frms", "Hz",
            "st", "ad", "re", "sa", "so", "gait cycles: length, time", "reaches: m hand@s; note");
    for (size_t i = 0; i < n; i++)
        print_row(&takes[i]);
    check_cmu_walks(takes, n);
    check_cmu_reaches(takes, n);
    check_accad(takes, n);
    check_hdm_grabs(takes, n);
    for (size_t i = 0; i < n; i++) {
        prim__segmentation_fini(&takes[i].seg);
        prim_clip_free(takes[i].clip);
    }
}
int
main(void)
{
    const char *mocap = prim_test_mocap_dir_or_skip();
    fprintf(stderr, "-- test_real_takes (%s)\n", mocap);
    test_real_takes(mocap);
    return 0;
}
