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
 * holding everything longer. Binary frames are checked as they stream in: magic, seq and the
 * length implied by the agent records, without reassembly. JSON frames are not parsed: the
 * first HEAD_MAX bytes are scanned for "type" and "seq" (primd writes them first), anything
 * else (welcome, replies, events, errors) is reassembled and parsed by jansson.
 *
 * At the end each connection says `bye` and the server closes it (1000). primd accepts 32
 * connections and 16 sessions from one address by default, and 2,000 agents in them: more need
 * its --max-connections-per-ip, --max-sessions-per-ip and --max-agents-per-ip.
 *
 * The connections are libwebsockets RAW sockets that speak WebSocket through clients/c/ws.c. With
 * lws 4.1's own client, which parses a payload byte at a time, primload took 55 % of a core at
 * 50 x 100 binary (89 MB/s), 43 % in user space, from the primd it measured on the same
 * machine; this way it takes 21 %, 6 % in user space.
 *
 * The connections are split over T client threads (--threads, contiguous ranges of them), each
 * with a libwebsockets context of its own (lws is built with LWS_MAX_SMP=1: a context is used
 * from its thread only), whose lws_service() runs its callbacks and its 10 ms timer that paces
 * its requests; thread 0 is the main thread, and its timer also moves the run through its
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
#include <libwebsockets.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <time.h>
#include <unistd.h>

#include "ws.h"

#define LOAD_PI 3.14159265358979323846
#define LOAD_FIELD_M 20.0   /* agents start within this radius of the origin */
#define LOAD_GOAL_MIN_M 2.0 /* goals are this far from the agent, or more */
#define LOAD_GOAL_MAX_M 8.0
#define LOAD_TICK_US 10000        /* timer period: pacing, progress, phases */
#define LOAD_CONNECT_TIMEOUT_S 10 /* every session welcomed by then, or exit 1 */
/* Every agent walking by then, or exit 1: this plus twice the time the request budget needs
 * for the spawns and first goals. */
#define LOAD_RAMP_SLACK_S 10.0
#define LOAD_CLOSE_TIMEOUT_S 2.0 /* after bye, how long to wait for the server's close */
#define HIST_BINS 10000          /* 0.1 ms bins from 0 to 1 s; the last also holds longer */
#define HIST_BIN_MS 0.1
#define HEAD_MAX 256          /* bytes of a text message scanned before deciding its fate */
#define RX_MAX (16u << 20)    /* largest text message reassembled */
#define BIN_HEADER 24         /* binary frame header, bytes */
#define BIN_RECORD_FIXED 292  /* a binary agent record without its padded id, bytes */
#define BIN_MAGIC 0x314D5250u /* "PRM1" */
#define TX_MAX 512            /* longest request */
#define TX_BUF 2048           /* a request framed, or the handshake's GET */
#define MASK_POOL 1024        /* random bytes drawn at once for the frames' masks */
#define RX_CHUNK (64 * 1024)  /* lws rx buffer: frames come in chunks of this */
#define THREADS_MAX 16        /* --threads at most */
#define ERRORS_MAX 32         /* distinct error codes counted, "other" included */

enum load_format { LOAD_JSON, LOAD_BINARY };

enum load_phase {
    PHASE_CONNECTING, /* waiting for every welcome */
    PHASE_RAMPING,    /* spawns and first goals going out */
    PHASE_RUNNING,    /* the measurement window */
    PHASE_CLOSING,    /* bye sent, waiting for the closes */
    PHASE_DONE,
};

enum conn_state { CONN_CONNECTING, CONN_OPEN, CONN_JOINED, CONN_CLOSED };

enum rx_mode {
    RX_UNKNOWN, /* text, fewer than HEAD_MAX bytes in so far */
    RX_FRAME,   /* text frame, seq known from the head: the rest is skipped */
    RX_FULL,    /* text to reassemble and parse */
    RX_BAD,     /* too big: dropped */
};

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
    struct lws *wsi;
    size_t index;
    enum conn_state state;
    struct prim_client__ws ws; /* the WebSocket framing over the RAW connection */
    bool upgrade_sent;   /* the handshake's GET is out */
    bool close_due;      /* the server's close is to be answered */
    bool pong_due;       /* a ping is to be answered with pong[0 .. pong_len) */
    unsigned char pong[WS_CLIENT_CONTROL_MAX];
    size_t pong_len;
    bool hello_sent, bye_sent;
    double rate_hz; /* from welcome, Hz */
    size_t next_spawn;
    struct load_agent *agents; /* [load->opt.agents] */
    size_t *goal_ring;         /* agents waiting for a goal, [load->opt.agents] */
    size_t goal_head, goal_len;
    double tokens, tokens_at; /* request budget: tokens, and when last refilled (s) */

    /* The message arriving. */
    bool rx_binary;
    enum rx_mode mode;
    uint32_t rx_seq;   /* RX_FRAME: the seq read from the head */
    unsigned char *rx; /* text: the head, or the whole message in RX_FULL */
    size_t rx_len, rx_cap;
    uint64_t bin_off; /* binary: bytes of the message in so far */
    unsigned char bin_hdr[BIN_HEADER];
    uint64_t bin_next_rec;  /* binary: offset of the next record, valid once the header is in */
    uint32_t bin_recs_left; /* records not yet walked */
    unsigned char bin_rec[2];
    int bin_rec_have; /* bytes of the next record's id_length in so far, 0..2 */
    bool bin_bad;

    uint64_t ramp_frames, ramp_gaps; /* in the ramp */

    /* Counters of the window. */
    bool have_seq;
    uint32_t last_seq;
    bool have_arrival;
    double last_arrival_s;
    uint64_t frames, gaps, stale, bad_frames;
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

/* A client thread: its context and timer, and the totals of its connections. The _Atomic
 * totals have one writer, the thread, and are read by thread 0's progress line. */
struct load_thread {
    struct load *load;
    size_t index;
    pthread_t tid; /* not for thread 0, the main thread */
    bool started;  /* tid is a thread to join */
    struct lws_context *ctx;
    lws_sorted_usec_list_t tick;
    size_t first, n_conns; /* its connections: load->conns[first .. first + n_conns) */
    _Atomic uint64_t frames, gaps, goals_sent, reached;
    uint64_t spawns_sent, lost;
    struct error_table errors;
    char request[TX_MAX];
    unsigned char tx[LWS_PRE + TX_BUF];
    unsigned char masks[MASK_POOL]; /* from getrandom(); masks_used of them spent */
    size_t masks_used;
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
    if (c->state == CONN_OPEN)
        return !c->hello_sent;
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

/* Writes the connection's next request into out; its length, 0 if there is none. */
static size_t
conn_next_request(struct conn *c, char *out, size_t cap)
{
    struct load *load = c->load;
    int n = 0;
    if (c->state == CONN_OPEN && !c->hello_sent) {
        char rate[32] = "";
        if (load->opt.rate_hz > 0.0)
            snprintf(rate, sizeof(rate), ",\"rate_hz\":%g", load->opt.rate_hz);
        n = snprintf(out, cap, "{\"type\":\"hello\",\"req\":%zu,\"format\":\"%s\"%s}", c->index,
                     load->opt.format == LOAD_BINARY ? "binary" : "json", rate);
        c->hello_sent = true;
    } else if (c->state != CONN_JOINED || c->bye_sent) {
        return 0;
    } else if (load_phase(load) == PHASE_CLOSING) {
        n = snprintf(out, cap, "{\"type\":\"bye\"}");
        c->bye_sent = true;
    } else if (c->goal_len > 0) {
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
        n = snprintf(out, cap, "{\"type\":\"goal\",\"id\":\"a%zu\",\"target\":[%.4f,%.4f,%.4f]}", i,
                     x, load->opt.height_m, z);
        bump(&c->thread->goals_sent, 1);
    } else if (c->next_spawn < load->opt.agents) {
        size_t i = c->next_spawn++;
        struct load_agent *a = &c->agents[i];
        double r = LOAD_FIELD_M * sqrt(rng_unit(&a->rng)); /* uniform over the disc */
        double angle = 2.0 * LOAD_PI * rng_unit(&a->rng);
        double heading = LOAD_PI * (2.0 * rng_unit(&a->rng) - 1.0);
        a->x_m = r * sin(angle);
        a->z_m = r * cos(angle);
        n = snprintf(out, cap,
                     "{\"type\":\"spawn\",\"id\":\"a%zu\",\"position\":[%.4f,%.4f],"
                     "\"heading_rad\":%.4f}",
                     i, a->x_m, a->z_m, heading);
        c->thread->spawns_sent++;
    }
    return n > 0 && (size_t)n < cap ? (size_t)n : 0;
}

static void
conn_refill(struct conn *c, double now)
{
    double rate = c->load->opt.msg_rate_per_s;
    c->tokens = fmin(2.0 * rate, c->tokens + (now - c->tokens_at) * rate);
    c->tokens_at = now;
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

/* Where the value of member "key" starts in s[0..n), past the colon and blanks; NULL if it is
 * not there. Matches a key only: the string "key" as a value is followed by , ] or }. */
static const char *
scan_member(const char *s, size_t n, const char *key)
{
    size_t k = strlen(key);
    for (size_t i = 0; i + k + 2 < n; i++) {
        if (s[i] != '"' || memcmp(s + i + 1, key, k) != 0 || s[i + 1 + k] != '"')
            continue;
        size_t j = i + k + 2;
        while (j < n && (s[j] == ' ' || s[j] == '\t' || s[j] == '\n' || s[j] == '\r'))
            j++;
        if (j >= n || s[j] != ':')
            continue;
        j++;
        while (j < n && (s[j] == ' ' || s[j] == '\t' || s[j] == '\n' || s[j] == '\r'))
            j++;
        return j < n ? s + j : NULL;
    }
    return NULL;
}

/* Is the head s[0..n) a frame whose seq it shows? */
static bool
scan_frame_head(const char *s, size_t n, uint32_t *seq)
{
    const char *end = s + n;
    const char *v = scan_member(s, n, "type");
    if (v == NULL || (size_t)(end - v) < 7 || memcmp(v, "\"frame\"", 7) != 0)
        return false;
    v = scan_member(s, n, "seq");
    if (v == NULL || *v < '0' || *v > '9')
        return false;
    uint64_t x = 0;
    while (v < end && *v >= '0' && *v <= '9' && x <= UINT32_MAX)
        x = 10 * x + (uint64_t)(*v++ - '0');
    if (v == end || x > UINT32_MAX) /* cut off by the head's end, or beyond 2^32 */
        return false;
    *seq = (uint32_t)x;
    return true;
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

static void
on_message(struct conn *c, const json_t *msg)
{
    struct load *load = c->load;
    const char *type = json_string_value(json_object_get(msg, "type"));
    if (type == NULL)
        return;
    size_t agent;
    if (strcmp(type, "frame") == 0) {
        json_int_t seq = json_integer_value(json_object_get(msg, "seq"));
        on_frame(c, (uint32_t)seq);
    } else if (strcmp(type, "welcome") == 0) {
        if (c->state == CONN_JOINED)
            return;
        c->state = CONN_JOINED;
        c->rate_hz = json_number_value(json_object_get(msg, "rate_hz"));
        atomic_fetch_add(&load->welcomed, 1); /* releases rate_hz to start_window() */
        lws_callback_on_writable(c->wsi);
    } else if (strcmp(type, "spawned") == 0) {
        if (agent_index(load, json_string_value(json_object_get(msg, "id")), &agent)) {
            conn_queue_goal(c, agent);
            lws_callback_on_writable(c->wsi);
        }
    } else if (strcmp(type, "reached") == 0) {
        bump(&c->thread->reached, 1);
        if (agent_index(load, json_string_value(json_object_get(msg, "id")), &agent)) {
            conn_queue_goal(c, agent);
            lws_callback_on_writable(c->wsi);
        }
    } else if (strcmp(type, "error") == 0) {
        const char *code = json_string_value(json_object_get(msg, "code"));
        count_error(&c->thread->errors, code != NULL ? code : "(none)", 1);
        if (c->state != CONN_JOINED) {
            const char *text = json_string_value(json_object_get(msg, "message"));
            bool per_address = text != NULL && strstr(text, "your address") != NULL;
            fprintf(stderr, "primload: connection %zu: hello refused: %s: %s%s\n", c->index,
                    code != NULL ? code : "(no code)", text != NULL ? text : "",
                    per_address ? " (primd keeps 16 sessions from one address by default, the "
                                  "last runs' lingering ones included: raise its "
                                  "--max-sessions-per-ip)"
                                : "");
            fail(load, 1);
        }
    }
    /* plan, replanned, despawned: nothing to do */
}

static void
rx_append(struct conn *c, const unsigned char *p, size_t len)
{
    if (c->mode == RX_BAD)
        return;
    if (c->rx_len + len > RX_MAX) {
        c->mode = RX_BAD;
        return;
    }
    if (c->rx_len + len > c->rx_cap) {
        size_t cap = c->rx_cap ? c->rx_cap : 4096;
        while (cap < c->rx_len + len)
            cap *= 2;
        unsigned char *rx = realloc(c->rx, cap);
        if (rx == NULL) {
            c->mode = RX_BAD;
            return;
        }
        c->rx = rx;
        c->rx_cap = cap;
    }
    memcpy(c->rx + c->rx_len, p, len);
    c->rx_len += len;
}

static void
rx_text(struct conn *c, const unsigned char *p, size_t len, bool final)
{
    if (c->mode == RX_UNKNOWN) {
        size_t k = len < HEAD_MAX - c->rx_len ? len : HEAD_MAX - c->rx_len;
        rx_append(c, p, k);
        p += k;
        len -= k;
        if (c->mode == RX_UNKNOWN && (c->rx_len >= HEAD_MAX || final))
            c->mode =
                scan_frame_head((const char *)c->rx, c->rx_len, &c->rx_seq) ? RX_FRAME : RX_FULL;
    }
    if (c->mode == RX_FULL)
        rx_append(c, p, len);
    if (!final)
        return;
    if (c->mode == RX_FRAME) {
        on_frame(c, c->rx_seq);
    } else if (c->mode == RX_FULL) {
        json_t *msg = json_loadb((const char *)c->rx, c->rx_len, 0, NULL);
        if (msg != NULL)
            on_message(c, msg);
        else
            c->bad_frames++;
        json_decref(msg);
    } else {
        c->bad_frames++;
    }
    c->rx_len = 0;
    c->mode = RX_UNKNOWN;
}

static uint32_t
get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* Walks a binary frame as it streams in: the header, then each record's id_length, which says
 * where the next record starts. The message is valid if it ends where the last record does. */
static void
rx_binary(struct conn *c, const unsigned char *p, size_t len, bool final)
{
    uint64_t start = c->bin_off, end = c->bin_off + len;
    if (!c->bin_bad && start < BIN_HEADER) {
        size_t k = len < BIN_HEADER - start ? len : (size_t)(BIN_HEADER - start);
        memcpy(c->bin_hdr + start, p, k);
        if (start + k == BIN_HEADER) {
            if (get_u32(c->bin_hdr) != BIN_MAGIC)
                c->bin_bad = true;
            c->bin_recs_left = get_u32(c->bin_hdr + 16);
            c->bin_next_rec = BIN_HEADER;
            c->bin_rec_have = 0;
        }
    }
    while (!c->bin_bad && end >= BIN_HEADER && c->bin_recs_left > 0 && c->bin_next_rec < end) {
        while (c->bin_rec_have < 2 && c->bin_next_rec + (uint64_t)c->bin_rec_have < end) {
            c->bin_rec[c->bin_rec_have] = p[c->bin_next_rec + (uint64_t)c->bin_rec_have - start];
            c->bin_rec_have++;
        }
        if (c->bin_rec_have < 2)
            break;
        unsigned id_len = (unsigned)c->bin_rec[0] | (unsigned)c->bin_rec[1] << 8;
        if (id_len < 1 || id_len > 64) {
            c->bin_bad = true;
            break;
        }
        c->bin_next_rec += BIN_RECORD_FIXED + ((id_len + 3u) & ~3u);
        c->bin_rec_have = 0;
        c->bin_recs_left--;
    }
    c->bin_off = end;
    if (!final)
        return;
    if (!c->bin_bad && end >= BIN_HEADER && c->bin_recs_left == 0 && c->bin_next_rec == end)
        on_frame(c, get_u32(c->bin_hdr + 4));
    else
        c->bad_frames++;
    c->bin_off = 0;
    c->bin_bad = false;
}

/* ---- the WebSocket connection ---- */

/* Fills p with n bytes from the kernel's random source; -1 if it has none. */
static int
random_bytes(unsigned char *p, size_t n)
{
    while (n > 0) {
        ssize_t got = getrandom(p, n, 0);
        if (got < 0 && errno != EINTR)
            return -1;
        if (got > 0) {
            p += got;
            n -= (size_t)got;
        }
    }
    return 0;
}

/* A frame's mask: four unpredictable bytes (RFC 6455 5.3), from the thread's pool. */
static int
next_mask(struct load_thread *t, unsigned char mask[4])
{
    if (t->masks_used + 4 > MASK_POOL) {
        if (random_bytes(t->masks, MASK_POOL) < 0)
            return -1;
        t->masks_used = 0;
    }
    memcpy(mask, t->masks + t->masks_used, 4);
    t->masks_used += 4;
    return 0;
}

static void
ws_opened(void *user)
{
    struct conn *c = user;
    c->state = CONN_OPEN;
    lws_callback_on_writable(c->wsi);
}

static void
ws_data(void *user, bool binary, bool first, bool final, const unsigned char *p, size_t n)
{
    struct conn *c = user;
    if (first)
        c->rx_binary = binary;
    if (c->rx_binary)
        rx_binary(c, p, n, final);
    else
        rx_text(c, p, n, final);
}

static void
ws_pinged(void *user, const unsigned char *p, size_t n)
{
    struct conn *c = user;
    memcpy(c->pong, p, n);
    c->pong_len = n;
    c->pong_due = true;
    lws_callback_on_writable(c->wsi);
}

/* The server's close: answered with its code, then the server closes the socket. */
static void
ws_closed(void *user, int code)
{
    struct conn *c = user;
    c->close_code = code;
    c->close_due = true;
    lws_callback_on_writable(c->wsi);
}

static const struct prim_client__ws_events conn_events = {ws_opened, ws_data, ws_pinged, ws_closed};

/* Writes what the connection has to send next, the most urgent first: the handshake's GET,
 * the answer to the server's close, a pong, then a request if the budget allows. Returns -1
 * if the connection is to be closed. */
static int
conn_write(struct conn *c)
{
    struct load_thread *t = c->thread;
    const struct load_options *opt = &c->load->opt;
    unsigned char *tx = t->tx + LWS_PRE, mask[4];
    size_t n;
    if (!c->upgrade_sent) {
        unsigned char key[WS_CLIENT_KEY_BYTES];
        if (random_bytes(key, sizeof(key)) < 0)
            return -1;
        /* No Origin: primload is no browser's page (primd takes such clients by default). */
        n = prim_client__ws_start(&c->ws, key, opt->host, opt->port, opt->path, NULL, "prim.v1",
                            (char *)tx, TX_BUF);
        c->upgrade_sent = true;
    } else if (c->close_due) {
        unsigned char code[2] = {(unsigned char)(c->close_code >> 8), (unsigned char)c->close_code};
        if (next_mask(t, mask) < 0)
            return -1;
        n = prim_client__ws_frame(tx, TX_BUF, WS_OP_CLOSE, code, c->close_code == 1005 ? 0 : 2, mask);
        c->close_due = false;
    } else if (c->ws.state != WS_CLIENT_OPEN) {
        return 0;
    } else if (c->pong_due) {
        if (next_mask(t, mask) < 0)
            return -1;
        n = prim_client__ws_frame(tx, TX_BUF, WS_OP_PONG, c->pong, c->pong_len, mask);
        c->pong_due = false;
    } else {
        conn_refill(c, now_s());
        if (c->tokens < 1.0)
            return 0; /* the timer asks again once the bucket has refilled */
        size_t len = conn_next_request(c, t->request, TX_MAX);
        if (len == 0)
            return 0;
        if (next_mask(t, mask) < 0)
            return -1;
        n = prim_client__ws_frame(tx, TX_BUF, WS_OP_TEXT, t->request, len, mask);
        c->tokens -= 1.0;
    }
    if (n == 0 || lws_write(c->wsi, tx, n, LWS_WRITE_RAW) < (int)n)
        return -1;
    if (c->ws.state == WS_CLIENT_OPEN && (c->pong_due || (c->tokens >= 1.0 && conn_pending(c))))
        lws_callback_on_writable(c->wsi);
    return 0;
}

/* ---- libwebsockets ---- */

/* What a refusal of the 33rd connection most likely means. */
static const char *
limit_hint(const struct conn *c)
{
    return c->index >= 32 ? " (primd refuses the 33rd connection from one address by default: "
                            "raise its --max-connections-per-ip)"
                          : "";
}

/* The connections are lws RAW sockets: lws connects, polls, reads and writes, and clients/c/ws.c
 * speaks WebSocket over them. */
static int
callback(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    (void)user;
    struct conn *c = lws_get_opaque_user_data(wsi);
    if (c == NULL)
        return 0;
    struct load *load = c->load;

    switch (reason) {
    case LWS_CALLBACK_CLIENT_CONNECTION_ERROR:
        if (c->state == CONN_CLOSED)
            break;
        c->state = CONN_CLOSED;
        c->wsi = NULL;
        atomic_fetch_add(&load->closed, 1);
        if (load_phase(load) == PHASE_DONE)
            break; /* one failure is enough to tell, and the rest are its consequence */
        fprintf(stderr, "primload: connection %zu to %s failed: %s%s\n", c->index, load->opt.url,
                in != NULL ? (const char *)in : "no reason given", limit_hint(c));
        fail(load, 1);
        break;

    case LWS_CALLBACK_RAW_CONNECTED:
        lws_callback_on_writable(wsi);
        break;

    case LWS_CALLBACK_RAW_RX:
        if (prim_client__ws_receive(&c->ws, in, len, &conn_events, c) < 0) {
            fprintf(stderr, "primload: connection %zu: %s%s\n", c->index, c->ws.error,
                    c->state == CONN_CONNECTING ? limit_hint(c) : "");
            return -1;
        }
        break;

    case LWS_CALLBACK_RAW_WRITEABLE:
        return conn_write(c);

    case LWS_CALLBACK_RAW_CLOSE:
        if (c->state == CONN_CLOSED)
            break;
        c->state = CONN_CLOSED;
        c->wsi = NULL;
        atomic_fetch_add(&load->closed, 1);
        enum load_phase phase = load_phase(load);
        if (c->ws.state == WS_CLIENT_FAILED && phase < PHASE_RUNNING) {
            fail(load, 1); /* why is said already */
        } else if (c->ws.state == WS_CLIENT_HANDSHAKE && phase == PHASE_CONNECTING) {
            fprintf(stderr,
                    "primload: connection %zu: the server closed it without answering the "
                    "handshake (is the path right?)\n",
                    c->index);
            fail(load, 1);
        } else if (phase == PHASE_CONNECTING) {
            fprintf(stderr, "primload: connection %zu closed before its welcome (code %d)%s\n",
                    c->index, c->close_code, limit_hint(c));
            fail(load, 1);
        } else if (phase == PHASE_RAMPING) {
            fprintf(stderr, "primload: connection %zu closed before its agents walked (code %d)\n",
                    c->index, c->close_code);
            fail(load, 1);
        } else if (phase == PHASE_RUNNING) {
            c->thread->lost++;
            fprintf(stderr, "primload: connection %zu closed by the server (code %d)\n", c->index,
                    c->close_code);
        }
        break;

    default:
        break;
    }
    return 0;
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
    for (size_t i = t->first; i < t->first + t->n_conns; i++) {
        struct conn *c = &load->conns[i];
        if (c->state == CONN_JOINED)
            lws_callback_on_writable(c->wsi);
    }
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
on_tick(lws_sorted_usec_list_t *sul)
{
    struct load_thread *t = lws_container_of(sul, struct load_thread, tick);
    struct load *load = t->load;
    double now = now_s();

    for (size_t i = t->first; i < t->first + t->n_conns; i++) {
        struct conn *c = &load->conns[i];
        if (c->state != CONN_OPEN && c->state != CONN_JOINED)
            continue;
        conn_refill(c, now);
        if (c->tokens >= 1.0 && conn_pending(c))
            lws_callback_on_writable(c->wsi);
    }
    if (t->index == 0)
        lead(t, now);
    /* also when done: the timer runs before lws_service() polls, and its next expiry is what
     * bounds that poll, so without it the loop would notice only after lws's idle limit */
    lws_sul_schedule(t->ctx, 0, &t->tick, on_tick, LOAD_TICK_US);
}

static void
log_emit(int level, const char *line)
{
    (void)level;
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
        bad += c->bad_frames;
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

static const struct lws_protocols protocols[] = {
    {.name = "prim.v1", .callback = callback, .rx_buffer_size = RX_CHUNK},
    {.name = NULL},
};

/* Connects the thread's connections and serves them, in its own context, until the run is
 * done. */
static void
thread_run(struct load_thread *t)
{
    struct load *load = t->load;
    const struct load_options *opt = &load->opt;
    for (size_t i = t->first; i < t->first + t->n_conns && load_phase(load) != PHASE_DONE; i++) {
        struct conn *c = &load->conns[i];
        struct lws_client_connect_info ci;
        memset(&ci, 0, sizeof(ci));
        ci.context = t->ctx;
        ci.address = opt->host;
        ci.port = opt->port;
        ci.host = opt->host;
        ci.method = "RAW";
        ci.local_protocol_name = "prim.v1";
        ci.opaque_user_data = c;
        ci.pwsi = &c->wsi;
        if (lws_client_connect_via_info(&ci) == NULL && c->state != CONN_CLOSED) {
            fprintf(stderr, "primload: connection %zu to %s failed\n", i, opt->url);
            fail(load, 1);
        }
    }
    if (load_phase(load) != PHASE_DONE)
        lws_sul_schedule(t->ctx, 0, &t->tick, on_tick, LOAD_TICK_US);
    while (load_phase(load) != PHASE_DONE) {
        if (lws_service(t->ctx, 0) < 0) {
            fprintf(stderr, "primload: thread %zu: lws_service() failed\n", t->index);
            fail(load, 1);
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
        t->masks_used = MASK_POOL; /* drawn at the first frame */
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

    lws_set_log_level(LLL_ERR, log_emit);
    for (size_t k = 0; k < opt->threads; k++) {
        struct load_thread *t = &load->threads[k];
        struct lws_context_creation_info info;
        memset(&info, 0, sizeof(info));
        info.port = CONTEXT_PORT_NO_LISTEN;
        info.protocols = protocols;
        info.gid = (gid_t)-1;
        info.uid = (uid_t)-1;
        info.pt_serv_buf_size = RX_CHUNK;
        info.max_http_header_pool = (unsigned short)(t->n_conns < 1024 ? t->n_conns : 1024);
        t->ctx = lws_create_context(&info);
        if (t->ctx == NULL) {
            fprintf(stderr, "primload: cannot create the libwebsockets context\n");
            goto out_contexts;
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
out_contexts:
    for (size_t k = 0; k < opt->threads; k++)
        if (load->threads[k].ctx != NULL)
            lws_context_destroy(load->threads[k].ctx);
out_conns:
    for (size_t i = 0; load->conns != NULL && i < opt->sessions; i++) {
        free(load->conns[i].agents);
        free(load->conns[i].goal_ring);
        free(load->conns[i].hist);
        free(load->conns[i].rx);
    }
    free(load->conns);
    free(load->threads);
    free(load);
    return status;
}
