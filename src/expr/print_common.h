/*
 * print_common.h -- what the three printers (print_text.c, print_latex.c,
 * print_c.c) share: a number split into sign and magnitude, and the
 * (base, exponent) list of a product term.
 */
#ifndef SYMDYN_PRINT_COMMON_H
#define SYMDYN_PRINT_COMMON_H

#include "expr_internal.h"

/* A number as sign and magnitude: printers write the sign as an operator
 * ("a - 2*b", not "a + -2*b") and the magnitude as a literal. */
typedef struct sd__ncoef {
    int neg, real;
    uint64_t mag;  /* exact: |numerator| (INT64_MIN has no int64 magnitude) */
    int64_t den;   /* exact: denominator */
    double r;      /* real: |value| */
} sd__ncoef;

void sd__ncoef_split(const sd_expr *num, sd__ncoef *k);
static inline int sd__ncoef_is_one(const sd__ncoef *k) { return !k->real && k->mag == 1 && k->den == 1; }
static inline int sd__ncoef_is_half(const sd__ncoef *k) { return !k->real && k->mag == 1 && k->den == 2; }

/* The factors of a product term: a MUL's pairs, or the term itself as the
 * single factor with exponent 1 (a == NULL, c == NULL). */
typedef struct sd__plist {
    size_t n;
    sd_expr *const *a;
    sd_expr *const *c; /* NULL: the single exponent 1 */
} sd__plist;

void sd__term_pairs(const sd_expr *t, sd__plist *p);
static inline const sd_expr *sd__pbase(const sd__plist *p, const sd_expr *t, size_t i)
{
    return p->a ? p->a[i] : t;
}
/* The exponent of pair i of p (1 when p has no exponents). */
void sd__pair_exp(const sd__plist *p, size_t i, sd__ncoef *x);

#endif
