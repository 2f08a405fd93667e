/* SPDX-License-Identifier: MIT */
/*
 * test-client.c - libprim-client (clients/c/prim-client.h) against a real primd, through the
 * public header only. `test-client CASE HOST PORT [TOKEN]`, run by client-test.py, which starts
 * the primd:
 *   walk json | walk binary | walk binary1
 *             the welcome's skeleton; spawn, goal (plan), frames while walking (seq rising,
 *             unit quaternions, contacts planted and ground velocity non-zero, or in binary
 *             version 1 no ground at all), stop (stopped, then standing), despawn, bye (1000);
 *             in binary, no allocation from frame to frame once they flow
 *   join      a second viewer, on the same loop as the first, joins with the secret: its
 *             welcome has no secret, and a snapshot holds the first viewer's agent
 *   errors    what the server refuses comes back as error events with its code and the
 *             req of the request; what the library refuses, as a code and a sentence
 *   refused   nothing listens on PORT: prim_client_connect() says it cannot connect
 *   token     primd wants TOKEN: none and a wrong one are refused (unauthorized), TOKEN joins
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "harness.h"
#include "prim-client.h"

#define WALK_FRAMES 120 /* 2 s at 60 Hz of walking checked */

/* Allocations of the whole process (the library, jansson, libwebsockets), counted by
 * interposing glibc's allocator: the binary frame path is to make none. Not under
 * AddressSanitizer, whose allocator this would replace. */
#if defined(__SANITIZE_ADDRESS__)
#define COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef COUNT_ALLOCATIONS
#define COUNT_ALLOCATIONS 1
#endif

static atomic_ulong allocations;

#if COUNT_ALLOCATIONS
void *__libc_malloc(size_t n);
void *__libc_calloc(size_t n, size_t size);
void *__libc_realloc(void *p, size_t n);

void *
malloc(size_t n)
{
    atomic_fetch_add_explicit(&allocations, 1, memory_order_relaxed);
    return __libc_malloc(n);
}

void *
calloc(size_t n, size_t size)
{
    atomic_fetch_add_explicit(&allocations, 1, memory_order_relaxed);
    return __libc_calloc(n, size);
}

void *
realloc(void *p, size_t n)
{
    atomic_fetch_add_explicit(&allocations, 1, memory_order_relaxed);
    return __libc_realloc(p, n);
}
#endif

/* What the callbacks saw. */
struct seen {
    const char *agent; /* the agent whose frames are checked */
    bool welcomed;
    unsigned long frames;
    bool have_seq;
    uint64_t last_seq;
    unsigned long seq_steps_back;
    /* the checked agent in the last frame that had it */
    bool agent_in_frame;
    struct prim_client_agent last;
    /* while walking (action start, step, adapt) */
    unsigned long walking_frames, planted_frames, moving_frames, bad_quats, bad_ground;
    bool planted_ever[PRIM_CLIENT_CONTACTS];
    unsigned long allocations_at_frame; /* the counter when the last frame came */
    bool event_since_frame;             /* and an event came after it */
    unsigned long frame_allocations;    /* allocations from frame to frame once walking */
    /* events */
    int n_events[PRIM_CLIENT_EVENT_ERROR + 1];
    struct prim_client_event last_event[PRIM_CLIENT_EVENT_ERROR + 1];
    char last_error_code[64];
    size_t plan_actions;
    double plan_first_length_m;
    size_t snapshot_agents;
    char snapshot_first_id[PRIM_CLIENT_ID_MAX + 1];
    bool closed;
    int close_code;
    struct prim_client_error close_why;
};

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void
on_welcome(void *user, struct prim_client *client, const struct prim_client_welcome *w)
{
    (void)client;
    (void)w;
    struct seen *s = user;
    s->welcomed = true;
}

static bool
walking(enum prim_client_action a)
{
    return a == PRIM_CLIENT_START || a == PRIM_CLIENT_STEP || a == PRIM_CLIENT_ADAPT;
}

static void
on_frame(void *user, struct prim_client *client, const struct prim_client_frame *f)
{
    (void)client;
    struct seen *s = user;
    unsigned long now = atomic_load(&allocations);
    /* an event between (jansson parses it) does not count */
    if (s->walking_frames > 10 && s->walking_frames < WALK_FRAMES && !s->event_since_frame)
        s->frame_allocations += now - s->allocations_at_frame;
    s->event_since_frame = false;
    s->frames++;
    if (s->have_seq && f->seq <= s->last_seq)
        s->seq_steps_back++;
    s->have_seq = true;
    s->last_seq = f->seq;
    ASSERT(f->decoded);
    s->agent_in_frame = false;
    for (size_t i = 0; s->agent != NULL && i < f->agent_count; i++) {
        const struct prim_client_agent *a = &f->agents[i];
        if (strcmp(a->id, s->agent) != 0)
            continue;
        s->agent_in_frame = true;
        s->last = *a;
        for (int j = 0; j < PRIM_CLIENT_JOINTS; j++) {
            const float *q = a->rot[j];
            double norm = sqrt((double)(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]));
            if (fabs(norm - 1.0) > 1e-3)
                s->bad_quats++;
        }
        if (!walking(a->action))
            continue;
        s->walking_frames++;
        bool planted = false;
        for (int k = 0; k < PRIM_CLIENT_CONTACTS; k++) {
            planted |= a->contacts[k];
            s->planted_ever[k] |= a->contacts[k];
        }
        s->planted_frames += planted;
        double speed = hypot((double)a->ground_velocity_m_s[0], (double)a->ground_velocity_m_s[2]);
        s->moving_frames += speed > 0.05;
        /* the ground is the root on the floor */
        if (a->has_ground &&
            (a->ground_position_m[1] != 0.0f || a->ground_velocity_m_s[1] != 0.0f ||
             fabsf(a->ground_position_m[0] - a->root_m[0]) > 1e-4f ||
             fabsf(a->ground_position_m[2] - a->root_m[2]) > 1e-4f))
            s->bad_ground++;
    }
    s->allocations_at_frame = atomic_load(&allocations);
}

static void
on_event(void *user, struct prim_client *client, const struct prim_client_event *e)
{
    (void)client;
    struct seen *s = user;
    ASSERT(e->type <= PRIM_CLIENT_EVENT_ERROR);
    s->n_events[e->type]++;
    s->event_since_frame = true;
    s->last_event[e->type] = *e; /* the pointers in it are not kept */
    if (e->type == PRIM_CLIENT_EVENT_ERROR) {
        fprintf(stderr, "   error event: %s: %s\n", e->code, e->message);
        snprintf(s->last_error_code, sizeof(s->last_error_code), "%s", e->code);
    } else if (e->type == PRIM_CLIENT_EVENT_PLAN) {
        s->plan_actions = e->plan.action_count;
        s->plan_first_length_m = e->plan.action_count ? e->plan.step_lengths_m[0] : 0.0;
        for (size_t i = 0; i < e->plan.action_count; i++)
            ASSERT(prim_client_action_name(e->plan.actions[i]) != NULL);
    } else if (e->type == PRIM_CLIENT_EVENT_SNAPSHOT) {
        s->snapshot_agents = e->agent_count;
        if (e->agent_count > 0)
            snprintf(s->snapshot_first_id, sizeof(s->snapshot_first_id), "%s", e->agents[0].id);
    }
}

static void
on_closed(void *user, struct prim_client *client, int close_code,
          const struct prim_client_error *why)
{
    (void)client;
    struct seen *s = user;
    s->closed = true;
    s->close_code = close_code;
    s->close_why = *why;
}

static const struct prim_client_callbacks callbacks = {on_welcome, on_frame, on_event, on_closed};

/* Serves client until done(s) holds, for at most seconds; false at the timeout. */
static bool
serve_until(struct prim_client *client, struct seen *s, bool (*done)(const struct seen *),
            double seconds)
{
    double end = now_s() + seconds;
    while (!done(s)) {
        if (now_s() > end)
            return false;
        struct prim_client_error err;
        int rc = prim_client_service(client, 50, &err);
        if (rc < 0 && !done(s))
            FAIL("prim_client_service: %s (%s)", err.text, prim_client_strerror(rc));
    }
    return true;
}

static bool
got_spawned(const struct seen *s)
{
    return s->n_events[PRIM_CLIENT_EVENT_SPAWNED] > 0;
}

static bool
got_plan(const struct seen *s)
{
    return s->n_events[PRIM_CLIENT_EVENT_PLAN] > 0;
}

static bool
walked_enough(const struct seen *s)
{
    return s->walking_frames >= WALK_FRAMES;
}

static bool
got_stopped(const struct seen *s)
{
    return s->n_events[PRIM_CLIENT_EVENT_STOPPED] > 0;
}

static bool
standing(const struct seen *s)
{
    return got_stopped(s) && s->agent_in_frame && s->last.action == PRIM_CLIENT_STAND;
}

static bool
got_despawned(const struct seen *s)
{
    return s->n_events[PRIM_CLIENT_EVENT_DESPAWNED] > 0;
}

static bool
gone(const struct seen *s)
{
    return got_despawned(s) && !s->agent_in_frame;
}

static bool
got_closed(const struct seen *s)
{
    return s->closed;
}

static void
check_welcome(const struct prim_client_welcome *w, enum prim_client_format format, int version)
{
    static const char *const names[PRIM_CLIENT_JOINTS] = {
        "hips",    "spine",   "chest",      "neck",    "head",    "l_shoulder",
        "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist", "l_hip",
        "l_knee",  "l_ankle", "r_hip",      "r_knee",  "r_ankle"};
    ASSERT(w != NULL);
    ASSERT_EQ(w->joint_count, PRIM_CLIENT_JOINTS);
    for (int j = 0; j < PRIM_CLIENT_JOINTS; j++) {
        ASSERT_STR_EQ(w->joints[j].name, names[j]);
        ASSERT(w->joints[j].parent < j);
        ASSERT_EQ(w->joints[j].parent < 0, j == 0);
    }
    ASSERT_EQ(w->joints[1].parent, 0);   /* spine: hips */
    ASSERT_EQ(w->joints[13].parent, 12); /* l_ankle: l_knee */
    ASSERT(w->joints[4].has_end && !w->joints[3].has_end);
    ASSERT_NEAR(w->rate_hz, 60.0, 1e-9);
    ASSERT(w->t0_unix_s > 1.7e9);
    ASSERT_EQ(strlen(w->secret), 32);
    ASSERT(strlen(w->session) > 0);
    ASSERT_EQ(w->format, format);
    ASSERT_EQ(w->binary_version, version);
}

static struct prim_client *
connect_or_fail(const char *host, int port, enum prim_client_format format, int version,
                struct seen *s)
{
    struct prim_client_options options = {
        .host = host, .port = port, .format = format, .binary_version = version};
    struct prim_client_error err;
    struct prim_client *client;
    int rc = prim_client_connect(&client, &options, &callbacks, s, &err);
    if (rc < 0)
        FAIL("prim_client_connect: %s (%s)", err.text, prim_client_strerror(rc));
    ASSERT(s->welcomed);
    ASSERT_EQ(prim_client_state(client), PRIM_CLIENT_JOINED);
    return client;
}

static void
case_walk(const char *host, int port, const char *how)
{
    enum prim_client_format format =
        strcmp(how, "json") == 0 ? PRIM_CLIENT_FORMAT_JSON : PRIM_CLIENT_FORMAT_BINARY;
    int version = strcmp(how, "binary1") == 0 ? 1 : format == PRIM_CLIENT_FORMAT_BINARY ? 2 : 0;
    struct seen s = {.agent = "walker"};
    struct prim_client *client = connect_or_fail(host, port, format, version, &s);
    check_welcome(prim_client_welcome(client), format, version);

    struct prim_client_error err;
    uint64_t spawn_req, goal_req, stop_req, despawn_req;
    ASSERT_EQ(prim_client_spawn(client, "walker", 0.0, 0.0, 0.0, &spawn_req, &err), 0);
    ASSERT(serve_until(client, &s, got_spawned, 5.0));
    ASSERT(s.last_event[PRIM_CLIENT_EVENT_SPAWNED].has_req);
    ASSERT_EQ(s.last_event[PRIM_CLIENT_EVENT_SPAWNED].req, spawn_req);

    ASSERT_EQ(prim_client_goal(client, "walker", 0.0, 0.9, 4.0, &goal_req, &err), 0);
    ASSERT(goal_req > spawn_req);
    ASSERT(serve_until(client, &s, got_plan, 5.0));
    ASSERT_EQ(s.last_event[PRIM_CLIENT_EVENT_PLAN].req, goal_req);
    ASSERT(s.plan_actions >= 2);
    ASSERT(s.plan_first_length_m > 0.1);
    ASSERT(serve_until(client, &s, walked_enough, 10.0));
    fprintf(stderr,
            "   %s: %lu frames, %lu walking: %lu with a foot planted, %lu moving; "
            "%lu allocations from frame to frame; events: %d replanned\n",
            how, s.frames, s.walking_frames, s.planted_frames, s.moving_frames, s.frame_allocations,
            s.n_events[PRIM_CLIENT_EVENT_REPLANNED]);
    ASSERT_EQ(s.seq_steps_back, 0);
    ASSERT_EQ(s.bad_quats, 0);
    ASSERT_EQ(prim_client_malformed(client), 0);
    if (version == 1) {
        ASSERT(!s.last.has_ground);
        ASSERT_EQ(s.planted_frames, 0);
    } else {
        ASSERT(s.last.has_ground);
        ASSERT_EQ(s.bad_ground, 0);
        /* a walk has a foot on the floor nearly always, and every foot point planted at times */
        ASSERT(s.planted_frames >= s.walking_frames * 9 / 10);
        for (int k = 0; k < PRIM_CLIENT_CONTACTS; k++)
            ASSERT(s.planted_ever[k]);
        ASSERT(s.moving_frames >= s.walking_frames * 8 / 10);
    }
    if (format == PRIM_CLIENT_FORMAT_BINARY && COUNT_ALLOCATIONS)
        ASSERT_EQ(s.frame_allocations, 0);

    ASSERT_EQ(prim_client_stop(client, "walker", &stop_req, &err), 0);
    ASSERT(serve_until(client, &s, got_stopped, 5.0));
    ASSERT_EQ(s.last_event[PRIM_CLIENT_EVENT_STOPPED].req, stop_req);
    ASSERT(serve_until(client, &s, standing, 10.0));
    ASSERT_EQ(s.n_events[PRIM_CLIENT_EVENT_REACHED], 0); /* the goal was dropped */

    ASSERT_EQ(prim_client_despawn(client, "walker", &despawn_req, &err), 0);
    ASSERT(serve_until(client, &s, gone, 5.0));
    ASSERT_EQ(s.last_event[PRIM_CLIENT_EVENT_DESPAWNED].req, despawn_req);

    ASSERT_EQ(prim_client_bye(client, &err), 0);
    ASSERT_EQ(prim_client_spawn(client, "late", 0.0, 0.0, 0.0, NULL, &err), PRIM_CLIENT_ECLOSED);
    ASSERT(serve_until(client, &s, got_closed, 5.0));
    ASSERT_EQ(s.close_code, 1000);
    ASSERT_EQ(s.close_why.status, 0);
    ASSERT_EQ(prim_client_state(client), PRIM_CLIENT_CLOSED);
    ASSERT_EQ(prim_client_service(client, 0, &err), PRIM_CLIENT_ECLOSED);
    ASSERT_EQ(s.n_events[PRIM_CLIENT_EVENT_ERROR], 0);
    prim_client_free(client);
}

static bool
both_welcomed(const struct seen *s)
{
    return s[0].welcomed && s[1].welcomed && s[1].n_events[PRIM_CLIENT_EVENT_SNAPSHOT] > 0;
}

static void
case_join(const char *host, int port)
{
    struct prim_client_loop *loop;
    struct prim_client_error err;
    ASSERT_EQ(prim_client_loop_new(&loop, &err), 0);
    struct seen s[2] = {{.agent = "first"}, {.agent = "first"}};
    struct prim_client_options options = {.host = host, .port = port};
    struct prim_client *a, *b = NULL;
    ASSERT_EQ(prim_client_new(&a, loop, &options, &callbacks, &s[0], &err), 0);
    /* commands wait for the welcome */
    ASSERT_EQ(prim_client_spawn(a, "first", 0.0, 0.0, 0.0, NULL, &err), PRIM_CLIENT_ESTATE);
    ASSERT(strstr(err.text, "prim_client_spawn") != NULL);
    double end = now_s() + 10.0;
    while (!both_welcomed(s) && now_s() < end) {
        ASSERT_EQ(prim_client_loop_service(loop, 50, &err), 0);
        if (s[0].welcomed && b == NULL) {
            const struct prim_client_welcome *w = prim_client_welcome(a);
            ASSERT_EQ(prim_client_spawn(a, "first", 1.0, 2.0, 0.5, NULL, &err), 0);
            ASSERT_EQ(prim_client_goal(a, "first", 1.0, 0.9, 6.0, NULL, &err), 0);
            struct prim_client_options join = {
                .host = host, .port = port, .session = w->session, .secret = w->secret};
            ASSERT_EQ(prim_client_new(&b, loop, &join, &callbacks, &s[1], &err), 0);
        }
    }
    ASSERT(both_welcomed(s));
    ASSERT_STR_EQ(prim_client_welcome(b)->session, prim_client_welcome(a)->session);
    ASSERT_STR_EQ(prim_client_welcome(b)->secret, "");
    ASSERT_EQ(s[1].snapshot_agents, 1);
    ASSERT_STR_EQ(s[1].snapshot_first_id, "first");
    /* the joined viewer sees the first one's agent walk */
    end = now_s() + 5.0;
    while (s[1].walking_frames < 10 && now_s() < end)
        ASSERT_EQ(prim_client_loop_service(loop, 50, &err), 0);
    ASSERT(s[1].walking_frames >= 10);
    prim_client_free(b);
    prim_client_free(a);
    prim_client_loop_free(loop);
}

static bool
got_errors(const struct seen *s)
{
    return s->n_events[PRIM_CLIENT_EVENT_ERROR] >= 1;
}

static void
case_errors(const char *host, int port)
{
    struct seen s = {0};
    struct prim_client *client = connect_or_fail(host, port, PRIM_CLIENT_FORMAT_JSON, 0, &s);
    struct prim_client_error err;
    uint64_t req;

    /* the server's refusals: an event with its code, the req, and the connection goes on */
    ASSERT_EQ(prim_client_goal(client, "nobody", 0.0, 0.9, 3.0, &req, &err), 0);
    ASSERT(serve_until(client, &s, got_errors, 5.0));
    ASSERT_STR_EQ(s.last_error_code, "unknown_agent");
    ASSERT_EQ(s.last_event[PRIM_CLIENT_EVENT_ERROR].req, req);
    s.n_events[PRIM_CLIENT_EVENT_ERROR] = 0;
    ASSERT_EQ(prim_client_spawn(client, "far", 5000.0, 0.0, 0.0, &req, &err), 0);
    ASSERT(serve_until(client, &s, got_errors, 5.0));
    ASSERT_STR_EQ(s.last_error_code, "out_of_range");
    ASSERT_EQ(s.last_event[PRIM_CLIENT_EVENT_ERROR].req, req);
    ASSERT_EQ(prim_client_state(client), PRIM_CLIENT_JOINED);

    /* the library's: a code, and a sentence naming the call and what it expected */
    memset(&err, 0, sizeof(err));
    ASSERT_EQ(prim_client_spawn(client, "no spaces", 0.0, 0.0, 0.0, NULL, &err),
              PRIM_CLIENT_EINVAL);
    ASSERT_EQ(err.status, PRIM_CLIENT_EINVAL);
    ASSERT(strstr(err.text, "prim_client_spawn: expected an agent id") != NULL);
    ASSERT_EQ(prim_client_goal(client, "a", 0.0, (double)NAN, 0.0, NULL, &err), PRIM_CLIENT_EINVAL);
    ASSERT(strstr(err.text, "prim_client_goal: expected a finite target") != NULL);
    struct prim_client_options bad = {.host = host, .port = 70000};
    struct prim_client *none = NULL;
    ASSERT_EQ(prim_client_connect(&none, &bad, NULL, NULL, &err), PRIM_CLIENT_EINVAL);
    ASSERT(none == NULL);
    ASSERT(strstr(err.text, "prim_client_connect: expected a port 1 to 65535, got 70000") ==
           err.text);
    bad = (struct prim_client_options){.host = host, .port = port, .token = "two words"};
    ASSERT_EQ(prim_client_connect(&none, &bad, NULL, NULL, &err), PRIM_CLIENT_EINVAL);
    ASSERT(strstr(err.text, "token") != NULL);
    bad = (struct prim_client_options){.host = host, .port = port, .session = "s1"};
    ASSERT_EQ(prim_client_connect(&none, &bad, NULL, NULL, &err), PRIM_CLIENT_EINVAL);
    ASSERT(strstr(err.text, "secret") != NULL);
    ASSERT_STR_EQ(prim_client_strerror(PRIM_CLIENT_EREFUSED), "the server refused the hello");
    prim_client_free(client);
}

static void
case_refused(const char *host, int port)
{
    struct prim_client_options options = {.host = host, .port = port, .connect_timeout_ms = 5000};
    struct prim_client_error err;
    struct prim_client *client = NULL;
    int rc = prim_client_connect(&client, &options, NULL, NULL, &err);
    fprintf(stderr, "   %s\n", err.text);
    ASSERT_EQ(rc, PRIM_CLIENT_ECONNECT);
    ASSERT(client == NULL);
    char want[64];
    snprintf(want, sizeof(want), "cannot connect to %s:%d", host, port);
    ASSERT(strstr(err.text, "prim_client_connect: ") == err.text);
    ASSERT(strstr(err.text, want) != NULL);
}

static void
case_token(const char *host, int port, const char *token)
{
    const char *tries[] = {NULL, "not-the-token"};
    for (size_t i = 0; i < 2; i++) {
        struct prim_client_options options = {.host = host, .port = port, .token = tries[i]};
        struct prim_client_error err;
        struct prim_client *client = NULL;
        int rc = prim_client_connect(&client, &options, NULL, NULL, &err);
        fprintf(stderr, "   token %s: %s\n", tries[i] ? tries[i] : "(none)", err.text);
        ASSERT_EQ(rc, PRIM_CLIENT_EREFUSED);
        ASSERT(client == NULL);
        ASSERT(strstr(err.text, "prim_client_connect: hello refused: unauthorized: ") == err.text);
    }
    struct seen s = {0};
    struct prim_client_options options = {.host = host, .port = port, .token = token};
    struct prim_client_error err;
    struct prim_client *client;
    int rc = prim_client_connect(&client, &options, &callbacks, &s, &err);
    if (rc < 0)
        FAIL("with the right token: %s", err.text);
    ASSERT(s.welcomed);
    prim_client_free(client);
}

int
main(int argc, char **argv)
{
    if (argc < 4)
        FAIL("usage: test-client walk|join|errors|refused|token HOW|HOST PORT [TOKEN]");
    const char *what = argv[1];
    if (strcmp(what, "walk") == 0) {
        if (argc != 5)
            FAIL("usage: test-client walk json|binary|binary1 HOST PORT");
        case_walk(argv[3], atoi(argv[4]), argv[2]);
        return 0;
    }
    const char *host = argv[2];
    int port = atoi(argv[3]);
    if (strcmp(what, "join") == 0)
        case_join(host, port);
    else if (strcmp(what, "errors") == 0)
        case_errors(host, port);
    else if (strcmp(what, "refused") == 0)
        case_refused(host, port);
    else if (strcmp(what, "token") == 0 && argc == 5)
        case_token(host, port, argv[4]);
    else
        FAIL("unknown case '%s'", what);
    fprintf(stderr, "   %s: passed\n", what);
    return 0;
}
