/* SPDX-License-Identifier: MIT */
/*
 * delay_cost.h - one delay of a demixing fit as a 1-D problem (demix.c's step 1): F(tau),
 * minus the energy source j delayed by tau adds to a row (free delays) or to a signal over
 * all trials (shared delays) with the weights it touches re-fitted, against the other
 * delayed sources fixed; its values on the n integer lags, and its minimum near a delay by
 * safeguarded Newton steps. Pure functions of a struct prim__delay_cost's numbers (and its
 * scratch); any thread.
 */
#ifndef PRIM_DELAY_COST_H
#define PRIM_DELAY_COST_H

#include <stdbool.h>
#include <stddef.h>

#include "spectral.h"

/*
 * The cost of one delay as F(tau) = -num(tau) / den(tau), the energy the delayed source adds
 * with the weights re-fitted to it:
 *   free delays (all weights of the row re-fitted, the other m = J - 1 delayed sources a_k
 *     fixed): num = g^2 with g = <r, R(tau) s>, r the row minus its projection P_o on the
 *     others, and den = D - alpha^T H alpha = |(I - P_o) u|^2, D = |R(tau) s|^2 = |s|^2 -
 *     s_N^2 sin^2(pi tau);
 *   shared delays (all weights of the signal re-fitted, the other m = J - 1 delayed sources
 *     a_k fixed): with u = R(tau) s, alpha_k = <a_k, u>, gamma_k = <C a_k, u>, kappa = u^T C u,
 *     H = (A_o A_o^T)^-1 and M = H (A_o C A_o^T) H, the projection's gain
 *     num = kappa - 2 alpha^T H gamma + alpha^T M alpha = |C^1/2 (I - P_o) u|^2,
 *     den = D - alpha^T H alpha = |(I - P_o) u|^2.
 * Every ingredient is a trigonometric polynomial in tau: exact values on the lag grid by FFT,
 * and first and second derivatives anywhere for Newton's method.
 */
struct prim__delay_cost {
    const struct prim__spectral *d;
    bool shared;
    size_t m;                        /* other sources */
    const double *vr, *vi;           /* free: the cross-spectrum of r with s */
    const double *kr, *ki;           /* shared: kappa, n + 1 frequencies */
    const double *ar, *ai, *gr, *gi; /* alpha_k (and, shared, gamma_k), m x (n / 2 + 1) */
    const double *H, *M;             /* m x m; M only for shared delays */
    const double *il; /* the polynomials but kappa, four to a group (prim__spectral_pack4):
                       * free g, alpha_0, ...; shared alpha_0, gamma_0, ... */
    double *work;     /* 6 m + 2 (n + 1) */
    double ss;        /* |s|^2 */
    double sn2;       /* s_N^2, 0 for odd n */
};

/* F = -num / den and its derivatives; 0 where den vanishes (nothing new to explain). */
void prim__delay_cost_eval(const struct prim__delay_cost *o, double tau, double f[3]);

/*
 * The best delay for one 1-D problem, given F and its derivatives at the current delay
 * (f_cur): the best lag of grid (F on the n integer lags) when it is given and not within a
 * sample of the current delay, refined below one sample when polish is set (from the current
 * delay when the grid's best is near it); the current delay itself stays a candidate. Returns
 * it with its F in *f_best. F is evaluated once a point: it is most of a search's cost.
 */
double prim__delay_cost_best(const struct prim__delay_cost *o, double tau_cur,
                             const double f_cur[3], const double *grid, bool polish,
                             double *f_best);

/*
 * F on the integer lags for shared delays (where D = |s|^2), from the lag grids of kappa (kg)
 * and of the others' alpha_q and gamma_q (ag[q], gg[q]): four lags a vector, each lane the
 * tail's scalar arithmetic in its order.
 */
void prim__delay_cost_grid_shared(size_t n, size_t m, double ss, const double *kg, const double *H,
                                  const double *M, const double *const *ag, const double *const *gg,
                                  double *F);

/*
 * F = -g^2 / (D - alpha^T H alpha) on the integer lags for free delays (D = |s|^2), from the
 * lag grids of g and of the others' alpha_q (ag[q]): eight lags in two vectors, each lane the
 * tail's scalar arithmetic in its order.
 */
void prim__delay_cost_grid_free(size_t n, size_t m, double ss, const double *g, const double *H,
                                const double *const *ag, double *F);

#endif /* PRIM_DELAY_COST_H */
