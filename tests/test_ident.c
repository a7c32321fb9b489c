/* tests/test_ident.c -- the regressor (tau = Y pi + tau0), base parameters
 * and identification (src/ident). */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fixture.h"
#include "oracle.h"

static uint64_t rs = 88172645463325252ULL;

/* The lecture examples (examples.txt, through fixture.h) and arm3. */
static size_t examples(char paths[][256])
{
    size_t n = test_lecture_examples(paths, TEST_MAX_EXAMPLES - 1);
    snprintf(paths[n++], 256, "examples/arm3.sdm");
    return n;
}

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
    char lecture[TEST_MAX_EXAMPLES][256];
    size_t nl = examples(lecture);
    CHECK(nl > 1);
    for (size_t e = 0; e < nl; e++) {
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
            for (size_t i = 0; i < n; i++) q[i] = test_rng_symmetric(&rs, 3), qd[i] = test_rng_symmetric(&rs, 2), qdd[i] = test_rng_symmetric(&rs, 2);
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
        if (!sd_model_param_default(r->model, i, &par[i])) par[i] = 0.7 + 0.6 * test_rng_uniform(&rs, 0, 1);
    for (size_t s = 0; s < S; s++) {
        for (size_t i = 0; i < n; i++) q[i] = test_rng_symmetric(&rs, 3), qd[i] = test_rng_symmetric(&rs, 2), qdd[i] = test_rng_symmetric(&rs, 2);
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
    for (size_t i = 0; i < np; i++) par[i] = 0.5 + test_rng_uniform(&rs, 0, 1);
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
        for (size_t i = 0; i < n; i++) q[i] = test_rng_symmetric(&rs, 3), qd[i] = test_rng_symmetric(&rs, 2), qdd[i] = test_rng_symmetric(&rs, 2);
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
    char lecture[TEST_MAX_EXAMPLES][256];
    size_t nl = examples(lecture);
    CHECK(nl > 1);
    for (size_t e = 0; e < nl; e++) base_file(lecture[e], 0);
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

/* beta with its groupings through the API (sd_base_emit_beta), as `symdyn
 * base` prints it: the parameter beta_j is named after first, equal
 * coefficients grouped, exact decimals; a j past nbase is SD_EINVAL. */
TEST(test_base_emit_beta)
{
    static const char *const want[] = {
        "mx_mass1 + a1*(m_mass1 + m_mass2)", "my_mass1", "Izz_mass1 - a1^2*(m_mass1 + m_mass2)",
        "mx_mass2 + a2*m_mass2", "my_mass2", "Izz_mass2 - a2^2*m_mass2"};
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, "examples/lecture/planar2.sdm");
    sd_regressor *r = m ? sd_model_regressor(m, NULL) : NULL;
    sd_base *b = r ? sd_regressor_base(r, NULL) : NULL;
    sd_buf out;
    sd_buf_init(&out, ctx);
    CHECK_MSG(b != NULL, "%s", sd_ctx_errmsg(ctx));
    if (b) {
        CHECK_EQ_INT(b->nbase, 6);
        for (size_t j = 0; j < 6 && j < b->nbase; j++) {
            out.len = 0;
            CHECK_EQ_INT(sd_base_emit_beta(b, j, NULL, &out), SD_OK);
            CHECK_STR(out.data, want[j]);
        }
        out.len = 0;
        CHECK_EQ_INT(sd_base_emit_beta(b, 2, &(sd_print_opts){SD_FORMAT_LATEX}, &out), SD_OK);
        CHECK_STR(out.data, "\\mathit{Izz}_{\\mathrm{mass1}} - a_{1}^{2} "
                            "(m_{\\mathrm{mass1}} + m_{\\mathrm{mass2}})");
        out.len = 0;
        CHECK_EQ_INT(sd_base_emit_beta(b, b->nbase, NULL, &out), SD_EINVAL);
        CHECK(strstr(sd_ctx_errmsg(ctx), "no base parameter") != NULL);
        CHECK_EQ_INT(out.len, 0);
        sd_ctx_clear_error(ctx);
        CHECK_EQ_INT(sd_base_emit_beta(NULL, 0, NULL, &out), SD_EINVAL);
        CHECK_EQ_INT(sd_base_emit_beta(b, 0, NULL, NULL), SD_EINVAL);
    }
    sd_buf_free(&out);
    sd_base_free(b);
    sd_regressor_free(r);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* Seeded random DH chains through the C API: revolute and prismatic
 * joints, twists of 0, +-pi/2 or an arbitrary angle, rational lengths,
 * random inertial data and friction: count = stacked rank, Y_b beta = Y pi. */
TEST(test_base_random_chains)
{
    for (int trial = 0; trial < 4; trial++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_new(ctx, "chain");
        int nb = 3 + trial, parent = -1;
        sd_expr *g[3] = {sd_expr_int(ctx, 0), sd_expr_int(ctx, 0), sd_expr_rational(ctx, -981, 100)};
        sd_model_set_gravity(m, g);
        for (int i = 0; i < nb; i++) {
            char name[32];
            int prism = test_rng_uniform(&rs, 0, 1) < 0.25;
            snprintf(name, sizeof name, "q%d", i + 1);
            int c = sd_model_add_coord(m, name, prism ? SD_PRISMATIC : SD_REVOLUTE);
            double u = test_rng_uniform(&rs, 0, 1);
            sd_expr *alpha = u < 0.3 ? sd_expr_int(ctx, 0)
                             : u < 0.8 ? sd_expr_mul(ctx, sd_expr_rational(ctx, test_rng_uniform(&rs, 0, 1) < 0.5 ? 1 : -1, 2), sd_expr_pi(ctx))
                                       : sd_expr_rational(ctx, (int64_t)(test_rng_uniform(&rs, 0, 1) * 300) + 1, 100);
            sd_expr *a = sd_expr_rational(ctx, (int64_t)(test_rng_uniform(&rs, 0, 1) * 50), 100);
            sd_expr *d = sd_expr_rational(ctx, (int64_t)(test_rng_uniform(&rs, 0, 1) * 50), 100);
            snprintf(name, sizeof name, "L%d", i + 1);
            parent = sd_model_add_dh_frame(m, name, parent, SD_DH_STANDARD, (size_t)c, a, alpha,
                                           prism ? sd_expr_int(ctx, 0) : d,
                                           prism ? sd_expr_rational(ctx, (int64_t)(test_rng_uniform(&rs, 0, 1) * 300), 100) : sd_expr_int(ctx, 0),
                                           sd_expr_int(ctx, 0));
            sd_expr *com[3], *I[9];
            for (int k = 0; k < 3; k++) com[k] = sd_expr_rational(ctx, (int64_t)(test_rng_symmetric(&rs, 30)), 100);
            for (int k = 0; k < 9; k++) I[k] = sd_expr_int(ctx, 0);
            I[0] = sd_expr_rational(ctx, 10 + (int64_t)(test_rng_uniform(&rs, 0, 1) * 10), 100);
            I[4] = sd_expr_rational(ctx, 10 + (int64_t)(test_rng_uniform(&rs, 0, 1) * 10), 100);
            I[8] = sd_expr_rational(ctx, 10 + (int64_t)(test_rng_uniform(&rs, 0, 1) * 10), 100);
            I[1] = I[3] = sd_expr_rational(ctx, 1, 100);
            snprintf(name, sizeof name, "B%d", i + 1);
            CHECK(sd_model_add_body(m, name, parent, sd_expr_rational(ctx, 1 + (int64_t)(test_rng_uniform(&rs, 0, 1) * 5), 2), com, I) == SD_OK);
            if (test_rng_uniform(&rs, 0, 1) < 0.5) CHECK(sd_model_add_viscous(m, (size_t)c, sd_expr_rational(ctx, 1, 10)) == SD_OK);
            if (test_rng_uniform(&rs, 0, 1) < 0.3) CHECK(sd_model_add_coulomb(m, (size_t)c, sd_expr_rational(ctx, 1, 5)) == SD_OK);
            if (test_rng_uniform(&rs, 0, 1) < 0.3) CHECK(sd_model_add_motor(m, (size_t)c, sd_expr_rational(ctx, 1, 1000), sd_expr_int(ctx, 50)) == SD_OK);
        }
        char what[64];
        snprintf(what, sizeof what, "random chain %d (%d joints)", trial, nb);
        sd_regressor *r = NULL;
        sd_base *b = check_base(ctx, m, what, &r);
        sd_base_free(b);
        sd_regressor_free(r);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* ---- identification from simulated data ------------------------------- */

static double gauss(void)
{
    double u = test_rng_uniform(&rs, 0, 1) + 1e-300, v = test_rng_uniform(&rs, 0, 1);
    return sqrt(-2 * log(u)) * cos(2 * OR_PI * v);
}

/* A Swevers-style exciting trajectory: per joint a finite Fourier series
 * of base frequency wf with 5 harmonics, so q, qd and qdd are exact; joints
 * in `still` (bit mask) do not move.  CSV text with columns t, q, q_dot,
 * q_ddot, tau_q; tau from the oracle plus Gaussian noise of std noise. */
static char *simulate(const or_robot *o, size_t N, double dt, unsigned still, double noise,
                      int with_derivatives)
{
    size_t n = o->ncoords, cap = 1 << 20, len = 0;
    char *buf = malloc(cap);
    double a[OR_MAX][5], b[OR_MAX][5], q0[OR_MAX], wf = 2 * OR_PI * 0.1;
    for (size_t i = 0; i < n; i++) {
        q0[i] = test_rng_symmetric(&rs, 0.5);
        for (int l = 0; l < 5; l++) a[i][l] = test_rng_symmetric(&rs, 0.5), b[i][l] = test_rng_symmetric(&rs, 0.5);
    }
#define PUT(...) do { if (cap - len < 4096) buf = realloc(buf, cap *= 2); len += (size_t)snprintf(buf + len, cap - len, __VA_ARGS__); } while (0)
    PUT("t");
    for (size_t i = 0; i < n; i++) {
        if (with_derivatives) PUT(",%s,%s_dot,%s_ddot", o->coord_name[i], o->coord_name[i], o->coord_name[i]);
        else PUT(",%s", o->coord_name[i]);
    }
    for (size_t i = 0; i < n; i++) PUT(",tau_%s", o->coord_name[i]);
    PUT("\n");
    for (size_t s = 0; s < N; s++) {
        double t = (double)s * dt, q[OR_MAX], qd[OR_MAX], qdd[OR_MAX], tau[OR_MAX], D[OR_MAX];
        for (size_t i = 0; i < n; i++) {
            q[i] = q0[i], qd[i] = 0, qdd[i] = 0;
            if (still >> i & 1) continue;
            for (int l = 1; l <= 5; l++) {
                double w = wf * l, sn = sin(w * t), cs = cos(w * t), A = a[i][l - 1], B = b[i][l - 1];
                q[i] += A / w * sn - B / w * cs;
                qd[i] += A * cs + B * sn;
                qdd[i] += -A * w * sn + B * w * cs;
            }
        }
        or_rnea(o, q, qd, qdd, 1, tau);
        or_friction(o, qd, D);
        PUT("%.17g", t);
        for (size_t i = 0; i < n; i++) {
            if (with_derivatives) PUT(",%.17g,%.17g,%.17g", q[i], qd[i], qdd[i]);
            else PUT(",%.17g", q[i]);
        }
        for (size_t i = 0; i < n; i++) PUT(",%.17g", tau[i] + D[i] + noise * gauss());
        PUT("\n");
    }
#undef PUT
    return buf;
}

typedef struct ident_case {
    sd_ctx *ctx;
    sd_model *m;
    sd_regressor *r;
    sd_base *b;
} ident_case;

static int ident_open(ident_case *c, const char *path)
{
    c->ctx = sd_ctx_new(NULL, NULL);
    c->m = sd_model_load(c->ctx, path);
    c->r = c->m ? sd_model_regressor(c->m, NULL) : NULL;
    c->b = c->r ? sd_regressor_base(c->r, NULL) : NULL;
    CHECK_MSG(c->b != NULL, "%s: %s", path, sd_ctx_errmsg(c->ctx));
    return c->b != NULL;
}

static void ident_close(ident_case *c)
{
    sd_base_free(c->b);
    sd_regressor_free(c->r);
    sd_model_free(c->m);
    sd_ctx_free(c->ctx);
}

static sd_identify_result *ident_text(ident_case *c, const char *text, size_t filter)
{
    sd_table *t = sd_table_read(c->ctx, "sim.csv", text, strlen(text));
    sd_identify_opts io = {0};
    io.filter = filter;
    CHECK_MSG(t != NULL, "%s", sd_ctx_errmsg(c->ctx));
    sd_identify_result *res = t ? sd_identify(c->b, NULL, t, "sim.csv", &io) : NULL;
    CHECK_MSG(res != NULL, "%s", sd_ctx_errmsg(c->ctx));
    sd_table_free(t);
    return res;
}

/* Clean data: beta to 1e-9; noisy data: every beta within 4.5 of its
 * reported deviations, and the deviations honest (mean squared normalised
 * error near 1). */
TEST(test_identify_puma)
{
    ident_case c;
    or_robot *o = malloc(sizeof *o);
    or_robot_puma560(o);
    if (ident_open(&c, "examples/robots/puma560.sdm")) {
        size_t nb = c.b->nbase;
        char *clean = simulate(o, 400, 0.025, 0, 0, 1);
        sd_identify_result *res = ident_text(&c, clean, 0);
        double worst = 0;
        if (res) {
            CHECK_EQ_INT(res->rank, nb);
            for (size_t j = 0; j < nb; j++)
                worst = fmax(worst, fabs(res->beta[j] - c.b->values[j]) / fmax(1, fabs(c.b->values[j])));
            CHECK_MSG(worst < 1e-9, "clean data: beta off by %g", worst);
            CHECK(res->rel_residual < 1e-12);
            CHECK(res->cond > 1 && res->cond < 1e6);
            printf("puma560 clean: worst beta error %.1e, cond %.1f\n", worst, res->cond);
        }
        sd_identify_result_free(res);
        free(clean);

        char *noisy = simulate(o, 1000, 0.01, 0, 0.05, 1);
        res = ident_text(&c, noisy, 0);
        if (res) {
            double chi = 0, zmax = 0;
            for (size_t j = 0; j < nb; j++) {
                double z = (res->beta[j] - c.b->values[j]) / res->sigma[j];
                CHECK_MSG(fabs(z) < 4.5, "noisy: b%zu off by %.1f deviations", j + 1, z);
                chi += z * z;
                zmax = fmax(zmax, fabs(z));
            }
            chi /= (double)nb;
            CHECK_MSG(chi > 0.3 && chi < 3, "noisy: mean squared normalised error %g", chi);
            CHECK(res->rel_residual > 1e-4 && res->rel_residual < 0.5);
            printf("puma560 noisy (0.05 N m): max |error|/sigma %.2f, mean z^2 %.2f, residual %.2e\n",
                   zmax, chi, res->rel_residual);
        }
        sd_identify_result_free(res);
        free(noisy);

        /* joint 1 held still: its inertia about the vertical cannot show */
        char *still = simulate(o, 300, 0.02, 1u, 0, 1);
        res = ident_text(&c, still, 0);
        if (res) {
            size_t nid = 0;
            CHECK(res->rank < nb);
            for (size_t j = 0; j < nb; j++) {
                nid += !res->identifiable[j];
                CHECK(res->identifiable[j] || isnan(res->beta[j]));
            }
            CHECK(nid == nb - res->rank);
            for (size_t j = 0; j < nb; j++) CHECK(isnan(res->beta[j]));
        }
        sd_identify_result_free(res);
        free(still);
    }
    ident_close(&c);
    free(o);
}

/* q and tau only: the zero-phase filter's derivatives recover the large
 * beta to 1 % (its smoothing bias is that small at 500 Hz sampling). */
TEST(test_identify_filter)
{
    ident_case c;
    or_robot *o = malloc(sizeof *o);
    or_robot_puma560(o);
    if (ident_open(&c, "examples/robots/puma560.sdm")) {
        char *data = simulate(o, 1000, 0.005, 0, 0, 0);
        sd_identify_result *res = ident_text(&c, data, 1);
        if (res) {
            CHECK_EQ_INT(res->rank, c.b->nbase);
            for (size_t j = 0; j < c.b->nbase; j++)
                if (fabs(c.b->values[j]) > 0.1)
                    CHECK_MSG(fabs(res->beta[j] / c.b->values[j] - 1) < 0.01, "filter: b%zu %g vs %g", j + 1,
                              res->beta[j], c.b->values[j]);
        }
        sd_identify_result_free(res);
        free(data);
    }
    ident_close(&c);
    free(o);
}

/* Hostile CSV: every error is "file:line[:col]: error: ..." and gives no table. */
/* The path-taking reader gives what sd_table_read gives on the file's text,
 * and an unreadable file the library's one positioned message. */
TEST(test_csv_read_file)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    const char *path = "test_ident_read_file.csv";
    FILE *f = fopen(path, "wb");
    sd_table *t;
    CHECK(f != NULL);
    if (!f) return;
    fputs("t,q\n0,1.5\n# c\n1,2.5\n", f);
    fclose(f);
    t = sd_table_read_file(ctx, path);
    CHECK_MSG(t != NULL, "%s", sd_ctx_errmsg(ctx));
    if (t) {
        CHECK(t->ncols == 2 && t->nrows == 2 && t->v[3] == 2.5 && t->line[1] == 4);
        CHECK(sd_table_find(t, "q") == 1);
    }
    sd_table_free(t);
    remove(path);
    CHECK(sd_table_read_file(ctx, path) == NULL);
    CHECK(sd_ctx_status(ctx) == SD_EIO);
    CHECK_MSG(strstr(sd_ctx_errmsg(ctx), "test_ident_read_file.csv:1:1: error: cannot read the file:") ==
                  sd_ctx_errmsg(ctx), "'%s'", sd_ctx_errmsg(ctx));
    sd_ctx_free(ctx);
    ctx = sd_ctx_new(NULL, NULL);
    CHECK(sd_table_read_file(ctx, NULL) == NULL && sd_ctx_status(ctx) == SD_EINVAL);
    CHECK(sd_table_read_file(NULL, path) == NULL);
    sd_ctx_free(ctx);
}

TEST(test_csv_hostile)
{
    static const struct { const char *text, *msg; } bad[] = {
        {"", "sim.csv:1: error: empty file"},
        {"# only a comment\n\n", "sim.csv:2: error: empty file"},
        {"a,b\n", "sim.csv:1: error: no data rows"},
        {"a,b\n1,2\n3\n", "sim.csv:3:2: error: missing field for column b"},
        {"a,b\n1,2,3\n", "sim.csv:2:5: error: more fields"},
        {"a,b\n1,x\n", "sim.csv:2:3: error: not a number in column b"},
        {"a,b\n1,nan\n", "sim.csv:2:3: error: not a number"},
        {"a,b\n1,0x10\n", "sim.csv:2:3: error: not a number"},
        {"a,b\n1,1e999\n", "sim.csv:2:3: error: number out of range"},
        {"a,b\n1,\n", "sim.csv:2:3: error: empty field"},
        {"a,a\n1,2\n", "sim.csv:1:3: error: duplicate column a"},
        {"a,2b\n1,2\n", "sim.csv:1:3: error: a column name must be an identifier"},
        {"a,,b\n1,2,3\n", "sim.csv:1:3: error: empty column name"},
        {"a\n1\r2\n", "sim.csv:2:2: error: invalid character"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_table *t = sd_table_read(ctx, "sim.csv", bad[i].text, strlen(bad[i].text));
        CHECK_MSG(t == NULL, "case %zu accepted", i);
        CHECK_MSG(strncmp(sd_ctx_errmsg(ctx), bad[i].msg, strlen(bad[i].msg)) == 0, "case %zu: '%s', expected '%s'",
                  i, sd_ctx_errmsg(ctx), bad[i].msg);
        sd_table_free(t);
        sd_ctx_free(ctx);
    }
    /* embedded NUL, too many columns */
    {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        static const char nul[] = "a\n1\0\n";
        sd_table *t = sd_table_read(ctx, "sim.csv", nul, sizeof nul - 1);
        CHECK(t == NULL && strstr(sd_ctx_errmsg(ctx), "sim.csv:2:2: error: invalid character"));
        sd_table_free(t);
        sd_ctx_clear_error(ctx);
        char *wide = malloc(8 * 2000);
        size_t len = 0;
        for (int k = 0; k < 1100; k++) len += (size_t)sprintf(wide + len, "%sc%d", k ? "," : "", k);
        len += (size_t)sprintf(wide + len, "\n");
        t = sd_table_read(ctx, "sim.csv", wide, len);
        CHECK(t == NULL && strstr(sd_ctx_errmsg(ctx), "sim.csv:1: error: too many columns"));
        free(wide);
        sd_ctx_free(ctx);
    }
    /* a good one: comments, CR LF, spaces, signs, exponents */
    {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        const char *ok = "# data\r\n t , x\r\n\r\n0, +1.5e2\r\n1 ,-.25\r\n";
        sd_table *t = sd_table_read(ctx, "sim.csv", ok, strlen(ok));
        CHECK_MSG(t != NULL, "%s", sd_ctx_errmsg(ctx));
        if (t) {
            CHECK_EQ_INT(t->ncols, 2);
            CHECK_EQ_INT(t->nrows, 2);
            CHECK(sd_table_find(t, "x") == 1 && sd_table_find(t, "y") == -1);
            CHECK(t->v[1] == 150 && t->v[3] == -0.25 && t->line[1] == 5 && t->header_line == 2);
        }
        sd_table_free(t);
        sd_ctx_free(ctx);
    }
}

/* The CLI: output on success, file:line errors and no stdout otherwise. */
/* The CLI's standard error goes to a file of this process's own, so that
 * two runs of the suite (two build trees, two users) never read each
 * other's messages. */
static char err_path[600];

static int run_cli(const char *args, char *out, size_t cap)
{
    const char *cli = getenv("SYMDYN_CLI");
    const char *dir = getenv("SYMDYN_BUILD_DIR") ? getenv("SYMDYN_BUILD_DIR") : "/tmp";
    char cmd[2048];
    if (!cli) return -1;
    snprintf(err_path, sizeof err_path, "%s/test_ident_err_%ld.txt", dir, (long)getpid());
    snprintf(cmd, sizeof cmd, "%s %s 2>%s", cli, args, err_path);
    FILE *p = popen(cmd, "r");
    size_t n = 0;
    if (!p) return -1;
    n = fread(out, 1, cap - 1, p);
    out[n] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (f) fputs(text, f), fclose(f);
}

TEST(test_identify_cli)
{
    static char out[1 << 16];
    char *err;
    or_robot *o = malloc(sizeof *o);
    or_robot_puma560(o);
    char *clean = simulate(o, 200, 0.05, 0, 0, 1);
    const char *dir = getenv("SYMDYN_BUILD_DIR") ? getenv("SYMDYN_BUILD_DIR") : "/tmp";
    char good[512], badf[512], args[1600];
    snprintf(good, sizeof good, "%s/test_ident_good.csv", dir);
    snprintf(badf, sizeof badf, "%s/test_ident_bad.csv", dir);
    write_text(good, clean);
    snprintf(args, sizeof args, "identify examples/robots/puma560.sdm %s", good);
    CHECK_EQ_INT(run_cli(args, out, sizeof out), 0);
    CHECK(strstr(out, "36 base parameters") && strstr(out, "condition number") && strstr(out, "b36"));
    /* a missing column */
    write_text(badf, "t,q1,q1_dot\n0,1,2\n");
    snprintf(args, sizeof args, "identify examples/robots/puma560.sdm %s", badf);
    CHECK_EQ_INT(run_cli(args, out, sizeof out), 1);
    CHECK(out[0] == 0);
    err = test_read_file(err_path, NULL);
    CHECK(err && strstr(err, "test_ident_bad.csv:1: error: missing column 'q1_ddot'"));
    free(err);
    /* a ragged row */
    write_text(badf, "a,b\n1,2\n3,4,5\n");
    CHECK_EQ_INT(run_cli(args, out, sizeof out), 1);
    CHECK(out[0] == 0);
    err = test_read_file(err_path, NULL);
    CHECK(err && strstr(err, "test_ident_bad.csv:3:5: error: more fields than the header has"));
    free(err);
    /* joint 1 still: unidentifiable, no estimate */
    char *still = simulate(o, 200, 0.05, 1u, 0, 1);
    write_text(badf, still);
    CHECK_EQ_INT(run_cli(args, out, sizeof out), 1);
    CHECK(out[0] == 0);
    err = test_read_file(err_path, NULL);
    CHECK(err && strstr(err, "not identifiable:") && strstr(err, "no estimate printed"));
    free(err);
    /* usage errors */
    CHECK_EQ_INT(run_cli("identify examples/robots/puma560.sdm", out, sizeof out), 2);
    snprintf(args, sizeof args, "identify --weights 1,2 examples/robots/puma560.sdm %s", good);
    CHECK_EQ_INT(run_cli(args, out, sizeof out), 2);
    /* base */
    CHECK_EQ_INT(run_cli("base examples/lecture/planar2.sdm", out, sizeof out), 0);
    CHECK(strstr(out, "6 base parameters"));
    CHECK_EQ_INT(run_cli("base --latex examples/lecture/planar2.sdm", out, sizeof out), 0);
    CHECK(strstr(out, "\\beta_{6}"));
    /* the textbook grouping: combined link inertias, lengths factored out */
    CHECK(strstr(out, "\\beta_{3} &= \\mathit{Izz}_{\\mathrm{mass1}} - a_{1}^{2} (m_{\\mathrm{mass1}} + m_{\\mathrm{mass2}})"));
    {
        /* `latex --base` ends with exactly what `base --latex` prints */
        static char all[1 << 16];
        size_t nb = strlen(out), na;
        CHECK_EQ_INT(run_cli("latex --base examples/lecture/planar2.sdm", all, sizeof all), 0);
        na = strlen(all);
        CHECK(na > nb && strcmp(all + na - nb, out) == 0);
        CHECK_EQ_INT(run_cli("latex --standalone --base examples/lecture/planar2.sdm", all, sizeof all), 0);
        na = strlen(all);
        CHECK(strstr(all, "\\beta_{6}") && na > 15 && strcmp(all + na - 15, "\\end{document}\n") == 0);
    }
    /* info lists the frames, the names --frames takes */
    CHECK_EQ_INT(run_cli("info examples/robots/puma560.sdm", out, sizeof out), 0);
    CHECK(strstr(out, "frames (6):\n  link1\n  link2\n  link3\n  link4\n  link5\n  link6\n"));
    CHECK_EQ_INT(run_cli("base examples/robots/puma560.sdm", out, sizeof out), 0);
    CHECK(strstr(out, "b8   = Izz_body2 - 0.18645124*(m_body2 + m_body3 + m_body4 + m_body5 + m_body6)"));
    CHECK_EQ_INT(run_cli("base --latex examples/robots/puma560.sdm", out, sizeof out), 0);
    CHECK(strstr(out, "\\beta_{8} &= \\mathit{Izz}_{\\mathrm{body2}} - 0.18645124 (m_{\\mathrm{body2}} + m_{\\mathrm{body3}}"));
    remove(good), remove(badf), remove(err_path);
    free(clean), free(still), free(o);
}

#include <time.h>
#define TRUN(name) do { clock_t c0_ = clock(); RUN(name); printf("  %-34s %.2f s cpu\n", #name, (double)(clock() - c0_) / CLOCKS_PER_SEC); } while (0)
int main(void)
{
    TRUN(test_regressor_lecture_symbolic);
    TRUN(test_regressor_robots_oracle);
    TRUN(test_base_examples);
    TRUN(test_base_robots);
    TRUN(test_base_emit_beta);
    TRUN(test_base_random_chains);
    TRUN(test_identify_puma);
    TRUN(test_identify_filter);
    TRUN(test_csv_hostile);
    TRUN(test_csv_read_file);
    TRUN(test_identify_cli);
    return TEST_REPORT();
}
