/* SPDX-License-Identifier: MIT */
/*
 * spectral.h - spectral coordinates of periodic signals of n samples, where demixing does all
 * of its work: the orthonormal real DFT of a row and its inverse, a delay as a rotation of
 * them, and the functions of a delay the delays step minimizes as trigonometric polynomials
 * in it, on the n integer lags (by FFT when n is a power of two) and, with two derivatives,
 * anywhere. Pure functions of their arguments and of struct prim__spectral's tables; its FFT
 * buffer makes a struct prim__spectral one thread's at a time.
 */
#ifndef PRIM_SPECTRAL_H
#define PRIM_SPECTRAL_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

struct prim__spectral {
    size_t n;    /* samples */
    size_t nh;   /* complex harmonics 1 .. nh, nh = (n - 1) / 2 */
    bool even;   /* n even: z[n - 1] is the Nyquist harmonic n / 2 */
    double *cs;  /* 2 n: cos and sin of 2 pi m / n at [2 m], [2 m + 1] */
    size_t *rev; /* n: bit reversal when n is a power of two (FFT), else NULL (direct DFT) */
    double *buf; /* 2 n: one complex sequence for the FFT, real parts then imaginary parts;
                  * NULL with rev NULL */
    double *tw;  /* 2 n: the FFT's twiddles exp(-i pi k / h), k < h, of its stage of half
                  * length h at [h - 1 + k], real parts then (at + n) imaginary; NULL with rev
                  * NULL */
};

/*
 * d for n samples by the direct DFT, its table cs (2 n doubles, the caller's) filled; no FFT
 * (rev, buf and tw NULL) until prim__spectral_init_fft. Allocates nothing.
 */
void prim__spectral_init(struct prim__spectral *d, size_t n, double *cs);

/*
 * The FFT in place of the direct DFT where n is a power of two (else nothing): the bit
 * reversal and the buffer (d's, freed by prim__spectral_fini) and the twiddles into tw (2 n
 * doubles, the caller's). Returns 0 or PRIM_ENOMEM.
 */
int prim__spectral_init_fft(struct prim__spectral *d, double *tw);

/* Frees what prim__spectral_init_fft allocated; d may be all zero. */
void prim__spectral_fini(struct prim__spectral *d);

/* Spectral coordinates z of the n samples x (x and z must not overlap). */
void prim__spectral_forward(const struct prim__spectral *d, const double *x, double *z);

/* The n samples x of spectral coordinates z (x and z must not overlap). */
void prim__spectral_inverse(const struct prim__spectral *d, const double *z, double *x);

/* What R(tau) needs of the trigonometric functions: exp(-i theta tau), theta = 2 pi / n, as
 * (c1, s1), and cos(pi tau) for the Nyquist coordinate (0 for odd n). */
struct prim__spectral_rot {
    double c1, s1, cn;
};

void prim__spectral_rot_of(const struct prim__spectral *d, double tau,
                           struct prim__spectral_rot *r);

/* out = R(tau) z from prim__spectral_rot_of(tau). out may be z. */
void prim__spectral_rotate_by(const struct prim__spectral *d, const double *z,
                              const struct prim__spectral_rot *r, double *out);

/*
 * Four rotations at once, out[u] = R(tau_u) z[u] from r[u] = prim__spectral_rot_of(tau_u):
 * lane u of the vectors does prim__spectral_rotate_by's arithmetic in its order (so its bits),
 * the four recurrences' chains of multiplications side by side. out[u] may not be any z.
 */
void prim__spectral_rotate4_by(const struct prim__spectral *d, const double *const z[4],
                               const struct prim__spectral_rot r[4], double *const out[4]);

/* out = R(tau) z: the spectral coordinates of the signal delayed by tau samples. out may be z. */
void prim__spectral_rotate(const struct prim__spectral *d, const double *z, double tau,
                           double *out);

/*
 * The cross-spectrum of v with s: c_h = conj(v_h) s_h for h = 0 .. n / 2 (real at 0 and at
 * the Nyquist harmonic), so that <v, R(tau) s> = Re sum_h c_h exp(-2 pi i h tau / n).
 */
void prim__spectral_cross(const struct prim__spectral *d, const double *v, const double *s,
                          double *cr, double *ci);

/*
 * g[m] = Re sum_{d < count} c_d exp(-2 pi i d m / n) at the n integer lags m, count <= n + 1
 * (frequency n equals frequency 0 there).
 */
void prim__spectral_lag_grid(const struct prim__spectral *d, const double *cr, const double *ci,
                             size_t count, double *g);

/*
 * g(tau) = Re sum_{d < count} c_d exp(-2 pi i d tau / n) and its first two derivatives, with
 * exp(2 pi i d tau / n) = c + i s by recurrence from (c1, s1) = (cos, sin)(2 pi tau / n). When
 * tc is not NULL the recurrence's c and s go to tc[h] and ts[h] as well, for the polynomials
 * evaluated at the same tau after it (prim__spectral_trig_sum4): the chain of multiplications
 * then runs beside the sums instead of before them.
 */
void prim__spectral_trig_eval(const struct prim__spectral *d, const double *cr, const double *ci,
                              size_t count, double c1, double s1, double *tc, double *ts,
                              double g[3]);

/*
 * Four polynomials' coefficients interleaved as prim__spectral_trig_sum4 reads them: at
 * il[8 h + u] the real part of polynomial u's coefficient h, at il[8 h + 4 + u] its imaginary
 * part, h < count.
 */
void prim__spectral_pack4(const double *const cr[4], const double *const ci[4], size_t count,
                          double *il);

/*
 * Four polynomials at once (prim__spectral_pack4's il), polynomial u in lane u of a vector,
 * its g in g[u], from the table of c and s that prim__spectral_trig_eval or
 * prim__spectral_trig_sum4_table wrote. Each lane does prim__spectral_trig_eval's arithmetic
 * in its order (no contraction, no reordering), so the results are its bits, at close to the
 * cost of one polynomial.
 */
void prim__spectral_trig_sum4(const struct prim__spectral *d, const double *il, size_t count,
                              const double *tc, const double *ts, double *const g[4]);

/* prim__spectral_trig_sum4 that writes the table as it goes, as prim__spectral_trig_eval does. */
void prim__spectral_trig_sum4_table(const struct prim__spectral *d, const double *il, size_t count,
                                    double c1, double s1, double *tc, double *ts,
                                    double *const g[4]);

/*
 * kappa(tau) = u^T C u with u = R(tau) s, C symmetric n x n in spectral coordinates, as
 * Re sum_{d <= n} k_d exp(-2 pi i d tau / n). A 2 x 2 block B between harmonics h and h' is
 * p^T B q = Re(a conj(z_p) z_q + b z_p z_q) with a = (B11 + B22 + i (B21 - B12)) / 2 and
 * b = (B11 - B22 - i (B12 + B21)) / 2, so it contributes at frequencies h' - h and h + h';
 * the Nyquist coordinate, s_N cos(pi tau), shifts frequencies by n / 2.
 */
void prim__spectral_quad(const struct prim__spectral *d, const double *C, const double *s,
                         double *kr, double *ki);

/* A delay of n-periodic signals, tau, wrapped into [0, n). */
static inline double
prim__spectral_wrap_delay(double tau, size_t n)
{
    double nn = (double)n;
    tau = fmod(tau, nn);
    if (tau < 0.0)
        tau += nn;
    if (tau >= nn)
        tau -= nn;
    return tau;
}

#endif /* PRIM_SPECTRAL_H */
