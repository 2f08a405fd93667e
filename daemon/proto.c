/* SPDX-License-Identifier: MIT */
/*
 * proto.c - protocol v1 messages (see proto.h and proto/README.md).
 *
 * Client messages go through jansson and every field is checked; replies are small and
 * built with jansson too. Frames are the bulk of the traffic (17 quaternions an agent, at
 * the session rate, once for all viewers) and are written by hand into one buffer.
 */
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "number.h"
#include "proto.h"

#define PRIM_PI_VALUE 3.14159265358979323846

static bool
refuse(struct primd_refusal *why, const char *code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    why->code = code;
    vsnprintf(why->message, sizeof(why->message), fmt, ap);
    va_end(ap);
    return false;
}

bool
primd_valid_id(const char *s)
{
    size_t n = 0;
    for (; s[n] != '\0'; n++) {
        char c = s[n];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_' || c == '.' || c == '-'))
            return false;
    }
    return n >= 1 && n <= PRIMD_ID_MAX;
}

/* The number of code points in len bytes of UTF-8: the text is valid (jansson checks it), so
 * every byte that is not a continuation byte (0x80 to 0xbf) begins one. */
static size_t
utf8_length(const char *s, size_t len)
{
    size_t n = 0;
    for (size_t i = 0; i < len; i++)
        n += ((unsigned char)s[i] & 0xC0) != 0x80;
    return n;
}

/* req: a string of 1 to 64 characters or an integer 0 .. 2^53 - 1, kept as JSON text. */
static bool
read_req(json_t *msg, char out[PRIMD_REQ_TEXT], struct primd_refusal *why)
{
    json_t *req = json_object_get(msg, "req");
    out[0] = '\0';
    if (req == NULL)
        return true;
    if (json_is_integer(req) && json_integer_value(req) >= 0 &&
        json_integer_value(req) <= (json_int_t)9007199254740991LL) {
        snprintf(out, PRIMD_REQ_TEXT, "%" JSON_INTEGER_FORMAT, json_integer_value(req));
        return true;
    }
    size_t chars =
        json_is_string(req) ? utf8_length(json_string_value(req), json_string_length(req)) : 0;
    if (chars >= 1 && chars <= PRIMD_REQ_MAX) {
        char *text = json_dumps(req, JSON_ENCODE_ANY);
        if (text != NULL && strlen(text) < PRIMD_REQ_TEXT) {
            strcpy(out, text);
            free(text);
            return true;
        }
        free(text);
    }
    return refuse(why, "bad_message",
                  "expected \"req\" to be a string of 1 to 64 characters or "
                  "a non-negative integer");
}

static bool
read_id(json_t *msg, const char *key, bool required, char out[PRIMD_ID_MAX + 1],
        struct primd_refusal *why)
{
    json_t *v = json_object_get(msg, key);
    out[0] = '\0';
    if (v == NULL)
        return required ? refuse(why, "bad_message", "expected a field \"%s\"", key) : true;
    if (!json_is_string(v))
        return refuse(why, "bad_message", "expected \"%s\" to be a string", key);
    if (!primd_valid_id(json_string_value(v)))
        return refuse(why, "bad_id", "expected \"%s\" to be 1 to 64 of A-Z a-z 0-9 _ . -", key);
    strcpy(out, json_string_value(v));
    return true;
}

/* A number array of exactly n finite numbers, each within +-limit. */
static bool
read_numbers(json_t *msg, const char *key, size_t n, double limit, double *out,
             struct primd_refusal *why)
{
    json_t *v = json_object_get(msg, key);
    if (v == NULL)
        return refuse(why, "bad_message", "expected a field \"%s\"", key);
    if (!json_is_array(v) || json_array_size(v) != n)
        return refuse(why, "bad_message", "expected \"%s\" to be an array of %zu numbers", key, n);
    for (size_t i = 0; i < n; i++) {
        json_t *e = json_array_get(v, i);
        if (!json_is_number(e))
            return refuse(why, "bad_message", "expected \"%s\" to be an array of %zu numbers", key,
                          n);
        double x = json_number_value(e);
        if (!isfinite(x) || fabs(x) > limit)
            return refuse(why, "out_of_range", "expected \"%s\"[%zu] within +-%g, got %g", key, i,
                          limit, x);
        out[i] = x;
    }
    return true;
}

static bool
decode_hello(json_t *msg, struct primd_request *out, struct primd_refusal *why)
{
    if (!read_id(msg, "session", false, out->session, why))
        return false;
    json_t *format = json_object_get(msg, "format");
    out->format = PRIMD_FORMAT_JSON;
    if (format != NULL) {
        const char *f = json_string_value(format);
        if (f != NULL && strcmp(f, "json") == 0)
            out->format = PRIMD_FORMAT_JSON;
        else if (f != NULL && strcmp(f, "binary") == 0)
            out->format = PRIMD_FORMAT_BINARY;
        else
            return refuse(why, "bad_message", "expected \"format\" to be \"json\" or \"binary\"");
    }
    json_t *rate = json_object_get(msg, "rate_hz");
    out->rate_hz = 0;
    if (rate != NULL) {
        if (!json_is_number(rate))
            return refuse(why, "bad_message", "expected \"rate_hz\" to be a number");
        double r = json_number_value(rate);
        if (!(r >= PRIMD_RATE_MIN && r <= PRIMD_RATE_MAX) || r != floor(r))
            return refuse(why, "out_of_range", "expected \"rate_hz\" to be a whole number %d to %d",
                          PRIMD_RATE_MIN, PRIMD_RATE_MAX);
        out->rate_hz = (int)r;
    }
    /* Only its form is checked here; a wrong secret gets the same answer as a session that
     * does not exist (primd_session_join), so that nobody learns which ones do. */
    json_t *version = json_object_get(msg, "binary_version");
    out->binary_version = 1;
    if (version != NULL) {
        if (!json_is_number(version))
            return refuse(why, "bad_message", "expected \"binary_version\" to be a number");
        double b = json_number_value(version);
        if (b != 1.0 && b != 2.0)
            return refuse(why, "out_of_range", "expected \"binary_version\" to be 1 or 2");
        out->binary_version = (int)b;
    }
    json_t *secret = json_object_get(msg, "secret");
    out->secret[0] = '\0';
    if (secret != NULL) {
        const char *text = json_string_value(secret);
        size_t n = text != NULL ? strspn(text, "0123456789abcdef") : 0;
        if (text == NULL || n != PRIMD_RANDOM_HEX || text[n] != '\0')
            return refuse(why, "bad_message",
                          "expected \"secret\" to be %d lowercase hexadecimal digits",
                          PRIMD_RANDOM_HEX);
        strcpy(out->secret, text);
    }
    json_t *token = json_object_get(msg, "token");
    out->token[0] = '\0';
    if (token != NULL) {
        if (!json_is_string(token) || json_string_length(token) >= sizeof(out->token))
            return refuse(why, "bad_message", "expected \"token\" to be a string");
        strcpy(out->token, json_string_value(token));
    }
    return true;
}

static bool
decode_spawn(json_t *msg, struct primd_request *out, struct primd_refusal *why)
{
    if (!read_id(msg, "id", true, out->id, why) ||
        !read_numbers(msg, "position", 2, PRIMD_POSITION_MAX_M, out->position, why))
        return false;
    json_t *heading = json_object_get(msg, "heading_rad");
    out->heading_rad = 0.0;
    if (heading != NULL) {
        if (!json_is_number(heading))
            return refuse(why, "bad_message", "expected \"heading_rad\" to be a number");
        out->heading_rad = json_number_value(heading);
        if (!isfinite(out->heading_rad) || fabs(out->heading_rad) > 2.0 * PRIM_PI_VALUE)
            return refuse(why, "out_of_range", "expected \"heading_rad\" within +-2 pi");
    }
    return true;
}

bool
primd_decode(const char *text, size_t len, struct primd_request *out, struct primd_refusal *why)
{
    memset(out, 0, sizeof(*out));
    why->req[0] = '\0';
    why->type = -1;
    json_error_t jerr;
    json_t *msg = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
    if (msg == NULL)
        return refuse(why, "bad_json", "expected JSON: %s at line %d column %d", jerr.text,
                      jerr.line, jerr.column);
    bool ok = false;
    if (!json_is_object(msg)) {
        refuse(why, "bad_json", "expected a JSON object");
        goto out;
    }
    if (!read_req(msg, out->req, why))
        goto out;
    strcpy(why->req, out->req);
    const char *type = json_string_value(json_object_get(msg, "type"));
    if (type == NULL) {
        refuse(why, "bad_message", "expected a string field \"type\"");
        goto out;
    }
    if (strcmp(type, "hello") == 0) {
        out->type = PRIMD_MSG_HELLO;
        why->type = (int)out->type;
        ok = decode_hello(msg, out, why);
    } else if (strcmp(type, "spawn") == 0) {
        out->type = PRIMD_MSG_SPAWN;
        why->type = (int)out->type;
        ok = decode_spawn(msg, out, why);
    } else if (strcmp(type, "goal") == 0) {
        out->type = PRIMD_MSG_GOAL;
        why->type = (int)out->type;
        ok = read_id(msg, "id", true, out->id, why) &&
             read_numbers(msg, "target", 3, PRIMD_POSITION_MAX_M, out->target, why);
    } else if (strcmp(type, "despawn") == 0) {
        out->type = PRIMD_MSG_DESPAWN;
        why->type = (int)out->type;
        ok = read_id(msg, "id", true, out->id, why);
    } else if (strcmp(type, "stop") == 0) {
        out->type = PRIMD_MSG_STOP;
        why->type = (int)out->type;
        ok = read_id(msg, "id", true, out->id, why);
    } else if (strcmp(type, "bye") == 0) {
        out->type = PRIMD_MSG_BYE;
        ok = true;
    } else {
        refuse(why, "unknown_type",
               "expected \"type\" to be hello, spawn, goal, stop, despawn or bye, got \"%.40s\"",
               type);
    }
out:
    json_decref(msg);
    return ok;
}

/* ---- Replies --------------------------------------------------------------------------- */

/* Dumps obj with req spliced in (req is JSON text already). Steals obj. */
static char *
dump_with_req(json_t *obj, const char *req)
{
    if (obj == NULL)
        return NULL;
    if (req != NULL && req[0] != '\0') {
        json_t *r = json_loads(req, JSON_DECODE_ANY, NULL);
        if (r != NULL)
            json_object_set_new(obj, "req", r);
    }
    char *text = json_dumps(obj, JSON_COMPACT);
    json_decref(obj);
    return text;
}

char *
primd_encode_error(const char *code, const char *message, const char *req)
{
    return dump_with_req(
        json_pack("{s:s, s:s, s:s}", "type", "error", "code", code, "message", message), req);
}

char *
primd_encode_simple(const char *type, const char *id, uint32_t seq, const char *req)
{
    return dump_with_req(
        json_pack("{s:s, s:s, s:I}", "type", type, "id", id, "seq", (json_int_t)seq), req);
}

/* A plan's actions and step_lengths_m into obj. */
static json_t *
with_plan(json_t *obj, const struct prim_plan_action *plan, size_t n)
{
    json_t *actions = json_array(), *lengths = json_array();
    for (size_t i = 0; i < n; i++) {
        json_array_append_new(actions, json_string(plan[i].type));
        json_array_append_new(lengths, json_real(plan[i].length_m));
    }
    if (obj != NULL) {
        json_object_set_new(obj, "actions", actions);
        json_object_set_new(obj, "step_lengths_m", lengths);
    } else {
        json_decref(actions);
        json_decref(lengths);
    }
    return obj;
}

char *
primd_encode_plan(const char *type, const char *id, uint32_t seq,
                  const struct prim_plan_action *plan, size_t n, const char *req)
{
    json_t *obj = json_pack("{s:s, s:s, s:I}", "type", type, "id", id, "seq", (json_int_t)seq);
    return dump_with_req(with_plan(obj, plan, n), req);
}

char *
primd_encode_snapshot(uint32_t seq, const struct primd_agent_state *agents, size_t n)
{
    json_t *list = json_array();
    for (size_t i = 0; i < n; i++) {
        const struct primd_agent_state *a = &agents[i];
        json_t *goal =
            a->has_goal ? json_pack("[f, f, f]", a->goal[0], a->goal[1], a->goal[2]) : json_null();
        json_array_append_new(list, with_plan(json_pack("{s:s, s:o}", "id", a->id, "goal", goal),
                                              a->plan, a->n_plan));
    }
    return dump_with_req(
        json_pack("{s:s, s:I, s:o}", "type", "snapshot", "seq", (json_int_t)seq, "agents", list),
        "");
}

/* The model's skeleton: [{name, parent, offset}] in contract order. */
static json_t *
skeleton_joints(const struct prim_model *model)
{
    double offsets[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3];
    prim_model_skeleton(model, offsets, ends);
    bool has_child[PRIM_JOINT_COUNT] = {false};
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        if (prim_joint_parent(j) >= 0)
            has_child[prim_joint_parent(j)] = true;
    json_t *joints = json_array();
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int p = prim_joint_parent(j);
        json_t *joint = json_pack("{s:s, s:o, s:[f, f, f]}", "name", prim_joint_name(j), "parent",
                                  p < 0 ? json_null() : json_string(prim_joint_name(p)), "offset",
                                  offsets[j][0], offsets[j][1], offsets[j][2]);
        /* A leaf's bone has no child joint to end at: a renderer needs its length. */
        if (!has_child[j])
            json_object_set_new(joint, "end",
                                json_pack("[f, f, f]", ends[j][0], ends[j][1], ends[j][2]));
        json_array_append_new(joints, joint);
    }
    return joints;
}

/* A JSON text the model holds, parsed again; null when the model has none. */
static json_t *
stored_json(const char *text)
{
    json_t *v = text != NULL ? json_loads(text, 0, NULL) : NULL;
    return v != NULL ? v : json_null();
}

char *
primd_encode_model(const struct prim_model *model, const char *path)
{
    double range[2], typical = prim_model_reach_height_m(model, range);
    return dump_with_req(json_pack("{s:s, s:i, s:s, s:{s:o}, s:f, s:{s:f, s:f, s:f}, s:o}",
                                   "format", "prim-model", "version", 1, "path", path, "skeleton",
                                   "joints", skeleton_joints(model), "comfort_m",
                                   prim_model_comfort_m(model), "reach_height_m", "typical",
                                   typical, "min", range[0], "max", range[1], "provenance",
                                   stored_json(prim_model_provenance_json(model))),
                         "");
}

char *
primd_encode_welcome(const char *session, const char *secret, int rate_hz, enum primd_format format,
                     int binary_version, double t0_unix_s, const struct prim_model *model,
                     const char *req)
{
    json_t *joints = skeleton_joints(model);
    json_t *welcome = json_pack(
        "{s:s, s:s, s:i, s:s, s:i, s:s, s:f, s:{s:o}}", "type", "welcome", "session", session,
        "rate_hz", rate_hz, "format", format == PRIMD_FORMAT_BINARY ? "binary" : "json", "protocol",
        1, "coords", "gltf", "t0_unix_s", t0_unix_s, "skeleton", "joints", joints);
    if (welcome != NULL && secret != NULL)
        json_object_set_new(welcome, "secret", json_string(secret));
    if (welcome != NULL && format == PRIMD_FORMAT_BINARY)
        json_object_set_new(welcome, "binary_version", json_integer(binary_version));
    return dump_with_req(welcome, req);
}

/* ---- Frames ---------------------------------------------------------------------------- */

/* A growing text buffer for frames; on allocation failure it stays failed. */
struct text {
    char *s;
    size_t len, cap;
    bool failed;
};

/* Room for need more bytes and a NUL; false (and failed) when memory runs out. */
static bool
reserve(struct text *t, size_t need)
{
    if (t->cap - t->len > need)
        return true;
    size_t cap = 2 * t->cap + need + 64;
    char *s = realloc(t->s, cap);
    if (s == NULL) {
        t->failed = true;
        return false;
    }
    t->s = s;
    t->cap = cap;
    return true;
}

static void
put(struct text *t, const char *fmt, ...)
{
    if (t->failed)
        return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(t->s + t->len, t->cap - t->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            t->failed = true;
            return;
        }
        if ((size_t)n < t->cap - t->len) {
            t->len += (size_t)n;
            return;
        }
        if (!reserve(t, (size_t)n))
            return;
    }
}

/* Appends s as it is (put without the printf, for the frames' punctuation). */
static void
put_str(struct text *t, const char *s)
{
    size_t n = strlen(s);
    if (!t->failed && reserve(t, n)) {
        memcpy(t->s + t->len, s, n + 1);
        t->len += n;
    }
}

/* n numbers: the float32 values the binary frame carries, so both formats say the same. */
static void
put_f32s(struct text *t, const double *v, size_t n)
{
    if (t->failed || !reserve(t, n * (PRIMD_F32_TEXT_MAX + 1)))
        return;
    for (size_t i = 0; i < n; i++) {
        if (i > 0)
            t->s[t->len++] = ',';
        t->len += primd_format_f32(t->s + t->len, (float)v[i]);
    }
}

/* The way the hips face on the floor (rad about +Y from +Z): the ground's yaw. */
static double
ground_yaw(const struct prim_pose *p)
{
    const double *q = p->rot[PRIM_JOINT_HIPS];
    return atan2(2.0 * (q[0] * q[2] + q[3] * q[1]), 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]));
}

/* The ground of an agent as the binary section has it: x, z, yaw, vx, vz. */
static void
ground_of(const struct primd_agent_frame *a, double out[5])
{
    out[0] = a->pose.root[0];
    out[1] = a->pose.root[2];
    out[2] = ground_yaw(&a->pose);
    out[3] = a->velocity[0];
    out[4] = a->velocity[1];
}

char *
primd_encode_frame_json(uint32_t seq, double t, const struct primd_agent_frame *agents, size_t n,
                        size_t pad, size_t *len)
{
    struct text out = {malloc(pad + 1024 + n * 1800), pad, pad + 1024 + n * 1800, false};
    if (out.s == NULL)
        return NULL;
    put(&out, "{\"type\":\"frame\",\"seq\":%u,\"t\":%.17g,\"agents\":[", seq, t);
    for (size_t i = 0; i < n; i++) {
        const struct prim_pose *p = &agents[i].pose;
        put(&out, "%s{\"id\":\"%s\",\"root\":[", i ? "," : "", agents[i].id);
        put_f32s(&out, p->root, 3);
        put_str(&out, "],\"rot\":[");
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            put_str(&out, j ? ",[" : "[");
            put_f32s(&out, p->rot[j], 4);
            put_str(&out, "]");
        }
        put(&out, "],\"action\":\"%s\",\"phase\":", p->action);
        put_f32s(&out, &p->phase, 1);
        const bool *c = agents[i].contacts;
        put(&out, ",\"contacts\":[%s,%s,%s,%s],\"ground\":{\"position\":[", c[0] ? "true" : "false",
            c[1] ? "true" : "false", c[2] ? "true" : "false", c[3] ? "true" : "false");
        double g[5];
        ground_of(&agents[i], g);
        double position[3] = {g[0], 0.0, g[1]}, velocity[3] = {g[3], 0.0, g[4]};
        put_f32s(&out, position, 3);
        put_str(&out, "],\"yaw\":");
        put_f32s(&out, &g[2], 1);
        put_str(&out, ",\"velocity\":[");
        put_f32s(&out, velocity, 3);
        put_str(&out, "]}}");
    }
    put(&out, "]}");
    if (out.failed) {
        free(out.s);
        return NULL;
    }
    *len = out.len - pad;
    return out.s;
}

static unsigned char *
put_u32(unsigned char *p, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        *p++ = (unsigned char)(v >> (8 * k));
    return p;
}

static unsigned char *
put_f32(unsigned char *p, double v)
{
    float f = (float)v;
    uint32_t u;
    memcpy(&u, &f, sizeof(u));
    return put_u32(p, u);
}

/* Binary version 2's section after the records: its tag, then each agent's ground. */
#define GROUND_TAG 0x31444E47u /* "GND1" */
#define GROUND_BYTES 24        /* an agent's: contacts, 3 reserved, x, z, yaw, vx, vz */

unsigned char *
primd_encode_frame_binary(uint32_t seq, double t, const struct primd_agent_frame *agents, size_t n,
                          size_t pad, size_t *len, size_t *v1_len)
{
    size_t size = 24;
    for (size_t i = 0; i < n; i++)
        size += 4 + ((strlen(agents[i].id) + 3) & ~(size_t)3) + 4 * (1 + 3 + 4 * PRIM_JOINT_COUNT);
    size_t records = size;
    size += 8 + GROUND_BYTES * n;
    unsigned char *buf = calloc(1, pad + size), *p = buf + pad;
    if (buf == NULL)
        return NULL;
    p = put_u32(p, 0x314D5250u); /* "PRM1" */
    p = put_u32(p, seq);
    uint64_t bits;
    memcpy(&bits, &t, sizeof(bits));
    p = put_u32(p, (uint32_t)bits);
    p = put_u32(p, (uint32_t)(bits >> 32));
    p = put_u32(p, (uint32_t)n);
    p = put_u32(p, 0);
    for (size_t i = 0; i < n; i++) {
        const struct prim_pose *pose = &agents[i].pose;
        size_t id_len = strlen(agents[i].id);
        *p++ = (unsigned char)id_len;
        *p++ = (unsigned char)(id_len >> 8);
        *p++ = (unsigned char)pose->kind; /* prim.h's numbers are the protocol's codes */
        *p++ = 0;
        memcpy(p, agents[i].id, id_len);
        p += (id_len + 3) & ~(size_t)3;
        p = put_f32(p, pose->phase);
        for (int k = 0; k < 3; k++)
            p = put_f32(p, pose->root[k]);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            for (int k = 0; k < 4; k++)
                p = put_f32(p, pose->rot[j][k]);
    }
    /* Version 1 ends here; a reader of version 2 finds its sections after the records. */
    p = put_u32(p, GROUND_TAG);
    p = put_u32(p, (uint32_t)(GROUND_BYTES * n));
    for (size_t i = 0; i < n; i++) {
        const bool *c = agents[i].contacts;
        *p++ = (unsigned char)(c[0] | c[1] << 1 | c[2] << 2 | c[3] << 3);
        p += 3;
        double g[5];
        ground_of(&agents[i], g);
        for (int k = 0; k < 5; k++)
            p = put_f32(p, g[k]);
    }
    *len = size;
    if (v1_len != NULL)
        *v1_len = records;
    return buf;
}
