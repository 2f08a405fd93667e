/* SPDX-License-Identifier: MIT */
/*
 * command.c - the commands a client sends (proto/README.md, "Client to server"): their
 * arguments checked, a req given to each (counting up from hello's 1), the JSON made by
 * message.c, and the message queued by client.c.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "private.h"

bool
prim_client__is_id(const char *s)
{
    size_t n = s != NULL ? strlen(s) : 0;
    return n >= 1 && n <= PRIM_CLIENT_ID_MAX &&
           strspn(s, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.-") == n;
}

/* Whether call may send now: joined, and no bye sent. */
static int
check_state(const struct prim_client *client, const char *call, struct prim_client_error *err)
{
    if (client == NULL)
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "%s: client is NULL", call);
    if (client->state == PRIM_CLIENT_CLOSED || client->bye_queued)
        return prim_client__fail(err, PRIM_CLIENT_ECLOSED, "%s: the connection is %s", call,
                                 client->bye_queued ? "saying bye" : "closed");
    if (client->state != PRIM_CLIENT_JOINED)
        return prim_client__fail(err, PRIM_CLIENT_ESTATE,
                                 "%s: not joined yet: commands wait for the welcome", call);
    return 0;
}

static int
check_id(const char *id, const char *call, struct prim_client_error *err)
{
    if (!prim_client__is_id(id))
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected an agent id of 1 to 64 of [A-Za-z0-9_.-]", call);
    return 0;
}

/* Queues text (taking it) as the request numbered req. */
static int
send_text(struct prim_client *client, char *text, uint64_t req, uint64_t *req_out, const char *call,
          struct prim_client_error *err)
{
    if (text == NULL)
        return prim_client__fail(err, PRIM_CLIENT_ENOMEM, "%s: out of memory", call);
    int rc = prim_client__queue_text(client, text, strlen(text), NULL);
    free(text);
    if (rc < 0)
        return prim_client__fail(err, rc, "%s: cannot queue the message: %s", call,
                                 prim_client_strerror(rc));
    client->next_req++;
    if (req_out != NULL)
        *req_out = req;
    return 0;
}

int
prim_client_spawn(struct prim_client *client, const char *id, double x_m, double z_m,
                  double heading_rad, uint64_t *req, struct prim_client_error *err)
{
    const char *call = "prim_client_spawn";
    int rc = check_state(client, call, err);
    if (rc == 0)
        rc = check_id(id, call, err);
    if (rc < 0)
        return rc;
    if (!isfinite(x_m) || !isfinite(z_m) || !isfinite(heading_rad))
        return prim_client__fail(err, PRIM_CLIENT_EINVAL,
                                 "%s: expected a finite position and heading", call);
    return send_text(client, prim_client__encode_spawn(id, x_m, z_m, heading_rad, client->next_req),
                     client->next_req, req, call, err);
}

int
prim_client_goal(struct prim_client *client, const char *id, double x_m, double y_m, double z_m,
                 uint64_t *req, struct prim_client_error *err)
{
    const char *call = "prim_client_goal";
    int rc = check_state(client, call, err);
    if (rc == 0)
        rc = check_id(id, call, err);
    if (rc < 0)
        return rc;
    if (!isfinite(x_m) || !isfinite(y_m) || !isfinite(z_m))
        return prim_client__fail(err, PRIM_CLIENT_EINVAL, "%s: expected a finite target", call);
    return send_text(client, prim_client__encode_goal(id, x_m, y_m, z_m, client->next_req),
                     client->next_req, req, call, err);
}

/* stop and despawn: a type and an id. */
static int
send_command(struct prim_client *client, const char *type, const char *id, uint64_t *req,
             const char *call, struct prim_client_error *err)
{
    int rc = check_state(client, call, err);
    if (rc == 0)
        rc = check_id(id, call, err);
    if (rc < 0)
        return rc;
    return send_text(client, prim_client__encode_command(type, id, client->next_req),
                     client->next_req, req, call, err);
}

int
prim_client_stop(struct prim_client *client, const char *id, uint64_t *req,
                 struct prim_client_error *err)
{
    return send_command(client, "stop", id, req, "prim_client_stop", err);
}

int
prim_client_despawn(struct prim_client *client, const char *id, uint64_t *req,
                    struct prim_client_error *err)
{
    return send_command(client, "despawn", id, req, "prim_client_despawn", err);
}

int
prim_client_bye(struct prim_client *client, struct prim_client_error *err)
{
    const char *call = "prim_client_bye";
    int rc = check_state(client, call, err);
    if (rc < 0)
        return rc;
    rc = send_text(client, prim_client__encode_command("bye", NULL, client->next_req),
                   client->next_req, NULL, call, err);
    if (rc == 0)
        client->bye_queued = true;
    return rc;
}
