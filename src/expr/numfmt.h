/*
 * numfmt.h -- locale-independent number formatting for messages, shared by
 * the library's modules (implemented in src/expr/ctx.c).
 *
 * printf's %g/%f/%e follow LC_NUMERIC: a program that calls setlocale would
 * get "1,5" (or a multi-byte decimal point) in symdyn's error messages and
 * warnings.  These helpers always write '.'.
 */
#ifndef SYMDYN_NUMFMT_H
#define SYMDYN_NUMFMT_H

#include <stddef.h>

/* Enough for any double at any precision sd__fmt_double accepts. */
#define SD__FMT_DOUBLE_MAX 64

/* v like "%.*g" with `digits` significant digits (1..17; 6 is %g's default),
 * '.' as the decimal point whatever the locale; "nan", "inf", "-inf" for
 * non-finite values.  out must hold SD__FMT_DOUBLE_MAX bytes.  Returns out,
 * so that it can be an argument of a "%s". */
char *sd__fmt_double(char out[SD__FMT_DOUBLE_MAX], double v, int digits);

/* v as a C float literal's digits: the shortest "%.Ng" (N <= 9) that reads
 * back as the same float ("0.8", for 0.8f), '.' whatever the locale, ".0"
 * added to an integer.  (sd_buf_put_double: the same for doubles, N <= 17.) */
struct sd_buf;
void sd__buf_put_float(struct sd_buf *b, double v);

#endif
