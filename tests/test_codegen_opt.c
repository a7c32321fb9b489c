/* tests/test_codegen_opt.c -- sd_codegen_count_ops and the lowering of
 * linear combinations (common coefficients factored, computed sums reused),
 * checked against the emitted code of real models. */
#include <stdint.h>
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

/* The model at path, derived (NULL after a failed check). */
static sd_dynamics *load_derived(sd_ctx *ctx, const char *path, sd_model **m)
{
    sd_dynamics *d;
    *m = sd_model_load(ctx, path);
    d = *m ? sd_model_derive(*m, NULL) : NULL;
    CHECK_MSG(d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    return d;
}

/* A count below a limit: either the exact figures of the count without one
 * (then the limit did not matter), or over, with figures at least the
 * limit; a limit above the exact figure is never over.  Which order of
 * lowering is counted first and where each stops must not show. */
static void check_below(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd_memo *syms)
{
    sd_op_counts exact, o;
    size_t c, lim[6], k;
    int over;
    CHECK_EQ_INT(sd__count_ops_below(ctx, n, roots, syms, 0, SIZE_MAX, &exact, &over), SD_OK);
    CHECK_EQ_INT(over, 0);
    c = total(&exact);
    lim[0] = 1, lim[1] = c / 2, lim[2] = c, lim[3] = c + 1, lim[4] = 2 * c + 1, lim[5] = c * 9 / 10;
    for (k = 0; k < 6; k++) {
        CHECK_EQ_INT(sd__count_ops_below(ctx, n, roots, syms, 0, lim[k], &o, &over), SD_OK);
        if (over) CHECK_MSG(total(&o) >= lim[k], "limit %zu: %zu", lim[k], total(&o));
        else CHECK_MSG(memcmp(&o, &exact, sizeof o) == 0, "limit %zu: %zu, exact %zu", lim[k], total(&o), c);
        if (lim[k] > c) CHECK_EQ_INT(over, 0);
    }
}

/* count_ops on a model's gravity vector is what sd_codegen_stats reports
 * for the gravity function when no compact form competes.  And the
 * derivation's count of a form (sd__count_ops_below with the coordinates,
 * forms.c) is the header's: on the Panda URDF's line frames joints are
 * Rz(q + theta0) with offsets that are not right angles (those are
 * constant rotations of their own, line_frames.c), whose sine and cosine
 * the header takes from the kernel by the addition theorem; without the
 * coordinates the count sees one addition each, fewer operations than the
 * header has.
 * The counts below a limit of the PUMA's M, C, G and tau keep to
 * check_below. */
TEST(matches_stats)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m;
    sd_dynamics *d = load_derived(ctx, "examples/robots/puma560.sdm", &m);
    sd_function_stats st[SD_CODEGEN_NFUNCS];
    sd_op_counts o, without;
    sd__coords coords;
    int over, k;
    if (d) {
        CHECK_EQ_INT(sd_codegen_stats(d, NULL, st), SD_OK);
        CHECK_EQ_INT(sd_codegen_count_ops(ctx, d->n, d->G, NULL, &o), SD_OK);
        CHECK(total(&o) >= total(&st[2].ops));
        if (!d->G_compact) CHECK_EQ_INT(total(&o), total(&st[2].ops));
        /* the targets for the PUMA 560 with numeric parameters */
        CHECK(total(&st[4].ops) < 700);
        CHECK(total(&st[0].ops) < 388);
        CHECK(total(&st[2].ops) < 57);
        /* with the coordinates, as the derivation counts, and without */
        CHECK_EQ_INT(sd__coords_init(ctx, &coords, d->n, d->q), 0);
        for (k = 0; k < 2; k++) {
            check_below(ctx, d->n * d->n, d->M, k ? &coords.map : NULL);
            check_below(ctx, d->n * d->n, d->C, k ? &coords.map : NULL);
            check_below(ctx, d->n, d->G, k ? &coords.map : NULL);
            check_below(ctx, d->n, d->tau, k ? &coords.map : NULL);
        }
        sd__coords_free(ctx, &coords);
        sd_dynamics_free(d);
    }
    sd_model_free(m);
    if ((d = load_derived(ctx, "examples/robots/panda.urdf", &m)) != NULL) {
        CHECK_EQ_INT(sd_codegen_stats(d, NULL, st), SD_OK);
        CHECK_EQ_INT(sd__coords_init(ctx, &coords, d->n, d->q), 0);
        CHECK_EQ_INT(sd__count_ops_below(ctx, d->n, d->tau, &coords.map, 0, SIZE_MAX, &o, &over), SD_OK);
        CHECK_EQ_INT(sd__count_ops_below(ctx, d->n, d->tau, NULL, 0, SIZE_MAX, &without, &over), SD_OK);
        if (!d->tau_compact) CHECK_EQ_INT(total(&o), total(&st[4].ops));
        CHECK(total(&without) < total(&o));
        sd__coords_free(ctx, &coords);
        sd_dynamics_free(d);
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* The operations of the roots lowered in one order, by the building blocks
 * of the lowering (not sd__count_ops_below): every symbol an input, the sums
 * smallest first when pre. */
static sd_op_counts one_order(sd_ctx *ctx, size_t n, sd_expr *const *roots, const sd_memo *syms, int pre)
{
    ir r;
    outs os;
    prog p;
    rootlist rs;
    sd_op_counts o;
    size_t i;
    memset(&o, 0xff, sizeof o);
    memset(&os, 0, sizeof os);
    sd__ir_init(&r, ctx, syms, 0, 0, (1 << V_NCLASS) - 1);
    r.anysym = 1;
    rs.e = (sd_expr **)roots;
    rs.n = rs.cap = n;
    if (pre) sd__prelower(&r, &rs);
    for (i = 0; i < n; i++) sd__outs_add(&r, &os, "r", i, sd__ir_mat(&r, sd__lower_or_zero(&r, roots[i])), 0);
    CHECK(!r.failed);
    if (!r.failed && sd__prog_analyse(&r, &os, &p, &o) == 0) sd__prog_free(ctx, &p);
    sd_ctx_dealloc(ctx, os.o, os.cap * sizeof *os.o);
    sd__ir_free(&r);
    return o;
}

/* sd__count_ops_below without a limit is the cheaper of the two orders (the
 * plain one on a tie), however it gets there: where the plain order builds
 * the prelower order's program (sums that are the roots, none inside
 * another, sizes not decreasing) it lowers once.  Hand-made roots of that
 * kind and of the others, and the planar arm's M, C and G. */
TEST(count_is_the_cheaper_order)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    const char *sets[][3] = {{"a*x + b*y", "a*x + b*y + c*z", "2*a*x + 2*b*y + c*z*w"},
                             {"a*x + b*y + c*z", "a*x + b*y", NULL},
                             {"a*(x + y) + b*y", "x + y + z", "c*z*w + a*x"},
                             {"-a*x - b*y", "a*x*y + b*y*z + c", "sin(q + x) + x*y"}};
    sd_expr *e[3];
    sd_op_counts o, pre, plain, want;
    sd_model *m;
    sd_dynamics *d;
    sd__coords coords;
    size_t i, j;
    int over, k;
    for (i = 0; i < sizeof sets / sizeof sets[0]; i++) {
        for (j = 0; j < 3 && sets[i][j]; j++) e[j] = P(ctx, sets[i][j]);
        pre = one_order(ctx, j, e, NULL, 1);
        plain = one_order(ctx, j, e, NULL, 0);
        want = sd__op_cost(&pre) < sd__op_cost(&plain) ? pre : plain;
        CHECK_EQ_INT(sd__count_ops_below(ctx, j, e, NULL, 0, SIZE_MAX, &o, &over), SD_OK);
        CHECK_MSG(memcmp(&o, &want, sizeof o) == 0, "set %zu: %zu, want %zu", i, total(&o), total(&want));
    }
    if ((d = load_derived(ctx, "examples/lecture/planar2.sdm", &m)) != NULL) {
        CHECK_EQ_INT(sd__coords_init(ctx, &coords, d->n, d->q), 0);
        for (k = 0; k < 4; k++) {
            /* k = 3: the Coriolis matrix's second row, roots no count of
             * the derivation had */
            sd_expr **v = k == 0 ? d->M : k == 1 ? d->C : k == 2 ? d->G : d->C + d->n;
            size_t n = k == 0 ? d->n * d->n : d->n;
            pre = one_order(ctx, n, v, &coords.map, 1);
            plain = one_order(ctx, n, v, &coords.map, 0);
            want = sd__op_cost(&pre) < sd__op_cost(&plain) ? pre : plain;
            CHECK_EQ_INT(sd__count_ops_below(ctx, n, v, &coords.map, 0, SIZE_MAX, &o, &over), SD_OK);
            CHECK_MSG(memcmp(&o, &want, sizeof o) == 0, "quantity %d: %zu, want %zu", k, total(&o), total(&want));
            /* the order the generator takes from the count is the one that
             * wins, the plain one on a tie */
            if (k == 3) CHECK_EQ_INT(sd__count_order(ctx, d->n, d->q, n, v), -1);
            CHECK_EQ_INT(sd__count_ops_coords(ctx, n, v, &coords, SIZE_MAX, &o, &over), SD_OK);
            CHECK_MSG(memcmp(&o, &want, sizeof o) == 0, "quantity %d: %zu, want %zu", k, total(&o), total(&want));
            CHECK_EQ_INT(sd__count_order(ctx, d->n, d->q, n, v), sd__op_cost(&pre) < sd__op_cost(&plain));
            /* not for other coordinates, nor for the roots in part */
            CHECK_EQ_INT(sd__count_order(ctx, d->n - 1, d->q, n, v), -1);
            CHECK_EQ_INT(sd__count_order(ctx, d->n, d->q, n - 1, v), -1);
        }
        sd__coords_free(ctx, &coords);
        sd_dynamics_free(d);
    }
    sd_model_free(m);
    sd_ctx_free(ctx);
}

/* A joint angle with a constant offset, as line frames and URDF exports
 * make them: sin(q + c) and cos(q + c) are the kernel's one call on q and
 * the addition theorem (lower.c), 3 operations, never math calls of their
 * own; with libm one call of q + c.  The derivation counts the kernel's
 * price, so on this pendulum it takes G's normal form a cos q - b sin q
 * (3 operations against 4 for m g l cos(q + c)); the form with the offset,
 * whose libm header is checked, is the derivation's without simplification. */
TEST(angle_offset_through_kernel)
{
    static const char text[] = "model offset\ncoord q revolute\ngravity 0, -9.81, 0\n"
                               "point bob mass 2 at 0.7*cos(q + 0.3), 0.7*sin(q + 0.3), 0\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_read(ctx, "offset.sdm", text, sizeof text - 1);
    sd_derive_opts plain;
    sd_dynamics *d = m ? sd_model_derive(m, NULL) : NULL, *raw;
    memset(&plain, 0, sizeof plain);
    plain.simplify = SD_SIMPLIFY_OFF;
    raw = m ? sd_model_derive(m, &plain) : NULL;
    CHECK_MSG(d != NULL && raw != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d && raw) {
        sd_function_stats st[SD_CODEGEN_NFUNCS];
        sd_codegen_opts libm;
        int k;
        CHECK_EQ_INT(sd_codegen_stats(d, NULL, st), SD_OK);
        for (k = 0; k < SD_CODEGEN_NFUNCS; k++) CHECK_MSG(st[k].ops.call <= 1, "%s: %zu calls", st[k].name, st[k].ops.call);
        CHECK_EQ_INT((int)st[2].ops.call, 1);
        CHECK_EQ_INT((int)total(&st[2].ops), 3);
        /* m g l cos(q + c): the kernel's call, 3 operations and the product */
        CHECK_EQ_INT(sd_codegen_stats(raw, NULL, st), SD_OK);
        CHECK_EQ_INT((int)st[2].ops.call, 1);
        CHECK_EQ_INT((int)total(&st[2].ops), 4);
        /* with libm's sin and cos the offset stays in the argument */
        memset(&libm, 0, sizeof libm);
        libm.libm_trig = 1;
        CHECK_EQ_INT(sd_codegen_stats(raw, &libm, st), SD_OK);
        CHECK_EQ_INT((int)st[2].ops.call, 1);
        CHECK_EQ_INT((int)total(&st[2].ops), 2);
    }
    sd_dynamics_free(d);
    sd_dynamics_free(raw);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(common_coefficient_factored);
    RUN(subsets_reused);
    RUN(edge_cases);
    RUN(matches_stats);
    RUN(count_is_the_cheaper_order);
    RUN(angle_offset_through_kernel);
    return TEST_REPORT();
}
