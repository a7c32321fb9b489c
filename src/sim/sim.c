/*
 * src/sim/sim.c -- forward dynamics and its integration (symdyn/sim.h).
 *
 * One tape (src/sim/tape.h) evaluates M, C qd, G, D, T, U and the input
 * torques from (t, q, qd, parameters); M qdd = tau - C qd - G - D is solved
 * by Cholesky (M is symmetric positive definite for every physical model,
 * so a failed factorisation is reported as a modelling error, not worked
 * around).  The integrated state is (q, qd, W_tau, W_fric): the works are
 * integrated with the motion so that the energy balance
 * E(t) - E(0) = W_tau + W_fric holds to the integrator's own accuracy.
 */
#include "symdyn/sim.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "sim/tape.h"
#include "sim/values.h"

struct sd_system {
    const sd_dynamics *d;
    sd_ctx *ctx;
    size_t n, np, nin, nout;
    double *params;
    sd__tape *tape, *etape; /* etape: T and U only, evaluated when asked for */
    double *in, *out; /* in: t, q, qd, params; out: M, V, G, D, T, U, tau */
    double *L, *rhs;  /* Cholesky factor and right-hand side */
};

#define OUT_M(s) ((s)->out)
#define OUT_V(s) ((s)->out + (s)->n * (s)->n)
#define OUT_G(s) (OUT_V(s) + (s)->n)
#define OUT_D(s) (OUT_G(s) + (s)->n)
#define OUT_T(s) (OUT_D(s)[(s)->n])
#define OUT_U(s) (OUT_D(s)[(s)->n + 1])
#define OUT_TAU(s) (OUT_D(s) + (s)->n + 2)

void sd_system_free(sd_system *s)
{
    sd_ctx *ctx;
    if (!s)
        return;
    ctx = s->ctx;
    sd__tape_free(s->tape);
    sd__tape_free(s->etape);
    sd__zfree(ctx, s->params, s->np, sizeof(double));
    sd__zfree(ctx, s->in, s->nin, sizeof(double));
    sd__zfree(ctx, s->out, s->nout, sizeof(double));
    sd__zfree(ctx, s->L, s->n * s->n, sizeof(double));
    sd__zfree(ctx, s->rhs, s->n, sizeof(double));
    sd_ctx_dealloc(ctx, s, sizeof *s);
}

size_t sd_system_n(const sd_system *s)
{
    return s ? s->n : 0;
}

sd_status sd_system_param(const sd_system *s, size_t i, double *out)
{
    if (!s) return SD_EINVAL;
    if (!out) return sd_ctx_error(s->ctx, SD_EINVAL, "sd_system_param: NULL output");
    if (i >= s->np)
        return sd_ctx_error(s->ctx, SD_EINVAL, "sd_system_param: no parameter %zu (the model has %zu)",
                            i, s->np);
    *out = s->params[i];
    return SD_OK;
}

sd_system *sd_system_new(const sd_dynamics *d, const sd_system_opts *opts)
{
    sd_system_opts none;
    sd_system *s;
    sd_ctx *ctx;
    const sd_model *m;
    sd_expr **roots = NULL, **inputs = NULL;
    int *has = NULL;
    size_t n, i, k, nroots = 0;

    s = sd__dyn_object_new(d, sizeof *s);
    if (!s)
        return NULL;
    ctx = d->ctx;
    m = d->model;
    n = d->n;
    /* zeroed options are the defaults */
    if (!opts)
        opts = memset(&none, 0, sizeof none);
    s->d = d;
    s->ctx = ctx;
    s->n = n;
    s->np = sd_model_nparams(m);
    s->nin = 1 + 2 * n + s->np;
    s->nout = n * n + 4 * n + 2;
    s->params = sd__zalloc(ctx, s->np, sizeof(double));
    s->in = sd__zalloc(ctx, s->nin, sizeof(double));
    s->out = sd__zalloc(ctx, s->nout, sizeof(double));
    s->L = sd__zalloc(ctx, n * n, sizeof(double));
    s->rhs = sd__zalloc(ctx, n, sizeof(double));
    has = sd__zalloc(ctx, s->np, sizeof(int));
    roots = sd__zalloc(ctx, s->nout, sizeof *roots);
    inputs = sd__zalloc(ctx, s->nin, sizeof *inputs);
    if (!s->params || !s->in || !s->out || !s->L || !s->rhs || !has || !roots || !inputs)
        goto fail;
    if (sd__param_values(m, opts->nparams, opts->params, 1, s->params, has) != SD_OK)
        goto fail;

    for (i = 0; i < n * n; i++)
        roots[nroots++] = d->M[i];
    for (i = 0; i < n; i++)
        roots[nroots++] = d->V[i];
    for (i = 0; i < n; i++)
        roots[nroots++] = d->G[i];
    for (i = 0; i < n; i++)
        roots[nroots++] = d->D ? d->D[i] : NULL;
    roots[nroots++] = d->T;
    roots[nroots++] = d->U;
    for (k = 0; k < opts->ntau; k++) {
        int c = sd__coord_index(m, opts->tau[k].name);
        sd_expr *e;
        if (c < 0) {
            sd_buf b;
            sd_buf_init(&b, ctx);
            sd__coord_list(&b, m);
            sd_ctx_error(ctx, SD_EINVAL,
                         "torque for '%s': not a coordinate of %s (coordinates: %s)",
                         opts->tau[k].name ? opts->tau[k].name : "", sd_model_name(m),
                         b.data && !b.failed ? b.data : "?");
            sd_buf_free(&b);
            goto fail;
        }
        e = sd__parse_value(ctx, m, "torque", opts->tau[k].name, opts->tau[k].value, 1);
        if (!e)
            goto fail;
        roots[n * n + 3 * n + 2 + (size_t)c] = e;
    }
    nroots = s->nout;
    inputs[0] = sd__time_symbol(ctx);
    for (i = 0; i < n; i++) {
        inputs[1 + i] = d->q[i];
        inputs[1 + n + i] = d->qd[i];
    }
    for (i = 0; i < s->np; i++)
        inputs[1 + 2 * n + i] = sd_model_param(m, i);
    if (!inputs[0])
        goto fail;
    /* The energies are not needed by the integrator: a kinetic energy of a
     * 7-joint arm costs about as much as its mass matrix, so it gets a tape
     * of its own that runs only at output points. */
    s->etape = sd__tape_new(ctx, s->nin, inputs, 2, roots + n * n + 3 * n);
    roots[n * n + 3 * n] = roots[n * n + 3 * n + 1] = NULL;
    s->tape = s->etape ? sd__tape_new(ctx, s->nin, inputs, nroots, roots) : NULL;
    if (!s->tape)
        goto fail;
    for (i = 0; i < s->np; i++)
        s->in[1 + 2 * n + i] = s->params[i];
    sd__zfree(ctx, has, s->np, sizeof(int));
    sd__zfree(ctx, roots, s->nout, sizeof *roots);
    sd__zfree(ctx, inputs, s->nin, sizeof *inputs);
    return s;
fail:
    sd__zfree(ctx, has, s->np, sizeof(int));
    sd__zfree(ctx, roots, s->nout, sizeof *roots);
    sd__zfree(ctx, inputs, s->nin, sizeof *inputs);
    sd_system_free(s);
    return NULL;
}

/* "t = 0.5, q1 = 0.1, q1_dot = 2" for messages (first 8 coordinates). */
static void put_state(sd_buf *b, const sd_system *s, double t, const double *q,
                      const double *qd)
{
    size_t i, n = s->n < 8 ? s->n : 8;
    sd_buf_printf(b, "t = %.12g", t);
    for (i = 0; i < n; i++)
        sd_buf_printf(b, ", %s = %.9g", sd_expr_name(s->d->q[i]), q[i]);
    for (i = 0; i < n; i++)
        sd_buf_printf(b, ", %s = %.9g", sd_expr_name(s->d->qd[i]), qd[i]);
    if (n < s->n)
        sd_buf_puts(b, ", ...");
}

static sd_status state_error(sd_system *s, sd_status st, const char *what, double t,
                             const double *q, const double *qd)
{
    sd_buf b;
    sd_buf_init(&b, s->ctx);
    put_state(&b, s, t, q, qd);
    sd_ctx_error(s->ctx, st, "%s at %s", what, b.data && !b.failed ? b.data : "?");
    sd_buf_free(&b);
    return st;
}

sd_status sd_system_forward(sd_system *s, double t, const double *q, const double *qd,
                            double *qdd, double *tau_out, double *T, double *U)
{
    size_t n, i;
    double *M, *L, *r;
    if (!s || !q || !qd || !qdd)
        return s ? sd_ctx_error(s->ctx, SD_EINVAL, "sd_system_forward: NULL argument")
                 : SD_EINVAL;
    n = s->n;
    s->in[0] = t;
    memcpy(s->in + 1, q, n * sizeof *q);
    memcpy(s->in + 1 + n, qd, n * sizeof *qd);
    sd__tape_eval(s->tape, s->in, s->out);
    if (T || U)
        sd__tape_eval(s->etape, s->in, &OUT_T(s)); /* T, U are adjacent */
    for (i = 0; i < s->nout; i++)
        if (!isfinite(s->out[i]))
            return state_error(s, SD_EOVERFLOW, "non-finite value of the dynamics", t, q, qd);
    M = OUT_M(s);
    L = s->L;
    r = s->rhs;
    {
        double piv = 0;
        size_t bad = sd__cholesky(M, L, n, &piv);
        if (bad) {
            char what[96];
            snprintf(what, sizeof what, "M is not positive definite (pivot %zu is %.3g)", bad,
                     piv);
            return state_error(s, SD_EDOMAIN, what, t, q, qd);
        }
    }
    for (i = 0; i < n; i++)
        r[i] = OUT_TAU(s)[i] - OUT_V(s)[i] - OUT_G(s)[i] - OUT_D(s)[i];
    sd__cholesky_solve(L, r, n);
    for (i = 0; i < n; i++) {
        if (!isfinite(r[i]))
            return state_error(s, SD_EOVERFLOW, "non-finite acceleration", t, q, qd);
        qdd[i] = r[i];
    }
    if (tau_out)
        memcpy(tau_out, OUT_TAU(s), n * sizeof *tau_out);
    if (T)
        *T = OUT_T(s);
    if (U)
        *U = OUT_U(s);
    return SD_OK;
}

sd_status sd_system_initial_state(const sd_system *s, size_t nq, const sd_named_value *q,
                                  size_t nqd, const sd_named_value *qd, double *q0, double *qd0)
{
    const sd_model *m;
    size_t n, k, pass;
    double *vals;
    if (!s || (nq && !q) || (nqd && !qd) || !q0 || !qd0)
        return s ? sd_ctx_error(s->ctx, SD_EINVAL, "sd_system_initial_state: NULL argument")
                 : SD_EINVAL;
    m = s->d->model;
    n = s->n;
    vals = sd__zalloc(s->ctx, 2 * n, sizeof *vals);
    if (!vals)
        return SD_ENOMEM;
    for (pass = 0; pass < 2; pass++) {
        size_t cnt = pass ? nqd : nq;
        const sd_named_value *pv = pass ? qd : q;
        for (k = 0; k < cnt; k++) {
            const char *name = pv[k].name;
            int c = sd__coord_index(m, name);
            size_t off = 0;
            sd_expr *e;
            if (c < 0 && pass && name) { /* q_dot names the velocity of q */
                size_t i;
                for (i = 0; i < n; i++)
                    if (strcmp(sd_expr_name(s->d->qd[i]), name) == 0)
                        c = (int)i;
            }
            if (c < 0) {
                sd_ctx_error(s->ctx, SD_EINVAL, "initial %s: '%s' is not a coordinate of %s",
                             pass ? "velocity" : "coordinate", name ? name : "",
                             sd_model_name(m));
                sd__zfree(s->ctx, vals, 2 * n, sizeof *vals);
                return SD_EINVAL;
            }
            off = pass ? n : 0;
            e = sd__parse_value(s->ctx, m, pass ? "initial velocity" : "initial coordinate",
                                name, pv[k].value, 0);
            if (!e || sd__eval_const(s->ctx, m, e, s->params, name, &vals[off + (size_t)c]) !=
                          SD_OK) {
                sd__zfree(s->ctx, vals, 2 * n, sizeof *vals);
                return sd_ctx_status(s->ctx) != SD_OK ? sd_ctx_status(s->ctx) : SD_EINVAL;
            }
        }
    }
    memcpy(q0, vals, n * sizeof *q0);
    memcpy(qd0, vals + n, n * sizeof *qd0);
    sd__zfree(s->ctx, vals, 2 * n, sizeof *vals);
    return SD_OK;
}

/* ------------------------------------------------------------------------ */
/* Integration                                                               */

/* dy/dt for y = (q, qd, W_tau, W_fric). */
static sd_status rhs(sd_system *s, double t, const double *y, double *dy, double *T,
                     double *U)
{
    size_t n = s->n, i;
    double ptau = 0, pfric = 0;
    sd_status st = sd_system_forward(s, t, y, y + n, dy + n, NULL, T, U);
    if (st != SD_OK)
        return st;
    for (i = 0; i < n; i++) {
        dy[i] = y[n + i];
        ptau += OUT_TAU(s)[i] * y[n + i];
        pfric -= OUT_D(s)[i] * y[n + i];
    }
    dy[2 * n] = ptau;
    dy[2 * n + 1] = pfric;
    return SD_OK;
}

void sd_trajectory_free(sd_trajectory *tr)
{
    sd_ctx *ctx;
    size_t np;
    if (!tr)
        return;
    ctx = tr->ctx;
    np = tr->npoints;
    sd__zfree(ctx, tr->t, np, sizeof(double));
    sd__zfree(ctx, tr->x, np * 2 * tr->n, sizeof(double));
    sd__zfree(ctx, tr->T, np, sizeof(double));
    sd__zfree(ctx, tr->U, np, sizeof(double));
    sd__zfree(ctx, tr->E, np, sizeof(double));
    sd__zfree(ctx, tr->W_tau, np, sizeof(double));
    sd__zfree(ctx, tr->W_fric, np, sizeof(double));
    sd_ctx_dealloc(ctx, tr, sizeof *tr);
}

static sd_status record(sd_system *s, sd_trajectory *tr, size_t k, double t, const double *y)
{
    size_t n = s->n;
    double T = 0, U = 0;
    sd_status st = sd_system_forward(s, t, y, y + n, s->rhs, NULL, &T, &U);
    if (st != SD_OK)
        return st;
    tr->t[k] = t;
    memcpy(tr->x + k * 2 * n, y, 2 * n * sizeof *y);
    tr->T[k] = T;
    tr->U[k] = U;
    tr->E[k] = T + U;
    tr->W_tau[k] = y[2 * n];
    tr->W_fric[k] = y[2 * n + 1];
    return SD_OK;
}

/* Dormand-Prince 5(4) tableau (Hairer, Norsett, Wanner, Solving ODE I). */
static const double DP_C[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
static const double DP_A[7][6] = {
    {0},
    {1.0 / 5},
    {3.0 / 40, 9.0 / 40},
    {44.0 / 45, -56.0 / 15, 32.0 / 9},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
/* 5th-order weights are row 6 of A; E = b5 - b4 for the error estimate. */
/* Dense output (dopri5.f, CONTD5). */
static const double DP_D[7] = {-12715105075.0 / 11282082432.0, 0,
                               87487479700.0 / 32700410799.0, -10690763975.0 / 1880347072.0,
                               701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0,
                               69997945.0 / 29380423.0};
static const double DP_E[7] = {71.0 / 57600,      0, -71.0 / 16695, 71.0 / 1920,
                               -17253.0 / 339200, 22.0 / 525, -1.0 / 40};

/* RK4 with the fixed step h, one step per output point.  w: the scratch of
 * sd_system_simulate, y (the state at t = 0, recorded) at its start. */
static sd_status integrate_rk4(sd_system *s, const sd_sim_opts *o, sd_trajectory *tr,
                               size_t nsteps_out, double *w)
{
    sd_ctx *ctx = s->ctx;
    size_t n = s->n, N = 2 * n + 2, i;
    double *y = w, *tmp = w + 2 * N, *kk[7], t = 0;
    sd_status st = SD_OK;
    size_t k;
    for (i = 0; i < 7; i++)
        kk[i] = w + (3 + i) * N;
    for (k = 1; k <= nsteps_out; k++) {
        double t1 = k == nsteps_out ? o->t_end : (double)k * o->h, h = t1 - t;
        size_t j;
        if ((st = rhs(s, t, y, kk[0], NULL, NULL)) != SD_OK)
            return st;
        for (j = 0; j < N; j++)
            tmp[j] = y[j] + 0.5 * h * kk[0][j];
        if ((st = rhs(s, t + 0.5 * h, tmp, kk[1], NULL, NULL)) != SD_OK)
            return st;
        for (j = 0; j < N; j++)
            tmp[j] = y[j] + 0.5 * h * kk[1][j];
        if ((st = rhs(s, t + 0.5 * h, tmp, kk[2], NULL, NULL)) != SD_OK)
            return st;
        for (j = 0; j < N; j++)
            tmp[j] = y[j] + h * kk[2][j];
        if ((st = rhs(s, t1, tmp, kk[3], NULL, NULL)) != SD_OK)
            return st;
        for (j = 0; j < N; j++)
            y[j] += h / 6 * (kk[0][j] + 2 * kk[1][j] + 2 * kk[2][j] + kk[3][j]);
        t = t1;
        tr->nsteps++;
        if ((st = record(s, tr, k, t, y)) != SD_OK)
            return st;
        if (o->progress && (k & 255) == 0 && o->progress(o->progress_ud, t, o->t_end)) {
            st = sd_ctx_error(ctx, SD_EINVAL, "interrupted at t = %.9g", t);
            return st;
        }
    }
    return SD_OK;
}

/* Dormand-Prince 5(4) with error control and dense output at the output
 * points.  w: the scratch of sd_system_simulate, y (the state at t = 0,
 * recorded) at its start. */
static sd_status integrate_dopri5(sd_system *s, const sd_sim_opts *o, sd_trajectory *tr,
                                  size_t nsteps_out, double *w)
{
    sd_ctx *ctx = s->ctx;
    size_t n = s->n, N = 2 * n + 2, i;
    double *y = w, *yn = w + N, *tmp = w + 2 * N, *kk[7], t = 0;
    sd_status st = SD_OK;
    unsigned long long steps = 0;
    const unsigned long long max_steps = 100000000ull;
    for (i = 0; i < 7; i++)
        kk[i] = w + (3 + i) * N;
    /* Steps are chosen by the error control alone; output points inside
     * an accepted step come from the method's dense output (Hairer's
     * continuous extension of order 4, dopri5.f). */
    double h = fmin(o->h, o->t_end) * 0.1;
    size_t kout = 1;
    while (kout <= nsteps_out) {
        double hs = h, err = 0, fac, tnew;
        int last = 0;
        size_t st_i, j;
        if (hs >= o->t_end - t) {
            hs = o->t_end - t;
            last = 1;
        }
        if (hs < 1e-12 * fmax(o->t_end, fabs(t))) {
            st = state_error(s, SD_EDOMAIN, "step size underflow", t, y, y + n);
            return st;
        }
        if (++steps > max_steps) {
            st = state_error(s, SD_EDOMAIN, "more than 10^8 integration steps", t, y, y + n);
            return st;
        }
        if (steps == 1 && (st = rhs(s, t, y, kk[0], NULL, NULL)) != SD_OK)
            return st;
        for (st_i = 1; st_i < 7; st_i++) {
            for (j = 0; j < N; j++) {
                double v = y[j];
                size_t mm;
                for (mm = 0; mm < st_i; mm++)
                    v += hs * DP_A[st_i][mm] * kk[mm][j];
                (st_i == 6 ? yn : tmp)[j] = v;
            }
            if ((st = rhs(s, t + DP_C[st_i] * hs, st_i == 6 ? yn : tmp, kk[st_i], NULL,
                          NULL)) != SD_OK)
                return st;
        }
        for (j = 0; j < N; j++) {
            double e = 0, sc;
            for (st_i = 0; st_i < 7; st_i++)
                e += DP_E[st_i] * kk[st_i][j];
            e *= hs;
            sc = o->atol + o->rtol * fmax(fabs(y[j]), fabs(yn[j]));
            err += (e / sc) * (e / sc);
        }
        err = sqrt(err / (double)N);
        if (!isfinite(err)) {
            st = state_error(s, SD_EOVERFLOW, "non-finite error estimate", t, y, y + n);
            return st;
        }
        fac = err > 0 ? 0.9 * pow(err, -0.2) : 5;
        fac = fac > 5 ? 5 : fac < 0.2 ? 0.2 : fac;
        if (err > 1) {
            tr->nrejected++;
            h = hs * fac;
            continue;
        }
        tnew = last ? o->t_end : t + hs;
        /* Outputs in (t, tnew]. */
        while (kout <= nsteps_out) {
            double tout = kout == nsteps_out ? o->t_end : (double)kout * o->h;
            double th, th1;
            if (tout > tnew)
                break;
            th = (tout - t) / hs;
            th1 = 1 - th;
            for (j = 0; j < N; j++) {
                double ydiff = yn[j] - y[j], bspl = hs * kk[0][j] - ydiff;
                double r5 = hs * (DP_D[0] * kk[0][j] + DP_D[2] * kk[2][j] +
                                  DP_D[3] * kk[3][j] + DP_D[4] * kk[4][j] +
                                  DP_D[5] * kk[5][j] + DP_D[6] * kk[6][j]);
                tmp[j] = kout == nsteps_out && last
                             ? yn[j]
                             : y[j] + th * (ydiff + th1 * (bspl + th * (ydiff - hs * kk[6][j] -
                                                                     bspl + th1 * r5)));
            }
            if ((st = record(s, tr, kout, tout, tmp)) != SD_OK)
                return st;
            if (o->progress && (kout & 63) == 0 && o->progress(o->progress_ud, tout, o->t_end)) {
                st = sd_ctx_error(ctx, SD_EINVAL, "interrupted at t = %.9g", tout);
                return st;
            }
            kout++;
        }
        memcpy(y, yn, N * sizeof *y);
        memcpy(kk[0], kk[6], N * sizeof *y); /* first same as last */
        t = tnew;
        tr->nsteps++;
        h = hs * fac;
        if (last)
            break;
    }
    return SD_OK;
}

sd_status sd_simulate(sd_system *s, const sd_sim_opts *opts, const double *q0,
                      const double *qd0, sd_trajectory **out)
{
    return sd_system_simulate(s, q0, qd0, opts, out);
}

sd_status sd_system_simulate(sd_system *s, const double *q0, const double *qd0,
                             const sd_sim_opts *opts, sd_trajectory **out)
{
    sd_sim_opts o;
    sd_ctx *ctx;
    sd_trajectory *tr = NULL;
    size_t n, N, np, i, nsteps_out;
    double *w = NULL, *y;
    sd_status st = SD_OK;

    if (out)
        *out = NULL;
    if (!s || !out)
        return s ? sd_ctx_error(s->ctx, SD_EINVAL, "sd_system_simulate: NULL argument") : SD_EINVAL;
    ctx = s->ctx;
    memset(&o, 0, sizeof o);
    if (opts)
        o = *opts;
    if (o.t_end == 0)
        o.t_end = 5;
    if (o.h == 0)
        o.h = 1e-3;
    if (o.rtol == 0)
        o.rtol = 1e-8;
    if (o.atol == 0)
        o.atol = 1e-10;
    if (!(o.t_end > 0) || !isfinite(o.t_end) || !(o.h > 0) || !isfinite(o.h))
        return sd_ctx_error(ctx, SD_EINVAL, "the end time and the step must be positive");
    if (!(o.rtol > 0) || !(o.atol > 0) || o.rtol >= 1)
        return sd_ctx_error(ctx, SD_EINVAL, "rtol and atol must be positive (rtol < 1)");
    if (o.method != SD_SIM_RK4 && o.method != SD_SIM_DOPRI5)
        return sd_ctx_error(ctx, SD_EINVAL, "unknown integration method %d", (int)o.method);
    if (o.t_end / o.h > 1e8)
        return sd_ctx_error(ctx, SD_EINVAL, "%.3g steps of %.3g s: more than 10^8 points",
                            o.t_end / o.h, o.h);
    n = s->n;
    N = 2 * n + 2;
    /* Output times k*h, k = 0 .. nsteps_out, the last one clipped to t_end
     * (a step within 1e-9 h of t_end is not worth a sliver step). */
    nsteps_out = (size_t)ceil(o.t_end / o.h - 1e-9);
    if (nsteps_out == 0)
        nsteps_out = 1;
    np = nsteps_out + 1;

    tr = sd__zalloc(ctx, 1, sizeof *tr);
    if (!tr)
        return SD_ENOMEM;
    tr->ctx = ctx;
    tr->model = s->d->model;
    tr->n = n;
    tr->npoints = np;
    tr->t = sd__zalloc(ctx, np, sizeof(double));
    tr->x = sd__zalloc(ctx, np * 2 * n, sizeof(double));
    tr->T = sd__zalloc(ctx, np, sizeof(double));
    tr->U = sd__zalloc(ctx, np, sizeof(double));
    tr->E = sd__zalloc(ctx, np, sizeof(double));
    tr->W_tau = sd__zalloc(ctx, np, sizeof(double));
    tr->W_fric = sd__zalloc(ctx, np, sizeof(double));
    w = sd__zalloc(ctx, 10 * N, sizeof(double));
    if (!tr->t || !tr->x || !tr->T || !tr->U || !tr->E || !tr->W_tau || !tr->W_fric || !w) {
        st = SD_ENOMEM;
        goto done;
    }
    y = w;
    for (i = 0; i < n; i++) {
        y[i] = q0 ? q0[i] : 0;
        y[n + i] = qd0 ? qd0[i] : 0;
        if (!isfinite(y[i]) || !isfinite(y[n + i])) {
            st = sd_ctx_error(ctx, SD_EINVAL, "the initial state is not finite");
            goto done;
        }
    }
    if ((st = record(s, tr, 0, 0, y)) != SD_OK)
        goto done;

    if (o.method == SD_SIM_RK4)
        st = integrate_rk4(s, &o, tr, nsteps_out, w);
    else
        st = integrate_dopri5(s, &o, tr, nsteps_out, w);
done:
    sd__zfree(ctx, w, 10 * N, sizeof(double));
    if (st != SD_OK) {
        sd_trajectory_free(tr);
        return st;
    }
    *out = tr;
    return SD_OK;
}
