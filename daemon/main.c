/* SPDX-License-Identifier: MIT */
/*
 * main.c - primd: the pose-streaming daemon (daemon/primd.md is its manual).
 *
 * Threads: this one serves WebSocket (ws.c, every lws call); the workers tick the
 * sessions (session.c); libmicrohttpd has its own (http.c); a signal thread waits for
 * SIGTERM and SIGINT (drain, exit 0) and SIGHUP (reload the model: a bad file keeps the
 * old one; sessions keep the model they began with, new ones get the new). systemd hears
 * READY, RELOADING and STOPPING over $NOTIFY_SOCKET when it is set.
 */
#include <errno.h>
#include <fcntl.h>
#include <jansson.h>
#include <pthread.h>
#include <signal.h>
#include <stddef.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "access.h"
#include "config.h"
#include "http.h"
#include "prim.h"
#include "proto.h"
#include "session.h"
#include "ws.h"

struct daemon {
    struct primd_config cfg;
    struct primd_sessions sessions;
    struct primd_ws *ws;
    struct primd_http *http;
    pthread_mutex_t model_lock; /* model and model_path for /v1/model */
    struct prim_model *model;
    double started_s;
    bool draining; /* atomic: set when SIGTERM or SIGINT came */
};

static void
say(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("primd: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

/* systemd's notify protocol, without libsystemd: one datagram to $NOTIFY_SOCKET. */
static void
notify(const char *state)
{
    const char *path = getenv("NOTIFY_SOCKET");
    if (path == NULL || path[0] == '\0')
        return;
    struct sockaddr_un addr = {.sun_family = AF_UNIX};
    size_t len = strlen(path);
    if (len >= sizeof(addr.sun_path))
        return;
    memcpy(addr.sun_path, path, len);
    if (addr.sun_path[0] == '@') /* an abstract socket */
        addr.sun_path[0] = '\0';
    int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return;
    sendto(fd, state, strlen(state), 0, (struct sockaddr *)&addr,
           (socklen_t)(offsetof(struct sockaddr_un, sun_path) + len));
    close(fd);
}

/* ---- HTTP content ---------------------------------------------------------------------- */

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
metrics(struct daemon *d)
{
    struct listing l = {NULL, false, 0, 0, 0, primd_now()};
    primd_sessions_each(&d->sessions, list_session, &l);
    const struct primd_ws_counters *w = primd_ws_counters(d->ws);
    const struct primd_counters *c = &d->sessions.counters;
    size_t cap = 8192, len = 0;
    char *out = malloc(cap);
    if (out == NULL)
        return NULL;
#define PUT(...) len += (size_t)snprintf(out + len, len < cap ? cap - len : 0, __VA_ARGS__)
    PUT("# TYPE primd_sessions gauge\nprimd_sessions %zu\n", l.n);
    PUT("# TYPE primd_agents gauge\nprimd_agents %zu\n", l.agents);
    PUT("# TYPE primd_viewers gauge\nprimd_viewers %zu\n", l.viewers);
    PUT("# TYPE primd_connections gauge\nprimd_connections %llu\n",
        (unsigned long long)__atomic_load_n(&w->connections, __ATOMIC_RELAXED));
    PUT("# TYPE primd_connections_refused_total counter\nprimd_connections_refused_total %llu\n",
        (unsigned long long)__atomic_load_n(&w->connections_refused, __ATOMIC_RELAXED));
    PUT("# TYPE primd_handshakes_refused_total counter\nprimd_handshakes_refused_total %llu\n",
        (unsigned long long)__atomic_load_n(&w->handshakes_refused, __ATOMIC_RELAXED));
    PUT("# TYPE primd_frames_published_total counter\nprimd_frames_published_total %llu\n",
        (unsigned long long)__atomic_load_n(&c->frames_published, __ATOMIC_RELAXED));
    PUT("# TYPE primd_frames_sent_total counter\nprimd_frames_sent_total %llu\n",
        (unsigned long long)__atomic_load_n(&w->frames_sent, __ATOMIC_RELAXED));
    PUT("# TYPE primd_frames_dropped_total counter\nprimd_frames_dropped_total %llu\n",
        (unsigned long long)__atomic_load_n(&w->frames_dropped, __ATOMIC_RELAXED));
    PUT("# TYPE primd_read_pauses_total counter\nprimd_read_pauses_total %llu\n",
        (unsigned long long)__atomic_load_n(&w->read_pauses, __ATOMIC_RELAXED));
    PUT("# TYPE primd_tick_overruns_total counter\nprimd_tick_overruns_total %llu\n",
        (unsigned long long)__atomic_load_n(&c->tick_overruns, __ATOMIC_RELAXED));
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
model_summary(struct daemon *d)
{
    pthread_mutex_lock(&d->model_lock);
    char *text = primd_encode_model(d->model, d->cfg.model_path);
    pthread_mutex_unlock(&d->model_lock);
    return text;
}

/* The loaded model's training report as its file holds it; NULL (404) when it has none. */
static char *
model_report(struct daemon *d)
{
    pthread_mutex_lock(&d->model_lock);
    const char *report = prim_model_report_json(d->model);
    char *text = report != NULL ? strdup(report) : NULL;
    pthread_mutex_unlock(&d->model_lock);
    return text;
}

/* What a page served over HTTP needs to open the stream, which is on another port. */
static char *
server_summary(const struct daemon *d)
{
    return dump(json_pack("{s:i, s:i, s:s, s:s, s:i, s:b}", "protocol", 1, "ws_port",
                          d->cfg.ws_port, "ws_path", "/v1/stream", "subprotocol", "prim.v1",
                          "rate_hz", d->cfg.rate_hz, "token_required", d->cfg.token[0] != '\0'));
}

static char *
render(void *ctx, const char *path, const char **content_type, unsigned *status)
{
    struct daemon *d = ctx;
    *status = 200;
    *content_type = "application/json";
    if (strcmp(path, "/healthz") == 0) {
        struct listing l = {NULL, false, 0, 0, 0, primd_now()};
        primd_sessions_each(&d->sessions, list_session, &l);
        bool draining = __atomic_load_n(&d->draining, __ATOMIC_ACQUIRE);
        if (draining)
            *status = 503;
        return dump(json_pack("{s:s, s:I, s:I, s:I, s:s, s:f}", "status",
                              draining ? "draining" : "ok", "sessions", (json_int_t)l.n, "agents",
                              (json_int_t)l.agents, "viewers", (json_int_t)l.viewers, "model",
                              d->cfg.model_path, "uptime_s", l.now - d->started_s));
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
        struct listing l = {json_array(), d->cfg.token[0] != '\0', 0, 0, 0, primd_now()};
        primd_sessions_each(&d->sessions, list_session, &l);
        return dump(json_pack("{s:o}", "sessions", l.sessions));
    }
    return NULL;
}

/* ---- The model file -------------------------------------------------------------------- */

/* The shipped model is 2.5 MB; a file a hundred times larger is not a model. */
#define MODEL_MAX_BYTES (256L << 20)

/*
 * prim_model_load() reads whatever the path names, so a FIFO would block the caller for ever
 * (at start, or the signal thread on SIGHUP, after which SIGTERM is not heard) and a device
 * such as /dev/zero would be read without end. The path is looked at first without blocking
 * (O_NONBLOCK makes open() of a FIFO return at once): it must be a regular file under the cap.
 */
static int
load_model(const char *path, struct prim_model **out, struct prim_error *err)
{
    memset(err, 0, sizeof(*err));
    snprintf(err->path, sizeof(err->path), "%s", path);
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err->text, sizeof(err->text), "%s", strerror(errno));
        return PRIM_EIO;
    }
    struct stat st;
    int rc = fstat(fd, &st);
    close(fd);
    if (rc != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err->text, sizeof(err->text), "not a regular file");
        return PRIM_EIO;
    }
    if (st.st_size > MODEL_MAX_BYTES) {
        snprintf(err->text, sizeof(err->text), "%lld bytes, more than a model's %ld",
                 (long long)st.st_size, MODEL_MAX_BYTES);
        return PRIM_EIO;
    }
    return prim_model_load(path, out, err);
}

/* ---- Signals --------------------------------------------------------------------------- */

static void
reload(struct daemon *d)
{
    notify("RELOADING=1");
    struct prim_model *m;
    struct prim_error err;
    if (load_model(d->cfg.model_path, &m, &err) != 0) {
        say("reload: %s: %s; keeping the model loaded before", err.path, err.text);
    } else {
        pthread_mutex_lock(&d->model_lock);
        struct prim_model *old = d->model;
        d->model = m;
        pthread_mutex_unlock(&d->model_lock);
        primd_sessions_set_model(&d->sessions, m);
        prim_model_unref(old);
        say("reloaded the model %s; new sessions use it", d->cfg.model_path);
    }
    notify("READY=1");
}

static void *
signal_main(void *arg)
{
    struct daemon *d = arg;
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    for (;;) {
        int sig;
        if (sigwait(&set, &sig) != 0)
            continue;
        if (sig == SIGHUP) {
            reload(d);
            continue;
        }
        say("%s: draining", sig == SIGTERM ? "SIGTERM" : "SIGINT");
        __atomic_store_n(&d->draining, true, __ATOMIC_RELEASE);
        notify("STOPPING=1");
        primd_ws_stop(d->ws);
        return NULL;
    }
}

int
main(int argc, char **argv)
{
    static struct daemon d;
    char err[512];
    int rc = primd_config_load(&d.cfg, argc, argv, err);
    if (rc == 1)
        return 0; /* --help */
    if (rc != 0) {
        fprintf(stderr, "primd: %s\n", err);
        return 2;
    }
    struct prim_error perr;
    if (load_model(d.cfg.model_path, &d.model, &perr) != 0) {
        fprintf(stderr, "primd: %s: %s\n", perr.path, perr.text);
        return 2;
    }
    pthread_mutex_init(&d.model_lock, NULL);
    d.started_s = primd_now();

    /* Signals go to the signal thread alone: block them before any thread starts. */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, NULL);
    signal(SIGPIPE, SIG_IGN);

    char why[256];
    if (primd_ws_start(&d.cfg, &d.sessions, &d.ws, why) != 0) {
        fprintf(stderr, "primd: %s\n", why);
        return 1;
    }
    if (primd_sessions_start(&d.sessions, &d.cfg, d.model, primd_ws_wake, d.ws) != 0) {
        fprintf(stderr, "primd: cannot start the workers\n");
        return 1;
    }
    if (d.cfg.http_port != 0 && primd_http_start(&d.cfg, render, &d, &d.http, why) != 0) {
        fprintf(stderr, "primd: %s\n", why);
        return 1;
    }
    char *effective = primd_config_json(&d.cfg);
    if (effective != NULL) {
        say("config %s", effective);
        free(effective);
    }
    if (d.cfg.n_origins == 0) {
        char own[PRIMD_DEFAULT_ORIGINS][80], list[PRIMD_DEFAULT_ORIGINS * 82] = "";
        size_t n = primd_access_default_origins(&d.cfg, own);
        for (size_t i = 0; i < n; i++)
            snprintf(list + strlen(list), sizeof(list) - strlen(list), "%s%s", i ? ", " : "",
                     own[i]);
        say("no --origin: the stream takes clients that send no Origin and pages from %s; "
            "--origin ORIGIN allows others, --origin '*' any",
            n > 0 ? list : "nowhere (no HTTP port)");
    }
    pthread_t signals;
    pthread_create(&signals, NULL, signal_main, &d);
    bool v6 = strchr(d.cfg.bind_address, ':') != NULL;
    const char *lb = v6 ? "[" : "", *rb = v6 ? "]" : "";
    say("serving: WebSocket ws://%s%s%s:%d/v1/stream, HTTP http://%s%s%s:%d/, model %s, %d Hz, "
        "%d workers",
        lb, d.cfg.bind_address, rb, d.cfg.ws_port, lb, d.cfg.bind_address, rb, d.cfg.http_port,
        d.cfg.model_path, d.cfg.rate_hz, d.cfg.workers);
    notify("READY=1");

    primd_ws_run(d.ws);

    pthread_kill(signals, SIGTERM); /* if the loop ended by itself, the signal thread ends too */
    pthread_join(signals, NULL);
    primd_http_stop(d.http);
    primd_sessions_stop(&d.sessions);
    primd_ws_free(d.ws);
    prim_model_unref(d.model);
    say("stopped");
    return 0;
}
