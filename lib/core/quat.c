/* SPDX-License-Identifier: MIT */
/*
 * quat.c - quaternion algebra, Euler conversion and the exponential map (see quat.h).
 *
 * The exponential map is the paper's joint-angle representation (section 2.2, after
 * [Mai90]): a rotation by theta about unit axis u is the 3-vector theta * u.
 */
#include <math.h>
#include <string.h>

#include "private.h"
#include "quat.h"

void
prim__quat_identity(double q[4])
{
    q[0] = q[1] = q[2] = 0.0;
    q[3] = 1.0;
}

void
prim__quat_conj(double r[4], const double q[4])
{
    r[0] = -q[0];
    r[1] = -q[1];
    r[2] = -q[2];
    r[3] = q[3];
}

double
prim__quat_dot(const double a[4], const double b[4])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

void
prim__quat_normalize(double q[4])
{
    double n = sqrt(prim__quat_dot(q, q));
    if (n == 0.0) {
        prim__quat_identity(q);
        return;
    }
    for (int k = 0; k < 4; k++)
        q[k] /= n;
}

void
prim__quat_from_axis_angle(double q[4], const double axis[3], double angle_rad)
{
    double s = sin(0.5 * angle_rad);
    q[0] = axis[0] * s;
    q[1] = axis[1] * s;
    q[2] = axis[2] * s;
    q[3] = cos(0.5 * angle_rad);
}

static int
axis_index(char c)
{
    switch (c) {
    case 'X':
    case 'x':
        return 0;
    case 'Y':
    case 'y':
        return 1;
    case 'Z':
    case 'z':
        return 2;
    }
    return -1;
}

bool
prim__quat_from_euler(double q[4], const char order[3], const double angles_rad[3])
{
    double r[4];
    prim__quat_identity(r);
    for (int k = 0; k < 3; k++) {
        int a = axis_index(order[k]);
        if (a < 0)
            return false;
        double axis[3] = {0.0, 0.0, 0.0}, step[4];
        axis[a] = 1.0;
        prim__quat_from_axis_angle(step, axis, angles_rad[k]);
        prim__quat_mul(r, r, step);
    }
    memcpy(q, r, sizeof(r));
    return true;
}

void
prim__quat_to_euler_zxy(double angles_rad[3], const double q[4])
{
    /*
     * R = Rz(a) Rx(b) Ry(c). Its elements: R21 = sin b, R20 = -cos b sin c,
     * R22 = cos b cos c, R01 = -sin a cos b, R11 = cos a cos b.
     */
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double r21 = 2.0 * (y * z + w * x);
    double r20 = 2.0 * (x * z - w * y);
    double r22 = 1.0 - 2.0 * (x * x + y * y);
    double r01 = 2.0 * (x * y - w * z);
    double r11 = 1.0 - 2.0 * (x * x + z * z);
    /* atan2 of both sin and cos keeps full precision near b = +-pi/2, where asin does not. */
    double cb = sqrt(r20 * r20 + r22 * r22);
    double b = atan2(r21, cb);
    double a, c;
    if (cb > 1e-12) {
        a = atan2(-r01, r11);
        c = atan2(-r20, r22);
    } else {
        /* Gimbal lock: only a + c (or a - c) is defined; put it all into a. */
        double r10 = 2.0 * (x * y + w * z);
        double r00 = 1.0 - 2.0 * (y * y + z * z);
        a = atan2(r10, r00);
        c = 0.0;
    }
    angles_rad[0] = a;
    angles_rad[1] = b;
    angles_rad[2] = c;
}

void
prim__quat_from_to(double q[4], const double from[3], const double to[3])
{
    double nf = sqrt(from[0] * from[0] + from[1] * from[1] + from[2] * from[2]);
    double nt = sqrt(to[0] * to[0] + to[1] * to[1] + to[2] * to[2]);
    if (nf == 0.0 || nt == 0.0) {
        prim__quat_identity(q);
        return;
    }
    double f[3] = {from[0] / nf, from[1] / nf, from[2] / nf};
    double t[3] = {to[0] / nt, to[1] / nt, to[2] / nt};
    double d = f[0] * t[0] + f[1] * t[1] + f[2] * t[2];
    if (d < -0.999999999) {
        /* Opposite directions: any axis perpendicular to f will do. */
        double axis[3] = {0.0, -f[2], f[1]};
        if (fabs(f[0]) < 0.9 && fabs(f[1]) < 0.9 && fabs(f[2]) > 0.9) {
            axis[0] = f[2];
            axis[1] = 0.0;
            axis[2] = -f[0];
        }
        if (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2] < 1e-12) {
            axis[0] = -f[1];
            axis[1] = f[0];
            axis[2] = 0.0;
        }
        double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
        q[0] = axis[0] / n;
        q[1] = axis[1] / n;
        q[2] = axis[2] / n;
        q[3] = 0.0;
        return;
    }
    /* Half-way quaternion: (f x t, 1 + f.t), normalized. */
    q[0] = f[1] * t[2] - f[2] * t[1];
    q[1] = f[2] * t[0] - f[0] * t[2];
    q[2] = f[0] * t[1] - f[1] * t[0];
    q[3] = 1.0 + d;
    prim__quat_normalize(q);
}

void
prim__quat_from_matrix(double q[4], const double m[3][3])
{
    /* Shepperd's method: divide by the largest of the four candidates for stability. */
    double tr = m[0][0] + m[1][1] + m[2][2];
    if (tr > 0.0) {
        double s = 2.0 * sqrt(1.0 + tr);
        q[3] = 0.25 * s;
        q[0] = (m[2][1] - m[1][2]) / s;
        q[1] = (m[0][2] - m[2][0]) / s;
        q[2] = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
        double s = 2.0 * sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
        q[3] = (m[2][1] - m[1][2]) / s;
        q[0] = 0.25 * s;
        q[1] = (m[0][1] + m[1][0]) / s;
        q[2] = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] > m[2][2]) {
        double s = 2.0 * sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
        q[3] = (m[0][2] - m[2][0]) / s;
        q[0] = (m[0][1] + m[1][0]) / s;
        q[1] = 0.25 * s;
        q[2] = (m[1][2] + m[2][1]) / s;
    } else {
        double s = 2.0 * sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
        q[3] = (m[1][0] - m[0][1]) / s;
        q[0] = (m[0][2] + m[2][0]) / s;
        q[1] = (m[1][2] + m[2][1]) / s;
        q[2] = 0.25 * s;
    }
    prim__quat_normalize(q);
}

void
prim__quat_slerp(double r[4], const double a[4], const double b[4], double t)
{
    double bb[4] = {b[0], b[1], b[2], b[3]};
    double d = prim__quat_dot(a, b);
    if (d < 0.0) {
        d = -d;
        for (int k = 0; k < 4; k++)
            bb[k] = -bb[k];
    }
    double wa, wb;
    if (d > 0.9995) {
        /* Nearly parallel: linear interpolation is exact to rounding, and stable. */
        wa = 1.0 - t;
        wb = t;
    } else {
        double theta = acos(d);
        double s = sin(theta);
        wa = sin((1.0 - t) * theta) / s;
        wb = sin(t * theta) / s;
    }
    for (int k = 0; k < 4; k++)
        r[k] = wa * a[k] + wb * bb[k];
    prim__quat_normalize(r);
}

void
prim__quat_to_expmap(double v[3], const double q[4])
{
    double x = q[0], y = q[1], z = q[2], w = q[3];
    if (w < 0.0) {
        x = -x;
        y = -y;
        z = -z;
        w = -w;
    }
    double s = sqrt(x * x + y * y + z * z);
    /* angle = 2 atan2(s, w) in [0, pi]; angle / s -> 2 / w as s -> 0. */
    double scale = s < 1e-12 ? 2.0 / w : 2.0 * atan2(s, w) / s;
    v[0] = x * scale;
    v[1] = y * scale;
    v[2] = z * scale;
}

void
prim__quat_from_expmap(double q[4], const double v[3])
{
    double theta = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double half = 0.5 * theta;
    /* sin(theta/2) / theta, with its Taylor series near 0 to keep full precision. */
    double k = theta < 1e-6 ? 0.5 - theta * theta / 48.0 : sin(half) / theta;
    q[0] = v[0] * k;
    q[1] = v[1] * k;
    q[2] = v[2] * k;
    q[3] = cos(half);
}

void
prim__expmap_unwrap(double v[3], const double prev[3])
{
    double theta = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (theta < 1e-12) {
        /* The identity's equivalents are the full turns about any axis: 2 pi k along the
         * direction of prev is the nearest to it. */
        double p = sqrt(prev[0] * prev[0] + prev[1] * prev[1] + prev[2] * prev[2]);
        double k = round(p / PRIM_TAU);
        if (k == 0.0 || p == 0.0)
            return;
        for (int i = 0; i < 3; i++)
            v[i] = prev[i] / p * k * PRIM_TAU;
        return;
    }
    double u[3] = {v[0] / theta, v[1] / theta, v[2] / theta};
    /* Along the line through 0 with direction u, the equivalents sit at theta + 2 pi k;
     * the nearest to prev is the one nearest to prev's projection on that line. */
    double along = u[0] * prev[0] + u[1] * prev[1] + u[2] * prev[2];
    double k = round((along - theta) / PRIM_TAU);
    double t = theta + k * PRIM_TAU;
    for (int i = 0; i < 3; i++)
        v[i] = u[i] * t;
}
