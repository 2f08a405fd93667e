/* SPDX-License-Identifier: MIT */
/*
 * test-gait.c - the synthesized walk looks like the data it was learned from.
 *
 * Every normal gait cycle of the default model's training takes (ACCAD Female1 and Male1,
 * CMU) gives its stride length, its duration and, for the joints that carry a walk, its
 * excursion: the largest rotation between any two frames of the cycle. The default model's
 * agent then walks 8 m and 5 m; each of its normal steps must lie within the spread of the
 * real cycles (their least to their largest) in all of these. The table also shows where
 * they sit in the middle 80 % of the real ones (10th to 90th percentile, and the median). Prints
 * both, so a note can quote them. Skips (77) without the data.
 */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "prim.h"

static const int joints[] = {PRIM_JOINT_SPINE,   PRIM_JOINT_L_SHOULDER, PRIM_JOINT_R_SHOULDER,
                             PRIM_JOINT_L_ELBOW, PRIM_JOINT_R_ELBOW,    PRIM_JOINT_L_HIP,
                             PRIM_JOINT_R_HIP,   PRIM_JOINT_L_KNEE,     PRIM_JOINT_R_KNEE,
                             PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_ANKLE};
#define N_JOINTS (sizeof(joints) / sizeof(joints[0]))
#define N_FIGURES (2 + N_JOINTS) /* length, duration, excursions */

/* The figures of every cycle seen: [cycle][figure]. */
struct cycles {
    double (*fig)[N_FIGURES];
    size_t n;
};

static double
quat_angle(const double a[4], const double b[4])
{
    double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    return 2.0 * acos(fmin(1.0, d));
}

/* Figures of one cycle of n frames of local rotations rot[f][j]. */
static void
cycle_figures(double (*rot)[PRIM_JOINT_COUNT][4], size_t n, double length_m, double duration_s,
              double out[N_FIGURES])
{
    out[0] = length_m;
    out[1] = duration_s;
    for (size_t k = 0; k < N_JOINTS; k++) {
        double worst = 0.0;
        for (size_t a = 0; a < n; a++)
            for (size_t b = a + 1; b < n; b++)
                worst = fmax(worst, quat_angle(rot[a][joints[k]], rot[b][joints[k]]));
        out[2 + k] = worst;
    }
}

static void
add(struct cycles *c, const double f[N_FIGURES])
{
    c->fig = realloc(c->fig, (c->n + 1) * sizeof(*c->fig));
    ASSERT(c->fig != NULL);
    memcpy(c->fig[c->n++], f, sizeof(c->fig[0]));
}

static int
compare(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The q-quantile of figure k over the cycles (order statistic). */
static double
quantile(const struct cycles *c, size_t k, double q)
{
    double *v = calloc(c->n, sizeof(double));
    ASSERT(v != NULL);
    for (size_t i = 0; i < c->n; i++)
        v[i] = c->fig[i][k];
    qsort(v, c->n, sizeof(double), compare);
    double r = v[(size_t)floor(q * (double)(c->n - 1))];
    free(v);
    return r;
}

static void
real_cycles(const char *dir_path, struct cycles *s)
{
    DIR *dir = opendir(dir_path);
    ASSERT(dir != NULL);
    struct dirent *e;
    while ((e = readdir(dir)) != NULL) {
        if (!prim_test_has_suffix(e->d_name, ".bvh"))
            continue;
        char path[8192];
        snprintf(path, sizeof(path), "%s/%s", dir_path, e->d_name);
        struct prim_take *take;
        struct prim_clip *clip;
        struct prim_error err;
        if (prim_take_load(path, NULL, &take, &err) != 0 ||
            prim_clip_from_take(take, &clip, &err) != 0)
            FAIL("%s: %s", path, err.text);
        struct prim_action_info *acts;
        size_t n_acts;
        ASSERT_EQ(prim_clip_actions(clip, &acts, &n_acts, NULL), 0);
        for (size_t i = 0; i < n_acts; i++) {
            if (strcmp(acts[i].type, "step") != 0)
                continue;
            size_t n = acts[i].last - acts[i].first + 1;
            double(*rot)[PRIM_JOINT_COUNT][4] = calloc(n, sizeof(*rot));
            ASSERT(rot != NULL);
            for (size_t f = 0; f < n; f++) {
                double root[3];
                prim_clip_pose(clip, acts[i].first + f, root, rot[f]);
            }
            double fig[N_FIGURES];
            cycle_figures(rot, n, acts[i].length_m, acts[i].duration_s, fig);
            add(s, fig);
            free(rot);
        }
        free(acts);
        prim_clip_free(clip);
        prim_take_free(take);
    }
    closedir(dir);
}

/* The agent walks `distance` ahead; each of its normal steps widens s. */
static void
synthesized_cycles(struct prim_model *model, double distance, struct cycles *s)
{
    enum { MAX_FRAMES = 60 * 30 };
    double(*rot)[PRIM_JOINT_COUNT][4] = calloc(MAX_FRAMES, sizeof(*rot));
    ASSERT(rot != NULL);
    struct prim_agent *a;
    struct prim_error err;
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    double goal[3] = {0.0, prim_model_reach_height_m(model, NULL), distance};
    ASSERT_EQ(prim_agent_set_goal(a, goal, &err), 0);
    size_t n = 0;
    double start[3] = {0, 0, 0};
    bool in_step = false;
    for (int f = 0; f < MAX_FRAMES; f++) {
        struct prim_pose p;
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        if (p.events & PRIM_EVENT_ACTION) {
            if (in_step && n > 1) {
                double fig[N_FIGURES];
                cycle_figures(rot, n, hypot(p.root[0] - start[0], p.root[2] - start[2]),
                              (double)n / 60.0, fig);
                add(s, fig);
            }
            in_step = strcmp(p.action, "step") == 0;
            n = 0;
            memcpy(start, p.root, sizeof(start));
        }
        if (in_step)
            memcpy(rot[n++], p.rot, sizeof(rot[0]));
        if (p.events & PRIM_EVENT_REACHED)
            break;
    }
    prim_agent_free(a);
    free(rot);
}

int
main(void)
{
    const char *mocap = prim_test_mocap_dir_or_skip();
    static const char *const folders[] = {"accad-female1", "accad-male1", "cmu-daz"};
    struct cycles real = {0}, synth = {0};
    for (size_t i = 0; i < sizeof(folders) / sizeof(folders[0]); i++) {
        char dir[4096];
        snprintf(dir, sizeof(dir), "%s/%s", mocap, folders[i]);
        real_cycles(dir, &real);
    }
    struct prim_model *model = prim_test_shipped_model();
    synthesized_cycles(model, 8.0, &synth);
    synthesized_cycles(model, 5.0, &synth);
    prim_model_unref(model);
    ASSERT(real.n > 50);
    ASSERT(synth.n >= 4);

    printf("%zu real normal gait cycles, %zu synthesized (walks of 8 m and 5 m)\n", real.n,
           synth.n);
    printf("%-12s %17s %29s %17s\n", "figure", "real: spread", "10th .. 90th (median)",
           "synthesized");
    int bad = 0;
    for (size_t k = 0; k < N_FIGURES; k++) {
        const char *name = k == 0   ? "length m"
                           : k == 1 ? "duration s"
                                    : prim_joint_name(joints[k - 2]);
        double scale = k < 2 ? 1.0 : 180.0 / 3.14159265358979;
        double lo = quantile(&real, k, 0.0), hi = quantile(&real, k, 1.0);
        double slo = quantile(&synth, k, 0.0), shi = quantile(&synth, k, 1.0);
        bool ok = slo >= lo && shi <= hi;
        printf("%-12s %7.2f .. %6.2f   %7.2f .. %6.2f (%6.2f)   %7.2f .. %6.2f%s\n", name,
               scale * lo, scale * hi, scale * quantile(&real, k, 0.1),
               scale * quantile(&real, k, 0.9), scale * quantile(&real, k, 0.5), scale * slo,
               scale * shi, ok ? "" : "  OUTSIDE");
        bad += !ok;
    }
    printf("(joints: the largest rotation within a cycle, degrees)\n");
    free(real.fig);
    free(synth.fig);
    ASSERT_EQ(bad, 0);
    return 0;
}
