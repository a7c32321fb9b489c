/* tests/test_steps.c -- `symdyn latex --steps` (sd_emit_latex_steps,
 * src/codegen/steps.c): every step the document prints equals what the
 * derivation computes, on every lecture example and examples/arm3.sdm:
 *
 *  - the bodies' energies add up to the derivation's T and U, and
 *    sum T_k = 1/2 qd^T M qd;
 *  - per coordinate d/dt dL/dqd_i - dL/dq_i + dR/dqd_i = tau_i and
 *    dL/dqd_i = sum_j M_ij qd_j;
 *  - the Christoffel symbols recombine to C: sum_k c_ijk qd_k = C_ij;
 *  - the document is deterministic, complete with --standalone, and its
 *    equations of motion read back by `symdyn verify` as OK.
 * The golden files (tests/golden/NAME.steps.tex) pin the layout; the
 * latex_fits_steps_* tests compile it with pdflatex. */
#include "codegen/steps.h"
#include "fixture.h"
#include "lagrange/energy_parts.h"

static sd_model *load(sd_ctx *ctx, const char *path)
{
    sd_model *m = sd_model_load(ctx, path);
    CHECK_MSG(m != NULL, "cannot read %s: %s", path, sd_ctx_errmsg(ctx));
    return m;
}

static sd_dynamics *derive(sd_model *m)
{
    sd_derive_opts o;
    memset(&o, 0, sizeof o);
    o.simplify = 1;
    o.compact = 1;
    return m ? sd_model_derive(m, &o) : NULL;
}

static int equal(sd_ctx *ctx, sd_expr *a, sd_expr *b)
{
    return sd_expr_equal(ctx, a, b) == 1;
}

static void check_energies(const char *path, sd_dynamics *d)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, k, i, j;
    sd__energy_parts p;
    sd_expr *T, *U, *quad = sd_expr_int(ctx, 0), **state = calloc(3 * n, sizeof *state);
    size_t budget = SD__COMPACT_WORK_TOTAL;
    CHECK(state != NULL);
    if (!state) return;
    for (i = 0; i < n; i++) state[i] = d->q[i], state[n + i] = d->qd[i], state[2 * n + i] = d->qdd[i];
    CHECK_MSG(sd__model_energy_parts(d->model, &p) == SD_OK, "%s: energy parts", path);
    T = sd_expr_add(ctx, p.T_motors, p.T_terms);
    U = p.U_terms;
    for (k = 0; k < p.n; k++) {
        /* what the document prints is the compact form of each */
        CHECK_MSG(equal(ctx, sd__compact_form(ctx, p.v[k].T, 3 * n, state, &budget), p.v[k].T),
                  "%s: compact T_%zu", path, k + 1);
        T = sd_expr_add(ctx, T, p.v[k].T);
        U = sd_expr_add(ctx, U, p.v[k].U);
    }
    CHECK_MSG(equal(ctx, T, d->T), "%s: sum of T_k is not T", path);
    CHECK_MSG(equal(ctx, U, d->U), "%s: sum of U_k is not U", path);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            quad = sd_expr_add(ctx, quad, sd_expr_mul_n(ctx, 4, (sd_expr *[]){sd_expr_rational(ctx, 1, 2),
                                                                              d->M[i * n + j], d->qd[i], d->qd[j]}));
    CHECK_MSG(equal(ctx, T, quad), "%s: sum of T_k is not 1/2 qd^T M qd", path);
    sd__energy_parts_free(d->model, &p);
    free(state);
}

static void check_lagrange(const char *path, sd_dynamics *d)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, i, j, k;
    sd_expr **state = calloc(3 * n, sizeof *state);
    size_t budget = SD__COMPACT_WORK_TOTAL;
    CHECK(state != NULL);
    if (!state) return;
    for (i = 0; i < n; i++) state[i] = d->q[i], state[n + i] = d->qd[i], state[2 * n + i] = d->qdd[i];
    for (i = 0; i < n; i++) {
        sd_expr *e[4], *mqd = sd_expr_int(ctx, 0);
        CHECK(sd__steps_el_terms(d, i, state, &budget, e) == SD_OK);
        CHECK_MSG(equal(ctx, sd_expr_add(ctx, sd_expr_sub(ctx, e[1], e[2]), e[3]), d->tau[i]),
                  "%s: d/dt dL/dqd - dL/dq + dR/dqd is not tau_%zu", path, i + 1);
        CHECK_MSG(equal(ctx, e[3], d->D[i]), "%s: dR/dqd_%zu is not D", path, i + 1);
        for (j = 0; j < n; j++) mqd = sd_expr_add(ctx, mqd, sd_expr_mul(ctx, d->M[i * n + j], d->qd[j]));
        CHECK_MSG(equal(ctx, e[0], mqd), "%s: dL/dqd_%zu is not (M qd)_%zu", path, i + 1, i + 1);
        for (j = 0; j < n; j++) {
            sd_expr *c = sd_expr_int(ctx, 0);
            for (k = 0; k < n; k++) {
                /* the document prints c_ijk for j <= k and says c_ikj = c_ijk */
                sd_expr *s = sd__christoffel_symbol(ctx, n, d->M, d->q, i, j < k ? j : k, j < k ? k : j);
                c = sd_expr_add(ctx, c, sd_expr_mul(ctx, sd__compact_form(ctx, s, 3 * n, state, &budget), d->qd[k]));
            }
            CHECK_MSG(equal(ctx, c, d->C[i * n + j]), "%s: sum_k c_%zu%zuk qd_k is not C_%zu%zu", path, i + 1,
                      j + 1, i + 1, j + 1);
        }
    }
    free(state);
}

/* The document's equations of motion, read back by sd_verify. */
static void check_document(const char *path, sd_dynamics *d)
{
    sd_ctx *ctx = d->ctx;
    sd_buf a, b;
    sd_verify_opts vo;
    sd_verify_summary sum;
    const char *eqs;
    sd_buf_init(&a, ctx);
    sd_buf_init(&b, ctx);
    CHECK_MSG(sd_emit_latex_steps(d, &(sd_latex_opts){.standalone = 1}, &a) == SD_OK, "%s: %s", path, sd_ctx_errmsg(ctx));
    CHECK(sd_emit_latex_steps(d, &(sd_latex_opts){.standalone = 1}, &b) == SD_OK);
    CHECK_MSG(a.len == b.len && a.data && b.data && memcmp(a.data, b.data, a.len) == 0, "%s: not deterministic",
              path);
    CHECK(a.data && strstr(a.data, "\\documentclass{article}") == a.data);
    CHECK(a.data && strstr(a.data, "\\end{document}\n") != NULL);
    CHECK(a.data && strstr(a.data, "\\frac{d}{dt}") != NULL);
    /* the last align is the equations of motion */
    eqs = NULL;
    if (a.data) {
        const char *p = a.data;
        while ((p = strstr(p, "\\begin{align}")) != NULL) eqs = p++;
    }
    CHECK(eqs != NULL);
    if (eqs) {
        sd_buf rep;
        size_t len = (size_t)(strstr(eqs, "\\end{align}") - eqs) + strlen("\\end{align}");
        memset(&vo, 0, sizeof vo);
        vo.path = "steps.tex";
        sd_buf_init(&rep, ctx);
        CHECK_MSG(sd_verify(d, eqs, len, &vo, &rep, &sum) == SD_OK, "%s: verify: %s", path,
                  sd_ctx_errmsg(ctx));
        CHECK_MSG(sum.wrong == 0 && sum.checked == d->n, "%s: verify of the equations:\n%s", path,
                  rep.data ? rep.data : "");
        sd_buf_free(&rep);
    }
    sd_buf_free(&a);
    sd_buf_free(&b);
}

static void check_model(const char *path)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = load(ctx, path);
    sd_dynamics *d = derive(m);
    CHECK_MSG(d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (d) {
        check_energies(path, d);
        check_lagrange(path, d);
        check_document(path, d);
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(test_steps_lecture_examples)
{
    test_each_lecture_example(check_model);
}

TEST(test_steps_spatial_arm)
{
    check_model("examples/arm3.sdm");
}

/* A body named with LaTeX's special characters prints escaped; a model
 * without gravity has no U rows; the fragment has no preamble. */
TEST(test_steps_fragment)
{
    test_fixture f;
    const char *src = "model odd_name\ncoord x prismatic\nparam m k\n"
                      "point cart_1 mass m at x, 0, 0\npotential 1/2*k*x^2\n";
    CHECK(test_fixture_open(&f, "odd.sdm", src, 1));
    if (f.d) {
        CHECK(sd_emit_latex_steps(f.d, NULL, &f.b) == SD_OK);
        CHECK(f.b.data && strstr(f.b.data, "\\documentclass") == NULL);
        CHECK(f.b.data && strstr(f.b.data, "\\texttt{cart\\_1}") != NULL);
        CHECK(f.b.data && strstr(f.b.data, "odd\\_name") != NULL);
        CHECK(f.b.data && strstr(f.b.data, "U_{\\mathrm{P}}") != NULL);
    }
    CHECK(sd_emit_latex_steps(NULL, NULL, &f.b) == SD_EINVAL);
    test_fixture_close(&f);
}

int main(void)
{
    RUN(test_steps_lecture_examples);
    RUN(test_steps_spatial_arm);
    RUN(test_steps_fragment);
    return TEST_REPORT();
}
