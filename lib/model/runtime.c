/* SPDX-License-Identifier: MIT */
/*
 * runtime.c - what synthesis derives from a model once (see runtime.h).
 *
 * The ranges come from the LWLR samples the model keeps (every training instance's length,
 * duration and reach height or turn): percentiles rather than the extremes, because the extremes
 * of a few hundred real steps include turning on the spot and near-running.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "private.h"
#include "runtime.h"

/* Least squares y = b[0] x0 + b[1] x1 without an intercept (the variables are taken from
 * their typical values); a regressor without spread gets 0. */
static void
least_squares2(const double *x0, const double *x1, const double *y, size_t n, double b[2])
{
    double s00 = 0.0, s01 = 0.0, s11 = 0.0, s0y = 0.0, s1y = 0.0;
    for (size_t i = 0; i < n; i++) {
        s00 += x0[i] * x0[i];
        s01 += x0[i] * x1[i];
        s11 += x1[i] * x1[i];
        s0y += x0[i] * y[i];
        s1y += x1[i] * y[i];
    }
    double det = s00 * s11 - s01 * s01;
    if (s11 > 1e-9 && det > 1e-12 * s00 * s11) {
        b[0] = (s0y * s11 - s1y * s01) / det;
        b[1] = (s1y * s00 - s0y * s01) / det;
    } else {
        b[0] = s00 > 1e-9 ? s0y / s00 : 0.0;
        b[1] = 0.0;
    }
}

static int
action_range(enum prim__action_type type, const struct prim__action_model *am,
             struct prim__action_range *r)
{
    const struct prim__lwlr *l = &am->lwlr;
    size_t n = l->n;
    bool turns = (type == PRIM__ACTION_START || type == PRIM__ACTION_STEP) && l->d_in > 2;
    double *v = prim__reallocarray(NULL, 4 * n, sizeof(double));
    if (v == NULL)
        return PRIM_ENOMEM;
    double *dx = v + n, *dt = v + 2 * n, *dy = v + 3 * n;
    for (size_t i = 0; i < n; i++)
        v[i] = l->x[i * l->d_in];
    r->length_lo_m = prim__quantile(v, n, 0.1);
    r->length_hi_m = prim__quantile(v, n, 0.9);
    r->length_typ_m = prim__quantile(v, n, 0.5);
    for (size_t i = 0; i < n; i++)
        v[i] = l->x[i * l->d_in + 1];
    r->duration_typ_s = prim__quantile(v, n, 0.5);
    r->duration_lo_s = prim__quantile(v, n, 0.1);
    r->duration_hi_s = prim__quantile(v, n, 0.9);
    r->turn_hi_rad = r->turn_typ_rad = 0.0;
    if (l->d_in > 2) {
        for (size_t i = 0; i < n; i++)
            v[i] = turns ? fabs(l->x[i * l->d_in + 2]) : l->x[i * l->d_in + 2];
        if (turns) {
            r->turn_typ_rad = prim__quantile(v, n, 0.5);
            r->turn_hi_rad = prim__quantile(v, n, 1.0);
        } else {
            r->height_lo_m = prim__quantile(v, n, 0.0);
            r->height_hi_m = prim__quantile(v, n, 1.0);
        }
    }
    for (size_t k = 0; k < l->d_in && k < 3; k++) {
        r->input_lo[k] = HUGE_VAL;
        r->input_hi[k] = -HUGE_VAL;
        for (size_t i = 0; i < n; i++) {
            r->input_lo[k] = fmin(r->input_lo[k], l->x[i * l->d_in + k]);
            r->input_hi[k] = fmax(r->input_hi[k], l->x[i * l->d_in + k]);
        }
    }
    /* Cadence: longer strides take a little longer, and turning ones longer still. */
    for (size_t i = 0; i < n; i++) {
        dx[i] = l->x[i * l->d_in] - r->length_typ_m;
        dt[i] = turns ? fabs(l->x[i * l->d_in + 2]) - r->turn_typ_rad : 0.0;
        dy[i] = l->x[i * l->d_in + 1] - r->duration_typ_s;
    }
    double b[2];
    least_squares2(dx, dt, dy, n, b);
    r->duration_slope = b[0];
    r->duration_turn_slope = b[1];
    /* The lengths of turning cycles: from the longest (the 90th percentile) at no turn to
     * the shortest of the type at the sharpest turn, as the data's sharpest turns are its
     * shortest cycles (ACCAD's turn on the spot: 3.1 rad in 0.39 m). */
    r->turn_length_m[0] = HUGE_VAL;
    r->turn_length_m[1] = 0.0;
    r->short_turn_side = 0;
    if (turns && r->turn_hi_rad > 0.0) {
        r->turn_length_m[0] = r->length_hi_m;
        r->turn_length_m[1] = -(r->length_hi_m - r->input_lo[0]) / r->turn_hi_rad;
        double shortest = HUGE_VAL;
        for (size_t i = 0; i < n; i++) {
            double length = l->x[i * l->d_in], turn = l->x[i * l->d_in + 2];
            if (fabs(turn) >= 0.5 * r->turn_hi_rad && length < shortest) {
                shortest = length;
                r->short_turn_side = turn > 0.0 ? 1 : -1;
            }
        }
    }
    free(v);
    return 0;
}

/* What the hips travel in a cycle asked for length_m: the travel table, interpolated. */
static double
travel_of(const struct prim__runtime *rt, enum prim__action_type type, double length_m)
{
    const double *a = rt->asked[type], *t = rt->travel[type];
    double x = (length_m - a[0]) / (a[PRIM__RUNTIME_GRID - 1] - a[0]) * (PRIM__RUNTIME_GRID - 1);
    x = fmin(fmax(x, 0.0), PRIM__RUNTIME_GRID - 1);
    size_t k = (size_t)x;
    if (k > PRIM__RUNTIME_GRID - 2)
        k = PRIM__RUNTIME_GRID - 2;
    return t[k] + (x - (double)k) * (t[k + 1] - t[k]);
}

/* The duration a table of the type's map is made at, for a length asked: the data's for that
 * length (table 0), or for the travel it gives (table 1). */
static double
table_duration(const struct prim__runtime *rt, enum prim__action_type type, int table,
               double length_m)
{
    return prim__runtime_duration(rt, type, table == 0 ? length_m : travel_of(rt, type, length_m),
                                  0.0);
}

static int
tabulate_map(const struct prim_model *model, struct prim__runtime *rt, enum prim__action_type type,
             int table)
{
    const struct prim__action_model *am = &model->actions[type];
    const struct prim__action_range *r = &rt->range[type];
    if (!am->present || am->lwlr.n == 0 || am->n_inputs < 2 ||
        (am->n_inputs > 2 && !(r->turn_hi_rad > 0.0)))
        return 0;
    size_t n_out = prim__action_outputs(am->n_sources);
    double *map = prim__reallocarray(NULL, PRIM__RUNTIME_MAP_GRID, n_out * sizeof(double));
    if (map == NULL)
        return PRIM_ENOMEM;
    for (int k = 0; k < PRIM__RUNTIME_MAP_GRID; k++) {
        double len =
            r->input_lo[0] + (r->input_hi[0] - r->input_lo[0]) * k / (PRIM__RUNTIME_MAP_GRID - 1);
        double q[3] = {len, table_duration(rt, type, table, len), 0.0}; /* no turn */
        double *y = &map[(size_t)k * n_out];
        if (prim__lwlr_eval(&am->lwlr, q, y) != 0)
            memcpy(y, am->defaults, n_out * sizeof(double));
    }
    rt->map[table][type] = map;
    return 0;
}

bool
prim__runtime_map(const struct prim__runtime *rt, const struct prim_model *model,
                  enum prim__action_type type, double length_m, double duration_s, double *y)
{
    const double *table = NULL;
    for (int m = 0; m < 2 && table == NULL; m++)
        if (rt->map[m][type] != NULL &&
            fabs(duration_s - table_duration(rt, type, m, length_m)) <= 1e-9)
            table = rt->map[m][type];
    if (table == NULL)
        return false;
    const struct prim__action_range *r = &rt->range[type];
    size_t n_out = prim__action_outputs(model->actions[type].n_sources);
    double span = r->input_hi[0] - r->input_lo[0];
    double x = span > 0.0 ? (length_m - r->input_lo[0]) / span * (PRIM__RUNTIME_MAP_GRID - 1) : 0.0;
    x = fmin(fmax(x, 0.0), PRIM__RUNTIME_MAP_GRID - 1);
    size_t k = (size_t)x;
    if (k > PRIM__RUNTIME_MAP_GRID - 2)
        k = PRIM__RUNTIME_MAP_GRID - 2;
    double u = x - (double)k;
    const double *a = &table[k * n_out], *b = a + n_out;
    for (size_t o = 0; o < n_out; o++)
        y[o] = a[o] + u * (b[o] - a[o]);
    return true;
}

int
prim__runtime_build(struct prim_model *model, struct prim__runtime **out)
{
    if (model == NULL || out == NULL || model->n_sources == 0 ||
        model->n_sources > PRIM__RUNTIME_MAX_SOURCES || model->n_samples == 0)
        return PRIM_EINVAL;
    struct prim__runtime *rt = prim__calloc(1, sizeof(*rt));
    if (rt == NULL)
        return PRIM_ENOMEM;
    rt->n_sources = model->n_sources;
    for (size_t j = 0; j < model->n_sources; j++)
        for (size_t i = 0; i < PRIM__SIGNALS; i++) {
            double d =
                PRIM_TAU * model->delays[i * model->n_sources + j] / (double)model->n_samples;
            rt->delta[j * PRIM__SIGNALS + i] = d;
            rt->delta_turns[j * PRIM__SIGNALS + i] = prim__source_table_turns(d);
        }
    int rc = 0;
    for (int t = 1; rc == 0 && t < PRIM__ACTION_TYPES; t++)
        if (model->actions[t].present && model->actions[t].lwlr.n > 0)
            rc = action_range((enum prim__action_type)t, &model->actions[t], &rt->range[t]);
    if (rc == 0)
        rc = prim__source_table_build(model->svr, model->n_sources, &rt->table);
    static const enum prim__action_type tabulated[] = {PRIM__ACTION_START, PRIM__ACTION_STEP};
    for (size_t g = 0; rc == 0 && g < PRIM_ARRAY_SIZE(tabulated); g++)
        rc = tabulate_map(model, rt, tabulated[g], 0);
    if (rc == 0 && pthread_mutex_init(&rt->lock, NULL) != 0)
        rc = PRIM_ENOMEM;
    if (rc != 0) {
        prim__source_table_free(rt->table);
        for (int t = 0; t < PRIM__ACTION_TYPES; t++)
            free(rt->map[0][t]);
        free(rt);
        return rc;
    }
    *out = rt;
    return 0;
}

int
prim__runtime_finish(const struct prim_model *model, struct prim__runtime *rt)
{
    static const enum prim__action_type tabulated[] = {PRIM__ACTION_START, PRIM__ACTION_STEP};
    int rc = 0;
    for (size_t g = 0; rc == 0 && g < PRIM_ARRAY_SIZE(tabulated); g++)
        if (rt->travel[tabulated[g]][PRIM__RUNTIME_GRID - 1] > rt->travel[tabulated[g]][0])
            rc = tabulate_map(model, rt, tabulated[g], 1);
    return rc;
}

void
prim__runtime_free(struct prim__runtime *rt)
{
    if (rt == NULL)
        return;
    prim__source_table_free(rt->table);
    for (int m = 0; m < 2; m++)
        for (int t = 0; t < PRIM__ACTION_TYPES; t++)
            free(rt->map[m][t]);
    pthread_mutex_destroy(&rt->lock);
    free(rt);
}

double
prim__runtime_asked_length(const struct prim__runtime *rt, enum prim__action_type type,
                           double travel_m)
{
    const double *a = rt->asked[type], *t = rt->travel[type];
    if (!(t[PRIM__RUNTIME_GRID - 1] > t[0]))
        return travel_m; /* not tabulated, or travel not growing with length */
    if (travel_m <= t[0])
        return a[0] + (travel_m - t[0]) * (a[1] - a[0]) / fmax(t[1] - t[0], 1e-6);
    for (int k = 1; k < PRIM__RUNTIME_GRID; k++)
        if (travel_m <= t[k] && t[k] > t[k - 1])
            return a[k - 1] + (travel_m - t[k - 1]) * (a[k] - a[k - 1]) / (t[k] - t[k - 1]);
    return a[PRIM__RUNTIME_GRID - 1];
}

double
prim__runtime_duration(const struct prim__runtime *rt, enum prim__action_type type, double length_m,
                       double turn_rad)
{
    const struct prim__action_range *r = &rt->range[type];
    double d = r->duration_typ_s + r->duration_slope * (length_m - r->length_typ_m);
    if (r->turn_hi_rad > 0.0) {
        double t = fmin(fabs(turn_rad), r->turn_hi_rad);
        d += r->duration_turn_slope * (t - r->turn_typ_rad);
    }
    /* Turning cycles are the slowest in the data: up to its longest. */
    double hi = turn_rad != 0.0 && r->turn_hi_rad > 0.0 ? r->input_hi[1] : r->duration_hi_s;
    return fmin(fmax(d, r->duration_lo_s), hi);
}

double
prim__runtime_turn_length(const struct prim__runtime *rt, enum prim__action_type type,
                          double turn_rad)
{
    const struct prim__action_range *r = &rt->range[type];
    if (!(r->turn_hi_rad > 0.0))
        return HUGE_VAL;
    return r->turn_length_m[0] + r->turn_length_m[1] * fmin(fabs(turn_rad), r->turn_hi_rad);
}
