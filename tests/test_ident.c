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

int main(void)
{
    RUN(test_regressor_lecture_symbolic);
    RUN(test_regressor_robots_oracle);
    return TEST_REPORT();
}
