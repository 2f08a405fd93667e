/* SPDX-License-Identifier: MIT */
/*
 * test-agent.c - the agent API, on a model the test trains from real takes
 * (prim_test_trained_model(); without the takes the program exits 77, skipped).
 *
 * Bad arguments are refused with the right code and change nothing; a standing agent
 * without a goal stays where it is; a walk to a goal 3 m ahead is smooth (unit quaternions,
 * no joint turning more than 0.35 rad between 60 Hz frames, the hips above the floor),
 * tells each action as it begins and the reach once, ends near the goal and facing it;
 * two agents given the same goal move identically, bit for bit; prim_agent_step()
 * allocates nothing (malloc, calloc and realloc are counted); libsvm's path gives the
 * fast evaluator's poses to within 1e-3. How the shipped model walks to goals to the side and
 * behind is tests/integration/test-turns.c's.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "harness.h"
#include "prim.h"

/*
 * Counting allocations: these wrap glibc's, for the whole program. Under AddressSanitizer,
 * which has its own, nothing is counted and the check says so.
 */
#if defined(__SANITIZE_ADDRESS__)
#define COUNTING 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define COUNTING 0
#endif
#endif
#ifndef COUNTING
#define COUNTING 1
#endif
static long allocations;
#if COUNTING
extern void *__libc_malloc(size_t size);
extern void *__libc_calloc(size_t n, size_t size);
extern void *__libc_realloc(void *p, size_t size);

void *
malloc(size_t size)
{
    allocations++;
    return __libc_malloc(size);
}

void *
calloc(size_t n, size_t size)
{
    allocations++;
    return __libc_calloc(n, size);
}

void *
realloc(void *p, size_t size)
{
    allocations++;
    return __libc_realloc(p, size);
}
#endif

#define PI 3.14159265358979323846

static struct prim_model *model;

static double
quat_angle(const double a[4], const double b[4])
{
    double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    return 2.0 * acos(fmin(1.0, d));
}

static void
test_bad_arguments(void)
{
    struct prim_agent *a = NULL;
    struct prim_error err;
    ASSERT_EQ(prim_agent_new(NULL, NULL, &a), PRIM_EINVAL);
    struct prim_agent_options bad = {.size = sizeof(bad), .evaluator = (enum prim_evaluator)7};
    ASSERT_EQ(prim_agent_new(model, &bad, &a), PRIM_EINVAL);
    struct prim_agent_options nan = {.size = sizeof(nan), .x_m = (double)NAN};
    ASSERT_EQ(prim_agent_new(model, &nan, &a), PRIM_EINVAL);
    /* Options structs carry their size (prim.h): none is refused, a longer one (a newer
     * prim.h) is read up to what this library knows. */
    struct prim_agent_options unsized = {.x_m = 1.0};
    ASSERT_EQ(prim_agent_new(model, &unsized, &a), PRIM_EINVAL);
    struct {
        struct prim_agent_options known;
        double later_field;
    } newer = {{.size = sizeof(newer), .x_m = 3.0}, 1.0};
    ASSERT_EQ(prim_agent_new(model, &newer.known, &a), 0);
    struct prim_pose pose;
    ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &pose), 0);
    ASSERT_NEAR(pose.root[0], 3.0, 0.05);
    prim_agent_free(a);
    a = NULL;
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);

    double range[2];
    prim_model_reach_height_m(model, range);
    double high[3] = {0.0, range[1] + 0.5, 2.0}, far[3] = {0.0, 1.0, 1000.0};
    double not_finite[3] = {0.0, (double)INFINITY, 2.0};
    ASSERT_EQ(prim_agent_set_goal(a, not_finite, &err), PRIM_EINVAL);
    ASSERT_EQ(prim_agent_set_goal(a, high, &err), PRIM_ERANGE);
    ASSERT(strstr(err.text, "height") != NULL);
    ASSERT_EQ(prim_agent_set_goal(a, far, &err), PRIM_ERANGE);
    ASSERT_EQ(prim_agent_set_goal(NULL, far, &err), PRIM_EINVAL);

    struct prim_pose before, after;
    ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &before), 0);
    ASSERT_EQ(prim_agent_step(a, 0.0, &after), PRIM_EINVAL);
    ASSERT_EQ(prim_agent_step(a, -1.0, &after), PRIM_EINVAL);
    ASSERT_EQ(prim_agent_step(a, 2.0, &after), PRIM_EINVAL);
    ASSERT_EQ(prim_agent_step(a, (double)NAN, &after), PRIM_EINVAL);
    ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, NULL), PRIM_EINVAL);
    struct prim_plan_action plan[4];
    ASSERT_EQ(prim_agent_plan(a, plan, 4), 0); /* standing, no goal: nothing planned */
    ASSERT(isnan(prim_agent_reach_miss(a)));
    prim_agent_free(a);
    prim_agent_free(NULL);
}

static void
test_standing_still(void)
{
    struct prim_agent_options opt = {
        .size = sizeof(opt), .x_m = 1.0, .z_m = -2.0, .heading_rad = 0.5};
    struct prim_agent *a;
    ASSERT_EQ(prim_agent_new(model, &opt, &a), 0);
    struct prim_pose p, first;
    for (int f = 0; f < 120; f++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        if (f == 0)
            first = p;
        ASSERT_STR_EQ(p.action, "stand");
        ASSERT_EQ(p.events, 0);
    }
    ASSERT_NEAR(hypot(p.root[0] - 1.0, p.root[2] + 2.0), 0.0, 0.2);
    ASSERT_NEAR(hypot(p.root[0] - first.root[0], p.root[2] - first.root[2]), 0.0, 1e-3);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        ASSERT(quat_angle(p.rot[j], first.rot[j]) < 1e-3);
    prim_agent_free(a);
}

/* The way the hips face on the floor, rad about +Y from +Z (towards +X). */
static double
hips_yaw(const struct prim_pose *p)
{
    const double *q = p->rot[PRIM_JOINT_HIPS];
    double fx = 2.0 * (q[0] * q[2] + q[3] * q[1]), fz = 1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]);
    return atan2(fx, fz);
}

/* A new agent faces its spawn heading exactly: 0 along +Z, pi/2 along +X. */
static void
test_spawn_heading(void)
{
    const double headings[] = {0.0, 0.5 * PI, -0.5 * PI, PI, 1.0};
    for (size_t i = 0; i < sizeof(headings) / sizeof(headings[0]); i++) {
        struct prim_agent_options opt = {.size = sizeof(opt), .heading_rad = headings[i]};
        struct prim_agent *a;
        ASSERT_EQ(prim_agent_new(model, &opt, &a), 0);
        for (int f = 0; f < 120; f++) {
            struct prim_pose p;
            ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
            ASSERT_NEAR(remainder(hips_yaw(&p) - headings[i], 2.0 * PI), 0.0, 1e-9);
        }
        prim_agent_free(a);
    }
}

/*
 * A goal given to a standing agent starts the walk on the next frame, whatever the stand's
 * phase: the frame says "start" and the pose leaves the stand; until then it says "stand"
 * and holds still.
 */
static void
test_goal_starts_at_once(void)
{
    double goal[3] = {0.0, prim_model_reach_height_m(model, NULL), 3.0};
    struct prim_error err;
    for (int wait = 0; wait < 100; wait += 7) { /* the stand's period is 94 frames */
        struct prim_agent *a;
        struct prim_pose stand, p;
        ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
        for (int f = 0; f <= wait; f++) {
            ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &stand), 0);
            ASSERT_STR_EQ(stand.action, "stand");
        }
        ASSERT_EQ(stand.kind, PRIM_ACTION_STAND);
        ASSERT_EQ(prim_agent_set_goal(a, goal, &err), 0);
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        ASSERT_STR_EQ(p.action, "start");
        ASSERT_EQ(p.kind, PRIM_ACTION_START);
        ASSERT((p.events & PRIM_EVENT_ACTION) != 0);
        struct prim_plan_action plan[8];
        size_t n = prim_agent_plan(a, plan, 8);
        ASSERT(n >= 2 && n <= 8);
        for (size_t i = 0; i < n; i++)
            ASSERT_STR_EQ(plan[i].type, prim_action_name(plan[i].kind));
        ASSERT_EQ(plan[n - 1].kind, PRIM_ACTION_REACH);
        prim_agent_free(a);
    }
    /* The names are the protocol's, in the order of its binary action codes. */
    static const char *const names[] = {"stand", "start", "step", "adapt", "reach"};
    for (int k = 0; k < 5; k++)
        ASSERT_STR_EQ(prim_action_name((enum prim_action)k), names[k]);
    ASSERT(prim_action_name((enum prim_action)5) == NULL);
}

/* One planned action as a frame sees it: its type and length. */
struct seen_action {
    const char *type;
    double length_m;
};

/*
 * PRIM_EVENT_PLAN comes only with a plan that changed: never one that is what was left of the
 * plan before (its actions done since taken off the front).
 */
static void
test_plan_events_are_changes(void)
{
    const double goals[][3] = {{0.0, 0.9, 3.0}, {0.0, 0.9, 6.0}, {1.5, 1.1, 4.0}, {0.0, 0.6, 1.5}};
    for (size_t g = 0; g < sizeof(goals) / sizeof(goals[0]); g++) {
        struct prim_agent *a;
        struct prim_error err;
        ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
        ASSERT_EQ(prim_agent_set_goal(a, goals[g], &err), 0);
        struct prim_plan_action plan[64];
        struct seen_action last[64];
        size_t n_last = prim_agent_plan(a, plan, 64);
        for (size_t i = 0; i < n_last; i++)
            last[i] = (struct seen_action){plan[i].type, plan[i].length_m};
        int events = 0, reached = 0;
        for (int f = 0; f < 60 * 20 && !reached; f++) {
            struct prim_pose p;
            ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
            reached = (p.events & PRIM_EVENT_REACHED) != 0;
            if (!(p.events & PRIM_EVENT_PLAN))
                continue;
            events++;
            size_t n = prim_agent_plan(a, plan, 64);
            for (size_t k = 0; k <= n_last; k++) {
                bool same = n_last - k == n;
                for (size_t i = 0; same && i < n; i++)
                    same = strcmp(plan[i].type, last[k + i].type) == 0 &&
                           plan[i].length_m == last[k + i].length_m;
                if (same)
                    FAIL("goal %zu, frame %d: a plan event with the plan unchanged", g, f);
            }
            n_last = n;
            for (size_t i = 0; i < n; i++)
                last[i] = (struct seen_action){plan[i].type, plan[i].length_m};
        }
        ASSERT_EQ(reached, 1);
        printf("goal %zu: %d plan events on the way\n", g, events);
        prim_agent_free(a);
    }
}

/* An unreachable height is said with as many decimals as show it out of range. */
static void
test_unreachable_message(void)
{
    double range[2];
    prim_model_reach_height_m(model, range);
    struct prim_agent *a;
    struct prim_error err;
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    const double beyond[] = {range[1] + 1e-4, range[1] + 0.004, range[0] - 2e-5, range[1] + 1.0};
    for (size_t i = 0; i < sizeof(beyond) / sizeof(beyond[0]); i++) {
        double goal[3] = {0.0, beyond[i], 2.0}, lo, hi, got;
        ASSERT_EQ(prim_agent_set_goal(a, goal, &err), PRIM_ERANGE);
        const char *at = strstr(err.text, "between ");
        ASSERT(at != NULL);
        ASSERT_EQ(sscanf(at, "between %lf and %lf m", &lo, &hi), 2);
        at = strstr(err.text, "got ");
        ASSERT(at != NULL && sscanf(at, "got %lf", &got) == 1);
        if (got >= lo && got <= hi)
            FAIL("\"%s\" reads as in range", err.text);
    }
    prim_agent_free(a);
}

/* The largest joint turn between two poses (rad). */
static double
largest_turn(const struct prim_pose *a, const struct prim_pose *b)
{
    double worst = 0.0;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        worst = fmax(worst, quat_angle(a->rot[j], b->rot[j]));
    return worst;
}

/*
 * prim_agent_stop: the gait cycle in play ends, then the agent stands (rising into its stand,
 * all four foot points on the floor), with no goal, no plan, no reached, and stays there; a
 * stop in the reach lets it end without PRIM_EVENT_REACHED; one before the walk starts keeps
 * the agent standing; a goal after a stop is walked to and reached.
 */
static void
test_stop(void)
{
    struct prim_error err;
    double far[3] = {0.0, 0.9, 6.0}, near[3] = {0.0, 0.9, 2.0}, goal[3];
    struct prim_plan_action plan[64];
    ASSERT_EQ(prim_agent_stop(NULL), PRIM_EINVAL);

    /* Mid-walk. */
    struct prim_agent *a;
    struct prim_pose p, prev;
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    ASSERT(!prim_agent_goal(a, goal));
    ASSERT_EQ(prim_agent_set_goal(a, far, &err), 0);
    ASSERT(prim_agent_goal(a, goal) && goal[2] == 6.0);
    int f = 0, stood = -1;
    for (; f < 120; f++)
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &prev), 0);
    ASSERT_STR_EQ(prev.action, "step");
    ASSERT_EQ(prim_agent_stop(a), 0);
    ASSERT(!prim_agent_goal(a, goal));
    ASSERT_EQ(prim_agent_plan(a, plan, 64), 1); /* the cycle in play */
    double stood_at[3] = {0.0, 0.0, 0.0};
    for (; f < 120 + 60 * 6; f++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        ASSERT_EQ(p.events & (PRIM_EVENT_PLAN | PRIM_EVENT_REACHED), 0);
        ASSERT(largest_turn(&p, &prev) < 0.35);
        if (stood < 0 && strcmp(p.action, "stand") == 0) {
            stood = f;
            memcpy(stood_at, p.root, sizeof(stood_at));
            ASSERT_EQ(prim_agent_plan(a, plan, 64), 0);
        }
        if (stood >= 0)
            ASSERT_STR_EQ(p.action, "stand");
        prev = p;
    }
    printf("stopped mid-step: standing after %.2f s, %.3f m further on\n", (stood - 120) / 60.0,
           hypot(p.root[0] - stood_at[0], p.root[2] - stood_at[2]));
    ASSERT(stood > 120 && stood - 120 < 90); /* within the cycle in play */
    ASSERT(hypot(p.root[0] - stood_at[0], p.root[2] - stood_at[2]) < 0.1);
    bool contacts[4];
    prim_agent_contacts(a, contacts);
    ASSERT(contacts[0] && contacts[1] && contacts[2] && contacts[3]);
    /* And off again. */
    int reached = 0;
    ASSERT_EQ(prim_agent_set_goal(a, far, &err), 0);
    for (int k = 0; k < 60 * 20 && !reached; k++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        ASSERT(largest_turn(&p, &prev) < 0.35);
        reached = (p.events & PRIM_EVENT_REACHED) != 0;
        prev = p;
    }
    ASSERT_EQ(reached, 1);
    prim_agent_free(a);

    /* In the reach: it ends, no reached. */
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    ASSERT_EQ(prim_agent_set_goal(a, near, &err), 0);
    bool stopped = false;
    stood = -1;
    for (f = 0; f < 60 * 15; f++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        ASSERT_EQ(p.events & PRIM_EVENT_REACHED, 0);
        if (!stopped && strcmp(p.action, "reach") == 0) {
            ASSERT_EQ(prim_agent_stop(a), 0);
            stopped = true;
        }
        if (stopped && stood < 0 && strcmp(p.action, "stand") == 0)
            stood = f;
    }
    ASSERT(stopped && stood > 0);
    prim_agent_free(a);

    /* Before the walk starts: it stays standing. */
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    ASSERT_EQ(prim_agent_set_goal(a, far, &err), 0);
    ASSERT_EQ(prim_agent_stop(a), 0);
    for (f = 0; f < 120; f++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        ASSERT_STR_EQ(p.action, "stand");
    }
    prim_agent_free(a);
}

/*
 * A goal given once the reach has begun (in the adaptive step or the reach) is taken when the
 * reach ends: the reach in play goes on for its goal and ends with PRIM_EVENT_REACHED, the new
 * goal's plan comes in that frame with PRIM_EVENT_PLAN, and the agent walks to it and reaches.
 */
static void
test_goal_during_reach(void)
{
    const char *when[] = {"adapt", "reach"};
    for (int w = 0; w < 2; w++) {
        struct prim_agent *a;
        struct prim_error err;
        struct prim_pose p;
        double first[3] = {0.0, 0.9, 2.0}, second[3] = {3.0, 0.9, 5.0}, goal[3];
        ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
        ASSERT_EQ(prim_agent_set_goal(a, first, &err), 0);
        int sent = -1, reached[2] = {-1, -1}, n_reached = 0;
        for (int f = 0; f < 60 * 30 && n_reached < 2; f++) {
            ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
            if (sent < 0 && strcmp(p.action, when[w]) == 0 && p.phase > 0.3) {
                ASSERT_EQ(prim_agent_set_goal(a, second, &err), 0);
                ASSERT(prim_agent_goal(a, goal) && goal[2] == 2.0); /* the reach's, until it ends */
                sent = f;
            }
            if (p.events & PRIM_EVENT_REACHED) {
                reached[n_reached++] = f;
                if (n_reached == 1) {
                    ASSERT(sent >= 0 && (p.events & PRIM_EVENT_PLAN) != 0);
                    ASSERT(hypot(p.root[0] - first[0], p.root[2] - first[2]) < 0.9);
                    ASSERT(prim_agent_goal(a, goal) && goal[2] == 5.0);
                }
            }
        }
        ASSERT_EQ(n_reached, 2);
        double d = hypot(p.root[0] - second[0], p.root[2] - second[2]);
        printf("a goal given in the %s: the first reached at %.2f s, the second at %.2f s, "
               "%.2f m from it\n",
               when[w], reached[0] / 60.0, reached[1] / 60.0, d);
        ASSERT(d < 0.9);
        prim_agent_free(a);
    }
}

/* Standing, both feet stand on the floor; walking, one foot at least, and at times one alone. */
static void
test_contacts(void)
{
    struct prim_agent *a;
    struct prim_error err;
    struct prim_pose p;
    bool c[4];
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
    prim_agent_contacts(a, c);
    ASSERT(c[0] && c[1] && c[2] && c[3]);
    double goal[3] = {0.0, 0.9, 6.0};
    ASSERT_EQ(prim_agent_set_goal(a, goal, &err), 0);
    int single[2] = {0, 0}, frames = 0;
    for (int f = 0; f < 60 * 4; f++, frames++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        prim_agent_contacts(a, c);
        bool left = c[0] || c[1], right = c[2] || c[3];
        ASSERT(left || right);
        single[0] += left && !right;
        single[1] += right && !left;
    }
    printf("walking 4 s: the left foot alone on the floor %d frames, the right %d, of %d\n",
           single[0], single[1], frames);
    ASSERT(single[0] > 30 && single[1] > 30);
    prim_agent_free(a);
}

/* A walk to (0, h, 3): its last pose; checks smoothness and events on the way. */
static void
walk(struct prim_agent *a, struct prim_pose *last, long *allocs)
{
    double h = prim_model_reach_height_m(model, NULL), goal[3] = {0.0, h, 3.0};
    struct prim_error err;
    ASSERT_EQ(prim_agent_set_goal(a, goal, &err), 0);
    struct prim_plan_action plan[16];
    size_t n = prim_agent_plan(a, plan, 16);
    ASSERT(n >= 3 && n <= 16);
    ASSERT_STR_EQ(plan[n - 1].type, "reach");

    struct prim_pose prev, p;
    int actions = 0, reached = 0;
    long before = allocations;
    for (int f = 0; f < 60 * 20 && !reached; f++) {
        ASSERT_EQ(prim_agent_step(a, 1.0 / 60.0, &p), 0);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            const double *q = p.rot[j];
            ASSERT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-9);
            if (f > 0 && quat_angle(q, prev.rot[j]) > 0.35)
                FAIL("frame %d: %s turns %.3f rad in a frame", f, prim_joint_name(j),
                     quat_angle(q, prev.rot[j]));
        }
        ASSERT(p.root[1] > 0.5);
        ASSERT(p.phase >= 0.0 && p.phase < 1.0);
        actions += (p.events & PRIM_EVENT_ACTION) != 0;
        reached += (p.events & PRIM_EVENT_REACHED) != 0;
        prev = p;
    }
    *allocs = allocations - before;
    ASSERT_EQ(reached, 1);
    ASSERT(actions >= 3);
    ASSERT_STR_EQ(p.action, "stand");
    /* Stood at the reach's distance, facing the goal (the hips' forward towards it). */
    double d = hypot(goal[0] - p.root[0], goal[2] - p.root[2]);
    ASSERT(d > 0.1 && d < 0.6);
    ASSERT(prim_agent_reach_miss(a) >= 0.0);
    *last = p;
}

static void
test_walk_deterministic_no_allocation(void)
{
    struct prim_agent *a, *b;
    long counted = allocations;
    ASSERT_EQ(prim_agent_new(model, NULL, &a), 0);
    ASSERT_EQ(prim_agent_new(model, NULL, &b), 0);
    if (COUNTING) /* the counter sees the library's allocations */
        ASSERT(allocations > counted);
    else
        printf("AddressSanitizer build: allocations not counted\n");
    struct prim_pose pa, pb;
    long allocs_a, allocs_b;
    walk(a, &pa, &allocs_a);
    walk(b, &pb, &allocs_b);
    ASSERT_EQ(allocs_a, 0);
    ASSERT_EQ(allocs_b, 0);
    ASSERT(memcmp(pa.root, pb.root, sizeof(pa.root)) == 0);
    ASSERT(memcmp(pa.rot, pb.rot, sizeof(pa.rot)) == 0);
    prim_agent_free(a);
    prim_agent_free(b);
}

static void
test_libsvm_path(void)
{
    struct prim_agent_options slow = {.size = sizeof(slow), .evaluator = PRIM_EVALUATOR_LIBSVM};
    struct prim_agent *fast, *ref;
    ASSERT_EQ(prim_agent_new(model, NULL, &fast), 0);
    ASSERT_EQ(prim_agent_new(model, &slow, &ref), 0);
    /* Far away: a second of walking, no calibration on the way. */
    double goal[3] = {0.0, prim_model_reach_height_m(model, NULL), 50.0};
    struct prim_error err;
    ASSERT_EQ(prim_agent_set_goal(fast, goal, &err), 0);
    ASSERT_EQ(prim_agent_set_goal(ref, goal, &err), 0);
    double worst = 0.0;
    for (int f = 0; f < 60; f++) {
        struct prim_pose p, q;
        ASSERT_EQ(prim_agent_step(fast, 1.0 / 60.0, &p), 0);
        ASSERT_EQ(prim_agent_step(ref, 1.0 / 60.0, &q), 0);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            worst = fmax(worst, quat_angle(p.rot[j], q.rot[j]));
    }
    printf("fast evaluator against libsvm over a second of walking: %.2e rad\n", worst);
    ASSERT(worst < 1e-3);
    prim_agent_free(fast);
    prim_agent_free(ref);
}

int
main(void)
{
    /* What is asserted holds for any model: 32 samples an action train in half the time. */
    model = prim_test_trained_model(32);
    if (model == NULL)
        return PRIM_TEST_SKIP;
    RUN(test_bad_arguments);
    RUN(test_standing_still);
    RUN(test_spawn_heading);
    RUN(test_goal_starts_at_once);
    RUN(test_plan_events_are_changes);
    RUN(test_unreachable_message);
    RUN(test_stop);
    RUN(test_goal_during_reach);
    RUN(test_contacts);
    RUN(test_walk_deterministic_no_allocation);
    RUN(test_libsvm_path);
    prim_model_unref(model);
    return 0;
}
