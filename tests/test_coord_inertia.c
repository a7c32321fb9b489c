/* tests/test_coord_inertia.c -- models whose inertial data depend on a
 * coordinate (issue 11, item 1).
 *
 * The Newton-Euler recursion takes masses, centres of mass, inertias, point
 * masses, motor data, rotation axes and gravity as constants; where one of
 * them depends on a coordinate, the derivation must give the Euler-Lagrange
 * equations instead.  For each model of the family:
 *   - tau_i equals the Euler-Lagrange residual d/dt dL/dqd_i - dL/dq_i + D_i
 *     (symbolically), M equals the Hessian of T in the velocities and G
 *     equals dU/dq (definitions, independent of the form derive() chose);
 *   - the generated header, compiled and run, gives inverse_dynamics and
 *     mass_matrix equal to the residual and the Hessian evaluated here at
 *     a few states (relative 1e-10);
 * and the issue's example prints the right tau through `text`.  A rotation
 * about a moving axis is also compared with the same rigid body made of six
 * masses, whose kinetic energy depends on positions only. */
#define _POSIX_C_SOURCE 200809L
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

#include "symdyn/symdyn.h"
#include "test.h"

#define HEAD "coord q r\nparam l = 1\nparam m = 2\ngravity 0, -9.81, 0\n"
static const struct {
    const char *name;
    const char *text;
} family[] = {
    {"com", HEAD "frame f : rotz(q) transx(l)\nbody b frame f mass 1 com r, 0, 0\n"},
    {"mass", HEAD "frame f : rotz(q) transx(l)\nbody b frame f mass m*(1 + r^2) com 1/2, 0, 0\n"
             "body c frame f mass 1 com 0, r, 0\n"},
    {"inertia", HEAD "frame f : rotz(q)\nframe g parent f : rotx(r)\n"
                "body b frame g mass 1 com l, 0, 0 inertia 1 + r^2, 2, 1 + sin(q)^2, 0, 0, 0\n"},
    {"point", HEAD "point p mass m + sin(q) at l*cos(q) + r, l*sin(q), 0\n"
              "point s mass 1 at r, 0, 0\n"},
    {"motor", HEAD "frame f : rotz(q) transx(l)\nbody b frame f mass 1 com 1, 0, 0\n"
              "point s mass 1 at r, 0, 0\nmotor q inertia 1 + r^2 ratio 2 + sin(r)\n"
              "motor r inertia m ratio 3 + cos(q)\n"},
    {"axis", HEAD "frame f : rot(cos(r), sin(r), 0, q)\n"
             "body b frame f mass 1 com 0, l, 0 inertia 1, 2, 3, 0, 0, 0\n"
             "point s mass 1 at r, 0, 0\n"},
    {"gravity", "coord q r\nparam l = 1\ngravity 0, -9.81 - r, sin(q)\n"
                "frame f : rotz(q) transx(l)\nbody b frame f mass 1 com 1/2, 0, 0\n"
                "point s mass 1 at r, 0, r\n"},
};

#define NSTATES 4
static double state_value(int s, int kind, size_t i)
{
    return 0.3 + 0.7 * s - 0.45 * (double)i + 0.25 * kind - (s == 2 ? 2.0 : 0.0);
}

/* Values of the symbols at state s: q, qd, qdd, then the parameters. */
static size_t fill_state(const sd_model *m, int s, sd_expr **syms, double *vals)
{
    size_t n = sd_model_ncoords(m), i, k = 0;
    for (i = 0; i < n; i++) {
        syms[k] = sd_model_q(m, i), vals[k++] = state_value(s, 0, i);
        syms[k] = sd_model_qd(m, i), vals[k++] = state_value(s, 1, i);
        syms[k] = sd_model_qdd(m, i), vals[k++] = state_value(s, 2, i);
    }
    for (i = 0; i < sd_model_nparams(m); i++) {
        syms[k] = sd_model_param(m, i);
        if (!sd_model_param_default(m, i, &vals[k])) vals[k] = 0;
        k++;
    }
    return k;
}

/* Compiles the header with a driver printing tau and M at the states of
 * state_value; returns its output (free()), or NULL. */
static char *run_header(const char *dir, const char *hdr, size_t hlen, size_t n)
{
    char path[512], cmd[2048];
    const char *cc = getenv("CC");
    FILE *f;
    size_t len;
    snprintf(path, sizeof path, "%s/h.h", dir);
    f = fopen(path, "wb");
    if (!f || fwrite(hdr, 1, hlen, f) != hlen || fclose(f) != 0) return NULL;
    snprintf(path, sizeof path, "%s/drv.c", dir);
    f = fopen(path, "wb");
    if (!f) return NULL;
    fprintf(f,
            "#include <stdio.h>\n#include \"h.h\"\n"
            "int main(void) {\n  cd_params p; double q[%zu], qd[%zu], qdd[%zu], t[%zu], M[%zu];\n"
            "  int s; unsigned i;\n  cd_default_params(&p);\n"
            "  for (s = 0; s < %d; s++) {\n    for (i = 0; i < %zu; i++) {\n"
            "      q[i] = 0.3 + 0.7 * s - 0.45 * i - (s == 2 ? 2.0 : 0.0);\n"
            "      qd[i] = q[i] + 0.25; qdd[i] = q[i] + 0.5;\n    }\n"
            "    cd_inverse_dynamics(&p, q, qd, qdd, t);\n    cd_mass_matrix(&p, q, M);\n"
            "    for (i = 0; i < %zu; i++) printf(\"%%.17g\\n\", t[i]);\n"
            "    for (i = 0; i < %zu; i++) printf(\"%%.17g\\n\", M[i]);\n  }\n  return 0;\n}\n",
            n, n, n, n, n * n, NSTATES, n, n, n * n);
    if (fclose(f) != 0) return NULL;
    snprintf(cmd, sizeof cmd,
             "cd '%s' && %s -std=c99 -O2 -Wall -Wextra -Werror -o drv drv.c -lm && ./drv > out.txt",
             dir, cc && *cc ? cc : "cc");
    if (system(cmd) != 0) return NULL;
    snprintf(path, sizeof path, "%s/out.txt", dir);
    return test_read_file(path, &len);
}

static void check_model(const char *name, const char *text, const char *dir)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = ctx ? sd_model_read(ctx, name, text, strlen(text)) : NULL;
    sd_derive_opts opts = {1, 0};
    sd_dynamics *d = m ? sd_model_derive(m, &opts) : NULL;
    sd_codegen_opts copts = {.prefix = "cd"};
    sd_expr *syms[64];
    double vals[64];
    size_t n, i, j, nsyms;
    sd_buf hb;
    CHECK_MSG(d != NULL, "%s: %s", name, ctx ? sd_ctx_errmsg(ctx) : "no context");
    if (!d) {
        sd_model_free(m);
        sd_ctx_free(ctx);
        return;
    }
    n = d->n;
    sd_expr **res = calloc(n, sizeof *res), **hess = calloc(n * n, sizeof *hess);
    for (i = 0; i < n; i++) {
        res[i] = sd_dynamics_el_residual(d, i);
        CHECK_MSG(sd_expr_equal(ctx, d->tau[i], res[i]) == 1, "%s: tau[%zu] is not the residual",
                  name, i + 1);
        CHECK_MSG(sd_expr_equal(ctx, d->G[i], sd_expr_diff(ctx, d->U, d->q[i])) == 1,
                  "%s: G[%zu] != dU/dq", name, i + 1);
        for (j = 0; j < n; j++) {
            hess[i * n + j] = sd_expr_diff(ctx, sd_expr_diff(ctx, d->T, d->qd[i]), d->qd[j]);
            CHECK_MSG(sd_expr_equal(ctx, d->M[i * n + j], hess[i * n + j]) == 1,
                      "%s: M[%zu,%zu] is not d2T/dqd2", name, i + 1, j + 1);
        }
    }
    sd_buf_init(&hb, ctx);
    CHECK(sd_codegen_c(d, &copts, &hb) == SD_OK);
    char *out = hb.data ? run_header(dir, hb.data, hb.len, n) : NULL;
    CHECK_MSG(out != NULL, "%s: the header did not compile or run", name);
    if (out) {
        char *p = out;
        int s;
        for (s = 0; s < NSTATES; s++) {
            double want, got;
            nsyms = fill_state(m, s, syms, vals);
            for (i = 0; i < n + n * n; i++) {
                sd_expr *e = i < n ? res[i] : hess[i - n];
                got = strtod(p, &p);
                CHECK(sd_expr_eval(ctx, e, nsyms, syms, vals, &want) == SD_OK);
                CHECK_MSG(fabs(got - want) <= 1e-10 * (1 + fabs(want)),
                          "%s: state %d, %s[%zu]: header %.17g, residual %.17g", name, s,
                          i < n ? "tau" : "M", i < n ? i : i - n, got, want);
            }
        }
        free(out);
    }
    sd_buf_free(&hb);
    free(res);
    free(hess);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(coordinate_dependent_family)
{
    char dir[] = "/tmp/symdyn_coordinertia_XXXXXX";
    size_t k;
    if (!mkdtemp(dir)) {
        CHECK_MSG(0, "mkdtemp failed");
        return;
    }
    for (k = 0; k < sizeof family / sizeof family[0]; k++)
        check_model(family[k].name, family[k].text, dir);
    CHECK_MSG(test_rmtree(dir) == 0, "cannot remove %s", dir);
}

/* The issue's example through the CLI: tau_r = r_ddot + 9.81 sin q - (l + r) q_dot^2
 * (it was 0). */
TEST(issue_example_text)
{
    const char *cli = getenv("SYMDYN_CLI");
    char dir[] = "/tmp/symdyn_coordcom_XXXXXX", path[600], cmd[1600];
    const char *text = family[0].text;
    FILE *f;
    size_t len;
    CHECK(cli != NULL);
    if (!cli || !mkdtemp(dir)) {
        CHECK_MSG(cli == NULL, "mkdtemp failed");
        return;
    }
    snprintf(path, sizeof path, "%s/com.sdm", dir);
    f = fopen(path, "wb");
    CHECK(f && fputs(text, f) >= 0 && fclose(f) == 0);
    snprintf(cmd, sizeof cmd, "'%s' text '%s' > '%s.out'", cli, path, path);
    CHECK(system(cmd) == 0);
    snprintf(cmd, sizeof cmd, "%s.out", path);
    char *out = test_read_file(cmd, &len);
    CHECK(out != NULL);
    if (out) {
        CHECK_MSG(strstr(out, "tau[2] = r_ddot + 981/100*sin(q) - l*q_dot^2 - q_dot^2*r\n") != NULL,
                  "%s", out);
        CHECK_MSG(strstr(out, "M[2,2] = 1\n") != NULL, "%s", out);
        free(out);
    }
    CHECK_MSG(test_rmtree(dir) == 0, "cannot remove %s", dir);
}

/* A rigid body rotating about an axis that depends on a coordinate against
 * the same body as six masses (1 at +-e_x, 2 at +-2 e_y, 3 at +-e_z), whose
 * kinetic energy comes from their positions alone, not from the frame's
 * angular velocity. */
TEST(moving_axis_rigid_body)
{
    static const char masses[] =
        "coord q r\nframe f : rot(cos(r), sin(r), 0, q)\n"
        "body x1 frame f mass 1 com 1, 0, 0\nbody x2 frame f mass 1 com -1, 0, 0\n"
        "body y1 frame f mass 2 com 0, 2, 0\nbody y2 frame f mass 2 com 0, -2, 0\n"
        "body z1 frame f mass 3 com 0, 0, 1\nbody z2 frame f mass 3 com 0, 0, -1\n";
    /* about x the masses off the x axis: 2*2*2^2 + 2*3*1^2 = 22; y: 2 + 6; z: 2 + 16 */
    static const char body2[] =
        "coord q r\nframe f : rot(cos(r), sin(r), 0, q)\n"
        "body b frame f mass 12 inertia 22, 8, 18, 0, 0, 0\n";
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *a = sd_model_read(ctx, "body", body2, sizeof body2 - 1);
    sd_model *b = sd_model_read(ctx, "masses", masses, sizeof masses - 1);
    sd_dynamics *da = a ? sd_model_derive(a, NULL) : NULL, *db = b ? sd_model_derive(b, NULL) : NULL;
    size_t i;
    CHECK_MSG(da && db, "%s", sd_ctx_errmsg(ctx));
    if (da && db) {
        /* the two models have their own symbols of the same names: compare
         * after renaming b's coordinates to a's */
        sd_expr *from[4] = {db->q[0], db->q[1], db->qd[0], db->qd[1]};
        sd_expr *to[4] = {da->q[0], da->q[1], da->qd[0], da->qd[1]};
        CHECK(sd_expr_equal(ctx, da->T, sd_expr_subs(ctx, db->T, 4, from, to)) == 1);
        for (i = 0; i < 4; i++)
            CHECK_MSG(sd_expr_equal(ctx, da->M[i], sd_expr_subs(ctx, db->M[i], 4, from, to)) == 1,
                      "M entry %zu", i);
    }
    sd_dynamics_free(da);
    sd_dynamics_free(db);
    sd_model_free(a);
    sd_model_free(b);
    sd_ctx_free(ctx);
}

int main(void)
{
    RUN(coordinate_dependent_family);
    RUN(issue_example_text);
    RUN(moving_axis_rigid_body);
    return TEST_REPORT();
}
