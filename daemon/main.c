/* SPDX-License-Identifier: MIT */
/*
 * main.c - primd: the pose-streaming daemon (daemon/primd.md is its manual): its start, its
 * threads and its end; what the HTTP port answers is status.c's.
 *
 * Threads: this one serves WebSocket (ws.c, every lws call); the workers tick the
 * sessions (session.c); libmicrohttpd has its own (http.c); a signal thread waits for
 * SIGTERM and SIGINT (drain, exit 0) and SIGHUP (reload the model: a bad file keeps the
 * old one; sessions keep the model they began with, new ones get the new). systemd hears
 * READY, RELOADING and STOPPING over $NOTIFY_SOCKET when it is set.
 */
#include <errno.h>
#include <fcntl.h>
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
#include "status.h"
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
    struct primd_status status = {.cfg = &d.cfg,
                                  .sessions = &d.sessions,
                                  .ws = d.ws,
                                  .model_lock = &d.model_lock,
                                  .model = &d.model,
                                  .started_s = d.started_s,
                                  .draining = &d.draining};
    if (d.cfg.http_port != 0 &&
        primd_http_start(&d.cfg, primd_status_render, &status, &d.http, why) != 0) {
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
    int thread_rc = pthread_create(&signals, NULL, signal_main, &d);
    if (thread_rc != 0) {
        fprintf(stderr, "primd: cannot start the signal thread: %s\n", strerror(thread_rc));
        primd_http_stop(d.http);
        primd_sessions_stop(&d.sessions);
        primd_ws_free(d.ws);
        prim_model_unref(d.model);
        return 1;
    }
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
