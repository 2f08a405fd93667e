/* SPDX-License-Identifier: MIT */
/*
 * ws.h - the client's side of a WebSocket (RFC 6455) over a byte stream that somebody else
 * moves: the opening handshake's request and the check of its answer, the server's frames
 * parsed as they stream in, and masked frames to send. client.c moves the bytes over a
 * libwebsockets RAW connection.
 *
 * libprim-client does not use lws 4.1's own WebSocket client because that one walks every
 * payload byte through its state machine: primload, built on it, took more than half a core
 * from the primd it measured on the same machine (tests/bench/README.md). Here a payload is
 * handed on in the pieces the socket delivered, and lws still connects, polls, reads and
 * writes.
 *
 * What a server may send and this accepts: unmasked frames without RSV bits (no extension is
 * asked for), text and binary messages in one frame or fragmented, control frames of at most
 * 125 bytes between fragments. Anything else fails the connection (WS_CLIENT_FAILED, with a
 * sentence in error). A text message's UTF-8 is not checked here.
 */
#ifndef PRIM_CLIENT_WS_H
#define PRIM_CLIENT_WS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define WS_CLIENT_KEY_BYTES 16    /* the Sec-WebSocket-Key nonce, before base64 */
#define WS_CLIENT_ANSWER_MAX 4096 /* the handshake answer's head, at most */
#define WS_CLIENT_CONTROL_MAX 125
#define WS_CLIENT_FRAME_HEAD_MAX 14 /* 2, an extended length of 8, a mask of 4 */

enum prim_client__ws_state {
    WS_CLIENT_HANDSHAKE, /* the request is out, the answer's head is not all in */
    WS_CLIENT_OPEN,
    WS_CLIENT_CLOSED, /* the server's close frame is in; what follows it is ignored */
    WS_CLIENT_FAILED,
};

enum prim_client__ws_opcode {
    WS_OP_CONTINUATION = 0x0,
    WS_OP_TEXT = 0x1,
    WS_OP_BINARY = 0x2,
    WS_OP_CLOSE = 0x8,
    WS_OP_PING = 0x9,
    WS_OP_PONG = 0xa,
};

/* What the parser reports, to the user pointer given to prim_client__ws_receive(). Any may
 * be NULL. */
struct prim_client__ws_events {
    void (*open)(void *user); /* the handshake was accepted */
    /* A piece of a data message; first and final say where it sits in the message. An empty
     * message comes as one empty piece with both set. */
    void (*data)(void *user, bool binary, bool first, bool final, const unsigned char *p, size_t n);
    void (*ping)(void *user, const unsigned char *p, size_t n); /* the caller sends the pong */
    /* The server's close frame: its code, or 1005 when it carried none. */
    void (*close)(void *user, int code);
};

struct prim_client__ws {
    enum prim_client__ws_state state;
    const char *error;    /* WS_CLIENT_FAILED: what was wrong, a sentence */
    char error_text[160]; /* where error points when the sentence quotes the server */
    char accept[32];      /* the Sec-WebSocket-Accept the answer must carry */
    char protocol[64];    /* the subprotocol asked for, which it must name; "" for none */
    char answer[WS_CLIENT_ANSWER_MAX];
    size_t answer_len;

    /* The frame arriving. */
    unsigned char head[WS_CLIENT_FRAME_HEAD_MAX];
    size_t head_len, head_need; /* head_need is 2 until the length byte is in */
    uint64_t left;              /* its payload bytes still to come */
    unsigned opcode;
    bool fin;
    unsigned char control[WS_CLIENT_CONTROL_MAX];
    size_t control_len;

    /* The data message arriving, over its fragments. */
    bool in_message, message_binary, message_started;
};

/* Starts a connection: writes into out the GET request that asks host:port for path, with
 * Origin origin (NULL for none) and subprotocol protocol (NULL for none), and the nonce key.
 * Returns its length, or 0 if it does not fit in cap or a name is too long. */
size_t prim_client__ws_start(struct prim_client__ws *ws,
                             const unsigned char key[WS_CLIENT_KEY_BYTES], const char *host,
                             int port, const char *path, const char *origin, const char *protocol,
                             char *out, size_t cap);

/* Takes the next n bytes that came from the server, reporting what they complete. Returns 0,
 * or -1 once the connection has failed (ws->error says why; nothing more is taken). */
int prim_client__ws_receive(struct prim_client__ws *ws, const unsigned char *p, size_t n,
                            const struct prim_client__ws_events *events, void *user);

/* Writes one final frame of opcode with payload masked by mask into out. Returns its length,
 * or 0 if it does not fit in cap (or a control payload is over 125 bytes). */
size_t prim_client__ws_frame(unsigned char *out, size_t cap, enum prim_client__ws_opcode opcode,
                             const void *payload, size_t n, const unsigned char mask[4]);

#endif
