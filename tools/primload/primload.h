/* SPDX-License-Identifier: MIT */
/*
 * primload.h - what the files of primload, the load generator for primd's WebSocket stream
 * (proto/README.md), share: the run's state and the functions each file offers the others.
 *
 * N connections each create a session of their own (`hello` without `session`, at the server's
 * rate or at --rate HZ), spawn M agents at random places within 20 m of the origin and send each a
 * goal 2 to 8 m away at height H; an agent the server says `reached` for gets a new goal from
 * where it now stands (taken to be its last target: it stops within the model's comfort distance
 * of it). The report is JSON on stdout, progress on stderr. Exit 0 after a run, 1 when a
 * connection fails or a hello is refused, 2 on bad arguments.
 *
 *   options.c  the command line
 *   conn.c     one connection: its agents, its requests, what it receives (its viewer's counts)
 *   run.c      the run: its phases, the client threads and their ticks, the signals
 *   report.c   what is measured beyond the counts (errors, the daemon's /proc) and the report
 *   main.c     the run's memory, from the options to the report
 *
 * The connections are split over T client threads (--threads, contiguous ranges of them), each
 * with a loop of its own (a libwebsockets context, used from its thread only). A connection
 * and its counters belong to its thread; what the threads share is atomic: the phase (written
 * by thread 0, or by any thread that fails; the window's times are written before it turns
 * RUNNING), the counts of welcomed and closed connections, the exit status, and the per-thread
 * totals that progress reads. The histograms and totals are merged after every thread has been
 * joined.
 */
#ifndef PRIMLOAD_H
#define PRIMLOAD_H

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <pthread.h>
#include <time.h>

#include "prim-client.h"

#define HIST_BINS 10000 /* 0.1 ms bins from 0 to 1 s; the last also holds longer */
#define HIST_BIN_MS 0.1
#define THREADS_MAX 16 /* --threads at most */
#define ERRORS_MAX 32  /* distinct error codes counted, "other" included */

enum load_format { LOAD_JSON, LOAD_BINARY };

enum load_phase {
    PHASE_CONNECTING, /* waiting for every welcome */
    PHASE_RAMPING,    /* spawns and first goals going out */
    PHASE_RUNNING,    /* the measurement window */
    PHASE_CLOSING,    /* bye sent, waiting for the closes */
    PHASE_DONE,
};

enum conn_state { CONN_CONNECTING, CONN_JOINED, CONN_CLOSED };

struct load_options {
    const char *url;
    char host[256];
    char path[512];
    int port;
    size_t sessions;
    size_t agents;
    double seconds; /* s, > 0 */
    enum load_format format;
    long pid; /* 0: no daemon figures */
    uint64_t seed;
    double height_m;       /* target height, m */
    double msg_rate_per_s; /* requests a second a connection, > 0 */
    size_t threads;        /* client threads, 1..THREADS_MAX, at most sessions */
    double rate_hz;        /* the sessions' tick rate asked in hello; 0: the server's */
};

struct load_agent {
    double x_m, z_m; /* where it is taken to stand: spawn point, then its last target */
    uint64_t rng;    /* its random stream: spawn point, heading, goals */
    bool queued;     /* in its connection's goal ring */
    bool walking;    /* its first goal is sent */
};

struct conn {
    struct load *load;
    struct load_thread *thread; /* the one thread that serves it */
    struct prim_client *client; /* NULL if it could not start */
    size_t index;
    enum conn_state state;
    bool bye_sent;
    double rate_hz; /* from welcome, Hz */
    size_t next_spawn;
    struct load_agent *agents; /* [load->opt.agents] */
    size_t *goal_ring;         /* agents waiting for a goal, [load->opt.agents] */
    size_t goal_head, goal_len;
    double tokens, tokens_at; /* request budget: tokens, and when last refilled (s) */

    uint64_t ramp_frames, ramp_gaps; /* in the ramp */

    /* Counters of the window. */
    bool have_seq;
    uint32_t last_seq;
    bool have_arrival;
    double last_arrival_s;
    uint64_t frames, gaps, stale;
    uint32_t *hist;        /* [HIST_BINS] intervals */
    uint64_t intervals;    /* sum of hist */
    double min_ms, max_ms; /* interval extremes, ms */
    int close_code;        /* the server's close code, 0 if none seen */
};

struct error_count {
    char code[32];
    uint64_t n;
};

struct error_table {
    struct error_count e[ERRORS_MAX];
    size_t n;
};

struct proc_sample {
    bool ok;
    uint64_t cpu_ticks; /* utime + stime */
    double rss_mb;
    double at_s;
};

/* A client thread: its loop, and the totals of its connections. The _Atomic totals have one
 * writer, the thread, and are read by thread 0's progress line. */
struct load_thread {
    struct load *load;
    size_t index;
    pthread_t tid; /* not for thread 0, the main thread */
    bool started;  /* tid is a thread to join */
    struct prim_client_loop *loop;
    size_t first, n_conns; /* its connections: load->conns[first .. first + n_conns) */
    _Atomic uint64_t frames, gaps, goals_sent, reached;
    uint64_t spawns_sent, lost;
    struct error_table errors;
};

struct load {
    struct load_options opt;
    struct conn *conns;             /* [opt.sessions] */
    struct load_thread *threads;    /* [opt.threads] */
    _Atomic int phase;              /* enum load_phase; DONE is final */
    _Atomic int exit_code;          /* the first failure's, 0 if none */
    atomic_size_t welcomed, closed; /* connections */
    atomic_size_t walking;          /* agents sent their first goal */
    double started_s;               /* written before the threads start */
    double ramp_t0_s, ramp_end_s;   /* written by thread 0 before phase turns RAMPING */
    double t0_s, t_end_s;           /* written by thread 0 before phase turns RUNNING */
    /* thread 0's alone, until the threads are joined */
    double stop_s, close_deadline_s, next_progress_s;
    uint64_t frames_at_progress;
    struct proc_sample proc_start, proc_end;
};

/* CLOCK_MONOTONIC, in seconds. */
static inline double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* ---- options.c ---- */

/* Parses the command line into opt; 0, or the exit status: 2 after printing what was
 * expected, -1 after printing the usage for --help. */
int primload_options_parse(int argc, char **argv, struct load_options *opt);

/* ---- conn.c ---- */

/* Connection index of load, its thread already set: its agents (their random streams seeded),
 * goal ring and histogram. 0, or -1 when out of memory. */
int primload_conn_init(struct conn *c, struct load *load, size_t index);

/* Frees what primload_conn_init allocated (the client is freed apart, before). */
void primload_conn_fini(struct conn *c);

/* Starts the connection's client on its thread's loop; what prim_client_new returns. */
int primload_conn_start(struct conn *c, const struct prim_client_options *options,
                        struct prim_client_error *err);

/* Sends what the connection has to send, as far as its request budget allows. */
void primload_conn_pump(struct conn *c, double now);

/* ---- run.c ---- */

/* The phase of the run, from any thread. */
enum load_phase primload_phase(const struct load *load);

/* Ends the run with exit code code (the first failure's is kept), from any thread. */
void primload_fail(struct load *load, int code);

/* A total of the calling thread's own: one writer, so no read-modify-write is needed (a
 * frame's callback counts it). */
static inline void
primload_bump(_Atomic uint64_t *total, uint64_t n)
{
    atomic_store_explicit(total, atomic_load_explicit(total, memory_order_relaxed) + n,
                          memory_order_relaxed);
}

/* Runs the load from the first connection to the last close, on opt.threads threads (the
 * calling one is thread 0); 0, or 1 if the threads' loops could not be made. The outcome of
 * the run itself is load->exit_code. */
int primload_run(struct load *load);

/* ---- report.c ---- */

/* Adds n to the count of error code in table; codes beyond its room, or too long for it, are
 * counted together as "other". */
void primload_count_error(struct error_table *table, const char *code, uint64_t n);

/* The CPU time and memory of process pid now (ok false if /proc could not tell). */
struct proc_sample primload_proc_sample(long pid);

/* Prints the report of the run, as JSON, on stdout, after every thread has been joined; 0, or
 * 1 after saying why it could not. */
int primload_report_print(const struct load *load);

#endif /* PRIMLOAD_H */
