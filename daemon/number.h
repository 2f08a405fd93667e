/* SPDX-License-Identifier: MIT */
/*
 * number.h - float32 values as JSON numbers, the way printf's "%.9g" writes them, fast.
 *
 * A JSON frame of 100 agents holds thousands of them, and with snprintf encoding it took as
 * long as a tick of a thousand agents (tests/bench/README.md). Nine significant digits bring
 * any float32 back to itself.
 */
#ifndef PRIMD_NUMBER_H
#define PRIMD_NUMBER_H

#include <stddef.h>

/* The longest text primd_format_f32 writes, its NUL included ("-1.17549435e-38"). */
#define PRIMD_F32_TEXT_MAX 16

/*
 * Writes v (finite) as snprintf(out, PRIMD_F32_TEXT_MAX, "%.9g", (double)v) does, byte for
 * byte, with its NUL; returns its length. Values from 1e-19 up to 1e9 are converted with
 * integer arithmetic, exactly rounded (half to even, as glibc does); others by snprintf.
 */
size_t primd_format_f32(char out[PRIMD_F32_TEXT_MAX], float v);

#endif /* PRIMD_NUMBER_H */
