/*
 * src/ident/ident_internal.h -- shared by the files of src/ident only.
 */
#ifndef SYMDYN_IDENT_INTERNAL_H
#define SYMDYN_IDENT_INTERNAL_H

#include "symdyn/ident.h"

#define SD__NBODYPAR 10

sd_expr **sd__ident_vec(sd_ctx *ctx, size_t n);
void sd__ident_vec_free(sd_ctx *ctx, sd_expr **v, size_t n);

/* Symbols and values of an evaluation (q, qd, qdd of every coordinate,
 * then the parameters with a value); syms/vals hold 3n + nparams.
 * Returns the count. */
size_t sd__ident_bind(const sd_model *m, const double *params, const double *q, const double *qd,
                      const double *qdd, sd_expr **syms, double *vals);
/* Columns cols[0..ncols) of Y (cols NULL: all) at one state, n x ncols. */
sd_status sd__ident_eval_cols(const sd_regressor *r, const double *params, const double *q,
                              const double *qd, const double *qdd, size_t ncols,
                              const size_t *cols, double *Y, double *tau0);

/* ---- Dense linear algebra (linalg.c), row-major, plain malloc-free:
 * the caller passes the work arrays described. */

/* Householder QR with column pivoting of the m x n matrix A (overwritten).
 * perm[0..n) receives the column order; returns the rank: the number of
 * steps with |R_kk| > tol |R_00|. */
size_t sd__qr_pivot_rank(double *A, size_t m, size_t n, double tol, size_t *perm);

/* Least squares min |A X - B| by Householder QR (no pivoting), in long
 * double: A m x n (m >= n, full column rank), B m x nrhs; X n x nrhs.
 * Rdiag_inv, when not NULL, receives the n x n inverse of R (for the
 * covariance (A^T A)^-1 = R^-1 R^-T).  A and B are overwritten.
 * Returns 0, or -1 if R has a zero diagonal entry. */
int sd__lsq(double *A, size_t m, size_t n, double *B, size_t nrhs, double *X, double *Rinv);

/* Singular values (descending) of the n x n matrix A (overwritten) by
 * one-sided Jacobi. */
void sd__singular_values(double *A, size_t n, double *sv);

#endif
