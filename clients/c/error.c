/* SPDX-License-Identifier: MIT */
/*
 * error.c - the library's words: status codes as text, the sentence of a failure, action
 * names, and the version. Pure functions, any thread.
 */
#include <stdarg.h>
#include <stdio.h>

#include "private.h"

const char *
prim_client_strerror(int status)
{
    switch (status) {
    case PRIM_CLIENT_OK:
        return "success";
    case PRIM_CLIENT_ENOMEM:
        return "out of memory";
    case PRIM_CLIENT_EINVAL:
        return "invalid argument";
    case PRIM_CLIENT_ECONNECT:
        return "cannot connect to the server";
    case PRIM_CLIENT_EPROTO:
        return "the server broke the protocol";
    case PRIM_CLIENT_ECLOSED:
        return "the connection is closed";
    case PRIM_CLIENT_ETIMEDOUT:
        return "timed out";
    case PRIM_CLIENT_EREFUSED:
        return "the server refused the hello";
    case PRIM_CLIENT_ESTATE:
        return "not joined to a session yet";
    default:
        return "unknown status";
    }
}

const char *
prim_client_version(void)
{
    return PRIM_CLIENT_VERSION;
}

const char *
prim_client_action_name(int action)
{
    static const char *const names[] = {"stand", "start", "step", "adapt", "reach"};
    if (action < 0 || action >= (int)(sizeof(names) / sizeof(names[0])))
        return NULL;
    return names[action];
}

int
prim_client__fail(struct prim_client_error *err, int status, const char *fmt, ...)
{
    if (err == NULL)
        return status;
    err->status = status;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->text, sizeof(err->text), fmt, ap);
    va_end(ap);
    return status;
}
