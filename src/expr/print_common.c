/* print_common.c -- helpers shared by the printers (see print_common.h). */
#include "print_common.h"

#include <math.h>
#include <string.h>

void sd__ncoef_split(const sd_expr *num, sd__ncoef *k)
{
    memset(k, 0, sizeof *k);
    if (num->kind == SD_REAL) {
        k->real = 1;
        k->neg = num->u.r < 0;
        k->r = fabs(num->u.r);
    } else {
        int64_t n = num->u.q.num;
        k->neg = n < 0;
        k->mag = n < 0 ? (uint64_t)0 - (uint64_t)n : (uint64_t)n;
        k->den = num->u.q.den;
    }
}

void sd__term_pairs(const sd_expr *t, sd__plist *p)
{
    if (t->kind == SD_MUL) {
        p->n = t->n;
        p->a = t->u.v.a;
        p->c = t->u.v.c;
    } else {
        p->n = 1;
        p->a = NULL;
        p->c = NULL;
    }
}

void sd__pair_exp(const sd__plist *p, size_t i, sd__ncoef *x)
{
    if (p->c) {
        sd__ncoef_split(p->c[i], x);
    } else {
        memset(x, 0, sizeof *x);
        x->mag = 1;
        x->den = 1;
    }
}
