/* SPDX-License-Identifier: MIT */
/*
 * free_fit.c - the free-delay fit's steps (free_fit.h). Weights: per row, the real least
 * squares on its J delayed sources. Sources: per harmonic h the complex least squares
 * X_ri(h) = sum_j w_rij e^{-2 pi i h tau_rij / n} S_j(h) over all rows by its normal
 * equations, each row's terms added harmonic by harmonic (its rotations by recurrence),
 * solved as a real symmetric 2J x 2J system (J x J and real at h = 0 and n / 2). Delays: row
 * by row, delay_search.h's step.
 */
#include <math.h>
#include <string.h>

#include "delay_search.h"
#include "fit.h"
#include "free_fit.h"
#include "linalg.h"
#include "private.h"

int
prim__free_fit_weights(struct prim__fit *f, double *cost)
{
    size_t n = f->n, J = f->J;
    double total = 0.0;
    for (size_t row = 0; row < f->R * f->I; row++) {
        double *A = f->A, *G = f->G, *b = f->rhs, *w = f->w + row * J;
        const double *x = f->xs + row * n;
        prim__fit_delayed(f, row, A);
        for (size_t j = 0; j < J; j++)
            b[j] = prim__linalg_dot(A + j * n, x, n);
        prim__linalg_gram(A, A, NULL, J, n, G);
        int status = prim__linalg_psd_inverse(J, G, f->psd);
        if (status)
            return status;
        prim__linalg_sym_mul(J, G, b, w);
        total += f->xx[row] - prim__linalg_dot(w, b, J);
    }
    *cost = total > 0.0 ? total : 0.0;
    return 0;
}

int
prim__free_fit_sources(struct prim__fit *f)
{
    size_t n = f->n, J = f->J, J2 = 2 * J, nh = f->d.nh, jj = J * J;
    /* Nh[h] holds the complex J x J normal matrix of harmonic h as (re, im) pairs, h = 0 ..
     * nh, and the Nyquist one at nh + 1; bh the right-hand sides. */
    double *Nh = f->Nh, *bh = f->bh, *q = f->cur, *e1 = f->ep;
    int status;
    memset(Nh, 0, 2 * (nh + 2) * jj * sizeof(*Nh));
    memset(bh, 0, 2 * (nh + 2) * J * sizeof(*bh));
    for (size_t row = 0; row < f->R * f->I; row++) {
        const double *w = f->w + row * J, *tau = f->tau + row * J, *x = f->xs + row * n;
        for (size_t j = 0; j < J; j++) {
            for (size_t k = 0; k < J; k++)
                Nh[2 * (j * J + k)] += w[j] * w[k];
            bh[2 * j] += w[j] * x[0];
            double a = PRIM_TAU * tau[j] / (double)n;
            e1[2 * j] = cos(a);
            e1[2 * j + 1] = sin(a);
            q[2 * j] = w[j] * e1[2 * j];
            q[2 * j + 1] = w[j] * e1[2 * j + 1];
        }
        /* q_j = w_j conj(e_j(h)) = w_j exp(+i theta_h tau_j): N[j,k] += q_j conj(q_k),
         * b_j += q_j x(h). */
        for (size_t h = 1; h <= nh; h++) {
            double *N = Nh + 2 * h * jj, *b = bh + 2 * h * J;
            double xr = x[2 * h - 1], xi = x[2 * h];
            for (size_t j = 0; j < J; j++) {
                double qr = q[2 * j], qi = q[2 * j + 1];
                b[2 * j] += qr * xr - qi * xi;
                b[2 * j + 1] += qr * xi + qi * xr;
                for (size_t k = j; k < J; k++) {
                    double kr = q[2 * k], ki = q[2 * k + 1];
                    N[2 * (j * J + k)] += qr * kr + qi * ki;
                    N[2 * (j * J + k) + 1] += qi * kr - qr * ki;
                }
            }
            for (size_t j = 0; j < J; j++) {
                double qr = q[2 * j], qi = q[2 * j + 1];
                q[2 * j] = qr * e1[2 * j] - qi * e1[2 * j + 1];
                q[2 * j + 1] = qr * e1[2 * j + 1] + qi * e1[2 * j];
            }
        }
        if (f->d.even) {
            /* e_j = cos(pi tau_j), real, in e1 (done with above). */
            double *N = Nh + 2 * (nh + 1) * jj, *b = bh + 2 * (nh + 1) * J;
            for (size_t j = 0; j < J; j++)
                e1[j] = cos(PRIM_PI * tau[j]);
            for (size_t j = 0; j < J; j++) {
                double cj = w[j] * e1[j];
                b[2 * j] += cj * x[n - 1];
                for (size_t k = 0; k < J; k++)
                    N[2 * (j * J + k)] += cj * w[k] * e1[k];
            }
        }
    }
    for (size_t h = 0; h <= nh + 1; h++) {
        const double *N = Nh + 2 * h * jj, *b = bh + 2 * h * J;
        bool real = h == 0 || h == nh + 1;
        if (h == nh + 1 && !f->d.even)
            break;
        double *G = f->G;
        if (real) {
            for (size_t j = 0; j < J; j++) {
                f->rhs[j] = b[2 * j];
                for (size_t k = 0; k < J; k++)
                    G[j * J + k] = N[2 * (j * J + k)];
            }
            if ((status = prim__fit_solve_normal(f, J)))
                return status;
            for (size_t j = 0; j < J; j++)
                f->S[j * n + (h == 0 ? 0 : n - 1)] = f->sol[j];
            continue;
        }
        for (size_t j = 0; j < J; j++) {
            f->rhs[j] = b[2 * j];
            f->rhs[J + j] = b[2 * j + 1];
            for (size_t k = j; k < J; k++) {
                double nr = N[2 * (j * J + k)], ni = N[2 * (j * J + k) + 1];
                /* Hermitian: N[k,j] = conj(N[j,k]). */
                G[j * J2 + k] = G[(J + j) * J2 + J + k] = nr;
                G[k * J2 + j] = G[(J + k) * J2 + J + j] = nr;
                G[(J + j) * J2 + k] = ni;
                G[j * J2 + J + k] = -ni;
                G[(J + k) * J2 + j] = -ni;
                G[k * J2 + J + j] = ni;
            }
        }
        if ((status = prim__fit_solve_normal(f, J2)))
            return status;
        for (size_t j = 0; j < J; j++) {
            f->S[j * n + 2 * h - 1] = f->sol[j];
            f->S[j * n + 2 * h] = f->sol[J + j];
        }
    }
    return 0;
}

int
prim__free_fit_delays(struct prim__fit *f, bool global, bool thorough)
{
    for (size_t row = 0; row < f->R * f->I; row++) {
        int status = prim__delay_search_unit(f, row, f->A, NULL, global, thorough);
        if (status)
            return status;
    }
    return 0;
}
