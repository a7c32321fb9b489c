/*
 * symdyn/ident.h -- the linear-in-parameters form of the dynamics, base
 * parameters and identification from measured motion (src/ident).
 *
 * Conventions (as in the rest of the API):
 *  - an option struct that is all zeros (or a NULL pointer to one) means
 *    the documented defaults;
 *  - outputs are the last arguments;
 *  - one error channel: functions return an sd_status or NULL and leave the
 *    message in the model's context (sd_ctx_errmsg); nothing is printed;
 *  - results are owned by the struct that is returned and freed with its
 *    *_free function (NULL allowed); expressions in them belong to the
 *    context and live as long as it does.  A result refers to its model
 *    and regressor, which must outlive it.
 *
 * The standard parameters pi (columns of Y), in this order:
 *  - per rigid body, in model order, 10 parameters about the origin of the
 *    body's frame, in frame axes: m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy,
 *    Iyz, Izz (inertia about the frame origin, I_o = I_c + m (|c|^2 1 - c c^T));
 *  - per point mass its mass;
 *  - per coordinate, where the model has them: the rotor inertia Ia = sum of
 *    Im kr^2 of its motors, the viscous coefficient Fv, the Coulomb
 *    coefficient Fc.
 * Named "<param>_<body>" (m_link2, mx_link2, Izz_link2, ...) and
 * "Ia_<coord>", "Fv_<coord>", "Fc_<coord>".
 *
 *     tau = Y(q, qd, qdd) pi + tau0(q, qd, qdd)
 *
 * with tau0 the Euler-Lagrange terms of the model's general energy terms
 * (`kinetic`, `potential`, `dissipation` statements), which no standard
 * parameter describes; tau0 is 0 for rigid bodies, point masses, motors and
 * friction only.
 */
#ifndef SYMDYN_IDENT_H
#define SYMDYN_IDENT_H

#include "symdyn/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sd_regressor_opts {
    int no_simplify; /* 1: keep the entries as DAGs (default: bounded normal form) */
} sd_regressor_opts;

typedef struct sd_regressor {
    sd_ctx *ctx;
    const sd_model *model;
    size_t n;            /* rows: coordinates */
    size_t nstd;         /* columns: standard parameters */
    const char **names;  /* nstd names (owned) */
    sd_expr **sym;       /* nstd symbols named like the parameters, for printing */
    sd_expr **Y;         /* n x nstd, row-major */
    sd_expr **pi;        /* nstd: pi as expressions of the model's own parameters */
    sd_expr **tau0;      /* n: see above */
} sd_regressor;

/* The regressor of m (coordinates q, velocities qd, accelerations qdd as
 * in sd_model_derive).  NULL on error (message in the context). */
SD_API sd_regressor *sd_model_regressor(const sd_model *m, const sd_regressor_opts *opts);
SD_API void sd_regressor_free(sd_regressor *r);

/* Base parameters beta = K pi: the combinations of the standard parameters
 * the dynamics can see, with tau = Y_b beta + tau0, Y_b the columns
 * cols[0..nbase) of Y.  Method (docs/identification.md): Y evaluated at
 * random states is stacked, columns scaled to unit norm; the rank is that
 * of a Householder QR with column pivoting (|R_kk| > rank_tol |R_11|); the
 * kept columns are chosen greedily in a fixed preference order (link
 * inertias before outer links' masses, as in the textbook groupings); K is
 * the least-squares relation of the other columns to the kept ones,
 * recovered exactly (rational or short decimal numbers, or polynomials of
 * degree <= 2 with rational coefficients in the model's symbolic
 * parameters that Y depends on) and verified at fresh random states and
 * parameter values; an entry that fails the check keeps its numeric value
 * (exact[j] = 0). */
typedef struct sd_base_opts {
    uint64_t seed;   /* random states; 0: a fixed default */
    double rank_tol; /* 0: 1e-8 */
} sd_base_opts;

typedef struct sd_base {
    const sd_regressor *reg;
    size_t nstd, nbase;
    size_t rank;      /* rank of the stacked Y by pivoted QR (equals nbase) */
    size_t *cols;     /* nbase: the standard parameter each beta is named after */
    sd_expr **K;      /* nbase x nstd, row-major */
    int *exact;       /* nbase: 1 if every entry of row j was recovered exactly */
    sd_expr **beta;   /* nbase: K pi over the symbols reg->sym */
    sd_expr **beta_model; /* nbase: K pi over the model's own parameters */
    double *values;   /* nbase: beta at the parameters' defaults (NaN if none) */
} sd_base;

SD_API sd_base *sd_regressor_base(const sd_regressor *r, const sd_base_opts *opts);
SD_API void sd_base_free(sd_base *b);

/* beta_j (j < nbase) = row j of K times pi, appended to buf as plain text
 * (opts->format SD_FORMAT_TEXT, NULL opts) or LaTeX (SD_FORMAT_LATEX: the
 * right side of an align* row, broken into rows of about 60 characters),
 * the standard parameters of equal
 * coefficient grouped as a textbook writes them:
 * Izz_body2 - 0.18645124*(m_body2 + m_body3), the parameter beta_j is
 * named after first, exact decimal coefficients where the rational is one.
 * What `symdyn base` prints.  SD_EINVAL for j out of range. */
SD_API sd_status sd_base_emit_beta(const sd_base *b, size_t j, const sd_print_opts *opts,
                                   sd_buf *buf);

/* Numeric values at one state: Y (n x nstd) or Y_b (n x nbase) and tau0
 * (n; may be NULL).  The model's parameters that Y needs take params[i]
 * (nparams = sd_model_nparams, may be NULL to use the defaults; a
 * parameter Y needs without a value is SD_EINVAL). */
SD_API sd_status sd_regressor_eval(const sd_regressor *r, const double *params, const double *q,
                                   const double *qd, const double *qdd, double *Y,
                                   double *tau0);
SD_API sd_status sd_base_eval(const sd_base *b, const double *params, const double *q,
                              const double *qd, const double *qdd, double *Yb, double *tau0);

/* ------------------------------------------------------------------------ */
/* Measured data                                                             */

/* A table of numbers read from CSV: a header row of names, then rows of
 * numbers (comma separated, optional spaces, '#' comment lines and blank
 * lines skipped, at most SD_CSV_MAX_COLS columns, SD_CSV_MAX_BYTES bytes). */
#define SD_CSV_MAX_COLS 1024
#define SD_CSV_MAX_BYTES ((size_t)256 << 20)
typedef struct sd_table {
    sd_ctx *ctx;
    size_t ncols, nrows;
    char **names;   /* ncols */
    double *v;      /* nrows x ncols, row-major */
    int *line;      /* nrows: the 1-based line each row came from */
    int header_line;
    size_t cap;     /* rows allocated (internal) */
} sd_table;

/* Parses text[0..len).  Errors: "path:line:col: error: ..." (SD_EPARSE;
 * the column is the 1-based character position) for a non-number, a
 * ragged row, an empty file, a duplicate or invalid name, too many
 * columns or bytes. */
SD_API sd_table *sd_table_read(sd_ctx *ctx, const char *path, const char *text, size_t len);
/* As sd_table_read, with the text read from the file at path ("-":
 * standard input); path also names it in messages.  A file that cannot be
 * read is SD_EIO ("path:1:1: error: cannot read the file: ..."), one over
 * SD_CSV_MAX_BYTES SD_EINVAL.  NULL ctx or path: NULL (SD_EINVAL in ctx). */
SD_API sd_table *sd_table_read_file(sd_ctx *ctx, const char *path);
SD_API void sd_table_free(sd_table *t);
/* Column index of `name`, or -1. */
SD_API int sd_table_find(const sd_table *t, const char *name);

/* Weighted least squares of the base parameters from a table with, per
 * coordinate q of the model, columns "q", "q_dot", "q_ddot" and "tau_q"
 * (optionally "t").  With `filter`, only "t", "q" and "tau_q" are needed:
 * velocities and accelerations are central differences of q smoothed by a
 * forward-backward (zero-phase) moving average, and tau is smoothed the
 * same way; the first and last `filter` rows are dropped. */
typedef struct sd_identify_opts {
    const double *weights; /* n: weight of each coordinate's equation; NULL: 1 */
    size_t filter;         /* 0: no filter; else the half width of the smoother */
    double rank_tol;       /* 0: 1e-8 relative to the largest singular value */
} sd_identify_opts;

typedef struct sd_identify_result {
    sd_ctx *ctx;       /* the context it was allocated in (sd_identify_result_free) */
    size_t nbase, nsamples;
    double *beta;      /* nbase; NaN where not identifiable */
    double *sigma;     /* nbase standard deviations; NaN where not identifiable */
    int *identifiable; /* nbase */
    size_t rank;       /* of the weighted stacked Y_b */
    double rel_residual; /* |W (Y_b beta - tau)| / |W tau| */
    double cond;       /* condition number of the weighted stacked Y_b (columns scaled) */
} sd_identify_result;

/* Errors: a column missing ("path:1: error: missing column 'q1_dot'"),
 * fewer samples than base parameters.  Rank deficiency is no error: the
 * result says which beta are not identifiable. */
SD_API sd_identify_result *sd_identify(const sd_base *b, const double *params,
                                       const sd_table *t, const char *path,
                                       const sd_identify_opts *opts);
/* Frees the result (NULL allowed), as every other *_free: by itself, from
 * the context it records.  (It used to take the context too: such a call no
 * longer compiles.) */
SD_API void sd_identify_result_free(sd_identify_result *r);

#ifdef __cplusplus
}
#endif

#endif /* SYMDYN_IDENT_H */
