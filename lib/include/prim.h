/* SPDX-License-Identifier: MIT */
/*
 * prim.h - the one public header of libprim.
 *
 * libprim imports real motion capture, retargets it to the 17-joint contract skeleton
 * (../shared/DESIGN.md, "Skeleton and conventions"), learns movement primitives from it and
 * synthesizes walking and reaching. This header exposes opaque objects only; every function
 * that can fail returns 0 or a negative PRIM_E* code and writes its out-parameters only on
 * success. Unless a comment says otherwise, functions are safe to call from several threads
 * on different objects, and on the same object only if every caller only reads it.
 *
 * Conventions (contract): glTF coordinates (right-handed, +Y up, +Z forward), metres,
 * seconds, radians; quaternions are [x, y, z, w] with unit norm, local to the parent joint
 * in the rest pose; the root position is the hips position in world space.
 */
#ifndef PRIM_H
#define PRIM_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The library's version (semantic: a new major breaks callers, a new minor only adds). The
 * build checks that they are the project's version. */
#define PRIM_VERSION_MAJOR 0
#define PRIM_VERSION_MINOR 2
#define PRIM_VERSION_PATCH 0
#define PRIM_VERSION "0.2.0"

/* What the shared library exports: this header's functions and nothing else. */
#if defined(__GNUC__)
#define PRIM_API __attribute__((visibility("default")))
#else
#define PRIM_API
#endif

/* The version of the library linked, "MAJOR.MINOR.PATCH" (static storage): a program built
 * against one header can tell which library it runs with. */
PRIM_API const char *prim_version(void);

/* Frees what a function here returns "to be freed with prim_free()" (arrays and strings
 * allocated inside the library, so by its allocator); NULL is a no-op. */
PRIM_API void prim_free(void *p);

/* Status codes. Every fallible function returns 0 or one of these. */
enum prim_status {
    PRIM_OK = 0,
    PRIM_ENOMEM = -1,   /* an allocation failed */
    PRIM_EINVAL = -2,   /* an argument broke the function's contract */
    PRIM_EIO = -3,      /* a file could not be opened, read or written */
    PRIM_EFORMAT = -4,  /* input is not in the expected format */
    PRIM_ENUMERIC = -5, /* a value is not a finite number, or a solve failed */
    PRIM_ERANGE = -6,   /* a value is a number but outside what makes sense */
    PRIM_EVERSION = -7, /* a file is of a version this library does not read */
};

/* A short English description of a status code; never NULL, static storage. */
PRIM_API const char *prim_strerror(int status);

/*
 * Where and why input was rejected, filled by loaders and parsers that take one (like
 * jansson's json_error_t). Callers may pass NULL. `line` and `column` are 1-based and 0 where
 * they do not apply. `text` is one sentence a user can act on, e.g.
 * "expected 69 channel values, found 66".
 */
struct prim_error {
    char path[256];
    long line;
    long column;
    char text[256];
};

/* ---- The contract skeleton ------------------------------------------------------------ */

/* The 17 joints, parent before child (DESIGN.md). */
enum prim_joint {
    PRIM_JOINT_HIPS,
    PRIM_JOINT_SPINE,
    PRIM_JOINT_CHEST,
    PRIM_JOINT_NECK,
    PRIM_JOINT_HEAD,
    PRIM_JOINT_L_SHOULDER,
    PRIM_JOINT_L_ELBOW,
    PRIM_JOINT_L_WRIST,
    PRIM_JOINT_R_SHOULDER,
    PRIM_JOINT_R_ELBOW,
    PRIM_JOINT_R_WRIST,
    PRIM_JOINT_L_HIP,
    PRIM_JOINT_L_KNEE,
    PRIM_JOINT_L_ANKLE,
    PRIM_JOINT_R_HIP,
    PRIM_JOINT_R_KNEE,
    PRIM_JOINT_R_ANKLE,
    PRIM_JOINT_COUNT
};

/* The contract name of a joint ("hips", "l_elbow", ...), or NULL if out of range. */
PRIM_API const char *prim_joint_name(int joint);

/* The parent of a joint, -1 for the hips and for an out-of-range joint. */
PRIM_API int prim_joint_parent(int joint);

/* ---- Takes: motion capture in its own skeleton ---------------------------------------- */

/*
 * A take is one imported motion-capture file in its source skeleton: joint names and
 * hierarchy, rest offsets, and per frame the root position and every joint's local rotation.
 * Immutable after load.
 */
struct prim_take;

/*
 * Imports a BVH file, or an Acclaim AMC file with its ASF skeleton.
 *
 * path:     borrowed; a .bvh file, or an .amc file (any letter case) when asf_path is given.
 * asf_path: borrowed; the ASF skeleton of an AMC take, NULL for BVH.
 * out:      on success, a new take owned by the caller (free with prim_take_free()).
 * err:      optional; on failure, where and why.
 *
 * Returns 0, PRIM_EINVAL (NULL path or out, an AMC without ASF), PRIM_EIO (cannot read),
 * PRIM_EFORMAT (syntax, truncation, wrong channel counts, text where a number belongs,
 * unknown joints), PRIM_ENUMERIC (NaN, infinity, numbers that overflow), PRIM_ERANGE (absurd
 * values: huge offsets or angles, frame rates outside 1..10000 Hz, more than 10^7 frames) or
 * PRIM_ENOMEM.
 */
PRIM_API int prim_take_load(const char *path, const char *asf_path, struct prim_take **out,
                            struct prim_error *err);

/* Frees a take; NULL is a no-op. */
PRIM_API void prim_take_free(struct prim_take *take);

/* The number of motion frames, after any rest-pose frame 0 was dropped (see below). */
PRIM_API size_t prim_take_frame_count(const struct prim_take *take);

/* Frames per second, > 0. */
PRIM_API double prim_take_fps(const struct prim_take *take);

/* The number of joints with rotations (End Sites are not joints). */
PRIM_API size_t prim_take_joint_count(const struct prim_take *take);

/* A joint's source name (borrowed, lives as long as the take), NULL if out of range. */
PRIM_API const char *prim_take_joint_name(const struct prim_take *take, size_t joint);

/* A joint's parent index, -1 for the root and for an out-of-range joint. */
PRIM_API int prim_take_joint_parent(const struct prim_take *take, size_t joint);

/* "bvh" or "amc". */
PRIM_API const char *prim_take_format(const struct prim_take *take);

/* The length unit of the file as a word ("cm", "m", "asf-unit") and its size in metres. */
PRIM_API const char *prim_take_units(const struct prim_take *take);
PRIM_API double prim_take_unit_m(const struct prim_take *take);

/* Whether the file's frame 0 was a converter's rest pose, and was dropped. */
PRIM_API bool prim_take_rest_frame_dropped(const struct prim_take *take);

/* ---- Clips: takes retargeted to the contract skeleton --------------------------------- */

/*
 * A clip is a take retargeted to the 17 contract joints in glTF conventions: per frame the
 * root position (metres) and 17 local quaternions. Its rest pose is canonical, whatever the
 * source's: spine, neck and head point up (+Y), arms sideways (left along +X), legs down,
 * feet forward (+Z); bone lengths are the source actor's. Immutable after creation.
 */
struct prim_clip;

/*
 * Retargets a take. Dropped source joints fold their rotation into their children, so the
 * world rotations of the kept joints are the source's; their world positions follow the
 * source as closely as a fixed-offset skeleton allows.
 *
 * take: borrowed. out: a new clip owned by the caller. err: optional.
 * Returns 0, PRIM_EINVAL, PRIM_EFORMAT (a contract joint has no match in the source; the
 * message names it) or PRIM_ENOMEM.
 */
PRIM_API int prim_clip_from_take(const struct prim_take *take, struct prim_clip **out,
                                 struct prim_error *err);

/*
 * How closely a clip made from a take follows it: for each contract joint, the largest
 * distance in metres over all frames between its position relative to the hips in the clip
 * and that of its source joint in the take (0 for the hips; the root track itself is
 * exact). take and clip: borrowed; clip must come from prim_clip_from_take(take).
 * Returns 0, PRIM_EINVAL (frame counts differ) or PRIM_ENOMEM.
 */
PRIM_API int prim_clip_fit_error(const struct prim_clip *clip, const struct prim_take *take,
                                 double err_m[PRIM_JOINT_COUNT]);

/* One action a clip was cut into (the paper's action types; DESIGN.md, "Data flow"). */
struct prim_action_info {
    const char *type;      /* static: "step", "adapt", "reach", "start" or "stop" */
    size_t first, last;    /* clip frames it spans */
    int foot;              /* gait cycles: the foot whose heel strikes bound it, 0 left, 1
                            * right; -1 for a reach */
    int hand;              /* the reaching hand: 0 left, 1 right, -1 none */
    double length_m;       /* horizontal root travel */
    double duration_s;
    double turn_rad;       /* heading change, + = to the left */
    double reach_height_m; /* adapt, reach: the hand's extreme above the floor; else 0 */
};

/*
 * Cuts a clip into actions from its own kinematics (foot contacts, the hands' extremes).
 * actions: a new array (prim_free()) of *n entries, NULL when *n is 0; note, if not NULL, gets
 * why nothing was cut or what was left out (256 bytes). Returns 0, PRIM_EINVAL or
 * PRIM_ENOMEM.
 */
PRIM_API int prim_clip_actions(const struct prim_clip *clip, struct prim_action_info **actions,
                               size_t *n, char note[256]);

/*
 * A copy of a clip at another frame rate (positions interpolated linearly, rotations by
 * slerp). fps in Hz, 1 to 10000. Returns 0, PRIM_EINVAL or PRIM_ENOMEM.
 */
PRIM_API int prim_clip_resample(const struct prim_clip *clip, double fps, struct prim_clip **out);

/*
 * A clip made by the caller (a synthesized walk, say) of n_frames frames at fps Hz (1 to
 * 10000) on the contract skeleton with these bone offsets from each joint's parent
 * (offsets_m, 17 x 3 row-major, the hips' ignored) and leaf bone ends (ends_m, 17 x 3: the
 * head's top, the hands, the toes, from their joints; both as prim_model_skeleton() gives
 * them). Every frame starts as the rest pose at the origin; prim_clip_set_pose() sets them.
 * Returns 0, PRIM_EINVAL (no frames, a rate out of range, a value not finite) or PRIM_ENOMEM.
 */
PRIM_API int prim_clip_new(size_t n_frames, double fps, const double *offsets_m,
                           const double *ends_m, struct prim_clip **out);

/* Sets one frame: root (hips) position in metres and local unit quaternions [x, y, z, w]
 * (rot, 17 x 4 row-major), as prim_agent_step() gives them. Returns 0 or PRIM_EINVAL (frame
 * out of range, a value not finite). */
PRIM_API int prim_clip_set_pose(struct prim_clip *clip, size_t frame, const double root_m[3],
                                const double *rot);

/* Frees a clip; NULL is a no-op. */
PRIM_API void prim_clip_free(struct prim_clip *clip);

/* The name of the source joint that plays a contract joint (borrowed), NULL if out of range. */
PRIM_API const char *prim_clip_source_name(const struct prim_clip *clip, int joint);

PRIM_API size_t prim_clip_frame_count(const struct prim_clip *clip);
PRIM_API double prim_clip_fps(const struct prim_clip *clip);

/* The rest offset of each joint from its parent in metres (the hips' is zero). */
PRIM_API void prim_clip_offsets(const struct prim_clip *clip,
                                double offsets_m[PRIM_JOINT_COUNT][3]);

/*
 * One frame of a clip: root position in metres and local quaternions [x, y, z, w].
 * Returns 0 or PRIM_EINVAL when frame is out of range (outputs untouched).
 */
PRIM_API int prim_clip_pose(const struct prim_clip *clip, size_t frame, double root_m[3],
                            double rot[PRIM_JOINT_COUNT][4]);

/*
 * A point fixed in a joint's frame (local_m, metres: a heel under the ankle, the palm from the
 * wrist), where it is in the world at one frame. Returns 0 or PRIM_EINVAL (frame or joint
 * out of range).
 */
PRIM_API int prim_clip_point(const struct prim_clip *clip, size_t frame, int joint,
                             const double local_m[3], double out_m[3]);

/*
 * World positions in metres of the 17 joints at one frame (forward kinematics).
 * Returns 0 or PRIM_EINVAL when frame is out of range.
 */
PRIM_API int prim_clip_positions(const struct prim_clip *clip, size_t frame,
                                 double pos_m[PRIM_JOINT_COUNT][3]);

/*
 * Writes a clip as BVH: the 17 contract joints with End Sites, metres, root OFFSET 0 with
 * absolute position channels, Z-X-Y Euler channels in degrees, the clip's own frame rate.
 * Returns 0, PRIM_EINVAL or PRIM_EIO (err says which file and why).
 */
PRIM_API int prim_clip_save_bvh(const struct prim_clip *clip, const char *path,
                                struct prim_error *err);

/*
 * Writes a clip as glTF 2.0 binary (GLB, one file): nodes 0..16 are the contract joints
 * (names and hierarchy as above, rest offsets as translations), one skin over them with
 * inverse bind matrices for the canonical rest pose, standing at the origin on the floor; a
 * stick-figure mesh bound to the skin (one box a bone); and one animation named after the
 * file: the hips' translation and every joint's rotation, LINEAR, one key a frame at the
 * clip's rate, duration (frames - 1) / fps. Coordinates are glTF's, as the clip's already
 * are: metres, +Y up, +Z forward. The file is written whole or not at all (a temporary file
 * renamed into place).
 *
 * clip, path: borrowed. err: optional.
 * Returns 0, PRIM_EINVAL (no clip, no file name, no frames, a rate outside 1 to 10000 Hz),
 * PRIM_ENUMERIC (a root position, offset or rotation that is not finite, a position beyond
 * 1e5 m, a rotation of zero length: err names the joint and frame), PRIM_ERANGE (more than
 * one GLB file can hold, 4 GiB, or frames float32 times cannot tell apart), PRIM_EIO (err
 * says which file and why) or PRIM_ENOMEM. Any thread.
 */
PRIM_API int prim_clip_save_glb(const struct prim_clip *clip, const char *path,
                                struct prim_error *err);

/* ---- Models ---------------------------------------------------------------------------- */

/*
 * A learned model (`prim train`, models/default.json): sources, delays, SVR maps, per-action
 * weights and LWLR maps, comfort distance. Immutable and reference-counted; any thread may
 * use one, and ref/unref are atomic.
 */
struct prim_model;

/*
 * Loads a model file. Every field is checked; a bad or truncated file is rejected with a
 * message naming the field. path: borrowed. out: a new model with one reference, owned by
 * the caller. Returns 0, PRIM_EINVAL, PRIM_EIO, PRIM_EFORMAT (not JSON, missing or mistyped
 * fields), PRIM_EVERSION (another format version), PRIM_ENUMERIC, PRIM_ERANGE or PRIM_ENOMEM.
 */
PRIM_API int prim_model_load(const char *path, struct prim_model **out, struct prim_error *err);

/* Takes another reference; returns model. */
PRIM_API struct prim_model *prim_model_ref(struct prim_model *model);

/* Drops a reference, freeing the model with the last one; NULL is a no-op. */
PRIM_API void prim_model_unref(struct prim_model *model);

/* ---- Training and evaluation ---------------------------------------------------------- */

/* One take to learn from. All strings borrowed. */
struct prim_train_take {
    const char *path;    /* .bvh or .amc */
    const char *asf;     /* the ASF of an AMC take, else NULL */
    const char *name;    /* how the provenance names it (a path relative to its data folder) */
    const char *actor;   /* who performed it: cross-validation leaves whole actors out */
    const char *licence; /* recorded in the provenance */
};

/*
 * The options structs (prim_train_options, prim_agent_options) can grow at their end without
 * breaking a program built against an older prim.h: each begins with `size`, the struct's
 * sizeof as the program was compiled, which its PRIM_..._OPTIONS_INIT sets (with every other
 * field 0, its default). The library reads no byte beyond `size` and gives a field it does not
 * reach its default; a size smaller than the first version's is PRIM_EINVAL.
 */
struct prim_train_options {
    size_t size;                         /* sizeof(struct prim_train_options) */
    const struct prim_train_take *takes; /* borrowed, n_takes */
    size_t n_takes;
    size_t samples;        /* samples per action instance; 0 = 64 */
    unsigned long seed;    /* of every random start; 0 = 1 */
    const char *arguments; /* borrowed: the command line, recorded in the provenance */
    /* Optional progress: a stage ("import", "demix", "svr", "lwlr", "cross-validation"),
     * what is being done, and a count. Calls come one at a time, but from training's worker
     * threads, the model's stages interleaved with the cross-validation's. */
    void (*progress)(void *ctx, const char *stage, const char *detail, size_t done,
                     size_t total);
    void *progress_ctx;
};
#define PRIM_TRAIN_OPTIONS_INIT                                                                    \
    {                                                                                              \
        .size = sizeof(struct prim_train_options)                                                  \
    }

/*
 * The whole pipeline: import, retarget, segment, time-normalize, step-wise anechoic
 * demixing, SVR, LWLR, cross-validated quality curves (on two threads). Deterministic:
 * the same options give the same model. model: a new model with one reference. report_json: if not
 * NULL, a new string (prim_free()) with the training report (DESIGN.md: q, q_centred, chosen, cv,
 * seconds). Returns 0, PRIM_EINVAL, a take's import error (err names the file), PRIM_ERANGE
 * (too little data: the message says what is missing), PRIM_ENUMERIC or PRIM_ENOMEM.
 */
PRIM_API int prim_train(const struct prim_train_options *opt, struct prim_model **model,
                        char **report_json, struct prim_error *err);

/* Writes a model file (atomically). Returns 0, PRIM_EINVAL, PRIM_EIO or PRIM_ENOMEM. */
PRIM_API int prim_model_save(const struct prim_model *model, const char *path,
                             struct prim_error *err);

/*
 * How well a model reconstructs a take it may never have seen: its actions' signals with
 * the model's sources and delays, weights re-fitted (q), and with as many of the model's
 * PCA components (q_pca), both of the Fig. 4 kind. actions: the number of action instances
 * the take was cut into. Returns 0, an import error, PRIM_ERANGE (nothing to cut) or
 * PRIM_ENOMEM.
 */
PRIM_API int prim_eval(const struct prim_model *model, const char *path, const char *asf, double *q,
                       double *q_pca, size_t *actions, struct prim_error *err);

/* ---- Agents: online synthesis ---------------------------------------------------------- */

/*
 * An agent walks to a goal and reaches for it (DESIGN.md, "The method, as built"): a leader
 * Hopf oscillator with followers star-coupled to it produces the sources, the planner picks
 * the actions and their step lengths so that the reach starts where the learned reach brings
 * the hand to the target (prim_agent_stance_m), and weights learned by LWLR for each planned
 * step are blended at the transitions. It starts standing; its right foot steps first (each
 * gait cycle runs from a heel strike of the left foot to its next), it reaches with the right
 * hand, or the left for a goal on its left, and then rises into its stand again. An agent is plain memory of a few kilobytes with a reference to its model;
 * one thread at a time may use it. prim_agent_step() allocates nothing and takes no lock.
 */
struct prim_agent;

/* How the sources are evaluated per frame. */
enum prim_evaluator {
    PRIM_EVALUATOR_FAST = 0,   /* tabulated maps (the default; within 1e-4 of libsvm) */
    PRIM_EVALUATOR_LIBSVM = 1, /* libsvm's svm_predict: the reference, hundreds of times slower */
};

struct prim_agent_options {
    size_t size;           /* sizeof(struct prim_agent_options); see prim_train_options */
    double x_m, z_m;       /* where it stands on the floor (the hips above it) */
    double heading_rad;    /* the way it faces: 0 = +Z, positive turns left (towards +X) */
    enum prim_evaluator evaluator;
};
#define PRIM_AGENT_OPTIONS_INIT                                                                    \
    {                                                                                              \
        .size = sizeof(struct prim_agent_options)                                                  \
    }

/* What prim_agent_step() reports besides the pose (bits of prim_pose.events). */
enum prim_agent_event {
    PRIM_EVENT_ACTION = 1 << 0,  /* a new action began this frame */
    PRIM_EVENT_PLAN = 1 << 1,    /* replanned to other actions or lengths (not raised for the
                                  * plan prim_agent_set_goal() makes: read it then) */
    PRIM_EVENT_REACHED = 1 << 2, /* the reach for the current goal has ended */
};

/* What an agent does, by the paper's action types; the numbers are the binary frame's action
 * codes (proto/README.md). */
enum prim_action {
    PRIM_ACTION_STAND = 0, /* standing: the held pose */
    PRIM_ACTION_START = 1, /* the first gait cycle, from standing */
    PRIM_ACTION_STEP = 2,  /* a normal gait cycle */
    PRIM_ACTION_ADAPT = 3, /* the gait cycle in which the reach begins */
    PRIM_ACTION_REACH = 4, /* the reach, standing */
};

/* The name of an action as the protocol writes it ("stand", "start", "step", "adapt",
 * "reach"; static storage), NULL for a value out of range. */
PRIM_API const char *prim_action_name(enum prim_action action);

/* One frame of an agent. */
struct prim_pose {
    double root[3];                  /* hips position, world, metres */
    double rot[PRIM_JOINT_COUNT][4]; /* local quaternions [x y z w]; the hips' is its world */
    enum prim_action kind;           /* the action in play */
    const char *action;              /* static: prim_action_name(kind) */
    double phase;                    /* progress through the action, [0, 1) */
    unsigned events;                 /* prim_agent_event bits */
};

/* One planned action: what is left to do, the current one first. */
struct prim_plan_action {
    enum prim_action kind; /* start, step, adapt or reach */
    const char *type;      /* static: prim_action_name(kind) */
    double length_m;       /* planned horizontal travel of the hips */
    double duration_s;
};

/*
 * A new standing agent. model: a reference is taken; it must come from prim_model_load()
 * or prim_train(). opt may be NULL (origin, facing +Z, fast evaluator): the defaults of
 * PRIM_AGENT_OPTIONS_INIT. The first agent of a
 * model measures how far its gait cycles carry the hips (7 ms for the default model; an
 * agent made at the same moment on another thread waits for it). Returns 0, PRIM_EINVAL or
 * PRIM_ENOMEM.
 */
PRIM_API int prim_agent_new(struct prim_model *model, const struct prim_agent_options *opt,
                            struct prim_agent **out);

/* NULL is a no-op. */
PRIM_API void prim_agent_free(struct prim_agent *agent);

/*
 * Sets the point to reach for, world metres: the agent turns towards it, walks and reaches
 * with its right hand (the left for a goal more than 20 degrees to the left of its heading,
 * not behind it); a goal moved while it walks is replanned at the next gait cycle,
 * inserting steps. Returns 0, PRIM_EINVAL (not finite) or PRIM_ERANGE (a height outside what
 * the model was trained on, or farther than PRIM_AGENT_MAX_GOAL_M), with err saying why.
 * A goal given once the reach has begun (the adaptive step or the reach in play) is taken
 * when that reach ends: PRIM_EVENT_REACHED comes for the reach in play, with PRIM_EVENT_PLAN
 * for the new goal's plan, and the walk to it begins once the agent has risen into its stand;
 * until then prim_agent_goal() and prim_agent_plan() say the reach's.
 * A goal at a new height poses the learned reach for it (up to five maps asked, some 300
 * poses: measured 1.8 million instructions with the shipped model, a few hundred frames'
 * worth) to find the stance it is reached from (prim_agent_stance_m); one at the height
 * before costs a replan.
 */
#define PRIM_AGENT_MAX_GOAL_M 100.0
PRIM_API int prim_agent_set_goal(struct prim_agent *agent, const double target[3],
                                 struct prim_error *err);

/*
 * Advances the agent by dt seconds (0 < dt <= 1) and writes its pose. Returns 0 or
 * PRIM_EINVAL (bad dt: nothing changes).
 *
 * Cost: a frame costs about the same every time, but for the frame that commits the last
 * gait cycle before the adaptive step (and, where that cycle could not be made short enough,
 * the adaptive step itself). That frame calibrates the cycle's length: it runs up to four
 * copies of the agent ahead, at this dt and for the legs alone, each until the reach would
 * begin (the rest of this action, the one calibrated and any before the reach; never more
 * than 10 s), so it costs as much as some hundred ordinary frames. A caller stepping many
 * agents to one deadline should expect such a frame at most twice in each agent's walk to a
 * goal.
 */
PRIM_API int prim_agent_step(struct prim_agent *agent, double dt, struct prim_pose *out);

/*
 * A hint, nothing else, for a caller stepping many agents in turn: before stepping agent i,
 * call it with agents i + 1 and i + 2 (NULL past the last), and their memory arrives while
 * agent i computes. It loads in two stages, as one agent's memory cannot be asked for at
 * once: the agent two ahead gets its own fields, which say where its action's weights are,
 * and the next one, whose fields came with the call before, gets those weights.
 */
PRIM_API void prim_agent_prefetch(const struct prim_agent *next,
                                  const struct prim_agent *after_next);

/* The plan: up to max actions into out; returns how many there are in all. */
PRIM_API size_t prim_agent_plan(const struct prim_agent *agent, struct prim_plan_action *out,
                                size_t max);

/*
 * The goal the agent walks to or reaches for (world metres) into target, if it has one:
 * returns false (target untouched) before any goal, after prim_agent_stop() and once the
 * reach for it has ended (PRIM_EVENT_REACHED).
 */
PRIM_API bool prim_agent_goal(const struct prim_agent *agent, double target[3]);

/*
 * Drops the agent's goal: it finishes the action in play (a gait cycle, or the reach; and
 * the next one too if that was already blending in, the last tenth of the cycle) and then
 * stands, rising into its stand from the walk's last pose over the stand's first period as
 * after a reach. Its plan is then only the action in play; no PRIM_EVENT_REACHED follows.
 * A standing agent stays as it is. Returns 0, or PRIM_EINVAL for a NULL agent.
 */
PRIM_API int prim_agent_stop(struct prim_agent *agent);

/*
 * Which of the feet's points stand on the floor, held where they were put down, after the
 * last prim_agent_step(): contacts[0] the left heel, [1] the left toe, [2] the right heel,
 * [3] the right toe (the points of prim_model_heels()). Standing, all four are; walking,
 * those of the foot that carries the body.
 */
PRIM_API void prim_agent_contacts(const struct prim_agent *agent, bool contacts[4]);

/*
 * For the last reach: how far the primitives alone would have left the hand from the target
 * (before the arm is corrected), metres; NaN before any reach.
 */
PRIM_API double prim_agent_reach_miss(const struct prim_agent *agent);

/*
 * For the goal last set: how far from it the hips are when the reach begins (horizontal, m),
 * the stance from which the learned reach for the goal's height brings the palm to it (the
 * goal a little to the right of the heading); NaN before any goal.
 */
PRIM_API double prim_agent_stance_m(const struct prim_agent *agent);

/* The model's skeleton: joint offsets from their parents, and the leaves' bone ends (m). */
PRIM_API void prim_model_skeleton(const struct prim_model *model,
                                  double offsets_m[PRIM_JOINT_COUNT][3],
                                  double ends_m[PRIM_JOINT_COUNT][3]);

/*
 * Where each foot meets the floor: the heel of the left (heels_m[0]) and the right foot, in
 * metres in its ankle joint's frame; the toe is the ankle's bone end. The heel is the point
 * under the ankle when the foot stands flat, learned from the data (a model trained before
 * heels were learned gives the ankle itself, 0).
 */
PRIM_API void prim_model_heels(const struct prim_model *model, double heels_m[2][3]);

/* The stance-to-target distance of the reach, learned from the data (m). */
PRIM_API double prim_model_comfort_m(const struct prim_model *model);

/* The typical height of a reach target above the floor, and the range trained on (m). */
PRIM_API double prim_model_reach_height_m(const struct prim_model *model, double range_m[2]);

/*
 * The model's provenance (tool, arguments, takes and their licences) and its training report
 * (DESIGN.md: q, q_centred, chosen, cv, figures, ...) as the JSON text the model file holds;
 * borrowed, valid while the model is. NULL when the file had none.
 */
PRIM_API const char *prim_model_provenance_json(const struct prim_model *model);
PRIM_API const char *prim_model_report_json(const struct prim_model *model);

#ifdef __cplusplus
}
#endif

#endif /* PRIM_H */
