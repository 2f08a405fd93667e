/* SPDX-License-Identifier: MIT */
/*
 * primload.c - `primload [--url URL] [--sessions N] [--agents M] [--seconds S]
 * [--format json|binary] [--pid PID] [--seed N] [--height H] [--msg-rate R] [--threads T]
 * [--rate HZ]`: a load generator for primd's WebSocket stream (proto/README.md).
 *
 * N connections each create a session of their own (`hello` without `session`, at the server's
 * rate or at --rate HZ), spawn M agents at random places within 20 m of the origin and send each a
 * goal 2 to 8 m away at height H; an agent the server says `reached` for gets a new goal from
 * where it now stands (taken to be its last target: it stops within the model's comfort distance
 * of it). Each agent draws its spawn point and goals from a random stream of its own, seeded by
 * --seed, its connection and its index, so a seed gives the same walks whatever T and the timing.
 * Requests keep to a client-side token bucket of R a second, bursts of 2R, below primd's default
 * budget of 50 and 100, so the load never meets `rate_limited`.
 *
 * The ramp runs from the last `welcome` until every agent has been spawned and sent its first
 * goal; the measurement window opens then, when the whole load is on, and lasts S seconds.
 * The ramp's length, frames and gaps are reported on their own ("ramp"). In the window each
 * connection (a viewer) counts the frames it gets, the seqs it never saw (a jump from s to
 * s + k is k - 1 gaps) and the interval between consecutive frames' arrival (CLOCK_MONOTONIC,
 * taken when a frame's last byte is in), into a histogram of 0.1 ms bins up to 1 s, the last bin
 * holding everything longer. The frames are counted, not decoded (libprim-client's
 * PRIM_CLIENT_FRAMES_COUNT): a binary frame's magic, records and length are checked, a JSON
 * frame's first 256 bytes scanned for "type" and "seq" (primd writes them first); anything
 * else (welcome, replies, events, errors) is parsed, and a message that fails is a bad frame.
 *
 * At the end each connection says `bye` and the server closes it (1000). primd accepts 32
 * connections and 16 sessions from one address by default, and 2,000 agents in them: more need
 * its --max-connections-per-ip, --max-sessions-per-ip and --max-agents-per-ip.
 *
 * The connections are libprim-client's (clients/c/prim-client.h), which speaks WebSocket over
 * libwebsockets RAW sockets itself: lws 4.1's own client parses a payload byte at a time and
 * took more than half a core from the primd it measured on the same machine, a few times
 * what this way takes (tests/bench/README.md).
 *
 * The connections are split over T client threads (--threads, contiguous ranges of them), each
 * with a loop of its own (a libwebsockets context, used from its thread only), whose service
 * runs the connections' callbacks, and a 10 ms tick between services that paces its requests;
 * thread 0 is the main thread, and its tick also moves the run through its
 * phases, prints progress and ends it, for all. So a busy thread delays only its own
 * connections' arrival stamps, and T = 1 is one thread serving every connection. A connection
 * and its counters belong to its thread; what the threads share is atomic: the phase (written
 * by thread 0, or by any thread that fails; the window's times are written before it turns
 * RUNNING), the counts of welcomed and closed connections, the exit status, and the per-thread
 * totals that progress reads. The histograms and totals are merged after every thread has been
 * joined. SIGINT and SIGTERM are blocked in the other threads, so the main thread takes them.
 *
 * The report is JSON on stdout, progress on stderr. Exit 0 after a run, 1 when a connection
 * fails or a hello is refused, 2 on bad arguments.
 */
#include <errno.h>
#include <inttypes.h>
#include <jansson.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "prim-client.h"

#define LOAD_PI 3.14159265358979323846
#define LOAD_FIELD_M 20.0   /* agents start within this radius of the origin */
#define LOAD_GOAL_MIN_M 2.0 /* goals are this far from the agent, or more */
#define LOAD_GOAL_MAX_M 8.0
#define LOAD_TICK_S 0.01          /* tick period: pacing, progress, phases */
#define LOAD_CONNECT_TIMEOUT_S 10 /* every session welcomed by then, or exit 1 */
/* Every agent walking by then, or exit 1: this plus twice the time the request budget needs
 * for the spawns and first goals. */
#define LOAD_RAMP_SLACK_S 10.0
#define LOAD_CLOSE_TIMEOUT_S 2.0 /* after bye, how long to wait for the server's close */
#define HIST_BINS 10000          /* 0.1 ms bins from 0 to 1 s; the last also holds longer */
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

static volatile sig_atomic_t interrupted;

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

/* splitmix64 (Steele, Lea, Flood 2014). */
static uint64_t
rng_next(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static double
rng_unit(uint64_t *state)
{
    return (double)(rng_next(state) >> 11) * 0x1.0p-53;
}

static void
on_signal(int sig)
{
    (void)sig;
    interrupted = 1;
}

/* The agent's own stream: the seed mixed with (connection, agent) by splitmix64's finaliser,
 * one state per pair (both are below 2^32). */
static uint64_t
rng_seed(uint64_t seed, size_t conn, size_t agent)
{
    uint64_t key = (uint64_t)conn << 32 | (uint64_t)agent;
    return seed ^ rng_next(&key);
}

static enum load_phase
load_phase(const struct load *load)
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

/* From any thread. */
static void
fail(struct load *load, int code)
{
    int expected = 0;
    atomic_compare_exchange_strong(&load->exit_code, &expected, code);
    atomic_store_explicit(&load->phase, PHASE_DONE, memory_order_release);
}

/* A total of the calling thread's own: one writer, so no read-modify-write is needed. */
static void
bump(_Atomic uint64_t *total, uint64_t n)
{
    atomic_store_explicit(total, atomic_load_explicit(total, memory_order_relaxed) + n,
                          memory_order_relaxed);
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

/* Codes beyond the table's room, or too long for it, are counted together as "other". */
static void
count_error(struct error_table *table, const char *code, uint64_t n)
{
    if (strlen(code) >= sizeof(table->e[0].code))
        code = "other";
    for (;;) {
        for (size_t i = 0; i < table->n; i++) {
            if (strcmp(table->e[i].code, code) == 0) {
                table->e[i].n += n;
                return;
            }
        }
        if (table->n < ERRORS_MAX - 1 || strcmp(code, "other") == 0)
            break;
        code = "other"; /* the last slot is kept for it */
    }
    if (table->n == ERRORS_MAX) /* only when "other" is not in it: cannot happen */
        return;
    struct error_count *e = &table->e[table->n++];
    snprintf(e->code, sizeof(e->code), "%s", code);
    e->n = n;
}

/* ---- /proc figures of the daemon ---- */

static struct proc_sample
proc_sample(long pid)
{
    struct proc_sample s = {.at_s = now_s()};
    char path[64], line[1024];
    snprintf(path, sizeof(path), "/proc/%ld/stat", pid);
    FILE *f = fopen(path, "r");
    if (f == NULL)
        return s;
    size_t n = fread(line, 1, sizeof(line) - 1, f);
    fclose(f);
    line[n] = '\0';
    /* the command name may hold spaces and parentheses: the fields start after the last ')' */
    const char *p = strrchr(line, ')');
    unsigned long long utime, stime;
    if (p == NULL || sscanf(p + 1, " %*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &utime,
                            &stime) != 2)
        return s;
    s.cpu_ticks = utime + stime;

    snprintf(path, sizeof(path), "/proc/%ld/status", pid);
    f = fopen(path, "r");
    if (f == NULL)
        return s;
    long kb = -1;
    while (fgets(line, sizeof(line), f) != NULL) {
        if (strncmp(line, "VmRSS:", 6) == 0) {
            kb = strtol(line + 6, NULL, 10);
            break;
        }
    }
    fclose(f);
    if (kb < 0)
        return s;
    s.rss_mb = (double)kb / 1024.0;
    s.ok = true;
    return s;
}

/* ---- requests ---- */

static bool
conn_pending(const struct conn *c)
{
    const struct load *load = c->load;
    if (c->state != CONN_JOINED || c->bye_sent)
        return false;
    if (load_phase(load) == PHASE_CLOSING)
        return true; /* bye */
    return c->goal_len > 0 || c->next_spawn < load->opt.agents;
}

static void
conn_queue_goal(struct conn *c, size_t agent)
{
    struct load_agent *a = &c->agents[agent];
    if (a->queued)
        return;
    a->queued = true;
    size_t m = c->load->opt.agents;
    c->goal_ring[(c->goal_head + c->goal_len) % m] = agent;
    c->goal_len++;
}

/* A goal 2 to 8 m from where the agent stands, turned back towards the field if it wandered. */
static void
next_goal(struct load_agent *a, double *x_m, double *z_m)
{
    double d = LOAD_GOAL_MIN_M + (LOAD_GOAL_MAX_M - LOAD_GOAL_MIN_M) * rng_unit(&a->rng);
    double angle = 2.0 * LOAD_PI * rng_unit(&a->rng);
    if (hypot(a->x_m, a->z_m) > LOAD_FIELD_M)
        angle = atan2(-a->x_m, -a->z_m) + (rng_unit(&a->rng) - 0.5) * LOAD_PI;
    *x_m = a->x_m + d * sin(angle);
    *z_m = a->z_m + d * cos(angle);
}

/* Sends the connection's next request (conn_pending() says there is one): bye when closing,
 * else a goal waiting, else the next spawn. */
static int
conn_send_next(struct conn *c, struct prim_client_error *err)
{
    struct load *load = c->load;
    char id[32];
    if (load_phase(load) == PHASE_CLOSING) {
        c->bye_sent = true;
        return prim_client_bye(c->client, err);
    }
    if (c->goal_len > 0) {
        size_t i = c->goal_ring[c->goal_head];
        c->goal_head = (c->goal_head + 1) % load->opt.agents;
        c->goal_len--;
        struct load_agent *a = &c->agents[i];
        a->queued = false;
        if (!a->walking) {
            a->walking = true;
            atomic_fetch_add(&load->walking, 1);
        }
        double x, z;
        next_goal(a, &x, &z);
        a->x_m = x;
        a->z_m = z;
        bump(&c->thread->goals_sent, 1);
        snprintf(id, sizeof(id), "a%zu", i);
        return prim_client_goal(c->client, id, x, load->opt.height_m, z, NULL, err);
    }
    size_t i = c->next_spawn++;
    struct load_agent *a = &c->agents[i];
    double r = LOAD_FIELD_M * sqrt(rng_unit(&a->rng)); /* uniform over the disc */
    double angle = 2.0 * LOAD_PI * rng_unit(&a->rng);
    double heading = LOAD_PI * (2.0 * rng_unit(&a->rng) - 1.0);
    a->x_m = r * sin(angle);
    a->z_m = r * cos(angle);
    c->thread->spawns_sent++;
    snprintf(id, sizeof(id), "a%zu", i);
    return prim_client_spawn(c->client, id, a->x_m, a->z_m, heading, NULL, err);
}

static void
conn_refill(struct conn *c, double now)
{
    double rate = c->load->opt.msg_rate_per_s;
    c->tokens = fmin(2.0 * rate, c->tokens + (now - c->tokens_at) * rate);
    c->tokens_at = now;
}

/* Sends what the connection has to send, as far as its request budget allows. */
static void
conn_pump(struct conn *c, double now)
{
    conn_refill(c, now);
    while (c->tokens >= 1.0 && conn_pending(c)) {
        struct prim_client_error err;
        int rc = conn_send_next(c, &err);
        if (rc == PRIM_CLIENT_ECLOSED)
            return; /* closing: the closed callback tells */
        if (rc < 0) {
            fprintf(stderr, "primload: connection %zu: %s\n", c->index, err.text);
            fail(c->load, 1);
            return;
        }
        c->tokens -= 1.0;
    }
}

/* ---- inbound ---- */

static void
on_frame(struct conn *c, uint32_t seq)
{
    struct load *load = c->load;
    double now = now_s();
    enum load_phase phase = load_phase(load);
    if (phase == PHASE_RAMPING) {
        c->ramp_frames++;
        uint32_t step = seq - c->last_seq;
        if (c->have_seq && step > 1 && step <= UINT32_MAX / 2)
            c->ramp_gaps += step - 1;
    } else if (phase == PHASE_RUNNING && now < load->t_end_s) {
        c->frames++;
        bump(&c->thread->frames, 1);
        if (c->have_seq) {
            uint32_t step = seq - c->last_seq; /* modulo 2^32, as the binary seq */
            if (step == 0 || step > UINT32_MAX / 2) {
                c->stale++; /* a repeat or a step back: not expected from primd */
            } else {
                c->gaps += step - 1;
                bump(&c->thread->gaps, step - 1);
            }
        }
        if (c->have_arrival) {
            double ms = (now - c->last_arrival_s) * 1e3;
            size_t bin = (size_t)(ms / HIST_BIN_MS);
            c->hist[bin < HIST_BINS ? bin : HIST_BINS - 1]++;
            if (c->intervals == 0 || ms < c->min_ms)
                c->min_ms = ms;
            if (c->intervals == 0 || ms > c->max_ms)
                c->max_ms = ms;
            c->intervals++;
        }
    }
    c->have_seq = true;
    c->last_seq = seq;
    c->have_arrival = true;
    c->last_arrival_s = now;
}

/* The agent of id "aN", N below the agent count; false if it is not one of ours. */
static bool
agent_index(const struct load *load, const char *id, size_t *out)
{
    if (id == NULL || id[0] != 'a' || id[1] < '0' || id[1] > '9')
        return false;
    char *end;
    errno = 0;
    unsigned long long i = strtoull(id + 1, &end, 10);
    if (errno != 0 || *end != '\0' || i >= load->opt.agents)
        return false;
    *out = (size_t)i;
    return true;
}

/* ---- the client's callbacks ---- */

static void
client_welcome(void *user, struct prim_client *client, const struct prim_client_welcome *w)
{
    (void)client;
    struct conn *c = user;
    c->state = CONN_JOINED;
    c->rate_hz = w->rate_hz;
    atomic_fetch_add(&c->load->welcomed, 1); /* releases rate_hz to start_window() */
    conn_pump(c, now_s());
}

static void
client_frame(void *user, struct prim_client *client, const struct prim_client_frame *f)
{
    (void)client;
    on_frame(user, (uint32_t)f->seq);
}

static void
client_event(void *user, struct prim_client *client, const struct prim_client_event *e)
{
    (void)client;
    struct conn *c = user;
    struct load *load = c->load;
    size_t agent;
    if (e->type == PRIM_CLIENT_EVENT_SPAWNED) {
        if (agent_index(load, e->id, &agent)) {
            conn_queue_goal(c, agent);
            conn_pump(c, now_s());
        }
    } else if (e->type == PRIM_CLIENT_EVENT_REACHED) {
        bump(&c->thread->reached, 1);
        if (agent_index(load, e->id, &agent)) {
            conn_queue_goal(c, agent);
            conn_pump(c, now_s());
        }
    } else if (e->type == PRIM_CLIENT_EVENT_ERROR) {
        count_error(&c->thread->errors, e->code, 1);
        if (c->state != CONN_JOINED) {
            bool per_address = strstr(e->message, "your address") != NULL;
            fprintf(stderr, "primload: connection %zu: hello refused: %s: %s%s\n", c->index,
                    e->code, e->message,
                    per_address ? " (primd keeps 16 sessions from one address by default, the "
                                  "last runs' lingering ones included: raise its "
                                  "--max-sessions-per-ip)"
                                : "");
            fail(load, 1);
        }
    }
    /* plan, replanned, stopped, despawned, snapshot: nothing to do */
}

/* What a refusal of the 33rd connection most likely means. */
static const char *
limit_hint(const struct conn *c)
{
    return c->index >= 32 ? " (primd refuses the 33rd connection from one address by default: "
                            "raise its --max-connections-per-ip)"
                          : "";
}

static void
client_closed(void *user, struct prim_client *client, int close_code,
              const struct prim_client_error *why)
{
    (void)client;
    struct conn *c = user;
    struct load *load = c->load;
    enum conn_state was = c->state;
    c->state = CONN_CLOSED;
    c->close_code = close_code;
    atomic_fetch_add(&load->closed, 1);
    enum load_phase phase = load_phase(load);
    if (phase == PHASE_DONE)
        return; /* one failure is enough to tell, and the rest are its consequence */
    if (why->status == PRIM_CLIENT_ECONNECT) {
        fprintf(stderr, "primload: connection %zu to %s failed: %s%s\n", c->index, load->opt.url,
                why->text, limit_hint(c));
        fail(load, 1);
    } else if (why->status != 0 && phase < PHASE_RUNNING) {
        fprintf(stderr, "primload: connection %zu: %s\n", c->index, why->text);
        fail(load, 1);
    } else if (phase == PHASE_CONNECTING) {
        fprintf(stderr, "primload: connection %zu closed before its welcome (code %d)%s\n",
                c->index, close_code, was == CONN_CONNECTING ? limit_hint(c) : "");
        fail(load, 1);
    } else if (phase == PHASE_RAMPING) {
        fprintf(stderr, "primload: connection %zu closed before its agents walked (code %d)\n",
                c->index, close_code);
        fail(load, 1);
    } else if (phase == PHASE_RUNNING) {
        c->thread->lost++;
        fprintf(stderr, "primload: connection %zu closed by the server (code %d)%s%s\n", c->index,
                close_code, why->status != 0 ? ": " : "", why->status != 0 ? why->text : "");
    }
}

static const struct prim_client_callbacks client_callbacks = {
    .welcome = client_welcome,
    .frame = client_frame,
    .event = client_event,
    .closed = client_closed,
};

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
        load->proc_start = proc_sample(load->opt.pid);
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
        load->proc_end = proc_sample(load->opt.pid);
    load->close_deadline_s = now + LOAD_CLOSE_TIMEOUT_S;
    load_advance(load, PHASE_RUNNING, PHASE_CLOSING);
    for (size_t i = t->first; i < t->first + t->n_conns; i++)
        conn_pump(&load->conns[i], now);
}

/* Thread 0's: the phases of the run, for every thread. */
static void
lead(struct load_thread *t, double now)
{
    struct load *load = t->load;
    size_t sessions = load->opt.sessions;
    size_t closed = atomic_load(&load->closed);
    switch (load_phase(load)) {
    case PHASE_CONNECTING: {
        size_t welcomed = atomic_load(&load->welcomed);
        if (interrupted) {
            fprintf(stderr, "primload: interrupted while connecting\n");
            fail(load, 1);
        } else if (welcomed == sessions) {
            start_ramp(load, now);
        } else if (now - load->started_s > LOAD_CONNECT_TIMEOUT_S) {
            fprintf(stderr, "primload: only %zu/%zu sessions welcomed after %d s\n", welcomed,
                    sessions, LOAD_CONNECT_TIMEOUT_S);
            fail(load, 1);
        }
        break;
    }
    case PHASE_RAMPING: {
        size_t walking = atomic_load(&load->walking), agents = sessions * load->opt.agents;
        if (interrupted) {
            fprintf(stderr, "primload: interrupted while spawning\n");
            fail(load, 1);
        } else if (walking == agents) {
            start_window(load, now);
        } else if (now > load->ramp_end_s) {
            fprintf(stderr, "primload: only %zu/%zu agents spawned and walking after %.0f s\n",
                    walking, agents, now - load->ramp_t0_s);
            fail(load, 1);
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
        conn_pump(&t->load->conns[i], now);
    if (t->index == 0)
        lead(t, now);
}

static void
log_emit(const char *line)
{
    fprintf(stderr, "primload: lws: %s", line);
}

/* ---- the report ---- */

static double
round3(double x)
{
    return round(x * 1e3) / 1e3;
}

/* The q-quantile of a histogram of total intervals, the middle of its bin, within [lo, hi]. */
static double
hist_quantile(const uint64_t *hist, uint64_t total, double q, double lo, double hi)
{
    if (total == 0)
        return 0.0;
    uint64_t rank = (uint64_t)ceil(q * (double)total), sum = 0;
    if (rank < 1)
        rank = 1;
    for (size_t b = 0; b < HIST_BINS; b++) {
        sum += hist[b];
        if (sum >= rank) {
            double v = b == HIST_BINS - 1 ? hi : ((double)b + 0.5) * HIST_BIN_MS;
            return v < lo ? lo : v > hi ? hi : v;
        }
    }
    return hi;
}

/* After every thread has been joined. */
static json_t *
report(const struct load *load)
{
    const struct load_options *opt = &load->opt;
    uint64_t *all = calloc(HIST_BINS, sizeof(*all)), *one = calloc(HIST_BINS, sizeof(*one));
    if (all == NULL || one == NULL) {
        free(all);
        free(one);
        return NULL;
    }
    uint64_t frames = 0, gaps = 0, stale = 0, bad = 0, intervals = 0, ramp_frames = 0,
             ramp_gaps = 0;
    double expected = 0.0, lo = 0.0, hi = 0.0, worst_p99 = 0.0;
    for (size_t i = 0; i < opt->sessions; i++) {
        const struct conn *c = &load->conns[i];
        frames += c->frames;
        gaps += c->gaps;
        ramp_frames += c->ramp_frames;
        ramp_gaps += c->ramp_gaps;
        stale += c->stale;
        bad += c->client != NULL ? prim_client_malformed(c->client) : 0;
        expected += c->rate_hz;
        if (c->intervals == 0)
            continue;
        for (size_t b = 0; b < HIST_BINS; b++) {
            one[b] = c->hist[b];
            all[b] += c->hist[b];
        }
        double p99 = hist_quantile(one, c->intervals, 0.99, c->min_ms, c->max_ms);
        if (p99 > worst_p99)
            worst_p99 = p99;
        if (intervals == 0 || c->min_ms < lo)
            lo = c->min_ms;
        if (intervals == 0 || c->max_ms > hi)
            hi = c->max_ms;
        intervals += c->intervals;
    }
    double window_s = load->stop_s - load->t0_s;

    uint64_t spawns = 0, goals = 0, reached = 0, lost = 0;
    struct error_table all_errors = {.n = 0};
    for (size_t i = 0; i < opt->threads; i++) {
        const struct load_thread *t = &load->threads[i];
        spawns += t->spawns_sent;
        goals += atomic_load(&t->goals_sent);
        reached += atomic_load(&t->reached);
        lost += t->lost;
        for (size_t k = 0; k < t->errors.n; k++)
            count_error(&all_errors, t->errors.e[k].code, t->errors.e[k].n);
    }
    json_t *errors = json_object();
    for (size_t i = 0; i < all_errors.n; i++)
        json_object_set_new(errors, all_errors.e[i].code,
                            json_integer((json_int_t)all_errors.e[i].n));

    json_t *r = json_object();
    json_object_set_new(r, "url", json_string(opt->url));
    json_object_set_new(r, "sessions", json_integer((json_int_t)opt->sessions));
    json_object_set_new(r, "agents_per_session", json_integer((json_int_t)opt->agents));
    json_object_set_new(r, "seconds", json_real(opt->seconds));
    json_object_set_new(r, "measured_s", json_real(round3(window_s)));
    json_object_set_new(r, "format", json_string(opt->format == LOAD_BINARY ? "binary" : "json"));
    json_object_set_new(r, "seed", json_integer((json_int_t)opt->seed));
    json_object_set_new(r, "threads", json_integer((json_int_t)opt->threads));
    json_object_set_new(r, "frames_received", json_integer((json_int_t)frames));
    json_object_set_new(r, "frames_per_s",
                        json_real(round3(window_s > 0 ? (double)frames / window_s : 0.0)));
    json_object_set_new(r, "expected_frames_per_s", json_real(round3(expected)));
    json_object_set_new(r, "gaps", json_integer((json_int_t)gaps));
    json_object_set_new(
        r, "gap_fraction",
        json_real(frames + gaps > 0 ? (double)gaps / (double)(frames + gaps) : 0.0));
    json_t *iv = json_object();
    json_object_set_new(iv, "p50", json_real(round3(hist_quantile(all, intervals, 0.5, lo, hi))));
    json_object_set_new(iv, "p99", json_real(round3(hist_quantile(all, intervals, 0.99, lo, hi))));
    json_object_set_new(iv, "max", json_real(round3(hi)));
    json_object_set_new(r, "interval_ms", iv);
    json_object_set_new(r, "per_viewer_p99_ms_max", json_real(round3(worst_p99)));
    json_t *ramp = json_object();
    json_object_set_new(ramp, "seconds", json_real(round3(load->t0_s - load->ramp_t0_s)));
    json_object_set_new(ramp, "frames", json_integer((json_int_t)ramp_frames));
    json_object_set_new(ramp, "gaps", json_integer((json_int_t)ramp_gaps));
    json_object_set_new(r, "ramp", ramp);
    json_object_set_new(r, "errors", errors);
    json_object_set_new(r, "spawns_sent", json_integer((json_int_t)spawns));
    json_object_set_new(r, "goals_sent", json_integer((json_int_t)goals));
    json_object_set_new(r, "reached", json_integer((json_int_t)reached));
    json_object_set_new(r, "stale_frames", json_integer((json_int_t)stale));
    json_object_set_new(r, "bad_frames", json_integer((json_int_t)bad));
    json_object_set_new(r, "connections_lost", json_integer((json_int_t)lost));
    if (opt->pid > 0) {
        json_t *d = json_object();
        const struct proc_sample *a = &load->proc_start, *b = &load->proc_end;
        json_object_set_new(d, "pid", json_integer(opt->pid));
        if (a->ok && b->ok && b->at_s > a->at_s) {
            double cpu_s = (double)(b->cpu_ticks - a->cpu_ticks) / (double)sysconf(_SC_CLK_TCK);
            json_object_set_new(d, "cpu_percent",
                                json_real(round3(100.0 * cpu_s / (b->at_s - a->at_s))));
            json_object_set_new(d, "rss_mb", json_real(round3(b->rss_mb)));
            json_object_set_new(d, "rss_mb_start", json_real(round3(a->rss_mb)));
        } else {
            json_object_set_new(d, "error", json_string("could not read /proc of the daemon"));
        }
        json_object_set_new(r, "daemon", d);
    }
    free(all);
    free(one);
    return r;
}

/* ---- arguments ---- */

static void
usage(FILE *to)
{
    fprintf(to, "Usage: primload [--url ws://HOST:PORT/PATH] [--sessions N] [--agents M]\n"
                "                [--seconds S] [--format json|binary] [--pid PID] [--seed N]\n"
                "                [--height H] [--msg-rate R] [--threads T] [--rate HZ]\n"
                "Loads primd with N sessions of M walking agents and reports, as JSON on stdout,\n"
                "the frames received, the seq gaps and the intervals between frames.\n"
                "  --url URL       WebSocket stream, default ws://127.0.0.1:8081/v1/stream\n"
                "  --sessions N    connections, each its own session, default 10\n"
                "  --agents M      agents per session, default 10\n"
                "  --seconds S     measurement window once every agent walks, default 10\n"
                "  --format F      frames as json or binary, default binary\n"
                "  --pid PID       primd's process: its CPU and memory go in the report\n"
                "  --seed N        random seed, default from the clock\n"
                "  --height H      goal height, metres, default 0.27\n"
                "  --msg-rate R    requests a second per connection (bursts of 2R), default 40\n"
                "  --threads T     client threads the connections are split over, 1..16 (at most\n"
                "                  N), default 2, or the number of online CPUs if fewer\n"
                "  --rate HZ       the sessions' tick rate, 30..240, default the server's\n"
                "Exit status: 0 ok, 1 connection failure, 2 bad arguments.\n");
}

static bool
parse_u64(const char *s, uint64_t lo, uint64_t hi, uint64_t *out)
{
    if (s[0] < '0' || s[0] > '9')
        return false;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno != 0 || *end != '\0' || v < lo || v > hi)
        return false;
    *out = v;
    return true;
}

static bool
parse_number(const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !isfinite(v) || v < lo || v > hi)
        return false;
    *out = v;
    return true;
}

static bool
parse_url(struct load_options *opt)
{
    static const char prefix[] = "ws://";
    if (strncmp(opt->url, prefix, sizeof(prefix) - 1) != 0)
        return false;
    const char *host = opt->url + sizeof(prefix) - 1;
    const char *slash = strchr(host, '/');
    const char *hend = slash != NULL ? slash : host + strlen(host);
    const char *colon = memchr(host, ':', (size_t)(hend - host));
    const char *nend = colon != NULL ? colon : hend;
    if (nend == host || (size_t)(nend - host) >= sizeof(opt->host))
        return false;
    memcpy(opt->host, host, (size_t)(nend - host));
    opt->host[nend - host] = '\0';
    opt->port = 80;
    if (colon != NULL) {
        char port[8];
        size_t n = (size_t)(hend - colon - 1);
        uint64_t v;
        if (n == 0 || n >= sizeof(port))
            return false;
        memcpy(port, colon + 1, n);
        port[n] = '\0';
        if (!parse_u64(port, 1, 65535, &v))
            return false;
        opt->port = (int)v;
    }
    int n = snprintf(opt->path, sizeof(opt->path), "%s", slash != NULL ? slash : "/");
    return n > 0 && (size_t)n < sizeof(opt->path);
}

/* 0, or the exit status: 2 after printing what was expected, -1 for --help. */
static int
parse_args(int argc, char **argv, struct load_options *opt)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    *opt = (struct load_options){
        .url = "ws://127.0.0.1:8081/v1/stream",
        .sessions = 10,
        .agents = 10,
        .seconds = 10.0,
        .format = LOAD_BINARY,
        .seed = (((uint64_t)ts.tv_sec * 1000000007u) ^ (uint64_t)ts.tv_nsec ^ (uint64_t)getpid()) &
                INT64_MAX,
        .height_m = 0.27,
        .msg_rate_per_s = 40.0,
        .threads = 0, /* the default, once the CPUs are known */
    };
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0) {
            usage(stdout);
            return -1;
        }
        char name[32];
        const char *value;
        const char *eq = strchr(arg, '=');
        if (strncmp(arg, "--", 2) != 0 || (eq != NULL && (size_t)(eq - arg) >= sizeof(name)) ||
            (eq == NULL && strlen(arg) >= sizeof(name))) {
            fprintf(stderr, "primload: unexpected argument '%s'; expected an option (--help)\n",
                    arg);
            return 2;
        }
        if (eq != NULL) {
            memcpy(name, arg, (size_t)(eq - arg));
            name[eq - arg] = '\0';
            value = eq + 1;
        } else {
            snprintf(name, sizeof(name), "%s", arg);
            if (i + 1 >= argc) {
                fprintf(stderr, "primload: %s: expected a value after it\n", name);
                return 2;
            }
            value = argv[++i];
        }
        uint64_t u;
        bool ok = true;
        const char *expected = NULL;
        if (strcmp(name, "--url") == 0) {
            opt->url = value;
            ok = parse_url(opt);
            expected = "a URL ws://HOST[:PORT][/PATH]";
        } else if (strcmp(name, "--sessions") == 0) {
            ok = parse_u64(value, 1, 100000, &u);
            opt->sessions = (size_t)u;
            expected = "an integer 1..100000";
        } else if (strcmp(name, "--agents") == 0) {
            ok = parse_u64(value, 0, 100000, &u);
            opt->agents = (size_t)u;
            expected = "an integer 0..100000";
        } else if (strcmp(name, "--seconds") == 0) {
            ok = parse_number(value, 0.1, 86400.0, &opt->seconds);
            expected = "a number of seconds 0.1..86400";
        } else if (strcmp(name, "--format") == 0) {
            ok = strcmp(value, "json") == 0 || strcmp(value, "binary") == 0;
            opt->format = strcmp(value, "json") == 0 ? LOAD_JSON : LOAD_BINARY;
            expected = "json or binary";
        } else if (strcmp(name, "--pid") == 0) {
            ok = parse_u64(value, 1, 4194304, &u);
            opt->pid = (long)u;
            expected = "a process id 1..4194304";
        } else if (strcmp(name, "--seed") == 0) {
            ok = parse_u64(value, 0, INT64_MAX, &opt->seed); /* JSON integers are signed */
            expected = "an integer 0..9223372036854775807";
        } else if (strcmp(name, "--height") == 0) {
            ok = parse_number(value, -1000.0, 1000.0, &opt->height_m);
            expected = "a height in metres, -1000..1000";
        } else if (strcmp(name, "--msg-rate") == 0) {
            ok = parse_number(value, 0.1, 10000.0, &opt->msg_rate_per_s);
            expected = "a number of requests a second 0.1..10000";
        } else if (strcmp(name, "--rate") == 0) {
            ok = parse_number(value, 30.0, 240.0, &opt->rate_hz);
            expected = "a rate in Hz, 30..240";
        } else if (strcmp(name, "--threads") == 0) {
            ok = parse_u64(value, 1, THREADS_MAX, &u);
            opt->threads = (size_t)u;
            expected = "an integer 1..16";
        } else {
            fprintf(stderr,
                    "primload: unknown option '%s'; expected one of --url, --sessions, --agents, "
                    "--seconds, --format, --pid, --seed, --height, --msg-rate, --threads, --rate\n",
                    name);
            return 2;
        }
        if (!ok) {
            fprintf(stderr, "primload: %s: expected %s, got '%s'\n", name, expected, value);
            return 2;
        }
    }
    if (!parse_url(opt)) { /* the default */
        fprintf(stderr, "primload: --url: expected a URL ws://HOST[:PORT][/PATH]\n");
        return 2;
    }
    if (opt->threads == 0) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        opt->threads = cpus >= 1 && cpus < 2 ? (size_t)cpus : 2;
    }
    if (opt->threads > opt->sessions)
        opt->threads = opt->sessions;
    if (opt->pid > 0 && !proc_sample(opt->pid).ok) {
        fprintf(stderr, "primload: --pid %ld: expected a running process (cannot read /proc/%ld)\n",
                opt->pid, opt->pid);
        return 2;
    }
    return 0;
}

/* ---- main ---- */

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
    for (size_t i = t->first; i < t->first + t->n_conns && load_phase(load) != PHASE_DONE; i++) {
        struct conn *c = &load->conns[i];
        if (prim_client_new(&c->client, t->loop, &options, &client_callbacks, c, &err) < 0) {
            fprintf(stderr, "primload: connection %zu to %s failed: %s\n", i, opt->url, err.text);
            fail(load, 1);
        }
    }
    double next_tick = now_s() + LOAD_TICK_S;
    while (load_phase(load) != PHASE_DONE) {
        double wait_ms = ceil((next_tick - now_s()) * 1e3);
        if (prim_client_loop_service(t->loop, wait_ms > 0.0 ? (int)wait_ms : 0, &err) < 0) {
            fprintf(stderr, "primload: thread %zu: %s\n", t->index, err.text);
            fail(load, 1);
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
main(int argc, char **argv)
{
    struct load *load = calloc(1, sizeof(*load));
    if (load == NULL) {
        fprintf(stderr, "primload: out of memory\n");
        return 1;
    }
    int status = parse_args(argc, argv, &load->opt);
    if (status != 0) {
        free(load);
        return status < 0 ? 0 : status;
    }
    status = 1;
    const struct load_options *opt = &load->opt;
    atomic_init(&load->phase, PHASE_CONNECTING);
    atomic_init(&load->exit_code, 0);
    atomic_init(&load->welcomed, 0);
    atomic_init(&load->closed, 0);

    load->conns = calloc(opt->sessions, sizeof(*load->conns));
    load->threads = calloc(opt->threads, sizeof(*load->threads));
    if (load->conns == NULL || load->threads == NULL) {
        fprintf(stderr, "primload: out of memory\n");
        goto out_conns;
    }
    for (size_t k = 0; k < opt->threads; k++) {
        struct load_thread *t = &load->threads[k];
        t->load = load;
        t->index = k;
        t->first = k * opt->sessions / opt->threads;
        t->n_conns = (k + 1) * opt->sessions / opt->threads - t->first;
        atomic_init(&t->frames, 0);
        atomic_init(&t->gaps, 0);
        atomic_init(&t->goals_sent, 0);
        atomic_init(&t->reached, 0);
        for (size_t i = t->first; i < t->first + t->n_conns; i++)
            load->conns[i].thread = t;
    }
    for (size_t i = 0; i < opt->sessions; i++) {
        struct conn *c = &load->conns[i];
        c->load = load;
        c->index = i;
        c->agents = calloc(opt->agents ? opt->agents : 1, sizeof(*c->agents));
        c->goal_ring = calloc(opt->agents ? opt->agents : 1, sizeof(*c->goal_ring));
        c->hist = calloc(HIST_BINS, sizeof(*c->hist));
        if (c->agents == NULL || c->goal_ring == NULL || c->hist == NULL) {
            fprintf(stderr, "primload: out of memory\n");
            goto out_conns;
        }
        for (size_t k = 0; k < opt->agents; k++)
            c->agents[k].rng = rng_seed(opt->seed, i, k);
    }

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
            goto out_loops;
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
            fail(load, 1);
            break;
        }
        t->started = true;
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    thread_run(&load->threads[0]);
    for (size_t k = 1; k < opt->threads; k++)
        if (load->threads[k].started)
            pthread_join(load->threads[k].tid, NULL);

    if (atomic_load(&load->exit_code) == 0) {
        json_t *r = report(load);
        if (r == NULL || json_dumpf(r, stdout, JSON_INDENT(2) | JSON_REAL_PRECISION(6)) != 0) {
            fprintf(stderr, "primload: cannot write the report\n");
            atomic_store(&load->exit_code, 1);
        } else {
            fputc('\n', stdout);
        }
        json_decref(r);
    }
    status = atomic_load(&load->exit_code);
out_loops:
    for (size_t i = 0; i < opt->sessions; i++)
        prim_client_free(load->conns[i].client);
    for (size_t k = 0; k < opt->threads; k++)
        prim_client_loop_free(load->threads[k].loop);
out_conns:
    for (size_t i = 0; load->conns != NULL && i < opt->sessions; i++) {
        free(load->conns[i].agents);
        free(load->conns[i].goal_ring);
        free(load->conns[i].hist);
    }
    free(load->conns);
    free(load->threads);
    free(load);
    return status;
}
