/* SPDX-License-Identifier: MIT */
/*
 * message.c - prim.v1's JSON messages both ways (proto/README.md), the library's only user of
 * jansson: the requests encoded, and the server's text messages decoded and delivered to the
 * callbacks: the welcome (kept in the client), the events and JSON frames.
 *
 * What the server may add is ignored (unknown members and message types: the protocol grows
 * so). A frame or event that lacks what the catalogue requires is counted malformed and
 * skipped; a welcome that does fails the connection (EPROTO), since nothing can follow it.
 */
#include <jansson.h>
#include <stdlib.h>
#include <string.h>

#include "private.h"

#define PLAN_ACTIONS_MAX 4096 /* longer plans are malformed: a 100 m goal has some 80 */

/* ---- requests ---- */

/* The text of msg, which it takes; NULL if msg is NULL or memory runs out. */
static char *
dump(json_t *msg)
{
    if (msg == NULL)
        return NULL;
    char *text = json_dumps(msg, JSON_COMPACT | JSON_REAL_PRECISION(17));
    json_decref(msg);
    return text;
}

char *
prim_client__encode_hello(const struct prim_client *client, uint64_t req)
{
    json_t *msg = json_pack("{s:s, s:I, s:s}", "type", "hello", "req", (json_int_t)req, "format",
                            client->format == PRIM_CLIENT_FORMAT_BINARY ? "binary" : "json");
    if (msg == NULL)
        return NULL;
    int rc = 0;
    if (client->format == PRIM_CLIENT_FORMAT_BINARY)
        rc |= json_object_set_new(msg, "binary_version", json_integer(client->binary_version));
    if (client->rate_hz > 0.0)
        rc |= json_object_set_new(msg, "rate_hz", json_real(client->rate_hz));
    if (client->token != NULL)
        rc |= json_object_set_new(msg, "token", json_string(client->token));
    if (client->session[0] != '\0') {
        rc |= json_object_set_new(msg, "session", json_string(client->session));
        rc |= json_object_set_new(msg, "secret", json_string(client->secret));
    }
    if (rc != 0) {
        json_decref(msg);
        return NULL;
    }
    return dump(msg);
}

char *
prim_client__encode_spawn(const char *id, double x_m, double z_m, double heading_rad, uint64_t req)
{
    return dump(json_pack("{s:s, s:I, s:s, s:[f, f], s:f}", "type", "spawn", "req", (json_int_t)req,
                          "id", id, "position", x_m, z_m, "heading_rad", heading_rad));
}

char *
prim_client__encode_goal(const char *id, double x_m, double y_m, double z_m, uint64_t req)
{
    return dump(json_pack("{s:s, s:I, s:s, s:[f, f, f]}", "type", "goal", "req", (json_int_t)req,
                          "id", id, "target", x_m, y_m, z_m));
}

char *
prim_client__encode_command(const char *type, const char *id, uint64_t req)
{
    if (id == NULL)
        return dump(json_pack("{s:s, s:I}", "type", type, "req", (json_int_t)req));
    return dump(json_pack("{s:s, s:I, s:s}", "type", type, "req", (json_int_t)req, "id", id));
}

/* ---- server messages ---- */

/*
 * The n numbers of array a into d or, when d is NULL, into f (as floats); false unless a is
 * an array of n numbers.
 */
static bool
get_numbers(const json_t *a, size_t n, double *d, float *f)
{
    if (!json_is_array(a) || json_array_size(a) != n)
        return false;
    for (size_t i = 0; i < n; i++) {
        const json_t *v = json_array_get(a, i);
        if (!json_is_number(v))
            return false;
        if (d != NULL)
            d[i] = json_number_value(v);
        else
            f[i] = (float)json_number_value(v);
    }
    return true;
}

static bool
get_floats(const json_t *a, size_t n, float *out)
{
    return get_numbers(a, n, NULL, out);
}

static bool
get_doubles(const json_t *a, size_t n, double *out)
{
    return get_numbers(a, n, out, NULL);
}

static bool
get_action(const json_t *v, enum prim_client_action *out)
{
    const char *name = json_string_value(v);
    for (int i = 0; name != NULL && prim_client_action_name(i) != NULL; i++) {
        if (strcmp(name, prim_client_action_name(i)) == 0) {
            *out = (enum prim_client_action)i;
            return true;
        }
    }
    return false;
}

/* An id string of the catalogue's form, copied into out; false otherwise. */
static bool
get_id(const json_t *v, char out[PRIM_CLIENT_ID_MAX + 1])
{
    const char *s = json_string_value(v);
    if (!prim_client__is_id(s))
        return false;
    memcpy(out, s, strlen(s) + 1);
    return true;
}

static bool
get_seq(const json_t *msg, uint64_t *seq)
{
    const json_t *v = json_object_get(msg, "seq");
    if (!json_is_integer(v) || json_integer_value(v) < 0)
        return false;
    *seq = (uint64_t)json_integer_value(v);
    return true;
}

static bool
decode_agent(const json_t *a, struct prim_client_agent *out)
{
    if (!json_is_object(a) || !get_id(json_object_get(a, "id"), out->id) ||
        !get_floats(json_object_get(a, "root"), 3, out->root_m) ||
        !get_action(json_object_get(a, "action"), &out->action))
        return false;
    const json_t *phase = json_object_get(a, "phase"), *rot = json_object_get(a, "rot");
    if (!json_is_number(phase) || !json_is_array(rot) || json_array_size(rot) != PRIM_CLIENT_JOINTS)
        return false;
    out->phase = (float)json_number_value(phase);
    for (size_t j = 0; j < PRIM_CLIENT_JOINTS; j++)
        if (!get_floats(json_array_get(rot, j), 4, out->rot[j]))
            return false;

    /* contacts and ground came later into v1 (an older primd sends neither): both or neither */
    const json_t *contacts = json_object_get(a, "contacts"), *ground = json_object_get(a, "ground");
    memset(out->contacts, 0, sizeof(out->contacts));
    memset(out->ground_position_m, 0, sizeof(out->ground_position_m));
    memset(out->ground_velocity_m_s, 0, sizeof(out->ground_velocity_m_s));
    out->ground_yaw_rad = 0.0f;
    out->has_ground = contacts != NULL || ground != NULL;
    if (!out->has_ground)
        return true;
    if (!json_is_array(contacts) || json_array_size(contacts) != PRIM_CLIENT_CONTACTS ||
        !json_is_object(ground))
        return false;
    for (size_t k = 0; k < PRIM_CLIENT_CONTACTS; k++) {
        const json_t *c = json_array_get(contacts, k);
        if (!json_is_boolean(c))
            return false;
        out->contacts[k] = json_is_true(c);
    }
    const json_t *yaw = json_object_get(ground, "yaw");
    if (!json_is_number(yaw) ||
        !get_floats(json_object_get(ground, "position"), 3, out->ground_position_m) ||
        !get_floats(json_object_get(ground, "velocity"), 3, out->ground_velocity_m_s))
        return false;
    out->ground_yaw_rad = (float)json_number_value(yaw);
    return true;
}

static bool
deliver_frame(struct prim_client *client, const json_t *msg)
{
    struct prim_client_frame frame = {0};
    const json_t *t = json_object_get(msg, "t"), *agents = json_object_get(msg, "agents");
    if (!get_seq(msg, &frame.seq) || !json_is_number(t) || !json_is_array(agents))
        return false;
    frame.agent_count = json_array_size(agents);
    if (client->frames == PRIM_CLIENT_FRAMES_DECODE) {
        if (prim_client__agents_reserve(client, frame.agent_count) < 0)
            return false;
        for (size_t i = 0; i < frame.agent_count; i++)
            if (!decode_agent(json_array_get(agents, i), &client->agents[i]))
                return false;
        frame.decoded = true;
        frame.t_s = json_number_value(t);
        frame.agents = client->agents;
    }
    if (client->callbacks.frame != NULL)
        client->callbacks.frame(client->user, client, &frame);
    return true;
}

/* Fails the connection because the welcome is not what proto/ says. */
static void
bad_welcome(struct prim_client *client, const char *expected)
{
    prim_client__fail(&client->failure, PRIM_CLIENT_EPROTO, "the server's welcome: expected %s",
                      expected);
    client->failing = true;
}

static bool
decode_joints(const json_t *joints, struct prim_client_welcome *w)
{
    if (!json_is_array(joints) || json_array_size(joints) != PRIM_CLIENT_JOINTS)
        return false;
    for (size_t j = 0; j < PRIM_CLIENT_JOINTS; j++) {
        const json_t *joint = json_array_get(joints, j), *end;
        struct prim_client_joint *out = &w->joints[j];
        const char *name = json_string_value(json_object_get(joint, "name"));
        const json_t *parent = json_object_get(joint, "parent");
        if (name == NULL || strlen(name) >= sizeof(out->name) ||
            !get_doubles(json_object_get(joint, "offset"), 3, out->offset_m))
            return false;
        memcpy(out->name, name, strlen(name) + 1);
        out->parent = -1;
        if (json_is_string(parent)) {
            for (size_t k = 0; k < j; k++)
                if (strcmp(w->joints[k].name, json_string_value(parent)) == 0)
                    out->parent = (int)k;
            if (out->parent < 0)
                return false; /* parent before child */
        } else if (!json_is_null(parent) || j != 0) {
            return false;
        }
        end = json_object_get(joint, "end");
        out->has_end = end != NULL;
        memset(out->end_m, 0, sizeof(out->end_m));
        if (end != NULL && !get_doubles(end, 3, out->end_m))
            return false;
    }
    w->joint_count = PRIM_CLIENT_JOINTS;
    return true;
}

static void
welcome(struct prim_client *client, const json_t *msg)
{
    if (client->welcomed)
        return; /* the server sends one; a second would be its bug, and changes nothing */
    struct prim_client_welcome *w = &client->welcome;
    memset(w, 0, sizeof(*w));
    const json_t *rate = json_object_get(msg, "rate_hz"), *t0 = json_object_get(msg, "t0_unix_s");
    const char *format = json_string_value(json_object_get(msg, "format"));
    const char *secret = json_string_value(json_object_get(msg, "secret"));
    const char *asked = client->format == PRIM_CLIENT_FORMAT_BINARY ? "binary" : "json";
    const char *expected = NULL;
    if (!get_id(json_object_get(msg, "session"), w->session))
        expected = "a session id of 1 to 64 of [A-Za-z0-9_.-]";
    else if (!json_is_number(rate) || !(json_number_value(rate) > 0.0))
        expected = "a positive rate_hz";
    else if (!json_is_number(t0))
        expected = "t0_unix_s, a number";
    else if (format == NULL || strcmp(format, asked) != 0)
        expected = "the format the hello asked for";
    else if (secret != NULL && strlen(secret) >= sizeof(w->secret))
        expected = "a secret of 32 hexadecimal digits";
    else if (!decode_joints(json_object_get(json_object_get(msg, "skeleton"), "joints"), w))
        expected = "skeleton.joints, 17 of {name, parent, offset[3]}, parent before child";
    if (expected != NULL) {
        bad_welcome(client, expected);
        return;
    }
    w->rate_hz = json_number_value(rate);
    w->t0_unix_s = json_number_value(t0);
    w->format = client->format;
    if (client->format == PRIM_CLIENT_FORMAT_BINARY) {
        json_int_t v = json_integer_value(json_object_get(msg, "binary_version"));
        w->binary_version = v == 2 ? 2 : 1; /* absent: an older server, version 1 */
    }
    if (secret != NULL)
        memcpy(w->secret, secret, strlen(secret) + 1);
    client->welcomed = true;
    client->state = PRIM_CLIENT_JOINED;
    if (client->callbacks.welcome != NULL)
        client->callbacks.welcome(client->user, client, w);
}

static bool
decode_plan(const json_t *actions, const json_t *lengths, struct prim_client_plan *plan,
            enum prim_client_action *action_out, double *length_out)
{
    size_t n = json_array_size(actions);
    if (!json_is_array(actions) || !json_is_array(lengths) || json_array_size(lengths) != n)
        return false;
    for (size_t i = 0; i < n; i++) {
        if (!get_action(json_array_get(actions, i), &action_out[i]))
            return false;
        const json_t *len = json_array_get(lengths, i);
        if (!json_is_number(len))
            return false;
        length_out[i] = json_number_value(len);
    }
    plan->action_count = n;
    plan->actions = action_out;
    plan->step_lengths_m = length_out;
    return true;
}

/* A snapshot's agents, their plans' arrays in one block; false if malformed or no memory. */
static bool
deliver_snapshot(struct prim_client *client, const json_t *msg, struct prim_client_event *e)
{
    const json_t *agents = json_object_get(msg, "agents");
    if (!get_seq(msg, &e->seq) || !json_is_array(agents))
        return false;
    size_t n = json_array_size(agents), actions = 0;
    for (size_t i = 0; i < n; i++) {
        size_t k = json_array_size(json_object_get(json_array_get(agents, i), "actions"));
        if (k > PLAN_ACTIONS_MAX)
            return false;
        actions += k;
    }
    struct prim_client_snapshot_agent *out = calloc(n ? n : 1, sizeof(*out));
    enum prim_client_action *kinds = calloc(actions ? actions : 1, sizeof(*kinds));
    double *lengths = calloc(actions ? actions : 1, sizeof(*lengths));
    bool ok = out != NULL && kinds != NULL && lengths != NULL;
    for (size_t i = 0, used = 0; ok && i < n; i++) {
        const json_t *a = json_array_get(agents, i), *goal = json_object_get(a, "goal");
        out[i].id = json_string_value(json_object_get(a, "id"));
        out[i].has_goal = goal != NULL && !json_is_null(goal);
        ok = out[i].id != NULL && (!out[i].has_goal || get_doubles(goal, 3, out[i].goal_m)) &&
             decode_plan(json_object_get(a, "actions"), json_object_get(a, "step_lengths_m"),
                         &out[i].plan, kinds + used, lengths + used);
        used += out[i].plan.action_count;
    }
    if (ok) {
        e->agent_count = n;
        e->agents = out;
        if (client->callbacks.event != NULL)
            client->callbacks.event(client->user, client, e);
    }
    free(out);
    free(kinds);
    free(lengths);
    return ok;
}

static const struct {
    const char *type;
    enum prim_client_event_type event;
} event_types[] = {
    {"spawned", PRIM_CLIENT_EVENT_SPAWNED},   {"despawned", PRIM_CLIENT_EVENT_DESPAWNED},
    {"plan", PRIM_CLIENT_EVENT_PLAN},         {"replanned", PRIM_CLIENT_EVENT_REPLANNED},
    {"reached", PRIM_CLIENT_EVENT_REACHED},   {"stopped", PRIM_CLIENT_EVENT_STOPPED},
    {"snapshot", PRIM_CLIENT_EVENT_SNAPSHOT}, {"error", PRIM_CLIENT_EVENT_ERROR},
};

/* An event of type; false if it is malformed. */
static bool
deliver_event(struct prim_client *client, const json_t *msg, enum prim_client_event_type type)
{
    struct prim_client_event e = {.type = type};
    const json_t *req = json_object_get(msg, "req");
    if (json_is_integer(req) && json_integer_value(req) >= 0) {
        e.has_req = true;
        e.req = (uint64_t)json_integer_value(req);
    }
    if (type == PRIM_CLIENT_EVENT_SNAPSHOT)
        return deliver_snapshot(client, msg, &e);
    if (type == PRIM_CLIENT_EVENT_ERROR) {
        e.code = json_string_value(json_object_get(msg, "code"));
        e.message = json_string_value(json_object_get(msg, "message"));
        if (e.code == NULL || e.message == NULL)
            return false;
        if (client->state == PRIM_CLIENT_HELLO && !client->refused) {
            client->refused = true;
            prim_client__fail(&client->refusal, PRIM_CLIENT_EREFUSED, "hello refused: %s: %s",
                              e.code, e.message);
        }
        if (client->callbacks.event != NULL)
            client->callbacks.event(client->user, client, &e);
        return true;
    }
    e.id = json_string_value(json_object_get(msg, "id"));
    if (e.id == NULL || !get_seq(msg, &e.seq))
        return false;
    if (type != PRIM_CLIENT_EVENT_PLAN && type != PRIM_CLIENT_EVENT_REPLANNED) {
        if (client->callbacks.event != NULL)
            client->callbacks.event(client->user, client, &e);
        return true;
    }
    const json_t *actions = json_object_get(msg, "actions");
    size_t n = json_array_size(actions);
    if (n > PLAN_ACTIONS_MAX)
        return false;
    enum prim_client_action *kinds = calloc(n ? n : 1, sizeof(*kinds));
    double *lengths = calloc(n ? n : 1, sizeof(*lengths));
    bool ok = kinds != NULL && lengths != NULL &&
              decode_plan(actions, json_object_get(msg, "step_lengths_m"), &e.plan, kinds, lengths);
    if (ok && client->callbacks.event != NULL)
        client->callbacks.event(client->user, client, &e);
    free(kinds);
    free(lengths);
    return ok;
}

void
prim_client__text_message(struct prim_client *client, const char *text, size_t n)
{
    json_t *msg = json_loadb(text, n, 0, NULL);
    const char *type = json_string_value(json_object_get(msg, "type"));
    bool ok = type != NULL;
    if (type == NULL) {
        /* not JSON, or no type: malformed */
    } else if (strcmp(type, "frame") == 0) {
        ok = deliver_frame(client, msg);
    } else if (strcmp(type, "welcome") == 0) {
        welcome(client, msg);
    } else {
        for (size_t i = 0; i < sizeof(event_types) / sizeof(event_types[0]); i++)
            if (strcmp(type, event_types[i].type) == 0)
                ok = deliver_event(client, msg, event_types[i].event);
        /* other types: from a later server, ignored */
    }
    if (!ok)
        client->malformed++;
    json_decref(msg);
}
