/*
 * simplify.c -- expansion, the trigonometric-polynomial normal form, equality
 * and the compact printing form.
 *
 * All the algebra happens on an internal sparse polynomial ("poly") that
 * lives only for one call: building a hash-consed node for every
 * intermediate term of a 6-joint mass matrix would exhaust memory, so nodes
 * are made only for atoms and for the final result.
 *
 *   atom   an index into the call's atom table: a symbol, pi, a number base
 *          with a fractional exponent (3^(1/2)), sin(A) / cos(A) of an angle
 *          node A (a trig pair, partners of each other), or an opaque node
 *          (exp(..), a sum raised to -1, ...).
 *   fac    atom ^ (en/ed), ed > 0, en != 0.
 *   term   coefficient * sorted list of facs (sorted by atom index).
 *   poly   a list of terms with distinct monomials and nonzero coefficients.
 *
 * Coefficients are exact int64 rationals; an operation that would overflow
 * falls back to a double ("real") coefficient, never wraps.
 *
 * Atom indices are given in discovery order, which is deterministic for a
 * given input; order of terms inside a poly never reaches the output because
 * the result is rebuilt with the canonicalising builders sd_expr_add_n /
 * sd_expr_mul_n.  Where the compact form has to choose (ties in factoring),
 * it compares atom nodes with sd_expr_cmp.
 *
 * Normal-form rules (sd_expr_normal):
 *  - sin/cos/tan(u): u is normalised; every term k*m of u (m a monomial, k =
 *    p/q rational) becomes the angle atom m/q taken p times (|p| <= 32;
 *    larger multiples keep (k*m) as the angle), so sin(3x/2) is expanded in
 *    sin(x/2), cos(x/2) while sin(x/2) and sin(x) stay unrelated atoms.
 *    Integer multiples use the Chebyshev recurrences, sums the angle-sum
 *    identities.  An offset k*pi is exact where sin/cos are 0, +-1, +-1/2,
 *    +-3^(1/2)/2; other pi multiples are angle atoms.  A real offset gives
 *    real coefficients.  tan(u) = sin(u) * cos(u)^-1 (cos(u)^-1 a Laurent
 *    monomial when cos(u) is one term, else an opaque atom (normal cos(u))^-1).
 *  - products are distributed, positive integer powers expanded; other powers
 *    of sums are atoms of the normalised base with the exponent kept.
 *  - sin(A)^k, k integer >= 2, is rewritten with sin^2 = 1 - cos^2 while
 *    terms are formed, so sin exponents are in {0, 1} (negative allowed).
 *  - number bases: integer parts of exponents are folded into coefficients.
 */
#include "expr/expr_internal.h"
#include "expr/rational.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SIMP_MAX_DEPTH 4000 /* recursion bound on node nesting */
#define SIMP_MAX_MULT 32    /* largest integer angle multiple expanded */

/* ------------------------------------------------------------------------ */
/* Coefficients                                                              */

typedef struct cf {
    int64_t n, d; /* exact: d > 0, lowest terms */
    double r;     /* real value when real != 0 */
    int real;
} cf;

static cf cf_int(int64_t v)
{
    cf c;
    c.n = v;
    c.d = 1;
    c.r = 0.0;
    c.real = 0;
    return c;
}

static cf cf_realv(double v)
{
    cf c;
    c.n = 0;
    c.d = 1;
    c.r = (v == 0.0) ? 0.0 : v;
    c.real = 1;
    return c;
}

static double cf_dbl(cf a)
{
    return a.real ? a.r : (double)a.n / (double)a.d;
}

static int cf_is_zero(cf a)
{
    return a.real ? a.r == 0.0 : a.n == 0;
}

static int cf_is_one(cf a)
{
    return !a.real && a.n == 1 && a.d == 1;
}

static cf cf_make(int64_t n, int64_t d)
{
    int64_t g;
    if (d < 0) {
        n = -n;
        d = -d;
    }
    g = sd__gcd64(n, d);
    if (g > 1) {
        n /= g;
        d /= g;
    }
    if (n == 0) d = 1;
    {
        cf c = cf_int(n);
        c.d = d;
        return c;
    }
}

static cf cf_add(cf a, cf b)
{
    int64_t n, d;
    if (a.real || b.real) return cf_realv(cf_dbl(a) + cf_dbl(b));
    if (sd__rat_add(a.n, a.d, b.n, b.d, &n, &d)) return cf_realv(cf_dbl(a) + cf_dbl(b));
    return cf_make(n, d);
}

static cf cf_mul(cf a, cf b)
{
    int64_t n, d;
    if (a.real || b.real) return cf_realv(cf_dbl(a) * cf_dbl(b));
    if (a.n == 0 || b.n == 0) return cf_int(0);
    if (sd__rat_mul(a.n, a.d, b.n, b.d, &n, &d)) return cf_realv(cf_dbl(a) * cf_dbl(b));
    return cf_make(n, d);
}

static cf cf_neg(cf a)
{
    if (a.real) return cf_realv(-a.r);
    a.n = -a.n;
    return a;
}

/* 1/a; a must be nonzero. */
static cf cf_inv(cf a)
{
    if (a.real) return cf_realv(1.0 / a.r);
    return cf_make(a.d, a.n);
}

static cf cf_powi(cf a, int64_t k)
{
    cf r = cf_int(1), b = a;
    uint64_t u = sd__uabs64(k);
    while (u) {
        if (u & 1) r = cf_mul(r, b);
        u >>= 1;
        if (u) b = cf_mul(b, b);
    }
    return k < 0 ? cf_inv(r) : r;
}

/* ------------------------------------------------------------------------ */
/* Polynomials                                                               */

typedef struct fac {
    uint32_t atom;
    int32_t en, ed;
} fac;

typedef struct term {
    cf c;
    size_t off;  /* into the poly's fac pool */
    uint32_t len;
    uint32_t h;
} term;

typedef struct poly {
    term *t;
    size_t nt, ct, nlive;
    fac *f;
    size_t nf, cfac;
    uint32_t *idx; /* open addressing over term index + 1, while building */
    size_t icap;
} poly;

enum { A_PLAIN = 0, A_SIN, A_COS, A_NUM };

typedef struct atom {
    sd_expr *node;
    int kind;
    uint32_t partner; /* the other half of a trig pair */
} atom;

enum { MODE_NORMAL = 0, MODE_EXPAND };

typedef struct st {
    sd_ctx *ctx;
    int mode;
    size_t max_terms; /* 0: no bound */
    int abandoned;    /* bound exceeded: give up quietly */
    int failed;       /* an error is set in ctx */
    int depth;
    atom *atoms;
    size_t natoms, catoms;
    sd_memo atom_memo;  /* node -> atom index + 1 */
    sd_memo angle_memo; /* angle node -> sin atom index + 1 */
    sd_memo pmemo;      /* node -> poly* */
    poly **all;         /* every poly made, freed at the end */
    size_t nall, call;
    fac *tmp1, *tmp2, *tmp3, *tmp4;
    size_t ctmp1, ctmp2, ctmp3, ctmp4;
    int pi_atom; /* index of pi, -1 until seen */
} st;

static int st_ok(const st *s)
{
    return !s->failed && !s->abandoned;
}

static void *st_grow(st *s, void *p, size_t *cap, size_t need, size_t elem)
{
    size_t nc;
    void *q;
    if (need <= *cap) return p;
    nc = *cap ? *cap : 8;
    while (nc < need) nc *= 2;
    q = sd_ctx_realloc(s->ctx, p, *cap * elem, nc * elem);
    if (!q) {
        s->failed = 1;
        return NULL;
    }
    *cap = nc;
    return q;
}

#define GROW(s, arr, cap, need)                                                       \
    do {                                                                              \
        if ((need) > (cap)) {                                                         \
            void *grow_p_ = st_grow((s), (arr), &(cap), (need), sizeof(*(arr)));      \
            if (!grow_p_) return 0;                                                   \
            (arr) = grow_p_;                                                          \
        }                                                                             \
    } while (0)

#define GROWN(s, arr, cap, need)                                                      \
    do {                                                                              \
        if ((need) > (cap)) {                                                         \
            void *grow_p_ = st_grow((s), (arr), &(cap), (need), sizeof(*(arr)));      \
            if (!grow_p_) return NULL;                                                \
            (arr) = grow_p_;                                                          \
        }                                                                             \
    } while (0)

static void poly_free(st *s, poly *p)
{
    if (!p) return;
    sd_ctx_dealloc(s->ctx, p->t, p->ct * sizeof(term));
    sd_ctx_dealloc(s->ctx, p->f, p->cfac * sizeof(fac));
    sd_ctx_dealloc(s->ctx, p->idx, p->icap * sizeof(uint32_t));
    sd_ctx_dealloc(s->ctx, p, sizeof(poly));
}

static poly *poly_new(st *s)
{
    poly *p;
    if (!st_ok(s)) return NULL;
    GROWN(s, s->all, s->call, s->nall + 1);
    p = sd_ctx_alloc(s->ctx, sizeof(poly));
    if (!p) {
        s->failed = 1;
        return NULL;
    }
    memset(p, 0, sizeof(*p));
    s->all[s->nall++] = p;
    return p;
}

static uint32_t mono_hash(const fac *f, size_t n)
{
    uint32_t h = 2166136261u;
    size_t i;
    for (i = 0; i < n; i++) {
        h = (h ^ f[i].atom) * 16777619u;
        h = (h ^ (uint32_t)f[i].en) * 16777619u;
        h = (h ^ (uint32_t)f[i].ed) * 16777619u;
    }
    return h ^ (h >> 15);
}

static int poly_rehash(st *s, poly *p, size_t ncap)
{
    uint32_t *ni = sd_ctx_alloc(s->ctx, ncap * sizeof(uint32_t));
    size_t i;
    if (!ni) {
        s->failed = 1;
        return 0;
    }
    memset(ni, 0, ncap * sizeof(uint32_t));
    for (i = 0; i < p->nt; i++) {
        size_t j = p->t[i].h & (ncap - 1);
        while (ni[j]) j = (j + 1) & (ncap - 1);
        ni[j] = (uint32_t)(i + 1);
    }
    sd_ctx_dealloc(s->ctx, p->idx, p->icap * sizeof(uint32_t));
    p->idx = ni;
    p->icap = ncap;
    return 1;
}

/* Adds c * monomial (already sorted, merged, reduced) to p. */
static int poly_insert(st *s, poly *p, cf c, const fac *f, size_t n)
{
    uint32_t h;
    size_t j;
    term *t;
    if (cf_is_zero(c)) return 1;
    if (!st_ok(s)) return 0;
    if (p->icap < 2 * (p->nt + 1) + 8) {
        if (!poly_rehash(s, p, p->icap ? p->icap * 2 : 16)) return 0;
    }
    h = mono_hash(f, n);
    j = h & (p->icap - 1);
    while (p->idx[j]) {
        t = &p->t[p->idx[j] - 1];
        if (t->h == h && t->len == n && (n == 0 || memcmp(p->f + t->off, f, n * sizeof(fac)) == 0)) {
            int wasz = cf_is_zero(t->c);
            t->c = cf_add(t->c, c);
            if (cf_is_zero(t->c)) {
                if (!wasz) p->nlive--;
            } else if (wasz) {
                p->nlive++;
            }
            goto check;
        }
        j = (j + 1) & (p->icap - 1);
    }
    GROW(s, p->t, p->ct, p->nt + 1);
    /* At least one slot even for a constant term: a poly with terms then
     * always has f != NULL, so p->f + t->off is never arithmetic on NULL
     * (UB, reported by clang -fsanitize=pointer-overflow). */
    GROW(s, p->f, p->cfac, p->nf + n ? p->nf + n : 1);
    if (n) memcpy(p->f + p->nf, f, n * sizeof(fac));
    t = &p->t[p->nt];
    t->c = c;
    t->off = p->nf;
    t->len = (uint32_t)n;
    t->h = h;
    p->nf += n;
    p->idx[j] = (uint32_t)(++p->nt);
    p->nlive++;
check:
    if (s->max_terms && p->nlive > s->max_terms) {
        s->abandoned = 1;
        return 0;
    }
    return 1;
}

static int exp_add(st *s, int32_t an, int32_t ad, int32_t bn, int32_t bd, int32_t *rn, int32_t *rd)
{
    int64_t n = (int64_t)an * bd + (int64_t)bn * ad, d = (int64_t)ad * bd, g = sd__gcd64(n, d);
    if (g > 1) {
        n /= g;
        d /= g;
    }
    if (n == 0) d = 1;
    if (n > INT32_MAX || n < -INT32_MAX || d > INT32_MAX) {
        sd__fail(s->ctx, SD_EOVERFLOW, "normal form: exponent overflow");
        s->failed = 1;
        return 0;
    }
    *rn = (int32_t)n;
    *rd = (int32_t)d;
    return 1;
}

/* out = a * b (monomials); returns the length or -1.  out must hold la+lb. */
static long mono_mul(st *s, const fac *a, size_t la, const fac *b, size_t lb, fac *out)
{
    size_t i = 0, j = 0, k = 0;
    while (i < la || j < lb) {
        if (j >= lb || (i < la && a[i].atom < b[j].atom)) {
            out[k++] = a[i++];
        } else if (i >= la || b[j].atom < a[i].atom) {
            out[k++] = b[j++];
        } else {
            int32_t n, d;
            if (!exp_add(s, a[i].en, a[i].ed, b[j].en, b[j].ed, &n, &d)) return -1;
            if (n != 0) {
                out[k].atom = a[i].atom;
                out[k].en = n;
                out[k].ed = d;
                k++;
            }
            i++;
            j++;
        }
    }
    return (long)k;
}

static int64_t floordiv(int64_t a, int64_t b)
{
    int64_t q = a / b;
    if ((a % b != 0) && ((a < 0) != (b < 0))) q--;
    return q;
}

/* Folds integer parts of the exponents of number atoms into c, then inserts. */
static int insert_numfold(st *s, poly *p, cf c, const fac *f, size_t n)
{
    size_t i, k = 0;
    int need = 0;
    for (i = 0; i < n; i++) {
        if (s->atoms[f[i].atom].kind == A_NUM && (f[i].en >= f[i].ed || f[i].en < 0)) need = 1;
    }
    if (!need) return poly_insert(s, p, c, f, n);
    GROW(s, s->tmp3, s->ctmp3, n + 1);
    for (i = 0; i < n; i++) {
        fac g = f[i];
        if (s->atoms[g.atom].kind == A_NUM && (g.en >= g.ed || g.en < 0)) {
            int64_t q = floordiv(g.en, g.ed);
            sd_expr *b = s->atoms[g.atom].node;
            cf bc = cf_make(b->u.q.num, b->u.q.den);
            c = cf_mul(c, cf_powi(bc, q));
            g.en = (int32_t)(g.en - q * g.ed);
            if (g.en == 0) continue;
        }
        s->tmp3[k++] = g;
    }
    return poly_insert(s, p, c, s->tmp3, k);
}

static int64_t binom(int64_t m, int64_t j, int *ovf)
{
    int64_t r = 1, i;
    for (i = 1; i <= j; i++) {
        int64_t t;
        if (sd__mul_ovf(r, m - j + i, &t)) {
            *ovf = 1;
            return 0;
        }
        r = t / i;
    }
    return r;
}

/* Adds c * monomial to p, rewriting sin(A)^k (k >= 2 integer) with
 * sin^2 = 1 - cos^2 in normal mode. */
static int add_term(st *s, poly *p, cf c, const fac *f, size_t n)
{
    size_t i, nr = 0;
    enum { MAXR = 64 };
    uint32_t rs[MAXR];
    int64_t rm[MAXR], rj[MAXR];
    if (cf_is_zero(c)) return 1;
    if (s->mode == MODE_NORMAL) {
        for (i = 0; i < n && nr < MAXR; i++)
            if (s->atoms[f[i].atom].kind == A_SIN && f[i].ed == 1 && f[i].en >= 2) rs[nr++] = (uint32_t)i;
    }
    if (nr == 0) return insert_numfold(s, p, c, f, n);
    /* Odometer over j_i = 0..m_i: term sin^r * cos^(2 j_i) * C(m_i, j_i) (-1)^j_i. */
    for (i = 0; i < nr; i++) {
        rm[i] = f[rs[i]].en / 2;
        rj[i] = 0;
    }
    GROW(s, s->tmp2, s->ctmp2, 2 * nr);
    GROW(s, s->tmp4, s->ctmp4, n + 2 * nr);
    for (;;) {
        cf cc = c;
        size_t nd = 0, a, b;
        long len;
        for (i = 0; i < nr; i++) {
            const fac *sf = &f[rs[i]];
            int ovf = 0;
            int64_t bc = binom(rm[i], rj[i], &ovf);
            cf k = ovf ? cf_realv(exp(lgamma((double)rm[i] + 1) - lgamma((double)rj[i] + 1) -
                                      lgamma((double)(rm[i] - rj[i]) + 1)))
                       : cf_int(bc);
            if (rj[i] & 1) k = cf_neg(k);
            cc = cf_mul(cc, k);
            /* delta: sin exponent -> en % 2, cos exponent += 2 j */
            s->tmp2[nd].atom = sf->atom;
            s->tmp2[nd].en = (int32_t)(-(rm[i] * 2));
            s->tmp2[nd].ed = 1;
            nd++;
            if (rj[i]) {
                s->tmp2[nd].atom = s->atoms[sf->atom].partner;
                s->tmp2[nd].en = (int32_t)(2 * rj[i]);
                s->tmp2[nd].ed = 1;
                nd++;
            }
        }
        /* sort the (few) delta entries by atom */
        for (a = 1; a < nd; a++) {
            fac x = s->tmp2[a];
            b = a;
            while (b > 0 && s->tmp2[b - 1].atom > x.atom) {
                s->tmp2[b] = s->tmp2[b - 1];
                b--;
            }
            s->tmp2[b] = x;
        }
        len = mono_mul(s, f, n, s->tmp2, nd, s->tmp4);
        if (len < 0) return 0;
        if (!insert_numfold(s, p, cc, s->tmp4, (size_t)len)) return 0;
        for (i = 0; i < nr; i++) {
            if (++rj[i] <= rm[i]) break;
            rj[i] = 0;
        }
        if (i == nr) break;
    }
    return 1;
}

/* Drops zero terms and the hash index: the poly becomes read-only. */
static void poly_finish(st *s, poly *p)
{
    size_t i, k = 0, nf = 0;
    for (i = 0; i < p->nt; i++) {
        term t = p->t[i];
        if (cf_is_zero(t.c)) continue;
        if (t.len) memmove(p->f + nf, p->f + t.off, t.len * sizeof(fac));
        t.off = nf;
        nf += t.len;
        p->t[k++] = t;
    }
    p->nt = k;
    p->nlive = k;
    p->nf = nf;
    sd_ctx_dealloc(s->ctx, p->idx, p->icap * sizeof(uint32_t));
    p->idx = NULL;
    p->icap = 0;
}

static poly *poly_const(st *s, cf c)
{
    poly *p = poly_new(s);
    if (!p) return NULL;
    if (!add_term(s, p, c, NULL, 0)) return NULL;
    poly_finish(s, p);
    return p;
}

static poly *poly_mono(st *s, cf c, uint32_t a, int32_t en, int32_t ed)
{
    poly *p = poly_new(s);
    fac f;
    if (!p) return NULL;
    f.atom = a;
    f.en = en;
    f.ed = ed;
    if (!add_term(s, p, c, &f, 1)) return NULL;
    poly_finish(s, p);
    return p;
}

/* dst += k * src (dst is being built) */
static int poly_addto(st *s, poly *dst, const poly *src, cf k)
{
    size_t i;
    for (i = 0; i < src->nt; i++) {
        const term *t = &src->t[i];
        if (!add_term(s, dst, cf_mul(k, t->c), src->f + t->off, t->len)) return 0;
    }
    return 1;
}

/* dst += k * a * b */
static int poly_muladd(st *s, poly *dst, const poly *a, const poly *b, cf k)
{
    size_t i, j, maxa = 0, maxb = 0;
    for (i = 0; i < a->nt; i++)
        if (a->t[i].len > maxa) maxa = a->t[i].len;
    for (j = 0; j < b->nt; j++)
        if (b->t[j].len > maxb) maxb = b->t[j].len;
    GROW(s, s->tmp1, s->ctmp1, maxa + maxb + 1);
    for (i = 0; i < a->nt; i++) {
        const term *ta = &a->t[i];
        cf ka = cf_mul(k, ta->c);
        for (j = 0; j < b->nt; j++) {
            const term *tb = &b->t[j];
            long len = mono_mul(s, a->f + ta->off, ta->len, b->f + tb->off, tb->len, s->tmp1);
            if (len < 0) return 0;
            if (!add_term(s, dst, cf_mul(ka, tb->c), s->tmp1, (size_t)len)) return 0;
        }
    }
    return 1;
}

static poly *poly_mul(st *s, const poly *a, const poly *b)
{
    poly *p;
    if (!a || !b) return NULL;
    p = poly_new(s);
    if (!p) return NULL;
    if (!poly_muladd(s, p, a, b, cf_int(1))) return NULL;
    poly_finish(s, p);
    return p;
}

/* a*b + k*c*d */
static poly *poly_mul2(st *s, const poly *a, const poly *b, cf k, const poly *c, const poly *d)
{
    poly *p;
    if (!a || !b || !c || !d) return NULL;
    p = poly_new(s);
    if (!p) return NULL;
    if (!poly_muladd(s, p, a, b, cf_int(1)) || !poly_muladd(s, p, c, d, k)) return NULL;
    poly_finish(s, p);
    return p;
}

/* ------------------------------------------------------------------------ */
/* Atoms                                                                     */

static long atom_get(st *s, sd_expr *node, int kind)
{
    void *v = sd__memo_get(&s->atom_memo, node, NULL);
    atom *a;
    if (v) return (long)((uintptr_t)v - 1);
    if (!st_ok(s)) return -1;
    if (s->natoms >= INT32_MAX) {
        s->failed = 1;
        sd__fail(s->ctx, SD_ENOMEM, "normal form: too many atoms");
        return -1;
    }
    {
        void *q = st_grow(s, s->atoms, &s->catoms, s->natoms + 1, sizeof(atom));
        if (!q) return -1;
        s->atoms = q;
    }
    a = &s->atoms[s->natoms];
    a->node = node;
    a->kind = kind;
    a->partner = 0;
    if (sd__memo_put(s->ctx, &s->atom_memo, node, NULL, (void *)(uintptr_t)(s->natoms + 1)) != 0) {
        s->failed = 1;
        return -1;
    }
    return (long)s->natoms++;
}

/* The sin atom of angle node A (its cos atom is the partner); -1 if the
 * builders fold sin(A) or cos(A) into something else (then the caller keeps
 * the function opaque), -2 on error. */
static long trig_pair(st *s, sd_expr *angle)
{
    void *v = sd__memo_get(&s->angle_memo, angle, NULL);
    sd_expr *sn, *cn;
    long is, ic;
    if (v) return (long)((uintptr_t)v - 1);
    sn = sd_expr_sin(s->ctx, angle);
    cn = sd_expr_cos(s->ctx, angle);
    if (!sn || !cn) {
        s->failed = 1;
        return -2;
    }
    if (sn->kind != SD_FUNC || sn->fn != SD_FN_SIN || sn->u.v.a[0] != angle || cn->kind != SD_FUNC ||
        cn->fn != SD_FN_COS || cn->u.v.a[0] != angle)
        return -1;
    is = atom_get(s, sn, A_SIN);
    ic = atom_get(s, cn, A_COS);
    if (is < 0 || ic < 0) return -2;
    s->atoms[is].kind = A_SIN;
    s->atoms[ic].kind = A_COS;
    s->atoms[is].partner = (uint32_t)ic;
    s->atoms[ic].partner = (uint32_t)is;
    if (sd__memo_put(s->ctx, &s->angle_memo, angle, NULL, (void *)(uintptr_t)(is + 1)) != 0) {
        s->failed = 1;
        return -2;
    }
    return is;
}

/* ------------------------------------------------------------------------ */
/* Poly -> node                                                              */

static sd_expr *cf_node(st *s, cf c)
{
    return c.real ? sd_expr_real(s->ctx, c.r) : sd_expr_rational(s->ctx, c.n, c.d);
}

static sd_expr *fac_node(st *s, const fac *f)
{
    sd_expr *b = s->atoms[f->atom].node;
    if (f->en == 1 && f->ed == 1) return b;
    return sd_expr_pow(s->ctx, b, sd_expr_rational(s->ctx, f->en, f->ed));
}

static sd_expr *mono_node(st *s, cf c, const fac *f, size_t n)
{
    sd_expr *buf[16], **v = buf, *r;
    size_t i;
    if (n + 1 > 16) {
        v = sd_ctx_alloc(s->ctx, (n + 1) * sizeof(*v));
        if (!v) return NULL;
    }
    v[0] = cf_node(s, c);
    for (i = 0; i < n; i++) v[i + 1] = fac_node(s, &f[i]);
    r = sd_expr_mul_n(s->ctx, n + 1, v);
    if (v != buf) sd_ctx_dealloc(s->ctx, v, (n + 1) * sizeof(*v));
    return r;
}

static sd_expr *poly_node(st *s, const poly *p)
{
    sd_expr **v, *r;
    size_t i;
    if (!p) return NULL;
    if (p->nt == 0) return s->ctx->zero;
    if (p->nt == 1) return mono_node(s, p->t[0].c, p->f + p->t[0].off, p->t[0].len);
    v = sd_ctx_alloc(s->ctx, p->nt * sizeof(*v));
    if (!v) return NULL;
    for (i = 0; i < p->nt; i++) v[i] = mono_node(s, p->t[i].c, p->f + p->t[i].off, p->t[i].len);
    r = sd_expr_add_n(s->ctx, p->nt, v);
    sd_ctx_dealloc(s->ctx, v, p->nt * sizeof(*v));
    return r;
}

/* ------------------------------------------------------------------------ */
/* Node -> poly                                                              */

static poly *to_poly(st *s, sd_expr *e);

static poly *poly_atom1(st *s, sd_expr *node, int kind)
{
    long a = atom_get(s, node, kind);
    if (a < 0) return NULL;
    return poly_mono(s, cf_int(1), (uint32_t)a, 1, 1);
}

/* A builder result r that stands for an opaque f(..): an atom if it is
 * still that kind of node, else (folded) its own normal form. */
static poly *opaque_or_poly(st *s, sd_expr *r, int kind_ok)
{
    if (!r) {
        s->failed = 1;
        return NULL;
    }
    if (kind_ok) return poly_atom1(s, r, A_PLAIN);
    return to_poly(s, r);
}

/* cos(m A), sin(m A) for integer m != 0 via Chebyshev T and U. */
static int trig_multiple(st *s, uint32_t is, int64_t m, poly **pc, poly **ps)
{
    int64_t k = m < 0 ? -m : m, T[SIMP_MAX_MULT + 2][SIMP_MAX_MULT + 2], U[SIMP_MAX_MULT + 2][SIMP_MAX_MULT + 2];
    int64_t i, j;
    uint32_t ic = s->atoms[is].partner;
    poly *c, *sp;
    memset(T, 0, sizeof(T));
    memset(U, 0, sizeof(U));
    T[0][0] = 1;
    T[1][1] = 1;
    U[0][0] = 1;
    U[1][1] = 2;
    for (i = 2; i <= k; i++) {
        for (j = 0; j <= i; j++) {
            T[i][j] = (j ? 2 * T[i - 1][j - 1] : 0) - T[i - 2][j];
            U[i][j] = (j ? 2 * U[i - 1][j - 1] : 0) - U[i - 2][j];
        }
    }
    c = poly_new(s);
    sp = poly_new(s);
    if (!c || !sp) return 0;
    for (j = 0; j <= k; j++) {
        fac f[2];
        size_t n = 0;
        if (T[k][j]) {
            if (j) {
                f[0].atom = ic;
                f[0].en = (int32_t)j;
                f[0].ed = 1;
                n = 1;
            }
            if (!add_term(s, c, cf_int(T[k][j]), f, n)) return 0;
        }
        if (U[k - 1][j]) {
            fac g[2];
            fac a, b;
            a.atom = is;
            a.en = 1;
            a.ed = 1;
            b.atom = ic;
            b.en = (int32_t)j;
            b.ed = 1;
            n = 0;
            if (j == 0) {
                g[n++] = a;
            } else if (is < ic) {
                g[n++] = a;
                g[n++] = b;
            } else {
                g[n++] = b;
                g[n++] = a;
            }
            if (!add_term(s, sp, cf_int(m < 0 ? -U[k - 1][j] : U[k - 1][j]), g, n)) return 0;
        }
    }
    poly_finish(s, c);
    poly_finish(s, sp);
    *pc = c;
    *ps = sp;
    return 1;
}

/* Exact cos/sin of (j/6)*pi, j in 0..11, as polys (3^(1/2) is a number atom). */
static int pi_sixths(st *s, int64_t j, poly **pc, poly **ps)
{
    /* value codes: 0, 1, -1, 1/2, -1/2, r = 3^(1/2)/2, -r */
    static const signed char cosv[12] = {1, 5, 3, 0, 4, 6, 2, 6, 4, 0, 3, 5};
    static const signed char sinv[12] = {0, 3, 5, 1, 5, 3, 0, 4, 6, 2, 6, 4};
    int w;
    for (w = 0; w < 2; w++) {
        int code = (w == 0 ? cosv : sinv)[j];
        poly *p;
        if (code <= 4) {
            static const int64_t nn[5] = {0, 1, -1, 1, -1}, dd[5] = {1, 1, 1, 2, 2};
            p = poly_const(s, cf_make(nn[code], dd[code]));
        } else {
            sd_expr *three = sd_expr_int(s->ctx, 3);
            long a;
            if (!three) {
                s->failed = 1;
                return 0;
            }
            a = atom_get(s, three, A_NUM);
            if (a < 0) return 0;
            p = poly_mono(s, cf_make(code == 5 ? 1 : -1, 2), (uint32_t)a, 1, 2);
        }
        if (!p) return 0;
        if (w == 0) *pc = p;
        else *ps = p;
    }
    return 1;
}

/* sin / cos / tan of a normalised argument. */
static poly *trig_poly(st *s, sd_expr *e)
{
    sd_fn fn = (sd_fn)e->fn;
    poly *arg = to_poly(s, e->u.v.a[0]), *C, *S;
    double roff = 0.0;
    int has_real = 0;
    cf kpi = cf_int(0);
    size_t i;
    if (!arg) return NULL;
    /* the constant offset first */
    for (i = 0; i < arg->nt; i++) {
        const term *t = &arg->t[i];
        const fac *f = arg->f + t->off;
        if (t->len == 1 && s->pi_atom >= 0 && f[0].atom == (uint32_t)s->pi_atom && f[0].en == 1 &&
            f[0].ed == 1) {
            if (t->c.real) {
                roff += t->c.r * 3.14159265358979323846;
                has_real = 1;
            } else {
                kpi = cf_add(kpi, t->c);
            }
        } else if (t->len == 0 && t->c.real) {
            roff += t->c.r;
            has_real = 1;
        }
    }
    if (has_real) {
        double v = roff + cf_dbl(kpi) * 3.14159265358979323846;
        C = poly_const(s, cf_realv(cos(v)));
        S = poly_const(s, cf_realv(sin(v)));
    } else if (kpi.real) {
        C = poly_const(s, cf_realv(cos(kpi.r * 3.14159265358979323846)));
        S = poly_const(s, cf_realv(sin(kpi.r * 3.14159265358979323846)));
    } else {
        /* k*pi, k = n/d: reduce mod 2 */
        int64_t n = kpi.n, d = kpi.d, r;
        int64_t twod;
        if (sd__mul_ovf(d, 2, &twod)) twod = 0;
        r = twod ? n % twod : 0;
        if (r < 0) r += twod;
        if (twod && 6 % d == 0) {
            if (!pi_sixths(s, r * (6 / d), &C, &S)) return NULL;
        } else {
            sd_expr *ang = sd_expr_mul(s->ctx, sd_expr_rational(s->ctx, twod ? r : n, d), s->ctx->pi);
            long is;
            if (!ang) {
                s->failed = 1;
                return NULL;
            }
            is = trig_pair(s, ang);
            if (is == -2) return NULL;
            if (is >= 0) {
                C = poly_atom1(s, s->atoms[s->atoms[is].partner].node, A_COS);
                S = poly_atom1(s, s->atoms[is].node, A_SIN);
            } else {
                C = to_poly(s, sd_expr_cos(s->ctx, ang));
                S = to_poly(s, sd_expr_sin(s->ctx, ang));
            }
        }
    }
    if (!C || !S) return NULL;
    /* then every non-offset term as (angle atom, integer multiple) */
    for (i = 0; i < arg->nt && st_ok(s); i++) {
        const term *t = &arg->t[i];
        const fac *f = arg->f + t->off;
        sd_expr *ang;
        int64_t mult = 1;
        long is;
        poly *Cm, *Sm, *C2, *S2;
        if (t->len == 1 && s->pi_atom >= 0 && f[0].atom == (uint32_t)s->pi_atom && f[0].en == 1 &&
            f[0].ed == 1)
            continue;
        if (t->len == 0 && t->c.real) continue;
        if (t->c.real) {
            ang = mono_node(s, t->c, f, t->len);
        } else {
            int64_t p = t->c.n;
            if (p > SIMP_MAX_MULT || p < -SIMP_MAX_MULT) {
                mult = p < 0 ? -1 : 1;
                ang = mono_node(s, cf_make(p < 0 ? -p : p, t->c.d), f, t->len);
            } else {
                mult = p;
                ang = mono_node(s, cf_make(1, t->c.d), f, t->len);
            }
        }
        if (!ang) {
            s->failed = 1;
            return NULL;
        }
        is = trig_pair(s, ang);
        if (is == -2) return NULL;
        if (is < 0) {
            /* sin/cos of this angle fold to something else: use those values */
            poly *c1 = to_poly(s, sd_expr_cos(s->ctx, sd_expr_scale(s->ctx, sd_expr_int(s->ctx, mult), ang)));
            poly *s1 = to_poly(s, sd_expr_sin(s->ctx, sd_expr_scale(s->ctx, sd_expr_int(s->ctx, mult), ang)));
            Cm = c1;
            Sm = s1;
            if (!Cm || !Sm) return NULL;
        } else if (!trig_multiple(s, (uint32_t)is, mult, &Cm, &Sm)) {
            return NULL;
        }
        C2 = poly_mul2(s, C, Cm, cf_int(-1), S, Sm);
        S2 = poly_mul2(s, S, Cm, cf_int(1), C, Sm);
        if (!C2 || !S2) return NULL;
        C = C2;
        S = S2;
    }
    if (!st_ok(s)) return NULL;
    if (fn == SD_FN_SIN) return S;
    if (fn == SD_FN_COS) return C;
    /* tan = sin * cos^-1 */
    if (C->nt == 0) {
        s->failed = 1;
        sd__fail(s->ctx, SD_EDOMAIN, "tan: cos of the argument is zero");
        return NULL;
    }
    if (C->nt == 1) {
        const term *t = &C->t[0];
        poly *inv = poly_new(s);
        size_t j;
        if (!inv) return NULL;
        GROWN(s, s->tmp1, s->ctmp1, t->len + 1);
        for (j = 0; j < t->len; j++) {
            s->tmp1[j] = C->f[t->off + j];
            s->tmp1[j].en = -s->tmp1[j].en;
        }
        if (!add_term(s, inv, cf_inv(t->c), s->tmp1, t->len)) return NULL;
        poly_finish(s, inv);
        return poly_mul(s, S, inv);
    }
    {
        sd_expr *cn = poly_node(s, C);
        long a;
        if (!cn) {
            s->failed = 1;
            return NULL;
        }
        a = atom_get(s, cn, A_PLAIN);
        if (a < 0) return NULL;
        return poly_mul(s, S, poly_mono(s, cf_int(1), (uint32_t)a, -1, 1));
    }
}

/* base ^ (n/d) for a non-positive-integer exponent */
static poly *pow_poly(st *s, sd_expr *base, int64_t n, int64_t d)
{
    poly *b = to_poly(s, base);
    if (!b) return NULL;
    if (n > INT32_MAX || n < -INT32_MAX || d > INT32_MAX) {
        return opaque_or_poly(s, sd_expr_pow(s->ctx, poly_node(s, b), sd_expr_rational(s->ctx, n, d)), 1);
    }
    if (b->nt == 0) {
        s->failed = 1;
        sd__fail(s->ctx, SD_EDOMAIN, "normal form: 0 to a negative power");
        return NULL;
    }
    if (b->nt == 1 && b->t[0].len == 0) {
        /* a numeric base */
        cf c = b->t[0].c;
        if (d == 1) return poly_const(s, cf_powi(c, n));
        if (c.real) {
            if (c.r > 0) return poly_const(s, cf_realv(pow(c.r, (double)n / (double)d)));
        } else if (c.n > 0 && c.d == 1) {
            long a = atom_get(s, sd_expr_int(s->ctx, c.n), A_NUM);
            if (a < 0) return NULL;
            return poly_mono(s, cf_int(1), (uint32_t)a, (int32_t)n, (int32_t)d);
        }
    } else if (b->nt == 1 && (d == 1 || (cf_is_one(b->t[0].c) && b->t[0].len == 1 &&
                                         b->f[b->t[0].off].en == 1 && b->f[b->t[0].off].ed == 1))) {
        /* a monomial to an integer power, or an atom to any power */
        const term *t = &b->t[0];
        poly *p = poly_new(s);
        size_t j;
        if (!p) return NULL;
        GROWN(s, s->tmp1, s->ctmp1, t->len + 1);
        for (j = 0; j < t->len; j++) {
            int64_t en = (int64_t)b->f[t->off + j].en * n, ed = (int64_t)b->f[t->off + j].ed * d,
                    g = sd__gcd64(en, ed);
            en /= g;
            ed /= g;
            if (en > INT32_MAX || en < -INT32_MAX || ed > INT32_MAX) {
                sd__fail(s->ctx, SD_EOVERFLOW, "normal form: exponent overflow");
                s->failed = 1;
                return NULL;
            }
            s->tmp1[j].atom = b->f[t->off + j].atom;
            s->tmp1[j].en = (int32_t)en;
            s->tmp1[j].ed = (int32_t)ed;
        }
        if (!add_term(s, p, d == 1 ? cf_powi(t->c, n) : cf_int(1), s->tmp1, t->len)) return NULL;
        poly_finish(s, p);
        return p;
    }
    {
        /* opaque: the normalised base as an atom, the exponent kept */
        sd_expr *bn = poly_node(s, b);
        long a;
        if (!bn) {
            s->failed = 1;
            return NULL;
        }
        a = atom_get(s, bn, A_PLAIN);
        if (a < 0) return NULL;
        return poly_mono(s, cf_int(1), (uint32_t)a, (int32_t)n, (int32_t)d);
    }
}

/* Expanding (a sum of nt terms)^k: the result can have C(k + nt - 1, nt - 1)
 * terms (all monomials of degree k in nt unknowns), and the time grows with
 * their square.  A fuzzed model file had (0.003 + ...)^5000050: five million
 * multiplications (28 s), m*(q + 1)^20000 took minutes, and (a + b)^2805
 * 1.8 s by squaring (its last products have 10^6 term pairs).  Squares are
 * always expanded (|v|^2 of the kinetic energy, whose sums are big on a
 * 7-joint arm); higher powers only while the bound stays below
 * POW_EXPAND_MAX_TERMS (and max_terms of a bounded normal form), else the
 * sum stays an atom to the power k: still a canonical form, only less
 * expanded. */
#define POW_EXPAND_MAX_TERMS 1000.0
/* up to this exponent, multiply k times (the order of the roundings of real
 * coefficients stays what it always was); beyond, square and multiply */
#define POW_SEQUENTIAL_MAX 64

static int expansion_fits(const st *s, size_t nt, int64_t k)
{
    double limit = s->max_terms && (double)s->max_terms < POW_EXPAND_MAX_TERMS
                       ? (double)s->max_terms
                       : POW_EXPAND_MAX_TERMS,
           terms = 1.0;
    size_t i;
    if (k <= 2) return 1;
    for (i = 1; i < nt; i++) {
        terms *= (double)(k + (int64_t)i) / (double)i;
        if (terms > limit) return 0;
    }
    return 1;
}

static poly *poly_powi(st *s, const poly *f, int64_t k)
{
    poly *r = poly_const(s, cf_int(1));
    const poly *sq = f;
    while (k > 0 && r && sq && st_ok(s)) {
        if (k & 1) r = poly_mul(s, r, sq);
        k >>= 1;
        if (k) sq = poly_mul(s, sq, sq);
    }
    return st_ok(s) ? r : NULL;
}

static poly *to_poly_raw(st *s, sd_expr *e)
{
    size_t i;
    switch ((sd_kind)e->kind) {
    case SD_NUM:
        return poly_const(s, cf_make(e->u.q.num, e->u.q.den));
    case SD_REAL:
        return poly_const(s, cf_realv(e->u.r));
    case SD_CONST: {
        poly *p = poly_atom1(s, e, A_PLAIN);
        if (p && e == s->ctx->pi) s->pi_atom = (int)atom_get(s, e, A_PLAIN);
        return p;
    }
    case SD_SYM:
        return poly_atom1(s, e, A_PLAIN);
    case SD_FUNC: {
        sd_fn fn = (sd_fn)e->fn;
        poly *a;
        sd_expr *an, *r;
        if (s->mode == MODE_NORMAL && (fn == SD_FN_SIN || fn == SD_FN_COS || fn == SD_FN_TAN))
            return trig_poly(s, e);
        a = to_poly(s, e->u.v.a[0]);
        an = poly_node(s, a);
        if (!an) {
            s->failed = 1;
            return NULL;
        }
        r = sd_expr_func(s->ctx, fn, an);
        return opaque_or_poly(s, r, r && r->kind == SD_FUNC && r->fn == fn && r->u.v.a[0] == an);
    }
    case SD_POW: {
        poly *b = to_poly(s, e->u.v.a[0]), *x = to_poly(s, e->u.v.a[1]);
        sd_expr *bn = poly_node(s, b), *xn = poly_node(s, x), *r;
        if (!bn || !xn) {
            s->failed = 1;
            return NULL;
        }
        r = sd_expr_pow(s->ctx, bn, xn);
        return opaque_or_poly(s, r, r && r->kind == SD_POW);
    }
    case SD_MUL: {
        poly *p = poly_const(s, e->u.v.coef->kind == SD_REAL
                                    ? cf_realv(e->u.v.coef->u.r)
                                    : cf_make(e->u.v.coef->u.q.num, e->u.v.coef->u.q.den));
        for (i = 0; i < e->n && p; i++) {
            sd_expr *x = e->u.v.c[i], *b = e->u.v.a[i];
            poly *f;
            if (x->kind == SD_NUM && x->u.q.den == 1 && x->u.q.num > 0) {
                int64_t k;
                f = to_poly(s, b);
                if (!f) return NULL;
                if (f->nt == 1 || !expansion_fits(s, f->nt, x->u.q.num)) {
                    /* a monomial's power, or a sum kept as atom^k */
                    f = pow_poly(s, b, x->u.q.num, 1);
                    p = poly_mul(s, p, f);
                } else if (x->u.q.num > POW_SEQUENTIAL_MAX) {
                    p = poly_mul(s, p, poly_powi(s, f, x->u.q.num));
                } else {
                    for (k = 0; k < x->u.q.num && p; k++) p = poly_mul(s, p, f);
                }
                continue;
            }
            if (x->kind == SD_NUM) {
                f = pow_poly(s, b, x->u.q.num, x->u.q.den);
            } else {
                poly *bp = to_poly(s, b);
                sd_expr *bn = poly_node(s, bp), *r;
                if (!bn) {
                    s->failed = 1;
                    return NULL;
                }
                r = sd_expr_pow(s->ctx, bn, x);
                f = opaque_or_poly(s, r, r != NULL);
            }
            p = poly_mul(s, p, f);
        }
        return p;
    }
    case SD_ADD: {
        poly *p = poly_new(s);
        if (!p) return NULL;
        if (!add_term(s, p, e->u.v.coef->kind == SD_REAL ? cf_realv(e->u.v.coef->u.r)
                                                          : cf_make(e->u.v.coef->u.q.num,
                                                                    e->u.v.coef->u.q.den),
                      NULL, 0))
            return NULL;
        for (i = 0; i < e->n; i++) {
            poly *t = to_poly(s, e->u.v.a[i]);
            sd_expr *k = e->u.v.c[i];
            if (!t) return NULL;
            if (!poly_addto(s, p, t, k->kind == SD_REAL ? cf_realv(k->u.r)
                                                          : cf_make(k->u.q.num, k->u.q.den)))
                return NULL;
        }
        poly_finish(s, p);
        return p;
    }
    }
    s->failed = 1;
    sd__fail(s->ctx, SD_EINVAL, "normal form: unknown node kind");
    return NULL;
}

static poly *to_poly(st *s, sd_expr *e)
{
    poly *p;
    sd_expr *pre = e;
    if (!e) {
        s->failed = 1;
        return NULL;
    }
    if (!st_ok(s)) return NULL;
    p = sd__memo_get(&s->pmemo, e, NULL);
    if (p) return p;
    if (s->depth >= SIMP_MAX_DEPTH) {
        s->failed = 1;
        sd__fail(s->ctx, SD_EINVAL, "normal form: expression nested too deeply");
        return NULL;
    }
    s->depth++;
    if (s->mode == MODE_NORMAL && !(e->flags & SD_F_NORMAL)) {
        sd_expr *n = sd__memo_get(&s->ctx->normal_memo, e, NULL);
        if (n && n != e) pre = n;
    }
    p = pre != e ? to_poly(s, pre) : to_poly_raw(s, e);
    s->depth--;
    if (!p) return NULL;
    if (sd__memo_put(s->ctx, &s->pmemo, e, NULL, p) != 0) {
        s->failed = 1;
        return NULL;
    }
    return p;
}

/* ------------------------------------------------------------------------ */
/* State setup and the public entry points                                   */

static void st_init(st *s, sd_ctx *ctx, int mode, size_t max_terms)
{
    memset(s, 0, sizeof(*s));
    s->ctx = ctx;
    s->mode = mode;
    s->max_terms = max_terms;
    s->pi_atom = -1;
    sd__memo_init(&s->atom_memo);
    sd__memo_init(&s->angle_memo);
    sd__memo_init(&s->pmemo);
}

static void st_free(st *s)
{
    size_t i;
    for (i = 0; i < s->nall; i++) poly_free(s, s->all[i]);
    sd_ctx_dealloc(s->ctx, s->all, s->call * sizeof(poly *));
    sd_ctx_dealloc(s->ctx, s->atoms, s->catoms * sizeof(atom));
    sd_ctx_dealloc(s->ctx, s->tmp1, s->ctmp1 * sizeof(fac));
    sd_ctx_dealloc(s->ctx, s->tmp2, s->ctmp2 * sizeof(fac));
    sd_ctx_dealloc(s->ctx, s->tmp3, s->ctmp3 * sizeof(fac));
    sd_ctx_dealloc(s->ctx, s->tmp4, s->ctmp4 * sizeof(fac));
    sd__memo_free(s->ctx, &s->atom_memo);
    sd__memo_free(s->ctx, &s->angle_memo);
    sd__memo_free(s->ctx, &s->pmemo);
}

/* pi must be known as the pi atom before any argument is analysed, since
 * "x + pi" may be met before a bare pi. */
static void st_prime_pi(st *s)
{
    if (s->ctx->pi) {
        long a = atom_get(s, s->ctx->pi, A_PLAIN);
        if (a >= 0) s->pi_atom = (int)a;
    }
}

static sd_expr *normal_impl(sd_ctx *ctx, sd_expr *e, size_t max_terms)
{
    st s;
    poly *p;
    sd_expr *r = NULL, *m;
    if (!e || sd_ctx_status(ctx) != SD_OK) return NULL;
    if (e->flags & SD_F_NORMAL) return e;
    m = sd__memo_get(&ctx->normal_memo, e, NULL);
    if (m) return m;
    st_init(&s, ctx, MODE_NORMAL, max_terms);
    st_prime_pi(&s);
    p = to_poly(&s, e);
    if (p && st_ok(&s)) r = poly_node(&s, p);
    if (s.abandoned && !s.failed && sd_ctx_status(ctx) == SD_OK) {
        st_free(&s);
        return e;
    }
    st_free(&s);
    if (!r || sd_ctx_status(ctx) != SD_OK) {
        if (sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "normal form: out of memory");
        return NULL;
    }
    r->flags |= SD_F_NORMAL;
    if (sd__memo_put(ctx, &ctx->normal_memo, e, NULL, r) != 0) return NULL;
    return r;
}

sd_expr *sd_expr_normal(sd_ctx *ctx, sd_expr *e)
{
    return normal_impl(ctx, e, 0);
}

sd_expr *sd_expr_normal_bounded(sd_ctx *ctx, sd_expr *e, size_t max_terms)
{
    return normal_impl(ctx, e, max_terms);
}

int sd_expr_equal(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *d, *n;
    if (!a || !b || sd_ctx_status(ctx) != SD_OK) return -1;
    if (a == b) return 1;
    d = sd_expr_sub(ctx, a, b);
    n = sd_expr_normal(ctx, d);
    if (!n) return -1;
    return sd_expr_is_zero(n) ? 1 : 0;
}

sd_expr *sd_expr_expand(sd_ctx *ctx, sd_expr *e)
{
    st s;
    poly *p;
    sd_expr *r = NULL;
    if (!e || sd_ctx_status(ctx) != SD_OK) return NULL;
    if (e->flags & SD_F_EXPANDED) return e;
    st_init(&s, ctx, MODE_EXPAND, 0);
    p = to_poly(&s, e);
    if (p && st_ok(&s)) r = poly_node(&s, p);
    st_free(&s);
    if (!r || sd_ctx_status(ctx) != SD_OK) {
        if (sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "expand: out of memory");
        return NULL;
    }
    r->flags |= SD_F_EXPANDED;
    return r;
}

/* ------------------------------------------------------------------------ */
/* Compact form                                                              */

/* A Fourier term coef * cos/sin(sum k[i] * angle_i) over the angles of one
 * group; canonical sign: the first nonzero k is positive. */
typedef struct fterm {
    cf c;
    int issin;
    int32_t *k;
} fterm;

typedef struct fset {
    fterm *t;
    size_t n, cap;
    size_t na; /* angles */
    int32_t *pool;
    size_t npool, cpool;
    size_t *slot;  /* hash index of t: entry i + 1, 0 = empty; nslot a power of 2 */
    size_t nslot;
} fset;

/* Hash of (issin, sign * k): the key of a Fourier term. */
static size_t fkey_hash(int issin, int32_t sign, const int32_t *k, size_t na)
{
    uint64_t h = 1469598103934665603u ^ (uint64_t)issin;
    size_t j;
    for (j = 0; j < na; j++) h = (h ^ (uint32_t)(sign * k[j])) * 1099511628211u;
    return (size_t)(h ^ (h >> 29));
}

/* Rebuilds the hash index for at least `need` terms. */
static int fset_reindex(st *s, fset *fs, size_t need)
{
    size_t ns = 16, i;
    while (ns < 2 * need) ns *= 2;
    if (ns > fs->nslot) {
        size_t *ns_slot = sd_ctx_alloc(s->ctx, ns * sizeof(size_t));
        if (!ns_slot) return 0;
        sd_ctx_dealloc(s->ctx, fs->slot, fs->nslot * sizeof(size_t));
        fs->slot = ns_slot;
        fs->nslot = ns;
    }
    memset(fs->slot, 0, fs->nslot * sizeof(size_t));
    for (i = 0; i < fs->n; i++) {
        size_t h = fkey_hash(fs->t[i].issin, 1, fs->t[i].k, fs->na) & (fs->nslot - 1);
        while (fs->slot[h]) h = (h + 1) & (fs->nslot - 1);
        fs->slot[h] = i + 1;
    }
    return 1;
}

static int fset_add(st *s, fset *fs, cf c, int issin, const int32_t *k)
{
    size_t i, j, h, first = fs->na;
    int32_t sign = 1;
    if (cf_is_zero(c)) return 1;
    for (j = 0; j < fs->na; j++)
        if (k[j]) {
            first = j;
            break;
        }
    if (first == fs->na && issin) return 1; /* sin(0) */
    if (first < fs->na && k[first] < 0) {
        sign = -1;
        if (issin) c = cf_neg(c); /* sin(-u) = -sin(u); cos(-u) = cos(u) */
    }
    /* terms are merged through the hash index: a linear scan made the
     * recombination of a 7-joint arm's entries quadratic */
    if (fs->nslot < 2 * (fs->n + 1) && !fset_reindex(s, fs, fs->n + 1)) return 0;
    h = fkey_hash(issin, sign, k, fs->na) & (fs->nslot - 1);
    while (fs->slot[h]) {
        fterm *t = &fs->t[fs->slot[h] - 1];
        if (t->issin == issin) {
            for (j = 0; j < fs->na; j++)
                if (t->k[j] != sign * k[j]) break;
            if (j == fs->na) {
                t->c = cf_add(t->c, c);
                return 1;
            }
        }
        h = (h + 1) & (fs->nslot - 1);
    }
    GROW(s, fs->t, fs->cap, fs->n + 1);
    if (fs->npool + fs->na + 1 > fs->cpool) {
        int32_t *old = fs->pool;
        GROW(s, fs->pool, fs->cpool, fs->npool + fs->na + 1);
        if (fs->pool != old) {
            /* pool moved: re-point the existing vectors */
            size_t off = 0;
            for (i = 0; i < fs->n; i++) {
                fs->t[i].k = fs->pool + off;
                off += fs->na;
            }
        }
    }
    fs->t[fs->n].c = c;
    fs->t[fs->n].issin = issin;
    fs->t[fs->n].k = fs->pool + fs->npool;
    for (j = 0; j < fs->na; j++) fs->t[fs->n].k[j] = sign * k[j];
    fs->npool += fs->na;
    fs->slot[h] = fs->n + 1;
    fs->n++;
    return 1;
}

/* Empties fs (keeping its memory) for terms over na angles. */
static void fset_reset(fset *fs, size_t na)
{
    fs->n = fs->npool = 0;
    fs->na = na;
    if (fs->nslot) memset(fs->slot, 0, fs->nslot * sizeof(size_t));
}

static void fset_free(st *s, fset *fs)
{
    sd_ctx_dealloc(s->ctx, fs->t, fs->cap * sizeof(fterm));
    sd_ctx_dealloc(s->ctx, fs->pool, fs->cpool * sizeof(int32_t));
    sd_ctx_dealloc(s->ctx, fs->slot, fs->nslot * sizeof(size_t));
    memset(fs, 0, sizeof(*fs));
}

/* out = in * cos/sin(angle j) by product-to-sum */
static int fset_mul_trig(st *s, const fset *in, fset *out, size_t j, int bysin, int32_t *tmpk)
{
    size_t i, a;
    cf half = cf_make(1, 2);
    fset_reset(out, in->na);
    for (i = 0; i < in->n; i++) {
        const fterm *t = &in->t[i];
        int32_t *kp = tmpk, *km = tmpk + in->na;
        cf c = cf_mul(t->c, half);
        for (a = 0; a < in->na; a++) kp[a] = km[a] = t->k[a];
        kp[j] += 1;
        km[j] -= 1;
        if (!bysin) {
            /* cos u cos v = (cos(u+v) + cos(u-v))/2; sin u cos v = (sin(u+v) + sin(u-v))/2 */
            if (!fset_add(s, out, c, t->issin, kp) || !fset_add(s, out, c, t->issin, km)) return 0;
        } else if (t->issin) {
            /* sin u sin v = (cos(u-v) - cos(u+v))/2 */
            if (!fset_add(s, out, c, 0, km) || !fset_add(s, out, cf_neg(c), 0, kp)) return 0;
        } else {
            /* cos u sin v = (sin(u+v) - sin(u-v))/2 */
            if (!fset_add(s, out, c, 1, kp) || !fset_add(s, out, cf_neg(c), 1, km)) return 0;
        }
    }
    return 1;
}

static size_t fset_live(const fset *fs)
{
    size_t i, n = 0;
    for (i = 0; i < fs->n; i++)
        if (!cf_is_zero(fs->t[i].c)) n++;
    return n;
}

static int term_is_trigfac(const st *s, const fac *f)
{
    int k = s->atoms[f->atom].kind;
    return (k == A_SIN || k == A_COS) && f->ed == 1 && f->en > 0;
}

/* A group: terms of P (indices) sharing the same non-trig factors. Returns the
 * node of the group in whichever form has fewer terms. */
static sd_expr *group_node(st *s, const poly *P, const size_t *ix, size_t n)
{
    size_t i, j, na = 0, maxang = 0;
    uint32_t *angs = NULL; /* sin atom of each angle */
    size_t cang = 0;
    fset A, B;
    int32_t *zk = NULL, *tmpk = NULL;
    size_t czk = 0, ctk = 0;
    sd_expr *r = NULL, **terms = NULL;
    size_t cterms = 0, nterms = 0;
    const term *t0 = &P->t[ix[0]];
    int ok = 1;
    memset(&A, 0, sizeof A);
    memset(&B, 0, sizeof B);
    /* collect the angles */
    for (i = 0; i < n && ok; i++) {
        const term *t = &P->t[ix[i]];
        for (j = 0; j < t->len; j++) {
            const fac *f = P->f + t->off + j;
            uint32_t sa;
            size_t a;
            if (!term_is_trigfac(s, f)) continue;
            sa = s->atoms[f->atom].kind == A_SIN ? f->atom : s->atoms[f->atom].partner;
            for (a = 0; a < na; a++)
                if (angs[a] == sa) break;
            if (a == na) {
                void *q = st_grow(s, angs, &cang, na + 1, sizeof(uint32_t));
                if (!q) {
                    ok = 0;
                    break;
                }
                angs = q;
                angs[na++] = sa;
            }
        }
    }
    (void)maxang;
    if (ok && n > 1 && n <= 2000 && na > 0) {
        zk = st_grow(s, NULL, &czk, na + 1, sizeof(int32_t));
        tmpk = st_grow(s, NULL, &ctk, 2 * na + 2, sizeof(int32_t));
        ok = zk && tmpk;
    } else {
        ok = 0;
    }
    if (ok) {
        fset F;
        memset(&F, 0, sizeof F);
        F.na = na;
        memset(zk, 0, (na + 1) * sizeof(int32_t));
        /* Fourier form of the group: sum over terms of coef * prod trig factors */
        for (i = 0; i < n && ok; i++) {
            const term *t = &P->t[ix[i]];
            fset *cur = &A, *oth = &B, *sw;
            fset_reset(&A, na);
            if (!fset_add(s, &A, t->c, 0, zk)) {
                ok = 0;
                break;
            }
            for (j = 0; j < t->len && ok; j++) {
                const fac *f = P->f + t->off + j;
                uint32_t sa;
                size_t a;
                int32_t e;
                if (!term_is_trigfac(s, f)) continue;
                sa = s->atoms[f->atom].kind == A_SIN ? f->atom : s->atoms[f->atom].partner;
                for (a = 0; a < na; a++)
                    if (angs[a] == sa) break;
                for (e = 0; e < f->en && ok; e++) {
                    ok = fset_mul_trig(s, cur, oth, a, s->atoms[f->atom].kind == A_SIN, tmpk);
                    sw = cur;
                    cur = oth;
                    oth = sw;
                }
            }
            for (j = 0; j < cur->n && ok; j++) ok = fset_add(s, &F, cur->t[j].c, cur->t[j].issin, cur->t[j].k);
        }
        if (ok && fset_live(&F) < n) {
            /* the rest monomial: the non-trig factors (same for all terms) */
            sd_expr *restn;
            size_t nr = 0;
            GROWN(s, s->tmp1, s->ctmp1, t0->len + 1);
            for (j = 0; j < t0->len; j++)
                if (!term_is_trigfac(s, P->f + t0->off + j)) s->tmp1[nr++] = P->f[t0->off + j];
            restn = mono_node(s, cf_int(1), s->tmp1, nr);
            terms = st_grow(s, NULL, &cterms, F.n + 1, sizeof(*terms));
            if (!terms || !restn) ok = 0;
            for (i = 0; i < F.n && ok; i++) {
                sd_expr *ang, **v = NULL, *tr;
                size_t cv = 0, a, nv = 0;
                if (cf_is_zero(F.t[i].c)) continue;
                v = st_grow(s, NULL, &cv, na + 1, sizeof(*v));
                if (!v) {
                    ok = 0;
                    break;
                }
                for (a = 0; a < na; a++)
                    if (F.t[i].k[a])
                        v[nv++] = sd_expr_scale(s->ctx, sd_expr_int(s->ctx, F.t[i].k[a]),
                                                s->atoms[angs[a]].node->u.v.a[0]);
                ang = sd_expr_add_n(s->ctx, nv, v);
                sd_ctx_dealloc(s->ctx, v, cv * sizeof(*v));
                tr = F.t[i].issin ? sd_expr_sin(s->ctx, ang) : sd_expr_cos(s->ctx, ang);
                terms[nterms++] = sd_expr_mul(s->ctx, cf_node(s, F.t[i].c), tr);
            }
            if (ok) r = sd_expr_mul(s->ctx, restn, sd_expr_add_n(s->ctx, nterms, terms));
            sd_ctx_dealloc(s->ctx, terms, cterms * sizeof(*terms));
            terms = NULL;
        }
        fset_free(s, &F);
    }
    fset_free(s, &A);
    fset_free(s, &B);
    sd_ctx_dealloc(s->ctx, angs, cang * sizeof(uint32_t));
    sd_ctx_dealloc(s->ctx, zk, czk * sizeof(int32_t));
    sd_ctx_dealloc(s->ctx, tmpk, ctk * sizeof(int32_t));
    if (r || s->failed) return r;
    /* keep the normal form of the group */
    terms = st_grow(s, NULL, &cterms, n + 1, sizeof(*terms));
    if (!terms) return NULL;
    for (i = 0; i < n; i++) {
        const term *t = &P->t[ix[i]];
        terms[i] = mono_node(s, t->c, P->f + t->off, t->len);
    }
    r = sd_expr_add_n(s->ctx, n, terms);
    sd_ctx_dealloc(s->ctx, terms, cterms * sizeof(*terms));
    return r;
}

/* Groups the terms of p by a key monomial (keyf fills the key of term i into
 * s->tmp4 and returns its length).  grp[i] = group of term i; returns the
 * number of groups or -1. */
typedef size_t (*keyfn)(st *s, const poly *p, size_t i, void *ud);

static long group_terms(st *s, const poly *p, keyfn keyf, void *ud, size_t *grp)
{
    poly *keys = poly_new(s);
    size_t i;
    if (!keys) return -1;
    for (i = 0; i < p->nt; i++) {
        size_t len = keyf(s, p, i, ud), before = keys->nt, j;
        uint32_t h = mono_hash(s->tmp4, len);
        /* insert with a coefficient 1; find the index by hash walk */
        if (!poly_insert(s, keys, cf_int(1), s->tmp4, len)) return -1;
        if (keys->nt > before) {
            grp[i] = before;
            continue;
        }
        j = h & (keys->icap - 1);
        while (keys->idx[j]) {
            const term *t = &keys->t[keys->idx[j] - 1];
            if (t->h == h && t->len == len &&
                (len == 0 || memcmp(keys->f + t->off, s->tmp4, len * sizeof(fac)) == 0))
                break;
            j = (j + 1) & (keys->icap - 1);
        }
        grp[i] = keys->idx[j] - 1;
    }
    return (long)keys->nt;
}

static size_t key_nontrig(st *s, const poly *p, size_t i, void *ud)
{
    const term *t = &p->t[i];
    size_t j, n = 0;
    (void)ud;
    if (s->ctmp4 < t->len + 1) {
        void *q = st_grow(s, s->tmp4, &s->ctmp4, t->len + 1, sizeof(fac));
        if (!q) return 0;
        s->tmp4 = q;
    }
    for (j = 0; j < t->len; j++)
        if (!term_is_trigfac(s, p->f + t->off + j)) s->tmp4[n++] = p->f[t->off + j];
    return n;
}

static size_t key_state(st *s, const poly *p, size_t i, void *ud)
{
    const term *t = &p->t[i];
    const unsigned char *isst = ud;
    size_t j, n = 0;
    if (s->ctmp4 < t->len + 1) {
        void *q = st_grow(s, s->tmp4, &s->ctmp4, t->len + 1, sizeof(fac));
        if (!q) return 0;
        s->tmp4 = q;
    }
    for (j = 0; j < t->len; j++)
        if (isst && isst[p->f[t->off + j].atom]) s->tmp4[n++] = p->f[t->off + j];
    return n;
}

/* Step 1: per group of equal non-trig factors, the shorter of the normal and
 * the Fourier form. */
static sd_expr *trig_recombine(st *s, const poly *P)
{
    size_t *grp, *ix, i, g, k;
    long ng;
    sd_expr **parts, *r = NULL;
    if (P->nt == 0) return s->ctx->zero;
    grp = sd_ctx_alloc(s->ctx, P->nt * sizeof(size_t));
    ix = sd_ctx_alloc(s->ctx, P->nt * sizeof(size_t));
    parts = sd_ctx_alloc(s->ctx, P->nt * sizeof(*parts));
    if (!grp || !ix || !parts) {
        s->failed = 1;
        goto done;
    }
    ng = group_terms(s, P, key_nontrig, NULL, grp);
    if (ng < 0) goto done;
    for (g = 0; g < (size_t)ng; g++) {
        k = 0;
        for (i = 0; i < P->nt; i++)
            if (grp[i] == g) ix[k++] = i;
        parts[g] = group_node(s, P, ix, k);
        if (!parts[g]) {
            s->failed = 1;
            goto done;
        }
    }
    r = sd_expr_add_n(s->ctx, (size_t)ng, parts);
done:
    sd_ctx_dealloc(s->ctx, grp, P->nt * sizeof(size_t));
    sd_ctx_dealloc(s->ctx, ix, P->nt * sizeof(size_t));
    sd_ctx_dealloc(s->ctx, parts, P->nt * sizeof(*parts));
    return r;
}

static int exp_lt(int32_t an, int32_t ad, int32_t bn, int32_t bd)
{
    return (int64_t)an * bd < (int64_t)bn * ad;
}

/* Greedy factoring of a sum of terms (a built poly of the expand-mode state). */
static sd_expr *factor_poly(st *s, const poly *Q, int depth)
{
    size_t i, j, ncand = 0;
    cf content = cf_int(1);
    int exact = 1, allneg = 1;
    poly *R;
    sd_expr *gm, *body;
    if (!Q) return NULL;
    if (Q->nt == 0) return s->ctx->zero;
    if (Q->nt == 1 || depth > 200) return poly_node(s, Q);
    /* rational content */
    for (i = 0; i < Q->nt; i++) {
        if (Q->t[i].c.real) exact = 0;
        if (cf_dbl(Q->t[i].c) > 0) allneg = 0;
    }
    if (exact) {
        int64_t g = 0, l = 1;
        for (i = 0; i < Q->nt && exact; i++) {
            int64_t d = Q->t[i].c.d, gg = sd__gcd64(l, d), nl;
            g = sd__gcd64(g, Q->t[i].c.n);
            if (sd__mul_ovf(l / gg, d, &nl)) exact = 0;
            else l = nl;
        }
        if (exact && g > 0) content = cf_make(allneg ? -g : g, l);
    } else if (allneg) {
        content = cf_int(-1);
    }
    /* gcd monomial: atoms in every term, exponents of one sign */
    GROWN(s, s->tmp3, s->ctmp3, Q->t[0].len + 1);
    {
        const term *t0 = &Q->t[0];
        for (j = 0; j < t0->len; j++) {
            fac m = Q->f[t0->off + j];
            int ok = 1;
            for (i = 1; i < Q->nt && ok; i++) {
                const term *t = &Q->t[i];
                size_t a;
                ok = 0;
                for (a = 0; a < t->len; a++) {
                    const fac *f = Q->f + t->off + a;
                    if (f->atom != m.atom) continue;
                    if ((f->en > 0) == (m.en > 0)) {
                        ok = 1;
                        if (m.en > 0 ? exp_lt(f->en, f->ed, m.en, m.ed) : exp_lt(m.en, m.ed, f->en, f->ed)) {
                            m.en = f->en;
                            m.ed = f->ed;
                        }
                    }
                    break;
                }
            }
            if (ok) s->tmp3[ncand++] = m;
        }
    }
    gm = mono_node(s, content, s->tmp3, ncand);
    /* R = Q / (content * gm) */
    R = poly_new(s);
    if (!R || !gm) return NULL;
    {
        fac *inv;
        size_t cinv = 0;
        cf ic = cf_inv(content);
        inv = st_grow(s, NULL, &cinv, ncand + 1, sizeof(fac));
        if (!inv) return NULL;
        for (j = 0; j < ncand; j++) {
            inv[j] = s->tmp3[j];
            inv[j].en = -inv[j].en;
        }
        for (i = 0; i < Q->nt; i++) {
            const term *t = &Q->t[i];
            long len;
            GROWN(s, s->tmp1, s->ctmp1, t->len + ncand + 1);
            len = mono_mul(s, Q->f + t->off, t->len, inv, ncand, s->tmp1);
            if (len < 0 || !poly_insert(s, R, cf_mul(t->c, ic), s->tmp1, (size_t)len)) {
                sd_ctx_dealloc(s->ctx, inv, cinv * sizeof(fac));
                return NULL;
            }
        }
        sd_ctx_dealloc(s->ctx, inv, cinv * sizeof(fac));
        poly_finish(s, R);
    }
    /* the atom (positive exponent) in most terms of R */
    {
        size_t best_cnt = 1, a;
        long best = -1;
        int32_t ben = 0, bed = 1;
        size_t *cnt = sd_ctx_alloc(s->ctx, (s->natoms + 1) * sizeof(size_t));
        fac *mn = sd_ctx_alloc(s->ctx, (s->natoms + 1) * sizeof(fac));
        if (!cnt || !mn) {
            sd_ctx_dealloc(s->ctx, cnt, (s->natoms + 1) * sizeof(size_t));
            sd_ctx_dealloc(s->ctx, mn, (s->natoms + 1) * sizeof(fac));
            s->failed = 1;
            return NULL;
        }
        memset(cnt, 0, (s->natoms + 1) * sizeof(size_t));
        for (i = 0; i < R->nt; i++) {
            const term *t = &R->t[i];
            for (j = 0; j < t->len; j++) {
                const fac *f = R->f + t->off + j;
                if (f->en <= 0) continue;
                if (cnt[f->atom] == 0 || exp_lt(f->en, f->ed, mn[f->atom].en, mn[f->atom].ed)) mn[f->atom] = *f;
                cnt[f->atom]++;
            }
        }
        for (a = 0; a < s->natoms; a++) {
            if (cnt[a] < 2) continue;
            if (best < 0 || cnt[a] > best_cnt ||
                (cnt[a] == best_cnt &&
                 (exp_lt(ben, bed, mn[a].en, mn[a].ed) ||
                  (!exp_lt(mn[a].en, mn[a].ed, ben, bed) &&
                   sd_expr_cmp(s->atoms[a].node, s->atoms[best].node) < 0)))) {
                best = (long)a;
                best_cnt = cnt[a];
                ben = mn[a].en;
                bed = mn[a].ed;
            }
        }
        sd_ctx_dealloc(s->ctx, cnt, (s->natoms + 1) * sizeof(size_t));
        sd_ctx_dealloc(s->ctx, mn, (s->natoms + 1) * sizeof(fac));
        if (best < 0) {
            body = poly_node(s, R);
        } else {
            poly *W = poly_new(s), *Rest = poly_new(s);
            fac d;
            sd_expr *wn, *rn;
            if (!W || !Rest) return NULL;
            d.atom = (uint32_t)best;
            d.en = -ben;
            d.ed = bed;
            for (i = 0; i < R->nt; i++) {
                const term *t = &R->t[i];
                int has = 0;
                for (j = 0; j < t->len; j++)
                    if (R->f[t->off + j].atom == (uint32_t)best && R->f[t->off + j].en > 0) has = 1;
                if (has) {
                    long len;
                    GROWN(s, s->tmp1, s->ctmp1, t->len + 2);
                    len = mono_mul(s, R->f + t->off, t->len, &d, 1, s->tmp1);
                    if (len < 0 || !poly_insert(s, W, t->c, s->tmp1, (size_t)len)) return NULL;
                } else if (!poly_insert(s, Rest, t->c, R->f + t->off, t->len)) {
                    return NULL;
                }
            }
            poly_finish(s, W);
            poly_finish(s, Rest);
            d.en = ben;
            wn = sd_expr_mul(s->ctx, fac_node(s, &d), factor_poly(s, W, depth + 1));
            rn = factor_poly(s, Rest, depth + 1);
            body = sd_expr_add(s->ctx, wn, rn);
        }
    }
    return sd_expr_mul(s->ctx, gm, body);
}

sd_expr *sd_expr_compact(sd_ctx *ctx, sd_expr *e, size_t nstate, sd_expr *const *state)
{
    st s1, s2;
    poly *P, *P2;
    sd_expr *n, *rec = NULL, *r = NULL;
    unsigned char *isst = NULL;
    size_t i, *grp = NULL;
    long ng;
    if (!e || sd_ctx_status(ctx) != SD_OK) return NULL;
    for (i = 0; i < nstate; i++)
        if (!state || !state[i]) return sd__fail(ctx, SD_EINVAL, "sd_expr_compact: NULL state symbol");
    n = sd_expr_normal(ctx, e);
    if (!n) return NULL;
    /* (1) trig recombination on the normal form */
    st_init(&s1, ctx, MODE_NORMAL, 0);
    st_prime_pi(&s1);
    P = to_poly(&s1, n);
    if (P && st_ok(&s1)) rec = trig_recombine(&s1, P);
    st_free(&s1);
    if (!rec) goto fail;
    /* (2) collect by the state-dependent part, (3) factor the coefficients;
     * in expand mode, so that recombined cos(q1 + q2) stays one atom */
    st_init(&s2, ctx, MODE_EXPAND, 0);
    P2 = to_poly(&s2, rec);
    if (!P2 || !st_ok(&s2)) goto fail2;
    if (nstate > 0) {
        isst = sd_ctx_alloc(ctx, s2.natoms + 1);
        if (!isst) goto fail2;
        for (i = 0; i < s2.natoms; i++) {
            size_t j;
            isst[i] = 0;
            for (j = 0; j < nstate; j++)
                if (sd_expr_has(ctx, s2.atoms[i].node, state[j]) == 1) isst[i] = 1;
        }
    }
    grp = sd_ctx_alloc(ctx, (P2->nt + 1) * sizeof(size_t));
    if (!grp) goto fail2;
    ng = group_terms(&s2, P2, key_state, isst, grp);
    if (ng < 0) goto fail2;
    {
        sd_expr **parts = sd_ctx_alloc(ctx, ((size_t)ng + 1) * sizeof(*parts));
        size_t g;
        if (!parts) goto fail2;
        for (g = 0; g < (size_t)ng && st_ok(&s2); g++) {
            poly *Q = poly_new(&s2);
            sd_expr *sn = NULL;
            if (!Q) break;
            for (i = 0; i < P2->nt; i++) {
                const term *t = &P2->t[i];
                size_t j, k = 0;
                if (grp[i] != g) continue;
                GROWN(&s2, s2.tmp1, s2.ctmp1, t->len + 1);
                for (j = 0; j < t->len; j++)
                    if (!isst || !isst[P2->f[t->off + j].atom]) s2.tmp1[k++] = P2->f[t->off + j];
                if (!poly_insert(&s2, Q, t->c, s2.tmp1, k)) break;
                if (!sn) {
                    size_t len = key_state(&s2, P2, i, isst);
                    sn = mono_node(&s2, cf_int(1), s2.tmp4, len);
                }
            }
            poly_finish(&s2, Q);
            parts[g] = sd_expr_mul(ctx, factor_poly(&s2, Q, 0), sn);
            if (!parts[g]) s2.failed = 1;
        }
        if (st_ok(&s2)) r = sd_expr_add_n(ctx, (size_t)ng, parts);
        sd_ctx_dealloc(ctx, parts, ((size_t)ng + 1) * sizeof(*parts));
    }
fail2:
    if (isst) sd_ctx_dealloc(ctx, isst, s2.natoms + 1);
    if (grp) sd_ctx_dealloc(ctx, grp, (P2 ? P2->nt + 1 : 1) * sizeof(size_t));
    st_free(&s2);
fail:
    if (!r && sd_ctx_status(ctx) == SD_OK) sd__fail(ctx, SD_ENOMEM, "sd_expr_compact: out of memory");
    return r;
}
