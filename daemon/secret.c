/* SPDX-License-Identifier: MIT */
/*
 * secret.c - random hex digits and a constant-time comparison (see secret.h).
 */
#include <errno.h>
#include <string.h>
#include <sys/random.h>

#include "secret.h"

int
primd_random_hex(char out[PRIMD_RANDOM_HEX + 1])
{
    unsigned char bits[PRIMD_RANDOM_BYTES];
    size_t got = 0;
    while (got < sizeof(bits)) {
        ssize_t n = getrandom(bits + got, sizeof(bits) - got, 0);
        if (n < 0 && errno != EINTR)
            return -1;
        if (n > 0)
            got += (size_t)n;
    }
    static const char hex[] = "0123456789abcdef";
    for (size_t i = 0; i < sizeof(bits); i++) {
        out[2 * i] = hex[bits[i] >> 4];
        out[2 * i + 1] = hex[bits[i] & 15];
    }
    out[PRIMD_RANDOM_HEX] = '\0';
    return 0;
}

bool
primd_secret_equal(const char *given, const char *expected)
{
    size_t n = strlen(given), m = strlen(expected);
    unsigned char diff = n != m;
    for (size_t i = 0; i < m; i++)
        diff |= (unsigned char)(expected[i] ^ (i < n ? given[i] : 0));
    return diff == 0;
}
