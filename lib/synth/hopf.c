/* SPDX-License-Identifier: MIT */
/*
 * hopf.c - the canonical dynamics: a star of Hopf oscillators (the paper's section 2.2)
 * integrated by classic RK4 over equal substeps. See hopf.h for the error and the
 * contraction argument. The network is one state vector (leader first) so that every RK4
 * stage evaluates followers against the leader at the same stage time; evaluating the
 * leader first and feeding its finished step to the followers would make the coupling only
 * first-order accurate.
 */
#include <math.h>

#include "hopf.h"
#include "private.h"

#define N_OSC (1 + PRIM__HOPF_MAX_FOLLOWERS)

/* The Hopf field plus coupling: dz = (1 - |z|^2) z + omega J z + k (z_p - z). */
static inline void
field(const double z[2], const double zp[2], double omega, double k, double dz[2])
{
    double g = 1.0 - (z[0] * z[0] + z[1] * z[1]);
    dz[0] = g * z[0] - omega * z[1] + k * (zp[0] - z[0]);
    dz[1] = g * z[1] + omega * z[0] + k * (zp[1] - z[1]);
}

/* The network's derivative at state s (m oscillators, leader s[0], uncoupled). */
static inline void
derivative(const double (*s)[2], unsigned m, double omega, double k, double (*ds)[2])
{
    field(s[0], s[0], omega, 0.0, ds[0]);
    for (unsigned i = 1; i < m; i++)
        field(s[i], s[0], omega, k, ds[i]);
}

/* One RK4 step of length h on the m oscillators of s, in place. */
static void
rk4(double (*s)[2], unsigned m, double omega, double k, double h)
{
    double k1[N_OSC][2], k2[N_OSC][2], k3[N_OSC][2], k4[N_OSC][2], tmp[N_OSC][2];
    double h2 = 0.5 * h, h6 = h / 6.0;

    derivative((const double(*)[2])s, m, omega, k, k1);
    for (unsigned i = 0; i < m; i++) {
        tmp[i][0] = s[i][0] + h2 * k1[i][0];
        tmp[i][1] = s[i][1] + h2 * k1[i][1];
    }
    derivative((const double(*)[2])tmp, m, omega, k, k2);
    for (unsigned i = 0; i < m; i++) {
        tmp[i][0] = s[i][0] + h2 * k2[i][0];
        tmp[i][1] = s[i][1] + h2 * k2[i][1];
    }
    derivative((const double(*)[2])tmp, m, omega, k, k3);
    for (unsigned i = 0; i < m; i++) {
        tmp[i][0] = s[i][0] + h * k3[i][0];
        tmp[i][1] = s[i][1] + h * k3[i][1];
    }
    derivative((const double(*)[2])tmp, m, omega, k, k4);
    for (unsigned i = 0; i < m; i++) {
        s[i][0] += h6 * (k1[i][0] + 2.0 * (k2[i][0] + k3[i][0]) + k4[i][0]);
        s[i][1] += h6 * (k1[i][1] + 2.0 * (k2[i][1] + k3[i][1]) + k4[i][1]);
    }
}

void
prim__hopf_init(struct prim__hopf_network *net, double omega, double k, unsigned n_followers,
                double phase)
{
    assert(net != NULL && n_followers <= PRIM__HOPF_MAX_FOLLOWERS);
    double c = cos(phase), s = sin(phase);
    net->omega = omega;
    net->k = k;
    net->n_followers = n_followers;
    net->leader[0] = c;
    net->leader[1] = s;
    for (unsigned i = 0; i < PRIM__HOPF_MAX_FOLLOWERS; i++) {
        net->follower[i][0] = i < n_followers ? c : 0.0;
        net->follower[i][1] = i < n_followers ? s : 0.0;
    }
}

void
prim__hopf_step(struct prim__hopf_network *net, double dt)
{
    assert(net != NULL && net->n_followers <= PRIM__HOPF_MAX_FOLLOWERS);
    /* !(dt > 0) also catches NaN. */
    if (!(dt > 0.0) || dt == HUGE_VAL)
        return;
    if (dt > PRIM__HOPF_MAX_DT)
        dt = PRIM__HOPF_MAX_DT;
    /*
     * A follower on the leader feels no coupling (z_p - z = 0 exactly) and so takes the
     * leader's very steps, bit for bit: on the attractor, where agents keep them, only the
     * leader need be integrated.
     */
    bool joined = true;
    for (unsigned i = 0; i < net->n_followers; i++)
        joined = joined && net->follower[i][0] == net->leader[0] &&
                 net->follower[i][1] == net->leader[1];
    unsigned m = joined ? 1 : 1 + net->n_followers;
    double s[N_OSC][2];
    s[0][0] = net->leader[0];
    s[0][1] = net->leader[1];
    for (unsigned i = 1; i < m; i++) {
        s[i][0] = net->follower[i - 1][0];
        s[i][1] = net->follower[i - 1][1];
    }
    /* dt <= PRIM__HOPF_MAX_DT keeps the count far inside unsigned. */
    unsigned n = (unsigned)ceil(dt / PRIM__HOPF_MAX_H);
    double h = dt / (double)n;
    for (unsigned step = 0; step < n; step++)
        rk4(s, m, net->omega, net->k, h);
    net->leader[0] = s[0][0];
    net->leader[1] = s[0][1];
    for (unsigned i = 1; i <= net->n_followers; i++) {
        net->follower[i - 1][0] = s[joined ? 0 : i][0];
        net->follower[i - 1][1] = s[joined ? 0 : i][1];
    }
}

double
prim__hopf_phase(const double z[2])
{
    double phi = atan2(z[1], z[0]);
    if (phi < 0.0)
        phi += PRIM_TAU;
    /* atan2 of a tiny negative y gives -0 .. -1e-17, and -1e-17 + 2 pi rounds to 2 pi. */
    return phi < PRIM_TAU ? phi : 0.0;
}
