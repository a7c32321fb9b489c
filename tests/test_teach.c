/* tests/test_teach.c -- `symdyn verify` (sd_verify, src/teach/).
 *
 *  - the lecture's equations as printed in the seed lecture (copied into
 *    tests/teach/lecture_*.tex) verify OK, except the misprinted
 *    slider-pendulum equation, where verify names exactly the two wrong terms;
 *  - symdyn's own latex and text output verify OK for every example (round
 *    trip through the printers as they are at test time);
 *  - a catalogue of typical student mistakes, each with its diagnosis;
 *  - the notations people use for the same equation all read the same;
 *  - hostile and malformed input: "path:line:col: error:" with what was
 *    expected, unknown names listed with the model's names, no crash;
 *  - the CLI's exit codes.
 * Run from the repository root (ctest does). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "symdyn/symdyn.h"
#include "test.h"

typedef struct vres {
    sd_status st;
    sd_verify_summary sum;
    char report[16384];
    char err[2048];
    int line, col;
} vres;

/* Verifies hand text against a model file; everything into *r. */
static void verify_text(const char *model, const char *hand, size_t len, vres *r)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = ctx ? sd_model_load(ctx, model) : NULL;
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    sd_verify_opts o;
    sd_buf b;
    memset(r, 0, sizeof *r);
    r->st = SD_EINVAL;
    CHECK_MSG(d != NULL, "cannot derive %s", model);
    if (d) {
        memset(&o, 0, sizeof o);
        o.path = "hand.tex";
        sd_buf_init(&b, ctx);
        r->st = sd_verify(d, hand, len, &o, &b, &r->sum);
        snprintf(r->report, sizeof r->report, "%s", b.data ? b.data : "");
        snprintf(r->err, sizeof r->err, "%s", sd_ctx_errmsg(ctx));
        sd_ctx_error_pos(ctx, &r->line, &r->col);
        sd_buf_free(&b);
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

static void verify_str(const char *model, const char *hand, vres *r)
{
    verify_text(model, hand, strlen(hand), r);
}

#define CHECK_HAS(hay, needle) CHECK_MSG(strstr((hay), (needle)) != NULL, "'%s' not in:\n%s", \
                                         (needle), (hay))

#define LEC(x) "examples/lecture/" x ".sdm"

/* ------------------------------------------------------------------------ */

TEST(lecture_equations_as_printed)
{
    static const char *const ok[] = {"cart_spring", "pendulum", "pendulum_motor",
                                     "single_link", "elastic_joint", "polar", "planar2"};
    static const size_t neq[] = {1, 1, 1, 1, 2, 2, 2};
    size_t k;
    for (k = 0; k < sizeof ok / sizeof ok[0]; k++) {
        char model[256], hand[256], *text;
        size_t len = 0;
        vres r;
        snprintf(model, sizeof model, "examples/lecture/%s.sdm", ok[k]);
        snprintf(hand, sizeof hand, "tests/teach/lecture_%s.tex", ok[k]);
        text = test_read_file(hand, &len);
        CHECK_MSG(text != NULL, "cannot read %s", hand);
        if (!text) continue;
        verify_text(model, text, len, &r);
        CHECK_MSG(r.st == SD_OK, "%s: %s", hand, r.err);
        CHECK_MSG(r.sum.checked == neq[k] && r.sum.wrong == 0, "%s:\n%s", hand, r.report);
        free(text);
    }
}

/* The lecture prints m2 l^2 q1_ddot - m2 l q1_dot sin q2 + m2 g l cos q2 = tau2;
 * the derivation (and shared/LECTURE_EXAMPLES.md) has q2_ddot in the first
 * term and the acceleration q1_ddot in the second.  verify must say exactly
 * that, and nothing about the correct first equation. */
TEST(lecture_misprint_slider_pendulum)
{
    size_t len = 0;
    char *text = test_read_file("tests/teach/lecture_slider_pendulum.tex", &len);
    vres r;
    CHECK(text != NULL);
    if (!text) return;
    verify_text(LEC("slider_pendulum"), text, len, &r);
    free(text);
    CHECK(r.st == SD_OK);
    CHECK_EQ_INT(r.sum.checked, 2);
    CHECK_EQ_INT(r.sum.wrong, 1);
    CHECK_HAS(r.report, "hand.tex:2:18: equation of q1 (tau[1]): OK\n");
    CHECK_HAS(r.report, "hand.tex:2:104: equation of q2 (tau[2]): differs from the derivation\n"
                        "  term l^{2} m_{2} \\ddot{q}_{1} (M): the derivation has l^{2} m_{2} "
                        "\\ddot{q}_{2} (M) instead\n"
                        "  term -l m_{2} \\dot{q}_{1} \\sin q_{2} (linear in the velocities): the "
                        "derivation has -l m_{2} \\ddot{q}_{1} \\sin q_{2} (M) instead\n"
                        "1 of 2 agree");
    /* exactly those two lines of diagnosis */
    {
        const char *p = strstr(r.report, "(tau[2])");
        int lines = 0;
        for (; p && *p; p++) lines += *p == '\n';
        CHECK_EQ_INT(lines, 4);
    }
}

/* The lecture's frictionless pendulum, checked against the model with
 * friction F: the one missing term is the friction. */
TEST(lecture_pendulum_without_friction)
{
    size_t len = 0;
    char *text = test_read_file("tests/teach/lecture_pendulum_nofriction.tex", &len);
    vres r;
    CHECK(text != NULL);
    if (!text) return;
    verify_text(LEC("pendulum"), text, len, &r);
    free(text);
    CHECK(r.st == SD_OK);
    CHECK_EQ_INT(r.sum.checked, 2);
    CHECK_EQ_INT(r.sum.wrong, 2);
    /* `0 = -m l^2 q_ddot - ...` is the same equation times -1 */
    CHECK_HAS(r.report, "(tau[1]): differs from the derivation\n  missing term F \\dot{q} "
                        "(friction)\nhand.tex:3:");
}

/* symdyn's own output, printed now (so that a change of the printers is
 * followed), reads back as OK entry by entry. */
TEST(roundtrip_own_output)
{
    static const char *const models[] = {
        LEC("cart_spring"), LEC("pendulum"), LEC("pendulum_motor"), LEC("single_link"),
        LEC("elastic_joint"), LEC("polar"), LEC("slider_pendulum"), LEC("planar2"),
        "examples/arm3.sdm", "tests/latex/names.sdm"};
    size_t k;
    int mode;
    for (k = 0; k < sizeof models / sizeof models[0]; k++) {
        for (mode = 0; mode < 2; mode++) {
            sd_ctx *ctx = sd_ctx_new(NULL, NULL);
            sd_model *m = sd_model_load(ctx, models[k]);
            sd_derive_opts o = {1, 1};
            sd_dynamics *d = m ? sd_model_derive(m, &o) : NULL;
            sd_buf out, rep;
            sd_verify_summary sum;
            sd_status st;
            CHECK_MSG(d != NULL, "%s", models[k]);
            if (!d) {
                sd_model_free(m);
                sd_ctx_free(ctx);
                continue;
            }
            sd_buf_init(&out, ctx);
            sd_buf_init(&rep, ctx);
            st = mode ? sd_emit_latex(d, NULL, &out) : sd_emit_text(d, &out);
            CHECK(st == SD_OK);
            st = sd_verify(d, out.data, out.len, NULL, &rep, &sum);
            CHECK_MSG(st == SD_OK, "%s %s: %s", models[k], mode ? "latex" : "text",
                      sd_ctx_errmsg(ctx));
            /* every entry: T, U, L, M, C, G, (D,) tau */
            CHECK_MSG(sum.checked >= 3 + 3 * d->n && sum.wrong == 0, "%s %s: %zu/%zu\n%s",
                      models[k], mode ? "latex" : "text", sum.wrong, sum.checked,
                      rep.data ? rep.data : "");
            sd_buf_free(&out);
            sd_buf_free(&rep);
            sd_dynamics_free(d);
            sd_model_free(m);
            sd_ctx_free(ctx);
        }
    }
}

/* ------------------------------------------------------------------------ */
/* Typical mistakes and their diagnoses (2-link arm of the lecture)          */

#define TAU1_M "[(m_1 + m_2)a_1^2 + m_2a_2^2 + 2m_2a_1a_2 \\cos \\theta_2] \\ddot{\\theta}_1 " \
               "+ [m_2a_2^2 + m_2a_1a_2 \\cos \\theta_2] \\ddot{\\theta}_2"
#define TAU1_G "+ (m_1 + m_2)ga_1 \\cos \\theta_1 + m_2ga_2 \\cos(\\theta_1 + \\theta_2)"

TEST(mistake_dropped_coriolis)
{
    vres r;
    verify_str(LEC("planar2"), "\\tau_1 = " TAU1_M " " TAU1_G, &r);
    CHECK(r.st == SD_OK);
    CHECK_EQ_INT(r.sum.wrong, 1);
    /* the lecture's V_1 = -m2 a1 a2 (2 theta1_dot theta2_dot + theta2_dot^2) sin(theta2) */
    CHECK_HAS(r.report, "  missing terms -a_{1} a_{2} m_{2} \\dot{\\theta}_{2} \\sin\\theta_{2} \\, "
                        "\\left(2 \\dot{\\theta}_{1} + \\dot{\\theta}_{2}\\right) (C q̇)\n");
    CHECK(strstr(r.report, "(M)") == NULL && strstr(r.report, "(G)") == NULL);
}

TEST(mistake_factor_two_on_cross_velocity)
{
    vres r;
    verify_str(LEC("planar2"),
               "\\tau_1 = " TAU1_M " - m_2a_1a_2(\\dot{\\theta}_1\\dot{\\theta}_2 + "
               "\\dot{\\theta}_2^2) \\sin \\theta_2 " TAU1_G,
               &r);
    CHECK_EQ_INT(r.sum.wrong, 1);
    CHECK_HAS(r.report, "  term -2 a_{1} a_{2} m_{2} \\dot{\\theta}_{1} \\dot{\\theta}_{2} "
                        "\\sin\\theta_{2} (C q̇): you wrote -a_{1} a_{2} m_{2} "
                        "\\dot{\\theta}_{1} \\dot{\\theta}_{2} \\sin\\theta_{2} (the derivation's "
                        "coefficient is 2 times yours)\n");
    /* the theta2_dot^2 term is right and not mentioned */
    CHECK(strstr(r.report, "\\dot{\\theta}_{2}^{2}") == NULL);
}

TEST(mistake_gravity_sign)
{
    vres r;
    verify_str(LEC("planar2"),
               "\\tau_2 = [m_2a_2^2 + m_2a_1a_2 \\cos \\theta_2] \\ddot{\\theta}_1 + "
               "m_2a_2^2\\ddot{\\theta}_2 + m_2a_1a_2\\dot{\\theta}_1^2 \\sin \\theta_2 - "
               "m_2ga_2 \\cos(\\theta_1 + \\theta_2)",
               &r);
    CHECK_EQ_INT(r.sum.wrong, 1);
    /* one term, recombined into cos(theta1 + theta2) although the normal form
     * compares cos theta1 cos theta2 and sin theta1 sin theta2 */
    CHECK_HAS(r.report, "  term a_{2} g m_{2} \\cos\\left(\\theta_{1} + \\theta_{2}\\right) (G): "
                        "you wrote -, the derivation gives +\n");
    {
        vres p;
        verify_str(LEC("pendulum"), "m l^2 \\ddot q - m g l \\cos q + F \\dot q = \\tau", &p);
        CHECK_HAS(p.report, "  term g l m \\cos q (G): you wrote -, the derivation gives +\n");
    }
}

TEST(mistake_sin_for_cos)
{
    vres r;
    verify_str(LEC("pendulum"), "m l^2 \\ddot q + m g l \\sin q + F \\dot q = \\tau", &r);
    CHECK_EQ_INT(r.sum.wrong, 1);
    CHECK_HAS(r.report, "  G terms: you wrote g l m \\sin q, the derivation gives g l m \\cos q\n");
    verify_str(LEC("planar2"),
               "\\tau_2 = [m_2a_2^2 + m_2a_1a_2 \\cos \\theta_2] \\ddot{\\theta}_1 + "
               "m_2a_2^2\\ddot{\\theta}_2 + m_2a_1a_2\\dot{\\theta}_1^2 \\cos \\theta_2 + "
               "m_2ga_2 \\cos(\\theta_1 + \\theta_2)",
               &r);
    CHECK_HAS(r.report, "  C q̇ terms: you wrote a_{1} a_{2} m_{2} \\dot{\\theta}_{1}^{2} "
                        "\\cos\\theta_{2}, the derivation gives a_{1} a_{2} m_{2} "
                        "\\dot{\\theta}_{1}^{2} \\sin\\theta_{2}\n");
}

TEST(mistake_friction_sign_and_missing_inertia)
{
    vres r;
    /* friction moved to the other side without changing its sign */
    verify_str(LEC("pendulum"), "m l^2 \\ddot q + m g l \\cos q = \\tau + F \\dot q", &r);
    CHECK_HAS(r.report, "  term F \\dot{q} (friction): you wrote -, the derivation gives +\n");
    /* the motor's reflected inertia forgotten */
    verify_str(LEC("pendulum_motor"), "m l^2 \\ddot q + m g l \\sin q = \\tau - F\\dot q", &r);
    CHECK_HAS(r.report, "  missing term I_{m} k_{r}^{2} \\ddot{q} (M)\n");
    /* a spring term with the coordinates swapped */
    verify_str(LEC("elastic_joint"),
               "J_\\ell \\ddot{q}_1 + Mgl \\sin(q_1) + k(q_2 - q_1) = 0", &r);
    CHECK_HAS(r.report, "(G)");
    CHECK_EQ_INT(r.sum.wrong, 1);
}

/* ------------------------------------------------------------------------ */
/* Notations                                                                 */

TEST(notations_read_alike)
{
    static const char *const forms[] = {
        /* the lecture's own */
        "\\tau_2 = [m_2a_2^2 + m_2a_1a_2 \\cos \\theta_2] \\ddot{\\theta}_1 + m_2a_2^2\\ddot{\\theta}_2 "
        "+ m_2a_1a_2\\dot{\\theta}_1^2 \\sin \\theta_2 + m_2ga_2 \\cos(\\theta_1 + \\theta_2).",
        /* braces, \left( \right), \cdot, \frac, the force on the right */
        "$$\\left(m_{2} a_{2}^{2} + m_{2} \\cdot a_{1} a_{2} \\cos{\\theta_{2}}\\right) "
        "\\ddot{\\theta}_{1} + \\frac{2}{2} m_{2} a_{2}^{2} \\ddot{\\theta}_{2} + m_2 a_1 a_2 "
        "\\dot\\theta_1^2 \\sin\\theta_2 + m_2 g a_2 \\cos\\left(\\theta_1+\\theta_2\\right) = "
        "\\tau_2$$",
        /* \[ \], the angle sum expanded, \dot without braces, Unicode minus */
        "\\[ m_2 a_2^2 (\\ddot\\theta_1 + \\ddot\\theta_2) + m_2 a_1 a_2 \\cos\\theta_2 "
        "\\ddot\\theta_1 + m_2 a_1 a_2 \\dot\\theta_1^{2} \\sin\\theta_2 + m_2 g a_2 "
        "(\\cos\\theta_1 \\cos\\theta_2 \xe2\x88\x92 \\sin\\theta_1 \\sin\\theta_2) = \\tau_2 \\]",
        /* align*, & and \\, the sum continued on the next row */
        "\\begin{align*}\n\\tau_2 &= m_2 a_2^2 \\ddot\\theta_2 + (m_2a_2^2 + m_2a_1a_2\\cos\\theta_2) "
        "\\ddot\\theta_1 \\\\\n &\\quad + m_2a_1a_2\\dot\\theta_1^2\\sin\\theta_2 + m_2 g a_2 "
        "\\cos(\\theta_1+\\theta_2) \\nonumber\n\\end{align*}",
        /* plain names (theta2, q-style) and a * product, text-like inside LaTeX */
        "tau_2 = (m2*a2^2 + m2*a1*a2*\\cos theta2) \\ddot{theta1} + m2 a2^2 \\ddot{theta2} + m2 a1 "
        "a2 \\dot{theta1}^2 \\sin theta2 + m2 g a2 \\cos(theta1 + theta2)",
        /* the text syntax */
        "tau[2] = (m2*a2^2 + m2*a1*a2*cos(theta2))*theta1_ddot + m2*a2^2*theta2_ddot + "
        "m2*a1*a2*theta1_dot^2*sin(theta2) + m2*g*a2*cos(theta1 + theta2)  # ok\n",
    };
    size_t k;
    for (k = 0; k < sizeof forms / sizeof forms[0]; k++) {
        vres r;
        verify_str(LEC("planar2"), forms[k], &r);
        CHECK_MSG(r.st == SD_OK && r.sum.checked == 1 && r.sum.wrong == 0,
                  "form %zu: %s%s", k, r.err, r.report);
    }
}

TEST(entries_and_several_per_line)
{
    vres r;
    verify_str(LEC("planar2"),
               "% entries, several per line; with $ delimiters prose around them is skipped\n"
               "$$M_{11} = (m_1 + m_2) a_1^2 + m_2 a_2^2 + 2 m_2 a_1 a_2 \\cos\\theta_2, "
               "M_{12} = M_{21} = m_2 a_2^2 + m_2 a_1 a_2 \\cos\\theta_2, M_{22} = m_2 a_2^2$$\n"
               "$V_1 = -m_2 a_1 a_2 (2 \\dot\\theta_1 \\dot\\theta_2 + \\dot\\theta_2^2)\\sin\\theta_2$ "
               "and $V_2 = m_2 a_1 a_2 \\dot\\theta_1^2 \\sin\\theta_2$.\n"
               "$G_1 = (m_1 + m_2) g a_1 \\cos\\theta_1 + m_2 g a_2 \\cos(\\theta_1 + \\theta_2)$, "
               "$G_2 = m_2 g a_2 \\sin(\\theta_1 + \\theta_2)$\n",
               &r);
    CHECK_MSG(r.st == SD_OK, "%s", r.err);
    CHECK_EQ_INT(r.sum.checked, 8);
    CHECK_EQ_INT(r.sum.wrong, 1);
    CHECK_HAS(r.report, "M[2,1]: OK");
    CHECK_HAS(r.report, "V[1]: OK");
    CHECK_HAS(r.report, "G[2]: differs from the derivation\n  terms: you wrote a_{2} g m_{2} "
                        "\\sin\\left(\\theta_{1} + \\theta_{2}\\right), the derivation gives "
                        "a_{2} g m_{2} \\cos\\left(\\theta_{1} + \\theta_{2}\\right)\n");
    /* the text syntax, mixed with LaTeX, any subset */
    verify_str(LEC("planar2"),
               "M[2,2] = a2^2*m2\nG[2] = m2*g*a2*cos(theta1+theta2)\n"
               "$$\\tau_1 = 0$$\n",
               &r);
    CHECK_EQ_INT(r.sum.checked, 3);
    CHECK_EQ_INT(r.sum.wrong, 1);
}

/* An equation is matched to a coordinate by the subscript of its force, or
 * else by order. */
TEST(matching_to_coordinates)
{
    vres r;
    /* by order: = 0 is the first, = u the second */
    verify_str(LEC("elastic_joint"),
               "J_m \\ddot{q}_2 + k(q_2 - q_1) = \\tau_2 \\\\ J_\\ell \\ddot{q}_1 + Mgl \\sin(q_1) "
               "+ k(q_1 - q_2) = \\tau_1",
               &r);
    CHECK_EQ_INT(r.sum.wrong, 0);
    CHECK_HAS(r.report, "equation of q2 (tau[2]): OK\nhand.tex:1:");
    verify_str(LEC("elastic_joint"), "J_\\ell \\ddot{q}_1 + Mgl \\sin(q_1) + k(q_1 - q_2) = 0 \\\\ "
                                     "J_m \\ddot{q}_2 + k(q_2 - q_1) = u", &r);
    CHECK_EQ_INT(r.sum.wrong, 0);
    CHECK_EQ_INT(r.sum.checked, 2);
    /* one-per-line without \\, and the equation multiplied by -1 */
    verify_str(LEC("elastic_joint"), "-J_\\ell \\ddot{q}_1 - Mgl \\sin q_1 - k(q_1 - q_2) = 0\n"
                                     "J_m \\ddot{q}_2 + k(q_2 - q_1) = u\n", &r);
    CHECK_EQ_INT(r.sum.wrong, 0);
    CHECK_HAS(r.report, "OK (the whole equation times -1)");
}

/* ------------------------------------------------------------------------ */
/* Hostile and malformed input                                               */

typedef struct bad {
    const char *text;
    int line, col;
    const char *msg;
} bad;

TEST(hostile_inputs)
{
    static const bad cases[] = {
        {"", 1, 1, "no equation found"},
        {"% only a comment\n", 1, 1, "no equation found"},
        {"m l^2 \\ddot q + x = \\tau", 1, 17,
         "unknown name 'x'; the model's names are: coordinates q (their velocities"},
        {"m l^2 \\ddot q = \\tau", 0, 0, NULL}, /* fine: read, wrong */
        {"(m l^2 \\ddot q = \\tau", 1, 16, "expected ')' to close the bracket at 1:1, got '='"},
        {"m l^2 \\ddot q + \\partial L = \\tau", 1, 17, "unsupported LaTeX command '\\partial'"},
        {"m l^2 \\ddot q + ", 1, 17, "unexpected end of input, expected a term"},
        {"m l^2 \\ddot q", 1, 14, "expected '=' (an equation), got end of input"},
        {"\\tau = u", 1, 1, "two generalized forces in one equation"},
        {"\\tau_3 = m", 1, 1, "tau_3: the model has 1 coordinate"},
        {"\\tau = \\frac{m}{0}", 1, 8, "division by zero"},
        {"\\tau = m^{", 1, 11, "unexpected end of input"},
        {"\\tau = \\sin", 1, 12, "expected the argument of the function, got end of input"},
        {"\\tau = \\dot{}", 1, 13, "expected a name after \\dot or \\ddot"},
        {"\\tau = q_{}", 1, 9, "empty subscript"},
        {"a = b = c", 1, 1, "unknown name 'a'"},
        {"\\tau = m \x01", 1, 10, "byte 0x01"},
        {"\\tau = m \xff\xfe", 1, 10, "byte 0xff"},
        {"\\tau = m l^2 \\ddot q \\, \\, ) ", 1, 28, "unexpected ')' after the equation"},
        {"tau[0] = m", 1, 5, "expected a coordinate index from 1 to 1"},
        {"tau[1] = m*", 1, 12, "unexpected end of input"},
        {"tau[1] = m + xx", 1, 14, "unknown name 'xx'; the model's names are"},
        {"M(q) = \\begin{bmatrix} 1 & 2 \\end{bmatrix}", 1, 28, "the matrix is larger than 1 x 1"},
        {"\\tau = \\begin{bmatrix} m \\end{bmatrix}", 1, 8, "a matrix or environment inside"},
        {"M_{11} \\ddot q = \\tau", 1, 1, "M stands for an entry of the result"},
        {"\\tau = 1e999", 1, 9, "unknown name 'e'"},
        {"\\tau = 99999999999999999999999999 m", 0, 0, NULL}, /* a real, fine */
    };
    size_t k;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        vres r;
        verify_str(LEC("pendulum"), cases[k].text, &r);
        if (!cases[k].msg) {
            CHECK_MSG(r.st == SD_OK, "case %zu: %s", k, r.err);
            continue;
        }
        CHECK_MSG(r.st == SD_EPARSE, "case %zu (%s): status %d, report %s", k, cases[k].text,
                  (int)r.st, r.report);
        CHECK_MSG(strstr(r.err, cases[k].msg) != NULL, "case %zu: '%s' not in '%s'", k,
                  cases[k].msg, r.err);
        {
            char prefix[64];
            snprintf(prefix, sizeof prefix, "hand.tex:%d:%d: error: ", cases[k].line,
                     cases[k].col);
            CHECK_MSG(strncmp(r.err, prefix, strlen(prefix)) == 0, "case %zu: '%s' does not start "
                      "with '%s'", k, r.err, prefix);
            CHECK_MSG(r.line == cases[k].line && r.col == cases[k].col, "case %zu: pos %d:%d", k,
                      r.line, r.col);
        }
    }
}

TEST(hostile_sizes)
{
    /* deep brackets, long sums, a NUL byte, a file over the size limit */
    size_t n = 300000, k;
    char *s = malloc(n + 64);
    vres r;
    CHECK(s != NULL);
    if (!s) return;
    strcpy(s, "\\tau = ");
    for (k = 0; k < 5000; k++) strcat(s + 7 + k, "(");
    verify_str(LEC("pendulum"), s, &r);
    CHECK(r.st == SD_EPARSE && strstr(r.err, "nested too deeply"));
    /* nesting without brackets: \frac\frac\frac... and \sqrt\sqrt... */
    strcpy(s, "\\tau = ");
    for (k = 0; k < 50000; k++) memcpy(s + 7 + 5 * k, "\\frac", 5);
    s[7 + 5 * 50000] = 0;
    verify_str(LEC("pendulum"), s, &r);
    CHECK_MSG(r.st == SD_EPARSE && strstr(r.err, "nested too deeply"), "%s", r.err);
    strcpy(s, "\\tau = ");
    for (k = 0; k < 50000; k++) memcpy(s + 7 + 5 * k, "\\sqrt", 5);
    s[7 + 5 * 50000] = 0;
    verify_str(LEC("pendulum"), s, &r);
    CHECK_MSG(r.st == SD_EPARSE && strstr(r.err, "nested too deeply"), "%s", r.err);
    /* 20000 terms m + m + ... */
    strcpy(s, "\\tau = m");
    for (k = 0; k < 20000; k++) memcpy(s + 8 + 4 * k, " + m", 4);
    s[8 + 4 * 20000] = 0;
    verify_str(LEC("pendulum"), s, &r);
    CHECK_MSG(r.st == SD_OK && r.sum.wrong == 1, "%s", r.err);
    /* a NUL byte inside: the length counts, not the terminator */
    verify_text(LEC("pendulum"), "\\tau = m\0 + l", 13, &r);
    CHECK(r.st == SD_EPARSE && strstr(r.err, "byte 0x00"));
    free(s);
    s = calloc((1u << 20) + 2, 1);
    CHECK(s != NULL);
    if (!s) return;
    memset(s, ' ', (1u << 20) + 1);
    verify_text(LEC("pendulum"), s, (1u << 20) + 1, &r);
    CHECK(r.st == SD_EPARSE && strstr(r.err, "input larger than"));
    free(s);
    /* errors of the core's arithmetic keep their status and get a position */
    verify_str(LEC("pendulum"), "\\tau = m \\log 0", &r);
    CHECK_MSG(r.st == SD_EDOMAIN && strncmp(r.err, "hand.tex:1:10: error: ", 22) == 0, "%s",
              r.err);
    verify_str(LEC("pendulum"), "\\tau = 10^{400} m", &r);
    CHECK_MSG(r.st == SD_EOVERFLOW && strncmp(r.err, "hand.tex:1:", 11) == 0, "%s", r.err);
}

/* Out of memory inside sd_verify: the N-th allocation after the derivation
 * fails, for every N until one run succeeds; each run must end in SD_OK or
 * SD_ENOMEM, never crash, and leave no block behind after sd_ctx_free. */
static long fi_armed = -1, fi_count;
static long long fi_bytes;
static void *fi_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    (void)ud;
    if (nsize == 0) {
        if (ptr) fi_bytes -= (long long)osize;
        free(ptr);
        return NULL;
    }
    if (fi_armed >= 0 && fi_count++ == fi_armed) return NULL;
    {
        void *p = realloc(ptr, nsize);
        if (p) fi_bytes += (long long)nsize - (ptr ? (long long)osize : 0);
        return p;
    }
}

TEST(out_of_memory_in_verify)
{
    const char *hand = "$$\\begin{aligned}(m_1 + m_2)\\ddot{q}_1 - m_2l\\ddot{q}_2\\sin q_2 - "
                       "m_2l\\dot{q}_2^2\\cos q_2 &= \\tau_1 \\\\ m_2l^2\\ddot{q}_1 - "
                       "m_2l\\dot{q}_1\\sin q_2 + m_2gl\\cos q_2 &= \\tau_2\\end{aligned}$$\n"
                       "M[1,1] = m1 + m2\nw1 = l*m2\n";
    long n;
    int done = 0;
    for (n = 0; n < 100000 && !done; n++) {
        sd_ctx *ctx;
        sd_model *m;
        sd_dynamics *d;
        sd_buf b;
        sd_verify_summary sum;
        sd_status st;
        fi_armed = -1;
        fi_bytes = 0;
        ctx = sd_ctx_new(fi_alloc, NULL);
        m = sd_model_load(ctx, LEC("slider_pendulum"));
        d = m ? sd_model_derive(m, NULL) : NULL;
        CHECK(d != NULL);
        if (!d) break;
        fi_count = 0;
        fi_armed = n;
        sd_buf_init(&b, ctx);
        st = sd_verify(d, hand, strlen(hand), NULL, &b, &sum);
        CHECK_MSG(st == SD_OK || st == SD_ENOMEM, "N=%ld: status %d (%s)", n, (int)st,
                  sd_ctx_errmsg(ctx));
        if (st == SD_ENOMEM) CHECK(sd_ctx_errmsg(ctx)[0] != 0);
        if (st == SD_OK && fi_count <= n) {
            done = 1; /* no allocation failed: every N has been tried */
            CHECK_EQ_INT(sum.wrong, 1);
        }
        fi_armed = -1;
        sd_buf_free(&b);
        sd_dynamics_free(d);
        sd_model_free(m);
        sd_ctx_free(ctx);
        CHECK_MSG(fi_bytes == 0, "N=%ld: %lld bytes not freed", n, fi_bytes);
    }
    CHECK(done);
}

/* ------------------------------------------------------------------------ */
/* CLI                                                                       */

static int run_cli(const char *args, char *out, size_t outn)
{
    const char *cli = getenv("SYMDYN_CLI");
    char cmd[2048], path[] = "/tmp/symdyn_teach_XXXXXX";
    int fd, st;
    FILE *f;
    size_t got;
    if (!cli || (fd = mkstemp(path)) < 0) return -1;
    close(fd);
    snprintf(cmd, sizeof cmd, "'%s' %s >'%s' 2>&1", cli, args, path);
    st = system(cmd);
    f = fopen(path, "rb");
    got = f ? fread(out, 1, outn - 1, f) : 0;
    out[got] = 0;
    if (f) fclose(f);
    unlink(path);
    return st == -1 || !WIFEXITED(st) ? -1 : WEXITSTATUS(st);
}

TEST(cli_exit_codes)
{
    char out[8192];
    if (!getenv("SYMDYN_CLI")) {
        fprintf(stderr, "SYMDYN_CLI not set: CLI checks skipped\n");
        return;
    }
    CHECK_EQ_INT(run_cli("verify " LEC("planar2") " tests/teach/lecture_planar2.tex", out,
                         sizeof out), 0);
    CHECK_HAS(out, "2 of 2 agree with the derivation of planar2\n");
    CHECK_EQ_INT(run_cli("verify " LEC("slider_pendulum") " tests/teach/lecture_slider_pendulum.tex",
                         out, sizeof out), 1);
    CHECK_HAS(out, "the derivation has -l m_{2} \\ddot{q}_{1} \\sin q_{2} (M) instead\n");
    CHECK_EQ_INT(run_cli("verify " LEC("pendulum") " tests/teach/lecture_planar2.tex", out,
                         sizeof out), 1);
    CHECK_HAS(out, "tests/teach/lecture_planar2.tex:2:30: error: unknown name 'm_1'");
    CHECK_EQ_INT(run_cli("verify " LEC("pendulum") " /nonexistent/hand.tex", out, sizeof out), 1);
    CHECK_HAS(out, "/nonexistent/hand.tex");
    CHECK_EQ_INT(run_cli("verify " LEC("pendulum"), out, sizeof out), 2);
    CHECK_HAS(out, "missing HAND");
    CHECK_EQ_INT(run_cli("verify --help", out, sizeof out), 0);
    CHECK_HAS(out, "usage: symdyn verify [options] MODEL HAND");
}

/* sd_verify_file reads the file as sd_verify reads its text; an unreadable
 * one is the library's one positioned message. */
TEST(verify_from_a_file)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = ctx ? sd_model_load(ctx, LEC("pendulum")) : NULL;
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    const char *path = "test_teach_hand_file.tex";
    sd_verify_summary sum;
    sd_buf b;
    FILE *f = fopen(path, "wb");
    CHECK(d != NULL && f != NULL);
    if (f) {
        fputs("tau[1] = 0\n", f);
        fclose(f);
    }
    if (d && f) {
        sd_buf_init(&b, ctx);
        CHECK_EQ_INT(sd_verify_file(d, path, NULL, &b, &sum), SD_OK);
        CHECK(sum.checked == 1 && sum.wrong == 1);
        remove(path);
        CHECK_EQ_INT(sd_verify_file(d, path, NULL, &b, &sum), SD_EIO);
        CHECK_HAS(sd_ctx_errmsg(ctx), "test_teach_hand_file.tex:1:1: error: cannot read the file:");
        sd_buf_free(&b);
    } else if (f) {
        remove(path); /* it is written into the source tree */
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(lecture_equations_as_printed);
    RUN(lecture_misprint_slider_pendulum);
    RUN(lecture_pendulum_without_friction);
    RUN(roundtrip_own_output);
    RUN(mistake_dropped_coriolis);
    RUN(mistake_factor_two_on_cross_velocity);
    RUN(mistake_gravity_sign);
    RUN(mistake_sin_for_cos);
    RUN(mistake_friction_sign_and_missing_inertia);
    RUN(notations_read_alike);
    RUN(entries_and_several_per_line);
    RUN(matching_to_coordinates);
    RUN(hostile_inputs);
    RUN(hostile_sizes);
    RUN(out_of_memory_in_verify);
    RUN(cli_exit_codes);
    RUN(verify_from_a_file);
    return TEST_REPORT();
}
