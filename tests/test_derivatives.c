/*
 * test_derivatives.c -- d tau/dq, d tau/dqd and the forward-dynamics
 * derivatives of symdyn/sim.h against Richardson-extrapolated central
 * differences for every example and robot at random states, and the
 * structural identity d tau/d qd = 0 at qd = 0 without friction.
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim/tape.h"
#include "symdyn/symdyn.h"
#include "model_list.h"
#include "test.h"

#define MAXN 16

/* d f_i / d x_c by central differences extrapolated from h and h/2
 * (error O(h^4)); f evaluated by fn at x with x[c] moved. */
typedef void (*vec_fn)(void *ud, const double *x, double *out);

static void richardson(vec_fn fn, void *ud, double *x, size_t c, size_t n, double *d)
{
    double fp[MAXN], fm[MAXN], d1[MAXN], x0 = x[c], h = 1e-3 * fmax(1, fabs(x0));
    size_t i;
    int r;
    for (r = 0; r < 2; r++, h /= 2) {
        x[c] = x0 + h;
        fn(ud, x, fp);
        x[c] = x0 - h;
        fn(ud, x, fm);
        x[c] = x0;
        for (i = 0; i < n; i++) {
            double v = (fp[i] - fm[i]) / (2 * h);
            if (r == 0)
                d1[i] = v;
            else
                d[i] = (4 * v - d1[i]) / 3;
        }
    }
}

typedef struct model_ctx {
    size_t n, np;
    sd__tape *tau;                 /* inputs q, qd, qdd, params */
    sd_dynamics_derivatives *dd;
    double *params;
    double q[MAXN], qd[MAXN], qdd[MAXN], tau_in[MAXN];
    int which; /* 0: x = q, 1: x = qd (for the vec_fn adaptors) */
} model_ctx;

static void tau_of(void *ud, const double *x, double *out)
{
    model_ctx *m = ud;
    double in[3 * MAXN + 256];
    size_t n = m->n;
    memcpy(in, m->which ? m->q : x, n * sizeof *in);
    memcpy(in + n, m->which ? x : m->qd, n * sizeof *in);
    memcpy(in + 2 * n, m->qdd, n * sizeof *in);
    memcpy(in + 3 * n, m->params, m->np * sizeof *in);
    sd__tape_eval(m->tau, in, out);
}

static void qdd_of(void *ud, const double *x, double *out)
{
    model_ctx *m = ud;
    double a[MAXN * MAXN], b[MAXN * MAXN];
    sd_dynamics_forward_derivatives_eval(m->dd, m->params, m->which ? m->q : x,
                                         m->which ? x : m->qd, m->tau_in, out, a, b, NULL);
}

static double worst_inv, worst_fwd;

static void check_model(const char *path, uint64_t *seed)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *mod = sd_model_load(ctx, path);
    sd_dynamics *d = mod ? sd_model_derive(mod, NULL) : NULL;
    model_ctx m;
    sd_expr *inputs[3 * MAXN + 256];
    double params[256];
    size_t i, j, trial;
    int frictionless = 1;
    memset(&m, 0, sizeof m);
    CHECK_MSG(d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (!d || d->n > MAXN || sd_model_nparams(mod) > 256)
        goto done;
    m.n = d->n;
    m.np = sd_model_nparams(mod);
    m.params = params;
    for (i = 0; i < m.np; i++)
        if (!sd_model_param_default(mod, i, &params[i]))
            params[i] = 0.5 + test_rng_uniform(seed, 0, 1);
    for (i = 0; i < m.n; i++) {
        inputs[i] = d->q[i];
        inputs[m.n + i] = d->qd[i];
        inputs[2 * m.n + i] = d->qdd[i];
        frictionless &= !d->D || sd_expr_is_zero(d->D[i]);
    }
    for (i = 0; i < m.np; i++)
        inputs[3 * m.n + i] = sd_model_param(mod, i);
    m.tau = sd__tape_new(ctx, 3 * m.n + m.np, inputs, m.n, d->tau);
    m.dd = sd_dynamics_derivatives_new(d);
    CHECK_MSG(m.tau && m.dd, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (!m.tau || !m.dd)
        goto done;
    for (trial = 0; trial < 10; trial++) {
        double dq[MAXN * MAXN], dqd[MAXN * MAXN], col[MAXN], scale = 1;
        double fq[MAXN * MAXN], fqd[MAXN * MAXN], Minv[MAXN * MAXN], qdd_out[MAXN];
        size_t n = m.n;
        for (i = 0; i < n; i++) {
            m.q[i] = test_rng_symmetric(seed, 1);
            m.qd[i] = test_rng_symmetric(seed, 1);
            m.qdd[i] = test_rng_symmetric(seed, 1);
        }
        CHECK(sd_dynamics_inverse_derivatives_eval(m.dd, params, m.q, m.qd, m.qdd, dq, dqd) ==
              SD_OK);
        for (i = 0; i < n * n; i++)
            scale = fmax(scale, fmax(fabs(dq[i]), fabs(dqd[i])));
        for (j = 0; j < 2 * n; j++) {
            m.which = j >= n;
            richardson(tau_of, &m, m.which ? m.qd : m.q, j % n, n, col);
            for (i = 0; i < n; i++) {
                double an = (j < n ? dq : dqd)[i * n + j % n];
                double err = fabs(an - col[i]) / scale;
                worst_inv = fmax(worst_inv, err);
                CHECK_MSG(err < 1e-7, "%s: dtau_%zu/d%s_%zu = %.12g, differences %.12g", path,
                          i + 1, j < n ? "q" : "qd", j % n + 1, an, col[i]);
            }
        }
        /* Forward: tau = tau(q, qd, qdd), so the forward dynamics must give
         * qdd back; then its derivatives against differences of qdd. */
        m.which = 0;
        tau_of(&m, m.q, m.tau_in);
        CHECK(sd_dynamics_forward_derivatives_eval(m.dd, params, m.q, m.qd, m.tau_in, qdd_out, fq,
                                                   fqd, Minv) == SD_OK);
        for (i = 0; i < n; i++)
            CHECK_MSG(fabs(qdd_out[i] - m.qdd[i]) < 1e-9, "%s: qdd %.12g vs %.12g", path,
                      qdd_out[i], m.qdd[i]);
        scale = 1;
        for (i = 0; i < n * n; i++)
            scale = fmax(scale, fmax(fabs(fq[i]), fabs(fqd[i])));
        for (j = 0; j < 2 * n; j++) {
            m.which = j >= n;
            richardson(qdd_of, &m, m.which ? m.qd : m.q, j % n, n, col);
            for (i = 0; i < n; i++) {
                double an = (j < n ? fq : fqd)[i * n + j % n];
                double err = fabs(an - col[i]) / scale;
                worst_fwd = fmax(worst_fwd, err);
                CHECK_MSG(err < 1e-6, "%s: dqdd_%zu/d%s_%zu = %.12g, differences %.12g", path,
                          i + 1, j < n ? "q" : "qd", j % n + 1, an, col[i]);
            }
        }
        /* M^-1 M = I, with column j of M = d tau / d qdd_j by differences
         * (tau is linear in qdd, so they are exact up to rounding). */
        if (trial == 0) {
            for (j = 0; j < n; j++) {
                double fp[MAXN], fm[MAXN], x0 = m.qdd[j];
                m.which = 0;
                m.qdd[j] = x0 + 0.5;
                tau_of(&m, m.q, fp);
                m.qdd[j] = x0 - 0.5;
                tau_of(&m, m.q, fm);
                m.qdd[j] = x0;
                for (i = 0; i < n; i++) {
                    double s = 0;
                    size_t k;
                    for (k = 0; k < n; k++)
                        s += Minv[i * n + k] * (fp[k] - fm[k]);
                    CHECK_MSG(fabs(s - (i == j)) < 1e-8, "%s: (M^-1 M)[%zu,%zu] = %.12g", path,
                              i + 1, j + 1, s);
                }
            }
        }
        /* Without friction, d tau / d qd vanishes at qd = 0. */
        if (frictionless) {
            double zero[MAXN] = {0};
            CHECK(sd_dynamics_inverse_derivatives_eval(m.dd, params, m.q, zero, m.qdd, dq, dqd) ==
                  SD_OK);
            for (i = 0; i < n * n; i++)
                CHECK_MSG(dqd[i] == 0, "%s: dtau/dqd at qd = 0 is %.3g", path, dqd[i]);
        }
    }
done:
    sd__tape_free(m.tau);
    sd_dynamics_derivatives_free(m.dd);
    sd_dynamics_free(d);
    sd_model_free(mod);
    sd_ctx_free(ctx);
}

TEST(derivatives_every_model)
{
    uint64_t seed = 777;
    char *names[MODEL_LIST_MAX];
    size_t nn = model_list(names), i;
    int nmodels = 0;
    for (i = 0; i < nn; i++) {
        check_model(names[i], &seed);
        free(names[i]);
        nmodels++;
    }
    CHECK(nmodels >= 18);
    printf("derivatives: %d models, worst relative deviation: inverse %.3g, forward %.3g\n",
           nmodels, worst_inv, worst_fwd);
}

int main(void)
{
    RUN(derivatives_every_model);
    return TEST_REPORT();
}
