/* SPDX-License-Identifier: MIT */
/*
 * test-primload-options.c - primload's command line (tools/primload/options.c): the defaults
 * its usage states; --name value and --name=value alike; a ws:// URL cut into host, port
 * (80 without one) and path ("/" without one); each option's range, its ends taken and a step
 * beyond refused with exit status 2 and a line naming the option, what it expected and what it
 * got; --threads no more than the sessions; --help the usage on stdout and -1.
 */
#include <stdint.h>
#include <unistd.h>

#include "harness.h"
#include "primload.h"

#define ARG(s) ((char *)(uintptr_t)(s))
#define ARGS_MAX 32

static struct load_options opt;
static char said[1024]; /* what the last parse printed on stderr */

/* primload_options_parse of "primload" and the NULL-terminated words after it. */
static int
parse_words(const char *const *words)
{
    char *argv[ARGS_MAX + 1] = {ARG("primload")};
    int argc = 1;
    for (; words[argc - 1] != NULL; argc++) {
        ASSERT(argc < ARGS_MAX);
        argv[argc] = ARG(words[argc - 1]);
    }
    prim_test_capture_begin(stderr);
    int rc = primload_options_parse(argc, argv, &opt);
    snprintf(said, sizeof(said), "%s", prim_test_capture_end(stderr));
    return rc;
}

#define PARSE(...) parse_words((const char *const[]){__VA_ARGS__, NULL})

/* The line a refused value gets. */
static void
expect_refused(const char *option, const char *value, const char *expected)
{
    int rc = PARSE(option, value);
    if (rc != 2)
        FAIL("%s '%s': status %d, expected 2", option, value, rc);
    char want[512];
    snprintf(want, sizeof(want), "primload: %s: expected %s, got '%s'\n", option, expected, value);
    ASSERT_STR_EQ(said, want);
}

static void
test_defaults(void)
{
    ASSERT_EQ(parse_words((const char *const[]){NULL}), 0);
    ASSERT_STR_EQ(said, "");
    ASSERT_STR_EQ(opt.url, "ws://127.0.0.1:8081/v1/stream");
    ASSERT_STR_EQ(opt.host, "127.0.0.1");
    ASSERT_EQ(opt.port, 8081);
    ASSERT_STR_EQ(opt.path, "/v1/stream");
    ASSERT_EQ(opt.sessions, 10);
    ASSERT_EQ(opt.agents, 10);
    ASSERT_NEAR(opt.seconds, 10.0, 0.0);
    ASSERT_EQ(opt.format, LOAD_BINARY);
    ASSERT_EQ(opt.pid, 0);
    ASSERT(opt.seed <= INT64_MAX);
    ASSERT_NEAR(opt.height_m, 0.27, 0.0);
    ASSERT_NEAR(opt.msg_rate_per_s, 40.0, 0.0);
    ASSERT(opt.threads >= 1 && opt.threads <= 2);
    ASSERT_NEAR(opt.rate_hz, 0.0, 0.0);
}

static void
test_values(void)
{
    ASSERT_EQ(PARSE("--sessions", "100000", "--agents=0", "--seconds", "0.1", "--format=json",
                    "--seed", "9223372036854775807", "--height", "-1000", "--msg-rate", "10000",
                    "--rate", "240", "--threads", "16"),
              0);
    ASSERT_EQ(opt.sessions, 100000);
    ASSERT_EQ(opt.agents, 0);
    ASSERT_NEAR(opt.seconds, 0.1, 0.0);
    ASSERT_EQ(opt.format, LOAD_JSON);
    ASSERT(opt.seed == INT64_MAX);
    ASSERT_NEAR(opt.height_m, -1000.0, 0.0);
    ASSERT_NEAR(opt.msg_rate_per_s, 10000.0, 0.0);
    ASSERT_NEAR(opt.rate_hz, 240.0, 0.0);
    ASSERT_EQ(opt.threads, 16);

    /* No more threads than connections. */
    ASSERT_EQ(PARSE("--sessions", "3", "--threads", "4"), 0);
    ASSERT_EQ(opt.threads, 3);

    /* A process that runs: this one. */
    char pid[32];
    snprintf(pid, sizeof(pid), "%ld", (long)getpid());
    ASSERT_EQ(PARSE("--pid", pid), 0);
    ASSERT_EQ(opt.pid, getpid());
}

static void
test_url(void)
{
    ASSERT_EQ(PARSE("--url", "ws://example.org"), 0);
    ASSERT_STR_EQ(opt.host, "example.org");
    ASSERT_EQ(opt.port, 80);
    ASSERT_STR_EQ(opt.path, "/");
    ASSERT_EQ(PARSE("--url=ws://h:1/a/b?c"), 0);
    ASSERT_STR_EQ(opt.host, "h");
    ASSERT_EQ(opt.port, 1);
    ASSERT_STR_EQ(opt.path, "/a/b?c");

    const char *bad[] = {"http://h/", "ws://",        "ws:///x",    "ws://:80/",      "ws://h:/",
                         "ws://h:0",  "ws://h:65536", "ws://h:80a", "ws://h:1234567/"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
        expect_refused("--url", bad[i], "a URL ws://HOST[:PORT][/PATH]");
}

static void
test_ranges(void)
{
    expect_refused("--sessions", "0", "an integer 1..100000");
    expect_refused("--sessions", "100001", "an integer 1..100000");
    expect_refused("--sessions", "+5", "an integer 1..100000");
    expect_refused("--sessions", "-1", "an integer 1..100000");
    expect_refused("--sessions", "5 ", "an integer 1..100000");
    expect_refused("--agents", "100001", "an integer 0..100000");
    expect_refused("--seconds", "0.09", "a number of seconds 0.1..86400");
    expect_refused("--seconds", "nan", "a number of seconds 0.1..86400");
    expect_refused("--seconds", "1e400", "a number of seconds 0.1..86400");
    expect_refused("--format", "xml", "json or binary");
    expect_refused("--pid", "0", "a process id 1..4194304");
    expect_refused("--seed", "9223372036854775808", "an integer 0..9223372036854775807");
    expect_refused("--height", "1000.5", "a height in metres, -1000..1000");
    expect_refused("--height", "1e-400", "a height in metres, -1000..1000"); /* underflows */
    expect_refused("--msg-rate", "0", "a number of requests a second 0.1..10000");
    expect_refused("--rate", "29.9", "a rate in Hz, 30..240");
    expect_refused("--threads", "17", "an integer 1..16");
    expect_refused("--threads", "0", "an integer 1..16");
}

static void
test_usage(void)
{
    ASSERT_EQ(PARSE("--sessions"), 2);
    ASSERT_STR_EQ(said, "primload: --sessions: expected a value after it\n");
    ASSERT_EQ(PARSE("plain"), 2);
    ASSERT_STR_EQ(said, "primload: unexpected argument 'plain'; expected an option (--help)\n");
    ASSERT_EQ(PARSE("--a-name-longer-than-the-longest-option=1"), 2);
    ASSERT_STR_EQ(said, "primload: unexpected argument '--a-name-longer-than-the-longest-"
                        "option=1'; expected an option (--help)\n");
    ASSERT_EQ(PARSE("--bogus", "1"), 2);
    ASSERT_STR_EQ(said, "primload: unknown option '--bogus'; expected one of --url, --sessions, "
                        "--agents, --seconds, --format, --pid, --seed, --height, --msg-rate, "
                        "--threads, --rate\n");

    /* The arguments are taken in order: --help after good ones is the usage on stdout, and
     * nothing on stderr. */
    char *argv[] = {ARG("primload"), ARG("--sessions"), ARG("5"), ARG("-h"), ARG("--bogus")};
    prim_test_capture_begin(stdout);
    int rc = primload_options_parse(5, argv, &opt);
    const char *usage = prim_test_capture_end(stdout);
    ASSERT_EQ(rc, -1);
    const char *first = "Usage: primload [--url ws://HOST:PORT/PATH] [--sessions N]";
    ASSERT(strncmp(usage, first, strlen(first)) == 0);
    ASSERT(strstr(usage, "Exit status: 0 ok, 1 connection failure, 2 bad arguments.\n") != NULL);
}

int
main(void)
{
    RUN(test_defaults);
    RUN(test_values);
    RUN(test_url);
    RUN(test_ranges);
    RUN(test_usage);
    return 0;
}
