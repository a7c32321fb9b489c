/*
 * src/lagrange/spatial.h -- the spatial algebra of the recursions over
 * composites (composite.c: M and C; rnea_deriv.c: d tau/dq, d tau/dqd),
 * defined once (spatial.c) instead of in each recursion.
 *
 * Spatial vectors are 6 expressions, (angular, linear) for motions and
 * (moment about the origin, force) for forces, in the coordinates of a
 * node's child side.  A rigid-body inertia is (m, h, Ibar): mass, first
 * moment, rotational inertia about the origin (10 numbers, Ibar symmetric
 * row-major; a rate has m = 0): far cheaper to transform than 6x6 matrices.
 */
#ifndef SYMDYN_LAGRANGE_SPATIAL_H
#define SYMDYN_LAGRANGE_SPATIAL_H

#include "lagrange/model_internal.h"

typedef struct sd__inertia {
    sd_expr *m, *h[3], *I[9];
} sd__inertia;

/* A node of the frame tree: one joint transform, or one run of constant
 * transforms (see sd__stree_build). */
typedef struct sd__snode {
    int parent;            /* node index, -1 for the world */
    long coord;            /* the coordinate of this joint, -1 if constant */
    int moves;             /* 1 if a joint is this node or towards the base from it */
    sd_expr *E[9], *r[3];  /* parent = E child coordinates; child origin r */
    sd_expr *s[6], *sd[6]; /* joints: motion vector and its rate */
    sd_expr *v[6];         /* velocity */
    sd__inertia ic, dc;    /* composite inertia and its rate */
    sd_expr *hc[6];        /* composite momentum */
    sd__inertia icp, dcp;  /* composite.c: ic, dc and hc of this node's subtree on its parent side */
    sd_expr *hcp[6];
    sd_expr *a[6], *psi[6], *fc[6]; /* rnea_deriv.c: acceleration, d sd/dq, net force */
} sd__snode;

/* The nodes, parents first, and fend[f]: the node frame f's bodies sit at
 * (-1: the world). */
typedef struct sd__stree {
    sd__snode *node;
    size_t n, cap;
    int *fend;
    size_t nf;
} sd__stree;

/* The coefficient c of amount = c q_k + const, *k set; NULL if the amount
 * has no coordinate, NULL with *k = -2 if it is not of that form. */
sd_expr *sd__joint_coef(const sd_model *m, sd_expr *amount, long *k);

/* t = the nodes of m with every vector and composite zero, for models
 * where sd__composite_applies; free with sd__stree_free (also after an
 * error, which is the context's status). */
sd_status sd__stree_build(const sd_model *m, sd__stree *t);
void sd__stree_free(const sd_model *m, sd__stree *t);

/* factored: the mass terms of the two functions below grouped as
 * m (|r|^2 1 - r r^T), else as (m r) . r and (m r_i) r_k.  The same values;
 * composite.c's counts were measured with the second, rnea_deriv.c's with
 * the first, and one grouping for both changes them (puma560_symbolic's
 * derivatives: +6 and -145 additions), so each recursion keeps its own. */
void sd__inertia_add(sd_ctx *ctx, sd__inertia *acc, const sd__inertia *b);
/* a from the child side of node nd to its parent side (in place).  plane:
 * through a rotation about a coordinate axis by the plane formulas (10
 * operations for Ibar, not 27), which are the smaller code on the PUMA,
 * the iiwa and the Panda but the larger on a generic CAD chain (M +82, C
 * +201 on gen_robot 1 7), so composite.c offers both forms. */
void sd__inertia_to_parent(sd_ctx *ctx, const sd__snode *nd, int factored, int plane, sd__inertia *a);
/* f = a x for the inertia a and the motion x. */
void sd__inertia_apply(sd_ctx *ctx, const sd__inertia *a, sd_expr *const *x, sd_expr **f);
/* The inertia of body b about its frame origin. */
void sd__body_inertia(sd_ctx *ctx, const sd__body *b, int factored, sd__inertia *a);
/* out = the rate v x* a - a v x of the inertia a moving with velocity v. */
void sd__inertia_rate(sd_ctx *ctx, const sd__inertia *a, sd_expr *const *v, sd__inertia *out);

/* out = x X y (motions) and x X* f (x a motion, f a force), out distinct
 * from the inputs; x . y of 6-vectors. */
void sd__cross_motion(sd_ctx *ctx, sd_expr *const *x, sd_expr *const *y, sd_expr **out);
void sd__cross_force(sd_ctx *ctx, sd_expr *const *x, sd_expr *const *f, sd_expr **out);
sd_expr *sd__dot6(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b);
/* A motion of nd's parent side in its child coordinates (out may alias x);
 * a force of nd's child side on its parent side (in place). */
void sd__motion_to_child(sd_ctx *ctx, const sd__snode *nd, sd_expr *const *x, sd_expr **out);
void sd__force_to_parent6(sd_ctx *ctx, const sd__snode *nd, sd_expr **f);

#endif
