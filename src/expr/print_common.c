/* print_common.c -- the printers' one walk and shared helpers (see
 * print_common.h). */
#include "print_common.h"
#include "print_opts.h"

#include <math.h>
#include <string.h>

/* Expressions built by the library are shallow; the bound only keeps a
 * pathological, programmatically nested input from exhausting the stack. */
#define PRINT_MAX_DEPTH 1000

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

int sd__print_sign_apart(const sd__printer *P, const sd__ncoef *k)
{
    return k->neg && !(P->sx->min_sign_in_mag && sd__ncoef_is_min(k));
}

int sd__print_number_prec(const sd__printer *P, const sd__ncoef *k)
{
    int prec = P->sx->mag_prec ? P->sx->mag_prec(k) : P_ATOM;
    if (sd__print_sign_apart(P, k) && prec > P_NEG) prec = P_NEG;
    return prec;
}

void sd__print_number(sd__printer *P, const sd_expr *e, int need)
{
    sd__ncoef k;
    int par;
    sd__ncoef_split(e, &k);
    par = sd__print_number_prec(P, &k) < need;
    sd__print_open(P, par);
    if (sd__print_sign_apart(P, &k)) sd_buf_putn(P->b, "-", 1);
    P->sx->mag(P, &k);
    sd__print_close(P, par);
}

void sd__print_group(sd__printer *P, const sd_expr *e)
{
    sd_buf_puts(P->b, P->sx->open);
    sd__print_expr(P, e, 0);
    sd_buf_puts(P->b, P->sx->close);
}

static void print_add(sd__printer *P, const sd_expr *e, int need)
{
    size_t i;
    int first = 1;
    int par = need > P_ADD;
    const sd_expr *c0 = e->u.v.coef;
    sd__print_open(P, par);
    /* The constant leads the sum with its sign as the sum's first operator,
     * also in C, where a lone negative literal is parenthesised. */
    if (!(c0->kind == SD_NUM && c0->u.q.num == 0)) {
        sd__print_number(P, c0, 0);
        first = 0;
    }
    for (i = 0; i < e->n; i++) {
        sd__ncoef k;
        sd__plist p;
        const sd_expr *t = e->u.v.a[i];
        sd__ncoef_split(e->u.v.c[i], &k);
        sd__term_pairs(t, &p);
        if (t->kind == SD_MUL && !sd_expr_is_one(t->u.v.coef)) {
            /* not canonical: keep the term's own coefficient visible */
            p.n = 1;
            p.a = NULL;
            p.c = NULL;
        }
        if (sd__print_sign_apart(P, &k)) {
            sd_buf_puts(P->b, first ? "-" : " - ");
            k.neg = 0;
        } else if (!first) {
            sd_buf_puts(P->b, " + ");
        }
        P->sx->product(P, &k, t, &p, P_MUL);
        first = 0;
    }
    sd__print_close(P, par);
}

void sd__print_expr(sd__printer *P, const sd_expr *e, int need)
{
    if (P->st != SD_OK) return;
    if (++P->depth > PRINT_MAX_DEPTH) {
        P->st = sd_ctx_error(P->b->ctx, SD_EINVAL,
                             "expression nested too deeply to print (more than %d levels)",
                             PRINT_MAX_DEPTH);
        return;
    }
    switch ((sd_kind)e->kind) {
    case SD_NUM:
    case SD_REAL:
        if (P->sx->number) P->sx->number(P, e, need);
        else sd__print_number(P, e, need);
        break;
    case SD_CONST:
    case SD_SYM: P->sx->name(P, e); break;
    case SD_FUNC: P->sx->func(P, e); break;
    case SD_POW: P->sx->power(P, e, need); break;
    case SD_MUL: {
        sd__ncoef k;
        sd__plist p;
        sd__ncoef_split(e->u.v.coef, &k);
        sd__term_pairs(e, &p);
        P->sx->product(P, &k, e, &p, need);
        break;
    }
    case SD_ADD: print_add(P, e, need); break;
    }
    P->depth--;
}

sd_status sd__print_run(sd_buf *buf, const sd_expr *e, const sd__syntax *sx, const void *ud,
                        const char *who)
{
    sd__printer P;
    if (!buf) return SD_EINVAL;
    if (!e) return sd_ctx_error(buf->ctx, SD_EINVAL, "%s: NULL expression", who);
    P.b = buf;
    P.sx = sx;
    P.ud = ud;
    P.depth = 0;
    P.st = SD_OK;
    sd__print_expr(&P, e, 0);
    if (P.st != SD_OK) return P.st;
    if (buf->failed) return SD_ENOMEM;
    return SD_OK;
}

int sd__print_latex(sd_ctx *ctx, const sd_print_opts *opts, const char *who)
{
    if (!opts || opts->format == SD_FORMAT_TEXT) return 0;
    if (opts->format == SD_FORMAT_LATEX) return 1;
    sd_ctx_error(ctx, SD_EINVAL, "%s: unknown format %d (SD_FORMAT_TEXT or SD_FORMAT_LATEX)", who,
                 (int)opts->format);
    return -1;
}
