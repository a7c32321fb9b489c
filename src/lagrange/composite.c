/*
 * src/lagrange/composite.c -- the mass matrix by the composite-rigid-body
 * recursion and the Coriolis matrix by its recursive analogue (Echeandia &
 * Wensing, J. Comput. Nonlinear Dynam. 16(9), 2021), on expressions.
 *
 * Why: the Christoffel formula differentiates every entry of M by every
 * coordinate, and 1/2 dV/dqd of the Newton-Euler V differentiates a DAG
 * that mixes all joints; both give C in O(n^3) generated operations on a
 * 7-joint arm.  The recursion needs one forward pass of velocities, one
 * backward pass of composite quantities and, per joint, three force vectors
 * carried up to the base: O(n d) for n joints at depth d, with every
 * spatial quantity a shared DAG node that CSE then emits once.
 *
 * Each transform of the frame tree is a node (vectors are in the
 * coordinates of its child side); a transform whose amount is c q_k + const
 * is the joint of q_k, with motion vector s_k = c (u, 0) for a rotation
 * about u, c (0, u) for a translation along u (angular part first; forces
 * are (moment about the origin, force)).  With v the node's velocity,
 * sdot = v x s; per body the inertia I about the origin and, along the
 * motion, its rate Idot = v x* I - I v x and its momentum I v; composites
 * IC, DC, HC sum them over a node's subtree.  The body-level factorisation
 * B(I, v) = 1/2 (v x* I - I v x + (I v) xbar*) (v x* I v = B v, B + B^T =
 * Idot) summed over a subtree is BC = 1/2 (DC + HC xbar*), where
 * h xbar* s = s x* h, because Idot and I v are linear in the body.  Then,
 * for the joint j and each joint i at or above it (nothing otherwise):
 *     F1 = IC sdot_j + BC s_j,  F2 = IC s_j,  F3 = BC^T s_j   (at j)
 *     C_ij = s_i . F1,  C_ji = sdot_i . F2 + s_i . F3,  M_ij = s_i . F2
 * with the F carried to i as forces.  That is the Coriolis matrix of the
 * Christoffel symbols (Mdot - 2C skew, C(q, 0) = 0, C qd the Newton-Euler
 * velocity terms).  A coordinate may drive several transforms (a mimic
 * joint, a prismatic joint along a skew axis split into three
 * translations): its Jacobian column is the sum of their motion vectors, so
 * its rows and columns of M and C are the sums over them, pair by pair.
 *
 * The nodes, inertias (m, h, Ibar) and spatial products are spatial.c's,
 * shared with the derivatives of rnea_deriv.c; BC is never formed.
 *
 * On frames along the axes (line_frames.c) a carried force costs about 32
 * operations a joint (the joint rotation, the constant rotation and
 * offset), so C is mostly the three carried forces and the composites.
 * Measured on gen_robot 1 7 (C 3080) and not taken: carrying s_i (and
 * sdot_i) down to j as motions instead of the forces up (+30 to +150), DC
 * from the joints' spins of IC instead of the bodies' rates (+460), other
 * pairs of carried forces (F1 + F3 or F1 - F3 with F3: +15 to +190),
 * forming F1 and F3 above J's constant transforms too (+548: s is no longer
 * an axis there), the plane formulas for DC or IC alone (+57, +136).
 */
#include "lagrange/frames.h"
#include "lagrange/rnea.h"
#include "lagrange/spatial.h"

#include <string.h>

typedef struct cctx {
    sd_ctx *ctx;
    sd_expr *zero;
    int vel;   /* C is wanted: velocities, rates and momenta too */
    int plane; /* inertias through axis rotations by the plane formulas */
} cctx;

/* A body's inertia about its frame origin; with velocities, half its rate
 * and half its momentum (the halves of BC, taken where the constants fold). */
static void body_terms(const cctx *c, const sd__body *b, sd__snode *nd)
{
    sd_ctx *ctx = c->ctx;
    sd__inertia a, half, rate;
    sd_expr *mom[6], *half_c = sd_expr_rational(ctx, 1, 2);
    int r;
    sd__body_inertia(ctx, b, 0, &a);
    sd__inertia_add(ctx, &nd->ic, &a);
    if (!c->vel) return;
    half.m = sd_expr_mul(ctx, half_c, a.m);
    sd__scale3(ctx, half_c, a.h, half.h);
    for (r = 0; r < 9; r++) half.I[r] = sd_expr_mul(ctx, half_c, a.I[r]);
    sd__inertia_apply(ctx, &half, nd->v, mom);
    sd__add3(ctx, nd->hc, mom);
    sd__add3(ctx, nd->hc + 3, mom + 3);
    sd__inertia_rate(ctx, &half, nd->v, &rate);
    sd__inertia_add(ctx, &nd->dc, &rate);
}

int sd__composite_applies(const sd_model *m)
{
    size_t i, k;
    if (m->points.n || m->kinetic.n) return 0;
    for (i = 0; i < m->frames.n; i++)
        for (k = 0; k < m->frames.v[i].n; k++) {
            long c;
            sd__joint_coef(m, m->frames.v[i].x[k].amount, &c);
            if (c == -2) return 0;
        }
    return 1;
}

/* Velocities from the base; a joint adds s qd. */
static void forward(const cctx *c, const sd_model *m, sd__stree *t)
{
    sd_ctx *ctx = c->ctx;
    size_t i;
    int k;
    for (i = 0; i < t->n; i++) {
        sd__snode *nd = &t->node[i];
        if (nd->parent >= 0) sd__motion_to_child(ctx, nd, t->node[nd->parent].v, nd->v);
        if (nd->coord >= 0) {
            sd_expr *qd = m->coords.v[nd->coord].qd;
            for (k = 0; k < 6; k++) nd->v[k] = sd_expr_add(ctx, nd->v[k], sd_expr_mul(ctx, nd->s[k], qd));
            sd__cross_motion(ctx, nd->v, nd->s, nd->sd);
        }
    }
}

/* Whether joint node J's forces are formed on its parent side. */
static int parent_side(const sd__stree *t, const sd__snode *J)
{
    return J->parent >= 0 && t->node[J->parent].moves;
}

/* F2 = IC s and, with velocities, F1 = IC sdot + BC s, F3 = BC^T s of the
 * joint node J; F1 and F3 on J's parent side where it has a moving parent:
 * there the composites are those the backward pass carried through J's
 * transform, s is unchanged (a joint moves along its own axis) and
 * sdot = v x s with the parent's v (s x s = 0), so they skip their first
 * transport, J's joint rotation (C 3395 -> 3080 operations on gen_robot 1
 * 7).  F2 stays on the child side: carried through J it is a column of the
 * carried composite on frames along the axes, and smaller than that column
 * where the axis is not a coordinate axis (humanoid32's M: 2968 on the
 * parent side, 2920). */
static void joint_forces(const cctx *c, const sd__stree *t, const sd__snode *J, sd_expr **F1, sd_expr **F2,
                         sd_expr **F3)
{
    sd_ctx *ctx = c->ctx;
    int up = parent_side(t, J), k;
    const sd__inertia *ic = up ? &J->icp : &J->ic, *dc = up ? &J->dcp : &J->dc;
    sd_expr *const *hc = up ? J->hcp : J->hc;
    sd_expr *d[6], *u[6], *sdp[6];
    sd_expr *const *sd = J->sd;
    sd__inertia_apply(ctx, &J->ic, J->s, F2);
    if (!c->vel) return;
    if (up) {
        sd__cross_motion(ctx, t->node[J->parent].v, J->s, sdp);
        sd = sdp;
    }
    /* BC s = 1/2 (DC s + s x* HC), BC^T s = 1/2 (DC s - s x* HC):
     * DC and HC are halved already */
    sd__inertia_apply(ctx, ic, sd, F1);
    sd__inertia_apply(ctx, dc, J->s, d);
    sd__cross_force(ctx, J->s, hc, u);
    for (k = 0; k < 6; k++) {
        F1[k] = sd_expr_add_n(ctx, 3, (sd_expr *[]){F1[k], d[k], u[k]});
        F3[k] = sd_expr_sub(ctx, d[k], u[k]);
    }
}

/* Per joint j, F1, F2, F3 carried up to every joint at or above it. */
static void joint_columns(const cctx *c, const sd_model *m, const sd__stree *t, sd_expr **M, sd_expr **C)
{
    sd_ctx *ctx = c->ctx;
    const sd__snode *nodes = t->node;
    size_t n = m->coords.n, jn;
    for (jn = 0; jn < t->n; jn++) {
        const sd__snode *J = &nodes[jn];
        sd_expr *F1[6], *F2[6], *F3[6];
        size_t j;
        int cur, up;
        if (J->coord < 0) continue;
        j = (size_t)J->coord;
        joint_forces(c, t, J, F1, F2, F3);
        up = parent_side(t, J);
        for (cur = (int)jn; cur >= 0 && nodes[cur].moves; cur = nodes[cur].parent) {
            const sd__snode *I = &nodes[cur];
            if (I->coord >= 0) {
                size_t i = (size_t)I->coord;
                int same = cur == (int)jn;
                if (M) {
                    sd_expr *e = sd__dot6(ctx, I->s, F2);
                    M[i * n + j] = sd_expr_add(ctx, M[i * n + j], e);
                    if (i != j || !same) M[j * n + i] = sd_expr_add(ctx, M[j * n + i], e);
                }
                if (C) {
                    C[i * n + j] = sd_expr_add(ctx, C[i * n + j], sd__dot6(ctx, I->s, F1));
                    if (!same)
                        C[j * n + i] = sd_expr_add_n(ctx, 3, (sd_expr *[]){C[j * n + i], sd__dot6(ctx, I->sd, F2),
                                                                           sd__dot6(ctx, I->s, F3)});
                }
            }
            if (I->parent < 0 || !nodes[I->parent].moves) break;
            sd__force_to_parent6(ctx, I, F2);
            if (up) {
                up = 0; /* F1 and F3 are on this side already */
            } else if (C) {
                sd__force_to_parent6(ctx, I, F1);
                sd__force_to_parent6(ctx, I, F3);
            }
        }
    }
}

/* The composites from the leaves to the first joint. */
static void backward(const cctx *c, sd__stree *t)
{
    sd_ctx *ctx = c->ctx;
    size_t i;
    for (i = t->n; i-- > 0;) {
        sd__snode *nd = &t->node[i], *p;
        if (nd->parent < 0 || !t->node[nd->parent].moves) continue;
        p = &t->node[nd->parent];
        nd->icp = nd->ic;
        sd__inertia_to_parent(ctx, nd, 0, c->plane, &nd->icp);
        sd__inertia_add(ctx, &p->ic, &nd->icp);
        if (c->vel) {
            sd_expr **h = nd->hcp;
            nd->dcp = nd->dc;
            sd__inertia_to_parent(ctx, nd, 0, c->plane, &nd->dcp);
            sd__inertia_add(ctx, &p->dc, &nd->dcp);
            memcpy(h, nd->hc, sizeof nd->hc);
            sd__force_to_parent6(ctx, nd, h);
            sd__add3(ctx, p->hc, h);
            sd__add3(ctx, p->hc + 3, h + 3);
        }
    }
}

/* M and C (n x n each per plane, plane first..last in turn; either NULL)
 * from one frame tree, one forward pass and one set of body terms: they do
 * not depend on the plane, only the backward pass and the columns do. */
static sd_status composite_planes(sd_model *m, int first, int last, sd_expr **M, sd_expr **C)
{
    sd_ctx *ctx = m->ctx;
    size_t i, n = m->coords.n, nn = n * n, np = (size_t)(last - first + 1);
    sd__stree t;
    sd__snode *start = NULL;
    cctx c;
    int plane;
    c.ctx = ctx;
    c.zero = sd_expr_int(ctx, 0);
    c.vel = C != NULL;
    if (!c.zero) return sd_ctx_status(ctx);
    for (i = 0; i < np * nn; i++) {
        if (M) M[i] = c.zero;
        if (C) C[i] = c.zero;
    }
    if (sd__stree_build(m, &t) == SD_OK) {
        if (c.vel) forward(&c, m, &t);
        for (i = 0; i < m->bodies.n; i++) {
            const sd__body *b = &m->bodies.v[i];
            int at = t.fend[b->frame];
            if (at >= 0) body_terms(&c, b, &t.node[at]); /* a body on the world frame does not move */
        }
        if (np > 1 && (start = sd_ctx_alloc(ctx, (t.n ? t.n : 1) * sizeof *start)) != NULL)
            memcpy(start, t.node, t.n * sizeof *start);
        for (plane = first; plane <= last && sd_ctx_status(ctx) == SD_OK; plane++) {
            size_t off = (size_t)(plane - first) * nn;
            sd_expr **Mp = M ? M + off : NULL, **Cp = C ? C + off : NULL;
            if (plane > first) memcpy(t.node, start, t.n * sizeof *start);
            c.plane = plane;
            backward(&c, &t);
            joint_columns(&c, m, &t, Mp, Cp);
            if (Mp)
                for (i = 0; i < m->motors.n; i++) {
                    const sd__motor *mo = &m->motors.v[i];
                    size_t d = mo->coord * (n + 1);
                    Mp[d] = sd_expr_add(ctx, Mp[d], sd_expr_mul(ctx, mo->im, sd_expr_powi(ctx, mo->kr, 2)));
                }
        }
        if (start) sd_ctx_dealloc(ctx, start, (t.n ? t.n : 1) * sizeof *start);
    }
    sd__stree_free(m, &t);
    for (i = 0; i < np * nn && sd_ctx_status(ctx) == SD_OK; i++)
        if ((M && !M[i]) || (C && !C[i])) return sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    return sd_ctx_status(ctx);
}

sd_status sd__composite_mc(sd_model *m, int plane, sd_expr **M, sd_expr **C)
{
    return composite_planes(m, plane, plane, M, C);
}

sd_status sd__composite_mc_planes(sd_model *m, sd_expr **M, sd_expr **C)
{
    return composite_planes(m, 0, 1, M, C);
}
