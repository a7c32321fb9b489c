/*
 * src/lagrange/frames.c -- elementary rotations and vector products
 * (frames.h).
 */
#include "lagrange/frames.h"

#include <string.h>

void sd__local_rot(sd_ctx *ctx, const sd_xform *x, sd_expr *L[9], sd_expr *axis[3])
{
    sd_expr *c = sd_expr_cos(ctx, x->amount), *s = sd_expr_sin(ctx, x->amount);
    sd_expr *z = sd_expr_int(ctx, 0), *one = sd_expr_int(ctx, 1), *ms = sd_expr_neg(ctx, s);
    int r, k;
    for (k = 0; k < 9; k++) L[k] = z;
    for (k = 0; k < 3; k++) axis[k] = z;
    switch (x->kind) {
    case SD_ROT_X:
        L[0] = one, L[4] = c, L[5] = ms, L[7] = s, L[8] = c;
        axis[0] = one;
        break;
    case SD_ROT_Y:
        L[0] = c, L[2] = s, L[4] = one, L[6] = ms, L[8] = c;
        axis[1] = one;
        break;
    case SD_ROT_Z:
        L[0] = c, L[1] = ms, L[3] = s, L[4] = c, L[8] = one;
        axis[2] = one;
        break;
    default: { /* Rodrigues: c I + s [u]x + (1 - c) u u^T */
        sd_expr *const *u = x->axis;
        sd_expr *omc = sd_expr_sub(ctx, one, c);
        sd_expr *cross[9];
        cross[0] = z, cross[1] = sd_expr_neg(ctx, u[2]), cross[2] = u[1];
        cross[3] = u[2], cross[4] = z, cross[5] = sd_expr_neg(ctx, u[0]);
        cross[6] = sd_expr_neg(ctx, u[1]), cross[7] = u[0], cross[8] = z;
        for (r = 0; r < 3; r++)
            for (k = 0; k < 3; k++) {
                sd_expr *t[3];
                t[0] = r == k ? c : z;
                t[1] = sd_expr_mul(ctx, s, cross[r * 3 + k]);
                t[2] = sd_expr_mul_n(ctx, 3, (sd_expr *[]){omc, u[r], u[k]});
                L[r * 3 + k] = sd_expr_add_n(ctx, 3, t);
            }
        for (k = 0; k < 3; k++) axis[k] = u[k];
    }
    }
}

sd_expr *sd__dot3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b)
{
    sd_expr *t[3];
    int k;
    for (k = 0; k < 3; k++) t[k] = sd_expr_mul(ctx, a[k], b[k]);
    return sd_expr_add_n(ctx, 3, t);
}

void sd__cross3(sd_ctx *ctx, sd_expr *const *a, sd_expr *const *b, sd_expr **out)
{
    sd_expr *r[3];
    r[0] = sd_expr_sub(ctx, sd_expr_mul(ctx, a[1], b[2]), sd_expr_mul(ctx, a[2], b[1]));
    r[1] = sd_expr_sub(ctx, sd_expr_mul(ctx, a[2], b[0]), sd_expr_mul(ctx, a[0], b[2]));
    r[2] = sd_expr_sub(ctx, sd_expr_mul(ctx, a[0], b[1]), sd_expr_mul(ctx, a[1], b[0]));
    memcpy(out, r, sizeof r);
}
