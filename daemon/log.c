/* SPDX-License-Identifier: MIT */
/*
 * log.c - primd's log lines (log.h). Each line goes out in one fwrite, so that lines from the
 * daemon's threads never interleave. Lines a limit left out are summed up in one, "N more like
 * this left out, the last: ...": the log says how much happened without holding all of it.
 * Lock order: limits_lock, then a limit's own (never the other way round).
 */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "log.h"

static void
write_line(const char *fmt, va_list ap)
{
    char line[PRIMD_LOG_LINE_MAX + 16];
    int n = snprintf(line, sizeof(line), "primd: ");
    int m = vsnprintf(line + n, sizeof(line) - (size_t)n, fmt, ap);
    if (m < 0)
        return;
    size_t len = strlen(line);
    while (len > 0 && line[len - 1] == '\n')
        len--;
    if (len > sizeof(line) - 2)
        len = sizeof(line) - 2;
    line[len++] = '\n';
    fwrite(line, 1, len, stderr);
}

void
primd_log(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    write_line(fmt, ap);
    va_end(ap);
}

static pthread_mutex_t limits_lock = PTHREAD_MUTEX_INITIALIZER;
static struct primd_log_limit *limits; /* every limit that has been used */

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Refills lim's bucket and takes a line from it if it can; lim->lock held. */
static bool
take(struct primd_log_limit *lim, double now)
{
    lim->tokens =
        lim->at_s == 0 ? PRIMD_LOG_BURST : lim->tokens + (now - lim->at_s) * PRIMD_LOG_PER_S;
    if (lim->tokens > PRIMD_LOG_BURST)
        lim->tokens = PRIMD_LOG_BURST;
    lim->at_s = now;
    if (lim->tokens < 1.0)
        return false;
    lim->tokens -= 1.0;
    return true;
}

/* Writes what lim left out, if anything; lim->lock held, a line taken. */
static void
say_left_out(struct primd_log_limit *lim)
{
    if (lim->left_out == 0)
        return;
    primd_log("%llu more like this left out, the last: %s", (unsigned long long)lim->left_out,
              lim->last);
    lim->left_out = 0;
}

void
primd_log_limited(struct primd_log_limit *lim, const char *fmt, ...)
{
    pthread_mutex_lock(&limits_lock);
    if (!lim->listed) {
        lim->next = limits;
        limits = lim;
        lim->listed = true;
    }
    pthread_mutex_unlock(&limits_lock);
    pthread_mutex_lock(&lim->lock);
    va_list ap;
    va_start(ap, fmt);
    if (take(lim, now_s())) {
        say_left_out(lim);
        write_line(fmt, ap);
    } else {
        vsnprintf(lim->last, sizeof(lim->last), fmt, ap);
        lim->left_out++;
    }
    va_end(ap);
    pthread_mutex_unlock(&lim->lock);
}

void
primd_log_flush(void)
{
    double now = now_s();
    pthread_mutex_lock(&limits_lock);
    for (struct primd_log_limit *lim = limits; lim != NULL; lim = lim->next) {
        pthread_mutex_lock(&lim->lock);
        if (lim->left_out > 0 && take(lim, now))
            say_left_out(lim);
        pthread_mutex_unlock(&lim->lock);
    }
    pthread_mutex_unlock(&limits_lock);
}
