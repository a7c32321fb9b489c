/*
 * src/codegen/codegen_c.c -- the firmware-ready C99 header (sd_codegen_c)
 * and the operation counts of its functions (sd_codegen_stats).
 *
 * Each generated function is lowered into the IR of src/lower (lower.h) by
 * the function builders below, then analysed there (liveness, counts) and
 * printed here.  The same IR is counted for sd_codegen_stats and printed for
 * sd_codegen_c, so the figures are those of the emitted code; output is
 * byte-identical from run to run.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "codegen_internal.h"
#include "expr/intpow.h"
#include "expr/numfmt.h"
#include "symdyn/version.h"

/* ------------------------------------------------------------------------ */
/* The functions of the header                                               */

enum {
    F_MASS, F_CORIOLIS, F_GRAVITY, F_DISSIPATION, F_INVERSE, F_FORWARD, F_KINETIC, F_POTENTIAL
};

static const char *const fn_names[SD_CODEGEN_NFUNCS] = {
    "mass_matrix", "coriolis_matrix", "gravity", "dissipation",
    "inverse_dynamics", "forward_dynamics", "kinetic_energy", "potential_energy"};

/* variable classes each function takes, in signature order */
static const int fn_args[SD_CODEGEN_NFUNCS] = {
    1 << V_P | 1 << V_Q,
    1 << V_P | 1 << V_Q | 1 << V_QD,
    1 << V_P | 1 << V_Q,
    1 << V_P | 1 << V_Q | 1 << V_QD,
    1 << V_P | 1 << V_Q | 1 << V_QD | 1 << V_QDD,
    1 << V_P | 1 << V_Q | 1 << V_QD | 1 << V_TAU,
    1 << V_P | 1 << V_Q | 1 << V_QD,
    1 << V_P | 1 << V_Q};

#define VARIANT_COMPACT 1   /* the *_compact forms of the dynamics */
#define VARIANT_COMPOSE 2   /* inverse dynamics as M qdd + V + G + D, T as 1/2 qd^T M qd */
#define VARIANT_PRELOWER 4  /* sums lowered smallest first (prelower) */
#define VARIANT_REVERSED 8  /* forward_dynamics of more than REVERSED_MIN_OPS: M factored leaves first */
/* The size from which forward_dynamics also tries the reversed factorisation:
 * every example's and arm's is below it, so their headers stay as they were.
 * Not the inline budget, which changes the printing only: a header over it
 * computes the same bits (codegen_same_values_kuka_iiwa_urdf). */
#define REVERSED_MIN_OPS 2500
#define NVARIANTS 16

/* A function of the header: one of the fixed ones (fn) or an optional one
 * (x != NULL, codegen_extra.c). */
typedef struct job {
    int fn;
    const cg_func *x;
} job;

static int job_args(const job *j) { return j->x ? j->x->args : fn_args[j->fn]; }

/* The fixed functions try NVARIANTS variants; an optional one each of its
 * forms, lowered in order and with the sums smallest first. */
static int job_nvariants(const job *j) { return j->x ? 2 * (int)j->x->nforms : NVARIANTS; }

static int job_prelower(const job *j, int variant)
{
    return j->x ? variant & 1 : variant & VARIANT_PRELOWER;
}

/* Builds the IR of function fn; returns 0, or -1 on error, or 1 if the
 * variant does not apply (nothing to try). */
static int build_pass(const gen *g, int fn, int variant, ir *r, outs *os);

static int build_job_pass(const gen *g, const job *j, int variant, ir *r, outs *os)
{
    size_t form = (size_t)variant >> 1;
    if (!j->x) return build_pass(g, j->fn, variant, r, os);
    os->n = 0;
    return j->x->build ? j->x->build(g, j->x, form, r, os) : sd__cg_lower_arrays(g, j->x, form, r, os);
}

/* The roots variant would lower, in order (a pass that lowers nothing):
 * 0, or 1 if the variant does not apply, -1 on error. */
/* r emptied for a build of j: the tables of an earlier build kept (what
 * sd__ir_reset keeps, the constant memo included, is the same for any
 * lowering with these symbols) */
static void ir_ready(const job *j, ir *r)
{
    sd__ir_reset(r);
    r->allowed = job_args(j);
}

static int collect_roots(const gen *g, const job *j, int variant, rootlist *rs)
{
    ir *r = &g->pool[2];
    outs os;
    int rc;
    memset(&os, 0, sizeof os);
    ir_ready(j, r);
    r->collect = rs;
    rc = build_job_pass(g, j, variant, r, &os);
    if (r->failed) rc = -1;
    r->collect = NULL;
    sd_ctx_dealloc(g->ctx, os.o, os.cap * sizeof *os.o);
    return rc;
}

/* rcs[v] - 2: collect_roots' answer for variant v into roots[v], asked once */
static int job_roots(const gen *g, const job *j, int v, rootlist *roots, int *rcs)
{
    if (!rcs[v]) rcs[v] = collect_roots(g, j, v, &roots[v]) + 2;
    return rcs[v];
}

/* rs: the roots collect_roots listed for the variant, or NULL to list them
 * here where the variant lowers its sums smallest first. */
static int build(const gen *g, const job *j, int variant, ir *r, outs *os, const rootlist *rs)
{
    rootlist own;
    int rc = 0;
    memset(&own, 0, sizeof own);
    if (!rs && job_prelower(j, variant)) rc = collect_roots(g, j, variant, &own);
    ir_ready(j, r);
    if (rc == 0) {
        if (job_prelower(j, variant)) sd__prelower(r, rs ? rs : &own);
        rc = r->failed ? -1 : build_job_pass(g, j, variant, r, os);
    }
    sd_ctx_dealloc(g->ctx, own.e, own.cap * sizeof *own.e);
    return rc;
}

/* forward_dynamics: M (lower half) and b = tau - (V + G + D) with shared
 * CSE, then qdd = M^-1 b by LDL^T. */
static int build_forward(const gen *g, int variant, ir *r, outs *os)
{
    size_t n = g->n, i;
    size_t nn = n * n;
    size_t sz = (3 * nn + 2 * n) * sizeof(int);
    int *mem = sd_ctx_alloc(g->ctx, sz), *y;
    if (!mem) return sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
    memset(mem, 0xff, sz); /* -1: no node, also where a failure stops early */
    y = mem + 3 * nn + n;
    sd__cg_forward_qdd(g, variant & VARIANT_COMPACT, variant & VARIANT_REVERSED, r, mem, mem + nn, mem + 2 * nn, mem + 3 * nn, y);
    for (i = 0; i < n; i++) sd__outs_add(r, os, "qdd", i, y[i], 0);
    sd_ctx_dealloc(g->ctx, mem, sz);
    return r->failed ? -1 : 0;
}

static int build_pass(const gen *g, int fn, int variant, ir *r, outs *os)
{
    const sd_dynamics *d = g->d;
    size_t n = g->n, i, j;
    os->n = 0;
    if ((variant & VARIANT_REVERSED) && fn != F_FORWARD) return 1;
    if ((variant & VARIANT_COMPOSE) && fn != F_INVERSE && fn != F_KINETIC) return 1;
    if ((variant & VARIANT_COMPACT) && fn != F_INVERSE && fn != F_FORWARD) {
        sd_expr **c = fn == F_MASS ? d->M_compact : fn == F_CORIOLIS ? d->C_compact
                    : fn == F_GRAVITY ? d->G_compact : fn == F_DISSIPATION ? d->D_compact : NULL;
        int have = fn == F_KINETIC ? ((variant & VARIANT_COMPOSE) ? d->M_compact != NULL : d->T_compact != NULL)
                 : fn == F_POTENTIAL ? d->U_compact != NULL : c != NULL;
        if (!have) return 1;
    }
    if ((variant & VARIANT_COMPACT) && fn == F_INVERSE && !(variant & VARIANT_COMPOSE) &&
        !d->tau_compact)
        return 1;
    switch (fn) {
    case F_MASS:
        /* the lower half, row by row; the upper half mirrors it */
        for (i = 0; i < n; i++) {
            for (j = 0; j <= i; j++) {
                int v = sd__ir_mat(r, sd__lower_or_zero(r, sd__cg_pick(d->M, d->M_compact, i * n + j, variant & VARIANT_COMPACT)));
                sd__outs_add(r, os, "M", i * n + j, v, 0);
            }
        }
        for (i = 0; i < n; i++)
            for (j = i + 1; j < n; j++) sd__outs_add(r, os, "M", i * n + j, -1, j * (j + 1) / 2 + i);
        break;
    case F_CORIOLIS:
        for (i = 0; i < n * n; i++)
            sd__outs_add(r, os, "C", i, sd__ir_mat(r, sd__lower_or_zero(r, sd__cg_pick(d->C, d->C_compact, i, variant & VARIANT_COMPACT))), 0);
        break;
    case F_GRAVITY:
        for (i = 0; i < n; i++)
            sd__outs_add(r, os, "G", i, sd__ir_mat(r, sd__lower_or_zero(r, sd__cg_pick(d->G, d->G_compact, i, variant & VARIANT_COMPACT))), 0);
        break;
    case F_DISSIPATION:
        for (i = 0; i < n; i++)
            sd__outs_add(r, os, "D", i, sd__ir_mat(r, sd__lower_or_zero(r, sd__cg_pick(d->D, d->D_compact, i, variant & VARIANT_COMPACT))), 0);
        break;
    case F_INVERSE:
        for (i = 0; i < n; i++) {
            sv t;
            if (!(variant & VARIANT_COMPOSE)) {
                t = sd__lower_or_zero(r, sd__cg_pick(d->tau, d->tau_compact, i, variant & VARIANT_COMPACT));
            } else {
                /* bias first, then the rows of M times qdd */
                t = sd__lower_or_zero(r, d->V ? d->V[i] : NULL);
                t = sd__sv_add(r, t, sd__lower_or_zero(r, sd__cg_pick(d->G, d->G_compact, i, variant & VARIANT_COMPACT)));
                t = sd__sv_add(r, t, sd__lower_or_zero(r, sd__cg_pick(d->D, d->D_compact, i, variant & VARIANT_COMPACT)));
                for (j = 0; j < n; j++) {
                    size_t k = i >= j ? i * n + j : j * n + i;
                    sv m = sd__lower_or_zero(r, sd__cg_pick(d->M, d->M_compact, k, variant & VARIANT_COMPACT));
                    t = sd__sv_add(r, t, sd__sv_mul(r, m, sd__sv_make(sd__ir_var(r, V_QDD, (int)j), 0)));
                }
            }
            sd__outs_add(r, os, "tau", i, sd__ir_mat(r, t), 0);
        }
        break;
    case F_FORWARD:
        if (build_forward(g, variant, r, os) != 0) return -1;
        break;
    case F_KINETIC:
        if (variant & VARIANT_COMPOSE) {
            /* T = sum_i qd_i (1/2 M_ii qd_i + sum_{j<i} M_ij qd_j): the mass
             * matrix's program and n(n+3)/2 operations more, which wins
             * where the expanded T is larger than M (issue 17) */
            sv t = sd__sv_make(sd__ir_int(r, 0), 0);
            for (i = 0; i < n; i++) {
                sv qi = sd__sv_make(sd__ir_var(r, V_QD, (int)i), 0);
                sv w = sd__sv_mul(r, sd__lower_or_zero(r, sd__cg_pick(d->M, d->M_compact, i * n + i, variant & VARIANT_COMPACT)),
                                  sd__sv_mul(r, qi, sd__sv_make(sd__ir_num(r, sd_expr_rational(r->ctx, 1, 2)), 0)));
                for (j = 0; j < i; j++) {
                    sv m = sd__lower_or_zero(r, sd__cg_pick(d->M, d->M_compact, i * n + j, variant & VARIANT_COMPACT));
                    w = sd__sv_add(r, w, sd__sv_mul(r, m, sd__sv_make(sd__ir_var(r, V_QD, (int)j), 0)));
                }
                t = sd__sv_add(r, t, sd__sv_mul(r, qi, w));
            }
            sd__outs_add(r, os, NULL, 0, sd__ir_mat(r, t), 0);
            break;
        }
        sd__outs_add(r, os, NULL, 0,
                 sd__ir_mat(r, sd__lower_or_zero(r, (variant & VARIANT_COMPACT) && d->T_compact ? d->T_compact : d->T)), 0);
        break;
    case F_POTENTIAL:
        sd__outs_add(r, os, NULL, 0,
                 sd__ir_mat(r, sd__lower_or_zero(r, (variant & VARIANT_COMPACT) && d->U_compact ? d->U_compact : d->U)), 0);
        break;
    }
    return r->failed ? -1 : 0;
}

/* ------------------------------------------------------------------------ */
/* Liveness, counting and printing                                           */

/* Stores early (M and C): each output is stored right after the last
 * temporary it reads is defined, rather than all at the end, so that no
 * value waits in a register (or, spilled, on the stack) for the end: the
 * iiwa's coriolis_matrix is 11% smaller on a Cortex-M4F that way, with the
 * same operations.  Only where the output is a matrix, which no caller
 * passes as an input vector too: a vector output (tau, qdd, G) stays last,
 * so that storing it cannot overwrite an input that is read later. */
static int stores_early(const job *j) { return !j->x && (j->fn == F_MASS || j->fn == F_CORIOLIS); }

static void put_str(sd_buf *b, const char *s) { sd__buf_add(b, s, strlen(s)); }

static void put_double(sd_buf *b, double v, int fl)
{
    sd_buf_put_double(b, v);
    if (fl) sd_buf_puts(b, "f");
}

/* A rational whose denominator is 2^a 5^b as the exact decimal
 * ("2.44183" for 244183/100000, as the URDF wrote it): the compiler rounds
 * the literal correctly, as it rounds the quotient of two exact doubles.
 * 0 when it has no such form or does not fit 64 bits. */
static int put_decimal(sd_buf *b, int64_t nu, int64_t de, const char *f)
{
    int64_t m = 1, rest = de;
    uint64_t mag, scaled, p10 = 1;
    int k = 0, twos = 0, fives = 0;
    char digits[24];
    int nd;
    while (rest % 2 == 0) rest /= 2, twos++;
    while (rest % 5 == 0) rest /= 5, fives++;
    if (rest != 1 || nu == INT64_MIN) return 0;
    k = twos > fives ? twos : fives;
    if (k > 19) return 0; /* 10^k and the scale 10^k / de beyond 64 bits */
    for (int i = 0; i < k - twos; i++) m *= 2;
    for (int i = 0; i < k - fives; i++) m *= 5;
    mag = (uint64_t)(nu < 0 ? -nu : nu);
    if (mag > UINT64_MAX / (uint64_t)m) return 0;
    scaled = mag * (uint64_t)m;
    for (int i = 0; i < k; i++) p10 *= 10;
    /* the k digits of the fraction, leading zeros included, by hand: a
     * snprintf costs more than the rest of the statement's printing */
    {
        uint64_t frac = scaled % p10;
        int w = k ? k : 1; /* as %0*llu: one digit at least */
        for (nd = w; nd > 0; nd--, frac /= 10) digits[nd - 1] = (char)('0' + frac % 10);
        nd = w;
        digits[nd] = 0;
    }
    while (nd > 1 && digits[nd - 1] == '0') digits[--nd] = 0;
    if (nu < 0) SD__BUF_LIT(b, "-");
    sd__buf_put_int(b, (long long)(scaled / p10)); /* < 2^64 / 10: k >= 1 */
    SD__BUF_LIT(b, ".");
    sd__buf_add(b, digits, (size_t)nd);
    put_str(b, f);
    return 1;
}

/* exact rationals exactly: n.0, a decimal fraction in decimal (0.5, 0.125,
 * 2.44183), otherwise (n.0/d.0), folded by the compiler */
static void put_number(sd_buf *b, const sd_expr *e, int fl)
{
    const char *f = fl ? "f" : "";
    if (sd_expr_kind(e) == SD_NUM) {
        int64_t nu, de;
        sd_expr_num_value(e, &nu, &de);
        if (de == 1) {
            sd__buf_put_int(b, (long long)nu);
            SD__BUF_LIT(b, ".0");
            put_str(b, f);
        } else if (!put_decimal(b, nu, de, f)) {
            sd_buf_printf(b, "(%lld.0%s/%lld.0%s)", (long long)nu, f, (long long)de, f);
        }
        return;
    }
    put_double(b, sd_expr_number_to_double(e), fl);
}

static const char *const var_arrays[V_NCLASS] = {"p", "q", "qd", "qdd", "tau"};

/* "P_real name[]" */
static void put_real_array(sd_buf *b, const char *P, const char *name)
{
    put_str(b, P);
    SD__BUF_LIT(b, "_real ");
    put_str(b, name);
    SD__BUF_LIT(b, "[]");
}

/* arr[idx] */
static void put_element(sd_buf *b, const char *arr, size_t idx)
{
    put_str(b, arr);
    SD__BUF_LIT(b, "[");
    sd__buf_put_int(b, (long long)idx);
    SD__BUF_LIT(b, "]");
}

/* "sJ, cJ" with the prefixes s and c */
static void put_sincos_pair(sd_buf *b, const char *s, const char *c, int J)
{
    put_str(b, s);
    sd__buf_put_int(b, J);
    SD__BUF_LIT(b, ", ");
    put_str(b, c);
    sd__buf_put_int(b, J);
}

static void put_operand(sd_buf *b, const gen *g, const ir *r, const prog *p, int id);

static void put_node_expr(sd_buf *b, const gen *g, const ir *r, const prog *p, int id)
{
    const irn *k = &r->nd[id];
    static const char *const opstr[] = {"", "", " + ", " - ", " * ", " / "}; /* 3 bytes each */
    const char *f = g->fl ? "f" : "";
    switch (k->op) {
    case OP_ADD:
    case OP_SUB:
    case OP_MUL:
    case OP_DIV:
        put_operand(b, g, r, p, k->a);
        sd__buf_add(b, opstr[k->op], 3);
        put_operand(b, g, r, p, k->b);
        break;
    case OP_NEG:
        SD__BUF_LIT(b, "-");
        put_operand(b, g, r, p, k->a);
        break;
    case OP_POW:
        sd_buf_printf(b, "pow%s(", f);
        put_operand(b, g, r, p, k->a);
        SD__BUF_LIT(b, ", ");
        put_operand(b, g, r, p, k->b);
        SD__BUF_LIT(b, ")");
        break;
    case OP_CALL:
        if (k->fn == SD_FN_SIGN) {
            SD__BUF_LIT(b, "(");
            put_operand(b, g, r, p, k->a);
            sd_buf_printf(b, " > 0.0%s ? 1.0%s : (", f, f);
            put_operand(b, g, r, p, k->a);
            sd_buf_printf(b, " < 0.0%s ? -1.0%s : 0.0%s))", f, f, f);
        } else {
            sd_buf_printf(b, "%s%s(", k->fn == SD_FN_ABS ? "fabs" : sd_fn_name((sd_fn)k->fn), f);
            put_operand(b, g, r, p, k->a);
            SD__BUF_LIT(b, ")");
        }
        break;
    default: put_operand(b, g, r, p, id); break;
    }
}

static void put_operand(sd_buf *b, const gen *g, const ir *r, const prog *p, int id)
{
    const irn *k = &r->nd[id];
    if (k->op == OP_NUM) {
        /* a negative literal as an operand: parenthesised, "x - (-2.0)" */
        size_t at = b->len;
        put_number(b, k->num, g->fl);
        if (!b->failed && b->len > at && b->data[at] == '-') {
            size_t len = b->len - at;
            SD__BUF_LIT(b, "()");
            if (!b->failed) {
                memmove(b->data + at + 1, b->data + at, len);
                b->data[at] = '(';
                b->data[at + len + 1] = ')';
            }
        }
    } else if (k->op == OP_VAR) {
        if (k->vc == V_P) {
            SD__BUF_LIT(b, "p->");
            put_str(b, g->pname[k->vi]);
        } else {
            put_element(b, var_arrays[k->vc], (size_t)k->vi);
        }
    } else if (sd__ir_is_trig_of_q(r, id)) {
        sd__buf_add(b, k->fn == SD_FN_SIN ? "s" : "c", 1);
        sd__buf_put_int(b, r->nd[k->a].vi + 1);
    } else if (sd__cg_is_inlined(r, p, id)) {
        put_node_expr(b, g, r, p, id);
    } else {
        SD__BUF_LIT(b, "t");
        sd__buf_put_int(b, p->tnum[id]);
    }
}

static const char *const arg_type[V_NCLASS] = {"params *", "real ", "real ", "real ", "real "};

/* The helpers of forward_dynamics, before it: its status tests are integer
 * comparisons of bit patterns (a union with uint32_t/uint64_t), which
 * -ffast-math (-ffinite-math-only) cannot optimise away as it does
 * `!(x > 0.0)` for a NaN x; on every failure q'' is written, all NaN, so
 * that no caller reads an unset array (and gcc -O2 sees none:
 * -Wmaybe-uninitialized).  docs/generated-code.md describes them. */
static void emit_fd_helpers(const gen *g, sd_buf *b)
{
    const char *P = g->prefix, *R = g->fl ? "float" : "double", *U = g->fl ? "uint32_t" : "uint64_t";
    const char *expo = g->fl ? "0x7f800000u" : "0x7ff0000000000000u";
    const char *qnan = g->fl ? "0x7fc00000u" : "0x7ff8000000000000u";
    size_t i;
    sd_buf_printf(b,
                  "/* forward_dynamics' status, by integer tests on the bit patterns: immune to\n"
                  " * -ffast-math.  1 if tol < x < Inf (x not NaN; tol >= 0, not NaN). */\n"
                  "static inline int %s_fd_pivot_ok(%s x, %s tol)\n{\n"
                  "    union { %s f; %s u; } a, t;\n    a.f = x;\n    t.f = tol;\n"
                  "    return t.u < a.u && a.u < %s;\n}\n\n",
                  P, R, R, R, U, expo);
    sd_buf_printf(b,
                  "/* qdd[] all NaN, and rc */\n"
                  "static inline int %s_fd_fail(%s_real qdd[], int rc)\n{\n"
                  "    union { %s f; %s u; } v;\n    v.u = %s;\n",
                  P, P, R, U, qnan);
    for (i = 0; i < g->n; i++) sd_buf_printf(b, "    qdd[%zu] = (%s_real)v.f;\n", i, P);
    sd_buf_printf(b, "    return rc;\n}\n\n"
                     "/* 0 if every qdd[i] is finite, else 2 with qdd[] all NaN */\n"
                     "static inline int %s_fd_result(%s_real qdd[])\n{\n"
                     "    union { %s f; %s u; } v;\n    int bad = 0;\n",
                  P, P, R, U);
    for (i = 0; i < g->n; i++)
        sd_buf_printf(b, "    v.f = (%s)qdd[%zu];\n    bad |= (v.u & %s) == %s;\n", R, i, expo, expo);
    /* one exit: MISRA-minded users ask for it where it is cheap */
    sd_buf_printf(b, "    return bad ? %s_fd_fail(qdd, 2) : 0;\n}\n\n", P);
}

/* The name printed after NAME_ and the signature comment, CasADi style:
 * "name:(q[2],qd[2])->(tau[2])". */
static const char *job_name(const job *j) { return j->x ? j->x->name : fn_names[j->fn]; }

/* The output array of a fixed function, NULL for a scalar one or an
 * optional one */
static const char *job_outarr(const job *j)
{
    int fn = j->fn;
    if (j->x) return NULL;
    return fn == F_MASS ? "M" : fn == F_CORIOLIS ? "C" : fn == F_GRAVITY ? "G" : fn == F_DISSIPATION ? "D"
         : fn == F_INVERSE ? "tau" : fn == F_FORWARD ? "qdd" : NULL;
}

/* "name[size]", after a comma unless first */
static void put_sized(sd_buf *b, int first, const char *name, size_t size)
{
    if (!first) SD__BUF_LIT(b, ",");
    put_str(b, name);
    SD__BUF_LIT(b, "[");
    sd__buf_put_int(b, (long long)size);
    SD__BUF_LIT(b, "]");
}

static void emit_signature_comment(const gen *g, const job *j, sd_buf *b)
{
    size_t n = g->n, k;
    int c, first = 1, fn = j->fn;
    const char *outarr = job_outarr(j);
    SD__BUF_LIT(b, "/* ");
    put_str(b, job_name(j));
    SD__BUF_LIT(b, ":(");
    for (c = V_Q; c < V_NCLASS; c++) {
        if (!(job_args(j) & (1 << c))) continue;
        put_sized(b, first, var_arrays[c], n);
        first = 0;
    }
    SD__BUF_LIT(b, ")->(");
    if (j->x) {
        for (k = 0; k < j->x->nout; k++)
            put_sized(b, k == 0, j->x->out[k].name, j->x->out[k].rows * j->x->out[k].cols);
    } else if (outarr) {
        put_sized(b, 1, outarr, fn == F_MASS || fn == F_CORIOLIS ? n * n : n);
    } else {
        put_str(b, fn == F_KINETIC ? "T" : "U");
    }
    SD__BUF_LIT(b, ") */\n");
}

/* An optional function's doc as a comment, and for a status function the
 * helper that makes every output NaN (-ffast-math proof, as fd_fail). */
static void emit_extra_head(const gen *g, const cg_func *x, sd_buf *b)
{
    const char *P = g->prefix, *R = g->fl ? "float" : "double", *U = g->fl ? "uint32_t" : "uint64_t";
    const char *s;
    size_t k, i;
    sd_buf_puts(b, "/*");
    for (s = x->doc; s && *s;) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        sd_buf_puts(b, len ? "\n * " : "\n *");
        sd_buf_putn(b, s, len);
        s = e ? e + 1 : s + len;
    }
    sd_buf_puts(b, "\n */\n");
    if (!x->status) return;
    sd_buf_printf(b, "/* every output NaN, and rc */\nstatic inline int %s_%s_fail(", P, x->name);
    for (k = 0; k < x->nout; k++) sd_buf_printf(b, "%s_real %s[], ", P, x->out[k].name);
    sd_buf_printf(b, "int rc)\n{\n    union { %s f; %s u; } v;\n    v.u = %s;\n", R, U,
                  g->fl ? "0x7fc00000u" : "0x7ff8000000000000u");
    for (k = 0; k < x->nout; k++)
        for (i = 0; i < x->out[k].rows * x->out[k].cols; i++)
            sd_buf_printf(b, "    %s[%zu] = (%s_real)v.f;\n", x->out[k].name, i, P);
    sd_buf_puts(b, "    return rc;\n}\n\n");
}

static void emit_fail_call(const gen *g, const job *j, sd_buf *b)
{
    size_t k;
    if (!j->x) {
        sd_buf_printf(b, "%s_fd_fail(qdd, 1)", g->prefix);
        return;
    }
    sd_buf_printf(b, "%s_%s_fail(", g->prefix, j->x->name);
    for (k = 0; k < j->x->nout; k++) sd_buf_printf(b, "%s, ", j->x->out[k].name);
    sd_buf_puts(b, "1)");
}

/* The variables t0 .. t(nslots-1) of a function over the inline budget,
 * a line of declarations about every 100 columns. */
static void emit_slot_decls(const gen *g, size_t nslots, sd_buf *b)
{
    size_t i, start = 0;
    for (i = 0; i < nslots; i++) {
        if (i == 0 || b->len - start >= 96) {
            if (i) sd_buf_puts(b, ";\n");
            start = b->len;
            sd_buf_printf(b, "    %s_real t%zu", g->prefix, i);
        } else {
            sd_buf_printf(b, ", t%zu", i);
        }
    }
    if (nslots) sd_buf_puts(b, ";\n");
}

static void emit_store(const gen *g, const ir *r, const prog *p, const outs *os, size_t i, sd_buf *b)
{
    const outv *o = &os->o[i];
    if (!o->arr) {
        SD__BUF_LIT(b, "    return ");
    } else {
        SD__BUF_LIT(b, "    ");
        put_element(b, o->arr, o->idx);
        SD__BUF_LIT(b, " = ");
    }
    if (o->val >= 0) put_operand(b, g, r, p, o->val);
    else put_element(b, os->o[o->copy_of].arr, os->o[o->copy_of].idx);
    SD__BUF_LIT(b, ";\n");
}

/* Emits one function; returns 1 if it calls P_sincos.  nslots > 0: the
 * temporaries are the variables assign_slots chose, else one constant
 * each.  anchor (stores_early): per output, store_anchor's node, else
 * NULL. */
static int emit_function(const gen *g, const job *jb, ir *r, const outs *os, prog *p, size_t nslots,
                         const plan *pl, const int *anchor, sd_buf *b)
{
    size_t i, ko, ka = 0;
    int used = 0, pass, c, tcount = 0, first = 1, uses_sincos = 0, fn = jb->fn, trig;
    unsigned char sincos_done[SINCOS_SEEN_BYTES];
    const char *P = g->prefix;
    const char *outarr = job_outarr(jb);
    int status = jb->x ? jb->x->status : fn == F_FORWARD;
    /* "    const P_real t", before most statements */
    char decl[sizeof g->prefix + 20];
    size_t ndecl = strlen(P);
    memcpy(decl, "    const ", 10);
    memcpy(decl + 10, P, ndecl);
    memcpy(decl + 10 + ndecl, "_real t", 7);
    ndecl += 17;
    memset(sincos_done, 0, sizeof sincos_done);
    for (i = 0; i < r->n; i++)
        if (p->live[i] && r->nd[i].op == OP_VAR) used |= 1 << r->nd[i].vc;
    if (jb->x) emit_extra_head(g, jb->x, b);
    emit_signature_comment(g, jb, b);
    if (!jb->x && fn == F_FORWARD) emit_fd_helpers(g, b);
    /* printed piece by piece, not by format: a header is mostly such
     * small pieces (sd__buf_add) */
    if (status) {
        SD__BUF_LIT(b, "static inline int ");
    } else if (outarr || jb->x) {
        SD__BUF_LIT(b, "static inline void ");
    } else {
        SD__BUF_LIT(b, "static inline ");
        put_str(b, P);
        SD__BUF_LIT(b, "_real ");
    }
    put_str(b, P);
    SD__BUF_LIT(b, "_");
    put_str(b, job_name(jb));
    SD__BUF_LIT(b, "(");
    for (c = 0; c < V_NCLASS; c++) {
        if (!(job_args(jb) & (1 << c))) continue;
        if (!first) SD__BUF_LIT(b, ", ");
        SD__BUF_LIT(b, "const ");
        put_str(b, P);
        SD__BUF_LIT(b, "_");
        put_str(b, arg_type[c]);
        put_str(b, var_arrays[c]);
        if (c != V_P) SD__BUF_LIT(b, "[]");
        first = 0;
    }
    if (outarr) {
        SD__BUF_LIT(b, ", ");
        put_real_array(b, P, outarr);
    }
    for (ko = 0; jb->x && ko < jb->x->nout; ko++) {
        if (!first || ko > 0) SD__BUF_LIT(b, ", ");
        put_real_array(b, P, jb->x->out[ko].name);
    }
    SD__BUF_LIT(b, ")\n{\n");
    for (c = 0; c < V_NCLASS; c++)
        if ((job_args(jb) & (1 << c)) && !(used & (1 << c))) {
            SD__BUF_LIT(b, "    (void)");
            put_str(b, var_arrays[c]);
            SD__BUF_LIT(b, ";\n");
        }
    /* an output of no entries (a regressor of a model without bodies) */
    for (ko = 0; jb->x && ko < jb->x->nout; ko++)
        if (jb->x->out[ko].rows * jb->x->out[ko].cols == 0) sd_buf_printf(b, "    (void)%s;\n", jb->x->out[ko].name);
    /* sin/cos of the coordinates first, then the temporaries in order */
    for (pass = 0; pass < 2; pass++) {
        size_t t;
        if (pass == 1) emit_slot_decls(g, nslots, b);
        for (t = 0; t < (pass == 1 && pl->ord ? pl->nord : r->n); t++) {
            const irn *k;
            int id;
            i = pass == 1 && pl->ord ? (size_t)pl->ord[t] : t;
            k = &r->nd[i];
            id = (int)i;
            if (!p->live[i] || k->op < OP_ADD || !sd__cg_in_pass(r, pl, i, pass)) continue;
            if (k->op == OP_CHECK) {
                sd_buf_printf(b, "    if (!%s_fd_pivot_ok((%s)", P, g->fl ? "float" : "double");
                put_operand(b, g, r, p, k->a);
                sd_buf_printf(b, ", (%s)", g->fl ? "float" : "double");
                put_operand(b, g, r, p, k->b);
                SD__BUF_LIT(b, ")) {\n        return ");
                emit_fail_call(g, jb, b);
                SD__BUF_LIT(b, ";\n    }\n");
                continue;
            }
            if (sd__cg_is_inlined(r, p, id)) continue;
            trig = sd__ir_is_trig_of_q(r, id);
            if (trig && !g->libm_trig) {
                /* one kernel call gives both; the first of the pair declares them */
                int j = r->nd[k->a].vi;
                if (!sd__sincos_first(sincos_done, j)) continue;
                /* "    P_real sJ, cJ;\n    P_sincos(q[j], &sJ, &cJ);\n", J = j + 1 */
                SD__BUF_LIT(b, "    ");
                put_str(b, P);
                SD__BUF_LIT(b, "_real ");
                put_sincos_pair(b, "s", "c", j + 1);
                SD__BUF_LIT(b, ";\n    ");
                put_str(b, P);
                SD__BUF_LIT(b, "_sincos(");
                put_element(b, "q", (size_t)j);
                SD__BUF_LIT(b, ", ");
                put_sincos_pair(b, "&s", "&c", j + 1);
                SD__BUF_LIT(b, ");\n");
                uses_sincos = 1;
                continue;
            }
            if (trig) {
                sd_buf_printf(b, "    const %s_real ", P);
                put_operand(b, g, r, p, id);
                SD__BUF_LIT(b, " = ");
            } else if (nslots) {
                SD__BUF_LIT(b, "    t");
                sd__buf_put_int(b, p->tnum[i]);
                SD__BUF_LIT(b, " = ");
            } else {
                p->tnum[i] = tcount++;
                sd__buf_add(b, decl, ndecl);
                sd__buf_put_int(b, p->tnum[i]);
                SD__BUF_LIT(b, " = ");
            }
            put_node_expr(b, g, r, p, id);
            SD__BUF_LIT(b, ";\n");
            /* anchors ascend with the ids (sorted by do_function) */
            for (; anchor && pass == 1 && ka < os->n && anchor[os->n + ka] == id; ka++)
                emit_store(g, r, p, os, (size_t)anchor[2 * os->n + ka], b);
        }
    }
    for (i = 0; i < os->n; i++)
        if (!anchor || anchor[i] < 0) emit_store(g, r, p, os, i, b);
    if (!jb->x && fn == F_FORWARD) sd_buf_printf(b, "    return %s_fd_result(qdd);\n", P);
    else if (status) sd_buf_puts(b, "    return 0;\n");
    sd_buf_puts(b, "}\n");
    return uses_sincos;
}

/* The flash and stack estimates of one function (docs/firmware.md has the
 * model and its calibration).  Code: bytes per arithmetic operation, per
 * division, per sincos call (the kernel is inlined into every function
 * that needs it), per other math call and per stored output.  Stack: a
 * frame, bytes per temporary live at once (max_live) and per operation
 * (gcc's scheduler stretches lifetimes in long functions).  Weighted
 * least-squares fits to the sizes (nm -S) and .su figures of
 * arm-none-eabi-gcc 12.2 -O2 over the float and double headers of every
 * example and robot; the firmware check (tests/firmware.cmake) compares
 * them again on every run. */
typedef struct cost_model {
    double base, op, div, sincos, call, out; /* flash bytes */
    double frame, live, sop;                 /* stack bytes */
} cost_model;

static const cost_model cost_models[SD_TARGET_COUNT][2] = {
    /* Cortex-M4F: double in software, float on the FPU */
    {{-2.3, 15.9, 90.6, 605.4, 64.1, 5.5, 15.47, 9.05, -0.09},
     {11.0, 6.7, 59.9, 253.4, 42.2, 2.3, 7.41, 1.04, 0.25}},
    /* Cortex-M0: both in software */
    {{1.5, 15.2, 97.1, 586.3, 67.0, 5.1, 17.22, 9.75, -0.15},
     {0.0, 9.3, 67.3, 336.3, 55.5, 3.6, 16.57, 4.26, -0.02}},
};

static void estimate(const gen *g, size_t nout, size_t nsincos, sd_function_stats *fs)
{
    const cost_model *c = &cost_models[g->target][g->fl ? 1 : 0];
    const sd_op_counts *o = &fs->ops;
    double ops = (double)(o->add + o->mul), calls = (double)(o->call - nsincos);
    double flash = c->base + c->op * ops + c->div * (double)o->div + c->sincos * (double)nsincos +
                   c->call * calls + c->out * (double)nout;
    double stack = c->frame + c->live * (double)fs->live + c->sop * ops;
    fs->flash = flash > 0 ? (size_t)(flash + 0.5) : 0;
    /* the stack is reserved in multiples of 8 bytes (AAPCS) */
    fs->stack = stack > 0 ? ((size_t)stack + 7) / 8 * 8 : 0;
}

/* Prelowered variants that never won on small functions: measured over the
 * 52 fixed functions of every example and shared robot (with and without
 * --float) and of the benchmark's chains (point masses and rigid links,
 * N = 2 to 8), where the sums lowered smallest first never counted fewer
 * operations than in the plain order for U and D, and never won against the
 * other variants for T as derived (the composition from M won) and for tau
 * as M qdd + V + G + D (tau as derived won).  Only below PRELOWER_SKIP_BELOW
 * (the cost of the best variant so far): the 128-body tree of the benchmark
 * has U of 7032 operations plain, 7024 prelowered (humanoid32's 1794 tie).
 * Each skipped variant is a lowering as large as the function's, more than a
 * tenth of a small model's code generation. */
#define PRELOWER_SKIP_BELOW 1000.0
static int prelower_never_wins(int fn, int variant, double best_cost)
{
    if (!(variant & VARIANT_PRELOWER) || best_cost >= PRELOWER_SKIP_BELOW) return 0;
    if (fn == F_POTENTIAL || fn == F_DISSIPATION) return 1;
    if (fn == F_KINETIC) return !(variant & VARIANT_COMPOSE);
    if (fn == F_INVERSE) return (variant & VARIANT_COMPOSE) != 0;
    return 0;
}

/* Whether derive's counts may know which order of lowering fn's roots wins
 * (sd__count_order): they count in double with the sincos kernel, and
 * these functions are their roots lowered in turn, nothing more (the forms
 * derive chose among; not forward_dynamics, which solves with them, nor
 * the functions whose sums smallest first are not tried, prelower_never_wins). */
static int order_known_applies(const gen *g, const job *j)
{
    if (j->x || g->fl || g->libm_trig) return 0;
    return j->fn == F_MASS || j->fn == F_CORIOLIS || j->fn == F_GRAVITY || j->fn == F_INVERSE;
}

/* Builds every applicable variant of the function, keeps the cheapest
 * (first on a tie), counts its operations into fs and, when b != NULL,
 * prints it (*uses_sincos |= 1 when it calls P_sincos); b == NULL: also the
 * temporaries live at once and the flash and stack estimates into fs.  The best IR so far and its
 * liveness are kept rather than built again at the end: the variants are
 * lowered into g->pool[0] and [1] in turn, the best one's tables set
 * aside. */
static sd_status do_function(const gen *g, const job *j, sd_buf *b, sd_function_stats *fs, int *uses_sincos)
{
    sd_op_counts *ops = &fs->ops;
    int variant, best = -1;
    double best_cost = 0.0;
    ir *r = &g->pool[0], *br = &g->pool[1];
    outs os, bos;
    prog p, bp;
    sd_op_counts cnt;
    sd_status st = SD_OK;
    /* a fixed function's roots per variant but the prelower bit, which
     * lowers the same roots in another order; rcs[v] - 2: collect_roots' */
    rootlist roots[NVARIANTS];
    int rcs[NVARIANTS];
    memset(roots, 0, sizeof roots);
    memset(rcs, 0, sizeof rcs);
    memset(ops, 0, sizeof *ops);
    memset(&os, 0, sizeof os);
    memset(&bos, 0, sizeof bos);
    memset(&bp, 0, sizeof bp);
    for (variant = 0; variant < job_nvariants(j); variant++) {
        int rc, keep = 0, v = variant & ~VARIANT_PRELOWER;
        /* the reversed factorisation only for a big forward_dynamics
         * (after the variants without it), and of the best of those alone:
         * each try builds the whole function again, the biggest of the
         * header */
        if (!j->x && (variant & VARIANT_REVERSED) &&
            (j->fn != F_FORWARD || best < 0 || (variant & ~VARIANT_REVERSED) != best ||
             ops->add + ops->mul + ops->div <= REVERSED_MIN_OPS))
            continue;
        if (!j->x && best >= 0 && prelower_never_wins(j->fn, variant, best_cost)) continue;
        /* the roots only where they are read: by the prelower pass, or to
         * compare compact entries with the plain ones (a plain variant that
         * does not apply says so when it is built) */
        if (!j->x && ((variant & VARIANT_PRELOWER) || (v & VARIANT_COMPACT))) {
            if (job_roots(g, j, v, roots, rcs) < 2 ||
                (rcs[v] == 2 && (v & VARIANT_COMPACT) && job_roots(g, j, v & ~VARIANT_COMPACT, roots, rcs) < 2)) {
                st = sd_ctx_status(g->ctx) ? sd_ctx_status(g->ctx) : SD_EINVAL;
                break;
            }
            if (rcs[v] > 2) continue; /* does not apply */
            /* compact entries that are all the plain ones build the same
             * program as the plain variant, which won the tie already */
            if ((v & VARIANT_COMPACT) && rcs[v & ~VARIANT_COMPACT] == 2 &&
                roots[v].n == roots[v & ~VARIANT_COMPACT].n &&
                (roots[v].n == 0 ||
                 memcmp(roots[v].e, roots[v & ~VARIANT_COMPACT].e, roots[v].n * sizeof *roots[v].e) == 0))
                continue;
        }
        /* the order that derive's count of the same roots found the
         * dearer would only be built to lose (sd__count_order): the winner
         * is the same, the first of the cheapest, as the loser is neither */
        if (v == 0 && order_known_applies(g, j)) {
            int order;
            if (job_roots(g, j, 0, roots, rcs) < 2) {
                st = sd_ctx_status(g->ctx) ? sd_ctx_status(g->ctx) : SD_EINVAL;
                break;
            }
            order = rcs[0] == 2 ? sd__count_order(g->ctx, g->n, g->d->q, roots[0].n, roots[0].e) : -1;
            if (order >= 0 && order != ((variant & VARIANT_PRELOWER) != 0)) continue;
        }
        rc = build(g, j, variant, r, &os, j->x ? NULL : &roots[v]);
        if (rc == 0 && sd__prog_analyse(r, &os, &p, &cnt) == 0) {
            if (best < 0 || sd__op_cost(&cnt) < best_cost) {
                keep = 1;
                best_cost = sd__op_cost(&cnt);
                *ops = cnt;
                sd__prog_free(g->ctx, &bp);
                bp = p;
            } else {
                sd__prog_free(g->ctx, &p);
            }
        }
        if (rc < 0 || r->failed) {
            st = sd_ctx_status(g->ctx) ? sd_ctx_status(g->ctx) : SD_EINVAL;
            break;
        }
        if (keep) {
            outs t = bos;
            ir *tr = br;
            best = variant;
            br = r;
            r = tr;
            bos = os;
            os = t;
        }
    }
    if (st == SD_OK && best < 0) st = sd_ctx_status(g->ctx) ? sd_ctx_status(g->ctx) : SD_EINVAL;
    if (st == SD_OK) {
        plan pl;
        memset(&pl, 0, sizeof pl);
        pl.early = stores_early(j) ? &bos : NULL;
        if (!j->x && j->fn == F_FORWARD) {
            if (sd__cg_dfs_order(g, br, &bp, &bos, &pl) != 0) st = SD_ENOMEM;
        } else if (!pl.early && !(j->x && j->x->status) && ops->add + ops->mul + ops->div > g->max_inline) {
            /* (a status function's pivot tests stay in id order, before
             * the reciprocals of their pivots) */
            if (sd__cg_body_order(g, br, &bp, &pl) != 0) st = SD_ENOMEM;
        }
        /* the estimates for sd_codegen_stats; the header prints none */
        if (st == SD_OK && !b) fs->live = sd__cg_max_live(g, br, &bp, &pl);
        if (sd_ctx_status(g->ctx) != SD_OK) st = sd_ctx_status(g->ctx); /* its out of memory */
        if (!b) estimate(g, bos.n, bp.nsincos, fs);
        if (st == SD_OK && b) {
            size_t nslots = ops->add + ops->mul + ops->div > g->max_inline ? sd__cg_assign_slots(g, br, &pl, &bp) : 0;
            size_t nab = 0;
            int *anchor = pl.early && sd_ctx_status(g->ctx) == SD_OK ? sd__cg_early_anchors(g, br, &bp, pl.early, &nab) : NULL;
            if (sd_ctx_status(g->ctx) != SD_OK) st = sd_ctx_status(g->ctx);
            else if (emit_function(g, j, br, &bos, &bp, nslots, &pl, anchor, b)) *uses_sincos = 1;
            if (anchor) sd_ctx_dealloc(g->ctx, anchor, nab);
        }
        if (pl.ord) sd_ctx_dealloc(g->ctx, pl.ord, pl.ordsz);
    }
    sd__prog_free(g->ctx, &bp);
    for (variant = 0; variant < NVARIANTS; variant++)
        sd_ctx_dealloc(g->ctx, roots[variant].e, roots[variant].cap * sizeof *roots[variant].e);
    sd_ctx_dealloc(g->ctx, os.o, os.cap * sizeof *os.o);
    sd_ctx_dealloc(g->ctx, bos.o, bos.cap * sizeof *bos.o);
    return st;
}

/* ------------------------------------------------------------------------ */
/* Names                                                                     */

static void gen_free(gen *g)
{
    size_t i;
    for (i = 0; g->pool && i < CG_POOL; i++) sd__ir_free(&g->pool[i]);
    if (g->pname) {
        for (i = 0; i < g->np; i++) sd_ctx_dealloc(g->ctx, g->pname[i], g->pnamesz[i]);
        sd_ctx_dealloc(g->ctx, g->pname, g->np * sizeof *g->pname);
        sd_ctx_dealloc(g->ctx, g->pnamesz, g->np * sizeof *g->pnamesz);
    }
    sd__memo_free(g->ctx, &g->syms);
}

static sd_status gen_init(gen *g, const sd_dynamics *d, const sd_codegen_opts *opts)
{
    size_t i, j;
    const char *src;
    memset(g, 0, sizeof *g);
    if (!d || !d->ctx) return SD_EINVAL;
    g->d = d;
    g->ctx = d->ctx;
    g->n = d->n;
    g->fl = opts ? opts->use_float : 0;
    g->libm_trig = opts ? opts->libm_trig : 0;
    g->wrapped = opts ? opts->assume_wrapped : 0;
    g->target = opts ? opts->target : SD_TARGET_CORTEX_M4F;
    g->max_inline = opts && opts->max_inline_ops ? opts->max_inline_ops : SD_CODEGEN_MAX_INLINE_OPS;
    if (g->target < 0 || g->target >= SD_TARGET_COUNT)
        return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: unknown target class %d", g->target);
    if (!d->model || !d->q || !d->qd || !d->qdd || !d->M || d->n == 0)
        return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: incomplete dynamics");
    if (d->n > 4096) return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: too many coordinates");
    /* a float header would hold inf where the model has 1e39 */
    if (g->fl && sd__model_check_range(d->model, FLT_MAX, FLOAT_RANGE) != SD_OK)
        return sd_ctx_status(g->ctx);
    /* identifier prefix: given, or the model name in lower case */
    src = opts && opts->prefix ? opts->prefix : sd_model_name(d->model);
    if (!src || !src[0]) src = "model";
    for (i = 0; src[i]; i++) {
        char c = src[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
                 (i > 0 && c >= '0' && c <= '9');
        if (i >= SD__NAME_MAX)
            return sd_ctx_error(g->ctx, SD_EINVAL,
                                "codegen: prefix '%.40s...' longer than %d characters (the "
                                "limit of names)", src, SD__NAME_MAX);
        if (!ok && opts && opts->prefix)
            return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: invalid prefix '%s'", src);
        if (!ok) c = (c >= '0' && c <= '9') ? c : '_';
        if (!opts || !opts->prefix) c = (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c;
        g->prefix[i] = c;
    }
    /* identifiers starting with '_' are reserved for the implementation at
     * file scope (a model named "_" gave `typedef __REAL __real;`, a gcc
     * keyword): a given prefix is refused, a model name gets "m" */
    if (g->prefix[0] == '_' && opts && opts->prefix)
        return sd_ctx_error(g->ctx, SD_EINVAL,
                            "codegen: prefix '%s' starts with '_' (reserved in C)", src);
    if (g->prefix[0] == '_') {
        memmove(g->prefix + 1, g->prefix, sizeof g->prefix - 1);
        g->prefix[0] = 'm';
        g->prefix[sizeof g->prefix - 1] = 0;
    } else if (g->prefix[0] >= '0' && g->prefix[0] <= '9') {
        memmove(g->prefix + 2, g->prefix, sizeof g->prefix - 2);
        g->prefix[0] = 'm';
        g->prefix[1] = '_';
        g->prefix[sizeof g->prefix - 1] = 0;
    }
    /* parameters, mangled where they collide with C or generated names */
    g->np = sd_model_nparams(d->model);
    if (g->np) {
        g->pname = sd_ctx_alloc(g->ctx, g->np * sizeof *g->pname);
        g->pnamesz = sd_ctx_alloc(g->ctx, g->np * sizeof *g->pnamesz);
        if (!g->pname || !g->pnamesz) {
            sd_ctx_dealloc(g->ctx, g->pname, g->pname ? g->np * sizeof *g->pname : 0);
            sd_ctx_dealloc(g->ctx, g->pnamesz, g->pnamesz ? g->np * sizeof *g->pnamesz : 0);
            g->pname = NULL;
            return SD_ENOMEM;
        }
        memset(g->pname, 0, g->np * sizeof *g->pname);
        memset(g->pnamesz, 0, g->np * sizeof *g->pnamesz);
    }
    for (i = 0; i < g->np; i++) {
        sd_expr *s = sd_model_param(d->model, i);
        const char *nm = s ? sd_expr_name(s) : NULL;
        size_t len;
        if (!nm) {
            gen_free(g);
            return sd_ctx_error(g->ctx, SD_EINVAL, "codegen: parameter %zu has no name", i);
        }
        len = strlen(nm);
        g->pnamesz[i] = len + 2;
        g->pname[i] = sd_ctx_alloc(g->ctx, len + 2);
        if (!g->pname[i]) {
            g->pnamesz[i] = 0;
            gen_free(g);
            return SD_ENOMEM;
        }
        memcpy(g->pname[i], nm, len + 1);
        if (sd__cg_reserved_name(g->prefix, nm)) memcpy(g->pname[i] + len, "_", 2);
        for (j = 0; j < i; j++) {
            if (strcmp(g->pname[i], g->pname[j]) == 0) {
                sd_status st = sd_ctx_error(g->ctx, SD_EINVAL,
                                            "codegen: parameter names '%s' and '%s' collide "
                                            "after mangling",
                                            sd_expr_name(sd_model_param(d->model, j)), nm);
                gen_free(g);
                return st;
            }
        }
        if (sd__memo_put_int(g->ctx, &g->syms, s, V_P << 24 | (int)i)) {
            gen_free(g);
            return SD_ENOMEM;
        }
    }
    for (i = 0; i < g->n; i++) {
        if (sd__memo_put_int(g->ctx, &g->syms, d->q[i], V_Q << 24 | (int)i) ||
            sd__memo_put_int(g->ctx, &g->syms, d->qd[i], V_QD << 24 | (int)i) ||
            sd__memo_put_int(g->ctx, &g->syms, d->qdd[i], V_QDD << 24 | (int)i)) {
            gen_free(g);
            return SD_ENOMEM;
        }
    }
    return SD_OK;
}

/* g's lowering tables, in pool until gen_free */
static void gen_pool(gen *g, ir pool[CG_POOL])
{
    size_t i;
    for (i = 0; i < CG_POOL; i++) sd__ir_init(&pool[i], g->ctx, &g->syms, g->fl, g->libm_trig, 0);
    g->pool = pool;
}

/* ------------------------------------------------------------------------ */
/* The header                                                                */

static void put_upper(sd_buf *b, const char *s)
{
    for (; *s; s++) {
        char c = *s;
        sd_buf_putn(b, c >= 'a' && c <= 'z' ? (c = (char)(c - 'a' + 'A'), &c) : &c, 1);
    }
}

/* The include guard of prefix P: SYMDYN_GENERATED_<P in upper case>_H for
 * a prefix without capitals (as always), SYMDYN_GENERATED__<P>_H otherwise,
 * so that --prefix arm and --prefix ARM (two headers that can be included
 * together) get different guards.  P never starts with '_' (gen_init), so
 * the two forms never meet. */
static void put_guard(sd_buf *b, const char *P)
{
    const char *c;
    int caps = 0;
    for (c = P; *c; c++)
        if (*c >= 'A' && *c <= 'Z') caps = 1;
    sd_buf_puts(b, caps ? "SYMDYN_GENERATED__" : "SYMDYN_GENERATED_");
    if (caps) sd_buf_puts(b, P);
    else put_upper(b, P);
    sd_buf_puts(b, "_H");
}

/* a comment-safe copy of s (no comment terminators, no control characters) */
static void put_comment_text(sd_buf *b, const char *s)
{
    for (; *s; s++) {
        char c = *s;
        if ((unsigned char)c < 32 || c == 127) c = ' ';
        if (c == '/' && s[1] == '*') c = '|';
        if (c == '*' && s[1] == '/') c = '+';
        sd_buf_putn(b, &c, 1);
    }
}

/* The banner's list of parameters, with the renamed ones; at (NULL: not
 * asked for): per parameter the offset and length in b of its default, or
 * SIZE_MAX where it has none. */
static void banner_params(const gen *g, sd_buf *b, size_t *at)
{
    const sd_dynamics *d = g->d;
    const char *P = g->prefix;
    size_t i, nmangled = 0;
    sd_buf_printf(b, " *   qd[] and qdd[] are their first and second time derivatives.\n"
                     " *\n * PARAMETERS (%s_params, filled by %s_default_params)\n", P, P);
    if (!g->np) sd_buf_puts(b, " *   none; the struct holds one unused placeholder member\n"
                               " *   (`char unused_`) because C forbids empty structs.\n");
    for (i = 0; i < g->np; i++) {
        double v;
        sd_buf_printf(b, " *   p->%s", g->pname[i]);
        if (at) at[2 * i] = SIZE_MAX;
        if (sd_model_param_default(d->model, i, &v)) {
            sd_buf_puts(b, " = ");
            if (at) at[2 * i] = b->len;
            put_double(b, v, 0);
            if (at) at[2 * i + 1] = b->len - at[2 * i];
        } else {
            sd_buf_puts(b, " (no default: 0)");
        }
        if (strcmp(g->pname[i], sd_expr_name(sd_model_param(d->model, i))) != 0) nmangled++;
        sd_buf_puts(b, "\n");
    }
    if (nmangled) {
        sd_buf_puts(b, " *   Renamed because they collide with C keywords, macros of the C library\n"
                       " *   or of gcc's gnu dialect, or generated names:");
        for (i = 0; i < g->np; i++) {
            const char *orig = sd_expr_name(sd_model_param(d->model, i));
            if (strcmp(g->pname[i], orig) != 0) sd_buf_printf(b, " %s -> %s", orig, g->pname[i]);
        }
        sd_buf_puts(b, "\n");
    }
}

/* The banner's lines of the optional functions: signature and the first
 * line of each one's doc. */
static void banner_extras(const gen *g, const cg_extras *x, sd_buf *b)
{
    const char *P = g->prefix;
    size_t i;
    for (i = 0; i < sd__cg_extras_count(x); i++) {
        const cg_func *f = sd__cg_extras_get(x, i);
        const char *e = f->doc ? strchr(f->doc, '\n') : NULL;
        int c, first = 1;
        size_t k;
        sd_buf_printf(b, " *   %s_%s(", P, f->name);
        for (c = 0; c < V_NCLASS; c++) {
            if (!(f->args & (1 << c))) continue;
            sd_buf_printf(b, "%s%s", first ? "" : ", ", var_arrays[c]);
            first = 0;
        }
        for (k = 0; k < f->nout; k++) sd_buf_printf(b, "%s%s", first && k == 0 ? "" : ", ", f->out[k].name);
        sd_buf_puts(b, ")\n *       ");
        if (f->doc) sd_buf_putn(b, f->doc, e ? (size_t)(e - f->doc) : strlen(f->doc));
        sd_buf_puts(b, "\n");
    }
}

static void emit_preamble(const gen *g, const sd_codegen_opts *opts, const cg_extras *x, sd_buf *b)
{
    const sd_dynamics *d = g->d;
    const char *P = g->prefix, *fl = g->fl ? "f" : "";
    const char *src = opts && opts->source ? opts->source : sd_model_name(d->model);
    size_t i, *at;
    char lit[64];
    sd_buf_puts(b, "/* ");
    sd_buf_printf(b, "%s.h -- generated by symdyn %s from ", P, SD_VERSION_STRING);
    put_comment_text(b, src ? src : "(unnamed model)");
    sd_buf_puts(b, ", do not edit.\n *\n");
    sd_buf_puts(b, " * Rigid-body dynamics of model \"");
    put_comment_text(b, sd_model_name(d->model) ? sd_model_name(d->model) : "");
    sd_buf_printf(b, "\" (%zu degree%s of freedom):\n", g->n, g->n == 1 ? "" : "s");
    sd_buf_puts(b,
                " *\n"
                " *     M(q) qdd + C(q, qd) qd + G(q) + D(q, qd) = tau\n"
                " *\n"
                " * USAGE\n"
                " *   #include \"this header\" in any number of C99 (or later) files.  Every\n"
                " *   function is `static inline`: no separate implementation file, no\n"
                " *   link-time symbols.  It needs <math.h> and the freestanding <stdint.h>\n"
                " *   and nothing else: no malloc, no stdio, no global state, no recursion,\n"
                " *   no loops; the caller owns every array (all arrays are row-major,\n"
                " *   matrices n*n).\n"
                " *\n"
                " * NUMBER TYPE\n");
    sd_buf_printf(b,
                  " *   %s_real is %s_REAL, by default %s (generated %s).  The literals\n"
                  " *   and math functions were generated for %s: to change precision,\n"
                  " *   regenerate (symdyn c --float); defining %s_REAL first is an #error.\n",
                  P, P, g->fl ? "float" : "double", g->fl ? "with --float" : "without --float",
                  g->fl ? "float (1.0f, sinf)" : "double (1.0, sin)", P);
    sd_buf_puts(b, " *\n * COORDINATES (index: name)\n");
    for (i = 0; i < g->n; i++) {
        sd_buf_printf(b, " *   q[%zu] = ", i);
        put_comment_text(b, sd_expr_name(d->q[i]) ? sd_expr_name(d->q[i]) : "?");
        sd_buf_printf(b, " (%s)%s\n",
                      sd_model_coord_kind(d->model, i) == SD_REVOLUTE ? "revolute, rad" : "prismatic",
                      sd_model_is_actuated(d->model, i) ? "" : ", unactuated: pass tau = 0");
    }
    at = g->np ? sd_ctx_alloc(g->ctx, 2 * g->np * sizeof *at) : NULL;
    if (g->np && !at) b->failed = 1; /* out of memory, as the buffer's own */
    banner_params(g, b, at);
    sd_buf_printf(b,
                  " *\n"
                  " * FUNCTIONS\n"
                  " *   %s_default_params(p)                 defaults where the model gives them, 0 otherwise\n"
                  " *   %s_mass_matrix(p, q, M)              M(q), symmetric (`symdyn check`\n"
                  " *                                        tests that it is positive definite)\n"
                  " *   %s_coriolis_matrix(p, q, qd, C)      C(q, qd) from Christoffel symbols\n"
                  " *   %s_gravity(p, q, G)                  G(q) = dU/dq\n"
                  " *   %s_dissipation(p, q, qd, D)          D = dR/dqd (friction)\n"
                  " *   %s_inverse_dynamics(p, q, qd, qdd, tau)  tau = M qdd + C qd + G + D\n"
                  " *   %s_forward_dynamics(p, q, qd, tau, qdd)  solves M qdd = tau - C qd - G - D;\n"
                  " *       returns 0; 1 if M is not positive definite to working precision (a\n"
                  " *       pivot <= n eps tr(M)), 2 if a qdd[i] is not finite (NaN/Inf in the\n"
                  " *       input); on failure every qdd[i] is NaN (docs/generated-code.md)\n"
                  " *   %s_kinetic_energy(p, q, qd)          T = 1/2 qd^T M qd\n"
                  " *   %s_potential_energy(p, q)            U\n",
                  P, P, P, P, P, P, P, P, P);
    banner_extras(g, x, b);
    sd_buf_puts(b, " */\n");
    sd_buf_puts(b, "#ifndef ");
    put_guard(b, P);
    sd_buf_puts(b, "\n#define ");
    put_guard(b, P);
    sd_buf_puts(b, "\n\n#include <math.h>\n#include <stdint.h>\n\n");
    /* The literals and functions are for one type: a NAME_REAL defined
     * before the header would silently compile double code as float (or
     * the other way round) */
    sd_buf_printf(b,
                  "#define %s_DOF %zu\n\n#ifdef %s_REAL\n"
                  "#error \"%s_REAL is defined before this header, which was generated for %s: "
                  "regenerate it (symdyn c%s) instead\"\n#endif\n#define %s_REAL %s\n",
                  P, g->n, P, P, g->fl ? "float" : "double", g->fl ? "" : " --float", P,
                  g->fl ? "float" : "double");
    sd_buf_printf(b, "typedef %s_REAL %s_real;\n\n", P, P);
    if (*sd__cg_extras_defines(x)) sd_buf_printf(b, "%s\n", sd__cg_extras_defines(x));
    sd_buf_printf(b, "typedef struct %s_params {\n", P);
    if (!g->np) sd_buf_puts(b, "    char unused_; /* the model has no parameters */\n");
    for (i = 0; i < g->np; i++) {
        const char *orig = sd_expr_name(sd_model_param(d->model, i));
        sd_buf_printf(b, "    %s_real %s;", P, g->pname[i]);
        if (strcmp(orig, g->pname[i]) != 0) sd_buf_printf(b, " /* model name: %s */", orig);
        sd_buf_puts(b, "\n");
    }
    sd_buf_printf(b, "} %s_params;\n\n", P);
    sd_buf_printf(b, "/* default_params:()->(p) */\nstatic inline void %s_default_params(%s_params *p)\n{\n",
                  P, P);
    if (!g->np) sd_buf_puts(b, "    p->unused_ = 0;\n");
    for (i = 0; i < g->np; i++) {
        double v = 0.0;
        sd_buf_printf(b, "    p->%s = ", g->pname[i]);
        if (at && at[2 * i] != SIZE_MAX && !b->failed && at[2 * i + 1] < sizeof lit) {
            /* the banner's digits again (a shortest round trip costs a few
             * printf and strtod calls); copied first, b may move */
            memcpy(lit, b->data + at[2 * i], at[2 * i + 1]);
            sd_buf_putn(b, lit, at[2 * i + 1]);
        } else {
            sd_model_param_default(d->model, i, &v);
            put_double(b, v, 0);
        }
        sd_buf_printf(b, "%s;\n", fl);
    }
    sd_buf_puts(b, "}\n");
    if (at) sd_ctx_dealloc(g->ctx, at, 2 * g->np * sizeof *at);
}

sd_status sd_codegen_c(const sd_dynamics *d, const sd_codegen_opts *opts, sd_buf *out)
{
    gen g;
    sd_status st;
    int uses_sincos = 0;
    size_t k, nfn;
    sd_buf body;
    cg_extras *x = NULL;
    ir pool[CG_POOL];
    if (!d || !out) return d && d->ctx ? sd_ctx_error(d->ctx, SD_EINVAL, "codegen: NULL argument") : SD_EINVAL;
    st = gen_init(&g, d, opts);
    if (st != SD_OK) return st;
    gen_pool(&g, pool);
    st = sd__cg_extras_new(&g, opts, &x);
    if (st != SD_OK) {
        gen_free(&g);
        return st;
    }
    nfn = SD_CODEGEN_NFUNCS + sd__cg_extras_count(x);
    emit_preamble(&g, opts, x, out);
    /* the functions first, so that the kernel is emitted only if one calls it */
    sd_buf_init(&body, g.ctx);
    for (k = 0; k < nfn && st == SD_OK; k++) {
        sd_function_stats fs;
        job j;
        j.fn = k < SD_CODEGEN_NFUNCS ? (int)k : -1;
        j.x = k < SD_CODEGEN_NFUNCS ? NULL : sd__cg_extras_get(x, k - SD_CODEGEN_NFUNCS);
        sd_buf_puts(&body, "\n");
        st = do_function(&g, &j, &body, &fs, &uses_sincos);
    }
    if (st == SD_OK) {
        if (uses_sincos) sd__cg_emit_sincos_kernel(&g, out);
        sd_buf_putn(out, body.data ? body.data : "", body.len);
        if (body.failed) out->failed = 1;
        sd_buf_puts(out, "\n#endif /* ");
        put_guard(out, g.prefix);
        sd_buf_puts(out, " */\n");
        if (out->failed) st = SD_ENOMEM;
    }
    sd_buf_free(&body);
    sd__cg_extras_free(&g, x);
    gen_free(&g);
    return st;
}

sd_status sd_codegen_stats_n(const sd_dynamics *d, const sd_codegen_opts *opts, size_t cap,
                             sd_function_stats *stats, size_t *count)
{
    gen g;
    sd_status st;
    size_t k, nfn;
    cg_extras *x = NULL;
    ir pool[CG_POOL];
    if (!d || (cap && !stats))
        return d && d->ctx ? sd_ctx_error(d->ctx, SD_EINVAL, "codegen: NULL argument") : SD_EINVAL;
    st = gen_init(&g, d, opts);
    if (st != SD_OK) return st;
    gen_pool(&g, pool);
    st = sd__cg_extras_new(&g, opts, &x);
    if (st != SD_OK) {
        gen_free(&g);
        return st;
    }
    nfn = SD_CODEGEN_NFUNCS + sd__cg_extras_count(x);
    if (count) *count = nfn;
    for (k = 0; k < nfn && k < cap && st == SD_OK; k++) {
        job j;
        j.fn = k < SD_CODEGEN_NFUNCS ? (int)k : -1;
        j.x = k < SD_CODEGEN_NFUNCS ? NULL : sd__cg_extras_get(x, k - SD_CODEGEN_NFUNCS);
        memset(&stats[k], 0, sizeof stats[k]);
        stats[k].name = job_name(&j);
        st = do_function(&g, &j, NULL, &stats[k], NULL);
    }
    sd__cg_extras_free(&g, x);
    gen_free(&g);
    return st;
}

sd_status sd_codegen_stats(const sd_dynamics *d, const sd_codegen_opts *opts,
                           sd_function_stats stats[SD_CODEGEN_NFUNCS])
{
    sd_codegen_opts fixed;
    if (!d || !stats) return d && d->ctx ? sd_ctx_error(d->ctx, SD_EINVAL, "codegen: NULL argument") : SD_EINVAL;
    /* the fixed functions only, whatever optional ones opts asks for */
    memset(&fixed, 0, sizeof fixed);
    if (opts) {
        fixed.prefix = opts->prefix;
        fixed.use_float = opts->use_float;
        fixed.source = opts->source;
        fixed.libm_trig = opts->libm_trig;
        fixed.assume_wrapped = opts->assume_wrapped;
        fixed.target = opts->target;
    }
    return sd_codegen_stats_n(d, &fixed, SD_CODEGEN_NFUNCS, stats, NULL);
}

sd_status sd_codegen_count_ops(sd_ctx *ctx, size_t n, sd_expr *const *roots,
                               const sd_codegen_opts *opts, sd_op_counts *out)
{
    int over;
    if (!ctx) return SD_EINVAL;
    if (!out || (n && !roots)) return sd_ctx_error(ctx, SD_EINVAL, "codegen: NULL argument");
    return sd__count_ops_below(ctx, n, roots, NULL, opts && opts->use_float, SIZE_MAX, out, &over);
}
