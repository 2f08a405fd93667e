/* SPDX-License-Identifier: MIT */
/*
 * config.c - primd's options: one table names each option once (flag, alias, file key, type,
 * range, help), and the flag parser, the file parser, the usage text and the JSON dump all
 * walk it, so the four cannot disagree. Layers: defaults, then the --config file, then the
 * flags. Every value is checked where it is read, with a one-line error naming the flag or
 * the file and line; the cross-field rules (hangup after ping, two different ports) are
 * checked once at the end, on the merged result. Work happens on a scratch copy, so the
 * caller's struct is written only on success. Main thread, before any other thread starts.
 *
 * The file is JSON (jansson, which reports the line of a syntax error). jansson keeps no
 * positions for values, so for a bad value the key's line is found by scanning the text for
 * the key at the top level of the object.
 */
#include <arpa/inet.h>
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "config.h"

#ifndef PRIMD_DATA_DIR
#define PRIMD_DATA_DIR "/usr/share/prim"
#endif
#ifndef PRIMD_SOURCE_MODEL
#define PRIMD_SOURCE_MODEL "models/default.json"
#endif
#ifndef PRIMD_SOURCE_WEB
#define PRIMD_SOURCE_WEB "web/dist"
#endif

#define PRINTF_LIKE(fmt, args) __attribute__((format(printf, fmt, args)))

/* A config file is a few hundred bytes; anything this large is a mistake. */
#define MAX_FILE_BYTES (1024 * 1024)

enum opt_type {
    OPT_CONFIG, /* --config: read in the first pass, no file key */
    OPT_HELP,   /* --help, -h: no file key */
    OPT_INT,
    OPT_SIZE,
    OPT_DOUBLE,
    OPT_BOOL, /* a flag without value sets it; --flag=true|false */
    OPT_STRING,
    OPT_ORIGIN, /* repeatable flag, an array in the file */
};

enum str_check {
    CHECK_NONE,
    CHECK_PATH,   /* non-empty */
    CHECK_BIND,   /* numeric IPv4 or IPv6 */
    CHECK_NODE,   /* 1.. of [A-Za-z0-9_.-] */
    CHECK_TOKEN,  /* visible ASCII, may be empty */
    CHECK_ORIGIN, /* scheme://host[:port] */
};

struct opt {
    const char *flag;  /* without the leading "--" */
    const char *alias; /* the file key spelled as a flag, when it differs; or NULL */
    const char *key;   /* file key; NULL for --config and --help */
    enum opt_type type;
    size_t off, size; /* the field in struct primd_config */
    double lo, hi;    /* inclusive range of numbers; hi < 0: the number of online cores */
    enum str_check check;
    const char *metavar, *help;
};

#define FIELD(f) offsetof(struct primd_config, f), sizeof(((struct primd_config *)0)->f)

static const struct opt opts[] = {
    {"config", NULL, NULL, OPT_CONFIG, FIELD(config_path), 0, 0, CHECK_PATH, "FILE",
     "JSON object of options, applied before the other flags"},
    {"http-port", NULL, "http_port", OPT_INT, FIELD(http_port), 0, 65535, CHECK_NONE, "PORT",
     "HTTP port (health, metrics, model, preview client); 0 = no HTTP"},
    {"ws-port", NULL, "ws_port", OPT_INT, FIELD(ws_port), 1, 65535, CHECK_NONE, "PORT",
     "WebSocket port"},
    {"bind", "bind-address", "bind_address", OPT_STRING, FIELD(bind_address), 0, 0, CHECK_BIND,
     "ADDR", "numeric address both ports listen on; 0.0.0.0 or :: = every interface"},
    {"model", "model-path", "model_path", OPT_STRING, FIELD(model_path), 0, 0, CHECK_PATH, "PATH",
     "model file (prim train)"},
    {"web-root", NULL, "web_root", OPT_STRING, FIELD(web_root), 0, 0, CHECK_PATH, "DIR",
     "folder of the preview client served at /"},
    {"rate", "rate-hz", "rate_hz", OPT_INT, FIELD(rate_hz), PRIMD_RATE_MIN, PRIMD_RATE_MAX,
     CHECK_NONE, "HZ", "frames per second of a session unless its hello asks otherwise"},
    {"workers", NULL, "workers", OPT_INT, FIELD(workers), 1, -1, CHECK_NONE, "N",
     "simulation threads"},
    {"node", "node-prefix", "node_prefix", OPT_STRING, FIELD(node_prefix), 0, 0, CHECK_NODE, "NAME",
     "prefix of the session ids this daemon makes"},
    {"max-message-bytes", NULL, "max_message_bytes", OPT_SIZE, FIELD(max_message_bytes), 1024,
     16777216, CHECK_NONE, "BYTES", "largest message a client may send"},
    {"max-messages-per-s", NULL, "max_messages_per_s", OPT_DOUBLE, FIELD(max_messages_per_s), 0.1,
     10000, CHECK_NONE, "RATE", "messages per second a client may send (bursts of twice that)"},
    {"max-sessions", NULL, "max_sessions", OPT_SIZE, FIELD(max_sessions), 1, 100000, CHECK_NONE,
     "N", "live sessions"},
    {"max-sessions-per-ip", NULL, "max_sessions_per_ip", OPT_SIZE, FIELD(max_sessions_per_ip), 1,
     100000, CHECK_NONE, "N", "live sessions created from one address, lingering ones included"},
    {"max-agents", NULL, "max_agents", OPT_SIZE, FIELD(max_agents), 1, 10000000, CHECK_NONE, "N",
     "agents of all sessions together"},
    {"max-agents-per-ip", NULL, "max_agents_per_ip", OPT_SIZE, FIELD(max_agents_per_ip), 1,
     10000000, CHECK_NONE, "N", "agents in the sessions created from one address"},
    {"max-agents-per-session", NULL, "max_agents_per_session", OPT_SIZE,
     FIELD(max_agents_per_session), 1, 100000, CHECK_NONE, "N", "agents in one session"},
    {"max-viewers-per-session", NULL, "max_viewers_per_session", OPT_SIZE,
     FIELD(max_viewers_per_session), 1, 10000, CHECK_NONE, "N", "viewers of one session"},
    {"max-connections-per-ip", NULL, "max_connections_per_ip", OPT_SIZE,
     FIELD(max_connections_per_ip), 1, 65535, CHECK_NONE, "N",
     "connections from one address, on each port"},
    {"ping-after", "ping-after-s", "ping_after_s", OPT_DOUBLE, FIELD(ping_after_s), 1, 3600,
     CHECK_NONE, "SECONDS", "ping a connection silent this long"},
    {"hangup-after", "hangup-after-s", "hangup_after_s", OPT_DOUBLE, FIELD(hangup_after_s), 1, 3600,
     CHECK_NONE, "SECONDS", "close a connection silent this long (> --ping-after)"},
    {"linger", "linger-s", "linger_s", OPT_DOUBLE, FIELD(linger_s), 0, 86400, CHECK_NONE, "SECONDS",
     "keep a session this long after its last viewer left"},
    {"linger-unjoined", "linger-unjoined-s", "linger_unjoined_s", OPT_DOUBLE,
     FIELD(linger_unjoined_s), 0, 86400, CHECK_NONE, "SECONDS",
     "the same for a session nobody joined since its creator (the shorter counts)"},
    {"max-dropped-frames", NULL, "max_dropped_frames", OPT_SIZE, FIELD(max_dropped_frames), 1,
     1000000, CHECK_NONE, "N", "disconnect a viewer that lost this many frames in a row"},
    {"origin", "origins", "origins", OPT_ORIGIN, FIELD(origins), 0, 0, CHECK_ORIGIN, "ORIGIN",
     "allow pages of this Origin (repeatable, exact match; * = any); none given = the HTTP "
     "port's own"},
    {"token", NULL, "token", OPT_STRING, FIELD(token), 0, 0, CHECK_TOKEN, "TOKEN",
     "bearer token hellos and /v1/ requests must carry; empty = none"},
    {"token-backoff", "token-backoff-s", "token_backoff_s", OPT_DOUBLE, FIELD(token_backoff_s), 0,
     3600, CHECK_NONE, "SECONDS", "refuse an address this long after a wrong token, doubling"},
    {"token-backoff-max", "token-backoff-max-s", "token_backoff_max_s", OPT_DOUBLE,
     FIELD(token_backoff_max_s), 0, 86400, CHECK_NONE, "SECONDS",
     "refuse an address this long at most (>= --token-backoff)"},
    {"verbose", NULL, "verbose", OPT_BOOL, FIELD(verbose), 0, 0, CHECK_NONE, NULL,
     "log every request and connection, not only errors"},
    {"help", NULL, NULL, OPT_HELP, 0, 0, 0, 0, CHECK_NONE, NULL, "print this help and exit"},
};

#define N_OPTS (sizeof(opts) / sizeof(opts[0]))

PRINTF_LIKE(2, 3)
static void
fail(char err[512], const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, 512, fmt, ap);
    va_end(ap);
}

static int
online_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 4096 ? 4096 : (int)n;
}

static bool
file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static bool
dir_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

static void
copy_string(char *dst, size_t size, const char *src)
{
    snprintf(dst, size, "%s", src);
}

void
primd_config_defaults(struct primd_config *c)
{
    memset(c, 0, sizeof(*c));
    c->http_port = 8080;
    c->ws_port = 8081;
    copy_string(c->bind_address, sizeof(c->bind_address), "127.0.0.1");

    const char *env = getenv("PRIM_MODEL");
    if (env != NULL && env[0] != '\0' && strlen(env) < sizeof(c->model_path))
        copy_string(c->model_path, sizeof(c->model_path), env);
    else if (file_exists(PRIMD_DATA_DIR "/default.json"))
        copy_string(c->model_path, sizeof(c->model_path), PRIMD_DATA_DIR "/default.json");
    else
        copy_string(c->model_path, sizeof(c->model_path), PRIMD_SOURCE_MODEL);

    if (dir_exists(PRIMD_DATA_DIR "/web"))
        copy_string(c->web_root, sizeof(c->web_root), PRIMD_DATA_DIR "/web");
    else
        copy_string(c->web_root, sizeof(c->web_root), PRIMD_SOURCE_WEB);

    c->rate_hz = 60;
    c->workers = online_cores() < 2 ? 1 : 2;
    copy_string(c->node_prefix, sizeof(c->node_prefix), "n1");
    c->max_message_bytes = 65536;
    c->max_messages_per_s = 50;
    c->max_sessions = 256;
    c->max_sessions_per_ip = 16;
    c->max_agents = 10000;
    c->max_agents_per_ip = 2000;
    c->max_agents_per_session = 1000;
    c->max_viewers_per_session = 16;
    c->max_connections_per_ip = 32;
    c->ping_after_s = 20;
    c->hangup_after_s = 30;
    c->linger_s = 60;
    c->linger_unjoined_s = 10;
    c->max_dropped_frames = 600;
    c->n_origins = 0;
    c->token[0] = '\0';
    c->token_backoff_s = 1;
    c->token_backoff_max_s = 300;
    c->verbose = false;
}

/* --- the option table ------------------------------------------------------------------- */

static const struct opt *
find_flag(const char *name, size_t len)
{
    for (size_t i = 0; i < N_OPTS; i++) {
        const char *a = opts[i].alias;
        if ((strlen(opts[i].flag) == len && memcmp(opts[i].flag, name, len) == 0) ||
            (a != NULL && strlen(a) == len && memcmp(a, name, len) == 0))
            return &opts[i];
    }
    return NULL;
}

static const struct opt *
find_key(const char *key)
{
    for (size_t i = 0; i < N_OPTS; i++)
        if (opts[i].key != NULL && strcmp(opts[i].key, key) == 0)
            return &opts[i];
    return NULL;
}

static bool
takes_value(const struct opt *o)
{
    return o->type != OPT_HELP && o->type != OPT_BOOL;
}

static void *
field(struct primd_config *c, const struct opt *o)
{
    return (char *)c + o->off;
}

static const void *
cfield(const struct primd_config *c, const struct opt *o)
{
    return (const char *)c + o->off;
}

static double
range_hi(const struct opt *o)
{
    return o->hi < 0 ? (double)online_cores() : o->hi;
}

/* "an integer 30..240" and the like: what a value of o must be. */
static void
describe(const struct opt *o, char *out, size_t n)
{
    switch (o->type) {
    case OPT_INT:
    case OPT_SIZE:
        snprintf(out, n, "an integer %.15g..%.15g%s", o->lo, range_hi(o),
                 o->hi < 0 ? " (the number of online cores)" : "");
        return;
    case OPT_DOUBLE:
        snprintf(out, n, "a number %.15g..%.15g", o->lo, o->hi);
        return;
    case OPT_BOOL:
        snprintf(out, n, "true or false");
        return;
    default:
        break;
    }
    switch (o->check) {
    case CHECK_PATH:
        snprintf(out, n, "a path of 1 to %zu bytes", o->size - 1);
        return;
    case CHECK_BIND:
        snprintf(out, n, "a numeric IPv4 or IPv6 address (such as 127.0.0.1, 0.0.0.0, ::)");
        return;
    case CHECK_NODE:
        snprintf(out, n, "1 to %zu characters of [A-Za-z0-9_.-]", o->size - 1);
        return;
    case CHECK_TOKEN:
        snprintf(out, n, "at most %zu visible ASCII characters, no spaces", o->size - 1);
        return;
    case CHECK_ORIGIN:
        snprintf(out, n,
                 "an origin scheme://host[:port] of at most %zu bytes, without a path, or *",
                 sizeof(((struct primd_config *)0)->origins[0]) - 1);
        return;
    case CHECK_NONE:
        break;
    }
    snprintf(out, n, "a string");
}

/* A value quoted for an error message: its first 60 bytes, control bytes as '?'. */
static void
quote(const char *s, size_t len, char out[80])
{
    size_t j = 0, n = len > 60 ? 60 : len;
    out[j++] = '"';
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)s[i];
        out[j++] = ch < 0x20 || ch == 0x7f ? '?' : (char)ch;
    }
    if (len > n)
        out[j++] = '.', out[j++] = '.', out[j++] = '.';
    out[j++] = '"';
    out[j] = '\0';
}

static bool
valid_origin(const char *s, size_t len)
{
    if (strcmp(s, "*") == 0)
        return true; /* any page, said explicitly */
    const char *sep = strstr(s, "://");
    if (sep == NULL || sep == s || sep[3] == '\0')
        return false;
    for (const char *p = s; p < sep; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') ||
              (p > s && ((*p >= '0' && *p <= '9') || *p == '+' || *p == '-' || *p == '.'))))
            return false;
    for (const char *p = sep + 3; p < s + len; p++)
        if (*p <= 0x20 || *p >= 0x7f || *p == '/' || *p == '?' || *p == '#' || *p == '\\')
            return false;
    return true;
}

/* Whether the string s[0..len) is acceptable for o (s is NUL-terminated at len). */
static bool
valid_string(const struct opt *o, const char *s, size_t len)
{
    size_t cap = o->type == OPT_ORIGIN ? sizeof(((struct primd_config *)0)->origins[0]) : o->size;
    if (len >= cap || strlen(s) != len)
        return false;
    switch (o->check) {
    case CHECK_PATH:
        return len > 0;
    case CHECK_BIND: {
        unsigned char buf[16];
        return inet_pton(AF_INET, s, buf) == 1 || inet_pton(AF_INET6, s, buf) == 1;
    }
    case CHECK_NODE:
        if (len == 0)
            return false;
        for (size_t i = 0; i < len; i++) {
            char ch = s[i];
            if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                  (ch >= '0' && ch <= '9') || ch == '_' || ch == '.' || ch == '-'))
                return false;
        }
        return true;
    case CHECK_TOKEN:
        for (size_t i = 0; i < len; i++)
            if ((unsigned char)s[i] <= 0x20 || (unsigned char)s[i] >= 0x7f)
                return false;
        return true;
    case CHECK_ORIGIN:
        return valid_origin(s, len);
    case CHECK_NONE:
        return true;
    }
    return false;
}

/* Stores a number already known to be integral (or any, for OPT_DOUBLE) and in range. */
static void
store_number(struct primd_config *c, const struct opt *o, double v)
{
    switch (o->type) {
    case OPT_INT:
        *(int *)field(c, o) = (int)v;
        break;
    case OPT_SIZE:
        *(size_t *)field(c, o) = (size_t)v;
        break;
    case OPT_DOUBLE:
        *(double *)field(c, o) = v;
        break;
    default:
        break;
    }
}

static bool
in_range(const struct opt *o, double v)
{
    return v >= o->lo && v <= range_hi(o);
}

/* --- flags ------------------------------------------------------------------------------- */

/* Parses a flag's text as o's kind of number; false if it is not one or out of range. */
static bool
parse_number(const struct opt *o, const char *s, double *out)
{
    char *end;
    if (s[0] == '\0' || s[0] == ' ' || s[0] == '\t' || s[0] == '+')
        return false;
    if (o->type == OPT_DOUBLE) {
        errno = 0;
        double v = strtod(s, &end);
        if (*end != '\0' || errno == ERANGE || !isfinite(v))
            return false;
        *out = v;
    } else {
        const char *p = s[0] == '-' ? s + 1 : s;
        if (*p == '\0')
            return false;
        for (; *p != '\0'; p++)
            if (*p < '0' || *p > '9')
                return false;
        errno = 0;
        long long v = strtoll(s, &end, 10);
        if (*end != '\0' || errno == ERANGE || v < -1000000000LL || v > 1000000000LL)
            return false;
        *out = (double)v;
    }
    return in_range(o, *out);
}

/* Applies "--name VALUE" (value NULL for a flag without one) to c. */
static int
apply_flag(struct primd_config *c, const struct opt *o, const char *value, bool *origins_reset,
           char err[512])
{
    char what[160], got[80];
    describe(o, what, sizeof(what));
    if (o->type == OPT_CONFIG)
        return 0; /* read in the first pass; the value was checked there */
    if (o->type == OPT_BOOL) {
        bool *b = field(c, o);
        if (value == NULL || strcmp(value, "true") == 0)
            *b = true;
        else if (strcmp(value, "false") == 0)
            *b = false;
        else {
            quote(value, strlen(value), got);
            fail(err, "--%s: expected true or false, got %s", o->flag, got);
            return -1;
        }
        return 0;
    }
    quote(value, strlen(value), got);
    if (o->type == OPT_INT || o->type == OPT_SIZE || o->type == OPT_DOUBLE) {
        double v;
        if (!parse_number(o, value, &v)) {
            fail(err, "--%s: expected %s, got %s", o->flag, what, got);
            return -1;
        }
        store_number(c, o, v);
        return 0;
    }
    if (!valid_string(o, value, strlen(value))) {
        fail(err, "--%s: expected %s, got %s", o->flag, what, got);
        return -1;
    }
    if (o->type == OPT_ORIGIN) {
        if (!*origins_reset) {
            c->n_origins = 0;
            *origins_reset = true;
        }
        if (c->n_origins == PRIMD_MAX_ORIGINS) {
            fail(err, "--%s: at most %d origins", o->flag, PRIMD_MAX_ORIGINS);
            return -1;
        }
        copy_string(c->origins[c->n_origins], sizeof(c->origins[0]), value);
        c->n_origins++;
        return 0;
    }
    copy_string(field(c, o), o->size, value);
    return 0;
}

/*
 * Splits argv[*i] into its option and value, consuming argv[*i + 1] when the option takes a
 * separate value. Returns 1 for an option (*o, *value set; *value NULL when missing or the
 * option takes none), 0 at "--", -1 for an unknown option or a positional argument (*o NULL),
 * with *has_eq telling "--name=value" apart.
 */
static int
split_arg(int argc, char **argv, int *i, const struct opt **o, const char **value, bool *has_eq)
{
    const char *arg = argv[*i];
    *o = NULL;
    *value = NULL;
    *has_eq = false;
    if (strcmp(arg, "--") == 0)
        return 0;
    if (strcmp(arg, "-h") == 0) {
        *o = find_flag("help", 4);
        return 1;
    }
    if (strncmp(arg, "--", 2) != 0)
        return -1;
    const char *name = arg + 2, *eq = strchr(name, '=');
    size_t len = eq != NULL ? (size_t)(eq - name) : strlen(name);
    *o = find_flag(name, len);
    if (*o == NULL)
        return -1;
    if (eq != NULL) {
        *has_eq = true;
        *value = eq + 1;
    } else if (takes_value(*o) && *i + 1 < argc && strncmp(argv[*i + 1], "--", 2) != 0) {
        *value = argv[++*i];
    }
    return 1;
}

/* --- the file ---------------------------------------------------------------------------- */

/*
 * The line of key at the top level of the object in text, or 0 if not found (a key written
 * with escapes is not recognised). Strings are skipped with their escapes; depth counts the
 * brackets, so nested objects' keys never match.
 */
static int
key_line(const char *text, size_t len, const char *key)
{
    size_t klen = strlen(key);
    int line = 1, depth = 0;
    for (size_t i = 0; i < len; i++) {
        char ch = text[i];
        if (ch == '\n') {
            line++;
        } else if (ch == '{' || ch == '[') {
            depth++;
        } else if (ch == '}' || ch == ']') {
            depth--;
        } else if (ch == '"') {
            size_t start = i + 1, j = start;
            while (j < len && text[j] != '"') {
                if (text[j] == '\\')
                    j++;
                else if (text[j] == '\n')
                    line++;
                j++;
            }
            if (j >= len)
                return 0;
            int key_at = line;
            size_t k = j + 1;
            while (k < len &&
                   (text[k] == ' ' || text[k] == '\t' || text[k] == '\r' || text[k] == '\n'))
                k++;
            if (depth == 1 && k < len && text[k] == ':' && j - start == klen &&
                memcmp(text + start, key, klen) == 0)
                return key_at;
            i = j;
        }
    }
    return 0;
}

/* "name:line: " or "name: " when the line is unknown. */
static void
where(char *out, size_t n, const char *name, int line)
{
    if (line > 0)
        snprintf(out, n, "%s:%d", name, line);
    else
        snprintf(out, n, "%s", name);
}

/* A JSON value for an error message, as quote() makes it (a string shown as its text). */
static void
quote_json(const json_t *v, char out[80])
{
    if (json_is_string(v)) {
        quote(json_string_value(v), json_string_length(v), out);
        return;
    }
    char *s = json_dumps(v, JSON_ENCODE_ANY | JSON_COMPACT);
    if (s == NULL) {
        copy_string(out, 80, "?");
        return;
    }
    quote(s, strlen(s), out);
    /* A number or literal reads better bare: 7, not "7". */
    if (!json_is_array(v) && !json_is_object(v)) {
        size_t n = strlen(out);
        memmove(out, out + 1, n - 2);
        out[n - 2] = '\0';
    }
    free(s);
}

static int
apply_key(struct primd_config *c, const struct opt *o, const json_t *v, const char *at,
          char err[512])
{
    char what[160], got[80];
    describe(o, what, sizeof(what));
    quote_json(v, got);
    switch (o->type) {
    case OPT_INT:
    case OPT_SIZE: {
        json_int_t n = json_is_integer(v) ? json_integer_value(v) : 0;
        if (!json_is_integer(v) || n < -1000000000 || n > 1000000000 || !in_range(o, (double)n)) {
            fail(err, "%s: expected %s for \"%s\", got %s", at, what, o->key, got);
            return -1;
        }
        store_number(c, o, (double)n);
        return 0;
    }
    case OPT_DOUBLE: {
        double d = json_is_number(v) ? json_number_value(v) : (double)NAN;
        if (!json_is_number(v) || !isfinite(d) || !in_range(o, d)) {
            fail(err, "%s: expected %s for \"%s\", got %s", at, what, o->key, got);
            return -1;
        }
        store_number(c, o, d);
        return 0;
    }
    case OPT_BOOL:
        if (!json_is_boolean(v)) {
            fail(err, "%s: expected true or false for \"%s\", got %s", at, o->key, got);
            return -1;
        }
        *(bool *)field(c, o) = json_is_true(v);
        return 0;
    case OPT_STRING:
        if (!json_is_string(v) || !valid_string(o, json_string_value(v), json_string_length(v))) {
            fail(err, "%s: expected %s for \"%s\", got %s", at, what, o->key, got);
            return -1;
        }
        copy_string(field(c, o), o->size, json_string_value(v));
        return 0;
    case OPT_ORIGIN: {
        if (!json_is_array(v) || json_array_size(v) > PRIMD_MAX_ORIGINS) {
            fail(err, "%s: expected an array of at most %d origins for \"%s\", got %s", at,
                 PRIMD_MAX_ORIGINS, o->key, got);
            return -1;
        }
        size_t i;
        const json_t *e;
        json_array_foreach(v, i, e)
        {
            if (!json_is_string(e) ||
                !valid_string(o, json_string_value(e), json_string_length(e))) {
                quote_json(e, got);
                fail(err, "%s: expected %s for \"%s\"[%zu], got %s", at, what, o->key, i, got);
                return -1;
            }
        }
        json_array_foreach(v, i, e)
            copy_string(c->origins[i], sizeof(c->origins[0]), json_string_value(e));
        c->n_origins = json_array_size(v);
        return 0;
    }
    default:
        break;
    }
    return -1;
}

int
primd_config_parse(struct primd_config *c, const char *text, size_t len, const char *name,
                   char err[512])
{
    json_error_t jerr;
    char at[1100];
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
    if (root == NULL) {
        where(at, sizeof(at), name, jerr.line);
        fail(err, "%s: %s", at, jerr.text);
        return -1;
    }
    int rc = -1;
    struct primd_config *tmp = malloc(sizeof(*tmp));
    if (tmp == NULL) {
        fail(err, "%s: out of memory", name);
        goto out;
    }
    *tmp = *c;
    if (!json_is_object(root)) {
        size_t i = 0;
        int line = 1;
        for (; i < len && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' || text[i] == '\n');
             i++)
            line += text[i] == '\n';
        where(at, sizeof(at), name, line);
        fail(err, "%s: expected a JSON object of options, not an array", at);
        goto out;
    }
    const char *key;
    json_t *v;
    json_object_foreach(root, key, v)
    {
        const struct opt *o = find_key(key);
        where(at, sizeof(at), name, key_line(text, len, key));
        if (o == NULL) {
            char got[80], hint[160] = "";
            quote(key, strlen(key), got);
            /* "rate" for "rate_hz": the user wrote a flag's name; point at its key. */
            char flagish[64];
            size_t n = strlen(key);
            if (n < sizeof(flagish)) {
                for (size_t i = 0; i <= n; i++)
                    flagish[i] = key[i] == '_' ? '-' : key[i];
                const struct opt *f = find_flag(flagish, n);
                if (f != NULL && f->key != NULL)
                    snprintf(hint, sizeof(hint), " (did you mean \"%s\"?)", f->key);
                else if (f != NULL)
                    snprintf(hint, sizeof(hint), " (--%s is a flag only)", f->flag);
            }
            fail(err, "%s: unknown key %s%s", at, got, hint);
            goto out;
        }
        if (apply_key(tmp, o, v, at, err) != 0)
            goto out;
    }
    *c = *tmp;
    rc = 0;
out:
    free(tmp);
    json_decref(root);
    return rc;
}

static int
load_file(struct primd_config *c, const char *path, char err[512])
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        fail(err, "%s: %s", path, strerror(errno));
        return -1;
    }
    char *text = malloc(MAX_FILE_BYTES + 1);
    if (text == NULL) {
        fclose(f);
        fail(err, "%s: out of memory", path);
        return -1;
    }
    size_t len = fread(text, 1, MAX_FILE_BYTES + 1, f);
    int rc = -1;
    if (ferror(f))
        fail(err, "%s: %s", path, strerror(errno));
    else if (len > MAX_FILE_BYTES)
        fail(err, "%s: larger than %d bytes; not a config file", path, MAX_FILE_BYTES);
    else
        rc = primd_config_parse(c, text, len, path, err);
    free(text);
    fclose(f);
    return rc;
}

/* --- loading ----------------------------------------------------------------------------- */

/* The rules between options, on the merged result. */
static int
check_all(const struct primd_config *c, char err[512])
{
    if (!(c->hangup_after_s > c->ping_after_s)) {
        fail(err,
             "--hangup-after (hangup_after_s) %g must be greater than --ping-after "
             "(ping_after_s) %g",
             c->hangup_after_s, c->ping_after_s);
        return -1;
    }
    if (!(c->token_backoff_max_s >= c->token_backoff_s)) {
        fail(err,
             "--token-backoff-max (token_backoff_max_s) %g must not be less than "
             "--token-backoff (token_backoff_s) %g",
             c->token_backoff_max_s, c->token_backoff_s);
        return -1;
    }
    if (c->http_port != 0 && c->http_port == c->ws_port) {
        fail(err, "--http-port (http_port) %d must differ from --ws-port (ws_port)", c->http_port);
        return -1;
    }
    return 0;
}

int
primd_config_load(struct primd_config *c, int argc, char **argv, char err[512])
{
    err[0] = '\0';
    struct primd_config *tmp = malloc(sizeof(*tmp));
    if (tmp == NULL) {
        fail(err, "out of memory");
        return -1;
    }
    primd_config_defaults(tmp);

    /* First pass: --help wins over everything; the last --config is the file. */
    const char *config = NULL;
    for (int i = 1; i < argc; i++) {
        const struct opt *o;
        const char *value;
        bool has_eq;
        int kind = split_arg(argc, argv, &i, &o, &value, &has_eq);
        if (kind == 0)
            break;
        if (kind == 1 && o->type == OPT_HELP && !has_eq) {
            primd_config_usage(stdout);
            free(tmp);
            return 1;
        }
        if (kind == 1 && o->type == OPT_CONFIG)
            config = value;
    }
    int rc = -1;
    if (config != NULL) {
        if (config[0] == '\0' || strlen(config) >= sizeof(tmp->config_path)) {
            fail(err, "--config: expected a path of 1 to %zu bytes", sizeof(tmp->config_path) - 1);
            goto out;
        }
        copy_string(tmp->config_path, sizeof(tmp->config_path), config);
        if (load_file(tmp, config, err) != 0)
            goto out;
    }

    /* Second pass: every other flag, in order. */
    bool origins_reset = false;
    for (int i = 1; i < argc; i++) {
        const struct opt *o;
        const char *value;
        bool has_eq;
        int kind = split_arg(argc, argv, &i, &o, &value, &has_eq);
        char got[80];
        if (kind == 0) {
            if (i + 1 < argc) {
                quote(argv[i + 1], strlen(argv[i + 1]), got);
                fail(err, "unexpected argument %s (primd takes no operands)", got);
                goto out;
            }
            break;
        }
        if (kind < 0) {
            const char *arg = argv[i];
            const char *eq = strchr(arg, '=');
            quote(arg, eq != NULL && arg[0] == '-' ? (size_t)(eq - arg) : strlen(arg), got);
            if (arg[0] == '-' && arg[1] != '\0')
                fail(err, "unknown option %s (primd --help lists them)", got);
            else
                fail(err, "unexpected argument %s (primd takes no operands)", got);
            goto out;
        }
        if (has_eq && !takes_value(o) && o->type != OPT_BOOL) {
            fail(err, "--%s: takes no value", o->flag);
            goto out;
        }
        if (value == NULL && takes_value(o)) {
            if (i + 1 < argc) {
                quote(argv[i + 1], strlen(argv[i + 1]), got);
                fail(err,
                     "--%s: expected a value, got the option %s (write --%s=VALUE for a "
                     "value that starts with --)",
                     o->flag, got, o->flag);
            } else {
                fail(err, "--%s: expected a value", o->flag);
            }
            goto out;
        }
        if (apply_flag(tmp, o, value, &origins_reset, err) != 0)
            goto out;
    }
    if (check_all(tmp, err) != 0)
        goto out;
    *c = *tmp;
    rc = 0;
out:
    free(tmp);
    return rc;
}

/* --- output ------------------------------------------------------------------------------ */

void
primd_config_usage(FILE *out)
{
    struct primd_config d;
    primd_config_defaults(&d);
    fprintf(out, "Usage: primd [OPTION...]\n"
                 "Synthesizes walking characters and streams their poses over WebSocket\n"
                 "(ws://HOST:PORT/v1/stream); serves health, metrics, the model and the preview\n"
                 "client over HTTP. Every option is also a key of the --config file, shown in\n"
                 "brackets. Write --name VALUE or --name=VALUE.\n\n");
    for (size_t i = 0; i < N_OPTS; i++) {
        const struct opt *o = &opts[i];
        char left[64], key[48] = "", def[1100] = "";
        if (o->type == OPT_HELP)
            snprintf(left, sizeof(left), "-h, --help");
        else
            snprintf(left, sizeof(left), "--%s%s%s", o->flag, o->metavar ? " " : "",
                     o->metavar ? o->metavar : "");
        if (o->key != NULL)
            snprintf(key, sizeof(key), "[%s]", o->key);
        const void *p = cfield(&d, o);
        switch (o->type) {
        case OPT_INT:
            snprintf(def, sizeof(def), "%d", *(const int *)p);
            break;
        case OPT_SIZE:
            snprintf(def, sizeof(def), "%zu", *(const size_t *)p);
            break;
        case OPT_DOUBLE:
            snprintf(def, sizeof(def), "%g", *(const double *)p);
            break;
        case OPT_STRING:
            if (o->check != CHECK_TOKEN)
                snprintf(def, sizeof(def), "%s", (const char *)p);
            break;
        default:
            break;
        }
        fprintf(out, "  %-28s %s\n", left, o->help);
        if (o->type == OPT_INT || o->type == OPT_SIZE || o->type == OPT_DOUBLE) {
            char what[160];
            describe(o, what, sizeof(what));
            fprintf(out, "  %-28s   %s %s, default %s\n", "", key, what, def);
        } else if (def[0] != '\0') {
            fprintf(out, "  %-28s   %s default %s\n", "", key, def);
        } else if (key[0] != '\0') {
            fprintf(out, "  %-28s   %s\n", "", key);
        }
    }
    fprintf(out,
            "\nThe default model is $PRIM_MODEL if set, else %s/default.json if it exists,\n"
            "else %s. The default web root is %s/web if it exists,\n"
            "else %s.\n"
            "Signals: SIGTERM and SIGINT drain and exit 0; SIGHUP reloads the model.\n"
            "Exit status: 0 ok, 1 runtime failure, 2 bad configuration.\n",
            PRIMD_DATA_DIR, PRIMD_SOURCE_MODEL, PRIMD_DATA_DIR, PRIMD_SOURCE_WEB);
}

/* A JSON string of s; bytes that are not UTF-8 (a path may hold any) become '?'. */
static json_t *
json_text(const char *s)
{
    json_t *v = json_string(s);
    if (v != NULL)
        return v;
    size_t n = strlen(s);
    char *ascii = malloc(n + 1);
    if (ascii == NULL)
        return NULL;
    for (size_t i = 0; i <= n; i++)
        ascii[i] = (unsigned char)s[i] >= 0x80 ? '?' : s[i];
    v = json_string(ascii);
    free(ascii);
    return v;
}

char *
primd_config_json(const struct primd_config *c)
{
    json_t *root = json_object();
    if (root == NULL)
        return NULL;
    int bad = json_object_set_new(
        root, "config_path", c->config_path[0] != '\0' ? json_text(c->config_path) : json_null());
    for (size_t i = 0; i < N_OPTS; i++) {
        const struct opt *o = &opts[i];
        const void *p = cfield(c, o);
        json_t *v = NULL;
        if (o->key == NULL)
            continue;
        switch (o->type) {
        case OPT_INT:
            v = json_integer(*(const int *)p);
            break;
        case OPT_SIZE:
            v = json_integer((json_int_t) * (const size_t *)p);
            break;
        case OPT_DOUBLE:
            v = json_real(*(const double *)p);
            break;
        case OPT_BOOL:
            v = json_boolean(*(const bool *)p);
            break;
        case OPT_STRING:
            if (o->check == CHECK_TOKEN) {
                bad |= json_object_set_new(root, "token_set", json_boolean(c->token[0] != '\0'));
                continue;
            }
            v = json_text((const char *)p);
            break;
        case OPT_ORIGIN:
            v = json_array();
            for (size_t k = 0; v != NULL && k < c->n_origins; k++)
                bad |= json_array_append_new(v, json_text(c->origins[k]));
            break;
        default:
            continue;
        }
        bad |= json_object_set_new(root, o->key, v);
    }
    char *text = bad ? NULL : json_dumps(root, JSON_COMPACT);
    json_decref(root);
    return text;
}
