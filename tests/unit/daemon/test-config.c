/* SPDX-License-Identifier: MIT */
/*
 * test-config.c - primd's configuration: the defaults; every flag in both spellings
 * ("--name VALUE", "--name=VALUE") and the file keys' aliases; the file applied first and the
 * flags over it, wherever --config stands; each kind of bad input refused with -1, the struct
 * left alone and one line naming the flag, or the file and the line of the offending key;
 * --help printing every option and returning 1; and the JSON dump parsing back through
 * jansson with the values it was made from, the token never in it; and daemon/primd.md's example
 * file naming every key and loading as it stands.
 */
#include <jansson.h>
#include <stdarg.h>
#include <unistd.h>

#include "config.h"
#include "harness.h"

#define ARGC(a) ((int)(sizeof(a) / sizeof((a)[0])))

static char tmp_paths[64][PRIM_TEST_PATH_MAX];
static size_t n_tmp;

/* A temporary file holding text; removed at exit. */
static const char *
write_tmp(const char *text)
{
    ASSERT(n_tmp < 64);
    char *path = tmp_paths[n_tmp++];
    prim_test_temp_file(path, "config");
    FILE *f = fopen(path, "w");
    ASSERT(f != NULL);
    ASSERT(fputs(text, f) >= 0);
    ASSERT(fclose(f) == 0);
    return path;
}

static void
remove_tmp(void)
{
    for (size_t i = 0; i < n_tmp; i++)
        unlink(tmp_paths[i]);
}

/* Loads argv (a NULL-terminated list after "primd") into c; returns the status. */
static int
load(struct primd_config *c, char err[512], ...)
{
    char *argv[64];
    int argc = 0;
    va_list ap;
    va_start(ap, err);
    argv[argc++] = (char *)(uintptr_t) "primd";
    for (const char *a; (a = va_arg(ap, const char *)) != NULL;)
        argv[argc++] = (char *)(uintptr_t)a;
    va_end(ap);
    argv[argc] = NULL;
    err[0] = '\0';
    return primd_config_load(c, argc, argv, err);
}

#define ASSERT_CONTAINS(s, part)                                                                   \
    do {                                                                                           \
        if (strstr((s), (part)) == NULL)                                                           \
            FAIL("\"%s\" does not contain \"%s\"", (s), (part));                                   \
    } while (0)

/* Refused, the struct untouched, a one-line message containing each given part. */
static void
expect_refused(char err[512], const char *part, int rc, const struct primd_config *c)
{
    if (rc != -1)
        FAIL("expected -1 (message with \"%s\"), got %d", part, rc);
    ASSERT_CONTAINS(err, part);
    ASSERT(strchr(err, '\n') == NULL);
    ASSERT(c->rate_hz == 12345 && c->ws_port == 12345);
}

static void
poison(struct primd_config *c)
{
    memset(c, 0, sizeof(*c));
    c->rate_hz = 12345;
    c->ws_port = 12345;
}

static void
test_defaults(void)
{
    struct primd_config c;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);

    unsetenv("PRIM_MODEL");
    primd_config_defaults(&c);
    ASSERT_EQ(c.http_port, 8080);
    ASSERT_EQ(c.ws_port, 8081);
    ASSERT_STR_EQ(c.bind_address, "127.0.0.1");
    ASSERT(strlen(c.model_path) > strlen("default.json"));
    ASSERT_STR_EQ(c.model_path + strlen(c.model_path) - strlen("default.json"), "default.json");
    ASSERT(c.web_root[0] != '\0');
    ASSERT_EQ(c.rate_hz, 60);
    ASSERT_EQ(c.workers, cores < 2 ? 1 : 2);
    ASSERT_STR_EQ(c.node_prefix, "n1");
    ASSERT_EQ(c.max_message_bytes, 65536);
    ASSERT_NEAR(c.max_messages_per_s, 50, 0);
    ASSERT_EQ(c.max_sessions, 256);
    ASSERT_EQ(c.max_sessions_per_ip, 16);
    ASSERT_EQ(c.max_agents, 10000);
    ASSERT_EQ(c.max_agents_per_ip, 2000);
    ASSERT_EQ(c.max_agents_per_session, 1000);
    ASSERT_EQ(c.max_viewers_per_session, 16);
    ASSERT_EQ(c.max_connections_per_ip, 32);
    ASSERT_NEAR(c.ping_after_s, 20, 0);
    ASSERT_NEAR(c.hangup_after_s, 30, 0);
    ASSERT_NEAR(c.linger_s, 60, 0);
    ASSERT_NEAR(c.linger_unjoined_s, 10, 0);
    ASSERT_EQ(c.max_dropped_frames, 600);
    ASSERT_EQ(c.n_origins, 0);
    ASSERT_STR_EQ(c.token, "");
    ASSERT_NEAR(c.token_backoff_s, 1, 0);
    ASSERT_NEAR(c.token_backoff_max_s, 300, 0);
    ASSERT_STR_EQ(c.config_path, "");
    ASSERT(!c.verbose);

    /* $PRIM_MODEL comes first; empty counts as unset. */
    setenv("PRIM_MODEL", "/somewhere/else.json", 1);
    primd_config_defaults(&c);
    ASSERT_STR_EQ(c.model_path, "/somewhere/else.json");
    setenv("PRIM_MODEL", "", 1);
    primd_config_defaults(&c);
    ASSERT(strcmp(c.model_path, "/somewhere/else.json") != 0 && c.model_path[0] != '\0');
    unsetenv("PRIM_MODEL");

    /* No arguments at all: exactly the defaults. */
    struct primd_config d;
    char err[512];
    primd_config_defaults(&c);
    ASSERT_EQ(load(&d, err, NULL), 0);
    char *a = primd_config_json(&c), *b = primd_config_json(&d);
    ASSERT_STR_EQ(a, b);
    free(a);
    free(b);
    /* argc 0 and a bare "--" are no arguments too. */
    ASSERT_EQ(primd_config_load(&d, 0, NULL, err), 0);
    ASSERT_EQ(load(&d, err, "--", NULL), 0);
}

/* A value off its default for every option, the one configuration test_flags spells as flags
 * and test_file_then_flags as a file. */
static const struct primd_config every_option = {
    .http_port = 9000,
    .ws_port = 9001,
    .bind_address = "::",
    .model_path = "/m.json",
    .web_root = "/w",
    .rate_hz = 120,
    .workers = 1,
    .node_prefix = "eu-1.a_b",
    .max_message_bytes = 2048,
    .max_messages_per_s = 2.5,
    .max_sessions = 3,
    .max_sessions_per_ip = 2,
    .max_agents = 33,
    .max_agents_per_ip = 8,
    .max_agents_per_session = 4,
    .max_viewers_per_session = 5,
    .max_connections_per_ip = 6,
    .ping_after_s = 1.5,
    .hangup_after_s = 2.5,
    .linger_s = 0,
    .linger_unjoined_s = 3,
    .max_dropped_frames = 7,
    .origins = {"http://a.example", "https://[::1]:8443"},
    .n_origins = 2,
    .token = "s3cr3t.-_~+/=",
    .token_backoff_s = 0.5,
    .token_backoff_max_s = 60,
    .verbose = true,
};

/* Every field of got as want's: the same JSON dump (which names every option but the token's
 * value, test_json) and the same token. */
static void
expect_config(const struct primd_config *got, const struct primd_config *want)
{
    char *a = primd_config_json(got), *b = primd_config_json(want);
    ASSERT(a != NULL && b != NULL);
    ASSERT_STR_EQ(a, b);
    ASSERT_STR_EQ(got->token, want->token);
    free(a);
    free(b);
}

static void
test_flags(void)
{
    struct primd_config c;
    char err[512];
    int rc =
        load(&c, err, "--http-port", "9000", "--ws-port=9001", "--bind", "::", "--model=/m.json",
             "--web-root", "/w", "--rate", "120", "--workers=1", "--node", "eu-1.a_b",
             "--max-message-bytes", "2048", "--max-messages-per-s=2.5", "--max-sessions", "3",
             "--max-sessions-per-ip=2", "--max-agents", "33", "--max-agents-per-ip=8",
             "--max-agents-per-session=4", "--max-viewers-per-session", "5",
             "--max-connections-per-ip=6", "--ping-after", "1.5", "--hangup-after=2.5", "--linger",
             "0", "--linger-unjoined=3", "--max-dropped-frames=7", "--origin", "http://a.example",
             "--origin=https://[::1]:8443", "--token", "s3cr3t.-_~+/=", "--token-backoff", "0.5",
             "--token-backoff-max=60", "--verbose", NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    expect_config(&c, &every_option);

    /* The file keys spelled as flags; a later flag overrides an earlier one; 0 = no HTTP. */
    rc = load(&c, err, "--rate-hz", "30", "--rate", "240", "--bind-address=0.0.0.0", "--model-path",
              "/x", "--node-prefix=z", "--ping-after-s", "5", "--linger-s=1", "--hangup-after-s",
              "3600", "--http-port", "0", "--ws-port", "65535", "--verbose", "--verbose=false",
              NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    ASSERT_EQ(c.rate_hz, 240);
    ASSERT_STR_EQ(c.bind_address, "0.0.0.0");
    ASSERT_STR_EQ(c.model_path, "/x");
    ASSERT_STR_EQ(c.node_prefix, "z");
    ASSERT_NEAR(c.ping_after_s, 5, 0);
    ASSERT_NEAR(c.linger_s, 1, 0);
    ASSERT_NEAR(c.hangup_after_s, 3600, 0);
    ASSERT_EQ(c.http_port, 0);
    ASSERT_EQ(c.ws_port, 65535);
    ASSERT(!c.verbose);

    /* A value may start with "--" when written with "="; an empty token means none. */
    ASSERT_EQ(load(&c, err, "--model=--odd", "--token=", NULL), 0);
    ASSERT_STR_EQ(c.model_path, "--odd");
    ASSERT_STR_EQ(c.token, "");

    /* Thirty-two origins fit. */
    char *argv[2 + 2 * PRIMD_MAX_ORIGINS];
    char names[PRIMD_MAX_ORIGINS + 1][32];
    int argc = 0;
    argv[argc++] = (char *)(uintptr_t) "primd";
    for (int i = 0; i < PRIMD_MAX_ORIGINS; i++) {
        snprintf(names[i], sizeof(names[i]), "http://h%d:80", i);
        argv[argc++] = (char *)(uintptr_t) "--origin";
        argv[argc++] = names[i];
    }
    ASSERT_EQ(primd_config_load(&c, argc, argv, err), 0);
    ASSERT_EQ(c.n_origins, PRIMD_MAX_ORIGINS);
    ASSERT_STR_EQ(c.origins[31], "http://h31:80");
}

static void
test_file_then_flags(void)
{
    struct primd_config c;
    char err[512];
    const char *path = write_tmp("{\n"
                                 "  \"http_port\": 9000,\n"
                                 "  \"ws_port\": 9001,\n"
                                 "  \"bind_address\": \"::\",\n"
                                 "  \"model_path\": \"/m.json\",\n"
                                 "  \"web_root\": \"/w\",\n"
                                 "  \"rate_hz\": 120,\n"
                                 "  \"workers\": 1,\n"
                                 "  \"node_prefix\": \"eu-1.a_b\",\n"
                                 "  \"max_message_bytes\": 2048,\n"
                                 "  \"max_messages_per_s\": 2.5,\n"
                                 "  \"max_sessions\": 3,\n"
                                 "  \"max_sessions_per_ip\": 2,\n"
                                 "  \"max_agents\": 33,\n"
                                 "  \"max_agents_per_ip\": 8,\n"
                                 "  \"max_agents_per_session\": 4,\n"
                                 "  \"max_viewers_per_session\": 5,\n"
                                 "  \"max_connections_per_ip\": 6,\n"
                                 "  \"ping_after_s\": 1.5,\n"
                                 "  \"hangup_after_s\": 2.5,\n"
                                 "  \"linger_s\": 0,\n"
                                 "  \"linger_unjoined_s\": 3,\n"
                                 "  \"max_dropped_frames\": 7,\n"
                                 "  \"origins\": [\"http://a.example\", \"https://[::1]:8443\"],\n"
                                 "  \"token\": \"s3cr3t.-_~+/=\",\n"
                                 "  \"token_backoff_s\": 0.5,\n"
                                 "  \"token_backoff_max_s\": 60,\n"
                                 "  \"verbose\": true\n"
                                 "}\n");
    struct primd_config want = every_option;
    snprintf(want.config_path, sizeof(want.config_path), "%s", path);
    /* --config after the flags: the file still comes first and the flags win. */
    int rc = load(&c, err, "--rate", "100", "--origin", "http://z.example", "--config", path, NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    struct primd_config flagged = want;
    flagged.rate_hz = 100;
    flagged.n_origins = 1;
    snprintf(flagged.origins[0], sizeof(flagged.origins[0]), "http://z.example");
    expect_config(&c, &flagged);

    /* Without flags the file's list stands; the last --config is the one read. */
    const char *other = write_tmp("{\"rate_hz\": 33}");
    rc = load(&c, err, "--config", other, "--config=", NULL);
    ASSERT_EQ(rc, -1);
    rc = load(&c, err, "--config", other, "--config", path, NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    expect_config(&c, &want);

    /* An empty object is the defaults; flags the file's values need fixing still apply. */
    const char *empty = write_tmp(" {} ");
    ASSERT_EQ(load(&c, err, "--config", empty, NULL), 0);
    ASSERT_EQ(c.rate_hz, 60);
    const char *ping = write_tmp("{\"ping_after_s\": 40}");
    ASSERT_EQ(load(&c, err, "--config", ping, "--hangup-after", "50", NULL), 0);

    /* The parser on its own, on text without a terminating NUL. */
    char text[] = {'{', '"', 'r', 'a', 't', 'e', '_', 'h', 'z', '"', ':', '4', '0', '}', 'x'};
    primd_config_defaults(&c);
    ASSERT_EQ(primd_config_parse(&c, text, sizeof(text) - 1, "buf", err), 0);
    ASSERT_EQ(c.rate_hz, 40);
}

/* The file holding text is refused with "PATH:LINE: ..." (line 0: no line) containing part. */
static void
expect_file_refused(const char *text, int line, const char *part)
{
    struct primd_config c;
    char err[512], prefix[4200];
    const char *path = write_tmp(text);
    poison(&c);
    int rc = load(&c, err, "--config", path, NULL);
    if (line > 0)
        snprintf(prefix, sizeof(prefix), "%s:%d: ", path, line);
    else
        snprintf(prefix, sizeof(prefix), "%s: ", path);
    expect_refused(err, part, rc, &c);
    if (strncmp(err, prefix, strlen(prefix)) != 0)
        FAIL("\"%s\" does not start with \"%s\"", err, prefix);
}

static void
test_bad_file(void)
{
    static const struct {
        const char *text;
        int line; /* 0: the message has no line */
        const char *part;
    } files[] = {
        /* Malformed JSON, with jansson's line. */
        {"{\n  \"rate_hz\": 60,\n}\n", 3, "expected"},
        {"{\n  \"rate_hz\": 60\n", 3, "expected"},
        {"", 1, "expected"},
        {"{\"a\": 1} {}", 1, "end of file expected"},
        {"{\n\"rate_hz\": 60,\n\"rate_hz\": 61}", 3, "duplicate"},
        {"\n\n[1, 2]", 3, "expected a JSON object"},
        /* Unknown keys, with a hint when a flag's name was used. */
        {"{\n  \"http_port\": 1,\n  \"rate\": 60\n}", 3,
         "unknown key \"rate\" (did you mean \"rate_hz\"?)"},
        {"{\"config\": \"x.json\"}", 1, "unknown key \"config\""},
        {"{\"colour\": 1}", 1, "unknown key \"colour\""},
        /* Wrong types and ranges, at the key's line, even with a decoy inside a nested value. */
        {"{\n  \"origins\": [\"http://a\"],\n  \"rate_hz\": \"fast\"\n}", 3,
         "expected an integer 30..240 for \"rate_hz\", got \"fast\""},
        {"{\"model_path\": \"\\\"rate_hz\\\": 1\",\n\n \"rate_hz\": 7}", 3,
         "expected an integer 30..240 for \"rate_hz\", got 7"},
        {"{\"rate_hz\": 60.5}", 1, "for \"rate_hz\", got 60.5"},
        {"{\"rate_hz\": null}", 1, "for \"rate_hz\", got null"},
        {"{\"http_port\": 65536}", 1, "expected an integer 0..65535 for \"http_port\""},
        {"{\"ws_port\": 0}", 1, "expected an integer 1..65535 for \"ws_port\""},
        {"{\"workers\": 0}", 1, "for \"workers\""},
        {"{\"workers\": 100000}", 1, "(the number of online cores)"},
        {"{\"max_sessions\": -1}", 1, "for \"max_sessions\", got -1"},
        {"{\"max_message_bytes\": 1e9}", 1, "for \"max_message_bytes\""},
        {"{\"max_messages_per_s\": 0}", 1, "a number 0.1..10000 for"},
        {"{\"ping_after_s\": \"20\"}", 1, "for \"ping_after_s\""},
        {"{\"linger_s\": -1}", 1, "for \"linger_s\""},
        {"{\"verbose\": 1}", 1, "expected true or false for \"verbose\""},
        {"{\"bind_address\": \"localhost\"}", 1, "numeric IPv4 or IPv6"},
        {"{\"model_path\": \"\"}", 1, "for \"model_path\""},
        {"{\"model_path\": 3}", 1, "for \"model_path\", got 3"},
        {"{\"node_prefix\": \"a/b\"}", 1, "[A-Za-z0-9_.-]"},
        {"{\"node_prefix\": \"0123456789012345678901234567890123\"}", 1, "for \"node_prefix\""},
        {"{\"token\": \"a b\"}", 1, "visible ASCII"},
        {"{\"origins\": \"http://a\"}", 1, "expected an array of at most 32"},
        {"{\"origins\": [\"http://a\", \"http://b/\"]}", 1,
         "for \"origins\"[1], got \"http://b/\""},
        {"{\"origins\": [\"a.example\"]}", 1, "scheme://host[:port]"},
        {"{\"origins\": [1]}", 1, "for \"origins\"[0]"},
    };
    for (size_t i = 0; i < sizeof(files) / sizeof(files[0]); i++)
        expect_file_refused(files[i].text, files[i].line, files[i].part);

    /* A rule between options broken by the file names both options. */
    struct primd_config c;
    char err[512];
    poison(&c);
    expect_refused(err, "must be greater than --ping-after (ping_after_s) 30",
                   load(&c, err, "--config", write_tmp("{\"ping_after_s\": 30}"), NULL), &c);

    /* A missing file, a folder. */
    expect_refused(err, "/nonexistent/primd.json: No such file or directory",
                   load(&c, err, "--config=/nonexistent/primd.json", NULL), &c);
    expect_refused(err, "/: ", load(&c, err, "--config", "/", NULL), &c);
    expect_refused(err, "--config: expected a path", load(&c, err, "--config=", NULL), &c);
    expect_refused(err, "--config: expected a value", load(&c, err, "--config", NULL), &c);
}

static void
test_bad_flags(void)
{
    struct primd_config c;
    char err[512];
    poison(&c);
#define REFUSED(part, ...) expect_refused(err, part, load(&c, err, __VA_ARGS__, NULL), &c)
    REFUSED("unknown option \"--bogus\"", "--bogus");
    REFUSED("unknown option \"--bogus\"", "--bogus=1");
    REFUSED("unknown option \"-x\"", "-x");
    REFUSED("unexpected argument \"extra\"", "extra");
    REFUSED("unexpected argument \"-\"", "-");
    REFUSED("unexpected argument \"x\"", "--", "x");
    REFUSED("--rate: expected a value", "--rate");
    REFUSED("--rate: expected a value, got the option \"--verbose\"", "--rate", "--verbose");
    REFUSED("--rate: expected an integer 30..240, got \"abc\"", "--rate", "abc");
    REFUSED("--rate: expected an integer 30..240, got \"29\"", "--rate=29");
    REFUSED("--rate: expected an integer 30..240, got \"241\"", "--rate", "241");
    REFUSED("--rate: expected an integer 30..240, got \"60.0\"", "--rate", "60.0");
    REFUSED("--rate: expected an integer 30..240, got \"\"", "--rate=");
    REFUSED("--rate: expected an integer 30..240, got \" 60\"", "--rate", " 60");
    REFUSED("--rate: expected an integer 30..240, got \"60x\"", "--rate", "60x");
    REFUSED("--rate: expected an integer 30..240, got \"99999999999999999999\"", "--rate",
            "99999999999999999999");
    REFUSED("--http-port: expected an integer 0..65535, got \"-1\"", "--http-port", "-1");
    REFUSED("--ws-port: expected an integer 1..65535, got \"0\"", "--ws-port", "0");
    REFUSED("--workers: expected an integer 1..", "--workers", "0");
    REFUSED("--workers: expected an integer 1..", "--workers", "100000");
    REFUSED("--max-sessions: expected an integer 1..100000, got \"-3\"", "--max-sessions", "-3");
    REFUSED("--max-message-bytes: expected an integer 1024..16777216", "--max-message-bytes", "1");
    REFUSED("--max-messages-per-s: expected a number 0.1..10000, got \"nan\"",
            "--max-messages-per-s", "nan");
    REFUSED("--ping-after: expected a number 1..3600, got \"inf\"", "--ping-after=inf");
    REFUSED("--linger: expected a number 0..86400, got \"1e400\"", "--linger", "1e400");
    REFUSED("--bind: expected a numeric IPv4 or IPv6 address", "--bind", "localhost");
    REFUSED("--bind: expected a numeric IPv4 or IPv6 address", "--bind-address=1.2.3");
    REFUSED("--model: expected a path of 1 to 1023 bytes, got \"\"", "--model=");
    REFUSED("--node: expected 1 to 31 characters of [A-Za-z0-9_.-], got \"a b\"", "--node", "a b");
    REFUSED("--node: expected 1 to 31 characters", "--node=");
    REFUSED("--token: expected at most 255 visible ASCII characters", "--token", "a\tb");
    REFUSED("--origin: expected an origin scheme://host[:port]", "--origin", "http://a/");
    REFUSED("--origin: expected an origin scheme://host[:port]", "--origin", "a.example");
    REFUSED("--origin: expected an origin scheme://host[:port]", "--origin", "://a");
    REFUSED("--verbose: expected true or false, got \"maybe\"", "--verbose=maybe");
    REFUSED("--help: takes no value", "--help=1");
    /* The rules between options, on the merged result. */
    REFUSED("--hangup-after (hangup_after_s) 30 must be greater than --ping-after", "--ping-after",
            "30");
    REFUSED("--http-port (http_port) 8081 must differ from --ws-port", "--http-port", "8081");
    REFUSED("--token-backoff-max (token_backoff_max_s) 2 must not be less than --token-backoff "
            "(token_backoff_s) 5",
            "--token-backoff", "5", "--token-backoff-max", "2");
    REFUSED("--token-backoff: expected a number 0..3600, got \"-1\"", "--token-backoff", "-1");
    REFUSED("--max-agents-per-ip: expected an integer 1..10000000, got \"0\"",
            "--max-agents-per-ip", "0");
    REFUSED("--linger-unjoined: expected a number 0..86400, got \"-2\"", "--linger-unjoined", "-2");
    REFUSED("must differ", "--ws-port", "8080");
#undef REFUSED

    /* A long value is shown cut short, the message still one line. */
    char longv[600];
    memset(longv, 'x', sizeof(longv) - 1);
    longv[sizeof(longv) - 1] = '\0';
    expect_refused(err, "xxx...\"", load(&c, err, "--rate", longv, NULL), &c);
    ASSERT(strlen(err) < 200);

    /* Thirty-three origins do not. */
    char *argv[2 + 2 * (PRIMD_MAX_ORIGINS + 1)];
    int argc = 0;
    argv[argc++] = (char *)(uintptr_t) "primd";
    for (int i = 0; i <= PRIMD_MAX_ORIGINS; i++) {
        argv[argc++] = (char *)(uintptr_t) "--origin";
        argv[argc++] = (char *)(uintptr_t) "http://h";
    }
    expect_refused(err, "--origin: at most 32 origins", primd_config_load(&c, argc, argv, err), &c);
}

/* Runs load with stdout sent to a temporary file; returns the status, out holds the text. */
static int
load_capturing(struct primd_config *c, char *out, size_t size, int argc, char **argv)
{
    char err[512];
    const char *path = write_tmp("");
    fflush(stdout);
    int saved = dup(STDOUT_FILENO);
    ASSERT(saved >= 0);
    ASSERT(freopen(path, "w", stdout) != NULL);
    int rc = primd_config_load(c, argc, argv, err);
    fflush(stdout);
    ASSERT(dup2(saved, STDOUT_FILENO) >= 0);
    close(saved);
    FILE *f = fopen(path, "r");
    ASSERT(f != NULL);
    size_t n = fread(out, 1, size - 1, f);
    out[n] = '\0';
    fclose(f);
    return rc;
}

static void
test_help(void)
{
    static char out[16384];
    struct primd_config c;
    char *argv1[] = {(char *)(uintptr_t) "primd", (char *)(uintptr_t) "--help", NULL};
    poison(&c);
    ASSERT_EQ(load_capturing(&c, out, sizeof(out), 2, argv1), 1);
    ASSERT_EQ(c.rate_hz, 12345);
    const char *flags[] = {"--config FILE",
                           "--http-port PORT",
                           "--ws-port PORT",
                           "--bind ADDR",
                           "--model PATH",
                           "--web-root DIR",
                           "--rate HZ",
                           "--workers N",
                           "--node NAME",
                           "--max-message-bytes BYTES",
                           "--max-messages-per-s RATE",
                           "--max-sessions N",
                           "--max-sessions-per-ip N",
                           "--max-agents N",
                           "--max-agents-per-session N",
                           "--max-viewers-per-session N",
                           "--max-connections-per-ip N",
                           "--ping-after SECONDS",
                           "--hangup-after SECONDS",
                           "--linger SECONDS",
                           "--max-dropped-frames N",
                           "--origin ORIGIN",
                           "--token TOKEN",
                           "--verbose",
                           "-h, --help",
                           "[rate_hz]",
                           "default 8080",
                           "[origins]",
                           "Exit status"};
    for (size_t i = 0; i < sizeof(flags) / sizeof(flags[0]); i++)
        ASSERT_CONTAINS(out, flags[i]);

    /* --help wins over bad flags and a bad file, and -h is the same; the value of a flag is
     * not taken for --help. */
    char *argv2[] = {(char *)(uintptr_t) "primd", (char *)(uintptr_t) "--bogus",
                     (char *)(uintptr_t) "--config=/nonexistent", (char *)(uintptr_t) "-h", NULL};
    ASSERT_EQ(load_capturing(&c, out, sizeof(out), 4, argv2), 1);
    ASSERT_CONTAINS(out, "Usage: primd");
    char *argv3[] = {(char *)(uintptr_t) "primd", (char *)(uintptr_t) "--token",
                     (char *)(uintptr_t) "-h", NULL};
    ASSERT_EQ(load_capturing(&c, out, sizeof(out), 3, argv3), 0);
    ASSERT_STR_EQ(c.token, "-h");
    ASSERT_STR_EQ(out, "");
}

static void
test_json(void)
{
    struct primd_config c;
    char err[512];
    const char *path = write_tmp("{\"rate_hz\": 75, \"origins\": [\"http://q.example\"]}");
    int rc = load(&c, err, "--config", path, "--max-messages-per-s", "12.25", "--token", "hush",
                  "--node", "n9", "--verbose", NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    char *text = primd_config_json(&c);
    ASSERT(text != NULL);
    ASSERT(strchr(text, '\n') == NULL);
    ASSERT(strstr(text, "hush") == NULL);
    json_error_t jerr;
    json_t *root = json_loads(text, 0, &jerr);
    if (root == NULL)
        FAIL("%s: %s", text, jerr.text);
    ASSERT(json_is_object(root));
    ASSERT_STR_EQ(json_string_value(json_object_get(root, "config_path")), path);
    ASSERT_EQ(json_integer_value(json_object_get(root, "http_port")), 8080);
    ASSERT_EQ(json_integer_value(json_object_get(root, "ws_port")), 8081);
    ASSERT_STR_EQ(json_string_value(json_object_get(root, "bind_address")), c.bind_address);
    ASSERT_STR_EQ(json_string_value(json_object_get(root, "model_path")), c.model_path);
    ASSERT_STR_EQ(json_string_value(json_object_get(root, "web_root")), c.web_root);
    ASSERT_EQ(json_integer_value(json_object_get(root, "rate_hz")), 75);
    ASSERT_EQ(json_integer_value(json_object_get(root, "workers")), c.workers);
    ASSERT_STR_EQ(json_string_value(json_object_get(root, "node_prefix")), "n9");
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_message_bytes")), 65536);
    ASSERT(json_is_real(json_object_get(root, "max_messages_per_s")));
    ASSERT_NEAR(json_real_value(json_object_get(root, "max_messages_per_s")), 12.25, 0);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_sessions")), 256);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_sessions_per_ip")), 16);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_agents")), 10000);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_agents_per_ip")), 2000);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_agents_per_session")), 1000);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_viewers_per_session")), 16);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_connections_per_ip")), 32);
    ASSERT_NEAR(json_real_value(json_object_get(root, "ping_after_s")), 20, 0);
    ASSERT_NEAR(json_real_value(json_object_get(root, "hangup_after_s")), 30, 0);
    ASSERT_NEAR(json_real_value(json_object_get(root, "linger_s")), 60, 0);
    ASSERT_NEAR(json_real_value(json_object_get(root, "linger_unjoined_s")), 10, 0);
    ASSERT_EQ(json_integer_value(json_object_get(root, "max_dropped_frames")), 600);
    json_t *origins = json_object_get(root, "origins");
    ASSERT(json_is_array(origins) && json_array_size(origins) == 1);
    ASSERT_STR_EQ(json_string_value(json_array_get(origins, 0)), "http://q.example");
    ASSERT(json_is_true(json_object_get(root, "token_set")));
    ASSERT(json_object_get(root, "token") == NULL);
    ASSERT(json_is_true(json_object_get(root, "verbose")));
    ASSERT_NEAR(json_real_value(json_object_get(root, "token_backoff_s")), 1, 0);
    ASSERT_NEAR(json_real_value(json_object_get(root, "token_backoff_max_s")), 300, 0);
    ASSERT_EQ(json_object_size(root), 28);

    /* Without the two informational keys, the dump is a config file giving the same dump. */
    json_object_del(root, "config_path");
    json_object_del(root, "token_set");
    char *file_text = json_dumps(root, JSON_INDENT(2));
    ASSERT(file_text != NULL);
    const char *again = write_tmp(file_text);
    struct primd_config d;
    rc = load(&d, err, "--config", again, "--token", "hush", NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    snprintf(c.config_path, sizeof(c.config_path), "%s", again);
    char *a = primd_config_json(&c), *b = primd_config_json(&d);
    ASSERT_STR_EQ(a, b);
    free(a);
    free(b);
    free(file_text);
    json_decref(root);
    free(text);

    /* No file, no token. */
    primd_config_defaults(&c);
    text = primd_config_json(&c);
    root = json_loads(text, 0, &jerr);
    ASSERT(root != NULL);
    ASSERT(json_is_null(json_object_get(root, "config_path")));
    ASSERT(json_is_false(json_object_get(root, "token_set")));
    ASSERT_EQ(json_array_size(json_object_get(root, "origins")), 0);
    json_decref(root);
    free(text);

    /* A path that is not UTF-8 still gives valid JSON. */
    snprintf(c.model_path, sizeof(c.model_path), "/m\xff\xfe.json");
    text = primd_config_json(&c);
    ASSERT(text != NULL);
    root = json_loads(text, 0, &jerr);
    ASSERT(root != NULL);
    ASSERT_STR_EQ(json_string_value(json_object_get(root, "model_path")), "/m??.json");
    json_decref(root);
    free(text);
}

/* The example file in daemon/primd.md names every key the dump has and loads as it stands. */
static void
test_manual_example(void)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/daemon/primd.md", PRIM_SOURCE_ROOT);
    FILE *f = fopen(path, "r");
    ASSERT(f != NULL);
    static char manual[1 << 17];
    size_t n = fread(manual, 1, sizeof(manual) - 1, f);
    fclose(f);
    manual[n] = '\0';
    char *start = strstr(manual, "```json\n"), *end = start ? strstr(start, "\n```") : NULL;
    ASSERT(start != NULL && end != NULL);
    start += strlen("```json\n");
    *end = '\0';
    json_error_t jerr;
    json_t *example = json_loads(start, 0, &jerr);
    if (example == NULL)
        FAIL("%s: the example: %s", path, jerr.text);

    struct primd_config c;
    char err[512];
    int rc = load(&c, err, "--config", write_tmp(start), NULL);
    if (rc != 0)
        FAIL("load: %s", err);
    char *text = primd_config_json(&c);
    json_t *dump = json_loads(text, 0, NULL);
    ASSERT(dump != NULL);
    json_object_del(dump, "config_path"); /* informational, not file keys */
    json_object_del(dump, "token_set");
    const char *key;
    json_t *value;
    json_object_foreach(dump, key, value)
    {
        if (json_object_get(example, key) == NULL)
            FAIL("%s: the example has no \"%s\"", path, key);
    }
    ASSERT(json_object_get(example, "token") != NULL);
    ASSERT_EQ(json_object_size(example), json_object_size(dump) + 1);
    json_decref(dump);
    json_decref(example);
    free(text);
}

int
main(void)
{
    atexit(remove_tmp);
    RUN(test_defaults);
    RUN(test_flags);
    RUN(test_file_then_flags);
    RUN(test_bad_file);
    RUN(test_bad_flags);
    RUN(test_help);
    RUN(test_json);
    RUN(test_manual_example);
    return 0;
}
