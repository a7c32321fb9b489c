/*
 * src/lower/lower.c -- expressions into the IR: products, sums, functions,
 * and the smallest-sums-first order (lower.h).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "expr/intpow.h"
#include "lower/lower.h"

sv sd__lower(ir *r, sd_expr *e);

/* The class and index of a symbol the caller declared (ir.syms). */
static int sym_code(const ir *r, sd_expr *e, int *code)
{
    return r->syms && sd__memo_get_int(r->syms, e, code);
}

/* base^k for an integer k whose magnitude has no exact literal in the
 * target precision (beyond 2^53, 2^24 in float): a product of exact
 * parts, the last one small (intpow.h).  -1 when k has an exact literal. */
static int lower_big_powi(ir *r, sd_expr *base, int64_t k)
{
    uint64_t part[SD__POW_PARTS_MAX], mag = k < 0 ? (uint64_t)0 - (uint64_t)k : (uint64_t)k;
    int i, n = sd__pow_parts(mag, r->fl, part), b, acc = -1;
    if (n < 2) return -1;
    b = sd__ir_mat(r, sd__lower(r, base));
    for (i = 0; i < n && !r->failed; i++) {
        int f;
        if (part[i] <= 64) {
            f = sd__ir_powi(r, b, (int64_t)part[i]);
        } else {
            irn x = sd__irn_make(OP_POW, b, sd__ir_mat(r, sd__sv_number(r, sd_expr_int(r->ctx, (int64_t)part[i]))));
            f = x.a >= 0 && x.b >= 0 ? sd__ir_intern(r, &x) : -1;
        }
        acc = i == 0 ? f : (f < 0 || acc < 0 ? -1 : sd__ir_bin(r, OP_MUL, acc, f));
    }
    return acc;
}

static sv lower_mul(ir *r, sd_expr *e)
{
    size_t i, np = sd_expr_npairs(e);
    sv num = sd__sv_make(-1, 0), den = sd__sv_make(-1, 0), c = sd__sv_number(r, sd_expr_coef(e));
    for (i = 0; i < np && !r->failed; i++) {
        sd_expr *x = sd_expr_pair_num(e, i), *base = sd_expr_pair_expr(e, i);
        int64_t xn = 0, xd = 0;
        sv f;
        int inv = 0;
        if (sd_expr_kind(x) == SD_NUM) sd_expr_num_value(x, &xn, &xd);
        if (xd == 1 && xn != 0 && xn >= -64 && xn <= 64) {
            sv b = sd__lower(r, base);
            int64_t k = xn < 0 ? -xn : xn;
            f = sd__sv_make(sd__ir_powi(r, b.v, k), b.neg && (k & 1));
            inv = xn < 0;
        } else if (xd == 2 && xn >= -129 && xn <= 129) {
            int64_t k = xn < 0 ? -xn : xn;
            int s = sd__ir_call(r, SD_FN_SQRT, sd__ir_mat(r, sd__lower(r, base)));
            f = sd__sv_make(sd__ir_powi(r, s, k), 0);
            inv = xn < 0;
        } else if (xd == 1 && (f.v = lower_big_powi(r, base, xn)) >= 0) {
            f.neg = 0;
            inv = xn < 0;
        } else {
            irn k = sd__irn_make(OP_POW, sd__ir_mat(r, sd__lower(r, base)), sd__ir_mat(r, sd__sv_number(r, x)));
            f = sd__sv_make(k.a >= 0 && k.b >= 0 ? sd__ir_intern(r, &k) : -1, 0);
        }
        if (inv) den = den.v < 0 ? f : sd__sv_mul(r, den, f);
        else num = num.v < 0 ? f : sd__sv_mul(r, num, f);
    }
    /* the coefficient last, so that 2*a*b and a*b share a*b */
    num = num.v < 0 ? c : sd__sv_mul(r, num, c);
    if (den.v >= 0) num = sd__sv_make(sd__ir_bin(r, OP_DIV, num.v, den.v), num.neg ^ den.neg);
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
        sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        return sd__sv_make(-1, 0);
    }
    C = mem;
    T = (int *)(C + np + 1);
    for (i = k = 0; i < np + 1 && !r->failed; i++) {
        sv t;
        sd_expr *c;
        if (i == np) {
            if (!c0 || sd_expr_is_zero(c0)) break;
            t = sd__sv_make(sd__ir_int(r, 1), 0);
            c = c0;
        } else {
            t = sd__lower(r, sd_expr_pair_expr(e, i));
            c = sd_expr_pair_num(e, i);
        }
        if (t.v < 0) break;
        if (t.neg) c = sd_expr_neg(r->ctx, c);
        if (!c) {
            sd__ir_fail(r, SD_ENOMEM, "cannot build a constant", NULL);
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
                sd__ir_fail(r, SD_EDOMAIN, "cannot fold constants", NULL);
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
    acc = r->failed ? sd__sv_make(-1, 0) : sd__lin_emit(r, T, C, k);
    sd_ctx_dealloc(r->ctx, mem, sz);
    return acc;
}

static sv lower_func(ir *r, sd_expr *e)
{
    sd_fn fn = sd_expr_fn(e);
    sv a = sd__lower(r, sd_expr_fn_arg(e));
    if (a.v < 0) return a;
    switch (fn) {
    case SD_FN_SIN:
    case SD_FN_TAN:
    case SD_FN_SIGN: return sd__sv_make(sd__ir_call(r, (int)fn, a.v), a.neg);
    case SD_FN_COS:
    case SD_FN_ABS: return sd__sv_make(sd__ir_call(r, (int)fn, a.v), 0);
    default: return sd__sv_make(sd__ir_call(r, (int)fn, sd__ir_mat(r, a)), 0);
    }
}

sv sd__lower(ir *r, sd_expr *e)
{
    int memo;
    sv res = sd__sv_make(-1, 0);
    if (r->failed) return res;
    if (!e) {
        sd__ir_fail(r, SD_EINVAL, "missing expression in the dynamics", NULL);
        return res;
    }
    if (sd__memo_get_int(&r->memo, e, &memo)) return sd__sv_make(memo >> 1, memo & 1);
    if (++r->depth > LOWER_MAX_DEPTH) {
        sd__ir_fail(r, SD_EINVAL, "expression nested too deeply for code generation", NULL);
        return res;
    }
    switch (sd_expr_kind(e)) {
    case SD_NUM:
    case SD_REAL:
    case SD_CONST: res = sd__sv_number(r, e); break;
    case SD_SYM: {
        int code;
        if (r->anysym && !sym_code(r, e, &code)) {
            if (!sd__memo_get_int(&r->extra, e, &code)) {
                code = V_P << 24 | (int)r->extra.count;
                if (sd__memo_put_int(r->ctx, &r->extra, e, code)) sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
            }
            if (!r->failed) res = sd__sv_make(sd__ir_var(r, code >> 24, code & 0xffffff), 0);
        } else if (!sym_code(r, e, &code)) {
            sd__ir_fail(r, SD_EINVAL, "codegen: symbol is not a coordinate, velocity or parameter:",
                    sd_expr_name(e));
        } else if (!(r->allowed & (1 << (code >> 24)))) {
            sd__ir_fail(r, SD_EINVAL, "codegen: unexpected symbol in this function:", sd_expr_name(e));
        } else {
            res = sd__sv_make(sd__ir_var(r, code >> 24, code & 0xffffff), 0);
        }
        break;
    }
    case SD_FUNC: res = lower_func(r, e); break;
    case SD_POW: {
        irn k = sd__irn_make(OP_POW, sd__ir_mat(r, sd__lower(r, sd_expr_pow_base(e))),
                         sd__ir_mat(r, sd__lower(r, sd_expr_pow_exp(e))));
        if (k.a >= 0 && k.b >= 0) res = sd__sv_make(sd__ir_intern(r, &k), 0);
        break;
    }
    case SD_MUL: res = lower_mul(r, e); break;
    case SD_ADD: res = lower_add(r, e); break;
    }
    r->depth--;
    if (res.v < 0 || r->failed) return sd__sv_make(-1, 0);
    if (sd__memo_put_int(r->ctx, &r->memo, e, res.v * 2 + res.neg))
        sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    return res;
}

sv sd__lower_or_zero(ir *r, sd_expr *e)
{
    if (!e) return sd__sv_make(sd__ir_int(r, 0), 0);
    if (r->collect) {
        rootlist *rs = r->collect;
        if (rs->n == rs->cap) {
            size_t nc = rs->cap ? rs->cap * 2 : 64;
            sd_expr **ne = sd_ctx_realloc(r->ctx, rs->e, rs->cap * sizeof *ne, nc * sizeof *ne);
            if (!ne) {
                sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
                return sd__sv_make(-1, 0);
            }
            rs->e = ne;
            rs->cap = nc;
        }
        rs->e[rs->n++] = e;
        return sd__sv_make(sd__ir_var(r, V_QDD, 0), 0);
    }
    return sd__lower(r, e);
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
void sd__prelower(ir *r, const rootlist *rs)
{
    sd_memo seen;
    sd_expr **stack = NULL;
    sumref *sums = NULL;
    size_t sp = 0, scap = 0, ns = 0, ncap = 0, i;
    memset(&seen, 0, sizeof seen);
    for (i = 0; i < rs->n && !r->failed; i++) {
        int dummy;
        if (!rs->e[i] || sd__memo_get_int(&seen, rs->e[i], &dummy)) continue;
        if (sd__memo_put_int(r->ctx, &seen, rs->e[i], 0)) break;
        /* explicit stack: no recursion on user-controlled depth */
        if (sp == scap) {
            size_t nc = scap ? scap * 2 : 256;
            if (sd__ir_grow(r, (void **)&stack, &scap, sizeof *stack, nc)) break;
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
                    if (sd__ir_grow(r, (void **)&sums, &ncap, sizeof *sums, nc)) break;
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
                if (!k || sd__memo_get_int(&seen, k, &dummy)) continue;
                if (sd__memo_put_int(r->ctx, &seen, k, 0)) {
                    sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
                    break;
                }
                if (sp == scap && sd__ir_grow(r, (void **)&stack, &scap, sizeof *stack, scap * 2)) break;
                stack[sp++] = k;
            }
        }
    }
    if (sums && !r->failed) {
        qsort(sums, ns, sizeof *sums, sumref_cmp);
        for (i = 0; i < ns && !r->failed; i++) sd__lower(r, sums[i].e);
    }
    sd_ctx_dealloc(r->ctx, stack, scap * sizeof *stack);
    sd_ctx_dealloc(r->ctx, sums, ncap * sizeof *sums);
    sd__memo_free(r->ctx, &seen);
}

