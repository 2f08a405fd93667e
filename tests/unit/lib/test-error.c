/* SPDX-License-Identifier: MIT */
/*
 * test-error.c - every failure of the API says why, out of memory included (error.c's
 * prim__error_begin and prim__error_done around each entry point that takes a struct
 * prim_error). The test runs each call again and again, its n-th allocation failing for
 * n = 1, 2, ... until it succeeds, and checks that each failure left a sentence in err.
 *
 * It replaces malloc, calloc and realloc for the whole process (glibc's own are still
 * reachable as __libc_*), which AddressSanitizer, interposing them itself, does not allow:
 * under it the test is skipped.
 */
#include <stdlib.h>

#include "harness.h"
#include "prim.h"

#if defined(__SANITIZE_ADDRESS__)
#define UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UNDER_ASAN 1
#endif
#endif

#ifndef UNDER_ASAN
void *__libc_malloc(size_t size);
void *__libc_calloc(size_t count, size_t size);
void *__libc_realloc(void *p, size_t size);

/* While armed: allocations counted, the fail_at-th returns NULL. */
static bool armed;
static size_t allocations, fail_at;

static bool
fails(void)
{
    return armed && ++allocations == fail_at;
}

void *
malloc(size_t size)
{
    return fails() ? NULL : __libc_malloc(size);
}

void *
calloc(size_t count, size_t size)
{
    return fails() ? NULL : __libc_calloc(count, size);
}

void *
realloc(void *p, size_t size)
{
    return fails() ? NULL : __libc_realloc(p, size);
}

typedef int (*call_fn)(void *ctx, struct prim_error *err);

/*
 * call(ctx) with its n-th allocation failing, for n = 1, 1 + stride, ... until it makes fewer
 * than n (so it succeeded): each failure must be out of memory or a file error, with text.
 * Returns how many failures were seen.
 */
static size_t
fail_each_allocation(const char *what, call_fn call, void *ctx, size_t stride)
{
    size_t failures = 0;
    for (size_t n = 1;; n += stride) {
        struct prim_error err;
        memset(&err, 0, sizeof(err));
        allocations = 0;
        fail_at = n;
        armed = true;
        int rc = call(ctx, &err);
        armed = false;
        if (allocations < n) {
            if (rc != 0)
                FAIL("%s: failed (%d, %s) without a failed allocation", what, rc, err.text);
            break;
        }
        if (rc == 0)
            continue; /* the allocation that failed had a fallback */
        failures++;
        if (err.text[0] == '\0')
            FAIL("%s: allocation %zu failed, status %d (%s), and err says nothing", what, n, rc,
                 prim_strerror(rc));
    }
    fprintf(stderr, "   %s: %zu failures, each with a message\n", what, failures);
    return failures;
}

static char take_path[PRIM_TEST_PATH_MAX];

static int
load_take(void *ctx, struct prim_error *err)
{
    (void)ctx;
    struct prim_take *take = NULL;
    int rc = prim_take_load(take_path, NULL, &take, err);
    prim_take_free(take);
    return rc;
}

static int
retarget(void *ctx, struct prim_error *err)
{
    struct prim_clip *clip = NULL;
    int rc = prim_clip_from_take(ctx, &clip, err);
    prim_clip_free(clip);
    return rc;
}

static int
save_bvh(void *ctx, struct prim_error *err)
{
    char out[PRIM_TEST_PATH_MAX];
    prim_test_temp_file(out, "error.bvh");
    int rc = prim_clip_save_bvh(ctx, out, err);
    remove(out);
    return rc;
}

static int
load_model(void *ctx, struct prim_error *err)
{
    struct prim_model *model = NULL;
    int rc = prim_model_load(ctx, &model, err);
    prim_model_unref(model);
    return rc;
}

static void
test_take_and_clip(void)
{
    prim_test_path(take_path, sizeof(take_path), PRIM_TEST_DATA, "valid/bvh/accad-male-offset",
                   ".bvh");
    ASSERT(fail_each_allocation("prim_take_load", load_take, NULL, 1) > 0);
    struct prim_take *take = NULL;
    struct prim_clip *clip = NULL;
    ASSERT_EQ(prim_take_load(take_path, NULL, &take, NULL), 0);
    ASSERT(fail_each_allocation("prim_clip_from_take", retarget, take, 1) > 0);
    ASSERT_EQ(prim_clip_from_take(take, &clip, NULL), 0);
    ASSERT(fail_each_allocation("prim_clip_save_bvh", save_bvh, clip, 1) > 0);
    prim_clip_free(clip);
    prim_take_free(take);
}

/* The shipped model makes about a hundred thousand allocations: every 997th fails. */
static void
test_model(void)
{
    char path[PRIM_TEST_PATH_MAX];
    prim_test_path(path, sizeof(path), PRIM_SOURCE_ROOT, "models/default", ".json");
    ASSERT(fail_each_allocation("prim_model_load", load_model, path, 997) > 0);
}
#endif

int
main(void)
{
#ifdef UNDER_ASAN
    fprintf(stderr, "skip: the test replaces malloc, which AddressSanitizer does too\n");
    return PRIM_TEST_SKIP;
#else
    RUN(test_take_and_clip);
    RUN(test_model);
    return 0;
#endif
}
