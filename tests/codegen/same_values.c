/* tests/codegen/same_values.c -- a header generated over the inline budget
 * (`symdyn c --max-inline-ops 1`: the temporaries are variables reused once
 * dead) against the flat header of the same model (one constant per
 * temporary), at 200 random states with random parameters: every output of
 * every fixed function bit for bit.  Both are the same operations in the
 * same order, only named differently, and both are compiled at -O0 in one
 * unit, so rounding cannot differ.  under_test.h (tests/codegen.cmake)
 * includes both headers and defines PFX (the budgeted one) and PFX_REF. */
#include <string.h>

#include "test.h"
#include "under_test.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)
#define FR(x) CG_CAT(PFX_REF, _##x)

typedef F(real) R;
enum { N = F(DOF) };

#include "codegen/random_params.h"

#define NSTATES 200

static int same(const R *a, const FR(real) *b, size_t n)
{
    return memcmp(a, b, n * sizeof *a) == 0;
}

TEST(same_values)
{
    F(params) p;
    FR(params) pr;
    R q[N], qd[N], qdd[N], M[N * N], C[N * N], G[N], D[N], tau[N], acc[N];
    FR(real) Mr[N * N], Cr[N * N], Gr[N], Dr[N], taur[N], accr[N];
    int it, i, bad = 0;
    CHECK(sizeof p == sizeof pr && sizeof(R) == sizeof(FR(real)) && N == FR(DOF));
    for (it = 0; it < NSTATES; it++) {
        random_params(&p);
        memcpy(&pr, &p, sizeof p);
        for (i = 0; i < N; i++) {
            q[i] = (R)test_rng_uniform(&rng_state, -3.0, 3.0);
            qd[i] = (R)test_rng_uniform(&rng_state, -2.0, 2.0);
            qdd[i] = (R)test_rng_uniform(&rng_state, -2.0, 2.0);
        }
        F(mass_matrix)(&p, q, M);
        FR(mass_matrix)(&pr, q, Mr);
        F(coriolis_matrix)(&p, q, qd, C);
        FR(coriolis_matrix)(&pr, q, qd, Cr);
        F(gravity)(&p, q, G);
        FR(gravity)(&pr, q, Gr);
        F(dissipation)(&p, q, qd, D);
        FR(dissipation)(&pr, q, qd, Dr);
        F(inverse_dynamics)(&p, q, qd, qdd, tau);
        FR(inverse_dynamics)(&pr, q, qd, qdd, taur);
        bad += F(forward_dynamics)(&p, q, qd, tau, acc) != FR(forward_dynamics)(&pr, q, qd, tau, accr);
        bad += !same(M, Mr, N * N) + !same(C, Cr, N * N) + !same(G, Gr, N) + !same(D, Dr, N) +
               !same(tau, taur, N) + !same(acc, accr, N);
        {
            R T = F(kinetic_energy)(&p, q, qd), U = F(potential_energy)(&p, q);
            FR(real) Tr = FR(kinetic_energy)(&pr, q, qd), Ur = FR(potential_energy)(&pr, q);
            bad += !same(&T, &Tr, 1) + !same(&U, &Ur, 1);
        }
    }
    CHECK(bad == 0);
}

int main(void)
{
    RUN(same_values);
    return TEST_REPORT();
}
