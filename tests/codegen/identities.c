/* tests/codegen/identities.c -- identities every generated header must
 * satisfy, at 1000 random states: M symmetric positive definite (and
 * forward_dynamics reporting exactly that), C(q, 0) = 0, inverse dynamics =
 * M qdd + C qd + G + D from the other compiled functions,
 * forward(inverse(qdd)) = qdd, T = 1/2 qd^T M qd, and for an undamped model
 * energy conservation along RK4 with the drift shrinking like h^4.
 * Built once per generated header by tests/codegen.cmake (under_test.h
 * includes it and defines PFX). */
#include <stdlib.h>

#include "test.h"
#include "under_test.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

typedef F(real) R;
enum { N = F(DOF) };

static int is_float(void) { return sizeof(R) == sizeof(float); }
static double tol(void) { return is_float() ? 1e-4 : 1e-12; }

#include "random_params.h"
#include "random_state.h"

/* Cholesky in double: 1 if positive definite */
static int is_pd(const R *M)
{
    double L[N * N];
    int i, j, k;
    for (i = 0; i < N; i++) {
        for (j = 0; j <= i; j++) {
            double s = (double)M[i * N + j];
            for (k = 0; k < j; k++) s -= L[i * N + k] * L[j * N + k];
            if (i == j) {
                if (!(s > 0.0)) return 0;
                L[i * N + i] = sqrt(s);
            } else {
                L[i * N + j] = s / L[j * N + j];
            }
        }
    }
    return 1;
}

TEST(random_states)
{
    F(params) p;
    R q[N], qd[N], qdd[N], z[N], M[N * N], C[N * N], C0[N * N], G[N], D[N], tau[N], acc[N];
    int it, i, j, bad_sym = 0, bad_pd = 0, bad_c0 = 0, bad_inv = 0, bad_fwd = 0, bad_T = 0;
    int fwd_rc_bad = 0;
    double worst_inv = 0.0, worst_fwd = 0.0, worst_T = 0.0;
    random_params(&p);
    for (i = 0; i < N; i++) z[i] = 0;
    for (it = 0; it < 1000; it++) {
        double scale, T, ref;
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
        if (!is_pd(M)) bad_pd++;
        for (i = 0; i < N * N; i++)
            if (C0[i] != 0) bad_c0++;
        /* tau against the sum of the other functions' outputs */
        scale = 1.0 + maxabs(M, N * N) * 2.0 + maxabs(C, N * N) * 2.0 + maxabs(G, N) + maxabs(D, N);
        for (i = 0; i < N; i++) {
            double s = (double)G[i] + (double)D[i], e;
            for (j = 0; j < N; j++)
                s += (double)M[i * N + j] * (double)qdd[j] + (double)C[i * N + j] * (double)qd[j];
            e = fabs(s - (double)tau[i]) / scale;
            if (e > worst_inv) worst_inv = e;
            if (e > tol() * 10) bad_inv++;
        }
        /* forward(inverse(qdd)) = qdd */
        for (i = 0; i < N; i++) acc[i] = 0;
        if (F(forward_dynamics)(&p, q, qd, tau, acc) != 0) fwd_rc_bad++;
        for (i = 0; i < N; i++) {
            double e = fabs((double)acc[i] - (double)qdd[i]) / (1.0 + fabs((double)qdd[i]));
            if (e > worst_fwd) worst_fwd = e;
            if (e > (is_float() ? 1e-2 : 1e-10)) bad_fwd++;
        }
        /* T = 1/2 qd^T M qd */
        T = (double)F(kinetic_energy)(&p, q, qd);
        ref = 0.0;
        for (i = 0; i < N; i++)
            for (j = 0; j < N; j++) ref += 0.5 * (double)qd[i] * (double)M[i * N + j] * (double)qd[j];
        if (fabs(T - ref) / (1.0 + fabs(ref)) > worst_T) worst_T = fabs(T - ref) / (1.0 + fabs(ref));
        if (fabs(T - ref) > tol() * 10 * (1.0 + fabs(ref) + maxabs(M, N * N) * 4.0)) bad_T++;
    }
    CHECK_EQ_INT(bad_sym, 0);
    CHECK_EQ_INT(bad_pd, 0);
    CHECK_EQ_INT(bad_c0, 0);
    CHECK_MSG(bad_inv == 0, "%d inverse-dynamics mismatches, worst %g", bad_inv, worst_inv);
    CHECK_EQ_INT(fwd_rc_bad, 0);
    CHECK_MSG(bad_fwd == 0, "%d forward(inverse) mismatches, worst %g", bad_fwd, worst_fwd);
    CHECK_MSG(bad_T == 0, "%d kinetic-energy mismatches, worst %g", bad_T, worst_T);
}

/* with every parameter 0, forward_dynamics must fail exactly when M is not
 * positive definite */
TEST(not_positive_definite)
{
    F(params) p;
    R q[N], qd[N], qdd[N], M[N * N], tau[N], acc[N];
    size_t k, np = sizeof p / sizeof(R);
    int it, agree = 0;
    F(default_params)(&p);
    for (k = 0; k < np; k++) ((R *)(void *)&p)[k] = 0;
    for (it = 0; it < 20; it++) {
        int rc;
        random_state(q, qd, qdd);
        F(mass_matrix)(&p, q, M);
        F(inverse_dynamics)(&p, q, qd, qdd, tau);
        rc = F(forward_dynamics)(&p, q, qd, tau, acc);
        if ((rc != 0) == !is_pd(M)) agree++;
    }
    CHECK_EQ_INT(agree, 20);
}

static double energy(const F(params) *p, const R *q, const R *qd)
{
    return (double)F(kinetic_energy)(p, q, qd) + (double)F(potential_energy)(p, q);
}

static void deriv(const F(params) *p, const R *x, R *dx)
{
    R tau[N];
    int i;
    for (i = 0; i < N; i++) {
        tau[i] = 0;
        dx[i] = x[N + i];
    }
    F(forward_dynamics)(p, x, x + N, tau, dx + N);
}

/* max |E(t) - E(0)| over 1 s of RK4 with step h */
static double rk4_drift(const F(params) *p, const R *x0, double h)
{
    R x[2 * N], k1[2 * N], k2[2 * N], k3[2 * N], k4[2 * N], t[2 * N];
    double e0, drift = 0.0;
    int i, step, steps = (int)(1.0 / h + 0.5);
    memcpy(x, x0, sizeof x);
    e0 = energy(p, x, x + N);
    for (step = 0; step < steps; step++) {
        R hh = (R)h;
        deriv(p, x, k1);
        for (i = 0; i < 2 * N; i++) t[i] = x[i] + hh / 2 * k1[i];
        deriv(p, t, k2);
        for (i = 0; i < 2 * N; i++) t[i] = x[i] + hh / 2 * k2[i];
        deriv(p, t, k3);
        for (i = 0; i < 2 * N; i++) t[i] = x[i] + hh * k3[i];
        deriv(p, t, k4);
        for (i = 0; i < 2 * N; i++) x[i] += hh / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        if (fabs(energy(p, x, x + N) - e0) > drift) drift = fabs(energy(p, x, x + N) - e0);
    }
    return drift / (1.0 + fabs(e0));
}

TEST(energy_conservation)
{
    F(params) p;
    R x[2 * N], qdd[N], D[N];
    int i, it, damped = 0;
    double d1, d2;
    random_params(&p);
    for (it = 0; it < 20; it++) {
        random_state(x, x + N, qdd);
        F(dissipation)(&p, x, x + N, D);
        for (i = 0; i < N; i++)
            if (D[i] != 0) damped = 1;
    }
    if (damped || is_float()) {
        /* not conservative (or too coarse to see h^4): nothing to check */
        CHECK(damped || is_float());
        return;
    }
    for (i = 0; i < N; i++) {
        x[i] = (R)(0.3 + 0.2 * i);
        x[N + i] = (R)(0.5 - 0.3 * i);
    }
    d1 = rk4_drift(&p, x, 0.02);
    d2 = rk4_drift(&p, x, 0.01);
    printf("energy drift: h=0.02 %.3g, h=0.01 %.3g\n", d1, d2);
    CHECK_MSG(d1 < 1e-4, "drift %g", d1);
    /* ~h^4 (16x per halving, h^5 for linear models); below 1e-13 it is round-off */
    if (d1 > 1e-13) CHECK_MSG(d2 < d1 / 8.0 || d2 < 1e-13, "drift %g -> %g", d1, d2);
    else CHECK(d2 < 1e-12);
}

int main(void)
{
    RUN(random_states);
    RUN(not_positive_definite);
    RUN(energy_conservation);
    return TEST_REPORT();
}
