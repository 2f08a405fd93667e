/* SPDX-License-Identifier: MIT */
/*
 * access.c - the Origin and Host checks (access.h), shared by http.c and ws.c.
 *
 * A page on any site can open a WebSocket to primd (browsers send its Origin, and leave the
 * refusal to the server), and a site whose name it points at 127.0.0.1 after loading (DNS
 * rebinding) can read primd's HTTP answers as its own. So a handshake's Origin must be one the
 * operator allowed, by default only primd's own pages; and a request's Host must be a name
 * primd is known by, never the attacker's.
 */
#include <arpa/inet.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "access.h"

static bool
wildcard(const char *address)
{
    return strcmp(address, "0.0.0.0") == 0 || strcmp(address, "::") == 0;
}

size_t
primd_access_default_origins(const struct primd_config *cfg, char out[PRIMD_DEFAULT_ORIGINS][80])
{
    if (cfg->http_port == 0)
        return 0;
    size_t n = 0;
    snprintf(out[n++], 80, "http://localhost:%d", cfg->http_port);
    snprintf(out[n++], 80, "http://127.0.0.1:%d", cfg->http_port);
    snprintf(out[n++], 80, "http://[::1]:%d", cfg->http_port);
    const char *b = cfg->bind_address;
    if (!wildcard(b) && strcmp(b, "127.0.0.1") != 0 && strcmp(b, "::1") != 0)
        snprintf(out[n++], 80, strchr(b, ':') != NULL ? "http://[%s]:%d" : "http://%s:%d", b,
                 cfg->http_port);
    return n;
}

bool
primd_access_origin(const struct primd_config *cfg, const char *origin)
{
    if (origin == NULL)
        return cfg->n_origins == 0;
    if (cfg->n_origins > 0) {
        for (size_t i = 0; i < cfg->n_origins; i++)
            if (strcmp(cfg->origins[i], "*") == 0 || strcmp(cfg->origins[i], origin) == 0)
                return true;
        return false;
    }
    char own[PRIMD_DEFAULT_ORIGINS][80];
    size_t n = primd_access_default_origins(cfg, own);
    for (size_t i = 0; i < n; i++)
        if (strcmp(own[i], origin) == 0)
            return true;
    return false;
}

/* Whether name[0..len) is the host of one of the --origin entries ("scheme://host[:port]"). */
static bool
origin_host(const struct primd_config *cfg, const char *name, size_t len)
{
    for (size_t i = 0; i < cfg->n_origins; i++) {
        const char *h = strstr(cfg->origins[i], "://");
        if (h == NULL)
            continue;
        h += 3;
        size_t hl = h[0] == '[' ? strcspn(h, "]") + 1 : strcspn(h, ":");
        if (hl == len && strncasecmp(h, name, len) == 0)
            return true;
    }
    return false;
}

bool
primd_access_host(const struct primd_config *cfg, const char *host)
{
    if (host == NULL)
        return true;
    char name[64];
    size_t len;
    if (host[0] == '[') {
        len = strcspn(host + 1, "]") + 2; /* with its brackets, as origins write it */
        if (host[len - 1] != ']')
            return false;
    } else {
        len = strcspn(host, ":");
    }
    if (len == 0 || len >= sizeof(name) || (host[len] != '\0' && host[len] != ':'))
        return false;
    memcpy(name, host, len);
    name[len] = '\0';
    if (strcasecmp(name, "localhost") == 0 || origin_host(cfg, name, len))
        return true;
    unsigned char addr[16];
    if (name[0] == '[') {
        name[len - 1] = '\0';
        return inet_pton(AF_INET6, name + 1, addr) == 1;
    }
    return inet_pton(AF_INET, name, addr) == 1;
}
