/*
 * src/ident/linalg.c -- the small dense linear algebra identification
 * needs: rank by pivoted QR, least squares by QR (never the normal
 * equations, whose condition number is the square), singular values for
 * the condition number.  Sizes are tens of columns by thousands of rows.
 */
#include "ident/ident_internal.h"

#include <math.h>
#include <string.h>

size_t sd__qr_pivot_rank(double *A, size_t m, size_t n, double tol, size_t *perm)
{
    size_t k, i, j, steps = m < n ? m : n, rank = 0;
    double r00 = 0;
    for (j = 0; j < n; j++) perm[j] = j;
    for (k = 0; k < steps; k++) {
        /* pivot: the remaining column of largest norm below row k */
        size_t best = k;
        double bestn = -1, alpha, vnorm2 = 0, rkk;
        for (j = k; j < n; j++) {
            double s = 0;
            for (i = k; i < m; i++) s += A[i * n + j] * A[i * n + j];
            if (s > bestn) bestn = s, best = j;
        }
        if (best != k) {
            size_t t = perm[k];
            perm[k] = perm[best], perm[best] = t;
            for (i = 0; i < m; i++) {
                double x = A[i * n + k];
                A[i * n + k] = A[i * n + best], A[i * n + best] = x;
            }
        }
        rkk = sqrt(bestn);
        if (k == 0) r00 = rkk;
        if (!(rkk > tol * r00) || rkk == 0) break;
        rank++;
        /* Householder vector v = x - alpha e1 in column k, rows k.. */
        alpha = A[k * n + k] > 0 ? -rkk : rkk;
        A[k * n + k] -= alpha;
        for (i = k; i < m; i++) vnorm2 += A[i * n + k] * A[i * n + k];
        if (vnorm2 > 0)
            for (j = k + 1; j < n; j++) {
                double s = 0;
                for (i = k; i < m; i++) s += A[i * n + k] * A[i * n + j];
                s = 2 * s / vnorm2;
                for (i = k; i < m; i++) A[i * n + j] -= s * A[i * n + k];
            }
        A[k * n + k] = alpha;
        for (i = k + 1; i < m; i++) A[i * n + k] = 0;
    }
    return rank;
}

int sd__lsq(double *A, size_t m, size_t n, double *B, size_t nrhs, double *X, double *Rinv)
{
    size_t k, i, j, c;
    for (k = 0; k < n; k++) {
        long double norm2 = 0, alpha, vnorm2 = 0;
        for (i = k; i < m; i++) norm2 += (long double)A[i * n + k] * A[i * n + k];
        if (norm2 == 0) return -1;
        alpha = A[k * n + k] > 0 ? -sqrtl(norm2) : sqrtl(norm2);
        {
            /* v in long double would need a copy; A keeps it in double,
             * the products accumulate in long double */
            A[k * n + k] = (double)((long double)A[k * n + k] - alpha);
        }
        for (i = k; i < m; i++) vnorm2 += (long double)A[i * n + k] * A[i * n + k];
        if (vnorm2 > 0) {
            for (j = k + 1; j < n; j++) {
                long double s = 0;
                for (i = k; i < m; i++) s += (long double)A[i * n + k] * A[i * n + j];
                s = 2 * s / vnorm2;
                for (i = k; i < m; i++) A[i * n + j] = (double)(A[i * n + j] - s * A[i * n + k]);
            }
            for (c = 0; c < nrhs; c++) {
                long double s = 0;
                for (i = k; i < m; i++) s += (long double)A[i * n + k] * B[i * nrhs + c];
                s = 2 * s / vnorm2;
                for (i = k; i < m; i++) B[i * nrhs + c] = (double)(B[i * nrhs + c] - s * A[i * n + k]);
            }
        }
        A[k * n + k] = (double)alpha;
    }
    /* back substitution R X = (Q^T B)[0..n) */
    for (c = 0; c < nrhs; c++)
        for (k = n; k-- > 0;) {
            long double s = B[k * nrhs + c];
            for (j = k + 1; j < n; j++) s -= (long double)A[k * n + j] * X[j * nrhs + c];
            X[k * nrhs + c] = (double)(s / A[k * n + k]);
        }
    if (Rinv) {
        /* columns of R^-1: solve R x = e_c */
        memset(Rinv, 0, n * n * sizeof *Rinv);
        for (c = 0; c < n; c++)
            for (k = c + 1; k-- > 0;) {
                long double s = k == c ? 1 : 0;
                for (j = k + 1; j <= c; j++) s -= (long double)A[k * n + j] * Rinv[j * n + c];
                Rinv[k * n + c] = (double)(s / A[k * n + k]);
            }
    }
    return 0;
}

void sd__singular_values(double *A, size_t n, double *sv)
{
    size_t sweep, p, q, i;
    for (sweep = 0; sweep < 60; sweep++) {
        double off = 0;
        for (p = 0; p + 1 < n; p++)
            for (q = p + 1; q < n; q++) {
                double a = 0, b = 0, g = 0, zeta, t, c, s;
                for (i = 0; i < n; i++) {
                    a += A[i * n + p] * A[i * n + p];
                    b += A[i * n + q] * A[i * n + q];
                    g += A[i * n + p] * A[i * n + q];
                }
                if (g == 0 || fabs(g) <= 1e-15 * sqrt(a * b)) continue;
                off += fabs(g) / sqrt(a * b);
                zeta = (b - a) / (2 * g);
                t = (zeta >= 0 ? 1 : -1) / (fabs(zeta) + sqrt(1 + zeta * zeta));
                c = 1 / sqrt(1 + t * t), s = c * t;
                for (i = 0; i < n; i++) {
                    double x = A[i * n + p], y = A[i * n + q];
                    A[i * n + p] = c * x - s * y;
                    A[i * n + q] = s * x + c * y;
                }
            }
        if (off == 0) break;
    }
    for (p = 0; p < n; p++) {
        double s = 0;
        for (i = 0; i < n; i++) s += A[i * n + p] * A[i * n + p];
        sv[p] = sqrt(s);
    }
    for (p = 0; p < n; p++) /* descending */
        for (q = p + 1; q < n; q++)
            if (sv[q] > sv[p]) {
                double t = sv[p];
                sv[p] = sv[q], sv[q] = t;
            }
}
