/*
 * symdyn/teach.h -- checking a person's hand derivation against the
 * library's (src/teach/).
 *
 * Conventions of this header (the same as the rest of the API):
 *  - Option structs: a zeroed struct (or a NULL pointer) means the defaults;
 *    fields added later keep 0 as "as before".
 *  - Outputs come last in the argument list (the report buffer, then the
 *    summary struct).
 *  - One error channel: a function returns an sd_status; on anything other
 *    than SD_OK the message is in the context (sd_ctx_errmsg), and for an
 *    input error it starts with "path:line:col: error: " (sd_ctx_error_pos
 *    gives the position).  Nothing is printed, nothing aborts.
 *  - NULL and lifetimes: the dynamics must come from sd_model_derive and
 *    stay alive during the call; the text is read, never kept; everything
 *    the call builds lives in the dynamics' context.  NULL text with len 0
 *    is an empty input; a NULL dynamics or report buffer is SD_EINVAL.
 */
#ifndef SYMDYN_TEACH_H
#define SYMDYN_TEACH_H

#include "symdyn/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sd_verify_opts {
    const char *path; /* name of the hand file in messages; NULL: "<hand>" */
} sd_verify_opts;

typedef struct sd_verify_summary {
    size_t checked; /* equations and entries read from the hand text */
    size_t wrong;   /* how many of them differ from the derivation */
} sd_verify_summary;

/*
 * Reads a person's result from text[0..len) and compares it with the
 * derivation d, appending one verdict per equation or entry to `report`.
 *
 * The text holds, in any mix and order (docs/teaching.md has the details):
 *  - lines of the text syntax: `tau[1] = ...`, `M[1,2] = ...`, `C[i,j]`,
 *    `G[i]`, `D[i]`, `V[i]` (= (C qd)_i), `T = `, `U = `, `L = `, with the
 *    model's names (q1_dot, ...), as `symdyn text` prints them;
 *  - LaTeX as people write it: \ddot{q}_1, \dot q_2, \sin q_2,
 *    \sin(\theta_1+\theta_2), \frac{1}{2}, m_2 l^2, implicit products,
 *    \cdot, \left( \right), [ ] as brackets, $$ $$, \[ \], aligned/align
 *    with & and \\, several equations per line, a closing full stop.
 *    An equation of motion is `lhs = rhs` with at most one generalized force
 *    (\tau, u, F, f or Q, when the model has no such name) on either side:
 *    \tau_i (a numeric subscript) makes it the equation of coordinate i;
 *    an unsubscripted force or none at all (`= 0`) makes it the equation of
 *    the coordinate after the previous equation (the first: coordinate 1).
 *    `M_{12} = ...`, `G_1 = ...`, `M(q) = \begin{bmatrix}...\end{bmatrix}`,
 *    `T = `, `U = `, `L = T - U = ...` check entries.  In `A \longrightarrow
 *    B` (also \rightarrow, \Rightarrow, \implies) only B is read.
 *
 * Every entry is compared in the trigonometric normal form (sd_expr_normal);
 * a wrong one gets its missing, extra, wrong-sign and wrong-coefficient
 * terms, each attributed to M, C qd, G or friction.
 *
 * Returns SD_OK when the text was read and compared, whatever the verdict
 * (see *summary, which may be NULL); for text it cannot read SD_EPARSE (or
 * SD_EDOMAIN / SD_EOVERFLOW for \frac{1}{0}, \log 0, 10^{400}) with a
 * message "path:line:col: error: ..." (an unknown name is listed with the
 * model's names); SD_ENOMEM / SD_EBUDGET as always.
 */
SD_API sd_status sd_verify(const sd_dynamics *d, const char *text, size_t len,
                           const sd_verify_opts *opts, sd_buf *report,
                           sd_verify_summary *summary);

/* The largest hand text sd_verify reads. */
#define SD_HAND_MAX_BYTES ((size_t)1 << 20)

/* As sd_verify, with the text read from the file at path ("-": standard
 * input).  Messages name opts->path if given, else path ("<stdin>" for
 * "-").  A file that cannot be read is SD_EIO ("path:1:1: error: cannot
 * read the file: ..."); one over SD_HAND_MAX_BYTES is SD_EINVAL.  A NULL
 * path is SD_EINVAL; d and report as for sd_verify. */
SD_API sd_status sd_verify_file(const sd_dynamics *d, const char *path,
                                const sd_verify_opts *opts,
                                sd_buf *report, sd_verify_summary *summary);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_TEACH_H */
