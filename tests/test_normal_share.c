/* tests/test_normal_share.c -- the normal forms shared between calls
 * (normal.c, "Swelled normal forms" and sd__normal_bounded_n) and between
 * the candidate forms of forms.c (one whole normal form stands for the
 * others; those of V and tau by way of C qd and M qdd + V + G + D) change
 * no result: every model derived with them and with every normal form
 * computed on its own, in full, gives the same M, C, G, V, tau, T, U and L
 * node for node (the two runs in contexts of their own); the 7-joint arms are left out for time (the bench's rows and the
 * golden files cover them).  Planar chains of 8 links, whose frame entries swell past the
 * bound of the composition, are where the records are used. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "symdyn/symdyn.h"
#include "expr/expr_internal.h"
#include "test.h"
#include "model_list.h"

typedef struct derived {
    sd_ctx *ctx;
    sd_model *m;
    sd_dynamics *d;
} derived;

/* The model (path, or text when path is NULL) derived in a context of its
 * own, with sharing off or on; 1 on success. */
static int derive(derived *r, const char *path, const char *text, int share_off)
{
    memset(r, 0, sizeof *r);
    r->ctx = sd_ctx_new(NULL, NULL);
    if (!r->ctx) return 0;
    r->ctx->normal_share_off = share_off;
    r->m = path ? sd_model_load(r->ctx, path) : sd_model_read(r->ctx, "chain", text, strlen(text));
    if (r->m) r->d = sd_model_derive(r->m, NULL);
    if (!r->d) fprintf(stderr, "%s: %s\n", path ? path : "chain", sd_ctx_errmsg(r->ctx));
    return r->d != NULL;
}

static void release(derived *r)
{
    sd_dynamics_free(r->d);
    sd_model_free(r->m);
    sd_ctx_free(r->ctx);
}

/* Printing would expand the DAGs: equal structural hashes, DAG sizes and
 * structural order across the two contexts instead. */
static int same(sd_ctx *ctx_a, const sd_expr *a, sd_ctx *ctx_b, const sd_expr *b)
{
    return a && b && a->hash == b->hash && sd_expr_cmp(a, b) == 0 &&
           sd_expr_dag_size(ctx_a, a) == sd_expr_dag_size(ctx_b, b);
}

static int same_n(const derived *x, const derived *y, size_t n, sd_expr *const *a, sd_expr *const *b)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (!same(x->ctx, a[i], y->ctx, b[i])) return 0;
    return 1;
}

static void check_same(const char *path, const char *text, const char *label)
{
    derived on, off;
    int ok_on = derive(&on, path, text, 0), ok_off = derive(&off, path, text, 1);
    CHECK_MSG(ok_on && ok_off, "%s: derived", label);
    if (ok_on && ok_off) {
        size_t n = on.d->n;
        CHECK_MSG(same_n(&on, &off, n * n, on.d->M, off.d->M), "%s: M differs", label);
        CHECK_MSG(same_n(&on, &off, n * n, on.d->C, off.d->C), "%s: C differs", label);
        CHECK_MSG(same_n(&on, &off, n, on.d->G, off.d->G), "%s: G differs", label);
        CHECK_MSG(same_n(&on, &off, n, on.d->V, off.d->V), "%s: V differs", label);
        CHECK_MSG(same_n(&on, &off, n, on.d->tau, off.d->tau), "%s: tau differs", label);
        CHECK_MSG(same(on.ctx, on.d->T, off.ctx, off.d->T) && same(on.ctx, on.d->U, off.ctx, off.d->U), "%s: T or U differs", label);
        CHECK_MSG(same(on.ctx, on.d->L, off.ctx, off.d->L), "%s: L differs", label);
    }
    release(&on);
    release(&off);
}

TEST(every_model)
{
    char *names[MODEL_LIST_MAX];
    size_t n = model_list(names), i;
    CHECK(n > 10);
    for (i = 0; i < n; i++) {
        /* the 7-joint arms take seconds without sharing: the chains below
         * swell more */
        if (!strstr(names[i], "panda") && !strstr(names[i], "kuka")) check_same(names[i], NULL, names[i]);
        free(names[i]);
    }
}

/* A planar chain of n links, relative angles, masses at the link ends
 * (rigid = 0) or bodies with their centre mid-link (rigid = 1). */
static void chain_text(char *buf, size_t cap, int n, int rigid)
{
    size_t len = (size_t)snprintf(buf, cap, "model chain\nparam g\ngravity 0, -g, 0\n");
    int i;
    for (i = 1; i <= n && len < cap; i++) {
        char parent[16];
        snprintf(parent, sizeof parent, i == 1 ? "world" : "f%d", i - 1);
        len += (size_t)snprintf(buf + len, cap - len,
                                "coord q%d revolute\nparam m%d l%d I%d\n"
                                "frame f%d parent %s : rotz(q%d) transx(l%d)\n",
                                i, i, i, i, i, parent, i, i);
        if (len >= cap) break;
        if (rigid)
            len += (size_t)snprintf(buf + len, cap - len,
                                    "body b%d frame f%d mass m%d com -l%d/2, 0, 0 inertia I%d, I%d, I%d, 0, 0, 0\n",
                                    i, i, i, i, i, i, i);
        else
            len += (size_t)snprintf(buf + len, cap - len, "body b%d frame f%d mass m%d\n", i, i, i);
    }
}

/* The bench's small chains, where the candidates' normal forms are all
 * computed whole (chain5-pm: 4 of its 5 are the same polynomial). */
TEST(small_chains)
{
    static char buf[8192];
    char label[32];
    int n, rigid;
    for (rigid = 0; rigid < 2; rigid++)
        for (n = 2; n <= 5; n++) {
            chain_text(buf, sizeof buf, n, rigid);
            snprintf(label, sizeof label, "chain%d-%s", n, rigid ? "rl" : "pm");
            check_same(NULL, buf, label);
        }
}

TEST(long_chains)
{
    static char buf[8192];
    chain_text(buf, sizeof buf, 8, 0);
    check_same(NULL, buf, "chain8-pm");
    chain_text(buf, sizeof buf, 8, 1);
    check_same(NULL, buf, "chain8-rl");
}

int main(void)
{
    RUN(every_model);
    RUN(small_chains);
    RUN(long_chains);
    return TEST_REPORT();
}
