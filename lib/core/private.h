/* SPDX-License-Identifier: MIT */
/*
 * private.h - what every libprim source file shares: constants, assertions, allocation and
 * the helpers that fill a struct prim_error. Nothing here is exported.
 */
#ifndef PRIM_PRIVATE_H
#define PRIM_PRIVATE_H

#include <assert.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>

#include "prim.h"

/* M_PI is not defined under strict C17. */
#define PRIM_PI 3.14159265358979323846
#define PRIM_TAU (2.0 * PRIM_PI)
#define PRIM_DEG (PRIM_PI / 180.0)

#define PRIM_ARRAY_SIZE(a) (sizeof(a) / sizeof((a)[0]))

#if defined(__GNUC__)
#define PRIM_PRINTF(fmt, args) __attribute__((format(printf, fmt, args)))
#else
#define PRIM_PRINTF(fmt, args)
#endif

/*
 * Allocation goes through these so that a count times a size never overflows silently:
 * both return NULL on overflow as on exhaustion.
 */
void *prim__calloc(size_t count, size_t size);
void *prim__reallocarray(void *ptr, size_t count, size_t size);
/* The same for rows x cols elements: the product is checked here too, never by the caller. */
void *prim__calloc2(size_t rows, size_t cols, size_t size);
void *prim__reallocarray2(void *ptr, size_t rows, size_t cols, size_t size);
char *prim__strdup(const char *s);

/*
 * Fills err (which may be NULL) with path, line and a printf-formatted sentence, and
 * returns status so callers can write `return prim__error(err, PRIM_EFORMAT, ...)`.
 */
int prim__error(struct prim_error *err, int status, const char *path, long line,
                const char *fmt, ...) PRIM_PRINTF(5, 6);

/*
 * A public entry point's err, around its body: prim__error_begin empties it, and
 * prim__error_done(err, rc, path) returns rc after filling it, for a failure that did not
 * say why (out of memory deep in a helper that has no err), with what rc means. So every
 * failure of the API says something, out of memory included.
 */
void prim__error_begin(struct prim_error *err);
int prim__error_done(struct prim_error *err, int rc, const char *path);

/*
 * An options struct the caller passed (prim.h: its first field is its size), read into out,
 * the library's own struct of out_size bytes: the bytes the caller's size covers, the rest 0
 * (the defaults), out's size set to out_size. PRIM_EINVAL where the caller's size is below
 * first_size, the size of the struct's first version.
 */
int prim__options_read(void *out, size_t out_size, const void *in, size_t first_size);

/*
 * Reads a whole file into a new NUL-terminated buffer (owned by the caller; the NUL is not
 * counted in len). Returns 0, PRIM_EIO (err names the file and the system's reason) or
 * PRIM_ENOMEM / PRIM_ERANGE (beyond PRIM__FILE_MAX bytes).
 */
#define PRIM__FILE_MAX ((size_t)1 << 30)
int prim__file_read(const char *path, char **text, size_t *len, struct prim_error *err);

/* Whether every one of x[0..n) is a finite number. */
static inline bool
prim__all_finite(const double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return false;
    return true;
}

/* qsort's comparison of doubles, ascending. */
static inline int
prim__compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The p-quantile of v[0..n), n > 0, as the order statistic at floor(p (n - 1)); v is
 * sorted in place. */
static inline double
prim__quantile(double *v, size_t n, double p)
{
    qsort(v, n, sizeof(*v), prim__compare_doubles);
    return v[(size_t)floor(p * (double)(n - 1))];
}

#endif /* PRIM_PRIVATE_H */
