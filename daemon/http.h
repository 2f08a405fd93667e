/* SPDX-License-Identifier: MIT */
/*
 * http.h - primd's HTTP server: health, metrics, the model and the sessions as dynamic
 * content supplied by the caller, and the preview client as static files from the web root.
 * The only user of libmicrohttpd, which runs one internal thread (the "HTTP thread") for all
 * connections; this layer never touches daemon state, it asks the render callback.
 *
 * Routes (GET and HEAD only; anything else is 405 with "Allow: GET, HEAD"):
 *   /healthz, /metrics, /v1 and everything under /v1/   the render callback
 *   anything else                                       a file under cfg->web_root
 *                                                       ("/" and ".../" mean index.html)
 * With cfg->token set, /v1 and /v1/... need "Authorization: Bearer <token>" (401 otherwise,
 * checked before the callback is asked); /healthz, /metrics and the static files stay open.
 */
#ifndef PRIMD_HTTP_H
#define PRIMD_HTTP_H

#include "config.h"

struct primd_http;

/*
 * Renders the dynamic path (decoded, without the query string: "/healthz", "/metrics",
 * "/v1/model", "/v1/sessions", or any other "/v1..." path). Returns the body as malloc'd,
 * NUL-terminated text, taken by the HTTP layer (which frees it with free()), or NULL for 404.
 * *content_type (static storage; default "application/json") and *status (default 200) may be
 * written. Called on the HTTP thread, one call at a time; the callee locks what it reads.
 */
typedef char *(*primd_http_render)(void *ctx, const char *path, const char **content_type,
                                   unsigned *status);

/*
 * Starts serving on cfg->bind_address, port cfg->http_port. With http_port 0 nothing is
 * started: returns 0 with *out NULL. cfg is copied from (web root, token, limits, verbose);
 * ctx is borrowed until primd_http_stop. Returns 0 with *out set, or -1 with err holding one
 * line ("http: cannot listen on 127.0.0.1:8080: Address already in use"). Call it with the
 * signals the daemon handles blocked: the HTTP thread inherits the signal mask.
 */
int primd_http_start(const struct primd_config *cfg, primd_http_render render, void *ctx,
                     struct primd_http **out, char err[256]);

/*
 * Stops listening, waits for the HTTP thread (an in-flight render call finishes first) and
 * frees h. After it returns the callback is never called again. NULL is a no-op.
 */
void primd_http_stop(struct primd_http *h);

#endif /* PRIMD_HTTP_H */
