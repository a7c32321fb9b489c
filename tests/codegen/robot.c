/* tests/codegen/robot.c -- the generated header of a real robot
 * (examples/robots/), compiled and checked numerically at 200 random states
 * with the model's default parameters:
 *   - M exactly symmetric and positive definite, C(q, 0) exactly 0;
 *   - inverse_dynamics = M qdd + C qd + G + D from the other compiled
 *     functions, T = 1/2 qd^T M qd;
 *   - forward(inverse(qdd)) = qdd to a tolerance set by the conditioning:
 *     the rounding of tau and of the solve is a residual r with
 *     |r| <= k eps S (S = |M||qdd| + |C||qd| + |G| + |D|, the size of the
 *     terms summed), so |qdd error| <= |M^-1 r| <= k eps S / lambda_min(M).
 *     lambda_min is small for the wrist joints (Panda ~1e-3), which is
 *     what a fixed tolerance would get wrong either way;
 *   - M, tau, G and C qd against the independent oracle of tests/oracle.c
 *     (Featherstone's RNEA/CRBA in doubles), relative to the largest
 *     oracle entry (at least 1): 1e-9 for double, 1e-4 for float headers.
 * Built once per robot header by tests/codegen.cmake: under_test.h includes
 * the header and defines PFX; ROBOT_MODEL is the model file (repo-relative,
 * the test runs from the repo root), which selects the oracle's data: the
 * URDF file itself, or the DH tables typed in again (robot_oracle.h, as in
 * tests/test_robots.c). */
#include <float.h>
#include <stdint.h>
#include <stdlib.h>

#include "oracle.h"
#include "robot_oracle.h"
#include "test.h"
#include "under_test.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

#ifndef ROBOT_MODEL
#error "ROBOT_MODEL (the model file) must be defined"
#endif


#define NSTATES 200

typedef F(real) R;
enum { N = F(DOF) };

static int is_float(void) { return sizeof(R) == sizeof(float); }
static double eps(void) { return is_float() ? (double)FLT_EPSILON : DBL_EPSILON; }
static double oracle_tol(void) { return is_float() ? 1e-4 : 1e-9; }

#include "random_state.h"

/* eigenvalues of the symmetric M (in double) by cyclic Jacobi; ev ascending
 * is not needed, only the extremes */
static void eig_extremes(const R *Mr, double *lmin, double *lmax)
{
    double A[N * N];
    int i, j, k, sweep;
    for (i = 0; i < N * N; i++) A[i] = (double)Mr[i];
    for (sweep = 0; sweep < 60; sweep++) {
        double off = 0.0;
        for (i = 0; i < N; i++)
            for (j = i + 1; j < N; j++) off += A[i * N + j] * A[i * N + j];
        if (off < 1e-30) break;
        for (i = 0; i < N; i++)
            for (j = i + 1; j < N; j++) {
                double apq = A[i * N + j], theta, t, c, s;
                if (fabs(apq) < 1e-300) continue;
                theta = (A[j * N + j] - A[i * N + i]) / (2.0 * apq);
                t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                c = 1.0 / sqrt(t * t + 1.0);
                s = t * c;
                for (k = 0; k < N; k++) { /* columns i, j */
                    double aki = A[k * N + i], akj = A[k * N + j];
                    A[k * N + i] = c * aki - s * akj;
                    A[k * N + j] = s * aki + c * akj;
                }
                for (k = 0; k < N; k++) { /* rows i, j */
                    double aik = A[i * N + k], ajk = A[j * N + k];
                    A[i * N + k] = c * aik - s * ajk;
                    A[j * N + k] = s * aik + c * ajk;
                }
            }
    }
    *lmin = *lmax = A[0];
    for (i = 1; i < N; i++) {
        if (A[i * N + i] < *lmin) *lmin = A[i * N + i];
        if (A[i * N + i] > *lmax) *lmax = A[i * N + i];
    }
}

/* max |a - b| / max(1, max |b|) */
static double rel_err(const R *a, const double *b, int n)
{
    double e = 0.0, s = 1.0;
    int i;
    for (i = 0; i < n; i++) {
        double d = fabs((double)a[i] - b[i]);
        if (d > e || d != d) e = d != d ? INFINITY : d;
        if (fabs(b[i]) > s) s = fabs(b[i]);
    }
    return e / s;
}

TEST(identities)
{
    F(params) p;
    R q[N], qd[N], qdd[N], z[N], M[N * N], C[N * N], C0[N * N], G[N], D[N], tau[N], acc[N];
    int it, i, j, bad_sym = 0, bad_pd = 0, bad_c0 = 0, bad_inv = 0, bad_fwd = 0, bad_T = 0;
    int fwd_rc_bad = 0;
    double worst_inv = 0.0, worst_fwd = 0.0, worst_T = 0.0, worst_cond = 0.0, min_lmin = INFINITY;
    /* k of the bound k eps S / lambda_min: a few n for the sums of the
     * solve and of tau, with a margin; the printed ratio shows the slack */
    const double k_fwd = 16.0 * N;
    F(default_params)(&p);
    for (i = 0; i < N; i++) z[i] = 0;
    for (it = 0; it < NSTATES; it++) {
        double scale, T, ref, lmin, lmax, S, bound;
        random_state(q, qd, qdd);
        F(mass_matrix)(&p, q, M);
        F(coriolis_matrix)(&p, q, qd, C);
        F(coriolis_matrix)(&p, q, z, C0);
        F(gravity)(&p, q, G);
        F(dissipation)(&p, q, qd, D);
        F(inverse_dynamics)(&p, q, qd, qdd, tau);
        for (i = 0; i < N; i++)
            for (j = 0; j < N; j++)
                if (M[i * N + j] != M[j * N + i]) bad_sym++;
        eig_extremes(M, &lmin, &lmax);
        if (!(lmin > 0.0)) bad_pd++;
        if (lmin < min_lmin) min_lmin = lmin;
        if (lmax / lmin > worst_cond) worst_cond = lmax / lmin;
        for (i = 0; i < N * N; i++)
            if (C0[i] != 0) bad_c0++;
        /* tau against the sum of the other functions' outputs */
        S = maxabs(M, N * N) * N * maxabs(qdd, N) + maxabs(C, N * N) * N * maxabs(qd, N) +
            maxabs(G, N) + maxabs(D, N);
        scale = 1.0 + S;
        for (i = 0; i < N; i++) {
            double s = (double)G[i] + (double)D[i], e;
            for (j = 0; j < N; j++)
                s += (double)M[i * N + j] * (double)qdd[j] + (double)C[i * N + j] * (double)qd[j];
            e = fabs(s - (double)tau[i]) / scale;
            if (e > worst_inv) worst_inv = e;
            if (e > 64.0 * N * eps()) bad_inv++;
        }
        /* forward(inverse(qdd)) = qdd, within k eps S / lambda_min */
        for (i = 0; i < N; i++) acc[i] = 0;
        if (F(forward_dynamics)(&p, q, qd, tau, acc) != 0) fwd_rc_bad++;
        bound = eps() * (S + maxabs(tau, N)) / (lmin > 0.0 ? lmin : 1e-300);
        for (i = 0; i < N; i++) {
            double e = fabs((double)acc[i] - (double)qdd[i]);
            if (e / bound > worst_fwd) worst_fwd = e / bound;
            if (!(e <= k_fwd * bound)) bad_fwd++;
        }
        /* T = 1/2 qd^T M qd */
        T = (double)F(kinetic_energy)(&p, q, qd);
        ref = 0.0;
        for (i = 0; i < N; i++)
            for (j = 0; j < N; j++) ref += 0.5 * (double)qd[i] * (double)M[i * N + j] * (double)qd[j];
        scale = 1.0 + 0.5 * maxabs(M, N * N) * N * N * maxabs(qd, N) * maxabs(qd, N);
        if (fabs(T - ref) / scale > worst_T) worst_T = fabs(T - ref) / scale;
        if (fabs(T - ref) > 64.0 * N * eps() * scale) bad_T++;
    }
    printf("%s: cond(M) <= %.3g, lambda_min >= %.3g; worst errors: tau %.2g, "
           "fwd %.3g x eps S/lambda_min (limit %g), T %.2g\n",
           ROBOT_MODEL, worst_cond, min_lmin, worst_inv, worst_fwd, k_fwd, worst_T);
    CHECK_EQ_INT(bad_sym, 0);
    CHECK_EQ_INT(bad_pd, 0);
    CHECK_EQ_INT(bad_c0, 0);
    CHECK_MSG(bad_inv == 0, "%d inverse-dynamics mismatches, worst %g", bad_inv, worst_inv);
    CHECK_EQ_INT(fwd_rc_bad, 0);
    CHECK_MSG(bad_fwd == 0, "%d forward(inverse) mismatches, worst %g x eps S/lambda_min", bad_fwd,
              worst_fwd);
    CHECK_MSG(bad_T == 0, "%d kinetic-energy mismatches, worst %g", bad_T, worst_T);
}

TEST(oracle)
{
    or_robot *r = malloc(sizeof *r);
    F(params) p;
    R q[N], qd[N], qdd[N], M[N * N], C[N * N], G[N], tau[N], cqd[N];
    double dq[N], dqd[N], dqdd[N], zero[N], Mo[N * N], To[N], Go[N], t1[N], Vo[N], Do[N];
    double worst_M = 0.0, worst_tau = 0.0, worst_G = 0.0, worst_V = 0.0;
    int it, i, j, bad = 0;
    CHECK(r != NULL);
    if (!r) return;
    CHECK(oracle_load(r, ROBOT_MODEL) == 0);
    CHECK_EQ_INT((int)r->ncoords, N);
    if (r->ncoords != (size_t)N) {
        free(r);
        return;
    }
    F(default_params)(&p);
    for (i = 0; i < N; i++) zero[i] = 0.0;
    for (it = 0; it < NSTATES; it++) {
        double e;
        random_state(q, qd, qdd);
        for (i = 0; i < N; i++) dq[i] = (double)q[i], dqd[i] = (double)qd[i], dqdd[i] = (double)qdd[i];
        F(mass_matrix)(&p, q, M);
        F(coriolis_matrix)(&p, q, qd, C);
        F(gravity)(&p, q, G);
        F(inverse_dynamics)(&p, q, qd, qdd, tau);
        or_crba(r, dq, Mo);
        or_rnea(r, dq, zero, zero, 1, Go);
        or_rnea(r, dq, dqd, zero, 1, t1);
        for (i = 0; i < N; i++) Vo[i] = t1[i] - Go[i];
        or_rnea(r, dq, dqd, dqdd, 1, To);
        or_friction(r, dqd, Do);
        for (i = 0; i < N; i++) To[i] += Do[i];
        for (i = 0; i < N; i++) {
            double s = 0.0;
            for (j = 0; j < N; j++) s += (double)C[i * N + j] * dqd[j];
            cqd[i] = (R)s;
        }
        e = rel_err(M, Mo, N * N);
        if (e > worst_M) worst_M = e;
        if (!(e <= oracle_tol())) bad++;
        e = rel_err(tau, To, N);
        if (e > worst_tau) worst_tau = e;
        if (!(e <= oracle_tol())) bad++;
        e = rel_err(G, Go, N);
        if (e > worst_G) worst_G = e;
        if (!(e <= oracle_tol())) bad++;
        e = rel_err(cqd, Vo, N);
        if (e > worst_V) worst_V = e;
        if (!(e <= oracle_tol())) bad++;
    }
    printf("%s: against the oracle, worst relative errors: M %.2g, tau %.2g, G %.2g, C qd %.2g "
           "(limit %g)\n",
           ROBOT_MODEL, worst_M, worst_tau, worst_G, worst_V, oracle_tol());
    CHECK_MSG(bad == 0, "%d oracle mismatches: M %g, tau %g, G %g, C qd %g", bad, worst_M, worst_tau,
              worst_G, worst_V);
    free(r);
}

int main(void)
{
    RUN(identities);
    RUN(oracle);
    return TEST_REPORT();
}
