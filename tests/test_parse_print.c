/* tests/test_parse_print.c -- sd_parse and the text, LaTeX and C printers. */
#include "symdyn/expr.h"
#include "test.h"

#include <locale.h>
#include <stdint.h>
#include <stdlib.h>

static sd_ctx *ctx;

static sd_expr *P(const char *s)
{
    return sd_parse(ctx, s, strlen(s), NULL);
}

static sd_expr *S(const char *name) { return sd_expr_sym(ctx, name); }

/* Printed forms, in a rotating set of buffers owned by the test. */
static char outs[8][4096];
static int outi;

static const char *keep(sd_buf *b, sd_status st)
{
    char *o = outs[outi++ % 8];
    if (st != SD_OK || !b->data) snprintf(o, 4096, "<error %d: %s>", (int)st, sd_ctx_errmsg(ctx));
    else snprintf(o, 4096, "%s", b->data);
    sd_buf_free(b);
    return o;
}

static const char *text(const sd_expr *e)
{
    sd_buf b;
    sd_buf_init(&b, ctx);
    return keep(&b, sd_print_text(e, &b));
}

static const char *latex(const sd_expr *e)
{
    sd_buf b;
    sd_buf_init(&b, ctx);
    return keep(&b, sd_print_latex(e, &b));
}

static const char *cexpr(const sd_expr *e, int use_float)
{
    sd_buf b;
    sd_c_opts o;
    memset(&o, 0, sizeof o);
    o.use_float = use_float;
    sd_buf_init(&b, ctx);
    return keep(&b, sd_print_c(e, &o, &b));
}

/* Expects sd_parse(s) to fail with SD_EPARSE at line:col and a message
 * containing msg. */
static void expect_error_opts(const char *s, size_t len, const sd_parse_opts *o, int line, int col,
                              const char *msg, int lineno)
{
    int l = -1, c = -1;
    sd_expr *e = sd_parse(ctx, s, len, o);
    sd_ctx_error_pos(ctx, &l, &c);
    CHECK_MSG(e == NULL && sd_ctx_status(ctx) == SD_EPARSE && l == line && c == col &&
                  strstr(sd_ctx_errmsg(ctx), msg) != NULL,
              "line %d: input '%.40s': got status %d at %d:%d \"%s\", want %d:%d \"%s\"", lineno, s,
              (int)sd_ctx_status(ctx), l, c, sd_ctx_errmsg(ctx), line, col, msg);
    sd_ctx_clear_error(ctx);
}

#define EXPECT_ERR(s, line, col, msg) expect_error_opts(s, strlen(s), NULL, line, col, msg, __LINE__)

TEST(errors_positions)
{
    EXPECT_ERR("", 1, 1, "unexpected end of input, expected an operand");
    EXPECT_ERR("x +", 1, 4, "unexpected end of input, expected an operand");
    EXPECT_ERR("x + \n  ", 2, 3, "unexpected end of input, expected an operand");
    EXPECT_ERR("1 + * 2", 1, 5, "expected an operand");
    EXPECT_ERR("1 + 2)", 1, 6, "unbalanced ')'");
    EXPECT_ERR(")", 1, 1, "unbalanced ')'");
    EXPECT_ERR("(1 + 2", 1, 7, "expected ')'");
    EXPECT_ERR("(1 + 2 3)", 1, 8, "expected ')'");
    EXPECT_ERR("sin(x", 1, 6, "expected ')'");
    EXPECT_ERR("x +\n foo(y)", 2, 2, "unknown function 'foo'");
    EXPECT_ERR("1 + sin(x, y)", 1, 5, "sin takes 1 argument, got 2");
    EXPECT_ERR("cos()", 1, 1, "cos takes 1 argument, got 0");
    EXPECT_ERR("2*1.5abc", 1, 6, "invalid number '1.5abc'");
    EXPECT_ERR("1e", 1, 2, "invalid number '1e'");
    EXPECT_ERR("0x1F", 1, 2, "invalid number '0x1F'");
    EXPECT_ERR("1.2.3", 1, 4, "invalid number '1.2.3'");
    EXPECT_ERR("1,5", 1, 2, "',' is not a decimal point: use '.'");
    EXPECT_ERR("x*(1,5)", 1, 5, "',' is not a decimal point: use '.'");
    EXPECT_ERR("x, y", 1, 2, "unexpected ','");
    EXPECT_ERR("nan", 1, 1, "'nan'/'inf' are not numbers");
    EXPECT_ERR("1 + inf", 1, 5, "'nan'/'inf' are not numbers");
    EXPECT_ERR("NaN*x", 1, 1, "'nan'/'inf' are not numbers");
    EXPECT_ERR("-Infinity", 1, 2, "'nan'/'inf' are not numbers");
    EXPECT_ERR("x + 1e999", 1, 5, "number out of range");
    EXPECT_ERR("1e-999", 1, 1, "number out of range");
    EXPECT_ERR("x y", 1, 3, "expected an operator");
    EXPECT_ERR("2(x)", 1, 2, "expected an operator");
    EXPECT_ERR("x @ y", 1, 3, "invalid character '@'");
    EXPECT_ERR("x.y", 1, 2, "invalid character '.'");
    EXPECT_ERR("x\v", 1, 2, "invalid character 0x0b");
    EXPECT_ERR("\xc3\xa9t\xc3\xa9", 1, 1, "invalid character U+00E9");
    EXPECT_ERR("x + \xff", 1, 5, "invalid byte 0xff");
    EXPECT_ERR("x + \xc3", 1, 5, "invalid byte 0xc3"); /* truncated sequence */
    EXPECT_ERR("\xc0\x80", 1, 1, "invalid byte 0xc0");  /* overlong NUL */
    /* an embedded NUL byte: the length, not the terminator, ends the text */
    expect_error_opts("x +\0 1", 6, NULL, 1, 4, "invalid character", __LINE__);
    {
        /* opts->line/col is the position of text[0]; after a newline the
         * column restarts at 1 */
        sd_parse_opts o;
        memset(&o, 0, sizeof o);
        o.line = 10;
        o.col = 7;
        expect_error_opts("a + )", 5, &o, 10, 11, "unbalanced ')'", __LINE__);
        expect_error_opts("a +\r\n\tb b", 9, &o, 11, 4, "expected an operator", __LINE__);
        o.max_len = 8;
        expect_error_opts("x + y + z", 9, &o, 10, 15, "too long", __LINE__);
        expect_error_opts("x + y +\nz", 9, &o, 11, 1, "too long", __LINE__);
        o.max_len = 9;
        CHECK(sd_parse(ctx, "x + y + z", 9, &o) != NULL);
    }
    /* the position is the same when the error is not the first one seen by
     * the context after a clear */
    EXPECT_ERR("(((x)))))", 1, 8, "unbalanced ')'");
}

/* Other statuses keep their meaning: a builder error is not a parse error. */
TEST(errors_domain)
{
    sd_expr *e = P("x/(y - y)");
    int l, c;
    CHECK(e == NULL);
    CHECK_EQ_INT(sd_ctx_status(ctx), SD_EDOMAIN);
    sd_ctx_error_pos(ctx, &l, &c);
    CHECK(l == 1 && c == 2);
    sd_ctx_clear_error(ctx);
    CHECK(P("log(0)") == NULL);
    CHECK_EQ_INT(sd_ctx_status(ctx), SD_EDOMAIN);
    sd_ctx_clear_error(ctx);
    /* a sticky error makes the parser return NULL at once */
    sd_ctx_error(ctx, SD_EINVAL, "earlier error");
    CHECK(P("x") == NULL);
    CHECK_STR(sd_ctx_errmsg(ctx), "earlier error");
    sd_ctx_clear_error(ctx);
    CHECK(sd_parse(ctx, NULL, 0, NULL) == NULL); /* empty text */
    CHECK_EQ_INT(sd_ctx_status(ctx), SD_EPARSE);
    sd_ctx_clear_error(ctx);
}

static char *repeat_wrap(size_t n, const char *open, const char *mid, const char *close, size_t *len)
{
    size_t lo = strlen(open), lm = strlen(mid), lc = strlen(close), i;
    char *s = malloc(n * (lo + lc) + lm + 1), *p = s;
    if (!s) return NULL;
    for (i = 0; i < n; i++, p += lo) memcpy(p, open, lo);
    memcpy(p, mid, lm);
    p += lm;
    for (i = 0; i < n; i++, p += lc) memcpy(p, close, lc);
    *p = 0;
    *len = (size_t)(p - s);
    return s;
}

TEST(deep_nesting)
{
    size_t len;
    char *s;
    int l, c;
    sd_parse_opts o;
    memset(&o, 0, sizeof o);
    o.max_len = 4u << 20;
    /* 10^6 nested parentheses: an error at the first '(' too many */
    s = repeat_wrap(1000000, "(", "x", ")", &len);
    CHECK(s != NULL);
    if (s) {
        CHECK(sd_parse(ctx, s, len, &o) == NULL);
        CHECK_EQ_INT(sd_ctx_status(ctx), SD_EPARSE);
        sd_ctx_error_pos(ctx, &l, &c);
        CHECK(l == 1 && c == SD_PARSE_MAX_DEPTH + 1);
        CHECK(strstr(sd_ctx_errmsg(ctx), "nested too deeply") != NULL);
        sd_ctx_clear_error(ctx);
        free(s);
    }
    /* 10^6 nested calls and powers */
    s = repeat_wrap(1000000, "sin(", "x", ")", &len);
    CHECK(s && sd_parse(ctx, s, len, &o) == NULL && sd_ctx_status(ctx) == SD_EPARSE);
    sd_ctx_clear_error(ctx);
    free(s);
    s = repeat_wrap(1000000, "x^", "x", "", &len);
    CHECK(s && sd_parse(ctx, s, len, &o) == NULL && sd_ctx_status(ctx) == SD_EPARSE);
    sd_ctx_clear_error(ctx);
    free(s);
    s = repeat_wrap(1000000, "-(", "x", ")", &len);
    CHECK(s && sd_parse(ctx, s, len, &o) == NULL && sd_ctx_status(ctx) == SD_EPARSE);
    sd_ctx_clear_error(ctx);
    free(s);
    /* exactly the limit is fine */
    s = repeat_wrap(SD_PARSE_MAX_DEPTH, "(", "x", ")", &len);
    CHECK(s && sd_parse(ctx, s, len, NULL) == S("x"));
    free(s);
    s = repeat_wrap(SD_PARSE_MAX_DEPTH + 1, "(", "x", ")", &len);
    CHECK(s && sd_parse(ctx, s, len, NULL) == NULL);
    sd_ctx_clear_error(ctx);
    free(s);
    /* a run of signs is a loop, not nesting: 10^6 of them parse */
    s = repeat_wrap(1000000, "-", "x", "", &len);
    CHECK(s && sd_parse(ctx, s, len, &o) == S("x"));
    free(s);
    /* long flat sums and products are not nesting either */
    s = repeat_wrap(100000, "x+", "x", "", &len);
    CHECK(s && sd_parse(ctx, s, len, NULL) == sd_expr_mul(ctx, sd_expr_int(ctx, 100001), S("x")));
    free(s);
}

TEST(exact_literals)
{
    int64_t n, d;
    sd_expr *e;
    CHECK(P("0.4318") == sd_expr_rational(ctx, 2159, 5000));
    CHECK(P("1e-3") == sd_expr_rational(ctx, 1, 1000));
    CHECK(P("17.4") == sd_expr_rational(ctx, 87, 5));
    CHECK(P(".5") == sd_expr_rational(ctx, 1, 2));
    CHECK(P("2.") == sd_expr_int(ctx, 2));
    CHECK(P("2.50E+2") == sd_expr_int(ctx, 250));
    CHECK(P("0000.000") == sd_expr_int(ctx, 0));
    CHECK(P("0e999") == sd_expr_int(ctx, 0));
    CHECK(P("1000000000000000000000e-10") == sd_expr_int(ctx, 100000000000));
    CHECK(P("9223372036854775807") == sd_expr_int(ctx, INT64_MAX));
    CHECK(P("-9223372036854775807") == sd_expr_int(ctx, -INT64_MAX));
    CHECK(P("5e-19") == sd_expr_rational(ctx, 1, 2000000000000000000));
    CHECK(P("0.000000000000000001") == sd_expr_rational(ctx, 1, 1000000000000000000));
    /* beyond int64: the nearest double */
    e = P("9223372036854775808");
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) == 9223372036854775808.0);
    e = P("1e30");
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) == 1e30);
    e = P("0.1234567890123456789");
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) == 0.1234567890123456789);
    e = P("1e-300");
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) == 1e-300);
    e = P("4.9406564584124654e-324"); /* the smallest subnormal */
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) == 4.9406564584124654e-324);
    e = P("1.7976931348623157e308");
    CHECK(e && sd_expr_number_to_double(e) == 1.7976931348623157e308);
    e = P("0.4318");
    sd_expr_num_value(e, &n, &d);
    CHECK(n == 2159 && d == 5000);
    CHECK(P("pi") == sd_expr_pi(ctx));
    CHECK(P("sqrt(x)") == sd_expr_sqrt(ctx, S("x")));
    CHECK(P("sqrt(4)") == sd_expr_int(ctx, 2));
    CHECK(P("  \t\r\n x \n") == S("x"));
}

/* LC_NUMERIC with a decimal comma must change nothing. */
TEST(locale_independent)
{
    static const char *const locs[] = {"de_DE.UTF-8", "de_DE.utf8", "de_DE", "fr_FR.UTF-8", NULL};
    int i, set = 0;
    for (i = 0; locs[i] && !set; i++) set = setlocale(LC_NUMERIC, locs[i]) != NULL;
    if (!set) printf("(no decimal-comma locale installed: checked in the C locale)\n");
    {
        sd_expr *e = P("0.1234567890123456789");
        CHECK(e && sd_expr_number_to_double(e) == 0.1234567890123456789);
        CHECK(P("0.5") == sd_expr_rational(ctx, 1, 2));
        CHECK_STR(text(sd_expr_real(ctx, 0.25)), "0.25");
        CHECK_STR(cexpr(sd_expr_real(ctx, -1.5), 0), "(-1.5)");
    }
    setlocale(LC_NUMERIC, "C");
}

TEST(precedence)
{
    sd_expr *x = S("x"), *y = S("y"), *z = S("z");
    sd_expr *two = sd_expr_int(ctx, 2), *three = sd_expr_int(ctx, 3);
    CHECK(P("-x^2") == sd_expr_neg(ctx, sd_expr_pow(ctx, x, two)));
    CHECK(P("2^3^2") == sd_expr_int(ctx, 512));
    CHECK(P("x^y^z") == sd_expr_pow(ctx, x, sd_expr_pow(ctx, y, z)));
    CHECK(P("2^-1") == sd_expr_rational(ctx, 1, 2));
    CHECK(P("x^-y^2") == sd_expr_pow(ctx, x, sd_expr_neg(ctx, sd_expr_pow(ctx, y, two))));
    CHECK(P("x - y - z") == sd_expr_sub(ctx, sd_expr_sub(ctx, x, y), z));
    CHECK(P("x/y/z") == sd_expr_div(ctx, sd_expr_div(ctx, x, y), z));
    CHECK(P("x/y*z") == sd_expr_mul(ctx, sd_expr_div(ctx, x, y), z));
    CHECK(P("x + y*z") == sd_expr_add(ctx, x, sd_expr_mul(ctx, y, z)));
    CHECK(P("(x + y)*z") == sd_expr_mul(ctx, sd_expr_add(ctx, x, y), z));
    CHECK(P("-x*y") == sd_expr_neg(ctx, sd_expr_mul(ctx, x, y)));
    CHECK(P("--x") == x);
    CHECK(P("+-+x") == sd_expr_neg(ctx, x));
    CHECK(P("2*-x") == sd_expr_mul(ctx, two, sd_expr_neg(ctx, x)));
    CHECK(P("3^2*x") == sd_expr_mul(ctx, sd_expr_int(ctx, 9), x));
    CHECK(P("x^2^-1") == sd_expr_sqrt(ctx, x));
    CHECK(P("-2^2") == sd_expr_int(ctx, -4));
    CHECK(P("(-2)^2") == sd_expr_int(ctx, 4));
    CHECK(P("sin(x)^2") == sd_expr_powi(ctx, sd_expr_sin(ctx, x), 2));
    CHECK(P("1 - 2 + 3") == two);
    CHECK(P("x^3/x") == sd_expr_pow(ctx, x, two));
    CHECK(P("2*x*3") == sd_expr_mul(ctx, sd_expr_int(ctx, 6), x));
    CHECK(P("exp(x)*log(y)*tan(z)*abs(x)*sign(y)") ==
          sd_expr_mul_n(ctx, 5,
                        (sd_expr *[]){sd_expr_func(ctx, SD_FN_EXP, x),
                                      sd_expr_func(ctx, SD_FN_LOG, y),
                                      sd_expr_func(ctx, SD_FN_TAN, z),
                                      sd_expr_func(ctx, SD_FN_ABS, x),
                                      sd_expr_func(ctx, SD_FN_SIGN, y)}));
    (void)three;
}

/* ---- resolver ---- */

static int resolve(void *ud, const char *name, size_t len, sd_expr **out)
{
    sd_ctx *c = ud;
    if (len == 1 && (name[0] == 'x' || name[0] == 'y')) {
        *out = sd_expr_sym(c, name[0] == 'x' ? "q0" : "q1");
        return 0;
    }
    if (len == 3 && memcmp(name, "inf", 3) == 0) {
        *out = sd_expr_int(c, 1000);
        return 0;
    }
    return 1;
}

TEST(resolver)
{
    sd_parse_opts o;
    memset(&o, 0, sizeof o);
    o.resolve = resolve;
    o.resolve_ud = ctx;
    CHECK(sd_parse(ctx, "x + y", 5, &o) == sd_expr_add(ctx, S("q0"), S("q1")));
    CHECK(sd_parse(ctx, "inf", 3, &o) == sd_expr_int(ctx, 1000)); /* mapped: allowed */
    CHECK(sd_parse(ctx, "pi", 2, &o) == sd_expr_pi(ctx));         /* pi is never resolved */
    expect_error_opts("x + x_dot", 9, &o, 1, 5, "unknown symbol 'x_dot'", __LINE__);
    expect_error_opts("nan", 3, &o, 1, 1, "'nan'/'inf' are not numbers", __LINE__);
}

/* ---- round trip ---- */

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static uint32_t rnd(uint32_t n)
{
    return (uint32_t)(test_rng_next(&rng_state) >> 32) % n;
}

static sd_expr *rnd_expr(int depth)
{
    static const char *const syms[] = {"x", "y", "theta1", "theta1_dot", "m2", "I_m"};
    int k = depth <= 0 ? (int)rnd(3) : (int)rnd(11);
    switch (k) {
    case 0:
    case 1: return S(syms[rnd(6)]);
    case 2: {
        int64_t d = (int64_t)rnd(4) + 1;
        return rnd(6) == 0 ? sd_expr_pi(ctx) : sd_expr_rational(ctx, (int64_t)rnd(11) - 5, d);
    }
    case 3:
    case 4: return sd_expr_add(ctx, rnd_expr(depth - 1), rnd_expr(depth - 1));
    case 5: return sd_expr_sub(ctx, rnd_expr(depth - 1), rnd_expr(depth - 1));
    case 6:
    case 7: return sd_expr_mul(ctx, rnd_expr(depth - 1), rnd_expr(depth - 1));
    case 8: {
        static const int64_t en[] = {2, 3, -1, -2, 1, -1, 3, 5, -5};
        static const int64_t ed[] = {1, 1, 1, 1, 2, 2, 2, 1, 3};
        uint32_t i = rnd(10);
        if (i == 9) return sd_expr_pow(ctx, rnd_expr(depth - 1), rnd_expr(depth - 1));
        return sd_expr_pow(ctx, rnd_expr(depth - 1), sd_expr_rational(ctx, en[i], ed[i]));
    }
    case 9: return sd_expr_div(ctx, rnd_expr(depth - 1), rnd_expr(depth - 1));
    default: return sd_expr_func(ctx, (sd_fn)rnd(SD_FN_COUNT), rnd_expr(depth - 1));
    }
}

TEST(round_trip_random)
{
    int i, made = 0, ok = 0, shown = 0;
    for (i = 0; made < 1500 && i < 20000; i++) {
        sd_expr *e = rnd_expr(1 + (int)rnd(4)), *back;
        const char *t;
        if (!e) { /* 0^-1, log(0), ...: draw again */
            sd_ctx_clear_error(ctx);
            continue;
        }
        made++;
        t = text(e);
        back = P(t);
        if (back == e) ok++;
        else if (shown++ < 10)
            fprintf(stderr, "round trip: '%s' -> '%s' (%s)\n", t, back ? text(back) : "NULL",
                    sd_ctx_errmsg(ctx));
        sd_ctx_clear_error(ctx);
    }
    CHECK(made >= 1000);
    CHECK_EQ_INT(ok, made);
}

TEST(round_trip_edges)
{
    static const char *const cases[] = {
        "1/2*m*l^2*theta_dot^2", "x - y", "-x", "-x^2", "x/y", "-3/(2*y)", "x^(2/3)",
        "x^(-y)", "(x + y)^(3/2)", "1/sqrt(x)", "sqrt(2)", "2^x", "(-2)^x", "(1/2)^x",
        "x^(y^z)", "sin(x)^2", "1 - cos(q)", "-1 + x", "-(x + y)^2", "pi", "-pi*x",
        "exp(-x)", "sign(x - 1)*abs(x)", "2*m2*a1*a2*cos(theta2)", "(x^y)^(1/2)",
        "x^(3/2)/y^(1/2)", "9223372036854775807/2*x", "-(a + b)/t", "(-a - b)/t",
        "17/(4*(a - b))", "x/(4*(a - b))", "1/(4*(a - b)*c)", "-3*(a + b)*c", "x*-y/-z"};
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sd_expr *e = P(cases[i]);
        const char *t = e ? text(e) : "NULL";
        CHECK_MSG(e && P(t) == e, "'%s' printed as '%s' (%s)", cases[i], t, sd_ctx_errmsg(ctx));
        sd_ctx_clear_error(ctx);
    }
    /* readable forms */
    CHECK_STR(text(P("x + -1*y")), "x - y");
    CHECK_STR(text(P("x*y^-1")), "x/y");
    CHECK_STR(text(P("m2*a1*a2*cos(theta2)*2")), "2*a1*a2*m2*cos(theta2)");
    CHECK_STR(text(P("m*l^2/2")), "1/2*l^2*m");
    CHECK_STR(text(P("3*x/(2*y)")), "3/2*x/y");
    CHECK_STR(text(P("3/(2*y*z)")), "3/(2*y*z)");
    CHECK_STR(text(P("x^(1/2)")), "sqrt(x)");
    CHECK_STR(text(P("-x^2")), "-x^2");
    CHECK_STR(text(P("sin(theta1 + theta2)")), "sin(theta1 + theta2)");
    CHECK_STR(text(P("x^-2")), "1/x^2");
    CHECK_STR(text(P("x^(-y)")), "x^(-y)");
    CHECK_STR(text(P("-2^x")), "-2^x");
    {
        sd_expr *e = sd_expr_mul(ctx, sd_expr_rational(ctx, 17, 4),
                                 sd_expr_powi(ctx, sd_expr_sub(ctx, S("a"), S("b")), -1));
        CHECK_STR(text(e), "17/4/(a - b)");
        CHECK(P(text(e)) == e);
    }
}

/* Reals print with 17 digits and come back to the same value (possibly as
 * the exact decimal). */
TEST(round_trip_reals)
{
    static const double vals[] = {0.1,       -0.1,     1.0 / 3.0, 2.5,    1e-300, 1e300,
                                  -123.456,  6.02214076e23, 4.9406564584124654e-324,
                                  3.141592653589793, 1e-5,  0.30000000000000004};
    size_t i;
    int j;
    for (i = 0; i < sizeof vals / sizeof vals[0]; i++) {
        sd_expr *r = sd_expr_real(ctx, vals[i]);
        const char *t = text(r);
        sd_expr *back = P(t);
        double v = back ? sd_expr_number_to_double(back) : 0.0;
        CHECK_MSG(back && sd_expr_is_number(back), "'%s'", t);
        CHECK_MSG(v == vals[i] || fabs(v - vals[i]) <= fabs(nextafter(vals[i], 0.0) - vals[i]),
                  "%.17g printed '%s' read %.17g", vals[i], t, v);
    }
    /* pseudo-random doubles over many magnitudes */
    for (j = 0; j < 300; j++) {
        double v = ((double)rnd(1u << 30) / (double)(1u << 30) + 0.5) * pow(10.0, (int)rnd(60) - 30);
        sd_expr *back = P(text(sd_expr_real(ctx, v)));
        double w = back ? sd_expr_number_to_double(back) : 0.0;
        CHECK_MSG(w == v || fabs(w - v) <= fabs(nextafter(v, 0.0) - v), "%.17g read %.17g", v, w);
    }
    /* a real inside an expression */
    {
        sd_expr *e = sd_expr_mul(ctx, sd_expr_real(ctx, 2.5), S("x"));
        CHECK_STR(text(e), "2.5*x");
        CHECK(P(text(e)) == sd_expr_mul(ctx, sd_expr_rational(ctx, 5, 2), S("x")));
        CHECK_STR(text(sd_expr_add(ctx, S("x"), sd_expr_real(ctx, -0.5))), "-0.5 + x");
    }
}

/* ---- LaTeX ---- */

TEST(latex_golden)
{
    static const char *const cases[][2] = {
        {"1/2*m*l^2*theta_dot^2", "\\frac{1}{2} l^{2} m \\dot{\\theta}^{2}"},
        {"theta1", "\\theta_{1}"},
        {"theta_l + I_m + J_l + k_r + m1 + a12", "I_{m} + J_{l} + a_{12} + k_{r} + m_{1} + \\theta_{l}"},
        {"theta1_dot*theta2_ddot", "\\dot{\\theta}_{1} \\ddot{\\theta}_{2}"},
        {"Im + Omega + Alpha + x_dot", "\\mathit{Alpha} + \\mathit{Im} + \\Omega + \\dot{x}"},
        {"m*l^2*theta1_ddot + m*g*l*sin(theta1)", "l^{2} m \\ddot{\\theta}_{1} + g l m \\sin\\theta_{1}"},
        {"sin(theta1)^2", "\\sin^{2}\\theta_{1}"},
        {"cos(theta1 + theta2)", "\\cos\\left(\\theta_{1} + \\theta_{2}\\right)"},
        {"sin(q)*x^y", "\\sin q \\, x^{y}"},
        {"2*m2*a1*a2*cos(theta2)", "2 a_{1} a_{2} m_{2} \\cos\\theta_{2}"},
        {"x/(2*y)", "\\frac{x}{2 y}"},
        {"1/sqrt(x + 1)", "\\frac{1}{\\sqrt{1 + x}}"},
        {"(a + b)/c", "\\frac{a + b}{c}"},
        {"(a + b)*c", "c \\left(a + b\\right)"},
        {"x - 2*y", "x - 2 y"},
        {"-x/2", "-\\frac{1}{2} x"},
        {"3*2^(1/3)", "3 \\cdot 2^{1/3}"},
        {"pi*r^2", "\\pi r^{2}"},
        {"abs(x)^2 + sign(x)", "\\operatorname{sgn} x + \\left|x\\right|^{2}"},
        {"exp(-x)*log(y)", "\\exp\\left(-x\\right) \\ln y"},
        {"x^(-y)", "x^{-y}"},
        {"(x + y)^(3/2)", "\\left(x + y\\right)^{3/2}"},
        {"k_theta*I_link", "I_{\\mathrm{link}} k_{\\theta}"},
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sd_expr *e = P(cases[i][0]);
        CHECK_MSG(e != NULL, "%s", cases[i][0]);
        if (e) CHECK_STR(latex(e), cases[i][1]);
    }
    CHECK_STR(latex(sd_expr_real(ctx, 1.5e-10)), "1.5 \\cdot 10^{-10}");
    CHECK_STR(latex(sd_expr_rational(ctx, -1, 3)), "-\\frac{1}{3}");
}

/* Issue 13: every name prints as valid LaTeX ('_' only as "\\_" or a
 * subscript "_{"; braces balanced) and two different names never print the
 * same. */
TEST(latex_names_injective)
{
    static const char *const names[] = {
        "_", "__", "_a", "a_", "theta__", "theta1", "theta_1", "theta", "A", "Alpha", "o",
        "omicron", "tau1", "tau_1", "tau", "m_link", "m_linK", "mlink", "I_m", "Im", "I_m1",
        "I_1m", "a12", "a_12", "a1_2", "a_1_2", "x_dot", "x_dot_dot", "x__dot", "theta1_dot",
        "theta_1_dot", "theta_1_ddot", "k_theta", "ktheta", "k_theta1", "Gamma", "gamma_2",
        "w1", "w_1", "q1_dot", "q1_ddot"};
    static const char *const fixed[][2] = {
        {"_", "\\mathit{\\_}"},
        {"theta__", "\\mathit{theta\\_\\_}"},
        {"theta_1", "\\mathit{theta\\_1}"},
        {"theta1", "\\theta_{1}"},
        {"Alpha", "\\mathit{Alpha}"},
        {"__ddot", "\\ddot{\\mathit{\\_}}"},
        {"theta_1_dot", "\\dot{\\mathit{theta\\_1}}"},
        {"m_link", "m_{\\mathrm{link}}"},
    };
    char *out[sizeof names / sizeof names[0]];
    size_t i, j;
    for (i = 0; i < sizeof names / sizeof names[0]; i++) {
        sd_expr *e = sd_expr_sym(ctx, names[i]);
        const char *t;
        int depth = 0;
        CHECK_MSG(e != NULL, "%s", names[i]);
        t = e ? latex(e) : "";
        if (!t) t = "";
        out[i] = malloc(strlen(t) + 1);
        if (!out[i]) return;
        memcpy(out[i], t, strlen(t) + 1);
        for (j = 0; out[i][j]; j++) {
            if (out[i][j] == '{') depth++;
            if (out[i][j] == '}') depth--;
            CHECK_MSG(depth >= 0, "%s -> %s", names[i], out[i]);
            if (out[i][j] == '_')
                CHECK_MSG((j > 0 && out[i][j - 1] == '\\') || out[i][j + 1] == '{', "%s -> %s",
                          names[i], out[i]);
        }
        CHECK_MSG(depth == 0, "%s -> %s", names[i], out[i]);
    }
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        for (j = 0; j < i; j++)
            CHECK_MSG(strcmp(out[i], out[j]) != 0, "%s and %s both print %s", names[i], names[j],
                      out[i]);
    for (i = 0; i < sizeof names / sizeof names[0]; i++) free(out[i]);
    for (i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
        sd_expr *e = sd_expr_sym(ctx, fixed[i][0]);
        CHECK(e != NULL);
        if (e) CHECK_STR(latex(e), fixed[i][1]);
    }
}

/* ---- C ---- */

TEST(c_golden)
{
    static const char *const cases[][2] = {
        {"1/2*m*l^2*theta_dot^2", "0.5*l*l*m*theta_dot*theta_dot"},
        {"x - y", "x - y"},
        {"-x", "-x"},
        {"x/y^2", "x/(y*y)"},
        {"1/x^4", "1.0/(x*x*x*x)"},
        {"x^5", "pow(x, 5.0)"},
        {"x^-5", "1.0/pow(x, 5.0)"},
        {"sqrt(x)/sqrt(y)", "sqrt(x)/sqrt(y)"},
        {"x/3", "(1.0/3.0)*x"},
        {"0.4318*x - 17.4", "-17.4 + 0.4318*x"},
        {"sin(q1)*cos(q2) + tan(x) + exp(y) + log(z)", "tan(x) + exp(y) + log(z) + sin(q1)*cos(q2)"},
        {"abs(x)", "fabs(x)"},
        {"sign(x)", "((x) > 0.0 ? 1.0 : ((x) < 0.0 ? -1.0 : 0.0))"},
        {"x^y", "pow(x, y)"},
        {"(a + b)^2*c", "c*(a + b)*(a + b)"},
        {"c/(a + b)", "c/(a + b)"},
        {"x^(3/2)", "pow(x, 1.5)"},
        {"2*pi", "2.0*3.141592653589793"},
        {"pi*x", "3.141592653589793*x"},
    };
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sd_expr *e = P(cases[i][0]);
        CHECK_MSG(e != NULL, "%s", cases[i][0]);
        if (e) CHECK_STR(cexpr(e, 0), cases[i][1]);
    }
    CHECK_STR(cexpr(P("sin(q)^2/(2*m) - 3"), 1), "-3.0f + 0.5f*sinf(q)*sinf(q)/m");
    /* An integer exponent without an exact literal (issue 11, item 3):
     * pow(q, 9007199254740993.0) is pow(q, 2^53), even, so q^k lost its sign
     * for q < 0.  Exact parts instead, the parity in the last one. */
    CHECK_STR(cexpr(P("q^9007199254740993"), 0), "pow(q, 9007199254740992.0)*q");
    CHECK_STR(cexpr(P("q^9007199254740994"), 0), "pow(q, 9007199254740994.0)");
    CHECK_STR(cexpr(P("q^9007199254741001"), 0), "pow(q, 9007199254741000.0)*q");
    CHECK_STR(cexpr(P("q^9223372036854775807"), 0),
              "pow(q, 9223372036854774784.0)*pow(q, 1023.0)");
    CHECK_STR(cexpr(P("2/q^9007199254740995"), 0),
              "2.0/(pow(q, 9007199254740994.0)*q)");
    CHECK_STR(cexpr(P("q^16777217"), 1), "powf(q, 16777216.0f)*q");
    CHECK_STR(cexpr(P("q^16777217"), 0), "pow(q, 16777217.0)");
    CHECK_STR(cexpr(P("q^9223372036854775807"), 1),
              "powf(q, 9223371487098961920.0f)*powf(q, 549755781120.0f)*powf(q, 32767.0f)");
    CHECK_STR(cexpr(P("sign(x)"), 1), "((x) > 0.0f ? 1.0f : ((x) < 0.0f ? -1.0f : 0.0f))");
}

TEST(c_number)
{
    sd_buf b;
    static const struct {
        int64_t n, d;
        int fl;
        const char *want;
    } cases[] = {{3, 1, 0, "3.0"},       {3, 1, 1, "3.0f"},          {-3, 1, 0, "(-3.0)"},
                 {1, 2, 0, "0.5"},       {87, 5, 1, "17.4f"},        {2159, 5000, 0, "0.4318"},
                 {1, 3, 0, "(1.0/3.0)"}, {-2, 3, 1, "(-(2.0f/3.0f))"}, {0, 1, 0, "0.0"},
                 {1, 1024, 0, "0.0009765625"}};
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sd_buf_init(&b, ctx);
        sd_print_c_number(sd_expr_rational(ctx, cases[i].n, cases[i].d), &(sd_c_opts){.use_float = cases[i].fl}, &b);
        CHECK_STR(b.data, cases[i].want);
        sd_buf_free(&b);
    }
    sd_buf_init(&b, ctx);
    sd_print_c_number(sd_expr_real(ctx, 0.1), NULL, &b);
    CHECK(b.data && strtod(b.data, NULL) == 0.1);
    sd_buf_free(&b);
    sd_buf_init(&b, ctx);
    CHECK_EQ_INT(sd_print_c_number(sd_expr_real(ctx, -2.5), &(sd_c_opts){.use_float = 1}, &b), SD_OK);
    CHECK_STR(b.data, "(-2.5f)");
    sd_buf_free(&b);
    /* its one error channel, as every printer's: the status, and the
     * message in the context */
    sd_buf_init(&b, ctx);
    CHECK_EQ_INT(sd_print_c_number(sd_expr_sym(ctx, "x"), NULL, &b), SD_EINVAL);
    CHECK(strstr(sd_ctx_errmsg(ctx), "not a number") != NULL);
    CHECK_EQ_INT(b.len, 0);
    sd_ctx_clear_error(ctx);
    CHECK_EQ_INT(sd_print_c_number(NULL, NULL, &b), SD_EINVAL);
    sd_ctx_clear_error(ctx);
    CHECK_EQ_INT(sd_print_c_number(sd_expr_int(ctx, 1), NULL, NULL), SD_EINVAL);
    sd_buf_free(&b);
    /* the shortest decimal that reads back (issue 13) */
    {
        static const struct {
            double v;
            int fl;
            const char *want;
        } sh[] = {{0.0792, 0, "0.0792"}, {0.8, 1, "0.8f"}, {0.1, 0, "0.1"},
                  {0.30000000000000004, 0, "0.30000000000000004"}, {1.0 / 3.0, 1, "0.33333333f"},
                  {1.0 / 3.0, 0, "0.3333333333333333"}, {1e-300, 0, "1e-300"}};
        for (i = 0; i < sizeof sh / sizeof sh[0]; i++) {
            sd_buf_init(&b, ctx);
            sd_print_c_number(sd_expr_real(ctx, sh[i].v), &(sd_c_opts){.use_float = sh[i].fl}, &b);
            CHECK_STR(b.data, sh[i].want);
            sd_buf_free(&b);
        }
    }
}

/* Float mode: every literal ends in f and every call is the float one. */
static int float_clean(const char *s)
{
    static const char *const calls[] = {"sin(", "cos(", "tan(", "exp(", "log(", "sqrt(", "fabs(", "pow("};
    size_t i;
    const char *p;
    for (i = 0; i < sizeof calls / sizeof calls[0]; i++) {
        for (p = strstr(s, calls[i]); p; p = strstr(p + 1, calls[i]))
            if (p == s || !((p[-1] >= 'a' && p[-1] <= 'z') || p[-1] == '_')) return 0;
    }
    for (p = s; *p; p++) {
        if ((*p >= '0' && *p <= '9') || (*p == '.' && p[1] >= '0' && p[1] <= '9')) {
            if (p > s && ((p[-1] >= 'a' && p[-1] <= 'z') || (p[-1] >= 'A' && p[-1] <= 'Z') ||
                          p[-1] == '_'))
                continue; /* a digit of an identifier such as q1 */
            while ((*p >= '0' && *p <= '9') || *p == '.' || *p == 'e' || *p == 'E' ||
                   ((*p == '-' || *p == '+') && (p[-1] == 'e' || p[-1] == 'E')))
                p++;
            if (*p != 'f') return 0;
        } else if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '_') {
            while ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '_' ||
                   (*p >= '0' && *p <= '9'))
                p++;
            p--;
        }
    }
    return 1;
}

TEST(c_float_mode)
{
    int i, n = 0;
    CHECK(!float_clean("sin(x)"));
    CHECK(!float_clean("2.0*x"));
    CHECK(!float_clean("1e-05*x"));
    CHECK(float_clean("sinf(q1)*2.0f*x + 1e-05f"));
    for (i = 0; i < 300; i++) {
        sd_expr *e = rnd_expr(3);
        const char *c;
        if (!e) {
            sd_ctx_clear_error(ctx);
            continue;
        }
        if (rnd(4) == 0) e = sd_expr_mul(ctx, e, sd_expr_real(ctx, 1.25e-7));
        c = cexpr(e, 1);
        n++;
        CHECK_MSG(float_clean(c), "%s", c);
        CHECK_MSG(strstr(cexpr(e, 0), "f") == NULL || strstr(text(e), "f") != NULL ||
                      strstr(cexpr(e, 0), "fabs") != NULL,
                  "%s", cexpr(e, 0));
    }
    CHECK(n > 200);
}

static const char *cname(void *ud, const sd_expr *sym)
{
    (void)ud;
    if (strcmp(sd_expr_name(sym), "q1") == 0) return "q[0]";
    if (strcmp(sd_expr_name(sym), "q1_dot") == 0) return "qd[0]";
    return NULL;
}

TEST(c_symbols)
{
    sd_buf b;
    sd_c_opts o;
    memset(&o, 0, sizeof o);
    o.sym_name = cname;
    sd_buf_init(&b, ctx);
    CHECK_EQ_INT(sd_print_c(P("q1_dot^2*sin(q1)"), &o, &b), SD_OK);
    CHECK_STR(b.data, "qd[0]*qd[0]*sin(q[0])");
    b.len = 0;
    CHECK_EQ_INT(sd_print_c(P("q1 + m"), &o, &b), SD_EINVAL);
    CHECK(strstr(sd_ctx_errmsg(ctx), "'m'") != NULL);
    sd_ctx_clear_error(ctx);
    sd_buf_free(&b);
    sd_buf_init(&b, ctx);
    CHECK_EQ_INT(sd_print_text(NULL, &b), SD_EINVAL);
    CHECK_EQ_INT(sd_print_latex(NULL, &b), SD_EINVAL);
    CHECK_EQ_INT(sd_print_c(NULL, NULL, &b), SD_EINVAL);
    sd_ctx_clear_error(ctx);
    sd_buf_free(&b);
}

/* Deeply built expressions are refused by the printers, not a crash. */
TEST(print_depth)
{
    sd_expr *e = S("x");
    sd_buf b;
    int i;
    for (i = 0; i < 5000; i++) e = sd_expr_func(ctx, SD_FN_EXP, e);
    sd_buf_init(&b, ctx);
    CHECK_EQ_INT(sd_print_text(e, &b), SD_EINVAL);
    sd_ctx_clear_error(ctx);
    sd_buf_free(&b);
}

int main(void)
{
    ctx = sd_ctx_new(NULL, NULL);
    if (!ctx) return 1;
    RUN(errors_positions);
    RUN(errors_domain);
    RUN(deep_nesting);
    RUN(exact_literals);
    RUN(locale_independent);
    RUN(precedence);
    RUN(resolver);
    RUN(round_trip_random);
    RUN(round_trip_edges);
    RUN(round_trip_reals);
    RUN(latex_golden);
    RUN(latex_names_injective);
    RUN(c_golden);
    RUN(c_number);
    RUN(c_float_mode);
    RUN(c_symbols);
    RUN(print_depth);
    sd_ctx_free(ctx);
    return TEST_REPORT();
}
