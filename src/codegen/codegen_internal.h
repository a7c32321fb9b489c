/*
 * src/codegen/codegen_internal.h -- library-internal entry points of the C
 * generator (not part of the public contract).
 */
#ifndef SYMDYN_CODEGEN_INTERNAL_H
#define SYMDYN_CODEGEN_INTERNAL_H

#include "symdyn/codegen.h"

/* sd_codegen_count_ops, allowed to stop early once the result is known to be
 * at least `limit` operations (adds + muls + divs): then *over = 1 and *out
 * holds counts whose adds + muls + divs are >= limit (a lower bound of the
 * real figures).  Otherwise *over = 0 and *out is exactly what
 * sd_codegen_count_ops reports.  limit = SIZE_MAX never stops early. */
sd_status sd__codegen_count_ops_below(sd_ctx *ctx, size_t n, sd_expr *const *roots, int use_float,
                                      size_t limit, sd_op_counts *out, int *over);

#endif
