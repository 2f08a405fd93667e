/* SPDX-License-Identifier: MIT */
/*
 * delay_search.c - the delays step of either fit for one unit (delay_search.h), one delay at
 * a time with the weights that delay touches re-fitted exactly: for shared delays all weights
 * of signal i (the cost then depends on the data only through the Gram C_i = sum_r x_ri
 * x_ri^T, so a step costs J n^2 a signal whatever the number of trials), for free delays all
 * weights of the row. The gain of delay tau for source j is |C^1/2 (I - P_o) u|^2 /
 * |(I - P_o) u|^2, u = R(tau) s_j, P_o the projector on the other delayed sources: a ratio of
 * trigonometric polynomials (cross-spectra and the quadratic form u^T C u), evaluated exactly
 * on the n integer lags by FFT (n a power of two, else a direct DFT) and refined below one
 * sample by safeguarded Newton steps (delay_cost.h); the best candidate is taken only if it
 * gains. With global set the unit's delays are first re-assigned greedily from scratch (the
 * source and delay that explain most, then the one adding most, ...) and kept if they explain
 * more, and then the lag grid is searched; without it they are only refined around the
 * current ones. Both fits take the same steps; where they differ (what a search against
 * the other sources needs, which candidates are refined below a sample) the fit says.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "delay_cost.h"
#include "delay_search.h"
#include "fit.h"
#include "linalg.h"
#include "private.h"
#include "spectral.h"

/*
 * The units of a fit, what a delays step fits at a time: for shared delays the I signals
 * (unit i, its Gram C_i over all trials), for free delays the R I rows (unit r I + i, one
 * trial's signal). Unit u's delays are f->tau[u J .. u J + J).
 */
struct unit {
    size_t k0;       /* u J */
    const double *C; /* shared delays: C_u, n x n; else NULL */
    const double *x; /* free delays: the row's n spectral coordinates; else NULL */
};

static struct unit
unit_of(const struct prim__fit *f, size_t u)
{
    struct unit v = {u * f->J, NULL, NULL};
    if (f->shared)
        v.C = f->C + u * f->n * f->n;
    else
        v.x = f->xs + u * f->n;
    return v;
}

/*
 * The polynomials a delay's cost evaluates, four to a group in f->il (struct prim__delay_cost's
 * il), a last group's spare lanes repeating its last polynomial: for free delays g (f->cr,
 * f->ci) and the m alphas (f->pr, f->pi), none when m is 0 (g is then evaluated alone); for
 * shared delays alpha_q and gamma_q (f->qr, f->qi) in turn. Once a search, for all of its
 * evaluations.
 */
static void
pack(struct prim__fit *f, size_t m)
{
    size_t nb = f->n / 2 + 1, count = f->shared ? 2 * m : m > 0 ? m + 1 : 0;
    for (size_t p0 = 0; p0 < count; p0 += 4) {
        const double *cr[4], *ci[4];
        for (size_t u = 0; u < 4; u++) {
            size_t p = p0 + u < count ? p0 + u : count - 1, q = f->shared ? p / 2 : p - 1;
            if (f->shared) {
                cr[u] = (p % 2 ? f->qr : f->pr) + q * nb;
                ci[u] = (p % 2 ? f->qi : f->pi) + q * nb;
            } else {
                cr[u] = p == 0 ? f->cr : f->pr + q * nb;
                ci[u] = p == 0 ? f->ci : f->pi + q * nb;
            }
        }
        prim__spectral_pack4(cr, ci, nb, f->il + 2 * p0 * nb);
    }
}

/* The others' Gram inverse H = (A_o A_o^T)^-1 into f->T. Returns 0 or PRIM_ENUMERIC. */
static int
others_gram_inverse(struct prim__fit *f, const double *A, const size_t *others, size_t m)
{
    prim__linalg_gram(A, A, others, m, f->n, f->T);
    return m > 0 ? prim__linalg_psd_inverse(m, f->T, f->psd) : 0;
}

/*
 * What a shared-delay search against the m other delayed sources (rows others[] of A, and of
 * CA = C A) needs whatever the source: H = (A_o A_o^T)^-1 into f->T and M = H (A_o C A_o^T) H
 * into f->G. Returns 0 or PRIM_ENUMERIC.
 */
static int
others_shared(struct prim__fit *f, const double *A, const double *CA, const size_t *others,
              size_t m)
{
    int status = others_gram_inverse(f, A, others, m);
    if (status || m == 0)
        return status;
    /* M = H K H, K = A_o C A_o^T, through KH in the (now free) inverse's scratch. */
    double *H = f->T, *K = f->Z, *KH = f->psd;
    prim__linalg_gram(A, CA, others, m, f->n, K);
    prim__linalg_mat_mul(m, K, H, KH);
    prim__linalg_mat_mul(m, H, KH, f->G);
    return 0;
}

/*
 * The same for a free-delay search in row x: the others' Gram inverse H into f->T and the
 * row's residual after them, r = x - A_o^T H A_o x, into f->V. Returns 0 or PRIM_ENUMERIC.
 */
static int
others_free(struct prim__fit *f, const double *x, const double *A, const size_t *others, size_t m)
{
    size_t n = f->n;
    double *r = f->V, *beta = f->sol, *b = f->rhs;
    int status = others_gram_inverse(f, A, others, m);
    if (status)
        return status;
    for (size_t q = 0; q < m; q++)
        beta[q] = prim__linalg_dot(A + others[q] * n, x, n);
    memcpy(r, x, n * sizeof(*r));
    if (m == 0)
        return 0;
    prim__linalg_sym_mul(m, f->T, beta, b);
    for (size_t q = 0; q < m; q++)
        prim__linalg_axpy(-b[q], A + others[q] * n, r, n);
    return 0;
}

/*
 * The best delay of source j in unit u given m other delayed sources, rows others[] of A
 * (and, for shared delays, of CA = C A; for them the unit's kappa polynomials and lag grids
 * are prepared, f->kr, f->ki and f->kgrid): the lag grid when grid is set, refined below one
 * sample when polish is set (prim__delay_cost_best). Returns 0 or PRIM_ENUMERIC, with the best
 * delay, its F (minus the energy it adds) and F at tau_cur.
 *
 * What does not depend on j (others_shared's H and M, others_free's H and residual) is made
 * when *ready is false, then *ready is set: searches against the same others (a greedy
 * re-assignment's candidates) pass the same flag and share it. With cached set the others'
 * lag grids with source j are kept in f->pgrid for as long as the rows of A (and CA) they
 * come from stay as they are (the greedy re-assignments).
 */
static int
delay_search(struct prim__fit *f, const struct unit *u, const double *A, const double *CA, size_t j,
             const size_t *others, size_t m, double tau_cur, bool grid, bool polish, bool cached,
             bool *ready, double *tau_best, double *f_best, double *f_cur)
{
    size_t n = f->n, nb = n / 2 + 1, J = f->J;
    const double *s = f->S + j * n;
    double ss = prim__linalg_dot(s, s, n);
    *tau_best = tau_cur;
    *f_best = *f_cur = 0.0;
    if (!(ss > DBL_MIN))
        return 0;
    if (!*ready) {
        int status =
            f->shared ? others_shared(f, A, CA, others, m) : others_free(f, u->x, A, others, m);
        if (status)
            return status;
        *ready = true;
    }
    /* The cross-spectra with s of the others (shared delays: and of C times them; free
     * delays: and of the residual). */
    for (size_t q = 0; q < m; q++) {
        prim__spectral_cross(&f->d, A + others[q] * n, s, f->pr + q * nb, f->pi + q * nb);
        if (f->shared)
            prim__spectral_cross(&f->d, CA + others[q] * n, s, f->qr + q * nb, f->qi + q * nb);
    }
    if (!f->shared)
        prim__spectral_cross(&f->d, f->V, s, f->cr, f->ci);
    struct prim__delay_cost o = {
        .d = &f->d,
        .shared = f->shared,
        .m = m,
        .ar = f->pr,
        .ai = f->pi,
        .H = f->T,
        .il = f->il,
        .work = f->work,
        .ss = ss,
        .sn2 = f->d.even ? s[n - 1] * s[n - 1] : 0.0,
    };
    if (f->shared) {
        o.kr = f->kr + j * (n + 1);
        o.ki = f->ki + j * (n + 1);
        o.gr = f->qr;
        o.gi = f->qi;
        o.M = f->G;
    } else {
        o.vr = f->cr;
        o.vi = f->ci;
    }
    double *F = NULL;
    if (grid) {
        /* Integer lags, D = |s|^2: the others' lag grids of alpha (and gamma), then F. */
        const double **ag = f->gp, **gg = ag + m;
        F = f->grids + (f->shared ? 2 : 1) * m * n;
        for (size_t q = 0; q < m; q++) {
            size_t pair = others[q] * J + j;
            bool make = !cached || !f->pvalid[pair];
            double *a = cached ? f->pgrid + pair * n : f->grids + q * n;
            if (make)
                prim__spectral_lag_grid(&f->d, f->pr + q * nb, f->pi + q * nb, nb, a);
            ag[q] = a;
            if (f->shared) {
                double *g = cached ? f->pgrid + (J * J + pair) * n : f->grids + (m + q) * n;
                if (make)
                    prim__spectral_lag_grid(&f->d, f->qr + q * nb, f->qi + q * nb, nb, g);
                gg[q] = g;
            }
            if (cached)
                f->pvalid[pair] = true;
        }
        if (f->shared) {
            prim__delay_cost_grid_shared(n, m, ss, f->kgrid + j * n, o.H, o.M, ag, gg, F);
        } else {
            prim__spectral_lag_grid(&f->d, f->cr, f->ci, nb, f->grid);
            prim__delay_cost_grid_free(n, m, ss, f->grid, o.H, ag, F);
        }
    }
    pack(f, m);
    double fc[3];
    prim__delay_cost_eval(&o, tau_cur, fc);
    *f_cur = fc[0];
    *tau_best =
        prim__spectral_wrap_delay(prim__delay_cost_best(&o, tau_cur, fc, F, polish, f_best), n);
    return 0;
}

/*
 * The energy of unit u that the delayed sources A explain with their weights re-fitted: for
 * shared delays tr((A A^T)^-1 A C A^T), CA = C A; for free delays b^T (A A^T)^-1 b, b = A x.
 * Returns 0 or PRIM_ENUMERIC.
 */
static int
explained(struct prim__fit *f, const struct unit *u, const double *A, const double *CA, double *e)
{
    size_t n = f->n, J = f->J;
    double *G = f->G, *T = f->Z, *b = f->E, v = 0.0;
    int status;
    prim__linalg_gram(A, A, NULL, J, n, G);
    if (f->shared) {
        prim__linalg_gram(A, CA, NULL, J, n, T);
        if ((status = prim__linalg_psd_inverse(J, G, f->psd)))
            return status;
        for (size_t k = 0; k < J * J; k++)
            v += G[k] * T[k];
    } else {
        for (size_t j = 0; j < J; j++)
            b[j] = prim__linalg_dot(A + j * n, u->x, n);
        if ((status = prim__linalg_psd_inverse(J, G, f->psd)))
            return status;
        for (size_t j = 0; j < J; j++)
            v += b[j] * prim__linalg_dot(G + j * J, b, J);
    }
    *e = v;
    return 0;
}

/*
 * Unit u's delays chosen afresh, greedily: the (source, delay) that explains the most
 * (source first's, if first is below J), then the one that adds the most to it, and so on;
 * taken if together they explain more than the current delays, which are then updated in
 * f->tau and A (and CA = C A). For free delays every candidate is refined below a sample, for
 * shared delays only the chosen one. Returns 0 or PRIM_ENUMERIC.
 */
static int
greedy_reassign(struct prim__fit *f, const struct unit *u, double *A, double *CA, size_t first)
{
    size_t n = f->n, J = f->J;
    double *A2 = f->A2, *CA2 = f->CA2, *tau2 = f->tau2, e_cur;
    size_t *chosen = f->idx;
    bool *used = f->used;
    int status = explained(f, u, A, CA, &e_cur);
    if (status)
        return status;
    double total = 0.0;
    memset(used, 0, J * sizeof(*used));
    memset(f->pvalid, 0, J * J * sizeof(*f->pvalid));
    for (size_t step = 0; step < J; step++) {
        size_t bj = J;
        double bf = HUGE_VAL, bt = 0.0;
        bool ready = false;
        for (size_t j = 0; j < J; j++) {
            if (used[j] || (step == 0 && first < J && j != first))
                continue;
            double t, fb, fc;
            status = delay_search(f, u, A2, CA2, j, chosen, step, f->tau[u->k0 + j], true,
                                  !f->shared, true, &ready, &t, &fb, &fc);
            if (status)
                return status;
            if (bj == J || fb < bf) {
                bj = j;
                bf = fb;
                bt = t;
            }
        }
        if (f->shared) {
            /* Only the chosen one is refined below a sample. */
            double fc;
            status = delay_search(f, u, A2, CA2, bj, chosen, step, bt, false, true, true, &ready,
                                  &bt, &bf, &fc);
            if (status)
                return status;
        }
        used[bj] = true;
        chosen[step] = bj;
        tau2[bj] = bt;
        prim__spectral_rotate(&f->d, f->S + bj * n, bt, A2 + bj * n);
        if (f->shared)
            prim__linalg_sym_mul(n, u->C, A2 + bj * n, CA2 + bj * n);
        total -= bf;
    }
    /* The sum of the gains is what the chosen delays explain together. */
    if (!(total > e_cur))
        return 0;
    memcpy(f->tau + u->k0, tau2, J * sizeof(*tau2));
    memcpy(A, A2, J * n * sizeof(*A));
    if (f->shared)
        memcpy(CA, CA2, J * n * sizeof(*CA));
    return 0;
}

int
prim__delay_search_unit(struct prim__fit *f, size_t unit, double *A, double *CA, bool global,
                        bool thorough)
{
    size_t n = f->n, J = f->J;
    size_t *others = f->idx + J;
    struct unit u = unit_of(f, unit);
    prim__fit_delayed(f, unit, A);
    if (f->shared) {
        for (size_t k = 0; k < J; k++) {
            prim__linalg_sym_mul(n, u.C, A + k * n, CA + k * n);
            /* kappa = u^T C u of each source, and its lag grid, for every search below. */
            double *kr = f->kr + k * (n + 1), *ki = f->ki + k * (n + 1);
            prim__spectral_quad(&f->d, u.C, f->S + k * n, kr, ki);
            if (global)
                prim__spectral_lag_grid(&f->d, kr, ki, n + 1, f->kgrid + k * n);
        }
    }
    int status;
    if (global && J > 1) {
        for (size_t first = thorough ? 0 : J; first <= J; first++)
            if ((status = greedy_reassign(f, &u, A, CA, first)))
                return status;
    }
    for (size_t j = 0; j < J; j++) {
        for (size_t q = 0; q + 1 < J; q++)
            others[q] = q < j ? q : q + 1;
        double *tau = f->tau + u.k0 + j, t, fb, fc;
        bool ready = false;
        status = delay_search(f, &u, A, CA, j, others, J - 1, *tau, global, true, false, &ready, &t,
                              &fb, &fc);
        if (status)
            return status;
        if (!(fb < fc))
            continue;
        *tau = t;
        prim__fit_rotate_slot(f, f->S + j * n, u.k0 + j, A + j * n);
        if (f->shared)
            prim__linalg_sym_mul(n, u.C, A + j * n, CA + j * n);
    }
    return 0;
}
