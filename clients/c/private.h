/* SPDX-License-Identifier: MIT */
/*
 * private.h - what the files of libprim-client share: the client's state, and the functions
 * one file offers the others (prim_client__*, hidden from the library's users).
 *
 * client.c owns the connection (the only file on libwebsockets' sockets), message.c the JSON
 * both ways (the only jansson user), frame.c the binary frames, command.c the public commands,
 * ws.c the WebSocket framing, error.c the status texts. Everything runs in the thread that
 * serves the client's loop.
 */
#ifndef PRIM_CLIENT_PRIVATE_H
#define PRIM_CLIENT_PRIVATE_H

#include "prim-client.h"
#include "ws.h"

#define PRIM_CLIENT_RX_MAX (16u << 20) /* the largest server message taken; longer: skipped */
#define PRIM_CLIENT_MASK_POOL 256      /* random bytes drawn at once for frame masks */

struct lws;

struct prim_client {
    struct prim_client_loop *loop;
    bool own_loop;   /* made by prim_client_new() with no loop given: freed with the client */
    struct lws *wsi; /* NULL before the connection starts and once it has closed */
    enum prim_client_state state;
    struct prim_client_callbacks callbacks;
    void *user;

    /* The options, copied. */
    char host[256];
    int port;
    char path[512];
    char *token; /* owned; NULL for none */
    char session[PRIM_CLIENT_ID_MAX + 1];
    char secret[33];
    enum prim_client_format format;
    int binary_version; /* 1 or 2 */
    double rate_hz;     /* 0: the server's */
    enum prim_client_frame_detail frames;

    struct prim_client__ws ws;
    uint64_t next_req; /* the req of the next message; hello's is 1 */
    bool bye_queued;
    bool close_due;                   /* the server's close is to be answered */
    int close_code;                   /* the server's close frame's, 0 until one came */
    bool failing;                     /* the connection is to be closed, for failure's reason */
    struct prim_client_error failure; /* why it failed, or (once closed) why it closed */
    bool refused;                     /* the hello was answered with an error, given in refusal */
    struct prim_client_error refusal;
    unsigned char masks[PRIM_CLIENT_MASK_POOL];
    size_t masks_used;

    /* Outbound bytes not yet written: out[head .. head + out_len), head room before them
     * for libwebsockets (LWS_PRE). */
    unsigned char *out;
    size_t out_len, out_cap;

    /* The message arriving, reassembled over its pieces; with PRIM_CLIENT_FRAMES_COUNT a
     * JSON frame only up to its head, rx_counted then set and rx_seq its seq. */
    unsigned char *rx;
    size_t rx_len, rx_cap;
    bool rx_binary, rx_too_big, rx_counted;
    uint64_t rx_seq;

    /* The agents of the frame being delivered, kept from frame to frame. */
    struct prim_client_agent *agents;
    size_t agents_cap;

    bool welcomed;
    struct prim_client_welcome welcome;
    uint64_t malformed;
};

/* Fills err (if not NULL) with status and the printf-style sentence; returns status. */
int prim_client__fail(struct prim_client_error *err, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* command.c: whether s is an id of the protocol's form, 1 to 64 of [A-Za-z0-9_.-]. */
bool prim_client__is_id(const char *s);

/* client.c: frames text as one masked WebSocket text message and queues it for writing. */
int prim_client__queue_text(struct prim_client *client, const char *text, size_t n,
                            struct prim_client_error *err);

/* frame.c: room for n agents in client->agents; 0 or PRIM_CLIENT_ENOMEM. */
int prim_client__agents_reserve(struct prim_client *client, size_t n);

/* frame.c: one binary message from the server: a frame delivered, or counted malformed. */
void prim_client__binary_message(struct prim_client *client, const unsigned char *p, size_t n);

/* frame.c: whether the JSON text s[0 .. n) starts as a frame whose seq it shows (primd writes
 * "type" and "seq" first), without parsing the rest. */
bool prim_client__frame_head(const char *s, size_t n, uint64_t *seq);

/* message.c: one text message from the server, decoded and delivered (welcome, events,
 * frames), or counted malformed. */
void prim_client__text_message(struct prim_client *client, const char *text, size_t n);

/* message.c: a request's JSON text (free() it), or NULL when out of memory. type is "stop",
 * "despawn" or "bye" for prim_client__encode_command(); id NULL for "bye". */
char *prim_client__encode_hello(const struct prim_client *client, uint64_t req);
char *prim_client__encode_spawn(const char *id, double x_m, double z_m, double heading_rad,
                                uint64_t req);
char *prim_client__encode_goal(const char *id, double x_m, double y_m, double z_m, uint64_t req);
char *prim_client__encode_command(const char *type, const char *id, uint64_t req);

#endif
