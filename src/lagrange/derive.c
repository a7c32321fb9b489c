/*
 * src/lagrange/derive.c -- Euler-Lagrange derivation (sd_model_derive).
 *
 * The energies are never expanded as a whole.  Because T is a quadratic form
 * in the velocities, M is assembled from Jacobians: for each mass
 * m J_i.J_j, for each body also Jw_i^T I Jw_j with Jw the body-frame angular
 * Jacobian; extra kinetic terms are differentiated twice.  Frame rotations
 * and origins are composed one elementary transform at a time as DAGs over
 * the parent's entries; each entry is brought to the trigonometric normal
 * form only while that stays small (FRAME_BOUND terms), so planar chains
 * stay compact and 7-joint arms do not explode.  V = C qd and tau come from
 * the Newton-Euler recursion (rnea.c).
 *
 * Every quantity has several exact forms, and derive() keeps per quantity
 * the one whose generated code has the fewest operations (see "Choosing
 * among equivalent forms" in forms.c): M from the Jacobians, as d tau_acc/d qdd
 * of the Newton-Euler tau with accelerations only, or by the
 * composite-rigid-body recursion; C as 1/2 dV/dqd, by the Christoffel
 * formula of the chosen M (and of the runner-up), or by the recursion of
 * composite.c; G as dU/dq or the Newton-Euler tau of gravity alone; with
 * "simplify" each also in its normal form where the entries are small
 * enough for that to pay.  Measured (ops of the generated M / C / G / tau):
 * PUMA 560 199 / 699 / 41 / 523, Panda 426 / 1893 / 201 / 964, iiwa
 * 324 / 1339 / 132 / 753 (before the recursive forms: PUMA 294 / 978,
 * Panda 1318 / 4582, iiwa 907 / 3315 for M / C).
 *
 * The Newton-Euler forms hold only where masses, centres of mass, inertias,
 * motor data, rotation axes and gravity are constants (ne_applies), the
 * recursive M and C moreover only for rigid bodies on frames whose
 * transform amounts are linear in one coordinate (sd__composite_applies:
 * point masses and extra kinetic terms are not bodies of a tree); where
 * one depends on a coordinate, every quantity comes from the Lagrangian
 * alone: M from the Jacobians, C by Christoffel, V = C qd, G = dU/dq and
 * tau = M qdd + V + G + D (issue 11, item 1).
 */
#include "expr/diag.h"
#include "expr/workform.h"
#include "lagrange/frames.h"
#include "lagrange/rnea.h"
#include "lagrange/frame_pose.h"
#include "lagrange/energy_parts.h"
#include "lagrange/forms.h"
#include "lower/lower.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* Per-entry bound of the normal form while composing frames. */
#define FRAME_BOUND 64
#define SIMPLIFY_SLACK_PCT 25

typedef struct fstate {
    sd_expr *R[9];  /* world rotation, row-major */
    sd_expr *p[3];  /* world origin */
    sd_expr **Jw;   /* n x 3: body-frame angular Jacobian, column j at Jw + 3j */
} fstate;

static sd_expr *nb(sd_ctx *ctx, sd_expr *e, size_t bound)
{
    return e ? sd_expr_normal_bounded(ctx, e, bound) : NULL;
}

/* The normal form of e where it pays (see ENTRY_BOUND). */
static sd_expr *simp(sd_ctx *ctx, sd_expr *e)
{
    sd_expr *r = nb(ctx, e, ENTRY_BOUND);
    size_t se, sr;
    if (!r || r == e) return r;
    se = sd_expr_dag_size(ctx, e);
    sr = sd_expr_dag_size(ctx, r);
    return sr <= se + se * SIMPLIFY_SLACK_PCT / 100 + 4 ? r : e;
}

/* 1 if e depends on a coordinate of m (velocities and accelerations are
 * refused where the model is built). */
static int has_coord(const sd_model *m, const sd_expr *e)
{
    size_t i;
    for (i = 0; i < m->coords.n; i++)
        if (e && sd_expr_has(m->ctx, e, m->coords.v[i].q)) return 1;
    return 0;
}

static int any_coord(const sd_model *m, size_t count, sd_expr *const *v)
{
    size_t k;
    for (k = 0; k < count; k++)
        if (has_coord(m, v[k])) return 1;
    return 0;
}

/* The body-frame angular velocity that a rotation L(q) about an axis that
 * itself moves contributes per unit rate of coordinate j: vee of the
 * antisymmetric part of L^T dL/dq_j (exactly skew where L is a rotation).
 * For a fixed axis u this is u d(angle)/dq_j, the shortcut compose_frame
 * takes otherwise. */
static void moving_axis_rate(sd_ctx *ctx, sd_expr *const L[9], sd_expr *qj, sd_expr *w[3])
{
    static const int rk[3][2] = {{2, 1}, {0, 2}, {1, 0}};
    sd_expr *dL[9], *half = sd_expr_rational(ctx, 1, 2);
    int k, r;
    for (k = 0; k < 9; k++) dL[k] = sd_expr_diff(ctx, L[k], qj);
    for (r = 0; r < 3; r++) {
        int a = rk[r][0], b = rk[r][1], mm;
        sd_expr *t[6];
        for (mm = 0; mm < 3; mm++) {
            t[mm] = sd_expr_mul(ctx, L[mm * 3 + a], dL[mm * 3 + b]);
            t[mm + 3] = sd_expr_neg(ctx, sd_expr_mul(ctx, L[mm * 3 + b], dL[mm * 3 + a]));
        }
        w[r] = sd_expr_mul(ctx, half, sd_expr_add_n(ctx, 6, t));
    }
}

static sd_status compose_frame(const sd_model *m, size_t fi, fstate *fs, const fstate *parent)
{
    sd_ctx *ctx = m->ctx;
    const sd__frame *f = &m->frames.v[fi];
    size_t n = m->coords.n, j, xi;
    int r, k;
    sd_expr *z = sd_expr_int(ctx, 0), *one = sd_expr_int(ctx, 1);
    if (parent) {
        memcpy(fs->R, parent->R, sizeof fs->R);
        memcpy(fs->p, parent->p, sizeof fs->p);
        memcpy(fs->Jw, parent->Jw, 3 * n * sizeof(sd_expr *));
    } else {
        for (k = 0; k < 9; k++) fs->R[k] = k % 4 == 0 ? one : z;
        for (k = 0; k < 3; k++) fs->p[k] = z;
        for (j = 0; j < 3 * n; j++) fs->Jw[j] = z;
    }
    for (xi = 0; xi < f->n; xi++) {
        const sd_xform *x = &f->x[xi];
        if (x->kind >= SD_TRANS_X && x->kind <= SD_TRANS_Z) {
            int ax = (int)x->kind - (int)SD_TRANS_X;
            for (r = 0; r < 3; r++)
                fs->p[r] = sd_expr_add(ctx, fs->p[r], sd_expr_mul(ctx, fs->R[r * 3 + ax], x->amount));
            sd__normal_bounded_n(ctx, 3, fs->p, fs->p, FRAME_BOUND);
        } else {
            sd_expr *L[9], *axis[3], *R2[9];
            int moving = x->kind == SD_ROT_AXIS && any_coord(m, 3, x->axis);
            sd__local_rot(ctx, x, L, axis);
            for (r = 0; r < 3; r++)
                for (k = 0; k < 3; k++) {
                    sd_expr *t[3];
                    int mm;
                    for (mm = 0; mm < 3; mm++) t[mm] = sd_expr_mul(ctx, fs->R[r * 3 + mm], L[mm * 3 + k]);
                    R2[r * 3 + k] = sd_expr_add_n(ctx, 3, t);
                }
            sd__normal_bounded_n(ctx, 9, R2, fs->R, FRAME_BOUND);
            /* Body-frame angular velocity: w' = L^T w + axis * d(angle)/dt. */
            for (j = 0; j < n; j++) {
                sd_expr *w[3], *rate[3], *da = sd_expr_diff(ctx, x->amount, m->coords.v[j].q);
                if (moving) moving_axis_rate(ctx, L, m->coords.v[j].q, rate);
                for (r = 0; r < 3; r++) {
                    sd_expr *t[4];
                    int mm;
                    for (mm = 0; mm < 3; mm++) t[mm] = sd_expr_mul(ctx, L[mm * 3 + r], fs->Jw[3 * j + mm]);
                    t[3] = moving ? rate[r] : sd_expr_mul(ctx, axis[r], da);
                    w[r] = sd_expr_add_n(ctx, 4, t);
                }
                for (r = 0; r < 3; r++) fs->Jw[3 * j + r] = w[r];
            }
            sd__normal_bounded_n(ctx, 3 * n, fs->Jw, fs->Jw, FRAME_BOUND);
        }
        if (sd_ctx_status(ctx) != SD_OK) return sd_ctx_status(ctx);
    }
    return sd_ctx_status(ctx);
}

/* One mass of the model: world position and linear Jacobian, and for a body
 * its frame state and inertia. */
typedef struct mass_item {
    sd_expr *mass;
    sd_expr *pos[3];
    sd_expr **Jv; /* n x 3 */
    const fstate *frame;   /* NULL for a point mass */
    sd_expr *const *inertia;
} mass_item;

/* a^T I b for a symmetric 3x3 I (row-major). */
static sd_expr *quad3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *I, sd_expr *const *b)
{
    sd_expr *t[9];
    int r, c, nt = 0;
    for (r = 0; r < 3; r++)
        for (c = 0; c < 3; c++)
            if (!sd_expr_is_zero(I[r * 3 + c]))
                t[nt++] = sd_expr_mul_n(ctx, 3, (sd_expr *[]){a[r], I[r * 3 + c], b[c]});
    return sd_expr_add_n(ctx, (size_t)nt, t);
}

void sd_dynamics_free(sd_dynamics *d)
{
    sd_ctx *ctx;
    size_t n, nn;
    if (!d) return;
    ctx = d->ctx;
    n = d->n;
    nn = n * n;
    sd__exprs_free(ctx, d->q, n);
    sd__exprs_free(ctx, d->qd, n);
    sd__exprs_free(ctx, d->qdd, n);
    sd__exprs_free(ctx, d->M, nn);
    sd__exprs_free(ctx, d->C, nn);
    sd__exprs_free(ctx, d->G, n);
    sd__exprs_free(ctx, d->D, n);
    sd__exprs_free(ctx, d->V, n);
    sd__exprs_free(ctx, d->tau, n);
    sd__exprs_free(ctx, d->M_compact, nn);
    sd__exprs_free(ctx, d->C_compact, nn);
    sd__exprs_free(ctx, d->G_compact, n);
    sd__exprs_free(ctx, d->D_compact, n);
    sd__exprs_free(ctx, d->tau_compact, n);
    sd_ctx_dealloc(ctx, d, sizeof *d);
}

static sd_status check_model(sd_model *m)
{
    size_t i, j, k;
    if (m->coords.n == 0) return sd_ctx_error(m->ctx, SD_EINVAL, "empty model: no coordinates");
    /* A coordinate declared after a piece could make its symbol a velocity. */
    for (i = 0; i < m->coords.n; i++) {
        sd_expr *qd = m->coords.v[i].qd, *qdd = m->coords.v[i].qdd;
        for (j = 0; j < m->points.n; j++)
            for (k = 0; k < 3; k++)
                if (sd_expr_has(m->ctx, m->points.v[j].pos[k], qd) ||
                    sd_expr_has(m->ctx, m->points.v[j].pos[k], qdd))
                    return sd_ctx_error(m->ctx, SD_EINVAL,
                                        "position of '%.255s' depends on a velocity",
                                        m->points.v[j].name);
        for (j = 0; j < m->frames.n; j++)
            for (k = 0; k < m->frames.v[j].n; k++)
                if (sd_expr_has(m->ctx, m->frames.v[j].x[k].amount, qd) ||
                    sd_expr_has(m->ctx, m->frames.v[j].x[k].amount, qdd))
                    return sd_ctx_error(m->ctx, SD_EINVAL,
                                        "frame '%.255s' depends on a velocity",
                                        m->frames.v[j].name);
    }
    return SD_OK;
}

/* 1 if the Newton-Euler recursion (rnea.c) gives this model's equations.
 * It treats masses, centres of mass, inertias, point masses, rotor
 * inertias, gear ratios, rotation axes and gravity as constants of the
 * motion: where one depends on a coordinate its time derivative (dm/dt,
 * dc/dt, ...) is missing from the recursion, and the equations would be
 * wrong.  Those models get the Euler-Lagrange forms only. */
static int ne_applies(const sd_model *m)
{
    size_t i, k;
    if (any_coord(m, 3, m->gravity)) return 0;
    for (i = 0; i < m->points.n; i++)
        if (has_coord(m, m->points.v[i].mass)) return 0;
    for (i = 0; i < m->bodies.n; i++) {
        const sd__body *b = &m->bodies.v[i];
        if (has_coord(m, b->mass) || any_coord(m, 3, b->com) || any_coord(m, 9, b->inertia))
            return 0;
    }
    for (i = 0; i < m->motors.n; i++)
        if (has_coord(m, m->motors.v[i].im) || has_coord(m, m->motors.v[i].kr)) return 0;
    for (i = 0; i < m->frames.n; i++)
        for (k = 0; k < m->frames.v[i].n; k++)
            if (m->frames.v[i].x[k].kind == SD_ROT_AXIS &&
                any_coord(m, 3, m->frames.v[i].x[k].axis))
                return 0;
    return 1;
}

/* tau = M qdd + V + G from the chosen M, V and G (D is added by the
 * caller): the Euler-Lagrange equation where Newton-Euler does not apply. */
static sd_status assemble_tau(sd_dynamics *d)
{
    sd_ctx *ctx = d->ctx;
    size_t n = d->n, i, j;
    sd_expr **t = sd__exprs_new(ctx, n + 2);
    if (!t) return sd_ctx_status(ctx);
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) t[j] = sd_expr_mul(ctx, d->M[i * n + j], d->qdd[j]);
        t[n] = d->V[i];
        t[n + 1] = d->G[i];
        d->tau[i] = sd_expr_add_n(ctx, n + 2, t);
    }
    sd__exprs_free(ctx, t, n + 2);
    return sd_ctx_status(ctx);
}

/* Terms past which an entry is not brought to its compact printing form:
 * compacting needs the full normal form, which for a 7-joint arm's entries
 * has tens of thousands of terms and takes seconds per entry, and a
 * textbook form of such an entry would not be readable anyway.  Those
 * entries print in their plain (shared-DAG) form instead. */
#define COMPACT_BOUND 400

/* Work (see sd__normal_work) allowed for the compact forms: per entry and
 * for all of them together.  The number of terms alone does not bound it:
 * products that cancel stay small while costing the product of their
 * sizes (a planar chain of 10 rigid links took 28 s and 0.8 GB).  An entry
 * whose budget is spent prints in its plain form.  The lecture examples
 * need at most ~2000 per entry.  The total is SD__COMPACT_WORK_TOTAL
 * (energy_parts.h), which the step-by-step listing spends as well. */
#define COMPACT_WORK_ENTRY 200000

static sd_expr *compact_bounded(sd_ctx *ctx, sd_expr *e, size_t nstate, sd_expr *const *state,
                                size_t *budget)
{
    size_t work = *budget < COMPACT_WORK_ENTRY ? *budget : COMPACT_WORK_ENTRY, before = work;
    sd_expr *nf = sd__normal_work(ctx, e, COMPACT_BOUND, &work), *r = nf;
    /* the bounded normal form gives e back both when e is already normal
     * and when it gave up: only a small e is worth compacting then */
    if (nf && !(nf == e && (sd_expr_kind(e) == SD_ADD || sd_expr_kind(e) == SD_MUL) &&
                sd_expr_dag_size(ctx, e) > COMPACT_BOUND))
        r = sd__compact_work(ctx, nf, nstate, state, 0, &work);
    *budget -= before - work;
    return r;
}

/* The forms M, C, G, D, tau, T, U (plain or compact) without 1 - cos^2
 * cancellations (trig_form.c); a NULL vector is skipped. */
static sd_status sound_forms(sd_dynamics *d, int compact)
{
    size_t n = d->n, k;
    sd_expr **v[7];
    size_t len[7] = {n * n, n * n, n, n, n, 1, 1};
    sd_status st = SD_OK;
    v[0] = compact ? d->M_compact : d->M;
    v[1] = compact ? d->C_compact : d->C;
    v[2] = compact ? d->G_compact : d->G;
    v[3] = compact ? d->D_compact : d->D;
    v[4] = compact ? d->tau_compact : d->tau;
    v[5] = compact ? &d->T_compact : &d->T;
    v[6] = compact ? &d->U_compact : &d->U;
    for (k = 0; k < 7 && st == SD_OK; k++)
        if (v[k]) st = sd__trig_sound_vec(d->ctx, v[k], len[k]);
    if (st == SD_OK) st = sd__trig_sound_vec(d->ctx, compact ? &d->L_compact : d->V, compact ? 1 : n);
    return st;
}

/* ---- The derivation, stage by stage --------------------------------------
 *
 * One state holds what the stages share; each stage returns SD_OK or an
 * error (with the context's status set, or out of memory that derive_fail
 * reports) and the single cleanup, ds_free, releases the scratch arrays
 * whatever stage stopped. */

/* The kinetic terms are probed one by one (to name the one that is not a
 * quadratic form) up to this many coordinates. */
#define SD__KINETIC_PROBE_MAX 64

typedef struct dstate {
    sd_model *m;
    sd_ctx *ctx;
    sd_dynamics *d;
    size_t n, nn, nf, nitems, nterms_cap;
    int simplify, compact;
    int ne; /* the Newton-Euler forms apply (ne_applies) */
    int rec; /* and the composite recursion (sd__composite_applies) */
    sd_model *lf; /* m on frames along its axes (sd__line_frames), or NULL */
    sd__coords coords; /* the coordinates, for the counts of the forms */
    sd_expr *z, *half;
    fstate *fs;        /* per frame: world rotation, origin, angular Jacobian */
    sd_expr **jwbuf;   /* storage of the frames' Jw */
    mass_item *items;  /* the point masses, then the bodies */
    sd_expr **jvbuf;   /* storage of the items' Jv */
    sd_expr **terms;   /* scratch: the terms of one entry of M */
    sd_expr **dK;      /* dK/dqd_i of the extra kinetic terms */
    sd_expr **altM;    /* the runner-up form of M (choose_mass) */
    sd_expr **rc;      /* the recursive M and C (choose_mass, for choose_coriolis: SD__REC_LEN) */
    sd_expr **nfbuf;   /* whole normal forms of M, C (n x n), G, D, V (n), or [0] NULL */
    sd_expr **MN, **CN, **GN, **DN, **VN; /* into nfbuf */
    sd_expr *K, *T, *U, *Rt;
} dstate;

static sd_status ds_fail(dstate *s)
{
    if (sd_ctx_status(s->ctx) == SD_OK) sd_ctx_error(s->ctx, SD_ENOMEM, "out of memory");
    return sd_ctx_status(s->ctx);
}

/* An error met in mass item k (the points, then the bodies) of the part
 * `in` is reported at the statement that made the item: a mass of 1e308
 * overflows in M or U, far from where it was written. */
static sd_status item_fail(dstate *s, size_t k, const char *in)
{
    const sd_model *m = s->m;
    int body = k >= m->points.n, line = 0, col = 0;
    size_t i = body ? k - m->points.n : k;
    const char *path = sd__model_item_source(m, body ? SD__ITEM_BODY : SD__ITEM_POINT, i, &line, &col);
    if (path) {
        char where[320];
        snprintf(where, sizeof where, "in %s, from %s '%.255s'", in, body ? "body" : "point",
                 body ? m->bodies.v[i].name : m->points.v[i].name);
        sd__error_locate(s->ctx, path, line, col, where);
    }
    return ds_fail(s);
}

/* The dynamics' arrays and the scratch arrays, all at once. */
static sd_status ds_init(dstate *s, sd_model *m, const sd_derive_opts *opts)
{
    sd_ctx *ctx = m->ctx;
    sd_dynamics *d;
    size_t n = m->coords.n, nn = n * n, nf = m->frames.n, i;
    memset(s, 0, sizeof *s);
    s->m = m;
    s->ctx = ctx;
    s->n = n;
    s->nn = nn;
    s->nf = nf;
    s->nitems = m->points.n + m->bodies.n;
    s->simplify = !(opts && opts->simplify == SD_SIMPLIFY_OFF);
    s->compact = opts ? opts->compact : 0;
    s->ne = ne_applies(m);
    s->rec = s->ne && sd__composite_applies(m);
    if (s->rec && (s->lf = sd__line_frames(m)) == NULL && sd_ctx_status(ctx) != SD_OK) return ds_fail(s);
    s->z = sd_expr_int(ctx, 0);
    s->half = sd_expr_rational(ctx, 1, 2);
    if (!s->z || !s->half) return ds_fail(s);
    s->d = d = sd_ctx_alloc(ctx, sizeof *d);
    if (!d) return ds_fail(s);
    memset(d, 0, sizeof *d);
    d->ctx = ctx;
    d->model = m;
    d->n = n;
    d->q = sd__exprs_new(ctx, n), d->qd = sd__exprs_new(ctx, n), d->qdd = sd__exprs_new(ctx, n);
    d->M = sd__exprs_new(ctx, nn), d->C = sd__exprs_new(ctx, nn);
    d->G = sd__exprs_new(ctx, n), d->D = sd__exprs_new(ctx, n), d->V = sd__exprs_new(ctx, n);
    d->tau = sd__exprs_new(ctx, n);
    s->fs = sd_ctx_alloc(ctx, (nf ? nf : 1) * sizeof(fstate));
    s->jwbuf = sd__exprs_new(ctx, (nf ? nf : 1) * 3 * n);
    s->items = sd_ctx_alloc(ctx, (s->nitems ? s->nitems : 1) * sizeof(mass_item));
    s->jvbuf = sd__exprs_new(ctx, (s->nitems ? s->nitems : 1) * 3 * n);
    s->nterms_cap = 2 * s->nitems + 2 * m->motors.n + 4;
    s->terms = sd__exprs_new(ctx, s->nterms_cap);
    s->dK = sd__exprs_new(ctx, n);
    s->altM = sd__exprs_new(ctx, nn);
    s->rc = sd__exprs_new(ctx, SD__REC_LEN(n));
    s->nfbuf = sd__exprs_new(ctx, 2 * nn + 3 * n);
    if (s->nfbuf) {
        s->MN = s->nfbuf, s->CN = s->MN + nn, s->GN = s->CN + nn, s->DN = s->GN + n;
        s->VN = s->DN + n;
    }
    if (!s->altM || !s->rc || !s->nfbuf || !d->q || !d->qd || !d->qdd || !d->M || !d->C || !d->G || !d->D || !d->V ||
        !d->tau || !s->fs || !s->jwbuf || !s->items || !s->jvbuf || !s->terms || !s->dK)
        return ds_fail(s);
    for (i = 0; i < n; i++) {
        d->q[i] = m->coords.v[i].q;
        d->qd[i] = m->coords.v[i].qd;
        d->qdd[i] = m->coords.v[i].qdd;
    }
    return sd__coords_init(ctx, &s->coords, n, d->q) ? ds_fail(s) : SD_OK;
}

/* The one cleanup: the scratch arrays always, the dynamics unless kept. */
static void ds_free(dstate *s, int keep)
{
    sd_ctx *ctx = s->ctx;
    size_t nf = s->nf ? s->nf : 1, ni = s->nitems ? s->nitems : 1;
    if (s->fs) sd_ctx_dealloc(ctx, s->fs, nf * sizeof(fstate));
    sd__exprs_free(ctx, s->jwbuf, nf * 3 * s->n);
    if (s->items) sd_ctx_dealloc(ctx, s->items, ni * sizeof(mass_item));
    sd__exprs_free(ctx, s->jvbuf, ni * 3 * s->n);
    sd__exprs_free(ctx, s->terms, s->nterms_cap);
    sd__exprs_free(ctx, s->dK, s->n);
    sd__exprs_free(ctx, s->altM, s->nn);
    sd__exprs_free(ctx, s->rc, SD__REC_LEN(s->n));
    sd__exprs_free(ctx, s->nfbuf, 2 * s->nn + 3 * s->n);
    sd__line_frames_free(s->lf);
    sd__coords_free(ctx, &s->coords);
    if (!keep) sd_dynamics_free(s->d);
}

/* Frames, parents first (a parent always has a smaller index). */
static sd_status stage_frames(dstate *s)
{
    size_t i;
    for (i = 0; i < s->nf; i++) {
        int p = s->m->frames.v[i].parent;
        s->fs[i].Jw = s->jwbuf + i * 3 * s->n;
        if (compose_frame(s->m, i, &s->fs[i], p >= 0 ? &s->fs[p] : NULL) != SD_OK) return ds_fail(s);
    }
    return SD_OK;
}

/* Masses: world positions and linear Jacobians. */
static sd_status stage_masses(dstate *s)
{
    sd_model *m = s->m;
    sd_ctx *ctx = s->ctx;
    size_t i, j, ni = 0;
    for (i = 0; i < m->points.n; i++, ni++) {
        mass_item *it = &s->items[ni];
        it->mass = m->points.v[i].mass;
        memcpy(it->pos, m->points.v[i].pos, sizeof it->pos);
        it->frame = NULL;
        it->inertia = NULL;
    }
    for (i = 0; i < m->bodies.n; i++, ni++) {
        mass_item *it = &s->items[ni];
        const sd__body *b = &m->bodies.v[i];
        const fstate *f = &s->fs[b->frame];
        int r;
        it->mass = b->mass;
        for (r = 0; r < 3; r++) {
            sd_expr *t[4];
            int c;
            t[0] = f->p[r];
            for (c = 0; c < 3; c++) t[c + 1] = sd_expr_mul(ctx, f->R[r * 3 + c], b->com[c]);
            it->pos[r] = sd_expr_add_n(ctx, 4, t);
        }
        it->frame = f;
        it->inertia = b->inertia;
    }
    /* the bodies' positions at once: they share their frames' origins */
    if (m->bodies.n) {
        size_t nb3 = 3 * m->bodies.n;
        sd_expr **bp = sd__exprs_new(ctx, nb3);
        if (!bp) return ds_fail(s);
        for (i = 0; i < nb3; i++) bp[i] = s->items[m->points.n + i / 3].pos[i % 3];
        if (sd__normal_bounded_n(ctx, nb3, bp, bp, FRAME_BOUND) == SD_OK)
            for (i = 0; i < nb3; i++) s->items[m->points.n + i / 3].pos[i % 3] = bp[i];
        sd__exprs_free(ctx, bp, nb3);
        if (sd_ctx_status(ctx) != SD_OK) return ds_fail(s);
    }
    for (i = 0; i < s->nitems; i++) {
        mass_item *it = &s->items[i];
        int r;
        it->Jv = s->jvbuf + i * 3 * s->n;
        for (j = 0; j < s->n; j++)
            for (r = 0; r < 3; r++) it->Jv[3 * j + r] = sd_expr_diff(ctx, it->pos[r], s->d->q[j]);
    }
    /* all at once: the Jacobians of a chain's masses share their columns */
    if (sd__normal_bounded_n(ctx, s->nitems * 3 * s->n, s->jvbuf, s->jvbuf, FRAME_BOUND) != SD_OK)
        return ds_fail(s);
    return sd_ctx_status(ctx) != SD_OK ? ds_fail(s) : SD_OK;
}

/* The mass matrix from the Jacobians (upper triangle, mirrored) and the
 * Hessian of the extra kinetic terms; then the choice of its form. */
static sd_status stage_mass_matrix(dstate *s)
{
    sd_model *m = s->m;
    sd_ctx *ctx = s->ctx;
    sd_dynamics *d = s->d;
    size_t n = s->n, i, j, k;
    s->K = sd_expr_add_n(ctx, m->kinetic.n, m->kinetic.v);
    for (i = 0; i < n; i++) s->dK[i] = sd_expr_diff(ctx, s->K, d->qd[i]);
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++) {
            size_t nt = 0;
            for (k = 0; k < s->nitems; k++) {
                const mass_item *it = &s->items[k];
                if (!sd_expr_is_zero(it->mass))
                    s->terms[nt++] = sd_expr_mul(ctx, it->mass,
                                                 sd__dot3(ctx, it->Jv + 3 * i, it->Jv + 3 * j));
                if (it->frame)
                    s->terms[nt++] = quad3(ctx, it->frame->Jw + 3 * i, it->inertia,
                                           it->frame->Jw + 3 * j);
                if (sd_ctx_status(ctx) != SD_OK) return item_fail(s, k, "the mass matrix");
            }
            if (i == j)
                for (k = 0; k < m->motors.n; k++)
                    if (m->motors.v[k].coord == i)
                        s->terms[nt++] = sd_expr_mul(ctx, m->motors.v[k].im,
                                                     sd_expr_powi(ctx, m->motors.v[k].kr, 2));
            s->terms[nt++] = sd_expr_diff(ctx, s->dK[i], d->qd[j]);
            d->M[i * n + j] = sd_expr_add_n(ctx, nt, s->terms);
            d->M[j * n + i] = d->M[i * n + j];
        }
    if (sd_ctx_status(ctx) != SD_OK || sd__choose_mass(m, s->lf, d, s->simplify, s->ne, s->rec, s->altM, s->MN, s->rc, &s->coords) != SD_OK)
        return ds_fail(s);
    return SD_OK;
}

/* 1 if K, whose derivatives by the velocities are dK, is a quadratic form
 * in the velocities (K = 1/2 qd^T (d^2 K / dqd^2) qd), 0 if not, -1 on
 * error. */
static int quadratic_form(dstate *s, sd_expr *K, sd_expr *const *dK)
{
    sd_ctx *ctx = s->ctx;
    sd_dynamics *d = s->d;
    sd_expr *qf = s->z;
    size_t i, j;
    for (i = 0; i < s->n; i++)
        for (j = 0; j < s->n; j++)
            qf = sd_expr_add(ctx, qf,
                             sd_expr_mul_n(ctx, 4, (sd_expr *[]){s->half, sd_expr_diff(ctx, dK[i], d->qd[j]),
                                                                 d->qd[i], d->qd[j]}));
    return sd_expr_equal(ctx, qf, K);
}

/* The extra kinetic terms must be quadratic forms in the velocities, or
 * M qdd + C qd would not be their Euler-Lagrange part.  When their sum is
 * not, one of them is not: that one is named at its statement. */
static sd_status stage_check_kinetic(dstate *s)
{
    const sd_model *m = s->m;
    sd_ctx *ctx = s->ctx;
    size_t i, k;
    int eq, line = 0, col = 0;
    if (!m->kinetic.n) return SD_OK;
    eq = quadratic_form(s, s->K, s->dK);
    if (eq < 0) return ds_fail(s);
    if (eq) return SD_OK;
    for (k = 0; k < m->kinetic.n; k++) {
        sd_expr *dk[SD__KINETIC_PROBE_MAX], *t = m->kinetic.v[k];
        const char *path;
        if (s->n > SD__KINETIC_PROBE_MAX) break;
        for (i = 0; i < s->n; i++) dk[i] = sd_expr_diff(ctx, t, s->d->qd[i]);
        eq = quadratic_form(s, t, dk);
        if (eq < 0) return ds_fail(s);
        if (eq) continue;
        path = sd__model_item_source(m, SD__ITEM_KINETIC, k, &line, &col);
        if (path)
            return sd__error_at_path(ctx, SD_EINVAL, path, line, col,
                                     "kinetic term is not a quadratic form in the velocities "
                                     "(M qdd + C qd would not be its Euler-Lagrange part)");
        break;
    }
    return sd_ctx_error(ctx, SD_EINVAL, "kinetic terms must be quadratic forms in the velocities");
}

/* The world velocity v of a mass, its body-frame angular velocity w (a
 * body's), and the terms of its kinetic energy, 1/2 m v.v and
 * 1/2 w^T I w, into t (room for 2); returns how many. */
static size_t item_kinetic(dstate *s, const mass_item *it, sd_expr *v[3], sd_expr *w[3], sd_expr **t)
{
    sd_ctx *ctx = s->ctx;
    size_t nt = 0, j;
    int r;
    for (r = 0; r < 3; r++) {
        sd_expr *e = s->z;
        for (j = 0; j < s->n; j++) e = sd_expr_add(ctx, e, sd_expr_mul(ctx, it->Jv[3 * j + r], s->d->qd[j]));
        v[r] = e;
    }
    if (!sd_expr_is_zero(it->mass))
        t[nt++] = sd_expr_mul_n(ctx, 3, (sd_expr *[]){s->half, it->mass, sd__dot3(ctx, v, v)});
    if (it->frame) {
        for (r = 0; r < 3; r++) {
            sd_expr *e = s->z;
            for (j = 0; j < s->n; j++)
                e = sd_expr_add(ctx, e, sd_expr_mul(ctx, it->frame->Jw[3 * j + r], s->d->qd[j]));
            w[r] = e;
        }
        t[nt++] = sd_expr_mul(ctx, s->half, quad3(ctx, w, it->inertia, w));
    }
    return nt;
}

/* The potential energy of a mass in gravity, -m g.pos. */
static sd_expr *item_potential(dstate *s, const mass_item *it)
{
    return sd_expr_neg(s->ctx, sd_expr_mul(s->ctx, it->mass, sd__dot3(s->ctx, s->m->gravity, it->pos)));
}

/* The kinetic energy of the rotor of motor k, 1/2 I_m k_r^2 qd^2. */
static sd_expr *motor_kinetic(dstate *s, size_t k)
{
    const sd__motor *mo = &s->m->motors.v[k];
    return sd_expr_mul_n(s->ctx, 4, (sd_expr *[]){s->half, mo->im, sd_expr_powi(s->ctx, mo->kr, 2),
                                                   sd_expr_powi(s->ctx, s->d->qd[mo->coord], 2)});
}

/* Kinetic energy from the velocities (for T, L and the residual check). */
static sd_status stage_kinetic_energy(dstate *s)
{
    sd_ctx *ctx = s->ctx;
    size_t nt = 0, cap = 2 * s->nitems + s->m->motors.n + 1, k;
    sd_expr **tt = sd__exprs_new(ctx, cap);
    if (!tt) return ds_fail(s);
    for (k = 0; k < s->nitems; k++) {
        sd_expr *v[3], *w[3];
        nt += item_kinetic(s, &s->items[k], v, w, tt + nt);
        if (sd_ctx_status(ctx) != SD_OK) {
            sd__exprs_free(ctx, tt, cap);
            return item_fail(s, k, "the kinetic energy");
        }
    }
    for (k = 0; k < s->m->motors.n; k++) tt[nt++] = motor_kinetic(s, k);
    tt[nt++] = s->K;
    s->T = sd_expr_add_n(ctx, nt, tt);
    sd__exprs_free(ctx, tt, cap);
    return SD_OK;
}

/* Potential energy and the gravity vector dU/dq; then the choice of G. */
static sd_status stage_gravity(dstate *s)
{
    sd_model *m = s->m;
    sd_ctx *ctx = s->ctx;
    size_t nt = 0, cap = s->nitems + m->potential.n, i, k;
    sd_expr **ut = sd__exprs_new(ctx, cap);
    if (!ut) return ds_fail(s);
    for (k = 0; k < s->nitems; k++) {
        ut[nt++] = item_potential(s, &s->items[k]);
        if (sd_ctx_status(ctx) != SD_OK) {
            sd__exprs_free(ctx, ut, cap);
            return item_fail(s, k, "the potential energy");
        }
    }
    for (k = 0; k < m->potential.n; k++) ut[nt++] = m->potential.v[k];
    s->U = sd_expr_add_n(ctx, nt, ut);
    sd__exprs_free(ctx, ut, cap);
    for (i = 0; i < s->n; i++) s->d->G[i] = sd_expr_diff(ctx, s->U, s->d->q[i]);
    return sd__choose_gravity(m, s->lf, s->d, s->simplify, s->ne, s->GN, &s->coords) != SD_OK ? ds_fail(s) : SD_OK;
}

/* C qd from the Newton-Euler recursion: O(n) nodes where sum_jk
 * Gamma_ijk qd_j qd_k has O(n^3).  Then the Coriolis matrix of the
 * Christoffel symbols of the first kind,
 *     C_ij = sum_k Gamma_ijk qd_k,
 *     Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i),
 * either from that formula or without forming the n^3 symbols: V_i =
 * qd^T Gamma_i qd is a quadratic form whose matrix Gamma_i is symmetric
 * in (j, k), so it determines it, and dV_i/dqd_j = 2 sum_k Gamma_ijk qd_k
 * = 2 C_ij.  Differentiating the shared Newton-Euler DAG (memoised) keeps
 * C a DAG of O(n^2) nodes.  Both are exactly the same C; choose_coriolis
 * keeps the smaller.  The tests compare it with the formula applied to
 * M. */
/* V = C qd of the whole normal form of C (a proxy, forms.h), 0 where there
 * is none. */
static int velocity_proxy(void *arg, sd_expr **pv)
{
    dstate *s = arg;
    size_t n = s->n, i, j;
    sd_expr **t;
    if (!s->CN[0] || !(t = sd__exprs_new(s->ctx, n))) return 0;
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) t[j] = sd_expr_mul(s->ctx, s->CN[i * n + j], s->d->qd[j]);
        pv[i] = sd_expr_add_n(s->ctx, n, t);
    }
    sd__exprs_free(s->ctx, t, n);
    return 1;
}

static sd_status stage_coriolis(dstate *s)
{
    if (sd__choose_coriolis(s->m, s->lf, s->d, s->simplify, s->ne, s->rec, s->half, s->altM, s->CN, s->rc,
                            &s->coords) != SD_OK)
        return ds_fail(s);
    if (!s->simplify) return SD_OK;
    /* V = C qd: made of the normal C, its normal form is the sum of that C's
     * entries times the velocities (forms.c, cands_proxy) */
    if (sd__choose_normal(s->ctx, s->d->V, s->n, velocity_proxy, s, 0, s->VN, &s->coords) != SD_OK) return ds_fail(s);
    return SD_OK;
}

/* Rayleigh dissipation: general terms, viscous and Coulomb friction. */
static sd_status stage_dissipation(dstate *s)
{
    sd_model *m = s->m;
    sd_ctx *ctx = s->ctx;
    size_t i;
    sd_expr *Rt = sd_expr_add_n(ctx, m->dissipation.n, m->dissipation.v);
    for (i = 0; i < s->n; i++) {
        const sd__coord *c = &m->coords.v[i];
        if (c->viscous)
            Rt = sd_expr_add(ctx, Rt, sd_expr_mul_n(ctx, 3, (sd_expr *[]){s->half, c->viscous,
                                                                          sd_expr_powi(ctx, c->qd, 2)}));
        if (c->coulomb)
            Rt = sd_expr_add(ctx, Rt, sd_expr_mul(ctx, c->coulomb,
                                                  sd_expr_func(ctx, SD_FN_ABS, c->qd)));
    }
    for (i = 0; i < s->n; i++) s->d->D[i] = sd_expr_diff(ctx, Rt, s->d->qd[i]);
    s->Rt = Rt;
    if (s->simplify && sd__choose_normal(ctx, s->d->D, s->n, NULL, NULL, 0, s->DN, &s->coords) != SD_OK) return ds_fail(s);
    return SD_OK;
}

/* tau = M qdd + V + G + D of the whole normal forms of the four (a proxy,
 * forms.h), 0 where one has none. */
static int tau_proxy(void *arg, sd_expr **pt)
{
    dstate *s = arg;
    sd_ctx *ctx = s->ctx;
    size_t n = s->n, i, j;
    sd_expr **t;
    if (!s->MN[0] || !s->VN[0] || !s->GN[0] || !s->DN[0] || !(t = sd__exprs_new(ctx, n + 3))) return 0;
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) t[j] = sd_expr_mul(ctx, s->MN[i * n + j], s->d->qdd[j]);
        t[n] = s->VN[i], t[n + 1] = s->GN[i], t[n + 2] = s->DN[i];
        pt[i] = sd_expr_add_n(ctx, n + 3, t);
    }
    sd__exprs_free(ctx, t, n + 3);
    return 1;
}

/* The normal form of tau where it pays, by way of M qdd + V + G + D where
 * all four have whole normal forms (forms.c, cands_proxy); its terms are
 * theirs (the parts have no monomial in common but where a dissipation
 * term is quadratic in the velocities: then fewer). */
static sd_status tau_normal(dstate *s)
{
    size_t n = s->n, terms = 0;
    if (s->MN[0] && s->VN[0] && s->GN[0] && s->DN[0])
        terms = sd__normal_terms(n * n, s->MN) + sd__normal_terms(n, s->VN) + sd__normal_terms(n, s->GN) +
                sd__normal_terms(n, s->DN);
    return sd__choose_normal(s->ctx, s->d->tau, n, tau_proxy, s, terms, NULL, &s->coords);
}

/* 1 if e has no floating-point number (depth: of the walk, bounded like
 * the printers' so that a deep DAG is "not exact" rather than a deep
 * recursion). */
static int exact_expr(const sd_expr *e, int depth)
{
    size_t i;
    if (depth > 64) return 0;
    switch (sd_expr_kind(e)) {
    case SD_REAL: return 0;
    case SD_FUNC: return exact_expr(sd_expr_fn_arg(e), depth + 1);
    case SD_POW: return exact_expr(sd_expr_pow_base(e), depth + 1) && exact_expr(sd_expr_pow_exp(e), depth + 1);
    case SD_MUL:
    case SD_ADD:
        if (sd_expr_kind(sd_expr_coef(e)) == SD_REAL) return 0;
        for (i = 0; i < sd_expr_npairs(e); i++)
            if (sd_expr_kind(sd_expr_pair_num(e, i)) == SD_REAL || !exact_expr(sd_expr_pair_expr(e, i), depth + 1))
                return 0;
        return 1;
    default: return 1;
    }
}

/* T = 1/2 qd^T M qd of the whole normal form of M (a proxy, forms.h: the
 * extra kinetic terms are quadratic forms, stage_check_kinetic), 0 where
 * M has none.  Only where M's normal form is exact: with floating-point
 * coefficients the two expansions round differently (test_check's float
 * models then had a T of other last bits). */
static int kinetic_proxy(void *arg, sd_expr **pT)
{
    dstate *s = arg;
    sd_ctx *ctx = s->ctx;
    size_t n = s->n, i, j;
    sd_expr **t;
    if (!s->MN[0]) return 0;
    for (i = 0; i < n * n; i++)
        if (!exact_expr(s->MN[i], 0)) return 0;
    if (!(t = sd__exprs_new(ctx, n))) return 0;
    for (i = 0; i < n; i++) {
        sd_expr *row = s->z;
        for (j = 0; j < n; j++) row = sd_expr_add(ctx, row, sd_expr_mul(ctx, s->MN[i * n + j], s->d->qd[j]));
        t[i] = sd_expr_mul(ctx, s->d->qd[i], row);
    }
    pT[0] = sd_expr_mul(ctx, s->half, sd_expr_add_n(ctx, n, t));
    sd__exprs_free(ctx, t, n);
    return 1;
}

/* tau by symbolic Newton-Euler: for an n-joint arm a DAG of O(n) nodes
 * instead of M qdd + C qd + G assembled from O(n^2) entries (that only
 * where Newton-Euler does not apply).  Then the energies, the Lagrangian,
 * and the forms without 1 - cos^2 cancellations. */
static sd_status stage_tau_energies(dstate *s)
{
    sd_ctx *ctx = s->ctx;
    sd_dynamics *d = s->d;
    size_t i;
    if (s->ne) {
        if (sd__choose_tau(s->m, s->lf, s->n, s->d->tau, &s->coords) != SD_OK) return ds_fail(s);
    } else if (assemble_tau(d) != SD_OK) {
        return ds_fail(s);
    }
    for (i = 0; i < s->n; i++) d->tau[i] = sd_expr_add(ctx, d->tau[i], d->D[i]);
    if (s->simplify && tau_normal(s) != SD_OK) return ds_fail(s);
    if (s->simplify) {
        if (sd__choose_normal(ctx, &s->T, 1, kinetic_proxy, s, 0, NULL, &s->coords) != SD_OK ||
            sd__choose_normal(ctx, &s->U, 1, NULL, NULL, 0, NULL, &s->coords) != SD_OK)
            return ds_fail(s);
    }
    d->T = s->T;
    d->U = s->U;
    d->L = sd_expr_sub(ctx, s->T, s->U);
    if (s->simplify) d->L = simp(ctx, d->L);
    d->R = s->Rt;
    if (s->simplify && sound_forms(d, 0) != SD_OK) return ds_fail(s);
    return sd_ctx_status(ctx) != SD_OK ? ds_fail(s) : SD_OK;
}

/* The *_compact printing forms, where asked for. */
static sd_status stage_compact(dstate *s)
{
    sd_ctx *ctx = s->ctx;
    sd_dynamics *d = s->d;
    size_t n = s->n, nn = s->nn, i, budget = SD__COMPACT_WORK_TOTAL;
    sd_expr **state;
    if (!s->compact) return SD_OK;
    state = sd__exprs_new(ctx, 2 * n);
    if (!state) return ds_fail(s);
    for (i = 0; i < n; i++) state[i] = d->q[i], state[n + i] = d->qd[i];
    d->M_compact = sd__exprs_new(ctx, nn), d->C_compact = sd__exprs_new(ctx, nn);
    d->G_compact = sd__exprs_new(ctx, n), d->D_compact = sd__exprs_new(ctx, n);
    d->tau_compact = sd__exprs_new(ctx, n);
    if (d->M_compact && d->C_compact && d->G_compact && d->D_compact && d->tau_compact) {
        d->T_compact = compact_bounded(ctx, d->T, 2 * n, state, &budget);
        d->U_compact = compact_bounded(ctx, d->U, 2 * n, state, &budget);
        d->L_compact = compact_bounded(ctx, d->L, 2 * n, state, &budget);
        for (i = 0; i < nn; i++) {
            size_t r = i / n, c = i % n;
            d->M_compact[i] = c < r ? d->M_compact[c * n + r]
                                    : compact_bounded(ctx, d->M[i], 2 * n, state, &budget);
            d->C_compact[i] = compact_bounded(ctx, d->C[i], 2 * n, state, &budget);
        }
        for (i = 0; i < n; i++) {
            d->G_compact[i] = compact_bounded(ctx, d->G[i], 2 * n, state, &budget);
            d->D_compact[i] = compact_bounded(ctx, d->D[i], 2 * n, state, &budget);
            d->tau_compact[i] = compact_bounded(ctx, d->tau[i], 2 * n, state, &budget);
        }
    }
    sd__exprs_free(ctx, state, 2 * n);
    if (sd_ctx_status(ctx) != SD_OK || sound_forms(d, 1) != SD_OK) return ds_fail(s);
    return SD_OK;
}

sd_dynamics *sd_model_derive(sd_model *m, const sd_derive_opts *opts)
{
    static sd_status (*const stages[])(dstate *) = {
        stage_frames, stage_masses, stage_mass_matrix, stage_check_kinetic, stage_kinetic_energy,
        stage_gravity, stage_coriolis, stage_dissipation, stage_tau_energies, stage_compact};
    dstate s;
    sd_status st;
    size_t i;
    if (!m) return NULL;
    if (sd_ctx_status(m->ctx) != SD_OK) return NULL;
    if (check_model(m) != SD_OK) return NULL;
    st = ds_init(&s, m, opts);
    for (i = 0; i < sizeof stages / sizeof stages[0] && st == SD_OK; i++) st = stages[i](&s);
    ds_free(&s, st == SD_OK);
    return st == SD_OK ? s.d : NULL;
}

sd_expr *sd_dynamics_el_residual(const sd_dynamics *d, size_t i)
{
    sd_ctx *ctx;
    sd_expr *dldqd;
    if (!d || i >= d->n) {
        if (d) sd_ctx_error(d->ctx, SD_EINVAL, "no coordinate %zu", i);
        return NULL;
    }
    ctx = d->ctx;
    dldqd = sd_expr_diff(ctx, d->L, d->qd[i]);
    return sd_expr_add(ctx, sd_expr_sub(ctx, sd_expr_dt(ctx, dldqd), sd_expr_diff(ctx, d->L, d->q[i])),
                       d->D[i]);
}

/* See lagrange/frame_pose.h. */
size_t sd__model_nframes(const sd_model *m) { return m ? m->frames.n : 0; }

sd_status sd__model_frame_poses(const sd_model *m, sd_expr **R, sd_expr **p, sd_expr **Jw)
{
    sd_ctx *ctx = m->ctx;
    size_t nf = m->frames.n, n = m->coords.n, i;
    fstate *fs = sd_ctx_alloc(ctx, (nf ? nf : 1) * sizeof(fstate));
    if (!fs) return sd_ctx_status(ctx);
    for (i = 0; i < nf; i++) {
        int par = m->frames.v[i].parent;
        fs[i].Jw = Jw + i * 3 * n;
        if (compose_frame(m, i, &fs[i], par >= 0 ? &fs[par] : NULL) != SD_OK) break;
        memcpy(R + 9 * i, fs[i].R, sizeof fs[i].R);
        memcpy(p + 3 * i, fs[i].p, sizeof fs[i].p);
    }
    sd_ctx_dealloc(ctx, fs, (nf ? nf : 1) * sizeof(fstate));
    return sd_ctx_status(ctx);
}

/* See lagrange/energy_parts.h. */
sd_expr *sd__compact_form(sd_ctx *ctx, sd_expr *e, size_t nstate, sd_expr *const *state,
                          size_t *budget)
{
    sd_expr *r = e ? compact_bounded(ctx, e, nstate, state, budget) : NULL;
    return r ? sd__trig_sound(ctx, r) : NULL;
}

sd_expr *sd__christoffel_symbol(sd_ctx *ctx, size_t n, sd_expr *const *M, sd_expr *const *q,
                                size_t i, size_t j, size_t k)
{
    sd_expr *t[3];
    t[0] = sd_expr_diff(ctx, M[i * n + j], q[k]);
    t[1] = sd_expr_diff(ctx, M[i * n + k], q[j]);
    t[2] = sd_expr_neg(ctx, sd_expr_diff(ctx, M[j * n + k], q[i]));
    return sd_expr_mul(ctx, sd_expr_rational(ctx, 1, 2), sd_expr_add_n(ctx, 3, t));
}

static int has_inertia(sd_expr *const *I)
{
    int k;
    for (k = 0; k < 9; k++)
        if (!sd_expr_is_zero(I[k])) return 1;
    return 0;
}

void sd__energy_parts_free(const sd_model *m, sd__energy_parts *p)
{
    if (p->v) sd_ctx_dealloc(m->ctx, p->v, (p->n ? p->n : 1) * sizeof *p->v);
    memset(p, 0, sizeof *p);
}

sd_status sd__model_energy_parts(const sd_model *cm, sd__energy_parts *p)
{
    /* composing the frames only adds expressions to the model's context */
    sd_model *m = (sd_model *)cm;
    sd_ctx *ctx = m->ctx;
    dstate s;
    size_t k;
    sd_status st;
    memset(p, 0, sizeof *p);
    if ((st = check_model(m)) != SD_OK) return st;
    st = ds_init(&s, m, NULL);
    if (st == SD_OK) st = stage_frames(&s);
    if (st == SD_OK) st = stage_masses(&s);
    if (st == SD_OK) {
        p->n = s.nitems;
        p->v = sd_ctx_alloc(ctx, (s.nitems ? s.nitems : 1) * sizeof *p->v);
        if (!p->v) st = ds_fail(&s);
    }
    for (k = 0; st == SD_OK && k < s.nitems; k++) {
        const mass_item *it = &s.items[k];
        sd__mass_part *mp = &p->v[k];
        sd_expr *w[3];
        int r;
        memset(mp, 0, sizeof *mp);
        mp->body = it->frame != NULL;
        mp->name = k < m->points.n ? m->points.v[k].name : m->bodies.v[k - m->points.n].name;
        mp->mass = it->mass;
        memcpy(mp->pos, it->pos, sizeof mp->pos);
        sd_expr *t[2];
        mp->T = sd_expr_add_n(ctx, item_kinetic(&s, it, mp->vel, w, t), t);
        mp->U = item_potential(&s, it);
        if (it->frame && has_inertia(it->inertia))
            for (r = 0; r < 3; r++) mp->omega[r] = w[r];
    }
    if (st == SD_OK) {
        p->T_motors = s.z;
        for (k = 0; k < m->motors.n; k++) p->T_motors = sd_expr_add(ctx, p->T_motors, motor_kinetic(&s, k));
        p->T_terms = sd_expr_add_n(ctx, m->kinetic.n, m->kinetic.v);
        p->U_terms = sd_expr_add_n(ctx, m->potential.n, m->potential.v);
        st = sd_ctx_status(ctx);
    }
    ds_free(&s, 0);
    return st;
}
