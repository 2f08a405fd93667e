/* SPDX-License-Identifier: MIT */
/*
 * prim - the command-line tool: inspect and convert motion-capture takes (DESIGN.md,
 * "Command-line tool prim"). Human-readable progress goes to stderr, JSON to stdout.
 * Exit codes: 0 success, 1 a failure of the machine (memory, writing output), 2 bad input
 * or bad usage, with a one-line message naming the file, the line and what was expected.
 */
#include <stdio.h>
#include <string.h>

#include "prim.h"
#include "tool.h"

int
prim_tool_usage(FILE *out)
{
    fputs("usage: prim COMMAND [ARGS]\n"
          "\n"
          "commands:\n"
          "  info [--asf SKELETON.asf] FILE       JSON: source joints, frames, fps, units,\n"
          "                                       retargeting, detected actions\n"
          "  convert [--asf SKELETON.asf] IN OUT.bvh|OUT.glb\n"
          "                                       retarget a take to the 17 contract joints\n"
          "                                       and write it as BVH in metres, or as glTF\n"
          "                                       binary (skin, mesh, animation)\n"
          "  train --data DIR... --out MODEL.json [--report REPORT.json] [--plots DIR]\n"
          "        [--seed N] [--samples N]      learn a model from every take in the folders\n"
          "  eval --model MODEL.json [--asf SKELETON.asf] FILE...\n"
          "                                       JSON: Q of each take with the model and PCA\n"
          "  synth --model MODEL.json --distance D [--target-height H] [--target X,Y,Z]\n"
          "        [--jump T:DX] [--rate HZ] --out OUT.bvh|OUT.glb [--metrics M.json]\n"
          "                                       walk from the origin towards +Z and reach\n"
          "                                       for the target; BVH or glTF, metrics JSON\n"
          "  bench [--agents N] [--seconds S] [--threads T] [--model MODEL.json]\n"
          "                                       JSON: the per-frame cost of N agents, with\n"
          "                                       the fast evaluator and with libsvm\n"
          "  help                                 this text\n",
          out);
    return out == stdout ? 0 : PRIM_TOOL_EXIT_INPUT;
}

int
main(int argc, char **argv)
{
    if (argc < 2)
        return prim_tool_usage(stderr);
    const char *cmd = argv[1];
    if (strcmp(cmd, "info") == 0)
        return prim_tool_info(argc - 2, argv + 2);
    if (strcmp(cmd, "convert") == 0)
        return prim_tool_convert(argc - 2, argv + 2);
    if (strcmp(cmd, "train") == 0)
        return prim_tool_train(argc - 2, argv + 2);
    if (strcmp(cmd, "eval") == 0)
        return prim_tool_eval(argc - 2, argv + 2);
    if (strcmp(cmd, "synth") == 0)
        return prim_tool_synth(argc - 2, argv + 2);
    if (strcmp(cmd, "bench") == 0)
        return prim_tool_bench(argc - 2, argv + 2);
    if (strcmp(cmd, "help") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0)
        return prim_tool_usage(stdout);
    fprintf(stderr, "prim: unknown command \"%s\"\n", cmd);
    return prim_tool_usage(stderr);
}
