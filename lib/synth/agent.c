/* SPDX-License-Identifier: MIT */
/*
 * agent.c - one character walking to a goal and reaching for it (prim.h, "Agents"): its
 * state machine, one action a period of its leading oscillator, and the API. The signals are
 * mix.c's, an action's weights slot.c's, the plan and its calibration approach.c's, the
 * reach reach.c's, the pose from the signals body.c's, the feet feet.c's, the IK limb.c's.
 *
 * Per frame (prim_agent_step):
 *  1. The Hopf network advances (hopf.c); the leader's phase phi in [0, 2 pi) is the
 *     progress through the current action, one period an action; at its wrap the next one
 *     begins (prim__agent_begin_action), committed beta before (prim__approach_commit).
 *  2.-4. The signals of the actions in play (mix.c): sources, Eq. 1 and 2, smoothed;
 *     exponential maps to quaternions; the hips turned to the heading, which swings towards
 *     the goal over each gait cycle, at the even rate that training took out of the data's
 *     turns.
 *  5. The feet (feet.c): a foot meets the floor at its heel (learned from the data) and
 *     its toe; each of them on the floor keeps the place it was put down at (heel strike,
 *     foot flat, heel off, toe off as the pose rolls the foot). The root moves as those
 *     points say, at the height that puts them on the floor, and the legs bend by IK to
 *     take up the rest: a flat foot turns with its two points, a foot let go springs back
 *     to the pose's swing, every foot stays above the floor and a swinging one clear of it.
 *  6. In the reach, the arm (and the spine, for a target beyond it) is drawn onto the
 *     target (reach.c).
 * A standing agent holds one pose (an action with zero weights); a new goal starts from it
 * through the same blend.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "agent.h"
#include "body.h"
#include "hopf.h"
#include "model.h"
#include "planner.h"
#include "private.h"

#define COUPLING 4.0       /* followers' coupling k: they meet the leader at rate >= 3/s */
#define LEFT_HAND_RAD 0.35 /* a goal this far left of the heading is reached with the left hand */
/* A gait cycle turns this much further either way than its map was asked for (the goal seen
 * from where the cycle really begins), rad. */
#define TURN_CORRECTION_RAD 0.35

/* A slot's action as prim.h numbers it (an agent never plays STOP: it stands instead). */
static enum prim_action
public_action(int type)
{
    switch (type) {
    case PRIM__ACTION_START:
        return PRIM_ACTION_START;
    case PRIM__ACTION_STEP:
        return PRIM_ACTION_STEP;
    case PRIM__ACTION_ADAPT:
        return PRIM_ACTION_ADAPT;
    case PRIM__ACTION_REACH:
        return PRIM_ACTION_REACH;
    default:
        return PRIM_ACTION_STAND;
    }
}

/*
 * A walk from standing begins: the start (committed) becomes the action at phase 0, and
 * blends in from the held pose over [0, beta), where its poses are the data's first.
 * (Blending over the held pose's last beta would show the start's periodic part before its
 * beginning: the end of its cycle, a foot forward, a shuffle.)
 */
void
prim__agent_start_walk(struct prim_agent *a)
{
    /* A mirrored start's hips face as far right of the heading as the stand's face left. */
    a->start_turn = a->gait_mirrored ? -2.0 * prim__slot_held_yaw(&a->stand) : 0.0;
    a->heading -= a->start_turn;
    prim__agent_begin_action(a);
    prim__hopf_init(&a->net, a->net.omega, COUPLING, (unsigned)a->rt->n_sources, 0.0);
    a->phase_prev = 0.0;
}

/* A new action begins at the phase wrap. */
void
prim__agent_begin_action(struct prim_agent *a)
{
    if (!a->next_committed)
        prim__approach_commit(a);
    int old_prev = a->prev;
    a->prev = a->cur;
    a->cur = a->next;
    a->next = old_prev;
    a->have_prev = true;
    a->next_committed = false;
    a->rising = false;
    const struct slot *cur = &a->slot[a->cur];
    a->net.omega = PRIM_TAU / cur->duration_s;
    a->heading0 = a->heading;
    a->turn = 0.0;
    a->reach_active = false;
    a->action_root[0] = a->root[0];
    a->action_root[1] = a->root[2];
    if (cur->type != PRIM__AGENT_STAND && a->has_goal) {
        double want = prim__approach_turn(a, cur, a->root, a->heading);
        /* A gait cycle turns as its map was asked, give or take the correction; the adaptive
         * step and the stop aim as far as an action whose map does not turn can; the reach
         * stands. */
        bool gait = cur->type == PRIM__ACTION_START || cur->type == PRIM__ACTION_STEP;
        double aim = cur->type == PRIM__ACTION_REACH ? 0.0 : PRIM__PLAN_AIM_RAD;
        double lo = gait ? cur->turn_rad - TURN_CORRECTION_RAD : -aim;
        double hi = gait ? cur->turn_rad + TURN_CORRECTION_RAD : aim;
        double most = a->rt->range[cur->type].turn_hi_rad; /* never further than the data */
        if (gait && most > 0.0) {
            lo = fmax(lo, -most);
            hi = fmin(hi, most);
        }
        a->turn = fmax(lo, fmin(hi, want));
    }
    if (a->n_plan > 0 && (int)a->plan[0].type == cur->type) {
        memmove(a->plan, a->plan + 1, (a->n_plan - 1) * sizeof(a->plan[0]));
        a->n_plan--;
    }
    if (cur->type == PRIM__ACTION_REACH && !a->predicting)
        prim__reach_plan(a);
    if (cur->type == PRIM__AGENT_STAND && a->slot[a->prev].type == PRIM__ACTION_REACH) {
        if (a->has_goal) /* not for a goal dropped by prim_agent_stop */
            a->events |= PRIM_EVENT_REACHED;
        a->has_goal = false;
        /* Up from the reach's last pose, held, over the stand's first period. */
        prim__slot_hold(a, &a->slot[a->prev], PRIM_TAU, &a->slot[a->prev]);
        a->rising = true;
    }
    int was = a->slot[a->prev].type;
    if (cur->type == PRIM__AGENT_STAND && was != PRIM__AGENT_STAND && was != PRIM__ACTION_REACH) {
        /* A walk stopped (prim_agent_stop) ends in its last cycle's last pose, held
         * (prim__approach_commit): from it the agent rises into its stand, as after a reach. */
        a->slot[a->prev] = *cur;
        a->slot[a->cur] = a->stand;
        a->rising = true;
    }
    if (cur->type != PRIM__AGENT_STAND || was != PRIM__AGENT_STAND)
        a->events |= PRIM_EVENT_ACTION; /* standing on is no new action */
    if (a->has_next_goal && cur->type == PRIM__AGENT_STAND && !a->predicting) {
        double goal[3]; /* the goal given during the reach, now that it has ended */
        memcpy(goal, a->next_goal, sizeof(goal));
        a->has_next_goal = false;
        prim_agent_set_goal(a, goal, NULL);
    }
}

int
prim_agent_new(struct prim_model *model, const struct prim_agent_options *opt,
               struct prim_agent **out)
{
    if (model == NULL || out == NULL || model->runtime == NULL ||
        !model->actions[PRIM__ACTION_REACH].present ||
        !model->actions[PRIM__ACTION_ADAPT].present || !model->actions[PRIM__ACTION_STEP].present ||
        !model->actions[PRIM__ACTION_START].present)
        return PRIM_EINVAL;
    /* The first version of the struct ends with evaluator. */
    struct prim_agent_options given = PRIM_AGENT_OPTIONS_INIT;
    if (opt != NULL && prim__options_read(&given, sizeof(given), opt,
                                          offsetof(struct prim_agent_options, evaluator) +
                                              sizeof(opt->evaluator)) != 0)
        return PRIM_EINVAL;
    opt = &given;
    if (!isfinite(opt->x_m) || !isfinite(opt->z_m) || !isfinite(opt->heading_rad) ||
        (opt->evaluator != PRIM_EVALUATOR_FAST && opt->evaluator != PRIM_EVALUATOR_LIBSVM))
        return PRIM_EINVAL;
    int rc = prim__approach_ready(model);
    if (rc != 0)
        return rc;
    struct prim_agent *a = prim__calloc(1, sizeof(*a));
    if (a == NULL)
        return PRIM_ENOMEM;
    a->model = prim_model_ref(model);
    a->rt = model->runtime;
    a->evaluator = opt->evaluator;
    a->heading = a->heading0 = opt->heading_rad;
    a->stance[0] = model->comfort_m;
    a->stance_height = (double)NAN; /* made for the first goal */
    a->reach_height = (double)NAN;
    a->root[0] = opt->x_m;
    a->root[2] = opt->z_m;
    a->reach_miss = (double)NAN;
    a->prev = 0;
    a->cur = 1;
    a->next = 2;
    /* Standing as a walk starts: the start step's first pose, held. */
    struct prim__planned start = {PRIM__ACTION_START, a->rt->range[PRIM__ACTION_START].length_typ_m,
                                  a->rt->range[PRIM__ACTION_START].duration_typ_s, 0.0, 0.0};
    struct slot first;
    prim__slot_fill(a, &start, &first);
    prim__slot_hold(a, &first, 0.0, &a->slot[a->cur]);
    a->stand = a->slot[a->cur];
    /* Its hips face the spawn heading exactly (the start's first pose has them some
     * degrees off its heading). */
    a->heading = a->heading0 = opt->heading_rad - prim__slot_held_yaw(&a->slot[a->cur]);
    prim__hopf_init(&a->net, PRIM__AGENT_STAND_OMEGA, COUPLING, (unsigned)a->rt->n_sources,
                    PRIM__AGENT_BETA);
    a->phase_prev = PRIM__AGENT_BETA;
    *out = a;
    return 0;
}

void
prim_agent_free(struct prim_agent *agent)
{
    if (agent == NULL)
        return;
    prim_model_unref(agent->model);
    free(agent);
}

/*
 * The decimals (2 or more) at which value, beyond bound, still prints beyond it: rounded to
 * fewer, a height just out of range would read as the bound itself, in range.
 */
static int
decimals_apart(double value, double bound)
{
    for (int d = 2; d < 17; d++) {
        char v[64], b[64];
        snprintf(v, sizeof(v), "%.*f", d, value);
        snprintf(b, sizeof(b), "%.*f", d, bound);
        double pv = strtod(v, NULL), pb = strtod(b, NULL);
        if (value > bound ? pv > pb : pv < pb)
            return d;
    }
    return 17;
}

/* The plan in play given up (a new goal, or none): the next action is planned afresh, the
 * adaptive step's length not yet fixed and no gait cycle added. */
static void
drop_plan(struct prim_agent *agent)
{
    agent->adapt_planned = false;
    agent->extra_cycles = 0;
    agent->n_plan = 0;
}

int
prim_agent_set_goal(struct prim_agent *agent, const double target[3], struct prim_error *err)
{
    if (agent == NULL || target == NULL)
        return prim__error(err, PRIM_EINVAL, NULL, 0, "expected an agent and a target");
    for (int k = 0; k < 3; k++)
        if (!isfinite(target[k]))
            return prim__error(err, PRIM_EINVAL, NULL, 0, "expected a finite target position");
    const struct prim__action_range *r = &agent->rt->range[PRIM__ACTION_REACH];
    if (target[1] < r->height_lo_m || target[1] > r->height_hi_m) {
        int d =
            decimals_apart(target[1], target[1] < r->height_lo_m ? r->height_lo_m : r->height_hi_m);
        return prim__error(err, PRIM_ERANGE, NULL, 0,
                           "expected a target height between %.*f and %.*f m (the reaches "
                           "trained on), got %.*f",
                           d, r->height_lo_m, d, r->height_hi_m, d, target[1]);
    }
    if (prim__horizontal_distance(agent->root, target) > PRIM_AGENT_MAX_GOAL_M)
        return prim__error(err, PRIM_ERANGE, NULL, 0,
                           "expected a target within %.0f m of the agent", PRIM_AGENT_MAX_GOAL_M);
    /* Once the reach has begun, it goes on to its end for the goal it began for, and a new
     * goal is taken then (prim__agent_begin_action): neither is lost. */
    int in_play = agent->slot[agent->cur].type;
    if (in_play == PRIM__ACTION_ADAPT || in_play == PRIM__ACTION_REACH) {
        memcpy(agent->next_goal, target, sizeof(agent->next_goal));
        agent->has_next_goal = true;
        return 0;
    }
    memcpy(agent->goal, target, sizeof(agent->goal));
    /* A goal on the left is reached with the left hand: the reach mirrored (one behind, with
     * the right, either way round). */
    double gx = target[0] - agent->root[0], gz = target[2] - agent->root[2];
    double ahead = gx * sin(agent->heading) + gz * cos(agent->heading);
    double left = gx * cos(agent->heading) - gz * sin(agent->heading);
    double side = atan2(left, ahead);
    bool left_hand = side > LEFT_HAND_RAD && side < PRIM_PI - LEFT_HAND_RAD;
    if (agent->goal[1] != agent->stance_height || left_hand != agent->left_hand) {
        agent->left_hand = left_hand;
        prim__reach_stance(agent);
    }
    bool standing = agent->slot[agent->cur].type == PRIM__AGENT_STAND;
    agent->has_goal = true;
    agent->goal_pending = standing;
    drop_plan(agent);
    agent->approach_miss = 0.0;
    agent->reach_nearer = 0.0;
    agent->aim_bias = 0.0;
    prim__approach_replan(agent);
    return 0;
}

/* Touches the memory the next step reads first, a cache line at a time. */
static void
prefetch_span(const void *p, size_t bytes)
{
    for (size_t o = 0; o < bytes; o += 64)
        __builtin_prefetch((const char *)p + o);
}

/*
 * after_next: the fields before slot. next: its current slot's rows up to the model's source
 * count (the slot's own count would be a miss on a line nobody has asked for yet). Reading
 * next->cur finds the line the call before asked for. Fetched one agent a call, that read
 * was a miss, which a second stage ahead halved (tests/bench/README.md).
 */
void
prim_agent_prefetch(const struct prim_agent *next, const struct prim_agent *after_next)
{
    if (after_next != NULL)
        prefetch_span(after_next, offsetof(struct prim_agent, slot));
    if (next != NULL) {
        const struct slot *s = &next->slot[next->cur];
        prefetch_span(s, offsetof(struct slot, w) + next->rt->n_sources * sizeof(s->w[0]));
    }
}

int
prim_agent_step(struct prim_agent *a, double dt, struct prim_pose *out)
{
    if (a == NULL || out == NULL || !(dt > 0.0 && dt <= 1.0))
        return PRIM_EINVAL;
    const struct prim_model *m = a->model;
    a->events = 0;
    a->last_dt = dt;
    prim__hopf_step(&a->net, dt);
    double phi = prim__hopf_phase(a->net.leader);

    /* A goal set while standing: the walk starts (prim__agent_start_walk) at once, its first frame
     * a step in, whatever the stand's phase (the stand's slots are one held pose, so no blend of
     * them is cut short); only a rise (after a reach or a stop) is let finish first. */
    if (a->goal_pending && !a->rising) {
        a->goal_pending = false;
        prim__approach_commit(a);
        prim__agent_start_walk(a);
        prim__hopf_step(&a->net, dt);
        phi = prim__hopf_phase(a->net.leader);
    }
    if (phi < a->phase_prev - PRIM_PI)
        prim__agent_begin_action(a);
    if (!a->next_committed && phi >= PRIM_TAU - PRIM__AGENT_BETA)
        prim__approach_commit(a);
    a->phase_prev = phi;

    double sig[PRIM__SIGNALS];
    const struct prim__body_part *part = a->predicting ? &prim__body_legs : &prim__body_whole;
    prim__mix_now(a, part, phi, sig);
    prim__mix_smooth(a, part, dt, sig);
    /* The heading turns along the line training took out of the data's hips (signals.h), so
     * that the hips' own sway, learned about it, comes back as it was. */
    double u = phi / PRIM_TAU;
    a->heading = a->heading0 + a->turn * u;
    if (a->slot[a->cur].type == PRIM__ACTION_START && phi < PRIM__AGENT_BETA)
        a->heading += a->start_turn * (1.0 - prim__agent_blend_alpha(phi));

    double rot[PRIM_JOINT_COUNT * 4], wr[PRIM_JOINT_COUNT * 4], pos[PRIM_JOINT_COUNT * 3];
    double soles[4][3];
    prim__body_pose(part, sig, a->heading, rot);
    /* World poses are read by the feet, and by the reach's arm and spine: outside the reach
     * the legs' 7 joints are all that is needed of the 17. */
    bool reaching = a->reach_active && a->slot[a->cur].type == PRIM__ACTION_REACH;
    prim__body_fk(m, reaching ? part : &prim__body_legs, rot, wr, pos);
    prim__body_soles(m, wr, pos, soles);
    prim__feet_place(a, dt, soles, rot, wr, pos);

    if (reaching)
        prim__reach_arm(a, phi, rot, wr, pos);

    memcpy(out->root, a->root, sizeof(out->root));
    memcpy(out->rot, rot, sizeof(out->rot));
    out->kind = public_action(a->slot[a->cur].type);
    out->action = prim_action_name(out->kind);
    out->phase = u;
    out->events = a->events;
    return 0;
}

size_t
prim_agent_plan(const struct prim_agent *agent, struct prim_plan_action *out, size_t max)
{
    size_t n = 0;
    const struct slot *cur = &agent->slot[agent->cur];
    if (cur->type != PRIM__AGENT_STAND) {
        if (n < max) {
            enum prim_action kind = public_action(cur->type);
            out[n] = (struct prim_plan_action){kind, prim_action_name(kind), cur->length_m,
                                               cur->duration_s};
        }
        n++;
    }
    for (size_t i = 0; i < agent->n_plan; i++, n++)
        if (n < max) {
            enum prim_action kind = public_action((int)agent->plan[i].type);
            out[n] = (struct prim_plan_action){kind, prim_action_name(kind),
                                               agent->plan[i].length_m, agent->plan[i].duration_s};
        }
    return n;
}

double
prim_agent_reach_miss(const struct prim_agent *agent)
{
    return agent->reach_miss;
}

double
prim_agent_stance_m(const struct prim_agent *agent)
{
    return isnan(agent->stance_height) ? (double)NAN : hypot(agent->stance[0], agent->stance[1]);
}

bool
prim_agent_goal(const struct prim_agent *agent, double target[3])
{
    if (agent->has_goal)
        memcpy(target, agent->goal, sizeof(agent->goal));
    return agent->has_goal;
}

int
prim_agent_stop(struct prim_agent *agent)
{
    if (agent == NULL)
        return PRIM_EINVAL;
    /* No goal: the action in play ends as it was committed, and then the next is a stand
     * (prim__approach_commit), risen into from the walk's last pose (prim__agent_begin_action). */
    agent->has_goal = false;
    agent->has_next_goal = false;
    agent->goal_pending = false;
    drop_plan(agent);
    return 0;
}
