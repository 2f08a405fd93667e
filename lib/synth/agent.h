/* SPDX-License-Identifier: MIT */
/*
 * agent.h - an agent's state, shared by the files that make it move: agent.c (its state
 * machine and the API), mix.c (its signals), slot.c (an action's weights), approach.c (the
 * plan and its calibration), reach.c (the reach) and feet.c (its feet and the root). One
 * thread at a time per agent (prim.h).
 */
#ifndef PRIM_AGENT_H
#define PRIM_AGENT_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>

#include "body.h"
#include "hopf.h"
#include "model.h"
#include "planner.h"
#include "private.h"

#define PRIM__AGENT_BETA (PRIM_PI / 5.0) /* Eq. 2's half-width of the blend, rad of phase */
/* The reach's map is asked for heights down to this much below its lowest instance: its
 * reaches stop 10-17 cm above the heights they are asked for (LWLR averages the deepest with
 * their neighbours), so a target on the floor needs the map's linear trend a little beyond. */
#define PRIM__REACH_BELOW_M 0.2
#define PRIM__AGENT_MAX_SOURCES PRIM__RUNTIME_MAX_SOURCES
#define PRIM__AGENT_STAND 0         /* action "type" of the held pose */
#define PRIM__AGENT_STAND_OMEGA 4.0 /* rad/s: the oscillator idles at this rate while standing */

/* One action's weights as LWLR gives them for its planned step. */
struct slot {
    int type;         /* enum prim__action_type, or PRIM__AGENT_STAND */
    size_t n_sources; /* the periodic sources its weights mix (none for a held pose) */
    double length_m, duration_s, height_m;
    double drift_rad;      /* the way its hips travel, against the heading */
    double turn_rad;       /* START, STEP: the turn its map was asked for */
    bool mirrored;         /* its signals are the mirror image (a reach with the left hand) */
    const double *contact; /* the model's: each foot on the floor by sample, in the data; or
                            * NULL (a held pose, or a model without it) */
    /* Mixed in double, kept in float: every frame reads them, and at thousands of agents
     * their memory costs more than their arithmetic (float's 6e-8 is 1e-8 rad here). */
    float mean[PRIM__SIGNALS];
    float w0[PRIM__SIGNALS];
    float w[PRIM__AGENT_MAX_SOURCES][PRIM__SIGNALS]; /* source-major */
};

/* A slot filled for a planned action, kept for copies that will commit that action. */
struct prefilled {
    struct prim__planned p;
    struct slot s;
};

/*
 * What a frame reads or writes comes first, up to slot: at thousands of agents a frame
 * begins in cache misses, one a line, so these fields share as few lines as they can, and
 * prim_agent_prefetch() asks for them all at once.
 */
struct prim_agent {
    struct prim_model *model; /* a reference */
    const struct prim__runtime *rt;
    enum prim_evaluator evaluator;
    unsigned events;
    bool predicting; /* a copy run ahead by calibrate(): no calibration, no reach planning */
    double last_dt;  /* s: the step the copies run ahead at, the caller's own */

    struct prim__hopf_network net;
    double phase_prev;
    int prev, cur, next; /* indices into slot */
    bool have_prev, next_committed;

    bool has_goal, goal_pending; /* goal_pending: set while standing, start not yet begun */
    double goal[3];

    double heading0, turn; /* heading at the action's start and its turn, rad */
    double heading;
    double root[3];
    /* The feet: each sole point (foot * 2 + 0 heel, 1 toe) on the floor keeps the place it
     * was put down at. */
    bool placed; /* soles_prev and pose_soles_prev are set */
    bool locked[4];
    bool flat[2];             /* each foot has stood flat since it was put down */
    double lock_xz[4][2];     /* world (x, z) */
    double lock_offset[4][2]; /* where it was shown then, less where the pose put it, plus
                               * the hips' approach shift then: what the root leaves out */
    double said_root[4][2];   /* (x, z) where each held point put the hips, the frame before */
    double foot_w[2];         /* how much each foot held the body, the frame before */
    double soles_prev[4][3];  /* the sole points relative to the hips, the frame before */
    double pose_soles_prev[4][3]; /* ... as the pose had them, before the feet were flattened */
    /* What the legs add to each foot's pose: (x, z) of the ankle and a turn about the
     * vertical through it (rad), and their rates. A foot with a point on the floor is
     * placed by them; a foot let go returns to the pose's swing as a critically damped
     * spring from where and how fast it was moving, so without a jump in velocity. */
    double foot_shift[2][3];
    double foot_shift_rate[2][3];
    double ankle_prev[2][2]; /* world (x, z) of each ankle as placed, the frame before */

    double approach_miss;   /* m: how much too far the calibrated reach would begin; the hips
                             * make it up over the adaptive step, the feet held */
    double approach_dir[2]; /* the way they do, towards the goal */
    double root_shift;      /* m: how much of approach_miss the hips have made up */
    double reach_nearer;    /* m (<= 0): the reach begins this much nearer than the hips make
                             * up; it is asked to bring them this much less far */

    /* The reach: the arm is drawn to the target, fully at phase reach_phase, where the
     * primitives alone would have left the hand reach_miss from it. */
    double reach_phase, reach_miss;
    bool reach_active;
    /* Where the goal lies from the hips, (forward, right) of the heading, when the reach
     * begins so that the learned reach brings the palm to it (reach_stance) */
    double stance[2], stance_height; /* for a goal at that height */
    double reach_height;             /* m: what the reach's and adaptive step's maps are asked */
    double aim_bias; /* m: further right the adaptive step aims, as the calibration found */
    bool left_hand;  /* the goal is reached with the left hand (the reach mirrored) */
    /* The walk is the mirror image of the data's: one set off turning the other way from the
     * data's short sharp turns (approach.c).
     * Its start's hips face the other way round of the heading from the stand's, which the
     * heading makes up at once and start_turn (rad) takes back over the blend into it. */
    bool gait_mirrored;
    double start_turn;

    bool smoothed;
    double sig[PRIM__SIGNALS], sig_rate[PRIM__SIGNALS]; /* the smoothed signals */

    /* A frame reads the used rows of the slots it blends, the rest only at transitions. */
    struct slot slot[3];   /* previous, current, next: rotated at each transition */
    double action_root[2]; /* hips (x, z) where the action began */
    /* The stand: the start's first pose, held. After a reach the agent rises into it over
     * the stand's whole first period (rising), from the reach's last pose held. */
    struct slot stand;
    bool rising;
    struct prim__planned plan[PRIM__PLAN_MAX];
    size_t n_plan;
    bool adapt_planned;  /* the adaptive step's length is fixed (set with the cycle before) */
    size_t extra_cycles; /* gait cycles to add to the plan: 1 while replanning because the
                          * last could not reach */

    /* A copy's: the slots of the actions after the one calibrated, borrowed. */
    const struct prefilled *prefilled;
    size_t n_prefilled;

    /* A goal given once the reach had begun (the adaptive step or the reach in play), taken
     * when the reach ends (begin_action). */
    bool has_next_goal;
    double next_goal[3];
};

/* Eq. 2's alpha at phase signed_phi from the transition, in [-beta, beta]: 0 to 1, smooth. */
static inline double
prim__agent_blend_alpha(double signed_phi)
{
    return 0.5 * (1.0 + sin(PRIM_PI * signed_phi / (2.0 * PRIM__AGENT_BETA)));
}

static inline double
prim__horizontal_distance(const double a[3], const double b[3])
{
    return hypot(a[0] - b[0], a[2] - b[2]);
}

/* ---- agent.c ------------------------------------------------------------------------ */

/* A new action begins at the phase wrap. */
void prim__agent_begin_action(struct prim_agent *a);

/* A walk from standing begins: the start (committed) becomes the action at phase 0. */
void prim__agent_start_walk(struct prim_agent *a);

/* ---- mix.c -------------------------------------------------------------------------- */

/*
 * The slots Eq. 2 blends at phase phi: the current one (to) alone, from NULL; or the current
 * into the next over [2 pi - beta, 2 pi), the previous into the current over [0, beta).
 * Returns phi counted from the transition (negative before it).
 */
double prim__agent_blend_window(const struct prim_agent *a, double phi, const struct slot **from,
                                const struct slot **to);

/* Eq. 1 for slot s alone on the cycle at phase phi, s0 = cos(phi / 2), the spans of part (poses
 * computed ahead: holds, a slot's travel, the reach's path). */
void prim__mix_slot_at(const struct prim_agent *a, const struct slot *s,
                       const struct prim__body_part *part, double phi, double sig[PRIM__SIGNALS]);

/* The signals at phase phi of the actions in play (Eq. 1 and 2) from the network's state. */
void prim__mix_now(const struct prim_agent *a, const struct prim__body_part *part, double phi,
                   double sig[PRIM__SIGNALS]);

/* The signals smoothed by the agent's follower over dt; replaces sig with its state. */
void prim__mix_smooth(struct prim_agent *a, const struct prim__body_part *part, double dt,
                      double sig[PRIM__SIGNALS]);

/* ---- slot.c ------------------------------------------------------------------------- */

/* The weights of an action from its LWLR map asked for p's length (the type's defaults if
 * it fails). */
void prim__slot_fill_asked(const struct prim_agent *a, const struct prim__planned *p,
                           struct slot *s);

/* The weights of a planned action, whose length is the hips' travel. */
void prim__slot_fill(const struct prim_agent *a, const struct prim__planned *p, struct slot *s);

/* A held pose: the signals of slot `from` at phase phi, constant. */
void prim__slot_hold(const struct prim_agent *a, const struct slot *from, double phi,
                     struct slot *s);

/* How far a held pose's hips face to the left of the heading (rad). */
double prim__slot_held_yaw(const struct slot *held);

/* ---- approach.c --------------------------------------------------------------------- */

/* Replans from where the hips will be at the end of the current action. */
/*
 * Readies a model's runtime for agents, once, whichever thread comes first (the others wait):
 * the travel tables (runtime.h), which only the agents' own stance rule can measure, and
 * what depends on them (milliseconds: tests/bench/README.md). Returns 0 or PRIM_ENOMEM.
 */
int prim__approach_ready(struct prim_model *model);

void prim__approach_replan(struct prim_agent *a);

/* Decides the next action, beta before the current one ends. */
void prim__approach_commit(struct prim_agent *a);

/* The turn of cycle s (its type, length and drift), begun with the hips at `from` facing
 * `heading`, that leaves the goal where it should be when the cycle ends. */
double prim__approach_turn(const struct prim_agent *a, const struct slot *s, const double from[3],
                           double heading);

/* ---- reach.c ------------------------------------------------------------------------ */

/* The stance for the goal's height and hand: where the learned reach brings the palm there. */
void prim__reach_stance(struct prim_agent *a);

/* The reach begins: when its primitives bring the palm closest, and where its feet stand. */
void prim__reach_plan(struct prim_agent *a);

/* The arm (and the spine) drawn onto the target at phase phi of the reach; updates rot, wr and
 * pos (hips-relative) of the whole pose. */
void prim__reach_arm(const struct prim_agent *a, double phi, double rot[PRIM_JOINT_COUNT * 4],
                     double wr[PRIM_JOINT_COUNT * 4], double pos[PRIM_JOINT_COUNT * 3]);

/* ---- feet.c ------------------------------------------------------------------------- */

/*
 * The root from the feet and the legs bent to them (feet.c): soles are the sole points of the
 * pose relative to the hips, rot, wr and pos its local and world rotations and positions
 * relative to the hips, the legs' updated. A copy run ahead (a->predicting) gets the root
 * alone.
 */
void prim__feet_place(struct prim_agent *a, double dt, double soles[4][3],
                      double rot[PRIM_JOINT_COUNT * 4], double wr[PRIM_JOINT_COUNT * 4],
                      const double pos[PRIM_JOINT_COUNT * 3]);

/* How often the data has foot f on the floor at phase phi of slot s (0 where it does not say). */
double prim__feet_slot_contact(const struct prim_agent *a, const struct slot *s, double phi, int f);

/* How much a foot the data has on the floor this often holds the body, 0 to 1. */
double prim__feet_data_hold(double contact);

/* A sole point on the floor, the lowest of them (0 if none is). */
int prim__feet_held_point(const struct prim_agent *a);

/* Where locked point p, at `sole` relative to the hips, puts the hips: axis 0 x, 1 z. */
double prim__feet_root_from(const struct prim_agent *a, int p, const double sole[3], int axis);

#endif /* PRIM_AGENT_H */
