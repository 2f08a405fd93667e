/* SPDX-License-Identifier: MIT */
/*
 * lanes.h - two or four doubles as one vector, for demixing's loops whose lanes are
 * independent sums or butterflies: each lane does what the scalar code would in the same
 * order (vectors are never reduced inside a loop, and ISO C mode contracts nothing into fused
 * multiply-adds), so the bits are the same. A four-lane vector is two SSE2 instructions, or
 * one where the kernels' AVX2 versions run: with GCC or clang on x86-64 Linux the functions
 * marked PRIM__KERNEL are built twice and the C library picks one at load time (AVX2 has no
 * fused multiply-add either). A kernel is static: another file calls a plain function that
 * calls it, since clang makes the function that picks the version only for callers that see
 * the attribute, and GCC, given it on a declaration, one in each caller that finds no versions.
 */
#ifndef PRIM_LANES_H
#define PRIM_LANES_H

#include <string.h>

typedef double prim__v2d __attribute__((vector_size(2 * sizeof(double))));
typedef double prim__v4d __attribute__((vector_size(4 * sizeof(double))));

#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__))
#define PRIM__KERNEL __attribute__((target_clones("avx2", "default")))
#else
#define PRIM__KERNEL
#endif

/* Two doubles at p, any alignment. */
static inline prim__v2d
prim__load2(const double *p)
{
    prim__v2d v;
    memcpy(&v, p, sizeof(v));
    return v;
}

static inline void
prim__store2(double *p, prim__v2d v)
{
    memcpy(p, &v, sizeof(v));
}

/* Four doubles at p, any alignment; macros, since passing a prim__v4d by value to a function
 * not built for AVX would change the ABI. */
typedef double prim__v4d_at
    __attribute__((vector_size(4 * sizeof(double)), aligned(sizeof(double)), may_alias));
#define PRIM__LOAD4(p) (*(const prim__v4d_at *)(p))
#define PRIM__STORE4(p, v) (*(prim__v4d_at *)(p) = (v))

#endif /* PRIM_LANES_H */
