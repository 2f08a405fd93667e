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
compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The q-quantile of v (n >= 1), sorted in place: linear between order statistics. */
static double
quantile(double *v, size_t n, double q)
{
    qsort(v, n, sizeof(*v), compare_doubles);
    double at = q * (double)(n - 1);
    size_t i = (size_t)floor(at);
    if (i + 1 >= n)
        return v[n - 1];
    return v[i] + (at - (double)i) * (v[i + 1] - v[i]);
}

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
    r->length_lo_m = quantile(v, n, 0.1);
    r->length_hi_m = quantile(v, n, 0.9);
    r->length_typ_m = quantile(v, n, 0.5);
    for (size_t i = 0; i < n; i++)
        v[i] = l->x[i * l->d_in + 1];
    r->duration_typ_s = quantile(v, n, 0.5);
    r->duration_lo_s = quantile(v, n, 0.1);
    r->duration_hi_s = quantile(v, n, 0.9);
    if (l->d_in > 2) {
        for (size_t i = 0; i < n; i++)
            v[i] = l->x[i * l->d_in + 2];
        r->height_lo_m = quantile(v, n, 0.0);
        r->height_hi_m = quantile(v, n, 1.0);
    }
    free(v);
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

int
prim__runtime_build(const struct prim_model *model, struct prim__runtime **out)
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
            rt->delta[j * PRIM__SIGNALS + i] =
                PRIM_TAU * model->delays[i * model->n_sources + j] / (double)model->n_samples;
    int rc = 0;
    for (int t = 1; rc == 0 && t < PRIM__ACTION_TYPES; t++)
        if (model->actions[t].present && model->actions[t].lwlr.n > 0)
            rc = action_range(&model->actions[t], &rt->range[t]);
    if (rc == 0)
        rc = prim__source_table_build(model->svr, model->n_sources, &rt->table);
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
    free(rt);
}

double
prim__runtime_duration(const struct prim__runtime *rt, enum prim__action_type type, double length_m)
{
    const struct prim__action_range *r = &rt->range[type];
    double d = r->duration_typ_s + r->duration_slope * (length_m - r->length_typ_m);
    return fmin(fmax(d, r->duration_lo_s), r->duration_hi_s);
}
