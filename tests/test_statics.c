/*
 * tests/test_statics.c -- G from the subtrees' masses and first moments
 * (src/lagrange/statics.c) against the derivation's G and the static part
 * of the Newton-Euler recursion: symbolically equal on the lecture
 * examples, equal to 1e-12 of max |G| at random states on the robots and
 * on seeded generic chains and trees (revolute, prismatic, fixed joints),
 * on their own frames and on the line frames, and exactly zero where the
 * model's G is (a joint axis along gravity).
 */
#include <math.h>
#include <stdint.h>

#include "fixture.h"
#include "gen_robot_each.h"
#include "lagrange/rnea.h"
#include "model_list.h"
#include "symdyn/symdyn.h"
#include "test.h"

#define TOL 1e-12

static uint64_t rng = 0x9E3779B97F4A7C15ull;

/* Every example (point masses, springs, symbolic parameters): the statics
 * are the derivation's G, term for term after simplification. */
static void check_symbolic(const char *name, sd_model *m, void *arg)
{
    sd_ctx *ctx = sd_model_ctx(m);
    if (!m) return;
    size_t n = sd_model_ncoords(m), i;
    sd_dynamics *d = n <= 3 ? sd_model_derive(m, NULL) : NULL;
    sd_expr **g = calloc(n ? n : 1, sizeof *g);
    if (d) {
        CHECK_MSG(sd__statics(m, g) == SD_OK, "%s: %s", name, sd_ctx_errmsg(ctx));
        for (i = 0; i < n && g[i]; i++) CHECK_MSG(sd_expr_equal(ctx, g[i], d->G[i]) == 1, "%s G[%zu]", name, i);
        ++*(size_t *)arg;
    }
    free(g);
    sd_dynamics_free(d);
}

TEST(statics_symbolic_examples)
{
    size_t covered = 0;
    model_list_each(check_symbolic, &covered);
    CHECK(covered >= 10);
}

/* A coordinate driving two transforms, one scaled, a prismatic joint, a
 * point mass and a spring: every path of the statics, symbolically. */
static const char coupled[] =
    "model coupled\ncoord a revolute\ncoord b prismatic\nparam m1 m2 mp k l g\ngravity 0, -g, -g/3\n"
    "frame f1 parent world : rotz(2*a + 1) transx(l)\nframe f2 parent f1 : transz(b) roty(a - b) transx(l) rotx(-a)\n"
    "body b1 frame f1 mass m1 com l/2, 0, 1/5\nbody b2 frame f2 mass m2 com l, 1/3, 0 inertia 1, 2, 3, 1/5, 0, 1/7\n"
    "point p mass mp at l*cos(a), b, 0\npotential 1/2*k*b^2\n";

TEST(statics_coupled_coordinates)
{
    test_fixture f;
    CHECK(test_fixture_open(&f, "coupled.sdm", coupled, 0));
    if (f.m) check_symbolic("coupled.sdm", f.m, &(size_t){0});
    test_fixture_close(&f);
}

static double scale_of(const double *v, size_t n)
{
    double s = 0;
    size_t i;
    for (i = 0; i < n; i++)
        if (fabs(v[i]) > s) s = fabs(v[i]);
    return s > 0 ? s : 1;
}

/* The statics of m and of its line frames against the static Newton-Euler
 * G of m, at random q and near rest at q = 0 (where an upright arm's G is
 * small and a rounded constant would show). */
static void check_numeric(const char *what, sd_model *m, void *arg)
{
    sd_ctx *ctx = sd_model_ctx(m);
    size_t n = sd_model_ncoords(m), np = sd_model_nparams(m), ns = n, i, st, nr = 3 * n;
    sd_model *lf = sd__line_frames(m);
    sd_expr **roots = calloc(nr, sizeof *roots), **syms = malloc((n + np) * sizeof *syms);
    double *vals = malloc((n + np) * sizeof *vals), *out = malloc(nr * sizeof *out);
    (void)arg;
    CHECK(sd__rnea(m, SD__RNEA_STATIC, roots) == SD_OK);
    CHECK(sd__statics(m, roots + n) == SD_OK);
    if (lf) CHECK(sd__statics(lf, roots + 2 * n) == SD_OK);
    else memcpy(roots + 2 * n, roots + n, n * sizeof *roots);
    for (i = 0; i < n; i++) {
        syms[i] = sd_model_q(m, i);
        /* G_i of a joint whose axis and subtree are along gravity is 0 */
        if (sd_expr_is_zero(roots[i])) CHECK_MSG(sd_expr_is_zero(roots[n + i]), "%s: G[%zu] not 0", what, i);
    }
    for (i = 0; i < np; i++)
        if (sd_model_param_default(m, i, &vals[ns])) syms[ns++] = sd_model_param(m, i);
    for (st = 0; st < 4 && sd_ctx_status(ctx) == SD_OK; st++) {
        double s, worst = 0;
        for (i = 0; i < n; i++) vals[i] = st == 0 ? 1e-3 * test_rng_symmetric(&rng, 1) : 3 * test_rng_symmetric(&rng, 1);
        if (sd_expr_eval_n(ctx, nr, roots, ns, syms, vals, out) != SD_OK) {
            CHECK_MSG(0, "%s: %s", what, sd_ctx_errmsg(ctx));
            break;
        }
        s = scale_of(out, n);
        for (i = 0; i < n; i++) {
            double e = fabs(out[n + i] - out[i]) / s, f = fabs(out[2 * n + i] - out[i]) / s;
            if (e > worst) worst = e;
            if (f > worst) worst = f;
        }
        CHECK_MSG(worst <= TOL, "%s state %zu: statics differ by %g of max |G|", what, st, worst);
    }
    free(roots), free(syms), free(vals), free(out);
    sd__line_frames_free(lf);
}

TEST(statics_numeric_robots)
{
    static const char *const files[] = {"examples/robots/puma560.sdm", "examples/robots/puma560_symbolic.sdm",
                                        "examples/robots/panda.sdm",   "examples/robots/panda.urdf",
                                        "examples/robots/kuka_iiwa.urdf", "examples/robots/pendulum5.urdf",
                                        "examples/robots/cartpole.urdf", "examples/robots/large/humanoid32.urdf",
                                        "../shared/robots/ur5.urdf", "../shared/robots/unitree_z1.urdf"};
    size_t k;
    for (k = 0; k < sizeof files / sizeof files[0]; k++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_load(ctx, files[k]);
        /* shared/ is beside the checkout, not in it: absent in some builds */
        if (m) check_numeric(files[k], m, NULL);
        else CHECK_MSG(strncmp(files[k], "../", 3) == 0, "%s: %s", files[k], sd_ctx_errmsg(ctx));
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* Skew axes, rpy everywhere, prismatic joints (skew ones three
 * translations of one coordinate), fixed joints with massive links, trees. */
TEST(statics_numeric_generated)
{
    static const gen_robot_spec specs[] = {{1, 7, 0, 0},
                                           {7, 7, 0, 0},
                                           {12, 7, 0, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED},
                                           {15, 6, 0, GEN_ROBOT_PRISMATIC},
                                           {13, 9, 1, GEN_ROBOT_FIXED},
                                           {14, 8, 1, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED},
                                           {3, 16, 1, 0}};
    gen_robot_each(specs, sizeof specs / sizeof specs[0], check_numeric, NULL);
}

int main(void)
{
    RUN(statics_symbolic_examples);
    RUN(statics_coupled_coordinates);
    RUN(statics_numeric_robots);
    RUN(statics_numeric_generated);
    return TEST_REPORT();
}
