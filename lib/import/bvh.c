/* SPDX-License-Identifier: MIT */
/*
 * bvh.c - the Biovision Hierarchy format: a parser into struct prim_take (take.h) and the
 * writer of contract clips (prim_clip_save_bvh).
 *
 * A BVH file is a HIERARCHY of ROOT/JOINT blocks, each with an OFFSET from its parent, an
 * optional CHANNELS list and End Site blocks, followed by MOTION: "Frames: N", "Frame Time:
 * T" and N lines of channel values in the order the CHANNELS lists appear in the file.
 * An OFFSET's numbers, a CHANNELS list and a frame's values each sit on one line; elsewhere
 * line breaks are free. Keywords and channel names are read in any letter case; joint names
 * are kept as spelled (a name may contain spaces: it is the rest of its line). Rotation
 * channels may come in any order and any subset, and their rotation is the product in the
 * listed order ("Zrotation Xrotation Yrotation" is R = Rz Rx Ry, the last listed axis
 * applied first), in degrees.
 *
 * What the file does not say, and how this parser decides it:
 * - Position channels. The standard adds them to the OFFSET. ACCAD's exporter instead
 *   writes a root position into the root OFFSET and absolute world positions into the
 *   channels, so offset + channels doubles the root (its Female1 files repeat the first
 *   frame's position to a centimetre or so; its Male1 files hold one from elsewhere in the
 *   take, metres away but at the same height). A joint with all three position channels
 *   therefore has them replace its OFFSET when, in the first frame, (a) the OFFSET is zero
 *   (then both readings agree), or (b) they equal the OFFSET within 1e-3 of the skeleton
 *   size (the largest extent of the rest pose; writers of six channels on every joint
 *   repeat the OFFSETs so), or (c) for the root only, the OFFSET's height |Y| is at least
 *   a tenth of the skeleton size and equals the Y channel within a tenth of it: adding them
 *   would lift the whole body by its own hip height. Otherwise, and for joints with fewer
 *   position channels, translation = OFFSET + channels, as the standard says.
 * - Units. Inferred from the rest-pose height H (max minus min of Y over all joints and
 *   End Sites with every rotation zero): H < 3 is metres, 3 <= H < 45 the Acclaim/CMU unit
 *   ("asf-unit", 1/0.45 inch = 0.0254 / 0.45 m, in which a 1.7 m person is 30 tall),
 *   45 <= H <= 400 centimetres, H > 400 millimetres. A person is 1.4-2 m tall, so each band
 *   holds people of any plausible size (children and giants included) in its unit.
 * - Frame rate. fps = 1 / T, snapped to the nearest integer when within 1e-4 of it
 *   relatively, since writers print T with six digits (0.0333333 is 30 Hz).
 * Every rejection fills struct prim_error with the path, the line and one sentence. Sizes
 * are bounded (PRIM__TAKE_MAX_JOINTS, PRIM__TAKE_MAX_FRAMES, a frame count no larger than the
 * bytes left can hold) so hostile input cannot make the parser allocate without limit.
 * Tokens are views into the text; the parser allocates per joint, never per token.
 * Pure functions of their inputs, any thread.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "c_numbers.h"
#include "clip.h"
#include "file.h"
#include "lexer.h"
#include "private.h"
#include "quat.h"
#include "take.h"

enum channel { CH_XPOS, CH_YPOS, CH_ZPOS, CH_XROT, CH_YROT, CH_ZROT, CH_COUNT };

static const char *const channel_names[CH_COUNT] = {
    "Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation",
};

#define MAX_ANGLE_DEG 1e5         /* a few hundred turns is already a broken file */
#define MAX_CHANNEL_POSITION_M 1e4 /* within take.c's 1e5 m also after adding an offset */
#define MAX_OFFSET_M 100.0        /* as take.c checks, here with the line number */
#define MAX_ROOT_OFFSET_M 1e4
#define MAX_RAW_OFFSET 1e9 /* file units, before the unit is known: 1000 km in mm */
#define MAX_NAME_LEN 255
#define MIN_FRAME_TIME_S 1e-4
#define MAX_FRAME_TIME_S 1.0
#define MAX_SAMPLES 100000000.0 /* frames times joints: 5.6 GB of poses */

/* Parser-only facts about a joint, beside its struct prim__take_joint. */
struct joint_info {
    size_t col;                  /* its first value in a frame line */
    int n_ch;                    /* 0..6 */
    unsigned char kind[CH_COUNT]; /* enum channel, in file order */
    int pos_col[3];              /* column (relative to col) of X/Y/Z position, or -1 */
    int n_rot;                   /* rotation channels, 0..3 */
    int rot_col[3];              /* their columns (relative to col), in file order */
    char rot_axis[3];            /* 'X', 'Y', 'Z' in file order */
    bool replace_offset;         /* the position channels are the whole translation */
    bool has_offset;
    bool has_channels;
    bool has_end_block;
    long line;                   /* of its ROOT or JOINT keyword */
    long offset_line;
    long end_line;
};

struct parser {
    const char *path;
    struct prim_error *err;
    struct prim__lexer lx;
    struct prim_take *take;
    struct joint_info *info; /* take->n_joints of them */
    size_t cap;              /* allocated joints and infos */
    size_t n_channels;       /* values in a frame line */
    int *col_joint;          /* n_channels: the joint a column belongs to */
    double *values;          /* n_channels: scratch for one frame line */
    double size;             /* largest extent of the rest pose, file units */
    double height;           /* Y extent of the rest pose, file units */
};

static int fail(struct parser *ps, int status, long line, const char *fmt, ...)
    PRIM_PRINTF(4, 5);

static int
fail(struct parser *ps, int status, long line, const char *fmt, ...)
{
    if (ps->err == NULL)
        return status;
    char text[sizeof(ps->err->text)];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof(text), fmt, ap);
    va_end(ap);
    return prim__error(ps->err, status, ps->path, line, "%s", text);
}

/* A token for a message: quoted, or "end of line" / "end of file" for an empty one. */
static const char *
describe(const struct parser *ps, struct prim__token t, char *buf, size_t size)
{
    if (t.len == 0) {
        snprintf(buf, size, t.s < ps->lx.end ? "end of line" : "end of file");
        return buf;
    }
    char quoted[48];
    prim__token_quote(t, quoted, sizeof(quoted));
    snprintf(buf, size, "\"%s\"", quoted);
    return buf;
}

static const char *
joint_name(const struct parser *ps, size_t j)
{
    return ps->take->joints[j].name;
}

static int
channel_kind(struct prim__token t)
{
    for (int k = 0; k < CH_COUNT; k++)
        if (prim__token_is_ci(t, channel_names[k]))
            return k;
    return -1;
}

/*
 * prim__token_double() with a fast path for the plain decimals frame lines are made of:
 * a mantissa of at most 19 digits below 2^53 times 10^e with |e| <= 22 is one correctly
 * rounded IEEE multiplication or division of exact operands (Clinger 1990), so the result
 * is strtod's. Everything else, errors included, goes to prim__token_double().
 */
static int
parse_number(struct prim__token t, double *out)
{
#if FLT_EVAL_METHOD == 0
    static const double pow10[23] = {
        1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
        1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    };
    const char *s = t.s, *end = t.s + t.len;
    bool neg = false;
    if (s < end && (*s == '-' || *s == '+'))
        neg = *s++ == '-';
    uint64_t m = 0;
    int digits = 0, exp10 = 0;
    bool any = false;
    for (; s < end && *s >= '0' && *s <= '9'; s++, any = true) {
        if (m == 0 && *s == '0')
            continue;
        if (++digits > 19)
            return prim__token_double(t, out);
        m = m * 10 + (uint64_t)(*s - '0');
    }
    if (s < end && *s == '.') {
        for (s++; s < end && *s >= '0' && *s <= '9'; s++, any = true) {
            exp10--;
            if (m == 0 && *s == '0')
                continue;
            if (++digits > 19)
                return prim__token_double(t, out);
            m = m * 10 + (uint64_t)(*s - '0');
        }
    }
    if (any && s < end && (*s == 'e' || *s == 'E')) {
        s++;
        bool eneg = false;
        if (s < end && (*s == '-' || *s == '+'))
            eneg = *s++ == '-';
        int e = 0, edigits = 0;
        for (; s < end && *s >= '0' && *s <= '9' && edigits < 4; s++, edigits++)
            e = e * 10 + (*s - '0');
        if (edigits == 0)
            return prim__token_double(t, out);
        exp10 += eneg ? -e : e;
    }
    if (!any || s != end || m > ((uint64_t)1 << 53))
        return prim__token_double(t, out);
    double v = (double)m;
    if (m != 0) {
        if (exp10 < -22 || exp10 > 22)
            return prim__token_double(t, out);
        v = exp10 < 0 ? v / pow10[-exp10] : v * pow10[exp10];
    }
    *out = neg ? -v : v;
    return 0;
#else
    return prim__token_double(t, out);
#endif
}

/* Whether the next token on the current line is a number, without consuming it. */
static bool
peek_number_on_line(const struct prim__lexer *lx)
{
    struct prim__lexer copy = *lx;
    struct prim__token t = prim__lexer_next_on_line(&copy);
    double v;
    return t.len > 0 && prim__token_double(t, &v) != PRIM_EFORMAT;
}

static int
grow_joints(struct parser *ps, long line)
{
    struct prim_take *take = ps->take;
    if (take->n_joints < ps->cap)
        return 0;
    if (take->n_joints >= PRIM__TAKE_MAX_JOINTS)
        return fail(ps, PRIM_ERANGE, line, "expected at most %d joints, found more",
                    PRIM__TAKE_MAX_JOINTS);
    size_t cap = ps->cap ? ps->cap * 2 : 32;
    struct prim__take_joint *joints = prim__reallocarray(take->joints, cap, sizeof(*joints));
    if (joints == NULL)
        return PRIM_ENOMEM;
    take->joints = joints;
    struct joint_info *info = prim__reallocarray(ps->info, cap, sizeof(*info));
    if (info == NULL)
        return PRIM_ENOMEM;
    ps->info = info;
    ps->cap = cap;
    return 0;
}

/*
 * Reads a joint's name (the rest of the line after ROOT or JOINT, up to a "{" on the same
 * line) and its opening brace, and appends the joint.
 */
static int
begin_joint(struct parser *ps, int parent, struct prim__token keyword)
{
    char name[MAX_NAME_LEN + 1];
    size_t len = 0;
    bool brace = false;
    for (;;) {
        struct prim__token t = prim__lexer_next_on_line(&ps->lx);
        if (t.len == 0)
            break;
        if (prim__token_is(t, "{")) {
            brace = true;
            break;
        }
        if (len + (len > 0) + t.len > MAX_NAME_LEN)
            return fail(ps, PRIM_EFORMAT, t.line, "joint name is longer than %d bytes",
                        MAX_NAME_LEN);
        if (len > 0)
            name[len++] = ' ';
        memcpy(name + len, t.s, t.len);
        len += t.len;
    }
    name[len] = '\0';
    char kw[16];
    prim__token_quote(keyword, kw, sizeof(kw));
    if (len == 0)
        return fail(ps, PRIM_EFORMAT, keyword.line, "expected a joint name after %s", kw);
    for (size_t i = 0; i < len; i++)
        if ((unsigned char)name[i] < 0x20 || name[i] == 0x7f)
            return fail(ps, PRIM_EFORMAT, keyword.line,
                        "joint name contains a control character (byte 0x%02x)",
                        (unsigned char)name[i]);
    if (!brace) {
        struct prim__token t = prim__lexer_next(&ps->lx);
        if (!prim__token_is(t, "{")) {
            char buf[64];
            return fail(ps, PRIM_EFORMAT, t.line, "expected { after joint \"%s\", found %s",
                        name, describe(ps, t, buf, sizeof(buf)));
        }
    }
    struct prim_take *take = ps->take;
    for (size_t j = 0; j < take->n_joints; j++)
        if (strcmp(take->joints[j].name, name) == 0)
            return fail(ps, PRIM_EFORMAT, keyword.line,
                        "joint name \"%s\" appears twice (first on line %ld)", name,
                        ps->info[j].line);
    int rc = grow_joints(ps, keyword.line);
    if (rc != 0)
        return rc;
    struct prim__take_joint *jt = &take->joints[take->n_joints];
    struct joint_info *ji = &ps->info[take->n_joints];
    memset(jt, 0, sizeof(*jt));
    memset(ji, 0, sizeof(*ji));
    jt->name = prim__strdup(name);
    if (jt->name == NULL)
        return PRIM_ENOMEM;
    jt->parent = parent;
    ji->line = keyword.line;
    for (int k = 0; k < 3; k++)
        ji->pos_col[k] = -1;
    take->n_joints++;
    return 0;
}

static int
read_offset(struct parser *ps, struct prim__token keyword, const char *owner, double v[3])
{
    for (int k = 0; k < 3; k++) {
        struct prim__token t = prim__lexer_next_on_line(&ps->lx);
        char buf[64];
        if (t.len == 0)
            return fail(ps, PRIM_EFORMAT, keyword.line,
                        "%s: expected 3 numbers after OFFSET, found %d", owner, k);
        int rc = prim__token_double(t, &v[k]);
        if (rc == PRIM_ENUMERIC)
            return fail(ps, rc, t.line, "%s: OFFSET %s is not a finite number", owner,
                        describe(ps, t, buf, sizeof(buf)));
        if (rc != 0)
            return fail(ps, rc, t.line, "%s: expected a number after OFFSET, found %s", owner,
                        describe(ps, t, buf, sizeof(buf)));
        if (fabs(v[k]) > MAX_RAW_OFFSET)
            return fail(ps, PRIM_ERANGE, t.line, "%s: OFFSET %g is not a plausible length",
                        owner, v[k]);
    }
    if (peek_number_on_line(&ps->lx))
        return fail(ps, PRIM_EFORMAT, keyword.line,
                    "%s: expected 3 numbers after OFFSET, found more", owner);
    return 0;
}

static int
read_channels(struct parser *ps, size_t j, struct prim__token keyword)
{
    struct joint_info *ji = &ps->info[j];
    const char *name = joint_name(ps, j);
    char buf[64];
    if (ji->has_channels)
        return fail(ps, PRIM_EFORMAT, keyword.line, "joint \"%s\" has a second CHANNELS line",
                    name);
    ji->has_channels = true;
    struct prim__token t = prim__lexer_next_on_line(&ps->lx);
    double count;
    int rc = prim__token_double(t, &count);
    if (rc != 0 || count != floor(count))
        return fail(ps, PRIM_EFORMAT, keyword.line,
                    "joint \"%s\": expected a channel count after CHANNELS, found %s", name,
                    describe(ps, t, buf, sizeof(buf)));
    if (count < 0 || count > CH_COUNT)
        return fail(ps, PRIM_ERANGE, keyword.line,
                    "joint \"%s\": expected 0 to %d channels, found %g", name, CH_COUNT, count);
    int n = (int)count;
    bool seen[CH_COUNT] = {false};
    for (int c = 0; c < n; c++) {
        t = prim__lexer_next_on_line(&ps->lx);
        if (t.len == 0)
            return fail(ps, PRIM_EFORMAT, keyword.line,
                        "joint \"%s\": CHANNELS declares %d channels but names %d", name, n, c);
        int kind = channel_kind(t);
        if (kind < 0)
            return fail(ps, PRIM_EFORMAT, t.line,
                        "joint \"%s\": expected a channel name (Xposition ... Zrotation), "
                        "found %s",
                        name, describe(ps, t, buf, sizeof(buf)));
        if (seen[kind])
            return fail(ps, PRIM_EFORMAT, t.line, "joint \"%s\": channel %s is listed twice",
                        name, channel_names[kind]);
        seen[kind] = true;
        ji->kind[c] = (unsigned char)kind;
        if (kind <= CH_ZPOS) {
            ji->pos_col[kind] = c;
        } else {
            ji->rot_col[ji->n_rot] = c;
            ji->rot_axis[ji->n_rot] = (char)('X' + (kind - CH_XROT));
            ji->n_rot++;
        }
    }
    {
        struct prim__lexer copy = ps->lx;
        if (channel_kind(prim__lexer_next_on_line(&copy)) >= 0)
            return fail(ps, PRIM_EFORMAT, keyword.line,
                        "joint \"%s\": CHANNELS declares %d channels but names more", name, n);
    }
    ji->n_ch = n;
    ji->col = ps->n_channels;
    ps->n_channels += (size_t)n;

    /* The channels as text for prim info, in canonical spelling. */
    struct prim__take_joint *jt = &ps->take->joints[j];
    size_t o = 0;
    jt->channels[0] = '\0';
    for (int c = 0; c < n; c++) {
        int w = snprintf(jt->channels + o, sizeof(jt->channels) - o, "%s%s", c ? " " : "",
                         channel_names[ji->kind[c]]);
        assert(w > 0 && (size_t)w < sizeof(jt->channels) - o);
        o += (size_t)w;
    }
    return 0;
}

static int
parse_hierarchy(struct parser *ps)
{
    struct prim__lexer *lx = &ps->lx;
    char buf[64];
    /* A UTF-8 byte order mark is not a token. */
    if (lx->end - lx->p >= 3 && memcmp(lx->p, "\xef\xbb\xbf", 3) == 0)
        lx->p += 3;
    struct prim__token t = prim__lexer_next(lx);
    if (t.len == 0)
        return fail(ps, PRIM_EFORMAT, t.line, "empty file: expected HIERARCHY");
    if (!prim__token_is_ci(t, "HIERARCHY"))
        return fail(ps, PRIM_EFORMAT, t.line, "expected HIERARCHY, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    t = prim__lexer_next(lx);
    if (!prim__token_is_ci(t, "ROOT"))
        return fail(ps, PRIM_EFORMAT, t.line, "expected ROOT after HIERARCHY, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    int rc = begin_joint(ps, -1, t);
    if (rc != 0)
        return rc;

    int cur = 0;         /* the joint whose block we are in */
    bool in_end = false; /* inside its End Site block */
    double end_offset[3] = {0, 0, 0};
    bool end_has_offset = false;
    for (;;) {
        t = prim__lexer_next(lx);
        struct prim__take_joint *jt = &ps->take->joints[cur];
        struct joint_info *ji = &ps->info[cur];
        if (t.len == 0)
            return fail(ps, PRIM_EFORMAT, t.line,
                        in_end ? "file ends inside the End Site of joint \"%s\": expected }"
                               : "file ends inside joint \"%s\": expected }",
                        jt->name);
        if (prim__token_is_ci(t, "OFFSET")) {
            char owner[MAX_NAME_LEN + 32];
            snprintf(owner, sizeof(owner), in_end ? "End Site of joint \"%s\"" : "joint \"%s\"",
                     jt->name);
            if (in_end ? end_has_offset : ji->has_offset)
                return fail(ps, PRIM_EFORMAT, t.line, "%s has a second OFFSET", owner);
            rc = read_offset(ps, t, owner, in_end ? end_offset : jt->offset);
            if (rc != 0)
                return rc;
            if (in_end) {
                end_has_offset = true;
                ji->end_line = t.line;
            } else {
                ji->has_offset = true;
                ji->offset_line = t.line;
            }
        } else if (prim__token_is_ci(t, "CHANNELS")) {
            if (in_end)
                return fail(ps, PRIM_EFORMAT, t.line,
                            "the End Site of joint \"%s\" cannot have CHANNELS", jt->name);
            rc = read_channels(ps, (size_t)cur, t);
            if (rc != 0)
                return rc;
        } else if (prim__token_is_ci(t, "JOINT")) {
            if (in_end)
                return fail(ps, PRIM_EFORMAT, t.line,
                            "the End Site of joint \"%s\" cannot have a JOINT", jt->name);
            rc = begin_joint(ps, cur, t);
            if (rc != 0)
                return rc;
            cur = (int)ps->take->n_joints - 1;
        } else if (prim__token_is_ci(t, "End")) {
            struct prim__token site = prim__lexer_next_on_line(lx);
            if (!prim__token_is_ci(site, "Site"))
                return fail(ps, PRIM_EFORMAT, t.line, "expected \"End Site\", found \"End\" %s",
                            describe(ps, site, buf, sizeof(buf)));
            if (in_end)
                return fail(ps, PRIM_EFORMAT, t.line,
                            "the End Site of joint \"%s\" cannot have an End Site", jt->name);
            if (ji->has_end_block)
                return fail(ps, PRIM_EFORMAT, t.line, "joint \"%s\" has a second End Site",
                            jt->name);
            struct prim__token brace = prim__lexer_next(lx);
            if (!prim__token_is(brace, "{"))
                return fail(ps, PRIM_EFORMAT, brace.line, "expected { after End Site, found %s",
                            describe(ps, brace, buf, sizeof(buf)));
            in_end = true;
            end_has_offset = false;
            ji->has_end_block = true;
            ji->end_line = t.line;
        } else if (prim__token_is(t, "}")) {
            if (in_end) {
                if (!end_has_offset)
                    return fail(ps, PRIM_EFORMAT, t.line,
                                "the End Site of joint \"%s\" has no OFFSET", jt->name);
                jt->has_end = true;
                memcpy(jt->end, end_offset, sizeof(end_offset));
                in_end = false;
                continue;
            }
            if (!ji->has_offset)
                return fail(ps, PRIM_EFORMAT, t.line, "joint \"%s\" has no OFFSET", jt->name);
            cur = jt->parent;
            if (cur < 0)
                return 0;
        } else {
            return fail(ps, PRIM_EFORMAT, t.line,
                        "expected OFFSET, CHANNELS, JOINT, End Site or } in joint \"%s\", "
                        "found %s",
                        jt->name, describe(ps, t, buf, sizeof(buf)));
        }
    }
}

/*
 * Rest-pose extents (every rotation zero, root at the origin), units, and the offsets'
 * plausibility now that the unit is known.
 */
static int
measure_rest_pose(struct parser *ps)
{
    struct prim_take *take = ps->take;
    size_t n = take->n_joints;
    double (*pos)[3] = prim__reallocarray(NULL, n, sizeof(*pos));
    if (pos == NULL)
        return PRIM_ENOMEM;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (size_t j = 0; j < n; j++) {
        const struct prim__take_joint *jt = &take->joints[j];
        for (int k = 0; k < 3; k++) {
            pos[j][k] = jt->parent < 0 ? 0.0 : pos[jt->parent][k] + jt->offset[k];
            double e = pos[j][k] + (jt->has_end ? jt->end[k] : 0.0);
            lo[k] = fmin(lo[k], fmin(pos[j][k], e));
            hi[k] = fmax(hi[k], fmax(pos[j][k], e));
        }
    }
    free(pos);
    ps->height = hi[1] - lo[1];
    ps->size = fmax(hi[0] - lo[0], fmax(ps->height, hi[2] - lo[2]));

    /* See the opening comment: bands of a 1.4-2 m person in each unit. */
    if (ps->height < 3.0) {
        take->units = "m";
        take->unit_m = 1.0;
    } else if (ps->height < 45.0) {
        take->units = "asf-unit";
        take->unit_m = 0.0254 / 0.45;
    } else if (ps->height <= 400.0) {
        take->units = "cm";
        take->unit_m = 0.01;
    } else {
        take->units = "mm";
        take->unit_m = 0.001;
    }

    for (size_t j = 0; j < n; j++) {
        const struct prim__take_joint *jt = &take->joints[j];
        const struct joint_info *ji = &ps->info[j];
        double limit_m = j == 0 ? MAX_ROOT_OFFSET_M : MAX_OFFSET_M;
        for (int k = 0; k < 3; k++) {
            if (fabs(jt->offset[k]) * take->unit_m > limit_m)
                return fail(ps, PRIM_ERANGE, ji->offset_line,
                            "joint \"%s\": offset of %g %s is beyond %g m", jt->name,
                            jt->offset[k], take->units, limit_m);
            if (jt->has_end && fabs(jt->end[k]) * take->unit_m > MAX_OFFSET_M)
                return fail(ps, PRIM_ERANGE, ji->end_line,
                            "End Site of joint \"%s\": offset of %g %s is beyond %g m",
                            jt->name, jt->end[k], take->units, MAX_OFFSET_M);
        }
    }
    return 0;
}

/* Whether a joint's position channels replace its OFFSET; see the opening comment. */
static bool
channels_replace_offset(const struct parser *ps, size_t j, const double *v)
{
    const struct joint_info *ji = &ps->info[j];
    const double *offset = ps->take->joints[j].offset;
    if (ji->pos_col[0] < 0 || ji->pos_col[1] < 0 || ji->pos_col[2] < 0)
        return false;
    double ch[3], diff = 0.0;
    bool zero = true;
    for (int k = 0; k < 3; k++) {
        ch[k] = v[ji->col + (size_t)ji->pos_col[k]];
        diff = fmax(diff, fabs(offset[k] - ch[k]));
        zero = zero && offset[k] == 0.0;
    }
    if (zero || diff <= 1e-3 * ps->size)
        return true;
    return j == 0 && fabs(offset[1]) >= 0.1 * ps->size &&
           fabs(offset[1] - ch[1]) <= 0.1 * ps->size;
}

/* Reads one frame line into ps->values. */
static int
read_frame_line(struct parser *ps, size_t frame, size_t n_frames)
{
    struct prim__lexer *lx = &ps->lx;
    long line = lx->line;
    char buf[64];
    for (size_t c = 0; c < ps->n_channels; c++) {
        struct prim__token t = prim__lexer_next_on_line(lx);
        if (t.len == 0) {
            if (lx->p >= lx->end)
                return fail(ps, PRIM_EFORMAT, line,
                            "file ends in frame %zu of %zu: expected %zu channel values, "
                            "found %zu",
                            frame + 1, n_frames, ps->n_channels, c);
            return fail(ps, PRIM_EFORMAT, line, "expected %zu channel values, found %zu",
                        ps->n_channels, c);
        }
        double *v = &ps->values[c];
        int rc = parse_number(t, v);
        if (rc != 0) {
            size_t j = (size_t)ps->col_joint[c];
            const char *ch = channel_names[ps->info[j].kind[c - ps->info[j].col]];
            if (rc == PRIM_ENUMERIC)
                return fail(ps, rc, line, "joint \"%s\" %s: %s is not a finite number",
                            joint_name(ps, j), ch, describe(ps, t, buf, sizeof(buf)));
            return fail(ps, rc, line, "joint \"%s\" %s: expected a number, found %s",
                        joint_name(ps, j), ch, describe(ps, t, buf, sizeof(buf)));
        }
    }
    if (prim__lexer_next_on_line(lx).len > 0) {
        size_t found = ps->n_channels + 1;
        while (prim__lexer_next_on_line(lx).len > 0)
            found++;
        return fail(ps, PRIM_EFORMAT, line, "expected %zu channel values, found %zu",
                    ps->n_channels, found);
    }
    /* Ranges, now that the line is known to be well formed. */
    for (size_t c = 0; c < ps->n_channels; c++) {
        size_t j = (size_t)ps->col_joint[c];
        int kind = ps->info[j].kind[c - ps->info[j].col];
        double v = ps->values[c];
        if (kind >= CH_XROT && fabs(v) > MAX_ANGLE_DEG)
            return fail(ps, PRIM_ERANGE, line,
                        "joint \"%s\" %s: %g degrees is beyond %g degrees", joint_name(ps, j),
                        channel_names[kind], v, MAX_ANGLE_DEG);
        if (kind <= CH_ZPOS && fabs(v) * ps->take->unit_m > MAX_CHANNEL_POSITION_M)
            return fail(ps, PRIM_ERANGE, line, "joint \"%s\" %s: %g %s is beyond %g m",
                        joint_name(ps, j), channel_names[kind], v, ps->take->units,
                        MAX_CHANNEL_POSITION_M);
    }
    return 0;
}

/* Turns ps->values into frame f's translations and rotations. */
static void
store_frame(struct parser *ps, size_t f)
{
    struct prim_take *take = ps->take;
    const double *v = ps->values;
    for (size_t j = 0; j < take->n_joints; j++) {
        const struct joint_info *ji = &ps->info[j];
        double *t = &take->trans[(f * take->n_joints + j) * 3];
        double *q = &take->rot[(f * take->n_joints + j) * 4];
        for (int k = 0; k < 3; k++) {
            double base = ji->replace_offset ? 0.0 : take->joints[j].offset[k];
            t[k] = base + (ji->pos_col[k] >= 0 ? v[ji->col + (size_t)ji->pos_col[k]] : 0.0);
        }
        if (ji->n_rot == 3) {
            double a[3];
            for (int r = 0; r < 3; r++)
                a[r] = v[ji->col + (size_t)ji->rot_col[r]] * PRIM_DEG;
            bool ok = prim__quat_from_euler(q, ji->rot_axis, a);
            assert(ok);
            (void)ok;
            continue;
        }
        /* Fewer than three axes: the same product, one listed axis at a time. */
        prim__quat_identity(q);
        for (int r = 0; r < ji->n_rot; r++) {
            double axis[3] = {0, 0, 0}, step[4];
            axis[ji->rot_axis[r] - 'X'] = 1.0;
            prim__quat_from_axis_angle(step, axis, v[ji->col + (size_t)ji->rot_col[r]] * PRIM_DEG);
            prim__quat_mul(q, q, step);
        }
    }
}

/*
 * Whether t is the label ("Frames:", "Time:") in any letter case; if so, *value is what
 * follows: the next token on the line, or the rest of t when the space was left out
 * ("Frames:120").
 */
static bool
label_value(struct parser *ps, struct prim__token t, const char *label,
            struct prim__token *value)
{
    struct prim__token head = {t.s, strlen(label), t.line};
    if (t.len < head.len || !prim__token_is_ci(head, label))
        return false;
    if (t.len == head.len) {
        *value = prim__lexer_next_on_line(&ps->lx);
    } else {
        value->s = t.s + head.len;
        value->len = t.len - head.len;
        value->line = t.line;
    }
    return true;
}

static int
parse_motion(struct parser *ps)
{
    struct prim__lexer *lx = &ps->lx;
    struct prim_take *take = ps->take;
    char buf[64];
    struct prim__token t = prim__lexer_next(lx);
    if (t.len == 0)
        return fail(ps, PRIM_EFORMAT, t.line, "expected MOTION after the hierarchy, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    if (prim__token_is_ci(t, "ROOT"))
        return fail(ps, PRIM_EFORMAT, t.line,
                    "expected MOTION after the hierarchy, found a second ROOT (not supported)");
    if (!prim__token_is_ci(t, "MOTION"))
        return fail(ps, PRIM_EFORMAT, t.line, "expected MOTION after the hierarchy, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    if (ps->n_channels == 0)
        return fail(ps, PRIM_EFORMAT, t.line,
                    "the hierarchy declares no channels, so there is no motion to read");

    t = prim__lexer_next(lx);
    long frames_line = t.line;
    struct prim__token value;
    if (!label_value(ps, t, "Frames:", &value))
        return fail(ps, PRIM_EFORMAT, t.line, "expected \"Frames:\" after MOTION, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    t = value;
    double frames;
    int rc = prim__token_double(t, &frames);
    if (rc != 0 || frames != floor(frames))
        return fail(ps, rc == PRIM_ENUMERIC ? rc : PRIM_EFORMAT, frames_line,
                    "expected a whole number after \"Frames:\", found %s",
                    describe(ps, t, buf, sizeof(buf)));
    if (frames < 1 || frames > PRIM__TAKE_MAX_FRAMES)
        return fail(ps, PRIM_ERANGE, frames_line,
                    "expected a frame count between 1 and %d, found %g", PRIM__TAKE_MAX_FRAMES,
                    frames);
    if (frames * (double)take->n_joints > MAX_SAMPLES)
        return fail(ps, PRIM_ERANGE, frames_line,
                    "%g frames of %zu joints are more than %g joint poses", frames,
                    take->n_joints, MAX_SAMPLES);
    size_t n_frames = (size_t)frames;

    t = prim__lexer_next(lx);
    long time_line = t.line;
    if (!prim__token_is_ci(t, "Frame") ||
        !label_value(ps, prim__lexer_next_on_line(lx), "Time:", &value))
        return fail(ps, PRIM_EFORMAT, t.line,
                    "expected \"Frame Time:\" after the frame count, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    t = value;
    double dt;
    rc = prim__token_double(t, &dt);
    if (rc != 0)
        return fail(ps, rc, time_line, "expected a frame time in seconds, found %s",
                    describe(ps, t, buf, sizeof(buf)));
    if (!(dt >= MIN_FRAME_TIME_S && dt <= MAX_FRAME_TIME_S))
        return fail(ps, PRIM_ERANGE, time_line,
                    "expected a frame time between %g and %g s, found %g s", MIN_FRAME_TIME_S,
                    MAX_FRAME_TIME_S, dt);
    t = prim__lexer_next_on_line(lx);
    if (t.len > 0)
        return fail(ps, PRIM_EFORMAT, time_line, "unexpected %s after the frame time",
                    describe(ps, t, buf, sizeof(buf)));
    take->fps = 1.0 / dt;
    double nearest = round(take->fps);
    if (fabs(take->fps - nearest) <= 1e-4 * take->fps)
        take->fps = nearest;

    /*
     * A frame line holds n_channels values and n_channels separators at least, so the
     * bytes left bound the frames there can be: never allocate for more.
     */
    size_t left = (size_t)(lx->end - lx->p);
    size_t possible = (left + 1) / (2 * ps->n_channels) + 1;
    size_t alloc = n_frames < possible ? n_frames : possible;
    rc = prim__take_alloc_frames(take, alloc);
    if (rc != 0)
        return rc;
    ps->values = prim__reallocarray(NULL, ps->n_channels, sizeof(double));
    ps->col_joint = prim__reallocarray(NULL, ps->n_channels, sizeof(int));
    if (ps->values == NULL || ps->col_joint == NULL)
        return PRIM_ENOMEM;
    for (size_t j = 0; j < take->n_joints; j++)
        for (int c = 0; c < ps->info[j].n_ch; c++)
            ps->col_joint[ps->info[j].col + (size_t)c] = (int)j;

    size_t f = 0;
    while (prim__lexer_more(lx)) {
        if (f == n_frames)
            return fail(ps, PRIM_EFORMAT, lx->line,
                        "expected %zu frames as \"Frames:\" says (line %ld), found more",
                        n_frames, frames_line);
        assert(f < alloc);
        rc = read_frame_line(ps, f, n_frames);
        if (rc != 0)
            return rc;
        if (f == 0)
            for (size_t j = 0; j < take->n_joints; j++)
                ps->info[j].replace_offset = channels_replace_offset(ps, j, ps->values);
        store_frame(ps, f);
        f++;
    }
    if (f < n_frames)
        return fail(ps, PRIM_EFORMAT, lx->line,
                    "file ends after %zu of %zu frames (\"Frames:\" on line %ld)", f, n_frames,
                    frames_line);
    return 0;
}

int
prim__bvh_parse(const char *path, const char *text, size_t len, struct prim_take **out,
                struct prim_error *err)
{
    if (out == NULL || (text == NULL && len > 0))
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a text and a result pointer");
    struct parser ps = {.path = path ? path : "", .err = err};
    prim__lexer_init(&ps.lx, text ? text : "", len);
    ps.take = prim__take_new(path, "bvh");
    if (ps.take == NULL)
        return PRIM_ENOMEM;
    int rc = parse_hierarchy(&ps);
    if (rc == 0)
        rc = measure_rest_pose(&ps);
    if (rc == 0)
        rc = parse_motion(&ps);
    if (rc == 0) {
        prim__take_drop_rest_frame(ps.take);
        rc = prim__take_validate(ps.take, err);
    }
    free(ps.values);
    free(ps.col_joint);
    free(ps.info);
    if (rc != 0) {
        if (rc == PRIM_ENOMEM)
            prim__error(err, rc, ps.path, ps.lx.line, "out of memory");
        prim_take_free(ps.take);
        return rc;
    }
    *out = ps.take;
    return 0;
}

int
prim__bvh_load(const char *path, struct prim_take **out, struct prim_error *err)
{
    if (path == NULL || out == NULL)
        return prim__error(err, PRIM_EINVAL, path, 0, "expected a file name");
    char *text;
    size_t len;
    int rc = prim__file_read(path, &text, &len, err);
    if (rc != 0)
        return rc;
    rc = prim__bvh_parse(path, text, len, out, err);
    free(text);
    return rc;
}

/* ---- Writer ------------------------------------------------------------------------- */

/* %.9g, with values below half the last digit a writer of metres and degrees keeps as 0. */
static void
put_number(FILE *f, double v, const char *sep)
{
    if (fabs(v) < 5e-10)
        v = 0.0;
    fprintf(f, "%s%.9g", sep, v + 0.0);
}

static bool
is_leaf(int joint)
{
    for (int c = 0; c < PRIM_JOINT_COUNT; c++)
        if (prim_joint_parent(c) == joint)
            return false;
    return true;
}

static void
indent(FILE *f, int depth)
{
    for (int i = 0; i < depth; i++)
        fputc('\t', f);
}

/* Writes joint j's block and its children's, in joint order (the contract is pre-order). */
static void
write_joint(FILE *f, const struct prim_clip *clip, int j, int depth)
{
    indent(f, depth);
    fprintf(f, "%s %s\n", j == 0 ? "ROOT" : "JOINT", prim_joint_name(j));
    indent(f, depth);
    fputs("{\n", f);
    indent(f, depth + 1);
    fputs("OFFSET", f);
    for (int k = 0; k < 3; k++)
        put_number(f, j == 0 ? 0.0 : clip->offsets[j][k], " ");
    fputc('\n', f);
    indent(f, depth + 1);
    fputs(j == 0 ? "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                 : "CHANNELS 3 Zrotation Xrotation Yrotation\n",
          f);
    for (int c = j + 1; c < PRIM_JOINT_COUNT; c++)
        if (prim_joint_parent(c) == j)
            write_joint(f, clip, c, depth + 1);
    if (is_leaf(j)) {
        indent(f, depth + 1);
        fputs("End Site\n", f);
        indent(f, depth + 1);
        fputs("{\n", f);
        indent(f, depth + 2);
        fputs("OFFSET", f);
        for (int k = 0; k < 3; k++)
            put_number(f, clip->ends[j][k], " ");
        fputc('\n', f);
        indent(f, depth + 1);
        fputs("}\n", f);
    }
    indent(f, depth);
    fputs("}\n", f);
}

static void
write_bvh(FILE *f, const struct prim_clip *clip)
{
    fputs("HIERARCHY\n", f);
    write_joint(f, clip, PRIM_JOINT_HIPS, 0);
    fprintf(f, "MOTION\nFrames: %zu\nFrame Time: %.9g\n", clip->n_frames, 1.0 / clip->fps);
    for (size_t fr = 0; fr < clip->n_frames; fr++) {
        const double *root = &clip->root[fr * 3];
        for (int k = 0; k < 3; k++)
            put_number(f, root[k], k ? " " : "");
        for (int j = 0; j < PRIM_JOINT_COUNT; j++) {
            double q[4], a[3];
            memcpy(q, &clip->rot[(fr * PRIM_JOINT_COUNT + (size_t)j) * 4], sizeof(q));
            prim__quat_normalize(q);
            prim__quat_to_euler_zxy(a, q);
            for (int k = 0; k < 3; k++)
                put_number(f, a[k] / PRIM_DEG, " ");
        }
        fputc('\n', f);
    }
}

/* write_bvh through prim__file_replace. */
static void
write_bvh_file(FILE *f, const void *clip)
{
    write_bvh(f, clip);
}

static int
save_bvh(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    int rc = prim__clip_check_frames(clip, path, err);
    if (rc != 0)
        return rc;
    locale_t before = prim__c_numbers_begin(); /* "0.5", never "0,5" */
    rc = prim__file_replace(path, write_bvh_file, clip, err);
    prim__c_numbers_end(before);
    return rc;
}

int
prim_clip_save_bvh(const struct prim_clip *clip, const char *path, struct prim_error *err)
{
    prim__error_begin(err);
    return prim__error_done(err, save_bvh(clip, path, err), path);
}
