/*
 * numfmt.h -- locale-independent number formatting for messages, shared by
 * the library's modules (implemented in src/expr/ctx.c): every number the
 * library writes (messages, generated code, LaTeX) goes through these or
 * sd_buf_put_double.
 *
 * printf's %g/%f/%e follow LC_NUMERIC: a program that calls setlocale would
 * get "1,5" (or a multi-byte decimal point) in symdyn's error messages and
 * warnings.  These helpers always write '.'.
 */
#ifndef SYMDYN_NUMFMT_H
#define SYMDYN_NUMFMT_H

#include <stddef.h>
#include <string.h>

#include "symdyn/expr.h"

/* Enough for any double at any precision sd__fmt_double accepts. */
#define SD__FMT_DOUBLE_MAX 64

/* v like "%.*g" with `digits` significant digits (1..17; 6 is %g's
 * default; 0: the fewest that read back as v, "1e+39" for 1e39), '.' as
 * the decimal point whatever the locale; "nan", "inf", "-inf" for
 * non-finite values.  out must hold SD__FMT_DOUBLE_MAX bytes.  Returns out,
 * so that it can be an argument of a "%s". */
char *sd__fmt_double(char out[SD__FMT_DOUBLE_MAX], double v, int digits);

/* v like "%.*f" (decimals 0..40), '.' as the decimal point; for numbers
 * below 1e20 in magnitude (longer ones are cut at SD__FMT_DOUBLE_MAX). */
char *sd__fmt_fixed(char out[SD__FMT_DOUBLE_MAX], double v, int decimals);

/* tmp as printed by printf in any locale, with every run of bytes outside
 * the C number syntax (the locale's decimal point, possibly several bytes)
 * rewritten to one '.'.  Returns the length written to out (NUL-terminated,
 * cap >= 2); *has_point: there is a '.' or an exponent. */
size_t sd__c_locale_number(const char *tmp, char *out, size_t cap, int *has_point);

/* v as a C float literal's digits: the shortest "%.Ng" (N <= 9) that reads
 * back as the same float ("0.8", for 0.8f), '.' whatever the locale, ".0"
 * added to an integer.  (sd_buf_put_double: the same for doubles, N <= 17.) */
void sd__buf_put_float(sd_buf *b, double v);

/* sd_buf_putn where the text fits the room already: inline, so that a
 * constant n copies without a call (the generated code is printed a few
 * bytes at a time); sd_buf_putn grows the buffer otherwise. */
static inline void sd__buf_add(sd_buf *b, const char *s, size_t n)
{
    if (n < b->cap - b->len && !b->failed) {
        memcpy(b->data + b->len, s, n);
        b->len += n;
        b->data[b->len] = '\0';
    } else {
        sd_buf_putn(b, s, n);
    }
}

/* a string literal by sd__buf_add */
#define SD__BUF_LIT(b, lit) sd__buf_add((b), "" lit, sizeof(lit) - 1)

/* v in decimal, as "%lld" writes it (sd_buf_printf's integers, without
 * parsing a format: the generated code's names t12, q[3], s2) */
void sd__buf_put_int(sd_buf *b, long long v);

#endif
