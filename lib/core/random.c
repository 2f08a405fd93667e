/* SPDX-License-Identifier: MIT */
/*
 * random.c - splitmix64-seeded xoshiro256** (random.h), the library's one random number
 * generator. The constants and the order of the state's updates are the published
 * algorithms' (https://prng.di.unimi.it/xoshiro256starstar.c), so a seed gives the same
 * numbers on every platform and in every release.
 */
#include <math.h>

#include "private.h"
#include "random.h"

uint64_t
prim__random_stream_seed(uint64_t seed, uint64_t index)
{
    uint64_t x = seed + UINT64_C(0xd1b54a32d192ed03) * index;
    return prim__splitmix64(&x);
}

void
prim__random_seed(struct prim__random *g, uint64_t seed)
{
    for (int k = 0; k < 4; k++)
        g->s[k] = prim__splitmix64(&seed);
}

static uint64_t
rotl64(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

/* The next 64 random bits. */
static uint64_t
xoshiro_next(struct prim__random *g)
{
    uint64_t *s = g->s;
    uint64_t result = rotl64(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl64(s[3], 45);
    return result;
}

double
prim__random_uniform(struct prim__random *g)
{
    return (double)(xoshiro_next(g) >> 11) * 0x1.0p-53;
}

double
prim__random_normal(struct prim__random *g)
{
    double u = 1.0 - prim__random_uniform(g);
    double v = prim__random_uniform(g);
    return sqrt(-2.0 * log(u)) * cos(PRIM_TAU * v);
}
