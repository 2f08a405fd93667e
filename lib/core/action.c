/* SPDX-License-Identifier: MIT */
/*
 * action.c - the names of the actions: prim.h's, the ones the protocol writes, and the
 * learned types' (action.h), the ones the model file writes.
 */
#include "action.h"
#include "prim.h"

const char *
prim_action_name(enum prim_action action)
{
    static const char *const names[] = {"stand", "start", "step", "adapt", "reach"};
    return (unsigned)action < sizeof(names) / sizeof(names[0]) ? names[action] : NULL;
}

const char *
prim__action_name(enum prim__action_type type)
{
    switch (type) {
    case PRIM__ACTION_STEP:
        return "step";
    case PRIM__ACTION_ADAPT:
        return "adapt";
    case PRIM__ACTION_REACH:
        return "reach";
    case PRIM__ACTION_START:
        return "start";
    case PRIM__ACTION_STOP:
        return "stop";
    }
    return "unknown";
}
