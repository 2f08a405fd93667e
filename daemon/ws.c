/* SPDX-License-Identifier: MIT */
#define _GNU_SOURCE /* syscall(): glibc 2.36 has no sched_setattr() */
/*
 * ws.c - WebSocket connections (see ws.h and proto/README.md).
 *
 * Each connection is a viewer. Its messages are decoded here (proto.c); spawn, goal and
 * despawn go to its session's worker, whose replies come back through the session's outbox.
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
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "address.h"
#include "backoff.h"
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
#define READ_PAUSE_S 0.25 /* a connection over its message budget is not read for this long */
#define READ_DRAIN_S 0.01 /* then what waited is read, with no pause, for this long */
#define BACKOFF_SLOTS 1024 /* addresses whose wrong tokens are remembered */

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
    int release_timer; /* a timerfd in the service loop: the next frame's due time */
    struct primd_backoff *backoff; /* addresses refused after wrong tokens; NULL without one */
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
    if (v->session == NULL)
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
    size_t len = v->format == PRIMD_FORMAT_BINARY ? f->bin_len : f->json_len;
    fit_notsent_lowat(v, len);
    int n = v->format == PRIMD_FORMAT_BINARY
                ? lws_write(v->wsi, f->bin + PRIMD_PAD, f->bin_len, LWS_WRITE_BINARY)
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
    primd_session_viewer_joined(ss, v->format);
    __atomic_add_fetch(&ws->counters.viewers, 1, __ATOMIC_RELAXED);
    enqueue(ws, v,
            primd_outbound_new(v->id, primd_encode_welcome(primd_session_id(ss), secret,
                                                           primd_session_rate(ss), v->format,
                                                           primd_session_model(ss), r->req)));
}

/*
 * A connection over its budget is not read for READ_PAUSE_S. A message read alone costs the
 * service thread a wake, dearer than the message (some 40 us here), so a flooder is read a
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

/*
 * The rate limit, a bucket of 2 s of messages refilled at the allowed rate: false when the
 * message is to be dropped (said at most once a second, counted always).
 */
static bool
within_budget(struct primd_ws *ws, struct viewer *v)
{
    double now = primd_now(), rate = ws->cfg->max_messages_per_s;
    v->tokens = fmin(2.0 * rate, v->tokens + (now - v->tokens_at) * rate);
    v->tokens_at = now;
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

static bool
origin_allowed(const struct primd_config *cfg, struct lws *wsi)
{
    if (cfg->n_origins == 0)
        return true;
    char origin[256];
    if (lws_hdr_copy(wsi, origin, sizeof(origin), WSI_TOKEN_ORIGIN) <= 0)
        return false;
    for (size_t i = 0; i < cfg->n_origins; i++)
        if (strcmp(origin, cfg->origins[i]) == 0)
            return true;
    return false;
}

static int
callback(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    struct primd_ws *ws = lws_context_user(lws_get_context(wsi));
    struct viewer *v = user;
    switch (reason) {
    case LWS_CALLBACK_FILTER_NETWORK_CONNECTION: {
        int fd = (int)(intptr_t)in, lowat = NOTSENT_LOWAT;
        setsockopt(fd, IPPROTO_TCP, TCP_NOTSENT_LOWAT, &lowat, sizeof(lowat));
        return 0;
    }
    case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION: {
        char uri[64];
        if (lws_hdr_copy(wsi, uri, sizeof(uri), WSI_TOKEN_GET_URI) <= 0 ||
            strcmp(uri, "/v1/stream") != 0)
            return 1;
        return origin_allowed(ws->cfg, wsi) ? 0 : 1;
    }
    case LWS_CALLBACK_ESTABLISHED: {
        memset(v, 0, sizeof(*v));
        char ip[64] = "";
        lws_get_peer_simple(wsi, ip, sizeof(ip));
        struct ip_count *e = ip_entry(ws, ip, true);
        if (e == NULL || e->n >= ws->cfg->max_connections_per_ip) {
            unsigned char why[] = "too many connections";
            lws_close_reason(wsi, LWS_CLOSE_STATUS_POLICY_VIOLATION, why, sizeof(why) - 1);
            return -1; /* v stays zero: CLOSED has nothing to undo */
        }
        e->n++;
        v->wsi = wsi;
        v->notsent_lowat = NOTSENT_LOWAT; /* as FILTER_NETWORK_CONNECTION set it */
        v->id = ++ws->next_id;
        v->tokens = 2.0 * ws->cfg->max_messages_per_s;
        v->tokens_at = primd_now();
        memcpy(v->ip, ip, sizeof(ip));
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
        ip_release(ws, v->ip);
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
    case LWS_CALLBACK_RAW_RX_FILE: { /* the release timer: the one file adopted */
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

/*
 * Receive in 4 kB pieces (client messages are small); send each message to send() whole:
 * with tx_packet_size 0, lws cuts every send at the receive size, copies the rest into its
 * own buffer and sends it piece by piece over further poll rounds.
 */
#define RX_BUFFER 4096
#define TX_PACKET_MAX (4u << 20)

static const struct lws_protocols protocols[] = {
    {"prim.v1", callback, sizeof(struct viewer), RX_BUFFER, 0, NULL, TX_PACKET_MAX},
    {NULL, NULL, 0, 0, 0, NULL, 0},
};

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
    lws_set_log_level(cfg->verbose ? LLL_ERR | LLL_WARN | LLL_NOTICE : LLL_ERR, NULL);
    struct lws_context_creation_info info;
    memset(&info, 0, sizeof(info));
    info.port = cfg->ws_port;
    bool any = strcmp(cfg->bind_address, "0.0.0.0") == 0 || strcmp(cfg->bind_address, "::") == 0;
    info.iface = any ? NULL : cfg->bind_address;
    info.protocols = protocols;
    info.user = ws;
    info.retry_and_idle_policy = &retry;
    info.options = LWS_SERVER_OPTION_VALIDATE_UTF8 | LWS_SERVER_OPTION_DISABLE_IPV6;
    info.pt_serv_buf_size = 64 * 1024;
    ws->ctx = lws_create_context(&info);
    if (ws->ctx == NULL) {
        snprintf(err, 256, "cannot listen for WebSocket connections on %s:%d", cfg->bind_address,
                 cfg->ws_port);
        free(ws);
        return -1;
    }
    /* The release timer is served by lws's own poll: lws's timers have 1 ms resolution. */
    ws->release_timer = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
    lws_sock_file_fd_type fd = {.filefd = ws->release_timer};
    if (ws->release_timer < 0 ||
        lws_adopt_descriptor_vhost(lws_get_vhost_by_name(ws->ctx, "default"),
                                   LWS_ADOPT_RAW_FILE_DESC, fd, protocols[0].name, NULL) == NULL) {
        snprintf(err, 256, "cannot make the frame release timer: %s", strerror(errno));
        if (ws->release_timer >= 0)
            close(ws->release_timer);
        lws_context_destroy(ws->ctx);
        free(ws);
        return -1;
    }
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
 * kernels ignore the request, so its failure is not an error. 50x100, one run each way: 93 %
 * of frames released within 0.5 ms of their due time with it, 84 % without.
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
