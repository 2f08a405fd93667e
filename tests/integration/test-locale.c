/* SPDX-License-Identifier: MIT */
/*
 * test-locale.c - libprim in a host program that calls setlocale(LC_ALL, LOCALE) for a
 * comma-decimal locale (locale-test.sh makes one with localedef): BVH written with "0.5",
 * never "0,5"; BVH read back, a number of the parser's slow path (strtod's) included; the
 * model loaded and saved byte for byte as in the C locale.
 * Usage: test-locale LOCALE MODEL.json OUT_DIR
 */
#include <locale.h>

#include "harness.h"
#include "prim.h"

static char *
slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        FAIL("%s: cannot open", path);
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    rewind(f);
    char *text = malloc((size_t)size + 1);
    if (text == NULL || fread(text, 1, (size_t)size, f) != (size_t)size)
        FAIL("%s: cannot read", path);
    fclose(f);
    text[size] = '\0';
    *n = (size_t)size;
    return text;
}

static void
write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (f == NULL || fputs(text, f) == EOF || fclose(f) != 0)
        FAIL("%s: cannot write", path);
}

int
main(int argc, char **argv)
{
    if (argc != 4)
        FAIL("usage: test-locale LOCALE MODEL.json OUT_DIR");
    const char *model_path = argv[2], *out = argv[3];
    char path[4096], again[4096];

    /* The model saved in the C locale, then loaded and saved again in the comma locale. */
    struct prim_model *model = NULL;
    struct prim_error err = {0};
    ASSERT_EQ(prim_model_load(model_path, &model, &err), 0);
    snprintf(path, sizeof(path), "%s/model-c.json", out);
    ASSERT_EQ(prim_model_save(model, path, &err), 0);
    prim_model_unref(model);

    if (setlocale(LC_ALL, argv[1]) == NULL)
        FAIL("setlocale(LC_ALL, \"%s\") failed: the locale locale-test.sh made did not load",
             argv[1]);
    char half[16];
    snprintf(half, sizeof(half), "%.1f", 0.5);
    ASSERT_STR_EQ(half, "0,5"); /* the host's own printf writes commas now */

    model = NULL;
    ASSERT_EQ(prim_model_load(path, &model, &err), 0);
    snprintf(again, sizeof(again), "%s/model-comma.json", out);
    ASSERT_EQ(prim_model_save(model, again, &err), 0);
    size_t n1, n2;
    char *a = slurp(path, &n1), *b = slurp(again, &n2);
    ASSERT(n1 == n2 && memcmp(a, b, n1) == 0);
    free(a);
    free(b);

    /* A clip written as BVH: its numbers with a decimal point. */
    double offsets[PRIM_JOINT_COUNT][3] = {{0}}, ends[PRIM_JOINT_COUNT][3] = {{0}};
    prim_model_skeleton(model, offsets, ends);
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_clip_new(2, 60.0, &offsets[0][0], &ends[0][0], &clip), 0);
    double root[3] = {0.5, 0.9, -1.25}, rot[PRIM_JOINT_COUNT][4] = {{0}};
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        rot[j][3] = 1.0;
    ASSERT_EQ(prim_clip_set_pose(clip, 1, root, &rot[0][0]), 0);
    snprintf(path, sizeof(path), "%s/walk.bvh", out);
    ASSERT_EQ(prim_clip_save_bvh(clip, path, &err), 0);
    prim_clip_free(clip);
    char *text = slurp(path, &n1);
    ASSERT(strchr(text, ',') == NULL);
    ASSERT(strstr(text, "Frame Time: 0.0166666667") != NULL);
    ASSERT(strstr(text, "0.5 0.9 -1.25") != NULL);

    /* Read back, one offset with more digits than the parser's fast path takes (strtod's). */
    char *slow = strstr(text, "OFFSET 0 0 0");
    ASSERT(slow != NULL);
    snprintf(again, sizeof(again), "%s/walk-slow.bvh", out);
    size_t head = (size_t)(slow - text);
    char *edited = malloc(n1 + 64);
    ASSERT(edited != NULL);
    memcpy(edited, text, head);
    strcpy(edited + head, "OFFSET 0.000000000000000000001 0 0");
    strcat(edited, slow + strlen("OFFSET 0 0 0"));
    write_text(again, edited);
    struct prim_take *take = NULL;
    ASSERT_EQ(prim_take_load(again, NULL, &take, &err), 0);
    ASSERT_EQ(prim_take_frame_count(take), 2);
    ASSERT_NEAR(prim_take_fps(take), 60.0, 1e-6);
    prim_take_free(take);
    free(edited);
    free(text);
    prim_model_unref(model);
    printf("libprim in the %s locale: BVH and the model as in the C locale\n", argv[1]);
    return 0;
}
