/* SPDX-License-Identifier: MIT */
#define _GNU_SOURCE /* syscall(): glibc 2.36 has no sched_setattr() */
/*
 * ws.c - WebSocket connections (see ws.h and proto/README.md).
 *
 * Each connection is a viewer. Its messages are decoded here (proto.c); spawn, goal, stop
 * and despawn go to its session's worker, whose replies come back through the session's
 * outbox, and so does the snapshot owed to a viewer that joins a session, before its frames.
 * A viewer has a queue of messages (replies, errors, events) and a last frame sent: when it
 * is writeable it gets the next message, else the session's newest frame if that is newer.
 * So a slow viewer loses frames, never delays anyone, and never holds more than one; one
 * that has lost max_dropped_frames in a row, or lets its queue grow past QUEUE_MAX, is
 * closed. Sockets get TCP_NOTSENT_LOWAT so that the kernel keeps little unsent. Frames are
 * released at their due times by a timerfd in the service loop (session.h).
 */
#include <arpa/inet.h>
#include <errno.h>
#include <libwebsockets.h>
#include <math.h>
#include <linux/sockios.h>
#include <linux/tcp.h> /* struct tcp_info with tcpi_bytes_received */
#include <netinet/in.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "access.h"
#include "address.h"
#include "backoff.h"
#include "log.h"
#include "proto.h"
#include "secret.h"
#include "ws.h"

#define QUEUE_MAX 256         /* messages waiting for one viewer before it is closed */
#define MESSAGES_PER_WRITE 16 /* sent in one writeable callback at most */
/*
 * Bytes the kernel may hold unsent for one socket: at least NOTSENT_LOWAT, and two of the
 * viewer's frames once those are bigger (a crowd's frame is 30 kB at 100 agents). Below one
 * frame, every frame would go out in pieces, each a send, a copy into lws and a poll round;
 * two frames are 33 ms at 60 Hz, still no hidden backlog.
 */
#define NOTSENT_LOWAT (16 * 1024)
#define NOTSENT_FRAMES 2
#define NOTSENT_MAX (1024 * 1024)
#define READ_PAUSE_S 0.25  /* a connection over its message budget is not read for this long */
#define READ_DRAIN_S 0.01  /* then what waited is read, with no pause, for this long */
#define BACKOFF_SLOTS 1024 /* addresses whose wrong tokens are remembered */
/*
 * Receive in 4 kB pieces (client messages are small); send each message to send() whole:
 * with tx_packet_size 0, lws cuts every send at the receive size, copies the rest into its
 * own buffer and sends it piece by piece over further poll rounds.
 */
#define RX_BUFFER 4096
#define SERVICE_BUFFER (64 * 1024) /* lws's per-thread buffer, a read at most */
#define TX_PACKET_MAX (4u << 20)

_Static_assert(PRIMD_PAD >= LWS_PRE, "frames leave room for the WebSocket header");

const char *const primd_ws_error_codes[24] = {
    "bad_json",        "bad_message",      "unknown_type", "not_joined",
    "already_joined",  "unauthorized",     "bad_id",       "duplicate_id",
    "unknown_agent",   "out_of_range",     "unreachable",  "too_many_sessions",
    "too_many_agents", "too_many_viewers", "rate_limited", "too_big",
    "too_slow",        "internal",         NULL,
};

struct viewer {
    struct viewer *prev, *next; /* every connection */
    struct lws *wsi;
    uint64_t id;
    struct primd_session *session; /* NULL until hello */
    enum primd_format format;
    int binary_version;     /* of its binary frames: 1 or 2 */
    bool awaiting_snapshot; /* joined a session: no frame before its snapshot */
    bool sent_frame;
    uint32_t last_seq;
    uint64_t dropped_in_row;
    struct primd_outbound *queue, *queue_tail;
    size_t queued;
    unsigned char *rx; /* a message arriving in fragments */
    size_t rx_len;
    double tokens, tokens_at; /* message rate limit: a token bucket */
    double limited_at;        /* when rate_limited was last said */
    bool paused;              /* over its budget: not read until READ_PAUSE_S is up */
    uint64_t rx_known;        /* bytes of the stream accounted for (sweep()) */
    size_t frame_left;        /* payload bytes of the data frame being received still to come */
    double resumed_at;        /* when its last pause ended */
    char ip[64];
    bool closing;
    enum lws_close_status close_status;
    char close_reason[64];
    int notsent_lowat; /* TCP_NOTSENT_LOWAT as set on the socket */
};

struct ip_count {
    char ip[64];
    size_t n;
};

struct primd_ws {
    const struct primd_config *cfg;
    struct primd_sessions *sessions;
    struct lws_context *ctx;
    struct viewer *viewers;
    uint64_t next_id;
    struct ip_count *ips;
    size_t n_ips;
    bool stop;
    int listener;                  /* the listening socket, ours: lws only serves what it accepts */
    int release_timer;             /* a timerfd in the service loop: the next frame's due time */
    struct primd_backoff *backoff; /* addresses refused after wrong tokens; NULL without one */
    lws_sorted_usec_list_t sweep;  /* sweep()'s timer */
    int heads;                     /* an epoll of the connections whose head is being read */
    struct head *reading;          /* those connections, newest first */
    struct peer *adopting;         /* the connection lws is being given */
    struct primd_ws_counters counters;
};

static void
count_error(struct primd_ws *ws, const char *code)
{
    for (int i = 0; primd_ws_error_codes[i] != NULL; i++)
        if (strcmp(primd_ws_error_codes[i], code) == 0)
            __atomic_add_fetch(&ws->counters.errors[i], 1, __ATOMIC_RELAXED);
}

/* ---- Per-IP connection counts (service thread only) ------------------------------------ */

static struct ip_count *
ip_entry(struct primd_ws *ws, const char *ip, bool create)
{
    for (size_t i = 0; i < ws->n_ips; i++)
        if (strcmp(ws->ips[i].ip, ip) == 0)
            return &ws->ips[i];
    if (!create)
        return NULL;
    struct ip_count *grown = realloc(ws->ips, (ws->n_ips + 1) * sizeof(*grown));
    if (grown == NULL)
        return NULL;
    ws->ips = grown;
    struct ip_count *e = &ws->ips[ws->n_ips++];
    snprintf(e->ip, sizeof(e->ip), "%s", ip);
    e->n = 0;
    return e;
}

static void
ip_release(struct primd_ws *ws, const char *ip)
{
    struct ip_count *e = ip_entry(ws, ip, false);
    if (e != NULL && e->n > 0 && --e->n == 0)
        *e = ws->ips[--ws->n_ips];
}

/* ---- Listening and accepting (service thread only) ------------------------------------- */

/*
 * primd makes its listening socket itself and hands lws each connection it accepts: so a
 * bind is exactly the address asked for (IPv4 or IPv6, never widened), a bind that fails is
 * an error at start, and a connection is counted against its address before a byte of its
 * handshake is read. An address over its share is answered 429 and closed at once; the count
 * is released when lws frees the connection (LWS_CALLBACK_WSI_DESTROY), handshake done or not.
 */
#define ACCEPTS_PER_WAKE 64 /* then the other sockets get their turn */

/*
 * The head of a handshake is read here, up to HEAD_MAX bytes, before lws sees the connection:
 * lws 4.1 closes a connection whose headers overflow its table without a word, so a head too
 * big is answered 431 here, and one not complete within HANDSHAKE_TIMEOUT_S 408, however
 * slowly it trickles (lws's own timeout is reset by every byte).
 */
#define HEAD_MAX 8192
#define HANDSHAKE_TIMEOUT_S 5

/* What a connection's lws wsi carries (its opaque user data) from the accept on. */
struct peer {
    char ip[64];     /* the address it is counted against */
    size_t head_len; /* bytes of its handshake's head, up to its blank line */
};

struct head {
    struct head *prev, *next;
    int fd;            /* -1 once lws has it */
    double since_s;    /* accepted at (primd_now()) */
    struct peer *peer; /* malloc'd; NULL once lws has it */
    size_t len;
    char data[HEAD_MAX];
};

static int
listen_on(const char *address, int port, char err[256])
{
    struct sockaddr_storage ss;
    socklen_t len;
    struct sockaddr_in *sin = (struct sockaddr_in *)(void *)&ss;
    struct sockaddr_in6 *sin6 = (struct sockaddr_in6 *)(void *)&ss;
    memset(&ss, 0, sizeof(ss));
    if (inet_pton(AF_INET, address, &sin->sin_addr) == 1) {
        sin->sin_family = AF_INET;
        sin->sin_port = htons((uint16_t)port);
        len = sizeof(*sin);
    } else if (inet_pton(AF_INET6, address, &sin6->sin6_addr) == 1) {
        sin6->sin6_family = AF_INET6;
        sin6->sin6_port = htons((uint16_t)port);
        len = sizeof(*sin6);
    } else {
        snprintf(err, 256, "ws: bad bind address \"%.63s\"", address);
        return -1;
    }
    int fd = socket(ss.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0), on = 1;
    /* "::" takes IPv4 too, on the one socket; a specific IPv6 address only itself. */
    int v6only = ss.ss_family == AF_INET6 && !IN6_IS_ADDR_UNSPECIFIED(&sin6->sin6_addr);
    if (fd < 0 || setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof(on)) != 0 ||
        (ss.ss_family == AF_INET6 &&
         setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &v6only, sizeof(v6only)) != 0) ||
        bind(fd, (struct sockaddr *)&ss, len) != 0 || listen(fd, SOMAXCONN) != 0) {
        snprintf(err, 256, "ws: cannot listen on %s%s%s:%d: %s",
                 ss.ss_family == AF_INET6 ? "[" : "", address, ss.ss_family == AF_INET6 ? "]" : "",
                 port, strerror(errno));
        if (fd >= 0)
            close(fd);
        return -1;
    }
    return fd;
}

/* The peer's address as lws_get_peer_simple() writes it: IPv4-mapped IPv6 as plain IPv4. */
static void
peer_address(const struct sockaddr_storage *ss, char out[64])
{
    const struct sockaddr_in6 *sin6 = (const struct sockaddr_in6 *)(const void *)ss;
    snprintf(out, 64, "?");
    if (ss->ss_family == AF_INET)
        inet_ntop(AF_INET, &((const struct sockaddr_in *)(const void *)ss)->sin_addr, out, 64);
    else if (ss->ss_family == AF_INET6 && IN6_IS_ADDR_V4MAPPED(&sin6->sin6_addr))
        inet_ntop(AF_INET, &sin6->sin6_addr.s6_addr[12], out, 64);
    else if (ss->ss_family == AF_INET6)
        inet_ntop(AF_INET6, &sin6->sin6_addr, out, 64);
}

static void
refuse(int fd, const char *response)
{
    /* A fresh socket's buffer takes these few bytes whole, or the peer does without them. */
    ssize_t n = send(fd, response, strlen(response), MSG_DONTWAIT | MSG_NOSIGNAL);
    (void)n;
    close(fd);
}

static void
accept_connections(struct primd_ws *ws)
{
    for (int i = 0; i < ACCEPTS_PER_WAKE; i++) {
        struct sockaddr_storage ss;
        socklen_t len = sizeof(ss);
        int fd = accept4(ws->listener, (struct sockaddr *)&ss, &len, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0)
            return; /* EAGAIN; or out of descriptors, retried at the next wake */
        char ip[64];
        peer_address(&ss, ip);
        struct ip_count *e = ip_entry(ws, ip, true);
        if (e == NULL || e->n >= ws->cfg->max_connections_per_ip) {
            __atomic_add_fetch(&ws->counters.connections_refused, 1, __ATOMIC_RELAXED);
            refuse(fd, "HTTP/1.1 429 Too Many Requests\r\nConnection: close\r\n"
                       "Content-Length: 0\r\n\r\n");
            continue;
        }
        e->n++;
        struct peer *held = calloc(1, sizeof(*held));
        if (held == NULL) {
            ip_release(ws, ip);
            close(fd);
            continue;
        }
        /* What lws's own listener would set (no Nagle: a frame goes out whole, at once). */
        int lowat = NOTSENT_LOWAT, on = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NOTSENT_LOWAT, &lowat, sizeof(lowat));
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, sizeof(on));
        struct head *h = malloc(sizeof(*h));
        struct epoll_event ev = {.events = EPOLLIN, .data.ptr = h};
        if (h == NULL || epoll_ctl(ws->heads, EPOLL_CTL_ADD, fd, &ev) != 0) {
            free(h);
            ip_release(ws, ip);
            free(held);
            close(fd);
            continue;
        }
        memcpy(held->ip, ip, sizeof(ip));
        *h = (struct head){.next = ws->reading, .fd = fd, .since_s = primd_now(), .peer = held};
        if (ws->reading != NULL)
            ws->reading->prev = h;
        ws->reading = h;
    }
}

/* Forgets h, closing its socket after response (NULL: none) and giving back its count. */
static void
head_drop(struct primd_ws *ws, struct head *h, const char *response)
{
    epoll_ctl(ws->heads, EPOLL_CTL_DEL, h->fd, NULL);
    if (h->prev != NULL)
        h->prev->next = h->next;
    else
        ws->reading = h->next;
    if (h->next != NULL)
        h->next->prev = h->prev;
    if (h->fd >= 0) {
        if (response != NULL)
            refuse(h->fd, response);
        else
            close(h->fd);
    }
    if (h->peer != NULL) {
        ip_release(ws, h->peer->ip);
        free(h->peer);
    }
    free(h);
}

/* Reads what h's socket has; a complete head goes to lws with the connection. */
static void
head_read(struct primd_ws *ws, struct head *h)
{
    ssize_t n = recv(h->fd, h->data + h->len, sizeof(h->data) - h->len, 0);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
        head_drop(ws, h, NULL);
        return;
    }
    if (n < 0)
        return;
    size_t from = h->len > 3 ? h->len - 3 : 0;
    h->len += (size_t)n;
    const char *end = memmem(h->data + from, h->len - from, "\r\n\r\n", 4);
    if (end == NULL) {
        if (h->len == sizeof(h->data))
            head_drop(ws, h,
                      "HTTP/1.1 431 Request Header Fields Too Large\r\nConnection: close\r\n"
                      "Content-Length: 0\r\n\r\n");
        return;
    }
    /* lws takes the descriptor, and the address with it (at SERVER_NEW_CLIENT_INSTANTIATED:
     * the opaque pointer lws sets when it makes the connection, NULL here, is set by then). */
    int fd = h->fd;
    epoll_ctl(ws->heads, EPOLL_CTL_DEL, fd, NULL);
    h->fd = -1;
    h->peer->head_len = (size_t)(end + 4 - h->data);
    ws->adopting = h->peer;
    struct lws *wsi = lws_adopt_socket_vhost_readbuf(lws_get_vhost_by_name(ws->ctx, "default"), fd,
                                                     h->data, h->len);
    if (wsi != NULL || ws->adopting == NULL)
        h->peer = NULL; /* lws holds it now: released at LWS_CALLBACK_WSI_DESTROY */
    ws->adopting = NULL;
    head_drop(ws, h, NULL);
}

static void
heads_ready(struct primd_ws *ws)
{
    struct epoll_event evs[64];
    int n = epoll_wait(ws->heads, evs, 64, 0);
    for (int i = 0; i < n; i++)
        head_read(ws, evs[i].data.ptr);
}

/* Connections whose head is overdue are answered 408 and closed. */
static void
heads_expire(struct primd_ws *ws, double now)
{
    struct head *h = ws->reading;
    while (h != NULL) {
        struct head *next = h->next;
        if (now - h->since_s > HANDSHAKE_TIMEOUT_S)
            head_drop(ws, h,
                      "HTTP/1.1 408 Request Timeout\r\nConnection: close\r\n"
                      "Content-Length: 0\r\n\r\n");
        h = next;
    }
}

/* ---- Sending --------------------------------------------------------------------------- */

static void
enqueue(struct primd_ws *ws, struct viewer *v, struct primd_outbound *o)
{
    if (o == NULL)
        return;
    if (v->queued >= QUEUE_MAX) {
        free(o);
        if (!v->closing) {
            v->closing = true;
            v->close_status = LWS_CLOSE_STATUS_POLICY_VIOLATION;
            snprintf(v->close_reason, sizeof(v->close_reason), "too_slow");
            count_error(ws, "too_slow");
        }
    } else {
        if (v->queue_tail != NULL)
            v->queue_tail->next = o;
        else
            v->queue = o;
        v->queue_tail = o;
        v->queued++;
    }
    lws_callback_on_writable(v->wsi);
}

static void
send_error(struct primd_ws *ws, struct viewer *v, const char *code, const char *message,
           const char *req)
{
    count_error(ws, code);
    enqueue(ws, v, primd_outbound_new(v->id, primd_encode_error(code, message, req)));
}

/*
 * Closes v once its queue is sent, or drops its socket CLOSE_GRACE_S later: the close frame
 * waits for the socket to take it, which one that stopped reading never does (it would stay
 * open, its session held, until the hang-up for silence, or for ever while it sends).
 */
#define CLOSE_GRACE_S 2
static void
close_after(struct viewer *v, enum lws_close_status status, const char *reason)
{
    v->closing = true;
    v->close_status = status;
    snprintf(v->close_reason, sizeof(v->close_reason), "%s", reason);
    lws_set_timeout(v->wsi, PENDING_TIMEOUT_CLOSE_SEND, CLOSE_GRACE_S);
    lws_callback_on_writable(v->wsi);
}

/* Raises the socket's unsent allowance to NOTSENT_FRAMES frames of frame_len bytes. */
static void
fit_notsent_lowat(struct viewer *v, size_t frame_len)
{
    size_t want = NOTSENT_FRAMES * frame_len;
    if (want <= (size_t)v->notsent_lowat || v->notsent_lowat >= NOTSENT_MAX)
        return;
    int lowat = want < NOTSENT_MAX ? (int)want : NOTSENT_MAX;
    if (setsockopt(lws_get_socket_fd(v->wsi), IPPROTO_TCP, TCP_NOTSENT_LOWAT, &lowat,
                   sizeof(lowat)) == 0)
        v->notsent_lowat = lowat;
}

/*
 * Queued messages, as many as the socket takes (up to MESSAGES_PER_WRITE), then the newest
 * frame if it is newer and the queue is empty. -1 closes. A tick can answer a viewer 8
 * commands, and a message each writeable callback would hold its frames back for as many
 * poll rounds.
 */
static int
writeable(struct primd_ws *ws, struct viewer *v)
{
    int sent = 0;
    for (; v->queue != NULL; sent++) {
        if (sent == MESSAGES_PER_WRITE || (sent > 0 && lws_send_pipe_choked(v->wsi))) {
            lws_callback_on_writable(v->wsi);
            return 0;
        }
        struct primd_outbound *o = v->queue;
        v->queue = o->next;
        if (v->queue == NULL)
            v->queue_tail = NULL;
        v->queued--;
        int n = lws_write(v->wsi, o->data + PRIMD_PAD, o->len, LWS_WRITE_TEXT);
        bool close_now = o->close_after;
        if (o->opens_frames)
            v->awaiting_snapshot = false;
        free(o);
        if (n < 0)
            return -1;
        if (close_now) {
            v->closing = true;
            v->close_status = LWS_CLOSE_STATUS_POLICY_VIOLATION;
        }
    }
    if (sent > 0 && lws_send_pipe_choked(v->wsi)) {
        lws_callback_on_writable(v->wsi);
        return 0;
    }
    if (v->closing) {
        lws_close_reason(v->wsi, v->close_status, (unsigned char *)v->close_reason,
                         strlen(v->close_reason));
        return -1;
    }
    if (v->session == NULL || v->awaiting_snapshot)
        return 0;
    struct primd_frame *f = primd_session_frame(v->session);
    bool mine = f != NULL && (v->format == PRIMD_FORMAT_BINARY ? f->bin : f->json) != NULL;
    if (!mine || (v->sent_frame && f->seq == v->last_seq)) {
        primd_frame_unref(f); /* none yet, or made before this viewer's format was wanted */
        return 0;
    }
    if (v->sent_frame && f->seq > v->last_seq + 1) {
        __atomic_add_fetch(&ws->counters.frames_dropped, f->seq - v->last_seq - 1,
                           __ATOMIC_RELAXED);
        v->dropped_in_row += f->seq - v->last_seq - 1;
    } else {
        v->dropped_in_row = 0;
    }
    /* Binary version 1 is version 2's first bytes: the records without the sections. */
    size_t bin_len = v->binary_version == 2 ? f->bin_len : f->bin_v1_len;
    size_t len = v->format == PRIMD_FORMAT_BINARY ? bin_len : f->json_len;
    fit_notsent_lowat(v, len);
    int n = v->format == PRIMD_FORMAT_BINARY
                ? lws_write(v->wsi, f->bin + PRIMD_PAD, bin_len, LWS_WRITE_BINARY)
                : lws_write(v->wsi, f->json + PRIMD_PAD, f->json_len, LWS_WRITE_TEXT);
    v->sent_frame = true;
    v->last_seq = f->seq;
    primd_frame_unref(f);
    if (n < 0)
        return -1;
    __atomic_add_fetch(&ws->counters.frames_sent, 1, __ATOMIC_RELAXED);
    return 0;
}

/* ---- Receiving ------------------------------------------------------------------------- */

/* Answers unauthorized and closes the connection once that is sent. */
static void
refuse_hello(struct primd_ws *ws, struct viewer *v, const char *message, const char *req)
{
    count_error(ws, "unauthorized");
    struct primd_outbound *o =
        primd_outbound_new(v->id, primd_encode_error("unauthorized", message, req));
    if (o != NULL)
        o->close_after = true;
    enqueue(ws, v, o);
    snprintf(v->close_reason, sizeof(v->close_reason), "unauthorized");
}

/*
 * Whether the hello carries the server's token, compared in constant time. A wrong one is
 * logged with the address, whose hellos are then refused unread for a while, longer each time
 * (backoff.h), so that the token cannot be guessed at the rate hellos can be sent.
 */
static bool
token_accepted(struct primd_ws *ws, struct viewer *v, const struct primd_request *r)
{
    char group[PRIMD_ADDRESS_MAX];
    primd_address_group(v->ip, group);
    double now = primd_now(), wait = primd_backoff_refused(ws->backoff, group, now);
    if (wait > 0.0) {
        char message[128];
        snprintf(message, sizeof(message),
                 "wrong tokens came from your address: its hellos are refused for %.0f s more",
                 ceil(wait));
        refuse_hello(ws, v, message, r->req);
        return false;
    }
    if (primd_secret_equal(r->token, ws->cfg->token)) {
        primd_backoff_passed(ws->backoff, group);
        return true;
    }
    unsigned in_row, unread;
    wait = primd_backoff_failed(ws->backoff, group, now, &in_row, &unread);
    fprintf(stderr,
            "primd: ws: %s: %s token in a hello (%u in a row; %u hellos refused unread since the "
            "one before): its hellos are refused for %g s\n",
            v->ip, r->token[0] != '\0' ? "a wrong" : "no", in_row, unread, wait);
    refuse_hello(ws, v, "expected the server's token", r->req);
    return false;
}

static void
hello(struct primd_ws *ws, struct viewer *v, const struct primd_request *r)
{
    const struct primd_config *cfg = ws->cfg;
    if (cfg->token[0] != '\0' && !token_accepted(ws, v, r))
        return;
    struct primd_session *ss;
    const char *secret = NULL;
    if (r->session[0] != '\0') {
        /* One answer for a session that does not exist and a missing or wrong secret. */
        ss = primd_session_join(ws->sessions, r->session, r->secret);
        if (ss == NULL) {
            refuse_hello(ws, v, "expected the id of a session on this server and its secret",
                         r->req);
            return;
        }
        if (primd_session_viewers(ss) >= cfg->max_viewers_per_session) {
            send_error(ws, v, "too_many_viewers", "the session has as many viewers as it may",
                       r->req);
            return;
        }
    } else {
        const char *code = NULL, *message = NULL;
        ss = primd_session_create(ws->sessions, r->rate_hz ? r->rate_hz : cfg->rate_hz, v->ip,
                                  &code, &message);
        if (ss == NULL) {
            send_error(ws, v, code, message, r->req);
            return;
        }
        secret = primd_session_secret(ss);
    }
    v->session = ss;
    v->format = r->format;
    v->binary_version = r->binary_version;
    primd_session_viewer_joined(ss, v->format);
    __atomic_add_fetch(&ws->counters.viewers, 1, __ATOMIC_RELAXED);
    enqueue(ws, v,
            primd_outbound_new(v->id,
                               primd_encode_welcome(
                                   primd_session_id(ss), secret, primd_session_rate(ss), v->format,
                                   v->format == PRIMD_FORMAT_BINARY ? v->binary_version : 0,
                                   primd_session_t0_unix_s(ss), primd_session_model(ss), r->req)));
    /* A session joined has agents a viewer has not seen made: their goals and plans come in
     * a snapshot, and its frames after it. */
    if (secret == NULL)
        v->awaiting_snapshot = primd_session_snapshot(ss, v->id);
}

/*
 * A connection over its budget is not read for READ_PAUSE_S. A message read alone costs the
 * service thread a wake, dearer than the message (tests/bench/README.md), so a flooder is read a
 * few times a second in bulk: after a pause, what waited in its socket is read in
 * back-to-back service rounds, within READ_DRAIN_S, and mostly dropped; then it pauses again.
 */
static void
pause_reading(struct primd_ws *ws, struct viewer *v, double now)
{
    if (v->paused || now - v->resumed_at < READ_DRAIN_S)
        return;
    v->paused = true;
    lws_rx_flow_control(v->wsi, 0);
    lws_set_timer_usecs(v->wsi, (lws_usec_t)(READ_PAUSE_S * 1e6));
    __atomic_add_fetch(&ws->counters.read_pauses, 1, __ATOMIC_RELAXED);
}

/* The message budget's bucket, refilled for the time since it was last looked at. */
static void
refill(struct primd_ws *ws, struct viewer *v, double now)
{
    double rate = ws->cfg->max_messages_per_s;
    v->tokens = fmin(2.0 * rate, v->tokens + (now - v->tokens_at) * rate);
    v->tokens_at = now;
}

/*
 * The rate limit, a bucket of 2 s of messages refilled at the allowed rate: false when the
 * message is to be dropped (said at most once a second, counted always).
 */
static bool
within_budget(struct primd_ws *ws, struct viewer *v)
{
    double now = primd_now();
    refill(ws, v, now);
    if (v->tokens >= 1.0) {
        v->tokens -= 1.0;
        return true;
    }
    if (now - v->limited_at >= 1.0) {
        v->limited_at = now;
        send_error(ws, v, "rate_limited", "more messages a second than this server takes", "");
    } else {
        count_error(ws, "rate_limited");
    }
    pause_reading(ws, v, now);
    return false;
}

static void
message(struct primd_ws *ws, struct viewer *v, const unsigned char *text, size_t len)
{
    struct primd_request r;
    struct primd_refusal why;
    if (!primd_decode((const char *)text, len, &r, &why)) {
        /* Who may say it comes before what it says (proto/README.md, the order of checks). */
        if (why.type == PRIMD_MSG_HELLO && v->session != NULL)
            send_error(ws, v, "already_joined", "this connection has said hello already", why.req);
        else if (why.type >= 0 && why.type != PRIMD_MSG_HELLO && v->session == NULL)
            send_error(ws, v, "not_joined", "expected a hello first", why.req);
        else
            send_error(ws, v, why.code, why.message, why.req);
        return;
    }
    if (r.type == PRIMD_MSG_BYE) {
        close_after(v, LWS_CLOSE_STATUS_NORMAL, "bye");
        return;
    }
    if (r.type == PRIMD_MSG_HELLO) {
        if (v->session != NULL)
            send_error(ws, v, "already_joined", "this connection has said hello already", r.req);
        else
            hello(ws, v, &r);
        return;
    }
    if (v->session == NULL) {
        send_error(ws, v, "not_joined", "expected a hello first", r.req);
        return;
    }
    const char *code, *why_not;
    if (!primd_session_command(v->session, &r, v->id, &code, &why_not))
        send_error(ws, v, code, why_not, r.req);
}

/*
 * Control frames (ping, pong, close) are answered inside lws, unseen by this file, so a ping
 * flood would bypass the message budget. They are counted from the socket instead: every
 * SWEEP_S, the bytes the kernel took for a connection that are neither in its receive
 * queue nor accounted for by its handshake and data frames are control frames, and are
 * charged to the message budget as if each were the smallest a client can send (2 header and
 * 4 mask bytes). Over the budget, the connection is closed (1008): a client that answers
 * pings sends a pong per ping_after_s. CONTROL_SLACK covers what lws read and has not yet
 * handed over (a service buffer's worth held while the connection is paused, and a receive
 * buffer being parsed): a constant offset, so a flood is seen whole after the first sweep.
 *
 * The same count finds unmasked data frames, which lws 4.1 takes without a word (its server
 * parser keeps the mask bit to itself): the handshake and every data frame, its header with
 * 4 mask bytes, are credited exactly, so no masked stream is ever credited more than the
 * kernel handed on; one that is has sent frames 4 bytes short, and is closed with 1002 at the
 * next sweep (what it said is taken: lws gives no chance to refuse it sooner).
 */
#define SWEEP_S 0.25
#define CONTROL_FRAME_MIN 6
#define CONTROL_SLACK (SERVICE_BUFFER + RX_BUFFER)

/* Accounts for len payload bytes of a data frame, more_to_come of it still unread. */
static void
credit_data(struct viewer *v, size_t len, size_t more_to_come)
{
    if (v->frame_left == 0) { /* a new frame: its header too */
        size_t n = len + more_to_come;
        v->rx_known += 2 + 4 + (n < 126 ? 0 : n < 65536 ? 2 : 8);
    }
    v->rx_known += len;
    v->frame_left = more_to_come;
}

/*
 * Bytes the kernel has taken for fd and handed on, or -1; never fewer than it has (only this
 * thread reads the socket, but bytes may arrive meanwhile): the queue is looked at first, so
 * what arrives between the two calls counts as taken, not as queued. The other way round, a
 * sender writing fast made the count fall short of what was read, and sweep() closed an
 * honest connection for unmasked frames.
 */
static int64_t
bytes_read(int fd)
{
    struct tcp_info ti;
    socklen_t len = sizeof(ti);
    int queued = 0;
    memset(&ti, 0, sizeof(ti));
    if (ioctl(fd, SIOCINQ, &queued) != 0 || getsockopt(fd, IPPROTO_TCP, TCP_INFO, &ti, &len) != 0 ||
        len < offsetof(struct tcp_info, tcpi_bytes_received) + sizeof(ti.tcpi_bytes_received))
        return -1;
    return (int64_t)ti.tcpi_bytes_received - queued;
}

/* Every SWEEP_S: control frames charged, overdue heads dropped, the log's left-outs said. */
static void
sweep(lws_sorted_usec_list_t *sul)
{
    struct primd_ws *ws = lws_container_of(sul, struct primd_ws, sweep);
    double now = primd_now();
    for (struct viewer *v = ws->viewers; v != NULL; v = v->next) {
        int64_t got = v->closing ? -1 : bytes_read(lws_get_socket_fd(v->wsi));
        if (got < 0)
            continue;
        if ((uint64_t)got < v->rx_known) {
            /* Credited beyond what came: data frames without their mask (RFC 6455 5.1). */
            lws_rx_flow_control(v->wsi, 0);
            close_after(v, LWS_CLOSE_STATUS_PROTOCOL_ERR, "unmasked frame");
            continue;
        }
        if ((uint64_t)got <= v->rx_known + CONTROL_SLACK)
            continue;
        uint64_t unseen = (uint64_t)got - CONTROL_SLACK - v->rx_known;
        v->rx_known += unseen;
        refill(ws, v, now);
        v->tokens -= (double)(unseen / CONTROL_FRAME_MIN);
        if (v->tokens < 0) {
            count_error(ws, "rate_limited");
            lws_rx_flow_control(v->wsi, 0);
            close_after(v, LWS_CLOSE_STATUS_POLICY_VIOLATION, "rate_limited: control frames");
        }
    }
    heads_expire(ws, now);
    primd_log_flush(); /* what a flood left out of the log, once it has room */
    lws_sul_schedule(ws->ctx, 0, &ws->sweep, sweep, (lws_usec_t)(SWEEP_S * 1e6));
}

static int
receive(struct primd_ws *ws, struct viewer *v, const void *in, size_t len)
{
    if (v->rx_len + len > ws->cfg->max_message_bytes) {
        count_error(ws, "too_big");
        char reason[64];
        snprintf(reason, sizeof(reason), "too_big: over %zu bytes", ws->cfg->max_message_bytes);
        lws_close_reason(v->wsi, LWS_CLOSE_STATUS_MESSAGE_TOO_LARGE, (unsigned char *)reason,
                         strlen(reason));
        return -1;
    }
    credit_data(v, len, lws_remaining_packet_payload(v->wsi));
    unsigned char *grown = realloc(v->rx, v->rx_len + len + 1);
    if (grown == NULL)
        return -1;
    v->rx = grown;
    memcpy(v->rx + v->rx_len, in, len);
    v->rx_len += len;
    if (!lws_is_final_fragment(v->wsi) || lws_remaining_packet_payload(v->wsi) > 0)
        return 0;
    if (within_budget(ws, v)) {
        if (lws_frame_is_binary(v->wsi))
            send_error(ws, v, "bad_json", "expected a text message", "");
        else
            message(ws, v, v->rx, v->rx_len);
    }
    v->rx_len = 0;
    return 0;
}

/* ---- Wakes: outboxes, frames, slow viewers, lingering sessions ------------------------- */

static void
deliver_session(struct primd_session *ss, void *ctx)
{
    struct primd_ws *ws = ctx;
    struct primd_outbound *o = primd_session_take_outbox(ss);
    while (o != NULL) {
        struct primd_outbound *next = o->next;
        o->next = NULL;
        if (o->viewer != 0) {
            for (struct viewer *v = ws->viewers; v != NULL; v = v->next)
                if (v->id == o->viewer && v->session == ss) {
                    enqueue(ws, v, o);
                    o = NULL;
                    break;
                }
            free(o); /* its viewer has gone */
        } else {
            for (struct viewer *v = ws->viewers; v != NULL; v = v->next) {
                if (v->session != ss || v->id == o->except)
                    continue;
                struct primd_outbound *copy = malloc(sizeof(*copy) + PRIMD_PAD + o->len);
                if (copy != NULL) {
                    memcpy(copy, o, sizeof(*copy) + PRIMD_PAD + o->len);
                    copy->next = NULL;
                    enqueue(ws, v, copy);
                }
            }
            free(o);
        }
        o = next;
    }
}

/* Sets the release timer for monotonic time at_s. */
static void
arm_release_timer(struct primd_ws *ws, double at_s)
{
    struct itimerspec it = {{0, 0}, {(time_t)at_s, (long)((at_s - floor(at_s)) * 1e9)}};
    timerfd_settime(ws->release_timer, TFD_TIMER_ABSTIME, &it, NULL);
}

/* A wake (a worker's, or the release timer's): frames due go out, and messages. */
static void
woken(struct primd_ws *ws)
{
    arm_release_timer(ws, primd_sessions_release(ws->sessions, primd_now()));
    primd_sessions_each(ws->sessions, deliver_session, ws);
    for (struct viewer *v = ws->viewers; v != NULL; v = v->next) {
        if (v->session == NULL || v->closing)
            continue;
        struct primd_frame *f = primd_session_frame(v->session);
        if (f != NULL && (!v->sent_frame || f->seq != v->last_seq)) {
            uint64_t behind = v->sent_frame ? f->seq - v->last_seq - 1 : 0;
            if (v->dropped_in_row + behind > ws->cfg->max_dropped_frames) {
                count_error(ws, "too_slow");
                close_after(v, LWS_CLOSE_STATUS_POLICY_VIOLATION, "too_slow");
            } else {
                lws_callback_on_writable(v->wsi);
            }
        }
        primd_frame_unref(f);
    }
    primd_sessions_expire(ws->sessions, primd_now());
}

/* ---- The protocol callback ------------------------------------------------------------- */

/*
 * A refused handshake is answered with its status before the close: 404 for another path,
 * 403 for a Host or an Origin primd does not serve. Returns 0 to let the upgrade go on.
 */
static int
confirm_upgrade(struct primd_ws *ws, struct lws *wsi)
{
    char uri[64], host[256], origin[256];
    bool has_host = lws_hdr_copy(wsi, host, sizeof(host), WSI_TOKEN_HOST) > 0;
    bool has_origin = lws_hdr_copy(wsi, origin, sizeof(origin), WSI_TOKEN_ORIGIN) > 0;
    unsigned status = 0;
    const char *why = NULL;
    if (lws_hdr_copy(wsi, uri, sizeof(uri), WSI_TOKEN_GET_URI) <= 0 ||
        strcmp(uri, "/v1/stream") != 0)
        status = HTTP_STATUS_NOT_FOUND, why = "the stream is at /v1/stream";
    else if (!primd_access_host(ws->cfg, has_host ? host : NULL))
        status = HTTP_STATUS_FORBIDDEN, why = "not a Host this server answers to";
    else if (!primd_access_origin(ws->cfg, has_origin ? origin : NULL))
        status = HTTP_STATUS_FORBIDDEN, why = "pages of this Origin may not open the stream";
    if (status == 0)
        return 0;
    __atomic_add_fetch(&ws->counters.handshakes_refused, 1, __ATOMIC_RELAXED);
    if (lws_return_http_status(wsi, status, why) != 0)
        return -1;
    return 1;
}

static int
callback(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    struct primd_ws *ws = lws_context_user(lws_get_context(wsi));
    struct viewer *v = user;
    switch (reason) {
    case LWS_CALLBACK_SERVER_NEW_CLIENT_INSTANTIATED: /* one head_read() is giving lws */
        if (ws != NULL && ws->adopting != NULL) {
            lws_set_opaque_user_data(wsi, ws->adopting);
            ws->adopting = NULL;
        }
        return 0;
    case LWS_CALLBACK_WSI_DESTROY: { /* every connection's last word: accept_connections() */
        struct peer *p = lws_get_opaque_user_data(wsi);
        if (p != NULL) {
            ip_release(ws, p->ip);
            free(p);
        }
        return 0;
    }
    case LWS_CALLBACK_HTTP_CONFIRM_UPGRADE:
        return confirm_upgrade(ws, wsi);
    case LWS_CALLBACK_HTTP: /* a plain request on the stream's port */
        __atomic_add_fetch(&ws->counters.handshakes_refused, 1, __ATOMIC_RELAXED);
        if (lws_return_http_status(wsi, HTTP_STATUS_BAD_REQUEST,
                                   "this port takes WebSocket upgrades to /v1/stream only") != 0)
            return -1;
        return lws_http_transaction_completed(wsi) ? -1 : 0;
    case LWS_CALLBACK_ESTABLISHED: {
        memset(v, 0, sizeof(*v));
        const struct peer *p = lws_get_opaque_user_data(wsi);
        v->wsi = wsi;
        v->notsent_lowat = NOTSENT_LOWAT; /* as FILTER_NETWORK_CONNECTION set it */
        v->id = ++ws->next_id;
        v->rx_known = p != NULL ? p->head_len : 0;
        v->tokens = 2.0 * ws->cfg->max_messages_per_s;
        v->tokens_at = primd_now();
        snprintf(v->ip, sizeof(v->ip), "%s", p != NULL ? p->ip : "?");
        v->next = ws->viewers;
        if (ws->viewers != NULL)
            ws->viewers->prev = v;
        ws->viewers = v;
        __atomic_add_fetch(&ws->counters.connections, 1, __ATOMIC_RELAXED);
        return 0;
    }
    case LWS_CALLBACK_RECEIVE:
        return receive(ws, v, in, len);
    case LWS_CALLBACK_SERVER_WRITEABLE:
        return writeable(ws, v);
    case LWS_CALLBACK_TIMER: /* a pause_reading() is up */
        if (v != NULL && v->paused) {
            v->paused = false;
            v->resumed_at = primd_now();
            lws_rx_flow_control(wsi, 1);
        }
        return 0;
    case LWS_CALLBACK_CLOSED:
        if (v == NULL || v->wsi == NULL)
            return 0;
        if (v->prev != NULL)
            v->prev->next = v->next;
        else if (ws->viewers == v)
            ws->viewers = v->next;
        if (v->next != NULL)
            v->next->prev = v->prev;
        if (v->session != NULL) {
            primd_session_viewer_left(v->session, v->format, primd_now());
            __atomic_sub_fetch(&ws->counters.viewers, 1, __ATOMIC_RELAXED);
        }
        while (v->queue != NULL) {
            struct primd_outbound *next = v->queue->next;
            free(v->queue);
            v->queue = next;
        }
        free(v->rx);
        __atomic_sub_fetch(&ws->counters.connections, 1, __ATOMIC_RELAXED);
        return 0;
    case LWS_CALLBACK_EVENT_WAIT_CANCELLED:
        if (ws != NULL)
            woken(ws);
        return 0;
    case LWS_CALLBACK_RAW_RX_FILE: { /* the listener, or the release timer */
        if (lws_get_socket_fd(wsi) == ws->listener) {
            accept_connections(ws);
            return 0;
        }
        if (lws_get_socket_fd(wsi) == ws->heads) {
            heads_ready(ws);
            return 0;
        }
        uint64_t expirations;
        if (read(ws->release_timer, &expirations, sizeof(expirations)) < 0 && errno != EAGAIN)
            return -1;
        woken(ws);
        return 0;
    }
    default:
        return 0;
    }
}

static const struct lws_protocols protocols[] = {
    {"prim.v1", callback, sizeof(struct viewer), RX_BUFFER, 0, NULL, TX_PACKET_MAX},
    {NULL, NULL, 0, 0, 0, NULL, 0},
};

/*
 * libwebsockets' own lines, through primd's log: "primd: ws: libwebsockets: ...", without
 * lws's timestamp and level tag ("[2026/01/01 00:00:00:0000] E: "), rate-limited, since a
 * client can cause them.
 */
static struct primd_log_limit lws_lines = PRIMD_LOG_LIMIT_INIT;

static void
lws_log(int level, const char *line)
{
    (void)level;
    if (line[0] == '[') {
        const char *end = strstr(line, "] ");
        if (end != NULL)
            line = end + 2;
    }
    if (line[0] != '\0' && line[1] == ':' && line[2] == ' ')
        line += 3;
    size_t n = strcspn(line, "\n");
    primd_log_limited(&lws_lines, "ws: libwebsockets: %.*s", (int)n, line);
}

/* Ping after this long without traffic, hang up after that (set from the config). */
static lws_retry_bo_t retry;

int
primd_ws_start(const struct primd_config *cfg, struct primd_sessions *sessions,
               struct primd_ws **out, char err[256])
{
    struct primd_ws *ws = calloc(1, sizeof(*ws));
    if (ws == NULL) {
        snprintf(err, 256, "out of memory");
        return -1;
    }
    ws->cfg = cfg;
    ws->sessions = sessions;
    retry.secs_since_valid_ping = (uint16_t)floor(cfg->ping_after_s);
    retry.secs_since_valid_hangup = (uint16_t)ceil(cfg->hangup_after_s);
    lws_set_log_level(cfg->verbose ? LLL_ERR | LLL_WARN | LLL_NOTICE : LLL_ERR, lws_log);
    ws->listener = listen_on(cfg->bind_address, cfg->ws_port, err);
    if (ws->listener < 0) {
        free(ws);
        return -1;
    }
    struct lws_context_creation_info info;
    memset(&info, 0, sizeof(info));
    info.port = CONTEXT_PORT_NO_LISTEN_SERVER;
    info.protocols = protocols;
    info.user = ws;
    info.retry_and_idle_policy = &retry;
    info.timeout_secs = HANDSHAKE_TIMEOUT_S;
    info.timeout_secs_ah_idle = HANDSHAKE_TIMEOUT_S;
    info.max_http_header_data = HEAD_MAX; /* so that what head_read() lets through fits */
    info.options = LWS_SERVER_OPTION_VALIDATE_UTF8;
    info.pt_serv_buf_size = SERVICE_BUFFER;
    ws->ctx = lws_create_context(&info);
    if (ws->ctx == NULL) {
        snprintf(err, 256, "ws: cannot start libwebsockets");
        close(ws->listener);
        free(ws);
        return -1;
    }
    /* The listener, the heads being read and the release timer are served by lws's own poll
     * (lws's timers have 1 ms resolution, too coarse for the frames). */
    struct lws_vhost *vh = lws_get_vhost_by_name(ws->ctx, "default");
    ws->heads = epoll_create1(EPOLL_CLOEXEC);
    ws->release_timer = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    lws_sock_file_fd_type lfd = {.filefd = ws->listener}, hfd = {.filefd = ws->heads},
                          tfd = {.filefd = ws->release_timer};
    if (lws_adopt_descriptor_vhost(vh, LWS_ADOPT_RAW_FILE_DESC, lfd, protocols[0].name, NULL) ==
            NULL ||
        ws->heads < 0 ||
        lws_adopt_descriptor_vhost(vh, LWS_ADOPT_RAW_FILE_DESC, hfd, protocols[0].name, NULL) ==
            NULL) {
        snprintf(err, 256, "ws: cannot serve the listening socket");
        lws_context_destroy(ws->ctx);
        free(ws);
        return -1;
    }
    if (ws->release_timer < 0 || lws_adopt_descriptor_vhost(vh, LWS_ADOPT_RAW_FILE_DESC, tfd,
                                                            protocols[0].name, NULL) == NULL) {
        snprintf(err, 256, "ws: cannot make the frame release timer: %s", strerror(errno));
        lws_context_destroy(ws->ctx);
        free(ws);
        return -1;
    }
    lws_sul_schedule(ws->ctx, 0, &ws->sweep, sweep, (lws_usec_t)(SWEEP_S * 1e6));
    if (cfg->token[0] != '\0') {
        ws->backoff =
            primd_backoff_new(BACKOFF_SLOTS, cfg->token_backoff_s, cfg->token_backoff_max_s);
        if (ws->backoff == NULL) {
            snprintf(err, 256, "out of memory");
            primd_ws_free(ws);
            return -1;
        }
    }
    *out = ws;
    return 0;
}

/*
 * Asks the kernel's scheduler (EEVDF's custom slices, Linux 6.12 on) for short slices for
 * the calling thread: it does little at each wake (releases a frame, writes it) and is woken
 * thousands of times a second, so it should run as soon as it wakes rather than wait out the
 * slice of a worker busy on another session. Its share of the CPU stays its weight's. Older
 * kernels ignore the request, so its failure is not an error. More frames go out on time with
 * it (tests/bench/README.md).
 */
#define SERVICE_SLICE_NS 100000
static void
ask_short_slices(void)
{
    struct {
        uint32_t size, policy;
        uint64_t flags;
        int32_t nice;
        uint32_t priority;
        uint64_t runtime, deadline, period;
    } attr = {.size = sizeof(attr), .policy = 0 /* SCHED_OTHER */, .runtime = SERVICE_SLICE_NS};
    syscall(SYS_sched_setattr, 0, &attr, 0);
}

void
primd_ws_run(struct primd_ws *ws)
{
    ask_short_slices();
    while (!__atomic_load_n(&ws->stop, __ATOMIC_ACQUIRE))
        if (lws_service(ws->ctx, 0) < 0)
            break;
    /* Drain: every viewer is told the server is going away, then the loop runs until they
     * are closed (at most a second). */
    for (struct viewer *v = ws->viewers; v != NULL; v = v->next)
        close_after(v, LWS_CLOSE_STATUS_GOINGAWAY, "server shutting down");
    double until = primd_now() + 1.0;
    while (ws->viewers != NULL && primd_now() < until)
        lws_service(ws->ctx, 0);
}

void
primd_ws_stop(struct primd_ws *ws)
{
    __atomic_store_n(&ws->stop, true, __ATOMIC_RELEASE);
    lws_cancel_service(ws->ctx);
}

void
primd_ws_wake(void *ws)
{
    lws_cancel_service(((struct primd_ws *)ws)->ctx);
}

void
primd_ws_free(struct primd_ws *ws)
{
    if (ws == NULL)
        return;
    while (ws->reading != NULL)
        head_drop(ws, ws->reading, NULL);
    lws_context_destroy(ws->ctx);
    primd_backoff_free(ws->backoff);
    free(ws->ips);
    free(ws);
}

const struct primd_ws_counters *
primd_ws_counters(const struct primd_ws *ws)
{
    return &ws->counters;
}
