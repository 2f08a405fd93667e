/* SPDX-License-Identifier: MIT */
/*
 * example.c - `prim-client-example [HOST [PORT]]`: libprim-client in a few lines. Connects to
 * primd (default 127.0.0.1:8081) with binary frames, spawns an agent at the origin, sends it
 * to a target 3 m ahead, prints its plan and, twice a second, where its hips are and which
 * foot points are planted, until it has reached the target; then says bye.
 *
 * Built against the installed library (README.md):
 *   cc example.c $(pkg-config --cflags --libs prim-client) -o example
 */
#include <prim-client.h>
#include <stdio.h>
#include <stdlib.h>

struct walk {
    double rate_hz;
    bool reached;
};

static void
on_welcome(void *user, struct prim_client *client, const struct prim_client_welcome *w)
{
    struct walk *walk = user;
    walk->rate_hz = w->rate_hz;
    printf("session %s at %g Hz, %zu joints\n", w->session, w->rate_hz, w->joint_count);
    struct prim_client_error err;
    if (prim_client_spawn(client, "walker", 0.0, 0.0, 0.0, NULL, &err) < 0 ||
        prim_client_goal(client, "walker", 0.0, 0.9, 3.0, NULL, &err) < 0)
        fprintf(stderr, "%s\n", err.text);
}

static void
on_frame(void *user, struct prim_client *client, const struct prim_client_frame *f)
{
    (void)client;
    struct walk *walk = user;
    if (f->agent_count == 0 || f->seq % (unsigned)(walk->rate_hz / 2) != 0)
        return;
    const struct prim_client_agent *a = &f->agents[0];
    printf("t %6.2f s  %-5s  hips %5.2f %4.2f %5.2f  planted %c%c%c%c\n", f->t_s,
           prim_client_action_name(a->action), (double)a->root_m[0], (double)a->root_m[1],
           (double)a->root_m[2], a->contacts[PRIM_CLIENT_L_HEEL] ? 'H' : '-',
           a->contacts[PRIM_CLIENT_L_TOE] ? 'T' : '-', a->contacts[PRIM_CLIENT_R_HEEL] ? 'H' : '-',
           a->contacts[PRIM_CLIENT_R_TOE] ? 'T' : '-');
}

static void
on_event(void *user, struct prim_client *client, const struct prim_client_event *e)
{
    (void)client;
    struct walk *walk = user;
    if (e->type == PRIM_CLIENT_EVENT_PLAN) {
        printf("plan from frame %llu:", (unsigned long long)e->seq);
        for (size_t i = 0; i < e->plan.action_count; i++)
            printf(" %s %.2f m", prim_client_action_name(e->plan.actions[i]),
                   e->plan.step_lengths_m[i]);
        printf("\n");
    } else if (e->type == PRIM_CLIENT_EVENT_REACHED) {
        printf("reached in frame %llu\n", (unsigned long long)e->seq);
        walk->reached = true;
    } else if (e->type == PRIM_CLIENT_EVENT_ERROR) {
        fprintf(stderr, "server: %s: %s\n", e->code, e->message);
    }
}

int
main(int argc, char **argv)
{
    struct walk walk = {0};
    struct prim_client_options options = {
        .host = argc > 1 ? argv[1] : "127.0.0.1",
        .port = argc > 2 ? atoi(argv[2]) : 8081,
        .format = PRIM_CLIENT_FORMAT_BINARY,
    };
    struct prim_client_callbacks callbacks = {
        .welcome = on_welcome,
        .frame = on_frame,
        .event = on_event,
    };
    struct prim_client_error err;
    struct prim_client *client;
    if (prim_client_connect(&client, &options, &callbacks, &walk, &err) < 0) {
        fprintf(stderr, "prim-client-example: %s\n", err.text);
        return 1;
    }
    /* a game would call prim_client_service(client, 0, ...) once a rendered frame */
    while (!walk.reached && prim_client_service(client, 100, &err) == 0)
        ;
    if (walk.reached && prim_client_bye(client, &err) == 0)
        while (prim_client_service(client, 100, &err) == 0) /* until the server closes */
            ;
    prim_client_free(client);
    return walk.reached ? 0 : 1;
}
