/*
 * src/lower/lower.c -- expressions into the IR: products, sums, functions,
 * and the smallest-sums-first order (lower.h).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "expr/intpow.h"
#include "expr/workform.h"
#include "lower/lower.h"

sv sd__lower(ir *r, sd_expr *e);
/* e (not NULL) lowered, the memo having just missed it; has_sym: is_const
 * has just found a symbol in it.  Lowering asks both per factor of every
 * product, so neither question is asked twice. */
static sv lower_new(ir *r, sd_expr *e, int has_sym);

/* sd__lower of an e that is_const has just found a symbol in */
static sv lower_sym(ir *r, sd_expr *e)
{
    int memo;
    if (r->failed) return sd__sv_make(-1, 0);
    if (sd__memo_get_int(&r->memo, e, &memo)) return sd__sv_make(memo >> 1, memo & 1);
    return lower_new(r, e, 1);
}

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

/* ---- constants ---------------------------------------------------------
 *
 * A subexpression without symbols (sin(244183/100000), 2^(1/2), the
 * constant factors of a product) is folded here into one literal, not in
 * the core: the core keeps functions of exact numbers exact (2^(1/2) stays
 * a power, sin(1/2) a sine, expr_internal.h) so that its normal form can
 * still apply identities to them, while the generated code only needs their
 * value.  Each folded constant is computed in long double and rounded to
 * double once, so it is correctly rounded but for the rare value within a
 * long double's precision of a tie.  Exact coefficients stay exact NUMs
 * where no inexact constant multiplies them. */

/* 1 if e contains no symbol.  Memoised for non-leaves: lowering asks about
 * every factor of every product. */
static int is_const(ir *r, sd_expr *e, int depth)
{
    int memo, c = 1;
    size_t i, np;
    switch (sd_expr_kind(e)) {
    case SD_NUM:
    case SD_REAL:
    case SD_CONST: return 1;
    case SD_SYM: return 0;
    default: break;
    }
    /* what the walk below would find (its depth bound says 0 too) */
    if (sd__expr_has_symbol(e)) return 0;
    if (sd__memo_get_int(&r->cmemo, e, &memo)) return memo;
    if (depth > LOWER_MAX_DEPTH) return 0;
    if (sd_expr_kind(e) == SD_FUNC) {
        c = is_const(r, sd_expr_fn_arg(e), depth + 1);
    } else if (sd_expr_kind(e) == SD_POW) {
        c = is_const(r, sd_expr_pow_base(e), depth + 1) && is_const(r, sd_expr_pow_exp(e), depth + 1);
    } else {
        np = sd_expr_npairs(e);
        for (i = 0; i < np && c; i++) c = is_const(r, sd_expr_pair_expr(e, i), depth + 1);
    }
    if (sd__memo_put_int(r->ctx, &r->cmemo, e, c)) sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    return c;
}

/* is_const of e, of kind k: leaves and the compounds with a symbol (most
 * factors) without a call */
static inline int is_const_k(ir *r, sd_expr *e, sd_kind k)
{
    if (k <= SD_CONST) return 1;
    if (k == SD_SYM || sd__expr_has_symbol(e)) return 0;
    return is_const(r, e, 0);
}

static long double const_ld(sd_expr *e);

/* The products of at least MULVARS_MIN factors are remembered: again in
 * a later sum they cost one lookup, where a shorter one costs about as
 * much as the lookup and entry would (by the instructions of the planar
 * chains' counts). */
#define MULVARS_MIN 3

/* The second key of the memo's entries for lower_mul_vars. */
static const char mulvars_tag = 0;

/* x^k with the small integer exponents by multiplication, as the
 * generated code would compute them */
static long double pow_ld(long double x, sd_expr *k)
{
    int64_t kn = 0, kd = 0;
    if (sd_expr_kind(k) == SD_NUM) sd_expr_num_value(k, &kn, &kd);
    if (kd == 1 && kn >= -64 && kn <= 64) {
        long double y = 1;
        for (int64_t i = 0; i < (kn < 0 ? -kn : kn); i++) y *= x;
        return kn < 0 ? 1 / y : y;
    }
    if (kd == 2 && kn == 1) return sqrtl(x);
    return powl(x, const_ld(k));
}

/* The value of a constant expression (is_const) in long double. */
static long double const_ld(sd_expr *e)
{
    long double v;
    size_t i, np;
    switch (sd_expr_kind(e)) {
    case SD_NUM: {
        int64_t nu, de;
        sd_expr_num_value(e, &nu, &de);
        return (long double)nu / (long double)de;
    }
    case SD_CONST: return 3.14159265358979323846264338327950288L; /* pi, the only one */
    case SD_FUNC:
        v = const_ld(sd_expr_fn_arg(e));
        switch (sd_expr_fn(e)) {
        case SD_FN_SIN: return sinl(v);
        case SD_FN_COS: return cosl(v);
        case SD_FN_TAN: return tanl(v);
        case SD_FN_EXP: return expl(v);
        case SD_FN_LOG: return logl(v);
        case SD_FN_SQRT: return sqrtl(v);
        case SD_FN_ABS: return fabsl(v);
        case SD_FN_SIGN: return (long double)((v > 0) - (v < 0));
        default: return NAN;
        }
    case SD_POW: return powl(const_ld(sd_expr_pow_base(e)), const_ld(sd_expr_pow_exp(e)));
    case SD_MUL:
    case SD_ADD:
        np = sd_expr_npairs(e);
        v = const_ld(sd_expr_coef(e));
        for (i = 0; i < np; i++) {
            sd_expr *a = sd_expr_pair_expr(e, i), *c = sd_expr_pair_num(e, i);
            if (sd_expr_kind(e) == SD_MUL) v *= pow_ld(const_ld(a), c);
            else v += const_ld(c) * const_ld(a);
        }
        return v;
    default: return (long double)sd_expr_number_to_double(e);
    }
}

/* A coefficient being folded: exact (e, a NUM or REAL node) until an
 * inexact constant joins it, then its long double value v. */
typedef struct cnum {
    sd_expr *e;
    long double v;
} cnum;

static cnum cnum_exact(sd_expr *e)
{
    cnum c;
    c.e = e;
    c.v = 0;
    return c;
}

static cnum cnum_value(long double v)
{
    cnum c;
    c.e = NULL;
    c.v = v;
    return c;
}

static long double cnum_ld(const cnum *c) { return c->e ? const_ld(c->e) : c->v; }

static cnum cnum_add(ir *r, cnum x, cnum y)
{
    if (x.e && y.e) return cnum_exact(sd_expr_add(r->ctx, x.e, y.e));
    return cnum_value(cnum_ld(&x) + cnum_ld(&y));
}

static cnum cnum_neg(ir *r, cnum x)
{
    return x.e ? cnum_exact(sd_expr_neg(r->ctx, x.e)) : cnum_value(-x.v);
}

static int cnum_is_zero(const cnum *c) { return c->e ? sd_expr_is_zero(c->e) : c->v == 0; }

/* The number node of c (NULL when it cannot be built: r failed). */
static sd_expr *cnum_expr(ir *r, const cnum *c)
{
    sd_expr *e = c->e ? c->e : sd_expr_real(r->ctx, (double)c->v);
    if (!e) sd__ir_fail(r, SD_EDOMAIN, "cannot fold constants", NULL);
    return e;
}

/* The factors of product e that contain symbols, lowered and multiplied in
 * their canonical order: those with positive exponents (returned, -1 when
 * there are none) and those with negative ones (*den, -1 when none); the
 * coefficient and the constant factors are folded into *k. */
static sv lower_mul_vars(ir *r, sd_expr *e, cnum *k, sv *den_out)
{
    size_t i, np;
    sv num = sd__sv_make(-1, 0), den = sd__sv_make(-1, 0);
    long double kv = 1;
    int folded = 0;
    void *done;
    np = sd_expr_npairs(e);
    done = np >= MULVARS_MIN ? sd__memo_get(&r->memo, e, &mulvars_tag) : NULL;
    if (done) {
        /* lowered before: the same calls again would only find the nodes
         * they made (the IR only grows) and fold the same constants */
        const mulvars *m = &r->mv[(uintptr_t)done - 1];
        *k = m->ke ? cnum_exact(m->ke) : cnum_value(m->kv);
        *den_out = m->den;
        return m->num;
    }
    for (i = 0; i < np && !r->failed; i++) {
        sd_expr *x = sd_expr_pair_num(e, i), *base = sd_expr_pair_expr(e, i);
        sd_kind bk = sd_expr_kind(base);
        int64_t xn = 0, xd = 0;
        sv f, known = sd__sv_make(-1, 0);
        int inv = 0, memo;
        /* a symbol or compound lowered before has symbols (sd__lower
         * memoises no constant): its value, without asking is_const first */
        if (bk >= SD_SYM && sd__memo_get_int(&r->memo, base, &memo))
            known = sd__sv_make(memo >> 1, memo & 1);
        if (known.v < 0 && is_const_k(r, base, bk)) {
            kv *= pow_ld(const_ld(base), x);
            folded = 1;
            continue;
        }
        if (sd_expr_kind(x) == SD_NUM) sd_expr_num_value(x, &xn, &xd);
        /* the memo has missed the base already */
        if (known.v < 0) known = lower_new(r, base, 1);
        if (xd == 1 && xn != 0 && xn >= -64 && xn <= 64) {
            sv b = known;
            int64_t kk = xn < 0 ? -xn : xn;
            /* a square (most powers) inline: what sd__ir_powi builds for it */
            f = sd__sv_make(kk == 1 ? b.v : kk == 2 ? sd__ir_bin(r, OP_MUL, b.v, b.v) : sd__ir_powi(r, b.v, kk),
                            b.neg && (kk & 1));
            inv = xn < 0;
        } else if (xd == 2 && xn >= -129 && xn <= 129) {
            int64_t kk = xn < 0 ? -xn : xn;
            int s = sd__ir_call(r, SD_FN_SQRT, sd__ir_mat(r, known));
            f = sd__sv_make(sd__ir_powi(r, s, kk), 0);
            inv = xn < 0;
        } else if (xd == 1 && (f.v = lower_big_powi(r, base, xn)) >= 0) {
            f.neg = 0;
            inv = xn < 0;
        } else {
            irn kn = sd__irn_make(OP_POW, sd__ir_mat(r, known), sd__ir_mat(r, sd__sv_number(r, x)));
            f = sd__sv_make(kn.a >= 0 && kn.b >= 0 ? sd__ir_intern(r, &kn) : -1, 0);
        }
        if (inv) den = den.v < 0 ? f : sd__sv_mul(r, den, f);
        else num = num.v < 0 ? f : sd__sv_mul(r, num, f);
    }
    *k = folded ? cnum_value(const_ld(sd_expr_coef(e)) * kv) : cnum_exact(sd_expr_coef(e));
    *den_out = den;
    if (np >= MULVARS_MIN && !r->failed &&
        (r->mvn < r->mvcap || !sd__ir_grow(r, (void **)&r->mv, &r->mvcap, sizeof *r->mv,
                                           r->mvcap ? 2 * r->mvcap : sd__ir_cap_pow2(16, sizeof *r->mv)))) {
        mulvars *m = &r->mv[r->mvn];
        m->num = num;
        m->den = den;
        m->ke = k->e;
        m->kv = k->v;
        if (sd__memo_put(r->ctx, &r->memo, e, &mulvars_tag, (void *)(uintptr_t)(r->mvn + 1)))
            sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        else
            r->mvn++;
    }
    return num;
}

/* num / den, either of them missing (-1): the numerator 1 */
static sv sv_quotient(ir *r, sv num, sv den)
{
    if (den.v < 0) return num;
    if (num.v < 0) num = sd__sv_make(sd__ir_int(r, 1), 0);
    return sd__sv_make(sd__ir_bin(r, OP_DIV, num.v, den.v), num.neg ^ den.neg);
}

static sv lower_mul(ir *r, sd_expr *e)
{
    cnum k;
    sv den, num = lower_mul_vars(r, e, &k, &den), c;
    sd_expr *ke = r->failed ? NULL : cnum_expr(r, &k);
    if (!ke) return sd__sv_make(-1, 0);
    c = sd__sv_number(r, ke);
    /* the coefficient last, so that 2*a*b and a*b share a*b */
    num = num.v < 0 ? c : sd__sv_mul(r, num, c);
    return sv_quotient(r, num, den);
}

/* The sums of up to this many terms lower_add keeps its tables for on
 * the stack (about 1 KB). */
#define ADD_SMALL 24

/* A sum: every term split into its coefficient (the pair's number times
 * the constant factors of a product) and the node of its symbolic factors;
 * terms over the same node merge, constant terms join the constant. */
static sv lower_add(ir *r, sd_expr *e)
{
    size_t i, j, k, np = sd_expr_npairs(e), sz = (np + 1) * (sizeof(int) + sizeof(cnum));
    cnum *C, c0 = cnum_exact(sd_expr_coef(e));
    int *T;
    sv acc = sd__sv_make(-1, 0);
    sd_expr **Ce;
    /* most sums are short: their tables on the stack, not an allocation
     * per sum (cnum first: the widest alignment) */
    cnum small[ADD_SMALL + 1 + (ADD_SMALL + 1) * (sizeof(int) + sizeof(sd_expr *)) / sizeof(cnum) + 1];
    void *mem = np <= ADD_SMALL ? (void *)small : sd_ctx_alloc(r->ctx, sz + (np + 1) * sizeof(sd_expr *));
    if (!mem) {
        sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        return acc;
    }
    /* widest alignment first: the long doubles, the pointers, the ints */
    C = mem;
    Ce = (sd_expr **)(C + np + 1);
    T = (int *)(Ce + np + 1);
    for (i = k = 0; i < np && !r->failed; i++) {
        sd_expr *a = sd_expr_pair_expr(e, i);
        cnum c = cnum_exact(sd_expr_pair_num(e, i)), ka;
        sd_kind ak = sd_expr_kind(a);
        sv t;
        if (is_const_k(r, a, ak)) {
            c0 = cnum_add(r, c0, cnum_value(cnum_ld(&c) * const_ld(a)));
            continue;
        }
        if (ak == SD_MUL) {
            sv den;
            t = lower_mul_vars(r, a, &ka, &den);
            t = sv_quotient(r, t, den);
            if (!ka.e || !sd_expr_is_rational(ka.e, 1, 1))
                c = ka.e && c.e ? cnum_exact(sd_expr_mul(r->ctx, c.e, ka.e)) : cnum_value(cnum_ld(&c) * cnum_ld(&ka));
        } else {
            t = lower_sym(r, a);
        }
        if (t.v < 0) break;
        if (t.neg) c = cnum_neg(r, c);
        if (c.e == NULL && c.v != c.v) {
            sd__ir_fail(r, SD_EDOMAIN, "cannot fold constants", NULL);
            break;
        }
        /* sorted by node, equal nodes merged (insertion: sums are short) */
        for (j = k; j > 0 && T[j - 1] > t.v; j--) {
            T[j] = T[j - 1];
            C[j] = C[j - 1];
        }
        if (j > 0 && T[j - 1] == t.v) {
            size_t m;
            C[j - 1] = cnum_add(r, C[j - 1], c);
            for (m = j; m < k; m++) {
                T[m] = T[m + 1];
                C[m] = C[m + 1];
            }
            if (cnum_is_zero(&C[j - 1])) {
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
    /* the constant term last, as the literal 1's coefficient */
    if (!r->failed && !cnum_is_zero(&c0)) {
        int one = sd__ir_int(r, 1);
        for (j = 0; j < k && T[j] != one; j++) {
        }
        if (j < k) {
            C[j] = cnum_add(r, C[j], c0);
        } else {
            for (j = k; j > 0 && T[j - 1] > one; j--) {
                T[j] = T[j - 1];
                C[j] = C[j - 1];
            }
            T[j] = one;
            C[j] = c0;
            k++;
        }
    }
    for (i = j = 0; i < k && !r->failed; i++) {
        if (cnum_is_zero(&C[i])) continue;
        if (!(Ce[j] = cnum_expr(r, &C[i]))) break;
        T[j++] = T[i];
    }
    if (!r->failed) acc = sd__lin_emit(r, T, Ce, j);
    if (mem != (void *)small) sd_ctx_dealloc(r->ctx, mem, sz + (np + 1) * sizeof(sd_expr *));
    return acc;
}

/* sin(k q + c) and cos(k q + c) for a coordinate q, k = +-1 and a number c
 * (a joint's angle offset) by the addition theorem from the kernel's sin q
 * and cos q, with sin c and cos c folded: 3 operations each instead of a
 * math call per function, since the kernel takes q itself (count.c).  -1
 * where e is not of that form or the header calls libm. */
static int lower_trig_offset(ir *r, sd_expr *e)
{
    sd_fn fn = sd_expr_fn(e);
    sd_expr *arg = sd_expr_fn_arg(e), *k, *c;
    int code, s, co, x;
    int64_t nu, de;
    long double v, A, B;
    if (r->libm_trig || (fn != SD_FN_SIN && fn != SD_FN_COS) || sd_expr_kind(arg) != SD_ADD ||
        sd_expr_npairs(arg) != 1)
        return -1;
    k = sd_expr_pair_num(arg, 0), c = sd_expr_coef(arg);
    if (sd_expr_kind(c) != SD_NUM && sd_expr_kind(c) != SD_REAL) return -1;
    if (sd_expr_kind(sd_expr_pair_expr(arg, 0)) != SD_SYM || !sym_code(r, sd_expr_pair_expr(arg, 0), &code) ||
        code >> 24 != V_Q || !(r->allowed & (1 << V_Q)))
        return -1;
    if (sd_expr_kind(k) != SD_NUM) return -1;
    sd_expr_num_value(k, &nu, &de);
    if (de != 1 || (nu != 1 && nu != -1)) return -1;
    v = const_ld(c);
    /* sin(a + c) = sin a cos c + cos a sin c, cos(a + c) = cos a cos c - sin a sin c, sin(-q) = -sin q */
    A = fn == SD_FN_SIN ? cosl(v) : -sinl(v);
    B = fn == SD_FN_SIN ? sinl(v) : cosl(v);
    if (nu < 0) A = -A;
    x = sd__ir_var(r, V_Q, code & 0xffffff);
    s = sd__ir_bin(r, OP_MUL, sd__ir_mat(r, sd__sv_number(r, sd_expr_real(r->ctx, (double)A))),
                   sd__ir_call(r, SD_FN_SIN, x));
    co = sd__ir_bin(r, OP_MUL, sd__ir_mat(r, sd__sv_number(r, sd_expr_real(r->ctx, (double)B))),
                    sd__ir_call(r, SD_FN_COS, x));
    return sd__ir_bin(r, OP_ADD, s, co);
}

static sv lower_func(ir *r, sd_expr *e)
{
    sd_fn fn = sd_expr_fn(e);
    int t = lower_trig_offset(r, e);
    sv a;
    if (t >= 0) return sd__sv_make(t, 0);
    a = sd__lower(r, sd_expr_fn_arg(e));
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
    if (r->failed) return sd__sv_make(-1, 0);
    if (!e) {
        sd__ir_fail(r, SD_EINVAL, "missing expression in the dynamics", NULL);
        return sd__sv_make(-1, 0);
    }
    if (sd__memo_get_int(&r->memo, e, &memo)) return sd__sv_make(memo >> 1, memo & 1);
    return lower_new(r, e, 0);
}

static sv lower_new(ir *r, sd_expr *e, int has_sym)
{
    sd_kind kind = sd_expr_kind(e);
    sv res = sd__sv_make(-1, 0);
    if (r->failed) return res;
    if (++r->depth > LOWER_MAX_DEPTH) {
        sd__ir_fail(r, SD_EINVAL, "expression nested too deeply for code generation", NULL);
        return res;
    }
    if (!has_sym && kind > SD_SYM && is_const_k(r, e, kind)) {
        cnum c = cnum_value(const_ld(e));
        sd_expr *k = cnum_expr(r, &c);
        if (k) res = sd__sv_number(r, k);
        r->depth--;
        return res;
    }
    switch (kind) {
    case SD_NUM:
    case SD_REAL:
    case SD_CONST: res = sd__sv_number(r, e); break;
    case SD_SYM: {
        int code, declared = sym_code(r, e, &code);
        if (r->anysym && !declared) {
            if (!sd__memo_get_int(&r->extra, e, &code)) {
                /* past the indices of syms' parameters, so that no two symbols share one */
                code = V_P << 24 | (int)((r->syms ? r->syms->count : 0) + r->extra.count);
                if (sd__memo_put_int(r->ctx, &r->extra, e, code)) sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
            }
            if (!r->failed) res = sd__sv_make(sd__ir_var(r, code >> 24, code & 0xffffff), 0);
        } else if (!declared) {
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

/* up to this many sums sorted by insertion */
#define PRELOWER_SORT_SMALL 16
/* the entries of prelower's stack and list of sums on the C stack */
#define PRELOWER_SMALL 64

/* *p, of *cap elements of elsz bytes, doubled; while it is still the
 * caller's buffer on the C stack (local) it moves to the heap */
static int grow_from(ir *r, void **p, size_t *cap, size_t elsz, void *local)
{
    void *q;
    if (*p != local) return sd__ir_grow(r, p, cap, elsz, *cap * 2);
    q = sd_ctx_alloc(r->ctx, *cap * 2 * elsz);
    if (!q) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    memcpy(q, local, *cap * elsz);
    *p = q;
    *cap *= 2;
    return 0;
}

static int sumref_cmp(const void *a, const void *b)
{
    const sumref *x = a, *y = b;
    if (x->size != y->size) return x->size < y->size ? -1 : 1;
    return x->order < y->order ? -1 : x->order > y->order;
}

/* Lowers the sums reachable from the roots smallest first (then in the
 * order of a depth-first walk), so a larger sum finds its smaller subsets
 * already computed and reuses them. */
int sd__prelower(ir *r, const rootlist *rs)
{
    /* the walk's stack and the sums met start on the C stack: a count's
     * roots need a few dozen entries, and two allocations per count cost
     * more than the walk of its small sets of roots */
    sd_expr *stack_small[PRELOWER_SMALL], **stack = stack_small;
    sumref sums_small[PRELOWER_SMALL], *sums = sums_small;
    sd_memo seen;
    size_t sp = 0, scap = PRELOWER_SMALL, ns = 0, ncap = PRELOWER_SMALL, i;
    int flat = 1;
    memset(&seen, 0, sizeof seen);
    for (i = 0; i < rs->n && !r->failed; i++) {
        size_t had = seen.count;
        if (!rs->e[i]) continue;
        /* one probe for "met before?" and "now met": a key already there
         * leaves the count as it was */
        if (sd__memo_put_int(r->ctx, &seen, rs->e[i], 0)) break;
        if (seen.count == had) continue;
        /* explicit stack: no recursion on user-controlled depth */
        if (sp == scap && grow_from(r, (void **)&stack, &scap, sizeof *stack, stack_small)) break;
        stack[sp++] = rs->e[i];
        while (sp && !r->failed) {
            sd_expr *e = stack[--sp], *kids[2];
            size_t nk = 0, np = 0, j;
            sd_kind kd = sd_expr_kind(e);
            if (kd == SD_ADD || kd == SD_MUL) np = sd_expr_npairs(e);
            if (kd == SD_ADD) {
                if (ns == ncap && grow_from(r, (void **)&sums, &ncap, sizeof *sums, sums_small)) break;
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
                sd_kind kk = sd_expr_kind(k);
                /* a leaf holds no sum: not worth a slot of seen */
                if (!k || kk <= SD_SYM) continue;
                had = seen.count;
                if (sd__memo_put_int(r->ctx, &seen, k, 0)) {
                    sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
                    break;
                }
                if (seen.count == had) continue;
                if (kk == SD_ADD) flat = 0;
                if (sp == scap && grow_from(r, (void **)&stack, &scap, sizeof *stack, stack_small)) break;
                stack[sp++] = k;
            }
        }
    }
    /* the tables for what the lowering will build, sized once: on the
     * planar chains (N = 2 to 5) the memo held 0.6 to 1.3 entries per
     * compound the walk met and the program 1.4 to 3.6 nodes, so these
     * sizes are what the tables would have grown to, without the rehashes
     * on the way (sizes change no lookup's result) */
    if (!r->failed && (sd__memo_reserve(r->ctx, &r->memo, r->memo.count + seen.count / 2) ||
                       sd__ir_reserve(r, r->n + seen.count)))
        sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    if (ns && !r->failed) {
        /* a count's sets of roots hold a few sums (4 to 10 on the planar
         * chains), where qsort cost about 580 instructions a call: those
         * by insertion, the same order since (size, order) is a total
         * order */
        if (ns <= PRELOWER_SORT_SMALL) {
            size_t a, b;
            for (a = 1; a < ns; a++) {
                sumref x = sums[a];
                for (b = a; b > 0 && sumref_cmp(&x, &sums[b - 1]) < 0; b--) sums[b] = sums[b - 1];
                sums[b] = x;
            }
        } else {
            qsort(sums, ns, sizeof *sums, sumref_cmp);
        }
        for (i = 0; i < ns && !r->failed; i++) {
            if (sums[i].order != i) flat = 0;
            sd__lower(r, sums[i].e);
        }
    }
    if (stack != stack_small) sd_ctx_dealloc(r->ctx, stack, scap * sizeof *stack);
    if (sums != sums_small) sd_ctx_dealloc(r->ctx, sums, ncap * sizeof *sums);
    sd__memo_free(r->ctx, &seen);
    return flat && !r->failed;
}

