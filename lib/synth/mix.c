/* SPDX-License-Identifier: MIT */
/*
 * mix.c - an agent's signals from its oscillators and the weights of the actions in play
 * (prim_agent_step, steps 2 to 4; agent.h):
 *  2. Sources: follower j's state rotated by each delay, through the tabulated maps
 *     (source_table.c) or libsvm (svr.c): s_j(t - tau_ij) for the 51 signals.
 *  3. Eq. 1 with the weights of the current action, blended with the next one's over
 *     phi in [2 pi - beta, 2 pi) and with the previous one's over [0, beta) by Eq. 2; the
 *     non-periodic weights by the paper's sign rule (section 2.4), which with
 *     s0 = cos(phi / 2) and phi counted from the transition makes their term
 *     ((alpha - 1) W0_prev + alpha W0_next) cos(phi / 2) on both sides: continuous.
 *     The arms go into the adaptive step over a longer window (arms_into_adapt).
 *  4. A critically damped follower smooths the signals (a non-periodic action rebuilt from
 *     periodic sources rings near its ends).
 * The per-frame path of every agent: no allocation, no lock.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "agent.h"
#include "signals.h"
#include "svr.h"

#define SMOOTH_HZ 10.0 /* the signals' smoothing, Hz */
/* rad of phase: the arms blend into the adaptive step until this far into it (from beta
 * before it, as the rest of the body) */
#define ARMS_INTO_ADAPT (3.0 * PRIM__AGENT_BETA)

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
void
prim__mix_slot_at(const struct prim_agent *a, const struct slot *s,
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

/* The signals of part at phase phi of the current action, blended with its neighbours by
 * Eq. 2: only the sources the actions in play mix are evaluated. */
static void
blend_now(const struct prim_agent *a, const struct prim__body_part *part, double phi,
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
 * Where the arms go into an adaptive step over Eq. 2's window stretched to [-beta,
 * ARMS_INTO_ADAPT) instead of [-beta, beta): the adaptive step is where the arms begin the
 * reach, and for a high target (the shipped model has one such take) its arms start raised,
 * up to 0.7 m from where the walk swings them. Over Eq. 2's window the wrists flew there at
 * up to 6.2 m/s relative to the hips; the real walks and reaches peak at a median 1.7 m/s and
 * at most 3.9. The legs and the trunk keep beta, which the feet's contacts (data_contacts in
 * feet.c) follow. Returns whether phi lies in that window, and the slots it blends with phi
 * counted from the transition.
 */
static bool
arms_window(const struct prim_agent *a, double phi, const struct slot **from,
            const struct slot **to, double *signed_phi)
{
    if (a->rising)
        return false;
    if (phi >= PRIM_TAU - PRIM__AGENT_BETA && a->next_committed) {
        *from = &a->slot[a->cur], *to = &a->slot[a->next], *signed_phi = phi - PRIM_TAU;
    } else if (phi < ARMS_INTO_ADAPT) {
        *from = &a->slot[a->prev], *to = &a->slot[a->cur], *signed_phi = phi;
    } else {
        return false;
    }
    return (*to)->type == PRIM__ACTION_ADAPT;
}

/* The arms' signals into sig over arms_window's window, by Eq. 2's alpha and sign rule
 * stretched over it. */
static void
arms_into_adapt(const struct prim_agent *a, const struct slot *from, const struct slot *to,
                double signed_phi, double phi, double sig[PRIM__SIGNALS])
{
    double mid = 0.5 * (ARMS_INTO_ADAPT - PRIM__AGENT_BETA);
    double half = 0.5 * (ARMS_INTO_ADAPT + PRIM__AGENT_BETA);
    double alpha = 0.5 * (1.0 + sin(0.5 * PRIM_PI * (signed_phi - mid) / half));
    double s0 = cos(0.5 * signed_phi), was[PRIM__SIGNALS], will[PRIM__SIGNALS];
    float src[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS];
    const struct prim__body_part *arms = &prim__body_arms;
    sources_now(a, arms, from->n_sources > to->n_sources ? from->n_sources : to->n_sources, phi,
                src);
    slot_from_sources(from, arms, src, -s0, was);
    slot_from_sources(to, arms, src, s0, will);
    for (size_t i = arms->span[0].first; i < arms->span[0].first + arms->span[0].n; i++)
        sig[i] = (1.0 - alpha) * was[i] + alpha * will[i];
}

/*
 * The signals at phase phi of the current action, blended with its neighbours (Eq. 2),
 * from the network's state; the arms over their own window into an adaptive step, and only
 * there.
 */
void
prim__mix_now(const struct prim_agent *a, const struct prim__body_part *part, double phi,
              double sig[PRIM__SIGNALS])
{
    const struct slot *from, *to;
    double signed_phi;
    if (part == &prim__body_whole && arms_window(a, phi, &from, &to, &signed_phi)) {
        blend_now(a, &prim__body_all_but_arms, phi, sig);
        arms_into_adapt(a, from, to, signed_phi, phi, sig);
    } else {
        blend_now(a, part, phi, sig);
    }
}

/*
 * A critically damped follower (natural frequency SMOOTH_HZ) on the 51 signals: a
 * non-periodic action rebuilt from periodic sources rings near the ends of its period
 * (up to 0.2 rad in a frame at the start of the reach), which no joint does; walking and
 * reaching themselves lie below 5 Hz and lag by 1 / (pi SMOOTH_HZ) s. Replaces sig with the
 * follower's state.
 */
void
prim__mix_smooth(struct prim_agent *a, const struct prim__body_part *part, double dt,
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
