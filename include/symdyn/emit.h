/*
 * symdyn/emit.h -- listings of derived dynamics: plain text in the syntax of
 * sd_parse and amsmath LaTeX (src/codegen/emit.c).
 *
 * Conventions: those of symdyn/expr.h.  Each emitter takes the dynamics
 * first and appends to the sd_buf given last; it returns SD_OK or an error
 * status with the message in the dynamics' context, and on error the
 * buffer's contents are unspecified.  Output is deterministic.  The
 * dynamics (and its model) must stay alive for the call.
 */
#ifndef SYMDYN_EMIT_H
#define SYMDYN_EMIT_H

#include "symdyn/model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* `NAME = expr` lines (T, U, L, M[i,j], C[i,j], G[i], D[i], tau[i]) in the
 * syntax of sd_parse, indices from 1. */
SD_API sd_status sd_emit_text(const sd_dynamics *d, sd_buf *out);

/* The Lagrangian, M, C, G (and D) as bmatrix and each equation of motion, in
 * amsmath LaTeX; standalone != 0 gives a whole document for pdflatex. */
SD_API sd_status sd_emit_latex(const sd_dynamics *d, int standalone, sd_buf *out);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_EMIT_H */
