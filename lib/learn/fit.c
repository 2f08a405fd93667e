/* SPDX-License-Identifier: MIT */
/*
 * fit.c - a demixing fit's state and the steps both fits share (fit.h): the arena, the data
 * loaded, the principal components restart 0 starts from, the delayed sources (a delay's
 * rotation kept with the tau it is of), the sources' normalization and over-relaxation, the
 * explicit cost, and the checks of a fit's data.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "demix.h"
#include "fit.h"
#include "linalg.h"
#include "private.h"
#include "spectral.h"

/* The sources step's over-relaxation factor, in (0, 2). */
#define OMEGA 1.6

/* a * b without overflow, else false. */
static bool
mul_size(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > SIZE_MAX / a)
        return false;
    *out = a * b;
    return true;
}

size_t
prim__fit_tau_count(const struct prim__fit *f)
{
    return f->shared ? f->I * f->J : f->R * f->I * f->J;
}

void
prim__fit_fini(struct prim__fit *f)
{
    free(f->idx);
    free(f->pvalid);
    free(f->gp);
    free(f->used);
    free(f->block);
    prim__spectral_fini(&f->d);
    memset(f, 0, sizeof(*f));
}

/* The arena: each array's size in doubles, in order. */
int
prim__fit_init(struct prim__fit *f, size_t R, size_t I, size_t n, size_t J, bool shared,
               size_t max_hist)
{
    memset(f, 0, sizeof(*f));
    f->R = R;
    f->I = I;
    f->n = n;
    f->J = J;
    f->shared = shared;
    size_t rows, rn, rij, ijn, nn, inn = 0, ep;
    if (!mul_size(R, I, &rows) || !mul_size(rows, n, &rn) || !mul_size(I * J, n, &ijn) ||
        !mul_size(n, n, &nn) || !mul_size(rows, J, &rij))
        return PRIM_ENOMEM;
    if (shared && !mul_size(I, nn, &inn))
        return PRIM_ENOMEM;
    size_t taus = prim__fit_tau_count(f); /* at most rij: no overflow */
    ep = shared ? I * J : J;
    size_t nh = (n - 1) / 2, jj = J * J, m2 = 4 * jj;
    size_t sizes[] = {
        rn,                                /* xs */
        rows,                              /* xx */
        inn,                               /* C */
        shared ? I : 0,                    /* Ci */
        J * n,                             /* start */
        J * n,                             /* S */
        taus,                              /* tau */
        shared ? 0 : taus,                 /* w */
        shared ? ijn : 0,                  /* Y */
        shared ? I * jj : 0,               /* P */
        J * n,                             /* S_prev */
        taus,                              /* tau_prev */
        shared ? 0 : taus,                 /* w_prev */
        J * n,                             /* S_best */
        taus,                              /* tau_best */
        shared ? 0 : taus,                 /* w_best */
        max_hist,                          /* hist */
        max_hist,                          /* hist_best */
        J * n,                             /* A */
        J * n,                             /* B */
        m2,                                /* G */
        jj,                                /* T */
        jj,                                /* Z */
        2 * J,                             /* rhs */
        2 * J,                             /* sol */
        prim__linalg_psd_work_size(2 * J), /* psd */
        n / 2 + 1,                         /* cr */
        n / 2 + 1,                         /* ci */
        J * (n / 2 + 1),                   /* pr */
        J * (n / 2 + 1),                   /* pi */
        J * (n / 2 + 1),                   /* qr */
        J * (n / 2 + 1),                   /* qi */
        J * (n + 1),                       /* kr */
        J * (n + 1),                       /* ki */
        J * n,                             /* kgrid */
        n,                                 /* grid */
        (2 * J + 1) * n,                   /* grids */
        2 * jj * n,                        /* pgrid */
        6 * J + 2 * (n + 1),               /* work */
        J * n,                             /* A2 */
        J * n,                             /* CA2 */
        J,                                 /* tau2 */
        (4 * J + 8) * (n / 2 + 1),         /* il */
        4 * n,                             /* spare */
        4 * taus,                          /* rc */
        n,                                 /* V */
        n,                                 /* E */
        2 * ep,                            /* ep */
        2 * ep,                            /* cur */
        shared ? 0 : 2 * (nh + 2) * jj,    /* Nh */
        shared ? 0 : 2 * (nh + 2) * J,     /* bh */
        2 * n,                             /* cs */
        2 * n,                             /* tw */
    };
    size_t total = 0;
    for (size_t k = 0; k < PRIM_ARRAY_SIZE(sizes); k++) {
        if (sizes[k] > SIZE_MAX / sizeof(double) - total)
            return PRIM_ENOMEM;
        total += sizes[k];
    }
    double *p = prim__calloc(total, sizeof(double)), *cs, *tw;
    if (!p)
        return PRIM_ENOMEM;
    f->block = p;
    double **dest[] = {
        &f->xs,       &f->xx,     &f->C,     &f->Ci,        &f->start,    &f->S,      &f->tau,
        &f->w,        &f->Y,      &f->P,     &f->S_prev,    &f->tau_prev, &f->w_prev, &f->S_best,
        &f->tau_best, &f->w_best, &f->hist,  &f->hist_best, &f->A,        &f->B,      &f->G,
        &f->T,        &f->Z,      &f->rhs,   &f->sol,       &f->psd,      &f->cr,     &f->ci,
        &f->pr,       &f->pi,     &f->qr,    &f->qi,        &f->kr,       &f->ki,     &f->kgrid,
        &f->grid,     &f->grids,  &f->pgrid, &f->work,      &f->A2,       &f->CA2,    &f->tau2,
        &f->il,       &f->spare,  &f->rc,    &f->V,         &f->E,        &f->ep,     &f->cur,
        &f->Nh,       &f->bh,     &cs,       &tw,
    };
    static_assert(PRIM_ARRAY_SIZE(dest) == PRIM_ARRAY_SIZE(sizes), "one pointer a size");
    for (size_t k = 0; k < PRIM_ARRAY_SIZE(dest); k++) {
        *dest[k] = p;
        p += sizes[k];
    }
    f->idx = prim__calloc2(2, J, sizeof(*f->idx));
    f->used = prim__calloc(J, sizeof(*f->used));
    f->pvalid = prim__calloc2(J, J, sizeof(*f->pvalid));
    f->gp = prim__calloc2(2, J, sizeof(*f->gp));
    if (!f->idx || !f->used || !f->pvalid || !f->gp)
        return PRIM_ENOMEM;
    prim__spectral_init(&f->d, n, cs);
    for (size_t k = 0; k < taus; k++)
        f->rc[4 * k] = (double)NAN;
    return prim__spectral_init_fft(&f->d, tw);
}

void
prim__fit_load(struct prim__fit *f, const double *x)
{
    size_t n = f->n, rows = f->R * f->I;
    f->total = 0.0;
    for (size_t row = 0; row < rows; row++) {
        double *z = f->xs + row * n;
        prim__spectral_forward(&f->d, x + row * n, z);
        f->xx[row] = prim__linalg_dot(z, z, n);
        f->total += f->xx[row];
    }
    if (!f->shared)
        return;
    for (size_t i = 0; i < f->I; i++) {
        double *C = f->C + i * n * n;
        for (size_t r = 0; r < f->R; r++) {
            const double *z = f->xs + (r * f->I + i) * n;
            for (size_t a = 0; a < n; a++)
                prim__linalg_axpy(z[a], z + a, C + a * n + a, n - a);
        }
        for (size_t a = 0; a < n; a++)
            for (size_t b = a + 1; b < n; b++)
                C[b * n + a] = C[a * n + b];
        f->Ci[i] = prim__linalg_trace(C, n);
    }
}

int
prim__fit_pca_start(struct prim__fit *f)
{
    size_t n = f->n;
    int status = 0;
    double *xtx = prim__calloc2(n, n, sizeof(*xtx));
    double *lambda = prim__calloc(n, sizeof(*lambda));
    if (!xtx || !lambda) {
        status = PRIM_ENOMEM;
        goto out;
    }
    if (f->shared) {
        for (size_t i = 0; i < f->I; i++)
            prim__linalg_axpy(1.0, f->C + i * n * n, xtx, n * n);
    } else {
        for (size_t row = 0; row < f->R * f->I; row++) {
            const double *z = f->xs + row * n;
            for (size_t a = 0; a < n; a++)
                prim__linalg_axpy(z[a], z + a, xtx + a * n + a, n - a);
        }
    }
    if ((status = prim__linalg_sym_eigen('L', n, xtx, lambda)))
        goto out;
    for (size_t j = 0; j < f->J; j++)
        memcpy(f->start + j * n, xtx + (n - 1 - j) * n, n * sizeof(double));
out:
    free(lambda);
    free(xtx);
    return status;
}

/*
 * out = R(tau) z for the fit's delay k (f->tau[k]): a delay is rotated by many times between
 * its changes (every weights step, every delays step, the cost), so its trigonometric
 * functions are kept with the tau they are of, compared bit for bit.
 */
static void
slot_rot(struct prim__fit *f, size_t k, struct prim__spectral_rot *r)
{
    double tau = f->tau[k], *c = f->rc + 4 * k;
    if (memcmp(&c[0], &tau, sizeof(tau)) != 0) {
        prim__spectral_rot_of(&f->d, tau, r);
        c[0] = tau;
        c[1] = r->c1;
        c[2] = r->s1;
        c[3] = r->cn;
    }
    *r = (struct prim__spectral_rot){c[1], c[2], c[3]};
}

void
prim__fit_rotate_slot(struct prim__fit *f, const double *z, size_t k, double *out)
{
    struct prim__spectral_rot r;
    slot_rot(f, k, &r);
    prim__spectral_rotate_by(&f->d, z, &r, out);
}

/*
 * The sources delayed by unit u's delays k0 .. k0 + J - 1 (k0 = u J), four at a time
 * (prim__spectral_rotate4_by; a last group of two or three has its spare lanes written to
 * f->spare).
 */
void
prim__fit_delayed(struct prim__fit *f, size_t u, double *A)
{
    size_t n = f->n, J = f->J, k0 = u * J, j = 0;
    for (; j + 2 <= J; j += 4) {
        const double *z[4];
        struct prim__spectral_rot r[4];
        double *out[4];
        for (size_t lane = 0; lane < 4; lane++) {
            size_t q = j + lane < J ? j + lane : J - 1;
            z[lane] = f->S + q * n;
            slot_rot(f, k0 + q, &r[lane]);
            out[lane] = j + lane < J ? A + q * n : f->spare + lane * n;
        }
        prim__spectral_rotate4_by(&f->d, z, r, out);
    }
    for (; j < J; j++)
        prim__fit_rotate_slot(f, f->S + j * n, k0 + j, A + j * n);
}

int
prim__fit_solve_normal(struct prim__fit *f, size_t m)
{
    int status = prim__linalg_psd_inverse(m, f->G, f->psd);
    if (status)
        return status;
    prim__linalg_sym_mul(m, f->G, f->rhs, f->sol);
    return 0;
}

void
prim__fit_save(struct prim__fit *f, double *S, double *tau, double *w)
{
    memcpy(S, f->S, f->J * f->n * sizeof(*S));
    memcpy(tau, f->tau, prim__fit_tau_count(f) * sizeof(*tau));
    if (!f->shared)
        memcpy(w, f->w, prim__fit_tau_count(f) * sizeof(*w));
}

void
prim__fit_restore(struct prim__fit *f, const double *S, const double *tau, const double *w)
{
    memcpy(f->S, S, f->J * f->n * sizeof(*S));
    memcpy(f->tau, tau, prim__fit_tau_count(f) * sizeof(*tau));
    if (!f->shared)
        memcpy(f->w, w, prim__fit_tau_count(f) * sizeof(*w));
}

void
prim__fit_normalize(struct prim__fit *f)
{
    size_t n = f->n, J = f->J;
    for (size_t j = 0; j < J; j++) {
        double *s = f->S + j * n;
        double nu = sqrt(prim__linalg_dot(s, s, n));
        if (!(nu > DBL_MIN) || !isfinite(nu)) {
            memcpy(s, f->S_prev + j * n, n * sizeof(*s));
            continue;
        }
        for (size_t k = 0; k < n; k++)
            s[k] /= nu;
        if (!f->shared) {
            for (size_t row = 0; row < f->R * f->I; row++)
                f->w[row * J + j] *= nu;
            continue;
        }
        for (size_t i = 0; i < f->I; i++) {
            double *y = f->Y + (i * J + j) * n, *P = f->P + i * J * J;
            for (size_t k = 0; k < n; k++)
                y[k] *= nu;
            for (size_t k = 0; k < J; k++) {
                P[j * J + k] *= nu;
                P[k * J + j] *= nu;
            }
        }
    }
}

void
prim__fit_over_relax(struct prim__fit *f)
{
    /* One source converges in a few plain steps; relaxing it would only make it ring. */
    if (f->J == 1)
        return;
    for (size_t k = 0; k < f->J * f->n; k++)
        f->S[k] = f->S_prev[k] + OMEGA * (f->S[k] - f->S_prev[k]);
}

double
prim__fit_cost(struct prim__fit *f, const double *weights)
{
    size_t n = f->n, J = f->J;
    double total = 0.0;
    for (size_t i = 0; i < f->I; i++) {
        if (f->shared)
            prim__fit_delayed(f, i, f->A);
        for (size_t r = 0; r < f->R; r++) {
            size_t row = r * f->I + i;
            if (!f->shared)
                prim__fit_delayed(f, row, f->A);
            double *e = f->E;
            memcpy(e, f->xs + row * n, n * sizeof(*e));
            for (size_t j = 0; j < J; j++)
                prim__linalg_axpy(-weights[row * J + j], f->A + j * n, e, n);
            total += prim__linalg_dot(e, e, n);
        }
    }
    return total;
}

int
prim__fit_check_data(const struct prim__demix_data *data, size_t J, size_t *n_weights)
{
    size_t R = data->n_trials, I = data->n_signals, n = data->n_samples;
    if (R == 0 || I == 0 || n < 4 || J == 0 || J > n || n > (size_t)INT32_MAX / 4)
        return PRIM_EINVAL;
    size_t rows, count, nw;
    if (!mul_size(R, I, &rows) || !mul_size(rows, n, &count) || !mul_size(rows, J, &nw))
        return PRIM_ENOMEM;
    if (!prim__all_finite(data->x, count))
        return PRIM_ENUMERIC;
    *n_weights = nw;
    return 0;
}
