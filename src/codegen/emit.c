/*
 * src/codegen/emit.c -- plain-text (sd_emit_text) and LaTeX (sd_emit_latex)
 * listings of derived dynamics.  Both print the *_compact forms when the
 * derivation made them (they are the readable ones) and the plain forms
 * otherwise; a missing entry prints as 0.
 */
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

static sd_status put_bmatrix(sd_buf *b, sd_expr **plain, sd_expr **compact, size_t rows,
                             size_t cols)
{
    size_t i, j;
    sd_status st;
    sd_buf_puts(b, "\\begin{bmatrix}\n");
    for (i = 0; i < rows; i++) {
        for (j = 0; j < cols; j++) {
            sd_buf_puts(b, j ? " & " : "  ");
            if ((st = put_latex(b, pickv(plain, compact, i * cols + j))) != SD_OK) return st;
        }
        sd_buf_puts(b, i + 1 < rows ? " \\\\\n" : "\n");
    }
    sd_buf_puts(b, "\\end{bmatrix}");
    return SD_OK;
}

static int all_zero(sd_expr **v, size_t n)
{
    size_t i;
    if (!v) return 1;
    for (i = 0; i < n; i++)
        if (v[i] && !sd_expr_is_zero(v[i])) return 0;
    return 1;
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
    sd_buf_puts(out, "\\begin{align*}\nT &= ");
    if ((st = put_latex(out, pick1(d->T, d->T_compact))) != SD_OK) return st;
    sd_buf_puts(out, " \\\\\nU &= ");
    if ((st = put_latex(out, pick1(d->U, d->U_compact))) != SD_OK) return st;
    sd_buf_puts(out, " \\\\\nL &= T - U = ");
    if ((st = put_latex(out, pick1(d->L, d->L_compact))) != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{align*}\n");
    /* M, C, G (and D) */
    sd_buf_puts(out, "\\begin{equation*}\nM(q) = ");
    if ((st = put_bmatrix(out, d->M, d->M_compact, n, n)) != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{equation*}\n\\begin{equation*}\nC(q,\\dot{q}) = ");
    if ((st = put_bmatrix(out, d->C, d->C_compact, n, n)) != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{equation*}\n\\begin{equation*}\nG(q) = ");
    if ((st = put_bmatrix(out, d->G, d->G_compact, n, 1)) != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{equation*}\n");
    if (!all_zero(d->D, n) || !all_zero(d->D_compact, n)) {
        sd_buf_puts(out, "\\begin{equation*}\nD(q,\\dot{q}) = ");
        if ((st = put_bmatrix(out, d->D, d->D_compact, n, 1)) != SD_OK) return st;
        sd_buf_puts(out, "\n\\end{equation*}\n");
    }
    /* the equations of motion, one per coordinate */
    sd_buf_puts(out, "\\begin{align*}\n");
    for (i = 0; i < n; i++) {
        if ((st = put_latex(out, pickv(d->tau, d->tau_compact, i))) != SD_OK) return st;
        if (!d->model || sd_model_is_actuated(d->model, i)) sd_buf_printf(out, " &= \\tau_{%zu}", i + 1);
        else sd_buf_puts(out, " &= 0");
        sd_buf_puts(out, i + 1 < n ? " \\\\\n" : "\n");
    }
    sd_buf_puts(out, "\\end{align*}\n");
    if (standalone) sd_buf_puts(out, "\\end{document}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}
