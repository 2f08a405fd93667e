/* SPDX-License-Identifier: MIT */
/*
 * harness.c - what the tests share beyond harness.h's macros.
 */
#include <stdlib.h>
#include <sys/stat.h>

#include "harness.h"

const char *
prim_test_mocap_dir(void)
{
    static char path[4096];
    struct stat st;
    const char *env = getenv("PRIM_MOCAP");
    if (env != NULL && env[0] != '\0')
        return stat(env, &st) == 0 && S_ISDIR(st.st_mode) ? env : NULL;
    snprintf(path, sizeof(path), "%s/../shared/mocap", PRIM_SOURCE_ROOT);
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode) ? path : NULL;
}
