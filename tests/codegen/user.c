/* tests/codegen/user.c -- ordinary user code calling every function of one
 * generated header, as a controller or simulator does: forward_dynamics'
 * return value checked before q'' is used.  Compiled (not run) by
 * tests/codegen.cmake at -O2 and -O3 with -Wall -Wextra -Werror: gcc's
 * flow warnings (-Wmaybe-uninitialized) need the optimiser, and a header
 * that leaves an output unwritten on some path fails here.  under_test.h
 * includes the header and defines PFX. */
#include "under_test.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

typedef F(real) R;
enum { N = F(DOF) };

int user_step(const F(params) *p, R q[N], R qd[N], const R tau[N], R h, R *energy);
int user_rk4(const F(params) *p, R x[2 * N], const R tau[N], R h);
int user_control(const F(params) *p, const R q[N], const R qd[N], const R qdd_ref[N], R tau[N]);

/* one explicit Euler step; 1 (state untouched) when forward_dynamics fails */
int user_step(const F(params) *p, R q[N], R qd[N], const R tau[N], R h, R *energy)
{
    R qdd[N];
    int i;
    if (F(forward_dynamics)(p, q, qd, tau, qdd) != 0) return 1;
    for (i = 0; i < N; i++) {
        qd[i] += h * qdd[i];
        q[i] += h * qd[i];
    }
    *energy = F(kinetic_energy)(p, q, qd) + F(potential_energy)(p, q);
    return 0;
}

/* computed torque from the separate terms */
int user_control(const F(params) *p, const R q[N], const R qd[N], const R qdd_ref[N], R tau[N])
{
    R M[N * N], C[N * N], G[N], D[N], id[N], back[N];
    int i, j;
    F(mass_matrix)(p, q, M);
    F(coriolis_matrix)(p, q, qd, C);
    F(gravity)(p, q, G);
    F(dissipation)(p, q, qd, D);
    for (i = 0; i < N; i++) {
        R t = G[i] + D[i];
        for (j = 0; j < N; j++) t += M[i * N + j] * qdd_ref[j] + C[i * N + j] * qd[j];
        tau[i] = t;
    }
    F(inverse_dynamics)(p, q, qd, qdd_ref, id);
    if (F(forward_dynamics)(p, q, qd, id, back) != 0) return -1;
    for (i = 0; i < N; i++)
        if (back[i] != qdd_ref[i] && id[i] != tau[i]) return 1;
    return 0;
}

static int deriv(const F(params) *p, const R *x, const R *tau, R *dx)
{
    int i;
    for (i = 0; i < N; i++) dx[i] = x[N + i];
    return F(forward_dynamics)(p, x, x + N, tau, dx + N);
}

/* one RK4 step, the status of the four evaluations checked once at the
 * end (the stages read the earlier ones' q'' before that check: with q''
 * unwritten on failure, gcc -O3 warned here) */
int user_rk4(const F(params) *p, R x[2 * N], const R tau[N], R h)
{
    R k1[2 * N], k2[2 * N], k3[2 * N], k4[2 * N], t[2 * N];
    int i, rc = 0;
    rc |= deriv(p, x, tau, k1);
    for (i = 0; i < 2 * N; i++) t[i] = x[i] + h / 2 * k1[i];
    rc |= deriv(p, t, tau, k2);
    for (i = 0; i < 2 * N; i++) t[i] = x[i] + h / 2 * k2[i];
    rc |= deriv(p, t, tau, k3);
    for (i = 0; i < 2 * N; i++) t[i] = x[i] + h * k3[i];
    rc |= deriv(p, t, tau, k4);
    if (rc) return 1;
    for (i = 0; i < 2 * N; i++) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    return 0;
}
