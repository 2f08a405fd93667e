/* SPDX-License-Identifier: MIT */
/*
 * conn.c - one of primload's connections, a viewer of a session of its own: its agents, the
 * requests it sends for them and what it counts of the frames it receives.
 *
 * Each agent draws its spawn point and goals from a random stream of its own, seeded by
 * --seed, its connection and its index, so a seed gives the same walks whatever T and the
 * timing. Requests keep to a client-side token bucket of R a second, bursts of 2R, below
 * primd's default budget of 50 and 100, so the load never meets `rate_limited`.
 *
 * In the window a connection counts the frames it gets, the seqs it never saw (a jump from s
 * to s + k is k - 1 gaps) and the interval between consecutive frames' arrival
 * (CLOCK_MONOTONIC, taken when a frame's last byte is in), into a histogram of 0.1 ms bins up
 * to 1 s, the last bin holding everything longer; in the ramp only frames and gaps. The frames
 * are counted, not decoded (libprim-client's PRIM_CLIENT_FRAMES_COUNT): a binary frame's
 * magic, records and length are checked, a JSON frame's first 256 bytes scanned for "type"
 * and "seq" (primd writes them first); anything else (welcome, replies, events, errors) is
 * parsed, and a message that fails is a bad frame.
 *
 * The connections are libprim-client's (clients/c/prim-client.h), which speaks WebSocket over
 * libwebsockets RAW sockets itself: lws 4.1's own client parses a payload byte at a time and
 * took more than half a core from the primd it measured on the same machine, a few times
 * what this way takes (tests/bench/README.md). A connection's callbacks run on its thread.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "primload.h"

#define LOAD_PI 3.14159265358979323846
#define LOAD_FIELD_M 20.0   /* agents start within this radius of the origin */
#define LOAD_GOAL_MIN_M 2.0 /* goals are this far from the agent, or more */
#define LOAD_GOAL_MAX_M 8.0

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

/* The agent's own stream: the seed mixed with (connection, agent) by splitmix64's finaliser,
 * one state per pair (both are below 2^32). */
static uint64_t
rng_seed(uint64_t seed, size_t conn, size_t agent)
{
    uint64_t key = (uint64_t)conn << 32 | (uint64_t)agent;
    return seed ^ rng_next(&key);
}

/* ---- requests ---- */

static bool
conn_pending(const struct conn *c)
{
    const struct load *load = c->load;
    if (c->state != CONN_JOINED || c->bye_sent)
        return false;
    if (primload_phase(load) == PHASE_CLOSING)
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
    if (primload_phase(load) == PHASE_CLOSING) {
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
        primload_bump(&c->thread->goals_sent, 1);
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

void
primload_conn_pump(struct conn *c, double now)
{
    conn_refill(c, now);
    while (c->tokens >= 1.0 && conn_pending(c)) {
        struct prim_client_error err;
        int rc = conn_send_next(c, &err);
        if (rc == PRIM_CLIENT_ECLOSED)
            return; /* closing: the closed callback tells */
        if (rc < 0) {
            fprintf(stderr, "primload: connection %zu: %s\n", c->index, err.text);
            primload_fail(c->load, 1);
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
    enum load_phase phase = primload_phase(load);
    if (phase == PHASE_RAMPING) {
        c->ramp_frames++;
        uint32_t step = seq - c->last_seq;
        if (c->have_seq && step > 1 && step <= UINT32_MAX / 2)
            c->ramp_gaps += step - 1;
    } else if (phase == PHASE_RUNNING && now < load->t_end_s) {
        c->frames++;
        primload_bump(&c->thread->frames, 1);
        if (c->have_seq) {
            uint32_t step = seq - c->last_seq; /* modulo 2^32, as the binary seq */
            if (step == 0 || step > UINT32_MAX / 2) {
                c->stale++; /* a repeat or a step back: not expected from primd */
            } else {
                c->gaps += step - 1;
                primload_bump(&c->thread->gaps, step - 1);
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
    primload_conn_pump(c, now_s());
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
            primload_conn_pump(c, now_s());
        }
    } else if (e->type == PRIM_CLIENT_EVENT_REACHED) {
        primload_bump(&c->thread->reached, 1);
        if (agent_index(load, e->id, &agent)) {
            conn_queue_goal(c, agent);
            primload_conn_pump(c, now_s());
        }
    } else if (e->type == PRIM_CLIENT_EVENT_ERROR) {
        primload_count_error(&c->thread->errors, e->code, 1);
        if (c->state != CONN_JOINED) {
            bool per_address = strstr(e->message, "your address") != NULL;
            fprintf(stderr, "primload: connection %zu: hello refused: %s: %s%s\n", c->index,
                    e->code, e->message,
                    per_address ? " (primd keeps 16 sessions from one address by default, the "
                                  "last runs' lingering ones included: raise its "
                                  "--max-sessions-per-ip)"
                                : "");
            primload_fail(load, 1);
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
    enum load_phase phase = primload_phase(load);
    if (phase == PHASE_DONE)
        return; /* one failure is enough to tell, and the rest are its consequence */
    if (why->status == PRIM_CLIENT_ECONNECT) {
        fprintf(stderr, "primload: connection %zu to %s failed: %s%s\n", c->index, load->opt.url,
                why->text, limit_hint(c));
        primload_fail(load, 1);
    } else if (why->status != 0 && phase < PHASE_RUNNING) {
        fprintf(stderr, "primload: connection %zu: %s\n", c->index, why->text);
        primload_fail(load, 1);
    } else if (phase == PHASE_CONNECTING) {
        fprintf(stderr, "primload: connection %zu closed before its welcome (code %d)%s\n",
                c->index, close_code, was == CONN_CONNECTING ? limit_hint(c) : "");
        primload_fail(load, 1);
    } else if (phase == PHASE_RAMPING) {
        fprintf(stderr, "primload: connection %zu closed before its agents walked (code %d)\n",
                c->index, close_code);
        primload_fail(load, 1);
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

int
primload_conn_init(struct conn *c, struct load *load, size_t index)
{
    size_t agents = load->opt.agents;
    c->load = load;
    c->index = index;
    c->agents = calloc(agents ? agents : 1, sizeof(*c->agents));
    c->goal_ring = calloc(agents ? agents : 1, sizeof(*c->goal_ring));
    c->hist = calloc(HIST_BINS, sizeof(*c->hist));
    if (c->agents == NULL || c->goal_ring == NULL || c->hist == NULL)
        return -1;
    for (size_t k = 0; k < agents; k++)
        c->agents[k].rng = rng_seed(load->opt.seed, index, k);
    return 0;
}

void
primload_conn_fini(struct conn *c)
{
    free(c->agents);
    free(c->goal_ring);
    free(c->hist);
}

int
primload_conn_start(struct conn *c, const struct prim_client_options *options,
                    struct prim_client_error *err)
{
    return prim_client_new(&c->client, c->thread->loop, options, &client_callbacks, c, err);
}
