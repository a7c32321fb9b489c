/*
 * print_text.c -- plain infix text (sd_print_text).
 *
 * The output is in the grammar of sd_parse, and for every expression made of
 * exact numbers (rationals, pi) sd_parse reads it back to the very same node.
 * Reals print with 17 significant digits; the parser reads decimal literals as
 * exact rationals, so a real comes back as the nearest exact decimal (or as
 * the same real when that decimal has no int64 rational form): its value
 * round-trips, its kind may not.  Symbols whose names are function names or
 * pi/nan/inf cannot be read back as symbols; expressions nested deeper than
 * SD_PARSE_MAX_DEPTH print but do not parse.
 *
 * Readability: a - b rather than a + -1*b, x/y for negative exponents,
 * sqrt(x) for x^(1/2), the numeric coefficient first (2*m2*a1*a2*cos(theta2),
 * 1/2*m*l^2), the constant term of a sum first, otherwise canonical order,
 * and only the parentheses the precedence needs (plus around a power's
 * exponent unless it is an atom).
 */
#include "print_common.h"

#include <math.h>
#include <string.h>

static const char *const fn_names[SD_FN_COUNT] = {"sin", "cos", "tan", "exp",
                                                  "log", "sqrt", "abs", "sign"};

/* Magnitude of k (k->neg ignored, except for -2^63). */
static int mag_prec(const sd__ncoef *k)
{
    if (k->real || k->den == 1) return P_ATOM;
    return P_MUL;
}

static void put_mag(sd__printer *T, const sd__ncoef *k, int need)
{
    int par = mag_prec(k) < need;
    sd__print_open(T, par);
    if (k->real) sd_buf_put_double(T->b, k->r);
    else if (sd__ncoef_is_min(k)) sd_buf_puts(T->b, "(-9223372036854775807 - 1)");
    else sd_buf_printf(T->b, "%llu", (unsigned long long)k->mag);
    if (!k->real && k->den != 1) sd_buf_printf(T->b, "/%lld", (long long)k->den);
    sd__print_close(T, par);
}

static void put_mag_any(sd__printer *T, const sd__ncoef *k) { put_mag(T, k, 0); }

static int expr_prec(const sd__printer *T, const sd_expr *e);

/* One factor base^|exp| of a product (exp NULL means 1). */
static int factor_prec(const sd__printer *T, const sd_expr *base, const sd__ncoef *x)
{
    if (!x || sd__ncoef_is_one(x)) return expr_prec(T, base);
    if (sd__ncoef_is_half(x)) return P_ATOM;
    return P_POW;
}

static void pr_factor(sd__printer *T, const sd_expr *base, const sd__ncoef *x, int need)
{
    int par = factor_prec(T, base, x) < need;
    sd__print_open(T, par);
    if (!x || sd__ncoef_is_one(x)) {
        sd__print_expr(T, base, 0);
    } else if (sd__ncoef_is_half(x)) {
        sd_buf_puts(T->b, "sqrt");
        sd__print_group(T, base);
    } else {
        sd__print_expr(T, base, P_ATOM);
        sd_buf_putn(T->b, "^", 1);
        put_mag(T, x, P_ATOM);
    }
    sd__print_close(T, par);
}

/* Precedence of sign*|k|*prod as pr_prod prints it. */
static int prod_prec(const sd__printer *T, const sd__ncoef *k, const sd_expr *t, const sd__plist *p)
{
    size_t i, npos = 0, nneg = 0;
    int only = P_ATOM;
    int numeric_num = 0;
    for (i = 0; i < p->n; i++) {
        sd__ncoef x;
        if (p->c) sd__ncoef_split(p->c[i], &x);
        else x.neg = 0;
        if (x.neg) nneg++;
        else {
            npos++;
            only = factor_prec(T, sd__pbase(p, t, i), p->c ? &x : NULL);
        }
    }
    numeric_num = k->real || !sd__ncoef_is_one(k) || npos == 0;
    {
        int prec;
        if (nneg || (!k->real && k->den != 1)) prec = P_MUL;
        else if (npos + (size_t)numeric_num > 1) prec = P_MUL;
        else if (numeric_num) prec = mag_prec(k);
        else prec = only;
        if (sd__print_sign_apart(T, k) && prec > P_NEG) prec = P_NEG;
        return prec;
    }
}

/* Prints sign * |k| * prod base_i^exp_i: coefficient first, factors with
 * negative exponents after one '/'. */
static void pr_prod(sd__printer *T, const sd__ncoef *k, const sd_expr *t, const sd__plist *p, int need)
{
    size_t i, npos = 0, nneg = 0, items = 0;
    int par = prod_prec(T, k, t, p) < need;
    int npos_coef_first = 0;
    int rational_coef = !k->real && k->den != 1;
    for (i = 0; i < p->n; i++) {
        if (p->c && sd_expr_is_negative_number(p->c[i])) nneg++;
        else npos++;
    }
    /* q*(a + b) alone would be distributed by the parser's product into
     * q*a + q*b: 3/(2*(a + b)) prints as 3/2/(a + b) instead. */
    if (rational_coef && npos == 0 && nneg == 1 && p->a[0]->kind == SD_ADD &&
        sd_expr_is_rational(p->c[0], -1, 1))
        npos_coef_first = 1;
    sd__print_open(T, par);
    if (sd__print_sign_apart(T, k)) sd_buf_putn(T->b, "-", 1);
    /* numerator */
    if (npos == 0 || k->real || k->mag != 1 || (rational_coef && npos > 0)) {
        sd__ncoef num = *k;
        if (npos == 0 && rational_coef && !npos_coef_first)
            num.den = 1; /* 3/(2*y): den joins the denominator */
        put_mag(T, &num, items || npos ? P_MUL : 0);
        items++;
    }
    for (i = 0; i < p->n; i++) {
        sd__ncoef x;
        if (p->c) {
            sd__ncoef_split(p->c[i], &x);
            if (x.neg) continue;
        }
        if (items++) sd_buf_putn(T->b, "*", 1);
        pr_factor(T, sd__pbase(p, t, i), p->c ? &x : NULL, P_MUL);
    }
    /* denominator */
    {
        int den_in_den = rational_coef && npos == 0 && !npos_coef_first;
        size_t nden = nneg + (den_in_den ? 1 : 0), d = 0;
        if (nden) {
            sd_buf_putn(T->b, "/", 1);
            sd__print_open(T, nden > 1);
            if (den_in_den) {
                sd_buf_printf(T->b, "%lld", (long long)k->den);
                d++;
            }
            for (i = 0; i < p->n; i++) {
                sd__ncoef x;
                if (!p->c) break;
                sd__ncoef_split(p->c[i], &x);
                if (!x.neg) continue;
                if (d++) sd_buf_putn(T->b, "*", 1);
                pr_factor(T, sd__pbase(p, t, i), &x, nden > 1 ? P_MUL : P_POW);
            }
            sd__print_close(T, nden > 1);
        }
    }
    sd__print_close(T, par);
}

static int expr_prec(const sd__printer *T, const sd_expr *e)
{
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL: {
        sd__ncoef k;
        sd__ncoef_split(e, &k);
        return sd__print_number_prec(T, &k);
    }
    case SD_CONST:
    case SD_SYM:
    case SD_FUNC: return P_ATOM;
    case SD_POW: return P_POW;
    case SD_MUL: {
        sd__ncoef k;
        sd__plist p;
        sd__ncoef_split(e->u.v.coef, &k);
        sd__term_pairs(e, &p);
        return prod_prec(T, &k, e, &p);
    }
    case SD_ADD: return P_ADD;
    }
    return P_ATOM;
}

static void pr_name(sd__printer *T, const sd_expr *e) { sd_buf_puts(T->b, e->u.s.name); }

static void pr_func(sd__printer *T, const sd_expr *e)
{
    sd_buf_puts(T->b, e->fn < SD_FN_COUNT ? fn_names[e->fn] : "?");
    sd__print_group(T, e->u.v.a[0]);
}

static void pr_pow(sd__printer *T, const sd_expr *e, int need)
{
    int par = P_POW < need;
    sd__print_open(T, par);
    sd__print_expr(T, e->u.v.a[0], P_ATOM);
    sd_buf_putn(T->b, "^", 1);
    sd__print_expr(T, e->u.v.a[1], P_ATOM);
    sd__print_close(T, par);
}

static const sd__syntax text_syntax = {
    "(", ")", 1, mag_prec, put_mag_any, NULL, pr_name, pr_func, pr_pow, pr_prod,
};

sd_status sd_print_text(const sd_expr *e, sd_buf *buf)
{
    return sd__print_run(buf, e, &text_syntax, NULL, "sd_print_text");
}
