/* SPDX-License-Identifier: MIT */
/*
 * outside-program.c - a second program of libprim's, built by install-libprim.sh against
 * what `meson install` installed (prim.h, libprim.so, prim.pc) and nothing of the source
 * tree: it reports the version it runs with, walks an agent of the model given to a goal
 * and cuts a take into actions, giving the array back with prim_free().
 * Usage: outside-program MODEL.json TAKE.bvh; prints "version V", "walked N frames",
 * "actions N"; exits 1 with a message on any failure.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <prim.h>

static int
fail(const char *what, int rc, const struct prim_error *err)
{
    fprintf(stderr, "outside-program: %s: %s%s%s\n", what, prim_strerror(rc),
            err && err->text[0] ? ": " : "", err ? err->text : "");
    return 1;
}

int
main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: outside-program MODEL.json TAKE.bvh\n");
        return 2;
    }
    if (strcmp(prim_version(), PRIM_VERSION) != 0) {
        fprintf(stderr, "outside-program: built against %s, runs with %s\n", PRIM_VERSION,
                prim_version());
        return 1;
    }
    printf("version %s\n", prim_version());

    struct prim_error err = {0};
    struct prim_model *model = NULL;
    int rc = prim_model_load(argv[1], &model, &err);
    if (rc != 0)
        return fail(argv[1], rc, &err);
    struct prim_agent *agent = NULL;
    if ((rc = prim_agent_new(model, NULL, &agent)) != 0)
        return fail("prim_agent_new", rc, NULL);
    if ((rc = prim_agent_set_goal(agent, (const double[3]){0.0, 0.8, 2.0}, NULL)) != 0)
        return fail("prim_agent_set_goal", rc, NULL);
    struct prim_pose pose;
    int frames = 0;
    for (; frames < 120; frames++) {
        if ((rc = prim_agent_step(agent, 1.0 / 60.0, &pose)) != 0)
            return fail("prim_agent_step", rc, NULL);
        for (int k = 0; k < 3; k++)
            if (!isfinite(pose.root[k]))
                return fail("prim_agent_step: a root that is not finite", PRIM_ENUMERIC, NULL);
    }
    printf("walked %d frames to (%.2f, %.2f)\n", frames, pose.root[0], pose.root[2]);
    prim_agent_free(agent);
    prim_model_unref(model);

    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    if ((rc = prim_take_load(argv[2], NULL, &take, &err)) != 0)
        return fail(argv[2], rc, &err);
    if ((rc = prim_clip_from_take(take, &clip, &err)) != 0)
        return fail("prim_clip_from_take", rc, &err);
    struct prim_action_info *actions = NULL;
    size_t n = 0;
    char note[256] = "";
    if ((rc = prim_clip_actions(clip, &actions, &n, note)) != 0)
        return fail("prim_clip_actions", rc, NULL);
    printf("actions %zu\n", n);
    prim_free(actions);
    prim_clip_free(clip);
    prim_take_free(take);
    return 0;
}
