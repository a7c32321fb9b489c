/*
 * src/ident/identify.c -- weighted least squares of the base parameters
 * from measured motion (sd_identify).
 *
 * Each sample gives n equations w_i (Y_b beta)_i = w_i (tau_i - tau0_i);
 * stacked, the columns are scaled to unit norm and the system is solved by
 * Householder QR (never the normal equations, which square the condition
 * number).  The rank is that of a pivoted QR at rank_tol; a rank-deficient
 * system is not solved at all: the result marks which beta the data do not
 * excite (the columns the pivoting leaves last) and gives no estimate, since
 * any value printed for a combination the data cannot see would be a
 * silent wrong answer.  Standard deviations from the covariance sigma^2
 * (A^T A)^-1 = sigma^2 R^-1 R^-T, sigma^2 = |r|^2 / (rows - nbase).
 */
#include "ident/ident_internal.h"
#include "sim/values.h" /* sd__zalloc */

#include <math.h>
#include <stdio.h>
#include <string.h>

#define DEFAULT_RANK_TOL 1e-8

void sd_identify_result_free(sd_identify_result *r)
{
    sd_ctx *ctx;
    size_t nb;
    if (!r) return;
    ctx = r->ctx;
    nb = r->nbase ? r->nbase : 1;
    if (r->beta) sd_ctx_dealloc(ctx, r->beta, nb * sizeof *r->beta);
    if (r->sigma) sd_ctx_dealloc(ctx, r->sigma, nb * sizeof *r->sigma);
    if (r->identifiable) sd_ctx_dealloc(ctx, r->identifiable, nb * sizeof *r->identifiable);
    sd_ctx_dealloc(ctx, r, sizeof *r);
}

/* Zero-phase smoothing of x[0..N) (stride) into y: a causal moving average
 * of h+1 samples forward, then the same backward (together a symmetric
 * triangular kernel of 2h+1 taps: no phase lag). */
static void smooth(const double *x, size_t stride, size_t N, size_t h, double *f, double *y)
{
    size_t i, j;
    for (i = 0; i < N; i++) {
        double s = 0;
        size_t a = i >= h ? i - h : 0;
        for (j = a; j <= i; j++) s += x[j * stride];
        f[i] = s / (double)(i - a + 1);
    }
    for (i = 0; i < N; i++) {
        double s = 0;
        size_t b = i + h < N ? i + h : N - 1;
        for (j = i; j <= b; j++) s += f[j];
        y[i] = s / (double)(b - i + 1);
    }
}

/* The table's columns for coordinate i: q, q_dot, q_ddot, tau_q in cq[i],
 * cq[n + i], cq[2n + i], cq[3n + i] (velocities and accelerations only
 * without the filter), the time column in *ct with the filter, and the
 * samples that give equations: *ns from row *first.  0, or -1 with the
 * error in the context. */
static int data_columns(sd_ctx *ctx, const sd_model *m, size_t n, const sd_table *t, const char *p,
                        size_t h, size_t nb, int *cq, int *ct, size_t *first, size_t *ns)
{
    size_t N = t->nrows, i, s;
    int *cqd = cq + n, *cqdd = cq + 2 * n, *ctau = cq + 3 * n;
    /* columns: q, q_dot, q_ddot, tau_q (velocities and accelerations only
     * without the filter) */
    for (i = 0; i < n; i++) {
        const char *qn = sd_expr_name(sd_model_q(m, i));
        char name[300];
        int need_d = h == 0;
        cq[i] = sd_table_find(t, qn);
        snprintf(name, sizeof name, "%s", sd_expr_name(sd_model_qd(m, i)));
        cqd[i] = sd_table_find(t, name);
        snprintf(name, sizeof name, "%s", sd_expr_name(sd_model_qdd(m, i)));
        cqdd[i] = sd_table_find(t, name);
        snprintf(name, sizeof name, "tau_%s", qn);
        ctau[i] = sd_table_find(t, name);
        {
            const char *miss = cq[i] < 0                 ? qn
                               : need_d && cqd[i] < 0    ? sd_expr_name(sd_model_qd(m, i))
                               : need_d && cqdd[i] < 0   ? sd_expr_name(sd_model_qdd(m, i))
                               : ctau[i] < 0             ? name
                                                         : NULL;
            if (miss) {
                sd_ctx_error(ctx, SD_EINVAL, "%s:%d: error: missing column '%s'", p,
                             t->header_line, miss);
                return -1;
            }
        }
    }
    if (h) {
        *ct = sd_table_find(t, "t");
        if (*ct < 0) {
            sd_ctx_error(ctx, SD_EINVAL, "%s:%d: error: missing column 't' (needed by the filter)", p,
                         t->header_line);
            return -1;
        }
        if (N < 2 * h + 3 + nb / n + 1) {
            sd_ctx_error(ctx, SD_EINVAL, "%s: error: %zu rows are too few for the filter", p, N);
            return -1;
        }
        for (s = 1; s < N; s++) {
            double dt0 = t->v[1 * t->ncols + *ct] - t->v[*ct];
            double dt = t->v[s * t->ncols + *ct] - t->v[(s - 1) * t->ncols + *ct];
            if (!(dt0 > 0) || fabs(dt - dt0) > 1e-6 * dt0) {
                sd_ctx_error(ctx, SD_EINVAL, "%s:%d: error: t must increase in equal steps for the filter",
                             p, t->line[s]);
                return -1;
            }
        }
        *first = h + 1, *ns = N - 2 * (h + 1);
    } else {
        *first = 0, *ns = N;
    }
    return 0;
}

/* Full rank: the least-squares solution of the column-scaled A x = B (A
 * and B of rows equations; Q, X, Rinv, sv scratch), the parameters with
 * their standard deviations, the relative residual and the condition
 * number into res.  0, or -1 with the error in the context (or none: out
 * of memory). */
static int solve_full_rank(sd_ctx *ctx, const char *p, const double *A, const double *B,
                           double *Q, double *X, double *Rinv, const double *nrm, double *sv,
                           size_t rows, size_t nb, sd_identify_result *res)
{
    size_t i, k;
    double rr = 0, bb = 0, s2;
    memcpy(Q, A, rows * nb * sizeof *Q);
    {
        double *Bc = sd__zalloc(ctx, rows, sizeof *Bc);
        if (!Bc) return -1;
        memcpy(Bc, B, rows * sizeof *Bc);
        if (sd__lsq(Q, rows, nb, Bc, 1, X, Rinv) != 0) {
            sd_ctx_dealloc(ctx, Bc, rows * sizeof *Bc);
            sd_ctx_error(ctx, SD_EINVAL, "%s: error: singular regressor", p);
            return -1;
        }
        sd_ctx_dealloc(ctx, Bc, rows * sizeof *Bc);
    }
    for (i = 0; i < rows; i++) {
        double r = -B[i];
        for (k = 0; k < nb; k++) r += A[i * nb + k] * X[k];
        rr += r * r, bb += B[i] * B[i];
    }
    s2 = rows > nb ? rr / (double)(rows - nb) : 0;
    res->rel_residual = bb > 0 ? sqrt(rr / bb) : sqrt(rr);
    for (k = 0; k < nb; k++) {
        double c = 0;
        size_t j;
        for (j = 0; j < nb; j++) c += Rinv[k * nb + j] * Rinv[k * nb + j];
        res->beta[k] = X[k] / nrm[k];
        res->sigma[k] = sqrt(s2 * c) / nrm[k];
    }
    /* condition number: singular values of R (upper triangle of Q) */
    for (i = 0; i < nb; i++)
        for (k = 0; k < nb; k++) Rinv[i * nb + k] = k >= i ? Q[i * nb + k] : 0;
    sd__singular_values(Rinv, nb, sv);
    res->cond = nb ? (sv[nb - 1] > 0 ? sv[0] / sv[nb - 1] : INFINITY) : 1;
    return 0;
}

sd_identify_result *sd_identify(const sd_base *b, const double *params, const sd_table *t,
                                const char *path, const sd_identify_opts *opts)
{
    sd_ctx *ctx;
    const sd_model *m;
    sd_identify_result *res = NULL;
    size_t n, nb, N, i, k, s, rows = 0, ns = 0, first = 0, h = opts ? opts->filter : 0;
    int *cq = NULL, *cqd = NULL, *cqdd = NULL, *ctau = NULL, ct = -1;
    double tol = opts && opts->rank_tol > 0 ? opts->rank_tol : DEFAULT_RANK_TOL;
    double *A = NULL, *B = NULL, *Q = NULL, *X = NULL, *Rinv = NULL, *nrm = NULL, *sv = NULL;
    double *Yb = NULL, *t0 = NULL, *q = NULL, *sm = NULL, *tmp = NULL;
    size_t *perm = NULL;
    const char *p = path ? path : "<data>";
    if (!b || !t) return NULL;
    ctx = b->reg->ctx;
    m = b->reg->model;
    if (sd_ctx_status(ctx) != SD_OK) return NULL;
    n = b->reg->n, nb = b->nbase, N = t->nrows;
    cq = sd__zalloc(ctx, 4 * n, sizeof *cq);
    if (!cq) return NULL;
    cqd = cq + n, cqdd = cq + 2 * n, ctau = cq + 3 * n;
    if (data_columns(ctx, m, n, t, p, h, nb, cq, &ct, &first, &ns) != 0) goto fail;
    rows = ns * n;
    if (rows < nb || ns == 0) {
        sd_ctx_error(ctx, SD_EINVAL, "%s: error: %zu samples give %zu equations for %zu base parameters",
                     p, ns, rows, nb);
        goto fail;
    }
    res = sd__zalloc(ctx, 1, sizeof *res);
    if (res) res->ctx = ctx;
    A = sd__zalloc(ctx, rows * nb, sizeof *A), B = sd__zalloc(ctx, rows, sizeof *B);
    Q = sd__zalloc(ctx, rows * nb, sizeof *Q), X = sd__zalloc(ctx, nb, sizeof *X);
    Rinv = sd__zalloc(ctx, nb * nb, sizeof *Rinv), nrm = sd__zalloc(ctx, nb, sizeof *nrm);
    sv = sd__zalloc(ctx, nb, sizeof *sv), perm = sd__zalloc(ctx, nb, sizeof *perm);
    Yb = sd__zalloc(ctx, n * nb, sizeof *Yb), t0 = sd__zalloc(ctx, n, sizeof *t0);
    q = sd__zalloc(ctx, 3 * n, sizeof *q);
    if (h) sm = sd__zalloc(ctx, 2 * n * N, sizeof *sm), tmp = sd__zalloc(ctx, N, sizeof *tmp);
    if (!res || !A || !B || !Q || !X || !Rinv || !nrm || !sv || !perm || !Yb || !t0 || !q ||
        (h && (!sm || !tmp)))
        goto fail;
    res->nbase = nb, res->nsamples = ns;
    res->beta = sd__zalloc(ctx, nb, sizeof *res->beta);
    res->sigma = sd__zalloc(ctx, nb, sizeof *res->sigma);
    res->identifiable = sd__zalloc(ctx, nb, sizeof *res->identifiable);
    if (!res->beta || !res->sigma || !res->identifiable) goto fail;
    if (h)
        for (i = 0; i < n; i++) {
            smooth(t->v + cq[i], t->ncols, N, h, tmp, sm + (2 * i) * N);
            smooth(t->v + ctau[i], t->ncols, N, h, tmp, sm + (2 * i + 1) * N);
        }
    for (s = 0; s < ns; s++) {
        size_t r = first + s;
        const double *row = t->v + r * t->ncols;
        for (i = 0; i < n; i++) {
            double w = opts && opts->weights ? opts->weights[i] : 1, tau;
            if (h) {
                const double *y = sm + 2 * i * N;
                double dt = t->v[(r + 1) * t->ncols + ct] - t->v[r * t->ncols + ct];
                q[i] = y[r];
                q[n + i] = (y[r + 1] - y[r - 1]) / (2 * dt);
                q[2 * n + i] = (y[r + 1] - 2 * y[r] + y[r - 1]) / (dt * dt);
                tau = sm[(2 * i + 1) * N + r];
            } else {
                q[i] = row[cq[i]], q[n + i] = row[cqd[i]], q[2 * n + i] = row[cqdd[i]];
                tau = row[ctau[i]];
            }
            B[s * n + i] = w * tau;
        }
        if (sd_base_eval(b, params, q, q + n, q + 2 * n, Yb, t0) != SD_OK) goto fail;
        for (i = 0; i < n; i++) {
            double w = opts && opts->weights ? opts->weights[i] : 1;
            B[s * n + i] -= w * t0[i];
            for (k = 0; k < nb; k++) A[(s * n + i) * nb + k] = w * Yb[i * nb + k];
        }
    }
    for (k = 0; k < nb; k++) {
        double v = 0;
        for (i = 0; i < rows; i++) v += A[i * nb + k] * A[i * nb + k];
        nrm[k] = sqrt(v);
    }
    for (i = 0; i < rows; i++)
        for (k = 0; k < nb; k++) A[i * nb + k] = nrm[k] > 0 ? A[i * nb + k] / nrm[k] : 0;
    memcpy(Q, A, rows * nb * sizeof *Q);
    res->rank = nb ? sd__qr_pivot_rank(Q, rows, nb, tol, perm) : 0;
    for (k = 0; k < nb; k++) res->identifiable[k] = 1;
    for (k = res->rank; k < nb; k++) res->identifiable[perm[k]] = 0;
    for (k = 0; k < nb; k++) if (nrm[k] == 0) res->identifiable[k] = 0;
    if (res->rank < nb) {
        for (k = 0; k < nb; k++) res->beta[k] = res->sigma[k] = NAN;
        res->cond = INFINITY;
        res->rel_residual = NAN;
    } else if (solve_full_rank(ctx, p, A, B, Q, X, Rinv, nrm, sv, rows, nb, res) != 0) {
        goto fail;
    }
    goto done;
fail:
    if (sd_ctx_status(ctx) == SD_OK) sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    sd_identify_result_free(res);
    res = NULL;
done:
    sd_ctx_dealloc(ctx, cq, 4 * n * sizeof *cq);
#define FREE(ptr, cnt) sd__zfree(ctx, ptr, (size_t)(cnt), sizeof *(ptr))
    FREE(A, rows * nb);
    FREE(B, rows);
    FREE(Q, rows * nb);
    FREE(X, nb);
    FREE(Rinv, nb * nb);
    FREE(nrm, nb);
    FREE(sv, nb);
    FREE(perm, nb);
    FREE(Yb, n * nb);
    FREE(t0, n);
    FREE(q, 3 * n);
    FREE(sm, 2 * n * N);
    FREE(tmp, N);
#undef FREE
    return res;
}
