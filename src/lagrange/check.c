/*
 * src/lagrange/check.c -- the self-check of derived dynamics
 * (sd_dynamics_check, symdyn/model.h; `symdyn check`).
 *
 * Three findings, each decided symbolically where that is affordable and
 * numerically where it is not:
 *
 *  1. tau_i equals the Euler-Lagrange residual d/dt dL/dqd_i - dL/dq_i + D_i.
 *     The normal form of residual - tau must be 0.  Where the model holds
 *     floating-point numbers (URDF axes such as 0 0.6 0.8, long literals)
 *     the rounding of the derivation leaves terms like -5.6e-17 sin(j1):
 *     then every numeric coefficient of that normal form must be at most
 *     CHECK_REL_TOL times the largest coefficient of the normal form of
 *     tau_i.  A model of exact numbers is compared exactly.  The normal
 *     forms share a work budget (CHECK_WORK, see sd__normal_work); once it
 *     is spent, residual and tau are compared numerically at CHECK_STATES
 *     sampled states instead, relative to the largest |tau_j| there.  So
 *     is a difference held by sines and cosines of constants (const_fns).
 *  2. M is symmetric (the same comparison).
 *  3. M is positive definite: a diagonal entry that is identically 0 (a
 *     coordinate nothing depends on) is reported as singular; then M is
 *     factored (Cholesky) at CHECK_STATES sampled configurations, and a
 *     pivot at most CHECK_PIVOT_TOL times its diagonal entry (or not
 *     positive) reports M singular or not positive definite there.  M that
 *     is singular only on a lower-dimensional set (a spherical pendulum at
 *     its pole) is not found this way, and is not a defect of the model.
 *
 * Sampled states: coordinates, velocities and accelerations uniform in
 * [-1.5, 1.5] from a fixed seed (the check is deterministic); parameters
 * take their defaults, those without a default a value in [0.5, 1.5].
 */
#include "expr/workform.h"
#include "symdyn/model.h"

#include <math.h>
#include <string.h>

#define CHECK_REL_TOL 1e-9
#define CHECK_PIVOT_TOL 1e-9
#define CHECK_STATES 8
#define CHECK_WORK 1000000

typedef struct checker {
    const sd_dynamics *d;
    sd_ctx *ctx;
    size_t n, nsyms;
    sd_expr **syms; /* q, qd, qdd, parameters */
    double *vals;
    uint64_t rng;
    size_t work; /* left of CHECK_WORK */
    int floats;  /* a comparison needed the tolerance */
    int numeric; /* a comparison was numeric */
    int consts;  /* ... because of functions of constants (const_fns) */
} checker;

static double urand(checker *c, double lo, double hi)
{
    c->rng ^= c->rng << 13;
    c->rng ^= c->rng >> 7;
    c->rng ^= c->rng << 17;
    return lo + (hi - lo) * (double)(c->rng >> 11) / 9007199254740992.0;
}

/* The next sampled state into c->vals. */
static void sample(checker *c)
{
    const sd_model *m = c->d->model;
    size_t i, k = 0;
    for (i = 0; i < 3 * c->n; i++) c->vals[k++] = urand(c, -1.5, 1.5);
    for (i = 0; i < sd_model_nparams(m); i++, k++)
        if (!sd_model_param_default(m, i, &c->vals[k])) c->vals[k] = urand(c, 0.5, 1.5);
}

/* Numeric coefficients of the normal form e (a sum of monomials): the
 * largest magnitude into *max; 1 if one of them is a floating-point
 * number. */
static int coef_of(const sd_expr *t, double *max)
{
    const sd_expr *k = t;
    double v;
    if (sd_expr_kind(t) == SD_MUL) k = sd_expr_coef(t);
    else if (!sd_expr_is_number(t)) k = NULL;
    v = k ? fabs(sd_expr_number_to_double(k)) : 1.0;
    if (v > *max) *max = v;
    return k && sd_expr_kind(k) == SD_REAL;
}

static int coefs(const sd_expr *e, double *max)
{
    int real = 0;
    size_t i;
    *max = 0;
    if (sd_expr_kind(e) != SD_ADD) return coef_of(e, max);
    real |= coef_of(sd_expr_coef(e), max);
    for (i = 0; i < sd_expr_npairs(e); i++) {
        double v = fabs(sd_expr_number_to_double(sd_expr_pair_num(e, i)));
        if (v > *max) *max = v;
        real |= sd_expr_kind(sd_expr_pair_num(e, i)) == SD_REAL;
    }
    return real;
}

/* The bounded normal form of e, or NULL when the budget is spent (the
 * context's status tells an error from that). */
static sd_expr *normal(checker *c, sd_expr *e)
{
    sd_expr *r;
    if (c->work == 0) return NULL;
    r = sd__normal_work(c->ctx, e, 0, &c->work);
    return r && c->work > 0 ? r : NULL;
}

/* a and b at CHECK_STATES states: 1 equal within CHECK_REL_TOL of scale
 * (the largest |scale_j|, at least |a| and |b|), 0 not, -1 on error. */
static int equal_numeric(checker *c, sd_expr *a, sd_expr *b, size_t nscale, sd_expr *const *scale)
{
    int s;
    double *sv = sd_ctx_alloc(c->ctx, (nscale + 2) * sizeof(double));
    sd_expr **roots = sd_ctx_alloc(c->ctx, (nscale + 2) * sizeof(sd_expr *));
    int r = 1;
    if (!sv || !roots) r = -1;
    else {
        roots[0] = a, roots[1] = b;
        memcpy(roots + 2, scale, nscale * sizeof *scale);
    }
    c->numeric = 1;
    for (s = 0; s < CHECK_STATES && r == 1; s++) {
        double big = 0;
        size_t j;
        sample(c);
        if (sd_expr_eval_n(c->ctx, nscale + 2, roots, c->nsyms, c->syms, c->vals, sv) != SD_OK) {
            r = -1;
            break;
        }
        for (j = 0; j < nscale + 2; j++)
            if (fabs(sv[j]) > big) big = fabs(sv[j]);
        if (!isfinite(sv[0]) || !isfinite(sv[1])) continue; /* outside the domain */
        if (fabs(sv[0] - sv[1]) > CHECK_REL_TOL * big) r = 0;
    }
    sd_ctx_dealloc(c->ctx, sv, (nscale + 2) * sizeof(double));
    sd_ctx_dealloc(c->ctx, roots, (nscale + 2) * sizeof(sd_expr *));
    return r;
}

/* 1 if a monomial of the normal form e has a function of a number as a
 * factor (sin(457/625), which the lowering folds): the forms on frames
 * along the joint axes (line_frames.c) and the Lagrangian of the model's
 * own frames hold different such constants, whose relations (sin^2 + cos^2
 * = 1 of a product of rotations) no normal form sees, so they are
 * compared numerically. */
static int const_fns(const sd_expr *e)
{
    size_t i, k, n = sd_expr_kind(e) == SD_ADD ? sd_expr_npairs(e) : 1;
    for (i = 0; i < n; i++) {
        const sd_expr *t = sd_expr_kind(e) == SD_ADD ? sd_expr_pair_expr(e, i) : e;
        size_t nf = sd_expr_kind(t) == SD_MUL ? sd_expr_npairs(t) : 1;
        for (k = 0; k < nf; k++) {
            const sd_expr *f = sd_expr_kind(t) == SD_MUL ? sd_expr_pair_expr(t, k) : t;
            if (sd_expr_kind(f) == SD_POW) f = sd_expr_pow_base(f);
            if (sd_expr_kind(f) == SD_FUNC && sd_expr_is_number(sd_expr_fn_arg(f))) return 1;
        }
    }
    return 0;
}

/* equal_numeric for a difference held by functions of constants. */
static int equal_consts(checker *c, sd_expr *a, sd_expr *b, size_t nscale, sd_expr *const *scale)
{
    int numeric = c->numeric, r = equal_numeric(c, a, b, nscale, scale);
    c->numeric = numeric;
    c->consts = 1;
    return r;
}

/* a == b as described at the top: 1, 0 (*diff: the difference found, or
 * NULL when numeric), -1 on error.  scale: the expressions whose size the
 * tolerance is relative to. */
static int equal(checker *c, sd_expr *a, sd_expr *b, size_t nscale, sd_expr *const *scale,
                 sd_expr **diff)
{
    sd_expr *nf;
    *diff = NULL;
    if (a == b) return 1;
    nf = normal(c, sd_expr_sub(c->ctx, a, b));
    if (sd_ctx_status(c->ctx) != SD_OK) return -1;
    if (nf) {
        double dmax, smax = 0;
        size_t j;
        if (sd_expr_is_zero(nf)) return 1;
        *diff = nf;
        if (!coefs(nf, &dmax)) /* exact numbers: exactly */
            return const_fns(nf) ? equal_consts(c, a, b, nscale, scale) : 0;
        for (j = 0; j < nscale; j++) {
            sd_expr *ns = normal(c, scale[j]);
            double m;
            if (!ns) break;
            coefs(ns, &m);
            if (m > smax) smax = m;
        }
        if (sd_ctx_status(c->ctx) != SD_OK) return -1;
        if (j == nscale) {
            c->floats = 1;
            if (dmax <= CHECK_REL_TOL * smax || !const_fns(nf)) return dmax <= CHECK_REL_TOL * smax;
            return equal_consts(c, a, b, nscale, scale);
        }
    }
    return equal_numeric(c, a, b, nscale, scale);
}

/* Finding 3: 1 positive definite at every sample, 0 not (reported), -1 on
 * error. */
static int definite(checker *c, sd_buf *report)
{
    const sd_dynamics *d = c->d;
    size_t n = c->n, nn = n * n, i, j, k;
    double *M = sd_ctx_alloc(c->ctx, nn * sizeof(double));
    int s, r = 1;
    if (!M) return -1;
    for (i = 0; i < n; i++) {
        sd_expr *nf = sd_expr_is_zero(d->M[i * n + i]) ? d->M[i * n + i] : normal(c, d->M[i * n + i]);
        if (sd_ctx_status(c->ctx) != SD_OK) r = -1;
        if (r == 1 && nf && sd_expr_is_zero(nf)) {
            sd_buf_printf(report,
                          "check failed: %s: M is singular: M[%zu,%zu] = 0 (nothing moves with "
                          "coordinate %s)\n",
                          sd_model_name(d->model), i + 1, i + 1, sd_expr_name(d->q[i]));
            r = 0;
        }
    }
    for (s = 0; s < CHECK_STATES && r == 1; s++) {
        sample(c);
        if (sd_expr_eval_n(c->ctx, nn, d->M, c->nsyms, c->syms, c->vals, M) != SD_OK) {
            r = -1;
            break;
        }
        for (i = 0; i < nn; i++)
            if (!isfinite(M[i])) break;
        if (i < nn) continue; /* outside the domain */
        /* Cholesky in place (lower triangle), pivots against the diagonal */
        for (j = 0; j < n && r == 1; j++) {
            double diag = M[j * n + j], p = diag;
            for (k = 0; k < j; k++) p -= M[j * n + k] * M[j * n + k];
            if (!(p > CHECK_PIVOT_TOL * fabs(diag))) {
                sd_buf_printf(report,
                              "check failed: %s: M is singular or not positive definite at q = (",
                              sd_model_name(d->model));
                for (k = 0; k < n; k++) {
                    if (k) sd_buf_puts(report, ", ");
                    sd_buf_put_double(report, c->vals[3 * k]);
                }
                sd_buf_printf(report, "): pivot %zu of its Cholesky factorisation is ", j + 1);
                sd_buf_put_double(report, p);
                sd_buf_puts(report, "\n");
                r = 0;
                break;
            }
            p = sqrt(p);
            M[j * n + j] = p;
            for (i = j + 1; i < n; i++) {
                double v = M[i * n + j];
                for (k = 0; k < j; k++) v -= M[i * n + k] * M[j * n + k];
                M[i * n + j] = v / p;
            }
        }
    }
    sd_ctx_dealloc(c->ctx, M, nn * sizeof(double));
    return r;
}

sd_status sd_dynamics_check(const sd_dynamics *d, int *passed, sd_buf *report)
{
    checker c;
    const sd_model *m;
    size_t i, j, k, np;
    int ok = 1, r = 1;
    if (passed) *passed = 0;
    if (!d) return SD_EINVAL;
    if (!passed || !report) return sd_ctx_error(d->ctx, SD_EINVAL, "sd_dynamics_check: NULL output");
    if (sd_ctx_status(d->ctx) != SD_OK) return sd_ctx_status(d->ctx);
    memset(&c, 0, sizeof c);
    m = d->model;
    c.d = d, c.ctx = d->ctx, c.n = d->n, c.work = CHECK_WORK;
    c.rng = 0x9E3779B97F4A7C15ull;
    np = sd_model_nparams(m);
    c.nsyms = 3 * c.n + np;
    c.syms = sd_ctx_alloc(c.ctx, (c.nsyms + 1) * sizeof(sd_expr *));
    c.vals = sd_ctx_alloc(c.ctx, (c.nsyms + 1) * sizeof(double));
    if (!c.syms || !c.vals) r = -1;
    for (i = 0, k = 0; r == 1 && i < c.n; i++) {
        c.syms[k++] = d->q[i];
        c.syms[k++] = d->qd[i];
        c.syms[k++] = d->qdd[i];
    }
    /* sample() fills the values in the same order: q, qd, qdd interleaved */
    for (i = 0; r == 1 && i < np; i++) c.syms[k++] = sd_model_param(m, i);

    for (i = 0; r == 1 && i < c.n; i++) {
        sd_expr *diff, *res = sd_dynamics_el_residual(d, i);
        r = res ? equal(&c, res, d->tau[i], 1, d->tau + i, &diff) : -1;
        if (r == 0) {
            sd_buf txt;
            sd_buf_init(&txt, c.ctx);
            if (diff) sd_print_text(diff, &txt);
            sd_buf_printf(report,
                          "check failed: %s: el_residual - tau of coordinate %s is not 0 but "
                          "%.400s%s\n",
                          sd_model_name(m), sd_expr_name(d->q[i]),
                          !diff ? "nonzero at a sampled state"
                                : txt.data && !txt.failed ? txt.data : "(unprintable)",
                          txt.len > 400 ? "..." : "");
            sd_buf_free(&txt);
            ok = 0, r = 1;
            break;
        }
    }
    for (i = 0; r == 1 && ok && i < c.n; i++)
        for (j = i + 1; r == 1 && j < c.n; j++) {
            sd_expr *diff;
            r = equal(&c, d->M[i * c.n + j], d->M[j * c.n + i], 1, d->M + i * c.n + j, &diff);
            if (r == 0) {
                sd_buf_printf(report, "check failed: %s: M is not symmetric: M[%zu,%zu] != M[%zu,%zu]\n",
                              sd_model_name(m), i + 1, j + 1, j + 1, i + 1);
                ok = 0, r = 1;
                break;
            }
        }
    if (r == 1 && ok) {
        r = definite(&c, report);
        if (r == 0) ok = 0, r = 1;
    }
    if (r == 1 && ok) {
        sd_buf_printf(report, "OK: %s: %zu coordinate%s, Euler-Lagrange residual - tau = 0 for each",
                      sd_model_name(m), c.n, c.n == 1 ? "" : "s");
        if (c.numeric)
            sd_buf_printf(report, " (numerically at %d states: the symbolic comparison exceeded "
                                  "its work budget)", CHECK_STATES);
        else if (c.floats)
            sd_buf_printf(report, " (within relative %g: floating-point model)", CHECK_REL_TOL);
        else if (c.consts)
            sd_buf_printf(report, " (numerically at %d states: sines and cosines of constant "
                                  "angles do not cancel symbolically)", CHECK_STATES);
        sd_buf_printf(report, ", M symmetric, M positive definite at %d sampled states\n",
                      CHECK_STATES);
        *passed = 1;
    }
    sd_ctx_dealloc(c.ctx, c.syms, (c.nsyms + 1) * sizeof(sd_expr *));
    sd_ctx_dealloc(c.ctx, c.vals, (c.nsyms + 1) * sizeof(double));
    /* with the status still OK, only an evaluation can have failed */
    if (r < 0 && sd_ctx_status(c.ctx) == SD_OK)
        return sd_ctx_error(c.ctx, SD_EINVAL,
                            "sd_dynamics_check: the equations hold a symbol that is neither a "
                            "coordinate nor a parameter of the model");
    if (report->failed) return sd_ctx_status(c.ctx) != SD_OK ? sd_ctx_status(c.ctx) : SD_ENOMEM;
    return sd_ctx_status(c.ctx);
}
