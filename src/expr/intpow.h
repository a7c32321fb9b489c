/*
 * intpow.h -- x^k for a huge integer k in generated C, shared by the C
 * printer (print_c.c) and the code generator (src/codegen).
 *
 * pow(x, 9007199254740993.0) is pow(x, 9007199254740992.0): the literal
 * rounds to an even double, so x^k for odd k came out with the wrong sign
 * for x < 0 (and the wrong value).  Such an exponent is split into parts
 * that are each exact in the target precision (24 significand bits in
 * float, 53 in double): x^k = pow(x, k1)*pow(x, k2)*..., k1 the top bits
 * of k, then the next ones.  Every part is rounded toward zero, so
 * |k1| <= |k| and no partial power overflows (or underflows) where x^k does
 * not; the parity is carried by the last, small, exact part.
 */
#ifndef SYMDYN_INTPOW_H
#define SYMDYN_INTPOW_H

#include <stdint.h>

/* Enough parts for any 64-bit magnitude in float (24 bits each). */
#define SD__POW_PARTS_MAX 3

/* Splits mag (> 0) into parts, largest first, each exactly representable
 * with a significand of 24 (fl) or 53 bits, summing to mag; returns their
 * number (1 when mag itself is exact). */
static inline int sd__pow_parts(uint64_t mag, int fl, uint64_t part[SD__POW_PARTS_MAX])
{
    int bits = fl ? 24 : 53, n = 0;
    while (mag != 0 && n < SD__POW_PARTS_MAX) {
        int len = 0;
        uint64_t keep;
        while (len < 64 && (mag >> len) != 0) len++;
        keep = len > bits ? ~(((uint64_t)1 << (len - bits)) - 1) : ~(uint64_t)0;
        part[n++] = mag & keep;
        mag &= ~keep;
    }
    return n;
}

#endif
