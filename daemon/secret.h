/* SPDX-License-Identifier: MIT */
/*
 * secret.h - what must not be guessed: random hex digits from the kernel (getrandom(), for
 * session ids and their secrets) and a comparison whose time does not depend on where two
 * strings differ (for the token and the secrets), so that neither can be found a byte at a
 * time. Pure functions, any thread.
 */
#ifndef PRIMD_SECRET_H
#define PRIMD_SECRET_H

#include <stdbool.h>
#include <stddef.h>

/* Bits of randomness in a session id and in a session's secret: 32 hexadecimal digits. */
#define PRIMD_RANDOM_BYTES 16
#define PRIMD_RANDOM_HEX (2 * PRIMD_RANDOM_BYTES)

/* Writes PRIMD_RANDOM_HEX lowercase hex digits of fresh random bits and a NUL to out.
 * Returns 0, or -1 when the kernel gives none (out is then unwritten). */
int primd_random_hex(char out[PRIMD_RANDOM_HEX + 1]);

/* Whether given equals expected, in a time that depends on their lengths only. */
bool primd_secret_equal(const char *given, const char *expected);

#endif /* PRIMD_SECRET_H */
