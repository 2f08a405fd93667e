/* SPDX-License-Identifier: MIT */
/*
 * session.h - sessions and the worker threads that tick them.
 *
 * A session holds agents and is watched by viewers (connections, ws.c). It ticks on
 * absolute deadlines at its rate on one worker thread (sessions are sharded over the
 * workers): it applies the commands the service thread queued (spawn, goal, stop, despawn,
 * and the snapshot owed to a viewer joining; at most 8 a tick, in order, so a burst is spread
 * over ticks; at most half a second of them waiting, each viewer its share), steps every agent
 * and encodes one frame, in the formats its viewers read. A tick is made half a period before its
 * frame is due; the frame waits, ready, and the service thread releases it at its due time (its
 * timer set by primd_sessions_release), so a tick that started late or ran long (a planning agent,
 * a busy machine) still has its frame out on time. The tick's replies and events go into
 * the session's outbox, addressed to one viewer or to all, and the service thread delivers
 * them at that wake, before the frame. The worker wakes the service thread itself, through
 * the wake callback (lws_cancel_service), only for a session's first frame or one already
 * due. Ticks it cannot make in time are skipped and counted, never drifting. Sessions tick
 * at phases of their own within the period (the one in table slot n at n times the golden
 * ratio of it), so that their ticks and releases do not queue behind each other.
 *
 * Threads: the session's lock guards its command queue, outbox, ready and latest frames and
 * closing flag; its agents belong to its worker alone. The registry (struct
 * primd_sessions) has a lock of its own for the table of sessions and the addresses' shares
 * of them (the per-address quotas).
 */
#ifndef PRIMD_SESSION_H
#define PRIMD_SESSION_H

#include <pthread.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "config.h"
#include "prim.h"
#include "proto.h"
#include "secret.h"

/* A published frame, shared by every viewer of its session; reference-counted. The text
 * and bytes start PRIMD_PAD bytes into their buffers (room for the WebSocket header). */
#define PRIMD_PAD 16
struct primd_frame {
    int refs;
    uint32_t seq;
    double due_s;              /* when it is released to the viewers (primd_now's clock) */
    unsigned char *json, *bin; /* each PRIMD_PAD + len bytes; NULL when no viewer reads it */
    size_t json_len, bin_len;  /* bin: binary version 2, the records and the sections */
    size_t bin_v1_len;         /* its first bytes that are the frame in binary version 1 */
};

struct primd_frame *primd_frame_ref(struct primd_frame *f);
void primd_frame_unref(struct primd_frame *f);

/* A message for viewers: viewer 0 means every viewer of the session but `except`. */
struct primd_outbound {
    struct primd_outbound *next;
    uint64_t viewer, except;
    size_t len;
    bool close_after;     /* the connection closes once it is sent */
    bool opens_frames;    /* a joining viewer's snapshot: its frames are held until it is sent */
    unsigned char data[]; /* PRIMD_PAD + len bytes */
};

/* A message as an outbound, or NULL (text is freed). */
struct primd_outbound *primd_outbound_new(uint64_t viewer, char *text);

struct primd_session;

/* A histogram of lateness for /metrics; its buckets end at 0.5, 1, 2, 5, 10, 20, 50, 100,
 * 250 ms and beyond. */
#define PRIMD_LAG_BUCKETS 10
struct primd_lag_histogram {
    uint64_t buckets[PRIMD_LAG_BUCKETS];
    uint64_t sum_ns; /* in integer nanoseconds, so that the workers add to it atomically */
    uint64_t count;
};

/* Counters for /metrics (proto/README.md), updated atomically. */
struct primd_counters {
    uint64_t frames_published, tick_overruns, agents;
    struct primd_lag_histogram tick_lag;    /* workers: tick start after its deadline */
    struct primd_lag_histogram release_lag; /* service thread: frame release after its due time */
};

struct primd_worker;
struct primd_share;

struct primd_sessions {
    const struct primd_config *cfg;
    pthread_mutex_t lock;
    struct primd_session **table; /* cfg->max_sessions slots */
    struct primd_share *shares;   /* cfg->max_sessions slots: what each address made (session.c) */
    size_t n;
    struct prim_model *model; /* for new sessions; swapped by a reload */
    void (*wake)(void *ctx);  /* wakes the service thread; any thread */
    void *wake_ctx;
    struct primd_worker *workers; /* cfg->workers of them (session.c) */
    bool stopping;
    struct primd_counters counters;
};

int primd_sessions_start(struct primd_sessions *s, const struct primd_config *cfg,
                         struct prim_model *model, void (*wake)(void *), void *wake_ctx);
void primd_sessions_stop(struct primd_sessions *s);

/* The model new sessions get (a reference is taken); the old one's users keep theirs. */
void primd_sessions_set_model(struct primd_sessions *s, struct prim_model *model);

/* A new session made by a hello from address creator (its sessions and their agents count
 * against that address's quotas, an IPv6 address's /64's), or NULL: *code and *message say
 * why ("too_many_sessions": the server's limit or the address's). Its id is the node prefix, '-'
 * and PRIMD_RANDOM_HEX random digits; its secret, as many more, is what joining it takes. */
struct primd_session *primd_session_create(struct primd_sessions *s, int rate_hz,
                                           const char *creator, const char **code,
                                           const char **message);
/* The session of that id if secret is its secret, else NULL, in the same time whether the
 * session exists or not: a caller without the secret learns nothing of it. */
struct primd_session *primd_session_join(struct primd_sessions *s, const char *id,
                                         const char *secret);

const char *primd_session_id(const struct primd_session *ss);
const char *primd_session_secret(const struct primd_session *ss);
int primd_session_rate(const struct primd_session *ss);
struct prim_model *primd_session_model(const struct primd_session *ss);

/* Viewers come and go (service thread); a session without viewers lingers, then closes.
 * Frames are encoded only in the formats some viewer reads. */
void primd_session_viewer_joined(struct primd_session *ss, enum primd_format format);
void primd_session_viewer_left(struct primd_session *ss, enum primd_format format, double now_s);
size_t primd_session_viewers(const struct primd_session *ss);

/* Queues a client's spawn, goal, stop or despawn for the next tick; the reply goes to viewer.
 * False, with *code and *message, when the session holds as many commands waiting as it takes (half
 * a second of its ticks), or viewer its share of them (the bound over the viewers): "rate_limited";
 * or when memory ran out: "internal". */
bool primd_session_command(struct primd_session *ss, const struct primd_request *req,
                           uint64_t viewer, const char **code, const char **message);

/* A snapshot of the session's agents, their goals and plans, for a viewer that joined it: made
 * at the next tick, after its agents stepped, and sent before that tick's frame. Not counted
 * against the command limits. False when memory ran out. */
bool primd_session_snapshot(struct primd_session *ss, uint64_t viewer);

/* The wall-clock time (CLOCK_REALTIME, Unix seconds) at which the session's frame 0 was due,
 * as the clock has it now. */
double primd_session_t0_unix_s(const struct primd_session *ss);

/* The newest frame (a reference), or NULL before the first tick. */
struct primd_frame *primd_session_frame(struct primd_session *ss);

/* Takes the outbox (a list, oldest first; the caller frees each entry). */
struct primd_outbound *primd_session_take_outbox(struct primd_session *ss);

/*
 * Service thread, on each wake: every frame made ahead whose due time is within
 * PRIMD_RELEASE_EARLY_S of now_s becomes its session's newest. Returns when the next frame
 * of any session is due (within a second): the service thread's timer is set for it, and
 * a worker that makes a frame later than that wakes the service thread itself. Sessions
 * nobody watches are left out (their worker replaces each frame with the next): a lingering
 * session costs no wakes, and its first frame after a viewer comes is the worker's to wake.
 *
 * Frames due within 1 ms go out together, one wake for several sessions: each wake costs a
 * poll() over every socket, about a quarter of the service thread's time when every session
 * had a wake of its own (tests/bench/README.md). The phases
 * repeat every period, so a session's frames still go out at the same offset each tick.
 */
#define PRIMD_RELEASE_EARLY_S 0.001
double primd_sessions_release(struct primd_sessions *s, double now_s);

/* Service thread, on each wake: closes sessions whose linger is over: linger_s, or
 * linger_unjoined_s (the shorter) for one nobody joined since its creator made it. */
void primd_sessions_expire(struct primd_sessions *s, double now_s);

/* Visits every session under the registry lock (no session goes away meanwhile). */
void primd_sessions_each(struct primd_sessions *s, void (*fn)(struct primd_session *, void *),
                         void *ctx);

/* For /v1/sessions and /metrics. */
size_t primd_session_agents(const struct primd_session *ss);
double primd_session_age_s(const struct primd_session *ss, double now_s);

/* A monotonic clock, seconds. */
double primd_now(void);

#endif /* PRIMD_SESSION_H */
