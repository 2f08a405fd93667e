/* SPDX-License-Identifier: MIT */
/*
 * pca.h - principal components of time courses, the synchronous baseline of Fig. 4.
 *
 * The rows of x (rows x n) are the trials' signals; PCA finds k orthonormal time courses
 * (components) that best reconstruct every row by least squares: a mixture with all delays
 * zero. No centring across rows: like the anechoic model, it works on the residual after
 * the means and s0 are removed. LAPACKE's SVD. Any thread.
 */
#ifndef PRIM_PCA_H
#define PRIM_PCA_H

#include <stddef.h>

/* components: k * n, orthonormal rows, by decreasing variance. Returns 0, PRIM_EINVAL,
 * PRIM_ENUMERIC or PRIM_ENOMEM. */
int prim__pca_fit(const double *x, size_t rows, size_t n, size_t k, double *components);

/* xhat = the projection of each row of x onto the components. */
void prim__pca_project(const double *x, size_t rows, size_t n, size_t k,
                       const double *components, double *xhat);

#endif /* PRIM_PCA_H */
