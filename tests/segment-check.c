/* SPDX-License-Identifier: MIT */
/*
 * segment-check.c - the invariants of a segmentation (segment-check.h).
 */
#include <math.h>
#include <stdbool.h>

#include "harness.h"
#include "prim.h"
#include "segment-check.h"

static void
check_invariants(const struct prim_clip *clip, const struct prim__segmentation *seg,
                 const char *name)
{
    if (seg->n_actions == 0 && seg->note[0] == '\0')
        FAIL("%s: no actions and no note", name);
    for (size_t i = 0; i < seg->n_actions; i++) {
        const struct prim__action *a = &seg->actions[i];
        if (!(a->first < a->last && a->last < clip->n_frames))
            FAIL("%s: action %zu spans %zu..%zu of %zu frames", name, i, a->first, a->last,
                 clip->n_frames);
        if (i > 0 && a->first < seg->actions[i - 1].last)
            FAIL("%s: action %zu starts at %zu before %zu ends at %zu", name, i, a->first, i - 1,
                 seg->actions[i - 1].last);
        ASSERT(a->type >= PRIM__ACTION_STEP && a->type <= PRIM__ACTION_STOP);
        ASSERT_NEAR(a->duration_s, (double)(a->last - a->first) / clip->fps, 1e-9);
        ASSERT(a->duration_s > 0.0 && a->length_m >= 0.0 && isfinite(a->turn_rad));
        bool reach = a->type == PRIM__ACTION_REACH, adapt = a->type == PRIM__ACTION_ADAPT;
        if (reach) {
            ASSERT_EQ(a->foot, -1);
        } else {
            ASSERT(a->foot == 0 || a->foot == 1);
            /* plausible gait cycles: a stride of up to 2.5 m in 0.3 to 3 s */
            if (!(a->duration_s >= 0.3 && a->duration_s <= 3.0 && a->length_m <= 2.5))
                FAIL("%s: %s of %.2f m in %.2f s", name, prim__action_name(a->type), a->length_m,
                     a->duration_s);
        }
        if (reach || adapt) {
            ASSERT(a->hand == 0 || a->hand == 1);
            ASSERT(a->reach_height_m > -0.1 && a->reach_height_m < 2.6);
            ASSERT(a->extreme < clip->n_frames);
            if (reach)
                ASSERT(a->extreme >= a->first);
        } else {
            ASSERT_EQ(a->hand, -1);
        }
    }
}

size_t
prim_test_count_actions(const struct prim__segmentation *seg, enum prim__action_type type)
{
    size_t n = 0;
    for (size_t i = 0; i < seg->n_actions; i++)
        n += seg->actions[i].type == type;
    return n;
}

void
prim_test_segment_ok(const struct prim_clip *clip, struct prim__segmentation *seg, const char *name)
{
    ASSERT_EQ(prim__segment_clip(clip, seg), 0);
    check_invariants(clip, seg, name);
}
