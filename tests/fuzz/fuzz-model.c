/* SPDX-License-Identifier: MIT */
/*
 * fuzz-model.c - libFuzzer target for the model file loader: any bytes either load into a
 * model or are rejected with a message; nothing crashes, leaks or reads out of bounds.
 */
#include <stddef.h>
#include <stdint.h>

#include "model.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct prim_model *m = NULL;
    struct prim_error err;
    if (prim__model_parse("fuzz.json", (const char *)data, size, &m, &err) == 0)
        prim_model_unref(m);
    return 0;
}
