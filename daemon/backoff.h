/* SPDX-License-Identifier: MIT */
/*
 * backoff.h - wrong tokens cost an address more each time: after its n-th wrong token in a row,
 * every hello from that address (address.h's groups) is refused unread for first_s * 2^(n-1)
 * seconds, max_s at most; a right token forgets its failures, and so do max_s * FORGET_AFTER
 * seconds without one. So a token cannot be guessed at the rate hellos can be sent, while a
 * typo costs its user a second. The table holds a bounded number of addresses: when it is
 * full, the one whose refusal ended longest ago is forgotten.
 *
 * Threads: the service thread alone (ws.c).
 */
#ifndef PRIMD_BACKOFF_H
#define PRIMD_BACKOFF_H

#include <stddef.h>

struct primd_backoff;

/* A table of slots addresses, refusing first_s after the first failure, up to max_s (both s,
 * 0 <= first_s <= max_s; first_s 0: no refusal). NULL when out of memory. */
struct primd_backoff *primd_backoff_new(size_t slots, double first_s, double max_s);
void primd_backoff_free(struct primd_backoff *b);

/* Seconds address group is still refused at now_s (0: its hello may be looked at). A refused
 * hello is counted, for the next primd_backoff_failed to report. */
double primd_backoff_refused(struct primd_backoff *b, const char *group, double now_s);

/* A wrong token from group at now_s. Returns the seconds it is refused from now, with *in_row
 * its failures in a row and *refused the hellos refused unread since the last failure. */
double primd_backoff_failed(struct primd_backoff *b, const char *group, double now_s,
                            unsigned *in_row, unsigned *refused);

/* A right token from group: its failures are forgotten. */
void primd_backoff_passed(struct primd_backoff *b, const char *group);

#endif /* PRIMD_BACKOFF_H */
