/*
 * hand.c -- reads a person's hand derivation: lines of the text syntax
 * (`tau[1] = ...`, `M[1,2] = ...`) through the expression parser sd_parse,
 * and LaTeX as people write it through the reader below.
 *
 * The LaTeX reader works on a copy of the text in which everything that is
 * not mathematics is blanked (comments, prose outside $...$ when the text
 * has delimiters, the premises before a \longrightarrow), so that every
 * offset is still the offset in the person's file and messages point at
 * what they wrote.
 *
 * Names: a letter, a Greek letter (\theta) or \ell (read as l), with an
 * optional subscript, dotted or not, is looked up in the model as
 * base+subscript and base_subscript (\theta_1 and \theta_{1} -> theta1 or
 * theta_1), +_dot/_ddot for \dot/\ddot.  A run of letters is a product of
 * one-letter names (m g l) unless a longer prefix is one of the model's names.
 * Names the model does not have: \tau, u, F, f, Q stand for the generalized
 * force (subscript: which coordinate); M_{ij}, C_{ij}, G_i, D_i, V_i and T
 * (K), U (P), L (\mathcal{L}) for entries.  They become placeholder symbols
 * with names no model can have ("__h..."), resolved once an equation is read.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "teach/teach_internal.h"

#define HAND_MAX_LEN ((size_t)1 << 20)
#define HAND_MAX_DEPTH 100
#define HAND_MAX_SIDES 8
#define HAND_MAX_PH 1024
#define NAME_LEN 64
/* A math delimiter ($$, \[, ...) becomes END_MARK and blanks: the end of a
 * formula ends an equation, even when the next one follows on the next line. */
#define END_MARK '\x1e'

typedef struct placeholder {
    sd_expr *sym;
    int input;       /* 1: a generalized force; 0: an entry designator */
    size_t index;    /* input: coordinate + 1, 0 for "by order" */
    char base[8];    /* input: as written (\tau and u are two forces) */
    hand_kind kind;  /* designator */
    size_t i, j;
    sd_expr *given;  /* designator: the value the text gave it (for later uses) */
} placeholder;

/* An abbreviation the text defines (w1 = ..., as `symdyn text` and `latex`
 * print shared subexpressions of big models), usable after its definition. */
typedef struct hdef {
    char name[NAME_LEN];
    sd_expr *value;
} hdef;

typedef struct hr {
    sd_ctx *ctx;
    const sd_model *m;
    size_t n;
    const char *path;
    const char *orig;
    char *t; /* masked copy, NUL-terminated */
    size_t len, pos;
    int depth, in_matrix;
    int chain_has_eq; /* the equation being read has had its '=' */
    int ended_by_newline; /* ... and has ended at a line break */
    placeholder *ph; /* HAND_MAX_PH of them, from the context */
    size_t nph;
    hand_list *out;
    hdef *defs;
    size_t ndefs, capdefs;
    size_t next_order;
    /* line/column cache: offsets are mostly asked for in increasing order */
    size_t lc_off;
    int lc_line, lc_col;
} hr;

static void linecol(hr *R, size_t off, int *line, int *col)
{
    size_t i;
    if (off > R->len) off = R->len;
    if (off < R->lc_off) {
        R->lc_off = 0;
        R->lc_line = 1;
        R->lc_col = 1;
    }
    for (i = R->lc_off; i < off; i++) {
        if (R->orig[i] == '\n') {
            R->lc_line++;
            R->lc_col = 1;
        } else {
            R->lc_col++;
        }
    }
    R->lc_off = off;
    *line = R->lc_line;
    *col = R->lc_col;
}

static int herr(hr *R, size_t off, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int herr(hr *R, size_t off, const char *fmt, ...)
{
    char msg[1400];
    va_list ap;
    int line, col;
    sd_status st = sd_ctx_status(R->ctx);
    /* Out of memory or budget: that is the error, not the syntax. */
    if (st == SD_ENOMEM || st == SD_EBUDGET) return -1;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    linecol(R, off, &line, &col);
    sd_ctx_clear_error(R->ctx);
    sd_ctx_error_at(R->ctx, SD_EPARSE, line, col, "%s:%d:%d: error: %s", R->path, line, col, msg);
    return -1;
}

/* A builder returned NULL: the status says why (or we say it). */
static sd_expr *hnull(hr *R, size_t off)
{
    sd_status st = sd_ctx_status(R->ctx);
    if (st == SD_OK) {
        herr(R, off, "cannot build this expression");
    } else if (st != SD_ENOMEM && st != SD_EBUDGET && st != SD_EPARSE &&
               strncmp(sd_ctx_errmsg(R->ctx), R->path, strlen(R->path)) != 0) {
        /* a domain error or overflow of the core: same message, with where */
        char msg[400];
        int line, col;
        snprintf(msg, sizeof msg, "%s", sd_ctx_errmsg(R->ctx));
        linecol(R, off, &line, &col);
        sd_ctx_clear_error(R->ctx);
        sd_ctx_error_at(R->ctx, st, line, col, "%s:%d:%d: error: %s", R->path, line, col, msg);
    }
    return NULL;
}

/* What is at off, for messages. */
static void describe(const hr *R, size_t off, char *buf, size_t n)
{
    const char *t = R->t;
    unsigned char ch;
    if (off >= R->len) {
        snprintf(buf, n, "end of input");
        return;
    }
    ch = (unsigned char)t[off];
    if (ch == 0x1e) {
        snprintf(buf, n, "the end of the formula");
    } else if (ch == '\\') {
        size_t k = off + 1;
        while (k < R->len && k - off < 30 &&
               ((t[k] >= 'a' && t[k] <= 'z') || (t[k] >= 'A' && t[k] <= 'Z')))
            k++;
        if (k == off + 1 && k < R->len) k++;
        snprintf(buf, n, "'%.*s'", (int)(k - off), t + off);
    } else if (ch > ' ' && ch < 127) {
        snprintf(buf, n, "'%c'", ch);
    } else {
        snprintf(buf, n, "byte 0x%02x", ch);
    }
}

/* ------------------------------------------------------------------------ */
/* Lexical helpers                                                           */

static int is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
static int is_digit(char c) { return c >= '0' && c <= '9'; }

/* Length of the command word at off (t[off] == '\\'), 0 if none. */
static size_t cmd_len(const hr *R, size_t off)
{
    size_t k = off + 1;
    if (off >= R->len || R->t[off] != '\\') return 0;
    while (k < R->len && is_alpha(R->t[k])) k++;
    return k - off - 1;
}

/* 1 if the command \name is at off. */
static int at_cmd(const hr *R, size_t off, const char *name)
{
    size_t n = strlen(name);
    return cmd_len(R, off) == n && memcmp(R->t + off + 1, name, n) == 0;
}

static int cmd_in(const hr *R, size_t off, const char *const *names)
{
    for (; *names; names++)
        if (at_cmd(R, off, *names)) return 1;
    return 0;
}

static const char *const SPACE_CMDS[] = {"quad", "qquad", "displaystyle", "textstyle",
                                         "nonumber", "notag", NULL};
static const char *const ARROWS[] = {"longrightarrow", "Longrightarrow", "rightarrow",
                                     "Rightarrow", "implies", NULL};
static const char *const SIZE_CMDS[] = {"left", "right", "bigl", "bigr", "Bigl", "Bigr",
                                        "biggl", "biggr", "Biggl", "Biggr", "big", "Big",
                                        "bigg", "Bigg", NULL};
static const char *const GREEK[] = {
    "alpha", "beta", "gamma", "delta", "epsilon", "varepsilon", "zeta", "eta", "theta",
    "vartheta", "iota", "kappa", "lambda", "mu", "nu", "xi", "rho", "varrho", "sigma",
    "tau", "upsilon", "phi", "varphi", "chi", "psi", "omega", "Gamma", "Delta", "Theta",
    "Lambda", "Xi", "Sigma", "Upsilon", "Phi", "Psi", "Omega", "ell", NULL};

/* U+2212 MINUS SIGN, as pasted from PDFs: 3 bytes. */
static int at_unicode_minus(const hr *R, size_t off)
{
    return off + 2 < R->len && (unsigned char)R->t[off] == 0xE2 &&
           (unsigned char)R->t[off + 1] == 0x88 && (unsigned char)R->t[off + 2] == 0x92;
}

/* Skips a {...} group without reading it (for \label, \tag). */
static void skip_braced(hr *R)
{
    int lvl = 0;
    while (R->pos < R->len && (R->t[R->pos] == ' ' || R->t[R->pos] == '\n')) R->pos++;
    if (R->pos >= R->len || R->t[R->pos] != '{') return;
    for (; R->pos < R->len; R->pos++) {
        if (R->t[R->pos] == '{') lvl++;
        else if (R->t[R->pos] == '}' && --lvl == 0) {
            R->pos++;
            return;
        }
    }
}

/* Skips white space, spacing commands and (outside matrices) alignment tabs. */
static void skip_ws(hr *R)
{
    for (;;) {
        char c = R->pos < R->len ? R->t[R->pos] : 0;
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '~' || c == '\f' ||
            c == '\v' || (c == '&' && !R->in_matrix)) {
            R->pos++;
            continue;
        }
        if (c == '\\' && R->pos + 1 < R->len) {
            char d = R->t[R->pos + 1];
            if (d == ',' || d == ';' || d == ':' || d == '!' || d == ' ') {
                R->pos += 2;
                continue;
            }
            if (cmd_in(R, R->pos, SPACE_CMDS)) {
                R->pos += 1 + cmd_len(R, R->pos);
                continue;
            }
            if (at_cmd(R, R->pos, "label") || at_cmd(R, R->pos, "tag")) {
                R->pos += 1 + cmd_len(R, R->pos);
                skip_braced(R);
                continue;
            }
        }
        return;
    }
}

static int at_newrow(const hr *R, size_t off)
{
    return off + 1 < R->len && R->t[off] == '\\' && R->t[off + 1] == '\\';
}

/* After a row break `\\`: the offset of the next significant character. */
static size_t after_row(hr *R)
{
    size_t save = R->pos, r;
    R->pos += 2;
    skip_ws(R);
    r = R->pos;
    R->pos = save;
    return r;
}

/* ------------------------------------------------------------------------ */
/* Names                                                                     */

static const char *const INPUT_BASES[] = {"tau", "u", "F", "f", "Q", NULL};

static int in_list(const char *s, const char *const *list)
{
    for (; *list; list++)
        if (strcmp(s, *list) == 0) return 1;
    return 0;
}

/* The placeholder symbol for an input or designator (created on first use). */
static sd_expr *placeholder_sym(hr *R, size_t off, int input, const char *base, size_t index,
                                hand_kind kind, size_t i, size_t j)
{
    char name[80];
    size_t k;
    for (k = 0; k < R->nph; k++) {
        placeholder *p = &R->ph[k];
        if (p->input == input &&
            (input ? p->index == index && strcmp(p->base, base) == 0
                   : (p->kind == kind && p->i == i && p->j == j)))
            return p->sym;
    }
    if (R->nph == HAND_MAX_PH) {
        herr(R, off, "too many different generalized forces and entries (more than %d)",
             HAND_MAX_PH);
        return NULL;
    }
    if (input)
        snprintf(name, sizeof name, "__hin_%s_%zu", base, index);
    else
        snprintf(name, sizeof name, "__hent_%d_%zu_%zu", (int)kind, i, j);
    R->ph[R->nph].sym = sd_expr_sym(R->ctx, name);
    if (!R->ph[R->nph].sym) return hnull(R, off);
    R->ph[R->nph].input = input;
    R->ph[R->nph].index = index;
    snprintf(R->ph[R->nph].base, sizeof R->ph[R->nph].base, "%s", input ? base : "");
    R->ph[R->nph].kind = kind;
    R->ph[R->nph].i = i;
    R->ph[R->nph].j = j;
    R->ph[R->nph].given = NULL;
    return R->ph[R->nph++].sym;
}

static const placeholder *find_ph(const hr *R, const sd_expr *sym)
{
    size_t k;
    for (k = 0; k < R->nph; k++)
        if (R->ph[k].sym == sym) return &R->ph[k];
    return NULL;
}

static sd_expr *find_def(const hr *R, const char *name, size_t len)
{
    size_t k;
    for (k = R->ndefs; k-- > 0;)
        if (strlen(R->defs[k].name) == len && memcmp(R->defs[k].name, name, len) == 0)
            return R->defs[k].value;
    return NULL;
}

/* A model name or an abbreviation defined before. */
static sd_expr *lookup_any(const hr *R, const char *name, size_t len)
{
    sd_expr *e = sd_model_lookup(R->m, name, len);
    return e ? e : find_def(R, name, len);
}

static int add_def(hr *R, size_t off, const char *name, size_t len, sd_expr *value)
{
    if (len == 0 || len >= NAME_LEN) return herr(R, off, "name too long");
    /* lookups are linear: bounded so that no input makes them quadratic for long */
    if (R->ndefs == 50000) return herr(R, off, "more than 50000 abbreviations");
    if (sd__teach_grow(R->ctx, (void **)&R->defs, &R->capdefs, R->ndefs + 1, sizeof *R->defs))
        return -1;
    memcpy(R->defs[R->ndefs].name, name, len);
    R->defs[R->ndefs].name[len] = 0;
    R->defs[R->ndefs].value = value;
    R->ndefs++;
    return 0;
}

static sd_expr *lookup2(const hr *R, const char *a, const char *b, const char *c)
{
    char name[3 * NAME_LEN + 8];
    snprintf(name, sizeof name, "%s%s%s", a, b, c);
    return lookup_any(R, name, strlen(name));
}

/* The model's names, for "unknown name" messages. */
static void names_list(const hr *R, char *buf, size_t n)
{
    size_t i, used = 0;
    buf[0] = 0;
#define PUT(...)                                                                  \
    do {                                                                          \
        int w_ = snprintf(buf + used, n - used, __VA_ARGS__);                     \
        if (w_ < 0 || (size_t)w_ >= n - used) {                                   \
            if (n > 4) memcpy(buf + n - 4, "...", 4);                             \
            return;                                                               \
        }                                                                         \
        used += (size_t)w_;                                                       \
    } while (0)
    PUT("coordinates");
    for (i = 0; i < R->n; i++) PUT("%s %s", i ? "," : "", sd_expr_name(sd_model_q(R->m, i)));
    PUT(" (their velocities and accelerations with \\dot, \\ddot or _dot, _ddot)");
    if (sd_model_nparams(R->m)) {
        PUT("; parameters");
        for (i = 0; i < sd_model_nparams(R->m); i++)
            PUT("%s %s", i ? "," : "", sd_expr_name(sd_model_param(R->m, i)));
    }
    PUT("; \\tau, \\tau_i or u (F, f, Q where the model has no such name) for the "
        "generalized force");
#undef PUT
}

/* Numeric subscript "12" -> 12; -1 if not all digits (or too long). */
static long sub_number(const char *sub)
{
    long v = 0;
    size_t k;
    if (!sub[0] || strlen(sub) > 4) return -1;
    for (k = 0; sub[k]; k++) {
        if (!is_digit(sub[k])) return -1;
        v = v * 10 + (sub[k] - '0');
    }
    return v;
}

/* Two indices of a matrix entry from "12", "1,2" or "1 2"; 0 if not. */
static int sub_pair(const char *sub, size_t n, size_t *i, size_t *j)
{
    long a, b;
    const char *comma = strchr(sub, ',');
    if (comma) {
        char x[8], y[8];
        size_t la = (size_t)(comma - sub);
        if (la == 0 || la >= sizeof x || strlen(comma + 1) >= sizeof y) return 0;
        memcpy(x, sub, la);
        x[la] = 0;
        strcpy(y, comma + 1);
        a = sub_number(x);
        b = sub_number(y);
    } else {
        if (strlen(sub) != 2) return 0;
        a = sub[0] - '0';
        b = sub[1] - '0';
        if (!is_digit(sub[0]) || !is_digit(sub[1])) return 0;
    }
    if (a < 1 || b < 1 || (size_t)a > n || (size_t)b > n) return 0;
    *i = (size_t)a - 1;
    *j = (size_t)b - 1;
    return 1;
}

/* Resolves a LaTeX name: base (letters, \ell already read as l), subscript
 * (flattened, may be ""), dots 0/1/2. */
static sd_expr *resolve_name(hr *R, size_t off, const char *base, const char *sub, int dots)
{
    const char *suffix = dots == 2 ? "_ddot" : dots == 1 ? "_dot" : "";
    char both[2 * NAME_LEN + 2];
    sd_expr *e = NULL;
    hand_kind kind;
    if (sub[0]) {
        snprintf(both, sizeof both, "%s%s", base, sub);
        e = lookup2(R, both, "", suffix);
        if (!e) {
            snprintf(both, sizeof both, "%s_%s", base, sub);
            e = lookup2(R, both, "", suffix);
        }
    } else {
        e = lookup2(R, base, "", suffix);
    }
    if (e) return e;
    if (!dots && in_list(base, INPUT_BASES)) {
        long k = sub_number(sub);
        if (k > 0 && (size_t)k > R->n) {
            herr(R, off, "%s_%s: the model has %zu coordinate%s", base, sub, R->n,
                 R->n == 1 ? "" : "s");
            return NULL;
        }
        return placeholder_sym(R, off, 1, base, k > 0 ? (size_t)k : 0, HK_TAU, 0, 0);
    }
    if (!dots && strlen(base) == 1) {
        size_t i = 0, j = 0;
        char b = base[0];
        if ((b == 'M' || b == 'C') && sub_pair(sub, R->n, &i, &j))
            return placeholder_sym(R, off, 0, "", 0, b == 'M' ? HK_M : HK_C, i, j);
        if (b == 'G' || b == 'D' || b == 'V') {
            long k = sub_number(sub);
            if (k >= 1 && (size_t)k <= R->n) {
                kind = b == 'G' ? HK_G : b == 'D' ? HK_D : HK_V;
                return placeholder_sym(R, off, 0, "", 0, kind, (size_t)k - 1, 0);
            }
        }
        if (!sub[0] && (b == 'T' || b == 'K'))
            return placeholder_sym(R, off, 0, "", 0, HK_T, 0, 0);
        if (!sub[0] && (b == 'U' || b == 'P'))
            return placeholder_sym(R, off, 0, "", 0, HK_U, 0, 0);
        if (!sub[0] && b == 'L') return placeholder_sym(R, off, 0, "", 0, HK_L, 0, 0);
    }
    {
        char names[700];
        names_list(R, names, sizeof names);
        herr(R, off, "unknown name '%s%s%s%s%s'; the model's names are: %s",
             dots == 2 ? "\\ddot{" : dots == 1 ? "\\dot{" : "", base, dots ? "}" : "",
             sub[0] ? "_" : "", sub, names);
    }
    return NULL;
}

/* \mathit{word} / \mathrm{word} at pos (the printer's long names, with
 * \_ for '_'): the word into w; 0, or -1 if not well formed. */
static int read_word_cmd(hr *R, char *w, size_t n)
{
    size_t used = 0, start = R->pos;
    R->pos += 1 + cmd_len(R, R->pos);
    while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
    if (R->pos >= R->len || R->t[R->pos] != '{') return herr(R, start, "expected '{'");
    R->pos++;
    for (;;) {
        char c = R->pos < R->len ? R->t[R->pos] : 0;
        if (c == '}') {
            R->pos++;
            break;
        }
        if (c == '\\' && R->pos + 1 < R->len && R->t[R->pos + 1] == '_') {
            c = '_';
            R->pos++;
        } else if (!is_alpha(c) && !is_digit(c)) {
            char d[40];
            describe(R, R->pos, d, sizeof d);
            return herr(R, R->pos, "unexpected %s in a name", d);
        }
        if (used + 1 >= n) return herr(R, start, "name too long");
        w[used++] = c;
        R->pos++;
    }
    w[used] = 0;
    if (!used) return herr(R, start, "empty name");
    return 0;
}

/* Reads a subscript after '_' into sub (flattened: "{1}" -> "1",
 * "{\ell}" -> "l", "{1,2}" -> "1,2"). */
static int read_sub(hr *R, char *sub, size_t n)
{
    size_t used = 0, start = R->pos;
    int braced;
    R->pos++; /* '_' */
    while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
    braced = R->pos < R->len && R->t[R->pos] == '{';
    if (braced) R->pos++;
    for (;;) {
        char c = R->pos < R->len ? R->t[R->pos] : 0;
        if (braced && c == '}') {
            R->pos++;
            break;
        }
        if (c == '\\' && (at_cmd(R, R->pos, "mathrm") || at_cmd(R, R->pos, "mathit"))) {
            char w[NAME_LEN];
            size_t wl;
            if (read_word_cmd(R, w, sizeof w)) return -1;
            wl = strlen(w);
            if (wl >= n - used) return herr(R, start, "subscript too long");
            memcpy(sub + used, w, wl);
            used += wl;
        } else if (c == '\\') {
            size_t cl = cmd_len(R, R->pos);
            const char *w = R->t + R->pos + 1;
            if (cl == 3 && memcmp(w, "ell", 3) == 0) w = "l", cl = 1;
            if (cl == 0 || cl >= n - used) return herr(R, R->pos, "unexpected subscript");
            memcpy(sub + used, w, cl);
            used += cl;
            R->pos += 1 + cmd_len(R, R->pos);
        } else if (is_alpha(c) || is_digit(c) || (braced && c == ',')) {
            if (used + 1 >= n) return herr(R, start, "subscript too long");
            sub[used++] = c;
            R->pos++;
        } else if (braced && c == ' ') {
            R->pos++;
        } else {
            if (braced || used == 0) {
                char d[40];
                describe(R, R->pos, d, sizeof d);
                return herr(R, R->pos, "unexpected %s in a subscript", d);
            }
            break;
        }
        if (!braced) break; /* x_12 is x_1 times 2, as TeX reads it */
    }
    sub[used] = 0;
    if (used == 0) return herr(R, start, "empty subscript");
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Expressions                                                               */

static sd_expr *parse_sum(hr *R);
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
    return cmd_in(R, R->pos, FUNC_CMDS) || cmd_in(R, R->pos, GREEK) ||
           at_cmd(R, R->pos, "mathit") ||
           at_cmd(R, R->pos, "frac") || at_cmd(R, R->pos, "dfrac") ||
           at_cmd(R, R->pos, "tfrac") || at_cmd(R, R->pos, "sqrt") ||
           at_cmd(R, R->pos, "dot") || at_cmd(R, R->pos, "ddot") || at_cmd(R, R->pos, "pi") ||
           at_cmd(R, R->pos, "mathcal") || at_cmd(R, R->pos, "left") ||
           at_cmd(R, R->pos, "bigl") || at_cmd(R, R->pos, "Bigl") ||
           at_cmd(R, R->pos, "biggl") || at_cmd(R, R->pos, "Biggl") ||
           at_cmd(R, R->pos, "big") || at_cmd(R, R->pos, "Big") ||
           at_cmd(R, R->pos, "bigg") || at_cmd(R, R->pos, "Bigg");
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
            herr(R, s, "number '%.*s' out of range", (int)(R->pos - s > 40 ? 40 : R->pos - s),
                 R->t + s);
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
    if (cmd_in(R, R->pos, SIZE_CMDS) && !at_cmd(R, R->pos, "right") &&
        !at_cmd(R, R->pos, "bigr") && !at_cmd(R, R->pos, "Bigr") &&
        !at_cmd(R, R->pos, "biggr") && !at_cmd(R, R->pos, "Biggr")) {
        R->pos += 1 + cmd_len(R, R->pos);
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
    skip_ws(R);
    if (cmd_in(R, R->pos, SIZE_CMDS)) {
        R->pos += 1 + cmd_len(R, R->pos);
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
    describe(R, R->pos, d, sizeof d);
    {
        int line, col;
        linecol(R, open_off, &line, &col);
        return herr(R, R->pos, "expected '%c' to close the bracket at %d:%d, got %s", close,
                    line, col, d);
    }
}

static sd_expr *parse_group(hr *R)
{
    size_t open_off = R->pos;
    char close = open_bracket(R);
    sd_expr *e;
    if (!close) return NULL;
    if (++R->depth > HAND_MAX_DEPTH) {
        herr(R, open_off, "brackets nested too deeply (more than %d)", HAND_MAX_DEPTH);
        return NULL;
    }
    e = parse_sum(R);
    R->depth--;
    if (!e) return NULL;
    if (close_bracket(R, close, open_off)) return NULL;
    return e;
}

/* \frac / \sqrt argument: {expr} or a single digit or letter. */
static sd_expr *parse_arg(hr *R)
{
    skip_ws(R);
    if (R->pos < R->len && R->t[R->pos] == '{') return parse_group(R);
    if (R->pos < R->len && is_digit(R->t[R->pos])) {
        size_t s = R->pos++;
        return sd_parse(R->ctx, R->t + s, 1, NULL);
    }
    if (R->pos < R->len && (is_alpha(R->t[R->pos]) || R->t[R->pos] == '\\')) {
        /* \frac\frac\frac... nests without brackets: counted like them */
        sd_expr *e;
        if (++R->depth > HAND_MAX_DEPTH) {
            herr(R, R->pos, "expression nested too deeply (more than %d levels)",
                 HAND_MAX_DEPTH);
            return NULL;
        }
        e = parse_factor(R);
        R->depth--;
        return e;
    }
    {
        char d[40];
        describe(R, R->pos, d, sizeof d);
        herr(R, R->pos, "expected an argument in braces, got %s", d);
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
    if (at_cmd(R, R->pos, "dot") || at_cmd(R, R->pos, "ddot")) {
        dots = at_cmd(R, R->pos, "ddot") ? 2 : 1;
        R->pos += 1 + cmd_len(R, R->pos);
        while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        if (R->pos < R->len && R->t[R->pos] == '{') {
            braced_dot = 1;
            R->pos++;
            while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        }
    }
    if (at_cmd(R, R->pos, "mathit") || at_cmd(R, R->pos, "mathrm")) {
        if (read_word_cmd(R, base, sizeof base)) return NULL;
    } else if (R->pos < R->len && R->t[R->pos] == '\\' && cmd_in(R, R->pos, GREEK)) {
        size_t cl = cmd_len(R, R->pos);
        if (cl >= sizeof base) cl = sizeof base - 1;
        memcpy(base, R->t + R->pos + 1, cl);
        base[cl] = 0;
        if (strcmp(base, "ell") == 0) strcpy(base, "l");
        R->pos += 1 + cmd_len(R, R->pos);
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
                    whole = in_list(word, GREEK) || in_list(word, INPUT_BASES);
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
            if (lookup2(R, with, "", dots == 2 ? "_ddot" : dots == 1 ? "_dot" : "")) {
                strcpy(base, with);
                R->pos += dig;
            }
        }
    } else {
        char d[40];
        describe(R, R->pos, d, sizeof d);
        herr(R, R->pos, "expected a name after \\dot or \\ddot, got %s", d);
        return NULL;
    }
    if (R->pos < R->len && R->t[R->pos] == '_' && read_sub(R, sub, sizeof sub)) return NULL;
    if (braced_dot) {
        while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
        if (R->pos >= R->len || R->t[R->pos] != '}') {
            char d[40];
            describe(R, R->pos, d, sizeof d);
            herr(R, R->pos, "expected '}' to close \\%s{, got %s", dots == 2 ? "ddot" : "dot",
                 d);
            return NULL;
        }
        R->pos++;
        if (!sub[0] && R->pos < R->len && R->t[R->pos] == '_' && read_sub(R, sub, sizeof sub))
            return NULL;
    }
    if (!dots && !sub[0] && strcmp(base, "pi") == 0 && !sd_model_lookup(R->m, "pi", 2))
        return sd_expr_pi(R->ctx);
    return resolve_name(R, start, base, sub, dots);
}

/* \sin x, \sin^2 x, \sin(x), \sin\left(x\right), \operatorname{sign}(x). */
static sd_expr *parse_function(hr *R, sd_fn fn, size_t start)
{
    sd_expr *power = NULL, *arg, *f;
    skip_ws(R);
    if (R->pos < R->len && R->t[R->pos] == '^') {
        R->pos++;
        power = parse_arg(R);
        if (!power) return NULL;
        skip_ws(R);
    }
    if (R->pos < R->len &&
        (R->t[R->pos] == '(' || R->t[R->pos] == '[' || R->t[R->pos] == '{' ||
         (R->t[R->pos] == '\\' && cmd_in(R, R->pos, SIZE_CMDS)))) {
        arg = parse_group(R);
        if (!arg) {
            if (sd_ctx_status(R->ctx) == SD_OK) herr(R, R->pos, "expected an argument");
            return NULL;
        }
    } else {
        /* Without brackets the argument is one (optionally numbered) name:
         * \sin q_2 \ddot{q}_1 is sin(q2) * q2_ddot, \cos 2\theta is cos(2 theta). */
        sd_expr *k = NULL;
        if (R->pos < R->len && is_digit(R->t[R->pos])) {
            k = parse_number(R);
            if (!k) return NULL;
            skip_ws(R);
        }
        if (R->pos < R->len && (is_alpha(R->t[R->pos]) || at_cmd(R, R->pos, "dot") ||
                                at_cmd(R, R->pos, "ddot") || cmd_in(R, R->pos, GREEK) ||
                                at_cmd(R, R->pos, "mathit"))) {
            arg = parse_name(R);
            if (!arg) return NULL;
            if (k) arg = sd_expr_mul(R->ctx, k, arg);
        } else if (k) {
            arg = k;
        } else {
            char d[40];
            describe(R, R->pos, d, sizeof d);
            herr(R, R->pos, "expected the argument of the function, got %s", d);
            return NULL;
        }
    }
    f = sd_expr_func(R->ctx, fn, arg);
    if (f && power) f = sd_expr_pow(R->ctx, f, power);
    return f ? f : hnull(R, start);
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
        (c == '\\' && (cmd_in(R, R->pos, SIZE_CMDS) ||
                       (R->pos + 1 < R->len && R->t[R->pos + 1] == '{')))) {
        sd_expr *g = parse_group(R);
        if (!g && sd_ctx_status(R->ctx) == SD_OK) {
            describe(R, R->pos, d, sizeof d);
            herr(R, R->pos, "unexpected %s", d);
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
        size_t cl = cmd_len(R, R->pos);
        if (at_cmd(R, R->pos, "frac") || at_cmd(R, R->pos, "dfrac") ||
            at_cmd(R, R->pos, "tfrac")) {
            sd_expr *a, *b;
            R->pos += 1 + cl;
            a = parse_arg(R);
            if (!a) return NULL;
            b = parse_arg(R);
            if (!b) return NULL;
            if (sd_expr_is_zero(b)) {
                herr(R, start, "division by zero");
                return NULL;
            }
            a = sd_expr_div(R->ctx, a, b);
            return a ? a : hnull(R, start);
        }
        if (at_cmd(R, R->pos, "sqrt")) {
            sd_expr *a;
            R->pos += 1 + cl;
            a = parse_arg(R);
            if (a) a = sd_expr_sqrt(R->ctx, a);
            return a ? a : hnull(R, start);
        }
        if (at_cmd(R, R->pos, "mathit") || at_cmd(R, R->pos, "mathrm")) {
            /* \mathrm{sgn} is a function, anything else a long name */
            size_t k = R->pos + 1 + cl, e;
            while (k < R->len && R->t[k] == ' ') k++;
            e = k + 1;
            while (e < R->len && is_alpha(R->t[e])) e++;
            if (!(at_cmd(R, R->pos, "mathrm") && k < R->len && R->t[k] == '{' && e < R->len &&
                  R->t[e] == '}' && fn_by_name(R->t + k + 1, e - k - 1, &fn)))
                return parse_name(R);
        }
        if (at_cmd(R, R->pos, "operatorname") || at_cmd(R, R->pos, "mathrm")) {
            size_t s, e;
            R->pos += 1 + cl;
            skip_ws(R);
            if (R->pos >= R->len || R->t[R->pos] != '{') {
                herr(R, R->pos, "expected '{' after \\%.*s", (int)cl, R->t + start + 1);
                return NULL;
            }
            s = ++R->pos;
            while (R->pos < R->len && is_alpha(R->t[R->pos])) R->pos++;
            e = R->pos;
            if (R->pos >= R->len || R->t[R->pos] != '}' || !fn_by_name(R->t + s, e - s, &fn)) {
                herr(R, s, "unknown function '%.*s' (known: sin cos tan exp log ln sgn sign)",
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
        if (at_cmd(R, R->pos, "mathcal")) {
            R->pos += 1 + cl;
            skip_ws(R);
            if (R->pos + 2 < R->len && R->t[R->pos] == '{' && R->t[R->pos + 1] == 'L' &&
                R->t[R->pos + 2] == '}') {
                R->pos += 3;
                return placeholder_sym(R, start, 0, "", 0, HK_L, 0, 0);
            }
            herr(R, start, "only \\mathcal{L} (the Lagrangian) is understood");
            return NULL;
        }
        if (at_cmd(R, R->pos, "dot") || at_cmd(R, R->pos, "ddot") || cmd_in(R, R->pos, GREEK) ||
            at_cmd(R, R->pos, "pi"))
            return parse_name(R);
        if (at_cmd(R, R->pos, "begin")) {
            herr(R, start,
                 "a matrix or environment inside an expression; write a matrix as the whole "
                 "right side (M(q) = \\begin{bmatrix} ... \\end{bmatrix}) or one entry per "
                 "equation (M_{12} = ...)");
            return NULL;
        }
        if (cl > 0) {
            herr(R, start,
                 "unsupported LaTeX command '\\%.*s' (expected a term of an equation of "
                 "motion: names, numbers, \\frac, \\sin, \\cos, \\dot, \\ddot, brackets)",
                 (int)(cl > 30 ? 30 : cl), R->t + start + 1);
            return NULL;
        }
    }
    describe(R, R->pos, d, sizeof d);
    herr(R, R->pos, "unexpected %s, expected a term (a name, a number or a bracket)", d);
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
        skip_ws(R);
        if (R->pos < R->len && R->t[R->pos] == '{') {
            x = parse_group(R);
        } else if (R->pos < R->len && is_digit(R->t[R->pos])) {
            size_t s = R->pos++;
            x = sd_parse(R->ctx, R->t + s, 1, NULL);
        } else if (R->pos < R->len && (is_alpha(R->t[R->pos]) || R->t[R->pos] == '\\')) {
            x = parse_name(R);
        } else {
            char d[40];
            describe(R, R->pos, d, sizeof d);
            herr(R, R->pos, "expected an exponent after '^', got %s", d);
            return NULL;
        }
        if (!x) return NULL;
        if (sd_expr_is_zero(e) && sd_expr_is_negative_number(x)) {
            herr(R, start, "0 to a negative power");
            return NULL;
        }
        e = sd_expr_pow(R->ctx, e, x);
        if (!e) return hnull(R, start);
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
        if (at_newrow(R, off) || R->t[off] == END_MARK) return 0;
    }
    return 0;
}

static int product_op(hr *R)
{
    size_t before = R->pos, k;
    skip_ws(R);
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
    if (at_cmd(R, R->pos, "cdot") || at_cmd(R, R->pos, "times")) {
        R->pos += 1 + cmd_len(R, R->pos);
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
        skip_ws(R);
        f = parse_factor(R);
        if (!f) return NULL;
        if (op == 1 && sd_expr_is_zero(f)) {
            herr(R, at, "division by zero");
            return NULL;
        }
        e = op == 1 ? sd_expr_div(R->ctx, e, f) : sd_expr_mul(R->ctx, e, f);
        if (!e) return hnull(R, start);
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
    if (at_unicode_minus(R, R->pos)) {
        *neg = 1;
        R->pos += 3;
        return 1;
    }
    return 0;
}

static sd_expr *parse_sum(hr *R)
{
    size_t start = R->pos;
    sd_expr *e = NULL;
    int neg = 0;
    if (++R->depth > HAND_MAX_DEPTH) {
        herr(R, start, "expression nested too deeply (more than %d levels)", HAND_MAX_DEPTH);
        return NULL;
    }
    skip_ws(R);
    add_op(R, &neg);
    for (;;) {
        sd_expr *t;
        skip_ws(R);
        t = parse_term(R);
        if (!t) {
            R->depth--;
            return NULL;
        }
        e = e ? (neg ? sd_expr_sub(R->ctx, e, t) : sd_expr_add(R->ctx, e, t))
              : (neg ? sd_expr_neg(R->ctx, t) : t);
        if (!e) {
            R->depth--;
            return hnull(R, start);
        }
        skip_ws(R);
        /* `\\ &+ ...`: the sum goes on in the next row of an aligned block */
        if (!R->in_matrix && at_newrow(R, R->pos)) {
            size_t nx = after_row(R);
            if (nx < R->len &&
                (R->t[nx] == '+' || R->t[nx] == '-' || at_unicode_minus(R, nx)))
                R->pos = nx;
        }
        if (!add_op(R, &neg)) break;
    }
    R->depth--;
    return e;
}

/* ------------------------------------------------------------------------ */
/* Equations                                                                 */

static int add_item(hr *R, hand_kind kind, size_t i, size_t j, sd_expr *value, int homog,
                    int latex, size_t off)
{
    hand_list *l = R->out;
    size_t k;
    /* M_{12} = ... makes M_{12} usable later */
    if (kind != HK_TAU && kind != HK_T && kind != HK_U && kind != HK_L && R->nph < HAND_MAX_PH &&
        !placeholder_sym(R, off, 0, "", 0, kind, i, j))
        return -1;
    for (k = 0; k < R->nph; k++)
        if (!R->ph[k].input && R->ph[k].kind == kind && R->ph[k].i == i && R->ph[k].j == j)
            R->ph[k].given = value;
    if (sd__teach_grow(R->ctx, (void **)&l->v, &l->cap, l->n + 1, sizeof *l->v)) return -1;
    l->v[l->n].kind = kind;
    l->v[l->n].i = i;
    l->v[l->n].j = j;
    l->v[l->n].value = value;
    l->v[l->n].homogeneous = homog;
    l->v[l->n].latex = latex;
    l->v[l->n].off = off;
    linecol(R, off, &l->v[l->n].line, &l->v[l->n].col);
    l->n++;
    return 0;
}

/* The placeholder e is, if it is exactly one. */
static const placeholder *as_ph(const hr *R, const sd_expr *e)
{
    return sd_expr_kind(e) == SD_SYM ? find_ph(R, e) : NULL;
}

static const placeholder *contains_ph(hr *R, sd_expr *e, int input)
{
    size_t k;
    for (k = 0; k < R->nph; k++)
        if (R->ph[k].input == input && sd_expr_has(R->ctx, e, R->ph[k].sym)) return &R->ph[k];
    return NULL;
}

static const char *kind_letter(hand_kind k)
{
    static const char *const L[] = {"tau", "M", "C", "G", "D", "V", "T", "U", "L"};
    return L[k];
}

/* An equation of motion lhs = rhs: at most one generalized force, entered
 * linearly; value = the force expressed by the rest. */
static int equation_of_motion(hr *R, sd_expr *lhs, sd_expr *rhs, size_t off, size_t rhs_off)
{
    sd_ctx *ctx = R->ctx;
    sd_expr *E = sd_expr_sub(ctx, lhs, rhs), *value;
    const placeholder *in = NULL;
    size_t k, idx;
    int homog = 0;
    if (!E) return hnull(R, off), -1;
    for (k = 0; k < R->nph; k++) {
        if (!R->ph[k].input || !sd_expr_has(ctx, E, R->ph[k].sym)) continue;
        if (in) return herr(R, off, "two generalized forces in one equation");
        in = &R->ph[k];
    }
    /* entries given before (tau_1 = M_{11} \ddot{q}_1 + ..., as the printer
     * writes big models) stand for their values */
    for (k = 0; k < R->nph && E; k++) {
        if (R->ph[k].input || !R->ph[k].given || !sd_expr_has(ctx, E, R->ph[k].sym)) continue;
        E = sd_expr_subs(ctx, E, 1, &R->ph[k].sym, &R->ph[k].given);
    }
    if (!E) return hnull(R, off), -1;
    if (contains_ph(R, E, 0)) {
        const placeholder *p = contains_ph(R, E, 0);
        return herr(R, off,
                    "%s stands for an entry of the result; it must be alone on one side "
                    "(e.g. M_{12} = ...) or given before it is used",
                    kind_letter(p->kind));
    }
    if (in) {
        sd_expr *zero = sd_expr_int(ctx, 0);
        sd_expr *c = sd_expr_normal(ctx, sd_expr_diff(ctx, E, in->sym));
        sd_expr *rest = sd_expr_subs(ctx, E, 1, &in->sym, &zero);
        if (!c || !rest) return hnull(R, off), -1;
        if (!sd_expr_is_number(c) || sd_expr_is_zero(c) ||
            sd_expr_has(ctx, sd_expr_normal(ctx, rest), in->sym))
            return herr(R, off,
                        "the generalized force must enter the equation as a plain term "
                        "(like `... = \\tau_1`)");
        value = sd_expr_div(ctx, sd_expr_neg(ctx, rest), c);
        idx = in->index;
    } else {
        value = E;
        idx = 0;
        homog = 1;
    }
    if (!value) return hnull(R, off), -1;
    if (R->n == 0) return herr(R, off, "the model has no coordinates");
    if (idx == 0) /* by order, round again after the last (a second attempt) */
        idx = R->next_order % R->n + 1;
    R->next_order = idx;
    (void)rhs_off;
    return add_item(R, HK_TAU, idx - 1, 0, value, homog, 1, off);
}

/* side = side = ... ; entries get the last side, which must be plain. */
static int finish_chain(hr *R, sd_expr **side, size_t *soff, size_t k, size_t off)
{
    size_t s;
    int any_desig = 0;
    for (s = 0; s < k; s++) {
        const placeholder *p = as_ph(R, side[s]);
        if (p && !p->input) any_desig = 1;
    }
    if (any_desig) {
        sd_expr *value = side[k - 1];
        if (as_ph(R, value) || contains_ph(R, value, 0) || contains_ph(R, value, 1))
            return herr(R, soff[k - 1],
                        "expected the value of the entry as the last side of the equation");
        for (s = 0; s + 1 < k; s++) {
            const placeholder *p = as_ph(R, side[s]);
            if (p && !p->input) {
                if (add_item(R, p->kind, p->i, p->j, value, 0, 1, soff[s])) return -1;
            } else if (!contains_ph(R, side[s], 0)) {
                /* e.g. K = 1/2 m v^2 = ...: only the entry and the last side count */
            }
        }
        return 0;
    }
    if (k != 2)
        return herr(R, soff[2 < k ? 2 : 0],
                    "an equation of motion has one '=' (got %zu)", k - 1);
    return equation_of_motion(R, side[0], side[1], off, soff[1]);
}

static const char *const MATRIX_ENVS[] = {"bmatrix", "pmatrix", "matrix", "Bmatrix",
                                          "vmatrix", NULL};

/* `\begin{env}` at pos: length of the whole thing and the env name. */
static size_t env_tag(const hr *R, size_t off, const char *what, char *name, size_t n)
{
    size_t k, s;
    if (!at_cmd(R, off, what)) return 0;
    k = off + 1 + strlen(what);
    while (k < R->len && R->t[k] == ' ') k++;
    if (k >= R->len || R->t[k] != '{') return 0;
    s = ++k;
    while (k < R->len && (is_alpha(R->t[k]) || R->t[k] == '*')) k++;
    if (k >= R->len || R->t[k] != '}' || k - s >= n) return 0;
    memcpy(name, R->t + s, k - s);
    name[k - s] = 0;
    return k + 1 - off;
}

/* `M(q) = \begin{bmatrix} a & b \\ c & d \end{bmatrix}` (also C, G, D, V; a
 * vector for G, D, V).  Returns 1 if handled, 0 if not this form, -1. */
static int try_matrix(hr *R)
{
    size_t save = R->pos, off = R->pos, row = 0, colx = 0, tl;
    char letter, env[32];
    hand_kind kind;
    int vec;
    if (R->pos >= R->len) return 0;
    letter = R->t[R->pos];
    /* the pattern X(...) = \begin{bmatrix} is clear even where the model
     * has a parameter M */
    if (letter == 0 || !strchr("MCGDV", letter)) return 0;
    R->pos++;
    if (R->pos < R->len && is_alpha(R->t[R->pos])) goto no;
    skip_ws(R);
    if (R->pos < R->len && R->t[R->pos] == '(') { /* (q), (q, \dot{q}) */
        int lvl = 0;
        for (; R->pos < R->len; R->pos++) {
            if (R->t[R->pos] == '(') lvl++;
            else if (R->t[R->pos] == ')' && --lvl == 0) break;
        }
        if (R->pos >= R->len) goto no;
        R->pos++;
    }
    skip_ws(R);
    if (R->pos >= R->len || R->t[R->pos] != '=') goto no;
    R->pos++;
    skip_ws(R);
    tl = env_tag(R, R->pos, "begin", env, sizeof env);
    if (!tl || !in_list(env, MATRIX_ENVS)) goto no;
    R->pos += tl;
    kind = letter == 'M' ? HK_M : letter == 'C' ? HK_C : letter == 'G' ? HK_G
           : letter == 'D' ? HK_D : HK_V;
    vec = kind == HK_G || kind == HK_D || kind == HK_V;
    R->in_matrix = 1;
    for (;;) {
        char endname[32];
        size_t cell_off, el;
        sd_expr *v;
        skip_ws(R);
        el = env_tag(R, R->pos, "end", endname, sizeof endname);
        if (el) {
            R->pos += el;
            break;
        }
        cell_off = R->pos;
        v = parse_sum(R);
        if (!v) return R->in_matrix = 0, -1;
        {
            const placeholder *p = as_ph(R, v);
            /* M_{12} as a cell: the entry is given by an equation of its own */
            if (p && !p->input && p->kind == kind) goto next_cell;
        }
        if (contains_ph(R, v, 0) || contains_ph(R, v, 1)) {
            R->in_matrix = 0;
            return herr(R, cell_off, "unexpected entry name inside a matrix");
        }
        if (row >= R->n || colx >= (vec ? 1 : R->n)) {
            R->in_matrix = 0;
            return herr(R, cell_off, "the matrix is larger than %zu x %zu", R->n,
                        vec ? (size_t)1 : R->n);
        }
        if (add_item(R, kind, row, vec ? 0 : colx, v, 0, 1, cell_off))
            return R->in_matrix = 0, -1;
    next_cell:
        skip_ws(R);
        if (R->pos < R->len && R->t[R->pos] == '&') {
            R->pos++;
            colx++;
        } else if (at_newrow(R, R->pos)) {
            R->pos += 2;
            row++;
            colx = 0;
        } else if (!env_tag(R, R->pos, "end", endname, sizeof endname)) {
            char d[40];
            R->in_matrix = 0;
            describe(R, R->pos, d, sizeof d);
            return herr(R, R->pos, "expected '&', '\\\\' or \\end{%s} in the matrix, got %s",
                        env, d);
        }
    }
    R->in_matrix = 0;
    (void)off;
    return 1;
no:
    R->pos = save;
    return 0;
}

/* `w_{12} = ...` (one lower-case letter with a subscript that is not a
 * model name): an abbreviation of the printer's big-model output.  1 if
 * handled, 0 if not this form, -1 on error. */
static int try_definition(hr *R)
{
    size_t save = R->pos, k = R->pos, s;
    char name[NAME_LEN];
    sd_expr *v;
    if (k >= R->len || R->t[k] < 'a' || R->t[k] > 'z' || k + 1 >= R->len || R->t[k + 1] != '_')
        return 0;
    k += 2;
    if (k < R->len && R->t[k] == '{') k++;
    s = k;
    while (k < R->len && is_digit(R->t[k])) k++;
    if (k == s || k - s > 8) return 0;
    snprintf(name, sizeof name, "%c%.*s", R->t[save], (int)(k - s), R->t + s);
    if (lookup_any(R, name, strlen(name)) || in_list((char[2]){R->t[save], 0}, INPUT_BASES))
        return 0;
    {
        char alt[NAME_LEN];
        snprintf(alt, sizeof alt, "%c_%.*s", R->t[save], (int)(k - s), R->t + s);
        if (lookup_any(R, alt, strlen(alt))) return 0;
    }
    if (R->t[s - 1] == '{') {
        if (k >= R->len || R->t[k] != '}') return 0;
        k++;
    }
    R->pos = k;
    skip_ws(R);
    if (R->pos >= R->len || R->t[R->pos] != '=') {
        R->pos = save;
        return 0;
    }
    R->pos++;
    v = parse_sum(R);
    if (!v) return -1;
    if (contains_ph(R, v, 0) || contains_ph(R, v, 1))
        return herr(R, save, "an abbreviation cannot use entries or forces");
    return add_def(R, save, name, strlen(name), v) ? -1 : 1;
}

static int parse_statement(hr *R)
{
    sd_expr *side[HAND_MAX_SIDES];
    size_t soff[HAND_MAX_SIDES], k = 0, off = R->pos;
    int r = try_matrix(R);
    if (r) return r < 0 ? -1 : 0;
    R->chain_has_eq = 0;
    r = try_definition(R);
    if (r) return r < 0 ? -1 : 0;
    for (;;) {
        skip_ws(R);
        if (k == HAND_MAX_SIDES) return herr(R, R->pos, "too many '=' in one equation");
        soff[k] = R->pos;
        side[k] = parse_sum(R);
        if (!side[k]) return -1;
        k++;
        skip_ws(R);
        if (at_newrow(R, R->pos)) { /* `\\ &= ...` continues the chain */
            size_t nx = after_row(R);
            if (nx < R->len && R->t[nx] == '=') R->pos = nx;
        }
        if (R->pos < R->len && R->t[R->pos] == '=') {
            R->pos++;
            R->chain_has_eq = 1;
            continue;
        }
        break;
    }
    if (k == 1) {
        char d[40];
        describe(R, R->pos, d, sizeof d);
        return herr(R, R->pos, "expected '=' (an equation), got %s", d);
    }
    return finish_chain(R, side, soff, k, off);
}

/* Separators between equations; 1 if something was skipped. */
static int skip_separators(hr *R)
{
    size_t start = R->pos;
    for (;;) {
        char name[32];
        size_t tl;
        skip_ws(R);
        if (R->pos >= R->len) break;
        if (at_newrow(R, R->pos)) {
            R->pos += 2;
            continue;
        }
        if (R->t[R->pos] == ',' || R->t[R->pos] == ';' || R->t[R->pos] == END_MARK ||
            (R->t[R->pos] == '.' && !(R->pos + 1 < R->len && is_digit(R->t[R->pos + 1])))) {
            R->pos++;
            continue;
        }
        if ((tl = env_tag(R, R->pos, "begin", name, sizeof name)) != 0 ||
            (tl = env_tag(R, R->pos, "end", name, sizeof name)) != 0) {
            if (in_list(name, MATRIX_ENVS)) break; /* only as a right side */
            R->pos += tl;
            continue;
        }
        break;
    }
    return R->pos != start;
}

/* ------------------------------------------------------------------------ */
/* Masking: what is not mathematics becomes blanks                           */

static void blank(hr *R, size_t a, size_t b)
{
    size_t i;
    for (i = a; i < b && i < R->len; i++)
        if (R->t[i] != '\n') R->t[i] = ' ';
}

static void blank_delim(hr *R, size_t a, size_t b)
{
    blank(R, a, b);
    if (a < R->len) R->t[a] = END_MARK;
}

/* In a math region [a, b), the premises before an arrow go: in
 * `A \longrightarrow B` only B is read.  Rows (\\) are separate. */
static void drop_premises(hr *R, size_t a, size_t b)
{
    size_t i, s = a;
    for (i = a; i < b; i++) {
        if (at_newrow(R, i)) {
            s = i + 2;
            i++;
        } else if (R->t[i] == '\\' && cmd_in(R, i, ARROWS)) {
            size_t e = i + 1 + cmd_len(R, i);
            blank(R, s, e);
            s = e;
            i = e - 1;
        }
    }
}

static const char *const MATH_ENVS[] = {"align", "align*", "aligned", "equation",
                                        "equation*", "gather", "gather*", "gathered",
                                        "split", "multline", "multline*", "eqnarray",
                                        "eqnarray*", "displaymath", NULL};

static void mask_math(hr *R)
{
    size_t i = 0, start = 0;
    int mode = 0; /* 0 outside, 1 $, 2 $$, 3 \[, 4 environment */
    char env[32], name[32];
    int has_delims = 0;
    for (i = 0; i < R->len; i++)
        if (R->t[i] == '$' || (R->t[i] == '\\' && i + 1 < R->len && R->t[i + 1] == '['))
            has_delims = 1;
    if (!has_delims) {
        drop_premises(R, 0, R->len);
        return;
    }
    env[0] = 0;
    for (i = 0; i < R->len;) {
        size_t tl;
        if (mode == 0) {
            if (R->t[i] == '$') {
                mode = i + 1 < R->len && R->t[i + 1] == '$' ? 2 : 1;
                blank_delim(R, i, i + (size_t)mode);
                i += (size_t)mode;
                start = i;
            } else if (R->t[i] == '\\' && i + 1 < R->len && R->t[i + 1] == '[') {
                blank_delim(R, i, i + 2);
                i += 2;
                start = i;
                mode = 3;
            } else if ((tl = env_tag(R, i, "begin", name, sizeof name)) != 0 &&
                       in_list(name, MATH_ENVS)) {
                strcpy(env, name);
                start = i;
                i += tl;
                mode = 4;
            } else if (R->t[i] == '\\' && i + 1 < R->len) {
                blank(R, i, i + 2);
                i += 2;
            } else {
                blank(R, i, i + 1);
                i++;
            }
            continue;
        }
        if ((mode == 1 && R->t[i] == '$') ||
            (mode == 2 && R->t[i] == '$' && i + 1 < R->len && R->t[i + 1] == '$') ||
            (mode == 3 && R->t[i] == '\\' && i + 1 < R->len && R->t[i + 1] == ']')) {
            size_t dl = mode == 1 ? 1 : 2;
            drop_premises(R, start, i);
            blank_delim(R, i, i + dl);
            i += dl;
            mode = 0;
            continue;
        }
        if (mode == 4 && (tl = env_tag(R, i, "end", name, sizeof name)) != 0 &&
            strcmp(name, env) == 0) {
            drop_premises(R, start, i);
            i += tl;
            mode = 0;
            continue;
        }
        if (R->t[i] == '\\' && i + 1 < R->len) {
            i += 2; /* \$ and \\ are not delimiters */
            continue;
        }
        i++;
    }
    if (mode != 0) drop_premises(R, start, R->len);
}

/* ------------------------------------------------------------------------ */
/* Text-syntax lines                                                         */

typedef struct text_resolve {
    const hr *R;
    const sd_model *m;
    const char *bad;
    size_t badlen;
} text_resolve;

static int text_resolver(void *ud, const char *name, size_t len, sd_expr **out)
{
    text_resolve *tr = ud;
    *out = lookup_any(tr->R, name, len);
    if (*out) return 0;
    tr->bad = name;
    tr->badlen = len;
    return 1;
}

/* `tau[1] = ...`, `M[1,2] = ...`, `T = ...`: 1 and the kind if line [a, b)
 * is one (no LaTeX in it), else 0. */
#define HK_DEF ((hand_kind)100) /* an abbreviation, w1 = ... */

static int text_line_kind(const hr *R, size_t a, size_t b, hand_kind *kind, size_t *after)
{
    static const struct { const char *w; hand_kind k; int idx; } K[] = {
        {"tau", HK_TAU, 1}, {"M", HK_M, 2}, {"C", HK_C, 2}, {"G", HK_G, 1}, {"D", HK_D, 1},
        {"V", HK_V, 1},     {"T", HK_T, 0}, {"U", HK_U, 0}, {"L", HK_L, 0}};
    size_t i = a, k, w;
    for (k = a; k < b; k++)
        if (R->t[k] == '\\' || R->t[k] == '$' || R->t[k] == '{' || R->t[k] == '&') return 0;
    while (i < b && (R->t[i] == ' ' || R->t[i] == '\t')) i++;
    for (k = 0; k < sizeof K / sizeof K[0]; k++) {
        w = strlen(K[k].w);
        if (i + w <= b && memcmp(R->t + i, K[k].w, w) == 0 &&
            !(i + w < b && (is_alpha(R->t[i + w]) || is_digit(R->t[i + w]) ||
                            R->t[i + w] == '_'))) {
            size_t j = i + w;
            while (j < b && R->t[j] == ' ') j++;
            if (j < b && R->t[j] == (K[k].idx ? '[' : '=')) {
                *kind = K[k].k;
                *after = i;
                return 1;
            }
        }
    }
    /* w12 = ...: letters and digits the model does not have, then '=' (the
     * printer's abbreviations; `F = ma` stays LaTeX) */
    if (i < b && is_alpha(R->t[i])) {
        size_t j = i;
        while (j < b && is_alpha(R->t[j])) j++;
        if (j == b || !is_digit(R->t[j])) return 0;
        while (j < b && is_digit(R->t[j])) j++;
        w = j;
        while (j < b && R->t[j] == ' ') j++;
        if (j < b && R->t[j] == '=' && w - i < NAME_LEN && !sd_model_lookup(R->m, R->t + i, w - i)) {
            for (k = j + 1; k < b; k++)
                if (R->t[k] == '=') return 0; /* a chain: LaTeX-like, not a definition */
            *kind = HK_DEF;
            *after = i;
            return 1;
        }
    }
    return 0;
}

static int parse_text_line(hr *R, size_t a, size_t b, hand_kind kind)
{
    size_t i = a, idx[2] = {0, 0}, nidx = 0, want;
    sd_parse_opts po;
    text_resolve tr;
    sd_expr *e;
    int line, col;
    want = kind == HK_M || kind == HK_C ? 2
           : kind == HK_T || kind == HK_U || kind == HK_L || kind == HK_DEF ? 0 : 1;
    while (i < b && (is_alpha(R->t[i]) || (kind == HK_DEF && (is_digit(R->t[i]) || R->t[i] == '_'))))
        i++;
    while (i < b && R->t[i] == ' ') i++;
    if (want) {
        i++; /* '[' */
        for (;;) {
            size_t v = 0, s;
            while (i < b && R->t[i] == ' ') i++;
            s = i;
            while (i < b && is_digit(R->t[i]) && i - s < 6) v = v * 10 + (size_t)(R->t[i++] - '0');
            if (i == s || v < 1 || v > R->n)
                return herr(R, s, "expected a coordinate index from 1 to %zu", R->n);
            if (nidx == 2) return herr(R, s, "too many indices");
            idx[nidx++] = v - 1;
            while (i < b && R->t[i] == ' ') i++;
            if (i < b && R->t[i] == ',') {
                i++;
                continue;
            }
            if (i < b && R->t[i] == ']') {
                i++;
                break;
            }
            return herr(R, i, "expected ',' or ']' after the index");
        }
        if (nidx != want)
            return herr(R, a, "%s needs %zu ind%s", kind_letter(kind), want,
                        want == 1 ? "ex" : "ices");
        while (i < b && R->t[i] == ' ') i++;
    }
    if (i >= b || R->t[i] != '=') return herr(R, i, "expected '='");
    i++;
    memset(&po, 0, sizeof po);
    memset(&tr, 0, sizeof tr);
    tr.m = R->m;
    tr.R = R;
    po.resolve = text_resolver;
    po.resolve_ud = &tr;
    linecol(R, i, &line, &col);
    po.line = line;
    po.col = col;
    /* The expression parser reads the rest of the line (comments gone). */
    e = sd_parse(R->ctx, R->t + i, b - i, &po);
    if (!e) {
        sd_status st = sd_ctx_status(R->ctx);
        int el = 0, ec = 0;
        char msg[1200];
        if (st == SD_ENOMEM || st == SD_EBUDGET) return -1;
        sd_ctx_error_pos(R->ctx, &el, &ec);
        snprintf(msg, sizeof msg, "%s", sd_ctx_errmsg(R->ctx));
        sd_ctx_clear_error(R->ctx);
        if (tr.bad) {
            char names[700];
            names_list(R, names, sizeof names);
            snprintf(msg, sizeof msg, "unknown name '%.*s'; the model's names are: %s",
                     (int)(tr.badlen > 40 ? 40 : tr.badlen), tr.bad, names);
        }
        sd_ctx_error_at(R->ctx, SD_EPARSE, el, ec, "%s:%d:%d: error: %s", R->path, el, ec, msg);
        return -1;
    }
    if (kind == HK_DEF) {
        size_t w = a;
        while (w < b && (is_alpha(R->t[w]) || is_digit(R->t[w]) || R->t[w] == '_')) w++;
        return add_def(R, a, R->t + a, w - a, e);
    }
    return add_item(R, kind, idx[0], idx[1], e, 0, 0, a);
}

/* Finds, parses and blanks the text-syntax lines and the '#' comment
 * lines; blanks LaTeX '%' comments. */
static int text_lines(hr *R)
{
    size_t a = 0;
    while (a < R->len) {
        size_t b = a, k, after;
        hand_kind kind;
        while (b < R->len && R->t[b] != '\n') b++;
        for (k = a; k < b; k++) { /* % comment (not \%) */
            if (R->t[k] == '%' && (k == a || R->t[k - 1] != '\\')) {
                blank(R, k, b);
                break;
            }
        }
        k = a;
        while (k < b && (R->t[k] == ' ' || R->t[k] == '\t')) k++;
        if (k < b && (R->t[k] == '#' || at_cmd(R, k, "noindent"))) {
            /* comments; the prose line `symdyn latex` puts before the
             * abbreviations of a big model */
            blank(R, a, b);
        } else if (text_line_kind(R, a, b, &kind, &after)) {
            size_t e = b;
            for (k = after; k < b; k++) /* # comment at the end */
                if (R->t[k] == '#') {
                    e = k;
                    break;
                }
            if (parse_text_line(R, after, e, kind)) return -1;
            blank(R, a, b);
        }
        a = b + 1;
    }
    return 0;
}

static int cmp_items(const void *x, const void *y)
{
    const hand_item *a = x, *b = y;
    return a->off < b->off ? -1 : a->off > b->off;
}

sd_status sd__hand_read(sd_ctx *ctx, const sd_model *m, const char *path, const char *text,
                        size_t len, hand_list *out)
{
    hr R;
    sd_status st = SD_OK;
    memset(&R, 0, sizeof R);
    memset(out, 0, sizeof *out);
    R.ctx = ctx;
    R.m = m;
    R.n = sd_model_ncoords(m);
    R.path = path ? path : "<hand>";
    R.orig = text ? text : "";
    R.len = text ? len : 0;
    R.out = out;
    R.lc_line = R.lc_col = 1;
    if (R.len > HAND_MAX_LEN) {
        herr(&R, 0, "input larger than %zu bytes", HAND_MAX_LEN);
        return SD_EPARSE;
    }
    R.t = sd_ctx_alloc(ctx, R.len + 1);
    if (!R.t) return SD_ENOMEM;
    R.ph = sd_ctx_alloc(ctx, HAND_MAX_PH * sizeof *R.ph);
    if (!R.ph) {
        sd_ctx_dealloc(ctx, R.t, R.len + 1);
        return SD_ENOMEM;
    }
    if (R.len) memcpy(R.t, R.orig, R.len);
    R.t[R.len] = 0;
    if (text_lines(&R)) goto fail;
    mask_math(&R);
    for (;;) {
        skip_separators(&R);
        if (R.pos >= R.len) break;
        size_t end, k;
        int newline = 0;
        R.ended_by_newline = 0;
        if (parse_statement(&R)) goto fail;
        newline = R.ended_by_newline;
        end = R.pos;
        if (!skip_separators(&R))
            for (k = end; k < R.pos; k++) newline |= R.t[k] == '\n';
        else
            newline = 1;
        if (!newline && R.pos < R.len) {
            char d[40];
            describe(&R, R.pos, d, sizeof d);
            herr(&R, R.pos, "unexpected %s after the equation (expected '\\\\', ',', '.' or "
                            "the end of the formula)",
                 d);
            goto fail;
        }
    }
    if (out->n == 0) {
        herr(&R, 0,
             "no equation found (expected e.g. `\\tau_1 = ...`, `... = \\tau_1` or "
             "`tau[1] = ...`)");
        goto fail;
    }
    qsort(out->v, out->n, sizeof *out->v, cmp_items);
    sd_ctx_dealloc(ctx, R.t, R.len + 1);
    sd_ctx_dealloc(ctx, R.defs, R.capdefs * sizeof *R.defs);
    sd_ctx_dealloc(ctx, R.ph, HAND_MAX_PH * sizeof *R.ph);
    return SD_OK;
fail:
    st = sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_EPARSE;
    sd_ctx_dealloc(ctx, R.t, R.len + 1);
    sd_ctx_dealloc(ctx, R.defs, R.capdefs * sizeof *R.defs);
    sd_ctx_dealloc(ctx, R.ph, HAND_MAX_PH * sizeof *R.ph);
    sd__hand_list_free(ctx, out);
    return st;
}

int sd__teach_grow(sd_ctx *ctx, void **v, size_t *cap, size_t need, size_t elem)
{
    size_t nc = *cap ? *cap : 16;
    void *nv;
    if (need <= *cap) return 0;
    while (nc < need) nc *= 2;
    nv = sd_ctx_realloc(ctx, *v, *cap * elem, nc * elem);
    if (!nv) return -1;
    *v = nv;
    *cap = nc;
    return 0;
}

void sd__hand_list_free(sd_ctx *ctx, hand_list *l)
{
    if (!l) return;
    sd_ctx_dealloc(ctx, l->v, l->cap * sizeof *l->v);
    memset(l, 0, sizeof *l);
}
