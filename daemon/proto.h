/* SPDX-License-Identifier: MIT */
/*
 * proto.h - protocol v1 on the wire (proto/README.md is the catalogue): client messages
 * decoded and checked into plain structs, server messages encoded. The daemon's only JSON
 * speaker besides the model file. Pure functions, any thread.
 */
#ifndef PRIMD_PROTO_H
#define PRIMD_PROTO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "config.h"
#include "prim.h"
#include "secret.h"

#define PRIMD_ID_MAX 64
#define PRIMD_REQ_MAX 64 /* characters (code points) of a string req */
/* A req as JSON text: the quotes and each character at its longest escape ("\u001f"). */
#define PRIMD_REQ_TEXT (2 + 6 * PRIMD_REQ_MAX + 1)
#define PRIMD_POSITION_MAX_M 1000.0

enum primd_msg {
    PRIMD_MSG_HELLO,
    PRIMD_MSG_SPAWN,
    PRIMD_MSG_GOAL,
    PRIMD_MSG_DESPAWN,
    PRIMD_MSG_BYE,
    PRIMD_MSG_STOP,
    PRIMD_MSG_SNAPSHOT, /* not a client's: a viewer joined, and is owed its session's state */
};

enum primd_format { PRIMD_FORMAT_JSON, PRIMD_FORMAT_BINARY };

/* A client message, checked. req is the echo text ("" when none): JSON of a string or an
 * integer, ready to splice into a reply. */
struct primd_request {
    enum primd_msg type;
    char req[PRIMD_REQ_TEXT];
    char session[PRIMD_ID_MAX + 1];    /* hello; "" = a new session */
    char secret[PRIMD_RANDOM_HEX + 1]; /* hello: the session's, "" when none was given */
    enum primd_format format;          /* hello */
    int binary_version;                /* hello: 1, or 2 (the records, then the sections) */
    int rate_hz;                       /* hello; 0 = the server's */
    char token[256];                   /* hello */
    char id[PRIMD_ID_MAX + 1];         /* spawn, goal, despawn, stop */
    double position[2];                /* spawn: x, z */
    double heading_rad;                /* spawn */
    double target[3];                  /* goal */
};

/* Why a message was refused: a protocol error code (proto/README.md) and a sentence. */
struct primd_refusal {
    int type;         /* the message's enum primd_msg if its type could be read, else -1 */
    const char *code; /* static */
    char message[200];
    char req[PRIMD_REQ_TEXT]; /* the message's req if it could be read */
};

/* Decodes one text message. Returns true with *out filled, or false with *why. */
bool primd_decode(const char *text, size_t len, struct primd_request *out,
                  struct primd_refusal *why);

/* Whether s is an id: 1 to 64 of [A-Za-z0-9_.-]. */
bool primd_valid_id(const char *s);

/* Server messages, malloc'd NUL-terminated JSON text (NULL on allocation failure). req: the
 * echo text or "". */
char *primd_encode_error(const char *code, const char *message, const char *req);
/* secret: the new session's, for its creator alone; NULL when the hello joined one. t0_unix_s:
 * the wall-clock time, Unix seconds, at which the session's frame 0 was due. binary_version:
 * of a binary viewer's frames, 0 for a JSON one. */
char *primd_encode_welcome(const char *session, const char *secret, int rate_hz,
                           enum primd_format format, int binary_version, double t0_unix_s,
                           const struct prim_model *model, const char *req);
/* {type, id, seq, req?}: seq is the first frame that shows what the message says. */
char *primd_encode_simple(const char *type, const char *id, uint32_t seq, const char *req);
/* GET /v1/model: the skeleton, comfort distance and reach heights of the model at path. */
char *primd_encode_model(const struct prim_model *model, const char *path);
char *primd_encode_plan(const char *type, const char *id, uint32_t seq,
                        const struct prim_plan_action *plan, size_t n, const char *req);

/* One agent of a snapshot: its goal, if it has one, and its plan. */
struct primd_agent_state {
    const char *id;
    bool has_goal;
    double goal[3];
    struct prim_plan_action plan[64];
    size_t n_plan; /* <= 64 */
};

/* {type: "snapshot", seq, agents: [{id, goal, actions, step_lengths_m}]}. */
char *primd_encode_snapshot(uint32_t seq, const struct primd_agent_state *agents, size_t n);

/* One agent's state in a frame. */
struct primd_agent_frame {
    const char *id;
    struct prim_pose pose;
    bool contacts[4];   /* prim_agent_contacts() */
    double velocity[2]; /* m/s: the root's x and z over the tick */
};

/* A frame as JSON text, and in the binary layout of proto/README.md: *len bytes that start
 * pad bytes into the buffer returned (room for the WebSocket header in front). The binary
 * frame is that of binary_version 2; its first *v1_len bytes (if v1_len is not NULL) are the
 * same frame in version 1, the records without the sections. */
char *primd_encode_frame_json(uint32_t seq, double t, const struct primd_agent_frame *agents,
                              size_t n, size_t pad, size_t *len);
unsigned char *primd_encode_frame_binary(uint32_t seq, double t,
                                         const struct primd_agent_frame *agents, size_t n,
                                         size_t pad, size_t *len, size_t *v1_len);

#endif /* PRIMD_PROTO_H */
