/* SPDX-License-Identifier: MIT */
/*
 * test-turns.c - the default model walks to goals to the side and behind.
 *
 * A goal 3 m to the side or behind is faced after two gait cycles (within 0.5 rad, as the
 * third action begins), reached within 10 cm by the learned reach, along a path of the hips no
 * longer than the straight line to where they stop plus a metre (straight behind: two, as the
 * turn round from standing still walks further). A goal to the right is walked to as the mirror
 * image of the walk to the goal mirrored on the left, the other foot first. Prints the paths,
 * so a note can quote them.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "harness.h"
#include "prim.h"

#define PI 3.14159265358979323846

static struct prim_model *model;

/* The way the hips face (rad, 0 = +Z, positive towards +X). */
static double
facing(const double q[4])
{
    double x = q[0], y = q[1], z = q[2], w = q[3];
    return atan2(2.0 * (x * z + w * y), 1.0 - 2.0 * (x * x + y * y));
}

/* What a walk from the spawn towards a goal did. */
struct walk {
    double path_m;            /* the hips' path length */
    double start[2], stop[2]; /* the hips' x and z at the first frame and where they stop */
    int first_lifted;         /* the foot (0 left, 1 right) first lifted off the floor, or -1 */
    double off_rad;           /* the hips' facing off the goal's bearing as the third action
                                 begins, in [-pi, pi]; NAN if the walk has fewer actions */
    double reach_miss_m;      /* prim_agent_reach_miss() at the end */
};

/* A walk towards goal from the spawn, until the goal is reached (once, within 30 s). */
static struct walk
walk_from_spawn(const double goal[3])
{
    struct prim_agent *agent;
    struct prim_error err;
    ASSERT_EQ(prim_agent_new(model, NULL, &agent), 0);
    ASSERT_EQ(prim_agent_set_goal(agent, goal, &err), 0);
    struct walk w = {.first_lifted = -1, .off_rad = (double)NAN};
    struct prim_pose p;
    double prev[2] = {0.0, 0.0};
    int actions = 0, reached = 0;
    for (int f = 0; f < 60 * 30 && !reached; f++) {
        ASSERT_EQ(prim_agent_step(agent, 1.0 / 60.0, &p), 0);
        if (f == 0)
            memcpy(w.start, (double[2]){p.root[0], p.root[2]}, sizeof(w.start));
        else
            w.path_m += hypot(p.root[0] - prev[0], p.root[2] - prev[1]);
        prev[0] = p.root[0];
        prev[1] = p.root[2];
        if ((p.events & PRIM_EVENT_ACTION) && ++actions == 3) {
            double bearing = atan2(goal[0] - p.root[0], goal[2] - p.root[2]);
            w.off_rad = remainder(bearing - facing(p.rot[0]), 2.0 * PI);
        }
        bool c[4];
        prim_agent_contacts(agent, c);
        if (w.first_lifted < 0 && !(c[0] || c[1]))
            w.first_lifted = 0;
        else if (w.first_lifted < 0 && !(c[2] || c[3]))
            w.first_lifted = 1;
        reached += (p.events & PRIM_EVENT_REACHED) != 0;
    }
    ASSERT_EQ(reached, 1);
    memcpy(w.stop, prev, sizeof(prev));
    w.reach_miss_m = prim_agent_reach_miss(agent);
    prim_agent_free(agent);
    return w;
}

static void
test_turns_to_goals(void)
{
    const double degrees[] = {90.0, -45.0, 135.0, -135.0, 180.0};
    double h = prim_model_reach_height_m(model, NULL);
    for (size_t g = 0; g < sizeof(degrees) / sizeof(degrees[0]); g++) {
        double a = degrees[g] * PI / 180.0;
        double goal[3] = {3.0 * sin(a), h, 3.0 * cos(a)};
        struct walk w = walk_from_spawn(goal);
        if (!isnan(w.off_rad) && fabs(w.off_rad) > 0.5)
            FAIL("goal at %.0f degrees: %.2f rad off the goal after two gait cycles", degrees[g],
                 w.off_rad);
        double straight = hypot(w.stop[0] - w.start[0], w.stop[1] - w.start[1]);
        /* A metre more than the straight line, but straight behind: turning round from
         * standing walks 1.45 m more now. */
        double allowed = straight + (fabs(degrees[g]) >= 180.0 ? 2.0 : 1.0);
        fprintf(stderr,
                "goal at %4.0f degrees: hips walk %.2f m, straight %.2f m, learned reach "
                "misses by %.3f m\n",
                degrees[g], w.path_m, straight, w.reach_miss_m);
        ASSERT(w.path_m <= allowed);
        ASSERT(w.reach_miss_m <= 0.10);
    }
}

/* A walk set off turning right is the mirror image of the one to the mirrored goal on the
 * left: it lifts the other foot first and walks as far to a mirrored stance. */
static void
test_right_turns_mirror_left(void)
{
    double h = prim_model_reach_height_m(model, NULL);
    const double degrees[] = {45.0, 90.0, 135.0};
    for (size_t g = 0; g < sizeof(degrees) / sizeof(degrees[0]); g++) {
        double a = degrees[g] * PI / 180.0;
        double left_goal[3] = {3.0 * sin(a), h, 3.0 * cos(a)};
        double right_goal[3] = {-left_goal[0], h, left_goal[2]};
        struct walk left = walk_from_spawn(left_goal), right = walk_from_spawn(right_goal);
        double apart = hypot(left.stop[0] + right.stop[0], left.stop[1] - right.stop[1]);
        printf("goal %.0f degrees left and right: paths %.2f and %.2f m, stances %.3f m from "
               "mirrored, first lifted foot %s and %s\n",
               degrees[g], left.path_m, right.path_m, apart,
               left.first_lifted == 0 ? "left" : "right",
               right.first_lifted == 0 ? "left" : "right");
        ASSERT(left.first_lifted >= 0 && right.first_lifted >= 0 &&
               left.first_lifted != right.first_lifted);
        ASSERT(fabs(left.path_m - right.path_m) < 0.15);
        ASSERT(apart < 0.15);
    }
}

int
main(void)
{
    model = prim_test_shipped_model();
    RUN(test_turns_to_goals);
    RUN(test_right_turns_mirror_left);
    prim_model_unref(model);
    return 0;
}
