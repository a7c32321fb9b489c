/*
 * src/lagrange/rnea_deriv.h -- the derivatives of tau by the recursion of
 * rnea_deriv.c, exported to the layers above (control, codegen) because
 * they work on the model's frame tree, which only lagrange sees.
 */
#ifndef SYMDYN_LAGRANGE_RNEA_DERIV_H
#define SYMDYN_LAGRANGE_RNEA_DERIV_H

#include "symdyn/model.h"

/* 1 if sd__rnea_derivatives covers m: every transform amount a constant or
 * c q_k + const, no point masses or extra kinetic terms, and masses,
 * centres of mass, inertias, rotor constants, axes and gravity free of the
 * coordinates. */
int sd__rnea_deriv_applies(const sd_model *m);

/* dtau_dq[i*n + j] = d tau_i / d q_j and dtau_dqd likewise (n x n each,
 * n = the coordinates) of tau = M qdd + C qd + G without dissipation (the
 * caller adds dD/dx), for a model where sd__rnea_deriv_applies. */
sd_status sd__rnea_derivatives(const sd_model *m, sd_expr **dtau_dq, sd_expr **dtau_dqd);
/* The same on m's line frames and on them with the inertias regrouped
 * (line_frames.c), both from one copy: equal values, other constants, and
 * often fewer operations.  Pair k (0: line frames, 1: regrouped) goes to
 * out + 2 n^2 k, dtau_dq then dtau_dqd.  Returns the mask of the pairs
 * filled (0 where m has no line frames: some geometry or inertia not a
 * number), -1 on error. */
int sd__rnea_derivatives_lines(const sd_model *m, sd_expr **out);

#endif
