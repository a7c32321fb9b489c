/* hand_eq.c -- LaTeX equations and statements: chains of sides, equations
 * of motion, matrices, definitions, turned into hand entries. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "teach/hand_read.h"

int sd__hand_add_item(hr *R, hand_kind kind, size_t i, size_t j, sd_expr *value, int homog,
                      int latex, size_t off)
{
    hand_list *l = R->out;
    size_t k;
    /* M_{12} = ... makes M_{12} usable later */
    if (kind != HK_TAU && kind != HK_T && kind != HK_U && kind != HK_L && R->nph < HAND_MAX_PH &&
        !sd__hand_placeholder_sym(R, off, 0, "", 0, kind, i, j))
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
    sd__hand_linecol(R, off, &l->v[l->n].line, &l->v[l->n].col);
    l->n++;
    return 0;
}

/* The placeholder e is, if it is exactly one. */
static const placeholder *as_ph(const hr *R, const sd_expr *e)
{
    return sd_expr_kind(e) == SD_SYM ? sd__hand_find_ph(R, e) : NULL;
}

static const placeholder *contains_ph(hr *R, sd_expr *e, int input)
{
    size_t k;
    for (k = 0; k < R->nph; k++)
        if (R->ph[k].input == input && sd_expr_has(R->ctx, e, R->ph[k].sym)) return &R->ph[k];
    return NULL;
}

const char *sd__hand_kind_letter(hand_kind k)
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
    if (!E) return sd__hand_hnull(R, off), -1;
    for (k = 0; k < R->nph; k++) {
        if (!R->ph[k].input || !sd_expr_has(ctx, E, R->ph[k].sym)) continue;
        if (in) return sd__hand_herr(R, off, "two generalized forces in one equation");
        in = &R->ph[k];
    }
    /* entries given before (tau_1 = M_{11} \ddot{q}_1 + ..., as the printer
     * writes big models) stand for their values */
    for (k = 0; k < R->nph && E; k++) {
        if (R->ph[k].input || !R->ph[k].given || !sd_expr_has(ctx, E, R->ph[k].sym)) continue;
        E = sd_expr_subs(ctx, E, 1, &R->ph[k].sym, &R->ph[k].given);
    }
    if (!E) return sd__hand_hnull(R, off), -1;
    if (contains_ph(R, E, 0)) {
        const placeholder *p = contains_ph(R, E, 0);
        return sd__hand_herr(R, off,
                             "%s stands for an entry of the result; it must be alone on one side "
                             "(e.g. M_{12} = ...) or given before it is used",
                             sd__hand_kind_letter(p->kind));
    }
    if (in) {
        sd_expr *zero = sd_expr_int(ctx, 0);
        sd_expr *c = sd_expr_normal(ctx, sd_expr_diff(ctx, E, in->sym));
        sd_expr *rest = sd_expr_subs(ctx, E, 1, &in->sym, &zero);
        if (!c || !rest) return sd__hand_hnull(R, off), -1;
        if (!sd_expr_is_number(c) || sd_expr_is_zero(c) ||
            sd_expr_has(ctx, sd_expr_normal(ctx, rest), in->sym))
            return sd__hand_herr(R, off,
                                 "the generalized force must enter the equation as a plain term "
                                 "(like `... = \\tau_1`)");
        value = sd_expr_div(ctx, sd_expr_neg(ctx, rest), c);
        idx = in->index;
    } else {
        value = E;
        idx = 0;
        homog = 1;
    }
    if (!value) return sd__hand_hnull(R, off), -1;
    if (R->n == 0) return sd__hand_herr(R, off, "the model has no coordinates");
    if (idx == 0) /* by order, round again after the last (a second attempt) */
        idx = R->next_order % R->n + 1;
    R->next_order = idx;
    (void)rhs_off;
    return sd__hand_add_item(R, HK_TAU, idx - 1, 0, value, homog, 1, off);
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
            return sd__hand_herr(
                R, soff[k - 1], "expected the value of the entry as the last side of the equation");
        for (s = 0; s + 1 < k; s++) {
            const placeholder *p = as_ph(R, side[s]);
            if (p && !p->input) {
                if (sd__hand_add_item(R, p->kind, p->i, p->j, value, 0, 1, soff[s])) return -1;
            } else if (!contains_ph(R, side[s], 0)) {
                /* e.g. K = 1/2 m v^2 = ...: only the entry and the last side count */
            }
        }
        return 0;
    }
    if (k != 2)
        return sd__hand_herr(R, soff[2 < k ? 2 : 0],
                             "an equation of motion has one '=' (got %zu)", k - 1);
    return equation_of_motion(R, side[0], side[1], off, soff[1]);
}

static const char *const MATRIX_ENVS[] = {"bmatrix", "pmatrix", "matrix", "Bmatrix",
                                          "vmatrix", NULL};

/* `\begin{env}` at pos: length of the whole thing and the env name. */
size_t sd__hand_env_tag(const hr *R, size_t off, const char *what, char *name, size_t n)
{
    size_t k, s;
    if (!sd__hand_at_cmd(R, off, what)) return 0;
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
    sd__hand_skip_ws(R);
    if (R->pos < R->len && R->t[R->pos] == '(') { /* (q), (q, \dot{q}) */
        int lvl = 0;
        for (; R->pos < R->len; R->pos++) {
            if (R->t[R->pos] == '(') lvl++;
            else if (R->t[R->pos] == ')' && --lvl == 0) break;
        }
        if (R->pos >= R->len) goto no;
        R->pos++;
    }
    sd__hand_skip_ws(R);
    if (R->pos >= R->len || R->t[R->pos] != '=') goto no;
    R->pos++;
    sd__hand_skip_ws(R);
    tl = sd__hand_env_tag(R, R->pos, "begin", env, sizeof env);
    if (!tl || !sd__hand_in_list(env, MATRIX_ENVS)) goto no;
    R->pos += tl;
    kind = letter == 'M' ? HK_M : letter == 'C' ? HK_C : letter == 'G' ? HK_G
           : letter == 'D' ? HK_D : HK_V;
    vec = kind == HK_G || kind == HK_D || kind == HK_V;
    R->in_matrix = 1;
    for (;;) {
        char endname[32];
        size_t cell_off, el;
        sd_expr *v;
        sd__hand_skip_ws(R);
        el = sd__hand_env_tag(R, R->pos, "end", endname, sizeof endname);
        if (el) {
            R->pos += el;
            break;
        }
        cell_off = R->pos;
        v = sd__hand_parse_sum(R);
        if (!v) return R->in_matrix = 0, -1;
        {
            const placeholder *p = as_ph(R, v);
            /* M_{12} as a cell: the entry is given by an equation of its own */
            if (p && !p->input && p->kind == kind) goto next_cell;
        }
        if (contains_ph(R, v, 0) || contains_ph(R, v, 1)) {
            R->in_matrix = 0;
            return sd__hand_herr(R, cell_off, "unexpected entry name inside a matrix");
        }
        if (row >= R->n || colx >= (vec ? 1 : R->n)) {
            R->in_matrix = 0;
            return sd__hand_herr(R, cell_off, "the matrix is larger than %zu x %zu", R->n,
                                 vec ? (size_t)1 : R->n);
        }
        if (sd__hand_add_item(R, kind, row, vec ? 0 : colx, v, 0, 1, cell_off))
            return R->in_matrix = 0, -1;
    next_cell:
        sd__hand_skip_ws(R);
        if (R->pos < R->len && R->t[R->pos] == '&') {
            R->pos++;
            colx++;
        } else if (sd__hand_at_newrow(R, R->pos)) {
            R->pos += 2;
            row++;
            colx = 0;
        } else if (!sd__hand_env_tag(R, R->pos, "end", endname, sizeof endname)) {
            char d[40];
            R->in_matrix = 0;
            sd__hand_describe(R, R->pos, d, sizeof d);
            return sd__hand_herr(R, R->pos,
                                 "expected '&', '\\\\' or \\end{%s} in the matrix, got %s", env, d);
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
    if (sd__hand_lookup_any(R, name, strlen(name)) ||
        sd__hand_in_list((char[2]){R->t[save], 0}, sd__hand_input_bases))
        return 0;
    {
        char alt[NAME_LEN];
        snprintf(alt, sizeof alt, "%c_%.*s", R->t[save], (int)(k - s), R->t + s);
        if (sd__hand_lookup_any(R, alt, strlen(alt))) return 0;
    }
    if (R->t[s - 1] == '{') {
        if (k >= R->len || R->t[k] != '}') return 0;
        k++;
    }
    R->pos = k;
    sd__hand_skip_ws(R);
    if (R->pos >= R->len || R->t[R->pos] != '=') {
        R->pos = save;
        return 0;
    }
    R->pos++;
    v = sd__hand_parse_sum(R);
    if (!v) return -1;
    if (contains_ph(R, v, 0) || contains_ph(R, v, 1))
        return sd__hand_herr(R, save, "an abbreviation cannot use entries or forces");
    return sd__hand_add_def(R, save, name, strlen(name), v) ? -1 : 1;
}

int sd__hand_parse_statement(hr *R)
{
    sd_expr *side[HAND_MAX_SIDES];
    size_t soff[HAND_MAX_SIDES], k = 0, off = R->pos;
    int r = try_matrix(R);
    if (r) return r < 0 ? -1 : 0;
    R->chain_has_eq = 0;
    r = try_definition(R);
    if (r) return r < 0 ? -1 : 0;
    for (;;) {
        sd__hand_skip_ws(R);
        if (k == HAND_MAX_SIDES) return sd__hand_herr(R, R->pos, "too many '=' in one equation");
        soff[k] = R->pos;
        side[k] = sd__hand_parse_sum(R);
        if (!side[k]) return -1;
        k++;
        sd__hand_skip_ws(R);
        if (sd__hand_at_newrow(R, R->pos)) { /* `\\ &= ...` continues the chain */
            size_t nx = sd__hand_after_row(R);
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
        sd__hand_describe(R, R->pos, d, sizeof d);
        return sd__hand_herr(R, R->pos, "expected '=' (an equation), got %s", d);
    }
    return finish_chain(R, side, soff, k, off);
}

/* Separators between equations; 1 if something was skipped. */
int sd__hand_skip_separators(hr *R)
{
    size_t start = R->pos;
    for (;;) {
        char name[32];
        size_t tl;
        sd__hand_skip_ws(R);
        if (R->pos >= R->len) break;
        if (sd__hand_at_newrow(R, R->pos)) {
            R->pos += 2;
            continue;
        }
        if (R->t[R->pos] == ',' || R->t[R->pos] == ';' || R->t[R->pos] == END_MARK ||
            (R->t[R->pos] == '.' && !(R->pos + 1 < R->len && is_digit(R->t[R->pos + 1])))) {
            R->pos++;
            continue;
        }
        if ((tl = sd__hand_env_tag(R, R->pos, "begin", name, sizeof name)) != 0 ||
            (tl = sd__hand_env_tag(R, R->pos, "end", name, sizeof name)) != 0) {
            if (sd__hand_in_list(name, MATRIX_ENVS)) break; /* only as a right side */
            R->pos += tl;
            continue;
        }
        break;
    }
    return R->pos != start;
}
