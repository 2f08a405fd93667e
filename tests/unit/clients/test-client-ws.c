/* SPDX-License-Identifier: MIT */
/*
 * test-client-ws.c - clients/c/ws.c, libprim-client's WebSocket framing: the
 * handshake against RFC 6455's own example, answers split at every byte, fragmented messages
 * with control frames between, every length encoding, and each thing a server may not send.
 */
#include "harness.h"
#include "ws.h"

#define RFC_NONCE "the sample nonce" /* RFC 6455 1.3: its key is dGhlIHNhbXBsZSBub25jZQ== */
#define RFC_ACCEPT "s3pPLMBiTxaQ9kYGzzhZRbK+xOo="
#define MAX_MESSAGES 8

/* What the events said. */
struct record {
    int opens, pings, closes, close_code;
    size_t n_messages;
    bool binary[MAX_MESSAGES];
    unsigned char *message[MAX_MESSAGES]; /* reassembled */
    size_t length[MAX_MESSAGES];
    bool open_message; /* a first piece came, its final not yet */
    unsigned char ping[WS_CLIENT_CONTROL_MAX];
    size_t ping_len;
};

static void
on_open(void *user)
{
    struct record *r = user;
    r->opens++;
}

static void
on_data(void *user, bool binary, bool first, bool final, const unsigned char *p, size_t n)
{
    struct record *r = user;
    ASSERT_EQ(first, !r->open_message);
    if (first) {
        ASSERT(r->n_messages < MAX_MESSAGES);
        r->binary[r->n_messages] = binary;
        r->message[r->n_messages] = NULL;
        r->length[r->n_messages] = 0;
        r->n_messages++;
    }
    size_t m = r->n_messages - 1;
    ASSERT_EQ(binary, r->binary[m]);
    r->message[m] = realloc(r->message[m], r->length[m] + n + 1);
    ASSERT(r->message[m] != NULL);
    if (n > 0)
        memcpy(r->message[m] + r->length[m], p, n);
    r->length[m] += n;
    r->open_message = !final;
}

static void
on_ping(void *user, const unsigned char *p, size_t n)
{
    struct record *r = user;
    r->pings++;
    memcpy(r->ping, p, n);
    r->ping_len = n;
}

static void
on_close(void *user, int code)
{
    struct record *r = user;
    r->closes++;
    r->close_code = code;
}

static const struct prim_client__ws_events events = {on_open, on_data, on_ping, on_close};

static void
record_free(struct record *r)
{
    for (size_t i = 0; i < r->n_messages; i++)
        free(r->message[i]);
    memset(r, 0, sizeof(*r));
}

/* A server frame: unmasked, fin and opcode as given, into out; returns its length. */
static size_t
server_frame(unsigned char *out, bool fin, unsigned opcode, const void *payload, size_t n)
{
    size_t h = 0;
    out[h++] = (unsigned char)((fin ? 0x80 : 0) | opcode);
    if (n < 126) {
        out[h++] = (unsigned char)n;
    } else if (n <= 0xffff) {
        out[h++] = 126;
        out[h++] = (unsigned char)(n >> 8);
        out[h++] = (unsigned char)n;
    } else {
        out[h++] = 127;
        for (int i = 0; i < 8; i++)
            out[h++] = (unsigned char)((uint64_t)n >> (56 - 8 * i));
    }
    memcpy(out + h, payload, n);
    return h + n;
}

static const char *
good_answer(const struct prim_client__ws *ws)
{
    static char answer[512];
    snprintf(answer, sizeof(answer),
             "HTTP/1.1 101 Switching Protocols\r\n"
             "upgrade: WebSocket\r\n"
             "Connection: keep-alive, Upgrade\r\n"
             "Sec-WebSocket-Accept: %s\r\n"
             "Sec-WebSocket-Protocol: prim.v1\r\n"
             "\r\n",
             ws->accept);
    return answer;
}

static void
start(struct prim_client__ws *ws)
{
    char request[1024];
    size_t n =
        prim_client__ws_start(ws, (const unsigned char *)RFC_NONCE, "127.0.0.1", 8081, "/v1/stream",
                              "http://127.0.0.1", "prim.v1", request, sizeof(request));
    ASSERT(n > 0);
    ASSERT_EQ(n, strlen(request));
}

static void
test_request_and_accept(void)
{
    struct prim_client__ws ws;
    char request[1024];
    size_t n = prim_client__ws_start(&ws, (const unsigned char *)RFC_NONCE, "127.0.0.1", 8081,
                                     "/v1/stream", "http://127.0.0.1", "prim.v1", request,
                                     sizeof(request));
    ASSERT(n > 0);
    ASSERT_STR_EQ(ws.accept, RFC_ACCEPT);
    ASSERT_STR_EQ(request, "GET /v1/stream HTTP/1.1\r\n"
                           "Host: 127.0.0.1:8081\r\n"
                           "Upgrade: websocket\r\n"
                           "Connection: Upgrade\r\n"
                           "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                           "Sec-WebSocket-Version: 13\r\n"
                           "Origin: http://127.0.0.1\r\n"
                           "Sec-WebSocket-Protocol: prim.v1\r\n"
                           "\r\n");
    ASSERT_EQ(ws.state, WS_CLIENT_HANDSHAKE);
    /* too small a buffer is refused, not truncated */
    ASSERT_EQ(prim_client__ws_start(&ws, (const unsigned char *)RFC_NONCE, "127.0.0.1", 8081,
                                    "/v1/stream", NULL, NULL, request, 64),
              0);
}

/* The answer, a text message in one frame, a binary one with a 16-bit length in two
 * fragments with a ping between, an empty text message, and the close. */
static size_t
build_stream(const struct prim_client__ws *ws, unsigned char *out, unsigned char *binary, size_t nb)
{
    size_t n = strlen(good_answer(ws));
    memcpy(out, good_answer(ws), n);
    for (size_t i = 0; i < nb; i++)
        binary[i] = (unsigned char)(i * 7 + 3);
    n += server_frame(out + n, true, WS_OP_TEXT, "{\"type\":\"welcome\"}", 18);
    n += server_frame(out + n, false, WS_OP_BINARY, binary, 200);
    n += server_frame(out + n, true, WS_OP_PING, "pi", 2);
    n += server_frame(out + n, true, WS_OP_CONTINUATION, binary + 200, nb - 200);
    n += server_frame(out + n, true, WS_OP_TEXT, "", 0);
    n += server_frame(out + n, true, WS_OP_CLOSE, "\x03\xe8", 2);
    return n;
}

static void
check_stream(const struct prim_client__ws *ws, const struct record *r, const unsigned char *binary,
             size_t nb)
{
    ASSERT_EQ(ws->state, WS_CLIENT_CLOSED);
    ASSERT_EQ(r->opens, 1);
    ASSERT_EQ(r->n_messages, 3);
    ASSERT(!r->binary[0] && r->binary[1] && !r->binary[2]);
    ASSERT_EQ(r->length[0], 18);
    ASSERT(memcmp(r->message[0], "{\"type\":\"welcome\"}", 18) == 0);
    ASSERT_EQ(r->length[1], nb);
    ASSERT(memcmp(r->message[1], binary, nb) == 0);
    ASSERT_EQ(r->length[2], 0);
    ASSERT(!r->open_message);
    ASSERT_EQ(r->pings, 1);
    ASSERT_EQ(r->ping_len, 2);
    ASSERT(memcmp(r->ping, "pi", 2) == 0);
    ASSERT_EQ(r->closes, 1);
    ASSERT_EQ(r->close_code, 1000);
}

/* The same stream cut in two at every byte, and fed a byte at a time. */
static void
test_stream_at_every_split(void)
{
    static unsigned char stream[4096], binary[1000];
    struct prim_client__ws ws;
    start(&ws);
    size_t n = build_stream(&ws, stream, binary, sizeof(binary));
    for (size_t cut = 0; cut <= n; cut++) {
        struct record r = {0};
        start(&ws);
        ASSERT_EQ(prim_client__ws_receive(&ws, stream, cut, &events, &r), 0);
        ASSERT_EQ(prim_client__ws_receive(&ws, stream + cut, n - cut, &events, &r), 0);
        check_stream(&ws, &r, binary, sizeof(binary));
        record_free(&r);
    }
    struct record r = {0};
    start(&ws);
    for (size_t i = 0; i < n; i++)
        ASSERT_EQ(prim_client__ws_receive(&ws, stream + i, 1, &events, &r), 0);
    check_stream(&ws, &r, binary, sizeof(binary));
    record_free(&r);
}

/* A 64-bit length, and what comes after the close is not read. */
static void
test_long_frame(void)
{
    size_t nb = 70000;
    unsigned char *binary = malloc(nb), *stream = malloc(nb + 1024);
    ASSERT(binary != NULL && stream != NULL);
    for (size_t i = 0; i < nb; i++)
        binary[i] = (unsigned char)(i ^ (i >> 8));
    struct prim_client__ws ws;
    start(&ws);
    size_t n = strlen(good_answer(&ws));
    memcpy(stream, good_answer(&ws), n);
    n += server_frame(stream + n, true, WS_OP_BINARY, binary, nb);
    n += server_frame(stream + n, true, WS_OP_CLOSE, "", 0);
    n += server_frame(stream + n, true, WS_OP_TEXT, "late", 4);
    struct record r = {0};
    ASSERT_EQ(prim_client__ws_receive(&ws, stream, n, &events, &r), 0);
    ASSERT_EQ(r.n_messages, 1);
    ASSERT_EQ(r.length[0], nb);
    ASSERT(memcmp(r.message[0], binary, nb) == 0);
    ASSERT_EQ(r.close_code, 1005);
    ASSERT_EQ(ws.state, WS_CLIENT_CLOSED);
    record_free(&r);
    free(binary);
    free(stream);
}

/* Feeds answer, with the expected accept put in for {accept}, then frame if any, and expects
 * the connection to fail saying `why`. */
static void
expect_failure(const char *answer, const unsigned char *frame, size_t frame_len, const char *why)
{
    struct prim_client__ws ws;
    start(&ws);
    char text[1024];
    const char *at = strstr(answer, "{accept}");
    ASSERT(at != NULL);
    snprintf(text, sizeof(text), "%.*s%s%s", (int)(at - answer), answer, ws.accept, at + 8);
    struct record r = {0};
    int rc = prim_client__ws_receive(&ws, (const unsigned char *)text, strlen(text), &events, &r);
    if (frame != NULL) {
        ASSERT_EQ(rc, 0);
        rc = prim_client__ws_receive(&ws, frame, frame_len, &events, &r);
    }
    ASSERT_EQ(rc, -1);
    ASSERT_EQ(ws.state, WS_CLIENT_FAILED);
    if (strstr(ws.error, why) == NULL)
        FAIL("error \"%s\" does not say \"%s\"", ws.error, why);
    /* nothing more is taken */
    ASSERT_EQ(prim_client__ws_receive(&ws, (const unsigned char *)"\x81\x01x", 3, &events, &r), -1);
    record_free(&r);
}

static void
test_refused_answers(void)
{
    expect_failure("HTTP/1.1 403 Forbidden\r\nX: {accept}\r\n\r\n", NULL, 0, "403 Forbidden");
    expect_failure("HTTP/1.0 101 Switching\r\nX: {accept}\r\n\r\n", NULL, 0, "not HTTP/1.1");
    expect_failure("HTTP/1.1 101 OK\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: {accept}\r\n"
                   "Sec-WebSocket-Protocol: prim.v1\r\n\r\n",
                   NULL, 0, "Upgrade: websocket");
    expect_failure("HTTP/1.1 101 OK\r\nUpgrade: websocket\r\nSec-WebSocket-Accept: {accept}\r\n"
                   "Sec-WebSocket-Protocol: prim.v1\r\n\r\n",
                   NULL, 0, "Connection: Upgrade");
    expect_failure("HTTP/1.1 101 OK\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Accept: x{accept}\r\nSec-WebSocket-Protocol: prim.v1\r\n\r\n",
                   NULL, 0, "does not match");
    expect_failure("HTTP/1.1 101 OK\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Accept: {accept}\r\nSec-WebSocket-Protocol: prim.v2\r\n\r\n",
                   NULL, 0, "subprotocol");
    expect_failure("HTTP/1.1 101 OK\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Accept: {accept}\r\nSec-WebSocket-Protocol: prim.v1\r\n"
                   "Sec-WebSocket-Extensions: permessage-deflate\r\n\r\n",
                   NULL, 0, "extension");

    /* a head that never ends */
    struct prim_client__ws ws;
    start(&ws);
    char line[100];
    memset(line, 'a', sizeof(line) - 2);
    memcpy(line + sizeof(line) - 2, "\r\n", 2);
    int rc = 0;
    for (int i = 0; i < 50 && rc == 0; i++)
        rc = prim_client__ws_receive(&ws, (const unsigned char *)line, sizeof(line), &events, NULL);
    ASSERT_EQ(rc, -1);
    ASSERT(strstr(ws.error, "4 kB") != NULL);
}

static void
test_bad_frames(void)
{
    const char *ok = "HTTP/1.1 101 OK\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                     "Sec-WebSocket-Accept: {accept}\r\nSec-WebSocket-Protocol: prim.v1\r\n\r\n";
    unsigned char f[300], ping[126];
    /* a text frame masked as a client sends it: a server's may not be */
    const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
    expect_failure(ok, f, prim_client__ws_frame(f, sizeof(f), WS_OP_TEXT, "y", 1, mask), "masked");
    /* one-byte text frames with RSV1 set, then with the reserved opcodes 0x3 and 0xb */
    expect_failure(ok, (const unsigned char *)"\xc1\x01x", 3, "RSV");
    expect_failure(ok, (const unsigned char *)"\x83\x01x", 3, "opcode");
    expect_failure(ok, (const unsigned char *)"\x8b\x00", 2, "opcode");
    /* a ping without FIN; a final continuation with nothing to continue; a text message
     * begun while another still waits for its final fragment; a close with a 1-byte code */
    expect_failure(ok, (const unsigned char *)"\x09\x00", 2, "fragmented");
    expect_failure(ok, (const unsigned char *)"\x80\x01x", 3, "no message to continue");
    expect_failure(ok, (const unsigned char *)"\x01\x01x\x81\x01y", 6, "final fragment");
    expect_failure(ok, (const unsigned char *)"\x88\x01x", 3, "1 byte");
    memset(ping, 'p', sizeof(ping));
    expect_failure(ok, f, server_frame(f, true, WS_OP_PING, ping, sizeof(ping)), "125 bytes");
    /* a binary frame whose 64-bit length has its top bit set */
    expect_failure(ok, (const unsigned char *)"\x82\x7f\x80\0\0\0\0\0\0\0", 10, "top bit");
}

/* Client frames: every length encoding, masked, read back. */
static void
test_client_frames(void)
{
    static unsigned char payload[70000], out[70100];
    for (size_t i = 0; i < sizeof(payload); i++)
        payload[i] = (unsigned char)(i * 13);
    const unsigned char mask[4] = {0x37, 0xfa, 0x21, 0x3d};
    const size_t lengths[] = {0, 1, 125, 126, 65535, 65536, 70000};
    for (size_t t = 0; t < sizeof(lengths) / sizeof(lengths[0]); t++) {
        size_t n = lengths[t];
        size_t len = prim_client__ws_frame(out, sizeof(out), WS_OP_TEXT, payload, n, mask);
        ASSERT(len > 0);
        ASSERT_EQ(out[0], 0x81);
        ASSERT(out[1] & 0x80);
        size_t h = 2, got = out[1] & 0x7f;
        if (got == 126) {
            got = (size_t)out[2] << 8 | out[3];
            h = 4;
        } else if (got == 127) {
            got = 0;
            for (int i = 0; i < 8; i++)
                got = got << 8 | out[2 + i];
            h = 10;
        }
        ASSERT_EQ(got, n);
        ASSERT_EQ(len, h + 4 + n);
        ASSERT(memcmp(out + h, mask, 4) == 0);
        for (size_t i = 0; i < n; i++)
            ASSERT_EQ(out[h + 4 + i] ^ mask[i & 3], payload[i]);
    }
    ASSERT_EQ(prim_client__ws_frame(out, 10, WS_OP_TEXT, payload, 5, mask), 0);
    ASSERT_EQ(prim_client__ws_frame(out, sizeof(out), WS_OP_PONG, payload, 126, mask), 0);
    ASSERT_EQ(prim_client__ws_frame(out, sizeof(out), WS_OP_CLOSE, "\x03\xe8", 2, mask), 8);
}

int
main(void)
{
    RUN(test_request_and_accept);
    RUN(test_stream_at_every_split);
    RUN(test_long_frame);
    RUN(test_refused_answers);
    RUN(test_bad_frames);
    RUN(test_client_frames);
    return 0;
}
