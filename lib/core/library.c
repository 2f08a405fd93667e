/* SPDX-License-Identifier: MIT */
/*
 * library.c - what the library says of itself (prim_version) and the one way to give back
 * what it allocated for a caller (prim_free): a program linked against the shared library
 * may use another C runtime's free(), so arrays and strings go back here.
 */
#include <stdlib.h>

#include "prim.h"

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
