/* SPDX-License-Identifier: MIT */
/*
 * status.h - what primd's HTTP port answers besides the preview's files: GET /healthz,
 * /metrics (Prometheus text), /v1/model, /v1/model/report, /v1/server and /v1/sessions
 * (daemon/primd.md says what each holds).
 */
#ifndef PRIMD_STATUS_H
#define PRIMD_STATUS_H

#include <pthread.h>
#include <stdbool.h>

#include "config.h"
#include "prim.h"
#include "session.h"
#include "ws.h"

/* The daemon's parts the answers read, all borrowed from it. */
struct primd_status {
    const struct primd_config *cfg;
    struct primd_sessions *sessions;
    struct primd_ws *ws;
    pthread_mutex_t *model_lock;     /* held while *model is read */
    struct prim_model *const *model; /* the loaded one (a SIGHUP may replace it) */
    double started_s;                /* primd_now() at the start */
    const bool *draining;            /* atomic: SIGTERM or SIGINT came */
};

/*
 * The answer to a GET of path (ctx: a struct primd_status), as http.c's renderer: a new
 * string (free()) with *content_type and *status set; NULL for a path it does not serve (or
 * out of memory).
 */
char *primd_status_render(void *ctx, const char *path, const char **content_type, unsigned *status);

#endif /* PRIMD_STATUS_H */
