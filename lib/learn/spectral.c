/* SPDX-License-Identifier: MIT */
/*
 * spectral.c - spectral coordinates (spectral.h). A row of n samples x_k becomes z[0] = X_0 /
 * sqrt(n), (z[2h - 1], z[2h]) = sqrt(2 / n) (Re X_h, Im X_h) for h = 1 .. (n - 1) / 2 and, for
 * even n, z[n - 1] = X_{n/2} / sqrt(n), X_h = sum_k x_k exp(-2 pi i h k / n). Dot products are
 * those of the samples, and a delay by tau is the rotation R(tau): harmonic h times
 * exp(-2 pi i h tau / n), the real Nyquist coefficient times cos(pi tau) (the band-limited
 * delay of a real signal, not invertible off the integers). The vector kernels (lanes.h) do
 * the scalar code's arithmetic lane by lane, so that both give the same bits.
 */
#include <math.h>
#include <string.h>

#include "lanes.h"
#include "private.h"
#include "spectral.h"

static void
dft_table(struct prim__spectral *d)
{
    for (size_t m = 0; m < d->n; m++) {
        double a = PRIM_TAU * (double)m / (double)d->n;
        d->cs[2 * m] = cos(a);
        d->cs[2 * m + 1] = sin(a);
    }
}

/* The twiddles of fft, from the cos and sin table (the same numbers, only gathered). */
static void
fft_table(struct prim__spectral *d)
{
    size_t n = d->n;
    for (size_t half = 1; half < n; half <<= 1) {
        size_t step = n / (2 * half);
        for (size_t k = 0; k < half; k++) {
            d->tw[half - 1 + k] = d->cs[2 * k * step];
            d->tw[n + half - 1 + k] = -d->cs[2 * k * step + 1];
        }
    }
}

/*
 * In place, re[m] + i im[m] <- sum_k a_k exp(-2 pi i m k / n), n a power of two, with a_k
 * given at position rev[k] (bit-reversed order): radix 2, decimation in time. The real and
 * imaginary parts lie apart so that neighbouring butterflies share a vector; each does
 * t = q w, q = p - t, p = p + t in that order, lane by lane, so the bits are those of one
 * butterfly at a time.
 */
PRIM__KERNEL static void
fft(const struct prim__spectral *d, double *re, double *im)
{
    size_t n = d->n;
    for (size_t half = 1; half < n; half <<= 1) {
        const double *twr = d->tw + half - 1, *twi = twr + n;
        for (size_t s = 0; s < n; s += 2 * half) {
            double *pr = re + s, *pi = im + s, *qr = pr + half, *qi = pi + half;
            size_t k = 0;
            for (; k + 4 <= half; k += 4) {
                prim__v4d wr = PRIM__LOAD4(twr + k), wi = PRIM__LOAD4(twi + k);
                prim__v4d ar = PRIM__LOAD4(pr + k), ai = PRIM__LOAD4(pi + k),
                          br = PRIM__LOAD4(qr + k), bi = PRIM__LOAD4(qi + k);
                prim__v4d tr = br * wr - bi * wi, ti = br * wi + bi * wr;
                PRIM__STORE4(qr + k, ar - tr);
                PRIM__STORE4(qi + k, ai - ti);
                PRIM__STORE4(pr + k, ar + tr);
                PRIM__STORE4(pi + k, ai + ti);
            }
            for (; k + 2 <= half; k += 2) {
                prim__v2d wr = prim__load2(twr + k), wi = prim__load2(twi + k);
                prim__v2d ar = prim__load2(pr + k), ai = prim__load2(pi + k),
                          br = prim__load2(qr + k), bi = prim__load2(qi + k);
                prim__v2d tr = br * wr - bi * wi, ti = br * wi + bi * wr;
                prim__store2(qr + k, ar - tr);
                prim__store2(qi + k, ai - ti);
                prim__store2(pr + k, ar + tr);
                prim__store2(pi + k, ai + ti);
            }
            for (; k < half; k++) {
                double wr = twr[k], wi = twi[k];
                double tr = qr[k] * wr - qi[k] * wi, ti = qr[k] * wi + qi[k] * wr;
                qr[k] = pr[k] - tr;
                qi[k] = pi[k] - ti;
                pr[k] += tr;
                pi[k] += ti;
            }
        }
    }
}

static bool
is_pow2(size_t n)
{
    return n >= 2 && (n & (n - 1)) == 0;
}

void
prim__spectral_init(struct prim__spectral *d, size_t n, double *cs)
{
    *d = (struct prim__spectral){.n = n, .nh = (n - 1) / 2, .even = n % 2 == 0, .cs = cs};
    dft_table(d);
}

int
prim__spectral_init_fft(struct prim__spectral *d, double *tw)
{
    size_t n = d->n;
    if (!is_pow2(n))
        return 0;
    d->rev = prim__calloc(n, sizeof(*d->rev));
    d->buf = prim__calloc2(2, n, sizeof(*d->buf));
    if (!d->rev || !d->buf)
        return PRIM_ENOMEM;
    size_t bits = 0;
    while (((size_t)1 << bits) < n)
        bits++;
    for (size_t k = 0; k < n; k++) {
        size_t r = 0;
        for (size_t b = 0; b < bits; b++)
            if (k & ((size_t)1 << b))
                r |= (size_t)1 << (bits - 1 - b);
        d->rev[k] = r;
    }
    d->tw = tw;
    fft_table(d);
    return 0;
}

void
prim__spectral_fini(struct prim__spectral *d)
{
    free(d->rev);
    free(d->buf);
    d->rev = NULL;
    d->buf = NULL;
}

void
prim__spectral_forward(const struct prim__spectral *d, const double *x, double *z)
{
    size_t n = d->n, top = n / 2;
    double a = 1.0 / sqrt((double)n), b = sqrt(2.0 / (double)n);
    if (d->rev) {
        double *re = d->buf, *im = re + n;
        for (size_t k = 0; k < n; k++) {
            re[d->rev[k]] = x[k];
            im[d->rev[k]] = 0.0;
        }
        fft(d, re, im);
        z[0] = a * re[0];
        for (size_t h = 1; h <= d->nh; h++) {
            z[2 * h - 1] = b * re[h];
            z[2 * h] = b * im[h];
        }
        if (d->even)
            z[n - 1] = a * re[top];
        return;
    }
    double s0 = 0.0;
    for (size_t k = 0; k < n; k++)
        s0 += x[k];
    z[0] = a * s0;
    for (size_t h = 1; h <= top; h++) {
        double re = 0.0, im = 0.0;
        size_t idx = 0;
        for (size_t k = 0; k < n; k++) {
            re += x[k] * d->cs[2 * idx];
            im -= x[k] * d->cs[2 * idx + 1];
            idx += h;
            if (idx >= n)
                idx -= n;
        }
        if (h <= d->nh) {
            z[2 * h - 1] = b * re;
            z[2 * h] = b * im;
        } else {
            z[n - 1] = a * re;
        }
    }
}

void
prim__spectral_inverse(const struct prim__spectral *d, const double *z, double *x)
{
    size_t n = d->n;
    double a = 1.0 / sqrt((double)n), b = sqrt(2.0 / (double)n);
    for (size_t k = 0; k < n; k++) {
        double sum = 0.0;
        size_t idx = 0;
        for (size_t h = 1; h <= d->nh; h++) {
            idx += k;
            if (idx >= n)
                idx -= n;
            sum += z[2 * h - 1] * d->cs[2 * idx] - z[2 * h] * d->cs[2 * idx + 1];
        }
        double v = a * z[0] + b * sum;
        if (d->even)
            v += a * z[n - 1] * ((k & 1) ? -1.0 : 1.0);
        x[k] = v;
    }
}

void
prim__spectral_rot_of(const struct prim__spectral *d, double tau, struct prim__spectral_rot *r)
{
    double th = PRIM_TAU * tau / (double)d->n;
    r->c1 = cos(th);
    r->s1 = -sin(th);
    r->cn = d->even ? cos(PRIM_PI * tau) : 0.0;
}

void
prim__spectral_rotate_by(const struct prim__spectral *d, const double *z,
                         const struct prim__spectral_rot *r, double *out)
{
    size_t n = d->n;
    double c1 = r->c1, s1 = r->s1;
    double c = c1, s = s1;
    out[0] = z[0];
    for (size_t h = 1; h <= d->nh; h++) {
        double re = z[2 * h - 1], im = z[2 * h];
        out[2 * h - 1] = re * c - im * s;
        out[2 * h] = re * s + im * c;
        double cn = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = cn;
    }
    if (d->even)
        out[n - 1] = z[n - 1] * r->cn;
}

PRIM__KERNEL static void
prim__spectral_rotate4_by_kernel(const struct prim__spectral *d, const double *const z[4],
                                 const struct prim__spectral_rot r[4], double *const out[4])
{
    size_t n = d->n;
    prim__v4d c1 = {r[0].c1, r[1].c1, r[2].c1, r[3].c1}, s1 = {r[0].s1, r[1].s1, r[2].s1, r[3].s1};
    prim__v4d c = c1, s = s1;
    for (size_t u = 0; u < 4; u++)
        out[u][0] = z[u][0];
    for (size_t h = 1; h <= d->nh; h++) {
        prim__v4d re = {z[0][2 * h - 1], z[1][2 * h - 1], z[2][2 * h - 1], z[3][2 * h - 1]};
        prim__v4d im = {z[0][2 * h], z[1][2 * h], z[2][2 * h], z[3][2 * h]};
        prim__v4d a = re * c - im * s, b = re * s + im * c;
        for (size_t u = 0; u < 4; u++) {
            out[u][2 * h - 1] = a[u];
            out[u][2 * h] = b[u];
        }
        prim__v4d cn = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = cn;
    }
    if (d->even)
        for (size_t u = 0; u < 4; u++)
            out[u][n - 1] = z[u][n - 1] * r[u].cn;
}

/* The kernel for the other files: they would not find its versions (see lanes.h). */
void
prim__spectral_rotate4_by(const struct prim__spectral *d, const double *const z[4],
                          const struct prim__spectral_rot r[4], double *const out[4])
{
    prim__spectral_rotate4_by_kernel(d, z, r, out);
}

void
prim__spectral_rotate(const struct prim__spectral *d, const double *z, double tau, double *out)
{
    struct prim__spectral_rot r;
    prim__spectral_rot_of(d, tau, &r);
    prim__spectral_rotate_by(d, z, &r, out);
}

void
prim__spectral_cross(const struct prim__spectral *d, const double *v, const double *s, double *cr,
                     double *ci)
{
    size_t n = d->n;
    cr[0] = v[0] * s[0];
    ci[0] = 0.0;
    for (size_t h = 1; h <= d->nh; h++) {
        double va = v[2 * h - 1], vb = v[2 * h], sa = s[2 * h - 1], sb = s[2 * h];
        cr[h] = va * sa + vb * sb;
        ci[h] = va * sb - vb * sa;
    }
    if (d->even) {
        cr[n / 2] = v[n - 1] * s[n - 1];
        ci[n / 2] = 0.0;
    }
}

void
prim__spectral_lag_grid(const struct prim__spectral *d, const double *cr, const double *ci,
                        size_t count, double *g)
{
    size_t n = d->n;
    double extra = count > n ? cr[n] : 0.0;
    if (count > n)
        count = n;
    if (d->rev) {
        double *re = d->buf, *im = re + n;
        for (size_t h = 0; h < n; h++) {
            re[d->rev[h]] = h < count ? cr[h] : 0.0;
            im[d->rev[h]] = h < count ? ci[h] : 0.0;
        }
        re[0] += extra; /* rev[0] = 0 */
        fft(d, re, im);
        memcpy(g, re, n * sizeof(*g));
        return;
    }
    for (size_t m = 0; m < n; m++) {
        double sum = cr[0] + extra;
        size_t idx = 0;
        for (size_t h = 1; h < count; h++) {
            idx += m;
            if (idx >= n)
                idx -= n;
            sum += cr[h] * d->cs[2 * idx] + ci[h] * d->cs[2 * idx + 1];
        }
        g[m] = sum;
    }
}

void
prim__spectral_trig_eval(const struct prim__spectral *d, const double *cr, const double *ci,
                         size_t count, double c1, double s1, double *tc, double *ts, double g[3])
{
    double th = PRIM_TAU / (double)d->n;
    double c = 1.0, s = 0.0;
    double g0 = 0.0, g1 = 0.0, g2 = 0.0;
    for (size_t h = 0; h < count; h++) {
        if (tc) {
            tc[h] = c;
            ts[h] = s;
        }
        double re = cr[h] * c + ci[h] * s;
        double im = ci[h] * c - cr[h] * s;
        double w = (double)h;
        g0 += re;
        g1 += w * im;
        g2 += w * w * re;
        double cn = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = cn;
    }
    g[0] = g0;
    g[1] = th * g1;
    g[2] = -th * th * g2;
}

void
prim__spectral_pack4(const double *const cr[4], const double *const ci[4], size_t count, double *il)
{
    for (size_t h = 0; h < count; h++)
        for (size_t u = 0; u < 4; u++) {
            il[8 * h + u] = cr[u][h];
            il[8 * h + 4 + u] = ci[u][h];
        }
}

PRIM__KERNEL static void
prim__spectral_trig_sum4_kernel(const struct prim__spectral *d, const double *il, size_t count,
                                const double *tc, const double *ts, double *const g[4])
{
    double th = PRIM_TAU / (double)d->n;
    prim__v4d g0 = {0.0, 0.0, 0.0, 0.0}, g1 = g0, g2 = g0, w = g0, one = {1.0, 1.0, 1.0, 1.0};
    for (size_t h = 0; h < count; h++) {
        prim__v4d cv = {tc[h], tc[h], tc[h], tc[h]}, sv = {ts[h], ts[h], ts[h], ts[h]};
        prim__v4d r = PRIM__LOAD4(il + 8 * h), i = PRIM__LOAD4(il + 8 * h + 4);
        prim__v4d re = r * cv + i * sv;
        prim__v4d im = i * cv - r * sv;
        g0 += re;
        g1 += w * im;
        g2 += w * w * re;
        w += one; /* (double)h: exact for any count a table can have */
    }
    for (int u = 0; u < 4; u++) {
        g[u][0] = g0[u];
        g[u][1] = th * g1[u];
        g[u][2] = -th * th * g2[u];
    }
}

/* The kernel for the other files: they would not find its versions (see lanes.h). */
void
prim__spectral_trig_sum4(const struct prim__spectral *d, const double *il, size_t count,
                         const double *tc, const double *ts, double *const g[4])
{
    prim__spectral_trig_sum4_kernel(d, il, count, tc, ts, g);
}

PRIM__KERNEL static void
prim__spectral_trig_sum4_table_kernel(const struct prim__spectral *d, const double *il,
                                      size_t count, double c1, double s1, double *tc, double *ts,
                                      double *const g[4])
{
    double th = PRIM_TAU / (double)d->n;
    double c = 1.0, s = 0.0;
    prim__v4d g0 = {0.0, 0.0, 0.0, 0.0}, g1 = g0, g2 = g0, w = g0, one = {1.0, 1.0, 1.0, 1.0};
    for (size_t h = 0; h < count; h++) {
        tc[h] = c;
        ts[h] = s;
        prim__v4d cv = {c, c, c, c}, sv = {s, s, s, s};
        prim__v4d r = PRIM__LOAD4(il + 8 * h), i = PRIM__LOAD4(il + 8 * h + 4);
        prim__v4d re = r * cv + i * sv;
        prim__v4d im = i * cv - r * sv;
        g0 += re;
        g1 += w * im;
        g2 += w * w * re;
        w += one;
        double cn = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = cn;
    }
    for (int u = 0; u < 4; u++) {
        g[u][0] = g0[u];
        g[u][1] = th * g1[u];
        g[u][2] = -th * th * g2[u];
    }
}

/* The kernel for the other files: they would not find its versions (see lanes.h). */
void
prim__spectral_trig_sum4_table(const struct prim__spectral *d, const double *il, size_t count,
                               double c1, double s1, double *tc, double *ts, double *const g[4])
{
    prim__spectral_trig_sum4_table_kernel(d, il, count, c1, s1, tc, ts, g);
}

/* Adds c to frequency d of a trigonometric polynomial (a negative d as conj(c) at -d). */
static void
trig_add(double *kr, double *ki, long d, double cr, double ci)
{
    if (d < 0) {
        kr[-d] += cr;
        ki[-d] -= ci;
    } else {
        kr[d] += cr;
        ki[d] += ci;
    }
}

void
prim__spectral_quad(const struct prim__spectral *d, const double *C, const double *s, double *kr,
                    double *ki)
{
    size_t n = d->n, nh = d->nh;
    memset(kr, 0, (n + 1) * sizeof(*kr));
    memset(ki, 0, (n + 1) * sizeof(*ki));
    double s0 = s[0];
    kr[0] += C[0] * s0 * s0;
    for (size_t h = 1; h <= nh; h++) {
        double sa = s[2 * h - 1], sb = s[2 * h];
        double c1 = C[2 * h - 1], c2 = C[2 * h];
        trig_add(kr, ki, (long)h, 2.0 * s0 * (c1 * sa + c2 * sb), 2.0 * s0 * (c1 * sb - c2 * sa));
        const double *r1 = C + (2 * h - 1) * n, *r2 = C + 2 * h * n;
        for (size_t h2 = h; h2 <= nh; h2++) {
            double ta = s[2 * h2 - 1], tb = s[2 * h2];
            double b11 = r1[2 * h2 - 1], b12 = r1[2 * h2], b21 = r2[2 * h2 - 1], b22 = r2[2 * h2];
            double mult = h2 == h ? 0.5 : 1.0;
            double ar = mult * (b11 + b22), ai = mult * (b21 - b12);
            double br = mult * (b11 - b22), bi = -mult * (b12 + b21);
            double pr = sa * ta + sb * tb, pi = sa * tb - sb * ta;
            double qr = sa * ta - sb * tb, qi = sa * tb + sb * ta;
            trig_add(kr, ki, (long)(h2 - h), ar * pr - ai * pi, ar * pi + ai * pr);
            trig_add(kr, ki, (long)(h + h2), br * qr - bi * qi, br * qi + bi * qr);
        }
    }
    if (d->even) {
        size_t N = n - 1;
        long half = (long)(n / 2);
        double sn = s[N];
        kr[n / 2] += 2.0 * C[N] * s0 * sn;
        for (size_t h = 1; h <= nh; h++) {
            double sa = s[2 * h - 1], sb = s[2 * h];
            double c1 = C[(2 * h - 1) * n + N], c2 = C[2 * h * n + N];
            double wr = sn * (c1 * sa + c2 * sb), wi = sn * (c1 * sb - c2 * sa);
            trig_add(kr, ki, (long)h + half, wr, wi);
            trig_add(kr, ki, (long)h - half, wr, wi);
        }
        kr[0] += 0.5 * C[N * n + N] * sn * sn;
        kr[n] += 0.5 * C[N * n + N] * sn * sn;
    }
}
