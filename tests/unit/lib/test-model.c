/* SPDX-License-Identifier: MIT */
/*
 * test-model.c - the model file: a model saved and loaded is the same model, saving is
 * deterministic, and a bad or truncated file is rejected with a message naming the field,
 * never a crash. The shipped models/default.json loads.
 */
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "harness.h"
#include "model.h"
#include "private.h"
#include "svr.h"

#define N 16
#define J 2

/* A small complete model built by hand. */
static struct prim_model *
make_model(void)
{
    struct prim_model *m = prim__model_new();
    ASSERT(m != NULL);
    m->n_samples = N;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        m->offsets[j][1] = j ? 0.1 * j : 0.0;
        m->ends[j][2] = 0.05;
    }
    const double heel[3] = {-0.003, -0.06, 0.03};
    for (int k = 0; k < 3; k++) {
        m->heels[0][k] = heel[k];
        m->heels[1][k] = k == 0 ? -heel[k] : heel[k];
    }
    m->omega_rad_s = 5.5;
    m->n_sources = J;
    m->sources = prim__calloc(J * N, sizeof(double));
    m->delays = prim__calloc(PRIM__SIGNALS * J, sizeof(double));
    for (size_t k = 0; k < N; k++) {
        m->sources[k] = cos(PRIM_TAU * (double)k / N) / sqrt(N / 2.0);
        m->sources[N + k] = sin(2 * PRIM_TAU * (double)k / N) / sqrt(N / 2.0);
    }
    for (size_t i = 0; i < PRIM__SIGNALS * J; i++)
        m->delays[i] = fmod(0.37 * (double)i, N);
    const double sv[6] = {1, 0, 0, 1, -1, 0}, coef[3] = {0.5, -0.25, 0.125};
    for (size_t j = 0; j < J; j++)
        ASSERT_EQ(prim__svr_from_parts(2.0 + (double)j, 0.01, 3, sv, coef, &m->svr[j]), 0);
    struct prim__action_model *a = &m->actions[PRIM__ACTION_STEP];
    size_t n_out = prim__action_outputs(J);
    a->present = true;
    a->n_sources = J;
    a->n_instances = 3;
    a->n_inputs = 2;
    a->defaults = prim__calloc(n_out, sizeof(double));
    a->contact = prim__calloc(2 * N, sizeof(double));
    for (size_t k = 0; k < N; k++) { /* the left foot down for the first half, the right after */
        a->contact[k] = k < N / 2 ? 1.0 : 0.0;
        a->contact[N + k] = k < N / 2 ? 0.0 : 0.75;
    }
    double x[6] = {1.2, 1.0, 1.4, 1.1, 1.3, 1.05}, *y = prim__calloc(3 * n_out, sizeof(double));
    for (size_t i = 0; i < 3 * n_out; i++)
        y[i] = 0.001 * (double)(i % 97);
    const double scale[2] = {10.0, 20.0};
    ASSERT_EQ(prim__lwlr_from_parts(x, y, 3, 2, n_out, scale, 0.5, 1e-6, &a->lwlr), 0);
    free(y);
    a->loo_rmse = 0.01;
    a->length_m[0] = 1.25;
    a->length_m[1] = 1.5;
    a->duration_s[0] = 1.0;
    a->duration_s[1] = 1.1;
    m->comfort_m = 0.55;
    m->reach_height_m = 0.9;
    m->n_pca = 1;
    m->pca = prim__calloc(N, sizeof(double));
    m->pca[0] = 1.0;
    m->provenance = prim__strdup("{\"takes\": [\"a.bvh\"]}");
    m->report = prim__strdup("{\"q\": 0.5}");
    return m;
}

/* make_model(), saved to a new temporary file whose name saved_model() writes into path. */
static struct prim_model *
saved_model(char path[PRIM_TEST_PATH_MAX])
{
    prim_test_temp_file(path, "model");
    struct prim_model *m = make_model();
    struct prim_error err = {0};
    ASSERT_EQ(prim_model_save(m, path, &err), 0);
    return m;
}

static void
test_round_trip(void)
{
    char path[PRIM_TEST_PATH_MAX];
    struct prim_model *m = saved_model(path);
    struct prim_error err = {0};
    struct prim_model *back = NULL;
    int rc = prim_model_load(path, &back, &err);
    if (rc != 0)
        FAIL("%s: %s", err.path, err.text);
    ASSERT_EQ(back->n_samples, N);
    ASSERT_EQ(back->n_sources, J);
    for (size_t i = 0; i < J * N; i++)
        ASSERT_NEAR(back->sources[i], m->sources[i], 0);
    for (size_t i = 0; i < PRIM__SIGNALS * J; i++)
        ASSERT_NEAR(back->delays[i], m->delays[i], 0);
    ASSERT_NEAR(prim__svr_predict(back->svr[1], 0.3, 0.8), prim__svr_predict(m->svr[1], 0.3, 0.8),
                0);
    ASSERT(back->actions[PRIM__ACTION_STEP].present);
    ASSERT(!back->actions[PRIM__ACTION_REACH].present);
    size_t n_out = prim__action_outputs(J);
    double q[2] = {1.25, 1.02}, y1[300], y2[300];
    ASSERT(n_out <= 300);
    ASSERT_EQ(prim__lwlr_eval(&m->actions[PRIM__ACTION_STEP].lwlr, q, y1), 0);
    ASSERT_EQ(prim__lwlr_eval(&back->actions[PRIM__ACTION_STEP].lwlr, q, y2), 0);
    for (size_t i = 0; i < n_out; i++)
        ASSERT_NEAR(y1[i], y2[i], 0);
    ASSERT_NEAR(back->comfort_m, 0.55, 0);
    ASSERT_NEAR(back->offsets[3][1], m->offsets[3][1], 0);
    double heels[2][3];
    prim_model_heels(back, heels);
    for (int f = 0; f < 2; f++)
        for (int k = 0; k < 3; k++)
            ASSERT_NEAR(heels[f][k], m->heels[f][k], 0);
    const double *contact = back->actions[PRIM__ACTION_STEP].contact;
    ASSERT(contact != NULL);
    for (size_t k = 0; k < 2 * N; k++)
        ASSERT_NEAR(contact[k], m->actions[PRIM__ACTION_STEP].contact[k], 0);

    /* Saved again, the loaded model is the same file, byte for byte. */
    char again[sizeof(path) + 4];
    snprintf(again, sizeof(again), "%s.2", path);
    ASSERT_EQ(prim_model_save(back, again, &err), 0);
    size_t la, lb;
    char *a = prim_test_read_file(path, &la), *b = prim_test_read_file(again, &lb);
    ASSERT_EQ(la, lb);
    ASSERT(memcmp(a, b, la) == 0);

    /* References: the model lives until the last one goes. */
    ASSERT(prim_model_ref(back) == back);
    prim_model_unref(back);
    ASSERT_EQ(back->n_samples, N);
    prim_model_unref(back);
    prim_model_unref(m);
    free(a);
    free(b);
    unlink(path);
    unlink(again);
}

/* The saved text with `from` replaced by `to` once, parsed: the status and message. */
static int
parse_edit(const char *text, const char *from, const char *to, struct prim_error *err)
{
    const char *at = strstr(text, from);
    if (at == NULL)
        FAIL("the saved model has no \"%s\"", from);
    size_t n = strlen(text) - strlen(from) + strlen(to);
    char *edited = malloc(n + 1);
    size_t head = (size_t)(at - text);
    memcpy(edited, text, head);
    memcpy(edited + head, to, strlen(to));
    strcpy(edited + head + strlen(to), at + strlen(from));
    struct prim_model *m = NULL;
    memset(err, 0, sizeof(*err));
    int rc = prim__model_parse("edited.json", edited, n, &m, err);
    prim_model_unref(m);
    free(edited);
    return rc;
}

static void
test_bad_files(void)
{
    char path[PRIM_TEST_PATH_MAX];
    prim_model_unref(saved_model(path));
    size_t len;
    char *text = prim_test_read_file(path, &len);
    struct prim_error err;
    const struct {
        const char *from, *to;
        int status;
        const char *says;
    } cases[] = {
        {"\"version\": 1", "\"version\": 2", PRIM_EVERSION, "version"},
        {"\"prim-model\"", "\"other\"", PRIM_EFORMAT, "format"},
        {"\"samples\": 16", "\"samples\": 3", PRIM_ERANGE, "samples"},
        {"\"samples\": 16", "\"samples\": \"16\"", PRIM_EFORMAT, "samples"},
        {"\"omega_rad_s\": 5.5", "\"omega_rad_s\": -1", PRIM_ERANGE, "oscillator.omega_rad_s"},
        {"\"comfort_m\": 0.55", "\"comfort\": 0.55", PRIM_EFORMAT, "comfort_m"},
        {"\"gamma\": 2.0", "\"gamma\": 0", PRIM_ERANGE, "sources[0].svr.gamma"},
        {"\"name\": \"neck\"", "\"name\": \"nek\"", PRIM_EFORMAT, "skeleton.joints[3]"},
        {"\"step\"", "\"hop\"", PRIM_EFORMAT, "actions.hop"},
        {"\"bandwidth\": 0.5", "\"bandwidth\": null", PRIM_EFORMAT, "actions.step.lwlr.bandwidth"},
        {"\"delays\": [\n  0.0,", "\"delays\": [\n  \"x\",", PRIM_EFORMAT, "delays"},
        {"\"delays\": [\n  0.0,", "\"delays\": [\n  99.0,", PRIM_ERANGE, "delays"},
        {"\"delays\": [\n  0.0,", "\"delays\": [\n", PRIM_EFORMAT, "delays"},
        {"\"length_m\": [\n    1.25,", "\"length_m\": [\n", PRIM_EFORMAT, "actions.step.length_m"},
        {"\"instances\": 3", "\"instances\": 3, \"instances\": 4", PRIM_EFORMAT, "duplicate"},
        {"{", "[", PRIM_EFORMAT, ""},
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(cases); i++) {
        int rc = parse_edit(text, cases[i].from, cases[i].to, &err);
        if (rc != cases[i].status || strstr(err.text, cases[i].says) == NULL)
            FAIL("case %zu (%s -> %s): status %d \"%s\", expected %d naming \"%s\"", i,
                 cases[i].from, cases[i].to, rc, err.text, cases[i].status, cases[i].says);
    }
    /* Truncated anywhere: rejected, with a line number from the JSON parser. */
    for (size_t cut = 0; cut < len; cut += len / 97 + 1) {
        struct prim_model *mm = NULL;
        memset(&err, 0, sizeof(err));
        ASSERT_EQ(prim__model_parse("cut.json", text, cut, &mm, &err), PRIM_EFORMAT);
        ASSERT(mm == NULL && err.text[0] != '\0');
    }
    free(text);
    unlink(path);
}

static void
test_default_model_loads(void)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/models/default.json", PRIM_SOURCE_ROOT);
    struct prim_model *m = NULL;
    struct prim_error err = {0};
    if (prim_model_load(path, &m, &err) != 0)
        FAIL("%s: %s", err.path, err.text);
    ASSERT(m->n_sources >= 3);
    ASSERT(m->actions[PRIM__ACTION_STEP].present);
    /* The heel learned from the data: under the ankle and behind the toe, as on a foot. */
    double heels[2][3];
    prim_model_heels(m, heels);
    for (int f = 0; f < 2; f++) {
        int ankle = f == 0 ? PRIM_JOINT_L_ANKLE : PRIM_JOINT_R_ANKLE;
        ASSERT(heels[f][1] < -0.03 && heels[f][1] > -0.12);
        ASSERT(heels[f][2] < m->ends[ankle][2]);
    }
    ASSERT_NEAR(heels[0][0], -heels[1][0], 1e-12);
    /* The contacts learned from the data: in a normal step the left foot is down from its
     * heel strike, at the cycle's start, and the right one at its end. */
    const double *c = m->actions[PRIM__ACTION_STEP].contact;
    ASSERT(c != NULL);
    ASSERT(c[0] > 0.9 && c[m->n_samples + m->n_samples - 1] > 0.9);
    ASSERT(c[m->n_samples * 3 / 4] < 0.1 && c[m->n_samples + m->n_samples / 4] < 0.1);
    prim_model_unref(m);
}

/* A model written before heels and contacts were learned loads: its heels the ankles
 * themselves, no contacts. */
static void
test_model_without_heels(void)
{
    char path[PRIM_TEST_PATH_MAX];
    struct prim_model *m = saved_model(path);
    struct prim_error err = {0};
    size_t len;
    char *text = prim_test_read_file(path, &len);
    /* Every "heel" and "contact": [...] member gone, with the comma before it, as in the
     * files before. */
    static const char *const members[] = {"\"heel\"", "\"contact\""};
    for (size_t i = 0; i < 2; i++)
        for (char *h; (h = strstr(text, members[i])) != NULL;) {
            char *comma = h, *end = strchr(h, ']');
            while (comma > text && *comma != ',')
                comma--;
            ASSERT(*comma == ',' && end != NULL);
            memmove(comma, end + 1, strlen(end + 1) + 1);
        }
    ASSERT(strstr(text, "heel") == NULL && strstr(text, "\"contact\"") == NULL);
    struct prim_model *old = NULL;
    if (prim__model_parse(path, text, strlen(text), &old, &err) != 0)
        FAIL("%s: %s", err.path, err.text);
    double heels[2][3];
    prim_model_heels(old, heels);
    for (int f = 0; f < 2; f++)
        for (int k = 0; k < 3; k++)
            ASSERT_NEAR(heels[f][k], 0.0, 0);
    const struct prim__action_model *step = &old->actions[PRIM__ACTION_STEP];
    ASSERT(step->present && step->contact == NULL);
    prim_model_unref(old);
    prim_model_unref(m);
    free(text);
    unlink(path);
}

int
main(void)
{
    RUN(test_round_trip);
    RUN(test_bad_files);
    RUN(test_default_model_loads);
    RUN(test_model_without_heels);
    return 0;
}
