/* SPDX-License-Identifier: MIT */
/*
 * nonperiodic.c - the step-wise regression's first step (demix.h; the paper's section 2.3):
 * for every trial and signal its mean and its weight of the non-periodic source
 * s0 = cos(phi / 2), the weight that closes what is left into a period, so that what
 * demixing is given is periodic. Allocates nothing; any thread.
 */
#include <math.h>
#include <stdbool.h>

#include "demix.h"
#include "private.h"

/* s0 is tabulated on the stack for up to this many samples. */
#define S0_TABLE_N 256

/* The line fitted to x[0 .. count) by least squares, at sample position t. */
static double
line_at(const double *x, size_t count, double t)
{
    double centre = 0.5 * (double)(count - 1), mean = 0.0, sxy = 0.0, sxx = 0.0;
    for (size_t k = 0; k < count; k++)
        mean += x[k];
    mean /= (double)count;
    for (size_t k = 0; k < count; k++) {
        sxy += ((double)k - centre) * (x[k] - mean);
        sxx += ((double)k - centre) * ((double)k - centre);
    }
    return mean + (sxx > 0.0 ? sxy / sxx : 0.0) * (t - centre);
}

/*
 * How far a trial's start lies above its end where its period closes (half a sample
 * before sample 0 and after sample n - 1): lines through the first and the last
 * SEAM_SAMPLES, each carried on half a sample, so that a smooth periodic x gives 0 (both
 * carry the same error from its curvature) and noise at the ends is averaged out.
 */
#define SEAM_SAMPLES 6
static double
seam_jump(const double *x, size_t n)
{
    size_t count = n / 2 < SEAM_SAMPLES ? n / 2 : SEAM_SAMPLES;
    return line_at(x, count, -0.5) - line_at(x + n - count, count, (double)count - 0.5);
}

/* seam_jump of s0 itself, for n samples. */
static double
s0_seam_jump(size_t n)
{
    size_t count = n / 2 < SEAM_SAMPLES ? n / 2 : SEAM_SAMPLES;
    double first[SEAM_SAMPLES], last[SEAM_SAMPLES];
    for (size_t k = 0; k < count; k++) {
        first[k] = cos(PRIM_PI * (double)k / (double)n);
        last[k] = cos(PRIM_PI * (double)(n - count + k) / (double)n);
    }
    return line_at(first, count, -0.5) - line_at(last, count, (double)count - 0.5);
}

/*
 * prim__demix_remove_nonperiodic's s0 weight: the one that closes x - w0 s0 into a period
 * (their seam_jump is 0; s0_jump is s0_seam_jump(n)); exact when x is m + w0 s0. A
 * least-squares weight would leave the seam in the residual, and the periodic sources would
 * learn it as a jump (a sawtooth), which every action then shows, shifted by its delays, as a
 * pose that jumps in a frame.
 */
static double
closing_weight(const double *x, size_t n, double s0_jump)
{
    return seam_jump(x, n) / s0_jump;
}

void
prim__demix_remove_nonperiodic(const struct prim__demix_data *data, double *means, double *w0,
                               double *residual)
{
    assert(data && data->x && means && w0);
    size_t n = data->n_samples, rows = data->n_trials * data->n_signals;
    assert(n >= 2);
    /* s0 at every sample, once for all rows where the stack holds it. */
    double s0[S0_TABLE_N];
    bool table = n <= S0_TABLE_N;
    double mean_s0 = 0.0;
    for (size_t k = 0; k < n; k++) {
        double v = cos(PRIM_PI * (double)k / (double)n);
        if (table)
            s0[k] = v;
        mean_s0 += v;
    }
    mean_s0 /= (double)n;
    double s0_jump = s0_seam_jump(n);
    for (size_t row = 0; row < rows; row++) {
        const double *x = data->x + row * n;
        double mx = 0.0;
        for (size_t k = 0; k < n; k++)
            mx += x[k];
        mx /= (double)n;
        double b = closing_weight(x, n, s0_jump);
        double m = mx - b * mean_s0;
        means[row] = m;
        w0[row] = b;
        if (residual)
            for (size_t k = 0; k < n; k++)
                residual[row * n + k] =
                    x[k] - m - b * (table ? s0[k] : cos(PRIM_PI * (double)k / (double)n));
    }
}
