/* SPDX-License-Identifier: MIT */
/*
 * http.c - the HTTP server (http.h): the one file that includes microhttpd.h. libmicrohttpd
 * runs a single internal thread (epoll where it has it) that accepts, parses and answers every
 * request, so the render callback is never called twice at once; nothing here blocks except
 * opening a static file. Each request is answered on the first call of the access handler:
 * no request body is ever read (GET and HEAD have none worth reading; other methods get 405).
 *
 * Paths are decoded here from the raw request target (captured by the URI log callback), not
 * taken from libmicrohttpd's already-unescaped copy, so that an encoded NUL ("%00"), a bad
 * escape or an encoded ".." cannot hide: a path must start with '/', and may hold no NUL,
 * control byte, backslash, "." or ".." segment, or empty segment. Dot files are not served.
 *
 * Log lines go to stderr, one per event, "primd: http: ...": every 401 and 5xx and every
 * libmicrohttpd error; with --verbose every request. Clients cause them, so each kind is
 * rate-limited (log.h).
 */
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include <microhttpd.h>

#include "access.h"
#include "http.h"
#include "log.h"

#define PRINTF_LIKE(fmt, args) __attribute__((format(printf, fmt, args)))

/*
 * HTTP serves health checks, metrics scrapes and one page's files. The total is well above
 * what a crowd of addresses at their max_connections_per_ip holds for the few seconds a
 * connection may take over its headers, so a health check still finds a slot.
 */
#define MAX_CONNECTIONS 2048u
/*
 * A request's head must be in within this many seconds of the connection or of the answer
 * before: libmicrohttpd's own timeout is one of idleness, which a client sending a byte now
 * and then never reaches (slowloris).
 */
#define HEADER_TIMEOUT_S 5.0

/* A connection waiting for a request's head, oldest first in struct primd_http's list. */
struct waiting {
    struct waiting *prev, *next;
    struct MHD_Connection *conn;
    double since_s; /* CLOCK_MONOTONIC */
    bool listed;
};
/* Longest decoded path accepted (414 beyond). */
#define MAX_PATH_BYTES 1024

struct primd_http {
    struct MHD_Daemon *daemon;
    const struct primd_config *cfg;
    primd_http_render render;
    void *ctx;
    char web_root[1024];
    char token[256];
    size_t token_len;
    bool verbose;
    struct waiting *oldest, *newest; /* the HTTP thread's only */
    atomic_bool capture;             /* keep libmicrohttpd's messages for the start error */
    char last_error[200]; /* written only while capture is true, on the starting thread */
};

/* Lines a client can cause, each kind rate-limited on its own. */
static struct primd_log_limit request_lines = PRIMD_LOG_LIMIT_INIT;
static struct primd_log_limit library_lines = PRIMD_LOG_LIMIT_INIT;

/* libmicrohttpd's own messages (bind failures, connection errors, out of memory). */
PRINTF_LIKE(2, 0)
static void
mhd_log(void *cls, const char *fmt, va_list ap)
{
    struct primd_http *h = cls;
    char msg[200];
    vsnprintf(msg, sizeof(msg), fmt, ap);
    size_t n = strlen(msg);
    while (n > 0 && (msg[n - 1] == '\n' || msg[n - 1] == '\r' || msg[n - 1] == '.'))
        msg[--n] = '\0';
    if (atomic_load(&h->capture))
        memcpy(h->last_error, msg, n + 1);
    primd_log_limited(&library_lines, "http: %s", msg);
}

static double
now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void
unlist(struct primd_http *h, struct waiting *w)
{
    if (!w->listed)
        return;
    if (w->prev != NULL)
        w->prev->next = w->next;
    else
        h->oldest = w->next;
    if (w->next != NULL)
        w->next->prev = w->prev;
    else
        h->newest = w->prev;
    w->prev = w->next = NULL;
    w->listed = false;
}

static void
list_newest(struct primd_http *h, struct waiting *w)
{
    unlist(h, w);
    w->since_s = now_s();
    w->prev = h->newest;
    if (h->newest != NULL)
        h->newest->next = w;
    else
        h->oldest = w;
    h->newest = w;
    w->listed = true;
}

/*
 * Connections whose head is overdue are shut down: libmicrohttpd then reads the end of the
 * stream and closes them itself (it owns the descriptor). Run as connections and requests
 * begin, which is when their slots are wanted.
 */
static void
drop_overdue(struct primd_http *h)
{
    double cutoff = now_s() - HEADER_TIMEOUT_S;
    while (h->oldest != NULL && h->oldest->since_s < cutoff) {
        struct waiting *w = h->oldest;
        const union MHD_ConnectionInfo *info =
            MHD_get_connection_info(w->conn, MHD_CONNECTION_INFO_CONNECTION_FD);
        if (info != NULL)
            shutdown(info->connect_fd, SHUT_RDWR);
        unlist(h, w);
    }
}

static void
connection_notice(void *cls, struct MHD_Connection *conn, void **socket_context,
                  enum MHD_ConnectionNotificationCode toe)
{
    struct primd_http *h = cls;
    struct waiting *w = *socket_context;
    if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
        drop_overdue(h);
        w = calloc(1, sizeof(*w));
        if (w == NULL)
            return; /* no deadline for this one; the idle timeout still holds */
        w->conn = conn;
        list_newest(h, w);
        *socket_context = w;
    } else if (w != NULL) {
        unlist(h, w);
        free(w);
        *socket_context = NULL;
    }
}

/* The connection's waiting entry, or NULL. */
static struct waiting *
waiting_of(struct MHD_Connection *conn)
{
    const union MHD_ConnectionInfo *info =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    return info != NULL ? info->socket_context : NULL;
}

/* The raw request target, before libmicrohttpd unescapes it; freed in request_done. */
static void *
uri_seen(void *cls, const char *uri, struct MHD_Connection *conn)
{
    (void)conn;
    drop_overdue(cls);
    return strdup(uri);
}

static void
request_done(void *cls, struct MHD_Connection *conn, void **req_cls,
             enum MHD_RequestTerminationCode toe)
{
    struct primd_http *h = cls;
    struct waiting *w = waiting_of(conn);
    (void)toe;
    free(*req_cls);
    *req_cls = NULL;
    if (w != NULL)
        list_newest(h, w); /* the next request's head has as long */
}

static void
client_address(struct MHD_Connection *conn, char out[64])
{
    const union MHD_ConnectionInfo *info =
        MHD_get_connection_info(conn, MHD_CONNECTION_INFO_CLIENT_ADDRESS);
    snprintf(out, 64, "?");
    if (info == NULL || info->client_addr == NULL)
        return;
    const struct sockaddr *sa = info->client_addr;
    if (sa->sa_family == AF_INET)
        inet_ntop(AF_INET, &((const struct sockaddr_in *)(const void *)sa)->sin_addr, out, 64);
    else if (sa->sa_family == AF_INET6)
        inet_ntop(AF_INET6, &((const struct sockaddr_in6 *)(const void *)sa)->sin6_addr, out, 64);
}

/* s made safe for a log line: at most 200 bytes, control and non-ASCII bytes as '?'. */
static void
printable(const char *s, char out[208])
{
    size_t j = 0;
    for (; s[j] != '\0' && j < 200; j++)
        out[j] = (unsigned char)s[j] < 0x20 || (unsigned char)s[j] >= 0x7f ? '?' : s[j];
    if (s[j] != '\0')
        out[j++] = '.', out[j++] = '.', out[j++] = '.';
    out[j] = '\0';
}

/* The one log line of a request: always for 401 and 5xx, for everything with --verbose. */
static void
log_request(const struct primd_http *h, struct MHD_Connection *conn, const char *method,
            const char *target, unsigned status, const char *why)
{
    if (!h->verbose && status != MHD_HTTP_UNAUTHORIZED && status < 500)
        return;
    char addr[64], m[208], t[208];
    client_address(conn, addr);
    printable(method, m);
    printable(target, t);
    primd_log_limited(&request_lines, "http: %u %s %s from %s%s%s", status, m, t, addr,
                      why != NULL ? ": " : "", why != NULL ? why : "");
}

/* Answers with a short plain-text body (or an empty one) and an optional extra header. */
static enum MHD_Result
reply_text(struct MHD_Connection *conn, unsigned status, const char *text, const char *header,
           const char *value)
{
    char body[256];
    snprintf(body, sizeof(body), "%s%s", text, text[0] != '\0' ? "\n" : "");
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(body), body, MHD_RESPMEM_MUST_COPY);
    if (resp == NULL)
        return MHD_NO;
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, "text/plain; charset=utf-8");
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    if (header != NULL)
        MHD_add_response_header(resp, header, value);
    enum MHD_Result ret = MHD_queue_response(conn, status, resp);
    MHD_destroy_response(resp);
    return ret;
}

static int
hex_digit(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

enum path_verdict { PATH_OK, PATH_BAD, PATH_LONG, PATH_HIDDEN };

/*
 * Decodes the path of the raw target (up to '?' or '#') into out and checks it; *raw_len is
 * the length of the raw path. PATH_BAD: not origin-form, a bad escape, NUL, control byte,
 * backslash, "." or ".." or empty segment. PATH_HIDDEN: a segment starting with '.'.
 */
static enum path_verdict
decode_path(const char *raw, char out[MAX_PATH_BYTES + 1], size_t *raw_len)
{
    size_t i = 0, j = 0;
    if (raw[0] != '/')
        return PATH_BAD;
    for (; raw[i] != '\0' && raw[i] != '?' && raw[i] != '#'; i++) {
        char ch = raw[i];
        if (ch == '%') {
            int hi = hex_digit(raw[i + 1]), lo = hi < 0 ? -1 : hex_digit(raw[i + 2]);
            if (hi < 0 || lo < 0)
                return PATH_BAD;
            ch = (char)(hi * 16 + lo);
            i += 2;
        }
        if (ch == '\0' || (unsigned char)ch < 0x20 || ch == 0x7f || ch == '\\')
            return PATH_BAD;
        if (j == MAX_PATH_BYTES)
            return PATH_LONG;
        out[j++] = ch;
    }
    out[j] = '\0';
    *raw_len = i;
    bool hidden = false;
    for (const char *seg = out + 1;;) {
        const char *end = strchr(seg, '/');
        size_t n = end != NULL ? (size_t)(end - seg) : strlen(seg);
        if (n == 0 && end != NULL)
            return PATH_BAD; /* "//": an absolute path after the root */
        if ((n == 1 && seg[0] == '.') || (n == 2 && seg[0] == '.' && seg[1] == '.'))
            return PATH_BAD;
        if (n > 0 && seg[0] == '.')
            hidden = true;
        if (end == NULL)
            break;
        seg = end + 1;
    }
    return hidden ? PATH_HIDDEN : PATH_OK;
}

static bool
is_v1(const char *path)
{
    return strcmp(path, "/v1") == 0 || strncmp(path, "/v1/", 4) == 0;
}

static bool
is_dynamic(const char *path)
{
    return strcmp(path, "/healthz") == 0 || strcmp(path, "/metrics") == 0 || is_v1(path);
}

/* Whether the request carries "Authorization: Bearer <token>"; compared in constant time. */
static bool
authorized(const struct primd_http *h, struct MHD_Connection *conn)
{
    const char *v =
        MHD_lookup_connection_value(conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_AUTHORIZATION);
    if (v == NULL)
        return false;
    while (*v == ' ' || *v == '\t')
        v++;
    if (strncasecmp(v, "Bearer", 6) != 0 || (v[6] != ' ' && v[6] != '\t'))
        return false;
    v += 6;
    while (*v == ' ' || *v == '\t')
        v++;
    size_t n = strlen(v);
    while (n > 0 && (v[n - 1] == ' ' || v[n - 1] == '\t'))
        n--;
    unsigned char diff = n != h->token_len;
    for (size_t i = 0; i < h->token_len; i++)
        diff |= (unsigned char)(h->token[i] ^ (i < n ? v[i] : 0));
    return diff == 0;
}

static enum MHD_Result
serve_dynamic(struct primd_http *h, struct MHD_Connection *conn, const char *method,
              const char *path)
{
    if (h->token_len > 0 && is_v1(path) && !authorized(h, conn)) {
        log_request(h, conn, method, path, MHD_HTTP_UNAUTHORIZED, "missing or wrong bearer token");
        return reply_text(conn, MHD_HTTP_UNAUTHORIZED, "unauthorized",
                          MHD_HTTP_HEADER_WWW_AUTHENTICATE, "Bearer realm=\"primd\"");
    }
    const char *type = "application/json";
    unsigned status = MHD_HTTP_OK;
    char *body = h->render(h->ctx, path, &type, &status);
    if (body == NULL) {
        log_request(h, conn, method, path, MHD_HTTP_NOT_FOUND, NULL);
        return reply_text(conn, MHD_HTTP_NOT_FOUND, "not found", NULL, NULL);
    }
    if (status < 200 || status > 599 || type == NULL) {
        free(body);
        log_request(h, conn, method, path, MHD_HTTP_INTERNAL_SERVER_ERROR,
                    "the renderer gave a bad status or content type");
        return reply_text(conn, MHD_HTTP_INTERNAL_SERVER_ERROR, "internal error", NULL, NULL);
    }
    struct MHD_Response *resp =
        MHD_create_response_from_buffer(strlen(body), body, MHD_RESPMEM_MUST_FREE);
    if (resp == NULL) {
        free(body);
        log_request(h, conn, method, path, MHD_HTTP_INTERNAL_SERVER_ERROR, "out of memory");
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, type);
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-store");
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    log_request(h, conn, method, path, status, NULL);
    enum MHD_Result ret = MHD_queue_response(conn, status, resp);
    MHD_destroy_response(resp);
    return ret;
}

static const char *
content_type(const char *path)
{
    static const struct {
        const char *ext, *type;
    } types[] = {
        {"html", "text/html; charset=utf-8"},
        {"js", "text/javascript; charset=utf-8"},
        {"mjs", "text/javascript; charset=utf-8"},
        {"css", "text/css; charset=utf-8"},
        {"json", "application/json"},
        {"map", "application/json"},
        {"svg", "image/svg+xml"},
        {"png", "image/png"},
        {"wasm", "application/wasm"},
    };
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    if (dot != NULL && (slash == NULL || dot > slash))
        for (size_t i = 0; i < sizeof(types) / sizeof(types[0]); i++)
            if (strcasecmp(dot + 1, types[i].ext) == 0)
                return types[i].type;
    return "application/octet-stream";
}

static enum MHD_Result
serve_file(struct primd_http *h, struct MHD_Connection *conn, const char *method, const char *path,
           const char *raw, size_t raw_len)
{
    char file[sizeof(h->web_root) + MAX_PATH_BYTES + 16];
    size_t n = strlen(path);
    snprintf(file, sizeof(file), "%s%s%s", h->web_root, path,
             path[n - 1] == '/' ? "index.html" : "");
    /* O_NONBLOCK: a FIFO in the web root must not hang the HTTP thread in open(). */
    int fd = open(file, O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
        int e = errno;
        if (e == ENOENT || e == ENOTDIR || e == ENAMETOOLONG || e == ELOOP) {
            log_request(h, conn, method, path, MHD_HTTP_NOT_FOUND, NULL);
            return reply_text(conn, MHD_HTTP_NOT_FOUND, "not found", NULL, NULL);
        }
        if (e == EACCES) {
            log_request(h, conn, method, path, MHD_HTTP_FORBIDDEN, strerror(e));
            return reply_text(conn, MHD_HTTP_FORBIDDEN, "forbidden", NULL, NULL);
        }
        log_request(h, conn, method, path, MHD_HTTP_INTERNAL_SERVER_ERROR, strerror(e));
        return reply_text(conn, MHD_HTTP_INTERNAL_SERVER_ERROR, "internal error", NULL, NULL);
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        bool dir = S_ISDIR(st.st_mode);
        close(fd);
        if (dir) {
            /* A folder without its slash: send the browser to it, so relative links work. */
            char location[MAX_PATH_BYTES * 3 + 2];
            snprintf(location, sizeof(location), "%.*s/", (int)raw_len, raw);
            log_request(h, conn, method, path, MHD_HTTP_MOVED_PERMANENTLY, NULL);
            return reply_text(conn, MHD_HTTP_MOVED_PERMANENTLY, "", MHD_HTTP_HEADER_LOCATION,
                              location);
        }
        log_request(h, conn, method, path, MHD_HTTP_NOT_FOUND, "not a regular file");
        return reply_text(conn, MHD_HTTP_NOT_FOUND, "not found", NULL, NULL);
    }
    struct MHD_Response *resp = MHD_create_response_from_fd((uint64_t)st.st_size, fd);
    if (resp == NULL) {
        close(fd);
        log_request(h, conn, method, path, MHD_HTTP_INTERNAL_SERVER_ERROR, "out of memory");
        return MHD_NO;
    }
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, content_type(file));
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    /* The preview client is rebuilt in place during development: revalidate each time. */
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, "no-cache");
    log_request(h, conn, method, path, MHD_HTTP_OK, NULL);
    enum MHD_Result ret = MHD_queue_response(conn, MHD_HTTP_OK, resp);
    MHD_destroy_response(resp);
    return ret;
}

static enum MHD_Result
handle(void *cls, struct MHD_Connection *conn, const char *url, const char *method,
       const char *version, const char *upload_data, size_t *upload_data_size, void **req_cls)
{
    struct primd_http *h = cls;
    (void)version;
    (void)upload_data;
    (void)upload_data_size;
    const char *raw = *req_cls != NULL ? (const char *)*req_cls : url;
    struct waiting *w = waiting_of(conn);
    if (w != NULL)
        unlist(h, w); /* its head is in */

    const char *host = MHD_lookup_connection_value(conn, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (!primd_access_host(h->cfg, host)) {
        log_request(h, conn, method, raw, MHD_HTTP_FORBIDDEN, "not a Host this server answers to");
        return reply_text(conn, MHD_HTTP_FORBIDDEN,
                          "unknown Host: primd answers to localhost, IP addresses and the hosts "
                          "of its --origin list",
                          NULL, NULL);
    }
    if (strcmp(method, MHD_HTTP_METHOD_GET) != 0 && strcmp(method, MHD_HTTP_METHOD_HEAD) != 0) {
        log_request(h, conn, method, raw, MHD_HTTP_METHOD_NOT_ALLOWED, NULL);
        return reply_text(conn, MHD_HTTP_METHOD_NOT_ALLOWED, "method not allowed",
                          MHD_HTTP_HEADER_ALLOW, "GET, HEAD");
    }
    char path[MAX_PATH_BYTES + 1];
    size_t raw_len = 0;
    switch (decode_path(raw, path, &raw_len)) {
    case PATH_OK:
        break;
    case PATH_BAD:
        log_request(h, conn, method, raw, MHD_HTTP_BAD_REQUEST, "bad path");
        return reply_text(conn, MHD_HTTP_BAD_REQUEST, "bad path", NULL, NULL);
    case PATH_LONG:
        log_request(h, conn, method, raw, MHD_HTTP_URI_TOO_LONG, NULL);
        return reply_text(conn, MHD_HTTP_URI_TOO_LONG, "path too long", NULL, NULL);
    case PATH_HIDDEN:
        log_request(h, conn, method, raw, MHD_HTTP_NOT_FOUND, "hidden file");
        return reply_text(conn, MHD_HTTP_NOT_FOUND, "not found", NULL, NULL);
    }
    if (is_dynamic(path))
        return serve_dynamic(h, conn, method, path);
    return serve_file(h, conn, method, path, raw, raw_len);
}

int
primd_http_start(const struct primd_config *cfg, primd_http_render render, void *ctx,
                 struct primd_http **out, char err[256])
{
    if (cfg->http_port == 0) {
        *out = NULL;
        return 0;
    }
    struct primd_http *h = calloc(1, sizeof(*h));
    if (h == NULL) {
        snprintf(err, 256, "http: out of memory");
        return -1;
    }
    h->cfg = cfg;
    h->render = render;
    h->ctx = ctx;
    snprintf(h->web_root, sizeof(h->web_root), "%s", cfg->web_root);
    snprintf(h->token, sizeof(h->token), "%s", cfg->token);
    h->token_len = strlen(h->token);
    h->verbose = cfg->verbose;
    atomic_init(&h->capture, true);

    struct sockaddr_in sin;
    struct sockaddr_in6 sin6;
    struct sockaddr *sa;
    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_ERROR_LOG | MHD_USE_AUTO;
    char shown[80];
    memset(&sin, 0, sizeof(sin));
    memset(&sin6, 0, sizeof(sin6));
    if (inet_pton(AF_INET, cfg->bind_address, &sin.sin_addr) == 1) {
        sin.sin_family = AF_INET;
        sin.sin_port = htons((uint16_t)cfg->http_port);
        sa = (struct sockaddr *)(void *)&sin;
        snprintf(shown, sizeof(shown), "%s:%d", cfg->bind_address, cfg->http_port);
    } else if (inet_pton(AF_INET6, cfg->bind_address, &sin6.sin6_addr) == 1) {
        sin6.sin6_family = AF_INET6;
        sin6.sin6_port = htons((uint16_t)cfg->http_port);
        sa = (struct sockaddr *)(void *)&sin6;
        /* "::" takes IPv4 too, on the one socket; a specific IPv6 address only itself. */
        flags |= IN6_IS_ADDR_UNSPECIFIED(&sin6.sin6_addr) ? MHD_USE_DUAL_STACK : MHD_USE_IPv6;
        snprintf(shown, sizeof(shown), "[%s]:%d", cfg->bind_address, cfg->http_port);
    } else {
        snprintf(err, 256, "http: bad bind address \"%.63s\"", cfg->bind_address);
        free(h);
        return -1;
    }

    char index[sizeof(h->web_root) + 16];
    struct stat st;
    snprintf(index, sizeof(index), "%s/index.html", h->web_root);
    if (stat(index, &st) != 0 || !S_ISREG(st.st_mode))
        primd_log("http: no index.html in %s (--web-root); / answers 404", h->web_root);

    unsigned timeout_s = cfg->hangup_after_s >= 1 ? (unsigned)ceil(cfg->hangup_after_s) : 1u;
    unsigned per_ip = (unsigned)cfg->max_connections_per_ip;
    errno = 0;
    /* The logger comes first, or libmicrohttpd reports option errors with its own. */
    h->daemon = MHD_start_daemon(
        flags, (uint16_t)cfg->http_port, NULL, NULL, handle, h, MHD_OPTION_EXTERNAL_LOGGER, mhd_log,
        h, MHD_OPTION_SOCK_ADDR, sa, MHD_OPTION_URI_LOG_CALLBACK, uri_seen, h,
        MHD_OPTION_NOTIFY_COMPLETED, request_done, h, MHD_OPTION_NOTIFY_CONNECTION,
        connection_notice, h, MHD_OPTION_CONNECTION_TIMEOUT, timeout_s, MHD_OPTION_CONNECTION_LIMIT,
        MAX_CONNECTIONS, MHD_OPTION_PER_IP_CONNECTION_LIMIT, per_ip, MHD_OPTION_END);
    if (h->daemon == NULL) {
        const char *why = h->last_error;
        if (why[0] == '\0')
            why = errno != 0 ? strerror(errno) : "failed";
        snprintf(err, 256, "http: cannot listen on %.64s: %.160s", shown, why);
        free(h);
        return -1;
    }
    atomic_store(&h->capture, false);
    *out = h;
    return 0;
}

void
primd_http_stop(struct primd_http *h)
{
    if (h == NULL)
        return;
    MHD_stop_daemon(h->daemon);
    free(h);
}
