/*
 * src/codegen/codegen_order.c -- the order a generated function's
 * statements are printed in, the temporaries' lifetimes and the variables
 * they share (codegen_internal.h): what decides a function's registers and
 * stack on a small target, apart from the printing itself (codegen_c.c).
 */
#include <stdlib.h>
#include <string.h>

#include "codegen_internal.h"

int sd__cg_is_inlined(const ir *r, const prog *p, int id)
{
    int op = r->nd[id].op;
    /* (the use counts first: most temporaries are read by other nodes) */
    return p->outuses[id] == 1 && p->uses[id] == 1 && op >= OP_ADD && op != OP_CHECK && !sd__ir_is_trig_of_q(r, id);
}

/* The temporary after whose definition output o is stored when stores are
 * early: its value, or for a value computed in the store the last
 * temporary that reads; -1 where it reads none (stored at the end). */
static int store_anchor(const ir *r, const prog *p, const outv *o)
{
    int v = o->val, a = -1, k;
    const irn *x;
    if (v < 0) return -1;
    x = &r->nd[v];
    if (x->op < OP_ADD || x->op == OP_CHECK || sd__ir_is_trig_of_q(r, v)) return -1;
    if (!sd__cg_is_inlined(r, p, v)) return v;
    for (k = 0; k < 2; k++) {
        int u = k == 0 ? x->a : x->op != OP_NEG && x->op != OP_CALL ? x->b : -1;
        if (u > a && r->nd[u].op >= OP_ADD && !sd__ir_is_trig_of_q(r, u) && !sd__cg_is_inlined(r, p, u)) a = u;
    }
    return a;
}

/* The order of forward_dynamics: each temporary right before the first
 * pivot test or result that needs it (depth first from the tests, in
 * order, then from the results), not M, then the bias, then the
 * factorisation by id, which keeps all of M live across the bias: on a
 * Cortex-M4F the iiwa's is 2% smaller so, the same operations.  (The other
 * functions are not: their outputs share more, and id order, the order the
 * lowering met the operations, is as good or better there.)  Fills
 * pl->ord; -1 on out of memory. */
int sd__cg_dfs_order(const gen *g, const ir *r, const prog *p, const outs *os, plan *pl)
{
    size_t n = r->n, i, sp = 0, nroots = 0;
    size_t stsz = (4 * n + os->n + 1) * sizeof(int); /* pushes: the roots, 3 per node */
    int *st = sd_ctx_alloc(g->ctx, stsz);
    unsigned char *seen = sd_ctx_alloc(g->ctx, n + 1);
    pl->ordsz = (n + 1) * sizeof(int);
    pl->ord = sd_ctx_alloc(g->ctx, pl->ordsz);
    pl->nord = 0;
    if (!st || !seen || !pl->ord) {
        if (st) sd_ctx_dealloc(g->ctx, st, stsz);
        if (seen) sd_ctx_dealloc(g->ctx, seen, n + 1);
        if (pl->ord) sd_ctx_dealloc(g->ctx, pl->ord, pl->ordsz);
        pl->ord = NULL;
        return -1;
    }
    memset(seen, 0, n + 1);
    for (i = 0; i < n; i++)
        if (p->live[i] && r->nd[i].op == OP_CHECK) nroots++;
    nroots += os->n;
    /* the roots: the tests by id, then the outputs (each node on the stack
     * as 2 * id, + 1 once its operands are done) */
    for (i = 0; i < nroots; i++) {
        size_t c = 0, k;
        int root = -1;
        if (i < nroots - os->n) {
            for (k = 0; k < n; k++)
                if (p->live[k] && r->nd[k].op == OP_CHECK && c++ == i) break;
            root = (int)k;
        } else {
            root = os->o[i - (nroots - os->n)].val;
        }
        if (root < 0) continue;
        st[sp++] = 2 * root;
        while (sp) {
            int e = st[--sp], v = e / 2;
            const irn *x = &r->nd[v];
            int b = x->op != OP_NEG && x->op != OP_CALL ? x->b : -1;
            if (x->op < OP_ADD || sd__ir_is_trig_of_q(r, v)) continue;
            if (e & 1) {
                if (!sd__cg_is_inlined(r, p, v)) pl->ord[pl->nord++] = v;
                continue;
            }
            if (seen[v]) continue;
            seen[v] = 1;
            st[sp++] = 2 * v + 1;
            if (b >= 0 && !seen[b]) st[sp++] = 2 * b;
            if (x->a >= 0 && !seen[x->a]) st[sp++] = 2 * x->a;
        }
    }
    sd_ctx_dealloc(g->ctx, st, stsz);
    sd_ctx_dealloc(g->ctx, seen, n + 1);
    return 0;
}

/* The order of a long function whose outputs are stored at the end (tau,
 * G, ...): by body, that is by the newest coordinate a statement reads
 * (each node after the operands it reads, then by id), the sine and cosine
 * of a coordinate at the head of its block.  The IR has no bodies, but on a
 * tree whose joints are numbered parents first (as URDF files and the
 * generated robots are) the block of q[k] is body k's step of the forward
 * pass and the sums of the backward pass that body k completes, so values
 * die as the recursion leaves a body instead of living to the end: the
 * sines and cosines, all live at once from the top in id order, are each
 * live for one block.  -1 on out of memory. */
int sd__cg_body_order(const gen *g, const ir *r, const prog *p, plan *pl)
{
    size_t n = r->n, i, nk = g->n + 2, ksz = (n + 1) * sizeof(int), csz = (nk + 1) * sizeof(size_t);
    int *key = sd_ctx_alloc(g->ctx, ksz);
    size_t *cnt = sd_ctx_alloc(g->ctx, csz);
    pl->ordsz = (n + 1) * sizeof(int);
    pl->ord = sd_ctx_alloc(g->ctx, pl->ordsz);
    pl->nord = 0;
    pl->trig_in_ord = 1;
    if (!key || !cnt || !pl->ord) {
        if (key) sd_ctx_dealloc(g->ctx, key, ksz);
        if (cnt) sd_ctx_dealloc(g->ctx, cnt, csz);
        if (pl->ord) sd_ctx_dealloc(g->ctx, pl->ord, pl->ordsz);
        pl->ord = NULL;
        return -1;
    }
    /* key + 1: 0 for what reads no coordinate (operands have smaller ids) */
    memset(cnt, 0, csz);
    for (i = 0; i < n; i++) {
        const irn *x = &r->nd[i];
        int b = x->op != OP_NEG && x->op != OP_CALL ? x->b : -1;
        if (x->op == OP_NUM) key[i] = 0;
        else if (x->op == OP_VAR) key[i] = x->vc == V_P ? 0 : x->vi + 1;
        else key[i] = x->a >= 0 && (b < 0 || key[x->a] > key[b]) ? key[x->a] : b >= 0 ? key[b] : 0;
        if (p->live[i] && x->op >= OP_ADD && x->op != OP_CHECK && !sd__cg_is_inlined(r, p, (int)i))
            cnt[key[i] + 1]++;
    }
    for (i = 0; i < nk; i++) cnt[i + 1] += cnt[i];
    for (i = 0; i < n; i++) {
        const irn *x = &r->nd[i];
        if (p->live[i] && x->op >= OP_ADD && x->op != OP_CHECK && !sd__cg_is_inlined(r, p, (int)i))
            pl->ord[cnt[key[i]]++] = (int)i;
    }
    pl->nord = cnt[nk - 1];
    sd_ctx_dealloc(g->ctx, key, ksz);
    sd_ctx_dealloc(g->ctx, cnt, csz);
    return 0;
}

/* 1 if node i is printed in pass `pass` of the plan's order: the sines and
 * cosines in pass 0 (before the rest) unless the order places them. */
int sd__cg_in_pass(const ir *r, const plan *pl, size_t i, int pass)
{
    if (pl->trig_in_ord) return pass == 1;
    return sd__ir_is_trig_of_q(r, (int)i) == (pass == 0);
}

static int cmp_anchor(const void *a, const void *b)
{
    const int *x = a, *y = b;
    return x[0] != y[0] ? (x[0] > y[0]) - (x[0] < y[0]) : (x[1] > y[1]) - (x[1] < y[1]);
}

/* What emit_function needs to store early: 3 * os->n ints, the anchor of
 * each output, then the anchored outputs by anchor (the anchors, then the
 * output indices), or NULL on out of memory.  *nbytes: the size. */
int *sd__cg_early_anchors(const gen *g, const ir *r, const prog *p, const outs *os, size_t *nbytes)
{
    size_t n = os->n, i, m = 0;
    int *a, *pairs;
    *nbytes = (3 * n + 2 * n + 1) * sizeof(int);
    a = sd_ctx_alloc(g->ctx, *nbytes);
    if (!a) return NULL;
    pairs = a + 3 * n;
    for (i = 0; i < n; i++) {
        a[i] = store_anchor(r, p, &os->o[i]);
        if (a[i] < 0) continue;
        pairs[2 * m] = a[i];
        pairs[2 * m + 1] = (int)i;
        m++;
    }
    qsort(pairs, m, 2 * sizeof(int), cmp_anchor);
    for (i = 0; i < n; i++) {
        a[n + i] = i < m ? pairs[2 * i] : -1;
        a[2 * n + i] = i < m ? pairs[2 * i + 1] : -1;
    }
    return a;
}

/* Where emit_function prints each named temporary and where it is last
 * read: the sines and cosines first, then the other temporaries by id, then
 * the stores of the outputs (where the inlined nodes are computed), so a
 * value an output (or a pivot test) needs stays live to the end, or with
 * early stores to its store (the order of pl).  at[i] and last[i] (n + 1 entries
 * each) are positions, SIZE_MAX where none; returns the position of the
 * stores at the end. */
static size_t lifetimes(const ir *r, const prog *p, const plan *pl, size_t *at, size_t *last)
{
    size_t n = r->n, i, t, pos = 0, end;
    const outs *os = pl->early;
    int pass;
    for (i = 0; i < n; i++) at[i] = last[i] = SIZE_MAX;
    for (pass = 0; pass < 2; pass++)
        for (t = 0; t < (pass == 1 && pl->ord ? pl->nord : n); t++) {
            const irn *k;
            i = pass == 1 && pl->ord ? (size_t)pl->ord[t] : t;
            k = &r->nd[i];
            if (!p->live[i] || k->op < OP_ADD || k->op == OP_CHECK || !sd__cg_in_pass(r, pl, i, pass) ||
                sd__cg_is_inlined(r, p, (int)i))
                continue;
            at[i] = pos++;
        }
    end = pos;
    for (i = 0; i < n; i++) {
        const irn *k = &r->nd[i];
        size_t use = at[i] != SIZE_MAX ? at[i] : end; /* inlined: computed at the stores */
        int b = k->op != OP_NEG && k->op != OP_CALL ? k->b : -1;
        if (!p->live[i] || k->op < OP_ADD || (os && sd__cg_is_inlined(r, p, (int)i))) continue;
        if (k->a >= 0 && at[k->a] != SIZE_MAX && (last[k->a] == SIZE_MAX || last[k->a] < use))
            last[k->a] = use;
        if (b >= 0 && at[b] != SIZE_MAX && (last[b] == SIZE_MAX || last[b] < use)) last[b] = use;
        if (!os && p->outuses[i] && at[i] != SIZE_MAX) last[i] = end;
    }
    for (i = 0; os && i < os->n; i++) {
        int v = os->o[i].val, a = store_anchor(r, p, &os->o[i]), k;
        size_t use = a >= 0 ? at[a] : end;
        if (v < 0) continue;
        for (k = 0; k < 3; k++) {
            const irn *x = &r->nd[v];
            int u = k == 0 ? v : !sd__cg_is_inlined(r, p, v) || x->op < OP_ADD ? -1
                  : k == 1 ? x->a : x->op != OP_NEG && x->op != OP_CALL ? x->b : -1;
            if (u >= 0 && at[u] != SIZE_MAX && (last[u] == SIZE_MAX || last[u] < use)) last[u] = use;
        }
    }
    return end;
}

/* The most named temporaries live at once, in the order emit_function
 * prints them (lifetimes).  What the stack estimate is made of
 * (sd_codegen_stats, docs/firmware.md), and the number of variables a
 * function over the inline budget declares (assign_slots). */
size_t sd__cg_max_live(const gen *g, const ir *r, const prog *p, const plan *pl)
{
    size_t n = r->n, i, t, cur = 0, best = 0, end;
    size_t *at = sd_ctx_alloc(g->ctx, 3 * (n + 1) * sizeof *at), *last, *ends;
    if (!at) return 0;
    last = at + (n + 1);
    ends = last + (n + 1);
    end = lifetimes(r, p, pl, at, last);
    /* a sweep: one temporary is defined at each position t < end; those
     * defined at or before t whose last use is at or after t are live */
    memset(ends, 0, (end + 1) * sizeof *ends);
    for (i = 0; i < n; i++)
        if (at[i] != SIZE_MAX) ends[last[i] == SIZE_MAX ? at[i] : last[i]]++;
    for (t = 0; t <= end; t++) {
        if (t < end) cur++;
        if (cur > best) best = cur;
        cur -= ends[t];
    }
    sd_ctx_dealloc(g->ctx, at, 3 * (n + 1) * sizeof *at);
    return best;
}

/* A function over the inline budget names its temporaries by variable
 * rather than one constant each: p->tnum[i] is the variable of node i, a
 * variable is free again after the position of its value's last read, and
 * the most recently freed one is taken first.  Greedy colouring of
 * intervals in order is optimal, so there are at most max_live variables
 * (the sines and cosines keep their names).  Returns their number (0 and
 * the context's status on out of memory).  The header then grows with the
 * operations at about 25 bytes each instead of 50 (the type's name once per
 * function instead of once per line), and compilers make about the same
 * code of it, as they rename into SSA form first (the iiwa's on a
 * Cortex-M4F: within 1% per function, tests/codegen.cmake). */
size_t sd__cg_assign_slots(const gen *g, const ir *r, const plan *pl, prog *p)
{
    size_t n = r->n, i, t, k, end, nfree = 0, nslots = 0;
    size_t sz = 6 * (n + 2) * sizeof(size_t);
    size_t *at = sd_ctx_alloc(g->ctx, sz), *last, *ord, *cnt, *byend, *freev;
    if (!at) return 0;
    last = at + (n + 2);
    ord = last + (n + 2);
    cnt = ord + (n + 2);
    byend = cnt + (n + 2);
    freev = byend + (n + 2);
    end = lifetimes(r, p, pl, at, last);
    for (i = 0; i < n; i++)
        if (sd__ir_is_trig_of_q(r, (int)i)) at[i] = SIZE_MAX;
    /* byend[cnt[t] .. cnt[t + 1]): the nodes read last at t (a counting sort) */
    memset(cnt, 0, (end + 2) * sizeof *cnt);
    for (t = 0; t < end; t++) ord[t] = SIZE_MAX; /* a sine or cosine */
    for (i = 0; i < n; i++) {
        if (at[i] == SIZE_MAX) continue;
        ord[at[i]] = i;
        if (last[i] == SIZE_MAX) last[i] = at[i];
        cnt[last[i] + 1]++;
    }
    for (t = 0; t <= end; t++) cnt[t + 1] += cnt[t];
    for (i = 0; i < n; i++)
        if (at[i] != SIZE_MAX) byend[cnt[last[i]]++] = i;
    for (t = end + 1; t > 0; t--) cnt[t] = cnt[t - 1];
    cnt[0] = 0;
    for (t = 0; t < end; t++) {
        if (ord[t] != SIZE_MAX) p->tnum[ord[t]] = nfree ? (int)freev[--nfree] : (int)nslots++;
        for (k = cnt[t]; k < cnt[t + 1]; k++) freev[nfree++] = (size_t)p->tnum[byend[k]];
    }
    sd_ctx_dealloc(g->ctx, at, sz);
    return nslots;
}
