/*
 * src/lagrange/statics.c -- G from the subtrees' masses and first moments
 * (rnea.h: sd__statics), one more candidate of forms.c's choice of G.
 *
 * At rest (qd = qdd = 0) the Newton-Euler backward pass carries only
 * static forces: the wrench the subtree beyond a transform exerts there is
 * f = m_sub a, n = h_sub x a about the transform's origin, with a = -g in
 * its coordinates, m_sub the subtree's mass and h_sub its first moment
 * about that origin.  So a rotation's coordinates receive u . (h_sub x a)
 * and a translation's u . (m_sub a), and the backward pass carries (m, h)
 * instead of (f, n): through a rotation h' = L h, through a translation
 * h' = h + m (u s), from the leaves.  The full recursion (rnea.c) rotates
 * f and n, 2 vectors a transform, and forms each body's wrench; this
 * rotates h alone, and on numeric bodies a frame's own first moment and
 * every m (u s) of a constant offset are numbers that fold (about 33
 * operations a body on the line frames, where the wrenches cost 74:
 * docs/benchmarks.md "Big trees").  Point masses and potential terms are
 * added as rnea.c adds them (sd__rnea_others).
 */
#include "lagrange/frames.h"
#include "lagrange/rnea.h"

#include <string.h>

/* The gravity term of every transform's child side, forward from the
 * world: a' = L^T a through a rotation, unchanged through a translation.
 * acc[3 * (first[i] + k)] for transform k of frame i, end[3 * i] for
 * frame i's child side (the bodies' and the children's). */
static void gravity_forward(sd_model *m, const size_t *first, sd_expr **acc, sd_expr **end)
{
    sd_ctx *ctx = m->ctx;
    size_t i, k;
    for (i = 0; i < m->frames.n; i++) {
        const sd__frame *f = &m->frames.v[i];
        sd_expr *a[3];
        if (f->parent >= 0) memcpy(a, end + 3 * (size_t)f->parent, sizeof a);
        else
            for (k = 0; k < 3; k++) a[k] = m->gravity[k] ? sd_expr_neg(ctx, m->gravity[k]) : sd_expr_int(ctx, 0);
        for (k = 0; k < f->n; k++) {
            const sd_xform *x = &f->x[k];
            if (sd__xform_is_rotation(x)) {
                sd_expr *L[9], *axis[3];
                sd__local_rot(ctx, x, L, axis);
                sd__mat3_apply(ctx, L, 1, a, a);
            }
            memcpy(acc + 3 * (first[i] + k), a, sizeof a);
        }
        memcpy(end + 3 * i, a, sizeof a);
    }
}

/* Adds the static force of the subtree (mass, h) beyond transform x, whose
 * child side has the gravity term a, to the coordinates of x's amount. */
static void project(sd_model *m, const sd_xform *x, sd_expr *mass, sd_expr *const *h, sd_expr *const *a,
                    sd_expr **tau)
{
    sd_ctx *ctx = m->ctx;
    sd_expr *u[3], *t[3], *proj = NULL;
    size_t j;
    for (j = 0; j < m->coords.n; j++) {
        sd_expr *d = sd_expr_diff(ctx, x->amount, m->coords.v[j].q);
        if (sd_expr_is_zero(d)) continue;
        if (!proj) {
            sd__xform_axis(ctx, x, u);
            if (sd__xform_is_rotation(x)) {
                sd__cross3(ctx, h, a, t);
                proj = sd__dot3(ctx, u, t);
            } else {
                proj = sd_expr_mul(ctx, mass, sd__dot3(ctx, u, a));
            }
        }
        tau[j] = sd_expr_add(ctx, tau[j], sd_expr_mul(ctx, d, proj));
    }
}

sd_status sd__statics(sd_model *m, sd_expr **tau)
{
    sd_ctx *ctx = m->ctx;
    size_t nf = m->frames.n, nx = 0, i, j, k;
    size_t *first = sd_ctx_alloc(ctx, (nf + 1) * sizeof *first);
    sd_expr **acc = NULL, **sub = NULL, *zero = sd_expr_int(ctx, 0);
    for (j = 0; j < m->coords.n; j++) tau[j] = zero;
    if (!first || !zero) goto done;
    for (i = 0; i < nf; i++) first[i] = nx, nx += m->frames.v[i].n;
    first[nf] = nx;
    /* per transform a (3), then per frame a at its end (3) and the mass and h beyond it (4) */
    acc = sd_ctx_alloc(ctx, (3 * nx + 7 * nf + 1) * sizeof *acc);
    if (!acc) goto done;
    sub = acc + 3 * nx + 3 * nf;
    gravity_forward(m, first, acc, acc + 3 * nx);
    for (i = 0; i < 4 * nf; i++) sub[i] = zero;
    for (i = 0; i < m->bodies.n; i++) {
        const sd__body *b = &m->bodies.v[i];
        sd_expr **s = sub + 4 * (size_t)b->frame, *h[3];
        if (b->moments) memcpy(h, b->moments, sizeof h);
        else sd__scale3(ctx, b->mass, b->com, h);
        s[0] = sd_expr_add(ctx, s[0], b->mass);
        sd__add3(ctx, s + 1, h);
    }
    /* children have larger indices: each frame is complete when reached */
    for (i = nf; i-- > 0;) {
        const sd__frame *f = &m->frames.v[i];
        sd_expr **s = sub + 4 * i;
        for (k = f->n; k-- > 0;) {
            const sd_xform *x = &f->x[k];
            project(m, x, s[0], s + 1, acc + 3 * (first[i] + k), tau);
            if (sd__xform_is_rotation(x)) {
                sd_expr *L[9], *axis[3];
                sd__local_rot(ctx, x, L, axis);
                sd__mat3_apply(ctx, L, 0, s + 1, s + 1);
            } else {
                sd_expr *u[3], *t[3];
                sd__xform_axis(ctx, x, u);
                sd__scale3(ctx, sd_expr_mul(ctx, s[0], x->amount), u, t);
                sd__add3(ctx, s + 1, t);
            }
        }
        if (f->parent >= 0) {
            sd_expr **ps = sub + 4 * (size_t)f->parent;
            ps[0] = sd_expr_add(ctx, ps[0], s[0]);
            sd__add3(ctx, ps + 1, s + 1);
        }
    }
    sd__rnea_others(m, SD__RNEA_STATIC, tau);
done:
    sd_ctx_dealloc(ctx, first, first ? (nf + 1) * sizeof *first : 0);
    if (acc) sd_ctx_dealloc(ctx, acc, (3 * nx + 7 * nf + 1) * sizeof *acc);
    for (j = 0; j < m->coords.n; j++)
        if (!tau[j]) return sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_ENOMEM;
    if ((!first || !acc) && sd_ctx_status(ctx) == SD_OK) return sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    return sd_ctx_status(ctx);
}
