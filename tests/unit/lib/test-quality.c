/* SPDX-License-Identifier: MIT */
/*
 * test-quality.c - prim_eval (lib/model/quality.c, `prim eval`) on real takes.
 *
 * A take and its mirror image score the same: the model learns every gait cycle from left
 * heel strike to left heel strike and every standing reach with the right hand, so eval must
 * see each action in that frame too, whichever foot or hand the take uses. The mirror is made
 * here from quaternions (each joint takes its other-side twin's rotation, (x, y, z, w) ->
 * (x, -y, -z, w), x -> -x for positions), not with lib/import/signals.c's mirror of the signals.
 *
 * A known answer: a model trained on one take alone reconstructs that take, in eval, with
 * exactly the in-sample Q training reports for it (chosen.all.q_train): the same sources,
 * delays and re-fitted weights on the same actions. The take used starts its cycles on the
 * right foot and reaches with the left hand, so every action is mirrored in training.
 *
 * Skips (77) without the motion capture.
 */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "clip.h"
#include "harness.h"
#include "prim.h"

#define MIRROR_TOL 0.002 /* Q of a take against its mirror's */
#define KNOWN_TOL 1e-6   /* eval's Q against training's own, the same sums in another order */

static const char *mocap;
static char tmp_dir[PRIM_TEST_PATH_MAX];

/* The joint on the other side, by the contract's names (l_ and r_), itself for the trunk. */
static int
other_side(int j)
{
    const char *name = prim_joint_name(j);
    if (name[0] != 'l' && name[0] != 'r')
        return j;
    if (name[1] != '_')
        return j;
    for (int k = 0; k < PRIM_JOINT_COUNT; k++) {
        const char *o = prim_joint_name(k);
        if (o[0] != name[0] && (o[0] == 'l' || o[0] == 'r') && strcmp(o + 1, name + 1) == 0)
            return k;
    }
    FAIL("%s has no joint on the other side", name);
}

/* The mirror image of a clip across the plane x = 0 (its sagittal plane at rest). */
static struct prim_clip *
mirror_clip(const struct prim_clip *c)
{
    struct prim_clip *m = prim__clip_new(c->n_frames, c->fps);
    ASSERT(m != NULL);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int o = other_side(j);
        for (int k = 0; k < 3; k++) {
            double sign = k == 0 ? -1.0 : 1.0;
            m->offsets[j][k] = sign * c->offsets[o][k];
            m->ends[j][k] = sign * c->ends[o][k];
        }
        snprintf(m->source[j], sizeof(m->source[j]), "%s", prim_joint_name(j));
    }
    for (size_t f = 0; f < c->n_frames; f++) {
        const double *r = &c->root[f * 3];
        double *mr = &m->root[f * 3];
        mr[0] = -r[0];
        mr[1] = r[1];
        mr[2] = r[2];
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            const double *q = &c->rot[(f * PRIM_JOINT_COUNT + (size_t)other_side(j)) * 4];
            double *mq = &m->rot[(f * PRIM_JOINT_COUNT + (size_t)j) * 4];
            mq[0] = q[0];
            mq[1] = -q[1];
            mq[2] = -q[2];
            mq[3] = q[3];
        }
    }
    return m;
}

/* Writes the mirror image of the take at path to out (BVH). */
static void
write_mirror(const char *path, const char *out)
{
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    struct prim_error err = {0};
    if (prim_take_load(path, NULL, &take, &err) != 0 || prim_clip_from_take(take, &clip, &err))
        FAIL("%s: %s", path, err.text);
    struct prim_clip *m = mirror_clip(clip);
    if (prim_clip_save_bvh(m, out, &err) != 0)
        FAIL("%s: %s", out, err.text);
    prim_clip_free(m);
    prim_clip_free(clip);
    prim_take_free(take);
}

struct score {
    double q, q_pca;
    size_t actions;
};

static struct score
eval(const struct prim_model *model, const char *path)
{
    struct score s;
    struct prim_error err = {0};
    if (prim_eval(model, path, NULL, &s.q, &s.q_pca, &s.actions, &err) != 0)
        FAIL("%s: %s", path, err.text);
    return s;
}

/* Takes that start on either foot and reach with either hand. */
static const char *const takes[] = {
    "cmu-daz/12_01.bvh",                             /* right-foot cycles */
    "cmu-daz/12_02.bvh",                             /* left-foot cycles */
    "accad-female1/Female1_B03_Walk1.bvh",           /* left */
    "accad-male1/Male1_B20_WalkWithBox.bvh",         /* right */
    "accad-female1/Female1_B19_WalkToPickUpBox.bvh", /* right, reach with the right hand */
    "accad-male1/Male1_B24_WalkToCrouch.bvh",        /* right, reach with the left hand */
    "cmu-daz/14_08.bvh",                             /* reaches with both hands */
};

static void
test_mirror_same_q(void)
{
    /* Any model: one the test trains on the ACCAD takes (32 samples an action). */
    struct prim_model *model = prim_test_trained_model(32);
    double worst = 0.0;
    fprintf(stderr, "   %-46s %7s %7s %7s %7s\n", "take (model trained here)", "Q", "mirror", "PCA",
            "mirror");
    for (size_t i = 0; i < sizeof(takes) / sizeof(takes[0]); i++) {
        char path[4096], out[PRIM_TEST_PATH_MAX + 64];
        snprintf(path, sizeof(path), "%s/%s", mocap, takes[i]);
        snprintf(out, sizeof(out), "%s/mirror.bvh", tmp_dir);
        write_mirror(path, out);
        struct score a = eval(model, path), b = eval(model, out);
        unlink(out);
        fprintf(stderr, "   %-46s %7.4f %7.4f %7.4f %7.4f\n", takes[i], a.q, b.q, a.q_pca, b.q_pca);
        ASSERT_EQ(a.actions, b.actions);
        /* PCA is blind to the mirror (a signed permutation of the signals): this checks the
         * mirror image itself, and the mirror tolerance is what its BVH round trip costs. */
        ASSERT_NEAR(a.q_pca, b.q_pca, MIRROR_TOL);
        worst = fmax(worst, fabs(a.q - b.q));
    }
    fprintf(stderr, "   largest |Q - Q mirror| %.5f (tolerance %.3f)\n", worst, MIRROR_TOL);
    ASSERT(worst <= MIRROR_TOL);
    prim_model_unref(model);
}

static double
report_number(const char *report, const char *section, const char *key)
{
    json_error_t jerr;
    json_t *doc = json_loads(report, 0, &jerr);
    if (doc == NULL)
        FAIL("report: %s", jerr.text);
    json_t *v = json_object_get(json_object_get(json_object_get(doc, "chosen"), section), key);
    if (!json_is_number(v))
        FAIL("report: chosen.%s.%s is not a number", section, key);
    double x = json_number_value(v);
    json_decref(doc);
    return x;
}

static void
test_known_answer(void)
{
    const char *name = "accad-male1/Male1_B24_WalkToCrouch.bvh";
    char path[4096], out[PRIM_TEST_PATH_MAX + 64];
    snprintf(path, sizeof(path), "%s/%s", mocap, name);
    struct prim_train_take take = {path, NULL, name, "accad-Male1", "CC BY 3.0"};
    struct prim_train_options opt = PRIM_TRAIN_OPTIONS_INIT;
    opt.takes = &take;
    opt.n_takes = 1;
    struct prim_model *model = NULL;
    char *report = NULL;
    struct prim_error err = {0};
    if (prim_train(&opt, &model, &report, &err) != 0)
        FAIL("train on %s: %s", name, err.text);
    double q_train = report_number(report, "all", "q_train");
    double instances = report_number(report, "all", "instances");
    free(report);
    struct score s = eval(model, path);
    fprintf(stderr, "   %s, a model of it alone: in-sample Q %.6f, eval %.6f (%zu actions)\n", name,
            q_train, s.q, s.actions);
    ASSERT_EQ(s.actions, (size_t)instances);
    ASSERT_NEAR(s.q, q_train, KNOWN_TOL);
    /* Its mirror, cut with the other foot and hand, is the same trials to the model. */
    snprintf(out, sizeof(out), "%s/mirror.bvh", tmp_dir);
    write_mirror(path, out);
    struct score m = eval(model, out);
    unlink(out);
    fprintf(stderr, "   its mirror: eval %.6f\n", m.q);
    ASSERT_NEAR(m.q, q_train, MIRROR_TOL);
    prim_model_unref(model);
}

int
main(void)
{
    mocap = prim_test_mocap_dir_or_skip();
    prim_test_temp_dir(tmp_dir, "eval");
    RUN(test_mirror_same_q);
    RUN(test_known_answer);
    rmdir(tmp_dir);
    return 0;
}
