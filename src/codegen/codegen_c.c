/*
 * src/codegen/codegen_c.c -- the firmware-ready C99 header (sd_codegen_c)
 * and the operation counts of its functions (sd_codegen_stats).
 *
 * Each generated function is lowered into a small SSA program ("IR"): one
 * node per distinct operation, hash-consed on (op, operands), so equal
 * subexpressions are computed once even where the expression DAG does not
 * share them (n-ary sums and products are split into binary operations in
 * their canonical order, so shared prefixes coincide).  Expressions are
 * walked with the public inspection API only.  The same IR is counted for
 * sd_codegen_stats and printed for sd_codegen_c, so the figures are those of
 * the emitted code.  Numbers are never ordered by pointer or hash: node ids
 * follow the structural order of the traversal, so output is byte-identical
 * from run to run.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "codegen/codegen_internal.h"
#include "expr/intpow.h"
#include "symdyn/codegen.h"
#include "symdyn/version.h"

/* ------------------------------------------------------------------------ */
/* Pointer-keyed map (lookups only, never iterated)                          */

typedef struct pmap {
    const void **keys;
    int *vals;
    size_t cap, n;
} pmap;

static size_t ptr_hash(const void *p)
{
    uint64_t x = (uint64_t)(uintptr_t)p;
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return (size_t)x;
}

static void pmap_free(sd_ctx *ctx, pmap *m)
{
    sd_ctx_dealloc(ctx, (void *)m->keys, m->cap * sizeof *m->keys);
    sd_ctx_dealloc(ctx, m->vals, m->cap * sizeof *m->vals);
    memset(m, 0, sizeof *m);
}

static int pmap_get(const pmap *m, const void *key, int *val)
{
    size_t i;
    if (!m->cap) return 0;
    for (i = ptr_hash(key) & (m->cap - 1); m->keys[i]; i = (i + 1) & (m->cap - 1)) {
        if (m->keys[i] == key) {
            *val = m->vals[i];
            return 1;
        }
    }
    return 0;
}

static int pmap_put(sd_ctx *ctx, pmap *m, const void *key, int val)
{
    size_t i;
    if ((m->n + 1) * 2 > m->cap) {
        size_t ncap = m->cap ? m->cap * 2 : 64, j;
        pmap nm;
        nm.keys = sd_ctx_alloc(ctx, ncap * sizeof *nm.keys);
        nm.vals = sd_ctx_alloc(ctx, ncap * sizeof *nm.vals);
        if (!nm.keys || !nm.vals) {
            sd_ctx_dealloc(ctx, (void *)nm.keys, nm.keys ? ncap * sizeof *nm.keys : 0);
            sd_ctx_dealloc(ctx, nm.vals, nm.vals ? ncap * sizeof *nm.vals : 0);
            return -1;
        }
        memset((void *)nm.keys, 0, ncap * sizeof *nm.keys);
        nm.cap = ncap;
        nm.n = 0;
        for (j = 0; j < m->cap; j++) {
            if (m->keys[j]) {
                for (i = ptr_hash(m->keys[j]) & (ncap - 1); nm.keys[i]; i = (i + 1) & (ncap - 1)) {
                }
                nm.keys[i] = m->keys[j];
                nm.vals[i] = m->vals[j];
                nm.n++;
            }
        }
        pmap_free(ctx, m);
        *m = nm;
    }
    for (i = ptr_hash(key) & (m->cap - 1); m->keys[i]; i = (i + 1) & (m->cap - 1)) {
        if (m->keys[i] == key) {
            m->vals[i] = val;
            return 0;
        }
    }
    m->keys[i] = key;
    m->vals[i] = val;
    m->n++;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* The IR                                                                    */

enum { OP_NUM, OP_VAR, OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_NEG, OP_CALL, OP_POW, OP_CHECK };
/* variable classes: parameter, coordinate, velocity, acceleration, input */
enum { V_P, V_Q, V_QD, V_QDD, V_TAU, V_NCLASS };

typedef struct irn {
    int op, fn, a, b, vc, vi;
    sd_expr *num; /* OP_NUM */
} irn;

typedef struct gen gen;

typedef struct ir {
    sd_ctx *ctx;
    const gen *g;
    irn *nd;
    size_t n, cap;
    int *ht; /* node id + 1, open addressing */
    size_t hcap;
    pmap memo; /* sd_expr -> 2 * id + negated */
    int allowed; /* bit mask of the variable classes this function takes */
    int depth;
    int failed;
    int anysym;  /* sd_codegen_count_ops: any symbol is an input */
    pmap extra;  /* anysym: symbol -> input index, in order of first use */
    /* linear combinations already computed: record i has the pairs
     * (lt, lc)[lr[i].off .. +len] sorted by term node, value lr[i].val;
     * lhead[node] / lnext / lrec chain the records containing a term */
    struct linrec *lr;
    size_t lrn, lrcap;
    int *lt;
    sd_expr **lc;
    double *ld;  /* the coefficients lc as doubles (NAN: no filter), see lin_subset */
    size_t lpn, lpcap, ldcap;
    int *lhead;
    size_t lheadcap;
    int *lnext, *lrec;
    size_t lentn, lentcap;
    unsigned *lstamp;
    unsigned stamp;
    size_t lstampcap, lccap, lreccap;
    struct rootlist *collect; /* non-NULL: build() only lists the roots it would lower */
} ir;

/* a value with a pending sign: -(node v) when neg */
typedef struct sv {
    int v, neg;
} sv;

#define LOWER_MAX_DEPTH 1000

struct gen {
    const sd_dynamics *d;
    sd_ctx *ctx;
    size_t n, np;
    int fl;
    int libm_trig;  /* 1: sin/cos of <math.h>; 0: the header's P_sincos */
    char prefix[128];
    char **pname;   /* mangled parameter names */
    size_t *pnamesz;
    pmap syms;      /* symbol -> vc * 2^24 + index */
};

static int ir_fail(ir *r, sd_status st, const char *msg, const char *arg)
{
    if (!r->failed) {
        r->failed = 1;
        if (sd_ctx_status(r->ctx) == SD_OK) {
            if (arg) sd_ctx_error(r->ctx, st, "%s '%s'", msg, arg);
            else sd_ctx_error(r->ctx, st, "%s", msg);
        }
    }
    return -1;
}

typedef struct linrec {
    size_t off, len;
    int v, neg;
} linrec;

static void lin_free(ir *r)
{
    sd_ctx_dealloc(r->ctx, r->lr, r->lrcap * sizeof *r->lr);
    sd_ctx_dealloc(r->ctx, r->lstamp, r->lstampcap * sizeof *r->lstamp);
    sd_ctx_dealloc(r->ctx, r->lt, r->lpcap * sizeof *r->lt);
    sd_ctx_dealloc(r->ctx, r->lc, r->lccap * sizeof *r->lc);
    sd_ctx_dealloc(r->ctx, r->ld, r->ldcap * sizeof *r->ld);
    sd_ctx_dealloc(r->ctx, r->lhead, r->lheadcap * sizeof *r->lhead);
    sd_ctx_dealloc(r->ctx, r->lnext, r->lentcap * sizeof *r->lnext);
    sd_ctx_dealloc(r->ctx, r->lrec, r->lreccap * sizeof *r->lrec);
    r->lr = NULL;
    r->lstamp = NULL;
    r->lt = NULL;
    r->lc = NULL;
    r->ld = NULL;
    r->lhead = r->lnext = r->lrec = NULL;
    r->lrn = r->lrcap = r->lpn = r->lpcap = r->ldcap = r->lheadcap = r->lentn = r->lentcap = 0;
    r->lstampcap = r->lccap = r->lreccap = 0;
}

static void ir_init(ir *r, const gen *g, int allowed)
{
    memset(r, 0, sizeof *r);
    r->ctx = g->ctx;
    r->g = g;
    r->allowed = allowed;
}

static void ir_free(ir *r)
{
    sd_ctx_dealloc(r->ctx, r->nd, r->cap * sizeof *r->nd);
    sd_ctx_dealloc(r->ctx, r->ht, r->hcap * sizeof *r->ht);
    pmap_free(r->ctx, &r->memo);
    pmap_free(r->ctx, &r->extra);
    lin_free(r);
    r->nd = NULL;
    r->ht = NULL;
    r->cap = r->hcap = r->n = 0;
}

static size_t irn_hash(const irn *k)
{
    uint64_t h = 1469598103934665603ULL;
    int f[6];
    int i;
    f[0] = k->op; f[1] = k->fn; f[2] = k->a; f[3] = k->b; f[4] = k->vc; f[5] = k->vi;
    for (i = 0; i < 6; i++) h = (h ^ (uint64_t)(uint32_t)f[i]) * 1099511628211ULL;
    h ^= (uint64_t)ptr_hash(k->num);
    h *= 1099511628211ULL;
    return (size_t)(h ^ (h >> 31));
}

static int irn_eq(const irn *x, const irn *y)
{
    return x->op == y->op && x->fn == y->fn && x->a == y->a && x->b == y->b && x->vc == y->vc &&
           x->vi == y->vi && x->num == y->num;
}

static int ir_intern(ir *r, const irn *k)
{
    size_t i;
    if (r->failed) return -1;
    if (r->n + 1 > r->cap) {
        size_t ncap = r->cap ? r->cap * 2 : 64;
        irn *nd = sd_ctx_realloc(r->ctx, r->nd, r->cap * sizeof *nd, ncap * sizeof *nd);
        if (!nd) return ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        r->nd = nd;
        r->cap = ncap;
    }
    if ((r->n + 1) * 2 > r->hcap) {
        size_t ncap = r->hcap ? r->hcap * 2 : 128, j;
        int *ht = sd_ctx_alloc(r->ctx, ncap * sizeof *ht);
        if (!ht) return ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        memset(ht, 0, ncap * sizeof *ht);
        for (j = 0; j < r->n; j++) {
            for (i = irn_hash(&r->nd[j]) & (ncap - 1); ht[i]; i = (i + 1) & (ncap - 1)) {
            }
            ht[i] = (int)j + 1;
        }
        sd_ctx_dealloc(r->ctx, r->ht, r->hcap * sizeof *r->ht);
        r->ht = ht;
        r->hcap = ncap;
    }
    for (i = irn_hash(k) & (r->hcap - 1); r->ht[i]; i = (i + 1) & (r->hcap - 1)) {
        if (irn_eq(&r->nd[r->ht[i] - 1], k)) return r->ht[i] - 1;
    }
    r->nd[r->n] = *k;
    r->ht[i] = (int)r->n + 1;
    return (int)r->n++;
}

static irn irn_make(int op, int a, int b)
{
    irn k;
    memset(&k, 0, sizeof k);
    k.op = op;
    k.a = a;
    k.b = b;
    k.vc = k.vi = -1;
    return k;
}

static int ir_num(ir *r, sd_expr *num)
{
    irn k = irn_make(OP_NUM, -1, -1);
    if (!num) return ir_fail(r, sd_ctx_status(r->ctx) ? sd_ctx_status(r->ctx) : SD_ENOMEM,
                             "cannot build a constant", NULL);
    k.num = num;
    return ir_intern(r, &k);
}

static int ir_int(ir *r, int64_t v) { return ir_num(r, sd_expr_int(r->ctx, v)); }

static int ir_var(ir *r, int vc, int vi)
{
    irn k = irn_make(OP_VAR, -1, -1);
    k.vc = vc;
    k.vi = vi;
    return ir_intern(r, &k);
}

static sd_expr *lit(const ir *r, int id) { return r->nd[id].op == OP_NUM ? r->nd[id].num : NULL; }
static int lit_is(const ir *r, int id, int64_t v)
{
    sd_expr *e = lit(r, id);
    return e && sd_expr_kind(e) == SD_NUM && sd_expr_is_rational(e, v, 1);
}

static int fold(ir *r, int op, int a, int b)
{
    sd_expr *x = lit(r, a), *y = b >= 0 ? lit(r, b) : NULL, *z = NULL;
    switch (op) {
    case OP_ADD: z = sd_expr_add(r->ctx, x, y); break;
    case OP_SUB: z = sd_expr_sub(r->ctx, x, y); break;
    case OP_MUL: z = sd_expr_mul(r->ctx, x, y); break;
    case OP_DIV: z = sd_expr_div(r->ctx, x, y); break;
    case OP_NEG: z = sd_expr_neg(r->ctx, x); break;
    default: break;
    }
    if (!z) return ir_fail(r, SD_ENOMEM, "cannot fold constants", NULL);
    /* pi/2 and the like are no number: computed at run time */
    if (!sd_expr_is_number(z)) return -2;
    return ir_num(r, z);
}

static int ir_neg(ir *r, int a)
{
    irn k;
    if (a < 0) return -1;
    if (lit(r, a)) {
        int f = fold(r, OP_NEG, a, -1);
        if (f != -2) return f;
    }
    if (r->nd[a].op == OP_NEG) return r->nd[a].a;
    k = irn_make(OP_NEG, a, -1);
    return ir_intern(r, &k);
}

static int ir_bin(ir *r, int op, int a, int b)
{
    irn k;
    if (a < 0 || b < 0) return -1;
    if (lit(r, a) && lit(r, b) && !(op == OP_DIV && sd_expr_is_zero(lit(r, b)))) {
        int f = fold(r, op, a, b);
        if (f != -2) return f;
    }
    switch (op) {
    case OP_ADD:
        if (lit_is(r, a, 0)) return b;
        if (lit_is(r, b, 0)) return a;
        break;
    case OP_SUB:
        if (lit_is(r, b, 0)) return a;
        if (lit_is(r, a, 0)) return ir_neg(r, b);
        if (a == b) return ir_int(r, 0);
        break;
    case OP_MUL:
        if (lit_is(r, a, 0) || lit_is(r, b, 0)) return ir_int(r, 0);
        if (lit_is(r, a, 1)) return b;
        if (lit_is(r, b, 1)) return a;
        if (lit_is(r, a, -1)) return ir_neg(r, b);
        if (lit_is(r, b, -1)) return ir_neg(r, a);
        break;
    case OP_DIV:
        if (lit_is(r, b, 1)) return a;
        if (lit_is(r, b, -1)) return ir_neg(r, a);
        if (lit_is(r, a, 0)) return ir_int(r, 0);
        break;
    default: break;
    }
    /* commutative operations in a fixed operand order, so a*b and b*a share */
    if ((op == OP_ADD || op == OP_MUL) && a > b) {
        int t = a;
        a = b;
        b = t;
    }
    k = irn_make(op, a, b);
    return ir_intern(r, &k);
}

static int ir_call(ir *r, int fn, int a)
{
    irn k;
    if (a < 0) return -1;
    k = irn_make(OP_CALL, a, -1);
    k.fn = fn;
    return ir_intern(r, &k);
}

/* forward_dynamics' test of pivot a against tolerance tol (see
 * fd_tolerance) */
static int ir_check(ir *r, int a, int tol)
{
    irn k;
    if (a < 0 || tol < 0) return -1;
    k = irn_make(OP_CHECK, a, tol);
    return ir_intern(r, &k);
}

static int mat(ir *r, sv x)
{
    if (x.v < 0) return -1;
    return x.neg ? ir_neg(r, x.v) : x.v;
}

static sv sv_make(int v, int neg)
{
    sv s;
    s.v = v;
    s.neg = neg;
    return s;
}

static sv sv_add(ir *r, sv x, sv y)
{
    if (x.v < 0 || y.v < 0) return sv_make(-1, 0);
    if (!x.neg && !y.neg) return sv_make(ir_bin(r, OP_ADD, x.v, y.v), 0);
    if (!x.neg && y.neg) return sv_make(ir_bin(r, OP_SUB, x.v, y.v), 0);
    if (x.neg && !y.neg) return sv_make(ir_bin(r, OP_SUB, y.v, x.v), 0);
    return sv_make(ir_bin(r, OP_ADD, x.v, y.v), 1);
}

static sv sv_mul(ir *r, sv x, sv y)
{
    if (x.v < 0 || y.v < 0) return sv_make(-1, 0);
    return sv_make(ir_bin(r, OP_MUL, x.v, y.v), x.neg ^ y.neg);
}

/* x^k by repeated squaring (k >= 1) */
static int ir_powi(ir *r, int x, int64_t k)
{
    int h;
    if (x < 0) return -1;
    if (k == 1) return x;
    h = ir_powi(r, x, k / 2);
    h = ir_bin(r, OP_MUL, h, h);
    return (k & 1) ? ir_bin(r, OP_MUL, h, x) : h;
}

/* a signed number leaf */
static sv sv_number(ir *r, sd_expr *e)
{
    if (sd_expr_is_negative_number(e)) return sv_make(ir_num(r, sd_expr_neg(r->ctx, e)), 1);
    return sv_make(ir_num(r, e), 0);
}

/* ------------------------------------------------------------------------ */
/* Linear combinations                                                       */
/*
 * A sum sum c_i t_i (numeric c_i) is lowered as a set of (term node,
 * coefficient) pairs.  Every combination computed (each prefix of a chain
 * too) is recorded, so a later sum reuses the largest recorded subset of its
 * pairs, possibly scaled by a number (k*S costs one multiplication instead of
 * recomputing S).  The rest is grouped by |coefficient|: k*(a + b - c)
 * instead of k*a + k*b - k*c.  Records are searched through a per-term index
 * in a bounded number of steps; ids are structural, so the choice is
 * deterministic.
 */

#define LIN_SEARCH_BUDGET 3000  /* records inspected per search */
#define LIN_MAX_PIECES 64       /* subset reuses per sum */
#define LIN_POOL_MAX ((size_t)1 << 20)
#define LIN_PREFIX_MAX 128      /* prefixes recorded per sum */

/* *p grows from *cap to ncap elements; *cap follows what is allocated */
static int grow_to(ir *r, void **p, size_t *cap, size_t elsz, size_t ncap)
{
    void *q;
    if (*cap >= ncap) return 0;
    q = sd_ctx_realloc(r->ctx, *p, *cap * elsz, ncap * elsz);
    if (!q) return ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    *p = q;
    *cap = ncap;
    return 0;
}

/* A coefficient as a double for the filter of lin_subset, or NAN where the
 * double could be far from the exact value's (tiny or huge magnitudes,
 * anything but a number): then only the exact test decides. */
static double coef_double(sd_expr *c)
{
    double x, a;
    sd_kind k = sd_expr_kind(c);
    if (k != SD_NUM && k != SD_REAL) return NAN;
    x = sd_expr_number_to_double(c);
    a = fabs(x);
    return a >= 1e-150 && a <= 1e150 ? x : NAN;
}

static void lin_record(ir *r, const int *T, sd_expr *const *C, size_t n, sv val)
{
    size_t i, old;
    linrec *L;
    if (n < 2 || val.v < 0 || r->failed || r->lpn + n > LIN_POOL_MAX) return;
    if (r->lrn == r->lrcap || r->lrn == r->lstampcap) {
        size_t nc = r->lrcap ? r->lrcap * 2 : 256;
        old = r->lstampcap;
        if (grow_to(r, (void **)&r->lr, &r->lrcap, sizeof *r->lr, nc) ||
            grow_to(r, (void **)&r->lstamp, &r->lstampcap, sizeof *r->lstamp, nc))
            return;
        memset(r->lstamp + old, 0, (nc - old) * sizeof *r->lstamp);
    }
    if (r->lpn + n > r->lpcap || r->lpn + n > r->lccap || r->lpn + n > r->ldcap) {
        size_t nc = r->lpcap ? r->lpcap * 2 : 1024;
        while (nc < r->lpn + n) nc *= 2;
        if (grow_to(r, (void **)&r->lt, &r->lpcap, sizeof *r->lt, nc) ||
            grow_to(r, (void **)&r->lc, &r->lccap, sizeof *r->lc, nc) ||
            grow_to(r, (void **)&r->ld, &r->ldcap, sizeof *r->ld, nc))
            return;
    }
    if (r->lentn + n > r->lentcap || r->lentn + n > r->lreccap) {
        size_t nc = r->lentcap ? r->lentcap * 2 : 1024;
        while (nc < r->lentn + n) nc *= 2;
        if (grow_to(r, (void **)&r->lnext, &r->lentcap, sizeof *r->lnext, nc) ||
            grow_to(r, (void **)&r->lrec, &r->lreccap, sizeof *r->lrec, nc))
            return;
    }
    if (r->lheadcap < r->cap) {
        old = r->lheadcap;
        if (grow_to(r, (void **)&r->lhead, &r->lheadcap, sizeof *r->lhead, r->cap)) return;
        memset(r->lhead + old, 0xff, (r->cap - old) * sizeof *r->lhead);
    }
    L = &r->lr[r->lrn];
    L->off = r->lpn;
    L->len = n;
    L->v = val.v;
    L->neg = val.neg;
    for (i = 0; i < n; i++) {
        r->lt[r->lpn + i] = T[i];
        r->lc[r->lpn + i] = C[i];
        r->ld[r->lpn + i] = coef_double(C[i]);
        r->lnext[r->lentn] = r->lhead[T[i]];
        r->lrec[r->lentn] = (int)r->lrn;
        r->lhead[T[i]] = (int)r->lentn++;
    }
    r->lpn += n;
    r->lrn++;
}

static int num_is(sd_expr *e, int64_t v) { return sd_expr_kind(e) == SD_NUM && sd_expr_is_rational(e, v, 1); }

/* k with cp = k * cs exactly, or NULL */
static sd_expr *coef_ratio(ir *r, sd_expr *cp, sd_expr *cs)
{
    if (cp == cs) return sd_expr_int(r->ctx, 1);
    if (num_is(cs, 1)) return cp;
    if (num_is(cs, -1)) return sd_expr_neg(r->ctx, cp);
    if (sd_expr_kind(cp) == SD_NUM && sd_expr_kind(cs) == SD_NUM) return sd_expr_div(r->ctx, cp, cs);
    if (sd_expr_neg(r->ctx, cs) == cp) return sd_expr_int(r->ctx, -1);
    return NULL;
}

/* An exact rational as num/den with |num| < 2^63 (so it negates), or 0. */
static int rat_of(sd_expr *e, int64_t *p, int64_t *q)
{
    if (sd_expr_kind(e) != SD_NUM) return 0;
    sd_expr_num_value(e, p, q);
    return *p != INT64_MIN && *q > 0;
}

static uint64_t gcd_u64(uint64_t a, uint64_t b)
{
    while (b) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* 1 if (p/q) * s is the number c, for p/q in lowest terms: what
 * sd_expr_mul(k, s) == c decides (hash-consed numbers, a product that does
 * not fit 64 bits is a real and never equals a rational), without building
 * the product.  Reals are left to the builder. */
static int rat_mul_is(ir *r, sd_expr *k, int64_t p, int64_t q, sd_expr *s, sd_expr *c)
{
    int64_t sp, sq, cp, cq;
    uint64_t g1, g2;
    __int128 num, den;
    if (!rat_of(s, &sp, &sq) || !rat_of(c, &cp, &cq)) return sd_expr_mul(r->ctx, k, s) == c;
    /* both factors are in lowest terms, so cross-cancelling leaves the
     * product in lowest terms */
    g1 = gcd_u64(p < 0 ? (uint64_t)-p : (uint64_t)p, (uint64_t)sq);
    g2 = gcd_u64(sp < 0 ? (uint64_t)-sp : (uint64_t)sp, (uint64_t)q);
    num = (__int128)(p / (int64_t)g1) * (sp / (int64_t)g2);
    den = (__int128)(q / (int64_t)g2) * (sq / (int64_t)g1);
    return num == cp && den == cq;
}

/* Record rec as a subset of the pairs (T, C)[0..n) not yet owned: returns the
 * scale k (S * k matches those pairs) or NULL; marks them in own[] with
 * piece when mark.  Cd: C as doubles (coef_double).  Most records searched
 * fail on a coefficient, and the exact test builds a number per pair (a
 * 128-bit gcd each): a first walk rejects, on the doubles, a record whose
 * ratios differ by far more than rounding could explain, so the exact test
 * runs only where it can succeed and decides exactly as before. */
static sd_expr *lin_subset(ir *r, int rec, const int *T, sd_expr *const *C, const double *Cd,
                           int *own, size_t n, int mark, int piece)
{
    const linrec *L = &r->lr[rec];
    const int *ST = r->lt + L->off;
    sd_expr *const *SC = r->lc + L->off;
    const double *SD = r->ld + L->off;
    sd_expr *k = NULL;
    size_t i = 0, j;
    int unit = 0, rat = 0;
    int64_t kp = 0, kq = 1;
    if (mark) {
        /* lin_find has just tested this record against the same own[] */
        for (j = 0; j < L->len; j++) {
            while (i < n && (T[i] < ST[j] || own[i] >= 0)) i++;
            if (i == n || T[i] != ST[j]) return NULL;
            own[i++] = piece;
        }
        return sd_expr_int(r->ctx, 1);
    }
    {
        double kd = NAN;
        for (j = 0; j < L->len; j++) {
            while (i < n && (T[i] < ST[j] || own[i] >= 0)) i++;
            if (i == n || T[i] != ST[j]) return NULL;
            if (j == 0) {
                kd = Cd[i] / SD[0];
            } else {
                double want = kd * SD[j];
                /* NAN anywhere: no verdict here */
                if (fabs(Cd[i] - want) > 1e-9 * fabs(want)) return NULL;
            }
            i++;
        }
        i = 0;
    }
    for (j = 0; j < L->len; j++) {
        while (i < n && (T[i] < ST[j] || own[i] >= 0)) i++;
        if (i == n || T[i] != ST[j]) return NULL;
        if (!k) {
            k = coef_ratio(r, C[i], SC[j]);
            if (!k) return NULL;
            unit = num_is(k, 1);
            rat = !unit && rat_of(k, &kp, &kq);
        } else if (unit) {
            if (C[i] != SC[j]) return NULL;
        } else if (rat ? !rat_mul_is(r, k, kp, kq, SC[j], C[i])
                       : sd_expr_mul(r->ctx, k, SC[j]) != C[i]) {
            return NULL;
        }
        i++;
    }
    return k;
}

/* the largest recorded subset of the unowned pairs, or -1 */
static int lin_find(ir *r, const int *T, sd_expr *const *C, const double *Cd, int *own, size_t n,
                    size_t nfree, sd_expr **kout)
{
    size_t i, budget = LIN_SEARCH_BUDGET;
    int best = -1;
    size_t bestscore = 0;
    if (!r->lrn || !r->lhead) return -1;
    if (++r->stamp == 0) {
        memset(r->lstamp, 0, r->lstampcap * sizeof *r->lstamp);
        r->stamp = 1;
    }
    for (i = 0; i < n && budget; i++) {
        int e;
        if (own[i] >= 0 || (size_t)T[i] >= r->lheadcap) continue;
        for (e = r->lhead[T[i]]; e >= 0 && budget; e = r->lnext[e], budget--) {
            int rec = r->lrec[e];
            size_t len = r->lr[rec].len, score;
            sd_expr *k;
            if (r->lstamp[rec] == r->stamp) continue;
            r->lstamp[rec] = r->stamp;
            if (len > nfree || 2 * len <= bestscore) continue;
            k = lin_subset(r, rec, T, C, Cd, own, n, 0, 0);
            if (!k) continue;
            score = 2 * len - (num_is(k, 1) || num_is(k, -1) ? 0 : 1);
            if (score > bestscore) {
                best = rec;
                bestscore = score;
                *kout = k;
            }
        }
    }
    return best;
}

static sv sv_scaled(ir *r, sv x, sd_expr *k)
{
    if (x.v < 0 || !k) return sv_make(-1, 0);
    if (num_is(k, 1)) return x;
    if (num_is(k, -1)) return sv_make(x.v, !x.neg);
    return sv_mul(r, x, sv_number(r, k));
}

static sd_expr *num_abs(ir *r, sd_expr *k)
{
    return sd_expr_is_negative_number(k) ? sd_expr_neg(r->ctx, k) : k;
}

typedef struct lpiece {
    sv val;
    sd_expr *k;  /* val * k is the piece */
    int first;   /* smallest pair index owned (chain order) */
    int group;   /* index of the piece it is grouped into, or -1 */
} lpiece;

/* Records the pairs owned by pieces of rank <= m (rank[] per piece). */
static void lin_record_owned(ir *r, const int *T, sd_expr *const *C, const int *own, size_t n,
                             const int *rank, int m, sd_expr *div, sv val, int *tt, sd_expr **cc)
{
    size_t i, k = 0;
    for (i = 0; i < n; i++) {
        if (rank[own[i]] > m) continue;
        tt[k] = T[i];
        cc[k] = C[i];
        if (div) {
            if (C[i] == div) cc[k] = sd_expr_int(r->ctx, 1);
            else if (sd_expr_kind(C[i]) == SD_NUM && sd_expr_kind(div) == SD_NUM) cc[k] = sd_expr_div(r->ctx, C[i], div);
            else if (sd_expr_neg(r->ctx, C[i]) == div) cc[k] = sd_expr_int(r->ctx, -1);
            else return;
        }
        k++;
    }
    lin_record(r, tt, cc, k, val);
}

/* sum C[i] * node T[i]; T sorted ascending without duplicates */
static sv lin_emit(ir *r, const int *T, sd_expr *const *C, size_t n)
{
    size_t i, npc = 0, nfree = n, sz;
    int *own, *rank, *order, *tt;
    sd_expr **cc;
    double *Cd;
    lpiece *pc;
    sv acc = sv_make(-1, 0);
    void *mem;
    int p, m, nchain = 0;
    if (r->failed) return acc;
    if (n == 0) return sv_make(ir_int(r, 0), 0);
    if (n == 1) return sv_scaled(r, sv_make(T[0], 0), C[0]);
    sz = n * (4 * sizeof(int) + sizeof(sd_expr *) + sizeof(double) + sizeof(lpiece)) + 16;
    mem = sd_ctx_alloc(r->ctx, sz);
    if (!mem) {
        ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        return acc;
    }
    pc = mem;
    cc = (sd_expr **)(pc + n);
    Cd = (double *)(cc + n);
    own = (int *)(Cd + n);
    rank = own + n;
    order = rank + n;
    tt = order + n;
    for (i = 0; i < n; i++) own[i] = -1, Cd[i] = coef_double(C[i]);
    /* recorded subsets, largest first */
    while (nfree >= 2 && npc < LIN_MAX_PIECES && !r->failed) {
        sd_expr *k = NULL;
        int rec = lin_find(r, T, C, Cd, own, n, nfree, &k);
        if (rec < 0) break;
        if (r->lr[rec].len == n) {
            sd_ctx_dealloc(r->ctx, mem, sz);
            return sv_scaled(r, sv_make(r->lr[rec].v, r->lr[rec].neg), k);
        }
        lin_subset(r, rec, T, C, Cd, own, n, 1, (int)npc);
        pc[npc].val = sv_make(r->lr[rec].v, r->lr[rec].neg);
        pc[npc].k = k;
        pc[npc].group = -1;
        nfree -= r->lr[rec].len;
        npc++;
    }
    /* the rest term by term */
    for (i = 0; i < n; i++) {
        if (own[i] >= 0) continue;
        own[i] = (int)npc;
        pc[npc].val = sv_make(T[i], 0);
        pc[npc].k = C[i];
        pc[npc].group = -1;
        npc++;
    }
    for (p = 0; p < (int)npc; p++) pc[p].first = -1;
    for (i = 0; i < n; i++)
        if (pc[own[i]].first < 0) pc[own[i]].first = (int)i;
    /* pieces sharing |k| != 1: |k| * (x + y - z) */
    for (p = 0; p < (int)npc && !r->failed; p++) {
        sd_expr *ak;
        int q, cnt = 1;
        sv in;
        if (pc[p].group >= 0) continue;
        ak = num_abs(r, pc[p].k);
        if (num_is(ak, 1)) continue;
        for (q = p + 1; q < (int)npc; q++)
            if (pc[q].group < 0 && num_abs(r, pc[q].k) == ak) cnt++;
        if (cnt < 2) continue;
        /* chain order inside the group: by first pair */
        in = sv_make(-1, 0);
        m = 0;
        for (q = 0; q < (int)npc; q++) rank[q] = INT32_MAX;
        for (i = 0; i < n; i++) {
            int o = own[i];
            sv x;
            if (o < p || pc[o].group >= 0 || pc[o].first != (int)i || num_abs(r, pc[o].k) != ak) continue;
            x = sv_make(pc[o].val.v, pc[o].val.neg ^ sd_expr_is_negative_number(pc[o].k));
            in = in.v < 0 ? x : sv_add(r, in, x);
            rank[o] = 0;
            if (o != p) pc[o].group = p;
        }
        lin_record_owned(r, T, C, own, n, rank, 0, ak, in, tt, cc);
        pc[p].val = sv_scaled(r, in, ak);
        pc[p].k = sd_expr_int(r->ctx, 1);
        lin_record_owned(r, T, C, own, n, rank, 0, NULL, pc[p].val, tt, cc);
    }
    /* the chain, in the order of first pairs; prefixes recorded */
    for (p = 0; p < (int)npc; p++) rank[p] = INT32_MAX;
    for (i = 0; i < n && !r->failed; i++) {
        int o = own[i];
        if (pc[o].first != (int)i || pc[o].group >= 0) continue;
        order[nchain] = o;
        rank[o] = nchain++;
    }
    for (p = 0; p < (int)npc; p++)
        if (pc[p].group >= 0) rank[p] = rank[pc[p].group];
    for (m = 0; m < nchain && !r->failed; m++) {
        lpiece *x = &pc[order[m]];
        sv t = sv_scaled(r, x->val, x->k);
        acc = m == 0 ? t : sv_add(r, acc, t);
        if (m > 0 && (m < LIN_PREFIX_MAX || m == nchain - 1))
            lin_record_owned(r, T, C, own, n, rank, m, NULL, acc, tt, cc);
    }
    sd_ctx_dealloc(r->ctx, mem, sz);
    return acc;
}

static sv lower(ir *r, sd_expr *e);

/* The pivot tolerance of forward_dynamics: n eps tr(M) (eps of the target
 * precision).  A pivot of the LDL^T factorisation at or below it is within
 * the rounding error of the factorisation (backward error about
 * n eps |M|, and |M| <= tr(M) for M positive definite), so M is singular
 * to working precision and q'' would be noise (a2 = 1e-30 gave
 * q'' = 3e60).  A sum rather than a max: no comparison for -ffast-math to
 * drop, and a NaN or Inf on the diagonal makes the tolerance fail every
 * pivot test. */
static int fd_tolerance(ir *r, const int *A, size_t n)
{
    size_t i;
    int tr = A[0];
    double eps = r->g->fl ? 1.1920928955078125e-07 : 2.220446049250313e-16;
    for (i = 1; i < n; i++) tr = ir_bin(r, OP_ADD, tr, A[i * n + i]);
    return ir_bin(r, OP_MUL, tr, ir_num(r, sd_expr_real(r->ctx, (double)n * eps)));
}

/* base^k for an integer k whose magnitude has no exact literal in the
 * target precision (beyond 2^53, 2^24 in float): a product of exact
 * parts, the last one small (intpow.h).  -1 when k has an exact literal. */
static int lower_big_powi(ir *r, sd_expr *base, int64_t k)
{
    uint64_t part[SD__POW_PARTS_MAX], mag = k < 0 ? (uint64_t)0 - (uint64_t)k : (uint64_t)k;
    int i, n = sd__pow_parts(mag, r->g->fl, part), b, acc = -1;
    if (n < 2) return -1;
    b = mat(r, lower(r, base));
    for (i = 0; i < n && !r->failed; i++) {
        int f;
        if (part[i] <= 64) {
            f = ir_powi(r, b, (int64_t)part[i]);
        } else {
            irn x = irn_make(OP_POW, b, mat(r, sv_number(r, sd_expr_int(r->ctx, (int64_t)part[i]))));
            f = x.a >= 0 && x.b >= 0 ? ir_intern(r, &x) : -1;
        }
        acc = i == 0 ? f : (f < 0 || acc < 0 ? -1 : ir_bin(r, OP_MUL, acc, f));
    }
    return acc;
}

static sv lower_mul(ir *r, sd_expr *e)
{
    size_t i, np = sd_expr_npairs(e);
    sv num = sv_make(-1, 0), den = sv_make(-1, 0), c = sv_number(r, sd_expr_coef(e));
    for (i = 0; i < np && !r->failed; i++) {
        sd_expr *x = sd_expr_pair_num(e, i), *base = sd_expr_pair_expr(e, i);
        int64_t xn = 0, xd = 0;
        sv f;
        int inv = 0;
        if (sd_expr_kind(x) == SD_NUM) sd_expr_num_value(x, &xn, &xd);
        if (xd == 1 && xn != 0 && xn >= -64 && xn <= 64) {
            sv b = lower(r, base);
            int64_t k = xn < 0 ? -xn : xn;
            f = sv_make(ir_powi(r, b.v, k), b.neg && (k & 1));
            inv = xn < 0;
        } else if (xd == 2 && xn >= -129 && xn <= 129) {
            int64_t k = xn < 0 ? -xn : xn;
            int s = ir_call(r, SD_FN_SQRT, mat(r, lower(r, base)));
            f = sv_make(ir_powi(r, s, k), 0);
            inv = xn < 0;
        } else if (xd == 1 && (f.v = lower_big_powi(r, base, xn)) >= 0) {
            f.neg = 0;
            inv = xn < 0;
        } else {
            irn k = irn_make(OP_POW, mat(r, lower(r, base)), mat(r, sv_number(r, x)));
            f = sv_make(k.a >= 0 && k.b >= 0 ? ir_intern(r, &k) : -1, 0);
        }
        if (inv) den = den.v < 0 ? f : sv_mul(r, den, f);
        else num = num.v < 0 ? f : sv_mul(r, num, f);
    }
    /* the coefficient last, so that 2*a*b and a*b share a*b */
    num = num.v < 0 ? c : sv_mul(r, num, c);
    if (den.v >= 0) num = sv_make(ir_bin(r, OP_DIV, num.v, den.v), num.neg ^ den.neg);
    return num;
}

static sv lower_add(ir *r, sd_expr *e)
{
    size_t i, j, k, np = sd_expr_npairs(e), sz = (np + 1) * (sizeof(int) + sizeof(sd_expr *));
    sd_expr *c0 = sd_expr_coef(e), **C;
    int *T;
    sv acc;
    void *mem = sd_ctx_alloc(r->ctx, sz);
    if (!mem) {
        ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        return sv_make(-1, 0);
    }
    C = mem;
    T = (int *)(C + np + 1);
    for (i = k = 0; i < np + 1 && !r->failed; i++) {
        sv t;
        sd_expr *c;
        if (i == np) {
            if (!c0 || sd_expr_is_zero(c0)) break;
            t = sv_make(ir_int(r, 1), 0);
            c = c0;
        } else {
            t = lower(r, sd_expr_pair_expr(e, i));
            c = sd_expr_pair_num(e, i);
        }
        if (t.v < 0) break;
        if (t.neg) c = sd_expr_neg(r->ctx, c);
        if (!c) {
            ir_fail(r, SD_ENOMEM, "cannot build a constant", NULL);
            break;
        }
        /* sorted by node, equal nodes merged (insertion: sums are short) */
        for (j = k; j > 0 && T[j - 1] > t.v; j--) {
            T[j] = T[j - 1];
            C[j] = C[j - 1];
        }
        if (j > 0 && T[j - 1] == t.v) {
            size_t m;
            C[j - 1] = sd_expr_add(r->ctx, C[j - 1], c);
            for (m = j; m < k; m++) {
                T[m] = T[m + 1];
                C[m] = C[m + 1];
            }
            if (!C[j - 1] || !sd_expr_is_number(C[j - 1])) {
                ir_fail(r, SD_EDOMAIN, "cannot fold constants", NULL);
                break;
            }
            if (sd_expr_is_zero(C[j - 1])) {
                for (m = j - 1; m + 1 < k; m++) {
                    T[m] = T[m + 1];
                    C[m] = C[m + 1];
                }
                k--;
            }
            continue;
        }
        T[j] = t.v;
        C[j] = c;
        k++;
    }
    acc = r->failed ? sv_make(-1, 0) : lin_emit(r, T, C, k);
    sd_ctx_dealloc(r->ctx, mem, sz);
    return acc;
}

static sv lower_func(ir *r, sd_expr *e)
{
    sd_fn fn = sd_expr_fn(e);
    sv a = lower(r, sd_expr_fn_arg(e));
    if (a.v < 0) return a;
    switch (fn) {
    case SD_FN_SIN:
    case SD_FN_TAN:
    case SD_FN_SIGN: return sv_make(ir_call(r, (int)fn, a.v), a.neg);
    case SD_FN_COS:
    case SD_FN_ABS: return sv_make(ir_call(r, (int)fn, a.v), 0);
    default: return sv_make(ir_call(r, (int)fn, mat(r, a)), 0);
    }
}

static sv lower(ir *r, sd_expr *e)
{
    int memo;
    sv res = sv_make(-1, 0);
    if (r->failed) return res;
    if (!e) {
        ir_fail(r, SD_EINVAL, "missing expression in the dynamics", NULL);
        return res;
    }
    if (pmap_get(&r->memo, e, &memo)) return sv_make(memo >> 1, memo & 1);
    if (++r->depth > LOWER_MAX_DEPTH) {
        ir_fail(r, SD_EINVAL, "expression nested too deeply for code generation", NULL);
        return res;
    }
    switch (sd_expr_kind(e)) {
    case SD_NUM:
    case SD_REAL:
    case SD_CONST: res = sv_number(r, e); break;
    case SD_SYM: {
        int code;
        if (r->anysym && !pmap_get(&r->g->syms, e, &code)) {
            if (!pmap_get(&r->extra, e, &code)) {
                code = V_P << 24 | (int)r->extra.n;
                if (pmap_put(r->ctx, &r->extra, e, code)) ir_fail(r, SD_ENOMEM, "out of memory", NULL);
            }
            if (!r->failed) res = sv_make(ir_var(r, code >> 24, code & 0xffffff), 0);
        } else if (!pmap_get(&r->g->syms, e, &code)) {
            ir_fail(r, SD_EINVAL, "codegen: symbol is not a coordinate, velocity or parameter:",
                    sd_expr_name(e));
        } else if (!(r->allowed & (1 << (code >> 24)))) {
            ir_fail(r, SD_EINVAL, "codegen: unexpected symbol in this function:", sd_expr_name(e));
        } else {
            res = sv_make(ir_var(r, code >> 24, code & 0xffffff), 0);
        }
        break;
    }
    case SD_FUNC: res = lower_func(r, e); break;
    case SD_POW: {
        irn k = irn_make(OP_POW, mat(r, lower(r, sd_expr_pow_base(e))),
                         mat(r, lower(r, sd_expr_pow_exp(e))));
        if (k.a >= 0 && k.b >= 0) res = sv_make(ir_intern(r, &k), 0);
        break;
    }
    case SD_MUL: res = lower_mul(r, e); break;
    case SD_ADD: res = lower_add(r, e); break;
    }
    r->depth--;
    if (res.v < 0 || r->failed) return sv_make(-1, 0);
    if (pmap_put(r->ctx, &r->memo, e, res.v * 2 + res.neg))
        ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    return res;
}

/* ------------------------------------------------------------------------ */
/* The functions of the header                                               */

enum {
    F_MASS, F_CORIOLIS, F_GRAVITY, F_DISSIPATION, F_INVERSE, F_FORWARD, F_KINETIC, F_POTENTIAL
};

static const char *const fn_names[SD_CODEGEN_NFUNCS] = {
    "mass_matrix", "coriolis_matrix", "gravity", "dissipation",
    "inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy"};

/* variable classes each function takes, in signature order */
static const int fn_args[SD_CODEGEN_NFUNCS] = {
    1 << V_P | 1 << V_Q,
    1 << V_P | 1 << V_Q | 1 << V_QD,
    1 << V_P | 1 << V_Q,
    1 << V_P | 1 << V_Q | 1 << V_QD,
    1 << V_P | 1 << V_Q | 1 << V_QD | 1 << V_QDD,
    1 << V_P | 1 << V_Q | 1 << V_QD | 1 << V_TAU,
    1 << V_P | 1 << V_Q | 1 << V_QD,
    1 << V_P | 1 << V_Q};

#define VARIANT_COMPACT 1   /* the *_compact forms of the dynamics */
#define VARIANT_COMPOSE 2   /* inverse dynamics as M qdd + V + G + D */
#define VARIANT_PRELOWER 4  /* sums lowered smallest first (prelower) */
#define NVARIANTS 8

typedef struct outv {
    const char *arr; /* output array; NULL: the return value */
    size_t idx;
    int val;         /* node, or -1 for a copy */
    size_t copy_of;  /* output index copied from (mirrored entries of M) */
} outv;

typedef struct outs {
    outv *o;
    size_t n, cap;
} outs;

static int outs_add(ir *r, outs *os, const char *arr, size_t idx, int val, size_t copy_of)
{
    if (os->n == os->cap) {
        size_t ncap = os->cap ? os->cap * 2 : 16;
        outv *o = sd_ctx_realloc(r->ctx, os->o, os->cap * sizeof *o, ncap * sizeof *o);
        if (!o) return ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        os->o = o;
        os->cap = ncap;
    }
    os->o[os->n].arr = arr;
    os->o[os->n].idx = idx;
    os->o[os->n].val = val;
    os->o[os->n].copy_of = copy_of;
    os->n++;
    return 0;
}

static sd_expr *pick(sd_expr **plain, sd_expr **compact, size_t i, int variant)
{
    if ((variant & VARIANT_COMPACT) && compact && compact[i]) return compact[i];
    return plain ? plain[i] : NULL;
}

typedef struct rootlist {
    sd_expr **e;
    size_t n, cap;
} rootlist;

static sv lower_or_zero(ir *r, sd_expr *e)
{
    if (!e) return sv_make(ir_int(r, 0), 0);
    if (r->collect) {
        rootlist *rs = r->collect;
        if (rs->n == rs->cap) {
            size_t nc = rs->cap ? rs->cap * 2 : 64;
            sd_expr **ne = sd_ctx_realloc(r->ctx, rs->e, rs->cap * sizeof *ne, nc * sizeof *ne);
            if (!ne) {
                ir_fail(r, SD_ENOMEM, "out of memory", NULL);
                return sv_make(-1, 0);
            }
            rs->e = ne;
            rs->cap = nc;
        }
        rs->e[rs->n++] = e;
        return sv_make(ir_var(r, V_QDD, 0), 0);
    }
    return lower(r, e);
}

typedef struct sumref {
    sd_expr *e;
    size_t size, order;
} sumref;

static int sumref_cmp(const void *a, const void *b)
{
    const sumref *x = a, *y = b;
    if (x->size != y->size) return x->size < y->size ? -1 : 1;
    return x->order < y->order ? -1 : x->order > y->order;
}

/* Lowers the sums reachable from the roots smallest first (then in the
 * order of a depth-first walk), so a larger sum finds its smaller subsets
 * already computed and reuses them. */
static void prelower(ir *r, const rootlist *rs)
{
    pmap seen;
    sd_expr **stack = NULL;
    sumref *sums = NULL;
    size_t sp = 0, scap = 0, ns = 0, ncap = 0, i;
    memset(&seen, 0, sizeof seen);
    for (i = 0; i < rs->n && !r->failed; i++) {
        int dummy;
        if (!rs->e[i] || pmap_get(&seen, rs->e[i], &dummy)) continue;
        if (pmap_put(r->ctx, &seen, rs->e[i], 0)) break;
        /* explicit stack: no recursion on user-controlled depth */
        if (sp == scap) {
            size_t nc = scap ? scap * 2 : 256;
            if (grow_to(r, (void **)&stack, &scap, sizeof *stack, nc)) break;
        }
        stack[sp++] = rs->e[i];
        while (sp && !r->failed) {
            sd_expr *e = stack[--sp], *kids[2];
            size_t nk = 0, np = 0, j;
            sd_kind kd = sd_expr_kind(e);
            if (kd == SD_ADD || kd == SD_MUL) np = sd_expr_npairs(e);
            if (kd == SD_ADD) {
                if (ns == ncap) {
                    size_t nc = ncap ? ncap * 2 : 256;
                    if (grow_to(r, (void **)&sums, &ncap, sizeof *sums, nc)) break;
                }
                sums[ns].e = e;
                sums[ns].size = np;
                sums[ns].order = ns;
                ns++;
            }
            if (kd == SD_FUNC) kids[nk++] = sd_expr_fn_arg(e);
            if (kd == SD_POW) {
                kids[nk++] = sd_expr_pow_base(e);
                kids[nk++] = sd_expr_pow_exp(e);
            }
            for (j = 0; j < np + nk && !r->failed; j++) {
                sd_expr *k = j < np ? sd_expr_pair_expr(e, np - 1 - j) : kids[j - np];
                if (!k || pmap_get(&seen, k, &dummy)) continue;
                if (pmap_put(r->ctx, &seen, k, 0)) {
                    ir_fail(r, SD_ENOMEM, "out of memory", NULL);
                    break;
                }
                if (sp == scap && grow_to(r, (void **)&stack, &scap, sizeof *stack, scap * 2)) break;
                stack[sp++] = k;
            }
        }
    }
    if (sums && !r->failed) {
        qsort(sums, ns, sizeof *sums, sumref_cmp);
        for (i = 0; i < ns && !r->failed; i++) lower(r, sums[i].e);
    }
    sd_ctx_dealloc(r->ctx, stack, scap * sizeof *stack);
    sd_ctx_dealloc(r->ctx, sums, ncap * sizeof *sums);
    pmap_free(r->ctx, &seen);
}

/* Rewrites of the finished IR before counting and printing (shared by
 * sd_codegen_c, sd_codegen_stats and sd_codegen_count_ops). */
static void optimise(ir *r, outs *os)
{
    (void)r;
    (void)os;
}

/* Builds the IR of function fn; returns 0, or -1 on error, or 1 if the
 * variant does not apply (nothing to try). */
static int build_pass(const gen *g, int fn, int variant, ir *r, outs *os);

static int build(const gen *g, int fn, int variant, ir *r, outs *os)
{
    rootlist rs;
    int rc;
    memset(&rs, 0, sizeof rs);
    ir_init(r, g, fn_args[fn]);
    r->collect = &rs;
    rc = (variant & VARIANT_PRELOWER) ? build_pass(g, fn, variant, r, os) : 0;
    r->collect = NULL;
    if (rc == 0) {
        ir_free(r);
        ir_init(r, g, fn_args[fn]);
        prelower(r, &rs);
        rc = r->failed ? -1 : build_pass(g, fn, variant, r, os);
    }
    sd_ctx_dealloc(g->ctx, rs.e, rs.cap * sizeof *rs.e);
    return rc;
}

static int build_pass(const gen *g, int fn, int variant, ir *r, outs *os)
{
    const sd_dynamics *d = g->d;
    size_t n = g->n, i, j;
    os->n = 0;
    if ((variant & VARIANT_COMPOSE) && fn != F_INVERSE) return 1;
    if ((variant & VARIANT_COMPACT) && fn != F_INVERSE && fn != F_FORWARD) {
        sd_expr **c = fn == F_MASS ? d->M_compact : fn == F_CORIOLIS ? d->C_compact
                    : fn == F_GRAVITY ? d->G_compact : fn == F_DISSIPATION ? d->D_compact : NULL;
        if (fn == F_KINETIC ? !d->T_compact : fn == F_POTENTIAL ? !d->U_compact : !c) return 1;
    }
    if ((variant & VARIANT_COMPACT) && fn == F_INVERSE && !(variant & VARIANT_COMPOSE) &&
        !d->tau_compact)
        return 1;
    switch (fn) {
    case F_MASS:
        /* the lower half, row by row; the upper half mirrors it */
        for (i = 0; i < n; i++) {
            for (j = 0; j <= i; j++) {
                int v = mat(r, lower_or_zero(r, pick(d->M, d->M_compact, i * n + j, variant)));
                outs_add(r, os, "M", i * n + j, v, 0);
            }
        }
        for (i = 0; i < n; i++)
            for (j = i + 1; j < n; j++) outs_add(r, os, "M", i * n + j, -1, j * (j + 1) / 2 + i);
        break;
    case F_CORIOLIS:
        for (i = 0; i < n * n; i++)
            outs_add(r, os, "C", i, mat(r, lower_or_zero(r, pick(d->C, d->C_compact, i, variant))), 0);
        break;
    case F_GRAVITY:
        for (i = 0; i < n; i++)
            outs_add(r, os, "G", i, mat(r, lower_or_zero(r, pick(d->G, d->G_compact, i, variant))), 0);
        break;
    case F_DISSIPATION:
        for (i = 0; i < n; i++)
            outs_add(r, os, "D", i, mat(r, lower_or_zero(r, pick(d->D, d->D_compact, i, variant))), 0);
        break;
    case F_INVERSE:
        for (i = 0; i < n; i++) {
            sv t;
            if (!(variant & VARIANT_COMPOSE)) {
                t = lower_or_zero(r, pick(d->tau, d->tau_compact, i, variant));
            } else {
                /* bias first, then the rows of M times qdd */
                t = lower_or_zero(r, d->V ? d->V[i] : NULL);
                t = sv_add(r, t, lower_or_zero(r, pick(d->G, d->G_compact, i, variant)));
                t = sv_add(r, t, lower_or_zero(r, pick(d->D, d->D_compact, i, variant)));
                for (j = 0; j < n; j++) {
                    size_t k = i >= j ? i * n + j : j * n + i;
                    sv m = lower_or_zero(r, pick(d->M, d->M_compact, k, variant));
                    t = sv_add(r, t, sv_mul(r, m, sv_make(ir_var(r, V_QDD, (int)j), 0)));
                }
            }
            outs_add(r, os, "tau", i, mat(r, t), 0);
        }
        break;
    case F_FORWARD: {
        /* M (lower half) and b = tau - (V + G + D) with shared CSE, then
         * LDL^T unrolled: x_ij = A_ij - sum_k L_ik x_jk, d_j = x_jj,
         * L_ij = x_ij / d_j; then L y = b, z = y / d, L^T qdd = z. */
        size_t nn = n * n;
        int *A, *X, *L, *inv, *y, tol;
        size_t sz = (3 * nn + 2 * n) * sizeof(int);
        int *mem = sd_ctx_alloc(g->ctx, sz);
        if (!mem) return ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        memset(mem, 0xff, sz); /* -1: no node, also where a failure stops early */
        A = mem;
        X = A + nn;
        L = X + nn;
        inv = L + nn;
        y = inv + n;
        for (i = 0; i < n; i++)
            for (j = 0; j <= i; j++)
                A[i * n + j] = mat(r, lower_or_zero(r, pick(d->M, d->M_compact, i * n + j, variant)));
        for (i = 0; i < n; i++) {
            sv t = lower_or_zero(r, d->V ? d->V[i] : NULL);
            t = sv_add(r, t, lower_or_zero(r, pick(d->G, d->G_compact, i, variant)));
            t = sv_add(r, t, lower_or_zero(r, pick(d->D, d->D_compact, i, variant)));
            t.neg ^= 1;
            y[i] = mat(r, sv_add(r, sv_make(ir_var(r, V_TAU, (int)i), 0), t));
        }
        tol = fd_tolerance(r, A, n);
        for (j = 0; j < n && !r->failed; j++) {
            size_t nz = 0;
            sd_expr *c;
            for (i = j; i < n; i++) {
                size_t k;
                int x = A[i * n + j];
                for (k = 0; k < j; k++)
                    x = ir_bin(r, OP_SUB, x, ir_bin(r, OP_MUL, L[i * n + k], X[j * n + k]));
                X[i * n + j] = x;
                if (i > j && x >= 0 && !lit_is(r, x, 0)) nz++;
            }
            if (r->failed) break;
            c = lit(r, X[j * n + j]);
            if (!c || !(sd_expr_number_to_double(c) > 0.0)) ir_check(r, X[j * n + j], tol);
            /* a reciprocal only where it saves divisions (column not empty) */
            inv[j] = nz ? ir_bin(r, OP_DIV, ir_int(r, 1), X[j * n + j]) : -1;
            for (i = j + 1; i < n; i++)
                L[i * n + j] = nz ? ir_bin(r, OP_MUL, X[i * n + j], inv[j]) : ir_int(r, 0);
        }
        for (i = 0; i < n; i++)
            for (j = 0; j < i; j++)
                y[i] = ir_bin(r, OP_SUB, y[i], ir_bin(r, OP_MUL, L[i * n + j], y[j]));
        for (i = 0; i < n; i++)
            y[i] = inv[i] >= 0 ? ir_bin(r, OP_MUL, y[i], inv[i]) : ir_bin(r, OP_DIV, y[i], X[i * n + i]);
        for (i = n; i-- > 0;)
            for (j = i + 1; j < n; j++)
                y[i] = ir_bin(r, OP_SUB, y[i], ir_bin(r, OP_MUL, L[j * n + i], y[j]));
        for (i = 0; i < n; i++) outs_add(r, os, "qdd", i, y[i], 0);
        sd_ctx_dealloc(g->ctx, mem, sz);
        break;
    }
    case F_KINETIC:
        outs_add(r, os, NULL, 0,
                 mat(r, lower_or_zero(r, (variant & VARIANT_COMPACT) && d->T_compact ? d->T_compact : d->T)), 0);
        break;
    case F_POTENTIAL:
        outs_add(r, os, NULL, 0,
                 mat(r, lower_or_zero(r, (variant & VARIANT_COMPACT) && d->U_compact ? d->U_compact : d->U)), 0);
        break;
    }
    if (!r->failed && !r->collect) optimise(r, os);
    return r->failed ? -1 : 0;
}

/* ------------------------------------------------------------------------ */
/* Liveness, counting and printing                                           */

typedef struct prog {
    unsigned char *live;
    int *uses, *outuses, *tnum;
    size_t n;
} prog;

static void prog_free(sd_ctx *ctx, prog *p)
{
    sd_ctx_dealloc(ctx, p->live, p->n);
    sd_ctx_dealloc(ctx, p->uses, p->n * sizeof(int));
    sd_ctx_dealloc(ctx, p->outuses, p->n * sizeof(int));
    sd_ctx_dealloc(ctx, p->tnum, p->n * sizeof(int));
    memset(p, 0, sizeof *p);
}

static int is_trig_of_q(const ir *r, int id);

/* One NAME_sincos call per coordinate: 1 the first time coordinate j is met
 * (and marks it in seen), 0 after.  gen_init caps n at 4096. */
#define SINCOS_SEEN_BYTES (4096 / 8)
static int sincos_first(unsigned char seen[SINCOS_SEEN_BYTES], int j)
{
    if (j < 0 || j >= 4096) return 1;
    if (seen[j / 8] & (1u << (j % 8))) return 0;
    seen[j / 8] |= (unsigned char)(1u << (j % 8));
    return 1;
}

static int prog_analyse(ir *r, const outs *os, prog *p, sd_op_counts *ops)
{
    size_t i, n = r->n ? r->n : 1;
    memset(p, 0, sizeof *p);
    p->n = n;
    p->live = sd_ctx_alloc(r->ctx, n);
    p->uses = sd_ctx_alloc(r->ctx, n * sizeof(int));
    p->outuses = sd_ctx_alloc(r->ctx, n * sizeof(int));
    p->tnum = sd_ctx_alloc(r->ctx, n * sizeof(int));
    if (!p->live || !p->uses || !p->outuses || !p->tnum) {
        sd_ctx_dealloc(r->ctx, p->live, p->live ? n : 0);
        sd_ctx_dealloc(r->ctx, p->uses, p->uses ? n * sizeof(int) : 0);
        sd_ctx_dealloc(r->ctx, p->outuses, p->outuses ? n * sizeof(int) : 0);
        sd_ctx_dealloc(r->ctx, p->tnum, p->tnum ? n * sizeof(int) : 0);
        memset(p, 0, sizeof *p);
        return ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    }
    memset(p->live, 0, n);
    memset(p->uses, 0, n * sizeof(int));
    memset(p->outuses, 0, n * sizeof(int));
    memset(p->tnum, 0xff, n * sizeof(int));
    for (i = 0; i < os->n; i++) {
        int v = os->o[i].val;
        if (v >= 0) {
            p->live[v] = 1;
            p->uses[v]++;
            p->outuses[v]++;
        }
    }
    for (i = 0; i < r->n; i++)
        if (r->nd[i].op == OP_CHECK) p->live[i] = 1;
    /* operands always have smaller ids: one backward pass marks liveness */
    memset(ops, 0, sizeof *ops);
    for (i = r->n; i-- > 0;) {
        const irn *k = &r->nd[i];
        if (!p->live[i]) continue;
        if (k->op >= OP_ADD) {
            if (k->a >= 0) {
                p->live[k->a] = 1;
                p->uses[k->a]++;
            }
            if (k->b >= 0 && k->op != OP_NEG && k->op != OP_CALL) {
                p->live[k->b] = 1;
                p->uses[k->b]++;
            }
        }
        switch (k->op) {
        case OP_ADD:
        case OP_SUB: ops->add++; break;
        case OP_MUL: ops->mul++; break;
        case OP_DIV: ops->div++; break;
        case OP_CALL:
        case OP_POW: ops->call++; break;
        default: break;
        }
    }
    /* through the kernel, sin and cos of one coordinate are one call */
    if (!r->g->libm_trig) {
        unsigned char seen[SINCOS_SEEN_BYTES];
        memset(seen, 0, sizeof seen);
        for (i = 0; i < r->n; i++)
            if (p->live[i] && is_trig_of_q(r, (int)i) &&
                !sincos_first(seen, r->nd[r->nd[i].a].vi))
                ops->call--;
    }
    return 0;
}

static double op_cost(const sd_op_counts *o)
{
    return (double)o->add + (double)o->mul + 4.0 * (double)o->div + 8.0 * (double)o->call;
}

/* a hoisted sin/cos of a coordinate */
static int is_trig_of_q(const ir *r, int id)
{
    const irn *k = &r->nd[id];
    return k->op == OP_CALL && (k->fn == SD_FN_SIN || k->fn == SD_FN_COS) &&
           r->nd[k->a].op == OP_VAR && r->nd[k->a].vc == V_Q;
}

static int is_inlined(const ir *r, const prog *p, int id)
{
    int op = r->nd[id].op;
    return op >= OP_ADD && op != OP_CHECK && !is_trig_of_q(r, id) && p->uses[id] == 1 &&
           p->outuses[id] == 1;
}

static void put_double(sd_buf *b, double v, int fl)
{
    char s[64], *c;
    snprintf(s, sizeof s, "%.17g", v);
    for (c = s; *c; c++)
        if (!((*c >= '0' && *c <= '9') || *c == '-' || *c == '+' || *c == 'e' || *c == 'E')) *c = '.';
    sd_buf_puts(b, s);
    if (!strchr(s, '.') && !strchr(s, 'e')) sd_buf_puts(b, ".0");
    if (fl) sd_buf_puts(b, "f");
}

/* exact rationals exactly: n.0, a terminating binary fraction in decimal
 * (0.5, 0.125), otherwise (n.0/d.0), folded by the compiler */
static void put_number(sd_buf *b, const sd_expr *e, int fl)
{
    const char *f = fl ? "f" : "";
    if (sd_expr_kind(e) == SD_NUM) {
        int64_t nu, de;
        int k = 0;
        sd_expr_num_value(e, &nu, &de);
        while (k < 30 && ((de >> k) & 1) == 0) k++;
        if (de == 1) {
            sd_buf_printf(b, "%lld.0%s", (long long)nu, f);
        } else if (k < 30 && de == ((int64_t)1 << k) && nu < ((int64_t)1 << 40) &&
                   nu > -((int64_t)1 << 40)) {
            char s[96], *c;
            snprintf(s, sizeof s, "%.*f", k, (double)nu / (double)de);
            for (c = s; *c; c++)
                if (!((*c >= '0' && *c <= '9') || *c == '-')) *c = '.';
            sd_buf_printf(b, "%s%s", s, f);
        } else {
            sd_buf_printf(b, "(%lld.0%s/%lld.0%s)", (long long)nu, f, (long long)de, f);
        }
        return;
    }
    put_double(b, sd_expr_number_to_double(e), fl);
}

static const char *const var_arrays[V_NCLASS] = {"p", "q", "qd", "qdd", "tau"};

static void put_operand(sd_buf *b, const ir *r, const prog *p, int id);

static void put_node_expr(sd_buf *b, const ir *r, const prog *p, int id)
{
    const irn *k = &r->nd[id];
    static const char *const opstr[] = {"", "", " + ", " - ", " * ", " / "};
    const char *f = r->g->fl ? "f" : "";
    switch (k->op) {
    case OP_ADD:
    case OP_SUB:
    case OP_MUL:
    case OP_DIV:
        put_operand(b, r, p, k->a);
        sd_buf_puts(b, opstr[k->op]);
        put_operand(b, r, p, k->b);
        break;
    case OP_NEG:
        sd_buf_puts(b, "-");
        put_operand(b, r, p, k->a);
        break;
    case OP_POW:
        sd_buf_printf(b, "pow%s(", f);
        put_operand(b, r, p, k->a);
        sd_buf_puts(b, ", ");
        put_operand(b, r, p, k->b);
        sd_buf_puts(b, ")");
        break;
    case OP_CALL:
        if (k->fn == SD_FN_SIGN) {
            sd_buf_puts(b, "(");
            put_operand(b, r, p, k->a);
            sd_buf_printf(b, " > 0.0%s ? 1.0%s : (", f, f);
            put_operand(b, r, p, k->a);
            sd_buf_printf(b, " < 0.0%s ? -1.0%s : 0.0%s))", f, f, f);
        } else {
            sd_buf_printf(b, "%s%s(", k->fn == SD_FN_ABS ? "fabs" : sd_fn_name((sd_fn)k->fn), f);
            put_operand(b, r, p, k->a);
            sd_buf_puts(b, ")");
        }
        break;
    default: put_operand(b, r, p, id); break;
    }
}

static void put_operand(sd_buf *b, const ir *r, const prog *p, int id)
{
    const irn *k = &r->nd[id];
    if (k->op == OP_NUM) {
        /* a negative literal as an operand: parenthesised, "x - (-2.0)" */
        size_t at = b->len;
        put_number(b, k->num, r->g->fl);
        if (!b->failed && b->len > at && b->data[at] == '-') {
            size_t len = b->len - at;
            sd_buf_puts(b, "()");
            if (!b->failed) {
                memmove(b->data + at + 1, b->data + at, len);
                b->data[at] = '(';
                b->data[at + len + 1] = ')';
            }
        }
    } else if (k->op == OP_VAR) {
        if (k->vc == V_P) sd_buf_printf(b, "p->%s", r->g->pname[k->vi]);
        else sd_buf_printf(b, "%s[%d]", var_arrays[k->vc], k->vi);
    } else if (is_trig_of_q(r, id)) {
        sd_buf_printf(b, "%c%d", k->fn == SD_FN_SIN ? 's' : 'c', r->nd[k->a].vi + 1);
    } else if (is_inlined(r, p, id)) {
        put_node_expr(b, r, p, id);
    } else {
        sd_buf_printf(b, "t%d", p->tnum[id]);
    }
}

static const char *const arg_type[V_NCLASS] = {"params *", "real ", "real ", "real ", "real "};

/* The helpers of forward_dynamics, before it: its status tests are integer
 * comparisons of bit patterns (a union with uint32_t/uint64_t), which
 * -ffast-math (-ffinite-math-only) cannot optimise away as it does
 * `!(x > 0.0)` for a NaN x; on every failure q'' is written, all NaN, so
 * that no caller reads an unset array (and gcc -O2 sees none:
 * -Wmaybe-uninitialized).  docs/generated-code.md describes them. */
static void emit_fd_helpers(const gen *g, sd_buf *b)
{
    const char *P = g->prefix, *R = g->fl ? "float" : "double", *U = g->fl ? "uint32_t" : "uint64_t";
    const char *expo = g->fl ? "0x7f800000u" : "0x7ff0000000000000u";
    const char *qnan = g->fl ? "0x7fc00000u" : "0x7ff8000000000000u";
    size_t i;
    sd_buf_printf(b,
                  "/* forward_dynamics' status, by integer tests on the bit patterns: immune to\n"
                  " * -ffast-math.  1 if tol < x < Inf (x not NaN; tol >= 0, not NaN). */\n"
                  "static inline int %s_fd_pivot_ok(%s x, %s tol)\n{\n"
                  "    union { %s f; %s u; } a, t;\n    a.f = x;\n    t.f = tol;\n"
                  "    return t.u < a.u && a.u < %s;\n}\n\n",
                  P, R, R, R, U, expo);
    sd_buf_printf(b,
                  "/* qdd[] all NaN, and rc */\n"
                  "static inline int %s_fd_fail(%s_real qdd[], int rc)\n{\n"
                  "    union { %s f; %s u; } v;\n    v.u = %s;\n",
                  P, P, R, U, qnan);
    for (i = 0; i < g->n; i++) sd_buf_printf(b, "    qdd[%zu] = (%s_real)v.f;\n", i, P);
    sd_buf_printf(b, "    return rc;\n}\n\n"
                     "/* 0 if every qdd[i] is finite, else 2 with qdd[] all NaN */\n"
                     "static inline int %s_fd_result(%s_real qdd[])\n{\n"
                     "    union { %s f; %s u; } v;\n    int bad = 0;\n",
                  P, P, R, U);
    for (i = 0; i < g->n; i++)
        sd_buf_printf(b, "    v.f = (%s)qdd[%zu];\n    bad |= (v.u & %s) == %s;\n", R, i, expo, expo);
    sd_buf_printf(b, "    if (bad) {\n        return %s_fd_fail(qdd, 2);\n    }\n    return 0;\n}\n\n", P);
}

/* Emits one function; returns 1 if it calls P_sincos. */
static int emit_function(const gen *g, int fn, ir *r, const outs *os, prog *p, sd_buf *b)
{
    size_t n = g->n, i;
    int used = 0, pass, c, tcount = 0, first = 1, uses_sincos = 0;
    unsigned char sincos_done[SINCOS_SEEN_BYTES];
    const char *P = g->prefix;
    const char *outarr = fn == F_MASS ? "M" : fn == F_CORIOLIS ? "C" : fn == F_GRAVITY ? "G"
                       : fn == F_DISSIPATION ? "D" : fn == F_INVERSE ? "tau" : fn == F_FORWARD ? "qdd"
                       : NULL;
    size_t outlen = fn == F_MASS || fn == F_CORIOLIS ? n * n : n;
    memset(sincos_done, 0, sizeof sincos_done);
    for (i = 0; i < r->n; i++)
        if (p->live[i] && r->nd[i].op == OP_VAR) used |= 1 << r->nd[i].vc;
    /* signature comment, CasADi style */
    sd_buf_printf(b, "/* %s:(", fn_names[fn]);
    for (c = V_Q; c < V_NCLASS; c++) {
        if (!(fn_args[fn] & (1 << c))) continue;
        sd_buf_printf(b, "%s%s[%zu]", first ? "" : ",", var_arrays[c], n);
        first = 0;
    }
    if (outarr) sd_buf_printf(b, ")->(%s[%zu]) */\n", outarr, outlen);
    else sd_buf_printf(b, ")->(%s) */\n", fn == F_KINETIC ? "T" : "U");
    if (fn == F_FORWARD) emit_fd_helpers(g, b);
    if (fn == F_FORWARD) sd_buf_printf(b, "static inline int %s_%s(", P, fn_names[fn]);
    else if (outarr) sd_buf_printf(b, "static inline void %s_%s(", P, fn_names[fn]);
    else sd_buf_printf(b, "static inline %s_real %s_%s(", P, P, fn_names[fn]);
    first = 1;
    for (c = 0; c < V_NCLASS; c++) {
        if (!(fn_args[fn] & (1 << c))) continue;
        if (!first) sd_buf_puts(b, ", ");
        sd_buf_printf(b, "const %s_%s%s%s", P, arg_type[c], var_arrays[c], c == V_P ? "" : "[]");
        first = 0;
    }
    if (outarr) sd_buf_printf(b, ", %s_real %s[]", P, outarr);
    sd_buf_puts(b, ")\n{\n");
    for (c = 0; c < V_NCLASS; c++)
        if ((fn_args[fn] & (1 << c)) && !(used & (1 << c))) sd_buf_printf(b, "    (void)%s;\n", var_arrays[c]);
    /* sin/cos of the coordinates first, then the temporaries in order */
    for (pass = 0; pass < 2; pass++) {
        for (i = 0; i < r->n; i++) {
            const irn *k = &r->nd[i];
            int id = (int)i;
            if (!p->live[i] || k->op < OP_ADD || is_trig_of_q(r, id) != (pass == 0)) continue;
            if (k->op == OP_CHECK) {
                sd_buf_printf(b, "    if (!%s_fd_pivot_ok((%s)", P, g->fl ? "float" : "double");
                put_operand(b, r, p, k->a);
                sd_buf_printf(b, ", (%s)", g->fl ? "float" : "double");
                put_operand(b, r, p, k->b);
                sd_buf_printf(b, ")) {\n        return %s_fd_fail(qdd, 1);\n    }\n", P);
                continue;
            }
            if (is_inlined(r, p, id)) continue;
            if (pass == 0 && !g->libm_trig) {
                /* one kernel call gives both; the first of the pair declares them */
                int j = r->nd[k->a].vi;
                if (!sincos_first(sincos_done, j)) continue;
                sd_buf_printf(b, "    %s_real s%d, c%d;\n    %s_sincos(q[%d], &s%d, &c%d);\n", P,
                              j + 1, j + 1, P, j, j + 1, j + 1);
                uses_sincos = 1;
                continue;
            }
            if (pass == 0) {
                sd_buf_printf(b, "    const %s_real ", P);
                put_operand(b, r, p, id);
                sd_buf_puts(b, " = ");
            } else {
                p->tnum[i] = tcount++;
                sd_buf_printf(b, "    const %s_real t%d = ", P, p->tnum[i]);
            }
            put_node_expr(b, r, p, id);
            sd_buf_puts(b, ";\n");
        }
    }
    for (i = 0; i < os->n; i++) {
        const outv *o = &os->o[i];
        if (!o->arr) sd_buf_puts(b, "    return ");
        else sd_buf_printf(b, "    %s[%zu] = ", o->arr, o->idx);
        if (o->val >= 0) put_operand(b, r, p, o->val);
        else sd_buf_printf(b, "%s[%zu]", os->o[o->copy_of].arr, os->o[o->copy_of].idx);
        sd_buf_puts(b, ";\n");
    }
    if (fn == F_FORWARD) sd_buf_printf(b, "    return %s_fd_result(qdd);\n", P);
    sd_buf_puts(b, "}\n");
    return uses_sincos;
}

/* Builds every applicable variant of fn, keeps the cheapest (first on a
 * tie), counts it and prints it when b != NULL.  The best IR so far is kept
 * rather than built again at the end. */
/* Lowers function fn, keeps the cheapest variant and, if b is given, emits
 * it (*uses_sincos |= 1 when it calls P_sincos). */
static sd_status do_function(const gen *g, int fn, sd_buf *b, sd_op_counts *ops, int *uses_sincos)
{
    int variant, best = -1;
    double best_cost = 0.0;
    ir r, br;
    outs os, bos;
    prog p;
    sd_op_counts cnt;
    sd_status st = SD_OK;
    memset(&os, 0, sizeof os);
    memset(&bos, 0, sizeof bos);
    for (variant = 0; variant < NVARIANTS; variant++) {
        int rc = build(g, fn, variant, &r, &os), keep = 0;
        if (rc == 0 && prog_analyse(&r, &os, &p, &cnt) == 0) {
            if (best < 0 || op_cost(&cnt) < best_cost) {
                keep = 1;
                best_cost = op_cost(&cnt);
            }
            prog_free(g->ctx, &p);
        }
        if (rc < 0 || r.failed) {
            ir_free(&r);
            st = sd_ctx_status(g->ctx) ? sd_ctx_status(g->ctx) : SD_EINVAL;
            break;
        }
        if (keep) {
            outs t = bos;
            if (best >= 0) ir_free(&br);
            best = variant;
            br = r;
            bos = os;
            os = t;
        } else {
            ir_free(&r);
        }
    }
    if (st == SD_OK && (best < 0 || prog_analyse(&br, &bos, &p, ops) != 0))
        st = sd_ctx_status(g->ctx) ? sd_ctx_status(g->ctx) : SD_EINVAL;
    if (st == SD_OK) {
        if (b && emit_function(g, fn, &br, &bos, &p, b)) *uses_sincos = 1;
        prog_free(g->ctx, &p);
    }
    if (best >= 0) ir_free(&br);
    sd_ctx_dealloc(g->ctx, os.o, os.cap * sizeof *os.o);
    sd_ctx_dealloc(g->ctx, bos.o, bos.cap * sizeof *bos.o);
    return st;
}

/* ------------------------------------------------------------------------ */
/* Names                                                                     */

static const char *const c_keywords[] = {
    /* C keywords (C99, C11, C23) */
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch", "typedef",
    "union", "unsigned", "void", "volatile", "while", "_Bool", "_Complex", "_Imaginary",
    "_Alignas", "_Alignof", "_Atomic", "_Generic", "_Noreturn", "_Static_assert",
    "_Thread_local", "bool", "true", "false", "nullptr", "alignas", "alignof", "constexpr",
    "static_assert", "thread_local", "typeof", "typeof_unqual",
    /* names of the generated code */
    "p", "q", "qd", "qdd", "tau", "M", "C", "G", "D", "unused_", NULL};

/* math.h functions (also with an f or l suffix) and macros */
static const char *const math_names[] = {
    "acos", "asin", "atan", "atan2", "cos", "sin", "tan", "acosh", "asinh", "atanh", "cosh",
    "sinh", "tanh", "exp", "exp2", "expm1", "frexp", "ilogb", "ldexp", "log", "log10", "log1p",
    "log2", "logb", "modf", "scalbn", "scalbln", "cbrt", "fabs", "hypot", "pow", "sqrt", "erf",
    "erfc", "lgamma", "tgamma", "ceil", "floor", "nearbyint", "rint", "lrint", "llrint",
    "round", "lround", "llround", "trunc", "fmod", "remainder", "remquo", "copysign", "nan",
    "nextafter", "nexttoward", "fdim", "fmax", "fmin", "fma", "j0", "j1", "jn", "y0", "y1",
    "yn", "gamma", "drem", "finite", "significand", "scalb", "isnan", "isinf", "isfinite",
    "isnormal", "signbit", "fpclassify", "isgreater", "isgreaterequal", "isless",
    "islessequal", "islessgreater", "isunordered", "HUGE_VAL", "HUGE_VALF", "HUGE_VALL",
    "INFINITY", "NAN", "MATH_ERRNO", "MATH_ERREXCEPT", "math_errhandling", "float_t",
    "double_t", "errno", "sincos", "exp10", "pow10", NULL};

/* Macros and keywords of ordinary headers and dialects: a parameter named
 * like one becomes p->NAME_ (the name is expanded before the compiler sees
 * the member).  gcc's gnu dialects predefine asm, linux, unix, i386;
 * <complex.h> I, complex, imaginary; <stdio.h>, <stdlib.h>, <stddef.h>,
 * <assert.h>, <setjmp.h>, <stdarg.h> and, with _GNU_SOURCE, <math.h> the
 * rest. */
static const char *const libc_names[] = {
    "asm", "linux", "unix", "i386", "i486", "i586", "i686", "x86_64", "complex", "imaginary",
    "I", "NULL", "EOF", "BUFSIZ", "FILENAME_MAX", "FOPEN_MAX", "TMP_MAX", "L_tmpnam",
    "L_ctermid", "L_cuserid", "P_tmpdir", "stdin", "stdout", "stderr", "RAND_MAX",
    "MB_CUR_MAX", "MAXFLOAT", "HUGE", "SNAN", "SNANF", "SNANL", "DOMAIN", "SING", "OVERFLOW",
    "UNDERFLOW", "TLOSS", "PLOSS", "X_TLOSS", "DECIMAL_DIG", "assert", "offsetof", "setjmp",
    "longjmp", "va_arg", "va_start", "va_end", "va_copy", "alloca", "static_assert",
    "noreturn", "NDEBUG", "PATH_MAX", "NAME_MAX", "PIPE_BUF", "NZERO", "NL_ARGMAX",
    "NL_TEXTMAX", NULL};

/* Macro-shaped names of the C library's reserved name spaces: E followed by
 * a digit or capital (<errno.h>), the <limits.h>, <float.h>, <stdint.h>,
 * <stdlib.h>, <stdio.h>, <locale.h>, <signal.h> and <inttypes.h> prefixes,
 * and the suffixes of their limits. */
static int is_libc_macro_shape(const char *s)
{
    static const char *const pre[] = {"FLT_",   "DBL_",    "LDBL_",   "INT",   "UINT",
                                      "LONG_",  "ULONG_",  "LLONG_",  "ULLONG_", "SHRT_",
                                      "USHRT_", "CHAR_",   "SCHAR_",  "UCHAR_", "SIZE_",
                                      "PTRDIFF_", "WCHAR_", "WINT_",  "SIG",    "LC_",
                                      "PRI",    "SCN",     "EXIT_",   "SEEK_",  "MB_",
                                      "SYMDYN_", NULL};
    static const char *const suf[] = {"_MAX", "_MIN", "_BIT", "_DIG", "_EPSILON", "_H", NULL};
    size_t i, len = strlen(s);
    for (i = 0; s[i]; i++)
        if (!((s[i] >= 'A' && s[i] <= 'Z') || (s[i] >= '0' && s[i] <= '9') || s[i] == '_'))
            return 0;
    if (s[0] == 'E' && ((s[1] >= 'A' && s[1] <= 'Z') || (s[1] >= '0' && s[1] <= '9'))) return 1;
    for (i = 0; pre[i]; i++)
        if (strncmp(s, pre[i], strlen(pre[i])) == 0) return 1;
    for (i = 0; suf[i]; i++) {
        size_t l = strlen(suf[i]);
        if (len > l && strcmp(s + len - l, suf[i]) == 0) return 1;
    }
    return 0;
}

static int is_reserved(const char *s)
{
    size_t i, len = strlen(s);
    for (i = 0; libc_names[i]; i++)
        if (strcmp(s, libc_names[i]) == 0) return 1;
    if (is_libc_macro_shape(s)) return 1;
    for (i = 0; c_keywords[i]; i++)
        if (strcmp(s, c_keywords[i]) == 0) return 1;
    for (i = 0; math_names[i]; i++) {
        size_t l = strlen(math_names[i]);
        if (strcmp(s, math_names[i]) == 0) return 1;
        /* sinf, cosl, ... */
        if (len == l + 1 && (s[l] == 'f' || s[l] == 'l') && strncmp(s, math_names[i], l) == 0)
            return 1;
    }
    /* s1, c2, t0: the generated locals; M_PI, FP_NAN, __x, _X: reserved */
    if ((s[0] == 's' || s[0] == 'c' || s[0] == 't') && s[1]) {
        for (i = 1; s[i] >= '0' && s[i] <= '9'; i++) {
        }
        if (!s[i]) return 1;
    }
    if (strncmp(s, "M_", 2) == 0 || strncmp(s, "FP_", 3) == 0) return 1;
    if (s[0] == '_' && (s[1] == '_' || (s[1] >= 'A' && s[1] <= 'Z'))) return 1;
    return 0;
}

/* The header's own macros: <P>_DOF and <P>_REAL (its include guard is
 * SYMDYN_..., caught by is_reserved). */
static int is_own_macro(const char *P, const char *s)
{
    size_t lp = strlen(P);
    return strncmp(s, P, lp) == 0 && (strcmp(s + lp, "_DOF") == 0 || strcmp(s + lp, "_REAL") == 0);
}

static void gen_free(gen *g)
{
    size_t i;
    if (g->pname) {
        for (i = 0; i < g->np; i++) sd_ctx_dealloc(g->ctx, g->pname[i], g->pnamesz[i]);
        sd_ctx_dealloc(g->ctx, g->pname, g->np * sizeof *g->pname);
        sd_ctx_dealloc(g->ctx, g->pnamesz, g->np * sizeof *g->pnamesz);
    }
    pmap_free(g->ctx, &g->syms);
}

static sd_status gen_init(gen *g, const sd_dynamics *d, const sd_codegen_opts *opts)
{
    size_t i, j;
    const char *src;
    memset(g, 0, sizeof *g);
    if (!d || !d->ctx) return SD_EINVAL;
    g->d = d;
    g->ctx = d->ctx;
    g->n = d->n;
    g->fl = opts ? opts->use_float : 0;
    g->libm_trig = opts ? opts->libm_trig : 0;
    if (!d->model || !d->q || !d->qd || !d->qdd || !d->M || d->n == 0)
        return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: incomplete dynamics");
    if (d->n > 4096) return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: too many coordinates");
    /* identifier prefix: given, or the model name in lower case */
    src = opts && opts->prefix ? opts->prefix : sd_model_name(d->model);
    if (!src || !src[0]) src = "model";
    for (i = 0; src[i]; i++) {
        char c = src[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
                 (i > 0 && c >= '0' && c <= '9');
        if (i + 1 >= sizeof g->prefix)
            return sd_ctx_error(g->ctx, SD_EINVAL,
                                "codegen: prefix '%.40s...' longer than %zu characters", src,
                                sizeof g->prefix - 3);
        if (!ok && opts && opts->prefix)
            return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: invalid prefix '%s'", src);
        if (!ok) c = (c >= '0' && c <= '9') ? c : '_';
        if (!opts || !opts->prefix) c = (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
        g->prefix[i] = c;
    }
    /* identifiers starting with '_' are reserved for the implementation at
     * file scope (a model named "_" gave `typedef __REAL __real;`, a gcc
     * keyword): a given prefix is refused, a model name gets "m" */
    if (g->prefix[0] == '_' && opts && opts->prefix)
        return sd_ctx_error(g->ctx, SD_EINVAL,
                            "codegen: prefix '%s' starts with '_' (reserved in C)", src);
    if (g->prefix[0] == '_') {
        memmove(g->prefix + 1, g->prefix, sizeof g->prefix - 1);
        g->prefix[0] = 'm';
        g->prefix[sizeof g->prefix - 1] = 0;
    } else if (g->prefix[0] >= '0' && g->prefix[0] <= '9') {
        memmove(g->prefix + 2, g->prefix, sizeof g->prefix - 2);
        g->prefix[0] = 'm';
        g->prefix[1] = '_';
        g->prefix[sizeof g->prefix - 1] = 0;
    }
    /* parameters, mangled where they collide with C or generated names */
    g->np = sd_model_nparams(d->model);
    if (g->np) {
        g->pname = sd_ctx_alloc(g->ctx, g->np * sizeof *g->pname);
        g->pnamesz = sd_ctx_alloc(g->ctx, g->np * sizeof *g->pnamesz);
        if (!g->pname || !g->pnamesz) {
            sd_ctx_dealloc(g->ctx, g->pname, g->pname ? g->np * sizeof *g->pname : 0);
            sd_ctx_dealloc(g->ctx, g->pnamesz, g->pnamesz ? g->np * sizeof *g->pnamesz : 0);
            g->pname = NULL;
            return SD_ENOMEM;
        }
        memset(g->pname, 0, g->np * sizeof *g->pname);
        memset(g->pnamesz, 0, g->np * sizeof *g->pnamesz);
    }
    for (i = 0; i < g->np; i++) {
        sd_expr *s = sd_model_param(d->model, i);
        const char *nm = s ? sd_expr_name(s) : NULL;
        size_t len;
        if (!nm) {
            gen_free(g);
            return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: parameter %zu has no name", i);
        }
        len = strlen(nm);
        g->pnamesz[i] = len + 2;
        g->pname[i] = sd_ctx_alloc(g->ctx, len + 2);
        if (!g->pname[i]) {
            g->pnamesz[i] = 0;
            gen_free(g);
            return SD_ENOMEM;
        }
        memcpy(g->pname[i], nm, len + 1);
        if (is_reserved(nm) || is_own_macro(g->prefix, nm)) memcpy(g->pname[i] + len, "_", 2);
        for (j = 0; j < i; j++) {
            if (strcmp(g->pname[i], g->pname[j]) == 0) {
                sd_status st = sd_ctx_error(g->ctx, SD_EINVAL,
                                            "codegen: parameter names '%s' and '%s' collide "
                                            "after mangling",
                                            sd_expr_name(sd_model_param(d->model, j)), nm);
                gen_free(g);
                return st;
            }
        }
        if (pmap_put(g->ctx, &g->syms, s, V_P << 24 | (int)i)) {
            gen_free(g);
            return SD_ENOMEM;
        }
    }
    for (i = 0; i < g->n; i++) {
        if (pmap_put(g->ctx, &g->syms, d->q[i], V_Q << 24 | (int)i) ||
            pmap_put(g->ctx, &g->syms, d->qd[i], V_QD << 24 | (int)i) ||
            pmap_put(g->ctx, &g->syms, d->qdd[i], V_QDD << 24 | (int)i)) {
            gen_free(g);
            return SD_ENOMEM;
        }
    }
    return SD_OK;
}

/* ------------------------------------------------------------------------ */
/* The header                                                                */

static void put_upper(sd_buf *b, const char *s)
{
    for (; *s; s++) {
        char c = *s;
        sd_buf_putn(b, c >= 'a' && c <= 'z' ? (c = (char)(c - 'a' + 'A'), &c) : &c, 1);
    }
}

/* The include guard of prefix P: SYMDYN_GENERATED_<P in upper case>_H for
 * a prefix without capitals (as always), SYMDYN_GENERATED__<P>_H otherwise,
 * so that --prefix arm and --prefix ARM (two headers that can be included
 * together) get different guards.  P never starts with '_' (gen_init), so
 * the two forms never meet. */
static void put_guard(sd_buf *b, const char *P)
{
    const char *c;
    int caps = 0;
    for (c = P; *c; c++)
        if (*c >= 'A' && *c <= 'Z') caps = 1;
    sd_buf_puts(b, caps ? "SYMDYN_GENERATED__" : "SYMDYN_GENERATED_");
    if (caps) sd_buf_puts(b, P);
    else put_upper(b, P);
    sd_buf_puts(b, "_H");
}

/* a comment-safe copy of s (no comment terminators, no control characters) */
static void put_comment_text(sd_buf *b, const char *s)
{
    for (; *s; s++) {
        char c = *s;
        if ((unsigned char)c < 32 || c == 127) c = ' ';
        if (c == '/' && s[1] == '*') c = '|';
        if (c == '*' && s[1] == '/') c = '+';
        sd_buf_putn(b, &c, 1);
    }
}

static void emit_preamble(const gen *g, const sd_codegen_opts *opts, sd_buf *b)
{
    const sd_dynamics *d = g->d;
    const char *P = g->prefix, *fl = g->fl ? "f" : "";
    const char *src = opts && opts->source ? opts->source : sd_model_name(d->model);
    size_t i, nmangled = 0;
    sd_buf_puts(b, "/* ");
    sd_buf_printf(b, "%s.h -- generated by symdyn %s from ", P, SD_VERSION_STRING);
    put_comment_text(b, src ? src : "(unnamed model)");
    sd_buf_puts(b, ", do not edit.\n *\n");
    sd_buf_puts(b, " * Rigid-body dynamics of model \"");
    put_comment_text(b, sd_model_name(d->model) ? sd_model_name(d->model) : "");
    sd_buf_printf(b, "\" (%zu degree%s of freedom):\n", g->n, g->n == 1 ? "" : "s");
    sd_buf_puts(b,
                " *\n"
                " *     M(q) qdd + C(q, qd) qd + G(q) + D(q, qd) = tau\n"
                " *\n"
                " * USAGE\n"
                " *   #include \"this header\" in any number of C99 (or later) files.  Every\n"
                " *   function is `static inline`: no separate implementation file, no\n"
                " *   link-time symbols.  It needs <math.h> and the freestanding <stdint.h>\n"
                " *   and nothing else: no malloc, no stdio, no global state, no recursion,\n"
                " *   no loops; the caller owns every array (all arrays are row-major,\n"
                " *   matrices n*n).\n"
                " *\n"
                " * NUMBER TYPE\n");
    sd_buf_printf(b,
                  " *   %s_real is %s_REAL, by default %s (generated %s).  The literals\n"
                  " *   and math functions were generated for %s: to change precision,\n"
                  " *   regenerate (symdyn c --float); defining %s_REAL first is an #error.\n",
                  P, P, g->fl ? "float" : "double", g->fl ? "with --float" : "without --float",
                  g->fl ? "float (1.0f, sinf)" : "double (1.0, sin)", P);
    sd_buf_puts(b, " *\n * COORDINATES (index: name)\n");
    for (i = 0; i < g->n; i++) {
        sd_buf_printf(b, " *   q[%zu] = ", i);
        put_comment_text(b, sd_expr_name(d->q[i]) ? sd_expr_name(d->q[i]) : "?");
        sd_buf_printf(b, " (%s)%s\n",
                      sd_model_coord_kind(d->model, i) == SD_REVOLUTE ? "revolute, rad" : "prismatic",
                      sd_model_is_actuated(d->model, i) ? "" : ", unactuated: pass tau = 0");
    }
    sd_buf_printf(b, " *   qd[] and qdd[] are their first and second time derivatives.\n"
                     " *\n * PARAMETERS (%s_params, filled by %s_default_params)\n", P, P);
    if (!g->np) sd_buf_puts(b, " *   none; the struct holds one unused placeholder member\n"
                               " *   (`char unused_`) because C forbids empty structs.\n");
    for (i = 0; i < g->np; i++) {
        double v;
        sd_buf_printf(b, " *   p->%s", g->pname[i]);
        if (sd_model_param_default(d->model, i, &v)) {
            sd_buf_puts(b, " = ");
            put_double(b, v, 0);
        } else {
            sd_buf_puts(b, " (no default: 0)");
        }
        if (strcmp(g->pname[i], sd_expr_name(sd_model_param(d->model, i))) != 0) nmangled++;
        sd_buf_puts(b, "\n");
    }
    if (nmangled) {
        sd_buf_puts(b, " *   Renamed because they collide with C keywords, macros of the C library\n"
                       " *   or of gcc's gnu dialect, or generated names:");
        for (i = 0; i < g->np; i++) {
            const char *orig = sd_expr_name(sd_model_param(d->model, i));
            if (strcmp(g->pname[i], orig) != 0) sd_buf_printf(b, " %s -> %s", orig, g->pname[i]);
        }
        sd_buf_puts(b, "\n");
    }
    sd_buf_printf(b,
                  " *\n"
                  " * FUNCTIONS\n"
                  " *   %s_default_params(p)                 defaults where the model gives them, 0 otherwise\n"
                  " *   %s_mass_matrix(p, q, M)              M(q), symmetric (`symdyn check`\n"
                  " *                                        tests that it is positive definite)\n"
                  " *   %s_coriolis_matrix(p, q, qd, C)      C(q, qd) from Christoffel symbols\n"
                  " *   %s_gravity(p, q, G)                  G(q) = dU/dq\n"
                  " *   %s_dissipation(p, q, qd, D)          D = dR/dqd (friction)\n"
                  " *   %s_inverse_dynamics(p, q, qd, qdd, tau)  tau = M qdd + C qd + G + D\n"
                  " *   %s_forward_dynamics(p, q, qd, tau, qdd)  solves M qdd = tau - C qd - G - D;\n"
                  " *       returns 0; 1 if M is not positive definite to working precision (a\n"
                  " *       pivot <= n eps tr(M)), 2 if a qdd[i] is not finite (NaN/Inf in the\n"
                  " *       input); on failure every qdd[i] is NaN (docs/generated-code.md)\n"
                  " *   %s_kinetic_energy(p, q, qd)          T = 1/2 qd^T M qd\n"
                  " *   %s_potential_energy(p, q)            U\n"
                  " */\n",
                  P, P, P, P, P, P, P, P, P);
    sd_buf_puts(b, "#ifndef ");
    put_guard(b, P);
    sd_buf_puts(b, "\n#define ");
    put_guard(b, P);
    sd_buf_puts(b, "\n\n#include <math.h>\n#include <stdint.h>\n\n");
    /* The literals and functions are for one type: a NAME_REAL defined
     * before the header would silently compile double code as float (or
     * the other way round) */
    sd_buf_printf(b,
                  "#define %s_DOF %zu\n\n#ifdef %s_REAL\n"
                  "#error \"%s_REAL is defined before this header, which was generated for %s: "
                  "regenerate it (symdyn c%s) instead\"\n#endif\n#define %s_REAL %s\n",
                  P, g->n, P, P, g->fl ? "float" : "double", g->fl ? "" : " --float", P,
                  g->fl ? "float" : "double");
    sd_buf_printf(b, "typedef %s_REAL %s_real;\n\n", P, P);
    sd_buf_printf(b, "typedef struct %s_params {\n", P);
    if (!g->np) sd_buf_puts(b, "    char unused_; /* the model has no parameters */\n");
    for (i = 0; i < g->np; i++) {
        const char *orig = sd_expr_name(sd_model_param(d->model, i));
        sd_buf_printf(b, "    %s_real %s;", P, g->pname[i]);
        if (strcmp(orig, g->pname[i]) != 0) sd_buf_printf(b, " /* model name: %s */", orig);
        sd_buf_puts(b, "\n");
    }
    sd_buf_printf(b, "} %s_params;\n\n", P);
    sd_buf_printf(b, "/* default_params:()->(p) */\nstatic inline void %s_default_params(%s_params *p)\n{\n",
                  P, P);
    if (!g->np) sd_buf_puts(b, "    p->unused_ = 0;\n");
    for (i = 0; i < g->np; i++) {
        double v = 0.0;
        sd_model_param_default(d->model, i, &v);
        sd_buf_printf(b, "    p->%s = ", g->pname[i]);
        put_double(b, v, 0);
        sd_buf_printf(b, "%s;\n", fl);
    }
    sd_buf_puts(b, "}\n");
}

/* The sin/cos kernel of the generated headers.  libm's sincos is the floor
 * of a small function like the PUMA's gravity vector (4 angles: 40 ns of its
 * 44), and a microcontroller's libm is slower still.  The kernel reduces
 * x = a + r, a = k pi/32, |r| <= pi/64 (Cody-Waite: pi/32 in three parts, the
 * first two short enough that k times them is exact for |x| <= limit), takes
 * sin a and cos a from a 64-entry table of correctly rounded values, and
 * sin r, 1 - cos r from their Taylor polynomials (remainders below 1e-19
 * relative at |r| = pi/64).  Then sin x = sin a + (cos a sin r - sin a (1 -
 * cos r)): a small correction added to a table value.  Within 3 ulp of the
 * exact result (tests/codegen/trig.c; the worst cases, about 2.2 ulp in
 * double and 2.5 in float, are results near sin(pi/64), where r's own
 * rounding is as large as the result's ulp), no branch but the range check,
 * and no dependence on the platform's libm.  The table and the split of
 * pi/32 were computed with 90-digit arithmetic; the polynomial coefficients
 * are 1/n!, written as quotients the compiler rounds correctly (every such
 * n! is exact in the type). */
typedef struct trig_kernel {
    const char *limit, *bias, *inv_step, *step[3];
    const char *table[15]; /* sin(j pi/32), j = 1..15, correctly rounded */
    int sin_last, cos_last; /* highest power of r in the polynomials */
} trig_kernel;

static const trig_kernel trig_double = {
    "1e5", "1048576.5", "10.185916357881302",
    {"0.09817477042088285", "3.798187816439979e-12", "1.2639164054974691e-22"},
    {"0.0980171403295606", "0.19509032201612828", "0.2902846772544624", "0.3826834323650898",
     "0.47139673682599764", "0.5555702330196022", "0.6343932841636455", "0.7071067811865476",
     "0.773010453362737", "0.8314696123025452", "0.881921264348355", "0.9238795325112867",
     "0.9569403357322088", "0.9807852804032304", "0.9951847266721969"},
    9, 8};
/* float: |k| < 4096, pi/32 in 12 + 12 + 24 bits */
static const trig_kernel trig_float = {
    "400.0f", "4096.5f", "10.1859159f",
    {"0.0981750488f", "-2.78349034e-07f", "-5.44094735e-11f"},
    {"0.0980171412f", "0.195090324f", "0.290284663f", "0.382683426f", "0.471396744f",
     "0.555570245f", "0.634393275f", "0.707106769f", "0.773010433f", "0.831469595f",
     "0.881921291f", "0.923879504f", "0.956940353f", "0.980785251f", "0.99518472f"},
    5, 4};

/* sum of (-1)^.. r^i / i! for i = first, first + 2, ..., last, as Horner in
 * z = r^2 ("1.0 / 6.0 + z * (...)"), sign of the first term positive */
static void put_taylor(sd_buf *b, int first, int last, int fl)
{
    double fact = 1.0;
    int i, depth = 0;
    const char *f = fl ? "f" : "";
    for (i = 2; i <= first; i++) fact *= i;
    for (i = first; i <= last; i += 2) {
        if (i > first) {
            sd_buf_puts(b, " + z * (");
            depth++;
        }
        sd_buf_printf(b, "%s1.0%s / %.0f.0%s", (i - first) % 4 ? "-" : "", f, fact, f);
        fact *= (double)(i + 1) * (double)(i + 2);
    }
    while (depth-- > 0) sd_buf_puts(b, ")");
}

static void emit_sincos_kernel(const gen *g, sd_buf *b)
{
    const trig_kernel *t = g->fl ? &trig_float : &trig_double;
    const char *P = g->prefix, *f = g->fl ? "f" : "";
    int j;
    sd_buf_printf(b,
                  "\n/* sin(x) and cos(x) together, for the functions below: for |x| <= %s\n"
                  " * from a table of sin(j pi/32) and short polynomials, within 3 ulp of the\n"
                  " * exact values whatever the platform's libm; larger |x|, inf and NaN go\n"
                  " * to <math.h>.  It needs IEEE arithmetic as C99 defines it: under\n"
                  " * -ffast-math (__FAST_MATH__) it calls <math.h>; -fassociative-math alone\n"
                  " * is not detected (symdyn c --libm-trig for such builds). */\n",
                  t->limit);
    /* gcc keeps one out-of-line copy once a header has a few dozen call
     * sites, which costs more than the kernel (a call, s and c through memory) */
    sd_buf_printf(b, "#if defined(__GNUC__)\n__attribute__((always_inline))\n#endif\n"
                     "static inline void %s_sincos(%s_real x, %s_real *s, %s_real *c)\n{\n", P, P, P, P);
    /* __FAST_MATH__: gcc and clang under -ffast-math/-Ofast, which may
     * reassociate the reduction into x - k (pi/32) and lose it entirely */
    sd_buf_printf(b, "#if defined(__FAST_MATH__)\n"
                     "    /* -ffast-math may regroup the reduction below and ruin it */\n"
                     "    *s = sin%s(x);\n    *c = cos%s(x);\n#else\n", f, f);
    sd_buf_printf(b, "    /* sin(j pi/32) for j = 0 to 63 */\n    static const %s_real sin_pi_32[64] = {", P);
    for (j = 0; j < 64; j++) {
        int m = j % 32, neg = j >= 32;
        if (j % 4 == 0) sd_buf_puts(b, "\n       ");
        if (m == 0) sd_buf_printf(b, " 0.0%s", f);
        else if (m == 16) sd_buf_printf(b, " %s1.0%s", neg ? "-" : "", f);
        else sd_buf_printf(b, " %s%s", neg ? "-" : "", t->table[(m < 16 ? m : 32 - m) - 1]);
        if (j < 63) sd_buf_puts(b, ",");
    }
    sd_buf_puts(b, "};\n");
    sd_buf_printf(b, "    if (!(x >= -%s && x <= %s)) {\n        *s = sin%s(x);\n        *c = cos%s(x);\n"
                     "    } else {\n", t->limit, t->limit, f, f);
    sd_buf_printf(b, "        /* k: the integer nearest to x / (pi/32) */\n"
                     "        const long k = (long)(x * %s + %s) - %.*sL;\n", t->inv_step, t->bias,
                  (int)(strchr(t->bias, '.') - t->bias), t->bias);
    /* long: x * 10.18... + 1048576.5 reaches 2.1e6, beyond a 16-bit int
     * (AVR); long has at least 32 bits by definition */
    sd_buf_printf(b, "        const unsigned j = (unsigned)((unsigned long)k & 63u);\n"
                     "        const %s_real kd = (%s_real)k;\n", P, P);
    sd_buf_printf(b, "        const %s_real r = ((x - kd * %s) - kd * %s) - kd * %s;\n", P, t->step[0],
                  t->step[1], t->step[2]);
    sd_buf_printf(b, "        const %s_real z = r * r;\n", P);
    sd_buf_printf(b, "        const %s_real sin_r = r - r * z * (", P);
    put_taylor(b, 3, t->sin_last, g->fl);
    sd_buf_printf(b, ");\n        const %s_real one_minus_cos_r = 0.5%s * z - z * z * (", P, f);
    put_taylor(b, 4, t->cos_last, g->fl);
    sd_buf_puts(b, ");\n");
    sd_buf_printf(b, "        const %s_real sin_a = sin_pi_32[j], cos_a = sin_pi_32[(j + 16u) & 63u];\n", P);
    sd_buf_puts(b, "        *s = sin_a + (cos_a * sin_r - sin_a * one_minus_cos_r);\n"
                   "        *c = cos_a - (sin_a * sin_r + cos_a * one_minus_cos_r);\n"
                   "    }\n#endif\n}\n");
}

sd_status sd_codegen_c(const sd_dynamics *d, const sd_codegen_opts *opts, sd_buf *out)
{
    gen g;
    sd_status st;
    int fn, uses_sincos = 0;
    sd_buf body;
    if (!d || !out) return d && d->ctx ? sd_ctx_error(d->ctx, SD_EINVAL, "codegen: NULL argument") : SD_EINVAL;
    st = gen_init(&g, d, opts);
    if (st != SD_OK) return st;
    emit_preamble(&g, opts, out);
    /* the functions first, so that the kernel is emitted only if one calls it */
    sd_buf_init(&body, g.ctx);
    for (fn = 0; fn < SD_CODEGEN_NFUNCS && st == SD_OK; fn++) {
        sd_op_counts ops;
        sd_buf_puts(&body, "\n");
        st = do_function(&g, fn, &body, &ops, &uses_sincos);
    }
    if (st == SD_OK) {
        if (uses_sincos) emit_sincos_kernel(&g, out);
        sd_buf_putn(out, body.data ? body.data : "", body.len);
        if (body.failed) out->failed = 1;
        sd_buf_puts(out, "\n#endif /* ");
        put_guard(out, g.prefix);
        sd_buf_puts(out, " */\n");
        if (out->failed) st = SD_ENOMEM;
    }
    sd_buf_free(&body);
    gen_free(&g);
    return st;
}

sd_status sd_codegen_stats(const sd_dynamics *d, const sd_codegen_opts *opts,
                           sd_function_stats stats[SD_CODEGEN_NFUNCS])
{
    gen g;
    sd_status st;
    int fn;
    if (!d || !stats) return d && d->ctx ? sd_ctx_error(d->ctx, SD_EINVAL, "codegen: NULL argument") : SD_EINVAL;
    st = gen_init(&g, d, opts);
    if (st != SD_OK) return st;
    for (fn = 0; fn < SD_CODEGEN_NFUNCS && st == SD_OK; fn++) {
        stats[fn].name = fn_names[fn];
        st = do_function(&g, fn, NULL, &stats[fn].ops, NULL);
    }
    gen_free(&g);
    return st;
}

/* Operations of the live nodes reachable from id not yet marked (the
 * liveness of prog_analyse, built up root by root: a lower bound of the
 * final counts that only grows).  Explicit stack, no recursion. */
static int mark_live(ir *r, unsigned char *live, int **stack, size_t *scap, int id, sd_op_counts *c)
{
    size_t sp = 0;
    if (id < 0 || live[id]) return 0;
    live[id] = 1;
    if (*scap == 0 && grow_to(r, (void **)stack, scap, sizeof **stack, 256)) return -1;
    (*stack)[sp++] = id;
    while (sp) {
        const irn *k = &r->nd[(*stack)[--sp]];
        int kids[2], nk = 0, j;
        switch (k->op) {
        case OP_ADD:
        case OP_SUB: c->add++; break;
        case OP_MUL: c->mul++; break;
        case OP_DIV: c->div++; break;
        case OP_CALL:
        case OP_POW: c->call++; break;
        default: break;
        }
        if (k->op >= OP_ADD) {
            if (k->a >= 0) kids[nk++] = k->a;
            if (k->b >= 0 && k->op != OP_NEG && k->op != OP_CALL) kids[nk++] = k->b;
        }
        for (j = 0; j < nk; j++) {
            if (live[kids[j]]) continue;
            live[kids[j]] = 1;
            if (sp == *scap && grow_to(r, (void **)stack, scap, sizeof **stack, *scap * 2)) return -1;
            (*stack)[sp++] = kids[j];
        }
    }
    return 0;
}

/* One lowering of the roots for sd_codegen_count_ops, in the plain order or
 * with prelower.  Stops (returns 1, *out a lower bound) once the live
 * operations of the roots lowered so far reach climit (adds + muls + divs)
 * or wlimit (op_cost); 0 when done (*out exact), -1 on error. */
static int count_once(gen *g, size_t n, sd_expr *const *roots, int pre, size_t climit,
                      double wlimit, sd_op_counts *out)
{
    ir r;
    outs os;
    prog p;
    rootlist rs;
    size_t i, lcap = 0, scap = 0;
    unsigned char *live = NULL;
    int *stack = NULL;
    int rc = 0;
    sd_op_counts part;
    memset(&os, 0, sizeof os);
    memset(&part, 0, sizeof part);
    ir_init(&r, g, (1 << V_NCLASS) - 1);
    r.anysym = 1;
    rs.e = (sd_expr **)roots;
    rs.n = rs.cap = n;
    if (pre) prelower(&r, &rs);
    for (i = 0; i < n && !r.failed; i++) {
        int v = mat(&r, lower_or_zero(&r, roots[i]));
        outs_add(&r, &os, "r", i, v, 0);
        if (v < 0 || r.failed || (climit == SIZE_MAX && wlimit == HUGE_VAL)) continue;
        if (lcap < r.n) {
            size_t old = lcap;
            if (grow_to(&r, (void **)&live, &lcap, 1, r.cap)) break;
            memset(live + old, 0, lcap - old);
        }
        if (mark_live(&r, live, &stack, &scap, v, &part)) break;
        if (part.add + part.mul + part.div >= climit || op_cost(&part) >= wlimit) {
            rc = 1;
            *out = part;
            break;
        }
    }
    if (rc == 0) {
        if (!r.failed) optimise(&r, &os);
        if (r.failed || prog_analyse(&r, &os, &p, out) != 0) rc = -1;
        else prog_free(g->ctx, &p);
    }
    if (r.failed) rc = -1;
    sd_ctx_dealloc(g->ctx, live, lcap);
    sd_ctx_dealloc(g->ctx, stack, scap * sizeof *stack);
    ir_free(&r);
    sd_ctx_dealloc(g->ctx, os.o, os.cap * sizeof *os.o);
    return rc;
}

/* Both orders of lowering sd_codegen_c tries, the cheaper (by op_cost, the
 * plain order on a tie) kept.  The prelower order stops as soon as it cannot
 * be cheaper than the plain one; with a limit both stop once they reach it
 * (the result is then >= limit whichever would have been kept). */
sd_status sd__codegen_count_ops_below(sd_ctx *ctx, size_t n, sd_expr *const *roots, int use_float,
                                      size_t limit, sd_op_counts *out, int *over)
{
    gen g;
    sd_op_counts a, b;
    int ra, rb = 0;
    if (!ctx) return SD_EINVAL;
    if (!out || !over || (n && !roots)) return sd_ctx_error(ctx, SD_EINVAL, "codegen: NULL argument");
    memset(out, 0, sizeof *out);
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    *over = 0;
    memset(&g, 0, sizeof g);
    g.ctx = ctx;
    g.fl = use_float;
    ra = count_once(&g, n, roots, 0, limit, HUGE_VAL, &a);
    if (ra == 0) {
        /* b is kept only if op_cost(b) < op_cost(a) */
        rb = count_once(&g, n, roots, 1, SIZE_MAX, op_cost(&a), &b);
        if (rb == 1) b = a, rb = 2; /* b cannot win */
    } else if (ra == 1) {
        rb = count_once(&g, n, roots, 1, limit, HUGE_VAL, &b);
        /* a >= limit; b too, or b exact: then a (>= its partial) decides */
        if (rb == 0 && !(op_cost(&b) < op_cost(&a)))
            ra = count_once(&g, n, roots, 0, SIZE_MAX, HUGE_VAL, &a);
    }
    pmap_free(ctx, &g.syms);
    if (ra < 0 || rb < 0) return sd_ctx_status(ctx) ? sd_ctx_status(ctx) : SD_EINVAL;
    if (ra == 1 && rb == 1) {
        *out = b;
        *over = 1;
    } else {
        *out = op_cost(&b) < op_cost(&a) ? b : a;
    }
    return SD_OK;
}

sd_status sd_codegen_count_ops(sd_ctx *ctx, size_t n, sd_expr *const *roots, int use_float,
                               sd_op_counts *out)
{
    int over;
    if (!ctx) return SD_EINVAL;
    if (!out || (n && !roots)) return sd_ctx_error(ctx, SD_EINVAL, "codegen: NULL argument");
    return sd__codegen_count_ops_below(ctx, n, roots, use_float, SIZE_MAX, out, &over);
}
