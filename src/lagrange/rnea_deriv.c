/*
 * src/lagrange/rnea_deriv.c -- d tau / dq and d tau / dqd by a recursion
 * over the frame tree (rnea_deriv.h), in the structure of the analytical
 * derivatives of Newton-Euler (Carpentier & Mansard, RSS 2018; Singh,
 * Russell & Wensing, RA-L 2022).
 *
 * Why: differentiating the Newton-Euler tau DAG per coordinate is forward
 * mode, one tangent pass through the subtree of each of the 2n directions,
 * which for a 7-joint arm costs six inverse dynamics.  Moving q_j moves
 * the subtree of joint j rigidly, so the rotated parts cancel in every
 * projection and what is left is linear in two motion vectors of joint j;
 * the sums over the subtree collapse into its composite inertia, composite
 * rate and momentum.  Each direction then costs O(1) at its joint and one
 * force carried per ancestor.
 *
 * Spatial vectors are (angular, linear) in the child-side coordinates of
 * each node, forces (moment about the origin, force).  With V, A the
 * node's velocity and acceleration (gravity entering as A = -g at the
 * world), V-, A- the parent's ones brought to the node, s_j the motion
 * vector of joint j, sd_j = V_j x s_j and psi_j = A-_j x s_j + V-_j x sd_j,
 * the composites over the subtree of j: IC (inertia), DC (its rate,
 * V x* I - I V x), HC (momentum I V), FC (net force I A + V x* I V), and
 * BC = 1/2 (DC + HC xbar*) of Echeandia & Wensing (composite.c), the
 * entries are, for joints i at or below j (towards the base),
 *     d tau_i / d q_j  = s_i . Q_j,   Q_j = 2 BC sd_j + IC psi_j + s_j x* FC
 *     d tau_i / d qd_j = s_i . R_j,   R_j = 2 BC s_j + 2 IC sd_j
 * and for joints i strictly above j, with P_i = 2 BC_i^T s_i, F_i = IC_i s_i,
 *     d tau_i / d q_j  = P_i . sd_j + F_i . psi_j
 *     d tau_i / d qd_j = P_i . s_j + 2 F_i . sd_j
 * the forces carried down to the joint they meet.  A coordinate driving
 * several transforms sums over them.
 */
#include "lagrange/frames.h"
#include "lagrange/rnea.h"
#include "lagrange/rnea_deriv.h"
#include "lagrange/spatial.h"

#include <string.h>

typedef struct dctx {
    sd_ctx *ctx;
    const sd_model *m;
    sd_expr *zero;
    size_t n;
    sd_expr **dq, **dqd;
} dctx;

/* Velocities, accelerations and the joints' sd and psi, parents first. */
static void forward(const dctx *c, sd__snode *nodes, size_t nn)
{
    sd_ctx *ctx = c->ctx;
    size_t i;
    int k;
    for (i = 0; i < nn; i++) {
        sd__snode *nd = &nodes[i];
        sd_expr *vm[6], *am[6], *t[6];
        if (nd->parent >= 0) {
            sd__motion_to_child(ctx, nd, nodes[nd->parent].v, vm);
            sd__motion_to_child(ctx, nd, nodes[nd->parent].a, am);
        } else {
            sd_expr *g[6];
            for (k = 0; k < 6; k++) g[k] = vm[k] = c->zero;
            for (k = 0; k < 3; k++)
                if (c->m->gravity[k]) g[3 + k] = sd_expr_neg(ctx, c->m->gravity[k]);
            sd__motion_to_child(ctx, nd, g, am);
        }
        memcpy(nd->v, vm, sizeof vm);
        memcpy(nd->a, am, sizeof am);
        if (nd->coord < 0) continue;
        {
            const sd__coord *q = &c->m->coords.v[nd->coord];
            for (k = 0; k < 6; k++) {
                nd->v[k] = sd_expr_add(ctx, nd->v[k], sd_expr_mul(ctx, nd->s[k], q->qd));
                nd->a[k] = sd_expr_add(ctx, nd->a[k], sd_expr_mul(ctx, nd->s[k], q->qdd));
            }
            sd__cross_motion(ctx, nd->v, nd->s, nd->sd);
            for (k = 0; k < 6; k++) nd->a[k] = sd_expr_add(ctx, nd->a[k], sd_expr_mul(ctx, nd->sd[k], q->qd));
            sd__cross_motion(ctx, am, nd->s, nd->psi);
            sd__cross_motion(ctx, vm, nd->sd, t);
            for (k = 0; k < 6; k++) nd->psi[k] = sd_expr_add(ctx, nd->psi[k], t[k]);
        }
    }
}

/* A body's inertia, rate, momentum and net force at its node. */
static void body_at(const dctx *c, const sd__body *b, sd__snode *nd)
{
    sd_ctx *ctx = c->ctx;
    sd__inertia J, R;
    sd_expr *p[6], *f[6], *t[6];
    int k;
    sd__body_inertia(ctx, b, 1, &J);
    sd__inertia_apply(ctx, &J, nd->v, p);
    sd__inertia_apply(ctx, &J, nd->a, f);
    sd__cross_force(ctx, nd->v, p, t);
    for (k = 0; k < 6; k++) f[k] = sd_expr_add(ctx, f[k], t[k]);
    sd__inertia_rate(ctx, &J, nd->v, &R);
    sd__inertia_add(ctx, &nd->ic, &J);
    sd__inertia_add(ctx, &nd->dc, &R);
    for (k = 0; k < 6; k++) {
        nd->hc[k] = sd_expr_add(ctx, nd->hc[k], p[k]);
        nd->fc[k] = sd_expr_add(ctx, nd->fc[k], f[k]);
    }
}

static void add_to(const dctx *c, sd_expr **entry, sd_expr *t)
{
    if (!sd_expr_is_zero(t)) *entry = sd_expr_add(c->ctx, *entry, t);
}

/* The forces of joint node j (composites complete) carried down to every
 * joint at or below it, and the entries they give. */
static void joint_entries(const dctx *c, sd__snode *nodes, size_t j)
{
    sd_ctx *ctx = c->ctx;
    const sd__snode *nd = &nodes[j];
    sd_expr *Q[6], *R[6], *P[6], *F[6], *t[6], *hs[6];
    size_t n = c->n, cj = (size_t)nd->coord;
    long at;
    int k;
    /* 2 BC x = DC x + x x* HC;  2 BC^T x = DC x - x x* HC */
    sd__inertia_apply(ctx, &nd->dc, nd->sd, Q);
    sd__cross_force(ctx, nd->sd, nd->hc, t);
    for (k = 0; k < 6; k++) Q[k] = sd_expr_add(ctx, Q[k], t[k]);
    sd__inertia_apply(ctx, &nd->ic, nd->psi, t);
    for (k = 0; k < 6; k++) Q[k] = sd_expr_add(ctx, Q[k], t[k]);
    sd__cross_force(ctx, nd->s, nd->fc, t);
    for (k = 0; k < 6; k++) Q[k] = sd_expr_add(ctx, Q[k], t[k]);
    sd__inertia_apply(ctx, &nd->dc, nd->s, P);
    sd__cross_force(ctx, nd->s, nd->hc, hs);
    sd__inertia_apply(ctx, &nd->ic, nd->sd, t);
    sd__inertia_apply(ctx, &nd->ic, nd->s, F);
    for (k = 0; k < 6; k++) {
        R[k] = sd_expr_add_n(ctx, 4, (sd_expr *[]){P[k], hs[k], t[k], t[k]});
        P[k] = sd_expr_sub(ctx, P[k], hs[k]);
    }
    for (at = (long)j;;) {
        const sd__snode *ai = &nodes[at];
        if (ai->coord >= 0) {
            size_t ci = (size_t)ai->coord;
            add_to(c, &c->dq[ci * n + cj], sd__dot6(ctx, ai->s, Q));
            add_to(c, &c->dqd[ci * n + cj], sd__dot6(ctx, ai->s, R));
            if (at != (long)j) {
                add_to(c, &c->dq[cj * n + ci],
                       sd_expr_add(ctx, sd__dot6(ctx, P, ai->sd), sd__dot6(ctx, F, ai->psi)));
                add_to(c, &c->dqd[cj * n + ci],
                       sd_expr_add(ctx, sd__dot6(ctx, P, ai->s),
                                   sd_expr_mul(ctx, sd_expr_int(ctx, 2), sd__dot6(ctx, F, ai->sd))));
            }
        }
        if (ai->parent < 0 || !nodes[ai->parent].moves) break;
        sd__force_to_parent6(ctx, ai, Q);
        sd__force_to_parent6(ctx, ai, R);
        sd__force_to_parent6(ctx, ai, P);
        sd__force_to_parent6(ctx, ai, F);
        at = ai->parent;
    }
}

/* Composites from the leaves, each joint's entries once its subtree is in. */
static void backward(const dctx *c, sd__snode *nodes, size_t nn)
{
    size_t i;
    int k;
    for (i = nn; i-- > 0;) {
        sd__snode *nd = &nodes[i];
        if (nd->coord >= 0) joint_entries(c, nodes, i);
        if (nd->parent >= 0) {
            sd__snode *p = &nodes[nd->parent];
            sd__inertia a = nd->ic, b = nd->dc;
            sd_expr *h[6], *f[6];
            memcpy(h, nd->hc, sizeof h);
            memcpy(f, nd->fc, sizeof f);
            sd__inertia_to_parent(c->ctx, nd, 1, 0, &a);
            sd__inertia_to_parent(c->ctx, nd, 1, 0, &b);
            sd__force_to_parent6(c->ctx, nd, h);
            sd__force_to_parent6(c->ctx, nd, f);
            sd__inertia_add(c->ctx, &p->ic, &a);
            sd__inertia_add(c->ctx, &p->dc, &b);
            for (k = 0; k < 6; k++) {
                p->hc[k] = sd_expr_add(c->ctx, p->hc[k], h[k]);
                p->fc[k] = sd_expr_add(c->ctx, p->fc[k], f[k]);
            }
        }
    }
}

static int any_coord(const dctx *c, size_t count, sd_expr *const *v)
{
    size_t i, j;
    for (i = 0; i < count; i++)
        for (j = 0; j < c->n; j++)
            if (v[i] && sd_expr_has(c->ctx, v[i], c->m->coords.v[j].q)) return 1;
    return 0;
}

int sd__rnea_deriv_applies(const sd_model *m)
{
    dctx c;
    size_t i, k;
    if (!m || !sd__composite_applies(m)) return 0;
    c.ctx = m->ctx, c.m = m, c.n = m->coords.n;
    if (any_coord(&c, 3, m->gravity)) return 0;
    for (i = 0; i < m->bodies.n; i++) {
        const sd__body *b = &m->bodies.v[i];
        if (any_coord(&c, 1, &b->mass) || any_coord(&c, 3, b->com) || any_coord(&c, 9, b->inertia))
            return 0;
    }
    for (i = 0; i < m->motors.n; i++)
        if (any_coord(&c, 1, &m->motors.v[i].im) || any_coord(&c, 1, &m->motors.v[i].kr)) return 0;
    for (i = 0; i < m->frames.n; i++)
        for (k = 0; k < m->frames.v[i].n; k++)
            if (m->frames.v[i].x[k].kind == SD_ROT_AXIS && any_coord(&c, 3, m->frames.v[i].x[k].axis))
                return 0;
    return 1;
}

sd_status sd__rnea_derivatives(const sd_model *m, sd_expr **dtau_dq, sd_expr **dtau_dqd)
{
    sd_ctx *ctx = m->ctx;
    dctx c;
    size_t i, j;
    sd__stree t;
    if (!sd__rnea_deriv_applies(m)) return sd_ctx_error(ctx, SD_EINVAL, "derivatives: no recursion applies");
    c.ctx = ctx, c.m = m, c.n = m->coords.n, c.dq = dtau_dq, c.dqd = dtau_dqd;
    c.zero = sd_expr_int(ctx, 0);
    for (i = 0; i < c.n * c.n; i++) dtau_dq[i] = dtau_dqd[i] = c.zero;
    if (c.zero && sd__stree_build(m, &t) == SD_OK) {
        forward(&c, t.node, t.n);
        for (i = 0; i < m->bodies.n; i++) {
            const sd__body *b = &m->bodies.v[i];
            if (b->frame >= 0 && t.fend[b->frame] >= 0) body_at(&c, b, &t.node[t.fend[b->frame]]);
        }
        backward(&c, t.node, t.n);
        /* extra potential terms: their Hessian */
        for (i = 0; i < m->potential.n; i++)
            for (j = 0; j < c.n * c.n; j++) {
                sd_expr *g = sd_expr_diff(ctx, m->potential.v[i], m->coords.v[j / c.n].q);
                add_to(&c, &dtau_dq[j], sd_expr_diff(ctx, g, m->coords.v[j % c.n].q));
            }
    }
    if (c.zero) sd__stree_free(m, &t);
    return sd_ctx_status(ctx);
}

int sd__rnea_derivatives_lines(const sd_model *m, sd_expr **out)
{
    /* the copy reads m, never writes it */
    sd_model *lf = sd__line_frames((sd_model *)m), *on[2];
    size_t nn = m->coords.n * m->coords.n;
    int k, made = 0;
    if (!lf) return sd_ctx_status(m->ctx) == SD_OK ? 0 : -1;
    on[0] = lf, on[1] = sd__regrouped(lf, 0);
    for (k = 0; k < 2; k++) {
        sd_expr **p = out + 2 * nn * (size_t)k;
        if (!on[k] || !sd__rnea_deriv_applies(on[k])) continue;
        if (sd__rnea_derivatives(on[k], p, p + nn) != SD_OK) break;
        made |= 1 << k;
    }
    sd__line_frames_free(lf); /* the expressions are the context's */
    return sd_ctx_status(m->ctx) == SD_OK ? made : -1;
}
