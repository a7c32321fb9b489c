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

/* Printed forms by how tightly they bind. */
enum { P_ADD = 1, P_MUL = 2, P_NEG = 3, P_POW = 4, P_ATOM = 5 };

/* Expressions built by the library are shallow; the bound only keeps a
 * pathological, programmatically nested input from exhausting the stack. */
#define PRINT_MAX_DEPTH 1000

typedef struct tp {
    sd_buf *b;
    int depth;
    sd_status st;
} tp;

/* A number split into sign and magnitude, so that x + (-2)*y prints as
 * x - 2*y.  mag is unsigned so that the magnitude of INT64_MIN fits. */
static const char *const fn_names[SD_FN_COUNT] = {"sin", "cos", "tan", "exp",
                                                  "log", "sqrt", "abs", "sign"};

static void pr(tp *T, const sd_expr *e, int need);

/* -2^63 has no positive int64 form: it keeps its sign inside parentheses. */
static int is_min(const sd__ncoef *k) { return !k->real && k->neg && k->mag == (uint64_t)1 << 63; }

static void open_if(tp *T, int cond)
{
    if (cond) sd_buf_putn(T->b, "(", 1);
}
static void close_if(tp *T, int cond)
{
    if (cond) sd_buf_putn(T->b, ")", 1);
}

/* Magnitude of k (k->neg ignored, except for -2^63). */
static int mag_prec(const sd__ncoef *k)
{
    if (k->real || k->den == 1) return P_ATOM;
    return P_MUL;
}

static void put_mag(tp *T, const sd__ncoef *k, int need)
{
    int par = mag_prec(k) < need;
    open_if(T, par);
    if (k->real) sd_buf_put_double(T->b, k->r);
    else if (is_min(k)) sd_buf_puts(T->b, "(-9223372036854775807 - 1)");
    else sd_buf_printf(T->b, "%llu", (unsigned long long)k->mag);
    if (!k->real && k->den != 1) sd_buf_printf(T->b, "/%lld", (long long)k->den);
    close_if(T, par);
}

static int num_prec(const sd_expr *e)
{
    sd__ncoef k;
    sd__ncoef_split(e, &k);
    if (is_min(&k)) return mag_prec(&k);
    if (k.neg) return P_NEG < mag_prec(&k) ? P_NEG : mag_prec(&k);
    return mag_prec(&k);
}

static void pr_num(tp *T, const sd_expr *e, int need)
{
    sd__ncoef k;
    int par = num_prec(e) < need;
    sd__ncoef_split(e, &k);
    open_if(T, par);
    if (k.neg && !is_min(&k)) sd_buf_putn(T->b, "-", 1);
    put_mag(T, &k, 0);
    close_if(T, par);
}

/* One factor base^|exp| of a product (exp NULL means 1). */
static int factor_prec(const sd_expr *base, const sd__ncoef *x);

static int expr_prec(const sd_expr *e);

static int factor_prec(const sd_expr *base, const sd__ncoef *x)
{
    if (!x || sd__ncoef_is_one(x)) return expr_prec(base);
    if (sd__ncoef_is_half(x)) return P_ATOM;
    return P_POW;
}

static void pr_factor(tp *T, const sd_expr *base, const sd__ncoef *x, int need)
{
    int par = factor_prec(base, x) < need;
    open_if(T, par);
    if (!x || sd__ncoef_is_one(x)) {
        pr(T, base, 0);
    } else if (sd__ncoef_is_half(x)) {
        sd_buf_puts(T->b, "sqrt(");
        pr(T, base, 0);
        sd_buf_putn(T->b, ")", 1);
    } else {
        pr(T, base, P_ATOM);
        sd_buf_putn(T->b, "^", 1);
        put_mag(T, x, P_ATOM);
    }
    close_if(T, par);
}

/* The pairs of a product term: a MUL's own pairs, or the term as one
 * factor. */
/* Precedence of sign*|k|*prod as pr_prod prints it. */
static int prod_prec(const sd__ncoef *k, const sd_expr *t, const sd__plist *p)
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
            only = factor_prec(sd__pbase(p, t, i), p->c ? &x : NULL);
        }
    }
    numeric_num = k->real || !sd__ncoef_is_one(k) || npos == 0;
    {
        int prec;
        if (nneg || (!k->real && k->den != 1)) prec = P_MUL;
        else if (npos + (size_t)numeric_num > 1) prec = P_MUL;
        else if (numeric_num) prec = mag_prec(k);
        else prec = only;
        if (k->neg && !is_min(k) && prec > P_NEG) prec = P_NEG;
        return prec;
    }
}

/* Prints sign * |k| * prod base_i^exp_i: coefficient first, factors with
 * negative exponents after one '/'. */
static void pr_prod(tp *T, const sd__ncoef *k, const sd_expr *t, const sd__plist *p, int need)
{
    size_t i, npos = 0, nneg = 0, items = 0;
    int par = prod_prec(k, t, p) < need;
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
    open_if(T, par);
    if (k->neg && !is_min(k)) sd_buf_putn(T->b, "-", 1);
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
            open_if(T, nden > 1);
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
            close_if(T, nden > 1);
        }
    }
    close_if(T, par);
}

static int expr_prec(const sd_expr *e)
{
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL: return num_prec(e);
    case SD_CONST:
    case SD_SYM:
    case SD_FUNC: return P_ATOM;
    case SD_POW: return P_POW;
    case SD_MUL: {
        sd__ncoef k;
        sd__plist p;
        sd__ncoef_split(e->u.v.coef, &k);
        sd__term_pairs(e, &p);
        return prod_prec(&k, e, &p);
    }
    case SD_ADD: return P_ADD;
    }
    return P_ATOM;
}

static void pr_add(tp *T, const sd_expr *e, int need)
{
    size_t i;
    int first = 1;
    int par = P_ADD < need;
    const sd_expr *c0 = e->u.v.coef;
    open_if(T, par);
    if (!(c0->kind == SD_NUM && c0->u.q.num == 0)) {
        pr_num(T, c0, 0);
        first = 0;
    }
    for (i = 0; i < e->n; i++) {
        sd__ncoef k;
        sd__plist p;
        const sd_expr *t = e->u.v.a[i];
        sd__ncoef_split(e->u.v.c[i], &k);
        sd__term_pairs(t, &p);
        if (t->kind == SD_MUL && !sd_expr_is_one(t->u.v.coef)) {
            /* not canonical: keep the term's own coefficient visible */
            p.n = 1;
            p.a = NULL;
            p.c = NULL;
        }
        if (is_min(&k)) {
            if (!first) sd_buf_puts(T->b, " + ");
        } else if (k.neg) {
            sd_buf_puts(T->b, first ? "-" : " - ");
            k.neg = 0;
        } else if (!first) {
            sd_buf_puts(T->b, " + ");
        }
        pr_prod(T, &k, t, &p, P_MUL);
        first = 0;
    }
    close_if(T, par);
}

static void pr(tp *T, const sd_expr *e, int need)
{
    if (T->st != SD_OK) return;
    if (++T->depth > PRINT_MAX_DEPTH) {
        T->st = sd_ctx_error(T->b->ctx, SD_EINVAL,
                             "expression nested too deeply to print (more than %d levels)",
                             PRINT_MAX_DEPTH);
        return;
    }
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL: pr_num(T, e, need); break;
    case SD_CONST:
    case SD_SYM: sd_buf_puts(T->b, e->u.s.name); break;
    case SD_FUNC:
        sd_buf_puts(T->b, e->fn < SD_FN_COUNT ? fn_names[e->fn] : "?");
        sd_buf_putn(T->b, "(", 1);
        pr(T, e->u.v.a[0], 0);
        sd_buf_putn(T->b, ")", 1);
        break;
    case SD_POW: {
        int par = P_POW < need;
        open_if(T, par);
        pr(T, e->u.v.a[0], P_ATOM);
        sd_buf_putn(T->b, "^", 1);
        pr(T, e->u.v.a[1], P_ATOM);
        close_if(T, par);
        break;
    }
    case SD_MUL: {
        sd__ncoef k;
        sd__plist p;
        sd__ncoef_split(e->u.v.coef, &k);
        sd__term_pairs(e, &p);
        pr_prod(T, &k, e, &p, need);
        break;
    }
    case SD_ADD: pr_add(T, e, need); break;
    }
    T->depth--;
}

sd_status sd_print_text(sd_buf *buf, const sd_expr *e)
{
    tp T;
    if (!buf) return SD_EINVAL;
    if (!e) return sd_ctx_error(buf->ctx, SD_EINVAL, "sd_print_text: NULL expression");
    T.b = buf;
    T.depth = 0;
    T.st = SD_OK;
    pr(&T, e, 0);
    if (T.st != SD_OK) return T.st;
    if (buf->failed) return SD_ENOMEM;
    return SD_OK;
}
