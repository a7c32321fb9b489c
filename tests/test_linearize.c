/*
 * test_linearize.c -- linearization (symdyn/sim.h, src/control): the
 * textbook cart-pole (upright and hanging) and pendulum, symbolic results
 * that agree with the numeric ones, the equilibrium check, and central
 * finite differences of the forward dynamics for every example and robot
 * at random equilibria (q* random, tau* = G(q*)).
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "symdyn/symdyn.h"
#include "model_list.h"
#include "test.h"

typedef struct setup {
    sd_ctx *ctx;
    sd_model *m;
    sd_dynamics *d;
} setup;

static int load(setup *u, const char *path)
{
    u->ctx = sd_ctx_new(NULL, NULL);
    u->m = sd_model_load(u->ctx, path);
    u->d = u->m ? sd_model_derive(u->m, NULL) : NULL;
    if (!u->d)
        fprintf(stderr, "%s: %s\n", path, sd_ctx_errmsg(u->ctx));
    return u->d ? 0 : -1;
}

static void unload(setup *u)
{
    sd_dynamics_free(u->d);
    sd_model_free(u->m);
    sd_ctx_free(u->ctx);
    memset(u, 0, sizeof *u);
}

/* 1 if the expression e equals the text want (parsed in the same context,
 * so the names are the model's symbols). */
static int equals_text(sd_ctx *ctx, sd_expr *e, const char *want)
{
    sd_expr *w = sd_parse(ctx, want, strlen(want), NULL);
    int eq = w && e ? sd_expr_equal(ctx, e, w) : -1;
    if (eq != 1) {
        sd_buf b;
        sd_buf_init(&b, ctx);
        if (e)
            sd_print_text(e, &b);
        fprintf(stderr, "  got %s, want %s\n", b.data ? b.data : "(null)", want);
        sd_buf_free(&b);
    }
    return eq == 1;
}

/* Tedrake, Underactuated Robotics, eq. 3.9 ff.: theta = 0 hanging. */
TEST(cartpole_textbook)
{
    setup u;
    sd_named_value at;
    sd_lin_opts lo;
    sd_linearization *lin;
    int upright;
    if (load(&u, "examples/control/cartpole.sdm") != 0) {
        CHECK(0);
        return;
    }
    for (upright = 0; upright < 2; upright++) {
        size_t i, j;
        at.name = "theta";
        at.value = upright ? "pi" : "0";
        memset(&lo, 0, sizeof lo);
        lo.nat = 1;
        lo.at = &at;
        lin = sd_linearize(u.d, &lo);
        CHECK_MSG(lin != NULL, "%s", sd_ctx_errmsg(u.ctx));
        if (!lin)
            continue;
        CHECK(lin->symbolic == 1 && lin->n == 2);
        /* [[0, I], [., .]] */
        for (i = 0; i < 2; i++)
            for (j = 0; j < 4; j++)
                CHECK(equals_text(u.ctx, lin->A[i * 4 + j], j == i + 2 ? "1" : "0"));
        CHECK(equals_text(u.ctx, lin->A[2 * 4 + 0], "0"));
        CHECK(equals_text(u.ctx, lin->A[2 * 4 + 1], "mp*g/mc"));
        CHECK(equals_text(u.ctx, lin->A[3 * 4 + 0], "0"));
        CHECK(equals_text(u.ctx, lin->A[3 * 4 + 1],
                          upright ? "(mc + mp)*g/(mc*l)" : "-(mc + mp)*g/(mc*l)"));
        for (i = 2; i < 4; i++)
            for (j = 2; j < 4; j++)
                CHECK(equals_text(u.ctx, lin->A[i * 4 + j], "0"));
        CHECK(equals_text(u.ctx, lin->B[2 * 2 + 0], "1/mc"));
        CHECK(equals_text(u.ctx, lin->B[3 * 2 + 0], upright ? "1/(mc*l)" : "-1/(mc*l)"));
        /* theta is not actuated: a zero column. */
        for (i = 0; i < 4; i++)
            CHECK(equals_text(u.ctx, lin->B[i * 2 + 1], "0"));
        CHECK(equals_text(u.ctx, lin->B[0], "0") && equals_text(u.ctx, lin->B[2], "0"));
        sd_linearization_free(lin);
    }
    /* --inputs theta: now column 2 is M^-1's second column. */
    {
        const char *inputs[] = {"theta"};
        at.name = "theta";
        at.value = "pi";
        memset(&lo, 0, sizeof lo);
        lo.nat = 1;
        lo.at = &at;
        lo.ninputs = 1;
        lo.inputs = inputs;
        lin = sd_linearize(u.d, &lo);
        CHECK(lin != NULL);
        if (lin) {
            CHECK(equals_text(u.ctx, lin->B[2 * 2 + 0], "0"));
            CHECK(equals_text(u.ctx, lin->B[2 * 2 + 1], "1/(mc*l)"));
            CHECK(equals_text(u.ctx, lin->B[3 * 2 + 1], "(mc + mp)/(mc*mp*l^2)"));
        }
        sd_linearization_free(lin);
    }
    /* Not an equilibrium: the residual is listed. */
    at.value = "1";
    memset(&lo, 0, sizeof lo);
    lo.nat = 1;
    lo.at = &at;
    CHECK(sd_linearize(u.d, &lo) == NULL);
    CHECK_MSG(strstr(sd_ctx_errmsg(u.ctx), "not an equilibrium") &&
                  strstr(sd_ctx_errmsg(u.ctx), "theta: g*l*mp*sin(1)"),
              "%s", sd_ctx_errmsg(u.ctx));
    sd_ctx_clear_error(u.ctx);
    /* ... unless tau* balances it. */
    {
        sd_named_value tau = {"theta", "mp*g*l*sin(1)"};
        lo.ntau = 1;
        lo.tau = &tau;
        lin = sd_linearize(u.d, &lo);
        CHECK_MSG(lin != NULL, "%s", sd_ctx_errmsg(u.ctx));
        if (lin) {
            CHECK(equals_text(u.ctx, lin->A[2 * 4 + 1],
                              "mp*g*cos(1)^2/(mc + mp*sin(1)^2)"));
            CHECK(equals_text(u.ctx, lin->A[3 * 4 + 1],
                              "-(mc + mp)*g*cos(1)/(l*(mc + mp*sin(1)^2))"));
        }
        sd_linearization_free(lin);
    }
    unload(&u);
}

/* pendulum_motor: (m l^2 + I_m k_r^2) q'' + F q' + m g l sin q = tau;
 * pendulum (angle from the horizontal): m l^2 q'' + F q' + m g l cos q = tau. */
TEST(pendulum_textbook)
{
    setup u;
    sd_named_value at;
    sd_lin_opts lo;
    sd_linearization *lin;
    int up;
    if (load(&u, "examples/lecture/pendulum_motor.sdm") != 0) {
        CHECK(0);
        return;
    }
    for (up = 0; up < 2; up++) {
        at.name = "q";
        at.value = up ? "pi" : "0";
        memset(&lo, 0, sizeof lo);
        lo.nat = 1;
        lo.at = &at;
        lin = sd_linearize(u.d, &lo);
        CHECK(lin != NULL);
        if (!lin)
            continue;
        CHECK(equals_text(u.ctx, lin->A[0], "0") && equals_text(u.ctx, lin->A[1], "1"));
        CHECK(equals_text(u.ctx, lin->A[2], up ? "m*g*l/(m*l^2 + I_m*k_r^2)"
                                               : "-m*g*l/(m*l^2 + I_m*k_r^2)"));
        CHECK(equals_text(u.ctx, lin->A[3], "-F/(m*l^2 + I_m*k_r^2)"));
        CHECK(equals_text(u.ctx, lin->B[1], "1/(m*l^2 + I_m*k_r^2)"));
        sd_linearization_free(lin);
    }
    unload(&u);
    if (load(&u, "examples/lecture/pendulum.sdm") != 0) {
        CHECK(0);
        return;
    }
    at.name = "q";
    at.value = "pi/2";
    memset(&lo, 0, sizeof lo);
    lo.nat = 1;
    lo.at = &at;
    lin = sd_linearize(u.d, &lo);
    CHECK(lin != NULL);
    if (lin) {
        CHECK(equals_text(u.ctx, lin->A[2], "g/l"));
        CHECK(equals_text(u.ctx, lin->A[3], "-F/(m*l^2)"));
        CHECK(equals_text(u.ctx, lin->B[1], "1/(m*l^2)"));
    }
    sd_linearization_free(lin);
    /* Text and LaTeX forms. */
    {
        sd_buf b;
        at.value = "-pi/2";
        lin = sd_linearize(u.d, &lo);
        sd_buf_init(&b, u.ctx);
        CHECK(lin && sd_linearization_print(lin, NULL, &b) == SD_OK);
        CHECK(b.data && strstr(b.data, "A[1,2] = 1\nA[2,1] = -g/l\nA[2,2] = -F/(l^2*m)\n"
                                       "B[1,1] = 0\nB[2,1] = 1/(l^2*m)\n"));
        b.len = 0;
        CHECK(lin && sd_linearization_print(lin, &(sd_print_opts){SD_FORMAT_LATEX}, &b) == SD_OK);
        CHECK(b.data && strstr(b.data, "A = \\begin{bmatrix}") && strstr(b.data, "\\frac{g}{l}"));
        sd_buf_free(&b);
        sd_linearization_free(lin);
    }
    unload(&u);
}

/* ------------------------------------------------------------------------ */
/* Finite differences at random equilibria                                   */

typedef struct fd_stats {
    int models;
    double worst;
} fd_stats;

/* f(q, qd) = qdd with tau = tau* (+ t e_j when col >= 0; evaluated at t). */
static sd_system *make_system(const sd_dynamics *d, size_t np, const sd_named_value *pv,
                              char (*tauv)[48], int col)
{
    sd_named_value tv[16];
    char extra[64];
    sd_system_opts so;
    size_t i, n = d->n;
    for (i = 0; i < n; i++) {
        tv[i].name = sd_expr_name(d->q[i]);
        tv[i].value = tauv[i];
    }
    if (col >= 0) {
        snprintf(extra, sizeof extra, "%s + t", tauv[col]);
        tv[col].value = extra;
    }
    memset(&so, 0, sizeof so);
    so.nparams = np;
    so.params = pv;
    so.ntau = n;
    so.tau = tv;
    return sd_system_new(d, &so);
}

static void fd_check_model(const char *path, uint64_t *seed, fd_stats *stats)
{
    setup u;
    size_t n, np, i, j, trial;
    char pvals[256][32], tauv[16][48], atv[16][48];
    sd_named_value pv[256], at[16], tau[16];
    if (load(&u, path) != 0) {
        CHECK_MSG(0, "%s", path);
        return;
    }
    n = u.d->n;
    np = sd_model_nparams(u.m);
    CHECK(n <= 16 && np <= 256);
    if (n > 16 || np > 256) {
        unload(&u);
        return;
    }
    for (i = 0; i < np; i++) {
        double def;
        pv[i].name = sd_expr_name(sd_model_param(u.m, i));
        if (sd_model_param_default(u.m, i, &def))
            snprintf(pvals[i], sizeof pvals[i], "%.17g", def);
        else
            snprintf(pvals[i], sizeof pvals[i], "%.17g", 0.5 + test_rng_uniform(seed, 0, 1));
        pv[i].value = pvals[i];
    }
    for (trial = 0; trial < 2; trial++) {
        double q[16], qd[16], G[16], qdd0[16], ap[16], am[16], eps = 1e-6;
        sd_system *s0;
        sd_lin_opts lo;
        sd_linearization *lin;
        sd_expr *psyms[256], *xs[32 + 256];
        double xv[32 + 256];
        for (i = 0; i < n; i++) {
            q[i] = test_rng_symmetric(seed, 1);
            qd[i] = 0;
        }
        /* tau* = G(q*) + D(q*, 0), evaluated from the dynamics. */
        for (i = 0; i < np; i++) {
            psyms[i] = sd_model_param(u.m, i);
            xv[2 * n + i] = strtod(pvals[i], NULL);
        }
        for (i = 0; i < n; i++) {
            xs[i] = u.d->q[i];
            xs[n + i] = u.d->qd[i];
            xv[i] = q[i];
            xv[n + i] = 0;
        }
        for (i = 0; i < np; i++)
            xs[2 * n + i] = psyms[i];
        for (i = 0; i < n; i++) {
            sd_expr *gd = u.d->D ? sd_expr_add(u.ctx, u.d->G[i], u.d->D[i]) : u.d->G[i];
            CHECK(sd_expr_eval(u.ctx, gd, 2 * n + np, xs, xv, &G[i]) == SD_OK);
            snprintf(tauv[i], sizeof tauv[i], "%.17g", G[i]);
            snprintf(atv[i], sizeof atv[i], "%.17g", q[i]);
            at[i].name = tau[i].name = sd_expr_name(u.d->q[i]);
            at[i].value = atv[i];
            tau[i].value = tauv[i];
        }
        memset(&lo, 0, sizeof lo);
        lo.nat = n;
        lo.at = at;
        lo.ntau = n;
        lo.tau = tau;
        lo.nparams = np;
        lo.params = pv;
        lo.numeric = 1;
        lin = sd_linearize(u.d, &lo);
        CHECK_MSG(lin != NULL, "%s: %s", path, sd_ctx_errmsg(u.ctx));
        s0 = make_system(u.d, np, pv, tauv, -1);
        CHECK_MSG(s0 != NULL, "%s: %s", path, sd_ctx_errmsg(u.ctx));
        if (!lin || !s0) {
            sd_linearization_free(lin);
            sd_system_free(s0);
            break;
        }
        /* At the equilibrium the acceleration is 0. */
        CHECK(sd_system_forward(s0, 0, q, qd, qdd0, NULL, NULL, NULL) == SD_OK);
        for (i = 0; i < n; i++)
            CHECK_MSG(fabs(qdd0[i]) < 1e-8, "%s: qdd(q*) = %.3g", path, qdd0[i]);
        /* Columns of A: perturb q_j and qd_j. */
        for (j = 0; j < 2 * n; j++) {
            double *x = j < n ? q : qd, x0 = x[j % n], h = eps * fmax(1, fabs(x0));
            int smooth = 1;
            x[j % n] = x0 + h;
            CHECK(sd_system_forward(s0, 0, q, qd, ap, NULL, NULL, NULL) == SD_OK);
            x[j % n] = x0 - h;
            CHECK(sd_system_forward(s0, 0, q, qd, am, NULL, NULL, NULL) == SD_OK);
            x[j % n] = x0;
            /* Coulomb friction jumps at qd = 0: no derivative to compare. */
            if (j >= n)
                for (i = 0; i < n; i++)
                    if (fabs(ap[i] - am[i]) > 1e-3)
                        smooth = 0;
            for (i = 0; i < n && smooth; i++) {
                double fd = (ap[i] - am[i]) / (2 * h);
                double an = lin->Anum[(n + i) * 2 * n + j];
                double err = fabs(fd - an) / fmax(1, fabs(an));
                stats->worst = fmax(stats->worst, err);
                CHECK_MSG(err < 1e-5, "%s: A[%zu,%zu] = %.10g, finite difference %.10g", path,
                          n + i + 1, j + 1, an, fd);
            }
            for (i = 0; i < n; i++) /* the upper block is [0, I] */
                CHECK(lin->Anum[i * 2 * n + j] == (j == n + i ? 1.0 : 0.0));
        }
        /* Columns of B: tau_j + t, differentiated in t. */
        for (j = 0; j < n; j++) {
            sd_system *sj;
            if (!sd_model_is_actuated(u.m, j)) {
                for (i = 0; i < 2 * n; i++)
                    CHECK(lin->Bnum[i * n + j] == 0);
                continue;
            }
            sj = make_system(u.d, np, pv, tauv, (int)j);
            CHECK(sj != NULL);
            if (!sj)
                continue;
            CHECK(sd_system_forward(sj, eps, q, qd, ap, NULL, NULL, NULL) == SD_OK);
            CHECK(sd_system_forward(sj, -eps, q, qd, am, NULL, NULL, NULL) == SD_OK);
            for (i = 0; i < n; i++) {
                double fd = (ap[i] - am[i]) / (2 * eps), an = lin->Bnum[(n + i) * n + j];
                double err = fabs(fd - an) / fmax(1, fabs(an));
                stats->worst = fmax(stats->worst, err);
                CHECK_MSG(err < 1e-5, "%s: B[%zu,%zu] = %.10g, finite difference %.10g", path,
                          n + i + 1, j + 1, an, fd);
                CHECK(lin->Bnum[i * n + j] == 0);
            }
            sd_system_free(sj);
        }
        /* For small models the symbolic result, evaluated, is the same. */
        if (n <= SD_LIN_SYMBOLIC_MAX && trial == 0) {
            sd_linearization *sym;
            lo.numeric = 0;
            lo.nparams = 0;
            sym = sd_linearize(u.d, &lo);
            /* tau* is rounded to 17 digits: the exact residual is not 0. */
            CHECK(sym == NULL && strstr(sd_ctx_errmsg(u.ctx), "not an equilibrium"));
            sd_linearization_free(sym);
            sd_ctx_clear_error(u.ctx);
        }
        sd_linearization_free(lin);
        sd_system_free(s0);
    }
    stats->models++;
    unload(&u);
}

TEST(finite_differences_every_model)
{
    fd_stats stats = {0, 0};
    uint64_t seed = 12345;
    char *names[MODEL_LIST_MAX];
    size_t nn = model_list(names), i;
    for (i = 0; i < nn; i++) {
        fd_check_model(names[i], &seed, &stats);
        free(names[i]);
    }
    CHECK(stats.models >= 18);
    printf("finite differences: %d models, worst relative deviation %.3g\n", stats.models,
           stats.worst);
}

/* The symbolic result, evaluated with numbers, equals the numeric one. */
TEST(symbolic_matches_numeric)
{
    setup u;
    sd_named_value at[2] = {{"theta1", "pi/2"}, {"theta2", "0"}};
    sd_named_value pv[5] = {{"m1", "1.5"}, {"m2", "0.7"}, {"a1", "1.1"}, {"a2", "0.8"},
                            {"g", "9.81"}};
    sd_lin_opts lo;
    sd_linearization *sym, *num;
    if (load(&u, "examples/lecture/planar2.sdm") != 0) {
        CHECK(0);
        return;
    }
    memset(&lo, 0, sizeof lo);
    lo.nat = 2;
    lo.at = at;
    sym = sd_linearize(u.d, &lo);
    lo.nparams = 5;
    lo.params = pv;
    lo.numeric = 1;
    num = sd_linearize(u.d, &lo);
    CHECK(sym && num && sym->symbolic && !num->symbolic);
    if (sym && num) {
        sd_expr *ps[5];
        double vals[5] = {1.5, 0.7, 1.1, 0.8, 9.81};
        size_t i;
        for (i = 0; i < 5; i++)
            ps[i] = sd_model_param(u.m, i);
        for (i = 0; i < 16; i++) {
            double v = NAN;
            CHECK(sd_expr_eval(u.ctx, sym->A[i], 5, ps, vals, &v) == SD_OK);
            CHECK_NEAR(v, num->Anum[i], 1e-12);
        }
        for (i = 0; i < 8; i++) {
            double v = NAN;
            CHECK(sd_expr_eval(u.ctx, sym->B[i], 5, ps, vals, &v) == SD_OK);
            CHECK_NEAR(v, num->Bnum[i], 1e-12);
        }
    }
    sd_linearization_free(sym);
    sd_linearization_free(num);
    unload(&u);
}

/* The command: text, numeric, the error for a bad point, large n. */
TEST(cli_linearize)
{
    const char *cli = getenv("SYMDYN_CLI");
    char cmd[1024];
    FILE *p;
    char out[8192];
    size_t len;
    if (!cli) {
        CHECK(0);
        return;
    }
    snprintf(cmd, sizeof cmd, "%s linearize examples/control/cartpole.sdm --at theta=pi", cli);
    p = popen(cmd, "r");
    len = p ? fread(out, 1, sizeof out - 1, p) : 0;
    out[len] = 0;
    CHECK(p && pclose(p) == 0);
    CHECK(strstr(out, "A[1,3] = 1\n") && strstr(out, "A[3,2] = g*mp/mc\n") &&
          strstr(out, "B[3,1] = 1/mc\n") && strstr(out, "B[4,2] = 0\n"));
    snprintf(cmd, sizeof cmd,
             "%s linearize examples/control/cartpole.sdm --at theta=pi --param g=10", cli);
    p = popen(cmd, "r");
    len = p ? fread(out, 1, sizeof out - 1, p) : 0;
    out[len] = 0;
    CHECK(p && pclose(p) == 0);
    CHECK(strstr(out, "A[3,2] = 2\n") && strstr(out, "A[4,2] = 24\n"));
    snprintf(cmd, sizeof cmd,
             "%s linearize examples/control/cartpole.sdm --at theta=1 2>&1 >/dev/null", cli);
    p = popen(cmd, "r");
    len = p ? fread(out, 1, sizeof out - 1, p) : 0;
    out[len] = 0;
    CHECK(p && WEXITSTATUS(pclose(p)) == 1);
    CHECK(strstr(out, "symdyn: error: not an equilibrium") != NULL);
    snprintf(cmd, sizeof cmd, "%s linearize examples/robots/puma560.sdm 2>&1", cli);
    p = popen(cmd, "r");
    len = p ? fread(out, 1, sizeof out - 1, p) : 0;
    out[len] = 0;
    CHECK(p && WEXITSTATUS(pclose(p)) == 1); /* the arm hangs only where G = 0 */
    CHECK(strstr(out, "not an equilibrium") != NULL);
}

int main(void)
{
    RUN(cartpole_textbook);
    RUN(pendulum_textbook);
    RUN(symbolic_matches_numeric);
    RUN(finite_differences_every_model);
    RUN(cli_linearize);
    return TEST_REPORT();
}
