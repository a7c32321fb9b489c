/* hand_expr.c -- the LaTeX expression grammar: sums, terms, factors,
 * primaries, groups, functions. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "teach/hand_read.h"

static sd_expr *parse_factor(hr *R);

static const char *const FUNC_CMDS[] = {"sin", "cos", "tan", "exp", "log", "ln", "sgn",
                                        "sign", "operatorname", "mathrm", NULL};

static int starts_primary(hr *R)
{
    char c;
    if (R->pos >= R->len) return 0;
    c = R->t[R->pos];
    if (is_alpha(c) || is_digit(c) || c == '(' || c == '[' || c == '{') return 1;
    if (c == '.' && R->pos + 1 < R->len && is_digit(R->t[R->pos + 1])) return 1;
    if (c != '\\') return 0;
    if (R->pos + 1 < R->len && R->t[R->pos + 1] == '{') return 1;
    return sd__hand_cmd_in(R, R->pos, FUNC_CMDS) || sd__hand_cmd_in(R, R->pos, sd__hand_greek) ||
           sd__hand_at_cmd(R, R->pos, "mathit") || sd__hand_at_cmd(R, R->pos, "frac") ||
           sd__hand_at_cmd(R, R->pos, "dfrac") || sd__hand_at_cmd(R, R->pos, "tfrac") ||
           sd__hand_at_cmd(R, R->pos, "sqrt") || sd__hand_at_cmd(R, R->pos, "dot") ||
           sd__hand_at_cmd(R, R->pos, "ddot") || sd__hand_at_cmd(R, R->pos, "pi") ||
           sd__hand_at_cmd(R, R->pos, "mathcal") || sd__hand_at_cmd(R, R->pos, "left") ||
           sd__hand_at_cmd(R, R->pos, "bigl") || sd__hand_at_cmd(R, R->pos, "Bigl") ||
           sd__hand_at_cmd(R, R->pos, "biggl") || sd__hand_at_cmd(R, R->pos, "Biggl") ||
           sd__hand_at_cmd(R, R->pos, "big") || sd__hand_at_cmd(R, R->pos, "Big") ||
           sd__hand_at_cmd(R, R->pos, "bigg") || sd__hand_at_cmd(R, R->pos, "Bigg");
}

static sd_expr *parse_number(hr *R)
{
    size_t s = R->pos;
    sd_expr *e;
    while (R->pos < R->len && is_digit(R->t[R->pos])) R->pos++;
    if (R->pos + 1 < R->len && R->t[R->pos] == '.' && is_digit(R->t[R->pos + 1])) {
        R->pos++;
        while (R->pos < R->len && is_digit(R->t[R->pos])) R->pos++;
    }
    /* The expression parser reads decimal literals exactly (0.5 is 1/2). */
    e = sd_parse(R->ctx, R->t + s, R->pos - s, NULL);
    if (!e) {
        if (sd_ctx_status(R->ctx) == SD_EPARSE || sd_ctx_status(R->ctx) == SD_OK) {
            sd__hand_herr(R, s, "number '%.*s' out of range",
                          (int)(R->pos - s > 40 ? 40 : R->pos - s), R->t + s);
        }
        return NULL;
    }
    return e;
}

/* Opening bracket at pos (with \left, \bigl, ... before it): returns the
 * closing character ( ')' ']' '}' ) and advances, or 0 if none. */
static char open_bracket(hr *R)
{
    size_t save = R->pos;
    int sized = 0;
    if (sd__hand_cmd_in(R, R->pos, sd__hand_size_cmds) && !sd__hand_at_cmd(R, R->pos, "right") &&
        !sd__hand_at_cmd(R, R->pos, "bigr") && !sd__hand_at_cmd(R, R->pos, "Bigr") &&
        !sd__hand_at_cmd(R, R->pos, "biggr") && !sd__hand_at_cmd(R, R->pos, "Biggr")) {
        R->pos += 1 + sd__hand_cmd_len(R, R->pos);
        while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        sized = 1;
    }
    if (R->pos < R->len) {
        char c = R->t[R->pos];
        if (c == '(') return R->pos++, ')';
        if (c == '[') return R->pos++, ']';
        if (c == '{' && !sized) return R->pos++, '}';
        if (c == '\\' && R->pos + 1 < R->len && R->t[R->pos + 1] == '{') {
            R->pos += 2;
            return '}';
        }
    }
    R->pos = save;
    return 0;
}

/* Expects the closing bracket (with \right, \bigr, ... before it). */
static int close_bracket(hr *R, char close, size_t open_off)
{
    char d[40];
    sd__hand_skip_ws(R);
    if (sd__hand_cmd_in(R, R->pos, sd__hand_size_cmds)) {
        R->pos += 1 + sd__hand_cmd_len(R, R->pos);
        while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
    }
    if (R->pos < R->len) {
        char c = R->t[R->pos];
        if (close == '}' && c == '\\' && R->pos + 1 < R->len && R->t[R->pos + 1] == '}') {
            R->pos += 2;
            return 0;
        }
        if (c == close) {
            R->pos++;
            return 0;
        }
    }
    sd__hand_describe(R, R->pos, d, sizeof d);
    {
        int line, col;
        sd__hand_linecol(R, open_off, &line, &col);
        return sd__hand_herr(R, R->pos, "expected '%c' to close the bracket at %d:%d, got %s",
                             close, line, col, d);
    }
}

static sd_expr *parse_group(hr *R)
{
    size_t open_off = R->pos;
    char close = open_bracket(R);
    sd_expr *e;
    if (!close) return NULL;
    if (++R->depth > HAND_MAX_DEPTH) {
        sd__hand_herr(R, open_off, "brackets nested too deeply (more than %d)", HAND_MAX_DEPTH);
        return NULL;
    }
    e = sd__hand_parse_sum(R);
    R->depth--;
    if (!e) return NULL;
    if (close_bracket(R, close, open_off)) return NULL;
    return e;
}

/* \frac / \sqrt argument: {expr} or a single digit or letter. */
static sd_expr *parse_arg(hr *R)
{
    sd__hand_skip_ws(R);
    if (R->pos < R->len && R->t[R->pos] == '{') return parse_group(R);
    if (R->pos < R->len && is_digit(R->t[R->pos])) {
        size_t s = R->pos++;
        return sd_parse(R->ctx, R->t + s, 1, NULL);
    }
    if (R->pos < R->len && (is_alpha(R->t[R->pos]) || R->t[R->pos] == '\\')) {
        /* \frac\frac\frac... nests without brackets: counted like them */
        sd_expr *e;
        if (++R->depth > HAND_MAX_DEPTH) {
            sd__hand_herr(R, R->pos, "expression nested too deeply (more than %d levels)",
                          HAND_MAX_DEPTH);
            return NULL;
        }
        e = parse_factor(R);
        R->depth--;
        return e;
    }
    {
        char d[40];
        sd__hand_describe(R, R->pos, d, sizeof d);
        sd__hand_herr(R, R->pos, "expected an argument in braces, got %s", d);
    }
    return NULL;
}

/* A name: letter / Greek letter / \ell / \dot{...} / \ddot{...}, with its
 * subscript.  Letter runs give one name at a time (see the top comment). */
static sd_expr *parse_name(hr *R)
{
    size_t start = R->pos;
    int dots = 0;
    char base[NAME_LEN], sub[NAME_LEN];
    int braced_dot = 0;
    sub[0] = 0;
    if (sd__hand_at_cmd(R, R->pos, "dot") || sd__hand_at_cmd(R, R->pos, "ddot")) {
        dots = sd__hand_at_cmd(R, R->pos, "ddot") ? 2 : 1;
        R->pos += 1 + sd__hand_cmd_len(R, R->pos);
        while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        if (R->pos < R->len && R->t[R->pos] == '{') {
            braced_dot = 1;
            R->pos++;
            while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        }
    }
    if (sd__hand_at_cmd(R, R->pos, "mathit") || sd__hand_at_cmd(R, R->pos, "mathrm")) {
        if (sd__hand_read_word_cmd(R, base, sizeof base)) return NULL;
    } else if (R->pos < R->len && R->t[R->pos] == '\\' &&
               sd__hand_cmd_in(R, R->pos, sd__hand_greek)) {
        size_t cl = sd__hand_cmd_len(R, R->pos);
        if (cl >= sizeof base) cl = sizeof base - 1;
        memcpy(base, R->t + R->pos + 1, cl);
        base[cl] = 0;
        if (strcmp(base, "ell") == 0) strcpy(base, "l");
        R->pos += 1 + sd__hand_cmd_len(R, R->pos);
    } else if (R->pos < R->len && is_alpha(R->t[R->pos])) {
        /* Longest prefix of the letter run that is a model name, else one
         * letter; digits right after join when that makes a model name. */
        size_t run = 0, L, dig = 0;
        while (R->pos + run < R->len && is_alpha(R->t[R->pos + run])) run++;
        while (R->pos + run + dig < R->len && is_digit(R->t[R->pos + run + dig])) dig++;
        L = 1;
        {
            size_t k;
            for (k = run < NAME_LEN - 1 ? run : NAME_LEN - 1; k >= 2; k--) {
                char word[NAME_LEN];
                int whole = 0;
                if (k == run) { /* theta1, theta_1, tau_2 written without the backslash */
                    memcpy(word, R->t + R->pos, k);
                    word[k] = 0;
                    whole = sd__hand_in_list(word, sd__hand_greek) ||
                            sd__hand_in_list(word, sd__hand_input_bases);
                }
                if (sd_model_lookup(R->m, R->t + R->pos, k) || whole ||
                    (k == run && dig && sd_model_lookup(R->m, R->t + R->pos, k + dig))) {
                    L = k;
                    break;
                }
            }
        }
        memcpy(base, R->t + R->pos, L);
        base[L] = 0;
        R->pos += L;
        if (L == run && dig && L + dig < NAME_LEN) {
            char with[NAME_LEN];
            memcpy(with, base, L);
            memcpy(with + L, R->t + R->pos, dig);
            with[L + dig] = 0;
            if (sd__hand_lookup2(R, with, "", dots == 2 ? "_ddot" : dots == 1 ? "_dot" : "")) {
                strcpy(base, with);
                R->pos += dig;
            }
        }
    } else {
        char d[40];
        sd__hand_describe(R, R->pos, d, sizeof d);
        sd__hand_herr(R, R->pos, "expected a name after \\dot or \\ddot, got %s", d);
        return NULL;
    }
    if (R->pos < R->len && R->t[R->pos] == '_' && sd__hand_read_sub(R, sub, sizeof sub))
        return NULL;
    if (braced_dot) {
        while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        if (R->pos >= R->len || R->t[R->pos] != '}') {
            char d[40];
            sd__hand_describe(R, R->pos, d, sizeof d);
            sd__hand_herr(R, R->pos, "expected '}' to close \\%s{, got %s",
                          dots == 2 ? "ddot" : "dot", d);
            return NULL;
        }
        R->pos++;
        if (!sub[0] && R->pos < R->len && R->t[R->pos] == '_' &&
            sd__hand_read_sub(R, sub, sizeof sub))
            return NULL;
    }
    if (!dots && !sub[0] && strcmp(base, "pi") == 0 && !sd_model_lookup(R->m, "pi", 2))
        return sd_expr_pi(R->ctx);
    return sd__hand_resolve_name(R, start, base, sub, dots);
}

/* \sin x, \sin^2 x, \sin(x), \sin\left(x\right), \operatorname{sign}(x). */
static sd_expr *parse_function(hr *R, sd_fn fn, size_t start)
{
    sd_expr *power = NULL, *arg, *f;
    sd__hand_skip_ws(R);
    if (R->pos < R->len && R->t[R->pos] == '^') {
        R->pos++;
        power = parse_arg(R);
        if (!power) return NULL;
        sd__hand_skip_ws(R);
    }
    if (R->pos < R->len &&
        (R->t[R->pos] == '(' || R->t[R->pos] == '[' || R->t[R->pos] == '{' ||
         (R->t[R->pos] == '\\' && sd__hand_cmd_in(R, R->pos, sd__hand_size_cmds)))) {
        arg = parse_group(R);
        if (!arg) {
            if (sd_ctx_status(R->ctx) == SD_OK) sd__hand_herr(R, R->pos, "expected an argument");
            return NULL;
        }
    } else {
        /* Without brackets the argument is one (optionally numbered) name:
         * \sin q_2 \ddot{q}_1 is sin(q2) * q2_ddot, \cos 2\theta is cos(2 theta). */
        sd_expr *k = NULL;
        if (R->pos < R->len && is_digit(R->t[R->pos])) {
            k = parse_number(R);
            if (!k) return NULL;
            sd__hand_skip_ws(R);
        }
        if (R->pos < R->len &&
            (is_alpha(R->t[R->pos]) || sd__hand_at_cmd(R, R->pos, "dot") ||
             sd__hand_at_cmd(R, R->pos, "ddot") || sd__hand_cmd_in(R, R->pos, sd__hand_greek) ||
             sd__hand_at_cmd(R, R->pos, "mathit"))) {
            arg = parse_name(R);
            if (!arg) return NULL;
            if (k) arg = sd_expr_mul(R->ctx, k, arg);
        } else if (k) {
            arg = k;
        } else {
            char d[40];
            sd__hand_describe(R, R->pos, d, sizeof d);
            sd__hand_herr(R, R->pos, "expected the argument of the function, got %s", d);
            return NULL;
        }
    }
    f = sd_expr_func(R->ctx, fn, arg);
    if (f && power) f = sd_expr_pow(R->ctx, f, power);
    return f ? f : sd__hand_hnull(R, start);
}

static int fn_by_name(const char *w, size_t n, sd_fn *fn)
{
    static const struct { const char *name; sd_fn fn; } T[] = {
        {"sin", SD_FN_SIN}, {"cos", SD_FN_COS}, {"tan", SD_FN_TAN},   {"exp", SD_FN_EXP},
        {"log", SD_FN_LOG}, {"ln", SD_FN_LOG},  {"sgn", SD_FN_SIGN},  {"sign", SD_FN_SIGN},
        {"abs", SD_FN_ABS}};
    size_t k;
    for (k = 0; k < sizeof T / sizeof T[0]; k++)
        if (strlen(T[k].name) == n && memcmp(T[k].name, w, n) == 0) {
            *fn = T[k].fn;
            return 1;
        }
    return 0;
}

static sd_expr *parse_primary(hr *R)
{
    size_t start = R->pos;
    char c = R->pos < R->len ? R->t[R->pos] : 0;
    char d[40];
    sd_fn fn;
    if (is_digit(c) || c == '.') return parse_number(R);
    if (c == '(' || c == '[' || c == '{' ||
        (c == '\\' && (sd__hand_cmd_in(R, R->pos, sd__hand_size_cmds) ||
                       (R->pos + 1 < R->len && R->t[R->pos + 1] == '{')))) {
        sd_expr *g = parse_group(R);
        if (!g && sd_ctx_status(R->ctx) == SD_OK) {
            sd__hand_describe(R, R->pos, d, sizeof d);
            sd__hand_herr(R, R->pos, "unexpected %s", d);
        }
        return g;
    }
    if (is_alpha(c)) {
        /* sin q written without the backslash */
        size_t run = 0;
        while (R->pos + run < R->len && is_alpha(R->t[R->pos + run])) run++;
        if (fn_by_name(R->t + R->pos, run, &fn) && !sd_model_lookup(R->m, R->t + R->pos, run)) {
            R->pos += run;
            return parse_function(R, fn, start);
        }
        return parse_name(R);
    }
    if (c == '\\') {
        size_t cl = sd__hand_cmd_len(R, R->pos);
        if (sd__hand_at_cmd(R, R->pos, "frac") || sd__hand_at_cmd(R, R->pos, "dfrac") ||
            sd__hand_at_cmd(R, R->pos, "tfrac")) {
            sd_expr *a, *b;
            R->pos += 1 + cl;
            a = parse_arg(R);
            if (!a) return NULL;
            b = parse_arg(R);
            if (!b) return NULL;
            if (sd_expr_is_zero(b)) {
                sd__hand_herr(R, start, "division by zero");
                return NULL;
            }
            a = sd_expr_div(R->ctx, a, b);
            return a ? a : sd__hand_hnull(R, start);
        }
        if (sd__hand_at_cmd(R, R->pos, "sqrt")) {
            sd_expr *a;
            R->pos += 1 + cl;
            a = parse_arg(R);
            if (a) a = sd_expr_sqrt(R->ctx, a);
            return a ? a : sd__hand_hnull(R, start);
        }
        if (sd__hand_at_cmd(R, R->pos, "mathit") || sd__hand_at_cmd(R, R->pos, "mathrm")) {
            /* \mathrm{sgn} is a function, anything else a long name */
            size_t k = R->pos + 1 + cl, e;
            while (k < R->len && R->t[k] == ' ') k++;
            e = k + 1;
            while (e < R->len && is_alpha(R->t[e])) e++;
            if (!(sd__hand_at_cmd(R, R->pos, "mathrm") && k < R->len && R->t[k] == '{' &&
                  e < R->len && R->t[e] == '}' && fn_by_name(R->t + k + 1, e - k - 1, &fn)))
                return parse_name(R);
        }
        if (sd__hand_at_cmd(R, R->pos, "operatorname") || sd__hand_at_cmd(R, R->pos, "mathrm")) {
            size_t s, e;
            R->pos += 1 + cl;
            sd__hand_skip_ws(R);
            if (R->pos >= R->len || R->t[R->pos] != '{') {
                sd__hand_herr(R, R->pos, "expected '{' after \\%.*s", (int)cl, R->t + start + 1);
                return NULL;
            }
            s = ++R->pos;
            while (R->pos < R->len && is_alpha(R->t[R->pos])) R->pos++;
            e = R->pos;
            if (R->pos >= R->len || R->t[R->pos] != '}' || !fn_by_name(R->t + s, e - s, &fn)) {
                sd__hand_herr(R, s,
                              "unknown function '%.*s' (known: sin cos tan exp log ln sgn sign)",
                              (int)(e - s > 30 ? 30 : e - s), R->t + s);
                return NULL;
            }
            R->pos++;
            return parse_function(R, fn, start);
        }
        if (fn_by_name(R->t + R->pos + 1, cl, &fn)) {
            R->pos += 1 + cl;
            return parse_function(R, fn, start);
        }
        if (sd__hand_at_cmd(R, R->pos, "mathcal")) {
            R->pos += 1 + cl;
            sd__hand_skip_ws(R);
            if (R->pos + 2 < R->len && R->t[R->pos] == '{' && R->t[R->pos + 1] == 'L' &&
                R->t[R->pos + 2] == '}') {
                R->pos += 3;
                return sd__hand_placeholder_sym(R, start, 0, "", 0, HK_L, 0, 0);
            }
            sd__hand_herr(R, start, "only \\mathcal{L} (the Lagrangian) is understood");
            return NULL;
        }
        if (sd__hand_at_cmd(R, R->pos, "dot") || sd__hand_at_cmd(R, R->pos, "ddot") ||
            sd__hand_cmd_in(R, R->pos, sd__hand_greek) || sd__hand_at_cmd(R, R->pos, "pi"))
            return parse_name(R);
        if (sd__hand_at_cmd(R, R->pos, "begin")) {
            sd__hand_herr(
                R, start,
                "a matrix or environment inside an expression; write a matrix as the whole "
                "right side (M(q) = \\begin{bmatrix} ... \\end{bmatrix}) or one entry per "
                "equation (M_{12} = ...)");
            return NULL;
        }
        if (cl > 0) {
            sd__hand_herr(R, start,
                          "unsupported LaTeX command '\\%.*s' (expected a term of an equation of "
                          "motion: names, numbers, \\frac, \\sin, \\cos, \\dot, \\ddot, brackets)",
                          (int)(cl > 30 ? 30 : cl), R->t + start + 1);
            return NULL;
        }
    }
    sd__hand_describe(R, R->pos, d, sizeof d);
    sd__hand_herr(R, R->pos, "unexpected %s, expected a term (a name, a number or a bracket)", d);
    return NULL;
}

static sd_expr *parse_factor(hr *R)
{
    size_t start = R->pos;
    sd_expr *e = parse_primary(R);
    if (!e) return NULL;
    while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
    if (R->pos < R->len && R->t[R->pos] == '^') {
        sd_expr *x;
        R->pos++;
        sd__hand_skip_ws(R);
        if (R->pos < R->len && R->t[R->pos] == '{') {
            x = parse_group(R);
        } else if (R->pos < R->len && is_digit(R->t[R->pos])) {
            size_t s = R->pos++;
            x = sd_parse(R->ctx, R->t + s, 1, NULL);
        } else if (R->pos < R->len && (is_alpha(R->t[R->pos]) || R->t[R->pos] == '\\')) {
            x = parse_name(R);
        } else {
            char d[40];
            sd__hand_describe(R, R->pos, d, sizeof d);
            sd__hand_herr(R, R->pos, "expected an exponent after '^', got %s", d);
            return NULL;
        }
        if (!x) return NULL;
        if (sd_expr_is_zero(e) && sd_expr_is_negative_number(x)) {
            sd__hand_herr(R, start, "0 to a negative power");
            return NULL;
        }
        e = sd_expr_pow(R->ctx, e, x);
        if (!e) return sd__hand_hnull(R, start);
    }
    return e;
}

/* Skips '*' '\cdot' '\times' (and the Unicode middle dot) between factors;
 * returns 1 for '/', 0 otherwise, -1 at the end of the product. */
/* 1 if the line from off on has an '=' (before a row break). */
static int line_has_eq(const hr *R, size_t off)
{
    for (; off < R->len && R->t[off] != '\n'; off++) {
        if (R->t[off] == '=') return 1;
        if (sd__hand_at_newrow(R, off) || R->t[off] == END_MARK) return 0;
    }
    return 0;
}

static int product_op(hr *R)
{
    size_t before = R->pos, k;
    sd__hand_skip_ws(R);
    /* Equations one per line without \\: after the '=', a line break before
     * a line with its own '=' ends the equation (no product across it). */
    if (R->chain_has_eq && R->depth == 1)
        for (k = before; k < R->pos; k++)
            if (R->t[k] == '\n') {
                if (!line_has_eq(R, R->pos)) break;
                R->ended_by_newline = 1;
                return -1;
            }
    if (R->pos >= R->len) return -1;
    if (R->t[R->pos] == '*') {
        R->pos++;
        return 0;
    }
    if (R->t[R->pos] == '/') {
        R->pos++;
        return 1;
    }
    if (sd__hand_at_cmd(R, R->pos, "cdot") || sd__hand_at_cmd(R, R->pos, "times")) {
        R->pos += 1 + sd__hand_cmd_len(R, R->pos);
        return 0;
    }
    if (R->pos + 1 < R->len && (unsigned char)R->t[R->pos] == 0xC2 &&
        (unsigned char)R->t[R->pos + 1] == 0xB7) {
        R->pos += 2;
        return 0;
    }
    return starts_primary(R) ? 0 : -1;
}

static sd_expr *parse_term(hr *R)
{
    size_t start = R->pos;
    sd_expr *e = parse_factor(R);
    int op;
    while (e && (op = product_op(R)) >= 0) {
        size_t at = R->pos;
        sd_expr *f;
        sd__hand_skip_ws(R);
        f = parse_factor(R);
        if (!f) return NULL;
        if (op == 1 && sd_expr_is_zero(f)) {
            sd__hand_herr(R, at, "division by zero");
            return NULL;
        }
        e = op == 1 ? sd_expr_div(R->ctx, e, f) : sd_expr_mul(R->ctx, e, f);
        if (!e) return sd__hand_hnull(R, start);
    }
    return e;
}

/* 1 and the sign for '+', '-' or the Unicode minus at pos. */
static int add_op(hr *R, int *neg)
{
    if (R->pos < R->len && (R->t[R->pos] == '+' || R->t[R->pos] == '-')) {
        *neg = R->t[R->pos] == '-';
        R->pos++;
        return 1;
    }
    if (sd__hand_at_unicode_minus(R, R->pos)) {
        *neg = 1;
        R->pos += 3;
        return 1;
    }
    return 0;
}

sd_expr *sd__hand_parse_sum(hr *R)
{
    size_t start = R->pos;
    sd_expr *e = NULL;
    int neg = 0;
    if (++R->depth > HAND_MAX_DEPTH) {
        sd__hand_herr(R, start, "expression nested too deeply (more than %d levels)",
                      HAND_MAX_DEPTH);
        return NULL;
    }
    sd__hand_skip_ws(R);
    add_op(R, &neg);
    for (;;) {
        sd_expr *t;
        sd__hand_skip_ws(R);
        t = parse_term(R);
        if (!t) {
            R->depth--;
            return NULL;
        }
        e = e ? (neg ? sd_expr_sub(R->ctx, e, t) : sd_expr_add(R->ctx, e, t))
              : (neg ? sd_expr_neg(R->ctx, t) : t);
        if (!e) {
            R->depth--;
            return sd__hand_hnull(R, start);
        }
        sd__hand_skip_ws(R);
        /* `\\ &+ ...`: the sum goes on in the next row of an aligned block */
        if (!R->in_matrix && sd__hand_at_newrow(R, R->pos)) {
            size_t nx = sd__hand_after_row(R);
            if (nx < R->len &&
                (R->t[nx] == '+' || R->t[nx] == '-' || sd__hand_at_unicode_minus(R, nx)))
                R->pos = nx;
        }
        if (!add_op(R, &neg)) break;
    }
    R->depth--;
    return e;
}
