/*
 * symdyn/emit.h -- listings of derived dynamics: plain text in the syntax of
 * sd_parse and amsmath LaTeX (src/codegen/emit.c, the step-by-step
 * document in src/codegen/steps.c).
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

/* The LaTeX documents' options (sd_emit_latex, sd_emit_latex_steps); NULL
 * or zeroed: the body alone, for \input into the reader's own document. */
typedef struct sd_latex_opts {
    int standalone; /* 1: a whole document for pdflatex (preamble, \begin{document}) */
} sd_latex_opts;

/* `NAME = expr` lines (T, U, L, M[i,j], C[i,j], G[i], D[i], tau[i]) in the
 * syntax of sd_parse, indices from 1. */
SD_API sd_status sd_emit_text(const sd_dynamics *d, sd_buf *out);

/* The Lagrangian, M, C, G (and D) as bmatrix and each equation of motion, in
 * amsmath LaTeX. */
SD_API sd_status sd_emit_latex(const sd_dynamics *d, const sd_latex_opts *opts, sd_buf *out);

/* The derivation step by step, as a lecture derives by hand (src/codegen/
 * steps.c): the coordinates and parameters; per body the position of its
 * centre of mass, its velocity, its angular velocity where it has inertia,
 * T_k and U_k; T, U, L (and the Rayleigh function R); per coordinate
 * dL/dqd_i, d/dt dL/dqd_i, dL/dq_i (dR/dqd_i) and the equation; then M, the
 * nonzero Christoffel symbols c_ijk, C, G and M qdd + C qd + G = tau.
 * Numbered displays, compact forms; an expression too long to read (a
 * spatial arm's) is stated in named quantities instead.  d must come from
 * sd_model_derive with its model still alive (compact forms are used where
 * derived). */
SD_API sd_status sd_emit_latex_steps(const sd_dynamics *d, const sd_latex_opts *opts,
                                     sd_buf *out);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_EMIT_H */
