/* tests/test_api.c -- the API conventions of include/symdyn/expr.h that a
 * caller relies on across the headers: a NULL options pointer, a zeroed
 * struct and the documented defaults give the same bytes; a format no
 * printer knows is SD_EINVAL with a message; sd_system_param reports a bad
 * index through the context instead of a NaN; free functions take NULL; the
 * deprecated sd_simulate is sd_system_simulate under the old order. */
#include "fixture.h"

/* A pendulum with defaults for every parameter, so that a system needs no
 * values; it hangs at q = -pi/2. */
static const char pendulum_src[] = "model pend\n"
                                   "coord q revolute\n"
                                   "param m = 1, l = 0.5, g = 9.81\n"
                                   "gravity 0, -g, 0\n"
                                   "frame link parent world : rotz(q) transx(l)\n"
                                   "body bob frame link mass m\n";

/* 1 if a and b hold the same bytes (and neither failed). */
static int same_bytes(const sd_buf *a, const sd_buf *b)
{
    return !a->failed && !b->failed && a->len == b->len && a->len > 0 &&
           memcmp(a->data, b->data, a->len) == 0;
}

/* The three buffers of the NULL / zeroed / explicit-default comparison. */
typedef struct three {
    sd_buf null, zero, dflt;
} three;

static void three_init(three *t, sd_ctx *ctx)
{
    sd_buf_init(&t->null, ctx);
    sd_buf_init(&t->zero, ctx);
    sd_buf_init(&t->dflt, ctx);
}

static void three_free(three *t)
{
    sd_buf_free(&t->null);
    sd_buf_free(&t->zero);
    sd_buf_free(&t->dflt);
}

TEST(latex_opts_defaults)
{
    test_fixture f;
    sd_latex_opts zero, dflt = {0}, doc = {1};
    three t;
    int steps;
    memset(&zero, 0, sizeof zero);
    CHECK(test_fixture_open(&f, "planar2.sdm", test_planar2_src(), 1));
    if (!f.d) return;
    for (steps = 0; steps < 2; steps++) {
        sd_status (*emit)(const sd_dynamics *, const sd_latex_opts *, sd_buf *) =
            steps ? sd_emit_latex_steps : sd_emit_latex;
        three_init(&t, f.ctx);
        dflt.standalone = 0;
        CHECK_EQ_INT(emit(f.d, NULL, &t.null), SD_OK);
        CHECK_EQ_INT(emit(f.d, &zero, &t.zero), SD_OK);
        CHECK_EQ_INT(emit(f.d, &dflt, &t.dflt), SD_OK);
        CHECK(same_bytes(&t.null, &t.zero));
        CHECK(same_bytes(&t.null, &t.dflt));
        CHECK(strstr(t.null.data, "\\documentclass") == NULL); /* the body alone */
        t.dflt.len = 0;
        CHECK_EQ_INT(emit(f.d, &doc, &t.dflt), SD_OK);
        CHECK(strncmp(t.dflt.data, "\\documentclass", 14) == 0);
        three_free(&t);
    }
    test_fixture_close(&f);
}

/* The three listings that take an sd_print_opts: NULL, zeroed and
 * SD_FORMAT_TEXT are one output, SD_FORMAT_LATEX another, and an unknown
 * format is SD_EINVAL naming the function. */
typedef struct listings {
    const sd_kinematics *k;
    const sd_linearization *lin;
    const sd_base *b;
} listings;

static sd_status emit_listing(const listings *l, int which, const sd_print_opts *o, sd_buf *out)
{
    return which == 0   ? sd_kinematics_emit(l->k, "link", o, out)
           : which == 1 ? sd_linearization_print(l->lin, o, out)
                        : sd_base_emit_beta(l->b, 0, o, out);
}

TEST(print_opts_defaults)
{
    static const char *const who[] = {"sd_kinematics_emit", "sd_linearization_print",
                                      "sd_base_emit_beta"};
    test_fixture f;
    sd_named_value at[] = {{"q", "-pi/2"}};
    sd_lin_opts lo;
    sd_print_opts zero, text = {SD_FORMAT_TEXT}, tex = {SD_FORMAT_LATEX}, bad = {(sd_format)7};
    sd_kinematics *k = NULL;
    sd_linearization *lin = NULL;
    sd_regressor *r = NULL;
    sd_base *b = NULL;
    listings l;
    three t;
    int which;
    memset(&zero, 0, sizeof zero);
    CHECK(test_fixture_open(&f, "pend.sdm", pendulum_src, 0));
    if (!f.d) return;
    memset(&lo, 0, sizeof lo);
    lo.nat = 1, lo.at = at;
    k = sd_model_kinematics(f.m, NULL);
    lin = sd_linearize(f.d, &lo);
    r = sd_model_regressor(f.m, NULL);
    b = r ? sd_regressor_base(r, NULL) : NULL;
    CHECK_MSG(k && lin && b, "%s", sd_ctx_errmsg(f.ctx));
    l.k = k, l.lin = lin, l.b = b;
    for (which = 0; k && lin && b && which < 3; which++) {
        three_init(&t, f.ctx);
        CHECK_EQ_INT(emit_listing(&l, which, NULL, &t.null), SD_OK);
        CHECK_EQ_INT(emit_listing(&l, which, &zero, &t.zero), SD_OK);
        CHECK_EQ_INT(emit_listing(&l, which, &text, &t.dflt), SD_OK);
        CHECK_MSG(same_bytes(&t.null, &t.zero), "%s", who[which]);
        CHECK_MSG(same_bytes(&t.null, &t.dflt), "%s", who[which]);
        t.dflt.len = 0;
        CHECK_EQ_INT(emit_listing(&l, which, &tex, &t.dflt), SD_OK);
        CHECK_MSG(t.dflt.len > 0 && !same_bytes(&t.null, &t.dflt), "%s: LaTeX is not the text",
                  who[which]);
        CHECK_EQ_INT(emit_listing(&l, which, &bad, &t.zero), SD_EINVAL);
        CHECK_EQ_INT(sd_ctx_status(f.ctx), SD_EINVAL);
        CHECK_MSG(strstr(sd_ctx_errmsg(f.ctx), who[which]) != NULL &&
                      strstr(sd_ctx_errmsg(f.ctx), "unknown format 7") != NULL,
                  "%s", sd_ctx_errmsg(f.ctx));
        sd_ctx_clear_error(f.ctx);
        three_free(&t);
    }
    sd_base_free(b);
    sd_regressor_free(r);
    sd_linearization_free(lin);
    sd_kinematics_free(k);
    test_fixture_close(&f);
}

TEST(count_ops_opts_defaults)
{
    test_fixture f;
    sd_codegen_opts zero, fl;
    sd_op_counts a, z, c;
    CHECK(test_fixture_open(&f, "planar2.sdm", test_planar2_src(), 0));
    if (!f.d) return;
    memset(&zero, 0, sizeof zero);
    memset(&fl, 0, sizeof fl);
    fl.use_float = 1;
    CHECK_EQ_INT(sd_codegen_count_ops(f.ctx, f.d->n * f.d->n, f.d->M, NULL, &a), SD_OK);
    CHECK_EQ_INT(sd_codegen_count_ops(f.ctx, f.d->n * f.d->n, f.d->M, &zero, &z), SD_OK);
    CHECK_EQ_INT(sd_codegen_count_ops(f.ctx, f.d->n * f.d->n, f.d->M, &fl, &c), SD_OK);
    CHECK(memcmp(&a, &z, sizeof a) == 0);
    CHECK(a.add + a.mul > 0);
    /* M of the arm has no power beyond the exact literals: float counts the same */
    CHECK(a.add == c.add && a.mul == c.mul && a.div == c.div);
    test_fixture_close(&f);
}

TEST(system_param_status)
{
    test_fixture f;
    sd_system *s;
    double v = 42.0;
    CHECK(test_fixture_open(&f, "pend.sdm", pendulum_src, 0));
    if (!f.d) return;
    s = sd_system_new(f.d, NULL);
    CHECK_MSG(s != NULL, "%s", sd_ctx_errmsg(f.ctx));
    if (!s) goto out;
    CHECK_EQ_INT(sd_system_param(s, 2, &v), SD_OK);
    CHECK_NEAR(v, 9.81, 1e-15);
    v = 42.0;
    CHECK_EQ_INT(sd_system_param(s, 3, &v), SD_EINVAL);
    CHECK(v == 42.0); /* left alone: no NaN to mistake for a value */
    CHECK_EQ_INT(sd_ctx_status(f.ctx), SD_EINVAL);
    CHECK_MSG(strstr(sd_ctx_errmsg(f.ctx), "no parameter 3 (the model has 3)") != NULL, "%s",
              sd_ctx_errmsg(f.ctx));
    sd_ctx_clear_error(f.ctx);
    CHECK_EQ_INT(sd_system_param(s, 0, NULL), SD_EINVAL);
    CHECK_EQ_INT(sd_ctx_status(f.ctx), SD_EINVAL);
    sd_ctx_clear_error(f.ctx);
    CHECK_EQ_INT(sd_system_param(NULL, 0, &v), SD_EINVAL);
    sd_system_free(s);
out:
    test_fixture_close(&f);
}

TEST(free_accepts_null)
{
    /* every free function of the API, as a caller's cleanup path calls
     * them after a failed step */
    sd_identify_result_free(NULL);
    sd_regressor_free(NULL);
    sd_base_free(NULL);
    sd_table_free(NULL);
    sd_kinematics_free(NULL);
    sd_linearization_free(NULL);
    sd_trajectory_free(NULL);
    sd_system_free(NULL);
    sd_dynamics_derivatives_free(NULL);
    sd_dynamics_free(NULL);
    sd_model_free(NULL);
    sd_ctx_free(NULL);
    CHECK(1);
}

/* The old name keeps its callers' results byte for byte. */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#endif
static sd_status old_simulate(sd_system *s, const sd_sim_opts *o, const double *q0,
                              const double *qd0, sd_trajectory **out)
{
    return sd_simulate(s, o, q0, qd0, out);
}
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

TEST(deprecated_simulate_same)
{
    test_fixture f;
    sd_system *s;
    sd_sim_opts o;
    sd_trajectory *a = NULL, *b = NULL;
    sd_buf ca, cb;
    double q0 = 0.3, qd0 = -0.2;
    int method;
    CHECK(test_fixture_open(&f, "pend.sdm", pendulum_src, 0));
    if (!f.d) return;
    s = sd_system_new(f.d, NULL);
    CHECK_MSG(s != NULL, "%s", sd_ctx_errmsg(f.ctx));
    for (method = 0; s && method < 2; method++) {
        memset(&o, 0, sizeof o);
        o.t_end = 0.5;
        o.h = 0.01;
        o.method = method ? SD_SIM_DOPRI5 : SD_SIM_RK4;
        CHECK_EQ_INT(sd_system_simulate(s, &q0, &qd0, &o, &a), SD_OK);
        CHECK_EQ_INT(old_simulate(s, &o, &q0, &qd0, &b), SD_OK);
        sd_buf_init(&ca, f.ctx);
        sd_buf_init(&cb, f.ctx);
        CHECK(a && b && sd_trajectory_csv(a, &ca) == SD_OK && sd_trajectory_csv(b, &cb) == SD_OK);
        CHECK(same_bytes(&ca, &cb));
        sd_buf_free(&ca);
        sd_buf_free(&cb);
        sd_trajectory_free(a);
        sd_trajectory_free(b);
        a = b = NULL;
    }
    /* NULL options are the defaults there too (5 s at 1 ms: 5001 points) */
    if (s) {
        CHECK_EQ_INT(sd_system_simulate(s, NULL, NULL, NULL, &a), SD_OK);
        CHECK(a && a->npoints == 5001);
        sd_trajectory_free(a);
    }
    sd_system_free(s);
    test_fixture_close(&f);
}

int main(void)
{
    RUN(latex_opts_defaults);
    RUN(print_opts_defaults);
    RUN(count_ops_opts_defaults);
    RUN(system_param_status);
    RUN(free_accepts_null);
    RUN(deprecated_simulate_same);
    return TEST_REPORT();
}
