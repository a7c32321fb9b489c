/*
 * src/lower/ir.c -- the IR: hash-consed nodes, constant folding and signed
 * values (lower.h).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "expr/numfmt.h"
#include "lower/lower.h"

int sd__ir_fail(ir *r, sd_status st, const char *msg, const char *arg)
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

static void lin_free(ir *r)
{
    sd_ctx_dealloc(r->ctx, r->lr, r->lrcap * sizeof *r->lr);
    sd_ctx_dealloc(r->ctx, r->lt, r->lpcap * sizeof *r->lt);
    sd_ctx_dealloc(r->ctx, r->lc, r->lccap * sizeof *r->lc);
    sd_ctx_dealloc(r->ctx, r->ld, r->ldcap * sizeof *r->ld);
    sd_ctx_dealloc(r->ctx, r->lhead, r->lheadcap * sizeof *r->lhead);
    sd_ctx_dealloc(r->ctx, r->lcnt, r->lcntcap * sizeof *r->lcnt);
    r->lcnt = NULL;
    r->lcntcap = 0;
    sd_ctx_dealloc(r->ctx, r->lent, r->lentcap * sizeof *r->lent);
    r->lr = NULL;
    r->lt = NULL;
    r->lc = NULL;
    r->ld = NULL;
    r->lhead = NULL;
    r->lent = NULL;
    r->lrn = r->lrcap = r->lpn = r->lpcap = r->ldcap = r->lheadcap = r->lentn = r->lentcap = 0;
    r->lccap = 0;
}

void sd__ir_init(ir *r, sd_ctx *ctx, const sd_memo *syms, int fl, int libm_trig, int allowed)
{
    memset(r, 0, sizeof *r);
    r->ctx = ctx;
    r->syms = syms;
    r->fl = fl;
    r->libm_trig = libm_trig;
    r->allowed = allowed;
    r->one = sd_expr_int(ctx, 1);
    r->mone = sd_expr_int(ctx, -1);
}

void sd__ir_free(ir *r)
{
    sd_ctx_dealloc(r->ctx, r->nd, r->cap * sizeof *r->nd);
    sd_ctx_dealloc(r->ctx, r->ht, r->hcap * sizeof *r->ht);
    sd__memo_free(r->ctx, &r->memo);
    sd__memo_free(r->ctx, &r->cmemo);
    sd__memo_free(r->ctx, &r->extra);
    sd_ctx_dealloc(r->ctx, r->mv, r->mvcap * sizeof *r->mv);
    r->mv = NULL;
    r->mvn = r->mvcap = 0;
    lin_free(r);
    r->nd = NULL;
    r->ht = NULL;
    r->cap = r->hcap = r->n = 0;
}

void sd__ir_reset(ir *r)
{
    /* a table nothing was put into since it was last cleared is clear
     * (the hash table holds only interned nodes, the memo has no delete,
     * the chains' heads and counts change only with an entry) */
    if (r->ht && r->n) memset(r->ht, 0, r->hcap * sizeof *r->ht);
    if (r->memo.count) sd__memo_clear(&r->memo);
    if (r->lhead && r->lentn) memset(r->lhead, 0xff, r->lheadcap * sizeof *r->lhead);
    if (r->lcnt && r->lentn) memset(r->lcnt, 0, r->lcntcap * sizeof *r->lcnt);
    r->n = 0;
    r->depth = 0;
    r->collect = NULL;
    r->mvn = 0;
    r->lrn = r->lpn = r->lentn = 0;
}

/* Room for want nodes in r->nd and its hash table, by doubling (the
 * sizes do not change what the table finds).  Out of line: most interns
 * find both with room, and a call here inline would only cost the fast path
 * its registers.  -1 (r failed) on out of memory. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
int sd__ir_reserve(ir *r, size_t want)
{
    size_t i;
    if (r->failed) return -1;
    if (want > r->cap) {
        size_t ncap = r->cap ? r->cap * 2 : 64;
        irn *nd;
        while (ncap < want) ncap *= 2;
        nd = sd_ctx_realloc(r->ctx, r->nd, r->cap * sizeof *nd, ncap * sizeof *nd);
        if (!nd) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        r->nd = nd;
        r->cap = ncap;
    }
    if (want * 2 > r->hcap) {
        size_t ncap = r->hcap ? r->hcap * 2 : 128, j;
        int *ht;
        while (ncap < want * 2) ncap *= 2;
        ht = sd_ctx_alloc(r->ctx, ncap * sizeof *ht);
        if (!ht) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        memset(ht, 0, ncap * sizeof *ht);
        for (j = 0; j < r->n; j++) {
            for (i = sd__irn_hash(&r->nd[j]) & (ncap - 1); ht[i]; i = (i + 1) & (ncap - 1)) {
            }
            ht[i] = (int)j + 1;
        }
        sd_ctx_dealloc(r->ctx, r->ht, r->hcap * sizeof *r->ht);
        r->ht = ht;
        r->hcap = ncap;
    }
    return 0;
}

int sd__ir_num(ir *r, sd_expr *num)
{
    irn k = sd__irn_make(OP_NUM, -1, -1);
    if (!num) return sd__ir_fail(r, sd_ctx_status(r->ctx) ? sd_ctx_status(r->ctx) : SD_ENOMEM,
                             "cannot build a constant", NULL);
    /* a float literal beyond FLT_MAX is inf in the compiled header */
    if (r->fl && fabs(sd_expr_number_to_double(num)) > FLT_MAX) {
        char v[SD__FMT_DOUBLE_MAX], msg[160];
        snprintf(msg, sizeof msg, "the constant %s is outside " FLOAT_RANGE,
                 sd__fmt_double(v, sd_expr_number_to_double(num), 0));
        return sd__ir_fail(r, SD_EINVAL, msg, NULL);
    }
    k.num = num;
    return sd__ir_intern(r, &k);
}

int sd__ir_int(ir *r, int64_t v) { return sd__ir_num(r, sd_expr_int(r->ctx, v)); }

int sd__ir_var(ir *r, int vc, int vi)
{
    irn k = sd__irn_make(OP_VAR, -1, -1);
    k.vc = vc;
    k.vi = vi;
    return sd__ir_intern(r, &k);
}

static int fold(ir *r, int op, int a, int b)
{
    sd_expr *x = sd__ir_lit(r, a), *y = b >= 0 ? sd__ir_lit(r, b) : NULL, *z = NULL;
    switch (op) {
    case OP_ADD: z = sd_expr_add(r->ctx, x, y); break;
    case OP_SUB: z = sd_expr_sub(r->ctx, x, y); break;
    case OP_MUL: z = sd_expr_mul(r->ctx, x, y); break;
    case OP_DIV: z = sd_expr_div(r->ctx, x, y); break;
    case OP_NEG: z = sd_expr_neg(r->ctx, x); break;
    default: break;
    }
    if (!z) return sd__ir_fail(r, SD_ENOMEM, "cannot fold constants", NULL);
    /* pi/2 and the like are no number: computed at run time */
    if (!sd_expr_is_number(z)) return -2;
    return sd__ir_num(r, z);
}

int sd__ir_neg(ir *r, int a)
{
    irn k;
    if (a < 0) return -1;
    if (sd__ir_lit(r, a)) {
        int f = fold(r, OP_NEG, a, -1);
        if (f != -2) return f;
    }
    if (r->nd[a].op == OP_NEG) return r->nd[a].a;
    k = sd__irn_make(OP_NEG, a, -1);
    return sd__ir_intern(r, &k);
}

int sd__ir_bin_rules(ir *r, int op, int a, int b)
{
    if (sd__ir_lit(r, a) && sd__ir_lit(r, b) && !(op == OP_DIV && sd_expr_is_zero(sd__ir_lit(r, b)))) {
        int f = fold(r, op, a, b);
        if (f != -2) return f;
    }
    switch (op) {
    case OP_ADD:
        if (sd__ir_lit_is(r, a, 0)) return b;
        if (sd__ir_lit_is(r, b, 0)) return a;
        break;
    case OP_SUB:
        if (sd__ir_lit_is(r, b, 0)) return a;
        if (sd__ir_lit_is(r, a, 0)) return sd__ir_neg(r, b);
        if (a == b) return sd__ir_int(r, 0);
        break;
    case OP_MUL:
        if (sd__ir_lit_is(r, a, 0) || sd__ir_lit_is(r, b, 0)) return sd__ir_int(r, 0);
        if (sd__ir_lit_is(r, a, 1)) return b;
        if (sd__ir_lit_is(r, b, 1)) return a;
        if (sd__ir_lit_is(r, a, -1)) return sd__ir_neg(r, b);
        if (sd__ir_lit_is(r, b, -1)) return sd__ir_neg(r, a);
        break;
    case OP_DIV:
        if (sd__ir_lit_is(r, b, 1)) return a;
        if (sd__ir_lit_is(r, b, -1)) return sd__ir_neg(r, a);
        if (sd__ir_lit_is(r, a, 0)) return sd__ir_int(r, 0);
        break;
    default: break;
    }
    return sd__ir_bin_build(r, op, a, b);
}

int sd__ir_call(ir *r, int fn, int a)
{
    irn k;
    if (a < 0) return -1;
    k = sd__irn_make(OP_CALL, a, -1);
    k.fn = fn;
    return sd__ir_intern(r, &k);
}

int sd__ir_check(ir *r, int a, int tol)
{
    irn k;
    if (a < 0 || tol < 0) return -1;
    k = sd__irn_make(OP_CHECK, a, tol);
    return sd__ir_intern(r, &k);
}

int sd__ir_mat(ir *r, sv x)
{
    if (x.v < 0) return -1;
    return x.neg ? sd__ir_neg(r, x.v) : x.v;
}

/* x^k by repeated squaring (k >= 1) */
int sd__ir_powi(ir *r, int x, int64_t k)
{
    int h;
    if (x < 0) return -1;
    if (k == 1) return x;
    h = sd__ir_powi(r, x, k / 2);
    h = sd__ir_bin(r, OP_MUL, h, h);
    return (k & 1) ? sd__ir_bin(r, OP_MUL, h, x) : h;
}

/* a signed number leaf */
sv sd__sv_number(ir *r, sd_expr *e)
{
    if (sd_expr_is_negative_number(e)) return sd__sv_make(sd__ir_num(r, sd_expr_neg(r->ctx, e)), 1);
    return sd__sv_make(sd__ir_num(r, e), 0);
}


size_t sd__ir_cap_pow2(size_t want, size_t elsz)
{
    size_t bytes = 1024;
    while (bytes < want * elsz) bytes *= 2;
    return bytes / elsz;
}

/* *p grows from *cap to ncap elements; *cap follows what is allocated */
int sd__ir_grow(ir *r, void **p, size_t *cap, size_t elsz, size_t ncap)
{
    void *q;
    if (*cap >= ncap) return 0;
    q = sd_ctx_realloc(r->ctx, *p, *cap * elsz, ncap * elsz);
    if (!q) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    *p = q;
    *cap = ncap;
    return 0;
}

