/* SPDX-License-Identifier: MIT */
/*
 * train.c - the learning pipeline of `prim train` (DESIGN.md, "Data flow"; the paper's
 * sections 2.2, 2.3 and 2.5), composed from the numeric modules below it:
 *
 *   takes -> clips (retarget.c) -> actions (segment.c) -> trials: 51 signals x N samples
 *   (signals.c) -> per trial, means m and the s0 weights that close each signal into a
 *   period (nonperiodic.c) -> the step-wise regression: 3 periodic sources with shared
 *   delays from the normal steps, 2 more from the residual of the adaptive steps (demix.c),
 *   weights re-fitted for every other action (refit.c) -> SVR maps from oscillator state to
 *   each source (svr.c) -> LWLR maps from step parameters to each action type's means and
 *   weights (lwlr.c) -> the model.
 *
 * Quality is measured on data the fit has not seen: the Fig. 4 curves (PCA, unconstrained and
 * constrained anechoic demixing at 1..8 sources) over folds of whole actors and, separately,
 * of whole takes; the chosen model with every actor, and every take, left out alone.
 * Everything runs in a fixed order with seeds derived from the options' seed (imports on two
 * threads, then the model and every fold as jobs on two threads, their results combined in
 * take and fold order), so the same options give the same model, bit for bit.
 */
#include <inttypes.h>
#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "clip.h"
#include "demix.h"
#include "lwlr.h"
#include "model.h"
#include "pca.h"
#include "private.h"
#include "report.h"
#include "segment.h"
#include "signals.h"
#include "runtime.h"
#include "svr.h"
#include "trial.h"

#define DEFAULT_SAMPLES 64
#define STEP_SOURCES 3  /* the paper's action 1 */
#define ADAPT_SOURCES 2 /* learned from action 2's residual */
/*
 * Demixing budgets. The model: 4 starts (the principal components and 3 random) of up to
 * 300 iterations. Cross-validation refits hundreds of times (every actor out, 1 to 8
 * sources, two models, two sets), so each fit starts once, from the principal components,
 * and stops after 40 iterations; the report says which figure comes from which. The two
 * differ: the model's winning start, judged by its own cost, scores lower after the ridge
 * refit (in-sample Q of all actions 0.905, against 0.942 for the folds' procedure fitted to
 * every trial), but a model fitted the folds' way moves the synthesis tuned on this one.
 */
#define MODEL_RESTARTS 4
#define MODEL_ITERATIONS 300
#define CV_RESTARTS 1
#define CV_ITERATIONS 40
#define SVR_UPSAMPLE 4  /* training phases per source sample */

/* One time-normalized action instance. */
struct trial {
    enum prim__action_type type;
    size_t take, actor;
    double length_m, duration_s, height_m;
    double turn_rad;  /* how far the hips turn over it, + to the left after mirroring */
    double comfort_m; /* REACH: hips at the start to the hand's extreme, horizontal; or (double)NAN */
    bool straight;    /* a STEP of a straight walk (is_straight_step) */
    int hand;         /* ADAPT, REACH: the reaching hand after mirroring, 0 left, 1 right; or -1 */
    double *x;        /* owned, PRIM__SIGNALS * n_samples */
    double *contact;  /* owned, 2 * n_samples: each foot (left, right after mirroring) on the
                       * floor at each sample, 0 to 1 (between frames, interpolated) */
};

struct trainer {
    const struct prim_train_options *opt;
    struct prim_error *err;
    size_t n;                 /* samples per trial */
    struct trial *trials;     /* owned */
    size_t n_trials;
    size_t n_actors;
    const char **actors;      /* borrowed names, n_actors */
    double offsets[PRIM_JOINT_COUNT][3], ends[PRIM_JOINT_COUNT][3]; /* summed, then mean */
    size_t n_clips;
    double heel_sum[3]; /* the left heel in its ankle's frame, the right one's mirrored: summed
                         * over the flat-stance frames of every take */
    size_t heel_frames;
    struct prim__train_report *report;
};

static void
progress(struct trainer *tr, const char *stage, const char *detail, size_t done, size_t total)
{
    if (tr->opt->progress)
        tr->opt->progress(tr->opt->progress_ctx, stage, detail, done, total);
}

/* ---- Jobs on two threads ------------------------------------------------------------- */

/*
 * Imports, the model and the cross-validation folds are independent, so they run on up to
 * CV_THREADS threads (the machines prim trains on have two cores). Each job writes only its
 * own result; results are combined in job order afterwards, so nothing depends on which
 * thread ran what.
 */
#define CV_THREADS 2

struct parallel {
    void (*job)(void *ctx, size_t i); /* runs job i; must not touch other jobs' results */
    void *ctx;
    size_t n, next;
    pthread_mutex_t lock;
};

static void *
parallel_worker(void *arg)
{
    struct parallel *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        size_t i = p->next++;
        pthread_mutex_unlock(&p->lock);
        if (i >= p->n)
            return NULL;
        p->job(p->ctx, i);
    }
}

static void
run_parallel(size_t n, void (*job)(void *ctx, size_t i), void *ctx)
{
    struct parallel p = {job, ctx, n, 0, PTHREAD_MUTEX_INITIALIZER};
    pthread_t threads[CV_THREADS];
    size_t started = 0;
    for (; started < CV_THREADS; started++)
        if (pthread_create(&threads[started], NULL, parallel_worker, &p) != 0)
            break;
    if (started == 0)
        parallel_worker(&p); /* no threads to be had: this one does it all */
    for (size_t i = 0; i < started; i++)
        pthread_join(threads[i], NULL);
    pthread_mutex_destroy(&p.lock);
}

/* Progress from worker threads, one call at a time. */
static pthread_mutex_t progress_lock = PTHREAD_MUTEX_INITIALIZER;

static void
progress_locked(struct trainer *tr, const char *stage, const char *detail, size_t done,
                size_t total)
{
    pthread_mutex_lock(&progress_lock);
    progress(tr, stage, detail, done, total);
    pthread_mutex_unlock(&progress_lock);
}

/* ---- Import: takes to trials ---------------------------------------------------------- */

static size_t
actor_index(struct trainer *tr, const char *actor)
{
    const char *name = actor ? actor : "unknown";
    for (size_t a = 0; a < tr->n_actors; a++)
        if (strcmp(tr->actors[a], name) == 0)
            return a;
    tr->actors[tr->n_actors] = name;
    return tr->n_actors++;
}

/*
 * Each foot's contact over action a at n samples, as prim__clip_sample_signals samples its
 * period (sample k at first + k (last - first) / n), the feet swapped when it is mirrored.
 */
static void
sample_contact(const struct prim__segmentation *seg, const struct prim__action *a, bool mirror,
               size_t n, double *out)
{
    for (int foot = 0; foot < 2; foot++) {
        const unsigned char *c = &seg->contact[(size_t)foot * seg->n_frames];
        double *o = &out[(size_t)(mirror ? 1 - foot : foot) * n];
        for (size_t k = 0; k < n; k++) {
            double x = (double)a->first + (double)k / (double)n * (double)(a->last - a->first);
            size_t f = (size_t)floor(x);
            double u = x - (double)f;
            o[k] = (1.0 - u) * c[f] + (f + 1 < seg->n_frames ? u * c[f + 1] : 0.0);
        }
    }
}

/*
 * A step of a straight walk, as the paper's approach walks are: it turns the hips less than
 * STRAIGHT_TURN_RAD and travels within STRAIGHT_AIM_RAD of where they face (no side steps).
 */
#define STRAIGHT_TURN_RAD 0.15
#define STRAIGHT_AIM_RAD 0.35

static bool
is_straight_step(const struct prim_clip *clip, const struct prim__action *a)
{
    if (a->type != PRIM__ACTION_STEP)
        return false;
    double turn = prim__clip_turn(clip, a->first, a->last);
    const double *r0 = &clip->root[a->first * 3], *r1 = &clip->root[a->last * 3];
    double facing = prim__heading(&clip->rot[a->first * PRIM_JOINT_COUNT * 4]) + 0.5 * turn;
    double aim = remainder(atan2(r1[0] - r0[0], r1[2] - r0[2]) - facing, PRIM_TAU);
    return fabs(turn) < STRAIGHT_TURN_RAD && fabs(aim) < STRAIGHT_AIM_RAD;
}

/* The horizontal distance from the hips at a reach's start to the hand at its extreme. */
static double
reach_comfort(const struct prim_clip *clip, const struct prim__action *a)
{
    double pos[PRIM_JOINT_COUNT][3];
    prim_clip_positions(clip, a->extreme, pos);
    const double *hand = pos[a->hand == 0 ? PRIM_JOINT_L_WRIST : PRIM_JOINT_R_WRIST];
    const double *root = &clip->root[a->first * 3];
    return hypot(hand[0] - root[0], hand[2] - root[2]);
}

static int
add_trials(struct trainer *tr, size_t take, const struct prim_clip *clip,
           const struct prim__segmentation *seg)
{
    struct trial *grown =
        prim__reallocarray(tr->trials, tr->n_trials + seg->n_actions, sizeof(*grown));
    if (grown == NULL)
        return PRIM_ENOMEM;
    tr->trials = grown;
    size_t actor = actor_index(tr, tr->opt->takes[take].actor);
    for (size_t i = 0; i < seg->n_actions; i++) {
        const struct prim__action *a = &seg->actions[i];
        struct trial *t = &tr->trials[tr->n_trials];
        memset(t, 0, sizeof(*t));
        t->x = prim__reallocarray2(NULL, PRIM__SIGNALS, tr->n, sizeof(double));
        t->contact = prim__reallocarray(NULL, 2 * tr->n, sizeof(double));
        tr->n_trials++;
        if (t->x == NULL || t->contact == NULL)
            return PRIM_ENOMEM;
        /* One frame for all (trial.h); the feet and the hand follow the signals. */
        int rc = prim__trial_sample(clip, a, tr->n, t->x);
        if (rc != 0)
            return rc;
        bool mirror = prim__trial_mirrored(a);
        sample_contact(seg, a, mirror, tr->n, t->contact);
        t->hand = a->hand < 0 ? -1 : mirror ? 1 - a->hand : a->hand;
        t->type = a->type;
        t->take = take;
        t->actor = actor;
        t->length_m = a->length_m;
        t->duration_s = a->duration_s;
        t->height_m = a->reach_height_m;
        t->turn_rad = (mirror ? -1.0 : 1.0) * prim__clip_turn(clip, a->first, a->last);
        t->comfort_m = a->type == PRIM__ACTION_REACH ? reach_comfort(clip, a) : (double)NAN;
        t->straight = is_straight_step(clip, a);
        tr->report->takes[take].counts[a->type]++;
    }
    return 0;
}

/* One take read, retargeted and cut, on any thread; its trials are added in take order. */
struct import_job {
    struct prim_clip *clip; /* owned until add_trials */
    struct prim__segmentation seg;
    struct prim_error err;
    int rc;
};

struct import_jobs {
    struct trainer *tr;
    struct import_job *jobs; /* [first, first + n) of the takes */
    size_t first;
};

static void
import_job_run(void *ctx, size_t i)
{
    struct import_jobs *ij = ctx;
    struct import_job *job = &ij->jobs[i];
    const struct prim_train_take *tk = &ij->tr->opt->takes[ij->first + i];
    progress_locked(ij->tr, "import", tk->name ? tk->name : tk->path, ij->first + i,
                    ij->tr->opt->n_takes);
    struct prim_take *take = NULL;
    job->rc = prim_take_load(tk->path, tk->asf, &take, &job->err);
    if (job->rc == 0)
        job->rc = prim_clip_from_take(take, &job->clip, &job->err);
    if (job->rc == 0)
        job->rc = prim__segment_clip(job->clip, &job->seg);
    prim_take_free(take);
}

/* Takes are read IMPORT_BATCH at a time, so that only that many clips are held at once. */
#define IMPORT_BATCH 16

static int
import_takes(struct trainer *tr)
{
    const struct prim_train_options *opt = tr->opt;
    struct import_job jobs[IMPORT_BATCH];
    int rc = 0;
    for (size_t first = 0; first < opt->n_takes; first += IMPORT_BATCH) {
        size_t n = opt->n_takes - first < IMPORT_BATCH ? opt->n_takes - first : IMPORT_BATCH;
        memset(jobs, 0, sizeof(jobs));
        struct import_jobs ij = {tr, jobs, first};
        run_parallel(n, import_job_run, &ij);
        for (size_t b = 0; b < n; b++) {
            size_t i = first + b;
            struct import_job *job = &jobs[b];
            const struct prim_train_take *tk = &opt->takes[i];
            struct prim__take_summary *sum = &tr->report->takes[i];
            sum->name = tk->name ? tk->name : tk->path;
            sum->actor = tk->actor ? tk->actor : "unknown";
            if (rc == 0 && job->rc != 0) {
                rc = job->rc;
                if (tr->err != NULL && (job->err.text[0] || job->err.path[0]))
                    *tr->err = job->err;
            }
            if (rc == 0 && job->seg.n_actions == 0)
                snprintf(sum->note, sizeof(sum->note), "%s", job->seg.note);
            if (rc == 0 && job->seg.n_actions > 0) {
                rc = add_trials(tr, i, job->clip, &job->seg);
                for (int j = 0; j < PRIM_JOINT_COUNT; j++)
                    for (int k = 0; k < 3; k++) {
                        tr->offsets[j][k] += job->clip->offsets[j][k];
                        tr->ends[j][k] += job->clip->ends[j][k];
                    }
                tr->n_clips++;
                for (int foot = 0; foot < 2; foot++) {
                    size_t frames = job->seg.heel_frames[foot];
                    for (int k = 0; k < 3; k++)
                        tr->heel_sum[k] += (foot == 1 && k == 0 ? -1.0 : 1.0) *
                                           job->seg.heel_m[foot][k] * (double)frames;
                    tr->heel_frames += frames;
                }
            }
            prim__segmentation_fini(&job->seg);
            prim_clip_free(job->clip);
        }
        if (rc != 0)
            return rc;
    }
    progress(tr, "import", "done", opt->n_takes, opt->n_takes);
    return 0;
}

/* ---- Trial sets and their residuals --------------------------------------------------- */

/* How cross-validation groups trials: every actor, or every take, held out in turn. */
enum grouping { BY_ACTOR, BY_TAKE };

static size_t
group_of(const struct trial *t, enum grouping g)
{
    return g == BY_TAKE ? t->take : t->actor;
}

/*
 * Indices of the trials of a type (0 = any) whose group is `group` (keep_group) or is not
 * (!keep_group); group SIZE_MAX selects every trial of the type.
 */
struct selection {
    size_t n;
    size_t *idx; /* owned */
};

static int
select_trials(const struct trainer *tr, enum prim__action_type type, enum grouping g,
              size_t group, bool keep_group, struct selection *out)
{
    out->n = 0;
    out->idx = prim__calloc(tr->n_trials, sizeof(size_t));
    if (out->idx == NULL)
        return PRIM_ENOMEM;
    for (size_t i = 0; i < tr->n_trials; i++) {
        const struct trial *t = &tr->trials[i];
        if (type != 0 && t->type != type)
            continue;
        if (group != SIZE_MAX && ((group_of(t, g) == group) != keep_group))
            continue;
        out->idx[out->n++] = i;
    }
    return 0;
}

/*
 * The step-wise regression's first step for a selection: residual r (n x 51 x N) after the
 * per-trial means and s0; centred energy |x - m|^2 and residual energy |r|^2 added to *ec
 * and *er when not NULL. means and w0 (n x 51) may be NULL.
 */
struct residual {
    size_t n;
    double *r, *means, *w0; /* owned */
    double energy, energy_centred;
};

static int
residual_of(const struct trainer *tr, const struct selection *sel, struct residual *out)
{
    size_t n = sel->n, len = PRIM__SIGNALS * tr->n;
    memset(out, 0, sizeof(*out));
    out->n = n;
    out->r = prim__reallocarray(NULL, n ? n : 1, len * sizeof(double));
    out->means = prim__reallocarray(NULL, n ? n : 1, PRIM__SIGNALS * sizeof(double));
    out->w0 = prim__reallocarray(NULL, n ? n : 1, PRIM__SIGNALS * sizeof(double));
    if (out->r == NULL || out->means == NULL || out->w0 == NULL)
        return PRIM_ENOMEM;
    /* Trial by trial from the trials themselves: the first step is row by row. */
    for (size_t i = 0; i < n; i++) {
        struct prim__demix_data d = {1, PRIM__SIGNALS, tr->n, tr->trials[sel->idx[i]].x};
        prim__demix_remove_nonperiodic(&d, &out->means[i * PRIM__SIGNALS],
                                       &out->w0[i * PRIM__SIGNALS], &out->r[i * len]);
    }
    for (size_t i = 0; i < n; i++) {
        const double *x = tr->trials[sel->idx[i]].x;
        for (size_t s = 0; s < PRIM__SIGNALS; s++)
            for (size_t k = 0; k < tr->n; k++) {
                size_t at = (i * PRIM__SIGNALS + s) * tr->n + k;
                double c = x[s * tr->n + k] - out->means[i * PRIM__SIGNALS + s];
                out->energy_centred += c * c;
                out->energy += out->r[at] * out->r[at];
            }
    }
    return 0;
}

static void
residual_fini(struct residual *r)
{
    free(r->r);
    free(r->means);
    free(r->w0);
}

static double
sq_error(const double *a, const double *b, size_t n)
{
    double e = 0.0;
    for (size_t i = 0; i < n; i++)
        e += (a[i] - b[i]) * (a[i] - b[i]);
    return e;
}

/* ---- The step-wise model -------------------------------------------------------------- */

/* The step-wise model's sources: the steps' and, learned from their residual, the adaptive
 * steps'. */
#define STEPWISE_SOURCES (STEP_SOURCES + ADAPT_SOURCES)
_Static_assert(STEPWISE_SOURCES <= PRIM__RUNTIME_MAX_SOURCES,
               "an agent evaluates at most PRIM__RUNTIME_MAX_SOURCES sources");

struct stepwise {
    size_t n_sources; /* STEP_SOURCES, ADAPT_SOURCES more when there were adaptive steps */
    double *sources;  /* owned, n_sources x N */
    double delays[PRIM__SIGNALS * STEPWISE_SOURCES]; /* [i * n_sources + j] */
    double q_train_step;                             /* Q of the steps' fit itself */
};

static uint64_t
seed_for(const struct trainer *tr, uint64_t stage)
{
    uint64_t s = (uint64_t)(tr->opt->seed ? tr->opt->seed : 1);
    return s * 0x9e3779b97f4a7c15ULL + stage;
}

/* The first k of the model's delays, as a dense [i * k + j] table. */
static void
delays_first(const struct stepwise *m, size_t k, double *out)
{
    for (size_t i = 0; i < PRIM__SIGNALS; i++)
        for (size_t j = 0; j < k; j++)
            out[i * k + j] = m->delays[i * m->n_sources + j];
}

/*
 * Reconstruction error of residual rows with the model's first k sources (weights
 * re-fitted); the weights are written to w (n x 51 x k) when not NULL.
 */
static int
refit_error(const struct stepwise *m, size_t k, const struct residual *res, size_t n_samples,
            double *w, double *err_out)
{
    size_t n = res->n, len = PRIM__SIGNALS * n_samples;
    if (n == 0) {
        *err_out = 0.0;
        return 0;
    }
    double *weights = w ? w : prim__reallocarray2(NULL, n, PRIM__SIGNALS * k, sizeof(double));
    double *xhat = prim__reallocarray(NULL, n, len * sizeof(double));
    double delays[PRIM__SIGNALS * STEPWISE_SOURCES];
    int rc = weights && xhat ? 0 : PRIM_ENOMEM;
    if (rc == 0) {
        delays_first(m, k, delays);
        struct prim__demix_data d = {n, PRIM__SIGNALS, n_samples, res->r};
        rc = prim__demix_fit_weights(&d, k, m->sources, delays, weights);
    }
    if (rc == 0) {
        prim__demix_reconstruct(n, PRIM__SIGNALS, n_samples, k, m->sources, delays, true,
                                weights, xhat);
        *err_out = sq_error(res->r, xhat, n * len);
    }
    if (w == NULL)
        free(weights);
    free(xhat);
    return rc;
}

/* A demixing budget: how many starts, how many iterations each. */
struct budget {
    int restarts, iterations;
};

static const struct budget model_budget = {MODEL_RESTARTS, MODEL_ITERATIONS};
static const struct budget cv_budget = {CV_RESTARTS, CV_ITERATIONS};

static int
demix(const struct trainer *tr, const double *x, size_t n, size_t k, bool shared,
      struct budget b, uint64_t seed, struct prim__demix_model *out)
{
    struct prim__demix_data d = {n, PRIM__SIGNALS, tr->n, x};
    struct prim__demix_options o = {.n_sources = k,
                                    .shared_delays = shared,
                                    .restarts = b.restarts,
                                    .max_iterations = b.iterations,
                                    .seed = seed};
    return prim__demix_fit(&d, &o, out);
}

/*
 * Fits the step-wise model on the trials of every group but `skip` (SIZE_MAX: all).
 */
static int
stepwise_fit(const struct trainer *tr, enum grouping g, size_t skip, struct budget budget,
             struct stepwise *out)
{
    struct selection steps = {0}, adapts = {0};
    struct residual rs = {0}, ra = {0};
    struct prim__demix_model m1 = {0}, m2 = {0};
    double *wa = NULL, *r2 = NULL;
    memset(out, 0, sizeof(*out));
    int rc = select_trials(tr, PRIM__ACTION_STEP, g, skip, false, &steps);
    if (rc == 0)
        rc = select_trials(tr, PRIM__ACTION_ADAPT, g, skip, false, &adapts);
    if (rc == 0)
        rc = residual_of(tr, &steps, &rs);
    if (rc == 0)
        rc = residual_of(tr, &adapts, &ra);
    if (rc == 0 && steps.n < 2)
        rc = prim__error(tr->err, PRIM_ERANGE, NULL, 0,
                         "expected normal steps from at least two gait cycles, found %zu",
                         steps.n);
    if (rc == 0)
        rc = demix(tr, rs.r, rs.n, STEP_SOURCES, true, budget, seed_for(tr, 1 + skip + 100000 * g), &m1);
    if (rc != 0)
        goto out;
    size_t total = adapts.n >= 1 ? STEPWISE_SOURCES : STEP_SOURCES;
    out->n_sources = total;
    out->q_train_step = m1.q;
    out->sources = prim__calloc2(total, tr->n, sizeof(double));
    if (out->sources == NULL) {
        rc = PRIM_ENOMEM;
        goto out;
    }
    memcpy(out->sources, m1.sources, STEP_SOURCES * tr->n * sizeof(double));
    for (size_t i = 0; i < PRIM__SIGNALS; i++)
        for (size_t j = 0; j < STEP_SOURCES; j++)
            out->delays[i * total + j] = m1.delays[i * STEP_SOURCES + j];
    if (total > STEP_SOURCES) {
        /* Action 2: the first three sources' weights re-fitted, two more from what is left. */
        size_t len = PRIM__SIGNALS * tr->n;
        struct stepwise first = {STEP_SOURCES, out->sources, {0}, 0};
        memcpy(first.delays, m1.delays, sizeof(double) * PRIM__SIGNALS * STEP_SOURCES);
        wa = prim__reallocarray2(NULL, ra.n, PRIM__SIGNALS * STEP_SOURCES, sizeof(double));
        r2 = prim__reallocarray(NULL, ra.n, len * sizeof(double));
        double e;
        rc = wa && r2 ? refit_error(&first, STEP_SOURCES, &ra, tr->n, wa, &e) : PRIM_ENOMEM;
        if (rc != 0)
            goto out;
        prim__demix_reconstruct(ra.n, PRIM__SIGNALS, tr->n, STEP_SOURCES, out->sources,
                                first.delays, true, wa, r2);
        for (size_t i = 0; i < ra.n * len; i++)
            r2[i] = ra.r[i] - r2[i];
        rc = demix(tr, r2, ra.n, ADAPT_SOURCES, true, budget,
                   seed_for(tr, 1000 + skip + 100000 * g), &m2);
        if (rc != 0)
            goto out;
        memcpy(&out->sources[STEP_SOURCES * tr->n], m2.sources,
               ADAPT_SOURCES * tr->n * sizeof(double));
        for (size_t i = 0; i < PRIM__SIGNALS; i++)
            for (size_t j = 0; j < ADAPT_SOURCES; j++)
                out->delays[i * total + STEP_SOURCES + j] = m2.delays[i * ADAPT_SOURCES + j];
    }
out:
    prim__demix_model_fini(&m1);
    prim__demix_model_fini(&m2);
    free(wa);
    free(r2);
    residual_fini(&rs);
    residual_fini(&ra);
    free(steps.idx);
    free(adapts.idx);
    if (rc != 0) {
        free(out->sources);
        out->sources = NULL;
    }
    return rc;
}

/* How many of the model's sources an action type mixes: 3 for steps, all for the rest. */
static size_t
sources_for(const struct stepwise *m, enum prim__action_type type)
{
    return type == PRIM__ACTION_STEP ? STEP_SOURCES : m->n_sources;
}

/* Accumulated errors and energies, for Q = 1 - err / energy. */
struct tally {
    double err, energy, energy_centred;
};

static double
q_of(const struct tally *t, bool centred)
{
    double e = centred ? t->energy_centred : t->energy;
    return e > 0.0 ? 1.0 - t->err / e : 1.0;
}

/* Errors of the model on one group's trials of one type (0 = every type). */
static int
stepwise_eval(const struct trainer *tr, const struct stepwise *m, enum grouping g, size_t group,
              enum prim__action_type type, struct tally *t)
{
    struct selection sel = {0};
    struct residual res = {0};
    int rc = select_trials(tr, type, g, group, true, &sel);
    for (int ty = 1; rc == 0 && ty < PRIM__ACTION_TYPES; ty++) {
        if (type != 0 && ty != (int)type)
            continue;
        struct selection one = {0, NULL};
        one.idx = prim__calloc(sel.n ? sel.n : 1, sizeof(size_t));
        if (one.idx == NULL) {
            rc = PRIM_ENOMEM;
            break;
        }
        for (size_t i = 0; i < sel.n; i++)
            if (tr->trials[sel.idx[i]].type == (enum prim__action_type)ty)
                one.idx[one.n++] = sel.idx[i];
        double e = 0.0;
        rc = residual_of(tr, &one, &res);
        if (rc == 0)
            rc = refit_error(m, sources_for(m, (enum prim__action_type)ty), &res, tr->n, NULL, &e);
        t->err += e;
        t->energy += res.energy;
        t->energy_centred += res.energy_centred;
        residual_fini(&res);
        free(one.idx);
    }
    free(sel.idx);
    return rc;
}

/* ---- Fig. 4: quality against the number of sources, actors or takes held out -------- */

/*
 * Fig. 4 compares its three methods like for like: in every fold PCA, the shared-delay model
 * and the free-delay model learn from the same training trials and are scored on the same
 * held-out trials. On a held-out trial each fits what it must: PCA and the shared-delay model
 * its weights only (the components, or the sources with their shared delays, are learned),
 * the free-delay model its weights and its delays (a delay per trial, signal and source is
 * what that model is), by one matching pursuit then CURVE_FREE_ROUNDS rounds (not once more
 * with each source first, as prim eval does); the report and the figures say so.
 *
 * The curves refit 1 to 8 sources for three models and two trial sets in every fold, and the
 * free-delay model's per-trial delays are slow to fit (nine tenths of the curves' time), so
 * both groupings use CURVE_FOLDS folds, every group held out exactly once: whole actors
 * (actor a, in order of first appearance, in fold a mod CURVE_FOLDS; the chosen model below
 * is checked leaving out each actor alone) and whole takes (the r-th take that gave actions,
 * in the order given, in fold r mod CURVE_FOLDS; the chosen model leaves out each take
 * alone); and a fold learns from at most CURVE_TRAIN of its training trials and is scored on
 * at most CURVE_TEST of its held-out ones, both evenly spaced in trial order. The chosen
 * model's own held-out figures (chosen_cv) learn from and score every trial.
 * The report says all of this (prim__curve_plan).
 */
#define CURVE_FOLDS 3
#define CURVE_TEST 8         /* held-out trials every method is scored on, a fold, at most */
#define CURVE_TRAIN 12       /* training trials every method learns from, a fold, at most */
#define CURVE_FREE_ROUNDS 20 /* rounds of the free-delay model's held-out delays and weights */

static const struct budget free_budget = {1, 6};

/* The fold of every take (SIZE_MAX: it gave no action) for a grouping. */
static void
curve_folds_of(const struct trainer *tr, enum grouping g, size_t *fold)
{
    size_t rank = 0;
    for (size_t i = 0; i < tr->opt->n_takes; i++)
        fold[i] = SIZE_MAX;
    for (size_t i = 0; i < tr->n_trials; i++) {
        const struct trial *t = &tr->trials[i];
        if (fold[t->take] != SIZE_MAX)
            continue;
        fold[t->take] = g == BY_TAKE ? rank++ % CURVE_FOLDS : t->actor % CURVE_FOLDS;
    }
}

/* Keeps at most m of the n indices, evenly spaced (the i-th kept is idx[i n / m]); the count. */
static size_t
evenly_spaced(size_t *idx, size_t n, size_t m)
{
    if (n <= m)
        return n;
    for (size_t i = 0; i < m; i++)
        idx[i] = idx[i * n / m]; /* i n / m >= i: never a slot already overwritten */
    return m;
}

/*
 * One fold of the curves: the trials of a type (0: all) of the takes in fold `fold` held out
 * (take_fold[take], curve_folds_of), at most CURVE_TEST of them, every method learning from
 * the same at most CURVE_TRAIN of the others; tallied by method and source count. The trials
 * learned from are added to counts[0], those scored to counts[1].
 */
static int
curve_fold(const struct trainer *tr, enum prim__action_type type, const size_t *take_fold,
           size_t fold, uint64_t stage0, struct tally tally[PRIM__METHODS][PRIM__CURVE_K],
           size_t counts[2])
{
    struct selection train = {0}, test = {0};
    struct residual rtr = {0}, rte = {0};
    double *comp = NULL, *xhat = NULL, *w = NULL, *dl = NULL;
    int rc = select_trials(tr, type, BY_ACTOR, SIZE_MAX, true, &train);
    if (rc == 0)
        rc = select_trials(tr, type, BY_ACTOR, SIZE_MAX, true, &test);
    if (rc != 0)
        goto out;
    /* Split by fold: training keeps the other folds' actors (takes). */
    size_t n_train = 0, n_test = 0;
    for (size_t i = 0; i < train.n; i++) {
        size_t t = train.idx[i];
        if (take_fold[tr->trials[t].take] == fold)
            test.idx[n_test++] = t;
        else
            train.idx[n_train++] = t;
    }
    train.n = evenly_spaced(train.idx, n_train, CURVE_TRAIN);
    test.n = evenly_spaced(test.idx, n_test, CURVE_TEST);
    rc = residual_of(tr, &train, &rtr);
    if (rc == 0)
        rc = residual_of(tr, &test, &rte);
    if (rc != 0 || test.n == 0 || train.n < 2)
        goto out;
    counts[0] += train.n;
    counts[1] += test.n;
    size_t len = PRIM__SIGNALS * tr->n, rows_tr = train.n * PRIM__SIGNALS;
    size_t rows_te = test.n * PRIM__SIGNALS;
    comp = prim__reallocarray(NULL, PRIM__CURVE_K, tr->n * sizeof(double));
    xhat = prim__reallocarray(NULL, test.n, len * sizeof(double));
    w = prim__reallocarray(NULL, rows_te, PRIM__CURVE_K * sizeof(double));
    dl = prim__reallocarray(NULL, rows_te, PRIM__CURVE_K * sizeof(double));
    if (comp == NULL || xhat == NULL || w == NULL || dl == NULL) {
        rc = PRIM_ENOMEM;
        goto out;
    }
    size_t kmax = PRIM__CURVE_K < tr->n ? PRIM__CURVE_K : tr->n;
    rc = prim__pca_fit(rtr.r, rows_tr, tr->n, kmax, comp);
    struct prim__demix_data dte = {test.n, PRIM__SIGNALS, tr->n, rte.r};
    for (size_t k = 1; rc == 0 && k <= kmax; k++) {
        double e[PRIM__METHODS];
        prim__pca_project(rte.r, rows_te, tr->n, k, comp, xhat);
        e[PRIM__METHOD_PCA] = sq_error(rte.r, xhat, test.n * len);
        struct prim__demix_model m = {0};
        uint64_t stage = stage0 + 100 * fold + 10 * k;
        rc = demix(tr, rtr.r, train.n, k, true, cv_budget, seed_for(tr, stage + 1), &m);
        if (rc == 0)
            rc = prim__demix_fit_weights(&dte, k, m.sources, m.delays, w);
        if (rc == 0) {
            prim__demix_reconstruct(test.n, PRIM__SIGNALS, tr->n, k, m.sources, m.delays, true,
                                    w, xhat);
            e[PRIM__METHOD_CONSTRAINED] = sq_error(rte.r, xhat, test.n * len);
        }
        prim__demix_model_fini(&m);
        if (rc == 0)
            rc = demix(tr, rtr.r, train.n, k, false, free_budget, seed_for(tr, stage), &m);
        /* Its delays, unlike the others' weights only, are fitted on each held-out trial. */
        if (rc == 0)
            rc = prim__demix_fit_weights_delays_budget(&dte, k, m.sources, CURVE_FREE_ROUNDS, false,
                                                       dl, w);
        if (rc == 0) {
            prim__demix_reconstruct(test.n, PRIM__SIGNALS, tr->n, k, m.sources, dl, false, w, xhat);
            e[PRIM__METHOD_ANECHOIC] = sq_error(rte.r, xhat, test.n * len);
        }
        prim__demix_model_fini(&m);
        for (int me = 0; rc == 0 && me < PRIM__METHODS; me++) {
            tally[me][k - 1].err += e[me];
            tally[me][k - 1].energy += rte.energy;
            tally[me][k - 1].energy_centred += rte.energy_centred;
        }
    }
out:
    free(comp);
    free(xhat);
    free(w);
    free(dl);
    residual_fini(&rtr);
    residual_fini(&rte);
    free(train.idx);
    free(test.idx);
    return rc;
}

struct curve_job {
    enum prim__action_type type; /* 0: all actions */
    enum grouping g;
    size_t fold;
    struct tally t[PRIM__METHODS][PRIM__CURVE_K];
    size_t counts[2]; /* trials learned from, trials scored (every method the same) */
    int rc;
};

struct curve_jobs {
    struct trainer *tr;
    const size_t *take_fold[2]; /* by grouping: curve_folds_of, into fold_of */
    size_t *fold_of;            /* owned, 2 n_takes */
    struct curve_job jobs[2 * 2 * CURVE_FOLDS];
    size_t n;
};

static void
curve_job_run(void *ctx, size_t i)
{
    struct curve_jobs *cj = ctx;
    struct curve_job *job = &cj->jobs[i];
    job->rc = curve_fold(cj->tr, job->type, cj->take_fold[job->g], job->fold,
                         job->g == BY_TAKE ? 20000 : 10000, job->t, job->counts);
    char detail[64];
    snprintf(detail, sizeof(detail), "Fig. 4 curves, %s fold %zu, %s",
             job->g == BY_TAKE ? "take" : "actor", job->fold + 1,
             job->type ? "steps" : "all actions");
    progress_locked(cj->tr, "cross-validation", detail, i + 1, cj->n);
}

/* Q of the summed folds of one grouping into its curves. */
static void
curves_store(const struct curve_job *jobs, size_t n, enum grouping g, struct prim__curve *q,
             struct prim__curve *q_centred, struct prim__curve_plan *plan)
{
    struct tally t1[PRIM__METHODS][PRIM__CURVE_K] = {{{0}}};
    struct tally ta[PRIM__METHODS][PRIM__CURVE_K] = {{{0}}};
    for (size_t i = 0; i < n; i++) {
        if (jobs[i].g != g)
            continue;
        struct tally(*sum)[PRIM__CURVE_K] = jobs[i].type ? t1 : ta;
        plan->trained[jobs[i].type ? 0 : 1] += jobs[i].counts[0];
        plan->scored[jobs[i].type ? 0 : 1] += jobs[i].counts[1];
        for (int me = 0; me < PRIM__METHODS; me++)
            for (int k = 0; k < PRIM__CURVE_K; k++) {
                sum[me][k].err += jobs[i].t[me][k].err;
                sum[me][k].energy += jobs[i].t[me][k].energy;
                sum[me][k].energy_centred += jobs[i].t[me][k].energy_centred;
            }
    }
    for (int me = 0; me < PRIM__METHODS; me++)
        for (int k = 0; k < PRIM__CURVE_K; k++) {
            q[me].action1[k] = q_of(&t1[me][k], false);
            q[me].all[k] = q_of(&ta[me][k], false);
            q_centred[me].action1[k] = q_of(&t1[me][k], true);
            q_centred[me].all[k] = q_of(&ta[me][k], true);
        }
}

/* The curves' folds as jobs (curve_job_run); curves_end stores what they found. */
static int
curves_begin(struct trainer *tr, struct curve_jobs *cj)
{
    struct prim__train_report *rep = tr->report;
    size_t n_takes = tr->opt->n_takes;
    size_t *take_fold = prim__calloc(2 * n_takes, sizeof(size_t));
    memset(cj, 0, sizeof(*cj));
    if (take_fold == NULL)
        return PRIM_ENOMEM;
    curve_folds_of(tr, BY_ACTOR, take_fold);
    curve_folds_of(tr, BY_TAKE, take_fold + n_takes);
    for (size_t i = 0; i < n_takes; i++) {
        rep->takes[i].curve_fold_actor = take_fold[i];
        rep->takes[i].curve_fold_take = take_fold[n_takes + i];
    }
    size_t n = 0;
    for (int g = BY_ACTOR; g <= BY_TAKE; g++)
        for (size_t f = 0; f < CURVE_FOLDS; f++)
            for (int all = 0; all <= 1; all++) {
                cj->jobs[n].type = all ? 0 : PRIM__ACTION_STEP;
                cj->jobs[n].g = (enum grouping)g;
                cj->jobs[n++].fold = f;
            }
    cj->tr = tr;
    cj->fold_of = take_fold;
    cj->take_fold[0] = take_fold;
    cj->take_fold[1] = take_fold + n_takes;
    cj->n = n;
    return 0;
}

static int
curves_end(struct trainer *tr, struct curve_jobs *cj)
{
    struct prim__train_report *rep = tr->report;
    free(cj->fold_of);
    for (size_t i = 0; i < cj->n; i++)
        if (cj->jobs[i].rc != 0)
            return cj->jobs[i].rc;
    struct prim__curve_plan plan = {.folds = CURVE_FOLDS,
                                    .test = CURVE_TEST,
                                    .train = CURVE_TRAIN,
                                    .free_rounds = CURVE_FREE_ROUNDS,
                                    .free_iterations = free_budget.iterations,
                                    .shared_iterations = cv_budget.iterations};
    rep->curve_actor = rep->curve_take = plan;
    curves_store(cj->jobs, cj->n, BY_ACTOR, rep->q, rep->q_centred, &rep->curve_actor);
    curves_store(cj->jobs, cj->n, BY_TAKE, rep->q_take, rep->q_centred_take, &rep->curve_take);
    return 0;
}

/* One held-out group of the chosen model's cross-validation. */
struct cv_job {
    size_t instances;  /* trials of the group; 0: nothing to hold out */
    bool skipped;      /* without it no steps were left to learn from */
    struct tally f[4]; /* action1, action2, action3, all */
    int rc;
};

struct cv_jobs {
    struct trainer tr; /* a copy without an error sink: jobs never report into it */
    enum grouping g;
    struct cv_job *jobs;
    size_t n;
};

static void
cv_job_run(void *ctx, size_t a)
{
    static const enum prim__action_type types[4] = {PRIM__ACTION_STEP, PRIM__ACTION_ADAPT,
                                                    PRIM__ACTION_REACH, 0};
    struct cv_jobs *cj = ctx;
    struct cv_job *job = &cj->jobs[a];
    for (size_t i = 0; i < cj->tr.n_trials; i++)
        job->instances += group_of(&cj->tr.trials[i], cj->g) == a;
    if (job->instances == 0)
        return; /* a take that was not cut */
    struct stepwise m;
    job->rc = stepwise_fit(&cj->tr, cj->g, a, cv_budget, &m);
    if (job->rc == PRIM_ERANGE) {
        job->rc = 0;
        job->skipped = true;
        return;
    }
    for (int i = 0; job->rc == 0 && i < 4; i++)
        job->rc = stepwise_eval(&cj->tr, &m, cj->g, a, types[i], &job->f[i]);
    free(m.sources);
    const char *name = cj->g == BY_TAKE ? cj->tr.report->takes[a].name : cj->tr.actors[a];
    progress_locked(&cj->tr, cj->g == BY_TAKE ? "cross-validation, one take out"
                                              : "cross-validation, one actor out",
                    name, a + 1, cj->n);
}

/* The chosen model with each group (actor or take) held out in turn, as jobs (cv_job_run). */
static int
cv_begin(struct trainer *tr, enum grouping g, size_t n_groups, struct cv_jobs *cj)
{
    memset(cj, 0, sizeof(*cj));
    cj->jobs = prim__calloc(n_groups, sizeof(*cj->jobs));
    if (cj->jobs == NULL)
        return PRIM_ENOMEM;
    cj->tr = *tr;
    cj->tr.err = NULL;
    cj->g = g;
    cj->n = n_groups;
    return 0;
}

/*
 * What the held-out groups found: folds and the Q of each action type over all held-out
 * trials (action1, action2, action3, all).
 */
static int
cv_end(struct trainer *tr, struct cv_jobs *cj, struct prim__fold **folds_out, size_t *n_folds,
       double q[4])
{
    size_t n_groups = cj->n;
    struct cv_job *jobs = cj->jobs;
    struct prim__fold *folds = prim__calloc(n_groups ? n_groups : 1, sizeof(*folds));
    if (folds == NULL) {
        free(jobs);
        return PRIM_ENOMEM;
    }
    struct tally by_type[4] = {{0}};
    int rc = 0;
    *folds_out = folds;
    *n_folds = 0;
    for (size_t a = 0; a < n_groups; a++) {
        const struct cv_job *job = &jobs[a];
        if (job->rc != 0 && rc == 0)
            rc = job->rc;
        if (job->rc != 0 || job->instances == 0 || job->skipped)
            continue;
        for (int i = 0; i < 4; i++) {
            by_type[i].err += job->f[i].err;
            by_type[i].energy += job->f[i].energy;
            by_type[i].energy_centred += job->f[i].energy_centred;
        }
        struct prim__fold *fold = &folds[(*n_folds)++];
        fold->actor = cj->g == BY_TAKE ? tr->report->takes[a].name : tr->actors[a];
        fold->q_action1 = job->f[0].energy > 0 ? q_of(&job->f[0], false) : (double)NAN;
        fold->q_all = q_of(&job->f[3], false);
        fold->instances = job->instances;
    }
    for (int i = 0; i < 4; i++)
        q[i] = by_type[i].energy > 0 ? q_of(&by_type[i], false) : (double)NAN;
    free(jobs);
    return rc;
}

/* ---- The final model ------------------------------------------------------------------ */

/* SVR training set of one source: SVR_UPSAMPLE x N phases on radii 0.7 .. 1.3. */
static int
train_svr(struct trainer *tr, const double *source, size_t j, struct prim__svr **out)
{
    static const double radii[] = {1.0, 0.7, 0.85, 1.15, 1.3};
    size_t n_phase = SVR_UPSAMPLE * tr->n, n_pts = n_phase * PRIM_ARRAY_SIZE(radii);
    double *xy = prim__reallocarray(NULL, n_pts, 2 * sizeof(double));
    double *target = prim__reallocarray(NULL, n_pts, sizeof(double));
    double *fine = prim__reallocarray(NULL, n_phase, sizeof(double));
    double *shifted = prim__reallocarray(NULL, tr->n, sizeof(double));
    int rc = xy && target && fine && shifted ? 0 : PRIM_ENOMEM;
    if (rc != 0)
        goto out;
    /* The source between its samples: its band-limited interpolation. */
    for (size_t u = 0; u < SVR_UPSAMPLE; u++) {
        prim__demix_shift(source, tr->n, -(double)u / SVR_UPSAMPLE, shifted);
        for (size_t k = 0; k < tr->n; k++)
            fine[k * SVR_UPSAMPLE + u] = shifted[k];
    }
    for (size_t r = 0; r < PRIM_ARRAY_SIZE(radii); r++)
        for (size_t p = 0; p < n_phase; p++) {
            double phi = PRIM_TAU * (double)p / (double)n_phase;
            size_t at = r * n_phase + p;
            xy[2 * at] = radii[r] * cos(phi);
            xy[2 * at + 1] = radii[r] * sin(phi);
            target[at] = fine[p];
        }
    struct prim__svr_report rep;
    rc = prim__svr_train(xy, target, n_pts, NULL, out, &rep);
    if (rc != 0)
        goto out;
    /* Error on the cycle and off it, at phases half-way between the training ones. */
    double on = 0.0, off = 0.0;
    size_t n_on = 0, n_off = 0;
    for (size_t p = 0; p < n_phase; p++) {
        double phi = PRIM_TAU * ((double)p + 0.5) / (double)n_phase;
        double want;
        prim__demix_shift(source, tr->n, -((double)p + 0.5) / SVR_UPSAMPLE, shifted);
        want = shifted[0];
        const double test_radii[] = {1.0, 0.75, 1.25};
        for (size_t r = 0; r < 3; r++) {
            double e = prim__svr_predict(*out, test_radii[r] * cos(phi),
                                         test_radii[r] * sin(phi)) -
                       want;
            if (r == 0) {
                on += e * e;
                n_on++;
            } else {
                off += e * e;
                n_off++;
            }
        }
    }
    struct prim__svr_summary *s = &tr->report->svr[j];
    s->c = rep.c;
    s->gamma = rep.gamma;
    s->epsilon = rep.epsilon;
    s->cv_rmse = rep.cv_rmse;
    s->n_sv = rep.n_sv;
    s->rmse_on_cycle = sqrt(on / (double)n_on);
    s->rmse_off_cycle = sqrt(off / (double)n_off);
out:
    free(xy);
    free(target);
    free(fine);
    free(shifted);
    return rc;
}

/* Means, s0 weights and periodic weights of every trial of a type, and its LWLR map. */
static int
fit_action(struct trainer *tr, const struct stepwise *sw, enum prim__action_type type,
           struct prim__action_model *am)
{
    struct selection sel = {0};
    struct residual res = {0};
    double *w = NULL, *x = NULL, *y = NULL;
    int rc = select_trials(tr, type, BY_ACTOR, SIZE_MAX, true, &sel);
    if (rc != 0 || sel.n == 0)
        goto out;
    /*
     * An adaptive step reaches with the hand opposite the chain foot or on its side, about
     * as often in the data; a map of both would blend two gaits. Synthesis steps off with the
     * left foot and reaches with the right hand, so the map learns that kind only.
     */
    if (type == PRIM__ACTION_ADAPT) {
        size_t kept = 0;
        for (size_t i = 0; i < sel.n; i++)
            if (tr->trials[sel.idx[i]].hand == 1)
                sel.idx[kept++] = sel.idx[i];
        tr->report->lwlr[type].other_hand = sel.n - kept;
        sel.n = kept;
        if (kept == 0)
            goto out;
    }
    size_t k = sources_for(sw, type), n_out = prim__action_outputs(k);
    /* The third input: the target's height for the reach and the step before it, the turn
     * for the gait cycles that turn in the data (a turning cycle is shorter and slower, and
     * its legs twist as a straight one's never do). */
    bool reaching = type == PRIM__ACTION_ADAPT || type == PRIM__ACTION_REACH;
    bool turning = type == PRIM__ACTION_START || type == PRIM__ACTION_STEP;
    size_t n_in = reaching || turning ? 3 : 2;
    rc = residual_of(tr, &sel, &res);
    w = prim__reallocarray2(NULL, sel.n, PRIM__SIGNALS * (k ? k : 1), sizeof(double));
    x = prim__reallocarray(NULL, sel.n, n_in * sizeof(double));
    y = prim__reallocarray(NULL, sel.n, n_out * sizeof(double));
    am->defaults = prim__calloc(n_out, sizeof(double));
    am->contact = prim__calloc(2 * tr->n, sizeof(double));
    if (rc == 0 && (w == NULL || x == NULL || y == NULL || am->defaults == NULL ||
                    am->contact == NULL))
        rc = PRIM_ENOMEM;
    double e;
    if (rc == 0)
        rc = refit_error(sw, k, &res, tr->n, w, &e);
    if (rc != 0)
        goto out;
    am->present = true;
    am->n_sources = k;
    am->n_instances = sel.n;
    am->n_inputs = n_in;
    am->length_m[0] = am->duration_s[0] = am->reach_height_m[0] = HUGE_VAL;
    am->length_m[1] = am->duration_s[1] = am->reach_height_m[1] = -HUGE_VAL;
    for (size_t i = 0; i < sel.n; i++) {
        const struct trial *t = &tr->trials[sel.idx[i]];
        double *yi = &y[i * n_out];
        memcpy(yi, &res.means[i * PRIM__SIGNALS], PRIM__SIGNALS * sizeof(double));
        memcpy(yi + PRIM__SIGNALS, &res.w0[i * PRIM__SIGNALS], PRIM__SIGNALS * sizeof(double));
        memcpy(yi + 2 * PRIM__SIGNALS, &w[i * PRIM__SIGNALS * k],
               PRIM__SIGNALS * k * sizeof(double));
        for (size_t o = 0; o < n_out; o++)
            am->defaults[o] += yi[o] / (double)sel.n;
        for (size_t c = 0; c < 2 * tr->n; c++)
            am->contact[c] += t->contact[c] / (double)sel.n;
        x[i * n_in] = t->length_m;
        x[i * n_in + 1] = t->duration_s;
        if (n_in == 3)
            x[i * n_in + 2] = reaching ? t->height_m : t->turn_rad;
        am->length_m[0] = fmin(am->length_m[0], t->length_m);
        am->length_m[1] = fmax(am->length_m[1], t->length_m);
        am->duration_s[0] = fmin(am->duration_s[0], t->duration_s);
        am->duration_s[1] = fmax(am->duration_s[1], t->duration_s);
        double h = reaching ? t->height_m : 0.0;
        am->reach_height_m[0] = fmin(am->reach_height_m[0], h);
        am->reach_height_m[1] = fmax(am->reach_height_m[1], h);
    }
    for (size_t c = 0; c < 2 * tr->n; c++) /* a sum of n n-ths can round above 1 */
        am->contact[c] = fmin(1.0, am->contact[c]);
    rc = prim__lwlr_fit(x, y, sel.n, n_in, n_out, NULL, 0, &am->lwlr, &am->loo_rmse);
    tr->report->lwlr[type].instances = sel.n;
    tr->report->lwlr[type].bandwidth = am->lwlr.bandwidth;
    tr->report->lwlr[type].loo_rmse = am->loo_rmse;
out:
    free(w);
    free(x);
    free(y);
    residual_fini(&res);
    free(sel.idx);
    return rc;
}

/* Q of the final model on its own training trials, by type (report->chosen[].q_train). */
static int
chosen_train_q(struct trainer *tr, const struct stepwise *sw)
{
    static const enum prim__action_type types[3] = {PRIM__ACTION_STEP, PRIM__ACTION_ADAPT,
                                                    PRIM__ACTION_REACH};
    struct tally all = {0};
    int rc = 0;
    for (int i = 0; rc == 0 && i < 3; i++) {
        struct tally t = {0};
        for (size_t a = 0; rc == 0 && a < tr->n_actors; a++)
            rc = stepwise_eval(tr, sw, BY_ACTOR, a, types[i], &t);
        struct prim__chosen *c = &tr->report->chosen[i];
        c->periodic = sources_for(sw, types[i]);
        c->nonperiodic = 1;
        c->q_train = t.energy > 0 ? q_of(&t, false) : (double)NAN;
        for (size_t j = 0; j < tr->n_trials; j++)
            c->instances += tr->trials[j].type == types[i];
    }
    for (size_t a = 0; rc == 0 && a < tr->n_actors; a++)
        rc = stepwise_eval(tr, sw, BY_ACTOR, a, 0, &all);
    tr->report->chosen[3].periodic = sw->n_sources;
    tr->report->chosen[3].nonperiodic = 1;
    tr->report->chosen[3].instances = tr->n_trials;
    tr->report->chosen[3].q_train = q_of(&all, false);
    return rc;
}

/*
 * ---- The paper's Q like for like ------------------------------------------------------
 *
 * One actor's straight steps (is_straight_step), the step sources fitted to them as a fold
 * of cross-validation is (cv_budget) and scored as every Q in the report is (the residual
 * after each trial's means and non-periodic source, weights re-fitted): in-sample, and with
 * each of the actor's takes held out in turn (every other take of the actor learned from).
 * One job an actor.
 */
struct paper_jobs {
    struct trainer tr;              /* a copy without an error sink: jobs never report into it */
    struct prim__paper_actor *rows; /* n_actors */
    int *rc;
};

/* The actor's straight steps, less those of take `skip` (SIZE_MAX: none) or only them. */
static int
straight_steps(const struct trainer *tr, size_t actor, size_t skip, bool only_skip,
               struct selection *out)
{
    out->n = 0;
    out->idx = prim__calloc(tr->n_trials ? tr->n_trials : 1, sizeof(size_t));
    if (out->idx == NULL)
        return PRIM_ENOMEM;
    for (size_t i = 0; i < tr->n_trials; i++) {
        const struct trial *t = &tr->trials[i];
        if (t->straight && t->actor == actor &&
            (skip == SIZE_MAX || (t->take == skip) == only_skip))
            out->idx[out->n++] = i;
    }
    return 0;
}

/* Step sources learned from `train`, scored on `test` (the same selection for the in-sample
 * figure, its residual then made once): error and energy added to *t. */
static int
paper_fold(const struct trainer *tr, const struct selection *train, const struct selection *test,
           uint64_t seed, struct tally *t)
{
    struct residual rs = {0}, res = {0};
    struct prim__demix_model dm = {0};
    int rc = residual_of(tr, train, &rs);
    if (rc == 0)
        rc = demix(tr, rs.r, rs.n, STEP_SOURCES, true, cv_budget, seed, &dm);
    const struct residual *scored = &rs;
    if (rc == 0 && test != train) {
        rc = residual_of(tr, test, &res);
        scored = &res;
    }
    if (rc == 0) {
        struct stepwise m = {STEP_SOURCES, dm.sources, {0}, dm.q};
        memcpy(m.delays, dm.delays, sizeof(double) * PRIM__SIGNALS * STEP_SOURCES);
        double e = 0.0;
        rc = refit_error(&m, STEP_SOURCES, scored, tr->n, NULL, &e);
        t->err += e;
        t->energy += scored->energy;
    }
    prim__demix_model_fini(&dm);
    residual_fini(&rs);
    residual_fini(&res);
    return rc;
}

static void
paper_job_run(void *ctx, size_t actor)
{
    struct paper_jobs *pj = ctx;
    const struct trainer *tr = &pj->tr;
    struct prim__paper_actor *row = &pj->rows[actor];
    struct selection all = {0};
    row->actor = tr->actors[actor];
    row->q_train = row->q_take = (double)NAN;
    int rc = straight_steps(tr, actor, SIZE_MAX, false, &all);
    bool *seen = rc == 0 ? prim__calloc(tr->opt->n_takes, sizeof(bool)) : NULL;
    if (rc == 0 && seen == NULL)
        rc = PRIM_ENOMEM;
    for (size_t i = 0; rc == 0 && i < all.n; i++) {
        size_t take = tr->trials[all.idx[i]].take;
        row->takes += !seen[take];
        seen[take] = true;
    }
    row->instances = all.n;
    /* Fewer trials than sources fit anything: such an actor is left out. */
    if (rc == 0 && all.n > STEP_SOURCES) {
        struct tally in = {0}, out = {0};
        rc = paper_fold(tr, &all, &all, seed_for(tr, 300000 + actor), &in);
        row->q_train = q_of(&in, false);
        for (size_t take = 0; rc == 0 && row->takes > 1 && take < tr->opt->n_takes; take++) {
            struct selection train = {0}, test = {0};
            if (!seen[take])
                continue;
            rc = straight_steps(tr, actor, take, false, &train);
            if (rc == 0)
                rc = straight_steps(tr, actor, take, true, &test);
            if (rc == 0 && train.n > STEP_SOURCES)
                rc = paper_fold(tr, &train, &test, seed_for(tr, 400000 + take), &out);
            free(train.idx);
            free(test.idx);
        }
        if (out.energy > 0.0)
            row->q_take = q_of(&out, false);
    }
    free(seen);
    free(all.idx);
    pj->rc[actor] = rc;
    progress_locked(&pj->tr, "like for like", row->actor, actor + 1, tr->n_actors);
}

/* The model, one step after the other (one of training's jobs: the others run beside it). */
static int
build_model(struct trainer *tr, struct prim_model *m)
{
    struct stepwise sw;
    progress_locked(tr, "demix", "step-wise model, all takes", 0, 1);
    int rc = stepwise_fit(tr, BY_ACTOR, SIZE_MAX, model_budget, &sw);
    if (rc != 0)
        return rc;
    m->n_samples = tr->n;
    m->n_sources = sw.n_sources;
    m->sources = sw.sources;
    m->delays = prim__reallocarray2(NULL, PRIM__SIGNALS, sw.n_sources, sizeof(double));
    if (m->delays == NULL)
        return PRIM_ENOMEM;
    memcpy(m->delays, sw.delays, PRIM__SIGNALS * sw.n_sources * sizeof(double));
    tr->report->n_sources = sw.n_sources;
    rc = chosen_train_q(tr, &sw);
    /* libsvm training is reentrant (svr.c): the folds' jobs may run beside it. */
    for (size_t j = 0; rc == 0 && j < sw.n_sources; j++) {
        char detail[32];
        snprintf(detail, sizeof(detail), "source %zu", j + 1);
        progress_locked(tr, "svr", detail, j, sw.n_sources);
        rc = train_svr(tr, &sw.sources[j * tr->n], j, &m->svr[j]);
    }
    for (int t = 1; rc == 0 && t < PRIM__ACTION_TYPES; t++) {
        progress_locked(tr, "lwlr", prim__action_name((enum prim__action_type)t), (size_t)t - 1,
                        PRIM__ACTION_TYPES - 1);
        rc = fit_action(tr, &sw, (enum prim__action_type)t, &m->actions[t]);
    }
    if (rc != 0)
        return rc;

    /* The oscillator runs one period per normal gait cycle. */
    double cycle = 0.0, comfort = 0.0, height = 0.0;
    size_t n_steps = 0, n_comfort = 0, n_reach = 0;
    for (size_t i = 0; i < tr->n_trials; i++) {
        const struct trial *t = &tr->trials[i];
        if (t->type == PRIM__ACTION_STEP) {
            cycle += t->duration_s;
            n_steps++;
        }
        if (t->type == PRIM__ACTION_REACH) {
            height += t->height_m;
            n_reach++;
            if (isfinite(t->comfort_m)) {
                comfort += t->comfort_m;
                n_comfort++;
            }
        }
    }
    m->omega_rad_s = PRIM_TAU / (cycle / (double)n_steps);
    m->comfort_m = n_comfort ? comfort / (double)n_comfort : 0.6; /* the paper's, if no reach */
    m->reach_height_m = n_reach ? height / (double)n_reach : 1.0;
    /* The typical target is that of a reach at the end of a walk, the median of those the
     * adaptive steps' map learned; the mean of all reaches if there were none. */
    double heights[64];
    size_t n_heights = 0;
    for (size_t i = 0; i < tr->n_trials && n_heights < PRIM_ARRAY_SIZE(heights); i++)
        if (tr->trials[i].type == PRIM__ACTION_ADAPT && tr->trials[i].hand == 1)
            heights[n_heights++] = tr->trials[i].height_m;
    if (n_heights > 0)
        m->reach_height_m = prim__quantile(heights, n_heights, 0.5);
    tr->report->omega_rad_s = m->omega_rad_s;
    tr->report->comfort_m = m->comfort_m;
    /* The mean skeleton, made symmetric as the mirrored trials are. */
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int o = prim__joint_mirror(j);
        for (int k = 0; k < 3; k++) {
            double sign = k == 0 ? -1.0 : 1.0;
            m->offsets[j][k] =
                0.5 * (tr->offsets[j][k] + sign * tr->offsets[o][k]) / (double)tr->n_clips;
            m->ends[j][k] = 0.5 * (tr->ends[j][k] + sign * tr->ends[o][k]) / (double)tr->n_clips;
        }
    }
    /* The heels, as symmetric; with no flat stance in any take, the ankles themselves. */
    for (int k = 0; k < 3; k++) {
        double mean = tr->heel_frames > 0 ? tr->heel_sum[k] / (double)tr->heel_frames : 0.0;
        m->heels[0][k] = mean;
        m->heels[1][k] = k == 0 ? -mean : mean;
    }

    /* PCA components of every training residual, for prim eval's fair comparison. */
    struct selection all = {0};
    struct residual res = {0};
    rc = select_trials(tr, 0, BY_ACTOR, SIZE_MAX, true, &all);
    if (rc == 0)
        rc = residual_of(tr, &all, &res);
    m->n_pca = sw.n_sources;
    m->pca = prim__reallocarray(NULL, m->n_pca, tr->n * sizeof(double));
    if (rc == 0 && m->pca == NULL)
        rc = PRIM_ENOMEM;
    if (rc == 0)
        rc = prim__pca_fit(res.r, res.n * PRIM__SIGNALS, tr->n, m->n_pca, m->pca);
    residual_fini(&res);
    free(all.idx);
    return rc;
}

/* ---- Figures for the report ----------------------------------------------------------- */

static int
example_weights(struct trainer *tr, const struct stepwise *sw)
{
    struct prim__figures *fig = &tr->report->fig;
    /* The first take with a normal step, an adaptive step and a reach: the paper's Fig. 6. */
    size_t take = SIZE_MAX;
    for (size_t i = 0; i < tr->opt->n_takes && take == SIZE_MAX; i++) {
        const size_t *c = tr->report->takes[i].counts;
        if (c[PRIM__ACTION_STEP] && c[PRIM__ACTION_ADAPT] && c[PRIM__ACTION_REACH])
            take = i;
    }
    if (take == SIZE_MAX)
        return 0;
    fig->example = tr->report->takes[take].name;
    int rc = 0;
    for (size_t i = 0; rc == 0 && i < tr->n_trials && fig->n_example < PRIM__FIG_ACTIONS; i++) {
        const struct trial *t = &tr->trials[i];
        if (t->take != take)
            continue;
        size_t k = sources_for(sw, t->type), a = fig->n_example;
        struct selection one = {1, &i};
        struct residual res;
        double w[PRIM__SIGNALS * STEPWISE_SOURCES], e;
        rc = residual_of(tr, &one, &res);
        if (rc == 0)
            rc = refit_error(sw, k, &res, tr->n, w, &e);
        for (int j = 0; rc == 0 && j < PRIM_JOINT_COUNT; j++) {
            const double *w0 = &res.w0[3 * j];
            double n1 = 0.0;
            for (int c = 0; c < 3; c++)
                n1 += w[(3 * (size_t)j + (size_t)c) * k] * w[(3 * (size_t)j + (size_t)c) * k];
            fig->example_w0[a][j] = sqrt(w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2]);
            fig->example_w1[a][j] = sqrt(n1);
        }
        residual_fini(&res);
        fig->example_type[a] = t->type;
        fig->n_example++;
    }
    return rc;
}

static int
lwlr_maps(struct trainer *tr, const struct prim_model *m)
{
    static const enum prim__action_type types[2] = {PRIM__ACTION_STEP, PRIM__ACTION_ADAPT};
    for (int i = 0; i < 2; i++) {
        const struct prim__action_model *am = &m->actions[types[i]];
        if (!am->present)
            continue;
        double *y = prim__reallocarray(NULL, prim__action_outputs(am->n_sources), sizeof(double));
        if (y == NULL)
            return PRIM_ENOMEM;
        struct prim__figures *fig = &tr->report->fig;
        fig->map[i].present = true;
        memcpy(fig->map[i].length_m, am->length_m, sizeof(am->length_m));
        memcpy(fig->map[i].duration_s, am->duration_s, sizeof(am->duration_s));
        size_t out = 2 * PRIM__SIGNALS + (3 * PRIM_JOINT_L_HIP) * am->n_sources;
        for (int d = 0; d < PRIM__FIG_GRID; d++)
            for (int l = 0; l < PRIM__FIG_GRID; l++) {
                double u = (double)l / (PRIM__FIG_GRID - 1), v = (double)d / (PRIM__FIG_GRID - 1);
                double q[3] = {am->length_m[0] + u * (am->length_m[1] - am->length_m[0]),
                               am->duration_s[0] + v * (am->duration_s[1] - am->duration_s[0]),
                               0.5 * (am->reach_height_m[0] + am->reach_height_m[1])};
                int rc = prim__lwlr_eval(&am->lwlr, q, y);
                fig->map[i].w[d][l] = rc == 0 ? y[out] : (double)NAN;
            }
        free(y);
    }
    return 0;
}

static int
figures(struct trainer *tr, const struct prim_model *m)
{
    struct stepwise sw = {m->n_sources, m->sources, {0}, 0};
    memcpy(sw.delays, m->delays, PRIM__SIGNALS * m->n_sources * sizeof(double));
    tr->report->fig.sources = prim__reallocarray(NULL, m->n_sources, tr->n * sizeof(double));
    if (tr->report->fig.sources == NULL)
        return PRIM_ENOMEM;
    memcpy(tr->report->fig.sources, m->sources, m->n_sources * tr->n * sizeof(double));
    int rc = example_weights(tr, &sw);
    return rc == 0 ? lwlr_maps(tr, m) : rc;
}

/* ---- Training's jobs ------------------------------------------------------------------ */

/*
 * After the import, everything is one pool of jobs on CV_THREADS threads, the longest first:
 * the model (demixing, SVR maps, LWLR maps, then the report's figures of it, in that order),
 * the Fig. 4 curves' folds, the chosen model with each actor and then each take held out.
 * They learn from the trials and write only their own parts of the report, so one thread
 * never waits for a stage of another to end, and the results are those of running them one
 * after the other. Their errors are reported in that order too.
 */
struct model_job {
    struct trainer *tr;
    struct prim_model *m;
    int rc;
};

static void
model_job_run(void *ctx, size_t i)
{
    struct model_job *mj = ctx;
    (void)i;
    mj->rc = build_model(mj->tr, mj->m);
    if (mj->rc == 0)
        mj->rc = figures(mj->tr, mj->m);
}

struct task {
    void (*run)(void *ctx, size_t i);
    void *ctx;
    size_t i;
};

struct tasks {
    struct task *t;
    size_t n;
};

static void
task_run(void *ctx, size_t k)
{
    struct tasks *ts = ctx;
    ts->t[k].run(ts->t[k].ctx, ts->t[k].i);
}

static void
add_tasks(struct tasks *ts, void (*run)(void *ctx, size_t i), void *ctx, size_t n)
{
    for (size_t i = 0; i < n; i++)
        ts->t[ts->n++] = (struct task){run, ctx, i};
}

static int
train_jobs(struct trainer *tr, struct prim_model *m)
{
    struct prim__train_report *rep = tr->report;
    struct model_job mj = {tr, m, 0};
    struct curve_jobs *cj = prim__calloc(1, sizeof(*cj));
    struct cv_jobs by_actor = {0}, by_take = {0};
    struct paper_jobs pj = {*tr, NULL, NULL};
    pj.tr.err = NULL;
    pj.rows = rep->paper = prim__calloc(tr->n_actors, sizeof(*rep->paper));
    pj.rc = prim__calloc(tr->n_actors, sizeof(*pj.rc));
    struct tasks ts = {0};
    int rc = cj && pj.rows && pj.rc ? 0 : PRIM_ENOMEM;
    if (rc == 0)
        rc = curves_begin(tr, cj);
    if (rc == 0)
        rc = cv_begin(tr, BY_ACTOR, tr->n_actors, &by_actor);
    if (rc == 0)
        rc = cv_begin(tr, BY_TAKE, tr->opt->n_takes, &by_take);
    if (rc == 0 && (ts.t = prim__calloc(1 + cj->n + by_actor.n + by_take.n + tr->n_actors,
                                        sizeof(*ts.t))) == NULL)
        rc = PRIM_ENOMEM;
    if (rc != 0) {
        if (cj != NULL)
            free(cj->fold_of);
        free(cj);
        free(by_actor.jobs);
        free(by_take.jobs);
        free(pj.rc);
        return rc;
    }
    add_tasks(&ts, model_job_run, &mj, 1);
    add_tasks(&ts, curve_job_run, cj, cj->n);
    add_tasks(&ts, cv_job_run, &by_actor, by_actor.n);
    add_tasks(&ts, cv_job_run, &by_take, by_take.n);
    add_tasks(&ts, paper_job_run, &pj, tr->n_actors);
    run_parallel(ts.n, task_run, &ts);
    free(ts.t);
    rc = mj.rc;
    int rc_curves = curves_end(tr, cj);
    if (rc == 0)
        rc = rc_curves;
    double q[4];
    int rc_cv = cv_end(tr, &by_actor, &rep->folds, &rep->n_folds, q);
    for (int i = 0; rc == 0 && rc_cv == 0 && i < 4; i++)
        rep->chosen[i].q = q[i];
    if (rc == 0)
        rc = rc_cv;
    rc_cv = cv_end(tr, &by_take, &rep->take_folds, &rep->n_take_folds, q);
    for (int i = 0; rc == 0 && rc_cv == 0 && i < 4; i++)
        rep->chosen[i].q_take = q[i];
    if (rc == 0)
        rc = rc_cv;
    /* The actors with enough straight steps, in order. */
    for (size_t a = 0; a < tr->n_actors; a++) {
        if (rc == 0)
            rc = pj.rc[a];
        if (rep->paper[a].instances > STEP_SOURCES)
            rep->paper[rep->n_paper++] = rep->paper[a];
    }
    snprintf(rep->paper_kind, sizeof(rep->paper_kind),
             "one actor's straight steps (gait cycles turning the hips less than %g rad and "
             "travelling within %g rad of their facing), %d step sources fitted from the "
             "principal components for %d iterations as every cross-validation fold is, Q as "
             "q_kind; q_train in-sample, q_take with each of the actor's takes held out in turn "
             "(learned from the actor's other takes); pooled: all actors and actions, each actor "
             "held out (chosen.all.q)",
             STRAIGHT_TURN_RAD, STRAIGHT_AIM_RAD, STEP_SOURCES, CV_ITERATIONS);
    free(pj.rc);
    free(cj);
    return rc;
}

/* ---- Entry points --------------------------------------------------------------------- */

static int
train(const struct prim_train_options *given, struct prim_model **model, char **report_json,
      struct prim_error *err)
{
    /* The first version of the struct ends with progress_ctx. */
    struct prim_train_options copy;
    if (given != NULL && prim__options_read(&copy, sizeof(copy), given,
                                            offsetof(struct prim_train_options, progress_ctx) +
                                                sizeof(given->progress_ctx)) != 0)
        return prim__error(err, PRIM_EINVAL, NULL, 0,
                           "options: expected size set to sizeof(struct prim_train_options) "
                           "(PRIM_TRAIN_OPTIONS_INIT)");
    const struct prim_train_options *opt = given != NULL ? &copy : NULL;
    if (opt == NULL || model == NULL || opt->n_takes == 0 || opt->takes == NULL)
        return prim__error(err, PRIM_EINVAL, NULL, 0, "expected at least one take to train on");
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    struct prim__train_report rep = {0};
    struct trainer tr = {.opt = opt, .err = err, .n = opt->samples ? opt->samples : DEFAULT_SAMPLES,
                         .report = &rep};
    struct prim_model *m = prim__model_new();
    rep.n_samples = tr.n;
    rep.model_starts = model_budget.restarts;
    rep.model_iterations = model_budget.iterations;
    rep.n_takes = opt->n_takes;
    rep.takes = prim__calloc(opt->n_takes, sizeof(*rep.takes));
    tr.actors = prim__calloc(opt->n_takes, sizeof(*tr.actors));
    int rc = m && rep.takes && tr.actors ? 0 : PRIM_ENOMEM;
    if (rc == 0 && (tr.n < 16 || tr.n > 1024))
        rc = prim__error(err, PRIM_EINVAL, NULL, 0, "samples: expected 16 to 1024, found %zu",
                         tr.n);
    /* The provenance records it as a JSON integer. */
    if (rc == 0 && opt->seed > (unsigned long)INT64_MAX)
        rc = prim__error(err, PRIM_EINVAL, NULL, 0, "seed: expected 0 to %" PRId64 ", found %lu",
                         INT64_MAX, opt->seed);
    if (rc == 0)
        rc = import_takes(&tr);
    if (rc == 0)
        rc = train_jobs(&tr, m);
    if (rc == 0) {
        m->provenance = prim__provenance_dump(tr.opt, tr.n);
        m->report = prim__report_dump(&rep, 0);
        if (m->provenance == NULL || m->report == NULL)
            rc = PRIM_ENOMEM;
    }
    if (rc == 0)
        rc = prim__runtime_build(m, &m->runtime);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    rep.seconds = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (rc == 0 && report_json != NULL && (*report_json = prim__report_dump(&rep, 1)) == NULL)
        rc = PRIM_ENOMEM;
    for (size_t i = 0; i < tr.n_trials; i++) {
        free(tr.trials[i].x);
        free(tr.trials[i].contact);
    }
    free(tr.trials);
    free(tr.actors);
    free(rep.takes);
    free(rep.folds);
    free(rep.take_folds);
    free(rep.paper);
    free(rep.fig.sources);
    if (rc != 0) {
        prim_model_unref(m);
        return rc;
    }
    *model = m;
    return 0;
}

int
prim_train(const struct prim_train_options *opt, struct prim_model **model, char **report_json,
           struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, train(opt, model, report_json, err), NULL);
}
