/*
 * print_c.c -- C expressions (sd_print_c, sd_print_c_number).
 *
 * Output is a valid C expression with explicit precedence, for <math.h>:
 * sin cos tan exp log sqrt fabs pow (sinf ... powf in float mode, where every
 * literal carries the f suffix, so nothing is promoted to double under
 * -Wdouble-promotion).  sign(x) prints as
 * ((x) > 0.0 ? 1.0 : ((x) < 0.0 ? -1.0 : 0.0)).  Integer powers with |k| <= 4
 * are repeated multiplication (x*x, 1.0/(x*x*x)), others pow(x, 5.0), and
 * one whose literal would round (beyond 2^53, 2^24 in float) a product of
 * exact parts, pow(x, 9007199254740992.0)*x (intpow.h);
 * x^(1/2) is sqrt(x), x^(-1/2) is 1.0/sqrt(x).
 *
 * Numbers: integers as 3.0; rationals whose denominator is 2^a 5^b as their
 * exact decimal (0.4318, 17.4); other rationals as (1.0/3.0), which the
 * compiler folds to the correctly rounded double when numerator and
 * denominator are below 2^53; reals with 17 significant digits (as written
 * by sd_buf_put_double, locale independent); pi as its 17-digit double.
 * Negative literals are parenthesised, (-0.5), so that a literal is a safe
 * operand anywhere.  Symbols print as opts->sym_name returns them (it must
 * return a primary expression such as `q[0]` or `m1`); without a callback
 * they print as their names.
 */
#include "intpow.h"
#include "numfmt.h"
#include "print_common.h"

#include <math.h>
#include <string.h>

/* The options of sd_print_c (NULL: the defaults). */
static const sd_c_opts *opts_of(const sd__printer *C) { return (const sd_c_opts *)C->ud; }
static int use_float(const sd__printer *C) { return opts_of(C) ? opts_of(C)->use_float : 0; }

/* ---- literals --------------------------------------------------------- */

static void put_f(sd_buf *b, int fl)
{
    if (fl) sd_buf_putn(b, "f", 1);
}

/* |value| of a rational; decimal when the denominator is 2^a 5^b and the
 * scaled numerator fits 64 bits, (n.0/d.0) otherwise. */
static void put_qmag(sd_buf *b, uint64_t mag, int64_t den, int fl)
{
    uint64_t d = (uint64_t)den, scale = 1, n;
    int a = 0, f = 0, k, i, ok = 1;
    char frac[32];
    if (den == 1) {
        sd_buf_printf(b, "%llu.0", (unsigned long long)mag);
        put_f(b, fl);
        return;
    }
    while (d % 2 == 0) d /= 2, a++;
    while (d % 5 == 0) d /= 5, f++;
    k = a > f ? a : f;
    if (d == 1 && k <= 19) {
        /* mag/den = mag * (10^k / den) / 10^k */
        uint64_t mult = 1;
        for (i = 0; i < k; i++) mult *= 10;
        scale = mult;
        mult /= (uint64_t)den;
        if (mag > UINT64_MAX / mult) ok = 0;
        if (ok) {
            n = mag * mult;
            for (i = k - 1; i >= 0; i--) {
                frac[i] = (char)('0' + (int)(n % 10));
                n /= 10;
            }
            frac[k] = 0;
            sd_buf_printf(b, "%llu.%s", (unsigned long long)(mag * mult / scale), frac);
            put_f(b, fl);
            return;
        }
    }
    sd_buf_printf(b, "(%llu.0%s/%lld.0%s)", (unsigned long long)mag, fl ? "f" : "", (long long)den,
                  fl ? "f" : "");
}

static void put_real(sd_buf *b, double v, int fl)
{
    /* a float literal needs only the digits that make the same float */
    if (v < 0) {
        sd_buf_puts(b, "(-");
        if (fl) sd__buf_put_float(b, -v);
        else sd_buf_put_double(b, -v);
        put_f(b, fl);
        sd_buf_putn(b, ")", 1);
    } else {
        if (fl) sd__buf_put_float(b, v);
        else sd_buf_put_double(b, v);
        put_f(b, fl);
    }
}

static void put_ncoef_mag(sd_buf *b, const sd__ncoef *k, int fl)
{
    if (k->real) put_real(b, k->r, fl);
    else put_qmag(b, k->mag, k->den, fl);
}

sd_status sd_print_c_number(const sd_expr *num, const sd_c_opts *opts, sd_buf *buf)
{
    const int use_float = opts ? opts->use_float : 0;
    sd__ncoef k;
    if (!buf) return SD_EINVAL;
    if (!num) return sd_ctx_error(buf->ctx, SD_EINVAL, "sd_print_c_number: NULL number");
    if (num->kind == SD_CONST) {
        put_real(buf, sd_expr_number_to_double(num), use_float);
    } else if (num->kind != SD_NUM && num->kind != SD_REAL) {
        return sd_ctx_error(buf->ctx, SD_EINVAL, "sd_print_c_number: not a number");
    } else {
        sd__ncoef_split(num, &k);
        if (k.neg) sd_buf_puts(buf, "(-");
        put_ncoef_mag(buf, &k, use_float);
        if (k.neg) sd_buf_putn(buf, ")", 1);
    }
    return buf->failed ? SD_ENOMEM : SD_OK;
}

/* ---- expressions ------------------------------------------------------ */

static const char *fname(sd_fn fn, int fl)
{
    static const char *const d[SD_FN_COUNT] = {"sin", "cos", "tan", "exp", "log", "sqrt", "fabs", "sign"};
    static const char *const f[SD_FN_COUNT] = {"sinf", "cosf", "tanf", "expf", "logf", "sqrtf", "fabsf", "sign"};
    return (unsigned)fn < SD_FN_COUNT ? (fl ? f[fn] : d[fn]) : "?";
}

/* The parts of an integer exponent too big for an exact literal (see
 * intpow.h), or 0 when x is not one. */
static int big_int_parts(const sd__ncoef *x, int fl, uint64_t part[SD__POW_PARTS_MAX])
{
    int n;
    if (x->real || x->den != 1 || x->mag <= 4) return 0;
    n = sd__pow_parts(x->mag, fl, part);
    return n > 1 ? n : 0;
}

/* Number of '*'-joined items base^|x| prints as. */
static size_t nitems(const sd__ncoef *x, int fl)
{
    uint64_t part[SD__POW_PARTS_MAX];
    int i, n = big_int_parts(x, fl, part);
    size_t m = 0;
    if (!x->real && x->den == 1 && x->mag <= 4) return (size_t)x->mag;
    for (i = 0; i < n; i++) m += part[i] <= 4 ? (size_t)part[i] : 1;
    return n ? m : 1;
}

static void lit(sd__printer *C, const char *s) { sd_buf_puts(C->b, s); }

static void c_factor(sd__printer *C, const sd_expr *base, const sd__ncoef *x, int first, int alone);

/* base^|x| for an exponent of several exact parts, one factor each. */
static void c_factor_parts(sd__printer *C, const sd_expr *base, const uint64_t *part, int n, int first,
                           int alone)
{
    int i;
    for (i = 0; i < n; i++) {
        sd__ncoef p;
        memset(&p, 0, sizeof p);
        p.mag = part[i];
        p.den = 1;
        c_factor(C, base, &p, first && i == 0, alone);
    }
}

/* base^|x| as items; alone: it is the only item after a '/'. */
static void c_factor(sd__printer *C, const sd_expr *base, const sd__ncoef *x, int first, int alone)
{
    uint64_t part[SD__POW_PARTS_MAX];
    int np = big_int_parts(x, use_float(C), part);
    size_t i, m = nitems(x, use_float(C));
    if (np) {
        c_factor_parts(C, base, part, np, first, alone);
        return;
    }
    if (!x->real && x->den == 1 && x->mag <= 4) {
        for (i = 0; i < m; i++) {
            if (!first || i) lit(C, "*");
            sd__print_expr(C, base, alone ? P_ATOM : P_MUL);
        }
        return;
    }
    if (!first) lit(C, "*");
    if (sd__ncoef_is_half(x)) {
        lit(C, use_float(C) ? "sqrtf" : "sqrt");
        sd__print_group(C, base);
        return;
    }
    lit(C, use_float(C) ? "powf(" : "pow(");
    sd__print_expr(C, base, 0);
    lit(C, ", ");
    put_ncoef_mag(C->b, x, use_float(C));
    lit(C, ")");
}

static void c_prod(sd__printer *C, const sd__ncoef *k, const sd_expr *t, const sd__plist *p, int need)
{
    size_t i, nnum = 0, nden = 0, done = 0;
    int show, prec, par;
    for (i = 0; i < p->n; i++) {
        sd__ncoef x;
        sd__pair_exp(p, i, &x);
        if (x.neg) nden += nitems(&x, use_float(C));
        else nnum += nitems(&x, use_float(C));
    }
    show = k->real || !sd__ncoef_is_one(k) || nnum == 0;
    prec = (nden || nnum + (size_t)show > 1) ? P_MUL : P_ATOM;
    if (k->neg && prec > P_NEG) prec = P_NEG;
    par = prec < need;
    if (par) lit(C, "(");
    if (k->neg) lit(C, "-");
    if (show) {
        put_ncoef_mag(C->b, k, use_float(C));
        done = 1;
    }
    for (i = 0; i < p->n; i++) {
        sd__ncoef x;
        sd__pair_exp(p, i, &x);
        if (x.neg) continue;
        c_factor(C, sd__pbase(p, t, i), &x, !done, 0);
        done = 1;
    }
    if (nden) {
        int first = 1;
        lit(C, nden > 1 ? "/(" : "/");
        for (i = 0; i < p->n; i++) {
            sd__ncoef x;
            sd__pair_exp(p, i, &x);
            if (!x.neg) continue;
            x.neg = 0;
            c_factor(C, sd__pbase(p, t, i), &x, first, nden == 1);
            first = 0;
        }
        if (nden > 1) lit(C, ")");
    }
    if (par) lit(C, ")");
}

static void c_name(sd__printer *C, const sd_expr *e)
{
    const sd_c_opts *o = opts_of(C);
    const char *s = e->u.s.name;
    if (e->kind == SD_CONST) {
        sd_print_c_number(e, opts_of(C), C->b);
        return;
    }
    if (o && o->sym_name) {
        s = o->sym_name(o->ud, e);
        if (!s) {
            C->st = sd_ctx_error(C->b->ctx, SD_EINVAL, "no C name for symbol '%s'", e->u.s.name);
            return;
        }
    }
    lit(C, s);
}

static void c_number(sd__printer *C, const sd_expr *e, int need)
{
    (void)need; /* a negative literal is parenthesised anywhere */
    sd_print_c_number(e, opts_of(C), C->b);
}

static void c_mag(sd__printer *C, const sd__ncoef *k) { put_ncoef_mag(C->b, k, use_float(C)); }

static void c_func(sd__printer *C, const sd_expr *e)
{
    int fl = use_float(C);
    if (e->fn == SD_FN_SIGN) {
        const char *z = fl ? "0.0f" : "0.0";
        lit(C, "((");
        sd__print_expr(C, e->u.v.a[0], 0);
        sd_buf_printf(C->b, ") > %s ? %s : ((", z, fl ? "1.0f" : "1.0");
        sd__print_expr(C, e->u.v.a[0], 0);
        sd_buf_printf(C->b, ") < %s ? %s : %s))", z, fl ? "-1.0f" : "-1.0", z);
    } else {
        lit(C, fname((sd_fn)e->fn, fl));
        sd__print_group(C, e->u.v.a[0]);
    }
}

static void c_pow(sd__printer *C, const sd_expr *e, int need)
{
    (void)need; /* a call binds as an atom */
    lit(C, use_float(C) ? "powf(" : "pow(");
    sd__print_expr(C, e->u.v.a[0], 0);
    lit(C, ", ");
    sd__print_expr(C, e->u.v.a[1], 0);
    lit(C, ")");
}

static const sd__syntax c_syntax = {
    "(", ")", 0, NULL, c_mag, c_number, c_name, c_func, c_pow, c_prod,
};

sd_status sd_print_c(const sd_expr *e, const sd_c_opts *opts, sd_buf *buf)
{
    return sd__print_run(buf, e, &c_syntax, opts, "sd_print_c");
}
