/*
 * src/ident/regressor.c -- tau = Y(q, qd, qdd) pi + tau0 (sd_model_regressor).
 *
 * Y is written down column by column from the Newton-Euler equations of
 * each body about its frame origin o, which are linear in the body's ten
 * standard parameters (m, m c, I_o): with R, p the frame's world pose, Jv_i
 * = dp/dq_i, w_i its body-frame angular Jacobian column, omega = sum w_j
 * qd_j (body frame), a_o = d/dt sum Jv_j qd_j, ab = R^T (a_o - g) and u_i =
 * R^T Jv_i, the generalized force of the body on coordinate i is (virtual
 * power v_o.F + omega.N_o)
 *
 *     u_i . F_b + w_i . N_o,
 *     F_b = m ab + omegadot x mc + omega x (omega x mc),
 *     N_o = I_o omegadot + omega x I_o omega + mc x ab,
 *
 * so the column of m is u_i.ab, that of mc is u_i x omegadot + omega x
 * (omega x u_i) + ab x w_i, and that of I_o entry (r, c) is the (r, c)
 * coefficient of w_i^T I omegadot + (w_i x omega)^T I omega.  No energy is
 * differentiated with respect to pi and nothing needs the inertial data,
 * so Y holds no inertial parameter at all: the test that Y pi + tau0 equals
 * derive()'s tau (symbolically on the lecture examples, numerically
 * against the oracle on the robots) checks both independently.
 */
#include "ident/ident_internal.h"
#include "lagrange/frame_pose.h"
#include "lagrange/model_internal.h"
#include "lagrange/frames.h" /* sd__dot3, sd__cross3 */

#include <stdio.h>
#include <string.h>

/* Per-entry term bound of the normal form, as derive()'s ENTRY_BOUND. */
#define REG_BOUND 500

static const char *const body_pnames[SD__NBODYPAR] = {"m",   "mx",  "my",  "mz",  "Ixx",
                                                      "Ixy", "Ixz", "Iyy", "Iyz", "Izz"};

sd_expr **sd__ident_vec(sd_ctx *ctx, size_t n)
{
    sd_expr **v = sd_ctx_alloc(ctx, (n ? n : 1) * sizeof *v);
    if (v) memset(v, 0, (n ? n : 1) * sizeof *v);
    return v;
}

void sd__ident_vec_free(sd_ctx *ctx, sd_expr **v, size_t n)
{
    if (v) sd_ctx_dealloc(ctx, v, (n ? n : 1) * sizeof *v);
}

/* The smaller (as a DAG) of e and its bounded normal form. */
static sd_expr *simplify_entry(sd_ctx *ctx, sd_expr *e)
{
    sd_expr *r = e ? sd_expr_normal_bounded(ctx, e, REG_BOUND) : NULL;
    if (!r || r == e) return r;
    return sd_expr_dag_size(ctx, r) <= sd_expr_dag_size(ctx, e) ? r : e;
}

#define dot3 sd__dot3
#define cross3 sd__cross3

/* R^T v for a row-major R. */
static void rt_mul(sd_ctx *ctx, sd_expr *const *R, sd_expr *const *v, sd_expr **out)
{
    int c;
    for (c = 0; c < 3; c++) {
        sd_expr *t[3];
        int r;
        for (r = 0; r < 3; r++) t[r] = sd_expr_mul(ctx, R[r * 3 + c], v[r]);
        out[c] = sd_expr_add_n(ctx, 3, t);
    }
}

/* World velocity Jacobian of a position (n x 3 into Jv) and the
 * acceleration d/dt sum Jv_j qd_j. */
static void lin_kin(sd_ctx *ctx, const sd_model *m, sd_expr *const *pos, sd_expr **Jv,
                    sd_expr **acc)
{
    size_t n = m->coords.n, j;
    int r;
    for (r = 0; r < 3; r++) {
        sd_expr *v = sd_expr_int(ctx, 0);
        for (j = 0; j < n; j++) {
            Jv[3 * j + r] = sd_expr_diff(ctx, pos[r], m->coords.v[j].q);
            v = sd_expr_add(ctx, v, sd_expr_mul(ctx, Jv[3 * j + r], m->coords.v[j].qd));
        }
        acc[r] = sd_expr_dt(ctx, v);
    }
}

/* The columns of one body into Y (columns col..col+10). */
static void body_columns(sd_ctx *ctx, const sd_model *m, sd_expr *const *R, sd_expr *const *p,
                         sd_expr *const *Jw, sd_expr **Jv, sd_expr **Y, size_t nstd, size_t col)
{
    size_t n = m->coords.n, i, j;
    sd_expr *acc[3], *ag[3], *ab[3], *om[3], *omd[3];
    int r;
    lin_kin(ctx, m, p, Jv, acc);
    for (r = 0; r < 3; r++) {
        sd_expr *w = sd_expr_int(ctx, 0);
        for (j = 0; j < n; j++) w = sd_expr_add(ctx, w, sd_expr_mul(ctx, Jw[3 * j + r], m->coords.v[j].qd));
        om[r] = w;
        omd[r] = sd_expr_dt(ctx, w);
        ag[r] = sd_expr_sub(ctx, acc[r], m->gravity[r]);
    }
    rt_mul(ctx, R, ag, ab);
    for (i = 0; i < n; i++) {
        sd_expr *u[3], *t1[3], *t2[3], *t3[3], *wxo[3];
        sd_expr *const *w = Jw + 3 * i;
        sd_expr **row = Y + i * nstd + col;
        rt_mul(ctx, R, Jv + 3 * i, u);
        row[0] = dot3(ctx, u, ab);
        cross3(ctx, u, omd, t1);
        cross3(ctx, om, u, t2);
        cross3(ctx, om, t2, t2);
        cross3(ctx, ab, w, t3);
        for (r = 0; r < 3; r++) row[1 + r] = sd_expr_add_n(ctx, 3, (sd_expr *[]){t1[r], t2[r], t3[r]});
        /* w^T I omegadot + (w x omega)^T I omega, I symmetric:
         * entry (a, b) with a < b appears twice. */
        cross3(ctx, w, om, wxo);
        {
            static const int ia[6] = {0, 0, 0, 1, 1, 2}, ib[6] = {0, 1, 2, 1, 2, 2};
            int k;
            for (k = 0; k < 6; k++) {
                int a = ia[k], b = ib[k];
                sd_expr *e = sd_expr_add(ctx, sd_expr_mul(ctx, w[a], omd[b]),
                                         sd_expr_mul(ctx, wxo[a], om[b]));
                if (a != b)
                    e = sd_expr_add_n(ctx, 3, (sd_expr *[]){e, sd_expr_mul(ctx, w[b], omd[a]),
                                                            sd_expr_mul(ctx, wxo[b], om[a])});
                row[4 + k] = e;
            }
        }
    }
}

/* pi of a body: m, m c, I_o by the parallel-axis relation. */
static void body_pi(sd_ctx *ctx, const sd__body *b, sd_expr **pi)
{
    sd_expr *const *c = b->com, *const *I = b->inertia;
    sd_expr *c2 = dot3(ctx, c, c);
    static const int ia[6] = {0, 0, 0, 1, 1, 2}, ib[6] = {0, 1, 2, 1, 2, 2};
    int k;
    pi[0] = b->mass;
    for (k = 0; k < 3; k++) pi[1 + k] = sd_expr_mul(ctx, b->mass, c[k]);
    for (k = 0; k < 6; k++) {
        int a = ia[k], bb = ib[k];
        sd_expr *shift = sd_expr_neg(ctx, sd_expr_mul(ctx, c[a], c[bb]));
        if (a == bb) shift = sd_expr_add(ctx, shift, c2);
        pi[4 + k] = sd_expr_normal(ctx, sd_expr_add(ctx, I[a * 3 + bb], sd_expr_mul(ctx, b->mass, shift)));
    }
}

static int set_name(sd_regressor *r, size_t k, const char *a, const char *b)
{
    size_t len = strlen(a) + strlen(b) + 2;
    char *s = sd_ctx_alloc(r->ctx, len);
    if (!s) return -1;
    snprintf(s, len, "%s_%s", a, b);
    r->names[k] = s;
    r->sym[k] = sd_expr_sym(r->ctx, s);
    return r->sym[k] ? 0 : -1;
}

void sd_regressor_free(sd_regressor *r)
{
    sd_ctx *ctx;
    size_t k;
    if (!r) return;
    ctx = r->ctx;
    if (r->names)
        for (k = 0; k < r->nstd; k++)
            if (r->names[k]) sd_ctx_dealloc(ctx, (void *)r->names[k], strlen(r->names[k]) + 1);
    if (r->names) sd_ctx_dealloc(ctx, (void *)r->names, (r->nstd ? r->nstd : 1) * sizeof *r->names);
    sd__ident_vec_free(ctx, r->sym, r->nstd);
    sd__ident_vec_free(ctx, r->Y, r->n * r->nstd);
    sd__ident_vec_free(ctx, r->pi, r->nstd);
    sd__ident_vec_free(ctx, r->tau0, r->n);
    sd_ctx_dealloc(ctx, r, sizeof *r);
}

/* tau0: the Euler-Lagrange terms of the general energy statements. */
static void general_terms(sd_ctx *ctx, const sd_model *m, sd_expr **tau0)
{
    sd_expr *K = sd_expr_add_n(ctx, m->kinetic.n, m->kinetic.v);
    sd_expr *U = sd_expr_add_n(ctx, m->potential.n, m->potential.v);
    sd_expr *Rd = sd_expr_add_n(ctx, m->dissipation.n, m->dissipation.v);
    size_t i;
    for (i = 0; i < m->coords.n; i++) {
        const sd__coord *c = &m->coords.v[i];
        sd_expr *t[4];
        t[0] = sd_expr_dt(ctx, sd_expr_diff(ctx, K, c->qd));
        t[1] = sd_expr_neg(ctx, sd_expr_diff(ctx, K, c->q));
        t[2] = sd_expr_diff(ctx, U, c->q);
        t[3] = sd_expr_diff(ctx, Rd, c->qd);
        tau0[i] = sd_expr_add_n(ctx, 4, t);
    }
}

sd_regressor *sd_model_regressor(const sd_model *m, const sd_regressor_opts *opts)
{
    sd_ctx *ctx;
    sd_regressor *r;
    size_t n, nf, nstd, i, k, col;
    sd_expr **R = NULL, **P = NULL, **Jw = NULL, **Jv = NULL;
    int simplify = !(opts && opts->no_simplify);
    if (!m) return NULL;
    ctx = m->ctx;
    if (sd_ctx_status(ctx) != SD_OK) return NULL;
    n = m->coords.n;
    if (n == 0) {
        sd_ctx_error(ctx, SD_EINVAL, "empty model: no coordinates");
        return NULL;
    }
    nf = m->frames.n;
    nstd = SD__NBODYPAR * m->bodies.n + m->points.n;
    for (i = 0; i < n; i++) {
        int has_motor = 0;
        for (k = 0; k < m->motors.n; k++) has_motor |= m->motors.v[k].coord == i;
        nstd += (size_t)has_motor + (m->coords.v[i].viscous != NULL) + (m->coords.v[i].coulomb != NULL);
    }
    r = sd_ctx_alloc(ctx, sizeof *r);
    if (!r) return NULL;
    memset(r, 0, sizeof *r);
    r->ctx = ctx;
    r->model = m;
    r->n = n;
    r->nstd = nstd;
    r->names = sd_ctx_alloc(ctx, (nstd ? nstd : 1) * sizeof *r->names);
    if (r->names) memset((void *)r->names, 0, (nstd ? nstd : 1) * sizeof *r->names);
    r->sym = sd__ident_vec(ctx, nstd);
    r->Y = sd__ident_vec(ctx, n * nstd);
    r->pi = sd__ident_vec(ctx, nstd);
    r->tau0 = sd__ident_vec(ctx, n);
    R = sd__ident_vec(ctx, 9 * nf), P = sd__ident_vec(ctx, 3 * nf), Jw = sd__ident_vec(ctx, 3 * n * nf);
    Jv = sd__ident_vec(ctx, 3 * n);
    if (!r->names || !r->sym || !r->Y || !r->pi || !r->tau0 || !R || !P || !Jw || !Jv) goto fail;
    for (k = 0; k < n * nstd; k++) r->Y[k] = sd_expr_int(ctx, 0);
    if (sd__model_frame_poses(m, R, P, Jw) != SD_OK) goto fail;

    col = 0;
    for (k = 0; k < m->bodies.n; k++, col += SD__NBODYPAR) {
        const sd__body *b = &m->bodies.v[k];
        size_t f = (size_t)b->frame, pk;
        body_columns(ctx, m, R + 9 * f, P + 3 * f, Jw + 3 * n * f, Jv, r->Y, nstd, col);
        body_pi(ctx, b, r->pi + col);
        for (pk = 0; pk < SD__NBODYPAR; pk++)
            if (set_name(r, col + pk, body_pnames[pk], b->name)) goto fail;
    }
    for (k = 0; k < m->points.n; k++, col++) {
        const sd__point *pt = &m->points.v[k];
        sd_expr *acc[3], *ag[3];
        int c3;
        lin_kin(ctx, m, pt->pos, Jv, acc);
        for (c3 = 0; c3 < 3; c3++) ag[c3] = sd_expr_sub(ctx, acc[c3], m->gravity[c3]);
        for (i = 0; i < n; i++) r->Y[i * nstd + col] = dot3(ctx, Jv + 3 * i, ag);
        r->pi[col] = pt->mass;
        if (set_name(r, col, "m", pt->name)) goto fail;
    }
    for (i = 0; i < n; i++) {
        const sd__coord *c = &m->coords.v[i];
        sd_expr *ia = NULL;
        for (k = 0; k < m->motors.n; k++)
            if (m->motors.v[k].coord == i) {
                sd_expr *t = sd_expr_mul(ctx, m->motors.v[k].im, sd_expr_powi(ctx, m->motors.v[k].kr, 2));
                ia = ia ? sd_expr_add(ctx, ia, t) : t;
            }
        if (ia) {
            r->Y[i * nstd + col] = c->qdd, r->pi[col] = ia;
            if (set_name(r, col++, "Ia", c->name)) goto fail;
        }
        if (c->viscous) {
            r->Y[i * nstd + col] = c->qd, r->pi[col] = c->viscous;
            if (set_name(r, col++, "Fv", c->name)) goto fail;
        }
        if (c->coulomb) {
            r->Y[i * nstd + col] = sd_expr_func(ctx, SD_FN_SIGN, c->qd), r->pi[col] = c->coulomb;
            if (set_name(r, col++, "Fc", c->name)) goto fail;
        }
    }
    general_terms(ctx, m, r->tau0);
    if (simplify) {
        for (k = 0; k < n * nstd; k++) r->Y[k] = simplify_entry(ctx, r->Y[k]);
        for (i = 0; i < n; i++) r->tau0[i] = simplify_entry(ctx, r->tau0[i]);
    }
    if (sd_ctx_status(ctx) != SD_OK) goto fail;
    sd__ident_vec_free(ctx, R, 9 * nf), sd__ident_vec_free(ctx, P, 3 * nf);
    sd__ident_vec_free(ctx, Jw, 3 * n * nf), sd__ident_vec_free(ctx, Jv, 3 * n);
    return r;
fail:
    if (sd_ctx_status(ctx) == SD_OK) sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    sd__ident_vec_free(ctx, R, 9 * nf), sd__ident_vec_free(ctx, P, 3 * nf);
    sd__ident_vec_free(ctx, Jw, 3 * n * nf), sd__ident_vec_free(ctx, Jv, 3 * n);
    sd_regressor_free(r);
    return NULL;
}

/* The symbols and values of one evaluation: q, qd, qdd, then the model's
 * parameters that have a value. */
size_t sd__ident_bind(const sd_model *m, const double *params, const double *q, const double *qd,
                      const double *qdd, sd_expr **syms, double *vals)
{
    size_t n = sd_model_ncoords(m), np = sd_model_nparams(m), i, k = 0;
    for (i = 0; i < n; i++) {
        syms[k] = sd_model_q(m, i), vals[k++] = q[i];
        syms[k] = sd_model_qd(m, i), vals[k++] = qd[i];
        syms[k] = sd_model_qdd(m, i), vals[k++] = qdd[i];
    }
    for (i = 0; i < np; i++) {
        double v;
        if (params) v = params[i];
        else if (!sd_model_param_default(m, i, &v)) continue;
        syms[k] = sd_model_param(m, i), vals[k++] = v;
    }
    return k;
}

sd_status sd__ident_eval_cols(const sd_regressor *r, const double *params, const double *q,
                              const double *qd, const double *qdd, size_t ncols,
                              const size_t *cols, double *Y, double *tau0)
{
    sd_ctx *ctx = r->ctx;
    const sd_model *m = r->model;
    size_t n = r->n, nb = 3 * n + sd_model_nparams(m), nroots = n * ncols + n, i, j, ns;
    sd_expr **syms = sd__ident_vec(ctx, nb), **roots = sd__ident_vec(ctx, nroots);
    double *vals = sd_ctx_alloc(ctx, nb * sizeof *vals), *out = sd_ctx_alloc(ctx, nroots * sizeof *out);
    sd_status s = SD_ENOMEM;
    if (syms && roots && vals && out) {
        ns = sd__ident_bind(m, params, q, qd, qdd, syms, vals);
        for (i = 0; i < n; i++) {
            for (j = 0; j < ncols; j++) roots[i * ncols + j] = r->Y[i * r->nstd + (cols ? cols[j] : j)];
            roots[n * ncols + i] = r->tau0[i];
        }
        s = sd_expr_eval_n(ctx, nroots, roots, ns, syms, vals, out);
        if (s != SD_OK && sd_ctx_status(ctx) == SD_OK)
            sd_ctx_error(ctx, s, "%s", sd_expr_eval_errmsg(ctx));
        if (s == SD_OK) {
            memcpy(Y, out, n * ncols * sizeof *Y);
            if (tau0) memcpy(tau0, out + n * ncols, n * sizeof *tau0);
        }
    } else if (sd_ctx_status(ctx) == SD_OK) {
        sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    }
    sd__ident_vec_free(ctx, syms, nb), sd__ident_vec_free(ctx, roots, nroots);
    if (vals) sd_ctx_dealloc(ctx, vals, nb * sizeof *vals);
    if (out) sd_ctx_dealloc(ctx, out, nroots * sizeof *out);
    return s;
}

sd_status sd_regressor_eval(const sd_regressor *r, const double *params, const double *q,
                            const double *qd, const double *qdd, double *Y, double *tau0)
{
    if (!r || !q || !qd || !qdd || !Y) {
        if (r) sd_ctx_error(r->ctx, SD_EINVAL, "sd_regressor_eval: NULL argument");
        return SD_EINVAL;
    }
    return sd__ident_eval_cols(r, params, q, qd, qdd, r->nstd, NULL, Y, tau0);
}
