/* SPDX-License-Identifier: MIT */
/*
 * action.h - the paper's action types as the library learns them (section 2.1 and 2.3, plus
 * the start and stop of a walk), and their names in the model file and the report. prim.h's
 * enum prim_action is what an agent does, for callers; this one indexes what was learned.
 */
#ifndef PRIM_ACTION_H
#define PRIM_ACTION_H

enum prim__action_type {
    PRIM__ACTION_STEP = 1,  /* action 1: a normal gait cycle */
    PRIM__ACTION_ADAPT = 2, /* action 2: the gait cycle in which a reach begins */
    PRIM__ACTION_REACH = 3, /* action 3: the reach while standing */
    PRIM__ACTION_START = 4, /* the first gait cycle, from standing */
    PRIM__ACTION_STOP = 5,  /* the last gait cycle, into standing, without a reach */
};

#define PRIM__ACTION_TYPES 6 /* index by type; 0 unused */

/* "step", "adapt", "reach", "start", "stop"; "unknown" for any other value. */
const char *prim__action_name(enum prim__action_type type);

#endif /* PRIM_ACTION_H */
