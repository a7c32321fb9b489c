/*
 * src/ident/emit_beta.c -- sd_base_emit_beta: one base parameter as a
 * textbook writes it, the one printer of beta for `symdyn base` and
 * `symdyn text/latex --base` (and for users who list beta themselves).
 */
#include <stdio.h>
#include <string.h>

#include "symdyn/ident.h"
#include "expr/print_opts.h"

/* A coefficient of K (positive): exact decimals where the rational is one,
 * as a textbook prints a length squared (0.18645124, not 4661281/25000000). */
static void put_coef(sd_buf *b, sd_expr *c, int latex)
{
    if (sd_expr_kind(c) == SD_NUM) {
        int64_t num, den, d2;
        int digits = 0;
        sd_expr_num_value(c, &num, &den);
        d2 = den;
        while (d2 % 10 == 0) d2 /= 10, digits++;
        while (d2 % 2 == 0 && digits < 18) d2 /= 2, digits++;
        while (d2 % 5 == 0 && digits < 18) d2 /= 5, digits++;
        if (d2 == 1 && den > 1 && digits <= 18) {
            /* num/den = num * (10^digits/den) / 10^digits, exactly */
            int64_t scale = 1, ip, fp;
            int i;
            char frac[32];
            for (i = 0; i < digits; i++) scale *= 10;
            if (scale / den <= INT64_MAX / (num < 0 ? -num : num)) {
                int64_t v = num * (scale / den), a = v < 0 ? -v : v;
                ip = a / scale, fp = a % scale;
                snprintf(frac, sizeof frac, "%0*lld", digits, (long long)fp);
                for (i = digits; i > 1 && frac[i - 1] == '0'; i--) frac[i - 1] = 0;
                sd_buf_printf(b, "%s%lld.%s", v < 0 ? "-" : "", (long long)ip, frac);
                return;
            }
        }
    }
    if (sd_expr_kind(c) == SD_ADD) sd_buf_puts(b, latex ? "\\left(" : "(");
    if (latex) sd_print_latex(c, b);
    else sd_print_text(c, b);
    if (sd_expr_kind(c) == SD_ADD) sd_buf_puts(b, latex ? "\\right)" : ")");
}

/* |c| into *a; 1 if c is negative (a negative number or a product with a
 * negative coefficient, printed as " - " and its negation) */
static int split_sign(sd_ctx *ctx, sd_expr *c, sd_expr **a)
{
    int neg = sd_expr_is_negative_number(c) ||
              (sd_expr_kind(c) == SD_MUL && sd_expr_is_negative_number(sd_expr_coef(c)));
    *a = neg ? sd_expr_neg(ctx, c) : c;
    return neg;
}

/* LaTeX rows of beta break before a term that would take the line past
 * this many characters of the text form (about the printed width): a PUMA beta with
 * five link masses does not fit one line of a page. */
#define BETA_LATEX_WIDTH 60

/* Row j of K times pi; order[] and done[] are nstd work arrays. */
static void put_beta(sd_buf *out, const sd_base *B, size_t j, int latex, size_t *order,
                     unsigned char *done)
{
    const sd_regressor *r = B->reg;
    sd_expr *const *K = B->K + j * B->nstd;
    size_t k, i, i2, nt = 0, width = 0;
    /* the parameter beta_j is named after first, as a textbook writes
     * Izz_2 - a2^2 (m_2 + ...), then model order */
    order[0] = B->cols[j];
    for (k = 0, i = 1; k < B->nstd; k++)
        if (k != B->cols[j]) order[i++] = k;
    for (i = 0; i < B->nstd; i++) {
        sd_expr *a, *a2;
        int neg, grouped = 0, first = 1;
        k = order[i];
        if (done[k] || sd_expr_is_zero(K[k])) continue;
        neg = split_sign(r->ctx, K[k], &a);
        if (!sd_expr_is_one(a))
            for (i2 = i + 1; i2 < B->nstd && !grouped; i2++) {
                size_t k2 = order[i2];
                grouped = !done[k2] && !sd_expr_is_zero(K[k2]) && (split_sign(r->ctx, K[k2], &a2), a2 == a);
            }
        if (latex && nt) {
            /* the term's width: its coefficient (as text) and first name */
            size_t at = out->len, w;
            if (!sd_expr_is_one(a)) put_coef(out, a, 0);
            w = out->len - at + strlen(r->names[k]) + 3;
            out->len = at;
            if (out->data) out->data[at] = 0;
            if (width + w > BETA_LATEX_WIDTH) {
                sd_buf_puts(out, " \\\\\n&\\quad");
                width = 0;
            }
        }
        sd_buf_puts(out, nt ? (neg ? " - " : " + ") : (neg ? "-" : ""));
        if (!sd_expr_is_one(a)) {
            size_t at = out->len;
            put_coef(out, a, latex);
            width += out->len - at;
            sd_buf_puts(out, latex ? " " : "*");
        }
        if (grouped) sd_buf_puts(out, "(");
        for (i2 = i; i2 < B->nstd; i2++) {
            size_t k2 = order[i2];
            int neg2;
            if (done[k2] || sd_expr_is_zero(K[k2])) continue;
            neg2 = split_sign(r->ctx, K[k2], &a2);
            if (a2 != a || (!grouped && k2 != k)) continue;
            done[k2] = 1;
            if (!first) {
                if (latex && width + strlen(r->names[k2]) + 3 > BETA_LATEX_WIDTH) {
                    sd_buf_puts(out, " \\\\\n&\\qquad");
                    width = 0;
                }
                sd_buf_puts(out, neg2 != neg ? " - " : " + ");
            }
            first = 0;
            if (latex) sd_print_latex(r->sym[k2], out);
            else sd_buf_puts(out, r->names[k2]);
            width += strlen(r->names[k2]) + 3;
        }
        if (grouped) sd_buf_puts(out, ")");
        nt++;
    }
    if (!nt) sd_buf_puts(out, "0");
}

sd_status sd_base_emit_beta(const sd_base *b, size_t j, const sd_print_opts *opts, sd_buf *buf)
{
    sd_ctx *ctx;
    size_t *order;
    unsigned char *done;
    size_t n;
    int latex;
    if (!b || !buf) return SD_EINVAL;
    ctx = b->reg->ctx;
    if ((latex = sd__print_latex(ctx, opts, "sd_base_emit_beta")) < 0) return SD_EINVAL;
    if (j >= b->nbase)
        return sd_ctx_error(ctx, SD_EINVAL, "sd_base_emit_beta: no base parameter %zu (of %zu)", j,
                            b->nbase);
    n = b->nstd ? b->nstd : 1;
    order = sd_ctx_alloc(ctx, n * sizeof *order);
    done = sd_ctx_alloc(ctx, n);
    if (order && done) {
        memset(done, 0, n);
        put_beta(buf, b, j, latex, order, done);
    }
    if (done) sd_ctx_dealloc(ctx, done, n);
    if (order) sd_ctx_dealloc(ctx, order, n * sizeof *order);
    if (buf->failed && sd_ctx_status(ctx) == SD_OK) return SD_ENOMEM;
    return sd_ctx_status(ctx);
}
