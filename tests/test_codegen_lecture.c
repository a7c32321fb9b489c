/* tests/test_codegen_lecture.c -- the compiled headers generated from the
 * lecture examples (every examples/lecture model, by tests/codegen.cmake) against
 * reference values written here independently from
 * /work/shared/LECTURE_EXAMPLES.md, at 1000 random states and parameter sets
 * each: relative error <= 1e-12 in double, <= 1e-4 in float.  C is the
 * Christoffel-symbol matrix, worked out by hand per example. */
#include <stdlib.h>

#include "test.h"

#include "cart_spring.h"
#include "cart_spring_f.h"
#include "elastic_joint.h"
#include "elastic_joint_f.h"
#include "pendulum.h"
#include "pendulum_f.h"
#include "pendulum_motor.h"
#include "pendulum_motor_f.h"
#include "planar2.h"
#include "planar2_f.h"
#include "polar.h"
#include "polar_f.h"
#include "single_link.h"
#include "single_link_f.h"
#include "slider_pendulum.h"
#include "slider_pendulum_f.h"

#define MAXN 2

typedef struct ref {
    double M[MAXN * MAXN], C[MAXN * MAXN], G[MAXN], D[MAXN], T, U;
} ref;

static uint64_t rng = 0x9E3779B97F4A7C15ULL;

/* p: parameters in the order of the model file; n: degrees of freedom */

/* 1: F = m xdd + k x */
static void ref_cart_spring(const double *p, const double *q, const double *qd, ref *r)
{
    double m = p[0], k = p[1];
    memset(r, 0, sizeof *r);
    r->M[0] = m;
    r->G[0] = k * q[0];
    r->T = 0.5 * m * qd[0] * qd[0];
    r->U = 0.5 * k * q[0] * q[0];
}

/* 2: m l^2 qdd + m g l cos q = tau - F qd (angle from the horizontal) */
static void ref_pendulum(const double *p, const double *q, const double *qd, ref *r)
{
    double m = p[0], l = p[1], g = p[2], F = p[3];
    memset(r, 0, sizeof *r);
    r->M[0] = m * l * l;
    r->G[0] = m * g * l * cos(q[0]);
    r->D[0] = F * qd[0];
    r->T = 0.5 * m * l * l * qd[0] * qd[0];
    r->U = m * g * l * sin(q[0]);
}

/* 3: (m l^2 + I_m k_r^2) qdd + m g l sin q = tau - F qd */
static void ref_pendulum_motor(const double *p, const double *q, const double *qd, ref *r)
{
    double m = p[0], l = p[1], g = p[2], F = p[3], Im = p[4], kr = p[5];
    memset(r, 0, sizeof *r);
    r->M[0] = m * l * l + Im * kr * kr;
    r->G[0] = m * g * l * sin(q[0]);
    r->D[0] = F * qd[0];
    r->T = 0.5 * r->M[0] * qd[0] * qd[0];
    r->U = -m * g * l * cos(q[0]);
}

/* 4: I qdd + B qd + M g l sin q = u */
static void ref_single_link(const double *p, const double *q, const double *qd, ref *r)
{
    double I = p[0], B = p[1], Mm = p[2], g = p[3], l = p[4];
    memset(r, 0, sizeof *r);
    r->M[0] = I;
    r->G[0] = Mm * g * l * sin(q[0]);
    r->D[0] = B * qd[0];
    r->T = 0.5 * I * qd[0] * qd[0];
    r->U = Mm * g * l * (1.0 - cos(q[0]));
}

/* 5: J_l qdd1 + M g l sin q1 + k (q1 - q2) = 0 ; J_m qdd2 + k (q2 - q1) = u */
static void ref_elastic_joint(const double *p, const double *q, const double *qd, ref *r)
{
    double Jl = p[0], Jm = p[1], Mm = p[2], g = p[3], l = p[4], k = p[5];
    memset(r, 0, sizeof *r);
    r->M[0] = Jl;
    r->M[3] = Jm;
    r->G[0] = Mm * g * l * sin(q[0]) + k * (q[0] - q[1]);
    r->G[1] = k * (q[1] - q[0]);
    r->T = 0.5 * Jl * qd[0] * qd[0] + 0.5 * Jm * qd[1] * qd[1];
    r->U = Mm * g * l * (1.0 - cos(q[0])) + 0.5 * k * (q[0] - q[1]) * (q[0] - q[1]);
}

/* 6: m qdd1 - m q1 qd2^2 + m g sin q2 = tau1 ;
 *    m q1^2 qdd2 + 2 m q1 qd1 qd2 + m g q1 cos q2 = tau2 */
static void ref_polar(const double *p, const double *q, const double *qd, ref *r)
{
    double m = p[0], g = p[1];
    memset(r, 0, sizeof *r);
    r->M[0] = m;
    r->M[3] = m * q[0] * q[0];
    r->C[1] = -m * q[0] * qd[1];
    r->C[2] = m * q[0] * qd[1];
    r->C[3] = m * q[0] * qd[0];
    r->G[0] = m * g * sin(q[1]);
    r->G[1] = m * g * q[0] * cos(q[1]);
    r->T = 0.5 * m * (qd[0] * qd[0] + q[0] * q[0] * qd[1] * qd[1]);
    r->U = m * g * q[0] * sin(q[1]);
}

/* 7: (m1 + m2) qdd1 - m2 l sin q2 qdd2 - m2 l cos q2 qd2^2 = tau1 ;
 *    m2 l^2 qdd2 - m2 l sin q2 qdd1 + m2 g l cos q2 = tau2  (the corrected form) */
static void ref_slider_pendulum(const double *p, const double *q, const double *qd, ref *r)
{
    double m1 = p[0], m2 = p[1], l = p[2], g = p[3];
    memset(r, 0, sizeof *r);
    r->M[0] = m1 + m2;
    r->M[1] = r->M[2] = -m2 * l * sin(q[1]);
    r->M[3] = m2 * l * l;
    r->C[1] = -m2 * l * cos(q[1]) * qd[1];
    r->G[1] = m2 * g * l * cos(q[1]);
    r->T = 0.5 * m1 * qd[0] * qd[0] +
           0.5 * m2 * (qd[0] * qd[0] + l * l * qd[1] * qd[1] - 2.0 * l * qd[0] * qd[1] * sin(q[1]));
    r->U = m2 * g * l * sin(q[1]);
}

/* 8: the 2-DOF planar arm, point masses at the link ends */
static void ref_planar2(const double *p, const double *q, const double *qd, ref *r)
{
    double m1 = p[0], m2 = p[1], a1 = p[2], a2 = p[3], g = p[4];
    double c2 = cos(q[1]), s2 = sin(q[1]), h = m2 * a1 * a2 * s2;
    memset(r, 0, sizeof *r);
    r->M[0] = (m1 + m2) * a1 * a1 + m2 * a2 * a2 + 2.0 * m2 * a1 * a2 * c2;
    r->M[1] = r->M[2] = m2 * a2 * a2 + m2 * a1 * a2 * c2;
    r->M[3] = m2 * a2 * a2;
    r->C[0] = -h * qd[1];
    r->C[1] = -h * (qd[0] + qd[1]);
    r->C[2] = h * qd[0];
    r->G[0] = (m1 + m2) * g * a1 * cos(q[0]) + m2 * g * a2 * cos(q[0] + q[1]);
    r->G[1] = m2 * g * a2 * cos(q[0] + q[1]);
    r->T = 0.5 * (r->M[0] * qd[0] * qd[0] + 2.0 * r->M[1] * qd[0] * qd[1] + r->M[3] * qd[1] * qd[1]);
    r->U = (m1 + m2) * g * a1 * sin(q[0]) + m2 * g * a2 * sin(q[0] + q[1]);
}

/* worst relative error |a - b| / max(1, |b|) of one quantity */
static void track(double *worst, double a, double b)
{
    double s = fabs(b) > 1.0 ? fabs(b) : 1.0, e = fabs(a - b) / s;
    if (!(e <= *worst)) *worst = e; /* NaN counts as worst */
}

/* Compares header P (number type R) with reference REF over 1000 random
 * states; tau is checked against M qdd + C qd + G + D of the reference and
 * forward_dynamics against qdd. */
#define CHECK_MODEL(P, REF, NDOF, TOL)                                                       \
    do {                                                                                     \
        P##_params par;                                                                      \
        P##_real *pa = (P##_real *)(void *)&par;                                             \
        size_t npar = sizeof par / sizeof(P##_real), k;                                      \
        double w[8] = {0, 0, 0, 0, 0, 0, 0, 0};                                              \
        int it, i, j, rc_bad = 0;                                                            \
        CHECK_EQ_INT(P##_DOF, NDOF);                                                         \
        for (it = 0; it < 1000; it++) {                                                      \
            double dp[16], dq[NDOF], dqd[NDOF], dqdd[NDOF], tau_ref[NDOF];                   \
            P##_real q[NDOF], qd[NDOF], qdd[NDOF], M[NDOF * NDOF], C[NDOF * NDOF], G[NDOF];  \
            P##_real D[NDOF], tau[NDOF], acc[NDOF];                                          \
            ref rf;                                                                          \
            for (k = 0; k < npar; k++) {                                                     \
                pa[k] = (P##_real)test_rng_uniform(&rng, 0.5, 2.0);                          \
                dp[k] = (double)pa[k];                                                       \
            }                                                                                \
            for (i = 0; i < NDOF; i++) {                                                     \
                q[i] = (P##_real)test_rng_uniform(&rng, -3.0, 3.0);                          \
                qd[i] = (P##_real)test_rng_uniform(&rng, -2.0, 2.0);                         \
                qdd[i] = (P##_real)test_rng_uniform(&rng, -2.0, 2.0);                        \
                dq[i] = (double)q[i];                                                        \
                dqd[i] = (double)qd[i];                                                      \
                dqdd[i] = (double)qdd[i];                                                    \
            }                                                                                \
            REF(dp, dq, dqd, &rf);                                                           \
            P##_mass_matrix(&par, q, M);                                                     \
            P##_coriolis_matrix(&par, q, qd, C);                                             \
            P##_gravity(&par, q, G);                                                         \
            P##_dissipation(&par, q, qd, D);                                                 \
            P##_inverse_dynamics(&par, q, qd, qdd, tau);                                     \
            for (i = 0; i < NDOF; i++) {                                                     \
                tau_ref[i] = rf.G[i] + rf.D[i];                                              \
                for (j = 0; j < NDOF; j++) {                                                 \
                    tau_ref[i] += rf.M[i * NDOF + j] * dqdd[j] + rf.C[i * NDOF + j] * dqd[j]; \
                    track(&w[0], (double)M[i * NDOF + j], rf.M[i * NDOF + j]);               \
                    track(&w[1], (double)C[i * NDOF + j], rf.C[i * NDOF + j]);               \
                }                                                                            \
                track(&w[2], (double)G[i], rf.G[i]);                                         \
                track(&w[3], (double)D[i], rf.D[i]);                                         \
                track(&w[4], (double)tau[i], tau_ref[i]);                                    \
            }                                                                                \
            track(&w[5], (double)P##_kinetic_energy(&par, q, qd), rf.T);                     \
            track(&w[6], (double)P##_potential_energy(&par, q), rf.U);                       \
            if (P##_forward_dynamics(&par, q, qd, tau, acc) != 0) rc_bad++;                  \
            else                                                                             \
                for (i = 0; i < NDOF; i++)                                                   \
                    track(&w[7], (double)acc[i], dqdd[i]);                                   \
        }                                                                                    \
        printf("%-18s M %.1e C %.1e G %.1e D %.1e tau %.1e T %.1e U %.1e fwd %.1e\n", #P,   \
               w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7]);                              \
        CHECK_MSG(w[0] <= (TOL), "%s: M error %g", #P, w[0]);                                \
        CHECK_MSG(w[1] <= (TOL), "%s: C error %g", #P, w[1]);                                \
        CHECK_MSG(w[2] <= (TOL), "%s: G error %g", #P, w[2]);                                \
        CHECK_MSG(w[3] <= (TOL), "%s: D error %g", #P, w[3]);                                \
        CHECK_MSG(w[4] <= (TOL), "%s: tau error %g", #P, w[4]);                              \
        CHECK_MSG(w[5] <= (TOL), "%s: T error %g", #P, w[5]);                                \
        CHECK_MSG(w[6] <= (TOL), "%s: U error %g", #P, w[6]);                                \
        CHECK_MSG(w[7] <= (TOL) * 1e3, "%s: forward error %g", #P, w[7]);                    \
        CHECK_EQ_INT(rc_bad, 0);                                                             \
    } while (0)

TEST(cart_spring_values)
{
    CHECK_MODEL(cart_spring, ref_cart_spring, 1, 1e-12);
    CHECK_MODEL(cart_spring_f, ref_cart_spring, 1, 1e-4);
}
TEST(pendulum_values)
{
    CHECK_MODEL(pendulum, ref_pendulum, 1, 1e-12);
    CHECK_MODEL(pendulum_f, ref_pendulum, 1, 1e-4);
}
TEST(pendulum_motor_values)
{
    CHECK_MODEL(pendulum_motor, ref_pendulum_motor, 1, 1e-12);
    CHECK_MODEL(pendulum_motor_f, ref_pendulum_motor, 1, 1e-4);
}
TEST(single_link_values)
{
    CHECK_MODEL(single_link, ref_single_link, 1, 1e-12);
    CHECK_MODEL(single_link_f, ref_single_link, 1, 1e-4);
}
TEST(elastic_joint_values)
{
    CHECK_MODEL(elastic_joint, ref_elastic_joint, 2, 1e-12);
    CHECK_MODEL(elastic_joint_f, ref_elastic_joint, 2, 1e-4);
}
TEST(polar_values)
{
    CHECK_MODEL(polar, ref_polar, 2, 1e-12);
    CHECK_MODEL(polar_f, ref_polar, 2, 1e-4);
}
TEST(slider_pendulum_values)
{
    CHECK_MODEL(slider_pendulum, ref_slider_pendulum, 2, 1e-12);
    CHECK_MODEL(slider_pendulum_f, ref_slider_pendulum, 2, 1e-4);
}
TEST(planar2_values)
{
    CHECK_MODEL(planar2, ref_planar2, 2, 1e-12);
    CHECK_MODEL(planar2_f, ref_planar2, 2, 1e-4);
}

/* a reference that is wrong must be caught: the lecture's misprinted second
 * equation of example 7 (m2 l^2 qdd1 - m2 l qd1 sin q2 + ...) */
TEST(misprint_is_rejected)
{
    slider_pendulum_params par = {1.0, 1.5, 0.7, 9.81};
    double q[2] = {0.3, 0.9}, qd[2] = {0.4, -1.1}, qdd[2] = {0.8, -0.2}, wrong;
    double m2 = 1.5, l = 0.7, g = 9.81;
    slider_pendulum_real tau[2];
    slider_pendulum_inverse_dynamics(&par, q, qd, qdd, tau);
    wrong = m2 * l * l * qdd[0] - m2 * l * qd[0] * sin(q[1]) + m2 * g * l * cos(q[1]);
    CHECK(fabs(tau[1] - wrong) > 1e-3);
    CHECK_NEAR(tau[1], m2 * l * l * qdd[1] - m2 * l * sin(q[1]) * qdd[0] + m2 * g * l * cos(q[1]),
               1e-12);
}

int main(void)
{
    RUN(cart_spring_values);
    RUN(pendulum_values);
    RUN(pendulum_motor_values);
    RUN(single_link_values);
    RUN(elastic_joint_values);
    RUN(polar_values);
    RUN(slider_pendulum_values);
    RUN(planar2_values);
    RUN(misprint_is_rejected);
    return TEST_REPORT();
}
