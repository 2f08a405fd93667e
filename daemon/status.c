/* SPDX-License-Identifier: MIT */
/*
 * status.c - what primd's HTTP port answers besides the preview's files (status.h): health,
 * Prometheus metrics, the loaded model and its report, the stream's address, the sessions.
 * Called from libmicrohttpd's threads; reads the sessions and counters as they run.
 */
#include <jansson.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "proto.h"
#include "status.h"

struct listing {
    json_t *sessions;
    bool ids; /* the sessions' ids too (never their secrets) */
    size_t agents, viewers, n;
    double now;
};

static void
list_session(struct primd_session *ss, void *ctx)
{
    struct listing *l = ctx;
    size_t agents = primd_session_agents(ss), viewers = primd_session_viewers(ss);
    l->agents += agents;
    l->viewers += viewers;
    l->n++;
    if (l->sessions == NULL)
        return;
    json_t *entry = json_pack("{s:i, s:I, s:I, s:f}", "rate_hz", primd_session_rate(ss), "agents",
                              (json_int_t)agents, "viewers", (json_int_t)viewers, "age_s",
                              primd_session_age_s(ss, l->now));
    if (entry != NULL && l->ids)
        json_object_set_new(entry, "id", json_string(primd_session_id(ss)));
    json_array_append_new(l->sessions, entry);
}

static char *
dump(json_t *doc)
{
    char *text = json_dumps(doc, JSON_COMPACT);
    json_decref(doc);
    return text;
}

static char *
metrics(const struct primd_status *d)
{
    struct listing l = {NULL, false, 0, 0, 0, primd_now()};
    primd_sessions_each(d->sessions, list_session, &l);
    const struct primd_ws_counters *w = primd_ws_counters(d->ws);
    const struct primd_counters *c = &d->sessions->counters;
    size_t cap = 8192, len = 0;
    char *out = malloc(cap);
    if (out == NULL)
        return NULL;
#define PUT(...) len += (size_t)snprintf(out + len, len < cap ? cap - len : 0, __VA_ARGS__)
    PUT("# TYPE primd_sessions gauge\nprimd_sessions %zu\n", l.n);
    PUT("# TYPE primd_agents gauge\nprimd_agents %zu\n", l.agents);
    PUT("# TYPE primd_viewers gauge\nprimd_viewers %zu\n", l.viewers);
    /* The counters the WebSocket side and the sessions keep, read as they run. */
    const struct {
        const char *name, *type;
        const uint64_t *value;
    } counters[] = {
        {"primd_connections", "gauge", &w->connections},
        {"primd_connections_refused_total", "counter", &w->connections_refused},
        {"primd_handshakes_refused_total", "counter", &w->handshakes_refused},
        {"primd_frames_published_total", "counter", &c->frames_published},
        {"primd_frames_sent_total", "counter", &w->frames_sent},
        {"primd_frames_dropped_total", "counter", &w->frames_dropped},
        {"primd_read_pauses_total", "counter", &w->read_pauses},
        {"primd_tick_overruns_total", "counter", &c->tick_overruns},
    };
    for (size_t i = 0; i < sizeof(counters) / sizeof(counters[0]); i++)
        PUT("# TYPE %s %s\n%s %llu\n", counters[i].name, counters[i].type, counters[i].name,
            (unsigned long long)__atomic_load_n(counters[i].value, __ATOMIC_RELAXED));
    PUT("# TYPE primd_errors_total counter\n");
    for (int i = 0; primd_ws_error_codes[i] != NULL; i++)
        PUT("primd_errors_total{code=\"%s\"} %llu\n", primd_ws_error_codes[i],
            (unsigned long long)__atomic_load_n(&w->errors[i], __ATOMIC_RELAXED));
    static const char *const le[PRIMD_LAG_BUCKETS] = {"0.0005", "0.001", "0.002", "0.005", "0.01",
                                                      "0.02",   "0.05",  "0.1",   "0.25",  "+Inf"};
    const struct primd_lag_histogram *hist[2] = {&c->tick_lag, &c->release_lag};
    static const char *const name[2] = {"primd_tick_lag_seconds",
                                        "primd_frame_release_lag_seconds"};
    for (int k = 0; k < 2; k++) {
        PUT("# TYPE %s histogram\n", name[k]);
        uint64_t cumulative = 0;
        for (int b = 0; b < PRIMD_LAG_BUCKETS; b++) {
            cumulative += __atomic_load_n(&hist[k]->buckets[b], __ATOMIC_RELAXED);
            PUT("%s_bucket{le=\"%s\"} %llu\n", name[k], le[b], (unsigned long long)cumulative);
        }
        PUT("%s_sum %.6f\n%s_count %llu\n", name[k],
            1e-9 * (double)__atomic_load_n(&hist[k]->sum_ns, __ATOMIC_RELAXED), name[k],
            (unsigned long long)__atomic_load_n(&hist[k]->count, __ATOMIC_RELAXED));
    }
#undef PUT
    if (len >= cap) { /* cannot happen with 24 codes; say so rather than truncate */
        free(out);
        return NULL;
    }
    return out;
}

static char *
model_summary(const struct primd_status *d)
{
    pthread_mutex_lock(d->model_lock);
    char *text = primd_encode_model(*d->model, d->cfg->model_path);
    pthread_mutex_unlock(d->model_lock);
    return text;
}

/* The loaded model's training report as its file holds it; NULL (404) when it has none. */
static char *
model_report(const struct primd_status *d)
{
    pthread_mutex_lock(d->model_lock);
    const char *report = prim_model_report_json(*d->model);
    char *text = report != NULL ? strdup(report) : NULL;
    pthread_mutex_unlock(d->model_lock);
    return text;
}

/* What a page served over HTTP needs to open the stream, which is on another port. */
static char *
server_summary(const struct primd_status *d)
{
    return dump(json_pack("{s:i, s:i, s:s, s:s, s:i, s:b}", "protocol", 1, "ws_port",
                          d->cfg->ws_port, "ws_path", "/v1/stream", "subprotocol", "prim.v1",
                          "rate_hz", d->cfg->rate_hz, "token_required", d->cfg->token[0] != '\0'));
}

char *
primd_status_render(void *ctx, const char *path, const char **content_type, unsigned *status)
{
    const struct primd_status *d = ctx;
    *status = 200;
    *content_type = "application/json";
    if (strcmp(path, "/healthz") == 0) {
        struct listing l = {NULL, false, 0, 0, 0, primd_now()};
        primd_sessions_each(d->sessions, list_session, &l);
        bool draining = __atomic_load_n(d->draining, __ATOMIC_ACQUIRE);
        if (draining)
            *status = 503;
        return dump(json_pack("{s:s, s:I, s:I, s:I, s:s, s:f}", "status",
                              draining ? "draining" : "ok", "sessions", (json_int_t)l.n, "agents",
                              (json_int_t)l.agents, "viewers", (json_int_t)l.viewers, "model",
                              d->cfg->model_path, "uptime_s", l.now - d->started_s));
    }
    if (strcmp(path, "/metrics") == 0) {
        *content_type = "text/plain; version=0.0.4";
        return metrics(d);
    }
    if (strcmp(path, "/v1/model") == 0)
        return model_summary(d);
    if (strcmp(path, "/v1/model/report") == 0)
        return model_report(d);
    if (strcmp(path, "/v1/server") == 0)
        return server_summary(d);
    if (strcmp(path, "/v1/sessions") == 0) {
        /* Ids only to whom has the token (http.c asked for it): an id is half of what joining
         * a session takes, and a list of them tells anyone what there is to take. */
        struct listing l = {json_array(), d->cfg->token[0] != '\0', 0, 0, 0, primd_now()};
        primd_sessions_each(d->sessions, list_session, &l);
        return dump(json_pack("{s:o}", "sessions", l.sessions));
    }
    return NULL;
}
