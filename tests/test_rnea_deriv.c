/*
 * tests/test_rnea_deriv.c -- d tau / dq and d tau / dqd of the recursion
 * (src/lagrange/rnea_deriv.c) against the differentiated tau of
 * sd_dynamics_derivatives_new: symbolically equal on the small models
 * (n <= 3) whose every form is exact, equal to 1e-12 (relative to the largest entry) at random states
 * on every example and robot and on seeded generic chains and trees
 * (tests/gen_robot.h: skew axes, prismatic joints split into translations,
 * fixed joints, branching), and d tau / dqd = 0 at qd = 0 without friction.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_robot_each.h"
#include "lagrange/rnea.h"
#include "lagrange/rnea_deriv.h"
#include "model_list.h"
#include "sim/tape.h"
#include "symdyn/symdyn.h"
#include "test.h"

#define MAXN 48
#define TOL 1e-12

static int checked, symbolic;

/* The recursion's entries plus the dissipation's derivatives, as the header
 * offers them (codegen_deriv.c), against the differentiated tau. */
static void check_dynamics(const char *what, sd_model *mod, sd_dynamics *d, uint64_t *seed)
{
    sd_ctx *ctx = sd_model_ctx(mod);
    size_t n = d->n, nn = n * n, np = sd_model_nparams(mod), nin = 3 * n + np, i, trial;
    sd_dynamics_derivatives *dd = sd_dynamics_derivatives_new(d);
    sd_expr **rec = calloc(2 * nn + 1, sizeof *rec), **roots = calloc(4 * nn + 1, sizeof *roots);
    sd_expr **in = calloc(nin + 1, sizeof *in);
    double *x = calloc(nin + 1, sizeof *x), *out = calloc(4 * nn + 1, sizeof *out);
    sd__tape *tape = NULL;
    int frictionless = 1;
    sd_model *lf;
    CHECK_MSG(dd && rec && roots && in && x && out, "%s: %s", what, sd_ctx_errmsg(ctx));
    if (!dd || !rec || !roots || !in || !x || !out) goto done;
    CHECK_MSG(sd__rnea_derivatives(mod, rec, rec + nn) == SD_OK, "%s: %s", what, sd_ctx_errmsg(ctx));
    for (i = 0; i < nn; i++) {
        sd_expr *Dq = d->D ? sd_expr_diff(ctx, d->D[i / n], d->q[i % n]) : NULL;
        sd_expr *Dqd = d->D ? sd_expr_diff(ctx, d->D[i / n], d->qd[i % n]) : NULL;
        roots[i] = Dq ? sd_expr_add(ctx, rec[i], Dq) : rec[i];
        roots[nn + i] = Dqd ? sd_expr_add(ctx, rec[nn + i], Dqd) : rec[nn + i];
        roots[2 * nn + i] = dd->dtau_dq[i];
        roots[3 * nn + i] = dd->dtau_dqd[i];
    }
    for (i = 0; i < n; i++) {
        in[i] = d->q[i], in[n + i] = d->qd[i], in[2 * n + i] = d->qdd[i];
        frictionless &= !d->D || sd_expr_is_zero(d->D[i]);
    }
    for (i = 0; i < np; i++) in[3 * n + i] = sd_model_param(mod, i);
    lf = sd__line_frames(mod);
    /* tau on frames along the axes (line_frames.c) has rounded constants */
    if (n <= 3 && !lf) {
        symbolic++;
        for (i = 0; i < 2 * nn; i++)
            CHECK_MSG(sd_expr_equal(ctx, roots[i], roots[2 * nn + i]) == 1, "%s: d tau / d%s entry %zu", what,
                      i < nn ? "q" : "qd", i % nn);
    }
    sd__line_frames_free(lf);
    tape = sd__tape_new(ctx, nin, in, 4 * nn, roots);
    CHECK_MSG(tape != NULL, "%s: %s", what, sd_ctx_errmsg(ctx));
    for (trial = 0; tape && trial < 8; trial++) {
        double scale = 1;
        for (i = 0; i < nin; i++) x[i] = test_rng_symmetric(seed, 1);
        for (i = 0; i < np; i++)
            if (!sd_model_param_default(mod, i, &x[3 * n + i])) x[3 * n + i] = 0.5 + test_rng_uniform(seed, 0, 1);
        if (trial == 7)
            for (i = 0; i < n; i++) x[n + i] = 0; /* qd = 0 */
        sd__tape_eval(tape, x, out);
        for (i = 0; i < 2 * nn; i++) scale = fmax(scale, fabs(out[2 * nn + i]));
        for (i = 0; i < 2 * nn; i++)
            CHECK_MSG(fabs(out[i] - out[2 * nn + i]) <= TOL * scale, "%s: d tau_%zu / d%s_%zu = %.17g, not %.17g",
                      what, i % nn / n + 1, i < nn ? "q" : "qd", i % n + 1, out[i], out[2 * nn + i]);
        if (trial == 7 && frictionless)
            for (i = 0; i < nn; i++)
                CHECK_MSG(out[nn + i] == 0, "%s: d tau / dqd at qd = 0 is %.3g", what, out[nn + i]);
    }
    checked++;
done:
    sd__tape_free(tape);
    sd_dynamics_derivatives_free(dd);
    free(rec), free(roots), free(in), free(x), free(out);
}

static void check_model(const char *what, sd_model *mod, uint64_t *seed)
{
    /* unsimplified: the recursion does not depend on the form of tau, and
     * the choice among simplified forms is most of the time under ASan */
    sd_derive_opts opts = {SD_SIMPLIFY_OFF, 0};
    sd_dynamics *d;
    if (!mod || !sd__rnea_deriv_applies(mod)) return;
    d = sd_model_derive(mod, &opts);
    CHECK_MSG(d != NULL, "%s: %s", what, sd_ctx_errmsg(sd_model_ctx(mod)));
    if (d && d->n <= MAXN) check_dynamics(what, mod, d, seed);
    sd_dynamics_free(d);
}

TEST(rnea_deriv_every_model)
{
    uint64_t seed = 4242;
    char *names[MODEL_LIST_MAX];
    size_t nm = model_list(names), i;
    checked = symbolic = 0;
    for (i = 0; i < nm; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_load(ctx, names[i]);
        CHECK_MSG(m != NULL, "%s: %s", names[i], sd_ctx_errmsg(ctx));
        check_model(names[i], m, &seed);
        sd_model_free(m);
        sd_ctx_free(ctx);
        free(names[i]);
    }
    /* the robots, and the rigid-body lecture examples */
    CHECK(checked >= 8);
    CHECK(symbolic >= 3);
    printf("rnea_deriv: %d models (%d symbolically)\n", checked, symbolic);
}

static void check_generated(const char *what, sd_model *m, void *seed)
{
    CHECK_MSG(sd__rnea_deriv_applies(m), "%s: the recursion does not apply", what);
    check_model(what, m, seed);
}

TEST(rnea_deriv_generated)
{
    static const gen_robot_spec specs[] = {{22, 4, 0, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED},
                                           {23, 4, 1, GEN_ROBOT_FIXED},
                                           {24, 4, 1, GEN_ROBOT_PRISMATIC}};
    uint64_t seed = 99;
    checked = 0;
    gen_robot_each(specs, sizeof specs / sizeof specs[0], check_generated, &seed);
    CHECK(checked == 3);
}

/* What the recursion does not cover is refused, not approximated. */
TEST(rnea_deriv_refuses)
{
    static const char src[] = "model pt\ncoord x y\nparam m\npoint p mass m at x, y, 0\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "pt.sdm", src, sizeof src - 1);
    sd_expr *v[8];
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    CHECK(m && !sd__rnea_deriv_applies(m));
    CHECK(m && sd__rnea_derivatives(m, v, v + 4) == SD_EINVAL);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(rnea_deriv_every_model);
    RUN(rnea_deriv_generated);
    RUN(rnea_deriv_refuses);
    return TEST_REPORT();
}
