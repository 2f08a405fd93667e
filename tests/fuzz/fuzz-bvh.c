/* SPDX-License-Identifier: MIT */
/*
 * fuzz-bvh.c - libFuzzer target for the BVH parser: any bytes must give either a take that
 * passes the take invariants (and survives forward kinematics of its frames) or an error
 * with a NUL-terminated sentence, without crashing, leaking or taking long.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "kinematics.h"
#include "take.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct prim_take *take = NULL;
    struct prim_error err;
    memset(&err, 0x55, sizeof(err));
    int rc = prim__bvh_parse("fuzz.bvh", (const char *)data, size, &take, &err);
    if (rc != 0) {
        if (take != NULL || memchr(err.text, '\0', sizeof(err.text)) == NULL || err.text[0] == 0)
            abort();
        return 0;
    }
    if (prim__take_validate(take, NULL) != 0)
        abort();
    size_t n = take->n_joints;
    double *rot = malloc(n * 4 * sizeof(double));
    double *pos = malloc(n * 3 * sizeof(double));
    double *end = malloc(n * 3 * sizeof(double));
    if (rot != NULL && pos != NULL && end != NULL)
        for (size_t f = 0; f < take->n_frames && f < 64; f++)
            prim__take_fk(take, f, rot, pos, end);
    free(rot);
    free(pos);
    free(end);
    prim_take_free(take);
    return 0;
}
