/*
 * src/control/derivatives.c -- partial derivatives of the inverse and
 * forward dynamics (symdyn/sim.h), for linearization along trajectories,
 * iLQR/DDP and MPC solvers.
 *
 * d tau / d q and d tau / d qd are sd_expr_diff of the derived tau entries;
 * the core memoises derivatives per (node, symbol), so the n^2 derivatives
 * share their work and form one DAG.  The forward derivatives follow from
 * the inverse ones as in the analytical-derivative literature: from
 * M(q) qdd + b(q, qd) = tau,  d qdd / dx = -M^-1 d tau / dx  at the qdd of
 * the forward dynamics.
 */
#include "symdyn/sim.h"

#include <math.h>
#include <string.h>

#include "sim/tape.h"
#include "sim/values.h"

/* The numeric evaluator: inputs q, qd, qdd, params; roots M, b = C qd +
 * G + D, dtau_dq, dtau_dqd. */
typedef struct deriv_eval {
    sd__tape *tape;
    size_t nin, nout;
    double *in, *out, *L, *r;
} deriv_eval;

static void eval_free(sd_ctx *ctx, deriv_eval *e, size_t n)
{
    if (!e)
        return;
    sd__tape_free(e->tape);
    sd__zfree(ctx, e->in, e->nin, sizeof(double));
    sd__zfree(ctx, e->out, e->nout, sizeof(double));
    sd__zfree(ctx, e->L, n * n, sizeof(double));
    sd__zfree(ctx, e->r, n, sizeof(double));
    sd_ctx_dealloc(ctx, e, sizeof *e);
}

void sd_dynamics_derivatives_free(sd_dynamics_derivatives *dd)
{
    sd_ctx *ctx;
    size_t nn;
    if (!dd)
        return;
    ctx = dd->ctx;
    nn = dd->n * dd->n;
    eval_free(ctx, dd->eval_, dd->n);
    sd__zfree(ctx, dd->dtau_dq, nn, sizeof *dd->dtau_dq);
    sd__zfree(ctx, dd->dtau_dqd, nn, sizeof *dd->dtau_dqd);
    sd_ctx_dealloc(ctx, dd, sizeof *dd);
}

sd_dynamics_derivatives *sd_dynamics_derivatives_new(const sd_dynamics *d)
{
    sd_dynamics_derivatives *dd;
    sd_ctx *ctx;
    size_t n, i, j;
    if (!d || !d->ctx)
        return NULL;
    ctx = d->ctx;
    n = d->n;
    dd = sd__zalloc(ctx, 1, sizeof *dd);
    if (!dd)
        return NULL;
    dd->ctx = ctx;
    dd->d = d;
    dd->n = n;
    dd->dtau_dq = sd__zalloc(ctx, n * n, sizeof *dd->dtau_dq);
    dd->dtau_dqd = sd__zalloc(ctx, n * n, sizeof *dd->dtau_dqd);
    if (!dd->dtau_dq || !dd->dtau_dqd) {
        sd_dynamics_derivatives_free(dd);
        return NULL;
    }
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            dd->dtau_dq[i * n + j] = sd_expr_diff(ctx, d->tau[i], d->q[j]);
            dd->dtau_dqd[i * n + j] = sd_expr_diff(ctx, d->tau[i], d->qd[j]);
        }
    if (sd_ctx_status(ctx) != SD_OK) {
        sd_dynamics_derivatives_free(dd);
        return NULL;
    }
    return dd;
}

static deriv_eval *get_eval(sd_dynamics_derivatives *dd)
{
    const sd_dynamics *d = dd->d;
    sd_ctx *ctx = dd->ctx;
    size_t n = dd->n, nn = n * n, np = sd_model_nparams(d->model), i, k = 0;
    deriv_eval *e;
    sd_expr **inputs, **roots;
    if (dd->eval_)
        return dd->eval_;
    e = sd__zalloc(ctx, 1, sizeof *e);
    if (!e)
        return NULL;
    e->nin = 3 * n + np;
    e->nout = 3 * nn + n;
    e->in = sd__zalloc(ctx, e->nin, sizeof(double));
    e->out = sd__zalloc(ctx, e->nout, sizeof(double));
    e->L = sd__zalloc(ctx, nn, sizeof(double));
    e->r = sd__zalloc(ctx, n, sizeof(double));
    inputs = sd__zalloc(ctx, e->nin, sizeof *inputs);
    roots = sd__zalloc(ctx, e->nout, sizeof *roots);
    if (e->in && e->out && e->L && e->r && inputs && roots) {
        for (i = 0; i < n; i++) {
            inputs[i] = d->q[i];
            inputs[n + i] = d->qd[i];
            inputs[2 * n + i] = d->qdd[i];
        }
        for (i = 0; i < np; i++)
            inputs[3 * n + i] = sd_model_param(d->model, i);
        for (i = 0; i < nn; i++)
            roots[k++] = d->M[i];
        for (i = 0; i < n; i++) {
            sd_expr *b = sd_expr_add(ctx, d->V[i], d->G[i]);
            roots[k++] = d->D ? sd_expr_add(ctx, b, d->D[i]) : b;
        }
        for (i = 0; i < nn; i++)
            roots[k++] = dd->dtau_dq[i];
        for (i = 0; i < nn; i++)
            roots[k++] = dd->dtau_dqd[i];
        if (sd_ctx_status(ctx) == SD_OK)
            e->tape = sd__tape_new(ctx, e->nin, inputs, e->nout, roots);
    }
    sd__zfree(ctx, inputs, e->nin, sizeof *inputs);
    sd__zfree(ctx, roots, e->nout, sizeof *roots);
    if (!e->tape) {
        eval_free(ctx, e, n);
        return NULL;
    }
    dd->eval_ = e;
    return e;
}

static void run(deriv_eval *e, size_t n, const double *params, size_t np, const double *q,
                const double *qd, const double *qdd)
{
    memcpy(e->in, q, n * sizeof *q);
    memcpy(e->in + n, qd, n * sizeof *qd);
    if (qdd)
        memcpy(e->in + 2 * n, qdd, n * sizeof *qdd);
    else
        memset(e->in + 2 * n, 0, n * sizeof *qdd);
    if (np)
        memcpy(e->in + 3 * n, params, np * sizeof *params);
    sd__tape_eval(e->tape, e->in, e->out);
}

/* Argument checks shared by both evaluations, and the evaluator. */
static sd_status prepare(sd_dynamics_derivatives *dd, const double *params, int args_ok,
                         deriv_eval **e)
{
    if (!dd || !args_ok)
        return dd ? sd_ctx_error(dd->ctx, SD_EINVAL, "derivatives: NULL argument") : SD_EINVAL;
    if (sd_model_nparams(dd->d->model) && !params)
        return sd_ctx_error(dd->ctx, SD_EINVAL, "derivatives: no parameter values");
    if (!(*e = get_eval(dd)))
        return sd_ctx_status(dd->ctx) != SD_OK ? sd_ctx_status(dd->ctx) : SD_ENOMEM;
    return SD_OK;
}

sd_status sd_dynamics_inverse_derivatives_eval(sd_dynamics_derivatives *dd,
                                               const double *params, const double *q,
                                               const double *qd, const double *qdd,
                                               double *dtau_dq, double *dtau_dqd)
{
    deriv_eval *e;
    size_t n, nn, np;
    sd_status st = prepare(dd, params, q && qd && qdd && dtau_dq && dtau_dqd, &e);
    if (st != SD_OK)
        return st;
    n = dd->n;
    nn = n * n;
    np = sd_model_nparams(dd->d->model);
    run(e, n, params, np, q, qd, qdd);
    memcpy(dtau_dq, e->out + nn + n, nn * sizeof *dtau_dq);
    memcpy(dtau_dqd, e->out + 2 * nn + n, nn * sizeof *dtau_dqd);
    return SD_OK;
}

sd_status sd_dynamics_forward_derivatives_eval(sd_dynamics_derivatives *dd,
                                               const double *params, const double *q,
                                               const double *qd, const double *tau,
                                               double *qdd, double *dqdd_dq,
                                               double *dqdd_dqd, double *Minv)
{
    deriv_eval *e;
    size_t n, nn, np, i, j, bad;
    double piv = 0;
    sd_status st = prepare(dd, params, q && qd && tau && dqdd_dq && dqdd_dqd, &e);
    if (st != SD_OK)
        return st;
    n = dd->n;
    nn = n * n;
    np = sd_model_nparams(dd->d->model);
    /* Pass 1 at qdd = 0: M and b; then qdd = M^-1 (tau - b). */
    run(e, n, params, np, q, qd, NULL);
    if ((bad = sd__cholesky(e->out, e->L, n, &piv)) != 0)
        return sd_ctx_error(dd->ctx, SD_EDOMAIN,
                            "M is not positive definite (pivot %zu is %.3g)", bad, piv);
    for (i = 0; i < n; i++)
        e->r[i] = tau[i] - e->out[nn + i];
    sd__cholesky_solve(e->L, e->r, n);
    if (qdd)
        memcpy(qdd, e->r, n * sizeof *qdd);
    /* Pass 2 at that qdd: d tau / dx there (M and b do not change). */
    memcpy(e->in + 2 * n, e->r, n * sizeof *e->r);
    sd__tape_eval(e->tape, e->in, e->out);
    /* Column j of -M^-1 dtau/dx_j by one solve each. */
    for (j = 0; j < 2 * n; j++) {
        const double *src = e->out + (j < n ? nn + n : 2 * nn + n);
        double *dst = j < n ? dqdd_dq : dqdd_dqd;
        size_t c = j % n;
        for (i = 0; i < n; i++)
            e->r[i] = -src[i * n + c];
        sd__cholesky_solve(e->L, e->r, n);
        for (i = 0; i < n; i++)
            dst[i * n + c] = e->r[i];
    }
    if (Minv)
        for (j = 0; j < n; j++) {
            for (i = 0; i < n; i++)
                e->r[i] = i == j;
            sd__cholesky_solve(e->L, e->r, n);
            for (i = 0; i < n; i++)
                Minv[i * n + j] = e->r[i];
        }
    for (i = 0; i < nn; i++)
        if (!isfinite(dqdd_dq[i]) || !isfinite(dqdd_dqd[i]))
            return sd_ctx_error(dd->ctx, SD_EOVERFLOW, "derivatives: non-finite value");
    return SD_OK;
}
