/* SPDX-License-Identifier: MIT */
/*
 * frame.c - frames from the server: binary ones decoded into the plain arrays of
 * prim-client.h (proto/README.md, "Binary frames": a 24-byte header, one record an agent,
 * then, in binary_version 2, sections of which the ground section is the one known), the
 * head of JSON ones scanned for their seq, and the agents array frames are decoded into,
 * kept from frame to frame so that a steady stream allocates nothing.
 *
 * A binary message is checked whole before anything of it is delivered: the magic, every
 * record inside the message, the sections inside it and ending where it ends. One that fails
 * is counted malformed and skipped; the connection goes on.
 */
#include <stdlib.h>
#include <string.h>

#include "private.h"

#define FRAME_MAGIC 0x314D5250u /* "PRM1" */
#define FRAME_HEADER 24         /* bytes */
#define FRAME_RECORD_FIXED 292  /* a record without its padded id, bytes */
#define SECTION_HEAD 8          /* tag and length */
#define GROUND_TAG 0x31444E47u  /* "GND1" */
#define GROUND_BYTES 24         /* an agent's in the ground section */
#define ACTION_MAX PRIM_CLIENT_REACH

int
prim_client__agents_reserve(struct prim_client *client, size_t n)
{
    if (n <= client->agents_cap)
        return 0;
    size_t cap = client->agents_cap ? client->agents_cap : 16;
    while (cap < n)
        cap *= 2;
    struct prim_client_agent *agents = realloc(client->agents, cap * sizeof(*agents));
    if (agents == NULL)
        return PRIM_CLIENT_ENOMEM;
    client->agents = agents;
    client->agents_cap = cap;
    return 0;
}

static uint32_t
get_u32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static float
get_f32(const unsigned char *p)
{
    uint32_t u = get_u32(p);
    float f;
    memcpy(&f, &u, sizeof(f));
    return f;
}

static double
get_f64(const unsigned char *p)
{
    uint64_t u = (uint64_t)get_u32(p) | (uint64_t)get_u32(p + 4) << 32;
    double d;
    memcpy(&d, &u, sizeof(d));
    return d;
}

static bool
id_byte(unsigned char b)
{
    return (b >= 'a' && b <= 'z') || (b >= 'A' && b <= 'Z') || (b >= '0' && b <= '9') || b == '_' ||
           b == '.' || b == '-';
}

/* The record at p (n bytes from it to the message's end): its length, or 0 if it is not
 * a valid record that fits. */
static size_t
record_length(const unsigned char *p, size_t n)
{
    if (n < 4)
        return 0;
    size_t id_len = (size_t)p[0] | (size_t)p[1] << 8;
    if (id_len < 1 || id_len > PRIM_CLIENT_ID_MAX || p[2] > ACTION_MAX)
        return 0;
    size_t len = FRAME_RECORD_FIXED + ((id_len + 3) & ~(size_t)3);
    if (len > n)
        return 0;
    for (size_t i = 0; i < id_len; i++)
        if (!id_byte(p[4 + i]))
            return 0;
    return len;
}

/* Decodes a record record_length() has checked; returns its length. */
static size_t
decode_record(const unsigned char *p, struct prim_client_agent *a)
{
    size_t id_len = (size_t)p[0] | (size_t)p[1] << 8;
    size_t padded = (id_len + 3) & ~(size_t)3;
    memcpy(a->id, p + 4, id_len);
    a->id[id_len] = '\0';
    a->action = (enum prim_client_action)p[2];
    const unsigned char *f = p + 4 + padded;
    a->phase = get_f32(f);
    for (int k = 0; k < 3; k++)
        a->root_m[k] = get_f32(f + 4 + 4 * k);
    for (int j = 0; j < PRIM_CLIENT_JOINTS; j++)
        for (int k = 0; k < 4; k++)
            a->rot[j][k] = get_f32(f + 16 + 16 * j + 4 * k);
    a->has_ground = false;
    memset(a->contacts, 0, sizeof(a->contacts));
    memset(a->ground_position_m, 0, sizeof(a->ground_position_m));
    a->ground_yaw_rad = 0.0f;
    memset(a->ground_velocity_m_s, 0, sizeof(a->ground_velocity_m_s));
    return FRAME_RECORD_FIXED + padded;
}

static void
decode_ground(const unsigned char *g, struct prim_client_agent *a)
{
    a->has_ground = true;
    for (int k = 0; k < PRIM_CLIENT_CONTACTS; k++)
        a->contacts[k] = (g[0] >> k) & 1;
    a->ground_position_m[0] = get_f32(g + 4);
    a->ground_position_m[2] = get_f32(g + 8);
    a->ground_yaw_rad = get_f32(g + 12);
    a->ground_velocity_m_s[0] = get_f32(g + 16);
    a->ground_velocity_m_s[2] = get_f32(g + 20);
}

void
prim_client__binary_message(struct prim_client *client, const unsigned char *p, size_t n)
{
    if (n < FRAME_HEADER || get_u32(p) != FRAME_MAGIC)
        goto malformed;
    size_t count = get_u32(p + 16);
    /* each record takes 296 bytes at least: a count beyond that is a lie */
    if (count > (n - FRAME_HEADER) / (FRAME_RECORD_FIXED + 4))
        goto malformed;
    size_t off = FRAME_HEADER;
    for (size_t i = 0; i < count; i++) {
        size_t len = record_length(p + off, n - off);
        if (len == 0)
            goto malformed;
        off += len;
    }
    const unsigned char *ground = NULL;
    while (n - off >= SECTION_HEAD) {
        uint32_t tag = get_u32(p + off), len = get_u32(p + off + 4);
        if (len > n - off - SECTION_HEAD)
            goto malformed;
        if (tag == GROUND_TAG) {
            if (len != GROUND_BYTES * count)
                goto malformed;
            ground = p + off + SECTION_HEAD;
        }
        off += SECTION_HEAD + len;
    }
    if (off != n)
        goto malformed;

    struct prim_client_frame frame = {
        .seq = get_u32(p + 4),
        .agent_count = count,
    };
    if (client->frames == PRIM_CLIENT_FRAMES_DECODE) {
        if (prim_client__agents_reserve(client, count) < 0)
            goto malformed; /* nothing else to do with it: the next frame may fit */
        frame.decoded = true;
        frame.t_s = get_f64(p + 8);
        off = FRAME_HEADER;
        for (size_t i = 0; i < count; i++) {
            off += decode_record(p + off, &client->agents[i]);
            if (ground != NULL)
                decode_ground(ground + GROUND_BYTES * i, &client->agents[i]);
        }
        frame.agents = client->agents;
    }
    if (client->callbacks.frame != NULL)
        client->callbacks.frame(client->user, client, &frame);
    return;
malformed:
    client->malformed++;
}

/* Where the value of member "key" starts in s[0 .. n), past the colon and blanks; NULL if it
 * is not there. Matches a key only: the string "key" as a value is followed by , ] or }. */
static const char *
scan_member(const char *s, size_t n, const char *key)
{
    size_t k = strlen(key);
    for (size_t i = 0; i + k + 2 < n; i++) {
        if (s[i] != '"' || memcmp(s + i + 1, key, k) != 0 || s[i + 1 + k] != '"')
            continue;
        size_t j = i + k + 2;
        while (j < n && (s[j] == ' ' || s[j] == '\t' || s[j] == '\n' || s[j] == '\r'))
            j++;
        if (j >= n || s[j] != ':')
            continue;
        j++;
        while (j < n && (s[j] == ' ' || s[j] == '\t' || s[j] == '\n' || s[j] == '\r'))
            j++;
        return j < n ? s + j : NULL;
    }
    return NULL;
}

bool
prim_client__frame_head(const char *s, size_t n, uint64_t *seq)
{
    const char *end = s + n;
    const char *v = scan_member(s, n, "type");
    if (v == NULL || (size_t)(end - v) < 7 || memcmp(v, "\"frame\"", 7) != 0)
        return false;
    v = scan_member(s, n, "seq");
    if (v == NULL || *v < '0' || *v > '9')
        return false;
    uint64_t x = 0;
    while (v < end && *v >= '0' && *v <= '9' && x <= UINT32_MAX)
        x = 10 * x + (uint64_t)(*v++ - '0');
    if (v == end || x > UINT32_MAX) /* cut off by the head's end, or beyond what primd sends */
        return false;
    *seq = x;
    return true;
}
