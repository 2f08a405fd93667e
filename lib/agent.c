/* SPDX-License-Identifier: MIT */
/*
 * agent.c - one character walking to a goal and reaching for it (prim.h, "Agents"): its
 * actions, their weights and the feet; the pose from the signals is body.c's, the IK limb.c's.
 *
 * Per frame (prim_agent_step):
 *  1. The Hopf network advances (hopf.c); the leader's phase phi in [0, 2 pi) is the
 *     progress through the current action, one period an action.
 *  2. Sources: follower j's state rotated by each delay, through the tabulated maps
 *     (evaluator.c) or libsvm (svr.c): s_j(t - tau_ij) for the 51 signals.
 *  3. Eq. 1 with the weights of the current action, blended with the next one's over
 *     phi in [2 pi - beta, 2 pi) and with the previous one's over [0, beta) by Eq. 2; the
 *     non-periodic weights by the paper's sign rule (section 2.4), which with
 *     s0 = cos(phi / 2) and phi counted from the transition makes their term
 *     ((alpha - 1) W0_prev + alpha W0_next) cos(phi / 2) on both sides: continuous.
 *  4. A critically damped follower smooths the signals (a non-periodic action rebuilt from
 *     periodic sources rings near its ends); exponential maps to quaternions; the hips
 *     turned to the heading, which swings towards the goal over each gait cycle, at the even
 *     rate that training took out of the data's turns.
 *  5. The feet (feet.c): a foot meets the floor at its heel (learned from the data) and
 *     its toe; each of them on the floor keeps the place it was put down at (heel strike,
 *     foot flat, heel off, toe off as the pose rolls the foot). The root moves as those
 *     points say, at the height that puts them on the floor, and the legs bend by IK to
 *     take up the rest: a flat foot turns with its two points, a foot let go springs back
 *     to the pose's swing, every foot stays above the floor and a swinging one clear of it.
 *  6. In the reach, the arm (and the spine, for a target beyond it) is drawn onto the
 *     target by two-bone IK, fully at the moment the primitives bring the hand closest.
 * Weights come from the LWLR map of each action at the step length the planner gave it
 * (planner.c), looked up when the action is committed, beta before it begins; the last
 * gait cycle before the adaptive step is calibrated on a copy of the agent run ahead (its
 * hips and legs alone: where the root goes depends on nothing else), so that the reach
 * begins at the stance from which the learned reach for the goal's height, its map asked
 * for the height that brings the palm there, brings the palm to the goal (reach_stance):
 * that far from it, the goal a little to the right, the adaptive step aiming aside by as
 * much as the copies found. A standing agent holds one pose (an action with zero
 * weights); a new goal starts from it through the same blend.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "agent.h"
#include "body.h"
#include "hopf.h"
#include "limb.h"
#include "model.h"
#include "planner.h"
#include "private.h"
#include "quat.h"
#include "signals.h"

#define COUPLING 4.0           /* followers' coupling k: they meet the leader at rate >= 3/s */
#define STAND_OMEGA 4.0        /* rad/s: the oscillator idles at this rate while standing */
#define KEEP_PLAN_RAD 0.5      /* a replan keeps the plan's cycles for a goal this near ahead */
#define CALIBRATION_STEPS 4    /* predictions at most per calibration */
#define CALIBRATION_TOL_M 0.03 /* one this close is kept: the hips make up the rest */
/* A reach calibrated to begin this much too far adds a cycle; less, the hips make it up. */
#define CALIBRATION_SLACK_M 0.05
/* One too near by up to this, where no shorter step is in the data, the hips hold back. */
#define CALIBRATION_HOLD_M 0.1
#define SMOOTH_HZ 10.0          /* the signals' smoothing, Hz */
#define REACH_HEIGHT_STEPS 4    /* secant steps on the height the reach's map is asked for */
#define REACH_HEIGHT_TOL_M 0.01 /* ... until the palm comes this near the goal's height */
#define REACH_SPAN 0.97    /* the spine bends until the arm need stretch no further than this */
#define HOLD_S 0.6         /* s: the hand stays on the target this long */
#define LEFT_HAND_RAD 0.35 /* a goal this far left of the heading is reached with the left hand */
/* The adaptive step aims aside by at most this much more than the stance (m): further off, the
 * copies saw a walk that cannot turn to the goal in time, and the aim would only add to it. */
#define AIM_BIAS_M 0.15

/* A gait cycle turns this much further either way than its map was asked for (the goal seen
 * from where the cycle really begins), rad. */
#define TURN_CORRECTION_RAD 0.35
/* A turn this small is asked of the map's table at no turn (runtime.h); a larger one of the
 * LWLR map itself, some 300 000 instructions once a turning cycle. */
#define TABLE_TURN_RAD 0.05

/* ---- Poses ---------------------------------------------------------------------------- */

static const char *
action_name(int type)
{
    return type == PRIM__AGENT_STAND ? "stand" : prim__action_name((enum prim__action_type)type);
}

/*
 * Source values of the current network state: src[j][i] = s_j(t - tau_ij), i in part. phi:
 * the leader's phase, its state's angle (prim__hopf_phase).
 */
static void
sources_now(const struct prim_agent *a, const struct prim__body_part *part, size_t n_sources,
            double phi, float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS])
{
    const struct prim__runtime *rt = a->rt;
    const double *leader = a->net.leader;
    double r = 0.0, theta = 0.0;
    uint32_t turns = 0;
    for (size_t j = 0; j < n_sources; j++) {
        const double *z = a->net.follower[j], *before = a->net.follower[j > 0 ? j - 1 : 0];
        const double *delta = &rt->delta[j * PRIM__SIGNALS];
        /* Followers on the leader (where they stay: hopf.c) share its polar state, whose
         * angle is phi, already known. */
        if (j == 0 || z[0] != before[0] || z[1] != before[1]) {
            r = sqrt(z[0] * z[0] + z[1] * z[1]);
            theta = z[0] == leader[0] && z[1] == leader[1] ? phi : atan2(z[1], z[0]);
            turns = prim__source_table_turns(theta);
        }
        bool on_cycle = fabs(r - 1.0) <= PRIM__SOURCE_TABLE_CYCLE_BAND;
        for (size_t g = 0; g < part->n_spans; g++) {
            size_t first = part->span[g].first, n = part->span[g].n;
            if (a->evaluator == PRIM_EVALUATOR_FAST && on_cycle) {
                prim__source_table_eval_cycle(rt->table, j, turns,
                                              &rt->delta_turns[j * PRIM__SIGNALS + first], n,
                                              src[j] + first);
                continue;
            }
            double v[PRIM__SIGNALS];
            if (a->evaluator == PRIM_EVALUATOR_FAST) {
                prim__source_table_eval_delayed(rt->table, j, r, theta, delta + first, n, v);
            } else {
                for (size_t i = 0; i < n; i++) {
                    double c = cos(delta[first + i]), s = sin(delta[first + i]);
                    v[i] = prim__svr_predict(a->model->svr[j], c * z[0] + s * z[1],
                                             -s * z[0] + c * z[1]);
                }
            }
            for (size_t i = 0; i < n; i++)
                src[j][first + i] = (float)v[i];
        }
    }
}

/* Sources on the cycle at phase phi (for poses computed ahead: holds, the reach's path). */
static void
sources_at(const struct prim_agent *a, const struct prim__body_part *part, double phi,
           float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS])
{
    const struct prim__runtime *rt = a->rt;
    uint32_t turns = prim__source_table_turns(phi);
    for (size_t j = 0; j < rt->n_sources; j++)
        for (size_t g = 0; g < part->n_spans; g++) {
            size_t first = part->span[g].first;
            prim__source_table_eval_cycle(rt->table, j, turns,
                                          &rt->delta_turns[j * PRIM__SIGNALS + first],
                                          part->span[g].n, src[j] + first);
        }
}

/* GCC's and Clang's vectors: SSE2 on x86-64, NEON on arm64, the same arithmetic per lane. */
typedef float float4 __attribute__((vector_size(16)));
typedef double double2 __attribute__((vector_size(16)));

static inline float4
load4(const float *p)
{
    float4 v;
    memcpy(&v, p, sizeof(v));
    return v;
}

/*
 * Eq. 1 for one slot without s0: m + sum_j w_j s_j, in float four signals at a time: the
 * weights are kept in float and the sources evaluated in float, and the sum's rounding
 * (1e-7 rad) is far below the sources' own error.
 */
static void
periodic_part(const struct slot *s, const struct prim__body_part *part, size_t n_sources,
              float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS], double out[PRIM__SIGNALS])
{
    for (size_t g = 0; g < part->n_spans; g++) {
        size_t i = part->span[g].first, last = i + part->span[g].n;
        for (; i + 4 <= last; i += 4) {
            float4 sum = load4(&s->mean[i]);
            for (size_t j = 0; j < n_sources; j++)
                sum += load4(&s->w[j][i]) * load4(&src[j][i]);
            for (int k = 0; k < 4; k++)
                out[i + k] = (double)sum[k];
        }
        for (; i < last; i++) {
            float sum = s->mean[i];
            for (size_t j = 0; j < n_sources; j++)
                sum += s->w[j][i] * src[j][i];
            out[i] = (double)sum;
        }
    }
}

/* Eq. 1 for one slot alone on the cycle at phase phi, s0 = cos(phi / 2) (for poses computed
 * ahead: holds, the slot's travel, the reach's path). */
static void
slot_signals_at(const struct prim_agent *a, const struct slot *s,
                const struct prim__body_part *part, double phi, double sig[PRIM__SIGNALS])
{
    float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS];
    double s0 = cos(0.5 * phi);
    if (s->mirrored)
        memset(sig, 0, PRIM__SIGNALS * sizeof(double));
    sources_at(a, part, phi, src);
    periodic_part(s, part, s->n_sources, src, sig);
    for (size_t g = 0; g < part->n_spans; g++)
        for (size_t i = part->span[g].first; i < part->span[g].first + part->span[g].n; i++)
            sig[i] += (double)s->w0[i] * s0;
    if (s->mirrored)
        prim__signals_mirror(sig, 1);
}

/*
 * The slots Eq. 2 blends at phase phi: the current one (to) alone, from NULL; or the current
 * into the next over [2 pi - beta, 2 pi), the previous into the current over [0, beta).
 * Returns phi counted from the transition (negative before it).
 */
double
prim__agent_blend_window(const struct prim_agent *a, double phi, const struct slot **from,
                         const struct slot **to)
{
    *from = NULL;
    *to = &a->slot[a->cur];
    if (a->rising) { /* over the whole period, counted as Eq. 2's window from -beta to beta */
        *from = &a->slot[a->prev];
        return PRIM__AGENT_BETA * (phi / PRIM_PI - 1.0);
    }
    bool rise_next =
        a->slot[a->cur].type == PRIM__ACTION_REACH && a->slot[a->next].type == PRIM__AGENT_STAND;
    if (phi >= PRIM_TAU - PRIM__AGENT_BETA && a->next_committed && !rise_next) {
        *from = *to;
        *to = &a->slot[a->next];
        return phi - PRIM_TAU;
    }
    if (phi < PRIM__AGENT_BETA && a->have_prev)
        *from = &a->slot[a->prev];
    return phi;
}

/* Eq. 1 for slot s from the sources evaluated, s0 given; mirrored if the slot is (its spans
 * are closed under the mirror: the legs, the trunk, the arms in pairs). */
static void
slot_from_sources(const struct slot *s, const struct prim__body_part *part,
                  float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS], double s0,
                  double out[PRIM__SIGNALS])
{
    if (s->mirrored)
        memset(out, 0, PRIM__SIGNALS * sizeof(double));
    periodic_part(s, part, s->n_sources, src, out);
    for (size_t g = 0; g < part->n_spans; g++)
        for (size_t i = part->span[g].first; i < part->span[g].first + part->span[g].n; i++)
            out[i] += (double)s->w0[i] * s0;
    if (s->mirrored)
        prim__signals_mirror(out, 1);
}

/*
 * The signals at phase phi of the current action, blended with its neighbours (Eq. 2),
 * from the network's state: only the sources the actions in play mix are evaluated.
 */
static void
signals_now(const struct prim_agent *a, const struct prim__body_part *part, double phi,
            double sig[PRIM__SIGNALS])
{
    float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS];
    const struct slot *from, *to;
    double signed_phi = prim__agent_blend_window(a, phi, &from, &to);
    if (from == NULL) {
        const struct slot *s = &a->slot[a->cur];
        sources_now(a, part, s->n_sources, phi, src);
        slot_from_sources(s, part, src, cos(0.5 * phi), sig);
        return;
    }
    /* Eq. 2, the paper's sign rule for s0: the slot left takes it as its end, -s0. */
    double alpha = prim__agent_blend_alpha(signed_phi);
    double s0 = cos(0.5 * signed_phi), x[PRIM__SIGNALS];
    sources_now(a, part, from->n_sources > to->n_sources ? from->n_sources : to->n_sources, phi,
                src);
    slot_from_sources(from, part, src, -s0, sig);
    slot_from_sources(to, part, src, s0, x);
    for (size_t g = 0; g < part->n_spans; g++)
        for (size_t i = part->span[g].first; i < part->span[g].first + part->span[g].n; i++)
            sig[i] = (1.0 - alpha) * sig[i] + alpha * x[i];
}

/*
 * A critically damped follower (natural frequency SMOOTH_HZ) on the 51 signals: a
 * non-periodic action rebuilt from periodic sources rings near the ends of its period
 * (up to 0.2 rad in a frame at the start of the reach), which no joint does; walking and
 * reaching themselves lie below 5 Hz and lag by 1 / (pi SMOOTH_HZ) s. Replaces sig with the
 * follower's state.
 */
static void
smooth_signals(struct prim_agent *a, const struct prim__body_part *part, double dt,
               double sig[PRIM__SIGNALS])
{
    double w = PRIM_TAU * SMOOTH_HZ;
    int n = (int)ceil(dt * w / 0.5); /* substeps keep the semi-implicit Euler accurate */
    double h = dt / n, k = h * w * w, d = 1.0 - 2.0 * w * h;
    /*
     * A substep, rate' = rate + h (w^2 (x - pos) - 2 w rate) and pos' = pos + h rate', is
     * (pos, rate) <- S (pos, rate) + u x for the frame's input x: the n of them compose to
     * one such map (m, c), made once for all the signals.
     */
    const double S[2][2] = {{1.0 - h * k, h * d}, {-k, d}}, u[2] = {h * k, k};
    double m[2][2] = {{1.0, 0.0}, {0.0, 1.0}}, c[2] = {0.0, 0.0};
    for (int step = 0; step < n; step++) {
        double next[2][2], next_c[2];
        for (int r = 0; r < 2; r++) {
            for (int q = 0; q < 2; q++)
                next[r][q] = S[r][0] * m[0][q] + S[r][1] * m[1][q];
            next_c[r] = S[r][0] * c[0] + S[r][1] * c[1] + u[r];
        }
        memcpy(m, next, sizeof(m));
        memcpy(c, next_c, sizeof(c));
    }
    for (size_t g = 0; g < part->n_spans; g++)
        for (size_t i = part->span[g].first; i < part->span[g].first + part->span[g].n; i++) {
            double x = sig[i], pos = a->sig[i], rate = a->sig_rate[i];
            a->sig[i] = sig[i] = a->smoothed ? m[0][0] * pos + m[0][1] * rate + c[0] * x : x;
            a->sig_rate[i] = a->smoothed ? m[1][0] * pos + m[1][1] * rate + c[1] * x : 0.0;
        }
    a->smoothed = true;
}

/* ---- Slots ---------------------------------------------------------------------------- */

/* The weights of an action from its LWLR map asked for p's length (the type's defaults if
 * it fails). */
static void
fill_slot_asked(const struct prim_agent *a, const struct prim__planned *p, struct slot *s)
{
    const struct prim__action_model *am = &a->model->actions[p->type];
    const struct prim__action_range *r = &a->rt->range[p->type];
    bool turns = r->turn_hi_rad > 0.0;
    double q[3] = {p->length_m, p->duration_s, turns ? p->turn_rad : p->height_m};
    for (size_t k = 0; k < am->n_inputs; k++)
        q[k] = fmin(fmax(q[k], r->input_lo[k]), r->input_hi[k]);
    double y[PRIM__SIGNALS * (2 + PRIM__AGENT_MAX_SOURCES)];
    bool tabled = !(turns && fabs(q[2]) >= TABLE_TURN_RAD) &&
                  prim__runtime_map(a->rt, a->model, p->type, q[0], q[1], y);
    if (!tabled && prim__lwlr_eval(&am->lwlr, q, y) != 0)
        memcpy(y, am->defaults, prim__action_outputs(am->n_sources) * sizeof(double));
    memset(s, 0, sizeof(*s));
    s->type = (int)p->type;
    s->mirrored = p->type == PRIM__ACTION_REACH && a->left_hand;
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
static void
fill_slot(const struct prim_agent *a, const struct prim__planned *p, struct slot *s)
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
    fill_slot_asked(a, &asked, s);
    s->length_m = p->length_m;
}

/* A held pose: the signals of slot `from` at phase phi, constant. */
static void
hold_slot(const struct prim_agent *a, const struct slot *from, double phi, struct slot *s)
{
    double sig[PRIM__SIGNALS];
    slot_signals_at(a, from, &prim__body_whole, phi, sig);
    struct slot held = {.type = PRIM__AGENT_STAND, .duration_s = PRIM_TAU / STAND_OMEGA};
    for (size_t i = 0; i < PRIM__SIGNALS; i++)
        held.mean[i] = (float)sig[i];
    *s = held;
}

/* How far a held pose's hips face to the left of the heading (rad). */
static double
held_yaw(const struct slot *held)
{
    double v[3] = {held->mean[0], held->mean[1], held->mean[2]}, q[4];
    prim__quat_from_expmap(q, v);
    return prim__heading(q);
}

/* ---- Planning ------------------------------------------------------------------------- */

static double
horizontal_distance(const double a[3], const double b[3])
{
    return hypot(a[0] - b[0], a[2] - b[2]);
}

/* The heading from the hips at `at` whose line ahead passes `right` metres left of the goal
 * (the goal that far to its right; negative: to its left). */
static double
bearing(const struct prim_agent *a, const double at[3], double right)
{
    double d = horizontal_distance(at, a->goal);
    double aside = d > fabs(right) ? asin(right / d) : 0.0;
    return atan2(a->goal[0] - at[0], a->goal[2] - at[2]) + aside;
}

/* How far the hips still have to go from at: to where the goal lies stance[0] ahead. */
static double
walk_left(const struct prim_agent *a, const double at[3])
{
    double d = horizontal_distance(at, a->goal), aside = fmin(fabs(a->stance[1]), d);
    return sqrt(d * d - aside * aside) - a->stance[0];
}

/*
 * The turn of cycle s, begun with the hips at `from` facing `heading`, that leaves the goal
 * where it should be when the cycle ends, the hips travelling the arc the turn makes (along
 * its mean heading, as they drift): a gait cycle ends facing the goal as far as its length
 * takes it; the adaptive step ends at the stance's distance from the goal, with the goal at
 * the stance's side (and the bias the calibration found). NULL s: a cycle the plan has not
 * filled yet, of length_m.
 */
static double
cycle_turn(const struct prim_agent *a, const struct slot *s, const double from[3], double heading)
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

/* Whether two plans have the same actions of the same lengths and durations. */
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
static void
replan(struct prim_agent *a)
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
    double end_heading = cur->type == PRIM__AGENT_STAND ? a->heading : a->heading0 + a->turn;
    double turn = remainder(bearing(a, at, a->stance[1]) - end_heading, PRIM_TAU);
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
        turn = cycle_turn(a, &first, at, end_heading);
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
        slot_signals_at(a, s, &prim__body_legs, phi, sig);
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

static void begin_action(struct prim_agent *a);

/*
 * A walk from standing begins: the start (committed) becomes the action at phase 0, and
 * blends in from the held pose over [0, beta), where its poses are the data's first.
 * (Blending over the held pose's last beta would show the start's periodic part before its
 * beginning: the end of its cycle, a foot forward, a shuffle.)
 */
static void
start_walk(struct prim_agent *a)
{
    begin_action(a);
    prim__hopf_init(&a->net, a->net.omega, COUPLING, (unsigned)a->rt->n_sources, 0.0);
    a->phase_prev = 0.0;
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
    /* From standing, the walk starts now, as prim_agent_step() starts it. */
    if (ahead.slot[ahead.cur].type == PRIM__AGENT_STAND)
        start_walk(&ahead);
    struct prim_pose pose;
    double dt = a->last_dt > 0.0 ? a->last_dt : 1.0 / 60.0;
    for (double t = 0.0; t < 10.0 && ahead.slot[ahead.cur].type != PRIM__ACTION_REACH; t += dt)
        prim_agent_step(&ahead, dt, &pose);
    double gx = a->goal[0] - ahead.root[0], gz = a->goal[2] - ahead.root[2];
    *right = gz * sin(ahead.heading) - gx * cos(ahead.heading);
    return horizontal_distance(ahead.root, a->goal);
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
        fill_slot(a, &a->plan[k], &after[n_after].s);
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
        fill_slot_asked(a, &q, s);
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
        fill_slot_asked(a, &best, s);
        travel_drift(a, s);
    }
    s->length_m = p->length_m;
    return best_err;
}

double
prim__agent_travel(struct prim_model *model, const struct prim__runtime *rt,
                   enum prim__action_type type, double length_m, double height_m)
{
    struct prim_agent a = {.model = model, .rt = rt};
    struct prim__planned p = {type, length_m, prim__runtime_duration(rt, type, length_m, 0.0),
                              height_m, 0.0};
    struct slot s;
    double travel[2];
    fill_slot_asked(&a, &p, &s);
    simulate_travel(&a, &s, travel);
    return hypot(travel[0], travel[1]);
}

/* Decides the next action, beta before the current one ends. */
static void
commit_next(struct prim_agent *a)
{
    const struct slot *cur = &a->slot[a->cur];
    struct slot *next = &a->slot[a->next];
    if (cur->type == PRIM__ACTION_REACH || !a->has_goal || a->goal_pending) {
        if (cur->type == PRIM__AGENT_STAND)
            *next = *cur;
        else if (cur->type == PRIM__ACTION_REACH)
            *next = a->stand;
        else
            hold_slot(a, cur, PRIM_TAU, next);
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
            replan(a);
        const struct prim__planned *after = a->n_plan > 1 ? &a->plan[1] : NULL;
        bool last_cycle = after != NULL && after->type == PRIM__ACTION_ADAPT;
        if (a->predicting || keep) {
            fill_slot(a, &a->plan[0], next);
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
                replan(a);
                a->extra_cycles = 0;
                fill_slot(a, &a->plan[0], next);
            } else {
                /* Too near even at the shortest cycle: the adaptive step is calibrated on
                 * its own when it comes. */
                if (miss < -CALIBRATION_SLACK_M && last_cycle)
                    a->adapt_planned = false;
                double d = horizontal_distance(a->root, a->goal);
                a->approach_miss = fmax(-CALIBRATION_HOLD_M, fmin(CALIBRATION_SLACK_M, miss));
                a->approach_dir[0] = d > 1e-6 ? (a->goal[0] - a->root[0]) / d : 0.0;
                a->approach_dir[1] = d > 1e-6 ? (a->goal[2] - a->root[2]) / d : 0.0;
            }
        } else {
            fill_slot(a, &a->plan[0], next);
        }
    }
    a->next_committed = true;
}

/* The wrist of the hand reach slot s reaches with. */
static int
reach_wrist(const struct slot *s)
{
    return s->mirrored ? PRIM_JOINT_L_WRIST : PRIM_JOINT_R_WRIST;
}

/* Reach slot s posed alone at phase phi, facing heading: its sole points and the reaching
 * palm, hips-relative; returns the lowest sole point. */
static int
reach_pose(const struct prim_agent *a, const struct slot *s, double phi, double heading,
           double soles[4][3], double palm[3])
{
    double sig[PRIM__SIGNALS];
    double rot[PRIM_JOINT_COUNT * 4], wr[PRIM_JOINT_COUNT * 4], pos[PRIM_JOINT_COUNT * 3];
    slot_signals_at(a, s, &prim__body_whole, phi, sig);
    prim__body_pose(&prim__body_whole, sig, heading, rot);
    prim__body_fk(a->model, &prim__body_whole, rot, wr, pos);
    prim__body_palm(a->model, wr, pos, reach_wrist(s), palm);
    return prim__body_soles(a->model, wr, pos, soles);
}

/* The reach begins: where would the primitives alone take the hand, and when? */
static void
plan_reach(struct prim_agent *a)
{
    const struct slot *s = &a->slot[a->cur];
    double best = HUGE_VAL, best_phase = PRIM_PI;
    enum { N = 64 };
    for (int n = 0; n < N; n++) {
        /* The hand is drawn to the target over the reach's middle half, never in a snap. */
        double phi = PRIM_TAU * (0.25 + 0.5 * (n + 0.5) / N);
        double soles[4][3], palm[3];
        int low = reach_pose(a, s, phi, a->heading, soles, palm);
        /* The body where the points on the floor say (the feet stand through the reach: all
         * of them, as feet.c plants them), its lowest point on the floor. */
        double root[2] = {0.0, 0.0}, held = 0.0;
        for (int p = 0; p < 4; p++)
            if (a->locked[p]) {
                root[0] += prim__feet_root_from(a, p, soles[p], 0);
                root[1] += prim__feet_root_from(a, p, soles[p], 1);
                held += 1.0;
            }
        if (held == 0.0) { /* none yet: the lowest */
            int p = prim__feet_held_point(a);
            root[0] = prim__feet_root_from(a, p, soles[p], 0);
            root[1] = prim__feet_root_from(a, p, soles[p], 1);
            held = 1.0;
        }
        double world[3] = {root[0] / held + palm[0], palm[1] - soles[low][1],
                           root[1] / held + palm[2]};
        double d = sqrt((world[0] - a->goal[0]) * (world[0] - a->goal[0]) +
                        (world[1] - a->goal[1]) * (world[1] - a->goal[1]) +
                        (world[2] - a->goal[2]) * (world[2] - a->goal[2]));
        if (d < best) {
            best = d;
            best_phase = phi;
        }
    }
    a->reach_phase = best_phase;
    a->reach_miss = best;
    a->reach_active = true;
}

/*
 * The learned reach asked for height h: at its extreme (the phase of its middle half whose
 * palm is highest, or lowest for a goal below where the palm begins), the palm's height
 * above the floor and where it lies from where the hips were when the reach began,
 * (forward, right) of the heading, posed with both feet where they stand (they do: feet.c
 * plants them). Returns that height.
 */
static double
reach_palm(const struct prim_agent *a, double h, double want_h, double at[2])
{
    double length = a->rt->range[PRIM__ACTION_REACH].length_typ_m;
    struct prim__planned p = {PRIM__ACTION_REACH, length,
                              prim__runtime_duration(a->rt, PRIM__ACTION_REACH, length, 0.0), h,
                              0.0};
    struct slot s;
    fill_slot(a, &p, &s);
    double feet0[2] = {0.0, 0.0}, best = -HUGE_VAL, best_h = want_h, up = 1.0;
    enum { N = 64 };
    for (int n = -1; n < N; n++) {
        /* n = -1: the reach's first pose, where the feet are put */
        double phi = n < 0 ? 0.0 : PRIM_TAU * (0.25 + 0.5 * (n + 0.5) / N);
        double soles[4][3], palm[3], feet[2] = {0.0, 0.0};
        int low = reach_pose(a, &s, phi, 0.0, soles, palm);
        for (int q = 0; q < 4; q++) {
            feet[0] += 0.25 * soles[q][0];
            feet[1] += 0.25 * soles[q][2];
        }
        double height = palm[1] - soles[low][1];
        if (n < 0) {
            memcpy(feet0, feet, sizeof(feet0));
            up = want_h >= height ? 1.0 : -1.0;
            continue;
        }
        if (up * height > best) { /* heading 0: forward +z, right -x */
            best = up * height;
            best_h = height;
            at[0] = palm[2] + feet0[1] - feet[1];
            at[1] = -(palm[0] + feet0[0] - feet[0]);
        }
    }
    return best_h;
}

/*
 * The reach for the goal: the height to ask its map for, so that the palm comes to the
 * goal's height (the map's reaches stop 10-17 cm above the heights they are asked for: a
 * few secant steps, within the heights trained on), and where the goal must lie from the
 * hips when the reach begins for the primitives alone to bring the palm to it (stance):
 * not where the data's actors stood from theirs (the comfort distance), since the learned
 * reach reaches further.
 */
static void
reach_stance(struct prim_agent *a)
{
    const struct prim__action_range *r = &a->rt->range[PRIM__ACTION_REACH];
    double lo = r->height_lo_m, hi = r->height_hi_m, want = a->goal[1];
    double asked[2] = {want, 0.0}, got[2] = {0.0, 0.0}, at[2] = {a->model->comfort_m, 0.0};
    got[0] = reach_palm(a, asked[0], want, at);
    a->reach_height = asked[0];
    memcpy(a->stance, at, sizeof(at));
    double best = fabs(got[0] - want);
    for (int it = 0; it < REACH_HEIGHT_STEPS && best > REACH_HEIGHT_TOL_M; it++) {
        double next = it == 0 || fabs(got[1] - got[0]) < 1e-6
                          ? asked[0] + (want - got[0])
                          : asked[1] + (want - got[1]) * (asked[1] - asked[0]) / (got[1] - got[0]);
        next = fmin(fmax(next, lo), hi);
        if (it > 0) {
            asked[0] = asked[1];
            got[0] = got[1];
        }
        asked[1] = next;
        got[1] = reach_palm(a, next, want, at);
        if (fabs(got[1] - want) < best) {
            best = fabs(got[1] - want);
            a->reach_height = next;
            memcpy(a->stance, at, sizeof(at));
        }
    }
    a->stance_height = want;
}

/* A new action begins at the phase wrap. */
static void
begin_action(struct prim_agent *a)
{
    if (!a->next_committed)
        commit_next(a);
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
        double want = cycle_turn(a, cur, a->root, a->heading);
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
        plan_reach(a);
    if (cur->type == PRIM__AGENT_STAND && a->slot[a->prev].type == PRIM__ACTION_REACH) {
        if (a->has_goal) /* not for a goal dropped by prim_agent_stop */
            a->events |= PRIM_EVENT_REACHED;
        a->has_goal = false;
        /* Up from the reach's last pose, held, over the stand's first period. */
        hold_slot(a, &a->slot[a->prev], PRIM_TAU, &a->slot[a->prev]);
        a->rising = true;
    }
    int was = a->slot[a->prev].type;
    if (cur->type == PRIM__AGENT_STAND && was != PRIM__AGENT_STAND && was != PRIM__ACTION_REACH) {
        /* A walk stopped (prim_agent_stop) ends in its last cycle's last pose, held
         * (commit_next): from it the agent rises into its stand, as after a reach. */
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

/* ---- The arm -------------------------------------------------------------------------- */

/*
 * A target beyond the reach of the arm (its wrist given; shoulder, elbow and wrist follow
 * each other in the contract's joints) from where the primitives put the shoulder: the spine
 * bends towards it (about the axis across the spine-to-shoulder and spine-to-target lines)
 * until the shoulder is within REACH_SPAN of the arm's length from it, times b. Updates
 * rot, world_rot and pos (hips-relative) of the whole pose.
 */
_Static_assert(PRIM_JOINT_L_WRIST == PRIM_JOINT_L_SHOULDER + 2 &&
                   PRIM_JOINT_R_WRIST == PRIM_JOINT_R_SHOULDER + 2,
               "an arm's joints follow each other");
static void
bend_to_reach(const struct prim_model *m, double rot[PRIM_JOINT_COUNT * 4],
              double world_rot[PRIM_JOINT_COUNT * 4], double pos[PRIM_JOINT_COUNT * 3], int wrist,
              const double target[3], double b)
{
    const double *shoulder = &pos[(wrist - 2) * 3], *pivot = &pos[PRIM_JOINT_SPINE * 3];
    double arm = prim__norm3(m->offsets[wrist - 1]) + prim__norm3(m->offsets[wrist]) +
                 fmin(prim__norm3(m->ends[wrist]), PRIM__PALM_M);
    double span = REACH_SPAN * arm, st[3], v[3], t[3];
    for (int k = 0; k < 3; k++) {
        st[k] = target[k] - shoulder[k];
        v[k] = shoulder[k] - pivot[k];
        t[k] = target[k] - pivot[k];
    }
    double nv = prim__norm3(v), nt = prim__norm3(t);
    if (prim__norm3(st) <= span || nv < 1e-6 || nt < 1e-6 || nt > nv + span)
        return;
    double now = acos(fmax(-1.0, fmin(1.0, (v[0] * t[0] + v[1] * t[1] + v[2] * t[2]) / (nv * nt))));
    double then = acos(fmax(-1.0, fmin(1.0, (nv * nv + nt * nt - span * span) / (2.0 * nv * nt))));
    double axis[3], turn[4], q[4], inv[4];
    prim__cross3(axis, v, t);
    double na = prim__norm3(axis);
    if (!(now > then) || na < 1e-9)
        return;
    for (int k = 0; k < 3; k++)
        axis[k] /= na;
    prim__quat_from_axis_angle(turn, axis, b * (now - then));
    prim__quat_mul(q, turn, &world_rot[PRIM_JOINT_SPINE * 4]);
    prim__quat_conj(inv, &world_rot[PRIM_JOINT_HIPS * 4]);
    prim__quat_mul(&rot[PRIM_JOINT_SPINE * 4], inv, q);
    prim__quat_normalize(&rot[PRIM_JOINT_SPINE * 4]);
    prim__body_fk(m, &prim__body_whole, rot, world_rot, pos);
}

/* How much of the arm's correction applies at phase phi of the reach: 0 at its ends, 1 from
 * reach_phase for HOLD_S (the hand takes hold of the target; at most half of the way to the
 * end), smooth. */
static double
reach_blend(const struct prim_agent *a, double phi)
{
    double r = a->reach_phase, hold = PRIM_TAU * HOLD_S / a->slot[a->cur].duration_s;
    double lo = r, hi = fmin(r + hold, r + 0.5 * (PRIM_TAU - r));
    double u = phi < lo ? phi / lo : phi > hi ? (PRIM_TAU - phi) / (PRIM_TAU - hi) : 1.0;
    u = fmax(0.0, fmin(1.0, u));
    return u * u * (3.0 - 2.0 * u);
}

/* ---- The public API ------------------------------------------------------------------- */

int
prim_agent_new(struct prim_model *model, const struct prim_agent_options *opt,
               struct prim_agent **out)
{
    if (model == NULL || out == NULL || model->runtime == NULL ||
        !model->actions[PRIM__ACTION_REACH].present ||
        !model->actions[PRIM__ACTION_ADAPT].present || !model->actions[PRIM__ACTION_STEP].present ||
        !model->actions[PRIM__ACTION_START].present)
        return PRIM_EINVAL;
    struct prim_agent_options defaults = {0};
    if (opt == NULL)
        opt = &defaults;
    if (!isfinite(opt->x_m) || !isfinite(opt->z_m) || !isfinite(opt->heading_rad) ||
        (opt->evaluator != PRIM_EVALUATOR_FAST && opt->evaluator != PRIM_EVALUATOR_LIBSVM))
        return PRIM_EINVAL;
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
    fill_slot(a, &start, &first);
    hold_slot(a, &first, 0.0, &a->slot[a->cur]);
    a->stand = a->slot[a->cur];
    /* Its hips face the spawn heading exactly (the start's first pose has them some
     * degrees off its heading). */
    a->heading = a->heading0 = opt->heading_rad - held_yaw(&a->slot[a->cur]);
    prim__hopf_init(&a->net, STAND_OMEGA, COUPLING, (unsigned)a->rt->n_sources, PRIM__AGENT_BETA);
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
    if (horizontal_distance(agent->root, target) > PRIM_AGENT_MAX_GOAL_M)
        return prim__error(err, PRIM_ERANGE, NULL, 0,
                           "expected a target within %.0f m of the agent", PRIM_AGENT_MAX_GOAL_M);
    /* Once the reach has begun, it goes on to its end for the goal it began for, and a new
     * goal is taken then (begin_action): neither is lost. */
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
        reach_stance(agent);
    }
    bool standing = agent->slot[agent->cur].type == PRIM__AGENT_STAND;
    agent->has_goal = true;
    agent->goal_pending = standing;
    agent->adapt_planned = false;
    agent->extra_cycles = 0;
    agent->approach_miss = 0.0;
    agent->aim_bias = 0.0;
    agent->n_plan = 0;
    replan(agent);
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
 * next->cur finds the line the call before asked for. One agent a call made it a miss: in
 * primd at 5,000 agents, 11 % of its samples stalled here, 5 % in two stages.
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

    /* A goal set while standing: the walk starts (start_walk) at once, its first frame a step
     * in, whatever the stand's phase (the stand's slots are one held pose, so no blend of
     * them is cut short); only a rise (after a reach or a stop) is let finish first. */
    if (a->goal_pending && !a->rising) {
        a->goal_pending = false;
        commit_next(a);
        start_walk(a);
        prim__hopf_step(&a->net, dt);
        phi = prim__hopf_phase(a->net.leader);
    }
    if (phi < a->phase_prev - PRIM_PI)
        begin_action(a);
    if (!a->next_committed && phi >= PRIM_TAU - PRIM__AGENT_BETA)
        commit_next(a);
    a->phase_prev = phi;

    double sig[PRIM__SIGNALS];
    const struct prim__body_part *part = a->predicting ? &prim__body_legs : &prim__body_whole;
    signals_now(a, part, phi, sig);
    smooth_signals(a, part, dt, sig);
    /* The heading turns along the line training took out of the data's hips (signals.h), so
     * that the hips' own sway, learned about it, comes back as it was. */
    double u = phi / PRIM_TAU;
    a->heading = a->heading0 + a->turn * u;

    double rot[PRIM_JOINT_COUNT * 4], wr[PRIM_JOINT_COUNT * 4], pos[PRIM_JOINT_COUNT * 3];
    double soles[4][3];
    prim__body_pose(part, sig, a->heading, rot);
    /* World poses are read by the feet, and by the reach's arm and spine: outside the reach
     * the legs' 7 joints are all that is needed of the 17. */
    bool reaching = a->reach_active && a->slot[a->cur].type == PRIM__ACTION_REACH;
    prim__body_fk(m, reaching ? part : &prim__body_legs, rot, wr, pos);
    prim__body_soles(m, wr, pos, soles);
    prim__feet_place(a, dt, soles, rot, wr, pos);

    if (reaching) {
        double palm[3], want[3], b = reach_blend(a, phi);
        double target[3] = {a->goal[0] - a->root[0], a->goal[1] - a->root[1],
                            a->goal[2] - a->root[2]};
        int wrist = reach_wrist(&a->slot[a->cur]);
        bend_to_reach(m, rot, wr, pos, wrist, target, b);
        prim__body_palm(m, wr, pos, wrist, palm);
        for (int k = 0; k < 3; k++)
            want[k] = palm[k] + b * (target[k] - palm[k]);
        prim__limb_ik(rot, wr, pos, wrist - 2, palm, want, false);
    }

    memcpy(out->root, a->root, sizeof(out->root));
    memcpy(out->rot, rot, sizeof(out->rot));
    out->action = action_name(a->slot[a->cur].type);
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
        if (n < max)
            out[n] =
                (struct prim_plan_action){action_name(cur->type), cur->length_m, cur->duration_s};
        n++;
    }
    for (size_t i = 0; i < agent->n_plan; i++, n++)
        if (n < max)
            out[n] = (struct prim_plan_action){action_name((int)agent->plan[i].type),
                                               agent->plan[i].length_m, agent->plan[i].duration_s};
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
     * (commit_next), risen into from the walk's last pose (begin_action). */
    agent->has_goal = false;
    agent->has_next_goal = false;
    agent->goal_pending = false;
    agent->adapt_planned = false;
    agent->extra_cycles = 0;
    agent->n_plan = 0;
    return 0;
}
