/*
 * src/expr/poly.c -- polynomials: building, multiplying, the atom table,
 * and polys back into hash-consed nodes (poly.h).
 */
#include "expr/poly.h"

/* ------------------------------------------------------------------------ */
/* Polynomials                                                               */

struct st_chunk {
    struct st_chunk *next, *prev;
    size_t size;
};

#define CHUNK_HDR ((sizeof(struct st_chunk) + 15) & ~(size_t)15)
/* a power of two, as the context's pool sizes its big blocks */
#define CHUNK_FIRST ((size_t)4096)
#define CHUNK_MAX ((size_t)256 * 1024)
/* An array of this many bytes or more is a chunk of its own, freed when
 * the array grows again or is dropped (its size says which it is): left in
 * the chunks, the old copies of grown arrays held 74 MB more at the peak of
 * the 32-joint tree (humanoid32.urdf, 100 MB before); from 2 KB on as
 * chunks of their own 38 MB more, from 512 bytes on 3 MB, from 256 bytes
 * on 10 MB (malloc's fragments) and more instructions. */
#define OWN_MIN ((size_t)512)

static void chunk_link(st *s, struct st_chunk *c)
{
    c->prev = NULL;
    c->next = s->chunks;
    if (s->chunks) s->chunks->prev = c;
    s->chunks = c;
}

/* size bytes (16-aligned) that live until sd__poly_mem_free, or for a big
 * array until poly_drop. */
static void *poly_mem(st *s, size_t size)
{
    struct st_chunk *c;
    size_t csize;
    int own;
    void *p;
    own = size >= OWN_MIN;
    size = (size + 15) & ~(size_t)15;
    if (!own && size <= (size_t)(s->mend - s->mcur)) {
        p = s->mcur;
        s->mcur += size;
        return p;
    }
    if (!s->mnext) s->mnext = CHUNK_FIRST;
#ifdef SD_ASAN
    own = 1; /* every block a chunk of its own */
#endif
    if (own && size > (size_t)-1 - CHUNK_HDR) {
        sd__fail(s->ctx, SD_ENOMEM, NULL);
        s->failed = 1;
        return NULL;
    }
    csize = own ? size + CHUNK_HDR : s->mnext;
    c = sd_ctx_alloc(s->ctx, csize);
    if (!c) {
        s->failed = 1;
        return NULL;
    }
    c->size = csize;
    chunk_link(s, c);
    p = (char *)c + CHUNK_HDR;
    if (!own) {
        s->mcur = (char *)p + size;
        s->mend = (char *)c + csize;
        if (s->mnext < CHUNK_MAX) s->mnext *= 2;
    }
    return p;
}

/* An array of bytes bytes from poly_mem is no longer used: a big one's
 * chunk is freed. */
static void poly_drop(st *s, void *arr, size_t bytes)
{
    struct st_chunk *c;
    if (!arr || bytes < OWN_MIN) return;
    c = (struct st_chunk *)(void *)((char *)arr - CHUNK_HDR);
    if (c->prev) c->prev->next = c->next;
    else s->chunks = c->next;
    if (c->next) c->next->prev = c->prev;
    sd_ctx_dealloc(s->ctx, c, c->size);
}

/* p's array *arr of *cap elements of elem bytes, n in use, with room for
 * need: 1, or 0 on failure. */
static int poly_regrow(st *s, void **arr, size_t *cap, size_t n, size_t need, size_t elem)
{
    size_t nc = *cap ? *cap : 4;
    void *q;
    while (nc < need) nc *= 2;
    if (nc > (size_t)-1 / elem) {
        sd__fail(s->ctx, SD_ENOMEM, NULL);
        s->failed = 1;
        return 0;
    }
    q = poly_mem(s, nc * elem);
    if (!q) return 0;
    if (n) memcpy(q, *arr, n * elem);
    poly_drop(s, *arr, *cap * elem);
    *arr = q;
    *cap = nc;
    return 1;
}

/* Inline: every term insertion asks. */
static inline int poly_grow(st *s, void **arr, size_t *cap, size_t n, size_t need, size_t elem)
{
    return need <= *cap || poly_regrow(s, arr, cap, n, need, elem);
}

void sd__poly_mem_free(st *s)
{
    struct st_chunk *c = s->chunks, *next;
    for (; c; c = next) {
        next = c->next;
        sd_ctx_dealloc(s->ctx, c, c->size);
    }
    s->chunks = NULL;
    s->mcur = s->mend = NULL;
}

#define POLY_HEAD ((sizeof(poly) + 15) & ~(size_t)15)
#define POLY_T0 2
#define POLY_F0 4

poly *sd__poly_new(st *s)
{
    poly *p;
    if (!st_ok(s)) return NULL;
    if (!st_work(s)) return NULL;
    /* with room for the one or two terms most polys have, in one piece */
    p = poly_mem(s, POLY_HEAD + POLY_T0 * sizeof(term) + POLY_F0 * sizeof(fac));
    if (!p) return NULL;
    memset(p, 0, sizeof(*p));
    p->t = (term *)((char *)p + POLY_HEAD);
    p->ct = POLY_T0;
    p->f = (fac *)(p->t + POLY_T0);
    p->cfac = POLY_F0;
    return p;
}

uint32_t sd__mono_hash(const fac *f, size_t n)
{
    uint32_t h = 2166136261u;
    size_t i;
    for (i = 0; i < n; i++) {
        h = (h ^ f[i].atom) * 16777619u;
        h = (h ^ (uint32_t)f[i].en) * 16777619u;
        h = (h ^ (uint32_t)f[i].ed) * 16777619u;
    }
    return h ^ (h >> 15);
}

static int poly_rehash(st *s, poly *p, size_t ncap)
{
    uint32_t *ni = poly_mem(s, ncap * sizeof(uint32_t));
    size_t i;
    if (!ni) return 0;
    memset(ni, 0, ncap * sizeof(uint32_t));
    for (i = 0; i < p->nt; i++) {
        size_t j = p->t[i].h & (ncap - 1);
        while (ni[j]) j = (j + 1) & (ncap - 1);
        ni[j] = (uint32_t)(i + 1);
    }
    poly_drop(s, p->idx, p->icap * sizeof(uint32_t));
    p->idx = ni;
    p->icap = ncap;
    return 1;
}

/* Adds c * monomial (already sorted, merged, reduced; h its mono_hash) to p. */
/* Up to this many terms a poly is searched term by term, without a hash
 * index: most polys of a normal form have one or two terms, and an index of
 * their own cost more than it saved. */
#define POLY_SCAN_MAX 8

long sd__poly_find(const poly *p, const fac *f, size_t n, uint32_t h, size_t *slot)
{
    size_t j;
    const term *t;
    if (!p->idx) {
        for (j = 0; j < p->nt; j++) {
            t = &p->t[j];
            if (t->h == h && t->len == n && (n == 0 || memcmp(p->f + t->off, f, n * sizeof(fac)) == 0))
                return (long)j;
        }
        return -1;
    }
    for (j = h & (p->icap - 1); p->idx[j]; j = (j + 1) & (p->icap - 1)) {
        t = &p->t[p->idx[j] - 1];
        if (t->h == h && t->len == n && (n == 0 || memcmp(p->f + t->off, f, n * sizeof(fac)) == 0))
            return (long)p->idx[j] - 1;
    }
    if (slot) *slot = j;
    return -1;
}

/* The term c f[0..n) as p's last (p holds no such monomial); 0 on out of
 * memory. */
static inline int poly_push(st *s, poly *p, cf c, const fac *f, size_t n, uint32_t h)
{
    term *t;
    if (!poly_grow(s, (void **)&p->t, &p->ct, p->nt, p->nt + 1, sizeof(term))) return 0;
    /* At least one slot even for a constant term: a poly with terms then
     * always has f != NULL, so p->f + t->off is never arithmetic on NULL
     * (UB, reported by clang -fsanitize=pointer-overflow). */
    if (!poly_grow(s, (void **)&p->f, &p->cfac, p->nf, p->nf + n ? p->nf + n : 1, sizeof(fac)))
        return 0;
    if (n) memcpy(p->f + p->nf, f, n * sizeof(fac));
    t = &p->t[p->nt];
    t->c = c;
    t->off = p->nf;
    t->len = (uint32_t)n;
    t->h = h;
    p->nf += n;
    p->nt++;
    p->nlive++;
    return 1;
}

/* 0 (the normal form abandoned) once p has more live terms than the bound */
static inline int within_bound(st *s, const poly *p)
{
    if (s->max_terms && p->nlive > s->max_terms) {
        s->abandoned = 1;
        s->swelled = 1;
        return 0;
    }
    return 1;
}

static int poly_insert_h(st *s, poly *p, cf c, const fac *f, size_t n, uint32_t h)
{
    size_t j = 0;
    long k;
    term *t;
    if (cf_is_zero(c)) return 1;
    if (!st_ok(s)) return 0;
    /* Every polynomial operation goes through here, so counting insertions
     * bounds the time of a normal form whatever the number of terms its
     * intermediate results keep (cancelling products stay small). */
    if (!st_work(s)) return 0;
    if (p->nt >= POLY_SCAN_MAX && p->icap < 2 * (p->nt + 1) + 8) {
        size_t ncap = p->icap ? p->icap * 2 : 4 * POLY_SCAN_MAX;
        while (ncap < 2 * (p->nt + 1) + 8) ncap *= 2;
        if (!poly_rehash(s, p, ncap)) return 0;
    }
    k = sd__poly_find(p, f, n, h, &j);
    if (k >= 0) {
        int wasz;
        t = &p->t[k];
        wasz = cf_is_zero(t->c);
        t->c = cf_add(t->c, c);
        if (cf_is_zero(t->c)) {
            if (!wasz) p->nlive--;
        } else if (wasz) {
            p->nlive++;
        }
        return within_bound(s, p);
    }
    if (!poly_push(s, p, c, f, n, h)) return 0;
    if (p->idx) p->idx[j] = (uint32_t)p->nt;
    return within_bound(s, p);
}

int sd__poly_insert(st *s, poly *p, cf c, const fac *f, size_t n)
{
    p->raw = 1;
    return poly_insert_h(s, p, c, f, n, sd__mono_hash(f, n));
}

static int exp_add(st *s, int32_t an, int32_t ad, int32_t bn, int32_t bd, int32_t *rn, int32_t *rd)
{
    int64_t n, d, g;
    if (ad == 1 && bd == 1) {
        /* integer exponents (most): the gcd below is 1 */
        n = (int64_t)an + bn;
        d = 1;
        g = 1;
    } else {
        n = (int64_t)an * bd + (int64_t)bn * ad;
        d = (int64_t)ad * bd;
        g = sd__gcd64(n, d);
    }
    if (g > 1) {
        n /= g;
        d /= g;
    }
    if (n == 0) d = 1;
    if (n > INT32_MAX || n < -INT32_MAX || d > INT32_MAX) {
        sd__fail(s->ctx, SD_EOVERFLOW, "normal form: exponent overflow");
        s->failed = 1;
        return 0;
    }
    *rn = (int32_t)n;
    *rd = (int32_t)d;
    return 1;
}

/* out = a * b (monomials); returns the length or -1.  out must hold la+lb. */
long sd__mono_mul(st *s, const fac *a, size_t la, const fac *b, size_t lb, fac *out)
{
    size_t i = 0, j = 0, k = 0;
    while (i < la || j < lb) {
        if (j >= lb || (i < la && a[i].atom < b[j].atom)) {
            out[k++] = a[i++];
        } else if (i >= la || b[j].atom < a[i].atom) {
            out[k++] = b[j++];
        } else {
            int32_t n, d;
            if (!exp_add(s, a[i].en, a[i].ed, b[j].en, b[j].ed, &n, &d)) return -1;
            if (n != 0) {
                out[k].atom = a[i].atom;
                out[k].en = n;
                out[k].ed = d;
                k++;
            }
            i++;
            j++;
        }
    }
    return (long)k;
}

static int64_t floordiv(int64_t a, int64_t b)
{
    int64_t q = a / b;
    if ((a % b != 0) && ((a < 0) != (b < 0))) q--;
    return q;
}

/* 1 if a number atom of f has an exponent outside [0, 1): insert_folded. */
static inline int fac_numfold(const st *s, const fac *f)
{
    return s->atoms[f->atom].kind == A_NUM && (f->en >= f->ed || f->en < 0);
}

static int insert_folded(st *s, poly *p, cf c, const fac *f, size_t n);

/* Folds integer parts of the exponents of number atoms into c, then inserts. */
static int insert_numfold(st *s, poly *p, cf c, const fac *f, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (fac_numfold(s, &f[i])) return insert_folded(s, p, c, f, n);
    return poly_insert_h(s, p, c, f, n, sd__mono_hash(f, n));
}

static int insert_folded(st *s, poly *p, cf c, const fac *f, size_t n)
{
    size_t i, k = 0;
    GROW(s, s->tmp3, s->ctmp3, n + 1);
    for (i = 0; i < n; i++) {
        fac g = f[i];
        if (fac_numfold(s, &g)) {
            int64_t q = floordiv(g.en, g.ed);
            sd_expr *b = s->atoms[g.atom].node;
            cf bc = cf_make(b->u.q.num, b->u.q.den);
            c = cf_mul(c, cf_powi(bc, q));
            g.en = (int32_t)(g.en - q * g.ed);
            if (g.en == 0) continue;
        }
        s->tmp3[k++] = g;
    }
    return poly_insert_h(s, p, c, s->tmp3, k, sd__mono_hash(s->tmp3, k));
}

static int64_t binom(int64_t m, int64_t j, int *ovf)
{
    int64_t r = 1, i;
    for (i = 1; i <= j; i++) {
        int64_t t;
        if (sd__mul_ovf(r, m - j + i, &t)) {
            *ovf = 1;
            return 0;
        }
        r = t / i;
    }
    return r;
}

/* Adds c * monomial to p, rewriting sin(A)^k (k >= 2 integer) with
 * sin^2 = 1 - cos^2 in normal mode. */
int sd__add_term(st *s, poly *p, cf c, const fac *f, size_t n)
{
    size_t i, nr = 0;
    enum { MAXR = 64 };
    uint32_t rs[MAXR];
    int64_t rm[MAXR], rj[MAXR];
    int fold = 0;
    if (cf_is_zero(c)) return 1;
    /* one scan for both rewritings (insert_numfold's own, done here) */
    for (i = 0; i < n; i++) {
        if (s->mode == MODE_NORMAL && nr < MAXR && s->atoms[f[i].atom].kind == A_SIN && f[i].ed == 1 &&
            f[i].en >= 2)
            rs[nr++] = (uint32_t)i;
        fold |= fac_numfold(s, &f[i]);
    }
    if (nr == 0) return fold ? insert_folded(s, p, c, f, n) : poly_insert_h(s, p, c, f, n, sd__mono_hash(f, n));
    /* Odometer over j_i = 0..m_i: term sin^r * cos^(2 j_i) * C(m_i, j_i) (-1)^j_i. */
    for (i = 0; i < nr; i++) {
        rm[i] = f[rs[i]].en / 2;
        rj[i] = 0;
    }
    GROW(s, s->tmp2, s->ctmp2, 2 * nr);
    GROW(s, s->tmp4, s->ctmp4, n + 2 * nr);
    for (;;) {
        cf cc = c;
        size_t nd = 0, a, b;
        long len;
        for (i = 0; i < nr; i++) {
            const fac *sf = &f[rs[i]];
            int ovf = 0;
            int64_t bc = binom(rm[i], rj[i], &ovf);
            cf k = ovf ? cf_realv(exp(lgamma((double)rm[i] + 1) - lgamma((double)rj[i] + 1) -
                                      lgamma((double)(rm[i] - rj[i]) + 1)))
                       : cf_int(bc);
            if (rj[i] & 1) k = cf_neg(k);
            cc = cf_mul(cc, k);
            /* delta: sin exponent -> en % 2, cos exponent += 2 j */
            s->tmp2[nd].atom = sf->atom;
            s->tmp2[nd].en = (int32_t)(-(rm[i] * 2));
            s->tmp2[nd].ed = 1;
            nd++;
            if (rj[i]) {
                s->tmp2[nd].atom = s->atoms[sf->atom].partner;
                s->tmp2[nd].en = (int32_t)(2 * rj[i]);
                s->tmp2[nd].ed = 1;
                nd++;
            }
        }
        /* sort the (few) delta entries by atom */
        for (a = 1; a < nd; a++) {
            fac x = s->tmp2[a];
            b = a;
            while (b > 0 && s->tmp2[b - 1].atom > x.atom) {
                s->tmp2[b] = s->tmp2[b - 1];
                b--;
            }
            s->tmp2[b] = x;
        }
        len = sd__mono_mul(s, f, n, s->tmp2, nd, s->tmp4);
        if (len < 0) return 0;
        if (!insert_numfold(s, p, cc, s->tmp4, (size_t)len)) return 0;
        for (i = 0; i < nr; i++) {
            if (++rj[i] <= rm[i]) break;
            rj[i] = 0;
        }
        if (i == nr) break;
    }
    return 1;
}

/* Drops zero terms and the hash index: the poly becomes read-only. */
void sd__poly_finish(st *s, poly *p)
{
    size_t i, k = 0, nf = 0;
    poly_drop(s, p->idx, p->icap * sizeof(uint32_t));
    if (p->nlive == p->nt) {
        /* no zero term: the terms' factors are in place already (each term
         * is appended behind the ones before it) */
        p->idx = NULL;
        p->icap = 0;
        return;
    }
    for (i = 0; i < p->nt; i++) {
        term t = p->t[i];
        if (cf_is_zero(t.c)) continue;
        if (t.len && t.off != nf) memmove(p->f + nf, p->f + t.off, t.len * sizeof(fac));
        t.off = nf;
        nf += t.len;
        p->t[k++] = t;
    }
    p->nt = k;
    p->nlive = k;
    p->nf = nf;
    p->idx = NULL;
    p->icap = 0;
}

poly *sd__poly_const(st *s, cf c)
{
    poly *p = sd__poly_new(s);
    if (!p) return NULL;
    if (!sd__add_term(s, p, c, NULL, 0)) return NULL;
    sd__poly_finish(s, p);
    return p;
}

poly *sd__poly_mono(st *s, cf c, uint32_t a, int32_t en, int32_t ed)
{
    poly *p = sd__poly_new(s);
    fac f;
    if (!p) return NULL;
    f.atom = a;
    f.en = en;
    f.ed = ed;
    if (!sd__add_term(s, p, c, &f, 1)) return NULL;
    sd__poly_finish(s, p);
    return p;
}

/* dst += k * src (dst is being built) */
int sd__poly_addto(st *s, poly *dst, const poly *src, cf k)
{
    size_t i;
    for (i = 0; i < src->nt; i++) {
        const term *t = &src->t[i];
        /* the terms of a poly made by sd__add_term are reduced already and
         * keep their hash; scaling changes neither */
        if (!(src->raw ? sd__add_term(s, dst, cf_mul(k, t->c), src->f + t->off, t->len)
                       : poly_insert_h(s, dst, cf_mul(k, t->c), src->f + t->off, t->len, t->h)))
            return 0;
    }
    return 1;
}

/* poly_insert_h of a monomial that p does not hold, p having no hash
 * index: the same term, checks and charges without the search. */
static int poly_append_h(st *s, poly *p, cf c, const fac *f, size_t n, uint32_t h)
{
    if (cf_is_zero(c)) return 1;
    if (!st_ok(s) || !st_work(s)) return 0;
    return poly_push(s, p, c, f, n, h) && within_bound(s, p);
}

/* 1 if sd__add_term would rewrite the monomial f[0..n) (a sine to a power
 * of 2 or more, a whole power of a number). */
static int needs_reduction(const st *s, const fac *f, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if ((s->mode == MODE_NORMAL && s->atoms[f[i].atom].kind == A_SIN && f[i].ed == 1 && f[i].en >= 2) ||
            fac_numfold(s, &f[i]))
            return 1;
    return 0;
}

/* dst += k * a * b.  Where one factor is one term, its products of the
 * other's distinct monomials are distinct (exponents add), so into an
 * empty dst each is a new term: appended without sd__add_term's search,
 * until one needs a reduction, which may meet an earlier term. */
static int poly_muladd(st *s, poly *dst, const poly *a, const poly *b, cf k)
{
    size_t i, j, maxa = 0, maxb = 0;
    int fresh = dst->nt == 0 && !dst->idx && (a->nt == 1 || b->nt == 1);
    for (i = 0; i < a->nt; i++)
        if (a->t[i].len > maxa) maxa = a->t[i].len;
    for (j = 0; j < b->nt; j++)
        if (b->t[j].len > maxb) maxb = b->t[j].len;
    GROW(s, s->tmp1, s->ctmp1, maxa + maxb + 1);
    for (i = 0; i < a->nt; i++) {
        const term *ta = &a->t[i];
        cf ka = cf_mul(k, ta->c);
        for (j = 0; j < b->nt; j++) {
            const term *tb = &b->t[j];
            long len = sd__mono_mul(s, a->f + ta->off, ta->len, b->f + tb->off, tb->len, s->tmp1);
            if (len < 0) return 0;
            if (fresh && !needs_reduction(s, s->tmp1, (size_t)len)) {
                if (!poly_append_h(s, dst, cf_mul(ka, tb->c), s->tmp1, (size_t)len,
                                   sd__mono_hash(s->tmp1, (size_t)len)))
                    return 0;
                continue;
            }
            fresh = 0;
            if (!sd__add_term(s, dst, cf_mul(ka, tb->c), s->tmp1, (size_t)len)) return 0;
        }
    }
    return 1;
}

poly *sd__poly_mul(st *s, const poly *a, const poly *b)
{
    poly *p;
    if (!a || !b) return NULL;
    p = sd__poly_new(s);
    if (!p) return NULL;
    if (!poly_muladd(s, p, a, b, cf_int(1))) return NULL;
    sd__poly_finish(s, p);
    return p;
}

/* p *= f where both have one term and their product needs none of
 * sd__add_term's reductions: the product's coefficient, monomial, hash and
 * work charges are those of sd__poly_mul, but p, a poly of the caller's own,
 * takes them in place.  Converting a normal form back into a poly multiplies
 * one factor at a time, and a new poly per factor was a third of the
 * conversion.  1 when done, 0 when not applicable (nothing changed), -1 on
 * failure or when the work is spent. */
int sd__poly_mul_mono(st *s, poly *p, const poly *f)
{
    const term *ta, *tb;
    long len, i;
    cf c;
    if (p->nt != 1 || f->nt != 1 || !st_ok(s)) return 0;
    ta = &p->t[0];
    tb = &f->t[0];
    {
        void *q = st_grow(s, s->tmp1, &s->ctmp1, ta->len + tb->len + 1, sizeof(fac));
        if (!q) return -1;
        s->tmp1 = q;
    }
    len = sd__mono_mul(s, p->f + ta->off, ta->len, f->f + tb->off, tb->len, s->tmp1);
    if (len < 0) return -1;
    for (i = 0; i < len; i++) {
        const fac *g = &s->tmp1[i];
        int kind = s->atoms[g->atom].kind;
        if (kind == A_NUM && (g->en >= g->ed || g->en < 0)) return 0;
        if (s->mode == MODE_NORMAL && kind == A_SIN && g->ed == 1 && g->en >= 2) return 0;
    }
    c = cf_mul(cf_mul(cf_int(1), ta->c), tb->c);
    if (!st_work(s)) return -1; /* sd__poly_new's */
    if (cf_is_zero(c)) {
        p->nt = p->nlive = p->nf = 0;
        return 1;
    }
    if (!st_work(s)) return -1; /* the insertion's */
    if (!poly_grow(s, (void **)&p->f, &p->cfac, 0, len ? (size_t)len : 1, sizeof(fac))) return -1;
    if (len) memcpy(p->f, s->tmp1, (size_t)len * sizeof(fac));
    p->t[0].c = c;
    p->t[0].off = 0;
    p->t[0].len = (uint32_t)len;
    p->t[0].h = sd__mono_hash(p->f, (size_t)len);
    p->nf = (size_t)len;
    p->nlive = 1;
    return 1;
}

/* a*b + k*c*d */
poly *sd__poly_mul2(st *s, const poly *a, const poly *b, cf k, const poly *c, const poly *d)
{
    poly *p;
    if (!a || !b || !c || !d) return NULL;
    p = sd__poly_new(s);
    if (!p) return NULL;
    if (!poly_muladd(s, p, a, b, cf_int(1)) || !poly_muladd(s, p, c, d, k)) return NULL;
    sd__poly_finish(s, p);
    return p;
}

/* ------------------------------------------------------------------------ */
/* Atoms                                                                     */

long sd__atom_get(st *s, sd_expr *node, int kind)
{
    void *v = sd__memo_get(&s->atom_memo, node, NULL);
    atom *a;
    if (v) return (long)((uintptr_t)v - 1);
    if (!st_ok(s)) return -1;
    if (s->natoms >= INT32_MAX) {
        s->failed = 1;
        sd__fail(s->ctx, SD_ENOMEM, "normal form: too many atoms");
        return -1;
    }
    {
        void *q = st_grow(s, s->atoms, &s->catoms, s->natoms + 1, sizeof(atom));
        if (!q) return -1;
        s->atoms = q;
    }
    a = &s->atoms[s->natoms];
    a->node = node;
    a->kind = kind;
    a->partner = 0;
    if (sd__memo_put(s->ctx, &s->atom_memo, node, NULL, (void *)(uintptr_t)(s->natoms + 1)) != 0) {
        s->failed = 1;
        return -1;
    }
    return (long)s->natoms++;
}

/* The sin atom of angle node A (its cos atom is the partner); -1 if the
 * builders fold sin(A) or cos(A) into something else (then the caller keeps
 * the function opaque), -2 on error. */
long sd__trig_pair(st *s, sd_expr *angle)
{
    void *v = sd__memo_get(&s->angle_memo, angle, NULL);
    sd_expr *sn, *cn;
    long is, ic;
    if (v) return (long)((uintptr_t)v - 1);
    sn = sd_expr_sin(s->ctx, angle);
    cn = sd_expr_cos(s->ctx, angle);
    if (!sn || !cn) {
        s->failed = 1;
        return -2;
    }
    if (sn->kind != SD_FUNC || sn->fn != SD_FN_SIN || sn->u.v.a[0] != angle || cn->kind != SD_FUNC ||
        cn->fn != SD_FN_COS || cn->u.v.a[0] != angle)
        return -1;
    is = sd__atom_get(s, sn, A_SIN);
    ic = sd__atom_get(s, cn, A_COS);
    if (is < 0 || ic < 0) return -2;
    s->atoms[is].kind = A_SIN;
    s->atoms[ic].kind = A_COS;
    s->atoms[is].partner = (uint32_t)ic;
    s->atoms[ic].partner = (uint32_t)is;
    if (sd__memo_put(s->ctx, &s->angle_memo, angle, NULL, (void *)(uintptr_t)(is + 1)) != 0) {
        s->failed = 1;
        return -2;
    }
    return is;
}

/* ------------------------------------------------------------------------ */
/* Poly -> node                                                              */

sd_expr *sd__cf_node(st *s, cf c)
{
    return c.real ? sd_expr_real(s->ctx, c.r) : sd_expr_rational(s->ctx, c.n, c.d);
}

sd_expr *sd__fac_node(st *s, const fac *f)
{
    sd_expr *b = s->atoms[f->atom].node;
    if (f->en == 1 && f->ed == 1) return b;
    return sd_expr_pow(s->ctx, b, sd_expr_rational(s->ctx, f->en, f->ed));
}

/* 1 if the node of an atom is a symbol, pi, a function or a power: to a
 * power it is MUL(1; node^e), with no pair that folds into a coefficient */
static int plain_atom(const sd_expr *b)
{
    sd_kind k = (sd_kind)b->kind;
    return k == SD_SYM || k == SD_CONST || k == SD_FUNC || k == SD_POW;
}

sd_expr *sd__mono_node(st *s, cf c, const fac *f, size_t n)
{
    sd_expr *buf[16], **v = buf, *r;
    size_t i;
    if (n == 1 && cf_is_one(c) && f[0].en == 1 && f[0].ed == 1) {
        /* an atom itself (the angle of most sines and cosines): the product
         * of 1 and a node that is no number and no product is that node */
        sd_expr *b = s->atoms[f[0].atom].node;
        if (plain_atom(b) || b->kind == SD_ADD) return b;
    }
    if (n + 1 > 16) {
        v = sd_ctx_alloc(s->ctx, (n + 1) * sizeof(*v));
        if (!v) return NULL;
    }
    v[0] = sd__cf_node(s, c);
    for (i = 0; i < n; i++) v[i + 1] = sd__fac_node(s, &f[i]);
    r = sd_expr_mul_n(s->ctx, n + 1, v);
    if (v != buf) sd_ctx_dealloc(s->ctx, v, (n + 1) * sizeof(*v));
    return r;
}

/* The product of the n >= 2 facs f, whose atoms are distinct symbols, pi,
 * functions or powers (v: room for n).  sd_expr_mul_n of their nodes
 * (atoms, or MUL(1; atom^e) of sd_expr_pow, which folds nothing for such
 * a base) takes the pairs (atom, e) apart again, sorts them and finds no
 * two equal: that product is MUL(1; the pairs in sd_expr_cmp order), made
 * here without the nodes of the powers and the builder's general sort. */
static sd_expr *atoms_product(st *s, const fac *f, size_t n, sd_expr **v)
{
    sd_expr *c[16];
    size_t i, j;
    for (i = 0; i < n; i++) {
        sd_expr *b = s->atoms[f[i].atom].node,
                *e = f[i].en == 1 && f[i].ed == 1 ? s->ctx->one : sd_expr_rational(s->ctx, f[i].en, f[i].ed);
        if (!e) return NULL;
        for (j = i; j > 0 && sd_expr_cmp(v[j - 1], b) > 0; j--) {
            v[j] = v[j - 1];
            c[j] = c[j - 1];
        }
        v[j] = b;
        c[j] = e;
    }
    return sd__mk_seq(s->ctx, SD_MUL, s->ctx->one, n, v, c);
}

/* Term t of p as a sum takes it: its coefficient node *c and its factors'
 * product *a without it (a MUL with coefficient k goes into a sum as k times
 * the MUL without it), without making the product with k first.  Only
 * where the factors' atoms are symbols, pi, functions or powers, whose
 * nodes are the atom or MUL(1; atom^e) (no pair that folds into a
 * coefficient); else *c is 1 and *a sd__mono_node's.  The sums of normal
 * forms made half their nodes only to take them apart again. */
static void term_pair(st *s, const poly *p, const term *t, sd_expr **c, sd_expr **a)
{
    const fac *f = p->f + t->off;
    sd_expr *v[16];
    size_t i;
    for (i = 0; i < t->len && t->len <= 16; i++)
        if (!plain_atom(s->atoms[f[i].atom].node)) break;
    if (i < t->len || t->len > 16) {
        *c = s->ctx->one;
        *a = sd__mono_node(s, t->c, f, t->len);
        return;
    }
    *c = sd__cf_node(s, t->c);
    if (t->len == 0) {
        *a = *c;
        *c = s->ctx->one;
        return;
    }
    if (t->len == 1) {
        *a = sd__fac_node(s, &f[0]);
        return;
    }
    *a = atoms_product(s, f, t->len, v);
}

sd_expr *sd__poly_node(st *s, const poly *p)
{
    sd_expr **v, *r;
    size_t i;
    if (!p) return NULL;
    if (p->nt == 0) return s->ctx->zero;
    if (p->nt == 1) return sd__mono_node(s, p->t[0].c, p->f + p->t[0].off, p->t[0].len);
    if (p->nt > (size_t)-1 / (2 * sizeof(*v))) return sd__fail(s->ctx, SD_ENOMEM, NULL);
    v = sd_ctx_alloc(s->ctx, 2 * p->nt * sizeof(*v));
    if (!v) return NULL;
    for (i = 0; i < p->nt; i++) term_pair(s, p, &p->t[i], &v[p->nt + i], &v[i]);
    r = sd__add_pairs(s->ctx, s->ctx->zero, p->nt, v + p->nt, v);
    sd_ctx_dealloc(s->ctx, v, 2 * p->nt * sizeof(*v));
    return r;
}
