/* SPDX-License-Identifier: MIT */
/*
 * test-options.c - the argument parsing prim's subcommands share (tools/options.c): a number
 * is a whole finite argument and nothing else; "[--asf FILE] FILE..." takes exactly the files
 * asked for, --asf anywhere, and says what was given and what was expected otherwise; a clip
 * may not be a .gltf (in any letter case); $PRIM_MODEL, when set, replaces the default model.
 */
#include <stdint.h>

#include "harness.h"
#include "tool.h"

#define ARG(s) ((char *)(uintptr_t)(s))

static void
test_number(void)
{
    double v = -7.0;
    ASSERT(prim_tool_number("1.5", &v));
    ASSERT_NEAR(v, 1.5, 0.0);
    ASSERT(prim_tool_number("-2e-3", &v));
    ASSERT_NEAR(v, -2e-3, 0.0);
    ASSERT(prim_tool_number("3", &v));
    ASSERT_NEAR(v, 3.0, 0.0);

    /* Not numbers: out keeps its value. */
    const char *bad[] = {NULL, "", "x", "1x", "1.5 ", "1,5", "inf", "-inf", "nan", "1e400"};
    for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        v = -7.0;
        if (prim_tool_number(bad[i], &v))
            FAIL("\"%s\" taken as a number", bad[i] ? bad[i] : "(null)");
        ASSERT_NEAR(v, -7.0, 0.0);
    }
}

static void
test_has_extension(void)
{
    ASSERT(prim_tool_has_extension("walk.glb", ".glb"));
    ASSERT(prim_tool_has_extension("WALK.GLB", ".glb"));
    ASSERT(prim_tool_has_extension("a/b.c/walk.Bvh", ".bvh"));
    ASSERT(!prim_tool_has_extension("walk.glb.bvh", ".glb"));
    ASSERT(!prim_tool_has_extension("walkglb", ".glb"));
    ASSERT(!prim_tool_has_extension(".glb", ".glb")); /* a name, not an extension */
    ASSERT(!prim_tool_has_extension("", ".glb"));
}

/* prim_tool_take_args on argv, with what it printed on stderr in *said. */
static int
take_args(int argc, char **argv, const char **asf, char **pos, int npos, const char **said)
{
    prim_test_capture_begin(stderr);
    int rc = prim_tool_take_args(argc, argv, asf, pos, npos);
    *said = prim_test_capture_end(stderr);
    return rc;
}

static void
test_take_args(void)
{
    const char *asf = "unset", *said;
    char *pos[2] = {NULL, NULL};

    char *one[] = {ARG("walk.bvh")};
    ASSERT_EQ(take_args(1, one, &asf, pos, 1, &said), 0);
    ASSERT(asf == NULL);
    ASSERT_STR_EQ(pos[0], "walk.bvh");
    ASSERT_STR_EQ(said, "");

    /* --asf before, between or after the files. */
    char *before[] = {ARG("--asf"), ARG("bd.asf"), ARG("in.amc"), ARG("out.bvh")};
    char *between[] = {ARG("in.amc"), ARG("--asf"), ARG("bd.asf"), ARG("out.bvh")};
    char *after[] = {ARG("in.amc"), ARG("out.bvh"), ARG("--asf"), ARG("bd.asf")};
    char **each[] = {before, between, after};
    for (int k = 0; k < 3; k++) {
        pos[0] = pos[1] = NULL;
        ASSERT_EQ(take_args(4, each[k], &asf, pos, 2, &said), 0);
        ASSERT_STR_EQ(asf, "bd.asf");
        ASSERT_STR_EQ(pos[0], "in.amc");
        ASSERT_STR_EQ(pos[1], "out.bvh");
    }

    /* "-" alone is a file (standard input's name), not an option. */
    char *dash[] = {ARG("-")};
    ASSERT_EQ(take_args(1, dash, &asf, pos, 1, &said), 0);
    ASSERT_STR_EQ(pos[0], "-");

    /* Bad usage says what it was given and what it expected. */
    ASSERT_EQ(take_args(0, NULL, &asf, pos, 1, &said), -1);
    ASSERT_STR_EQ(said, "prim: expected 1 file argument, found 0\n");
    ASSERT_EQ(take_args(1, one, &asf, pos, 2, &said), -1);
    ASSERT_STR_EQ(said, "prim: expected 2 file arguments, found 1\n");
    char *three[] = {ARG("a.bvh"), ARG("b.bvh"), ARG("c.bvh")};
    ASSERT_EQ(take_args(3, three, &asf, pos, 2, &said), -1);
    ASSERT_STR_EQ(said, "prim: unexpected argument c.bvh\n");
    char *unknown[] = {ARG("a.bvh"), ARG("--fps"), ARG("30")};
    ASSERT_EQ(take_args(3, unknown, &asf, pos, 1, &said), -1);
    ASSERT_STR_EQ(said, "prim: unknown option --fps\n");
    char *bare[] = {ARG("a.bvh"), ARG("--asf")};
    ASSERT_EQ(take_args(2, bare, &asf, pos, 1, &said), -1);
    ASSERT_STR_EQ(said, "prim: --asf expects a skeleton file\n");
}

static void
test_clip_path(void)
{
    const char *ok[] = {"walk.bvh", "walk.glb", "walk.GLB", "walk", "gltf"};
    for (size_t i = 0; i < sizeof(ok) / sizeof(ok[0]); i++)
        ASSERT_EQ(prim_tool_check_clip_path("synth", ok[i]), 0);
    prim_test_capture_begin(stderr);
    int rc = prim_tool_check_clip_path("convert", "out/Walk.glTF");
    const char *said = prim_test_capture_end(stderr);
    ASSERT_EQ(rc, PRIM_TOOL_EXIT_INPUT);
    ASSERT_STR_EQ(said, "prim: convert: out/Walk.glTF: expected OUT.glb or OUT.bvh; glTF is "
                        "written as one binary file (.glb)\n");
}

static void
test_default_model(void)
{
    ASSERT(setenv("PRIM_MODEL", "/srv/prim/model.json", 1) == 0);
    ASSERT_STR_EQ(prim_tool_default_model(), "/srv/prim/model.json");
    const char *unset[] = {"", NULL};
    for (int k = 0; k < 2; k++) {
        ASSERT(unset[k] != NULL ? setenv("PRIM_MODEL", unset[k], 1) == 0
                                : unsetenv("PRIM_MODEL") == 0);
        const char *path = prim_tool_default_model();
        ASSERT(path != NULL && prim_test_has_suffix(path, "/models/default.json"));
    }
}

int
main(void)
{
    RUN(test_number);
    RUN(test_has_extension);
    RUN(test_take_args);
    RUN(test_clip_path);
    RUN(test_default_model);
    return 0;
}
