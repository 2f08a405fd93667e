/* SPDX-License-Identifier: MIT */
/*
 * source_table.h - the fast source evaluator: each SVR map f_j(x, y) of the model (svr.h),
 * tabulated on the polar state plane so that an agent's frame evaluates the paper's
 * Eq. 1 sources s_j(t - tau_ij) = f_j(R(-delta_ij) z_j(t)), i = 0 .. 50, by table look-ups
 * instead of 51 libsvm predictions over hundreds of support vectors each (section 2.2: the
 * delays are rotations of the follower's state; delta_ij = 2 pi tau_ij / n_samples rad).
 *
 * The table: for every source, PRIM__SOURCE_TABLE_RADII = 25 radii evenly spaced over
 * [0.7, 1.3] (the band the maps were trained on, train_svr() in train.c; step 0.025) plus
 * one ghost radius beyond each end, times PRIM__SOURCE_TABLE_ANGLES = 1024 angles over the
 * whole circle. Values are the reference evaluator's, prim__svr_predict(), rounded to float
 * (6e-8 of the value, far below the interpolation error); each cell between two angles keeps
 * the four coefficients of its cubic in angle, as float (the three besides the node are
 * differences of nodes, so their rounding is smaller still): 27 x 1024 x 4 floats a source.
 * Building costs 27648 predictions a source (its size and time: tests/bench/README.md).
 *
 * Interpolation: bicubic Catmull-Rom, in angle and in radius: the radial cell and weights
 * once a call, then per delay one cell of each of 4 rows blended radially (in float) and its
 * cubic in angle by Horner (in double); on a radial node, where an agent's followers are,
 * one cell and three multiply-adds, a thousandth of libsvm's prediction. On the cycle
 * itself, prim__source_table_eval_cycle reads that row with the angles in fixed-point turns,
 * eight at a time where the CPU has AVX2 (four with SSE2 alone), an order of magnitude
 * faster again (tests/bench/README.md).
 * Catmull-Rom is C1 in both directions, exact on the nodes, and its error falls as h^3.
 * Linear in radius would not do: the maps are not flat in r between the training radii
 * (the fit bends there), and linear interpolation left 1e-3 on the default model at these
 * 25 radii and 2.7e-4 at 49. Measured against prim__svr_predict() at 22000 random states of
 * the band (r in [0.7, 1.3], all angles, and its edges; tests/unit/test-source_table.c):
 * largest error 5.0e-5 on the default model's sharpest map (RBF gamma 32, the top of svr.c's
 * default grid; 3.9e-5 on a synthetic one), 3.4e-6 and below on maps of gamma <= 8; held to
 * PRIM__SOURCE_TABLE_TOLERANCE. Outside the band the radius is clamped: the maps' targets do
 * not depend on the radius, while the SVR itself decays towards -rho away from its support
 * vectors.
 *
 * Threads: a built table is immutable and may be read from any number of threads; the
 * evaluations allocate nothing and take no locks.
 */
#ifndef PRIM_SOURCE_TABLE_H
#define PRIM_SOURCE_TABLE_H

#include <stddef.h>
#include <stdint.h>

#include "prim.h"
#include "svr.h"

#define PRIM__SOURCE_TABLE_ANGLES 1024 /* a power of two: angles wrap by a mask */
#define PRIM__SOURCE_TABLE_RADII 25    /* nodes on [R_MIN, R_MAX], both included */
#define PRIM__SOURCE_TABLE_R_MIN 0.7
#define PRIM__SOURCE_TABLE_R_MAX 1.3

/*
 * The bound the test holds the table to, against prim__svr_predict on r in [0.7, 1.3]:
 * absolute, in source units (the sources have unit norm over their n samples, so values of
 * order 0.1 - 0.4: 1e-4 is 0.02 % of a range; the SVR's own fit to the source is some ten
 * times coarser).
 */
#define PRIM__SOURCE_TABLE_TOLERANCE 1e-4

struct prim__source_table;

/*
 * Tabulates n_sources maps by the reference evaluator. svr: borrowed, n_sources non-NULL
 * maps, read only during the call. *out: owned by the caller (prim__source_table_free).
 * Returns 0, PRIM_EINVAL (NULL svr, out or map; n_sources == 0) or PRIM_ENOMEM. Costs
 * 27648 predictions a source, in proportion to its support vectors.
 */
int prim__source_table_build(struct prim__svr *const *svr, size_t n_sources,
                             struct prim__source_table **out);

/* NULL is a no-op. */
void prim__source_table_free(struct prim__source_table *t);

/* Sources tabulated. */
size_t prim__source_table_count(const struct prim__source_table *t);

/* Bytes the table occupies. */
size_t prim__source_table_bytes(const struct prim__source_table *t);

/*
 * Source j (< count) at the states of radius r (clamped to [0.7, 1.3]) and angles
 * theta - delta[i], i < n, into out[i]: f_j(R(-delta_i) z) for z at polar (r, theta).
 * Angles in rad, any sign, no reduction needed: theta finite (otherwise out is all NaN),
 * |theta - delta[i]| below 1e12. delta and out: borrowed, n values each (may be NULL when n
 * is 0). Allocation-free, lock-free, thread-safe on a built table.
 */
void prim__source_table_eval_delayed(const struct prim__source_table *t, size_t j, double r,
                                     double theta, const double *delta, size_t n, double *out);

/* Radii this close to 1 are on the cycle: the general path too reads the r = 1 row alone
 * within 1e-5 of a radial cell (2.5e-7), where followers stay (within 3e-8, hopf.h). */
#define PRIM__SOURCE_TABLE_CYCLE_BAND 2.5e-7

/*
 * Angles as fractions of a turn in 0.32 fixed point: unsigned arithmetic wraps them round
 * the circle for free, and a step of 2^-32 turn (1.5e-9 rad) is far below the table's error.
 */
uint32_t prim__source_table_turns(double angle_rad);

/*
 * Source j on the limit cycle (r = 1, where an agent's followers sit: hopf.h), at the
 * angles theta - delta[i], all in turns (prim__source_table_turns), i < n, into out[i]. The
 * same cubic of the same node row as prim__source_table_eval_delayed at r = 1, evaluated in
 * float (as the table is kept: its values' rounding, 6e-8 of them, is far below its error)
 * and indexed by integer arithmetic: about a third of the instructions an evaluation
 * (mix.c calls it for every signal of every frame, and mixes the sources in float too).
 * Allocation-free, lock-free, thread-safe on a built table.
 */
void prim__source_table_eval_cycle(const struct prim__source_table *t, size_t j, uint32_t theta,
                                   const uint32_t *delta, size_t n, float *out);

/* One value of source j at the state (x, y) (tests, tools). */
double prim__source_table_eval(const struct prim__source_table *t, size_t j, double x, double y);

#endif /* PRIM_SOURCE_TABLE_H */
