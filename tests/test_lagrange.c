/* tests/test_lagrange.c -- models, the model file reader and the
 * Euler-Lagrange derivation: the lecture examples against their reference
 * equations (shared/LECTURE_EXAMPLES.md), structural properties of the
 * derived dynamics at random points, and every reader error with its exact
 * position. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "fixture.h"

static sd_expr *P(sd_ctx *ctx, const char *s)
{
    sd_expr *e = sd_parse(ctx, s, strlen(s), NULL);
    if (!e) fprintf(stderr, "parse failed: %s: %s\n", s, sd_ctx_errmsg(ctx));
    return e;
}

static sd_model *load(sd_ctx *ctx, const char *path)
{
    sd_model *m = sd_model_read(ctx, path, NULL, 0);
    if (!m) fprintf(stderr, "%s\n", sd_ctx_errmsg(ctx));
    return m;
}

/* Checks tau_i == refs[i] exactly for the example at path. */
/* Top-level terms of e as printed: the pairs of a sum and its constant. */
static size_t count_terms(const sd_expr *e)
{
    if (!e) return 0;
    if (sd_expr_kind(e) != SD_ADD) return 1;
    return sd_expr_npairs(e) + (sd_expr_is_zero(sd_expr_coef(e)) ? 0 : 1);
}

static void check_example(const char *path, size_t n, const char *const *refs)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = load(ctx, path);
    sd_derive_opts opts = {1, 1};
    sd_dynamics *d = m ? sd_model_derive(m, &opts) : NULL;
    size_t i;
    CHECK_MSG(d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (d) {
        CHECK_EQ_INT(d->n, n);
        for (i = 0; i < n && i < d->n; i++) {
            sd_expr *ref = P(ctx, refs[i]);
            int eq = sd_expr_equal(ctx, d->tau[i], ref);
            CHECK_MSG(eq == 1, "%s: tau[%zu] differs from %s", path, i, refs[i]);
            /* the printed (compact) form is no longer than the reference expanded */
            CHECK_MSG(count_terms(d->tau_compact[i]) <= count_terms(sd_expr_expand(ctx, ref)),
                      "%s: tau[%zu] prints with %zu terms, the expanded reference has %zu", path,
                      i, count_terms(d->tau_compact[i]), count_terms(sd_expr_expand(ctx, ref)));
            if (eq != 1) {
                sd_buf b;
                sd_buf_init(&b, ctx);
                sd_print_text(d->tau[i], &b);
                fprintf(stderr, "  got %s\n", b.len ? b.data : "(null)");
                sd_buf_free(&b);
            }
        }
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(lecture_cart_spring)
{
    static const char *const r[] = {"m*x_ddot + k*x"};
    check_example("examples/lecture/cart_spring.sdm", 1, r);
}

TEST(lecture_pendulum)
{
    static const char *const r[] = {"m*l^2*q_ddot + m*g*l*cos(q) + F*q_dot"};
    check_example("examples/lecture/pendulum.sdm", 1, r);
}

TEST(lecture_pendulum_motor)
{
    static const char *const r[] = {"(m*l^2 + I_m*k_r^2)*q_ddot + m*g*l*sin(q) + F*q_dot"};
    check_example("examples/lecture/pendulum_motor.sdm", 1, r);
}

TEST(lecture_single_link)
{
    static const char *const r[] = {"I*q_ddot + B*q_dot + M*g*l*sin(q)"};
    check_example("examples/lecture/single_link.sdm", 1, r);
}

TEST(lecture_elastic_joint)
{
    static const char *const r[] = {"J_l*q1_ddot + M*g*l*sin(q1) + k*(q1 - q2)",
                                    "J_m*q2_ddot + k*(q2 - q1)"};
    check_example("examples/lecture/elastic_joint.sdm", 2, r);
}

TEST(lecture_polar)
{
    static const char *const r[] = {"m*q1_ddot - m*q1*q2_dot^2 + m*g*sin(q2)",
                                    "m*q1^2*q2_ddot + 2*m*q1*q1_dot*q2_dot + m*g*q1*cos(q2)"};
    check_example("examples/lecture/polar.sdm", 2, r);
}

TEST(lecture_slider_pendulum)
{
    /* the corrected second equation, not the lecture's misprint */
    static const char *const r[] = {
        "(m1 + m2)*q1_ddot - m2*l*sin(q2)*q2_ddot - m2*l*cos(q2)*q2_dot^2",
        "m2*l^2*q2_ddot - m2*l*sin(q2)*q1_ddot + m2*g*l*cos(q2)"};
    check_example("examples/lecture/slider_pendulum.sdm", 2, r);
}

TEST(lecture_planar2)
{
    static const char *const M[] = {"(m1 + m2)*a1^2 + m2*a2^2 + 2*m2*a1*a2*cos(theta2)",
                                    "m2*a2^2 + m2*a1*a2*cos(theta2)",
                                    "m2*a2^2 + m2*a1*a2*cos(theta2)", "m2*a2^2"};
    static const char *const V[] = {
        "-m2*a1*a2*(2*theta1_dot*theta2_dot + theta2_dot^2)*sin(theta2)",
        "m2*a1*a2*theta1_dot^2*sin(theta2)"};
    static const char *const G[] = {"(m1 + m2)*g*a1*cos(theta1) + m2*g*a2*cos(theta1 + theta2)",
                                    "m2*g*a2*cos(theta1 + theta2)"};
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = load(ctx, "examples/lecture/planar2.sdm");
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    size_t i;
    CHECK(d != NULL);
    if (d && d->n == 2) {
        for (i = 0; i < 4; i++)
            CHECK_MSG(sd_expr_equal(ctx, d->M[i], P(ctx, M[i])) == 1, "M[%zu]", i);
        CHECK(d->M[1] == d->M[2]);
        for (i = 0; i < 2; i++) {
            sd_expr *tau;
            char buf[512];
            CHECK_MSG(sd_expr_equal(ctx, d->V[i], P(ctx, V[i])) == 1, "V[%zu]", i);
            CHECK_MSG(sd_expr_equal(ctx, d->G[i], P(ctx, G[i])) == 1, "G[%zu]", i);
            CHECK(sd_expr_is_zero(d->D[i]));
            snprintf(buf, sizeof buf, "(%s)*theta1_ddot + (%s)*theta2_ddot + %s + %s",
                     M[2 * i], M[2 * i + 1], V[i], G[i]);
            tau = P(ctx, buf);
            CHECK_MSG(sd_expr_equal(ctx, d->tau[i], tau) == 1, "tau[%zu]", i);
        }
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* ---- properties at random points ---------------------------------------- */

static void check_properties(const char *path, int npoints)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = load(ctx, path);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    size_t n, np, ns, i, j, k;
    sd_expr **syms = NULL, **Mdot = NULL, **res = NULL, **Cref = NULL;
    double *vals = NULL, *Mv, *Cv, *Nv, *tv, *rv, *C0, *Crv = NULL, T;
    uint64_t seed = 12345;
    int pt, ok_eval = 1;
    CHECK_MSG(d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (!d) goto done;
    n = d->n;
    np = sd_model_nparams(m);
    ns = 3 * n + np;
    syms = calloc(ns, sizeof *syms);
    vals = calloc(ns, sizeof *vals);
    Mdot = calloc(n * n, sizeof *Mdot);
    res = calloc(n, sizeof *res);
    Cref = calloc(n * n, sizeof *Cref);
    Crv = calloc(n * n, sizeof *Crv);
    Mv = calloc(6 * n * n + 3 * n, sizeof *Mv);
    if (!syms || !vals || !Mdot || !res || !Mv || !Cref || !Crv) goto done;
    Cv = Mv + n * n, Nv = Cv + n * n, C0 = Nv + n * n, tv = C0 + n * n, rv = tv + n;
    for (i = 0; i < n; i++) syms[i] = d->q[i], syms[n + i] = d->qd[i], syms[2 * n + i] = d->qdd[i];
    for (i = 0; i < np; i++) syms[3 * n + i] = sd_model_param(m, i);
    for (i = 0; i < n * n; i++) {
        sd_expr *s = sd_expr_int(ctx, 0);
        for (k = 0; k < n; k++)
            s = sd_expr_add(ctx, s, sd_expr_mul(ctx, sd_expr_diff(ctx, d->M[i], d->q[k]), d->qd[k]));
        Mdot[i] = s;
    }
    for (i = 0; i < n; i++) res[i] = sd_dynamics_el_residual(d, i);
    /* The Christoffel-symbol formula of the issue, applied to M here
     * independently of how the library computed C. */
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            sd_expr *c = sd_expr_int(ctx, 0);
            for (k = 0; k < n; k++) {
                sd_expr *g = sd_expr_add(ctx, sd_expr_diff(ctx, d->M[i * n + j], d->q[k]),
                                         sd_expr_diff(ctx, d->M[i * n + k], d->q[j]));
                g = sd_expr_sub(ctx, g, sd_expr_diff(ctx, d->M[j * n + k], d->q[i]));
                c = sd_expr_add(ctx, c, sd_expr_mul_n(ctx, 3, (sd_expr *[]){sd_expr_rational(ctx, 1, 2), g, d->qd[k]}));
            }
            Cref[i * n + j] = c;
        }
    for (pt = 0; pt < npoints && ok_eval; pt++) {
        double qf = 0;
        for (i = 0; i < 3 * n; i++) vals[i] = test_rng_uniform(&seed, -2, 2);
        for (i = 3 * n; i < ns; i++) vals[i] = test_rng_uniform(&seed, 0.5, 2);
        ok_eval = sd_expr_eval_n(ctx, n * n, d->M, ns, syms, vals, Mv) == SD_OK &&
                  sd_expr_eval_n(ctx, n * n, d->C, ns, syms, vals, Cv) == SD_OK &&
                  sd_expr_eval_n(ctx, n * n, Mdot, ns, syms, vals, Nv) == SD_OK &&
                  sd_expr_eval_n(ctx, n, d->tau, ns, syms, vals, tv) == SD_OK &&
                  sd_expr_eval_n(ctx, n, res, ns, syms, vals, rv) == SD_OK &&
                  sd_expr_eval_n(ctx, n * n, Cref, ns, syms, vals, Crv) == SD_OK &&
                  sd_expr_eval(ctx, d->T, ns, syms, vals, &T) == SD_OK;
        CHECK_MSG(ok_eval, "%s: eval: %s", path, sd_ctx_errmsg(ctx));
        if (!ok_eval) break;
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++) {
                double nij = Nv[i * n + j] - 2 * Cv[i * n + j], nji = Nv[j * n + i] - 2 * Cv[j * n + i];
                CHECK_NEAR(Mv[i * n + j], Mv[j * n + i], 1e-12);
                CHECK_NEAR(Cv[i * n + j], Crv[i * n + j], 1e-9);
                CHECK_NEAR(nij, -nji, 1e-9);
                qf += 0.5 * vals[n + i] * Mv[i * n + j] * vals[n + j];
            }
        CHECK_NEAR(T, qf, 1e-9);
        for (i = 0; i < n; i++) CHECK_NEAR(tv[i], rv[i], 1e-9);
        /* C(q, 0) = 0 */
        for (i = n; i < 2 * n; i++) vals[i] = 0;
        ok_eval = sd_expr_eval_n(ctx, n * n, d->C, ns, syms, vals, C0) == SD_OK;
        CHECK(ok_eval);
        for (i = 0; i < n * n; i++) CHECK_NEAR(C0[i], 0.0, 1e-12);
    }
done:
    free(syms);
    free(vals);
    free(Mdot);
    free(res);
    free(Cref);
    free(Crv);
    if (d) free(Mv);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(properties_all_examples)
{
    static const char *const others[] = {"examples/arm3.sdm", "examples/robots/puma560.sdm"};
    char lecture[TEST_MAX_EXAMPLES][256];
    size_t n = test_lecture_examples(lecture, TEST_MAX_EXAMPLES), i;
    CHECK(n > 0);
    for (i = 0; i < n; i++) check_properties(lecture[i], 100);
    for (i = 0; i < sizeof others / sizeof others[0]; i++) check_properties(others[i], 100);
}

/* examples/lecture/examples.txt, the one list of the lecture examples, names
 * exactly the models of the folder: a new example is added there once and
 * every test that loops over the examples picks it up. */
TEST(lecture_list_matches_folder)
{
    char lecture[TEST_MAX_EXAMPLES][256];
    size_t n = test_lecture_examples(lecture, TEST_MAX_EXAMPLES), i, found = 0;
    DIR *dp = opendir("examples/lecture");
    struct dirent *de;
    CHECK(dp != NULL);
    if (!dp) return;
    for (i = 0; i < n; i++) CHECK_MSG(access(lecture[i], R_OK) == 0, "%s is listed but missing", lecture[i]);
    while ((de = readdir(dp)) != NULL) {
        size_t len = strlen(de->d_name), listed = 0;
        if (len < 5 || strcmp(de->d_name + len - 4, ".sdm") != 0) continue;
        found++;
        for (i = 0; i < n; i++)
            if (strcmp(lecture[i] + strlen("examples/lecture/"), de->d_name) == 0) listed = 1;
        CHECK_MSG(listed, "examples/lecture/%s is not in examples/lecture/examples.txt", de->d_name);
    }
    closedir(dp);
    CHECK_EQ_INT((int)found, (int)n);
}

/* el_residual equals tau symbolically, not only at points. */
TEST(el_residual_symbolic)
{
    static const char *const files[] = {"examples/lecture/slider_pendulum.sdm",
                                        "examples/lecture/planar2.sdm",
                                        "examples/lecture/pendulum_motor.sdm", "examples/arm3.sdm"};
    size_t f, i;
    for (f = 0; f < sizeof files / sizeof files[0]; f++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = load(ctx, files[f]);
        sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
        CHECK(d != NULL);
        for (i = 0; d && i < d->n; i++)
            CHECK_MSG(sd_expr_equal(ctx, sd_dynamics_el_residual(d, i), d->tau[i]) == 1,
                      "%s: residual %zu", files[f], i);
        sd_dynamics_free(d);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* ---- the C API ---------------------------------------------------------- */

TEST(api_names)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_new(ctx, "t");
    sd_expr *pos[3];
    CHECK_EQ_INT(sd_model_add_coord(m, "x", SD_PRISMATIC), 0);
    CHECK(sd_model_qd(m, 0) == sd_expr_sym(ctx, "x_dot"));
    CHECK(sd_expr_time_derivative_of(ctx, sd_model_q(m, 0)) == sd_model_qd(m, 0));
    CHECK(sd_expr_time_derivative_of(ctx, sd_model_qd(m, 0)) == sd_model_qdd(m, 0));
    CHECK(sd_model_lookup(m, "x_ddot", 6) == sd_model_qdd(m, 0));
    CHECK_EQ_INT(sd_model_add_coord(m, "x", SD_REVOLUTE), -1);
    CHECK(strstr(sd_ctx_errmsg(ctx), "duplicate name 'x'") != NULL);
    sd_ctx_clear_error(ctx);
    CHECK(sd_model_add_param(m, "x_dot", 0, 0) == NULL);
    CHECK(strstr(sd_ctx_errmsg(ctx), "duplicate") != NULL);
    sd_ctx_clear_error(ctx);
    CHECK(sd_model_add_param(m, "k", 1, 2.5) != NULL);
    CHECK(sd_model_add_constant(m, "k", sd_expr_int(ctx, 1)) != SD_OK);
    sd_ctx_clear_error(ctx);
    CHECK_EQ_INT(sd_model_add_coord(m, "1x", SD_REVOLUTE), -1);
    CHECK(strstr(sd_ctx_errmsg(ctx), "invalid") != NULL);
    sd_ctx_clear_error(ctx);
    CHECK_EQ_INT(sd_model_add_coord(m, "sin", SD_REVOLUTE), -1);
    sd_ctx_clear_error(ctx);
    CHECK_EQ_INT(sd_model_add_coord(m, "a b", SD_REVOLUTE), -1);
    sd_ctx_clear_error(ctx);
    /* velocity in a position, mass <= 0 */
    pos[0] = sd_model_qd(m, 0), pos[1] = pos[2] = sd_expr_int(ctx, 0);
    CHECK(sd_model_add_point_mass(m, "p", sd_expr_int(ctx, 1), pos) == SD_EINVAL);
    CHECK(strstr(sd_ctx_errmsg(ctx), "velocity 'x_dot'") != NULL);
    sd_ctx_clear_error(ctx);
    pos[0] = sd_model_q(m, 0);
    CHECK(sd_model_add_point_mass(m, "p", sd_expr_int(ctx, 0), pos) == SD_EINVAL);
    sd_ctx_clear_error(ctx);
    CHECK(sd_model_add_point_mass(m, "p", sd_expr_int(ctx, -2), pos) == SD_EINVAL);
    sd_ctx_clear_error(ctx);
    CHECK(sd_model_add_point_mass(m, "p", sd_expr_int(ctx, 2), pos) == SD_OK);
    CHECK(sd_model_add_point_mass(m, "p", sd_expr_int(ctx, 2), pos) == SD_EINVAL);
    sd_ctx_clear_error(ctx);
    {
        double v = 0;
        CHECK(sd_model_param_default(m, 0, &v) == 1 && v == 2.5);
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(api_inertia)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_new(ctx, "t");
    sd_xform x = {SD_ROT_Z, NULL, {NULL, NULL, NULL}};
    sd_expr *com[3], *I[9], *a = sd_expr_sym(ctx, "a");
    int f, k;
    sd_model_add_coord(m, "q", SD_REVOLUTE);
    x.amount = sd_model_q(m, 0);
    f = sd_model_add_frame(m, "f", -1, 1, &x);
    CHECK_EQ_INT(f, 0);
    for (k = 0; k < 3; k++) com[k] = sd_expr_int(ctx, 0);
    for (k = 0; k < 9; k++) I[k] = sd_expr_int(ctx, k % 4 == 0 ? 1 : 0);
    /* not symmetric: exact entries compared with sd_expr_equal */
    I[1] = a, I[3] = sd_expr_add(ctx, a, sd_expr_int(ctx, 1));
    CHECK(sd_model_add_body(m, "b", f, sd_expr_int(ctx, 1), com, I) == SD_EINVAL);
    CHECK(strstr(sd_ctx_errmsg(ctx), "not symmetric") != NULL);
    sd_ctx_clear_error(ctx);
    I[1] = P(ctx, "(a + 1)^2"), I[3] = P(ctx, "a^2 + 2*a + 1"); /* symmetric, not identical */
    CHECK(sd_model_add_body(m, "b", f, sd_expr_int(ctx, 1), com, I) == SD_OK);
    /* negative principal moment (CAD noise in real robot files): a warning
     * with the principal moments, exactly one */
    CHECK_EQ_INT(sd_model_nwarnings(m), 0);
    for (k = 0; k < 9; k++) I[k] = sd_expr_int(ctx, 0);
    I[0] = sd_expr_int(ctx, -1), I[4] = I[8] = sd_expr_int(ctx, 1);
    CHECK(sd_model_add_body(m, "c", f, sd_expr_int(ctx, 1), com, I) == SD_OK);
    CHECK_EQ_INT(sd_model_nwarnings(m), 1);
    CHECK(sd_model_warning(m, 0) &&
          strstr(sd_model_warning(m, 0), "negative principal moment (principal moments ") &&
          strstr(sd_model_warning(m, 0), "-1"));
    /* triangle inequality (PUMA link 3): a warning only */
    I[0] = P(ctx, "0.066"), I[4] = P(ctx, "0.086"), I[8] = P(ctx, "0.0125");
    CHECK(sd_model_add_body(m, "d", f, sd_expr_int(ctx, 1), com, I) == SD_OK);
    CHECK_EQ_INT(sd_model_nwarnings(m), 2);
    CHECK(sd_model_warning(m, 1) && strstr(sd_model_warning(m, 1), "triangle") != NULL &&
          strstr(sd_model_warning(m, 1), "(principal moments 0.086 > 0.0125 + 0.066)") != NULL);
    CHECK(sd_model_warning(m, 2) == NULL);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* DH frames through the API agree with the explicit transform chain. */
TEST(api_dh_matches_frames)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m1 = sd_model_new(ctx, "dh"), *m2 = sd_model_new(ctx, "fr");
    sd_expr *a = sd_expr_sym(ctx, "a"), *al = sd_expr_sym(ctx, "alpha"), *dd = sd_expr_sym(ctx, "d");
    sd_expr *com[3], *I[9], *mass = sd_expr_sym(ctx, "mb");
    sd_xform x[4];
    sd_dynamics *d1, *d2;
    int k, f1, f2;
    sd_model_add_coord(m1, "q", SD_REVOLUTE);
    sd_model_add_coord(m2, "q", SD_REVOLUTE);
    f1 = sd_model_add_dh_frame(m1, "l", -1, SD_DH_MODIFIED, 0, a, al, dd, NULL, sd_expr_pi(ctx));
    memset(x, 0, sizeof x);
    x[0].kind = SD_ROT_X, x[0].amount = al;
    x[1].kind = SD_TRANS_X, x[1].amount = a;
    x[2].kind = SD_ROT_Z, x[2].amount = sd_expr_add(ctx, sd_model_q(m2, 0), sd_expr_pi(ctx));
    x[3].kind = SD_TRANS_Z, x[3].amount = dd;
    f2 = sd_model_add_frame(m2, "l", -1, 4, x);
    for (k = 0; k < 3; k++) com[k] = sd_expr_sym(ctx, k == 0 ? "cx" : k == 1 ? "cy" : "cz");
    for (k = 0; k < 9; k++) I[k] = sd_expr_int(ctx, k % 4 == 0 ? 1 : 0);
    sd_model_add_body(m1, "b", f1, mass, com, I);
    sd_model_add_body(m2, "b", f2, mass, com, I);
    sd_expr *g[3] = {sd_expr_int(ctx, 0), sd_expr_int(ctx, 0), sd_expr_neg(ctx, sd_expr_sym(ctx, "g"))};
    sd_model_set_gravity(m1, g);
    sd_model_set_gravity(m2, g);
    d1 = sd_model_derive(m1, NULL);
    d2 = sd_model_derive(m2, NULL);
    CHECK(d1 && d2);
    if (d1 && d2) CHECK(sd_expr_equal(ctx, d1->tau[0], d2->tau[0]) == 1);
    /* theta must be 0 for a revolute DH joint */
    CHECK_EQ_INT(sd_model_add_dh_frame(m1, "l2", f1, SD_DH_STANDARD, 0, a, al, dd, a, NULL), -1);
    sd_ctx_clear_error(ctx);
    sd_dynamics_free(d1);
    sd_dynamics_free(d2);
    sd_model_free(m1);
    sd_model_free(m2);
    sd_ctx_free(ctx);
}

/* Kinetic terms that are not quadratic forms in qd are rejected at derive. */
TEST(api_kinetic_not_quadratic)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_new(ctx, "t");
    sd_model_add_coord(m, "x", SD_PRISMATIC);
    sd_model_add_kinetic(m, P(ctx, "x_dot^2 + x_dot"));
    CHECK(sd_model_derive(m, NULL) == NULL);
    CHECK(strstr(sd_ctx_errmsg(ctx), "quadratic") != NULL);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* Coulomb friction: D = fc*sign(qd); actuation flags; compact forms. */
TEST(api_coulomb_actuated_compact)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    static const char text[] = "coord x prismatic\ncoord y prismatic\nparam m Fc b\n"
                               "point p mass m at x, y, 0\nfriction x coulomb Fc viscous b\n"
                               "actuated y\n";
    sd_model *m = sd_model_read(ctx, "t.sdm", text, strlen(text));
    sd_derive_opts o = {1, 1};
    sd_dynamics *d = m ? sd_model_derive(m, &o) : NULL;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d) {
        CHECK(sd_expr_equal(ctx, d->D[0], P(ctx, "Fc*sign(x_dot) + b*x_dot")) == 1);
        CHECK(sd_expr_is_zero(d->D[1]));
        CHECK(d->M_compact && d->M_compact[0] && d->tau_compact && d->tau_compact[1]);
        if (d->tau_compact) CHECK(sd_expr_equal(ctx, d->tau_compact[1], d->tau[1]) == 1);
    }
    CHECK_EQ_INT(sd_model_is_actuated(m, 0), 0);
    CHECK_EQ_INT(sd_model_is_actuated(m, 1), 1);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* The emitted form is evaluated without cancellation (issue 11, item 6):
 * the spherical pendulum's M22 = l^2 m sin(theta)^2 came out as
 * l^2 m - l^2 m cos(theta)^2, 2.7e-9 relative error at theta = 1e-4 and 0
 * below 1e-8.  M22, its compact form, T and tau2 near rest and at pi/2,
 * against the closed forms, within 1e-14 relative. */
TEST(no_cancellation_spherical_pendulum)
{
    static const char text[] = "coord theta phi\nparam m l g\ngravity 0, 0, -g\n"
                               "point bob mass m at l*sin(theta)*cos(phi), l*sin(theta)*sin(phi), "
                               "-l*cos(theta)\n";
    static const double th[] = {1e-4, 1e-6, 1e-9, -3e-9, 1.5707963267948966, 3.14159265358979};
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "sph.sdm", text, strlen(text));
    sd_derive_opts o = {1, 1};
    sd_dynamics *d = m ? sd_model_derive(m, &o) : NULL;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    for (size_t k = 0; d && k < sizeof th / sizeof th[0]; k++) {
        sd_expr *sy[8] = {sd_model_q(m, 0), sd_model_q(m, 1), sd_model_qd(m, 0), sd_model_qd(m, 1),
                          sd_model_qdd(m, 1), sd_model_param(m, 0), sd_model_param(m, 1),
                          sd_model_param(m, 2)};
        double v[8] = {th[k], 0.4, 0.3, 1.7, 0.9, 1.3, 0.8, 9.81}, got = 0;
        double s = sin(th[k]), c = cos(th[k]), ml2 = 1.3 * 0.8 * 0.8;
        double m22 = ml2 * s * s, T = 0.5 * ml2 * (0.3 * 0.3 + 1.7 * 1.7 * s * s);
        double tau2 = ml2 * (0.9 * s * s + 2 * 1.7 * 0.3 * s * c);
        sd_expr *e[4] = {d->M[3], d->M_compact ? d->M_compact[3] : d->M[3], d->T, d->tau[1]};
        double want[4] = {m22, m22, T, tau2};
        for (int i = 0; i < 4; i++) {
            CHECK_EQ_INT(sd_expr_eval(ctx, e[i], 8, sy, v, &got), SD_OK);
            CHECK_MSG(fabs(got - want[i]) <= 1e-14 * fabs(want[i]), "theta %g: entry %d = %.17g, want %.17g",
                      th[k], i, got, want[i]);
        }
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* ---- reader errors with exact positions ---------------------------------- */

static void expect_error(const char *text, size_t len, const char *prefix, const char *part)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "t.sdm", text, len);
    const char *msg = sd_ctx_errmsg(ctx);
    CHECK_MSG(m == NULL, "accepted: %s", text);
    CHECK_MSG(strncmp(msg, prefix, strlen(prefix)) == 0, "'%s' does not start with '%s'", msg,
              prefix);
    CHECK_MSG(strstr(msg, part) != NULL, "'%s' does not contain '%s'", msg, part);
    sd_model_free(m);
    sd_ctx_free(ctx);
}
#define EXPECT_ERROR(text, prefix, part) expect_error(text, strlen(text), prefix, part)

TEST(reader_errors)
{
    EXPECT_ERROR("coord x prismatic\nfoo bar\n", "t.sdm:2:1: error: ", "unknown statement 'foo'");
    EXPECT_ERROR("coord x\npoint p mass m at x, 0, 0\n", "t.sdm:2:14: error: ",
                 "unknown symbol 'm'");
    EXPECT_ERROR("coord x\nparam m\npoint p mass m at x, 0, zz\n", "t.sdm:3:25: error: ",
                 "unknown symbol 'zz'");
    EXPECT_ERROR("coord x\nparam x\n", "t.sdm:2:7: error: ", "duplicate name 'x'");
    EXPECT_ERROR("coord x\nparam m, x_dot\n", "t.sdm:2:10: error: ", "duplicate name 'x_dot'");
    EXPECT_ERROR("coord x\nconst x_ddot = 1\n", "t.sdm:2:7: error: ", "duplicate name");
    EXPECT_ERROR("coord x\ncoord y x\n", "t.sdm:2:9: error: ", "duplicate name 'x'");
    EXPECT_ERROR("coord x\nparam m\npoint p mass m at x, 0\n", "t.sdm:3:19: error: ",
                 "expected 3 components, got 2");
    EXPECT_ERROR("coord x\ngravity 0, 0, 0, 1\n", "t.sdm:2:9: error: ",
                 "expected 3 components, got 4");
    EXPECT_ERROR("coord x\nparam m\npoint p mass m at x, x_dot, 0\n", "t.sdm:3:22: error: ",
                 "velocity 'x_dot'");
    EXPECT_ERROR("coord x\nframe f : transx(x_ddot)\n", "t.sdm:2:18: error: ",
                 "acceleration 'x_ddot'");
    EXPECT_ERROR("coord x\npoint p mass 0 at x, 0, 0\n", "t.sdm:2:14: error: ",
                 "mass must be positive");
    EXPECT_ERROR("coord x\npoint p mass -2 at x, 0, 0\n", "t.sdm:2:14: error: ",
                 "mass must be positive");
    EXPECT_ERROR("coord x\nframe f : rotz(x)\nbody b frame f mass 1 inertia 1,2,0, 3,1,0, 0,0,1\n",
                 "t.sdm:3:31: error: ", "not symmetric");
    EXPECT_ERROR("coord x\nframe f : rotz(x)\nbody b frame f mass 1 inertia 1, 1, 1, 0\n",
                 "t.sdm:3:31: error: ", "expected 3, 6 or 9 components, got 4");
    EXPECT_ERROR("coord x\ngravity 0, 0, -1\ngravity 0, 0, -2\n", "t.sdm:3:1: error: ",
                 "second 'gravity' statement (the first is on line 2)");
    EXPECT_ERROR("coord x\nfriction x viscous -1\n", "t.sdm:2:12: error: ",
                 "negative viscous friction of 'x'");
    EXPECT_ERROR("coord x\nfriction x viscous 1 coulomb -0.5\n", "t.sdm:2:22: error: ",
                 "negative Coulomb friction of 'x'");
    EXPECT_ERROR("", "t.sdm:1:1: error: ", "empty model: no coordinates");
    EXPECT_ERROR("# only a comment\n\nparam m\n", "t.sdm:1:1: error: ",
                 "empty model: no coordinates");
    EXPECT_ERROR("coord x\nframe f parent g : rotz(x)\n", "t.sdm:2:16: error: ",
                 "unknown frame 'g'");
    EXPECT_ERROR("coord x\nframe f : spin(x)\n", "t.sdm:2:11: error: ", "unknown transform");
    EXPECT_ERROR("coord x\nframe f : rotz(x\n", "t.sdm:2:15: error: ", "missing ')'");
    EXPECT_ERROR("coord x\nmotor y inertia 1\n", "t.sdm:2:7: error: ", "unknown coordinate 'y'");
    EXPECT_ERROR("coord x\nparam mass\n", "t.sdm:2:7: error: ", "invalid");
    EXPECT_ERROR("coord x\ndh sideways frame f coord x\n", "t.sdm:2:4: error: ",
                 "expected 'standard' or 'modified'");
    EXPECT_ERROR("coord x\ndh standard frame f coord x b=1\n", "t.sdm:2:29: error: ",
                 "unknown DH parameter 'b'");
    EXPECT_ERROR("coord x\npoint p mass 1 mass 2 at x, 0, 0\n", "t.sdm:2:16: error: ",
                 "duplicate 'mass' clause");
    EXPECT_ERROR("coord x\npoint p at x, 0, 0\n", "t.sdm:2:19: error: ", "missing 'mass'");
    /* syntax errors: positions from sd_parse, mapped to the line */
    EXPECT_ERROR("coord x\nparam m\npoint p mass m at x*, 0, 0\n", "t.sdm:3:21: error: ",
                 "expected an operand");
    EXPECT_ERROR("coord x\nparam m\n  kinetic m*x_dot^^2\n", "t.sdm:3:19: error: ", "unexpected '^'");
    EXPECT_ERROR("coord x\nparam g = x\n", "t.sdm:2:11: error: ", "must be a number");
    /* lines over 64 KiB */
    {
        size_t n = 8 + 70000 + 1, i;
        char *t = malloc(n + 1);
        if (t) {
            memcpy(t, "coord x\n", 8);
            for (i = 8; i < n - 1; i++) t[i] = ' ';
            t[n - 1] = '\n';
            t[n] = '\0';
            expect_error(t, n, "t.sdm:2:65537: error: ", "line longer than 65536 bytes");
            free(t);
        }
    }
    expect_error("coord x\npar\0am m\n", 16, "t.sdm:2:4: error: ", "NUL byte");
    EXPECT_ERROR("coord x # caf\xc3(\n", "t.sdm:1:14: error: ", "invalid UTF-8");
    EXPECT_ERROR("coord x # \xed\xa0\x80 surrogate\n", "t.sdm:1:11: error: ", "invalid UTF-8");
    /* a valid UTF-8 comment is fine */
    {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        const char *t = "coord x prismatic # Länge\nparam m\npoint p mass m at x,0,0\n";
        sd_model *m = sd_model_read(ctx, "t.sdm", t, strlen(t));
        CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* LF, CR and CRLF each end a line (issue 11, item 4): a file with CR-only
 * line ends was read as one line, `coord q\rparam m` declaring the
 * coordinates q, param and m with exit 0.  Positions count every line end. */
TEST(reader_line_ends)
{
    static const char *const ok[] = {"coord q\rparam m\r", "coord q\r\nparam m\r\n",
                                     "coord q\rparam m", "\r\r\ncoord q\n\rparam m\r"};
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_read(ctx, "t.sdm", ok[i], strlen(ok[i]));
        CHECK_MSG(m != NULL, "case %zu: %s", i, sd_ctx_errmsg(ctx));
        if (m) {
            CHECK_EQ_INT(sd_model_ncoords(m), 1);
            CHECK_EQ_INT(sd_model_nparams(m), 1);
        }
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
    EXPECT_ERROR("coord q\rparam m\rfoo bar\r", "t.sdm:3:1: error: ", "unknown statement 'foo'");
    EXPECT_ERROR("coord q\r\nparam q\r\n", "t.sdm:2:7: error: ", "duplicate name 'q'");
    /* CR LF is one line end, LF CR two */
    EXPECT_ERROR("coord q\r\n\n\rparam m\rpoint p mass m at q, 0, zz\r", "t.sdm:5:25: error: ",
                 "unknown symbol 'zz'");
    /* a CR ends a comment too */
    EXPECT_ERROR("coord q # c\rparam q\n", "t.sdm:2:7: error: ", "duplicate name 'q'");
}

TEST(reader_syntax_error_position)
{
    /* positions inside expressions come from sd_parse, mapped to the file */
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    const char *t = "coord x\nparam m\npoint p mass m at x + (1, 0, 0\n";
    sd_model *m = sd_model_read(ctx, "t.sdm", t, strlen(t));
    int line = 0, col = 0;
    CHECK(m == NULL);
    sd_ctx_error_pos(ctx, &line, &col);
    CHECK_EQ_INT(line, 3);
    CHECK_EQ_INT(col, 23);
    CHECK(strncmp(sd_ctx_errmsg(ctx), "t.sdm:3:23: error: unclosed '('", 30) == 0);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(reader_warnings_puma)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = load(ctx, "examples/robots/puma560.sdm");
    sd_dynamics *d;
    size_t i, nw;
    CHECK(m != NULL);
    nw = sd_model_nwarnings(m);
    CHECK_EQ_INT(nw, 3); /* link 1: zero mass and triangle; link 3: triangle */
    for (i = 0; i < nw; i++) CHECK(strncmp(sd_model_warning(m, i), "examples/robots/puma560.sdm:", 28) == 0);
    if (nw >= 3) CHECK(strstr(sd_model_warning(m, 2), ":21:6: warning: ") != NULL);
    d = m ? sd_model_derive(m, NULL) : NULL;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* Foreign files: a UTF-8 byte order mark (columns count after it), the
 * three-entry diagonal inertia, and sd_model_read_into (statements added to
 * an existing model, e.g. a URDF robot). */
TEST(reader_foreign)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    static const char bom[] = "\xEF\xBB\xBF" "model b\ncoord q\nframe f : rotz(q)\n"
                              "body k frame f mass 2 inertia 1, 2, 3\n";
    static const char bom_bad[] = "\xEF\xBB\xBF" "coord q\nfoo\n";
    static const char bom_bad1[] = "\xEF\xBB\xBF  bar\n";
    sd_model *m = sd_model_read(ctx, "t.sdm", bom, strlen(bom));
    sd_dynamics *d;
    int line = 0, col = 0;
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    d = m ? sd_model_derive(m, NULL) : NULL;
    /* the inertia 1, 2, 3 is diag(1, 2, 3): about z (Izz = 3) only */
    CHECK(d && d->n == 1 && sd_expr_is_number(d->M[0]) &&
          sd_expr_number_to_double(d->M[0]) == 3.0);
    sd_dynamics_free(d);
    sd_model_free(m);
    EXPECT_ERROR(bom_bad, "t.sdm:2:1: error: ", "unknown statement 'foo'");
    EXPECT_ERROR(bom_bad1, "t.sdm:1:3: error: ", "unknown statement 'bar'");
    /* a second BOM (or one later in the file) is not skipped */
    EXPECT_ERROR("\xEF\xBB\xBF\xEF\xBB\xBF" "coord q\n", "t.sdm:1:1: error: ", "expected a statement");

    /* read_into: names of the model resolve, errors have positions, the
     * model keeps its name */
#define READ_INTO(m, path, text) sd_model_read_into(m, path, text, strlen(text))
    m = sd_model_read(ctx, "base.sdm", "model base\ncoord q\nframe f : rotz(q)\n", 37);
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    if (m) {
        CHECK(READ_INTO(m, "add.sdm", "body p frame f mass 1 com 1, 0, 0\nmotor q inertia 1/10\n") == SD_OK);
        CHECK(strcmp(sd_model_name(m), "base") == 0);
        d = sd_model_derive(m, NULL);
        /* point mass 1 at radius 1 plus the motor's 1/10 */
        CHECK(d && sd_expr_is_number(d->M[0]) && fabs(sd_expr_number_to_double(d->M[0]) - 1.1) < 1e-15);
        sd_dynamics_free(d);
        CHECK(READ_INTO(m, "add.sdm", "\nmodel other\n") == SD_EPARSE);
        CHECK(strncmp(sd_ctx_errmsg(ctx), "add.sdm:2:1: error: 'model' in a file that adds", 47) == 0);
        sd_ctx_error_pos(ctx, &line, &col);
        CHECK(line == 2 && col == 1);
        sd_ctx_clear_error(ctx);
        CHECK(READ_INTO(m, "add.sdm", "body p2 frame g mass 1\n") != SD_OK);
        CHECK(strstr(sd_ctx_errmsg(ctx), "add.sdm:1:") && strstr(sd_ctx_errmsg(ctx), "'g'"));
        sd_ctx_clear_error(ctx);
        CHECK(sd_model_read_into(m, "missing/none.sdm", NULL, 0) == SD_EIO);
        CHECK(strstr(sd_ctx_errmsg(ctx), "missing/none.sdm:1:1: error: cannot read the file"));
        sd_ctx_clear_error(ctx);
        CHECK(sd_model_read_into(m, "empty.sdm", "", 0) == SD_OK); /* adds nothing */
        CHECK(sd_model_read_into(NULL, "x.sdm", "", 0) == SD_EINVAL);
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* Every statement example of docs/model-format.md, in one model. */
TEST(reader_doc_examples)
{
    static const char text[] =
        "model doc   # the name\n"
        "coord q1 prismatic\n"
        "coord theta1 theta2 revolute\n"
        "coord q q2 q3\n"
        "param m1 m2 a1 a2\n"
        "param g = 9.81, l = 1/2\n"
        "param r J_m J_l m k M F I_m k_r J_l2 B b2 fc2 d1 c2 I2xx I2yy I2zz a3\n"
        "const I = r^2*J_m + J_l\n"
        "gravity 0, 0, -g\n"
        "point bob mass m at l*cos(q), l*sin(q), 0\n"
        "frame link1 : rotz(q1)\n"
        "frame link2 parent link1 : transz(d1) rotx(pi/2) rotz(q2)\n"
        "frame tool parent link2 : rot(0, 0, 1, q3) transx(a3)\n"
        "dh modified frame link2b parent link1 coord q2 a=0 alpha=-pi/2 d=0\n"
        "dh standard frame link3 parent link2 coord q3 d=0.15005 a=0.0203 alpha=-pi/2 offset=pi/2\n"
        "body upper_arm frame link2 mass m2 com c2, 0, 0 inertia I2xx, I2yy, I2zz, 0, 0, 0\n"
        "body plate frame link3 mass 2 inertia 1, 0, 0,  0, 2, 0,  0, 0, 3\n"
        "kinetic 1/2*J_l*theta1_dot^2 + 1/2*J_m*theta2_dot^2\n"
        "potential 1/2*k*(q1 - q2)^2 + M*g*l*(1 - cos(q1))\n"
        "dissipation 1/2*B*(q1_dot - q2_dot)^2\n"
        "friction q viscous F\n"
        "friction q2 viscous b2 coulomb fc2\n"
        "motor q inertia I_m ratio k_r\n"
        "actuated q2\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "doc.sdm", text, strlen(text));
    sd_dynamics *d;
    double v = 0;
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    if (!m) {
        sd_ctx_free(ctx);
        return;
    }
    CHECK_STR(sd_model_name(m), "doc");
    CHECK_EQ_INT(sd_model_ncoords(m), 6);
    CHECK_EQ_INT(sd_model_coord_kind(m, 0), SD_PRISMATIC);
    CHECK_EQ_INT(sd_model_coord_kind(m, 5), SD_REVOLUTE);
    CHECK(sd_model_param_default(m, 4, &v) == 1 && v == 9.81);
    CHECK(sd_model_param_default(m, 5, &v) == 1 && v == 0.5);
    CHECK(sd_model_param_default(m, 0, &v) == 0);
    CHECK(sd_expr_equal(ctx, sd_model_lookup(m, "I", 1), P(ctx, "r^2*J_m + J_l")) == 1);
    CHECK_EQ_INT(sd_model_is_actuated(m, 4), 1);
    CHECK_EQ_INT(sd_model_is_actuated(m, 0), 0);
    CHECK(sd_model_find_frame(m, "tool") == 2);
    d = sd_model_derive(m, NULL);
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* The reader must survive arbitrary bytes: a cheap in-test fuzz. */
TEST(reader_garbage)
{
    static const char *const seeds[] = {
        "coord x\nparam m\npoint p mass m at x, 0, 0\n",
        "coord q1 q2\nframe f : rot(0,0,1,q1) rotz(q2)\nbody b frame f mass 1 inertia 1,1,1,0,0,0\n",
        "dh modified frame l coord q a=1 alpha=pi/2\n"};
    uint64_t s = 7;
    int it;
    for (it = 0; it < 3000; it++) {
        char buf[256];
        const char *sd = seeds[it % 3];
        size_t n = strlen(sd), i, k;
        memcpy(buf, sd, n);
        for (k = 0; k < 4; k++) {
            i = (size_t)(test_rng_next(&s) % n);
            buf[i] = (char)(test_rng_next(&s) >> 56);
        }
        {
            sd_ctx *ctx = sd_ctx_new(NULL, NULL);
            sd_model *m = sd_model_read(ctx, "f.sdm", buf, n);
            if (!m) CHECK(strncmp(sd_ctx_errmsg(ctx), "f.sdm:", 6) == 0);
            sd_model_free(m);
            sd_ctx_free(ctx);
        }
    }
}

/* ---- a 7-joint arm: timing and sizes ------------------------------------ */

TEST(panda_derivation_time)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    clock_t t0 = clock(), t1;
    sd_model *m = load(ctx, "examples/robots/panda.sdm");
    sd_derive_opts o = {1, 0};
    sd_dynamics *d = m ? sd_model_derive(m, &o) : NULL;
    double secs;
    t1 = clock();
    secs = (double)(t1 - t0) / CLOCKS_PER_SEC;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d) {
        printf("panda: derive %.3f s, %zu nodes in context; DAG sizes M %zu, C %zu, G %zu, "
               "tau %zu\n",
               secs, sd_ctx_node_count(ctx), sd_expr_dag_size_n(ctx, 49, d->M),
               sd_expr_dag_size_n(ctx, 49, d->C), sd_expr_dag_size_n(ctx, 7, d->G),
               sd_expr_dag_size_n(ctx, 7, d->tau));
        CHECK(secs < 60.0);
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* The API convention: a zeroed options struct means the defaults, as a NULL
 * one does (simplification used to be off for a zeroed struct). */
TEST(api_zeroed_opts_are_defaults)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = ctx ? load(ctx, "examples/lecture/planar2.sdm") : NULL;
    sd_derive_opts zero, off;
    memset(&zero, 0, sizeof zero);
    memset(&off, 0, sizeof off);
    off.simplify = SD_SIMPLIFY_OFF;
    sd_dynamics *a = m ? sd_model_derive(m, NULL) : NULL;
    sd_dynamics *b = m ? sd_model_derive(m, &zero) : NULL;
    sd_dynamics *c = m ? sd_model_derive(m, &off) : NULL;
    CHECK(a && b && c);
    if (a && b && c) {
        int same = 1, differs = 0;
        for (size_t i = 0; i < a->n * a->n; i++) {
            same &= sd_expr_cmp(a->M[i], b->M[i]) == 0 && sd_expr_cmp(a->C[i], b->C[i]) == 0;
            differs |= sd_expr_cmp(a->M[i], c->M[i]) != 0 || sd_expr_cmp(a->C[i], c->C[i]) != 0;
        }
        /* the composite-rigid-body M is the smallest form of planar2's M
         * with and without simplification: C and G tell them apart */
        for (size_t i = 0; i < a->n; i++) differs |= sd_expr_cmp(a->G[i], c->G[i]) != 0;
        CHECK_MSG(same, "zeroed opts derive differently from NULL opts");
        CHECK_MSG(differs, "SD_SIMPLIFY_OFF gives the simplified M, C and G");
        CHECK(b->M_compact == NULL);
    }
    sd_dynamics_free(a);
    sd_dynamics_free(b);
    sd_dynamics_free(c);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(lecture_cart_spring);
    RUN(lecture_pendulum);
    RUN(lecture_pendulum_motor);
    RUN(lecture_single_link);
    RUN(lecture_elastic_joint);
    RUN(lecture_polar);
    RUN(lecture_slider_pendulum);
    RUN(lecture_planar2);
    RUN(api_names);
    RUN(api_inertia);
    RUN(api_dh_matches_frames);
    RUN(api_kinetic_not_quadratic);
    RUN(api_coulomb_actuated_compact);
    RUN(api_zeroed_opts_are_defaults);
    RUN(reader_errors);
    RUN(reader_line_ends);
    RUN(no_cancellation_spherical_pendulum);
    RUN(reader_syntax_error_position);
    RUN(reader_warnings_puma);
    RUN(reader_doc_examples);
    RUN(reader_foreign);
    RUN(reader_garbage);
    RUN(properties_all_examples);
    RUN(lecture_list_matches_folder);
    RUN(el_residual_symbolic);
    RUN(panda_derivation_time);
    return TEST_REPORT();
}
