/* SPDX-License-Identifier: MIT */
/*
 * test-runtime.c - the START and STEP tables of lib/model/runtime.c against the LWLR maps they
 * stand for, on a model the test trains from real takes (prim_test_trained_model(); without
 * the takes the program exits 77, skipped): both ways the agent asks them (a calibration's
 * candidate lengths at their own duration, and every planned cycle at its travel's duration)
 * are answered by a table; at the lengths a table was made at it is the map itself, and between
 * them it is off the map by no more than linear interpolation can be, a bound from the table's
 * own second differences there. How far that is depends on how the model's maps curve
 * (runtime.h's 1e-2 rad holds for the shipped model, not for every model trained on fewer
 * takes), so the test asks for the bound the curvature gives, not for a figure.
 */
#include <math.h>
#include <stdio.h>

#include "agent.h"
#include "harness.h"
#include "lwlr.h"
#include "model.h"
#include "runtime.h"

#define SAMPLES 200
#define MAX_OUT (PRIM__SIGNALS * 8)
/* Linear interpolation is off a function by at most h^2/8 max |f''| in a cell, and the
 * second difference of the nodes is h^2 f'' near them: an eighth of the largest next to the
 * cell, taken four times over for f'' changing between the nodes. */
#define CURVATURE_FACTOR 0.5
#define NODE_TOL 1e-9 /* at a node: the map itself, but for rounding */
/* Between nodes the map's own solve leaves some noise as well (its neighbourhoods' spread is
 * nearly singular in some directions): far below any difference a pose shows. */
#define MAP_NOISE 1e-6

static struct prim_model *model;

/* The largest |second difference| of output o of a table around the cell of length_m. */
static double
curvature_near(const double *table, size_t n_out, const struct prim__action_range *r,
               double length_m, size_t o)
{
    double x = (length_m - r->input_lo[0]) / (r->input_hi[0] - r->input_lo[0]) *
               (PRIM__RUNTIME_MAP_GRID - 1);
    long k = (long)fmin(fmax(floor(x), 0.0), PRIM__RUNTIME_MAP_GRID - 2);
    double worst = 0.0;
    for (long j = k - 1; j <= k + 2; j++) {
        if (j < 1 || j > PRIM__RUNTIME_MAP_GRID - 2)
            continue;
        const double *t = &table[(size_t)j * n_out + o];
        worst = fmax(worst, fabs(t[-(long)n_out] - 2.0 * t[0] + t[n_out]));
    }
    return worst;
}

/*
 * Asks the table at (length, duration), and the LWLR map itself: fails where they are further
 * apart than tol, or (tol < 0) than the curvature of the tables there allows; returns the
 * largest gap.
 */
static double
table_error(enum prim__action_type type, double length_m, double duration_s, double tol)
{
    const struct prim__action_model *am = &model->actions[type];
    const struct prim__action_range *r = &model->runtime->range[type];
    size_t n_out = prim__action_outputs(am->n_sources);
    double table[MAX_OUT], exact[MAX_OUT];
    double q[3] = {length_m, duration_s, 0.0}; /* no turn: what the tables hold */
    ASSERT(n_out <= MAX_OUT);
    if (!prim__runtime_map(model->runtime, model, type, length_m, duration_s, table))
        FAIL("%s at %.4f m, %.4f s: no table answers", prim__action_name(type), length_m,
             duration_s);
    ASSERT_EQ(prim__lwlr_eval(&am->lwlr, q, exact), 0);
    double worst = 0.0;
    for (size_t o = 0; o < n_out; o++) {
        double gap = fabs(table[o] - exact[o]), allowed = tol;
        if (tol < 0.0) {
            /* Which table answered is the runtime's business: either one's curvature. */
            double c = 0.0;
            for (int m = 0; m < 2; m++)
                if (model->runtime->map[m][type] != NULL)
                    c = fmax(c,
                             curvature_near(model->runtime->map[m][type], n_out, r, length_m, o));
            allowed = CURVATURE_FACTOR * c + MAP_NOISE;
        }
        if (!(gap <= allowed))
            FAIL("%s at %.6f m, %.6f s: output %zu is %.9g from the table, %.9g from the map "
                 "(%.3g apart, %.3g allowed)",
                 prim__action_name(type), length_m, duration_s, o, table[o], exact[o], gap,
                 allowed);
        worst = fmax(worst, gap);
    }
    return worst;
}

static void
test_tables_match_lwlr(void)
{
    const enum prim__action_type types[] = {PRIM__ACTION_START, PRIM__ACTION_STEP};
    for (size_t t = 0; t < sizeof(types) / sizeof(types[0]); t++) {
        enum prim__action_type type = types[t];
        const struct prim__action_range *r = &model->runtime->range[type];
        /* Both tables are there: the second needs cycles that travel further when asked
         * longer, as any model's do. */
        ASSERT(model->runtime->map[0][type] != NULL && model->runtime->map[1][type] != NULL);
        const double *travel = model->runtime->travel[type];
        double travel_lo = travel[0], travel_hi = travel[PRIM__RUNTIME_GRID - 1];
        double nodes = 0.0, asked = 0.0, planned = 0.0;
        /* The lengths the first table was made at, at their own durations: the map there. */
        for (int k = 0; k < PRIM__RUNTIME_MAP_GRID; k++) {
            double length = r->input_lo[0] +
                            (r->input_hi[0] - r->input_lo[0]) * k / (PRIM__RUNTIME_MAP_GRID - 1);
            double duration = prim__runtime_duration(model->runtime, type, length, 0.0);
            nodes = fmax(nodes, table_error(type, length, duration, NODE_TOL));
        }
        for (int k = 0; k < SAMPLES; k++) {
            double length = r->input_lo[0] + (r->input_hi[0] - r->input_lo[0]) * k / (SAMPLES - 1);
            /* A calibration's candidate: a length asked at its own duration. */
            asked =
                fmax(asked,
                     table_error(type, length,
                                 prim__runtime_duration(model->runtime, type, length, 0.0), -1.0));
            /* A planned cycle: the length asked for a travel (within those the asked lengths
             * make), at the travel's duration. */
            double m = travel_lo + (travel_hi - travel_lo) * k / (SAMPLES - 1);
            planned = fmax(planned,
                           table_error(type, prim__runtime_asked_length(model->runtime, type, m),
                                       prim__runtime_duration(model->runtime, type, m, 0.0), -1.0));
        }
        fprintf(stderr,
                "%s: largest gap to LWLR %.2e at the table's lengths, %.2e (asked lengths), "
                "%.2e (planned cycles)\n",
                prim__action_name(type), nodes, asked, planned);
    }
}

/* A duration neither table was made at goes to the LWLR map itself. */
static void
test_other_duration_not_tabulated(void)
{
    const struct prim__action_range *r = &model->runtime->range[PRIM__ACTION_STEP];
    double y[MAX_OUT];
    double length = r->length_typ_m;
    double other = prim__runtime_duration(model->runtime, PRIM__ACTION_STEP, length, 0.0) + 0.05;
    ASSERT(!prim__runtime_map(model->runtime, model, PRIM__ACTION_STEP, length, other, y));
}

int
main(void)
{
    /* What is asserted holds for any model: 32 samples an action train in half the time. */
    model = prim_test_trained_model(32);
    if (model == NULL)
        return PRIM_TEST_SKIP;
    /* The travel tables, and the tables for planned cycles made from them, come with the
     * model's first agent. */
    if (prim__approach_ready(model) != 0)
        FAIL("prim__approach_ready failed");
    RUN(test_tables_match_lwlr);
    RUN(test_other_duration_not_tabulated);
    prim_model_unref(model);
    return 0;
}
