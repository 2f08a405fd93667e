/* SPDX-License-Identifier: MIT */
/*
 * session.c - sessions and their worker threads (see session.h).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "address.h"
#include "session.h"

#define MAX_AGENTS_FRAME 4096 /* agents encoded in one frame at most (cfg bounds it lower) */
/* Commands applied a tick at most: a burst (a client spawning its agents, each with its reply;
 * tests/bench/README.md) is spread over ticks instead of making this tick, and every later
 * one on the worker, late; the rate limit lets a client send a tenth of this a tick. */
#define COMMANDS_PER_TICK 8
/* Commands a session holds waiting: PENDING_S of its ticks' worth, so that one accepted is
 * applied within that however many viewers send (unbounded, 15 viewers within their rate
 * limits made a 30 Hz session answer 10 s late, its memory growing). A viewer may hold its
 * share, the bound over the viewers, so that busy ones leave room for the others. */
#define PENDING_S 0.5

struct command {
    struct command *next;
    struct primd_request req;
    uint64_t viewer;
};

/*
 * What one address (address.h's group) made: its live sessions and the agents in them,
 * whoever spawned those (a session's agents are its creator's to answer for, like the
 * secret it shares), for the per-address quotas. A slot is free while sessions is 0.
 */
struct primd_share {
    char group[PRIMD_ADDRESS_MAX];
    size_t sessions; /* under the registry lock */
    uint64_t agents; /* atomic: every worker spawns */
};

struct agent_slot {
    char id[PRIMD_ID_MAX + 1];
    struct prim_agent *agent;
    bool stepped;        /* last_root is set */
    double last_root[2]; /* x, z at the tick before: the ground's velocity */
};

struct primd_session {
    char id[PRIMD_ID_MAX + 1];
    char secret[PRIMD_RANDOM_HEX + 1]; /* joining takes it; only its creator is told it */
    int rate_hz;
    size_t worker;
    struct prim_model *model; /* a reference: its agents' model */
    struct primd_sessions *owner;
    double created_s;
    struct primd_share *share; /* its creator's address */

    pthread_mutex_t lock;
    struct command *commands, *commands_tail;
    size_t n_commands; /* in the list, at most pending_max(this) */
    struct primd_outbound *outbox, *outbox_tail;
    struct primd_frame *latest; /* the newest released frame */
    struct primd_frame *ready;  /* the frame made ahead, released at its due time */
    bool closing;

    /* The worker's alone. */
    struct agent_slot *agents;
    size_t n_agents, cap_agents;
    uint64_t tick;       /* the next tick's number: ticks made or skipped so far */
    double t0_s;         /* monotonic time of tick 0 */
    uint64_t joins_seen; /* n_joins at its last tick */
    struct primd_agent_frame *scratch;

    /* The service thread's alone (the counts are atomic: the worker and HTTP read them). */
    size_t n_viewers;
    size_t n_format[2];   /* viewers by enum primd_format */
    uint64_t n_joins;     /* viewers that came, ever */
    double empty_since_s; /* < 0 while watched */
};

double
primd_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- Frames and outbound messages ------------------------------------------------------ */

struct primd_frame *
primd_frame_ref(struct primd_frame *f)
{
    if (f != NULL)
        __atomic_add_fetch(&f->refs, 1, __ATOMIC_RELAXED);
    return f;
}

void
primd_frame_unref(struct primd_frame *f)
{
    if (f != NULL && __atomic_sub_fetch(&f->refs, 1, __ATOMIC_ACQ_REL) == 0) {
        free(f->json);
        free(f->bin);
        free(f);
    }
}

struct primd_outbound *
primd_outbound_new(uint64_t viewer, char *text)
{
    if (text == NULL)
        return NULL;
    size_t len = strlen(text);
    struct primd_outbound *o = malloc(sizeof(*o) + PRIMD_PAD + len);
    if (o != NULL) {
        o->next = NULL;
        o->viewer = viewer;
        o->except = 0;
        o->len = len;
        o->close_after = false;
        o->opens_frames = false;
        memcpy(o->data + PRIMD_PAD, text, len);
    }
    free(text);
    return o;
}

/* Under ss->lock. */
static void
post(struct primd_session *ss, struct primd_outbound *o)
{
    if (o == NULL)
        return;
    if (ss->outbox_tail != NULL)
        ss->outbox_tail->next = o;
    else
        ss->outbox = o;
    ss->outbox_tail = o;
}

static void
post_error(struct primd_session *ss, uint64_t viewer, const char *code, const char *message,
           const char *req)
{
    pthread_mutex_lock(&ss->lock);
    post(ss, primd_outbound_new(viewer, primd_encode_error(code, message, req)));
    pthread_mutex_unlock(&ss->lock);
}

static void
post_text(struct primd_session *ss, uint64_t viewer, char *text)
{
    pthread_mutex_lock(&ss->lock);
    post(ss, primd_outbound_new(viewer, text));
    pthread_mutex_unlock(&ss->lock);
}

/* ---- The worker's side ----------------------------------------------------------------- */

static struct agent_slot *
find_agent(struct primd_session *ss, const char *id)
{
    for (size_t i = 0; i < ss->n_agents; i++)
        if (strcmp(ss->agents[i].id, id) == 0)
            return &ss->agents[i];
    return NULL;
}

static void
do_spawn(struct primd_session *ss, const struct command *c, uint32_t seq)
{
    const struct primd_config *cfg = ss->owner->cfg;
    if (find_agent(ss, c->req.id) != NULL) {
        post_error(ss, c->viewer, "duplicate_id", "an agent of that id is already here",
                   c->req.req);
        return;
    }
    if (ss->n_agents >= cfg->max_agents_per_session || ss->n_agents >= MAX_AGENTS_FRAME) {
        post_error(ss, c->viewer, "too_many_agents", "the session has as many agents as it may",
                   c->req.req);
        return;
    }
    if (ss->n_agents == ss->cap_agents) {
        size_t cap = ss->cap_agents ? 2 * ss->cap_agents : 8;
        struct agent_slot *a = realloc(ss->agents, cap * sizeof(*a));
        struct primd_agent_frame *f = realloc(ss->scratch, cap * sizeof(*f));
        if (a != NULL)
            ss->agents = a;
        if (f != NULL)
            ss->scratch = f;
        if (a == NULL || f == NULL) {
            post_error(ss, c->viewer, "internal", "out of memory", c->req.req);
            return;
        }
        ss->cap_agents = cap;
    }
    struct prim_agent_options opt = PRIM_AGENT_OPTIONS_INIT;
    opt.x_m = c->req.position[0];
    opt.z_m = c->req.position[1];
    opt.heading_rad = c->req.heading_rad;
    /* A place among the address's agents and the server's, taken before the agent is made
     * (every worker spawns) and given back if making it fails. */
    uint64_t *all = &ss->owner->counters.agents, *mine = &ss->share->agents;
    if (__atomic_add_fetch(mine, 1, __ATOMIC_RELAXED) > cfg->max_agents_per_ip) {
        __atomic_sub_fetch(mine, 1, __ATOMIC_RELAXED);
        post_error(ss, c->viewer, "too_many_agents",
                   "the sessions made from this session's address have as many agents as they "
                   "may",
                   c->req.req);
        return;
    }
    if (__atomic_add_fetch(all, 1, __ATOMIC_RELAXED) > cfg->max_agents) {
        __atomic_sub_fetch(all, 1, __ATOMIC_RELAXED);
        __atomic_sub_fetch(mine, 1, __ATOMIC_RELAXED);
        post_error(ss, c->viewer, "too_many_agents", "the server has as many agents as it may",
                   c->req.req);
        return;
    }
    struct agent_slot *slot = &ss->agents[ss->n_agents];
    if (prim_agent_new(ss->model, &opt, &slot->agent) != 0) {
        __atomic_sub_fetch(all, 1, __ATOMIC_RELAXED);
        __atomic_sub_fetch(mine, 1, __ATOMIC_RELAXED);
        post_error(ss, c->viewer, "internal", "could not make the agent", c->req.req);
        return;
    }
    strcpy(slot->id, c->req.id);
    slot->stepped = false;
    __atomic_store_n(&ss->n_agents, ss->n_agents + 1, __ATOMIC_RELAXED);
    post_text(ss, c->viewer, primd_encode_simple("spawned", c->req.id, seq, c->req.req));
}

static void
send_plan(struct primd_session *ss, const char *type, const struct agent_slot *a, uint64_t viewer,
          uint32_t seq, const char *req)
{
    struct prim_plan_action plan[64];
    size_t n = prim_agent_plan(a->agent, plan, 64);
    post_text(ss, viewer, primd_encode_plan(type, a->id, seq, plan, n < 64 ? n : 64, req));
}

/* A message to viewer and, without its req, to the session's other viewers. */
static void
post_to_all(struct primd_session *ss, uint64_t viewer, char *mine, char *theirs)
{
    struct primd_outbound *to_mine = primd_outbound_new(viewer, mine);
    struct primd_outbound *to_others = primd_outbound_new(0, theirs);
    if (to_others != NULL)
        to_others->except = viewer;
    pthread_mutex_lock(&ss->lock);
    post(ss, to_mine);
    post(ss, to_others);
    pthread_mutex_unlock(&ss->lock);
}

static void
do_goal(struct primd_session *ss, const struct command *c, uint32_t seq)
{
    struct agent_slot *a = find_agent(ss, c->req.id);
    if (a == NULL) {
        post_error(ss, c->viewer, "unknown_agent", "no agent of that id in this session",
                   c->req.req);
        return;
    }
    struct prim_error err;
    int rc = prim_agent_set_goal(a->agent, c->req.target, &err);
    if (rc != 0) {
        post_error(ss, c->viewer, rc == PRIM_ERANGE ? "unreachable" : "out_of_range", err.text,
                   c->req.req);
        return;
    }
    /* The plan to the one who asked, and as replanned to the other viewers. The walk starts
     * in this tick's frame (prim_agent_step), the first to show the plan. */
    struct prim_plan_action plan[64];
    size_t n = prim_agent_plan(a->agent, plan, 64);
    n = n < 64 ? n : 64;
    post_to_all(ss, c->viewer, primd_encode_plan("plan", a->id, seq, plan, n, c->req.req),
                primd_encode_plan("replanned", a->id, seq, plan, n, ""));
}

static void
do_stop(struct primd_session *ss, const struct command *c, uint32_t seq)
{
    struct agent_slot *a = find_agent(ss, c->req.id);
    if (a == NULL) {
        post_error(ss, c->viewer, "unknown_agent", "no agent of that id in this session",
                   c->req.req);
        return;
    }
    prim_agent_stop(a->agent);
    post_to_all(ss, c->viewer, primd_encode_simple("stopped", a->id, seq, c->req.req),
                primd_encode_simple("stopped", a->id, seq, ""));
}

/* The session's agents, their goals and plans, to a viewer that joined it. */
static void
send_snapshot(struct primd_session *ss, uint64_t viewer, uint32_t seq)
{
    struct primd_agent_state *states = calloc(ss->n_agents + 1, sizeof(*states));
    struct primd_outbound *o = NULL;
    if (states != NULL) {
        for (size_t i = 0; i < ss->n_agents; i++) {
            struct primd_agent_state *st = &states[i];
            st->id = ss->agents[i].id;
            st->has_goal = prim_agent_goal(ss->agents[i].agent, st->goal);
            st->n_plan = prim_agent_plan(ss->agents[i].agent, st->plan, 64);
            st->n_plan = st->n_plan < 64 ? st->n_plan : 64;
        }
        o = primd_outbound_new(viewer, primd_encode_snapshot(seq, states, ss->n_agents));
        free(states);
    }
    if (o == NULL) /* out of memory: an empty one, so that its frames are not held for ever */
        o = primd_outbound_new(viewer, primd_encode_snapshot(seq, NULL, 0));
    if (o != NULL)
        o->opens_frames = true;
    pthread_mutex_lock(&ss->lock);
    post(ss, o);
    pthread_mutex_unlock(&ss->lock);
}

static void
do_despawn(struct primd_session *ss, const struct command *c, uint32_t seq)
{
    struct agent_slot *a = find_agent(ss, c->req.id);
    if (a == NULL) {
        post_error(ss, c->viewer, "unknown_agent", "no agent of that id in this session",
                   c->req.req);
        return;
    }
    prim_agent_free(a->agent);
    *a = ss->agents[ss->n_agents - 1];
    __atomic_store_n(&ss->n_agents, ss->n_agents - 1, __ATOMIC_RELAXED);
    __atomic_sub_fetch(&ss->owner->counters.agents, 1, __ATOMIC_RELAXED);
    __atomic_sub_fetch(&ss->share->agents, 1, __ATOMIC_RELAXED);
    post_text(ss, c->viewer, primd_encode_simple("despawned", c->req.id, seq, c->req.req));
}

static void
lag_observed(struct primd_lag_histogram *h, double lag_s)
{
    static const double edges[PRIMD_LAG_BUCKETS - 1] = {0.0005, 0.001, 0.002, 0.005, 0.01,
                                                        0.02,   0.05,  0.1,   0.25};
    int b = 0;
    while (b < PRIMD_LAG_BUCKETS - 1 && lag_s > edges[b])
        b++;
    __atomic_add_fetch(&h->buckets[b], 1, __ATOMIC_RELAXED);
    __atomic_add_fetch(&h->count, 1, __ATOMIC_RELAXED);
    __atomic_add_fetch(&h->sum_ns, (uint64_t)llround(lag_s * 1e9), __ATOMIC_RELAXED);
}

/*
 * Tick `number`: commands, agents, the frame, which is released at its due time with the
 * messages the tick made (they come before it, as the protocol's order wants). dt: the time
 * since the tick before. True when the service thread must be woken now: the frame is
 * already due (the tick was late).
 */
static bool
tick(struct primd_session *ss, uint64_t number, double dt, double lag_s)
{
    pthread_mutex_lock(&ss->lock);
    struct command *c = ss->commands, *last = c;
    for (int n = 1; last != NULL && last->next != NULL && n < COMMANDS_PER_TICK; n++)
        last = last->next;
    if (last != NULL) {
        ss->commands = last->next;
        if (ss->commands == NULL)
            ss->commands_tail = NULL;
        last->next = NULL;
    }
    for (struct command *k = c; k != NULL; k = k->next)
        ss->n_commands -= k->req.type != PRIMD_MSG_SNAPSHOT; /* those are not counted */
    pthread_mutex_unlock(&ss->lock);
    uint32_t seq = (uint32_t)number;
    struct command *snapshots = NULL;
    while (c != NULL) {
        struct command *next = c->next;
        if (c->req.type == PRIMD_MSG_SPAWN)
            do_spawn(ss, c, seq);
        else if (c->req.type == PRIMD_MSG_GOAL)
            do_goal(ss, c, seq);
        else if (c->req.type == PRIMD_MSG_STOP)
            do_stop(ss, c, seq);
        else if (c->req.type == PRIMD_MSG_DESPAWN)
            do_despawn(ss, c, seq);
        if (c->req.type == PRIMD_MSG_SNAPSHOT) {
            c->next = snapshots;
            snapshots = c;
        } else {
            free(c);
        }
        c = next;
    }
    for (size_t i = 0; i < ss->n_agents; i++) {
        struct primd_agent_frame *f = &ss->scratch[i];
        struct agent_slot *a = &ss->agents[i];
        f->id = a->id;
        prim_agent_prefetch(i + 1 < ss->n_agents ? ss->agents[i + 1].agent : NULL,
                            i + 2 < ss->n_agents ? ss->agents[i + 2].agent : NULL);
        prim_agent_step(a->agent, dt, &f->pose);
        prim_agent_contacts(a->agent, f->contacts);
        for (int k = 0; k < 2; k++) {
            double now = f->pose.root[2 * k];
            f->velocity[k] = a->stepped ? (now - a->last_root[k]) / dt : 0.0;
            a->last_root[k] = now;
        }
        a->stepped = true;
        if (f->pose.events & PRIM_EVENT_REACHED)
            post_text(ss, 0, primd_encode_simple("reached", f->id, seq, ""));
        if (f->pose.events & PRIM_EVENT_PLAN) /* with reached: a goal given during the reach */
            send_plan(ss, "replanned", a, 0, seq, "");
    }
    /* After the step: the plans as this tick's frame shows them. */
    while (snapshots != NULL) {
        struct command *next = snapshots->next;
        send_snapshot(ss, snapshots->viewer, seq);
        free(snapshots);
        snapshots = next;
    }
    struct primd_frame *frame = calloc(1, sizeof(*frame));
    size_t jl = 0, bl = 0, bl1 = 0;
    double t = (double)number / ss->rate_hz, due = ss->t0_s + t;
    bool want_json = __atomic_load_n(&ss->n_format[PRIMD_FORMAT_JSON], __ATOMIC_RELAXED) > 0;
    bool want_bin = __atomic_load_n(&ss->n_format[PRIMD_FORMAT_BINARY], __ATOMIC_RELAXED) > 0;
    char *json = want_json
                     ? primd_encode_frame_json(seq, t, ss->scratch, ss->n_agents, PRIMD_PAD, &jl)
                     : NULL;
    unsigned char *bin = want_bin ? primd_encode_frame_binary(seq, t, ss->scratch, ss->n_agents,
                                                              PRIMD_PAD, &bl, &bl1)
                                  : NULL;
    if (frame != NULL && (json != NULL || !want_json) && (bin != NULL || !want_bin)) {
        *frame = (struct primd_frame){.refs = 1, .seq = seq, .due_s = due};
        frame->json = (unsigned char *)json;
        frame->bin = bin;
        frame->json_len = jl;
        frame->bin_len = bl;
        frame->bin_v1_len = bl1;
        pthread_mutex_lock(&ss->lock);
        struct primd_frame *old = NULL;
        if (ss->ready != NULL) { /* not released in time: it is overdue, and goes now */
            old = ss->latest;
            ss->latest = ss->ready;
        }
        ss->ready = frame;
        pthread_mutex_unlock(&ss->lock);
        primd_frame_unref(old);
        __atomic_add_fetch(&ss->owner->counters.frames_published, 1, __ATOMIC_RELAXED);
    } else { /* out of memory: this tick publishes nothing */
        free(frame);
        free(json);
        free(bin);
    }
    if (__atomic_load_n(&ss->n_viewers, __ATOMIC_RELAXED) > 0)
        lag_observed(&ss->owner->counters.tick_lag, lag_s); /* unwatched ones wait by design */
    return primd_now() >= due;
}

static void
session_free(struct primd_session *ss)
{
    for (size_t i = 0; i < ss->n_agents; i++)
        prim_agent_free(ss->agents[i].agent);
    __atomic_sub_fetch(&ss->owner->counters.agents, ss->n_agents, __ATOMIC_RELAXED);
    free(ss->agents);
    free(ss->scratch);
    for (struct command *c = ss->commands; c != NULL;) {
        struct command *next = c->next;
        free(c);
        c = next;
    }
    for (struct primd_outbound *o = ss->outbox; o != NULL;) {
        struct primd_outbound *next = o->next;
        free(o);
        o = next;
    }
    primd_frame_unref(ss->latest);
    primd_frame_unref(ss->ready);
    prim_model_unref(ss->model);
    pthread_mutex_destroy(&ss->lock);
    free(ss);
}

/* Under the registry lock, as ss leaves the table: its address's counts without it. Its agents
 * are its worker's, which is the caller (or none is left), so their number holds still. */
static void
share_release(struct primd_session *ss)
{
    __atomic_sub_fetch(&ss->share->agents, ss->n_agents, __ATOMIC_RELAXED);
    if (--ss->share->sessions == 0)
        ss->share->group[0] = '\0';
}

/* Sessions nobody watches tick at least this often: they wake their worker for nothing else. */
#define UNWATCHED_TICK_S 0.005

/*
 * A worker sleeps until its next watched session's tick, or until it is poked: by a viewer
 * joining one of its sessions (a new session's first viewer, or a lingering one's), or by
 * the registry stopping. With no session it sleeps until then, so an idle primd takes no
 * CPU; a lingering (unwatched) session keeps it waking every UNWATCHED_TICK_S, which is also
 * when it sees that session close.
 */
struct primd_worker {
    struct primd_sessions *s;
    size_t index;
    pthread_t thread;
    pthread_mutex_t lock;
    pthread_cond_t poke; /* on CLOCK_MONOTONIC, primd_now()'s clock */
    bool poked;
};

static void
poke(struct primd_worker *w)
{
    pthread_mutex_lock(&w->lock);
    w->poked = true;
    pthread_cond_signal(&w->poke);
    pthread_mutex_unlock(&w->lock);
}

/* Until monotonic time until_s (HUGE_VAL: for ever) or a poke, whichever comes first. */
static void
worker_sleep(struct primd_worker *w, double until_s)
{
    struct timespec ts = {0, 0};
    if (isfinite(until_s)) {
        ts.tv_sec = (time_t)until_s;
        ts.tv_nsec = (long)((until_s - (double)ts.tv_sec) * 1e9);
    }
    pthread_mutex_lock(&w->lock);
    while (!w->poked) {
        if (!isfinite(until_s))
            pthread_cond_wait(&w->poke, &w->lock);
        else if (pthread_cond_timedwait(&w->poke, &w->lock, &ts) == ETIMEDOUT)
            break;
    }
    w->poked = false;
    pthread_mutex_unlock(&w->lock);
}

/*
 * A worker: its shard of the sessions, each ticked when due. The registry lock is held only
 * to see which sessions are its own and to take closed ones out; a session is freed by its
 * worker alone, and only once no viewer holds it (it closed after lingering unwatched).
 */
static void *
worker_main(void *arg)
{
    struct primd_worker *w = arg;
    struct primd_sessions *s = w->s;
    struct primd_session **mine = calloc(s->cfg->max_sessions, sizeof(*mine));
    struct primd_session **closed = calloc(s->cfg->max_sessions, sizeof(*closed));
    if (mine == NULL || closed == NULL) {
        fprintf(stderr, "primd: worker %zu: out of memory\n", w->index);
        free(mine);
        free(closed);
        return NULL;
    }
    for (;;) {
        size_t n_mine = 0, n_closed = 0;
        pthread_mutex_lock(&s->lock);
        bool stopping = s->stopping;
        for (size_t i = 0; i < s->cfg->max_sessions && !stopping; i++) {
            struct primd_session *ss = s->table[i];
            if (ss == NULL || ss->worker != w->index)
                continue;
            pthread_mutex_lock(&ss->lock);
            bool closing = ss->closing;
            pthread_mutex_unlock(&ss->lock);
            if (closing) {
                s->table[i] = NULL;
                s->n--;
                share_release(ss);
                closed[n_closed++] = ss;
            } else {
                mine[n_mine++] = ss;
            }
        }
        pthread_mutex_unlock(&s->lock);
        for (size_t i = 0; i < n_closed; i++)
            session_free(closed[i]);
        if (stopping)
            break;

        double now = primd_now(), next = HUGE_VAL;
        bool wake = false, unwatched = false;
        for (size_t i = 0; i < n_mine; i++) {
            struct primd_session *ss = mine[i];
            /* A tick is made half a period before its frame is due (the frame waits for its
             * time in ss->ready), so that a tick that starts late or runs long still has its
             * frame out on time: the arrivals keep the period however busy the worker. */
            double period = 1.0 / ss->rate_hz, lead = 0.5 * period;
            double start = ss->t0_s + (double)ss->tick * period - lead;
            if (now >= start) {
                /* Ticks missed are skipped, not made up: this one is the latest whose start
                 * has come, and the agents step over the whole time since the last. */
                uint64_t made = (uint64_t)((now + lead - ss->t0_s) / period);
                if (made < ss->tick)
                    made = ss->tick;
                if (made > ss->tick)
                    __atomic_add_fetch(&s->counters.tick_overruns, made - ss->tick,
                                       __ATOMIC_RELAXED);
                double dt = (double)(made - ss->tick + 1) * period;
                /* The first frame since a viewer came (the session's first, often) also
                 * wakes it: the session may have had no viewer at the last release, and
                 * no release is scheduled for a session nobody watches. */
                uint64_t joins = __atomic_load_n(&ss->n_joins, __ATOMIC_RELAXED);
                bool unscheduled = joins != ss->joins_seen;
                ss->joins_seen = joins;
                if (tick(ss, made, dt > 1.0 ? 1.0 : dt, now - start) || unscheduled)
                    wake = true;
                ss->tick = made + 1;
                start = ss->t0_s + (double)ss->tick * period - lead;
            }
            /* A session nobody watches ticks at the worker's next wake, whatever woke it
             * (UNWATCHED_TICK_S at the latest): its frames go to nobody, and a wake of its
             * own each tick cost more than the tick (tests/bench/README.md). */
            if (__atomic_load_n(&ss->n_viewers, __ATOMIC_RELAXED) == 0)
                unwatched = true;
            else if (start < next)
                next = start;
        }
        if (wake)
            s->wake(s->wake_ctx);
        if (unwatched)
            next = fmin(next, now + UNWATCHED_TICK_S);
        worker_sleep(w, next);
    }
    free(mine);
    free(closed);
    return NULL;
}

/* ---- The registry ---------------------------------------------------------------------- */

int
primd_sessions_start(struct primd_sessions *s, const struct primd_config *cfg,
                     struct prim_model *model, void (*wake)(void *), void *wake_ctx)
{
    memset(s, 0, sizeof(*s));
    s->cfg = cfg;
    s->table = calloc(cfg->max_sessions, sizeof(*s->table));
    s->shares = calloc(cfg->max_sessions, sizeof(*s->shares));
    s->workers = calloc((size_t)cfg->workers, sizeof(*s->workers));
    if (s->table == NULL || s->shares == NULL || s->workers == NULL)
        return -1;
    pthread_mutex_init(&s->lock, NULL);
    s->model = prim_model_ref(model);
    s->wake = wake;
    s->wake_ctx = wake_ctx;
    pthread_condattr_t monotonic;
    pthread_condattr_init(&monotonic);
    pthread_condattr_setclock(&monotonic, CLOCK_MONOTONIC);
    int rc = 0;
    for (int i = 0; i < cfg->workers && rc == 0; i++) {
        struct primd_worker *w = &s->workers[i];
        w->s = s;
        w->index = (size_t)i;
        pthread_mutex_init(&w->lock, NULL);
        pthread_cond_init(&w->poke, &monotonic);
        rc = pthread_create(&w->thread, NULL, worker_main, w) == 0 ? 0 : -1;
    }
    pthread_condattr_destroy(&monotonic);
    return rc;
}

void
primd_sessions_stop(struct primd_sessions *s)
{
    pthread_mutex_lock(&s->lock);
    s->stopping = true;
    pthread_mutex_unlock(&s->lock);
    for (int i = 0; i < s->cfg->workers; i++)
        poke(&s->workers[i]);
    for (int i = 0; i < s->cfg->workers; i++) {
        pthread_join(s->workers[i].thread, NULL);
        pthread_cond_destroy(&s->workers[i].poke);
        pthread_mutex_destroy(&s->workers[i].lock);
    }
    for (size_t i = 0; i < s->cfg->max_sessions; i++)
        if (s->table[i] != NULL)
            session_free(s->table[i]);
    free(s->table);
    free(s->shares);
    free(s->workers);
    prim_model_unref(s->model);
    pthread_mutex_destroy(&s->lock);
}

void
primd_sessions_set_model(struct primd_sessions *s, struct prim_model *model)
{
    pthread_mutex_lock(&s->lock);
    struct prim_model *old = s->model;
    s->model = prim_model_ref(model);
    pthread_mutex_unlock(&s->lock);
    prim_model_unref(old);
}

struct primd_session *
primd_session_create(struct primd_sessions *s, int rate_hz, const char *creator, const char **code,
                     const char **message)
{
    struct primd_session *ss = calloc(1, sizeof(*ss));
    if (ss == NULL) {
        *code = "internal";
        *message = "no memory for another session";
        return NULL;
    }
    char group[PRIMD_ADDRESS_MAX];
    primd_address_group(creator, group);
    pthread_mutex_init(&ss->lock, NULL);
    ss->rate_hz = rate_hz;
    ss->owner = s;
    ss->empty_since_s = -1.0;
    ss->created_s = ss->t0_s = primd_now();
    pthread_mutex_lock(&s->lock);
    /* A client that reconnects and says hello without its session makes a new one each time,
     * and each lingers: without a share per address a few such clients fill the table. There
     * is a share free whenever a table slot is (no more addresses than sessions). */
    size_t slot = s->cfg->max_sessions;
    struct primd_share *share = NULL, *free_share = NULL;
    for (size_t i = 0; i < s->cfg->max_sessions; i++) {
        if (s->table[i] == NULL && slot == s->cfg->max_sessions)
            slot = i;
        if (s->shares[i].sessions == 0 && free_share == NULL)
            free_share = &s->shares[i];
        else if (s->shares[i].sessions > 0 && strcmp(s->shares[i].group, group) == 0)
            share = &s->shares[i];
    }
    size_t of_creator = share != NULL ? share->sessions : 0;
    if (slot == s->cfg->max_sessions || of_creator >= s->cfg->max_sessions_per_ip) {
        pthread_mutex_unlock(&s->lock);
        pthread_mutex_destroy(&ss->lock);
        free(ss);
        *code = "too_many_sessions";
        *message = slot == s->cfg->max_sessions
                       ? "the server has as many sessions as it may"
                       : "your address has as many sessions as it may (a session lingers after "
                         "its last viewer leaves: rejoin it by its id)";
        return NULL;
    }
    /* The id: node prefix (a load balancer routes by it) and 128 random bits, so that ids do
     * not collide; the secret, 128 more, so that knowing an id is not enough to join. */
    char bits[PRIMD_RANDOM_HEX + 1];
    if (primd_random_hex(bits) != 0 || primd_random_hex(ss->secret) != 0) {
        pthread_mutex_unlock(&s->lock);
        pthread_mutex_destroy(&ss->lock);
        free(ss);
        *code = "internal";
        *message = "no random bits for a session id";
        return NULL;
    }
    snprintf(ss->id, sizeof(ss->id), "%s-%s", s->cfg->node_prefix, bits);
    if (share == NULL) {
        share = free_share;
        snprintf(share->group, sizeof(share->group), "%s", group);
    }
    share->sessions++;
    ss->share = share;
    ss->model = prim_model_ref(s->model);
    ss->worker = slot % (size_t)s->cfg->workers;
    /*
     * The first tick within a period, at a phase of its own: the session in table slot n at
     * n times the golden ratio (mod 1) of the period, so that however many there are, their
     * ticks on each worker (slots w, w + W, w + 2W: steps of W times the ratio, as evenly
     * spread) and their frames' releases, which the one service thread writes out, stay
     * spread over it rather than queueing behind each other (which would show as jitter in
     * every frame's interval). Counted per worker, the k-th sessions of all workers met.
     */
    double period = 1.0 / rate_hz, golden = 0.6180339887498949;
    double phase = fmod((double)slot * golden, 1.0) * period;
    ss->t0_s += fmod(phase - fmod(ss->t0_s, period) + period, period);
    s->table[slot] = ss;
    s->n++;
    pthread_mutex_unlock(&s->lock);
    return ss;
}

struct primd_session *
primd_session_join(struct primd_sessions *s, const char *id, const char *secret)
{
    /* Every slot is looked at and one secret compared, the session's or a stand-in, so that
     * the time taken does not tell whether the id exists. */
    static const char none[PRIMD_RANDOM_HEX + 1] = "00000000000000000000000000000000";
    struct primd_session *found = NULL;
    pthread_mutex_lock(&s->lock);
    for (size_t i = 0; i < s->cfg->max_sessions; i++)
        if (s->table[i] != NULL && strcmp(s->table[i]->id, id) == 0 && !s->table[i]->closing)
            found = s->table[i];
    bool equal = primd_secret_equal(secret, found != NULL ? found->secret : none);
    pthread_mutex_unlock(&s->lock);
    return found != NULL && equal ? found : NULL;
}

const char *
primd_session_id(const struct primd_session *ss)
{
    return ss->id;
}

const char *
primd_session_secret(const struct primd_session *ss)
{
    return ss->secret;
}

int
primd_session_rate(const struct primd_session *ss)
{
    return ss->rate_hz;
}

struct prim_model *
primd_session_model(const struct primd_session *ss)
{
    return ss->model;
}

void
primd_session_viewer_joined(struct primd_session *ss, enum primd_format format)
{
    __atomic_store_n(&ss->n_viewers, ss->n_viewers + 1, __ATOMIC_RELAXED);
    __atomic_store_n(&ss->n_joins, ss->n_joins + 1, __ATOMIC_RELAXED);
    __atomic_store_n(&ss->n_format[format], ss->n_format[format] + 1, __ATOMIC_RELAXED);
    ss->empty_since_s = -1.0;
    poke(&ss->owner->workers[ss->worker]); /* a new session, or one lingering: due on time */
}

void
primd_session_viewer_left(struct primd_session *ss, enum primd_format format, double now_s)
{
    if (ss->n_viewers == 0)
        return;
    __atomic_store_n(&ss->n_format[format], ss->n_format[format] - 1, __ATOMIC_RELAXED);
    __atomic_store_n(&ss->n_viewers, ss->n_viewers - 1, __ATOMIC_RELAXED);
    if (ss->n_viewers == 0)
        ss->empty_since_s = now_s;
}

size_t
primd_session_viewers(const struct primd_session *ss)
{
    return __atomic_load_n(&ss->n_viewers, __ATOMIC_RELAXED);
}

static size_t
pending_max(const struct primd_session *ss)
{
    return COMMANDS_PER_TICK * (size_t)ceil(PENDING_S * ss->rate_hz);
}

bool
primd_session_command(struct primd_session *ss, const struct primd_request *req, uint64_t viewer,
                      const char **code, const char **message)
{
    size_t viewers = __atomic_load_n(&ss->n_viewers, __ATOMIC_RELAXED);
    size_t bound = pending_max(ss), share = viewers > 1 ? bound / viewers : bound;
    if (share < 1)
        share = 1;
    pthread_mutex_lock(&ss->lock);
    size_t mine = 0;
    for (struct command *k = ss->commands; k != NULL && mine < share; k = k->next)
        mine += k->viewer == viewer && k->req.type != PRIMD_MSG_SNAPSHOT;
    if (ss->n_commands >= bound || mine >= share) {
        pthread_mutex_unlock(&ss->lock);
        *code = "rate_limited";
        *message = ss->n_commands >= bound
                       ? "the session has as many commands waiting as it takes"
                       : "you have your share of the session's waiting commands";
        return false;
    }
    struct command *c = malloc(sizeof(*c));
    if (c == NULL) {
        pthread_mutex_unlock(&ss->lock);
        *code = "internal";
        *message = "out of memory";
        return false;
    }
    c->next = NULL;
    c->req = *req;
    c->viewer = viewer;
    if (ss->commands_tail != NULL)
        ss->commands_tail->next = c;
    else
        ss->commands = c;
    ss->commands_tail = c;
    ss->n_commands++;
    pthread_mutex_unlock(&ss->lock);
    return true;
}

bool
primd_session_snapshot(struct primd_session *ss, uint64_t viewer)
{
    struct command *c = calloc(1, sizeof(*c));
    if (c == NULL)
        return false;
    c->req.type = PRIMD_MSG_SNAPSHOT;
    c->viewer = viewer;
    pthread_mutex_lock(&ss->lock);
    if (ss->commands_tail != NULL)
        ss->commands_tail->next = c;
    else
        ss->commands = c;
    ss->commands_tail = c;
    pthread_mutex_unlock(&ss->lock);
    return true;
}

double
primd_session_t0_unix_s(const struct primd_session *ss)
{
    struct timespec wall;
    clock_gettime(CLOCK_REALTIME, &wall);
    double now = primd_now();
    return (double)wall.tv_sec + 1e-9 * (double)wall.tv_nsec - (now - ss->t0_s);
}

struct primd_frame *
primd_session_frame(struct primd_session *ss)
{
    pthread_mutex_lock(&ss->lock);
    struct primd_frame *f = primd_frame_ref(ss->latest);
    pthread_mutex_unlock(&ss->lock);
    return f;
}

struct primd_outbound *
primd_session_take_outbox(struct primd_session *ss)
{
    pthread_mutex_lock(&ss->lock);
    struct primd_outbound *o = ss->outbox;
    ss->outbox = ss->outbox_tail = NULL;
    pthread_mutex_unlock(&ss->lock);
    return o;
}

double
primd_sessions_release(struct primd_sessions *s, double now_s)
{
    double soon = now_s + PRIMD_RELEASE_EARLY_S, next = now_s + 1.0;
    pthread_mutex_lock(&s->lock);
    for (size_t i = 0; i < s->cfg->max_sessions; i++) {
        struct primd_session *ss = s->table[i];
        if (ss == NULL || ss->n_viewers == 0)
            continue;
        struct primd_frame *old = NULL;
        pthread_mutex_lock(&ss->lock);
        if (ss->ready != NULL && ss->ready->due_s <= soon) {
            lag_observed(&s->counters.release_lag, fmax(0.0, now_s - ss->ready->due_s));
            old = ss->latest;
            ss->latest = ss->ready;
            ss->ready = NULL;
        }
        pthread_mutex_unlock(&ss->lock);
        primd_frame_unref(old);
        /* Its next frame's due time, t0 + k period, the first after soon. */
        double period = 1.0 / ss->rate_hz;
        double due = ss->t0_s + ceil((soon - ss->t0_s) / period) * period;
        if (due <= soon)
            due += period;
        if (due < next)
            next = due;
    }
    pthread_mutex_unlock(&s->lock);
    return next;
}

void
primd_sessions_expire(struct primd_sessions *s, double now_s)
{
    pthread_mutex_lock(&s->lock);
    for (size_t i = 0; i < s->cfg->max_sessions; i++) {
        struct primd_session *ss = s->table[i];
        if (ss == NULL || ss->n_viewers > 0 || ss->empty_since_s < 0.0)
            continue;
        /* A session nobody came back to (nor joined) lingers a short while: it may be one of
         * a flood of hellos that each leave a session behind; a client that rejoined once has
         * shown it does, and its session waits the whole linger for it. */
        double linger =
            ss->n_joins > 1 ? s->cfg->linger_s : fmin(s->cfg->linger_s, s->cfg->linger_unjoined_s);
        if (now_s - ss->empty_since_s > linger) {
            pthread_mutex_lock(&ss->lock);
            ss->closing = true;
            pthread_mutex_unlock(&ss->lock);
        }
    }
    pthread_mutex_unlock(&s->lock);
}

void
primd_sessions_each(struct primd_sessions *s, void (*fn)(struct primd_session *, void *), void *ctx)
{
    pthread_mutex_lock(&s->lock);
    for (size_t i = 0; i < s->cfg->max_sessions; i++)
        if (s->table[i] != NULL && !s->table[i]->closing)
            fn(s->table[i], ctx);
    pthread_mutex_unlock(&s->lock);
}

size_t
primd_session_agents(const struct primd_session *ss)
{
    return __atomic_load_n(&ss->n_agents, __ATOMIC_RELAXED);
}

double
primd_session_age_s(const struct primd_session *ss, double now_s)
{
    return now_s - ss->created_s;
}
