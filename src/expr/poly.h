/*
 * src/expr/poly.h -- the sparse polynomials behind expansion, the
 * trigonometric normal form, equality (normal.c) and the compact printing
 * form (compact.c); built, multiplied and turned back into nodes in poly.c.
 * Private to src/expr.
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
 */
#ifndef SYMDYN_EXPR_POLY_H
#define SYMDYN_EXPR_POLY_H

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

static inline cf cf_int(int64_t v)
{
    cf c;
    c.n = v;
    c.d = 1;
    c.r = 0.0;
    c.real = 0;
    return c;
}

static inline cf cf_realv(double v)
{
    cf c;
    c.n = 0;
    c.d = 1;
    c.r = (v == 0.0) ? 0.0 : v;
    c.real = 1;
    return c;
}

static inline double cf_dbl(cf a)
{
    return a.real ? a.r : (double)a.n / (double)a.d;
}

static inline int cf_is_zero(cf a)
{
    return a.real ? a.r == 0.0 : a.n == 0;
}

static inline int cf_is_one(cf a)
{
    return !a.real && a.n == 1 && a.d == 1;
}

static inline cf cf_make(int64_t n, int64_t d)
{
    cf c;
    sd__rat64_reduce(&n, &d);
    c = cf_int(n);
    c.d = d;
    return c;
}

/* Integer coefficients (most of them) skip the gcds, which are 1 for them:
 * the results are those of the rational paths. */
static inline cf cf_add(cf a, cf b)
{
    int64_t n, d;
    if (a.real || b.real) return cf_realv(cf_dbl(a) + cf_dbl(b));
    if (a.d == 1 && b.d == 1 && !sd__add_ovf(a.n, b.n, &n)) return cf_int(n);
    if (sd__rat_add(a.n, a.d, b.n, b.d, &n, &d)) return cf_realv(cf_dbl(a) + cf_dbl(b));
    return cf_make(n, d);
}

static inline cf cf_mul(cf a, cf b)
{
    int64_t n, d;
    /* an exact 1 (most scales of a conversion) gives the other as every
     * path below would: coefficients are kept reduced, reals never -0.0 */
    if (cf_is_one(a)) return b;
    if (cf_is_one(b)) return a;
    if (a.real || b.real) return cf_realv(cf_dbl(a) * cf_dbl(b));
    if (a.n == 0 || b.n == 0) return cf_int(0);
    if (a.d == 1 && b.d == 1) {
        if (sd__mul_ovf(a.n, b.n, &n)) return cf_realv(cf_dbl(a) * cf_dbl(b));
        return cf_int(n);
    }
    if (sd__rat_mul(a.n, a.d, b.n, b.d, &n, &d)) return cf_realv(cf_dbl(a) * cf_dbl(b));
    return cf_make(n, d);
}

/* The coefficient of a number node (NUM or REAL: the pairs' numbers and a
 * sum's or product's coefficient). */
static inline cf cf_of_number(const sd_expr *k)
{
    return k->kind == SD_REAL ? cf_realv(k->u.r) : cf_make(k->u.q.num, k->u.q.den);
}

static inline cf cf_neg(cf a)
{
    if (a.real) return cf_realv(-a.r);
    a.n = -a.n;
    return a;
}

/* 1/a; a must be nonzero. */
static inline cf cf_inv(cf a)
{
    if (a.real) return cf_realv(1.0 / a.r);
    return cf_make(a.d, a.n);
}

static inline cf cf_powi(cf a, int64_t k)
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
/* Polynomials, atoms and the state of one call                              */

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
    uint32_t *idx; /* open addressing over term index + 1, while building
                    * a poly of more than a few terms (poly.c, POLY_SCAN_MAX) */
    size_t icap;
    /* some term came in by sd__poly_insert as it was: it may hold sin(A)^2
     * or a whole power of a number, which sd__add_term would have reduced */
    int raw;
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
    size_t max_work;  /* 0: no bound; else the work allowed (sd__normal_work) */
    size_t work;      /* work so far: term insertions and polynomials made */
    int abandoned;    /* bound exceeded: give up quietly */
    int swelled;      /* abandoned because a poly had more than max_terms terms */
    int failed;       /* an error is set in ctx */
    int depth;
    atom *atoms;
    size_t natoms, catoms;
    sd_memo atom_memo;  /* node -> atom index + 1 */
    sd_memo angle_memo; /* angle node -> sin atom index + 1 */
    sd_memo pmemo;      /* node -> poly* */
    /* the polys and their arrays, carved from chunks freed at the end
     * (poly.c, poly_mem): a normal form makes hundreds of small polys, and
     * an allocation and a free of each of their arrays were a tenth of it */
    struct st_chunk *chunks;
    char *mcur, *mend;
    size_t mnext;
    fac *tmp1, *tmp2, *tmp3, *tmp4;
    size_t ctmp1, ctmp2, ctmp3, ctmp4;
    int pi_atom; /* index of pi, -1 until seen */
} st;

/* One unit of work of s (a term insertion or a polynomial made); 0 when
 * its budget is spent, which abandons the call quietly. */
static inline int st_work(st *s)
{
    if (s->max_work && ++s->work > s->max_work) {
        s->abandoned = 1;
        return 0;
    }
    return 1;
}

/* The work of s charged to *work (NULL: unbounded). */
static inline void st_charge(const st *s, size_t *work)
{
    if (work) *work = s->work < *work ? *work - s->work : 0;
}

static inline int st_ok(const st *s)
{
    return !s->failed && !s->abandoned;
}

static inline void *st_grow(st *s, void *p, size_t *cap, size_t need, size_t elem)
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

/* ---- poly.c: building polys, atoms, polys back into nodes ---- */
void sd__poly_mem_free(st *s);
poly *sd__poly_new(st *s);
uint32_t sd__mono_hash(const fac *f, size_t n);
int sd__poly_insert(st *s, poly *p, cf c, const fac *f, size_t n);
/* The index of p's term of monomial f[0..n) (h its mono_hash), or -1; p is
 * being built.  Where p has a hash index, *slot (if not NULL) is then its
 * free slot for that monomial. */
long sd__poly_find(const poly *p, const fac *f, size_t n, uint32_t h, size_t *slot);
long sd__mono_mul(st *s, const fac *a, size_t la, const fac *b, size_t lb, fac *out);
int sd__add_term(st *s, poly *p, cf c, const fac *f, size_t n);
void sd__poly_finish(st *s, poly *p);
poly *sd__poly_const(st *s, cf c);
poly *sd__poly_mono(st *s, cf c, uint32_t a, int32_t en, int32_t ed);
int sd__poly_addto(st *s, poly *dst, const poly *src, cf k);
poly *sd__poly_mul(st *s, const poly *a, const poly *b);
int sd__poly_mul_mono(st *s, poly *p, const poly *f);
poly *sd__poly_mul2(st *s, const poly *a, const poly *b, cf k, const poly *c, const poly *d);
long sd__atom_get(st *s, sd_expr *node, int kind);
long sd__trig_pair(st *s, sd_expr *angle);
sd_expr *sd__cf_node(st *s, cf c);
sd_expr *sd__fac_node(st *s, const fac *f);
sd_expr *sd__mono_node(st *s, cf c, const fac *f, size_t n);
sd_expr *sd__poly_node(st *s, const poly *p);
poly *sd__to_poly(st *s, sd_expr *e);
void sd__st_init(st *s, sd_ctx *ctx, int mode, size_t max_terms);
void sd__st_free(st *s);
void sd__st_prime_pi(st *s);

/* ---- fourier.c: step 1 of the compact form (compact.c) ---- */
/* Groups the terms of p by a key monomial (keyf fills the key of term i into
 * s->tmp4 and returns its length).  grp[i] = group of term i; returns the
 * number of groups or -1. */
typedef size_t (*sd__keyfn)(st *s, const poly *p, size_t i, void *ud);
long sd__group_terms(st *s, const poly *p, sd__keyfn keyf, void *ud, size_t *grp);
/* How a group of terms chooses between its normal form (products of the
 * angles' sines and cosines) and its Fourier form (sums and multiples of
 * the angles): TRIG_SHORTER the form of fewer terms; TRIG_PRODUCTS that
 * too, but never multiples of an angle (cos(2 q2)); TRIG_MULTIPLES the
 * Fourier form also where the normal form has a product of one angle's
 * sine and cosine (cos(q2)^2, sin(q2) cos(q2)), even with more terms. */
enum { TRIG_SHORTER, TRIG_PRODUCTS, TRIG_MULTIPLES };
/* Per group of equal non-trig factors of P, the normal or the Fourier form
 * as `how` chooses, summed.  *mixed (when not NULL) is set where the entry
 * then has both a multiple of an angle and a product of one angle: the
 * mix of cos(2 q2) and sin(q2) cos(q2) that a reader has to convert. */
sd_expr *sd__trig_recombine(st *s, const poly *P, int how, int *mixed);

#endif
