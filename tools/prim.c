/* SPDX-License-Identifier: MIT */
/*
 * prim - the command-line tool: inspect and convert motion-capture takes, train, evaluate and
 * run models (DESIGN.md, "Command-line tool prim"). Human-readable progress goes to stderr,
 * JSON to stdout. Exit codes: 0 success, 1 a failure of the machine (memory, writing output),
 * 2 bad input or bad usage, with a one-line message naming the file, the line and what was
 * expected.
 *
 * This file is main() and the table of the subcommands, one row each, from which both the
 * dispatch and the usage text are made (git's table of builtins); each subcommand is a file
 * of its own, named after it.
 */
#include <stdio.h>
#include <string.h>

#include "prim.h"
#include "tool.h"

#define USAGE_WIDTH 80         /* a subcommand's arguments wrap before this column */
#define USAGE_SUMMARY_AT 39    /* the column its summary starts in */
#define USAGE_SUMMARY_WIDTH 44 /* the longest line of a summary */

/* `prim NAME ARGS...` exits with run(argc, argv) of the ARGS. */
struct command {
    const char *name;
    const char *args;    /* what it takes, as usage shows it ("" for nothing) */
    const char *summary; /* what it does, one line: usage wraps it */
    int (*run)(int argc, char **argv);
};

static int help(int argc, char **argv);

static const struct command commands[] = {
    {"info", "[--asf SKELETON.asf] FILE",
     "JSON: source joints, frames, fps, units, retargeting, detected actions", prim_tool_info},
    {"convert", "[--asf SKELETON.asf] IN OUT.bvh|OUT.glb",
     "retarget a take to the 17 contract joints and write it as BVH in metres, or as glTF "
     "binary (skin, mesh, animation)",
     prim_tool_convert},
    {"train",
     "--data DIR... --out MODEL.json [--report REPORT.json] [--plots DIR] [--seed N] "
     "[--samples N]",
     "learn a model from every take in the folders", prim_tool_train},
    {"eval", "--model MODEL.json [--asf SKELETON.asf] FILE...",
     "JSON: Q of each take with the model and PCA", prim_tool_eval},
    {"synth",
     "--model MODEL.json --distance D [--target-height H] [--target X,Y,Z] [--jump T:DX] "
     "[--rate HZ] --out OUT.bvh|OUT.glb [--metrics M.json]",
     "walk from the origin towards +Z and reach for the target; BVH or glTF, metrics JSON",
     prim_tool_synth},
    {"bench", "[--agents N] [--seconds S] [--threads T] [--model MODEL.json]",
     "JSON: the per-frame cost of N agents, with the fast evaluator and with libsvm",
     prim_tool_bench},
    {"help", "", "this text", help},
};

#define COMMAND_COUNT (sizeof(commands) / sizeof(commands[0]))

/* The length of the word at s: up to a space outside brackets, so "[--seed N]" stays whole. */
static size_t
word_length(const char *s)
{
    size_t n = 0;
    int depth = 0;
    for (; s[n] != '\0' && (s[n] != ' ' || depth > 0); n++)
        depth += (s[n] == '[') - (s[n] == ']');
    return n;
}

/*
 * Prints the words of text, each after a space, from column at; a word that would end past
 * column end starts a new line at column indent instead. Returns the column after the last.
 */
static size_t
print_words(FILE *out, const char *text, size_t at, size_t indent, size_t end)
{
    while (*text != '\0') {
        size_t n = word_length(text);
        if (at + 1 + n > end) {
            fprintf(out, "\n%*s", (int)indent, "");
            at = indent;
        } else {
            fputc(' ', out);
            at++;
        }
        fprintf(out, "%.*s", (int)n, text);
        at += n;
        text += n;
        text += strspn(text, " ");
    }
    return at;
}

/* "  NAME ARGS" then the summary in its column, on the same line if there is room. */
static void
print_command(FILE *out, const struct command *c)
{
    size_t at = (size_t)fprintf(out, "  %s", c->name);
    at = print_words(out, c->args, at, at + 1, USAGE_WIDTH);
    if (at + 2 > USAGE_SUMMARY_AT) {
        fputc('\n', out);
        at = 0;
    }
    fprintf(out, "%*s", (int)(USAGE_SUMMARY_AT - 1 - at), "");
    print_words(out, c->summary, USAGE_SUMMARY_AT - 1, USAGE_SUMMARY_AT,
                USAGE_SUMMARY_AT + USAGE_SUMMARY_WIDTH);
    fputc('\n', out);
}

int
prim_tool_usage(FILE *out)
{
    fputs("usage: prim COMMAND [ARGS]\n"
          "\n"
          "commands:\n",
          out);
    for (size_t i = 0; i < COMMAND_COUNT; i++)
        print_command(out, &commands[i]);
    return out == stdout ? 0 : PRIM_TOOL_EXIT_INPUT;
}

/* prim help: the usage, asked for (any arguments are ignored). */
static int
help(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    return prim_tool_usage(stdout);
}

int
main(int argc, char **argv)
{
    if (argc < 2)
        return prim_tool_usage(stderr);
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0)
        return prim_tool_usage(stdout);
    for (size_t i = 0; i < COMMAND_COUNT; i++)
        if (strcmp(name, commands[i].name) == 0)
            return commands[i].run(argc - 2, argv + 2);
    fprintf(stderr, "prim: unknown command \"%s\"\n", name);
    return prim_tool_usage(stderr);
}
