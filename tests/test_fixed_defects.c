/* tests/test_fixed_defects.c -- regression tests of defects found by the
 * fuzzers and the hostile-input catalogue (docs/fuzzing.md), one TEST per
 * defect, each failing before its fix.  (The reproducers themselves are
 * replayed by test_fuzz_regressions; the deep-nesting one runs in
 * test_hostile under a small stack.)
 * Run from the repository root (ctest does). */
#define _POSIX_C_SOURCE 200809L
#include <locale.h>
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include "expr/numfmt.h"
#include "symdyn/symdyn.h"
#include "fixture.h"

/* number.c: floor(p/q) of a rational exponent computed -p + q - 1, which
 * overflows (UB) for p near INT64_MIN or large q; with wrapping arithmetic
 * the floor, and so the value, came out wrong.  a^(p/q) must have the value
 * of pow(a, p/q).  (Found while writing this test: rat_pow_int's double
 * fallback for a negative integer exponent used -k.) */
TEST(rational_exponent_floor)
{
    static const struct {
        int64_t a, p, q;
    } c[] = {
        {2, -4882810707839605963LL, 4882812500000000000LL}, /* the fuzzer's numbers */
        {3, -9223372036854775807LL, 9223372036854775806LL},
        {2, -9223372036854775807LL, 3}, /* floor * q is below INT64_MIN */
        {5, -7, 2},
        {7, 7, 3},
        /* a negative integer power past int64 is done in doubles: it used
         * the negated exponent there, so 2^-100 was 2^100 */
        {2, -100, 1},
        {2, -201, 2},
        {3, -9223372036854775807LL, 1},
    };
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        CHECK(ctx != NULL);
        if (!ctx) return;
        sd_expr *k = sd_expr_rational(ctx, c[i].p, c[i].q);
        sd_expr *e = sd_expr_pow(ctx, sd_expr_int(ctx, c[i].a), k);
        double v = 0, want = pow((double)c[i].a, (double)c[i].p / (double)c[i].q);
        CHECK_MSG(e != NULL, "%lld^(%lld/%lld): %s", (long long)c[i].a, (long long)c[i].p,
                  (long long)c[i].q, sd_ctx_errmsg(ctx));
        if (e) {
            CHECK_EQ_INT(sd_expr_eval(ctx, e, 0, NULL, NULL, &v), SD_OK);
            /* a result that underflows to 0 is fine when the true value is
             * below the double range */
            CHECK_MSG(fabs(v - want) <= 1e-9 * fabs(want) || (want < 1e-300 && v < 1e-300),
                      "%lld^(%lld/%lld) = %.17g, expected %.17g", (long long)c[i].a,
                      (long long)c[i].p, (long long)c[i].q, v, want);
        }
        sd_ctx_free(ctx);
    }
}

/* An allocator that fails every allocation (not frees) from the armed-th
 * one on. */
typedef struct failing {
    long armed; /* 0: never fail; n: calls n, n+1, ... fail */
    long calls;
} failing;

static void *failing_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    failing *f = ud;
    (void)osize;
    if (nsize == 0) {
        free(ptr);
        return NULL;
    }
    if (f->armed && ++f->calls >= f->armed) return NULL;
    return realloc(ptr, nsize);
}

/* model_file.c: running out of memory while reading the FILE was reported
 * as SD_EIO "cannot read the file"; it must be SD_ENOMEM. */
TEST(model_file_out_of_memory)
{
    int saw_enomem = 0, succeeded = 0;
    for (long n = 1; n <= 400 && !succeeded; n++) {
        failing f = {0, 0};
        sd_ctx *ctx = sd_ctx_new(failing_alloc, &f);
        CHECK(ctx != NULL);
        if (!ctx) return;
        f.armed = n;
        sd_model *m = sd_model_load(ctx, "examples/lecture/planar2.sdm");
        sd_status st = sd_ctx_status(ctx);
        if (m) {
            succeeded = 1;
        } else {
            CHECK_MSG(st == SD_ENOMEM, "allocation %ld failing: status %d (%s), expected SD_ENOMEM",
                      n, (int)st, sd_ctx_errmsg(ctx));
            if (st == SD_ENOMEM) saw_enomem++;
        }
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
    CHECK_MSG(saw_enomem > 0 && succeeded, "enomem runs %d, succeeded %d", saw_enomem, succeeded);
    /* the file that does not exist is still an I/O error */
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    CHECK(ctx != NULL);
    if (ctx) {
        CHECK(sd_model_load(ctx, "tests/hostile/no_such_file.sdm") == NULL);
        CHECK_EQ_INT(sd_ctx_status(ctx), SD_EIO);
        sd_ctx_free(ctx);
    }
}

/* The library's messages used printf's %g, which follows LC_NUMERIC: a
 * program that sets a German locale got "(-2,5)".  Numbers in messages must
 * always have a '.'. */
TEST(messages_locale_independent)
{
    static const char *const comma[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "nl_NL.UTF-8",
                                        "ru_RU.UTF-8", "de_DE"};
    test_locale loc;
    if (!test_locale_begin(&loc, comma, sizeof comma / sizeof comma[0], "de_DE")) {
        printf("no decimal-comma locale available: locale part skipped\n");
    } else {
        static const char text[] = "model npd\ncoord q\nframe f : rotz(q)\n"
                                   "body b frame f mass 1 inertia 1, 1, -2.5, 0, 0, 0\n";
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        CHECK(ctx != NULL);
        if (ctx) {
            /* (a warning since issue 13: real robot files carry such tensors) */
            sd_model *m = sd_model_read(ctx, "npd.sdm", text, sizeof text - 1);
            CHECK(m != NULL && sd_model_nwarnings(m) == 1);
            CHECK_MSG(m && strstr(sd_model_warning(m, 0),
                                  "negative principal moment (principal moments 1, 1, -2.5)") != NULL,
                      "%s", m ? sd_model_warning(m, 0) : sd_ctx_errmsg(ctx));
            sd_model_free(m);
            sd_ctx_clear_error(ctx);
            /* a real argument that makes exp overflow */
            sd_expr *e = sd_expr_func(ctx, SD_FN_EXP, sd_expr_real(ctx, 1000.5));
            CHECK(e == NULL);
            CHECK_EQ_INT(sd_ctx_status(ctx), SD_EOVERFLOW);
            CHECK_MSG(strstr(sd_ctx_errmsg(ctx), "exp(1000.5) overflows") != NULL, "%s",
                      sd_ctx_errmsg(ctx));
            sd_ctx_free(ctx);
        }
    }
    test_locale_end(&loc);
}

/* model_file.c: a DH key without a value ("a = 1 alpha") was reported as
 * "unexpected 'alpha', expected an operator". */
TEST(dh_key_without_value)
{
    static const struct {
        const char *stmt;
        const char *msg;
        int col;
    } c[] = {
        {"dh standard frame f1 coord q1 a = 1 alpha", "value for DH parameter 'alpha'", 37},
        {"dh standard frame f1 coord q1 alpha a = 1", "value for DH parameter 'alpha'", 31},
        {"dh standard frame f1 coord q1 a = alpha = 1", "value for DH parameter 'a'", 31},
        {"dh standard frame f1 coord q1 a =", "value for DH parameter 'a'", 31},
        {"dh modified frame f1 coord q1 d = 0.5 offset = 1 theta", "parameter 'theta'", 50},
        /* a parameter called alpha is an ordinary name in an expression */
        {"dh standard frame f1 coord q1 a = 2*alpha", NULL, 0},
    };
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        char text[512];
        snprintf(text, sizeof text, "model dh\ncoord q1\n%s\nparam alpha = 1\n", c[i].stmt);
        if (!c[i].msg)
            snprintf(text, sizeof text, "model dh\ncoord q1\nparam alpha = 1\n%s\n", c[i].stmt);
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        CHECK(ctx != NULL);
        if (!ctx) return;
        sd_model *m = sd_model_read(ctx, "dh.sdm", text, strlen(text));
        int line = 0, col = 0;
        sd_ctx_error_pos(ctx, &line, &col);
        if (c[i].msg) {
            CHECK_MSG(m == NULL, "accepted: %s", c[i].stmt);
            CHECK_EQ_INT(sd_ctx_status(ctx), SD_EPARSE);
            CHECK_MSG(strstr(sd_ctx_errmsg(ctx), c[i].msg) != NULL, "%s: \"%s\" lacks \"%s\"",
                      c[i].stmt, sd_ctx_errmsg(ctx), c[i].msg);
            CHECK_MSG(line == 3 && col == c[i].col, "%s: position %d:%d, expected 3:%d",
                      c[i].stmt, line, col, c[i].col);
        } else {
            CHECK_MSG(m != NULL, "%s: %s", c[i].stmt, sd_ctx_errmsg(ctx));
        }
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
}

/* Found by fuzz_model (fuzz/regressions/model/slow_power_expansion.sdm, 28 s
 * in the inertia symmetry check): the normal form expanded (sum)^k by k
 * multiplications, five million for (0.003 + ...)^5000050, and m*(q + 1)^20000
 * took minutes unbounded; then (0.3 + cos q)^2805 took 1.8 s by squaring.
 * Now powers above 2 are expanded only while the
 * number of terms they can have stays small, by squaring beyond k = 64;
 * otherwise the sum stays an atom to the power k.  Checked on the results,
 * not on time: small DAGs, and identities still decided. */
TEST(power_expansion_bounded)
{
    static const char *const zero[] = {
        "m*(q + 1)^30000 - m*(1 + q)^29999*(q + 1)",
        "m*(q + 1)^3 - m*(q^3 + 3*q^2 + 3*q + 1)",
        "m*(q + 1)^70 - m*(q + 1)^69*(1 + q)",
        "m*(cos(q)^2 + sin(q)^2 + x)^5000000 - m*(1 + x)^5000000",
    };
    static const char *const small[] = {
        "m*(q + 1)^20000", "m*(0.5 + 1e-300*cos(q))^5000050", "m*(a + b + c + d)^400",
        "m*(0.3 + cos(q))^2805",
    };
    size_t i;
    for (i = 0; i < sizeof zero / sizeof zero[0]; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_expr *e = ctx ? sd_parse(ctx, zero[i], strlen(zero[i]), NULL) : NULL;
        sd_expr *n = e ? sd_expr_normal(ctx, e) : NULL;
        CHECK_MSG(n != NULL && sd_expr_is_zero(n), "%s is not 0", zero[i]);
        sd_ctx_free(ctx);
    }
    for (i = 0; i < sizeof small / sizeof small[0]; i++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_expr *e = ctx ? sd_parse(ctx, small[i], strlen(small[i]), NULL) : NULL;
        sd_expr *n = e ? sd_expr_normal(ctx, e) : NULL;
        sd_expr *b = e ? sd_expr_normal_bounded(ctx, e, 4000) : NULL;
        CHECK_MSG(n != NULL && sd_expr_dag_size(ctx, n) < 100, "%s: normal form of %zu nodes",
                  small[i], n ? sd_expr_dag_size(ctx, n) : 0);
        CHECK_MSG(b != NULL && sd_expr_dag_size(ctx, b) < 100, "%s: bounded form of %zu nodes",
                  small[i], b ? sd_expr_dag_size(ctx, b) : 0);
        sd_ctx_free(ctx);
    }
}

/* codegen_c.c: the generator rewrote each byte of the locale's decimal point
 * to '.', so with a two-byte point (LC_NUMERIC=ps_AF.UTF-8) it emitted
 * `p->k = 0..1234567`, which is not C.  Numbers go through the library's
 * one locale-proof formatter now.  The formatter's rewriting is checked on
 * a printf result with a two-byte point everywhere; the whole generator
 * under the real locale where localedef can build it. */
TEST(codegen_multibyte_decimal_point)
{
    char out[SD__FMT_DOUBLE_MAX];
    int has_point = 0;
    size_t n = sd__c_locale_number("0\xd9\xab" "1234567", out, sizeof out, &has_point);
    CHECK_MSG(strcmp(out, "0.1234567") == 0, "%s", out);
    CHECK_EQ_INT((int)n, 9);
    CHECK(has_point);
    sd__c_locale_number("-1\xd9\xab" "5e-07", out, sizeof out, &has_point);
    CHECK_MSG(strcmp(out, "-1.5e-07") == 0, "%s", out);

    /* ps_AF's decimal point is U+066B, two bytes in UTF-8 */
    static const char *const multibyte[] = {"ps_AF.UTF-8", "ps_AF.utf8"};
    test_locale loc;
    if (!test_locale_begin(&loc, multibyte, 2, "ps_AF")) {
        printf("no multi-byte decimal point locale: generator part not run\n");
    } else {
        static const char text[] = "model mb\ncoord q\nparam k = 0.1234567, h = 0.375\n"
                                   "point p mass k at h*cos(q), 0.3*sin(q), 0\n";
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = ctx ? sd_model_read(ctx, "mb.sdm", text, sizeof text - 1) : NULL;
        sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
        CHECK_MSG(d != NULL, "%s", ctx ? sd_ctx_errmsg(ctx) : "no context");
        if (d) {
            sd_buf b;
            sd_buf_init(&b, ctx);
            CHECK_EQ_INT(sd_codegen_c(d, NULL, &b), SD_OK);
            CHECK_MSG(b.data && strstr(b.data, "0.1234567") != NULL, "no 0.1234567 in the header");
            CHECK_MSG(b.data && strstr(b.data, "..") == NULL, "'..' in the header");
            CHECK_MSG(b.data && strstr(b.data, "\xd9\xab") == NULL, "the locale's point in the header");
            sd_buf_free(&b);
        }
        sd_dynamics_free(d);
        sd_model_free(m);
        sd_ctx_free(ctx);
    }
    test_locale_end(&loc);
}

/* urdf.c: sd_model_read_urdf opened "-" as a file of that name although
 * model.h promises standard input, as for sd_model_read.  Both readers
 * share the library's one file reader now. */
TEST(urdf_dash_is_stdin)
{
    const char *path = "examples/robots/cartpole.urdf";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *want = ctx ? sd_model_read_urdf(ctx, path, NULL, 0) : NULL;
    CHECK_MSG(want != NULL, "%s", ctx ? sd_ctx_errmsg(ctx) : "no context");
    if (!freopen(path, "rb", stdin)) {
        CHECK_MSG(0, "cannot reopen stdin on %s", path);
    } else {
        sd_model *m = sd_model_read_urdf(ctx, "-", NULL, 0);
        CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
        if (m && want) {
            CHECK_EQ_INT((int)sd_model_ncoords(m), (int)sd_model_ncoords(want));
            CHECK_EQ_INT((int)sd_model_nparams(m), (int)sd_model_nparams(want));
        }
        sd_model_free(m);
    }
    sd_model_free(want);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(rational_exponent_floor);
    RUN(model_file_out_of_memory);
    RUN(messages_locale_independent);
    RUN(dh_key_without_value);
    RUN(power_expansion_bounded);
    RUN(codegen_multibyte_decimal_point);
    RUN(urdf_dash_is_stdin);
    return TEST_REPORT();
}
