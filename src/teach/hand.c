/*
 * hand.c -- reads a person's hand derivation: lines of the text syntax
 * (`tau[1] = ...`, `M[1,2] = ...`) through the expression parser sd_parse,
 * and LaTeX as people write it through the reader below.
 *
 * The LaTeX reader works on a copy of the text in which everything that is
 * not mathematics is blanked (comments, prose outside $...$ when the text
 * has delimiters, the premises before a \longrightarrow), so that every
 * offset is still the offset in the person's file and messages point at
 * what they wrote.
 *
 * Names: a letter, a Greek letter (\theta) or \ell (read as l), with an
 * optional subscript, dotted or not, is looked up in the model as
 * base+subscript and base_subscript (\theta_1 and \theta_{1} -> theta1 or
 * theta_1), +_dot/_ddot for \dot/\ddot.  A run of letters is a product of
 * one-letter names (m g l) unless a longer prefix is one of the model's names.
 * Names the model does not have: \tau, u, F, f, Q stand for the generalized
 * force (subscript: which coordinate); M_{ij}, C_{ij}, G_i, D_i, V_i and T
 * (K), U (P), L (\mathcal{L}) for entries.  They become placeholder symbols
 * with names no model can have ("__h..."), resolved once an equation is read.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "teach/hand_read.h"

/* ------------------------------------------------------------------------ */
/* Masking: what is not mathematics becomes blanks                           */

static void blank_delim(hr *R, size_t a, size_t b)
{
    sd__hand_blank(R, a, b);
    if (a < R->len) R->t[a] = END_MARK;
}

/* In a math region [a, b), the premises before an arrow go: in
 * `A \longrightarrow B` only B is read.  Rows (\\) are separate. */
static void drop_premises(hr *R, size_t a, size_t b)
{
    size_t i, s = a;
    for (i = a; i < b; i++) {
        if (sd__hand_at_newrow(R, i)) {
            s = i + 2;
            i++;
        } else if (R->t[i] == '\\' && sd__hand_cmd_in(R, i, sd__hand_arrows)) {
            size_t e = i + 1 + sd__hand_cmd_len(R, i);
            sd__hand_blank(R, s, e);
            s = e;
            i = e - 1;
        }
    }
}

static const char *const MATH_ENVS[] = {"align", "align*", "aligned", "equation",
                                        "equation*", "gather", "gather*", "gathered",
                                        "split", "multline", "multline*", "eqnarray",
                                        "eqnarray*", "displaymath", NULL};

void sd__hand_mask_math(hr *R)
{
    size_t i = 0, start = 0;
    int mode = 0; /* 0 outside, 1 $, 2 $$, 3 \[, 4 environment */
    char env[32], name[32];
    int has_delims = 0;
    for (i = 0; i < R->len; i++)
        if (R->t[i] == '$' || (R->t[i] == '\\' && i + 1 < R->len && R->t[i + 1] == '['))
            has_delims = 1;
    if (!has_delims) {
        drop_premises(R, 0, R->len);
        return;
    }
    env[0] = 0;
    for (i = 0; i < R->len;) {
        size_t tl;
        if (mode == 0) {
            if (R->t[i] == '$') {
                mode = i + 1 < R->len && R->t[i + 1] == '$' ? 2 : 1;
                blank_delim(R, i, i + (size_t)mode);
                i += (size_t)mode;
                start = i;
            } else if (R->t[i] == '\\' && i + 1 < R->len && R->t[i + 1] == '[') {
                blank_delim(R, i, i + 2);
                i += 2;
                start = i;
                mode = 3;
            } else if ((tl = sd__hand_env_tag(R, i, "begin", name, sizeof name)) != 0 &&
                       sd__hand_in_list(name, MATH_ENVS)) {
                strcpy(env, name);
                start = i;
                i += tl;
                mode = 4;
            } else if (R->t[i] == '\\' && i + 1 < R->len) {
                sd__hand_blank(R, i, i + 2);
                i += 2;
            } else {
                sd__hand_blank(R, i, i + 1);
                i++;
            }
            continue;
        }
        if ((mode == 1 && R->t[i] == '$') ||
            (mode == 2 && R->t[i] == '$' && i + 1 < R->len && R->t[i + 1] == '$') ||
            (mode == 3 && R->t[i] == '\\' && i + 1 < R->len && R->t[i + 1] == ']')) {
            size_t dl = mode == 1 ? 1 : 2;
            drop_premises(R, start, i);
            blank_delim(R, i, i + dl);
            i += dl;
            mode = 0;
            continue;
        }
        if (mode == 4 && (tl = sd__hand_env_tag(R, i, "end", name, sizeof name)) != 0 &&
            strcmp(name, env) == 0) {
            drop_premises(R, start, i);
            i += tl;
            mode = 0;
            continue;
        }
        if (R->t[i] == '\\' && i + 1 < R->len) {
            i += 2; /* \$ and \\ are not delimiters */
            continue;
        }
        i++;
    }
    if (mode != 0) drop_premises(R, start, R->len);
}

static int cmp_items(const void *x, const void *y)
{
    const hand_item *a = x, *b = y;
    return a->off < b->off ? -1 : a->off > b->off;
}

sd_status sd__hand_read(sd_ctx *ctx, const sd_model *m, const char *path, const char *text,
                        size_t len, hand_list *out)
{
    hr R;
    sd_status st = SD_OK;
    memset(&R, 0, sizeof R);
    memset(out, 0, sizeof *out);
    R.ctx = ctx;
    R.m = m;
    R.n = sd_model_ncoords(m);
    R.path = path ? path : "<hand>";
    R.orig = text ? text : "";
    R.len = text ? len : 0;
    R.out = out;
    R.lc_line = R.lc_col = 1;
    if (R.len > HAND_MAX_LEN) {
        sd__hand_herr(&R, 0, "input larger than %zu bytes", HAND_MAX_LEN);
        return SD_EPARSE;
    }
    R.t = sd_ctx_alloc(ctx, R.len + 1);
    if (!R.t) return SD_ENOMEM;
    R.ph = sd_ctx_alloc(ctx, HAND_MAX_PH * sizeof *R.ph);
    if (!R.ph) {
        sd_ctx_dealloc(ctx, R.t, R.len + 1);
        return SD_ENOMEM;
    }
    if (R.len) memcpy(R.t, R.orig, R.len);
    R.t[R.len] = 0;
    if (sd__hand_text_lines(&R)) goto fail;
    sd__hand_mask_math(&R);
    for (;;) {
        sd__hand_skip_separators(&R);
        if (R.pos >= R.len) break;
        size_t end, k;
        int newline = 0;
        R.ended_by_newline = 0;
        if (sd__hand_parse_statement(&R)) goto fail;
        newline = R.ended_by_newline;
        end = R.pos;
        if (!sd__hand_skip_separators(&R))
            for (k = end; k < R.pos; k++) newline |= R.t[k] == '\n';
        else
            newline = 1;
        if (!newline && R.pos < R.len) {
            char d[40];
            sd__hand_describe(&R, R.pos, d, sizeof d);
            sd__hand_herr(&R, R.pos,
                          "unexpected %s after the equation (expected '\\\\', ',', '.' or "
                          "the end of the formula)",
                          d);
            goto fail;
        }
    }
    if (out->n == 0) {
        sd__hand_herr(&R, 0,
                      "no equation found (expected e.g. `\\tau_1 = ...`, `... = \\tau_1` or "
                      "`tau[1] = ...`)");
        goto fail;
    }
    qsort(out->v, out->n, sizeof *out->v, cmp_items);
    sd_ctx_dealloc(ctx, R.t, R.len + 1);
    sd_ctx_dealloc(ctx, R.defs, R.capdefs * sizeof *R.defs);
    sd_ctx_dealloc(ctx, R.ph, HAND_MAX_PH * sizeof *R.ph);
    return SD_OK;
fail:
    st = sd_ctx_status(ctx) != SD_OK ? sd_ctx_status(ctx) : SD_EPARSE;
    sd_ctx_dealloc(ctx, R.t, R.len + 1);
    sd_ctx_dealloc(ctx, R.defs, R.capdefs * sizeof *R.defs);
    sd_ctx_dealloc(ctx, R.ph, HAND_MAX_PH * sizeof *R.ph);
    sd__hand_list_free(ctx, out);
    return st;
}

int sd__teach_grow(sd_ctx *ctx, void **v, size_t *cap, size_t need, size_t elem)
{
    size_t nc = *cap ? *cap : 16;
    void *nv;
    if (need <= *cap) return 0;
    while (nc < need) nc *= 2;
    nv = sd_ctx_realloc(ctx, *v, *cap * elem, nc * elem);
    if (!nv) return -1;
    *v = nv;
    *cap = nc;
    return 0;
}

void sd__hand_list_free(sd_ctx *ctx, hand_list *l)
{
    if (!l) return;
    sd_ctx_dealloc(ctx, l->v, l->cap * sizeof *l->v);
    memset(l, 0, sizeof *l);
}
