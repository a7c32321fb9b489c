/* tests/codegen/random_params.h -- the random numbers of the header tests
 * and parameter values: the model's defaults, a parameter without one
 * (0 in NAME_default_params) drawn from [0.5, 1.5].  Included by the test
 * programs after they define F(x) (NAME_x) and R (NAME_real). */
#ifndef SYMDYN_TESTS_CODEGEN_RANDOM_PARAMS_H
#define SYMDYN_TESTS_CODEGEN_RANDOM_PARAMS_H

#include "../test_rng.h"

/* the state of test_rng_uniform(&rng_state, lo, hi) in the programs */
static uint64_t rng_state = 88172645463325252ULL;

/* the struct holds only R members (or one char placeholder) */
static void random_params(F(params) *p)
{
    size_t i, np = sizeof *p / sizeof(R);
    R *a = (R *)(void *)p;
    F(default_params)(p);
    for (i = 0; i < np; i++)
        if (a[i] == 0) a[i] = (R)test_rng_uniform(&rng_state, 0.5, 1.5);
}

#endif
