/* SPDX-License-Identifier: MIT */
/*
 * library.c - what the library says of itself (prim_version), the one way to give back
 * what it allocated for a caller (prim_free): a program linked against the shared library
 * may use another C runtime's free(), so arrays and strings go back here; and the reading of
 * options structs of any size (prim__options_read).
 */
#include <stdlib.h>
#include <string.h>

#include "prim.h"
#include "private.h"

const char *
prim_version(void)
{
    return PRIM_VERSION; /* as this library was built */
}

void
prim_free(void *p)
{
    free(p);
}

int
prim__options_read(void *out, size_t out_size, const void *in, size_t first_size)
{
    size_t size;
    memcpy(&size, in, sizeof(size));
    if (size < first_size)
        return PRIM_EINVAL;
    memset(out, 0, out_size);
    memcpy(out, in, size < out_size ? size : out_size);
    memcpy(out, &out_size, sizeof(out_size));
    return 0;
}
