/*
 * print_latex.c -- LaTeX (amsmath) output (sd_print_latex).
 *
 * Symbols: see put_name; every name prints as valid LaTeX and two names
 * never print the same (theta1 -> \theta_{1}, I_m -> I_{m}, theta_1 ->
 * \mathit{theta\_1}, theta1_dot -> \dot{\theta}_{1}).
 *
 * Products are juxtaposed in canonical order with the numeric coefficient
 * first (\frac{1}{2} m l^{2}); "\," only after a function written without
 * parentheses that is followed by something other than a function (so that
 * \sin\theta \, x does not read as sin(theta x)); \cdot only between two
 * numbers.  Negative powers go to one \frac.  \sin\theta_{1} for a symbol
 * argument, \sin\left(\theta_{1} + \theta_{2}\right) otherwise, and
 * \sin^{2}\theta_{1} for positive integer powers of a function.  log is the
 * natural logarithm and prints as \ln.
 */
#include "print_common.h"

#include <math.h>
#include <string.h>

/* ---- names ------------------------------------------------------------ */

static const char *const greek[] = {
    "alpha", "beta", "gamma", "delta", "epsilon", "varepsilon", "zeta", "eta", "theta",
    "vartheta", "iota", "kappa", "lambda", "mu", "nu", "xi", "pi", "varpi", "rho", "varrho",
    "sigma", "varsigma", "tau", "upsilon", "phi", "varphi", "chi", "psi", "omega", "Gamma",
    "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Upsilon", "Phi", "Psi", "Omega"};

static int eqn(const char *s, size_t n, const char *w) { return strlen(w) == n && memcmp(s, w, n) == 0; }

static int is_letter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

static int all_digits(const char *s, size_t n)
{
    size_t i;
    if (!n) return 0;
    for (i = 0; i < n; i++)
        if (s[i] < '0' || s[i] > '9') return 0;
    return 1;
}

/* s[0..n) (letters and digits, no '_') as a LaTeX word: a Greek name as its
 * command, one letter as itself, anything else in word_cmd (\mathit for a
 * head, \mathrm for a subscript).  Greek capitals that LaTeX has no command
 * for (Alpha, omicron) are long words, \mathit{Alpha}: printed as the Latin
 * letter they look like, they would print like the name A. */
static void put_word(sd__printer *L, const char *s, size_t n, const char *word_cmd)
{
    size_t i;
    for (i = 0; i < sizeof greek / sizeof greek[0]; i++) {
        if (eqn(s, n, greek[i])) {
            sd_buf_putn(L->b, "\\", 1);
            sd_buf_puts(L->b, greek[i]);
            return;
        }
    }
    if (n == 1 && is_letter(s[0])) {
        sd_buf_putn(L->b, s, 1);
        return;
    }
    sd_buf_puts(L->b, word_cmd);
    sd_buf_putn(L->b, "{", 1);
    sd_buf_putn(L->b, s, n);
    sd_buf_putn(L->b, "}", 1);
}

/* The whole name, unsplit, as \mathit{...} with '_' as "\_": for names whose
 * split form could be another name's (theta_1 next to theta1) or would not
 * be valid LaTeX (_, theta__).  Always contains "\_", which no other form
 * has, so it cannot print like a split name. */
static void put_literal(sd__printer *L, const char *s, size_t n)
{
    size_t i;
    sd_buf_puts(L->b, "\\mathit{");
    for (i = 0; i < n; i++) {
        if (s[i] == '_') sd_buf_puts(L->b, "\\_");
        else sd_buf_putn(L->b, s + i, 1);
    }
    sd_buf_putn(L->b, "}", 1);
}

/* NAME[_dot|_ddot], the accent over the rest; the rest, by its shape
 * (docs/output-formats.md, "Names in LaTeX"):
 *   word            theta -> \theta, Im -> \mathit{Im}
 *   word DIGITS     theta1 -> \theta_{1}, a12 -> a_{12}
 *   word _ word     I_m -> I_{m}, theta_l -> \theta_{l}, m_link -> m_{\mathrm{link}}
 *                   (the subscript not all digits: theta_1 would print like theta1)
 *   anything else   literal: theta_1 -> \mathit{theta\_1}, _ -> \mathit{\_}
 * Each form is recognisable in the output (a digit subscript only from the
 * second, "\_" only from the last), and each is injective, so two different
 * names never print the same. */
static void put_name(sd__printer *L, const char *name)
{
    size_t n = strlen(name), d;
    const char *acc = NULL, *us;
    if (n > 5 && strcmp(name + n - 5, "_ddot") == 0) acc = "\\ddot{", n -= 5;
    else if (n > 4 && strcmp(name + n - 4, "_dot") == 0) acc = "\\dot{", n -= 4;
    us = memchr(name, '_', n);
    if (acc) sd_buf_puts(L->b, acc);
    if (!us) {
        d = n;
        while (d > 0 && name[d - 1] >= '0' && name[d - 1] <= '9') d--;
        put_word(L, name, d ? d : n, "\\mathit");
        if (acc) sd_buf_putn(L->b, "}", 1);
        if (d > 0 && d < n) {
            sd_buf_puts(L->b, "_{");
            sd_buf_putn(L->b, name + d, n - d);
            sd_buf_putn(L->b, "}", 1);
        }
        return;
    }
    {
        size_t hn = (size_t)(us - name), sn = n - hn - 1;
        if (hn > 0 && sn > 0 && !memchr(us + 1, '_', sn) && !all_digits(us + 1, sn)) {
            put_word(L, name, hn, "\\mathit");
            if (acc) sd_buf_putn(L->b, "}", 1);
            sd_buf_puts(L->b, "_{");
            put_word(L, us + 1, sn, "\\mathrm");
            sd_buf_putn(L->b, "}", 1);
            return;
        }
    }
    put_literal(L, name, n);
    if (acc) sd_buf_putn(L->b, "}", 1);
}

/* ---- numbers ---------------------------------------------------------- */

/* A double, with an exponent as "\cdot 10^{k}". */
static void put_real(sd__printer *L, double v)
{
    size_t start = L->b->len;
    char tmp[64], *e;
    size_t n;
    sd_buf_put_double(L->b, v);
    if (L->b->failed) return;
    n = L->b->len - start;
    if (n >= sizeof tmp) return;
    memcpy(tmp, L->b->data + start, n);
    tmp[n] = 0;
    e = strchr(tmp, 'e');
    if (!e) e = strchr(tmp, 'E');
    if (!e) return;
    *e++ = 0;
    L->b->len = start;
    L->b->data[start] = 0;
    if (*e == '+') e++;
    {
        int neg = *e == '-';
        if (neg) e++;
        while (*e == '0' && e[1]) e++;
        if (strcmp(tmp, "1") != 0 && strcmp(tmp, "1.0") != 0) {
            sd_buf_puts(L->b, tmp);
            sd_buf_puts(L->b, " \\cdot ");
        }
        sd_buf_printf(L->b, "10^{%s%s}", neg ? "-" : "", e);
    }
}

static void put_mag(sd__printer *L, const sd__ncoef *k)
{
    if (k->real) put_real(L, k->r);
    else if (k->den == 1) sd_buf_printf(L->b, "%llu", (unsigned long long)k->mag);
    else sd_buf_printf(L->b, "\\frac{%llu}{%lld}", (unsigned long long)k->mag, (long long)k->den);
}

/* ---- products --------------------------------------------------------- */

static int is_atom_base(const sd_expr *e)
{
    return e->kind == SD_SYM || e->kind == SD_CONST ||
           (e->kind == SD_NUM && e->u.q.den == 1 && e->u.q.num >= 0);
}

/* A function call printed without parentheses: \sin x. */
static int bare_arg(const sd_expr *f)
{
    const sd_expr *a = f->u.v.a[0];
    return f->kind == SD_FUNC && f->fn != SD_FN_ABS && (a->kind == SD_SYM || a->kind == SD_CONST);
}

static const char *fn_tex(sd_fn fn)
{
    switch (fn) {
    case SD_FN_SIN: return "\\sin";
    case SD_FN_COS: return "\\cos";
    case SD_FN_TAN: return "\\tan";
    case SD_FN_EXP: return "\\exp";
    case SD_FN_LOG: return "\\ln";
    case SD_FN_SIGN: return "\\operatorname{sgn}";
    default: return "\\operatorname{?}";
    }
}

/* f(x) with an optional positive integer power written as \sin^{k}. */
static void lx_func(sd__printer *L, const sd_expr *f, uint64_t power)
{
    const sd_expr *a = f->u.v.a[0];
    if (f->fn == SD_FN_ABS) {
        sd_buf_puts(L->b, "\\left|");
        sd__print_expr(L, a, 0);
        sd_buf_puts(L->b, "\\right|");
        if (power > 1) sd_buf_printf(L->b, "^{%llu}", (unsigned long long)power);
        return;
    }
    sd_buf_puts(L->b, fn_tex((sd_fn)f->fn));
    if (power > 1) sd_buf_printf(L->b, "^{%llu}", (unsigned long long)power);
    if (bare_arg(f)) {
        size_t before = L->b->len;
        sd__print_expr(L, a, 0);
        /* "\sin" followed by a letter would make one control word */
        if (!L->b->failed && L->b->len > before && L->b->data[before] != '\\') {
            char c = L->b->data[before];
            if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z')) {
                sd_buf_putn(L->b, " ", 1);
                if (!L->b->failed) {
                    memmove(L->b->data + before + 1, L->b->data + before, L->b->len - before - 1);
                    L->b->data[before] = ' ';
                }
            }
        }
    } else {
        sd__print_group(L, a);
    }
}

/* Kinds of juxtaposed items, for the spacing between them. */
enum { I_OTHER, I_NUMBER, I_BAREFN, I_FN };

/* base^|x| as one item of a product; alone: the only item of its \frac part
 * (no parentheses needed around a sum).  Returns the item kind. */
static int lx_factor(sd__printer *L, const sd_expr *base, const sd__ncoef *x, int alone)
{
    if (!x || sd__ncoef_is_one(x)) {
        if (base->kind == SD_FUNC) {
            lx_func(L, base, 1);
            return bare_arg(base) && base->fn != SD_FN_ABS ? I_BAREFN : I_FN;
        }
        if (base->kind == SD_ADD && !alone) sd__print_group(L, base);
        else sd__print_expr(L, base, alone ? 0 : P_MUL);
        return base->kind == SD_NUM ? I_NUMBER : I_OTHER;
    }
    if (sd__ncoef_is_half(x)) {
        sd_buf_puts(L->b, "\\sqrt{");
        sd__print_expr(L, base, 0);
        sd_buf_putn(L->b, "}", 1);
        return I_OTHER;
    }
    if (base->kind == SD_FUNC && !x->real && x->den == 1 && base->fn != SD_FN_ABS) {
        lx_func(L, base, x->mag);
        return bare_arg(base) ? I_BAREFN : I_FN;
    }
    if (base->kind == SD_FUNC && base->fn == SD_FN_ABS && !x->real && x->den == 1) {
        lx_func(L, base, x->mag);
        return I_OTHER;
    }
    if (is_atom_base(base)) sd__print_expr(L, base, P_ATOM);
    else sd__print_group(L, base);
    sd_buf_puts(L->b, "^{");
    if (x->real) put_real(L, x->r);
    else if (x->den == 1) sd_buf_printf(L->b, "%llu", (unsigned long long)x->mag);
    else sd_buf_printf(L->b, "%llu/%lld", (unsigned long long)x->mag, (long long)x->den);
    sd_buf_putn(L->b, "}", 1);
    return base->kind == SD_NUM ? I_NUMBER : I_OTHER;
}

static void sep(sd__printer *L, int prev, int cur)
{
    if (prev == I_NUMBER && cur == I_NUMBER) sd_buf_puts(L->b, " \\cdot ");
    else if (prev == I_BAREFN && cur != I_FN && cur != I_BAREFN) sd_buf_puts(L->b, " \\, ");
    else sd_buf_putn(L->b, " ", 1);
}

/* The kind an item will have, before printing it (for the separator). */
static int item_kind(const sd_expr *base, const sd__ncoef *x)
{
    if (base->kind == SD_FUNC) {
        if (x && !sd__ncoef_is_one(x) && (sd__ncoef_is_half(x) || x->real || x->den != 1)) return I_OTHER;
        if (base->fn == SD_FN_ABS) return I_FN;
        return bare_arg(base) ? I_BAREFN : I_FN;
    }
    if (x && sd__ncoef_is_half(x)) return I_OTHER;
    return base->kind == SD_NUM ? I_NUMBER : I_OTHER;
}

/* One part (numerator or denominator) of a product: factors whose exponent
 * has the given sign, after an optional numeric item. */
static void lx_part(sd__printer *L, const sd_expr *t, const sd__plist *p, int want_neg, const sd__ncoef *num_item,
                    size_t nitems)
{
    size_t i;
    int prev = -1;
    if (num_item) {
        put_mag(L, num_item);
        prev = I_NUMBER;
    }
    for (i = 0; i < p->n; i++) {
        sd__ncoef x;
        int k;
        if (p->c) sd__ncoef_split(p->c[i], &x);
        else memset(&x, 0, sizeof x), x.mag = 1, x.den = 1;
        if (x.neg != want_neg) continue;
        x.neg = 0;
        k = item_kind(sd__pbase(p, t, i), &x);
        if (prev >= 0) sep(L, prev, k);
        prev = lx_factor(L, sd__pbase(p, t, i), &x, nitems == 1);
    }
}

/* sign * |k| * prod; the caller has printed the sign when in a sum. */
static void lx_prod(sd__printer *L, const sd__ncoef *k, const sd_expr *t, const sd__plist *p, int need)
{
    size_t i, npos = 0, nneg = 0;
    int par;
    for (i = 0; i < p->n; i++) {
        if (p->c && sd_expr_is_negative_number(p->c[i])) nneg++;
        else npos++;
    }
    par = k->neg && need > P_NEG;
    sd__print_open(L, par);
    if (k->neg) sd_buf_putn(L->b, "-", 1);
    if (nneg == 0) {
        int show = k->real || !sd__ncoef_is_one(k);
        if (show) {
            sd__ncoef m = *k;
            m.neg = 0;
            put_mag(L, &m);
            if (npos) {
                sd__ncoef x0;
                if (p->c) sd__ncoef_split(p->c[0], &x0);
                else memset(&x0, 0, sizeof x0), x0.mag = 1, x0.den = 1;
                sep(L, I_NUMBER, item_kind(sd__pbase(p, t, 0), &x0));
            }
            lx_part(L, t, p, 0, NULL, npos + 1);
        } else {
            lx_part(L, t, p, 0, NULL, npos);
        }
    } else {
        sd__ncoef m = *k, d;
        int show_num = m.real || m.mag != 1 || npos == 0;
        m.neg = 0;
        m.den = 1;
        memset(&d, 0, sizeof d);
        d.mag = k->real ? 1 : (uint64_t)k->den;
        d.den = 1;
        sd_buf_puts(L->b, "\\frac{");
        lx_part(L, t, p, 0, show_num ? &m : NULL, npos + (show_num ? 1 : 0));
        sd_buf_puts(L->b, "}{");
        lx_part(L, t, p, 1, d.mag != 1 ? &d : NULL, nneg + (d.mag != 1 ? 1 : 0));
        sd_buf_putn(L->b, "}", 1);
    }
    sd__print_close(L, par);
}

static void lx_name(sd__printer *L, const sd_expr *e)
{
    if (e->kind == SD_CONST && strcmp(e->u.s.name, "pi") == 0) sd_buf_puts(L->b, "\\pi");
    else put_name(L, e->u.s.name);
}

static void lx_func1(sd__printer *L, const sd_expr *e) { lx_func(L, e, 1); }

static void lx_pow(sd__printer *L, const sd_expr *e, int need)
{
    (void)need; /* base^{exponent} binds as an atom */
    if (is_atom_base(e->u.v.a[0])) sd__print_expr(L, e->u.v.a[0], P_ATOM);
    else sd__print_group(L, e->u.v.a[0]);
    sd_buf_puts(L->b, "^{");
    sd__print_expr(L, e->u.v.a[1], 0);
    sd_buf_putn(L->b, "}", 1);
}

static const sd__syntax latex_syntax = {
    "\\left(", "\\right)", 0, NULL, put_mag, NULL, lx_name, lx_func1, lx_pow, lx_prod,
};

sd_status sd_print_latex(const sd_expr *e, sd_buf *buf)
{
    return sd__print_run(buf, e, &latex_syntax, NULL, "sd_print_latex");
}
