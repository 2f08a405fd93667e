/* SPDX-License-Identifier: MIT */
/*
 * slot.c - an action's weights, from its LWLR map at the step the planner gave it (the
 * runtime's tables where they answer), and the held pose a standing agent has (agent.h).
 */
#include <math.h>
#include <string.h>

#include "agent.h"
#include "lwlr.h"
#include "quat.h"
#include "signals.h"

/* A turn this small is asked of the map's table at no turn (runtime.h); a larger one of the
 * LWLR map itself, some 300 000 instructions once a turning cycle. */
#define TABLE_TURN_RAD 0.05

/* The weights of an action from its LWLR map asked for p's length (the type's defaults if
 * it fails). */
void
prim__slot_fill_asked(const struct prim_agent *a, const struct prim__planned *p, struct slot *s)
{
    const struct prim__action_model *am = &a->model->actions[p->type];
    const struct prim__action_range *r = &a->rt->range[p->type];
    bool turns = r->turn_hi_rad > 0.0;
    /* A mirrored cycle turns the other way in the data's terms. */
    bool mirrored = p->type == PRIM__ACTION_REACH ? a->left_hand : a->gait_mirrored;
    double turn = mirrored ? -p->turn_rad : p->turn_rad;
    double q[3] = {p->length_m, p->duration_s, turns ? turn : p->height_m};
    for (size_t k = 0; k < am->n_inputs; k++) {
        bool reach_height = p->type == PRIM__ACTION_REACH && k == 2;
        q[k] = fmin(fmax(q[k], r->input_lo[k] - (reach_height ? PRIM__REACH_BELOW_M : 0.0)),
                     r->input_hi[k]);
    }
    double y[PRIM__SIGNALS * (2 + PRIM__AGENT_MAX_SOURCES)];
    bool tabled = !(turns && fabs(q[2]) >= TABLE_TURN_RAD) &&
                  prim__runtime_map(a->rt, a->model, p->type, q[0], q[1], y);
    if (!tabled && prim__lwlr_eval(&am->lwlr, q, y) != 0)
        memcpy(y, am->defaults, prim__action_outputs(am->n_sources) * sizeof(double));
    memset(s, 0, sizeof(*s));
    s->type = (int)p->type;
    s->mirrored = mirrored;
    s->n_sources = am->n_sources;
    s->contact = am->contact;
    s->length_m = p->length_m;
    s->duration_s = p->duration_s;
    s->height_m = p->height_m;
    s->turn_rad = p->turn_rad;
    for (size_t i = 0; i < PRIM__SIGNALS; i++) {
        s->mean[i] = (float)y[i];
        s->w0[i] = (float)y[PRIM__SIGNALS + i];
        for (size_t j = 0; j < am->n_sources; j++)
            s->w[j][i] = (float)y[2 * PRIM__SIGNALS + i * am->n_sources + j];
    }
}

/* The weights of a planned action, whose length is the hips' travel. */
void
prim__slot_fill(const struct prim_agent *a, const struct prim__planned *p, struct slot *s)
{
    for (size_t k = 0; k < a->n_prefilled; k++) {
        const struct prim__planned *q = &a->prefilled[k].p;
        if (q->type == p->type && q->length_m == p->length_m && q->duration_s == p->duration_s &&
            q->height_m == p->height_m && q->turn_rad == p->turn_rad) {
            *s = a->prefilled[k].s;
            return;
        }
    }
    struct prim__planned asked = *p;
    if (p->type != PRIM__ACTION_REACH)
        asked.length_m = prim__runtime_asked_length(a->rt, p->type, p->length_m);
    prim__slot_fill_asked(a, &asked, s);
    s->length_m = p->length_m;
}

/* A held pose: the signals of slot `from` at phase phi, constant. */
void
prim__slot_hold(const struct prim_agent *a, const struct slot *from, double phi, struct slot *s)
{
    double sig[PRIM__SIGNALS];
    prim__mix_slot_at(a, from, &prim__body_whole, phi, sig);
    struct slot held = {.type = PRIM__AGENT_STAND,
                        .duration_s = PRIM_TAU / PRIM__AGENT_STAND_OMEGA};
    for (size_t i = 0; i < PRIM__SIGNALS; i++)
        held.mean[i] = (float)sig[i];
    *s = held;
}

/* How far a held pose's hips face to the left of the heading (rad). */
double
prim__slot_held_yaw(const struct slot *held)
{
    double v[3] = {(double)held->mean[0], (double)held->mean[1], (double)held->mean[2]}, q[4];
    prim__quat_from_expmap(q, v);
    return prim__heading(q);
}
