/*
 * src/lagrange/spatial.c -- the frame tree as nodes and the spatial algebra
 * of the recursions over composites (spatial.h).
 *
 * An inertia transforms through a rotation L (parent = L child) as h' = L h,
 * Ibar' = L Ibar L^T and through a translation r as h' = h + m r,
 * Ibar' = Ibar - [h]x[r]x - [r]x[h]x - m [r]x[r]x.
 */
#include "lagrange/spatial.h"

#include "lagrange/frames.h"

#include <string.h>

sd_expr *sd__joint_coef(const sd_model *m, sd_expr *amount, long *k)
{
    size_t j, l;
    sd_expr *c = NULL;
    *k = -1;
    for (j = 0; j < m->coords.n; j++) {
        sd_expr *d;
        if (!sd_expr_has(m->ctx, amount, m->coords.v[j].q)) continue;
        d = sd_expr_diff(m->ctx, amount, m->coords.v[j].q);
        for (l = 0; l < m->coords.n && d; l++)
            if (sd_expr_has(m->ctx, d, m->coords.v[l].q)) d = NULL;
        if (!d || c) {
            *k = -2;
            return NULL;
        }
        c = d;
        *k = (long)j;
    }
    return c;
}

static void inertia_zero(sd_expr *zero, sd__inertia *a)
{
    int k;
    a->m = zero;
    for (k = 0; k < 3; k++) a->h[k] = zero;
    for (k = 0; k < 9; k++) a->I[k] = zero;
}

void sd__inertia_add(sd_ctx *ctx, sd__inertia *acc, const sd__inertia *b)
{
    int k;
    acc->m = sd_expr_add(ctx, acc->m, b->m);
    sd__add3(ctx, acc->h, b->h);
    for (k = 0; k < 9; k++) acc->I[k] = sd_expr_add(ctx, acc->I[k], b->I[k]);
}

/* out = a b^T + b a^T (symmetric 3x3, row-major). */
static void sym_outer(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b, sd_expr **out)
{
    int r, k;
    for (r = 0; r < 3; r++)
        for (k = r; k < 3; k++)
            out[r * 3 + k] = out[k * 3 + r] =
                sd_expr_add(ctx, sd_expr_mul(ctx, a[r], b[k]), sd_expr_mul(ctx, b[r], a[k]));
}

/* The axis e of L if L is a rotation about a coordinate axis (row and
 * column e of the identity, the plane block [[c, -s], [s, c]]), else -1. */
static int plane_axis(sd_ctx *ctx, sd_expr *const *L)
{
    sd_expr *zero = sd_expr_int(ctx, 0), *one = sd_expr_int(ctx, 1);
    int e, a, b;
    for (e = 0; e < 3; e++) {
        a = e == 0 ? 1 : 0, b = e == 2 ? 1 : 2;
        if (L[e * 4] == one && L[e * 3 + a] == zero && L[e * 3 + b] == zero && L[a * 3 + e] == zero &&
            L[b * 3 + e] == zero && L[b * 4] == L[a * 4] && L[a * 3 + b] == sd_expr_neg(ctx, L[b * 3 + a]))
            return e;
    }
    return -1;
}

/* I = L I L^T for a rotation about the axis e: with u = I_aa - I_bb, the
 * plane block's diagonal moves by t = u s^2 + 2 s c I_ab and its corner
 * becomes u s c + (c^2 - s^2) I_ab (c^2 + s^2 = 1), 10 operations instead
 * of the 27 of the two dense products; the trigonometric factors are the
 * node's, shared by every inertia that passes it. */
static void rotate_plane(sd_ctx *ctx, sd_expr *const *L, int e, sd_expr **I)
{
    int a = e == 0 ? 1 : 0, b = e == 2 ? 1 : 2;
    sd_expr *c = L[a * 4], *s = L[b * 3 + a];
    sd_expr *s2 = sd_expr_mul(ctx, s, s), *sc = sd_expr_mul(ctx, s, c);
    sd_expr *c2 = sd_expr_sub(ctx, sd_expr_mul(ctx, c, c), s2);
    sd_expr *u = sd_expr_sub(ctx, I[a * 4], I[b * 4]), *Iab = I[a * 3 + b];
    sd_expr *t = sd_expr_add(ctx, sd_expr_mul(ctx, u, s2), sd_expr_mul(ctx, sd_expr_mul(ctx, sd_expr_int(ctx, 2), sc), Iab));
    sd_expr *ae = I[a * 3 + e], *be = I[b * 3 + e];
    I[a * 4] = sd_expr_sub(ctx, I[a * 4], t);
    I[b * 4] = sd_expr_add(ctx, I[b * 4], t);
    I[a * 3 + b] = I[b * 3 + a] = sd_expr_add(ctx, sd_expr_mul(ctx, u, sc), sd_expr_mul(ctx, c2, Iab));
    I[a * 3 + e] = I[e * 3 + a] = sd_expr_sub(ctx, sd_expr_mul(ctx, c, ae), sd_expr_mul(ctx, s, be));
    I[b * 3 + e] = I[e * 3 + b] = sd_expr_add(ctx, sd_expr_mul(ctx, s, ae), sd_expr_mul(ctx, c, be));
}

void sd__inertia_to_parent(sd_ctx *ctx, const sd__snode *nd, int factored, int plane, sd__inertia *a)
{
    sd_expr *const *L = nd->E;
    sd_expr *LI[9], *hr[9], *mr[3], *diag, *zero = sd_expr_int(ctx, 0);
    int r, k, e = plane ? plane_axis(ctx, L) : -1;
    sd__mat3_apply(ctx, L, 0, a->h, a->h);
    /* L I L^T, upper triangle mirrored */
    if (e >= 0) rotate_plane(ctx, L, e, a->I);
    for (r = 0; r < 3 && e < 0; r++)
        for (k = 0; k < 3; k++) {
            sd_expr *t[3];
            int q;
            for (q = 0; q < 3; q++) t[q] = sd_expr_mul(ctx, L[r * 3 + q], a->I[q * 3 + k]);
            LI[r * 3 + k] = sd_expr_add_n(ctx, 3, t);
        }
    for (r = 0; r < 3 && e < 0; r++)
        for (k = r; k < 3; k++) {
            sd_expr *t[3];
            int q;
            for (q = 0; q < 3; q++) t[q] = sd_expr_mul(ctx, LI[r * 3 + q], L[k * 3 + q]);
            a->I[r * 3 + k] = a->I[k * 3 + r] = sd_expr_add_n(ctx, 3, t);
        }
    /* -[h]x[r]x - [r]x[h]x - m [r]x[r]x
     *   = 2 (h.r) 1 - (h r^T + r h^T) + m (|r|^2 1 - r r^T) */
    sym_outer(ctx, a->h, nd->r, hr);
    sd__scale3(ctx, a->m, nd->r, mr);
    diag = sd_expr_add(ctx, sd_expr_mul(ctx, sd_expr_int(ctx, 2), sd__dot3(ctx, a->h, nd->r)),
                       factored ? sd_expr_mul(ctx, a->m, sd__dot3(ctx, nd->r, nd->r))
                                : sd__dot3(ctx, mr, nd->r));
    for (r = 0; r < 3; r++)
        for (k = r; k < 3; k++) {
            sd_expr *t[4];
            t[0] = a->I[r * 3 + k];
            t[1] = sd_expr_neg(ctx, hr[r * 3 + k]);
            t[2] = sd_expr_neg(ctx, factored ? sd_expr_mul_n(ctx, 3, (sd_expr *[]){a->m, nd->r[r], nd->r[k]})
                                             : sd_expr_mul(ctx, mr[r], nd->r[k]));
            t[3] = r == k ? diag : zero;
            a->I[r * 3 + k] = sd_expr_add_n(ctx, 4, t);
            if (!factored && r != k) {
                /* the same sum with (m r_k) r_i, as this grouping was measured */
                t[2] = sd_expr_neg(ctx, sd_expr_mul(ctx, mr[k], nd->r[r]));
                a->I[k * 3 + r] = sd_expr_add_n(ctx, 4, t);
            } else {
                a->I[k * 3 + r] = a->I[r * 3 + k];
            }
        }
    sd__add3(ctx, a->h, mr);
}

void sd__inertia_apply(sd_ctx *ctx, const sd__inertia *a, sd_expr *const *x, sd_expr **f)
{
    sd_expr *t[3], *u[3];
    sd__mat3_apply(ctx, a->I, 0, x, f);
    sd__cross3(ctx, a->h, x + 3, t);
    sd__add3(ctx, f, t);
    sd__scale3(ctx, a->m, x + 3, f + 3);
    sd__cross3(ctx, x, a->h, u);
    sd__add3(ctx, f + 3, u);
}

void sd__body_inertia(sd_ctx *ctx, const sd__body *b, int factored, sd__inertia *a)
{
    sd_expr *cc, *c2, *zero = sd_expr_int(ctx, 0);
    int r;
    a->m = b->mass;
    if (b->moments) {
        memcpy(a->h, b->moments, sizeof a->h);
        memcpy(a->I, b->moments + 3, sizeof a->I);
        return;
    }
    sd__scale3(ctx, b->mass, b->com, a->h);
    /* Ibar = Ic + m (|c|^2 1 - c c^T), without the factor 2 of sym_outer:
     * a mass near the largest double must not overflow here before it
     * does where the Lagrangian forms report it */
    c2 = factored ? sd__dot3(ctx, b->com, b->com) : sd__dot3(ctx, b->com, a->h);
    for (r = 0; r < 9; r++) {
        sd_expr *d = r % 4 == 0 ? c2 : zero;
        if (factored) {
            cc = sd_expr_sub(ctx, d, sd_expr_mul(ctx, b->com[r / 3], b->com[r % 3]));
            a->I[r] = sd_expr_add(ctx, b->inertia[r], sd_expr_mul(ctx, b->mass, cc));
        } else {
            cc = sd_expr_mul(ctx, a->h[r / 3], b->com[r % 3]);
            a->I[r] = sd_expr_add_n(ctx, 3, (sd_expr *[]){b->inertia[r], sd_expr_neg(ctx, cc), d});
        }
    }
}

void sd__inertia_rate(sd_ctx *ctx, const sd__inertia *a, sd_expr *const *v, sd__inertia *out)
{
    sd_expr *P[9], *vh[9], *c2, *t[3], *zero = sd_expr_int(ctx, 0);
    int r, k;
    /* hdot = w x h + m v, Ibar' = [w]x Ibar - Ibar [w]x - [v]x[h]x - [h]x[v]x
     *   = P + P^T - (h v^T + v h^T) + 2 (v.h) 1,   P = [w]x Ibar */
    out->m = zero;
    sd__scale3(ctx, a->m, v + 3, out->h);
    sd__cross3(ctx, v, a->h, t);
    sd__add3(ctx, out->h, t);
    for (k = 0; k < 3; k++) {
        sd_expr *col[3];
        for (r = 0; r < 3; r++) col[r] = a->I[r * 3 + k];
        sd__cross3(ctx, v, col, t);
        for (r = 0; r < 3; r++) P[r * 3 + k] = t[r];
    }
    sym_outer(ctx, a->h, v + 3, vh);
    c2 = sd_expr_mul(ctx, sd_expr_int(ctx, 2), sd__dot3(ctx, a->h, v + 3));
    for (r = 0; r < 3; r++)
        for (k = r; k < 3; k++)
            out->I[r * 3 + k] = out->I[k * 3 + r] =
                sd_expr_add_n(ctx, 4, (sd_expr *[]){P[r * 3 + k], P[k * 3 + r], sd_expr_neg(ctx, vh[r * 3 + k]),
                                                    r == k ? c2 : zero});
}

void sd__cross_motion(sd_ctx *ctx, sd_expr *const *x, sd_expr *const *y, sd_expr **out)
{
    sd_expr *t[3];
    sd__cross3(ctx, x, y, out);
    sd__cross3(ctx, x, y + 3, out + 3);
    sd__cross3(ctx, x + 3, y, t);
    sd__add3(ctx, out + 3, t);
}

void sd__cross_force(sd_ctx *ctx, sd_expr *const *x, sd_expr *const *f, sd_expr **out)
{
    sd_expr *t[3];
    sd__cross3(ctx, x, f, out);
    sd__cross3(ctx, x + 3, f + 3, t);
    sd__add3(ctx, out, t);
    sd__cross3(ctx, x, f + 3, out + 3);
}

sd_expr *sd__dot6(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b)
{
    return sd_expr_add(ctx, sd__dot3(ctx, a, b), sd__dot3(ctx, a + 3, b + 3));
}

void sd__motion_to_child(sd_ctx *ctx, const sd__snode *nd, sd_expr *const *x, sd_expr **out)
{
    sd_expr *t[3], *lin[3];
    sd__cross3(ctx, x, nd->r, t);
    memcpy(lin, x + 3, sizeof lin);
    sd__add3(ctx, lin, t);
    sd__mat3_apply(ctx, nd->E, 1, x, out);
    sd__mat3_apply(ctx, nd->E, 1, lin, out + 3);
}

void sd__force_to_parent6(sd_ctx *ctx, const sd__snode *nd, sd_expr **f)
{
    sd_expr *t[3];
    sd__mat3_apply(ctx, nd->E, 0, f, f);
    sd__mat3_apply(ctx, nd->E, 0, f + 3, f + 3);
    sd__cross3(ctx, nd->r, f + 3, t);
    sd__add3(ctx, f, t);
}

/* (E, r) = (E, r) followed by x. */
static void compose(sd_ctx *ctx, sd_expr **E, sd_expr **r, const sd_xform *x)
{
    if (sd__xform_is_rotation(x)) {
        sd_expr *L[9], *axis[3], *E2[9];
        int i, k;
        sd__local_rot(ctx, x, L, axis);
        for (i = 0; i < 3; i++)
            for (k = 0; k < 3; k++) {
                sd_expr *col[3];
                int q;
                for (q = 0; q < 3; q++) col[q] = L[q * 3 + k];
                E2[i * 3 + k] = sd__dot3(ctx, E + 3 * i, col);
            }
        memcpy(E, E2, sizeof E2);
    } else {
        sd_expr *u[3], *d[3], *t[3];
        sd__xform_axis(ctx, x, u);
        sd__scale3(ctx, x->amount, u, d);
        sd__mat3_apply(ctx, E, 0, d, t);
        sd__add3(ctx, r, t);
    }
}

static sd__snode *new_node(sd_ctx *ctx, sd__stree *t, int parent)
{
    sd__snode *nd = &t->node[t->n++];
    sd_expr *zero = sd_expr_int(ctx, 0);
    int k;
    memset(nd, 0, sizeof *nd);
    nd->parent = parent;
    nd->coord = -1;
    nd->moves = parent >= 0 && t->node[parent].moves;
    for (k = 0; k < 9; k++) nd->E[k] = sd_expr_int(ctx, k % 4 == 0);
    for (k = 0; k < 3; k++) nd->r[k] = zero;
    for (k = 0; k < 6; k++)
        nd->s[k] = nd->sd[k] = nd->v[k] = nd->hc[k] = nd->hcp[k] = nd->a[k] = nd->psi[k] = nd->fc[k] = zero;
    inertia_zero(zero, &nd->ic);
    inertia_zero(zero, &nd->dc);
    inertia_zero(zero, &nd->icp);
    inertia_zero(zero, &nd->dcp);
    return nd;
}

static int numeric(sd_expr *const *v, size_t n)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (!sd_expr_is_number(v[k])) return 0;
    return 1;
}

/* A run of constant transforms whose product is numbers is one node: one
 * rotation and one translation for the vectors and inertias to pass
 * instead of one per transform (an exported URDF joint has six before its
 * axis).  Where the product is not numbers (symbolic lengths, sines of
 * angles that do not fold) its entries would be products evaluated at run
 * time, which costs more than it saves: those transforms stay nodes of
 * their own. */
static void build_nodes(const sd_model *m, sd__stree *t)
{
    sd_ctx *ctx = m->ctx;
    size_t i, k;
    for (i = 0; i < m->frames.n; i++) {
        const sd__frame *f = &m->frames.v[i];
        int cur = f->parent >= 0 ? t->fend[f->parent] : -1;
        sd__snode *run = NULL;
        for (k = 0; k < f->n; k++) {
            const sd_xform *x = &f->x[k];
            long coord;
            sd_expr *coef = sd__joint_coef(m, x->amount, &coord);
            sd__snode *nd;
            if (coord < 0) {
                if (run) {
                    sd_expr *E[9], *r[3];
                    memcpy(E, run->E, sizeof E);
                    memcpy(r, run->r, sizeof r);
                    compose(ctx, E, r, x);
                    if (numeric(E, 9) && numeric(r, 3)) {
                        memcpy(run->E, E, sizeof E);
                        memcpy(run->r, r, sizeof r);
                        continue;
                    }
                }
                run = new_node(ctx, t, cur), cur = (int)t->n - 1;
                compose(ctx, run->E, run->r, x);
                continue;
            }
            run = NULL;
            nd = new_node(ctx, t, cur);
            cur = (int)t->n - 1;
            nd->coord = coord;
            nd->moves = 1;
            compose(ctx, nd->E, nd->r, x);
            {
                sd_expr *u[3];
                sd__xform_axis(ctx, x, u);
                sd__scale3(ctx, coef, u, nd->s + (sd__xform_is_rotation(x) ? 0 : 3));
            }
        }
        t->fend[i] = cur;
    }
}

sd_status sd__stree_build(const sd_model *m, sd__stree *t)
{
    sd_ctx *ctx = m->ctx;
    size_t i;
    memset(t, 0, sizeof *t);
    t->cap = 1;
    for (i = 0; i < m->frames.n; i++) t->cap += m->frames.v[i].n;
    t->nf = m->frames.n ? m->frames.n : 1;
    t->node = sd_ctx_alloc(ctx, t->cap * sizeof *t->node);
    t->fend = sd_ctx_alloc(ctx, t->nf * sizeof *t->fend);
    if (!t->node || !t->fend) {
        if (sd_ctx_status(ctx) == SD_OK) sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
        return sd_ctx_status(ctx);
    }
    build_nodes(m, t);
    return sd_ctx_status(ctx);
}

void sd__stree_free(const sd_model *m, sd__stree *t)
{
    if (t->node) sd_ctx_dealloc(m->ctx, t->node, t->cap * sizeof *t->node);
    if (t->fend) sd_ctx_dealloc(m->ctx, t->fend, t->nf * sizeof *t->fend);
    memset(t, 0, sizeof *t);
}
