/* SPDX-License-Identifier: MIT */
/*
 * ws.h - the WebSocket side of primd (libwebsockets): connections, protocol v1 messages,
 * frames to viewers. One thread, the one that calls primd_ws_run(), makes every lws call;
 * the workers wake it through primd_ws_wake() (lws_cancel_service, the one call that is
 * safe from other threads).
 */
#ifndef PRIMD_WS_H
#define PRIMD_WS_H

#include <stdbool.h>
#include <stdint.h>

#include "config.h"
#include "session.h"

struct primd_ws;

/* Counters for /metrics (read from the HTTP thread: atomics). */
struct primd_ws_counters {
    uint64_t viewers, connections;
    uint64_t connections_refused; /* over their address's share, before the handshake */
    uint64_t handshakes_refused;  /* another path, Host or Origin: answered 404 or 403 */
    uint64_t frames_sent, frames_dropped;
    uint64_t read_pauses; /* connections over their message budget, not read for a while */
    uint64_t errors[24];  /* by primd_ws_error_codes[] */
};

extern const char *const primd_ws_error_codes[24]; /* NULL-terminated */

/* Listens on cfg->bind_address, port cfg->ws_port. Returns 0 or -1 with err. */
int primd_ws_start(const struct primd_config *cfg, struct primd_sessions *sessions,
                   struct primd_ws **out, char err[256]);

/* Serves until primd_ws_stop() is called (from a signal handler too: it only sets a flag and
 * wakes the loop); then says goodbye to every viewer (1001) and returns. */
void primd_ws_run(struct primd_ws *ws);
void primd_ws_stop(struct primd_ws *ws);
void primd_ws_wake(void *ws);

/* Frees everything; after primd_ws_run() has returned. */
void primd_ws_free(struct primd_ws *ws);

const struct primd_ws_counters *primd_ws_counters(const struct primd_ws *ws);

#endif /* PRIMD_WS_H */
