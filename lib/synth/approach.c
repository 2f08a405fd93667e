/* SPDX-License-Identifier: MIT */
/*
 * approach.c - an agent's way to its goal (agent.h): the plan (planner.c) remade at every gait
 * cycle from where the hips will be, each cycle's turn, and the calibration of the last gait
 * cycle before the adaptive step on a copy of the agent run ahead (its hips and legs alone:
 * where the root goes depends on nothing else), so that the reach begins at the stance from
 * which the learned reach brings the palm to the goal (reach.c): that far from it, the goal
 * a little to the right, the adaptive step aiming aside by as much as the copies found.
 * Weights are looked up when an action is committed, beta before it begins. A model's travel
 * tables (runtime.h) are measured here too, by its first agent (prim__approach_ready).
 */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "agent.h"
#include "body.h"

#define KEEP_PLAN_RAD 0.5      /* a replan keeps the plan's cycles for a goal this near ahead */
#define CALIBRATION_STEPS 4    /* predictions at most per calibration */
#define CALIBRATION_TOL_M 0.03 /* one this close is kept: the hips make up the rest */
/* A reach calibrated to begin this much too far adds a cycle; less, the hips make it up. */
#define CALIBRATION_SLACK_M 0.05
/* One too near by up to this, where no shorter step is in the data, the hips hold back. */
#define CALIBRATION_HOLD_M 0.1
/* The adaptive step aims aside by at most this much more than the stance (m): further off, the
 * copies saw a walk that cannot turn to the goal in time, and the aim would only add to it. */
#define AIM_BIAS_M 0.15

/* The heading from the hips at `at` whose line ahead passes `right` metres left of the goal
 * (the goal that far to its right; negative: to its left). */
static double
bearing(const struct prim_agent *a, const double at[3], double right)
{
    double d = prim__horizontal_distance(at, a->goal);
    double aside = d > fabs(right) ? asin(right / d) : 0.0;
    return atan2(a->goal[0] - at[0], a->goal[2] - at[2]) + aside;
}

/* How far the hips still have to go from at: to where the goal lies stance[0] ahead. */
static double
walk_left(const struct prim_agent *a, const double at[3])
{
    double d = prim__horizontal_distance(at, a->goal), aside = fmin(fabs(a->stance[1]), d);
    return sqrt(d * d - aside * aside) - a->stance[0];
}

/*
 * The turn of cycle s, begun with the hips at `from` facing `heading`, that leaves the goal
 * where it should be when the cycle ends, the hips travelling the arc the turn makes (along
 * its mean heading, as they drift): a gait cycle ends facing the goal as far as its length
 * takes it; the adaptive step ends at the stance's distance from the goal, with the goal at
 * the stance's side (and the bias the calibration found). s needs only its type, length and
 * drift: a cycle not yet filled is asked about with those alone.
 */
double
prim__approach_turn(const struct prim_agent *a, const struct slot *s, const double from[3],
                    double heading)
{
    bool adapt = s->type == PRIM__ACTION_ADAPT;
    double right = a->stance[1] + (adapt ? a->aim_bias : 0.0),
           reach_at = hypot(a->stance[0], a->stance[1]);
    double want = remainder(bearing(a, from, a->stance[1]) - s->drift_rad - heading, PRIM_TAU);
    for (int it = 0; it < 3; it++) {
        double dir = heading + 0.5 * want + s->drift_rad;
        double gx = a->goal[0] - from[0], gz = a->goal[2] - from[2];
        double ahead = gx * sin(dir) + gz * cos(dir), aside = gz * sin(dir) - gx * cos(dir);
        double go = adapt ? ahead - sqrt(fmax(0.0, reach_at * reach_at - aside * aside))
                          : fmin(s->length_m, fmax(0.0, ahead - reach_at));
        double end[3] = {from[0] + go * sin(dir), 0.0, from[2] + go * cos(dir)};
        want = remainder(bearing(a, end, right) - heading, PRIM_TAU);
    }
    return want;
}

/* Whether two plans have the same actions, of the same lengths, durations, heights and turns. */
static bool
same_plan(const struct prim__planned *a, size_t n_a, const struct prim__planned *b, size_t n_b)
{
    if (n_a != n_b)
        return false;
    for (size_t i = 0; i < n_a; i++)
        if (a[i].type != b[i].type || a[i].length_m != b[i].length_m ||
            a[i].duration_s != b[i].duration_s || a[i].height_m != b[i].height_m ||
            a[i].turn_rad != b[i].turn_rad)
            return false;
    return true;
}

/* Replans from where the hips will be at the end of the current action. */
void
prim__approach_replan(struct prim_agent *a)
{
    const struct slot *cur = &a->slot[a->cur];
    /* The rest of this action, at the pace it has kept so far. */
    double u = a->phase_prev / PRIM_TAU, ahead = 0.0;
    if (cur->type != PRIM__AGENT_STAND) {
        double done = hypot(a->root[0] - a->action_root[0], a->root[2] - a->action_root[1]);
        ahead = u > 0.3 ? done * (1.0 - u) / u : cur->length_m * (1.0 - u);
    }
    double at[3] = {a->root[0] + ahead * sin(a->heading), 0.0,
                    a->root[2] + ahead * cos(a->heading)};
    double walk = walk_left(a, at);
    /* The turn left when this action ends, facing as it will then. */
    double to_goal = bearing(a, at, a->stance[1]), end_heading;
    if (cur->type == PRIM__AGENT_STAND) {
        /*
         * A walk set off turning the other way from the data's shortest sharply turning start
         * is the mirror image of the data's: asked for a short start that way, the map gave
         * one that crossed a foot over in front and took the hips wide of the turn (the
         * shipped model's short sharp starts all turn left; its right-turning ones are about
         * twice as long). Its heading is the one that keeps the stand's hips where they face
         * (prim__agent_start_walk).
         */
        double stand_yaw = prim__slot_held_yaw(&a->stand);
        double facing = a->heading + stand_yaw;
        double turn_now = remainder(to_goal - facing, PRIM_TAU);
        int side = a->rt->range[PRIM__ACTION_START].short_turn_side;
        a->gait_mirrored = fabs(turn_now) > PRIM__PLAN_AIM_RAD && turn_now * side < 0.0;
        end_heading = facing + (a->gait_mirrored ? stand_yaw : -stand_yaw);
    } else {
        end_heading = a->heading0 + a->turn;
    }
    double turn = remainder(to_goal - end_heading, PRIM_TAU);
    bool standing = cur->type == PRIM__AGENT_STAND || cur->type == PRIM__ACTION_REACH;
    if (cur->type == PRIM__ACTION_ADAPT) /* the reach has begun: it is the next action */
        walk = 0.0;
    /* The plan's cycles are kept while they fit and the goal lies ahead (a new goal empties
     * the plan; one to the side is walked round, and the way round is not the straight
     * line the plan measured). */
    size_t cycles = 0;
    if (fabs(turn) < KEEP_PLAN_RAD)
        for (size_t i = 0; i < a->n_plan; i++)
            cycles += a->plan[i].type == PRIM__ACTION_STEP || a->plan[i].type == PRIM__ACTION_START;
    if (cur->type == PRIM__ACTION_ADAPT)
        turn = 0.0;
    struct prim__planned was[PRIM__PLAN_MAX];
    size_t n_was = a->n_plan;
    memcpy(was, a->plan, n_was * sizeof(was[0]));
    a->n_plan = prim__plan(a->rt, standing, walk, turn, a->reach_height, cycles, a->extra_cycles,
                           a->plan, PRIM__PLAN_MAX);
    /* The first cycle turns as far as the arc it walks asks: planned again with that turn,
     * its length the one the plan gave it, as long as that keeps the plan's actions (a turn
     * grown by the arc alone does not take a turning step where the adaptive step was). */
    if (a->n_plan > 1 && a->n_plan <= PRIM__PLAN_MAX && a->plan[0].turn_rad != 0.0) {
        struct prim__planned first_plan[PRIM__PLAN_MAX];
        size_t n_first = a->n_plan;
        memcpy(first_plan, a->plan, n_first * sizeof(first_plan[0]));
        struct slot first = {.type = (int)a->plan[0].type, .length_m = a->plan[0].length_m};
        turn = prim__approach_turn(a, &first, at, end_heading);
        a->n_plan = prim__plan(a->rt, standing, walk, turn, a->reach_height, cycles,
                               a->extra_cycles, a->plan, PRIM__PLAN_MAX);
        bool same_actions = a->n_plan == n_first;
        for (size_t i = 0; same_actions && i < n_first; i++)
            same_actions = a->plan[i].type == first_plan[i].type;
        if (!same_actions) {
            memcpy(a->plan, first_plan, n_first * sizeof(first_plan[0]));
            a->n_plan = n_first;
        }
    }
    if (a->n_plan > PRIM__PLAN_MAX)
        a->n_plan = PRIM__PLAN_MAX;
    /* Only a plan that differs is news: a replan at a gait cycle's end often finds the same. */
    if (!same_plan(was, n_was, a->plan, a->n_plan))
        a->events |= PRIM_EVENT_PLAN;
}

/*
 * Where slot s alone takes the hips over one period: (lateral, forward) in the heading
 * frame. The hips move as the lower point of each foot the data has on the floor says (both,
 * weighted, in double support: prim__feet_place's rule without the pose's own contacts); for a
 * model without contacts, as that of the foot the phase says (the left first).
 */
static void
simulate_travel(const struct prim_agent *a, const struct slot *s, double out[2])
{
    enum { N = 48 };
    double root[2] = {0.0, 0.0}, prev[4][3];
    for (int n = 0; n <= N; n++) {
        double phi = PRIM_TAU * n / N, sig[PRIM__SIGNALS];
        double rot[PRIM_JOINT_COUNT * 4], wr[PRIM_JOINT_COUNT * 4], pos[PRIM_JOINT_COUNT * 3];
        double soles[4][3];
        prim__mix_slot_at(a, s, &prim__body_legs, phi, sig);
        prim__body_pose(&prim__body_legs, sig, 0.0, rot);
        prim__body_fk(a->model, &prim__body_legs, rot, wr, pos);
        prim__body_soles(a->model, wr, pos, soles);
        if (n > 0) {
            double w[2], sum = 0.0, move[2] = {0.0, 0.0};
            for (int f = 0; f < 2; f++)
                sum += w[f] = prim__feet_data_hold(prim__feet_slot_contact(a, s, phi, f));
            if (!(sum > 0.0)) {
                w[0] = phi <= PRIM_PI ? 1.0 : 0.0;
                w[1] = 1.0 - w[0];
                sum = 1.0;
            }
            for (int f = 0; f < 2; f++) {
                int p = prim__body_lower_point(soles, f);
                move[0] -= w[f] * (soles[p][0] - prev[p][0]) / sum;
                move[1] -= w[f] * (soles[p][2] - prev[p][2]) / sum;
            }
            root[0] += move[0];
            root[1] += move[1];
        }
        memcpy(prev, soles, sizeof(prev));
    }
    out[0] = root[0];
    out[1] = root[1];
}

/* Slot s's drift: the angle between the heading and where its hips travel (simulate_travel). */
static void
travel_drift(const struct prim_agent *a, struct slot *s)
{
    double travel[2];
    simulate_travel(a, s, travel);
    s->drift_rad = atan2(travel[0], travel[1]);
}

/*
 * Where the hips would be when the reach begins, if the next action were slot s: a copy of
 * the agent run ahead (the actions after s as the plan has them, uncalibrated). The
 * distance from there to the goal, horizontal; *right: how far the goal lies right of the
 * heading there.
 */
static double
predict_distance(const struct prim_agent *a, const struct slot *s, const struct prefilled *after,
                 size_t n_after, double *right)
{
    struct prim_agent ahead = *a;
    ahead.slot[ahead.next] = *s;
    ahead.next_committed = true;
    ahead.predicting = true;
    ahead.prefilled = after;
    ahead.n_prefilled = n_after;
    /* What the hips are to make up is what this prediction finds: the shift an earlier
     * calibration left (the cycle before, when the adaptive step is calibrated on its own)
     * would be counted twice. */
    ahead.approach_miss = 0.0;
    /* From standing, the walk starts now, as prim_agent_step() starts it. */
    if (ahead.slot[ahead.cur].type == PRIM__AGENT_STAND)
        prim__agent_start_walk(&ahead);
    struct prim_pose pose;
    double dt = a->last_dt > 0.0 ? a->last_dt : 1.0 / 60.0;
    for (double t = 0.0; t < 10.0 && ahead.slot[ahead.cur].type != PRIM__ACTION_REACH; t += dt)
        prim_agent_step(&ahead, dt, &pose);
    double gx = a->goal[0] - ahead.root[0], gz = a->goal[2] - ahead.root[2];
    *right = gz * sin(ahead.heading) - gx * cos(ahead.heading);
    return prim__horizontal_distance(ahead.root, a->goal);
}

/*
 * The last two gait cycles set where the reach begins, so their lengths are not left to
 * the maps' say: the length asked of the map is the one with which the reach begins at the
 * stance's distance, found by secant steps on the agent run ahead; the way the hips drift
 * from the heading (simulated alone) is kept for the turn. Returns how much further than
 * the stance's distance the reach will begin (m; negative: nearer); *right: how far right
 * of the heading the goal will lie then.
 */
static double
calibrate(const struct prim_agent *a, struct prim__planned *p, struct slot *s, double *right)
{
    double want = hypot(a->stance[0], a->stance[1]);
    const struct prim__action_range *r = &a->rt->range[p->type];
    double asked[2] = {0.0, 0.0}, err[2] = {0.0, 0.0}, best_err = HUGE_VAL;
    double filled = (double)NAN; /* the length s holds */
    struct prim__planned best = *p, q = *p;
    /* Every copy commits the actions after p as the plan has them (p is plan[0]): their slots,
     * an LWLR map each (ADAPT, REACH), are filled once for all. */
    struct prefilled after[2];
    size_t n_after = 0;
    for (size_t k = 1; k < a->n_plan && n_after < 2; k++) {
        after[n_after].p = a->plan[k];
        prim__slot_fill(a, &a->plan[k], &after[n_after].s);
        travel_drift(a, &after[n_after++].s);
    }
    for (int it = 0; it < CALIBRATION_STEPS; it++) {
        if (it == 0) /* err: how much further the hips should go; the table's slope first */
            q.length_m = prim__runtime_asked_length(a->rt, p->type, p->length_m);
        else if (it == 1) {
            q.length_m = prim__runtime_asked_length(a->rt, p->type, p->length_m + err[0]);
            /* The table beyond the map's end: a step of the miss itself, inwards. */
            if (fmin(fmax(q.length_m, r->input_lo[0]), r->input_hi[0]) == asked[0])
                q.length_m = asked[0] + err[0];
        } else if (fabs(err[1] - err[0]) > 1e-4)
            q.length_m = asked[1] - err[1] * (asked[1] - asked[0]) / (err[1] - err[0]);
        else
            break;
        q.length_m = fmin(fmax(q.length_m, r->input_lo[0]), r->input_hi[0]);
        if (it > 0 && (q.length_m == asked[0] || (it > 1 && q.length_m == asked[1])))
            break; /* held at the map's end: the same prediction again */
        q.duration_s = prim__runtime_duration(a->rt, p->type, q.length_m, q.turn_rad);
        prim__slot_fill_asked(a, &q, s);
        filled = q.length_m;
        travel_drift(a, s);
        double aside;
        /* How much further than the stance the goal lies then; for a walk that leaves it
         * further aside than the adaptive step can aim for, how much further ahead (such a
         * walk is not taken for one that arrives). */
        double d = predict_distance(a, s, after, n_after, &aside);
        double e = fabs(aside - a->stance[1]) > AIM_BIAS_M
                       ? sqrt(fmax(0.0, d * d - aside * aside)) - a->stance[0]
                       : d - want;
        if (fabs(e) < fabs(best_err)) {
            best_err = e;
            best = q;
            *right = aside;
        }
        if (it >= 2) {
            asked[0] = asked[1];
            err[0] = err[1];
        }
        asked[it >= 1] = q.length_m;
        err[it >= 1] = e;
        if (fabs(e) < CALIBRATION_TOL_M)
            break;
    }
    if (best.length_m != filled) {
        prim__slot_fill_asked(a, &best, s);
        travel_drift(a, s);
    }
    s->length_m = p->length_m;
    return best_err;
}

/*
 * The hips' travel over one cycle of a gait action asked for length_m (at the typical
 * duration, target height height_m), by the agent's own stance rule; rt needs its table and
 * ranges.
 */
static double
agent_travel(struct prim_model *model, const struct prim__runtime *rt, enum prim__action_type type,
             double length_m, double height_m)
{
    struct prim_agent a = {.model = model, .rt = rt};
    struct prim__planned p = {type, length_m, prim__runtime_duration(rt, type, length_m, 0.0),
                              height_m, 0.0};
    struct slot s;
    double travel[2];
    prim__slot_fill_asked(&a, &p, &s);
    simulate_travel(&a, &s, travel);
    return hypot(travel[0], travel[1]);
}

int
prim__approach_ready(struct prim_model *model)
{
    struct prim__runtime *rt = model->runtime;
    int rc = 0;
    pthread_mutex_lock(&rt->lock);
    if (!rt->travel_ready) {
        static const enum prim__action_type gaits[] = {PRIM__ACTION_START, PRIM__ACTION_STEP,
                                                       PRIM__ACTION_ADAPT};
        for (size_t g = 0; g < PRIM_ARRAY_SIZE(gaits); g++) {
            enum prim__action_type t = gaits[g];
            const struct prim__action_range *r = &rt->range[t];
            if (!model->actions[t].present || model->actions[t].lwlr.n == 0)
                continue; /* not tabulated: asked length = travel */
            for (int k = 0; k < PRIM__RUNTIME_GRID; k++) {
                double u = (double)k / (PRIM__RUNTIME_GRID - 1);
                rt->asked[t][k] = r->input_lo[0] + u * (r->input_hi[0] - r->input_lo[0]);
                rt->travel[t][k] =
                    agent_travel(model, rt, t, rt->asked[t][k], model->reach_height_m);
            }
        }
        rc = prim__runtime_finish(model, rt);
        rt->travel_ready = rc == 0;
    }
    pthread_mutex_unlock(&rt->lock);
    return rc;
}

/* Decides the next action, beta before the current one ends. */
void
prim__approach_commit(struct prim_agent *a)
{
    const struct slot *cur = &a->slot[a->cur];
    struct slot *next = &a->slot[a->next];
    if (cur->type == PRIM__ACTION_REACH || !a->has_goal || a->goal_pending) {
        if (cur->type == PRIM__AGENT_STAND)
            *next = *cur;
        else if (cur->type == PRIM__ACTION_REACH)
            *next = a->stand;
        else
            prim__slot_hold(a, cur, PRIM_TAU, next);
        if (cur->type == PRIM__ACTION_REACH)
            a->n_plan = 0;
    } else {
        /*
         * The adaptive step keeps the length planned with the cycle before it, which was
         * calibrated for it (the paper's D2, planned ahead); anything else is replanned from
         * where the hips are.
         */
        bool keep = a->adapt_planned && a->n_plan > 0 && a->plan[0].type == PRIM__ACTION_ADAPT;
        if (!keep)
            prim__approach_replan(a);
        const struct prim__planned *after = a->n_plan > 1 ? &a->plan[1] : NULL;
        bool last_cycle = after != NULL && after->type == PRIM__ACTION_ADAPT;
        if (a->predicting || keep) {
            prim__slot_fill(a, &a->plan[0], next);
            if (keep && !a->predicting) /* the copies have it from the calibration's slot */
                travel_drift(a, next);
        } else if (a->plan[0].type == PRIM__ACTION_ADAPT || last_cycle) {
            a->adapt_planned = last_cycle; /* the copies run ahead keep it too */
            double right = a->stance[1];
            double miss = calibrate(a, &a->plan[0], next, &right);
            /* The adaptive step aims as far further aside as the copies leave the goal
             * short of the stance's side (its arc and its hips' sway, measured). */
            if (last_cycle)
                a->aim_bias = fmax(-AIM_BIAS_M, fmin(AIM_BIAS_M, a->stance[1] - right));
            if (miss > CALIBRATION_SLACK_M && last_cycle) {
                /* Out of the map's range: one more gait cycle, and calibrate the next. */
                a->extra_cycles = 1;
                a->adapt_planned = false;
                prim__approach_replan(a);
                a->extra_cycles = 0;
                prim__slot_fill(a, &a->plan[0], next);
            } else {
                /* Too near even at the shortest cycle: the adaptive step is calibrated on
                 * its own when it comes. */
                if (miss < -CALIBRATION_SLACK_M && last_cycle)
                    a->adapt_planned = false;
                double d = prim__horizontal_distance(a->root, a->goal);
                a->approach_miss = fmax(-CALIBRATION_HOLD_M, fmin(CALIBRATION_SLACK_M, miss));
                /* Nearer still than the hips make up (a goal closer than the shortest
                 * adaptive step goes): the reach after it travels less far forward, as the
                 * data's reaches begun nearer do. */
                a->reach_nearer = a->plan[0].type == PRIM__ACTION_ADAPT
                                      ? fmin(0.0, miss - a->approach_miss)
                                      : 0.0;
                a->approach_dir[0] = d > 1e-6 ? (a->goal[0] - a->root[0]) / d : 0.0;
                a->approach_dir[1] = d > 1e-6 ? (a->goal[2] - a->root[2]) / d : 0.0;
            }
        } else if (a->plan[0].type == PRIM__ACTION_REACH && a->reach_nearer < 0.0) {
            struct prim__planned reach = a->plan[0];
            const struct prim__action_range *r = &a->rt->range[PRIM__ACTION_REACH];
            reach.length_m = fmax(r->input_lo[0], reach.length_m + a->reach_nearer);
            prim__slot_fill(a, &reach, next);
        } else {
            prim__slot_fill(a, &a->plan[0], next);
        }
    }
    a->next_committed = true;
}
