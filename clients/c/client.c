/* SPDX-License-Identifier: MIT */
/*
 * client.c - a client's connection and the loop that serves it: the library's only user of
 * libwebsockets' sockets.
 *
 * Each connection is an lws RAW socket: lws resolves, connects, polls, reads and writes, and
 * ws.c speaks WebSocket over the bytes (ws.h says why lws's own WebSocket client is not
 * used). A loop is one lws context; lws is built with LWS_MAX_SMP=1 here, so a context and
 * its sockets belong to the one thread that serves them, and so do the clients on it.
 *
 * What is sent is framed at once into the client's outbound buffer and written when lws
 * says the socket is writable; what comes is reassembled into the inbound buffer, one
 * message at a time, and handed to frame.c or message.c. Both buffers keep their size from
 * message to message. The server's pings are answered, and its close frame is answered with
 * its code before the server closes the socket.
 */
#include <errno.h>
#include <libwebsockets.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <time.h>

#include "private.h"

#define RX_CHUNK (64 * 1024) /* what one read takes at most */
#define HEAD_MAX 256         /* bytes of a JSON message enough to tell a frame and its seq */
#define OUT_INITIAL 4096     /* the outbound buffer's first size, bytes */
#define HANDSHAKE_MAX 2048   /* the handshake's GET, bytes */
#define CONNECT_TIMEOUT_MS 10000
#define DEFAULT_PATH "/v1/stream"
#define SUBPROTOCOL "prim.v1"

struct prim_client_loop {
    struct lws_context *ctx;
    lws_sorted_usec_list_t timeout; /* ends a prim_client_loop_service() wait */
    bool timed_out;
    bool active; /* the last round delivered something: a message, a close */
};

static void (*log_emit)(const char *line);

static void
forward_log(int level, const char *line)
{
    (void)level;
    if (log_emit != NULL)
        log_emit(line);
}

void
prim_client_log_to(void (*emit)(const char *line))
{
    log_emit = emit;
}

static int callback(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in,
                    size_t len);

static const struct lws_protocols protocols[] = {
    {.name = "prim-client", .callback = callback, .rx_buffer_size = RX_CHUNK},
    {.name = NULL},
};

int
prim_client_loop_new(struct prim_client_loop **out, struct prim_client_error *err)
{
    if (out == NULL)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "prim_client_loop_new: out is NULL");
    struct prim_client_loop *loop = calloc(1, sizeof(*loop));
    if (loop == NULL)
        return prim_client__fail(err, PRIM_CLIENT_ENOMEM, "prim_client_loop_new: out of memory");
    /* the library never prints: lws's lines go where prim_client_log_to() says, or nowhere */
    lws_set_log_level(LLL_ERR, forward_log);
    struct lws_context_creation_info info;
    memset(&info, 0, sizeof(info));
    info.port = CONTEXT_PORT_NO_LISTEN;
    info.protocols = protocols;
    info.gid = (gid_t)-1;
    info.uid = (uid_t)-1;
    info.pt_serv_buf_size = RX_CHUNK;
    info.max_http_header_pool = 1024; /* connections starting at once: lws takes them lazily */
    loop->ctx = lws_create_context(&info);
    if (loop->ctx == NULL) {
        free(loop);
        return prim_client__fail(err, PRIM_CLIENT_ENOMEM,
                                 "prim_client_loop_new: cannot create the libwebsockets context");
    }
    *out = loop;
    return 0;
}

void
prim_client_loop_free(struct prim_client_loop *loop)
{
    if (loop == NULL)
        return;
    lws_context_destroy(loop->ctx);
    free(loop);
}

static void
on_timeout(lws_sorted_usec_list_t *sul)
{
    struct prim_client_loop *loop = lws_container_of(sul, struct prim_client_loop, timeout);
    loop->timed_out = true;
    /* lws runs its timers before it polls, and then polls until the next one is due: the
     * poll is to end now */
    lws_cancel_service(loop->ctx);
}

int
prim_client_loop_service(struct prim_client_loop *loop, int timeout_ms,
                         struct prim_client_error *err)
{
    if (loop == NULL || timeout_ms < 0)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "prim_client_loop_service: expected a loop and a timeout >= 0 "
                                 "ms, got %d",
                                 timeout_ms);
    loop->active = false;
    if (timeout_ms == 0) {
        /* lws 4 ignores a positive timeout (its own timers bound the wait); a negative one
         * makes it poll without waiting */
        if (lws_service(loop->ctx, -1) < 0)
            goto failed;
        return 0;
    }
    loop->timed_out = false;
    lws_sul_schedule(loop->ctx, 0, &loop->timeout, on_timeout, (lws_usec_t)timeout_ms * 1000);
    while (!loop->active && !loop->timed_out) {
        if (lws_service(loop->ctx, 0) < 0) {
            lws_sul_cancel(&loop->timeout);
            goto failed;
        }
    }
    lws_sul_cancel(&loop->timeout);
    return 0;
failed:
    return prim_client__fail(err, PRIM_CLIENT_ECONNECT,
                             "prim_client_loop_service: libwebsockets' service failed");
}

/* ---- the connection's bytes ---- */

/* Room for n more bytes in the outbound buffer; 0 or PRIM_CLIENT_ENOMEM. */
static int
out_reserve(struct prim_client *client, size_t n)
{
    if (client->out_len + n <= client->out_cap)
        return 0;
    size_t cap = client->out_cap ? client->out_cap : OUT_INITIAL;
    while (cap < client->out_len + n)
        cap *= 2;
    unsigned char *out = realloc(client->out, LWS_PRE + cap);
    if (out == NULL)
        return PRIM_CLIENT_ENOMEM;
    client->out = out;
    client->out_cap = cap;
    return 0;
}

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

/* Frames one message into the outbound buffer, masked with four unpredictable bytes
 * (RFC 6455 5.3) from the client's pool, and asks lws for a write. */
static int
queue_frame(struct prim_client *client, enum prim_client__ws_opcode opcode, const void *payload,
            size_t n)
{
    if (client->masks_used + 4 > PRIM_CLIENT_MASK_POOL) {
        if (random_bytes(client->masks, PRIM_CLIENT_MASK_POOL) < 0)
            return PRIM_CLIENT_ECONNECT;
        client->masks_used = 0;
    }
    if (out_reserve(client, n + WS_CLIENT_FRAME_HEAD_MAX) < 0)
        return PRIM_CLIENT_ENOMEM;
    size_t len = prim_client__ws_frame(client->out + LWS_PRE + client->out_len,
                                       client->out_cap - client->out_len, opcode, payload, n,
                                       client->masks + client->masks_used);
    client->masks_used += 4;
    if (len == 0)
        return PRIM_CLIENT_EINVAL; /* a control payload over 125 bytes: ours, never */
    client->out_len += len;
    lws_callback_on_writable(client->wsi);
    return 0;
}

int
prim_client__queue_text(struct prim_client *client, const char *text, size_t n,
                        struct prim_client_error *err)
{
    int rc = queue_frame(client, WS_OP_TEXT, text, n);
    if (rc < 0)
        return prim_client__fail(err, rc, "cannot queue a message: %s", prim_client_strerror(rc));
    return 0;
}

/* ---- the WebSocket's events ---- */

static void
fail_connection(struct prim_client *client, int status, const char *text)
{
    if (client->failing)
        return;
    client->failing = true;
    prim_client__fail(&client->failure, status, "%s", text);
}

static void
ws_opened(void *user)
{
    struct prim_client *client = user;
    client->state = PRIM_CLIENT_HELLO;
    char *hello = prim_client__encode_hello(client, client->next_req++);
    if (hello == NULL || prim_client__queue_text(client, hello, strlen(hello), NULL) < 0)
        fail_connection(client, PRIM_CLIENT_ENOMEM, "out of memory for the hello");
    free(hello);
}

static void
rx_append(struct prim_client *client, const unsigned char *p, size_t n)
{
    if (client->rx_too_big || n == 0)
        return;
    if (client->rx_len + n > PRIM_CLIENT_RX_MAX) {
        client->rx_too_big = true;
        return;
    }
    if (client->rx_len + n > client->rx_cap) {
        size_t cap = client->rx_cap ? client->rx_cap : RX_CHUNK;
        while (cap < client->rx_len + n)
            cap *= 2;
        unsigned char *rx = realloc(client->rx, cap);
        if (rx == NULL) {
            client->rx_too_big = true; /* skipped like one: the next may fit */
            return;
        }
        client->rx = rx;
        client->rx_cap = cap;
    }
    memcpy(client->rx + client->rx_len, p, n);
    client->rx_len += n;
}

static void
ws_data(void *user, bool binary, bool first, bool final, const unsigned char *p, size_t n)
{
    struct prim_client *client = user;
    if (first) {
        client->rx_len = 0;
        client->rx_binary = binary;
        client->rx_too_big = false;
        client->rx_counted = false;
    }
    if (!binary && client->frames == PRIM_CLIENT_FRAMES_COUNT && client->rx_len < HEAD_MAX) {
        /* only the head of a JSON frame is wanted: the rest is skipped as it comes */
        size_t k = n < HEAD_MAX - client->rx_len ? n : HEAD_MAX - client->rx_len;
        rx_append(client, p, k);
        p += k;
        n -= k;
        if (client->rx_len >= HEAD_MAX || final)
            client->rx_counted =
                prim_client__frame_head((const char *)client->rx, client->rx_len, &client->rx_seq);
    }
    if (!client->rx_counted)
        rx_append(client, p, n);
    if (!final)
        return;
    if (client->rx_too_big) {
        client->malformed++;
    } else if (client->rx_counted) {
        struct prim_client_frame frame = {.seq = client->rx_seq};
        if (client->callbacks.frame != NULL)
            client->callbacks.frame(client->user, client, &frame);
    } else if (client->rx_binary) {
        prim_client__binary_message(client, client->rx, client->rx_len);
    } else {
        prim_client__text_message(client, (const char *)client->rx, client->rx_len);
    }
}

static void
ws_pinged(void *user, const unsigned char *p, size_t n)
{
    struct prim_client *client = user;
    if (queue_frame(client, WS_OP_PONG, p, n) < 0)
        fail_connection(client, PRIM_CLIENT_ENOMEM, "out of memory for a pong");
}

/* The server's close: answered with its code; the server then closes the socket. */
static void
ws_closed(void *user, int code)
{
    struct prim_client *client = user;
    client->close_code = code;
    unsigned char payload[2] = {(unsigned char)(code >> 8), (unsigned char)code};
    if (queue_frame(client, WS_OP_CLOSE, payload, code == 1005 ? 0 : 2) < 0)
        fail_connection(client, PRIM_CLIENT_ENOMEM, "out of memory for the close");
}

static const struct prim_client__ws_events ws_events = {ws_opened, ws_data, ws_pinged, ws_closed};

/* ---- libwebsockets ---- */

/* The connection has closed: says why, once. */
static void
finish(struct prim_client *client)
{
    if (client->state == PRIM_CLIENT_CLOSED)
        return;
    client->state = PRIM_CLIENT_CLOSED;
    client->wsi = NULL;
    if (!client->failing) {
        if (client->ws.state == WS_CLIENT_CLOSED)
            prim_client__fail(&client->failure, PRIM_CLIENT_OK,
                              "the server closed the connection with code %d", client->close_code);
        else if (client->ws.state == WS_CLIENT_HANDSHAKE)
            prim_client__fail(&client->failure, PRIM_CLIENT_ECONNECT,
                              "the server closed the connection without answering the "
                              "handshake (is the path right?)");
        else
            prim_client__fail(&client->failure, PRIM_CLIENT_ECLOSED,
                              "the connection closed without a close frame from the server");
    }
    if (client->callbacks.closed != NULL)
        client->callbacks.closed(client->user, client, client->close_code, &client->failure);
}

static int
write_out(struct prim_client *client, struct lws *wsi)
{
    if (client->out_len == 0)
        return 0;
    /* lws keeps what the kernel does not take at once and writes it before anything else */
    size_t n = client->out_len;
    client->out_len = 0;
    if (lws_write(wsi, client->out + LWS_PRE, n, LWS_WRITE_RAW) < (int)n) {
        fail_connection(client, PRIM_CLIENT_ECLOSED, "writing to the server failed");
        return -1;
    }
    return 0;
}

static int
start_handshake(struct prim_client *client)
{
    unsigned char key[WS_CLIENT_KEY_BYTES];
    if (random_bytes(key, sizeof(key)) < 0 || out_reserve(client, HANDSHAKE_MAX) < 0)
        return -1;
    /* no Origin: this is no browser's page (primd takes such clients by default) */
    size_t n = prim_client__ws_start(
        &client->ws, key, client->host, client->port, client->path, NULL, SUBPROTOCOL,
        (char *)client->out + LWS_PRE + client->out_len, client->out_cap - client->out_len);
    if (n == 0)
        return -1;
    client->out_len += n;
    lws_callback_on_writable(client->wsi);
    return 0;
}

static int
callback(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    (void)user;
    struct prim_client *client = lws_get_opaque_user_data(wsi);
    if (client == NULL)
        return 0;
    switch (reason) {
    case LWS_CALLBACK_CLIENT_CONNECTION_ERROR: {
        client->loop->active = true;
        char text[sizeof(client->failure.text)];
        snprintf(text, sizeof(text), "cannot connect to %.100s:%d: %.100s", client->host,
                 client->port, in != NULL ? (const char *)in : "no reason given");
        fail_connection(client, PRIM_CLIENT_ECONNECT, text);
        finish(client);
        break;
    }
    case LWS_CALLBACK_RAW_CONNECTED:
        client->wsi = wsi;
        if (start_handshake(client) < 0) {
            fail_connection(client, PRIM_CLIENT_ENOMEM, "cannot write the handshake");
            return -1;
        }
        break;

    case LWS_CALLBACK_RAW_RX: {
        client->loop->active = true;
        bool handshaking = client->ws.state == WS_CLIENT_HANDSHAKE;
        if (prim_client__ws_receive(&client->ws, in, len, &ws_events, client) < 0)
            fail_connection(client, handshaking ? PRIM_CLIENT_ECONNECT : PRIM_CLIENT_EPROTO,
                            client->ws.error);
        if (client->failing)
            return -1;
        break;
    }
    case LWS_CALLBACK_RAW_WRITEABLE:
        return write_out(client, wsi);

    case LWS_CALLBACK_RAW_CLOSE:
        client->loop->active = true;
        finish(client);
        break;

    default:
        break;
    }
    return 0;
}

/* ---- clients ---- */

/* What primd takes as a token: 1 to 255 visible ASCII characters. */
static bool
is_token(const char *s)
{
    size_t n = 0;
    for (; s[n] != '\0'; n++)
        if (s[n] <= ' ' || s[n] > '~')
            return false;
    return n >= 1 && n <= 255;
}

static int
check_options(const struct prim_client_options *o, const char *call, struct prim_client_error *err)
{
    const char *path = o->path != NULL ? o->path : DEFAULT_PATH;
    if (o->host == NULL || o->host[0] == '\0' || strlen(o->host) >= 256)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected a host name or address of 1 to 255 bytes", call);
    if (o->port < 1 || o->port > 65535)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "%s: expected a port 1 to 65535, got %d",
                                 call, o->port);
    if (path[0] != '/' || strlen(path) >= 512)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected a path starting with '/', shorter than 512 bytes",
                                 call);
    if (o->format != PRIM_CLIENT_FORMAT_JSON && o->format != PRIM_CLIENT_FORMAT_BINARY)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "%s: expected format JSON or BINARY",
                                 call);
    if (o->binary_version < 0 || o->binary_version > 2)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected binary_version 0 (2), 1 or 2, got %d", call,
                                 o->binary_version);
    if (o->rate_hz != 0.0 && !(o->rate_hz >= 30.0 && o->rate_hz <= 240.0))
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected rate_hz 30 to 240, or 0 for the server's, got %g",
                                 call, o->rate_hz);
    if (o->token != NULL && !is_token(o->token))
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected a token of 1 to 255 visible ASCII characters", call);
    if (o->session != NULL && !prim_client__is_id(o->session))
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected a session id of 1 to 64 of [A-Za-z0-9_.-]", call);
    if (o->session != NULL && (o->secret == NULL || strlen(o->secret) != 32 ||
                               strspn(o->secret, "0123456789abcdef") != 32))
        return prim_client__fail(
            err, PRIM_CLIENT_EINVAL,
            "%s: joining a session takes its secret, 32 lowercase hexadecimal digits", call);
    if (o->frames != PRIM_CLIENT_FRAMES_DECODE && o->frames != PRIM_CLIENT_FRAMES_COUNT)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "%s: expected frames DECODE or COUNT",
                                 call);
    return 0;
}

/* The client's own allocations, its loop's too if it has one. */
static void
release(struct prim_client *client)
{
    if (client->own_loop)
        prim_client_loop_free(client->loop);
    free(client->token);
    free(client->out);
    free(client->rx);
    free(client->agents);
    free(client);
}

/* prim_client_new(), for call. */
static int
start(struct prim_client **out, struct prim_client_loop *loop,
      const struct prim_client_options *options, const struct prim_client_callbacks *callbacks,
      void *user, const char *call, struct prim_client_error *err)
{
    if (out == NULL || options == NULL)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "%s: expected out and options, not NULL",
                                 call);
    int rc = check_options(options, call, err);
    if (rc < 0)
        return rc;
    struct prim_client *client = calloc(1, sizeof(*client));
    if (client == NULL)
        return prim_client__fail(err, PRIM_CLIENT_ENOMEM, "%s: out of memory", call);
    client->state = PRIM_CLIENT_CONNECTING;
    if (callbacks != NULL)
        client->callbacks = *callbacks;
    client->user = user;
    snprintf(client->host, sizeof(client->host), "%s", options->host);
    client->port = options->port;
    snprintf(client->path, sizeof(client->path), "%s",
             options->path != NULL ? options->path : DEFAULT_PATH);
    if (options->session != NULL) {
        snprintf(client->session, sizeof(client->session), "%s", options->session);
        snprintf(client->secret, sizeof(client->secret), "%s", options->secret);
    }
    client->format = options->format;
    client->binary_version = options->binary_version != 0 ? options->binary_version : 2;
    client->rate_hz = options->rate_hz;
    client->frames = options->frames;
    client->next_req = 1;
    client->masks_used = PRIM_CLIENT_MASK_POOL; /* drawn at the first frame */
    if (options->token != NULL && (client->token = strdup(options->token)) == NULL) {
        release(client);
        return prim_client__fail(err, PRIM_CLIENT_ENOMEM, "%s: out of memory", call);
    }
    client->loop = loop;
    if (loop == NULL) {
        rc = prim_client_loop_new(&client->loop, err);
        if (rc < 0) {
            free(client->token);
            free(client);
            return rc;
        }
        client->own_loop = true;
    }

    struct lws_client_connect_info ci;
    memset(&ci, 0, sizeof(ci));
    ci.context = client->loop->ctx;
    ci.address = client->host;
    ci.port = client->port;
    ci.host = client->host;
    ci.method = "RAW";
    ci.local_protocol_name = protocols[0].name;
    ci.opaque_user_data = client;
    /* a failure within the call (a name that does not resolve) comes back as its callback,
     * before the call returns: it is reported here, with no closed callback */
    struct prim_client_callbacks saved = client->callbacks;
    client->callbacks = (struct prim_client_callbacks){0};
    client->wsi = lws_client_connect_via_info(&ci);
    client->callbacks = saved;
    if (client->wsi == NULL || client->state == PRIM_CLIENT_CLOSED) {
        rc = prim_client__fail(err, PRIM_CLIENT_ECONNECT, "%s: %s", call,
                               client->failing ? client->failure.text
                                               : "libwebsockets could not start the connection");
        if (client->wsi != NULL)
            lws_set_opaque_user_data(client->wsi, NULL);
        release(client);
        return rc;
    }
    *out = client;
    return 0;
}

int
prim_client_new(struct prim_client **out, struct prim_client_loop *loop,
                const struct prim_client_options *options,
                const struct prim_client_callbacks *callbacks, void *user,
                struct prim_client_error *err)
{
    return start(out, loop, options, callbacks, user, "prim_client_new", err);
}

void
prim_client_free(struct prim_client *client)
{
    if (client == NULL)
        return;
    if (client->wsi != NULL) {
        lws_set_opaque_user_data(client->wsi, NULL);
        if (!client->own_loop) /* the loop's destruction closes it otherwise */
            lws_set_timeout(client->wsi, PENDING_TIMEOUT_USER_OK, LWS_TO_KILL_SYNC);
    }
    release(client);
}

int
prim_client_connect(struct prim_client **out, const struct prim_client_options *options,
                    const struct prim_client_callbacks *callbacks, void *user,
                    struct prim_client_error *err)
{
    if (out == NULL || options == NULL)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "prim_client_connect: expected out and options, not NULL");
    int timeout_ms =
        options->connect_timeout_ms > 0 ? options->connect_timeout_ms : CONNECT_TIMEOUT_MS;
    struct prim_client *client;
    int rc = start(&client, NULL, options, callbacks, user, "prim_client_connect", err);
    if (rc < 0)
        return rc;
    struct timespec start, now;
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (;;) {
        if (client->refused) {
            rc = prim_client__fail(err, PRIM_CLIENT_EREFUSED, "prim_client_connect: %s",
                                   client->refusal.text);
            break;
        }
        if (client->state == PRIM_CLIENT_JOINED) {
            *out = client;
            return 0;
        }
        if (client->state == PRIM_CLIENT_CLOSED) {
            rc = prim_client__fail(
                err, client->failure.status ? client->failure.status : PRIM_CLIENT_ECLOSED,
                "prim_client_connect: %s", client->failure.text);
            break;
        }
        clock_gettime(CLOCK_MONOTONIC, &now);
        long left_ms = timeout_ms - ((now.tv_sec - start.tv_sec) * 1000 +
                                     (now.tv_nsec - start.tv_nsec) / 1000000);
        if (left_ms <= 0) {
            rc = prim_client__fail(err, PRIM_CLIENT_ETIMEDOUT,
                                   "prim_client_connect: no welcome from %s:%d within %d ms",
                                   client->host, client->port, timeout_ms);
            break;
        }
        rc = prim_client_loop_service(client->loop, (int)left_ms, err);
        if (rc < 0)
            break;
    }
    prim_client_free(client);
    return rc;
}

int
prim_client_service(struct prim_client *client, int timeout_ms, struct prim_client_error *err)
{
    if (client == NULL)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "prim_client_service: client is NULL");
    if (client->state != PRIM_CLIENT_CLOSED) {
        int rc = prim_client_loop_service(client->loop, timeout_ms, err);
        if (rc < 0)
            return rc;
    }
    if (client->state == PRIM_CLIENT_CLOSED)
        return prim_client__fail(err, PRIM_CLIENT_ECLOSED, "prim_client_service: closed: %s",
                                 client->failure.text);
    return 0;
}

enum prim_client_state
prim_client_state(const struct prim_client *client)
{
    return client->state;
}

const struct prim_client_welcome *
prim_client_welcome(const struct prim_client *client)
{
    return client->welcomed ? &client->welcome : NULL;
}

uint64_t
prim_client_malformed(const struct prim_client *client)
{
    return client->malformed;
}
