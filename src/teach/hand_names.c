/* hand_names.c -- names in a hand derivation: the model's symbols,
 * placeholders for generalized forces and entries, abbreviations, subscripts. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "teach/hand_read.h"

const char *const sd__hand_input_bases[] = {"tau", "u", "F", "f", "Q", NULL};

int sd__hand_in_list(const char *s, const char *const *list)
{
    for (; *list; list++)
        if (strcmp(s, *list) == 0) return 1;
    return 0;
}

/* The placeholder symbol for an input or designator (created on first use). */
sd_expr *sd__hand_placeholder_sym(hr *R, size_t off, int input, const char *base, size_t index,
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
        sd__hand_herr(R, off, "too many different generalized forces and entries (more than %d)",
                      HAND_MAX_PH);
        return NULL;
    }
    if (input)
        snprintf(name, sizeof name, "__hin_%s_%zu", base, index);
    else
        snprintf(name, sizeof name, "__hent_%d_%zu_%zu", (int)kind, i, j);
    R->ph[R->nph].sym = sd_expr_sym(R->ctx, name);
    if (!R->ph[R->nph].sym) return sd__hand_hnull(R, off);
    R->ph[R->nph].input = input;
    R->ph[R->nph].index = index;
    snprintf(R->ph[R->nph].base, sizeof R->ph[R->nph].base, "%s", input ? base : "");
    R->ph[R->nph].kind = kind;
    R->ph[R->nph].i = i;
    R->ph[R->nph].j = j;
    R->ph[R->nph].given = NULL;
    return R->ph[R->nph++].sym;
}

const placeholder *sd__hand_find_ph(const hr *R, const sd_expr *sym)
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
sd_expr *sd__hand_lookup_any(const hr *R, const char *name, size_t len)
{
    sd_expr *e = sd_model_lookup(R->m, name, len);
    return e ? e : find_def(R, name, len);
}

int sd__hand_add_def(hr *R, size_t off, const char *name, size_t len, sd_expr *value)
{
    if (len == 0 || len >= NAME_LEN) return sd__hand_herr(R, off, "name too long");
    /* lookups are linear: bounded so that no input makes them quadratic for long */
    if (R->ndefs == 50000) return sd__hand_herr(R, off, "more than 50000 abbreviations");
    if (sd__teach_grow(R->ctx, (void **)&R->defs, &R->capdefs, R->ndefs + 1, sizeof *R->defs))
        return -1;
    memcpy(R->defs[R->ndefs].name, name, len);
    R->defs[R->ndefs].name[len] = 0;
    R->defs[R->ndefs].value = value;
    R->ndefs++;
    return 0;
}

sd_expr *sd__hand_lookup2(const hr *R, const char *a, const char *b, const char *c)
{
    char name[3 * NAME_LEN + 8];
    snprintf(name, sizeof name, "%s%s%s", a, b, c);
    return sd__hand_lookup_any(R, name, strlen(name));
}

/* The model's names, for "unknown name" messages. */
void sd__hand_names_list(const hr *R, char *buf, size_t n)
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
sd_expr *sd__hand_resolve_name(hr *R, size_t off, const char *base, const char *sub, int dots)
{
    const char *suffix = dots == 2 ? "_ddot" : dots == 1 ? "_dot" : "";
    char both[2 * NAME_LEN + 2];
    sd_expr *e = NULL;
    hand_kind kind;
    if (sub[0]) {
        snprintf(both, sizeof both, "%s%s", base, sub);
        e = sd__hand_lookup2(R, both, "", suffix);
        if (!e) {
            snprintf(both, sizeof both, "%s_%s", base, sub);
            e = sd__hand_lookup2(R, both, "", suffix);
        }
    } else {
        e = sd__hand_lookup2(R, base, "", suffix);
    }
    if (e) return e;
    if (!dots && sd__hand_in_list(base, sd__hand_input_bases)) {
        long k = sub_number(sub);
        if (k > 0 && (size_t)k > R->n) {
            sd__hand_herr(R, off, "%s_%s: the model has %zu coordinate%s", base, sub, R->n,
                          R->n == 1 ? "" : "s");
            return NULL;
        }
        return sd__hand_placeholder_sym(R, off, 1, base, k > 0 ? (size_t)k : 0, HK_TAU, 0, 0);
    }
    if (!dots && strlen(base) == 1) {
        size_t i = 0, j = 0;
        char b = base[0];
        if ((b == 'M' || b == 'C') && sub_pair(sub, R->n, &i, &j))
            return sd__hand_placeholder_sym(R, off, 0, "", 0, b == 'M' ? HK_M : HK_C, i, j);
        if (b == 'G' || b == 'D' || b == 'V') {
            long k = sub_number(sub);
            if (k >= 1 && (size_t)k <= R->n) {
                kind = b == 'G' ? HK_G : b == 'D' ? HK_D : HK_V;
                return sd__hand_placeholder_sym(R, off, 0, "", 0, kind, (size_t)k - 1, 0);
            }
        }
        if (!sub[0] && (b == 'T' || b == 'K'))
            return sd__hand_placeholder_sym(R, off, 0, "", 0, HK_T, 0, 0);
        if (!sub[0] && (b == 'U' || b == 'P'))
            return sd__hand_placeholder_sym(R, off, 0, "", 0, HK_U, 0, 0);
        if (!sub[0] && b == 'L') return sd__hand_placeholder_sym(R, off, 0, "", 0, HK_L, 0, 0);
    }
    {
        char names[700];
        sd__hand_names_list(R, names, sizeof names);
        sd__hand_herr(R, off, "unknown name '%s%s%s%s%s'; the model's names are: %s",
                      dots == 2 ? "\\ddot{" : dots == 1 ? "\\dot{" : "", base, dots ? "}" : "",
                      sub[0] ? "_" : "", sub, names);
    }
    return NULL;
}

/* \mathit{word} / \mathrm{word} at pos (the printer's long names, with
 * \_ for '_'): the word into w; 0, or -1 if not well formed. */
int sd__hand_read_word_cmd(hr *R, char *w, size_t n)
{
    size_t used = 0, start = R->pos;
    R->pos += 1 + sd__hand_cmd_len(R, R->pos);
    while (R->pos < R->len && R->t[R->pos] == ' ') R->pos++;
    if (R->pos >= R->len || R->t[R->pos] != '{') return sd__hand_herr(R, start, "expected '{'");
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
            sd__hand_describe(R, R->pos, d, sizeof d);
            return sd__hand_herr(R, R->pos, "unexpected %s in a name", d);
        }
        if (used + 1 >= n) return sd__hand_herr(R, start, "name too long");
        w[used++] = c;
        R->pos++;
    }
    w[used] = 0;
    if (!used) return sd__hand_herr(R, start, "empty name");
    return 0;
}

/* Reads a subscript after '_' into sub (flattened: "{1}" -> "1",
 * "{\ell}" -> "l", "{1,2}" -> "1,2"). */
int sd__hand_read_sub(hr *R, char *sub, size_t n)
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
        if (c == '\\' &&
            (sd__hand_at_cmd(R, R->pos, "mathrm") || sd__hand_at_cmd(R, R->pos, "mathit"))) {
            char w[NAME_LEN];
            size_t wl;
            if (sd__hand_read_word_cmd(R, w, sizeof w)) return -1;
            wl = strlen(w);
            if (wl >= n - used) return sd__hand_herr(R, start, "subscript too long");
            memcpy(sub + used, w, wl);
            used += wl;
        } else if (c == '\\') {
            size_t cl = sd__hand_cmd_len(R, R->pos);
            const char *w = R->t + R->pos + 1;
            if (cl == 3 && memcmp(w, "ell", 3) == 0) w = "l", cl = 1;
            if (cl == 0 || cl >= n - used) return sd__hand_herr(R, R->pos, "unexpected subscript");
            memcpy(sub + used, w, cl);
            used += cl;
            R->pos += 1 + sd__hand_cmd_len(R, R->pos);
        } else if (is_alpha(c) || is_digit(c) || (braced && c == ',')) {
            if (used + 1 >= n) return sd__hand_herr(R, start, "subscript too long");
            sub[used++] = c;
            R->pos++;
        } else if (braced && c == ' ') {
            R->pos++;
        } else {
            if (braced || used == 0) {
                char d[40];
                sd__hand_describe(R, R->pos, d, sizeof d);
                return sd__hand_herr(R, R->pos, "unexpected %s in a subscript", d);
            }
            break;
        }
        if (!braced) break; /* x_12 is x_1 times 2, as TeX reads it */
    }
    sub[used] = 0;
    if (used == 0) return sd__hand_herr(R, start, "empty subscript");
    return 0;
}
