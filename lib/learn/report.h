/* SPDX-License-Identifier: MIT */
/*
 * report.h - what training measured, for the report (DESIGN.md, `prim train --report`), and
 * where a model came from (its provenance): train.c fills them, report.c writes them as JSON.
 */
#ifndef PRIM_REPORT_H
#define PRIM_REPORT_H

#include <stddef.h>

#include "prim.h"
#include "action.h"

#define PRIM__CURVE_K 8 /* Fig. 4: 1 to 8 sources */

enum prim__method {
    PRIM__METHOD_PCA,
    PRIM__METHOD_ANECHOIC,
    PRIM__METHOD_CONSTRAINED,
    PRIM__METHODS
};

/* Q at k = 1..8 sources, for normal steps and for all actions pooled. */
struct prim__curve {
    double action1[PRIM__CURVE_K];
    double all[PRIM__CURVE_K];
};

struct prim__take_summary {
    const char *name; /* borrowed from the options */
    const char *actor;
    size_t counts[PRIM__ACTION_TYPES]; /* action instances by type */
    char note[256];                    /* why it gave nothing, or empty */
    /* The Fig. 4 curves' fold holding this take out: by actor (q), by take (q_take);
     * SIZE_MAX for a take that gave no action. */
    size_t curve_fold_actor, curve_fold_take;
};

/*
 * How the Fig. 4 curves were held out, for the report to say exactly what was done. Every
 * method learns from the same trials and is scored on the same trials in each fold.
 */
struct prim__curve_plan {
    size_t folds;          /* whole actors (q) or whole takes (q_take), each out exactly once */
    size_t train;          /* training trials learned from a fold, at most (evenly spaced) */
    size_t test;           /* held-out trials scored a fold, at most (evenly spaced) */
    int free_rounds;       /* rounds of the free-delay model's held-out delays and weights */
    int free_iterations;   /* its iterations (one start, the principal components) */
    int shared_iterations; /* the shared-delay model's (one start, the principal components) */
    size_t trained[2];     /* trials learned from, summed over the folds: action1, all */
    size_t scored[2];      /* trials scored, summed over the folds: action1, all */
};

/* One cross-validation fold of the chosen model: an actor or a take held out. */
struct prim__fold {
    const char *actor; /* the held-out actor, or take */
    double q_action1;  /* steps of that actor, 3 + 1 sources */
    double q_all;      /* all its actions, the model's sources */
    size_t instances;
};

struct prim__chosen {
    size_t periodic, nonperiodic, instances;
    double q;       /* held out, leave one actor out */
    double q_take;  /* held out, leave one take out */
    double q_train; /* on the training trials themselves */
};

/*
 * The paper's Q like for like (Sect. 2.3: 95.6 % for one subject's straight approach walks,
 * in-sample, 3 + 1 sources): one actor's straight steps (prim__train_report.like_for_like
 * says which), their in-sample Q and their Q with each of the actor's takes held out.
 */
struct prim__paper_actor {
    const char *actor; /* borrowed */
    size_t instances, takes;
    double q_train; /* in-sample */
    double q_take;  /* each take held out; NAN for an actor with one take */
};

struct prim__svr_summary {
    double c, gamma, epsilon, cv_rmse, rmse_on_cycle, rmse_off_cycle;
    size_t n_sv;
};

struct prim__lwlr_summary {
    size_t instances;
    size_t other_hand; /* ADAPT: instances reaching with the chain foot's hand, left out */
    double bandwidth, loo_rmse;
};

#define PRIM__FIG_ACTIONS 16
#define PRIM__FIG_GRID 21

/* What the report's figures draw (the paper's Fig. 5, 6 and 7 on our data). */
struct prim__figures {
    double *sources; /* owned, n_sources * n_samples: Fig. 5 */
    /* Fig. 6: one take's actions, per joint the norm of the 3 weights of s0 and of the
     * first periodic source. */
    const char *example;
    size_t n_example;
    enum prim__action_type example_type[PRIM__FIG_ACTIONS];
    double example_w0[PRIM__FIG_ACTIONS][PRIM_JOINT_COUNT];
    double example_w1[PRIM__FIG_ACTIONS][PRIM_JOINT_COUNT];
    /* Fig. 7: the LWLR map from step length and duration to the first source's weight of
     * the left hip's flexion (signal 3 l_hip + 0), for action 1 and action 2. */
    struct {
        bool present;
        double length_m[2], duration_s[2];
        double w[PRIM__FIG_GRID][PRIM__FIG_GRID]; /* [duration][length] */
    } map[2];
};

struct prim__train_report {
    size_t n_samples, n_takes;
    struct prim__take_summary *takes; /* owned, n_takes */
    /* Fig. 4 kind, residual after m and s0; whole actors held out (q) and whole takes (q_take) */
    struct prim__curve q[PRIM__METHODS], q_take[PRIM__METHODS];
    /* the same on the whole centred trajectories */
    struct prim__curve q_centred[PRIM__METHODS], q_centred_take[PRIM__METHODS];
    struct prim__curve_plan curve_actor, curve_take;
    struct prim__chosen chosen[4]; /* action1, action2, action3, all */
    size_t n_paper;
    struct prim__paper_actor *paper; /* owned: every actor with straight steps */
    char paper_kind[512];            /* how their rows were made */
    size_t n_folds;
    struct prim__fold *folds; /* owned: each actor out */
    size_t n_take_folds;
    struct prim__fold *take_folds; /* owned: each take out */
    size_t n_sources;
    struct prim__svr_summary svr[8];
    struct prim__lwlr_summary lwlr[PRIM__ACTION_TYPES];
    double comfort_m, omega_rad_s;
    int model_starts, model_iterations; /* the shipped model's demixing budget */
    struct prim__figures fig;
    double seconds; /* wall time; not written into the model */
};

/* The report as JSON text (free()); with_timing false leaves "seconds" out. NULL on ENOMEM. */
char *prim__report_dump(const struct prim__train_report *r, int with_timing);

/* Where a model trained with opt on n_samples samples a period came from: the tool, its
 * arguments, the samples, the seed and every take with its actor and licence, as JSON text
 * (free()). NULL on ENOMEM. */
char *prim__provenance_dump(const struct prim_train_options *opt, size_t n_samples);

#endif /* PRIM_REPORT_H */
