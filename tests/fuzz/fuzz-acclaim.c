/* SPDX-License-Identifier: MIT */
/*
 * fuzz-acclaim.c - libFuzzer target for the Acclaim ASF/AMC importer.
 *
 * Input format: the ASF text, one NUL byte, then the AMC text; an input without a NUL byte
 * is an ASF with an empty AMC (so the plain ASF and AMC files of tests/data replay as
 * ASF-only inputs). The corpus in tests/fuzz/corpus/acclaim is in this format. A take that
 * loads is also run through forward kinematics, whose results must be finite.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "kinematics.h"
#include "take.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *text = (const char *)data;
    const char *nul = size ? memchr(text, '\0', size) : NULL;
    size_t asf_len = nul ? (size_t)(nul - text) : size;
    const char *amc = nul ? nul + 1 : text + size;
    size_t amc_len = size - asf_len - (nul ? 1 : 0);

    struct prim_take *take = NULL;
    struct prim_error err;
    if (prim__acclaim_parse("fuzz.asf", text, asf_len, "fuzz.amc", amc, amc_len, &take, &err) != 0)
        return 0;
    size_t n = take->n_joints;
    double *rot = malloc(n * 4 * sizeof(double));
    double *pos = malloc(n * 3 * sizeof(double));
    double *end = malloc(n * 3 * sizeof(double));
    if (rot && pos && end) {
        for (size_t f = 0; f < take->n_frames && f < 16; f++) {
            prim__take_fk(take, f, rot, pos, end);
            for (size_t i = 0; i < n * 3; i++)
                if (!isfinite(pos[i]) || !isfinite(end[i]))
                    abort();
        }
    }
    free(end);
    free(pos);
    free(rot);
    prim_take_free(take);
    return 0;
}
