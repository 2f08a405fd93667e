/* SPDX-License-Identifier: MIT */
/*
 * tool.h - what the files of the prim command-line tool share.
 */
#ifndef PRIM_TOOL_H
#define PRIM_TOOL_H

#include "prim.h"

#define PRIM_TOOL_EXIT_INPUT 2 /* bad input or bad usage */

/* Prints a library error as "prim: FILE:LINE: sentence"; returns the exit code for it. */
int prim_tool_report(int status, const struct prim_error *err);

/* prim train ARGS (train.c). */
int prim_tool_train(int argc, char **argv);

#endif /* PRIM_TOOL_H */
