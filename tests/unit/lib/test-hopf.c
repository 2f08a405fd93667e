/* SPDX-License-Identifier: MIT */
/*
 * test-hopf.c - the canonical dynamics against analytic truths: on the limit cycle the phase
 * advances by omega t and the radius stays 1 (RK4's local and global error at 60 Hz frames,
 * the figures hopf.h states); from perturbed starts everything returns to the cycle; each
 * follower converges to the leader at a measured rate of at least the contraction bound
 * k - 1 (and close to k, the linearization's slowest mode); a new omega takes effect
 * without a phase jump; dt = 0 does nothing and a long dt is still stable.
 */
#include "harness.h"
#include "hopf.h"
#include "private.h"

#define FRAME_S (1.0 / 60.0)

static double
radius(const double z[2])
{
    return hypot(z[0], z[1]);
}

/* The signed phase difference b - a, in (-pi, pi]. */
static double
phase_diff(double a, double b)
{
    double d = b - a;
    while (d > PRIM_PI)
        d -= PRIM_TAU;
    while (d <= -PRIM_PI)
        d += PRIM_TAU;
    return d;
}

static double
distance(const double a[2], const double b[2])
{
    return hypot(a[0] - b[0], a[1] - b[1]);
}

/*
 * (a) On the cycle: after 10 s of 60 Hz frames the unwrapped phase is phase0 + omega t. The
 * tolerances are the header's figures with a margin of about 2.
 */
static void
test_cycle_accuracy(void)
{
    const double omegas[] = {PRIM_TAU, 5.1371513960186075, 12.0};
    for (size_t w = 0; w < PRIM_ARRAY_SIZE(omegas); w++) {
        double omega = omegas[w];
        struct prim__hopf_network net;
        prim__hopf_init(&net, omega, 2.0, 3, 0.3);
        ASSERT_NEAR(prim__hopf_phase(net.leader), 0.3, 1e-15);

        /* Local: one frame. */
        struct prim__hopf_network one = net;
        prim__hopf_step(&one, FRAME_S);
        double local = fabs(phase_diff(0.3 + omega * FRAME_S, prim__hopf_phase(one.leader)));
        double local_r = fabs(radius(one.leader) - 1.0);

        double unwrapped = 0.3, prev = 0.3, worst_r = 0.0;
        for (int f = 0; f < 600; f++) {
            prim__hopf_step(&net, FRAME_S);
            double phi = prim__hopf_phase(net.leader);
            unwrapped += phase_diff(prev, phi);
            prev = phi;
            worst_r = fmax(worst_r, fabs(radius(net.leader) - 1.0));
            /* Followers on the leader's state stay on it exactly: k (z_p - z) is 0. */
            for (unsigned i = 0; i < net.n_followers; i++) {
                ASSERT(net.follower[i][0] == net.leader[0]);
                ASSERT(net.follower[i][1] == net.leader[1]);
            }
        }
        double global = fabs(unwrapped - (0.3 + omega * 600 * FRAME_S));
        fprintf(stderr,
                "   omega %.3f rad/s: local (1 frame) phase error %.2e rad, radius %.2e; "
                "global (10 s) phase %.2e rad, radius %.2e\n",
                omega, local, local_r, global, worst_r);
        /*
         * The phase error is RK4's on a rotation, (omega h)^5 / 120 per substep; the radius
         * settles where the cycle's pull (rate 2) balances RK4's radial error, of order
         * (omega h)^4. Scale the 2 pi figures of hopf.h accordingly, margin 1.5.
         */
        double s5 = pow(omega / PRIM_TAU, 5.0), s4 = pow(omega / PRIM_TAU, 4.0);
        ASSERT(local < 1.5 * 6.6e-9 * s5);
        ASSERT(global < 1.5 * 3.9e-6 * s5);
        ASSERT(local_r < 1.5 * 2.1e-9 * s4);
        ASSERT(worst_r < 1.5 * 6.4e-8 * s4);
    }
}

/* A state of radius in [r0, r1] at a random phase. */
static void
random_state(uint64_t *rng, double r0, double r1, double z[2])
{
    double r = r0 + (r1 - r0) * prim_test_uniform(rng);
    double phi = PRIM_TAU * prim_test_uniform(rng);
    z[0] = r * cos(phi);
    z[1] = r * sin(phi);
}

/* (b) From perturbed starts, back to the cycle, followers on the leader. */
static void
test_perturbation(void)
{
    const double leader_r[] = {0.3, 1.8, 0.01, 3.0};
    const double ks[] = {1.5, 2.0, 8.0};
    uint64_t rng = 20150601;
    for (size_t a = 0; a < PRIM_ARRAY_SIZE(leader_r); a++) {
        for (size_t b = 0; b < PRIM_ARRAY_SIZE(ks); b++) {
            struct prim__hopf_network net;
            prim__hopf_init(&net, 5.137, ks[b], PRIM__HOPF_MAX_FOLLOWERS, 0.0);
            double phi = PRIM_TAU * prim_test_uniform(&rng);
            net.leader[0] = leader_r[a] * cos(phi);
            net.leader[1] = leader_r[a] * sin(phi);
            for (unsigned i = 0; i < net.n_followers; i++)
                random_state(&rng, 0.1, 2.0, net.follower[i]);
            /* 40 s: the leader from r = 0.01 needs some 5 s, followers exp(-(k - 1) t). */
            for (int f = 0; f < 40 * 60; f++)
                prim__hopf_step(&net, FRAME_S);
            /* 1 up to RK4's bias of 3e-8 at this omega (test_cycle_accuracy). */
            ASSERT_NEAR(radius(net.leader), 1.0, 1e-7);
            double worst = 0.0;
            for (unsigned i = 0; i < net.n_followers; i++) {
                worst = fmax(worst, distance(net.follower[i], net.leader));
                ASSERT_NEAR(radius(net.follower[i]), 1.0, 1e-7);
            }
            ASSERT(worst < 1e-8);
            if (b == 0)
                fprintf(stderr,
                        "   leader from r = %.2f, k = %.1f: after 40 s |r - 1| %.1e, "
                        "max |z_f - z_l| %.1e\n",
                        leader_r[a], ks[b], fabs(radius(net.leader) - 1.0), worst);
        }
    }
}

/*
 * (c) The rate of |z_f - z_l|: fitted by least squares to log distance over time, from the
 * perturbed start until the distance reaches 1e-10 of its start (before rounding). The
 * contraction bound k - 1 is held with no slack given to the fit; the measured rates are
 * about k, so the margin is about 1 / s. Also checked pointwise: |e(t)| <= exp(-(k - 1) t)
 * |e(0)| at every frame (relative slack 1e-9 for the discretization). With the leader on the
 * cycle, the linearization's modes decay at k (tangential) and k + 2 (radial), so the tail
 * (distance below 1e-5 of its start, where the radial mode has died out) is held to within
 * 2 % of k.
 */
struct fit {
    double n, t, y, tt, ty; /* sums of 1, t, y, t^2, t y */
};

static void
fit_add(struct fit *f, double t, double y)
{
    f->n += 1.0;
    f->t += t;
    f->y += y;
    f->tt += t * t;
    f->ty += t * y;
}

/* The least-squares slope of y over t. */
static double
fit_slope(const struct fit *f)
{
    return (f->n * f->ty - f->t * f->y) / (f->n * f->tt - f->t * f->t);
}

static void
test_convergence_rate(void)
{
    const double ks[] = {1.5, 2.0, 4.0, 8.0};
    uint64_t rng = 42;
    for (size_t b = 0; b < PRIM_ARRAY_SIZE(ks); b++) {
        double k = ks[b];
        double lo = HUGE_VAL, hi = 0.0, tail_lo = HUGE_VAL, tail_hi = 0.0;
        /*
         * Twice: the leader off the cycle (r = 1.5; while r > 1 the contraction is faster
         * still), then on it (the tail's rate is then the linearization's k exactly).
         */
        for (int on_cycle = 0; on_cycle < 2; on_cycle++) {
            struct prim__hopf_network net;
            prim__hopf_init(&net, 5.137, k, PRIM__HOPF_MAX_FOLLOWERS, 1.0);
            if (!on_cycle) {
                net.leader[0] *= 1.5;
                net.leader[1] *= 1.5;
            }
            double e0[PRIM__HOPF_MAX_FOLLOWERS];
            for (unsigned i = 0; i < net.n_followers; i++) {
                random_state(&rng, 0.1, 2.0, net.follower[i]);
                e0[i] = distance(net.follower[i], net.leader);
            }
            struct fit all[PRIM__HOPF_MAX_FOLLOWERS] = {0}, tail[PRIM__HOPF_MAX_FOLLOWERS] = {0};
            bool done[PRIM__HOPF_MAX_FOLLOWERS] = {false};
            for (int f = 0; f <= 60 * 60; f++) {
                double t = f * FRAME_S;
                for (unsigned i = 0; i < net.n_followers; i++) {
                    double e = distance(net.follower[i], net.leader);
                    if (done[i] || e < 1e-10 * e0[i]) {
                        done[i] = true;
                        continue;
                    }
                    ASSERT(e <= e0[i] * exp(-(k - 1.0) * t) * (1.0 + 1e-9));
                    fit_add(&all[i], t, log(e));
                    if (e < 1e-5 * e0[i])
                        fit_add(&tail[i], t, log(e));
                }
                prim__hopf_step(&net, FRAME_S);
            }
            for (unsigned i = 0; i < net.n_followers; i++) {
                ASSERT(done[i]);
                ASSERT(all[i].n >= 10 && tail[i].n >= 10);
                double rate = -fit_slope(&all[i]);
                ASSERT(rate >= k - 1.0);
                lo = fmin(lo, rate);
                hi = fmax(hi, rate);
                if (on_cycle) {
                    double r_tail = -fit_slope(&tail[i]);
                    ASSERT_NEAR(r_tail, k, 0.02 * k);
                    tail_lo = fmin(tail_lo, r_tail);
                    tail_hi = fmax(tail_hi, r_tail);
                }
            }
        }
        fprintf(stderr,
                "   k = %.1f: bound k - 1 = %.1f /s; fitted rates %.3f .. %.3f /s "
                "(margin >= %.3f), tail on the cycle %.4f .. %.4f /s\n",
                k, k - 1.0, lo, hi, lo - (k - 1.0), tail_lo, tail_hi);
    }
}

/* (d) omega changed between steps: no phase jump, the new frequency taken up at once. */
static void
test_omega_change(void)
{
    struct prim__hopf_network net;
    prim__hopf_init(&net, 5.0, 2.0, 4, 2.0);
    for (int f = 0; f < 60; f++)
        prim__hopf_step(&net, FRAME_S);
    double before = prim__hopf_phase(net.leader);
    net.omega = 8.0;
    prim__hopf_step(&net, FRAME_S);
    double jump = phase_diff(before, prim__hopf_phase(net.leader));
    ASSERT(jump >= 0.0 && jump <= 8.0 * FRAME_S + 1e-9);
    ASSERT_NEAR(jump, 8.0 * FRAME_S, 5e-8); /* RK4's phase error at 8 rad/s */
    ASSERT_NEAR(radius(net.leader), 1.0, 1e-7);

    /* The next 2 s advance at the new omega. */
    double unwrapped = 0.0, prev = prim__hopf_phase(net.leader);
    for (int f = 0; f < 120; f++) {
        prim__hopf_step(&net, FRAME_S);
        double phi = prim__hopf_phase(net.leader);
        unwrapped += phase_diff(prev, phi);
        prev = phi;
    }
    ASSERT_NEAR(unwrapped / 2.0, 8.0, 5e-6); /* RK4: omega (omega h)^4 / 120 = 1.3e-6 */

    /*
     * omega drawn anew every frame in [2, 10] rad/s (a style change every frame, and
     * followers perturbed): each frame advances the leader's phase by omega dt, never more
     * than omega_max dt, and the radius stays 1.
     */
    uint64_t rng = 7;
    for (unsigned i = 0; i < net.n_followers; i++)
        random_state(&rng, 0.5, 1.5, net.follower[i]);
    for (int f = 0; f < 600; f++) {
        double omega = 2.0 + 8.0 * prim_test_uniform(&rng);
        double a = prim__hopf_phase(net.leader);
        net.omega = omega;
        prim__hopf_step(&net, FRAME_S);
        double d = phase_diff(a, prim__hopf_phase(net.leader));
        ASSERT(d > 0.0 && d <= 10.0 * FRAME_S + 1e-9);
        ASSERT_NEAR(d, omega * FRAME_S, 2e-7); /* RK4's at <= 10 rad/s: 7e-8 */
        ASSERT_NEAR(radius(net.leader), 1.0, 1e-6);
    }
    for (unsigned i = 0; i < net.n_followers; i++)
        ASSERT(distance(net.follower[i], net.leader) < 1e-6);
}

/* (e) dt = 0 (and negative, NaN, infinite) is a no-op; long frames are still stable. */
static void
test_dt_edges(void)
{
    struct prim__hopf_network net, copy;
    prim__hopf_init(&net, 5.137, 4.0, PRIM__HOPF_MAX_FOLLOWERS, 0.5);
    uint64_t rng = 99;
    for (unsigned i = 0; i < net.n_followers; i++)
        random_state(&rng, 0.1, 2.0, net.follower[i]);
    copy = net;
    const double nothing[] = {0.0, -0.0, -FRAME_S, (double)NAN, HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(nothing); i++) {
        prim__hopf_step(&net, nothing[i]);
        ASSERT(memcmp(&net, &copy, sizeof(net)) == 0);
    }

    /*
     * 0.5 s frames (50 substeps of 0.01 s) with k = 8 and a perturbed start: stable, and on
     * the cycle the phase as accurate as RK4 at h = 0.01 s.
     */
    net.k = 8.0;
    net.leader[0] *= 1.8;
    net.leader[1] *= 1.8;
    for (int f = 0; f < 20; f++) {
        prim__hopf_step(&net, 0.5);
        ASSERT(isfinite(net.leader[0]) && isfinite(net.leader[1]));
        for (unsigned i = 0; i < net.n_followers; i++)
            ASSERT(radius(net.follower[i]) < 3.0);
    }
    ASSERT_NEAR(radius(net.leader), 1.0, 1e-6);
    for (unsigned i = 0; i < net.n_followers; i++)
        ASSERT(distance(net.follower[i], net.leader) < 1e-12);

    struct prim__hopf_network a, b;
    prim__hopf_init(&a, PRIM_TAU, 8.0, 2, 0.0);
    b = a;
    for (int f = 0; f < 20; f++)
        prim__hopf_step(&a, 0.5);
    for (int f = 0; f < 600; f++)
        prim__hopf_step(&b, FRAME_S);
    double phase_err = fabs(phase_diff(0.0, prim__hopf_phase(a.leader)));
    fprintf(stderr, "   20 frames of 0.5 s: phase error after 10 s %.2e rad\n", phase_err);
    /* Substeps of the full 0.01 s: (1.2)^4 times the 60 Hz frames' 3.9e-6 rad. */
    ASSERT(phase_err < 1.5 * 8.2e-6);
    ASSERT(distance(a.leader, b.leader) < 1.5 * 8.2e-6);

    /* Beyond PRIM__HOPF_MAX_DT a step is cut to it: one period a second, 60 s = 60 turns. */
    prim__hopf_init(&a, PRIM_TAU, 2.0, 1, 1.0);
    prim__hopf_step(&a, 1e6);
    ASSERT_NEAR(phase_diff(1.0, prim__hopf_phase(a.leader)), 0.0, 1e-4);
    ASSERT_NEAR(radius(a.leader), 1.0, 1e-6);
}

static void
test_phase(void)
{
    const double one_zero[2] = {1.0, 0.0}, up[2] = {0.0, 1.0}, left[2] = {-1.0, -0.0};
    const double down[2] = {0.0, -2.0}, tiny[2] = {1.0, -1e-300}, origin[2] = {0.0, 0.0};
    ASSERT(prim__hopf_phase(one_zero) == 0.0);
    ASSERT_NEAR(prim__hopf_phase(up), 0.5 * PRIM_PI, 1e-15);
    ASSERT_NEAR(prim__hopf_phase(left), PRIM_PI, 1e-15);
    ASSERT_NEAR(prim__hopf_phase(down), 1.5 * PRIM_PI, 1e-15);
    ASSERT(prim__hopf_phase(tiny) >= 0.0 && prim__hopf_phase(tiny) < PRIM_TAU);
    ASSERT(prim__hopf_phase(origin) == 0.0);
    for (int i = -1000; i <= 1000; i++) {
        double phi = 0.0071 * i, z[2] = {0.7 * cos(phi), 0.7 * sin(phi)};
        double p = prim__hopf_phase(z);
        ASSERT(p >= 0.0 && p < PRIM_TAU);
        ASSERT_NEAR(phase_diff(phi, p), 0.0, 1e-14);
    }

    /* init: everything on the cycle at the phase, unused followers zeroed. */
    struct prim__hopf_network net;
    memset(&net, 0x5a, sizeof(net));
    prim__hopf_init(&net, 3.0, 1.5, 2, 4.0);
    ASSERT(net.omega == 3.0 && net.k == 1.5 && net.n_followers == 2);
    ASSERT_NEAR(prim__hopf_phase(net.follower[1]), 4.0, 1e-15);
    ASSERT_NEAR(radius(net.follower[0]), 1.0, 1e-15);
    ASSERT(net.follower[2][0] == 0.0 && net.follower[PRIM__HOPF_MAX_FOLLOWERS - 1][1] == 0.0);
}

int
main(void)
{
    RUN(test_cycle_accuracy);
    RUN(test_perturbation);
    RUN(test_convergence_rate);
    RUN(test_omega_change);
    RUN(test_dt_edges);
    RUN(test_phase);
    return 0;
}
