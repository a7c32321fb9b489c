/*
 * src/expr/access.h -- the node layout and the inspection accessors of
 * symdyn/expr.h inline, for the lowering (src/lower), which reads every node
 * of every program through them: the calls were 5% of a small chain's
 * derivation.  Included outside src/expr, the public names are macros for
 * the inline forms, so the callers stay as they are; inside src/expr
 * (expr_internal.h) node.c defines the public functions, the same reads.
 * Nothing outside the accessors here may read the layout.
 */
#ifndef SYMDYN_EXPR_ACCESS_H
#define SYMDYN_EXPR_ACCESS_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "symdyn/expr.h"

struct sd_expr {
    uint32_t hash;
    uint8_t kind;    /* sd_kind */
    uint8_t fn;      /* sd_fn, for FUNC */
    uint16_t flags;
    uint32_t n;      /* number of pairs (MUL/ADD), 1 for FUNC, 2 for POW */
    uint32_t serial; /* creation index in the context */
    uint64_t symmask; /* bloom mask of the symbols occurring (bit = hash%64) */
    struct sd_expr *next; /* hash-cons bucket chain */
    union {
        struct { int64_t num, den; } q;   /* NUM */
        double r;                          /* REAL */
        /* SYM, CONST; dt = declared time derivative; key: the name's first 8
         * bytes big-endian, zero-padded, which orders as strcmp does them */
        struct { const char *name; struct sd_expr *dt; uint64_t key; } s;
        struct {
            struct sd_expr *coef;          /* MUL, ADD: a number */
            struct sd_expr **a;            /* FUNC: a[0]; POW: a[0], a[1]; MUL/ADD: exprs */
            struct sd_expr **c;            /* MUL/ADD: the numbers paired with a[i] */
        } v;
    } u;
};

static inline sd_kind sd__expr_kind(const sd_expr *e) { return e ? (sd_kind)e->kind : SD_NUM; }

static inline void sd__expr_num_value(const sd_expr *e, int64_t *num, int64_t *den)
{
    int64_t n = 0, d = 1;
    if (e && e->kind == SD_NUM) {
        n = e->u.q.num;
        d = e->u.q.den;
    }
    if (num) *num = n;
    if (den) *den = d;
}

static inline int sd__expr_is_number(const sd_expr *e) { return e && (e->kind == SD_NUM || e->kind == SD_REAL); }

static inline int sd__expr_is_rational(const sd_expr *e, int64_t num, int64_t den)
{
    return e && e->kind == SD_NUM && e->u.q.num == num && e->u.q.den == den;
}

/* A number's value (pi for the constant, NAN for anything else) and its
 * sign: the lowering asks both of every coefficient it meets. */
static inline double sd__expr_number_to_double(const sd_expr *e)
{
    if (!e) return NAN;
    if (e->kind == SD_NUM) {
        if (e->u.q.den == 1) return (double)e->u.q.num;
        return (double)e->u.q.num / (double)e->u.q.den;
    }
    if (e->kind == SD_REAL) return e->u.r;
    if (e->kind == SD_CONST) return 3.14159265358979323846;
    return NAN;
}

static inline int sd__expr_is_negative_number(const sd_expr *e)
{
    return e && ((e->kind == SD_NUM && e->u.q.num < 0) || (e->kind == SD_REAL && e->u.r < 0));
}

static inline sd_fn sd__expr_fn(const sd_expr *e) { return e && e->kind == SD_FUNC ? (sd_fn)e->fn : SD_FN_COUNT; }

static inline sd_expr *sd__expr_fn_arg(const sd_expr *e) { return e && e->kind == SD_FUNC ? e->u.v.a[0] : NULL; }

static inline sd_expr *sd__expr_pow_base(const sd_expr *e) { return e && e->kind == SD_POW ? e->u.v.a[0] : NULL; }

static inline sd_expr *sd__expr_pow_exp(const sd_expr *e) { return e && e->kind == SD_POW ? e->u.v.a[1] : NULL; }

static inline int sd__expr_has_pairs(const sd_expr *e) { return e && (e->kind == SD_MUL || e->kind == SD_ADD); }

static inline sd_expr *sd__expr_coef(const sd_expr *e) { return sd__expr_has_pairs(e) ? e->u.v.coef : NULL; }

static inline size_t sd__expr_npairs(const sd_expr *e) { return sd__expr_has_pairs(e) ? e->n : 0; }

static inline sd_expr *sd__expr_pair_num(const sd_expr *e, size_t i)
{
    return sd__expr_has_pairs(e) && i < e->n ? e->u.v.c[i] : NULL;
}

static inline sd_expr *sd__expr_pair_expr(const sd_expr *e, size_t i)
{
    return sd__expr_has_pairs(e) && i < e->n ? e->u.v.a[i] : NULL;
}

#ifndef SYMDYN_EXPR_INTERNAL_H
#define sd_expr_kind(e) sd__expr_kind(e)
#define sd_expr_num_value(e, num, den) sd__expr_num_value((e), (num), (den))
#define sd_expr_is_number(e) sd__expr_is_number(e)
#define sd_expr_is_rational(e, num, den) sd__expr_is_rational((e), (num), (den))
#define sd_expr_is_zero(e) sd__expr_is_rational((e), 0, 1)
#define sd_expr_number_to_double(e) sd__expr_number_to_double(e)
#define sd_expr_is_negative_number(e) sd__expr_is_negative_number(e)
#define sd_expr_fn(e) sd__expr_fn(e)
#define sd_expr_fn_arg(e) sd__expr_fn_arg(e)
#define sd_expr_pow_base(e) sd__expr_pow_base(e)
#define sd_expr_pow_exp(e) sd__expr_pow_exp(e)
#define sd_expr_coef(e) sd__expr_coef(e)
#define sd_expr_npairs(e) sd__expr_npairs(e)
#define sd_expr_pair_num(e, i) sd__expr_pair_num((e), (i))
#define sd_expr_pair_expr(e, i) sd__expr_pair_expr((e), (i))
#endif

#endif
