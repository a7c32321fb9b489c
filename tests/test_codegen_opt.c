/* tests/test_codegen_opt.c -- sd_codegen_count_ops and the lowering of
 * linear combinations (common coefficients factored, computed sums reused),
 * checked against the emitted code of real models. */
#include <string.h>

#include "lower/lower.h"
#include "symdyn/symdyn.h"
#include "test.h"

static sd_expr *P(sd_ctx *ctx, const char *s) { return sd_parse(ctx, s, strlen(s), NULL); }

static size_t total(const sd_op_counts *o) { return o->add + o->mul + o->div; }

static sd_op_counts count(sd_ctx *ctx, size_t n, const char *const *src)
{
    sd_expr *e[8];
    sd_op_counts o;
    size_t i;
    memset(&o, 0xff, sizeof o);
    for (i = 0; i < n; i++) e[i] = src[i] ? P(ctx, src[i]) : NULL;
    CHECK_EQ_INT(sd_codegen_count_ops(ctx, n, e, NULL, &o), SD_OK);
    return o;
}

TEST(common_coefficient_factored)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    const char *a[] = {"7/20*x + 7/20*y - 7/20*z"};
    const char *b[] = {"7/20*x + 7/20*y + 3*z + 3*w"};
    sd_op_counts o = count(ctx, 1, a);
    CHECK_EQ_INT(o.add, 2);
    CHECK_EQ_INT(o.mul, 1);
    o = count(ctx, 1, b);
    CHECK_EQ_INT(o.add, 3);
    CHECK_EQ_INT(o.mul, 2);
    sd_ctx_free(ctx);
}

TEST(subsets_reused)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    /* a+b+c computed once and reused by the larger sums, in either order */
    const char *a[] = {"a + b + c + d", "a + b + c", "a + b + c + e"};
    /* a scaled subset: 5*(a + b) reuses a + b */
    const char *b[] = {"a + b + x*y", "5*a + 5*b"};
    sd_op_counts o = count(ctx, 3, a);
    CHECK_EQ_INT(o.add, 4);
    CHECK_EQ_INT(o.mul, 0);
    o = count(ctx, 2, b);
    CHECK_EQ_INT(o.add, 2);
    CHECK_EQ_INT(o.mul, 2);
    sd_ctx_free(ctx);
}

TEST(edge_cases)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    const char *z[] = {NULL, "0"};
    const char *pi[] = {"sin(q + pi/2) + 2*pi*x"};
    sd_op_counts o = count(ctx, 2, z);
    sd_expr *e = P(ctx, "x");
    CHECK_EQ_INT(total(&o) + o.call, 0);
    o = count(ctx, 1, pi);
    CHECK(o.call == 1 || o.call == 0);
    CHECK(total(&o) >= 2);
    CHECK_EQ_INT(sd_ctx_status(ctx), SD_OK);
    CHECK_EQ_INT(sd_codegen_count_ops(ctx, 1, &e, NULL, NULL), SD_EINVAL);
    CHECK_EQ_INT(sd_codegen_count_ops(ctx, 1, NULL, NULL, &o), SD_EINVAL);
    CHECK_EQ_INT(sd_codegen_count_ops(NULL, 1, &e, NULL, &o), SD_EINVAL);
    sd_ctx_free(ctx);
}

/* A count below a limit: either the exact figures of the count without one
 * (then the limit did not matter), or over, with figures at least the
 * limit; a limit above the exact figure is never over.  Which order of
 * lowering is counted first and where each stops must not show. */
static void check_below(sd_ctx *ctx, size_t n, sd_expr *const *roots)
{
    sd_op_counts exact, o;
    size_t c, lim[6], k;
    int over;
    CHECK_EQ_INT(sd__count_ops_below(ctx, n, roots, 0, SIZE_MAX, &exact, &over), SD_OK);
    CHECK_EQ_INT(over, 0);
    c = total(&exact);
    lim[0] = 1, lim[1] = c / 2, lim[2] = c, lim[3] = c + 1, lim[4] = 2 * c + 1, lim[5] = c * 9 / 10;
    for (k = 0; k < 6; k++) {
        CHECK_EQ_INT(sd__count_ops_below(ctx, n, roots, 0, lim[k], &o, &over), SD_OK);
        if (over) CHECK_MSG(total(&o) >= lim[k], "limit %zu: %zu", lim[k], total(&o));
        else CHECK_MSG(memcmp(&o, &exact, sizeof o) == 0, "limit %zu: %zu, exact %zu", lim[k], total(&o), c);
        if (lim[k] > c) CHECK_EQ_INT(over, 0);
    }
}

/* count_ops on a model's gravity vector is what sd_codegen_stats reports
 * for the gravity function when no compact form competes; the counts below
 * a limit of its M, C, G and tau keep to check_below. */
TEST(matches_stats)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, "examples/robots/puma560.sdm");
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d) {
        sd_function_stats st[SD_CODEGEN_NFUNCS];
        sd_op_counts o;
        CHECK_EQ_INT(sd_codegen_stats(d, NULL, st), SD_OK);
        CHECK_EQ_INT(sd_codegen_count_ops(ctx, d->n, d->G, NULL, &o), SD_OK);
        CHECK(total(&o) >= total(&st[2].ops));
        if (!d->G_compact) CHECK_EQ_INT(total(&o), total(&st[2].ops));
        /* the targets for the PUMA 560 with numeric parameters */
        CHECK(total(&st[4].ops) < 700);
        CHECK(total(&st[0].ops) < 388);
        CHECK(total(&st[2].ops) < 57);
        check_below(ctx, d->n * d->n, d->M);
        check_below(ctx, d->n * d->n, d->C);
        check_below(ctx, d->n, d->G);
        check_below(ctx, d->n, d->tau);
        sd_dynamics_free(d);
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* A joint angle with a constant offset, as line frames and URDF exports
 * make them: sin(q + c) and cos(q + c) are the kernel's one call on q and
 * the addition theorem (lower.c), never math calls of their own. */
TEST(angle_offset_through_kernel)
{
    static const char text[] = "model offset\ncoord q revolute\ngravity 0, -9.81, 0\n"
                               "point bob mass 2 at 0.7*cos(q + 0.3), 0.7*sin(q + 0.3), 0\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "offset.sdm", text, sizeof text - 1);
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL;
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d) {
        sd_function_stats st[SD_CODEGEN_NFUNCS];
        sd_codegen_opts libm;
        int k;
        CHECK_EQ_INT(sd_codegen_stats(d, NULL, st), SD_OK);
        for (k = 0; k < SD_CODEGEN_NFUNCS; k++) CHECK_MSG(st[k].ops.call <= 1, "%s: %zu calls", st[k].name, st[k].ops.call);
        CHECK_EQ_INT((int)st[2].ops.call, 1); /* gravity: m g l cos(q + c) */
        /* with libm's sin and cos the offset stays in the argument */
        memset(&libm, 0, sizeof libm);
        libm.libm_trig = 1;
        CHECK_EQ_INT(sd_codegen_stats(d, &libm, st), SD_OK);
        CHECK_EQ_INT((int)st[2].ops.call, 1);
        sd_dynamics_free(d);
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(common_coefficient_factored);
    RUN(subsets_reused);
    RUN(edge_cases);
    RUN(matches_stats);
    RUN(angle_offset_through_kernel);
    return TEST_REPORT();
}
