/* test_simplify.c -- sd_expr_expand / normal / normal_bounded / equal / compact.
 *
 * Expressions are written as text and read with a tiny test-local parser
 * (P("...")), so the tests do not depend on the library's parser; decimal
 * literals with a '.' are reals here (to exercise real offsets). */
#include "symdyn/expr.h"
#include "test.h"

#include <stdint.h>
#include <stdlib.h>
#include <time.h>

static sd_ctx *C;

/* ---- a test-only recursive-descent parser (same grammar as sd_parse) ---- */
static const char *pp;

static sd_expr *p_expr(void);

static void p_ws(void)
{
    while (*pp == ' ') pp++;
}

static sd_expr *p_primary(void)
{
    p_ws();
    if (*pp == '(') {
        sd_expr *e;
        pp++;
        e = p_expr();
        p_ws();
        if (*pp == ')') pp++;
        return e;
    }
    if ((*pp >= '0' && *pp <= '9') || *pp == '.') {
        char *end;
        const char *st = pp;
        int isreal = 0;
        while ((*pp >= '0' && *pp <= '9') || *pp == '.') {
            if (*pp == '.') isreal = 1;
            pp++;
        }
        if (isreal) return sd_expr_real(C, strtod(st, &end));
        return sd_expr_int(C, strtoll(st, &end, 10));
    }
    {
        char name[64];
        size_t n = 0;
        while ((*pp >= 'a' && *pp <= 'z') || (*pp >= 'A' && *pp <= 'Z') || *pp == '_' ||
               (n > 0 && *pp >= '0' && *pp <= '9')) {
            if (n < 63) name[n++] = *pp;
            pp++;
        }
        name[n] = 0;
        p_ws();
        if (*pp == '(') {
            static const char *fns[] = {"sin", "cos", "tan", "exp", "log", "sqrt", "abs", "sign"};
            sd_expr *a;
            int i;
            pp++;
            a = p_expr();
            p_ws();
            if (*pp == ')') pp++;
            for (i = 0; i < 8; i++)
                if (strcmp(name, fns[i]) == 0) {
                    if (i == SD_FN_SQRT) return sd_expr_sqrt(C, a);
                    return sd_expr_func(C, (sd_fn)i, a);
                }
            return NULL;
        }
        if (strcmp(name, "pi") == 0) return sd_expr_pi(C);
        return sd_expr_sym(C, name);
    }
}

static sd_expr *p_unary(void);

static sd_expr *p_power(void)
{
    sd_expr *b = p_primary();
    p_ws();
    if (*pp == '^') {
        pp++;
        return sd_expr_pow(C, b, p_unary());
    }
    return b;
}

static sd_expr *p_unary(void)
{
    p_ws();
    if (*pp == '-') {
        pp++;
        return sd_expr_neg(C, p_unary());
    }
    if (*pp == '+') {
        pp++;
        return p_unary();
    }
    return p_power();
}

static sd_expr *p_term(void)
{
    sd_expr *e = p_unary();
    for (;;) {
        p_ws();
        if (*pp == '*') {
            pp++;
            e = sd_expr_mul(C, e, p_unary());
        } else if (*pp == '/') {
            pp++;
            e = sd_expr_div(C, e, p_unary());
        } else {
            return e;
        }
    }
}

static sd_expr *p_expr(void)
{
    sd_expr *e = p_term();
    for (;;) {
        p_ws();
        if (*pp == '+') {
            pp++;
            e = sd_expr_add(C, e, p_term());
        } else if (*pp == '-') {
            pp++;
            e = sd_expr_sub(C, e, p_term());
        } else {
            return e;
        }
    }
}

static sd_expr *P(const char *s)
{
    sd_expr *e;
    pp = s;
    e = p_expr();
    p_ws();
    if (*pp != 0 || !e) {
        fprintf(stderr, "test parser failed on \"%s\" at \"%s\" (%s)\n", s, pp, sd_ctx_errmsg(C));
        return NULL;
    }
    return e;
}

static sd_expr *N(const char *s)
{
    return sd_expr_normal(C, P(s));
}

/* number of top-level terms of e (1 if e is not a sum; the constant counts) */
static size_t nterms(const sd_expr *e)
{
    if (sd_expr_kind(e) != SD_ADD) return 1;
    return sd_expr_npairs(e) + (sd_expr_is_zero(sd_expr_coef(e)) ? 0 : 1);
}

/* ---- deterministic random numbers ---- */
static uint64_t rng = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void)
{
    return (uint32_t)(test_rng_next(&rng) >> 11);
}
static double rndu(double lo, double hi)
{
    return lo + (hi - lo) * (double)(rnd() % 1000000) / 1000000.0;
}

/* e and f agree numerically at a few random points over the given symbols */
static int num_equal(sd_expr *e, sd_expr *f, size_t n, sd_expr *const *syms)
{
    int k;
    for (k = 0; k < 4; k++) {
        double vals[16], a, b, sc;
        size_t i;
        for (i = 0; i < n; i++) vals[i] = rndu(-2.0, 2.0);
        if (sd_expr_eval(C, e, n, syms, vals, &a) != SD_OK) return 0;
        if (sd_expr_eval(C, f, n, syms, vals, &b) != SD_OK) return 0;
        sc = fabs(a) > 1.0 ? fabs(a) : 1.0;
        if (fabs(a - b) > 1e-9 * sc) {
            fprintf(stderr, "numeric mismatch %.17g vs %.17g\n", a, b);
            return 0;
        }
    }
    return 1;
}

/* ------------------------------------------------------------------------ */

TEST(identities_zero)
{
    static const char *zero[] = {
        "sin(x)^2 + cos(x)^2 - 1",
        "sin(a+b) - (sin(a)*cos(b) + cos(a)*sin(b))",
        "cos(a+b) - (cos(a)*cos(b) - sin(a)*sin(b))",
        "cos(2*x) - (1 - 2*sin(x)^2)",
        "sin(2*x) - 2*sin(x)*cos(x)",
        "cos(3*x) - (4*cos(x)^3 - 3*cos(x))",
        "sin(3*x) - (3*sin(x) - 4*sin(x)^3)",
        "tan(x)*cos(x) - sin(x)",
        "cos(x + pi/2) + sin(x)",
        "sin(x - pi) + sin(x)",
        "cos(x + pi) + cos(x)",
        "sin(x + pi/6) - (sqrt(3)/2*sin(x) + cos(x)/2)",
        "cos(x + pi/3)^2 + sin(x + pi/3)^2 - 1",
        "(a+b)^2 - a^2 - 2*a*b - b^2",
        "(a+b)^3 - (a^3 + 3*a^2*b + 3*a*b^2 + b^3)",
        "exp((a+b)^2) - exp(a^2 + 2*a*b + b^2)",
        "sqrt(sin(x)^2 + cos(x)^2 + y) - sqrt(1 + y)",
        "log(sin(2*x)) - log(2*sin(x)*cos(x))",
        "cos(x/2)^2 + sin(x/2)^2 - 1",
        "cos(3*x/2) - (4*cos(x/2)^3 - 3*cos(x/2))",
        "sin(-x) + sin(x)",
        "cos(-x) - cos(x)",
        "sin(x)^4 - (1 - cos(x)^2)^2",
        "sin(x)^3*cos(x)^-1 - sin(x)*cos(x)^-1 + sin(x)*cos(x)",
        "x^(1/2)*x^(1/2) - x",
        "(a+b)^-1*(a+b)^-1 - (a+b)^-2",
        "sin(1)^2 + cos(1)^2 - 1",
        "sin(2*x + 2*y) - 2*sin(x+y)*cos(x+y)",
        "cos(a - b) - cos(b - a)",
        "sin(x + 0.5) - (sin(x)*cos(0.5) + cos(x)*sin(0.5))",
        /* cos(a+b)^-1 is an opaque atom: tan(a+b) = sin(a+b)/cos(a+b) is
         * found, tan(a+b)*cos(a+b) = sin(a+b) is not (documented limit) */
        "tan(a+b) - sin(a+b)/cos(a+b)",
        "0",
    };
    size_t i;
    for (i = 0; i < sizeof(zero) / sizeof(zero[0]); i++) {
        sd_expr *n = N(zero[i]);
        CHECK_MSG(n != NULL && sd_expr_is_zero(n), "not zero: %s", zero[i]);
    }
    CHECK_EQ_INT(sd_ctx_status(C), SD_OK);
}

TEST(non_identities)
{
    static const char *nonzero[] = {
        "sin(x) - cos(x)",
        "sin(x)^2 - cos(x)^2",
        "sin(2*x) - sin(x)*cos(x)",
        "cos(x/2)^2 - cos(x)",
        "sin(x)^2 - 1 + cos(x)^3",
        "sin(x)^2 + cos(x)^2",
        "sin(a+b) - sin(a) - sin(b)",
        "cos(x + pi/2) - sin(x)",
        "(a+b)^2 - a^2 - b^2",
        "sin(x)*cos(y) - sin(y)*cos(x)",
        "tan(x) - sin(x)",
        "exp(a+b) - exp(a)*exp(b)",
        "x^(1/2) - x",
        "sin(x + 0.5) - sin(x)",
        "cos(3*x) - 4*cos(x)^3",
        "1",
    };
    size_t i;
    for (i = 0; i < sizeof(nonzero) / sizeof(nonzero[0]); i++) {
        sd_expr *n = N(nonzero[i]);
        CHECK_MSG(n != NULL && !sd_expr_is_zero(n), "zero: %s", nonzero[i]);
    }
    CHECK_EQ_INT(sd_ctx_status(C), SD_OK);
}

TEST(canonical_and_idempotent)
{
    sd_expr *a = N("cos(t1)*cos(t1+t2) + sin(t1)*sin(t1+t2)");
    sd_expr *b = N("cos(t2)");
    sd_expr *c = N("(x+1)^2");
    sd_expr *d = N("x^2 + 2*x + 1");
    sd_expr *e = N("sin(2*x)*tan(y) + exp(sqrt((a+b)^2)) + (x+y)^-2");
    CHECK(a != NULL && a == b);
    CHECK(c != NULL && c == d);
    CHECK(e != NULL && sd_expr_normal(C, e) == e);
    CHECK(a != NULL && sd_expr_normal(C, a) == a);
    /* the same polynomial built two ways is the same node */
    CHECK(N("sin(a+b)*cos(a-b)") == N("sin(a)*cos(a) + sin(b)*cos(b)"));
    CHECK(N("cos(2*x)") == N("2*cos(x)^2 - 1"));
    CHECK(N("cos(2*x)") == N("cos(x)^2 - sin(x)^2"));
    /* sin exponents stay in {0, 1}: sin(x)^2 becomes 1 - cos(x)^2 */
    CHECK(N("sin(x)^2") == N("1 - cos(x)^2"));
    CHECK(N("sin(x)^2") != N("cos(x)^2"));
    CHECK_EQ_INT(sd_ctx_status(C), SD_OK);
}

TEST(determinism)
{
    /* a second context built in a different order gives the same text-free
     * structure: compare via structural order against a re-parse */
    sd_ctx *saved = C, *c2 = sd_ctx_new(NULL, NULL);
    sd_expr *x1, *x2;
    const char *src = "(cos(q1)+sin(q2)+m*cos(q1+q2))^3 - tan(q3)*(a+b)^-1";
    C = c2;
    P("zz + yy + sin(q3) + b + a + q2 + q1"); /* other creation order */
    x2 = N(src);
    C = saved;
    x1 = N(src);
    CHECK(x1 != NULL && x2 != NULL);
    if (x1 && x2) {
        CHECK_EQ_INT(sd_expr_kind(x1), sd_expr_kind(x2));
        CHECK_EQ_INT(sd_expr_npairs(x1), sd_expr_npairs(x2));
        CHECK_EQ_INT(sd_expr_dag_size(C, x1), sd_expr_dag_size(c2, x2));
    }
    sd_ctx_free(c2);
}

TEST(expand_plain)
{
    sd_expr *e = sd_expr_expand(C, P("(a+b)*(a-b) + sin(x)^2*(1+y)"));
    CHECK(e != NULL && e == P("a^2 - b^2 + sin(x)^2 + y*sin(x)^2"));
    /* no trig rewriting */
    e = sd_expr_expand(C, P("sin(a+b)"));
    CHECK(e != NULL && e == P("sin(a+b)"));
    e = sd_expr_expand(C, P("exp((a+b)^2)"));
    CHECK(e != NULL && e == P("exp(a^2 + 2*a*b + b^2)"));
    e = sd_expr_expand(C, P("(a+b)^-1*(a+c)"));
    CHECK(e != NULL && e == P("a*(a+b)^-1 + c*(a+b)^-1"));
    CHECK(sd_expr_expand(C, e) == e);
}

TEST(equal)
{
    CHECK_EQ_INT(sd_expr_equal(C, P("sin(2*x)"), P("2*sin(x)*cos(x)")), 1);
    CHECK_EQ_INT(sd_expr_equal(C, P("sin(2*x)"), P("sin(x)*cos(x)")), 0);
    CHECK_EQ_INT(sd_expr_equal(C, P("cos(t1)*cos(t1+t2) + sin(t1)*sin(t1+t2)"), P("cos(t2)")), 1);
    CHECK_EQ_INT(sd_expr_equal(C, P("(a+b)^2"), P("a^2+b^2")), 0);
    CHECK_EQ_INT(sd_expr_equal(C, NULL, P("x")), -1);
    sd_ctx_clear_error(C);
}

TEST(bounded)
{
    sd_expr *big = P("(x1+x2+x3+x4+x5+x6+x7+x8)^8");
    sd_expr *small = P("(a+b)^2");
    sd_expr *r;
    CHECK(big != NULL);
    r = sd_expr_normal_bounded(C, big, 1000);
    CHECK(r == big);
    CHECK_EQ_INT(sd_ctx_status(C), SD_OK);
    r = sd_expr_normal_bounded(C, small, 1000);
    CHECK(r != NULL && r == N("a^2 + 2*a*b + b^2"));
    /* the bound is on intermediate polynomials too: 3 terms allowed fails here */
    r = sd_expr_normal_bounded(C, P("(c+d)^2*(c-d)^2"), 3);
    CHECK(r == P("(c+d)^2*(c-d)^2"));
    r = sd_expr_normal_bounded(C, P("(c+d)^2*(c-d)^2"), 100);
    CHECK(r != NULL && r == N("c^4 - 2*c^2*d^2 + d^4"));
}

static sd_expr *T1, *T2;

TEST(compact_two_link)
{
    sd_expr *st[2];
    sd_expr *raw = P("m1*a1^2 + m2*((a1*cos(t1) + a2*cos(t1+t2))^2 + (a1*sin(t1) + a2*sin(t1+t2))^2)");
    sd_expr *n, *c, *g, *gc, *x, *xc;
    st[0] = T1 = P("t1");
    st[1] = T2 = P("t2");
    n = sd_expr_normal(C, raw);
    CHECK(n != NULL && n == N("m1*a1^2 + m2*a1^2 + m2*a2^2 + 2*m2*a1*a2*cos(t2)"));
    c = sd_expr_compact(C, raw, 2, st);
    CHECK(c != NULL);
    if (!c) return;
    CHECK_EQ_INT(nterms(c), 3);
    CHECK_EQ_INT(sd_expr_equal(C, c, raw), 1);
    /* the preferred factoring */
    CHECK(c == P("(m1 + m2)*a1^2 + m2*a2^2 + 2*m2*a1*a2*cos(t2)"));

    g = P("(m1+m2)*g*a1*cos(t1) + m2*g*a2*(cos(t1)*cos(t2) - sin(t1)*sin(t2))");
    gc = sd_expr_compact(C, g, 2, st);
    CHECK(gc != NULL && nterms(gc) >= 2 && nterms(gc) <= 3);
    CHECK_EQ_INT(sd_expr_equal(C, gc, g), 1);
    CHECK(gc != NULL && sd_expr_has(C, gc, P("t2")));
    /* cos(t1 + t2) is recombined: sin(t2) does not occur any more */
    CHECK(gc != NULL && sd_expr_dag_size(C, gc) < sd_expr_dag_size(C, sd_expr_normal(C, g)));
    CHECK(gc == P("(m1+m2)*g*a1*cos(t1) + m2*g*a2*cos(t1+t2)"));

    x = P("cos(t1)*cos(t1+t2) + sin(t1)*sin(t1+t2)");
    xc = sd_expr_compact(C, x, 2, st);
    CHECK(xc != NULL && xc == P("cos(t2)"));
    /* nstate == 0: just factor */
    xc = sd_expr_compact(C, P("a*b + a*c"), 0, NULL);
    CHECK(xc != NULL && xc == P("a*(b+c)"));
    CHECK_EQ_INT(sd_ctx_status(C), SD_OK);
}

/* random trig polynomials over 3 angles and 2 parameters */
static sd_expr *rand_expr(int depth)
{
    static const char *leaves[] = {"q1", "q2", "q3", "m", "l"};
    int r = (int)(rnd() % (depth <= 0 ? 3 : 8));
    sd_expr *a;
    switch (r) {
    case 0:
        return P(leaves[rnd() % 5]);
    case 1:
        return sd_expr_int(C, (int64_t)(rnd() % 7) - 3);
    case 2: {
        /* sin/cos of a small integer combination of the angles (+ pi/2 sometimes) */
        sd_expr *ang = sd_expr_int(C, 0);
        int i;
        for (i = 0; i < 3; i++) {
            static const char *q[] = {"q1", "q2", "q3"};
            int k = (int)(rnd() % 5) - 2;
            ang = sd_expr_add(C, ang, sd_expr_scale(C, sd_expr_int(C, k), P(q[i])));
        }
        if (rnd() % 4 == 0) ang = sd_expr_add(C, ang, P("pi/2"));
        return (rnd() & 1) ? sd_expr_sin(C, ang) : sd_expr_cos(C, ang);
    }
    case 3:
    case 4:
        return sd_expr_add(C, rand_expr(depth - 1), rand_expr(depth - 1));
    case 5:
    case 6:
        return sd_expr_mul(C, rand_expr(depth - 1), rand_expr(depth - 1));
    default:
        a = rand_expr(depth - 1);
        return sd_expr_powi(C, a, 2);
    }
}

TEST(randomized)
{
    sd_expr *syms[5];
    sd_expr *st[3];
    int i, bad_n = 0, bad_c = 0, bad_i = 0;
    syms[0] = P("q1");
    syms[1] = P("q2");
    syms[2] = P("q3");
    syms[3] = P("m");
    syms[4] = P("l");
    st[0] = syms[0];
    st[1] = syms[1];
    st[2] = syms[2];
    for (i = 0; i < 320; i++) {
        sd_expr *e = rand_expr(4), *n, *c;
        if (!e) break;
        n = sd_expr_normal(C, e);
        c = sd_expr_compact(C, e, 3, st);
        if (!n || !num_equal(e, n, 5, syms)) bad_n++;
        if (!c || !num_equal(e, c, 5, syms)) bad_c++;
        if (n && sd_expr_normal(C, n) != n) bad_i++;
        if (c && sd_expr_normal(C, c) != n) bad_i++;
    }
    CHECK_EQ_INT(i, 320);
    CHECK_EQ_INT(bad_n, 0);
    CHECK_EQ_INT(bad_c, 0);
    CHECK_EQ_INT(bad_i, 0);
    CHECK_EQ_INT(sd_ctx_status(C), SD_OK);
}

static double now(void)
{
    struct timespec ts;
    timespec_get(&ts, TIME_UTC);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

TEST(measure)
{
    sd_expr *prod = sd_expr_int(C, 1), *n, *st[3];
    double t0, t1;
    int i;
    for (i = 1; i <= 6; i++) {
        char buf[64];
        snprintf(buf, sizeof buf, "(cos(q%d) + sin(q%d) + 1)^2", i, i);
        prod = sd_expr_mul(C, prod, P(buf));
    }
    t0 = now();
    n = sd_expr_normal(C, prod);
    t1 = now();
    CHECK(n != NULL && nterms(n) == 4096);
    printf("normal of prod_{i=1..6} (cos qi + sin qi + 1)^2: %zu terms, %.3f ms\n",
           n ? nterms(n) : 0, 1e3 * (t1 - t0));

    /* 3-link planar arm, point masses at the link ends: M = sum_k m_k J_k^T J_k */
    {
        sd_expr *px[3], *py[3], *M[3][3], *q[3];
        sd_expr *ang = sd_expr_int(C, 0), *sx = sd_expr_int(C, 0), *sy = sd_expr_int(C, 0);
        size_t tot = 0;
        int j, k;
        for (k = 0; k < 3; k++) {
            char b[32];
            snprintf(b, sizeof b, "q%d", k + 1);
            q[k] = P(b);
            st[k] = q[k];
            ang = sd_expr_add(C, ang, q[k]);
            snprintf(b, sizeof b, "a%d", k + 1);
            sx = sd_expr_add(C, sx, sd_expr_mul(C, P(b), sd_expr_cos(C, ang)));
            sy = sd_expr_add(C, sy, sd_expr_mul(C, P(b), sd_expr_sin(C, ang)));
            px[k] = sx;
            py[k] = sy;
        }
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                sd_expr *s = sd_expr_int(C, 0);
                for (k = 0; k < 3; k++) {
                    char b[32];
                    sd_expr *jx = sd_expr_mul(C, sd_expr_diff(C, px[k], q[i]), sd_expr_diff(C, px[k], q[j]));
                    sd_expr *jy = sd_expr_mul(C, sd_expr_diff(C, py[k], q[i]), sd_expr_diff(C, py[k], q[j]));
                    snprintf(b, sizeof b, "m%d", k + 1);
                    s = sd_expr_add(C, s, sd_expr_mul(C, P(b), sd_expr_add(C, jx, jy)));
                }
                M[i][j] = sd_expr_expand(C, s);
            }
        t0 = now();
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                sd_expr *nn = sd_expr_normal(C, M[i][j]);
                CHECK(nn != NULL);
                if (nn) tot += nterms(nn);
            }
        t1 = now();
        printf("normal of the 9 expanded 3-link planar M entries: %zu terms in total, %.3f ms\n", tot,
               1e3 * (t1 - t0));
        /* M11 = m1 a1^2 + m2 (a1^2 + a2^2 + 2 a1 a2 c2) + m3 (...): 3 distinct cosines */
        t0 = now();
        n = sd_expr_compact(C, M[0][0], 3, st);
        t1 = now();
        CHECK(n != NULL && sd_expr_equal(C, n, M[0][0]) == 1);
        printf("compact of M11: %zu top-level terms, %.3f ms\n", n ? nterms(n) : 0, 1e3 * (t1 - t0));
        CHECK(n != NULL && nterms(n) <= 7);
    }
}

int main(void)
{
    C = sd_ctx_new(NULL, NULL);
    if (!C) return 1;
    RUN(identities_zero);
    RUN(non_identities);
    RUN(canonical_and_idempotent);
    RUN(determinism);
    RUN(expand_plain);
    RUN(equal);
    RUN(bounded);
    RUN(compact_two_link);
    RUN(randomized);
    RUN(measure);
    if (sd_ctx_status(C) != SD_OK) fprintf(stderr, "ctx error: %s\n", sd_ctx_errmsg(C));
    sd_ctx_free(C);
    return TEST_REPORT();
}
