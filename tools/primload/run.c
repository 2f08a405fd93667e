/* SPDX-License-Identifier: MIT */
/*
 * run.c - primload's run, from the first connection to the last close, through its phases:
 * CONNECTING until every session is welcomed; RAMPING from the last `welcome` until every
 * agent has been spawned and sent its first goal; RUNNING, the measurement window, which opens
 * then, when the whole load is on, and lasts S seconds (the ramp's length, frames and gaps
 * are reported on their own, "ramp"); CLOSING, when each connection says `bye` and the server
 * closes it (1000); DONE. primd accepts 32 connections and 16 sessions from one address by
 * default, and 2,000 agents in them: more need its --max-connections-per-ip,
 * --max-sessions-per-ip and --max-agents-per-ip.
 *
 * Each client thread serves its connections' callbacks on its loop, with a 10 ms tick between
 * services that paces its requests; thread 0 is the main thread, and its tick also moves the
 * run through its phases, prints progress and ends it, for all. So a busy thread delays only
 * its own connections' arrival stamps, and T = 1 is one thread serving every connection.
 * SIGINT and SIGTERM are blocked in the other threads, so the main thread takes them.
 */
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "primload.h"

#define LOAD_TICK_S 0.01          /* tick period: pacing, progress, phases */
#define LOAD_CONNECT_TIMEOUT_S 10 /* every session welcomed by then, or exit 1 */
/* Every agent walking by then, or exit 1: this plus twice the time the request budget needs
 * for the spawns and first goals. */
#define LOAD_RAMP_SLACK_S 10.0
#define LOAD_CLOSE_TIMEOUT_S 2.0 /* after bye, how long to wait for the server's close */

static volatile sig_atomic_t interrupted;

static void
on_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

enum load_phase
primload_phase(const struct load *load)
{
    return (enum load_phase)atomic_load_explicit(&load->phase, memory_order_acquire);
}

/* From one phase to the next, unless a failure has ended the run meanwhile. */
static void
load_advance(struct load *load, enum load_phase from, enum load_phase to)
{
    int expected = (int)from;
    atomic_compare_exchange_strong_explicit(&load->phase, &expected, (int)to, memory_order_acq_rel,
                                            memory_order_acquire);
}

void
primload_fail(struct load *load, int code)
{
    int expected = 0;
    atomic_compare_exchange_strong(&load->exit_code, &expected, code);
    atomic_store_explicit(&load->phase, PHASE_DONE, memory_order_release);
}

/* The threads' totals so far, from any thread. */
static void
load_totals(struct load *load, uint64_t *frames, uint64_t *gaps, uint64_t *goals, uint64_t *reached)
{
    *frames = *gaps = *goals = *reached = 0;
    for (size_t i = 0; i < load->opt.threads; i++) {
        struct load_thread *t = &load->threads[i];
        *frames += atomic_load_explicit(&t->frames, memory_order_relaxed);
        *gaps += atomic_load_explicit(&t->gaps, memory_order_relaxed);
        *goals += atomic_load_explicit(&t->goals_sent, memory_order_relaxed);
        *reached += atomic_load_explicit(&t->reached, memory_order_relaxed);
    }
}

/* Thread 0's: the last welcome is in (welcomed, acquired, releases every rate_hz). */
static void
start_ramp(struct load *load, double now)
{
    load->ramp_t0_s = now;
    load->ramp_end_s =
        now + LOAD_RAMP_SLACK_S + 2.0 * (2.0 * (double)load->opt.agents) / load->opt.msg_rate_per_s;
    load->next_progress_s = now + 1.0;
    load_advance(load, PHASE_CONNECTING, PHASE_RAMPING);
    fprintf(stderr, "primload: connected %zu/%zu in %.2f s; spawning\n",
            atomic_load(&load->welcomed), load->opt.sessions, now - load->started_s);
}

/* Thread 0's: every agent has its first goal (walking, acquired). */
static void
start_window(struct load *load, double now)
{
    load->t0_s = now;
    load->t_end_s = now + load->opt.seconds;
    load->next_progress_s = now + 1.0;
    if (load->opt.pid > 0)
        load->proc_start = primload_proc_sample(load->opt.pid);
    double expected = 0.0;
    for (size_t i = 0; i < load->opt.sessions; i++)
        expected += load->conns[i].rate_hz;
    load_advance(load, PHASE_RAMPING, PHASE_RUNNING); /* releases t0_s and t_end_s */
    fprintf(stderr, "primload: every agent walking after %.2f s; measuring, %.0f frames/s due\n",
            now - load->ramp_t0_s, expected);
}

/* Thread 0's: its own connections say bye at once, the others' at their threads' next tick. */
static void
stop_window(struct load_thread *t, double now)
{
    struct load *load = t->load;
    load->stop_s = now < load->t_end_s ? now : load->t_end_s;
    if (load->opt.pid > 0)
        load->proc_end = primload_proc_sample(load->opt.pid);
    load->close_deadline_s = now + LOAD_CLOSE_TIMEOUT_S;
    load_advance(load, PHASE_RUNNING, PHASE_CLOSING);
    for (size_t i = t->first; i < t->first + t->n_conns; i++)
        primload_conn_pump(&load->conns[i], now);
}

/* Thread 0's: the phases of the run, for every thread. */
static void
lead(struct load_thread *t, double now)
{
    struct load *load = t->load;
    size_t sessions = load->opt.sessions;
    size_t closed = atomic_load(&load->closed);
    switch (primload_phase(load)) {
    case PHASE_CONNECTING: {
        size_t welcomed = atomic_load(&load->welcomed);
        if (interrupted) {
            fprintf(stderr, "primload: interrupted while connecting\n");
            primload_fail(load, 1);
        } else if (welcomed == sessions) {
            start_ramp(load, now);
        } else if (now - load->started_s > LOAD_CONNECT_TIMEOUT_S) {
            fprintf(stderr, "primload: only %zu/%zu sessions welcomed after %d s\n", welcomed,
                    sessions, LOAD_CONNECT_TIMEOUT_S);
            primload_fail(load, 1);
        }
        break;
    }
    case PHASE_RAMPING: {
        size_t walking = atomic_load(&load->walking), agents = sessions * load->opt.agents;
        if (interrupted) {
            fprintf(stderr, "primload: interrupted while spawning\n");
            primload_fail(load, 1);
        } else if (walking == agents) {
            start_window(load, now);
        } else if (now > load->ramp_end_s) {
            fprintf(stderr, "primload: only %zu/%zu agents spawned and walking after %.0f s\n",
                    walking, agents, now - load->ramp_t0_s);
            primload_fail(load, 1);
        } else if (now >= load->next_progress_s) {
            fprintf(stderr, "primload: spawning: %zu/%zu agents walking\n", walking, agents);
            load->next_progress_s += 1.0;
        }
        break;
    }
    case PHASE_RUNNING:
        if (now >= load->next_progress_s) {
            uint64_t frames, gaps, goals, reached;
            load_totals(load, &frames, &gaps, &goals, &reached);
            fprintf(stderr,
                    "primload: %2.0f s: %" PRIu64 " frames/s, gaps %" PRIu64 ", goals %" PRIu64
                    ", reached %" PRIu64 ", connections %zu/%zu\n",
                    load->next_progress_s - load->t0_s, frames - load->frames_at_progress, gaps,
                    goals, reached, sessions - closed, sessions);
            load->frames_at_progress = frames;
            load->next_progress_s += 1.0;
        }
        if (now >= load->t_end_s || interrupted || closed == sessions)
            stop_window(t, now);
        break;
    case PHASE_CLOSING:
        if (closed == sessions || now >= load->close_deadline_s)
            load_advance(load, PHASE_CLOSING, PHASE_DONE);
        break;
    case PHASE_DONE:
        break;
    }
}

static void
on_tick(struct load_thread *t, double now)
{
    for (size_t i = t->first; i < t->first + t->n_conns; i++)
        primload_conn_pump(&t->load->conns[i], now);
    if (t->index == 0)
        lead(t, now);
}

static void
log_emit(const char *line)
{
    fprintf(stderr, "primload: lws: %s", line);
}

/* Connects the thread's connections and serves them, on its own loop, until the run is done:
 * a tick every LOAD_TICK_S between the services. */
static void
thread_run(struct load_thread *t)
{
    struct load *load = t->load;
    const struct load_options *opt = &load->opt;
    struct prim_client_options options = {
        .host = opt->host,
        .port = opt->port,
        .path = opt->path,
        .format = opt->format == LOAD_BINARY ? PRIM_CLIENT_FORMAT_BINARY : PRIM_CLIENT_FORMAT_JSON,
        .binary_version = 1, /* the frames primload has always measured */
        .rate_hz = opt->rate_hz,
        .frames = PRIM_CLIENT_FRAMES_COUNT,
    };
    struct prim_client_error err;
    for (size_t i = t->first; i < t->first + t->n_conns && primload_phase(load) != PHASE_DONE;
         i++) {
        struct conn *c = &load->conns[i];
        if (primload_conn_start(c, &options, &err) < 0) {
            fprintf(stderr, "primload: connection %zu to %s failed: %s\n", i, opt->url, err.text);
            primload_fail(load, 1);
        }
    }
    double next_tick = now_s() + LOAD_TICK_S;
    while (primload_phase(load) != PHASE_DONE) {
        double wait_ms = ceil((next_tick - now_s()) * 1e3);
        if (prim_client_loop_service(t->loop, wait_ms > 0.0 ? (int)wait_ms : 0, &err) < 0) {
            fprintf(stderr, "primload: thread %zu: %s\n", t->index, err.text);
            primload_fail(load, 1);
        }
        double now = now_s();
        if (now >= next_tick) {
            on_tick(t, now);
            next_tick = now + LOAD_TICK_S;
        }
    }
}

static void *
thread_main(void *arg)
{
    thread_run(arg);
    return NULL;
}

int
primload_run(struct load *load)
{
    const struct load_options *opt = &load->opt;
    struct sigaction sa = {.sa_handler = on_signal};
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    prim_client_log_to(log_emit);
    for (size_t k = 0; k < opt->threads; k++) {
        struct prim_client_error err;
        if (prim_client_loop_new(&load->threads[k].loop, &err) < 0) {
            fprintf(stderr, "primload: %s\n", err.text);
            return 1;
        }
    }

    load->started_s = now_s();
    for (size_t i = 0; i < opt->sessions; i++) {
        load->conns[i].tokens = 2.0 * opt->msg_rate_per_s;
        load->conns[i].tokens_at = load->started_s;
    }
    /* the signals go to the main thread, the one that reads interrupted */
    sigset_t block, old;
    sigemptyset(&block);
    sigaddset(&block, SIGINT);
    sigaddset(&block, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &block, &old);
    for (size_t k = 1; k < opt->threads; k++) {
        struct load_thread *t = &load->threads[k];
        int err = pthread_create(&t->tid, NULL, thread_main, t);
        if (err != 0) {
            fprintf(stderr, "primload: cannot start thread %zu: %s\n", k, strerror(err));
            primload_fail(load, 1);
            break;
        }
        t->started = true;
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    thread_run(&load->threads[0]);
    for (size_t k = 1; k < opt->threads; k++)
        if (load->threads[k].started)
            pthread_join(load->threads[k].tid, NULL);
    return 0;
}
