/*
 * src/codegen/codegen_trig.c -- the header's NAME_sincos kernel.
 */
#include <string.h>

#include "codegen_internal.h"
#include "expr/numfmt.h"

/* The sin/cos kernel of the generated headers.  libm's sincos is the floor
 * of a small function like the PUMA's gravity vector (4 angles: 40 ns of its
 * 44), and a microcontroller's libm is slower still.  The kernel reduces
 * x = a + r, a = k pi/32, |r| <= pi/64 (Cody-Waite: pi/32 in three parts, the
 * first two short enough that k times them is exact for |x| <= limit), takes
 * sin a and cos a from a 64-entry table of correctly rounded values, and
 * sin r, 1 - cos r from their Taylor polynomials (remainders below 1e-19
 * relative at |r| = pi/64).  Then sin x = sin a + (cos a sin r - sin a (1 -
 * cos r)): a small correction added to a table value.  Within 3 ulp of the
 * exact result (tests/codegen/trig.c; the worst cases, about 2.2 ulp in
 * double and 2.5 in float, are results near sin(pi/64), where r's own
 * rounding is as large as the result's ulp), no branch but the range check,
 * and no dependence on the platform's libm.  The table and the split of
 * pi/32 were computed with 90-digit arithmetic; the polynomial coefficients
 * are 1/n!, written as quotients the compiler rounds correctly (every such
 * n! is exact in the type). */
typedef struct trig_kernel {
    const char *limit, *bias, *inv_step, *step[3];
    const char *table[15]; /* sin(j pi/32), j = 1..15, correctly rounded */
    int sin_last, cos_last; /* highest power of r in the polynomials */
} trig_kernel;

static const trig_kernel trig_double = {
    "1e5", "1048576.5", "10.185916357881302",
    {"0.09817477042088285", "3.798187816439979e-12", "1.2639164054974691e-22"},
    {"0.0980171403295606", "0.19509032201612828", "0.2902846772544624", "0.3826834323650898",
     "0.47139673682599764", "0.5555702330196022", "0.6343932841636455", "0.7071067811865476",
     "0.773010453362737", "0.8314696123025452", "0.881921264348355", "0.9238795325112867",
     "0.9569403357322088", "0.9807852804032304", "0.9951847266721969"},
    9, 8};
/* float: |k| < 4096, pi/32 in 12 + 12 + 24 bits */
static const trig_kernel trig_float = {
    "400.0f", "4096.5f", "10.1859159f",
    {"0.0981750488f", "-2.78349034e-07f", "-5.44094735e-11f"},
    {"0.0980171412f", "0.195090324f", "0.290284663f", "0.382683426f", "0.471396744f",
     "0.555570245f", "0.634393275f", "0.707106769f", "0.773010433f", "0.831469595f",
     "0.881921291f", "0.923879504f", "0.956940353f", "0.980785251f", "0.99518472f"},
    5, 4};

/* sum of (-1)^.. r^i / i! for i = first, first + 2, ..., last, as Horner in
 * z = r^2 ("1.0 / 6.0 + z * (...)"), sign of the first term positive */
static void put_taylor(sd_buf *b, int first, int last, int fl)
{
    long long fact = 1; /* exact, as "%.0f" of the double was (9! the largest printed) */
    int i, depth = 0;
    const char *f = fl ? "f" : "";
    for (i = 2; i <= first; i++) fact *= i;
    for (i = first; i <= last; i += 2) {
        if (i > first) {
            sd_buf_puts(b, " + z * (");
            depth++;
        }
        sd_buf_printf(b, "%s1.0%s / %lld.0%s", (i - first) % 4 ? "-" : "", f, fact, f);
        fact *= (long long)(i + 1) * (i + 2);
    }
    while (depth-- > 0) sd_buf_puts(b, ")");
}

/* --assume-wrapped: the bound of the contract, 2 pi rounded up in float
 * (the float nearest 2 pi is above it) and to nearest in double (below 2 pi,
 * the largest double that is), so that fl(2 pi) itself passes. */
#define WRAP_LIMIT_DOUBLE "6.283185307179586"
#define WRAP_LIMIT_FLOAT "6.28318548f"

/* The contract check of a wrapped kernel, before its computation: the
 * user's P_ASSERT if defined (any statement-like macro: assert,
 * configASSERT, a breakpoint), else in builds without NDEBUG a NaN result
 * for an argument outside the range (the computation is then skipped: the
 * conversion of NaN or a huge x to long is undefined), so that the dynamics
 * come out NaN (forward_dynamics returns 2) without the header needing
 * <assert.h>, stdio or abort on a bare-metal target. */
static void emit_wrap_check(const gen *g, sd_buf *b)
{
    const char *P = g->prefix, *lim = g->fl ? WRAP_LIMIT_FLOAT : WRAP_LIMIT_DOUBLE;
    sd_buf_printf(b, "#if defined(%s_ASSERT)\n    %s_ASSERT(x >= -%s && x <= %s);\n", P, P, lim, lim);
    /* either branch opens the block of the computation: braces everywhere */
    sd_buf_printf(b, "    {\n#elif !defined(NDEBUG)\n"
                     "    if (!(x >= -%s && x <= %s)) {\n"
                     "        *s = (%s_real)NAN;\n        *c = (%s_real)NAN;\n    } else {\n"
                     "#else\n    {\n#endif\n",
                  lim, lim, P, P);
}

void sd__cg_emit_sincos_kernel(const gen *g, sd_buf *b)
{
    const trig_kernel *t = g->fl ? &trig_float : &trig_double;
    const char *P = g->prefix, *f = g->fl ? "f" : "";
    const char *ind = "        "; /* the body of the range test's branch */
    const char *bias = g->wrapped ? (g->fl ? "64.5f" : "64.5") : t->bias;
    int j;
    if (g->wrapped)
        sd_buf_printf(b,
                      "\n/* sin(x) and cos(x) together, for the functions below, for\n"
                      " * -2 pi <= x <= 2 pi only (generated with --assume-wrapped: no range\n"
                      " * check, no <math.h>): from a table of sin(j pi/32) and short polynomials,\n"
                      " * within 3 ulp of the exact values.  Outside the range the results are\n"
                      " * meaningless; %s_ASSERT(cond), if defined before this header, checks the\n"
                      " * range, else builds without NDEBUG return NaN for such x.  It needs IEEE\n"
                      " * arithmetic as C99 defines it: under -ffast-math (__FAST_MATH__) it calls\n"
                      " * <math.h>. */\n",
                      P);
    else
        sd_buf_printf(b,
                      "\n/* sin(x) and cos(x) together, for the functions below: for |x| <= %s\n"
                      " * from a table of sin(j pi/32) and short polynomials, within 3 ulp of the\n"
                      " * exact values whatever the platform's libm; larger |x|, inf and NaN go\n"
                      " * to <math.h>.  It needs IEEE arithmetic as C99 defines it: under\n"
                      " * -ffast-math (__FAST_MATH__) it calls <math.h>; -fassociative-math alone\n"
                      " * is not detected (symdyn c --libm-trig for such builds). */\n",
                      t->limit);
    /* gcc keeps one out-of-line copy once a header has a few dozen call
     * sites, which costs more than the kernel (a call, s and c through memory) */
    sd_buf_printf(b, "#if defined(__GNUC__)\n__attribute__((always_inline))\n#endif\n"
                     "static inline void %s_sincos(%s_real x, %s_real *s, %s_real *c)\n{\n", P, P, P, P);
    /* __FAST_MATH__: gcc and clang under -ffast-math/-Ofast, which may
     * reassociate the reduction into x - k (pi/32) and lose it entirely */
    sd_buf_printf(b, "#if defined(__FAST_MATH__)\n"
                     "    /* -ffast-math may regroup the reduction below and ruin it */\n"
                     "    *s = sin%s(x);\n    *c = cos%s(x);\n#else\n", f, f);
    sd_buf_printf(b, "    /* sin(j pi/32) for j = 0 to 63 */\n    static const %s_real sin_pi_32[64] = {", P);
    for (j = 0; j < 64; j++) {
        int m = j % 32, neg = j >= 32;
        const char *v = m == 0 ? "0.0" : m == 16 ? "1.0" : t->table[(m < 16 ? m : 32 - m) - 1];
        if (j % 4 == 0) SD__BUF_LIT(b, "\n       ");
        /* (the sign and digits without a format: 64 entries) */
        SD__BUF_LIT(b, " ");
        if (neg && m) SD__BUF_LIT(b, "-");
        sd__buf_add(b, v, strlen(v));
        if (m == 0 || m == 16) sd__buf_add(b, f, strlen(f));
        if (j < 63) SD__BUF_LIT(b, ",");
    }
    sd_buf_puts(b, "};\n");
    if (g->wrapped) {
        emit_wrap_check(g, b);
    } else {
        /* one comparison with one literal instead of two: the test is
         * inlined at every call, so on a Cortex-M4F this is 10 bytes a call
         * (the iiwa's header: 500).  NaN fails it as before */
        sd_buf_printf(b, "    if (!(fabs%s(x) <= %s)) {\n        *s = sin%s(x);\n        *c = cos%s(x);\n"
                         "    } else {\n", f, t->limit, f, f);
    }
    sd_buf_printf(b, "%s/* k: the integer nearest to x / (pi/32) */\n"
                     "%sconst long k = (long)(x * %s + %s) - ", ind, ind, t->inv_step, bias);
    sd__buf_add(b, bias, (size_t)(strchr(bias, '.') - bias)); /* its integer part */
    SD__BUF_LIT(b, "L;\n");
    /* long: x * 10.18... + 1048576.5 reaches 2.1e6, beyond a 16-bit int
     * (AVR); long has at least 32 bits by definition */
    sd_buf_printf(b, "%sconst unsigned j = (unsigned)((unsigned long)k & 63u);\n"
                     "%sconst %s_real kd = (%s_real)k;\n", ind, ind, P, P);
    sd_buf_printf(b, "%sconst %s_real r = ((x - kd * %s) - kd * %s) - kd * %s;\n", ind, P, t->step[0],
                  t->step[1], t->step[2]);
    sd_buf_printf(b, "%sconst %s_real z = r * r;\n", ind, P);
    sd_buf_printf(b, "%sconst %s_real sin_r = r - r * z * (", ind, P);
    put_taylor(b, 3, t->sin_last, g->fl);
    sd_buf_printf(b, ");\n%sconst %s_real one_minus_cos_r = 0.5%s * z - z * z * (", ind, P, f);
    put_taylor(b, 4, t->cos_last, g->fl);
    sd_buf_puts(b, ");\n");
    sd_buf_printf(b, "%sconst %s_real sin_a = sin_pi_32[j], cos_a = sin_pi_32[(j + 16u) & 63u];\n", ind, P);
    sd_buf_printf(b, "%s*s = sin_a + (cos_a * sin_r - sin_a * one_minus_cos_r);\n"
                     "%s*c = cos_a - (sin_a * sin_r + cos_a * one_minus_cos_r);\n"
                     "    }\n", ind, ind);
    sd_buf_puts(b, "#endif\n}\n");
}
