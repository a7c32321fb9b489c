/*
 * number.c -- exact int64 rationals and finite doubles.
 *
 * Exact arithmetic never wraps: integer fast paths are overflow-checked,
 * the general rational case computes in 128 bits and reduces (rational.h,
 * with or without the compiler's __int128); a result that
 * does not fit int64 (numerator in (INT64_MIN, INT64_MAX], so that negation
 * is always exact) is promoted to a REAL.  A REAL result that is not finite
 * is SD_EOVERFLOW (SD_EDOMAIN for NaN).
 */
#include "expr/expr_internal.h"
#include "expr/numfmt.h"
#include "expr/rational.h"

#include <math.h>
#include <stdint.h>

typedef sd__i128 i128;

double sd__num_to_double(const sd_expr *e) { return sd__expr_number_to_double(e); }

static sd_expr *mk_real_checked(sd_ctx *ctx, double v)
{
    char num[SD__FMT_DOUBLE_MAX];
    if (v != v) return sd__fail(ctx, SD_EDOMAIN, "numeric result is not a number");
    if (!isfinite(v))
        return sd__fail(ctx, SD_EOVERFLOW, "numeric overflow (%s)", sd__fmt_double(num, v, 6));
    return sd__mk_real(ctx, v);
}

/* n/d (d != 0) reduced; REAL when it does not fit. */
static sd_expr *mk_rat128(sd_ctx *ctx, i128 n, i128 d)
{
    int64_t rn, rd;
    double v;
    if (sd__i128_reduce(n, d, &rn, &rd, &v)) return mk_real_checked(ctx, v);
    return sd__mk_num(ctx, rn, rd);
}

/* mk_rat128's n/d where both fit int64 and neither is INT64_MIN, as the
 * products and sums of most operands do: the same gcd in 64 bits, and a
 * quotient that always fits (the 128-bit remainders were most of the cost
 * of a rational result). */
static sd_expr *mk_rat64(sd_ctx *ctx, int64_t n, int64_t d)
{
    sd__rat64_reduce(&n, &d);
    return sd__mk_num(ctx, n, d);
}

sd_expr *sd_expr_int(sd_ctx *ctx, int64_t v)
{
    if (!ctx || ctx->status != SD_OK) return NULL;
    if (v == INT64_MIN) return sd__mk_real(ctx, (double)v);
    return sd__mk_num(ctx, v, 1);
}

sd_expr *sd_expr_rational(sd_ctx *ctx, int64_t num, int64_t den)
{
    if (!ctx || ctx->status != SD_OK) return NULL;
    if (den == 0) return sd__fail(ctx, SD_EDOMAIN, "division by zero in rational %lld/0",
                                  (long long)num);
    /* an integer is in lowest terms: mk_rat128's 128-bit reduction would
     * give it back (the normal forms' coefficients and exponents, mostly) */
    if (den == 1 && num != INT64_MIN) return sd__mk_num(ctx, num, 1);
    if (num != INT64_MIN && den != INT64_MIN) return mk_rat64(ctx, num, den);
    return mk_rat128(ctx, sd__i128_mul(num, 1), sd__i128_mul(den, 1));
}

sd_expr *sd_expr_real(sd_ctx *ctx, double v)
{
    if (!ctx || ctx->status != SD_OK) return NULL;
    if (!isfinite(v)) return sd__fail(ctx, SD_EOVERFLOW, "real constant is not finite");
    return sd__mk_real(ctx, v);
}

/* sd__num_add and sd__num_mul (expr_internal.h) past their inline cases:
 * neither operand is an exact 0 (sums) or an exact 1 (products) there. */
sd_expr *sd__num_add_rest(sd_ctx *ctx, const sd_expr *a, const sd_expr *b)
{
    if (!a || !b) return NULL;
    if (a->kind == SD_NUM && b->kind == SD_NUM) {
        int64_t r, x, y, d;
        if (a->u.q.den == 1 && b->u.q.den == 1 &&
            !sd__add_ovf(a->u.q.num, b->u.q.num, &r))
            return sd__mk_num(ctx, r, 1);
        if (!sd__mul_ovf(a->u.q.num, b->u.q.den, &x) && !sd__mul_ovf(b->u.q.num, a->u.q.den, &y) &&
            !sd__add_ovf(x, y, &r) && !sd__mul_ovf(a->u.q.den, b->u.q.den, &d))
            return mk_rat64(ctx, r, d);
        return mk_rat128(ctx,
                         sd__i128_add(sd__i128_mul(a->u.q.num, b->u.q.den),
                                      sd__i128_mul(b->u.q.num, a->u.q.den)),
                         sd__i128_mul(a->u.q.den, b->u.q.den));
    }
    return mk_real_checked(ctx, sd__num_to_double(a) + sd__num_to_double(b));
}

sd_expr *sd__num_mul_rest(sd_ctx *ctx, const sd_expr *a, const sd_expr *b)
{
    if (!a || !b) return NULL;
    if (a->kind == SD_NUM && b->kind == SD_NUM) {
        int64_t r, d;
        if (a->u.q.num == 0) return (sd_expr *)a; /* the one 0/1 */
        if (b->u.q.num == 0) return (sd_expr *)b;
        if (a->u.q.den == 1 && b->u.q.den == 1 &&
            !sd__mul_ovf(a->u.q.num, b->u.q.num, &r))
            return sd__mk_num(ctx, r, 1);
        if (!sd__mul_ovf(a->u.q.num, b->u.q.num, &r) && !sd__mul_ovf(a->u.q.den, b->u.q.den, &d))
            return mk_rat64(ctx, r, d);
        return mk_rat128(ctx, sd__i128_mul(a->u.q.num, b->u.q.num),
                         sd__i128_mul(a->u.q.den, b->u.q.den));
    }
    return mk_real_checked(ctx, sd__num_to_double(a) * sd__num_to_double(b));
}

sd_expr *sd__num_div(sd_ctx *ctx, const sd_expr *a, const sd_expr *b)
{
    if (!a || !b) return NULL;
    if (sd__num_is_zero(b)) return sd__fail(ctx, SD_EDOMAIN, "division by zero");
    if (a->kind == SD_NUM && b->kind == SD_NUM) {
        int64_t r, d;
        if (b->u.q.num == 1 && b->u.q.den == 1) return (sd_expr *)a;
        if (!sd__mul_ovf(a->u.q.num, b->u.q.den, &r) && !sd__mul_ovf(a->u.q.den, b->u.q.num, &d))
            return mk_rat64(ctx, r, d);
        return mk_rat128(ctx, sd__i128_mul(a->u.q.num, b->u.q.den),
                         sd__i128_mul(a->u.q.den, b->u.q.num));
    }
    return mk_real_checked(ctx, sd__num_to_double(a) / sd__num_to_double(b));
}

sd_expr *sd__num_neg(sd_ctx *ctx, const sd_expr *a)
{
    if (!a) return NULL;
    if (a->kind == SD_NUM) {
        if (a->u.q.num == 0) return (sd_expr *)a;
        return sd__mk_num(ctx, -a->u.q.num, a->u.q.den); /* num > INT64_MIN always */
    }
    return sd__mk_real(ctx, -a->u.r);
}

int sd__num_cmp(const sd_expr *a, const sd_expr *b)
{
    if (a == b) return 0;
    if (a->kind == SD_NUM && b->kind == SD_NUM) {
        return sd__i128_cmp(sd__i128_mul(a->u.q.num, b->u.q.den),
                            sd__i128_mul(b->u.q.num, a->u.q.den));
    } else {
        double x = sd__num_to_double(a), y = sd__num_to_double(b);
        if (x < y) return -1;
        if (x > y) return 1;
        return (int)a->kind - (int)b->kind;
    }
}

/* ---- powers ---- */

/* base^k exactly, or -1 on overflow (base > 0, k >= 0). */
static int ipow_u(int64_t base, int64_t k, int64_t *out)
{
    int64_t r = 1, b = base;
    while (k > 0) {
        if (k & 1) {
            if (sd__mul64_ovf(r, b, &r)) return -1;
        }
        k >>= 1;
        if (k && sd__mul64_ovf(b, b, &b)) return -1;
    }
    *out = r;
    return 0;
}

/* (n/d)^k for an integer k, exact or REAL. */
static sd_expr *rat_pow_int(sd_ctx *ctx, int64_t n, int64_t d, int64_t k)
{
    int64_t an, ad, rn, rd, k0 = k;
    int neg;
    if (k == 0) return ctx->one;
    if (n == 0) {
        if (k < 0) return sd__fail(ctx, SD_EDOMAIN, "division by zero (0 to a negative power)");
        return ctx->zero;
    }
    neg = n < 0 && (k & 1);
    an = n < 0 ? -n : n;
    ad = d;
    if (k == INT64_MIN) goto real;
    if (k < 0) {
        int64_t t = an;
        an = ad;
        ad = t;
        k = -k;
    }
    if (ipow_u(an, k, &rn) != 0 || ipow_u(ad, k, &rd) != 0) goto real;
    return sd__mk_num(ctx, neg ? -rn : rn, rd);
real:
    /* k0: k itself is negated above for a negative exponent */
    return mk_real_checked(ctx, pow((double)n / (double)d, (double)k0));
}

/* Integer q-th root of m > 0 if m is a perfect q-th power, else 0. */
static int64_t exact_root(int64_t m, int64_t q)
{
    double est;
    int64_t r, c, p;
    if (m == 1) return 1;
    if (q > 63) return 0;
    est = pow((double)m, 1.0 / (double)q);
    r = (int64_t)llround(est);
    for (c = r - 1; c <= r + 1; c++) {
        if (c < 1) continue;
        if (ipow_u(c, q, &p) == 0 && p == m) return c;
    }
    return 0;
}

/* Splits m > 0 as m = s^q * rest, extracting q-th powers of small primes, so
 * that 8^(1/2) becomes 2*2^(1/2).  Large prime factors are left alone (a
 * documented limit: 2^(1/2)*3^(1/2) and 6^(1/2) also stay distinct). */
static void extract_powers(int64_t m, int64_t q, int64_t *s, int64_t *rest)
{
    int64_t p, pq, sv = 1;
    int64_t root;
    for (p = 2; p < 200 && m > 1; p++) {
        if (ipow_u(p, q, &pq) != 0 || pq > m) break;
        while (m % pq == 0) {
            m /= pq;
            sv *= p;
        }
    }
    root = exact_root(m, q);
    if (root) {
        sv *= root;
        m = 1;
    }
    *s = sv;
    *rest = m;
}

sd_expr *sd__num_pow(sd_ctx *ctx, const sd_expr *a, const sd_expr *k)
{
    int64_t p, q, fl, r, sn, rn, sd, rd;
    sd_expr *coef, *bases[2], *exps[2];
    size_t nb = 0;
    if (!a || !k) return NULL;
    if (ctx->status != SD_OK) return NULL;
    if (k->kind == SD_NUM && k->u.q.den == 1) {
        if (a->kind == SD_NUM) return rat_pow_int(ctx, a->u.q.num, a->u.q.den, k->u.q.num);
        if (a->u.r == 0.0 && k->u.q.num < 0)
            return sd__fail(ctx, SD_EDOMAIN, "division by zero (0.0 to a negative power)");
        return mk_real_checked(ctx, pow(a->u.r, (double)k->u.q.num));
    }
    if (k->kind == SD_REAL || a->kind == SD_REAL) {
        double x = sd__num_to_double(a), y = sd__num_to_double(k);
        if (x == 0.0 && y < 0) return sd__fail(ctx, SD_EDOMAIN, "division by zero (0 to a negative power)");
        if (x < 0) return sd__fail(ctx, SD_EDOMAIN, "negative number to a non-integer power");
        return mk_real_checked(ctx, pow(x, y));
    }
    /* exact base, exact non-integer exponent p/q */
    if (a->u.q.num == 0) {
        if (k->u.q.num < 0) return sd__fail(ctx, SD_EDOMAIN, "division by zero (0 to a negative power)");
        return ctx->zero;
    }
    if (a->u.q.num < 0) return sd__fail(ctx, SD_EDOMAIN, "negative number to a non-integer power");
    p = k->u.q.num;
    q = k->u.q.den;
    /* floor(p/q) and the remainder without -p or fl * q, which overflow for
     * p near INT64_MIN (q > 1, so p / q and p % q cannot). */
    fl = p / q;
    r = p % q;
    if (r < 0) {
        fl--;
        r += q;
    } /* 0 < r < q */
    /* a^(p/q) = a^fl * n^(r/q) * d^(-r/q) = a^fl * d^-1 * n^(r/q) * d^((q-r)/q) */
    coef = rat_pow_int(ctx, a->u.q.num, a->u.q.den, fl);
    if (!coef) return NULL;
    extract_powers(a->u.q.num, q, &sn, &rn);
    extract_powers(a->u.q.den, q, &sd, &rd);
    /* n = sn^q * rn: n^(r/q) = sn^r * rn^(r/q) */
    {
        sd_expr *t = rat_pow_int(ctx, sn, 1, r);
        coef = sd__num_mul(ctx, coef, t);
        if (!coef) return NULL;
        if (rn > 1) {
            sd_expr *g = sd__mk_num(ctx, r, q);
            bases[nb] = sd__mk_num(ctx, rn, 1);
            exps[nb++] = g;
        }
    }
    /* d = sd^q * rd: d^(-r/q) = sd^-r * rd^-1 * rd^((q-r)/q) */
    if (a->u.q.den > 1) {
        sd_expr *t = rat_pow_int(ctx, sd, 1, -r);
        coef = sd__num_mul(ctx, coef, t);
        if (!coef) return NULL;
        if (rd > 1) {
            int64_t g = sd__gcd64(q - r, q);
            coef = sd__num_mul(ctx, coef, sd__mk_num(ctx, 1, rd));
            bases[nb] = sd__mk_num(ctx, rd, 1);
            exps[nb++] = sd__mk_num(ctx, (q - r) / g, q / g);
        }
    }
    if (ctx->status != SD_OK) return NULL;
    if (nb == 0) return coef;
    if (coef->kind == SD_REAL) {
        /* the exact part overflowed into a real (or underflowed to 0.0): a
         * real times a surd is a real, and a MUL may not carry a 0.0 or a
         * real coefficient on exact surd bases */
        double v = coef->u.r;
        size_t i;
        for (i = 0; i < nb; i++) v *= pow((double)bases[i]->u.q.num, sd__num_to_double(exps[i]));
        return mk_real_checked(ctx, v);
    }
    if (nb == 2 && sd__num_cmp(bases[0], bases[1]) > 0) {
        sd_expr *t = bases[0];
        bases[0] = bases[1];
        bases[1] = t;
        t = exps[0];
        exps[0] = exps[1];
        exps[1] = t;
    }
    return sd__mk_seq(ctx, SD_MUL, coef, nb, bases, exps);
}
