/* app.c -- a program using the installed library: builds the lecture's
 * pendulum (example 2: point mass m at (l cos q, l sin q), gravity -g along
 * y, viscous friction F) through the API, derives it and checks
 * M = m l^2 and G = m g l cos q numerically.  Exit 0 on success. */
#include <math.h>
#include <stdio.h>

#include <symdyn/symdyn.h>

int main(void)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m;
    sd_dynamics *d;
    sd_expr *q, *mass, *l, *g, *F, *pos[3], *grav[3], *syms[4];
    double vals[4] = {2.0, 0.5, 9.81, 0.3}, M = 0, G = 0;
    int ok = 1;

    if (sd_version() != SD_VERSION_NUMBER) {
        fprintf(stderr, "header %s and library %s differ\n", SD_VERSION_STRING,
                sd_version_string());
        return 1;
    }
    m = sd_model_new(ctx, "pendulum");
    if (!m || sd_model_add_coord(m, "q", SD_REVOLUTE) != 0) {
        fprintf(stderr, "model: %s\n", sd_ctx_errmsg(ctx));
        return 1;
    }
    q = sd_model_q(m, 0);
    mass = sd_model_add_param(m, "m", 1, 1.0);
    l = sd_model_add_param(m, "l", 1, 1.0);
    g = sd_model_add_param(m, "g", 1, 9.81);
    F = sd_model_add_param(m, "F", 0, 0.0);
    pos[0] = sd_expr_mul(ctx, l, sd_expr_cos(ctx, q));
    pos[1] = sd_expr_mul(ctx, l, sd_expr_sin(ctx, q));
    pos[2] = sd_expr_int(ctx, 0);
    grav[0] = sd_expr_int(ctx, 0);
    grav[1] = sd_expr_neg(ctx, g);
    grav[2] = sd_expr_int(ctx, 0);
    if (sd_model_set_gravity(m, grav) != SD_OK ||
        sd_model_add_point_mass(m, "bob", mass, pos) != SD_OK ||
        sd_model_add_viscous(m, 0, F) != SD_OK) {
        fprintf(stderr, "model: %s\n", sd_ctx_errmsg(ctx));
        return 1;
    }
    d = sd_model_derive(m, NULL);
    if (!d) {
        fprintf(stderr, "derive: %s\n", sd_ctx_errmsg(ctx));
        return 1;
    }
    syms[0] = mass;
    syms[1] = l;
    syms[2] = g;
    syms[3] = q;
    vals[3] = 0.7;
    if (sd_expr_eval(ctx, d->M[0], 4, syms, vals, &M) != SD_OK ||
        sd_expr_eval(ctx, d->G[0], 4, syms, vals, &G) != SD_OK) {
        fprintf(stderr, "eval: %s\n", sd_ctx_errmsg(ctx));
        ok = 0;
    } else {
        double M_ref = 2.0 * 0.5 * 0.5, G_ref = 2.0 * 9.81 * 0.5 * cos(0.7);
        if (fabs(M - M_ref) > 1e-12 || fabs(G - G_ref) > 1e-12) {
            fprintf(stderr, "M = %.17g (want %.17g), G = %.17g (want %.17g)\n", M, M_ref, G,
                    G_ref);
            ok = 0;
        }
    }
    printf("symdyn %s: pendulum M = %.6f, G = %.6f: %s\n", sd_version_string(), M, G,
           ok ? "ok" : "WRONG");
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    return ok ? 0 : 1;
}
