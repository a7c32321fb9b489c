/*
 * src/expr/ptrmap.h -- the library's one pointer-keyed hash map (open
 * addressing), implemented in node.c.  Used by the expression core's memo
 * tables, the lowering (src/lower) and the emitters (src/codegen), so any
 * layer may include it.
 *
 * Keys are pairs of pointers (k1 never NULL; k2 may be NULL and tells apart
 * e.g. the variable of a derivative).  The map is only looked up, never
 * iterated, so no output can depend on pointer values or on the hash.
 */
#ifndef SYMDYN_EXPR_PTRMAP_H
#define SYMDYN_EXPR_PTRMAP_H

#include <stddef.h>
#include <stdint.h>

#include "symdyn/expr.h"

typedef struct sd_memo {
    struct sd_memo_slot { const void *k1, *k2; void *v; } *slots;
    size_t cap, count;
} sd_memo;

/* Allocation from the context's node arena, freed with the context. */
void *sd__arena_alloc(sd_ctx *ctx, size_t size);
/* A map that lives as long as the context, for the lowering's record of
 * the cheaper order of lowering per list of roots (src/lower/count.c): its
 * entries in the arena, so the lowering needs no hook in sd_ctx_free. */
sd_memo *sd__ctx_order_memo(sd_ctx *ctx);

void sd__memo_init(sd_memo *m);
void sd__memo_free(sd_ctx *ctx, sd_memo *m);
/* Empty, keeping the table: a map filled again to about the same size
 * does not grow and rehash a second time. */
void sd__memo_clear(sd_memo *m);

/* The mixing step of the library's hashes (node.c's hash-consing too). */
static inline uint64_t sd__mix64(uint64_t h, uint64_t v)
{
    h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 32;
    return h;
}

static inline size_t sd__memo_hash(const void *k1, const void *k2)
{
    uint64_t h = sd__mix64((uint64_t)(uintptr_t)k1, (uint64_t)(uintptr_t)k2);
    return (size_t)(h ^ (h >> 29));
}

/* NULL if absent.  Inline: the lowering and the normal form look up a
 * memo per node they visit. */
static inline void *sd__memo_get(const sd_memo *m, const void *k1, const void *k2)
{
    size_t i, mask;
    if (!m->cap) return NULL;
    mask = m->cap - 1;
    for (i = sd__memo_hash(k1, k2) & mask;; i = (i + 1) & mask) {
        const struct sd_memo_slot *s = &m->slots[i];
        if (!s->k1) return NULL;
        if (s->k1 == k1 && s->k2 == k2) return s->v;
    }
}
/* (k1, k2) -> v in a table of cap slots with room for it; *count grows
 * when the key is new. */
static inline void sd__memo_set(struct sd_memo_slot *slots, size_t cap, const void *k1,
                                const void *k2, void *v, size_t *count)
{
    size_t mask = cap - 1, i;
    for (i = sd__memo_hash(k1, k2) & mask;; i = (i + 1) & mask) {
        struct sd_memo_slot *s = &slots[i];
        if (!s->k1) {
            s->k1 = k1;
            s->k2 = k2;
            s->v = v;
            (*count)++;
            return;
        }
        if (s->k1 == k1 && s->k2 == k2) {
            s->v = v;
            return;
        }
    }
}

/* m's table doubled, or more until it has room for want entries (node.c):
 * one rehash.  0 on success, -1 on out of memory (status set). */
int sd__memo_grow(sd_ctx *ctx, sd_memo *m, size_t want);

/* 0 on success, -1 on out of memory (status set).  Inline as the lookup:
 * the lowering records a result per node it visits. */
static inline int sd__memo_put(sd_ctx *ctx, sd_memo *m, const void *k1, const void *k2, void *v)
{
    if ((m->count + 1) * 2 > m->cap && sd__memo_grow(ctx, m, m->count + 1) != 0) return -1;
    sd__memo_set(m->slots, m->cap, k1, k2, v, &m->count);
    return 0;
}

/* Room for n entries without growing (one rehash of what m holds instead
 * of one per doubling as it fills).  0 on success, -1 on out of memory
 * (status set). */
static inline int sd__memo_reserve(sd_ctx *ctx, sd_memo *m, size_t n)
{
    return (n + 1) * 2 > m->cap ? sd__memo_grow(ctx, m, n) : 0;
}

/* A well-mixed hash of a pointer, for tables of its users keyed by
 * structures that contain pointers. */
static inline size_t sd__ptr_hash(const void *p)
{
    uint64_t x = (uint64_t)(uintptr_t)p;
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdULL;
    x ^= x >> 33;
    return (size_t)x;
}

/* The same map with non-negative int values (stored as value + 1 so that
 * 0 stays distinct from "absent"). */
static inline int sd__memo_get_int(const sd_memo *m, const void *key, int *val)
{
    void *v = sd__memo_get(m, key, NULL);
    if (!v) return 0;
    *val = (int)((uintptr_t)v - 1);
    return 1;
}

static inline int sd__memo_put_int(sd_ctx *ctx, sd_memo *m, const void *key, int val)
{
    return sd__memo_put(ctx, m, key, NULL, (void *)((uintptr_t)(unsigned)val + 1));
}

#endif
