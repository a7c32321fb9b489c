/* tests/rational/paths.c -- the portable 128-bit and overflow path of
 * rational.h (portable.c) gives the same results as the compiler's
 * __int128 and __builtin_*_overflow, bit for bit, on edge values and on
 * 60000 random quadruples of int64s of every magnitude: the output of
 * symdyn must not depend on the compiler that built it. */
#include <stdio.h>
#include <string.h>

#include "rational_paths.h"
#include "../test_rng.h"

#include "expr/rational.h"

#ifndef SD__HAVE_INT128
int main(void)
{
    puts("no __int128 on this compiler: nothing to compare the portable path with");
    return 77;
}
#else
static int fails;

static void check(int ok, const char *what, int64_t a, int64_t b, int64_t c, int64_t d)
{
    if (ok) return;
    if (fails++ < 10)
        printf("FAIL %s: %lld %lld %lld %lld\n", what, (long long)a, (long long)b, (long long)c,
               (long long)d);
}

static uint64_t rng = 0x9e3779b97f4a7c15u;

/* A random number of a random magnitude, so that small, medium and huge
 * numbers (and so every carry and overflow case) all occur. */
static int64_t next(void)
{
    uint64_t x = test_rng_next(&rng);
    int bits;
    bits = (int)(x % 64u);
    x = (x >> 6) ^ (x << 58);
    x &= bits == 63 ? ~(uint64_t)0 : (((uint64_t)1 << bits) << 1) - 1u;
    return (int64_t)x;
}

static void one(int64_t a, int64_t b, int64_t c, int64_t d)
{
    int64_t n1 = 0, q1 = 0, n2 = 0, q2 = 0, r1 = 0, r2 = 0;
    double v1 = 0, v2 = 0;
    int s1, s2;
    if (b != 0 && d != 0 && b != INT64_MIN && d != INT64_MIN && a != INT64_MIN && c != INT64_MIN) {
        s1 = sd__i128_reduce(sd__i128_add(sd__i128_mul(a, b), sd__i128_mul(c, d)),
                             sd__i128_mul(b, d), &n1, &q1, &v1);
        s2 = port_reduce_sum(a, b, c, d, &n2, &q2, &v2);
        check(s1 == s2 && (s1 ? memcmp(&v1, &v2, sizeof v1) == 0 : n1 == n2 && q1 == q2),
              "reduce", a, b, c, d);
    }
    check(sd__i128_cmp(sd__i128_mul(a, b), sd__i128_mul(c, d)) == port_cmp(a, b, c, d), "cmp", a,
          b, c, d);
    s1 = sd__mul_ovf(a, b, &r1);
    s2 = port_mul_ovf(a, b, &r2);
    check(s1 == s2 && (s1 || r1 == r2), "mul_ovf", a, b, 0, 0);
    s1 = sd__mul64_ovf(a, b, &r1);
    s2 = port_mul64_ovf(a, b, &r2);
    check(s1 == s2 && (s1 || r1 == r2), "mul64_ovf", a, b, 0, 0);
    s1 = sd__add_ovf(a, c, &r1);
    s2 = port_add_ovf(a, c, &r2);
    check(s1 == s2 && (s1 || r1 == r2), "add_ovf", a, c, 0, 0);
}

int main(void)
{
    static const int64_t edge[] = {0, 1, -1, 2, -2, 3, 0xffffffffLL, -0xffffffffLL, 0x100000000LL,
                                   INT64_MAX, INT64_MAX - 1, INT64_MIN, INT64_MIN + 1,
                                   3037000499LL, 3037000500LL, -3037000500LL,
                                   (int64_t)1 << 62, -((int64_t)1 << 62)};
    size_t ne = sizeof edge / sizeof edge[0], i, j, k, l;
    long n = 0;
    for (i = 0; i < ne; i++)
        for (j = 0; j < ne; j++)
            for (k = 0; k < ne; k++)
                for (l = 0; l < ne; l++, n++) one(edge[i], edge[j], edge[k], edge[l]);
    for (i = 0; i < 60000; i++, n++) one(next(), next(), next(), next());
    printf("%ld cases, %d differ\n", n, fails);
    return fails != 0;
}
#endif
