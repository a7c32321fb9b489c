/*
 * node.c -- node arena, hash-cons table, memo maps, structural order and
 * inspection.
 *
 * Nodes and their pair arrays are carved from arena blocks (the pairs right
 * after the node), so creating a node costs a hash, a bucket walk and a
 * bump of the arena pointer.  The bucket table doubles when the load would
 * exceed 1.
 */
#include "expr/expr_internal.h"

#include <assert.h>
#include <math.h>
#include <string.h>

struct sd_block {
    struct sd_block *next;
    size_t size; /* total bytes allocated for the block, header included */
};

#define BLOCK_HDR ((sizeof(struct sd_block) + 15) & ~(size_t)15)
#define FIRST_BLOCK ((size_t)16384)
#define MAX_BLOCK ((size_t)1 << 20)

/* ------------------------------------------------------------------------ */
/* Arena                                                                     */

static void *arena_alloc(sd_ctx *ctx, size_t size, size_t align)
{
    char *p;
    struct sd_block *b;
    size_t bsize;
    uintptr_t cur = (uintptr_t)ctx->arena_cur;
    uintptr_t al = (cur + (align - 1)) & ~(uintptr_t)(align - 1);
    if (ctx->arena_cur && al + size <= (uintptr_t)ctx->arena_end && al >= cur) {
        ctx->arena_cur = (char *)(al + size);
        return (void *)al;
    }
    if (size > (size_t)-1 / 2) return sd__fail(ctx, SD_ENOMEM, NULL);
    if (size + BLOCK_HDR > ctx->arena_next / 4) {
        /* a big request gets a block of its own, behind the current one */
        bsize = BLOCK_HDR + size;
        b = (struct sd_block *)ctx->alloc(ctx->ud, NULL, 0, bsize);
        if (!b) return sd__fail(ctx, SD_ENOMEM, NULL);
        b->size = bsize;
        if (ctx->blocks) {
            b->next = ctx->blocks->next;
            ctx->blocks->next = b;
        } else {
            b->next = NULL;
            ctx->blocks = b;
        }
        return (char *)b + BLOCK_HDR;
    }
    bsize = ctx->arena_next;
    b = (struct sd_block *)ctx->alloc(ctx->ud, NULL, 0, bsize);
    if (!b) return sd__fail(ctx, SD_ENOMEM, NULL);
    b->size = bsize;
    b->next = ctx->blocks;
    ctx->blocks = b;
    if (ctx->arena_next < MAX_BLOCK) ctx->arena_next *= 2;
    p = (char *)b + BLOCK_HDR;
    ctx->arena_cur = p + size;
    ctx->arena_end = (char *)b + bsize;
    return p;
}

void *sd__arena_alloc(sd_ctx *ctx, size_t size)
{
    if (!ctx) return NULL;
    return arena_alloc(ctx, size ? size : 1, 16);
}

/* ------------------------------------------------------------------------ */
/* Hashing (the mixing step is ptrmap.h's sd__mix64)                        */

static uint32_t fin32(uint64_t h)
{
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return (uint32_t)h;
}

static uint64_t bits_of_double(double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

/* ------------------------------------------------------------------------ */
/* Hash-cons table                                                           */

static int table_grow(sd_ctx *ctx)
{
    size_t ncap = ctx->nbuckets ? ctx->nbuckets * 2 : 1024, i;
    sd_expr **nb;
    if (ncap > (size_t)-1 / sizeof *nb) {
        sd__fail(ctx, SD_ENOMEM, NULL);
        return -1;
    }
    nb = (sd_expr **)ctx->alloc(ctx->ud, NULL, 0, ncap * sizeof *nb);
    if (!nb) {
        sd__fail(ctx, SD_ENOMEM, NULL);
        return -1;
    }
    memset(nb, 0, ncap * sizeof *nb);
    for (i = 0; i < ctx->nbuckets; i++) {
        sd_expr *e = ctx->buckets[i], *next;
        for (; e; e = next) {
            size_t j = e->hash & (ncap - 1);
            next = e->next;
            e->next = nb[j];
            nb[j] = e;
        }
    }
    if (ctx->buckets) ctx->alloc(ctx->ud, ctx->buckets, ctx->nbuckets * sizeof *nb, 0);
    ctx->buckets = nb;
    ctx->nbuckets = ncap;
    return 0;
}

/* A new node with npairs pointer pairs inline, not yet linked. */
static sd_expr *node_new(sd_ctx *ctx, uint32_t hash, sd_kind kind, size_t extra)
{
    sd_expr *e;
    if (ctx->budget && ctx->nnodes >= ctx->budget)
        return sd__fail(ctx, SD_EBUDGET,
                        "node budget exceeded: the expression needs more than %zu nodes "
                        "(raise it with sd_ctx_set_node_budget)",
                        ctx->budget);
    if (ctx->nnodes + 1 > ctx->nbuckets && table_grow(ctx) != 0) return NULL;
    e = (sd_expr *)arena_alloc(ctx, sizeof *e + extra, 8);
    if (!e) return NULL;
    memset(e, 0, sizeof *e);
    e->hash = hash;
    e->kind = (uint8_t)kind;
    e->flags = SD_F_HAS_DONE;
    e->serial = ctx->next_serial++;
    return e;
}

static void node_link(sd_ctx *ctx, sd_expr *e)
{
    size_t j = e->hash & (ctx->nbuckets - 1);
    e->next = ctx->buckets[j];
    ctx->buckets[j] = e;
    ctx->nnodes++;
}

sd_expr *sd__mk_num(sd_ctx *ctx, int64_t num, int64_t den)
{
    uint32_t h;
    sd_expr *e;
    /* (uint64_t) folds both bounds of the range into one comparison */
    size_t small = den == 1 ? (size_t)((uint64_t)num - (uint64_t)SD__SMALL_MIN) : SD__SMALL_INTS;
    if (!ctx || ctx->status != SD_OK) return NULL;
    if (small < SD__SMALL_INTS && ctx->small_int[small]) return ctx->small_int[small];
    h = fin32(sd__mix64(sd__mix64(SD_NUM + 1, (uint64_t)num), (uint64_t)den));
    if (ctx->nbuckets)
        for (e = ctx->buckets[h & (ctx->nbuckets - 1)]; e; e = e->next)
            if (e->hash == h && e->kind == SD_NUM && e->u.q.num == num && e->u.q.den == den)
                goto found;
    e = node_new(ctx, h, SD_NUM, 0);
    if (!e) return NULL;
    e->u.q.num = num;
    e->u.q.den = den;
    node_link(ctx, e);
found:
    if (small < SD__SMALL_INTS) ctx->small_int[small] = e;
    return e;
}

sd_expr *sd__mk_real(sd_ctx *ctx, double v)
{
    uint32_t h;
    uint64_t bits;
    sd_expr *e;
    if (!ctx || ctx->status != SD_OK) return NULL;
    if (v == 0.0) v = 0.0; /* -0.0 -> 0.0 */
    bits = bits_of_double(v);
    h = fin32(sd__mix64(SD_REAL + 1, bits));
    for (e = ctx->buckets[h & (ctx->nbuckets - 1)]; e; e = e->next)
        if (e->hash == h && e->kind == SD_REAL && bits_of_double(e->u.r) == bits) return e;
    e = node_new(ctx, h, SD_REAL, 0);
    if (!e) return NULL;
    e->u.r = v;
    node_link(ctx, e);
    return e;
}

static uint64_t str_hash(const char *s, size_t len)
{
    uint64_t h = 1469598103934665603ull;
    size_t i;
    for (i = 0; i < len; i++) {
        h ^= (unsigned char)s[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* SYM or CONST named name[0..len). */
static sd_expr *mk_named(sd_ctx *ctx, sd_kind kind, const char *name, size_t len)
{
    size_t i;
    uint32_t h;
    sd_expr *e;
    char *copy;
    h = fin32(sd__mix64((uint64_t)kind + 1, str_hash(name, len)));
    for (e = ctx->buckets[h & (ctx->nbuckets - 1)]; e; e = e->next)
        if (e->hash == h && e->kind == kind && strncmp(e->u.s.name, name, len) == 0 &&
            e->u.s.name[len] == '\0')
            return e;
    e = node_new(ctx, h, kind, len + 1);
    if (!e) return NULL;
    copy = (char *)(e + 1);
    memcpy(copy, name, len);
    copy[len] = '\0';
    e->u.s.name = copy;
    e->u.s.dt = NULL;
    e->u.s.key = 0;
    for (i = 0; i < 8; i++)
        e->u.s.key = e->u.s.key << 8 | (i < len ? (unsigned char)name[i] : 0u);
    if (kind == SD_SYM) e->symmask = (uint64_t)1 << (h & 63);
    node_link(ctx, e);
    return e;
}

static int valid_name(const char *s, size_t len)
{
    size_t i;
    if (len == 0) return 0;
    for (i = 0; i < len; i++) {
        char c = s[i];
        int alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
        int digit = c >= '0' && c <= '9';
        if (!alpha && !(digit && i > 0)) return 0;
    }
    return 1;
}

sd_expr *sd_expr_sym(sd_ctx *ctx, const char *name)
{
    size_t len;
    if (!ctx || ctx->status != SD_OK) return NULL;
    if (!name) return sd__fail(ctx, SD_EINVAL, "symbol name is NULL");
    len = strlen(name);
    if (!valid_name(name, len))
        return sd__fail(ctx, SD_EINVAL, "invalid symbol name '%.100s'", name);
    if (len == 2 && name[0] == 'p' && name[1] == 'i')
        return sd__fail(ctx, SD_EINVAL, "'pi' is the constant, not a symbol name");
    return mk_named(ctx, SD_SYM, name, len);
}

sd_expr *sd_expr_pi(sd_ctx *ctx)
{
    if (!ctx || ctx->status != SD_OK) return NULL;
    return ctx->pi;
}

sd_expr *sd__mk_func(sd_ctx *ctx, sd_fn fn, sd_expr *arg)
{
    uint32_t h;
    sd_expr *e;
    if (!ctx || ctx->status != SD_OK || !arg) return NULL;
    h = fin32(sd__mix64(sd__mix64(SD_FUNC + 1, (uint64_t)fn), arg->hash));
    for (e = ctx->buckets[h & (ctx->nbuckets - 1)]; e; e = e->next)
        if (e->hash == h && e->kind == SD_FUNC && e->fn == fn && e->u.v.a[0] == arg) return e;
    e = node_new(ctx, h, SD_FUNC, sizeof(sd_expr *));
    if (!e) return NULL;
    e->fn = (uint8_t)fn;
    e->n = 1;
    e->u.v.a = (sd_expr **)(e + 1);
    e->u.v.a[0] = arg;
    e->u.v.coef = NULL;
    e->u.v.c = NULL;
    e->symmask = arg->symmask;
    node_link(ctx, e);
    return e;
}

sd_expr *sd__mk_pow(sd_ctx *ctx, sd_expr *base, sd_expr *ex)
{
    uint32_t h;
    sd_expr *e;
    if (!ctx || ctx->status != SD_OK || !base || !ex) return NULL;
    h = fin32(sd__mix64(sd__mix64(SD_POW + 1, base->hash), ex->hash));
    for (e = ctx->buckets[h & (ctx->nbuckets - 1)]; e; e = e->next)
        if (e->hash == h && e->kind == SD_POW && e->u.v.a[0] == base && e->u.v.a[1] == ex)
            return e;
    e = node_new(ctx, h, SD_POW, 2 * sizeof(sd_expr *));
    if (!e) return NULL;
    e->n = 2;
    e->u.v.a = (sd_expr **)(e + 1);
    e->u.v.a[0] = base;
    e->u.v.a[1] = ex;
    e->u.v.coef = NULL;
    e->u.v.c = NULL;
    e->symmask = base->symmask | ex->symmask;
    node_link(ctx, e);
    return e;
}

/* a and c are read with strides sa and sc (in pointers), so that callers can
 * pass either two arrays or one array of (c, a) pairs. */
sd_expr *sd__mk_seq_strided(sd_ctx *ctx, sd_kind kind, sd_expr *coef, size_t n,
                            sd_expr *const *a, size_t sa, sd_expr *const *c, size_t sc);

sd_expr *sd__mk_seq_strided(sd_ctx *ctx, sd_kind kind, sd_expr *coef, size_t n,
                            sd_expr *const *a, size_t sa, sd_expr *const *c, size_t sc)
{
    uint64_t h64;
    uint32_t h;
    uint64_t mask = 0;
    size_t i;
    sd_expr *e;
    if (!ctx || ctx->status != SD_OK || !coef) return NULL;
    if (n > UINT32_MAX) return sd__fail(ctx, SD_ENOMEM, NULL);
    h64 = sd__mix64((uint64_t)kind + 1, coef->hash);
    for (i = 0; i < n; i++) {
        if (!a[i * sa] || !c[i * sc]) return NULL;
        /* a multiply-xorshift per pair (fin32 below finishes the mixing):
         * half of sd__mix64's instructions, over every pair of every sum
         * and product made */
        h64 = (h64 ^ (((uint64_t)a[i * sa]->hash << 32) | c[i * sc]->hash)) * 0x9e3779b97f4a7c15ull;
        h64 ^= h64 >> 32;
        mask |= a[i * sa]->symmask;
    }
    h = fin32(sd__mix64(h64, n));
    for (e = ctx->buckets[h & (ctx->nbuckets - 1)]; e; e = e->next) {
        if (e->hash != h || e->kind != kind || e->n != n || e->u.v.coef != coef) continue;
        for (i = 0; i < n; i++)
            if (e->u.v.a[i] != a[i * sa] || e->u.v.c[i] != c[i * sc]) break;
        if (i == n) return e;
    }
    e = node_new(ctx, h, kind, 2 * n * sizeof(sd_expr *));
    if (!e) return NULL;
    e->n = (uint32_t)n;
    e->u.v.coef = coef;
    e->u.v.a = (sd_expr **)(e + 1);
    e->u.v.c = e->u.v.a + n;
    for (i = 0; i < n; i++) {
        e->u.v.a[i] = a[i * sa];
        e->u.v.c[i] = c[i * sc];
    }
    e->symmask = mask;
    node_link(ctx, e);
    SD_ASSERT_CANONICAL(e);
    return e;
}

sd_expr *sd__mk_seq(sd_ctx *ctx, sd_kind kind, sd_expr *coef, size_t n, sd_expr *const *a,
                    sd_expr *const *c)
{
    return sd__mk_seq_strided(ctx, kind, coef, n, a, 1, c, 1);
}

/* ------------------------------------------------------------------------ */
/* Context setup / teardown of the node store                                */

int sd__nodes_init(sd_ctx *ctx);
void sd__nodes_free(sd_ctx *ctx);
void sd__memo_spares_free(sd_ctx *ctx);

int sd__nodes_init(sd_ctx *ctx)
{
    ctx->arena_next = FIRST_BLOCK;
    if (table_grow(ctx) != 0) return -1;
    ctx->zero = sd__mk_num(ctx, 0, 1);
    ctx->one = sd__mk_num(ctx, 1, 1);
    ctx->minus_one = sd__mk_num(ctx, -1, 1);
    ctx->half = sd__mk_num(ctx, 1, 2);
    ctx->pi = ctx->status == SD_OK ? mk_named(ctx, SD_CONST, "pi", 2) : NULL;
    if (ctx->status != SD_OK || !ctx->pi) return -1;
    return 0;
}

void sd__nodes_free(sd_ctx *ctx)
{
    struct sd_block *b = ctx->blocks, *next;
    for (; b; b = next) {
        next = b->next;
        ctx->alloc(ctx->ud, b, b->size, 0);
    }
    ctx->blocks = NULL;
    ctx->arena_cur = ctx->arena_end = NULL;
    if (ctx->buckets) ctx->alloc(ctx->ud, ctx->buckets, ctx->nbuckets * sizeof(sd_expr *), 0);
    ctx->buckets = NULL;
    ctx->nbuckets = 0;
    ctx->nnodes = 0;
}

/* ------------------------------------------------------------------------ */
/* Memo maps                                                                 */

void sd__memo_init(sd_memo *m)
{
    m->slots = NULL;
    m->cap = m->count = 0;
}

/* The class of a table of cap slots among the spares, or -1. */
static int spare_class(const sd_ctx *ctx, size_t cap)
{
    int c = 0;
    if (!ctx->pooled || cap < 64) return -1;
    while (c < SD__MEMO_SPARES && ((size_t)64 << c) < cap) c++;
    return c < SD__MEMO_SPARES && ((size_t)64 << c) == cap ? c : -1;
}

/* Spare tables are kept up to this many bytes in all (4 MB held 3 MB more
 * at the peak of the 32-joint tree, and saved no more on small chains). */
#define SPARE_MAX_BYTES ((size_t)1 << 20)

/* A table of cap slots, all empty: a spare where there is one (the spares
 * of a size are a list through their first slot's k1).  The lowering and
 * the normal forms make maps of the same sizes again and again, and the
 * malloc and free of their tables were a third of what the maps cost. */
static struct sd_memo_slot *slots_get(sd_ctx *ctx, size_t cap)
{
    int c = spare_class(ctx, cap);
    struct sd_memo_slot *s;
    if (c >= 0 && ctx->memo_spare[c]) {
        s = ctx->memo_spare[c];
        ctx->memo_spare[c] = (struct sd_memo_slot *)(uintptr_t)s->k1;
        ctx->memo_spare_bytes -= cap * sizeof *s;
    } else {
        s = (struct sd_memo_slot *)ctx->alloc(ctx->ud, NULL, 0, cap * sizeof *s);
        if (!s) {
            sd__fail(ctx, SD_ENOMEM, NULL);
            return NULL;
        }
    }
    memset(s, 0, cap * sizeof *s);
    return s;
}

static void slots_put(sd_ctx *ctx, struct sd_memo_slot *s, size_t cap)
{
    int c;
    if (!s) return; /* an empty map: ctx may be NULL (sd__memo_free) */
    c = spare_class(ctx, cap);
    if (c >= 0 && ctx->memo_spare_bytes + cap * sizeof *s <= SPARE_MAX_BYTES) {
        s->k1 = ctx->memo_spare[c];
        ctx->memo_spare[c] = s;
        ctx->memo_spare_bytes += cap * sizeof *s;
        return;
    }
    ctx->alloc(ctx->ud, s, cap * sizeof *s, 0);
}

void sd__memo_spares_free(sd_ctx *ctx)
{
    int c;
    for (c = 0; c < SD__MEMO_SPARES; c++) {
        while (ctx->memo_spare[c]) {
            struct sd_memo_slot *s = ctx->memo_spare[c];
            ctx->memo_spare[c] = (struct sd_memo_slot *)(uintptr_t)s->k1;
            ctx->alloc(ctx->ud, s, ((size_t)64 << c) * sizeof *s, 0);
        }
    }
    ctx->memo_spare_bytes = 0;
}

void sd__memo_free(sd_ctx *ctx, sd_memo *m)
{
    slots_put(ctx, m->slots, m->cap);
    sd__memo_init(m);
}

void sd__memo_clear(sd_memo *m)
{
    if (m->slots) memset(m->slots, 0, m->cap * sizeof *m->slots);
    m->count = 0;
}

int sd__memo_grow(sd_ctx *ctx, sd_memo *m, size_t want)
{
    size_t ncap = m->cap ? m->cap * 2 : 64, i, cnt = 0;
    struct sd_memo_slot *ns;
    while (ncap < (size_t)-1 / 4 && (want + 1) * 2 > ncap) ncap *= 2;
    if (ncap > (size_t)-1 / sizeof *ns || (want + 1) * 2 > ncap) {
        sd__fail(ctx, SD_ENOMEM, NULL);
        return -1;
    }
    ns = slots_get(ctx, ncap);
    if (!ns) return -1;
    for (i = 0; i < m->cap; i++)
        if (m->slots[i].k1) sd__memo_set(ns, ncap, m->slots[i].k1, m->slots[i].k2, m->slots[i].v, &cnt);
    slots_put(ctx, m->slots, m->cap);
    m->slots = ns;
    m->cap = ncap;
    m->count = cnt;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Structural order                                                          */

static int kind_rank(const sd_expr *e)
{
    return (int)e->kind; /* the enum is declared in rank order */
}

static int cmp_number(const sd_expr *a, const sd_expr *b)
{
    if (a == b) return 0; /* most coefficients compared are one hash-consed number */
    if (a->kind != b->kind) return (int)a->kind - (int)b->kind;
    if (a->kind == SD_NUM) return sd__num_cmp(a, b);
    if (a->u.r < b->u.r) return -1;
    return a->u.r > b->u.r;
}

/* Structurally equal nodes of one context are the same node (hash-consing;
 * cmp_number is 0 only for equal kind and value).  So when two children
 * differ as pointers, their order decides the whole comparison and the walk
 * can continue with them instead of recursing: the loop below needs no
 * stack at all, however deep the expressions are nested.  The one case where
 * distinct pointers can still be structurally equal is nodes of two
 * different contexts; the structural hash tells those apart cheaply, and for
 * them (equal hash) the comparison recurses, at most CMP_MAX_RECURSION levels
 * deep, past which the children are taken as distinct (exact within one
 * context, still deterministic across contexts). */
#define CMP_MAX_RECURSION 64

static int cmp_from(const sd_expr *a, const sd_expr *b, int depth);

/* The order of two children that are already known to differ as pointers:
 * 1 (continue with them) or 0 (*r holds the recursive result). */
static int cmp_child(const sd_expr *a, const sd_expr *b, int depth, int *r)
{
    if (a->hash != b->hash || depth >= CMP_MAX_RECURSION) return 1;
    *r = cmp_from(a, b, depth + 1);
    return 0;
}

static int cmp_from(const sd_expr *a, const sd_expr *b, int depth)
{
    for (;;) {
        int r;
        if (a == b) return 0;
        if (a->kind != b->kind) return kind_rank(a) - kind_rank(b);
        switch ((sd_kind)a->kind) {
        case SD_NUM:
        case SD_REAL:
            return cmp_number(a, b);
        case SD_CONST:
        case SD_SYM:
            /* the keys decide unless both names start with the same 8 bytes */
            if (a->u.s.key != b->u.s.key) return a->u.s.key < b->u.s.key ? -1 : 1;
            r = strcmp(a->u.s.name, b->u.s.name);
            return (r > 0) - (r < 0);
        case SD_FUNC:
            if (a->fn != b->fn) return (int)a->fn - (int)b->fn;
            a = a->u.v.a[0];
            b = b->u.v.a[0];
            continue;
        case SD_POW: {
            const sd_expr *ba = a->u.v.a[0], *bb = b->u.v.a[0];
            if (ba != bb) {
                if (cmp_child(ba, bb, depth, &r)) {
                    a = ba;
                    b = bb;
                    continue;
                }
                if (r) return r;
            }
            a = a->u.v.a[1];
            b = b->u.v.a[1];
            continue;
        }
        case SD_MUL:
        case SD_ADD: {
            size_t na = a->n, nb = b->n, i, m = na < nb ? na : nb;
            const sd_expr *next_a = NULL, *next_b = NULL;
            for (i = 1; i <= m; i++) {
                const sd_expr *ta = a->u.v.a[na - i], *tb = b->u.v.a[nb - i];
                if (ta != tb) {
                    if (cmp_child(ta, tb, depth, &r)) {
                        next_a = ta;
                        next_b = tb;
                        break;
                    }
                    if (r) return r;
                }
                r = cmp_number(a->u.v.c[na - i], b->u.v.c[nb - i]);
                if (r) return r;
            }
            if (next_a) {
                a = next_a;
                b = next_b;
                continue;
            }
            if (na != nb) return na < nb ? -1 : 1;
            return cmp_number(a->u.v.coef, b->u.v.coef);
        }
        }
        return 0;
    }
}

int sd_expr_cmp(const sd_expr *a, const sd_expr *b)
{
    if (a == b) return 0;
    return cmp_from(a, b, 0);
}

/* ------------------------------------------------------------------------ */
/* Inspection                                                                */

sd_kind sd_expr_kind(const sd_expr *e) { return sd__expr_kind(e); }

int sd__expr_has_symbol(const sd_expr *e) { return e && e->symmask != 0; }

void sd_expr_num_value(const sd_expr *e, int64_t *num, int64_t *den) { sd__expr_num_value(e, num, den); }

double sd_expr_number_to_double(const sd_expr *e)
{
    if (!e) return NAN;
    return sd__num_to_double(e);
}

int sd_expr_is_number(const sd_expr *e) { return sd__expr_is_number(e); }

int sd_expr_is_rational(const sd_expr *e, int64_t num, int64_t den) { return sd__expr_is_rational(e, num, den); }

int sd_expr_is_zero(const sd_expr *e)
{
    return sd_expr_is_rational(e, 0, 1);
}

int sd_expr_is_one(const sd_expr *e)
{
    return sd_expr_is_rational(e, 1, 1);
}

int sd_expr_is_negative_number(const sd_expr *e)
{
    return sd__expr_is_negative_number(e);
}

const char *sd_expr_name(const sd_expr *e)
{
    if (!e || (e->kind != SD_SYM && e->kind != SD_CONST)) return NULL;
    return e->u.s.name;
}

sd_fn sd_expr_fn(const sd_expr *e) { return sd__expr_fn(e); }

const char *sd_fn_name(sd_fn fn)
{
    static const char *const names[SD_FN_COUNT] = {"sin", "cos", "tan", "exp",
                                                    "log", "sqrt", "abs", "sign"};
    return (unsigned)fn < SD_FN_COUNT ? names[fn] : "?";
}

sd_expr *sd_expr_fn_arg(const sd_expr *e) { return sd__expr_fn_arg(e); }

sd_expr *sd_expr_pow_base(const sd_expr *e) { return sd__expr_pow_base(e); }

sd_expr *sd_expr_pow_exp(const sd_expr *e) { return sd__expr_pow_exp(e); }

sd_expr *sd_expr_coef(const sd_expr *e) { return sd__expr_coef(e); }

size_t sd_expr_npairs(const sd_expr *e) { return sd__expr_npairs(e); }

sd_expr *sd_expr_pair_num(const sd_expr *e, size_t i) { return sd__expr_pair_num(e, i); }

sd_expr *sd_expr_pair_expr(const sd_expr *e, size_t i) { return sd__expr_pair_expr(e, i); }

int sd__is_negated(const sd_expr *e)
{
    if (!e) return 0;
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL:
        return sd__num_sign(e) < 0;
    case SD_MUL:
        return sd__num_sign(e->u.v.coef) < 0;
    case SD_ADD:
        return sd__num_sign(e->u.v.c[0]) < 0;
    default:
        return 0;
    }
}

/* ------------------------------------------------------------------------ */
/* Canonical-form checker                                                    */

static int is_num(const sd_expr *e)
{
    return e && (e->kind == SD_NUM || e->kind == SD_REAL);
}

int sd__canonical_ok(const sd_expr *e)
{
    size_t i;
    if (!e) return 0;
    switch ((sd_kind)e->kind) {
    case SD_NUM:
        if (e->u.q.den <= 0 || e->u.q.num == INT64_MIN) return 0;
        {
            int64_t a = e->u.q.num < 0 ? -e->u.q.num : e->u.q.num, b = e->u.q.den;
            while (b) {
                int64_t t = a % b;
                a = b;
                b = t;
            }
            if (a != 1 && !(e->u.q.num == 0 && e->u.q.den == 1)) return 0;
        }
        return 1;
    case SD_REAL:
        return isfinite(e->u.r) && !(e->u.r == 0.0 && signbit(e->u.r));
    case SD_CONST:
    case SD_SYM:
        return e->u.s.name && e->u.s.name[0];
    case SD_FUNC:
        return e->n == 1 && e->fn < SD_FN_COUNT && e->fn != SD_FN_SQRT && e->u.v.a[0];
    case SD_POW:
        return e->n == 2 && e->u.v.a[0] && e->u.v.a[1] && !is_num(e->u.v.a[1]) &&
               !sd_expr_is_one(e->u.v.a[0]);
    case SD_MUL:
        if (e->n < 1 || !is_num(e->u.v.coef) || sd__num_is_zero(e->u.v.coef)) return 0;
        for (i = 0; i < e->n; i++) {
            const sd_expr *b = e->u.v.a[i], *x = e->u.v.c[i];
            if (!is_num(x) || sd__num_is_zero(x)) return 0;
            if (b->kind == SD_MUL || b->kind == SD_REAL) return 0;
            if (b->kind == SD_NUM &&
                !(b->u.q.den == 1 && b->u.q.num > 1 && x->kind == SD_NUM && x->u.q.den != 1))
                return 0;
            if (i > 0 && sd_expr_cmp(e->u.v.a[i - 1], b) >= 0) return 0;
        }
        if (e->n == 1 && sd_expr_is_one(e->u.v.coef) && sd_expr_is_one(e->u.v.c[0])) return 0;
        return 1;
    case SD_ADD:
        if (e->n < 1 || !is_num(e->u.v.coef)) return 0;
        for (i = 0; i < e->n; i++) {
            const sd_expr *t = e->u.v.a[i], *x = e->u.v.c[i];
            if (!is_num(x) || sd__num_is_zero(x)) return 0;
            if (is_num(t) || t->kind == SD_ADD) return 0;
            if (t->kind == SD_MUL && !sd_expr_is_one(t->u.v.coef)) return 0;
            if (i > 0 && sd_expr_cmp(e->u.v.a[i - 1], t) >= 0) return 0;
        }
        if (e->n == 1 && sd_expr_is_zero(e->u.v.coef) && sd_expr_is_one(e->u.v.c[0])) return 0;
        return 1;
    }
    return 0;
}

#ifndef NDEBUG
void sd__check_canonical(const sd_expr *e)
{
    assert(sd__canonical_ok(e));
    (void)e;
}
#endif
