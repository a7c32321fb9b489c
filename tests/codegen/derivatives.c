/* tests/codegen/derivatives.c -- the header's derivatives of the dynamics
 * (symdyn c --derivatives) at 1000 random states against central finite
 * differences (Richardson-extrapolated) in long double of a long-double copy of the same model's
 * inverse and forward dynamics (under_test_ld.h: generated with
 * --libm-trig, NAME_REAL long double and the long-double libm, by
 * tests/codegen/long_double.cmake):
 *   dtau_dq, dtau_dqd      vs FD of inverse_dynamics in q, qd
 *   dqdd_dq, dqdd_dqd      vs FD of forward_dynamics in q, qd
 *   Minv                   vs FD of forward_dynamics in tau
 * each within 1e-7 of the largest entry of its matrix (the forward ones
 * within 10 n eps cond(M) if that is larger); the return codes
 * agree with forward_dynamics'; and for a model without friction
 * d tau / d qd is exactly 0 at qd = 0 (tau is quadratic in qd).
 * Built per model by tests/codegen.cmake. */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "test.h"
#include "under_test.h"
#include "under_test_ld.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)
#define FL(x) CG_CAT(PFXLD, _##x)

typedef F(real) R;
typedef long double LD;
enum { N = F(DOF), NN = N * N };

#include "random_params.h"

static F(params) p;
static FL(params) pl;

/* the same parameter values in both structs (R members only, or a char) */
static void copy_params(void)
{
    size_t i, np = sizeof p / sizeof(R);
    const R *a = (const R *)(const void *)&p;
    LD *b = (LD *)(void *)&pl;
    FL(default_params)(&pl);
    for (i = 0; i < np; i++) b[i] = (LD)a[i];
}

/* which: 0 inverse dynamics of (q, qd, qdd); 1 forward dynamics of (q, qd, tau) */
static int eval_ld(int which, const LD *q, const LD *qd, const LD *u, LD *out)
{
    if (which == 0) {
        FL(inverse_dynamics)(&pl, q, qd, u, out);
        return 0;
    }
    return FL(forward_dynamics)(&pl, q, qd, u, out);
}

/* ref[i*N + j] = d out_i / d x_j, x = arg k (0 q, 1 qd, 2 the third
 * argument), by central differences with steps h and h/2 extrapolated
 * (error O(h^4)): one step cannot serve both the polar manipulator near
 * r = 0, where the dynamics varies on the scale of r, and the PUMA, whose
 * large qdd turn the rounding of a small step into 1e-8 errors.  Returns
 * non-zero if an evaluation failed. */
static int fd(int which, int k, const LD *q, const LD *qd, const LD *u, LD *ref)
{
    LD x[3][N], up[N], dn[N], up2[N], dn2[N];
    int i, j, bad = 0;
    for (i = 0; i < N; i++) {
        x[0][i] = q[i];
        x[1][i] = qd[i];
        x[2][i] = u[i];
    }
    for (j = 0; j < N; j++) {
        LD s = x[k][j], h = 1e-5L * (1.0L + fabsl(s));
        x[k][j] = s + h;
        bad |= eval_ld(which, x[0], x[1], x[2], up);
        x[k][j] = s - h;
        bad |= eval_ld(which, x[0], x[1], x[2], dn);
        x[k][j] = s + h / 2;
        bad |= eval_ld(which, x[0], x[1], x[2], up2);
        x[k][j] = s - h / 2;
        bad |= eval_ld(which, x[0], x[1], x[2], dn2);
        x[k][j] = s;
        for (i = 0; i < N; i++)
            ref[i * N + j] = (4.0L * (up2[i] - dn2[i]) / h - (up[i] - dn[i]) / (2.0L * h)) / 3.0L;
    }
    return bad;
}

static double worst = 0;

static LD max_abs(const LD *a)
{
    int i;
    LD m = 0;
    for (i = 0; i < NN; i++)
        if (fabsl(a[i]) > m) m = fabsl(a[i]);
    return m;
}

/* within rel times the largest entry of ref; rel is 1e-7, or for the
 * forward derivatives near a singular M (polar at r -> 0) the error the
 * double solve may make, 10 n eps cond(M) */
static void compare(const char *what, const R *got, const LD *ref, LD rel)
{
    int i;
    LD scale = max_abs(ref), err = 0;
    for (i = 0; i < NN; i++)
        if (fabsl((LD)got[i] - ref[i]) > err) err = fabsl((LD)got[i] - ref[i]);
    if (scale > 0 && (double)(err / scale) > worst) worst = (double)(err / scale);
    CHECK_MSG(err <= rel * scale + 1e-300L, "%s: max error %Lg, largest entry %Lg", what, err,
              scale);
}

/* random parameter values where they keep M positive definite (the
 * robots' zero defaults are real zeros: randomised they give non-physical
 * inertia), else the defaults */
static void choose_params(void)
{
    int s, i, ok = 0;
    LD q[N], qd[N], tau[N], out[N];
    random_params(&p);
    copy_params();
    for (s = 0; s < 20; s++) {
        for (i = 0; i < N; i++) {
            q[i] = (LD)test_rng_uniform(&rng_state, -1.5, 1.5);
            qd[i] = tau[i] = 0;
        }
        ok += FL(forward_dynamics)(&pl, q, qd, tau, out) == 0;
    }
    if (ok < 10) {
        F(default_params)(&p);
        copy_params();
    }
}

TEST(against_finite_differences)
{
    int s, i, nfail = 0;
    choose_params();
    for (s = 0; s < 1000 && test_failures == 0; s++) {
        R q[N], qd[N], qdd[N], tau[N], a[NN], b[NN], c[NN];
        LD ql[N], qdl[N], qddl[N], taul[N], ref[NN], dummy[N], Ml[NN], rel;
        int rc, rcl;
        for (i = 0; i < N; i++) {
            ql[i] = (LD)(q[i] = (R)test_rng_uniform(&rng_state, -1.5, 1.5));
            qdl[i] = (LD)(qd[i] = (R)test_rng_uniform(&rng_state, -1.0, 1.0));
            qddl[i] = (LD)(qdd[i] = (R)test_rng_uniform(&rng_state, -1.0, 1.0));
            taul[i] = (LD)(tau[i] = (R)test_rng_uniform(&rng_state, -1.0, 1.0));
        }
        F(inverse_dynamics_derivatives)(&p, q, qd, qdd, a, b);
        fd(0, 0, ql, qdl, qddl, ref);
        compare("dtau_dq", a, ref, 1e-7L);
        fd(0, 1, ql, qdl, qddl, ref);
        compare("dtau_dqd", b, ref, 1e-7L);
        rc = F(forward_dynamics_derivatives)(&p, q, qd, tau, a, b, c);
        rcl = FL(forward_dynamics)(&pl, ql, qdl, taul, dummy);
        CHECK_MSG((rc != 0) == (rcl != 0), "state %d: rc %d, forward_dynamics %d", s, rc, rcl);
        if (rc != 0 || rcl != 0 || fd(1, 2, ql, qdl, taul, ref)) {
            nfail++;
            continue;
        }
        FL(mass_matrix)(&pl, ql, Ml);
        rel = 10.0L * N * (LD)DBL_EPSILON * max_abs(Ml) * max_abs(ref) * N;
        if (rel < 1e-7L) rel = 1e-7L;
        compare("Minv", c, ref, rel);
        fd(1, 0, ql, qdl, taul, ref);
        compare("dqdd_dq", a, ref, rel);
        fd(1, 1, ql, qdl, taul, ref);
        compare("dqdd_dqd", b, ref, rel);
    }
    CHECK_MSG(nfail < 100, "%d of 1000 states with M not positive definite", nfail);
    printf("worst relative error %.3g\n", worst);
}

TEST(no_velocity_terms_at_rest)
{
    int s, i, friction = 0;
    R q[N], qd[N], qdd[N], D[N], a[NN], b[NN];
    for (s = 0; s < 8; s++) {
        for (i = 0; i < N; i++) {
            q[i] = (R)test_rng_uniform(&rng_state, -1.5, 1.5);
            qd[i] = (R)test_rng_uniform(&rng_state, -1.0, 1.0);
        }
        F(dissipation)(&p, q, qd, D);
        for (i = 0; i < N; i++) friction |= D[i] != 0;
    }
    if (friction) return;
    for (s = 0; s < 100; s++) {
        for (i = 0; i < N; i++) {
            q[i] = (R)test_rng_uniform(&rng_state, -1.5, 1.5);
            qd[i] = 0;
            qdd[i] = (R)test_rng_uniform(&rng_state, -1.0, 1.0);
        }
        F(inverse_dynamics_derivatives)(&p, q, qd, qdd, a, b);
        for (i = 0; i < NN; i++) CHECK_MSG(b[i] == 0, "dtau_dqd[%d] = %g at qd = 0", i, (double)b[i]);
    }
}

int main(void)
{
    RUN(against_finite_differences);
    RUN(no_velocity_terms_at_rest);
    return TEST_REPORT();
}
