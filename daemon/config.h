/* SPDX-License-Identifier: MIT */
/*
 * config.h - primd's configuration: built-in defaults, then a JSON file (--config), then the
 * command-line flags, each layer overriding the one before. Every option is both a flag and a
 * key of the file (daemon/primd.md lists them all with their defaults and ranges). A loaded
 * struct primd_config is plain data, valid in every field (ranges checked, strings
 * NUL-terminated), and is not changed after startup; any thread may read it without locks.
 * Parsing runs on the main thread before any other thread exists.
 */
#ifndef PRIMD_CONFIG_H
#define PRIMD_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#define PRIMD_MAX_ORIGINS 32

/* Ranges, inclusive; the manual quotes the same numbers. */
#define PRIMD_RATE_MIN 30
#define PRIMD_RATE_MAX 240

struct primd_config {
    char config_path[1024];         /* --config; "" = no file */
    int http_port;                  /* 0..65535, 0 = no HTTP server; != ws_port */
    int ws_port;                    /* 1..65535 */
    char bind_address[64];          /* numeric IPv4 or IPv6 address; "::" = every address */
    char model_path[1024];          /* never empty */
    char web_root[1024];            /* the preview client's folder; never empty */
    int rate_hz;                    /* Hz, PRIMD_RATE_MIN..PRIMD_RATE_MAX */
    int workers;                    /* simulation threads, 1..online cores */
    char node_prefix[32];           /* session id prefix, 1..31 of [A-Za-z0-9_.-] */
    size_t max_message_bytes;       /* bytes, largest inbound WebSocket message */
    double max_messages_per_s;      /* per connection, token bucket of burst 2x this */
    size_t max_sessions;            /* live sessions in the daemon */
    size_t max_sessions_per_ip;     /* live sessions created from one address, lingering ones too */
    size_t max_agents;              /* agents of all sessions together */
    size_t max_agents_per_ip;       /* agents in the sessions created from one address */
    size_t max_agents_per_session;  /* agents spawned in one session */
    size_t max_viewers_per_session; /* connections watching one session */
    size_t max_connections_per_ip;  /* per listening port (HTTP and WebSocket separately) */
    double ping_after_s;            /* s of silence before the server pings, > 0 */
    double hangup_after_s;          /* s of silence before the server hangs up, > ping_after_s */
    double linger_s;                /* s a session lives on after its last viewer left, >= 0 */
    double linger_unjoined_s;       /* the same for one nobody joined since its creator, >= 0 */
    size_t max_dropped_frames;      /* frames a viewer may lose in a row before it is dropped */
    char origins[PRIMD_MAX_ORIGINS]
                [256]; /* exact-match Origin allow-list, "scheme://host[:port]" or "*" */
    size_t n_origins;  /* 0 = the HTTP port's own pages (access.h) */
    char token[256];   /* bearer token, visible ASCII; "" = none required */
    double token_backoff_s;     /* s an address is refused after a wrong token, doubling, >= 0 */
    double token_backoff_max_s; /* s of that refusal at most, >= token_backoff_s */
    bool verbose;      /* log every request and connection, not only errors */
};

/*
 * Fills c with the built-in defaults. The model is $PRIM_MODEL when set and non-empty, else
 * PRIMD_DATA_DIR/default.json if that file exists, else PRIMD_SOURCE_MODEL (the source tree's
 * models/default.json). The web root is PRIMD_DATA_DIR/web if that folder exists, else
 * PRIMD_SOURCE_WEB (the source tree's web/dist). The build passes the three paths;
 * PRIMD_DATA_DIR defaults to /usr/share/prim. workers defaults to 2, or 1 on a single core.
 */
void primd_config_defaults(struct primd_config *c);

/*
 * Loads the configuration from argv (argv[0] is the program name and is skipped): defaults,
 * then the file named by --config (found by a first pass over argv, wherever it stands), then
 * every other flag in order (a later flag overrides an earlier one; the first --origin replaces
 * the file's list, later ones append). Flags are "--name VALUE" or "--name=VALUE"; a separate
 * VALUE that starts with "--" is taken as a missing value (write --name=--x to mean it).
 *
 * Returns 0 with *c written; 1 after --help (or -h) printed the usage to stdout, c untouched;
 * -1 on an unknown flag, a missing or bad value, an unreadable or malformed file, an unknown
 * key or a value of the wrong type or out of range, with c untouched and err holding one line
 * without a newline that names the flag ("--rate: expected an integer 30..240, got \"7\"") or
 * the file and line ("primd.json:3: expected an integer 30..240 for \"rate_hz\"").
 * c and err are borrowed; argv is only read.
 */
int primd_config_load(struct primd_config *c, int argc, char **argv, char err[512]);

/*
 * Applies the JSON object text[0..len) (the --config file format) on top of *c, as
 * primd_config_load does with the file; name is what error messages call it. Returns 0, or -1
 * with err written and c untouched. The fuzz target's entry point; len need not end in NUL.
 */
int primd_config_parse(struct primd_config *c, const char *text, size_t len, const char *name,
                       char err[512]);

/* Writes the usage text, every flag with its default, to out. */
void primd_config_usage(FILE *out);

/*
 * The effective configuration as one line of compact JSON, keys as in the file, plus
 * "config_path" (null without a file). The token is never shown: "token_set" (a boolean)
 * stands in for it, so the text is safe for logs and HTTP. Malloc'd, the caller frees it with
 * free(); NULL when out of memory.
 */
char *primd_config_json(const struct primd_config *c);

#endif /* PRIMD_CONFIG_H */
