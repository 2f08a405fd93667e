/* SPDX-License-Identifier: MIT */
/*
 * gltf.c - the writer of contract clips as glTF 2.0 binary, GLB (prim_clip_save_glb).
 *
 * A GLB file is a 12-byte header (magic "glTF", version 2, total length) and two chunks, each
 * a length, a type and 4-byte aligned data: the JSON document (padded with spaces) and one
 * binary buffer (padded with zeros), all little-endian. What this writer puts in them:
 * - nodes 0..16 are the contract joints in joint order, so a joint's index is its node's and
 *   its skin slot's; each has its rest offset as translation (the hips: the rest position)
 *   and no rotation, as the canonical rest pose has every world rotation the identity;
 * - one skin over the 17 joints, with inverse bind matrices that are therefore pure
 *   translations (minus each joint's rest world position);
 * - node 17, a scene root beside the hips as the validator wants a skinned mesh, holds a
 *   stick figure: a box along each bone, every vertex bound to one joint with weight 1. The
 *   spec lets a skin stand without a mesh, but a loader then has no skeleton object (three.js
 *   makes one only for a skinned mesh) and engines import an empty armature; the mesh is
 *   left out only when no bone is long enough to draw;
 * - one animation: the hips' translation and every joint's rotation, LINEAR, one key a frame
 *   at k / fps seconds. glTF interpolates rotations by slerp; consecutive keys are kept in the
 *   same hemisphere so that each interpolates the short way.
 * The bind (rest) pose stands at the origin with the lowest rest point on the floor, so an
 * importer's rest pose is the T-pose of the contract, not frame 0 of the take.
 * Floats in the buffer are the clip's doubles rounded to float32; the accessors' min and max
 * are those floats, printed with 17 digits so that they read back exactly.
 * Besides the model file (model.c) and the report (report.c) this is the only file of lib/ that
 * speaks JSON; it writes, never reads.
 * Pure function of its inputs apart from the file it writes; any thread.
 */
#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "clip.h"
#include "file.h"
#include "private.h"
#include "quat.h"

#define GLB_MAGIC 0x46546C67u      /* "glTF" */
#define GLB_CHUNK_JSON 0x4E4F534Au /* "JSON" */
#define GLB_CHUNK_BIN 0x004E4942u  /* "BIN\0" */
#define GL_ARRAY_BUFFER 34962
#define GL_ELEMENT_ARRAY_BUFFER 34963
#define GL_UNSIGNED_BYTE 5121
#define GL_UNSIGNED_SHORT 5123
#define GL_FLOAT 5126

#define MAX_BONES (2 * PRIM_JOINT_COUNT) /* parent-child bones plus the leaves' ends */
#define BOX_VERTICES 8
#define BOX_INDICES 36
#define MIN_BONE_M 1e-3 /* shorter bones get no box: it would be degenerate */
#define MAX_VALUE_M 1e5 /* as take.c bounds positions */
#define MIN_QUAT_NORM 1e-6

/* A bone of the stick figure: a box from a to b (rest, world), moved by one joint. */
struct bone {
    double a[3], b[3];
    int joint;
};

/* The JSON under construction and the binary buffer being filled; ok turns false for good
 * at the first allocation that fails. */
struct glb {
    json_t *views, *accessors;
    unsigned char *bin;
    size_t len, cap; /* bytes used and allocated in bin */
    bool ok;
};

static void
put(struct glb *g, json_t *object, const char *key, json_t *value)
{
    if (json_object_set_new(object, key, value) != 0)
        g->ok = false;
}

static void
push(struct glb *g, json_t *array, json_t *value)
{
    if (json_array_append_new(array, value) != 0)
        g->ok = false;
}

/* Appends n little-endian bytes of v; the buffer was sized for everything beforehand. */
static void
put_le(struct glb *g, uint32_t v, int n)
{
    assert(g->len + (size_t)n <= g->cap);
    for (int k = 0; k < n; k++)
        g->bin[g->len++] = (unsigned char)(v >> (8 * k));
}

static void
put_f32(struct glb *g, float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof(u));
    put_le(g, u, 4);
}

static size_t
align4(size_t n)
{
    return (n + 3) & ~(size_t)3;
}

/* Closes the bufferView that began at offset: pads the buffer to 4 bytes, returns its index. */
static size_t
add_view(struct glb *g, size_t offset, int target)
{
    size_t len = g->len - offset;
    while (g->len % 4 != 0)
        put_le(g, 0, 1);
    json_t *view = json_pack("{s:i, s:I, s:I}", "buffer", 0, "byteOffset", (json_int_t)offset,
                             "byteLength", (json_int_t)len);
    if (view != NULL && target != 0)
        put(g, view, "target", json_integer(target));
    push(g, g->views, view);
    return json_array_size(g->views) - 1;
}

static json_t *
float_array(const float *v, int n)
{
    json_t *a = json_array();
    for (int k = 0; k < n && a != NULL; k++)
        if (json_array_append_new(a, json_real((double)v[k])) != 0) {
            json_decref(a);
            return NULL;
        }
    return a;
}

/* An accessor of count elements of type ("SCALAR", "VEC3", ...) at byte offset in view;
 * min and max (n_minmax components) are added when not NULL. Returns its index. */
static size_t
add_accessor(struct glb *g, size_t view, size_t offset, int component, size_t count,
             const char *type, const float *min, const float *max, int n_minmax)
{
    json_t *acc = json_pack("{s:I, s:I, s:i, s:I, s:s}", "bufferView", (json_int_t)view,
                            "byteOffset", (json_int_t)offset, "componentType", component, "count",
                            (json_int_t)count, "type", type);
    if (acc != NULL && min != NULL) {
        put(g, acc, "min", float_array(min, n_minmax));
        put(g, acc, "max", float_array(max, n_minmax));
    }
    push(g, g->accessors, acc);
    return json_array_size(g->accessors) - 1;
}

static bool
finite3(const double v[3], double bound)
{
    for (int k = 0; k < 3; k++)
        if (!isfinite(v[k]) || fabs(v[k]) > bound)
            return false;
    return true;
}

/* What the format cannot hold gets its sentence here: a NaN would make the JSON invalid
 * (jansson refuses it) and a zero quaternion has no rotation to write. */
static int
check_clip(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    int rc = prim__clip_check_frames(clip, path, err);
    if (rc != 0)
        return rc;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        if (!finite3(clip->offsets[j], MAX_VALUE_M) || !finite3(clip->ends[j], MAX_VALUE_M))
            return prim__error(err, PRIM_ENUMERIC, path, 0,
                               "expected finite rest offsets within %g m, found one of joint "
                               "%s that is not",
                               MAX_VALUE_M, prim_joint_name(j));
    for (size_t f = 0; f < clip->n_frames; f++) {
        if (!finite3(&clip->root[f * 3], MAX_VALUE_M))
            return prim__error(err, PRIM_ENUMERIC, path, 0,
                               "expected a finite root position within %g m, found none at "
                               "frame %zu",
                               MAX_VALUE_M, f);
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            const double *q = &clip->rot[(f * PRIM_JOINT_COUNT + (size_t)j) * 4];
            double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
            if (!(n >= MIN_QUAT_NORM && isfinite(n)))
                return prim__error(err, PRIM_ENUMERIC, path, 0,
                                   "expected a finite, nonzero rotation of joint %s at frame %zu, "
                                   "found length %g",
                                   prim_joint_name(j), f, n);
        }
    }
    return 0;
}

/* Rest world positions: the hips at the origin at the height that puts the lowest rest
 * point (an ankle, or a toe's end) on the floor. */
static void
rest_positions(const struct prim_clip *clip, double pos[PRIM_JOINT_COUNT][3])
{
    double lowest = 0.0;
    memset(pos[0], 0, sizeof(pos[0]));
    for (int j = 1; j < PRIM_JOINT_COUNT; j++) {
        int p = prim_joint_parent(j);
        for (int k = 0; k < 3; k++)
            pos[j][k] = pos[p][k] + clip->offsets[j][k];
    }
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        lowest = fmin(lowest, pos[j][1]);
        lowest = fmin(lowest, pos[j][1] + clip->ends[j][1]);
    }
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        pos[j][1] -= lowest;
}

/* The stick figure's bones: parent to child, moved by the parent; a leaf to its end. */
static size_t
list_bones(const struct prim_clip *clip, double rest[PRIM_JOINT_COUNT][3],
           struct bone bones[MAX_BONES])
{
    size_t n = 0;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        int p = prim_joint_parent(j);
        bool leaf = true;
        for (int c = j + 1; c < PRIM_JOINT_COUNT; c++)
            leaf = leaf && prim_joint_parent(c) != j;
        struct bone b[2];
        int nb = 0;
        if (p >= 0) {
            memcpy(b[nb].a, rest[p], sizeof(b[nb].a));
            memcpy(b[nb].b, rest[j], sizeof(b[nb].b));
            b[nb++].joint = p;
        }
        if (leaf) {
            memcpy(b[nb].a, rest[j], sizeof(b[nb].a));
            for (int k = 0; k < 3; k++)
                b[nb].b[k] = rest[j][k] + clip->ends[j][k];
            b[nb++].joint = j;
        }
        for (int i = 0; i < nb; i++) {
            double d[3] = {b[i].b[0] - b[i].a[0], b[i].b[1] - b[i].a[1], b[i].b[2] - b[i].a[2]};
            if (sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) >= MIN_BONE_M)
                bones[n++] = b[i];
        }
    }
    return n;
}

static void
cross(double r[3], const double a[3], const double b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static void
unit(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        v[k] /= n;
}

/* A box around a bone: 8 corners, a square ring at each end, its side a fraction of the
 * bone's length (within limits, so that fingers of data stay visible and the trunk thin). */
static void
box_corners(const struct bone *b, float out[BOX_VERTICES][3])
{
    double d[3] = {b->b[0] - b->a[0], b->b[1] - b->a[1], b->b[2] - b->a[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double half = fmin(0.04, fmax(0.012, 0.12 * len));
    unit(d);
    /* u: perpendicular to the bone, from the axis least along it. */
    double axis[3] = {0.0, 0.0, 0.0}, u[3], v[3];
    int least = 0;
    for (int k = 1; k < 3; k++)
        least = fabs(d[k]) < fabs(d[least]) ? k : least;
    axis[least] = 1.0;
    cross(u, d, axis);
    unit(u);
    cross(v, d, u);
    static const int signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int end = 0; end < 2; end++)
        for (int c = 0; c < 4; c++)
            for (int k = 0; k < 3; k++)
                out[end * 4 + c][k] = (float)((end ? b->b[k] : b->a[k]) +
                                              half * (signs[c][0] * u[k] + signs[c][1] * v[k]));
}

/* The 12 triangles of a box with corners from box_corners, each wound counter-clockwise seen
 * from outside (glTF's front face): a triangle whose normal points inwards is flipped. */
static void
box_triangles(float corners[BOX_VERTICES][3], unsigned short first, unsigned short out[BOX_INDICES])
{
    static const int quads[6][4] = {
        {0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7},
    };
    double centre[3] = {0.0, 0.0, 0.0};
    for (int c = 0; c < BOX_VERTICES; c++)
        for (int k = 0; k < 3; k++)
            centre[k] += (double)corners[c][k] / BOX_VERTICES;
    int n = 0;
    for (int q = 0; q < 6; q++) {
        const int tri[2][3] = {{quads[q][0], quads[q][1], quads[q][2]},
                               {quads[q][0], quads[q][2], quads[q][3]}};
        for (int t = 0; t < 2; t++) {
            double e1[3], e2[3], normal[3], out_dir[3];
            for (int k = 0; k < 3; k++) {
                e1[k] = (double)corners[tri[t][1]][k] - (double)corners[tri[t][0]][k];
                e2[k] = (double)corners[tri[t][2]][k] - (double)corners[tri[t][0]][k];
                out_dir[k] = (double)corners[tri[t][0]][k] - centre[k];
            }
            cross(normal, e1, e2);
            bool inwards =
                normal[0] * out_dir[0] + normal[1] * out_dir[1] + normal[2] * out_dir[2] < 0.0;
            out[n++] = (unsigned short)(first + tri[t][0]);
            out[n++] = (unsigned short)(first + tri[t][inwards ? 2 : 1]);
            out[n++] = (unsigned short)(first + tri[t][inwards ? 1 : 2]);
        }
    }
}

/* The stick figure: its vertex attributes and indices into the buffer, and the mesh's JSON. */
static json_t *
write_mesh(struct glb *g, const struct bone *bones, size_t n_bones)
{
    size_t nv = n_bones * BOX_VERTICES;
    float min[3] = {INFINITY, INFINITY, INFINITY}, max[3] = {-INFINITY, -INFINITY, -INFINITY};
    size_t start = g->len;
    for (size_t i = 0; i < n_bones; i++) {
        float corners[BOX_VERTICES][3];
        box_corners(&bones[i], corners);
        for (int c = 0; c < BOX_VERTICES; c++)
            for (int k = 0; k < 3; k++) {
                put_f32(g, corners[c][k]);
                min[k] = fminf(min[k], corners[c][k]);
                max[k] = fmaxf(max[k], corners[c][k]);
            }
    }
    size_t positions =
        add_accessor(g, add_view(g, start, GL_ARRAY_BUFFER), 0, GL_FLOAT, nv, "VEC3", min, max, 3);
    start = g->len;
    for (size_t i = 0; i < n_bones; i++)
        for (int c = 0; c < BOX_VERTICES; c++)
            put_le(g, (uint32_t)bones[i].joint, 4); /* [joint, 0, 0, 0] as bytes */
    size_t joints = add_accessor(g, add_view(g, start, GL_ARRAY_BUFFER), 0, GL_UNSIGNED_BYTE, nv,
                                 "VEC4", NULL, NULL, 0);
    start = g->len;
    for (size_t v = 0; v < nv; v++)
        for (int k = 0; k < 4; k++)
            put_f32(g, k == 0 ? 1.0f : 0.0f);
    size_t weights = add_accessor(g, add_view(g, start, GL_ARRAY_BUFFER), 0, GL_FLOAT, nv, "VEC4",
                                  NULL, NULL, 0);
    start = g->len;
    for (size_t i = 0; i < n_bones; i++) {
        float corners[BOX_VERTICES][3];
        unsigned short idx[BOX_INDICES];
        box_corners(&bones[i], corners);
        box_triangles(corners, (unsigned short)(i * BOX_VERTICES), idx);
        for (int k = 0; k < BOX_INDICES; k++)
            put_le(g, idx[k], 2);
    }
    size_t indices =
        add_accessor(g, add_view(g, start, GL_ELEMENT_ARRAY_BUFFER), 0, GL_UNSIGNED_SHORT,
                     n_bones * BOX_INDICES, "SCALAR", NULL, NULL, 0);
    return json_pack("[{s:s, s:[{s:{s:I, s:I, s:I}, s:I, s:i, s:i}]}]", "name", "stick figure",
                     "primitives", "attributes", "POSITION", (json_int_t)positions, "JOINTS_0",
                     (json_int_t)joints, "WEIGHTS_0", (json_int_t)weights, "indices",
                     (json_int_t)indices, "material", 0, "mode", 4);
}

/* Joint j's quaternion at frame f, unit, in the hemisphere of prev (NULL at frame 0). */
static void
key_rotation(const struct prim_clip *clip, size_t f, int j, const double *prev, double q[4])
{
    memcpy(q, &clip->rot[(f * PRIM_JOINT_COUNT + (size_t)j) * 4], 4 * sizeof(double));
    prim__quat_normalize(q);
    if (prev != NULL && prim__quat_dot(q, prev) < 0.0)
        for (int k = 0; k < 4; k++)
            q[k] = -q[k];
}

/* The animation's keys into the buffer, and its samplers and channels as JSON (*out, NULL
 * when memory ran out). Returns 0, or PRIM_ERANGE when float32 times cannot tell two frames
 * apart. */
static int
write_animation(struct glb *g, const struct prim_clip *clip, const char *name, json_t **out)
{
    size_t n = clip->n_frames;
    size_t start = g->len;
    float t0 = 0.0f, t1 = 0.0f;
    for (size_t f = 0; f < n; f++) {
        float t = (float)((double)f / clip->fps);
        if (f > 0 && !(t > t1))
            return PRIM_ERANGE;
        put_f32(g, t);
        t1 = t;
    }
    size_t times = add_accessor(g, add_view(g, start, 0), 0, GL_FLOAT, n, "SCALAR", &t0, &t1, 1);
    start = g->len;
    for (size_t f = 0; f < n; f++)
        for (int k = 0; k < 3; k++)
            put_f32(g, (float)clip->root[f * 3 + (size_t)k]);
    size_t root = add_accessor(g, add_view(g, start, 0), 0, GL_FLOAT, n, "VEC3", NULL, NULL, 0);
    start = g->len;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        double prev[4];
        for (size_t f = 0; f < n; f++) {
            double q[4];
            key_rotation(clip, f, j, f > 0 ? prev : NULL, q);
            for (int k = 0; k < 4; k++)
                put_f32(g, (float)q[k]);
            memcpy(prev, q, sizeof(prev));
        }
    }
    size_t rot_view = add_view(g, start, 0);

    json_t *samplers = json_array(), *channels = json_array();
    json_t *anim =
        json_pack("{s:s, s:o, s:o}", "name", name, "channels", channels, "samplers", samplers);
    *out = anim;
    if (anim == NULL) {
        g->ok = false;
        return 0;
    }
    push(g, samplers,
         json_pack("{s:I, s:I, s:s}", "input", (json_int_t)times, "output", (json_int_t)root,
                   "interpolation", "LINEAR"));
    push(
        g, channels,
        json_pack("{s:i, s:{s:i, s:s}}", "sampler", 0, "target", "node", 0, "path", "translation"));
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        size_t acc =
            add_accessor(g, rot_view, (size_t)j * n * 16, GL_FLOAT, n, "VEC4", NULL, NULL, 0);
        push(g, samplers,
             json_pack("{s:I, s:I, s:s}", "input", (json_int_t)times, "output", (json_int_t)acc,
                       "interpolation", "LINEAR"));
        push(g, channels,
             json_pack("{s:i, s:{s:i, s:s}}", "sampler", 1 + j, "target", "node", j, "path",
                       "rotation"));
    }
    return 0;
}

/* The contract joints as nodes 0..16 (translation = rest offset), and the skin's inverse
 * bind matrices (column-major, translation by minus the rest world position). */
static json_t *
write_skeleton(struct glb *g, const struct prim_clip *clip, double rest[PRIM_JOINT_COUNT][3],
               size_t *ibm)
{
    json_t *nodes = json_array();
    *ibm = 0;
    if (nodes == NULL) {
        g->ok = false;
        return json_array();
    }
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        const double *t = j == 0 ? rest[0] : clip->offsets[j];
        json_t *node = json_pack("{s:s, s:[f, f, f]}", "name", prim_joint_name(j), "translation",
                                 t[0] + 0.0, t[1] + 0.0, t[2] + 0.0);
        json_t *children = json_array();
        for (int c = j + 1; c < PRIM_JOINT_COUNT; c++)
            if (prim_joint_parent(c) == j)
                push(g, children, json_integer(c));
        if (node != NULL && json_array_size(children) > 0)
            put(g, node, "children", children);
        else
            json_decref(children);
        push(g, nodes, node);
    }
    size_t start = g->len;
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        for (int col = 0; col < 4; col++)
            for (int row = 0; row < 4; row++)
                put_f32(g, col == 3 && row < 3 ? (float)-rest[j][row] : row == col ? 1.0f : 0.0f);
    *ibm = add_accessor(g, add_view(g, start, 0), 0, GL_FLOAT, PRIM_JOINT_COUNT, "MAT4", NULL, NULL,
                        0);
    return nodes;
}

/* The animation's name: the file's, without folders and a ".glb". */
static void
base_name(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash != NULL ? slash + 1 : path;
    size_t n = strlen(base);
    bool glb = n > 4 && base[n - 4] == '.';
    for (size_t k = 1; k < 4 && glb; k++)
        glb = (base[n - 4 + k] | 0x20) == ".glb"[k]; /* ASCII letters in either case */
    if (glb)
        n -= 4;
    if (n == 0) {
        base = "motion";
        n = strlen(base);
    }
    snprintf(out, size, "%.*s", (int)(n < size ? n : size - 1), base);
}

/* The whole document and buffer; returns 0, PRIM_ENOMEM or PRIM_ERANGE (after err). */
static int
build(const struct prim_clip *clip, const char *path, struct glb *g, char **json_text,
      struct prim_error *err)
{
    double rest[PRIM_JOINT_COUNT][3];
    struct bone bones[MAX_BONES];
    rest_positions(clip, rest);
    size_t n_bones = list_bones(clip, rest, bones);

    /* Everything's size first: one allocation, and no buffer beyond GLB's 32-bit lengths. */
    size_t n = clip->n_frames, nv = n_bones * BOX_VERTICES;
    double bytes = PRIM_JOINT_COUNT * 64.0 + (double)nv * (12 + 4 + 16) +
                   (double)align4(n_bones * BOX_INDICES * 2) + (double)n * 4 + (double)n * 12 +
                   (double)n * PRIM_JOINT_COUNT * 16;
    if (bytes > (double)(UINT32_MAX - (1u << 24))) /* room left for the header and JSON */
        return prim__error(err, PRIM_ERANGE, path, 0,
                           "expected a clip that fits in one GLB file (4 GiB), found %zu frames "
                           "(%.0f MB of keys)",
                           n, bytes / 1e6);
    g->cap = (size_t)bytes;
    g->bin = prim__calloc(1, g->cap);
    g->views = json_array();
    g->accessors = json_array();
    if (g->bin == NULL || g->views == NULL || g->accessors == NULL)
        return PRIM_ENOMEM;

    size_t ibm;
    json_t *nodes = write_skeleton(g, clip, rest, &ibm);
    json_t *joints = json_array(), *roots = json_array();
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        push(g, joints, json_integer(j));
    push(g, roots, json_integer(0));
    json_t *doc =
        json_pack("{s:{s:s, s:s}, s:i, s:[{s:s, s:o}], s:o, s:[{s:s, s:I, s:o, s:i}]}", "asset",
                  "version", "2.0", "generator", "prim", "scene", 0, "scenes", "name", "prim",
                  "nodes", roots, "nodes", nodes, "skins", "name", "skeleton",
                  "inverseBindMatrices", (json_int_t)ibm, "joints", joints, "skeleton", 0);
    if (doc == NULL) {
        g->ok = false;
        return PRIM_ENOMEM;
    }
    if (n_bones > 0) {
        push(g, roots, json_integer(PRIM_JOINT_COUNT));
        push(g, nodes, json_pack("{s:s, s:i, s:i}", "name", "stick figure", "mesh", 0, "skin", 0));
        put(g, doc, "meshes", write_mesh(g, bones, n_bones));
        put(g, doc, "materials",
            json_pack("[{s:s, s:{s:[f, f, f, f], s:f, s:f}}]", "name", "stick figure",
                      "pbrMetallicRoughness", "baseColorFactor", 0.8, 0.8, 0.8, 1.0,
                      "metallicFactor", 0.0, "roughnessFactor", 0.8));
    }
    char name[128];
    base_name(path, name, sizeof(name));
    json_t *anim = NULL;
    if (write_animation(g, clip, name, &anim) != 0) {
        json_decref(doc);
        return prim__error(err, PRIM_ERANGE, path, 0,
                           "expected frame times that float32 can tell apart, found %zu frames at "
                           "%g Hz",
                           n, clip->fps);
    }
    put(g, doc, "animations", json_pack("[o]", anim));
    put(g, doc, "accessors", json_incref(g->accessors));
    put(g, doc, "bufferViews", json_incref(g->views));
    put(g, doc, "buffers", json_pack("[{s:I}]", "byteLength", (json_int_t)g->len));
    assert(!g->ok || g->len == g->cap);
    *json_text = g->ok
                     ? json_dumps(doc, JSON_COMPACT | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17))
                     : NULL;
    json_decref(doc);
    return *json_text != NULL ? 0 : PRIM_ENOMEM;
}

static void
write_u32(FILE *f, uint32_t v)
{
    unsigned char b[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                          (unsigned char)(v >> 24)};
    fwrite(b, 1, 4, f);
}

static void
write_glb(FILE *f, const char *json_text, const struct glb *g)
{
    size_t json_len = strlen(json_text), json_padded = align4(json_len);
    size_t total = 12 + 8 + json_padded + 8 + g->len;
    assert(total <= UINT32_MAX); /* build() left room for the JSON */
    write_u32(f, GLB_MAGIC);
    write_u32(f, 2);
    write_u32(f, (uint32_t)total);
    write_u32(f, (uint32_t)json_padded);
    write_u32(f, GLB_CHUNK_JSON);
    fwrite(json_text, 1, json_len, f);
    for (size_t i = json_len; i < json_padded; i++)
        fputc(' ', f);
    write_u32(f, (uint32_t)g->len);
    write_u32(f, GLB_CHUNK_BIN);
    fwrite(g->bin, 1, g->len, f);
}

/* What write_glb writes, for prim__file_replace. */
struct glb_file {
    const char *json_text;
    const struct glb *g;
};

static void
write_glb_file(FILE *f, const void *ctx)
{
    const struct glb_file *file = ctx;
    write_glb(f, file->json_text, file->g);
}

static int
save_glb(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    int rc = check_clip(clip, path, err);
    if (rc != 0)
        return rc;
    struct glb g = {.ok = true};
    char *json_text = NULL;
    rc = build(clip, path, &g, &json_text, err);
    if (rc == PRIM_ENOMEM)
        rc = prim__error(err, PRIM_ENOMEM, path, 0, "out of memory");
    if (rc != 0)
        goto out;

    struct glb_file file = {json_text, &g};
    rc = prim__file_replace(path, write_glb_file, &file, err);
out:
    free(json_text);
    free(g.bin);
    json_decref(g.views);
    json_decref(g.accessors);
    return rc;
}

int
prim_clip_save_glb(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, save_glb(clip, path, err), path);
}
