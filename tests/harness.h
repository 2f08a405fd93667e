/* SPDX-License-Identifier: MIT */
/*
 * harness.h - the small assert harness of prim's tests (after libuv's task.h and GSL's
 * gsl_test_rel). A failed assertion prints file, line, the expression and both values, and
 * ends the test with exit code 1. Exit code 77 tells meson a test was skipped.
 */
#ifndef PRIM_HARNESS_H
#define PRIM_HARNESS_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PRIM_TEST_SKIP 77

#define FAIL(...)                                                                          \
    do {                                                                                   \
        fprintf(stderr, "%s:%d: ", __FILE__, __LINE__);                                    \
        fprintf(stderr, __VA_ARGS__);                                                      \
        fputc('\n', stderr);                                                               \
        exit(1);                                                                           \
    } while (0)

#define ASSERT(cond)                                                                       \
    do {                                                                                   \
        if (!(cond))                                                                       \
            FAIL("assertion failed: %s", #cond);                                           \
    } while (0)

#define ASSERT_EQ(a, b)                                                                    \
    do {                                                                                   \
        long long a_ = (long long)(a), b_ = (long long)(b);                                \
        if (a_ != b_)                                                                      \
            FAIL("%s == %s: %lld != %lld", #a, #b, a_, b_);                                \
    } while (0)

#define ASSERT_STR_EQ(a, b)                                                                \
    do {                                                                                   \
        const char *a_ = (a), *b_ = (b);                                                   \
        if (a_ == NULL || b_ == NULL || strcmp(a_, b_) != 0)                               \
            FAIL("%s == %s: \"%s\" != \"%s\"", #a, #b, a_ ? a_ : "(null)",                 \
                 b_ ? b_ : "(null)");                                                      \
    } while (0)

#define ASSERT_NEAR(a, b, tol)                                                             \
    do {                                                                                   \
        double a_ = (a), b_ = (b), t_ = (tol);                                             \
        if (!(fabs(a_ - b_) <= t_))                                                        \
            FAIL("%s ~ %s: %.17g vs %.17g (|diff| %.3g > %.3g)", #a, #b, a_, b_,           \
                 fabs(a_ - b_), t_);                                                       \
    } while (0)

/* Runs one named test function, printing its name so a failure is easy to place. */
#define RUN(fn)                                                                            \
    do {                                                                                   \
        fprintf(stderr, "-- %s\n", #fn);                                                   \
        fn();                                                                              \
    } while (0)

/*
 * Seeded random numbers for the tests' synthetic data (splitmix64; never rand(), so every
 * run makes the same data): uniform in [0, 1), and standard normal (Box-Muller).
 */
double prim_test_uniform(uint64_t *state);
double prim_test_normal(uint64_t *state);

/* Whether s ends in suffix, in any letter case (".AMC" is an ".amc"). */
bool prim_test_has_suffix(const char *s, const char *suffix);

/*
 * The files of dir whose names end in suffix (prim_test_has_suffix), sorted, NULL-terminated:
 * as dir/NAME (PRIM_TEST_PATHS), NAME (PRIM_TEST_NAMES) or NAME without the suffix
 * (PRIM_TEST_STEMS). FAILs when dir cannot be read. Free with prim_test_free_names().
 */
enum prim_test_listing { PRIM_TEST_PATHS, PRIM_TEST_NAMES, PRIM_TEST_STEMS };
char **prim_test_list_files(const char *dir, const char *suffix, enum prim_test_listing as);
/* The names of the folders in dir, but hidden ones, sorted, NULL-terminated; the same FAIL and
 * free. */
char **prim_test_list_folders(const char *dir);
void prim_test_free_names(char **names);

/*
 * The parsers' data-driven cases: check(dir, stem, ctx) for each file of tests/data/SUB
 * (PRIM_TEST_DATA, defined by tests/meson.build) whose name ends in suffix, in name order, dir
 * that folder and stem the name without the suffix (for the files beside it). Prints how
 * many cases there were and returns that number.
 */
size_t prim_test_each_case(const char *sub, const char *suffix,
                           void (*check)(const char *dir, const char *stem, void *ctx), void *ctx);

/* dir/stem followed by ext into out, which must hold it (FAILs otherwise). */
void prim_test_path(char *out, size_t size, const char *dir, const char *stem, const char *ext);

/* The whole file at path in a new NUL-terminated buffer (the caller's, free() it), its length
 * without the NUL in *len when len is not NULL. A file that cannot be read FAILs the test,
 * saying which and why. */
char *prim_test_read_file(const char *path, size_t *len);

/* The ASF of an HDM05 AMC take in dir: HDM_<actor>_... uses dir/HDM_<actor>.asf. */
void prim_test_asf_for(char *out, size_t size, const char *dir, const char *amc);

/* A monotonic clock in seconds, for the timings tests and benchmarks print. */
double prim_test_seconds(void);

/*
 * The folder of real takes: $PRIM_MOCAP, else ../shared/mocap next to the source tree
 * (PRIM_SOURCE_ROOT is defined by tests/meson.build). NULL if neither exists.
 */
const char *prim_test_mocap_dir(void);

/* prim_test_mocap_dir(), or, when there is none, the test ends skipped (PRIM_TEST_SKIP) with
 * a line saying why. */
const char *prim_test_mocap_dir_or_skip(void);

/* The shipped models/default.json, loaded (one reference); a failure ends the test. */
struct prim_model *prim_test_shipped_model(void);

/*
 * A model the test trains itself, for tests of what uses a model that must not hang on the
 * shipped one's figures: prim_train() with seed 1 and `samples` samples an action (0: its
 * default, 64) on every BVH take of the ACCAD folders of prim_test_mocap_dir() (accad-female1
 * and accad-male1, the shipped model's ACCAD half), in name order. Trained at the first call
 * (as long as `prim train` takes on those takes); every call returns a new reference to that
 * one model (prim_model_unref() each), so a program asks for one number of samples. NULL when
 * the takes are absent (the test then skips, PRIM_TEST_SKIP); any other failure ends the test.
 */
struct prim_model *prim_test_trained_model(size_t samples);

/* Room for a temporary path from the functions below. */
#define PRIM_TEST_PATH_MAX 4096

/* A new empty folder, or a new empty file (its descriptor closed), in $TMPDIR (/tmp without
 * one) named prim-test-NAME- and six random characters; its path in out. Fails the test if
 * it cannot be made. The test removes it. */
void prim_test_temp_dir(char out[PRIM_TEST_PATH_MAX], const char *name);
void prim_test_temp_file(char out[PRIM_TEST_PATH_MAX], const char *name);

/*
 * What the code under test prints on stream (stdout or stderr) from prim_test_capture_begin
 * to prim_test_capture_end, which puts the stream back and returns the text (static, at most
 * 16 KiB, until the next capture). One capture at a time; an assertion that fails meanwhile
 * prints into the capture, so check after the end. A failure to capture ends the test.
 */
void prim_test_capture_begin(FILE *stream);
const char *prim_test_capture_end(FILE *stream);

#endif /* PRIM_HARNESS_H */
