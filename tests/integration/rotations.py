# SPDX-License-Identifier: MIT
#
# Quaternions [x, y, z, w] and 3 x 3 rotation matrices (rows) for the tests that check the
# stream's kinematics in other conventions (engines-test.py, godot-test.py): written here
# rather than taken from lib/, so that a mistake there cannot hide in the check.


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def qmat(q):
    """The rotation matrix of q (rows)."""
    x, y, z, w = q
    s = 2.0 / (x * x + y * y + z * z + w * w)
    return [[1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
            [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
            [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)]]


def mmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mvec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def mT(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]
