/*
 * parse.c -- the infix expression parser (sd_parse).
 *
 * Grammar (recursive descent, one token of lookahead):
 *
 *   expr    = term { ("+" | "-") term }
 *   term    = unary { ("*" | "/") unary }
 *   unary   = { "-" | "+" } power             (the signs of the operands of a
 *                                             product are one factor -1)
 *   power   = primary [ "^" unary ]           right associative: 2^3^2 = 2^9,
 *                                             -x^2 = -(x^2), 2^-1 = 1/2
 *   primary = number
 *           | ident                           symbol (via opts->resolve), pi
 *           | ident "(" expr { "," expr } ")" function call
 *           | "(" expr ")"
 *   number  = digits [ "." [ digits ] ] [ exponent ]
 *           | "." digits [ exponent ]
 *   exponent= ("e" | "E") [ "+" | "-" ] digits
 *   ident   = [A-Za-z_][A-Za-z0-9_]*
 *   functions: sin cos tan exp log sqrt abs sign (exactly one argument)
 *   whitespace: space, tab, CR, LF (LF starts a new line for positions)
 *
 * Bounded recursion: every "(" (grouping or call) and every "^" adds one
 * level; more than SD_PARSE_MAX_DEPTH levels is a parse error, so the C
 * stack used is bounded whatever the input (10^6 nested parentheses fail
 * cleanly).  Runs of unary signs are a loop, not recursion.
 *
 * Numbers: a literal is the exact rational digits * 10^exp whenever numerator
 * and denominator fit int64 (0.4318 is 2159/5000); otherwise it is the real
 * nearest to the decimal value, converted by strtod from a string made of
 * the mantissa digits and an exponent only ("4318e-4"): such a string has no
 * decimal point, so the conversion does not depend on LC_NUMERIC.  A literal
 * whose real would be infinite or would underflow to zero is an error.
 *
 * Positions: line and column are 1-based, opts->line/col give the position
 * of text[0], columns count bytes, and each error points at the offending
 * character (the start of the token that cannot be accepted, the first bad
 * character of a malformed number, or the end of the input).  An arity error
 * points at the function name.
 */
#include "expr_internal.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum tok {
    T_END,
    T_NUM,
    T_IDENT,
    T_PLUS,
    T_MINUS,
    T_STAR,
    T_SLASH,
    T_CARET,
    T_LPAREN,
    T_RPAREN,
    T_COMMA,
    T_ERR
} tok;

typedef struct parser {
    sd_ctx *ctx;
    const sd_parse_opts *opts;
    const char *text;
    size_t len;
    size_t pos; /* lexer cursor */
    int line, col;
    /* current token */
    tok tk;
    size_t tstart, tlen;
    int tline, tcol;
    sd_expr *tnum; /* value of a T_NUM */
    tok prev;      /* kind of the previous token */
    int depth;     /* nesting levels in use */
    int parens;    /* open parentheses (grouping and calls) */
    int failed;
    /* operands of the sums and products being parsed, one shared stack */
    sd_expr **stack;
    size_t sp, scap;
    sd_buf scratch;
} parser;

static const struct {
    const char *name;
    sd_fn fn;
} fn_table[] = {
    {"sin", SD_FN_SIN}, {"cos", SD_FN_COS},   {"tan", SD_FN_TAN}, {"exp", SD_FN_EXP},
    {"log", SD_FN_LOG}, {"sqrt", SD_FN_SQRT}, {"abs", SD_FN_ABS}, {"sign", SD_FN_SIGN},
};

/* Names are quoted in messages up to this many bytes. */
#define QUOTE_MAX 40

static void perr(parser *P, int line, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

static void perr(parser *P, int line, int col, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    if (P->failed) return;
    P->failed = 1;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    sd_ctx_error_at(P->ctx, SD_EPARSE, line, col, "%s", msg);
}

/* A builder returned NULL: the context already holds the reason. */
static sd_expr *chk(parser *P, sd_expr *e)
{
    if (!e) P->failed = 1;
    return e;
}

/* chk for a builder that works on values of the input: when it fails on
 * one (0^-1, log(0), a number overflow) the error gets the position of the
 * operator or function, as division by zero does.  Out of memory and the
 * node budget are not about a place in the text and keep none. */
static sd_expr *chk_at(parser *P, sd_expr *e, int line, int col)
{
    sd_ctx *ctx = P->ctx;
    if (e) return e;
    P->failed = 1;
    if ((ctx->status == SD_EDOMAIN || ctx->status == SD_EOVERFLOW) && ctx->err_line == 0 &&
        ctx->err_col == 0) {
        ctx->err_line = line;
        ctx->err_col = col;
    }
    return NULL;
}

static int is_alpha(int c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
static int is_digit(int c) { return c >= '0' && c <= '9'; }
static int is_alnum(int c) { return is_alpha(c) || is_digit(c); }

static int peekc(const parser *P, size_t off)
{
    return P->pos + off < P->len ? (unsigned char)P->text[P->pos + off] : -1;
}

static void adv(parser *P)
{
    if (P->text[P->pos] == '\n') {
        P->line++;
        P->col = 1;
    } else {
        P->col++;
    }
    P->pos++;
}

/* The message for a byte that starts no token. */
static void bad_char(parser *P)
{
    const unsigned char *s = (const unsigned char *)P->text + P->pos;
    size_t left = P->len - P->pos;
    unsigned c = s[0];
    if (c == 0) {
        perr(P, P->line, P->col, "invalid character (NUL byte)");
    } else if (c < 0x20 || c == 0x7f) {
        perr(P, P->line, P->col, "invalid character 0x%02x", c);
    } else if (c < 0x80) {
        perr(P, P->line, P->col, "invalid character '%c'", (char)c);
    } else {
        /* Decode one UTF-8 sequence to name the character; anything that is
         * not well-formed UTF-8 is reported as a byte. */
        unsigned need = 0, cp = 0, min = 0, i;
        if (c >= 0xc2 && c <= 0xdf) need = 1, cp = c & 0x1f, min = 0x80;
        else if (c >= 0xe0 && c <= 0xef) need = 2, cp = c & 0x0f, min = 0x800;
        else if (c >= 0xf0 && c <= 0xf4) need = 3, cp = c & 0x07, min = 0x10000;
        if (need && left > need) {
            for (i = 1; i <= need; i++) {
                if ((s[i] & 0xc0) != 0x80) break;
                cp = (cp << 6) | (s[i] & 0x3fu);
            }
            if (i > need && cp >= min && cp <= 0x10ffff && !(cp >= 0xd800 && cp <= 0xdfff)) {
                perr(P, P->line, P->col, "invalid character U+%04X (only ASCII is allowed)", cp);
                return;
            }
        }
        perr(P, P->line, P->col, "invalid byte 0x%02x (not UTF-8)", c);
    }
}

/* Grows the operand stack by one slot; 0 on success. */
static int push(parser *P, sd_expr *e)
{
    if (!e) {
        P->failed = 1;
        return -1;
    }
    if (P->sp == P->scap) {
        size_t ncap = P->scap ? 2 * P->scap : 32;
        sd_expr **ns = sd_ctx_realloc(P->ctx, P->stack, P->scap * sizeof *ns, ncap * sizeof *ns);
        if (!ns) {
            P->failed = 1;
            return -1;
        }
        P->stack = ns;
        P->scap = ncap;
    }
    P->stack[P->sp++] = e;
    return 0;
}

static uint64_t pow_u64_ok(uint64_t base, long long k, int *ok)
{
    uint64_t r = 1;
    while (k-- > 0) {
        if (r > (uint64_t)INT64_MAX / base) {
            *ok = 0;
            return 0;
        }
        r *= base;
    }
    return r;
}

/* Converts the number token text[s..e) (already validated) into a node. */
static sd_expr *number_value(parser *P, size_t s, size_t e)
{
    const char *t = P->text;
    uint64_t m = 0;
    long long pending = 0; /* zeros seen but not yet multiplied into m */
    long long nfrac = 0, ex = 0;
    int fits = 1, in_frac = 0, any_nonzero = 0;
    size_t i = s, mant_end;
    for (; i < e && (is_digit(t[i]) || t[i] == '.'); i++) {
        int d;
        if (t[i] == '.') {
            in_frac = 1;
            continue;
        }
        d = t[i] - '0';
        if (in_frac) nfrac++;
        if (d == 0) {
            if (any_nonzero) pending++;
            continue;
        }
        any_nonzero = 1;
        if (fits) {
            long long z;
            for (z = 0; z <= pending && fits; z++) {
                if (m > (uint64_t)INT64_MAX / 10) fits = 0;
                else m *= 10;
            }
            if (fits && m > (uint64_t)INT64_MAX - (uint64_t)d) fits = 0;
            if (fits) m += (uint64_t)d;
        }
        pending = 0;
    }
    mant_end = i;
    if (i < e) { /* exponent */
        int neg = 0;
        i++;
        if (t[i] == '+' || t[i] == '-') neg = t[i++] == '-';
        for (; i < e; i++) {
            if (ex < 100000000) ex = ex * 10 + (t[i] - '0');
        }
        if (neg) ex = -ex;
    }
    if (!any_nonzero) return chk(P, sd_expr_int(P->ctx, 0));
    if (fits) {
        long long E = ex - nfrac + pending; /* value is m * 10^E */
        int ok = 1;
        if (E >= 0) {
            uint64_t scale = E <= 19 ? pow_u64_ok(10, E, &ok) : (ok = 0, 0);
            if (ok && m <= (uint64_t)INT64_MAX / scale)
                return chk(P, sd_expr_int(P->ctx, (int64_t)(m * scale)));
        } else if (E >= -64) {
            /* m / (2^k 5^k): cancel the common factors first so that e.g.
             * 5e-19 = 1/2000000000000000000 still fits. */
            long long t2 = -E, t5 = -E;
            uint64_t den;
            while (t2 > 0 && m % 2 == 0) m /= 2, t2--;
            while (t5 > 0 && m % 5 == 0) m /= 5, t5--;
            den = pow_u64_ok(2, t2, &ok);
            if (ok) {
                uint64_t d5 = pow_u64_ok(5, t5, &ok);
                if (ok && den <= (uint64_t)INT64_MAX / d5) {
                    den *= d5;
                    return chk(P, sd_expr_rational(P->ctx, (int64_t)m, (int64_t)den));
                }
            }
        }
    }
    /* Not an exact int64 rational: the nearest double. */
    {
        sd_buf *b = &P->scratch;
        double v;
        char *endp;
        b->len = 0;
        for (i = s; i < mant_end; i++)
            if (t[i] != '.') sd_buf_putn(b, t + i, 1);
        sd_buf_printf(b, "e%lld", ex - nfrac);
        if (b->failed) {
            P->failed = 1;
            return NULL;
        }
        v = strtod(b->data, &endp);
        if (!(v - v == 0.0) || v == 0.0) { /* infinite, or underflow to zero */
            return NULL;
        }
        return chk(P, sd_expr_real(P->ctx, v));
    }
}

/* Reads the next token into P->tk. */
static void next(parser *P)
{
    int c;
    P->prev = P->tk;
    for (;;) {
        c = peekc(P, 0);
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') adv(P);
        else break;
    }
    P->tstart = P->pos;
    P->tline = P->line;
    P->tcol = P->col;
    P->tlen = 1;
    if (c < 0) {
        P->tk = T_END;
        P->tlen = 0;
        return;
    }
    switch (c) {
    case '+': P->tk = T_PLUS; adv(P); return;
    case '-': P->tk = T_MINUS; adv(P); return;
    case '*': P->tk = T_STAR; adv(P); return;
    case '/': P->tk = T_SLASH; adv(P); return;
    case '^': P->tk = T_CARET; adv(P); return;
    case '(': P->tk = T_LPAREN; adv(P); return;
    case ')': P->tk = T_RPAREN; adv(P); return;
    case ',': P->tk = T_COMMA; adv(P); return;
    default: break;
    }
    if (is_alpha(c)) {
        while (is_alnum(peekc(P, 0))) adv(P);
        P->tk = T_IDENT;
        P->tlen = P->pos - P->tstart;
        return;
    }
    if (is_digit(c) || (c == '.' && is_digit(peekc(P, 1)))) {
        int bad = 0, bline = 0, bcol = 0;
        size_t numend;
        while (is_digit(peekc(P, 0))) adv(P);
        if (peekc(P, 0) == '.') {
            adv(P);
            while (is_digit(peekc(P, 0))) adv(P);
        }
        c = peekc(P, 0);
        if (c == 'e' || c == 'E') {
            int c1 = peekc(P, 1);
            int c2 = peekc(P, 2);
            if (is_digit(c1) || ((c1 == '+' || c1 == '-') && is_digit(c2))) {
                adv(P);
                if (c1 == '+' || c1 == '-') adv(P);
                while (is_digit(peekc(P, 0))) adv(P);
            }
        }
        numend = P->pos;
        /* An identifier character or a second '.' right after the literal
         * makes the whole run one malformed number ("1.5abc", "1e", "0x1F"). */
        c = peekc(P, 0);
        if (is_alnum(c) || c == '.') {
            bad = 1;
            bline = P->line;
            bcol = P->col;
            while (is_alnum(peekc(P, 0)) || peekc(P, 0) == '.') adv(P);
        }
        P->tk = T_NUM;
        P->tlen = P->pos - P->tstart;
        if (bad) {
            perr(P, bline, bcol, "invalid number '%.*s'", (int)(P->tlen > QUOTE_MAX ? QUOTE_MAX : P->tlen),
                 P->text + P->tstart);
            P->tk = T_ERR;
            return;
        }
        P->tnum = number_value(P, P->tstart, numend);
        if (!P->tnum) {
            if (!P->failed)
                perr(P, P->tline, P->tcol, "number out of range '%.*s'",
                     (int)(P->tlen > QUOTE_MAX ? QUOTE_MAX : P->tlen), P->text + P->tstart);
            P->tk = T_ERR;
        }
        return;
    }
    bad_char(P);
    P->tk = T_ERR;
}

/* A short description of the current token for messages. */
static void describe(const parser *P, char *out, size_t n)
{
    switch (P->tk) {
    case T_END: snprintf(out, n, "end of input"); break;
    case T_NUM: snprintf(out, n, "number '%.*s'", (int)(P->tlen > QUOTE_MAX ? QUOTE_MAX : P->tlen), P->text + P->tstart); break;
    default:
        snprintf(out, n, "'%.*s'", (int)(P->tlen > QUOTE_MAX ? QUOTE_MAX : P->tlen), P->text + P->tstart);
        break;
    }
}

/* The current token cannot start an operand. */
static void err_operand(parser *P)
{
    char d[64];
    if (P->tk == T_RPAREN && P->parens == 0) {
        perr(P, P->tline, P->tcol, "unbalanced ')'");
        return;
    }
    describe(P, d, sizeof d);
    if (P->tk == T_END)
        perr(P, P->tline, P->tcol, "unexpected end of input, expected an operand");
    else
        perr(P, P->tline, P->tcol, "unexpected %s, expected an operand", d);
}

/* A ',' where no argument list is open. */
static void err_comma(parser *P)
{
    if (P->prev == T_NUM && is_digit(peekc(P, 0)))
        perr(P, P->tline, P->tcol, "',' is not a decimal point: use '.'");
    else
        perr(P, P->tline, P->tcol, "unexpected ',' outside a function's argument list");
}

static int enter(parser *P)
{
    if (P->depth >= SD_PARSE_MAX_DEPTH) {
        perr(P, P->tline, P->tcol, "expression nested too deeply (more than %d levels)",
             SD_PARSE_MAX_DEPTH);
        return -1;
    }
    P->depth++;
    return 0;
}

static sd_expr *parse_expr(parser *P);

static int is_nonnum_name(const char *s, size_t n)
{
    static const char *const names[] = {"nan", "inf", "infinity"};
    size_t k, i;
    for (k = 0; k < sizeof names / sizeof names[0]; k++) {
        if (strlen(names[k]) != n) continue;
        for (i = 0; i < n; i++) {
            char c = s[i];
            if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
            if (c != names[k][i]) break;
        }
        if (i == n) return 1;
    }
    return 0;
}

static sd_expr *symbol(parser *P, size_t s, size_t n, int line, int col)
{
    const char *name = P->text + s;
    int qn = (int)(n > QUOTE_MAX ? QUOTE_MAX : n);
    const char *dots = n > QUOTE_MAX ? "..." : "";
    if (n == 2 && memcmp(name, "pi", 2) == 0) return chk(P, sd_expr_pi(P->ctx));
    if (P->opts && P->opts->resolve) {
        sd_expr *out = NULL;
        if (P->opts->resolve(P->opts->resolve_ud, name, n, &out) == 0 && out) return out;
        if (sd_ctx_status(P->ctx) != SD_OK) {
            P->failed = 1;
            return NULL;
        }
        if (is_nonnum_name(name, n))
            perr(P, line, col, "'%.*s' is not allowed: 'nan'/'inf' are not numbers", qn, name);
        else
            perr(P, line, col, "unknown symbol '%.*s%s'", qn, name, dots);
        return NULL;
    }
    if (is_nonnum_name(name, n)) {
        perr(P, line, col, "'%.*s' is not allowed: 'nan'/'inf' are not numbers", qn, name);
        return NULL;
    }
    P->scratch.len = 0;
    sd_buf_putn(&P->scratch, name, n);
    if (P->scratch.failed) {
        P->failed = 1;
        return NULL;
    }
    return chk(P, sd_expr_sym(P->ctx, P->scratch.data));
}

static sd_expr *call(parser *P, size_t s, size_t n, int line, int col)
{
    size_t k, nargs = 0;
    int found = -1;
    sd_expr *arg = NULL;
    for (k = 0; k < sizeof fn_table / sizeof fn_table[0]; k++)
        if (strlen(fn_table[k].name) == n && memcmp(fn_table[k].name, P->text + s, n) == 0)
            found = (int)k;
    if (found < 0) {
        perr(P, line, col, "unknown function '%.*s%s'", (int)(n > QUOTE_MAX ? QUOTE_MAX : n),
             P->text + s, n > QUOTE_MAX ? "..." : "");
        return NULL;
    }
    if (enter(P)) return NULL;
    P->parens++;
    next(P); /* '(' */
    if (P->tk != T_RPAREN) {
        arg = parse_expr(P);
        if (P->failed) return NULL;
        nargs = 1;
        while (P->tk == T_COMMA) {
            next(P);
            if (!parse_expr(P)) return NULL;
            nargs++;
        }
    }
    if (P->tk != T_RPAREN) {
        char d[64];
        describe(P, d, sizeof d);
        perr(P, P->tline, P->tcol, "expected ')', got %s", d);
        return NULL;
    }
    P->parens--;
    P->depth--;
    next(P);
    if (nargs != 1) {
        perr(P, line, col, "%s takes 1 argument, got %zu", fn_table[found].name, nargs);
        return NULL;
    }
    if (fn_table[found].fn == SD_FN_SQRT) return chk_at(P, sd_expr_sqrt(P->ctx, arg), line, col);
    return chk_at(P, sd_expr_func(P->ctx, fn_table[found].fn, arg), line, col);
}

static sd_expr *parse_primary(parser *P)
{
    sd_expr *e;
    if (P->failed) return NULL;
    switch (P->tk) {
    case T_NUM:
        e = P->tnum;
        next(P);
        return e;
    case T_IDENT: {
        size_t s = P->tstart, n = P->tlen;
        int line = P->tline, col = P->tcol;
        next(P);
        if (P->failed) return NULL;
        if (P->tk == T_LPAREN) return call(P, s, n, line, col);
        return symbol(P, s, n, line, col);
    }
    case T_LPAREN:
        if (enter(P)) return NULL;
        P->parens++;
        next(P);
        e = parse_expr(P);
        if (P->failed) return NULL;
        if (P->tk != T_RPAREN) {
            char d[64];
            if (P->tk == T_COMMA) {
                err_comma(P);
                return NULL;
            }
            describe(P, d, sizeof d);
            perr(P, P->tline, P->tcol, "expected ')', got %s", d);
            return NULL;
        }
        P->parens--;
        P->depth--;
        next(P);
        return e;
    default:
        err_operand(P);
        return NULL;
    }
}

static sd_expr *parse_unary(parser *P);

static sd_expr *parse_power(parser *P)
{
    sd_expr *base = parse_primary(P), *ex;
    int line, col;
    if (P->failed || P->tk != T_CARET) return base;
    line = P->tline;
    col = P->tcol;
    if (enter(P)) return NULL;
    next(P);
    ex = parse_unary(P);
    if (P->failed) return NULL;
    P->depth--;
    return chk_at(P, sd_expr_pow(P->ctx, base, ex), line, col);
}

/* The signs in front of an operand are returned as a parity, so that a
 * product can take them as one factor -1: -(a + b)/t is (-1)*(a + b)*t^-1,
 * the form the printer writes for that product, not (-a - b)/t. */
static sd_expr *parse_signed(parser *P, int *neg)
{
    *neg = 0;
    while (P->tk == T_MINUS || P->tk == T_PLUS) {
        if (P->tk == T_MINUS) *neg = !*neg;
        next(P);
    }
    return parse_power(P);
}

static sd_expr *parse_unary(parser *P)
{
    int neg;
    sd_expr *e = parse_signed(P, &neg);
    if (P->failed) return NULL;
    return neg ? chk(P, sd_expr_neg(P->ctx, e)) : e;
}

static int is_exact_zero(const sd_expr *e)
{
    return e->kind == SD_NUM && e->u.q.num == 0;
}

static sd_expr *parse_term(parser *P)
{
    size_t base = P->sp;
    int neg, parity;
    sd_expr *e = parse_signed(P, &neg);
    if (P->failed) return NULL;
    if (P->tk != T_STAR && P->tk != T_SLASH) return neg ? chk(P, sd_expr_neg(P->ctx, e)) : e;
    parity = neg;
    if (push(P, e)) return NULL;
    while (P->tk == T_STAR || P->tk == T_SLASH) {
        int div = P->tk == T_SLASH;
        int line = P->tline, col = P->tcol;
        next(P);
        e = parse_signed(P, &neg);
        if (P->failed) return NULL;
        parity ^= neg;
        if (div) {
            if (is_exact_zero(e)) {
                P->failed = 1;
                sd_ctx_error_at(P->ctx, SD_EDOMAIN, line, col, "division by zero");
                return NULL;
            }
            e = chk_at(P, sd_expr_powi(P->ctx, e, -1), line, col);
        }
        if (push(P, e)) return NULL;
    }
    if (parity && push(P, P->ctx->minus_one)) return NULL;
    /* An overflow of the product as a whole has no single operator and no
     * position (the model reader then uses the expression's).  Keeping one
     * would cost two ints per nesting level in this recursion, which the
     * 256-level limit under a 256 KiB stack in an ASan build cannot spare. */
    e = chk(P, sd_expr_mul_n(P->ctx, P->sp - base, P->stack + base));
    P->sp = base;
    return e;
}

static sd_expr *parse_expr(parser *P)
{
    size_t base = P->sp;
    sd_expr *e = parse_term(P);
    if (P->failed) return NULL;
    if (P->tk != T_PLUS && P->tk != T_MINUS) return e;
    if (push(P, e)) return NULL;
    while (P->tk == T_PLUS || P->tk == T_MINUS) {
        int sub = P->tk == T_MINUS;
        next(P);
        e = parse_term(P);
        if (P->failed) return NULL;
        if (sub) e = chk(P, sd_expr_neg(P->ctx, e));
        if (push(P, e)) return NULL;
    }
    e = chk(P, sd_expr_add_n(P->ctx, P->sp - base, P->stack + base)); /* as for products */
    P->sp = base;
    return e;
}

/* Line and column of text[off], for errors found before lexing. */
static void pos_at(const parser *P, size_t off, int *line, int *col)
{
    size_t i;
    int l = P->line, c = P->col;
    for (i = 0; i < off; i++) {
        if (P->text[i] == '\n') l++, c = 1;
        else c++;
    }
    *line = l;
    *col = c;
}

sd_expr *sd_parse(sd_ctx *ctx, const char *text, size_t len, const sd_parse_opts *opts)
{
    parser P;
    sd_expr *e = NULL;
    size_t max_len;
    if (!ctx) return NULL;
    if (sd_ctx_status(ctx) != SD_OK) return NULL;
    if (!text && len) return sd__fail(ctx, SD_EINVAL, "sd_parse: text is NULL");
    memset(&P, 0, sizeof P);
    P.ctx = ctx;
    P.opts = opts;
    P.text = text ? text : "";
    P.len = len;
    P.line = opts && opts->line > 0 ? opts->line : 1;
    P.col = opts && opts->col > 0 ? opts->col : 1;
    P.tk = T_END;
    max_len = opts && opts->max_len ? opts->max_len : SD_PARSE_MAX_LEN;
    if (len > max_len) {
        int l, c;
        pos_at(&P, max_len, &l, &c);
        sd_ctx_error_at(ctx, SD_EPARSE, l, c, "input too long (%zu bytes, the limit is %zu)", len,
                        max_len);
        return NULL;
    }
    sd_buf_init(&P.scratch, ctx);
    next(&P);
    if (!P.failed) e = parse_expr(&P);
    if (!P.failed && P.tk != T_END) {
        char d[64];
        if (P.tk == T_RPAREN) {
            perr(&P, P.tline, P.tcol, "unbalanced ')'");
        } else if (P.tk == T_COMMA) {
            err_comma(&P);
        } else {
            describe(&P, d, sizeof d);
            perr(&P, P.tline, P.tcol, "unexpected %s, expected an operator", d);
        }
    }
    sd_buf_free(&P.scratch);
    sd_ctx_dealloc(ctx, P.stack, P.scap * sizeof *P.stack);
    if (P.failed) {
        if (sd_ctx_status(ctx) == SD_OK) /* a builder failed without saying why */
            sd_ctx_error(ctx, SD_EPARSE, "parse failed");
        return NULL;
    }
    return e;
}
