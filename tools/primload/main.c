/* SPDX-License-Identifier: MIT */
/*
 * main.c - primload's main: the run's memory, from its options (options.c) through the run
 * (run.c, its connections in conn.c) to the report (report.c); primload.h says what it does.
 */
#include <stdio.h>
#include <stdlib.h>

#include "primload.h"

int
main(int argc, char **argv)
{
    struct load *load = calloc(1, sizeof(*load));
    if (load == NULL) {
        fprintf(stderr, "primload: out of memory\n");
        return 1;
    }
    int status = primload_options_parse(argc, argv, &load->opt);
    if (status != 0) {
        free(load);
        return status < 0 ? 0 : status;
    }
    status = 1;
    const struct load_options *opt = &load->opt;
    atomic_init(&load->phase, PHASE_CONNECTING);
    atomic_init(&load->exit_code, 0);
    atomic_init(&load->welcomed, 0);
    atomic_init(&load->closed, 0);

    load->conns = calloc(opt->sessions, sizeof(*load->conns));
    load->threads = calloc(opt->threads, sizeof(*load->threads));
    if (load->conns == NULL || load->threads == NULL) {
        fprintf(stderr, "primload: out of memory\n");
        goto out_conns;
    }
    for (size_t k = 0; k < opt->threads; k++) {
        struct load_thread *t = &load->threads[k];
        t->load = load;
        t->index = k;
        t->first = k * opt->sessions / opt->threads;
        t->n_conns = (k + 1) * opt->sessions / opt->threads - t->first;
        atomic_init(&t->frames, 0);
        atomic_init(&t->gaps, 0);
        atomic_init(&t->goals_sent, 0);
        atomic_init(&t->reached, 0);
        for (size_t i = t->first; i < t->first + t->n_conns; i++)
            load->conns[i].thread = t;
    }
    for (size_t i = 0; i < opt->sessions; i++) {
        if (primload_conn_init(&load->conns[i], load, i) != 0) {
            fprintf(stderr, "primload: out of memory\n");
            goto out_conns;
        }
    }

    if (primload_run(load) != 0)
        goto out_clients;
    if (atomic_load(&load->exit_code) == 0 && primload_report_print(load) != 0)
        atomic_store(&load->exit_code, 1);
    status = atomic_load(&load->exit_code);
out_clients:
    for (size_t i = 0; i < opt->sessions; i++)
        prim_client_free(load->conns[i].client);
    for (size_t k = 0; k < opt->threads; k++)
        prim_client_loop_free(load->threads[k].loop);
out_conns:
    for (size_t i = 0; load->conns != NULL && i < opt->sessions; i++)
        primload_conn_fini(&load->conns[i]);
    free(load->conns);
    free(load->threads);
    free(load);
    return status;
}
