/* SPDX-License-Identifier: MIT */
/*
 * fit.h - a demixing fit's state (demix.c), which the shared-delay fit (shared_fit.h) and the
 * free-delay fit (free_fit.h) share: the rows in spectral coordinates (for shared delays also
 * the signals' Grams), the unknowns, the copies an iteration is undone from and the best
 * restart is kept in, and every step's scratch, allocated at once so that no step allocates;
 * and the steps both fits take the same way. A fit's units are what its delays step fits at
 * a time: the I signals for shared delays, the R I rows for free delays. One thread at a time.
 */
#ifndef PRIM_FIT_H
#define PRIM_FIT_H

#include <stdbool.h>
#include <stddef.h>

#include "demix.h"
#include "spectral.h"

/* The global moves (the lag grid; the greedy re-assignment of a unit's delays) in the first
 * PRIM__FIT_GRID_FIRST iterations of a fit and every PRIM__FIT_GRID_EVERY-th. */
#define PRIM__FIT_GRID_FIRST 5
#define PRIM__FIT_GRID_EVERY 10

/* Whether iteration it (1, 2, ...) of a fit takes the global moves. */
static inline bool
prim__fit_global_iteration(int it)
{
    return it <= PRIM__FIT_GRID_FIRST || it % PRIM__FIT_GRID_EVERY == 0;
}

struct prim__fit {
    size_t R, I, n, J;
    bool shared;
    struct prim__spectral d;
    double *xs;    /* R I n: rows in spectral coordinates */
    double *xx;    /* R I: |x_ri|^2 */
    double *C;     /* shared: I n n, the signals' Grams sum_r x_ri x_ri^T */
    double *Ci;    /* shared: I, their traces */
    double total;  /* |X|^2 */
    double *start; /* J n: the principal components, restart 0's sources */
    /* The state of a restart. */
    double *S;   /* J n: sources, spectral */
    double *tau; /* shared I J, free R I J */
    double *w;   /* free: R I J weights */
    double *Y;   /* shared: I J n, W_i^T X_i */
    double *P;   /* shared: I J J, W_i^T W_i */
    /* Saved for undoing an iteration, and the best restart. */
    double *S_prev, *tau_prev, *w_prev;
    double *S_best, *tau_best, *w_best;
    double *hist, *hist_best;
    /* Scratch. */
    double *A;                 /* J n: the delayed sources of one signal or row */
    double *B;                 /* J n */
    double *G;                 /* (2J)^2 */
    double *T;                 /* J J */
    double *Z;                 /* J J */
    double *rhs;               /* 2J */
    double *sol;               /* 2J */
    double *psd;               /* prim__linalg_psd_work_size(2J) */
    double *cr, *ci;           /* n / 2 + 1 */
    double *pr, *pi, *qr, *qi; /* J (n / 2 + 1): cross-spectra of the other sources */
    double *kr, *ki;           /* J (n + 1): u^T C u of each source for the signal at hand */
    double *kgrid;             /* J n: their lag grids */
    double *grid;              /* n */
    double *grids;             /* (2 J + 1) n */
    double *pgrid;             /* 2 J J n: a greedy re-assignment's lag grids of the pairs of a
                                * chosen delayed source k (and, shared, of C times it) with
                                * source j, at [(k J + j) n] (and [(J J + k J + j) n]) */
    bool *pvalid;              /* J J: which of them are made */
    const double **gp;         /* 2 J: the lag grids of the others in a search */
    double *work;              /* 6 J + 2 (n + 1) */
    double *A2, *CA2;          /* J n: a signal's greedily re-assigned delayed sources */
    double *tau2;              /* J */
    double *il;                /* (4 J + 8) (n / 2 + 1): pack's groups */
    double *spare;             /* 4 n: delayed's spare lanes */
    double *rc;                /* 4 per delay (prim__fit_tau_count): the tau it was last rotated by
                                * (NaN: none yet) and that tau's rot, for prim__fit_rotate_slot */
    size_t *idx;               /* 2 J */
    bool *used;                /* J */
    double *V, *E;             /* n */
    double *ep;                /* 2 (I J, or J for free): exp(i theta tau) */
    double *cur;               /* 2 (I J or J) */
    double *Nh;                /* free: 2 (nh + 2) J J normal matrices */
    double *bh;                /* free: 2 (nh + 2) J right-hand sides */
    double *block;             /* everything above */
};

/* The number of delays: I J for shared delays, R I J for free ones. */
size_t prim__fit_tau_count(const struct prim__fit *f);

/*
 * The state of a fit of R trials of I signals of n samples by J sources, shared delays or
 * free, with room for the costs of max_hist iterations: every array at once, zero. Returns 0
 * or PRIM_ENOMEM; f goes to prim__fit_fini either way.
 */
int prim__fit_init(struct prim__fit *f, size_t R, size_t I, size_t n, size_t J, bool shared,
                   size_t max_hist);

/* Frees what prim__fit_init allocated; f is all zero afterwards. */
void prim__fit_fini(struct prim__fit *f);

/* Rows to spectral coordinates, their energies, and (shared) the Grams. */
void prim__fit_load(struct prim__fit *f, const double *x);

/*
 * The start of restart 0: the top J eigenvectors of X^T X over all rows, the right singular
 * vectors prim__pca_fit returns. Returns 0, PRIM_ENUMERIC or PRIM_ENOMEM.
 */
int prim__fit_pca_start(struct prim__fit *f);

/* out = R(tau) z for the fit's delay k, tau = f->tau[k]. out may be z. */
void prim__fit_rotate_slot(struct prim__fit *f, const double *z, size_t k, double *out);

/* A (J x n) <- the sources delayed as for unit u: signal u or row u. */
void prim__fit_delayed(struct prim__fit *f, size_t u, double *A);

/* Solves the real symmetric m x m system in f->G with right-hand side f->rhs into f->sol. */
int prim__fit_solve_normal(struct prim__fit *f, size_t m);

/* The sources, the delays and (free delays) the weights copied out to S, tau and w, or back. */
void prim__fit_save(struct prim__fit *f, double *S, double *tau, double *w);
void prim__fit_restore(struct prim__fit *f, const double *S, const double *tau, const double *w);

/*
 * Unit norm for every source, the scale into the weights (shared delays: Y and P, which
 * stand for them; free delays: w). A source the step set to zero (none of its weights is
 * non-zero) gets its previous coordinates back.
 */
void prim__fit_normalize(struct prim__fit *f);

/*
 * The sources step over-relaxed: S_prev + OMEGA (S_LS - S_prev). With the weights and delays
 * fixed the cost is a convex quadratic in the sources, so any factor in (0, 2) still lowers
 * it (by 1 - (1 - OMEGA)^2 of the exact step's decrease); beyond 1 it moves faster along the
 * narrow valleys where alternating least squares crawls.
 */
void prim__fit_over_relax(struct prim__fit *f);

/* |X - Xhat|^2 of the state with the given weights, explicitly, row by row. */
double prim__fit_cost(struct prim__fit *f, const double *weights);

/*
 * What every fit checks of its data and its number of sources J, for PRIM_EINVAL (no trials,
 * signals or sources, fewer than 4 samples or more than INT32_MAX / 4, more sources than
 * samples), PRIM_ENOMEM (the arrays' sizes overflow) and PRIM_ENUMERIC (a sample is not
 * finite), in that order; on success the number of weights, R I J, into *n_weights.
 */
int prim__fit_check_data(const struct prim__demix_data *data, size_t J, size_t *n_weights);

#endif /* PRIM_FIT_H */
