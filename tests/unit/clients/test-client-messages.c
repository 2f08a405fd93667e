/* SPDX-License-Identifier: MIT */
/*
 * test-client-messages.c - clients/c/frame.c and message.c, libprim-client's decoding of
 * what primd sends, on proto/'s own examples: the binary frame of
 * examples/binary/frame-one-agent.hex decodes to the arrays of its JSON twin, in version 2
 * and cut to version 1; each way a binary frame can be wrong, and the invalid JSON frames,
 * are counted malformed and delivered not at all; the welcome, plan, snapshot and error
 * examples come out as their fields say.
 */
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "private.h"

#define MAX_BYTES 4096

struct record {
    int frames, events;
    struct prim_client_frame frame;
    struct prim_client_agent agent; /* the first */
    struct prim_client_event event;
    struct prim_client_snapshot_agent snapshot[2];
    enum prim_client_action actions[8];
    double lengths[8];
    char code[64];
};

static void
on_frame(void *user, struct prim_client *client, const struct prim_client_frame *f)
{
    (void)client;
    struct record *r = user;
    r->frames++;
    r->frame = *f;
    if (f->decoded && f->agent_count > 0)
        r->agent = f->agents[0];
}

static void
on_event(void *user, struct prim_client *client, const struct prim_client_event *e)
{
    (void)client;
    struct record *r = user;
    r->events++;
    r->event = *e;
    for (size_t i = 0; i < e->plan.action_count && i < 8; i++) {
        r->actions[i] = e->plan.actions[i];
        r->lengths[i] = e->plan.step_lengths_m[i];
    }
    for (size_t i = 0; i < e->agent_count && i < 2; i++)
        r->snapshot[i] = e->agents[i]; /* its pointers are not used after the call */
    if (e->code != NULL)
        snprintf(r->code, sizeof(r->code), "%s", e->code);
}

/* A client as client.c makes one, without a connection. */
static struct prim_client *
client_new(struct record *r, enum prim_client_frame_detail frames)
{
    struct prim_client *c = calloc(1, sizeof(*c));
    ASSERT(c != NULL);
    c->callbacks.frame = on_frame;
    c->callbacks.event = on_event;
    c->user = r;
    c->frames = frames;
    c->state = PRIM_CLIENT_HELLO;
    memset(r, 0, sizeof(*r));
    return c;
}

static void
client_free(struct prim_client *c)
{
    free(c->agents);
    free(c);
}

static char *
read_text(const char *name, size_t *len)
{
    char path[1024];
    snprintf(path, sizeof(path), "%s/proto/examples/%s", PRIM_SOURCE_ROOT, name);
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        FAIL("cannot open %s", path);
    char *text = malloc(1 << 16);
    ASSERT(text != NULL);
    *len = fread(text, 1, (1 << 16) - 1, f);
    text[*len] = '\0';
    fclose(f);
    return text;
}

/* The annotated hex example's bytes: each line "OFFSET: hex bytes  # comment". */
static size_t
read_hex(unsigned char *out)
{
    size_t len, n = 0;
    char *text = read_text("binary/frame-one-agent.hex", &len);
    for (char *line = strtok(text, "\n"); line != NULL; line = strtok(NULL, "\n")) {
        char *colon = strchr(line, ':');
        if (line[0] == '#' || colon == NULL)
            continue;
        char *hash = strchr(colon, '#');
        if (hash != NULL)
            *hash = '\0';
        for (char *p = colon + 1, *end; (void)strtol(p, &end, 16), end != p; p = end) {
            ASSERT(n < MAX_BYTES);
            out[n++] = (unsigned char)strtol(p, NULL, 16);
        }
    }
    free(text);
    return n;
}

/* The agent of examples/frame-one-agent.json. */
static void
check_example_agent(const struct prim_client_agent *a, bool ground)
{
    ASSERT_STR_EQ(a->id, "w1");
    ASSERT_EQ(a->action, PRIM_CLIENT_STEP);
    ASSERT_NEAR((double)a->phase, 0.25, 1e-7);
    ASSERT_NEAR((double)a->root_m[0], 0.5, 1e-7);
    ASSERT_NEAR((double)a->root_m[1], 0.93, 1e-7);
    ASSERT_NEAR((double)a->root_m[2], 1.25, 1e-7);
    ASSERT_NEAR((double)a->rot[0][1], 0.382683426, 1e-7);
    ASSERT_NEAR((double)a->rot[0][3], 0.923879504, 1e-7);
    ASSERT_NEAR((double)a->rot[12][0], 0.258819044, 1e-7);
    ASSERT_NEAR((double)a->rot[12][3], 0.965925813, 1e-7);
    for (int j = 1; j < PRIM_CLIENT_JOINTS; j++)
        if (j != 12)
            ASSERT(a->rot[j][0] == 0.0f && a->rot[j][3] == 1.0f);
    ASSERT_EQ(a->has_ground, ground);
    if (!ground)
        return;
    ASSERT(!a->contacts[PRIM_CLIENT_L_HEEL] && !a->contacts[PRIM_CLIENT_L_TOE]);
    ASSERT(a->contacts[PRIM_CLIENT_R_HEEL] && a->contacts[PRIM_CLIENT_R_TOE]);
    ASSERT_NEAR((double)a->ground_position_m[0], 0.5, 1e-7);
    ASSERT(a->ground_position_m[1] == 0.0f);
    ASSERT_NEAR((double)a->ground_position_m[2], 1.25, 1e-7);
    ASSERT_NEAR((double)a->ground_yaw_rad, 0.7853981, 1e-6);
    ASSERT_NEAR((double)a->ground_velocity_m_s[0], 0.75, 1e-7);
    ASSERT(a->ground_velocity_m_s[1] == 0.0f);
    ASSERT_NEAR((double)a->ground_velocity_m_s[2], 0.75, 1e-7);
}

static void
test_binary_is_json(void)
{
    unsigned char bytes[MAX_BYTES];
    size_t n = read_hex(bytes);
    ASSERT_EQ(n, 352);
    struct record r;
    struct prim_client *c = client_new(&r, PRIM_CLIENT_FRAMES_DECODE);

    prim_client__binary_message(c, bytes, n);
    ASSERT_EQ(r.frames, 1);
    ASSERT(r.frame.decoded);
    ASSERT_EQ(r.frame.seq, 120);
    ASSERT_NEAR(r.frame.t_s, 2.0, 0.0);
    ASSERT_EQ(r.frame.agent_count, 1);
    check_example_agent(&r.agent, true);

    prim_client__binary_message(c, bytes, 320); /* version 1: the records alone */
    ASSERT_EQ(r.frames, 2);
    check_example_agent(&r.agent, false);

    size_t len;
    char *json = read_text("frame-one-agent.json", &len);
    prim_client__text_message(c, json, len);
    ASSERT_EQ(r.frames, 3);
    ASSERT_EQ(r.frame.seq, 120);
    ASSERT_NEAR(r.frame.t_s, 2.0, 0.0);
    check_example_agent(&r.agent, true);
    ASSERT_EQ(prim_client_malformed(c), 0);

    /* counted, not decoded: the seq (and for binary the agents' number) alone */
    c->frames = PRIM_CLIENT_FRAMES_COUNT;
    prim_client__binary_message(c, bytes, n);
    ASSERT_EQ(r.frames, 4);
    ASSERT(!r.frame.decoded && r.frame.agents == NULL);
    ASSERT_EQ(r.frame.seq, 120);
    ASSERT_EQ(r.frame.agent_count, 1);
    uint64_t seq = 0;
    ASSERT(prim_client__frame_head(json, len, &seq));
    ASSERT_EQ(seq, 120);
    const char *plan = "{\"type\": \"plan\", \"seq\": 3}";
    ASSERT(!prim_client__frame_head(plan, strlen(plan), &seq));
    free(json);
    client_free(c);
}

/* Each way a binary frame can be wrong: malformed, nothing delivered. */
static void
test_binary_malformed(void)
{
    unsigned char good[MAX_BYTES], bad[MAX_BYTES];
    size_t n = read_hex(good);
    struct record r;
    struct prim_client *c = client_new(&r, PRIM_CLIENT_FRAMES_DECODE);
    struct {
        const char *what;
        size_t offset; /* the byte changed, or where the message is cut */
        int value;     /* its new value; -1: cut there */
    } cases[] = {
        {"cut in the section", 351, -1},
        {"cut in the records", 300, -1},
        {"cut in the header", 20, -1},
        {"the magic", 0, 0x51},
        {"two agents, one record", 16, 2},
        {"an id of length 0", 24, 0},
        {"an id of length 65", 24, 65},
        {"a byte outside the id set", 28, ' '},
        {"an action beyond reach", 26, 5},
        {"the ground section one byte short", 324, 23},
        {"a section longer than the message", 325, 1},
    };
    for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        memcpy(bad, good, n);
        size_t len = n;
        if (cases[i].value < 0)
            len = cases[i].offset;
        else
            bad[cases[i].offset] = (unsigned char)cases[i].value;
        prim_client__binary_message(c, bad, len);
        if (r.frames != 0 || prim_client_malformed(c) != i + 1)
            FAIL("%s: expected malformed, not delivered", cases[i].what);
    }

    /* a section of a tag not known is skipped: the frame is good */
    memcpy(bad, good, n);
    memcpy(bad + n, "XYZ1\4\0\0\0abcd", 12);
    prim_client__binary_message(c, bad, n + 12);
    ASSERT_EQ(r.frames, 1);
    check_example_agent(&r.agent, true);
    client_free(c);
}

static void
test_json_frames_malformed(void)
{
    static const char *const invalid[] = {
        "frame-16-joints.json",      "frame-bad-action.json",   "frame-contacts-number.json",
        "frame-contacts-three.json", "frame-missing-root.json", "frame-quat-three.json",
        "frame-seq-float.json",      "frame-seq-negative.json", "frame-missing-ground.json",
    };
    struct record r;
    struct prim_client *c = client_new(&r, PRIM_CLIENT_FRAMES_DECODE);
    for (size_t i = 0; i < sizeof(invalid) / sizeof(invalid[0]); i++) {
        char name[128];
        size_t len;
        snprintf(name, sizeof(name), "invalid/%s", invalid[i]);
        char *text = read_text(name, &len);
        prim_client__text_message(c, text, len);
        free(text);
        if (r.frames != 0 || prim_client_malformed(c) != i + 1)
            FAIL("%s: expected malformed, not delivered", invalid[i]);
    }
    const char *cut = "{\"type\": \"frame\", \"seq\": ", *later = "{\"type\": \"later\"}";
    prim_client__text_message(c, cut, strlen(cut)); /* not JSON */
    ASSERT_EQ(prim_client_malformed(c), 10);
    prim_client__text_message(c, later, strlen(later)); /* a type from a later server */
    ASSERT_EQ(prim_client_malformed(c), 10);
    ASSERT_EQ(r.events, 0);
    client_free(c);
}

static void
test_welcome_and_events(void)
{
    struct record r;
    struct prim_client *c = client_new(&r, PRIM_CLIENT_FRAMES_DECODE);
    size_t len;
    char *text = read_text("welcome.json", &len);
    prim_client__text_message(c, text, len);
    free(text);
    ASSERT(!c->failing);
    const struct prim_client_welcome *w = prim_client_welcome(c);
    ASSERT(w != NULL);
    ASSERT_EQ(prim_client_state(c), PRIM_CLIENT_JOINED);
    ASSERT_STR_EQ(w->session, "edge1-3f9c2a7b1d4e6a80c5b1f07d92e4a6b3");
    ASSERT_STR_EQ(w->secret, "9d2f6e81b0c43a57e1f8d2c6a4b07e39");
    ASSERT_NEAR(w->rate_hz, 60.0, 0.0);
    ASSERT_NEAR(w->t0_unix_s, 1797916919.913154, 1e-6);
    ASSERT_EQ(w->joint_count, 17);
    ASSERT_STR_EQ(w->joints[16].name, "r_ankle");
    ASSERT_EQ(w->joints[16].parent, 15);
    ASSERT_EQ(w->joints[0].parent, -1);
    ASSERT_NEAR(w->joints[12].offset_m[1], -0.415282, 1e-12);
    ASSERT(w->joints[16].has_end && !w->joints[15].has_end);
    ASSERT_NEAR(w->joints[16].end_m[2], 0.166, 1e-12);

    text = read_text("plan.json", &len);
    prim_client__text_message(c, text, len);
    free(text);
    ASSERT_EQ(r.events, 1);
    ASSERT_EQ(r.event.type, PRIM_CLIENT_EVENT_PLAN);
    ASSERT(r.event.has_req && r.event.req == 3);
    ASSERT_EQ(r.event.seq, 2);
    ASSERT_EQ(r.event.plan.action_count, 4);
    ASSERT_EQ(r.actions[0], PRIM_CLIENT_START);
    ASSERT_EQ(r.actions[3], PRIM_CLIENT_REACH);
    ASSERT_NEAR(r.lengths[1], 1.28, 1e-12);

    text = read_text("snapshot.json", &len);
    prim_client__text_message(c, text, len);
    free(text);
    ASSERT_EQ(r.event.type, PRIM_CLIENT_EVENT_SNAPSHOT);
    ASSERT_EQ(r.event.seq, 1840);
    ASSERT_EQ(r.event.agent_count, 2);
    ASSERT(r.snapshot[0].has_goal && !r.snapshot[1].has_goal);
    ASSERT_NEAR(r.snapshot[0].goal_m[2], 4.0, 0.0);
    ASSERT_EQ(r.snapshot[0].plan.action_count, 4);
    ASSERT_EQ(r.snapshot[1].plan.action_count, 0);

    text = read_text("error.json", &len);
    prim_client__text_message(c, text, len);
    free(text);
    ASSERT_EQ(r.event.type, PRIM_CLIENT_EVENT_ERROR);
    ASSERT_STR_EQ(r.code, "unknown_agent");
    ASSERT(r.event.has_req && r.event.req == 7);

    text = read_text("invalid/plan-bad-action.json", &len);
    prim_client__text_message(c, text, len);
    free(text);
    ASSERT_EQ(r.events, 3); /* not delivered */
    ASSERT_EQ(prim_client_malformed(c), 1);
    client_free(c);
}

/* A welcome without its skeleton fails the connection, saying what it lacks. */
static void
test_bad_welcome(void)
{
    struct record r;
    struct prim_client *c = client_new(&r, PRIM_CLIENT_FRAMES_DECODE);
    const char *text = "{\"type\": \"welcome\", \"session\": \"s1\", \"rate_hz\": 60, "
                       "\"format\": \"json\", \"t0_unix_s\": 1.0}";
    prim_client__text_message(c, text, strlen(text));
    ASSERT(c->failing && prim_client_welcome(c) == NULL);
    ASSERT_EQ(c->failure.status, PRIM_CLIENT_EPROTO);
    ASSERT(strstr(c->failure.text, "the server's welcome: expected skeleton.joints") != NULL);
    client_free(c);
}

int
main(void)
{
    RUN(test_binary_is_json);
    RUN(test_binary_malformed);
    RUN(test_json_frames_malformed);
    RUN(test_welcome_and_events);
    RUN(test_bad_welcome);
    return 0;
}
