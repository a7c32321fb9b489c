/* tests/test_textbook.c -- the compact printing form (src/expr/compact.c)
 * in the forms a textbook prints (issue 13): squares of linear forms
 * (1/2 k (q1 - q2)^2), one coefficient in front of a sum (M g l (1 -
 * cos(q))), sin^2 rather than 1 - cos^2, and per entry either multiples of
 * an angle or products of its sine and cosine, never both.  Each printed
 * entry is read back with sd_parse and must equal the derived expression
 * exactly (the normal form of the difference is 0): the listings change
 * their form, never their value. */
#include "expr/workform.h"
#include "fixture.h"

/* The printed text of compact entry e (in f->b, reset). */
static const char *text_of(test_fixture *f, const sd_expr *e)
{
    f->b.len = 0;
    if (f->b.data) f->b.data[0] = '\0';
    CHECK(sd_print_text(e, &f->b) == SD_OK);
    return f->b.data ? f->b.data : "";
}

/* Printed compact == plain, read back from the text. */
static void check_reads_back(test_fixture *f, const char *model, const char *what, const sd_expr *compact,
                             sd_expr *plain)
{
    const char *t;
    sd_expr *back, *diff;
    if (!compact || !plain) return;
    t = text_of(f, compact);
    back = sd_parse(f->ctx, t, strlen(t), NULL);
    CHECK_MSG(back != NULL, "%s %s: the printed text does not parse: %s", model, what, sd_ctx_errmsg(f->ctx));
    if (!back) {
        sd_ctx_clear_error(f->ctx);
        return;
    }
    diff = sd_expr_normal(f->ctx, sd_expr_sub(f->ctx, back, plain));
    CHECK_MSG(diff && sd_expr_is_zero(diff), "%s %s: printed %s is not the derived expression", model, what, t);
}

static void check_model_reads_back(const char *path)
{
    test_fixture f;
    size_t len, n, i;
    char *src = test_read_file(path, &len), what[32];
    CHECK_MSG(src != NULL, "cannot read %s", path);
    if (!src) return;
    if (!test_fixture_open(&f, path, src, 1)) {
        CHECK_MSG(0, "%s does not derive", path);
        free(src);
        test_fixture_close(&f);
        return;
    }
    n = f.d->n;
    check_reads_back(&f, path, "T", f.d->T_compact, f.d->T);
    check_reads_back(&f, path, "U", f.d->U_compact, f.d->U);
    check_reads_back(&f, path, "L", f.d->L_compact, f.d->L);
    for (i = 0; i < n * n; i++) {
        snprintf(what, sizeof what, "M[%zu]", i);
        check_reads_back(&f, path, what, f.d->M_compact[i], f.d->M[i]);
        snprintf(what, sizeof what, "C[%zu]", i);
        check_reads_back(&f, path, what, f.d->C_compact[i], f.d->C[i]);
    }
    for (i = 0; i < n; i++) {
        snprintf(what, sizeof what, "G[%zu]", i);
        check_reads_back(&f, path, what, f.d->G_compact[i], f.d->G[i]);
        snprintf(what, sizeof what, "D[%zu]", i);
        check_reads_back(&f, path, what, f.d->D_compact[i], f.d->D[i]);
        snprintf(what, sizeof what, "tau[%zu]", i);
        check_reads_back(&f, path, what, f.d->tau_compact[i], f.d->tau[i]);
    }
    test_fixture_close(&f);
    free(src);
}

TEST(lecture_examples_read_back)
{
    test_each_lecture_example(check_model_reads_back);
}

/* Models with squares, double angles and products of one angle. */
TEST(other_models_read_back)
{
    static const char *const models[] = {"examples/arm3.sdm", "tests/latex/furuta.sdm", "tests/latex/scara.sdm",
                                         "tests/latex/planar3_friction.sdm",
                                         "tests/numerics/spherical_pendulum.sdm"};
    size_t i;
    for (i = 0; i < sizeof models / sizeof models[0]; i++) check_model_reads_back(models[i]);
}

static void open_file(test_fixture *f, const char *path)
{
    size_t len;
    char *src = test_read_file(path, &len);
    CHECK_MSG(src && test_fixture_open(f, path, src, 1), "%s does not derive", path);
    free(src);
}

/* The lecture's forms (../shared/LECTURE_EXAMPLES.md, examples 4-8). */
TEST(lecture_forms)
{
    test_fixture f;
    open_file(&f, "examples/lecture/elastic_joint.sdm");
    if (f.d) {
        CHECK_STR(text_of(&f, f.d->U_compact), "1/2*k*(q1 - q2)^2 + M*g*l*(1 - cos(q1))");
        CHECK_STR(text_of(&f, f.d->G_compact[0]), "M*g*l*sin(q1) + k*(q1 - q2)");
        CHECK_STR(text_of(&f, f.d->G_compact[1]), "-k*(q1 - q2)");
    }
    test_fixture_close(&f);
    open_file(&f, "examples/lecture/single_link.sdm");
    if (f.d) CHECK_STR(text_of(&f, f.d->U_compact), "M*g*l*(1 - cos(q))");
    test_fixture_close(&f);
    open_file(&f, "examples/lecture/polar.sdm");
    if (f.d) CHECK_STR(text_of(&f, f.d->T_compact), "1/2*m*(q1_dot^2 + q1^2*q2_dot^2)");
    test_fixture_close(&f);
    open_file(&f, "examples/lecture/planar2.sdm");
    if (f.d) {
        /* the square takes its 1/2 m2 a2^2 theta1_dot^2 out of theta1_dot^2's coefficient */
        CHECK_STR(text_of(&f, f.d->T_compact),
                  "1/2*a1^2*theta1_dot^2*(m1 + m2) + a1*a2*m2*theta1_dot*cos(theta2)*(theta1_dot + theta2_dot) + "
                  "1/2*a2^2*m2*(theta1_dot + theta2_dot)^2");
        CHECK_STR(text_of(&f, f.d->C_compact[1]), "-a1*a2*m2*sin(theta2)*(theta1_dot + theta2_dot)");
    }
    test_fixture_close(&f);
}

/* A square with a numeric coefficient only, and one that is not a square. */
TEST(squares)
{
    test_fixture f;
    CHECK(test_fixture_open(&f, "sq",
                            "model sq\ncoord x y prismatic\nparam m\n"
                            "kinetic 1/2*m*(x_dot^2 + y_dot^2)\npotential 3/2*(x - 2*y)^2\n",
                            1));
    if (f.d) CHECK_STR(text_of(&f, f.d->U_compact), "3/2*(x - 2*y)^2");
    test_fixture_close(&f);
    CHECK(test_fixture_open(&f, "nosq",
                            "model nosq\ncoord x y prismatic\nparam m k\n"
                            "kinetic 1/2*m*(x_dot^2 + y_dot^2)\npotential k*(x^2 + x*y + y^2)\n",
                            1));
    if (f.d) CHECK(strstr(text_of(&f, f.d->U_compact), ")^2") == NULL);
    test_fixture_close(&f);
}

/* sin^2 where 1 - cos^2 would print inside a factored sum. */
TEST(sin_squared)
{
    test_fixture f;
    open_file(&f, "tests/numerics/spherical_pendulum.sdm");
    if (f.d) {
        CHECK_STR(text_of(&f, f.d->M_compact[3]), "l^2*m*sin(theta)^2");
        CHECK(strstr(text_of(&f, f.d->tau_compact[1]), "cos(theta)^2") == NULL);
    }
    test_fixture_close(&f);
}

/* Whether s has a product of one angle's sine and cosine (cos(q2)^2,
 * sin(q2)*cos(q2)) and a multiple of it (cos(2*q2 ...)). */
static int mixes(const char *s, const char *q)
{
    char sq[32], sc[32], cs[32], m2[32];
    snprintf(sq, sizeof sq, "cos(%s)^2", q);
    snprintf(sc, sizeof sc, "sin(%s)*cos(%s)", q, q);
    snprintf(cs, sizeof cs, "sin(%s)^2", q);
    snprintf(m2, sizeof m2, "(2*%s", q);
    return (strstr(s, sq) || strstr(s, sc) || strstr(s, cs)) && strstr(s, m2);
}

TEST(one_trig_form_per_entry)
{
    test_fixture f;
    size_t i, n;
    open_file(&f, "examples/arm3.sdm");
    if (f.d) {
        n = f.d->n;
        for (i = 0; i < n * n; i++) {
            CHECK_MSG(!mixes(text_of(&f, f.d->M_compact[i]), "q2"), "M[%zu] = %s", i, f.b.data);
            CHECK_MSG(!mixes(text_of(&f, f.d->C_compact[i]), "q2"), "C[%zu] = %s", i, f.b.data);
        }
        for (i = 0; i < n; i++) CHECK_MSG(!mixes(text_of(&f, f.d->tau_compact[i]), "q2"), "tau[%zu]", i);
        CHECK(!mixes(text_of(&f, f.d->T_compact), "q2"));
    }
    test_fixture_close(&f);
    /* the Furuta pendulum has products only: they stay */
    open_file(&f, "tests/latex/furuta.sdm");
    if (f.d) CHECK(strstr(text_of(&f, f.d->M_compact[0]), "cos(phi)^2") != NULL);
    test_fixture_close(&f);
}

/* Every work budget gives a form back (e itself when it runs out), never
 * NULL without an error: the steps of the symbolic PUMA 560 stopped with
 * "latex: no error" when the budget ran out while collecting. */
static void check_budgets(const char *path, size_t entry)
{
    test_fixture f;
    size_t w, i, n;
    sd_expr *state[16], *e;
    open_file(&f, path);
    if (f.d && f.d->n <= 8) {
        n = f.d->n;
        for (i = 0; i < n; i++) state[i] = f.d->q[i], state[n + i] = f.d->qd[i];
        e = f.d->M[entry];
        for (w = 1; w < 4000; w += 13) {
            size_t work = w;
            sd_expr *r = sd__compact_work(f.ctx, e, 2 * n, state, 0, &work);
            CHECK_MSG(r != NULL && sd_ctx_status(f.ctx) == SD_OK, "%s work %zu: %s", path, w,
                      sd_ctx_errmsg(f.ctx));
            if (!r) break;
        }
    }
    test_fixture_close(&f);
}

TEST(any_work_budget_gives_a_form)
{
    check_budgets("examples/lecture/planar2.sdm", 0);
    check_budgets("examples/arm3.sdm", 0); /* the mixed trig forms: two collections */
}

int main(void)
{
    RUN(lecture_examples_read_back);
    RUN(other_models_read_back);
    RUN(lecture_forms);
    RUN(squares);
    RUN(sin_squared);
    RUN(one_trig_form_per_entry);
    RUN(any_work_budget_gives_a_form);
    return TEST_REPORT();
}
