/* SPDX-License-Identifier: MIT */
/*
 * access.h - which pages may open the stream (Origin) and which names a request may reach
 * primd by (Host), for both ports. Pure functions of the configuration: any thread.
 */
#ifndef PRIMD_ACCESS_H
#define PRIMD_ACCESS_H

#include <stdbool.h>
#include <stddef.h>

#include "config.h"

/* The origins allowed when no --origin is given: the HTTP port's own pages. */
#define PRIMD_DEFAULT_ORIGINS 4

/*
 * Writes the origins of the HTTP port's own pages (http://localhost:PORT, http://127.0.0.1:PORT,
 * http://[::1]:PORT and the bind address unless it is a wildcard) into out; returns how many
 * (0 without an HTTP port).
 */
size_t primd_access_default_origins(const struct primd_config *cfg,
                                    char out[PRIMD_DEFAULT_ORIGINS][80]);

/*
 * Whether a WebSocket handshake with this Origin header (NULL: none) may go on. With --origin,
 * the list (exact match; "*" is any page); without, the default origins. A handshake without
 * an Origin is not a browser's, so no page is behind it: allowed unless a list was given.
 */
bool primd_access_origin(const struct primd_config *cfg, const char *origin);

/*
 * Whether a request with this Host header (NULL: none, no browser's) may be answered: its name
 * must be localhost, an IP address, or the host of an --origin. DNS rebinding points a name of
 * the attacker's at primd; it can never make the Host an address. The port is not looked at:
 * rebinding does not change it, and a port mapped in front of primd (a container's, a TCP
 * relay's) changes it for every honest client.
 */
bool primd_access_host(const struct primd_config *cfg, const char *host);

#endif /* PRIMD_ACCESS_H */
