/*
 * expr_internal.h -- canonical forms and the context of the expression core
 * Only src/expr/ includes this; other layers use include/symdyn/expr.h.
 *
 * CANONICAL FORMS (asserted by sd__check_canonical in debug builds)
 *
 *   NUM   q.num / q.den, den > 0, gcd(|num|, den) == 1.  Zero is 0/1.
 *   REAL  a finite double (never NaN or inf).  -0.0 is stored as 0.0.
 *   CONST named exact constant (pi).  Treated like a symbol by algebra.
 *   SYM   interned by name; `name` is NUL-terminated and owned by the ctx.
 *   FUNC  fn in {SIN, COS, TAN, EXP, LOG, ABS, SIGN}, one argument a[0].
 *         SQRT never occurs as a node (it is POW / MUL with exponent 1/2).
 *   POW   a[0] ^ a[1] where a[1] is not a number (numeric exponents live in
 *         MUL pairs).  a[0] is not 1.
 *   MUL   coef (number, != 0) * prod a[i]^c[i], i < n:
 *           n >= 1; c[i] numbers != 0; a[i] not NUM/REAL and not MUL;
 *           a[i] strictly increasing in sd_expr_cmp order (distinct);
 *           n == 1 implies (coef != 1 or c[0] != 1) -- a bare x is just x.
 *           A NUM/REAL base never occurs: numeric factors are folded into
 *           coef, except that a rational power of a positive integer that is
 *           not exact (2^(1/2)) is kept as a pair (base NUM 2, exponent 1/2).
 *   ADD   coef (number) + sum c[i]*a[i], i < n:
 *           n >= 1; c[i] numbers != 0; a[i] not a number, not ADD, and not a
 *           MUL whose coef != 1 (that coefficient moves into c[i]);
 *           a[i] strictly increasing in sd_expr_cmp order;
 *           n == 1 implies (coef != 0 or c[0] != 1).
 *
 * STRUCTURAL ORDER (sd_expr_cmp): by kind rank NUM < REAL < CONST < SYM <
 * FUNC < POW < MUL < ADD; numbers by value; symbols by name (strcmp); FUNC by
 * fn then argument; POW by base then exponent; MUL/ADD by their pair lists
 * compared from the last (largest) pair down, then by length, then by coef.
 * It never looks at pointers, hashes or serial numbers.
 *
 * Every node carries `hash`, a structural hash used only for the hash-cons
 * table, and `serial`, the creation index, used only as a memo-table key
 * helper, never for ordering.
 */
#ifndef SYMDYN_EXPR_INTERNAL_H
#define SYMDYN_EXPR_INTERNAL_H

#include "expr/access.h"
#include "expr/ptrmap.h"
#include "expr/workform.h"
#include "symdyn/expr.h"

#include <stdint.h>
#include <stddef.h>

/* SD_ASAN: built with AddressSanitizer, which sees overruns of whole
 * blocks only: the pool of ctx.c and the chunks of poly.c then give every
 * block its own allocation. */
#if defined(__SANITIZE_ADDRESS__)
#define SD_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SD_ASAN 1
#endif
#endif

/* Per-node flags: work already done (GiNaC flags.h). */
enum {
    SD_F_HAS_DONE = 1u << 0,  /* `symmask` below is valid */
    SD_F_NORMAL = 1u << 1,    /* the node is its own trig normal form */
    SD_F_EXPANDED = 1u << 2,  /* the node is its own expansion */
    /* counted by the running sd_expr_dag_size_n, which clears it again
     * before it returns (calculus.c) */
    SD_F_SEEN = 1u << 3
};

/* struct sd_expr, the node layout: access.h, with the accessors the layers
 * above inline. */

/* ---- context internals shared by the files of src/expr ---- */

/* The memo tables are the shared pointer map (ptrmap.h). */

/* The context's message: room for a path, a name at its 255-character limit
 * and the reason; longer messages lose the middle of their longest words
 * (names, paths), never the reason (ctx.c, shorten_message). */
#define SD__ERRMSG_MAX 1024

/* Distinct term bounds of normal forms counted apart (normal.c). */
#define SD__NORMAL_BOUNDS 8

#define SD__SMALL_MIN (-16)
#define SD__SMALL_INTS 64

#define SD__MEMO_SPARES 12

#define SD__POOL_STEP 16
#define SD__POOL_CLASSES 32
#define SD__POOL_BIG 7
#define SD__POOL_MAX_BYTES ((size_t)256 * 1024)

struct sd_ctx {
    sd_alloc_fn alloc;
    void *ud;
    sd_status status;
    char errmsg[SD__ERRMSG_MAX];
    int err_line, err_col;

    /* hash-cons table */
    struct sd_expr **buckets;
    size_t nbuckets, nnodes, budget;
    uint32_t next_serial;

    /* node arena: nodes and their pair arrays are carved from big blocks */
    struct sd_block *blocks;

    /* memo tables that live as long as the context */
    sd_memo diff_memo;   /* (e, sym) -> de/dsym */
    sd_memo dt_memo;     /* (e, NULL) -> de/dt */
    sd_memo has_memo;    /* (e, sym) -> (void*)1 / (void*)2 */
    sd_memo normal_memo; /* (e, NULL) -> normal form */
    /* (e, bound) -> stamp + 1: e's normal form bounded to `bound` terms
     * swelled past the bound (normal.c, "Swelled normal forms") */
    sd_memo swell_memo;
    struct sd__normal_puts { size_t bound, puts; } normal_puts[SD__NORMAL_BOUNDS];
    size_t nnormal_puts, normal_puts_other;
    int normal_share_off; /* tests: every normal form computed on its own, in full */

    /* frequently used constants, made at context creation */
    struct sd_expr *zero, *one, *minus_one, *half, *pi;
    /* the integers SD__SMALL_MIN .. SD__SMALL_MIN + SD__SMALL_INTS - 1 once
     * made (node.c, sd__mk_num): most numbers the algebra makes are small
     * integers, and a hash and a bucket walk were most of their cost */
    struct sd_expr *small_int[SD__SMALL_INTS];

    /* added by the core (node.c / calculus.c) */
    char *arena_cur, *arena_end; /* free space of the current arena block */
    size_t arena_next;           /* size of the next arena block */
    uint64_t dt_mask;            /* symmask bits of symbols with a declared dt */
    char evalmsg[256];           /* message of the last failed sd_expr_eval */

    /* blocks of the default allocator up to 64 KB freed for reuse (ctx.c,
     * sd_ctx_alloc): pool[c] lists blocks of pool_size(c) bytes (c *
     * SD__POOL_STEP + 24, then powers of two), linked through their
     * first word, pool_bytes in all; pooled: the lists are used */
    void *pool[SD__POOL_CLASSES + SD__POOL_BIG];
    size_t pool_bytes;
    int pooled;
    /* the slot tables of freed maps, lists by size 64 << c, memo_spare_bytes
     * in all (node.c, slots_get), when pooled */
    struct sd_memo_slot *memo_spare[SD__MEMO_SPARES];
    size_t memo_spare_bytes;

    /* the lowering's record of which order won per list of roots
     * (sd__ctx_order_memo) */
    sd_memo order_memo;
};

/* sd__arena_alloc: ptrmap.h */

/* Sets the sticky error if none is set; returns NULL for convenient
 * `return sd__fail(...)`. */
void *sd__fail(sd_ctx *ctx, sd_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Raw constructors: intern a node with exactly these fields.  Callers must
 * pass canonical data (the public builders do the canonicalisation).  The
 * arrays are copied. */
sd_expr *sd__mk_num(sd_ctx *ctx, int64_t num, int64_t den); /* already reduced */
sd_expr *sd__mk_real(sd_ctx *ctx, double v);
sd_expr *sd__mk_func(sd_ctx *ctx, sd_fn fn, sd_expr *arg);
sd_expr *sd__mk_pow(sd_ctx *ctx, sd_expr *base, sd_expr *exp);
sd_expr *sd__mk_seq(sd_ctx *ctx, sd_kind kind, sd_expr *coef, size_t n, sd_expr *const *a,
                    sd_expr *const *c);

/* Number arithmetic on NUM/REAL nodes (exact when both exact; overflow
 * promotes to REAL). */
sd_expr *sd__num_add_rest(sd_ctx *ctx, const sd_expr *a, const sd_expr *b);
sd_expr *sd__num_mul_rest(sd_ctx *ctx, const sd_expr *a, const sd_expr *b);
/* Inline where one operand is exactly 0 (sums) or 1 (products), as most
 * are: the builders combine a coefficient per pair they meet. */
static inline sd_expr *sd__num_add(sd_ctx *ctx, const sd_expr *a, const sd_expr *b)
{
    if (a && b && a->kind == SD_NUM && b->kind == SD_NUM) {
        if (a->u.q.num == 0) return (sd_expr *)b;
        if (b->u.q.num == 0) return (sd_expr *)a;
    }
    return sd__num_add_rest(ctx, a, b);
}
static inline sd_expr *sd__num_mul(sd_ctx *ctx, const sd_expr *a, const sd_expr *b)
{
    if (a && b && a->kind == SD_NUM && b->kind == SD_NUM) {
        if (a->u.q.num == 1 && a->u.q.den == 1) return (sd_expr *)b;
        if (b->u.q.num == 1 && b->u.q.den == 1) return (sd_expr *)a;
    }
    return sd__num_mul_rest(ctx, a, b);
}
sd_expr *sd__num_div(sd_ctx *ctx, const sd_expr *a, const sd_expr *b);
sd_expr *sd__num_neg(sd_ctx *ctx, const sd_expr *a);
/* sd__num_cmp orders by numeric value (exact comparison of rationals; a NUM and
 * a REAL of equal value are ordered NUM first, so 0 means the same node). */
int sd__num_cmp(const sd_expr *a, const sd_expr *b);

/* ---- additions of the core (build.c, number.c, node.c) ---- */

/* a ^ k for numbers a, k: either a number, or (non-exact rational power of a
 * positive rational) coef * prod b_i^e_i with NUM bases b_i and exponents
 * in (0, 1), returned as a canonical MUL.  0^-k is SD_EDOMAIN, a negative
 * number to a non-integer power is SD_EDOMAIN. */
sd_expr *sd__num_pow(sd_ctx *ctx, const sd_expr *a, const sd_expr *k);
/* 1 if e is NUM/REAL and zero (0 or 0.0); 1 if e is an exact integer.
 * Inline: the builders ask for every coefficient they meet. */
static inline int sd__num_is_zero(const sd_expr *e)
{
    return (e->kind == SD_NUM && e->u.q.num == 0) || (e->kind == SD_REAL && e->u.r == 0.0);
}
static inline int sd__is_int(const sd_expr *e)
{
    return e && e->kind == SD_NUM && e->u.q.den == 1;
}
/* -1, 0, 1: sign of a number (pi: 1). */
static inline int sd__num_sign(const sd_expr *e)
{
    if (e->kind == SD_NUM) return (e->u.q.num > 0) - (e->u.q.num < 0);
    if (e->kind == SD_REAL) return (e->u.r > 0) - (e->u.r < 0);
    if (e->kind == SD_CONST) return 1;
    return 0;
}
double sd__num_to_double(const sd_expr *e);

/* Canonicalising builders from (number, expr) lists, the workhorses of the
 * public builders: sum coef + sum c[i]*a[i] and product
 * coef * prod a[i]^c[i] for arbitrary a[i] (sums and products are
 * flattened) and numbers c[i].  O(k log k); already sorted runs (the pairs
 * of an existing sum) are merged in linear time.  NULL entries give NULL. */
sd_expr *sd__add_pairs(sd_ctx *ctx, sd_expr *coef, size_t n, sd_expr *const *c,
                       sd_expr *const *a);
sd_expr *sd__mul_pairs(sd_ctx *ctx, sd_expr *coef, size_t n, sd_expr *const *c,
                       sd_expr *const *a);

/* 1 if the sin/cos symmetry rules treat e as "negative": a number < 0, a
 * MUL with a negative coefficient, or an ADD whose first pair (smallest
 * term in sd_expr_cmp order) has a negative coefficient. */
int sd__is_negated(const sd_expr *e);

/* 1 if e satisfies the canonical-form invariants above (its own fields and
 * the order of its pairs; children are not checked), else 0.  Always
 * compiled, so that tests can use it; sd__check_canonical asserts it. */
int sd__canonical_ok(const sd_expr *e);

/* The work-bounded normal and compact forms: expr/workform.h. */

#ifndef NDEBUG
void sd__check_canonical(const sd_expr *e);
#define SD_ASSERT_CANONICAL(e) sd__check_canonical(e)
#else
#define SD_ASSERT_CANONICAL(e) ((void)0)
#endif

#endif /* SYMDYN_EXPR_INTERNAL_H */
