/*
 * src/lagrange/forms.c -- the choice among the exact forms of M, C, G, V
 * and tau (forms.h), for derive.c.
 */
#include "expr/workform.h"
#include "lagrange/forms.h"
#include "lagrange/rnea.h"
#include "lower/lower.h"

#include <assert.h>
#include <stdint.h>
#include <string.h>

/* ---- Choosing among equivalent forms ------------------------------------
 *
 * M, C, G, V and tau each have several exact forms, and which one the
 * generator turns into the fewest operations depends on the robot: the
 * normal form wins on planar and lecture models (terms cancel), the
 * unexpanded DAG on 7-joint arms (expanded entries are bigger than the
 * shared Jacobian products), the Newton-Euler form where Jacobian products
 * repeat work.  So derive() builds the candidates that are cheap enough and
 * keeps, per quantity, the one with the smallest operation count of the
 * generated code (sd__count_ops_below of src/lower: adds + muls + divs of the shared
 * CSE'd program, exactly what sd_codegen_c emits).  Ties keep the earlier
 * candidate, so the choice is deterministic.
 *
 * Counting is most of the derivation time, so it is cut short where the
 * answer cannot matter: a candidate is counted only until it reaches the
 * best so far (then it loses whatever its exact figure), or, where its
 * normal form may still be tried, NORMAL_MAX_OPS per entry, whichever is
 * larger; a candidate equal entry by entry to an earlier one (the normal
 * forms of equal quantities are often the same) takes its figure without
 * counting.  Both give exactly the choices of counting everything. */

/* See cands_add_normal. */
#define NORMAL_MAX_OPS 50

/* The candidates of one quantity, count entries each. */
#define MAX_CAND 10 /* C: 6 of the Lagrangian and Newton-Euler, 4 recursive */
typedef struct cands {
    sd_ctx *ctx;
    const sd__coords *coords;
    size_t count, nc, best;
    sd_expr **v[MAX_CAND];
    size_t cost[MAX_CAND];
    size_t exact_below; /* costs below this must be exact (normal form test) */
    size_t ratio;       /* and below ratio * (best + 1) (choose_mass: alt test) */
    int dag; /* the generator cannot lower these: compare DAG sizes instead */
    int normal_whole; /* a candidate is its normal form, every entry computed whole */
    size_t whole;     /* which one */
    int count_wide;   /* normal forms of more than WIDE_TERMS terms per operation are not counted */
} cands;

/* See cands_add_normal. */
#define WIDE_TERMS 2

/* Operations of the generated code for v[0..count) together.  Where the
 * generator refuses an expression (its error is not the derivation's:
 * sd_codegen_c reports it if asked), every candidate of the set is compared
 * by its DAG size instead.  Out of memory stays an error. */
static size_t ops_cost(cands *cs, sd_expr *const *v, size_t limit)
{
    sd_op_counts oc;
    size_t k;
    if (!cs->dag) {
        int over;
        sd_status st = sd__count_ops_coords(cs->ctx, cs->count, v, cs->coords, limit, &oc, &over);
        if (st == SD_OK) return oc.add + oc.mul + oc.div;
        if (st == SD_ENOMEM) return (size_t)-1;
        sd_ctx_clear_error(cs->ctx);
        cs->dag = 1;
        for (k = 0; k + 1 < cs->nc; k++)
            if (cs->cost[k] != (size_t)-1)
                cs->cost[k] = sd_expr_dag_size_n(cs->ctx, cs->count, cs->v[k]);
    }
    return sd_expr_dag_size_n(cs->ctx, cs->count, v);
}

/* simplify: normal forms of the candidates will be tried (cands_add_normal) */
static void cands_init(cands *cs, sd_ctx *ctx, size_t count, int simplify, const sd__coords *coords)
{
    memset(cs, 0, sizeof *cs);
    cs->ctx = ctx;
    cs->coords = coords;
    cs->count = count;
    cs->exact_below = simplify ? NORMAL_MAX_OPS * count + 1 : 0;
    cs->count_wide = 1;
}

/* A new candidate's storage (NULL on error or when full). */
static sd_expr **cands_new(cands *cs)
{
    sd_expr **v;
    /* a full set drops a form without a word: a new candidate must raise MAX_CAND */
    assert(cs->nc < MAX_CAND);
    if (cs->nc == MAX_CAND) return NULL;
    v = sd__exprs_new(cs->ctx, cs->count);
    if (v) cs->cost[cs->nc] = (size_t)-1, cs->v[cs->nc++] = v;
    return v;
}

/* Costs the last candidate (see "Choosing among equivalent forms" for
 * where counting stops early); drops it if it failed to build. */
static void cands_done(cands *cs)
{
    size_t i, j, k = cs->nc - 1;
    for (i = 0; i < cs->count; i++)
        if (!cs->v[k][i]) break;
    if (i < cs->count || sd_ctx_status(cs->ctx) != SD_OK) {
        cs->cost[k] = (size_t)-1;
    } else {
        size_t limit = k == 0 ? SIZE_MAX : cs->cost[cs->best];
        for (j = 0; j < k; j++) {
            for (i = 0; i < cs->count && cs->v[j][i] == cs->v[k][i]; i++) {
            }
            if (i == cs->count) break;
        }
        if (limit != SIZE_MAX && limit < cs->exact_below) limit = cs->exact_below;
        if (limit != SIZE_MAX && cs->ratio && cs->cost[cs->best] < SIZE_MAX / 4 &&
            limit < cs->ratio * (cs->cost[cs->best] + 1))
            limit = cs->ratio * (cs->cost[cs->best] + 1);
        cs->cost[k] = j < k ? cs->cost[j] : ops_cost(cs, cs->v[k], limit);
    }
    for (i = 0; i <= k; i++)
        if (cs->cost[i] < cs->cost[cs->best] || i == 0) cs->best = i;
}

/* A normal form of more than WIDE_TERMS terms per operation of the best
 * form so far loses: on the examples, the planar chains of 2 to 8 links
 * and the robots the winners had at most 0.9 and no normal form fewer
 * operations than 0.3 per term, and counting the wide ones was half of
 * chain6-rl's derivation (C: 3953 terms, 18 ms to count 1360 operations
 * against 520).  Such a candidate stays uncounted: it is still the whole
 * normal form that V and tau are made of (cands_whole). */
static int too_wide(const cands *cs, sd_expr *const *v)
{
    return cs->count_wide && sd_ctx_status(cs->ctx) == SD_OK && cs->cost[cs->best] < SIZE_MAX / WIDE_TERMS &&
           sd__normal_terms(cs->count, v) > WIDE_TERMS * cs->cost[cs->best];
}

/* Adds the normal form (bounded) of candidate k as a new candidate, unless
 * it changes nothing or k costs more than NORMAL_MAX_OPS operations per
 * entry: expanded entries that large have never been smaller than the DAG
 * on the robots measured (PUMA 560 M: 39 ops per entry, the normal form
 * saves 53%; PUMA C: 60, costs 14% more; Panda and iiwa M: 181 and 83,
 * costs 50% and 30% more; tau: 128 to 276, costs 20% to 270% more), and
 * expanding them is most of the derivation time (the normal forms of C
 * took 70% of it on the Panda). */
static void cands_add_normal(cands *cs, size_t k)
{
    sd_expr **v;
    size_t i;
    int changed = 0, whole = 1;
    /* The normal form is canonical: once one candidate's is whole, that of
     * any other equal quantity is the same or gives up at the bound, and
     * neither is a new candidate.  Computing them anyway was most of the
     * derivation of small planar chains (chain5-pm: 4 of 5 normal forms of
     * M and C, 80% of its time). */
    if (cs->normal_whole && sd__normal_shared(cs->ctx)) return;
    if (k >= cs->nc || !cs->v[k][0] || cs->cost[k] > NORMAL_MAX_OPS * cs->count) return;
    v = cands_new(cs);
    if (!v) return;
    i = 0;
    if (sd__normal_bounded_n(cs->ctx, cs->count, cs->v[k], v, ENTRY_BOUND) == SD_OK)
        for (; i < cs->count; i++) changed |= v[i] != cs->v[k][i], whole &= sd__is_normal(v[i]);
    /* and no later cost need be exact for a normal form's test */
    if (i == cs->count && whole) cs->normal_whole = 1, cs->exact_below = 0, cs->whole = changed ? cs->nc - 1 : k;
    if (!changed && i == cs->count) {
        sd__exprs_free(cs->ctx, v, cs->count);
        cs->nc--;
        return;
    }
    if (!too_wide(cs, v)) cands_done(cs);
}

/* The normal forms of candidates 0..nc, smallest DAG first: the smallest
 * is the cheapest to expand (the Christoffel C of a normal M is almost
 * normal already), and once one is whole the others are not computed
 * (cands_add_normal).  Where one is whole the order changes no choice;
 * where none is, only a tie in cost between two different forms could. */
static void cands_add_normals(cands *cs)
{
    size_t nc = cs->nc, size[MAX_CAND], k, t;
    int tried[MAX_CAND] = {0};
    for (k = 0; k < nc; k++) size[k] = sd_expr_dag_size_n(cs->ctx, cs->count, cs->v[k]);
    for (t = 0; t < nc; t++) {
        size_t pick = nc;
        for (k = 0; k < nc; k++)
            if (!tried[k] && (pick == nc || size[k] < size[pick])) pick = k;
        tried[pick] = 1;
        cands_add_normal(cs, pick);
    }
}

static sd_expr **cands_best(const cands *cs) { return cs->v[cs->best]; }

/* The whole normal form of the set into nf (count entries), or nf[0] NULL:
 * for the normal forms of the quantities made of this one (cands_proxy). */
static void cands_whole(const cands *cs, sd_expr **nf)
{
    if (!nf) return;
    if (cs->normal_whole && sd_ctx_status(cs->ctx) == SD_OK)
        memcpy(nf, cs->v[cs->whole], cs->count * sizeof *nf);
    else
        nf[0] = NULL;
}

/* The normal form of candidate 0 by way of proxy, an equal quantity made of
 * whole normal forms (tau of M qdd + V + G + D, V of C qd, T of
 * 1/2 qd^T M qd), made by make only here, where it is tried: the normal
 * form is canonical, so that is the same polynomial, made in a fraction of
 * the time of expanding a Newton-Euler DAG or squaring velocities.  1 if it
 * is whole (then it is the candidate), else 0: the normal form of candidate
 * 0 itself is then tried.  Only where that one would have given up at its
 * bound on some entries can the choice differ from the direct one's.  (L of
 * T - U was tried: the normal form of a sum of normal forms costs as much
 * as that of L.) */
static int cands_proxy(cands *cs, sd__proxy_fn make, void *arg)
{
    sd_expr **v, **proxy;
    size_t i;
    int whole = 1, made;
    if (!make || !sd__normal_shared(cs->ctx) || cs->nc != 1 || !cs->v[0][0] || cs->cost[0] > NORMAL_MAX_OPS * cs->count) return 0;
    if (!(proxy = sd__exprs_new(cs->ctx, cs->count))) return 0;
    made = make(arg, proxy) && sd_ctx_status(cs->ctx) == SD_OK;
    for (i = 0; made && i < cs->count; i++)
        if (!proxy[i]) made = 0;
    v = made ? cands_new(cs) : NULL;
    if (v && sd__normal_bounded_n(cs->ctx, cs->count, proxy, v, ENTRY_BOUND) != SD_OK) v = NULL;
    sd__exprs_free(cs->ctx, proxy, cs->count);
    if (!v) return 0;
    for (i = 0; i < cs->count; i++) whole &= sd__is_normal(v[i]);
    if (!whole) {
        sd__exprs_free(cs->ctx, v, cs->count);
        cs->nc--;
        return 0;
    }
    cs->exact_below = 0;
    if (!too_wide(cs, v)) cands_done(cs);
    cs->normal_whole = 1, cs->whole = 1;
    return 1;
}

static void cands_free(cands *cs)
{
    size_t k;
    for (k = 0; k < cs->nc; k++) sd__exprs_free(cs->ctx, cs->v[k], cs->count);
    cs->nc = 0;
}

/* The Coriolis matrix of the Christoffel symbols of M (n x n, symmetric):
 *     C_ij = sum_k 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) qd_k
 *          = 1/2 (Mdot_ij + A_ij),   A_ij = sum_k (dM_ik/dq_j - dM_jk/dq_i) qd_k,
 * with Mdot symmetric and A antisymmetric: C_ji = 1/2 (Mdot_ij - A_ij)
 * shares both with C_ij, which halves the generated code. */
static sd_status christoffel(sd_ctx *ctx, size_t n, sd_expr *const *M, sd_expr *const *q,
                             sd_expr *const *qd, sd_expr *half, sd_expr **C)
{
    sd_expr **dM = sd__exprs_new(ctx, n * n * n), **t = sd__exprs_new(ctx, n);
    size_t i, j, k;
    if (!dM || !t) goto done;
    /* dM[(i n + j) n + k] = dM_ij / dq_k, computed for i <= j and mirrored */
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++)
            for (k = 0; k < n; k++) {
                sd_expr *e = sd_expr_diff(ctx, M[i * n + j], q[k]);
                dM[(i * n + j) * n + k] = dM[(j * n + i) * n + k] = e;
            }
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++) {
            sd_expr *md, *a;
            for (k = 0; k < n; k++) t[k] = sd_expr_mul(ctx, dM[(i * n + j) * n + k], qd[k]);
            md = sd_expr_add_n(ctx, n, t);
            if (i == j) {
                C[i * n + i] = sd_expr_mul(ctx, half, md);
                continue;
            }
            for (k = 0; k < n; k++)
                t[k] = sd_expr_mul(ctx, sd_expr_sub(ctx, dM[(i * n + k) * n + j],
                                                    dM[(j * n + k) * n + i]), qd[k]);
            a = sd_expr_add_n(ctx, n, t);
            C[i * n + j] = sd_expr_mul(ctx, half, sd_expr_add(ctx, md, a));
            C[j * n + i] = sd_expr_mul(ctx, half, sd_expr_sub(ctx, md, a));
        }
done:
    sd__exprs_free(ctx, dM, n * n * n);
    sd__exprs_free(ctx, t, n);
    if (sd_ctx_status(ctx) == SD_OK && (!dM || !t))
        return sd_ctx_error(ctx, SD_ENOMEM, "out of memory");
    return sd_ctx_status(ctx);
}

/* Lower triangle (row by row, j <= i: the entries the generator evaluates)
 * of the symmetric n x n matrix M into tri, and back. */
static void tri_get(size_t n, sd_expr *const *M, sd_expr **tri)
{
    size_t i, j, e = 0;
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++) tri[e++] = M[i * n + j];
}

static void tri_put(size_t n, sd_expr *const *tri, sd_expr **M)
{
    size_t i, j, e = 0;
    for (i = 0; i < n; i++)
        for (j = 0; j <= i; j++, e++) M[i * n + j] = M[j * n + i] = tri[e];
}

/* Whether the recursive C (composite.c) is a candidate for n joints.  It
 * needs three carried forces per pair of joints on a path, which pays only
 * from 4 joints on: below, on every model measured it lost to the
 * Lagrangian forms, and by far (the examples of 2 and 3 joints: 20 against
 * 7, 69 against 57 operations; the planar chains: 22 against 10, 71 against
 * 62; gen_robot's chains and trees of 2 and 3 joints, seeds 1-8, revolute
 * and prismatic: 24 against 8 to 513 against 472, mostly twice or more),
 * while building it was 10% of chain2-rl's derive + codegen instructions.  From 4
 * joints on it is tried (chain4-rl: a tie, pendulum5: 186 against 248). */
#define REC_CORIOLIS_MIN_JOINTS 4
static int rec_coriolis(size_t n) { return n >= REC_CORIOLIS_MIN_JOINTS; }

/* M: the Jacobian form (in d->M on entry), M_ij = d tau_acc_i / d qdd_j of
 * the Newton-Euler tau with accelerations only (linear in qdd, so its
 * derivative is M: the shared forward recursion makes it a DAG of O(n^2)
 * rather than a sum over the masses per entry), and their normal forms. */
/* See choose_mass. */
#define ALT_MAX_RATIO 2

sd_status sd__choose_mass(sd_model *m, sd_model *lf, sd_dynamics *d, int simplify, int ne, int rec,
                          sd_expr **alt, sd_expr **nf, sd_expr **rc, const sd__coords *coords)
{
    sd_ctx *ctx = m->ctx;
    size_t n = d->n, nt = n * (n + 1) / 2, i, j, e;
    int plane;
    sd_expr **v, **tacc = sd__exprs_new(ctx, n);
    sd_model *rg = sd__regrouped(lf, 0); /* never larger than lf's M on the robots measured */
    cands cs;
    cands_init(&cs, ctx, nt, simplify, coords);
    cs.ratio = ALT_MAX_RATIO;
    cs.count_wide = 0; /* its cost decides the runner-up (alt) */
    if (!tacc) return sd_ctx_status(ctx);
    if ((v = cands_new(&cs)) != NULL) {
        tri_get(n, d->M, v);
        cands_done(&cs);
    }
    if (ne && (v = cands_new(&cs)) != NULL && sd__rnea(m, SD__RNEA_ACC, tacc) == SD_OK) {
        for (i = 0, e = 0; i < n; i++)
            for (j = 0; j <= i; j++) v[e++] = sd_expr_diff(ctx, tacc[i], d->qdd[j]);
        cands_done(&cs);
    }
    /* the Newton-Euler form first where it is the smaller: chain5-rl's M
     * took 0.7 ms to expand from it, 21 ms from the Jacobians */
    if (simplify) cands_add_normals(&cs);
    /* C with M: the composites are the same, so choose_coriolis's are
     * made here once instead of rebuilt there (M alone where C's is not
     * tried, rec_coriolis) */
    if (rec) sd__composite_mc_planes(m, SD__REC_M(rc, n, 0), rec_coriolis(n) ? SD__REC_C(rc, n, 0) : NULL);
    if (rg) sd__composite_mc_planes(rg, SD__REC_M(rc, n, 1), rec_coriolis(n) ? SD__REC_C(rc, n, 1) : NULL);
    for (plane = 0; plane < 2; plane++) {
        if (rec && (v = cands_new(&cs)) != NULL) {
            tri_get(n, SD__REC_M(rc, n, 0) + plane * n * n, v);
            cands_done(&cs);
        }
        if (rg && (v = cands_new(&cs)) != NULL) {
            tri_get(n, SD__REC_M(rc, n, 1) + plane * n * n, v);
            cands_done(&cs);
        }
    }
    if (sd_ctx_status(ctx) == SD_OK && cs.nc > 0) tri_put(n, cands_best(&cs), d->M);
    /* The Christoffel formula of the other form of M can be the smaller C,
     * unless that M is much the larger: its C has then never won (Panda,
     * iiwa, PUMA 560 symbolic, Panda URDF: M 2.6 to 5.1 times the chosen
     * one, its C 4.5 to 7 times the chosen C), and it was half the
     * derivation time of the Panda. */
    alt[0] = NULL;
    if (sd_ctx_status(ctx) == SD_OK && cs.nc > 1) {
        size_t a = cs.best == 1 ? (cs.nc > 2 ? 2 : 0) : 1;
        if (cs.cost[a] / ALT_MAX_RATIO <= cs.cost[cs.best]) tri_put(n, cs.v[a], alt);
    }
    if (nf) {
        nf[0] = NULL;
        if (cs.normal_whole && sd_ctx_status(ctx) == SD_OK) tri_put(n, cs.v[cs.whole], nf);
    }
    cands_free(&cs);
    sd__exprs_free(ctx, tacc, n);
    return sd_ctx_status(ctx);
}

/* V = C qd and C.  C: 1/2 dV/dqd of the Newton-Euler V (see derive()), the
 * Christoffel formula applied to the chosen M and to the runner-up, and
 * their normal forms.  The Christoffel form differentiates every entry of M
 * by every q_k; the derivative is memoised per (node, symbol), so that is at
 * most (DAG size of M) * n node visits: built only below CHR_BUDGET of them
 * (the Panda's M needs ~15000). */
#define CHR_BUDGET 1000000
sd_status sd__choose_coriolis(sd_model *m, sd_model *lf, sd_dynamics *d, int simplify, int ne,
                              int rec, sd_expr *half, sd_expr *const *altM, sd_expr **nf,
                              sd_expr *const *rc, const sd__coords *coords)
{
    sd_ctx *ctx = m->ctx;
    size_t n = d->n, nn = n * n, i, j, msize;
    int plane;
    sd_expr **v;
    sd_model *rg = sd__regrouped(lf, 0); /* as in choose_mass */
    cands cs;
    if (ne && sd__rnea(m, SD__RNEA_VEL, d->V) != SD_OK) return sd_ctx_status(ctx);
    cands_init(&cs, ctx, nn, simplify, coords);
    if (ne && (v = cands_new(&cs)) != NULL) {
        for (i = 0; i < n; i++)
            for (j = 0; j < n; j++)
                v[i * n + j] = sd_expr_mul(ctx, half, sd_expr_diff(ctx, d->V[i], d->qd[j]));
        cands_done(&cs);
    }
    msize = sd_expr_dag_size_n(ctx, nn, d->M);
    /* Without Newton-Euler the Christoffel form is the only one, whatever
     * its size. */
    if ((!ne || msize * n <= CHR_BUDGET) && (v = cands_new(&cs)) != NULL) {
        christoffel(ctx, n, d->M, d->q, d->qd, half, v);
        cands_done(&cs);
    }
    if (altM[0] && sd_expr_dag_size_n(ctx, nn, altM) * n <= CHR_BUDGET && (v = cands_new(&cs)) != NULL) {
        christoffel(ctx, n, altM, d->q, d->qd, half, v);
        cands_done(&cs);
    }
    if (simplify) cands_add_normals(&cs);
    for (plane = 0; plane < 2 && rec_coriolis(n); plane++) {
        if (rec && (v = cands_new(&cs)) != NULL) {
            memcpy(v, SD__REC_C(rc, n, 0) + plane * nn, nn * sizeof *v);
            cands_done(&cs);
        }
        if (rg && (v = cands_new(&cs)) != NULL) {
            memcpy(v, SD__REC_C(rc, n, 1) + plane * nn, nn * sizeof *v);
            cands_done(&cs);
        }
    }
    if (sd_ctx_status(ctx) == SD_OK && cs.nc > 0) memcpy(d->C, cands_best(&cs), nn * sizeof *d->C);
    cands_whole(&cs, nf);
    cands_free(&cs);
    if (!ne && sd_ctx_status(ctx) == SD_OK) {
        /* V = C qd, row by row */
        sd_expr **t = sd__exprs_new(ctx, n);
        if (!t) return sd_ctx_status(ctx);
        for (i = 0; i < n; i++) {
            for (j = 0; j < n; j++) t[j] = sd_expr_mul(ctx, d->C[i * n + j], d->qd[j]);
            d->V[i] = sd_expr_add_n(ctx, n, t);
        }
        sd__exprs_free(ctx, t, n);
    }
    return sd_ctx_status(ctx);
}

size_t sd__normal_terms(size_t count, sd_expr *const *e)
{
    size_t i, t = 0;
    for (i = 0; i < count; i++) {
        if (sd_expr_kind(e[i]) == SD_ADD)
            t += sd_expr_npairs(e[i]) + !sd_expr_is_zero(sd_expr_coef(e[i]));
        else
            t += !sd_expr_is_zero(e[i]);
    }
    return t;
}

/* The smaller of v and its normal form, in place.  A normal form of more
 * terms than v has operations has never been the smaller (the examples,
 * the planar chains up to 8 links, the robots: the winners had at most
 * 0.36 terms per operation of v, chain4-rl's tau 429 terms for 116
 * operations), and expanding and counting it was 40% of chain4-rl's
 * derivation: with `terms` (0: unknown) it is not tried. */
sd_status sd__choose_normal(sd_ctx *ctx, sd_expr **v, size_t count, sd__proxy_fn proxy, void *arg, size_t terms,
                            sd_expr **nf, const sd__coords *coords)
{
    cands cs;
    sd_expr **c;
    cands_init(&cs, ctx, count, 1, coords);
    if ((c = cands_new(&cs)) != NULL) {
        memcpy(c, v, count * sizeof *v);
        cands_done(&cs);
        if (terms <= cs.cost[0] && !cands_proxy(&cs, proxy, arg)) cands_add_normal(&cs, 0);
    }
    if (sd_ctx_status(ctx) == SD_OK && cs.nc > 0) memcpy(v, cands_best(&cs), count * sizeof *v);
    cands_whole(&cs, nf);
    cands_free(&cs);
    return sd_ctx_status(ctx);
}

/* G: dU/dq (in d->G on entry) and the Newton-Euler tau of gravity and
 * potential terms alone, their normal forms, and the static forces of the
 * subtrees (statics.c). */
sd_status sd__choose_gravity(sd_model *m, sd_model *lf, sd_dynamics *d, int simplify, int ne, sd_expr **nf,
                             const sd__coords *coords)
{
    sd_ctx *ctx = m->ctx;
    size_t n = d->n;
    sd_expr **v;
    sd_model *rg = sd__regrouped(lf, 0), *rgm = sd__regrouped(lf, 1);
    cands cs;
    cands_init(&cs, ctx, n, simplify, coords);
    if ((v = cands_new(&cs)) != NULL) {
        memcpy(v, d->G, n * sizeof *v);
        cands_done(&cs);
    }
    if (ne && (v = cands_new(&cs)) != NULL && sd__rnea(m, SD__RNEA_STATIC, v) == SD_OK) cands_done(&cs);
    if (lf && (v = cands_new(&cs)) != NULL && sd__rnea(lf, SD__RNEA_STATIC, v) == SD_OK) cands_done(&cs);
    /* The regrouped inertias: a third of the numbers, and the first
     * moments that cancel exactly are exact zeros (line_frames.c), so no
     * rounding floor at rest (a generic 7-joint chain: 222, not 421) */
    if (rg && (v = cands_new(&cs)) != NULL && sd__rnea(rg, SD__RNEA_STATIC, v) == SD_OK) cands_done(&cs);
    if (rgm && (v = cands_new(&cs)) != NULL && sd__rnea_moments(rgm, SD__RNEA_STATIC, v) == SD_OK) cands_done(&cs);
    if (simplify) cands_add_normal(&cs, 0);
    if (simplify) cands_add_normal(&cs, 1);
    /* the static forces from the subtrees' masses and first moments, last:
     * a tie keeps the forms above */
    if (ne && (v = cands_new(&cs)) != NULL && sd__statics(m, v) == SD_OK) cands_done(&cs);
    if (lf && (v = cands_new(&cs)) != NULL && sd__statics(lf, v) == SD_OK) cands_done(&cs);
    if (sd_ctx_status(ctx) == SD_OK && cs.nc > 0) memcpy(d->G, cands_best(&cs), n * sizeof *d->G);
    cands_whole(&cs, nf);
    cands_free(&cs);
    return sd_ctx_status(ctx);
}

/* The Newton-Euler tau of the model as it is, on frames along its axes and
 * with the inertias regrouped there, in both forms of the body wrench: the
 * cheapest in d->tau. */
sd_status sd__choose_tau(sd_model *m, sd_model *lf, size_t n, sd_expr **tau, const sd__coords *coords)
{
    unsigned all = SD__RNEA_STATIC | SD__RNEA_VEL | SD__RNEA_ACC;
    sd_expr **v;
    sd_model *rg, *rgm;
    cands cs;
    if (!lf) return sd__rnea(m, all, tau);
    rg = sd__regrouped(lf, 0), rgm = sd__regrouped(lf, 1);
    cands_init(&cs, m->ctx, n, 0, coords);
    if ((v = cands_new(&cs)) != NULL && sd__rnea(m, all, v) == SD_OK) cands_done(&cs);
    if ((v = cands_new(&cs)) != NULL && sd__rnea(lf, all, v) == SD_OK) cands_done(&cs);
    /* and the regrouped inertias, as for G.  (The moments form was taken
     * only for a saving over 1/32 while the line frames' right angles were
     * rounded: the iiwa at rest near q3 = pi lost 7.5e-15 on 6e-3.  With
     * them exact it is within 4e-16 at rest on the iiwa and 9e-16 on the
     * Panda, and the rule changed no choice.) */
    if ((v = cands_new(&cs)) != NULL && sd__rnea_moments(lf, all, v) == SD_OK) cands_done(&cs);
    if (rg && (v = cands_new(&cs)) != NULL && sd__rnea(rg, all, v) == SD_OK) cands_done(&cs);
    if (rgm && (v = cands_new(&cs)) != NULL && sd__rnea_moments(rgm, all, v) == SD_OK) cands_done(&cs);
    if (sd_ctx_status(m->ctx) == SD_OK && cs.nc > 0) memcpy(tau, cands_best(&cs), n * sizeof *v);
    cands_free(&cs);
    return sd_ctx_status(m->ctx);
}
