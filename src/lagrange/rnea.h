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

/* Local rotation matrix L (row-major; parent coordinates = L * child
 * coordinates) and unit axis of an elementary rotation. */
void sd__local_rot(sd_ctx *ctx, const sd_xform *x, sd_expr *L[9], sd_expr *axis[3]);

/* a . b and a x b of 3-vectors of expressions (out may alias a or b);
 * shared with src/ident. */
sd_expr *sd__dot3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b);
void sd__cross3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b, sd_expr **out);

#endif
