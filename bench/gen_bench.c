/* bench/gen_bench.c -- symdyn_gen_bench: nanoseconds per call of the
 * generated C functions (mass_matrix, coriolis_matrix, gravity,
 * inverse_dynamics, forward_dynamics; with -DGB_DERIVATIVES the derivatives
 * of the dynamics next to inverse_dynamics).
 *
 * This file is compiled once per model, against the header that the CLI
 * generated at build time (`symdyn c MODEL --prefix gb_NAME -o gb_NAME.h`,
 * cmake/part_bench.cmake), with
 *     -DGB_PREFIX=gb_NAME -DGB_HEADER="gb_NAME.h" -DGB_LABEL="path"
 * giving a function gb_NAME_bench(); and once more with
 *     -DGB_MAIN -DGB_MODELS="X(gb_a)X(gb_b)..."
 * as the driver that calls them all.  The generated code is compiled with
 * -O2 as a user would compile it.
 *
 * Method: 64 pseudo-random states (q, qd, qdd, tau in [-1, 1]) are cycled
 * through so the compiler cannot hoist the work out of the loop; every
 * output feeds a volatile sink.  The calls per batch are calibrated so a
 * batch takes about 0.2 ms; the figure printed is the median over 31
 * batches.  The whole program takes well under a second per model. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../tests/test_rng.h"

#define GB_CAT_(a, b) a##b
#define GB_CAT(a, b) GB_CAT_(a, b)

#define GB_NSTATES 64
#define GB_BATCHES 31
#define GB_TARGET_NS 200000.0

static double gb_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* Makes the compiler assume the array is read: every output entry must be
 * computed (summing one entry lets it drop the rest, and entries that are
 * structurally constant would take no time at all). */
#if defined(__GNUC__)
#define GB_USE(arr) __asm__ __volatile__("" : : "g"(arr) : "memory")
#else
#define GB_USE(arr) ((void)0)
#endif

/* Every benchmark draws its states from the same seed, so runs compare. */
#define GB_SEED 88172645463325252ULL

static int gb_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Runs the statements (which use state s) `count` times; returns ns per call. */
#define GB_TIME(count, ...)                                                  \
    do {                                                                      \
        double t0_ = gb_now_ns();                                             \
        for (long k_ = 0; k_ < (count); k_++) {                               \
            int s = (int)(k_ & (GB_NSTATES - 1));                             \
            __VA_ARGS__;                                                      \
        }                                                                     \
        ns_ = (gb_now_ns() - t0_) / (double)(count);                          \
    } while (0)

#define GB_MEASURE(result, ...)                                              \
    do {                                                                      \
        double ns_ = 0, v_[GB_BATCHES];                                       \
        long cnt_ = 64;                                                       \
        for (;;) { /* calibrate: a batch of about GB_TARGET_NS */             \
            GB_TIME(cnt_, __VA_ARGS__);                                              \
            if (ns_ * (double)cnt_ >= GB_TARGET_NS || cnt_ >= (1L << 24))     \
                break;                                                        \
            cnt_ *= 2;                                                        \
        }                                                                     \
        for (int b_ = 0; b_ < GB_BATCHES; b_++) {                             \
            GB_TIME(cnt_, __VA_ARGS__);                                              \
            v_[b_] = ns_;                                                     \
        }                                                                     \
        qsort(v_, GB_BATCHES, sizeof v_[0], gb_cmp);                          \
        (result) = v_[GB_BATCHES / 2];                                        \
    } while (0)

#if defined(GB_MAIN)

#define X(p) void GB_CAT(p, _bench)(void);
GB_MODELS
#undef X
#define X(p) void GB_CAT(p, _bench_derivatives)(void);
GB_DERIV_MODELS
#undef X
#ifdef GB_REG_MODELS
#define X(p) void GB_CAT(p, _bench_regressor)(void);
GB_REG_MODELS
#undef X
#endif

#ifdef GB_KERNEL_HEADER
#include GB_KERNEL_HEADER /* for its sin/cos kernel, the same in every header */
#endif

/* What the trigonometry alone costs: sin and cos of 4 angles, the least a
 * gravity vector that depends on 4 joint angles (the PUMA's q2..q5) must
 * compute; by libm (gcc fuses each pair into one sincos) and by the
 * generated headers' own kernel. */
static void gb_trig_floor(void)
{
    static double q[GB_NSTATES][4];
    static volatile double sink;
    double acc = 0, t_libm, t_kernel = 0;
    uint64_t x = GB_SEED;
    for (int s = 0; s < GB_NSTATES; s++)
        for (int i = 0; i < 4; i++) {
            q[s][i] = test_rng_uniform(&x, 0, 1) * 2.0 - 1.0;
        }
    GB_MEASURE(t_libm, for (int i = 0; i < 4; i++) acc += sin(q[s][i]) * cos(q[s][i]));
#ifdef GB_KERNEL
    GB_MEASURE(t_kernel, for (int i = 0; i < 4; i++) {
        double sv, cv;
        GB_KERNEL(q[s][i], &sv, &cv);
        acc += sv * cv;
    });
#endif
    sink = acc;
    (void)sink;
    printf("\nsin and cos of 4 angles: libm %.1f ns", t_libm);
    if (t_kernel > 0) printf(", the generated headers' kernel %.1f ns", t_kernel);
    printf("\n");
}

#ifdef GB_KERNEL_F_HEADER
#include GB_KERNEL_F_HEADER
#include GB_KERNEL_FW_HEADER
/* The float kernel (--float) on its range, beyond it (|x| in (400, 800]:
 * the <math.h> fallback), and the --assume-wrapped kernel on [-pi, pi]:
 * what leaving an angle unwrapped costs (docs/firmware.md). */
static void gb_trig_float(void)
{
    static float q[GB_NSTATES][4], far[GB_NSTATES][4];
    static volatile float sink;
    float acc = 0;
    double t_libm, t_in, t_far, t_wrapped;
    uint64_t x = GB_SEED;
    for (int s = 0; s < GB_NSTATES; s++)
        for (int i = 0; i < 4; i++) {
            q[s][i] = (float)(test_rng_uniform(&x, 0, 1) * 6.2 - 3.1);
            far[s][i] = q[s][i] > 0 ? 400.5f + 128.0f * q[s][i] : -400.5f + 128.0f * q[s][i];
        }
    GB_MEASURE(t_libm, for (int i = 0; i < 4; i++) acc += sinf(q[s][i]) * cosf(q[s][i]));
    GB_MEASURE(t_in, for (int i = 0; i < 4; i++) {
        float sv, cv;
        GB_KERNEL_F(q[s][i], &sv, &cv);
        acc += sv * cv;
    });
    GB_MEASURE(t_far, for (int i = 0; i < 4; i++) {
        float sv, cv;
        GB_KERNEL_F(far[s][i], &sv, &cv);
        acc += sv * cv;
    });
    GB_MEASURE(t_wrapped, for (int i = 0; i < 4; i++) {
        float sv, cv;
        GB_KERNEL_FW(q[s][i], &sv, &cv);
        acc += sv * cv;
    });
    sink = acc;
    (void)sink;
    printf("float, 4 angles: libm sinf+cosf %.1f ns; kernel |x| <= pi %.1f ns, "
           "400 < |x| <= 800 (libm fallback) %.1f ns; --assume-wrapped kernel %.1f ns\n",
           t_libm, t_in, t_far, t_wrapped);
}
#endif

int main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    printf("generated code, ns per call (median of %d batches, -O2)\n\n", GB_BATCHES);
    printf("%-42s %3s %12s %12s %12s %12s %12s\n", "model", "n", "mass_matrix", "coriolis",
           "gravity", "inverse_dyn", "forward_dyn");
#define X(p) GB_CAT(p, _bench)();
    GB_MODELS
#undef X
    printf("\nderivatives of the dynamics (symdyn c --derivatives): operations (add + mul +\n"
           "div, --stats) and ns per call; x ID: the derivatives' operations over inverse_dynamics'\n\n");
    printf("%-30s %3s %14s %22s %22s\n", "model", "n", "inverse_dyn", "inverse_dyn_deriv",
           "forward_dyn_deriv");
    printf("%-30s %3s %6s %7s %6s %7s %8s %6s %7s %8s\n", "", "", "ops", "ns", "ops", "ns", "x ID",
           "ops", "ns", "x ID");
#define X(p) GB_CAT(p, _bench_derivatives)();
    GB_DERIV_MODELS
#undef X
#ifdef GB_REG_MODELS
    printf("\nregressor functions (symdyn c --regressor), ns per call\n\n");
    printf("%-42s %3s %5s %5s %12s %12s %14s\n", "model", "n", "nstd", "nbase", "inverse_dyn",
           "regressor", "base_regressor");
#define X(p) GB_CAT(p, _bench_regressor)();
    GB_REG_MODELS
#undef X
#endif
    gb_trig_floor();
#ifdef GB_KERNEL_F_HEADER
    gb_trig_float();
#endif
    return 0;
}

#elif defined(GB_PREFIX)

#include GB_HEADER

#define P(name) GB_CAT(GB_PREFIX, name)
#define N P(_DOF)
typedef P(_real) gb_real;

void P(_bench)(void);

static volatile double P(_sink);

typedef struct P(_states) {
    gb_real q[GB_NSTATES][N], qd[GB_NSTATES][N], qdd[GB_NSTATES][N], tau[GB_NSTATES][N];
} P(_states);

/* States in [-1, 1]: of each coordinate q, qd, qdd (and tau with nvec 4),
 * drawn in that order (a benchmark without tau sees the same sequence it
 * always saw). */
static void P(_random_states)(P(_states) *st, int nvec)
{
    uint64_t x = GB_SEED;
    for (int s = 0; s < GB_NSTATES; s++)
        for (int i = 0; i < N; i++) {
            gb_real *v[4] = {&st->q[s][i], &st->qd[s][i], &st->qdd[s][i], &st->tau[s][i]};
            for (int k = 0; k < nvec; k++) *v[k] = (gb_real)(test_rng_uniform(&x, 0, 1) * 2.0 - 1.0);
        }
}

#if !defined(GB_DERIVATIVES)
void P(_bench)(void)
{
    static P(_states) st; /* static: a 7-DOF set is too big for some stacks */
    P(_params) prm;
    gb_real M[N * N], C[N * N], out[N];
    double t_m, t_c, t_g, t_id, t_fd, acc = 0;
    P(_default_params)(&prm);
    P(_random_states)(&st, 4);
    GB_MEASURE(t_m, P(_mass_matrix)(&prm, st.q[s], M); GB_USE(M); acc += M[0]);
    GB_MEASURE(t_c, P(_coriolis_matrix)(&prm, st.q[s], st.qd[s], C); GB_USE(C); acc += C[0]);
    GB_MEASURE(t_g, P(_gravity)(&prm, st.q[s], out); GB_USE(out); acc += out[0]);
    GB_MEASURE(t_id, P(_inverse_dynamics)(&prm, st.q[s], st.qd[s], st.qdd[s], out); GB_USE(out);
               acc += out[0]);
    GB_MEASURE(t_fd, acc += P(_forward_dynamics)(&prm, st.q[s], st.qd[s], st.tau[s], out);
               GB_USE(out); acc += out[0]);
    P(_sink) = acc;
    printf("%-42s %3d %12.1f %12.1f %12.1f %12.1f %12.1f\n", GB_LABEL, (int)N, t_m, t_c, t_g,
           t_id, t_fd);
    fflush(stdout);
}

#ifdef GB_REGRESSOR
void P(_bench_regressor)(void);

/* inverse dynamics next to the regressor and the base regressor (the
 * identification's per-sample cost), on the same states */
void P(_bench_regressor)(void)
{
    static P(_states) st;
    static gb_real Y[N * P(_NSTD)], Yb[N * P(_NBASE)];
    P(_params) prm;
    gb_real out[N];
    double t_id, t_y, t_yb, acc = 0;
    P(_default_params)(&prm);
    P(_random_states)(&st, 3);
    GB_MEASURE(t_id, P(_inverse_dynamics)(&prm, st.q[s], st.qd[s], st.qdd[s], out); GB_USE(out);
               acc += out[0]);
    GB_MEASURE(t_y, P(_regressor)(&prm, st.q[s], st.qd[s], st.qdd[s], Y); GB_USE(Y); acc += Y[0]);
    GB_MEASURE(t_yb, P(_base_regressor)(&prm, st.q[s], st.qd[s], st.qdd[s], Yb); GB_USE(Yb);
               acc += Yb[0]);
    P(_sink) = acc;
    printf("%-42s %3d %5d %5d %12.1f %12.1f %14.1f\n", GB_LABEL, (int)N, (int)P(_NSTD), (int)P(_NBASE),
           t_id, t_y, t_yb);
    fflush(stdout);
}
#endif

#else /* GB_DERIVATIVES */
#include GB_OPS_HEADER

void P(_bench_derivatives)(void);

void P(_bench_derivatives)(void)
{
    static P(_states) st;
    static gb_real a[N * N], b[N * N], c[N * N];
    P(_params) prm;
    gb_real out[N];
    double t_id, t_idd, t_fdd, acc = 0;
    P(_default_params)(&prm);
    P(_random_states)(&st, 4);
    GB_MEASURE(t_id, P(_inverse_dynamics)(&prm, st.q[s], st.qd[s], st.qdd[s], out); GB_USE(out);
               acc += out[0]);
    GB_MEASURE(t_idd, P(_inverse_dynamics_derivatives)(&prm, st.q[s], st.qd[s], st.qdd[s], a, b);
               GB_USE(a); GB_USE(b); acc += a[0] + b[0]);
    GB_MEASURE(t_fdd, acc += P(_forward_dynamics_derivatives)(&prm, st.q[s], st.qd[s], st.tau[s], a, b, c);
               GB_USE(a); GB_USE(b); GB_USE(c); acc += a[0] + b[0] + c[0]);
    P(_sink) = acc;
    printf("%-30s %3d %6d %7.1f %6d %7.1f %7.2fx %6d %7.1f %7.2fx\n", GB_LABEL, (int)N,
           GB_OPS_inverse_dynamics, t_id, GB_OPS_inverse_dynamics_derivatives, t_idd,
           (double)GB_OPS_inverse_dynamics_derivatives / GB_OPS_inverse_dynamics,
           GB_OPS_forward_dynamics_derivatives, t_fdd,
           (double)GB_OPS_forward_dynamics_derivatives / GB_OPS_inverse_dynamics);
    fflush(stdout);
}
#endif /* GB_DERIVATIVES */

#else
#error "compile with -DGB_MAIN or -DGB_PREFIX=..."
#endif
