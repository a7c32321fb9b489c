/*
 * src/codegen/emit.c -- plain-text (sd_emit_text) and LaTeX (sd_emit_latex)
 * listings of derived dynamics.  Both print the *_compact forms when the
 * derivation made them (they are the readable ones) and the plain forms
 * otherwise; a missing entry prints as 0.
 */
#include <stdio.h>
#include <string.h>

#include "symdyn/codegen.h"

static const sd_expr *pick1(const sd_expr *plain, const sd_expr *compact)
{
    return compact ? compact : plain;
}

static const sd_expr *pickv(sd_expr **plain, sd_expr **compact, size_t i)
{
    if (compact && compact[i]) return compact[i];
    return plain ? plain[i] : NULL;
}

static sd_status put_text(sd_buf *b, const sd_expr *e)
{
    if (!e) {
        sd_buf_puts(b, "0");
        return SD_OK;
    }
    return sd_print_text(b, e);
}

static sd_status put_latex(sd_buf *b, const sd_expr *e)
{
    if (!e) {
        sd_buf_puts(b, "0");
        return SD_OK;
    }
    return sd_print_latex(b, e);
}

static sd_status check_dyn(const sd_dynamics *d, const sd_buf *out)
{
    if (!d || !d->ctx) return SD_EINVAL;
    if (!out || !d->M || d->n == 0) return sd_ctx_error(d->ctx, SD_EINVAL, "emit: incomplete dynamics");
    return SD_OK;
}

sd_status sd_emit_text(const sd_dynamics *d, sd_buf *out)
{
    size_t n, i, j;
    sd_status st = check_dyn(d, out);
    if (st != SD_OK) return st;
    n = d->n;
    sd_buf_puts(out, "T = ");
    if ((st = put_text(out, pick1(d->T, d->T_compact))) != SD_OK) return st;
    sd_buf_puts(out, "\nU = ");
    if ((st = put_text(out, pick1(d->U, d->U_compact))) != SD_OK) return st;
    sd_buf_puts(out, "\nL = ");
    if ((st = put_text(out, pick1(d->L, d->L_compact))) != SD_OK) return st;
    sd_buf_puts(out, "\n");
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            sd_buf_printf(out, "M[%zu,%zu] = ", i + 1, j + 1);
            if ((st = put_text(out, pickv(d->M, d->M_compact, i * n + j))) != SD_OK) return st;
            sd_buf_puts(out, "\n");
        }
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            sd_buf_printf(out, "C[%zu,%zu] = ", i + 1, j + 1);
            if ((st = put_text(out, pickv(d->C, d->C_compact, i * n + j))) != SD_OK) return st;
            sd_buf_puts(out, "\n");
        }
    }
    for (i = 0; i < n; i++) {
        sd_buf_printf(out, "G[%zu] = ", i + 1);
        if ((st = put_text(out, pickv(d->G, d->G_compact, i))) != SD_OK) return st;
        sd_buf_puts(out, "\n");
    }
    for (i = 0; i < n; i++) {
        sd_buf_printf(out, "D[%zu] = ", i + 1);
        if ((st = put_text(out, pickv(d->D, d->D_compact, i))) != SD_OK) return st;
        sd_buf_puts(out, "\n");
    }
    for (i = 0; i < n; i++) {
        sd_buf_printf(out, "tau[%zu] = ", i + 1);
        if ((st = put_text(out, pickv(d->tau, d->tau_compact, i))) != SD_OK) return st;
        sd_buf_puts(out, "\n");
    }
    return out->failed ? SD_ENOMEM : SD_OK;
}

/* text for the LaTeX body: the special characters of a model name escaped */
static void put_latex_text(sd_buf *b, const char *s)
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

static int all_zero(sd_expr **v, size_t n)
{
    size_t i;
    if (!v) return 1;
    for (i = 0; i < n; i++)
        if (v[i] && !sd_expr_is_zero(v[i])) return 0;
    return 1;
}

/* Long sums are broken into lines of about LINE_WIDTH visible characters
 * (what a page of an article shows of a display); the LaTeX source is much
 * longer than what it displays, so commands, braces and scripts don't count. */
#define LINE_WIDTH 60

static size_t visible_len(const char *s)
{
    size_t n = 0;
    while (*s) {
        if (*s == '\\') {
            s++;
            if (*s >= 'a' && *s <= 'z') {
                while ((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z')) s++;
                if (*s == ' ') s++;
                n++; /* a Greek letter or an operator name shows as about one glyph */
                continue;
            }
            if (*s) s++;
            continue;
        }
        if (*s != '{' && *s != '}' && *s != '^' && *s != '_' && *s != ' ') n++;
        s++;
    }
    return n;
}

/* A sum being written term by term, with line breaks. */
typedef struct term_writer {
    sd_buf *out;
    sd_buf tmp;
    size_t col;
    int first;
} term_writer;

static void tw_init(term_writer *w, sd_buf *out, sd_ctx *ctx)
{
    w->out = out;
    sd_buf_init(&w->tmp, ctx);
    w->col = 0;
    w->first = 1;
}

/* Appends the term rendered in w->tmp: " + term" or " - term" (or the bare
 * term first), reading the sign off the printed LaTeX, breaking the line
 * (align* continuation "\\ &\quad") when it would grow too long. */
static sd_status tw_flush(term_writer *w)
{
    const char *t = w->tmp.data ? w->tmp.data : "";
    size_t len;
    if (w->tmp.failed) return SD_ENOMEM;
    len = visible_len(t);
    if (!w->first) {
        if (w->col > 0 && w->col + len > LINE_WIDTH) {
            sd_buf_puts(w->out, " \\\\\n&\\quad");
            w->col = 0;
        }
        if (t[0] == '-') sd_buf_puts(w->out, " - "), t++;
        else sd_buf_puts(w->out, " + ");
    }
    sd_buf_puts(w->out, t);
    w->col += len;
    w->first = 0;
    w->tmp.len = 0;
    if (w->tmp.data) w->tmp.data[0] = '\0';
    return SD_OK;
}

/* Appends e as terms (the top-level terms of a sum, one at a time). */
static sd_status tw_expr(term_writer *w, sd_ctx *ctx, const sd_expr *e)
{
    sd_status st;
    size_t i;
    if (!e) return sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_ENOMEM;
    if (sd_expr_kind(e) != SD_ADD) {
        if ((st = sd_print_latex(&w->tmp, e)) != SD_OK) return st;
        return tw_flush(w);
    }
    if (!sd_expr_is_zero(sd_expr_coef(e))) {
        if ((st = sd_print_latex(&w->tmp, sd_expr_coef(e))) != SD_OK) return st;
        if ((st = tw_flush(w)) != SD_OK) return st;
    }
    for (i = 0; i < sd_expr_npairs(e); i++) {
        sd_expr *t = sd_expr_scale(ctx, sd_expr_pair_num(e, i), sd_expr_pair_expr(e, i));
        if (!t) return sd_ctx_status(ctx);
        if ((st = sd_print_latex(&w->tmp, t)) != SD_OK) return st;
        if ((st = tw_flush(w)) != SD_OK) return st;
    }
    return SD_OK;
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
static sd_status put_latex_equation(sd_buf *out, const sd_dynamics *d, size_t i)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, j, k;
    term_writer w;
    sd_status st = SD_OK;
    sd_expr **state = NULL, *rest[3];
    if (!d->V || !d->G || !d->D) return put_latex(out, pickv(d->tau, d->tau_compact, i));
    state = sd_ctx_alloc(ctx, 2 * n * sizeof *state);
    if (!state) return sd_ctx_status(ctx);
    for (j = 0; j < n; j++) state[j] = d->q[j], state[n + j] = d->qd[j];
    tw_init(&w, out, ctx);
    for (j = 0; j < n && st == SD_OK; j++) {
        const sd_expr *mij = pickv(d->M, d->M_compact, i * n + j);
        if (!mij || sd_expr_is_zero(mij)) continue;
        if (sd_expr_kind(mij) == SD_ADD) {
            sd_buf_puts(&w.tmp, "\\left(");
            if ((st = sd_print_latex(&w.tmp, mij)) != SD_OK) break;
            sd_buf_puts(&w.tmp, "\\right) ");
            st = sd_print_latex(&w.tmp, d->qdd[j]);
        } else {
            st = sd_print_latex(&w.tmp, sd_expr_mul(ctx, (sd_expr *)mij, d->qdd[j]));
        }
        if (st == SD_OK) st = tw_flush(&w);
    }
    rest[0] = d->V[i];
    rest[1] = (sd_expr *)pickv(d->G, d->G_compact, i);
    rest[2] = (sd_expr *)pickv(d->D, d->D_compact, i);
    for (k = 0; k < 3 && st == SD_OK; k++) {
        sd_expr *e = rest[k];
        if (!e || sd_expr_is_zero(e)) continue;
        if (k == 0) e = sd_expr_compact(ctx, e, 2 * n, state);
        st = tw_expr(&w, ctx, e);
    }
    if (st == SD_OK) st = tw_done(&w);
    else sd_buf_free(&w.tmp);
    sd_ctx_dealloc(ctx, state, 2 * n * sizeof *state);
    return st;
}

/* `NAME = expr` as an align* row, broken into lines when long. */
static sd_status put_latex_row(sd_buf *out, sd_ctx *ctx, const char *lhs, const sd_expr *e)
{
    term_writer w;
    sd_status st;
    sd_buf_puts(out, lhs);
    sd_buf_puts(out, " &= ");
    if (strcmp(lhs, "L") == 0) sd_buf_puts(out, "T - U = ");
    tw_init(&w, out, ctx);
    st = tw_expr(&w, ctx, e);
    if (st == SD_OK) return tw_done(&w);
    sd_buf_free(&w.tmp);
    return st;
}

/* A matrix: a bmatrix of its entries when they are short; otherwise a
 * bmatrix of entry names (NAME_{ij}) followed by the nonzero entries, one
 * per row (only i <= j when symmetric), so that nothing runs off the page. */
static sd_status put_matrix(sd_buf *out, sd_ctx *ctx, const char *lhs, const char *name,
                            sd_expr **plain, sd_expr **compact, size_t rows, size_t cols,
                            int symmetric)
{
    size_t i, j, widest = 0;
    sd_status st;
    sd_buf tmp;
    int any = 0;
    sd_buf_init(&tmp, ctx);
    for (i = 0; i < rows * cols; i++) {
        tmp.len = 0;
        if ((st = put_latex(&tmp, pickv(plain, compact, i))) != SD_OK) {
            sd_buf_free(&tmp);
            return st;
        }
        if (tmp.data && visible_len(tmp.data) > widest) widest = visible_len(tmp.data);
    }
    sd_buf_free(&tmp);
    sd_buf_printf(out, "\\begin{equation*}\n%s = \\begin{bmatrix}\n", lhs);
    for (i = 0; i < rows; i++) {
        for (j = 0; j < cols; j++) {
            const sd_expr *e = pickv(plain, compact, i * cols + j);
            sd_buf_puts(out, j ? " & " : "  ");
            if (widest * cols <= LINE_WIDTH) {
                if ((st = put_latex(out, e)) != SD_OK) return st;
            } else if (e && sd_expr_is_zero(e)) {
                sd_buf_puts(out, "0");
            } else if (symmetric && j < i) {
                sd_buf_printf(out, "%s_{%zu%zu}", name, j + 1, i + 1);
            } else {
                sd_buf_printf(out, cols == 1 ? "%s_{%zu}" : "%s_{%zu%zu}", name, i + 1, j + 1);
            }
        }
        sd_buf_puts(out, i + 1 < rows ? " \\\\\n" : "\n");
    }
    sd_buf_puts(out, "\\end{bmatrix}\n\\end{equation*}\n");
    if (widest * cols <= LINE_WIDTH) return SD_OK;
    sd_buf_puts(out, "\\begin{align*}\n");
    for (i = 0; i < rows; i++)
        for (j = symmetric ? i : 0; j < cols; j++) {
            const sd_expr *e = pickv(plain, compact, i * cols + j);
            char lbl[64];
            if (!e || sd_expr_is_zero(e)) continue;
            if (any) sd_buf_puts(out, " \\\\\n");
            if (cols == 1) snprintf(lbl, sizeof lbl, "%s_{%zu}", name, i + 1);
            else snprintf(lbl, sizeof lbl, "%s_{%zu%zu}", name, i + 1, j + 1);
            if ((st = put_latex_row(out, ctx, lbl, e)) != SD_OK) return st;
            any = 1;
        }
    sd_buf_puts(out, "\n\\end{align*}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}

sd_status sd_emit_latex(const sd_dynamics *d, int standalone, sd_buf *out)
{
    size_t n, i;
    sd_status st = check_dyn(d, out);
    const char *name;
    if (st != SD_OK) return st;
    n = d->n;
    name = d->model ? sd_model_name(d->model) : NULL;
    if (standalone) {
        sd_buf_puts(out, "\\documentclass{article}\n\\usepackage{amsmath}\n"
                         "\\allowdisplaybreaks\n");
        if (n > 10) sd_buf_printf(out, "\\setcounter{MaxMatrixCols}{%zu}\n", n);
        sd_buf_puts(out, "\\begin{document}\n\\section*{Dynamics of ");
        put_latex_text(out, name && name[0] ? name : "the model");
        sd_buf_puts(out, "}\n");
        sd_buf_puts(out, "Equations of motion $M(q)\\,\\ddot{q} + C(q,\\dot{q})\\,\\dot{q} + G(q)"
                         " + D(q,\\dot{q}) = \\tau$, derived by symdyn.\n\n");
    } else if (n > 10) {
        sd_buf_printf(out, "\\setcounter{MaxMatrixCols}{%zu}\n", n);
    }
    /* the Lagrangian */
    sd_buf_puts(out, "\\begin{align*}\n");
    if ((st = put_latex_row(out, d->ctx, "T", pick1(d->T, d->T_compact))) != SD_OK) return st;
    sd_buf_puts(out, " \\\\\n");
    if ((st = put_latex_row(out, d->ctx, "U", pick1(d->U, d->U_compact))) != SD_OK) return st;
    sd_buf_puts(out, " \\\\\n");
    if ((st = put_latex_row(out, d->ctx, "L", pick1(d->L, d->L_compact))) != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{align*}\n");
    /* M, C, G (and D) */
    if ((st = put_matrix(out, d->ctx, "M(q)", "M", d->M, d->M_compact, n, n, 1)) != SD_OK) return st;
    if ((st = put_matrix(out, d->ctx, "C(q,\\dot{q})", "C", d->C, d->C_compact, n, n, 0)) != SD_OK)
        return st;
    if ((st = put_matrix(out, d->ctx, "G(q)", "G", d->G, d->G_compact, n, 1, 0)) != SD_OK) return st;
    if (!all_zero(d->D, n) || !all_zero(d->D_compact, n))
        if ((st = put_matrix(out, d->ctx, "D(q,\\dot{q})", "D", d->D, d->D_compact, n, 1, 0)) != SD_OK)
            return st;
    /* the equations of motion, one per coordinate, in the textbook form */
    sd_buf_puts(out, "\\begin{align*}\n");
    for (i = 0; i < n; i++) {
        if (!d->model || sd_model_is_actuated(d->model, i)) sd_buf_printf(out, "\\tau_{%zu} &= ", i + 1);
        else sd_buf_puts(out, "0 &= ");
        if ((st = put_latex_equation(out, d, i)) != SD_OK) return st;
        sd_buf_puts(out, i + 1 < n ? " \\\\\n" : "\n");
    }
    sd_buf_puts(out, "\\end{align*}\n");
    if (standalone) sd_buf_puts(out, "\\end{document}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}
