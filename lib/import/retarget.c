/* SPDX-License-Identifier: MIT */
/*
 * retarget.c - a take in its source skeleton becomes a clip on the 17 contract joints.
 *
 * For every contract joint j played by source joint s(j), the clip's world rotation is the
 * source's turned into glTF axes, G_j = W G_s(j) W^-1 R_j, so rotations of the source joints
 * that are dropped fold into their kept children. R_j is a fixed per-joint rotation that
 * makes the rest pose canonical (prim.h: spine up, arms out, legs down, feet forward): the
 * shortest rotation from the canonical bone direction to the source's rest bone direction.
 * The hips keep the source root's rest orientation (R = I), which faces +Z after W.
 *
 * Offsets are fitted, not copied: each is the mean over the take of the child's position in
 * its parent's frame (the least-squares fixed offset), the shoulders and hips moved just
 * enough that the limbs reach every wrist and ankle position (fit_offsets). Each frame then
 * swings the bones to aim at the source's joints, with two-bone IK on the limbs, so the kept
 * joints follow the source as closely as a fixed-offset skeleton allows; what remains is
 * mostly the shoulders' own shrug. The root position is the source hips' position, exact.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "clip.h"
#include "kinematics.h"
#include "private.h"
#include "quat.h"
#include "retarget.h"

enum side { SIDE_NONE, SIDE_LEFT, SIDE_RIGHT };

/* Limb spellings after the side is removed, best first, from the skeletons prim knows. */
static const char *const upper_arm_names[] = {"arm", "upperarm", "uparm", "shldr", "humerus",
                                              "shoulder", NULL};
static const char *const forearm_names[] = {"forearm", "lowerarm", "loarm", "elbow", "radius",
                                            NULL};
/* Acclaim skeletons split the forearm into radius and wrist bones; the hand bone then
 * starts at the anatomical wrist. Elsewhere (SMPL) a "wrist" is the wrist and a "hand" the
 * palm beyond it. */
static const char *const hand_names[] = {"wrist", "hand", NULL};
static const char *const acclaim_hand_names[] = {"hand", "wrist", NULL};
static const char *const thigh_names[] = {"upleg", "thigh", "upperleg", "femur", "hip", NULL};
static const char *const shin_names[] = {"leg", "shin", "lowerleg", "loleg", "tibia", "knee",
                                         "calf", NULL};
/* SMPL's "foot" is the toe joint past its "ankle". */
static const char *const foot_names[] = {"ankle", "foot", NULL};

static const char *const *const limb_names[] = {
    upper_arm_names, forearm_names, hand_names, thigh_names, shin_names, foot_names,
};

/* Canonical rest direction of each contract joint's bone (prim.h). */
static const double canonical_dir[PRIM_JOINT_COUNT][3] = {
    {0, 1, 0},  {0, 1, 0},  {0, 1, 0},  {0, 1, 0},  {0, 1, 0},  /* hips .. head */
    {1, 0, 0},  {1, 0, 0},  {1, 0, 0},                          /* left arm */
    {-1, 0, 0}, {-1, 0, 0}, {-1, 0, 0},                         /* right arm */
    {0, -1, 0}, {0, -1, 0}, {0, 0, 1},                          /* left leg */
    {0, -1, 0}, {0, -1, 0}, {0, 0, 1},                          /* right leg */
};

static bool
in_list(const char *part, const char *const *list)
{
    for (; *list; list++)
        if (strcmp(part, *list) == 0)
            return true;
    return false;
}

static bool
is_limb_part(const char *part)
{
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(limb_names); i++)
        if (in_list(part, limb_names[i]))
            return true;
    return false;
}

static bool
starts_with(const char *s, const char *prefix)
{
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

/*
 * Splits a joint name into side and part: "LeftUpLeg" -> left "upleg", "lShldr" -> left
 * "shldr", "mixamorig:RightHand" -> right "hand", "forearm.L" -> left "forearm",
 * "L_Knee" -> left "knee", "Bip01 R Thigh" -> right "thigh". Letters are lower-cased and
 * everything but letters and digits dropped.
 */
static enum side
split_name(const char *name, char *part, size_t size)
{
    const char *base = name;
    for (const char *p = name; *p; p++)
        if (*p == ':' || *p == '|')
            base = p + 1;
    size_t raw_len = strlen(base);
    /* A one-letter side after a separator, as Blender writes it: "forearm.L", "hand_r". */
    enum side suffix_side = SIDE_NONE;
    if (raw_len >= 3 && strchr("._- ", base[raw_len - 2]) != NULL) {
        char c = (char)tolower((unsigned char)base[raw_len - 1]);
        suffix_side = c == 'l' ? SIDE_LEFT : c == 'r' ? SIDE_RIGHT : SIDE_NONE;
        if (suffix_side != SIDE_NONE)
            raw_len -= 2;
    }
    char n[128];
    size_t len = 0;
    for (size_t i = 0; i < raw_len && len + 1 < sizeof(n); i++)
        if (isalnum((unsigned char)base[i]))
            n[len++] = (char)tolower((unsigned char)base[i]);
    n[len] = '\0';
    const char *rest = n;
    if (starts_with(rest, "bip01"))
        rest += 5;
    else if (starts_with(rest, "bip001"))
        rest += 6;
    enum side side = suffix_side;
    size_t rlen = strlen(rest);
    if (side == SIDE_NONE) {
        if (starts_with(rest, "left")) {
            side = SIDE_LEFT;
            rest += 4;
        } else if (starts_with(rest, "right")) {
            side = SIDE_RIGHT;
            rest += 5;
        } else if (rlen > 4 && strcmp(rest + rlen - 4, "left") == 0) {
            side = SIDE_LEFT;
            n[(size_t)(rest - n) + rlen - 4] = '\0';
        } else if (rlen > 5 && strcmp(rest + rlen - 5, "right") == 0) {
            side = SIDE_RIGHT;
            n[(size_t)(rest - n) + rlen - 5] = '\0';
        } else if ((rest[0] == 'l' || rest[0] == 'r') && is_limb_part(rest + 1)) {
            side = rest[0] == 'l' ? SIDE_LEFT : SIDE_RIGHT;
            rest += 1;
        }
    }
    snprintf(part, size, "%s", rest);
    return side;
}

static bool
is_ancestor(const struct prim_take *take, int ancestor, int joint)
{
    for (int j = joint; j >= 0; j = take->joints[j].parent)
        if (j == ancestor)
            return true;
    return false;
}

static int
common_ancestor(const struct prim_take *take, int a, int b)
{
    for (int j = a; j >= 0; j = take->joints[j].parent)
        if (is_ancestor(take, j, b))
            return j;
    return -1;
}

/* The shallowest joint of the given side whose part is names[k], for the first k found. */
static int
find_limb(const struct prim_take *take, enum side side, const char *const *names, int below)
{
    for (; *names; names++) {
        for (size_t j = 0; j < take->n_joints; j++) {
            char part[128];
            if (split_name(take->joints[j].name, part, sizeof(part)) != side)
                continue;
            if (strcmp(part, *names) == 0 && (below < 0 || is_ancestor(take, below, (int)j)) &&
                (int)j != below)
                return (int)j;
        }
    }
    return -1;
}

static int
find_head(const struct prim_take *take, int chest)
{
    for (size_t j = 0; j < take->n_joints; j++) {
        char part[128];
        if (split_name(take->joints[j].name, part, sizeof(part)) == SIDE_NONE &&
            strcmp(part, "head") == 0 && is_ancestor(take, chest, (int)j) && (int)j != chest)
            return (int)j;
    }
    return -1;
}

/* Rest-pose world positions (source units): all rotations identity, translations = offsets. */
static void
rest_positions(const struct prim_take *take, double *pos)
{
    for (size_t j = 0; j < take->n_joints; j++) {
        int p = take->joints[j].parent;
        for (int k = 0; k < 3; k++)
            pos[j * 3 + k] = (p < 0 ? 0.0 : pos[p * 3 + k]) + take->joints[j].offset[k];
    }
}

static double
dist3(const double *a, const double *b)
{
    double d = 0.0;
    for (int k = 0; k < 3; k++)
        d += (a[k] - b[k]) * (a[k] - b[k]);
    return sqrt(d);
}

/* The signed unit axis nearest to v, skipping axis `skip` (or none when skip < 0). */
static void
snap_axis(double out[3], const double v[3], int skip)
{
    int best = -1;
    for (int k = 0; k < 3; k++)
        if (k != skip && (best < 0 || fabs(v[k]) > fabs(v[best])))
            best = k;
    out[0] = out[1] = out[2] = 0.0;
    out[best] = v[best] < 0.0 ? -1.0 : 1.0;
}

static int
axis_of(const double v[3])
{
    return v[0] != 0.0 ? 0 : v[1] != 0.0 ? 1 : 2;
}

/*
 * W from the take: the source's up, the mean over its frames of the head's position above
 * the ankles, and its left, from the reference pose's right hip and shoulder to the left
 * ones; each snapped to an axis, they must become +Y and +X, and forward = left x up
 * becomes +Z. The reference pose is the rest pose when its spine stands along that up;
 * otherwise (ACCAD Male1's rest pose lies along +X, its chest turned half round against its
 * pelvis) the take's most upright frame, so that every joint's canonical frame is where
 * it is in a standing pose of the motion and local rotations stay far from a half turn.
 */
static int
find_facing(const struct prim_take *take, const int *source, const double *rest, double w[4],
            long *reference)
{
    double up[3] = {0, 0, 0}, left[3], u[3], l[3], f[3];
    double *scratch = prim__reallocarray(NULL, take->n_joints, 7 * sizeof(double));
    if (scratch == NULL)
        return PRIM_ENOMEM;
    double *wrot = scratch, *wpos = scratch + take->n_joints * 4;
    size_t step = take->n_frames / 64 + 1;
    for (size_t fr = 0; fr < take->n_frames; fr += step) {
        prim__take_fk(take, fr, wrot, wpos, NULL);
        for (int k = 0; k < 3; k++)
            up[k] += wpos[source[PRIM_JOINT_HEAD] * 3 + k] -
                     0.5 * (wpos[source[PRIM_JOINT_L_ANKLE] * 3 + k] +
                            wpos[source[PRIM_JOINT_R_ANKLE] * 3 + k]);
    }
    /* The rest pose stands if its spine is along the motion's up and its shoulders face the
     * way its thighs do. */
    double spine_n = 0.0, up_n = 0.0, along = 0.0, thighs_n = 0.0, arms_n = 0.0, agree = 0.0;
    for (int k = 0; k < 3; k++) {
        double spine = rest[source[PRIM_JOINT_CHEST] * 3 + k] - rest[source[PRIM_JOINT_HIPS] * 3 + k];
        double thighs = rest[source[PRIM_JOINT_L_HIP] * 3 + k] - rest[source[PRIM_JOINT_R_HIP] * 3 + k];
        double arms = rest[source[PRIM_JOINT_L_SHOULDER] * 3 + k] -
                      rest[source[PRIM_JOINT_R_SHOULDER] * 3 + k];
        spine_n += spine * spine;
        up_n += up[k] * up[k];
        along += spine * up[k];
        thighs_n += thighs * thighs;
        arms_n += arms * arms;
        agree += thighs * arms;
    }
    const double *ref = rest;
    *reference = -1;
    if (!(along > 0.7 * sqrt(spine_n * up_n)) || !(agree > 0.5 * sqrt(thighs_n * arms_n))) {
        double best = -HUGE_VAL;
        for (size_t fr = 0; fr < take->n_frames; fr++) {
            prim__take_fk(take, fr, wrot, wpos, NULL);
            double h = 0.0;
            for (int k = 0; k < 3; k++)
                h += up[k] * (wpos[source[PRIM_JOINT_HEAD] * 3 + k] -
                              0.5 * (wpos[source[PRIM_JOINT_L_ANKLE] * 3 + k] +
                                     wpos[source[PRIM_JOINT_R_ANKLE] * 3 + k]));
            if (h > best) {
                best = h;
                *reference = (long)fr;
            }
        }
        prim__take_fk(take, (size_t)*reference, wrot, wpos, NULL);
        ref = wpos;
    }
    for (int k = 0; k < 3; k++)
        left[k] = ref[source[PRIM_JOINT_L_HIP] * 3 + k] - ref[source[PRIM_JOINT_R_HIP] * 3 + k] +
                  ref[source[PRIM_JOINT_L_SHOULDER] * 3 + k] -
                  ref[source[PRIM_JOINT_R_SHOULDER] * 3 + k];
    free(scratch);
    snap_axis(u, up, -1);
    /* A frame of the motion faces any way: its left exactly, across the up axis. */
    double across = left[0] * u[0] + left[1] * u[1] + left[2] * u[2], norm = 0.0;
    for (int k = 0; k < 3; k++) {
        l[k] = left[k] - across * u[k];
        norm += l[k] * l[k];
    }
    if (*reference < 0 || !(norm > 1e-12))
        snap_axis(l, left, axis_of(u));
    else
        for (int k = 0; k < 3; k++)
            l[k] /= sqrt(norm);
    f[0] = l[1] * u[2] - l[2] * u[1];
    f[1] = l[2] * u[0] - l[0] * u[2];
    f[2] = l[0] * u[1] - l[1] * u[0];
    const double m[3][3] = {{l[0], l[1], l[2]}, {u[0], u[1], u[2]}, {f[0], f[1], f[2]}};
    prim__quat_from_matrix(w, m);
    return 0;
}

int
prim__retarget_map_build(const struct prim_take *take, struct prim__retarget_map *map,
                         struct prim_error *err)
{
    static const struct {
        int joint;
        enum side side;
        int names; /* index into limb_names */
        int below; /* contract joint it must descend from, or -1 */
        const char *example;
    } limbs[] = {
        {PRIM_JOINT_L_SHOULDER, SIDE_LEFT, 0, -1, "LeftArm, lShldr or lhumerus"},
        {PRIM_JOINT_L_ELBOW, SIDE_LEFT, 1, PRIM_JOINT_L_SHOULDER, "LeftForeArm or lradius"},
        {PRIM_JOINT_L_WRIST, SIDE_LEFT, 2, PRIM_JOINT_L_ELBOW, "LeftHand or lhand"},
        {PRIM_JOINT_R_SHOULDER, SIDE_RIGHT, 0, -1, "RightArm, rShldr or rhumerus"},
        {PRIM_JOINT_R_ELBOW, SIDE_RIGHT, 1, PRIM_JOINT_R_SHOULDER, "RightForeArm or rradius"},
        {PRIM_JOINT_R_WRIST, SIDE_RIGHT, 2, PRIM_JOINT_R_ELBOW, "RightHand or rhand"},
        {PRIM_JOINT_L_HIP, SIDE_LEFT, 3, -1, "LeftUpLeg, lThigh or lfemur"},
        {PRIM_JOINT_L_KNEE, SIDE_LEFT, 4, PRIM_JOINT_L_HIP, "LeftLeg, lShin or ltibia"},
        {PRIM_JOINT_L_ANKLE, SIDE_LEFT, 5, PRIM_JOINT_L_KNEE, "LeftFoot or lfoot"},
        {PRIM_JOINT_R_HIP, SIDE_RIGHT, 3, -1, "RightUpLeg, rThigh or rfemur"},
        {PRIM_JOINT_R_KNEE, SIDE_RIGHT, 4, PRIM_JOINT_R_HIP, "RightLeg, rShin or rtibia"},
        {PRIM_JOINT_R_ANKLE, SIDE_RIGHT, 5, PRIM_JOINT_R_KNEE, "RightFoot or rfoot"},
    };
    const char *path = take->path;
    int src[PRIM_JOINT_COUNT];
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        src[j] = -1;
    for (size_t i = 0; i < PRIM_ARRAY_SIZE(limbs); i++) {
        int below = limbs[i].below < 0 ? -1 : src[limbs[i].below];
        const char *const *names = limb_names[limbs[i].names];
        char part[128];
        if (names == hand_names && below >= 0 &&
            split_name(take->joints[below].name, part, sizeof(part)) != SIDE_NONE &&
            strcmp(part, "radius") == 0)
            names = acclaim_hand_names;
        int j = find_limb(take, limbs[i].side, names, below);
        if (j < 0)
            return prim__error(err, PRIM_EFORMAT, path, 0,
                               "no source joint for contract joint \"%s\": expected one named "
                               "like %s",
                               prim_joint_name(limbs[i].joint), limbs[i].example);
        src[limbs[i].joint] = j;
    }
    int hips = common_ancestor(take, src[PRIM_JOINT_L_HIP], src[PRIM_JOINT_R_HIP]);
    int chest = common_ancestor(take, src[PRIM_JOINT_L_SHOULDER], src[PRIM_JOINT_R_SHOULDER]);
    if (hips < 0 || chest < 0 || chest == hips || !is_ancestor(take, hips, chest))
        return prim__error(err, PRIM_EFORMAT, path, 0,
                           "expected the arms to branch from a chest joint above the hips "
                           "(where the legs branch)");
    int head = find_head(take, chest);
    if (head < 0)
        return prim__error(err, PRIM_EFORMAT, path, 0,
                           "no source joint for contract joint \"head\": expected a joint "
                           "named Head above the chest");
    int neck = head;
    while (take->joints[neck].parent != chest)
        neck = take->joints[neck].parent;
    if (neck == head)
        return prim__error(err, PRIM_EFORMAT, path, 0,
                           "no source joint for contract joint \"neck\": expected a joint "
                           "between \"%s\" and \"%s\"",
                           take->joints[chest].name, take->joints[head].name);

    double *rest = prim__reallocarray(NULL, take->n_joints, 3 * sizeof(double));
    if (rest == NULL)
        return PRIM_ENOMEM;
    rest_positions(take, rest);
    /*
     * Spine: the hips' child towards the chest. Its position is then rigid on the hips, and
     * aiming it at the chest absorbs whatever the source has in between.
     */
    int spine = chest;
    while (spine >= 0 && take->joints[spine].parent != hips)
        spine = take->joints[spine].parent;
    if (spine == chest)
        spine = -1;
    if (spine < 0) {
        free(rest);
        return prim__error(err, PRIM_EFORMAT, path, 0,
                           "no source joint for contract joint \"spine\": expected a joint "
                           "between \"%s\" and \"%s\"",
                           take->joints[hips].name, take->joints[chest].name);
    }
    src[PRIM_JOINT_HIPS] = hips;
    src[PRIM_JOINT_SPINE] = spine;
    src[PRIM_JOINT_CHEST] = chest;
    src[PRIM_JOINT_NECK] = neck;
    src[PRIM_JOINT_HEAD] = head;
    memcpy(map->source, src, sizeof(src));
    int rc = find_facing(take, src, rest, map->facing, &map->reference);
    free(rest);
    return rc;
}

/* The far end of joint j's bone at rest: its End Site, else its farthest descendant point. */
static void
bone_end(const struct prim_take *take, const double *rest, const double *rest_rot, int j,
         double end[3])
{
    const struct prim__take_joint *jt = &take->joints[j];
    double best = 0.0, e[3] = {0, 0, 0};
    if (jt->has_end)
        prim__quat_rotate(e, &rest_rot[j * 4], jt->end);
    for (int k = 0; k < 3; k++)
        end[k] = rest[j * 3 + k] + e[k];
    if (jt->has_end)
        return;
    for (size_t d = (size_t)j + 1; d < take->n_joints; d++) {
        if (!is_ancestor(take, j, (int)d))
            continue;
        double p[3], ed[3] = {0, 0, 0};
        if (take->joints[d].has_end)
            prim__quat_rotate(ed, &rest_rot[d * 4], take->joints[d].end);
        for (int k = 0; k < 3; k++)
            p[k] = rest[d * 3 + k] + ed[k];
        double dd = dist3(p, &rest[j * 3]);
        if (dd > best) {
            best = dd;
            memcpy(end, p, sizeof(p));
        }
    }
}

/* The contract joint each non-leaf joint's bone points at. */
static const int primary_child[PRIM_JOINT_COUNT] = {
    [PRIM_JOINT_HIPS] = PRIM_JOINT_SPINE,
    [PRIM_JOINT_SPINE] = PRIM_JOINT_CHEST,
    [PRIM_JOINT_CHEST] = PRIM_JOINT_NECK,
    [PRIM_JOINT_NECK] = PRIM_JOINT_HEAD,
    [PRIM_JOINT_L_SHOULDER] = PRIM_JOINT_L_ELBOW,
    [PRIM_JOINT_L_ELBOW] = PRIM_JOINT_L_WRIST,
    [PRIM_JOINT_R_SHOULDER] = PRIM_JOINT_R_ELBOW,
    [PRIM_JOINT_R_ELBOW] = PRIM_JOINT_R_WRIST,
    [PRIM_JOINT_L_HIP] = PRIM_JOINT_L_KNEE,
    [PRIM_JOINT_L_KNEE] = PRIM_JOINT_L_ANKLE,
    [PRIM_JOINT_R_HIP] = PRIM_JOINT_R_KNEE,
    [PRIM_JOINT_R_KNEE] = PRIM_JOINT_R_ANKLE,
};

static bool
is_leaf(int j)
{
    return j == PRIM_JOINT_HEAD || j == PRIM_JOINT_L_WRIST || j == PRIM_JOINT_R_WRIST ||
           j == PRIM_JOINT_L_ANKLE || j == PRIM_JOINT_R_ANKLE;
}

/*
 * R_j for every contract joint, and the leaf joints' bone ends in the clip's frame (metres).
 * A bone points at its primary child; the head and the wrists continue the neck and the
 * forearm (their own End Sites differ too much between skeletons); the ankles point at the
 * toe.
 */
static void
rest_alignment(const struct prim_take *take, const struct prim__retarget_map *map,
               const double *rest, const double *rest_rot, double align[PRIM_JOINT_COUNT][4],
               double ends[PRIM_JOINT_COUNT][3])
{
    const int *s = map->source;
    memset(ends, 0, sizeof(double) * PRIM_JOINT_COUNT * 3);
    prim__quat_identity(align[PRIM_JOINT_HIPS]);
    for (int j = 1; j < PRIM_JOINT_COUNT; j++) {
        double d[3], dw[3], end[3] = {0.0, 0.0, 0.0}; /* the leaves' bone ends */
        const double *at = &rest[s[j] * 3];
        if (is_leaf(j))
            bone_end(take, rest, rest_rot, s[j], end);
        for (int k = 0; k < 3; k++) {
            if (j == PRIM_JOINT_L_ANKLE || j == PRIM_JOINT_R_ANKLE)
                d[k] = end[k] - at[k];
            else if (is_leaf(j))
                d[k] = at[k] - rest[s[prim_joint_parent(j)] * 3 + k];
            else
                d[k] = rest[s[primary_child[j]] * 3 + k] - at[k];
        }
        prim__quat_rotate(dw, map->facing, d);
        if (sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2]) < 1e-9)
            prim__quat_identity(align[j]);
        else
            prim__quat_from_to(align[j], canonical_dir[j], dw);
        if (is_leaf(j)) {
            double e[3], ew[3], inv[4];
            for (int k = 0; k < 3; k++)
                e[k] = (end[k] - at[k]) * take->unit_m;
            prim__quat_rotate(ew, map->facing, e);
            prim__quat_conj(inv, align[j]);
            prim__quat_rotate(ends[j], inv, ew);
        }
    }
}

void
prim__retarget_source_positions(const struct prim_take *take,
                                const struct prim__retarget_map *map, size_t frame,
                                double *scratch, double pos_m[PRIM_JOINT_COUNT][3])
{
    double *wrot = scratch, *wpos = scratch + take->n_joints * 4;
    prim__take_fk(take, frame, wrot, wpos, NULL);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
        double p[3];
        for (int k = 0; k < 3; k++)
            p[k] = wpos[map->source[j] * 3 + k] * take->unit_m;
        prim__quat_rotate(pos_m[j], map->facing, p);
    }
}

static double
norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/*
 * Two-bone IK for a limb whose root joint sits at s on the fixed-offset skeleton, with bone
 * lengths l1, l2: where to put the middle joint so that the end lands on the source's end
 * joint at t, bending in the plane of the source's middle joint e. Out of reach, the limb
 * points straight at t.
 */
static void
limb_middle(double out[3], const double s[3], const double e[3], const double t[3], double l1,
            double l2)
{
    double st[3], se[3], u[3], v[3];
    for (int k = 0; k < 3; k++) {
        st[k] = t[k] - s[k];
        se[k] = e[k] - s[k];
    }
    double d = norm3(st);
    if (d < 1e-9) {
        for (int k = 0; k < 3; k++)
            out[k] = e[k];
        return;
    }
    for (int k = 0; k < 3; k++)
        u[k] = st[k] / d;
    d = fmin(fmax(d, fabs(l1 - l2)), l1 + l2);
    double a = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
    double h = sqrt(fmax(0.0, l1 * l1 - a * a));
    double along = se[0] * u[0] + se[1] * u[1] + se[2] * u[2];
    for (int k = 0; k < 3; k++)
        v[k] = se[k] - along * u[k];
    double nv = norm3(v);
    for (int k = 0; k < 3; k++)
        out[k] = s[k] + a * u[k] + (nv > 1e-9 ? h * v[k] / nv : 0.0);
}

/*
 * Fixed offsets from the points seen[f][j], the child's position in its parent's frame at
 * frame f: the mean (the least-squares fit), except that a shoulder or hip is then moved
 * just far enough that its limb can reach every position the source's wrist or ankle takes
 * relative to the chest or hips (alternating projections onto the balls of radius
 * upper + lower bone length around them). Otherwise a shrug with the arm raised, which no
 * fixed skeleton can show, would leave the hand short of where the source has it.
 */
static void
fit_offsets(double offsets[PRIM_JOINT_COUNT][3], double (*seen)[PRIM_JOINT_COUNT][3],
            double (*reach)[4][3], size_t n)
{
    static const int limb_roots[4] = {PRIM_JOINT_L_SHOULDER, PRIM_JOINT_R_SHOULDER,
                                      PRIM_JOINT_L_HIP, PRIM_JOINT_R_HIP};
    for (int j = 1; j < PRIM_JOINT_COUNT; j++) {
        double sum[3] = {0, 0, 0};
        for (size_t f = 0; f < n; f++)
            for (int k = 0; k < 3; k++)
                sum[k] += seen[f][j][k];
        for (int k = 0; k < 3; k++)
            offsets[j][k] = sum[k] / (double)n;
    }
    for (int l = 0; l < 4; l++) {
        int root = limb_roots[l], mid = primary_child[root], end = primary_child[mid];
        double len = norm3(offsets[mid]) + norm3(offsets[end]);
        double *s = offsets[root];
        for (int iter = 0; iter < 200; iter++) {
            size_t worst = 0;
            double over = 0.0;
            for (size_t f = 0; f < n; f++) {
                double d = dist3(reach[f][l], s) - len;
                if (d > over) {
                    over = d;
                    worst = f;
                }
            }
            if (over < 1e-6)
                break;
            double d = dist3(reach[worst][l], s);
            for (int k = 0; k < 3; k++)
                s[k] += (reach[worst][l][k] - s[k]) * over / d;
        }
    }
}

/*
 * Swings each non-leaf joint below the hips so that its bone points from where the joint is
 * on the fixed-offset skeleton to where its child should be: the source's child for the
 * trunk and the elbows and knees; for the shoulders and hips the middle joint of a two-bone
 * IK that puts the wrist or ankle on the source's. Parents first, so each joint is placed by
 * its already corrected parent. Twist is untouched; the swing absorbs what the dropped
 * joints moved (a collar bone's shrug, a split spine's bend).
 */
static void
aim_bones(const struct prim_clip *clip, double g[PRIM_JOINT_COUNT][4],
          double src[PRIM_JOINT_COUNT][3], const double root[3])
{
    double pos[PRIM_JOINT_COUNT][3];
    memcpy(pos[PRIM_JOINT_HIPS], root, sizeof(pos[0]));
    for (int j = 1; j < PRIM_JOINT_COUNT; j++) {
        double d[3];
        int a = prim_joint_parent(j);
        prim__quat_rotate(d, g[a], clip->offsets[j]);
        for (int k = 0; k < 3; k++)
            pos[j][k] = pos[a][k] + d[k];
        if (is_leaf(j))
            continue;
        int c = primary_child[j];
        double have[3], want[3], target[3], swing[4];
        if (j == PRIM_JOINT_L_SHOULDER || j == PRIM_JOINT_R_SHOULDER || j == PRIM_JOINT_L_HIP ||
            j == PRIM_JOINT_R_HIP) {
            int e = primary_child[c];
            limb_middle(target, pos[j], src[c], src[e], norm3(clip->offsets[c]),
                        norm3(clip->offsets[e]));
        } else {
            memcpy(target, src[c], sizeof(target));
        }
        prim__quat_rotate(have, g[j], clip->offsets[c]);
        for (int k = 0; k < 3; k++)
            want[k] = target[k] - pos[j][k];
        prim__quat_from_to(swing, have, want);
        prim__quat_mul(g[j], swing, g[j]);
    }
}

static int
clip_from_take(const struct prim_take *take, struct prim_clip **out, struct prim_error *err)
{
    if (take == NULL || out == NULL)
        return prim__error(err, PRIM_EINVAL, NULL, 0, "expected a take and a place for the clip");
    struct prim__retarget_map map;
    int rc = prim__retarget_map_build(take, &map, err);
    if (rc != 0)
        return rc;
    size_t n = take->n_joints, nf = take->n_frames;
    struct prim_clip *clip = prim__clip_new(nf, take->fps);
    double *scratch = prim__reallocarray(NULL, n, 14 * sizeof(double));
    double(*src)[PRIM_JOINT_COUNT][3] = prim__reallocarray(NULL, nf, sizeof(*src));
    double(*seen)[PRIM_JOINT_COUNT][3] = prim__reallocarray(NULL, nf, sizeof(*seen));
    double(*reach)[4][3] = prim__reallocarray(NULL, nf, sizeof(*reach));
    if (clip == NULL || scratch == NULL || src == NULL || seen == NULL || reach == NULL) {
        rc = PRIM_ENOMEM;
        goto out;
    }
    /* The reference pose: positions and world rotations of the source joints (see
     * find_facing). Every frame's rotations are taken relative to it. */
    double *wrot = scratch, *wpos = scratch + n * 4, *rest = scratch + n * 7;
    double *rest_rot = scratch + n * 10;
    if (map.reference < 0) {
        rest_positions(take, rest);
        for (size_t j = 0; j < n; j++)
            prim__quat_identity(&rest_rot[j * 4]);
    } else {
        prim__take_fk(take, (size_t)map.reference, rest_rot, rest, NULL);
    }
    double align[PRIM_JOINT_COUNT][4];
    rest_alignment(take, &map, rest, rest_rot, align, clip->ends);
    for (int j = 0; j < PRIM_JOINT_COUNT; j++)
        snprintf(clip->source[j], sizeof(clip->source[j]), "%s", take->joints[map.source[j]].name);

    /*
     * Pass 1: the folded world rotations G_j = W G_s(j) W^-1 R_j and the source positions
     * in glTF axes, and what fit_offsets() needs.
     */
    double winv[4];
    prim__quat_conj(winv, map.facing);
    for (size_t f = 0; f < nf; f++) {
        prim__take_fk(take, f, wrot, wpos, NULL);
        double(*g)[4] = (double(*)[4])&clip->rot[f * PRIM_JOINT_COUNT * 4];
        double(*p)[3] = src[f];
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            int s = map.source[j];
            double q[4], ps[3], inv[4];
            prim__quat_conj(inv, &rest_rot[s * 4]);
            prim__quat_mul(q, &wrot[s * 4], inv);
            prim__quat_mul(q, map.facing, q);
            prim__quat_mul(q, q, winv);
            prim__quat_mul(g[j], q, align[j]);
            for (int k = 0; k < 3; k++)
                ps[k] = wpos[s * 3 + k] * take->unit_m;
            prim__quat_rotate(p[j], map.facing, ps);
        }
        memcpy(&clip->root[f * 3], p[PRIM_JOINT_HIPS], sizeof(p[0]));
        for (int j = 1; j < PRIM_JOINT_COUNT; j++) {
            int a = prim_joint_parent(j);
            double d[3], inv[4], local[3];
            for (int k = 0; k < 3; k++)
                d[k] = p[j][k] - p[a][k];
            prim__quat_conj(inv, g[a]);
            prim__quat_rotate(local, inv, d);
            memcpy(seen[f][j], local, sizeof(local));
        }
        static const int limb_ends[4] = {PRIM_JOINT_L_WRIST, PRIM_JOINT_R_WRIST,
                                         PRIM_JOINT_L_ANKLE, PRIM_JOINT_R_ANKLE};
        for (int l = 0; l < 4; l++) {
            int a = prim_joint_parent(prim_joint_parent(prim_joint_parent(limb_ends[l])));
            double d[3], inv[4];
            for (int k = 0; k < 3; k++)
                d[k] = p[limb_ends[l]][k] - p[a][k];
            prim__quat_conj(inv, g[a]);
            prim__quat_rotate(reach[f][l], inv, d);
        }
    }
    fit_offsets(clip->offsets, seen, reach, nf);

    /* Pass 2: aim the bones, then world to local (children first, so parents are still
     * world), with each quaternion's sign continuous from frame to frame. */
    for (size_t f = 0; f < nf; f++) {
        double(*g)[4] = (double(*)[4])&clip->rot[f * PRIM_JOINT_COUNT * 4];
        aim_bones(clip, g, src[f], &clip->root[f * 3]);
        for (int j = PRIM_JOINT_COUNT - 1; j >= 1; j--) {
            double inv[4];
            prim__quat_conj(inv, g[prim_joint_parent(j)]);
            prim__quat_mul(g[j], inv, g[j]);
        }
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            prim__quat_normalize(g[j]);
            const double *prev = f > 0 ? &clip->rot[((f - 1) * PRIM_JOINT_COUNT + j) * 4] : NULL;
            if ((prev && prim__quat_dot(prev, g[j]) < 0.0) || (!prev && g[j][3] < 0.0))
                for (int k = 0; k < 4; k++)
                    g[j][k] = -g[j][k];
        }
    }
    *out = clip;
    clip = NULL;
out:
    free(reach);
    free(seen);
    free(src);
    free(scratch);
    prim_clip_free(clip);
    return rc;
}

int
prim_clip_from_take(const struct prim_take *take, struct prim_clip **out, struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, clip_from_take(take, out, err), NULL);
}

int
prim_clip_fit_error(const struct prim_clip *clip, const struct prim_take *take,
                    double err_m[PRIM_JOINT_COUNT])
{
    if (clip == NULL || take == NULL || err_m == NULL || clip->n_frames != take->n_frames)
        return PRIM_EINVAL;
    struct prim__retarget_map map;
    if (prim__retarget_map_build(take, &map, NULL) != 0)
        return PRIM_EINVAL;
    double *scratch = prim__reallocarray(NULL, take->n_joints, 7 * sizeof(double));
    if (scratch == NULL)
        return PRIM_ENOMEM;
    double worst[PRIM_JOINT_COUNT] = {0};
    for (size_t f = 0; f < clip->n_frames; f++) {
        double want[PRIM_JOINT_COUNT][3], got[PRIM_JOINT_COUNT][3];
        prim__retarget_source_positions(take, &map, f, scratch, want);
        prim_clip_positions(clip, f, got);
        for (int j = 1; j < PRIM_JOINT_COUNT; j++) {
            double d = 0.0;
            for (int k = 0; k < 3; k++) {
                double e = (got[j][k] - got[0][k]) - (want[j][k] - want[0][k]);
                d += e * e;
            }
            if (sqrt(d) > worst[j])
                worst[j] = sqrt(d);
        }
    }
    free(scratch);
    memcpy(err_m, worst, sizeof(worst));
    return 0;
}
