/* tests/codegen/numerics.c -- the numerics of one generated header near
 * equilibria and at multiples of pi/2, against an independent long double
 * evaluation (issue 11, "Done when").
 *
 * States (q, qd, qdd), R the header's real type:
 *   - near rest: base points q = 0, q_i = pi for each revolute coordinate
 *     alone and for all of them at once (the other rest points of a
 *     pendulum), plus offsets delta * w_i with delta = 0, 1e-4, ..., 1e-9
 *     in two sign patterns; qd and qdd of size delta too (at delta = 0 the
 *     state is the rest point itself, tau = G);
 *   - grid: 48 states, every q_i a multiple k_i pi/2 (k_i in -2..3 in a
 *     fixed pattern), qd, qdd fixed values in [-2, 2].
 * Parameters: the header's defaults, the ones without a default (0) set to
 * fixed values in [0.5, 1.5] so that no mass vanishes.
 *
 * References, evaluated in long double at exactly the R values the header
 * gets (inputs and parameters), so that only the header's evaluation error
 * is measured:
 *   - "el": the library's own Euler-Lagrange residual of the unsimplified
 *     derivation, sd_dynamics_el_residual (d/dt dL/dqd - dL/dq + D, no use
 *     of M, C or G), with M_ij = d residual_i / d qdd_j and G_i = residual_i
 *     - D_i at qd = qdd = 0, evaluated by the small long double evaluator
 *     below over the public inspection API.  That path has none of the
 *     code generator's lowering, CSE, trigonometric forms or sincos kernel;
 *   - "oracle" (the real robots, ROBOT_ORACLE defined): Featherstone's
 *     RNEA/CRBA of tests/oracle.c compiled in long double (oracle_ld.h).
 *
 * The bar, per quantity X in {M, G, tau} and state:
 *     max_i |X_i - ref_i| <= tol * max_i |ref_i|
 * tol = 1e-12 for double headers, 2e-5 (about 170 float ulp) for float.
 * When the reference is exactly 0 in every entry (G and tau at q = 0 with
 * qd = qdd = 0: exactly zero by structure, nothing to be relative to), the
 * bar is the absolute floor 8 eps(R) S_X, S_X the largest max_i |ref_i|
 * over the grid states, i.e. a few ulp of the quantity's typical size.
 * Additionally the diagonal of M is checked entry by entry at the states
 * near rest (q = 0 and the pi points): |M_ii - ref_ii| <= tol |ref_ii|.
 * A diagonal entry is the kinetic energy of one unit velocity, a sum of
 * squares, so a numerically sound form keeps its relative accuracy however
 * small it gets -- the spherical pendulum's M_phiphi = m l^2 sin(theta)^2
 * near theta = 0 (issue 11, item 6; tests/numerics/spherical_pendulum.sdm)
 * is the case a relative-to-norm bar alone does not see: emitted as
 * l^2 m - l^2 m cos(theta)^2 it is 1 % off at theta = 1e-7 and 0 below
 * 1e-8, while its share of the norm of M stays below 1e-14.
 *
 * Built per header by tests/numerics.cmake: under_test.h includes the
 * header and defines PFX; MODEL is the model file (repo-relative, the test
 * runs from the repo root). */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "symdyn/model.h"
#include "test.h"
#include "under_test.h"
#ifdef ROBOT_ORACLE
#include "oracle_ld.h"
#endif

#define CG_CAT_(a, b) a##b
#define CG_CAT(a, b) CG_CAT_(a, b)
#define F(x) CG_CAT(PFX, _##x)

#ifndef MODEL
#error "MODEL (the model file) must be defined"
#endif

typedef F(real) R;
typedef long double LD;
#define PI_D 3.14159265358979323846
#define HALF_PI_LD 1.57079632679489661923132169163975144L
enum { N = F(DOF) };

static int is_float(void) { return sizeof(R) == sizeof(float); }
static double eps(void) { return is_float() ? (double)FLT_EPSILON : DBL_EPSILON; }
static double tol(void) { return is_float() ? 2e-5 : 1e-12; }

/* ---- a long double evaluator over the inspection API ------------------- */

/* values memoised per node (the derivation's expressions are DAGs); an
 * open-addressing table keyed by node, reset by bumping `gen` */
typedef struct ev {
    size_t cap;
    int shift; /* 64 - log2(cap) */
    const sd_expr **key;
    LD *val;
    unsigned *gen;
    unsigned cur;
    size_t nsyms;
    sd_expr *const *syms;
    const LD *vals;
    int bad; /* a node kind or symbol the evaluator does not know */
} ev;

static void ev_init(ev *e, size_t nodes)
{
    size_t cap = 64;
    e->shift = 58;
    while (cap < 2 * nodes) cap *= 2, e->shift--;
    e->cap = cap;
    e->key = calloc(cap, sizeof *e->key);
    e->val = calloc(cap, sizeof *e->val);
    e->gen = calloc(cap, sizeof *e->gen);
    e->cur = 0;
    e->bad = 0;
}

static void ev_free(ev *e)
{
    free(e->key);
    free(e->val);
    free(e->gen);
}

static size_t ev_slot(const ev *e, const sd_expr *x)
{
    /* Fibonacci hashing: the product's high bits mix all of the pointer's */
    uint64_t h = (uint64_t)(uintptr_t)x * 0x9E3779B97F4A7C15ull;
    size_t i = (size_t)(h >> e->shift);
    while (e->gen[i] == e->cur && e->key[i] != x) i = (i + 1) & (e->cap - 1);
    return i;
}

static LD num_ld(const sd_expr *x)
{
    if (sd_expr_kind(x) == SD_NUM) {
        int64_t p, q;
        sd_expr_num_value(x, &p, &q);
        return (LD)p / (LD)q;
    }
    return (LD)sd_expr_number_to_double(x); /* a real: a double by definition */
}

/* b^k for a numeric exponent: exact integer powers and square roots in
 * long double, powl otherwise */
static LD pow_num(LD b, const sd_expr *k)
{
    if (sd_expr_kind(k) == SD_NUM) {
        int64_t p, q;
        sd_expr_num_value(k, &p, &q);
        if (q == 1 && p >= -8 && p <= 8) { /* the common case; powl is slow */
            LD r = 1;
            int64_t j;
            for (j = 0; j < (p < 0 ? -p : p); j++) r *= b;
            return p < 0 ? 1 / r : r;
        }
        if (q == 1) return powl(b, (LD)p);
        if (q == 2) return powl(sqrtl(b), (LD)p);
    }
    return powl(b, num_ld(k));
}

static LD ev_eval(ev *e, const sd_expr *x)
{
    size_t slot = ev_slot(e, x), i, n;
    LD r = 0;
    if (e->gen[slot] == e->cur) return e->val[slot];
    switch (sd_expr_kind(x)) {
    case SD_NUM:
    case SD_REAL:
        r = num_ld(x);
        break;
    case SD_CONST:
        r = strcmp(sd_expr_name(x), "pi") == 0 ? 3.14159265358979323846264338327950288L
                                               : (e->bad = 1, 0);
        break;
    case SD_SYM:
        for (i = 0; i < e->nsyms && e->syms[i] != x; i++) {}
        if (i < e->nsyms) r = e->vals[i];
        else e->bad = 1;
        break;
    case SD_FUNC: {
        LD a = ev_eval(e, sd_expr_fn_arg(x));
        switch (sd_expr_fn(x)) {
        case SD_FN_SIN: r = sinl(a); break;
        case SD_FN_COS: r = cosl(a); break;
        case SD_FN_TAN: r = tanl(a); break;
        case SD_FN_EXP: r = expl(a); break;
        case SD_FN_LOG: r = logl(a); break;
        case SD_FN_SQRT: r = sqrtl(a); break;
        case SD_FN_ABS: r = fabsl(a); break;
        case SD_FN_SIGN: r = a > 0 ? 1 : a < 0 ? -1 : 0; break;
        default: e->bad = 1;
        }
        break;
    }
    case SD_POW:
        r = powl(ev_eval(e, sd_expr_pow_base(x)), ev_eval(e, sd_expr_pow_exp(x)));
        break;
    case SD_MUL:
        r = num_ld(sd_expr_coef(x));
        n = sd_expr_npairs(x);
        for (i = 0; i < n; i++)
            r *= pow_num(ev_eval(e, sd_expr_pair_expr(x, i)), sd_expr_pair_num(x, i));
        break;
    case SD_ADD:
        r = num_ld(sd_expr_coef(x));
        n = sd_expr_npairs(x);
        for (i = 0; i < n; i++)
            r += num_ld(sd_expr_pair_num(x, i)) * ev_eval(e, sd_expr_pair_expr(x, i));
        break;
    default:
        e->bad = 1;
    }
    slot = ev_slot(e, x); /* the recursion may have filled the table */
    e->key[slot] = x;
    e->val[slot] = r;
    e->gen[slot] = e->cur;
    return r;
}

/* ---- the model and its references ------------------------------------- */

typedef struct ref {
    sd_ctx *ctx;
    sd_model *m;
    sd_dynamics *d;
    sd_expr **roots; /* M (N*N), G (N), tau (N) */
    sd_expr **syms;  /* q, qd, qdd, params */
    size_t nsyms;
    ev ev;
#ifdef ROBOT_ORACLE
    or_ld_robot *robot;
#endif
} ref;

static int ref_init(ref *r)
{
    size_t i, j, np;
    memset(r, 0, sizeof *r);
    r->ctx = sd_ctx_new(NULL, NULL);
    if (!r->ctx) return -1;
    r->m = sd_model_load(r->ctx, MODEL);
    if (!r->m) {
        printf("%s: %s\n", MODEL, sd_ctx_errmsg(r->ctx));
        return -1;
    }
    {
        sd_derive_opts o = {SD_SIMPLIFY_OFF, 0}; /* the plain derivation, no normal forms */
        r->d = sd_model_derive(r->m, &o);
    }
    if (!r->d || r->d->n != (size_t)N) {
        printf("%s: derivation failed or wrong size: %s\n", MODEL, sd_ctx_errmsg(r->ctx));
        return -1;
    }
    np = sd_model_nparams(r->m);
    r->roots = calloc(N * N + 2 * N, sizeof *r->roots);
    r->nsyms = 3 * N + np;
    r->syms = calloc(r->nsyms, sizeof *r->syms);
    if (!r->roots || !r->syms) return -1;
    for (i = 0; i < (size_t)N; i++) {
        r->syms[i] = r->d->q[i];
        r->syms[N + i] = r->d->qd[i];
        r->syms[2 * N + i] = r->d->qdd[i];
    }
    for (i = 0; i < np; i++) r->syms[3 * N + i] = sd_model_param(r->m, i);
    {
        sd_expr *zero = sd_expr_int(r->ctx, 0);
        sd_expr *from[2 * N], *to[2 * N];
        for (i = 0; i < (size_t)N; i++) {
            from[i] = r->d->qd[i], from[N + i] = r->d->qdd[i];
            to[i] = to[N + i] = zero;
        }
        for (i = 0; i < (size_t)N; i++) {
            sd_expr *res = sd_dynamics_el_residual(r->d, i);
            for (j = 0; j < (size_t)N; j++)
                r->roots[i * N + j] = sd_expr_diff(r->ctx, res, r->d->qdd[j]);
            r->roots[N * N + i] =
                sd_expr_subs(r->ctx, sd_expr_sub(r->ctx, res, r->d->D[i]), 2 * N, from, to);
            r->roots[N * N + N + i] = res;
        }
    }
    for (i = 0; i < (size_t)(N * N + 2 * N); i++)
        if (!r->roots[i]) {
            printf("%s: reference expressions: %s\n", MODEL, sd_ctx_errmsg(r->ctx));
            return -1;
        }
    ev_init(&r->ev, sd_expr_dag_size_n(r->ctx, N * N + 2 * N, r->roots));
    r->ev.nsyms = r->nsyms;
    r->ev.syms = r->syms;
    return r->ev.key && r->ev.val && r->ev.gen ? 0 : -1;
}

static void ref_free(ref *r)
{
    ev_free(&r->ev);
    free(r->roots);
    free(r->syms);
#ifdef ROBOT_ORACLE
    free(r->robot);
#endif
    sd_dynamics_free(r->d);
    sd_model_free(r->m);
    sd_ctx_free(r->ctx);
}

/* out: M (N*N), G (N), tau (N) from the Euler-Lagrange residual; 0 on
 * success */
static int ref_el(ref *r, const LD *vals, LD *out)
{
    size_t i;
    r->ev.vals = vals;
    r->ev.cur++;
    for (i = 0; i < (size_t)(N * N + 2 * N); i++) out[i] = ev_eval(&r->ev, r->roots[i]);
    return r->ev.bad ? -1 : 0;
}

#ifdef ROBOT_ORACLE
static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcmp(s + n - k, suffix) == 0;
}

/* The URDF text with every origin angle within 1e-9 of a multiple of
 * pi/2 replaced by that multiple written to long double precision: the
 * importer's documented convention (docs/urdf.md: 1.57079632679 is pi/2),
 * which the oracle, reading numbers literally, does not apply.  Without it
 * the two would describe robots 5e-12 rad apart, an M difference of 1e-11
 * that is no evaluation error.  NULL on out of memory; free() it. */
static char *snap_rpy(const char *text)
{
    size_t cap = strlen(text) + 1, n = 0;
    const char *s = text, *hit;
    char *out;
    for (hit = text; (hit = strstr(hit, "rpy=")) != NULL; hit++) cap += 3 * 40; /* " %.36Lg" */
    out = malloc(cap);
    if (!out) return NULL;
    while ((hit = strstr(s, "rpy=\"")) != NULL) {
        int k;
        hit += 5;
        memcpy(out + n, s, (size_t)(hit - s));
        n += (size_t)(hit - s);
        s = hit;
        for (k = 0; k < 3; k++) {
            char *end;
            double a = strtod(s, &end), m = floor(a / (PI_D / 2) + 0.5);
            if (end == s) break;
            if (fabs(a - m * (PI_D / 2)) <= 1e-9)
                n += (size_t)sprintf(out + n, " %.36Lg", (LD)m * HALF_PI_LD);
            else {
                memcpy(out + n, s, (size_t)(end - s));
                n += (size_t)(end - s);
            }
            s = end;
        }
    }
    strcpy(out + n, s);
    return out;
}

/* the oracle's robot: the URDF file itself or the DH tables of oracle.c */
static int oracle_init(ref *r)
{
    r->robot = malloc(sizeof *r->robot);
    if (!r->robot) return -1;
    if (ends_with(MODEL, ".urdf")) {
        size_t len;
        char err[256], *raw = test_read_file(MODEL, &len), *text = raw ? snap_rpy(raw) : NULL;
        int rc = text ? or_ld_robot_from_urdf(r->robot, text, strlen(text), err, sizeof err) : -1;
        if (rc != 0) printf("%s: %s\n", MODEL, text ? err : "cannot read");
        free(raw);
        free(text);
        return rc;
    }
    if (ends_with(MODEL, "/puma560.sdm") || ends_with(MODEL, "/puma560_symbolic.sdm"))
        or_ld_robot_puma560(r->robot);
    else if (ends_with(MODEL, "/panda.sdm"))
        or_ld_robot_panda(r->robot);
    else
        return -1;
    return r->robot->ncoords == (size_t)N ? 0 : -1;
}

/* vals: q, qd, qdd and the parameters, as for ref_el */
static void ref_oracle(ref *r, const LD *vals, LD *out)
{
    LD zero[N], D[N];
    int i;
    for (i = 0; i < N; i++) zero[i] = 0;
    or_ld_crba(r->robot, vals, out);
    or_ld_rnea(r->robot, vals, zero, zero, 1, out + N * N);
    or_ld_rnea(r->robot, vals, vals + N, vals + 2 * N, 1, out + N * N + N);
    or_ld_friction(r->robot, vals + N, D);
    for (i = 0; i < N; i++) out[N * N + N + i] += D[i];
}
#endif

/* ---- states ------------------------------------------------------------ */

enum { Q_M = 0, Q_G, Q_TAU, NQ, NV = N * N + 2 * N /* values per state */ };
static const char *const qname[NQ] = {"M", "G", "tau"};
static const int qoff[NQ] = {0, N * N, N * N + N};
static const int qlen[NQ] = {N * N, N, N};

typedef struct stats {
    double worst[NQ];   /* worst error / bar denominator (relative to the norm) */
    char where[NQ][128]; /* the state of the worst */
    double worst_diag;  /* worst relative error of a diagonal entry of M near rest */
    char where_diag[160];
    int bad;            /* states over the bar */
} stats;

typedef struct state {
    R q[N], qd[N], qdd[N];
    char label[96];
    int rest; /* a state near a rest point */
} state;

/* the header's values next to a reference: counts the states over the bar */
static void judge(stats *st, const char *refname, const state *s, const R *got, const LD *want,
                  const double *scale)
{
    int k, i;
    for (k = 0; k < NQ; k++) {
        LD nrm = 0, err = 0;
        double bar, e;
        for (i = 0; i < qlen[k]; i++) {
            LD w = want[qoff[k] + i], d = fabsl((LD)got[qoff[k] + i] - w);
            if (fabsl(w) > nrm) nrm = fabsl(w);
            if (d > err || d != d) err = d != d ? (LD)INFINITY : d;
        }
        /* exactly zero by structure: a floor of a few ulp of the typical size */
        bar = nrm > 0 ? tol() * (double)nrm : 8.0 * eps() * scale[k];
        e = bar > 0 ? (double)err / bar * tol() : (err > 0 ? INFINITY : 0.0);
        if (e > st->worst[k] || e != e) {
            st->worst[k] = e != e ? INFINITY : e;
            snprintf(st->where[k], sizeof st->where[k], "%s (%s)", s->label, refname);
        }
        if (!(err <= bar)) {
            st->bad++;
            if (st->bad <= 10)
                fprintf(stderr, "%s: %s vs %s at %s: error %.3Lg, |ref| %.3Lg, bar %.3g\n", MODEL,
                        qname[k], refname, s->label, err, nrm, bar);
        }
    }
    if (s->rest)
        for (i = 0; i < N; i++) {
            LD w = want[i * N + i], d = fabsl((LD)got[i * N + i] - w);
            double e = w != 0 ? (double)(d / fabsl(w)) : (d == 0 ? 0.0 : INFINITY);
            if (e > st->worst_diag || e != e) {
                st->worst_diag = e != e ? INFINITY : e;
                snprintf(st->where_diag, sizeof st->where_diag, "M[%d][%d] at %s (%s)", i, i,
                         s->label, refname);
            }
            if (!(e <= tol())) {
                st->bad++;
                if (st->bad <= 10)
                    fprintf(stderr, "%s: M[%d][%d] vs %s at %s: %.17Lg, ref %.17Lg (rel %.3g)\n",
                            MODEL, i, i, refname, s->label, (LD)got[i * N + i], w, e);
            }
        }
}

static size_t make_states(state *out, size_t cap, const int *revolute, const char *const *names)
{
    static const double deltas[] = {0, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
    size_t ns = 0;
    int b, nb = N + 2, k, sg, i, g;
    for (b = 0; b < nb; b++) {
        double base[N];
        int any = 0;
        for (i = 0; i < N; i++) {
            /* b = 0: q = 0; b = 1..N: coordinate b-1 at pi; b = N+1: all at pi */
            int at_pi = revolute[i] && (b == N + 1 || b == i + 1);
            base[i] = at_pi ? PI_D : 0.0;
            any |= at_pi;
        }
        if (b > 0 && !any) continue; /* no revolute coordinate there */
        for (k = 0; k < (int)(sizeof deltas / sizeof deltas[0]); k++)
            for (sg = 0; sg < 2 && ns < cap; sg++) {
                state *s = &out[ns++];
                double dl = deltas[k];
                for (i = 0; i < N; i++) {
                    double w = (sg && (i & 1) ? -1.0 : 1.0) * (1.0 + 0.37 * i);
                    s->q[i] = (R)(base[i] + dl * w);
                    s->qd[i] = (R)(dl * (0.5 + 0.21 * i) * (sg ? -1.0 : 1.0));
                    s->qdd[i] = (R)(dl * (1.5 - 0.13 * i));
                }
                s->rest = 1;
                if (b == 0 || b == N + 1)
                    snprintf(s->label, sizeof s->label, "rest %s, delta %g, pattern %d",
                             b == 0 ? "q = 0" : "all revolute at pi", dl, sg);
                else
                    snprintf(s->label, sizeof s->label, "rest %.40s at pi, delta %g, pattern %d",
                             names[b - 1], dl, sg);
                if (dl == 0 && sg) ns--; /* the two patterns coincide at delta 0 */
            }
    }
    for (g = 0; g < 48 && ns < cap; g++) {
        state *s = &out[ns++];
        int len = snprintf(s->label, sizeof s->label, "grid k =");
        for (i = 0; i < N; i++) {
            /* k_i runs through -2..3 in a different order per coordinate
             * (5 g + 3 i + g i mod 6), velocities on a fixed irrational walk */
            int kk = (5 * g + 3 * i + g * i) % 6 - 2;
            s->q[i] = (R)(kk * (PI_D / 2));
            s->qd[i] = (R)(2.0 * sin(1.3 * g + 0.7 * i + 0.1));
            s->qdd[i] = (R)(2.0 * cos(0.9 * g - 1.1 * i));
            if (len < (int)sizeof s->label - 4)
                len += snprintf(s->label + len, sizeof s->label - (size_t)len, " %d", kk);
        }
        s->rest = 0;
    }
    return ns;
}

/* the state and parameters as the reference's long double symbol values */
static void to_vals(const ref *r, const state *s, const R *par, size_t np, LD *vals)
{
    size_t i;
    for (i = 0; i < (size_t)N; i++) {
        vals[i] = (LD)s->q[i];
        vals[N + i] = (LD)s->qd[i];
        vals[2 * N + i] = (LD)s->qdd[i];
    }
    for (i = 0; i < np && 3 * N + i < r->nsyms; i++) vals[3 * N + i] = (LD)par[i];
}

static void eval_header(const F(params) *p, const state *s, R *out)
{
    F(mass_matrix)(p, s->q, out);
    F(gravity)(p, s->q, out + N * N);
    F(inverse_dynamics)(p, s->q, s->qd, s->qdd, out + N * N + N);
}

/* reference 0 (EL) or 1 (the oracle) */
static int reference(ref *r, int which, const LD *vals, LD *out)
{
#ifdef ROBOT_ORACLE
    if (which == 1) {
        ref_oracle(r, vals, out);
        return 0;
    }
#endif
    return which == 0 ? ref_el(r, vals, out) : -1;
}

#define MAX_STATES 512

TEST(near_equilibria_and_grid)
{
    ref r;
    /* the struct holds only R members (or one char placeholder): its
     * parameters as an array, in declaration order */
    union {
        F(params) s;
        R a[sizeof(F(params)) / sizeof(R) + 1];
    } pu;
    R *par = pu.a, got[NV];
    LD *vals, *wants;
    state *states = malloc(MAX_STATES * sizeof *states);
    stats st[2];
    double scale[2][NQ];
    size_t ns, i, np;
    int revolute[N], k, nref = 1;
    const char *names[N];
    memset(st, 0, sizeof st);
    CHECK(states != NULL);
    CHECK(ref_init(&r) == 0);
    if (!states || !r.d) {
        free(states);
        ref_free(&r);
        return;
    }
#ifdef ROBOT_ORACLE
    CHECK(oracle_init(&r) == 0);
    nref = r.robot && r.robot->ncoords == (size_t)N ? 2 : 1;
#endif
    np = sd_model_nparams(r.m);
    CHECK_MSG(np == 0 || sizeof pu.s == np * sizeof(R),
              "params struct of %zu bytes for %zu parameters", sizeof pu.s, np);
    if (np > 0 && sizeof pu.s != np * sizeof(R)) np = 0;
    F(default_params)(&pu.s);
    for (i = 0; i < np; i++) {
        double dv;
        if (!sd_model_param_default(r.m, i, &dv)) par[i] = (R)(0.5 + 0.0731 * (double)(i % 13));
    }
    for (k = 0; k < N; k++) {
        revolute[k] = sd_model_coord_kind(r.m, (size_t)k) == SD_REVOLUTE;
        names[k] = sd_expr_name(r.d->q[k]);
    }
    vals = calloc(r.nsyms ? r.nsyms : 1, sizeof *vals);
    CHECK(vals != NULL);
    ns = make_states(states, MAX_STATES, revolute, names);
    /* the references first: the floor needs the grid's largest norms */
    wants = malloc((ns ? ns : 1) * (size_t)nref * NV * sizeof *wants);
    CHECK(wants != NULL);
    memset(scale, 0, sizeof scale);
    for (i = 0; vals && wants && i < ns; i++) {
        int rr, kq, e;
        to_vals(&r, &states[i], par, np, vals);
        for (rr = 0; rr < nref; rr++) {
            LD *want = wants + (i * (size_t)nref + (size_t)rr) * NV;
            CHECK(reference(&r, rr, vals, want) == 0);
            for (kq = 0; kq < NQ && !states[i].rest; kq++)
                for (e = 0; e < qlen[kq]; e++)
                    if ((double)fabsl(want[qoff[kq] + e]) > scale[rr][kq])
                        scale[rr][kq] = (double)fabsl(want[qoff[kq] + e]);
        }
    }
    for (i = 0; vals && wants && i < ns; i++) {
        int rr;
        eval_header(&pu.s, &states[i], got);
        for (rr = 0; rr < nref; rr++)
            judge(&st[rr], rr ? "oracle" : "el", &states[i], got,
                  wants + (i * (size_t)nref + (size_t)rr) * NV, scale[rr]);
    }
    for (k = 0; k < nref; k++) {
        int kq;
        printf("%s (%s, %zu states) against %s: worst relative errors", MODEL,
               is_float() ? "float" : "double", ns,
               k ? "the long double oracle" : "long double EL");
        for (kq = 0; kq < NQ; kq++)
            printf("\n  %-3s %.3g at %s", qname[kq], st[k].worst[kq], st[k].where[kq]);
        printf("\n  diag(M) entrywise near rest: %.3g at %s\n", st[k].worst_diag, st[k].where_diag);
        CHECK_MSG(st[k].bad == 0, "%d values over the bar %g", st[k].bad, tol());
    }
    free(wants);
    free(vals);
    free(states);
    ref_free(&r);
}

/* The entrywise bar is sharp enough to see issue 11, item 6: the
 * cancelling form 1 - cos(x)^2 of sin(x)^2, evaluated in R at the offsets
 * of the near-rest states, misses it at the smaller ones (and the sound
 * form does not). */
TEST(bar_sees_cancellation)
{
    static const double deltas[] = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
    int k, caught = 0;
    for (k = 0; k < (int)(sizeof deltas / sizeof deltas[0]); k++) {
        volatile R x = (R)deltas[k]; /* no constant folding in long double */
        R c = (R)cos((double)x), s = (R)sin((double)x), bad = (R)1 - c * c, good = s * s;
        LD want = sinl((LD)x) * sinl((LD)x);
        if (!(fabsl((LD)bad - want) <= (LD)tol() * want)) caught++;
        CHECK(fabsl((LD)good - want) <= (LD)tol() * want);
    }
    CHECK_MSG(caught >= 4, "1 - cos^2 caught at %d of 6 offsets", caught);
}

int main(void)
{
    RUN(bar_sees_cancellation);
    RUN(near_equilibria_and_grid);
    return TEST_REPORT();
}
