/* SPDX-License-Identifier: MIT */
/*
 * hopf.h - the canonical dynamics (the paper's section 2.2): Hopf oscillators in a star, one
 * leader and up to PRIM__HOPF_MAX_FOLLOWERS followers, each follower coupled unilaterally to
 * the leader's state:
 *
 *     dx/dt = (1 - (x^2 + y^2)) x - omega y + k (x_p - x)
 *     dy/dt = (1 - (x^2 + y^2)) y + omega x + k (y_p - y)
 *
 * with (x_p, y_p) the leader's state for a follower and k = 0 (no input) for the leader. All
 * share omega, so on the attractor every follower is the leader's state; the source maps
 * rotate a follower's state by the delays (R(-delta) z is the state delta / omega earlier,
 * since the field commutes with rotations) instead of keeping a history.
 *
 * Method: classic fourth-order Runge-Kutta on the whole network (leader and followers in the
 * same stages, so a follower sees the leader at the stage times), over equal substeps of at
 * most PRIM__HOPF_MAX_H = 0.01 s: ceil(dt / PRIM__HOPF_MAX_H) of them, two of 1/120 s per
 * 60 Hz frame. Followers exactly on the leader (an agent's always are: they start there and
 * share its omega) feel no coupling and take its steps bit for bit, so then only the leader
 * is integrated. Errors measured by tests/unit/test-hopf.c on the cycle at 60 Hz frames, at
 * omega = 2 pi rad/s (one period a second; the default model walks at 5.14 rad/s):
 *   local, one frame:  phase 6.6e-9 rad, radius 2.1e-9
 *   global, 10 s:      phase 3.9e-6 rad, radius 6.4e-8
 * (at 5.14 rad/s: 2.4e-9 and 1.4e-6 rad; radius 2.8e-8). The phase error is RK4's on a
 * rotation, (omega h)^5 / 120 a substep: the numerical frequency is omega (1 - (omega h)^4 /
 * 120), so the phase drifts linearly (a degree in 34 hours at 5.14 rad/s) and nothing
 * downstream depends on absolute phase. The radius error does not grow: it settles where
 * the cycle's pull (rate 2) balances RK4's radial error, of order (omega h)^4. Frames longer
 * than 0.01 s run at h = 0.01 s, (1.2)^4 = 2.1 times the figures above. Stability: near the
 * cycle a follower's stiffest mode is -(2 + k) (radial), and RK4 is stable to |lambda h| of
 * about 2.8, so h = 0.01 s holds for k up to about 250: a 0.5 s frame is 50 stable substeps.
 *
 * Contraction (the paper's [LS98], and [PMSG09] for the star): the Hopf field
 * F(z) = (1 - |z|^2) z + omega J z has Jacobian (1 - |z|^2) I - 2 z z^T + omega J, whose symmetric
 * part has eigenvalues 1 - |z|^2 and 1 - 3 |z|^2, both <= 1 everywhere. A follower z' = F(z) + k
 * (z_p - z), read as a system driven by the leader, has symmetric Jacobian part <= (1 - k) I: for k
 * > 1 it is contracting in the Euclidean metric, and the leader's own trajectory is a particular
 * solution of it (F(z_p) + k (z_p - z_p) = z_p'), so |z - z_p| <= exp(-(k - 1) t) |z(0) -
 * z_p(0)| from any start: each follower converges to the leader at a rate of at least k - 1
 * (measured: close to k, the rate of the tangential mode, once on the cycle). The leader
 * obeys r' = (1 - r^2) r and returns to radius 1 from any r > 0 (r = 0 is the unstable
 * equilibrium, so prim__hopf_init() always starts on the cycle). F commutes with rotations,
 * hence a rotated solution is a solution: the delays are rotations.
 *
 * Threads: a network is plain data, owned by its agent; no globals. prim__hopf_step() neither
 * allocates nor locks.
 */
#ifndef PRIM_HOPF_H
#define PRIM_HOPF_H

#define PRIM__HOPF_MAX_FOLLOWERS 8

/* Longest RK4 substep, seconds. */
#define PRIM__HOPF_MAX_H 0.01
/*
 * Longest dt one prim__hopf_step() integrates, seconds; a longer one (a paused session) is
 * cut to this. Bounds the work of one call to 6000 substeps, and by then every follower with
 * k > 1 has met the leader to within exp(-60 (k - 1)).
 */
#define PRIM__HOPF_MAX_DT 60.0

struct prim__hopf_network {
    double omega;         /* rad/s, finite; may be changed between steps (phase stays continuous) */
    double k;             /* coupling strength of each follower to the leader, 1/s, >= 0 */
    unsigned n_followers; /* <= PRIM__HOPF_MAX_FOLLOWERS */
    double leader[2];     /* x, y */
    double follower[PRIM__HOPF_MAX_FOLLOWERS][2]; /* [0 .. n_followers - 1] in use */
};

/*
 * All on the limit cycle at phase `phase` (rad): leader and followers at (cos, sin). Followers
 * beyond n_followers are zeroed. n_followers must be <= PRIM__HOPF_MAX_FOLLOWERS (asserted).
 */
void prim__hopf_init(struct prim__hopf_network *net, double omega, double k, unsigned n_followers,
                     double phase);

/*
 * Advances the network by dt seconds (RK4, equal substeps of at most PRIM__HOPF_MAX_H; dt
 * above PRIM__HOPF_MAX_DT is cut to it). dt <= 0 or not finite: nothing changes. No
 * allocation, no locks.
 */
void prim__hopf_step(struct prim__hopf_network *net, double dt);

/* atan2(y, x) mapped to [0, 2 pi): the paper's phi = mod_2pi(arctan(y / x)). */
double prim__hopf_phase(const double z[2]);

#endif /* PRIM_HOPF_H */
