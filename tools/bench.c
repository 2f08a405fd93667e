/* SPDX-License-Identifier: MIT */
/*
 * bench.c - `prim bench [--agents N] [--seconds S] [--threads T] [--model MODEL.json]
 * [--seed N]`: how long the whole per-frame step of many agents takes.
 *
 * N agents stand at random places and headings in a 40 m square, each with a random goal 1.5
 * to 8 m away at a height around the model's typical reach; an agent that reaches gets a new
 * goal from where it stands. All are stepped at 1/60 s, frame by frame, for S simulated
 * seconds, first with the fast evaluator, then with libsvm's reference path on min(N, 20)
 * agents for min(S, 1) s (it is about a hundred times slower). The random numbers come from
 * one splitmix64 stream per agent, seeded by the seed and the agent's index, so the run does
 * not depend on how the agents are split across threads. Each thread owns a contiguous slice
 * of the agents; the wall time (CLOCK_MONOTONIC) covers the stepping only, from before the
 * first frame to after the last thread is joined. JSON on stdout, progress on stderr.
 */
#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "prim.h"
#include "tool.h"

#define BENCH_RATE_HZ 60.0
#define BENCH_TAU 6.283185307179586476925286766559 /* 2 pi */
#define BENCH_FIELD_M 20.0   /* agents start in [-20, 20] m squared */
#define BENCH_GOAL_MIN_M 1.5 /* goals are this far from the agent, or more */
#define BENCH_GOAL_MAX_M 8.0
#define BENCH_HEIGHT_M 0.25 /* goal heights: the typical reach height +- this, within range */
#define BENCH_LIBSVM_AGENTS 20
#define BENCH_LIBSVM_SECONDS 1.0

struct bench_agent {
    struct prim_agent *agent;
    uint64_t rng;
};

struct bench_slice {
    struct bench_agent *agents; /* borrowed: this thread's own */
    size_t n;
    size_t frames; /* per agent */
    double height_lo_m, height_hi_m;
    size_t reaches;
    int status; /* the first failure, 0 if none */
    pthread_t thread;
};

struct bench_result {
    size_t agents, agent_frames, reaches;
    double seconds, wall_s;
    unsigned threads;
};

/* Uniform in [0, 1), by SplitMix64 (Steele, Lea and Flood 2014): the sequence the figures
 * of earlier runs were measured with, the agents' places and goals the same. */
static double
uniform(uint64_t *rng)
{
    uint64_t z = (*rng += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return (double)((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
}

static int
new_goal(struct bench_agent *a, const double at[3], double height_lo_m, double height_hi_m)
{
    double angle = BENCH_TAU * uniform(&a->rng);
    double d = BENCH_GOAL_MIN_M + (BENCH_GOAL_MAX_M - BENCH_GOAL_MIN_M) * uniform(&a->rng);
    double goal[3] = {at[0] + d * sin(angle),
                      height_lo_m + (height_hi_m - height_lo_m) * uniform(&a->rng),
                      at[2] + d * cos(angle)};
    return prim_agent_set_goal(a->agent, goal, NULL);
}

static void *
run_slice(void *arg)
{
    struct bench_slice *s = arg;
    struct prim_pose pose;
    for (size_t f = 0; f < s->frames; f++) {
        for (size_t i = 0; i < s->n; i++) {
            struct bench_agent *a = &s->agents[i];
            prim_agent_prefetch(i + 1 < s->n ? s->agents[i + 1].agent : NULL, /* as primd does */
                                i + 2 < s->n ? s->agents[i + 2].agent : NULL);
            int rc = prim_agent_step(a->agent, 1.0 / BENCH_RATE_HZ, &pose);
            if (rc == 0 && (pose.events & PRIM_EVENT_REACHED)) {
                s->reaches++;
                rc = new_goal(a, pose.root, s->height_lo_m, s->height_hi_m);
            }
            if (rc != 0 && s->status == 0)
                s->status = rc;
        }
    }
    return NULL;
}

static double
now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* One timed run; returns 0 or an exit code after printing why. */
static int
run_phase(struct prim_model *model, enum prim_evaluator evaluator, size_t n_agents, double seconds,
          unsigned threads, uint64_t seed, struct bench_result *out)
{
    double range[2];
    double typical = prim_model_reach_height_m(model, range);
    double lo = fmax(range[0], typical - BENCH_HEIGHT_M);
    double hi = fmin(range[1], typical + BENCH_HEIGHT_M);
    if (threads > n_agents)
        threads = (unsigned)n_agents;
    struct bench_agent *agents = calloc(n_agents, sizeof(*agents));
    struct bench_slice *slices = calloc(threads, sizeof(*slices));
    int code = 0;
    if (agents == NULL || slices == NULL) {
        fprintf(stderr, "prim: bench: out of memory\n");
        code = 1;
        goto out;
    }
    for (size_t i = 0; i < n_agents; i++) {
        struct bench_agent *a = &agents[i];
        a->rng = (seed << 32) ^ (uint64_t)i;
        struct prim_agent_options opt = {
            .size = sizeof(struct prim_agent_options),
            .x_m = BENCH_FIELD_M * (2.0 * uniform(&a->rng) - 1.0),
            .z_m = BENCH_FIELD_M * (2.0 * uniform(&a->rng) - 1.0),
            .heading_rad = BENCH_TAU * uniform(&a->rng),
            .evaluator = evaluator,
        };
        int rc = prim_agent_new(model, &opt, &a->agent);
        if (rc == 0) {
            double at[3] = {opt.x_m, 0.0, opt.z_m};
            rc = new_goal(a, at, lo, hi);
        }
        if (rc != 0) {
            fprintf(stderr, "prim: bench: cannot make agent %zu: %s\n", i, prim_strerror(rc));
            code = 1;
            goto out;
        }
    }
    size_t frames = (size_t)lround(seconds * BENCH_RATE_HZ);
    for (unsigned t = 0; t < threads; t++) {
        struct bench_slice *s = &slices[t];
        size_t first = n_agents * t / threads, last = n_agents * (t + 1) / threads;
        s->agents = agents + first;
        s->n = last - first;
        s->frames = frames;
        s->height_lo_m = lo;
        s->height_hi_m = hi;
    }
    /* The calling thread steps the first slice itself. */
    double start = now_s();
    unsigned started = 1;
    for (; started < threads; started++)
        if (pthread_create(&slices[started].thread, NULL, run_slice, &slices[started]) != 0)
            break;
    run_slice(&slices[0]);
    for (unsigned t = 1; t < started; t++)
        pthread_join(slices[t].thread, NULL);
    double wall = now_s() - start;
    if (started < threads) {
        fprintf(stderr, "prim: bench: cannot start thread %u of %u\n", started + 1, threads);
        code = 1;
        goto out;
    }
    memset(out, 0, sizeof(*out));
    for (unsigned t = 0; t < threads; t++) {
        out->reaches += slices[t].reaches;
        if (slices[t].status != 0 && code == 0) {
            fprintf(stderr, "prim: bench: an agent failed: %s\n", prim_strerror(slices[t].status));
            code = 1;
        }
    }
    out->agents = n_agents;
    out->agent_frames = n_agents * frames;
    out->seconds = (double)frames / BENCH_RATE_HZ;
    out->wall_s = wall;
    out->threads = threads;
out:
    for (size_t i = 0; agents != NULL && i < n_agents; i++)
        prim_agent_free(agents[i].agent);
    free(agents);
    free(slices);
    return code;
}

static json_t *
result_json(const struct bench_result *r)
{
    double per_s = (double)r->agent_frames / r->wall_s;
    return json_pack("{s:f, s:f, s:I, s:I, s:f, s:f, s:I, s:I}", "agent_frames_per_s", per_s,
                     "ns_per_agent_frame", 1e9 * r->wall_s / (double)r->agent_frames,
                     "agent_frames", (json_int_t)r->agent_frames, "agents", (json_int_t)r->agents,
                     "seconds", r->seconds, "wall_s", r->wall_s, "threads", (json_int_t)r->threads,
                     "reaches", (json_int_t)r->reaches);
}

static void
print_result(const char *name, const struct bench_result *r)
{
    fprintf(stderr,
            "prim: bench: %s: %zu agents x %.0f frames on %u thread%s: %.3f s wall, "
            "%.0f agent frames/s, %.0f ns each, %zu reaches\n",
            name, r->agents, r->seconds * BENCH_RATE_HZ, r->threads, r->threads == 1 ? "" : "s",
            r->wall_s, (double)r->agent_frames / r->wall_s,
            1e9 * r->wall_s / (double)r->agent_frames, r->reaches);
}

static bool
parse_count(const char *s, double lo, double hi, double *out)
{
    return s != NULL && prim_tool_number(s, out) && *out == floor(*out) && *out >= lo && *out <= hi;
}

int
prim_tool_bench(int argc, char **argv)
{
    double agents = 1000.0, seconds = 5.0, threads = 1.0, seed = 1.0;
    const char *model_path = NULL;
    for (int i = 0; i < argc; i++) {
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(argv[i], "--agents") == 0) {
            if (!parse_count(val, 1.0, 1e6, &agents)) {
                fprintf(stderr, "prim: bench: --agents expects a whole number, 1 to 1000000\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
        } else if (strcmp(argv[i], "--seconds") == 0) {
            if (val == NULL || !prim_tool_number(val, &seconds) ||
                !(seconds >= 1.0 / BENCH_RATE_HZ && seconds <= 3600.0)) {
                fprintf(stderr, "prim: bench: --seconds expects simulated seconds, 1/60 to "
                                "3600\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
        } else if (strcmp(argv[i], "--threads") == 0) {
            if (!parse_count(val, 1.0, 256.0, &threads)) {
                fprintf(stderr, "prim: bench: --threads expects a whole number, 1 to 256\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
        } else if (strcmp(argv[i], "--seed") == 0) {
            if (!parse_count(val, 0.0, 4294967295.0, &seed)) {
                fprintf(stderr, "prim: bench: --seed expects a whole number >= 0\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
        } else if (strcmp(argv[i], "--model") == 0) {
            if (val == NULL) {
                fprintf(stderr, "prim: bench: --model expects a model file\n");
                return PRIM_TOOL_EXIT_INPUT;
            }
            model_path = val;
        } else {
            fprintf(stderr, "prim: bench: unexpected argument %s\n", argv[i]);
            return PRIM_TOOL_EXIT_INPUT;
        }
        i++;
    }
    if (model_path == NULL)
        model_path = prim_tool_default_model();
    struct prim_error err = {0};
    struct prim_model *model = NULL;
    int rc = prim_model_load(model_path, &model, &err);
    if (rc != 0)
        return prim_tool_report(rc, &err);
    fprintf(stderr, "prim: bench: model %s\n", model_path);

    size_t n = (size_t)agents;
    unsigned t = (unsigned)threads;
    struct bench_result fast, ref;
    rc = run_phase(model, PRIM_EVALUATOR_FAST, n, seconds, t, (uint64_t)seed, &fast);
    if (rc == 0)
        print_result("fast", &fast);
    size_t n_ref = n < BENCH_LIBSVM_AGENTS ? n : BENCH_LIBSVM_AGENTS;
    double s_ref = seconds < BENCH_LIBSVM_SECONDS ? seconds : BENCH_LIBSVM_SECONDS;
    if (rc == 0)
        rc = run_phase(model, PRIM_EVALUATOR_LIBSVM, n_ref, s_ref, t, (uint64_t)seed, &ref);
    if (rc == 0) {
        print_result("libsvm", &ref);
        json_t *lib = result_json(&ref);
        json_object_set_new(lib, "note",
                            json_string("libsvm's svm_predict is the slow reference path: run "
                                        "on min(agents, 20) agents for min(seconds, 1) s"));
        json_t *doc = json_pack("{s:o, s:o, s:I, s:I, s:f, s:f, s:I, s:s}", "fast",
                                result_json(&fast), "libsvm", lib, "agents", (json_int_t)n,
                                "threads", (json_int_t)t, "seconds", fast.seconds, "rate_hz",
                                BENCH_RATE_HZ, "seed", (json_int_t)seed, "model", model_path);
        json_object_set_new(doc, "libsvm_slowdown",
                            json_real((ref.wall_s / (double)ref.agent_frames) /
                                      (fast.wall_s / (double)fast.agent_frames)));
        json_dumpf(doc, stdout, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(6));
        fputc('\n', stdout);
        json_decref(doc);
    }
    prim_model_unref(model);
    return rc;
}
