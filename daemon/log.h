/* SPDX-License-Identifier: MIT */
/*
 * log.h - primd's log: one line an event on stderr, each written whole ("primd: ..."), and a
 * rate limit for the lines a client can cause, so that no client can flood the log.
 */
#ifndef PRIMD_LOG_H
#define PRIMD_LOG_H

#include <pthread.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>

#define PRIMD_PRINTF_LIKE(fmt, args) __attribute__((format(printf, fmt, args)))

/*
 * One kind of line a client can cause: a bucket of PRIMD_LOG_BURST lines refilled at
 * PRIMD_LOG_PER_S a second. Lines over it are not written: the newest is kept, and the next
 * line of the kind, or primd_log_flush() once the bucket allows it, says how many were left
 * out and what the last was. Initialize with PRIMD_LOG_LIMIT_INIT; any thread.
 */
#define PRIMD_LOG_BURST 20
#define PRIMD_LOG_PER_S 5.0
#define PRIMD_LOG_LINE_MAX 1024
struct primd_log_limit {
    pthread_mutex_t lock;
    double tokens, at_s; /* at_s = 0: never used (a full bucket) */
    uint64_t left_out;   /* lines since the last one written */
    bool listed;         /* known to primd_log_flush() */
    struct primd_log_limit *next;
    char last[PRIMD_LOG_LINE_MAX]; /* the newest line left out, when left_out > 0 */
};
#define PRIMD_LOG_LIMIT_INIT                                                                       \
    {                                                                                              \
        PTHREAD_MUTEX_INITIALIZER, 0, 0, 0, false, NULL, ""                                        \
    }

/* Writes "primd: " and the formatted line, with its newline, in one write. */
PRIMD_PRINTF_LIKE(1, 2) void primd_log(const char *fmt, ...);

/* As primd_log, within lim's rate: else kept and counted, for lim's next line to say. */
PRIMD_PRINTF_LIKE(2, 3) void primd_log_limited(struct primd_log_limit *lim, const char *fmt, ...);

/* Says what every limit left out, where its bucket allows a line: so a flood that has ended
 * is reported without waiting for the next line of its kind. Call it now and then. */
void primd_log_flush(void);

#endif /* PRIMD_LOG_H */
