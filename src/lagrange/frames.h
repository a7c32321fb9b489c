/*
 * src/lagrange/frames.h -- the frame algebra shared by the Euler-Lagrange
 * derivation (derive.c) and the Newton-Euler recursion (rnea.c): defined
 * once here (frames.c) instead of in one of its users.
 */
#ifndef SYMDYN_LAGRANGE_FRAMES_H
#define SYMDYN_LAGRANGE_FRAMES_H

#include "symdyn/model.h"

/* Local rotation matrix L (row-major; parent coordinates = L * child
 * coordinates) and unit axis of an elementary rotation. */
void sd__local_rot(sd_ctx *ctx, const sd_xform *x, sd_expr *L[9], sd_expr *axis[3]);

/* a . b and a x b of 3-vectors of expressions (out may alias a or b);
 * shared with the regressor and kinematics layers (src/ident,
 * src/kinematics). */
sd_expr *sd__dot3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b);
void sd__cross3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b, sd_expr **out);

#endif
