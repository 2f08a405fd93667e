/* SPDX-License-Identifier: MIT */
/*
 * quat.h - unit quaternions [x, y, z, w], Euler angles in any axis order, and the
 * exponential map the learning works in (the paper's 3 numbers a joint).
 *
 * Rotations act on column vectors; prim__quat_mul(r, a, b) is "b first, then a", like the
 * matrix product A * B. Pure functions, any thread; outputs may alias inputs.
 */
#ifndef PRIM_QUAT_H
#define PRIM_QUAT_H

#include <stdbool.h>

void prim__quat_identity(double q[4]);

/* Inline: forward kinematics makes these two for every joint of every frame. */
static inline void
prim__quat_mul(double r[4], const double a[4], const double b[4])
{
    double x = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
    double y = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
    double z = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
    double w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
    r[0] = x;
    r[1] = y;
    r[2] = z;
    r[3] = w;
}

/* v' = q v q^-1 */
static inline void
prim__quat_rotate(double out[3], const double q[4], const double v[3])
{
    /* v' = v + 2 w (u x v) + 2 u x (u x v), u = q.xyz */
    double ux = q[0], uy = q[1], uz = q[2], w = q[3];
    double cx = uy * v[2] - uz * v[1];
    double cy = uz * v[0] - ux * v[2];
    double cz = ux * v[1] - uy * v[0];
    double ccx = uy * cz - uz * cy;
    double ccy = uz * cx - ux * cz;
    double ccz = ux * cy - uy * cx;
    double x = v[0] + 2.0 * (w * cx + ccx);
    double y = v[1] + 2.0 * (w * cy + ccy);
    double z = v[2] + 2.0 * (w * cz + ccz);
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

void prim__quat_conj(double r[4], const double q[4]);
void prim__quat_normalize(double q[4]);
double prim__quat_dot(const double a[4], const double b[4]);

/* Rotation by angle_rad about a unit axis. */
void prim__quat_from_axis_angle(double q[4], const double axis[3], double angle_rad);

/*
 * Euler angles as BVH and Acclaim files store them: order[k] is 'X', 'Y' or 'Z' (any case)
 * for angle k, and the rotation is R(order[0]) * R(order[1]) * R(order[2]), i.e. the last
 * axis is applied first. Returns false on a bad order letter (q untouched).
 */
bool prim__quat_from_euler(double q[4], const char order[3], const double angles_rad[3]);

/*
 * The inverse for order "ZXY", the order prim writes: q = Rz(a[0]) Rx(a[1]) Ry(a[2]),
 * with a[1] in [-pi/2, pi/2].
 */
void prim__quat_to_euler_zxy(double angles_rad[3], const double q[4]);

/* The shortest rotation taking direction `from` onto direction `to` (neither need be unit). */
void prim__quat_from_to(double q[4], const double from[3], const double to[3]);

/* The rotation of a proper orthogonal 3x3 matrix m (row-major, acting on column vectors). */
void prim__quat_from_matrix(double q[4], const double m[3][3]);

/* Spherical interpolation along the shorter arc, t in [0, 1]. */
void prim__quat_slerp(double r[4], const double a[4], const double b[4], double t);

/*
 * Exponential map: v = axis * angle with angle in [0, pi] (q and -q give the same v).
 * prim__quat_from_expmap is its inverse for any v, also |v| > pi.
 */
void prim__quat_to_expmap(double v[3], const double q[4]);
void prim__quat_from_expmap(double q[4], const double v[3]);

/*
 * Makes an exponential-map trajectory continuous: among the vectors that encode the same
 * rotation as v (axis * (angle + 2 pi k) for integer k, and the flipped axis), writes the one
 * nearest to prev. Applied frame by frame it removes the jumps of 2 pi at the |v| = pi
 * boundary that would otherwise tear the learned signals apart.
 */
void prim__expmap_unwrap(double v[3], const double prev[3]);

#endif /* PRIM_QUAT_H */
