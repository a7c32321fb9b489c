/*
 * src/expr/rational.h -- the library's one rational arithmetic on int64
 * numerators and denominators: gcds, overflow-checked products and sums
 * (INT64_MIN is excluded so that every result negates), and reduction of
 * 128-bit intermediates.  Used by the numbers of the core (number.c), the
 * polynomial coefficients of the normal form (poly.h) and the linear
 * combinations of the lowering (src/lower).  Header-only: each is a few
 * instructions on hot paths.
 */
#ifndef SYMDYN_EXPR_RATIONAL_H
#define SYMDYN_EXPR_RATIONAL_H

#include <stdint.h>

typedef __int128 sd__i128;

static inline uint64_t sd__uabs64(int64_t v)
{
    return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

static inline uint64_t sd__gcd_u64(uint64_t a, uint64_t b)
{
    while (b) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* gcd(|a|, |b|) (defined for INT64_MIN too: computed unsigned). */
static inline int64_t sd__gcd64(int64_t a, int64_t b)
{
    return (int64_t)sd__gcd_u64(sd__uabs64(a), sd__uabs64(b));
}

static inline sd__i128 sd__gcd128(sd__i128 a, sd__i128 b)
{
    if (a < 0) a = -a;
    if (b < 0) b = -b;
    while (b) {
        sd__i128 t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* *r = a * b, or 1 if that overflows or is INT64_MIN. */
static inline int sd__mul_ovf(int64_t a, int64_t b, int64_t *r)
{
    return __builtin_mul_overflow(a, b, r) || *r == INT64_MIN;
}

/* *r = a + b, or 1 if that overflows or is INT64_MIN. */
static inline int sd__add_ovf(int64_t a, int64_t b, int64_t *r)
{
    return __builtin_add_overflow(a, b, r) || *r == INT64_MIN;
}

/* (an/ad) * (bn/bd) (ad, bd > 0) cross-cancelled: for factors in lowest
 * terms the result is in lowest terms.  0 and *n / *d, or -1 if it does not
 * fit. */
static inline int sd__rat_mul(int64_t an, int64_t ad, int64_t bn, int64_t bd, int64_t *n, int64_t *d)
{
    int64_t g1 = sd__gcd64(an, bd), g2 = sd__gcd64(bn, ad);
    if (g1 == 0) g1 = 1;
    if (g2 == 0) g2 = 1;
    return sd__mul_ovf(an / g1, bn / g2, n) || sd__mul_ovf(ad / g2, bd / g1, d) ? -1 : 0;
}

/* (an/ad) + (bn/bd) (ad, bd > 0) over the lcm of the denominators, not
 * reduced.  0 and *n / *d, or -1 if it does not fit. */
static inline int sd__rat_add(int64_t an, int64_t ad, int64_t bn, int64_t bd, int64_t *n, int64_t *d)
{
    int64_t g = sd__gcd64(ad, bd), x, y;
    return sd__mul_ovf(an, bd / g, &x) || sd__mul_ovf(bn, ad / g, &y) || sd__add_ovf(x, y, n) ||
                   sd__mul_ovf(ad / g, bd, d)
               ? -1
               : 0;
}

#endif
