/* SPDX-License-Identifier: MIT */
/*
 * shared_fit.c - the shared-delay fit's steps (shared_fit.h). Weights: per signal, the real
 * least squares on its J delayed sources A_i, implicitly Y_i = G^-1 A_i C_i and
 * P_i = G^-1 (A_i C_i A_i^T) G^-1, G = A_i A_i^T. Sources: per harmonic h the complex least
 * squares X_ri(h) = sum_j w_rij e^{-2 pi i h tau_ij / n} S_j(h) over all rows by its normal
 * equations, sums over the signals of P_i and Y_i rotated by their delays, written as a real
 * symmetric 2J x 2J system (J x J and real at h = 0 and n / 2, so the sources stay real).
 */
#include <math.h>
#include <string.h>

#include "delay_search.h"
#include "fit.h"
#include "linalg.h"
#include "private.h"
#include "shared_fit.h"

/*
 * The weights step of signal i, implicitly: Y_i = G^-1 B and P_i = G^-1 (B A^T) G^-1 from
 * the delayed sources A and B = C_i A (rows C_i a_j), and (cost not NULL) the signal's cost
 * C_i's trace minus <Y_i, A>. Returns 0 or PRIM_ENUMERIC.
 */
static int
signal_weights(struct prim__fit *f, size_t i, const double *A, const double *B, double *cost)
{
    size_t n = f->n, J = f->J;
    double *G = f->G, *T = f->T, *Z = f->Z;
    double *Y = f->Y + i * J * n, *P = f->P + i * J * J;
    prim__linalg_gram(A, A, NULL, J, n, G);
    prim__linalg_gram(B, A, NULL, J, n, T);
    int status = prim__linalg_psd_inverse(J, G, f->psd);
    if (status)
        return status;
    /* Y = G^-1 B, Z = G^-1 T, P = Z G^-1. */
    for (size_t j = 0; j < J; j++) {
        double *y = Y + j * n;
        memset(y, 0, n * sizeof(*y));
        for (size_t k = 0; k < J; k++)
            prim__linalg_axpy(G[j * J + k], B + k * n, y, n);
    }
    prim__linalg_mat_mul(J, G, T, Z);
    for (size_t j = 0; j < J; j++) {
        for (size_t k = 0; k <= j; k++) {
            double v = 0.0;
            for (size_t l = 0; l < J; l++)
                v += Z[j * J + l] * G[l * J + k];
            P[j * J + k] = P[k * J + j] = v;
        }
    }
    if (cost) {
        double fit = 0.0;
        for (size_t j = 0; j < J; j++)
            fit += prim__linalg_dot(Y + j * n, A + j * n, n);
        *cost = f->Ci[i] - fit;
    }
    return 0;
}

int
prim__shared_fit_weights(struct prim__fit *f, double *cost)
{
    size_t n = f->n, J = f->J;
    double total = 0.0;
    for (size_t i = 0; i < f->I; i++) {
        const double *C = f->C + i * n * n;
        prim__fit_delayed(f, i, f->A);
        for (size_t j = 0; j < J; j++)
            prim__linalg_sym_mul(n, C, f->A + j * n, f->B + j * n);
        double c;
        int status = signal_weights(f, i, f->A, f->B, &c);
        if (status)
            return status;
        total += c;
    }
    *cost = total > 0.0 ? total : 0.0;
    return 0;
}

double
prim__shared_fit_cost(struct prim__fit *f)
{
    size_t n = f->n, J = f->J;
    double total = 0.0;
    for (size_t i = 0; i < f->I; i++) {
        const double *P = f->P + i * J * J, *Y = f->Y + i * J * n;
        prim__fit_delayed(f, i, f->A);
        double c = f->Ci[i];
        for (size_t j = 0; j < J; j++) {
            const double *a = f->A + j * n;
            c -= 2.0 * prim__linalg_dot(Y + j * n, a, n);
            c += P[j * J + j] * prim__linalg_dot(a, a, n);
            for (size_t k = 0; k < j; k++)
                c += 2.0 * P[j * J + k] * prim__linalg_dot(a, f->A + k * n, n);
        }
        total += c;
    }
    return total > 0.0 ? total : 0.0;
}

int
prim__shared_fit_sources(struct prim__fit *f)
{
    size_t n = f->n, J = f->J, I = f->I, J2 = 2 * J;
    double *G = f->G, *rhs = f->rhs, *sol = f->sol;
    int status;

    /* h = 0: sum_i P_i s = sum_i Y_i(0). */
    memset(G, 0, J * J * sizeof(*G));
    memset(rhs, 0, J * sizeof(*rhs));
    for (size_t i = 0; i < I; i++) {
        prim__linalg_axpy(1.0, f->P + i * J * J, G, J * J);
        for (size_t j = 0; j < J; j++)
            rhs[j] += f->Y[(i * J + j) * n];
    }
    if ((status = prim__fit_solve_normal(f, J)))
        return status;
    for (size_t j = 0; j < J; j++)
        f->S[j * n] = sol[j];

    /* exp(+i theta_1 tau_ij), advanced harmonic by harmonic in cur. */
    for (size_t ij = 0; ij < I * J; ij++) {
        double a = PRIM_TAU * f->tau[ij] / (double)n;
        f->ep[2 * ij] = f->cur[2 * ij] = cos(a);
        f->ep[2 * ij + 1] = f->cur[2 * ij + 1] = sin(a);
    }
    for (size_t h = 1; h <= f->d.nh; h++) {
        /* N[j,k] = sum_i P_i[j,k] conj(e_ij) e_ik, b_j = sum_i conj(e_ij) y_ij(h), with
         * conj(e_ij) = cur_ij; as [Nr -Ni; Ni Nr] [x; y] = [br; bi]. */
        memset(G, 0, J2 * J2 * sizeof(*G));
        memset(rhs, 0, J2 * sizeof(*rhs));
        for (size_t i = 0; i < I; i++) {
            const double *P = f->P + i * J * J, *q = f->cur + 2 * i * J;
            for (size_t j = 0; j < J; j++) {
                const double *y = f->Y + (i * J + j) * n + 2 * h - 1;
                double qr = q[2 * j], qi = q[2 * j + 1];
                rhs[j] += qr * y[0] - qi * y[1];
                rhs[J + j] += qr * y[1] + qi * y[0];
                for (size_t k = 0; k < J; k++) {
                    double p = P[j * J + k], kr = q[2 * k], ki = q[2 * k + 1];
                    double nr = p * (qr * kr + qi * ki), ni = p * (qi * kr - qr * ki);
                    G[j * J2 + k] += nr;
                    G[(J + j) * J2 + J + k] += nr;
                    G[(J + j) * J2 + k] += ni;
                    G[j * J2 + J + k] -= ni;
                }
            }
        }
        if ((status = prim__fit_solve_normal(f, J2)))
            return status;
        for (size_t j = 0; j < J; j++) {
            f->S[j * n + 2 * h - 1] = sol[j];
            f->S[j * n + 2 * h] = sol[J + j];
        }
        for (size_t ij = 0; ij < I * J; ij++) {
            double cr = f->cur[2 * ij], ci = f->cur[2 * ij + 1];
            double er = f->ep[2 * ij], ei = f->ep[2 * ij + 1];
            f->cur[2 * ij] = cr * er - ci * ei;
            f->cur[2 * ij + 1] = cr * ei + ci * er;
        }
    }

    if (f->d.even) {
        /* The Nyquist harmonic: e_ij = cos(pi tau_ij), real, in ep (done with above). */
        double *e = f->ep;
        for (size_t ij = 0; ij < I * J; ij++)
            e[ij] = cos(PRIM_PI * f->tau[ij]);
        memset(G, 0, J * J * sizeof(*G));
        memset(rhs, 0, J * sizeof(*rhs));
        for (size_t i = 0; i < I; i++) {
            const double *P = f->P + i * J * J, *ei = e + i * J;
            for (size_t j = 0; j < J; j++) {
                double cj = ei[j];
                rhs[j] += cj * f->Y[(i * J + j) * n + n - 1];
                for (size_t k = 0; k < J; k++)
                    G[j * J + k] += P[j * J + k] * cj * ei[k];
            }
        }
        if ((status = prim__fit_solve_normal(f, J)))
            return status;
        for (size_t j = 0; j < J; j++)
            f->S[j * n + n - 1] = sol[j];
    }
    return 0;
}

int
prim__shared_fit_delays(struct prim__fit *f, bool global)
{
    double *A = f->A, *CA = f->B;
    for (size_t i = 0; i < f->I; i++) {
        int status = prim__delay_search_unit(f, i, A, CA, global, false);
        if (status || (status = signal_weights(f, i, A, CA, NULL)))
            return status;
    }
    return 0;
}

int
prim__shared_fit_final_weights(struct prim__fit *f, double ridge, double *weights)
{
    size_t n = f->n, J = f->J;
    for (size_t i = 0; i < f->I; i++) {
        double *A = f->A, *G = f->G, *b = f->rhs, energy = 0.0;
        prim__fit_delayed(f, i, A);
        prim__linalg_gram(A, A, NULL, J, n, G);
        for (size_t j = 0; j < J; j++)
            energy += G[j * J + j] / (double)J;
        for (size_t j = 0; j < J; j++)
            G[j * J + j] += ridge * energy;
        int status = prim__linalg_psd_inverse(J, G, f->psd);
        if (status)
            return status;
        for (size_t r = 0; r < f->R; r++) {
            const double *x = f->xs + (r * f->I + i) * n;
            for (size_t j = 0; j < J; j++)
                b[j] = prim__linalg_dot(A + j * n, x, n);
            prim__linalg_sym_mul(J, G, b, weights + (r * f->I + i) * J);
        }
    }
    return 0;
}
