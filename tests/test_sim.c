/*
 * test_sim.c -- forward simulation (symdyn/sim.h, src/sim): energy
 * conservation on the lecture examples, pendulum periods against the
 * closed forms, a damped oscillator against its analytic solution, the
 * double pendulum against an independent long-double integration, the
 * SVG read back as XML, the CSV read back as numbers, the error paths, and
 * the `simulate` command.
 */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "import/xml.h"
#include "symdyn/symdyn.h"
#include "test.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

typedef struct setup {
    sd_ctx *ctx;
    sd_model *m;
    sd_dynamics *d;
    sd_system *s;
} setup;

static void setup_free(setup *u)
{
    sd_system_free(u->s);
    sd_dynamics_free(u->d);
    sd_model_free(u->m);
    sd_ctx_free(u->ctx);
    memset(u, 0, sizeof *u);
}

/* Loads (path) or reads (text) a model, derives it, and builds a system
 * with the given parameters and torques.  Returns 0 on success. */
static int setup_make(setup *u, const char *path, const char *text, size_t np,
                      const sd_named_value *pv, size_t nt, const sd_named_value *tv)
{
    sd_system_opts so;
    memset(u, 0, sizeof *u);
    u->ctx = sd_ctx_new(NULL, NULL);
    u->m = text ? sd_model_read(u->ctx, path, text, strlen(text)) : sd_model_load(u->ctx, path);
    u->d = u->m ? sd_model_derive(u->m, NULL) : NULL;
    memset(&so, 0, sizeof so);
    so.nparams = np;
    so.params = pv;
    so.ntau = nt;
    so.tau = tv;
    u->s = u->d ? sd_system_new(u->d, &so) : NULL;
    if (!u->s)
        fprintf(stderr, "%s: %s\n", path, sd_ctx_errmsg(u->ctx));
    return u->s ? 0 : -1;
}

static double max_drift(const sd_trajectory *tr)
{
    double d = 0;
    size_t k;
    for (k = 0; k < tr->npoints; k++)
        d = fmax(d, fabs(tr->E[k] - tr->E[0]));
    return d;
}

static double energy_scale(const sd_trajectory *tr)
{
    double s = 0;
    size_t k;
    for (k = 0; k < tr->npoints; k++)
        s = fmax(s, fabs(tr->T[k]) + fabs(tr->U[k]));
    return s;
}

/* Every lecture example, made conservative by setting the parameters that
 * occur in the dissipation D to 0 and the others to 1 + i/10: the RK4
 * energy drift shrinks at least like h^4 (16x per halving; linear
 * oscillators do better, h^5), DOPRI5 stays within its tolerance. */
TEST(energy_conservation_lecture)
{
    DIR *dp = opendir("examples/lecture");
    struct dirent *de;
    int nmodels = 0;
    CHECK(dp != NULL);
    while (dp && (de = readdir(dp)) != NULL) {
        char path[512], vals[64][32];
        sd_named_value pv[64];
        size_t len = strlen(de->d_name), np, i, j;
        setup u;
        double q0[8], qd0[8], drift[2];
        int r;
        sd_ctx *ctx;
        if (len < 5 || strcmp(de->d_name + len - 4, ".sdm") != 0)
            continue;
        snprintf(path, sizeof path, "examples/lecture/%s", de->d_name);
        memset(&u, 0, sizeof u);
        u.ctx = ctx = sd_ctx_new(NULL, NULL);
        u.m = sd_model_load(ctx, path);
        u.d = u.m ? sd_model_derive(u.m, NULL) : NULL;
        CHECK_MSG(u.d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
        if (!u.d) {
            setup_free(&u);
            continue;
        }
        np = sd_model_nparams(u.m);
        CHECK(np < 64 && u.d->n <= 8);
        for (i = 0; i < np; i++) {
            sd_expr *p = sd_model_param(u.m, i);
            int in_d = 0;
            for (j = 0; j < u.d->n; j++)
                in_d |= u.d->D && sd_expr_has(ctx, u.d->D[j], p);
            snprintf(vals[i], sizeof vals[i], "%g", in_d ? 0.0 : 1 + 0.1 * (double)i);
            pv[i].name = sd_expr_name(p);
            pv[i].value = vals[i];
        }
        {
            sd_system_opts so;
            memset(&so, 0, sizeof so);
            so.nparams = np;
            so.params = pv;
            u.s = sd_system_new(u.d, &so);
        }
        CHECK_MSG(u.s != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
        if (!u.s) {
            setup_free(&u);
            continue;
        }
        for (i = 0; i < u.d->n; i++) {
            q0[i] = 0.3 + 0.2 * (double)i;
            qd0[i] = 0.5 - 0.3 * (double)i;
        }
        for (r = 0; r < 2; r++) {
            sd_sim_opts o;
            sd_trajectory *tr = NULL;
            memset(&o, 0, sizeof o);
            o.t_end = 2;
            o.h = r ? 0.025 : 0.05;
            CHECK_EQ_INT(sd_system_simulate(u.s, q0, qd0, &o, &tr), SD_OK);
            drift[r] = tr ? max_drift(tr) / energy_scale(tr) : 1;
            sd_trajectory_free(tr);
        }
        /* Below 1e-12 the drift is rounding, and its ratio means nothing. */
        if (drift[0] > 1e-12)
            CHECK_MSG(drift[0] / drift[1] > 12 && drift[0] / drift[1] < 40,
                      "%s: RK4 drift %.3g at h = 0.05, %.3g at h = 0.025 (ratio %.3g)", path,
                      drift[0], drift[1], drift[0] / drift[1]);
        CHECK_MSG(drift[0] < 1e-3, "%s: RK4 drift %.3g", path, drift[0]);
        {
            sd_sim_opts o;
            sd_trajectory *tr = NULL;
            memset(&o, 0, sizeof o);
            o.t_end = 2;
            o.h = 0.01;
            o.method = SD_SIM_DOPRI5;
            o.rtol = 1e-9;
            o.atol = 1e-12;
            CHECK_EQ_INT(sd_system_simulate(u.s, q0, qd0, &o, &tr), SD_OK);
            if (tr) {
                double dr = max_drift(tr) / energy_scale(tr);
                CHECK_MSG(dr < 100 * o.rtol, "%s: DOPRI5 drift %.3g", path, dr);
                printf("%-22s RK4 drift %.3g (h = 0.05), %.3g (h = 0.025), ratio %.1f; "
                       "DOPRI5 %.3g in %zu steps\n",
                       de->d_name, drift[0], drift[1], drift[0] / drift[1], dr, tr->nsteps);
                CHECK(tr->nsteps > 0 && tr->nsteps < tr->npoints);
                CHECK_EQ_INT(tr->npoints, 201);
            }
            sd_trajectory_free(tr);
        }
        setup_free(&u);
        nmodels++;
    }
    if (dp)
        closedir(dp);
    CHECK(nmodels >= 8);
}

/* Downward crossings of q through 0, linearly interpolated; returns the
 * number found. */
static int crossings(const sd_trajectory *tr, double *tc, int max)
{
    size_t k, n2 = 2 * tr->n;
    int nc = 0;
    for (k = 1; k < tr->npoints && nc < max; k++) {
        double a = tr->x[(k - 1) * n2], b = tr->x[k * n2];
        if (a > 0 && b <= 0)
            tc[nc++] = tr->t[k - 1] + (tr->t[k] - tr->t[k - 1]) * a / (a - b);
    }
    return nc;
}

/* K(k) = pi / (2 AGM(1, sqrt(1 - k^2))). */
static double ellip_k(double k)
{
    double a = 1, b = sqrt(1 - k * k);
    int i;
    for (i = 0; i < 40; i++) {
        double an = (a + b) / 2;
        b = sqrt(a * b);
        a = an;
    }
    return M_PI / (2 * a);
}

TEST(pendulum_periods)
{
    static const sd_named_value pv[] = {{"m", "1"},   {"l", "0.7"}, {"g", "9.81"},
                                        {"F", "0"},   {"I_m", "0"}, {"k_r", "0"}};
    setup u;
    double l = 0.7, g = 9.81, amp[2] = {1e-3, 2.5};
    int r;
    if (setup_make(&u, "examples/lecture/pendulum_motor.sdm", NULL, 6, pv, 0, NULL) != 0) {
        CHECK(0);
        return;
    }
    for (r = 0; r < 2; r++) {
        sd_sim_opts o;
        sd_trajectory *tr = NULL;
        double q0 = amp[r], qd0 = 0, tc[4];
        double expect = r == 0 ? 2 * M_PI * sqrt(l / g) : 4 * sqrt(l / g) * ellip_k(sin(q0 / 2));
        memset(&o, 0, sizeof o);
        o.t_end = 2.5 * expect;
        o.h = 1e-3;
        o.method = SD_SIM_DOPRI5;
        o.rtol = 1e-11;
        o.atol = 1e-14;
        CHECK_EQ_INT(sd_system_simulate(u.s, &q0, &qd0, &o, &tr), SD_OK);
        if (tr && crossings(tr, tc, 3) >= 3) {
            double period = (tc[2] - tc[0]) / 2;
            CHECK_MSG(fabs(period - expect) < 1e-7 * expect, "amplitude %g: period %.12g, %.12g",
                      q0, period, expect);
        } else {
            CHECK(0);
        }
        sd_trajectory_free(tr);
    }
    /* Small-angle: the correction 1 + amp^2/16 is below 1e-7, so 2 pi sqrt(l/g)
     * is the reference; large-angle: 2.5 rad lengthens the period by ~50%. */
    CHECK(4 * sqrt(l / g) * ellip_k(sin(1.25)) > 1.4 * 2 * M_PI * sqrt(l / g));
    setup_free(&u);
}

/* m x'' + c x' + k x = 0, underdamped. */
TEST(damped_oscillator_analytic)
{
    static const char model[] = "model damped\ncoord x prismatic\nparam m k c\n"
                                "point p mass m at x, 0, 0\npotential 1/2*k*x^2\n"
                                "friction x viscous c\n";
    static const sd_named_value pv[] = {{"m", "2"}, {"k", "50"}, {"c", "3"}};
    setup u;
    int r;
    double m = 2, k = 50, c = 3, w0 = sqrt(k / m), z = c / (2 * sqrt(k * m)),
           wd = w0 * sqrt(1 - z * z), x0 = 0.4, v0 = -1;
    if (setup_make(&u, "damped.sdm", model, 3, pv, 0, NULL) != 0) {
        CHECK(0);
        return;
    }
    for (r = 0; r < 2; r++) {
        sd_sim_opts o;
        sd_trajectory *tr = NULL;
        double err = 0, bal = 0;
        size_t i;
        memset(&o, 0, sizeof o);
        o.t_end = 3;
        o.h = 1e-3;
        o.method = r ? SD_SIM_DOPRI5 : SD_SIM_RK4;
        o.rtol = 1e-11;
        o.atol = 1e-13;
        CHECK_EQ_INT(sd_system_simulate(u.s, &x0, &v0, &o, &tr), SD_OK);
        if (!tr)
            continue;
        for (i = 0; i < tr->npoints; i++) {
            double t = tr->t[i];
            double x = exp(-z * w0 * t) * (x0 * cos(wd * t) + (v0 + z * w0 * x0) / wd * sin(wd * t));
            err = fmax(err, fabs(tr->x[2 * i] - x));
            bal = fmax(bal, fabs(tr->E[i] - tr->E[0] - tr->W_fric[i] - tr->W_tau[i]));
        }
        CHECK_MSG(err < 1e-9, "%s: max error %.3g", r ? "dopri5" : "rk4", err);
        CHECK_MSG(bal < 1e-8, "energy balance %.3g", bal);
        /* The damper took most of the energy: W_fric ~ -E(0). */
        CHECK(tr->W_fric[tr->npoints - 1] < -0.9 * tr->E[0]);
        sd_trajectory_free(tr);
    }
    setup_free(&u);
}

/* planar2 (angles from the horizontal, theta2 relative) written out by
 * hand and integrated by RK4 in long double with a small step. */
static void planar2_rhs(const long double *y, long double *dy, const long double *p)
{
    long double m1 = p[0], m2 = p[1], a1 = p[2], a2 = p[3], g = p[4];
    long double t1 = y[0], t2 = y[1], w1 = y[2], w2 = y[3];
    long double c2 = cosl(t2), s2 = sinl(t2), c1 = cosl(t1), c12 = cosl(t1 + t2);
    long double M11 = (m1 + m2) * a1 * a1 + m2 * a2 * a2 + 2 * m2 * a1 * a2 * c2;
    long double M12 = m2 * a2 * a2 + m2 * a1 * a2 * c2, M22 = m2 * a2 * a2;
    long double h = -m2 * a1 * a2 * s2;
    long double V1 = h * (2 * w1 * w2 + w2 * w2), V2 = -h * w1 * w1;
    long double G1 = (m1 + m2) * g * a1 * c1 + m2 * g * a2 * c12, G2 = m2 * g * a2 * c12;
    long double r1 = -V1 - G1, r2 = -V2 - G2, det = M11 * M22 - M12 * M12;
    dy[0] = w1;
    dy[1] = w2;
    dy[2] = (M22 * r1 - M12 * r2) / det;
    dy[3] = (M11 * r2 - M12 * r1) / det;
}

TEST(double_pendulum_long_double_reference)
{
    static const sd_named_value pv[] = {
        {"m1", "1.2"}, {"m2", "0.8"}, {"a1", "0.9"}, {"a2", "0.6"}, {"g", "9.81"}};
    const long double p[5] = {1.2L, 0.8L, 0.9L, 0.6L, 9.81L};
    setup u;
    sd_sim_opts o;
    sd_trajectory *tr = NULL;
    double q0[2] = {0.3, 1.1}, qd0[2] = {0.5, -0.4};
    long double y[4] = {0.3L, 1.1L, 0.5L, -0.4L}, hh = 1e-4L;
    double err = 0;
    long kstep;
    size_t out = 1;
    if (setup_make(&u, "examples/lecture/planar2.sdm", NULL, 5, pv, 0, NULL) != 0) {
        CHECK(0);
        return;
    }
    memset(&o, 0, sizeof o);
    o.t_end = 2;
    o.h = 0.01;
    o.method = SD_SIM_DOPRI5;
    o.rtol = 1e-12;
    o.atol = 1e-14;
    CHECK_EQ_INT(sd_system_simulate(u.s, q0, qd0, &o, &tr), SD_OK);
    if (!tr) {
        setup_free(&u);
        return;
    }
    for (kstep = 1; kstep <= 20000; kstep++) {
        long double k1[4], k2[4], k3[4], k4[4], tmp[4];
        int j;
        planar2_rhs(y, k1, p);
        for (j = 0; j < 4; j++)
            tmp[j] = y[j] + hh / 2 * k1[j];
        planar2_rhs(tmp, k2, p);
        for (j = 0; j < 4; j++)
            tmp[j] = y[j] + hh / 2 * k2[j];
        planar2_rhs(tmp, k3, p);
        for (j = 0; j < 4; j++)
            tmp[j] = y[j] + hh * k3[j];
        planar2_rhs(tmp, k4, p);
        for (j = 0; j < 4; j++)
            y[j] += hh / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
        if (kstep % 100 == 0 && out < tr->npoints) {
            for (j = 0; j < 4; j++)
                err = fmax(err, fabs(tr->x[out * 4 + (size_t)j] - (double)y[j]));
            out++;
        }
    }
    CHECK_EQ_INT(out, tr->npoints);
    CHECK_MSG(err < 1e-8, "max deviation from the long-double reference %.3g", err);
    sd_trajectory_free(tr);
    setup_free(&u);
}

/* ------------------------------------------------------------------------ */
/* Output                                                                    */

static size_t count_points(const char *s)
{
    size_t n = 0;
    while (*s) {
        while (*s == ' ')
            s++;
        if (!*s)
            break;
        n++;
        while (*s && *s != ' ')
            s++;
    }
    return n;
}

static int is_round_step(double step)
{
    double p = pow(10, floor(log10(step) + 1e-9)), f = step / p;
    return fabs(f - 1) < 1e-6 || fabs(f - 2) < 1e-6 || fabs(f - 5) < 1e-6;
}

/* Checks the SVG of tr: three panels, the labels, one polyline per series
 * with the documented number of points, round tick spacing. */
static void check_svg(const sd_trajectory *tr, const char *qlabel, const char *vlabel,
                      size_t expect_pts)
{
    sd_buf b;
    sd__xml_doc doc;
    size_t e, npanels = 0, nseries = 0, nlabels = 0, nx = 0;
    int saw_q = 0, saw_v = 0, saw_e = 0;
    sd_buf_init(&b, tr->ctx);
    memset(&doc, 0, sizeof doc);
    CHECK_EQ_INT(sd_trajectory_svg(tr, &b), SD_OK);
    CHECK_EQ_INT(sd__xml_parse(tr->ctx, "plot.svg", b.data, b.len, &doc), SD_OK);
    CHECK_STR(doc.nelems ? doc.elems[0].name : "", "svg");
    for (e = 0; e < doc.nelems; e++) {
        const sd__xml_elem *el = &doc.elems[e];
        const sd__xml_attr *cls = sd__xml_attr_get(&doc, e, "class");
        const sd__xml_attr *lab = sd__xml_attr_get(&doc, e, "aria-label");
        if (strcmp(el->name, "g") == 0 && cls && strcmp(cls->value, "panel") == 0) {
            const sd__xml_attr *id = sd__xml_attr_get(&doc, e, "id");
            size_t c, ticks = 0;
            double prev = 0, step = 0;
            int steps_equal = 1;
            npanels++;
            /* Tick labels of the y axis come first in each panel and are
             * evenly spaced at a round step. */
            for (c = sd__xml_child(&doc, e, "text"); c != SD_XML_NONE;
                 c = sd__xml_next(&doc, c, "text")) {
                const sd__xml_attr *tc = sd__xml_attr_get(&doc, c, "class");
                const sd__xml_attr *tl = sd__xml_attr_get(&doc, c, "aria-label");
                const sd__xml_attr *anchor = sd__xml_attr_get(&doc, c, "text-anchor");
                if (!tc || strcmp(tc->value, "tick") != 0 || !anchor ||
                    strcmp(anchor->value, "end") != 0 || !tl)
                    continue;
                {
                    double v = strtod(tl->value, NULL);
                    if (ticks == 1)
                        step = v - prev;
                    else if (ticks > 1 && fabs(v - prev - step) > 1e-9 * fabs(step))
                        steps_equal = 0;
                    prev = v;
                    ticks++;
                }
            }
            CHECK_MSG(ticks >= 3 && ticks <= 12, "%zu y ticks", ticks);
            CHECK(steps_equal && step > 0 && is_round_step(step));
            if (id) {
                saw_q |= strcmp(id->value, "panel-coordinates") == 0;
                saw_v |= strcmp(id->value, "panel-velocities") == 0;
                saw_e |= strcmp(id->value, "panel-energy") == 0;
            }
        }
        if (strcmp(el->name, "polyline") == 0) {
            const sd__xml_attr *pts = sd__xml_attr_get(&doc, e, "points");
            nseries++;
            CHECK(pts != NULL);
            if (pts)
                CHECK_EQ_INT(count_points(pts->value), expect_pts);
        }
        if (strcmp(el->name, "text") == 0 && cls && lab) {
            if (strcmp(cls->value, "ylabel") == 0) {
                nlabels++;
                CHECK_MSG(strcmp(lab->value, qlabel) == 0 || strcmp(lab->value, vlabel) == 0 ||
                              strstr(lab->value, "energy") != NULL,
                          "label '%s'", lab->value);
            }
            if (strcmp(cls->value, "xlabel") == 0)
                nx += strcmp(lab->value, "t [s]") == 0;
        }
    }
    CHECK_EQ_INT(npanels, 3);
    CHECK(saw_q && saw_v && saw_e);
    CHECK_EQ_INT(nlabels, 3);
    CHECK_EQ_INT(nx, 1);
    CHECK_EQ_INT(nseries, 2 * tr->n + 3);
    CHECK(strstr(b.data, qlabel) != NULL && strstr(b.data, vlabel) != NULL);
    sd__xml_free(&doc);
    sd_buf_free(&b);
}

TEST(svg_parses_with_panels_labels_points)
{
    static const sd_named_value pv[] = {{"m1", "1"}, {"m2", "0.5"}, {"l", "0.8"}, {"g", "9.81"}};
    setup u;
    sd_sim_opts o;
    sd_trajectory *tr = NULL;
    double q0[2] = {0, 0.5}, qd0[2] = {0.2, 0};
    if (setup_make(&u, "examples/lecture/slider_pendulum.sdm", NULL, 4, pv, 0, NULL) != 0) {
        CHECK(0);
        return;
    }
    memset(&o, 0, sizeof o);
    o.t_end = 1;
    o.h = 0.01;
    CHECK_EQ_INT(sd_system_simulate(u.s, q0, qd0, &o, &tr), SD_OK);
    if (tr) {
        CHECK_EQ_INT(tr->npoints, 101);
        check_svg(tr, "q1 [m], q2 [rad]", "q1_dot [m/s], q2_dot [rad/s]", 101);
    }
    sd_trajectory_free(tr);
    /* 5001 points: every 3rd (ceil(5000/2000)) and the last one. */
    o.t_end = 5;
    o.h = 0.001;
    CHECK_EQ_INT(sd_system_simulate(u.s, q0, qd0, &o, &tr), SD_OK);
    if (tr)
        check_svg(tr, "q1 [m], q2 [rad]", "q1_dot [m/s], q2_dot [rad/s]", 1668);
    sd_trajectory_free(tr);
    setup_free(&u);
}

TEST(csv_round_trips)
{
    static const sd_named_value pv[] = {{"m1", "1"}, {"m2", "1"}, {"a1", "1"}, {"a2", "0.5"},
                                        {"g", "9.81"}};
    setup u;
    sd_sim_opts o;
    sd_trajectory *tr = NULL;
    sd_buf b;
    double q0[2] = {1, -0.5};
    if (setup_make(&u, "examples/lecture/planar2.sdm", NULL, 5, pv, 0, NULL) != 0) {
        CHECK(0);
        return;
    }
    memset(&o, 0, sizeof o);
    o.t_end = 0.5;
    o.h = 0.01;
    o.method = SD_SIM_DOPRI5;
    CHECK_EQ_INT(sd_system_simulate(u.s, q0, NULL, &o, &tr), SD_OK);
    sd_buf_init(&b, u.ctx);
    if (tr && sd_trajectory_csv(tr, &b) == SD_OK) {
        const char *p = b.data;
        size_t k, j, rows = 0, bad = 0;
        CHECK(strncmp(p, "t,theta1,theta2,theta1_dot,theta2_dot,T,U,E\n", 44) == 0);
        p = strchr(p, '\n') + 1;
        for (k = 0; k < tr->npoints && *p; k++) {
            double want[8];
            want[0] = tr->t[k];
            for (j = 0; j < 4; j++)
                want[1 + j] = tr->x[k * 4 + j];
            want[5] = tr->T[k];
            want[6] = tr->U[k];
            want[7] = tr->E[k];
            for (j = 0; j < 8; j++) {
                char *end;
                double v = strtod(p, &end);
                bad += v != want[j]; /* exact: 17 significant digits */
                p = end;
                bad += *p != (j == 7 ? '\n' : ',');
                p++;
            }
            rows++;
        }
        CHECK_EQ_INT(rows, tr->npoints);
        CHECK_EQ_INT(bad, 0);
        CHECK(*p == '\0');
    } else {
        CHECK(0);
    }
    sd_buf_free(&b);
    sd_trajectory_free(tr);
    setup_free(&u);
}

/* ------------------------------------------------------------------------ */
/* Errors                                                                    */

TEST(errors_are_clear_and_leave_nothing)
{
    static const char spring[] = "model s\ncoord x prismatic\nparam m k\n"
                                 "point p mass m at x, 0, 0\npotential 1/2*k*x^2\n";
    setup u;
    sd_sim_opts o;
    sd_trajectory *tr = (sd_trajectory *)&o; /* must be reset to NULL */
    double x0 = 1, v0 = 0;

    /* A negative mass: M is not positive definite, at t = 0. */
    {
        static const sd_named_value pv[] = {{"m", "-1"}, {"k", "1"}};
        CHECK(setup_make(&u, "s.sdm", spring, 2, pv, 0, NULL) == 0);
        memset(&o, 0, sizeof o);
        CHECK_EQ_INT(sd_system_simulate(u.s, &x0, &v0, &o, &tr), SD_EDOMAIN);
        CHECK(tr == NULL);
        CHECK(strstr(sd_ctx_errmsg(u.ctx), "not positive definite") != NULL);
        CHECK(strstr(sd_ctx_errmsg(u.ctx), "t = 0, x = 1") != NULL);
        setup_free(&u);
    }
    /* A torque that is infinite at t = 0.5: a non-finite value, no NaN row. */
    {
        static const sd_named_value pv[] = {{"m", "1"}, {"k", "1"}};
        static const sd_named_value tv[] = {{"x", "1/(t - 1/2)"}};
        CHECK(setup_make(&u, "s.sdm", spring, 2, pv, 1, tv) == 0);
        memset(&o, 0, sizeof o);
        o.h = 0.1;
        CHECK_EQ_INT(sd_system_simulate(u.s, &x0, &v0, &o, &tr), SD_EOVERFLOW);
        CHECK(tr == NULL);
        CHECK(strstr(sd_ctx_errmsg(u.ctx), "non-finite") != NULL);
        CHECK(strstr(sd_ctx_errmsg(u.ctx), "t = 0.5") != NULL);
        setup_free(&u);
    }
    /* A force that blows up at t = 1: the adaptive step collapses. */
    {
        static const sd_named_value pv[] = {{"m", "1"}, {"k", "1"}};
        static const sd_named_value tv[] = {{"x", "1/(1 - t)^3"}};
        sd_status s;
        CHECK(setup_make(&u, "s.sdm", spring, 2, pv, 1, tv) == 0);
        memset(&o, 0, sizeof o);
        o.t_end = 2;
        o.h = 0.25;
        o.method = SD_SIM_DOPRI5;
        s = sd_system_simulate(u.s, &x0, &v0, &o, &tr);
        CHECK(s == SD_EDOMAIN || s == SD_EOVERFLOW);
        {
            const char *msg = sd_ctx_errmsg(u.ctx), *at = strstr(msg, " at t = ");
            double tf = at ? strtod(at + 8, NULL) : -1;
            CHECK_MSG((strstr(msg, "step size underflow") || strstr(msg, "non-finite")) &&
                          tf > 0.99 && tf <= 1,
                      "%s", msg);
        }
        CHECK(tr == NULL);
        setup_free(&u);
    }
    /* Unknown names. */
    {
        static const sd_named_value pv[] = {{"m", "1"}, {"k", "1"}};
        static const sd_named_value tv[] = {{"x", "-kp*x"}};
        CHECK(setup_make(&u, "s.sdm", spring, 2, pv, 1, tv) != 0);
        CHECK(strstr(sd_ctx_errmsg(u.ctx), "unknown symbol 'kp'") != NULL);
        CHECK(strstr(sd_ctx_errmsg(u.ctx), "valid names: t, x, x_dot, m, k") != NULL);
        setup_free(&u);
        CHECK(setup_make(&u, "s.sdm", spring, 1, pv, 0, NULL) != 0);
        CHECK_MSG(strstr(sd_ctx_errmsg(u.ctx), "no value for parameter k") != NULL, "%s",
                  sd_ctx_errmsg(u.ctx));
        setup_free(&u);
    }
}

/* The command: CSV on stdout by default, files written, energy summary,
 * failures leave no file. */
TEST(cli_simulate)
{
    const char *cli = getenv("SYMDYN_CLI");
    char dir[] = "/tmp/test_sim_XXXXXX", cmd[2048], path[600];
    struct stat st;
    char *text;
    if (!cli || !mkdtemp(dir)) {
        CHECK(cli != NULL);
        return;
    }
    snprintf(cmd, sizeof cmd,
             "%s simulate examples/lecture/pendulum.sdm --param m=1,l=1,g=9.81,F=0.2 "
             "--q0 q=-pi/3 --time 1 --step 0.1 --method dopri5 > %s/out.csv 2> %s/err.txt",
             cli, dir, dir);
    CHECK_EQ_INT(system(cmd), 0);
    snprintf(path, sizeof path, "%s/out.csv", dir);
    text = test_read_file(path, NULL);
    CHECK(text && strncmp(text, "t,q,q_dot,T,U,E\n0,-1.0471975511965", 34) == 0);
    free(text);
    snprintf(path, sizeof path, "%s/err.txt", dir);
    text = test_read_file(path, NULL);
    CHECK(text && strstr(text, "friction W_fric = -") && strstr(text, "balance"));
    free(text);

    snprintf(cmd, sizeof cmd,
             "%s simulate examples/lecture/pendulum.sdm --param m=1,l=1,g=9.81,F=0 "
             "--tau 'q=2*sin(t)' --csv %s/a.csv --svg %s/a.svg > %s/sum.txt 2>&1",
             cli, dir, dir, dir);
    CHECK_EQ_INT(system(cmd), 0);
    snprintf(path, sizeof path, "%s/a.svg", dir);
    CHECK(stat(path, &st) == 0 && st.st_size > 1000);
    snprintf(path, sizeof path, "%s/sum.txt", dir);
    text = test_read_file(path, NULL);
    CHECK(text && strstr(text, "input W_tau = ") && !strstr(text, "W_tau = 0,"));
    free(text);

    snprintf(cmd, sizeof cmd,
             "%s simulate examples/lecture/pendulum.sdm --param m=1,l=1,g=9.81 "
             "--csv %s/b.csv --svg %s/b.svg 2> %s/err2.txt",
             cli, dir, dir, dir);
    CHECK_EQ_INT(WEXITSTATUS(system(cmd)), 1);
    snprintf(path, sizeof path, "%s/b.csv", dir);
    CHECK(stat(path, &st) != 0);
    snprintf(path, sizeof path, "%s/err2.txt", dir);
    text = test_read_file(path, NULL);
    CHECK(text && strstr(text, "symdyn: error: no value for parameter F"));
    free(text);

    snprintf(cmd, sizeof cmd,
             "%s simulate examples/lecture/pendulum.sdm --param m=1,l=1,g=9.81,F=0 --tau 'q=u' "
             "2> %s/err3.txt > /dev/null",
             cli, dir);
    CHECK_EQ_INT(WEXITSTATUS(system(cmd)), 1);
    snprintf(path, sizeof path, "%s/err3.txt", dir);
    text = test_read_file(path, NULL);
    CHECK(text && strstr(text, "unknown symbol 'u'; valid names: t, q, q_dot, m, l, g, F"));
    free(text);

    snprintf(cmd, sizeof cmd, "%s simulate --method euler examples/lecture/pendulum.sdm 2>/dev/null",
             cli);
    CHECK_EQ_INT(WEXITSTATUS(system(cmd)), 2);
    CHECK_MSG(test_rmtree(dir) == 0, "cannot remove %s", dir);
}

int main(void)
{
    RUN(energy_conservation_lecture);
    RUN(pendulum_periods);
    RUN(damped_oscillator_analytic);
    RUN(double_pendulum_long_double_reference);
    RUN(svg_parses_with_panels_labels_points);
    RUN(csv_round_trips);
    RUN(errors_are_clear_and_leave_nothing);
    RUN(cli_simulate);
    return TEST_REPORT();
}
