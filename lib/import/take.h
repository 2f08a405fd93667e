/* SPDX-License-Identifier: MIT */
/*
 * take.h - the in-memory form of an imported motion-capture take, in its source skeleton.
 *
 * Both parsers (bvh.c, acclaim.c) produce this one form, so everything above them
 * (retargeting, prim info) is independent of the file format. Invariants, checked by
 * prim__take_validate() before a take leaves a parser:
 * - joints are stored parent before child; joints[0] is the root (parent -1);
 * - every translation and rotation is finite; every rotation has unit norm;
 * - the rest pose (all rotations identity, translations = offsets) has every joint's world
 *   rotation equal to the identity, so offsets are directions in world space.
 */
#ifndef PRIM_TAKE_H
#define PRIM_TAKE_H

#include <stdbool.h>
#include <stddef.h>

#include "prim.h"

struct prim__take_joint {
    char *name;        /* owned, as spelled in the file */
    int parent;        /* index of the parent joint, < own index; -1 for the root */
    double offset[3];  /* source units: rest translation from the parent */
    bool has_end;      /* end[] holds the bone's end (BVH End Site, ASF direction * length) */
    double end[3];     /* source units: from this joint to the end of its bone */
    char channels[80]; /* the file's channels as text, for prim info ("Zrotation Xrotation ...") */
};

struct prim_take {
    char *path;          /* owned: the file it came from */
    const char *format;  /* static: "bvh" or "amc" */
    const char *units;   /* static: "cm", "m", "inch", "asf-unit" */
    double unit_m;       /* metres per source unit, > 0 */
    double fps;          /* frames per second, > 0 */
    bool rest_frame_dropped;
    size_t n_joints;     /* >= 1 */
    struct prim__take_joint *joints; /* owned, n_joints */
    size_t n_frames;     /* >= 1 */
    /*
     * Per frame f and joint j: trans[(f * n_joints + j) * 3 + k] is the joint's translation
     * from its parent in source units (its offset, plus any position channels); for the
     * root it is its world position. rot[(f * n_joints + j) * 4 + k] is its local rotation.
     */
    double *trans; /* owned */
    double *rot;   /* owned */
};

/* A zeroed take with path copied; NULL on allocation failure. */
struct prim_take *prim__take_new(const char *path, const char *format);

/*
 * Allocates trans and rot for n_frames frames of the take's joints (which must be set).
 * Returns 0 or PRIM_ENOMEM / PRIM_ERANGE (more than PRIM__TAKE_MAX_FRAMES frames).
 */
int prim__take_alloc_frames(struct prim_take *take, size_t n_frames);

#define PRIM__TAKE_MAX_FRAMES 10000000
#define PRIM__TAKE_MAX_JOINTS 1024

/*
 * Applied by the parsers after reading: drops a frame 0 that is a converter's rest pose, as
 * the CMU conversion writes one: the root rotation exactly the identity (to 0.01 degree),
 * every joint within 15 degrees of it (fingers and thighs keep a few degrees), and a jump of
 * the root's rotation to frame 1 of more than a degree and more than three times the next
 * frame's. A captured first frame is never so.
 */
void prim__take_drop_rest_frame(struct prim_take *take);

/*
 * Checks the invariants above; on failure fills err (naming the take's path) and returns
 * PRIM_EFORMAT, PRIM_ENUMERIC or PRIM_ERANGE.
 */
int prim__take_validate(const struct prim_take *take, struct prim_error *err);

/* Index of the joint whose name equals `name` (case-sensitive), or -1. */
int prim__take_find_joint(const struct prim_take *take, const char *name);

int prim__bvh_load(const char *path, struct prim_take **out, struct prim_error *err);
int prim__bvh_parse(const char *path, const char *text, size_t len, struct prim_take **out,
                    struct prim_error *err);

int prim__acclaim_load(const char *asf_path, const char *amc_path, struct prim_take **out,
                       struct prim_error *err);
/*
 * asf_name and amc_name label errors; the texts need not be NUL-terminated. The fuzz
 * targets call this directly.
 */
int prim__acclaim_parse(const char *asf_name, const char *asf_text, size_t asf_len,
                        const char *amc_name, const char *amc_text, size_t amc_len,
                        struct prim_take **out, struct prim_error *err);

#endif /* PRIM_TAKE_H */
