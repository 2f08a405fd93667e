/* SPDX-License-Identifier: MIT */
/*
 * action.c - the names of prim.h's actions, the ones the protocol writes.
 */
#include "prim.h"

const char *
prim_action_name(enum prim_action action)
{
    static const char *const names[] = {"stand", "start", "step", "adapt", "reach"};
    return (unsigned)action < sizeof(names) / sizeof(names[0]) ? names[action] : NULL;
}
