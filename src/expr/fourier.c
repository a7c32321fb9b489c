/*
 * src/expr/fourier.c -- step 1 of the compact printing form (compact.c):
 * the terms of the normal form that differ only in their sines and
 * cosines, as Fourier terms (sums and multiples of the angles) where the
 * chosen rule says so.
 */
#include "expr/poly.h"

/* A Fourier term coef * cos/sin(sum k[i] * angle_i) over the angles of one
 * group; canonical sign: the first nonzero k is positive. */
typedef struct fterm {
    cf c;
    int issin;
    int32_t *k;
} fterm;

typedef struct fset {
    fterm *t;
    size_t n, cap;
    size_t na; /* angles */
    int32_t *pool;
    size_t npool, cpool;
    size_t *slot;  /* hash index of t: entry i + 1, 0 = empty; nslot a power of 2 */
    size_t nslot;
} fset;

/* Hash of (issin, sign * k): the key of a Fourier term. */
static size_t fkey_hash(int issin, int32_t sign, const int32_t *k, size_t na)
{
    uint64_t h = 1469598103934665603u ^ (uint64_t)issin;
    size_t j;
    for (j = 0; j < na; j++) h = (h ^ (uint32_t)(sign * k[j])) * 1099511628211u;
    return (size_t)(h ^ (h >> 29));
}

/* Rebuilds the hash index for at least `need` terms. */
static int fset_reindex(st *s, fset *fs, size_t need)
{
    size_t ns = 16, i;
    while (ns < 2 * need) ns *= 2;
    if (ns > fs->nslot) {
        size_t *ns_slot = sd_ctx_alloc(s->ctx, ns * sizeof(size_t));
        if (!ns_slot) return 0;
        sd_ctx_dealloc(s->ctx, fs->slot, fs->nslot * sizeof(size_t));
        fs->slot = ns_slot;
        fs->nslot = ns;
    }
    memset(fs->slot, 0, fs->nslot * sizeof(size_t));
    for (i = 0; i < fs->n; i++) {
        size_t h = fkey_hash(fs->t[i].issin, 1, fs->t[i].k, fs->na) & (fs->nslot - 1);
        while (fs->slot[h]) h = (h + 1) & (fs->nslot - 1);
        fs->slot[h] = i + 1;
    }
    return 1;
}

static int fset_add(st *s, fset *fs, cf c, int issin, const int32_t *k)
{
    size_t i, j, h, first = fs->na;
    int32_t sign = 1;
    if (cf_is_zero(c)) return 1;
    if (!st_work(s)) return 0; /* as in sd__poly_insert */
    for (j = 0; j < fs->na; j++)
        if (k[j]) {
            first = j;
            break;
        }
    if (first == fs->na && issin) return 1; /* sin(0) */
    if (first < fs->na && k[first] < 0) {
        sign = -1;
        if (issin) c = cf_neg(c); /* sin(-u) = -sin(u); cos(-u) = cos(u) */
    }
    /* terms are merged through the hash index: a linear scan made the
     * recombination of a 7-joint arm's entries quadratic */
    if (fs->nslot < 2 * (fs->n + 1) && !fset_reindex(s, fs, fs->n + 1)) return 0;
    h = fkey_hash(issin, sign, k, fs->na) & (fs->nslot - 1);
    while (fs->slot[h]) {
        fterm *t = &fs->t[fs->slot[h] - 1];
        if (t->issin == issin) {
            for (j = 0; j < fs->na; j++)
                if (t->k[j] != sign * k[j]) break;
            if (j == fs->na) {
                t->c = cf_add(t->c, c);
                return 1;
            }
        }
        h = (h + 1) & (fs->nslot - 1);
    }
    GROW(s, fs->t, fs->cap, fs->n + 1);
    if (fs->npool + fs->na + 1 > fs->cpool) {
        int32_t *old = fs->pool;
        GROW(s, fs->pool, fs->cpool, fs->npool + fs->na + 1);
        if (fs->pool != old) {
            /* pool moved: re-point the existing vectors */
            size_t off = 0;
            for (i = 0; i < fs->n; i++) {
                fs->t[i].k = fs->pool + off;
                off += fs->na;
            }
        }
    }
    fs->t[fs->n].c = c;
    fs->t[fs->n].issin = issin;
    fs->t[fs->n].k = fs->pool + fs->npool;
    for (j = 0; j < fs->na; j++) fs->t[fs->n].k[j] = sign * k[j];
    fs->npool += fs->na;
    fs->slot[h] = fs->n + 1;
    fs->n++;
    return 1;
}

/* Empties fs (keeping its memory) for terms over na angles. */
static void fset_reset(fset *fs, size_t na)
{
    fs->n = fs->npool = 0;
    fs->na = na;
    if (fs->nslot) memset(fs->slot, 0, fs->nslot * sizeof(size_t));
}

static void fset_free(st *s, fset *fs)
{
    sd_ctx_dealloc(s->ctx, fs->t, fs->cap * sizeof(fterm));
    sd_ctx_dealloc(s->ctx, fs->pool, fs->cpool * sizeof(int32_t));
    sd_ctx_dealloc(s->ctx, fs->slot, fs->nslot * sizeof(size_t));
    memset(fs, 0, sizeof(*fs));
}

/* out = in * cos/sin(angle j) by product-to-sum */
static int fset_mul_trig(st *s, const fset *in, fset *out, size_t j, int bysin, int32_t *tmpk)
{
    size_t i, a;
    cf half = cf_make(1, 2);
    fset_reset(out, in->na);
    for (i = 0; i < in->n; i++) {
        const fterm *t = &in->t[i];
        int32_t *kp = tmpk, *km = tmpk + in->na;
        cf c = cf_mul(t->c, half);
        for (a = 0; a < in->na; a++) kp[a] = km[a] = t->k[a];
        kp[j] += 1;
        km[j] -= 1;
        if (!bysin) {
            /* cos u cos v = (cos(u+v) + cos(u-v))/2; sin u cos v = (sin(u+v) + sin(u-v))/2 */
            if (!fset_add(s, out, c, t->issin, kp) || !fset_add(s, out, c, t->issin, km)) return 0;
        } else if (t->issin) {
            /* sin u sin v = (cos(u-v) - cos(u+v))/2 */
            if (!fset_add(s, out, c, 0, km) || !fset_add(s, out, cf_neg(c), 0, kp)) return 0;
        } else {
            /* cos u sin v = (sin(u+v) - sin(u-v))/2 */
            if (!fset_add(s, out, c, 1, kp) || !fset_add(s, out, cf_neg(c), 1, km)) return 0;
        }
    }
    return 1;
}

static size_t fset_live(const fset *fs)
{
    size_t i, n = 0;
    for (i = 0; i < fs->n; i++)
        if (!cf_is_zero(fs->t[i].c)) n++;
    return n;
}

static int term_is_trigfac(const st *s, const fac *f)
{
    int k = s->atoms[f->atom].kind;
    return (k == A_SIN || k == A_COS) && f->ed == 1 && f->en > 0;
}

/* A group: terms of P (indices) sharing the same non-trig factors. Returns the
 * node of the group in whichever form has fewer terms. */
/* The sin atoms of the angles of the group's trig factors into *angs;
 * how many, or -1 on failure. */
static long group_angles(st *s, const poly *P, const size_t *ix, size_t n, uint32_t **angs, size_t *cang)
{
    size_t i, j, na = 0;
    for (i = 0; i < n; i++) {
        const term *t = &P->t[ix[i]];
        for (j = 0; j < t->len; j++) {
            const fac *f = P->f + t->off + j;
            uint32_t sa;
            size_t a;
            if (!term_is_trigfac(s, f)) continue;
            sa = s->atoms[f->atom].kind == A_SIN ? f->atom : s->atoms[f->atom].partner;
            for (a = 0; a < na; a++)
                if ((*angs)[a] == sa) break;
            if (a == na) {
                void *q = st_grow(s, *angs, cang, na + 1, sizeof(uint32_t));
                if (!q) return -1;
                *angs = q;
                (*angs)[na++] = sa;
            }
        }
    }
    return (long)na;
}

/* The Fourier form of the group into F: sum over its terms of the
 * coefficient times the product of its trig factors.  A and B are scratch
 * sets, zk and tmpk scratch multiples; 0 on failure. */
static int group_fourier(st *s, const poly *P, const size_t *ix, size_t n, const uint32_t *angs, size_t na,
                         fset *F, fset *A, fset *B, int32_t *zk, int32_t *tmpk)
{
    size_t i, j;
    int ok = 1;
    memset(zk, 0, (na + 1) * sizeof(int32_t));
    for (i = 0; i < n && ok; i++) {
        const term *t = &P->t[ix[i]];
        fset *cur = A, *oth = B, *sw;
        fset_reset(A, na);
        if (!fset_add(s, A, t->c, 0, zk)) return 0;
        for (j = 0; j < t->len && ok; j++) {
            const fac *f = P->f + t->off + j;
            uint32_t sa;
            size_t a;
            int32_t e;
            if (!term_is_trigfac(s, f)) continue;
            sa = s->atoms[f->atom].kind == A_SIN ? f->atom : s->atoms[f->atom].partner;
            for (a = 0; a < na; a++)
                if (angs[a] == sa) break;
            for (e = 0; e < f->en && ok; e++) {
                ok = fset_mul_trig(s, cur, oth, a, s->atoms[f->atom].kind == A_SIN, tmpk);
                sw = cur;
                cur = oth;
                oth = sw;
            }
        }
        for (j = 0; j < cur->n && ok; j++) ok = fset_add(s, F, cur->t[j].c, cur->t[j].issin, cur->t[j].k);
    }
    return ok;
}

/* The node of the Fourier form F times the group's non-trig factors (the
 * same in every term, taken from t0), or NULL. */
static sd_expr *fourier_node(st *s, const poly *P, const term *t0, const fset *F, const uint32_t *angs,
                             size_t na)
{
    sd_expr *restn, **terms, *r = NULL;
    size_t nr = 0, cterms = 0, nterms = 0, i, j;
    int ok;
    GROWN(s, s->tmp1, s->ctmp1, t0->len + 1);
    for (j = 0; j < t0->len; j++)
        if (!term_is_trigfac(s, P->f + t0->off + j)) s->tmp1[nr++] = P->f[t0->off + j];
    restn = sd__mono_node(s, cf_int(1), s->tmp1, nr);
    terms = st_grow(s, NULL, &cterms, F->n + 1, sizeof(*terms));
    ok = terms && restn;
    for (i = 0; i < F->n && ok; i++) {
        sd_expr *ang, **v = NULL, *tr;
        size_t cv = 0, a, nv = 0;
        if (cf_is_zero(F->t[i].c)) continue;
        v = st_grow(s, NULL, &cv, na + 1, sizeof(*v));
        if (!v) {
            ok = 0;
            break;
        }
        for (a = 0; a < na; a++)
            if (F->t[i].k[a])
                v[nv++] = sd_expr_scale(s->ctx, sd_expr_int(s->ctx, F->t[i].k[a]),
                                        s->atoms[angs[a]].node->u.v.a[0]);
        ang = sd_expr_add_n(s->ctx, nv, v);
        sd_ctx_dealloc(s->ctx, v, cv * sizeof(*v));
        tr = F->t[i].issin ? sd_expr_sin(s->ctx, ang) : sd_expr_cos(s->ctx, ang);
        terms[nterms++] = sd_expr_mul(s->ctx, sd__cf_node(s, F->t[i].c), tr);
    }
    if (ok) r = sd_expr_mul(s->ctx, restn, sd_expr_add_n(s->ctx, nterms, terms));
    sd_ctx_dealloc(s->ctx, terms, cterms * sizeof(*terms));
    return r;
}

/* Whether a term of the group is a product of sines and cosines of one
 * angle (of degree 2 or more in it). */
static int group_has_product(const st *s, const poly *P, const size_t *ix, size_t n, const uint32_t *angs,
                             size_t na)
{
    size_t i, j, a;
    for (i = 0; i < n; i++) {
        const term *t = &P->t[ix[i]];
        for (a = 0; a < na; a++) {
            int32_t deg = 0;
            for (j = 0; j < t->len; j++) {
                const fac *f = P->f + t->off + j;
                if (!term_is_trigfac(s, f)) continue;
                if ((s->atoms[f->atom].kind == A_SIN ? f->atom : s->atoms[f->atom].partner) == angs[a])
                    deg += f->en;
            }
            if (deg >= 2) return 1;
        }
    }
    return 0;
}

/* Whether the Fourier form F has a multiple of an angle. */
static int fset_has_multiple(const fset *F)
{
    size_t i, a;
    for (i = 0; i < F->n; i++)
        for (a = 0; a < F->na && !cf_is_zero(F->t[i].c); a++)
            if (F->t[i].k[a] > 1 || F->t[i].k[a] < -1) return 1;
    return 0;
}

/* A group of terms that differ only in their trig factors, in the form
 * that `how` chooses.  *prod / *mult (when not NULL) are set where the
 * result has a product of one angle / a multiple of an angle. */
static sd_expr *group_node(st *s, const poly *P, const size_t *ix, size_t n, int how, int *prod, int *mult)
{
    size_t i, cang = 0, czk = 0, ctk = 0, cterms = 0;
    uint32_t *angs = NULL; /* sin atom of each angle */
    fset A, B;
    int32_t *zk = NULL, *tmpk = NULL;
    sd_expr *r = NULL, **terms;
    long na;
    int hasprod = 0;
    memset(&A, 0, sizeof A);
    memset(&B, 0, sizeof B);
    na = group_angles(s, P, ix, n, &angs, &cang);
    if (na > 0) hasprod = group_has_product(s, P, ix, n, angs, (size_t)na);
    if (na > 0 && (n > 1 || (how == TRIG_MULTIPLES && hasprod)) && n <= 2000) {
        zk = st_grow(s, NULL, &czk, (size_t)na + 1, sizeof(int32_t));
        tmpk = st_grow(s, NULL, &ctk, 2 * (size_t)na + 2, sizeof(int32_t));
        if (zk && tmpk) {
            fset F;
            memset(&F, 0, sizeof F);
            F.na = (size_t)na;
            if (group_fourier(s, P, ix, n, angs, (size_t)na, &F, &A, &B, zk, tmpk)) {
                int multiple = fset_has_multiple(&F), fewer = fset_live(&F) < n;
                int take = how == TRIG_SHORTER    ? fewer
                           : how == TRIG_PRODUCTS ? fewer && !multiple
                                                  : fewer || hasprod;
                if (take) {
                    r = fourier_node(s, P, &P->t[ix[0]], &F, angs, (size_t)na);
                    if (mult && multiple) *mult = 1;
                }
            }
            fset_free(s, &F);
        }
    }
    fset_free(s, &A);
    fset_free(s, &B);
    sd_ctx_dealloc(s->ctx, angs, cang * sizeof(uint32_t));
    sd_ctx_dealloc(s->ctx, zk, czk * sizeof(int32_t));
    sd_ctx_dealloc(s->ctx, tmpk, ctk * sizeof(int32_t));
    if (r || s->failed) return r;
    if (prod && hasprod) *prod = 1;
    /* keep the normal form of the group */
    terms = st_grow(s, NULL, &cterms, n + 1, sizeof(*terms));
    if (!terms) return NULL;
    for (i = 0; i < n; i++) {
        const term *t = &P->t[ix[i]];
        terms[i] = sd__mono_node(s, t->c, P->f + t->off, t->len);
    }
    r = sd_expr_add_n(s->ctx, n, terms);
    sd_ctx_dealloc(s->ctx, terms, cterms * sizeof(*terms));
    return r;
}

long sd__group_terms(st *s, const poly *p, sd__keyfn keyf, void *ud, size_t *grp)
{
    poly *keys = sd__poly_new(s);
    size_t i;
    if (!keys) return -1;
    for (i = 0; i < p->nt; i++) {
        size_t len = keyf(s, p, i, ud), before = keys->nt;
        uint32_t h = sd__mono_hash(s->tmp4, len);
        /* insert with a coefficient 1; a key met before is found */
        if (!sd__poly_insert(s, keys, cf_int(1), s->tmp4, len)) return -1;
        if (keys->nt > before) {
            grp[i] = before;
            continue;
        }
        grp[i] = (size_t)sd__poly_find(keys, s->tmp4, len, h, NULL);
    }
    return (long)keys->nt;
}

static size_t key_nontrig(st *s, const poly *p, size_t i, void *ud)
{
    const term *t = &p->t[i];
    size_t j, n = 0;
    (void)ud;
    if (s->ctmp4 < t->len + 1) {
        void *q = st_grow(s, s->tmp4, &s->ctmp4, t->len + 1, sizeof(fac));
        if (!q) return 0;
        s->tmp4 = q;
    }
    for (j = 0; j < t->len; j++)
        if (!term_is_trigfac(s, p->f + t->off + j)) s->tmp4[n++] = p->f[t->off + j];
    return n;
}

/* Step 1 of the compact form (poly.h). */
sd_expr *sd__trig_recombine(st *s, const poly *P, int how, int *mixed)
{
    int prod = 0, mult = 0;
    size_t *grp, *ix, i, g, k;
    long ng;
    sd_expr **parts, *r = NULL;
    if (P->nt == 0) return s->ctx->zero;
    grp = sd_ctx_alloc(s->ctx, P->nt * sizeof(size_t));
    ix = sd_ctx_alloc(s->ctx, P->nt * sizeof(size_t));
    parts = sd_ctx_alloc(s->ctx, P->nt * sizeof(*parts));
    if (!grp || !ix || !parts) {
        s->failed = 1;
        goto done;
    }
    ng = sd__group_terms(s, P, key_nontrig, NULL, grp);
    if (ng < 0) goto done;
    for (g = 0; g < (size_t)ng; g++) {
        k = 0;
        for (i = 0; i < P->nt; i++)
            if (grp[i] == g) ix[k++] = i;
        parts[g] = group_node(s, P, ix, k, how, &prod, &mult);
        if (!parts[g]) {
            if (!s->abandoned) s->failed = 1;
            goto done;
        }
    }
    r = sd_expr_add_n(s->ctx, (size_t)ng, parts);
    if (mixed) *mixed = prod && mult;
done:
    sd_ctx_dealloc(s->ctx, grp, P->nt * sizeof(size_t));
    sd_ctx_dealloc(s->ctx, ix, P->nt * sizeof(size_t));
    sd_ctx_dealloc(s->ctx, parts, P->nt * sizeof(*parts));
    return r;
}
