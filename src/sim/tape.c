/*
 * src/sim/tape.c -- the straight-line evaluator of src/sim/tape.h.
 *
 * Slots 0 .. ninputs-1 hold the inputs; every other distinct node of the
 * roots' DAG gets one slot, assigned in post-order by an explicit-stack
 * walk (derived expressions of 7-joint arms are deep enough that recursion
 * would be a risk).  Sums and products keep their canonical n-ary form, so
 * a node is one instruction whatever its arity.
 */
#include "sim/tape.h"

#include "expr/ptrmap.h" /* sd_memo, the core's pointer-keyed table */

#include <math.h>
#include <stdint.h>
#include <string.h>

enum { OP_CONST, OP_FUNC, OP_POW, OP_ADD, OP_MUL };

typedef struct tape_arg {
    double k; /* coefficient (ADD) or exponent (MUL) */
    size_t slot;
} tape_arg;

typedef struct tape_ins {
    int op, fn;
    size_t dst, a, b; /* FUNC: a = arg; POW: a = base, b = exponent */
    double c;         /* CONST value, ADD constant term, MUL coefficient */
    size_t p0, np;    /* ADD/MUL: args[p0 .. p0+np) */
} tape_ins;

struct sd__tape {
    sd_ctx *ctx;
    size_t ninputs, nslots, nroots, nins, nargs;
    tape_ins *ins;
    tape_arg *args;
    size_t *root_slot; /* SIZE_MAX: a NULL root */
    double *slot;
};

/* Node -> slot through the expression core's pointer-keyed memo table;
 * slots are stored as slot + 1 so that slot 0 is not a NULL value. */
static size_t *map_find_tmp(const sd_memo *m, const sd_expr *k, size_t *buf)
{
    void *v = sd__memo_get(m, k, NULL);
    if (!v)
        return NULL;
    *buf = (size_t)(uintptr_t)v - 1;
    return buf;
}
#define map_find(m, k) map_find_tmp((m), (k), &found_buf)

static int map_put(sd_ctx *ctx, sd_memo *m, const sd_expr *k, size_t v)
{
    return sd__memo_put(ctx, m, k, NULL, (void *)(uintptr_t)(v + 1));
}

/* Growable arrays in the context's allocator. */
static int grow(sd_ctx *ctx, void **p, size_t *cap, size_t need, size_t elem)
{
    size_t ncap;
    void *np;
    if (need <= *cap)
        return 0;
    ncap = *cap ? *cap * 2 : 256;
    while (ncap < need)
        ncap *= 2;
    np = sd_ctx_realloc(ctx, *p, *cap * elem, ncap * elem);
    if (!np)
        return -1;
    *p = np;
    *cap = ncap;
    return 0;
}

static size_t nchildren(const sd_expr *e)
{
    switch (sd_expr_kind(e)) {
    case SD_FUNC: return 1;
    case SD_POW: return 2;
    case SD_ADD:
    case SD_MUL: return sd_expr_npairs(e);
    default: return 0;
    }
}

static sd_expr *child(const sd_expr *e, size_t i)
{
    switch (sd_expr_kind(e)) {
    case SD_FUNC: return sd_expr_fn_arg(e);
    case SD_POW: return i == 0 ? sd_expr_pow_base(e) : sd_expr_pow_exp(e);
    default: return sd_expr_pair_expr(e, i);
    }
}

typedef struct frame {
    const sd_expr *e;
    size_t next;
} frame;

void sd__tape_free(sd__tape *t)
{
    sd_ctx *ctx;
    if (!t)
        return;
    ctx = t->ctx;
    sd_ctx_dealloc(ctx, t->ins, t->nins * sizeof *t->ins);
    sd_ctx_dealloc(ctx, t->args, t->nargs * sizeof *t->args);
    sd_ctx_dealloc(ctx, t->root_slot, t->nroots * sizeof *t->root_slot);
    sd_ctx_dealloc(ctx, t->slot, t->nslots * sizeof *t->slot);
    sd_ctx_dealloc(ctx, t, sizeof *t);
}

/* The instruction for e, whose children all have slots in map: into *in
 * (the pairs of a sum or a product appended to *args).  0, or -1 with the
 * error in the context (or none: out of memory). */
static int lower_node(sd_ctx *ctx, sd__tape *t, sd_memo *map, const sd_expr *e, tape_ins *in,
                      tape_arg **args, size_t *acap)
{
    sd_kind k = sd_expr_kind(e);
    size_t found_buf = 0; /* for map_find */
    switch (k) {
    case SD_NUM:
    case SD_REAL:
    case SD_CONST:
        in->op = OP_CONST;
        in->c = sd_expr_number_to_double(e);
        break;
    case SD_SYM:
        sd_ctx_error(ctx, SD_EINVAL, "unknown symbol '%s'", sd_expr_name(e));
        return -1;
    case SD_FUNC:
        in->op = OP_FUNC;
        in->fn = (int)sd_expr_fn(e);
        in->a = *map_find(map, sd_expr_fn_arg(e));
        break;
    case SD_POW:
        in->op = OP_POW;
        in->a = *map_find(map, sd_expr_pow_base(e));
        in->b = *map_find(map, sd_expr_pow_exp(e));
        break;
    case SD_ADD:
    case SD_MUL: {
        size_t np = sd_expr_npairs(e), j;
        in->op = k == SD_ADD ? OP_ADD : OP_MUL;
        in->c = sd_expr_number_to_double(sd_expr_coef(e));
        in->p0 = t->nargs;
        in->np = np;
        if (grow(ctx, (void **)args, acap, t->nargs + np, sizeof **args) != 0) {
            return -1;
        }
        for (j = 0; j < np; j++) {
            (*args)[t->nargs].k = sd_expr_number_to_double(sd_expr_pair_num(e, j));
            (*args)[t->nargs++].slot = *map_find(map, sd_expr_pair_expr(e, j));
        }
        break;
    }
    }
    return 0;
}

sd__tape *sd__tape_new(sd_ctx *ctx, size_t ninputs, sd_expr *const *inputs, size_t nroots,
                       sd_expr *const *roots)
{
    sd__tape *t;
    sd_memo map;
    size_t found_buf = 0;
    frame *stack = NULL;
    size_t scap = 0, sp = 0, icap = 0, acap = 0, r, i;
    tape_ins *ins = NULL;
    tape_arg *args = NULL;
    int ok = 1;

    if (!ctx)
        return NULL;
    t = sd_ctx_alloc(ctx, sizeof *t);
    if (!t)
        return NULL;
    memset(t, 0, sizeof *t);
    t->ctx = ctx;
    t->ninputs = ninputs;
    t->nslots = ninputs;
    t->nroots = nroots;
    sd__memo_init(&map);
    t->root_slot = sd_ctx_alloc(ctx, (nroots ? nroots : 1) * sizeof *t->root_slot);
    if (!t->root_slot) {
        t->nroots = 0;
        sd__tape_free(t);
        return NULL;
    }
    for (i = 0; i < ninputs && ok; i++)
        if (!map_find(&map, inputs[i]) && map_put(ctx, &map, inputs[i], i) != 0)
            ok = 0;

    for (r = 0; r < nroots && ok; r++) {
        size_t *found;
        if (!roots[r]) {
            t->root_slot[r] = SIZE_MAX;
            continue;
        }
        if ((found = map_find(&map, roots[r])) != NULL) {
            t->root_slot[r] = *found;
            continue;
        }
        if (grow(ctx, (void **)&stack, &scap, 1, sizeof *stack) != 0) {
            ok = 0;
            break;
        }
        sp = 0;
        stack[sp].e = roots[r];
        stack[sp++].next = 0;
        while (sp > 0 && ok) {
            frame *f = &stack[sp - 1];
            const sd_expr *e = f->e;
            tape_ins in;
            if (f->next < nchildren(e)) {
                sd_expr *c = child(e, f->next++);
                if (map_find(&map, c))
                    continue;
                if (grow(ctx, (void **)&stack, &scap, sp + 1, sizeof *stack) != 0) {
                    ok = 0;
                    break;
                }
                stack[sp].e = c;
                stack[sp++].next = 0;
                continue;
            }
            /* All children have slots: emit e. */
            memset(&in, 0, sizeof in);
            in.dst = t->nslots;
            if (lower_node(ctx, t, &map, e, &in, &args, &acap) != 0) {
                ok = 0;
                break;
            }
            if (grow(ctx, (void **)&ins, &icap, t->nins + 1, sizeof *ins) != 0 ||
                map_put(ctx, &map, e, t->nslots) != 0) {
                ok = 0;
                break;
            }
            ins[t->nins++] = in;
            t->nslots++;
            sp--;
        }
        if (ok)
            t->root_slot[r] = *map_find(&map, roots[r]);
    }
    sd_ctx_dealloc(ctx, stack, scap * sizeof *stack);
    sd__memo_free(ctx, &map);
    /* Shrink to the exact sizes so that free knows them. */
    if (ok && t->nins)
        ins = sd_ctx_realloc(ctx, ins, icap * sizeof *ins, t->nins * sizeof *ins);
    else if (ins) {
        sd_ctx_dealloc(ctx, ins, icap * sizeof *ins);
        ins = NULL;
    }
    if (ok && t->nargs)
        args = sd_ctx_realloc(ctx, args, acap * sizeof *args, t->nargs * sizeof *args);
    else if (args) {
        sd_ctx_dealloc(ctx, args, acap * sizeof *args);
        args = NULL;
    }
    t->ins = ins;
    t->args = args;
    if (!ok || (t->nins && !ins) || (t->nargs && !args)) {
        if (!ins)
            t->nins = 0;
        if (!args)
            t->nargs = 0;
        sd__tape_free(t);
        return NULL;
    }
    t->slot = sd_ctx_alloc(ctx, (t->nslots ? t->nslots : 1) * sizeof *t->slot);
    if (!t->slot) {
        sd__tape_free(t);
        return NULL;
    }
    if (!t->nslots)
        t->nslots = 1;
    return t;
}

size_t sd__tape_size(const sd__tape *t)
{
    return t ? t->nins : 0;
}

/* x^k for an exponent that is an exact small integer or half-integer by
 * multiplications (and one sqrt), else by pow. */
static double power(double x, double k)
{
    double ak = fabs(k), r = 1.0, b = x;
    unsigned long e;
    if (ak <= 64 && ak == floor(ak)) {
        e = (unsigned long)ak;
    } else if (ak <= 64 && 2 * ak == floor(2 * ak)) {
        e = (unsigned long)(ak - 0.5);
        r = sqrt(x);
    } else {
        return pow(x, k);
    }
    while (e) {
        if (e & 1)
            r *= b;
        b *= b;
        e >>= 1;
    }
    return k < 0 ? 1.0 / r : r;
}

static double apply_fn(int fn, double x)
{
    switch ((sd_fn)fn) {
    case SD_FN_SIN: return sin(x);
    case SD_FN_COS: return cos(x);
    case SD_FN_TAN: return tan(x);
    case SD_FN_EXP: return exp(x);
    case SD_FN_LOG: return log(x);
    case SD_FN_SQRT: return sqrt(x);
    case SD_FN_ABS: return fabs(x);
    case SD_FN_SIGN: return x > 0 ? 1.0 : x < 0 ? -1.0 : 0.0;
    case SD_FN_COUNT: break;
    }
    return NAN;
}

void sd__tape_eval(sd__tape *t, const double *in, double *out)
{
    double *s = t->slot;
    size_t i, r;
    for (i = 0; i < t->ninputs; i++)
        s[i] = in[i];
    for (i = 0; i < t->nins; i++) {
        const tape_ins *p = &t->ins[i];
        const tape_arg *a = t->args + p->p0;
        double v;
        size_t j;
        switch (p->op) {
        case OP_CONST: v = p->c; break;
        case OP_FUNC: v = apply_fn(p->fn, s[p->a]); break;
        case OP_POW: v = pow(s[p->a], s[p->b]); break;
        case OP_ADD:
            v = p->c;
            for (j = 0; j < p->np; j++)
                v += a[j].k * s[a[j].slot];
            break;
        default:
            v = p->c;
            for (j = 0; j < p->np; j++)
                v *= a[j].k == 1.0 ? s[a[j].slot] : power(s[a[j].slot], a[j].k);
            break;
        }
        s[p->dst] = v;
    }
    for (r = 0; r < t->nroots; r++)
        out[r] = t->root_slot[r] == SIZE_MAX ? 0.0 : s[t->root_slot[r]];
}
