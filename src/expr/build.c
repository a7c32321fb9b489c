/*
 * build.c -- the canonicalising builders.
 *
 * Sums and products are built by collectors: the (coefficient, term) or
 * (exponent, base) pairs of all inputs are gathered into one array (sums and
 * products flattened), sorted by sd_expr_cmp with a stable natural merge sort
 * (the sorted pair lists of existing sums are runs taken as they are, and
 * merged in linear time or less), and like entries are merged by pointer
 * equality (hash-consing makes equal terms the same node).
 *
 * Choices beyond expr_internal.h:
 *  - a number times a single sum distributes: 2*(x + y) = 2*x + 2*y, so that
 *    a MUL never has the form k * (sum)^1;
 *  - a REAL 0.0 coefficient or constant term is dropped like an exact 0;
 *  - a non-integer power of a product, (c * prod f_i^e_i)^k, is distributed
 *    as |c|^k * prod g_i^(e_i*k), with g_i = |f_i| where needed for real
 *    values ((x^2)^(1/2) = |x|, (x*y)^(1/2) = |x|^(1/2)*|y|^(1/2), but
 *    (2*x)^(1/2) = 2^(1/2)*x^(1/2)): exact wherever the power is real;
 *  - rational powers of positive rationals keep exponents in (0, 1) on
 *    integer bases with small-prime perfect powers extracted (8^(1/2) =
 *    2*2^(1/2), (1/2)^(1/2) = (1/2)*2^(1/2)).
 */
#include "expr/expr_internal.h"
#include "expr/numfmt.h"

#include <math.h>
#include <string.h>

sd_expr *sd__mk_seq_strided(sd_ctx *ctx, sd_kind kind, sd_expr *coef, size_t n,
                            sd_expr *const *a, size_t sa, sd_expr *const *c, size_t sc);

typedef struct pair_t {
    sd_expr *c; /* coefficient or exponent (a number) */
    sd_expr *a; /* term or base */
} pair_t;

#define LOCAL_PAIRS 32

/* Blocks of pairs known to be in order (a sum's or product's own pairs,
 * flattened into the collector), so the sort need not compare inside them;
 * more blocks than this are found by comparing, as any other run. */
#define COLL_BLOCKS 16

typedef struct coll_t {
    sd_ctx *ctx;
    pair_t *p;
    size_t n, cap;
    sd_expr *coef;
    size_t nblk;
    size_t blk[COLL_BLOCKS][2]; /* [start, end) */
    pair_t local[LOCAL_PAIRS];
} coll_t;

static int is_num(const sd_expr *e)
{
    return e->kind == SD_NUM || e->kind == SD_REAL;
}

static int is_exact(const sd_expr *e, int64_t v)
{
    return e->kind == SD_NUM && e->u.q.num == v && e->u.q.den == 1;
}

/* sd_expr_cmp's sign, without its call where the kinds decide (as they do
 * for most of the pairs a sort compares) */
static inline int term_cmp(const sd_expr *a, const sd_expr *b)
{
    if (a == b) return 0;
    if (a->kind != b->kind) return (int)a->kind - (int)b->kind;
    return sd_expr_cmp(a, b);
}

static void coll_init(coll_t *s, sd_ctx *ctx, sd_expr *coef)
{
    s->ctx = ctx;
    s->p = s->local;
    s->n = 0;
    s->cap = LOCAL_PAIRS;
    s->coef = coef;
    s->nblk = 0;
}

/* The pairs pushed since start are in strictly increasing order. */
static void coll_block(coll_t *s, size_t start)
{
    if (s->n - start < 2 || s->nblk == COLL_BLOCKS) return;
    s->blk[s->nblk][0] = start;
    s->blk[s->nblk][1] = s->n;
    s->nblk++;
}

static void coll_free(coll_t *s)
{
    if (s->p != s->local) s->ctx->alloc(s->ctx->ud, s->p, s->cap * sizeof(pair_t), 0);
    s->p = s->local;
    s->cap = LOCAL_PAIRS;
}

static int coll_reserve(coll_t *s, size_t extra)
{
    size_t need = s->n + extra, ncap;
    pair_t *np;
    if (need <= s->cap) return 0;
    ncap = s->cap * 2;
    while (ncap < need) ncap *= 2;
    if (ncap > (size_t)-1 / (2 * sizeof(pair_t))) {
        sd__fail(s->ctx, SD_ENOMEM, NULL);
        return -1;
    }
    np = (pair_t *)s->ctx->alloc(s->ctx->ud, NULL, 0, ncap * sizeof(pair_t));
    if (!np) {
        sd__fail(s->ctx, SD_ENOMEM, NULL);
        return -1;
    }
    memcpy(np, s->p, s->n * sizeof(pair_t));
    coll_free(s);
    s->p = np;
    s->cap = ncap;
    return 0;
}

static int coll_push(coll_t *s, sd_expr *c, sd_expr *a)
{
    if (!c || !a) return -1;
    if (s->n == s->cap && coll_reserve(s, 1) != 0) return -1;
    s->p[s->n].c = c;
    s->p[s->n].a = a;
    s->n++;
    return 0;
}

/* The first index in p[lo, hi) whose term compares above x (upper: x's
 * equals stay before it) or at least x (!upper); p[lo, hi) is in order. */
static size_t coll_bound(const pair_t *p, size_t lo, size_t hi, const sd_expr *x, int upper)
{
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        int c = term_cmp(p[mid].a, x);
        if (upper ? c <= 0 : c < 0) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* Merges the ordered runs p[lo, mid) and p[mid, hi), stably (equal terms
 * keep their order: the coefficients of equal terms are summed in it, and
 * reals round by order).  The heads of the left run that precede the right
 * one and the tails of the right run that follow the left one stay where
 * they are, so sums that barely interleave (a - b of two sorted sums)
 * cost a few comparisons beyond the pairs that do. */
static void coll_merge_runs(pair_t *p, pair_t *tmp, size_t lo, size_t mid, size_t hi)
{
    size_t i, j, k, a, b;
    if (term_cmp(p[mid - 1].a, p[mid].a) <= 0) return;
    a = coll_bound(p, lo, mid, p[mid].a, 1);
    b = coll_bound(p, mid, hi, p[mid - 1].a, 0);
    memcpy(tmp, p + a, (mid - a) * sizeof *p);
    i = 0;
    j = mid;
    k = a;
    while (i < mid - a && j < b) {
        if (term_cmp(p[j].a, tmp[i].a) < 0) p[k++] = p[j++];
        else p[k++] = tmp[i++];
    }
    while (i < mid - a) p[k++] = tmp[i++];
}

/* A stable natural merge sort by a: the collector's pairs are mostly a few
 * ordered runs (the pairs of existing sums, products of one factor each in
 * order), found without comparing inside the recorded blocks, then merged
 * pairwise.  Equal terms keep their order, as in any stable sort, so the
 * result is that of every stable sort by sd_expr_cmp. */
static int coll_sort(coll_t *s)
{
    pair_t local[LOCAL_PAIRS], *tmp = local;
    size_t runs_local[LOCAL_PAIRS + 1], *runs = runs_local;
    size_t n = s->n, nruns = 0, i, b = 0, w;
    void *mem = NULL;
    size_t memsz = 0;
    if (n < 2) return 0;
    if (n <= 8) {
        /* few pairs (most products): insertion beats finding runs */
        for (i = 1; i < n; i++) {
            pair_t x = s->p[i];
            for (w = i; w > 0 && term_cmp(s->p[w - 1].a, x.a) > 0; w--) s->p[w] = s->p[w - 1];
            s->p[w] = x;
        }
        s->nblk = 0;
        return 0;
    }
    if (n > LOCAL_PAIRS) {
        memsz = n * sizeof(pair_t) + (n + 1) * sizeof(size_t);
        mem = s->ctx->alloc(s->ctx->ud, NULL, 0, memsz);
        if (!mem) {
            sd__fail(s->ctx, SD_ENOMEM, NULL);
            return -1;
        }
        tmp = mem;
        runs = (size_t *)(tmp + n);
    }
    runs[nruns++] = 0;
    for (i = 1; i < n; i++) {
        while (b < s->nblk && s->blk[b][1] <= i) b++;
        if (b < s->nblk && s->blk[b][0] < i) {
            i = s->blk[b][1] - 1; /* inside the block: in order */
            continue;
        }
        if (term_cmp(s->p[i - 1].a, s->p[i].a) > 0) runs[nruns++] = i;
    }
    runs[nruns] = n;
    while (nruns > 1) {
        for (i = 0, w = 0; i < nruns; i += 2, w++) {
            if (i + 1 < nruns) coll_merge_runs(s->p, tmp, runs[i], runs[i + 1], runs[i + 2]);
            runs[w] = runs[i];
        }
        runs[w] = n;
        nruns = w;
    }
    if (mem) s->ctx->alloc(s->ctx->ud, mem, memsz, 0);
    s->nblk = 0; /* the blocks are merged into the order now */
    return 0;
}

/* Merges runs of equal a by adding their c; drops zero sums. */
static int coll_merge(coll_t *s)
{
    size_t i, j, m = 0;
    for (i = 0; i < s->n; i = j) {
        sd_expr *c = s->p[i].c;
        for (j = i + 1; j < s->n && s->p[j].a == s->p[i].a; j++) {
            c = sd__num_add(s->ctx, c, s->p[j].c);
            if (!c) return -1;
        }
        if (sd__num_is_zero(c)) continue;
        s->p[m].c = c;
        s->p[m].a = s->p[i].a;
        m++;
    }
    s->n = m;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Sums                                                                      */

/* The MUL t without its coefficient (t->coef != 1). */
static sd_expr *strip_coef(sd_ctx *ctx, sd_expr *t)
{
    if (t->n == 1 && is_exact(t->u.v.c[0], 1)) return t->u.v.a[0];
    return sd__mk_seq(ctx, SD_MUL, ctx->one, t->n, t->u.v.a, t->u.v.c);
}

static int sum_add(coll_t *s, sd_expr *c, sd_expr *t)
{
    sd_ctx *ctx = s->ctx;
    size_t i, start;
    if (!c || !t) return -1;
    if (sd__num_is_zero(c)) return 0;
    switch ((sd_kind)t->kind) {
    case SD_NUM:
    case SD_REAL:
        s->coef = sd__num_add(ctx, s->coef, sd__num_mul(ctx, c, t));
        return s->coef ? 0 : -1;
    case SD_ADD:
        s->coef = sd__num_add(ctx, s->coef, sd__num_mul(ctx, c, t->u.v.coef));
        if (!s->coef || coll_reserve(s, t->n) != 0) return -1;
        start = s->n;
        if (is_exact(c, 1)) {
            for (i = 0; i < t->n; i++) {
                s->p[s->n].c = t->u.v.c[i];
                s->p[s->n].a = t->u.v.a[i];
                s->n++;
            }
        } else {
            for (i = 0; i < t->n; i++)
                if (coll_push(s, sd__num_mul(ctx, c, t->u.v.c[i]), t->u.v.a[i]) != 0) return -1;
        }
        coll_block(s, start);
        return 0;
    case SD_MUL:
        if (!is_exact(t->u.v.coef, 1)) {
            sd_expr *k = sd__num_mul(ctx, c, t->u.v.coef);
            sd_expr *bare = strip_coef(ctx, t);
            if (!k || !bare) return -1;
            if (bare->kind == SD_ADD || is_num(bare)) return sum_add(s, k, bare);
            return coll_push(s, k, bare);
        }
        return coll_push(s, c, t);
    default:
        return coll_push(s, c, t);
    }
}

static sd_expr *sum_finish(coll_t *s)
{
    sd_ctx *ctx = s->ctx;
    sd_expr *r = NULL, *coef;
    if (ctx->status != SD_OK) goto done;
    if (coll_sort(s) != 0 || coll_merge(s) != 0) goto done;
    coef = s->coef;
    if (sd__num_is_zero(coef)) coef = ctx->zero;
    if (s->n == 0) {
        r = coef;
    } else if (s->n == 1 && coef == ctx->zero) {
        sd_expr *c = s->p[0].c, *a = s->p[0].a;
        if (is_exact(c, 1)) r = a;
        else if (a->kind == SD_MUL) r = sd__mk_seq(ctx, SD_MUL, c, a->n, a->u.v.a, a->u.v.c);
        else r = sd__mk_seq(ctx, SD_MUL, c, 1, &a, &ctx->one);
    } else {
        r = sd__mk_seq_strided(ctx, SD_ADD, coef, s->n, &s->p[0].a, 2, &s->p[0].c, 2);
    }
done:
    coll_free(s);
    return r;
}

sd_expr *sd__add_pairs(sd_ctx *ctx, sd_expr *coef, size_t n, sd_expr *const *c,
                       sd_expr *const *a)
{
    coll_t s;
    size_t i, need = 0, nums = 0;
    if (!ctx || ctx->status != SD_OK || !coef) return NULL;
    for (i = 0; i < n; i++) {
        if (!a[i] || (c && !c[i])) return NULL;
        need += a[i]->kind == SD_ADD ? a[i]->n : 1;
        nums += is_num(a[i]);
    }
    if (nums == n) {
        /* numbers only (a third of the sums a derivation makes: dot
         * products of numeric vectors): sum_add's folds, in its order,
         * without the collector */
        for (i = 0; i < n && coef; i++) {
            sd_expr *k = c ? c[i] : ctx->one;
            if (!sd__num_is_zero(k)) coef = sd__num_add(ctx, coef, sd__num_mul(ctx, k, a[i]));
        }
        if (!coef || ctx->status != SD_OK) return NULL;
        return sd__num_is_zero(coef) ? ctx->zero : coef;
    }
    coll_init(&s, ctx, coef);
    if (coll_reserve(&s, need) != 0) goto fail;
    for (i = 0; i < n; i++)
        if (sum_add(&s, c ? c[i] : ctx->one, a[i]) != 0) goto fail;
    return sum_finish(&s);
fail:
    coll_free(&s);
    return NULL;
}

/* k * e for a number k, without the general collector where possible. */
static sd_expr *scale_num(sd_ctx *ctx, sd_expr *k, sd_expr *e)
{
    if (!k || !e) return NULL;
    if (is_num(e)) return sd__num_mul(ctx, k, e);
    if (is_exact(k, 1)) return e;
    if (sd__num_is_zero(k)) return k->kind == SD_REAL ? k : ctx->zero;
    if (e->kind == SD_MUL) {
        sd_expr *c = sd__num_mul(ctx, k, e->u.v.coef);
        if (!c) return NULL;
        if (sd__num_is_zero(c)) return c->kind == SD_REAL ? c : ctx->zero;
        if (is_exact(c, 1) && e->n == 1 && is_exact(e->u.v.c[0], 1)) return e->u.v.a[0];
        if (e->n == 1 && is_exact(e->u.v.c[0], 1) && e->u.v.a[0]->kind == SD_ADD)
            return sd__add_pairs(ctx, ctx->zero, 1, &c, &e->u.v.a[0]);
        return sd__mk_seq(ctx, SD_MUL, c, e->n, e->u.v.a, e->u.v.c);
    }
    if (e->kind == SD_ADD) return sd__add_pairs(ctx, ctx->zero, 1, &k, &e);
    return sd__mk_seq(ctx, SD_MUL, k, 1, &e, &ctx->one);
}

/* ------------------------------------------------------------------------ */
/* Products                                                                  */

/* A loop along POW bases, not recursion: towers built through the API can
 * be nested arbitrarily deep. */
static int nonneg_known(const sd_expr *e)
{
    while (e->kind == SD_POW) e = e->u.v.a[0];
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL:
        return sd__num_sign(e) >= 0;
    case SD_CONST:
        return 1;
    case SD_FUNC:
        return e->fn == SD_FN_EXP || e->fn == SD_FN_ABS;
    default:
        return 0;
    }
}

static int even_numerator(const sd_expr *x)
{
    if (x->kind == SD_NUM) return (x->u.q.num & 1) == 0;
    return x->u.r == floor(x->u.r) && fmod(x->u.r, 2.0) == 0.0;
}

static sd_expr *mul_frac_power(sd_ctx *ctx, sd_expr *f, sd_expr *k);

static int prod_add(coll_t *s, sd_expr *e, sd_expr *f)
{
    sd_ctx *ctx = s->ctx;
    size_t i, start;
    if (!e || !f) return -1;
    if (is_exact(e, 0)) return 0;
    if (sd__num_is_zero(e)) { /* x^0.0 = 1.0 */
        s->coef = sd__num_mul(ctx, s->coef, sd__mk_real(ctx, 1.0));
        return s->coef ? 0 : -1;
    }
    switch ((sd_kind)f->kind) {
    case SD_NUM:
    case SD_REAL: {
        sd_expr *r = sd__num_pow(ctx, f, e);
        if (!r) return -1;
        if (is_num(r)) {
            s->coef = sd__num_mul(ctx, s->coef, r);
            return s->coef ? 0 : -1;
        }
        s->coef = sd__num_mul(ctx, s->coef, r->u.v.coef);
        if (!s->coef) return -1;
        for (i = 0; i < r->n; i++)
            if (coll_push(s, r->u.v.c[i], r->u.v.a[i]) != 0) return -1;
        return 0;
    }
    case SD_MUL:
        if (e->kind == SD_NUM && e->u.q.den == 1) {
            sd_expr *fc = is_exact(e, 1) ? f->u.v.coef : sd__num_pow(ctx, f->u.v.coef, e);
            s->coef = sd__num_mul(ctx, s->coef, fc);
            if (!s->coef || coll_reserve(s, f->n) != 0) return -1;
            start = s->n;
            for (i = 0; i < f->n; i++) {
                sd_expr *x = is_exact(e, 1) ? f->u.v.c[i] : sd__num_mul(ctx, f->u.v.c[i], e);
                if (coll_push(s, x, f->u.v.a[i]) != 0) return -1;
            }
            coll_block(s, start);
            return 0;
        }
        return prod_add(s, ctx->one, mul_frac_power(ctx, f, e));
    default:
        return coll_push(s, e, f);
    }
}

static sd_expr *prod_node(coll_t *s);

static sd_expr *prod_finish(coll_t *s)
{
    sd_ctx *ctx = s->ctx;
    sd_expr *r = NULL;
    int again = 1;
    size_t i, m;
    while (again) {
        again = 0;
        if (ctx->status != SD_OK) goto done;
        if (coll_sort(s) != 0 || coll_merge(s) != 0) goto done;
        /* a merged exponent of a numeric base may be exact again (2^(1/2)^2
         * = 2) or allow extraction under another base (4^(1/2) = 2) */
        for (i = 0, m = 0; i < s->n; i++) {
            pair_t p = s->p[i];
            if (p.a->kind == SD_NUM) {
                sd_expr *v = sd__num_pow(ctx, p.a, p.c);
                size_t j;
                if (!v) goto done;
                if (is_num(v)) {
                    s->coef = sd__num_mul(ctx, s->coef, v);
                    if (!s->coef) goto done;
                    continue;
                }
                if (v->n == 1 && v->u.v.a[0] == p.a && v->u.v.c[0] == p.c) {
                    s->coef = sd__num_mul(ctx, s->coef, v->u.v.coef);
                    if (!s->coef) goto done;
                    s->p[m++] = p;
                    continue;
                }
                /* replace by v's pairs, appended: this pass visits and compacts
                 * them too (they are normalised already), the next round sorts */
                s->coef = sd__num_mul(ctx, s->coef, v->u.v.coef);
                if (!s->coef) goto done;
                for (j = 0; j < v->n; j++)
                    if (coll_push(s, v->u.v.c[j], v->u.v.a[j]) != 0) goto done;
                again = 1;
                continue;
            }
            s->p[m++] = p;
        }
        s->n = m;
    }
    r = prod_node(s);
done:
    coll_free(s);
    return r;
}

/* The product of s's pairs, sorted and merged, with no numeric base left to
 * fold, and its coefficient. */
static sd_expr *prod_node(coll_t *s)
{
    sd_ctx *ctx = s->ctx;
    sd_expr *r, *coef = s->coef;
    if (sd__num_is_zero(coef)) {
        r = coef->kind == SD_REAL ? coef : ctx->zero;
    } else if (s->n == 0) {
        r = coef;
    } else if (s->n == 1 && is_exact(s->p[0].c, 1)) {
        sd_expr *a = s->p[0].a;
        if (is_exact(coef, 1)) r = a;
        else if (a->kind == SD_ADD) r = sd__add_pairs(ctx, ctx->zero, 1, &coef, &a);
        else r = sd__mk_seq(ctx, SD_MUL, coef, 1, &a, &ctx->one);
    } else {
        r = sd__mk_seq_strided(ctx, SD_MUL, coef, s->n, &s->p[0].a, 2, &s->p[0].c, 2);
    }
    return r;
}

/* Products of at most this many factors are merged as runs (mul_runs). */
#define RUNS_MAX 4

/* coef * prod a[i]^c[i] for n <= RUNS_MAX factors whose pairs fit the
 * collector's own array, each a number to an integer power, a MUL to the
 * power 1 or another non-number to a nonzero power, and no numeric base
 * among the pairs: prod_add's coefficients in its order, and its pairs
 * merged as the sorted runs they are (a MUL's pairs, or the one pair of
 * another factor), the exponents of equal bases added in the order
 * coll_merge adds them and zeros dropped at the end, as coll_sort and
 * coll_merge would have them; then prod_node.  NULL with *done 0 where the
 * general builder is needed.  Products of two or three factors are most
 * of those the derivation makes (derivatives of products too), and the
 * collector's general sort and folds were two thirds of their cost. */
static sd_expr *mul_runs(sd_ctx *ctx, sd_expr *coef, size_t n, sd_expr *const *c,
                         sd_expr *const *a, int *done)
{
    pair_t buf[2][LOCAL_PAIRS];
    coll_t s;
    /* the pairs so far: acc_a[j * st], acc_c[j * st], j < na */
    sd_expr *const *acc_a = NULL, *const *acc_c = NULL;
    size_t i, j, k, st = 1, total = 0, na = 0, cur = 0, nruns = 0, run = 0;
    *done = 0;
    if (n > RUNS_MAX) return NULL;
    for (i = 0; i < n; i++) {
        sd_expr *f = a[i], *e = c ? c[i] : ctx->one;
        if (is_num(f)) {
            if (e->kind != SD_NUM || e->u.q.den != 1 || e->u.q.num == 0) return NULL;
            continue;
        }
        if (f->kind == SD_MUL) {
            if (!is_exact(e, 1)) return NULL;
            for (j = 0; j < f->n; j++)
                if (f->u.v.a[j]->kind == SD_NUM) return NULL;
            total += f->n;
        } else {
            if (sd__num_is_zero(e)) return NULL;
            total++;
        }
        nruns++;
    }
    if (total > LOCAL_PAIRS) return NULL;
    *done = 1;
    for (i = 0; i < n && coef; i++) {
        sd_expr *e = c ? c[i] : ctx->one;
        /* an exact number to the power 1 is itself (rat_pow_int) */
        if (is_num(a[i]))
            coef = sd__num_mul(ctx, coef, a[i]->kind == SD_NUM && is_exact(e, 1) ? a[i] : sd__num_pow(ctx, a[i], e));
        else if (a[i]->kind == SD_MUL) coef = sd__num_mul(ctx, coef, a[i]->u.v.coef);
    }
    if (!coef || ctx->status != SD_OK) return NULL;
    coll_init(&s, ctx, coef);
    for (i = 0; i < n; i++) {
        sd_expr *const *ra, *const *rc;
        size_t rn, m = 0;
        int last;
        pair_t *out;
        if (is_num(a[i])) continue;
        if (a[i]->kind == SD_MUL) {
            ra = a[i]->u.v.a;
            rc = a[i]->u.v.c;
            rn = a[i]->n;
        } else {
            ra = &a[i];
            rc = c ? &c[i] : &ctx->one;
            rn = 1;
        }
        last = ++run == nruns;
        if (run == 1 && !last) {
            /* the first run is the pairs so far, as they are */
            acc_a = ra;
            acc_c = rc;
            na = rn;
            continue;
        }
        /* the last merge goes into the collector, zeros dropped */
        out = last ? s.p : buf[cur];
        for (j = 0, k = 0; j < na || k < rn;) {
            int r = j == na ? 1 : k == rn ? -1 : term_cmp(acc_a[j * st], ra[k]);
            if (r < 0) {
                out[m].c = acc_c[j * st];
                out[m].a = acc_a[j++ * st];
            } else if (r > 0) {
                out[m].c = rc[k];
                out[m].a = ra[k++];
            } else {
                out[m].c = sd__num_add(ctx, acc_c[j * st], rc[k]);
                if (!out[m].c) return NULL;
                out[m].a = ra[k];
                j++;
                k++;
            }
            if (!last || !sd__num_is_zero(out[m].c)) m++;
        }
        acc_a = &out[0].a;
        acc_c = &out[0].c;
        st = 2;
        na = m;
        cur = 1 - cur;
    }
    s.n = na;
    return prod_node(&s);
}

sd_expr *sd__mul_pairs(sd_ctx *ctx, sd_expr *coef, size_t n, sd_expr *const *c,
                       sd_expr *const *a)
{
    coll_t s;
    size_t i, need = 0;
    if (!ctx || ctx->status != SD_OK || !coef) return NULL;
    for (i = 0; i < n; i++) {
        if (!a[i] || (c && !c[i])) return NULL;
        need += a[i]->kind == SD_MUL ? a[i]->n : 1;
    }
    if (n <= RUNS_MAX) {
        int done;
        sd_expr *r = mul_runs(ctx, coef, n, c, a, &done);
        if (done) return r;
    }
    coll_init(&s, ctx, coef);
    if (coll_reserve(&s, need) != 0) goto fail;
    for (i = 0; i < n; i++)
        if (prod_add(&s, c ? c[i] : ctx->one, a[i]) != 0) goto fail;
    return prod_finish(&s);
fail:
    coll_free(&s);
    return NULL;
}

/* (coef * prod f_i^e_i)^k for a non-integer number k, see the file comment. */
static sd_expr *mul_frac_power(sd_ctx *ctx, sd_expr *f, sd_expr *k)
{
    coll_t s;
    size_t i, unknown = 0;
    int neg = sd__num_sign(f->u.v.coef) < 0;
    sd_expr *absc;
    for (i = 0; i < f->n; i++)
        if (!nonneg_known(f->u.v.a[i])) unknown++;
    absc = neg ? sd__num_neg(ctx, f->u.v.coef) : f->u.v.coef;
    coll_init(&s, ctx, ctx->one);
    if (coll_reserve(&s, f->n + 2) != 0) goto fail;
    if (prod_add(&s, k, absc) != 0) goto fail;
    for (i = 0; i < f->n; i++) {
        sd_expr *b = f->u.v.a[i], *x = f->u.v.c[i];
        int need_abs = !nonneg_known(b) && (neg || unknown > 1 || even_numerator(x));
        if (need_abs) b = sd_expr_func(ctx, SD_FN_ABS, b);
        if (prod_add(&s, sd__num_mul(ctx, x, k), b) != 0) goto fail;
    }
    return prod_finish(&s);
fail:
    coll_free(&s);
    return NULL;
}

/* ------------------------------------------------------------------------ */
/* Public arithmetic                                                         */

#define CHECK_CTX(ctx)                                   \
    do {                                                 \
        if (!(ctx) || (ctx)->status != SD_OK) return NULL; \
    } while (0)

sd_expr *sd_expr_add(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *v[2];
    CHECK_CTX(ctx);
    if (!a || !b) return NULL;
    if (is_num(a) && is_num(b)) return sd__num_add(ctx, a, b);
    if (is_exact(a, 0)) return b;
    if (is_exact(b, 0)) return a;
    v[0] = a;
    v[1] = b;
    return sd__add_pairs(ctx, ctx->zero, 2, NULL, v);
}

sd_expr *sd_expr_sub(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *v[2], *c[2];
    CHECK_CTX(ctx);
    if (!a || !b) return NULL;
    if (is_num(a) && is_num(b)) return sd__num_add(ctx, a, sd__num_neg(ctx, b));
    if (a == b) return ctx->zero;
    v[0] = a;
    v[1] = b;
    c[0] = ctx->one;
    c[1] = ctx->minus_one;
    return sd__add_pairs(ctx, ctx->zero, 2, c, v);
}

sd_expr *sd_expr_neg(sd_ctx *ctx, sd_expr *a)
{
    CHECK_CTX(ctx);
    if (!a) return NULL;
    if (is_num(a)) return sd__num_neg(ctx, a);
    return scale_num(ctx, ctx->minus_one, a);
}

sd_expr *sd_expr_mul(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *v[2];
    CHECK_CTX(ctx);
    if (!a || !b) return NULL;
    if (is_num(a)) return scale_num(ctx, a, b);
    if (is_num(b)) return scale_num(ctx, b, a);
    v[0] = a;
    v[1] = b;
    return sd__mul_pairs(ctx, ctx->one, 2, NULL, v);
}

sd_expr *sd_expr_div(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    sd_expr *v[2], *c[2];
    CHECK_CTX(ctx);
    if (!a || !b) return NULL;
    if (is_num(b)) {
        sd_expr *inv = sd__num_div(ctx, ctx->one, b);
        return scale_num(ctx, inv, a);
    }
    if (a == b) return ctx->one;
    v[0] = a;
    v[1] = b;
    c[0] = ctx->one;
    c[1] = ctx->minus_one;
    return sd__mul_pairs(ctx, ctx->one, 2, c, v);
}

sd_expr *sd_expr_add_n(sd_ctx *ctx, size_t n, sd_expr *const *terms)
{
    CHECK_CTX(ctx);
    if (n && !terms) return NULL;
    return sd__add_pairs(ctx, ctx->zero, n, NULL, terms);
}

sd_expr *sd_expr_mul_n(sd_ctx *ctx, size_t n, sd_expr *const *factors)
{
    CHECK_CTX(ctx);
    if (n && !factors) return NULL;
    return sd__mul_pairs(ctx, ctx->one, n, NULL, factors);
}

sd_expr *sd_expr_scale(sd_ctx *ctx, sd_expr *k, sd_expr *a)
{
    CHECK_CTX(ctx);
    if (!k || !a) return NULL;
    if (is_num(k)) return scale_num(ctx, k, a);
    return sd_expr_mul(ctx, k, a);
}

sd_expr *sd_expr_pow(sd_ctx *ctx, sd_expr *base, sd_expr *exponent)
{
    CHECK_CTX(ctx);
    if (!base || !exponent) return NULL;
    if (is_num(exponent)) {
        if (is_exact(exponent, 1)) return base;
        return sd__mul_pairs(ctx, ctx->one, 1, &exponent, &base);
    }
    if (is_exact(base, 1)) return ctx->one;
    return sd__mk_pow(ctx, base, exponent);
}

sd_expr *sd_expr_powi(sd_ctx *ctx, sd_expr *base, int64_t exponent)
{
    CHECK_CTX(ctx);
    return sd_expr_pow(ctx, base, sd_expr_int(ctx, exponent));
}

sd_expr *sd_expr_sqrt(sd_ctx *ctx, sd_expr *a)
{
    CHECK_CTX(ctx);
    return sd_expr_pow(ctx, a, ctx->half);
}

/* ------------------------------------------------------------------------ */
/* Functions                                                                 */

/* q if e is q*pi for an exact rational q (pi itself: 1), else NULL. */
static sd_expr *pi_multiple(sd_ctx *ctx, sd_expr *e)
{
    if (e == ctx->pi) return ctx->one;
    if (e->kind == SD_MUL && e->n == 1 && e->u.v.a[0] == ctx->pi && is_exact(e->u.v.c[0], 1) &&
        e->u.v.coef->kind == SD_NUM)
        return e->u.v.coef;
    return NULL;
}

/* sin/cos/tan of r*pi, r = n/d in [0, period), as an exact number, or NULL
 * if the value is not rational.  *bad is set for tan(pi/2). */
static sd_expr *trig_special(sd_ctx *ctx, sd_fn fn, int64_t n, int64_t d, int *bad)
{
    *bad = 0;
    if (fn == SD_FN_SIN) {
        if (d == 1) return ctx->zero;
        if (d == 2) return n == 1 ? ctx->one : ctx->minus_one;
        if (d == 6) return sd__mk_num(ctx, n < 6 ? 1 : -1, 2);
    } else if (fn == SD_FN_COS) {
        if (d == 1) return n == 0 ? ctx->one : ctx->minus_one;
        if (d == 2) return ctx->zero;
        if (d == 3) return sd__mk_num(ctx, (n == 1 || n == 5) ? 1 : -1, 2);
    } else {
        if (d == 1) return ctx->zero;
        if (d == 2) {
            *bad = 1;
            return NULL;
        }
        if (d == 4) return n == 1 ? ctx->one : ctx->minus_one;
    }
    return NULL;
}

static sd_expr *eval_real_fn(sd_ctx *ctx, sd_fn fn, double x)
{
    double v;
    char num[SD__FMT_DOUBLE_MAX];
    switch (fn) {
    case SD_FN_SIN: v = sin(x); break;
    case SD_FN_COS: v = cos(x); break;
    case SD_FN_TAN: v = tan(x); break;
    case SD_FN_EXP: v = exp(x); break;
    case SD_FN_LOG:
        if (x == 0.0) return sd__fail(ctx, SD_EDOMAIN, "log(0)");
        if (x < 0.0) return sd__fail(ctx, SD_EDOMAIN, "log of a negative number");
        v = log(x);
        break;
    case SD_FN_ABS: v = fabs(x); break;
    case SD_FN_SIGN: v = (x > 0) - (x < 0); break;
    default: return sd__fail(ctx, SD_EINVAL, "invalid function");
    }
    if (v != v)
        return sd__fail(ctx, SD_EDOMAIN, "%s(%s) is not a number", sd_fn_name(fn),
                        sd__fmt_double(num, x, 6));
    if (!isfinite(v))
        return sd__fail(ctx, SD_EOVERFLOW, "%s(%s) overflows", sd_fn_name(fn),
                        sd__fmt_double(num, x, 6));
    return sd__mk_real(ctx, v);
}

sd_expr *sd_expr_func(sd_ctx *ctx, sd_fn fn, sd_expr *arg)
{
    CHECK_CTX(ctx);
    if (!arg) return NULL;
    if ((unsigned)fn >= SD_FN_COUNT) return sd__fail(ctx, SD_EINVAL, "invalid function %d", (int)fn);
    if (fn == SD_FN_SQRT) return sd_expr_sqrt(ctx, arg);
    if (arg->kind == SD_REAL) return eval_real_fn(ctx, fn, arg->u.r);
    switch (fn) {
    case SD_FN_SIN:
    case SD_FN_COS:
    case SD_FN_TAN: {
        sd_expr *q;
        if (is_exact(arg, 0)) return fn == SD_FN_COS ? ctx->one : ctx->zero;
        if (sd__is_negated(arg)) {
            sd_expr *r = sd_expr_func(ctx, fn, sd_expr_neg(ctx, arg));
            return fn == SD_FN_COS ? r : sd_expr_neg(ctx, r);
        }
        q = pi_multiple(ctx, arg);
        if (q) {
            int64_t n = q->u.q.num, d = q->u.q.den, period;
            int bad;
            sd_expr *v;
            if (d > INT64_MAX / 2) break; /* before 2*d, which would overflow */
            period = fn == SD_FN_TAN ? d : 2 * d;
            n %= period;
            v = trig_special(ctx, fn, n, d, &bad);
            if (bad) return sd__fail(ctx, SD_EDOMAIN, "tan of an odd multiple of pi/2");
            if (v) return v;
            if (n != q->u.q.num) {
                sd_expr *r = sd__mk_num(ctx, n, d);
                arg = scale_num(ctx, r, ctx->pi);
                if (!arg) return NULL;
            }
        }
        break;
    }
    case SD_FN_EXP:
        if (is_exact(arg, 0)) return ctx->one;
        break;
    case SD_FN_LOG:
        if (is_exact(arg, 1)) return ctx->zero;
        if (is_exact(arg, 0)) return sd__fail(ctx, SD_EDOMAIN, "log(0)");
        if (arg->kind == SD_NUM && arg->u.q.num < 0)
            return sd__fail(ctx, SD_EDOMAIN, "log of a negative number");
        break;
    case SD_FN_ABS:
        if (arg->kind == SD_NUM) return arg->u.q.num < 0 ? sd__num_neg(ctx, arg) : arg;
        if (nonneg_known(arg)) return arg;
        if (sd__is_negated(arg)) return sd_expr_func(ctx, fn, sd_expr_neg(ctx, arg));
        break;
    case SD_FN_SIGN:
        if (arg->kind == SD_NUM) return sd__mk_num(ctx, sd__num_sign(arg), 1);
        if (arg->kind == SD_CONST || (arg->kind == SD_FUNC && arg->fn == SD_FN_EXP))
            return ctx->one;
        if (sd__is_negated(arg))
            return sd_expr_neg(ctx, sd_expr_func(ctx, fn, sd_expr_neg(ctx, arg)));
        break;
    default:
        break;
    }
    return sd__mk_func(ctx, fn, arg);
}

sd_expr *sd_expr_sin(sd_ctx *ctx, sd_expr *a)
{
    return sd_expr_func(ctx, SD_FN_SIN, a);
}

sd_expr *sd_expr_cos(sd_ctx *ctx, sd_expr *a)
{
    return sd_expr_func(ctx, SD_FN_COS, a);
}
