/*
 * src/codegen/codegen_deriv.c -- the derivatives of the dynamics in the
 * header (sd_codegen_opts.derivatives): NAME_inverse_dynamics_derivatives
 * and NAME_forward_dynamics_derivatives.
 *
 * d tau / dq and d tau / dqd are those of the library (sd_dynamics_
 * derivatives_new, src/control): the memoised symbolic derivatives of the
 * tau the derivation chose, which for arms is the Newton-Euler form, so
 * they are the forward-mode derivatives of the recursion and the lowering's
 * CSE shares its intermediate sums.  The forward derivatives factor M as
 * forward_dynamics does, solve for qdd, evaluate d tau / dx at that qdd
 * (the qdd symbols bound to the solved values) and solve again:
 * d qdd / dx = -M^-1 d tau / dx.
 *
 * Where the recursion of lagrange/rnea_deriv.h applies (arms), its
 * d tau / dq and d tau / dqd are forms too, alone and mixed with the
 * others: whichever pairing the lowering counts cheapest is emitted.
 */
#include <string.h>

#include "codegen_internal.h"
#include "lagrange/rnea_deriv.h"
#include "symdyn/sim.h"

static void free_derivatives(void *p) { sd_dynamics_derivatives_free(p); }

static int build_forward_derivatives(const gen *g, const cg_func *f, size_t form, ir *r, outs *os)
{
    const cg_array *taud = f->ud; /* the forms of inverse_dynamics_derivatives */
    const sd_dynamics *d = g->d;
    size_t n = g->n, nn = n * n, i, j, k;
    size_t sz = (6 * nn + 3 * n) * sizeof(int);
    int *A, *X, *L, *inv, *qdd, *out, *col;
    int *mem;
    if (form >= f->nforms) return 1;
    taud += 2 * form;
    /* the sums of d tau / dx contain qdd, which is computed here, not an
     * input: no lowering of them before it is bound */
    if (r->collect) return 1;
    mem = sd_ctx_alloc(g->ctx, sz);
    if (!mem) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    memset(mem, 0xff, sz);
    A = mem;
    X = A + nn;
    L = X + nn;
    inv = L + nn;
    qdd = inv + n;
    col = qdd + n;
    out = col + n; /* 3 n x n: dqdd_dq, dqdd_dqd, Minv */
    sd__cg_forward_qdd(g, 0, 0, r, A, X, L, inv, qdd);
    for (i = 0; i < n && !r->failed; i++)
        if (sd__memo_put_int(g->ctx, &r->memo, d->qdd[i], qdd[i] * 2))
            sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    /* column j of -M^-1 d tau / dx_j, and of M^-1 (Minv's lower half only:
     * the upper copies it, and the solve of column j has no use above j) */
    for (k = 0; k < 3 && !r->failed; k++) {
        for (j = 0; j < n && !r->failed; j++) {
            for (i = 0; i < n; i++) {
                sv t;
                if (k == 2) {
                    col[i] = sd__ir_int(r, i == j);
                    continue;
                }
                t = sd__lower_or_zero(r, taud[k].e[i * n + j]);
                t.neg ^= 1;
                col[i] = sd__ir_mat(r, t);
            }
            sd__cg_ldl_solve(r, n, X, L, inv, col);
            for (i = 0; i < n; i++) out[k * nn + i * n + j] = col[i];
        }
    }
    for (k = 0; k < 3 && !r->failed; k++) {
        const char *name = f->out[k].name;
        for (i = 0; i < n; i++)
            for (j = 0; j < (k == 2 ? i + 1 : n); j++)
                sd__outs_add(r, os, name, i * n + j, out[k * nn + i * n + j], 0);
    }
    for (i = 0; i < n && !r->failed; i++)
        for (j = i + 1; j < n; j++)
            sd__outs_add(r, os, f->out[2].name, i * n + j, -1, 2 * nn + j * (j + 1) / 2 + i);
    sd_ctx_dealloc(g->ctx, mem, sz);
    return r->failed ? -1 : 0;
}

/* d tau / d qd as 2 C + dD/dqd: C (Christoffel symbols, or 1/2 dV/dqd) is
 * half the derivative of the quadratic V = C qd, whichever form the
 * derivation chose, and C's entries are cheaper than differentiating V
 * anew for some arms (PUMA 560). */
static sd_expr **twice_c_plus_dd(const gen *g, cg_extras *x)
{
    const sd_dynamics *d = g->d;
    size_t n = g->n, i, j;
    sd_expr **e = sd__cg_extras_keep(g, x, n * n * sizeof *e);
    if (!e || !d->C) return NULL;
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            sd_expr *c2 = sd_expr_mul(g->ctx, sd_expr_int(g->ctx, 2), d->C[i * n + j]);
            e[i * n + j] = d->D ? sd_expr_add(g->ctx, c2, sd_expr_diff(g->ctx, d->D[i], d->qd[j])) : c2;
        }
    return sd_ctx_status(g->ctx) == SD_OK ? e : NULL;
}

static size_t pair_cost(const gen *g, size_t nn, sd_expr **roots)
{
    sd_op_counts c;
    int over;
    /* the header's price of the angle offsets, as the derivation counts them */
    const sd_memo *syms = g->libm_trig ? NULL : &g->syms;
    if (sd__count_ops_below(g->ctx, 2 * nn, roots, syms, g->fl, SIZE_MAX, &c, &over) != SD_OK)
        return (size_t)-1;
    return c.add + c.mul + c.div;
}

/* d tau / dq and d tau / dqd by the recursion (dq, dqd: 2 n^2 entries), on
 * the model, its line frames or their regrouped inertias, whichever pair
 * counts fewest, with the dissipation's derivatives added; 0 where it does
 * not apply. */
static int recursive_pair(const gen *g, cg_extras *x, sd_expr ***dq, sd_expr ***dqd)
{
    const sd_dynamics *d = g->d;
    size_t n = g->n, nn = n * n, i, j, best = (size_t)-1;
    int made, k;
    sd_expr **e, **t;
    if (!sd__rnea_deriv_applies(d->model)) return 0;
    e = sd__cg_extras_keep(g, x, 2 * nn * sizeof *e);
    t = sd__cg_extras_keep(g, x, 6 * nn * sizeof *t); /* the model's pair, then the line frames' two */
    if (!e || !t || sd__rnea_derivatives(d->model, t, t + nn) != SD_OK) return -1;
    made = sd__rnea_derivatives_lines(d->model, t + 2 * nn);
    if (made < 0 || sd_ctx_status(g->ctx) != SD_OK) return -1;
    made = made << 1 | 1;
    for (k = 0; k < 3; k++) {
        sd_expr **p = t + 2 * nn * (size_t)k;
        size_t c;
        if (!(made >> k & 1)) continue;
        for (i = 0; d->D && i < n; i++)
            for (j = 0; j < n; j++) {
                p[i * n + j] = sd_expr_add(g->ctx, p[i * n + j], sd_expr_diff(g->ctx, d->D[i], d->q[j]));
                p[nn + i * n + j] = sd_expr_add(g->ctx, p[nn + i * n + j], sd_expr_diff(g->ctx, d->D[i], d->qd[j]));
            }
        if ((c = pair_cost(g, nn, p)) < best) best = c, memcpy(e, p, 2 * nn * sizeof *e);
    }
    *dq = e;
    *dqd = e + nn;
    return sd_ctx_status(g->ctx) == SD_OK ? 1 : -1;
}

/* The recursive d tau / dq with, column by column from the last joint,
 * the differentiated column where that lowers the count of the pair with
 * the recursive d tau / dqd: a joint near the leaves has a small subtree,
 * where one tangent pass is cheaper than its composite forces (PUMA 560:
 * q6).  NULL if no column changed. */
static sd_expr **mixed_columns(const gen *g, cg_extras *x, const sd_dynamics_derivatives *dd,
                               sd_expr **rq, sd_expr **rqd)
{
    size_t n = g->n, nn = n * n, i, j, best, changed = 0;
    sd_expr **r = sd__cg_extras_keep(g, x, 2 * nn * sizeof *r);
    if (!r) return NULL;
    memcpy(r, rq, nn * sizeof *r);
    memcpy(r + nn, rqd, nn * sizeof *r);
    best = pair_cost(g, nn, r);
    for (j = n; j-- > 0 && best != (size_t)-1;) {
        size_t c;
        for (i = 0; i < n; i++) r[i * n + j] = dd->dtau_dq[i * n + j];
        c = pair_cost(g, nn, r);
        if (c < best) {
            best = c;
            changed = 1;
        } else {
            for (i = 0; i < n; i++) r[i * n + j] = rq[i * n + j];
        }
    }
    return changed && sd_ctx_status(g->ctx) == SD_OK ? r : NULL;
}

sd_status sd__cg_derivatives_add(const gen *g, cg_extras *x)
{
    sd_dynamics_derivatives *dd = sd_dynamics_derivatives_new(g->d);
    size_t n = g->n, k, nforms = 2;
    cg_array *a, *fw;
    cg_func f;
    sd_expr **dqd2, **rq = NULL, **rqd = NULL, **mix = NULL;
    int rec;
    if (!dd) return sd_ctx_status(g->ctx) != SD_OK ? sd_ctx_status(g->ctx) : SD_ENOMEM;
    if (sd__cg_extras_own(g, x, dd, free_derivatives)) return SD_ENOMEM;
    dqd2 = twice_c_plus_dd(g, x);
    rec = recursive_pair(g, x, &rq, &rqd);
    if (rec > 0) mix = mixed_columns(g, x, dd, rq, rqd);
    a = sd__cg_extras_keep(g, x, 12 * sizeof *a);
    fw = sd__cg_extras_keep(g, x, 3 * sizeof *fw);
    if (!a || !fw || !dqd2 || rec < 0)
        return sd_ctx_status(g->ctx) != SD_OK ? sd_ctx_status(g->ctx) : SD_ENOMEM;
    if (sd_ctx_status(g->ctx) != SD_OK) return sd_ctx_status(g->ctx);
    if (rec) nforms = mix ? 6 : 5;
    /* forms: (diff, diff), (diff, 2C), (rec, rec), (rec, 2C), (diff, rec),
     * (mixed, rec) */
    for (k = 0; k < 2 * nforms; k++) {
        static const int by_q[6] = {0, 0, 1, 1, 0, 2}, by_qd[6] = {0, 1, 2, 1, 2, 2};
        a[k].name = k % 2 ? "dtau_dqd" : "dtau_dq";
        a[k].rows = a[k].cols = n;
        if (k % 2 == 0)
            a[k].e = by_q[k / 2] == 2 ? mix : by_q[k / 2] ? rq : dd->dtau_dq;
        else
            a[k].e = by_qd[k / 2] == 2 ? rqd : by_qd[k / 2] ? dqd2 : dd->dtau_dqd;
    }
    for (k = 0; k < 3; k++) {
        fw[k].name = k == 0 ? "dqdd_dq" : k == 1 ? "dqdd_dqd" : "Minv";
        fw[k].rows = fw[k].cols = n;
        fw[k].symmetric = k == 2;
    }
    memset(&f, 0, sizeof f);
    f.name = "inverse_dynamics_derivatives";
    f.args = 1 << V_P | 1 << V_Q | 1 << V_QD | 1 << V_QDD;
    f.nout = 2;
    f.nforms = nforms;
    f.out = a;
    f.doc = "dtau_dq = d tau / d q, dtau_dqd = d tau / d qd (d tau / d qdd is M)\n"
            "of tau = M qdd + C qd + G + D at (q, qd, qdd); n x n, row-major:\n"
            "dtau_dq[i*n + j] = d tau_i / d q_j.";
    if (sd__cg_extras_add(g, x, &f) < 0) return SD_ENOMEM;
    f.name = "forward_dynamics_derivatives";
    f.args = 1 << V_P | 1 << V_Q | 1 << V_QD | 1 << V_TAU;
    f.nout = 3;
    f.nforms = nforms;
    f.out = fw;
    f.doc = "dqdd_dq = d qdd / d q, dqdd_dqd = d qdd / d qd and Minv = M^-1\n"
            "(= d qdd / d tau) of the forward dynamics at (q, qd, tau):\n"
            "qdd by the LDL^T factorisation of forward_dynamics, then\n"
            "d qdd / dx = -M^-1 d tau / dx at that qdd.  Returns 0; 1 if M is not\n"
            "positive definite to working precision (as forward_dynamics), and\n"
            "then every output is NaN.";
    f.status = 1;
    f.build = build_forward_derivatives;
    f.ud = a;
    if (sd__cg_extras_add(g, x, &f) < 0) return SD_ENOMEM;
    return SD_OK;
}
