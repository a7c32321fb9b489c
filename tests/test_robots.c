/*
 * tests/test_robots.c -- the derived dynamics of real and random robots
 * against an independent numeric oracle (tests/oracle.c: Featherstone's
 * RNEA and CRBA in doubles).
 *
 * For every robot: sd_model_load (or the C model API) + sd_model_derive,
 * then M, C qd, G and tau evaluated with sd_expr_eval_n at random states
 * must match the oracle to 1e-10 (relative to the largest entry, at least
 * 1), and Mdot - 2C must be skew-symmetric (Mdot by central differences).
 * The oracle reads the same data: the DH tables typed in again below, the
 * URDF files through the XML reader.
 */
#include <stdint.h>
#include <stdlib.h>
#include <time.h>

#include "gen_robot_load.h"
#include "symdyn/symdyn.h"
#include "test.h"

#define TOL 1e-10


static uint64_t rng_state = 0x9E3779B97F4A7C15ull;

typedef struct evalset {
    size_t n, nsyms;
    sd_expr *syms[3 * OR_MAX + 256];
    double vals[3 * OR_MAX + 256];
    sd_expr **roots;
    size_t nroots;
} evalset;

/* Symbols: q, qd, qdd of every coordinate, then parameters with defaults. */
static void evalset_init(evalset *es, const sd_model *m, const sd_dynamics *d)
{
    size_t n = d->n, k = 0, i;
    es->n = n;
    for (i = 0; i < n; i++) es->syms[k++] = d->q[i];
    for (i = 0; i < n; i++) es->syms[k++] = d->qd[i];
    for (i = 0; i < n; i++) es->syms[k++] = d->qdd[i];
    for (i = 0; i < sd_model_nparams(m) && k < sizeof es->syms / sizeof es->syms[0]; i++) {
        double v;
        if (sd_model_param_default(m, i, &v)) {
            es->syms[k] = sd_model_param(m, i);
            es->vals[k++] = v;
        }
    }
    es->nsyms = k;
    /* roots: M (n*n), C (n*n), V, G, D, tau */
    es->nroots = 2 * n * n + 4 * n;
    es->roots = malloc(es->nroots * sizeof *es->roots);
    k = 0;
    for (i = 0; i < n * n; i++) es->roots[k++] = d->M[i];
    for (i = 0; i < n * n; i++) es->roots[k++] = d->C[i];
    for (i = 0; i < n; i++) es->roots[k++] = d->V[i];
    for (i = 0; i < n; i++) es->roots[k++] = d->G[i];
    for (i = 0; i < n; i++) es->roots[k++] = d->D[i];
    for (i = 0; i < n; i++) es->roots[k++] = d->tau[i];
}

/* out: M, C, V, G, D, tau in that order */
static int evalset_run(evalset *es, sd_ctx *ctx, const double *q, const double *qd,
                       const double *qdd, double *out)
{
    size_t n = es->n;
    for (size_t i = 0; i < n; i++) {
        es->vals[i] = q[i];
        es->vals[n + i] = qd[i];
        es->vals[2 * n + i] = qdd[i];
    }
    return sd_expr_eval_n(ctx, es->nroots, es->roots, es->nsyms, es->syms, es->vals, out) == SD_OK;
}

static double max_abs(const double *a, size_t n)
{
    double m = 1.0;
    for (size_t i = 0; i < n; i++)
        if (fabs(a[i]) > m) m = fabs(a[i]);
    return m;
}

static double max_err(const double *a, const double *b, size_t n)
{
    double e = 0;
    for (size_t i = 0; i < n; i++)
        if (fabs(a[i] - b[i]) > e || a[i] != a[i]) e = a[i] != a[i] ? INFINITY : fabs(a[i] - b[i]);
    return e;
}

/* The comparison of one derived model with its oracle at `nstates` states. */
/* The URDF joint name `raw` becomes the coordinate `name` by the rule of
 * docs/urdf.md: every character outside [A-Za-z0-9_] is '_' (joint_0.0 ->
 * joint_0_0).  Written from the document, not from the importer. */
static int same_ident(const char *name, const char *raw)
{
    size_t i;
    for (i = 0; raw[i]; i++) {
        char c = raw[i];
        int keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        if (name[i] != (keep ? c : '_')) return 0;
    }
    return name[i] == 0;
}

static void compare(const char *what, sd_model *m, sd_dynamics *d, const or_robot *r,
                    int nstates, double *worst)
{
    size_t n = d->n, i, j;
    evalset es;
    double *out, *outp, *outm, q[OR_MAX], qd[OR_MAX], qdd[OR_MAX], zero[OR_MAX] = {0};
    double Mo[OR_MAX * OR_MAX], t1[OR_MAX], t2[OR_MAX], Go[OR_MAX], Vo[OR_MAX], To[OR_MAX],
        Do[OR_MAX];
    CHECK_EQ_INT(n, r->ncoords);
    if (n != r->ncoords) return;
    for (i = 0; i < n; i++)
        CHECK_MSG(r->coord_name[i][0] == 0 || same_ident(sd_expr_name(d->q[i]), r->coord_name[i]),
                  "%s: coordinate %zu is %s, oracle %s", what, i, sd_expr_name(d->q[i]),
                  r->coord_name[i]);
    evalset_init(&es, m, d);
    out = malloc(3 * es.nroots * sizeof *out);
    outp = out + es.nroots;
    outm = outp + es.nroots;
    for (int s = 0; s < nstates; s++) {
        double *M = out, *C = out + n * n, *V = C + n * n, *G = V + n, *D = G + n, *tau = D + n;
        double e, sc, h = 1e-6;
        for (i = 0; i < n; i++) {
            q[i] = test_rng_symmetric(&rng_state, 3.0);
            qd[i] = test_rng_symmetric(&rng_state, 2.0);
            qdd[i] = test_rng_symmetric(&rng_state, 2.0);
        }
        CHECK(evalset_run(&es, d->ctx, q, qd, qdd, out));
        or_crba(r, q, Mo);
        or_rnea(r, q, zero, zero, 1, Go);
        or_rnea(r, q, qd, zero, 1, t1);
        for (i = 0; i < n; i++) Vo[i] = t1[i] - Go[i];
        or_rnea(r, q, qd, qdd, 1, To);
        or_friction(r, qd, Do);
        for (i = 0; i < n; i++) To[i] += Do[i];

        /* the oracle against itself: CRBA columns = RNEA(q, 0, e_j) without gravity */
        for (j = 0; j < n; j++) {
            double ej[OR_MAX] = {0};
            ej[j] = 1;
            or_rnea(r, q, zero, ej, 0, t2);
            for (i = 0; i < n; i++)
                CHECK_NEAR(Mo[i * n + j], t2[i], 1e-12);
        }

        sc = max_abs(Mo, n * n);
        e = max_err(M, Mo, n * n) / sc;
        CHECK_MSG(e <= TOL, "%s state %d: M differs by %g (relative)", what, s, e);
        if (e > *worst) *worst = e;
        sc = max_abs(Go, n);
        e = max_err(G, Go, n) / sc;
        CHECK_MSG(e <= TOL, "%s state %d: G differs by %g", what, s, e);
        if (e > *worst) *worst = e;
        sc = max_abs(Vo, n);
        e = max_err(V, Vo, n) / sc;
        CHECK_MSG(e <= TOL, "%s state %d: C qd differs by %g", what, s, e);
        if (e > *worst) *worst = e;
        sc = max_abs(To, n);
        e = max_err(tau, To, n) / sc;
        CHECK_MSG(e <= TOL, "%s state %d: tau differs by %g", what, s, e);
        if (e > *worst) *worst = e;
        sc = max_abs(Do, n);
        e = max_err(D, Do, n) / sc;
        CHECK_MSG(e <= TOL, "%s state %d: D differs by %g", what, s, e);
        /* C qd = V */
        for (i = 0; i < n; i++) {
            double cq = 0;
            for (j = 0; j < n; j++) cq += C[i * n + j] * qd[j];
            t1[i] = cq;
        }
        e = max_err(t1, V, n) / max_abs(V, n);
        CHECK_MSG(e <= TOL, "%s state %d: C qd != V by %g", what, s, e);

        /* Mdot - 2C skew-symmetric, Mdot = (M(q + h qd) - M(q - h qd)) / 2h */
        {
            double qp[OR_MAX], qm[OR_MAX], worst_sk = 0, scale;
            for (i = 0; i < n; i++) qp[i] = q[i] + h * qd[i], qm[i] = q[i] - h * qd[i];
            CHECK(evalset_run(&es, d->ctx, qp, qd, qdd, outp));
            CHECK(evalset_run(&es, d->ctx, qm, qd, qdd, outm));
            scale = max_abs(C, n * n);
            for (i = 0; i < n; i++)
                for (j = 0; j < n; j++) {
                    double nij = (outp[i * n + j] - outm[i * n + j]) / (2 * h) - 2 * C[i * n + j];
                    double nji = (outp[j * n + i] - outm[j * n + i]) / (2 * h) - 2 * C[j * n + i];
                    if (fabs(nij + nji) > worst_sk) worst_sk = fabs(nij + nji);
                }
            CHECK_MSG(worst_sk <= 1e-6 * scale, "%s state %d: Mdot - 2C not skew (%g)", what, s,
                      worst_sk);
        }
    }
    free(out);
    free(es.roots);
}


static double now(void) { return (double)clock() / CLOCKS_PER_SEC; }

static void check_file(const char *path, const or_robot *r, size_t expect_coords)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    double t0 = now(), t1, worst = 0;
    sd_model *m = sd_model_load(ctx, path);
    sd_dynamics *d = NULL;
    CHECK_MSG(m != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    if (m) {
        d = sd_model_derive(m, NULL);
        CHECK_MSG(d != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    }
    t1 = now();
    if (d) {
        CHECK_EQ_INT(d->n, expect_coords);
        compare(path, m, d, r, 5, &worst);
        printf("%-32s n=%zu derive %.3f s, worst relative error %.2e\n", path, d->n, t1 - t0,
               worst);
    }
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

static void check_urdf(const char *path, size_t expect_coords)
{
    or_robot *r = malloc(sizeof *r);
    size_t len;
    char *text = test_read_file(path, &len), err[256];
    CHECK_MSG(text != NULL, "cannot read %s", path);
    if (!text) { free(r); return; }
    CHECK_MSG(or_robot_from_urdf(r, text, len, err, sizeof err) == 0, "%s: %s", path, err);
    CHECK_EQ_INT(r->ncoords, expect_coords);
    check_file(path, r, expect_coords);
    free(text);
    free(r);
}

TEST(test_urdf_cartpole) { check_urdf("examples/robots/cartpole.urdf", 2); }
TEST(test_urdf_pendulum5) { check_urdf("examples/robots/pendulum5.urdf", 5); }
TEST(test_urdf_kuka_iiwa) { check_urdf("examples/robots/kuka_iiwa.urdf", 7); }
TEST(test_urdf_panda) { check_urdf("examples/robots/panda.urdf", 8); }

/* Everything the shared files lack: a mimic with multiplier and offset
 * (and its own damping and friction), axes off x/y/z, a rotated inertial
 * frame, a prismatic joint along a skew axis, a fixed joint, a tree. */
static const char *const tricky_urdf =
    "<robot name=\"tricky\">\n"
    "<link name=\"base\"/>\n"
    "<link name=\"a\"><inertial><origin xyz=\"0.1 0.2 0.3\" rpy=\"0.3 -0.2 0.7\"/><mass value=\"1.5\"/>"
    "<inertia ixx=\"0.2\" ixy=\"0.01\" ixz=\"-0.02\" iyy=\"0.3\" iyz=\"0.03\" izz=\"0.25\"/></inertial></link>\n"
    "<link name=\"b\"><inertial><origin xyz=\"0 0.3 0\"/><mass value=\"0.7\"/>"
    "<inertia ixx=\"0.05\" ixy=\"0\" ixz=\"0\" iyy=\"0.04\" iyz=\"0\" izz=\"0.06\"/></inertial></link>\n"
    "<link name=\"c\"><inertial><origin xyz=\"0.05 0 0.1\" rpy=\"1.5707963267949 0 0\"/><mass value=\"0.4\"/>"
    "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.015\"/></inertial></link>\n"
    "<link name=\"d\"><inertial><mass value=\"0.3\"/>"
    "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
    "<link name=\"e\"><inertial><origin xyz=\"0 0 0.2\"/><mass value=\"0.2\"/>"
    "<inertia ixx=\"0.003\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.001\"/></inertial></link>\n"
    "<joint name=\"ja\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>"
    "<origin xyz=\"0 0 0.4\" rpy=\"0.1 0.2 0.3\"/><axis xyz=\"1 1 0\"/><dynamics damping=\"0.3\"/></joint>\n"
    "<joint name=\"jb\" type=\"prismatic\"><parent link=\"a\"/><child link=\"b\"/>"
    "<origin xyz=\"0.2 0 0\"/><axis xyz=\"0 0.6 0.8\"/><dynamics friction=\"0.2\"/></joint>\n"
    "<joint name=\"jc\" type=\"continuous\"><parent link=\"a\"/><child link=\"c\"/>"
    "<origin xyz=\"0 0.1 0\" rpy=\"-1.5707963267949 0 3.14159265358979\"/><axis xyz=\"0 -1 0\"/>"
    "<mimic joint=\"ja\" multiplier=\"-2\" offset=\"0.25\"/><dynamics damping=\"0.1\" friction=\"0.05\"/></joint>\n"
    "<joint name=\"jd\" type=\"fixed\"><parent link=\"c\"/><child link=\"d\"/><origin xyz=\"0.1 0.1 0\" rpy=\"0 0.5 0\"/></joint>\n"
    "<joint name=\"je\" type=\"revolute\"><parent link=\"d\"/><child link=\"e\"/><axis xyz=\"0.2 -0.3 0.9\"/></joint>\n"
    "</robot>\n";

/* A URDF text read by the oracle (ncoords coordinates) and by symdyn,
 * derived and compared at 5 states. */
typedef struct urdf_case {
    or_robot *r;
    sd_ctx *ctx;
    sd_model *m;
    sd_dynamics *d;
} urdf_case;

/* 1 when both read it and the dynamics were compared (u->d derived). */
static int urdf_case_open(urdf_case *u, const char *name, const char *urdf, int ncoords)
{
    char err[256];
    double worst = 0;
    memset(u, 0, sizeof *u);
    u->r = malloc(sizeof *u->r);
    u->ctx = sd_ctx_new(NULL, NULL);
    CHECK_MSG(or_robot_from_urdf(u->r, urdf, strlen(urdf), err, sizeof err) == 0, "%s", err);
    CHECK_EQ_INT(u->r->ncoords, ncoords);
    u->m = sd_model_read_urdf(u->ctx, name, urdf, strlen(urdf));
    CHECK_MSG(u->m != NULL, "%s", sd_ctx_errmsg(u->ctx));
    if (u->m) u->d = sd_model_derive(u->m, NULL);
    CHECK_MSG(u->d != NULL, "%s", sd_ctx_errmsg(u->ctx));
    if (u->d) compare(name, u->m, u->d, u->r, 5, &worst);
    return u->d != NULL;
}

static void urdf_case_close(urdf_case *u)
{
    sd_dynamics_free(u->d);
    sd_model_free(u->m);
    sd_ctx_free(u->ctx);
    free(u->r);
}

TEST(test_urdf_tricky)
{
    urdf_case u;
    urdf_case_open(&u, "tricky.urdf", tricky_urdf, 3);
    urdf_case_close(&u);
}

/* A massless link with an inertia (issue 11, item 2): a foot on a fixed
 * joint with <mass value="0"/> and a nonzero, rotated inertia, and a
 * massless sensor link with an inertia on a revolute joint.  The reader
 * dropped every massless link, so M differed from the oracle by exactly
 * those inertias.  The oracle keeps them (inertia about the link origin). */
static const char *const massless_urdf =
    "<robot name=\"massless\">\n"
    "<link name=\"base\"/>\n"
    "<link name=\"leg\"><inertial><origin xyz=\"0 0 -0.25\"/><mass value=\"2\"/>"
    "<inertia ixx=\"0.05\" ixy=\"0\" ixz=\"0\" iyy=\"0.05\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
    "<link name=\"foot\"><inertial><origin xyz=\"0.03 0 0\" rpy=\"0.2 0.4 -0.1\"/><mass value=\"0\"/>"
    "<inertia ixx=\"0.02\" ixy=\"0.001\" ixz=\"0\" iyy=\"0.03\" iyz=\"-0.002\" izz=\"0.04\"/></inertial></link>\n"
    "<link name=\"sensor\"><inertial><mass value=\"0\"/>"
    "<inertia ixx=\"0.004\" ixy=\"0\" ixz=\"0\" iyy=\"0.005\" iyz=\"0\" izz=\"0.006\"/></inertial></link>\n"
    "<link name=\"frame_only\"><inertial><mass value=\"0\"/>"
    "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>\n"
    "<joint name=\"hip\" type=\"revolute\"><parent link=\"base\"/><child link=\"leg\"/>"
    "<axis xyz=\"0 1 0\"/></joint>\n"
    "<joint name=\"knee_fixed\" type=\"fixed\"><parent link=\"leg\"/><child link=\"foot\"/>"
    "<origin xyz=\"0 0 -0.5\" rpy=\"0 0.3 0\"/></joint>\n"
    "<joint name=\"ankle\" type=\"revolute\"><parent link=\"foot\"/><child link=\"sensor\"/>"
    "<origin xyz=\"0.1 0 0\"/><axis xyz=\"1 0 0\"/></joint>\n"
    "<joint name=\"tip\" type=\"fixed\"><parent link=\"sensor\"/><child link=\"frame_only\"/></joint>\n"
    "</robot>\n";

TEST(test_urdf_massless_inertia)
{
    urdf_case u;
    if (urdf_case_open(&u, "massless.urdf", massless_urdf, 2)) {
        /* only the sensor's inertia acts on the ankle coordinate */
        double q[2] = {0.3, -0.7}, Mo[4];
        or_crba(u.r, q, Mo);
        CHECK_MSG(Mo[3] > 0.0039, "oracle M[1][1] = %g lacks the sensor's inertia", Mo[3]);
    }
    urdf_case_close(&u);
}

/* Real-world-shaped files (tests/urdf/): a SolidWorks-exporter arm and a
 * xacro-generated mobile-manipulator torso (UTF-8 BOM, CRLF, mimic
 * gripper, prismatic lift), both named .xml, with many fixed links, meshes,
 * transmissions, gazebo tags and CAD-noise inertia (a 1e-6 kg part with a
 * negative principal moment, a triangle-violating IMU): sd_model_load must
 * sniff the content, load them with warnings (not refuse them), and the
 * dynamics must match the oracle. */
static void check_warnings(const char *path, size_t expect, const char *needle)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_load(ctx, path);
    char pre[300];
    size_t i, found = 0;
    CHECK_MSG(m != NULL, "%s: %s", path, sd_ctx_errmsg(ctx));
    snprintf(pre, sizeof pre, "%s:", path);
    CHECK_EQ_INT(sd_model_nwarnings(m), expect);
    for (i = 0; m && i < sd_model_nwarnings(m); i++) {
        const char *w = sd_model_warning(m, i);
        CHECK_MSG(strncmp(w, pre, strlen(pre)) == 0 && strstr(w, ": warning: inertia tensor of '"),
                  "%s: warning '%s' without position", path, w);
        if (strstr(w, needle)) found++;
    }
    CHECK_MSG(found == 1, "%s: no warning with '%s'", path, needle);
    sd_model_free(m);
    sd_ctx_free(ctx);
}

TEST(test_urdf_real_world)
{
    check_urdf("tests/urdf/sw_export_arm.xml", 6);
    check_warnings("tests/urdf/sw_export_arm.xml", 2,
                   ":331:5: warning: inertia tensor of 'camera_link' has a negative principal "
                   "moment (principal moments 1e-10, 2.1e-09, -3.5e-08)");
    check_urdf("tests/urdf/torso_gripper.xml", 4);
    check_warnings("tests/urdf/torso_gripper.xml", 1,
                   ":50:5: warning: inertia tensor of 'base_antenna_left_link' has a negative "
                   "principal moment");
}

/* A payload and a motor added to a URDF robot by a model file
 * (sd_model_read_into, the CLI's --add), and a gravity other than URDF's
 * 9.81 along -z (the CLI's --gravity): the oracle gets the same changes. */
static const char *const two_link_urdf =
    "<robot name=\"two\">\n<link name=\"base\"/>\n"
    "<link name=\"l1\"><inertial><origin xyz=\"0.2 0 0\"/><mass value=\"1.2\"/>"
    "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.02\"/></inertial></link>\n"
    "<link name=\"l2\"><inertial><origin xyz=\"0.15 0 0\"/><mass value=\"0.8\"/>"
    "<inertia ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
    "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><axis xyz=\"0 1 0\"/></joint>\n"
    "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
    "<origin xyz=\"0.4 0 0\"/><axis xyz=\"0 1 0\"/></joint>\n</robot>\n";

TEST(test_urdf_payload_gravity)
{
    static const char add[] = "# payload and motor for two.urdf\n"
                              "body payload frame l2 mass 1/2 com 0.3, 0, 0.05 inertia 0.001, 0.002, 0.003\n"
                              "motor j1 inertia 0.0001 ratio 50\n";
    or_robot *r = malloc(sizeof *r);
    char err[256];
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m;
    sd_dynamics *d = NULL;
    sd_expr *g[3];
    or_body pb;
    double worst = 0;
    CHECK_MSG(or_robot_from_urdf(r, two_link_urdf, strlen(two_link_urdf), err, sizeof err) == 0,
              "%s", err);
    CHECK_EQ_INT(r->nb, 2);
    memset(&pb, 0, sizeof pb);
    pb.parent = 1; /* l2 */
    pb.type = OR_FIXED;
    or_pose_identity(&pb.pre);
    or_pose_identity(&pb.post);
    pb.coord = -1;
    pb.mult = 1;
    pb.mass = 0.5;
    pb.com[0] = 0.3, pb.com[2] = 0.05;
    pb.I[0] = 0.001, pb.I[4] = 0.002, pb.I[8] = 0.003;
    CHECK(or_robot_add(r, &pb) == 2);
    r->motor[0] = 0.0001 * 50 * 50;
    r->g[0] = 1.5, r->g[1] = -0.25, r->g[2] = -9.7;
    m = sd_model_read_urdf(ctx, "two.urdf", two_link_urdf, strlen(two_link_urdf));
    CHECK_MSG(m != NULL, "%s", sd_ctx_errmsg(ctx));
    if (m) {
        CHECK_MSG(sd_model_read_into(m, "add.sdm", add, strlen(add)) == SD_OK, "%s",
                  sd_ctx_errmsg(ctx));
        g[0] = sd_expr_rational(ctx, 3, 2);
        g[1] = sd_expr_rational(ctx, -1, 4);
        g[2] = sd_expr_rational(ctx, -97, 10);
        CHECK(sd_model_set_gravity(m, g) == SD_OK);
        d = sd_model_derive(m, NULL);
    }
    CHECK_MSG(d != NULL, "%s", sd_ctx_errmsg(ctx));
    if (d) compare("two.urdf + add.sdm", m, d, r, 5, &worst);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    free(r);
}

/* The DH tables of /work/shared/robots/README.md (tests/oracle.c). */
TEST(test_dh_puma560)
{
    or_robot *r = malloc(sizeof *r);
    if (!r) return;
    or_robot_puma560(r);
    check_file("examples/robots/puma560.sdm", r, 6);
    /* all 60 inertial parameters, the lengths and g symbolic; the oracle
     * comparison evaluates them at their defaults */
    check_file("examples/robots/puma560_symbolic.sdm", r, 6);
    free(r);
}

TEST(test_dh_panda)
{
    or_robot *r = malloc(sizeof *r);
    if (!r) return;
    or_robot_panda(r);
    check_file("examples/robots/panda.sdm", r, 7);
    free(r);
}

/* ---- random chains and trees through the C model API ------------------- */

static sd_expr *R(sd_ctx *c, double v) { return sd_expr_real(c, v); }

static void random_model(int nb, int tree, int simplify)
{
    sd_ctx *ctx = sd_ctx_new(NULL, NULL);
    sd_model *m = sd_model_new(ctx, "random");
    or_robot *r = malloc(sizeof *r);
    int frames[OR_MAX];
    double worst = 0;
    char what[64];
    sd_expr *g[3];
    sd_dynamics *d;
    sd_derive_opts opts = {simplify ? SD_SIMPLIFY_ON : SD_SIMPLIFY_OFF, 0};
    or_robot_init(r);
    snprintf(what, sizeof what, "random %s of %d bodies", tree ? "tree" : "chain", nb);
    g[0] = R(ctx, 0.3), g[1] = R(ctx, -0.2), g[2] = sd_expr_rational(ctx, -981, 100);
    r->g[0] = 0.3, r->g[1] = -0.2, r->g[2] = -9.81;
    CHECK(sd_model_set_gravity(m, g) == SD_OK);
    for (int i = 0; i < nb; i++) {
        sd_xform x[16];
        size_t nx = 0;
        or_body b;
        or_pose t;
        char name[32];
        int kind = (int)(test_rng_uniform(&rng_state, 0, 1) * 5); /* 0-1 revolute, 2 revolute general axis, 3 prismatic, 4 fixed */
        memset(&b, 0, sizeof b);
        memset(x, 0, sizeof x);
        b.parent = tree ? (int)(test_rng_uniform(&rng_state, 0, 1) * (i + 1)) - 1 : i - 1;
        b.mult = 1;
        if (i == 0 && kind == 4) kind = 0;
        /* pre: translations and rotations about random elementary axes */
        or_pose_identity(&b.pre);
        for (int k = 0; k < 3; k++) {
            double v = test_rng_symmetric(&rng_state, 0.5);
            int ax = (int)(test_rng_uniform(&rng_state, 0, 1) * 3);
            int rot = test_rng_uniform(&rng_state, 0, 1) < 0.5;
            x[nx].kind = (sd_xform_kind)((rot ? SD_ROT_X : SD_TRANS_X) + ax);
            x[nx++].amount = R(ctx, rot ? v * 4 : v);
            if (rot) {
                if (ax == 0) or_pose_rotx(&t, v * 4);
                else if (ax == 1) or_pose_roty(&t, v * 4);
                else or_pose_rotz(&t, v * 4);
            } else {
                or_pose_trans(&t, ax == 0 ? v : 0, ax == 1 ? v : 0, ax == 2 ? v : 0);
            }
            or_pose_then(&b.pre, &t);
        }
        if (kind == 4) {
            b.type = OR_FIXED;
            b.coord = -1;
        } else {
            sd_expr *q;
            int ci;
            snprintf(name, sizeof name, "q%d", i + 1);
            ci = sd_model_add_coord(m, name, kind == 3 ? SD_PRISMATIC : SD_REVOLUTE);
            CHECK(ci >= 0);
            if (ci < 0) break;
            snprintf(r->coord_name[ci], sizeof r->coord_name[ci], "%s", name);
            b.coord = ci;
            r->ncoords = (size_t)ci + 1;
            q = sd_model_q(m, (size_t)ci);
            if (kind <= 1 || kind == 3) {
                int ax = (int)(test_rng_uniform(&rng_state, 0, 1) * 3);
                double sgn = test_rng_uniform(&rng_state, 0, 1) < 0.5 ? -1 : 1;
                b.type = kind == 3 ? OR_PRISMATIC : OR_REVOLUTE;
                b.axis[ax] = sgn;
                x[nx].kind = (sd_xform_kind)((kind == 3 ? SD_TRANS_X : SD_ROT_X) + ax);
                x[nx++].amount = sgn < 0 ? sd_expr_neg(ctx, q) : q;
            } else {
                double a[3], nn;
                do {
                    for (int k = 0; k < 3; k++) a[k] = test_rng_symmetric(&rng_state, 1);
                    nn = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
                } while (nn < 0.2);
                b.type = OR_REVOLUTE;
                x[nx].kind = SD_ROT_AXIS;
                x[nx].amount = q;
                for (int k = 0; k < 3; k++) {
                    b.axis[k] = a[k] / nn;
                    x[nx].axis[k] = R(ctx, b.axis[k]);
                }
                nx++;
            }
        }
        /* post: a translation and a rotation */
        or_pose_identity(&b.post);
        {
            double tx = test_rng_symmetric(&rng_state, 0.5), ang = test_rng_symmetric(&rng_state, 3);
            x[nx].kind = SD_TRANS_Y;
            x[nx++].amount = R(ctx, tx);
            or_pose_trans(&t, 0, tx, 0), or_pose_then(&b.post, &t);
            x[nx].kind = SD_ROT_X;
            x[nx++].amount = R(ctx, ang);
            or_pose_rotx(&t, ang), or_pose_then(&b.post, &t);
        }
        snprintf(name, sizeof name, "f%d", i + 1);
        frames[i] = sd_model_add_frame(m, name, b.parent >= 0 ? frames[b.parent] : -1, nx, x);
        CHECK_MSG(frames[i] >= 0, "%s", sd_ctx_errmsg(ctx));
        /* a physical inertia: three point masses about the com */
        {
            sd_expr *com[3], *I[9];
            double w[3], pts[3][3];
            b.mass = 0.5 + 2 * test_rng_uniform(&rng_state, 0, 1);
            for (int k = 0; k < 3; k++) b.com[k] = test_rng_symmetric(&rng_state, 0.4), com[k] = R(ctx, b.com[k]);
            for (int k = 0; k < 3; k++) {
                w[k] = b.mass / 3 * 0.3;
                for (int l = 0; l < 3; l++) pts[k][l] = test_rng_symmetric(&rng_state, 0.3);
            }
            for (int a = 0; a < 3; a++)
                for (int c = 0; c < 3; c++) {
                    double s = 0;
                    for (int k = 0; k < 3; k++) {
                        double r2 = pts[k][0] * pts[k][0] + pts[k][1] * pts[k][1] + pts[k][2] * pts[k][2];
                        s += w[k] * ((a == c ? r2 : 0) - pts[k][a] * pts[k][c]);
                    }
                    b.I[3 * a + c] = s;
                }
            for (int k = 0; k < 9; k++) I[k] = R(ctx, b.I[k]);
            snprintf(name, sizeof name, "b%d", i + 1);
            CHECK_MSG(sd_model_add_body(m, name, frames[i], R(ctx, b.mass), com, I) == SD_OK, "%s",
                      sd_ctx_errmsg(ctx));
        }
        if (b.coord >= 0 && test_rng_uniform(&rng_state, 0, 1) < 0.5) {
            b.damping = test_rng_uniform(&rng_state, 0, 1);
            CHECK(sd_model_add_viscous(m, (size_t)b.coord, R(ctx, b.damping)) == SD_OK);
        }
        or_robot_add(r, &b);
    }
    if (r->ncoords == 0) { /* all fixed: nothing to derive */
        sd_model_free(m);
        sd_ctx_free(ctx);
        free(r);
        return;
    }
    d = sd_model_derive(m, &opts);
    CHECK_MSG(d != NULL, "%s: %s", what, sd_ctx_errmsg(ctx));
    if (d) compare(what, m, d, r, 3, &worst);
    sd_dynamics_free(d);
    sd_model_free(m);
    sd_ctx_free(ctx);
    free(r);
}

TEST(test_random_chains)
{
    for (int k = 0; k < 8; k++) random_model(1 + k, 0, k % 2);
}

TEST(test_random_trees)
{
    for (int k = 0; k < 8; k++) random_model(8 - k, 1, k % 2);
}

/* ---- generated URDF robots with generic geometry (tests/gen_robot.h) ---- */

/* A generated robot through both readers (gen_robot_load.h), its dynamics
 * against the oracle's. */
static void check_generated(uint64_t seed, int njoints, int tree, int flags)
{
    gen_robot_loaded g;
    sd_dynamics *d = NULL;
    double worst = 0, t0 = now();
    gen_robot_load(&g, seed, njoints, tree, flags);
    if (g.m) d = sd_model_derive(g.m, NULL);
    CHECK_MSG(!g.m || d != NULL, "%s: %s", g.what, sd_ctx_errmsg(g.ctx));
    if (d) {
        CHECK_EQ_INT(d->n, (size_t)njoints);
        compare(g.what, g.m, d, g.oracle, 3, &worst);
        printf("%-40s derive %.3f s, worst relative error %.2e\n", g.what, now() - t0, worst);
    }
    sd_dynamics_free(d);
    gen_robot_unload(&g);
}

/* The same spec gives the same text: the benchmark's rows name a seed. */
TEST(test_generated_deterministic)
{
    gen_robot_spec spec = {7, 5, 1, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED}, bad = {7, 0, 0, 0};
    size_t la, lb;
    char *a = gen_robot_urdf(&spec, &la), *b = gen_robot_urdf(&spec, &lb);
    CHECK(a && b && la == lb && memcmp(a, b, la) == 0);
    spec.seed = 8;
    free(b);
    b = gen_robot_urdf(&spec, &lb);
    CHECK(b && (la != lb || memcmp(a, b, la) != 0));
    CHECK(gen_robot_urdf(&bad, NULL) == NULL);
    free(a);
    free(b);
}

TEST(test_generated_chains)
{
    check_generated(1, 2, 0, 0);
    check_generated(2, 4, 0, GEN_ROBOT_PRISMATIC);
    check_generated(3, 4, 0, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED);
#ifdef NDEBUG
    /* the chain of issue 17's op counts: its M, C, G and tau are the
     * recursions on frames along its axes (line_frames.c).  Optimised
     * builds only: the sanitizer build takes seconds for it, and
     * test_composite checks those forms there too. */
    check_generated(1, 7, 0, 0);
#endif
}

TEST(test_generated_trees)
{
    check_generated(4, 6, 1, GEN_ROBOT_FIXED);
    check_generated(9, 6, 1, GEN_ROBOT_PRISMATIC | GEN_ROBOT_FIXED);
}

int main(void)
{
    RUN(test_urdf_cartpole);
    RUN(test_urdf_pendulum5);
    RUN(test_urdf_kuka_iiwa);
    RUN(test_urdf_panda);
    RUN(test_urdf_tricky);
    RUN(test_urdf_massless_inertia);
    RUN(test_urdf_real_world);
    RUN(test_urdf_payload_gravity);
    RUN(test_dh_puma560);
    RUN(test_dh_panda);
    RUN(test_random_chains);
    RUN(test_random_trees);
    RUN(test_generated_deterministic);
    RUN(test_generated_chains);
    RUN(test_generated_trees);
    return TEST_REPORT();
}
