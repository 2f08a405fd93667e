/* SPDX-License-Identifier: MIT */
/*
 * runtime.c - what synthesis derives from a model once (see runtime.h).
 *
 * The ranges come from the LWLR samples the model keeps (every training instance's length,
 * duration and reach height): percentiles rather than the extremes, because the extremes
 * of a few hundred real steps include turning on the spot and near-running.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "private.h"
#include "runtime.h"

static int
action_range(const struct prim__action_model *am, struct prim__action_range *r)
{
    const struct prim__lwlr *l = &am->lwlr;
    size_t n = l->n;
    double *v = prim__reallocarray(NULL, n, sizeof(double));
    if (v == NULL)
        return PRIM_ENOMEM;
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
    if (l->d_in > 2) {
        for (size_t i = 0; i < n; i++)
            v[i] = l->x[i * l->d_in + 2];
        r->height_lo_m = prim__quantile(v, n, 0.0);
        r->height_hi_m = prim__quantile(v, n, 1.0);
    }
    free(v);
    for (size_t k = 0; k < l->d_in && k < 3; k++) {
        r->input_lo[k] = HUGE_VAL;
        r->input_hi[k] = -HUGE_VAL;
        for (size_t i = 0; i < n; i++) {
            r->input_lo[k] = fmin(r->input_lo[k], l->x[i * l->d_in + k]);
            r->input_hi[k] = fmax(r->input_hi[k], l->x[i * l->d_in + k]);
        }
    }
    /* Cadence: longer strides take a little longer; the slope, by least squares. */
    double sxx = 0.0, sxy = 0.0;
    for (size_t i = 0; i < n; i++) {
        double dx = l->x[i * l->d_in] - r->length_typ_m;
        double dy = l->x[i * l->d_in + 1] - r->duration_typ_s;
        sxx += dx * dx;
        sxy += dx * dy;
    }
    r->duration_slope = sxx > 1e-9 ? sxy / sxx : 0.0;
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
    return prim__runtime_duration(rt, type, table == 0 ? length_m : travel_of(rt, type, length_m));
}

static int
tabulate_map(const struct prim_model *model, struct prim__runtime *rt, enum prim__action_type type,
             int table)
{
    const struct prim__action_model *am = &model->actions[type];
    if (!am->present || am->lwlr.n == 0 || am->n_inputs != 2)
        return 0;
    const struct prim__action_range *r = &rt->range[type];
    size_t n_out = prim__action_outputs(am->n_sources);
    double *map = prim__reallocarray(NULL, PRIM__RUNTIME_MAP_GRID, n_out * sizeof(double));
    if (map == NULL)
        return PRIM_ENOMEM;
    for (int k = 0; k < PRIM__RUNTIME_MAP_GRID; k++) {
        double len =
            r->input_lo[0] + (r->input_hi[0] - r->input_lo[0]) * k / (PRIM__RUNTIME_MAP_GRID - 1);
        double q[2] = {len, table_duration(rt, type, table, len)};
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
        for (size_t i = 0; i < PRIM__SIGNALS; i++)
        {
            double d = PRIM_TAU * model->delays[i * model->n_sources + j] / (double)model->n_samples;
            rt->delta[j * PRIM__SIGNALS + i] = d;
            rt->delta_turns[j * PRIM__SIGNALS + i] = prim__source_table_turns(d);
        }
    int rc = 0;
    for (int t = 1; rc == 0 && t < PRIM__ACTION_TYPES; t++)
        if (model->actions[t].present && model->actions[t].lwlr.n > 0)
            rc = action_range(&model->actions[t], &rt->range[t]);
    if (rc == 0)
        rc = prim__source_table_build(model->svr, model->n_sources, &rt->table);
    static const enum prim__action_type tabulated[] = {PRIM__ACTION_START, PRIM__ACTION_STEP};
    for (size_t g = 0; rc == 0 && g < PRIM_ARRAY_SIZE(tabulated); g++)
        rc = tabulate_map(model, rt, tabulated[g], 0);
    static const enum prim__action_type gaits[] = {PRIM__ACTION_START, PRIM__ACTION_STEP,
                                                   PRIM__ACTION_ADAPT};
    for (size_t g = 0; rc == 0 && g < PRIM_ARRAY_SIZE(gaits); g++) {
        enum prim__action_type t = gaits[g];
        const struct prim__action_range *r = &rt->range[t];
        if (!model->actions[t].present || model->actions[t].lwlr.n == 0)
            continue; /* not tabulated: asked length = travel */
        for (int k = 0; k < PRIM__RUNTIME_GRID; k++) {
            double u = (double)k / (PRIM__RUNTIME_GRID - 1);
            rt->asked[t][k] = r->input_lo[0] + u * (r->input_hi[0] - r->input_lo[0]);
            rt->travel[t][k] =
                prim__agent_travel(model, rt, t, rt->asked[t][k], model->reach_height_m);
        }
    }
    /* With the travel known: the maps as a planned cycle asks them (see runtime.h). */
    for (size_t g = 0; rc == 0 && g < PRIM_ARRAY_SIZE(tabulated); g++)
        if (rt->travel[tabulated[g]][PRIM__RUNTIME_GRID - 1] > rt->travel[tabulated[g]][0])
            rc = tabulate_map(model, rt, tabulated[g], 1);
    if (rc != 0) {
        prim__runtime_free(rt);
        return rc;
    }
    *out = rt;
    return 0;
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
prim__runtime_duration(const struct prim__runtime *rt, enum prim__action_type type, double length_m)
{
    const struct prim__action_range *r = &rt->range[type];
    double d = r->duration_typ_s + r->duration_slope * (length_m - r->length_typ_m);
    return fmin(fmax(d, r->duration_lo_s), r->duration_hi_s);
}
