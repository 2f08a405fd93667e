/* SPDX-License-Identifier: MIT */
/*
 * fuzz-proto.c - libFuzzer target for primd's message decoder: any bytes either decode into
 * a checked request or are refused with a code and a sentence; nothing crashes, leaks or
 * reads out of bounds, and an accepted id is a valid id.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "proto.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct primd_request r;
    struct primd_refusal why;
    if (primd_decode((const char *)data, size, &r, &why)) {
        if ((r.type == PRIMD_MSG_SPAWN || r.type == PRIMD_MSG_GOAL || r.type == PRIMD_MSG_DESPAWN ||
             r.type == PRIMD_MSG_STOP) &&
            !primd_valid_id(r.id))
            abort();
    } else if (why.code == NULL || why.message[0] == '\0') {
        abort();
    }
    return 0;
}
