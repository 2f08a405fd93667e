/* SPDX-License-Identifier: MIT */
/*
 * acclaim.c - the Acclaim ASF/AMC importer: an ASF skeleton and an AMC motion become one
 * struct prim_take (format "amc", see take.h).
 *
 * Mapping. Every ASF bone becomes one take joint placed at the bone's start (the end of its
 * parent bone), after a joint "root" for the ASF root; joints are ordered by a preorder walk
 * of :hierarchy from root, children in the order :hierarchy lists them, whatever the order
 * of :bonedata. A bone's offset is its parent bone's direction * length (zero under the
 * root); its end is its own direction * length. Acclaim gives each bone an axis frame C,
 * from its `axis` angles about X, Y and Z composed in the `axis` order with the first letter
 * applied first (XYZ: C = Rz Ry Rx on column vectors), and rotates it by M, built the same
 * way from the AMC values of its dofs. Its local rotation in the take's rest-is-identity
 * convention is L = C M C^-1, as in the CMU/Acclaim viewers, where a bone's frame is
 * G_parent C_parent^-1 C M. The root is a bone whose C comes from `orientation` in the
 * root's `axis` order; its M is composed in the order the root's `order` line lists RX RY
 * RZ (the Acclaim definition calls that line the "order of transformation for root", Vicon
 * the "sequence in which root rotations are calculated"). Its AMC TX TY TZ are absolute
 * positions; a component without one keeps the ASF `position`, which is the root offset.
 *
 * Conventions chosen where the format is silent or loose:
 * - length unit: `:units length L` means 1 unit = (1/L) inch (the CMU/Acclaim reading),
 *   so unit_m = 0.0254 / L, units "asf-unit"; without it L = 1 (1 unit = 1 inch). The ASF
 *   `angle` (deg, the default, or rad) holds for the ASF and for the AMC unless the AMC
 *   says :DEGREES or :RADIANS.
 * - fps: an AMC has no frame time. A trailing "_<digits>" of the AMC file name's stem,
 *   without leading zero and 1..10000, is the rate (HDM_bd_grabHighR_001_120.amc is 120 Hz);
 *   otherwise 120 Hz, the Acclaim/Vicon default.
 * - frames are numbered from 0 or 1 and must run on without gaps; every bone with dofs
 *   must appear exactly once in every frame (a missing bone is an error, never identity);
 *   bones without dofs may appear with no values or not at all.
 * - bone dofs tx ty tz and l (translation, stretch) are rejected: the public data never
 *   uses them and readers disagree on their frame. Limits are parsed and ignored.
 * - sections may come in any order except that :hierarchy must follow :bonedata; unknown
 *   sections and unknown keys inside a bone are skipped.
 * - absurd values are PRIM_ERANGE: angles beyond 1e5 degrees, bones over 100 m, root
 *   positions over 100 km, more than 1023 bones (PRIM__TAKE_MAX_JOINTS with the root).
 * Every rejection names the file at fault (ASF or AMC) and the line in err. Pure: no
 * globals, any thread; the texts are borrowed and need not be NUL-terminated.
 */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lexer.h"
#include "private.h"
#include "quat.h"
#include "take.h"

#define INCH_M 0.0254
#define DEFAULT_FPS 120.0
/* Euler angles beyond this are not motion but a broken file. */
#define MAX_ANGLE_DEG 1e5
/* As in take.c: root positions beyond 100 km, bones longer than 100 m are absurd. */
#define MAX_POSITION_M 1e5
#define MAX_LENGTH_M 100.0
/* :units length L: 1 unit = 1/L inch; outside this range no skeleton is plausible. */
#define MIN_UNITS_LENGTH 1e-4
#define MAX_UNITS_LENGTH 1e4
#define MAX_DIRECTION 1e6
#define MAX_BONES (PRIM__TAKE_MAX_JOINTS - 1)
#define MAX_FRAME_DIGITS 9
#define QUOTE 64

#define NO_PARENT (-2)

/* Degrees of freedom; an axis is d % 3 and d >= DOF_TX is a translation. */
enum dof { DOF_RX, DOF_RY, DOF_RZ, DOF_TX, DOF_TY, DOF_TZ };

static const char *const dof_names[] = {"rx", "ry", "rz", "tx", "ty", "tz"};
static const char *const root_dof_names[] = {"RX", "RY", "RZ", "TX", "TY", "TZ"};

/* bones[0] is the ASF root; the others are :bonedata's, in file order. */
struct bone {
    struct prim__token name; /* borrowed from the ASF text */
    long line;               /* of its "begin", or of :root */
    double dir[3];           /* unit vector in world space, or zero */
    double length;           /* ASF units, >= 0 */
    double c[4], c_inv[4];   /* the axis frame C and C^-1 */
    char axis_order[3];      /* 'X', 'Y', 'Z': how C is composed, first applied first */
    char rot_order[3];       /* the same for M: the axis order, for the root the order line */
    int n_dof;
    unsigned char dof[6]; /* enum dof, in the order the AMC lists the values */
    int parent;           /* bone index; -1 for the root, NO_PARENT until :hierarchy */
    long parent_line;     /* the :hierarchy line that gave it its parent */
    int first_child, last_child, next_sibling; /* -1 terminated, :hierarchy order */
    int joint;                                 /* take joint index, -1 until ordered */
};

struct asf {
    const char *name;    /* file label for errors */
    double units_length; /* L of :units length */
    double angle_rad;    /* radians per ASF angle unit */
    double root_pos[3];  /* ASF units */
    struct bone *bones;
    size_t n_bones, cap;
    bool seen_root, seen_bonedata, seen_hierarchy;
};

/* ---- tokens --------------------------------------------------------------------------- */

static bool
starts_with(struct prim__token t, char c)
{
    return t.len > 0 && t.s[0] == c;
}

static bool
is_digits(struct prim__token t)
{
    if (t.len == 0)
        return false;
    for (size_t i = 0; i < t.len; i++)
        if (!isdigit((unsigned char)t.s[i]))
            return false;
    return true;
}

static bool
same_name(struct prim__token a, struct prim__token b)
{
    return a.len == b.len && memcmp(a.s, b.s, a.len) == 0;
}

/* The first token of the next line that is not a comment; len 0 at end of input. */
static struct prim__token
line_first(struct prim__lexer *lx)
{
    for (;;) {
        struct prim__token t = prim__lexer_next(lx);
        if (!starts_with(t, '#'))
            return t;
        prim__lexer_skip_line(lx);
    }
}

/* The next token on the current line, with a trailing '#' comment read as the line's end. */
static struct prim__token
on_line(struct prim__lexer *lx)
{
    struct prim__token t = prim__lexer_next_on_line(lx);
    if (starts_with(t, '#')) {
        prim__lexer_skip_line(lx);
        t.len = 0;
    }
    return t;
}

static int
expect_eol(struct prim__lexer *lx, const char *file, const char *after, struct prim_error *err)
{
    struct prim__token t = on_line(lx);
    if (t.len == 0)
        return 0;
    char q[QUOTE];
    return prim__error(err, PRIM_EFORMAT, file, t.line, "unexpected \"%s\" after %s",
                       prim__token_quote(t, q, sizeof(q)), after);
}

static int
number_on_line(struct prim__lexer *lx, const char *file, const char *what, double *v,
               struct prim_error *err)
{
    struct prim__token t = on_line(lx);
    char q[QUOTE];
    if (t.len == 0)
        return prim__error(err, PRIM_EFORMAT, file, t.line,
                           "expected %s, found the end of the line", what);
    int rc = prim__token_double(t, v);
    if (rc == PRIM_ENUMERIC)
        return prim__error(err, rc, file, t.line, "%s \"%s\" is not a finite number", what,
                           prim__token_quote(t, q, sizeof(q)));
    if (rc != 0)
        return prim__error(err, rc, file, t.line, "expected %s, found \"%s\"", what,
                           prim__token_quote(t, q, sizeof(q)));
    return 0;
}

/* An axis order token ("XYZ", "zyx", ...) into order[]; false unless a permutation of XYZ. */
static bool
parse_order(struct prim__token t, char order[3])
{
    if (t.len != 3)
        return false;
    bool seen[3] = {false, false, false};
    for (int k = 0; k < 3; k++) {
        char c = (char)toupper((unsigned char)t.s[k]);
        if (c < 'X' || c > 'Z' || seen[c - 'X'])
            return false;
        seen[c - 'X'] = true;
        order[k] = c;
    }
    return true;
}

/*
 * The rotation by angles_rad[axis] about each axis, composed in `order` with order[0]
 * applied first: R(order[2]) R(order[1]) R(order[0]) on column vectors.
 */
static void
compose(double q[4], const char order[3], const double angles_rad[3])
{
    char rev[3] = {order[2], order[1], order[0]};
    double a[3];
    for (int k = 0; k < 3; k++)
        a[k] = angles_rad[rev[k] - 'X'];
    bool ok = prim__quat_from_euler(q, rev, a);
    assert(ok);
    (void)ok;
    prim__quat_normalize(q);
}

static void
set_frame(struct bone *b, const double angles_rad[3])
{
    compose(b->c, b->axis_order, angles_rad);
    prim__quat_conj(b->c_inv, b->c);
}

/* ---- ASF ------------------------------------------------------------------------------ */

static int
find_bone(const struct asf *a, struct prim__token name)
{
    for (size_t i = 0; i < a->n_bones; i++)
        if (same_name(a->bones[i].name, name))
            return (int)i;
    return -1;
}

static struct bone *
add_bone(struct asf *a)
{
    if (a->n_bones == a->cap) {
        size_t cap = a->cap ? a->cap * 2 : 32;
        struct bone *grown = prim__reallocarray(a->bones, cap, sizeof(*grown));
        if (grown == NULL)
            return NULL;
        a->bones = grown;
        a->cap = cap;
    }
    struct bone *b = &a->bones[a->n_bones++];
    memset(b, 0, sizeof(*b));
    memcpy(b->axis_order, "XYZ", 3);
    memcpy(b->rot_order, "XYZ", 3);
    prim__quat_identity(b->c);
    prim__quat_identity(b->c_inv);
    b->parent = NO_PARENT;
    b->first_child = b->last_child = b->next_sibling = -1;
    b->joint = -1;
    return b;
}

/* Skips lines up to the next one that starts a section (a token beginning with ':'). */
static struct prim__token
skip_section(struct prim__lexer *lx)
{
    for (;;) {
        prim__lexer_skip_line(lx);
        struct prim__token t = line_first(lx);
        if (t.len == 0 || starts_with(t, ':'))
            return t;
    }
}

static int
parse_version(struct asf *a, struct prim__lexer *lx, struct prim_error *err)
{
    double v;
    int rc = number_on_line(lx, a->name, "a version number after :version", &v, err);
    if (rc != 0)
        return rc;
    if (!(v >= 1.0 && v < 2.0))
        return prim__error(err, PRIM_EVERSION, a->name, lx->line,
                           "ASF version %g is not supported, expected 1.x", v);
    return expect_eol(lx, a->name, "the version", err);
}

/* :units: "mass M", "length L", "angle deg|rad", one or several a line. */
static int
parse_units(struct asf *a, struct prim__lexer *lx, struct prim__token *next, struct prim_error *err)
{
    char q[QUOTE];
    for (;;) {
        struct prim__token key = on_line(lx);
        if (key.len == 0) {
            key = line_first(lx);
            if (key.len == 0 || starts_with(key, ':')) {
                *next = key;
                return 0;
            }
        }
        int rc;
        double v;
        if (prim__token_is_ci(key, "length")) {
            rc = number_on_line(lx, a->name, "a number after \"length\"", &v, err);
            if (rc != 0)
                return rc;
            if (!(v >= MIN_UNITS_LENGTH && v <= MAX_UNITS_LENGTH))
                return prim__error(err, PRIM_ERANGE, a->name, key.line,
                                   "length unit %g is outside %g to %g (1 unit is 1/length inch)",
                                   v, MIN_UNITS_LENGTH, MAX_UNITS_LENGTH);
            a->units_length = v;
        } else if (prim__token_is_ci(key, "mass")) {
            rc = number_on_line(lx, a->name, "a number after \"mass\"", &v, err);
            if (rc != 0)
                return rc;
        } else if (prim__token_is_ci(key, "angle")) {
            struct prim__token u = on_line(lx);
            if (prim__token_is_ci(u, "deg") || prim__token_is_ci(u, "degree") ||
                prim__token_is_ci(u, "degrees"))
                a->angle_rad = PRIM_DEG;
            else if (prim__token_is_ci(u, "rad") || prim__token_is_ci(u, "radian") ||
                     prim__token_is_ci(u, "radians"))
                a->angle_rad = 1.0;
            else
                return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                                   "expected \"deg\" or \"rad\" after \"angle\", found \"%s\"",
                                   prim__token_quote(u, q, sizeof(q)));
        } else {
            /* Other unit keys (some exporters write "time") say nothing we use. */
            prim__lexer_skip_line(lx);
        }
    }
}

/* The dof names of a "dof" or root "order" line into b->dof. */
static int
parse_dofs(struct asf *a, struct prim__lexer *lx, struct bone *b, bool root, long line,
           struct prim_error *err)
{
    char q[QUOTE];
    const char *bname = root ? "root" : prim__token_quote(b->name, q, sizeof(q));
    char nq[QUOTE];
    if (b->n_dof > 0)
        return prim__error(err, PRIM_EFORMAT, a->name, line, "bone \"%s\" has a second %s line",
                           bname, root ? "order" : "dof");
    for (;;) {
        struct prim__token t = on_line(lx);
        if (t.len == 0)
            break;
        int d = -1;
        for (int k = 0; k < 6; k++)
            if (prim__token_is_ci(t, dof_names[k]))
                d = k;
        if (d < 0 && !root && prim__token_is_ci(t, "l"))
            d = 6;
        if (d < 0)
            return prim__error(
                err, PRIM_EFORMAT, a->name, line,
                "expected a degree of freedom such as %s for bone \"%s\", found \"%s\"",
                root ? "TX or RZ" : "rx", bname, prim__token_quote(t, nq, sizeof(nq)));
        if (!root && d >= DOF_TX)
            return prim__error(err, PRIM_EFORMAT, a->name, line,
                               "bone \"%s\" has the dof \"%s\"; translation and length dofs (tx ty "
                               "tz l) are supported only on the root",
                               bname, prim__token_quote(t, nq, sizeof(nq)));
        for (int k = 0; k < b->n_dof; k++)
            if (b->dof[k] == d)
                return prim__error(err, PRIM_EFORMAT, a->name, line,
                                   "bone \"%s\" lists the dof \"%s\" twice", bname,
                                   prim__token_quote(t, nq, sizeof(nq)));
        b->dof[b->n_dof++] = (unsigned char)d;
    }
    if (b->n_dof == 0)
        return prim__error(err, PRIM_EFORMAT, a->name, line,
                           "expected degrees of freedom for bone \"%s\", found none", bname);
    return 0;
}

static int
parse_triple(struct asf *a, struct prim__lexer *lx, const char *what, double v[3],
             struct prim_error *err)
{
    for (int k = 0; k < 3; k++) {
        int rc = number_on_line(lx, a->name, what, &v[k], err);
        if (rc != 0)
            return rc;
    }
    return 0;
}

static int
check_angles(struct asf *a, long line, const char *what, const double v[3], struct prim_error *err)
{
    for (int k = 0; k < 3; k++)
        if (fabs(v[k] * a->angle_rad) > MAX_ANGLE_DEG * PRIM_DEG)
            return prim__error(err, PRIM_ERANGE, a->name, line, "%s angle %g is beyond %g degrees",
                               what, v[k], MAX_ANGLE_DEG);
    return 0;
}

static int
parse_root(struct asf *a, struct prim__lexer *lx, struct prim__token *next, struct prim_error *err)
{
    struct bone *r = &a->bones[0];
    double orient[3] = {0.0, 0.0, 0.0};
    char q[QUOTE];
    int rc;
    for (;;) {
        struct prim__token key = line_first(lx);
        if (key.len == 0 || starts_with(key, ':')) {
            *next = key;
            break;
        }
        if (prim__token_is_ci(key, "order")) {
            rc = parse_dofs(a, lx, r, true, key.line, err);
        } else if (prim__token_is_ci(key, "axis")) {
            struct prim__token t = on_line(lx);
            if (!parse_order(t, r->axis_order))
                return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                                   "expected a root axis order such as XYZ, found \"%s\"",
                                   prim__token_quote(t, q, sizeof(q)));
            rc = expect_eol(lx, a->name, "the root axis order", err);
        } else if (prim__token_is_ci(key, "position")) {
            rc = parse_triple(a, lx, "a root position coordinate", a->root_pos, err);
            for (int k = 0; rc == 0 && k < 3; k++)
                if (fabs(a->root_pos[k]) * INCH_M / a->units_length > MAX_POSITION_M)
                    rc = prim__error(err, PRIM_ERANGE, a->name, key.line,
                                     "root position %g is beyond %g m", a->root_pos[k],
                                     MAX_POSITION_M);
            if (rc == 0)
                rc = expect_eol(lx, a->name, "the root position", err);
        } else if (prim__token_is_ci(key, "orientation")) {
            rc = parse_triple(a, lx, "a root orientation angle", orient, err);
            if (rc == 0)
                rc = check_angles(a, key.line, "root orientation", orient, err);
            if (rc == 0)
                rc = expect_eol(lx, a->name, "the root orientation", err);
        } else {
            return prim__error(
                err, PRIM_EFORMAT, a->name, key.line,
                "expected order, axis, position or orientation in :root, found \"%s\"",
                prim__token_quote(key, q, sizeof(q)));
        }
        if (rc != 0)
            return rc;
    }
    /*
     * The root's rotations follow the order line ("order of transformation for root" in the
     * Acclaim definition; "sequence in which root rotations are calculated" in Vicon's
     * notes), first listed applied first; axes it leaves out have angle 0 and go last.
     */
    int n = 0;
    for (int k = 0; k < r->n_dof; k++)
        if (r->dof[k] < DOF_TX)
            r->rot_order[n++] = (char)('X' + r->dof[k]);
    for (int axis = 0; axis < 3; axis++)
        if (memchr(r->rot_order, 'X' + axis, (size_t)n) == NULL)
            r->rot_order[n++] = (char)('X' + axis);
    assert(n == 3);
    for (int k = 0; k < 3; k++)
        orient[k] *= a->angle_rad;
    set_frame(r, orient);
    return 0;
}

/* limits (lo hi) (lo hi) ...: any number of parenthesised pairs over any number of lines. */
static int
skip_limits(struct asf *a, struct prim__lexer *lx, long line, struct prim_error *err)
{
    int depth = 0;
    for (;;) {
        struct prim__lexer save = *lx;
        struct prim__token t = prim__lexer_next(lx);
        if (depth == 0 && !starts_with(t, '(')) {
            *lx = save;
            return 0;
        }
        if (t.len == 0 || prim__token_is(t, "end") || starts_with(t, ':'))
            return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                               "the limits of line %ld are not closed by ')'", line);
        if (starts_with(t, '#')) {
            prim__lexer_skip_line(lx);
            continue;
        }
        for (size_t i = 0; i < t.len; i++) {
            if (t.s[i] == '(')
                depth++;
            else if (t.s[i] == ')')
                depth--;
            if (depth < 0 || depth > 1)
                return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                                   "unbalanced parentheses in the limits of line %ld", line);
        }
    }
}

static int
finish_bone(struct asf *a, struct bone *b, long end_line, bool has_dir, bool has_len, bool has_axis,
            const double axis[3], struct prim_error *err)
{
    char q[QUOTE];
    if (b->name.len == 0)
        return prim__error(err, PRIM_EFORMAT, a->name, b->line,
                           "the bone that begins here has no name");
    const char *missing = !has_dir ? "direction" : !has_len ? "length" : !has_axis ? "axis" : NULL;
    if (missing != NULL)
        return prim__error(err, PRIM_EFORMAT, a->name, end_line, "bone \"%s\" has no %s",
                           prim__token_quote(b->name, q, sizeof(q)), missing);
    double n = sqrt(b->dir[0] * b->dir[0] + b->dir[1] * b->dir[1] + b->dir[2] * b->dir[2]);
    if (n > 1e-12) {
        for (int k = 0; k < 3; k++)
            b->dir[k] /= n;
    } else if (b->length > 0.0) {
        return prim__error(err, PRIM_EFORMAT, a->name, end_line,
                           "bone \"%s\" has a length but a zero direction",
                           prim__token_quote(b->name, q, sizeof(q)));
    } else {
        b->dir[0] = b->dir[1] = b->dir[2] = 0.0;
    }
    double rad[3];
    for (int k = 0; k < 3; k++)
        rad[k] = axis[k] * a->angle_rad;
    set_frame(b, rad);
    return 0;
}

static int
parse_bone(struct asf *a, struct prim__lexer *lx, long begin_line, struct prim_error *err)
{
    if (a->n_bones > MAX_BONES)
        return prim__error(err, PRIM_ERANGE, a->name, begin_line, "more than %d bones", MAX_BONES);
    struct bone *b = add_bone(a);
    if (b == NULL)
        return PRIM_ENOMEM;
    b->line = begin_line;
    bool has_dir = false, has_len = false, has_axis = false;
    double axis[3] = {0.0, 0.0, 0.0};
    char q[QUOTE], q2[QUOTE];
    int rc;
    for (;;) {
        struct prim__token key = line_first(lx);
        if (key.len == 0 || starts_with(key, ':'))
            return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                               "the bone that begins at line %ld has no \"end\"", begin_line);
        if (prim__token_is(key, "end")) {
            rc = expect_eol(lx, a->name, "\"end\"", err);
            if (rc == 0)
                rc = finish_bone(a, b, key.line, has_dir, has_len, has_axis, axis, err);
            return rc;
        }
        if (prim__token_is_ci(key, "name")) {
            struct prim__token t = on_line(lx);
            if (t.len == 0 || b->name.len != 0)
                return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                                   "expected one name for the bone of line %ld", begin_line);
            if (memchr(t.s, '\0', t.len) != NULL)
                return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                                   "a bone name contains a NUL byte");
            if (prim__token_is(t, "root"))
                return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                                   "a bone may not be called \"root\", the name of the root");
            int dup = find_bone(a, t);
            if (dup >= 0)
                return prim__error(err, PRIM_EFORMAT, a->name, key.line,
                                   "bone \"%s\" is defined twice (first at line %ld)",
                                   prim__token_quote(t, q, sizeof(q)), a->bones[dup].line);
            b->name = t;
            rc = expect_eol(lx, a->name, "the bone name", err);
        } else if (prim__token_is_ci(key, "id")) {
            double id;
            rc = number_on_line(lx, a->name, "a number after \"id\"", &id, err);
            if (rc == 0)
                rc = expect_eol(lx, a->name, "the bone id", err);
        } else if (prim__token_is_ci(key, "direction")) {
            rc = parse_triple(a, lx, "a direction component", b->dir, err);
            for (int k = 0; rc == 0 && k < 3; k++)
                if (fabs(b->dir[k]) > MAX_DIRECTION)
                    rc = prim__error(err, PRIM_ERANGE, a->name, key.line,
                                     "direction component %g is beyond %g", b->dir[k],
                                     MAX_DIRECTION);
            if (rc == 0)
                rc = expect_eol(lx, a->name, "the direction", err);
            has_dir = true;
        } else if (prim__token_is_ci(key, "length")) {
            rc = number_on_line(lx, a->name, "a bone length", &b->length, err);
            if (rc == 0 &&
                !(b->length >= 0.0 && b->length * INCH_M / a->units_length <= MAX_LENGTH_M))
                rc = prim__error(err, PRIM_ERANGE, a->name, key.line,
                                 "bone length %g is negative or beyond %g m", b->length,
                                 MAX_LENGTH_M);
            if (rc == 0)
                rc = expect_eol(lx, a->name, "the length", err);
            has_len = true;
        } else if (prim__token_is_ci(key, "axis")) {
            rc = parse_triple(a, lx, "an axis angle", axis, err);
            if (rc == 0)
                rc = check_angles(a, key.line, "axis", axis, err);
            if (rc == 0) {
                struct prim__token t = on_line(lx);
                if (!parse_order(t, b->axis_order))
                    rc = prim__error(
                        err, PRIM_EFORMAT, a->name, key.line,
                        "expected an axis order such as XYZ after the axis angles, found \"%s\"",
                        prim__token_quote(t, q2, sizeof(q2)));
            }
            if (rc == 0)
                rc = expect_eol(lx, a->name, "the axis order", err);
            memcpy(b->rot_order, b->axis_order, 3);
            has_axis = true;
        } else if (prim__token_is_ci(key, "dof")) {
            rc = parse_dofs(a, lx, b, false, key.line, err);
        } else if (prim__token_is_ci(key, "limits")) {
            rc = skip_limits(a, lx, key.line, err);
        } else {
            /* bodymass, cofmass and other keys say nothing about the motion. */
            prim__lexer_skip_line(lx);
            rc = 0;
        }
        if (rc != 0)
            return rc;
    }
}

static int
parse_bonedata(struct asf *a, struct prim__lexer *lx, struct prim__token *next,
               struct prim_error *err)
{
    char q[QUOTE];
    for (;;) {
        struct prim__token t = line_first(lx);
        if (t.len == 0 || starts_with(t, ':')) {
            *next = t;
            return 0;
        }
        if (!prim__token_is(t, "begin"))
            return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                               "expected \"begin\" of a bone in :bonedata, found \"%s\"",
                               prim__token_quote(t, q, sizeof(q)));
        int rc = expect_eol(lx, a->name, "\"begin\"", err);
        if (rc == 0)
            rc = parse_bone(a, lx, t.line, err);
        if (rc != 0)
            return rc;
    }
}

static int
parse_hierarchy(struct asf *a, struct prim__lexer *lx, struct prim__token *next,
                struct prim_error *err)
{
    char q[QUOTE], q2[QUOTE], q3[QUOTE];
    struct prim__token t = line_first(lx);
    if (!prim__token_is(t, "begin"))
        return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                           "expected \"begin\" after :hierarchy, found \"%s\"",
                           prim__token_quote(t, q, sizeof(q)));
    long begin_line = t.line;
    int rc = expect_eol(lx, a->name, "\"begin\"", err);
    if (rc != 0)
        return rc;
    for (;;) {
        t = line_first(lx);
        if (t.len == 0 || starts_with(t, ':'))
            return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                               "the :hierarchy that begins at line %ld has no \"end\"", begin_line);
        if (prim__token_is(t, "end"))
            break;
        int p = find_bone(a, t);
        if (p < 0)
            return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                               ":hierarchy names bone \"%s\", which :bonedata does not define",
                               prim__token_quote(t, q, sizeof(q)));
        for (;;) {
            struct prim__token c = on_line(lx);
            if (c.len == 0)
                break;
            int ci = find_bone(a, c);
            if (ci < 0)
                return prim__error(err, PRIM_EFORMAT, a->name, c.line,
                                   ":hierarchy names bone \"%s\", which :bonedata does not define",
                                   prim__token_quote(c, q, sizeof(q)));
            struct bone *cb = &a->bones[ci];
            if (ci == 0)
                return prim__error(err, PRIM_EFORMAT, a->name, c.line,
                                   "the root cannot be the child of \"%s\"",
                                   prim__token_quote(t, q, sizeof(q)));
            if (cb->parent != NO_PARENT)
                return prim__error(
                    err, PRIM_EFORMAT, a->name, c.line,
                    "bone \"%s\" gets a second parent \"%s\" (the first, \"%s\", at line %ld)",
                    prim__token_quote(c, q, sizeof(q)), prim__token_quote(t, q2, sizeof(q2)),
                    prim__token_quote(a->bones[cb->parent].name, q3, sizeof(q3)), cb->parent_line);
            cb->parent = p;
            cb->parent_line = c.line;
            struct bone *pb = &a->bones[p];
            if (pb->last_child < 0)
                pb->first_child = ci;
            else
                a->bones[pb->last_child].next_sibling = ci;
            pb->last_child = ci;
        }
    }
    rc = expect_eol(lx, a->name, "\"end\"", err);
    if (rc == 0)
        *next = line_first(lx);
    return rc;
}

/*
 * Orders the bones by a preorder walk from the root (joint indices), and rejects bones the
 * walk cannot reach: in a cycle, or below a bone without parent.
 */
static int
order_bones(struct asf *a, int *order, struct prim_error *err)
{
    char q[QUOTE];
    size_t n = 0;
    int *stack = order; /* the walk's stack grows down from the end of `order` */
    size_t top = a->n_bones;
    stack[--top] = 0;
    while (top < a->n_bones) {
        int b = stack[top++];
        a->bones[b].joint = (int)n;
        order[n++] = b;
        /* Push children in reverse so that the first listed is visited first. */
        size_t n_children = 0;
        for (int c = a->bones[b].first_child; c >= 0; c = a->bones[c].next_sibling)
            n_children++;
        assert(top >= n + n_children);
        top -= n_children;
        size_t i = top;
        for (int c = a->bones[b].first_child; c >= 0; c = a->bones[c].next_sibling)
            stack[i++] = c;
    }
    if (n == a->n_bones)
        return 0;
    for (size_t i = 1; i < a->n_bones; i++) {
        const struct bone *b = &a->bones[i];
        if (b->joint >= 0)
            continue;
        /* Walk up: a bone without parent ends the walk, else it runs round a cycle. */
        size_t p = i;
        for (size_t steps = 0; steps <= a->n_bones && a->bones[p].parent >= 0; steps++)
            p = (size_t)a->bones[p].parent;
        if (a->bones[p].parent == NO_PARENT)
            return prim__error(err, PRIM_EFORMAT, a->name, a->bones[p].line,
                               "bone \"%s\" is not reachable from root in :hierarchy",
                               prim__token_quote(a->bones[p].name, q, sizeof(q)));
        return prim__error(err, PRIM_EFORMAT, a->name, a->bones[p].parent_line,
                           ":hierarchy has a cycle through bone \"%s\"",
                           prim__token_quote(a->bones[p].name, q, sizeof(q)));
    }
    assert(false);
    return PRIM_EFORMAT;
}

static int
parse_asf(struct asf *a, const char *text, size_t len, struct prim_error *err)
{
    struct prim__lexer lx;
    prim__lexer_init(&lx, text, len);
    char q[QUOTE];
    /* bones[0], the root; add_bone() may move the array, so no pointer into it is kept. */
    struct bone *root = add_bone(a);
    if (root == NULL)
        return PRIM_ENOMEM;
    static const char root_name[] = "root";
    root->name.s = root_name;
    root->name.len = 4;
    root->parent = -1;
    root = NULL;

    struct prim__token t = line_first(&lx);
    if (t.len == 0)
        return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                           "expected an ASF skeleton, found an empty file");
    while (t.len != 0) {
        int rc = 0;
        bool *seen = NULL;
        if (prim__token_is_ci(t, ":version")) {
            rc = parse_version(a, &lx, err);
            if (rc == 0)
                t = line_first(&lx);
        } else if (prim__token_is_ci(t, ":units")) {
            rc = parse_units(a, &lx, &t, err);
        } else if (prim__token_is_ci(t, ":root")) {
            seen = &a->seen_root;
            a->bones[0].line = t.line;
        } else if (prim__token_is_ci(t, ":bonedata")) {
            seen = &a->seen_bonedata;
        } else if (prim__token_is_ci(t, ":hierarchy")) {
            seen = &a->seen_hierarchy;
            if (!a->seen_bonedata)
                return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                                   ":hierarchy must come after :bonedata");
        } else if (starts_with(t, ':')) {
            /* :name, :documentation, :skin and anything newer: nothing we use. */
            t = skip_section(&lx);
        } else {
            return prim__error(err, PRIM_EFORMAT, a->name, t.line,
                               "expected a section such as :root or :bonedata, found \"%s\"",
                               prim__token_quote(t, q, sizeof(q)));
        }
        if (rc != 0)
            return rc;
        if (seen == NULL)
            continue;
        if (*seen)
            return prim__error(err, PRIM_EFORMAT, a->name, t.line, "section \"%s\" appears twice",
                               prim__token_quote(t, q, sizeof(q)));
        *seen = true;
        rc = expect_eol(&lx, a->name, "the section name", err);
        if (rc == 0) {
            if (seen == &a->seen_root)
                rc = parse_root(a, &lx, &t, err);
            else if (seen == &a->seen_bonedata)
                rc = parse_bonedata(a, &lx, &t, err);
            else
                rc = parse_hierarchy(a, &lx, &t, err);
        }
        if (rc != 0)
            return rc;
    }
    if (!a->seen_root)
        return prim__error(err, PRIM_EFORMAT, a->name, lx.line,
                           "expected a :root section, found none");
    if (a->n_bones > 1 && !a->seen_hierarchy)
        return prim__error(err, PRIM_EFORMAT, a->name, lx.line,
                           "expected a :hierarchy section, found none");
    return 0;
}

/* ---- the take's joints ---------------------------------------------------------------- */

static void
channels_text(char *buf, size_t size, const struct bone *b, bool root)
{
    size_t o = 0;
    buf[0] = '\0';
    for (int k = 0; k < b->n_dof && o < size; k++) {
        int n = snprintf(buf + o, size - o, "%s%s", k ? " " : "",
                         (root ? root_dof_names : dof_names)[b->dof[k]]);
        if (n < 0)
            break;
        o += (size_t)n;
    }
}

static int
build_joints(const struct asf *a, const int *order, struct prim_take *take)
{
    take->joints = prim__calloc(a->n_bones, sizeof(*take->joints));
    if (take->joints == NULL)
        return PRIM_ENOMEM;
    take->n_joints = a->n_bones;
    for (size_t j = 0; j < a->n_bones; j++) {
        const struct bone *b = &a->bones[order[j]];
        struct prim__take_joint *jt = &take->joints[j];
        jt->name = malloc(b->name.len + 1);
        if (jt->name == NULL)
            return PRIM_ENOMEM;
        memcpy(jt->name, b->name.s, b->name.len);
        jt->name[b->name.len] = '\0';
        channels_text(jt->channels, sizeof(jt->channels), b, j == 0);
        if (j == 0) {
            jt->parent = -1;
            memcpy(jt->offset, a->root_pos, sizeof(jt->offset));
            continue;
        }
        const struct bone *p = &a->bones[b->parent];
        jt->parent = p->joint;
        for (int k = 0; k < 3; k++) {
            jt->offset[k] = b->parent == 0 ? 0.0 : p->dir[k] * p->length;
            jt->end[k] = b->dir[k] * b->length;
        }
        jt->has_end = true;
    }
    return 0;
}

/* ---- AMC ------------------------------------------------------------------------------ */

struct amc {
    const char *name; /* file label for errors */
    const struct asf *asf;
    struct prim_take *take;
    double angle_rad; /* radians per AMC angle unit */
    double *values;   /* n_bones * 6: this frame's values by enum dof */
    long *seen;       /* n_bones: line of the bone in this frame, 0 if not yet */
    size_t cap_frames;
    int guess; /* the bone after the last one read: files repeat one order */
};

static int
lookup(struct amc *m, struct prim__token name)
{
    size_t n = m->asf->n_bones;
    for (size_t i = 0; i < n; i++) {
        size_t b = ((size_t)m->guess + i) % n;
        if (same_name(m->asf->bones[b].name, name)) {
            m->guess = (int)((b + 1) % n);
            return (int)b;
        }
    }
    return -1;
}

static int
read_values(struct amc *m, struct prim__lexer *lx, struct prim__token name, int b,
            struct prim_error *err)
{
    const struct bone *bone = &m->asf->bones[b];
    char q[QUOTE], q2[QUOTE];
    int found = 0;
    for (;;) {
        struct prim__token t = on_line(lx);
        if (t.len == 0)
            break;
        double v;
        int rc = prim__token_double(t, &v);
        if (rc == PRIM_ENUMERIC)
            return prim__error(
                err, rc, m->name, t.line, "value \"%s\" of bone \"%s\" is not a finite number",
                prim__token_quote(t, q, sizeof(q)), prim__token_quote(name, q2, sizeof(q2)));
        if (rc != 0)
            return prim__error(
                err, rc, m->name, t.line, "expected a number for bone \"%s\", found \"%s\"",
                prim__token_quote(name, q2, sizeof(q2)), prim__token_quote(t, q, sizeof(q)));
        if (found < bone->n_dof) {
            int d = bone->dof[found];
            if (d >= DOF_TX ? fabs(v) * m->take->unit_m > MAX_POSITION_M
                            : fabs(v * m->angle_rad) > MAX_ANGLE_DEG * PRIM_DEG)
                return prim__error(
                    err, PRIM_ERANGE, m->name, t.line, "%s value %g of bone \"%s\" is beyond %g %s",
                    dof_names[d], v, prim__token_quote(name, q2, sizeof(q2)),
                    d >= DOF_TX ? MAX_POSITION_M : MAX_ANGLE_DEG, d >= DOF_TX ? "m" : "degrees");
            m->values[(size_t)b * 6 + (size_t)d] = v;
        }
        found++;
    }
    if (found != bone->n_dof)
        return prim__error(err, PRIM_EFORMAT, m->name, name.line,
                           "expected %d value%s for bone \"%s\", found %d", bone->n_dof,
                           bone->n_dof == 1 ? "" : "s", prim__token_quote(name, q2, sizeof(q2)),
                           found);
    return 0;
}

static int
grow_frames(struct amc *m)
{
    struct prim_take *take = m->take;
    if (take->n_frames < m->cap_frames)
        return 0;
    if (take->n_frames >= PRIM__TAKE_MAX_FRAMES)
        return PRIM_ERANGE;
    size_t cap = m->cap_frames ? m->cap_frames * 2 : 256;
    if (cap > PRIM__TAKE_MAX_FRAMES)
        cap = PRIM__TAKE_MAX_FRAMES;
    size_t nj = take->n_joints;
    double *trans = prim__reallocarray2(take->trans, cap, nj, 3 * sizeof(double));
    if (trans == NULL)
        return PRIM_ENOMEM;
    take->trans = trans;
    double *rot = prim__reallocarray2(take->rot, cap, nj, 4 * sizeof(double));
    if (rot == NULL)
        return PRIM_ENOMEM;
    take->rot = rot;
    m->cap_frames = cap;
    return 0;
}

/*
 * Checks that frame `number` (its number line at frame_line) had every bone with dofs, and
 * turns its values into the take's translations and rotations. at_eof: the file ended.
 */
static int
finish_frame(struct amc *m, long number, long frame_line, long line, bool at_eof,
             struct prim_error *err)
{
    const struct asf *a = m->asf;
    struct prim_take *take = m->take;
    char q[QUOTE];
    for (size_t b = 0; b < a->n_bones; b++) {
        if (a->bones[b].n_dof == 0 || m->seen[b] != 0)
            continue;
        const char *bname = prim__token_quote(a->bones[b].name, q, sizeof(q));
        if (at_eof)
            return prim__error(
                err, PRIM_EFORMAT, m->name, line,
                "the file ends in the middle of frame %ld (line %ld): no values for bone \"%s\"",
                number, frame_line, bname);
        return prim__error(err, PRIM_EFORMAT, m->name, line,
                           "frame %ld (line %ld) has no values for bone \"%s\"", number, frame_line,
                           bname);
    }
    int rc = grow_frames(m);
    if (rc == PRIM_ERANGE)
        return prim__error(err, rc, m->name, frame_line, "more than %d frames",
                           PRIM__TAKE_MAX_FRAMES);
    if (rc != 0)
        return rc;
    size_t nj = take->n_joints, f = take->n_frames;
    for (size_t b = 0; b < a->n_bones; b++) {
        const struct bone *bone = &a->bones[b];
        size_t j = (size_t)bone->joint;
        double *t = &take->trans[(f * nj + j) * 3];
        double *r = &take->rot[(f * nj + j) * 4];
        memcpy(t, take->joints[j].offset, 3 * sizeof(double));
        double angles[3] = {0.0, 0.0, 0.0};
        bool rotates = false;
        for (int k = 0; k < bone->n_dof; k++) {
            int d = bone->dof[k];
            double v = m->values[b * 6 + (size_t)d];
            if (d >= DOF_TX) {
                t[d - DOF_TX] = v;
            } else {
                angles[d] = v * m->angle_rad;
                rotates = true;
            }
        }
        if (!rotates) {
            prim__quat_identity(r);
            continue;
        }
        /* L = C M C^-1: the motion M acts in the bone's axis frame C. */
        double mq[4];
        compose(mq, bone->rot_order, angles);
        prim__quat_mul(r, bone->c, mq);
        prim__quat_mul(r, r, bone->c_inv);
        prim__quat_normalize(r);
    }
    take->n_frames++;
    return 0;
}

static bool
is_frame_number(struct amc *m, struct prim__token t)
{
    return is_digits(t) && find_bone(m->asf, t) < 0;
}

static int
parse_frame_number(struct amc *m, struct prim__token t, long *number, struct prim_error *err)
{
    char q[QUOTE];
    if (t.len > MAX_FRAME_DIGITS)
        return prim__error(err, PRIM_ERANGE, m->name, t.line, "frame number %s is too large",
                           prim__token_quote(t, q, sizeof(q)));
    long v = 0;
    for (size_t i = 0; i < t.len; i++)
        v = v * 10 + (t.s[i] - '0');
    *number = v;
    return 0;
}

static int
parse_amc(struct amc *m, const char *text, size_t len, struct prim_error *err)
{
    const struct asf *a = m->asf;
    struct prim__lexer lx;
    prim__lexer_init(&lx, text, len);
    char q[QUOTE], q2[QUOTE];
    int rc;

    struct prim__token t;
    for (;;) {
        t = line_first(&lx);
        if (t.len == 0)
            return prim__error(err, PRIM_EFORMAT, m->name, t.line, "expected AMC frames, found %s",
                               len == 0 ? "an empty file" : "none");
        if (!starts_with(t, ':'))
            break;
        if (prim__token_is_ci(t, ":DEGREES"))
            m->angle_rad = PRIM_DEG;
        else if (prim__token_is_ci(t, ":RADIANS"))
            m->angle_rad = 1.0;
        /* :FULLY-SPECIFIED and other keywords change nothing we read. */
        prim__lexer_skip_line(&lx);
    }

    long number = 0, frame_line = 0;
    bool in_frame = false;
    for (;;) {
        if (t.len == 0) {
            assert(in_frame); /* the header loop returned on an empty file */
            return finish_frame(m, number, frame_line, t.line, true, err);
        }
        if (is_frame_number(m, t)) {
            if (in_frame) {
                rc = finish_frame(m, number, frame_line, t.line, false, err);
                if (rc != 0)
                    return rc;
            }
            long next = 0;
            rc = parse_frame_number(m, t, &next, err);
            if (rc != 0)
                return rc;
            if (!in_frame && next > 1)
                return prim__error(err, PRIM_EFORMAT, m->name, t.line,
                                   "expected the first frame to be numbered 0 or 1, found %ld",
                                   next);
            if (in_frame && next != number + 1)
                return prim__error(err, PRIM_EFORMAT, m->name, t.line,
                                   "expected frame %ld, found frame %ld", number + 1, next);
            rc = expect_eol(&lx, m->name, "the frame number", err);
            if (rc != 0)
                return rc;
            number = next;
            frame_line = t.line;
            in_frame = true;
            memset(m->seen, 0, a->n_bones * sizeof(*m->seen));
        } else {
            if (!in_frame)
                return prim__error(err, PRIM_EFORMAT, m->name, t.line,
                                   "expected a frame number, found \"%s\"",
                                   prim__token_quote(t, q, sizeof(q)));
            int b = lookup(m, t);
            if (b < 0)
                return prim__error(err, PRIM_EFORMAT, m->name, t.line,
                                   "unknown joint \"%s\": the ASF defines no such bone",
                                   prim__token_quote(t, q, sizeof(q)));
            if (m->seen[b] != 0)
                return prim__error(err, PRIM_EFORMAT, m->name, t.line,
                                   "bone \"%s\" appears twice in frame %ld (first at line %ld)",
                                   prim__token_quote(t, q2, sizeof(q2)), number, m->seen[b]);
            m->seen[b] = t.line;
            rc = read_values(m, &lx, t, b, err);
            if (rc != 0)
                return rc;
        }
        t = line_first(&lx);
    }
}

/* The rate in a trailing "_<digits>" of the file name's stem, else DEFAULT_FPS. */
static double
fps_from_name(const char *name)
{
    const char *base = name;
    for (const char *p = name; *p; p++)
        if (*p == '/' || *p == '\\')
            base = p + 1;
    const char *end = strrchr(base, '.');
    if (end == NULL)
        end = base + strlen(base);
    const char *p = end;
    while (p > base && isdigit((unsigned char)p[-1]))
        p--;
    if (p == end || p == base || p[-1] != '_' || *p == '0' || end - p > 5)
        return DEFAULT_FPS;
    long v = 0;
    for (; p < end; p++)
        v = v * 10 + (*p - '0');
    return v >= 1 && v <= 10000 ? (double)v : DEFAULT_FPS;
}

/* ---- entry points --------------------------------------------------------------------- */

int
prim__acclaim_parse(const char *asf_name, const char *asf_text, size_t asf_len,
                    const char *amc_name, const char *amc_text, size_t amc_len,
                    struct prim_take **out, struct prim_error *err)
{
    if (out == NULL || (asf_text == NULL && asf_len > 0) || (amc_text == NULL && amc_len > 0))
        return prim__error(err, PRIM_EINVAL, amc_name, 0, "expected ASF and AMC texts");
    if (asf_name == NULL)
        asf_name = "";
    if (amc_name == NULL)
        amc_name = "";
    if (asf_text == NULL)
        asf_text = "";
    if (amc_text == NULL)
        amc_text = "";

    struct asf a = {.name = asf_name, .units_length = 1.0, .angle_rad = PRIM_DEG};
    struct amc m = {.name = amc_name, .asf = &a};
    struct prim_take *take = NULL;
    int *order = NULL;
    int rc = parse_asf(&a, asf_text, asf_len, err);
    if (rc != 0)
        goto out;
    order = prim__calloc(a.n_bones, sizeof(*order));
    m.values = prim__calloc2(a.n_bones, 6, sizeof(*m.values));
    m.seen = prim__calloc(a.n_bones, sizeof(*m.seen));
    take = prim__take_new(amc_name, "amc");
    if (order == NULL || m.values == NULL || m.seen == NULL || take == NULL) {
        rc = PRIM_ENOMEM;
        goto out;
    }
    rc = order_bones(&a, order, err);
    if (rc != 0)
        goto out;
    take->units = "asf-unit";
    take->unit_m = INCH_M / a.units_length;
    take->fps = fps_from_name(amc_name);
    rc = build_joints(&a, order, take);
    if (rc != 0)
        goto out;
    m.take = take;
    m.angle_rad = a.angle_rad;
    rc = parse_amc(&m, amc_text, amc_len, err);
    if (rc != 0)
        goto out;
    prim__take_drop_rest_frame(take);
    rc = prim__take_validate(take, err);
    if (rc != 0)
        goto out;
    *out = take;
    take = NULL;
out:
    if (rc == PRIM_ENOMEM)
        prim__error(err, rc, amc_name, 0, "out of memory");
    prim_take_free(take);
    free(m.seen);
    free(m.values);
    free(order);
    free(a.bones);
    return rc;
}

int
prim__acclaim_load(const char *asf_path, const char *amc_path, struct prim_take **out,
                   struct prim_error *err)
{
    if (asf_path == NULL || amc_path == NULL || out == NULL)
        return prim__error(err, PRIM_EINVAL, amc_path, 0, "expected an ASF and an AMC file name");
    char *asf = NULL, *amc = NULL;
    size_t asf_len = 0, amc_len = 0;
    int rc = prim__file_read(asf_path, &asf, &asf_len, err);
    if (rc != 0)
        goto out;
    rc = prim__file_read(amc_path, &amc, &amc_len, err);
    if (rc != 0)
        goto out;
    rc = prim__acclaim_parse(asf_path, asf, asf_len, amc_path, amc, amc_len, out, err);
out:
    if (rc == PRIM_ENOMEM)
        prim__error(err, rc, amc_path, 0, "out of memory");
    free(amc);
    free(asf);
    return rc;
}
