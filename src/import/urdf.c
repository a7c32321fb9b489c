/*
 * src/import/urdf.c -- sd_model_read_urdf: a URDF robot as a symdyn model.
 *
 * What is read (everything else -- visual, collision, material, mesh,
 * gazebo, transmission, contact, limit, safety_controller, calibration --
 * is skipped):
 *   <robot name>          the model name (mangled to an identifier)
 *   <link name>           with optional <inertial>: <origin xyz rpy>,
 *                         <mass value>, <inertia ixx ixy ixz iyy iyz izz>
 *   <joint name type>     revolute, continuous, prismatic, fixed, with
 *                         <parent link>, <child link>, <origin xyz rpy>,
 *                         <axis xyz> (default 1 0 0, normalised; zero is an
 *                         error for moving joints), <mimic joint multiplier
 *                         offset>, <dynamics damping friction>.
 *
 * How it maps onto the model API:
 *  - one coordinate per revolute/continuous/prismatic joint that is not a
 *    mimic, in file order, named after the joint (mangled: every character
 *    outside [A-Za-z0-9_] becomes '_', a leading digit gets a '_' prefix,
 *    reserved words of the model layer get a '_' suffix; two joints that
 *    mangle to the same name, or a name clashing with another's _dot/_ddot
 *    symbol, are an error);
 *  - one frame per link, chained to its parent link's frame by the joint's
 *    origin, Tx Ty Tz Rz(yaw) Ry(pitch) Rx(roll) (URDF rpy are fixed-axis
 *    roll, pitch, yaw: R = Rz Ry Rx), then the joint motion: Rx/Ry/Rz (or a
 *    rotation about the normalised axis) by the joint value for revolute,
 *    translations along the axis for prismatic, nothing for fixed.  A fixed
 *    joint thus simply chains its child's frame rigidly to the parent, which
 *    gives the same Lagrangian as merging the child body into the parent;
 *  - the root link is the world frame (a fixed base) and contributes
 *    nothing; every other link with a nonzero mass becomes a body on its
 *    frame (on an extra frame "<link>_inertial" when the inertial origin is
 *    rotated).  A link with mass 0 and a nonzero inertia contributes its
 *    rotational inertia; one with neither is a pure frame;
 *  - a mimic joint is no coordinate: its value is multiplier*master + offset
 *    (defaults 1 and 0; chains of mimics are followed, cycles are errors).
 *    Its damping/friction go into the Rayleigh function
 *    1/2 b (dq)^2 + fc |dq| of its own velocity dq = multiplier*master_dot;
 *  - <dynamics damping friction> of a coordinate's joint: viscous and
 *    Coulomb friction on that coordinate;
 *  - gravity 9.81 m/s^2 along -z (sd_model_set_gravity, symdyn --gravity
 *    replace it).  docs/urdf.md is the user's description of all this.
 *
 * Numbers are read by a locale-independent routine; a decimal that fits a
 * 64-bit fraction is an exact rational (0.2025 = 81/400), others are
 * doubles.  Angles of origins within 1e-9 of a multiple of pi/2 are snapped
 * to that exact multiple of pi (1.57079632679 -> pi/2), so that
 * cos(pi/2) = 0 exactly and the structural zeros of the dynamics appear.
 *
 * Every error is "path:line:col: error: ..." (sd_ctx_error_at) at the
 * element or attribute at fault.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "expr/diag.h"
#include "expr/readfile.h"
#include "import/xml.h"
#include "lagrange/model_build.h"

#define UNONE ((size_t)-1)

enum { J_REVOLUTE, J_PRISMATIC, J_FIXED };

typedef struct ulink {
    const char *name;
    size_t elem;
    char *ident;
    size_t parent_joint; /* UNONE for the root */
    size_t first_child;  /* first joint whose parent is this link (file order) */
    int frame;           /* -1: the world frame */
    int visited;
} ulink;

typedef struct ujoint {
    const char *name;
    size_t elem;
    char *ident;
    int type;
    size_t parent, child; /* link indices */
    size_t next_sibling;  /* next joint with the same parent link */
    size_t mimic;         /* joint index of the master, UNONE if none */
    sd_expr *mult, *offset;
    int coord;            /* coordinate index of the joint (or of its final master) */
    sd_expr *value;       /* joint value as an expression of a coordinate */
    int state;            /* mimic resolution: 0 todo, 1 on the path, 2 done */
} ujoint;

typedef struct urdf {
    sd_ctx *ctx;
    sd__xml_doc doc;
    const char *path;
    sd_model *m;
    ulink *links;
    size_t nlinks, linkcap; /* read so far, allocated (an error stops early) */
    ujoint *joints;
    size_t njoints, jointcap;
    size_t *order; /* scratch for sorting */
} urdf;

/* ------------------------------------------------------------------------ */
/* errors                                                                    */

static sd_status uerr_at(urdf *u, sd_status st, int line, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;
static sd_status uerr_at(urdf *u, sd_status st, int line, int col, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    st = sd__verror_at_path(u->ctx, st, u->path, line, col, fmt, ap);
    va_end(ap);
    return st;
}

#define EL(u, e) (&(u)->doc.elems[(e)])

/* A failure inside the model API carries no position: move its message to
 * the element it came from.  The context had no error when we started (we
 * checked), so clearing it loses nothing. */
static sd_status api_fail(urdf *u, size_t e)
{
    char msg[300];
    sd_status st = sd_ctx_status(u->ctx);
    if (st == SD_OK) st = SD_EINVAL;
    if (st == SD_ENOMEM) return st;
    snprintf(msg, sizeof msg, "%s", sd_ctx_errmsg(u->ctx));
    sd_ctx_clear_error(u->ctx);
    return uerr_at(u, st, EL(u, e)->line, EL(u, e)->col, "%s", msg);
}

/* ------------------------------------------------------------------------ */
/* numbers                                                                   */

typedef struct unum {
    sd_expr *e;
    double v;
    int tiny; /* a nonzero literal that is 0 or subnormal as a double */
} unum;

static const int64_t pow10_tab[19] = {1LL, 10LL, 100LL, 1000LL, 10000LL, 100000LL, 1000000LL,
                                      10000000LL, 100000000LL, 1000000000LL, 10000000000LL,
                                      100000000000LL, 1000000000000LL, 10000000000000LL,
                                      100000000000000LL, 1000000000000000LL,
                                      10000000000000000LL, 100000000000000000LL,
                                      1000000000000000000LL};

/* Scans one decimal number at s[*i] ([+-] digits [. digits] [e [+-] digits],
 * digits on at least one side of the point).  0 if there is none or it is
 * out of the double range. */
static int scan_number(sd_ctx *ctx, const char *s, size_t *i, unum *out)
{
    size_t k = *i, ndig = 0, nsig = 0;
    int neg = 0, any = 0;
    uint64_t mant = 0;
    long exp10 = 0, e = 0;
    int eneg = 0;
    int64_t num, den;
    if (s[k] == '+' || s[k] == '-') neg = s[k++] == '-';
    for (; s[k] >= '0' && s[k] <= '9'; k++) {
        any = 1;
        ndig++;
        if (nsig == 0 && s[k] == '0') continue;
        if (nsig < 19) mant = mant * 10 + (uint64_t)(s[k] - '0');
        else exp10++;
        nsig++;
    }
    if (s[k] == '.') {
        k++;
        for (; s[k] >= '0' && s[k] <= '9'; k++) {
            any = 1;
            if (nsig == 0 && s[k] == '0') { exp10--; continue; }
            if (nsig < 19) { mant = mant * 10 + (uint64_t)(s[k] - '0'); exp10--; }
            nsig++;
        }
    }
    (void)ndig;
    if (!any) return 0;
    if (s[k] == 'e' || s[k] == 'E') {
        size_t k0 = k++;
        if (s[k] == '+' || s[k] == '-') eneg = s[k++] == '-';
        if (!(s[k] >= '0' && s[k] <= '9')) { k = k0; goto done; }
        for (; s[k] >= '0' && s[k] <= '9'; k++)
            if (e < 100000) e = e * 10 + (s[k] - '0');
        exp10 += eneg ? -e : e;
    }
done:
    *i = k;
    out->tiny = 0;
    if (mant == 0) {
        out->v = 0.0;
        out->e = sd_expr_int(ctx, 0);
        return out->e != NULL;
    }
    while (mant % 10 == 0 && nsig <= 19) { mant /= 10; exp10++; }
    /* exact when the digits and the power of ten fit 64 bits */
    if (nsig <= 19 && mant < (uint64_t)pow10_tab[18]) {
        if (exp10 >= 0 && exp10 <= 18 && mant <= (uint64_t)(INT64_MAX / pow10_tab[exp10])) {
            num = (int64_t)mant * pow10_tab[exp10];
            den = 1;
            goto exact;
        }
        if (exp10 < 0 && exp10 >= -18) {
            num = (int64_t)mant;
            den = pow10_tab[-exp10];
            goto exact;
        }
    }
    out->v = (double)mant * pow(10.0, (double)exp10);
    if (neg) out->v = -out->v;
    if (!isfinite(out->v)) return 0;
    out->tiny = fabs(out->v) < DBL_MIN;
    out->e = sd_expr_real(ctx, out->v);
    return out->e != NULL;
exact:
    if (neg) num = -num;
    out->v = (double)num / (double)den;
    out->e = sd_expr_rational(ctx, num, den);
    return out->e != NULL;
}

/* Reads exactly n numbers separated by white space from attribute a. */
static sd_status read_numbers(urdf *u, const sd__xml_attr *a, size_t n, unum *out)
{
    const char *s = a->value;
    size_t i = 0, k;
    char shown[64];
    for (k = 0; k < n; k++) {
        while (s[i] == ' ') i++;
        if (!s[i] || !scan_number(u->ctx, s, &i, &out[k])) goto bad;
        if (s[i] && s[i] != ' ') goto bad;
    }
    while (s[i] == ' ') i++;
    if (s[i]) goto bad;
    return SD_OK;
bad:
    if (sd_ctx_status(u->ctx) != SD_OK) return sd_ctx_status(u->ctx);
    snprintf(shown, sizeof shown, "%.40s%s", a->value, strlen(a->value) > 40 ? "..." : "");
    return uerr_at(u, SD_EPARSE, a->vline, a->vcol, "attribute '%s' must be %zu number%s, not '%s'",
                   a->name, n, n == 1 ? "" : "s", shown);
}

/* Required attribute `name` of element e. */
static const sd__xml_attr *need_attr(urdf *u, size_t e, const char *name)
{
    const sd__xml_attr *a = sd__xml_attr_get(&u->doc, e, name);
    if (!a)
        uerr_at(u, SD_EINVAL, EL(u, e)->line, EL(u, e)->col, "<%s> needs the attribute '%s'",
                EL(u, e)->name, name);
    return a;
}

/* An optional attribute of n numbers (defaults: 0, or def if given). */
static sd_status opt_numbers(urdf *u, size_t e, const char *name, size_t n, unum *out,
                             const double *def)
{
    const sd__xml_attr *a = e == SD_XML_NONE ? NULL : sd__xml_attr_get(&u->doc, e, name);
    if (!a) {
        for (size_t k = 0; k < n; k++) {
            double v = def ? def[k] : 0.0;
            out[k].v = v;
            out[k].tiny = 0;
            out[k].e = sd_expr_int(u->ctx, (int64_t)v);
            if (!out[k].e) return sd_ctx_status(u->ctx);
        }
        return SD_OK;
    }
    return read_numbers(u, a, n, out);
}

/* An angle of an origin: snapped to k*pi/2 within 1e-9 (see the top). */
static sd_expr *angle_expr(urdf *u, const unum *a)
{
    const double half_pi = 1.57079632679489661923;
    double k = floor(a->v / half_pi + 0.5);
    if (fabs(k) < 1e6 && fabs(a->v - k * half_pi) <= 1e-9) {
        int64_t ki = (int64_t)k;
        return sd_expr_mul(u->ctx, sd_expr_rational(u->ctx, ki, 2), sd_expr_pi(u->ctx));
    }
    return a->e;
}

/* The first child named `name`; a second one is an error. */
static sd_status single_child(urdf *u, size_t e, const char *name, size_t *out)
{
    size_t c = sd__xml_child(&u->doc, e, name), c2;
    *out = c;
    if (c != SD_XML_NONE && (c2 = sd__xml_next(&u->doc, c, name)) != SD_XML_NONE)
        return uerr_at(u, SD_EINVAL, EL(u, c2)->line, EL(u, c2)->col,
                       "second <%s> in <%s> (first at %d:%d)", name, EL(u, e)->name,
                       EL(u, c)->line, EL(u, c)->col);
    return SD_OK;
}

/* ------------------------------------------------------------------------ */
/* names                                                                     */

/* name as an identifier [A-Za-z_][A-Za-z0-9_]* (see the top).  NULL on
 * out of memory. */
static char *mangle(sd_ctx *ctx, const char *name)
{
    char tmp[208];
    size_t n = strlen(name), o = 0, i;
    char *s;
    if (n > 200) n = 200; /* identifiers stay printable in messages */
    if (n == 0 || (name[0] >= '0' && name[0] <= '9')) tmp[o++] = '_';
    for (i = 0; i < n; i++) {
        char c = name[i];
        tmp[o++] = ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_')
                       ? c
                       : '_';
    }
    tmp[o] = 0;
    /* tmp has the shape of an identifier, so it is refused only for being a
     * reserved word of the model layer (one list, in src/lagrange/model.c) */
    if (!sd__model_valid_name(tmp, o)) {
        tmp[o++] = '_';
        tmp[o] = 0;
    }
    s = sd_ctx_alloc(ctx, o + 1);
    if (s) memcpy(s, tmp, o + 1);
    return s;
}

static void free_str(sd_ctx *ctx, char *s)
{
    if (s) sd_ctx_dealloc(ctx, s, strlen(s) + 1);
}

/* Sorting indices by a string key, ties by index (deterministic). */
typedef struct skey {
    const char *s;
    size_t idx;
} skey;

static int skey_cmp(const void *a, const void *b)
{
    const skey *x = a, *y = b;
    int c = strcmp(x->s, y->s);
    if (c) return c;
    return x->idx < y->idx ? -1 : x->idx > y->idx;
}

/* Index of the string key equal to s in sorted keys, or UNONE. */
static size_t skey_find(const skey *k, size_t n, const char *s)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        int c = strcmp(k[mid].s, s);
        if (c < 0) lo = mid + 1;
        else hi = mid;
    }
    return lo < n && strcmp(k[lo].s, s) == 0 ? k[lo].idx : UNONE;
}

/* ------------------------------------------------------------------------ */
/* reading the elements                                                      */

static sd_status collect(urdf *u, size_t root)
{
    size_t e, nl = 0, nj = 0;
    for (e = sd__xml_child(&u->doc, root, NULL); e != SD_XML_NONE; e = sd__xml_next(&u->doc, e, NULL)) {
        if (strcmp(EL(u, e)->name, "link") == 0) nl++;
        else if (strcmp(EL(u, e)->name, "joint") == 0) nj++;
    }
    if (nl == 0)
        return uerr_at(u, SD_EINVAL, EL(u, root)->line, EL(u, root)->col, "robot has no links");
    u->links = sd_ctx_alloc(u->ctx, nl * sizeof *u->links);
    u->joints = nj ? sd_ctx_alloc(u->ctx, nj * sizeof *u->joints) : NULL;
    u->linkcap = u->links ? nl : 0;
    u->jointcap = u->joints ? nj : 0;
    if (!u->links || (nj && !u->joints)) return sd_ctx_status(u->ctx);
    memset(u->links, 0, nl * sizeof *u->links);
    if (nj) memset(u->joints, 0, nj * sizeof *u->joints);
    for (e = sd__xml_child(&u->doc, root, NULL); e != SD_XML_NONE; e = sd__xml_next(&u->doc, e, NULL)) {
        const sd__xml_attr *a;
        if (strcmp(EL(u, e)->name, "link") == 0) {
            ulink *l = &u->links[u->nlinks++];
            if (!(a = need_attr(u, e, "name"))) return sd_ctx_status(u->ctx);
            l->name = a->value;
            l->elem = e;
            l->parent_joint = l->first_child = UNONE;
            l->frame = -1;
            if (!(l->ident = mangle(u->ctx, a->value))) return sd_ctx_status(u->ctx);
        } else if (strcmp(EL(u, e)->name, "joint") == 0) {
            ujoint *j = &u->joints[u->njoints++];
            const char *t;
            if (!(a = need_attr(u, e, "name"))) return sd_ctx_status(u->ctx);
            j->name = a->value;
            j->elem = e;
            j->parent = j->child = j->next_sibling = j->mimic = UNONE;
            j->coord = -1;
            if (!(j->ident = mangle(u->ctx, a->value))) return sd_ctx_status(u->ctx);
            if (!(a = need_attr(u, e, "type"))) return sd_ctx_status(u->ctx);
            t = a->value;
            if (strcmp(t, "revolute") == 0 || strcmp(t, "continuous") == 0) j->type = J_REVOLUTE;
            else if (strcmp(t, "prismatic") == 0) j->type = J_PRISMATIC;
            else if (strcmp(t, "fixed") == 0) j->type = J_FIXED;
            else if (strcmp(t, "floating") == 0 || strcmp(t, "planar") == 0)
                return uerr_at(u, SD_EINVAL, a->vline, a->vcol,
                               "joint type '%s' is not supported (revolute, continuous, "
                               "prismatic, fixed)", t);
            else
                return uerr_at(u, SD_EINVAL, a->vline, a->vcol, "unknown joint type '%.64s'", t);
        }
    }
    return SD_OK;
}

/* Duplicate names (exact, and after mangling). */
static sd_status check_names(urdf *u)
{
    size_t n = u->nlinks > u->njoints ? u->nlinks : u->njoints, i;
    skey *k = sd_ctx_alloc(u->ctx, (n + 1) * sizeof *k);
    sd_status st = SD_OK;
    if (!k) return sd_ctx_status(u->ctx);
    for (int pass = 0; pass < 4 && st == SD_OK; pass++) {
        int links = pass < 2, mangled = pass & 1;
        size_t cnt = links ? u->nlinks : u->njoints;
        for (i = 0; i < cnt; i++) {
            k[i].idx = i;
            k[i].s = links ? (mangled ? u->links[i].ident : u->links[i].name)
                           : (mangled ? u->joints[i].ident : u->joints[i].name);
        }
        if (cnt) qsort(k, cnt, sizeof *k, skey_cmp);
        for (i = 1; i < cnt; i++) {
            if (strcmp(k[i].s, k[i - 1].s) == 0) {
                size_t a = k[i - 1].idx, b = k[i].idx; /* a < b */
                size_t ea = links ? u->links[a].elem : u->joints[a].elem;
                size_t eb = links ? u->links[b].elem : u->joints[b].elem;
                const char *na = links ? u->links[a].name : u->joints[a].name;
                const char *nb = links ? u->links[b].name : u->joints[b].name;
                if (!mangled)
                    st = uerr_at(u, SD_EINVAL, EL(u, eb)->line, EL(u, eb)->col,
                                 "duplicate %s '%.64s' (first at %d:%d)", links ? "link" : "joint",
                                 nb, EL(u, ea)->line, EL(u, ea)->col);
                else
                    st = uerr_at(u, SD_EINVAL, EL(u, eb)->line, EL(u, eb)->col,
                                 "%s names '%.64s' and '%.64s' (at %d:%d) both become the "
                                 "identifier '%.64s'",
                                 links ? "link" : "joint", nb, na, EL(u, ea)->line,
                                 EL(u, ea)->col, k[i].s);
                break;
            }
        }
    }
    sd_ctx_dealloc(u->ctx, k, (n + 1) * sizeof *k);
    return st;
}

/* Link names to indices; parent/child of every joint; tree checks. */
static sd_status link_up(urdf *u)
{
    skey *k = sd_ctx_alloc(u->ctx, u->nlinks * sizeof *k);
    size_t i, root = UNONE;
    sd_status st = SD_OK;
    if (!k) return sd_ctx_status(u->ctx);
    for (i = 0; i < u->nlinks; i++) k[i].s = u->links[i].name, k[i].idx = i;
    qsort(k, u->nlinks, sizeof *k, skey_cmp);
    for (i = 0; i < u->njoints && st == SD_OK; i++) {
        ujoint *j = &u->joints[i];
        size_t pe, ce;
        const sd__xml_attr *pa, *ca;
        if ((st = single_child(u, j->elem, "parent", &pe)) != SD_OK) break;
        if ((st = single_child(u, j->elem, "child", &ce)) != SD_OK) break;
        if (pe == SD_XML_NONE || ce == SD_XML_NONE) {
            st = uerr_at(u, SD_EINVAL, EL(u, j->elem)->line, EL(u, j->elem)->col,
                         "joint '%.64s' needs a <%s link=\"...\"/>", j->name,
                         pe == SD_XML_NONE ? "parent" : "child");
            break;
        }
        if (!(pa = need_attr(u, pe, "link")) || !(ca = need_attr(u, ce, "link"))) {
            st = sd_ctx_status(u->ctx);
            break;
        }
        j->parent = skey_find(k, u->nlinks, pa->value);
        j->child = skey_find(k, u->nlinks, ca->value);
        if (j->parent == UNONE || j->child == UNONE) {
            const sd__xml_attr *bad = j->parent == UNONE ? pa : ca;
            st = uerr_at(u, SD_EINVAL, bad->vline, bad->vcol,
                         "joint '%.64s' names the missing link '%.64s'", j->name, bad->value);
            break;
        }
        if (j->parent == j->child) {
            st = uerr_at(u, SD_EINVAL, ca->vline, ca->vcol,
                         "joint '%.64s' connects link '%.64s' to itself", j->name, ca->value);
            break;
        }
        if (u->links[j->child].parent_joint != UNONE) {
            const ujoint *o = &u->joints[u->links[j->child].parent_joint];
            st = uerr_at(u, SD_EINVAL, ca->vline, ca->vcol,
                         "link '%.64s' has two parents (joint '%.64s' at %d:%d and joint '%.64s')",
                         ca->value, o->name, EL(u, o->elem)->line, EL(u, o->elem)->col, j->name);
            break;
        }
        u->links[j->child].parent_joint = i;
    }
    sd_ctx_dealloc(u->ctx, k, u->nlinks * sizeof *k);
    if (st != SD_OK) return st;

    /* children lists in file order (appended from the back) */
    for (i = u->njoints; i-- > 0;) {
        ujoint *j = &u->joints[i];
        j->next_sibling = u->links[j->parent].first_child;
        u->links[j->parent].first_child = i;
    }
    for (i = 0; i < u->nlinks; i++) {
        if (u->links[i].parent_joint != UNONE) continue;
        if (root != UNONE) {
            const ulink *r = &u->links[root];
            return uerr_at(u, SD_EINVAL, EL(u, u->links[i].elem)->line,
                           EL(u, u->links[i].elem)->col,
                           "link '%.64s' has no parent joint, but '%.64s' (at %d:%d) is "
                           "already the root: a robot is one tree",
                           u->links[i].name, r->name, EL(u, r->elem)->line, EL(u, r->elem)->col);
        }
        root = i;
    }
    if (root == UNONE) {
        /* every link has a parent: the joints form a cycle */
        const ujoint *j = &u->joints[0];
        return uerr_at(u, SD_EINVAL, EL(u, j->elem)->line, EL(u, j->elem)->col,
                       "no root link: the joints form a cycle (through joint '%.64s')", j->name);
    }
    u->order = sd_ctx_alloc(u->ctx, u->nlinks * sizeof *u->order);
    if (!u->order) return sd_ctx_status(u->ctx);
    /* breadth-first order from the root; a link never reached is on a cycle */
    {
        size_t head = 0, tail = 0;
        u->order[tail++] = root;
        u->links[root].visited = 1;
        while (head < tail) {
            size_t l = u->order[head++], c;
            for (c = u->links[l].first_child; c != UNONE; c = u->joints[c].next_sibling) {
                size_t ch = u->joints[c].child;
                if (!u->links[ch].visited) {
                    u->links[ch].visited = 1;
                    u->order[tail++] = ch;
                }
            }
        }
        if (tail < u->nlinks) {
            for (i = 0; i < u->njoints; i++) {
                if (!u->links[u->joints[i].child].visited) {
                    const ujoint *j = &u->joints[i];
                    return uerr_at(u, SD_EINVAL, EL(u, j->elem)->line, EL(u, j->elem)->col,
                                   "joint '%.64s' is part of a cycle (its links are not "
                                   "reachable from the root link '%.64s')",
                                   j->name, u->links[root].name);
                }
            }
        }
    }
    return SD_OK;
}

/* <mimic>: masters by name; the order of resolution does not matter. */
static sd_status mimics(urdf *u)
{
    skey *k = u->njoints ? sd_ctx_alloc(u->ctx, u->njoints * sizeof *k) : NULL;
    size_t *path = u->njoints ? sd_ctx_alloc(u->ctx, u->njoints * sizeof *path) : NULL;
    size_t i;
    sd_status st = SD_OK;
    if (u->njoints && (!k || !path)) goto out;
    for (i = 0; i < u->njoints; i++) k[i].s = u->joints[i].name, k[i].idx = i;
    if (u->njoints) qsort(k, u->njoints, sizeof *k, skey_cmp); /* k is NULL when there are none */
    for (i = 0; i < u->njoints && st == SD_OK; i++) {
        ujoint *j = &u->joints[i];
        size_t me;
        const sd__xml_attr *a;
        unum v;
        if ((st = single_child(u, j->elem, "mimic", &me)) != SD_OK) break;
        if (me == SD_XML_NONE || j->type == J_FIXED) continue;
        if (!(a = need_attr(u, me, "joint"))) { st = sd_ctx_status(u->ctx); break; }
        j->mimic = skey_find(k, u->njoints, a->value);
        if (j->mimic == UNONE) {
            st = uerr_at(u, SD_EINVAL, a->vline, a->vcol, "mimic of the missing joint '%.64s'",
                         a->value);
            break;
        }
        if (u->joints[j->mimic].type == J_FIXED) {
            st = uerr_at(u, SD_EINVAL, a->vline, a->vcol, "mimic of the fixed joint '%.64s'",
                         a->value);
            break;
        }
        if ((st = opt_numbers(u, me, "multiplier", 1, &v, (const double[]){1.0})) != SD_OK) break;
        j->mult = v.e;
        if ((st = opt_numbers(u, me, "offset", 1, &v, NULL)) != SD_OK) break;
        j->offset = v.e;
    }
    if (st != SD_OK) goto out;
    /* coordinates: joints that move and mimic nobody, in file order */
    for (i = 0; i < u->njoints; i++) {
        ujoint *j = &u->joints[i];
        if (j->type == J_FIXED || j->mimic != UNONE) continue;
        j->coord = sd_model_add_coord(u->m, j->ident, j->type == J_REVOLUTE ? SD_REVOLUTE
                                                                           : SD_PRISMATIC);
        if (j->coord < 0) { st = api_fail(u, j->elem); goto out; }
        j->value = sd_model_q(u->m, (size_t)j->coord);
        j->state = 2;
    }
    /* follow mimic chains iteratively: the path is an explicit stack */
    for (i = 0; i < u->njoints; i++) {
        size_t np = 0, c = i;
        if (u->joints[i].type == J_FIXED || u->joints[i].state == 2) continue;
        while (u->joints[c].state == 0) {
            u->joints[c].state = 1;
            path[np++] = c;
            c = u->joints[c].mimic;
        }
        if (u->joints[c].state == 1) {
            const ujoint *j = &u->joints[c];
            st = uerr_at(u, SD_EINVAL, EL(u, j->elem)->line, EL(u, j->elem)->col,
                         "joint '%.64s' is part of a cycle of <mimic> joints", j->name);
            goto out;
        }
        while (np-- > 0) {
            ujoint *j = &u->joints[path[np]];
            const ujoint *mj = &u->joints[j->mimic];
            j->coord = mj->coord;
            j->value = sd_expr_add(u->ctx, sd_expr_mul(u->ctx, j->mult, mj->value), j->offset);
            if (!j->value) { st = sd_ctx_status(u->ctx); goto out; }
            j->state = 2;
        }
    }
out:
    if (st == SD_OK && sd_ctx_status(u->ctx) != SD_OK) st = sd_ctx_status(u->ctx);
    if (k) sd_ctx_dealloc(u->ctx, k, u->njoints * sizeof *k);
    if (path) sd_ctx_dealloc(u->ctx, path, u->njoints * sizeof *path);
    return st;
}

/* The xforms of <origin xyz rpy> (element may be SD_XML_NONE): appended to x. */
static sd_status origin_xforms(urdf *u, size_t oe, sd_xform *x, size_t *n)
{
    unum xyz[3], rpy[3];
    sd_status st;
    static const sd_xform_kind tk[3] = {SD_TRANS_X, SD_TRANS_Y, SD_TRANS_Z};
    static const sd_xform_kind rk[3] = {SD_ROT_X, SD_ROT_Y, SD_ROT_Z};
    if ((st = opt_numbers(u, oe, "xyz", 3, xyz, NULL)) != SD_OK) return st;
    if ((st = opt_numbers(u, oe, "rpy", 3, rpy, NULL)) != SD_OK) return st;
    for (int k = 0; k < 3; k++) {
        if (sd_expr_is_zero(xyz[k].e)) continue;
        memset(&x[*n], 0, sizeof x[*n]);
        x[*n].kind = tk[k];
        x[*n].amount = xyz[k].e;
        (*n)++;
    }
    for (int k = 2; k >= 0; k--) { /* R = Rz(yaw) Ry(pitch) Rx(roll) */
        sd_expr *ang = angle_expr(u, &rpy[k]);
        if (!ang) return sd_ctx_status(u->ctx);
        if (sd_expr_is_zero(ang)) continue;
        memset(&x[*n], 0, sizeof x[*n]);
        x[*n].kind = rk[k];
        x[*n].amount = ang;
        (*n)++;
    }
    return SD_OK;
}

static sd_status joint_frame(urdf *u, ujoint *j)
{
    sd_xform x[9];
    size_t n = 0, oe, ae;
    sd_status st;
    int f;
    if ((st = single_child(u, j->elem, "origin", &oe)) != SD_OK) return st;
    if ((st = origin_xforms(u, oe, x, &n)) != SD_OK) return st;
    if (j->type != J_FIXED) {
        unum ax[3];
        double nn;
        int unit = -1;
        if ((st = single_child(u, j->elem, "axis", &ae)) != SD_OK) return st;
        if ((st = opt_numbers(u, ae, "xyz", 3, ax, (const double[]){1.0, 0.0, 0.0})) != SD_OK)
            return st;
        {
            /* scaled by the largest component: 1e-200 0 0 is a fine axis, its
             * squared length underflows */
            double big = fmax(fabs(ax[0].v), fmax(fabs(ax[1].v), fabs(ax[2].v)));
            nn = big > 0 && isfinite(big)
                     ? big * sqrt((ax[0].v / big) * (ax[0].v / big) +
                                  (ax[1].v / big) * (ax[1].v / big) +
                                  (ax[2].v / big) * (ax[2].v / big))
                     : 0.0;
        }
        if (!(nn > 0) || !isfinite(nn)) {
            const sd__xml_attr *a = sd__xml_attr_get(&u->doc, ae, "xyz");
            return uerr_at(u, SD_EINVAL, a->vline, a->vcol,
                           "the axis of joint '%.64s' has length zero", j->name);
        }
        /* an axis along x, y or z keeps the elementary (exact) transforms */
        for (int k = 0; k < 3; k++)
            if (!sd_expr_is_zero(ax[k].e) && sd_expr_is_zero(ax[(k + 1) % 3].e) &&
                sd_expr_is_zero(ax[(k + 2) % 3].e))
                unit = k;
        if (j->type == J_REVOLUTE) {
            memset(&x[n], 0, sizeof x[n]);
            if (unit >= 0) {
                x[n].kind = (sd_xform_kind)(SD_ROT_X + unit);
                x[n].amount = ax[unit].v < 0 ? sd_expr_neg(u->ctx, j->value) : j->value;
            } else {
                x[n].kind = SD_ROT_AXIS;
                x[n].amount = j->value;
                for (int k = 0; k < 3; k++) x[n].axis[k] = sd_expr_real(u->ctx, ax[k].v / nn);
            }
            n++;
        } else {
            for (int k = 0; k < 3; k++) {
                if (sd_expr_is_zero(ax[k].e)) continue;
                memset(&x[n], 0, sizeof x[n]);
                x[n].kind = (sd_xform_kind)(SD_TRANS_X + k);
                x[n].amount = unit >= 0 ? (ax[k].v < 0 ? sd_expr_neg(u->ctx, j->value) : j->value)
                                        : sd_expr_mul(u->ctx, sd_expr_real(u->ctx, ax[k].v / nn),
                                                      j->value);
                n++;
            }
        }
        if (sd_ctx_status(u->ctx) != SD_OK) return sd_ctx_status(u->ctx);
    }
    f = sd_model_add_frame(u->m, u->links[j->child].ident, u->links[j->parent].frame, n, x);
    if (f < 0) return api_fail(u, j->elem);
    u->links[j->child].frame = f;
    return SD_OK;
}

static sd_status joint_friction(urdf *u, ujoint *j)
{
    size_t de;
    unum damp, fric;
    sd_status st;
    if (j->type == J_FIXED) return SD_OK;
    if ((st = single_child(u, j->elem, "dynamics", &de)) != SD_OK) return st;
    if (de == SD_XML_NONE) return SD_OK;
    if ((st = opt_numbers(u, de, "damping", 1, &damp, NULL)) != SD_OK) return st;
    if ((st = opt_numbers(u, de, "friction", 1, &fric, NULL)) != SD_OK) return st;
    if (damp.v < 0 || fric.v < 0)
        return uerr_at(u, SD_EINVAL, EL(u, de)->line, EL(u, de)->col,
                       "negative damping or friction of joint '%.64s'", j->name);
    if (j->mimic == UNONE) {
        if (!sd_expr_is_zero(damp.e) && sd_model_add_viscous(u->m, (size_t)j->coord, damp.e) != SD_OK)
            return api_fail(u, de);
        if (!sd_expr_is_zero(fric.e) && sd_model_add_coulomb(u->m, (size_t)j->coord, fric.e) != SD_OK)
            return api_fail(u, de);
    } else if (!sd_expr_is_zero(damp.e) || !sd_expr_is_zero(fric.e)) {
        /* the mimic joint's own velocity: d/dt (mult*master + offset) */
        sd_ctx *c = u->ctx;
        sd_expr *v = sd_expr_dt(c, j->value);
        sd_expr *r = sd_expr_add(c, sd_expr_mul(c, sd_expr_rational(c, 1, 2),
                                                sd_expr_mul(c, damp.e, sd_expr_powi(c, v, 2))),
                                 sd_expr_mul(c, fric.e, sd_expr_func(c, SD_FN_ABS, v)));
        if (!r) return sd_ctx_status(c);
        if (sd_model_add_dissipation(u->m, r) != SD_OK) return api_fail(u, de);
    }
    return SD_OK;
}

static int all_zero(const unum *x, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (x[i].v != 0) return 0;
    return 1;
}

static sd_status link_body(urdf *u, ulink *l)
{
    size_t ie, oe, me, te;
    unum mass, in[6];
    sd_expr *com[3], *I[9], *zero = sd_expr_int(u->ctx, 0);
    sd_status st;
    int frame = l->frame;
    static const char *const inames[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    static const int slot[6][2] = {{0, 0}, {1, 3}, {2, 6}, {4, 4}, {5, 7}, {8, 8}};
    if (!zero) return sd_ctx_status(u->ctx);
    if ((st = single_child(u, l->elem, "inertial", &ie)) != SD_OK) return st;
    if (ie == SD_XML_NONE) return SD_OK;
    if ((st = single_child(u, ie, "origin", &oe)) != SD_OK) return st;
    if ((st = single_child(u, ie, "mass", &me)) != SD_OK) return st;
    if ((st = single_child(u, ie, "inertia", &te)) != SD_OK) return st;
    if (me == SD_XML_NONE || te == SD_XML_NONE)
        return uerr_at(u, SD_EINVAL, EL(u, ie)->line, EL(u, ie)->col,
                       "<inertial> of link '%.64s' needs <mass> and <inertia>", l->name);
    {
        const sd__xml_attr *a = need_attr(u, me, "value");
        if (!a) return sd_ctx_status(u->ctx);
        if ((st = read_numbers(u, a, 1, &mass)) != SD_OK) return st;
        if (mass.v < 0)
            return uerr_at(u, SD_EINVAL, a->vline, a->vcol, "negative mass of link '%.64s'",
                           l->name);
        /* read as 0 it would make the link a massless frame without a word */
        if (mass.tiny)
            return uerr_at(u, SD_EINVAL, a->vline, a->vcol,
                           "mass %.40s of link '%.64s' %s in double precision (the smallest "
                           "normal double is 2.2e-308)",
                           a->value, l->name, mass.v == 0 ? "underflows to 0" : "is subnormal");
    }
    for (int k = 0; k < 6; k++) {
        const sd__xml_attr *a = need_attr(u, te, inames[k]);
        if (!a) return sd_ctx_status(u->ctx);
        if ((st = read_numbers(u, a, 1, &in[k])) != SD_OK) return st;
    }
    /* the root is welded to the world; a link without mass and inertia is a
     * pure frame.  A massless link with an inertia (a foot or sensor link
     * on a fixed joint, often) keeps its rotational inertia: dropping it
     * changed M by exactly that inertia. */
    if (l->parent_joint == UNONE || (mass.v == 0 && all_zero(in, 6))) return SD_OK;
    for (int k = 0; k < 6; k++) I[slot[k][0]] = I[slot[k][1]] = in[k].e;
    {
        unum rpy[3], xyz[3];
        if ((st = opt_numbers(u, oe, "rpy", 3, rpy, NULL)) != SD_OK) return st;
        if ((st = opt_numbers(u, oe, "xyz", 3, xyz, NULL)) != SD_OK) return st;
        if (rpy[0].v == 0 && rpy[1].v == 0 && rpy[2].v == 0) {
            for (int k = 0; k < 3; k++) com[k] = xyz[k].e;
        } else {
            /* a rotated inertial frame: chain it, the body sits at its origin */
            sd_xform x[6];
            size_t n = 0, len = strlen(l->ident);
            char *nm = sd_ctx_alloc(u->ctx, len + 64);
            if (!nm) return sd_ctx_status(u->ctx);
            snprintf(nm, len + 64, "%s_inertial", l->ident);
            for (int tries = 0; sd_model_find_frame(u->m, nm) >= 0 && tries < 32; tries++)
                snprintf(nm, len + 64, "%s_inertial%d", l->ident, tries + 2);
            st = origin_xforms(u, oe, x, &n);
            if (st == SD_OK) {
                frame = sd_model_add_frame(u->m, nm, l->frame, n, x);
                if (frame < 0) st = api_fail(u, ie);
            }
            sd_ctx_dealloc(u->ctx, nm, len + 64);
            if (st != SD_OK) return st;
            for (int k = 0; k < 3; k++) com[k] = zero;
        }
    }
    {
        /* the model's warnings (non-physical inertia) point at <inertial> */
        size_t nw0 = sd_model_nwarnings(u->m);
        if (sd_model_add_body(u->m, l->ident, frame, mass.e, com, I) != SD_OK ||
            sd__model_note_source(u->m, u->path, EL(u, ie)->line, EL(u, ie)->col) != SD_OK)
            return api_fail(u, ie);
        sd__model_locate_warnings(u->m, nw0, u->path, EL(u, ie)->line, EL(u, ie)->col);
    }
    return SD_OK;
}

static sd_status build(urdf *u)
{
    size_t root, i;
    sd_status st;
    const sd__xml_attr *na;
    char *mname;
    sd_expr *g[3];
    root = 0;
    if (strcmp(EL(u, root)->name, "robot") != 0)
        return uerr_at(u, SD_EINVAL, EL(u, root)->line, EL(u, root)->col,
                       "the root element is <%.64s>, expected <robot>", EL(u, root)->name);
    na = sd__xml_attr_get(&u->doc, root, "name");
    mname = mangle(u->ctx, na ? na->value : "robot");
    if (!mname) return sd_ctx_status(u->ctx);
    u->m = sd_model_new(u->ctx, mname);
    free_str(u->ctx, mname);
    if (!u->m) return sd_ctx_status(u->ctx) != SD_OK ? sd_ctx_status(u->ctx) : SD_ENOMEM;
    if ((st = collect(u, root)) != SD_OK) return st;
    if ((st = check_names(u)) != SD_OK) return st;
    if ((st = link_up(u)) != SD_OK) return st;
    if ((st = mimics(u)) != SD_OK) return st;
    /* frames parent before child: breadth-first link order */
    for (i = 1; i < u->nlinks; i++) {
        ulink *l = &u->links[u->order[i]];
        if ((st = joint_frame(u, &u->joints[l->parent_joint])) != SD_OK) return st;
    }
    for (i = 0; i < u->nlinks; i++)
        if ((st = link_body(u, &u->links[i])) != SD_OK) return st;
    for (i = 0; i < u->njoints; i++)
        if ((st = joint_friction(u, &u->joints[i])) != SD_OK) return st;
    g[0] = g[1] = sd_expr_int(u->ctx, 0);
    g[2] = sd_expr_rational(u->ctx, -981, 100);
    if (!g[2] || sd_model_set_gravity(u->m, g) != SD_OK)
        return sd_ctx_status(u->ctx) != SD_OK ? sd_ctx_status(u->ctx) : SD_EINVAL;
    return SD_OK;
}

static void cleanup(urdf *u)
{
    size_t i;
    if (u->links) {
        for (i = 0; i < u->nlinks; i++) free_str(u->ctx, u->links[i].ident);
        sd_ctx_dealloc(u->ctx, u->links, u->linkcap * sizeof *u->links);
    }
    if (u->joints) {
        for (i = 0; i < u->njoints; i++) free_str(u->ctx, u->joints[i].ident);
        sd_ctx_dealloc(u->ctx, u->joints, u->jointcap * sizeof *u->joints);
    }
    if (u->order) sd_ctx_dealloc(u->ctx, u->order, u->nlinks * sizeof *u->order);
    sd__xml_free(&u->doc);
}

sd_model *sd_model_read_urdf(sd_ctx *ctx, const char *path, const char *text, size_t len)
{
    urdf u;
    char *owned = NULL;
    size_t cap = 0;
    sd_status st;
    if (!ctx) return NULL;
    if (sd_ctx_status(ctx) != SD_OK) return NULL;
    if (!path) path = "-";
    if (!text) {
        owned = sd__read_file(ctx, path, SD_XML_MAX_SIZE, &len);
        if (!owned) return NULL;
        cap = len + 1;
        text = owned;
    }
    memset(&u, 0, sizeof u);
    u.ctx = ctx;
    u.path = path;
    st = sd__xml_parse(ctx, path, text, len, &u.doc);
    if (st == SD_OK) st = build(&u);
    if (st == SD_OK && sd_ctx_status(ctx) != SD_OK) st = sd_ctx_status(ctx);
    cleanup(&u);
    if (owned) sd_ctx_dealloc(ctx, owned, cap);
    if (st != SD_OK) {
        sd_model_free(u.m);
        return NULL;
    }
    return u.m;
}
