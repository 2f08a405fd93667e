/* SPDX-License-Identifier: MIT */
/*
 * take.c - the format-independent part of an imported take: construction, the invariants
 * every parser's output is checked against, the rest-frame rule, and the public accessors.
 */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "private.h"
#include "quat.h"
#include "take.h"

/* Offsets beyond this many metres are not a human skeleton but a broken file. */
#define MAX_OFFSET_M 100.0
/* Root positions beyond this many metres from the origin are as absurd. */
#define MAX_POSITION_M 100000.0

struct prim_take *
prim__take_new(const char *path, const char *format)
{
    struct prim_take *take = prim__calloc(1, sizeof(*take));
    if (take == NULL)
        return NULL;
    take->path = prim__strdup(path ? path : "");
    if (take->path == NULL) {
        free(take);
        return NULL;
    }
    take->format = format;
    take->units = "cm";
    take->unit_m = 0.01;
    return take;
}

int
prim__take_alloc_frames(struct prim_take *take, size_t n_frames)
{
    assert(take->n_joints > 0 && take->trans == NULL && take->rot == NULL);
    if (n_frames > PRIM__TAKE_MAX_FRAMES)
        return PRIM_ERANGE;
    size_t n = n_frames * take->n_joints;
    take->trans = prim__reallocarray(NULL, n, 3 * sizeof(double));
    take->rot = prim__reallocarray(NULL, n, 4 * sizeof(double));
    if (take->trans == NULL || take->rot == NULL) {
        free(take->trans);
        free(take->rot);
        take->trans = take->rot = NULL;
        return PRIM_ENOMEM;
    }
    take->n_frames = n_frames;
    return 0;
}

void
prim_take_free(struct prim_take *take)
{
    if (take == NULL)
        return;
    for (size_t j = 0; j < take->n_joints && take->joints; j++)
        free(take->joints[j].name);
    free(take->joints);
    free(take->trans);
    free(take->rot);
    free(take->path);
    free(take);
}

static double
rotation_angle(const double q[4])
{
    double s = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    return 2.0 * atan2(s, fabs(q[3]));
}

static double
frame_max_angle(const struct prim_take *take, size_t f)
{
    double max = 0.0;
    for (size_t j = 0; j < take->n_joints; j++) {
        double a = rotation_angle(&take->rot[(f * take->n_joints + j) * 4]);
        if (a > max)
            max = a;
    }
    return max;
}

void
prim__take_drop_rest_frame(struct prim_take *take)
{
    if (take->n_frames < 3)
        return;
    size_t nj = take->n_joints;
    const double *root0 = &take->rot[0], *root1 = &take->rot[nj * 4], *root2 = &take->rot[nj * 8];
    double jump = 2.0 * acos(fmin(1.0, fabs(prim__quat_dot(root0, root1))));
    double next = 2.0 * acos(fmin(1.0, fabs(prim__quat_dot(root1, root2))));
    bool root_at_rest = rotation_angle(root0) < 0.01 * PRIM_DEG;
    bool root_jumps = jump > 1.0 * PRIM_DEG && jump > 3.0 * next;
    if (!root_at_rest || !root_jumps || frame_max_angle(take, 0) > 15.0 * PRIM_DEG)
        return;
    memmove(take->trans, take->trans + nj * 3, (take->n_frames - 1) * nj * 3 * sizeof(double));
    memmove(take->rot, take->rot + nj * 4, (take->n_frames - 1) * nj * 4 * sizeof(double));
    take->n_frames--;
    take->rest_frame_dropped = true;
}

int
prim__take_validate(const struct prim_take *take, struct prim_error *err)
{
    const char *path = take->path;
    if (take->n_joints == 0 || take->joints[0].parent != -1)
        return prim__error(err, PRIM_EFORMAT, path, 0, "expected a root joint, found none");
    if (!(take->fps >= 1.0 && take->fps <= 10000.0))
        return prim__error(err, PRIM_ERANGE, path, 0,
                           "expected a frame rate between 1 and 10000 Hz, found %g Hz",
                           take->fps);
    if (take->n_frames == 0)
        return prim__error(err, PRIM_EFORMAT, path, 0, "expected at least one frame, found 0");
    double max_offset = MAX_OFFSET_M / take->unit_m;
    for (size_t j = 0; j < take->n_joints; j++) {
        const struct prim__take_joint *jt = &take->joints[j];
        if (j > 0 && (jt->parent < 0 || (size_t)jt->parent >= j))
            return prim__error(err, PRIM_EFORMAT, path, 0,
                               "joint \"%s\" must come after its parent", jt->name);
        for (int k = 0; k < 3; k++) {
            if (!isfinite(jt->offset[k]) || (jt->has_end && !isfinite(jt->end[k])))
                return prim__error(err, PRIM_ENUMERIC, path, 0,
                                   "joint \"%s\": offset is not a finite number", jt->name);
            if ((j > 0 && fabs(jt->offset[k]) > max_offset) ||
                (jt->has_end && fabs(jt->end[k]) > max_offset))
                return prim__error(err, PRIM_ERANGE, path, 0,
                                   "joint \"%s\": offset of %g %s is beyond %g m", jt->name,
                                   jt->offset[k], take->units, MAX_OFFSET_M);
        }
        for (size_t i = 0; i < j; i++)
            if (strcmp(take->joints[i].name, jt->name) == 0)
                return prim__error(err, PRIM_EFORMAT, path, 0,
                                   "joint name \"%s\" appears twice", jt->name);
    }
    double max_pos = MAX_POSITION_M / take->unit_m;
    for (size_t f = 0; f < take->n_frames; f++) {
        for (size_t j = 0; j < take->n_joints; j++) {
            const double *t = &take->trans[(f * take->n_joints + j) * 3];
            const double *q = &take->rot[(f * take->n_joints + j) * 4];
            for (int k = 0; k < 3; k++)
                if (!isfinite(t[k]) || fabs(t[k]) > max_pos)
                    return prim__error(err, PRIM_ERANGE, path, 0,
                                       "frame %zu, joint \"%s\": position %g %s is beyond %g m",
                                       f, take->joints[j].name, t[k], take->units,
                                       MAX_POSITION_M);
            double n = sqrt(prim__quat_dot(q, q));
            if (!(fabs(n - 1.0) < 1e-6))
                return prim__error(err, PRIM_ENUMERIC, path, 0,
                                   "frame %zu, joint \"%s\": rotation is not a unit quaternion",
                                   f, take->joints[j].name);
        }
    }
    return 0;
}

int
prim__take_find_joint(const struct prim_take *take, const char *name)
{
    for (size_t j = 0; j < take->n_joints; j++)
        if (strcmp(take->joints[j].name, name) == 0)
            return (int)j;
    return -1;
}

static bool
has_suffix_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (m > n)
        return false;
    for (size_t i = 0; i < m; i++)
        if (tolower((unsigned char)s[n - m + i]) != tolower((unsigned char)suffix[i]))
            return false;
    return true;
}

static int
take_load(const char *path, const char *asf_path, struct prim_take **out, struct prim_error *err)
{
    if (path == NULL || out == NULL)
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a file name");
    if (asf_path != NULL)
        return prim__acclaim_load(asf_path, path, out, err);
    if (has_suffix_ci(path, ".amc"))
        return prim__error(err, PRIM_EINVAL, path, 0,
                           "an AMC take needs its skeleton: expected an ASF file (--asf FILE)");
    if (has_suffix_ci(path, ".asf"))
        return prim__error(err, PRIM_EINVAL, path, 0,
                           "an ASF file is a skeleton without motion: expected a .bvh or an "
                           ".amc with this file as its --asf");
    return prim__bvh_load(path, out, err);
}

int
prim_take_load(const char *path, const char *asf_path, struct prim_take **out,
               struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, take_load(path, asf_path, out, err), path);
}

size_t
prim_take_frame_count(const struct prim_take *take)
{
    return take->n_frames;
}

double
prim_take_fps(const struct prim_take *take)
{
    return take->fps;
}

size_t
prim_take_joint_count(const struct prim_take *take)
{
    return take->n_joints;
}

const char *
prim_take_joint_name(const struct prim_take *take, size_t joint)
{
    return joint < take->n_joints ? take->joints[joint].name : NULL;
}

int
prim_take_joint_parent(const struct prim_take *take, size_t joint)
{
    return joint < take->n_joints ? take->joints[joint].parent : -1;
}

const char *
prim_take_format(const struct prim_take *take)
{
    return take->format;
}

const char *
prim_take_units(const struct prim_take *take)
{
    return take->units;
}

double
prim_take_unit_m(const struct prim_take *take)
{
    return take->unit_m;
}

bool
prim_take_rest_frame_dropped(const struct prim_take *take)
{
    return take->rest_frame_dropped;
}
