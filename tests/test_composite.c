/*
 * tests/test_composite.c -- the composite-rigid-body M and the recursive
 * Coriolis matrix (src/lagrange/composite.c) against forms built without
 * them: M = d tau_acc / d qdd and C = 1/2 dV/dqd of the Newton-Euler
 * recursion (rnea.c), and the Christoffel formula applied to that M.
 *
 * Whether derive() chooses them or not, they must be exact: symbolically
 * equal on the lecture examples, equal to 1e-9 on every robot and on seeded
 * generic chains and trees (tests/gen_robot.h), with Mdot - 2C skew,
 * C(q, 0) = 0 and C qd the Newton-Euler velocity terms.
 */
#include <stdint.h>

#include "gen_robot_each.h"
#include "lagrange/rnea.h"
#include "model_list.h"
#include "symdyn/symdyn.h"
#include "test.h"

#define TOL 1e-9

/* The forms to compare, for one model: composite (Mc, Cc) and Newton-Euler
 * (Mr, Cr, V), n x n / n, malloc'd. */
typedef struct forms {
    size_t n;
    sd_expr **Mc, **Cc, **Mr, **Cr, **V, **Mdot, **q, **qd;
} forms;

static void forms_free(forms *f)
{
    free(f->Mc), free(f->Cc), free(f->Mr), free(f->Cr), free(f->V), free(f->Mdot);
    free(f->q), free(f->qd);
}

/* 0 if the composite recursion does not cover m. */
static int forms_build(sd_model *m, int plane, forms *f)
{
    sd_ctx *ctx = sd_model_ctx(m);
    size_t n = sd_model_ncoords(m), i, j, k;
    sd_expr **tacc;
    memset(f, 0, sizeof *f);
    if (!sd__composite_applies(m)) return 0;
    f->n = n;
    f->Mc = calloc(n * n, sizeof *f->Mc), f->Cc = calloc(n * n, sizeof *f->Cc);
    f->Mr = calloc(n * n, sizeof *f->Mr), f->Cr = calloc(n * n, sizeof *f->Cr);
    f->Mdot = calloc(n * n, sizeof *f->Mdot);
    f->V = calloc(n, sizeof *f->V), f->q = calloc(n, sizeof *f->q), f->qd = calloc(n, sizeof *f->qd);
    tacc = calloc(n, sizeof *tacc);
    for (i = 0; i < n; i++) f->q[i] = sd_model_q(m, i), f->qd[i] = sd_model_qd(m, i);
    CHECK(sd__composite_mc(m, plane, f->Mc, f->Cc) == SD_OK);
    CHECK(sd__rnea(m, SD__RNEA_VEL, f->V) == SD_OK);
    CHECK(sd__rnea(m, SD__RNEA_ACC, tacc) == SD_OK);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++) {
            f->Mr[i * n + j] = sd_expr_diff(ctx, tacc[i], sd_model_qdd(m, j));
            f->Cr[i * n + j] = sd_expr_mul(ctx, sd_expr_rational(ctx, 1, 2), sd_expr_diff(ctx, f->V[i], f->qd[j]));
            f->Mdot[i * n + j] = sd_expr_int(ctx, 0);
            for (k = 0; k < n; k++)
                f->Mdot[i * n + j] = sd_expr_add(ctx, f->Mdot[i * n + j],
                                                 sd_expr_mul(ctx, sd_expr_diff(ctx, f->Mc[i * n + j], f->q[k]), f->qd[k]));
        }
    free(tacc);
    CHECK_MSG(sd_ctx_status(ctx) == SD_OK, "%s", sd_ctx_errmsg(ctx));
    return sd_ctx_status(ctx) == SD_OK;
}

/* The Christoffel formula of M. */
static sd_expr *christoffel_entry(sd_ctx *ctx, const forms *f, sd_expr *const *M, size_t i, size_t j)
{
    size_t n = f->n, k;
    sd_expr *c = sd_expr_int(ctx, 0);
    for (k = 0; k < n; k++) {
        sd_expr *g = sd_expr_sub(ctx, sd_expr_add(ctx, sd_expr_diff(ctx, M[i * n + j], f->q[k]),
                                                  sd_expr_diff(ctx, M[i * n + k], f->q[j])),
                                 sd_expr_diff(ctx, M[j * n + k], f->q[i]));
        c = sd_expr_add(ctx, c, sd_expr_mul(ctx, g, f->qd[k]));
    }
    return sd_expr_mul(ctx, sd_expr_rational(ctx, 1, 2), c);
}

/* Symbolically equal on the small models (lecture and examples, n <= 3). */
TEST(composite_symbolic_small_models)
{
    char *names[MODEL_LIST_MAX];
    size_t nm = model_list(names), mi, covered = 0;
    for (mi = 0; mi < nm; mi++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_load(ctx, names[mi]);
        forms f;
        memset(&f, 0, sizeof f);
        if (m && sd_model_ncoords(m) <= 3 && forms_build(m, 0, &f)) {
            size_t n = f.n, i, j;
            covered++;
            printf("symbolic: %s\n", names[mi]);
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) {
                    CHECK_MSG(sd_expr_equal(ctx, f.Mc[i * n + j], f.Mr[i * n + j]) == 1, "%s M[%zu,%zu]",
                              names[mi], i, j);
                    CHECK_MSG(sd_expr_equal(ctx, f.Cc[i * n + j], f.Cr[i * n + j]) == 1, "%s C[%zu,%zu]",
                              names[mi], i, j);
                    CHECK_MSG(sd_expr_equal(ctx, f.Cc[i * n + j], christoffel_entry(ctx, &f, f.Mr, i, j)) == 1,
                              "%s C[%zu,%zu] (Christoffel)", names[mi], i, j);
                }
        }
        forms_free(&f);
        sd_model_free(m);
        sd_ctx_free(ctx);
        free(names[mi]);
    }
    /* most lecture examples are point masses: planar2, arm3, the firmware
     * arm and the cart-pole URDF are rigid bodies on frames */
    CHECK(covered >= 4);
}

static uint64_t rng = 0x2545F4914F6CDD1Dull;

static double scale_of(const double *v, size_t n)
{
    double s = 1;
    size_t i;
    for (i = 0; i < n; i++)
        if (fabs(v[i]) > s) s = fabs(v[i]);
    return s;
}

/* At a few random states: Mc = Mr, Cc = Cr, Cc qd = V, Mdot - 2 Cc skew
 * (Mdot of Mc by the chain rule), and Cc = 0 at qd = 0. */
/* plane: the inertias through axis rotations by spatial.c's plane formulas. */
static void check_numeric_form(const char *what, sd_model *m, int plane)
{
    sd_ctx *ctx = sd_model_ctx(m);
    forms f;
    size_t n, np = sd_model_nparams(m), ns, i, j, nr, st;
    sd_expr **roots, **syms;
    double *vals, *out;
    if (!forms_build(m, plane, &f)) {
        CHECK_MSG(0, "%s: the composite recursion does not apply", what);
        forms_free(&f);
        return;
    }
    n = f.n;
    nr = 5 * n * n + n;
    roots = malloc(nr * sizeof *roots), out = malloc(nr * sizeof *out);
    syms = malloc((2 * n + np) * sizeof *syms), vals = malloc((2 * n + np) * sizeof *vals);
    memcpy(roots, f.Mc, n * n * sizeof *roots);
    memcpy(roots + n * n, f.Mr, n * n * sizeof *roots);
    memcpy(roots + 2 * n * n, f.Cc, n * n * sizeof *roots);
    memcpy(roots + 3 * n * n, f.Cr, n * n * sizeof *roots);
    memcpy(roots + 4 * n * n, f.Mdot, n * n * sizeof *roots);
    memcpy(roots + 5 * n * n, f.V, n * sizeof *roots);
    for (i = 0; i < n; i++) syms[i] = f.q[i], syms[n + i] = f.qd[i];
    ns = 2 * n;
    for (i = 0; i < np; i++)
        if (sd_model_param_default(m, i, &vals[ns])) syms[ns++] = sd_model_param(m, i);
    for (st = 0; st < 4; st++) {
        double *Mc = out, *Mr = out + n * n, *Cc = out + 2 * n * n, *Cr = out + 3 * n * n;
        double *Md = out + 4 * n * n, *V = out + 5 * n * n, sm, sc, worst = 0;
        for (i = 0; i < n; i++) vals[i] = 3 * test_rng_symmetric(&rng, 1), vals[n + i] = st == 3 ? 0 : 2 * test_rng_symmetric(&rng, 1);
        if (sd_expr_eval_n(ctx, nr, roots, ns, syms, vals, out) != SD_OK) {
            CHECK_MSG(0, "%s: %s", what, sd_ctx_errmsg(ctx));
            break;
        }
        sm = scale_of(Mr, n * n);
        sc = scale_of(Cr, n * n);
        for (i = 0; i < n * n; i++) {
            double e = fabs(Mc[i] - Mr[i]) / sm;
            if (fabs(Cc[i] - Cr[i]) / sc > e) e = fabs(Cc[i] - Cr[i]) / sc;
            if (e > worst) worst = e;
            if (st == 3) CHECK_MSG(Cc[i] == 0, "%s: C(q, 0)[%zu] = %g", what, i, Cc[i]);
        }
        for (i = 0; i < n; i++) {
            double cq = 0;
            for (j = 0; j < n; j++) {
                double a = Md[i * n + j] - 2 * Cc[i * n + j], b = Md[j * n + i] - 2 * Cc[j * n + i];
                CHECK_MSG(fabs(a + b) <= TOL * sc * 4, "%s: Mdot - 2C not skew at %zu,%zu: %g", what, i, j,
                          a + b);
                cq += Cc[i * n + j] * vals[n + j];
            }
            CHECK_MSG(fabs(cq - V[i]) <= TOL * scale_of(V, n) * 4, "%s: C qd != V at %zu", what, i);
        }
        CHECK_MSG(worst <= TOL, "%s state %zu: worst relative error %g", what, st, worst);
    }
    free(roots), free(out), free(syms), free(vals);
    forms_free(&f);
}

static void check_numeric(const char *what, sd_model *m)
{
    check_numeric_form(what, m, 0);
    check_numeric_form(what, m, 1);
}

/* The same robot on frames along its joint axes (line_frames.c): its
 * composite M and C and its Newton-Euler tau and G (both forms of rnea.c)
 * equal the model's own to
 * 1e-9 at random states (Mdot - 2C skew, C(q, 0) = 0 and C qd = V follow
 * from the equality with check_numeric's forms). */
static void check_line_frames(const char *what, sd_model *m)
{
    sd_ctx *ctx = sd_model_ctx(m);
    size_t n = sd_model_ncoords(m), nn = n * n, nr = 4 * nn + 6 * n, i, st;
    sd_model *lf = sd__line_frames(m);
    sd_expr **roots, **syms;
    double *vals, *out;
    /* parameters (symbolic lengths or inertias) keep the model's frames */
    CHECK_MSG(lf != NULL || sd_model_nparams(m) > 0, "%s: no line frames (%s)", what, sd_ctx_errmsg(ctx));
    if (!lf) return;
    roots = calloc(nr, sizeof *roots), out = malloc(nr * sizeof *out);
    syms = malloc(3 * n * sizeof *syms), vals = malloc(3 * n * sizeof *vals);
    CHECK(sd__composite_mc(m, 0, roots, roots + nn) == SD_OK);
    /* the plane formulas where every joint rotation is about z */
    CHECK(sd__composite_mc(lf, 1, roots + 2 * nn, roots + 3 * nn) == SD_OK);
    CHECK(sd__rnea(m, SD__RNEA_STATIC | SD__RNEA_VEL | SD__RNEA_ACC, roots + 4 * nn) == SD_OK);
    CHECK(sd__rnea(lf, SD__RNEA_STATIC | SD__RNEA_VEL | SD__RNEA_ACC, roots + 4 * nn + n) == SD_OK);
    CHECK(sd__rnea(m, SD__RNEA_STATIC, roots + 4 * nn + 2 * n) == SD_OK);
    CHECK(sd__rnea(lf, SD__RNEA_STATIC, roots + 4 * nn + 3 * n) == SD_OK);
    CHECK(sd__rnea_moments(lf, SD__RNEA_STATIC | SD__RNEA_VEL | SD__RNEA_ACC, roots + 4 * nn + 4 * n) == SD_OK);
    CHECK(sd__rnea_moments(lf, SD__RNEA_STATIC, roots + 4 * nn + 5 * n) == SD_OK);
    for (i = 0; i < n; i++) syms[i] = sd_model_q(m, i), syms[n + i] = sd_model_qd(m, i), syms[2 * n + i] = sd_model_qdd(m, i);
    for (st = 0; st < 3 && sd_ctx_status(ctx) == SD_OK; st++) {
        double worst = 0, sm, sc, st_, sg;
        for (i = 0; i < 3 * n; i++) vals[i] = 3 * test_rng_symmetric(&rng, 1);
        if (sd_expr_eval_n(ctx, nr, roots, 3 * n, syms, vals, out) != SD_OK) {
            CHECK_MSG(0, "%s: %s", what, sd_ctx_errmsg(ctx));
            break;
        }
        sm = scale_of(out, nn), sc = scale_of(out + nn, nn);
        st_ = scale_of(out + 4 * nn, n), sg = scale_of(out + 4 * nn + 2 * n, n);
        for (i = 0; i < nn; i++) {
            double e = fabs(out[i] - out[2 * nn + i]) / sm, f = fabs(out[nn + i] - out[3 * nn + i]) / sc;
            if (e > worst) worst = e;
            if (f > worst) worst = f;
        }
        for (i = 0; i < n; i++) {
            double e = fabs(out[4 * nn + i] - out[4 * nn + n + i]) / st_;
            double g = fabs(out[4 * nn + 2 * n + i] - out[4 * nn + 3 * n + i]) / sg;
            double em = fabs(out[4 * nn + i] - out[4 * nn + 4 * n + i]) / st_;
            double gm = fabs(out[4 * nn + 2 * n + i] - out[4 * nn + 5 * n + i]) / sg;
            if (e > worst) worst = e;
            if (g > worst) worst = g;
            if (em > worst) worst = em;
            if (gm > worst) worst = gm;
        }
        CHECK_MSG(worst <= TOL, "%s state %zu: line frames differ by %g", what, st, worst);
    }
    free(roots), free(out), free(syms), free(vals);
    sd__line_frames_free(lf);
}

/* The regrouped inertias (sd__regrouped) against the model's own: M and C
 * of both composite forms, tau and G of both Newton-Euler forms (the
 * moments form on the second-moment regrouping), to 1e-12 of
 * each quantity's scale at random states and at rest at q = 0 (where G
 * must not lose its relative accuracy to a cancellation). */
#define REGROUP_TOL 1e-12
static void check_regroup(const char *what, sd_model *m)
{
    sd_ctx *ctx = sd_model_ctx(m);
    size_t n = sd_model_ncoords(m), nn = n * n, nr = 6 * nn + 6 * n, i, k, st;
    unsigned all = SD__RNEA_STATIC | SD__RNEA_VEL | SD__RNEA_ACC;
    sd_model *lf = sd__line_frames(m), *rg, *rgm;
    sd_expr **roots, **syms;
    double *vals, *out;
    CHECK_MSG(lf != NULL || sd_model_nparams(m) > 0, "%s: no line frames (%s)", what, sd_ctx_errmsg(ctx));
    if (!lf) return;
    rg = sd__regrouped(lf, 0), rgm = sd__regrouped(lf, 1);
    CHECK_MSG(rg && rgm, "%s: %s", what, sd_ctx_errmsg(ctx));
    if (!rg || !rgm) {
        sd__line_frames_free(lf);
        return;
    }
    roots = calloc(nr, sizeof *roots), out = malloc(nr * sizeof *out);
    syms = malloc(3 * n * sizeof *syms), vals = malloc(3 * n * sizeof *vals);
    /* M, C: the model's, then the regrouped in both forms; tau, G likewise */
    CHECK(sd__composite_mc(m, 0, roots, roots + nn) == SD_OK);
    CHECK(sd__composite_mc(rg, 0, roots + 2 * nn, roots + 3 * nn) == SD_OK);
    CHECK(sd__composite_mc(rg, 1, roots + 4 * nn, roots + 5 * nn) == SD_OK);
    CHECK(sd__rnea(m, all, roots + 6 * nn) == SD_OK);
    CHECK(sd__rnea(rg, all, roots + 6 * nn + n) == SD_OK);
    CHECK(sd__rnea_moments(rgm, all, roots + 6 * nn + 2 * n) == SD_OK);
    CHECK(sd__rnea(m, SD__RNEA_STATIC, roots + 6 * nn + 3 * n) == SD_OK);
    CHECK(sd__rnea(rg, SD__RNEA_STATIC, roots + 6 * nn + 4 * n) == SD_OK);
    CHECK(sd__rnea_moments(rgm, SD__RNEA_STATIC, roots + 6 * nn + 5 * n) == SD_OK);
    for (i = 0; i < n; i++) syms[i] = sd_model_q(m, i), syms[n + i] = sd_model_qd(m, i), syms[2 * n + i] = sd_model_qdd(m, i);
    for (st = 0; st < 4 && sd_ctx_status(ctx) == SD_OK; st++) {
        double worst = 0;
        for (i = 0; i < 3 * n; i++) vals[i] = st == 3 ? 0 : 3 * test_rng_symmetric(&rng, 1);
        if (sd_expr_eval_n(ctx, nr, roots, 3 * n, syms, vals, out) != SD_OK) {
            CHECK_MSG(0, "%s: %s", what, sd_ctx_errmsg(ctx));
            break;
        }
        for (k = 0; k < 2; k++) { /* M, then C */
            double sc = scale_of(out + k * nn, nn);
            for (i = 0; i < nn; i++) {
                double e = fmax(fabs(out[k * nn + i] - out[(2 + k) * nn + i]), fabs(out[k * nn + i] - out[(4 + k) * nn + i]));
                if (e / sc > worst) worst = e / sc;
            }
        }
        for (k = 0; k < 2; k++) { /* tau, then G: at rest both are G */
            const double *ref = out + 6 * nn + 3 * k * n;
            double sc = scale_of(ref, n);
            for (i = 0; i < n; i++) {
                double e = fmax(fabs(ref[i] - ref[n + i]), fabs(ref[i] - ref[2 * n + i]));
                if (e / sc > worst) worst = e / sc;
            }
        }
        CHECK_MSG(worst <= REGROUP_TOL, "%s state %zu: regrouped inertias differ by %g", what, st, worst);
    }
    free(roots), free(out), free(syms), free(vals);
    sd__line_frames_free(lf);
}

/* A balanced arm in the vertical plane: every link's centre of mass is
 * placed so that its first moment cancels its children's masses times its
 * length (3 (-0.2) + 2 0.3, 1.5 (-0.1) + 0.5 0.3: decimals that no double
 * holds, so that the sums do not cancel bit for bit), and the last joint
 * comes through a right-angle rpy.  Its G is 0
 * at every q; the regrouped first moments must be the design's exact
 * zeros, not the long double noise of the sums, so that their G is the
 * symbolic 0 and the derivation's G (the cheapest form) is 0 too. */
static const char *const balanced_urdf =
    "<robot name=\"balanced\">"
    "<link name=\"base\"/>"
    "<link name=\"l1\"><inertial><origin xyz=\"-0.2 0 0\"/><mass value=\"3\"/>"
    "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.03\"/></inertial></link>"
    "<link name=\"l2\"><inertial><origin xyz=\"-0.1 0 0\"/><mass value=\"1.5\"/>"
    "<inertia ixx=\"0.004\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\" iyz=\"0\" izz=\"0.006\"/></inertial></link>"
    "<link name=\"l3\"><inertial><origin xyz=\"0 0 0\"/><mass value=\"0.5\"/>"
    "<inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.003\"/></inertial></link>"
    "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/>"
    "<origin xyz=\"0 0 0.5\"/><axis xyz=\"0 1 0\"/></joint>"
    "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
    "<origin xyz=\"0.3 0 0\"/><axis xyz=\"0 1 0\"/></joint>"
    "<joint name=\"j3\" type=\"revolute\"><parent link=\"l2\"/><child link=\"l3\"/>"
    "<origin xyz=\"0.3 0 0\" rpy=\"0 0 1.5707963267949\"/><axis xyz=\"1 0 0\"/></joint>"
    "</robot>";

TEST(composite_regroup_exact_zeros)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read_urdf(ctx, "balanced.urdf", balanced_urdf, strlen(balanced_urdf));
    sd_model *lf = m ? sd__line_frames(m) : NULL;
    sd_model *rg = sd__regrouped(lf, 0), *rgm = sd__regrouped(lf, 1);
    sd_expr *G[3], *Gm[3];
    sd_dynamics *d;
    size_t i;
    CHECK_MSG(rg && rgm, "%s", sd_ctx_errmsg(ctx));
    if (rg && rgm) {
        CHECK(sd__rnea(rg, SD__RNEA_STATIC, G) == SD_OK);
        CHECK(sd__rnea_moments(rgm, SD__RNEA_STATIC, Gm) == SD_OK);
        for (i = 0; i < 3 && sd_ctx_status(ctx) == SD_OK; i++) {
            CHECK_MSG(sd_expr_is_zero(G[i]), "regrouped G[%zu] is not the exact 0", i);
            CHECK_MSG(sd_expr_is_zero(Gm[i]), "regrouped moments G[%zu] is not the exact 0", i);
        }
    }
    sd__line_frames_free(lf);
    d = m ? sd_model_derive(m, NULL) : NULL;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    for (i = 0; d && i < 3; i++) CHECK_MSG(sd_expr_is_zero(d->G[i]), "derived G[%zu] is not the exact 0", i);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* The regrouped G and tau near the rest points of the real robots (q = 0,
 * each q_i = pi, all at pi; offsets of 1e-4 and 1e-8, qd and qdd of the
 * offset's size), where G is of the offset's size: against the model's own
 * Newton-Euler G and tau to 1e-12 of the largest entry (no floor of 1:
 * what is measured is the relative accuracy of a small torque).  A
 * regrouped first moment that should be 0 and holds rounding noise is an
 * absolute error that no small offset scales down. */
static void check_regroup_rest(const char *what, sd_model *m)
{
    sd_ctx *ctx = sd_model_ctx(m);
    size_t n = sd_model_ncoords(m), nr = 6 * n, i, k, base, dl;
    unsigned all = SD__RNEA_STATIC | SD__RNEA_VEL | SD__RNEA_ACC;
    sd_model *lf = sd__line_frames(m), *rg = sd__regrouped(lf, 0), *rgm = sd__regrouped(lf, 1);
    sd_expr **roots = calloc(nr, sizeof *roots), **syms = malloc(3 * n * sizeof *syms);
    double *vals = malloc(3 * n * sizeof *vals), *out = malloc(nr * sizeof *out);
    static const double deltas[] = {1e-4, 1e-8};
    CHECK_MSG(rg && rgm, "%s: %s", what, sd_ctx_errmsg(ctx));
    if (rg && rgm) {
        CHECK(sd__rnea(m, SD__RNEA_STATIC, roots) == SD_OK);
        CHECK(sd__rnea(rg, SD__RNEA_STATIC, roots + n) == SD_OK);
        CHECK(sd__rnea_moments(rgm, SD__RNEA_STATIC, roots + 2 * n) == SD_OK);
        CHECK(sd__rnea(m, all, roots + 3 * n) == SD_OK);
        CHECK(sd__rnea(rg, all, roots + 4 * n) == SD_OK);
        CHECK(sd__rnea_moments(rgm, all, roots + 5 * n) == SD_OK);
    }
    for (i = 0; i < n; i++) syms[i] = sd_model_q(m, i), syms[n + i] = sd_model_qd(m, i), syms[2 * n + i] = sd_model_qdd(m, i);
    for (base = 0; base < n + 2 && rg && rgm && sd_ctx_status(ctx) == SD_OK; base++)
        for (dl = 0; dl < 2; dl++) {
            double worst = 0, dt = deltas[dl];
            for (i = 0; i < n; i++) {
                double at_pi = base == n + 1 || (base >= 1 && i == base - 1) ? 3.14159265358979323846 : 0;
                vals[i] = at_pi + dt * (i % 2 ? -1 : 1) * (1 + 0.1 * (double)i);
                vals[n + i] = dt * (i % 3 ? 1 : -1), vals[2 * n + i] = dt * (i % 2 ? 1 : -1);
            }
            if (sd_expr_eval_n(ctx, nr, roots, 3 * n, syms, vals, out) != SD_OK) {
                CHECK_MSG(0, "%s: %s", what, sd_ctx_errmsg(ctx));
                break;
            }
            for (k = 0; k < 2; k++) { /* G, then tau */
                const double *ref = out + 3 * k * n;
                double sc = 0;
                for (i = 0; i < n; i++) sc = fmax(sc, fabs(ref[i]));
                for (i = 0; i < n && sc > 0; i++) {
                    double e = fmax(fabs(ref[i] - ref[n + i]), fabs(ref[i] - ref[2 * n + i])) / sc;
                    if (e > worst) worst = e;
                }
            }
            CHECK_MSG(worst <= REGROUP_TOL, "%s at rest %zu, delta %g: regrouped G or tau off by %g relative", what, base,
                      dt, worst);
        }
    free(roots), free(out), free(syms), free(vals);
    sd__line_frames_free(lf);
}

/* check(file, m) for each robot file, each in a fresh context */
static void each_robot_file(const char *const *files, size_t n, void (*check)(const char *, sd_model *))
{
    size_t k;
    for (k = 0; k < n; k++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_load(ctx, files[k]);
        /* shared/ is beside the checkout, not in it: absent in some builds */
        if (m) check(files[k], m);
        else CHECK_MSG(strncmp(files[k], "../", 3) == 0, "%s: %s", files[k], sd_ctx_errmsg(ctx));
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

TEST(composite_regroup_at_rest)
{
    static const char *const files[] = {"examples/robots/kuka_iiwa.urdf", "examples/robots/panda.urdf",
                                        "examples/robots/puma560.sdm", "../shared/robots/ur5.urdf",
                                        "../shared/robots/unitree_z1.urdf"};
    each_robot_file(files, sizeof files / sizeof files[0], check_regroup_rest);
}

static void check_regroup_generated(const char *what, sd_model *m, void *arg)
{
    (void)arg;
    check_regroup(what, m);
}

/* Revolute chains (all masses regrouped to the base), prismatic joints
 * (skew ones are three translations: no regrouping through them), fixed
 * joints, trees. */
TEST(composite_regroup_generated)
{
    static const gen_robot_spec specs[] = {{1, 7, 0, 0}, {2, 7, 0, 0}, {3, 7, 0, 0}, {4, 7, 0, 0},
                                           {5, 7, 0, 0}, {6, 7, 0, 0}, {12, 7, 0, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED},
                                           {13, 9, 1, GEN_ROBOT_FIXED}, {14, 8, 1, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED},
                                           {15, 6, 0, GEN_ROBOT_PRISMATIC}};
    gen_robot_each(specs, sizeof specs / sizeof specs[0], check_regroup_generated, NULL);
}

static void check_numeric_forms(const char *what, sd_model *m)
{
    check_numeric(what, m);
    check_line_frames(what, m);
    check_regroup(what, m);
}

TEST(composite_numeric_robots)
{
    static const char *const files[] = {"examples/robots/puma560.sdm", "examples/robots/puma560_symbolic.sdm",
                                        "examples/robots/panda.sdm",   "examples/robots/panda.urdf",
                                        "examples/robots/kuka_iiwa.urdf", "examples/robots/pendulum5.urdf",
                                        "examples/robots/cartpole.urdf", "../shared/robots/ur5.urdf",
                                        "../shared/robots/unitree_z1.urdf"};
    each_robot_file(files, sizeof files / sizeof files[0], check_numeric_forms);
}

static void check_generated(const char *what, sd_model *m, void *arg)
{
    (void)arg;
    check_numeric(what, m);
    check_line_frames(what, m);
}

/* Generic geometry as CAD exports it: skew axes (prismatic ones become
 * three translations of one coordinate), rpy everywhere, fixed joints,
 * branching trees. */
TEST(composite_numeric_generated)
{
    static const gen_robot_spec specs[] = {{1, 7, 0, 0},
                                           {11, 7, 0, 0},
                                           {12, 7, 0, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED},
                                           {13, 9, 1, GEN_ROBOT_FIXED},
                                           {14, 8, 1, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED}};
    gen_robot_each(specs, sizeof specs / sizeof specs[0], check_generated, NULL);
}

/* sd__composite_mc_planes (derive's one pass for both planes, M with C)
 * gives node for node what the single-plane calls give, M alone included. */
static void check_planes_one(const char *what, sd_model *m)
{
    size_t n = sd_model_ncoords(m), nn = n * n, i;
    int plane;
    sd_expr **both = calloc(4 * nn, sizeof *both), **one = calloc(3 * nn, sizeof *one);
    CHECK(sd__composite_mc_planes(m, both, both + 2 * nn) == SD_OK);
    for (plane = 0; plane < 2; plane++) {
        CHECK(sd__composite_mc(m, plane, one, one + nn) == SD_OK);
        CHECK(sd__composite_mc(m, plane, one + 2 * nn, NULL) == SD_OK);
        for (i = 0; i < nn; i++) {
            CHECK_MSG(both[plane * nn + i] == one[i] && one[2 * nn + i] == one[i], "%s: M plane %d entry %zu",
                      what, plane, i);
            CHECK_MSG(both[(2 + plane) * nn + i] == one[nn + i], "%s: C plane %d entry %zu", what, plane, i);
        }
    }
    free(both), free(one);
}

static void check_planes(const char *what, sd_model *m)
{
    sd_model *lf = sd__line_frames(m);
    if (!sd__composite_applies(m)) return;
    check_planes_one(what, m);
    if (lf) check_planes_one(what, lf);
    if (lf && sd__regrouped(lf, 0)) check_planes_one(what, sd__regrouped(lf, 0));
    sd__line_frames_free(lf);
}

static void check_planes_generated(const char *what, sd_model *m, void *arg)
{
    (void)arg;
    check_planes(what, m);
}

TEST(composite_planes_shared)
{
    static const char *const files[] = {"examples/lecture/planar2.sdm", "examples/arm3.sdm", "examples/robots/puma560_symbolic.sdm",
                                        "examples/robots/kuka_iiwa.urdf", "examples/robots/cartpole.urdf"};
    /* generic geometry: the plane formulas apply at few nodes */
    static const gen_robot_spec specs[] = {{1, 7, 0, 0}, {13, 9, 1, GEN_ROBOT_FIXED}};
    each_robot_file(files, sizeof files / sizeof files[0], check_planes);
    gen_robot_each(specs, sizeof specs / sizeof specs[0], check_planes_generated, NULL);
}

/* Symbolic lengths and inertias: the recursions keep the model's frames. */
TEST(composite_line_frames_symbolic)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, "examples/robots/puma560_symbolic.sdm");
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    if (m) CHECK(sd__line_frames(m) == NULL && sd_ctx_status(ctx) == SD_OK);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* A coordinate that drives two transforms, one of them scaled (mimic-like
 * couplings), symbolically; what the recursion does not cover (amounts not
 * linear in one coordinate, point masses, extra kinetic terms) keeps the
 * Lagrangian path. */
static const char coupled[] =
    "model coupled\n"
    "coord a b revolute\n"
    "param m1 m2 l g\n"
    "gravity 0, -g, 0\n"
    "frame f1 parent world : rotz(2*a + 1) transx(l)\n"
    "frame f2 parent f1 : roty(b) transx(l) rotx(-a)\n"
    "body b1 frame f1 mass m1\n"
    "body b2 frame f2 mass m2 com l, 1/3, 0 inertia 1, 2, 3, 1/5, 0, 1/7\n";

TEST(composite_coupled_coordinates)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "coupled.sdm", coupled, sizeof coupled - 1);
    forms f;
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    if (m && forms_build(m, 0, &f)) {
        size_t n = f.n, i;
        for (i = 0; i < n * n; i++) {
            CHECK_MSG(sd_expr_equal(ctx, f.Mc[i], f.Mr[i]) == 1, "M entry %zu", i);
            CHECK_MSG(sd_expr_equal(ctx, f.Cc[i], f.Cr[i]) == 1, "C entry %zu", i);
        }
        forms_free(&f);
    } else {
        CHECK_MSG(0, "the composite recursion should cover the coupled model");
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(composite_not_applicable)
{
    static const char *const texts[] = {
        "model nl\ncoord a b revolute\nframe f parent world : rotz(a*b)\nbody x frame f mass 1 com 1, 0, 0\n",
        "model nl2\ncoord a revolute\nframe f parent world : transx(sin(a))\nbody x frame f mass 1\n"};
    const char *const files[] = {"examples/lecture/pendulum.sdm", "examples/lecture/elastic_joint.sdm"};
    size_t k;
    for (k = 0; k < 4; k++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = k < 2 ? sd_model_read(ctx, "t.sdm", texts[k], strlen(texts[k])) : sd_model_load(ctx, files[k - 2]);
        CHECK_MSG(m != NULL, "model %zu: %s", k, sd_ctx_errmsg(ctx));
        if (m) CHECK_MSG(!sd__composite_applies(m), "model %zu", k);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

int main(void)
{
    RUN(composite_symbolic_small_models);
    RUN(composite_numeric_robots);
    RUN(composite_numeric_generated);
    RUN(composite_regroup_generated);
    RUN(composite_regroup_exact_zeros);
    RUN(composite_regroup_at_rest);
    RUN(composite_planes_shared);
    RUN(composite_line_frames_symbolic);
    RUN(composite_coupled_coordinates);
    RUN(composite_not_applicable);
    return TEST_REPORT();
}
