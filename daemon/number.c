/* SPDX-License-Identifier: MIT */
/*
 * number.c - "%.9g" for float32 without printf (number.h).
 *
 * A float32 is m * 2^e exactly, m below 2^24. Its nine digits are v * 10^(8 - x) rounded,
 * x = floor(log10 v): for x from -19 up, m * 10^(8 - x) stays below 2^114, so the scaling,
 * the floor that settles x and the rounding (half to even on the exact remainder) are all
 * done in 128-bit integers. The layout then follows C's %g: plain digits for exponents -4
 * to 8, else d.ddddddddde+XX; trailing zeros dropped, and the point with them.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "number.h"

#define DIGITS 9
#define LOWEST_EXP10 (-19) /* below: snprintf (10^27 * 2^24 must fit 128 bits) */
#define HIGHEST_EXP10 8    /* above: snprintf (no value of a pose gets there) */

__extension__ typedef unsigned __int128 u128; /* GCC and Clang on 64-bit targets */

static const char two_digits[201] = "00010203040506070809101112131415161718192021222324"
                                    "25262728293031323334353637383940414243444546474849"
                                    "50515253545556575859606162636465666768697071727374"
                                    "75767778798081828384858687888990919293949596979899";

/* 10^k, k <= 29. */
static u128
pow10_u128(int k)
{
    static const uint32_t below_ten[10] = {1u,      10u,      100u,      1000u,      10000u,
                                           100000u, 1000000u, 10000000u, 100000000u, 1000000000u};
    u128 p = below_ten[k % 10];
    for (int tens = k / 10; tens > 0; tens--)
        p *= 10000000000u;
    return p;
}

/* floor(m * 2^e * 10^k) and whether the rest is zero, more or less than a half, k >= 0. */
static uint64_t
scaled(uint64_t m, int e, int k, int *rest)
{
    u128 num = (u128)m * pow10_u128(k);
    if (e >= 0) {
        *rest = 0;
        return (uint64_t)(num << e);
    }
    int s = -e;
    u128 q = num >> s, r = num - (q << s), half = (u128)1 << (s - 1);
    *rest = r == 0 ? 0 : r < half ? 1 : r == half ? 2 : 3; /* 0, below, half, above */
    return (uint64_t)q;
}

static size_t
by_snprintf(char out[PRIMD_F32_TEXT_MAX], float v)
{
    return (size_t)snprintf(out, PRIMD_F32_TEXT_MAX, "%.9g", (double)v);
}

size_t
primd_format_f32(char out[PRIMD_F32_TEXT_MAX], float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof(bits));
    uint32_t biased = (bits >> 23) & 0xff, fraction = bits & 0x7fffff;
    char *p = out;
    if (bits >> 31)
        *p++ = '-';
    if (biased == 0 && fraction == 0) {
        *p++ = '0';
        *p = '\0';
        return (size_t)(p - out);
    }
    if (biased == 0 || biased == 0xff) /* subnormal (below 1.2e-38), infinite or NaN */
        return by_snprintf(out, v);
    uint64_t m = fraction | 0x800000;
    int e = (int)biased - 150;

    /* x from the binary exponent, floor(log10 2^(biased - 127)), which is x or x - 1, then
     * settled exactly: 10^8 <= floor(v * 10^(8 - x)) < 10^9. (78913 / 2^18 is log10 2 to
     * within 2e-7, exact enough for exponents of float32; the shift floors negatives too.) */
    int x = ((int)biased - 127) * 78913 >> 18, rest;
    uint64_t n = 0;
    for (int tries = 0; tries < 3; tries++) {
        if (x < LOWEST_EXP10 || x > HIGHEST_EXP10)
            return by_snprintf(out, v);
        n = scaled(m, e, DIGITS - 1 - x, &rest);
        if (n >= 1000000000u)
            x++;
        else if (n < 100000000u)
            x--;
        else
            break;
    }
    if (n < 100000000u || n >= 1000000000u)
        return by_snprintf(out, v);
    if (rest == 3 || (rest == 2 && (n & 1)))
        n++;
    if (n == 1000000000u) { /* 9.99999999x rounded up to 10 */
        n = 100000000u;
        x++;
    }

    char d[DIGITS]; /* two at a time from the right, the first alone */
    for (int i = DIGITS - 1; i > 0; i -= 2, n /= 100)
        memcpy(&d[i - 1], &two_digits[2 * (n % 100)], 2);
    d[0] = (char)('0' + n);
    int kept = DIGITS; /* significant digits left once trailing zeros go */
    while (kept > 1 && d[kept - 1] == '0')
        kept--;

    if (x < -4 || x >= DIGITS) { /* d.ddde+XX */
        *p++ = d[0];
        if (kept > 1) {
            *p++ = '.';
            memcpy(p, d + 1, (size_t)kept - 1);
            p += kept - 1;
        }
        *p++ = 'e';
        *p++ = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        *p++ = (char)('0' + ax / 10);
        *p++ = (char)('0' + ax % 10);
    } else if (x >= 0) { /* ddd.ddd */
        memcpy(p, d, (size_t)x + 1);
        p += x + 1;
        if (kept > x + 1) {
            *p++ = '.';
            memcpy(p, d + x + 1, (size_t)(kept - x - 1));
            p += kept - x - 1;
        }
    } else { /* 0.000ddd */
        *p++ = '0';
        *p++ = '.';
        for (int i = 0; i < -x - 1; i++)
            *p++ = '0';
        memcpy(p, d, (size_t)kept);
        p += kept;
    }
    *p = '\0';
    return (size_t)(p - out);
}
