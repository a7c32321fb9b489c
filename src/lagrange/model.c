/*
 * src/lagrange/model.c -- building and validating models (symdyn/model.h).
 *
 * Everything a model refers to is an expression of its context; the model
 * itself only owns its arrays and name strings.  Validation happens at the
 * call that adds a piece, so that the message can name it (and the model
 * reader can give its line and column).
 */
#include "lagrange/model_internal.h"
#include "expr/diag.h"
#include "expr/numfmt.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Beyond this an inertia symmetry check gives up (and reports the tensor as
 * not provably symmetric) rather than expanding forever on hostile input. */
#define SYM_CHECK_MAX_TERMS 4000

int sd__vec_reserve(sd_ctx *ctx, void **v, size_t *cap, size_t need, size_t elem)
{
    size_t ncap;
    void *nv;
    if (need <= *cap) return 0;
    ncap = *cap ? *cap : 4;
    while (ncap < need) {
        if (ncap > ((size_t)-1) / 2 / elem) {
            sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
            return -1;
        }
        ncap *= 2;
    }
    nv = sd_ctx_realloc(ctx, *v, *cap * elem, ncap * elem);
    if (!nv) return -1;
    *v = nv;
    *cap = ncap;
    return 0;
}

char *sd__strdup(sd_ctx *ctx, const char *s, size_t len)
{
    char *r = sd_ctx_alloc(ctx, len + 1);
    if (!r) return NULL;
    memcpy(r, s, len);
    r[len] = '\0';
    return r;
}

void sd__strfree(sd_ctx *ctx, char *s)
{
    if (s) sd_ctx_dealloc(ctx, s, strlen(s) + 1);
}

static const char *const reserved_names[] = {
    /* function names and pi: the parser gives them their own meaning */
    "sin", "cos", "tan", "exp", "log", "sqrt", "abs", "sign", "pi",
    /* words of the model format that separate clauses of a statement */
    "mass", "at", "com", "inertia", "frame", "parent", "coord", "viscous", "coulomb",
    "ratio", "world", "revolute", "prismatic", "standard", "modified",
};

int sd__model_valid_name(const char *name, size_t len)
{
    size_t i;
    if (len == 0 || len > SD__NAME_MAX) return 0;
    if (!((name[0] >= 'A' && name[0] <= 'Z') || (name[0] >= 'a' && name[0] <= 'z') ||
          name[0] == '_'))
        return 0;
    for (i = 1; i < len; i++) {
        char c = name[i];
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              c == '_'))
            return 0;
    }
    for (i = 0; i < sizeof reserved_names / sizeof reserved_names[0]; i++)
        if (strlen(reserved_names[i]) == len && memcmp(reserved_names[i], name, len) == 0)
            return 0;
    return 1;
}

static sd_status bad_name(sd_model *m, const char *what, const char *name)
{
    size_t len = name ? strlen(name) : 0, limit = strcmp(what, "coordinate") == 0
                                                      ? SD__COORD_NAME_MAX
                                                      : SD__NAME_MAX;
    if (len > limit)
        return sd_ctx_error(m->ctx, SD_EINVAL,
                            "%s name '%.40s...' is %zu characters long: the limit is %zu%s", what,
                            name, len, limit,
                            limit == SD__COORD_NAME_MAX ? " (NAME_ddot must stay within the "
                                                          "255 characters of names)"
                                                        : "");
    return sd_ctx_error(m->ctx, SD_EINVAL, "invalid %s name '%.255s'", what,
                        name ? name : "(null)");
}

sd_model *sd_model_new(sd_ctx *ctx, const char *name)
{
    sd_model *m;
    if (!ctx) return NULL;
    if (!name) name = "model";
    m = sd_ctx_alloc(ctx, sizeof *m);
    if (!m) return NULL;
    memset(m, 0, sizeof *m);
    m->ctx = ctx;
    m->name = sd__strdup(ctx, name, strlen(name));
    m->gravity[0] = m->gravity[1] = m->gravity[2] = sd_expr_int(ctx, 0);
    if (!m->name || !m->gravity[0]) {
        sd_model_free(m);
        return NULL;
    }
    return m;
}

#define VEC_FREE(ctx, vec) sd_ctx_dealloc((ctx), (vec).v, (vec).cap * sizeof(*(vec).v))

void sd_model_free(sd_model *m)
{
    sd_ctx *ctx;
    size_t i;
    if (!m) return;
    ctx = m->ctx;
    for (i = 0; i < m->coords.n; i++) sd__strfree(ctx, m->coords.v[i].name);
    for (i = 0; i < m->params.n; i++) sd__strfree(ctx, m->params.v[i].name);
    for (i = 0; i < m->consts.n; i++) sd__strfree(ctx, m->consts.v[i].name);
    for (i = 0; i < m->points.n; i++) sd__strfree(ctx, m->points.v[i].name);
    for (i = 0; i < m->bodies.n; i++) sd__strfree(ctx, m->bodies.v[i].name);
    for (i = 0; i < m->frames.n; i++) {
        sd__strfree(ctx, m->frames.v[i].name);
        sd_ctx_dealloc(ctx, m->frames.v[i].x, m->frames.v[i].n * sizeof(sd_xform));
    }
    for (i = 0; i < m->warnings.n; i++) sd__strfree(ctx, m->warnings.v[i]);
    for (i = 0; i < m->sources.n; i++) sd__strfree(ctx, m->sources.v[i]);
    for (i = 0; i < SD__ITEM_KINDS; i++) VEC_FREE(ctx, m->at[i]);
    VEC_FREE(ctx, m->sources);
    VEC_FREE(ctx, m->coords);
    VEC_FREE(ctx, m->params);
    VEC_FREE(ctx, m->consts);
    VEC_FREE(ctx, m->points);
    VEC_FREE(ctx, m->frames);
    VEC_FREE(ctx, m->bodies);
    VEC_FREE(ctx, m->motors);
    VEC_FREE(ctx, m->kinetic);
    VEC_FREE(ctx, m->potential);
    VEC_FREE(ctx, m->dissipation);
    VEC_FREE(ctx, m->warnings);
    sd__strfree(ctx, m->name);
    sd_ctx_dealloc(ctx, m, sizeof *m);
}

sd_ctx *sd_model_ctx(const sd_model *m) { return m ? m->ctx : NULL; }
const char *sd_model_name(const sd_model *m) { return m ? m->name : NULL; }

sd_status sd__model_set_name(sd_model *m, const char *name, size_t len)
{
    char *s = sd__strdup(m->ctx, name, len);
    if (!s) return sd_ctx_status(m->ctx);
    sd__strfree(m->ctx, m->name);
    m->name = s;
    return SD_OK;
}

/* ---- source positions ---------------------------------------------------- */

sd_status sd__model_note_source(sd_model *m, const char *path, int line, int col)
{
    const size_t count[SD__ITEM_KINDS] = {m->points.n,    m->bodies.n, m->kinetic.n,
                                          m->potential.n, m->params.n, m->consts.n};
    sd__srcpos at;
    size_t k;
    if (!path) path = "-";
    if (!m->sources.n || strcmp(m->sources.v[m->sources.n - 1], path) != 0) {
        char *p = sd__strdup(m->ctx, path, strlen(path));
        if (!p || SD__VEC_PUSH(m->ctx, m->sources, p) != 0) {
            sd__strfree(m->ctx, p);
            return sd_ctx_status(m->ctx);
        }
    }
    at.src = m->sources.n, at.line = line, at.col = col;
    for (k = 0; k < SD__ITEM_KINDS; k++)
        while (m->at[k].n < count[k])
            if (SD__VEC_PUSH(m->ctx, m->at[k], at) != 0) return sd_ctx_status(m->ctx);
    return SD_OK;
}

const char *sd__model_item_source(const sd_model *m, sd__item_kind kind, size_t i, int *line,
                                  int *col)
{
    const sd__srcpos *at;
    if ((unsigned)kind >= SD__ITEM_KINDS || i >= m->at[kind].n) return NULL;
    at = &m->at[kind].v[i];
    if (!at->src) return NULL;
    *line = at->line, *col = at->col;
    return m->sources.v[at->src - 1];
}

sd_status sd__model_check_range(const sd_model *m, double limit, const char *range)
{
    size_t i, n = m->params.n + m->consts.n;
    for (i = 0; i < n; i++) {
        int isp = i < m->params.n, line = 0, col = 0;
        size_t k = isp ? i : i - m->params.n;
        const char *name = isp ? m->params.v[k].name : m->consts.v[k].name, *path;
        char num[SD__FMT_DOUBLE_MAX];
        double v;
        if (isp && !m->params.v[k].has_default) continue;
        if (!isp && !sd_expr_is_number(m->consts.v[k].value)) continue;
        v = isp ? m->params.v[k].def : sd_expr_number_to_double(m->consts.v[k].value);
        if (fabs(v) <= limit) continue;
        sd__fmt_double(num, v, 0);
        path = sd__model_item_source(m, isp ? SD__ITEM_PARAM : SD__ITEM_CONST, k, &line, &col);
        if (path)
            return sd__error_at_path(m->ctx, SD_EINVAL, path, line, col, "%s '%.255s' = %s is outside %s",
                                     isp ? "parameter" : "constant", name, num, range);
        return sd_ctx_error(m->ctx, SD_EINVAL, "%s '%.255s' = %s is outside %s",
                            isp ? "parameter" : "constant", name, num, range);
    }
    return SD_OK;
}

/* ---- warnings ----------------------------------------------------------- */

static void add_warning(sd_model *m, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void add_warning(sd_model *m, const char *fmt, ...)
{
    char buf[512];
    char *s;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    s = sd__strdup(m->ctx, buf, strlen(buf));
    if (s && SD__VEC_PUSH(m->ctx, m->warnings, s) != 0) sd__strfree(m->ctx, s);
}

size_t sd_model_nwarnings(const sd_model *m) { return m ? m->warnings.n : 0; }

const char *sd_model_warning(const sd_model *m, size_t i)
{
    return m && i < m->warnings.n ? m->warnings.v[i] : NULL;
}

void sd__model_locate_warnings(sd_model *m, size_t from, const char *path, int line, int col)
{
    char prefix[600];
    size_t i, lp;
    snprintf(prefix, sizeof prefix, "%.500s:%d:%d: warning: ", path ? path : "-", line, col);
    lp = strlen(prefix);
    for (i = from; i < m->warnings.n; i++) {
        size_t lw = strlen(m->warnings.v[i]);
        char *s = sd_ctx_alloc(m->ctx, lp + lw + 1);
        if (!s) return;
        memcpy(s, prefix, lp);
        memcpy(s + lp, m->warnings.v[i], lw + 1);
        sd__strfree(m->ctx, m->warnings.v[i]);
        m->warnings.v[i] = s;
    }
}

/* ---- names and symbols -------------------------------------------------- */

sd_expr *sd_model_lookup(const sd_model *m, const char *name, size_t len)
{
    size_t i;
    if (!m || !name) return NULL;
    for (i = 0; i < m->coords.n; i++) {
        const sd__coord *c = &m->coords.v[i];
        size_t lc = strlen(c->name);
        if (len < lc || memcmp(name, c->name, lc) != 0) continue;
        if (len == lc) return c->q;
        if (len == lc + 4 && memcmp(name + lc, "_dot", 4) == 0) return c->qd;
        if (len == lc + 5 && memcmp(name + lc, "_ddot", 5) == 0) return c->qdd;
    }
    for (i = 0; i < m->params.n; i++)
        if (strlen(m->params.v[i].name) == len && memcmp(m->params.v[i].name, name, len) == 0)
            return m->params.v[i].sym;
    for (i = 0; i < m->consts.n; i++)
        if (strlen(m->consts.v[i].name) == len && memcmp(m->consts.v[i].name, name, len) == 0)
            return m->consts.v[i].value;
    return NULL;
}

static int name_taken(const sd_model *m, const char *name)
{
    return sd_model_lookup(m, name, strlen(name)) != NULL;
}

/* The velocity or acceleration symbol occurring in e, or NULL. */
static sd_expr *motion_symbol(const sd_model *m, sd_expr *e)
{
    size_t i;
    for (i = 0; i < m->coords.n; i++) {
        if (sd_expr_has(m->ctx, e, m->coords.v[i].qd)) return m->coords.v[i].qd;
        if (sd_expr_has(m->ctx, e, m->coords.v[i].qdd)) return m->coords.v[i].qdd;
    }
    return NULL;
}

static sd_expr *accel_symbol(const sd_model *m, sd_expr *e)
{
    size_t i;
    for (i = 0; i < m->coords.n; i++)
        if (sd_expr_has(m->ctx, e, m->coords.v[i].qdd)) return m->coords.v[i].qdd;
    return NULL;
}

static sd_status check_static(sd_model *m, sd_expr *e, const char *what, const char *name)
{
    sd_expr *s;
    if (!e) {
        if (sd_ctx_status(m->ctx) != SD_OK) return sd_ctx_status(m->ctx);
        return sd_ctx_error(m->ctx, SD_EINVAL, "%s of '%.255s' is NULL", what, name);
    }
    s = motion_symbol(m, e);
    if (s)
        return sd_ctx_error(m->ctx, SD_EINVAL,
                            "%s of '%.255s' depends on the %s '%.255s' (only coordinates allowed)",
                            what, name,
                            strstr(sd_expr_name(s), "_ddot") ? "acceleration" : "velocity",
                            sd_expr_name(s));
    return SD_OK;
}

static char *concat(sd_ctx *ctx, const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    char *s = sd_ctx_alloc(ctx, la + lb + 1);
    if (!s) return NULL;
    memcpy(s, a, la);
    memcpy(s + la, b, lb + 1);
    return s;
}

/* ---- coordinates, parameters, constants -------------------------------- */

int sd_model_add_coord(sd_model *m, const char *name, sd_coord_kind kind)
{
    sd__coord c;
    char *nd = NULL, *ndd = NULL;
    if (!m) return -1;
    if (!name || !sd__model_valid_name(name, strlen(name)) || strlen(name) > SD__COORD_NAME_MAX) {
        bad_name(m, "coordinate", name);
        return -1;
    }
    if (kind != SD_REVOLUTE && kind != SD_PRISMATIC) {
        sd_ctx_error(m->ctx, SD_EINVAL, "invalid kind of coordinate '%.255s'", name);
        return -1;
    }
    memset(&c, 0, sizeof c);
    nd = concat(m->ctx, name, "_dot");
    ndd = concat(m->ctx, name, "_ddot");
    if (!nd || !ndd) goto fail;
    if (name_taken(m, name) || name_taken(m, nd) || name_taken(m, ndd)) {
        sd_ctx_error(m->ctx, SD_EINVAL, "duplicate name '%.255s'",
                     name_taken(m, name) ? name : name_taken(m, nd) ? nd : ndd);
        goto fail;
    }
    c.kind = kind;
    c.actuated = !m->actuated_explicit;
    c.q = sd_expr_sym(m->ctx, name);
    c.qd = sd_expr_sym(m->ctx, nd);
    c.qdd = sd_expr_sym(m->ctx, ndd);
    if (!c.q || !c.qd || !c.qdd) goto fail;
    if (sd_expr_set_time_derivative(m->ctx, c.q, c.qd) != SD_OK ||
        sd_expr_set_time_derivative(m->ctx, c.qd, c.qdd) != SD_OK)
        goto fail;
    c.name = sd__strdup(m->ctx, name, strlen(name));
    if (!c.name) goto fail;
    if (SD__VEC_PUSH(m->ctx, m->coords, c) != 0) {
        sd__strfree(m->ctx, c.name);
        goto fail;
    }
    sd__strfree(m->ctx, nd);
    sd__strfree(m->ctx, ndd);
    return (int)(m->coords.n - 1);
fail:
    sd__strfree(m->ctx, nd);
    sd__strfree(m->ctx, ndd);
    return -1;
}

size_t sd_model_ncoords(const sd_model *m) { return m ? m->coords.n : 0; }
sd_expr *sd_model_q(const sd_model *m, size_t i)
{
    return m && i < m->coords.n ? m->coords.v[i].q : NULL;
}
sd_expr *sd_model_qd(const sd_model *m, size_t i)
{
    return m && i < m->coords.n ? m->coords.v[i].qd : NULL;
}
sd_expr *sd_model_qdd(const sd_model *m, size_t i)
{
    return m && i < m->coords.n ? m->coords.v[i].qdd : NULL;
}
sd_coord_kind sd_model_coord_kind(const sd_model *m, size_t i)
{
    return m && i < m->coords.n ? m->coords.v[i].kind : SD_REVOLUTE;
}

sd_expr *sd_model_add_param(sd_model *m, const char *name, int has_default,
                            double default_value)
{
    sd__param p;
    if (!m) return NULL;
    if (!name || !sd__model_valid_name(name, strlen(name))) {
        bad_name(m, "parameter", name);
        return NULL;
    }
    if (name_taken(m, name)) {
        sd_ctx_error(m->ctx, SD_EINVAL, "duplicate name '%.255s'", name);
        return NULL;
    }
    if (has_default && !isfinite(default_value)) {
        sd_ctx_error(m->ctx, SD_EINVAL, "default of parameter '%.255s' is not finite", name);
        return NULL;
    }
    p.sym = sd_expr_sym(m->ctx, name);
    if (!p.sym) return NULL;
    p.has_default = has_default != 0;
    p.def = has_default ? default_value : 0.0;
    p.name = sd__strdup(m->ctx, name, strlen(name));
    if (!p.name) return NULL;
    if (SD__VEC_PUSH(m->ctx, m->params, p) != 0) {
        sd__strfree(m->ctx, p.name);
        return NULL;
    }
    return p.sym;
}

size_t sd_model_nparams(const sd_model *m) { return m ? m->params.n : 0; }
sd_expr *sd_model_param(const sd_model *m, size_t i)
{
    return m && i < m->params.n ? m->params.v[i].sym : NULL;
}
int sd_model_param_default(const sd_model *m, size_t i, double *value)
{
    if (!m || i >= m->params.n || !m->params.v[i].has_default) return 0;
    if (value) *value = m->params.v[i].def;
    return 1;
}

sd_status sd_model_add_constant(sd_model *m, const char *name, sd_expr *value)
{
    sd__const c;
    if (!m) return SD_EINVAL;
    if (!name || !sd__model_valid_name(name, strlen(name))) return bad_name(m, "constant", name);
    if (!value) {
        if (sd_ctx_status(m->ctx) != SD_OK) return sd_ctx_status(m->ctx);
        return sd_ctx_error(m->ctx, SD_EINVAL, "value of constant '%.255s' is NULL", name);
    }
    if (name_taken(m, name))
        return sd_ctx_error(m->ctx, SD_EINVAL, "duplicate name '%.255s'", name);
    c.value = value;
    c.name = sd__strdup(m->ctx, name, strlen(name));
    if (!c.name) return sd_ctx_status(m->ctx);
    if (SD__VEC_PUSH(m->ctx, m->consts, c) != 0) {
        sd__strfree(m->ctx, c.name);
        return sd_ctx_status(m->ctx);
    }
    return SD_OK;
}

sd_status sd_model_set_gravity(sd_model *m, sd_expr *const g[3])
{
    int k;
    if (!m || !g) return m ? sd_ctx_error(m->ctx, SD_EINVAL, "gravity is NULL") : SD_EINVAL;
    for (k = 0; k < 3; k++) {
        sd_status st = check_static(m, g[k], "gravity component", "gravity");
        if (st != SD_OK) return st;
    }
    for (k = 0; k < 3; k++) m->gravity[k] = g[k];
    return SD_OK;
}

/* ---- masses ------------------------------------------------------------- */

static sd_status check_mass(sd_model *m, sd_expr *mass, const char *name, int allow_zero)
{
    sd_status st = check_static(m, mass, "mass", name);
    if (st != SD_OK) return st;
    if (sd_expr_is_number(mass)) {
        double v = sd_expr_number_to_double(mass);
        if (v < 0 || (v == 0 && !allow_zero))
            return sd_ctx_error(m->ctx, SD_EINVAL, "mass of '%.255s' must be positive", name);
    }
    return SD_OK;
}

static int mass_name_taken(const sd_model *m, const char *name)
{
    size_t i;
    for (i = 0; i < m->points.n; i++)
        if (strcmp(m->points.v[i].name, name) == 0) return 1;
    for (i = 0; i < m->bodies.n; i++)
        if (strcmp(m->bodies.v[i].name, name) == 0) return 1;
    return 0;
}

sd_status sd_model_add_point_mass(sd_model *m, const char *name, sd_expr *mass,
                                  sd_expr *const pos[3])
{
    sd__point p;
    sd_status st;
    int k;
    if (!m) return SD_EINVAL;
    if (!name || !sd__model_valid_name(name, strlen(name))) return bad_name(m, "point", name);
    if (mass_name_taken(m, name))
        return sd_ctx_error(m->ctx, SD_EINVAL, "duplicate name '%.255s'", name);
    if ((st = check_mass(m, mass, name, 0)) != SD_OK) return st;
    if (!pos) return sd_ctx_error(m->ctx, SD_EINVAL, "position of '%.255s' is NULL", name);
    for (k = 0; k < 3; k++)
        if ((st = check_static(m, pos[k], "position", name)) != SD_OK) return st;
    p.mass = mass;
    for (k = 0; k < 3; k++) p.pos[k] = pos[k];
    p.name = sd__strdup(m->ctx, name, strlen(name));
    if (!p.name) return sd_ctx_status(m->ctx);
    if (SD__VEC_PUSH(m->ctx, m->points, p) != 0) {
        sd__strfree(m->ctx, p.name);
        return sd_ctx_status(m->ctx);
    }
    return SD_OK;
}

/* ---- frames ------------------------------------------------------------- */

int sd_model_find_frame(const sd_model *m, const char *name)
{
    size_t i;
    if (!m || !name) return -1;
    for (i = 0; i < m->frames.n; i++)
        if (strcmp(m->frames.v[i].name, name) == 0) return (int)i;
    return -1;
}

int sd_model_add_frame(sd_model *m, const char *name, int parent, size_t n,
                       const sd_xform *xforms)
{
    sd__frame f;
    size_t i;
    if (!m) return -1;
    if (!name || !sd__model_valid_name(name, strlen(name))) {
        bad_name(m, "frame", name);
        return -1;
    }
    if (sd_model_find_frame(m, name) >= 0) {
        sd_ctx_error(m->ctx, SD_EINVAL, "duplicate frame name '%.255s'", name);
        return -1;
    }
    if (parent < -1 || (parent >= 0 && (size_t)parent >= m->frames.n)) {
        sd_ctx_error(m->ctx, SD_EINVAL, "frame '%.255s': no parent frame %d", name, parent);
        return -1;
    }
    if (n > 0 && !xforms) {
        sd_ctx_error(m->ctx, SD_EINVAL, "frame '%.255s': transforms are NULL", name);
        return -1;
    }
    if (n > ((size_t)1 << 20)) {
        sd_ctx_error(m->ctx, SD_EINVAL, "frame '%.255s': too many transforms", name);
        return -1;
    }
    for (i = 0; i < n; i++) {
        const sd_xform *x = &xforms[i];
        /* one unsigned test: with -fshort-enums (arm-none-eabi) the enum is
         * unsigned char and a test of < 0 is a -Wtype-limits error */
        if ((unsigned)x->kind > (unsigned)SD_ROT_AXIS) {
            sd_ctx_error(m->ctx, SD_EINVAL, "frame '%.255s': invalid transform kind", name);
            return -1;
        }
        if (check_static(m, x->amount, "transform", name) != SD_OK) return -1;
        if (x->kind == SD_ROT_AXIS) {
            int k, allnum = 1;
            double nn = 0;
            for (k = 0; k < 3; k++) {
                if (check_static(m, x->axis[k], "rotation axis", name) != SD_OK) return -1;
                if (!sd_expr_is_number(x->axis[k]))
                    allnum = 0;
                else
                    nn += sd_expr_number_to_double(x->axis[k]) *
                          sd_expr_number_to_double(x->axis[k]);
            }
            if (allnum && fabs(nn - 1.0) > 1e-9) {
                sd_ctx_error(m->ctx, SD_EINVAL,
                             "frame '%.255s': rotation axis is not a unit vector", name);
                return -1;
            }
        }
    }
    f.parent = parent;
    f.n = n;
    f.x = NULL;
    if (n) {
        f.x = sd_ctx_alloc(m->ctx, n * sizeof(sd_xform));
        if (!f.x) return -1;
        memcpy(f.x, xforms, n * sizeof(sd_xform));
    }
    f.name = sd__strdup(m->ctx, name, strlen(name));
    if (!f.name || SD__VEC_PUSH(m->ctx, m->frames, f) != 0) {
        sd__strfree(m->ctx, f.name);
        sd_ctx_dealloc(m->ctx, f.x, n * sizeof(sd_xform));
        return -1;
    }
    return (int)(m->frames.n - 1);
}

int sd_model_add_dh_frame(sd_model *m, const char *name, int parent, sd_dh_convention conv,
                          size_t coord, sd_expr *a, sd_expr *alpha, sd_expr *d,
                          sd_expr *theta, sd_expr *offset)
{
    sd_xform x[4];
    sd_expr *zero, *q, *th, *dd;
    if (!m) return -1;
    zero = sd_expr_int(m->ctx, 0);
    if (!zero) return -1;
    if (coord >= m->coords.n) {
        sd_ctx_error(m->ctx, SD_EINVAL, "DH frame '%.255s': no coordinate %zu",
                     name ? name : "(null)", coord);
        return -1;
    }
    if (conv != SD_DH_STANDARD && conv != SD_DH_MODIFIED) {
        sd_ctx_error(m->ctx, SD_EINVAL, "DH frame '%.255s': invalid convention",
                     name ? name : "(null)");
        return -1;
    }
    if (!a) a = zero;
    if (!alpha) alpha = zero;
    if (!d) d = zero;
    if (!theta) theta = zero;
    if (!offset) offset = zero;
    q = sd_expr_add(m->ctx, m->coords.v[coord].q, offset);
    if (!q) return -1;
    if (m->coords.v[coord].kind == SD_REVOLUTE) {
        if (!sd_expr_is_zero(theta)) {
            sd_ctx_error(m->ctx, SD_EINVAL,
                         "DH frame '%.255s': theta must be 0 for a revolute joint (use offset)",
                         name ? name : "(null)");
            return -1;
        }
        th = q;
        dd = d;
    } else {
        if (!sd_expr_is_zero(d)) {
            sd_ctx_error(m->ctx, SD_EINVAL,
                         "DH frame '%.255s': d must be 0 for a prismatic joint (use offset)",
                         name ? name : "(null)");
            return -1;
        }
        th = theta;
        dd = q;
    }
    memset(x, 0, sizeof x);
    if (conv == SD_DH_STANDARD) {
        x[0].kind = SD_ROT_Z, x[0].amount = th;
        x[1].kind = SD_TRANS_Z, x[1].amount = dd;
        x[2].kind = SD_TRANS_X, x[2].amount = a;
        x[3].kind = SD_ROT_X, x[3].amount = alpha;
    } else {
        x[0].kind = SD_ROT_X, x[0].amount = alpha;
        x[1].kind = SD_TRANS_X, x[1].amount = a;
        x[2].kind = SD_ROT_Z, x[2].amount = th;
        x[3].kind = SD_TRANS_Z, x[3].amount = dd;
    }
    return sd_model_add_frame(m, name, parent, 4, x);
}

/* ---- rigid bodies ------------------------------------------------------- */

/* Eigenvalues of a symmetric 3x3 matrix (closed form, Smith 1961). */
static void sym_eigen3(const double a[9], double ev[3])
{
    double p1 = a[1] * a[1] + a[2] * a[2] + a[5] * a[5];
    double q = (a[0] + a[4] + a[8]) / 3.0, p2, p, b[9], r, phi;
    int i;
    if (p1 == 0.0) {
        ev[0] = a[0], ev[1] = a[4], ev[2] = a[8];
        return;
    }
    p2 = (a[0] - q) * (a[0] - q) + (a[4] - q) * (a[4] - q) + (a[8] - q) * (a[8] - q) + 2 * p1;
    p = sqrt(p2 / 6.0);
    for (i = 0; i < 9; i++) b[i] = (a[i] - (i % 4 == 0 ? q : 0.0)) / p;
    r = (b[0] * (b[4] * b[8] - b[5] * b[7]) - b[1] * (b[3] * b[8] - b[5] * b[6]) +
         b[2] * (b[3] * b[7] - b[4] * b[6])) / 2.0;
    if (r <= -1)
        phi = 3.14159265358979323846 / 3.0;
    else if (r >= 1)
        phi = 0;
    else
        phi = acos(r) / 3.0;
    ev[0] = q + 2 * p * cos(phi);
    ev[2] = q + 2 * p * cos(phi + 2.0 * 3.14159265358979323846 / 3.0);
    ev[1] = 3 * q - ev[0] - ev[2];
}

static int entries_equal(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *dif, *n;
    if (a == b) return 1;
    dif = sd_expr_sub(ctx, a, b);
    n = sd_expr_normal_bounded(ctx, dif, SYM_CHECK_MAX_TERMS);
    if (!n) return -1;
    return sd_expr_is_zero(n);
}

sd_status sd_model_add_body(sd_model *m, const char *name, int frame, sd_expr *mass,
                            sd_expr *const com[3], sd_expr *const inertia[9])
{
    sd__body b;
    sd_status st;
    int k, allnum = 1, allzero = 1;
    static const int pairs[3][2] = {{1, 3}, {2, 6}, {5, 7}};
    if (!m) return SD_EINVAL;
    if (!name || !sd__model_valid_name(name, strlen(name))) return bad_name(m, "body", name);
    if (mass_name_taken(m, name))
        return sd_ctx_error(m->ctx, SD_EINVAL, "duplicate name '%.255s'", name);
    if (frame < 0 || (size_t)frame >= m->frames.n)
        return sd_ctx_error(m->ctx, SD_EINVAL, "body '%.255s': no frame %d", name, frame);
    if (!com || !inertia)
        return sd_ctx_error(m->ctx, SD_EINVAL, "body '%.255s': com or inertia is NULL", name);
    if ((st = check_mass(m, mass, name, 1)) != SD_OK) return st;
    for (k = 0; k < 3; k++)
        if ((st = check_static(m, com[k], "centre of mass", name)) != SD_OK) return st;
    for (k = 0; k < 9; k++) {
        if ((st = check_static(m, inertia[k], "inertia", name)) != SD_OK) return st;
        if (!sd_expr_is_number(inertia[k])) allnum = 0;
        if (!sd_expr_is_zero(inertia[k])) allzero = 0;
    }
    for (k = 0; k < 3; k++) {
        int eq = entries_equal(m->ctx, inertia[pairs[k][0]], inertia[pairs[k][1]]);
        if (eq < 0) return sd_ctx_status(m->ctx);
        if (!eq)
            return sd_ctx_error(m->ctx, SD_EINVAL,
                                "inertia tensor of '%.255s' is not symmetric (entry %d,%d "
                                "differs from %d,%d)",
                                name, pairs[k][0] / 3 + 1, pairs[k][0] % 3 + 1,
                                pairs[k][1] / 3 + 1, pairs[k][1] % 3 + 1);
    }
    if (sd_expr_is_zero(mass)) {
        if (allzero)
            return sd_ctx_error(m->ctx, SD_EINVAL, "mass of '%.255s' must be positive", name);
        add_warning(m, "body '%.255s' has zero mass: only its rotational inertia counts", name);
    }
    if (allnum) {
        double a[9], ev[3], scale = 0;
        for (k = 0; k < 9; k++) {
            a[k] = sd_expr_number_to_double(inertia[k]);
            if (fabs(a[k]) > scale) scale = fabs(a[k]);
        }
        sym_eigen3(a, ev);
        /* Real robot files (CAD exports) carry tiny non-physical tensors on
         * parts that hardly matter; the dynamics stay well defined, so this
         * is a warning with the numbers, as in the libraries users compare
         * with.  Callers that want to refuse it check the warnings (the CLI's
         * --strict). */
        for (k = 0; k < 3; k++)
            if (ev[k] < -1e-12 * (scale > 1 ? scale : 1)) {
                char e0[SD__FMT_DOUBLE_MAX], e1[SD__FMT_DOUBLE_MAX], e2[SD__FMT_DOUBLE_MAX];
                add_warning(m,
                            "inertia tensor of '%.255s' has a negative principal moment "
                            "(principal moments %s, %s, %s): not physically realisable",
                            name, sd__fmt_double(e0, ev[0], 6), sd__fmt_double(e1, ev[1], 6),
                            sd__fmt_double(e2, ev[2], 6));
                break;
            }
        /* a negative moment already said "not realisable": one warning */
        for (k = k < 3 ? 3 : 0; k < 3; k++)
            if (ev[k] > ev[(k + 1) % 3] + ev[(k + 2) % 3] + 1e-12 * (scale > 1 ? scale : 1)) {
                char e0[SD__FMT_DOUBLE_MAX], e1[SD__FMT_DOUBLE_MAX], e2[SD__FMT_DOUBLE_MAX];
                add_warning(m,
                            "inertia tensor of '%.255s' violates the triangle inequality "
                            "(principal moments %s > %s + %s): not physically realisable",
                            name, sd__fmt_double(e0, ev[k], 6),
                            sd__fmt_double(e1, ev[(k + 1) % 3], 6),
                            sd__fmt_double(e2, ev[(k + 2) % 3], 6));
                break;
            }
    }
    b.frame = frame;
    b.mass = mass;
    b.moments = NULL;
    for (k = 0; k < 3; k++) b.com[k] = com[k];
    for (k = 0; k < 9; k++) b.inertia[k] = inertia[k];
    b.name = sd__strdup(m->ctx, name, strlen(name));
    if (!b.name) return sd_ctx_status(m->ctx);
    if (SD__VEC_PUSH(m->ctx, m->bodies, b) != 0) {
        sd__strfree(m->ctx, b.name);
        return sd_ctx_status(m->ctx);
    }
    return SD_OK;
}

/* ---- energies, friction, motors, actuation ----------------------------- */

sd_status sd_model_add_kinetic(sd_model *m, sd_expr *t)
{
    sd_expr *s;
    if (!m) return SD_EINVAL;
    if (!t) return sd_ctx_status(m->ctx) != SD_OK ? sd_ctx_status(m->ctx)
                                                 : sd_ctx_error(m->ctx, SD_EINVAL,
                                                                "kinetic term is NULL");
    if ((s = accel_symbol(m, t)) != NULL)
        return sd_ctx_error(m->ctx, SD_EINVAL,
                            "kinetic term depends on the acceleration '%.255s'", sd_expr_name(s));
    return SD__VEC_PUSH(m->ctx, m->kinetic, t) == 0 ? SD_OK : sd_ctx_status(m->ctx);
}

sd_status sd_model_add_potential(sd_model *m, sd_expr *u)
{
    sd_status st;
    if (!m) return SD_EINVAL;
    if ((st = check_static(m, u, "potential", "potential")) != SD_OK) return st;
    return SD__VEC_PUSH(m->ctx, m->potential, u) == 0 ? SD_OK : sd_ctx_status(m->ctx);
}

sd_status sd_model_add_dissipation(sd_model *m, sd_expr *rayleigh)
{
    sd_expr *s;
    if (!m) return SD_EINVAL;
    if (!rayleigh)
        return sd_ctx_status(m->ctx) != SD_OK
                   ? sd_ctx_status(m->ctx)
                   : sd_ctx_error(m->ctx, SD_EINVAL, "dissipation function is NULL");
    if ((s = accel_symbol(m, rayleigh)) != NULL)
        return sd_ctx_error(m->ctx, SD_EINVAL,
                            "dissipation function depends on the acceleration '%.255s'",
                            sd_expr_name(s));
    return SD__VEC_PUSH(m->ctx, m->dissipation, rayleigh) == 0 ? SD_OK : sd_ctx_status(m->ctx);
}

static sd_status add_friction(sd_model *m, size_t i, sd_expr *c, int coulomb)
{
    sd_status st;
    sd_expr **slot;
    if (!m) return SD_EINVAL;
    if (i >= m->coords.n) return sd_ctx_error(m->ctx, SD_EINVAL, "no coordinate %zu", i);
    if ((st = check_static(m, c, coulomb ? "Coulomb friction" : "viscous friction",
                           m->coords.v[i].name)) != SD_OK)
        return st;
    /* friction dissipates: a negative coefficient would feed energy in (the
     * URDF reader refuses negative damping for the same reason) */
    if (sd_expr_is_negative_number(c))
        return sd_ctx_error(m->ctx, SD_EINVAL, "negative %s friction of '%.255s'",
                            coulomb ? "Coulomb" : "viscous", m->coords.v[i].name);
    slot = coulomb ? &m->coords.v[i].coulomb : &m->coords.v[i].viscous;
    *slot = *slot ? sd_expr_add(m->ctx, *slot, c) : c;
    return *slot ? SD_OK : sd_ctx_status(m->ctx);
}

sd_status sd_model_add_viscous(sd_model *m, size_t i, sd_expr *b) { return add_friction(m, i, b, 0); }
sd_status sd_model_add_coulomb(sd_model *m, size_t i, sd_expr *fc) { return add_friction(m, i, fc, 1); }

sd_status sd_model_add_motor(sd_model *m, size_t i, sd_expr *rotor_inertia, sd_expr *gear_ratio)
{
    sd__motor mo;
    sd_status st;
    if (!m) return SD_EINVAL;
    if (i >= m->coords.n) return sd_ctx_error(m->ctx, SD_EINVAL, "no coordinate %zu", i);
    if ((st = check_static(m, rotor_inertia, "rotor inertia", m->coords.v[i].name)) != SD_OK ||
        (st = check_static(m, gear_ratio, "gear ratio", m->coords.v[i].name)) != SD_OK)
        return st;
    if (sd_expr_is_negative_number(rotor_inertia))
        return sd_ctx_error(m->ctx, SD_EINVAL, "rotor inertia of '%.255s' is negative",
                            m->coords.v[i].name);
    mo.coord = i;
    mo.im = rotor_inertia;
    mo.kr = gear_ratio;
    return SD__VEC_PUSH(m->ctx, m->motors, mo) == 0 ? SD_OK : sd_ctx_status(m->ctx);
}

sd_status sd_model_set_actuated(sd_model *m, size_t i, int actuated)
{
    size_t k;
    if (!m) return SD_EINVAL;
    if (i >= m->coords.n) return sd_ctx_error(m->ctx, SD_EINVAL, "no coordinate %zu", i);
    if (actuated && !m->actuated_explicit) {
        m->actuated_explicit = 1;
        for (k = 0; k < m->coords.n; k++) m->coords.v[k].actuated = 0;
    }
    m->coords.v[i].actuated = actuated != 0;
    return SD_OK;
}

int sd_model_is_actuated(const sd_model *m, size_t i)
{
    return m && i < m->coords.n ? m->coords.v[i].actuated : 0;
}
