/* SPDX-License-Identifier: MIT */
/*
 * source_table.c - the SVR maps f_j tabulated on the polar state plane and read back by
 * bicubic Catmull-Rom interpolation (see source_table.h for the grid and its error). Built once
 * from a model on any thread; read from any number of threads afterwards.
 *
 * Layout: cell[(j * ROWS + s) * N + m] holds, for f_j at radius R_MIN + (s - 1) DR (row 0
 * and row ROWS - 1 are the ghost radii), the Catmull-Rom cubic in angle between nodes m and
 * m + 1 (mod N) as its Horner coefficients: one contiguous load a cell, and an evaluation of
 * three multiply-adds instead of four weights and a dot product. The radial blend, linear in
 * the nodes, is a blend of the coefficients.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define HAVE_AVX2_PATH 1 /* built for any x86-64, taken where the CPU has AVX2 */
#endif

#include "private.h"
#include "source_table.h"

#define N_ANGLES PRIM__SOURCE_TABLE_ANGLES
#define N_RADII PRIM__SOURCE_TABLE_RADII
#define R_MIN PRIM__SOURCE_TABLE_R_MIN
#define R_MAX PRIM__SOURCE_TABLE_R_MAX
#define ROWS (N_RADII + 2)
#define DR ((R_MAX - R_MIN) / (N_RADII - 1))
#define INV_DR ((N_RADII - 1) / (R_MAX - R_MIN))
#define ANGLE_SCALE (N_ANGLES / PRIM_TAU) /* table cells per radian */
/* A radius this close to a node (in cells; 2.5e-7 in r) is read from that node's row alone:
 * the maps' radial slope is of order 1, so the error is ~1e-7, far below the tolerance. */
#define ON_NODE 1e-5

_Static_assert((N_ANGLES & (N_ANGLES - 1)) == 0, "angles wrap by a mask");
_Static_assert(N_RADII >= 2, "at least one radial cell");

/* The cycle's row in turns: the top bits of an angle are its cell, the rest where in it. */
#define ANGLE_BITS 10
#define FRACTION_BITS (32 - ANGLE_BITS)
_Static_assert(N_ANGLES == 1 << ANGLE_BITS, "the cell is an angle's top bits");

struct prim__source_table {
    size_t n_sources;
    size_t cycle_row; /* the stored row of r = 1 */
    float cell[][4];  /* n_sources * ROWS * N_ANGLES, layout above */
};

/*
 * Catmull-Rom weights of the nodes -1, 0, 1, 2 at t in [0, 1]:
 * p(t) = sum w_m p_m with w = 1/2 (-t^3 + 2t^2 - t, 3t^3 - 5t^2 + 2, -3t^3 + 4t^2 + t,
 * t^3 - t^2). They sum to 1; at t = 0 they pick node 0 and at t = 1 node 1.
 */
static inline void
catmull_rom(double t, double w[4])
{
    double t2 = t * t;
    w[0] = 0.5 * t * ((2.0 - t) * t - 1.0);
    w[1] = 0.5 * (t2 * (3.0 * t - 5.0) + 2.0);
    w[2] = 0.5 * t * ((4.0 - 3.0 * t) * t + 1.0);
    w[3] = 0.5 * t2 * (t - 1.0);
}

/*
 * The same cubic through the nodes p[0 .. 3] at -1, 0, 1, 2 in powers of t:
 * p(t) = c0 + t (c1 + t (c2 + t c3)). c1 .. c3 are differences of neighbouring nodes, so
 * storing them as float costs far less than the nodes' own rounding.
 */
static void
catmull_rom_cubic(const double p[4], float c[4])
{
    c[0] = (float)p[1];
    c[1] = (float)(0.5 * (p[2] - p[0]));
    c[2] = (float)(p[0] - 2.5 * p[1] + 2.0 * p[2] - 0.5 * p[3]);
    c[3] = (float)(0.5 * (p[3] - p[0]) + 1.5 * (p[1] - p[2]));
}

int
prim__source_table_build(struct prim__svr *const *svr, size_t n_sources,
                         struct prim__source_table **out)
{
    if (svr == NULL || out == NULL || n_sources == 0)
        return PRIM_EINVAL;
    for (size_t j = 0; j < n_sources; j++) {
        if (svr[j] == NULL)
            return PRIM_EINVAL;
    }
    /* The struct and its values in one block; the product cannot overflow past calloc. */
    if (n_sources >
        (SIZE_MAX - sizeof(struct prim__source_table)) / (ROWS * N_ANGLES) / sizeof(float[4]))
        return PRIM_ENOMEM;
    struct prim__source_table *t = prim__calloc(
        1, sizeof(struct prim__source_table) + n_sources * ROWS * N_ANGLES * sizeof(float[4]));
    if (t == NULL)
        return PRIM_ENOMEM;
    t->n_sources = n_sources;

    /* The nodes first, each in its cell's c0 (the float the cubic passes through). */
    for (size_t m = 0; m < N_ANGLES; m++) {
        double a = PRIM_TAU * (double)m / N_ANGLES, c = cos(a), s = sin(a);
        for (size_t j = 0; j < n_sources; j++) {
            for (size_t row = 0; row < ROWS; row++) {
                double r = R_MIN + ((double)row - 1.0) * DR;
                t->cell[(j * ROWS + row) * N_ANGLES + m][0] =
                    (float)prim__svr_predict(svr[j], r * c, r * s);
            }
        }
    }
    double v[N_ANGLES];
    for (size_t row = 0; row < n_sources * ROWS; row++) {
        float(*cell)[4] = &t->cell[row * N_ANGLES];
        for (size_t m = 0; m < N_ANGLES; m++)
            v[m] = (double)cell[m][0];
        for (size_t m = 0; m < N_ANGLES; m++) {
            double p[4] = {v[(m - 1) & (N_ANGLES - 1)], v[m], v[(m + 1) & (N_ANGLES - 1)],
                           v[(m + 2) & (N_ANGLES - 1)]};
            catmull_rom_cubic(p, cell[m]);
        }
    }
    /* r = 1 is a node (R_MIN + 12 DR): the cycle path reads the rows the general one does. */
    double node = (1.0 - R_MIN) * INV_DR;
    assert(fabs(node - round(node)) < 1e-9);
    t->cycle_row = (size_t)lround(node) + 1;
    *out = t;
    return 0;
}

void
prim__source_table_free(struct prim__source_table *t)
{
    free(t);
}

size_t
prim__source_table_count(const struct prim__source_table *t)
{
    assert(t != NULL);
    return t->n_sources;
}

size_t
prim__source_table_bytes(const struct prim__source_table *t)
{
    assert(t != NULL);
    return sizeof(*t) + t->n_sources * ROWS * N_ANGLES * sizeof(float[4]);
}

/* The angle u (in cells, any sign): its cell, and where in it (t in [0, 1)). */
static inline size_t
angle_cell(double u, double *t)
{
    int64_t k = (int64_t)u; /* any integer: the mask wraps it, also below 0 */
    k -= (double)k > u;     /* truncation rounds negative u up: floor */
    *t = u - (double)k;
    return (size_t)k & (N_ANGLES - 1);
}

static inline double
horner(const float c[4], double t)
{
    return (double)c[0] + t * ((double)c[1] + t * ((double)c[2] + t * (double)c[3]));
}

void
prim__source_table_eval_delayed(const struct prim__source_table *t, size_t j, double r,
                                double theta, const double *delta, size_t n, double *out)
{
    assert(t != NULL && j < t->n_sources && (n == 0 || (delta != NULL && out != NULL)));
    if (!isfinite(theta)) {
        for (size_t i = 0; i < n; i++)
            out[i] = (double)NAN;
        return;
    }

    /* The radius: its cell and weights, once. A NaN radius is clamped to R_MIN. */
    double x = ((r > R_MIN ? (r < R_MAX ? r : R_MAX) : R_MIN) - R_MIN) * INV_DR;
    size_t a = (size_t)x;
    if (a > N_RADII - 2)
        a = N_RADII - 2;
    double c[4];
    catmull_rom(x - (double)a, c);
    /*
     * The radial blend runs in float, on the floats stored: converting 16 loads to double
     * costs more than the whole blend (twice the time, measured), and float's rounding
     * (1e-7 of the value) is far below the interpolation error. The angle, which the delays
     * and the seam work on, stays double.
     */
    float c0 = (float)c[0], c1 = (float)c[1], c2 = (float)c[2], c3 = (float)c[3];
    /* Stored row a is node a - 1: rows a .. a + 3 are the nodes around the cell. */
    const float(*p0)[4] = &t->cell[(j * ROWS + a) * N_ANGLES];
    const float(*p1)[4] = p0 + N_ANGLES, (*p2)[4] = p1 + N_ANGLES, (*p3)[4] = p2 + N_ANGLES;

    double ts = theta * ANGLE_SCALE;
    double fraction = x - (double)a;
    if (fraction < ON_NODE || fraction > 1.0 - ON_NODE) {
        /*
         * On a node (a follower on its limit cycle sits within 3e-8 of r = 1): one row, the
         * radial weights being (0, 1, 0, 0) there to within ON_NODE.
         */
        const float(*row)[4] = fraction < ON_NODE ? p1 : p2;
        for (size_t i = 0; i < n; i++) {
            double u;
            size_t m = angle_cell(ts - delta[i] * ANGLE_SCALE, &u);
            out[i] = horner(row[m], u);
        }
        return;
    }
    for (size_t i = 0; i < n; i++) {
        double u;
        size_t m = angle_cell(ts - delta[i] * ANGLE_SCALE, &u);
        float col[4];
        for (int q = 0; q < 4; q++)
            col[q] = c0 * p0[m][q] + c1 * p1[m][q] + c2 * p2[m][q] + c3 * p3[m][q];
        out[i] = horner(col, u);
    }
}

uint32_t
prim__source_table_turns(double angle_rad)
{
    double turns = angle_rad / PRIM_TAU;
    turns -= floor(turns);
    /* In [0, 1], 1 only by rounding: 2^32 wraps to 0, the same angle. */
    return (uint32_t)(uint64_t)llround(turns * 0x1.0p32);
}

/* Where in its cell an angle in turns is, in [0, 1): exact in float (22 bits). */
#define FRACTION_MASK ((1u << FRACTION_BITS) - 1)
#define FRACTION_SCALE (1.0f / (float)(1u << FRACTION_BITS))

#ifdef HAVE_AVX2_PATH
/*
 * Eight angles at once, as the SSE2 loop below takes four: the cells of angles k and k + 4
 * share a register, one in each half, so that the four-by-four transpose, which works within
 * halves, leaves coefficient q of all eight in order. Multiplies and adds apart (no FMA):
 * the same bits as the other paths. Returns the angles done.
 */
__attribute__((target("avx2"))) static size_t
eval_cycle_avx2(const float (*row)[4], uint32_t theta, const uint32_t *delta, size_t n, float *out)
{
    const __m256i at = _mm256_set1_epi32((int)theta), mask = _mm256_set1_epi32((int)FRACTION_MASK);
    const __m256 scale = _mm256_set1_ps(FRACTION_SCALE);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        __m256i a = _mm256_sub_epi32(at, _mm256_loadu_si256((const __m256i *)&delta[i]));
        __m256 u = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(a, mask)), scale);
        uint32_t cell[8];
        _mm256_storeu_si256((__m256i *)cell, _mm256_srli_epi32(a, FRACTION_BITS));
        __m256 c[4];
        for (int k = 0; k < 4; k++)
            c[k] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(row[cell[k]])),
                                        _mm_loadu_ps(row[cell[k + 4]]), 1);
        __m256 lo01 = _mm256_unpacklo_ps(c[0], c[1]), lo23 = _mm256_unpacklo_ps(c[2], c[3]);
        __m256 hi01 = _mm256_unpackhi_ps(c[0], c[1]), hi23 = _mm256_unpackhi_ps(c[2], c[3]);
        __m256 c0 = _mm256_shuffle_ps(lo01, lo23, _MM_SHUFFLE(1, 0, 1, 0));
        __m256 c1 = _mm256_shuffle_ps(lo01, lo23, _MM_SHUFFLE(3, 2, 3, 2));
        __m256 c2 = _mm256_shuffle_ps(hi01, hi23, _MM_SHUFFLE(1, 0, 1, 0));
        __m256 c3 = _mm256_shuffle_ps(hi01, hi23, _MM_SHUFFLE(3, 2, 3, 2));
        __m256 v = _mm256_add_ps(c2, _mm256_mul_ps(u, c3));
        v = _mm256_add_ps(c1, _mm256_mul_ps(u, v));
        _mm256_storeu_ps(&out[i], _mm256_add_ps(c0, _mm256_mul_ps(u, v)));
    }
    return i;
}
#endif

/*
 * The cycle path computes in float throughout, lane by lane the same operations in the same
 * order with AVX2, with SSE2 and without, so all give the same bits: the cells are floats
 * already, the fraction is exact, and float's rounding (3e-8 of a value) is far below the
 * table's error.
 */
void
prim__source_table_eval_cycle(const struct prim__source_table *t, size_t j, uint32_t theta,
                              const uint32_t *delta, size_t n, float *out)
{
    assert(t != NULL && j < t->n_sources && (n == 0 || (delta != NULL && out != NULL)));
    const float(*row)[4] = &t->cell[(j * ROWS + t->cycle_row) * N_ANGLES];
    size_t i = 0;
#ifdef HAVE_AVX2_PATH
    if (__builtin_cpu_supports("avx2"))
        i = eval_cycle_avx2(row, theta, delta, n, out);
#endif
#if defined(__SSE2__)
    /* Four angles at once: their cells' coefficients loaded whole and transposed, so that
     * Horner runs on four lanes (about 10 instructions an angle instead of 22). */
    const __m128i at = _mm_set1_epi32((int)theta), mask = _mm_set1_epi32((int)FRACTION_MASK);
    const __m128 scale = _mm_set1_ps(FRACTION_SCALE);
    for (; i + 4 <= n; i += 4) {
        __m128i a = _mm_sub_epi32(at, _mm_loadu_si128((const __m128i *)&delta[i]));
        __m128i cell = _mm_srli_epi32(a, FRACTION_BITS);
        __m128 u = _mm_mul_ps(_mm_cvtepi32_ps(_mm_and_si128(a, mask)), scale);
        __m128 c0 = _mm_loadu_ps(row[_mm_cvtsi128_si32(cell)]);
        __m128 c1 = _mm_loadu_ps(row[_mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 1))]);
        __m128 c2 = _mm_loadu_ps(row[_mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 2))]);
        __m128 c3 = _mm_loadu_ps(row[_mm_cvtsi128_si32(_mm_shuffle_epi32(cell, 3))]);
        _MM_TRANSPOSE4_PS(c0, c1, c2, c3); /* now c_q holds coefficient q of the four */
        __m128 v = _mm_add_ps(c2, _mm_mul_ps(u, c3));
        v = _mm_add_ps(c1, _mm_mul_ps(u, v));
        _mm_storeu_ps(&out[i], _mm_add_ps(c0, _mm_mul_ps(u, v)));
    }
#endif
    for (; i < n; i++) {
        uint32_t a = theta - delta[i];
        const float *c = row[a >> FRACTION_BITS];
        float u = (float)(int32_t)(a & FRACTION_MASK) * FRACTION_SCALE;
        out[i] = c[0] + u * (c[1] + u * (c[2] + u * c[3]));
    }
}

double
prim__source_table_eval(const struct prim__source_table *t, size_t j, double x, double y)
{
    double zero = 0.0, v;
    prim__source_table_eval_delayed(t, j, sqrt(x * x + y * y), atan2(y, x), &zero, 1, &v);
    return v;
}
