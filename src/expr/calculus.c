/*
 * calculus.c -- differentiation, time derivatives, substitution, numeric
 * evaluation, occurrence tests and DAG sizes.
 *
 * Every traversal here is an explicit-stack post-order walk over the DAG
 * with a memo (in the context for diff/dt/has, per call otherwise), so no
 * C recursion depends on the depth of an expression: a 100000-deep nest of
 * sin(sin(...)) is fine.  (The builders called to assemble results recurse
 * only as deep as sd_expr_cmp, i.e. along the nesting of sums/products
 * inside each other, which is bounded by how the input was built.)
 */
#include "expr/expr_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* ------------------------------------------------------------------------ */
/* Generic post-order walk                                                   */

typedef struct walk_ops {
    void *ud;
    /* 1 if e's result is already known (memo hit, leaf, or pruned) */
    int (*known)(void *ud, const sd_expr *e);
    /* computes e's result from its children's (all known); 0 or -1 */
    int (*compute)(void *ud, sd_expr *e);
} walk_ops;

typedef struct walk_frame {
    sd_expr *e;
    int expanded;
} walk_frame;

static size_t nchildren(const sd_expr *e)
{
    switch ((sd_kind)e->kind) {
    case SD_FUNC:
    case SD_POW:
    case SD_MUL:
    case SD_ADD:
        return e->n;
    default:
        return 0;
    }
}

static int walk(sd_ctx *ctx, sd_expr *root, const walk_ops *ops)
{
    walk_frame local[64], *st = local;
    size_t sp = 0, cap = 64, i;
    int rc = -1;
    if (ops->known(ops->ud, root)) return 0;
    st[sp].e = root;
    st[sp].expanded = 0;
    sp++;
    while (sp) {
        sd_expr *e = st[sp - 1].e;
        size_t nc;
        if (st[sp - 1].expanded) {
            sp--;
            if (ops->known(ops->ud, e)) continue; /* pushed twice */
            if (ops->compute(ops->ud, e) != 0) goto out;
            continue;
        }
        st[sp - 1].expanded = 1;
        nc = nchildren(e);
        if (sp + nc > cap) {
            size_t ncap = cap * 2;
            walk_frame *ns;
            while (ncap < sp + nc) ncap *= 2;
            ns = (walk_frame *)sd_ctx_alloc(ctx, ncap * sizeof *ns);
            if (!ns) goto out;
            memcpy(ns, st, sp * sizeof *ns);
            if (st != local) sd_ctx_dealloc(ctx, st, cap * sizeof *st);
            st = ns;
            cap = ncap;
        }
        for (i = nc; i-- > 0;) {
            sd_expr *ch = e->u.v.a[i];
            if (!ops->known(ops->ud, ch)) {
                st[sp].e = ch;
                st[sp].expanded = 0;
                sp++;
            }
        }
    }
    rc = 0;
out:
    if (st != local) sd_ctx_dealloc(ctx, st, cap * sizeof *st);
    return rc;
}

/* A temporary array of n pointers: local for small n. */
typedef struct tmp_ptrs {
    sd_expr **p;
    size_t n;
    sd_expr *local[16];
} tmp_ptrs;

static sd_expr **tmp_get(sd_ctx *ctx, tmp_ptrs *t, size_t n)
{
    t->n = n;
    if (n <= 16) {
        t->p = t->local;
        return t->p;
    }
    t->p = (sd_expr **)sd_ctx_alloc(ctx, n * sizeof(sd_expr *));
    return t->p;
}

static void tmp_free(sd_ctx *ctx, tmp_ptrs *t)
{
    if (t->p && t->p != t->local) sd_ctx_dealloc(ctx, t->p, t->n * sizeof(sd_expr *));
    t->p = NULL;
}

/* ------------------------------------------------------------------------ */
/* Differentiation (d/dsym and d/dt share the rules; only leaves differ)     */

typedef struct diff_st {
    sd_ctx *ctx;
    sd_memo *memo;
    const sd_expr *sym; /* NULL for d/dt */
    uint64_t mask;
} diff_st;

/* The derivative of e if known without walking, else NULL. */
static sd_expr *diff_get(const diff_st *d, const sd_expr *e)
{
    if (!(e->symmask & d->mask)) return d->ctx->zero;
    if (e->kind == SD_SYM) {
        if (d->sym) return e == d->sym ? d->ctx->one : d->ctx->zero;
        return e->u.s.dt ? e->u.s.dt : d->ctx->zero;
    }
    return (sd_expr *)sd__memo_get(d->memo, e, d->sym);
}

static int diff_known(void *ud, const sd_expr *e)
{
    return diff_get((const diff_st *)ud, e) != NULL;
}

static sd_expr *fn_derivative(sd_ctx *ctx, sd_expr *e)
{
    sd_expr *u = e->u.v.a[0];
    switch ((sd_fn)e->fn) {
    case SD_FN_SIN: return sd_expr_cos(ctx, u);
    case SD_FN_COS: return sd_expr_neg(ctx, sd_expr_sin(ctx, u));
    case SD_FN_TAN: return sd_expr_powi(ctx, sd_expr_cos(ctx, u), -2);
    case SD_FN_EXP: return e;
    case SD_FN_LOG: return sd_expr_powi(ctx, u, -1);
    case SD_FN_ABS: return sd_expr_func(ctx, SD_FN_SIGN, u);
    case SD_FN_SIGN: return ctx->zero;
    default: return sd__fail(ctx, SD_EINVAL, "cannot differentiate function %d", (int)e->fn);
    }
}

static int diff_compute(void *ud, sd_expr *e)
{
    diff_st *d = (diff_st *)ud;
    sd_ctx *ctx = d->ctx;
    sd_expr *r = NULL;
    size_t i, k;
    switch ((sd_kind)e->kind) {
    case SD_FUNC: {
        sd_expr *du = diff_get(d, e->u.v.a[0]);
        r = sd__num_is_zero(du) ? ctx->zero : sd_expr_mul(ctx, fn_derivative(ctx, e), du);
        break;
    }
    case SD_POW: {
        sd_expr *b = e->u.v.a[0], *x = e->u.v.a[1];
        sd_expr *db = diff_get(d, b), *dx = diff_get(d, x);
        if (sd__num_is_zero(db)) {
            sd_expr *f[3];
            f[0] = e;
            f[1] = sd_expr_func(ctx, SD_FN_LOG, b);
            f[2] = dx;
            r = sd_expr_mul_n(ctx, 3, f);
        } else {
            /* b^x * (x * db / b + dx * log b) */
            sd_expr *f[3], *c[3], *t;
            f[0] = x;
            c[0] = ctx->one;
            f[1] = db;
            c[1] = ctx->one;
            f[2] = b;
            c[2] = ctx->minus_one;
            t = sd__mul_pairs(ctx, ctx->one, 3, c, f);
            if (!sd__num_is_zero(dx))
                t = sd_expr_add(ctx, t, sd_expr_mul(ctx, dx, sd_expr_func(ctx, SD_FN_LOG, b)));
            r = sd_expr_mul(ctx, e, t);
        }
        break;
    }
    case SD_MUL: {
        /* sum_i c_i * e * a_i^-1 * a_i' */
        tmp_ptrs terms;
        sd_expr **t = tmp_get(ctx, &terms, e->n);
        if (!t) return -1;
        for (i = 0, k = 0; i < e->n; i++) {
            sd_expr *da = diff_get(d, e->u.v.a[i]), *f[3], *c[3];
            if (sd__num_is_zero(da)) continue;
            f[0] = e;
            c[0] = ctx->one;
            f[1] = e->u.v.a[i];
            c[1] = ctx->minus_one;
            f[2] = da;
            c[2] = ctx->one;
            t[k++] = sd__mul_pairs(ctx, e->u.v.c[i], 3, c, f);
        }
        r = sd__add_pairs(ctx, ctx->zero, k, NULL, t);
        tmp_free(ctx, &terms);
        break;
    }
    case SD_ADD: {
        tmp_ptrs ta, tc;
        sd_expr **a = tmp_get(ctx, &ta, e->n), **c = a ? tmp_get(ctx, &tc, e->n) : NULL;
        if (!a || !c) {
            tmp_free(ctx, &ta);
            return -1;
        }
        for (i = 0, k = 0; i < e->n; i++) {
            sd_expr *da = diff_get(d, e->u.v.a[i]);
            if (sd__num_is_zero(da)) continue;
            a[k] = da;
            c[k++] = e->u.v.c[i];
        }
        r = sd__add_pairs(ctx, ctx->zero, k, c, a);
        tmp_free(ctx, &tc);
        tmp_free(ctx, &ta);
        break;
    }
    default:
        r = ctx->zero; /* not reached: leaves are known */
        break;
    }
    if (!r) return -1;
    return sd__memo_put(ctx, d->memo, e, d->sym, r);
}

static sd_expr *derive(sd_ctx *ctx, sd_expr *e, diff_st *d)
{
    walk_ops ops;
    ops.ud = d;
    ops.known = diff_known;
    ops.compute = diff_compute;
    if (walk(ctx, e, &ops) != 0) return NULL;
    if (ctx->status != SD_OK) return NULL;
    return diff_get(d, e);
}

sd_expr *sd_expr_diff(sd_ctx *ctx, sd_expr *e, sd_expr *sym)
{
    diff_st d;
    if (!ctx || ctx->status != SD_OK || !e || !sym) return NULL;
    if (sym->kind != SD_SYM)
        return sd__fail(ctx, SD_EINVAL, "sd_expr_diff: the variable is not a symbol");
    d.ctx = ctx;
    d.memo = &ctx->diff_memo;
    d.sym = sym;
    d.mask = sym->symmask;
    return derive(ctx, e, &d);
}

sd_status sd_expr_set_time_derivative(sd_ctx *ctx, sd_expr *q, sd_expr *qd)
{
    if (!ctx) return SD_EINVAL;
    if (ctx->status != SD_OK) return ctx->status;
    if (!q || !qd || q->kind != SD_SYM || qd->kind != SD_SYM || q == qd)
        return sd_ctx_error(ctx, SD_EINVAL,
                            "sd_expr_set_time_derivative: needs two distinct symbols");
    if (q->u.s.dt == qd) return SD_OK;
    if (q->u.s.dt)
        return sd_ctx_error(ctx, SD_EINVAL, "'%s' already has the time derivative '%s'",
                            q->u.s.name, q->u.s.dt->u.s.name);
    q->u.s.dt = qd;
    ctx->dt_mask |= q->symmask;
    /* earlier results treated q as constant in time */
    sd__memo_free(ctx, &ctx->dt_memo);
    return SD_OK;
}

sd_expr *sd_expr_time_derivative_of(sd_ctx *ctx, const sd_expr *q)
{
    (void)ctx;
    return q && q->kind == SD_SYM ? q->u.s.dt : NULL;
}

sd_expr *sd_expr_dt(sd_ctx *ctx, sd_expr *e)
{
    diff_st d;
    if (!ctx || ctx->status != SD_OK || !e) return NULL;
    d.ctx = ctx;
    d.memo = &ctx->dt_memo;
    d.sym = NULL;
    d.mask = ctx->dt_mask;
    return derive(ctx, e, &d);
}

/* ------------------------------------------------------------------------ */
/* Substitution                                                              */

typedef struct subs_st {
    sd_ctx *ctx;
    sd_memo memo;
    uint64_t mask; /* union of the from symmasks; ~0 when one is symbol-free */
} subs_st;

static sd_expr *subs_get(const subs_st *s, const sd_expr *e)
{
    sd_expr *r = (sd_expr *)sd__memo_get(&s->memo, e, NULL);
    if (r) return r;
    if (!(e->symmask & s->mask) || nchildren(e) == 0) return (sd_expr *)e;
    return NULL;
}

static int subs_known(void *ud, const sd_expr *e)
{
    return subs_get((const subs_st *)ud, e) != NULL;
}

static int subs_compute(void *ud, sd_expr *e)
{
    subs_st *s = (subs_st *)ud;
    sd_ctx *ctx = s->ctx;
    sd_expr *r = NULL;
    size_t i, n = e->n;
    tmp_ptrs tp;
    sd_expr **a = tmp_get(ctx, &tp, n);
    int changed = 0;
    if (!a) return -1;
    for (i = 0; i < n; i++) {
        a[i] = subs_get(s, e->u.v.a[i]);
        if (a[i] != e->u.v.a[i]) changed = 1;
    }
    if (!changed) r = e;
    else if (e->kind == SD_FUNC) r = sd_expr_func(ctx, (sd_fn)e->fn, a[0]);
    else if (e->kind == SD_POW) r = sd_expr_pow(ctx, a[0], a[1]);
    else if (e->kind == SD_MUL) r = sd__mul_pairs(ctx, e->u.v.coef, n, e->u.v.c, a);
    else r = sd__add_pairs(ctx, e->u.v.coef, n, e->u.v.c, a);
    tmp_free(ctx, &tp);
    if (!r) return -1;
    return sd__memo_put(ctx, &s->memo, e, NULL, r);
}

sd_expr *sd_expr_subs(sd_ctx *ctx, sd_expr *e, size_t n, sd_expr *const *from,
                      sd_expr *const *to)
{
    subs_st s;
    walk_ops ops;
    sd_expr *r = NULL;
    size_t i;
    if (!ctx || ctx->status != SD_OK || !e) return NULL;
    if (n && (!from || !to)) return sd__fail(ctx, SD_EINVAL, "sd_expr_subs: NULL arrays");
    for (i = 0; i < n; i++)
        if (!from[i] || !to[i]) return NULL;
    s.ctx = ctx;
    s.mask = 0;
    sd__memo_init(&s.memo);
    for (i = 0; i < n; i++) {
        if (sd__memo_get(&s.memo, from[i], NULL)) continue; /* the first one wins */
        if (sd__memo_put(ctx, &s.memo, from[i], NULL, to[i]) != 0) goto out;
        s.mask |= from[i]->symmask ? from[i]->symmask : ~(uint64_t)0;
    }
    ops.ud = &s;
    ops.known = subs_known;
    ops.compute = subs_compute;
    if (walk(ctx, e, &ops) == 0 && ctx->status == SD_OK) r = subs_get(&s, e);
out:
    sd__memo_free(ctx, &s.memo);
    return r;
}

/* ------------------------------------------------------------------------ */
/* Numeric evaluation                                                        */

typedef struct eval_st {
    sd_ctx *ctx;
    sd_memo memo; /* node -> (index + 1) into vals */
    sd_memo syms; /* symbol -> (index + 1) into the caller's values */
    const double *in;
    double *vals;
    size_t nvals, cap;
    const sd_expr *missing;
} eval_st;

static int eval_leaf(const eval_st *s, const sd_expr *e, double *v)
{
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL:
    case SD_CONST:
        *v = sd__num_to_double(e);
        return 1;
    case SD_SYM: {
        size_t ix = (size_t)(uintptr_t)sd__memo_get(&s->syms, e, NULL);
        if (!ix) return -1;
        *v = s->in[ix - 1];
        return 1;
    }
    default:
        return 0;
    }
}

static int eval_known(void *ud, const sd_expr *e)
{
    eval_st *s = (eval_st *)ud;
    double v;
    int k = eval_leaf(s, e, &v);
    if (k < 0) {
        if (!s->missing) s->missing = e;
        return 1; /* reported after the walk */
    }
    return k || sd__memo_get(&s->memo, e, NULL) != NULL;
}

static double eval_get(const eval_st *s, const sd_expr *e)
{
    double v;
    size_t ix;
    int k = eval_leaf(s, e, &v);
    if (k > 0) return v;
    if (k < 0) return NAN;
    ix = (size_t)(uintptr_t)sd__memo_get(&s->memo, e, NULL);
    return ix ? s->vals[ix - 1] : NAN;
}

/* x^c, with the common small integer exponents done by multiplication so
 * that results do not depend on the libm's pow. */
static double powd(double x, const sd_expr *c)
{
    if (c->kind == SD_NUM && c->u.q.den == 1) {
        switch (c->u.q.num) {
        case 1: return x;
        case 2: return x * x;
        case 3: return x * x * x;
        case -1: return 1.0 / x;
        case -2: return 1.0 / (x * x);
        default: break;
        }
    } else if (c->kind == SD_NUM && c->u.q.num == 1 && c->u.q.den == 2) {
        return sqrt(x);
    }
    return pow(x, sd__num_to_double(c));
}

static int eval_compute(void *ud, sd_expr *e)
{
    eval_st *s = (eval_st *)ud;
    double v = 0;
    size_t i;
    switch ((sd_kind)e->kind) {
    case SD_FUNC: {
        double x = eval_get(s, e->u.v.a[0]);
        switch ((sd_fn)e->fn) {
        case SD_FN_SIN: v = sin(x); break;
        case SD_FN_COS: v = cos(x); break;
        case SD_FN_TAN: v = tan(x); break;
        case SD_FN_EXP: v = exp(x); break;
        case SD_FN_LOG: v = log(x); break;
        case SD_FN_SQRT: v = sqrt(x); break;
        case SD_FN_ABS: v = fabs(x); break;
        case SD_FN_SIGN: v = x != x ? x : (double)((x > 0) - (x < 0)); break;
        default: v = NAN; break;
        }
        break;
    }
    case SD_POW:
        v = pow(eval_get(s, e->u.v.a[0]), eval_get(s, e->u.v.a[1]));
        break;
    case SD_MUL:
        v = sd__num_to_double(e->u.v.coef);
        for (i = 0; i < e->n; i++) v *= powd(eval_get(s, e->u.v.a[i]), e->u.v.c[i]);
        break;
    case SD_ADD:
        v = sd__num_to_double(e->u.v.coef);
        for (i = 0; i < e->n; i++)
            v += sd__num_to_double(e->u.v.c[i]) * eval_get(s, e->u.v.a[i]);
        break;
    default:
        v = NAN;
        break;
    }
    if (s->nvals == s->cap) {
        size_t ncap = s->cap ? s->cap * 2 : 64;
        double *nv = (double *)sd_ctx_realloc(s->ctx, s->vals, s->cap * sizeof(double),
                                              ncap * sizeof(double));
        if (!nv) return -1;
        s->vals = nv;
        s->cap = ncap;
    }
    s->vals[s->nvals++] = v;
    return sd__memo_put(s->ctx, &s->memo, e, NULL, (void *)(uintptr_t)s->nvals);
}

sd_status sd_expr_eval_n(sd_ctx *ctx, size_t nroots, sd_expr *const *roots, size_t n,
                         sd_expr *const *syms, const double *vals, double *out)
{
    eval_st s;
    walk_ops ops;
    sd_status st = SD_OK;
    size_t i;
    if (!ctx) return SD_EINVAL;
    if (ctx->status != SD_OK) return ctx->status;
    ctx->evalmsg[0] = '\0';
    if ((nroots && (!roots || !out)) || (n && (!syms || !vals))) {
        snprintf(ctx->evalmsg, sizeof ctx->evalmsg, "sd_expr_eval: NULL argument");
        return SD_EINVAL;
    }
    for (i = 0; i < nroots; i++)
        if (!roots[i]) {
            snprintf(ctx->evalmsg, sizeof ctx->evalmsg, "sd_expr_eval: NULL expression");
            return SD_EINVAL;
        }
    memset(&s, 0, sizeof s);
    s.ctx = ctx;
    s.in = vals;
    sd__memo_init(&s.memo);
    sd__memo_init(&s.syms);
    for (i = 0; i < n; i++) {
        if (!syms[i]) {
            snprintf(ctx->evalmsg, sizeof ctx->evalmsg, "sd_expr_eval: NULL symbol");
            st = SD_EINVAL;
            goto out;
        }
        if (sd__memo_get(&s.syms, syms[i], NULL)) continue;
        if (sd__memo_put(ctx, &s.syms, syms[i], NULL, (void *)(uintptr_t)(i + 1)) != 0) {
            st = SD_ENOMEM;
            goto out;
        }
    }
    ops.ud = &s;
    ops.known = eval_known;
    ops.compute = eval_compute;
    for (i = 0; i < nroots; i++) {
        if (walk(ctx, roots[i], &ops) != 0) {
            st = ctx->status != SD_OK ? ctx->status : SD_ENOMEM;
            goto out;
        }
        if (s.missing) {
            snprintf(ctx->evalmsg, sizeof ctx->evalmsg, "no value for symbol '%s'",
                     s.missing->u.s.name);
            st = SD_EINVAL;
            goto out;
        }
        out[i] = eval_get(&s, roots[i]);
    }
out:
    sd__memo_free(ctx, &s.memo);
    sd__memo_free(ctx, &s.syms);
    if (s.vals) sd_ctx_dealloc(ctx, s.vals, s.cap * sizeof(double));
    return st;
}

sd_status sd_expr_eval(sd_ctx *ctx, sd_expr *e, size_t n, sd_expr *const *syms,
                       const double *vals, double *out)
{
    return sd_expr_eval_n(ctx, 1, &e, n, syms, vals, out);
}

const char *sd_expr_eval_errmsg(const sd_ctx *ctx)
{
    return ctx ? ctx->evalmsg : "";
}

/* ------------------------------------------------------------------------ */
/* Occurrence                                                                */

typedef struct has_st {
    sd_ctx *ctx;
    const sd_expr *sub;
} has_st;

/* 1 no, 2 yes, 0 unknown */
static int has_get(const has_st *h, const sd_expr *e)
{
    if (e == h->sub) return 2;
    if (h->sub->symmask & ~e->symmask) return 1;
    if (nchildren(e) == 0) return 1;
    return (int)(uintptr_t)sd__memo_get(&h->ctx->has_memo, e, h->sub);
}

static int has_known(void *ud, const sd_expr *e)
{
    return has_get((const has_st *)ud, e) != 0;
}

static int has_compute(void *ud, sd_expr *e)
{
    has_st *h = (has_st *)ud;
    size_t i;
    int r = 1;
    for (i = 0; i < e->n && r == 1; i++)
        if (has_get(h, e->u.v.a[i]) == 2) r = 2;
    return sd__memo_put(h->ctx, &h->ctx->has_memo, e, h->sub, (void *)(uintptr_t)r);
}

int sd_expr_has(sd_ctx *ctx, const sd_expr *e, const sd_expr *sym)
{
    has_st h;
    walk_ops ops;
    if (!ctx || !e || !sym) return 0;
    h.ctx = ctx;
    h.sub = sym;
    ops.ud = &h;
    ops.known = has_known;
    ops.compute = has_compute;
    if (walk(ctx, (sd_expr *)e, &ops) != 0) return 0;
    return has_get(&h, e) == 2;
}

/* ------------------------------------------------------------------------ */
/* DAG size: distinct nodes reachable, numbers (coefficients, exponents)     */
/* included.                                                                 */

/* The nodes counted carry SD_F_SEEN and are listed in `seen`, which grows
 * by doubling (a node is marked only once it is listed), so that the marks
 * are cleared again on every return, out of memory included.  A memo of
 * the nodes seen was the same count at a hash, a probe and a share of its
 * tables' growth per node: the candidates' sizes the derivation compares
 * (forms.c) walk every candidate. */
typedef struct size_st {
    sd_ctx *ctx;
    sd_expr **seen, *seen_local[256];
    size_t n, cap;
    int failed;
} size_st;

static void size_mark(size_st *s, sd_expr *e)
{
    if (e->flags & SD_F_SEEN) return;
    if (s->n == s->cap) {
        size_t ncap = s->cap * 2;
        sd_expr **ns = ncap <= (size_t)-1 / sizeof *ns ? (sd_expr **)sd_ctx_alloc(s->ctx, ncap * sizeof *ns) : NULL;
        if (!ns) {
            s->failed = 1;
            return;
        }
        memcpy(ns, s->seen, s->n * sizeof *ns);
        if (s->seen != s->seen_local) sd_ctx_dealloc(s->ctx, s->seen, s->cap * sizeof *ns);
        s->seen = ns;
        s->cap = ncap;
    }
    s->seen[s->n++] = e;
    e->flags |= SD_F_SEEN;
}

static int size_known(void *ud, const sd_expr *e)
{
    size_st *s = (size_st *)ud;
    if (nchildren(e) == 0) {
        size_mark(s, (sd_expr *)e);
        return 1;
    }
    return (e->flags & SD_F_SEEN) != 0;
}

static int size_compute(void *ud, sd_expr *e)
{
    size_st *s = (size_st *)ud;
    size_t i;
    if (e->kind == SD_MUL || e->kind == SD_ADD) {
        size_mark(s, e->u.v.coef);
        for (i = 0; i < e->n; i++) size_mark(s, e->u.v.c[i]);
    }
    size_mark(s, e);
    return s->failed ? -1 : 0;
}

size_t sd_expr_dag_size_n(sd_ctx *ctx, size_t n, sd_expr *const *roots)
{
    size_st s;
    walk_ops ops;
    size_t i, r = 0;
    if (!ctx || (n && !roots)) return 0;
    s.ctx = ctx;
    s.failed = 0;
    s.seen = s.seen_local;
    s.n = 0;
    s.cap = sizeof s.seen_local / sizeof s.seen_local[0];
    ops.ud = &s;
    ops.known = size_known;
    ops.compute = size_compute;
    for (i = 0; i < n; i++) {
        if (!roots[i]) continue;
        if (walk(ctx, roots[i], &ops) != 0 || s.failed) goto out;
    }
    r = s.n;
out:
    for (i = 0; i < s.n; i++) s.seen[i]->flags &= (uint16_t)~SD_F_SEEN;
    if (s.seen != s.seen_local) sd_ctx_dealloc(ctx, s.seen, s.cap * sizeof *s.seen);
    return r;
}

size_t sd_expr_dag_size(sd_ctx *ctx, const sd_expr *e)
{
    sd_expr *r = (sd_expr *)e;
    return sd_expr_dag_size_n(ctx, 1, &r);
}
