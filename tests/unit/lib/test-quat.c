/* SPDX-License-Identifier: MIT */
/*
 * test-quat.c - quaternion algebra, Euler orders and the exponential map against analytic
 * truths: known rotations of basis vectors, round trips, and continuity across |v| = pi.
 */
#include "harness.h"
#include "private.h"
#include "quat.h"

static void
assert_vec_near(const double a[3], const double b[3], double tol)
{
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(a[k], b[k], tol);
}

/* Same rotation: q and -q are equal as rotations. */
static void
assert_same_rotation(const double a[4], const double b[4], double tol)
{
    ASSERT_NEAR(fabs(prim__quat_dot(a, b)), 1.0, tol);
}

static void
test_rotate_basis(void)
{
    double q[4], v[3];
    const double z[3] = {0, 0, 1}, x[3] = {1, 0, 0};
    prim__quat_from_axis_angle(q, z, 0.5 * PRIM_PI);
    prim__quat_rotate(v, q, x);
    const double y[3] = {0, 1, 0};
    assert_vec_near(v, y, 1e-15);
}

static void
test_mul_order(void)
{
    /* mul(a, b) applies b first: Rz(90) * Rx(90) takes y to x... */
    double qz[4], qx[4], r[4], v[3];
    const double ax[3] = {1, 0, 0}, az[3] = {0, 0, 1}, y[3] = {0, 1, 0};
    prim__quat_from_axis_angle(qz, az, 0.5 * PRIM_PI);
    prim__quat_from_axis_angle(qx, ax, 0.5 * PRIM_PI);
    prim__quat_mul(r, qz, qx);
    prim__quat_rotate(v, r, y);
    /* Rx(90) y = z; Rz(90) z = z. */
    const double want[3] = {0, 0, 1};
    assert_vec_near(v, want, 1e-15);
    prim__quat_mul(r, qx, qz);
    prim__quat_rotate(v, r, y);
    /* Rz(90) y = -x; Rx(90) -x = -x. */
    const double want2[3] = {-1, 0, 0};
    assert_vec_near(v, want2, 1e-15);
}

static void
test_euler_orders(void)
{
    const double a[3] = {0.3, -1.1, 2.0};
    const char *orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(orders); i++) {
        double q[4], step[4], want[4];
        ASSERT(prim__quat_from_euler(q, orders[i], a));
        prim__quat_identity(want);
        for (int k = 0; k < 3; k++) {
            double axis[3] = {0, 0, 0};
            axis[orders[i][k] - 'X'] = 1.0;
            prim__quat_from_axis_angle(step, axis, a[k]);
            prim__quat_mul(want, want, step);
        }
        assert_same_rotation(q, want, 1e-14);
    }
    double q[4];
    ASSERT(!prim__quat_from_euler(q, "XQZ", a));
    /* Lower case is accepted, as Acclaim writes it. */
    ASSERT(prim__quat_from_euler(q, "zxy", a));
}

static void
test_euler_zxy_round_trip(void)
{
    for (double a = -3.0; a <= 3.0; a += 0.7) {
        for (double b = -1.5; b <= 1.5; b += 0.5) {
            for (double c = -3.0; c <= 3.0; c += 0.9) {
                double in[3] = {a, b, c}, out[3], q[4], q2[4];
                prim__quat_from_euler(q, "ZXY", in);
                prim__quat_to_euler_zxy(out, q);
                prim__quat_from_euler(q2, "ZXY", out);
                assert_same_rotation(q, q2, 1e-12);
            }
        }
    }
    /* Gimbal lock: b = pi/2 still round-trips as a rotation. */
    double in[3] = {0.4, 0.5 * PRIM_PI, 0.2}, out[3], q[4], q2[4];
    prim__quat_from_euler(q, "ZXY", in);
    prim__quat_to_euler_zxy(out, q);
    prim__quat_from_euler(q2, "ZXY", out);
    assert_same_rotation(q, q2, 1e-9);
}

static void
test_from_to(void)
{
    const double cases[][2][3] = {
        {{1, 0, 0}, {0, 1, 0}},
        {{0, 2, 0}, {0, 0, -3}},
        {{1, 1, 1}, {-1, 0.5, 2}},
        {{0, 1, 0}, {0, -1, 0}}, /* opposite */
        {{0, 0, 1}, {0, 0, -1}}, /* opposite, along z */
        {{1, 0, 0}, {1, 0, 0}},  /* same */
    };
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(cases); i++) {
        double q[4], v[3];
        prim__quat_from_to(q, cases[i][0], cases[i][1]);
        ASSERT_NEAR(sqrt(prim__quat_dot(q, q)), 1.0, 1e-14);
        prim__quat_rotate(v, q, cases[i][0]);
        double nf = sqrt(cases[i][0][0] * cases[i][0][0] + cases[i][0][1] * cases[i][0][1] +
                         cases[i][0][2] * cases[i][0][2]);
        double nt = sqrt(cases[i][1][0] * cases[i][1][0] + cases[i][1][1] * cases[i][1][1] +
                         cases[i][1][2] * cases[i][1][2]);
        for (int k = 0; k < 3; k++)
            ASSERT_NEAR(v[k] / nf, cases[i][1][k] / nt, 1e-12);
    }
}

static void
test_slerp(void)
{
    double a[4], b[4], r[4], want[4];
    const double axis[3] = {0, 1, 0};
    prim__quat_from_axis_angle(a, axis, 0.2);
    prim__quat_from_axis_angle(b, axis, 1.4);
    prim__quat_slerp(r, a, b, 0.25);
    prim__quat_from_axis_angle(want, axis, 0.5);
    assert_same_rotation(r, want, 1e-14);
    /* The shorter arc: -b is the same rotation and gives the same answer. */
    for (int k = 0; k < 4; k++)
        b[k] = -b[k];
    prim__quat_slerp(r, a, b, 0.25);
    assert_same_rotation(r, want, 1e-14);
}

static void
test_expmap_round_trip(void)
{
    const double vs[][3] = {{0, 0, 0},       {1e-9, 0, 0},   {0.3, -0.2, 0.1},
                            {0, 3.0, 0},     {-2.0, 1.5, 0.5}, {0, 0, PRIM_PI}};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(vs); i++) {
        double q[4], v[3], q2[4];
        prim__quat_from_expmap(q, vs[i]);
        ASSERT_NEAR(sqrt(prim__quat_dot(q, q)), 1.0, 1e-15);
        prim__quat_to_expmap(v, q);
        ASSERT(sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) <= PRIM_PI + 1e-12);
        prim__quat_from_expmap(q2, v);
        assert_same_rotation(q, q2, 1e-14);
    }
    /* q and -q have one exponential map. */
    double q[4] = {0.1, 0.2, 0.3, 0.0}, v1[3], v2[3];
    q[3] = sqrt(1.0 - 0.14);
    prim__quat_to_expmap(v1, q);
    for (int k = 0; k < 4; k++)
        q[k] = -q[k];
    prim__quat_to_expmap(v2, q);
    assert_vec_near(v1, v2, 1e-15);
    /* A small rotation keeps full relative precision. */
    const double tiny[3] = {1e-10, -2e-10, 3e-10};
    prim__quat_from_expmap(q, tiny);
    prim__quat_to_expmap(v1, q);
    for (int k = 0; k < 3; k++)
        ASSERT_NEAR(v1[k], tiny[k], 1e-24);
}

/*
 * A joint turning steadily about one axis through 3 full turns: the raw exponential map
 * jumps by about 2 pi each time the angle passes pi; unwrapped, it is the straight line.
 */
static void
test_expmap_unwrap_continuous(void)
{
    const double axis[3] = {0.0, 0.6, 0.8};
    double prev[3] = {0, 0, 0};
    double max_raw_jump = 0.0;
    double raw_prev[3] = {0, 0, 0};
    for (int f = 0; f <= 600; f++) {
        double angle = f * (6.0 * PRIM_PI / 600.0);
        double q[4], v[3];
        prim__quat_from_axis_angle(q, axis, angle);
        prim__quat_to_expmap(v, q);
        double d = 0.0;
        for (int k = 0; k < 3; k++)
            d += (v[k] - raw_prev[k]) * (v[k] - raw_prev[k]);
        if (sqrt(d) > max_raw_jump)
            max_raw_jump = sqrt(d);
        for (int k = 0; k < 3; k++)
            raw_prev[k] = v[k];
        prim__expmap_unwrap(v, prev);
        for (int k = 0; k < 3; k++) {
            ASSERT_NEAR(v[k], axis[k] * angle, 1e-9);
            prev[k] = v[k];
        }
        /* Unwrapping never changes the rotation. */
        double q2[4];
        prim__quat_from_expmap(q2, v);
        assert_same_rotation(q, q2, 1e-12);
    }
    ASSERT(max_raw_jump > 6.0);
}

int
main(void)
{
    RUN(test_rotate_basis);
    RUN(test_mul_order);
    RUN(test_euler_orders);
    RUN(test_euler_zxy_round_trip);
    RUN(test_from_to);
    RUN(test_slerp);
    RUN(test_expmap_round_trip);
    RUN(test_expmap_unwrap_continuous);
    return 0;
}
