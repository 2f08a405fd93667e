/* SPDX-License-Identifier: MIT */
/*
 * fuzz-client.c - libFuzzer target for libprim-client's decoding of what a server sends
 * (clients/c/frame.c, message.c): any bytes, taken as a text message and as a binary one, in
 * both frame details, are either delivered or counted malformed; nothing crashes, leaks or
 * reads out of bounds, and what is delivered holds what the header promises (valid ids,
 * actions in range, a frame's agents where it says).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "private.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void
on_frame(void *user, struct prim_client *client, const struct prim_client_frame *f)
{
    (void)user;
    (void)client;
    if (!f->decoded)
        return;
    for (size_t i = 0; i < f->agent_count; i++)
        if (!prim_client__is_id(f->agents[i].id) ||
            prim_client_action_name((int)f->agents[i].action) == NULL)
            abort();
}

static void
on_event(void *user, struct prim_client *client, const struct prim_client_event *e)
{
    (void)user;
    (void)client;
    for (size_t i = 0; i < e->plan.action_count; i++)
        if (prim_client_action_name((int)e->plan.actions[i]) == NULL)
            abort();
    if (e->type == PRIM_CLIENT_EVENT_ERROR && (e->code == NULL || e->message == NULL))
        abort();
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (int detail = PRIM_CLIENT_FRAMES_DECODE; detail <= PRIM_CLIENT_FRAMES_COUNT; detail++) {
        struct prim_client client = {
            .state = PRIM_CLIENT_HELLO,
            .frames = (enum prim_client_frame_detail)detail,
            .callbacks = {.frame = on_frame, .event = on_event},
        };
        prim_client__text_message(&client, (const char *)data, size);
        prim_client__binary_message(&client, data, size);
        uint64_t seq;
        (void)prim_client__frame_head((const char *)data, size, &seq);
        free(client.agents);
    }
    return 0;
}
