/* SPDX-License-Identifier: MIT */
/*
 * svr.h - dynamic primitives: maps f(x, y) from an oscillator state to a source value,
 * learned by epsilon-SVR with an RBF kernel (libsvm; the only file that includes it).
 *
 * Hyperparameters (C, gamma, epsilon) are chosen by k-fold cross-validation over a grid,
 * deterministically (fixed folds, no rand()). The kept model is plain numbers (support
 * vectors, coefficients, rho, gamma) so the model file can hold it and rebuild it.
 * prim__svr_predict() goes through libsvm's svm_predict(): the reference. Training is
 * single-threaded; a trained model is immutable and may be read from any thread.
 */
#ifndef PRIM_SVR_H
#define PRIM_SVR_H

#include <stddef.h>

#include "prim.h"

struct prim__svr;

struct prim__svr_options {
    const double *c_grid;       /* candidate C values; NULL = default grid */
    size_t n_c;
    const double *gamma_grid;   /* candidate RBF gamma values (1 / length^2 in state units) */
    size_t n_gamma;
    const double *epsilon_grid; /* candidate epsilon-tube widths, in target units */
    size_t n_epsilon;
    int folds;                  /* cross-validation folds, >= 2; 0 = default (5) */
    size_t cv_points;           /* cross-validate on at most this many of the points, spread
                                   by farthest-point sampling (the final fit uses all);
                                   >= folds; 0 = default (256) */
};

struct prim__svr_report {
    double c, gamma, epsilon;   /* chosen */
    double cv_rmse;             /* cross-validated RMSE of the chosen setting */
    double train_rmse;          /* on the training points */
    size_t n_sv;                /* support vectors */
};

/*
 * Trains on n points xy[2 t], xy[2 t + 1] with targets target[t]. Returns 0, PRIM_EINVAL,
 * PRIM_ENUMERIC or PRIM_ENOMEM. *out owned by the caller.
 */
int prim__svr_train(const double *xy, const double *target, size_t n,
                    const struct prim__svr_options *opt, struct prim__svr **out,
                    struct prim__svr_report *report);

/* A model from its numbers (a loaded model file): copies them. */
int prim__svr_from_parts(double gamma, double rho, size_t n_sv, const double *sv_xy,
                         const double *coef, struct prim__svr **out);

void prim__svr_free(struct prim__svr *svr);

/* libsvm's prediction at state (x, y): the reference evaluator. */
double prim__svr_predict(const struct prim__svr *svr, double x, double y);

/* The numbers a model is made of: what prim__svr_parts() gives for the model file. */
struct prim__svr_parts {
    double gamma;        /* RBF gamma, > 0 */
    double rho;          /* the decision function's offset (subtracted) */
    size_t n_sv;         /* support vectors */
    const double *sv_xy; /* n_sv * 2: x, y of each support vector */
    const double *coef;  /* n_sv */
};

/* svr's numbers, as prim__svr_from_parts() takes them: the arrays borrowed, live as long as
 * svr. */
struct prim__svr_parts prim__svr_parts(const struct prim__svr *svr);

#endif /* PRIM_SVR_H */
