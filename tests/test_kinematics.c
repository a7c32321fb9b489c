/* tests/test_kinematics.c -- frame poses, Jacobians and Jdot qd
 * (src/kinematics) against the oracle's forward kinematics, the PUMA's
 * closed form, and finite differences, on the examples, robots and seeded
 * random chains and trees. */
#include <stdint.h>

#include "gen_robot_load.h"
#include "symdyn/symdyn.h"
#include "test.h"

static uint64_t rs = 0x2545F4914F6CDD1DULL;

/* Numeric T (16), J (6n), Jdqd (6) of every frame at (q, qd). */
typedef struct kin_eval {
    sd_kinematics *k;
    size_t nroots, nsyms;
    sd_expr **roots, **syms;
    double *vals, *out;
} kin_eval;

static void ke_init(kin_eval *e, sd_kinematics *k)
{
    const sd_model *m = k->model;
    size_t n = k->n, np = sd_model_nparams(m), per = 16 + 6 * n + 6, r = 0;
    e->k = k;
    e->nroots = k->nframes * per;
    e->roots = malloc((e->nroots + 1) * sizeof *e->roots);
    e->out = malloc((e->nroots + 1) * sizeof *e->out);
    e->syms = malloc((2 * n + np + 1) * sizeof *e->syms);
    e->vals = malloc((2 * n + np + 1) * sizeof *e->vals);
    for (size_t f = 0; f < k->nframes; f++) {
        for (int i = 0; i < 16; i++) e->roots[r++] = k->frames[f].T[i];
        for (size_t i = 0; i < 6 * n; i++) e->roots[r++] = k->frames[f].J[i];
        for (int i = 0; i < 6; i++) e->roots[r++] = k->frames[f].Jdqd[i];
    }
    e->nsyms = 2 * n;
    for (size_t i = 0; i < n; i++) e->syms[i] = sd_model_q(m, i), e->syms[n + i] = sd_model_qd(m, i);
    /* parameters without a default (the lecture examples' lengths) get
     * random values */
    for (size_t i = 0; i < np; i++) {
        if (!sd_model_param_default(m, i, &e->vals[e->nsyms])) e->vals[e->nsyms] = 0.5 + test_rng_uniform(&rs, 0, 1);
        e->syms[e->nsyms++] = sd_model_param(m, i);
    }
}

static int ke_run(kin_eval *e, const double *q, const double *qd)
{
    size_t n = e->k->n;
    for (size_t i = 0; i < n; i++) e->vals[i] = q[i], e->vals[n + i] = qd[i];
    return sd_expr_eval_n(e->k->ctx, e->nroots, e->roots, e->nsyms, e->syms, e->vals, e->out) == SD_OK;
}

static double *ke_T(kin_eval *e, size_t f) { return e->out + f * (16 + 6 * e->k->n + 6); }
static double *ke_J(kin_eval *e, size_t f) { return ke_T(e, f) + 16; }
static double *ke_Jd(kin_eval *e, size_t f) { return ke_T(e, f) + 16 + 6 * e->k->n; }

static void ke_free(kin_eval *e)
{
    free(e->roots), free(e->out), free(e->syms), free(e->vals);
}

/* J against central differences of the pose, Jdqd against differences of J
 * along qd; T's last row and R orthonormal. */
static void check_fd(const char *what, sd_kinematics *k)
{
    size_t n = k->n, nf = k->nframes, per = 16 + 6 * n + 6;
    kin_eval e;
    double q[64], qd[64], qp[64], qm[64], h = 1e-6, worst = 0;
    double *base = malloc(nf * per * sizeof *base), *plus = malloc(nf * per * sizeof *plus);
    ke_init(&e, k);
    for (int s = 0; s < 3; s++) {
        for (size_t i = 0; i < n; i++) q[i] = test_rng_symmetric(&rs, 3), qd[i] = test_rng_symmetric(&rs, 2);
        CHECK_MSG(ke_run(&e, q, qd), "%s: %s", what, sd_expr_eval_errmsg(k->ctx));
        memcpy(base, e.out, nf * per * sizeof *base);
        for (size_t f = 0; f < nf; f++) {
            const double *T = base + f * per;
            CHECK(T[12] == 0 && T[13] == 0 && T[14] == 0 && T[15] == 1);
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) {
                    double d = 0;
                    for (int c = 0; c < 3; c++) d += T[c * 4 + a] * T[c * 4 + b];
                    CHECK_NEAR(d, a == b, 1e-12);
                }
        }
        /* columns of J */
        for (size_t j = 0; j < n; j++) {
            memcpy(qp, q, n * sizeof *q), memcpy(qm, q, n * sizeof *q);
            qp[j] += h, qm[j] -= h;
            ke_run(&e, qp, qd);
            memcpy(plus, e.out, nf * per * sizeof *plus);
            ke_run(&e, qm, qd);
            for (size_t f = 0; f < nf; f++) {
                const double *Tp = plus + f * per, *Tm = e.out + f * per, *T = base + f * per;
                const double *J = T + 16;
                double dR[9], W[9];
                for (int r = 0; r < 3; r++) {
                    double d = (Tp[r * 4 + 3] - Tm[r * 4 + 3]) / (2 * h);
                    worst = fmax(worst, fabs(d - J[r * n + j]));
                    for (int c = 0; c < 3; c++) dR[r * 3 + c] = (Tp[r * 4 + c] - Tm[r * 4 + c]) / (2 * h);
                }
                /* [w]x = dR R^T */
                for (int r = 0; r < 3; r++)
                    for (int c = 0; c < 3; c++) {
                        W[r * 3 + c] = 0;
                        for (int m = 0; m < 3; m++) W[r * 3 + c] += dR[r * 3 + m] * T[c * 4 + m];
                    }
                worst = fmax(worst, fabs(W[7] - J[3 * n + j]));
                worst = fmax(worst, fabs(W[2] - J[4 * n + j]));
                worst = fmax(worst, fabs(W[3] - J[5 * n + j]));
            }
        }
        /* Jdqd = (J(q + h qd) - J(q - h qd)) / 2h * qd */
        for (size_t i = 0; i < n; i++) qp[i] = q[i] + h * qd[i], qm[i] = q[i] - h * qd[i];
        ke_run(&e, qp, qd);
        memcpy(plus, e.out, nf * per * sizeof *plus);
        ke_run(&e, qm, qd);
        for (size_t f = 0; f < nf; f++)
            for (int r = 0; r < 6; r++) {
                double v = 0;
                for (size_t j = 0; j < n; j++)
                    v += (plus[f * per + 16 + r * n + j] - e.out[f * per + 16 + r * n + j]) / (2 * h) * qd[j];
                worst = fmax(worst, fabs(v - base[f * per + 16 + 6 * n + r]));
            }
    }
    CHECK_MSG(worst < 1e-6, "%s: J or Jdqd differs from finite differences by %g", what, worst);
    printf("%-36s frames=%zu  |J, Jdqd - finite differences| %.1e\n", what, nf, worst);
    ke_free(&e);
    free(base), free(plus);
}

static void check_file(const char *path)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, path);
    sd_kinematics *k = m ? sd_model_kinematics(m, NULL) : NULL;
    CHECK_MSG(k != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (k) {
        CHECK_EQ_INT(k->nframes, sd_model_nframes(m));
        check_fd(path, k);
    }
    sd_kinematics_free(k);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(test_kinematics_finite_differences)
{
    static const char *const files[] = {
        "examples/lecture/planar2.sdm",     "examples/lecture/slider_pendulum.sdm",
        "examples/arm3.sdm",                "examples/robots/puma560.sdm",
        "examples/robots/panda.sdm",        "examples/robots/kuka_iiwa.urdf",
        "examples/robots/cartpole.urdf",    "../shared/robots/ur5.urdf",
    };
    for (size_t i = 0; i < sizeof files / sizeof *files; i++) check_file(files[i]);
}

/* Every PUMA frame against the oracle's forward kinematics; the tool
 * (link6) position against the textbook closed form (standard DH, Corke's
 * table: r = a2 c2 + a3 c23 - d4 s23, p = (c1 r + d3 s1, s1 r - d3 c1,
 * a2 s2 + a3 s23 + d4 c23)) and the whole pose at q = 0 against the
 * toolbox's fkine(qz) = [I, (0.4521, -0.15005, 0.4318)]. */
TEST(test_kinematics_puma)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, "examples/robots/puma560.sdm");
    sd_kinematics *k = m ? sd_model_kinematics(m, NULL) : NULL;
    or_robot *o = malloc(sizeof *o);
    or_pose W[OR_MAX];
    kin_eval e;
    double q[6] = {0}, qd[6] = {0}, worst = 0;
    const double a2 = 0.4318, a3 = 0.0203, d3 = 0.15005, d4 = 0.4318;
    CHECK_MSG(k != NULL, "%s", sd_ctx_errmsg(ctx));
    if (!k) goto out;
    or_robot_puma560(o);
    CHECK_EQ_INT(k->nframes, o->nb);
    int tool = sd_model_find_frame(m, "link6");
    CHECK(tool == 5);
    ke_init(&e, k);
    CHECK(ke_run(&e, q, qd));
    {
        const double *T = ke_T(&e, 5), want[12] = {1, 0, 0, 0.4521, 0, 1, 0, -0.15005, 0, 0, 1, 0.4318};
        for (int i = 0; i < 12; i++) CHECK_NEAR(T[i], want[i], 1e-14);
    }
    for (int s = 0; s < 10; s++) {
        for (int i = 0; i < 6; i++) q[i] = test_rng_symmetric(&rs, 3), qd[i] = test_rng_symmetric(&rs, 1);
        CHECK(ke_run(&e, q, qd));
        or_fk(o, q, W);
        for (size_t f = 0; f < k->nframes; f++) {
            const double *T = ke_T(&e, f);
            for (int r = 0; r < 3; r++) {
                worst = fmax(worst, fabs(T[r * 4 + 3] - W[f].p[r]));
                for (int c = 0; c < 3; c++) worst = fmax(worst, fabs(T[r * 4 + c] - W[f].R[r * 3 + c]));
            }
        }
        double c1 = cos(q[0]), s1 = sin(q[0]), c2 = cos(q[1]), s2 = sin(q[1]);
        double c23 = cos(q[1] + q[2]), s23 = sin(q[1] + q[2]), rr = a2 * c2 + a3 * c23 - d4 * s23;
        const double *T = ke_T(&e, 5), p[3] = {c1 * rr + d3 * s1, s1 * rr - d3 * c1, a2 * s2 + a3 * s23 + d4 * c23};
        for (int r = 0; r < 3; r++) CHECK_NEAR(T[r * 4 + 3], p[r], 1e-13);
        (void)ke_J(&e, 5), (void)ke_Jd(&e, 5);
    }
    CHECK_MSG(worst < 1e-13, "PUMA poses differ from the oracle by %g", worst);
    ke_free(&e);
    /* the printed forms */
    {
        sd_buf b;
        sd_buf_init(&b, ctx);
        CHECK(sd_kinematics_emit(k, "link6", NULL, &b) == SD_OK);
        CHECK(b.data && strstr(b.data, "frame link6: pose") && strstr(b.data, "J[6,6] = ") && strstr(b.data, "Jdqd[6] = "));
        b.len = 0;
        CHECK(sd_kinematics_emit(k, "link2,link6", &(sd_print_opts){SD_FORMAT_LATEX}, &b) == SD_OK);
        CHECK(b.data && strstr(b.data, "T_{\\mathrm{link2}}") && strstr(b.data, "\\dot{J}_{\\mathrm{link6}}"));
        CHECK(sd_kinematics_emit(k, "nosuch", NULL, &b) == SD_EINVAL);
        CHECK(strstr(sd_ctx_errmsg(ctx), "no frame 'nosuch'") != NULL);
        sd_buf_free(&b);
    }
out:
    sd_kinematics_free(k);
    sd_model_free(m);
    sd_ctx_free(ctx);
    free(o);
}

/* Seeded random robots with generic geometry (tests/gen_robot.h: rpy
 * origins, skew axes, prismatic and fixed joints, chains and a tree),
 * through the URDF importer and, independently, the oracle's reader: every
 * frame's pose against the oracle's forward kinematics (bodies found by
 * link name, the root link is the world), J and Jdot qd against finite
 * differences of the pose. */
static void check_generated(uint64_t seed, int njoints, int tree, int flags)
{
    gen_robot_loaded g;
    sd_kinematics *k = NULL;
    double worst = 0;
    size_t matched = 0;
    const char *what;
    const or_robot *o;
    gen_robot_load(&g, seed, njoints, tree, flags);
    what = g.what;
    o = g.oracle;
    if (g.m) k = sd_model_kinematics(g.m, NULL);
    CHECK_MSG(!g.m || k != NULL, "%s: %s", what, sd_ctx_errmsg(g.ctx));
    if (k) {
        kin_eval e;
        double q[64], qd[64];
        or_pose W[OR_MAX];
        ke_init(&e, k);
        for (int s = 0; s < 5; s++) {
            for (size_t i = 0; i < k->n; i++) q[i] = test_rng_symmetric(&rs, 3), qd[i] = test_rng_symmetric(&rs, 2);
            CHECK_MSG(ke_run(&e, q, qd), "%s: %s", what, sd_expr_eval_errmsg(g.ctx));
            or_fk(o, q, W);
            for (size_t f = 0; f < k->nframes; f++) {
                const double *T = ke_T(&e, f);
                const char *name = k->frames[f].name;
                size_t nl = strlen(name), sl = strlen("_inertial");
                int b = or_find_body(o, name);
                if (b == -1 && nl > sl && strcmp(name + nl - sl, "_inertial") == 0) {
                    /* the importer's frame of a rotated <inertial>: its
                     * origin is the link's centre of mass (the oracle keeps
                     * the rotation only inside the inertia tensor) */
                    char link[64];
                    snprintf(link, sizeof link, "%.*s", (int)(nl - sl), name);
                    b = or_find_body(o, link);
                    CHECK_MSG(b >= 0, "%s: frame %s: no link %s in the oracle", what, name, link);
                    if (b < 0) continue;
                    matched += s == 0;
                    for (int r = 0; r < 3; r++) {
                        double c = W[b].p[r];
                        for (int j = 0; j < 3; j++) c += W[b].R[r * 3 + j] * o->b[b].com[j];
                        worst = fmax(worst, fabs(T[r * 4 + 3] - c));
                    }
                    continue;
                }
                CHECK_MSG(b >= 0 || b == -2, "%s: frame %s is no link of the oracle", what, name);
                if (b == -1) continue;
                matched += s == 0;
                for (int r = 0; r < 3; r++) {
                    worst = fmax(worst, fabs(T[r * 4 + 3] - (b >= 0 ? W[b].p[r] : 0)));
                    for (int c = 0; c < 3; c++)
                        worst = fmax(worst, fabs(T[r * 4 + c] - (b >= 0 ? W[b].R[r * 3 + c] : r == c)));
                }
            }
        }
        ke_free(&e);
        CHECK_EQ_INT(matched, k->nframes);
        CHECK_MSG(worst < 1e-12, "%s: poses differ from the oracle by %g", what, worst);
        printf("%-36s frames=%zu  |T - oracle| %.1e\n", what, k->nframes, worst);
        check_fd(what, k);
    }
    sd_kinematics_free(k);
    gen_robot_unload(&g);
}

TEST(test_kinematics_random_chains)
{
    /* small ones: the sanitizer build runs the whole test in minutes */
    check_generated(21, 3, 0, 0);
    check_generated(22, 4, 0, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED);
    check_generated(24, 4, 1, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED);
}

int main(void)
{
    RUN(test_kinematics_finite_differences);
    RUN(test_kinematics_puma);
    RUN(test_kinematics_random_chains);
    return TEST_REPORT();
}
