/* SPDX-License-Identifier: MIT */
/*
 * bench-demix - how long anechoic demixing (the paper's Eq. 1, lib/learn/demix.c) and PCA take at
 * the training's sizes: synthetic mixtures of smooth periodic sources (harmonics 1 to 4)
 * with random weights and delays and 1 % noise, fitted with shared and free delays. Prints
 * per configuration the best-of-repeats wall time of prim__demix_fit, its iterations, the
 * kept restart and Q against the truth's and PCA's, then the time of the held-out weight fits
 * (prim__demix_fit_weights, and prim__demix_fit_weights_delays for free delays) on a fifth
 * as many new trials.
 *
 *   build/tests/bench/bench-demix [--trials R] [--signals I] [--samples N] [--sources J,J,..]
 *                                 [--restarts K] [--tolerance T] [--max-iterations M]
 *                                 [--repeat N] [--free]
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "demix.h"
#include "harness.h"
#include "pca.h"
#include "private.h"

/* x (R I n) = sum_j w s_j(t - tau) + 1 % noise; clean without the noise. Sources and delays
 * come from src_seed, weights, jitter and noise from seed; jitter > 0 adds per-trial delay
 * jitter U(-jitter, jitter). */
static void
make_mixture(size_t R, size_t I, size_t n, size_t J, double jitter, uint64_t src_seed,
             uint64_t seed, double *x, double *clean)
{
    uint64_t rng = src_seed;
    double amp[8][5], ph[8][5];
    for (size_t j = 0; j < J; j++) {
        for (int h = 1; h <= 4; h++) {
            amp[j][h] = 0.1 + 0.9 * prim_test_uniform(&rng);
            ph[j][h] = PRIM_TAU * prim_test_uniform(&rng);
        }
    }
    double *tau = calloc(I * J, sizeof(double));
    ASSERT(tau);
    for (size_t k = 0; k < I * J; k++)
        tau[k] = (double)n * prim_test_uniform(&rng);
    rng = seed;
    memset(clean, 0, R * I * n * sizeof(double));
    for (size_t r = 0; r < R; r++) {
        for (size_t i = 0; i < I; i++) {
            for (size_t j = 0; j < J; j++) {
                double w = prim_test_normal(&rng), t0 = tau[i * J + j];
                if (jitter > 0.0)
                    t0 += jitter * (2.0 * prim_test_uniform(&rng) - 1.0);
                for (size_t k = 0; k < n; k++) {
                    double v = 0.0;
                    for (int h = 1; h <= 4; h++)
                        v +=
                            amp[j][h] * cos(PRIM_TAU * h * ((double)k - t0) / (double)n + ph[j][h]);
                    clean[(r * I + i) * n + k] += w * v;
                }
            }
        }
    }
    double e = 0.0;
    for (size_t k = 0; k < R * I * n; k++)
        e += clean[k] * clean[k];
    double sigma = 0.01 * sqrt(e / (double)(R * I * n));
    for (size_t k = 0; k < R * I * n; k++)
        x[k] = clean[k] + sigma * prim_test_normal(&rng);
    free(tau);
}

int
main(int argc, char **argv)
{
    size_t R = 120, I = 51, n = 64;
    int restarts = 4, repeat = 3, max_it = 0;
    double tol = 0.0;
    bool with_free = false;
    size_t Js[16] = {1, 3, 5, 8}, nJ = 4;
    for (int a = 1; a < argc; a++) {
        if (!strcmp(argv[a], "--trials") && a + 1 < argc)
            R = (size_t)atol(argv[++a]);
        else if (!strcmp(argv[a], "--signals") && a + 1 < argc)
            I = (size_t)atol(argv[++a]);
        else if (!strcmp(argv[a], "--samples") && a + 1 < argc)
            n = (size_t)atol(argv[++a]);
        else if (!strcmp(argv[a], "--restarts") && a + 1 < argc)
            restarts = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--tolerance") && a + 1 < argc)
            tol = atof(argv[++a]);
        else if (!strcmp(argv[a], "--max-iterations") && a + 1 < argc)
            max_it = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--sources") && a + 1 < argc) {
            char *p = argv[++a];
            for (nJ = 0; nJ < PRIM_ARRAY_SIZE(Js) && *p;) {
                long v = strtol(p, &p, 10);
                if (v < 1 || v > 8)
                    break;
                Js[nJ++] = (size_t)v;
                if (*p == ',')
                    p++;
            }
        } else if (!strcmp(argv[a], "--repeat") && a + 1 < argc)
            repeat = atoi(argv[++a]);
        else if (!strcmp(argv[a], "--free"))
            with_free = true;
        else {
            fprintf(stderr,
                    "usage: %s [--trials R] [--signals I] [--samples N] [--sources J,..] "
                    "[--restarts K] [--tolerance T] [--max-iterations M] [--repeat N] "
                    "[--free]\n",
                    argv[0]);
            return 2;
        }
    }
    double *x = calloc(R * I * n, sizeof(double)), *clean = calloc(R * I * n, sizeof(double));
    double *comp = calloc(8 * n, sizeof(double)), *xhat = calloc(R * I * n, sizeof(double));
    size_t Rh = R / 5 ? R / 5 : 1;
    double *xh = calloc(Rh * I * n, sizeof(double)), *ch = calloc(Rh * I * n, sizeof(double));
    double *wh = calloc(Rh * I * 8, sizeof(double)), *th = calloc(Rh * I * 8, sizeof(double));
    ASSERT(x && clean && comp && xhat && xh && ch && wh && th);
    printf("%zu trials x %zu signals x %zu samples, %d restarts, tolerance %g, max %d "
           "iterations (0: defaults), best of %d; held out: %zu trials\n",
           R, I, n, restarts, tol, max_it, repeat, Rh);
    printf("%-7s %2s %9s %6s %7s %9s %9s %9s %10s %9s\n", "delays", "J", "fit s", "iters",
           "restart", "Q", "truth Q", "PCA Q", "held-out s", "held Q");
    for (int free_delays = 0; free_delays <= (with_free ? 1 : 0); free_delays++) {
        for (size_t c = 0; c < nJ; c++) {
            size_t J = Js[c];
            make_mixture(R, I, n, J, free_delays ? 3.0 : 0.0, 1000 + J, 1, x, clean);
            struct prim__demix_data d = {R, I, n, x};
            struct prim__demix_options o = {0};
            o.n_sources = J;
            o.shared_delays = !free_delays;
            o.restarts = restarts;
            o.tolerance = tol;
            o.max_iterations = max_it;
            o.seed = 1;
            double best = HUGE_VAL;
            struct prim__demix_model model = {0};
            for (int k = 0; k < repeat; k++) {
                prim__demix_model_fini(&model);
                double t0 = prim_test_seconds();
                ASSERT_EQ(prim__demix_fit(&d, &o, &model), 0);
                best = fmin(best, prim_test_seconds() - t0);
            }
            double t0 = prim_test_seconds();
            ASSERT_EQ(prim__pca_fit(x, R * I, n, J, comp), 0);
            prim__pca_project(x, R * I, n, J, comp, xhat);
            double pca_s = prim_test_seconds() - t0;
            double q_pca = prim__quality(x, xhat, R * I * n);
            /* Held-out trials: other weights (and jitter) of the same mixture's sources. */
            make_mixture(Rh, I, n, J, free_delays ? 3.0 : 0.0, 1000 + J, 2, xh, ch);
            struct prim__demix_data dh = {Rh, I, n, xh};
            t0 = prim_test_seconds();
            if (free_delays)
                ASSERT_EQ(prim__demix_fit_weights_delays(&dh, J, model.sources, th, wh), 0);
            else
                ASSERT_EQ(prim__demix_fit_weights(&dh, J, model.sources, model.delays, wh), 0);
            double held_s = prim_test_seconds() - t0;
            prim__demix_reconstruct(Rh, I, n, J, model.sources, free_delays ? th : model.delays,
                                    !free_delays, wh, ch);
            double q_held = prim__quality(xh, ch, Rh * I * n);
            printf("%-7s %2zu %9.3f %6d %7d %9.6f %9.6f %9.6f %10.3f %9.6f  (PCA %.3f s)\n",
                   free_delays ? "free" : "shared", J, best, model.iterations, model.restart,
                   model.q, prim__quality(x, clean, R * I * n), q_pca, held_s, q_held, pca_s);
            fflush(stdout);
            prim__demix_model_fini(&model);
        }
    }
    free(x);
    free(clean);
    free(comp);
    free(xhat);
    free(xh);
    free(ch);
    free(wh);
    free(th);
    return 0;
}
