/* SPDX-License-Identifier: MIT */
/*
 * reconstruct.c - demixing's model in the samples (demix.h): a periodic signal delayed by a
 * delay in samples, not necessarily whole (band-limited: a rotation of the samples for a
 * whole delay, else through the spectrum up to STACK_N samples and by the interpolation
 * kernel beyond), Xhat from sources, delays and weights, and its quality Q. Allocates
 * nothing; any thread.
 */
#include <math.h>
#include <string.h>

#include "demix.h"
#include "linalg.h"
#include "private.h"
#include "spectral.h"

/* prim__demix_shift and prim__demix_reconstruct allocate nothing: up to this many samples
 * their scratch is on the stack (about 14 KiB), beyond it they use the interpolation kernel. */
#define STACK_N 256

/*
 * out += w s(k - tau) by the band-limited interpolation kernel, O(n^2), for n beyond
 * STACK_N: K(t) = sin(pi t) / (n tan(pi t / n)) for even n (half the Nyquist harmonic each
 * side), sin(pi t) / (n sin(pi t / n)) for odd n; t = k - m - tau, tau not an integer.
 */
static void
shift_kernel_add(const double *s, size_t n, double tau, double w, double *out)
{
    double nn = (double)n, sp = sin(PRIM_PI * tau);
    bool even = n % 2 == 0;
    for (size_t k = 0; k < n; k++) {
        double sum = 0.0;
        for (size_t m = 0; m < n; m++) {
            long d = (long)k - (long)m;
            /* sin(pi (d - tau)) = -(-1)^d sin(pi tau) */
            double num = (d & 1) ? sp : -sp;
            double a = PRIM_PI * ((double)d - tau) / nn;
            sum += s[m] * num / (nn * (even ? tan(a) : sin(a)));
        }
        out[k] += w * sum;
    }
}

/* out = s delayed by tau, n <= STACK_N, through the spectrum (direct DFT, stack scratch): d's
 * for n samples (prim__spectral_init), or with d NULL one made here. */
static void
shift_spectral(const struct prim__spectral *d, const double *s, size_t n, double tau, double *out)
{
    double cs[2 * STACK_N], z[STACK_N];
    struct prim__spectral own;
    if (!d) {
        prim__spectral_init(&own, n, cs);
        d = &own;
    }
    prim__spectral_forward(d, s, z);
    prim__spectral_rotate(d, z, tau, z);
    prim__spectral_inverse(d, z, out);
}

/* out (+)= w s delayed by the integer t: a rotation. */
static void
rotate_samples(const double *s, size_t n, long t, double w, bool add, double *out)
{
    long nl = (long)n;
    t %= nl;
    for (long k = 0; k < nl; k++) {
        long src = (k - t) % nl;
        if (src < 0)
            src += nl;
        double v = w * s[src];
        out[k] = add ? out[k] + v : v;
    }
}

/* An integer delay as a long (0 for a non-finite one, which leaves nothing to shift by), or
 * false when tau is not an integer. */
static bool
integer_delay(double tau, size_t n, long *t)
{
    if (!isfinite(tau)) {
        *t = 0;
        return true;
    }
    double r = nearbyint(tau);
    if (r != tau)
        return false;
    *t = (long)fmod(r, (double)n);
    return true;
}

/* out = s delayed by tau; d as for shift_spectral. */
static void
shift(const struct prim__spectral *d, const double *s, size_t n, double tau, double *out)
{
    long t;
    if (integer_delay(tau, n, &t)) {
        /* Exactly a rotation: the Nyquist harmonic's cos(pi tau) is +-1. */
        rotate_samples(s, n, t, 1.0, false, out);
        return;
    }
    if (n <= STACK_N) {
        shift_spectral(d, s, n, tau, out);
        return;
    }
    memset(out, 0, n * sizeof(*out));
    shift_kernel_add(s, n, tau, 1.0, out);
}

void
prim__demix_shift(const double *s, size_t n, double tau, double *out)
{
    assert(s && out && n >= 1);
    shift(NULL, s, n, tau, out);
}

/* out += w s delayed by tau; d as for shift_spectral. */
static void
shift_add(const struct prim__spectral *d, const double *s, size_t n, double tau, double w,
          double *out)
{
    long t;
    if (integer_delay(tau, n, &t)) {
        rotate_samples(s, n, t, w, true, out);
    } else if (n <= STACK_N) {
        double tmp[STACK_N];
        shift_spectral(d, s, n, tau, tmp);
        prim__linalg_axpy(w, tmp, out, n);
    } else {
        shift_kernel_add(s, n, tau, w, out);
    }
}

void
prim__demix_reconstruct(size_t n_trials, size_t n_signals, size_t n_samples, size_t n_sources,
                        const double *sources, const double *delays, bool shared_delays,
                        const double *weights, double *xhat)
{
    size_t R = n_trials, I = n_signals, n = n_samples, J = n_sources;
    assert(sources && delays && weights && xhat && n >= 1);
    memset(xhat, 0, R * I * n * sizeof(*xhat));
    /* The DFT's table once for every shift through the spectrum. */
    double tmp[STACK_N], cs[2 * STACK_N];
    struct prim__spectral d, *dp = NULL;
    if (n <= STACK_N) {
        prim__spectral_init(&d, n, cs);
        dp = &d;
    }
    for (size_t i = 0; i < I; i++) {
        for (size_t j = 0; j < J; j++) {
            const double *s = sources + j * n;
            if (shared_delays && n <= STACK_N) {
                /* One shift serves every trial. */
                shift(dp, s, n, delays[i * J + j], tmp);
                for (size_t r = 0; r < R; r++)
                    prim__linalg_axpy(weights[(r * I + i) * J + j], tmp, xhat + (r * I + i) * n, n);
                continue;
            }
            for (size_t r = 0; r < R; r++) {
                size_t row = r * I + i;
                double tau = shared_delays ? delays[i * J + j] : delays[row * J + j];
                shift_add(dp, s, n, tau, weights[row * J + j], xhat + row * n);
            }
        }
    }
}

double
prim__quality(const double *x, const double *xhat, size_t n)
{
    double e = 0.0, xx = 0.0;
    for (size_t k = 0; k < n; k++) {
        double d = x[k] - xhat[k];
        e += d * d;
        xx += x[k] * x[k];
    }
    if (xx == 0.0)
        return e == 0.0 ? 1.0 : -HUGE_VAL;
    return 1.0 - e / xx;
}
