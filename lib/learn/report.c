/* SPDX-License-Identifier: MIT */
/*
 * report.c - the training report and the provenance as JSON, through jansson (report.h): the
 * one place that writes them. The model file carries both (model.c embeds the text).
 */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "private.h"
#include "report.h"

static json_t *
real_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *
reals(const double *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a != NULL && i < n; i++)
        json_array_append_new(a, real_or_null(v[i]));
    return a;
}

static json_t *
curves_dump(const struct prim__curve c[PRIM__METHODS])
{
    static const char *const names[PRIM__METHODS] = {"pca", "anechoic", "constrained"};
    json_t *o = json_object();
    for (int me = 0; me < PRIM__METHODS; me++)
        json_object_set_new(o, names[me],
                            json_pack("{s:o, s:o}", "action1", reals(c[me].action1, PRIM__CURVE_K),
                                      "all", reals(c[me].all, PRIM__CURVE_K)));
    return o;
}

/* How one grouping's curves were held out (train.c, curve_folds_of and curve_fold). */
static json_t *
curve_plan_dump(const struct prim__curve_plan *p, const char *group)
{
    char rule[160];
    snprintf(rule, sizeof(rule),
             strcmp(group, "take") == 0
                 ? "the r-th take that gave actions, in training order, in fold r mod %zu"
                 : "actor a, in order of first appearance, in fold a mod %zu",
             p->folds);
    return json_pack(
        "{s:s, s:I, s:s, s:s, s:I, s:I, s:{s:I, s:I}, s:{s:I, s:I}, s:{s:s}, "
        "s:{s:I, s:I, s:s}, s:{s:I, s:I, s:s, s:I}}",
        "held_out", group, "folds", (json_int_t)p->folds, "fold_of", rule, "trials",
        "the same for every method: it learns from the fold's training trials and is scored "
        "on its held-out trials, each at most as many as stated, evenly spaced",
        "train_trials_per_fold", (json_int_t)p->train, "scored_per_fold", (json_int_t)p->test,
        "trained", "action1", (json_int_t)p->trained[0], "all", (json_int_t)p->trained[1], "scored",
        "action1", (json_int_t)p->scored[0], "all", (json_int_t)p->scored[1], "pca", "held_out_fit",
        "weights only: the projection on the learned components", "constrained", "starts",
        (json_int_t)1, "iterations", (json_int_t)p->shared_iterations, "held_out_fit",
        "weights only, the learned shared delays kept", "anechoic", "starts", (json_int_t)1,
        "iterations", (json_int_t)p->free_iterations, "held_out_fit",
        "delays and weights, fitted on each held-out trial: one matching pursuit over the lag "
        "grid, then weights and delays alternately",
        "held_out_rounds", (json_int_t)p->free_rounds);
}

static json_t *
figures_dump(const struct prim__train_report *r)
{
    const struct prim__figures *f = &r->fig;
    json_t *sources = json_array();
    for (size_t j = 0; f->sources != NULL && j < r->n_sources; j++)
        json_array_append_new(sources, reals(&f->sources[j * r->n_samples], r->n_samples));
    json_t *actions = json_array();
    for (size_t a = 0; a < f->n_example; a++)
        json_array_append_new(actions, json_pack("{s:s, s:o, s:o}", "action",
                                                 prim__action_name(f->example_type[a]), "w0",
                                                 reals(f->example_w0[a], PRIM_JOINT_COUNT), "w1",
                                                 reals(f->example_w1[a], PRIM_JOINT_COUNT)));
    json_t *joints = json_array();
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        json_array_append_new(joints, json_string(prim_joint_name(j)));
    json_t *maps = json_object();
    static const char *const map_names[2] = {"action1", "action2"};
    for (int m = 0; m < 2; m++) {
        if (!f->map[m].present)
            continue;
        json_t *grid = json_array();
        for (int d = 0; d < PRIM__FIG_GRID; d++)
            json_array_append_new(grid, reals(f->map[m].w[d], PRIM__FIG_GRID));
        json_object_set_new(maps, map_names[m],
                            json_pack("{s:o, s:o, s:o}", "length_m", reals(f->map[m].length_m, 2),
                                      "duration_s", reals(f->map[m].duration_s, 2), "weight",
                                      grid));
    }
    return json_pack("{s:{s:o, s:s}, s:{s:s, s:o, s:o}, s:{s:s, s:o}}", "fig5", "sources", sources,
                     "nonperiodic", "cos(phi / 2)", "fig6", "take", f->example ? f->example : "",
                     "joints", joints, "actions", actions, "fig7", "output",
                     "weight of source 1 on the left hip's flexion (l_hip, x)", "maps", maps);
}

char *
prim__report_dump(const struct prim__train_report *r, int with_timing)
{
    json_t *takes = json_array();
    for (size_t i = 0; i < r->n_takes; i++) {
        const struct prim__take_summary *t = &r->takes[i];
        json_t *counts = json_object();
        for (int ty = 1; ty < PRIM__ACTION_TYPES; ty++)
            json_object_set_new(counts, prim__action_name(ty),
                                json_integer((json_int_t)t->counts[ty]));
        json_t *one = json_pack("{s:s, s:s, s:o}", "file", t->name ? t->name : "", "actor",
                                t->actor ? t->actor : "", "actions", counts);
        if (t->note[0])
            json_object_set_new(one, "note", json_string(t->note));
        if (t->curve_fold_actor != SIZE_MAX)
            json_object_set_new(one, "curve_folds",
                                json_pack("{s:I, s:I}", "q", (json_int_t)t->curve_fold_actor,
                                          "q_take", (json_int_t)t->curve_fold_take));
        json_array_append_new(takes, one);
    }
    static const char *const chosen_names[4] = {"action1", "action2", "action3", "all"};
    json_t *chosen = json_object();
    for (int i = 0; i < 4; i++) {
        const struct prim__chosen *c = &r->chosen[i];
        json_object_set_new(
            chosen, chosen_names[i],
            json_pack("{s:I, s:I, s:I, s:o, s:o, s:o}", "periodic", (json_int_t)c->periodic,
                      "nonperiodic", (json_int_t)c->nonperiodic, "instances",
                      (json_int_t)c->instances, "q", real_or_null(c->q), "q_take",
                      real_or_null(c->q_take), "q_train", real_or_null(c->q_train)));
    }
    json_t *cv = json_array();
    for (size_t f = 0; f < r->n_folds; f++) {
        const struct prim__fold *fold = &r->folds[f];
        json_t *files = json_array();
        for (size_t i = 0; i < r->n_takes; i++)
            if (r->takes[i].actor && strcmp(r->takes[i].actor, fold->actor) == 0)
                json_array_append_new(files, json_string(r->takes[i].name));
        json_array_append_new(cv, json_pack("{s:I, s:s, s:o, s:I, s:o, s:o}", "fold", (json_int_t)f,
                                            "held_out_actor", fold->actor, "held_out", files,
                                            "instances", (json_int_t)fold->instances, "q",
                                            real_or_null(fold->q_all), "q_action1",
                                            real_or_null(fold->q_action1)));
    }
    json_t *cv_take = json_array();
    for (size_t f = 0; f < r->n_take_folds; f++) {
        const struct prim__fold *fold = &r->take_folds[f];
        json_array_append_new(cv_take,
                              json_pack("{s:I, s:[s], s:I, s:o, s:o}", "fold", (json_int_t)f,
                                        "held_out", fold->actor, "instances",
                                        (json_int_t)fold->instances, "q", real_or_null(fold->q_all),
                                        "q_action1", real_or_null(fold->q_action1)));
    }
    json_t *paper_actors = json_array();
    for (size_t i = 0; i < r->n_paper; i++) {
        const struct prim__paper_actor *p = &r->paper[i];
        json_array_append_new(paper_actors,
                              json_pack("{s:s, s:I, s:I, s:o, s:o}", "actor", p->actor, "takes",
                                        (json_int_t)p->takes, "instances", (json_int_t)p->instances,
                                        "q_train", real_or_null(p->q_train), "q_take",
                                        real_or_null(p->q_take)));
    }
    /* Sect. 2.3 of the paper: one subject's straight approach walks, in-sample. */
    json_t *like_for_like = json_pack(
        "{s:s, s:{s:f, s:i, s:i, s:s}, s:o, s:{s:o}}", "kind", r->paper_kind, "paper", "q", 0.956,
        "periodic", 3, "nonperiodic", 1, "what", "one subject, straight approach walks, in-sample",
        "actors", paper_actors, "pooled", "q", real_or_null(r->chosen[3].q));
    json_t *svr = json_array();
    for (size_t j = 0; j < r->n_sources; j++) {
        const struct prim__svr_summary *s = &r->svr[j];
        json_array_append_new(svr, json_pack("{s:o, s:o, s:o, s:o, s:o, s:o, s:I}", "c",
                                             real_or_null(s->c), "gamma", real_or_null(s->gamma),
                                             "epsilon", real_or_null(s->epsilon), "cv_rmse",
                                             real_or_null(s->cv_rmse), "rmse_on_cycle",
                                             real_or_null(s->rmse_on_cycle), "rmse_off_cycle",
                                             real_or_null(s->rmse_off_cycle), "support_vectors",
                                             (json_int_t)s->n_sv));
    }
    json_t *lwlr = json_object();
    for (int ty = 1; ty < PRIM__ACTION_TYPES; ty++)
        if (r->lwlr[ty].instances > 0)
            json_object_set_new(lwlr, prim__action_name(ty),
                                json_pack("{s:I, s:I, s:o, s:o}", "instances",
                                          (json_int_t)r->lwlr[ty].instances, "other_hand",
                                          (json_int_t)r->lwlr[ty].other_hand, "bandwidth",
                                          real_or_null(r->lwlr[ty].bandwidth), "loo_rmse",
                                          real_or_null(r->lwlr[ty].loo_rmse)));
    char kind[1024];
    snprintf(kind, sizeof(kind),
             "residual after each trial's means and non-periodic source are removed (Fig. 4); "
             "curves held out by %zu folds of whole actors (q, q_centred) and by %zu folds of "
             "whole takes (q_take, q_centred_take), each actor or take out exactly once "
             "(takes[].curve_folds); in every fold PCA, shared delays and free delays learn "
             "from the same training trials (at most %zu, evenly spaced) and are scored on the "
             "same held-out trials (at most %zu, evenly spaced), PCA and shared delays fitting "
             "only the weights of a held-out trial, free delays its delays as well (curves); "
             "the chosen model with each actor (q, cv) and each take (q_take, cv_take) left "
             "out alone, on every trial, its shared delays fitted as in the curves (one start, "
             "%d iterations); q_train: the shipped model in-sample, fitted from %d starts of up "
             "to %d iterations",
             r->curve_actor.folds, r->curve_take.folds, r->curve_actor.train, r->curve_actor.test,
             r->curve_actor.shared_iterations, r->model_starts, r->model_iterations);
    json_t *doc = json_pack(
        "{s:I, s:o, s:s, s:o, s:o, s:o, s:o, s:o, s:o, s:s, s:o, s:o, s:o, s:o, s:o, s:o}",
        "samples", (json_int_t)r->n_samples, "takes", takes, "q_kind", kind, "curves",
        json_pack("{s:o, s:o}", "q", curve_plan_dump(&r->curve_actor, "actor"), "q_take",
                  curve_plan_dump(&r->curve_take, "take")),
        "q", curves_dump(r->q), "q_centred", curves_dump(r->q_centred), "q_take",
        curves_dump(r->q_take), "q_centred_take", curves_dump(r->q_centred_take), "chosen", chosen,
        "cv_kind", "leave one actor out", "cv", cv, "cv_take", cv_take, "svr", svr, "lwlr", lwlr,
        "comfort_m", real_or_null(r->comfort_m), "omega_rad_s", real_or_null(r->omega_rad_s));
    if (doc != NULL)
        json_object_set_new(doc, "like_for_like", like_for_like);
    else
        json_decref(like_for_like);
    if (doc != NULL)
        json_object_set_new(doc, "figures", figures_dump(r));
    if (doc != NULL && with_timing)
        json_object_set_new(doc, "seconds", json_real(r->seconds));
    char *text =
        doc ? json_dumps(doc, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9)) : NULL;
    json_decref(doc);
    return text;
}

char *
prim__provenance_dump(const struct prim_train_options *opt, size_t n_samples)
{
    json_t *takes = json_array();
    for (size_t i = 0; takes != NULL && i < opt->n_takes; i++) {
        const struct prim_train_take *t = &opt->takes[i];
        json_array_append_new(takes, json_pack("{s:s, s:s, s:s}", "file",
                                               t->name   ? t->name
                                               : t->path ? t->path
                                                         : "",
                                               "actor", t->actor ? t->actor : "", "licence",
                                               t->licence ? t->licence : ""));
    }
    json_t *doc = json_pack("{s:s, s:s, s:I, s:I, s:o}", "tool", "prim train", "arguments",
                            opt->arguments ? opt->arguments : "", "samples", (json_int_t)n_samples,
                            "seed", (json_int_t)(opt->seed ? opt->seed : 1UL), "takes", takes);
    char *text = doc ? json_dumps(doc, JSON_PRESERVE_ORDER) : NULL;
    json_decref(doc);
    return text;
}
