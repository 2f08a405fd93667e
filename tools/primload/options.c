/* SPDX-License-Identifier: MIT */
/*
 * options.c - primload's command line: `primload [--url URL] [--sessions N] [--agents M]
 * [--seconds S] [--format json|binary] [--pid PID] [--seed N] [--height H] [--msg-rate R]
 * [--threads T] [--rate HZ]`, each option also as --name=value. A bad one is said as
 * "primload: --name: expected ..., got '...'", and is exit status 2.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "primload.h"

static void
usage(FILE *to)
{
    fprintf(to, "Usage: primload [--url ws://HOST:PORT/PATH] [--sessions N] [--agents M]\n"
                "                [--seconds S] [--format json|binary] [--pid PID] [--seed N]\n"
                "                [--height H] [--msg-rate R] [--threads T] [--rate HZ]\n"
                "Loads primd with N sessions of M walking agents and reports, as JSON on stdout,\n"
                "the frames received, the seq gaps and the intervals between frames.\n"
                "  --url URL       WebSocket stream, default ws://127.0.0.1:8081/v1/stream\n"
                "  --sessions N    connections, each its own session, default 10\n"
                "  --agents M      agents per session, default 10\n"
                "  --seconds S     measurement window once every agent walks, default 10\n"
                "  --format F      frames as json or binary, default binary\n"
                "  --pid PID       primd's process: its CPU and memory go in the report\n"
                "  --seed N        random seed, default from the clock\n"
                "  --height H      goal height, metres, default 0.27\n"
                "  --msg-rate R    requests a second per connection (bursts of 2R), default 40\n"
                "  --threads T     client threads the connections are split over, 1..16 (at most\n"
                "                  N), default 2, or the number of online CPUs if fewer\n"
                "  --rate HZ       the sessions' tick rate, 30..240, default the server's\n"
                "Exit status: 0 ok, 1 connection failure, 2 bad arguments.\n");
}

static bool
parse_u64(const char *s, uint64_t lo, uint64_t hi, uint64_t *out)
{
    if (s[0] < '0' || s[0] > '9')
        return false;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno != 0 || *end != '\0' || v < lo || v > hi)
        return false;
    *out = v;
    return true;
}

static bool
parse_number(const char *s, double lo, double hi, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !isfinite(v) || v < lo || v > hi)
        return false;
    *out = v;
    return true;
}

static bool
parse_url(struct load_options *opt)
{
    static const char prefix[] = "ws://";
    if (strncmp(opt->url, prefix, sizeof(prefix) - 1) != 0)
        return false;
    const char *host = opt->url + sizeof(prefix) - 1;
    const char *slash = strchr(host, '/');
    const char *hend = slash != NULL ? slash : host + strlen(host);
    const char *colon = memchr(host, ':', (size_t)(hend - host));
    const char *nend = colon != NULL ? colon : hend;
    if (nend == host || (size_t)(nend - host) >= sizeof(opt->host))
        return false;
    memcpy(opt->host, host, (size_t)(nend - host));
    opt->host[nend - host] = '\0';
    opt->port = 80;
    if (colon != NULL) {
        char port[8];
        size_t n = (size_t)(hend - colon - 1);
        uint64_t v;
        if (n == 0 || n >= sizeof(port))
            return false;
        memcpy(port, colon + 1, n);
        port[n] = '\0';
        if (!parse_u64(port, 1, 65535, &v))
            return false;
        opt->port = (int)v;
    }
    int n = snprintf(opt->path, sizeof(opt->path), "%s", slash != NULL ? slash : "/");
    return n > 0 && (size_t)n < sizeof(opt->path);
}

int
primload_options_parse(int argc, char **argv, struct load_options *opt)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    *opt = (struct load_options){
        .url = "ws://127.0.0.1:8081/v1/stream",
        .sessions = 10,
        .agents = 10,
        .seconds = 10.0,
        .format = LOAD_BINARY,
        .seed = (((uint64_t)ts.tv_sec * 1000000007u) ^ (uint64_t)ts.tv_nsec ^ (uint64_t)getpid()) &
                INT64_MAX,
        .height_m = 0.27,
        .msg_rate_per_s = 40.0,
        .threads = 0, /* the default, once the CPUs are known */
    };
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0) {
            usage(stdout);
            return -1;
        }
        char name[32];
        const char *value;
        const char *eq = strchr(arg, '=');
        if (strncmp(arg, "--", 2) != 0 || (eq != NULL && (size_t)(eq - arg) >= sizeof(name)) ||
            (eq == NULL && strlen(arg) >= sizeof(name))) {
            fprintf(stderr, "primload: unexpected argument '%s'; expected an option (--help)\n",
                    arg);
            return 2;
        }
        if (eq != NULL) {
            memcpy(name, arg, (size_t)(eq - arg));
            name[eq - arg] = '\0';
            value = eq + 1;
        } else {
            snprintf(name, sizeof(name), "%s", arg);
            if (i + 1 >= argc) {
                fprintf(stderr, "primload: %s: expected a value after it\n", name);
                return 2;
            }
            value = argv[++i];
        }
        uint64_t u;
        bool ok = true;
        const char *expected = NULL;
        if (strcmp(name, "--url") == 0) {
            opt->url = value;
            ok = parse_url(opt);
            expected = "a URL ws://HOST[:PORT][/PATH]";
        } else if (strcmp(name, "--sessions") == 0) {
            ok = parse_u64(value, 1, 100000, &u);
            opt->sessions = (size_t)u;
            expected = "an integer 1..100000";
        } else if (strcmp(name, "--agents") == 0) {
            ok = parse_u64(value, 0, 100000, &u);
            opt->agents = (size_t)u;
            expected = "an integer 0..100000";
        } else if (strcmp(name, "--seconds") == 0) {
            ok = parse_number(value, 0.1, 86400.0, &opt->seconds);
            expected = "a number of seconds 0.1..86400";
        } else if (strcmp(name, "--format") == 0) {
            ok = strcmp(value, "json") == 0 || strcmp(value, "binary") == 0;
            opt->format = strcmp(value, "json") == 0 ? LOAD_JSON : LOAD_BINARY;
            expected = "json or binary";
        } else if (strcmp(name, "--pid") == 0) {
            ok = parse_u64(value, 1, 4194304, &u);
            opt->pid = (long)u;
            expected = "a process id 1..4194304";
        } else if (strcmp(name, "--seed") == 0) {
            ok = parse_u64(value, 0, INT64_MAX, &opt->seed); /* JSON integers are signed */
            expected = "an integer 0..9223372036854775807";
        } else if (strcmp(name, "--height") == 0) {
            ok = parse_number(value, -1000.0, 1000.0, &opt->height_m);
            expected = "a height in metres, -1000..1000";
        } else if (strcmp(name, "--msg-rate") == 0) {
            ok = parse_number(value, 0.1, 10000.0, &opt->msg_rate_per_s);
            expected = "a number of requests a second 0.1..10000";
        } else if (strcmp(name, "--rate") == 0) {
            ok = parse_number(value, 30.0, 240.0, &opt->rate_hz);
            expected = "a rate in Hz, 30..240";
        } else if (strcmp(name, "--threads") == 0) {
            ok = parse_u64(value, 1, THREADS_MAX, &u);
            opt->threads = (size_t)u;
            expected = "an integer 1..16";
        } else {
            fprintf(stderr,
                    "primload: unknown option '%s'; expected one of --url, --sessions, --agents, "
                    "--seconds, --format, --pid, --seed, --height, --msg-rate, --threads, --rate\n",
                    name);
            return 2;
        }
        if (!ok) {
            fprintf(stderr, "primload: %s: expected %s, got '%s'\n", name, expected, value);
            return 2;
        }
    }
    if (!parse_url(opt)) { /* the default */
        fprintf(stderr, "primload: --url: expected a URL ws://HOST[:PORT][/PATH]\n");
        return 2;
    }
    if (opt->threads == 0) {
        long cpus = sysconf(_SC_NPROCESSORS_ONLN);
        opt->threads = cpus >= 1 && cpus < 2 ? (size_t)cpus : 2;
    }
    if (opt->threads > opt->sessions)
        opt->threads = opt->sessions;
    if (opt->pid > 0 && !primload_proc_sample(opt->pid).ok) {
        fprintf(stderr, "primload: --pid %ld: expected a running process (cannot read /proc/%ld)\n",
                opt->pid, opt->pid);
        return 2;
    }
    return 0;
}
