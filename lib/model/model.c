/* SPDX-License-Identifier: MIT */
/*
 * model.c - the model file: JSON through jansson, versioned, every field checked on load.
 *
 * Layout (version 1; numbers in SI units, arrays flat in the layouts model.h documents):
 *   format "prim-model", version 1, samples N,
 *   skeleton.joints[17] {name, parent, offset[3], end[3]},
 *   oscillator.omega_rad_s,
 *   sources[J] {values[N], svr {gamma, rho, sv[2 n_sv], coef[n_sv]}}, delays[51 J],
 *   actions.{step,adapt,reach,start,stop} {sources, instances, inputs[], defaults[],
 *     contact[2 N] (optional: each foot on the floor, by sample),
 *     length_m[2], duration_s[2], reach_height_m[2], lwlr {x, y, scale, bandwidth, ridge,
 *     loo_rmse}},
 *   comfort_m, reach_height_m, pca {components, values[k N]}, provenance {...}, report {...}.
 * Saving is deterministic (insertion order, 17 significant digits), so a model trained twice
 * from the same takes with the same arguments is the same file, byte for byte.
 */
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "private.h"

/* ---- Lifetime ------------------------------------------------------------------------- */

struct prim_model *
prim__model_new(void)
{
    struct prim_model *m = prim__calloc(1, sizeof(*m));
    if (m != NULL)
        m->refs = 1;
    return m;
}

static void
model_free(struct prim_model *m)
{
    free(m->sources);
    free(m->delays);
    for (size_t j = 0; j < PRIM__MODEL_MAX_SOURCES; j++)
        prim__svr_free(m->svr[j]);
    for (int t = 0; t < PRIM__ACTION_TYPES; t++) {
        free(m->actions[t].defaults);
        free(m->actions[t].contact);
        prim__lwlr_fini(&m->actions[t].lwlr);
    }
    free(m->pca);
    free(m->provenance);
    free(m->report);
    prim__runtime_free(m->runtime);
    free(m);
}

struct prim_model *
prim_model_ref(struct prim_model *model)
{
    if (model != NULL)
        __atomic_add_fetch(&model->refs, 1, __ATOMIC_RELAXED);
    return model;
}

void
prim_model_unref(struct prim_model *model)
{
    if (model != NULL && __atomic_sub_fetch(&model->refs, 1, __ATOMIC_ACQ_REL) == 0)
        model_free(model);
}

double
prim_model_comfort_m(const struct prim_model *model)
{
    return model->comfort_m;
}

double
prim_model_reach_height_m(const struct prim_model *model, double range_m[2])
{
    if (range_m != NULL) {
        const struct prim__action_model *a = &model->actions[PRIM__ACTION_REACH];
        range_m[0] = a->present ? a->reach_height_m[0] : model->reach_height_m;
        range_m[1] = a->present ? a->reach_height_m[1] : model->reach_height_m;
    }
    return model->reach_height_m;
}

const char *
prim_model_provenance_json(const struct prim_model *model)
{
    return model->provenance;
}

const char *
prim_model_report_json(const struct prim_model *model)
{
    return model->report;
}

void
prim_model_skeleton(const struct prim_model *model, double offsets_m[PRIM_JOINT_COUNT][3],
                    double ends_m[PRIM_JOINT_COUNT][3])
{
    memcpy(offsets_m, model->offsets, sizeof(model->offsets));
    memcpy(ends_m, model->ends, sizeof(model->ends));
}

void
prim_model_heels(const struct prim_model *model, double heels_m[2][3])
{
    memcpy(heels_m, model->heels, sizeof(model->heels));
}

/* ---- Saving --------------------------------------------------------------------------- */

static json_t *
numbers(const double *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a != NULL && i < n; i++)
        json_array_append_new(a, json_real(v[i]));
    return a;
}

static json_t *
svr_dump(const struct prim__svr *svr)
{
    struct prim__svr_parts p = prim__svr_parts(svr);
    return json_pack("{s:f, s:f, s:o, s:o}", "gamma", p.gamma, "rho", p.rho, "sv",
                     numbers(p.sv_xy, 2 * p.n_sv), "coef", numbers(p.coef, p.n_sv));
}

/* The name of LWLR input i of an action type: the third is the target's height for the reach
 * and the step before it, the turn for the gait cycles. */
static const char *
input_name(enum prim__action_type type, size_t i)
{
    static const char *const names[] = {"length_m", "duration_s"};
    if (i < 2)
        return names[i];
    return type == PRIM__ACTION_ADAPT || type == PRIM__ACTION_REACH ? "reach_height_m"
                                                                    : "turn_rad";
}

static json_t *
action_dump(enum prim__action_type type, const struct prim__action_model *a, size_t n_samples)
{
    size_t n_out = prim__action_outputs(a->n_sources);
    const struct prim__lwlr *l = &a->lwlr;
    json_t *inputs = json_array();
    for (size_t i = 0; i < a->n_inputs; i++)
        json_array_append_new(inputs, json_string(input_name(type, i)));
    /* One instance has no leave-one-out error: null. */
    json_t *loo = isfinite(a->loo_rmse) ? json_real(a->loo_rmse) : json_null();
    json_t *lwlr = json_pack("{s:o, s:o, s:o, s:f, s:f, s:o}", "x", numbers(l->x, l->n * l->d_in),
                             "y", numbers(l->y, l->n * l->d_out), "scale",
                             numbers(l->scale, l->d_in), "bandwidth", l->bandwidth, "ridge",
                             l->ridge, "loo_rmse", loo);
    json_t *action = json_pack(
        "{s:I, s:I, s:o, s:o, s:o, s:o, s:o, s:o}", "sources", (json_int_t)a->n_sources,
        "instances", (json_int_t)a->n_instances, "inputs", inputs, "defaults",
        numbers(a->defaults, n_out), "length_m", numbers(a->length_m, 2), "duration_s",
        numbers(a->duration_s, 2), "reach_height_m", numbers(a->reach_height_m, 2), "lwlr", lwlr);
    if (a->contact != NULL)
        json_object_set_new(action, "contact", numbers(a->contact, 2 * n_samples));
    return action;
}

static json_t *
text_or_null(const char *json_text)
{
    if (json_text == NULL)
        return json_null();
    json_t *v = json_loads(json_text, JSON_DECODE_ANY, NULL);
    return v ? v : json_null();
}

/* 0 for the left ankle, 1 for the right, -1 for any other joint: the joints with a heel. */
static int
ankle_foot(int joint)
{
    return joint == PRIM_JOINT_L_ANKLE ? 0 : joint == PRIM_JOINT_R_ANKLE ? 1 : -1;
}

static json_t *
model_dump(const struct prim_model *m)
{
    json_t *joints = json_array();
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int p = prim_joint_parent(j);
        json_t *joint = json_pack("{s:s, s:o, s:o, s:o}", "name", prim_joint_name(j), "parent",
                                  p < 0 ? json_null() : json_string(prim_joint_name(p)), "offset",
                                  numbers(m->offsets[j], 3), "end", numbers(m->ends[j], 3));
        int foot = ankle_foot(j);
        if (foot >= 0)
            json_object_set_new(joint, "heel", numbers(m->heels[foot], 3));
        json_array_append_new(joints, joint);
    }
    json_t *sources = json_array();
    for (size_t j = 0; j < m->n_sources; j++)
        json_array_append_new(sources,
                              json_pack("{s:o, s:o}", "values",
                                        numbers(&m->sources[j * m->n_samples], m->n_samples),
                                        "svr", svr_dump(m->svr[j])));
    json_t *actions = json_object();
    for (int t = 1; t < PRIM__ACTION_TYPES; t++)
        if (m->actions[t].present)
            json_object_set_new(actions, prim__action_name(t),
                                action_dump((enum prim__action_type)t, &m->actions[t], m->n_samples));
    return json_pack(
        "{s:s, s:i, s:I, s:{s:o}, s:{s:f}, s:o, s:o, s:o, s:f, s:f, s:{s:I, s:o}, s:o, s:o}",
        "format", PRIM__MODEL_FORMAT, "version", PRIM__MODEL_VERSION, "samples",
        (json_int_t)m->n_samples, "skeleton", "joints", joints, "oscillator", "omega_rad_s",
        m->omega_rad_s, "sources", sources, "delays",
        numbers(m->delays, PRIM__SIGNALS * m->n_sources), "actions", actions, "comfort_m",
        m->comfort_m, "reach_height_m", m->reach_height_m, "pca", "components",
        (json_int_t)m->n_pca, "values", numbers(m->pca, m->n_pca * m->n_samples), "provenance",
        text_or_null(m->provenance), "report", text_or_null(m->report));
}

/* Atomically (PATH.tmp then rename); deterministic: the same model gives the same bytes. */
static int
model_save(const struct prim_model *model, const char *path, struct prim_error *err)
{
    if (model == NULL || path == NULL)
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a model and a file name");
    json_t *doc = model_dump(model);
    if (doc == NULL)
        return prim__error(err, PRIM_ENOMEM, path, 0, "cannot build the model document");
    char tmp[4096];
    int rc = 0;
    if (snprintf(tmp, sizeof(tmp), "%s.tmp", path) >= (int)sizeof(tmp)) {
        rc = prim__error(err, PRIM_EINVAL, path, 0, "path too long");
        goto out;
    }
    if (json_dump_file(doc, tmp, JSON_INDENT(1) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17)) !=
            0 ||
        rename(tmp, path) != 0) {
        remove(tmp);
        rc = prim__error(err, PRIM_EIO, path, 0, "cannot write the model file");
    }
out:
    json_decref(doc);
    return rc;
}

int
prim_model_save(const struct prim_model *model, const char *path, struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, model_save(model, path, err), path);
}

/* ---- Loading -------------------------------------------------------------------------- */

/* Where in the document a check is, for messages: "actions.step.lwlr". */
struct where {
    const char *name;
    struct prim_error *err;
};

static int PRIM_PRINTF(4, 5)
bad(const struct where *w, int status, const char *field, const char *fmt, ...)
{
    char text[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof(text), fmt, ap);
    va_end(ap);
    return prim__error(w->err, status, w->name, 0, "field \"%s\": %s", field, text);
}

#define FIELD_MAX 128

/* Member key of obj in *out; field receives its dotted name ("parent.key") for messages. */
static int
get_field(const struct where *w, json_t *obj, const char *parent, const char *key,
          char field[FIELD_MAX], json_t **out)
{
    snprintf(field, FIELD_MAX, "%s%s%s", parent, parent[0] ? "." : "", key);
    json_t *v = json_is_object(obj) ? json_object_get(obj, key) : NULL;
    *out = v; /* NULL when missing, so that no caller reads an unset pointer */
    if (v == NULL)
        return bad(w, PRIM_EFORMAT, field, "missing");
    return 0;
}

static int
get_member(const struct where *w, json_t *obj, const char *parent, const char *key, json_t **out)
{
    char field[FIELD_MAX];
    return get_field(w, obj, parent, key, field, out);
}

static int
get_number(const struct where *w, json_t *obj, const char *parent, const char *key, double lo,
           double hi, double *out)
{
    json_t *v;
    char field[FIELD_MAX];
    int rc = get_field(w, obj, parent, key, field, &v);
    if (rc != 0)
        return rc;
    if (!json_is_number(v))
        return bad(w, PRIM_EFORMAT, field, "expected a number");
    double x = json_number_value(v);
    if (!isfinite(x))
        return bad(w, PRIM_ENUMERIC, field, "not a finite number");
    if (x < lo || x > hi)
        return bad(w, PRIM_ERANGE, field, "%g is outside [%g, %g]", x, lo, hi);
    *out = x;
    return 0;
}

static int
get_size(const struct where *w, json_t *obj, const char *parent, const char *key, size_t lo,
         size_t hi, size_t *out)
{
    json_t *v;
    char field[FIELD_MAX];
    int rc = get_field(w, obj, parent, key, field, &v);
    if (rc != 0)
        return rc;
    if (!json_is_integer(v))
        return bad(w, PRIM_EFORMAT, field, "expected an integer");
    json_int_t x = json_integer_value(v);
    if (x < (json_int_t)lo || x > (json_int_t)hi)
        return bad(w, PRIM_ERANGE, field, "%lld is outside [%zu, %zu]", (long long)x, lo, hi);
    *out = (size_t)x;
    return 0;
}

/*
 * Exactly n finite numbers in [lo, hi] into a new array (*out owned by the caller) or, when
 * dst is not NULL, into dst.
 */
static int
get_numbers(const struct where *w, json_t *obj, const char *parent, const char *key, size_t n,
            double lo, double hi, double *dst, double **out)
{
    json_t *v;
    char field[FIELD_MAX];
    int rc = get_field(w, obj, parent, key, field, &v);
    if (rc != 0)
        return rc;
    if (!json_is_array(v))
        return bad(w, PRIM_EFORMAT, field, "expected an array of %zu numbers", n);
    if (json_array_size(v) != n)
        return bad(w, PRIM_EFORMAT, field, "expected %zu numbers, found %zu", n,
                   json_array_size(v));
    double *a = dst ? dst : prim__reallocarray(NULL, n, sizeof(double));
    if (a == NULL)
        return PRIM_ENOMEM;
    for (size_t i = 0; i < n; i++) {
        json_t *e = json_array_get(v, i);
        double x = json_is_number(e) ? json_number_value(e) : (double)NAN;
        rc = !json_is_number(e) ? bad(w, PRIM_EFORMAT, field, "element %zu is not a number", i)
             : !isfinite(x)     ? bad(w, PRIM_ENUMERIC, field, "element %zu is not finite", i)
             : (x < lo || x > hi)
                 ? bad(w, PRIM_ERANGE, field, "element %zu, %g, is outside [%g, %g]", i, x, lo,
                       hi)
                 : 0;
        if (rc != 0) {
            if (dst == NULL)
                free(a);
            return rc;
        }
        a[i] = x;
    }
    if (out != NULL)
        *out = a;
    return 0;
}

/* Limits that no sane model exceeds; they keep a hostile file from asking for gigabytes. */
#define MAX_SAMPLES 4096
#define MAX_SV 100000
#define MAX_LWLR_SAMPLES 100000
#define BIG 1e6

static int
load_skeleton(const struct where *w, json_t *doc, struct prim_model *m)
{
    json_t *joints;
    json_t *skel;
    int rc = get_member(w, doc, "", "skeleton", &skel);
    if (rc == 0)
        rc = get_member(w, skel, "skeleton", "joints", &joints);
    if (rc != 0)
        return rc;
    if (!json_is_array(joints) || json_array_size(joints) != PRIM_JOINT_COUNT)
        return bad(w, PRIM_EFORMAT, "skeleton.joints", "expected the %d contract joints",
                   PRIM_JOINT_COUNT);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        json_t *jt = json_array_get(joints, (size_t)j);
        char parent[64];
        snprintf(parent, sizeof(parent), "skeleton.joints[%d]", j);
        json_t *name = json_is_object(jt) ? json_object_get(jt, "name") : NULL;
        if (!json_is_string(name) || strcmp(json_string_value(name), prim_joint_name(j)) != 0)
            return bad(w, PRIM_EFORMAT, parent, "expected joint \"%s\"", prim_joint_name(j));
        rc = get_numbers(w, jt, parent, "offset", 3, -10, 10, m->offsets[j], NULL);
        if (rc == 0)
            rc = get_numbers(w, jt, parent, "end", 3, -10, 10, m->ends[j], NULL);
        /* Models before the heel was learned have none: their heel is the ankle itself. */
        int foot = ankle_foot(j);
        if (rc == 0 && foot >= 0 && json_object_get(jt, "heel") != NULL)
            rc = get_numbers(w, jt, parent, "heel", 3, -1, 1, m->heels[foot], NULL);
        if (rc != 0)
            return rc;
    }
    return 0;
}

static int
load_sources(const struct where *w, json_t *doc, struct prim_model *m)
{
    json_t *sources;
    int rc = get_member(w, doc, "", "sources", &sources);
    if (rc != 0)
        return rc;
    if (!json_is_array(sources) || json_array_size(sources) > PRIM__MODEL_MAX_SOURCES)
        return bad(w, PRIM_EFORMAT, "sources", "expected an array of at most %d sources",
                   PRIM__MODEL_MAX_SOURCES);
    m->n_sources = json_array_size(sources);
    m->sources = prim__calloc2(m->n_sources, m->n_samples, sizeof(double));
    if (m->sources == NULL)
        return PRIM_ENOMEM;
    for (size_t j = 0; j < m->n_sources; j++) {
        json_t *s = json_array_get(sources, j), *svr;
        char parent[64];
        snprintf(parent, sizeof(parent), "sources[%zu]", j);
        rc = get_numbers(w, s, parent, "values", m->n_samples, -BIG, BIG,
                         &m->sources[j * m->n_samples], NULL);
        if (rc == 0)
            rc = get_member(w, s, parent, "svr", &svr);
        if (rc != 0)
            return rc;
        strncat(parent, ".svr", sizeof(parent) - strlen(parent) - 1);
        double gamma, rho;
        json_t *sv;
        rc = get_number(w, svr, parent, "gamma", 1e-12, BIG, &gamma);
        if (rc == 0)
            rc = get_number(w, svr, parent, "rho", -BIG, BIG, &rho);
        if (rc == 0)
            rc = get_member(w, svr, parent, "sv", &sv);
        if (rc != 0)
            return rc;
        size_t n_sv = json_is_array(sv) ? json_array_size(sv) / 2 : 0;
        if (n_sv == 0 || n_sv > MAX_SV)
            return bad(w, PRIM_EFORMAT, parent, "expected 1 to %d support vectors", MAX_SV);
        double *xy = NULL, *coef = NULL;
        rc = get_numbers(w, svr, parent, "sv", 2 * n_sv, -BIG, BIG, NULL, &xy);
        if (rc == 0)
            rc = get_numbers(w, svr, parent, "coef", n_sv, -BIG, BIG, NULL, &coef);
        if (rc == 0)
            rc = prim__svr_from_parts(gamma, rho, n_sv, xy, coef, &m->svr[j]);
        free(xy);
        free(coef);
        if (rc != 0)
            return rc;
    }
    return get_numbers(w, doc, "", "delays", PRIM__SIGNALS * m->n_sources, 0.0,
                       (double)m->n_samples, NULL, &m->delays);
}

static int
load_action(const struct where *w, json_t *obj, const char *parent, enum prim__action_type type,
            size_t model_sources, size_t n_samples, struct prim__action_model *a)
{
    int rc = get_size(w, obj, parent, "sources", 0, model_sources, &a->n_sources);
    if (rc == 0)
        rc = get_size(w, obj, parent, "instances", 1, 1000000, &a->n_instances);
    json_t *inputs, *lwlr;
    if (rc == 0)
        rc = get_member(w, obj, parent, "inputs", &inputs);
    if (rc != 0)
        return rc;
    a->n_inputs = json_is_array(inputs) ? json_array_size(inputs) : 0;
    if (a->n_inputs < 1 || a->n_inputs > PRIM__LWLR_MAX_IN)
        return bad(w, PRIM_EFORMAT, parent, "expected 1 to %d LWLR inputs", PRIM__LWLR_MAX_IN);
    for (size_t i = 0; i < a->n_inputs; i++) {
        json_t *e = json_array_get(inputs, i);
        const char *name = input_name(type, i);
        if (!json_is_string(e) || strcmp(json_string_value(e), name) != 0)
            return bad(w, PRIM_EFORMAT, parent, "input %zu: expected \"%s\"", i, name);
    }
    size_t n_out = prim__action_outputs(a->n_sources);
    rc = get_numbers(w, obj, parent, "defaults", n_out, -BIG, BIG, NULL, &a->defaults);
    /* Models before the contacts were learned have none: the agent goes by the pose alone. */
    if (rc == 0 && json_object_get(obj, "contact") != NULL)
        rc = get_numbers(w, obj, parent, "contact", 2 * n_samples, 0.0, 1.0, NULL, &a->contact);
    if (rc == 0)
        rc = get_numbers(w, obj, parent, "length_m", 2, 0.0, 100.0, a->length_m, NULL);
    if (rc == 0)
        rc = get_numbers(w, obj, parent, "duration_s", 2, 0.0, 1000.0, a->duration_s, NULL);
    if (rc == 0)
        rc = get_numbers(w, obj, parent, "reach_height_m", 2, -10.0, 10.0, a->reach_height_m,
                         NULL);
    if (rc == 0)
        rc = get_member(w, obj, parent, "lwlr", &lwlr);
    if (rc != 0)
        return rc;
    char lp[80];
    snprintf(lp, sizeof(lp), "%s.lwlr", parent);
    json_t *xs;
    rc = get_member(w, lwlr, lp, "x", &xs);
    if (rc != 0)
        return rc;
    size_t n = json_is_array(xs) ? json_array_size(xs) / a->n_inputs : 0;
    if (n == 0 || n > MAX_LWLR_SAMPLES)
        return bad(w, PRIM_EFORMAT, lp, "expected 1 to %d samples", MAX_LWLR_SAMPLES);
    double *x = NULL, *y = NULL, scale[PRIM__LWLR_MAX_IN], bandwidth, ridge;
    rc = get_numbers(w, lwlr, lp, "x", n * a->n_inputs, -BIG, BIG, NULL, &x);
    if (rc == 0)
        rc = get_numbers(w, lwlr, lp, "y", n * n_out, -BIG, BIG, NULL, &y);
    if (rc == 0)
        rc = get_numbers(w, lwlr, lp, "scale", a->n_inputs, 1e-12, BIG, scale, NULL);
    if (rc == 0)
        rc = get_number(w, lwlr, lp, "bandwidth", 1e-9, BIG, &bandwidth);
    if (rc == 0)
        rc = get_number(w, lwlr, lp, "ridge", 1e-15, BIG, &ridge);
    json_t *loo = json_object_get(lwlr, "loo_rmse");
    if (rc == 0 && json_is_null(loo))
        a->loo_rmse = (double)NAN;
    else if (rc == 0)
        rc = get_number(w, lwlr, lp, "loo_rmse", 0.0, BIG, &a->loo_rmse);
    if (rc == 0)
        rc = prim__lwlr_from_parts(x, y, n, a->n_inputs, n_out, scale, bandwidth, ridge,
                                   &a->lwlr);
    free(x);
    free(y);
    if (rc == 0)
        a->present = true;
    return rc;
}

static int
load_actions(const struct where *w, json_t *doc, struct prim_model *m)
{
    json_t *actions;
    int rc = get_member(w, doc, "", "actions", &actions);
    if (rc != 0)
        return rc;
    if (!json_is_object(actions))
        return bad(w, PRIM_EFORMAT, "actions", "expected an object");
    const char *key;
    json_t *v;
    json_object_foreach(actions, key, v)
    {
        int t = 1;
        while (t < PRIM__ACTION_TYPES && strcmp(prim__action_name(t), key) != 0)
            t++;
        char parent[64];
        snprintf(parent, sizeof(parent), "actions.%s", key);
        if (t == PRIM__ACTION_TYPES)
            return bad(w, PRIM_EFORMAT, parent, "unknown action type");
        rc = load_action(w, v, parent, (enum prim__action_type)t, m->n_sources, m->n_samples,
                         &m->actions[t]);
        if (rc != 0)
            return rc;
    }
    if (!m->actions[PRIM__ACTION_STEP].present)
        return bad(w, PRIM_EFORMAT, "actions.step", "missing: a model needs normal steps");
    return 0;
}

static char *
dump_text(json_t *v)
{
    return json_is_null(v) ? NULL : json_dumps(v, JSON_PRESERVE_ORDER | JSON_COMPACT |
                                                      JSON_REAL_PRECISION(17) | JSON_ENCODE_ANY);
}

int
prim__model_parse(const char *name, const char *text, size_t len, struct prim_model **out,
                  struct prim_error *err)
{
    struct where w = {name, err};
    json_error_t jerr;
    json_t *doc = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
    if (doc == NULL) {
        int rc = prim__error(err, PRIM_EFORMAT, name, jerr.line, "%s", jerr.text);
        if (err != NULL)
            err->column = jerr.column;
        return rc;
    }
    struct prim_model *m = prim__model_new();
    int rc = m ? 0 : PRIM_ENOMEM;
    json_t *format = json_object_get(doc, "format");
    double version = 0;
    if (rc == 0 && (!json_is_string(format) ||
                    strcmp(json_string_value(format), PRIM__MODEL_FORMAT) != 0))
        rc = bad(&w, PRIM_EFORMAT, "format", "expected \"%s\": not a prim model",
                 PRIM__MODEL_FORMAT);
    if (rc == 0)
        rc = get_number(&w, doc, "", "version", 0, 1e9, &version);
    if (rc == 0 && version != PRIM__MODEL_VERSION)
        rc = bad(&w, PRIM_EVERSION, "version", "this prim reads version %d, the file is %g",
                 PRIM__MODEL_VERSION, version);
    if (rc == 0)
        rc = get_size(&w, doc, "", "samples", 8, MAX_SAMPLES, &m->n_samples);
    if (rc == 0)
        rc = load_skeleton(&w, doc, m);
    json_t *osc;
    if (rc == 0)
        rc = get_member(&w, doc, "", "oscillator", &osc);
    if (rc == 0)
        rc = get_number(&w, osc, "oscillator", "omega_rad_s", 0.1, 100.0, &m->omega_rad_s);
    if (rc == 0)
        rc = load_sources(&w, doc, m);
    if (rc == 0)
        rc = load_actions(&w, doc, m);
    if (rc == 0)
        rc = get_number(&w, doc, "", "comfort_m", 0.0, 10.0, &m->comfort_m);
    if (rc == 0)
        rc = get_number(&w, doc, "", "reach_height_m", -1.0, 5.0, &m->reach_height_m);
    json_t *pca, *prov, *report;
    if (rc == 0)
        rc = get_member(&w, doc, "", "pca", &pca);
    if (rc == 0)
        rc = get_size(&w, pca, "pca", "components", 0, PRIM__MODEL_MAX_SOURCES, &m->n_pca);
    if (rc == 0)
        rc = get_numbers(&w, pca, "pca", "values", m->n_pca * m->n_samples, -BIG, BIG, NULL,
                         &m->pca);
    if (rc == 0)
        rc = get_member(&w, doc, "", "provenance", &prov);
    if (rc == 0)
        rc = get_member(&w, doc, "", "report", &report);
    if (rc == 0) {
        m->provenance = dump_text(prov);
        m->report = dump_text(report);
    }
    json_decref(doc);
    if (rc != 0) {
        prim_model_unref(m);
        return rc;
    }
    *out = m;
    return 0;
}

static int
model_load(const char *path, struct prim_model **out, struct prim_error *err)
{
    if (path == NULL || out == NULL)
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a model file name");
    char *text;
    size_t len;
    int rc = prim__file_read(path, &text, &len, err);
    if (rc != 0)
        return rc;
    struct prim_model *m;
    rc = prim__model_parse(path, text, len, &m, err);
    free(text);
    if (rc == 0 && (rc = prim__runtime_build(m, &m->runtime)) != 0) {
        prim_model_unref(m);
        return prim__error(err, rc, path, 0, "could not prepare the model for synthesis");
    }
    if (rc == 0)
        *out = m;
    return rc;
}

int
prim_model_load(const char *path, struct prim_model **out, struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, model_load(path, out, err), path);
}
