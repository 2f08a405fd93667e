/* SPDX-License-Identifier: MIT */
/*
 * test-gltf.c - the glTF binary writer (lib/import/gltf.c, prim_clip_save_glb), read back here by
 * the letter of the GLB container and the glTF 2.0 JSON: the header and chunks, the joint
 * nodes and their hierarchy, inverse bind matrices that undo the rest pose exactly, the
 * animation's keys equal to the clip's (rotations up to sign and float32 rounding, kept in
 * one hemisphere), accessors inside their views with exact min and max, a stick figure
 * wound outwards; and every rejection with its sentence. The independent readers (the
 * Khronos validator, three.js, Blender) are tests/interop's.
 */
#include <jansson.h>
#include <sys/stat.h>
#include <unistd.h>

#include "clip.h"
#include "clip-fixture.h"
#include "harness.h"
#include "prim.h"
#include "private.h"
#include "quat.h"

struct glb_file {
    unsigned char *data;
    size_t len;
    json_t *doc;
    const unsigned char *bin;
    size_t bin_len;
};

static uint32_t
le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static float
f32(const unsigned char *p)
{
    uint32_t u = le32(p);
    float f;
    memcpy(&f, &u, sizeof(f));
    return f;
}

/* Reads and checks the container; a failure ends the test. */
static void
glb_read(const char *path, struct glb_file *g)
{
    char *text;
    ASSERT_EQ(prim__file_read(path, &text, &g->len, NULL), 0);
    g->data = (unsigned char *)text;
    ASSERT(g->len >= 28);
    ASSERT_EQ(le32(g->data), 0x46546C67u); /* "glTF" */
    ASSERT_EQ(le32(g->data + 4), 2);
    ASSERT_EQ(le32(g->data + 8), g->len);
    uint32_t json_len = le32(g->data + 12);
    ASSERT_EQ(le32(g->data + 16), 0x4E4F534Au); /* "JSON" */
    ASSERT_EQ(json_len % 4, 0);
    ASSERT(20 + (size_t)json_len + 8 <= g->len);
    const unsigned char *bin = g->data + 20 + json_len;
    g->bin_len = le32(bin);
    ASSERT_EQ(le32(bin + 4), 0x004E4942u); /* "BIN\0" */
    ASSERT_EQ(g->bin_len % 4, 0);
    ASSERT_EQ(20 + (size_t)json_len + 8 + g->bin_len, g->len);
    g->bin = bin + 8;
    json_error_t jerr;
    g->doc = json_loadb(text + 20, json_len, 0, &jerr);
    if (g->doc == NULL)
        FAIL("%s: JSON chunk: %s at %d", path, jerr.text, jerr.position);
    ASSERT_STR_EQ(json_string_value(json_object_get(json_object_get(g->doc, "asset"), "version")),
                  "2.0");
    json_t *buffers = json_object_get(g->doc, "buffers");
    ASSERT_EQ(json_array_size(buffers), 1);
    ASSERT_EQ(json_integer_value(json_object_get(json_array_get(buffers, 0), "byteLength")),
              g->bin_len);
}

static void
glb_free(struct glb_file *g)
{
    json_decref(g->doc);
    free(g->data);
}

static size_t
get_size(json_t *o, const char *key)
{
    json_t *v = json_object_get(o, key);
    ASSERT(v == NULL || json_is_integer(v));
    return v != NULL ? (size_t)json_integer_value(v) : 0;
}

static int
components(const char *type)
{
    static const struct {
        const char *name;
        int n;
    } types[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(types); i++)
        if (strcmp(type, types[i].name) == 0)
            return types[i].n;
    FAIL("accessor type %s", type);
}

/* Accessor i: its first byte, element count, components and component size, checked to lie
 * within its view and the view within the buffer, aligned as the spec requires. */
static const unsigned char *
accessor(const struct glb_file *g, size_t i, size_t *count, int *n_comp, size_t *comp_size)
{
    json_t *acc = json_array_get(json_object_get(g->doc, "accessors"), i);
    ASSERT(acc != NULL);
    json_t *view =
        json_array_get(json_object_get(g->doc, "bufferViews"), get_size(acc, "bufferView"));
    ASSERT(view != NULL);
    int type = (int)get_size(acc, "componentType");
    *comp_size = type == 5126 ? 4 : type == 5123 ? 2 : type == 5121 ? 1 : 0;
    ASSERT(*comp_size > 0);
    *n_comp = components(json_string_value(json_object_get(acc, "type")));
    *count = get_size(acc, "count");
    size_t view_off = get_size(view, "byteOffset"), view_len = get_size(view, "byteLength");
    size_t off = get_size(acc, "byteOffset");
    ASSERT(view_off + view_len <= g->bin_len);
    ASSERT_EQ((view_off + off) % *comp_size, 0);
    ASSERT(off + *count * (size_t)*n_comp * *comp_size <= view_len);
    ASSERT(get_size(view, "byteStride") == 0);
    return g->bin + view_off + off;
}

/* Accessor i as floats (a new array of *count elements), each of n_comp components (its type:
 * 1 a SCALAR, 3 a VEC3, 16 a MAT4). */
static float *
floats(const struct glb_file *g, size_t i, int n_comp, size_t *count)
{
    size_t size;
    int got_comp;
    const unsigned char *p = accessor(g, i, count, &got_comp, &size);
    ASSERT_EQ(size, 4);
    ASSERT_EQ(got_comp, n_comp);
    size_t n = *count * (size_t)n_comp;
    float *v = malloc(n * sizeof(*v));
    ASSERT(v != NULL);
    for (size_t k = 0; k < n; k++)
        v[k] = f32(p + 4 * k);
    /* Declared bounds, where present, are the data's exactly. */
    json_t *acc = json_array_get(json_object_get(g->doc, "accessors"), i);
    json_t *min = json_object_get(acc, "min"), *max = json_object_get(acc, "max");
    if (min != NULL) {
        for (int c = 0; c < n_comp; c++) {
            float lo = INFINITY, hi = -INFINITY;
            for (size_t e = 0; e < *count; e++) {
                lo = fminf(lo, v[e * (size_t)n_comp + (size_t)c]);
                hi = fmaxf(hi, v[e * (size_t)n_comp + (size_t)c]);
            }
            ASSERT(json_real_value(json_array_get(min, (size_t)c)) == (double)lo);
            ASSERT(json_real_value(json_array_get(max, (size_t)c)) == (double)hi);
        }
    }
    return v;
}

/* The synthetic clip (clip-fixture.h), its rotations scaled; deterministic. */
static struct prim_clip *
make_clip(size_t n_frames, double fps)
{
    struct prim_clip *clip = prim_test_synthetic_clip(n_frames, fps);
    for (size_t f = 0; f < n_frames; f++)
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            double *q = &clip->rot[(f * PRIM_JOINT_COUNT + (size_t)j) * 4];
            /* Not unit, and every other frame of the other sign: the writer normalizes, and
             * keeps neighbouring keys in one hemisphere. */
            for (int k = 0; k < 4; k++)
                q[k] *= (f % 2 ? -3.0 : 0.5);
        }
    return clip;
}

static double
rest_y_of_lowest(const struct prim_clip *clip)
{
    double pos[PRIM_JOINT_COUNT][3] = {{0}}, lowest = 0.0;
    for (int j = 1; j < PRIM_JOINT_COUNT; j++)
        for (int k = 0; k < 3; k++)
            pos[j][k] = pos[prim_joint_parent(j)][k] + clip->offsets[j][k];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        lowest = fmin(lowest, fmin(pos[j][1], pos[j][1] + clip->ends[j][1]));
    return lowest;
}

static void
check_skeleton(const struct glb_file *g, const struct prim_clip *clip)
{
    json_t *nodes = json_object_get(g->doc, "nodes");
    double rest[PRIM_JOINT_COUNT][3];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        json_t *node = json_array_get(nodes, (size_t)j);
        ASSERT_STR_EQ(json_string_value(json_object_get(node, "name")), prim_joint_name(j));
        ASSERT(json_object_get(node, "rotation") == NULL);
        json_t *t = json_object_get(node, "translation");
        for (int k = 0; k < 3; k++) {
            double v = json_real_value(json_array_get(t, (size_t)k));
            if (j > 0) {
                ASSERT_NEAR(v, clip->offsets[j][k], 0);
                rest[j][k] = rest[prim_joint_parent(j)][k] + v;
            } else {
                /* The bind pose stands at the origin, its lowest point on the floor. */
                ASSERT_NEAR(v, k == 1 ? -rest_y_of_lowest(clip) : 0.0, 1e-12);
                rest[0][k] = v;
            }
        }
        /* Children: exactly the joints whose parent it is. */
        json_t *children = json_object_get(node, "children");
        size_t n = 0;
        for (int c = 0; c < PRIM_JOINT_COUNT; c++)
            if (prim_joint_parent(c) == j)
                ASSERT_EQ(json_integer_value(json_array_get(children, n++)), c);
        ASSERT_EQ(json_array_size(children), n);
    }
    json_t *scene = json_array_get(json_object_get(g->doc, "scenes"), get_size(g->doc, "scene"));
    ASSERT_EQ(json_integer_value(json_array_get(json_object_get(scene, "nodes"), 0)), 0);

    json_t *skin = json_array_get(json_object_get(g->doc, "skins"), 0);
    ASSERT_EQ(json_array_size(json_object_get(g->doc, "skins")), 1);
    json_t *joints = json_object_get(skin, "joints");
    ASSERT_EQ(json_array_size(joints), PRIM_JOINT_COUNT);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        ASSERT_EQ(json_integer_value(json_array_get(joints, (size_t)j)), j);
    size_t count;
    float *ibm = floats(g, get_size(skin, "inverseBindMatrices"), 16, &count);
    ASSERT_EQ(count, PRIM_JOINT_COUNT);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        const float *m = &ibm[16 * j]; /* column-major */
        for (int col = 0; col < 4; col++)
            for (int row = 0; row < 4; row++) {
                double want = col == 3 && row < 3 ? -rest[j][row] : row == col ? 1.0 : 0.0;
                ASSERT_NEAR((double)m[4 * col + row], want, 1e-6);
            }
    }
    free(ibm);
}

static void
check_animation(const struct glb_file *g, const struct prim_clip *clip, const char *name)
{
    json_t *anims = json_object_get(g->doc, "animations");
    ASSERT_EQ(json_array_size(anims), 1);
    json_t *anim = json_array_get(anims, 0);
    ASSERT_STR_EQ(json_string_value(json_object_get(anim, "name")), name);
    json_t *channels = json_object_get(anim, "channels"),
           *samplers = json_object_get(anim, "samplers");
    ASSERT_EQ(json_array_size(channels), 1 + PRIM_JOINT_COUNT);
    size_t n = clip->n_frames;
    bool rotated[PRIM_JOINT_COUNT] = {false}, moved = false;
    for (size_t c = 0; c < json_array_size(channels); c++) {
        json_t *ch = json_array_get(channels, c);
        json_t *target = json_object_get(ch, "target");
        int node = (int)get_size(target, "node");
        const char *path = json_string_value(json_object_get(target, "path"));
        json_t *sampler = json_array_get(samplers, get_size(ch, "sampler"));
        ASSERT_STR_EQ(json_string_value(json_object_get(sampler, "interpolation")), "LINEAR");
        size_t count;
        float *t = floats(g, get_size(sampler, "input"), 1, &count);
        ASSERT_EQ(count, n);
        for (size_t f = 0; f < n; f++) {
            ASSERT_NEAR((double)t[f], (double)f / clip->fps, 1e-6 * (1.0 + (double)f / clip->fps));
            ASSERT(f == 0 || t[f] > t[f - 1]);
        }
        free(t);
        bool translation = strcmp(path, "translation") == 0;
        if (!translation)
            ASSERT_STR_EQ(path, "rotation");
        float *v = floats(g, get_size(sampler, "output"), translation ? 3 : 4, &count);
        ASSERT_EQ(count, n);
        if (translation) {
            ASSERT_EQ(node, 0);
            ASSERT(!moved);
            moved = true;
            for (size_t k = 0; k < 3 * n; k++)
                ASSERT_NEAR((double)v[k], clip->root[k], 1e-6 * (1.0 + fabs(clip->root[k])));
        } else {
            ASSERT(node >= 0 && node < PRIM_JOINT_COUNT && !rotated[node]);
            rotated[node] = true;
            for (size_t f = 0; f < n; f++) {
                double q[4], got[4];
                memcpy(q, &clip->rot[(f * PRIM_JOINT_COUNT + (size_t)node) * 4], sizeof(q));
                prim__quat_normalize(q);
                for (int k = 0; k < 4; k++)
                    got[k] = (double)v[4 * f + (size_t)k];
                ASSERT_NEAR(sqrt(prim__quat_dot(got, got)), 1.0, 1e-6);
                ASSERT_NEAR(fabs(prim__quat_dot(got, q)), 1.0, 1e-6);
                if (f > 0) {
                    double prev[4];
                    for (int k = 0; k < 4; k++)
                        prev[k] = (double)v[4 * (f - 1) + (size_t)k];
                    ASSERT(prim__quat_dot(got, prev) >= 0.0);
                }
            }
        }
        free(v);
    }
    ASSERT(moved);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        ASSERT(rotated[j]);
}

/* The stick figure: one skinned mesh node at the scene's root, each box's 8 vertices on one
 * joint with weight 1, its 12 triangles wound counter-clockwise seen from outside. */
static void
check_mesh(const struct glb_file *g)
{
    json_t *nodes = json_object_get(g->doc, "nodes");
    ASSERT_EQ(json_array_size(nodes), PRIM_JOINT_COUNT + 1);
    json_t *body = json_array_get(nodes, PRIM_JOINT_COUNT);
    ASSERT_EQ(get_size(body, "mesh"), 0);
    ASSERT_EQ(get_size(body, "skin"), 0);
    ASSERT(json_object_get(body, "translation") == NULL);
    json_t *scene = json_array_get(json_object_get(g->doc, "scenes"), 0);
    ASSERT_EQ(json_integer_value(json_array_get(json_object_get(scene, "nodes"), 1)),
              PRIM_JOINT_COUNT);
    json_t *prim = json_array_get(
        json_object_get(json_array_get(json_object_get(g->doc, "meshes"), 0), "primitives"), 0);
    json_t *attrs = json_object_get(prim, "attributes");
    size_t nv, count, size;
    int n_comp;
    float *pos = floats(g, get_size(attrs, "POSITION"), 3, &nv);
    ASSERT(nv > 0 && nv % 8 == 0);
    const unsigned char *joints = accessor(g, get_size(attrs, "JOINTS_0"), &count, &n_comp, &size);
    ASSERT_EQ(count, nv);
    ASSERT_EQ(size, 1);
    float *w = floats(g, get_size(attrs, "WEIGHTS_0"), 4, &count);
    ASSERT_EQ(count, nv);
    for (size_t v = 0; v < nv; v++) {
        ASSERT(joints[4 * v] < PRIM_JOINT_COUNT);
        ASSERT_EQ(joints[4 * v], joints[4 * (v / 8 * 8)]);
        ASSERT(w[4 * v] == 1.0f && w[4 * v + 1] == 0.0f && w[4 * v + 2] == 0.0f &&
               w[4 * v + 3] == 0.0f);
    }
    const unsigned char *idx = accessor(g, get_size(prim, "indices"), &count, &n_comp, &size);
    ASSERT_EQ(size, 2);
    ASSERT_EQ(count, nv / 8 * 36);
    for (size_t t = 0; t < count / 3; t++) {
        size_t box = t / 12, c[3];
        for (int k = 0; k < 3; k++) {
            c[k] = (size_t)idx[2 * (3 * t + (size_t)k)] | (size_t)idx[2 * (3 * t + (size_t)k) + 1]
                                                              << 8;
            ASSERT(c[k] / 8 == box);
        }
        double centre[3] = {0, 0, 0}, e1[3], e2[3], out[3];
        for (size_t v = box * 8; v < box * 8 + 8; v++)
            for (int k = 0; k < 3; k++)
                centre[k] += (double)pos[3 * v + (size_t)k] / 8.0;
        for (int k = 0; k < 3; k++) {
            e1[k] = (double)pos[3 * c[1] + (size_t)k] - (double)pos[3 * c[0] + (size_t)k];
            e2[k] = (double)pos[3 * c[2] + (size_t)k] - (double)pos[3 * c[0] + (size_t)k];
            out[k] = (double)pos[3 * c[0] + (size_t)k] - centre[k];
        }
        double normal[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                            e1[0] * e2[1] - e1[1] * e2[0]};
        ASSERT(normal[0] * out[0] + normal[1] * out[1] + normal[2] * out[2] > 0.0);
    }
    free(pos);
    free(w);
}

/* A test's file: NAME in a temporary folder of its own, both removed at the end. */
struct scratch {
    char dir[PRIM_TEST_PATH_MAX];
    char path[PRIM_TEST_PATH_MAX + 64];
};

static void
scratch_begin(struct scratch *s, const char *name)
{
    prim_test_temp_dir(s->dir, "gltf");
    snprintf(s->path, sizeof(s->path), "%s/%s", s->dir, name);
}

static void
scratch_end(struct scratch *s)
{
    remove(s->path);
    ASSERT_EQ(rmdir(s->dir), 0);
}

/* clip saved to path and read back into g: its skeleton, and its animation named name. */
static void
save_and_check(const struct prim_clip *clip, const char *path, const char *name, struct glb_file *g)
{
    struct prim_error err = {0};
    if (prim_clip_save_glb(clip, path, &err) != 0)
        FAIL("%s: %s", err.path, err.text);
    glb_read(path, g);
    check_skeleton(g, clip);
    check_animation(g, clip, name);
}

static void
test_round_trip(void)
{
    struct scratch s;
    scratch_begin(&s, "walk.glb");
    char tmp[PRIM_TEST_PATH_MAX + 128];
    snprintf(tmp, sizeof(tmp), "%s.tmp", s.path);
    const double rates[] = {30.0, 120.0, 29.97};
    for (size_t r = 0; r < PRIM_ARRAY_SIZE(rates); r++) {
        struct prim_clip *clip = make_clip(r == 0 ? 1 : 50, rates[r]);
        struct glb_file g;
        save_and_check(clip, s.path, "walk", &g);
        ASSERT(access(tmp, F_OK) != 0);
        check_mesh(&g);
        glb_free(&g);
        remove(s.path);
        prim_clip_free(clip);
    }
    scratch_end(&s);
}

/* A skeleton with no bone long enough to draw: the skin stands alone, without a mesh. */
static void
test_no_mesh(void)
{
    struct scratch s;
    scratch_begin(&s, "Point.gLb");
    struct prim_clip *clip = make_clip(3, 60.0);
    memset(clip->offsets, 0, sizeof(clip->offsets));
    memset(clip->ends, 0, sizeof(clip->ends));
    struct glb_file g;
    save_and_check(clip, s.path, "Point", &g);
    ASSERT_EQ(json_array_size(json_object_get(g.doc, "nodes")), PRIM_JOINT_COUNT);
    ASSERT(json_object_get(g.doc, "meshes") == NULL);
    glb_free(&g);
    prim_clip_free(clip);
    scratch_end(&s);
}

static void
test_rejections(void)
{
    struct scratch s;
    scratch_begin(&s, "bad.glb");
    const char *dir = s.dir, *path = s.path;
    struct prim_clip *clip = make_clip(10, 60.0);
    struct prim_error err = {0};

    ASSERT_EQ(prim_clip_save_glb(NULL, path, &err), PRIM_EINVAL);
    ASSERT(strstr(err.text, "expected a clip and a file name") != NULL);
    ASSERT_EQ(prim_clip_save_glb(clip, NULL, NULL), PRIM_EINVAL);
    ASSERT_EQ(prim_clip_save_glb(clip, "", &err), PRIM_EINVAL);
    clip->fps = 0.0;
    memset(&err, 0, sizeof(err));
    ASSERT_EQ(prim_clip_save_glb(clip, path, &err), PRIM_EINVAL);
    ASSERT_STR_EQ(err.path, path);
    ASSERT(strstr(err.text, "1 to 10000 Hz, found 10 frames at 0 Hz") != NULL);
    clip->fps = 60.0;

    double *q = &clip->rot[(3 * PRIM_JOINT_COUNT + PRIM_JOINT_R_ELBOW) * 4];
    double saved = q[2];
    q[2] = (double)NAN;
    ASSERT_EQ(prim_clip_save_glb(clip, path, &err), PRIM_ENUMERIC);
    ASSERT(strstr(err.text, "rotation of joint r_elbow at frame 3") != NULL);
    q[2] = saved;
    double zero[4] = {0, 0, 0, 0}, keep[4];
    memcpy(keep, q, sizeof(keep));
    memcpy(q, zero, sizeof(zero));
    ASSERT_EQ(prim_clip_save_glb(clip, path, &err), PRIM_ENUMERIC);
    ASSERT(strstr(err.text, "found length 0") != NULL);
    memcpy(q, keep, sizeof(keep));
    clip->root[7 * 3 + 1] = HUGE_VAL;
    ASSERT_EQ(prim_clip_save_glb(clip, path, &err), PRIM_ENUMERIC);
    ASSERT(strstr(err.text, "root position within 100000 m, found none at frame 7") != NULL);
    clip->root[7 * 3 + 1] = 1.0;
    clip->offsets[PRIM_JOINT_L_KNEE][0] = (double)NAN;
    ASSERT_EQ(prim_clip_save_glb(clip, path, &err), PRIM_ENUMERIC);
    ASSERT(strstr(err.text, "joint l_knee") != NULL);
    clip->offsets[PRIM_JOINT_L_KNEE][0] = 0.0;
    ASSERT(access(path, F_OK) != 0);

    /* A folder that does not exist, and a directory in the way of the rename: EIO, nothing
     * left behind. */
    char missing[PRIM_TEST_PATH_MAX + 64], tmp[PRIM_TEST_PATH_MAX + 128];
    snprintf(missing, sizeof(missing), "%s/no/such/dir/walk.glb", dir);
    ASSERT_EQ(prim_clip_save_glb(clip, missing, &err), PRIM_EIO);
    ASSERT_STR_EQ(err.path, missing);
    ASSERT(strstr(err.text, "walk.glb.tmp") != NULL);
    char blocked[PRIM_TEST_PATH_MAX + 64], inner[PRIM_TEST_PATH_MAX + 128];
    snprintf(blocked, sizeof(blocked), "%s/blocked.glb", dir);
    ASSERT_EQ(mkdir(blocked, 0700), 0);
    snprintf(inner, sizeof(inner), "%s/x", blocked);
    FILE *fp = fopen(inner, "w");
    ASSERT(fp != NULL);
    fclose(fp);
    ASSERT_EQ(prim_clip_save_glb(clip, blocked, &err), PRIM_EIO);
    ASSERT(strstr(err.text, "cannot rename into place") != NULL);
    snprintf(tmp, sizeof(tmp), "%s.tmp", blocked);
    ASSERT(access(tmp, F_OK) != 0);
    remove(inner);
    remove(blocked);
    prim_clip_free(clip);
    scratch_end(&s);
}

int
main(void)
{
    RUN(test_round_trip);
    RUN(test_no_mesh);
    RUN(test_rejections);
    return 0;
}
