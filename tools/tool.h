/* SPDX-License-Identifier: MIT */
/*
 * tool.h - what the files of the prim command-line tool share.
 */
#ifndef PRIM_TOOL_H
#define PRIM_TOOL_H

#include <stdio.h>

#include "prim.h"

#define PRIM_TOOL_EXIT_INPUT 2 /* bad input or bad usage */

/* ---- options.c: the arguments ---- */

/* Parses a whole argument as a finite number; false (out untouched) if it is not one. */
bool prim_tool_number(const char *arg, double *out);

/* Whether path ends in ext (".glb"), in any letter case, after at least one character. */
bool prim_tool_has_extension(const char *path, const char *ext);

/* Parses "[--asf FILE] ARG..." into asf (NULL without --asf) and exactly npos positional
 * arguments (borrowed from argv); -1, after printing what was wrong, on bad usage. */
int prim_tool_take_args(int argc, char **argv, const char **asf, char **pos, int npos);

/* 0 if a clip can be written to path; else prints why (a .gltf would need its buffer in a
 * second file: .glb is the one-file form) and returns PRIM_TOOL_EXIT_INPUT. */
int prim_tool_check_clip_path(const char *command, const char *path);

/* The model a subcommand uses without --model: $PRIM_MODEL, else the source tree's
 * models/default.json (borrowed, static). */
const char *prim_tool_default_model(void);

/* ---- output.c: what the subcommands write alike ---- */

/* Prints a library error as "prim: FILE:LINE: sentence"; returns the exit code for it. */
int prim_tool_report(int status, const struct prim_error *err);

/* Writes a clip in the format its file name asks for: glTF binary for .glb (any letter case),
 * BVH otherwise. Returns what prim_clip_save_glb / prim_clip_save_bvh return. */
int prim_tool_save_clip(const struct prim_clip *clip, const char *path, struct prim_error *err);

/* ---- prim.c ---- */

/* Prints how prim is used, made from the table of subcommands, to out; returns the exit code
 * for it: 0 on stdout (asked for), PRIM_TOOL_EXIT_INPUT otherwise (bad usage). */
int prim_tool_usage(FILE *out);

/* ---- the subcommands, one file each ---- */

/* prim info ARGS (info.c). */
int prim_tool_info(int argc, char **argv);

/* prim convert ARGS (convert.c). */
int prim_tool_convert(int argc, char **argv);

/* prim eval ARGS (eval.c). */
int prim_tool_eval(int argc, char **argv);

/* prim train ARGS (train.c). */
int prim_tool_train(int argc, char **argv);

/* prim synth ARGS (synth.c). */
int prim_tool_synth(int argc, char **argv);

/* prim bench ARGS (bench.c). */
int prim_tool_bench(int argc, char **argv);

#endif /* PRIM_TOOL_H */
