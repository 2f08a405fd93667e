/* SPDX-License-Identifier: MIT */
/*
 * bench-frames - what a frame costs primd's worker to encode: for N agents (default 100) in
 * made-up poses (roots in a 40 m square, unit quaternions, phases in [0, 1), from a fixed
 * seed) prints microseconds per frame and bytes per frame in JSON and in the binary layout,
 * best of --repeat runs (default 5) of 200 frames each; and nanoseconds per number for
 * primd_format_f32 against snprintf's "%.9g", which JSON frames used before it.
 *
 *   build/tests/bench/bench-frames [--agents N] [--repeat R]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "number.h"
#include "proto.h"

#define FRAMES 200
#define NUMBERS 100000

static double sink; /* keeps the results observable */

static void
random_poses(struct primd_agent_frame *agents, char (*ids)[24], size_t n)
{
    uint64_t rng = 7;
    for (size_t i = 0; i < n; i++) {
        struct prim_pose *p = &agents[i].pose;
        snprintf(ids[i], sizeof(ids[i]), "a%zu", i);
        agents[i].id = ids[i];
        for (int k = 0; k < 3; k++)
            p->root[k] = k == 1 ? 0.9 : 40.0 * prim_test_uniform(&rng) - 20.0;
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            double q[4], norm = 0.0;
            for (int k = 0; k < 4; k++) {
                q[k] = prim_test_normal(&rng);
                norm += q[k] * q[k];
            }
            for (int k = 0; k < 4; k++)
                p->rot[j][k] = q[k] / sqrt(norm);
        }
        p->phase = prim_test_uniform(&rng);
        p->kind = PRIM_ACTION_STEP;
        p->action = prim_action_name(p->kind);
    }
}

/* Best microseconds per frame over `repeat` runs; *bytes, the frame's length. */
static double
encode_us(const struct primd_agent_frame *agents, size_t n, bool json, int repeat, size_t *bytes)
{
    double best = HUGE_VAL;
    for (int r = 0; r < repeat; r++) {
        double t0 = prim_test_seconds();
        for (uint32_t f = 0; f < FRAMES; f++) {
            void *frame =
                json ? (void *)primd_encode_frame_json(f, f / 60.0, agents, n, 16, bytes)
                     : (void *)primd_encode_frame_binary(f, f / 60.0, agents, n, 16, bytes, NULL);
            if (frame == NULL) {
                fprintf(stderr, "bench-frames: out of memory\n");
                exit(1);
            }
            sink += (double)((unsigned char *)frame)[16 + f % *bytes];
            free(frame);
        }
        best = fmin(best, 1e6 * (prim_test_seconds() - t0) / FRAMES);
    }
    return best;
}

/* Best nanoseconds per number over `repeat` runs, by primd_format_f32 or by snprintf. */
static double
number_ns(const float *values, bool ours, int repeat)
{
    double best = HUGE_VAL;
    char text[PRIMD_F32_TEXT_MAX];
    for (int r = 0; r < repeat; r++) {
        double t0 = prim_test_seconds();
        for (size_t i = 0; i < NUMBERS; i++) {
            size_t len = ours ? primd_format_f32(text, values[i])
                              : (size_t)snprintf(text, sizeof(text), "%.9g", (double)values[i]);
            sink += (double)(len + (size_t)text[0]);
        }
        best = fmin(best, 1e9 * (prim_test_seconds() - t0) / NUMBERS);
    }
    return best;
}

int
main(int argc, char **argv)
{
    size_t n = 100;
    int repeat = 5;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--agents") == 0 && i + 1 < argc)
            n = (size_t)atol(argv[++i]);
        else if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench-frames [--agents N] [--repeat R]\n");
            return 2;
        }
    }
    if (n == 0 || repeat < 1) {
        fprintf(stderr, "bench-frames: --agents and --repeat take a positive number\n");
        return 2;
    }
    struct primd_agent_frame *agents = calloc(n, sizeof(*agents));
    char(*ids)[24] = calloc(n, sizeof(*ids));
    float *values = malloc(NUMBERS * sizeof(*values));
    if (agents == NULL || ids == NULL || values == NULL) {
        fprintf(stderr, "bench-frames: out of memory\n");
        return 1;
    }
    random_poses(agents, ids, n);
    for (size_t i = 0; i < NUMBERS; i++) /* the frame's own numbers, over and over */
        values[i] = (float)agents[i / 73 % n].pose.rot[i % 68 / 4][i % 4];

    size_t json_bytes = 0, bin_bytes = 0;
    double json_us = encode_us(agents, n, true, repeat, &json_bytes);
    double bin_us = encode_us(agents, n, false, repeat, &bin_bytes);
    printf("%zu agents: JSON %.1f us a frame (%zu bytes), binary %.1f us a frame (%zu bytes)\n", n,
           json_us, json_bytes, bin_us, bin_bytes);
    printf("a number: primd_format_f32 %.1f ns, snprintf \"%%.9g\" %.1f ns\n",
           number_ns(values, true, repeat), number_ns(values, false, repeat));
    free(values);
    free(ids);
    free(agents);
    return sink == 12345.678 ? 3 : 0;
}
