/* SPDX-License-Identifier: MIT */
/*
 * error.c - status strings, struct prim_error, and checked allocation.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "private.h"

const char *
prim_strerror(int status)
{
    switch (status) {
    case PRIM_OK:
        return "success";
    case PRIM_ENOMEM:
        return "out of memory";
    case PRIM_EINVAL:
        return "invalid argument";
    case PRIM_EIO:
        return "input/output error";
    case PRIM_EFORMAT:
        return "malformed input";
    case PRIM_ENUMERIC:
        return "not a finite number, or a numeric solve failed";
    case PRIM_ERANGE:
        return "value out of range";
    case PRIM_EVERSION:
        return "unsupported version";
    }
    return "unknown status";
}

int
prim__error(struct prim_error *err, int status, const char *path, long line, const char *fmt,
            ...)
{
    if (err == NULL)
        return status;
    snprintf(err->path, sizeof(err->path), "%s", path ? path : "");
    err->line = line;
    err->column = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->text, sizeof(err->text), fmt, ap);
    va_end(ap);
    return status;
}

void
prim__error_begin(struct prim_error *err)
{
    if (err != NULL)
        memset(err, 0, sizeof(*err));
}

int
prim__error_done(struct prim_error *err, int rc, const char *path)
{
    if (rc != 0 && err != NULL && err->text[0] == '\0')
        prim__error(err, rc, path, 0, "%s", prim_strerror(rc));
    return rc;
}

void *
prim__calloc(size_t count, size_t size)
{
    if (count == 0 || size == 0)
        return calloc(1, 1);
    return calloc(count, size);
}

void *
prim__reallocarray(void *ptr, size_t count, size_t size)
{
    if (size != 0 && count > SIZE_MAX / size)
        return NULL;
    size_t bytes = count * size;
    return realloc(ptr, bytes ? bytes : 1);
}

void *
prim__calloc2(size_t rows, size_t cols, size_t size)
{
    if (cols != 0 && rows > SIZE_MAX / cols)
        return NULL;
    return prim__calloc(rows * cols, size);
}

void *
prim__reallocarray2(void *ptr, size_t rows, size_t cols, size_t size)
{
    if (cols != 0 && rows > SIZE_MAX / cols)
        return NULL;
    return prim__reallocarray(ptr, rows * cols, size);
}

char *
prim__strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *copy = malloc(n);
    if (copy != NULL)
        memcpy(copy, s, n);
    return copy;
}

int
prim__file_read(const char *path, char **text, size_t *len, struct prim_error *err)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return prim__error(err, PRIM_EIO, path, 0, "cannot open: %s", strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    int rc = 0;
    if (buf == NULL) {
        rc = PRIM_ENOMEM;
        goto out;
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (cap >= PRIM__FILE_MAX) {
                rc = prim__error(err, PRIM_ERANGE, path, 0, "file is larger than %zu bytes",
                                 PRIM__FILE_MAX);
                goto out;
            }
            char *grown = realloc(buf, cap * 2);
            if (grown == NULL) {
                rc = PRIM_ENOMEM;
                goto out;
            }
            buf = grown;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) {
            if (ferror(f))
                rc = prim__error(err, PRIM_EIO, path, 0, "cannot read: %s", strerror(errno));
            break;
        }
    }
out:
    fclose(f);
    if (rc != 0) {
        free(buf);
        return rc;
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    return 0;
}
