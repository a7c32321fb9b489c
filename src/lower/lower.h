/*
 * src/lower/lower.h -- the lowering and cost layer (docs/architecture.md):
 * expressions lowered into a small SSA program ("IR") of binary operations,
 * and the operation counts of such programs.
 *
 * Both derivation (src/lagrange, which keeps per quantity the exact form
 * with the fewest operations) and code generation (src/codegen, which
 * prints the same programs) use it, so the figures derivation chooses by
 * are exactly those of the emitted code.  Library-internal: included by
 * src/lower, src/lagrange and src/codegen only.
 *
 * Each IR node is one distinct operation, hash-consed on (op, operands), so
 * equal subexpressions are computed once even where the expression DAG does
 * not share them (n-ary sums and products are split into binary operations
 * in their canonical order, so shared prefixes coincide).  Expressions are
 * walked with the public inspection API only.  Numbers are never ordered by
 * pointer or hash: node ids follow the structural order of the traversal,
 * so programs are identical from run to run.
 *
 * Errors: the first failure sets ir.failed and the context's status (no
 * later one overwrites it); every builder then returns -1 (or a value with
 * v == -1) and callers test ir.failed once at the end.
 */
#ifndef SYMDYN_LOWER_LOWER_H
#define SYMDYN_LOWER_LOWER_H

#include <stddef.h>
#include <stdint.h>

#include "expr/access.h"
#include "expr/ptrmap.h"
#include "symdyn/expr.h"

/* What a float header cannot hold, in the messages of the lowering (a
 * derived constant) and of the generator (a default or constant). */
#define FLOAT_RANGE "the range of float (largest 3.4028235e+38) of a float header"

enum { OP_NUM, OP_VAR, OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_NEG, OP_CALL, OP_POW, OP_CHECK };
/* variable classes: parameter, coordinate, velocity, acceleration, input */
enum { V_P, V_Q, V_QD, V_QDD, V_TAU, V_NCLASS };

typedef struct irn {
    int op, fn, a, b, vc, vi;
    sd_expr *num; /* OP_NUM */
} irn;

typedef struct ir {
    sd_ctx *ctx;
    const sd_memo *syms; /* symbol -> class << 24 | index (the caller's) */
    int libm_trig; /* 0: sin and cos of one coordinate are one sincos call */
    int fl;        /* the target precision is float (exact literals end at 2^24) */
    irn *nd;
    size_t n, cap;
    int *ht; /* node id + 1, open addressing */
    size_t hcap;
    sd_memo memo; /* sd_expr -> 2 * id + negated */
    sd_memo cmemo; /* sd_expr (not a leaf) -> 1 if it has no symbol, else 0 */
    int allowed; /* bit mask of the variable classes this function takes */
    int depth;
    int failed;
    int anysym;  /* sd__count_ops_below: any symbol is an input */
    sd_memo extra;  /* anysym: symbol -> input index, in order of first use */
    /* linear combinations already computed: record i has the pairs
     * (lt, lc)[lr[i].off .. +len] sorted by term node, value lr[i].val;
     * lhead[node] heads the chain of the records containing a term
     * (entries lent[], newest first), kept by its lead entries (linent) */
    struct linrec *lr;
    size_t lrn, lrcap;
    int *lt;
    sd_expr **lc;
    double *ld;  /* the coefficients lc as doubles (NAN: no filter), see lin_subset */
    size_t lpn, lpcap, ldcap;
    int *lhead;
    size_t lheadcap;
    int *lcnt; /* the length of lhead[node]'s chain */
    size_t lcntcap;
    struct linent *lent;
    size_t lentn, lentcap;
    size_t lccap;
    struct rootlist *collect; /* non-NULL: lowering only lists the roots it would lower */
    /* the products lowered so far, by memo (their expression paired with
     * lower.c's tag) -> index + 1 */
    struct mulvars *mv;
    size_t mvn, mvcap;
    /* the numbers 1 and -1 (hash-consed: a number is one of them exactly
     * when it is the node), NULL if the context could not build them */
    sd_expr *one, *mone;
} ir;

/* a value with a pending sign: -(node v) when neg */
typedef struct sv {
    int v, neg;
} sv;

#define LOWER_MAX_DEPTH 1000

/* A product's symbolic factors as lowered (numerator, denominator) and its
 * folded coefficient: exact ke, or the value kv where ke is NULL. */
typedef struct mulvars {
    sv num, den;
    sd_expr *ke;
    long double kv;
} mulvars;

typedef struct linrec {
    size_t off, len;
    int v, neg;
} linrec;

/* One record in the chain of one of its terms, with the record's length:
 * lead: this is the chain of the record's first term, the only one the
 * search tests it on; nextlead: the next entry of the chain that leads
 * (-1 if none), leaddist entries further. */
typedef struct linent {
    int rec;
    /* 16 bytes an entry, so that the table's blocks are sizes the context's
     * lists keep (ctx.c): a record has at most LIN_POOL_MAX pairs */
    unsigned len : 31;
    unsigned lead : 1;
    int nextlead;
    unsigned leaddist;
} linent;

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

/* The roots a function would lower, listed by a first pass (ir.collect). */
typedef struct rootlist {
    sd_expr **e;
    size_t n, cap;
} rootlist;

/* Liveness of a finished program: live nodes, their uses (by nodes and by
 * outputs) and the temporary numbers the printer assigns. */
typedef struct prog {
    unsigned char *live;
    int *uses, *outuses, *tnum;
    size_t n;
    size_t nsincos; /* calls of the header's sincos kernel (0 with libm_trig) */
} prog;

/* ---- building (ir.c) ---- */

void sd__ir_init(ir *r, sd_ctx *ctx, const sd_memo *syms, int fl, int libm_trig, int allowed);
void sd__ir_free(ir *r);
/* r as sd__ir_init left it, but for its capacities, the memo of which
 * expressions are constant (cmemo, the same for any lowering of them) and
 * the input indices of the symbols met (extra: any index distinct per
 * symbol gives the same program): a second lowering of the same roots
 * reuses the tables without growing. */
void sd__ir_reset(ir *r);
/* Marks r failed and sets the context's error if none is set; returns -1. */
int sd__ir_fail(ir *r, sd_status st, const char *msg, const char *arg);
/* *p grows from *cap to ncap elements; -1 (r failed) on out of memory. */
int sd__ir_grow(ir *r, void **p, size_t *cap, size_t elsz, size_t ncap);
/* The capacity for at least want elements of elsz bytes that fills a power
 * of two of bytes (1 KB at least): blocks of those sizes come from the
 * context's lists (ctx.c), others from malloc, 300 instructions more an
 * allocation; doubled, it stays such a capacity. */
size_t sd__ir_cap_pow2(size_t want, size_t elsz);
/* inline: every node built is one */
static inline irn sd__irn_make(int op, int a, int b)
{
    irn k;
    k.op = op;
    k.fn = 0;
    k.a = a;
    k.b = b;
    k.vc = k.vi = -1;
    k.num = NULL;
    return k;
}
/* Room for want nodes without growing; -1 (r failed) on out of memory. */
int sd__ir_reserve(ir *r, size_t want);
/* One multiplication of the fields folded into a word, its high bits
 * folded down to the index bits: the table only finds nodes (ids follow
 * creation), so any good mix gives the same programs. */
static inline size_t sd__irn_hash(const irn *k)
{
    uint64_t h = ((uint64_t)(uint32_t)k->a << 32 | (uint32_t)k->b) ^
                 ((uint64_t)(uint32_t)k->vi << 32 | (uint32_t)(k->op | k->fn << 4 | (k->vc + 1) << 12)) ^
                 (uint64_t)(uintptr_t)k->num << 7;
    h *= 0x9e3779b97f4a7c15ULL;
    return (size_t)(h ^ (h >> 32));
}

static inline int sd__irn_eq(const irn *x, const irn *y)
{
    return x->op == y->op && x->fn == y->fn && x->a == y->a && x->b == y->b && x->vc == y->vc &&
           x->vi == y->vi && x->num == y->num;
}

/* Inline (forced: the compiler keeps it a call by its size): every node
 * built is interned, most of them new, and the callers' keys are constants
 * but for the operands, which the probe then compares alone. */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline int sd__ir_intern(ir *r, const irn *k)
{
    size_t i;
    if (r->failed) return -1;
    if ((r->n + 1 > r->cap || (r->n + 1) * 2 > r->hcap) && sd__ir_reserve(r, r->n + 1)) return -1;
    for (i = sd__irn_hash(k) & (r->hcap - 1); r->ht[i]; i = (i + 1) & (r->hcap - 1)) {
        if (sd__irn_eq(&r->nd[r->ht[i] - 1], k)) return r->ht[i] - 1;
    }
    r->nd[r->n] = *k;
    r->ht[i] = (int)r->n + 1;
    return (int)r->n++;
}
int sd__ir_num(ir *r, sd_expr *num);
int sd__ir_int(ir *r, int64_t v);
int sd__ir_var(ir *r, int vc, int vi);
int sd__ir_neg(ir *r, int a);
/* a op b with the literal rules (constant folding, x + 0, x * 1, a - a)
 * applied; sd__ir_bin's path for operands where one may apply. */
int sd__ir_bin_rules(ir *r, int op, int a, int b);

static inline int sd__ir_bin_build(ir *r, int op, int a, int b)
{
    irn k;
    /* commutative operations in a fixed operand order, so a*b and b*a share */
    if ((op == OP_ADD || op == OP_MUL) && a > b) {
        int t = a;
        a = b;
        b = t;
    }
    k = sd__irn_make(op, a, b);
    return sd__ir_intern(r, &k);
}

/* Inline: a product's every factor and a sum's every term is one, and most
 * operands are no literal, when only a - a is a rule. */
static inline int sd__ir_bin(ir *r, int op, int a, int b)
{
    if (a < 0 || b < 0) return -1;
    if (r->nd[a].op != OP_NUM && r->nd[b].op != OP_NUM && (op != OP_SUB || a != b))
        return sd__ir_bin_build(r, op, a, b);
    return sd__ir_bin_rules(r, op, a, b);
}
int sd__ir_call(ir *r, int fn, int a);
/* forward_dynamics' test of pivot a against tolerance tol */
int sd__ir_check(ir *r, int a, int tol);
int sd__ir_powi(ir *r, int x, int64_t k);
/* The node of a signed value (a negation only where the sign is pending). */
int sd__ir_mat(ir *r, sv x);
sv sd__sv_number(ir *r, sd_expr *e);

static inline sv sd__sv_make(int v, int neg)
{
    sv s;
    s.v = v;
    s.neg = neg;
    return s;
}

/* x + y and x * y with their signs pending (inline: a product's every
 * factor and a sum's every term is one) */
static inline sv sd__sv_add(ir *r, sv x, sv y)
{
    if (x.v < 0 || y.v < 0) return sd__sv_make(-1, 0);
    if (!x.neg && !y.neg) return sd__sv_make(sd__ir_bin(r, OP_ADD, x.v, y.v), 0);
    if (!x.neg && y.neg) return sd__sv_make(sd__ir_bin(r, OP_SUB, x.v, y.v), 0);
    if (x.neg && !y.neg) return sd__sv_make(sd__ir_bin(r, OP_SUB, y.v, x.v), 0);
    return sd__sv_make(sd__ir_bin(r, OP_ADD, x.v, y.v), 1);
}

static inline sv sd__sv_mul(ir *r, sv x, sv y)
{
    if (x.v < 0 || y.v < 0) return sd__sv_make(-1, 0);
    return sd__sv_make(sd__ir_bin(r, OP_MUL, x.v, y.v), x.neg ^ y.neg);
}

static inline sd_expr *sd__ir_lit(const ir *r, int id) { return r->nd[id].op == OP_NUM ? r->nd[id].num : NULL; }
static inline int sd__ir_lit_is(const ir *r, int id, int64_t v)
{
    /* (sd_expr_is_rational tests the kind itself) */
    return sd_expr_is_rational(sd__ir_lit(r, id), v, 1);
}

/* ---- lowering (lincomb.c, lower.c) ---- */

/* The sum of the pairs (T[i] node, C[i] coefficient), sharing recorded
 * linear combinations. */
sv sd__lin_emit(ir *r, const int *T, sd_expr *const *C, size_t n);
sv sd__lower(ir *r, sd_expr *e);
/* e lowered, NULL as 0; in collect mode only lists e. */
sv sd__lower_or_zero(ir *r, sd_expr *e);
/* Lowers the sums reachable from the roots smallest first.  1 if those
 * sums are the roots met first (none below another root) and were lowered
 * in the order of the roots: then lowering the roots in their order, where
 * every root is a sum and none is negated, builds the same program node by
 * node, so only one of the two orders needs counting (count.c). */
int sd__prelower(ir *r, const rootlist *rs);

/* ---- liveness and counting (count.c) ---- */

int sd__outs_add(ir *r, outs *os, const char *arr, size_t idx, int val, size_t copy_of);
/* One NAME_sincos call per coordinate: 1 the first time coordinate j is met
 * (and marks it in seen), 0 after.  The generator caps n at 4096. */
#define SINCOS_SEEN_BYTES (4096 / 8)
int sd__sincos_first(unsigned char seen[SINCOS_SEEN_BYTES], int j);
/* A hoisted sin or cos of a coordinate (inline: the liveness passes ask it
 * of every call). */
static inline int sd__ir_is_trig_of_q(const ir *r, int id)
{
    const irn *k = &r->nd[id];
    return k->op == OP_CALL && (k->fn == SD_FN_SIN || k->fn == SD_FN_COS) && r->nd[k->a].op == OP_VAR &&
           r->nd[k->a].vc == V_Q;
}
/* Liveness and the operation counts of the live nodes of the outputs. */
int sd__prog_analyse(ir *r, const outs *os, prog *p, sd_op_counts *ops);
void sd__prog_free(sd_ctx *ctx, prog *p);
/* The weight by which two programs are compared (a division costs 4
 * operations, a call 8). */
double sd__op_cost(const sd_op_counts *o);

/* The coordinates as derive's counts of its forms know them: their map
 * (symbol -> V_Q << 24 | index, as sd_codegen_c declares them) and the
 * list q[0..n) it was made of (the caller's, not copied), so that a count
 * can leave the generator of the same coordinates its cheaper order
 * (sd__count_order).  init: -1 on out of memory (status set); free it
 * with sd__coords_free either way. */
typedef struct sd__coords {
    sd_memo map;
    size_t n;
    sd_expr *const *q;
} sd__coords;
int sd__coords_init(sd_ctx *ctx, sd__coords *c, size_t n, sd_expr *const *q);
void sd__coords_free(sd_ctx *ctx, sd__coords *c);

/* Operations of the generated code evaluating these roots together (every
 * symbol an input, NULL roots zeros): the cheaper of the two lowering orders
 * the generator tries.  syms (NULL: none): the symbols whose class the
 * lowering must know (sd__coords_memo, or a generator's own map): sin and
 * cos of a coordinate plus a constant are then charged what the header's
 * sincos kernel spends on them (lower_trig_offset), not one addition and a
 * call as for an input of a math call.  May stop early once the result is known to be at
 * least `limit` operations (adds + muls + divs): then *over = 1 and *out
 * holds counts whose adds + muls + divs are >= limit (a lower bound of the
 * real figures).  Otherwise *over = 0 and *out is exact.  limit = SIZE_MAX
 * never stops early.  use_float: the target precision, which decides how
 * integer powers beyond the exact literals are split (expr/intpow.h). */
sd_status sd__count_ops_below(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd_memo *syms,
                              int use_float, size_t limit, sd_op_counts *out, int *over);

/* sd__count_ops_below in double with the coordinates c, which also records
 * in the context which order was the cheaper where the count found out
 * (both exact, or the loser stopped for costing more): sd_codegen_c, whose
 * lowering of the same roots with the same coordinates builds the same
 * programs, then builds only that one (sd__count_order). */
sd_status sd__count_ops_coords(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd__coords *c,
                               size_t limit, sd_op_counts *out, int *over);
/* What such a count recorded for these roots, lowered in double with sin
 * and cos of the coordinates q[0..nq) by the sincos kernel: 1 if sums
 * smallest first (prelower) cost strictly less than the plain order, 0 if
 * the plain order costs no more (it wins the tie), -1 if no count of them
 * found out. */
int sd__count_order(sd_ctx *ctx, size_t nq, sd_expr *const *q, size_t n, sd_expr *const *roots);

#endif
