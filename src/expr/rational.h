/*
 * src/expr/rational.h -- the library's one rational arithmetic on int64
 * numerators and denominators: gcds, overflow-checked products and sums
 * (INT64_MIN is excluded so that every result negates), and reduction of
 * 128-bit intermediates.  Used by the numbers of the core (number.c), the
 * polynomial coefficients of the normal form (poly.h) and the linear
 * combinations of the lowering (src/lower).  Header-only: each is a few
 * instructions on hot paths.
 *
 * The library builds with any C11 compiler: where the compiler has no
 * __int128 (32-bit targets, MSVC) the 128-bit intermediates are a pair of
 * uint64 words multiplied by 32-bit halves, and where it has no
 * __builtin_*_overflow the checks are done by hand.  Both paths give the
 * same numbers bit for bit (the reduced fractions are unique and the
 * conversion to double is correctly rounded in both), so the output does
 * not depend on the compiler.  SD_RATIONAL_PORTABLE forces the portable
 * paths on any compiler: the test suite builds the rational tests that way
 * too (rational_portable_* in CMakeLists.txt).
 */
#ifndef SYMDYN_EXPR_RATIONAL_H
#define SYMDYN_EXPR_RATIONAL_H

#include <math.h>
#include <stdint.h>

#if defined(__SIZEOF_INT128__) && !defined(SD_RATIONAL_PORTABLE)
#define SD__HAVE_INT128 1
#endif
#if !defined(SD_RATIONAL_PORTABLE)
#if defined(__has_builtin)
#if __has_builtin(__builtin_mul_overflow) && __has_builtin(__builtin_add_overflow)
#define SD__HAVE_OVF_BUILTINS 1
#endif
#elif defined(__GNUC__) && __GNUC__ >= 5
#define SD__HAVE_OVF_BUILTINS 1
#endif
#endif

static inline uint64_t sd__uabs64(int64_t v)
{
    return v < 0 ? (uint64_t)0 - (uint64_t)v : (uint64_t)v;
}

/* The int64 of sign neg and magnitude u (u <= 2^63, and < 2^63 if !neg),
 * without the implementation-defined conversion of a large uint64. */
static inline int64_t sd__i64_of(int neg, uint64_t u)
{
    if (!neg) return (int64_t)u;
    return u == 0 ? 0 : -(int64_t)(u - 1) - 1;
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

/* n/d in lowest terms with d > 0 (0 as 0/1), in place: d != 0 and
 * neither INT64_MIN, so that the negations and the quotients fit. */
static inline void sd__rat64_reduce(int64_t *n, int64_t *d)
{
    int64_t g;
    if (*d < 0) {
        *n = -*n;
        *d = -*d;
    }
    g = sd__gcd64(*n, *d);
    if (g > 1) {
        *n /= g;
        *d /= g;
    }
    if (*n == 0) *d = 1;
}

/* *r = a * b, or 1 if that overflows int64 (*r is then unspecified). */
static inline int sd__mul64_ovf(int64_t a, int64_t b, int64_t *r)
{
#ifdef SD__HAVE_OVF_BUILTINS
    return __builtin_mul_overflow(a, b, r);
#else
    uint64_t ua = sd__uabs64(a), ub = sd__uabs64(b), u;
    int neg = (a < 0) != (b < 0);
    if (ua != 0 && ub > (neg ? (UINT64_C(1) << 63) : (uint64_t)INT64_MAX) / ua) return 1;
    u = ua * ub;
    *r = sd__i64_of(neg && u != 0, u);
    return 0;
#endif
}

/* *r = a * b, or 1 if that overflows or is INT64_MIN. */
static inline int sd__mul_ovf(int64_t a, int64_t b, int64_t *r)
{
    return sd__mul64_ovf(a, b, r) || *r == INT64_MIN;
}

/* *r = a + b, or 1 if that overflows or is INT64_MIN. */
static inline int sd__add_ovf(int64_t a, int64_t b, int64_t *r)
{
#ifdef SD__HAVE_OVF_BUILTINS
    return __builtin_add_overflow(a, b, r) || *r == INT64_MIN;
#else
    if ((b > 0 && a > INT64_MAX - b) || (b < 0 && a < INT64_MIN - b)) return 1;
    *r = a + b;
    return *r == INT64_MIN;
#endif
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

/* ---- 128-bit intermediates ----------------------------------------------
 * Exact rationals (number.c) form a*d + b*c and a*b of int64s, compare them
 * and reduce n/d back to int64 when it fits.  Those five operations are all
 * the 128-bit arithmetic there is. */

#ifdef SD__HAVE_INT128
typedef __int128 sd__i128;

static inline sd__i128 sd__i128_mul(int64_t a, int64_t b) { return (sd__i128)a * b; }
static inline sd__i128 sd__i128_add(sd__i128 a, sd__i128 b) { return a + b; }
static inline int sd__i128_cmp(sd__i128 a, sd__i128 b) { return (a > b) - (a < b); }

/* n/d (d != 0, |n|, |d| < 2^127) in lowest terms with d > 0: 0 and *rn / *rd,
 * or -1 and *approx = n/d rounded if the reduced fraction does not fit
 * (numerator in (INT64_MIN, INT64_MAX], denominator <= INT64_MAX). */
static inline int sd__i128_reduce(sd__i128 n, sd__i128 d, int64_t *rn, int64_t *rd, double *approx)
{
    sd__i128 a, b;
    if (d < 0) {
        n = -n;
        d = -d;
    }
    a = n < 0 ? -n : n;
    b = d;
    while (b) {
        sd__i128 t = a % b;
        a = b;
        b = t;
    }
    if (a > 1) {
        n /= a;
        d /= a;
    }
    if (n == 0) d = 1;
    if (n > INT64_MAX || n <= INT64_MIN || d > INT64_MAX) {
        *approx = (double)n / (double)d;
        return -1;
    }
    *rn = (int64_t)n;
    *rd = (int64_t)d;
    return 0;
}
#else
/* Two's complement in two words. */
typedef struct sd__i128 {
    uint64_t hi, lo;
} sd__i128;

static inline sd__i128 sd__i128_neg(sd__i128 a)
{
    sd__i128 r;
    r.lo = (uint64_t)0 - a.lo;
    r.hi = (uint64_t)0 - a.hi - (a.lo != 0);
    return r;
}

static inline int sd__i128_isneg(sd__i128 a) { return (int)(a.hi >> 63); }

static inline sd__i128 sd__i128_mul(int64_t a, int64_t b)
{
    uint64_t ua = sd__uabs64(a), ub = sd__uabs64(b);
    uint64_t a0 = ua & 0xffffffffu, a1 = ua >> 32, b0 = ub & 0xffffffffu, b1 = ub >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    sd__i128 r;
    r.lo = (mid << 32) | (p00 & 0xffffffffu);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    return (a < 0) != (b < 0) ? sd__i128_neg(r) : r;
}

static inline sd__i128 sd__i128_add(sd__i128 a, sd__i128 b)
{
    sd__i128 r;
    r.lo = a.lo + b.lo;
    r.hi = a.hi + b.hi + (r.lo < a.lo);
    return r;
}

static inline int sd__u128_cmp(sd__i128 a, sd__i128 b)
{
    if (a.hi != b.hi) return a.hi > b.hi ? 1 : -1;
    return (a.lo > b.lo) - (a.lo < b.lo);
}

static inline int sd__i128_cmp(sd__i128 a, sd__i128 b)
{
    int na = sd__i128_isneg(a), nb = sd__i128_isneg(b);
    if (na != nb) return na ? -1 : 1;
    return sd__u128_cmp(a, b); /* same sign: two's complement orders as unsigned */
}

static inline sd__i128 sd__u128_sub(sd__i128 a, sd__i128 b)
{
    return sd__i128_add(a, sd__i128_neg(b));
}

static inline sd__i128 sd__u128_shl1(sd__i128 a)
{
    a.hi = (a.hi << 1) | (a.lo >> 63);
    a.lo <<= 1;
    return a;
}

/* Unsigned a / b and a % b (b != 0) by shift and subtract: the portable
 * path is for compilers without __int128, not for speed. */
static inline sd__i128 sd__u128_divmod(sd__i128 a, sd__i128 b, sd__i128 *rem)
{
    sd__i128 q = {0, 0}, r = {0, 0};
    int i;
    for (i = 127; i >= 0; i--) {
        uint64_t bit = i >= 64 ? (a.hi >> (i - 64)) & 1u : (a.lo >> i) & 1u;
        r = sd__u128_shl1(r);
        r.lo |= bit;
        q = sd__u128_shl1(q);
        if (sd__u128_cmp(r, b) >= 0) {
            r = sd__u128_sub(r, b);
            q.lo |= 1u;
        }
    }
    *rem = r;
    return q;
}

/* Correctly rounded, as the conversion of __int128 is: the bits below the
 * top 64 are folded into a sticky bit, so the one rounding of the uint64
 * conversion is the rounding of the whole value (64 > 53 + 2 bits). */
static inline double sd__u128_to_double(sd__i128 a)
{
    int s = 0;
    uint64_t top;
    if (a.hi == 0) return (double)a.lo;
    while (s < 64 && (a.hi >> (63 - s)) == 0) s++;
    /* the top 64 bits start at bit 127 - s */
    top = s == 0 ? a.hi : (a.hi << s) | (a.lo >> (64 - s));
    if (a.lo << s) top |= 1u;
    return ldexp((double)top, 64 - s);
}

static inline int sd__i128_reduce(sd__i128 n, sd__i128 d, int64_t *rn, int64_t *rd, double *approx)
{
    const sd__i128 one = {0, 1};
    int neg = sd__i128_isneg(n) != sd__i128_isneg(d);
    sd__i128 a, b, r;
    if (sd__i128_isneg(n)) n = sd__i128_neg(n);
    if (sd__i128_isneg(d)) d = sd__i128_neg(d);
    a = n;
    b = d;
    while (b.hi | b.lo) {
        sd__u128_divmod(a, b, &r);
        a = b;
        b = r;
    }
    if (sd__u128_cmp(a, one) > 0) {
        n = sd__u128_divmod(n, a, &r);
        d = sd__u128_divmod(d, a, &r);
    }
    if (!(n.hi | n.lo)) {
        neg = 0;
        d = one;
    }
    if (n.hi || n.lo > (uint64_t)INT64_MAX || d.hi || d.lo > (uint64_t)INT64_MAX) {
        double v = sd__u128_to_double(n) / sd__u128_to_double(d);
        *approx = neg ? -v : v;
        return -1;
    }
    *rn = sd__i64_of(neg, n.lo);
    *rd = (int64_t)d.lo;
    return 0;
}
#endif

#endif
