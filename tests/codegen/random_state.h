/* tests/codegen/random_state.h -- a random state of the generated header
 * under test (q in [-3, 3), qd and qdd in [-2, 2)) and the largest
 * magnitude of an R vector, for the programs that check one header
 * (identities.c, robot.c).  Included after R, N and rng_state are defined
 * (rng_state by random_params.h or robot_oracle.h, each with its seed). */
#ifndef SYMDYN_TESTS_CODEGEN_RANDOM_STATE_H
#define SYMDYN_TESTS_CODEGEN_RANDOM_STATE_H

#include <math.h>

static void random_state(R *q, R *qd, R *qdd)
{
    int i;
    for (i = 0; i < N; i++) {
        q[i] = (R)test_rng_uniform(&rng_state, -3.0, 3.0);
        qd[i] = (R)test_rng_uniform(&rng_state, -2.0, 2.0);
        qdd[i] = (R)test_rng_uniform(&rng_state, -2.0, 2.0);
    }
}

static double maxabs(const R *v, int n)
{
    double m = 0.0;
    int i;
    for (i = 0; i < n; i++)
        if (fabs((double)v[i]) > m) m = fabs((double)v[i]);
    return m;
}

#endif
