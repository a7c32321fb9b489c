/* tests/test_rng.h -- the one pseudo-random generator of the tests and
 * benchmarks (test.h includes it; the header programs that do not include
 * test.h, tests/rational and bench/ include it alone).
 *
 *   uint64_t s = SEED;                      (any seed but 0)
 *   test_rng_next(&s)                       the next 64-bit number
 *   test_rng_uniform(&s, lo, hi)            uniform in [lo, hi)
 *   test_rng_symmetric(&s, a)               uniform in [-a, a)
 *
 * xorshift64 (Marsaglia 2003, shifts 13, 7, 17): integer arithmetic only,
 * so a seed names the same states on every platform and compiler, and a
 * failure reported with its seed repeats.  The state is the caller's: each
 * test keeps its own seed, and two tests never shift each other's states. */
#ifndef SYMDYN_TEST_RNG_H
#define SYMDYN_TEST_RNG_H

#include <stdint.h>

static inline uint64_t test_rng_next(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

/* The top 53 bits as a double in [0, 1), scaled: lo + (hi - lo) u. */
static inline double test_rng_uniform(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * (double)(test_rng_next(s) >> 11) / 9007199254740992.0;
}

/* (2u - 1) a rather than test_rng_uniform(s, -a, a): the two round apart
 * where a is not a power of 2, and the tests' states were drawn so. */
static inline double test_rng_symmetric(uint64_t *s, double a)
{
    return (2 * test_rng_uniform(s, 0, 1) - 1) * a;
}

#endif
