/* tests/test_check.c -- sd_dynamics_check, the self-check of `symdyn check`
 * (issue 11, items 8, 9, 10; issue 12: the check lives in the library).
 *   - singular M is reported (it said OK), and the generated header does
 *     not call M positive definite;
 *   - floating-point models pass (rounding noise failed them), exact models
 *     are still compared exactly, and a real error in a float model fails;
 *   - the models that ran forever or failed finish, with right output;
 *   - NULL rules of the API. */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>

#include "symdyn/symdyn.h"
#include "test.h"

/* Derives text (model format or, starting with '<', URDF) and checks it:
 * 1 passed, 0 failed, -1 error; the report into rep (free()). */
static int check_text(const char *text, char **rep, int max_nodes)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m;
    sd_dynamics *d = NULL;
    sd_buf b;
    int passed = -1;
    *rep = NULL;
    if (!ctx) return -1;
    if (max_nodes) sd_ctx_set_node_budget(ctx, (size_t)max_nodes);
    m = text[0] == '<' ? sd_model_read_urdf(ctx, "t.urdf", text, strlen(text))
                       : sd_model_read(ctx, "t.sdm", text, strlen(text));
    if (m) d = sd_model_derive(m, NULL);
    sd_buf_init(&b, ctx);
    if (d && sd_dynamics_check(d, &passed, &b) != SD_OK) passed = -1;
    if (passed < 0) fprintf(stderr, "check_text: %s\n", sd_ctx_errmsg(ctx));
    *rep = strdup(b.data ? b.data : "");
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return passed;
}

static void expect(const char *text, int want, const char *msg, int max_nodes)
{
    char *rep;
    int got = check_text(text, &rep, max_nodes);
    CHECK_MSG(got == want, "got %d, want %d: %s\n%s", got, want, rep ? rep : "", text);
    if (rep && msg) CHECK_MSG(strstr(rep, msg) != NULL, "no '%s' in: %s", msg, rep);
    free(rep);
}

TEST(singular_mass_matrix)
{
    /* M = [[1, 1], [1, 1]]: singular everywhere, no zero entry */
    expect("coord q r\npoint b mass 1 at q + r, 0, 0\n", 0,
           "M is singular or not positive definite at q = (", 0);
    /* a coordinate no body depends on */
    expect("coord q r\npoint b mass 1 at q, 0, 0\n", 0, "M is singular: M[2,2] = 0", 0);
    /* a right model passes, with the definiteness in the report */
    expect("coord q\nparam m = 2\nparam l = 1\ngravity 0, -9.81, 0\n"
           "point b mass m at l*cos(q), l*sin(q), 0\n",
           1, "M positive definite at 8 sampled states", 0);
}

/* The header said "M(q), symmetric positive definite" of every model. */
TEST(header_does_not_claim_definite)
{
    static const char text[] = "coord q r\npoint b mass 1 at q + r, 0, 0\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "s.sdm", text, sizeof text - 1);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    sd_codegen_opts o = {"s", 0, NULL, 0};
    sd_buf b;
    sd_buf_init(&b, ctx);
    CHECK(d && sd_codegen_c(d, &o, &b) == SD_OK);
    CHECK(b.data && strstr(b.data, "symmetric positive definite") == NULL);
    CHECK(b.data && strstr(b.data, "tests that it is positive definite") != NULL);
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

#define URDF(ax)                                                                                   \
    "<robot name=\"u\"><link name=\"base\"/><link name=\"l1\"><inertial><origin xyz=\"0.1 0.2 "    \
    "0.3\"/><mass value=\"1.5\"/><inertia ixx=\"0.1\" iyy=\"0.2\" izz=\"0.3\" ixy=\"0\" ixz=\"0\" " \
    "iyz=\"0\"/></inertial></link><link name=\"l2\"><inertial><origin xyz=\"0.3 0 0.1\"/><mass "    \
    "value=\"0.7\"/><inertia ixx=\"0.01\" iyy=\"0.02\" izz=\"0.03\" ixy=\"0\" ixz=\"0\" "           \
    "iyz=\"0\"/></inertial></link><joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/>"    \
    "<child link=\"l1\"/><axis xyz=\"" ax "\"/></joint><joint name=\"j2\" type=\"revolute\">"       \
    "<parent link=\"l1\"/><child link=\"l2\"/><origin xyz=\"0.5 0 0\"/><axis xyz=\"" ax            \
    "\"/></joint></robot>"

TEST(float_models_pass)
{
    expect(URDF("0 0.6 0.8"), 1, "floating-point model", 0);
    expect(URDF("-0.70711 0 0.70711"), 1, "floating-point model", 0);
    expect("coord j1\nframe f : rot(0.7071067811865476, 0.7071067811865476, 0, j1)\n"
           "body b frame f mass 1 com 1, 0.5, 0 inertia 1, 2, 3, 0, 0, 0\ngravity 0, 0, -9.81\n",
           1, "floating-point model", 0);
    /* literals of more than 19 digits */
    expect("coord j1\nframe f : rot(0.7071067811865476, 0.7071067811865476, 0, j1) "
           "transx(0.12345678901234567890123)\n"
           "body b frame f mass 1.00000000000000000000001 com 1.0000000000000000000003, 0.5, 0\n"
           "gravity 0, -9.81, 0\n",
           1, NULL, 0);
    /* an exact model is compared exactly: no tolerance mentioned */
    expect("coord q\nframe f : rot(0, 3/5, 4/5, q)\nbody b frame f mass 1 com 1, 0, 0\n"
           "gravity 0, 0, -9.81\n",
           1, "for each, M symmetric", 0);
}

/* The tolerance must not hide a real difference: a derivation is made
 * wrong on purpose (tau[0] + 1e-3*sin(q)) in a float model. */
TEST(float_model_real_error_fails)
{
    static const char text[] = URDF("0 0.6 0.8");
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read_urdf(ctx, "u.urdf", text, sizeof text - 1);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    sd_buf b;
    int passed = 1;
    sd_buf_init(&b, ctx);
    CHECK(d != NULL);
    if (d) {
        d->tau[0] = sd_expr_add(ctx, d->tau[0],
                                sd_expr_mul(ctx, sd_expr_real(ctx, 1e-3), sd_expr_sin(ctx, d->q[0])));
        CHECK(sd_dynamics_check(d, &passed, &b) == SD_OK);
        CHECK(passed == 0);
        CHECK(b.data && strstr(b.data, "el_residual - tau of coordinate j1 is not 0") != NULL);
    }
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* They ran forever (cos^500, at --max-nodes 1000 too) or failed in text
 * ("real constant is not finite"); chains of rigid links took minutes. */
TEST(unbounded_cases_finish)
{
    static const char *const models[] = {
        "coord q r\npoint p mass 1 at q, r, 0\npotential cos(q + r)^500\n",
        "coord q r\npoint p mass 1 at q, r, 0\npotential (1 + q)^999*(1 + r)^999\n",
    };
    size_t k;
    for (k = 0; k < 2; k++) {
        expect(models[k], 1, "Euler-Lagrange residual - tau = 0", 0);
        expect(models[k], 1, "Euler-Lagrange residual - tau = 0", 1000);
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = sd_model_read(ctx, "h.sdm", models[k], strlen(models[k]));
        sd_derive_opts o = {1, 1};
        sd_dynamics *d = m ? sd_model_derive(m, &o) : NULL;
        sd_buf b;
        sd_buf_init(&b, ctx);
        CHECK_MSG(d && sd_emit_text(d, &b) == SD_OK, "%s", sd_ctx_errmsg(ctx));
        CHECK(b.data && strstr(b.data, "tau[2] = r_ddot") != NULL);
        if (k == 1)
            CHECK(b.data && strstr(b.data, "G[1] = 999*(1 + q)^998*(1 + r)^999\n") != NULL);
        sd_buf_free(&b);
        sd_dynamics_free(d);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

TEST(null_rules)
{
    static const char text[] = "coord q\npoint b mass 1 at q, 0, 0\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "n.sdm", text, sizeof text - 1);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    sd_buf b;
    int passed = 7;
    sd_buf_init(&b, ctx);
    CHECK(sd_dynamics_check(NULL, &passed, &b) == SD_EINVAL);
    CHECK(d && sd_dynamics_check(d, NULL, &b) == SD_EINVAL);
    sd_ctx_clear_error(ctx);
    CHECK(d && sd_dynamics_check(d, &passed, NULL) == SD_EINVAL);
    CHECK(passed == 0);
    sd_ctx_clear_error(ctx);
    CHECK(d && sd_dynamics_check(d, &passed, &b) == SD_OK && passed == 1);
    CHECK(b.data && strncmp(b.data, "OK: n: 1 coordinate,", 20) == 0);
    sd_buf_free(&b);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(singular_mass_matrix);
    RUN(header_does_not_claim_definite);
    RUN(float_models_pass);
    RUN(float_model_real_error_fails);
    RUN(unbounded_cases_finish);
    RUN(null_rules);
    return TEST_REPORT();
}
