/* SPDX-License-Identifier: MIT */
/*
 * options.c - the parsing of command-line arguments that the subcommands of prim share:
 * numbers, "[--asf FILE] FILE..." of the subcommands that read takes, the file names of
 * clips, and the model used without --model. Nothing here reads or writes a file; a bad
 * argument is said on stderr as "prim: " and what was expected.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "prim.h"
#include "tool.h"

bool
prim_tool_number(const char *arg, double *out)
{
    char *end;
    if (arg == NULL || arg[0] == '\0')
        return false;
    double v = strtod(arg, &end);
    if (*end != '\0' || !isfinite(v))
        return false;
    *out = v;
    return true;
}

bool
prim_tool_has_extension(const char *path, const char *ext)
{
    size_t n = strlen(path), k = strlen(ext);
    return n > k && strcasecmp(path + n - k, ext) == 0;
}

int
prim_tool_take_args(int argc, char **argv, const char **asf, char **pos, int npos)
{
    int n = 0;
    *asf = NULL;
    for (int i = 0; i < argc; i++) {
        if (strcmp(argv[i], "--asf") == 0) {
            if (i + 1 >= argc) {
                fprintf(stderr, "prim: --asf expects a skeleton file\n");
                return -1;
            }
            *asf = argv[++i];
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "prim: unknown option %s\n", argv[i]);
            return -1;
        } else if (n < npos) {
            pos[n++] = argv[i];
        } else {
            fprintf(stderr, "prim: unexpected argument %s\n", argv[i]);
            return -1;
        }
    }
    if (n != npos) {
        fprintf(stderr, "prim: expected %d file argument%s, found %d\n", npos, npos == 1 ? "" : "s",
                n);
        return -1;
    }
    return 0;
}

int
prim_tool_check_clip_path(const char *command, const char *path)
{
    if (!prim_tool_has_extension(path, ".gltf"))
        return 0;
    fprintf(stderr,
            "prim: %s: %s: expected OUT.glb or OUT.bvh; glTF is written as one binary file "
            "(.glb)\n",
            command, path);
    return PRIM_TOOL_EXIT_INPUT;
}

const char *
prim_tool_default_model(void)
{
    const char *env = getenv("PRIM_MODEL");
    return env != NULL && env[0] != '\0' ? env : PRIM_DEFAULT_MODEL;
}
