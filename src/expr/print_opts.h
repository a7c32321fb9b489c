/*
 * src/expr/print_opts.h -- reading an sd_print_opts, for the listings of the
 * layers above (kinematics, ident, control), so that NULL, zeroed and a
 * format no printer knows mean the same everywhere.
 */
#ifndef SYMDYN_EXPR_PRINT_OPTS_H
#define SYMDYN_EXPR_PRINT_OPTS_H

#include "symdyn/expr.h"

/* 1 for SD_FORMAT_LATEX, 0 for SD_FORMAT_TEXT or NULL opts; -1 for any
 * other format, recorded as SD_EINVAL in ctx with `who` in the message. */
int sd__print_latex(sd_ctx *ctx, const sd_print_opts *opts, const char *who);

#endif
