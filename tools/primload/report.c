/* SPDX-License-Identifier: MIT */
/*
 * report.c - what primload measures beyond a connection's counts, and its report: the error
 * codes the server answered with, the daemon's CPU time and memory from /proc (--pid), and
 * the JSON report on stdout once every thread has been joined, its intervals the quantiles of
 * the connections' histograms merged.
 */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "primload.h"

void
primload_count_error(struct error_table *table, const char *code, uint64_t n)
{
    if (strlen(code) >= sizeof(table->e[0].code))
        code = "other";
    for (;;) {
        for (size_t i = 0; i < table->n; i++) {
            if (strcmp(table->e[i].code, code) == 0) {
                table->e[i].n += n;
                return;
            }
        }
        if (table->n < ERRORS_MAX - 1 || strcmp(code, "other") == 0)
            break;
        code = "other"; /* the last slot is kept for it */
    }
    if (table->n == ERRORS_MAX) /* only when "other" is not in it: cannot happen */
        return;
    struct error_count *e = &table->e[table->n++];
    snprintf(e->code, sizeof(e->code), "%s", code);
    e->n = n;
}

/* ---- /proc figures of the daemon ---- */

struct proc_sample
primload_proc_sample(long pid)
{
    struct proc_sample s = {.at_s = now_s()};
    char path[64], line[1024];
    snprintf(path, sizeof(path), "/proc/%ld/stat", pid);
    FILE *f = fopen(path, "r");
    if (f == NULL)
        return s;
    size_t n = fread(line, 1, sizeof(line) - 1, f);
    fclose(f);
    line[n] = '\0';
    /* the command name may hold spaces and parentheses: the fields start after the last ')' */
    const char *p = strrchr(line, ')');
    unsigned long long utime, stime;
    if (p == NULL || sscanf(p + 1, " %*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &utime,
                            &stime) != 2)
        return s;
    s.cpu_ticks = utime + stime;

    snprintf(path, sizeof(path), "/proc/%ld/status", pid);
    f = fopen(path, "r");
    if (f == NULL)
        return s;
    long kb = -1;
    while (fgets(line, sizeof(line), f) != NULL) {
        if (strncmp(line, "VmRSS:", 6) == 0) {
            kb = strtol(line + 6, NULL, 10);
            break;
        }
    }
    fclose(f);
    if (kb < 0)
        return s;
    s.rss_mb = (double)kb / 1024.0;
    s.ok = true;
    return s;
}

/* ---- the report ---- */

static double
round3(double x)
{
    return round(x * 1e3) / 1e3;
}

/* The q-quantile of a histogram of total intervals, the middle of its bin, within [lo, hi]. */
static double
hist_quantile(const uint64_t *hist, uint64_t total, double q, double lo, double hi)
{
    if (total == 0)
        return 0.0;
    uint64_t rank = (uint64_t)ceil(q * (double)total), sum = 0;
    if (rank < 1)
        rank = 1;
    for (size_t b = 0; b < HIST_BINS; b++) {
        sum += hist[b];
        if (sum >= rank) {
            double v = b == HIST_BINS - 1 ? hi : ((double)b + 0.5) * HIST_BIN_MS;
            return v < lo ? lo : v > hi ? hi : v;
        }
    }
    return hi;
}

/* After every thread has been joined. */
static json_t *
report(const struct load *load)
{
    const struct load_options *opt = &load->opt;
    uint64_t *all = calloc(HIST_BINS, sizeof(*all)), *one = calloc(HIST_BINS, sizeof(*one));
    if (all == NULL || one == NULL) {
        free(all);
        free(one);
        return NULL;
    }
    uint64_t frames = 0, gaps = 0, stale = 0, bad = 0, intervals = 0, ramp_frames = 0,
             ramp_gaps = 0;
    double expected = 0.0, lo = 0.0, hi = 0.0, worst_p99 = 0.0;
    for (size_t i = 0; i < opt->sessions; i++) {
        const struct conn *c = &load->conns[i];
        frames += c->frames;
        gaps += c->gaps;
        ramp_frames += c->ramp_frames;
        ramp_gaps += c->ramp_gaps;
        stale += c->stale;
        bad += c->client != NULL ? prim_client_malformed(c->client) : 0;
        expected += c->rate_hz;
        if (c->intervals == 0)
            continue;
        for (size_t b = 0; b < HIST_BINS; b++) {
            one[b] = c->hist[b];
            all[b] += c->hist[b];
        }
        double p99 = hist_quantile(one, c->intervals, 0.99, c->min_ms, c->max_ms);
        if (p99 > worst_p99)
            worst_p99 = p99;
        if (intervals == 0 || c->min_ms < lo)
            lo = c->min_ms;
        if (intervals == 0 || c->max_ms > hi)
            hi = c->max_ms;
        intervals += c->intervals;
    }
    double window_s = load->stop_s - load->t0_s;

    uint64_t spawns = 0, goals = 0, reached = 0, lost = 0;
    struct error_table all_errors = {.n = 0};
    for (size_t i = 0; i < opt->threads; i++) {
        const struct load_thread *t = &load->threads[i];
        spawns += t->spawns_sent;
        goals += atomic_load(&t->goals_sent);
        reached += atomic_load(&t->reached);
        lost += t->lost;
        for (size_t k = 0; k < t->errors.n; k++)
            primload_count_error(&all_errors, t->errors.e[k].code, t->errors.e[k].n);
    }
    json_t *errors = json_object();
    for (size_t i = 0; i < all_errors.n; i++)
        json_object_set_new(errors, all_errors.e[i].code,
                            json_integer((json_int_t)all_errors.e[i].n));

    json_t *r = json_object();
    json_object_set_new(r, "url", json_string(opt->url));
    json_object_set_new(r, "sessions", json_integer((json_int_t)opt->sessions));
    json_object_set_new(r, "agents_per_session", json_integer((json_int_t)opt->agents));
    json_object_set_new(r, "seconds", json_real(opt->seconds));
    json_object_set_new(r, "measured_s", json_real(round3(window_s)));
    json_object_set_new(r, "format", json_string(opt->format == LOAD_BINARY ? "binary" : "json"));
    json_object_set_new(r, "seed", json_integer((json_int_t)opt->seed));
    json_object_set_new(r, "threads", json_integer((json_int_t)opt->threads));
    json_object_set_new(r, "frames_received", json_integer((json_int_t)frames));
    json_object_set_new(r, "frames_per_s",
                        json_real(round3(window_s > 0 ? (double)frames / window_s : 0.0)));
    json_object_set_new(r, "expected_frames_per_s", json_real(round3(expected)));
    json_object_set_new(r, "gaps", json_integer((json_int_t)gaps));
    json_object_set_new(
        r, "gap_fraction",
        json_real(frames + gaps > 0 ? (double)gaps / (double)(frames + gaps) : 0.0));
    json_t *iv = json_object();
    json_object_set_new(iv, "p50", json_real(round3(hist_quantile(all, intervals, 0.5, lo, hi))));
    json_object_set_new(iv, "p99", json_real(round3(hist_quantile(all, intervals, 0.99, lo, hi))));
    json_object_set_new(iv, "max", json_real(round3(hi)));
    json_object_set_new(r, "interval_ms", iv);
    json_object_set_new(r, "per_viewer_p99_ms_max", json_real(round3(worst_p99)));
    json_t *ramp = json_object();
    json_object_set_new(ramp, "seconds", json_real(round3(load->t0_s - load->ramp_t0_s)));
    json_object_set_new(ramp, "frames", json_integer((json_int_t)ramp_frames));
    json_object_set_new(ramp, "gaps", json_integer((json_int_t)ramp_gaps));
    json_object_set_new(r, "ramp", ramp);
    json_object_set_new(r, "errors", errors);
    json_object_set_new(r, "spawns_sent", json_integer((json_int_t)spawns));
    json_object_set_new(r, "goals_sent", json_integer((json_int_t)goals));
    json_object_set_new(r, "reached", json_integer((json_int_t)reached));
    json_object_set_new(r, "stale_frames", json_integer((json_int_t)stale));
    json_object_set_new(r, "bad_frames", json_integer((json_int_t)bad));
    json_object_set_new(r, "connections_lost", json_integer((json_int_t)lost));
    if (opt->pid > 0) {
        json_t *d = json_object();
        const struct proc_sample *a = &load->proc_start, *b = &load->proc_end;
        json_object_set_new(d, "pid", json_integer(opt->pid));
        if (a->ok && b->ok && b->at_s > a->at_s) {
            double cpu_s = (double)(b->cpu_ticks - a->cpu_ticks) / (double)sysconf(_SC_CLK_TCK);
            json_object_set_new(d, "cpu_percent",
                                json_real(round3(100.0 * cpu_s / (b->at_s - a->at_s))));
            json_object_set_new(d, "rss_mb", json_real(round3(b->rss_mb)));
            json_object_set_new(d, "rss_mb_start", json_real(round3(a->rss_mb)));
        } else {
            json_object_set_new(d, "error", json_string("could not read /proc of the daemon"));
        }
        json_object_set_new(r, "daemon", d);
    }
    free(all);
    free(one);
    return r;
}

int
primload_report_print(const struct load *load)
{
    int status = 0;
    json_t *r = report(load);
    if (r == NULL || json_dumpf(r, stdout, JSON_INDENT(2) | JSON_REAL_PRECISION(6)) != 0) {
        fprintf(stderr, "primload: cannot write the report\n");
        status = 1;
    } else {
        fputc('\n', stdout);
    }
    json_decref(r);
    return status;
}
