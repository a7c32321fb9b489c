/* tests/test_ident.c -- the regressor (tau = Y pi + tau0), base parameters
 * and identification (src/ident). */
#include <stdint.h>

#include "oracle.h"
#include "symdyn/symdyn.h"
#include "test.h"

static uint64_t rs = 88172645463325252ULL;
static double urand(void)
{
    rs ^= rs << 13, rs ^= rs >> 7, rs ^= rs << 17;
    return (double)(rs >> 11) / 9007199254740992.0;
}
static double srand1(double a) { return (2 * urand() - 1) * a; }

static const char *const lecture[] = {
    "examples/lecture/cart_spring.sdm",   "examples/lecture/elastic_joint.sdm",
    "examples/lecture/pendulum.sdm",      "examples/lecture/pendulum_motor.sdm",
    "examples/lecture/planar2.sdm",       "examples/lecture/polar.sdm",
    "examples/lecture/single_link.sdm",   "examples/lecture/slider_pendulum.sdm",
    "examples/arm3.sdm",
};

/* sum_k Y_ik pi_k + tau0_i */
static sd_expr *y_pi(sd_regressor *r, size_t i)
{
    sd_ctx *ctx = r->ctx;
    sd_expr *s = r->tau0[i];
    for (size_t k = 0; k < r->nstd; k++) s = sd_expr_add(ctx, s, sd_expr_mul(ctx, r->Y[i * r->nstd + k], r->pi[k]));
    return s;
}

/* Symbolically, on every lecture example: Y pi + tau0 - tau normalises to
 * 0, where tau is derive()'s, and Y holds no inertial parameter. */
TEST(test_regressor_lecture_symbolic)
{
    for (size_t e = 0; e < sizeof lecture / sizeof *lecture; e++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_load(ctx, lecture[e]);
        sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
        sd_regressor *r = d ? sd_model_regressor(m, NULL) : NULL;
        CHECK_MSG(r != NULL, "%s: %s", lecture[e], sd_ctx_errmsg(ctx));
        if (r) {
            for (size_t i = 0; i < r->n; i++) {
                int eq = sd_expr_equal(ctx, y_pi(r, i), d->tau[i]);
                CHECK_MSG(eq == 1, "%s: row %zu: Y pi + tau0 != tau (%d)", lecture[e], i, eq);
            }
            for (size_t k = 0; k < r->nstd; k++)
                for (size_t i = 0; i < r->n; i++)
                    for (size_t p = 0; p < sd_model_nparams(m); p++) {
                        sd_expr *ps = sd_model_param(m, p);
                        for (size_t kk = 0; kk < r->nstd; kk++)
                            if (r->pi[kk] == ps)
                                CHECK_MSG(!sd_expr_has(ctx, r->Y[i * r->nstd + k], ps),
                                          "%s: Y depends on %s", lecture[e], sd_expr_name(ps));
                    }
        }
        sd_regressor_free(r);
        sd_dynamics_free(d);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* pi evaluated at the model's defaults. */
static int pi_values(sd_regressor *r, double *pi)
{
    const sd_model *m = r->model;
    size_t np = sd_model_nparams(m), nv = 0;
    sd_expr **syms = malloc((np + 1) * sizeof *syms);
    double *vals = malloc((np + 1) * sizeof *vals);
    int ok = 1;
    for (size_t i = 0; i < np; i++)
        if (sd_model_param_default(m, i, &vals[nv])) syms[nv++] = sd_model_param(m, i);
    for (size_t k = 0; k < r->nstd && ok; k++)
        ok = sd_expr_eval(r->ctx, r->pi[k], nv, syms, vals, &pi[k]) == SD_OK;
    free(syms);
    free(vals);
    return ok;
}

/* Numerically against the independent oracle: Y pi + tau0 = RNEA + friction. */
static void regressor_vs_oracle(const char *path, const or_robot *o)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, path);
    sd_regressor *r = m ? sd_model_regressor(m, NULL) : NULL;
    CHECK_MSG(r != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (r) {
        size_t n = r->n, N = r->nstd;
        double *Y = malloc(n * N * sizeof *Y), *pi = malloc(N * sizeof *pi), t0[OR_MAX];
        double q[OR_MAX], qd[OR_MAX], qdd[OR_MAX], to[OR_MAX], D[OR_MAX], worst = 0;
        CHECK_EQ_INT(n, o->ncoords);
        CHECK(pi_values(r, pi));
        for (int s = 0; s < 5 && n == o->ncoords; s++) {
            for (size_t i = 0; i < n; i++) q[i] = srand1(3), qd[i] = srand1(2), qdd[i] = srand1(2);
            CHECK_MSG(sd_regressor_eval(r, NULL, q, qd, qdd, Y, t0) == SD_OK, "%s", sd_ctx_errmsg(ctx));
            or_rnea(o, q, qd, qdd, 1, to);
            or_friction(o, qd, D);
            double sc = 1;
            for (size_t i = 0; i < n; i++) sc = fmax(sc, fabs(to[i] + D[i]));
            for (size_t i = 0; i < n; i++) {
                double v = t0[i];
                for (size_t k = 0; k < N; k++) v += Y[i * N + k] * pi[k];
                worst = fmax(worst, fabs(v - to[i] - D[i]) / sc);
            }
        }
        CHECK_MSG(worst < 1e-10, "%s: Y pi differs from the oracle by %g", path, worst);
        printf("%-36s n=%zu nstd=%zu  |Y pi - oracle| %.1e\n", path, n, N, worst);
        free(Y);
        free(pi);
    }
    sd_regressor_free(r);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

static void urdf_vs_oracle(const char *path)
{
    or_robot *o = malloc(sizeof *o);
    size_t len;
    char *text = test_read_file(path, &len), err[256];
    CHECK_MSG(text != NULL, "cannot read %s", path);
    if (text && or_robot_from_urdf(o, text, len, err, sizeof err) == 0) regressor_vs_oracle(path, o);
    else CHECK_MSG(0, "%s: %s", path, text ? err : "missing");
    free(text);
    free(o);
}

TEST(test_regressor_robots_oracle)
{
    or_robot *o = malloc(sizeof *o);
    or_robot_puma560(o);
    regressor_vs_oracle("examples/robots/puma560.sdm", o);
    regressor_vs_oracle("examples/robots/puma560_symbolic.sdm", o);
    or_robot_panda(o);
    regressor_vs_oracle("examples/robots/panda.sdm", o);
    free(o);
    urdf_vs_oracle("examples/robots/cartpole.urdf");
    urdf_vs_oracle("examples/robots/pendulum5.urdf");
    urdf_vs_oracle("examples/robots/kuka_iiwa.urdf");
    urdf_vs_oracle("../shared/robots/ur5.urdf");
    urdf_vs_oracle("../shared/robots/unitree_z1.urdf");
}

/* The stacked numerical rank of Y at fresh states (pivoted QR through
 * the library's own sd_regressor_base would be circular: an SVD-free
 * Gram-Schmidt rank with its own states here). */
static size_t stacked_rank(sd_regressor *r, double tol)
{
    size_t n = r->n, N = r->nstd, S = (3 * N) / n + 10, rows = S * n, rank = 0;
    double *W = malloc(rows * N * sizeof *W), *nrm = calloc(N, sizeof *nrm), mx = 0;
    double *q = malloc(3 * n * sizeof *q), *qd = q + n, *qdd = q + 2 * n, *par;
    size_t np = sd_model_nparams(r->model);
    par = malloc((np + 1) * sizeof *par);
    for (size_t i = 0; i < np; i++)
        if (!sd_model_param_default(r->model, i, &par[i])) par[i] = 0.7 + 0.6 * urand();
    for (size_t s = 0; s < S; s++) {
        for (size_t i = 0; i < n; i++) q[i] = srand1(3), qd[i] = srand1(2), qdd[i] = srand1(2);
        sd_regressor_eval(r, par, q, qd, qdd, W + s * n * N, NULL);
    }
    for (size_t k = 0; k < N; k++) {
        for (size_t i = 0; i < rows; i++) nrm[k] += W[i * N + k] * W[i * N + k];
        nrm[k] = sqrt(nrm[k]);
        mx = fmax(mx, nrm[k]);
    }
    /* modified Gram-Schmidt with reorthogonalisation on unit columns */
    for (size_t k = 0; k < N; k++) {
        if (nrm[k] <= 1e-10 * mx) continue;
        for (size_t i = 0; i < rows; i++) W[i * N + k] /= nrm[k];
        for (int pass = 0; pass < 2; pass++)
            for (size_t j = 0; j < k; j++) {
                if (nrm[j] <= 1e-10 * mx) continue;
                double d = 0;
                for (size_t i = 0; i < rows; i++) d += W[i * N + j] * W[i * N + k];
                for (size_t i = 0; i < rows; i++) W[i * N + k] -= d * W[i * N + j];
            }
        double v = 0;
        for (size_t i = 0; i < rows; i++) v += W[i * N + k] * W[i * N + k];
        v = sqrt(v);
        if (v > tol) {
            rank++;
            for (size_t i = 0; i < rows; i++) W[i * N + k] /= v;
        } else {
            nrm[k] = 0; /* skipped from now on */
        }
    }
    free(W), free(nrm), free(q), free(par);
    return rank;
}

/* Base parameters of one model: count = rank of the stacked Y; Y_b beta =
 * Y pi at fresh states (beta from K pi numerically). */
static sd_base *check_base(sd_ctx *ctx, sd_model *m, const char *what, sd_regressor **rout)
{
    sd_regressor *r = m ? sd_model_regressor(m, NULL) : NULL;
    sd_base *b = r ? sd_regressor_base(r, NULL) : NULL;
    *rout = r;
    CHECK_MSG(b != NULL, "%s: %s", what, sd_ctx_errmsg(ctx));
    if (!b) return NULL;
    size_t n = r->n, N = r->nstd, nb = b->nbase, np = sd_model_nparams(m);
    size_t rk = stacked_rank(r, 1e-8);
    CHECK_MSG(nb == rk, "%s: %zu base parameters, stacked rank %zu", what, nb, rk);
    CHECK_EQ_INT(b->rank, nb);
    double *Y = malloc(n * N * sizeof *Y), *Yb = malloc(n * (nb + 1) * sizeof *Yb);
    double *pi = malloc(N * sizeof *pi), *beta = malloc((nb + 1) * sizeof *beta), *par = malloc((np + 1) * sizeof *par);
    double q[OR_MAX], qd[OR_MAX], qdd[OR_MAX], worst = 0;
    sd_expr **syms = malloc((np + N + 1) * sizeof *syms);
    double *vals = malloc((np + N + 1) * sizeof *vals);
    /* random parameters, inertial ones too: the relation holds for all */
    for (size_t i = 0; i < np; i++) par[i] = 0.5 + urand();
    for (size_t i = 0; i < np; i++) syms[i] = sd_model_param(m, i), vals[i] = par[i];
    for (size_t k = 0; k < N; k++) CHECK(sd_expr_eval(ctx, r->pi[k], np, syms, vals, &pi[k]) == SD_OK);
    for (size_t j = 0; j < nb; j++) {
        CHECK(sd_expr_eval(ctx, b->beta_model[j], np, syms, vals, &beta[j]) == SD_OK);
        /* beta over the standard-parameter symbols agrees */
        for (size_t k = 0; k < N; k++) syms[np + k] = r->sym[k], vals[np + k] = pi[k];
        double bj;
        CHECK(sd_expr_eval(ctx, b->beta[j], np + N, syms, vals, &bj) == SD_OK);
        CHECK_NEAR(bj, beta[j], 1e-9 * fmax(1, fabs(bj)));
    }
    for (int s = 0; s < 6; s++) {
        for (size_t i = 0; i < n; i++) q[i] = srand1(3), qd[i] = srand1(2), qdd[i] = srand1(2);
        CHECK(sd_regressor_eval(r, par, q, qd, qdd, Y, NULL) == SD_OK);
        CHECK(sd_base_eval(b, par, q, qd, qdd, Yb, NULL) == SD_OK);
        for (size_t i = 0; i < n; i++) {
            double a = 0, c = 0, sc = 0;
            for (size_t k = 0; k < N; k++) a += Y[i * N + k] * pi[k], sc += fabs(Y[i * N + k] * pi[k]);
            for (size_t j = 0; j < nb; j++) c += Yb[i * nb + j] * beta[j];
            worst = fmax(worst, fabs(a - c) / fmax(sc, 1e-300));
        }
    }
    CHECK_MSG(worst < 1e-8, "%s: Y_b beta differs from Y pi by %g", what, worst);
    size_t nexact = 0;
    for (size_t j = 0; j < nb; j++) nexact += b->exact[j];
    printf("%-36s nstd=%zu nbase=%zu (exact %zu)  |Y_b beta - Y pi| %.1e\n", what, N, nb, nexact, worst);
    free(Y), free(Yb), free(pi), free(beta), free(par), free(syms), free(vals);
    return b;
}

static void base_file(const char *path, size_t expect_nbase)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, path);
    sd_regressor *r = NULL;
    sd_base *b = check_base(ctx, m, path, &r);
    if (b && expect_nbase) CHECK_MSG(b->nbase == expect_nbase, "%s: nbase %zu, expected %zu", path, b->nbase, expect_nbase);
    sd_base_free(b);
    sd_regressor_free(r);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(test_base_examples)
{
    for (size_t e = 0; e < sizeof lecture / sizeof *lecture; e++) base_file(lecture[e], 0);
    /* the motor's column qdd is independent of the bob's l^2 qdd + g l sin q
     * (gravity tells them apart): m, Ia, Fv all identifiable */
    base_file("examples/lecture/pendulum_motor.sdm", 3);
}

TEST(test_base_robots)
{
    base_file("examples/robots/puma560.sdm", 36);
    base_file("examples/robots/puma560_symbolic.sdm", 0);
    base_file("examples/robots/cartpole.urdf", 0);
    base_file("examples/robots/pendulum5.urdf", 0);
    base_file("examples/robots/kuka_iiwa.urdf", 0);
    base_file("examples/robots/panda.sdm", 0);
    base_file("../shared/robots/ur5.urdf", 0);
}

int main(void)
{
    RUN(test_regressor_lecture_symbolic);
    RUN(test_regressor_robots_oracle);
    RUN(test_base_examples);
    RUN(test_base_robots);
    return TEST_REPORT();
}
