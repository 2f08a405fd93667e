/* SPDX-License-Identifier: MIT */
/*
 * segment.c - a clip cut into the paper's actions (section 2.1) from its own kinematics.
 *
 * The steps, with the reasons for the thresholds next to the constants below:
 *  1. Points by forward kinematics: per foot the ankle and the toe (the ankle's bone end),
 *     per hand the palm (PALM_M along the wrist's bone), and the root; smoothed by a
 *     Gaussian of SMOOTH_S, speeds by central differences.
 *  2. The floor is a track over time, not a plane: the lower envelope (a morphological
 *     opening over +-FLOOR_WIN_S) of the lowest foot point, smoothed. It follows a tilted or
 *     drifting capture floor (CMU 07_01: 10 cm over a 3.4 m walk; ACCAD Female1 B19: 5 cm)
 *     and ignores jumps shorter than the window. floor_m in the result is its median.
 *  3. A foot point is planted when it is slow and near its own resting height above the
 *     floor (hysteresis on both). The clip has no heel; a virtual heel is the point of the
 *     foot that lies on the floor below the ankle while the foot is flat (calibrated per
 *     take from the frames where ankle and toe are both planted). A foot is in contact when
 *     its heel or its toe is planted; a heel strike is the first frame of a contact after a
 *     swing. The heel, unlike the ankle, stays put while the foot rolls over it after the
 *     strike, so the strike is not found late at foot-flat.
 *  4. A step is a swing that lands at least STEP_MIN_M from where it lifted and is not half
 *     of a jump (both feet leaving and landing together); weight shifts, shuffles and hops
 *     in place are not steps. Steps less than STAND_MIN_S apart form a bout; a bout that
 *     yields a gait cycle (running ones included) is a walk; the time between walks is
 *     standing.
 *  5. Gait cycles of a walk run between consecutive heel strikes of one foot, the chain
 *     foot: the foot that lands last when the walk ends standing, so the last cycle ends
 *     with the walk; else the foot that stood while the other made the first step when the
 *     walk starts from standing, so the first cycle holds one swing of each foot; else the
 *     foot with more heel strikes. A walk from standing begins with a START from the last
 *     frame the root was still to the chain foot's first heel strike (one or two swings); a
 *     walk into standing ends with a STOP, its last cycle. Partial cycles where a take starts
 *     or ends mid-walk are left out. A cycle must move the root CYCLE_MIN_M or turn it
 *     TURN_MIN_RAD and keep the hands in their band for most of it, else it is stepping in
 *     place or about with the hands up, not walking. Cycles with a flight phase or a run's
 *     speed are running. Both are left out, and the note says how many.
 *  6. A reach is an excursion of a hand out of the band it spans when the arms hang and
 *     swing: above the shoulder or below the knee of the standing actor (bone lengths of the
 *     clip, plus the ankle's standing height). Its extreme is a peak of the higher (lower)
 *     hand with a prominence of REACH_PROMINENCE_M, so a hand held up with small wiggles is
 *     one reach and a hand that comes down and goes up again is two (CMU 13_10). Its onset
 *     and return are where the hand, on its way to or from the extreme, last (first) is
 *     still or turns; reach_height_m is the hand's height above the floor track there.
 *  7. A reach whose extreme falls outside every walk is a REACH, from the latest of its
 *     onset, the end of the walk before it (its last heel strike) and the last heel strike of
 *     any step before the extreme (a step in that made no walk), to the earliest of its
 *     return, the START of the next walk and the end of the take. When its onset lies in the
 *     walk before or no later than ADAPT_LAG_S after that walk's last heel strike, the cycle
 *     holding the onset (the last cycle if the onset is later, or earlier than the walk) and
 *     any after it are ADAPT steps, and the REACH begins where they end. A reach whose extreme
 *     falls inside a walk (reaching while walking on, or while running) gives no REACH, and
 *     the walk's cycles keep their types.
 *
 * Actions are in time order and do not overlap; where nothing is cut (standing without a
 * reach, a take's partial first and last cycles, cycles left out) there are gaps.
 * Crouching is not told apart from picking up: both bring the hands below the knees, so a
 * crouch (ACCAD A07, B24) is cut as a low REACH. Crawling is not detected; hips lower than
 * half the standing hip height for most of a take make it "not upright". A take that is too
 * short, is not upright (the hips not above the feet, as when a clip's up axis is wrong, or
 * an actor lies or crawls), or has neither a gait cycle nor a reach gets no actions and a
 * one-sentence note saying which; that is not an error.
 *
 * Pure: reads the clip, allocates its own scratch, any thread.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "clip.h"
#include "kinematics.h"
#include "private.h"
#include "quat.h"
#include "segment.h"
#include "signals.h"

/*
 * Gaussian smoothing of tracked positions, s. Joint positions jitter by up to a centimetre
 * from frame to frame (CMU-Daz ankles), a speed noise of 1 m/s at 120 Hz; 25 ms (3 frames
 * at 120 Hz, under one at 30 Hz) removes most of it and moves a heel strike by under a frame.
 */
#define SMOOTH_S 0.025
/* The root's speed for standing still is smoothed more (s): the pelvis sways while standing. */
#define ROOT_SMOOTH_S 0.1
/*
 * Half-width of the floor's lower envelope, s. Long enough that every window holds a stance
 * of some foot in walking (a stride is 1-1.5 s) and outlasts the small jumps of CMU 13/14;
 * short enough that a floor tilting 3 cm per metre at 1.5 m/s moves under 2.5 cm within it.
 */
#define FLOOR_WIN_S 0.5
/*
 * A foot point becomes planted below PLANT_V_ON and stays so up to PLANT_V_OFF (m/s, 3-D
 * speed). A planted heel or toe moves at a few cm/s plus jitter; a swinging foot at 1-4 m/s,
 * slowing only near the floor.
 */
#define PLANT_V_ON 0.45
#define PLANT_V_OFF 0.8
/*
 * ... and only near its resting height: within PLANT_H_ON of it to become planted, within
 * PLANT_H_OFF to stay (m). A planted point sits within 2 cm of its resting height; one foot's
 * markers were seen to drift by 4 cm (ACCAD Female1 B19 left toe). A foot lifted slowly
 * (stepping in place, a jump) is above these heights while it is slow.
 */
#define PLANT_H_ON 0.05
#define PLANT_H_OFF 0.08
/* A point's resting height: this quantile of its heights above the floor while slow. */
#define REST_QUANTILE 0.1
/*
 * Swings and contacts shorter than these (s) are jitter (gaps are filled first): a walking
 * swing lasts 0.3-0.5 s, a stance at least 0.2 s (running). A swing already under way when
 * the take starts must last MIN_SWING_S too (CMU-Daz clips blend from the rest pose in their
 * first frames).
 */
#define MIN_SWING_S 0.1
#define MIN_CONTACT_S 0.05
/*
 * A swing is a step when the ankle lands this far (m, horizontally) from where it lifted:
 * weight shifts and shuffles move a foot by a few cm, the shortest real steps (turning on the
 * spot, side steps, sneaking) by 0.2 m and more.
 */
#define STEP_MIN_M 0.1
/* Both feet lifting and landing within this (s) of each other is a jump, not two steps. */
#define JUMP_SYNC_S 0.1
/*
 * No foot lifting off for this long (s) is standing: it splits bouts and makes a walk start
 * from or end in standing. The double support of slow walking lasts up to 0.3 s.
 */
#define STAND_MIN_S 0.6
/* The root is still below this horizontal speed (m/s); a START begins when it leaves it... */
#define STILL_V 0.15
/* ... at most this long (s) before the first lift-off (gait initiation takes 0.3-0.6 s). */
#define INIT_MAX_S 1.0
/*
 * A reach leads on from the walk when its onset is no later than this (s) after the walk's
 * last heel strike: reaching to the floor needs the feet planted first, so the hand may start
 * a moment after the last step (ACCAD Female1 B19: 0.4 s); yet the approach was for it.
 */
#define ADAPT_LAG_S 1.0
/*
 * Running: both feet off the floor for FLIGHT_MIN_S (s) within a cycle, or a cycle's mean
 * speed above RUN_V (m/s). Walking has no flight phase (detection leaves at most a frame or
 * two of one); fast walking reaches 2.1 m/s (CMU 08).
 */
#define FLIGHT_MIN_S 0.06
#define RUN_V 2.6
/*
 * A gait cycle lasts at most CYCLE_MAX_S (s) and moves the root at least CYCLE_MIN_M (m) or
 * turns it TURN_MIN_RAD: whole strides here move it 0.6 m and more, a START of one swing
 * 0.28 m (ACCAD Female1 B24); turning on the spot (B15) moves it little but turns it by 45
 * degrees and more a cycle.
 */
#define CYCLE_MAX_S 3.0
#define CYCLE_MIN_M 0.25
#define TURN_MIN_RAD (45.0 * PRIM_DEG)
/*
 * Nor is a cycle walking when a hand is out of its band (see the reaches below) for more
 * than this fraction of it: stepping about with the hands up between reaches (CMU 13, 14).
 * The step in which a reach begins has the hand out for its last part at most.
 */
#define HANDS_OUT_FRAC 0.5
/*
 * Reaches. The hands' band when the arms hang and swing ends at the standing shoulder height
 * plus HIGH_MARGIN (m) above and at the standing knee height below: walking palms stay 22-43
 * cm below the shoulder and 13-33 cm above the knee in every walk here, the exaggerated arm
 * swing of CMU 08_07 6 cm and 7 cm; reaches go 12-68 cm above the shoulder (the least: HDM05
 * bk's grabs at head height) and 23-57 cm below the knee.
 * Two peaks are two reaches when the hand comes back by REACH_PROMINENCE_M (m) between them.
 * Onset and return: once the hand has come back that far from the extreme (it may hold still
 * there while it grasps, or wiggle), where it turns by REACH_TOL_M (m) or moves less than
 * REACH_QUIET_M (m) in REACH_QUIET_S (s).
 */
#define HIGH_MARGIN 0.0
#define REACH_PROMINENCE_M 0.25
#define REACH_TOL_M 0.03
#define REACH_QUIET_M 0.01
#define REACH_QUIET_S 0.25
/*
 * The hand is its palm: this far (m) from the wrist along the hand's bone, or the bone's end
 * if shorter. The retargeted hands' bone ends differ by skeleton (HDM05's rhand ends at the
 * finger base 7 cm out, ACCAD's End Site is 10 cm out, CMU-Daz's farthest finger point 15 cm),
 * while the palm's centre is 7-9 cm from the wrist in adults.
 */
#define PALM_M 0.08
/* A clip shorter than this (s) cannot hold an action. */
#define MIN_CLIP_S 0.3
/* The ankle's standing height above the floor when no flat stance is seen (m). */
#define ANKLE_H_DEFAULT 0.08

/* Tracked points, each three position series. */
enum {
    P_ROOT,
    P_L_ANKLE,
    P_L_TOE,
    P_L_HEEL,
    P_R_ANKLE,
    P_R_TOE,
    P_R_HEEL,
    P_L_HAND,
    P_R_HAND,
    P_COUNT
};

#define ANKLE(foot) ((foot) == 0 ? P_L_ANKLE : P_R_ANKLE)
#define TOE(foot) ((foot) == 0 ? P_L_TOE : P_R_TOE)
#define HEEL(foot) ((foot) == 0 ? P_L_HEEL : P_R_HEEL)
#define HAND(hand) ((hand) == 0 ? P_L_HAND : P_R_HAND)

struct swing {
    size_t lift; /* first frame off the floor */
    size_t land; /* first frame back in contact: the heel strike; n if the take ends first */
    int foot;
    bool step; /* far enough and not part of a jump */
};

struct bout {
    size_t first_step, n_steps; /* into the steps, by landing */
    size_t lift, land;          /* first lift-off, last heel strike */
    bool stand_before, stand_after;
    bool walk; /* yields a gait cycle */
    size_t first_action, n_actions;
};

struct reach {
    size_t onset, extreme, ret;
    int dir; /* +1 high, -1 low */
    int hand;
    double height_m;
};

struct seg {
    const struct prim_clip *clip;
    size_t n;
    double fps;
    double *pos;            /* P_COUNT * 3 series of n: smoothed positions */
    double *speed;          /* P_COUNT series of n: 3-D speed, m/s */
    double *ankle_rot;      /* n * 2 * 4: world rotation of each ankle */
    double *root_v;         /* n: horizontal root speed, smoothed more */
    double *psi;            /* n: unwrapped heading, rad */
    double *floor;          /* n: floor height, m */
    double *tmp;            /* 2 n scratch */
    unsigned char *contact; /* 2 series of n: foot in contact */
    unsigned char *flags;   /* 2 n scratch */
    struct swing *swings;
    size_t n_swings;
    struct swing *steps;
    size_t n_steps;
    struct bout *bouts;
    size_t n_bouts;
    struct reach *reaches;
    size_t n_reaches;
    size_t *peaks;
    struct prim__action *actions;
    size_t n_actions, cap_actions;
    size_t n_running;                 /* running cycles left out */
    size_t n_busy;                    /* cycles left out as not walking */
    double ankle_h;                   /* the ankle's standing height above the floor */
    double hip_h, shoulder_h, knee_h; /* the standing actor's, above the floor */
};

static double *
series(const struct seg *s, int point, int k)
{
    return &s->pos[((size_t)point * 3 + (size_t)k) * s->n];
}

static size_t
frames_of(const struct seg *s, double seconds)
{
    double f = seconds * s->fps;
    return f < 1.0 ? 1 : (size_t)lround(f);
}

/* out = in smoothed by a Gaussian of sigma frames, edges held; in and out differ. */
static void
smooth(const double *in, double *out, size_t n, double sigma)
{
    if (sigma < 0.3) {
        memcpy(out, in, n * sizeof(*out));
        return;
    }
    long r = (long)ceil(3.0 * sigma);
    double w[256];
    if (r > 255)
        r = 255;
    double sum = 0.0;
    for (long k = 0; k <= r; k++) {
        w[k] = exp(-0.5 * (double)(k * k) / (sigma * sigma));
        sum += k == 0 ? w[k] : 2.0 * w[k];
    }
    for (size_t f = 0; f < n; f++) {
        double acc = 0.0;
        for (long k = -r; k <= r; k++) {
            long g = (long)f + k;
            g = g < 0 ? 0 : g >= (long)n ? (long)n - 1 : g;
            acc += w[k < 0 ? -k : k] * in[g];
        }
        out[f] = acc / sum;
    }
}

/*
 * out[f] = min (sign +1) or max (sign -1) of in over [f - r, f + r], in O(n) with a
 * monotonic queue of indices (dq, n entries).
 */
static void
running_extreme(const double *in, double *out, size_t n, size_t r, double sign, size_t *dq)
{
    size_t head = 0, tail = 0, next = 0;
    for (size_t c = 0; c < n; c++) {
        size_t hi = c + r < n ? c + r : n - 1, lo = c > r ? c - r : 0;
        for (; next <= hi; next++) {
            while (tail > head && sign * in[dq[tail - 1]] >= sign * in[next])
                tail--;
            dq[tail++] = next;
        }
        while (dq[head] < lo)
            head++;
        out[c] = in[dq[head]];
    }
}

/* Speeds of a point from its smoothed positions. */
static void
point_speed(struct seg *s, int p)
{
    size_t n = s->n;
    double *sp = &s->speed[(size_t)p * n];
    const double *x = series(s, p, 0), *y = series(s, p, 1), *z = series(s, p, 2);
    for (size_t f = 0; f < n; f++) {
        size_t a = f > 0 ? f - 1 : f, b = f + 1 < n ? f + 1 : f;
        double dx = x[b] - x[a], dy = y[b] - y[a], dz = z[b] - z[a];
        sp[f] = b > a ? sqrt(dx * dx + dy * dy + dz * dz) * s->fps / (double)(b - a) : 0.0;
    }
}

/* ---- 1. tracking ---------------------------------------------------------------------- */

static void
track(struct seg *s)
{
    const struct prim_clip *clip = s->clip;
    size_t n = s->n;
    int parents[PRIM_JOINT_COUNT];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        parents[j] = prim_joint_parent(j);
    static const int joint_of[P_COUNT] = {
        [P_ROOT] = PRIM_JOINT_HIPS,       [P_L_ANKLE] = PRIM_JOINT_L_ANKLE,
        [P_L_TOE] = PRIM_JOINT_L_ANKLE,   [P_L_HEEL] = PRIM_JOINT_L_ANKLE,
        [P_R_ANKLE] = PRIM_JOINT_R_ANKLE, [P_R_TOE] = PRIM_JOINT_R_ANKLE,
        [P_R_HEEL] = PRIM_JOINT_R_ANKLE,  [P_L_HAND] = PRIM_JOINT_L_WRIST,
        [P_R_HAND] = PRIM_JOINT_R_WRIST,
    };
    double palm[2][3];
    for (int hand = 0; hand < 2; hand++) {
        const double *e = clip->ends[hand == 0 ? PRIM_JOINT_L_WRIST : PRIM_JOINT_R_WRIST];
        double len = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        double scale = len > PALM_M ? PALM_M / len : 1.0;
        for (int k = 0; k < 3; k++)
            palm[hand][k] = scale * e[k];
    }
    for (size_t f = 0; f < n; f++) {
        double trans[PRIM_JOINT_COUNT][3], wr[PRIM_JOINT_COUNT][4], wp[PRIM_JOINT_COUNT][3];
        memcpy(trans, clip->offsets, sizeof(trans));
        memcpy(trans[PRIM_JOINT_HIPS], &clip->root[f * 3], sizeof(trans[0]));
        prim__fk(PRIM_JOINT_COUNT, parents, &trans[0][0], &clip->rot[f * PRIM_JOINT_COUNT * 4],
                 &wr[0][0], &wp[0][0]);
        for (int p = 0; p < P_COUNT; p++) {
            int j = joint_of[p];
            double e[3] = {0.0, 0.0, 0.0};
            if (p == P_L_TOE || p == P_R_TOE)
                prim__quat_rotate(e, wr[j], clip->ends[j]);
            if (p == P_L_HAND || p == P_R_HAND)
                prim__quat_rotate(e, wr[j], palm[p == P_L_HAND ? 0 : 1]);
            for (int k = 0; k < 3; k++)
                series(s, p, k)[f] = wp[j][k] + e[k];
        }
        memcpy(&s->ankle_rot[(f * 2 + 0) * 4], wr[PRIM_JOINT_L_ANKLE], 4 * sizeof(double));
        memcpy(&s->ankle_rot[(f * 2 + 1) * 4], wr[PRIM_JOINT_R_ANKLE], 4 * sizeof(double));
        double psi = prim__heading(wr[PRIM_JOINT_HIPS]);
        s->psi[f] = f == 0 ? psi : s->psi[f - 1] + remainder(psi - s->psi[f - 1], PRIM_TAU);
    }
    double *a = s->tmp, *b = s->tmp + n;
    smooth(series(s, P_ROOT, 0), a, n, ROOT_SMOOTH_S * s->fps);
    smooth(series(s, P_ROOT, 2), b, n, ROOT_SMOOTH_S * s->fps);
    for (size_t f = 0; f < n; f++) {
        size_t f0 = f > 0 ? f - 1 : f, f1 = f + 1 < n ? f + 1 : f;
        s->root_v[f] =
            f1 > f0 ? hypot(a[f1] - a[f0], b[f1] - b[f0]) * s->fps / (double)(f1 - f0) : 0.0;
    }
    for (int p = 0; p < P_COUNT; p++) {
        for (int k = 0; k < 3; k++) {
            double *x = series(s, p, k);
            smooth(x, a, n, SMOOTH_S * s->fps);
            memcpy(x, a, n * sizeof(*x));
        }
        point_speed(s, p);
    }
}

/* ---- 2. floor ------------------------------------------------------------------------- */

static void
floor_track(struct seg *s)
{
    size_t n = s->n, r = frames_of(s, FLOOR_WIN_S);
    double *low = s->tmp, *env = s->tmp + n;
    for (size_t f = 0; f < n; f++) {
        double m = HUGE_VAL;
        for (int foot = 0; foot < 2; foot++)
            m = fmin(m, fmin(series(s, ANKLE(foot), 1)[f], series(s, TOE(foot), 1)[f]));
        low[f] = m;
    }
    running_extreme(low, env, n, r, 1.0, s->peaks);  /* erosion */
    running_extreme(env, low, n, r, -1.0, s->peaks); /* dilation: together the opening */
    smooth(low, s->floor, n, 0.5 * (double)r);
}

/* ---- 3. contacts ---------------------------------------------------------------------- */

/* Planted flags of one point into out (n), with hysteresis. */
static void
planted(struct seg *s, int point, unsigned char *out)
{
    size_t n = s->n;
    const double *y = series(s, point, 1), *v = &s->speed[(size_t)point * n];
    double *h = s->tmp, *slow = s->tmp + n;
    size_t n_slow = 0;
    for (size_t f = 0; f < n; f++) {
        h[f] = y[f] - s->floor[f];
        if (v[f] < PLANT_V_ON)
            slow[n_slow++] = h[f];
    }
    if (n_slow < 5) {
        memcpy(slow, h, n * sizeof(*h));
        n_slow = n;
    }
    double rest = prim__quantile(slow, n_slow, REST_QUANTILE);
    bool on = false;
    for (size_t f = 0; f < n; f++) {
        double dh = h[f] - rest;
        on = on ? v[f] <= PLANT_V_OFF && dh <= PLANT_H_OFF : v[f] < PLANT_V_ON && dh < PLANT_H_ON;
        out[f] = on;
    }
}

/*
 * The virtual heel of each foot: the point of the foot on the floor below the ankle while
 * ankle and toe are both planted, in the ankle's frame (mean over those frames), then
 * followed through the take; it and how many frames it was found in go to res (heel_m,
 * heel_frames). Also the ankle's standing height.
 */
static void
heels(struct seg *s, struct prim__segmentation *res)
{
    size_t n = s->n, count_all = 0;
    double h_sum = 0.0;
    for (int foot = 0; foot < 2; foot++) {
        unsigned char *a = s->flags, *t = s->flags + n;
        planted(s, ANKLE(foot), a);
        planted(s, TOE(foot), t);
        double local[3] = {0.0, 0.0, 0.0};
        size_t count = 0;
        const double *ay = series(s, ANKLE(foot), 1);
        for (size_t f = 0; f < n; f++) {
            if (!a[f] || !t[f])
                continue;
            const double *q = &s->ankle_rot[(f * 2 + (size_t)foot) * 4];
            double inv[4], down[3] = {0.0, s->floor[f] - ay[f], 0.0}, l[3];
            prim__quat_conj(inv, q);
            prim__quat_rotate(l, inv, down);
            for (int k = 0; k < 3; k++)
                local[k] += l[k];
            h_sum += ay[f] - s->floor[f];
            count++;
        }
        count_all += count;
        if (count < 5)
            local[0] = local[1] = local[2] = 0.0; /* no flat stance seen: the ankle itself */
        else
            for (int k = 0; k < 3; k++)
                local[k] /= (double)count;
        memcpy(res->heel_m[foot], local, sizeof(local));
        res->heel_frames[foot] = count < 5 ? 0 : count;
        for (size_t f = 0; f < n; f++) {
            double w[3];
            prim__quat_rotate(w, &s->ankle_rot[(f * 2 + (size_t)foot) * 4], local);
            for (int k = 0; k < 3; k++)
                series(s, HEEL(foot), k)[f] = series(s, ANKLE(foot), k)[f] + w[k];
        }
        point_speed(s, HEEL(foot));
    }
    s->ankle_h = count_all >= 5 ? h_sum / (double)count_all : ANKLE_H_DEFAULT;
}

/* Runs of `val` shorter than len frames with the other value on both sides are flipped. */
static void
remove_short_runs(unsigned char *c, size_t n, unsigned char val, size_t len)
{
    size_t f = 0;
    while (f < n) {
        if (c[f] != val) {
            f++;
            continue;
        }
        size_t g = f;
        while (g < n && c[g] == val)
            g++;
        if (f > 0 && g < n && g - f < len)
            memset(&c[f], !val, g - f);
        f = g;
    }
}

static void
contacts(struct seg *s)
{
    size_t n = s->n;
    for (int foot = 0; foot < 2; foot++) {
        unsigned char *c = &s->contact[(size_t)foot * n];
        planted(s, HEEL(foot), c);
        planted(s, TOE(foot), s->flags);
        for (size_t f = 0; f < n; f++)
            c[f] = c[f] || s->flags[f];
        remove_short_runs(c, n, 0, frames_of(s, MIN_SWING_S));
        remove_short_runs(c, n, 1, frames_of(s, MIN_CONTACT_S));
    }
}

/* ---- 4. steps and bouts --------------------------------------------------------------- */

static int
cmp_land(const void *a, const void *b)
{
    const struct swing *x = a, *y = b;
    if (x->land != y->land)
        return x->land < y->land ? -1 : 1;
    return x->foot - y->foot;
}

static int
cmp_lift(const void *a, const void *b)
{
    const struct swing *x = a, *y = b;
    if (x->lift != y->lift)
        return x->lift < y->lift ? -1 : 1;
    return x->foot - y->foot;
}

static bool
near_frames(size_t a, size_t b, size_t tol)
{
    return (a > b ? a - b : b - a) <= tol;
}

static void
find_steps(struct seg *s)
{
    size_t n = s->n, min_swing = frames_of(s, MIN_SWING_S), sync = frames_of(s, JUMP_SYNC_S);
    s->n_swings = 0;
    for (int foot = 0; foot < 2; foot++) {
        const unsigned char *c = &s->contact[(size_t)foot * n];
        const double *x = series(s, ANKLE(foot), 0), *z = series(s, ANKLE(foot), 2);
        size_t f = 0;
        while (f < n) {
            if (c[f]) {
                f++;
                continue;
            }
            size_t g = f;
            while (g < n && !c[g])
                g++;
            size_t from = f > 0 ? f - 1 : 0, to = g < n ? g : n - 1;
            if (f > 0 || g >= min_swing)
                s->swings[s->n_swings++] = (struct swing){
                    .lift = f,
                    .land = g,
                    .foot = foot,
                    .step = hypot(x[to] - x[from], z[to] - z[from]) >= STEP_MIN_M,
                };
            f = g;
        }
    }
    /* both feet's swings are in lift-off order: pair the left's with the right's */
    qsort(s->swings, s->n_swings, sizeof(*s->swings), cmp_lift);
    for (size_t i = 0; i < s->n_swings; i++)
        for (size_t j = i + 1; j < s->n_swings && s->swings[j].lift <= s->swings[i].lift + sync;
             j++) {
            struct swing *a = &s->swings[i], *b = &s->swings[j];
            if (a->foot != b->foot && near_frames(a->land, b->land, sync))
                a->step = b->step = false;
        }
    s->n_steps = 0;
    for (size_t i = 0; i < s->n_swings; i++)
        if (s->swings[i].step && s->swings[i].land < n)
            s->steps[s->n_steps++] = s->swings[i];
    qsort(s->steps, s->n_steps, sizeof(*s->steps), cmp_land);
}

static void
find_bouts(struct seg *s)
{
    size_t stand = frames_of(s, STAND_MIN_S);
    s->n_bouts = 0;
    for (size_t i = 0; i < s->n_steps; i++) {
        const struct swing *st = &s->steps[i];
        struct bout *b = s->n_bouts > 0 ? &s->bouts[s->n_bouts - 1] : NULL;
        if (b != NULL && st->lift <= b->land + stand) {
            b->n_steps++;
            b->land = st->land > b->land ? st->land : b->land;
            b->lift = st->lift < b->lift ? st->lift : b->lift;
            continue;
        }
        s->bouts[s->n_bouts++] =
            (struct bout){.first_step = i, .n_steps = 1, .lift = st->lift, .land = st->land};
    }
    for (size_t k = 0; k < s->n_bouts; k++) {
        struct bout *b = &s->bouts[k];
        size_t before = k > 0 ? s->bouts[k - 1].land : 0;
        /* the next lift-off of a step, one still in the air when the take ends included */
        size_t lo = 0, hi = s->n_swings;
        while (lo < hi) {
            size_t mid = lo + (hi - lo) / 2;
            if (s->swings[mid].lift <= b->land)
                lo = mid + 1;
            else
                hi = mid;
        }
        while (lo < s->n_swings && !s->swings[lo].step)
            lo++;
        size_t after =
            lo < s->n_swings && s->swings[lo].lift < s->n - 1 ? s->swings[lo].lift : s->n - 1;
        /* a take that opens in a swing (lift-off at frame 0) was walking already */
        b->stand_before = b->lift > 0 && b->lift - before >= stand;
        b->stand_after = after > b->land && after - b->land >= stand;
    }
}

/* The frame a START begins: the last still frame of the root before the first lift-off. */
static size_t
start_onset(const struct seg *s, const struct bout *b, size_t lower)
{
    size_t back = frames_of(s, INIT_MAX_S);
    size_t lo = b->lift > back ? b->lift - back : 0;
    if (lo < lower)
        lo = lower;
    for (size_t f = b->lift; f > lo; f--)
        if (s->root_v[f - 1] <= STILL_V)
            return f - 1;
    return lo;
}

/* ---- 5. gait cycles ------------------------------------------------------------------- */

static int
push(struct seg *s, enum prim__action_type type, size_t first, size_t last, int foot)
{
    assert(last > first && last < s->n);
    if (s->n_actions == s->cap_actions) {
        size_t cap = s->cap_actions ? 2 * s->cap_actions : 16;
        struct prim__action *grown = prim__reallocarray(s->actions, cap, sizeof(*grown));
        if (grown == NULL)
            return PRIM_ENOMEM;
        s->actions = grown;
        s->cap_actions = cap;
    }
    const double *r0 = &s->clip->root[first * 3], *r1 = &s->clip->root[last * 3];
    s->actions[s->n_actions++] = (struct prim__action){
        .type = type,
        .first = first,
        .last = last,
        .foot = foot,
        .hand = -1,
        .length_m = hypot(r1[0] - r0[0], r1[2] - r0[2]),
        .duration_s = (double)(last - first) / s->fps,
        .turn_rad = s->psi[last] - s->psi[first],
        .reach_height_m = 0.0,
        .extreme = 0,
    };
    return 0;
}

static bool
running(const struct seg *s, const struct prim__action *a)
{
    size_t flight = 0;
    const unsigned char *l = s->contact, *r = s->contact + s->n;
    for (size_t f = a->first; f < a->last; f++)
        flight += !l[f] && !r[f];
    return (double)flight / s->fps >= FLIGHT_MIN_S || a->length_m / a->duration_s > RUN_V;
}

static double hand_s(const struct seg *s, int hand, int dir, size_t f);

/* Whether a hand is out of its band (above the shoulder, below the knee) for most of a. */
static bool
hands_out(const struct seg *s, const struct prim__action *a)
{
    size_t out = 0;
    for (size_t f = a->first; f < a->last; f++) {
        bool o = false;
        for (int hand = 0; hand < 2; hand++)
            o = o || hand_s(s, hand, 1, f) > s->shoulder_h + HIGH_MARGIN ||
                hand_s(s, hand, 1, f) < s->knee_h;
        out += o;
    }
    return (double)out > HANDS_OUT_FRAC * (double)(a->last - a->first);
}

/* A gait cycle that is walking: long enough, or turning, not too long, arms not reaching. */
static bool
walking_cycle(const struct seg *s, const struct prim__action *a)
{
    return (a->length_m >= CYCLE_MIN_M || fabs(a->turn_rad) >= TURN_MIN_RAD) &&
           a->duration_s <= CYCLE_MAX_S && !hands_out(s, a);
}

/*
 * The gait cycles of one bout, appended to the actions; start is the START's first frame
 * when the bout starts from standing. When final, running cycles are dropped and counted;
 * before, they count as locomotion.
 */
static int
bout_actions(struct seg *s, struct bout *b, size_t start, bool final)
{
    const struct swing *st = &s->steps[b->first_step];
    size_t n = b->n_steps;
    int chain;
    if (b->stand_after) {
        chain = st[n - 1].foot;
    } else if (b->stand_before) {
        size_t first = 0;
        for (size_t i = 1; i < n; i++)
            if (st[i].lift < st[first].lift)
                first = i;
        chain = 1 - st[first].foot;
    } else {
        size_t count[2] = {0, 0};
        for (size_t i = 0; i < n; i++)
            count[st[i].foot]++;
        chain = count[0] == count[1] ? st[0].foot : count[1] > count[0];
    }
    b->first_action = s->n_actions;
    size_t prev = SIZE_MAX;
    for (size_t i = 0; i < n; i++) {
        if (st[i].foot != chain)
            continue;
        int rc = 0;
        if (prev == SIZE_MAX) {
            /* a START holds at least one step of each foot or is followed by more */
            if (b->stand_before && st[i].land > start && n >= 2)
                rc = push(s, PRIM__ACTION_START, start, st[i].land, chain);
        } else {
            rc = push(s, PRIM__ACTION_STEP, prev, st[i].land, chain);
        }
        if (rc != 0)
            return rc;
        prev = st[i].land;
        if (s->n_actions == b->first_action)
            continue;
        struct prim__action *a = &s->actions[s->n_actions - 1];
        if (a->last == prev) {
            if (!walking_cycle(s, a)) {
                s->n_actions--;
                s->n_busy += final;
            } else if (final && running(s, a)) {
                s->n_actions--;
                s->n_running++;
            }
        }
    }
    b->n_actions = s->n_actions - b->first_action;
    if (b->stand_after && b->n_actions > 0) {
        struct prim__action *last = &s->actions[s->n_actions - 1];
        if (last->last == b->land && last->type == PRIM__ACTION_STEP)
            last->type = PRIM__ACTION_STOP;
    }
    return 0;
}

/* ---- 6. reaches ----------------------------------------------------------------------- */

/*
 * Peaks of x above thr with prominence prom, in time order (zig-zag: a peak is kept once x
 * has dropped by prom from it, or at the end of the clip; the next one may only start prom
 * above the valley between them).
 */
static size_t
find_peaks(const double *x, size_t n, double thr, double prom, size_t *out)
{
    size_t count = 0, peak = 0, valley = 0;
    enum { SEEK, PEAK, VALLEY } state = SEEK;
    for (size_t f = 0; f < n; f++) {
        switch (state) {
        case SEEK:
            if (x[f] > thr) {
                state = PEAK;
                peak = f;
            }
            break;
        case PEAK:
            if (x[f] > x[peak]) {
                peak = f;
            } else if (x[f] < x[peak] - prom) {
                out[count++] = peak;
                state = VALLEY;
                valley = f;
            }
            break;
        case VALLEY:
            if (x[f] < x[valley]) {
                valley = f;
            } else if (x[f] > thr && x[f] > x[valley] + prom) {
                state = PEAK;
                peak = f;
            }
            break;
        }
    }
    if (state == PEAK)
        out[count++] = peak;
    return count;
}

static int
cmp_reach(const void *a, const void *b)
{
    const struct reach *x = a, *y = b;
    return (x->extreme > y->extreme) - (x->extreme < y->extreme);
}

/* dir times the height of a hand above the floor at frame f. */
static double
hand_s(const struct seg *s, int hand, int dir, size_t f)
{
    return (double)dir * (series(s, HAND(hand), 1)[f] - s->floor[f]);
}

/*
 * From a reach's extreme towards bound (step -1 or +1): once the hand has come back by the
 * prominence, the last frame before it turns by REACH_TOL_M or stops (moves less than
 * REACH_QUIET_M in REACH_QUIET_S); when stop_mid (the neighbouring reach goes the other
 * way), at the latest where it crosses the middle of the hands' band.
 */
static size_t
scan_reach(const struct seg *s, const struct reach *r, size_t bound, int step, bool stop_mid)
{
    size_t quiet = frames_of(s, REACH_QUIET_S);
    double mid = (double)r->dir * 0.5 * (s->shoulder_h + s->knee_h);
    double top = hand_s(s, r->hand, r->dir, r->extreme);
    size_t fq = r->extreme;
    double m = top, vq = top;
    for (size_t f = r->extreme; f != bound;) {
        f = step < 0 ? f - 1 : f + 1;
        double v = hand_s(s, r->hand, r->dir, f);
        bool back = top - m >= REACH_PROMINENCE_M;
        if (back && v > m + REACH_TOL_M)
            break;
        m = fmin(m, v);
        if (!back || v < vq - REACH_QUIET_M) {
            fq = f;
            vq = fmin(vq, v);
        }
        if (back && (step < 0 ? fq - f : f - fq) > quiet)
            break;
        if (stop_mid && v < mid)
            break;
    }
    return fq;
}

static void
find_reaches(struct seg *s)
{
    size_t n = s->n;
    double *x = s->tmp;
    s->n_reaches = 0;
    for (int dir = 1; dir >= -1; dir -= 2) {
        for (size_t f = 0; f < n; f++)
            x[f] = fmax(hand_s(s, 0, dir, f), hand_s(s, 1, dir, f));
        double thr = dir > 0 ? s->shoulder_h + HIGH_MARGIN : -s->knee_h;
        size_t np = find_peaks(x, n, thr, REACH_PROMINENCE_M, s->peaks);
        for (size_t i = 0; i < np; i++) {
            size_t e = s->peaks[i];
            int hand = hand_s(s, 0, dir, e) >= hand_s(s, 1, dir, e) ? 0 : 1;
            s->reaches[s->n_reaches++] = (struct reach){
                .extreme = e,
                .dir = dir,
                .hand = hand,
                .height_m = series(s, HAND(hand), 1)[e] - s->floor[e],
            };
        }
    }
    qsort(s->reaches, s->n_reaches, sizeof(*s->reaches), cmp_reach);
    for (size_t i = 0; i < s->n_reaches; i++) {
        struct reach *r = &s->reaches[i];
        const struct reach *prev = i > 0 ? &s->reaches[i - 1] : NULL;
        const struct reach *next = i + 1 < s->n_reaches ? &s->reaches[i + 1] : NULL;
        r->onset = scan_reach(s, r, prev ? prev->extreme : 0, -1, prev && prev->dir != r->dir);
        r->ret = scan_reach(s, r, next ? next->extreme : n - 1, +1, next && next->dir != r->dir);
    }
    /* Neighbours that overlap meet where the hand comes back most between them. */
    for (size_t i = 0; i + 1 < s->n_reaches; i++) {
        struct reach *a = &s->reaches[i], *b = &s->reaches[i + 1];
        if (a->ret <= b->onset)
            continue;
        size_t best = a->ret < b->onset ? a->ret : b->onset;
        if (a->dir == b->dir)
            for (size_t f = a->extreme; f <= b->extreme; f++)
                if (hand_s(s, a->hand, a->dir, f) < hand_s(s, a->hand, a->dir, best))
                    best = f;
        a->ret = b->onset = best;
    }
}

/* ---- 7. the timeline ------------------------------------------------------------------ */

/* The last heel strike of any step at or before frame f, 0 if none (steps by landing). */
static size_t
last_strike(const struct seg *s, size_t f)
{
    size_t lo = 0, hi = s->n_steps;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->steps[mid].land <= f)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo > 0 ? s->steps[lo - 1].land : 0;
}

/* The walk prev (NULL: none) led into reach r: the cycle holding its onset is the ADAPT. */
static void
adapt(struct seg *s, const struct bout *prev, const struct reach *r)
{
    struct prim__action *acts = &s->actions[prev->first_action];
    size_t j = prev->n_actions - 1;
    while (j > 0 && acts[j].first > r->onset)
        j--;
    /* a hand already on its way before the walk's first cycle: the last cycle only */
    if (acts[j].first > r->onset)
        j = prev->n_actions - 1;
    for (; j < prev->n_actions; j++) {
        acts[j].type = PRIM__ACTION_ADAPT;
        acts[j].hand = r->hand;
        acts[j].reach_height_m = r->height_m;
        acts[j].extreme = r->extreme;
    }
}

/*
 * The REACHes whose extremes fall in (gap_first, gap_last), after walk prev (or NULL);
 * *next is the first reach not yet placed (reaches are in time order).
 */
static int
gap_reaches(struct seg *s, const struct bout *prev, size_t gap_first, size_t gap_last, size_t *next)
{
    size_t lag = frames_of(s, ADAPT_LAG_S);
    while (*next < s->n_reaches && s->reaches[*next].extreme <= gap_first)
        ++*next; /* inside the walk before: reaching while walking */
    for (bool first_in_gap = true; *next < s->n_reaches && s->reaches[*next].extreme < gap_last;
         ++*next) {
        const struct reach *r = &s->reaches[*next];
        size_t first = r->onset > gap_first ? r->onset : gap_first;
        size_t last = r->ret < gap_last ? r->ret : gap_last;
        /* steps that made no walk (a single step in) end at the last contact before it */
        size_t strike = last_strike(s, r->extreme);
        if (strike > first)
            first = strike;
        if (first_in_gap && prev != NULL && prev->n_actions > 0 && r->onset <= prev->land + lag &&
            s->actions[prev->first_action + prev->n_actions - 1].last == prev->land) {
            adapt(s, prev, r);
            first = prev->land;
        }
        first_in_gap = false;
        if (s->n_actions > 0 && first < s->actions[s->n_actions - 1].last)
            first = s->actions[s->n_actions - 1].last;
        if (last <= first)
            continue;
        int rc = push(s, PRIM__ACTION_REACH, first, last, -1);
        if (rc != 0)
            return rc;
        struct prim__action *a = &s->actions[s->n_actions - 1];
        a->hand = r->hand;
        a->reach_height_m = r->height_m;
        a->extreme = r->extreme;
    }
    return 0;
}

static int
assemble(struct seg *s)
{
    /* Which bouts are walks (or runs): those that yield a gait cycle. */
    size_t prev_land = 0;
    for (size_t k = 0; k < s->n_bouts; k++) {
        struct bout *b = &s->bouts[k];
        size_t start = b->stand_before ? start_onset(s, b, prev_land) : 0;
        int rc = bout_actions(s, b, start, false);
        if (rc != 0)
            return rc;
        b->walk = b->n_actions > 0;
        s->n_actions = 0;
        prev_land = b->land;
    }
    struct bout *prev = NULL;
    size_t next = 0;
    for (size_t k = 0; k <= s->n_bouts; k++) {
        struct bout *b = k < s->n_bouts ? &s->bouts[k] : NULL;
        if (b != NULL && !b->walk)
            continue;
        size_t gap_first = prev ? prev->land : 0;
        size_t start = b && b->stand_before ? start_onset(s, b, gap_first) : 0;
        size_t gap_last = b ? (b->stand_before ? start : b->lift) : s->n - 1;
        if (gap_last < gap_first)
            gap_last = gap_first;
        int rc = gap_reaches(s, prev, gap_first, gap_last, &next);
        if (rc == 0 && b != NULL) {
            if (s->n_actions > 0 && start < s->actions[s->n_actions - 1].last)
                start = s->actions[s->n_actions - 1].last;
            rc = bout_actions(s, b, start, true);
        }
        if (rc != 0)
            return rc;
        prev = b;
    }
    return 0;
}

/* ---- the whole ------------------------------------------------------------------------ */

/* The standing actor's heights from the rest pose (canonical: legs straight down). */
static void
body(struct seg *s)
{
    double rest[PRIM_JOINT_COUNT][3];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int p = prim_joint_parent(j);
        for (int k = 0; k < 3; k++)
            rest[j][k] = (p < 0 ? 0.0 : rest[p][k]) + s->clip->offsets[j][k];
    }
    double ankle = 0.5 * (rest[PRIM_JOINT_L_ANKLE][1] + rest[PRIM_JOINT_R_ANKLE][1]);
    s->hip_h = s->ankle_h - ankle;
    s->shoulder_h =
        s->hip_h + 0.5 * (rest[PRIM_JOINT_L_SHOULDER][1] + rest[PRIM_JOINT_R_SHOULDER][1]);
    s->knee_h = s->hip_h + 0.5 * (rest[PRIM_JOINT_L_KNEE][1] + rest[PRIM_JOINT_R_KNEE][1]);
}

static bool
upright(struct seg *s)
{
    double *h = s->tmp;
    for (size_t f = 0; f < s->n; f++)
        h[f] = series(s, P_ROOT, 1)[f] - s->floor[f];
    return s->hip_h > 0.2 && prim__quantile(h, s->n, 0.5) > 0.5 * s->hip_h;
}

static void
seg_fini(struct seg *s)
{
    free(s->pos);
    free(s->speed);
    free(s->ankle_rot);
    free(s->root_v);
    free(s->psi);
    free(s->floor);
    free(s->tmp);
    free(s->contact);
    free(s->flags);
    free(s->swings);
    free(s->steps);
    free(s->bouts);
    free(s->reaches);
    free(s->peaks);
    free(s->actions);
}

static const char *
plural(size_t n)
{
    return n == 1 ? "" : "s";
}

static void
explain(const struct seg *s, struct prim__segmentation *res)
{
    char *note = res->note;
    size_t size = sizeof(res->note);
    size_t run = s->n_running, busy = s->n_busy;
    if (s->n_actions == 0 && run > 0)
        snprintf(note, size,
                 "only running: %zu gait cycle%s with a flight phase or above %.1f m/s left out, "
                 "and no hand above the shoulder or below the knee outside a run",
                 run, plural(run), RUN_V);
    else if (s->n_actions == 0 && busy > 0)
        snprintf(note, size,
                 "no walking: %zu gait cycle%s of stepping in place or with a hand raised or "
                 "lowered left out, and no hand above the shoulder or below the knee outside a "
                 "walk",
                 busy, plural(busy));
    else if (s->n_actions == 0)
        snprintf(note, size,
                 "no gait cycle (%zu step%s, no two heel strikes of one foot in one walk) and no "
                 "hand above the shoulder or below the knee outside a walk",
                 s->n_steps, plural(s->n_steps));
    else if (run > 0 || busy > 0)
        snprintf(note, size,
                 "left out: %zu running gait cycle%s (a flight phase or above %.1f m/s), %zu of "
                 "stepping in place or with a hand raised or lowered",
                 run, plural(run), RUN_V, busy);
}

int
prim__segment_clip(const struct prim_clip *clip, struct prim__segmentation *out)
{
    if (clip == NULL || out == NULL || clip->n_frames < 1 || !(clip->fps > 0.0) ||
        clip->root == NULL || clip->rot == NULL)
        return PRIM_EINVAL;
    size_t n = clip->n_frames;
    struct seg s = {.clip = clip, .n = n, .fps = clip->fps};
    struct prim__segmentation res = {0};
    s.pos = prim__reallocarray(NULL, n, (size_t)P_COUNT * 3 * sizeof(double));
    s.speed = prim__reallocarray(NULL, n, (size_t)P_COUNT * sizeof(double));
    s.ankle_rot = prim__reallocarray(NULL, n, 2 * 4 * sizeof(double));
    s.root_v = prim__reallocarray(NULL, n, sizeof(double));
    s.psi = prim__reallocarray(NULL, n, sizeof(double));
    s.floor = prim__reallocarray(NULL, n, sizeof(double));
    s.tmp = prim__reallocarray(NULL, n, 2 * sizeof(double));
    s.contact = prim__calloc(n, 2);
    s.flags = prim__calloc(n, 2);
    /* each foot's swings alternate with its contacts: at most n / 2 + 1 a foot */
    s.swings = prim__reallocarray(NULL, n / 2 + 1, 2 * sizeof(*s.swings));
    s.steps = prim__reallocarray(NULL, n / 2 + 1, 2 * sizeof(*s.steps));
    s.bouts = prim__reallocarray(NULL, n / 2 + 1, 2 * sizeof(*s.bouts));
    /* peaks of each direction alternate with valleys: at most n / 2 + 1 each */
    s.reaches = prim__reallocarray(NULL, n / 2 + 1, 2 * sizeof(*s.reaches));
    s.peaks = prim__reallocarray(NULL, n, sizeof(*s.peaks));
    int rc = 0;
    if (!s.pos || !s.speed || !s.ankle_rot || !s.root_v || !s.psi || !s.floor || !s.tmp ||
        !s.contact || !s.flags || !s.swings || !s.steps || !s.bouts || !s.reaches || !s.peaks) {
        rc = PRIM_ENOMEM;
        goto done;
    }
    track(&s);
    floor_track(&s);
    memcpy(s.tmp, s.floor, n * sizeof(*s.tmp));
    res.floor_m = prim__quantile(s.tmp, n, 0.5);
    if ((double)(n - 1) / s.fps < MIN_CLIP_S) {
        snprintf(res.note, sizeof(res.note),
                 "the take lasts %.2f s, shorter than any action (%.1f s)", (double)(n - 1) / s.fps,
                 MIN_CLIP_S);
        goto done;
    }
    heels(&s, &res);
    body(&s);
    if (!upright(&s)) {
        snprintf(res.note, sizeof(res.note),
                 "the hips are not above the feet (the clip's up axis is not +Y, or the actor "
                 "lies or crawls), so foot contacts cannot be told");
        goto done;
    }
    contacts(&s);
    find_steps(&s);
    find_bouts(&s);
    find_reaches(&s);
    rc = assemble(&s);
    if (rc != 0)
        goto done;
    explain(&s, &res);
    res.n_actions = s.n_actions;
    res.actions = s.actions;
    s.actions = NULL;
    res.contact = s.contact;
    res.n_frames = n;
    s.contact = NULL;
done:
    seg_fini(&s);
    if (rc == 0)
        *out = res;
    return rc;
}

void
prim__segmentation_fini(struct prim__segmentation *seg)
{
    if (seg == NULL)
        return;
    free(seg->actions);
    free(seg->contact);
    seg->actions = NULL;
    seg->contact = NULL;
    seg->n_actions = 0;
    seg->n_frames = 0;
}

int
prim_clip_actions(const struct prim_clip *clip, struct prim_action_info **actions, size_t *n,
                  char note[256])
{
    if (clip == NULL || actions == NULL || n == NULL)
        return PRIM_EINVAL;
    struct prim__segmentation seg;
    int rc = prim__segment_clip(clip, &seg);
    if (rc != 0)
        return rc;
    struct prim_action_info *out = NULL;
    if (seg.n_actions > 0 && (out = calloc(seg.n_actions, sizeof(*out))) == NULL) {
        prim__segmentation_fini(&seg);
        return PRIM_ENOMEM;
    }
    for (size_t i = 0; i < seg.n_actions; i++) {
        const struct prim__action *a = &seg.actions[i];
        out[i] = (struct prim_action_info){prim__action_name(a->type), a->first, a->last,
                                           a->foot, a->hand, a->length_m, a->duration_s, a->turn_rad,
                                           a->reach_height_m};
    }
    if (note != NULL)
        snprintf(note, 256, "%s", seg.note);
    *actions = out;
    *n = seg.n_actions;
    prim__segmentation_fini(&seg);
    return 0;
}
