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

#endif
