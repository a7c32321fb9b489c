/*
 * src/codegen/codegen_ldl.c -- qdd = M^-1 (tau - V - G - D) by
 * the unrolled LDL^T factorisation and solve with M: forward_dynamics and
 * every optional function that solves with M use these.
 */
#include "codegen_internal.h"

sd_expr *sd__cg_pick(sd_expr **plain, sd_expr **compact, size_t i, int compact_form)
{
    if (compact_form && compact && compact[i]) return compact[i];
    return plain ? plain[i] : NULL;
}

/* The pivot tolerance of forward_dynamics: n eps tr(M) (eps of the target
 * precision).  A pivot of the LDL^T factorisation at or below it is within
 * the rounding error of the factorisation (backward error about
 * n eps |M|, and |M| <= tr(M) for M positive definite), so M is singular
 * to working precision and q'' would be noise (a2 = 1e-30 gave
 * q'' = 3e60).  A sum rather than a max: no comparison for -ffast-math to
 * drop, and a NaN or Inf on the diagonal makes the tolerance fail every
 * pivot test. */
static int fd_tolerance(ir *r, const int *A, size_t n)
{
    size_t i;
    int tr = A[0];
    double eps = r->fl ? 1.1920928955078125e-07 : 2.220446049250313e-16;
    for (i = 1; i < n; i++) tr = sd__ir_bin(r, OP_ADD, tr, A[i * n + i]);
    return sd__ir_bin(r, OP_MUL, tr, sd__ir_num(r, sd_expr_real(r->ctx, (double)n * eps)));
}

/* LDL^T unrolled: x_ij = A_ij - sum_k L_ik x_jk, d_j = x_jj, L_ij = x_ij / d_j */
void sd__cg_ldl_factor(ir *r, size_t n, const int *A, int *X, int *L, int *inv)
{
    size_t i, j;
    int tol = fd_tolerance(r, A, n);
    for (j = 0; j < n && !r->failed; j++) {
        size_t nz = 0;
        sd_expr *c;
        for (i = j; i < n; i++) {
            size_t k;
            int x = A[i * n + j];
            for (k = 0; k < j; k++)
                x = sd__ir_bin(r, OP_SUB, x, sd__ir_bin(r, OP_MUL, L[i * n + k], X[j * n + k]));
            X[i * n + j] = x;
            if (i > j && x >= 0 && !sd__ir_lit_is(r, x, 0)) nz++;
        }
        if (r->failed) break;
        c = sd__ir_lit(r, X[j * n + j]);
        if (!c || !(sd_expr_number_to_double(c) > 0.0)) sd__ir_check(r, X[j * n + j], tol);
        /* a reciprocal only where it saves divisions (column not empty) */
        inv[j] = nz ? sd__ir_bin(r, OP_DIV, sd__ir_int(r, 1), X[j * n + j]) : -1;
        /* an exact zero stays one: times a pivot that is a number it would
         * fold to the real 0.0, which the lowering keeps as an operand
         * (0.0 * x is not 0 for an infinite x), and every entry it meets
         * would be filled in */
        for (i = j + 1; i < n; i++)
            L[i * n + j] = nz && !sd__ir_lit_is(r, X[i * n + j], 0) ? sd__ir_bin(r, OP_MUL, X[i * n + j], inv[j])
                                                                      : sd__ir_int(r, 0);
    }
}

/* L y' = y, z = y' / d, L^T x = z */
void sd__cg_ldl_solve(ir *r, size_t n, const int *X, const int *L, const int *inv, int *y)
{
    size_t i, j;
    for (i = 0; i < n; i++)
        for (j = 0; j < i; j++)
            y[i] = sd__ir_bin(r, OP_SUB, y[i], sd__ir_bin(r, OP_MUL, L[i * n + j], y[j]));
    for (i = 0; i < n; i++)
        y[i] = inv[i] >= 0 ? sd__ir_bin(r, OP_MUL, y[i], inv[i]) : sd__ir_bin(r, OP_DIV, y[i], X[i * n + i]);
    for (i = n; i-- > 0;)
        for (j = i + 1; j < n; j++)
            y[i] = sd__ir_bin(r, OP_SUB, y[i], sd__ir_bin(r, OP_MUL, L[j * n + i], y[j]));
}

/* qdd = M^-1 (tau - (V + G + D)) as forward_dynamics computes it; each
 * tau_i - b_i right after b_i, which fixes the order of the temporaries.
 * reversed: M factored with its coordinates in reverse order, M = L^T D L
 * as Featherstone's LTDL: where joints are numbered parents first, entry
 * (i, j) of M is structurally zero unless one joint is the other's
 * ancestor, and eliminating the leaves first creates no entry that M does
 * not have (the factor of a tree costs N d^2, not N^3). */
void sd__cg_forward_qdd(const gen *g, int compact, int reversed, ir *r, int *A, int *X, int *L, int *inv, int *qdd)
{
    const sd_dynamics *d = g->d;
    size_t n = g->n, i, j;
    /* lowered in M's order either way: the lowering shares sums in the
     * order it meets them, as mass_matrix meets them */
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++) {
            int v = sd__ir_mat(r, sd__lower_or_zero(r, sd__cg_pick(d->M, d->M_compact, i * n + j, compact)));
            if (reversed) A[(n - 1 - j) * n + (n - 1 - i)] = v;
            else A[i * n + j] = v;
        }
    for (i = 0; i < n; i++) {
        size_t a = reversed ? n - 1 - i : i;
        sv t = sd__lower_or_zero(r, d->V ? d->V[i] : NULL);
        t = sd__sv_add(r, t, sd__lower_or_zero(r, sd__cg_pick(d->G, d->G_compact, i, compact)));
        t = sd__sv_add(r, t, sd__lower_or_zero(r, sd__cg_pick(d->D, d->D_compact, i, compact)));
        t.neg ^= 1;
        qdd[a] = sd__ir_mat(r, sd__sv_add(r, sd__sv_make(sd__ir_var(r, V_TAU, (int)i), 0), t));
    }
    sd__cg_ldl_factor(r, n, A, X, L, inv);
    if (!r->failed) sd__cg_ldl_solve(r, n, X, L, inv, qdd);
    for (i = 0; reversed && i < n / 2; i++) {
        int t = qdd[i];
        qdd[i] = qdd[n - 1 - i];
        qdd[n - 1 - i] = t;
    }
}
