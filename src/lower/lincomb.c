/*
 * src/lower/lincomb.c -- sums lowered as linear combinations that reuse the
 * combinations already computed (lower.h).
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "expr/rational.h"
#include "lower/lower.h"

/* ------------------------------------------------------------------------ */
/* Linear combinations                                                       */
/*
 * A sum sum c_i t_i (numeric c_i) is lowered as a set of (term node,
 * coefficient) pairs.  Every combination computed (each prefix of a chain
 * too) is recorded, so a later sum reuses the largest recorded subset of its
 * pairs, possibly scaled by a number (k*S costs one multiplication instead of
 * recomputing S).  The rest is grouped by |coefficient|: k*(a + b - c)
 * instead of k*a + k*b - k*c.  Records are searched through a per-term index
 * in a bounded number of steps; ids are structural, so the choice is
 * deterministic.
 */

#define LIN_SEARCH_BUDGET 3000  /* records inspected per search */
#define LIN_MAX_PIECES 64       /* subset reuses per sum */
#define LIN_POOL_MAX ((size_t)1 << 20)
#define LIN_PREFIX_MAX 128      /* prefixes recorded per sum */
#define LIN_SMALL_BYTES 2048    /* sd__lin_emit's tables on the stack: sums of up to 24 terms */

/* A coefficient as a double for the filter of lin_subset, or NAN where the
 * double could be far from the exact value's (tiny or huge magnitudes,
 * anything but a number): then only the exact test decides. */
static double coef_double(sd_expr *c)
{
    double x, a;
    sd_kind k = sd_expr_kind(c);
    if (k != SD_NUM && k != SD_REAL) return NAN;
    x = sd_expr_number_to_double(c);
    a = fabs(x);
    return a >= 1e-150 && a <= 1e150 ? x : NAN;
}

/* Links the entry r->lentn of record rec (length len) before entry h;
 * lead: it is the entry of the record's first term. */
static void lin_chain(ir *r, int h, int rec, size_t len, int lead)
{
    linent *E = &r->lent[r->lentn];
    E->rec = rec;
    E->len = (unsigned)len;
    E->lead = lead;
    E->nextlead = h < 0 ? -1 : r->lent[h].lead ? h : r->lent[h].nextlead;
    E->leaddist = h < 0 ? 0 : r->lent[h].lead ? 1 : 1 + r->lent[h].leaddist;
}

/* Records the pairs (T, C)[0..n) with value val; D: C as coef_double gives
 * them, or NULL to compute them here. */
static void lin_record(ir *r, const int *T, sd_expr *const *C, const double *D, size_t n, sv val)
{
    size_t i, old;
    linrec *L;
    if (n < 2 || val.v < 0 || r->failed || r->lpn + n > LIN_POOL_MAX) return;
    if (r->lrn == r->lrcap) {
        size_t nc = r->lrcap ? r->lrcap * 2 : sd__ir_cap_pow2(16, sizeof *r->lr);
        if (sd__ir_grow(r, (void **)&r->lr, &r->lrcap, sizeof *r->lr, nc)) return;
    }
    /* a pair has one chain entry (lentn == lpn), and the programs of a
     * count hold about as many pairs as nodes: all four from the node
     * table's size, grown together (each by realloc, in place where malloc
     * can: one block for the four, moved on each growth, raised the 32-joint
     * humanoid's peak by 5 MB) */
    if (r->lpn + n > r->lpcap || r->lpn + n > r->lccap || r->lpn + n > r->ldcap || r->lentn + n > r->lentcap) {
        size_t nc = r->lpcap ? r->lpcap * 2 : r->cap > 64 ? r->cap : 64;
        while (nc < r->lpn + n) nc *= 2;
        if (sd__ir_grow(r, (void **)&r->lt, &r->lpcap, sizeof *r->lt, nc) ||
            sd__ir_grow(r, (void **)&r->lc, &r->lccap, sizeof *r->lc, nc) ||
            sd__ir_grow(r, (void **)&r->ld, &r->ldcap, sizeof *r->ld, nc) ||
            sd__ir_grow(r, (void **)&r->lent, &r->lentcap, sizeof *r->lent, nc))
            return;
    }
    if (r->lheadcap < r->cap) {
        old = r->lheadcap;
        if (sd__ir_grow(r, (void **)&r->lhead, &r->lheadcap, sizeof *r->lhead, r->cap)) return;
        memset(r->lhead + old, 0xff, (r->cap - old) * sizeof *r->lhead);
    }
    if (r->lcntcap < r->cap) {
        old = r->lcntcap;
        if (sd__ir_grow(r, (void **)&r->lcnt, &r->lcntcap, sizeof *r->lcnt, r->cap)) return;
        memset(r->lcnt + old, 0, (r->cap - old) * sizeof *r->lcnt);
    }
    L = &r->lr[r->lrn];
    L->off = r->lpn;
    L->len = n;
    L->v = val.v;
    L->neg = val.neg;
    for (i = 0; i < n; i++) {
        r->lt[r->lpn + i] = T[i];
        r->lc[r->lpn + i] = C[i];
        r->ld[r->lpn + i] = D ? D[i] : coef_double(C[i]);
        lin_chain(r, r->lhead[T[i]], (int)r->lrn, n, i == 0);
        r->lhead[T[i]] = (int)r->lentn++;
        r->lcnt[T[i]]++;
    }
    r->lpn += n;
    r->lrn++;
}

/* e is the number v (1 or -1): a pointer test, numbers being hash-consed
 * (sd_expr_is_rational, which tests the kind itself, where the context
 * could not build them) */
static inline int num_is(const ir *r, sd_expr *e, int64_t v)
{
    sd_expr *u = v == 1 ? r->one : r->mone;
    return u ? e == u : sd_expr_is_rational(e, v, 1);
}

/* the number 1 or -1: the IR's own, built once (sd_expr_int where the
 * context could not) */
static sd_expr *unit_num(ir *r, int64_t v)
{
    sd_expr *u = v == 1 ? r->one : r->mone;
    return u ? u : sd_expr_int(r->ctx, v);
}

static int is_real(sd_expr *e) { return sd_expr_kind(e) == SD_REAL; }

/* Reals (the constants folded at lowering, lower.c) are rounded values: a
 * sum scaled by k matches pairs whose coefficients are k times the
 * record's to within a few units in the last place, as a factored form
 * k*(a*x + b*y) of the exact expression would have computed them. */
static int real_close(double a, double b) { return fabs(a - b) <= 4 * DBL_EPSILON * fabs(b); }

/* k with cp = k * cs exactly (to rounding where a real is involved), or NULL */
static sd_expr *coef_ratio(ir *r, sd_expr *cp, sd_expr *cs)
{
    if (cp == cs) return unit_num(r, 1);
    if (num_is(r, cs, 1)) return cp;
    if (num_is(r, cs, -1)) return sd_expr_neg(r->ctx, cp);
    if (sd_expr_kind(cp) == SD_NUM && sd_expr_kind(cs) == SD_NUM) return sd_expr_div(r->ctx, cp, cs);
    if (sd_expr_neg(r->ctx, cs) == cp) return unit_num(r, -1);
    if (is_real(cp) || is_real(cs)) {
        double k = sd_expr_number_to_double(cp) / sd_expr_number_to_double(cs);
        if (k == k && fabs(k) <= DBL_MAX && k != 0) return sd_expr_real(r->ctx, k);
    }
    return NULL;
}

/* An exact rational as num/den with |num| < 2^63 (so it negates), or 0. */
static int rat_of(sd_expr *e, int64_t *p, int64_t *q)
{
    if (sd_expr_kind(e) != SD_NUM) return 0;
    sd_expr_num_value(e, p, q);
    return *p != INT64_MIN && *q > 0;
}

/* 1 if (p/q) * s is the number c, for p/q in lowest terms: what
 * sd_expr_mul(k, s) == c decides (hash-consed numbers, a product that does
 * not fit 64 bits is a real and never equals a rational), without building
 * the product.  Reals are left to the builder. */
static int rat_mul_is(ir *r, sd_expr *k, int64_t p, int64_t q, sd_expr *s, sd_expr *c)
{
    int64_t sp, sq, cp, cq, num, den;
    if (!rat_of(s, &sp, &sq) || !rat_of(c, &cp, &cq)) return sd_expr_mul(r->ctx, k, s) == c;
    /* both factors are in lowest terms, so the cross-cancelled product is in
     * lowest terms; one that does not fit 64 bits is not the rational c */
    return sd__rat_mul(p, q, sp, sq, &num, &den) == 0 && num == cp && den == cq;
}

/* Record rec as a subset of the pairs (T, C)[0..n) not yet owned: returns the
 * scale k (S * k matches those pairs) or NULL; marks them in own[] with
 * piece when mark.  Cd: C as doubles (coef_double).  Most records searched
 * fail on a coefficient, and the exact test builds a number per pair (a
 * 128-bit gcd each): a first walk rejects, on the doubles, a record whose
 * ratios differ by far more than rounding could explain, so the exact test
 * runs only where it can succeed and decides exactly as before. */
static sd_expr *lin_subset(ir *r, int rec, const int *T, sd_expr *const *C, const double *Cd,
                           int *own, size_t n, int mark, int piece)
{
    const linrec *L = &r->lr[rec];
    const int *ST = r->lt + L->off;
    sd_expr *const *SC = r->lc + L->off;
    const double *SD = r->ld + L->off;
    sd_expr *k = NULL;
    size_t i = 0, j;
    int unit = 0, rat = 0;
    int64_t kp = 0, kq = 1;
    if (mark) {
        /* lin_find has just tested this record against the same own[] */
        for (j = 0; j < L->len; j++) {
            while (i < n && (T[i] < ST[j] || own[i] >= 0)) i++;
            if (i == n || T[i] != ST[j]) return NULL;
            own[i++] = piece;
        }
        return unit_num(r, 1);
    }
    {
        double kd = NAN;
        for (j = 0; j < L->len; j++) {
            while (i < n && (T[i] < ST[j] || own[i] >= 0)) i++;
            if (i == n || T[i] != ST[j]) return NULL;
            if (j == 0) {
                kd = Cd[i] / SD[0];
            } else {
                double want = kd * SD[j];
                /* NAN anywhere: no verdict here */
                if (fabs(Cd[i] - want) > 1e-9 * fabs(want)) return NULL;
            }
            i++;
        }
        i = 0;
    }
    for (j = 0; j < L->len; j++) {
        while (i < n && (T[i] < ST[j] || own[i] >= 0)) i++;
        if (i == n || T[i] != ST[j]) return NULL;
        if (!k) {
            k = coef_ratio(r, C[i], SC[j]);
            if (!k) return NULL;
            unit = num_is(r, k, 1);
            rat = !unit && rat_of(k, &kp, &kq);
        } else if (unit) {
            if (C[i] != SC[j]) return NULL;
        } else if (rat ? !rat_mul_is(r, k, kp, kq, SC[j], C[i])
                       : is_real(k) || is_real(SC[j]) || is_real(C[i])
                             ? !real_close(sd_expr_number_to_double(k) * sd_expr_number_to_double(SC[j]),
                                           sd_expr_number_to_double(C[i]))
                             : sd_expr_mul(r->ctx, k, SC[j]) != C[i]) {
            return NULL;
        }
        i++;
    }
    return k;
}

/* the largest recorded subset of the unowned pairs, or -1; *at: the
 * position of its first term */
static int lin_find(ir *r, const int *T, sd_expr *const *C, const double *Cd, int *own, size_t n,
                    size_t nfree, sd_expr **kout, size_t *at)
{
    size_t i, budget = LIN_SEARCH_BUDGET;
    int best = -1;
    size_t bestscore = 0;
    if (!r->lrn || !r->lhead) return -1;
    /* Each entry of a walked chain costs the budget one, and a record is
     * tested only on its first term's chain, where it can be a subset (the
     * terms are walked in order: met on another chain it was tested already
     * or its first term is owned or not in the sum).  So a chain is walked
     * by its lead entries alone, each at its position in the chain: the
     * records tested, and where the budget ends, are those of a walk of
     * every entry. */
    for (i = 0; i < n && budget; i++) {
        int e, next;
        size_t pos = 0, dist, cnt;
        if (own[i] >= 0 || (size_t)T[i] >= r->lheadcap || (size_t)T[i] >= r->lcntcap) continue;
        e = r->lhead[T[i]];
        cnt = (size_t)r->lcnt[T[i]];
        if (e >= 0 && !r->lent[e].lead) pos = r->lent[e].leaddist, e = r->lent[e].nextlead;
        for (; e >= 0 && pos < budget; pos += dist, e = next) {
            const linent *E = &r->lent[e];
            size_t len = E->len, score;
            sd_expr *k;
            next = E->nextlead;
            dist = E->leaddist;
            /* too long or too short now stays so: nfree is fixed, bestscore
             * only grows */
            if (len > nfree || 2 * len <= bestscore) continue;
            /* its first term is T[i]: the pairs before cannot be in it */
            k = lin_subset(r, E->rec, T + i, C + i, Cd + i, own + i, n - i, 0, 0);
            if (!k) continue;
            score = 2 * len - (num_is(r, k, 1) || num_is(r, k, -1) ? 0 : 1);
            if (score > bestscore) {
                best = E->rec;
                bestscore = score;
                *kout = k;
                *at = i;
                /* no record can score more (len <= nfree): the rest of
                 * the walk would only be charged to the budget */
                if (score == 2 * nfree) return best;
            }
        }
        budget -= cnt < budget ? cnt : budget;
    }
    return best;
}

static sv sv_scaled(ir *r, sv x, sd_expr *k)
{
    if (x.v < 0 || !k) return sd__sv_make(-1, 0);
    if (num_is(r, k, 1)) return x;
    if (num_is(r, k, -1)) return sd__sv_make(x.v, !x.neg);
    return sd__sv_mul(r, x, sd__sv_number(r, k));
}

static sd_expr *num_abs(ir *r, sd_expr *k)
{
    return sd_expr_is_negative_number(k) ? sd_expr_neg(r->ctx, k) : k;
}

typedef struct lpiece {
    sv val;
    sd_expr *k;  /* val * k is the piece */
    int first;   /* smallest pair index owned (chain order) */
    int group;   /* index of the piece it is grouped into, or -1 */
} lpiece;

/* Records the pairs owned by pieces of rank <= m (rank[] per piece). */
static void lin_record_owned(ir *r, const int *T, sd_expr *const *C, const int *own, size_t n,
                             const int *rank, int m, sd_expr *div, sv val, int *tt, sd_expr **cc)
{
    size_t i, k = 0;
    sd_expr *one = div ? unit_num(r, 1) : NULL, *mdiv = NULL;
    for (i = 0; i < n; i++) {
        if (rank[own[i]] > m) continue;
        tt[k] = T[i];
        cc[k] = C[i];
        if (div) {
            /* the group's single terms are +-div: -div / div is -1 whichever
             * test below would have said so, without a division each */
            if (C[i] != div && !mdiv) mdiv = sd_expr_neg(r->ctx, div);
            if (C[i] == div) cc[k] = one;
            else if (C[i] == mdiv) cc[k] = unit_num(r, -1);
            else if (sd_expr_kind(C[i]) == SD_NUM && sd_expr_kind(div) == SD_NUM) cc[k] = sd_expr_div(r->ctx, C[i], div);
            else if (sd_expr_neg(r->ctx, C[i]) == div) cc[k] = unit_num(r, -1);
            else return;
        }
        k++;
    }
    lin_record(r, tt, cc, NULL, k, val);
}

/* sum C[i] * node T[i]; T sorted ascending without duplicates */
sv sd__lin_emit(ir *r, const int *T, sd_expr *const *C, size_t n)
{
    size_t i, npre, npc = 0, nfree = n, sz;
    int *own, *rank, *order, *tt, *byrank, *pre, *mrg, *start;
    sd_expr **cc, **ak;
    double *Cd, *dd;
    lpiece *pc;
    sv acc = sd__sv_make(-1, 0);
    void *mem, *small[LIN_SMALL_BYTES / sizeof(void *)];
    int p, m, nchain = 0;
    if (r->failed) return acc;
    if (n == 0) return sd__sv_make(sd__ir_int(r, 0), 0);
    if (n == 1) return sv_scaled(r, sd__sv_make(T[0], 0), C[0]);
    if (n == 2) {
        /* most sums of a count: two terms, whose record is either the
         * whole sum or none; without a common |k| != 1 the chain below
         * is their sum, recorded, and needs none of its tables */
        int own2[2] = {-1, -1};
        double d2[2];
        sd_expr *k = NULL, *a0;
        size_t at = 0;
        int rec;
        d2[0] = coef_double(C[0]);
        d2[1] = coef_double(C[1]);
        rec = lin_find(r, T, C, d2, own2, 2, 2, &k, &at);
        if (rec >= 0) return sv_scaled(r, sd__sv_make(r->lr[rec].v, r->lr[rec].neg), k);
        a0 = num_abs(r, C[0]);
        if (num_is(r, a0, 1) || num_abs(r, C[1]) != a0) {
            acc = sv_scaled(r, sd__sv_make(T[0], 0), C[0]);
            acc = sd__sv_add(r, acc, sv_scaled(r, sd__sv_make(T[1], 0), C[1]));
            lin_record(r, T, C, d2, 2, acc);
            return acc;
        }
    }
    sz = n * (7 * sizeof(int) + 2 * sizeof(sd_expr *) + 2 * sizeof(double) + sizeof(lpiece)) + (n + 1) * sizeof(int) + 16;
    /* a short sum's tables on the stack: no allocation per sum (pointers
     * and doubles: alignment enough for every table) */
    mem = sz <= sizeof small ? (void *)small : sd_ctx_alloc(r->ctx, sz);
    if (!mem) {
        sd__ir_fail(r, SD_ENOMEM, "out of memory", NULL);
        return acc;
    }
    pc = mem;
    cc = (sd_expr **)(pc + n);
    ak = cc + n;
    Cd = (double *)(ak + n);
    dd = Cd + n;
    own = (int *)(dd + n);
    rank = own + n;
    order = rank + n;
    tt = order + n;
    byrank = tt + n;
    pre = byrank + n;
    mrg = pre + n;
    start = mrg + n;
    for (i = 0; i < n; i++) own[i] = -1, Cd[i] = coef_double(C[i]);
    /* recorded subsets, largest first */
    while (nfree >= 2 && npc < LIN_MAX_PIECES && !r->failed) {
        sd_expr *k = NULL;
        size_t at = 0;
        int rec = lin_find(r, T, C, Cd, own, n, nfree, &k, &at);
        if (rec < 0) break;
        if (r->lr[rec].len == n) {
            if (mem != (void *)small) sd_ctx_dealloc(r->ctx, mem, sz);
            return sv_scaled(r, sd__sv_make(r->lr[rec].v, r->lr[rec].neg), k);
        }
        lin_subset(r, rec, T + at, C + at, Cd + at, own + at, n - at, 1, (int)npc);
        pc[npc].val = sd__sv_make(r->lr[rec].v, r->lr[rec].neg);
        pc[npc].k = k;
        pc[npc].group = -1;
        /* the record's first term is T[at], which lin_subset has just
         * marked: the piece's first pair */
        pc[npc].first = (int)at;
        nfree -= r->lr[rec].len;
        npc++;
    }
    /* the rest term by term */
    for (i = 0; i < n; i++) {
        if (own[i] >= 0) continue;
        own[i] = (int)npc;
        pc[npc].val = sd__sv_make(T[i], 0);
        pc[npc].k = C[i];
        pc[npc].group = -1;
        pc[npc].first = (int)i;
        npc++;
    }
    /* pieces sharing |k| != 1: |k| * (x + y - z); a piece's k changes only
     * once the loop is past it, so each |k| is taken once */
    for (p = 0; p < (int)npc; p++) ak[p] = num_abs(r, pc[p].k);
    for (p = 0; p < (int)npc && !r->failed; p++) {
        int q, cnt = 1;
        sv in;
        if (pc[p].group >= 0) continue;
        if (num_is(r, ak[p], 1)) continue;
        for (q = p + 1; q < (int)npc; q++)
            if (pc[q].group < 0 && ak[q] == ak[p]) cnt++;
        if (cnt < 2) continue;
        /* chain order inside the group: by first pair */
        in = sd__sv_make(-1, 0);
        m = 0;
        for (q = 0; q < (int)npc; q++) rank[q] = INT32_MAX;
        for (i = 0; i < n; i++) {
            int o = own[i];
            sv x;
            if (o < p || pc[o].group >= 0 || pc[o].first != (int)i || ak[o] != ak[p]) continue;
            x = sd__sv_make(pc[o].val.v, pc[o].val.neg ^ sd_expr_is_negative_number(pc[o].k));
            in = in.v < 0 ? x : sd__sv_add(r, in, x);
            rank[o] = 0;
            if (o != p) pc[o].group = p;
        }
        lin_record_owned(r, T, C, own, n, rank, 0, ak[p], in, tt, cc);
        pc[p].val = sv_scaled(r, in, ak[p]);
        pc[p].k = unit_num(r, 1);
        lin_record_owned(r, T, C, own, n, rank, 0, NULL, pc[p].val, tt, cc);
    }
    /* the chain, in the order of first pairs; prefixes recorded */
    for (p = 0; p < (int)npc; p++) rank[p] = INT32_MAX;
    for (i = 0; i < n && !r->failed; i++) {
        int o = own[i];
        if (pc[o].first != (int)i || pc[o].group >= 0) continue;
        order[nchain] = o;
        rank[o] = nchain++;
    }
    for (p = 0; p < (int)npc; p++)
        if (pc[p].group >= 0) rank[p] = rank[pc[p].group];
    /* the pairs by rank, each rank's in pair order (a counting sort): a
     * prefix is the one before merged with the pairs of its last piece,
     * not a walk over all the pairs per prefix */
    if (!r->failed) {
        for (m = 0; m <= nchain; m++) start[m] = 0;
        for (i = 0; i < n; i++) start[rank[own[i]] + 1]++;
        for (m = 0; m < nchain; m++) start[m + 1] += start[m];
        for (i = 0; i < n; i++) byrank[start[rank[own[i]]]++] = (int)i;
        /* start[m] is now where rank m ends */
    }
    for (m = 0, npre = 0; m < nchain && !r->failed; m++) {
        lpiece *x = &pc[order[m]];
        sv t = sv_scaled(r, x->val, x->k);
        acc = m == 0 ? t : sd__sv_add(r, acc, t);
        if (m == nchain - 1) {
            if (m > 0) lin_record(r, T, C, Cd, n, acc);
        } else if (m < LIN_PREFIX_MAX) {
            size_t a = 0, b = m ? (size_t)start[m - 1] : 0, e = (size_t)start[m], j = 0;
            int *sw;
            while (a < npre || b < e)
                mrg[j++] = b == e || (a < npre && pre[a] < byrank[b]) ? pre[a++] : byrank[b++];
            sw = pre, pre = mrg, mrg = sw;
            npre = j;
            if (m == 0) continue;
            for (j = 0; j < npre; j++) tt[j] = T[pre[j]], cc[j] = C[pre[j]], dd[j] = Cd[pre[j]];
            lin_record(r, tt, cc, dd, npre, acc);
        }
    }
    if (mem != (void *)small) sd_ctx_dealloc(r->ctx, mem, sz);
    return acc;
}

