/* SPDX-License-Identifier: MIT */
/*
 * clip.c - the contract skeleton's names and hierarchy, and clips: motion on that skeleton
 * (accessors, forward kinematics, resampling). A clip is immutable once made; any thread.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "clip.h"
#include "kinematics.h"
#include "private.h"
#include "quat.h"

static const char *const joint_names[PRIM_JOINT_COUNT] = {
    "hips",       "spine",   "chest",   "neck",  "head",   "l_shoulder",
    "l_elbow",    "l_wrist", "r_shoulder", "r_elbow", "r_wrist", "l_hip",
    "l_knee",     "l_ankle", "r_hip",   "r_knee", "r_ankle",
};

static const int joint_parents[PRIM_JOINT_COUNT] = {
    -1,                     /* hips */
    PRIM_JOINT_HIPS,        /* spine */
    PRIM_JOINT_SPINE,       /* chest */
    PRIM_JOINT_CHEST,       /* neck */
    PRIM_JOINT_NECK,        /* head */
    PRIM_JOINT_CHEST,       /* l_shoulder */
    PRIM_JOINT_L_SHOULDER,  /* l_elbow */
    PRIM_JOINT_L_ELBOW,     /* l_wrist */
    PRIM_JOINT_CHEST,       /* r_shoulder */
    PRIM_JOINT_R_SHOULDER,  /* r_elbow */
    PRIM_JOINT_R_ELBOW,     /* r_wrist */
    PRIM_JOINT_HIPS,        /* l_hip */
    PRIM_JOINT_L_HIP,       /* l_knee */
    PRIM_JOINT_L_KNEE,      /* l_ankle */
    PRIM_JOINT_HIPS,        /* r_hip */
    PRIM_JOINT_R_HIP,       /* r_knee */
    PRIM_JOINT_R_KNEE,      /* r_ankle */
};

const char *
prim_joint_name(int joint)
{
    return joint >= 0 && joint < PRIM_JOINT_COUNT ? joint_names[joint] : NULL;
}

int
prim_joint_parent(int joint)
{
    return joint >= 0 && joint < PRIM_JOINT_COUNT ? joint_parents[joint] : -1;
}

struct prim_clip *
prim__clip_new(size_t n_frames, double fps)
{
    assert(n_frames > 0 && fps > 0.0);
    struct prim_clip *clip = prim__calloc(1, sizeof(*clip));
    if (clip == NULL)
        return NULL;
    clip->fps = fps;
    clip->n_frames = n_frames;
    clip->root = prim__reallocarray(NULL, n_frames, 3 * sizeof(double));
    clip->rot = prim__reallocarray(NULL, n_frames, PRIM_JOINT_COUNT * 4 * sizeof(double));
    if (clip->root == NULL || clip->rot == NULL) {
        prim_clip_free(clip);
        return NULL;
    }
    memset(clip->root, 0, n_frames * 3 * sizeof(double));
    memset(clip->rot, 0, n_frames * PRIM_JOINT_COUNT * 4 * sizeof(double));
    return clip;
}

void
prim_clip_free(struct prim_clip *clip)
{
    if (clip == NULL)
        return;
    free(clip->root);
    free(clip->rot);
    free(clip);
}

const char *
prim_clip_source_name(const struct prim_clip *clip, int joint)
{
    return joint >= 0 && joint < PRIM_JOINT_COUNT ? clip->source[joint] : NULL;
}

size_t
prim_clip_frame_count(const struct prim_clip *clip)
{
    return clip->n_frames;
}

double
prim_clip_fps(const struct prim_clip *clip)
{
    return clip->fps;
}

void
prim_clip_offsets(const struct prim_clip *clip, double offsets_m[PRIM_JOINT_COUNT][3])
{
    memcpy(offsets_m, clip->offsets, sizeof(clip->offsets));
}

int
prim_clip_pose(const struct prim_clip *clip, size_t frame, double root_m[3],
               double rot[PRIM_JOINT_COUNT][4])
{
    if (clip == NULL || frame >= clip->n_frames || root_m == NULL || rot == NULL)
        return PRIM_EINVAL;
    memcpy(root_m, &clip->root[frame * 3], 3 * sizeof(double));
    memcpy(rot, &clip->rot[frame * PRIM_JOINT_COUNT * 4], PRIM_JOINT_COUNT * 4 * sizeof(double));
    return 0;
}

int
prim_clip_new(size_t n_frames, double fps, const double *offsets_m, const double *ends_m,
              struct prim_clip **out)
{
    if (out == NULL || offsets_m == NULL || ends_m == NULL || n_frames == 0 || !(fps >= 1.0) ||
        !(fps <= 10000.0) || !prim__all_finite(offsets_m, PRIM_JOINT_COUNT * 3) ||
        !prim__all_finite(ends_m, PRIM_JOINT_COUNT * 3))
        return PRIM_EINVAL;
    struct prim_clip *clip = prim__clip_new(n_frames, fps);
    if (clip == NULL)
        return PRIM_ENOMEM;
    memcpy(clip->offsets, offsets_m, sizeof(clip->offsets));
    memset(clip->offsets[PRIM_JOINT_HIPS], 0, sizeof(clip->offsets[PRIM_JOINT_HIPS]));
    memcpy(clip->ends, ends_m, sizeof(clip->ends));
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        snprintf(clip->source[j], sizeof(clip->source[j]), "%s", prim_joint_name(j));
    for (size_t i = 0; i < n_frames * PRIM_JOINT_COUNT; i++)
        clip->rot[i * 4 + 3] = 1.0; /* the rest pose */
    *out = clip;
    return 0;
}

int
prim_clip_set_pose(struct prim_clip *clip, size_t frame, const double root_m[3], const double *rot)
{
    if (clip == NULL || frame >= clip->n_frames || root_m == NULL || rot == NULL ||
        !prim__all_finite(root_m, 3) || !prim__all_finite(rot, PRIM_JOINT_COUNT * 4))
        return PRIM_EINVAL;
    memcpy(&clip->root[frame * 3], root_m, 3 * sizeof(double));
    memcpy(&clip->rot[frame * PRIM_JOINT_COUNT * 4], rot, PRIM_JOINT_COUNT * 4 * sizeof(double));
    return 0;
}

/* World rotations and positions of one frame. */
static void
clip_fk(const struct prim_clip *clip, size_t frame, double world_rot[PRIM_JOINT_COUNT][4],
        double pos_m[PRIM_JOINT_COUNT][3])
{
    double trans[PRIM_JOINT_COUNT][3];
    memcpy(trans, clip->offsets, sizeof(trans));
    memcpy(trans[PRIM_JOINT_HIPS], &clip->root[frame * 3], 3 * sizeof(double));
    prim__fk(PRIM_JOINT_COUNT, joint_parents, &trans[0][0],
             &clip->rot[frame * PRIM_JOINT_COUNT * 4], &world_rot[0][0], &pos_m[0][0]);
}

int
prim_clip_point(const struct prim_clip *clip, size_t frame, int joint, const double local_m[3],
                double out_m[3])
{
    if (clip == NULL || frame >= clip->n_frames || joint < 0 || joint >= PRIM_JOINT_COUNT ||
        local_m == NULL || out_m == NULL)
        return PRIM_EINVAL;
    double world_rot[PRIM_JOINT_COUNT][4], pos[PRIM_JOINT_COUNT][3], v[3];
    clip_fk(clip, frame, world_rot, pos);
    prim__quat_rotate(v, world_rot[joint], local_m);
    for (int k = 0; k < 3; k++)
        out_m[k] = pos[joint][k] + v[k];
    return 0;
}

int
prim_clip_positions(const struct prim_clip *clip, size_t frame, double pos_m[PRIM_JOINT_COUNT][3])
{
    if (clip == NULL || frame >= clip->n_frames || pos_m == NULL)
        return PRIM_EINVAL;
    double world_rot[PRIM_JOINT_COUNT][4];
    clip_fk(clip, frame, world_rot, pos_m);
    return 0;
}

int
prim_clip_resample(const struct prim_clip *clip, double fps, struct prim_clip **out)
{
    if (clip == NULL || out == NULL || !(fps >= 1.0 && fps <= 10000.0))
        return PRIM_EINVAL;
    /* The same time span: the last output frame is at or before the last input frame. */
    double span_s = (double)(clip->n_frames - 1) / clip->fps;
    size_t n = (size_t)floor(span_s * fps + 1e-9) + 1;
    struct prim_clip *r = prim__clip_new(n, fps);
    if (r == NULL)
        return PRIM_ENOMEM;
    memcpy(r->offsets, clip->offsets, sizeof(r->offsets));
    memcpy(r->ends, clip->ends, sizeof(r->ends));
    for (size_t i = 0; i < n; i++) {
        double x = (double)i / fps * clip->fps;
        size_t a = (size_t)floor(x);
        if (a >= clip->n_frames - 1)
            a = clip->n_frames > 1 ? clip->n_frames - 2 : 0;
        size_t b = clip->n_frames > 1 ? a + 1 : a;
        double t = x - (double)a;
        if (t < 0.0)
            t = 0.0;
        if (t > 1.0)
            t = 1.0;
        for (int k = 0; k < 3; k++)
            r->root[i * 3 + k] =
                (1.0 - t) * clip->root[a * 3 + k] + t * clip->root[b * 3 + k];
        for (int j = 0; j < PRIM_JOINT_COUNT; j++)
            prim__quat_slerp(&r->rot[(i * PRIM_JOINT_COUNT + j) * 4],
                             &clip->rot[(a * PRIM_JOINT_COUNT + j) * 4],
                             &clip->rot[(b * PRIM_JOINT_COUNT + j) * 4], t);
    }
    *out = r;
    return 0;
}

int
prim__clip_check_frames(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    if (clip == NULL || path == NULL || path[0] == '\0')
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a clip and a file name");
    if (clip->n_frames == 0 || clip->root == NULL || clip->rot == NULL ||
        !(clip->fps >= 1.0 && clip->fps <= 10000.0))
        return prim__error(err, PRIM_EINVAL, path, 0,
                           "expected a clip with frames at 1 to 10000 Hz, found %zu frames at "
                           "%g Hz",
                           clip->n_frames, clip->fps);
    return 0;
}
