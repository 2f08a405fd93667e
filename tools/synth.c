/* SPDX-License-Identifier: MIT */
/*
 * synth.c - `prim synth --model MODEL.json (--distance D [--target-height H] | --target X,Y,Z)
 * [--jump T:DX] [--rate HZ] --out OUT.bvh|OUT.glb [--metrics M.json]`: one walk-and-reach by
 * an agent (prim_agent_*), written on the model's skeleton as BVH, or as glTF binary when the
 * file name ends in .glb, with metrics.
 *
 * The agent starts standing at the origin facing +Z. Frame k of the output is the pose
 * prim_agent_step() returns for the step from k / rate to (k + 1) / rate; a jump of the
 * target at T s is applied before the first step that starts at or after T. The run ends
 * 0.5 s after PRIM_EVENT_REACHED, or fails after 60 s without it.
 *
 * The metrics are measured on the frames written, by forward kinematics on the model's
 * skeleton, and know nothing of how the agent made them: the actions are cut where a frame
 * carries PRIM_EVENT_ACTION (or its action name changes), lengths are the hips' horizontal
 * travel, contacts are sole points (the model's heels and toes) within 1 cm of the floor; the
 * hips' fastest backward speed along the pelvis' facing and their largest acceleration,
 * sampled at 30 Hz as the real takes are, say whether the body lurches.
 */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "prim.h"
#include "tool.h"

#define SYNTH_TIMEOUT_S 60.0 /* no reach by then: a failure */
#define SYNTH_TAIL_S 2.0     /* after the reach: its rise into the stand, and a moment */
#define SYNTH_CONTACT_M 0.01 /* a sole point this close to the floor is in contact */
#define SYNTH_PALM_M 0.08    /* the palm: at most this far from the wrist along the hand */
#define SYNTH_ACCEL_HZ 30.0  /* the hips' acceleration is sampled at this rate */

struct synth_frame {
    double root[3];
    double rot[PRIM_JOINT_COUNT][4];
    const char *action; /* static, from the agent */
    unsigned events;
};

/* An executed action: the frames [first, next action's first). */
struct synth_action {
    const char *type;
    size_t first, end;
};

struct synth_args {
    const char *model, *out, *metrics;
    double distance_m, height_m, target[3];
    bool have_distance, have_height, have_target, have_jump;
    double jump_t_s, jump_dx_m;
    double rate_hz;
};

struct synth_run {
    struct prim_model *model;
    double offsets[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3];
    double heels[2][3];           /* in each ankle's frame */
    double target0[3], target[3]; /* first and final goal */
    struct prim_plan_action *planned;
    size_t n_planned;
    struct synth_frame *frames;
    size_t n_frames;
    size_t reached; /* the frame with PRIM_EVENT_REACHED */
    bool jumped;
    double jumped_at_s;
    double reach_miss_m;
    double stance_m;      /* the agent's, for the final goal */
    char plan_types[256]; /* the types of the plan last printed */
};

static bool
parse_triple(const char *s, double v[3])
{
    char *end;
    for (int k = 0; k < 3; k++) {
        v[k] = strtod(s, &end);
        if (end == s || !isfinite(v[k]))
            return false;
        if (k < 2 && *end != ',')
            return false;
        s = end + (k < 2);
    }
    return *end == '\0';
}

static bool
parse_jump(const char *s, double *t_s, double *dx_m)
{
    char *end;
    *t_s = strtod(s, &end);
    if (end == s || *end != ':' || !isfinite(*t_s) || *t_s < 0.0)
        return false;
    s = end + 1;
    *dx_m = strtod(s, &end);
    return end != s && *end == '\0' && isfinite(*dx_m);
}

/* Returns 0, or PRIM_TOOL_EXIT_INPUT after printing what was expected. */
static int
parse_args(int argc, char **argv, struct synth_args *a)
{
    memset(a, 0, sizeof(*a));
    a->rate_hz = 60.0;
    for (int i = 0; i < argc; i++) {
        const char *opt = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        bool ok = val != NULL;
        if (strcmp(opt, "--model") == 0) {
            a->model = val;
        } else if (strcmp(opt, "--out") == 0) {
            a->out = val;
        } else if (strcmp(opt, "--metrics") == 0) {
            a->metrics = val;
        } else if (strcmp(opt, "--distance") == 0) {
            ok = ok && prim_tool_number(val, &a->distance_m) && a->distance_m > 0.0;
            if (!ok) {
                fprintf(stderr, "prim: synth: --distance expects metres > 0\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
            a->have_distance = true;
        } else if (strcmp(opt, "--target-height") == 0) {
            ok = ok && prim_tool_number(val, &a->height_m);
            if (!ok) {
                fprintf(stderr, "prim: synth: --target-height expects a height in metres\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
            a->have_height = true;
        } else if (strcmp(opt, "--target") == 0) {
            if (!ok || !parse_triple(val, a->target)) {
                fprintf(stderr, "prim: synth: --target expects X,Y,Z in metres\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
            a->have_target = true;
        } else if (strcmp(opt, "--jump") == 0) {
            if (!ok || !parse_jump(val, &a->jump_t_s, &a->jump_dx_m)) {
                fprintf(stderr, "prim: synth: --jump expects T:DX, seconds >= 0 and metres\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
            a->have_jump = true;
        } else if (strcmp(opt, "--rate") == 0) {
            ok = ok && prim_tool_number(val, &a->rate_hz) && a->rate_hz >= 1.0 &&
                 a->rate_hz <= 1000.0;
            if (!ok) {
                fprintf(stderr, "prim: synth: --rate expects a frame rate of 1 to 1000 Hz\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
        } else {
            fprintf(stderr, "prim: synth: unexpected argument %s\n", opt);
            return PRIM_TOOL_EXIT_INPUT;
        }
        if (val == NULL) {
            fprintf(stderr, "prim: synth: %s expects a value\n", opt);
            return PRIM_TOOL_EXIT_INPUT;
        }
        i++;
    }
    if (a->have_target && (a->have_distance || a->have_height)) {
        fprintf(stderr, "prim: synth: --target X,Y,Z replaces --distance and --target-height\n");
        return PRIM_TOOL_EXIT_INPUT;
    }
    if (!a->have_target && !a->have_distance) {
        fprintf(stderr, "prim: synth expects --distance D or --target X,Y,Z\n");
        return PRIM_TOOL_EXIT_INPUT;
    }
    if (a->out == NULL) {
        fprintf(stderr, "prim: synth expects --out OUT.bvh or --out OUT.glb\n");
        return PRIM_TOOL_EXIT_INPUT;
    }
    if (prim_tool_check_clip_path("synth", a->out) != 0)
        return PRIM_TOOL_EXIT_INPUT;
    if (a->model == NULL)
        a->model = prim_tool_default_model();
    return 0;
}

/* The goal moved dx_m further along its horizontal direction from the origin (+Z if none). */
static void
jump_target(double target[3], double dx_m)
{
    double h = hypot(target[0], target[2]);
    double ux = h > 1e-9 ? target[0] / h : 0.0, uz = h > 1e-9 ? target[2] / h : 1.0;
    target[0] += dx_m * ux;
    target[2] += dx_m * uz;
}

static void
print_action(const struct prim_agent *agent, const char *action, double t_s)
{
    struct prim_plan_action now;
    if (prim_agent_plan(agent, &now, 1) > 0 && strcmp(now.type, action) == 0)
        fprintf(stderr, "prim: synth: %7.3f s  %-6s planned %.3f m in %.3f s\n", t_s, action,
                now.length_m, now.duration_s);
    else
        fprintf(stderr, "prim: synth: %7.3f s  %s\n", t_s, action);
}

/*
 * Prints the plan unless its actions are those expected, last: the agent replans every
 * gait cycle, and mostly only the lengths move.
 */
static void
print_plan(const struct prim_agent *agent, const char *why, double t_s, char last[256])
{
    struct prim_plan_action p[16];
    size_t n = prim_agent_plan(agent, p, 16);
    char line[512], types[256];
    size_t used = 0, used_types = 0;
    line[0] = types[0] = '\0';
    for (size_t i = 0; i < n && i < 16; i++) {
        used += (size_t)snprintf(line + used, sizeof(line) - used, " %s %.2f m", p[i].type,
                                 p[i].length_m);
        used_types +=
            (size_t)snprintf(types + used_types, sizeof(types) - used_types, " %s", p[i].type);
    }
    bool same = strcmp(types, last) == 0;
    snprintf(last, 256, "%s", types);
    if (!same)
        fprintf(stderr, "prim: synth: %7.3f s  %s:%s%s\n", t_s, why, line, n > 16 ? " ..." : "");
}

/* The run's frames as a clip on the model's skeleton (NULL, said why, on failure). */
static struct prim_clip *
run_clip(const struct synth_run *run, double rate_hz)
{
    struct prim_clip *clip = NULL;
    int rc = prim_clip_new(run->n_frames, rate_hz, &run->offsets[0][0], &run->ends[0][0], &clip);
    for (size_t i = 0; rc == 0 && i < run->n_frames; i++)
        rc = prim_clip_set_pose(clip, i, run->frames[i].root, &run->frames[i].rot[0][0]);
    if (rc != 0) {
        fprintf(stderr, "prim: synth: the frames as a clip: %s\n", prim_strerror(rc));
        prim_clip_free(clip);
        return NULL;
    }
    return clip;
}

static int
write_clip(const struct prim_clip *clip, const char *path)
{
    struct prim_error err = {0};
    int rc = prim_tool_save_clip(clip, path, &err);
    if (rc != 0) {
        prim_tool_report(rc, &err);
        return 1;
    }
    return 0;
}

/* Runs the agent; returns 0, or an exit code after printing why. */
static int
simulate(struct synth_run *run, const struct synth_args *a, struct prim_agent *agent)
{
    double dt = 1.0 / a->rate_hz;
    size_t tail = (size_t)lround(SYNTH_TAIL_S * a->rate_hz);
    size_t limit = (size_t)ceil(SYNTH_TIMEOUT_S * a->rate_hz);
    run->frames = calloc(limit + tail + 1, sizeof(*run->frames));
    if (run->frames == NULL) {
        fprintf(stderr, "prim: synth: out of memory\n");
        return 1;
    }
    bool reached = false;
    for (size_t k = 0;; k++) {
        double t_s = (double)k * dt;
        if (a->have_jump && !run->jumped && !reached && t_s >= a->jump_t_s) {
            jump_target(run->target, a->jump_dx_m);
            struct prim_error err = {0};
            int rc = prim_agent_set_goal(agent, run->target, &err);
            if (rc != 0)
                return prim_tool_report(rc, &err);
            run->jumped = true;
            run->jumped_at_s = t_s;
            fprintf(stderr, "prim: synth: %7.3f s  target moved to (%.3f, %.3f, %.3f)\n", t_s,
                    run->target[0], run->target[1], run->target[2]);
        }
        if (!reached && k >= limit) {
            /* The frames are written all the same: they show what went wrong. */
            const char *last = run->n_frames ? run->frames[run->n_frames - 1].action : "none";
            struct prim_clip *clip = run_clip(run, a->rate_hz);
            bool kept = clip != NULL && write_clip(clip, a->out) == 0;
            prim_clip_free(clip);
            fprintf(stderr, "prim: synth: no reach within %g s (last action \"%s\")%s%s\n",
                    SYNTH_TIMEOUT_S, last, kept ? "; frames written to " : "", kept ? a->out : "");
            return 1;
        }
        struct prim_pose pose;
        int rc = prim_agent_step(agent, dt, &pose);
        if (rc != 0) {
            fprintf(stderr, "prim: synth: prim_agent_step: %s\n", prim_strerror(rc));
            return 1;
        }
        struct synth_frame *f = &run->frames[run->n_frames++];
        memcpy(f->root, pose.root, sizeof(f->root));
        memcpy(f->rot, pose.rot, sizeof(f->rot));
        f->action = pose.action != NULL ? pose.action : "?";
        f->events = pose.events;
        bool begun = (pose.events & PRIM_EVENT_ACTION) || k == 0 ||
                     strcmp(f->action, run->frames[k - 1].action) != 0;
        if (begun)
            print_action(agent, f->action, t_s);
        if (begun && k > 0 && strcmp(run->frames[k - 1].action, "stand") != 0) {
            /* The action that ended leaves the plan. */
            const char *rest = strchr(run->plan_types + 1, ' ');
            memmove(run->plan_types, rest != NULL ? rest : "", rest != NULL ? strlen(rest) + 1 : 1);
        }
        if ((pose.events & PRIM_EVENT_PLAN) && k > 0)
            print_plan(agent, "replanned", t_s, run->plan_types);
        if (!reached && (pose.events & PRIM_EVENT_REACHED)) {
            reached = true;
            run->reached = k;
            run->reach_miss_m = prim_agent_reach_miss(agent);
            run->stance_m = prim_agent_stance_m(agent);
            fprintf(stderr,
                    "prim: synth: %7.3f s  reached (miss before the arm correction %.3f m)\n", t_s,
                    run->reach_miss_m);
        }
        if (reached && k >= run->reached + tail)
            break;
    }
    if (a->have_jump && !run->jumped)
        fprintf(stderr, "prim: synth: the reach ended before the jump at %g s; no jump made\n",
                a->jump_t_s);
    return 0;
}

/* ---- Metrics ------------------------------------------------------------------------- */

static double
horizontal(const double a[3], const double b[3])
{
    return hypot(a[0] - b[0], a[2] - b[2]);
}

static double
distance3(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* The rotation angle between two unit quaternions, in [0, pi]. */
static double
angle_between(const double a[4], const double b[4])
{
    double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    double aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3];
    double bb = b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3];
    double d = fabs(ab) / sqrt(aa * bb);
    return 2.0 * acos(d < 1.0 ? d : 1.0);
}

/* A JSON number, or null where there is none (jansson refuses NaN and infinities). */
static json_t *
number(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

/* Cuts the frames into actions; returns how many (at most run->n_frames). */
static size_t
cut_actions(const struct synth_run *run, struct synth_action *acts)
{
    size_t n = 0;
    for (size_t i = 0; i < run->n_frames; i++) {
        const struct synth_frame *f = &run->frames[i];
        if (i == 0 || (f->events & PRIM_EVENT_ACTION) ||
            strcmp(f->action, run->frames[i - 1].action) != 0) {
            if (n > 0)
                acts[n - 1].end = i;
            acts[n++] = (struct synth_action){.type = f->action, .first = i};
        }
    }
    if (n > 0)
        acts[n - 1].end = run->n_frames;
    return n;
}

struct synth_feet {
    double skate_m, penetration_m;
    size_t skate_frame;       /* where the worst slide ends */
    int skate_point;          /* 0 l heel, 1 l toe, 2 r heel, 3 r toe */
    size_t contact_frames[4]; /* l heel, l toe, r heel, r toe */
};

/* Foot skate: for every maximal run of contact frames of a sole point, its largest horizontal
 * displacement from where the run began; the largest over all runs and points. */
static void
measure_feet(const struct synth_run *run, const struct prim_clip *clip, struct synth_feet *out)
{
    const int ankles[2] = {PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_ANKLE};
    memset(out, 0, sizeof(*out));
    double lowest = 0.0;
    for (int s = 0; s < 2; s++) {
        int j = ankles[s];
        const double *sole[2] = {run->heels[s], run->ends[j]};
        for (int pt = 0; pt < 2; pt++) {
            bool in = false;
            double start[3] = {0.0, 0.0, 0.0};
            for (size_t i = 0; i < run->n_frames; i++) {
                double w[3];
                prim_clip_point(clip, i, j, sole[pt], w);
                lowest = w[1] < lowest ? w[1] : lowest;
                if (w[1] >= SYNTH_CONTACT_M) {
                    in = false;
                    continue;
                }
                out->contact_frames[2 * s + pt]++;
                if (!in)
                    memcpy(start, w, sizeof(start));
                in = true;
                double d = horizontal(w, start);
                if (d > out->skate_m) {
                    out->skate_m = d;
                    out->skate_frame = i;
                    out->skate_point = 2 * s + pt;
                }
            }
        }
    }
    out->penetration_m = -lowest;
}

/*
 * The hips as a viewer sees them: the fastest they move backwards along the pelvis' facing
 * (its +Z on the floor), m/s, and their largest acceleration sampled at SYNTH_ACCEL_HZ (m/s^2,
 * second differences of positions interpolated at those instants), as the real takes are
 * measured at their rate (30 Hz for ACCAD).
 */
static void
measure_hips(const struct synth_run *run, const struct prim_clip *clip,
             double (*pos)[PRIM_JOINT_COUNT][3], double rate_hz, double *backwards_m_s,
             double *accel_m_s2)
{
    size_t n = run->n_frames;
    *backwards_m_s = 0.0;
    for (size_t i = 1; i < n; i++) {
        double ahead[3];
        prim_clip_point(clip, i, PRIM_JOINT_HIPS, (const double[3]){0.0, 0.0, 1.0}, ahead);
        for (int k = 0; k < 3; k++)
            ahead[k] -= pos[i][PRIM_JOINT_HIPS][k];
        double len = hypot(ahead[0], ahead[2]);
        if (len < 1e-9)
            continue;
        double v = ((pos[i][0][0] - pos[i - 1][0][0]) * ahead[0] +
                    (pos[i][0][2] - pos[i - 1][0][2]) * ahead[2]) *
                   rate_hz / len;
        *backwards_m_s = fmax(*backwards_m_s, -v);
    }
    /* The hips at time t, linearly between frames. */
    double duration = (double)(n - 1) / rate_hz, h = 1.0 / SYNTH_ACCEL_HZ, p[3][3];
    *accel_m_s2 = 0.0;
    for (double t = h; t + h <= duration; t += h) {
        for (int k = 0; k < 3; k++) {
            double x = (t + (k - 1) * h) * rate_hz;
            size_t f = (size_t)floor(x);
            double u = x - (double)f;
            if (f + 1 >= n) {
                f = n - 2;
                u = 1.0;
            }
            for (int c = 0; c < 3; c++)
                p[k][c] = (1.0 - u) * pos[f][0][c] + u * pos[f + 1][0][c];
        }
        double a[3];
        for (int c = 0; c < 3; c++)
            a[c] = (p[2][c] - 2.0 * p[1][c] + p[0][c]) / (h * h);
        *accel_m_s2 = fmax(*accel_m_s2, sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    }
}

static json_t *
quat_json(const double q[4])
{
    return json_pack("[f, f, f, f]", q[0], q[1], q[2], q[3]);
}

static int
write_metrics(const struct synth_run *run, const struct prim_clip *clip, double rate_hz,
              const char *path)
{
    size_t n = run->n_frames;
    double(*pos)[PRIM_JOINT_COUNT][3] = malloc(n * sizeof(*pos));
    struct synth_action *acts = malloc(n * sizeof(*acts));
    if (pos == NULL || acts == NULL) {
        free(pos);
        free(acts);
        fprintf(stderr, "prim: synth: out of memory\n");
        return 1;
    }
    for (size_t i = 0; i < n; i++)
        prim_clip_positions(clip, i, pos[i]);
    size_t n_acts = cut_actions(run, acts);

    /* The reach: the last one begun by the frame that reported the goal reached. */
    size_t reach = n_acts;
    for (size_t i = 0; i < n_acts; i++)
        if (strcmp(acts[i].type, "reach") == 0 && acts[i].first <= run->reached)
            reach = i;

    json_t *actions = json_array(), *lengths = json_array(), *durations = json_array();
    for (size_t i = 0; i < n_acts; i++) {
        if (strcmp(acts[i].type, "stand") == 0)
            continue;
        json_array_append_new(actions, json_string(acts[i].type));
        if (i >= reach)
            continue;
        /* The stand at the start, if any, is not a step: from the first non-stand frame. */
        json_array_append_new(lengths,
                              json_real(horizontal(pos[acts[i].end][0], pos[acts[i].first][0])));
        json_array_append_new(durations,
                              json_real((double)(acts[i].end - acts[i].first) / rate_hz));
    }
    json_t *planned = json_array();
    for (size_t i = 0; i < run->n_planned; i++)
        json_array_append_new(planned, json_pack("{s:s, s:f, s:f}", "type", run->planned[i].type,
                                                 "length_m", run->planned[i].length_m, "duration_s",
                                                 run->planned[i].duration_s));

    double final_m = (double)NAN, hand_m = (double)NAN, reach_s = (double)NAN;
    size_t hand_frame = 0;
    json_t *start_rot = json_null();
    if (reach < n_acts) {
        const struct synth_action *r = &acts[reach];
        final_m = horizontal(pos[r->first][0], run->target);
        reach_s = (double)(run->reached + 1 - r->first) / rate_hz;
        /* Either hand: the agent reaches for a goal on its left with the left one. */
        static const int wrists[2] = {PRIM_JOINT_L_WRIST, PRIM_JOINT_R_WRIST};
        double palm[2][3];
        for (int h = 0; h < 2; h++) {
            memcpy(palm[h], run->ends[wrists[h]], sizeof(palm[h]));
            double len =
                sqrt(palm[h][0] * palm[h][0] + palm[h][1] * palm[h][1] + palm[h][2] * palm[h][2]);
            for (int k = 0; k < 3 && len > SYNTH_PALM_M; k++)
                palm[h][k] *= SYNTH_PALM_M / len;
        }
        hand_m = HUGE_VAL;
        for (size_t i = r->first; i < r->end; i++) {
            for (int h = 0; h < 2; h++) {
                double w[3];
                prim_clip_point(clip, i, wrists[h], palm[h], w);
                double d = distance3(w, run->target);
                if (d < hand_m) {
                    hand_m = d;
                    hand_frame = i;
                }
            }
        }
        start_rot = json_array();
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            json_array_append_new(start_rot, quat_json(run->frames[r->first].rot[j]));
    } else {
        fprintf(stderr, "prim: synth: no \"reach\" action before the goal was reported reached\n");
    }

    /* Joint steps: the hips' local rotation is its world one, so the root turn is included. */
    double step_max = 0.0;
    int step_joint = 0;
    size_t step_frame = 0;
    for (size_t i = 1; i < n; i++)
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            double d = angle_between(run->frames[i].rot[j], run->frames[i - 1].rot[j]);
            if (d > step_max) {
                step_max = d;
                step_joint = j;
                step_frame = i;
            }
        }

    struct synth_feet feet;
    measure_feet(run, clip, &feet);
    double backwards_m_s, accel_m_s2;
    measure_hips(run, clip, pos, rate_hz, &backwards_m_s, &accel_m_s2);
    json_t *contacts =
        json_pack("{s:I, s:I, s:I, s:I}", "l_heel", (json_int_t)feet.contact_frames[0], "l_toe",
                  (json_int_t)feet.contact_frames[1], "r_heel", (json_int_t)feet.contact_frames[2],
                  "r_toe", (json_int_t)feet.contact_frames[3]);

    json_t *doc = json_object();
    json_object_set_new(doc, "actions", actions);
    json_object_set_new(doc, "planned", planned);
    json_object_set_new(doc, "step_lengths_m", lengths);
    json_object_set_new(doc, "durations_s", durations);
    json_object_set_new(doc, "reach_duration_s", number(reach_s));
    json_object_set_new(doc, "final_distance_m", number(final_m));
    json_object_set_new(doc, "comfort_m", number(prim_model_comfort_m(run->model)));
    json_object_set_new(doc, "stance_m", number(run->stance_m));
    json_object_set_new(doc, "hand_error_m", number(hand_m));
    json_object_set_new(doc, "hand_error_frame", json_integer((json_int_t)hand_frame));
    json_object_set_new(doc, "reach_miss_m", number(run->reach_miss_m));
    json_object_set_new(doc, "foot_skate_m", number(feet.skate_m));
    json_object_set_new(doc, "floor_penetration_m", number(feet.penetration_m));
    static const char *const points[4] = {"l_heel", "l_toe", "r_heel", "r_toe"};
    json_object_set_new(doc, "foot_skate_frame", json_integer((json_int_t)feet.skate_frame));
    json_object_set_new(doc, "foot_skate_point", json_string(points[feet.skate_point]));
    json_object_set_new(doc, "contact_frames", contacts);
    json_object_set_new(doc, "hips_backwards_m_s", number(backwards_m_s));
    json_object_set_new(doc, "hips_accel_m_s2", number(accel_m_s2));
    json_object_set_new(doc, "max_joint_step_rad", number(step_max));
    json_object_set_new(doc, "max_joint_speed_rad_s", number(step_max * rate_hz));
    json_object_set_new(doc, "max_joint_step_joint", json_string(prim_joint_name(step_joint)));
    json_object_set_new(doc, "max_joint_step_frame", json_integer((json_int_t)step_frame));
    json_object_set_new(doc, "reach_start_rot", start_rot);
    json_object_set_new(doc, "reach_start_frame",
                        reach < n_acts ? json_integer((json_int_t)acts[reach].first) : json_null());
    json_object_set_new(doc, "reached_frame", json_integer((json_int_t)run->reached));
    json_object_set_new(doc, "frames", json_integer((json_int_t)n));
    json_object_set_new(doc, "rate_hz", json_real(rate_hz));
    json_object_set_new(doc, "target",
                        json_pack("[f, f, f]", run->target[0], run->target[1], run->target[2]));
    if (run->jumped) {
        json_object_set_new(
            doc, "initial_target",
            json_pack("[f, f, f]", run->target0[0], run->target0[1], run->target0[2]));
        json_object_set_new(doc, "jumped_at_s", json_real(run->jumped_at_s));
    }
    int rc =
        json_dump_file(doc, path, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9));
    json_decref(doc);
    free(pos);
    free(acts);
    if (rc != 0) {
        fprintf(stderr, "prim: %s: cannot write\n", path);
        return 1;
    }
    return 0;
}

/* After the first goal: the plan as the agent made it, before anything moved. */
static int
record_plan(struct synth_run *run, const struct prim_agent *agent)
{
    struct prim_plan_action first[32];
    size_t n = prim_agent_plan(agent, first, 32);
    run->planned = calloc(n > 0 ? n : 1, sizeof(*run->planned));
    if (run->planned == NULL)
        return 1;
    if (n > 32)
        prim_agent_plan(agent, run->planned, n);
    else
        memcpy(run->planned, first, n * sizeof(*first));
    run->n_planned = n;
    return 0;
}

int
prim_tool_synth(int argc, char **argv)
{
    struct synth_args a;
    int rc = parse_args(argc, argv, &a);
    if (rc != 0)
        return rc;
    struct synth_run run = {0};
    run.reach_miss_m = (double)NAN;
    run.stance_m = (double)NAN;
    struct prim_error err = {0};
    rc = prim_model_load(a.model, &run.model, &err);
    if (rc != 0)
        return prim_tool_report(rc, &err);
    prim_model_skeleton(run.model, run.offsets, run.ends);
    prim_model_heels(run.model, run.heels);
    if (a.have_target) {
        memcpy(run.target, a.target, sizeof(run.target));
    } else {
        double range[2];
        double typical = prim_model_reach_height_m(run.model, range);
        run.target[0] = 0.0;
        run.target[1] = a.have_height ? a.height_m : typical;
        run.target[2] = a.distance_m;
    }
    memcpy(run.target0, run.target, sizeof(run.target0));

    struct prim_agent *agent = NULL;
    rc = prim_agent_new(run.model, NULL, &agent);
    if (rc != 0) {
        fprintf(stderr, "prim: synth: cannot make an agent: %s\n", prim_strerror(rc));
        prim_model_unref(run.model);
        return 1;
    }
    rc = prim_agent_set_goal(agent, run.target, &err);
    if (rc != 0) {
        rc = prim_tool_report(rc, &err);
        goto out;
    }
    if (record_plan(&run, agent) != 0) {
        fprintf(stderr, "prim: synth: out of memory\n");
        rc = 1;
        goto out;
    }
    fprintf(stderr,
            "prim: synth: target (%.3f, %.3f, %.3f), reach from %.3f m (the data's "
            "comfort distance %.3f m)\n",
            run.target[0], run.target[1], run.target[2], prim_agent_stance_m(agent),
            prim_model_comfort_m(run.model));
    print_plan(agent, "plan", 0.0, run.plan_types);
    rc = simulate(&run, &a, agent);
    /* One clip of the frames, for the file and for the metrics. */
    struct prim_clip *clip = rc == 0 ? run_clip(&run, a.rate_hz) : NULL;
    if (rc == 0 && clip == NULL)
        rc = 1;
    if (rc == 0)
        rc = write_clip(clip, a.out);
    if (rc == 0 && a.metrics != NULL)
        rc = write_metrics(&run, clip, a.rate_hz, a.metrics);
    prim_clip_free(clip);
    if (rc == 0)
        fprintf(stderr, "prim: synth: wrote %s: %zu frames at %g Hz (%.2f s)\n", a.out,
                run.n_frames, a.rate_hz, (double)run.n_frames / a.rate_hz);
out:
    free(run.frames);
    free(run.planned);
    prim_agent_free(agent);
    prim_model_unref(run.model);
    return rc;
}
