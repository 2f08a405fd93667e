/* SPDX-License-Identifier: MIT */
/*
 * model.h - the learned model in memory, and its file (models/NAME.json, through jansson; the
 * training report and the provenance it carries are written by learn/report.c).
 *
 * What the online half needs (DESIGN.md, "The method, as built"): the skeleton, the shared
 * periodic sources and their delays (Eq. 1), the SVR maps from oscillator state to each
 * source, the oscillator frequency, for every action type its default weights and means and
 * the LWLR map from step parameters to them, the comfort distance and the ranges of step
 * lengths and durations found in the data; and what `prim eval` needs: the PCA components
 * of the same training takes. Plus the provenance (takes, licences, arguments) and the
 * training report without timings, so that a model trained twice is the same file.
 *
 * A loaded model is immutable and reference-counted: sessions hold a reference, so a model
 * replaced by a reload lives until its last user lets go. Any thread may read it.
 */
#ifndef PRIM_MODEL_H
#define PRIM_MODEL_H

#include <stdbool.h>
#include <stddef.h>

#include "lwlr.h"
#include "prim.h"
#include "runtime.h"
#include "action.h"
#include "signals.h"
#include "svr.h"

#define PRIM__MODEL_FORMAT "prim-model"
#define PRIM__MODEL_VERSION 1
#define PRIM__MODEL_MAX_SOURCES 8

/*
 * One action type. Its output vector (what LWLR maps to, and the defaults) is laid out as
 * means (51), then the s0 weights (51), then the periodic weights (51 x n_sources, signal
 * major: [i * n_sources + j]).
 */
struct prim__action_model {
    bool present;             /* the data had instances of this type */
    size_t n_sources;         /* periodic sources it mixes: the first n of the model's */
    size_t n_instances;
    size_t n_inputs;          /* LWLR inputs: length_m, duration_s[, reach_height_m (ADAPT,
                               * REACH) or turn_rad (START, STEP)] */
    double *defaults;         /* owned, n_outputs: the instances' mean */
    double *contact;          /* owned, 2 * n_samples, or NULL (a model before it): how often
                               * each foot (left, then right) is on the floor at each sample
                               * of the period, over the instances, 0 to 1 */
    struct prim__lwlr lwlr;   /* inputs -> outputs */
    double loo_rmse;          /* LWLR leave-one-out error, in output units (rad) */
    double length_m[2];       /* range in the data: min, max */
    double duration_s[2];
    double reach_height_m[2]; /* ADAPT, REACH only */
};

/* The length of an action's output vector. */
static inline size_t
prim__action_outputs(size_t n_sources)
{
    return PRIM__SIGNALS * (2 + n_sources);
}

struct prim_model {
    int refs;                 /* atomic; starts at 1 */
    size_t n_samples;         /* samples per action instance the sources were learned on */
    double offsets[PRIM_JOINT_COUNT][3]; /* metres: the training actors' mean skeleton */
    double ends[PRIM_JOINT_COUNT][3];
    double heels[2][3];       /* metres: the left and the right heel in their ankle's frame,
                               * where the foot meets the floor under the ankle standing flat
                               * (the data's mean); the toe is the ankle's end */
    double omega_rad_s;       /* the leading oscillator's frequency: 2 pi / mean cycle */
    size_t n_sources;         /* periodic sources, <= PRIM__MODEL_MAX_SOURCES */
    double *sources;          /* owned, n_sources * n_samples, each of unit norm */
    double *delays;           /* owned, PRIM__SIGNALS * n_sources, samples [i * J + j] */
    struct prim__svr *svr[PRIM__MODEL_MAX_SOURCES]; /* owned, the map f_j(x, y) */
    struct prim__action_model actions[PRIM__ACTION_TYPES]; /* by type; [0] unused */
    double comfort_m;         /* stance-to-goal distance of the reach, from the data */
    double reach_height_m;    /* the typical target height */
    size_t n_pca;             /* PCA components for prim eval, k * n_samples */
    double *pca;              /* owned */
    char *provenance;         /* owned JSON text: takes, licences, arguments */
    char *report;             /* owned JSON text: the training report, without timings */
    struct prim__runtime *runtime; /* owned: what agents derive from the rest, built by
                                    * prim_model_load() and prim_train(), not by the parser */
};

/* A zeroed model with one reference; NULL on allocation failure. */
struct prim_model *prim__model_new(void);

/* Parses a model from JSON text (the fuzz target's entry). */
int prim__model_parse(const char *name, const char *text, size_t len, struct prim_model **out,
                      struct prim_error *err);

#endif /* PRIM_MODEL_H */
