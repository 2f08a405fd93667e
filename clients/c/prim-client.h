/* SPDX-License-Identifier: MIT */
/*
 * prim-client.h - the one public header of libprim-client, a C client of primd's WebSocket
 * stream, protocol prim.v1 (proto/README.md is the catalogue of its messages).
 *
 * A client connects to ws://HOST:PORT/PATH, says `hello` (a new session, or joining one),
 * and then sends `spawn`, `goal`, `stop`, `despawn` and `bye`; what the server sends comes
 * back through callbacks: the `welcome` with the skeleton, every frame as plain arrays (root
 * position, one quaternion a joint in the welcome's order, foot contacts, ground), and the
 * events (`spawned`, `plan`, `replanned`, `reached`, `stopped`, `despawned`, `snapshot`,
 * `error`). Frames may come as JSON or binary (binary_version 1 or 2); both give the same
 * arrays.
 *
 * Errors: every function that can fail returns 0 or a negative PRIM_CLIENT_E* code and
 * writes its out-parameters only on success; given a `struct prim_client_error`, it also
 * fills it with the code and one sentence naming the call and what was expected. Errors of
 * the server (`error` messages) are events, not failures: the connection goes on.
 *
 * Threads: a loop and the clients on it belong to the thread that calls its service
 * function; nothing is locked inside, so every call on them comes from that thread (the
 * callbacks run in it, within prim_client_service() or prim_client_loop_service()). Loops are
 * independent: several threads may each serve loops of their own.
 *
 * Memory: after the first frames the library allocates nothing more for binary frames (the
 * buffers it keeps grow to the largest message); JSON frames are parsed by jansson, which
 * allocates as it parses. Everything handed to a callback is borrowed for the call only.
 *
 * Coordinates (proto/README.md, "Conventions"): glTF, right-handed, +Y up, +Z forward,
 * metres, seconds, radians; quaternions [x, y, z, w], each joint's local to its parent in
 * the rest pose, the hips' the world rotation; the root is the hips' world position.
 */
#ifndef PRIM_CLIENT_H
#define PRIM_CLIENT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The library is built with -fvisibility=hidden: what this header declares is all it exports. */
#if defined(__GNUC__)
#define PRIM_CLIENT_EXPORT __attribute__((visibility("default")))
#else
#define PRIM_CLIENT_EXPORT
#endif

#define PRIM_CLIENT_JOINTS 17 /* the contract skeleton's joints, in every frame */
#define PRIM_CLIENT_ID_MAX 64 /* agent and session ids: 1 to 64 of [A-Za-z0-9_.-] */

/* Status codes: 0 or one of these. */
enum prim_client_status {
    PRIM_CLIENT_OK = 0,
    PRIM_CLIENT_ENOMEM = -1,    /* an allocation failed */
    PRIM_CLIENT_EINVAL = -2,    /* an argument broke the function's contract */
    PRIM_CLIENT_ECONNECT = -3,  /* the server could not be reached, or refused the handshake */
    PRIM_CLIENT_EPROTO = -4,    /* the server sent what RFC 6455 or prim.v1 does not allow */
    PRIM_CLIENT_ECLOSED = -5,   /* the connection is closed */
    PRIM_CLIENT_ETIMEDOUT = -6, /* nothing came in the time allowed */
    PRIM_CLIENT_EREFUSED = -7,  /* the server answered `hello` with an error */
    PRIM_CLIENT_ESTATE = -8,    /* not joined yet: commands wait for the welcome */
};

/* Why a call failed, or why a connection closed. */
struct prim_client_error {
    int status;     /* the PRIM_CLIENT_E* code returned with it; 0 for a clean close */
    char text[256]; /* one sentence, e.g. "prim_client_goal: expected a finite target" */
};

/* A short English description of a status code; never NULL, static storage. */
PRIM_CLIENT_EXPORT const char *prim_client_strerror(int status);

/* The library's version, "MAJOR.MINOR.PATCH"; static storage. */
PRIM_CLIENT_EXPORT const char *prim_client_version(void);

/* ---- What the server sends ------------------------------------------------------------- */

/* An agent's action in a frame or a plan (plans never hold STAND). */
enum prim_client_action {
    PRIM_CLIENT_STAND,
    PRIM_CLIENT_START,
    PRIM_CLIENT_STEP,
    PRIM_CLIENT_ADAPT,
    PRIM_CLIENT_REACH,
};

/* "stand", "start", "step", "adapt", "reach", or NULL if out of range; static storage. */
PRIM_CLIENT_EXPORT const char *prim_client_action_name(int action);

/* Indices of prim_client_agent.contacts. */
enum prim_client_contact {
    PRIM_CLIENT_L_HEEL,
    PRIM_CLIENT_L_TOE,
    PRIM_CLIENT_R_HEEL,
    PRIM_CLIENT_R_TOE,
    PRIM_CLIENT_CONTACTS
};

enum prim_client_format {
    PRIM_CLIENT_FORMAT_JSON,   /* frames as JSON text */
    PRIM_CLIENT_FORMAT_BINARY, /* frames as proto/README.md's binary layout */
};

struct prim_client_joint {
    char name[32];      /* "hips", "spine", ... */
    int parent;         /* index of the parent joint, < this one's; -1 for hips */
    double offset_m[3]; /* rest translation from the parent (hips: 0, the root carries it) */
    bool has_end;       /* a leaf (head, wrists, ankles): where its bone ends */
    double end_m[3];    /* in the leaf's own rest frame; 0 unless has_end */
};

/* The server's `welcome`, kept by the client from its arrival until it is freed. */
struct prim_client_welcome {
    char session[PRIM_CLIENT_ID_MAX + 1];
    char secret[33];  /* what joining the session takes; "" when this hello joined one */
    double rate_hz;   /* the session's tick rate, > 0 */
    double t0_unix_s; /* wall-clock time frame seq 0 was due: seq is due at t0 + seq / rate */
    enum prim_client_format format;
    int binary_version;                                  /* 1 or 2 for binary frames, 0 for JSON */
    size_t joint_count;                                  /* PRIM_CLIENT_JOINTS */
    struct prim_client_joint joints[PRIM_CLIENT_JOINTS]; /* parent before child */
};

/* One agent of a frame. */
struct prim_client_agent {
    char id[PRIM_CLIENT_ID_MAX + 1];
    enum prim_client_action action;
    float phase;                         /* the action's phase, radians */
    float root_m[3];                     /* the hips' world position */
    float rot[PRIM_CLIENT_JOINTS][4];    /* x, y, z, w of each joint, the welcome's order */
    bool has_ground;                     /* false in binary_version 1 frames, which lack them */
    bool contacts[PRIM_CLIENT_CONTACTS]; /* the foot point is planted on the floor */
    float ground_position_m[3];          /* the root projected on the floor: y is 0 */
    float ground_yaw_rad;                /* the body's facing about +Y: 0 faces +Z */
    float ground_velocity_m_s[3];        /* on the floor: y is 0 */
};

/* A frame; borrowed for the callback: copy what is to outlive it. */
struct prim_client_frame {
    uint64_t seq; /* increases by 1 a tick; binary frames carry it modulo 2^32 */
    double t_s;   /* session time, seq / rate_hz; 0 unless decoded */
    bool decoded; /* false with PRIM_CLIENT_FRAMES_COUNT: only seq (and, for binary
                     frames, agent_count) are filled, and agents is NULL */
    size_t agent_count;
    const struct prim_client_agent *agents; /* [agent_count] */
};

enum prim_client_event_type {
    PRIM_CLIENT_EVENT_SPAWNED,   /* id appears from frame seq on */
    PRIM_CLIENT_EVENT_DESPAWNED, /* id is in no frame from seq on */
    PRIM_CLIENT_EVENT_PLAN,      /* the reply to this client's goal: plan, from frame seq */
    PRIM_CLIENT_EVENT_REPLANNED, /* id's plan changed otherwise (another viewer's goal, ...) */
    PRIM_CLIENT_EVENT_REACHED,   /* id's reach ended in frame seq; it stands */
    PRIM_CLIENT_EVENT_STOPPED,   /* id has no goal from frame seq on */
    PRIM_CLIENT_EVENT_SNAPSHOT,  /* a joining viewer's view of the session's agents */
    PRIM_CLIENT_EVENT_ERROR,     /* the server could not take a message: code, message */
};

/* A plan: the actions from now on and the hips' travel of each. */
struct prim_client_plan {
    size_t action_count;
    const enum prim_client_action *actions; /* [action_count] */
    const double *step_lengths_m;           /* [action_count] */
};

/* One agent of a snapshot: its goal (if it has one) and its plan. */
struct prim_client_snapshot_agent {
    const char *id;
    bool has_goal;
    double goal_m[3];
    struct prim_client_plan plan;
};

/* An event; borrowed for the callback, strings and arrays included. */
struct prim_client_event {
    enum prim_client_event_type type;
    bool has_req;                 /* a reply to one of this client's requests: */
    uint64_t req;                 /* the req that request's call gave back */
    uint64_t seq;                 /* the first frame that shows it; 0 for ERROR */
    const char *id;               /* the agent; NULL for SNAPSHOT and ERROR */
    struct prim_client_plan plan; /* PLAN, REPLANNED */
    size_t agent_count;           /* SNAPSHOT */
    const struct prim_client_snapshot_agent *agents; /* SNAPSHOT: [agent_count] */
    const char *code;    /* ERROR: "unknown_agent", ... (proto/README.md's table) */
    const char *message; /* ERROR: the server's sentence */
};

/* ---- Connections ----------------------------------------------------------------------- */

struct prim_client;      /* one connection to primd, one viewer of one session */
struct prim_client_loop; /* the libwebsockets context that polls its clients' sockets */

enum prim_client_state {
    PRIM_CLIENT_CONNECTING, /* TCP and the WebSocket handshake */
    PRIM_CLIENT_HELLO,      /* `hello` sent, no `welcome` yet (or it was refused) */
    PRIM_CLIENT_JOINED,     /* welcomed: commands may be sent, frames come */
    PRIM_CLIENT_CLOSED,     /* for good; the closed callback has run */
};

/* What the client delivers of each frame. */
enum prim_client_frame_detail {
    PRIM_CLIENT_FRAMES_DECODE, /* every field (the default) */
    PRIM_CLIENT_FRAMES_COUNT,  /* seq alone, checked but not decoded: for load generators */
};

/* How to connect. Zero-initialised members take the defaults. Strings are borrowed for the
 * call and copied. */
struct prim_client_options {
    const char *host;  /* required: name or address */
    int port;          /* required: 1 to 65535 */
    const char *path;  /* NULL: "/v1/stream" */
    const char *token; /* the server's shared secret (1 to 255 visible ASCII); NULL: none */
    enum prim_client_format format;
    int binary_version;  /* for binary frames: 1 or 2; 0: 2 (contacts and ground) */
    double rate_hz;      /* a new session's rate, 30 to 240 Hz; 0: the server's */
    const char *session; /* join this session; NULL: create one */
    const char *secret;  /* with session: its secret, from the welcome that made it */
    enum prim_client_frame_detail frames;
    int connect_timeout_ms; /* prim_client_connect() only; 0: 10000 */
};

/* The callbacks; any may be NULL. They run inside the service functions, in the loop's
 * thread, and may send (prim_client_spawn() and the others) but not free the client. */
struct prim_client_callbacks {
    void (*welcome)(void *user, struct prim_client *client, const struct prim_client_welcome *w);
    void (*frame)(void *user, struct prim_client *client, const struct prim_client_frame *f);
    void (*event)(void *user, struct prim_client *client, const struct prim_client_event *e);
    /* Once, when the connection has closed. close_code is the server's close frame's code
     * (1005 when it gave none, 0 when none came); why says what happened, why->status 0
     * when the server closed with a close frame. */
    void (*closed)(void *user, struct prim_client *client, int close_code,
                   const struct prim_client_error *why);
};

/*
 * A loop for clients that share one thread's poll. Returns 0 and *out (owned: free it with
 * prim_client_loop_free() after its clients), or PRIM_CLIENT_ENOMEM. Sets libwebsockets'
 * logger, which is the process's, to the one of prim_client_log_to().
 */
PRIM_CLIENT_EXPORT int prim_client_loop_new(struct prim_client_loop **out,
                                            struct prim_client_error *err);

/* Frees a loop whose clients are all freed. NULL is a no-op. */
PRIM_CLIENT_EXPORT void prim_client_loop_free(struct prim_client_loop *loop);

/*
 * Waits up to timeout_ms (0: not at all) for any of the loop's sockets, handles what they
 * have (reading, writing, the callbacks) and returns: after the first round that did
 * something, or at the timeout. Returns 0, PRIM_CLIENT_EINVAL (a negative timeout), or
 * PRIM_CLIENT_ECONNECT if libwebsockets' service fails.
 */
PRIM_CLIENT_EXPORT int prim_client_loop_service(struct prim_client_loop *loop, int timeout_ms,
                                                struct prim_client_error *err);

/*
 * Starts connecting, and returns at once: the handshake, `hello` and the `welcome` happen in
 * the service calls that follow, and so does a failure to connect (the closed callback).
 * loop: borrowed, and outlives the client; NULL gives the client a loop of its own.
 * callbacks: copied; user: handed to them. Returns 0 and *out (owned: prim_client_free()),
 * or PRIM_CLIENT_EINVAL (a missing host, a port outside 1..65535, a token, id or secret of
 * the wrong form, a rate outside 30..240, a binary_version other than 0, 1, 2),
 * PRIM_CLIENT_ENOMEM, PRIM_CLIENT_ECONNECT (the connection could not even start).
 */
PRIM_CLIENT_EXPORT int prim_client_new(struct prim_client **out, struct prim_client_loop *loop,
                                       const struct prim_client_options *options,
                                       const struct prim_client_callbacks *callbacks, void *user,
                                       struct prim_client_error *err);

/*
 * prim_client_new() on a loop of the client's own, then its service until the welcome:
 * blocks up to options->connect_timeout_ms. Returns 0 and *out, joined (its welcome
 * callback has run), or what prim_client_new() returns, or PRIM_CLIENT_ECONNECT (refused,
 * or the handshake was), PRIM_CLIENT_EREFUSED (hello refused: err gives the server's code
 * and message), PRIM_CLIENT_EPROTO, PRIM_CLIENT_ECLOSED, PRIM_CLIENT_ETIMEDOUT; on failure
 * nothing is left to free.
 */
PRIM_CLIENT_EXPORT int prim_client_connect(struct prim_client **out,
                                           const struct prim_client_options *options,
                                           const struct prim_client_callbacks *callbacks,
                                           void *user, struct prim_client_error *err);

/*
 * Closes the connection at once (no `bye`; see prim_client_bye()) and frees the client, and
 * its loop if it has one of its own; the other clients of a shared loop go on. Not from
 * inside a callback. NULL is a no-op.
 */
PRIM_CLIENT_EXPORT void prim_client_free(struct prim_client *client);

/*
 * prim_client_loop_service() on the client's loop. Returns 0, PRIM_CLIENT_ECLOSED once the
 * connection has closed (err says why it did), or what prim_client_loop_service() returns.
 */
PRIM_CLIENT_EXPORT int prim_client_service(struct prim_client *client, int timeout_ms,
                                           struct prim_client_error *err);

/* Where the connection is (see enum prim_client_state). */
PRIM_CLIENT_EXPORT enum prim_client_state prim_client_state(const struct prim_client *client);

/* The welcome (borrowed, the client's until it is freed), or NULL before it came. */
PRIM_CLIENT_EXPORT const struct prim_client_welcome *
prim_client_welcome(const struct prim_client *client);

/* Server messages skipped because they were not what proto/README.md says (a frame of the
 * wrong length, JSON that does not parse, ...): 0 from a well-behaved server. */
PRIM_CLIENT_EXPORT uint64_t prim_client_malformed(const struct prim_client *client);

/* ---- Commands ---------------------------------------------------------------------------
 * Each queues one message, sent when the socket can take it (within the next service
 * calls), and returns 0 with *req (if req is not NULL) set to the req the message carries,
 * which the server echoes in its reply (event has_req, req). They return PRIM_CLIENT_EINVAL
 * for an id that is not 1 to 64 of [A-Za-z0-9_.-] or a number that is not finite,
 * PRIM_CLIENT_ESTATE before the welcome, PRIM_CLIENT_ECLOSED after a bye or the close,
 * PRIM_CLIENT_ENOMEM. Ranges (coordinates within 1000 m, ...) are the server's to check: it
 * answers an error event.
 */

/* `spawn`: agent id stands at (x_m, 0, z_m) facing heading_rad (0: +Z, pi/2: +X). */
PRIM_CLIENT_EXPORT int prim_client_spawn(struct prim_client *client, const char *id, double x_m,
                                         double z_m, double heading_rad, uint64_t *req,
                                         struct prim_client_error *err);

/* `goal`: agent id walks to the target (x_m, y_m, z_m), y the height, and reaches for it. */
PRIM_CLIENT_EXPORT int prim_client_goal(struct prim_client *client, const char *id, double x_m,
                                        double y_m, double z_m, uint64_t *req,
                                        struct prim_client_error *err);

/* `stop`: agent id drops its goal, finishes the action in play and stands. */
PRIM_CLIENT_EXPORT int prim_client_stop(struct prim_client *client, const char *id, uint64_t *req,
                                        struct prim_client_error *err);

/* `despawn`: agent id leaves the session. */
PRIM_CLIENT_EXPORT int prim_client_despawn(struct prim_client *client, const char *id,
                                           uint64_t *req, struct prim_client_error *err);

/* `bye`: the server closes the connection (close code 1000); nothing more may be sent. */
PRIM_CLIENT_EXPORT int prim_client_bye(struct prim_client *client, struct prim_client_error *err);

/*
 * Where libwebsockets' error lines go: emit (each line ends with a newline), or nowhere
 * (NULL, the default): the library itself never prints. It applies to every loop at once,
 * lws's logger being one for the whole process; call it before loops run in other threads.
 */
PRIM_CLIENT_EXPORT void prim_client_log_to(void (*emit)(const char *line));

#ifdef __cplusplus
}
#endif

#endif
