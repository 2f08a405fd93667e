/* SPDX-License-Identifier: MIT */
/*
 * backoff.c - refusals that grow with an address's wrong tokens (see backoff.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "address.h"
#include "backoff.h"

/* Failures are forgotten this many longest refusals after the last one ended. */
#define FORGET_AFTER 10.0

struct slot {
    char group[PRIMD_ADDRESS_MAX]; /* "" = free */
    unsigned failures, refused;    /* wrong tokens in a row; hellos refused since the last */
    double until_s;                /* refused until then */
};

struct primd_backoff {
    struct slot *slots;
    size_t n;
    double first_s, max_s;
};

struct primd_backoff *
primd_backoff_new(size_t slots, double first_s, double max_s)
{
    struct primd_backoff *b = calloc(1, sizeof(*b));
    if (b == NULL)
        return NULL;
    b->slots = calloc(slots, sizeof(*b->slots));
    if (b->slots == NULL) {
        free(b);
        return NULL;
    }
    b->n = slots;
    b->first_s = first_s;
    b->max_s = max_s;
    return b;
}

void
primd_backoff_free(struct primd_backoff *b)
{
    if (b == NULL)
        return;
    free(b->slots);
    free(b);
}

static struct slot *
find(struct primd_backoff *b, const char *group)
{
    for (size_t i = 0; i < b->n; i++)
        if (b->slots[i].group[0] != '\0' && strcmp(b->slots[i].group, group) == 0)
            return &b->slots[i];
    return NULL;
}

double
primd_backoff_refused(struct primd_backoff *b, const char *group, double now_s)
{
    struct slot *e = find(b, group);
    if (e == NULL || now_s >= e->until_s)
        return 0.0;
    e->refused++;
    return e->until_s - now_s;
}

double
primd_backoff_failed(struct primd_backoff *b, const char *group, double now_s, unsigned *in_row,
                     unsigned *refused)
{
    struct slot *e = find(b, group);
    if (e == NULL) {
        /* A free slot, else the one whose refusal ended longest ago. */
        e = &b->slots[0];
        for (size_t i = 0; i < b->n && e->group[0] != '\0'; i++)
            if (b->slots[i].group[0] == '\0' || b->slots[i].until_s < e->until_s)
                e = &b->slots[i];
        memset(e, 0, sizeof(*e));
        strncpy(e->group, group, sizeof(e->group) - 1);
    } else if (now_s - e->until_s > FORGET_AFTER * b->max_s) {
        e->failures = 0;
    }
    if (e->failures < 64)
        e->failures++;
    double wait = fmin(b->max_s, b->first_s * ldexp(1.0, (int)e->failures - 1));
    e->until_s = now_s + wait;
    *in_row = e->failures;
    *refused = e->refused;
    e->refused = 0;
    return wait;
}

void
primd_backoff_passed(struct primd_backoff *b, const char *group)
{
    struct slot *e = find(b, group);
    if (e != NULL)
        memset(e, 0, sizeof(*e));
}
