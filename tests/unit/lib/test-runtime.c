/* SPDX-License-Identifier: MIT */
/*
 * test-runtime.c - the START and STEP tables of lib/model/runtime.c against the LWLR maps they
 * stand for, on the shipped model: both ways the agent asks them (a calibration's candidate
 * lengths at their own duration, and every planned cycle at its travel's duration) are
 * answered by a table, within 1e-2 rad of prim__lwlr_eval over the lengths in the data.
 */
#include <math.h>
#include <stdio.h>

#include "agent.h"
#include "harness.h"
#include "lwlr.h"
#include "model.h"
#include "runtime.h"

#define SAMPLES 200
#define TABLE_TOL 1e-2 /* runtime.h: the tables' linear interpolation is within it */

static struct prim_model *model;

/* Asks the table at (length, duration), and the LWLR map itself; returns the largest gap. */
static double
table_error(enum prim__action_type type, double length_m, double duration_s)
{
    const struct prim__action_model *am = &model->actions[type];
    size_t n_out = prim__action_outputs(am->n_sources);
    double table[PRIM__SIGNALS * 8], exact[PRIM__SIGNALS * 8];
    double q[3] = {length_m, duration_s, 0.0}; /* no turn: what the tables hold */
    ASSERT(n_out <= sizeof(table) / sizeof(table[0]));
    if (!prim__runtime_map(model->runtime, model, type, length_m, duration_s, table))
        FAIL("%s at %.4f m, %.4f s: no table answers", prim__action_name(type), length_m,
             duration_s);
    ASSERT_EQ(prim__lwlr_eval(&am->lwlr, q, exact), 0);
    double worst = 0.0;
    for (size_t o = 0; o < n_out; o++)
        worst = fmax(worst, fabs(table[o] - exact[o]));
    return worst;
}

static void
test_tables_match_lwlr(void)
{
    const enum prim__action_type types[] = {PRIM__ACTION_START, PRIM__ACTION_STEP};
    for (size_t t = 0; t < sizeof(types) / sizeof(types[0]); t++) {
        enum prim__action_type type = types[t];
        const struct prim__action_range *r = &model->runtime->range[type];
        const double *travel = model->runtime->travel[type];
        double travel_lo = travel[0], travel_hi = travel[PRIM__RUNTIME_GRID - 1];
        double asked = 0.0, planned = 0.0;
        for (int k = 0; k < SAMPLES; k++) {
            double length = r->input_lo[0] + (r->input_hi[0] - r->input_lo[0]) * k / (SAMPLES - 1);
            /* A calibration's candidate: a length asked at its own duration. */
            asked =
                fmax(asked, table_error(type, length,
                                        prim__runtime_duration(model->runtime, type, length, 0.0)));
            /* A planned cycle: the length asked for a travel (within those the asked lengths
             * make), at the travel's duration. */
            double m = travel_lo + (travel_hi - travel_lo) * k / (SAMPLES - 1);
            planned =
                fmax(planned, table_error(type, prim__runtime_asked_length(model->runtime, type, m),
                                          prim__runtime_duration(model->runtime, type, m, 0.0)));
        }
        fprintf(stderr, "%s: largest gap to LWLR %.2e (asked lengths), %.2e (planned cycles)\n",
                prim__action_name(type), asked, planned);
        ASSERT(asked <= TABLE_TOL);
        ASSERT(planned <= TABLE_TOL);
    }
}

/* A duration neither table was made at goes to the LWLR map itself. */
static void
test_other_duration_not_tabulated(void)
{
    const struct prim__action_range *r = &model->runtime->range[PRIM__ACTION_STEP];
    double y[PRIM__SIGNALS * 8];
    double length = r->length_typ_m;
    double other = prim__runtime_duration(model->runtime, PRIM__ACTION_STEP, length, 0.0) + 0.05;
    ASSERT(!prim__runtime_map(model->runtime, model, PRIM__ACTION_STEP, length, other, y));
}

int
main(void)
{
    model = prim_test_shipped_model();
    /* The travel tables, and the tables for planned cycles made from them, come with the
     * model's first agent. */
    if (prim__approach_ready(model) != 0)
        FAIL("prim__approach_ready failed");
    RUN(test_tables_match_lwlr);
    RUN(test_other_duration_not_tabulated);
    prim_model_unref(model);
    return 0;
}
