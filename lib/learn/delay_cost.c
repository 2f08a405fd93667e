/* SPDX-License-Identifier: MIT */
/*
 * delay_cost.c - one delay as a 1-D problem (delay_cost.h). Every ingredient of F is a
 * trigonometric polynomial in tau (spectral.h): its values at a tau are the polynomials' sums
 * with their first two derivatives, several polynomials a vector (lanes.h) from one table of
 * exp(i h theta tau); on the integer lags they are the polynomials' lag grids.
 */
#include <math.h>

#include "delay_cost.h"
#include "lanes.h"
#include "private.h"
#include "spectral.h"

/* Newton steps for a delay below one sample. */
#define REFINE_STEPS 12

static void
delay_cost_parts(const struct prim__delay_cost *o, double tau, double num[3], double den[3])
{
    size_t nb = o->d->n / 2 + 1;
    double a = PRIM_TAU * tau / (double)o->d->n, c1 = cos(a), s1 = sin(a);
    den[0] = o->ss;
    den[1] = den[2] = 0.0;
    if (o->sn2 > 0.0) {
        double sp = sin(PRIM_PI * tau);
        den[0] -= o->sn2 * sp * sp;
        den[1] = -o->sn2 * PRIM_PI * sin(PRIM_TAU * tau);
        den[2] = -2.0 * PRIM_PI * PRIM_PI * o->sn2 * cos(PRIM_TAU * tau);
    }
    if (!o->shared) {
        double g[3];
        size_t m = o->m;
        double *al = o->work, *tc = al + 3 * m, *ts = tc + nb;
        if (m == 0) {
            prim__spectral_trig_eval(o->d, o->vr, o->vi, nb, c1, s1, NULL, NULL, g);
        } else {
            /* g and the alphas four at a time (o->il, packed by delay_search.c's static
             * pack), the first four writing the table; a last group's spare lanes go to a
             * scratch result. */
            double spare[4][3];
            for (size_t p0 = 0; p0 <= m; p0 += 4) {
                double *out[4];
                for (size_t u = 0; u < 4; u++) {
                    size_t p = p0 + u;
                    out[u] = p > m ? spare[u] : p == 0 ? g : al + 3 * (p - 1);
                }
                const double *il = o->il + 2 * p0 * nb;
                if (p0 == 0)
                    prim__spectral_trig_sum4_table(o->d, il, nb, c1, s1, tc, ts, out);
                else
                    prim__spectral_trig_sum4(o->d, il, nb, tc, ts, out);
            }
        }
        num[0] = g[0] * g[0];
        num[1] = 2.0 * g[0] * g[1];
        num[2] = 2.0 * (g[1] * g[1] + g[0] * g[2]);
        /* den = D - alpha^T H alpha */
        for (size_t q = 0; q < m; q++) {
            /* (H alpha)_q for derivative orders 0 and 1 (order 2 is not needed), a lane each. */
            prim__v2d ha = {0.0, 0.0};
            for (size_t r = 0; r < m; r++) {
                double h = o->H[q * m + r];
                ha += (prim__v2d){h, h} * prim__load2(al + 3 * r);
            }
            const double *aq = al + 3 * q;
            den[0] -= aq[0] * ha[0];
            den[1] -= 2.0 * aq[1] * ha[0];
            den[2] -= 2.0 * (aq[2] * ha[0] + aq[1] * ha[1]);
        }
        return;
    }
    size_t m = o->m;
    if (m == 0) {
        prim__spectral_trig_eval(o->d, o->kr, o->ki, o->d->n + 1, c1, s1, NULL, NULL, num);
        return;
    }
    /* One table of exp(i h theta tau) for every polynomial; al[3 q + k], ga[3 q + k]:
     * alpha_q, gamma_q and their derivatives. */
    double *al = o->work, *ga = al + 3 * m, *tc = ga + 3 * m, *ts = tc + o->d->n + 1;
    prim__spectral_trig_eval(o->d, o->kr, o->ki, o->d->n + 1, c1, s1, tc, ts, num);
    /* alpha_0, gamma_0, alpha_1, ... four at a time from the table (o->il, packed by
     * delay_search.c's static pack; spare lanes as above). */
    double spare[4][3];
    for (size_t p0 = 0; p0 < 2 * m; p0 += 4) {
        double *out[4];
        for (size_t u = 0; u < 4; u++) {
            size_t p = p0 + u, q = p / 2;
            out[u] = p >= 2 * m ? spare[u] : (p % 2 ? ga : al) + 3 * q;
        }
        prim__spectral_trig_sum4(o->d, o->il + 2 * p0 * nb, nb, tc, ts, out);
    }
    for (size_t q = 0; q < m; q++) {
        /* (H gamma)_q for derivative orders 0, 1, 2, (M alpha)_q and (H alpha)_q for orders 0
         * and 1 (order 2 is not needed); orders 0 and 1 a lane each. */
        prim__v2d hg01 = {0.0, 0.0}, ma = hg01, ha = hg01;
        double hg2 = 0.0;
        for (size_t r = 0; r < m; r++) {
            double h = o->H[q * m + r], mm = o->M[q * m + r];
            prim__v2d hv = {h, h}, ar = prim__load2(al + 3 * r);
            hg01 += hv * prim__load2(ga + 3 * r);
            hg2 += h * ga[3 * r + 2];
            ma += (prim__v2d){mm, mm} * ar;
            ha += hv * ar;
        }
        double hg[3] = {hg01[0], hg01[1], hg2};
        const double *aq = al + 3 * q;
        num[0] += -2.0 * aq[0] * hg[0] + aq[0] * ma[0];
        num[1] += -2.0 * (aq[1] * hg[0] + aq[0] * hg[1]) + 2.0 * aq[1] * ma[0];
        num[2] += -2.0 * (aq[2] * hg[0] + 2.0 * aq[1] * hg[1] + aq[0] * hg[2]) +
                  2.0 * (aq[2] * ma[0] + aq[1] * ma[1]);
        den[0] -= aq[0] * ha[0];
        den[1] -= 2.0 * aq[1] * ha[0];
        den[2] -= 2.0 * (aq[2] * ha[0] + aq[1] * ha[1]);
    }
}

void
prim__delay_cost_eval(const struct prim__delay_cost *o, double tau, double f[3])
{
    double u[3], dd[3];
    delay_cost_parts(o, tau, u, dd);
    if (!(dd[0] > 1e-12 * o->ss)) {
        f[0] = f[1] = f[2] = 0.0;
        return;
    }
    double q = u[1] * dd[0] - u[0] * dd[1];
    double d2 = dd[0] * dd[0];
    f[0] = -u[0] / dd[0];
    f[1] = -q / d2;
    f[2] = -((u[2] * dd[0] - u[0] * dd[2]) / d2 - 2.0 * dd[1] * q / (d2 * dd[0]));
}

static double
delay_cost_value(const struct prim__delay_cost *o, double tau)
{
    double f[3];
    prim__delay_cost_eval(o, tau, f);
    return f[0];
}

/* A stationary point of F in (lo, hi) from x, where F and its derivatives are f0: Newton
 * steps, bisection when they leave the bracket or the curvature is not positive. */
static double
refine(const struct prim__delay_cost *o, double x, const double f0[3], double lo, double hi)
{
    for (int it = 0; it < REFINE_STEPS; it++) {
        double f[3] = {f0[0], f0[1], f0[2]};
        if (it > 0)
            prim__delay_cost_eval(o, x, f);
        if (f[1] > 0.0)
            hi = x;
        else
            lo = x;
        double xn = 0.5 * (lo + hi);
        if (f[2] > 0.0) {
            double t = x - f[1] / f[2];
            if (t > lo && t < hi)
                xn = t;
        }
        double step = fabs(xn - x);
        x = xn;
        if (step < 1e-9 || hi - lo < 1e-9)
            break;
    }
    return x;
}

double
prim__delay_cost_best(const struct prim__delay_cost *o, double tau_cur, const double f_cur[3],
                      const double *grid, bool polish, double *f_best)
{
    size_t n = o->d->n;
    double best = tau_cur, fb = f_cur[0], x0 = tau_cur;
    double f0[3] = {f_cur[0], f_cur[1], f_cur[2]};
    if (grid) {
        /* The first lowest lag; its value kept at hand, not loaded again at every lag. */
        size_t mb = 0;
        double low = grid[0];
        for (size_t m = 1; m < n; m++)
            if (grid[m] < low) {
                low = grid[m];
                mb = m;
            }
        double m = (double)mb, half = 0.5 * (double)n;
        if (fabs(prim__spectral_wrap_delay(m - tau_cur + half, n) - half) > 1.0) {
            x0 = m;
            prim__delay_cost_eval(o, m, f0);
            if (f0[0] < fb) {
                best = m;
                fb = f0[0];
            }
        }
    }
    if (!polish) {
        *f_best = fb;
        return best;
    }
    double x = refine(o, x0, f0, x0 - 1.0, x0 + 1.0);
    double fx = delay_cost_value(o, x);
    if (fx < fb) {
        best = x;
        fb = fx;
    }
    *f_best = fb;
    return best;
}

PRIM__KERNEL static void
prim__delay_cost_grid_shared_kernel(size_t n, size_t m, double ss, const double *kg,
                                    const double *H, const double *M, const double *const *ag,
                                    const double *const *gg, double *F)
{
    size_t lag = 0;
    for (; lag + 4 <= n; lag += 4) {
        prim__v4d num = PRIM__LOAD4(kg + lag), den = {ss, ss, ss, ss}, two = {2.0, 2.0, 2.0, 2.0};
        for (size_t q = 0; q < m; q++) {
            prim__v4d hg = {0.0, 0.0, 0.0, 0.0}, ma = hg, ha = hg;
            for (size_t r = 0; r < m; r++) {
                double h = H[q * m + r], mm = M[q * m + r];
                prim__v4d hv = {h, h, h, h}, mv = {mm, mm, mm, mm}, ar = PRIM__LOAD4(ag[r] + lag);
                hg += hv * PRIM__LOAD4(gg[r] + lag);
                ma += mv * ar;
                ha += hv * ar;
            }
            prim__v4d a = PRIM__LOAD4(ag[q] + lag);
            num += a * (ma - two * hg);
            den -= a * ha;
        }
        for (size_t u = 0; u < 4; u++)
            F[lag + u] = den[u] > 1e-12 * ss ? -num[u] / den[u] : 0.0;
    }
    for (; lag < n; lag++) {
        double num = kg[lag], den = ss;
        for (size_t q = 0; q < m; q++) {
            double hg = 0.0, ma = 0.0, ha = 0.0;
            for (size_t r = 0; r < m; r++) {
                hg += H[q * m + r] * gg[r][lag];
                ma += M[q * m + r] * ag[r][lag];
                ha += H[q * m + r] * ag[r][lag];
            }
            double a = ag[q][lag];
            num += a * (ma - 2.0 * hg);
            den -= a * ha;
        }
        F[lag] = den > 1e-12 * ss ? -num / den : 0.0;
    }
}

/* The kernel for the other files: they would not find its versions (see lanes.h). */
void
prim__delay_cost_grid_shared(size_t n, size_t m, double ss, const double *kg, const double *H,
                             const double *M, const double *const *ag, const double *const *gg,
                             double *F)
{
    prim__delay_cost_grid_shared_kernel(n, m, ss, kg, H, M, ag, gg, F);
}

PRIM__KERNEL static void
prim__delay_cost_grid_free_kernel(size_t n, size_t m, double ss, const double *g, const double *H,
                                  const double *const *ag, double *F)
{
    size_t lag = 0;
    for (; lag + 8 <= n; lag += 8) {
        prim__v4d d0 = {ss, ss, ss, ss}, d1 = d0;
        for (size_t q = 0; q < m; q++) {
            prim__v4d h0 = {0.0, 0.0, 0.0, 0.0}, h1 = h0;
            for (size_t t = 0; t < m; t++) {
                double h = H[q * m + t];
                prim__v4d hv = {h, h, h, h};
                h0 += hv * PRIM__LOAD4(ag[t] + lag);
                h1 += hv * PRIM__LOAD4(ag[t] + lag + 4);
            }
            d0 -= PRIM__LOAD4(ag[q] + lag) * h0;
            d1 -= PRIM__LOAD4(ag[q] + lag + 4) * h1;
        }
        for (size_t u = 0; u < 4; u++) {
            size_t l = lag + u;
            F[l] = d0[u] > 1e-12 * ss ? -g[l] * g[l] / d0[u] : 0.0;
            F[l + 4] = d1[u] > 1e-12 * ss ? -g[l + 4] * g[l + 4] / d1[u] : 0.0;
        }
    }
    for (; lag < n; lag++) {
        double den = ss;
        for (size_t q = 0; q < m; q++) {
            double ha = 0.0;
            for (size_t t = 0; t < m; t++)
                ha += H[q * m + t] * ag[t][lag];
            den -= ag[q][lag] * ha;
        }
        F[lag] = den > 1e-12 * ss ? -g[lag] * g[lag] / den : 0.0;
    }
}

/* The kernel for the other files: they would not find its versions (see lanes.h). */
void
prim__delay_cost_grid_free(size_t n, size_t m, double ss, const double *g, const double *H,
                           const double *const *ag, double *F)
{
    prim__delay_cost_grid_free_kernel(n, m, ss, g, H, ag, F);
}
