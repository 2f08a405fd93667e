/* SPDX-License-Identifier: MIT */
/*
 * random.h - the library's one source of random numbers, so that nothing touches rand() and
 * the same seed always gives the same model.
 *
 * splitmix64 (Steele, Lea and Flood 2014) seeds the generator and derives the seeds of
 * independent streams from one seed; where a handful of numbers is all a caller needs (the
 * fixed-seed shuffle of SVR's cross-validation points) it serves as a stream itself. The
 * generator is xoshiro256** (Blackman and Vigna 2018), its state seeded by four splitmix64
 * outputs; demixing draws its random starts from it. Pure functions of the state passed in:
 * any thread, no global state.
 */
#ifndef PRIM_RANDOM_H
#define PRIM_RANDOM_H

#include <stdint.h>

/* The next splitmix64 output of *state (advanced by the golden ratio's 64 bits each call). */
static inline uint64_t
prim__splitmix64(uint64_t *state)
{
    uint64_t z = (*state += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

/* The seed of stream `index` of those a seed stands for: distinct indices, unrelated seeds. */
uint64_t prim__random_stream_seed(uint64_t seed, uint64_t index);

/* xoshiro256**'s state; any value but all zero, which prim__random_seed never gives. */
struct prim__random {
    uint64_t s[4];
};

void prim__random_seed(struct prim__random *g, uint64_t seed);

/* Uniform in [0, 1): the top 53 bits of the next output. */
double prim__random_uniform(struct prim__random *g);

/* Standard normal: Box-Muller, the cosine of the pair; two uniforms a number. */
double prim__random_normal(struct prim__random *g);

#endif /* PRIM_RANDOM_H */
