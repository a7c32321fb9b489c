/*
 * src/lagrange/rnea.c -- a second derivation path: symbolic recursive
 * Newton-Euler over the model's frame tree.
 *
 * The Euler-Lagrange path builds M, C and G as separate matrices; evaluating
 * tau = M qdd + C qd + G from them costs O(n^3) operations for an n-joint arm
 * even after common-subexpression elimination.  Running the recursive
 * Newton-Euler algorithm on expressions instead gives tau (and the bias
 * C qd + G) as DAGs of O(n) size, with the structural zeros and constant
 * folding of a particular robot (alpha = pi/2 makes cos(alpha) exactly 0)
 * applied by the expression builders: this is how symbolic Newton-Euler
 * generators reach a few hundred operations for a 6-joint arm.
 *
 * The recursion works on the elementary transforms of each frame (rotations
 * about an axis, translations along an axis), each treated as a generalised
 * joint whose amount is any expression of the coordinates: its rate is
 * sum_j d(amount)/dq_j qd_j.  Vectors are kept in the coordinates of the
 * current transform's child side.  Forward pass, for a rotation L = rot(u, th)
 * (parent coordinates = L * child coordinates):
 *     w' = L^T w + u th_dot
 *     a_w' = L^T a_w + u th_ddot + (L^T w) x (u th_dot)      (angular accel.)
 *     a' = L^T a                                               (origin accel.)
 * and for a translation by s along u:
 *     a' = a + a_w x (u s) + w x (w x (u s)) + 2 w x (u s_dot) + u s_ddot.
 * Gravity enters as the acceleration -g of the world origin.  A body with
 * mass m, centre of mass c and inertia I about c (frame axes) exerts the
 * wrench  f = m (a + a_w x c + w x (w x c)),  n = I a_w + w x (I w) + c x f
 * about the frame origin.  Backward pass: through a rotation f, n are mapped
 * by L and the transform's coordinates receive (u . n) d(th)/dq_j; through a
 * translation n += (u s) x f and the coordinates receive (u . f) ds/dq_j.
 *
 * Point masses, extra kinetic and potential terms and motors are added from
 * their own definitions (d'Alembert for a point: m (p_ddot - g) . dp/dq_j;
 * Euler-Lagrange for extra kinetic terms), so every model the Lagrangian
 * layer accepts has a Newton-Euler tau that equals M qdd + C qd + G.
 */
#include "lagrange/frames.h"
#include "lagrange/rnea.h"

#include <string.h>

typedef struct rstate {
    sd_expr *w[3], *aw[3], *a[3]; /* angular velocity, angular and linear acceleration */
} rstate;

typedef struct rctx {
    sd_model *m;
    sd_ctx *ctx;
    unsigned parts;
    int moments; /* the first-moment form (sd__rnea_moments) */
    size_t n;
    sd_expr *zero;
} rctx;

/* Rate and second rate of a transform amount: d(th)/dt and d^2(th)/dt^2,
 * restricted to the requested parts of the dynamics. */
static void amount_rates(rctx *r, sd_expr *th, sd_expr **dth, sd_expr **rate, sd_expr **accel)
{
    sd_ctx *ctx = r->ctx;
    const sd_model *m = r->m;
    size_t j, k;
    sd_expr *v = r->zero, *acc = r->zero;
    for (j = 0; j < r->n; j++) dth[j] = sd_expr_diff(ctx, th, m->coords.v[j].q);
    if (r->parts & SD__RNEA_VEL)
        for (j = 0; j < r->n; j++)
            if (!sd_expr_is_zero(dth[j])) v = sd_expr_add(ctx, v, sd_expr_mul(ctx, dth[j], m->coords.v[j].qd));
    if (r->parts & SD__RNEA_ACC)
        for (j = 0; j < r->n; j++)
            if (!sd_expr_is_zero(dth[j]))
                acc = sd_expr_add(ctx, acc, sd_expr_mul(ctx, dth[j], m->coords.v[j].qdd));
    if ((r->parts & SD__RNEA_VEL) && !sd_expr_is_number(v))
        for (k = 0; k < r->n; k++) {
            sd_expr *dv = sd_expr_diff(ctx, v, m->coords.v[k].q);
            if (!sd_expr_is_zero(dv)) acc = sd_expr_add(ctx, acc, sd_expr_mul(ctx, dv, m->coords.v[k].qd));
        }
    *rate = v;
    *accel = acc;
}

/* out = U p, U = [a_w]x + [w]x^2: the acceleration of point p relative to
 * the origin, aw x p + w x (w x p).  U's entries are products of w's
 * components shared (by hash-consing) between every point of a frame: the
 * next joint's origin and the body's first moment. */
static void u_matrix(sd_ctx *ctx, const rstate *s, sd_expr **U)
{
    sd_expr *const *w = s->w, *const *aw = s->aw;
    sd_expr *sq[3];
    int i;
    for (i = 0; i < 3; i++) sq[i] = sd_expr_mul(ctx, w[i], w[i]);
    for (i = 0; i < 3; i++)
        U[4 * i] = sd_expr_neg(ctx, sd_expr_add(ctx, sq[(i + 1) % 3], sq[(i + 2) % 3]));
    for (i = 0; i < 3; i++) {
        int a = (i + 1) % 3, b = (i + 2) % 3; /* [a_w]x: U[a][b] -= aw_i, U[b][a] += aw_i */
        sd_expr *ww = sd_expr_mul(ctx, w[a], w[b]);
        U[3 * a + b] = sd_expr_sub(ctx, ww, aw[i]);
        U[3 * b + a] = sd_expr_add(ctx, ww, aw[i]);
    }
}

static void point_accel(sd_ctx *ctx, const rstate *s, sd_expr *const *p, sd_expr **out)
{
    sd_expr *U[9];
    int i, j;
    u_matrix(ctx, s, U);
    for (i = 0; i < 3; i++) {
        sd_expr *acc = sd_expr_int(ctx, 0);
        for (j = 0; j < 3; j++)
            if (!sd_expr_is_zero(p[j])) acc = sd_expr_add(ctx, acc, sd_expr_mul(ctx, U[3 * i + j], p[j]));
        out[i] = acc;
    }
}

/* Forward pass through one transform. */
static void forward_xform(rctx *r, const sd_xform *x, rstate *s, sd_expr **dth)
{
    sd_ctx *ctx = r->ctx;
    sd_expr *u[3], *rate, *accel, *t[3], *t2[3];
    amount_rates(r, x->amount, dth, &rate, &accel);
    sd__xform_axis(ctx, x, u);
    if (sd__xform_is_rotation(x)) {
        sd_expr *L[9], *axis[3];
        sd__local_rot(ctx, x, L, axis);
        sd__mat3_apply(ctx, L, 1, s->w, s->w);
        sd__mat3_apply(ctx, L, 1, s->aw, s->aw);
        sd__mat3_apply(ctx, L, 1, s->a, s->a);
        if (!sd_expr_is_zero(rate)) {
            sd_expr *ur[3];
            sd__scale3(ctx, rate, u, ur);
            sd__cross3(ctx, s->w, ur, t); /* uses L^T w, before adding u rate */
            sd__add3(ctx, s->aw, t);
            sd__add3(ctx, s->w, ur);
        }
        if (!sd_expr_is_zero(accel)) {
            sd__scale3(ctx, accel, u, t);
            sd__add3(ctx, s->aw, t);
        }
    } else {
        sd_expr *us[3];
        sd__scale3(ctx, x->amount, u, us);
        if (r->moments) {
            point_accel(ctx, s, us, t);
            sd__add3(ctx, s->a, t);
        } else {
            sd__cross3(ctx, s->aw, us, t);
            sd__add3(ctx, s->a, t);
            sd__cross3(ctx, s->w, us, t);
            sd__cross3(ctx, s->w, t, t2);
            sd__add3(ctx, s->a, t2);
        }
        if (!sd_expr_is_zero(rate)) {
            sd_expr *ur[3];
            sd__scale3(ctx, sd_expr_mul(ctx, sd_expr_int(ctx, 2), rate), u, ur);
            sd__cross3(ctx, s->w, ur, t);
            sd__add3(ctx, s->a, t);
        }
        if (!sd_expr_is_zero(accel)) {
            sd__scale3(ctx, accel, u, t);
            sd__add3(ctx, s->a, t);
        }
    }
}

/* Backward pass through one transform: (f, n) from its child side to its
 * parent side, projecting onto the coordinates it depends on. */
static void backward_xform(rctx *r, const sd_xform *x, sd_expr **f, sd_expr **nm, sd_expr **tau)
{
    sd_ctx *ctx = r->ctx;
    sd_expr *u[3], *proj;
    size_t j;
    sd__xform_axis(ctx, x, u);
    proj = sd__xform_is_rotation(x) ? sd__dot3(ctx, u, nm) : sd__dot3(ctx, u, f);
    for (j = 0; j < r->n; j++) {
        sd_expr *d = sd_expr_diff(ctx, x->amount, r->m->coords.v[j].q);
        if (!sd_expr_is_zero(d)) tau[j] = sd_expr_add(ctx, tau[j], sd_expr_mul(ctx, d, proj));
    }
    sd__force_to_parent(ctx, x, f, nm);
}

/* The first-moment form of the body wrench (Khalil & Kleinfinger): a point
 * r of the body accelerates by U r + a, so with h = m c and the second
 * moment about the frame origin Phi = int r r^T dm = tr(I)/2 1 - I + h c^T,
 * f = m a + U h and n = int r x (U r) dm + h x a, whose component i is
 * (U Phi)_ba - (U Phi)_ab for the cyclic (i, a, b): 33 operations on the U
 * the frame computes anyway, where I_O a_w + w x (I_O w) costs 42.  For
 * numeric bodies h and Phi are constants: the centre of mass costs nothing
 * at run time. */
static void body_wrench_moments(rctx *r, const sd__body *b, const rstate *s, sd_expr **f, sd_expr **nm)
{
    sd_ctx *ctx = r->ctx;
    sd_expr *h[3], *Phi[9], *U[9], *t[3], *half_tr;
    int i, j;
    if (b->moments) {
        memcpy(h, b->moments, sizeof h);
        memcpy(Phi, b->moments + 12, sizeof Phi);
    } else {
        sd__scale3(ctx, b->mass, b->com, h);
        half_tr = sd_expr_mul(ctx, sd_expr_rational(ctx, 1, 2),
                              sd_expr_add_n(ctx, 3, (sd_expr *[]){b->inertia[0], b->inertia[4], b->inertia[8]}));
        for (i = 0; i < 3; i++)
            for (j = 0; j < 3; j++) {
                sd_expr *d = sd_expr_sub(ctx, sd_expr_mul(ctx, h[i], b->com[j]), b->inertia[3 * i + j]);
                Phi[3 * i + j] = i == j ? sd_expr_add(ctx, half_tr, d) : d;
            }
    }
    sd__scale3(ctx, b->mass, s->a, t);
    sd__add3(ctx, f, t);
    point_accel(ctx, s, h, t);
    sd__add3(ctx, f, t);
    u_matrix(ctx, s, U);
    for (i = 0; i < 3; i++) {
        int a = (i + 1) % 3, c = (i + 2) % 3;
        for (j = 0; j < 3; j++)
            nm[i] = sd_expr_add(ctx, nm[i], sd_expr_sub(ctx, sd_expr_mul(ctx, U[3 * c + j], Phi[3 * j + a]),
                                                        sd_expr_mul(ctx, U[3 * a + j], Phi[3 * j + c])));
    }
    sd__cross3(ctx, h, s->a, t);
    sd__add3(ctx, nm, t);
}

/* Wrench of a body about its frame origin, in frame coordinates. */
static void body_wrench(rctx *r, const sd__body *b, const rstate *s, sd_expr **f, sd_expr **nm)
{
    sd_ctx *ctx = r->ctx;
    sd_expr *ac[3], *t[3], *t2[3], *Iw[3], *F[3];
    if (r->moments || b->moments) {
        body_wrench_moments(r, b, s, f, nm);
        return;
    }
    memcpy(ac, s->a, sizeof ac);
    sd__cross3(ctx, s->aw, b->com, t);
    sd__add3(ctx, ac, t);
    sd__cross3(ctx, s->w, b->com, t);
    sd__cross3(ctx, s->w, t, t2);
    sd__add3(ctx, ac, t2);
    sd__scale3(ctx, b->mass, ac, F);
    sd__add3(ctx, f, F);
    sd__mat3_apply(ctx, b->inertia, 0, s->aw, t);
    sd__add3(ctx, nm, t);
    sd__mat3_apply(ctx, b->inertia, 0, s->w, Iw);
    sd__cross3(ctx, s->w, Iw, t);
    sd__add3(ctx, nm, t);
    sd__cross3(ctx, b->com, F, t);
    sd__add3(ctx, nm, t);
}

/* Contributions that are not rigid bodies on frames.  dth: scratch of n. */
static void other_terms(rctx *r, sd_expr **tau, sd_expr **dth)
{
    sd_model *m = r->m;
    sd_ctx *ctx = r->ctx;
    size_t i, j, k, n = r->n;
    for (i = 0; i < m->points.n; i++) {
        const sd__point *pt = &m->points.v[i];
        sd_expr *acc[3], *rate;
        for (k = 0; k < 3; k++) {
            amount_rates(r, pt->pos[k], dth, &rate, &acc[k]);
            if ((r->parts & SD__RNEA_STATIC) && m->gravity[k])
                acc[k] = sd_expr_sub(ctx, acc[k], m->gravity[k]);
        }
        for (j = 0; j < n; j++) {
            sd_expr *J[3];
            for (k = 0; k < 3; k++) J[k] = sd_expr_diff(ctx, pt->pos[k], m->coords.v[j].q);
            tau[j] = sd_expr_add(ctx, tau[j], sd_expr_mul(ctx, pt->mass, sd__dot3(ctx, acc, J)));
        }
    }
    if (r->parts & SD__RNEA_STATIC)
        for (i = 0; i < m->potential.n; i++)
            for (j = 0; j < n; j++)
                tau[j] = sd_expr_add(ctx, tau[j], sd_expr_diff(ctx, m->potential.v[i], m->coords.v[j].q));
    if (r->parts & SD__RNEA_ACC)
        for (i = 0; i < m->motors.n; i++) {
            const sd__motor *mo = &m->motors.v[i];
            sd_expr *t = sd_expr_mul_n(ctx, 4, (sd_expr *[]){mo->im, mo->kr, mo->kr,
                                                          m->coords.v[mo->coord].qdd});
            tau[mo->coord] = sd_expr_add(ctx, tau[mo->coord], t);
        }
    if (m->kinetic.n && (r->parts & (SD__RNEA_VEL | SD__RNEA_ACC))) {
        /* Euler-Lagrange of the extra kinetic terms, with the parts not asked
         * for substituted by zero. */
        sd_expr *T = sd_expr_add_n(ctx, m->kinetic.n, m->kinetic.v);
        size_t nz = 0, cap = 2 * n;
        sd_expr **from = sd_ctx_alloc(ctx, cap * sizeof *from);
        sd_expr **to = sd_ctx_alloc(ctx, cap * sizeof *to);
        if (from && to) {
            for (j = 0; j < n; j++) {
                if (!(r->parts & SD__RNEA_VEL)) from[nz] = m->coords.v[j].qd, to[nz++] = r->zero;
                if (!(r->parts & SD__RNEA_ACC)) from[nz] = m->coords.v[j].qdd, to[nz++] = r->zero;
            }
            for (j = 0; j < n; j++) {
                sd_expr *el = sd_expr_sub(ctx, sd_expr_dt(ctx, sd_expr_diff(ctx, T, m->coords.v[j].qd)),
                                          sd_expr_diff(ctx, T, m->coords.v[j].q));
                if (nz) el = sd_expr_subs(ctx, el, nz, from, to);
                tau[j] = sd_expr_add(ctx, tau[j], el);
            }
        }
        sd_ctx_dealloc(ctx, from, cap * sizeof *from);
        sd_ctx_dealloc(ctx, to, cap * sizeof *to);
    }
}

static sd_status rnea_run(sd_model *m, unsigned parts, int moments, sd_expr **tau)
{
    sd_ctx *ctx = m->ctx;
    rctx r;
    size_t nf = m->frames.n, i, j, k;
    rstate *st = NULL;
    sd_expr **fw = NULL, **dth = NULL;
    r.m = m, r.ctx = ctx, r.parts = parts, r.moments = moments, r.n = m->coords.n;
    r.zero = sd_expr_int(ctx, 0);
    if (!r.zero) return sd_ctx_status(ctx);
    for (j = 0; j < r.n; j++) tau[j] = r.zero;
    st = sd_ctx_alloc(ctx, (nf ? nf : 1) * sizeof *st);
    fw = sd_ctx_alloc(ctx, (nf ? nf : 1) * 6 * sizeof *fw);
    dth = sd_ctx_alloc(ctx, (r.n ? r.n : 1) * sizeof *dth);
    if (!st || !fw || !dth) goto done;

    /* Forward pass: parents have smaller indices than their children. */
    for (i = 0; i < nf; i++) {
        const sd__frame *f = &m->frames.v[i];
        rstate *s = &st[i];
        if (f->parent >= 0) {
            *s = st[f->parent];
        } else {
            for (k = 0; k < 3; k++) {
                s->w[k] = s->aw[k] = r.zero;
                s->a[k] = (parts & SD__RNEA_STATIC) && m->gravity[k]
                              ? sd_expr_neg(ctx, m->gravity[k]) : r.zero;
            }
        }
        for (k = 0; k < f->n; k++) forward_xform(&r, &f->x[k], s, dth);
        for (k = 0; k < 6; k++) fw[6 * i + k] = r.zero;
    }
    /* Bodies, then the backward pass from the leaves. */
    for (i = 0; i < m->bodies.n; i++) {
        const sd__body *b = &m->bodies.v[i];
        body_wrench(&r, b, &st[b->frame], fw + 6 * (size_t)b->frame, fw + 6 * (size_t)b->frame + 3);
    }
    for (i = nf; i-- > 0;) {
        const sd__frame *f = &m->frames.v[i];
        sd_expr **fi = fw + 6 * i, **ni = fi + 3;
        for (k = f->n; k-- > 0;) backward_xform(&r, &f->x[k], fi, ni, tau);
        if (f->parent >= 0) {
            sd__add3(ctx, fw + 6 * (size_t)f->parent, fi);
            sd__add3(ctx, fw + 6 * (size_t)f->parent + 3, ni);
        }
    }
    other_terms(&r, tau, dth);
done:
    if (st) sd_ctx_dealloc(ctx, st, (nf ? nf : 1) * sizeof *st);
    if (fw) sd_ctx_dealloc(ctx, fw, (nf ? nf : 1) * 6 * sizeof *fw);
    if (dth) sd_ctx_dealloc(ctx, dth, (r.n ? r.n : 1) * sizeof *dth);
    for (j = 0; j < r.n; j++)
        if (!tau[j]) return sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_ENOMEM;
    return sd_ctx_status(ctx);
}

sd_status sd__rnea_others(sd_model *m, unsigned parts, sd_expr **tau)
{
    rctx r;
    sd_expr **dth;
    r.m = m, r.ctx = m->ctx, r.parts = parts, r.moments = 0, r.n = m->coords.n;
    r.zero = sd_expr_int(m->ctx, 0);
    dth = sd_ctx_alloc(m->ctx, (r.n ? r.n : 1) * sizeof *dth);
    if (!dth || !r.zero)
        return sd_ctx_status(m->ctx) != SD_OK ? sd_ctx_status(m->ctx) : sd_ctx_error(m->ctx, SD_ENOMEM, "out of memory");
    other_terms(&r, tau, dth);
    sd_ctx_dealloc(m->ctx, dth, (r.n ? r.n : 1) * sizeof *dth);
    return sd_ctx_status(m->ctx);
}

sd_status sd__rnea(sd_model *m, unsigned parts, sd_expr **tau) { return rnea_run(m, parts, 0, tau); }

sd_status sd__rnea_moments(sd_model *m, unsigned parts, sd_expr **tau) { return rnea_run(m, parts, 1, tau); }
