/*
 * src/codegen/latex_lines.c -- the layout of every LaTeX that symdyn prints
 * (the listing of emit.c, the step-by-step document of steps.c): widths of
 * LaTeX math as a page shows it, sums broken into align rows that fit the
 * page, matrices that fall back to named entries, the equations of motion
 * in textbook form.  See latex_lines.h.
 */
#include <stdio.h>
#include <string.h>

#include "codegen/latex_lines.h"

static sd_status put_latex(sd_buf *b, sd_expr *e)
{
    if (!e) {
        sd_buf_puts(b, "0");
        return SD_OK;
    }
    return sd_print_latex(e, b);
}

/* text for the LaTeX body: the special characters of a model name escaped */
void sd__latex_text(sd_buf *b, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '_': case '&': case '%': case '$': case '#': case '{': case '}':
            sd_buf_printf(b, "\\%c", *s);
            break;
        case '\\': sd_buf_puts(b, "\\textbackslash{}"); break;
        case '^': sd_buf_puts(b, "\\textasciicircum{}"); break;
        case '~': sd_buf_puts(b, "\\textasciitilde{}"); break;
        default:
            if ((unsigned char)*s >= 32 && (unsigned char)*s < 127) sd_buf_putn(b, s, 1);
            break;
        }
    }
}

/* Long sums are broken into lines of about LINE_WIDTH visible characters,
 * counting the row's name and the "\quad" of a continuation line (what a
 * page of an article shows of a display: 52 is the widest that keeps every
 * example, robot and tests/latex model free of overfull lines); the LaTeX
 * source is much longer than what it displays, so commands, braces and
 * scripts don't count. */
#define LINE_WIDTH 56
/* A bmatrix is printed with its entries when the widest entry times the
 * number of columns is at most this (bmatrix columns are not broken). */
#define MATRIX_WIDTH 60

/* Width of LaTeX math in tenths of a character (about half an em): letters
 * and digits 10, in a sub- or superscript 7; + - = with their spaces 22;
 * \sin, \cos, ... as their letters; a Greek letter 10; \frac{a}{b} the
 * wider of a and b; \mathit, \left, \dot and other wrappers nothing.
 * *s advances past what was measured: up to the end, or the '}' that closes
 * the group when `group`. */
static size_t width_tenths(const char **sp, int script, int group)
{
    static const char *const words[] = {"sin", "cos", "tan", "exp", "ln", "sgn", NULL};
    const char *s = *sp;
    size_t n = 0, unit = script ? 7 : 10;
    while (*s) {
        if (*s == '}') {
            if (group) {
                s++;
                break;
            }
            s++;
            continue;
        }
        if (*s == '{') {
            s++;
            n += width_tenths(&s, script, 1);
            continue;
        }
        if (*s == '^' || *s == '_') {
            s++;
            if (*s == '{') {
                s++;
                n += width_tenths(&s, 1, 1);
            } else if (*s) {
                n += 7;
                s++;
            }
            continue;
        }
        if (*s == '\\') {
            const char *w = ++s;
            size_t wl, k;
            while ((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z')) s++;
            wl = (size_t)(s - w);
            if (wl == 0) { /* \, \_ \\ ... */
                if (*s == '_') n += unit;
                if (*s) s++;
                continue;
            }
            if (wl == 4 && memcmp(w, "frac", 4) == 0 && *s == '{') {
                size_t a, b;
                s++;
                a = width_tenths(&s, script, 1);
                b = *s == '{' ? (s++, width_tenths(&s, script, 1)) : 0;
                n += (a > b ? a : b) + 4;
                continue;
            }
            if ((wl == 4 && memcmp(w, "cdot", 4) == 0) || (wl == 5 && memcmp(w, "times", 5) == 0)) {
                n += script ? unit : 22;
                continue;
            }
            if (wl == 4 && memcmp(w, "quad", 4) == 0) {
                n += 20;
                continue;
            }
            for (k = 0; words[k]; k++)
                if (strlen(words[k]) == wl && memcmp(w, words[k], wl) == 0) break;
            if (words[k]) {
                n += wl * unit + 3;
                continue;
            }
            if ((wl >= 6 && memcmp(w, "math", 4) == 0) || (wl == 4 && memcmp(w, "left", 4) == 0) ||
                (wl == 5 && memcmp(w, "right", 5) == 0) || (wl == 3 && memcmp(w, "dot", 3) == 0) ||
                (wl == 4 && memcmp(w, "ddot", 4) == 0) || (wl == 4 && memcmp(w, "Bigl", 4) == 0) ||
                (wl == 4 && memcmp(w, "Bigr", 4) == 0) || (wl == 12 && memcmp(w, "operatorname", 12) == 0) ||
                (wl == 4 && memcmp(w, "sqrt", 4) == 0))
                continue; /* wrappers: what they wrap counts */
            n += unit; /* a Greek letter */
            continue;
        }
        if (*s == '+' || *s == '-' || *s == '=') n += script ? unit : 22;
        else if (*s != ' ' && *s != '&') n += unit;
        s++;
    }
    *sp = s;
    return n;
}

size_t sd__latex_width(const char *s)
{
    return (width_tenths(&s, 0, 0) + 9) / 10;
}

/* A sum being written term by term, with line breaks.  col counts what the
 * line shows left of the "&" too (the row's name; "\quad" on a continuation
 * line), so that the whole line fits LINE_WIDTH. */
typedef struct term_writer {
    sd_buf *out;
    sd_buf tmp;
    size_t col, indent; /* indent: col at the start of a continuation line */
    size_t reserve;     /* width kept free for the closers of open \Bigl( groups */
    int empty;          /* no term on this line yet */
    int first;
} term_writer;

/* lhs: what the row shows before its first term ("\tau_{1} =", "L = T - U ="). */
static void tw_init(term_writer *w, sd_buf *out, sd_ctx *ctx, const char *lhs, const char *between)
{
    w->out = out;
    sd_buf_init(&w->tmp, ctx);
    w->indent = sd__latex_width(lhs) + 4; /* " = " and "\quad" */
    w->col = sd__latex_width(lhs) + 2 + sd__latex_width(between);
    w->reserve = 0;
    w->empty = 1;
    w->first = 1;
}

/* The width a line may fill: LINE_WIDTH less what open groups still append. */
static size_t tw_limit(const term_writer *w)
{
    return w->reserve + 20 < LINE_WIDTH ? LINE_WIDTH - w->reserve : 20;
}

/* Appends the term rendered in w->tmp: " + term" or " - term" (or the bare
 * term first), reading the sign off the printed LaTeX, breaking the line
 * (align* continuation "\\ &\quad") when it would grow too long. */
static sd_status tw_flush(term_writer *w)
{
    const char *t = w->tmp.data ? w->tmp.data : "";
    size_t len;
    int broke = 0;
    if (w->tmp.failed) return SD_ENOMEM;
    len = sd__latex_width(t) + (w->first || t[0] == '-' ? 0 : 2); /* " + " (a "-" is in t) */
    /* the row's first term never breaks (nothing is on its line yet); the
     * first term inside the \Bigl( of a broken product may */
    if (!w->empty && w->col + len > tw_limit(w)) {
        sd_buf_puts(w->out, " \\\\\n&\\quad");
        w->col = w->indent;
        broke = 1;
    }
    if (!w->first) {
        if (t[0] == '-') sd_buf_puts(w->out, " - "), t++;
        else sd_buf_puts(w->out, " + ");
    } else if (broke) {
        sd_buf_putn(w->out, " ", 1); /* "\quad w" would be \quadw */
    }
    sd_buf_puts(w->out, t);
    w->col += len;
    w->empty = 0;
    w->first = 0;
    w->tmp.len = 0;
    if (w->tmp.data) w->tmp.data[0] = '\0';
    return SD_OK;
}

/* How deep products are opened (a \Bigl( inside a \Bigl( ...): deeper
 * terms print whole. */
#define TW_MAX_DEPTH 12

static sd_status tw_sum(term_writer *w, sd_ctx *ctx, sd_expr *e, int depth);

static sd_status tw_factors(term_writer *w, sd_ctx *ctx, sd_expr *t);

/* Appends `head \Bigl( S \Bigr) tail`, the terms of the sum S written by
 * tw_sum so that they break across lines: \left( ... \right) cannot span
 * the rows of an align*, \Bigl( ... \Bigr) can.  head (which may be "" or
 * "-") is the term's sign and its other factors; head_expr, the product head
 * prints, when head itself is wider than a line (six cosines of URDF joint
 * names): then it is written factor by factor. */
static sd_status tw_group(term_writer *w, sd_ctx *ctx, const char *head, sd_expr *head_expr,
                          sd_expr *S, const char *tail, int depth)
{
    sd_status st;
    int first;
    size_t reserve;
    if (head_expr) {
        sd_buf_puts(&w->tmp, head);
        if ((st = tw_factors(w, ctx, head_expr)) != SD_OK) return st;
        sd_buf_puts(w->out, " \\Bigl(");
        w->col++;
    } else {
        sd_buf_puts(&w->tmp, head);
        sd_buf_puts(&w->tmp, head[0] && strcmp(head, "-") != 0 ? " \\Bigl(" : "\\Bigl(");
        if ((st = tw_flush(w)) != SD_OK) return st;
    }
    first = w->first;
    w->first = 1;
    reserve = 1 + (tail && tail[0] ? sd__latex_width(tail) : 0);
    w->reserve += reserve;
    st = tw_sum(w, ctx, S, depth + 1);
    w->reserve -= reserve;
    w->first = first;
    if (st != SD_OK) return st;
    sd_buf_puts(w->out, "\\Bigr)");
    w->col++;
    if (tail && tail[0]) {
        if (tail[0] != '^') sd_buf_puts(w->out, " ");
        sd_buf_puts(w->out, tail);
        w->col += sd__latex_width(tail);
    }
    return w->out->failed ? SD_ENOMEM : SD_OK;
}

/* Appends the product t (printed in w->tmp) factor by factor, breaking the
 * line between factors ("\cdot" at the start of the next line) when it
 * would grow too long: cos q1 cos q2 ... of long URDF names.  A product
 * with a denominator prints whole (its \frac cannot be split). */
static sd_status tw_factors(term_writer *w, sd_ctx *ctx, sd_expr *t)
{
    sd_status st = SD_OK;
    size_t i, np = sd_expr_npairs(t);
    sd_buf f;
    int prev_fn = 0;
    for (i = 0; i < np; i++)
        if (sd_expr_is_negative_number(sd_expr_pair_num(t, i))) return tw_flush(w);
    w->tmp.len = 0;
    if (w->tmp.data) w->tmp.data[0] = 0;
    if (!sd_expr_is_one(sd_expr_coef(t))) {
        if ((st = sd_print_latex(sd_expr_coef(t), &w->tmp)) != SD_OK) return st;
        if (w->tmp.data && strcmp(w->tmp.data, "-1") == 0) w->tmp.len = 1, w->tmp.data[1] = 0;
        else sd_buf_putn(&w->tmp, " ", 1);
    }
    sd_buf_init(&f, ctx);
    for (i = 0; i < np && st == SD_OK; i++) {
        sd_expr *b = sd_expr_pair_expr(t, i);
        sd_expr *x = sd_expr_is_one(sd_expr_pair_num(t, i)) ? b : sd_expr_pow(ctx, b, sd_expr_pair_num(t, i));
        size_t len;
        f.len = 0;
        if (!x) {
            st = sd_ctx_status(ctx);
            break;
        }
        if ((st = sd_print_latex(x, &f)) != SD_OK || f.failed || !f.data) break;
        if (i == 0) {
            sd_buf_puts(&w->tmp, f.data);
            st = tw_flush(w);
        } else {
            len = sd__latex_width(f.data);
            if (w->col + len > tw_limit(w)) {
                sd_buf_puts(w->out, " \\\\\n&\\quad \\cdot ");
                w->col = w->indent + 2;
            } else {
                sd_buf_puts(w->out, prev_fn ? " \\, " : " ");
            }
            sd_buf_puts(w->out, f.data);
            w->col += len;
        }
        prev_fn = sd_expr_kind(b) == SD_FUNC;
    }
    if (st == SD_OK && f.failed) st = SD_ENOMEM;
    sd_buf_free(&f);
    return st != SD_OK ? st : w->out->failed ? SD_ENOMEM : SD_OK;
}

/* Appends the term t; a term wider than a line that is a product with a sum
 * among its factors (c m l (a + b + ...) \cos q) is opened: the other
 * factors, then the widest such sum's terms as a \Bigl( group. */
static sd_status tw_term(term_writer *w, sd_ctx *ctx, sd_expr *t, int depth)
{
    sd_status st;
    size_t i, best = (size_t)-1, bestw = 0;
    sd_buf scratch, tail;
    sd_expr *rest;
    char *head;
    if ((st = sd_print_latex(t, &w->tmp)) != SD_OK) return st;
    if (w->tmp.failed) return SD_ENOMEM;
    if (depth >= TW_MAX_DEPTH || sd_expr_kind(t) != SD_MUL || !w->tmp.data ||
        sd__latex_width(w->tmp.data) + w->indent <= tw_limit(w))
        return tw_flush(w);
    sd_buf_init(&scratch, ctx);
    sd_buf_init(&tail, ctx);
    for (i = 0; i < sd_expr_npairs(t); i++) {
        sd_expr *b = sd_expr_pair_expr(t, i);
        size_t bw;
        sd_expr *x = sd_expr_pair_num(t, i);
        if (sd_expr_kind(b) != SD_ADD || sd_expr_is_negative_number(x) || sd_expr_kind(x) != SD_NUM)
            continue;
        if (!sd_expr_is_one(x)) { /* a positive integer power: \Bigl( ... \Bigr)^{k} */
            scratch.len = 0;
            if (sd_print_latex(x, &scratch) != SD_OK || !scratch.data ||
                strspn(scratch.data, "0123456789") != strlen(scratch.data))
                continue;
        }
        scratch.len = 0;
        if (sd_print_latex(b, &scratch) != SD_OK || !scratch.data) continue;
        bw = sd__latex_width(scratch.data);
        if (bw > bestw) bestw = bw, best = i;
    }
    if (best == (size_t)-1) {
        sd_buf_free(&scratch);
        sd_buf_free(&tail);
        return tw_factors(w, ctx, t);
    }
    {
        sd_expr *b = sd_expr_pair_expr(t, best), *x = sd_expr_pair_num(t, best);
        rest = sd_expr_div(ctx, t, sd_expr_is_one(x) ? b : sd_expr_pow(ctx, b, x));
        tail.len = 0;
        if (!sd_expr_is_one(x)) {
            sd_buf_puts(&tail, "^{");
            st = sd_print_latex(x, &tail); /* digits: checked when chosen */
            sd_buf_puts(&tail, "}");
        }
    }
    scratch.len = 0;
    if (!rest || (st = sd_print_latex(rest, &scratch)) != SD_OK || scratch.failed) {
        sd_buf_free(&scratch);
        sd_buf_free(&tail);
        return rest ? (st != SD_OK ? st : SD_ENOMEM) : sd_ctx_status(ctx);
    }
    head = scratch.data ? scratch.data : "";
    if (strcmp(head, "1") == 0) head[0] = 0;
    else if (strcmp(head, "-1") == 0) head[1] = 0;
    w->tmp.len = 0;
    if (w->tmp.data) w->tmp.data[0] = 0;
    st = tw_group(w, ctx, head,
                  sd_expr_kind(rest) == SD_MUL && sd__latex_width(head) + w->indent > tw_limit(w) ? rest : NULL,
                  sd_expr_pair_expr(t, best), tail.data, depth);
    sd_buf_free(&scratch);
    sd_buf_free(&tail);
    return st;
}

static sd_status tw_sum(term_writer *w, sd_ctx *ctx, sd_expr *e, int depth)
{
    sd_status st;
    size_t i;
    if (!e) return sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_ENOMEM;
    if (sd_expr_kind(e) != SD_ADD) return tw_term(w, ctx, e, depth);
    if (!sd_expr_is_zero(sd_expr_coef(e))) {
        if ((st = sd_print_latex(sd_expr_coef(e), &w->tmp)) != SD_OK) return st;
        if ((st = tw_flush(w)) != SD_OK) return st;
    }
    for (i = 0; i < sd_expr_npairs(e); i++) {
        sd_expr *t = sd_expr_scale(ctx, sd_expr_pair_num(e, i), sd_expr_pair_expr(e, i));
        if (!t) return sd_ctx_status(ctx);
        if ((st = tw_term(w, ctx, t, depth)) != SD_OK) return st;
    }
    return SD_OK;
}

/* Appends e as terms (the top-level terms of a sum, one at a time). */
static sd_status tw_expr(term_writer *w, sd_ctx *ctx, sd_expr *e)
{
    return tw_sum(w, ctx, e, 0);
}

static sd_status tw_done(term_writer *w)
{
    if (w->first) sd_buf_puts(w->out, "0");
    sd_buf_free(&w->tmp);
    return w->out->failed ? SD_ENOMEM : SD_OK;
}

/* Equation i as a textbook prints it: tau_i = sum_j M_ij qdd_j + (C qd)_i +
 * G_i + D_i, each piece in its compact form, rather than tau_i collected as
 * one polynomial (which mixes the inertia terms of different accelerations). */
sd_status sd__latex_equation(sd_buf *out, const sd_dynamics *d, size_t i)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, j, k;
    term_writer w;
    sd_status st = SD_OK;
    sd_expr **state = NULL, *rest[3];
    sd_buf scratch;
    if (!d->V || !d->G || !d->D) return put_latex(out, sd__latex_pick(d->tau, d->tau_compact, i));
    state = sd_ctx_alloc(ctx, 2 * n * sizeof *state);
    if (!state) return sd_ctx_status(ctx);
    for (j = 0; j < n; j++) state[j] = d->q[j], state[n + j] = d->qd[j];
    tw_init(&w, out, ctx, "\\tau_{1}", "");
    sd_buf_init(&scratch, ctx);
    for (j = 0; j < n && st == SD_OK; j++) {
        sd_expr *mij = sd__latex_pick(d->M, d->M_compact, i * n + j);
        int wide = 0;
        scratch.len = 0;
        if (!mij || sd_expr_is_zero(mij)) continue;
        /* the row's first term whole, "(M_ij) qdd_j" after "tau_i =": M_ij
         * alone may fit where the term does not (Furuta's tau_1 ran 1.4 pt
         * off the page); a later term opened so could leave its "\Bigl("
         * at the end of a line */
        if (sd_expr_kind(mij) == SD_ADD && sd_print_latex(mij, &scratch) == SD_OK && scratch.data) {
            wide = sd__latex_width(scratch.data) > LINE_WIDTH;
            sd_buf_puts(&scratch, "()");
            if (w.first && sd_print_latex(d->qdd[j], &scratch) == SD_OK && scratch.data)
                wide = wide || sd__latex_width(scratch.data) + w.indent > tw_limit(&w);
        }
        if (wide) {
            /* too wide for one line: its terms across lines */
            scratch.len = 0;
            if ((st = sd_print_latex(d->qdd[j], &scratch)) != SD_OK) break;
            st = tw_group(&w, ctx, "", NULL, mij, scratch.data, 0);
            continue;
        } else if (sd_expr_kind(mij) == SD_ADD) {
            sd_buf_puts(&w.tmp, "\\left(");
            if ((st = sd_print_latex(mij, &w.tmp)) != SD_OK) break;
            sd_buf_puts(&w.tmp, "\\right) ");
            st = sd_print_latex(d->qdd[j], &w.tmp);
        } else {
            st = sd_print_latex(sd_expr_mul(ctx, mij, d->qdd[j]), &w.tmp);
        }
        if (st == SD_OK) st = tw_flush(&w);
    }
    rest[0] = d->V[i];
    rest[1] = sd__latex_pick(d->G, d->G_compact, i);
    rest[2] = sd__latex_pick(d->D, d->D_compact, i);
    for (k = 0; k < 3 && st == SD_OK; k++) {
        sd_expr *e = rest[k];
        if (!e || sd_expr_is_zero(e)) continue;
        if (k == 0) e = sd_expr_compact(ctx, e, 2 * n, state);
        st = tw_expr(&w, ctx, e);
    }
    if (st == SD_OK) st = tw_done(&w);
    else sd_buf_free(&w.tmp);
    sd_buf_free(&scratch);
    sd_ctx_dealloc(ctx, state, 2 * n * sizeof *state);
    return st;
}

/* `NAME = expr` as an align* row, broken into lines when long; `between`
 * goes after the "=" (the Lagrangian row says "L = T - U = ..."). */
sd_status sd__latex_row(sd_buf *out, sd_ctx *ctx, const char *lhs, const char *between,
                               sd_expr *e)
{
    term_writer w;
    sd_status st;
    sd_buf_puts(out, lhs);
    sd_buf_puts(out, " &= ");
    sd_buf_puts(out, between);
    tw_init(&w, out, ctx, lhs, between);
    st = tw_expr(&w, ctx, e);
    if (st == SD_OK) return tw_done(&w);
    sd_buf_free(&w.tmp);
    return st;
}

/* A matrix: a bmatrix of its entries when they are short; otherwise (and
 * always when `named`, unless all entries are 0) a bmatrix of entry names
 * (NAME_{ij}) followed by the nonzero entries, one per row (only i <= j
 * when symmetric), so that nothing runs off the page. */
/* See codegen/latex_lines.h. */
void sd__latex_entry_label(char *lbl, size_t size, const char *name, size_t i, size_t j, size_t rows,
                           size_t cols)
{
    if (cols == 1) snprintf(lbl, size, "%s_{%zu}", name, i + 1);
    else if (rows > 9 || cols > 9) snprintf(lbl, size, "%s_{%zu,%zu}", name, i + 1, j + 1);
    else snprintf(lbl, size, "%s_{%zu%zu}", name, i + 1, j + 1);
}

/* See codegen/latex_lines.h. */
void sd__latex_name_grid(sd_buf *out, const char *lhs, const char *name, sd_expr **plain,
                         sd_expr **compact, size_t rows, size_t cols, int symmetric)
{
    size_t i, j;
    char lbl[64];
    /* a grid of labels as wide as a page holds; beyond, the matrix of
     * labels in one symbol (a 32-joint tree's M) */
    sd__latex_entry_label(lbl, sizeof lbl, name, rows - 1, cols - 1, rows, cols);
    if (cols * (sd__latex_width(lbl) + 2) > MATRIX_WIDTH) {
        if (cols == 1)
            sd_buf_printf(out, "\\begin{equation*}\n%s = \\bigl[%s_{i}\\bigr]_{i = 1, \\ldots, %zu}\n"
                               "\\end{equation*}\n", lhs, name, rows);
        else
            sd_buf_printf(out, "\\begin{equation*}\n%s = \\bigl[%s_{i,j}\\bigr]_{i = 1, \\ldots, %zu;\\ "
                               "j = 1, \\ldots, %zu}\n\\end{equation*}\n", lhs, name, rows, cols);
        return;
    }
    sd_buf_printf(out, "\\begin{equation*}\n%s = \\begin{bmatrix}\n", lhs);
    for (i = 0; i < rows; i++) {
        for (j = 0; j < cols; j++) {
            sd_expr *e = sd__latex_pick(plain, compact, i * cols + j);
            sd_buf_puts(out, j ? " & " : "  ");
            if (e && sd_expr_is_zero(e)) {
                sd_buf_puts(out, "0");
            } else {
                int lower = symmetric && j < i;
                sd__latex_entry_label(lbl, sizeof lbl, name, lower ? j : i, lower ? i : j, rows, cols);
                sd_buf_puts(out, lbl);
            }
        }
        sd_buf_puts(out, i + 1 < rows ? " \\\\\n" : "\n");
    }
    sd_buf_puts(out, "\\end{bmatrix}\n\\end{equation*}\n");
}

sd_status sd__latex_matrix(sd_buf *out, sd_ctx *ctx, const char *lhs, const char *name,
                            sd_expr **plain, sd_expr **compact, size_t rows, size_t cols,
                            int symmetric, int named)
{
    size_t i, j, widest = 0;
    sd_status st;
    sd_buf tmp;
    int any = 0, inline_entries;
    if (named) {
        inline_entries = 1;
        for (i = 0; i < rows * cols && inline_entries; i++) {
            sd_expr *e = sd__latex_pick(plain, compact, i);
            if (e && !sd_expr_is_zero(e)) inline_entries = 0;
        }
    } else {
        sd_buf_init(&tmp, ctx);
        for (i = 0; i < rows * cols; i++) {
            tmp.len = 0;
            if ((st = put_latex(&tmp, sd__latex_pick(plain, compact, i))) != SD_OK) {
                sd_buf_free(&tmp);
                return st;
            }
            if (tmp.data && sd__latex_width(tmp.data) > widest) widest = sd__latex_width(tmp.data);
        }
        sd_buf_free(&tmp);
        inline_entries = widest * cols <= MATRIX_WIDTH;
    }
    if (!inline_entries) {
        sd__latex_name_grid(out, lhs, name, plain, compact, rows, cols, symmetric);
    } else {
        sd_buf_printf(out, "\\begin{equation*}\n%s = \\begin{bmatrix}\n", lhs);
        for (i = 0; i < rows; i++) {
            for (j = 0; j < cols; j++) {
                sd_buf_puts(out, j ? " & " : "  ");
                if ((st = put_latex(out, sd__latex_pick(plain, compact, i * cols + j))) != SD_OK) return st;
            }
            sd_buf_puts(out, i + 1 < rows ? " \\\\\n" : "\n");
        }
        sd_buf_puts(out, "\\end{bmatrix}\n\\end{equation*}\n");
        return out->failed ? SD_ENOMEM : SD_OK;
    }
    sd_buf_puts(out, "\\begin{align*}\n");
    for (i = 0; i < rows; i++)
        for (j = symmetric ? i : 0; j < cols; j++) {
            sd_expr *e = sd__latex_pick(plain, compact, i * cols + j);
            char lbl[64];
            if (!e || sd_expr_is_zero(e)) continue;
            if (any) sd_buf_puts(out, " \\\\\n");
            sd__latex_entry_label(lbl, sizeof lbl, name, i, j, rows, cols);
            if ((st = sd__latex_row(out, ctx, lbl, "", e)) != SD_OK) return st;
            any = 1;
        }
    sd_buf_puts(out, "\n\\end{align*}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}

/* Equation i of a listing with temporaries: tau_i = sum_j M_ij qdd_j +
 * sum_j C_ij qd_j + G_i + D_i with the entries by name (they are defined
 * just above); the entries themselves would repeat the matrices. */
static sd_status put_latex_equation_named(sd_buf *out, const sd_dynamics *d,
                                          const sd__latex_labels *lb, size_t i, int show_d)
{
    size_t n = d->n, j;
    term_writer w;
    sd_status st = SD_OK;
    sd_expr *e;
    char lbl[64];
    tw_init(&w, out, d->ctx, "\\tau_{1}", "");
    for (j = 0; j < n && st == SD_OK; j++) {
        e = sd__latex_pick(d->M, d->M_compact, i * n + j);
        if (!e || sd_expr_is_zero(e)) continue;
        sd__latex_entry_label(lbl, sizeof lbl, lb->M, i < j ? i : j, i < j ? j : i, n, n);
        sd_buf_printf(&w.tmp, "%s ", lbl);
        if ((st = sd_print_latex(d->qdd[j], &w.tmp)) == SD_OK) st = tw_flush(&w);
    }
    for (j = 0; j < n && st == SD_OK; j++) {
        e = sd__latex_pick(d->C, d->C_compact, i * n + j);
        if (!e || sd_expr_is_zero(e)) continue;
        sd__latex_entry_label(lbl, sizeof lbl, lb->C, i, j, n, n);
        sd_buf_printf(&w.tmp, "%s ", lbl);
        if ((st = sd_print_latex(d->qd[j], &w.tmp)) == SD_OK) st = tw_flush(&w);
    }
    e = sd__latex_pick(d->G, d->G_compact, i);
    if (st == SD_OK && e && !sd_expr_is_zero(e)) {
        sd_buf_printf(&w.tmp, "%s_{%zu}", lb->G, i + 1);
        st = tw_flush(&w);
    }
    e = sd__latex_pick(d->D, d->D_compact, i);
    if (st == SD_OK && show_d && e && !sd_expr_is_zero(e)) {
        sd_buf_printf(&w.tmp, "%s_{%zu}", lb->D, i + 1);
        st = tw_flush(&w);
    }
    if (st == SD_OK) return tw_done(&w);
    sd_buf_free(&w.tmp);
    return st;
}

/* 1 if some name of the model prints with `head` as its letter (head alone,
 * head_{...}, or dotted): a parameter tau1 prints \tau_{1}, which the
 * generalized force must then not be. */
static int latex_head_taken(const sd_dynamics *d, sd_buf *tmp, const char *head)
{
    size_t i, k, hl = strlen(head);
    const sd_model *m = d->model;
    if (!m) return 0;
    for (i = 0; i < sd_model_nparams(m) + 3 * sd_model_ncoords(m); i++) {
        sd_expr *e = i < sd_model_nparams(m) ? sd_model_param(m, i)
                           : (k = i - sd_model_nparams(m), k % 3 == 0)
                               ? sd_model_q(m, k / 3)
                               : k % 3 == 1 ? sd_model_qd(m, k / 3) : sd_model_qdd(m, k / 3);
        const char *s;
        tmp->len = 0;
        if (sd_print_latex(e, tmp) != SD_OK || !tmp->data) continue;
        s = tmp->data;
        if (strncmp(s, "\\dot{", 5) == 0) s += 5;
        else if (strncmp(s, "\\ddot{", 6) == 0) s += 6;
        if (strncmp(s, head, hl) == 0 && (s[hl] == 0 || s[hl] == '_' || s[hl] == '}')) return 1;
    }
    return 0;
}

/* The generalized force's letter: \tau unless a model name prints with it
 * (then Q, u, F: the letters symdyn verify reads as the force). */
const char *sd__latex_force(const sd_dynamics *d)
{
    static const char *const cand[] = {"\\tau", "Q", "u", "F"};
    size_t i;
    sd_buf tmp;
    const char *r = NULL;
    sd_buf_init(&tmp, d->ctx);
    for (i = 0; i < sizeof cand / sizeof cand[0] && !r; i++)
        if (!latex_head_taken(d, &tmp, cand[i])) r = cand[i];
    sd_buf_free(&tmp);
    return r ? r : "\\tau";
}

/* 1 if some parameter or coordinate prints as head_{DIGITS}, the shape of
 * an entry label. */
static int latex_label_taken(const sd_dynamics *d, sd_buf *tmp, const char *head)
{
    size_t i, hl = strlen(head), k;
    const sd_model *m = d->model;
    if (!m) return 0;
    for (i = 0; i < sd_model_nparams(m) + sd_model_ncoords(m); i++) {
        sd_expr *e = i < sd_model_nparams(m) ? sd_model_param(m, i)
                                             : sd_model_q(m, i - sd_model_nparams(m));
        const char *s;
        tmp->len = 0;
        if (sd_print_latex(e, tmp) != SD_OK || !tmp->data) continue;
        s = tmp->data;
        if (strncmp(s, head, hl) != 0 || strncmp(s + hl, "_{", 2) != 0) continue;
        for (k = hl + 2; s[k] >= '0' && s[k] <= '9'; k++) continue;
        if (k > hl + 2 && strcmp(s + k, "}") == 0) return 1;
    }
    return 0;
}

/* See codegen/latex_lines.h. */
void sd__latex_labels_of(const sd_dynamics *d, sd__latex_labels *lb)
{
    char *const out[] = {lb->M, lb->C, lb->G, lb->D};
    static const char *const head[] = {"M", "C", "G", "D"};
    sd_buf tmp;
    size_t i;
    sd_buf_init(&tmp, d->ctx);
    for (i = 0; i < sizeof head / sizeof head[0]; i++)
        snprintf(out[i], sizeof lb->M, latex_label_taken(d, &tmp, head[i]) ? "\\mathbf{%s}" : "%s",
                 head[i]);
    sd_buf_free(&tmp);
}

/* See codegen/latex_lines.h. */
sd_status sd__latex_equations(sd_buf *out, const sd_dynamics *d, const char *force, int named,
                              int show_d)
{
    size_t n = d->n, i;
    sd_status st;
    sd__latex_labels lb;
    sd__latex_labels_of(d, &lb);
    sd_buf_puts(out, "\\begin{align*}\n");
    for (i = 0; i < n; i++) {
        if (!d->model || sd_model_is_actuated(d->model, i)) sd_buf_printf(out, "%s_{%zu} &= ", force, i + 1);
        else sd_buf_puts(out, "0 &= ");
        st = named ? put_latex_equation_named(out, d, &lb, i, show_d) : sd__latex_equation(out, d, i);
        if (st != SD_OK) return st;
        sd_buf_puts(out, i + 1 < n ? " \\\\\n" : "\n");
    }
    sd_buf_puts(out, "\\end{align*}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}
