/*
 * src/control/linearize.c -- the linear model about an equilibrium
 * (symdyn/sim.h).
 *
 * At x* = (q*, 0) with G(q*) + D(q*, 0) = tau* the terms M qdd and C qd are
 * quadratic in deviations (qdd* = 0, qd* = 0), so
 *     A = [[0, I], [-M^-1 K, -M^-1 Kd]],  B = [[0], [M^-1 S]]
 * with M = M(q*), K = d(G + D)/dq, Kd = d(C qd + D)/dqd at the point and S
 * selecting the input columns.  Symbolically M^-1 = adj(M) / det(M) by
 * cofactors (exact, and cheap for the few coordinates where a symbolic
 * inverse is still readable); numerically by Gauss-Jordan elimination with
 * partial pivoting.
 */
#include "symdyn/sim.h"
#include "expr/print_opts.h"

#include <math.h>
#include <string.h>

#include "sim/values.h"

void sd_linearization_free(sd_linearization *lin)
{
    sd_ctx *ctx;
    size_t n;
    if (!lin)
        return;
    ctx = lin->ctx;
    n = lin->n;
    sd__zfree(ctx, lin->A, 4 * n * n, sizeof *lin->A);
    sd__zfree(ctx, lin->B, 2 * n * n, sizeof *lin->B);
    sd__zfree(ctx, lin->Anum, 4 * n * n, sizeof *lin->Anum);
    sd__zfree(ctx, lin->Bnum, 2 * n * n, sizeof *lin->Bnum);
    sd__zfree(ctx, lin->is_input, n, sizeof *lin->is_input);
    sd_ctx_dealloc(ctx, lin, sizeof *lin);
}

/* Determinant of the k x k submatrix of the n x n matrix a given by the
 * row and column lists (Laplace expansion along the first row). */
static sd_expr *det_sub(sd_ctx *ctx, sd_expr *const *a, size_t n, const size_t *rows,
                        const size_t *cols, size_t k)
{
    size_t c, j, sub[8];
    sd_expr *acc = sd_expr_int(ctx, 0);
    if (k == 1)
        return a[rows[0] * n + cols[0]];
    for (c = 0; c < k; c++) {
        size_t m = 0;
        sd_expr *minor, *term;
        if (sd_expr_is_zero(a[rows[0] * n + cols[c]]))
            continue;
        for (j = 0; j < k; j++)
            if (j != c)
                sub[m++] = cols[j];
        minor = det_sub(ctx, a, n, rows + 1, sub, k - 1);
        term = sd_expr_mul(ctx, a[rows[0] * n + cols[c]], minor);
        acc = (c & 1) ? sd_expr_sub(ctx, acc, term) : sd_expr_add(ctx, acc, term);
    }
    return acc;
}

/* 1 if e is a product of powers (no sum), so that dividing by it cancels
 * factor by factor in the normal form. */
static int is_monomial(const sd_expr *e)
{
    sd_kind k = sd_expr_kind(e);
    return k != SD_ADD;
}

static sd_expr *simplified_quotient(sd_ctx *ctx, sd_expr *num, sd_expr *den)
{
    num = sd_expr_normal(ctx, num);
    if (!num)
        return NULL;
    if (sd_expr_is_zero(num))
        return num;
    if (is_monomial(den))
        return sd_expr_compact(ctx, sd_expr_normal(ctx, sd_expr_div(ctx, num, den)), 0, NULL);
    return sd_expr_div(ctx, sd_expr_compact(ctx, num, 0, NULL),
                       sd_expr_compact(ctx, den, 0, NULL));
}

/* Numeric inverse by Gauss-Jordan with partial pivoting; -1 if singular. */
static int invert(double *a, double *inv, size_t n)
{
    size_t i, j, k;
    double scale = 0;
    for (i = 0; i < n * n; i++)
        scale = fmax(scale, fabs(a[i]));
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            inv[i * n + j] = i == j;
    for (k = 0; k < n; k++) {
        size_t p = k;
        double piv;
        for (i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > fabs(a[p * n + k]))
                p = i;
        if (!(fabs(a[p * n + k]) > 1e-14 * scale))
            return -1;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
                t = inv[k * n + j];
                inv[k * n + j] = inv[p * n + j];
                inv[p * n + j] = t;
            }
        piv = a[k * n + k];
        for (j = 0; j < n; j++) {
            a[k * n + j] /= piv;
            inv[k * n + j] /= piv;
        }
        for (i = 0; i < n; i++) {
            double f = a[i * n + k];
            if (i == k || f == 0)
                continue;
            for (j = 0; j < n; j++) {
                a[i * n + j] -= f * a[k * n + j];
                inv[i * n + j] -= f * inv[k * n + j];
            }
        }
    }
    return 0;
}

/* Values of the point or of the input, in model order (unlisted 0). */
static sd_status read_vector(const sd_dynamics *d, size_t np, const sd_named_value *pv,
                             const char *what, sd_expr **out)
{
    sd_ctx *ctx = d->ctx;
    size_t k, i;
    for (i = 0; i < d->n; i++)
        out[i] = sd_expr_int(ctx, 0);
    for (k = 0; k < np; k++) {
        int c = sd__coord_index(d->model, pv[k].name);
        sd_expr *e;
        if (c < 0)
        {
            sd_buf b;
            sd_buf_init(&b, ctx);
            sd__coord_list(&b, d->model);
            sd_ctx_error(ctx, SD_EINVAL, "%s: '%s' is not a coordinate of %s (coordinates: %s)",
                         what, pv[k].name ? pv[k].name : "", sd_model_name(d->model),
                         b.data && !b.failed ? b.data : "?");
            sd_buf_free(&b);
            return SD_EINVAL;
        }
        e = sd__parse_value(ctx, d->model, what, pv[k].name, pv[k].value, 0);
        if (!e)
            return sd_ctx_status(ctx);
        for (i = 0; i < d->n; i++)
            if (sd_expr_has(ctx, e, d->q[i]) || sd_expr_has(ctx, e, d->qd[i]))
                return sd_ctx_error(ctx, SD_EINVAL,
                                    "%s '%s': the value must not depend on the state", what,
                                    pv[k].name);
        out[c] = e;
    }
    return sd_ctx_status(ctx);
}

/* The numeric linearization: M, K, Kd and the residual evaluated at the
 * parameter values, the equilibrium checked up to rounding, A and B from the
 * inverse of M.  0, or -1 with the error in the context (or none: out of
 * memory). */
static int linearize_numeric(const sd_dynamics *d, sd_linearization *lin, sd_expr **Ms,
                             sd_expr **K, sd_expr **Kd, sd_expr **res, const double *pvals,
                             double *num)
{
    sd_ctx *ctx = d->ctx;
    const sd_model *m = d->model;
    size_t n = d->n, nn = n * n, np = sd_model_nparams(m), i, j, k;
    double *Mn = num, *Minv = num + nn, *Kn = num + 2 * nn, *Kdn = num + 3 * nn,
           *rn = num + 4 * nn, scale = 0, rmax = 0;
    sd_expr **psyms = sd__zalloc(ctx, np, sizeof *psyms);
    sd_status s;
    if (!psyms)
        return -1;
    for (i = 0; i < np; i++)
        psyms[i] = sd_model_param(m, i);
    s = sd_expr_eval_n(ctx, nn, Ms, np, psyms, pvals, Mn);
    if (s == SD_OK)
        s = sd_expr_eval_n(ctx, nn, K, np, psyms, pvals, Kn);
    if (s == SD_OK)
        s = sd_expr_eval_n(ctx, nn, Kd, np, psyms, pvals, Kdn);
    if (s == SD_OK)
        s = sd_expr_eval_n(ctx, n, res, np, psyms, pvals, rn);
    sd__zfree(ctx, psyms, np, sizeof *psyms);
    if (s != SD_OK) {
        sd_ctx_error(ctx, s, "linearize: %s", sd_expr_eval_errmsg(ctx));
        return -1;
    }
    /* Equilibrium up to rounding, relative to the size of the terms. */
    for (i = 0; i < nn; i++)
        scale = fmax(scale, fabs(Kn[i]));
    for (i = 0; i < n; i++)
        rmax = fmax(rmax, fabs(rn[i]));
    if (!(rmax <= 1e-9 * (scale + 1))) {
        sd_buf b;
        sd_buf_init(&b, ctx);
        for (i = 0; i < n; i++)
            sd_buf_printf(&b, "%s%s: %.17g", i ? ", " : "", sd_expr_name(d->q[i]), rn[i]);
        sd_ctx_error(ctx, SD_EINVAL,
                     "not an equilibrium: G(q*) + D(q*, 0) - tau* = (%s); tau* must "
                     "balance G + D there",
                     b.data && !b.failed ? b.data : "?");
        sd_buf_free(&b);
        return -1;
    }
    if (invert(Mn, Minv, n) != 0) {
        sd_ctx_error(ctx, SD_EDOMAIN, "M(q*) is singular: no linearization");
        return -1;
    }
    lin->Anum = sd__zalloc(ctx, 4 * nn, sizeof *lin->Anum);
    lin->Bnum = sd__zalloc(ctx, 2 * nn, sizeof *lin->Bnum);
    if (!lin->Anum || !lin->Bnum)
        return -1;
    for (i = 0; i < n; i++) {
        lin->Anum[i * 2 * n + n + i] = 1;
        for (j = 0; j < n; j++) {
            double a = 0, b = 0;
            for (k = 0; k < n; k++) {
                a += Minv[i * n + k] * Kn[k * n + j];
                b += Minv[i * n + k] * Kdn[k * n + j];
            }
            lin->Anum[(n + i) * 2 * n + j] = -a;
            lin->Anum[(n + i) * 2 * n + n + j] = -b;
            lin->Bnum[(n + i) * n + j] = lin->is_input[j] ? Minv[i * n + j] : 0;
        }
    }
    lin->symbolic = 0;
    return 0;
}

/* Symbolic: the exact residual of the equilibrium condition must be zero.
 * 0, or -1 with the error in the context. */
static int check_equilibrium(const sd_dynamics *d, sd_expr **res)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, i;
    sd_buf b;
    int bad = 0;
    sd_buf_init(&b, ctx);
    for (i = 0; i < n; i++) {
        sd_expr *r = sd_expr_normal(ctx, res[i]);
        if (!r)
            break;
        if (!sd_expr_is_zero(r))
            bad = 1;
        sd_buf_printf(&b, "%s%s: ", i ? ", " : "", sd_expr_name(d->q[i]));
        sd_print_text(sd_expr_compact(ctx, r, 0, NULL), &b);
    }
    if (bad && sd_ctx_status(ctx) == SD_OK)
        sd_ctx_error(ctx, SD_EINVAL,
                     "not an equilibrium: G(q*) + D(q*, 0) - tau* = (%.2000s); tau* must "
                     "balance G + D there",
                     b.data && !b.failed ? b.data : "?");
    sd_buf_free(&b);
    return bad || sd_ctx_status(ctx) != SD_OK ? -1 : 0;
}

/* Symbolic: A and B through the cofactor inverse of M(q*).  0, or -1 with
 * the error in the context (or none: out of memory). */
static int linearize_symbolic(const sd_dynamics *d, sd_linearization *lin, sd_expr **Ms,
                              sd_expr **K, sd_expr **Kd)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, nn = n * n, i, j, k;
    size_t idx[SD_LIN_SYMBOLIC_MAX], rows[SD_LIN_SYMBOLIC_MAX], cols[SD_LIN_SYMBOLIC_MAX];
    sd_expr *adj[SD_LIN_SYMBOLIC_MAX * SD_LIN_SYMBOLIC_MAX], *det, *zero, *one;
    for (i = 0; i < nn; i++)
        Ms[i] = sd_expr_normal(ctx, Ms[i]);
    for (i = 0; i < n; i++)
        idx[i] = i;
    det = sd_expr_normal(ctx, det_sub(ctx, Ms, n, idx, idx, n));
    if (!det)
        return -1;
    if (sd_expr_is_zero(det)) {
        sd_ctx_error(ctx, SD_EDOMAIN, "M(q*) is singular: no linearization");
        return -1;
    }
    /* adj[i][j] = (-1)^(i+j) * minor(j, i). */
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            size_t r = 0, c = 0;
            sd_expr *mi;
            for (k = 0; k < n; k++) {
                if (k != j)
                    rows[r++] = k;
                if (k != i)
                    cols[c++] = k;
            }
            mi = n == 1 ? sd_expr_int(ctx, 1) : det_sub(ctx, Ms, n, rows, cols, n - 1);
            adj[i * n + j] = ((i + j) & 1) ? sd_expr_neg(ctx, mi) : mi;
        }
    lin->A = sd__zalloc(ctx, 4 * nn, sizeof *lin->A);
    lin->B = sd__zalloc(ctx, 2 * nn, sizeof *lin->B);
    if (!lin->A || !lin->B)
        return -1;
    zero = sd_expr_int(ctx, 0);
    one = sd_expr_int(ctx, 1);
    for (i = 0; i < 4 * nn; i++)
        lin->A[i] = zero;
    for (i = 0; i < 2 * nn; i++)
        lin->B[i] = zero;
    for (i = 0; i < n; i++) {
        lin->A[i * 2 * n + n + i] = one;
        for (j = 0; j < n; j++) {
            sd_expr *ta[SD_LIN_SYMBOLIC_MAX], *tb[SD_LIN_SYMBOLIC_MAX];
            for (k = 0; k < n; k++) {
                ta[k] = sd_expr_mul(ctx, adj[i * n + k], K[k * n + j]);
                tb[k] = sd_expr_mul(ctx, adj[i * n + k], Kd[k * n + j]);
            }
            lin->A[(n + i) * 2 * n + j] =
                simplified_quotient(ctx, sd_expr_neg(ctx, sd_expr_add_n(ctx, n, ta)), det);
            lin->A[(n + i) * 2 * n + n + j] =
                simplified_quotient(ctx, sd_expr_neg(ctx, sd_expr_add_n(ctx, n, tb)), det);
            if (lin->is_input[j])
                lin->B[(n + i) * n + j] = simplified_quotient(ctx, adj[i * n + j], det);
        }
    }
    if (sd_ctx_status(ctx) != SD_OK)
        return -1;
    lin->symbolic = 1;
    return 0;
}

sd_linearization *sd_linearize(const sd_dynamics *d, const sd_lin_opts *opts)
{
    sd_lin_opts none;
    sd_ctx *ctx;
    const sd_model *m;
    sd_linearization *lin = NULL;
    size_t n, nn, i, j, k, np;
    sd_expr **from = NULL, **to = NULL, **qs = NULL, **taus = NULL, **Ms = NULL, **K = NULL,
            **Kd = NULL, **res = NULL;
    double *pvals = NULL, *num = NULL;
    int *has = NULL, ok = 0, numeric;

    lin = sd__dyn_object_new(d, sizeof *lin);
    if (!lin)
        return NULL;
    ctx = d->ctx;
    m = d->model;
    n = d->n;
    nn = n * n;
    np = sd_model_nparams(m);
    if (!opts)
        opts = memset(&none, 0, sizeof none);
    lin->ctx = ctx;
    lin->n = n;
    lin->is_input = sd__zalloc(ctx, n, sizeof *lin->is_input);
    from = sd__zalloc(ctx, 2 * n, sizeof *from);
    to = sd__zalloc(ctx, 2 * n, sizeof *to);
    qs = sd__zalloc(ctx, n, sizeof *qs);
    taus = sd__zalloc(ctx, n, sizeof *taus);
    Ms = sd__zalloc(ctx, nn, sizeof *Ms);
    K = sd__zalloc(ctx, nn, sizeof *K);
    Kd = sd__zalloc(ctx, nn, sizeof *Kd);
    res = sd__zalloc(ctx, n, sizeof *res);
    pvals = sd__zalloc(ctx, np, sizeof *pvals);
    has = sd__zalloc(ctx, np, sizeof *has);
    num = sd__zalloc(ctx, 4 * nn + n, sizeof *num);
    if (!lin->is_input || !from || !to || !qs || !taus || !Ms || !K || !Kd || !res ||
        !pvals || !has || !num)
        goto done;

    /* Inputs: the listed coordinates, else the model's actuated ones. */
    for (i = 0; i < n; i++)
        lin->is_input[i] = opts->ninputs ? 0 : sd_model_is_actuated(m, i);
    for (k = 0; k < opts->ninputs; k++) {
        int c = sd__coord_index(m, opts->inputs[k]);
        if (c < 0) {
            sd_ctx_error(ctx, SD_EINVAL, "input '%s' is not a coordinate of %s",
                         opts->inputs[k] ? opts->inputs[k] : "", sd_model_name(m));
            goto done;
        }
        lin->is_input[c] = 1;
    }
    if (read_vector(d, opts->nat, opts->at, "point", qs) != SD_OK ||
        read_vector(d, opts->ntau, opts->tau, "input", taus) != SD_OK)
        goto done;
    numeric = opts->numeric || n > SD_LIN_SYMBOLIC_MAX;
    if (sd__param_values(m, opts->nparams, opts->params, numeric, pvals, has) != SD_OK)
        goto done;
    if (!numeric && opts->nparams) {
        sd_ctx_error(ctx, SD_EINVAL, "parameter values are for the numeric linearization "
                                     "(set numeric)");
        goto done;
    }

    for (i = 0; i < n; i++) {
        from[i] = d->q[i];
        to[i] = qs[i];
        from[n + i] = d->qd[i];
        to[n + i] = sd_expr_int(ctx, 0);
    }
    /* The equilibrium condition, then K and Kd at the point. */
    for (i = 0; i < n; i++) {
        sd_expr *gd = d->D ? sd_expr_add(ctx, d->G[i], d->D[i]) : d->G[i];
        sd_expr *vd = d->D ? sd_expr_add(ctx, d->V[i], d->D[i]) : d->V[i];
        res[i] = sd_expr_sub(ctx, sd_expr_subs(ctx, gd, 2 * n, from, to), taus[i]);
        for (j = 0; j < n; j++) {
            Ms[i * n + j] = sd_expr_subs(ctx, d->M[i * n + j], 2 * n, from, to);
            K[i * n + j] = sd_expr_subs(ctx, sd_expr_diff(ctx, gd, d->q[j]), 2 * n, from, to);
            Kd[i * n + j] = sd_expr_subs(ctx, sd_expr_diff(ctx, vd, d->qd[j]), 2 * n, from, to);
        }
    }
    if (sd_ctx_status(ctx) != SD_OK)
        goto done;

    if (numeric) {
        if (linearize_numeric(d, lin, Ms, K, Kd, res, pvals, num) == 0)
            ok = 1;
        goto done;
    }
    if (check_equilibrium(d, res) == 0 && linearize_symbolic(d, lin, Ms, K, Kd) == 0)
        ok = 1;
done:
    sd__zfree(ctx, from, 2 * n, sizeof *from);
    sd__zfree(ctx, to, 2 * n, sizeof *to);
    sd__zfree(ctx, qs, n, sizeof *qs);
    sd__zfree(ctx, taus, n, sizeof *taus);
    sd__zfree(ctx, Ms, nn, sizeof *Ms);
    sd__zfree(ctx, K, nn, sizeof *K);
    sd__zfree(ctx, Kd, nn, sizeof *Kd);
    sd__zfree(ctx, res, n, sizeof *res);
    sd__zfree(ctx, pvals, np, sizeof *pvals);
    sd__zfree(ctx, has, np, sizeof *has);
    sd__zfree(ctx, num, 4 * nn + n, sizeof *num);
    if (!ok) {
        if (sd_ctx_status(ctx) == SD_OK)
            sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
        sd_linearization_free(lin);
        return NULL;
    }
    return lin;
}

static void put_entry(sd_buf *b, const sd_linearization *lin, int latex, int isA, size_t idx)
{
    if (lin->symbolic) {
        sd_expr *e = isA ? lin->A[idx] : lin->B[idx];
        if (latex)
            sd_print_latex(e, b);
        else
            sd_print_text(e, b);
    } else {
        double v = isA ? lin->Anum[idx] : lin->Bnum[idx];
        sd_buf_printf(b, "%.10g", v == 0 ? 0.0 : v);
    }
}

sd_status sd_linearization_print(const sd_linearization *lin, const sd_print_opts *opts,
                                 sd_buf *out)
{
    size_t n, i, j, mat;
    int latex;
    if (!lin || !out)
        return SD_EINVAL;
    if ((latex = sd__print_latex(lin->ctx, opts, "sd_linearization_print")) < 0)
        return SD_EINVAL;
    n = lin->n;
    for (mat = 0; mat < 2; mat++) {
        size_t cols = mat == 0 ? 2 * n : n;
        const char *name = mat == 0 ? "A" : "B";
        if (latex)
            sd_buf_printf(out, "%s = \\begin{bmatrix}\n", name);
        for (i = 0; i < 2 * n; i++) {
            for (j = 0; j < cols; j++) {
                if (!latex)
                    sd_buf_printf(out, "%s[%zu,%zu] = ", name, i + 1, j + 1);
                put_entry(out, lin, latex, mat == 0, i * cols + j);
                sd_buf_puts(out, latex ? (j + 1 < cols ? " & " : "") : "\n");
            }
            if (latex)
                sd_buf_puts(out, i + 1 < 2 * n ? " \\\\\n" : "\n");
        }
        if (latex)
            sd_buf_puts(out, "\\end{bmatrix}\n");
    }
    return out->failed ? SD_ENOMEM : sd_ctx_status(lin->ctx);
}
