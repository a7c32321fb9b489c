/*
 * src/sim/tape.h -- derived expressions compiled into a straight-line
 * program ("tape") for fast repeated numeric evaluation.
 *
 * sd_expr_eval_n walks the DAG and memoises per call; a simulation
 * evaluates the same roots millions of times, so the DAG is flattened once
 * into slots in topological order and each evaluation is one pass over an
 * array of instructions (no hashing, no allocation).  Internal to symdyn.
 */
#ifndef SD_SIM_TAPE_H
#define SD_SIM_TAPE_H

#include <stddef.h>

#include "symdyn/expr.h"

typedef struct sd__tape sd__tape;

/* Compiles roots[0..nroots) with inputs[i] (symbols) read from in[i].  A
 * symbol that is not an input is SD_EINVAL ("unknown symbol 'x'"); NULL
 * roots evaluate to 0.  NULL on error (message in ctx). */
sd__tape *sd__tape_new(sd_ctx *ctx, size_t ninputs, sd_expr *const *inputs, size_t nroots,
                       sd_expr *const *roots);
/* out[0..nroots) from in[0..ninputs).  Not reentrant (one scratch array). */
void sd__tape_eval(sd__tape *t, const double *in, double *out);
void sd__tape_free(sd__tape *t);
/* Instructions of the tape (for the docs' cost figures). */
size_t sd__tape_size(const sd__tape *t);

#endif
