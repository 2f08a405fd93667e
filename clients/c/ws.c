/* SPDX-License-Identifier: MIT */
/*
 * ws.c - the client's side of RFC 6455 framing (ws.h). The handshake answer is
 * gathered until its blank line and checked as section 4.1 says a client must; then frames
 * are parsed in the pieces the bytes came in: a frame's head is gathered byte by byte (at most
 * 14), its payload is handed on without a copy, except a control frame's, which is gathered
 * whole (at most 125 bytes) because it is acted on only when complete.
 */
#include "ws.h"

#include <libwebsockets.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#define WS_GUID "258EAFA5-E914-47DA-95CA-C5AB0DC85B11" /* RFC 6455 1.3 */

static int
fail(struct prim_client__ws *ws, const char *why)
{
    ws->state = WS_CLIENT_FAILED;
    ws->error = why;
    return -1;
}

size_t
prim_client__ws_start(struct prim_client__ws *ws, const unsigned char key[WS_CLIENT_KEY_BYTES],
                      const char *host, int port, const char *path, const char *origin,
                      const char *protocol, char *out, size_t cap)
{
    memset(ws, 0, sizeof(*ws));
    ws->state = WS_CLIENT_HANDSHAKE;
    ws->head_need = 2;
    if (protocol != NULL && strlen(protocol) >= sizeof(ws->protocol))
        return 0;
    snprintf(ws->protocol, sizeof(ws->protocol), "%s", protocol != NULL ? protocol : "");

    char key64[32];
    if (lws_b64_encode_string((const char *)key, WS_CLIENT_KEY_BYTES, key64, sizeof(key64)) < 0)
        return 0;
    char joined[sizeof(key64) + sizeof(WS_GUID)];
    int joined_len = snprintf(joined, sizeof(joined), "%s%s", key64, WS_GUID);
    unsigned char digest[20];
    lws_SHA1((const unsigned char *)joined, (size_t)joined_len, digest);
    if (lws_b64_encode_string((const char *)digest, sizeof(digest), ws->accept,
                              sizeof(ws->accept)) < 0)
        return 0;

    int len = snprintf(out, cap,
                       "GET %s HTTP/1.1\r\n"
                       "Host: %s:%d\r\n"
                       "Upgrade: websocket\r\n"
                       "Connection: Upgrade\r\n"
                       "Sec-WebSocket-Key: %s\r\n"
                       "Sec-WebSocket-Version: 13\r\n"
                       "%s%s%s"
                       "%s%s%s"
                       "\r\n",
                       path, host, port, key64, origin != NULL ? "Origin: " : "",
                       origin != NULL ? origin : "", origin != NULL ? "\r\n" : "",
                       ws->protocol[0] ? "Sec-WebSocket-Protocol: " : "", ws->protocol,
                       ws->protocol[0] ? "\r\n" : "");
    return len > 0 && (size_t)len < cap ? (size_t)len : 0;
}

/* The value of header line `line` (of length n) if its name is `name`, trimmed; else NULL. */
static const char *
header_value(const char *line, size_t n, const char *name, size_t *value_len)
{
    size_t k = strlen(name);
    if (n <= k || line[k] != ':' || strncasecmp(line, name, k) != 0)
        return NULL;
    const char *v = line + k + 1, *end = line + n;
    while (v < end && (*v == ' ' || *v == '\t'))
        v++;
    while (end > v && (end[-1] == ' ' || end[-1] == '\t'))
        end--;
    *value_len = (size_t)(end - v);
    return v;
}

/* Whether the comma-separated list v (of length n) holds token, ignoring case. */
static bool
has_token(const char *v, size_t n, const char *token)
{
    size_t k = strlen(token);
    const char *end = v + n;
    while (v < end) {
        while (v < end && (*v == ' ' || *v == '\t' || *v == ','))
            v++;
        const char *t = v;
        while (v < end && *v != ',' && *v != ' ' && *v != '\t')
            v++;
        if ((size_t)(v - t) == k && strncasecmp(t, token, k) == 0)
            return true;
    }
    return false;
}

/* The first CRLF in [s, end), or NULL. */
static const char *
find_crlf(const char *s, const char *end)
{
    for (; s + 1 < end; s++)
        if (s[0] == '\r' && s[1] == '\n')
            return s;
    return NULL;
}

/* Checks the answer's head, answer[0 .. len), which ends with its blank line. */
static int
check_answer(struct prim_client__ws *ws, size_t len)
{
    const char *a = ws->answer, *end = a + len;
    const char *eol = find_crlf(a, end);
    /* A refusal may come as HTTP/1.0 (libwebsockets answers so before it knows the version). */
    bool v11 = eol - a >= 12 && memcmp(a, "HTTP/1.1 ", 9) == 0;
    if (!v11 && (eol - a < 12 || memcmp(a, "HTTP/1.0 ", 9) != 0))
        return fail(ws, "the handshake answer is not HTTP/1.1");
    if (memcmp(a + 9, "101", 3) != 0) {
        /* with its reason phrase: e.g. 403 for an Origin refused */
        snprintf(ws->error_text, sizeof(ws->error_text), "the server refused the handshake: %.*s",
                 (int)(eol - a > 120 ? 120 : eol - a), a);
        return fail(ws, ws->error_text);
    }
    if (!v11)
        return fail(ws, "the handshake answer is not HTTP/1.1");
    bool upgrade = false, connection = false, accept = false, protocol = false;
    for (const char *line = eol + 2, *next; (next = find_crlf(line, end)) != NULL && next != line;
         line = next + 2) {
        size_t n = (size_t)(next - line), vn;
        const char *v;
        if ((v = header_value(line, n, "Upgrade", &vn)) != NULL)
            upgrade = vn == 9 && strncasecmp(v, "websocket", 9) == 0;
        else if ((v = header_value(line, n, "Connection", &vn)) != NULL)
            connection = has_token(v, vn, "upgrade");
        else if ((v = header_value(line, n, "Sec-WebSocket-Accept", &vn)) != NULL)
            accept = vn == strlen(ws->accept) && memcmp(v, ws->accept, vn) == 0;
        else if ((v = header_value(line, n, "Sec-WebSocket-Protocol", &vn)) != NULL)
            protocol = vn == strlen(ws->protocol) && memcmp(v, ws->protocol, vn) == 0;
        else if (header_value(line, n, "Sec-WebSocket-Extensions", &vn) != NULL)
            return fail(ws, "the server named an extension, but none was asked for");
    }
    if (!upgrade)
        return fail(ws, "the handshake answer has no \"Upgrade: websocket\"");
    if (!connection)
        return fail(ws, "the handshake answer has no \"Connection: Upgrade\"");
    if (!accept)
        return fail(ws, "the handshake answer's Sec-WebSocket-Accept does not match the key");
    if (ws->protocol[0] && !protocol)
        return fail(ws, "the handshake answer does not name the subprotocol asked for");
    ws->state = WS_CLIENT_OPEN;
    return 0;
}

/* Gathers the answer's head from p; returns the bytes of p taken, or -1 on failure. */
static long
take_answer(struct prim_client__ws *ws, const unsigned char *p, size_t n)
{
    size_t room = sizeof(ws->answer) - ws->answer_len;
    size_t k = n < room ? n : room;
    size_t from = ws->answer_len < 3 ? 0 : ws->answer_len - 3; /* the blank line may straddle */
    memcpy(ws->answer + ws->answer_len, p, k);
    ws->answer_len += k;
    const char *end = ws->answer + ws->answer_len, *blank = NULL;
    for (const char *s = ws->answer + from; blank == NULL && (s = find_crlf(s, end)) != NULL;
         s += 2)
        if (s + 3 < end && s[2] == '\r' && s[3] == '\n')
            blank = s;
    if (blank == NULL) {
        if (ws->answer_len == sizeof(ws->answer))
            return fail(ws, "the handshake answer's head is longer than 4 kB");
        return (long)k;
    }
    size_t head_len = (size_t)(blank - ws->answer) + 4;
    if (check_answer(ws, head_len) < 0)
        return -1;
    return (long)(k - (ws->answer_len - head_len));
}

/* The frame's head is in: checks it and sets up its payload. */
static int
begin_frame(struct prim_client__ws *ws)
{
    const unsigned char *h = ws->head;
    if (h[0] & 0x70)
        return fail(ws, "a frame has RSV bits set, but no extension was agreed");
    if (h[1] & 0x80)
        return fail(ws, "a frame from the server is masked");
    ws->fin = (h[0] & 0x80) != 0;
    ws->opcode = h[0] & 0x0f;
    unsigned len7 = h[1] & 0x7f;
    if (len7 == 126) {
        ws->left = (uint64_t)h[2] << 8 | h[3];
    } else if (len7 == 127) {
        ws->left = 0;
        for (int i = 2; i < 10; i++)
            ws->left = ws->left << 8 | h[i];
        if (ws->left >> 63)
            return fail(ws, "a frame's 64-bit length has its top bit set");
    } else {
        ws->left = len7;
    }

    switch (ws->opcode) {
    case WS_OP_CLOSE:
    case WS_OP_PING:
    case WS_OP_PONG:
        if (!ws->fin)
            return fail(ws, "a control frame is fragmented");
        if (ws->left > WS_CLIENT_CONTROL_MAX)
            return fail(ws, "a control frame's payload is over 125 bytes");
        ws->control_len = 0;
        return 0;
    case WS_OP_TEXT:
    case WS_OP_BINARY:
        if (ws->in_message)
            return fail(ws, "a message began before the last one's final fragment");
        ws->in_message = true;
        ws->message_binary = ws->opcode == WS_OP_BINARY;
        ws->message_started = false;
        return 0;
    case WS_OP_CONTINUATION:
        if (!ws->in_message)
            return fail(ws, "a continuation frame came with no message to continue");
        return 0;
    default:
        return fail(ws, "a frame has an opcode RFC 6455 does not define");
    }
}

static void
deliver(struct prim_client__ws *ws, const unsigned char *p, size_t n, bool final,
        const struct prim_client__ws_events *events, void *user)
{
    bool first = !ws->message_started;
    ws->message_started = true;
    if (final)
        ws->in_message = false;
    if (events->data != NULL)
        events->data(user, ws->message_binary, first, final, p, n);
}

/* The frame's payload is all in. */
static int
end_frame(struct prim_client__ws *ws, const struct prim_client__ws_events *events, void *user)
{
    ws->head_len = 0;
    ws->head_need = 2;
    if (ws->opcode == WS_OP_PING) {
        if (events->ping != NULL)
            events->ping(user, ws->control, ws->control_len);
    } else if (ws->opcode == WS_OP_CLOSE) {
        if (ws->control_len == 1)
            return fail(ws, "a close frame's payload is 1 byte, too short for a code");
        int code = ws->control_len >= 2 ? ws->control[0] << 8 | ws->control[1] : 1005;
        ws->state = WS_CLIENT_CLOSED;
        if (events->close != NULL)
            events->close(user, code);
    }
    return 0;
}

int
prim_client__ws_receive(struct prim_client__ws *ws, const unsigned char *p, size_t n,
                        const struct prim_client__ws_events *events, void *user)
{
    if (ws->state == WS_CLIENT_FAILED)
        return -1;
    if (ws->state == WS_CLIENT_HANDSHAKE) {
        long taken = take_answer(ws, p, n);
        if (taken < 0)
            return -1;
        p += taken;
        n -= (size_t)taken;
        if (ws->state == WS_CLIENT_OPEN && events->open != NULL)
            events->open(user);
    }
    while (n > 0 && ws->state == WS_CLIENT_OPEN) {
        if (ws->head_len < ws->head_need) {
            while (n > 0 && ws->head_len < ws->head_need) {
                ws->head[ws->head_len++] = *p++;
                n--;
                if (ws->head_len == 2) {
                    unsigned len7 = ws->head[1] & 0x7f;
                    ws->head_need = 2 + (len7 == 126 ? 2 : len7 == 127 ? 8 : 0);
                }
            }
            if (ws->head_len < ws->head_need)
                break;
            if (begin_frame(ws) < 0)
                return -1;
            if (ws->left > 0)
                continue;
            /* an empty frame: only a final one says something */
            if (ws->opcode <= WS_OP_BINARY && ws->fin)
                deliver(ws, p, 0, true, events, user);
            if (end_frame(ws, events, user) < 0)
                return -1;
            continue;
        }
        size_t k = n < ws->left ? n : (size_t)ws->left;
        ws->left -= k;
        if (ws->opcode >= WS_OP_CLOSE) {
            memcpy(ws->control + ws->control_len, p, k);
            ws->control_len += k;
        } else {
            deliver(ws, p, k, ws->fin && ws->left == 0, events, user);
        }
        p += k;
        n -= k;
        if (ws->left == 0 && end_frame(ws, events, user) < 0)
            return -1;
    }
    return ws->state == WS_CLIENT_FAILED ? -1 : 0;
}

size_t
prim_client__ws_frame(unsigned char *out, size_t cap, enum prim_client__ws_opcode opcode,
                      const void *payload, size_t n, const unsigned char mask[4])
{
    if (opcode >= WS_OP_CLOSE && n > WS_CLIENT_CONTROL_MAX)
        return 0;
    size_t head = 2 + (n < 126 ? 0 : n <= 0xffff ? 2 : 8) + 4;
    if (cap < head || cap - head < n)
        return 0;
    out[0] = (unsigned char)(0x80 | opcode);
    if (n < 126) {
        out[1] = (unsigned char)(0x80 | n);
    } else if (n <= 0xffff) {
        out[1] = 0x80 | 126;
        out[2] = (unsigned char)(n >> 8);
        out[3] = (unsigned char)n;
    } else {
        out[1] = 0x80 | 127;
        for (int i = 0; i < 8; i++)
            out[2 + i] = (unsigned char)((uint64_t)n >> (56 - 8 * i));
    }
    memcpy(out + head - 4, mask, 4);
    const unsigned char *in = payload;
    for (size_t i = 0; i < n; i++)
        out[head + i] = in[i] ^ mask[i & 3];
    return head + n;
}
