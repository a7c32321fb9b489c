/*
 * src/lower/count.c -- liveness and operation counts of lowered programs,
 * and the counts derivation chooses forms by (lower.h).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lower/lower.h"

/* live, uses, outuses and tnum are one block (prog_analyse) */
static size_t prog_bytes(size_t n) { return n * (3 * sizeof(int) + 1); }

void sd__prog_free(sd_ctx *ctx, prog *p)
{
    sd_ctx_dealloc(ctx, p->uses, prog_bytes(p->n));
    memset(p, 0, sizeof *p);
}

int sd__sincos_first(unsigned char seen[SINCOS_SEEN_BYTES], int j)
{
    if (j < 0 || j >= 4096) return 1;
    if (seen[j / 8] & (1u << (j % 8))) return 0;
    seen[j / 8] |= (unsigned char)(1u << (j % 8));
    return 1;
}

/* Charges live node id to c: the header's cost model, one for the liveness
 * of prog_analyse and the early stop of count_once.  Through the kernel,
 * sin and cos of one coordinate are one call, the first of them met (seen)
 * charged; 1 if id is that call. */
static inline int charge(const ir *r, int id, unsigned char seen[SINCOS_SEEN_BYTES], sd_op_counts *c)
{
    switch (r->nd[id].op) {
    case OP_ADD:
    case OP_SUB: c->add++; break;
    case OP_MUL: c->mul++; break;
    case OP_DIV: c->div++; break;
    case OP_CALL:
        if (!r->libm_trig && sd__ir_is_trig_of_q(r, id)) {
            if (!sd__sincos_first(seen, r->nd[r->nd[id].a].vi)) return 0;
            c->call++;
            return 1;
        }
        c->call++;
        break;
    case OP_POW: c->call++; break;
    default: break;
    }
    return 0;
}

int sd__prog_analyse(ir *r, const outs *os, prog *p, sd_op_counts *ops)
{
    size_t i, n = r->n ? r->n : 1;
    unsigned char seen[SINCOS_SEEN_BYTES];
    int *mem;
    memset(p, 0, sizeof *p);
    mem = sd_ctx_alloc(r->ctx, prog_bytes(n));
    if (!mem) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    p->n = n;
    p->uses = mem;
    p->outuses = mem + n;
    p->tnum = mem + 2 * n;
    p->live = (unsigned char *)(mem + 3 * n);
    memset(p->uses, 0, 2 * n * sizeof(int));
    memset(p->tnum, 0xff, n * sizeof(int));
    memset(p->live, 0, n);
    memset(seen, 0, sizeof seen);
    for (i = 0; i < os->n; i++) {
        int v = os->o[i].val;
        if (v >= 0) {
            p->live[v] = 1;
            p->uses[v]++;
            p->outuses[v]++;
        }
    }
    /* operands always have smaller ids: one backward pass marks liveness
     * (a pivot test is live by itself) */
    memset(ops, 0, sizeof *ops);
    for (i = r->n; i-- > 0;) {
        const irn *k = &r->nd[i];
        if (!p->live[i]) {
            if (k->op != OP_CHECK) continue;
            p->live[i] = 1;
        }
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
        p->nsincos += (size_t)charge(r, (int)i, seen, ops);
    }
    return 0;
}

double sd__op_cost(const sd_op_counts *o)
{
    return (double)o->add + (double)o->mul + 4.0 * (double)o->div + 8.0 * (double)o->call;
}

int sd__outs_add(ir *r, outs *os, const char *arr, size_t idx, int val, size_t copy_of)
{
    if (os->n == os->cap) {
        size_t ncap = os->cap ? os->cap * 2 : 16;
        outv *o = sd_ctx_realloc(r->ctx, os->o, os->cap * sizeof *o, ncap * sizeof *o);
        if (!o) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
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

/* Operations of the live nodes reachable from id not yet marked (the
 * liveness of prog_analyse, built up root by root: a lower bound of the
 * final counts that only grows).  Explicit stack, no recursion. */
static int mark_live(ir *r, unsigned char *live, unsigned char seen[SINCOS_SEEN_BYTES], int **stack,
                     size_t *scap, int id, sd_op_counts *c)
{
    size_t sp = 0;
    if (id < 0 || live[id]) return 0;
    live[id] = 1;
    if (*scap == 0 && sd__ir_grow(r, (void **)stack, scap, sizeof **stack, 64)) return -1;
    (*stack)[sp++] = id;
    while (sp) {
        int at = (*stack)[--sp];
        const irn *k = &r->nd[at];
        int kids[2], nk = 0, j;
        charge(r, at, seen, c);
        if (k->op >= OP_ADD) {
            if (k->a >= 0) kids[nk++] = k->a;
            if (k->b >= 0 && k->op != OP_NEG && k->op != OP_CALL) kids[nk++] = k->b;
        }
        for (j = 0; j < nk; j++) {
            if (live[kids[j]]) continue;
            live[kids[j]] = 1;
            if (sp == *scap && sd__ir_grow(r, (void **)stack, scap, sizeof **stack, *scap * 2)) return -1;
            (*stack)[sp++] = kids[j];
        }
    }
    return 0;
}

/* The state both lowerings of one count share: the IR, reset between them
 * (sd__ir_reset), and the liveness marks and stack of mark_live. */
typedef struct counter {
    ir r;
    outs os;
    unsigned char *live;
    size_t lcap;
    int *stack;
    size_t scap;
} counter;

/* One lowering of the roots for sd_codegen_count_ops, in the plain order or
 * with prelower.  Stops (returns 1, *out a lower bound) once the live
 * operations of the roots lowered so far reach climit (adds + muls + divs)
 * or wlimit (op_cost); 0 when done (*out exact), -1 on error. */
static int count_once(counter *cn, size_t n, sd_expr *const *roots, int pre, size_t climit,
                      double wlimit, sd_op_counts *out, int *same)
{
    int flat = 0;
    ir *r = &cn->r;
    prog p;
    rootlist rs;
    size_t i;
    unsigned char seen[SINCOS_SEEN_BYTES];
    int rc = 0, marked = climit != SIZE_MAX || wlimit != HUGE_VAL;
    sd_op_counts part;
    memset(&part, 0, sizeof part);
    sd__ir_reset(r);
    cn->os.n = 0;
    if (cn->lcap) memset(cn->live, 0, cn->lcap);
    memset(seen, 0, sizeof seen);
    rs.e = (sd_expr **)roots;
    rs.n = rs.cap = n;
    if (pre) flat = sd__prelower(r, &rs);
    for (i = 0; i < n && !r->failed; i++) {
        sv x = sd__lower_or_zero(r, roots[i]);
        int v = sd__ir_mat(r, x);
        /* a negation made here would come before the next root's nodes
         * in the plain order, after all of them here */
        if (x.neg || sd_expr_kind(roots[i]) != SD_ADD) flat = 0;
        sd__outs_add(r, &cn->os, "r", i, v, 0);
        if (v < 0 || r->failed || !marked) continue;
        if (cn->lcap < r->n) {
            size_t old = cn->lcap;
            if (sd__ir_grow(r, (void **)&cn->live, &cn->lcap, 1, r->cap)) break;
            memset(cn->live + old, 0, cn->lcap - old);
        }
        if (mark_live(r, cn->live, seen, &cn->stack, &cn->scap, v, &part)) break;
        if (part.add + part.mul + part.div >= climit || sd__op_cost(&part) >= wlimit) {
            rc = 1;
            *out = part;
            break;
        }
    }
    if (rc == 0 && !r->failed && marked) {
        /* every root marked: part charged each live node once, as the
         * liveness pass of prog_analyse would (a count has no OP_CHECK) */
        *out = part;
    } else if (rc == 0) {
        if (r->failed || sd__prog_analyse(r, &cn->os, &p, out) != 0) rc = -1;
        else sd__prog_free(r->ctx, &p);
    }
    if (r->failed) rc = -1;
    if (same) *same = flat;
    return rc;
}

int sd__coords_init(sd_ctx *ctx, sd__coords *c, size_t n, sd_expr *const *q)
{
    size_t i;
    sd__memo_init(&c->map);
    c->n = n;
    c->q = q;
    for (i = 0; i < n; i++)
        if (sd__memo_put_int(ctx, &c->map, q[i], V_Q << 24 | (int)i)) return -1;
    return 0;
}

void sd__coords_free(sd_ctx *ctx, sd__coords *c) { sd__memo_free(ctx, &c->map); }

/* ---- The cheaper order, for the generator ------------------------------
 *
 * Derive counts each candidate form in both orders; the form it keeps is
 * what sd_codegen_c lowers again, in both orders, to keep the cheaper.
 * Where the count found out which order is the cheaper, it is recorded
 * here, keyed by the list of roots and the coordinates (the lowering's
 * result depends on nothing else in double with the sincos kernel: the
 * IR's nodes are numbered in the order they are made, the other symbols
 * are distinct inputs in both maps), so that the generator builds only
 * that order.  Expressions are immutable and live as long as the context,
 * so equal pointers are equal expressions.  A record is a few hundred
 * bytes of the context's arena; without them 4 of the 16 lowerings of
 * chain2-rl's header were built only to lose. */
typedef struct order_rec {
    struct order_rec *next; /* another list of the same hash */
    size_t n, nq;
    int prelower;
    sd_expr **e; /* roots[0..n), then q[0..nq) */
} order_rec;

/* The records are keyed by a hash of the lists (k1 never NULL), k2 this tag. */
static const char order_tag = 0;

static const void *order_key(size_t nq, sd_expr *const *q, size_t n, sd_expr *const *roots)
{
    uint64_t h = sd__mix64(n, nq);
    size_t i;
    for (i = 0; i < n; i++) h = sd__mix64(h, (uint64_t)(uintptr_t)roots[i]);
    for (i = 0; i < nq; i++) h = sd__mix64(h, (uint64_t)(uintptr_t)q[i]);
    return (const void *)(uintptr_t)(h | 1);
}

/* The record of these lists among those of one hash (head), or NULL */
static order_rec *order_find(order_rec *head, size_t nq, sd_expr *const *q, size_t n, sd_expr *const *roots)
{
    order_rec *r;
    for (r = head; r; r = r->next)
        if (r->n == n && r->nq == nq && (n == 0 || memcmp(r->e, roots, n * sizeof *roots) == 0) &&
            (nq == 0 || memcmp(r->e + n, q, nq * sizeof *q) == 0))
            return r;
    return NULL;
}

int sd__count_order(sd_ctx *ctx, size_t nq, sd_expr *const *q, size_t n, sd_expr *const *roots)
{
    order_rec *r;
    if (!ctx || (n && !roots) || (nq && !q)) return -1;
    r = order_find(sd__memo_get(sd__ctx_order_memo(ctx), order_key(nq, q, n, roots), &order_tag), nq, q, n,
                   roots);
    return r ? r->prelower : -1;
}

/* Out of memory (the arena, the map's growth) is the context's error, as
 * anywhere; the record is then lost, which changes no result. */
static void order_record(sd_ctx *ctx, size_t nq, sd_expr *const *q, size_t n, sd_expr *const *roots,
                         int prelower)
{
    const void *key = order_key(nq, q, n, roots);
    sd_memo *memo = sd__ctx_order_memo(ctx);
    order_rec *head = sd__memo_get(memo, key, &order_tag), *r;
    if (order_find(head, nq, q, n, roots)) return;
    r = sd__arena_alloc(ctx, sizeof *r + (n + nq) * sizeof *r->e);
    if (!r) return;
    r->e = (sd_expr **)(r + 1);
    if (n) memcpy(r->e, roots, n * sizeof *roots);
    if (nq) memcpy(r->e + n, q, nq * sizeof *q);
    r->n = n, r->nq = nq, r->prelower = prelower;
    r->next = head;
    (void)sd__memo_put(ctx, memo, key, &order_tag, r);
}

/* Both orders of lowering sd_codegen_c tries, the cheaper (by op_cost, the
 * plain order on a tie) kept.  The prelower order goes first, as it is the
 * cheaper one on most sets of roots: the plain order then stops as soon as
 * it costs more, which decides for prelower.  With a limit both stop once
 * they reach it (the result is then >= limit whichever would have been
 * kept: prelower's figure there, a lower bound). */
static sd_status count_ops(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd_memo *syms, int use_float,
                           const sd__coords *rec, size_t limit, sd_op_counts *out, int *over)
{
    counter cn;
    sd_op_counts a, b;
    int ra = 0, rb, same = 0, order = -1;
    if (!ctx) return SD_EINVAL;
    if (!out || !over || (n && !roots)) return sd_ctx_error(ctx, SD_EINVAL, "codegen: NULL argument");
    memset(out, 0, sizeof *out);
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    memset(&cn, 0, sizeof cn);
    *over = 0;
    sd__ir_init(&cn.r, ctx, syms, use_float, 0, (1 << V_NCLASS) - 1);
    cn.r.anysym = 1;
    /* order: which one the figures below show the cheaper (the plain
     * order on a tie), -1 where neither is known */
    rb = count_once(&cn, n, roots, 1, limit, HUGE_VAL, &b, &same);
    if (rb >= 0 && same) {
        /* the plain order builds the same program (sd__prelower) */
        a = b;
        ra = rb;
        if (rb == 0) order = 0;
    } else if (rb == 0) {
        /* op_costs are whole numbers: the plain order wins unless it costs
         * at least one more */
        ra = count_once(&cn, n, roots, 0, SIZE_MAX, sd__op_cost(&b) + 1, &a, NULL);
        if (ra == 1) a = b, ra = 2; /* a cannot win */
        if (ra >= 0) order = ra == 2 || sd__op_cost(&b) < sd__op_cost(&a);
    } else if (rb == 1) {
        ra = count_once(&cn, n, roots, 0, limit, HUGE_VAL, &a, NULL);
        /* b >= limit; a too, or a exact: then b (>= its partial) can only
         * win if its exact figure is below a's */
        if (ra == 0 && sd__op_cost(&b) < sd__op_cost(&a)) {
            rb = count_once(&cn, n, roots, 1, SIZE_MAX, sd__op_cost(&a), &b, NULL);
            if (rb == 1) b = a, rb = 2;
            if (rb >= 0) order = rb == 0 && sd__op_cost(&b) < sd__op_cost(&a);
        } else if (ra == 0) {
            b = a, rb = 2;
            order = 0;
        }
    }
    sd_ctx_dealloc(ctx, cn.live, cn.lcap);
    sd_ctx_dealloc(ctx, cn.stack, cn.scap * sizeof *cn.stack);
    sd_ctx_dealloc(ctx, cn.os.o, cn.os.cap * sizeof *cn.os.o);
    sd__ir_free(&cn.r);
    if (ra < 0 || rb < 0) return sd_ctx_status(ctx) ? sd_ctx_status(ctx) : SD_EINVAL;
    if (ra == 1 && rb == 1) {
        *out = b;
        *over = 1;
    } else {
        *out = sd__op_cost(&b) < sd__op_cost(&a) ? b : a;
    }
    if (rec && order >= 0) order_record(ctx, rec->n, rec->q, n, roots, order);
    return sd_ctx_status(ctx);
}

sd_status sd__count_ops_below(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd_memo *syms,
                              int use_float, size_t limit, sd_op_counts *out, int *over)
{
    return count_ops(ctx, n, roots, syms, use_float, NULL, limit, out, over);
}

sd_status sd__count_ops_coords(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd__coords *c,
                               size_t limit, sd_op_counts *out, int *over)
{
    return count_ops(ctx, n, roots, c ? &c->map : NULL, 0, c, limit, out, over);
}
