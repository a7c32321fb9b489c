/* tests/codegen/fd_status.c -- forward_dynamics' failure semantics (issue
 * 11, item 7), on a header whose M is not constant (planar2, double and
 * float).  Built twice by tests/codegen.cmake, plain and with -ffast-math,
 * which assumes no NaN or Inf and so drops tests such as !(d > 0.0):
 *   - NaN or Inf in q, qd, tau or a parameter: nonzero, q'' all NaN;
 *   - M singular to working precision (every parameter 0; a2 = 1e-30,
 *     pivot 1e-60 next to tr(M) ~ 3): 1, q'' all NaN;
 *   - an ordinary state: 0 and forward(inverse(qdd)) = qdd.
 * NaN is recognised by its bit pattern, since isnan() is not reliable
 * under -ffast-math either.  under_test.h includes the header, defines PFX. */
#include <stdint.h>
#include <string.h>

#include "test.h"
#include "under_test.h"

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

typedef F(real) R;
enum { N = F(DOF) };

static int is_nan_bits(R x)
{
    if (sizeof x == sizeof(float)) {
        uint32_t u;
        float f = (float)x;
        memcpy(&u, &f, sizeof u);
        return (u & 0x7f800000u) == 0x7f800000u && (u & 0x007fffffu) != 0;
    } else {
        uint64_t u;
        double d = (double)x;
        memcpy(&u, &d, sizeof u);
        return (u & 0x7ff0000000000000u) == 0x7ff0000000000000u && (u & 0x000fffffffffffffu) != 0;
    }
}

static R bits_nan(void)
{
    double d;
    uint64_t u = 0x7ff8000000000000u;
    memcpy(&d, &u, sizeof d);
    return (R)d;
}

static R bits_inf(void)
{
    double d;
    uint64_t u = 0x7ff0000000000000u;
    memcpy(&d, &u, sizeof d);
    return (R)d;
}

static void base_state(F(params) *p, R *q, R *qd, R *tau)
{
    int i;
    F(default_params)(p);
    p->m1 = 1.5f;
    p->m2 = 0.75f;
    p->a1 = 1.0f;
    p->a2 = 0.5f;
    p->g = 9.81f;
    for (i = 0; i < N; i++) {
        q[i] = (R)(0.3 + 0.2 * i);
        qd[i] = (R)(-0.4 + 0.3 * i);
        tau[i] = (R)(0.7 - 0.5 * i);
    }
}

/* forward_dynamics with q'' prefilled by a finite marker: rc, and in
 * *all_nan whether every q''[i] came back NaN */
static int fd(const F(params) *p, const R *q, const R *qd, const R *tau, int *all_nan)
{
    R qdd[N];
    int i, rc;
    for (i = 0; i < N; i++) qdd[i] = 7.0f;
    rc = F(forward_dynamics)(p, q, qd, tau, qdd);
    *all_nan = 1;
    for (i = 0; i < N; i++) *all_nan &= is_nan_bits(qdd[i]);
    return rc;
}

TEST(ordinary_state)
{
    F(params) p;
    R q[N], qd[N], tau[N], qdd[N], want[N];
    int i;
    base_state(&p, q, qd, tau);
    for (i = 0; i < N; i++) want[i] = (R)(0.25 * i - 0.6);
    F(inverse_dynamics)(&p, q, qd, want, tau);
    CHECK_EQ_INT(F(forward_dynamics)(&p, q, qd, tau, qdd), 0);
    for (i = 0; i < N; i++) CHECK_NEAR((double)qdd[i], (double)want[i], sizeof(R) == 4 ? 1e-4 : 1e-12);
}

TEST(non_finite_inputs)
{
    R bad[2];
    int which, k, all_nan;
    bad[0] = bits_nan();
    bad[1] = bits_inf();
    for (k = 0; k < 2; k++) {
        for (which = 0; which < 4; which++) {
            F(params) p;
            R q[N], qd[N], tau[N];
            int rc;
            base_state(&p, q, qd, tau);
            if (which == 0) q[N - 1] = bad[k];
            if (which == 1) qd[0] = k ? -bad[k] : bad[k];
            if (which == 2) tau[N - 1] = bad[k];
            if (which == 3) p.m2 = bad[k];
            rc = fd(&p, q, qd, tau, &all_nan);
            CHECK_MSG(rc != 0, "%s in input %d: returned 0", k ? "Inf" : "NaN", which);
            CHECK_MSG(all_nan, "%s in input %d: q'' not all NaN", k ? "Inf" : "NaN", which);
        }
    }
}

TEST(singular_to_working_precision)
{
    F(params) p;
    R q[N], qd[N], tau[N];
    size_t k, np = sizeof p / sizeof(R);
    int all_nan;
    base_state(&p, q, qd, tau);
    p.a2 = (R)1e-30; /* float: 0 after rounding, M22 = 0 */
    CHECK_EQ_INT(fd(&p, q, qd, tau, &all_nan), 1);
    CHECK(all_nan);
    for (k = 0; k < np; k++) ((R *)(void *)&p)[k] = 0;
    CHECK_EQ_INT(fd(&p, q, qd, tau, &all_nan), 1);
    CHECK(all_nan);
    /* well inside the tolerance: a light but not negligible second link */
    base_state(&p, q, qd, tau);
    p.a2 = (R)1e-3;
    CHECK_EQ_INT(fd(&p, q, qd, tau, &all_nan), 0);
    CHECK(!all_nan);
}

int main(void)
{
    RUN(ordinary_state);
    RUN(non_finite_inputs);
    RUN(singular_to_working_precision);
    return TEST_REPORT();
}
