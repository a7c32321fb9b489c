/*
 * src/lagrange/rnea.h -- the symbolic Newton-Euler path (rnea.c), used by
 * derive.c for tau and the bias vector.
 */
#ifndef SYMDYN_LAGRANGE_RNEA_H
#define SYMDYN_LAGRANGE_RNEA_H

#include "lagrange/model_internal.h"

/* Which parts of tau = M qdd + C qd + G to build. */
enum {
    SD__RNEA_STATIC = 1u << 0, /* gravity and potential terms: G */
    SD__RNEA_VEL = 1u << 1,    /* velocity products: C qd */
    SD__RNEA_ACC = 1u << 2     /* accelerations: M qdd */
};

/* tau[0..n) = the requested parts of M qdd + C qd + G of model m (no
 * dissipation), by recursive Newton-Euler on expressions. */
sd_status sd__rnea(sd_model *m, unsigned parts, sd_expr **tau);
/* The same tau with each body's wrench from its first and second moments
 * about the frame origin, and every point's acceleration (the next
 * joint's origin, the centre of mass) from one matrix per frame,
 * U = [dw/dt]x + [w]x^2: cheaper where bodies are numbers (rnea.c). */
sd_status sd__rnea_moments(sd_model *m, unsigned parts, sd_expr **tau);

/* tau[j] += the requested parts of the model's point masses, potential
 * terms, motors and extra kinetic terms: what is not a body on a frame. */
sd_status sd__rnea_others(sd_model *m, unsigned parts, sd_expr **tau);
/* statics.c: tau[0..n) = G of model m from the subtrees' masses and first
 * moments (the static forces of the Newton-Euler backward pass alone). */
sd_status sd__statics(sd_model *m, sd_expr **tau);

/* composite.c: 1 if every transform amount of m is a constant or c q_k +
 * const (c free of coordinates) and m has no point masses or extra kinetic
 * terms (with ne_applies of derive.c: what the
 * recursion of sd__composite_mc covers). */
int sd__composite_applies(const sd_model *m);
/* M (n x n, may be NULL) by the composite-rigid-body recursion and C (n x n,
 * may be NULL), the Coriolis matrix of the Christoffel symbols, by its
 * recursive analogue; for models where sd__composite_applies.  plane: the
 * composite inertias through axis rotations by spatial.c's plane formulas
 * (the other form of the same values; derive.c offers both). */
sd_status sd__composite_mc(sd_model *m, int plane, sd_expr **M, sd_expr **C);
/* The same for plane 0 and plane 1 at once (M, C: 2 n x n each, plane 0
 * first; either NULL), sharing the frame tree, the velocities and the
 * bodies' terms. */
sd_status sd__composite_mc_planes(sd_model *m, sd_expr **M, sd_expr **C);

/* line_frames.c: m on frames along its joint axes (the modified
 * Denavit-Hartenberg frames of its axis lines, bodies re-expressed in them):
 * the same dynamics, with every joint a rotation about or translation along
 * z and the constant transforms between joints elementary.  A copy sharing
 * everything but frames and bodies with m; NULL where some geometry or
 * inertia of m is not a number (or on error: see the context's status).
 * For the recursions above; free with sd__line_frames_free. */
sd_model *sd__line_frames(sd_model *m);
void sd__line_frames_free(sd_model *lf);
/* lf (an sd__line_frames copy) with its bodies regrouped: at most one
 * body a frame, with moments (model_internal.h) and mass 0 where no
 * joint's motion sees it, the same M, C, G and tau (line_frames.c).
 * second: the part each rotation cannot see is taken where it zeroes a
 * second moment (int z^2 dm: for sd__rnea_moments), else where it zeroes
 * an inertia (Ibar_yy: for sd__composite_mc).  Built on the first call,
 * owned and freed by lf; NULL for NULL or on error.  Only for the
 * recursions: sd__rnea, sd__rnea_moments, sd__composite_mc. */
sd_model *sd__regrouped(sd_model *lf, int second);

#endif
