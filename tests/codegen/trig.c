/* tests/codegen/trig.c -- the sin/cos kernel of a generated header
 * (PFX_sincos, src/codegen/codegen_c.c) against a more precise reference:
 * long double sinl/cosl (for a double header only where long double is
 * wider than double; otherwise libm's double functions).  Claimed and checked: within 3 ulp of the exact
 * value for |x| <= the kernel's limit (dense near 0, random over the whole
 * range, next to every multiple of pi/32 it reduces by, tiny and subnormal
 * arguments); beyond the limit, for inf and NaN, exactly what <math.h> gives.
 * With TRIG_WRAPPED the header was generated with --assume-wrapped: the
 * same within 3 ulp on [-2 pi, 2 pi], and outside it the contract check of
 * a build without NDEBUG (NaN by default; with TRIG_USER_ASSERT the user's
 * PFX_ASSERT, here one that counts its failures).
 * under_test.h (tests/codegen.cmake) includes the header and defines PFX. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#ifdef TRIG_USER_ASSERT
static long assert_failures;
#define TRIG_ASSERT(cond) ((void)((cond) || assert_failures++))
#endif
#include "under_test.h"
#include "../test_rng.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

typedef F(real) R;

#define IS_FLOAT (sizeof(R) == sizeof(float))

static double worst_ulp, worst_x;
static long checked, failures;

/* one ulp of the exact value v in the type R */
static long double ulp_of(long double v)
{
    int e;
    v = fabsl(v);
    if (IS_FLOAT) {
        if (v < (long double)FLT_MIN) return (long double)FLT_MIN * FLT_EPSILON;
        frexpl(v, &e);
        return ldexpl(1.0L, e - FLT_MANT_DIG);
    }
    if (v < (long double)DBL_MIN) return (long double)DBL_MIN * DBL_EPSILON;
    frexpl(v, &e);
    return ldexpl(1.0L, e - DBL_MANT_DIG);
}

static void reference(R x, long double *s, long double *c)
{
    if (IS_FLOAT || LDBL_MANT_DIG > DBL_MANT_DIG) {
        *s = sinl((long double)x);
        *c = cosl((long double)x);
    } else {
        /* no wider type: libm's double, itself within an ulp or so */
        *s = (long double)sin((double)x);
        *c = (long double)cos((double)x);
    }
}

static void check_one(R x)
{
    R s, c;
    long double rs, rc, es, ec;
    F(sincos)(x, &s, &c);
    reference(x, &rs, &rc);
    es = fabsl((long double)s - rs) / ulp_of(rs);
    ec = fabsl((long double)c - rc) / ulp_of(rc);
    if (ec > es) es = ec;
    checked++;
    if (es > worst_ulp) {
        worst_ulp = (double)es;
        worst_x = (double)x;
    }
    if (!(es <= 3.0L)) {
        if (failures++ < 10)
            printf("FAIL: x = %.17g: sin %.17g (exact %.17Lg), cos %.17g (exact %.17Lg): %.2Lf ulp\n",
                   (double)x, (double)s, rs, (double)c, rc, es);
    }
}

#ifndef TRIG_WRAPPED
/* beyond the kernel's range the header must give <math.h>'s own results */
static void check_libm(R x)
{
    R s, c, ls, lc;
    F(sincos)(x, &s, &c);
    if (IS_FLOAT) {
        ls = (R)sinf((float)x);
        lc = (R)cosf((float)x);
    } else {
        ls = (R)sin((double)x);
        lc = (R)cos((double)x);
    }
    checked++;
    if (!((s == ls || (isnan(s) && isnan(ls))) && (c == lc || (isnan(c) && isnan(lc))))) {
        if (failures++ < 10)
            printf("FAIL: x = %.17g beyond the kernel: %.17g %.17g, libm %.17g %.17g\n", (double)x,
                   (double)s, (double)c, (double)ls, (double)lc);
    }
}
#endif

static uint64_t rng = 0x9E3779B97F4A7C15u;

static R next_toward(R x, int up)
{
    if (IS_FLOAT) return (R)nextafterf((float)x, up ? INFINITY : -INFINITY);
    return (R)nextafter((double)x, up ? (double)INFINITY : -(double)INFINITY);
}

#ifdef TRIG_WRAPPED
/* outside [-2 pi, 2 pi]: NaN from a build without NDEBUG, or the user's
 * assert called (and the result then unspecified: not looked at) */
static void check_outside(R x)
{
    R s = 0, c = 0;
    F(sincos)(x, &s, &c);
    checked++;
#ifdef TRIG_USER_ASSERT
    if (assert_failures != 1) {
        if (failures++ < 10) printf("FAIL: x = %.17g: PFX_ASSERT not called once\n", (double)x);
    }
    assert_failures = 0;
#else
    if (!(isnan(s) && isnan(c))) {
        if (failures++ < 10) printf("FAIL: x = %.17g outside the contract: %g %g, not NaN\n", (double)x, (double)s, (double)c);
    }
#endif
}
#endif

int main(void)
{
    /* the kernel's limit: the largest |x| it reduces itself */
#ifdef TRIG_WRAPPED
    const char *kind = " wrapped";
    const double limit = IS_FLOAT ? (double)6.28318548f : 6.283185307179586;
#else
    const char *kind = "";
    const double limit = IS_FLOAT ? 400.0 : 1e5;
#endif
    const double step = 3.14159265358979323846 / 32.0;
    long i;
    int k, j, d;

    for (i = -200000; i <= 200000; i++) /* [-20, 20] */
        if (fabs((double)i * 1e-4) <= limit) check_one((R)((double)i * 1e-4));
    for (i = 0; i < 1000000; i++) check_one((R)test_rng_symmetric(&rng, limit));
    /* next to multiples of pi/32, where r is tiny and the reduction matters:
     * the first 2000 and 2000 spread up to the limit, both signs, +-3 ulp */
    for (k = 1; k <= 2000; k++) {
        const double mult[2] = {(double)k, floor((double)k / 2000.0 * limit / step)};
        for (j = 0; j < 4; j++) {
            R x = (R)((j & 2 ? -1.0 : 1.0) * mult[j & 1] * step);
            for (d = 0; d < 3; d++) x = next_toward(x, 0);
            for (d = 0; d < 7; d++, x = next_toward(x, 1))
                if (fabs((double)x) <= limit) check_one(x);
        }
    }
    /* tiny and subnormal arguments, zeros */
    {
        const double tiny[] = {0.0, 1e-300, 4.9406564584124654e-324, 2.2250738585072014e-308,
                               1e-30, 1.4e-45, 1.1754944e-38, 1e-8, 1e-4};
        for (i = 0; i < (long)(sizeof tiny / sizeof tiny[0]); i++) {
            check_one((R)tiny[i]);
            check_one((R)-tiny[i]);
        }
    }
    /* the edges of the range and beyond */
    check_one((R)limit);
    check_one((R)-limit);
#ifdef TRIG_WRAPPED
    {
        const double far[] = {7.0, 100.0, 1e6, 1e30};
        /* a user's assert that returns lets the kernel go on, and for a huge
         * x, inf or NaN its conversion to long is undefined: not tried */
#ifdef TRIG_USER_ASSERT
        const long nfar = 3;
#else
        const long nfar = 4;
#endif
        check_outside(next_toward((R)limit, 1));
        check_outside(next_toward((R)-limit, 0));
        for (i = 0; i < nfar; i++) {
            check_outside((R)far[i]);
            check_outside((R)-far[i]);
        }
#ifndef TRIG_USER_ASSERT
        check_outside((R)INFINITY);
        check_outside((R)NAN);
#endif
#ifdef TRIG_USER_ASSERT
        check_one((R)1.0); /* and no call inside the range */
        if (assert_failures != 0) failures++;
#endif
    }
#else
    {
        R above = IS_FLOAT ? (R)nextafterf((float)limit, INFINITY) : (R)nextafter(limit, INFINITY);
        const double far[] = {1e6, 123456789.0, 1e22, 1e300, 3.4e38};
        check_libm(above);
        check_libm(-above);
        for (i = 0; i < (long)(sizeof far / sizeof far[0]); i++) {
            if (IS_FLOAT && far[i] > FLT_MAX) continue; /* not a float */
            check_libm((R)far[i]);
            check_libm((R)-far[i]);
        }
        check_libm((R)INFINITY);
        check_libm((R)-INFINITY);
        check_libm((R)NAN);
    }
#endif
    printf("%s%s kernel: %ld arguments, worst %.3f ulp at x = %.17g%s\n", IS_FLOAT ? "float" : "double",
           kind, checked, worst_ulp, worst_x,
           !IS_FLOAT && LDBL_MANT_DIG <= DBL_MANT_DIG ? " (reference: libm double)" : "");
    return failures ? 1 : 0;
}
