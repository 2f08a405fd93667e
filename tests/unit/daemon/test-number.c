/* SPDX-License-Identifier: MIT */
/*
 * test-number.c - primd_format_f32 writes what snprintf's "%.9g" writes, byte for byte: for
 * zeros, subnormals, the largest and smallest values, every power of ten and its neighbours,
 * the edges of the plain and exponent layouts and of the integer path, every float32 of one
 * binade ([0.5, 1), where quaternions live) and two million others drawn at random.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "harness.h"
#include "number.h"

static size_t checked;

static void
check_one(float v)
{
    if (!isfinite(v))
        return;
    char want[64], got[PRIMD_F32_TEXT_MAX + 8];
    memset(got, 'X', sizeof(got));
    int n = snprintf(want, sizeof(want), "%.9g", (double)v);
    size_t len = primd_format_f32(got, v);
    if (len != (size_t)n || strcmp(got, want) != 0 || got[PRIMD_F32_TEXT_MAX] != 'X')
        FAIL("%a: snprintf wrote \"%s\" (%d), primd_format_f32 \"%.*s\" (%zu)", (double)v, want, n,
             PRIMD_F32_TEXT_MAX, got, len);
    checked++;
}

static void
check_both_signs(float v)
{
    check_one(v);
    check_one(-v);
}

static float
from_bits(uint32_t b)
{
    float v;
    memcpy(&v, &b, sizeof(v));
    return v;
}

static void
test_special(void)
{
    static const float values[] = {
        0.0f,        1.0f,        0.5f,         0.1f,      1e-4f,   9.9999997e-5f,
        1e-5f,       1e-19f,      1e-20f,       9.99e-20f, 1e8f,    999999999.0f,
        1e9f,        1.5e9f,      123456789.0f, FLT_MIN,   FLT_MAX, FLT_EPSILON,
        16777216.0f, 0.30000001f, 2.5f,         0.125f,    1e-45f,  3e-39f};
    for (size_t i = 0; i < sizeof(values) / sizeof(values[0]); i++)
        check_both_signs(values[i]);
}

/* Every power of ten a float32 gets near, and the 8 floats on either side of it. */
static void
test_powers_of_ten(void)
{
    for (int x = -45; x <= 38; x++) {
        float p = (float)pow(10.0, x);
        uint32_t b;
        memcpy(&b, &p, sizeof(b));
        for (int d = -8; d <= 8; d++)
            if ((int64_t)b + d > 0)
                check_both_signs(from_bits((uint32_t)((int64_t)b + d)));
    }
}

static void
test_binade(void)
{
    for (uint32_t b = 0x3f000000u; b < 0x3f800000u; b++)
        check_one(from_bits(b));
}

static void
test_random(void)
{
    uint64_t s = 7;
    for (int i = 0; i < 2000000; i++) {
        s ^= s << 13, s ^= s >> 7, s ^= s << 17;
        check_one(from_bits((uint32_t)s));
    }
}

int
main(void)
{
    RUN(test_special);
    RUN(test_powers_of_ten);
    RUN(test_binade);
    RUN(test_random);
    printf("%zu values written as snprintf writes them\n", checked);
    return 0;
}
