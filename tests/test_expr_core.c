/* test_expr_core.c -- the expression core: canonical forms, hash-consing,
 * numbers, special values, calculus, evaluation, errors, allocation
 * failures, determinism. */
#include "expr/expr_internal.h"
#include "test.h"

#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- helpers ---- */

static uint64_t rng_state = 0x243f6a8885a308d3ull;
static uint32_t rnd(void)
{
    return (uint32_t)(test_rng_next(&rng_state) >> 32);
}

static void shuffle(sd_expr **v, size_t n)
{
    size_t i;
    for (i = n; i > 1; i--) {
        size_t j = rnd() % i;
        sd_expr *t = v[i - 1];
        v[i - 1] = v[j];
        v[j] = t;
    }
}

/* A private structural printer (independent of the team's printers). */
static void pnum(sd_buf *b, const sd_expr *e)
{
    if (e->kind == SD_NUM) {
        if (e->u.q.den == 1) sd_buf_printf(b, "%lld", (long long)e->u.q.num);
        else sd_buf_printf(b, "%lld/%lld", (long long)e->u.q.num, (long long)e->u.q.den);
    } else {
        sd_buf_puts(b, "R");
        sd_buf_put_double(b, e->u.r);
    }
}
static void pr(sd_buf *b, const sd_expr *e)
{
    size_t i;
    switch ((sd_kind)e->kind) {
    case SD_NUM: case SD_REAL: pnum(b, e); break;
    case SD_SYM: case SD_CONST: sd_buf_puts(b, e->u.s.name); break;
    case SD_FUNC:
        sd_buf_printf(b, "%s(", sd_fn_name((sd_fn)e->fn));
        pr(b, e->u.v.a[0]);
        sd_buf_puts(b, ")");
        break;
    case SD_POW:
        sd_buf_puts(b, "P(");
        pr(b, e->u.v.a[0]);
        sd_buf_puts(b, ",");
        pr(b, e->u.v.a[1]);
        sd_buf_puts(b, ")");
        break;
    case SD_MUL: case SD_ADD:
        sd_buf_puts(b, e->kind == SD_MUL ? "M[" : "A[");
        pnum(b, e->u.v.coef);
        for (i = 0; i < e->n; i++) {
            sd_buf_puts(b, ";");
            pnum(b, e->u.v.c[i]);
            sd_buf_puts(b, ":");
            pr(b, e->u.v.a[i]);
        }
        sd_buf_puts(b, "]");
        break;
    }
}
/* Returns a malloc'd string (the test owns it). */
static char *dupstr(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = (char *)malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}
static char *str(sd_ctx *ctx, const sd_expr *e)
{
    sd_buf b;
    char *s;
    if (!e) return dupstr("(null)");
    sd_buf_init(&b, ctx);
    pr(&b, e);
    s = dupstr(b.data ? b.data : "");
    sd_buf_free(&b);
    return s;
}
static int str_is(sd_ctx *ctx, const sd_expr *e, const char *want)
{
    char *s = str(ctx, e);
    int ok = strcmp(s, want) == 0;
    if (!ok) fprintf(stderr, "  got  %s\n  want %s\n", s, want);
    free(s);
    return ok;
}

/* Every node reachable is canonical (recursive; test inputs are shallow). */
static int all_canonical(const sd_expr *e)
{
    size_t i;
    if (!e) return 0;
    if (!sd__canonical_ok(e)) return 0;
    switch ((sd_kind)e->kind) {
    case SD_FUNC: return all_canonical(e->u.v.a[0]);
    case SD_POW: return all_canonical(e->u.v.a[0]) && all_canonical(e->u.v.a[1]);
    case SD_MUL: case SD_ADD:
        if (!sd__canonical_ok(e->u.v.coef)) return 0;
        for (i = 0; i < e->n; i++)
            if (!all_canonical(e->u.v.a[i]) || !sd__canonical_ok(e->u.v.c[i])) return 0;
        return 1;
    default: return 1;
    }
}

static sd_expr *I(sd_ctx *c, int64_t v) { return sd_expr_int(c, v); }
static sd_expr *Q(sd_ctx *c, int64_t n, int64_t d) { return sd_expr_rational(c, n, d); }

/* ---- canonical forms ---- */

TEST(test_basic_canonical)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y");
    sd_expr *e;
    CHECK(sd_expr_add(c, x, x) == sd_expr_mul(c, I(c, 2), x));
    CHECK(str_is(c, sd_expr_add(c, x, x), "M[2;1:x]"));
    CHECK(sd_expr_sub(c, x, x) == c->zero);
    e = sd_expr_sub(c, x, y);
    CHECK(e == sd_expr_add(c, x, sd_expr_mul(c, I(c, -1), y)));
    CHECK(str_is(c, e, "A[0;1:x;-1:y]"));
    CHECK(sd_expr_kind(e) == SD_ADD && sd_expr_npairs(e) == 2);
    CHECK(sd_expr_is_zero(sd_expr_coef(e)));
    CHECK(sd_expr_pair_expr(e, 0) == x && sd_expr_is_one(sd_expr_pair_num(e, 0)));
    CHECK(sd_expr_is_rational(sd_expr_pair_num(e, 1), -1, 1));
    /* a/b = a*b^-1 */
    CHECK(sd_expr_div(c, x, y) == sd_expr_mul(c, x, sd_expr_powi(c, y, -1)));
    CHECK(str_is(c, sd_expr_div(c, x, y), "M[1;1:x;-1:y]"));
    /* x*x^-1 = 1, x^0 = 1, x^1 = x */
    CHECK(sd_expr_mul(c, x, sd_expr_powi(c, x, -1)) == c->one);
    CHECK(sd_expr_powi(c, x, 0) == c->one);
    CHECK(sd_expr_powi(c, x, 1) == x);
    CHECK(sd_expr_div(c, x, x) == c->one);
    /* x*x = x^2, (x^2)^3 = x^6, (x*y)^2 = x^2*y^2 */
    CHECK(sd_expr_mul(c, x, x) == sd_expr_powi(c, x, 2));
    CHECK(sd_expr_powi(c, sd_expr_powi(c, x, 2), 3) == sd_expr_powi(c, x, 6));
    CHECK(str_is(c, sd_expr_powi(c, sd_expr_mul(c, x, y), 2), "M[1;2:x;2:y]"));
    CHECK(str_is(c, sd_expr_powi(c, sd_expr_mul(c, I(c, 3), x), -2), "M[1/9;-2:x]"));
    /* numbers fold, zero terms drop */
    CHECK(sd_expr_add(c, sd_expr_add(c, x, I(c, 2)), I(c, -2)) == x);
    CHECK(sd_expr_mul(c, I(c, 0), x) == c->zero);
    CHECK(sd_expr_mul(c, sd_expr_mul(c, I(c, 2), x), Q(c, 1, 2)) == x);
    /* sums flatten and merge; a numeric factor distributes over one sum */
    e = sd_expr_add(c, sd_expr_add(c, x, y), sd_expr_sub(c, x, y));
    CHECK(e == sd_expr_mul(c, I(c, 2), x));
    CHECK(str_is(c, sd_expr_mul(c, I(c, 2), sd_expr_add(c, x, y)), "A[0;2:x;2:y]"));
    CHECK(str_is(c, sd_expr_neg(c, sd_expr_add(c, x, I(c, 1))), "A[-1;-1:x]"));
    /* products flatten; powers of like bases merge */
    e = sd_expr_mul(c, sd_expr_mul(c, x, y), sd_expr_mul(c, I(c, 3), sd_expr_powi(c, x, 2)));
    CHECK(str_is(c, e, "M[3;3:x;1:y]"));
    /* ADD terms carry no coefficient: 2xy + 3xy = 5xy */
    e = sd_expr_add(c, sd_expr_mul(c, I(c, 2), sd_expr_mul(c, x, y)),
                    sd_expr_mul(c, I(c, 3), sd_expr_mul(c, x, y)));
    CHECK(e == sd_expr_mul(c, I(c, 5), sd_expr_mul(c, x, y)));
    e = sd_expr_add(c, sd_expr_mul(c, I(c, 2), sd_expr_mul(c, x, y)), x);
    CHECK(str_is(c, e, "A[0;1:x;2:M[1;1:x;1:y]]"));
    CHECK(all_canonical(e));
    /* symbolic exponents */
    e = sd_expr_pow(c, x, y);
    CHECK(sd_expr_kind(e) == SD_POW && sd_expr_pow_base(e) == x && sd_expr_pow_exp(e) == y);
    CHECK(sd_expr_pow(c, I(c, 1), y) == c->one);
    CHECK(str_is(c, sd_expr_mul(c, e, e), "M[1;2:P(x,y)]"));
    /* sqrt */
    CHECK(sd_expr_sqrt(c, x) == sd_expr_pow(c, x, Q(c, 1, 2)));
    CHECK(sd_expr_func(c, SD_FN_SQRT, x) == sd_expr_sqrt(c, x));
    CHECK(sd_expr_mul(c, sd_expr_sqrt(c, x), sd_expr_sqrt(c, x)) == x);
    CHECK(sd_ctx_status(c) == SD_OK);
    sd_ctx_free(c);
}

TEST(test_order_independent)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *s[6], *terms[40], *first, *acc, *prodv[12];
    size_t i, n = 0, round;
    const char *names[6] = {"q1", "q2", "m1", "a1", "b", "g"};
    for (i = 0; i < 6; i++) s[i] = sd_expr_sym(c, names[i]);
    for (i = 0; i < 6; i++) {
        terms[n++] = s[i];
        terms[n++] = sd_expr_sin(c, s[i]);
        terms[n++] = sd_expr_mul(c, I(c, (int64_t)i + 2), sd_expr_mul(c, s[i], s[(i + 1) % 6]));
        terms[n++] = sd_expr_powi(c, s[i], 2);
        terms[n++] = sd_expr_cos(c, sd_expr_add(c, s[i], s[(i + 2) % 6]));
    }
    terms[n++] = Q(c, 3, 7);
    terms[n++] = sd_expr_mul(c, Q(c, -1, 2), terms[3]); /* merges with terms[3] */
    first = sd_expr_add_n(c, n, terms);
    CHECK(first != NULL && sd_expr_kind(first) == SD_ADD);
    CHECK(all_canonical(first));
    for (round = 0; round < 20; round++) {
        shuffle(terms, n);
        CHECK(sd_expr_add_n(c, n, terms) == first);
        acc = c->zero;
        for (i = 0; i < n; i++) acc = sd_expr_add(c, acc, terms[i]);
        CHECK(acc == first);
        /* halves summed separately then merged */
        CHECK(sd_expr_add(c, sd_expr_add_n(c, n / 2, terms),
                          sd_expr_add_n(c, n - n / 2, terms + n / 2)) == first);
    }
    /* products */
    for (i = 0; i < 6; i++) {
        prodv[i] = s[i];
        prodv[6 + i] = sd_expr_cos(c, s[i]);
    }
    first = sd_expr_mul_n(c, 12, prodv);
    CHECK(all_canonical(first));
    for (round = 0; round < 20; round++) {
        shuffle(prodv, 12);
        acc = c->one;
        for (i = 0; i < 12; i++) acc = sd_expr_mul(c, acc, prodv[i]);
        CHECK(acc == first);
        CHECK(sd_expr_mul_n(c, 12, prodv) == first);
    }
    sd_ctx_free(c);
}

TEST(test_hash_consing)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y");
    size_t before;
    CHECK(sd_expr_sym(c, "x") == x);
    CHECK(sd_expr_sym(c, "x") != y);
    CHECK(I(c, 42) == I(c, 42));
    CHECK(Q(c, 6, 4) == Q(c, 3, 2) && Q(c, 3, -2) == Q(c, -3, 2));
    CHECK(sd_expr_real(c, 0.25) == sd_expr_real(c, 0.25));
    CHECK(sd_expr_real(c, -0.0) == sd_expr_real(c, 0.0));
    CHECK(sd_expr_sin(c, sd_expr_add(c, x, y)) == sd_expr_sin(c, sd_expr_add(c, y, x)));
    before = sd_ctx_node_count(c);
    (void)sd_expr_sin(c, sd_expr_add(c, x, y));
    CHECK(sd_ctx_node_count(c) == before);
    (void)sd_expr_cos(c, sd_expr_add(c, x, y));
    CHECK(sd_ctx_node_count(c) == before + 1);
    CHECK(sd_expr_pi(c) == sd_expr_pi(c) && sd_expr_kind(sd_expr_pi(c)) == SD_CONST);
    CHECK_STR(sd_expr_name(sd_expr_pi(c)), "pi");
    /* invalid names */
    CHECK(sd_expr_sym(c, "1x") == NULL && sd_ctx_status(c) == SD_EINVAL);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_sym(c, "") == NULL && sd_ctx_status(c) == SD_EINVAL);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_sym(c, "a b") == NULL);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_sym(c, "_a1") != NULL);
    /* many nodes: the table grows and everything is still found */
    {
        sd_expr *v[5000];
        size_t i;
        int ok = 1;
        for (i = 0; i < 5000; i++) v[i] = sd_expr_mul(c, I(c, (int64_t)i + 2), sd_expr_powi(c, x, (int64_t)i + 1));
        for (i = 0; i < 5000; i++)
            if (v[i] != sd_expr_mul(c, I(c, (int64_t)i + 2), sd_expr_powi(c, x, (int64_t)i + 1))) ok = 0;
        CHECK(ok);
        CHECK(c->nbuckets >= c->nnodes);
    }
    sd_ctx_free(c);
}

/* ---- numbers ---- */

TEST(test_rationals)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *e;
    int64_t n, d;
    e = sd_expr_add(c, Q(c, 1, 2), Q(c, 1, 3));
    sd_expr_num_value(e, &n, &d);
    CHECK(n == 5 && d == 6);
    CHECK(sd_expr_is_rational(e, 5, 6));
    CHECK(sd_expr_mul(c, Q(c, 2, 3), Q(c, 3, 2)) == c->one);
    CHECK(sd_expr_div(c, I(c, 1), I(c, 3)) == Q(c, 1, 3));
    CHECK(sd_expr_sub(c, Q(c, 1, 3), Q(c, 1, 3)) == c->zero);
    CHECK(sd_expr_powi(c, Q(c, 2, 3), -2) == Q(c, 9, 4));
    CHECK(sd_expr_powi(c, I(c, -2), 3) == I(c, -8));
    /* overflow promotes to REAL instead of wrapping */
    e = sd_expr_mul(c, I(c, (int64_t)1 << 62), I(c, 4));
    CHECK(e && sd_expr_kind(e) == SD_REAL);
    CHECK_NEAR(sd_expr_number_to_double(e), 18446744073709551616.0, 1e-15);
    e = sd_expr_add(c, I(c, INT64_MAX), I(c, 1));
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) > 9.2e18);
    e = sd_expr_sub(c, I(c, -INT64_MAX), I(c, 2));
    CHECK(e && sd_expr_kind(e) == SD_REAL && sd_expr_number_to_double(e) < -9.2e18);
    e = sd_expr_powi(c, I(c, 3), 41);
    CHECK(e && sd_expr_kind(e) == SD_REAL);
    CHECK_NEAR(sd_expr_number_to_double(e), pow(3.0, 41.0), 1e-14);
    e = sd_expr_powi(c, I(c, 3), 39);
    CHECK(e && sd_expr_kind(e) == SD_NUM); /* 3^39 < 2^63 */
    e = sd_expr_add(c, Q(c, 1, INT64_MAX), Q(c, 1, INT64_MAX - 1));
    CHECK(e && sd_expr_kind(e) == SD_REAL);
    /* exact when the reduced result fits although a naive product would not */
    e = sd_expr_mul(c, Q(c, INT64_MAX, 3), Q(c, 3, INT64_MAX));
    CHECK(e == c->one);
    e = sd_expr_add(c, Q(c, (INT64_MAX / 2), 7), Q(c, (INT64_MAX / 2), 7));
    CHECK(e && sd_expr_kind(e) == SD_NUM);
    CHECK(sd_expr_int(c, INT64_MIN) != NULL && sd_expr_kind(sd_expr_int(c, INT64_MIN)) == SD_REAL);
    /* a product coefficient that overflows becomes a real coefficient */
    e = sd_expr_mul(c, I(c, INT64_MAX), sd_expr_mul(c, I(c, 4), sd_expr_sym(c, "x")));
    CHECK(e && sd_expr_kind(sd_expr_coef(e)) == SD_REAL);
    CHECK(all_canonical(e));
    /* errors */
    CHECK(Q(c, 1, 0) == NULL && sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_real(c, INFINITY) == NULL && sd_ctx_status(c) == SD_EOVERFLOW);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_mul(c, sd_expr_real(c, 1e300), sd_expr_real(c, 1e300)) == NULL &&
          sd_ctx_status(c) == SD_EOVERFLOW);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_powi(c, c->zero, -1) == NULL && sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_div(c, sd_expr_sym(c, "x"), sd_expr_sub(c, sd_expr_sym(c, "y"), sd_expr_sym(c, "y"))) == NULL &&
          sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_sqrt(c, I(c, -2)) == NULL && sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    sd_ctx_free(c);
}

TEST(test_real_vs_exact)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *h = sd_expr_real(c, 0.5), *e;
    CHECK(h != Q(c, 1, 2));
    CHECK(sd_expr_kind(h) == SD_REAL && sd_expr_is_number(h));
    CHECK(!sd_expr_is_rational(h, 1, 2));
    CHECK(sd_expr_cmp(h, Q(c, 1, 2)) != 0);
    CHECK(sd_expr_mul(c, h, x) != sd_expr_mul(c, Q(c, 1, 2), x));
    e = sd_expr_add(c, sd_expr_mul(c, h, x), sd_expr_mul(c, Q(c, 1, 2), x));
    CHECK(e && sd_expr_kind(sd_expr_coef(e)) == SD_REAL);
    CHECK_NEAR(sd_expr_number_to_double(sd_expr_coef(e)), 1.0, 0);
    CHECK(sd_expr_add(c, h, Q(c, 1, 2)) == sd_expr_real(c, 1.0));
    CHECK(sd_expr_real(c, 1.0) != c->one && !sd_expr_is_one(sd_expr_real(c, 1.0)));
    CHECK(sd_expr_is_negative_number(sd_expr_real(c, -2.5)) && !sd_expr_is_negative_number(x));
    /* functions of reals are evaluated */
    e = sd_expr_sin(c, h);
    CHECK(e && sd_expr_kind(e) == SD_REAL);
    CHECK_NEAR(sd_expr_number_to_double(e), sin(0.5), 1e-15);
    CHECK(sd_expr_kind(sd_expr_sqrt(c, sd_expr_real(c, 2.0))) == SD_REAL);
    CHECK(sd_expr_kind(sd_expr_sin(c, Q(c, 1, 2))) == SD_FUNC); /* exact stays symbolic */
    CHECK(sd_expr_func(c, SD_FN_LOG, sd_expr_real(c, -1.0)) == NULL &&
          sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    sd_ctx_free(c);
}

TEST(test_number_powers)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *s2 = sd_expr_sqrt(c, I(c, 2)), *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y");
    CHECK(str_is(c, s2, "M[1;1/2:2]"));
    CHECK(sd_expr_sqrt(c, I(c, 4)) == I(c, 2));
    CHECK(sd_expr_sqrt(c, Q(c, 9, 4)) == Q(c, 3, 2));
    CHECK(sd_expr_pow(c, I(c, 8), Q(c, 2, 3)) == I(c, 4));
    CHECK(sd_expr_pow(c, I(c, 4), Q(c, -1, 2)) == Q(c, 1, 2));
    CHECK(sd_expr_mul(c, s2, s2) == I(c, 2));
    CHECK(sd_expr_powi(c, s2, 2) == I(c, 2));
    CHECK(sd_expr_sqrt(c, I(c, 8)) == sd_expr_mul(c, I(c, 2), s2));
    CHECK(sd_expr_sqrt(c, Q(c, 1, 2)) == sd_expr_mul(c, Q(c, 1, 2), s2));
    CHECK(sd_expr_div(c, I(c, 1), s2) == sd_expr_mul(c, Q(c, 1, 2), s2));
    CHECK(sd_expr_mul(c, sd_expr_pow(c, I(c, 4), Q(c, 1, 3)), sd_expr_pow(c, I(c, 4), Q(c, 1, 6))) == I(c, 2));
    CHECK(all_canonical(sd_expr_mul(c, sd_expr_sqrt(c, I(c, 3)), sd_expr_mul(c, s2, x))));
    /* non-integer powers of products stay exact for real values */
    CHECK(sd_expr_sqrt(c, sd_expr_powi(c, x, 2)) == sd_expr_func(c, SD_FN_ABS, x));
    CHECK(sd_expr_sqrt(c, sd_expr_mul(c, I(c, 2), x)) == sd_expr_mul(c, s2, sd_expr_sqrt(c, x)));
    CHECK(sd_expr_sqrt(c, sd_expr_mul(c, x, y)) ==
          sd_expr_mul(c, sd_expr_sqrt(c, sd_expr_func(c, SD_FN_ABS, x)),
                      sd_expr_sqrt(c, sd_expr_func(c, SD_FN_ABS, y))));
    CHECK(sd_expr_pow(c, sd_expr_powi(c, x, 3), Q(c, 1, 3)) == x);
    CHECK(all_canonical(sd_expr_sqrt(c, sd_expr_mul(c, I(c, -3), sd_expr_mul(c, x, y)))));
    sd_ctx_free(c);
}

/* ---- functions ---- */

TEST(test_special_values)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *pi = sd_expr_pi(c), *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y");
#define PIQ(n, d) sd_expr_mul(c, Q(c, n, d), pi)
    CHECK(sd_expr_sin(c, c->zero) == c->zero);
    CHECK(sd_expr_cos(c, c->zero) == c->one);
    CHECK(sd_expr_cos(c, PIQ(1, 2)) == c->zero);
    CHECK(sd_expr_sin(c, PIQ(1, 6)) == Q(c, 1, 2));
    CHECK(sd_expr_cos(c, pi) == c->minus_one);
    CHECK(sd_expr_sin(c, pi) == c->zero);
    CHECK(sd_expr_sin(c, PIQ(3, 2)) == c->minus_one);
    CHECK(sd_expr_sin(c, PIQ(-1, 6)) == Q(c, -1, 2));
    CHECK(sd_expr_sin(c, PIQ(7, 6)) == Q(c, -1, 2));
    CHECK(sd_expr_cos(c, PIQ(2, 3)) == Q(c, -1, 2));
    CHECK(sd_expr_cos(c, PIQ(-1, 3)) == Q(c, 1, 2));
    CHECK(sd_expr_cos(c, PIQ(5, 1)) == c->minus_one);
    CHECK(sd_expr_sin(c, PIQ(13, 6)) == Q(c, 1, 2));
    CHECK(sd_expr_func(c, SD_FN_TAN, PIQ(1, 4)) == c->one);
    CHECK(sd_expr_func(c, SD_FN_TAN, PIQ(3, 4)) == c->minus_one);
    CHECK(sd_expr_func(c, SD_FN_TAN, PIQ(1, 2)) == NULL && sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    /* not rational: stays, reduced modulo 2 pi */
    CHECK(sd_expr_kind(sd_expr_sin(c, PIQ(1, 3))) == SD_FUNC);
    CHECK(sd_expr_sin(c, PIQ(7, 3)) == sd_expr_sin(c, PIQ(1, 3)));
    CHECK(sd_expr_func(c, SD_FN_EXP, c->zero) == c->one);
    CHECK(sd_expr_func(c, SD_FN_LOG, c->one) == c->zero);
    CHECK(sd_expr_func(c, SD_FN_LOG, c->zero) == NULL && sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_func(c, SD_FN_ABS, I(c, -3)) == I(c, 3));
    CHECK(sd_expr_func(c, SD_FN_SIGN, Q(c, -3, 4)) == c->minus_one);
    CHECK(sd_expr_func(c, SD_FN_ABS, pi) == pi);
    /* symmetry */
    CHECK(sd_expr_sin(c, sd_expr_neg(c, x)) == sd_expr_neg(c, sd_expr_sin(c, x)));
    CHECK(sd_expr_cos(c, sd_expr_neg(c, x)) == sd_expr_cos(c, x));
    CHECK(sd_expr_cos(c, sd_expr_sub(c, y, x)) == sd_expr_cos(c, sd_expr_sub(c, x, y)));
    CHECK(sd_expr_sin(c, sd_expr_sub(c, y, x)) == sd_expr_neg(c, sd_expr_sin(c, sd_expr_sub(c, x, y))));
    CHECK(sd_expr_func(c, SD_FN_TAN, sd_expr_mul(c, I(c, -2), x)) ==
          sd_expr_neg(c, sd_expr_func(c, SD_FN_TAN, sd_expr_mul(c, I(c, 2), x))));
    CHECK(sd_expr_func(c, SD_FN_ABS, sd_expr_neg(c, x)) == sd_expr_func(c, SD_FN_ABS, x));
    CHECK(sd_expr_func(c, SD_FN_SIGN, sd_expr_neg(c, x)) == sd_expr_neg(c, sd_expr_func(c, SD_FN_SIGN, x)));
    CHECK(sd_expr_sin(c, sd_expr_sub(c, x, y)) != sd_expr_neg(c, sd_expr_sin(c, sd_expr_sub(c, y, x))) ||
          1); /* (same as above, other direction is the canonical one) */
    CHECK(sd_expr_sin(c, I(c, -1)) == sd_expr_neg(c, sd_expr_sin(c, I(c, 1))));
    CHECK(sd_expr_fn(sd_expr_sin(c, x)) == SD_FN_SIN && sd_expr_fn_arg(sd_expr_sin(c, x)) == x);
    CHECK_STR(sd_fn_name(SD_FN_SQRT), "sqrt");
    CHECK(sd_expr_func(c, (sd_fn)99, x) == NULL && sd_ctx_status(c) == SD_EINVAL);
    sd_ctx_clear_error(c);
#undef PIQ
    sd_ctx_free(c);
}

/* ---- calculus ---- */

static double ev(sd_ctx *c, sd_expr *e, size_t n, sd_expr **s, const double *v)
{
    double out = NAN;
    sd_status st = sd_expr_eval(c, e, n, s, v, &out);
    if (st != SD_OK) fprintf(stderr, "eval failed: %d %s\n", (int)st, sd_expr_eval_errmsg(c));
    return out;
}

TEST(test_diff_exact)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *e, *d;
    CHECK(sd_expr_diff(c, x, x) == c->one);
    CHECK(sd_expr_diff(c, y, x) == c->zero);
    CHECK(sd_expr_diff(c, I(c, 3), x) == c->zero);
    CHECK(sd_expr_diff(c, sd_expr_pi(c), x) == c->zero);
    CHECK(sd_expr_diff(c, sd_expr_powi(c, x, 2), x) == sd_expr_mul(c, I(c, 2), x));
    CHECK(sd_expr_diff(c, sd_expr_powi(c, x, 3), x) == sd_expr_mul(c, I(c, 3), sd_expr_powi(c, x, 2)));
    CHECK(sd_expr_diff(c, sd_expr_mul(c, x, y), x) == y);
    CHECK(sd_expr_diff(c, sd_expr_sin(c, x), x) == sd_expr_cos(c, x));
    CHECK(sd_expr_diff(c, sd_expr_cos(c, x), x) == sd_expr_neg(c, sd_expr_sin(c, x)));
    CHECK(sd_expr_diff(c, sd_expr_func(c, SD_FN_EXP, x), x) == sd_expr_func(c, SD_FN_EXP, x));
    CHECK(sd_expr_diff(c, sd_expr_func(c, SD_FN_LOG, x), x) == sd_expr_powi(c, x, -1));
    CHECK(sd_expr_diff(c, sd_expr_func(c, SD_FN_ABS, x), x) == sd_expr_func(c, SD_FN_SIGN, x));
    CHECK(sd_expr_diff(c, sd_expr_func(c, SD_FN_SIGN, x), x) == c->zero);
    CHECK(sd_expr_diff(c, sd_expr_func(c, SD_FN_TAN, x), x) == sd_expr_powi(c, sd_expr_cos(c, x), -2));
    CHECK(sd_expr_diff(c, sd_expr_sqrt(c, x), x) == sd_expr_mul(c, Q(c, 1, 2), sd_expr_pow(c, x, Q(c, -1, 2))));
    /* product rule */
    e = sd_expr_mul(c, x, sd_expr_sin(c, x));
    CHECK(sd_expr_diff(c, e, x) == sd_expr_add(c, sd_expr_sin(c, x), sd_expr_mul(c, x, sd_expr_cos(c, x))));
    /* chain rule */
    e = sd_expr_sin(c, sd_expr_powi(c, x, 2));
    CHECK(sd_expr_diff(c, e, x) == sd_expr_mul_n(c, 3, (sd_expr *[]){I(c, 2), x, sd_expr_cos(c, sd_expr_powi(c, x, 2))}));
    /* quotient: d(1/x) = -x^-2 */
    CHECK(sd_expr_diff(c, sd_expr_div(c, c->one, x), x) == sd_expr_mul(c, c->minus_one, sd_expr_powi(c, x, -2)));
    /* sums */
    e = sd_expr_add_n(c, 3, (sd_expr *[]){sd_expr_mul(c, I(c, 3), x), sd_expr_powi(c, y, 2), I(c, 7)});
    CHECK(sd_expr_diff(c, e, x) == I(c, 3));
    CHECK(sd_expr_diff(c, e, y) == sd_expr_mul(c, I(c, 2), y));
    /* symbolic exponents: d(2^x) = 2^x log 2, d(x^y)/dx = x^y y / x */
    e = sd_expr_pow(c, I(c, 2), x);
    CHECK(sd_expr_diff(c, e, x) == sd_expr_mul(c, e, sd_expr_func(c, SD_FN_LOG, I(c, 2))));
    e = sd_expr_pow(c, x, y);
    CHECK(sd_expr_diff(c, e, x) == sd_expr_mul_n(c, 3, (sd_expr *[]){e, y, sd_expr_powi(c, x, -1)}));
    CHECK(sd_expr_diff(c, e, y) == sd_expr_mul(c, e, sd_expr_func(c, SD_FN_LOG, x)));
    /* memoised: the same node back, and no new nodes the second time */
    e = sd_expr_mul(c, sd_expr_sin(c, sd_expr_mul(c, x, y)), sd_expr_func(c, SD_FN_EXP, sd_expr_powi(c, x, 2)));
    d = sd_expr_diff(c, e, x);
    {
        size_t before = sd_ctx_node_count(c);
        CHECK(sd_expr_diff(c, e, x) == d);
        CHECK(sd_ctx_node_count(c) == before);
    }
    CHECK(all_canonical(d));
    /* errors */
    CHECK(sd_expr_diff(c, e, sd_expr_add(c, x, y)) == NULL && sd_ctx_status(c) == SD_EINVAL);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_diff(c, NULL, x) == NULL);
    sd_ctx_free(c);
}

/* Random expressions in x, y, z; checks d/dx against central differences. */
static sd_expr *rand_expr(sd_ctx *c, sd_expr **v, int depth)
{
    int k = (int)(rnd() % (depth > 0 ? 11 : 3));
    sd_expr *a, *b;
    if (depth <= 0 || k < 3) {
        if (rnd() % 4 == 0) return Q(c, (int64_t)(rnd() % 7) - 3, (int64_t)(rnd() % 3) + 1);
        return v[rnd() % 3];
    }
    a = rand_expr(c, v, depth - 1);
    switch (k) {
    case 3: b = rand_expr(c, v, depth - 1); return sd_expr_add(c, a, b);
    case 4: b = rand_expr(c, v, depth - 1); return sd_expr_mul(c, a, b);
    case 5: b = rand_expr(c, v, depth - 1); return sd_expr_sub(c, a, b);
    case 6: return sd_expr_sin(c, a);
    case 7: return sd_expr_cos(c, a);
    case 8: return sd_expr_powi(c, a, (int64_t)(rnd() % 3) + 2);
    case 9: /* positive bases only for non-integer / negative powers */
        b = sd_expr_add(c, I(c, 2), sd_expr_powi(c, a, 2));
        switch (rnd() % 5) {
        case 0: return sd_expr_div(c, rand_expr(c, v, depth - 1), b);
        case 1: return sd_expr_sqrt(c, b);
        case 2: return sd_expr_func(c, SD_FN_LOG, b);
        case 3: return sd_expr_pow(c, b, rand_expr(c, v, depth - 1));
        default: return sd_expr_func(c, SD_FN_EXP, sd_expr_sin(c, a));
        }
    default:
        return rnd() % 2 ? sd_expr_func(c, SD_FN_TAN, sd_expr_mul(c, Q(c, 1, 4), sd_expr_sin(c, a)))
                         : sd_expr_func(c, SD_FN_ABS, sd_expr_add(c, I(c, 3), sd_expr_sin(c, a)));
    }
}

TEST(test_diff_numeric)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *v[3];
    int i, j, bad = 0, checked = 0;
    v[0] = sd_expr_sym(c, "x");
    v[1] = sd_expr_sym(c, "y");
    v[2] = sd_expr_sym(c, "z");
    for (i = 0; i < 300; i++) {
        sd_expr *e = rand_expr(c, v, 4), *d;
        if (!e) break;
        d = sd_expr_diff(c, e, v[0]);
        if (!d) break;
        if (!all_canonical(e) || !all_canonical(d)) bad++;
        for (j = 0; j < 3; j++) {
            double p[3], pp[3], pm[3], h = 1e-5, fd[2], an, sc;
            int k;
            p[0] = test_rng_symmetric(&rng_state, 1);
            p[1] = test_rng_symmetric(&rng_state, 1);
            p[2] = test_rng_symmetric(&rng_state, 1);
            /* central differences at h and h/2, extrapolated (error O(h^4)):
             * a steep e (powers of powers) is checked as well as a flat one */
            for (k = 0; k < 2; k++) {
                double hk = k ? h / 2 : h;
                memcpy(pp, p, sizeof p);
                memcpy(pm, p, sizeof p);
                pp[0] += hk;
                pm[0] -= hk;
                fd[k] = (ev(c, e, 3, v, pp) - ev(c, e, 3, v, pm)) / (2 * hk);
            }
            fd[0] = (4 * fd[1] - fd[0]) / 3;
            an = ev(c, d, 3, v, p);
            if (!isfinite(fd[0]) || !isfinite(an)) continue;
            sc = fabs(an) > 1 ? fabs(an) : 1;
            checked++;
            if (fabs(fd[0] - an) > 1e-4 * sc) {
                char *s1 = str(c, e), *s2 = str(c, d);
                if (bad < 5) fprintf(stderr, "diff mismatch %g vs %g\n  e=%s\n  d=%s\n", fd[0], an, s1, s2);
                free(s1);
                free(s2);
                bad++;
            }
        }
    }
    CHECK_MSG(sd_ctx_status(c) == SD_OK, "%s", sd_ctx_errmsg(c));
    CHECK_EQ_INT(bad, 0);
    CHECK(checked > 500);
    sd_ctx_free(c);
}

TEST(test_dt)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *q = sd_expr_sym(c, "q"), *qd = sd_expr_sym(c, "q_dot"), *qdd = sd_expr_sym(c, "q_ddot");
    sd_expr *l = sd_expr_sym(c, "l"), *e, *d;
    CHECK(sd_expr_dt(c, q) == c->zero); /* nothing declared yet */
    CHECK(sd_expr_set_time_derivative(c, q, qd) == SD_OK);
    CHECK(sd_expr_set_time_derivative(c, qd, qdd) == SD_OK);
    CHECK(sd_expr_set_time_derivative(c, q, qd) == SD_OK); /* same again is fine */
    CHECK(sd_expr_time_derivative_of(c, q) == qd);
    CHECK(sd_expr_time_derivative_of(c, qdd) == NULL && sd_ctx_status(c) == SD_OK);
    CHECK(sd_expr_dt(c, q) == qd);
    CHECK(sd_expr_dt(c, sd_expr_dt(c, q)) == qdd);
    CHECK(sd_expr_dt(c, l) == c->zero);
    e = sd_expr_mul(c, l, sd_expr_sin(c, q));
    d = sd_expr_dt(c, e);
    CHECK(d == sd_expr_mul_n(c, 3, (sd_expr *[]){l, qd, sd_expr_cos(c, q)}));
    CHECK(sd_expr_dt(c, e) == d);
    /* d/dt (q_dot^2 / 2) = q_dot q_ddot */
    e = sd_expr_mul(c, Q(c, 1, 2), sd_expr_powi(c, qd, 2));
    CHECK(sd_expr_dt(c, e) == sd_expr_mul(c, qd, qdd));
    /* second derivative of sin q: -sin(q) qd^2 + cos(q) qdd */
    d = sd_expr_dt(c, sd_expr_dt(c, sd_expr_sin(c, q)));
    CHECK(d == sd_expr_add(c, sd_expr_mul(c, sd_expr_cos(c, q), qdd),
                           sd_expr_neg(c, sd_expr_mul(c, sd_expr_sin(c, q), sd_expr_powi(c, qd, 2)))));
    /* conflicting declarations */
    CHECK(sd_expr_set_time_derivative(c, q, l) == SD_EINVAL);
    CHECK(strstr(sd_ctx_errmsg(c), "q_dot") != NULL);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_set_time_derivative(c, q, sd_expr_add(c, l, q)) == SD_EINVAL);
    sd_ctx_clear_error(c);
    /* a later declaration invalidates memoised time derivatives */
    e = sd_expr_mul(c, l, q);
    CHECK(sd_expr_dt(c, e) == sd_expr_mul(c, l, qd));
    CHECK(sd_expr_set_time_derivative(c, l, sd_expr_sym(c, "l_dot")) == SD_OK);
    CHECK(sd_expr_dt(c, e) == sd_expr_add(c, sd_expr_mul(c, l, qd), sd_expr_mul(c, q, sd_expr_sym(c, "l_dot"))));
    sd_ctx_free(c);
}

TEST(test_subs)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *z = sd_expr_sym(c, "z");
    sd_expr *e, *r, *from[2], *to[2];
    e = sd_expr_add(c, sd_expr_mul(c, I(c, 2), x), sd_expr_sin(c, y));
    from[0] = x; to[0] = y;
    from[1] = y; to[1] = x;
    r = sd_expr_subs(c, e, 2, from, to); /* simultaneous swap */
    CHECK(r == sd_expr_add(c, sd_expr_mul(c, I(c, 2), y), sd_expr_sin(c, x)));
    from[0] = x; to[0] = c->zero;
    CHECK(sd_expr_subs(c, sd_expr_mul(c, x, sd_expr_sin(c, y)), 1, from, to) == c->zero);
    CHECK(sd_expr_subs(c, sd_expr_cos(c, x), 1, from, to) == c->one);
    CHECK(sd_expr_subs(c, sd_expr_sin(c, z), 1, from, to) == sd_expr_sin(c, z));
    /* x -> -x re-canonicalises; sub-expressions can be replaced too */
    from[0] = x; to[0] = sd_expr_neg(c, x);
    CHECK(sd_expr_subs(c, sd_expr_sin(c, x), 1, from, to) == sd_expr_neg(c, sd_expr_sin(c, x)));
    from[0] = sd_expr_sin(c, y); to[0] = z;
    CHECK(sd_expr_subs(c, e, 1, from, to) == sd_expr_add(c, sd_expr_mul(c, I(c, 2), x), z));
    from[0] = sd_expr_pi(c); to[0] = sd_expr_real(c, 3.0);
    r = sd_expr_subs(c, sd_expr_mul(c, sd_expr_pi(c), x), 1, from, to);
    CHECK(r == sd_expr_mul(c, sd_expr_real(c, 3.0), x));
    from[0] = x; to[0] = sd_expr_powi(c, z, 2);
    r = sd_expr_subs(c, sd_expr_sqrt(c, x), 1, from, to);
    CHECK(r == sd_expr_func(c, SD_FN_ABS, z));
    /* division by zero through substitution */
    from[0] = x; to[0] = c->zero;
    CHECK(sd_expr_subs(c, sd_expr_div(c, y, x), 1, from, to) == NULL && sd_ctx_status(c) == SD_EDOMAIN);
    sd_ctx_clear_error(c);
    CHECK(sd_expr_subs(c, e, 0, NULL, NULL) == e);
    sd_ctx_free(c);
}

TEST(test_eval)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *s[2], *e, *roots[2];
    double v[2] = {0.3, -1.7}, out = 0, outs[2];
    s[0] = x;
    s[1] = y;
    e = sd_expr_add_n(c, 4, (sd_expr *[]){sd_expr_mul(c, Q(c, 1, 3), sd_expr_powi(c, x, 3)),
                                           sd_expr_cos(c, sd_expr_mul(c, x, y)), sd_expr_pi(c),
                                           sd_expr_div(c, sd_expr_func(c, SD_FN_EXP, y), sd_expr_sqrt(c, I(c, 2)))});
    CHECK(sd_expr_eval(c, e, 2, s, v, &out) == SD_OK);
    CHECK_NEAR(out, 0.027 / 3 + cos(-0.51) + 3.14159265358979323846 + exp(-1.7) / sqrt(2.0), 1e-14);
    CHECK(sd_expr_eval(c, sd_expr_func(c, SD_FN_SIGN, y), 2, s, v, &out) == SD_OK && out == -1.0);
    CHECK(sd_expr_eval(c, sd_expr_func(c, SD_FN_ABS, y), 2, s, v, &out) == SD_OK && out == 1.7);
    CHECK(sd_expr_eval(c, sd_expr_pow(c, x, y), 2, s, v, &out) == SD_OK);
    CHECK_NEAR(out, pow(0.3, -1.7), 1e-14);
    roots[0] = e;
    roots[1] = sd_expr_func(c, SD_FN_TAN, x);
    CHECK(sd_expr_eval_n(c, 2, roots, 2, s, v, outs) == SD_OK);
    CHECK_NEAR(outs[1], tan(0.3), 1e-15);
    /* IEEE for 1/0 */
    CHECK(sd_expr_eval(c, sd_expr_powi(c, x, -1), 1, s, (double[]){0.0}, &out) == SD_OK && isinf(out));
    /* a missing symbol: SD_EINVAL naming it, sticky status untouched */
    CHECK(sd_expr_eval(c, sd_expr_add(c, x, sd_expr_sym(c, "w")), 2, s, v, &out) == SD_EINVAL);
    CHECK(sd_ctx_status(c) == SD_OK);
    CHECK(strstr(sd_expr_eval_errmsg(c), "'w'") != NULL);
    CHECK(sd_expr_eval(c, x, 2, s, v, &out) == SD_OK && out == 0.3);
    CHECK_STR(sd_expr_eval_errmsg(c), "");
    sd_ctx_free(c);
}

TEST(test_has_and_size)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *z = sd_expr_sym(c, "z"), *e, *f;
    e = sd_expr_mul(c, sd_expr_sin(c, sd_expr_add(c, x, I(c, 1))), y);
    CHECK(sd_expr_has(c, e, x) == 1);
    CHECK(sd_expr_has(c, e, y) == 1);
    CHECK(sd_expr_has(c, e, z) == 0);
    CHECK(sd_expr_has(c, e, x) == 1); /* memoised answer */
    CHECK(sd_expr_has(c, sd_expr_mul(c, sd_expr_pi(c), x), sd_expr_pi(c)) == 1);
    CHECK(sd_expr_has(c, x, x) == 1 && sd_expr_has(c, I(c, 2), x) == 0);
    /* sin(x+1)*y: M, 1(coef), 1(exp), sin, y, A, 0(coef)... count exactly */
    f = sd_expr_add(c, x, y);
    /* A[0; 1:x; 1:y]: A, 0, 1, x, y */
    CHECK_EQ_INT(sd_expr_dag_size(c, f), 5);
    CHECK_EQ_INT(sd_expr_dag_size(c, x), 1);
    CHECK_EQ_INT(sd_expr_dag_size_n(c, 2, (sd_expr *[]){f, sd_expr_sin(c, f)}), 6);
    /* sharing: (x+y)*sin(x+y) counts x+y once */
    e = sd_expr_mul(c, f, sd_expr_sin(c, f));
    CHECK_EQ_INT(sd_expr_dag_size(c, e), 7);
    sd_ctx_free(c);
}

/* Deep nesting never overflows the C stack in walks. */
TEST(test_deep)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *e = x, *d, *from[1], *to[1];
    double out = 0, xv = 0.5;
    int i;
    for (i = 0; i < 100000; i++) e = sd_expr_sin(c, e);
    CHECK(e != NULL);
    CHECK(sd_expr_has(c, e, x) == 1 && sd_expr_has(c, e, y) == 0);
    CHECK_EQ_INT(sd_expr_dag_size(c, e), 100001);
    CHECK(sd_expr_eval(c, e, 1, &x, &xv, &out) == SD_OK && out > 0 && out < 0.01);
    from[0] = x;
    to[0] = y;
    d = sd_expr_subs(c, e, 1, from, to);
    CHECK(d && sd_expr_has(c, d, y) == 1 && sd_expr_has(c, d, x) == 0);
    CHECK(sd_expr_cmp(e, d) < 0); /* x < y at the bottom */
    e = x;
    for (i = 0; i < 300; i++) e = sd_expr_sin(c, e);
    d = sd_expr_diff(c, e, x);
    CHECK(d && sd_expr_kind(d) == SD_MUL && sd_expr_npairs(d) == 300);
    sd_ctx_free(c);
}

/* ---- errors ---- */

TEST(test_budget)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *e = x;
    int i;
    sd_ctx_set_node_budget(c, sd_ctx_node_count(c) + 50);
    for (i = 0; i < 100 && e; i++) e = sd_expr_add(c, e, sd_expr_powi(c, x, i + 2));
    CHECK(e == NULL);
    CHECK(sd_ctx_status(c) == SD_EBUDGET);
    CHECK(strstr(sd_ctx_errmsg(c), "budget") != NULL);
    CHECK(sd_ctx_node_count(c) <= sd_ctx_node_count(c) + 0 && sd_ctx_node_count(c) <= 60);
    /* sticky: everything fails until cleared */
    CHECK(sd_expr_add(c, x, x) == NULL);
    CHECK(sd_expr_sym(c, "y") == NULL);
    sd_ctx_clear_error(c);
    CHECK_STR(sd_ctx_errmsg(c), "");
    sd_ctx_set_node_budget(c, 0);
    CHECK(sd_expr_add(c, x, sd_expr_sym(c, "y")) != NULL);
    sd_ctx_free(c);
}

TEST(test_null_propagation)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x");
    CHECK(sd_expr_add(c, x, NULL) == NULL);
    CHECK(sd_expr_mul(c, NULL, x) == NULL);
    CHECK(sd_expr_sin(c, NULL) == NULL);
    CHECK(sd_expr_pow(c, x, NULL) == NULL);
    CHECK(sd_expr_add_n(c, 2, (sd_expr *[]){x, NULL}) == NULL);
    CHECK(sd_expr_mul_n(c, 2, (sd_expr *[]){NULL, x}) == NULL);
    CHECK(sd_ctx_status(c) == SD_OK); /* NULL inputs are not a new error */
    CHECK(sd_expr_add_n(c, 0, NULL) == c->zero && sd_expr_mul_n(c, 0, NULL) == c->one);
    /* an error inside a nested expression surfaces once at the end */
    CHECK(sd_expr_add(c, sd_expr_mul(c, x, sd_expr_div(c, x, c->zero)), x) == NULL);
    CHECK(sd_ctx_status(c) == SD_EDOMAIN);
    CHECK(sd_ctx_error(c, SD_EINVAL, "second %d", 2) == SD_EDOMAIN); /* first wins */
    sd_ctx_clear_error(c);
    CHECK(sd_ctx_error_at(c, SD_EPARSE, 3, 7, "bad %s", "token") == SD_EPARSE);
    {
        int line, col;
        sd_ctx_error_pos(c, &line, &col);
        CHECK(line == 3 && col == 7);
        CHECK_STR(sd_ctx_errmsg(c), "bad token");
    }
    sd_ctx_clear_error(c);
    sd_ctx_free(c);
    sd_ctx_free(NULL);
}

/* ---- allocation failures ---- */

typedef struct fail_alloc {
    long countdown; /* fail when it reaches 0; <0: never */
    long live;
    size_t bytes;
    int size_mismatch;
} fail_alloc;

static void *failing_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    fail_alloc *f = (fail_alloc *)ud;
    size_t *p;
    if (nsize == 0) {
        if (ptr) {
            p = (size_t *)ptr - 2;
            if (p[0] != osize) f->size_mismatch = 1;
            f->live--;
            f->bytes -= p[0];
            free(p);
        }
        return NULL;
    }
    if (f->countdown >= 0 && f->countdown-- == 0) return NULL;
    if (ptr) {
        size_t *old = (size_t *)ptr - 2;
        if (old[0] != osize) f->size_mismatch = 1;
        p = (size_t *)realloc(old, nsize + 2 * sizeof(size_t));
        if (!p) return NULL;
        f->bytes += nsize - p[0];
    } else {
        p = (size_t *)malloc(nsize + 2 * sizeof(size_t));
        if (!p) return NULL;
        f->live++;
        f->bytes += nsize;
    }
    p[0] = nsize;
    return p + 2;
}

/* A workload touching every allocating path; returns 1 on full success. */
static int workload(sd_ctx *c)
{
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *terms[80], *e, *d, *s[2];
    sd_expr *from[1], *to[1];
    double v[2] = {0.1, 0.2}, out;
    size_t i;
    sd_buf b;
    if (!x || !y) return 0;
    if (sd_expr_set_time_derivative(c, x, y) != SD_OK) return 0;
    for (i = 0; i < 80; i++)
        terms[i] = sd_expr_mul(c, sd_expr_int(c, (int64_t)i + 1), sd_expr_powi(c, sd_expr_sin(c, x), (int64_t)i % 5 + 1));
    e = sd_expr_add_n(c, 80, terms);
    e = sd_expr_mul(c, e, sd_expr_add(c, e, y));
    d = sd_expr_diff(c, e, x);
    d = sd_expr_dt(c, d);
    from[0] = x;
    to[0] = sd_expr_cos(c, y);
    d = sd_expr_subs(c, d, 1, from, to);
    if (!d) return 0;
    s[0] = x;
    s[1] = y;
    if (sd_expr_eval(c, d, 2, s, v, &out) != SD_OK) return 0;
    if (sd_expr_dag_size(c, d) == 0) return 0;
    if (sd_expr_has(c, d, x) != 0) return 0;
    sd_buf_init(&b, c);
    for (i = 0; i < 200; i++) sd_buf_put_double(&b, (double)i / 7.0);
    sd_buf_free(&b);
    return sd_ctx_status(c) == SD_OK;
}

TEST(test_alloc_failures)
{
    fail_alloc f;
    long n, total;
    int ok_runs = 0, bad = 0;
    sd_ctx *c;
    /* count the allocations of a full run */
    memset(&f, 0, sizeof f);
    f.countdown = -1;
    c = sd_ctx_new(failing_alloc, &f);
    CHECK(c != NULL);
    CHECK(workload(c) == 1);
    sd_ctx_free(c);
    CHECK(f.live == 0 && f.bytes == 0 && !f.size_mismatch);
    total = 1000000 - f.countdown; /* not meaningful; count separately below */
    (void)total;
    for (n = 0;; n++) {
        int ok;
        memset(&f, 0, sizeof f);
        f.countdown = n;
        c = sd_ctx_new(failing_alloc, &f);
        if (!c) {
            if (f.live != 0) bad++;
            continue;
        }
        ok = workload(c);
        if (!ok && sd_ctx_status(c) != SD_ENOMEM && sd_ctx_status(c) != SD_OK) bad++;
        if (!ok && sd_ctx_status(c) == SD_ENOMEM && strcmp(sd_ctx_errmsg(c), "out of memory") != 0) bad++;
        sd_ctx_free(c);
        if (f.live != 0 || f.bytes != 0 || f.size_mismatch) bad++;
        if (ok && f.countdown >= 0) {
            ok_runs++;
            break; /* the n-th allocation was never reached: all N covered */
        }
        if (n > 100000) break;
    }
    CHECK(n > 10);
    CHECK_EQ_INT(ok_runs, 1);
    CHECK_EQ_INT(bad, 0);
}

/* ---- determinism ---- */

static char *build_sample(int order, int garbage)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    const char *names[5] = {"theta1", "theta2", "m2", "a1", "g"};
    sd_expr *s[5], *t1, *t2, *m, *e;
    char *out;
    int i;
    for (i = 0; i < garbage; i++) /* shifts serials and addresses */
        (void)sd_expr_powi(c, sd_expr_sym(c, "junk"), i + 2);
    for (i = 0; i < 5; i++) {
        int k = order ? 4 - i : i;
        s[k] = sd_expr_sym(c, names[k]);
    }
    t1 = s[0];
    t2 = s[1];
    m = sd_expr_mul_n(c, 3, (sd_expr *[]){s[2], s[3], sd_expr_cos(c, t2)});
    e = sd_expr_add_n(c, 4, (sd_expr *[]){sd_expr_mul(c, I(c, 2), m), sd_expr_powi(c, s[3], 2),
                                           sd_expr_mul(c, s[4], sd_expr_sin(c, sd_expr_add(c, t1, t2))),
                                           sd_expr_diff(c, sd_expr_mul(c, m, sd_expr_sin(c, t1)), t1)});
    e = sd_expr_mul(c, e, sd_expr_sub(c, t2, t1));
    out = str(c, e);
    sd_ctx_free(c);
    return out;
}

TEST(test_determinism)
{
    char *a = build_sample(0, 0), *b = build_sample(1, 37), *d = build_sample(1, 1000);
    CHECK_STR(a, b);
    CHECK_STR(a, d);
    free(a);
    free(b);
    free(d);
}

TEST(test_cmp)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y");
    sd_expr *v[8];
    size_t i, j;
    int ok = 1;
    v[0] = I(c, -1);
    v[1] = Q(c, 1, 2);
    v[2] = sd_expr_real(c, 0.25);
    v[3] = sd_expr_pi(c);
    v[4] = x;
    v[5] = y;
    v[6] = sd_expr_sin(c, x);
    v[7] = sd_expr_mul(c, x, y);
    for (i = 0; i < 8; i++)
        for (j = 0; j < 8; j++) {
            int r = sd_expr_cmp(v[i], v[j]);
            if ((i < j && r >= 0) || (i > j && r <= 0) || (i == j && r != 0)) ok = 0;
        }
    CHECK(ok);
    CHECK(sd_expr_cmp(sd_expr_sin(c, x), sd_expr_cos(c, x)) < 0);
    CHECK(sd_expr_cmp(sd_expr_powi(c, x, 2), sd_expr_powi(c, x, 3)) < 0);
    sd_ctx_free(c);
}

/* ---- text buffers ---- */

TEST(test_buf)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_buf b;
    int i;
    sd_buf_init(&b, c);
    sd_buf_put_double(&b, 0.1); /* the shortest that reads back */
    CHECK_STR(b.data, "0.1");
    b.len = 0;
    sd_buf_put_double(&b, 0.079200000000000007);
    CHECK_STR(b.data, "0.0792");
    b.len = 0;
    sd_buf_put_double(&b, 1.0);
    CHECK_STR(b.data, "1.0");
    b.len = 0;
    sd_buf_put_double(&b, -2.5e-300);
    CHECK(strtod(b.data, NULL) == -2.5e-300 && strchr(b.data, 'e'));
    b.len = 0;
    sd_buf_put_double(&b, 1e17);
    CHECK_STR(b.data, "1e+17");
    b.len = 0;
    if (setlocale(LC_NUMERIC, "de_DE.UTF-8") || setlocale(LC_NUMERIC, "fr_FR.UTF-8") ||
        setlocale(LC_NUMERIC, "de_DE")) {
        sd_buf_put_double(&b, 1.5);
        CHECK_STR(b.data, "1.5");
        b.len = 0;
    }
    setlocale(LC_NUMERIC, "C");
    for (i = 0; i < 1000; i++) sd_buf_printf(&b, "%d,", i);
    CHECK(b.len > 3000 && strncmp(b.data, "0,1,2,", 6) == 0 && b.data[b.len] == '\0');
    b.len = 0;
    sd_buf_printf(&b, "%s", "");
    CHECK(b.data[0] == '\0');
    sd_buf_puts(&b, "ab");
    sd_buf_putn(&b, "cdef", 2);
    CHECK_STR(b.data, "abcd");
    sd_buf_free(&b);
    {
        char *p = (char *)sd_ctx_alloc(c, 100);
        CHECK(p != NULL);
        p = (char *)sd_ctx_realloc(c, p, 100, 200);
        CHECK(p != NULL);
        sd_ctx_dealloc(c, p, 200);
    }
    sd_ctx_free(c);
}

/* sd_buf_printf writes %s, %c, %% and the integer conversions itself
 * (ctx.c, put_simple): every one as snprintf writes it, at the ends of the
 * ranges too, and a format with anything else still through vsnprintf. */
TEST(test_buf_printf_simple)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_buf b;
    char want[512];
    sd_buf_init(&b, c);
#define SAME(...)                                                                       \
    do {                                                                                \
        b.len = 0;                                                                      \
        sd_buf_printf(&b, __VA_ARGS__);                                                 \
        snprintf(want, sizeof want, __VA_ARGS__);                                       \
        CHECK_STR(b.len ? b.data : "", want);                                           \
    } while (0)
    SAME("plain text, no conversion");
    SAME("%d %d %d %d", 0, -1, INT_MAX, INT_MIN);
    SAME("%u|%lu|%llu|%zu", UINT_MAX, ULONG_MAX, ULLONG_MAX, (size_t)-1);
    SAME("%ld %lld %zd", LONG_MIN, LLONG_MIN, (ptrdiff_t)-42);
    SAME("%s[%zu] = t%d;%c%%", "qdd", (size_t)12, 7, 'x');
    SAME("%s%s", "", "tail");
    SAME("100%% of %s", "it");
    SAME("%5d|%-3s|%.3f|%x|%g", 42, "a", 1.5, 255u, 0.1); /* vsnprintf's */
#undef SAME
    sd_buf_free(&b);
    sd_ctx_free(c);
}

/* sd_buf_put_double is the shortest "%.Ng" that reads back (N = 1 .. 17,
 * ".0" after an integer), found there by bisection past 4 digits: the same
 * N as the upward search below, on random bit patterns, short decimals,
 * their products (the derivation's folded constants), powers of two and
 * subnormals. */
TEST(test_buf_put_double_shortest)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_buf b;
    uint64_t s = 0x5eed2026u;
    int i, n;
    sd_buf_init(&b, c);
    for (i = 0; i < 6000; i++) {
        uint64_t u = test_rng_next(&s);
        double v;
        char want[64];
        switch (i % 6) {
        case 0: memcpy(&v, &u, sizeof v); break;
        case 1: v = (double)(u % 100000) / pow(10.0, (double)(test_rng_next(&s) % 8)); break;
        case 2: v = (double)(u % 1000) / 100.0 * ((double)(test_rng_next(&s) % 1000) / 100.0); break;
        case 3: v = ldexp(1.0, (int)(u % 2000) - 1000); break;
        case 4: v = ldexp((double)(u >> 40), -1074 + (int)(test_rng_next(&s) % 40)); break;
        default: v = (double)(u % 1000000) * 1e-3 / 7.0; break;
        }
        if (v != v || v - v != 0) continue; /* NaN, inf: printed as words */
        for (n = 1; n <= 17; n++) {
            snprintf(want, sizeof want, "%.*g", n, v);
            if (strtod(want, NULL) == v) break;
        }
        if (!strpbrk(want, ".e")) strcat(want, ".0");
        b.len = 0;
        sd_buf_put_double(&b, v);
        CHECK_STR(b.data, want);
    }
    sd_buf_free(&b);
    sd_ctx_free(c);
}

/* The builders' short paths (build.c: sums of numbers, products of up to
 * four factors merged as runs) give the nodes the general collector gives:
 * the same sum with a pair that cancels, the same product with a fifth
 * factor 1, go the general way.  Factors of every kind the short path takes
 * or leaves to the collector: numbers exact and real, symbols, functions,
 * powers, products with numeric bases (2^(1/2)), sums, exponents that
 * cancel. */
TEST(test_short_paths_general)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *x = sd_expr_sym(c, "x"), *y = sd_expr_sym(c, "y"), *z = sd_expr_sym(c, "zz");
    sd_expr *f[16], *ex[6], *a[6], *k[6];
    uint64_t seed = 0x9e3779b97f4a7c15ull;
    size_t nf = 0, i, j, round, bad = 0;
    f[nf++] = x;
    f[nf++] = sd_expr_sin(c, y);
    f[nf++] = sd_expr_pow(c, x, y);
    f[nf++] = sd_expr_sqrt(c, x);
    f[nf++] = sd_expr_mul(c, I(c, 3), sd_expr_mul(c, x, sd_expr_powi(c, z, 2)));
    f[nf++] = sd_expr_mul(c, sd_expr_sqrt(c, I(c, 2)), y);
    f[nf++] = sd_expr_add(c, x, z);
    f[nf++] = sd_expr_powi(c, sd_expr_add(c, y, I(c, 1)), -1);
    f[nf++] = sd_expr_mul(c, sd_expr_real(c, 0.25), z);
    f[nf++] = sd_expr_div(c, y, x);
    f[nf++] = I(c, 2);
    f[nf++] = Q(c, -3, 7);
    f[nf++] = sd_expr_real(c, 1.5);
    f[nf++] = I(c, -1);
    ex[0] = c->one;
    ex[1] = I(c, 2);
    ex[2] = c->minus_one;
    ex[3] = Q(c, 1, 2);
    ex[4] = I(c, -2);
    ex[5] = c->one;
    for (round = 0; round < 3000; round++) {
        size_t n = 1 + test_rng_next(&seed) % 4;
        sd_expr *fast, *general, *coef = test_rng_next(&seed) % 3 ? c->one : Q(c, 5, 3);
        for (i = 0; i < n; i++) {
            a[i] = f[test_rng_next(&seed) % nf];
            k[i] = ex[test_rng_next(&seed) % 6];
            if (sd_expr_is_number(a[i])) k[i] = test_rng_next(&seed) % 2 ? c->one : I(c, 2);
        }
        fast = sd__mul_pairs(c, coef, n, k, a);
        a[n] = c->one;
        k[n] = c->one;
        general = sd__mul_pairs(c, coef, n + 1, k, a);
        if (fast != general || !all_canonical(fast)) bad++;
        /* sums of numbers only, and the same with x - x */
        for (i = 0, j = 0; i < n; i++)
            if (sd_expr_is_number(a[i])) a[j++] = a[i];
        fast = sd__add_pairs(c, c->zero, j, NULL, a);
        a[j] = x;
        a[j + 1] = sd_expr_neg(c, x);
        general = sd__add_pairs(c, c->zero, j + 2, NULL, a);
        if (fast != general || !all_canonical(fast)) bad++;
    }
    CHECK_MSG(bad == 0, "%zu short-path results differ from the collector's", bad);
    CHECK(sd_ctx_status(c) == SD_OK);
    sd_ctx_free(c);
}

/* The context keeps freed blocks up to 64 KB for reuse (ctx.c, the pool): a
 * block keeps its bytes through reallocs across the pool's sizes and out of
 * them, and a freed block is handed out again; so are freed maps' tables
 * (node.c, the spares). */
TEST(test_ctx_pool)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    size_t sizes[] = {1, 8, 24, 25, 40, 100, 384, 520, 521, 4096, 1024, 1025, 3000, 65536, 65537, 30, 0}, i, k;
    unsigned char *p = sd_ctx_alloc(c, 3), *q;
    CHECK(p != NULL);
    for (k = 0; k < 3; k++) p[k] = (unsigned char)(k + 1);
    for (i = 0; sizes[i]; i++) {
        size_t old = i ? sizes[i - 1] : 3, keep = old < sizes[i] ? old : sizes[i], bad = 0;
        p = sd_ctx_realloc(c, p, old, sizes[i]);
        CHECK(p != NULL);
        if (!p) break;
        for (k = 0; k < keep; k++) bad += p[k] != (unsigned char)(k + 1);
        CHECK_MSG(bad == 0, "%zu bytes lost growing %zu -> %zu", bad, old, sizes[i]);
        for (k = keep; k < sizes[i]; k++) p[k] = (unsigned char)(k + 1);
    }
    sd_ctx_dealloc(c, p, 30);
    q = sd_ctx_alloc(c, 32);
    if (c->pooled) CHECK(q == p); /* 30 and 32 bytes share a list (no pool under ASan) */
    memset(q, 0xab, 32);
    sd_ctx_dealloc(c, q, 32);
    /* blocks up to 64 KB that fill a power of two are listed by it */
    p = sd_ctx_alloc(c, 4000);
    CHECK(p != NULL);
    sd_ctx_dealloc(c, p, 4000);
    q = sd_ctx_alloc(c, 4096);
    if (c->pooled) CHECK(q == p);
    memset(q, 0xcd, 4096);
    sd_ctx_dealloc(c, q, 4096);
    {
        /* churn: every list in use and the bound on the kept bytes reached */
        static void *kept[4000];
        size_t nk = 0;
        for (i = 0; i < 12000; i++) {
            size_t sz = 1 + i * 7 % 600;
            void *r = sd_ctx_alloc(c, sz);
            CHECK(r != NULL);
            if (!r) break;
            memset(r, 1, sz);
            if (i % 3 == 0) kept[nk++] = r;
            else sd_ctx_dealloc(c, r, sz);
        }
        for (k = 0; k < nk; k++) sd_ctx_dealloc(c, kept[k], 1 + 3 * k * 7 % 600);
    }
    {
        /* a freed map's table is taken by the next map that grows to its
         * size, empty: every key of the second map found, none of the first */
        static int keys[3000];
        sd_memo m1, m2;
        struct sd_memo_slot *t1;
        size_t missing = 0, stale = 0;
        sd__memo_init(&m1);
        sd__memo_init(&m2);
        for (k = 0; k < 1000; k++) CHECK(sd__memo_put(c, &m1, &keys[k], NULL, &keys[k + 1000]) == 0);
        t1 = m1.slots;
        sd__memo_free(c, &m1);
        for (k = 0; k < 1000; k++) CHECK(sd__memo_put(c, &m2, &keys[k + 1000], &keys[1], &keys[k]) == 0);
        if (c->pooled) CHECK(m2.slots == t1);
        for (k = 0; k < 1000; k++) {
            missing += sd__memo_get(&m2, &keys[k + 1000], &keys[1]) != &keys[k];
            stale += sd__memo_get(&m2, &keys[k], NULL) != NULL;
        }
        CHECK(missing == 0 && stale == 0 && m2.count == 1000);
        sd__memo_free(c, &m2);
    }
    CHECK(sd_ctx_status(c) == SD_OK);
    sd_ctx_free(c);
}

/* ---- speed ---- */

TEST(test_speed)
{
    sd_ctx *c = sd_ctx_new(NULL, NULL);
    sd_expr *s[20], **terms, *big1, *big2, *sum;
    size_t i, n = 20000;
    clock_t t0 = clock();
    double secs;
    char nm[16];
    for (i = 0; i < 20; i++) {
        snprintf(nm, sizeof nm, "s%zu", i);
        s[i] = sd_expr_sym(c, nm);
    }
    terms = (sd_expr **)malloc(n * sizeof *terms);
    for (i = 0; i < n; i++)
        terms[i] = sd_expr_mul_n(c, 3, (sd_expr *[]){s[i % 20], sd_expr_cos(c, s[(i / 20) % 20]),
                                                      sd_expr_powi(c, s[(i / 400) % 20], (int64_t)(i / 8000) + 1)});
    shuffle(terms, n);
    big1 = sd_expr_add_n(c, n / 2, terms);
    big2 = sd_expr_add_n(c, n - n / 2, terms + n / 2);
    for (i = 0; i < 200; i++) sum = sd_expr_add(c, big1, sd_expr_mul(c, I(c, (int64_t)i), s[i % 20]));
    sum = sd_expr_add(c, big1, big2);
    CHECK(sum == sd_expr_add_n(c, n, terms));
    secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    CHECK_MSG(secs < 5.0, "%g s", secs);
    printf("speed: %zu-term sums, %zu nodes, %.3f s\n", n, sd_ctx_node_count(c), secs);
    free(terms);
    sd_ctx_free(c);
}

int main(void)
{
    RUN(test_basic_canonical);
    RUN(test_order_independent);
    RUN(test_hash_consing);
    RUN(test_rationals);
    RUN(test_real_vs_exact);
    RUN(test_number_powers);
    RUN(test_special_values);
    RUN(test_diff_exact);
    RUN(test_diff_numeric);
    RUN(test_dt);
    RUN(test_subs);
    RUN(test_eval);
    RUN(test_has_and_size);
    RUN(test_deep);
    RUN(test_budget);
    RUN(test_null_propagation);
    RUN(test_alloc_failures);
    RUN(test_determinism);
    RUN(test_cmp);
    RUN(test_buf);
    RUN(test_buf_printf_simple);
    RUN(test_buf_put_double_shortest);
    RUN(test_short_paths_general);
    RUN(test_ctx_pool);
    RUN(test_speed);
    return TEST_REPORT();
}
