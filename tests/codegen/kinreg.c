/* tests/codegen/kinreg.c -- the optional functions of a header generated
 * with `symdyn c --kinematics --regressor`, compiled and run at random
 * states:
 *   kin: for every emitted frame (PFX_FRAMES), the pose has the last row
 *        0 0 0 1 and an orthonormal R; it equals the numeric oracle's forward
 *        kinematics (tests/oracle.c) where the oracle knows the robot, and the
 *        library's kinematics (sd_model_kinematics, evaluated) always; J
 *        equals central differences of the compiled pose (linear rows: of
 *        the origin; angular rows: [w]x = dR/dq R^T) and Jdot qd central
 *        differences of the compiled J along qd;
 *   reg: Y(q, qd, qdd) pi + tau0 and Y_b beta + tau0 equal the header's
 *        inverse_dynamics, relative to the largest |tau| (at least 1): 1e-9.
 * Parameters: the defaults, and values in [0.5, 1.5] for those without
 * one (the lecture examples' lengths).  argv[1] is "kin" or "reg";
 * ROBOT_MODEL the model file (repo-relative; the test runs from the repo
 * root).  Built per header by tests/codegen.cmake. */
#include <float.h>
#include <stdint.h>
#include <stdlib.h>

#include "oracle.h"
#include "robot_oracle.h"
#include "symdyn/symdyn.h"
#include "test.h"
#include "under_test.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

#define NSTATES 50

typedef F(real) R;
enum { N = F(DOF) };

/* The model's parameters in model order: the header's params struct holds
 * them as consecutive members of one type (or one placeholder char). */
static sd_model *model;
static sd_ctx *ctx;
static F(params) prm;
static double pvals[512];
static size_t np;

static void setup(void)
{
    R *pv = (R *)(void *)&prm;
    size_t i;
    ctx = sd_ctx_new(NULL, NULL);
    model = sd_model_load(ctx, ROBOT_MODEL);
    if (!model) {
        printf("%s: %s\n", ROBOT_MODEL, sd_ctx_errmsg(ctx));
        exit(1);
    }
    np = sd_model_nparams(model);
    if (np > 512 || (np && np * sizeof(R) != sizeof prm)) {
        printf("unexpected params layout\n");
        exit(1);
    }
    F(default_params)(&prm);
    for (i = 0; i < np; i++) {
        double v;
        if (!sd_model_param_default(model, i, &v)) pv[i] = (R)test_rng_uniform(&rng_state, 0.5, 1.5);
        pvals[i] = (double)pv[i];
    }
}

/* ---- kinematics ---------------------------------------------------------- */

typedef void (*pose_fn)(const F(params) *, const R *, R *);
typedef void (*jac_fn)(const F(params) *, const R *, R *);
typedef void (*jdqd_fn)(const F(params) *, const R *, const R *, R *);

static or_robot oracle;
static int have_oracle;

/* The library's pose of frame fi at q (T[16]), evaluated numerically. */
static int library_pose(sd_kinematics *k, size_t fi, const R *q, double *T)
{
    sd_expr *syms[64 + 512];
    double vals[64 + 512];
    size_t i, ns = 0;
    for (i = 0; i < (size_t)N; i++) syms[ns] = sd_model_q(model, i), vals[ns++] = (double)q[i];
    for (i = 0; i < np; i++) syms[ns] = sd_model_param(model, i), vals[ns++] = pvals[i];
    return sd_expr_eval_n(ctx, 16, k->frames[fi].T, ns, syms, vals, T) == SD_OK;
}

static double worst_pose_oracle, worst_pose_lib, worst_J, worst_Jd;
static int nframes_checked, noracle_checked;

static void check_frame(const char *name, pose_fn pose, jac_fn jac, jdqd_fn jdqd, sd_kinematics *k)
{
    const double h = 1e-6;
    int fi = sd_model_find_frame(model, name), body = have_oracle ? or_find_body(&oracle, name) : -1;
    int s, i, j, r, c;
    CHECK_MSG(fi >= 0, "frame %s not in the model", name);
    if (fi < 0) return;
    nframes_checked++;
    if (body >= 0 || body == -2) noracle_checked++;
    for (s = 0; s < NSTATES; s++) {
        R q[N], qd[N], qp[N], qm[N], T[16], Tp[16], Tm[16], J[6 * N], Jp[6 * N], Jm[6 * N], a[6];
        double TL[16];
        for (i = 0; i < N; i++) q[i] = (R)test_rng_uniform(&rng_state, -3, 3), qd[i] = (R)test_rng_uniform(&rng_state, -2, 2);
        pose(&prm, q, T);
        jac(&prm, q, J);
        jdqd(&prm, q, qd, a);
        CHECK(T[12] == 0 && T[13] == 0 && T[14] == 0 && T[15] == 1);
        for (r = 0; r < 3; r++)
            for (c = 0; c < 3; c++) {
                double d = 0;
                for (i = 0; i < 3; i++) d += (double)T[i * 4 + r] * (double)T[i * 4 + c];
                CHECK_NEAR(d, r == c, 1e-12);
            }
        if (library_pose(k, (size_t)fi, q, TL))
            for (i = 0; i < 12; i++) worst_pose_lib = fmax(worst_pose_lib, fabs((double)T[i] - TL[i]));
        else
            CHECK_MSG(0, "library pose of %s: %s", name, sd_expr_eval_errmsg(ctx));
        if (body >= 0 || body == -2) {
            or_pose W[OR_MAX];
            double qo[OR_MAX];
            for (i = 0; i < N; i++) qo[i] = (double)q[i];
            or_fk(&oracle, qo, W);
            for (r = 0; r < 3; r++) {
                double want = body >= 0 ? W[body].p[r] : 0.0;
                worst_pose_oracle = fmax(worst_pose_oracle, fabs((double)T[r * 4 + 3] - want));
                for (c = 0; c < 3; c++) {
                    want = body >= 0 ? W[body].R[r * 3 + c] : (r == c);
                    worst_pose_oracle = fmax(worst_pose_oracle, fabs((double)T[r * 4 + c] - want));
                }
            }
        }
        /* columns of J: central differences of the pose */
        for (j = 0; j < N; j++) {
            double dR[9];
            memcpy(qp, q, sizeof q), memcpy(qm, q, sizeof q);
            qp[j] += (R)h, qm[j] -= (R)h;
            pose(&prm, qp, Tp);
            pose(&prm, qm, Tm);
            for (r = 0; r < 3; r++) {
                double d = ((double)Tp[r * 4 + 3] - (double)Tm[r * 4 + 3]) / (2 * h);
                worst_J = fmax(worst_J, fabs(d - (double)J[r * N + j]));
                for (c = 0; c < 3; c++) dR[r * 3 + c] = ((double)Tp[r * 4 + c] - (double)Tm[r * 4 + c]) / (2 * h);
            }
            /* [w]x = dR R^T: w = (W21, W02, W10) */
            {
                double W[9];
                for (r = 0; r < 3; r++)
                    for (c = 0; c < 3; c++) {
                        W[r * 3 + c] = 0;
                        for (i = 0; i < 3; i++) W[r * 3 + c] += dR[r * 3 + i] * (double)T[c * 4 + i];
                    }
                worst_J = fmax(worst_J, fabs(W[7] - (double)J[3 * N + j]));
                worst_J = fmax(worst_J, fabs(W[2] - (double)J[4 * N + j]));
                worst_J = fmax(worst_J, fabs(W[3] - (double)J[5 * N + j]));
            }
        }
        /* Jdot qd = d/dt J qd along q(t) = q + t qd */
        for (i = 0; i < N; i++) qp[i] = q[i] + (R)h * qd[i], qm[i] = q[i] - (R)h * qd[i];
        jac(&prm, qp, Jp);
        jac(&prm, qm, Jm);
        for (r = 0; r < 6; r++) {
            double v = 0;
            for (j = 0; j < N; j++) v += ((double)Jp[r * N + j] - (double)Jm[r * N + j]) / (2 * h) * (double)qd[j];
            worst_Jd = fmax(worst_Jd, fabs(v - (double)a[r]));
        }
    }
}

TEST(kinematics)
{
    sd_kinematics *k = sd_model_kinematics(model, NULL);
    CHECK_MSG(k != NULL, "%s", sd_ctx_errmsg(ctx));
    if (!k) return;
    have_oracle = oracle_load(&oracle, ROBOT_MODEL) == 0;
#define X(id, name) check_frame(name, F(pose_##id), F(jacobian_##id), F(jacobian_dot_qd_##id), k);
    F(FRAMES)(X)
#undef X
    (void)check_frame; /* a model without frames has an empty list */
    CHECK(nframes_checked > 0 || sd_model_nframes(model) == 0);
    CHECK_MSG(worst_pose_lib < 1e-12, "pose differs from the library's by %g", worst_pose_lib);
    CHECK_MSG(worst_pose_oracle < 1e-9, "pose differs from the oracle by %g", worst_pose_oracle);
    CHECK_MSG(worst_J < 1e-6, "J differs from differences of the pose by %g", worst_J);
    CHECK_MSG(worst_Jd < 1e-6, "Jdot qd differs from differences of J by %g", worst_Jd);
    printf("%s: %d frames (%d against the oracle): |T - oracle| %.1e, |T - library| %.1e, "
           "|J - FD| %.1e, |Jdqd - FD| %.1e\n",
           ROBOT_MODEL, nframes_checked, noracle_checked, worst_pose_oracle, worst_pose_lib, worst_J,
           worst_Jd);
    sd_kinematics_free(k);
}

/* ---- regressor ----------------------------------------------------------- */

TEST(regressor)
{
    static R Y[N * F(NSTD) + 1], Yb[N * F(NBASE) + 1]; /* + 1: a model may have none */
    R pi[F(NSTD) + 1], beta[F(NBASE) + 1], tau[N], tau0[N];
    double worst = 0, worst_b = 0;
    int s, i, j;
    F(std_params)(&prm, pi);
    F(base_params)(&prm, beta);
    for (s = 0; s < NSTATES; s++) {
        R q[N], qd[N], qdd[N];
        double scale = 1;
        for (i = 0; i < N; i++) q[i] = (R)test_rng_uniform(&rng_state, -3, 3), qd[i] = (R)test_rng_uniform(&rng_state, -2, 2), qdd[i] = (R)test_rng_uniform(&rng_state, -2, 2);
        F(inverse_dynamics)(&prm, q, qd, qdd, tau);
        F(regressor)(&prm, q, qd, qdd, Y);
        F(base_regressor)(&prm, q, qd, qdd, Yb);
        F(regressor_tau0)(&prm, q, qd, qdd, tau0);
        for (i = 0; i < N; i++) scale = fmax(scale, fabs((double)tau[i]));
        for (i = 0; i < N; i++) {
            double y = (double)tau0[i], yb = (double)tau0[i];
            for (j = 0; j < F(NSTD); j++) y += (double)Y[i * F(NSTD) + j] * (double)pi[j];
            for (j = 0; j < F(NBASE); j++) yb += (double)Yb[i * F(NBASE) + j] * (double)beta[j];
            worst = fmax(worst, fabs(y - (double)tau[i]) / scale);
            worst_b = fmax(worst_b, fabs(yb - (double)tau[i]) / scale);
        }
    }
    CHECK_MSG(worst < 1e-9, "Y pi + tau0 differs from inverse_dynamics by %g (relative)", worst);
    CHECK_MSG(worst_b < 1e-9, "Y_b beta + tau0 differs from inverse_dynamics by %g (relative)", worst_b);
    printf("%s: %d standard, %d base parameters: |Y pi + tau0 - tau| %.1e, |Y_b beta + tau0 - tau| %.1e\n",
           ROBOT_MODEL, F(NSTD), F(NBASE), worst, worst_b);
}

int main(int argc, char **argv)
{
    const char *what = argc > 1 ? argv[1] : "";
    setup();
    if (strcmp(what, "kin") == 0) RUN(kinematics);
    else if (strcmp(what, "reg") == 0) RUN(regressor);
    else {
        printf("usage: %s kin|reg\n", argv[0]);
        return 2;
    }
    sd_model_free(model);
    sd_ctx_free(ctx);
    return TEST_REPORT();
}
