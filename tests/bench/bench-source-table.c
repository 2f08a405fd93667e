/* SPDX-License-Identifier: MIT */
/*
 * bench-source-table - how fast the sources are evaluated: for a model (default: the shipped
 * models/default.json) builds the source table and prints its build time and size, then
 * nanoseconds per source value on an agent's per-frame workload (every source at the 51
 * delayed states of its follower, the model's own delays, a state near the cycle) by the
 * table (prim__source_table_eval_delayed), by the table's cycle path at r = 1
 * (prim__source_table_eval_cycle, angles in turns: where an agent's followers are) and by
 * libsvm (prim__svr_predict on the rotated states, rotations precomputed), best of --repeat
 * runs (default 5), and the largest difference between the table and libsvm.
 *
 *   build/tests/bench/bench-source-table [--repeat N] [MODEL.json]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "model.h"
#include "private.h"
#include "signals.h"
#include "source_table.h"
#include "svr.h"

#define N_DELAYS PRIM__SIGNALS

static double sink; /* keeps the results observable */

int
main(int argc, char **argv)
{
    int repeat = 5;
    const char *path = NULL;
    char fallback[4096];
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc)
            repeat = atoi(argv[++i]);
        else
            path = argv[i];
    }
    if (path == NULL) {
        snprintf(fallback, sizeof(fallback), "%s/models/default.json", PRIM_SOURCE_ROOT);
        path = fallback;
    }
    if (repeat < 1) {
        fprintf(stderr, "usage: bench-source-table [--repeat N] [MODEL.json]\n");
        return 2;
    }
    struct prim_model *model = NULL;
    struct prim_error err = {0};
    if (prim_model_load(path, &model, &err) != 0) {
        fprintf(stderr, "bench-source-table: %s:%ld: %s\n", err.path, err.line, err.text);
        return 1;
    }
    size_t n_src = model->n_sources, n_sv = 0;
    for (size_t j = 0; j < n_src; j++)
        n_sv += prim__svr_parts(model->svr[j]).n_sv;

    struct prim__source_table *table = NULL;
    double build_s = HUGE_VAL;
    for (int r = 0; r < repeat; r++) {
        struct prim__source_table *t = NULL;
        double t0 = prim_test_seconds();
        if (prim__source_table_build(model->svr, n_src, &t) != 0) {
            fprintf(stderr, "bench-source-table: table build failed\n");
            return 1;
        }
        build_s = fmin(build_s, prim_test_seconds() - t0);
        prim__source_table_free(table);
        table = t;
    }

    /* The model's delays as rotations: delta_ij = 2 pi tau_ij / n_samples. */
    double delta[PRIM__MODEL_MAX_SOURCES][N_DELAYS], cd[PRIM__MODEL_MAX_SOURCES][N_DELAYS];
    double sd[PRIM__MODEL_MAX_SOURCES][N_DELAYS];
    uint32_t turns[PRIM__MODEL_MAX_SOURCES][N_DELAYS];
    for (size_t j = 0; j < n_src; j++) {
        for (size_t i = 0; i < N_DELAYS; i++) {
            delta[j][i] = PRIM_TAU * model->delays[i * n_src + j] / (double)model->n_samples;
            turns[j][i] = prim__source_table_turns(delta[j][i]);
            cd[j][i] = cos(delta[j][i]);
            sd[j][i] = sin(delta[j][i]);
        }
    }

    /* Frames: a state near the cycle, advancing by a 60 Hz step of the model's omega. */
    const int table_frames = 20000, svm_frames = 100;
    double out[N_DELAYS];
    float on_cycle[N_DELAYS];
    double table_s = HUGE_VAL, cycle_s = HUGE_VAL, svm_s = HUGE_VAL, worst = 0.0;
    for (int rep = 0; rep < repeat; rep++) {
        uint64_t rng = 1;
        double theta = 0.0, t0 = prim_test_seconds(), acc = 0.0;
        for (int f = 0; f < table_frames; f++) {
            double r = 0.98 + 0.04 * prim_test_uniform(&rng);
            theta += model->omega_rad_s / 60.0;
            if (theta >= PRIM_TAU)
                theta -= PRIM_TAU;
            for (size_t j = 0; j < n_src; j++) {
                prim__source_table_eval_delayed(table, j, r, theta, delta[j], N_DELAYS, out);
                acc += out[f % N_DELAYS];
            }
        }
        table_s = fmin(table_s, prim_test_seconds() - t0);

        theta = 0.0;
        t0 = prim_test_seconds();
        for (int f = 0; f < table_frames; f++) {
            theta += model->omega_rad_s / 60.0;
            if (theta >= PRIM_TAU)
                theta -= PRIM_TAU;
            uint32_t at = prim__source_table_turns(theta);
            for (size_t j = 0; j < n_src; j++) {
                prim__source_table_eval_cycle(table, j, at, turns[j], N_DELAYS, on_cycle);
                acc += (double)on_cycle[f % N_DELAYS];
            }
        }
        cycle_s = fmin(cycle_s, prim_test_seconds() - t0);

        rng = 1;
        theta = 0.0;
        t0 = prim_test_seconds();
        for (int f = 0; f < svm_frames; f++) {
            double r = 0.98 + 0.04 * prim_test_uniform(&rng);
            theta += model->omega_rad_s / 60.0;
            if (theta >= PRIM_TAU)
                theta -= PRIM_TAU;
            double x = r * cos(theta), y = r * sin(theta);
            for (size_t j = 0; j < n_src; j++) {
                for (size_t i = 0; i < N_DELAYS; i++) {
                    /* R(-delta) (x, y) */
                    double xr = cd[j][i] * x + sd[j][i] * y, yr = cd[j][i] * y - sd[j][i] * x;
                    out[i] = prim__svr_predict(model->svr[j], xr, yr);
                }
                acc += out[f % N_DELAYS];
                if (rep == 0) {
                    double tab[N_DELAYS];
                    prim__source_table_eval_delayed(table, j, r, theta, delta[j], N_DELAYS, tab);
                    for (size_t i = 0; i < N_DELAYS; i++)
                        worst = fmax(worst, fabs(tab[i] - out[i]));
                }
            }
        }
        /* The comparison ran inside the first repetition: time only the others if any. */
        if (rep > 0 || repeat == 1)
            svm_s = fmin(svm_s, prim_test_seconds() - t0);
        sink += acc;
    }

    double evals_table = (double)table_frames * (double)n_src * N_DELAYS;
    double evals_svm = (double)svm_frames * (double)n_src * N_DELAYS;
    printf("{\"model\": \"%s\", \"sources\": %zu, \"support_vectors\": %zu, "
           "\"table_bytes\": %zu, \"table_build_s\": %.3f, "
           "\"table_ns_per_eval\": %.1f, \"cycle_ns_per_eval\": %.1f, "
           "\"libsvm_ns_per_eval\": %.0f, \"speedup\": %.0f, "
           "\"frame_us_table\": %.2f, \"frame_us_cycle\": %.2f, \"frame_us_libsvm\": %.0f, "
           "\"max_abs_diff\": %.2e, \"runs\": %d}\n",
           path, n_src, n_sv, prim__source_table_bytes(table), build_s, 1e9 * table_s / evals_table,
           1e9 * cycle_s / evals_table, 1e9 * svm_s / evals_svm,
           (svm_s / evals_svm) / (table_s / evals_table), 1e6 * table_s / table_frames,
           1e6 * cycle_s / table_frames, 1e6 * svm_s / svm_frames, worst, repeat);
    prim__source_table_free(table);
    prim_model_unref(model);
    return sink == 12345.678 ? 3 : 0;
}
