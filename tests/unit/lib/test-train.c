/* SPDX-License-Identifier: MIT */
/*
 * test-train.c - the learning pipeline (lib/model/train.c), on takes the test writes itself:
 * the synthetic actor's walks, and its walk that stops and reaches (walker.h), saved as BVH.
 *
 * Bad options are refused with PRIM_EINVAL and a message saying what is wrong; a take that
 * cannot be read fails with its import error naming the file (the first in the order given,
 * in any batch of the import), and takes with too few gait cycles with PRIM_ERANGE saying how
 * many there were; on failure nothing is written. Three takes train a model (16 samples an
 * action) whose figures are the takes' by construction: the oscillator runs at the walks' mean
 * cycle, the skeleton and the heels are the actor's, the actions and their instances are those
 * the segmenter cut, three sources from the steps and two from the adaptive step, the reach
 * height the hand's; its provenance and report say what it learned from and how; progress
 * comes for every stage; the model saves, loads back and saves to the same bytes; trained again
 * with the same options it is the same file.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "clip.h"
#include <stdint.h>

#include "harness.h"
#include "model.h"
#include "prim.h"
#include "private.h"
#include "segment.h"
#include "walker.h"

#define SAMPLES 16 /* the least prim_train() takes: the cheapest model */

static char dir[PRIM_TEST_PATH_MAX];

/* Room for dir/NAME, NAME a file the test writes. */
#define FILE_PATH_MAX (PRIM_TEST_PATH_MAX + 64)

static void
save(struct prim_clip *clip, const char *name)
{
    struct prim_error err;
    char path[FILE_PATH_MAX];
    prim_test_path(path, sizeof(path), dir, name, "");
    if (prim_clip_save_bvh(clip, path, &err) != 0)
        FAIL("%s: %s", err.path, err.text);
}

/* ---- the takes ------------------------------------------------------------------------ */

/* Two walks of other strides and cadences, so that the steps' lengths and durations spread as
 * real ones do, and the walk that stops and reaches; by two actors, so that cross-validation
 * has actors to leave out. */
static const struct {
    const char *file, *actor;
    double fps, stride_m, period_s; /* 0: the walk that stops and reaches */
} synthetic[] = {
    {"walk-a.bvh", "synthetic-a", 30.0, 1.0, 1.0},
    {"walk-b.bvh", "synthetic-b", 30.0, 1.1, 1.05},
    {"stop-reach.bvh", "synthetic-b", 60.0, 0.0, 0.0},
};
#define N_SYNTHETIC PRIM_ARRAY_SIZE(synthetic)

static struct prim_clip *clips[N_SYNTHETIC];
static char take_paths[N_SYNTHETIC][FILE_PATH_MAX];
static struct prim_train_take takes[N_SYNTHETIC];

static void
write_takes(void)
{
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        clips[i] = synthetic[i].stride_m > 0.0
                       ? prim_test_walk(synthetic[i].fps, 4.0, synthetic[i].stride_m,
                                        synthetic[i].period_s, NULL)
                       : prim_test_walk_stop_reach(synthetic[i].fps, NULL);
        save(clips[i], synthetic[i].file);
        prim_test_path(take_paths[i], sizeof(take_paths[i]), dir, synthetic[i].file, "");
        takes[i] = (struct prim_train_take){take_paths[i], NULL, synthetic[i].file,
                                            synthetic[i].actor, "made by tests/walker.c"};
    }
    /* Standing still, and a walk of one gait cycle: nothing, and too little, to learn. */
    struct prim_test_foot_plan still[2] = {
        {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {HUGE_VAL}},
        {.n = 1, .z = {0.0}, .land = {-1.0}, .lift = {HUGE_VAL}}};
    struct prim_clip *c = prim_test_actor_new(120, 30.0);
    for (size_t f = 0; f < 120; f++)
        prim_test_actor_pose(c, f, 0.0, still, 0.0);
    save(c, "stand.bvh");
    prim_clip_free(c);
    c = prim_test_walk(30.0, 1.9, 1.0, 1.0, NULL);
    save(c, "one-cycle.bvh");
    prim_clip_free(c);
    char broken[FILE_PATH_MAX];
    prim_test_path(broken, sizeof(broken), dir, "broken.bvh", "");
    FILE *f = fopen(broken, "w");
    ASSERT(f != NULL);
    fputs("HIERARCHY\nROOT hips\n{\n\tOFFSET 0 0 oops\n", f);
    ASSERT(fclose(f) == 0);
}

/* A take as training reads it: the BVH file, retargeted. */
static struct prim_clip *
read_take(const char *path)
{
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    struct prim_error err;
    if (prim_take_load(path, NULL, &take, &err) != 0 || prim_clip_from_take(take, &clip, &err) != 0)
        FAIL("%s: %s", path, err.text);
    prim_take_free(take);
    return clip;
}

/* What the segmenter cuts the takes into: gait cycles and their mean duration, reaches. */
struct expected {
    size_t counts[PRIM__ACTION_TYPES];
    double cycle_s;        /* mean STEP duration */
    double reach_height_m; /* the one reach's */
    double comfort_m;      /* hips at its start to the wrist at its extreme, horizontal */
    double offsets[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3]; /* the actor's, retargeted */
};

static void
expect(struct expected *e)
{
    memset(e, 0, sizeof(*e));
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        struct prim_clip *clip = read_take(take_paths[i]);
        struct prim__segmentation seg;
        ASSERT_EQ(prim__segment_clip(clip, &seg), 0);
        for (size_t k = 0; k < seg.n_actions; k++) {
            const struct prim__action *a = &seg.actions[k];
            e->counts[a->type]++;
            if (a->type == PRIM__ACTION_STEP)
                e->cycle_s += a->duration_s;
            if (a->type == PRIM__ACTION_REACH) {
                double pos[PRIM_JOINT_COUNT][3], root[3], rot[PRIM_JOINT_COUNT][4];
                ASSERT_EQ(prim_clip_positions(clip, a->extreme, pos), 0);
                ASSERT_EQ(prim_clip_pose(clip, a->first, root, rot), 0);
                const double *wrist = pos[a->hand == 0 ? PRIM_JOINT_L_WRIST : PRIM_JOINT_R_WRIST];
                e->reach_height_m = a->reach_height_m;
                e->comfort_m = hypot(wrist[0] - root[0], wrist[2] - root[2]);
            }
        }
        prim__segmentation_fini(&seg);
        if (i == 0) {
            prim_clip_offsets(clip, e->offsets);
            memcpy(e->ends, clip->ends, sizeof(e->ends));
        }
        prim_clip_free(clip);
    }
    e->cycle_s /= (double)e->counts[PRIM__ACTION_STEP];
    fprintf(stderr,
            "   the takes: %zu steps of %.3f s on average, %zu adaptive, %zu reach to %.3f m\n",
            e->counts[PRIM__ACTION_STEP], e->cycle_s, e->counts[PRIM__ACTION_ADAPT],
            e->counts[PRIM__ACTION_REACH], e->reach_height_m);
    /* by construction: the walks' cycles, the reach to the right hand's top */
    ASSERT(e->counts[PRIM__ACTION_STEP] >= 6 && e->counts[PRIM__ACTION_ADAPT] == 1 &&
           e->counts[PRIM__ACTION_REACH] == 1);
    ASSERT(e->cycle_s > 1.0 - 0.05 && e->cycle_s < PRIM_TEST_PERIOD_S + 0.05);
    size_t top_frame;
    ASSERT_NEAR(e->reach_height_m, prim_test_right_hand_top(clips[N_SYNTHETIC - 1], &top_frame),
                0.01);
}

/* ---- failures ------------------------------------------------------------------------- */

/* A model pointer and a report pointer that must come back as they went in. */
static struct prim_model *const untouched_model = (struct prim_model *)(uintptr_t)0x1;
static char *const untouched_report = (char *)(uintptr_t)0x2;

static int
train_fails(const struct prim_train_options *opt, struct prim_error *err)
{
    struct prim_model *m = untouched_model;
    char *report = untouched_report;
    memset(err, 0, sizeof(*err));
    int rc = prim_train(opt, &m, &report, err);
    ASSERT(rc != 0);
    ASSERT(m == untouched_model && report == untouched_report);
    ASSERT(strchr(err->text, '\n') == NULL);
    fprintf(stderr, "   %s: %s%s%s\n", prim_strerror(rc), err->path, err->path[0] ? ": " : "",
            err->text);
    return rc;
}

/* Training on opt's first n_takes fails with status, naming path (NULL: no check of it). */
static void
expect_failure(struct prim_train_options *opt, size_t n_takes, int status, const char *path,
               struct prim_error *err)
{
    opt->n_takes = n_takes;
    ASSERT_EQ(train_fails(opt, err), status);
    if (path != NULL)
        ASSERT_STR_EQ(err->path, path);
}

static void
test_bad_options(void)
{
    struct prim_error err;
    struct prim_train_options opt = PRIM_TRAIN_OPTIONS_INIT;
    opt.takes = takes;
    opt.n_takes = N_SYNTHETIC;
    opt.samples = SAMPLES;
    ASSERT_EQ(train_fails(NULL, &err), PRIM_EINVAL);
    ASSERT_STR_EQ(err.text, "expected at least one take to train on");
    struct prim_train_options none = opt;
    none.n_takes = 0;
    ASSERT_EQ(train_fails(&none, &err), PRIM_EINVAL);
    ASSERT_STR_EQ(err.text, "expected at least one take to train on");
    none = opt;
    none.takes = NULL;
    ASSERT_EQ(train_fails(&none, &err), PRIM_EINVAL);
    ASSERT_STR_EQ(err.text, "expected at least one take to train on");
    ASSERT_EQ(prim_train(&opt, NULL, NULL, &err), PRIM_EINVAL);
    /* 16 to 1024 samples an action; 0 means the default */
    static const size_t bad[] = {1, 15, 1025, 100000};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(bad); i++) {
        struct prim_train_options o = opt;
        o.samples = bad[i];
        char want[128];
        snprintf(want, sizeof(want), "samples: expected 16 to 1024, found %zu", bad[i]);
        ASSERT_EQ(train_fails(&o, &err), PRIM_EINVAL);
        ASSERT_STR_EQ(err.text, want);
    }
    /* The struct carries its size (prim.h), and the provenance holds the seed as a JSON
     * integer. */
    struct prim_train_options unsized = opt;
    unsized.size = 0;
    ASSERT_EQ(train_fails(&unsized, &err), PRIM_EINVAL);
    ASSERT(strstr(err.text, "PRIM_TRAIN_OPTIONS_INIT") != NULL);
    struct prim_train_options big_seed = opt;
    big_seed.seed = (unsigned long)INT64_MAX + 1UL;
    ASSERT_EQ(train_fails(&big_seed, &err), PRIM_EINVAL);
    ASSERT(strstr(err.text, "seed: expected 0 to 9223372036854775807") != NULL);
    /* A NULL error sink is allowed. */
    struct prim_model *m = untouched_model;
    ASSERT_EQ(prim_train(NULL, &m, NULL, NULL), PRIM_EINVAL);
    ASSERT(m == untouched_model);
}

static void
test_bad_takes(void)
{
    struct prim_error err;
    struct prim_train_take t[17];
    struct prim_train_options opt = PRIM_TRAIN_OPTIONS_INIT;
    opt.takes = t;
    opt.samples = SAMPLES;
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(t); i++)
        t[i] = takes[0];

    /* A file that is not there: its own error, naming it. */
    char missing[FILE_PATH_MAX], missing2[FILE_PATH_MAX];
    prim_test_path(missing, sizeof(missing), dir, "missing.bvh", "");
    prim_test_path(missing2, sizeof(missing2), dir, "missing-too.bvh", "");
    t[1].path = missing;
    expect_failure(&opt, 2, PRIM_EIO, missing, &err);
    /* Of two, the first in the order given, whichever thread read it. */
    t[0].path = missing2;
    expect_failure(&opt, 2, PRIM_EIO, missing2, &err);
    t[0] = t[1] = takes[0];
    /* The last of 17, in the second batch of the import. */
    t[16].path = missing;
    expect_failure(&opt, 17, PRIM_EIO, missing, &err);
    t[16] = takes[0];

    /* A take that is not BVH: the parser's error, its file and line. */
    char broken[FILE_PATH_MAX];
    prim_test_path(broken, sizeof(broken), dir, "broken.bvh", "");
    t[1].path = broken;
    expect_failure(&opt, 2, PRIM_EFORMAT, broken, &err);
    ASSERT_EQ(err.line, 4);

    /* Nothing to learn from, or too little: how many gait cycles there were. */
    char stand[FILE_PATH_MAX], one_cycle[FILE_PATH_MAX];
    prim_test_path(stand, sizeof(stand), dir, "stand.bvh", "");
    prim_test_path(one_cycle, sizeof(one_cycle), dir, "one-cycle.bvh", "");
    t[0].path = stand;
    expect_failure(&opt, 1, PRIM_ERANGE, NULL, &err);
    ASSERT_STR_EQ(err.text, "expected normal steps from at least two gait cycles, found 0");
    t[0].path = one_cycle;
    expect_failure(&opt, 1, PRIM_ERANGE, NULL, &err);
    ASSERT_STR_EQ(err.text, "expected normal steps from at least two gait cycles, found 1");
}

/* ---- a model -------------------------------------------------------------------------- */

/* Progress as it came: every call's stage and counts. */
#define MAX_CALLS 4096
static struct {
    size_t n;
    char stage[MAX_CALLS][40];
    char detail[MAX_CALLS][64];
    size_t done[MAX_CALLS], total[MAX_CALLS];
    bool overflow;
} calls;

static void
on_progress(void *ctx, const char *stage, const char *detail, size_t done, size_t total)
{
    ASSERT(ctx == &calls);
    if (calls.n == MAX_CALLS) {
        calls.overflow = true;
        return;
    }
    snprintf(calls.stage[calls.n], sizeof(calls.stage[0]), "%s", stage);
    snprintf(calls.detail[calls.n], sizeof(calls.detail[0]), "%s", detail);
    calls.done[calls.n] = done;
    calls.total[calls.n] = total;
    calls.n++;
}

static size_t
calls_of(const char *stage)
{
    size_t n = 0;
    for (size_t i = 0; i < calls.n; i++)
        n += strcmp(calls.stage[i], stage) == 0;
    return n;
}

static void
check_progress(size_t n_sources)
{
    ASSERT(!calls.overflow && calls.n > 0);
    for (size_t i = 0; i < calls.n; i++)
        if (!(calls.done[i] <= calls.total[i]))
            FAIL("progress %zu: %s %s %zu of %zu", i, calls.stage[i], calls.detail[i],
                 calls.done[i], calls.total[i]);
    /* The import first, take by take, and its end, before anything else. */
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        ASSERT_STR_EQ(calls.stage[i], "import");
        ASSERT_EQ(calls.total[i], N_SYNTHETIC);
    }
    ASSERT_STR_EQ(calls.stage[N_SYNTHETIC], "import");
    ASSERT_STR_EQ(calls.detail[N_SYNTHETIC], "done");
    ASSERT_EQ(calls.done[N_SYNTHETIC], N_SYNTHETIC);
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        bool seen = false;
        for (size_t k = 0; k < N_SYNTHETIC; k++)
            seen |= strcmp(calls.detail[k], synthetic[i].file) == 0;
        if (!seen)
            FAIL("no progress for importing %s", synthetic[i].file);
    }
    ASSERT_EQ(calls_of("import"), N_SYNTHETIC + 1);
    ASSERT_EQ(calls_of("demix"), 1);
    ASSERT_EQ(calls_of("svr"), n_sources);               /* one a source */
    ASSERT_EQ(calls_of("lwlr"), PRIM__ACTION_TYPES - 1); /* one an action type */
    ASSERT(calls_of("cross-validation") > 0);
}

static void
check_model(const struct prim_model *m, const struct expected *e)
{
    /* Three sources from the steps, two more from what is left of the adaptive step. */
    ASSERT_EQ(m->n_samples, SAMPLES);
    ASSERT_EQ(m->n_sources, 5);
    for (size_t j = 0; j < m->n_sources; j++)
        ASSERT(m->svr[j] != NULL);
    /* The oscillator runs one period a gait cycle. */
    ASSERT_NEAR(m->omega_rad_s, PRIM_TAU / e->cycle_s, 1e-9 * m->omega_rad_s);
    /* Every action type the data has, with its instances; the adaptive step reaches with the
     * hand on the side of the foot that closes, which the map leaves out (train.c). */
    ASSERT(!m->actions[PRIM__ACTION_START].present && !m->actions[PRIM__ACTION_STOP].present);
    ASSERT(m->actions[PRIM__ACTION_STEP].present && m->actions[PRIM__ACTION_REACH].present);
    ASSERT(!m->actions[PRIM__ACTION_ADAPT].present);
    ASSERT_EQ(m->actions[PRIM__ACTION_STEP].n_instances, e->counts[PRIM__ACTION_STEP]);
    ASSERT_EQ(m->actions[PRIM__ACTION_REACH].n_instances, e->counts[PRIM__ACTION_REACH]);
    ASSERT_EQ(m->actions[PRIM__ACTION_STEP].n_sources, 3);
    ASSERT_EQ(m->actions[PRIM__ACTION_REACH].n_sources, 5);
    /* The steps' lengths span the walks' strides. */
    const double *len = m->actions[PRIM__ACTION_STEP].length_m;
    ASSERT_NEAR(len[0], 1.0, 0.03);
    ASSERT_NEAR(len[1], PRIM_TEST_STRIDE_M, 0.03);
    /* The reach: its height, the only one and so the typical one, and its comfort distance. */
    double range[2];
    ASSERT_NEAR(prim_model_reach_height_m(m, range), e->reach_height_m, 1e-12);
    ASSERT_NEAR(range[0], e->reach_height_m, 1e-12);
    ASSERT_NEAR(range[1], e->reach_height_m, 1e-12);
    ASSERT_NEAR(prim_model_comfort_m(m), e->comfort_m, 1e-9);
    /* The skeleton and the heels are the actor's: it is symmetric, so the mean made symmetric
     * is itself; its heels are under the ankles, 8 cm down, standing flat. */
    double offsets[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3];
    prim_model_skeleton(m, offsets, ends);
    for (int j = 1; j < PRIM_JOINT_COUNT; j++)
        for (int k = 0; k < 3; k++) {
            ASSERT_NEAR(offsets[j][k], e->offsets[j][k], 1e-9);
            ASSERT_NEAR(ends[j][k], e->ends[j][k], 1e-9);
        }
    ASSERT_NEAR(offsets[PRIM_JOINT_L_KNEE][1], -0.45, 1e-6); /* walker.c's thigh */
    /* The heel is where the foot meets the floor under the ankle standing flat: walker.c puts
     * the ankle 8 cm up and the toe 14 cm ahead of it on the floor. */
    double heels[2][3];
    prim_model_heels(m, heels);
    for (int foot = 0; foot < 2; foot++) {
        const double *toe = ends[foot == 0 ? PRIM_JOINT_L_ANKLE : PRIM_JOINT_R_ANKLE];
        double h[3] = {heels[foot][0], heels[foot][1], heels[foot][2]};
        ASSERT_NEAR(sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]), 0.08, 2e-3);
        ASSERT_NEAR(hypot(hypot(toe[0] - h[0], toe[1] - h[1]), toe[2] - h[2]), 0.14, 2e-3);
    }
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(heels[0][k], (k == 0 ? -1.0 : 1.0) * heels[1][k], 1e-12);
}

static void
check_provenance(const struct prim_model *m, const char *report)
{
    const char *prov = prim_model_provenance_json(m);
    ASSERT(prov != NULL && prim_model_report_json(m) != NULL);
    ASSERT(strstr(prov, "\"tool\": \"prim train\"") != NULL);
    ASSERT(strstr(prov, "\"arguments\": \"--the \\\"test\\\"\"") != NULL);
    ASSERT(strstr(prov, "\"samples\": 16") != NULL);
    ASSERT(strstr(prov, "\"seed\": 7") != NULL);
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        char want[256];
        snprintf(want, sizeof(want),
                 "{\"file\": \"%s\", \"actor\": \"%s\", \"licence\": \"made by tests/walker.c\"}",
                 synthetic[i].file, synthetic[i].actor);
        if (strstr(prov, want) == NULL)
            FAIL("the provenance lacks %s: %s", want, prov);
    }
    /* The report says what each take gave, and (unlike the model's) how long it took. */
    ASSERT(report != NULL);
    ASSERT(strstr(report, "\"samples\": 16") != NULL);
    ASSERT(strstr(report, "\"seconds\"") != NULL);
    ASSERT(strstr(prim_model_report_json(m), "\"seconds\"") == NULL);
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        char want[64];
        snprintf(want, sizeof(want), "\"file\": \"%s\"", synthetic[i].file);
        ASSERT(strstr(report, want) != NULL);
    }
}

static void
test_train(void)
{
    struct expected e;
    expect(&e);
    struct prim_train_options opt = PRIM_TRAIN_OPTIONS_INIT;
    opt.takes = takes;
    opt.n_takes = N_SYNTHETIC;
    opt.samples = SAMPLES;
    opt.seed = 7;
    opt.arguments = "--the \"test\"";
    opt.progress = on_progress;
    opt.progress_ctx = &calls;
    struct prim_model *m = NULL, *loaded = NULL;
    char *report = NULL;
    struct prim_error err = {0};
    double t0 = prim_test_seconds();
    int rc = prim_train(&opt, &m, &report, &err);
    if (rc != 0)
        FAIL("%s: %s: %s", prim_strerror(rc), err.path, err.text);
    fprintf(stderr, "   trained in %.1f s\n", prim_test_seconds() - t0);
    check_progress(m->n_sources);
    check_model(m, &e);
    check_provenance(m, report);
    prim_free(report);

    /* Saved, it loads; the model loaded is the model trained, saved again to the same bytes. */
    char first[FILE_PATH_MAX], again[FILE_PATH_MAX];
    prim_test_path(first, sizeof(first), dir, "model.json", "");
    prim_test_path(again, sizeof(again), dir, "again.json", "");
    if (prim_model_save(m, first, &err) != 0)
        FAIL("%s: %s", err.path, err.text);
    if (prim_model_load(first, &loaded, &err) != 0)
        FAIL("the model trained does not load: %s: line %ld: %s", err.path, err.line, err.text);
    check_model(loaded, &e);
    ASSERT_EQ(prim_model_save(loaded, again, &err), 0);
    size_t len_a, len_b;
    char *a = prim_test_read_file(first, &len_a), *b = prim_test_read_file(again, &len_b);
    ASSERT(len_a == len_b && memcmp(a, b, len_a) == 0);
    free(b);
    prim_model_unref(loaded);
    prim_model_unref(m);

    /* The same options again, without progress, make the same file, bit for bit. */
    opt.progress = NULL;
    opt.progress_ctx = NULL;
    m = NULL;
    ASSERT_EQ(prim_train(&opt, &m, NULL, &err), 0);
    ASSERT_EQ(prim_model_save(m, again, &err), 0);
    b = prim_test_read_file(again, &len_b);
    if (!(len_a == len_b && memcmp(a, b, len_a) == 0))
        FAIL("trained twice with the same options: %zu and %zu bytes that differ", len_a, len_b);
    free(a);
    free(b);
    prim_model_unref(m);
    remove(first);
    remove(again);
}

int
main(void)
{
    prim_test_temp_dir(dir, "train");
    write_takes();
    RUN(test_bad_options);
    RUN(test_bad_takes);
    RUN(test_train);
    static const char *const written[] = {"stand.bvh", "one-cycle.bvh", "broken.bvh"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(written); i++) {
        char path[FILE_PATH_MAX];
        prim_test_path(path, sizeof(path), dir, written[i], "");
        remove(path);
    }
    for (size_t i = 0; i < N_SYNTHETIC; i++) {
        remove(take_paths[i]);
        prim_clip_free(clips[i]);
    }
    ASSERT_EQ(rmdir(dir), 0);
    return 0;
}
