/* SPDX-License-Identifier: MIT */
/*
 * test-bvh-takes.c - the BVH parser on the real takes under prim_test_mocap_dir(): every
 * ACCAD and CMU-Daz take loads with its family's joints, frame rate and units, its rest frame
 * dropped or kept as its family needs, its root where the file puts it, and a person's
 * proportions by forward kinematics in every frame. Exits 77 (skipped) without the takes;
 * the parser's synthetic cases are tests/unit/lib/test-bvh.c.
 */
#include <stdbool.h>
#include <sys/stat.h>

#include "harness.h"
#include "kinematics.h"
#include "private.h"
#include "take.h"

/* The "Frames:" count and the position channels of the first two frame lines of a BVH file. */
static void
read_header(const char *path, long *frames, double first[2][3])
{
    char *text;
    size_t len;
    ASSERT_EQ(prim__file_read(path, &text, &len, NULL), 0);
    char *p = strstr(text, "Frames:");
    ASSERT(p != NULL);
    *frames = strtol(p + 7, NULL, 10);
    p = strstr(p, "Frame Time:");
    ASSERT(p != NULL);
    for (int i = 0; i < 2; i++) {
        p = strchr(p, '\n');
        ASSERT(p != NULL);
        p++;
        char *end;
        for (int k = 0; k < 3; k++) {
            first[i][k] = strtod(p, &end);
            ASSERT(end != p);
            p = end;
        }
    }
    free(text);
}

static int
find_joint_ci(const struct prim_take *take, const char *name)
{
    for (size_t j = 0; j < take->n_joints; j++) {
        const char *a = take->joints[j].name;
        size_t i = 0;
        while (a[i] && name[i] && (a[i] | 0x20) == (name[i] | 0x20))
            i++;
        if (a[i] == '\0' && name[i] == '\0')
            return (int)j;
    }
    return -1;
}

/* Checks one real take; returns whether its rest frame was dropped as expected. */
static bool
check_real_take(const char *path, bool accad)
{
    struct prim_take *take = NULL;
    struct prim_error err = {0};
    int rc = prim__bvh_load(path, &take, &err);
    if (rc != 0)
        FAIL("%s:%ld: %s (%s)", path, err.line, err.text, prim_strerror(rc));
    long header_frames;
    double first[2][3];
    read_header(path, &header_frames, first);
    ASSERT_STR_EQ(take->units, "cm");
    ASSERT_EQ(take->n_joints, accad ? 22 : 43);
    ASSERT_NEAR(take->fps, accad ? 30.0 : 120.0, 0);
    /* ACCAD has no rest frame; CMU's frame 0 is one, to be dropped. */
    bool dropped = take->rest_frame_dropped;
    bool as_expected = dropped == !accad;
    ASSERT_EQ(take->n_frames, header_frames - dropped);
    /*
     * The root rule: the take's frame 0 root world position is the file's channels, not
     * offset + channels (which would double ACCAD's).
     */
    for (int k = 0; k < 3; k++)
        if (!(fabs(take->trans[k] - first[dropped][k]) <= 1e-9))
            FAIL("%s: root[%d] at frame 0 is %.9g, the file says %.9g", path, k, take->trans[k],
                 first[dropped][k]);

    int head = find_joint_ci(take, "head");
    ASSERT(head >= 0);
    size_t n = take->n_joints;
    double *rot = malloc(n * 4 * sizeof(double));
    double *pos = malloc(n * 3 * sizeof(double));
    double *end = malloc(n * 3 * sizeof(double));
    ASSERT(rot != NULL && pos != NULL && end != NULL);

    /*
     * Rest pose (every rotation zero): the height the unit was inferred from is a person's.
     * Not 1.4-2 m: ACCAD Male1's rest pose leans (Spine1's OFFSET points along +X), 1.3 m.
     */
    double lowest = 0.0, highest = 0.0;
    for (size_t j = 0; j < n; j++) {
        int p = take->joints[j].parent;
        for (int k = 0; k < 3; k++)
            pos[j * 3 + k] = p < 0 ? 0.0 : pos[p * 3 + k] + take->joints[j].offset[k];
        double e = pos[j * 3 + 1] + (take->joints[j].has_end ? take->joints[j].end[1] : 0.0);
        lowest = fmin(lowest, fmin(pos[j * 3 + 1], e));
        highest = fmax(highest, fmax(pos[j * 3 + 1], e));
    }
    double rest_m = (highest - lowest) * take->unit_m;
    if (!(rest_m >= 1.0 && rest_m <= 2.2))
        FAIL("%s: rest pose %.3f m tall", path, rest_m);

    /*
     * Every frame by forward kinematics: the hips stay between 0.1 and 1.4 m up (doubled by
     * offset + channels they would be near 2 m), and the head joint's greatest height above
     * the lowest point of the body is an adult's (1.42-1.73 m in these takes).
     */
    double max_head_m = 0.0;
    for (size_t f = 0; f < take->n_frames; f++) {
        prim__take_fk(take, f, rot, pos, end);
        double foot = HUGE_VAL;
        for (size_t j = 0; j < n; j++)
            foot = fmin(foot, fmin(end[j * 3 + 1], pos[j * 3 + 1]));
        ASSERT(isfinite(foot));
        max_head_m = fmax(max_head_m, (pos[head * 3 + 1] - foot) * take->unit_m);
        double hips_m = pos[1] * take->unit_m;
        if (!(hips_m >= 0.1 && hips_m <= 1.4))
            FAIL("%s: frame %zu: hips at %.3f m", path, f, hips_m);
    }
    if (!(max_head_m >= 1.3 && max_head_m <= 2.0))
        FAIL("%s: the head is at most %.3f m above the feet", path, max_head_m);
    free(rot);
    free(pos);
    free(end);
    prim_take_free(take);
    return as_expected;
}

static void
test_real_takes(const char *root)
{
    const char *folders[] = {"accad-female1", "accad-male1", "cmu-daz"};
    size_t wrong_rest = 0;
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(folders); i++) {
        char dir[4096];
        snprintf(dir, sizeof(dir), "%s/%s", root, folders[i]);
        struct stat st;
        if (stat(dir, &st) != 0) {
            fprintf(stderr, "   %s: absent\n", dir);
            continue;
        }
        char **names = prim_test_list_files(dir, ".bvh", PRIM_TEST_PATHS);
        size_t n = 0;
        for (; names[n]; n++)
            if (!check_real_take(names[n], folders[i][0] == 'a')) {
                fprintf(stderr, "   %s: rest frame 0 %s\n", names[n],
                        folders[i][0] == 'a' ? "dropped" : "kept");
                wrong_rest++;
            }
        fprintf(stderr, "   %s: %zu takes\n", folders[i], n);
        ASSERT(n > 0);
        prim_test_free_names(names);
    }
    /*
     * Checked last, after every other fact of every take: the rule is take.c's
     * prim__take_drop_rest_frame(), shared with the Acclaim parser.
     */
    if (wrong_rest > 0)
        FAIL("%zu takes: rest frame handled wrongly by prim__take_drop_rest_frame()", wrong_rest);
}

int
main(void)
{
    const char *root = prim_test_mocap_dir_or_skip();
    fprintf(stderr, "-- test_real_takes\n");
    test_real_takes(root);
    return 0;
}
