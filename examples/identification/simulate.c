/* examples/identification/simulate.c -- measured data for `symdyn identify`,
 * simulated: an exciting trajectory (per joint a 5-harmonic Fourier series
 * of base frequency 0.1 Hz, Swevers et al. 1997), tau = Y pi from the
 * library's regressor with the model's own parameters, plus Gaussian noise.
 *
 *   cc -Iinclude examples/identification/simulate.c build/libsymdyn.a -lm -o simulate
 *   ./simulate examples/robots/puma560.sdm 2000 0.005 0.05 > puma.csv
 *
 * Arguments: MODEL SAMPLES DT NOISE [SEED]. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "symdyn/symdyn.h"

static unsigned long long rs = 88172645463325252ULL;
static double urand(void)
{
    rs ^= rs << 13, rs ^= rs >> 7, rs ^= rs << 17;
    return (double)(rs >> 11) / 9007199254740992.0;
}
static double gauss(void) { return sqrt(-2 * log(urand() + 1e-300)) * cos(6.283185307179586 * urand()); }

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: simulate MODEL SAMPLES DT NOISE [SEED]\n");
        return 2;
    }
    size_t N = (size_t)atol(argv[2]);
    double dt = atof(argv[3]), noise = atof(argv[4]), wf = 2 * 3.141592653589793 * 0.1;
    if (argc > 5) rs = strtoull(argv[5], NULL, 10) | 1;
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, argv[1]);
    sd_regressor *r = m ? sd_model_regressor(m, NULL) : NULL;
    if (!r) {
        fprintf(stderr, "%s\n", sd_ctx_errmsg(ctx));
        return 1;
    }
    size_t n = r->n, K = r->nstd, np = sd_model_nparams(m), nv = 0;
    double *pi = malloc(K * sizeof *pi), *Y = malloc(n * K * sizeof *Y), *t0 = malloc(n * sizeof *t0);
    double *q = malloc(3 * n * sizeof *q), *qd = q + n, *qdd = q + 2 * n;
    double (*a)[5] = malloc(n * sizeof *a), (*b)[5] = malloc(n * sizeof *b), *q0 = malloc(n * sizeof *q0);
    sd_expr **syms = malloc((np + 1) * sizeof *syms);
    double *vals = malloc((np + 1) * sizeof *vals);
    for (size_t i = 0; i < np; i++)
        if (sd_model_param_default(m, i, &vals[nv])) syms[nv++] = sd_model_param(m, i);
    for (size_t k = 0; k < K; k++)
        if (sd_expr_eval(ctx, r->pi[k], nv, syms, vals, &pi[k]) != SD_OK) {
            fprintf(stderr, "%s: every parameter needs a default\n", argv[1]);
            return 1;
        }
    for (size_t i = 0; i < n; i++) {
        q0[i] = 0.5 * (2 * urand() - 1);
        for (int l = 0; l < 5; l++) a[i][l] = 0.5 * (2 * urand() - 1), b[i][l] = 0.5 * (2 * urand() - 1);
    }
    printf("t");
    for (size_t i = 0; i < n; i++) {
        const char *c = sd_expr_name(sd_model_q(m, i));
        printf(",%s,%s_dot,%s_ddot", c, c, c);
    }
    for (size_t i = 0; i < n; i++) printf(",tau_%s", sd_expr_name(sd_model_q(m, i)));
    printf("\n");
    for (size_t s = 0; s < N; s++) {
        double t = (double)s * dt;
        for (size_t i = 0; i < n; i++) {
            q[i] = q0[i], qd[i] = qdd[i] = 0;
            for (int l = 1; l <= 5; l++) {
                double w = wf * l, sn = sin(w * t), cs = cos(w * t);
                q[i] += a[i][l - 1] / w * sn - b[i][l - 1] / w * cs;
                qd[i] += a[i][l - 1] * cs + b[i][l - 1] * sn;
                qdd[i] += -a[i][l - 1] * w * sn + b[i][l - 1] * w * cs;
            }
        }
        if (sd_regressor_eval(r, NULL, q, qd, qdd, Y, t0) != SD_OK) {
            fprintf(stderr, "%s\n", sd_ctx_errmsg(ctx));
            return 1;
        }
        printf("%.17g", t);
        for (size_t i = 0; i < n; i++) printf(",%.17g,%.17g,%.17g", q[i], qd[i], qdd[i]);
        for (size_t i = 0; i < n; i++) {
            double tau = t0[i];
            for (size_t k = 0; k < K; k++) tau += Y[i * K + k] * pi[k];
            printf(",%.17g", tau + noise * gauss());
        }
        printf("\n");
    }
    free(pi), free(Y), free(t0), free(q), free(a), free(b), free(q0), free(syms), free(vals);
    sd_regressor_free(r);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return 0;
}
