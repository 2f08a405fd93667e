/* SPDX-License-Identifier: MIT */
/*
 * output.c - what the subcommands of prim write the same way: a library error as one line
 * on stderr with the exit code it deserves, and a clip in the format its file name asks for.
 */
#include <stdio.h>

#include "prim.h"
#include "tool.h"

int
prim_tool_report(int status, const struct prim_error *err)
{
    if (err->path[0] && err->line > 0)
        fprintf(stderr, "prim: %s:%ld: %s\n", err->path, err->line, err->text);
    else if (err->path[0])
        fprintf(stderr, "prim: %s: %s\n", err->path,
                err->text[0] ? err->text : prim_strerror(status));
    else
        fprintf(stderr, "prim: %s\n", err->text[0] ? err->text : prim_strerror(status));
    return status == PRIM_ENOMEM ? 1 : PRIM_TOOL_EXIT_INPUT;
}

int
prim_tool_save_clip(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    if (path != NULL && prim_tool_has_extension(path, ".glb"))
        return prim_clip_save_glb(clip, path, err);
    return prim_clip_save_bvh(clip, path, err);
}
