/*
 * verify.c -- compares a person's hand derivation (read by hand*.c) with the
 * library's, and says what is wrong in terms of their equation.
 *
 * Both sides go to the trigonometric normal form (sd_expr_normal), where
 * equal expressions are equal nodes.  If the difference is 0 the entry is
 * OK.  Otherwise each side is split into monomials and every monomial into
 * its "state part" (the factors with coordinates, velocities and
 * accelerations: q2_ddot*sin(q2)) and its coefficient (numbers and
 * parameters: -l*m2).  Comparing the coefficients state part by state part
 * gives the missing terms, the extra ones, those with the wrong sign and
 * those with a wrong coefficient.  An extra and a missing term with the same
 * coefficient and the same trigonometric factors are one wrong term (q1_ddot
 * written for q2_ddot, q1_dot for q1_ddot).  Sums of terms of one kind are
 * printed through sd_expr_compact, so that c1 c2 - s1 s2 reads cos(q1 + q2)
 * again.  In an equation of motion each term is attributed by its degree:
 * an acceleration -> M, quadratic in the velocities -> C qd, no velocity ->
 * G, linear in the velocities -> friction (D).
 */
#include <stdio.h>
#include <string.h>

#include "symdyn/teach.h"
#include "expr/readfile.h"
#include "teach/teach_internal.h"

enum { CAT_M, CAT_C, CAT_G, CAT_D, CAT_VEL, CAT_NONE, NCAT };
static const char *const CAT_NAME[NCAT] = {"M", "C q̇", "G", "friction",
                                           "linear in the velocities", ""};

enum { RS_AGREE, RS_MISSING, RS_EXTRA, RS_SIGN, RS_COEF, RS_DONE };

typedef struct row {
    sd_expr *state, *trig; /* state part; its factors without velocities */
    sd_expr *cp, *cq;      /* coefficient written / derived */
    int cat, st;
} row;

typedef struct vr {
    const sd_dynamics *d;
    sd_ctx *ctx;
    sd_expr **state; /* q, qd, qdd of every coordinate */
    size_t nstate;
    row *rows;
    size_t nrows, cap;
    int latex;
    sd_buf *out;
    size_t ndiff;
} vr;

static int is_motion_sym(const vr *V, const sd_expr *e)
{
    size_t i;
    for (i = 0; i < V->d->n; i++)
        if (e == V->d->qd[i] || e == V->d->qdd[i]) return 1;
    return 0;
}

static int depends_on_state(vr *V, const sd_expr *e)
{
    size_t k;
    for (k = 0; k < V->nstate; k++)
        if (sd_expr_has(V->ctx, e, V->state[k])) return 1;
    return 0;
}

static row *find_row(vr *V, sd_expr *state)
{
    size_t k;
    for (k = 0; k < V->nrows; k++)
        if (V->rows[k].state == state) return &V->rows[k];
    if (sd__teach_grow(V->ctx, (void **)&V->rows, &V->cap, V->nrows + 1, sizeof *V->rows))
        return NULL;
    memset(&V->rows[V->nrows], 0, sizeof V->rows[0]);
    V->rows[V->nrows].state = state;
    return &V->rows[V->nrows++];
}

/* Adds the monomial k * term of side `written` (1) or derived (0). */
static int add_monomial(vr *V, sd_expr *k, sd_expr *term, int written)
{
    sd_ctx *ctx = V->ctx;
    sd_expr *state = sd_expr_int(ctx, 1), *trig = sd_expr_int(ctx, 1), *coef = k;
    size_t np, p;
    row *r;
    if (sd_expr_kind(term) == SD_MUL) {
        coef = sd_expr_mul(ctx, coef, sd_expr_coef(term));
        np = sd_expr_npairs(term);
    } else {
        np = 1;
    }
    for (p = 0; p < np; p++) {
        sd_expr *base = sd_expr_kind(term) == SD_MUL ? sd_expr_pair_expr(term, p) : term;
        sd_expr *ex = sd_expr_kind(term) == SD_MUL ? sd_expr_pair_num(term, p) : NULL;
        sd_expr *f = ex ? sd_expr_pow(ctx, base, ex) : base;
        if (depends_on_state(V, base)) {
            state = sd_expr_mul(ctx, state, f);
            if (!is_motion_sym(V, base)) trig = sd_expr_mul(ctx, trig, f);
        } else {
            coef = sd_expr_mul(ctx, coef, f);
        }
    }
    if (!state || !trig || !coef) return -1;
    r = find_row(V, state);
    if (!r) return -1;
    r->trig = trig;
    if (written)
        r->cp = r->cp ? sd_expr_add(ctx, r->cp, coef) : coef;
    else
        r->cq = r->cq ? sd_expr_add(ctx, r->cq, coef) : coef;
    return (written ? r->cp : r->cq) ? 0 : -1;
}

/* Splits the normal form n into monomials. */
static int add_side(vr *V, sd_expr *n, int written)
{
    size_t k;
    if (sd_expr_is_zero(n)) return 0;
    if (sd_expr_kind(n) != SD_ADD) return add_monomial(V, sd_expr_int(V->ctx, 1), n, written);
    if (!sd_expr_is_zero(sd_expr_coef(n)))
        if (add_monomial(V, sd_expr_coef(n), sd_expr_int(V->ctx, 1), written)) return -1;
    for (k = 0; k < sd_expr_npairs(n); k++)
        if (add_monomial(V, sd_expr_pair_num(n, k), sd_expr_pair_expr(n, k), written))
            return -1;
    return 0;
}

/* Attribution of a state part in the equation of coordinate i. */
static int category(vr *V, const row *r, size_t i, int is_tau)
{
    sd_expr *s = r->state;
    size_t k, np;
    long deg = 0;
    int friction = 0;
    if (!is_tau) return CAT_NONE;
    for (k = 0; k < V->d->n; k++)
        if (sd_expr_has(V->ctx, s, V->d->qdd[k])) return CAT_M;
    np = sd_expr_kind(s) == SD_MUL ? sd_expr_npairs(s) : 1;
    for (k = 0; k < np; k++) {
        sd_expr *base = sd_expr_kind(s) == SD_MUL ? sd_expr_pair_expr(s, k) : s;
        sd_expr *ex = sd_expr_kind(s) == SD_MUL ? sd_expr_pair_num(s, k) : NULL;
        if (sd_expr_kind(s) == SD_NUM) break;
        if (is_motion_sym(V, base)) {
            int64_t num = 1, den = 1;
            if (ex) sd_expr_num_value(ex, &num, &den);
            deg += den == 1 ? (long)num : 100;
        } else {
            size_t q;
            for (q = 0; q < V->d->n; q++)
                if (sd_expr_has(V->ctx, base, V->d->qd[q])) friction = 1;
        }
    }
    if (friction || deg == 1) {
        sd_expr *D = V->d->D ? V->d->D[i] : NULL;
        return D && !sd_expr_is_zero(sd_expr_normal(V->ctx, D)) ? CAT_D : CAT_VEL;
    }
    if (deg == 0) return CAT_G;
    if (deg == 2) return CAT_C;
    return CAT_VEL;
}

static void put_expr(vr *V, sd_expr *e)
{
    if (!e) return;
    if (V->latex)
        sd_print_latex(e, V->out);
    else
        sd_print_text(e, V->out);
}

/* Number of terms of a normal form. */
static size_t nterms(const sd_expr *e)
{
    if (sd_expr_is_zero(e)) return 0;
    if (sd_expr_kind(e) != SD_ADD) return 1;
    return sd_expr_npairs(e) + !sd_expr_is_zero(sd_expr_coef(e));
}

static sd_expr *readable(vr *V, sd_expr *e)
{
    sd_expr *c = sd_expr_compact(V->ctx, e, V->nstate, V->state);
    return c ? c : e;
}

static sd_expr *term_of(vr *V, sd_expr *coef, sd_expr *state)
{
    return sd_expr_mul(V->ctx, coef, state);
}

static void put_cat(vr *V, int cat)
{
    if (cat != CAT_NONE) sd_buf_printf(V->out, " (%s)", CAT_NAME[cat]);
}

/* 1 if e prints with a leading minus. */
static int prints_negative(vr *V, sd_expr *e)
{
    sd_buf b;
    int neg;
    sd_buf_init(&b, V->ctx);
    if (V->latex)
        sd_print_latex(e, &b);
    else
        sd_print_text(e, &b);
    neg = b.data && b.data[0] == '-';
    sd_buf_free(&b);
    return neg;
}

static void diagnose(vr *V)
{
    sd_ctx *ctx = V->ctx;
    size_t a, b;
    int cat;
    /* wrong coefficient, one line each */
    for (a = 0; a < V->nrows; a++) {
        row *r = &V->rows[a];
        sd_expr *ratio;
        if (r->st != RS_COEF) continue;
        sd_buf_puts(V->out, "  term ");
        put_expr(V, readable(V, term_of(V, r->cq, r->state)));
        put_cat(V, r->cat);
        sd_buf_puts(V->out, ": you wrote ");
        put_expr(V, readable(V, term_of(V, r->cp, r->state)));
        ratio = sd_expr_normal(ctx, sd_expr_div(ctx, r->cq, r->cp));
        if (ratio && sd_expr_is_number(ratio)) {
            sd_buf_puts(V->out, " (the derivation's coefficient is ");
            put_expr(V, ratio);
            sd_buf_puts(V->out, " times yours)");
        }
        sd_buf_puts(V->out, "\n");
        r->st = RS_DONE;
        V->ndiff++;
    }
    /* one wrong term: an extra and a missing one with the same coefficient
     * and trigonometric factors (q1_ddot for q2_ddot, q1_dot for q1_ddot) */
    for (a = 0; a < V->nrows; a++) {
        row *x = &V->rows[a];
        if (x->st != RS_EXTRA) continue;
        for (b = 0; b < V->nrows; b++) {
            row *y = &V->rows[b];
            if (y->st != RS_MISSING || y->trig != x->trig || y->cq != x->cp) continue;
            sd_buf_puts(V->out, "  term ");
            put_expr(V, term_of(V, x->cp, x->state));
            put_cat(V, x->cat);
            sd_buf_puts(V->out, ": the derivation has ");
            put_expr(V, term_of(V, y->cq, y->state));
            put_cat(V, y->cat);
            sd_buf_puts(V->out, " instead\n");
            x->st = y->st = RS_DONE;
            V->ndiff++;
            break;
        }
    }
    for (cat = 0; cat < NCAT; cat++) {
        sd_expr *sg = sd_expr_int(ctx, 0), *ex = sg, *mi = sg;
        size_t nsg = 0, nex = 0, nmi = 0;
        for (a = 0; a < V->nrows; a++) {
            row *r = &V->rows[a];
            if (r->cat != cat) continue;
            if (r->st == RS_SIGN) sg = sd_expr_add(ctx, sg, term_of(V, r->cq, r->state)), nsg++;
            if (r->st == RS_EXTRA) ex = sd_expr_add(ctx, ex, term_of(V, r->cp, r->state)), nex++;
            if (r->st == RS_MISSING)
                mi = sd_expr_add(ctx, mi, term_of(V, r->cq, r->state)), nmi++;
        }
        if (nsg) {
            sd_expr *y = readable(V, sg);
            int neg = prints_negative(V, y);
            sd_buf_puts(V->out, sd_expr_kind(y) == SD_ADD ? "  terms " : "  term ");
            put_expr(V, y);
            put_cat(V, cat);
            if (sd_expr_kind(y) == SD_ADD)
                sd_buf_puts(V->out, ": you wrote them with the opposite sign\n");
            else
                sd_buf_printf(V->out, ": you wrote %s, the derivation gives %s\n",
                              neg ? "+" : "-", neg ? "-" : "+");
            V->ndiff++;
        }
        if (nex && nmi) {
            sd_buf_printf(V->out, "  %s%sterms: you wrote ", CAT_NAME[cat], cat == CAT_NONE ? "" : " ");
            put_expr(V, readable(V, ex));
            sd_buf_puts(V->out, ", the derivation gives ");
            put_expr(V, readable(V, mi));
            sd_buf_puts(V->out, "\n");
            V->ndiff++;
        } else if (nex) {
            sd_buf_puts(V->out, nex > 1 ? "  extra terms " : "  extra term ");
            put_expr(V, readable(V, ex));
            put_cat(V, cat);
            sd_buf_puts(V->out, ": not in the derivation\n");
            V->ndiff++;
        } else if (nmi) {
            sd_buf_puts(V->out, nmi > 1 ? "  missing terms " : "  missing term ");
            put_expr(V, readable(V, mi));
            put_cat(V, cat);
            sd_buf_puts(V->out, "\n");
            V->ndiff++;
        }
    }
}

static sd_expr *target_of(const sd_dynamics *d, const hand_item *it)
{
    size_t n = d->n;
    switch (it->kind) {
    case HK_TAU: return d->tau[it->i];
    case HK_M: return d->M[it->i * n + it->j];
    case HK_C: return d->C[it->i * n + it->j];
    case HK_G: return d->G[it->i];
    case HK_D: return d->D[it->i];
    case HK_V: return d->V[it->i];
    case HK_T: return d->T;
    case HK_U: return d->U;
    case HK_L: return d->L;
    }
    return NULL;
}

static void put_label(vr *V, const char *path, const hand_item *it)
{
    static const char *const K[] = {"tau", "M", "C", "G", "D", "V", "T", "U", "L"};
    sd_buf_printf(V->out, "%s:%d:%d: ", path, it->line, it->col);
    if (it->kind == HK_TAU)
        sd_buf_printf(V->out, "equation of %s (tau[%zu])", sd_expr_name(V->d->q[it->i]),
                      it->i + 1);
    else if (it->kind == HK_M || it->kind == HK_C)
        sd_buf_printf(V->out, "%s[%zu,%zu]", K[it->kind], it->i + 1, it->j + 1);
    else if (it->kind == HK_T || it->kind == HK_U || it->kind == HK_L)
        sd_buf_printf(V->out, "%s", K[it->kind]);
    else
        sd_buf_printf(V->out, "%s[%zu]", K[it->kind], it->i + 1);
}

/* Checks one item; 1 if it agrees, 0 if not, -1 on error. */
static int check_item(vr *V, const char *path, const hand_item *it)
{
    sd_ctx *ctx = V->ctx;
    sd_expr *Q = target_of(V->d, it), *P = it->value;
    sd_expr *np, *nq;
    size_t k, agree = 0, flip = 0;
    int is_tau = it->kind == HK_TAU;
    V->latex = it->latex;
    put_label(V, path, it);
    np = sd_expr_normal(ctx, P);
    nq = sd_expr_normal(ctx, Q);
    if (!np || !nq) return -1;
    if (np == nq) {
        sd_buf_puts(V->out, ": OK\n");
        return 1;
    }
    if (it->homogeneous && sd_expr_is_zero(sd_expr_normal(ctx, sd_expr_add(ctx, np, nq)))) {
        sd_buf_puts(V->out, ": OK (the whole equation times -1)\n");
        return 1;
    }
    V->nrows = 0;
    V->ndiff = 0;
    if (add_side(V, np, 1) || add_side(V, nq, 0)) return -1;
    for (k = 0; k < V->nrows; k++) {
        row *r = &V->rows[k];
        r->cp = r->cp ? sd_expr_normal(ctx, r->cp) : sd_expr_int(ctx, 0);
        r->cq = r->cq ? sd_expr_normal(ctx, r->cq) : sd_expr_int(ctx, 0);
        if (!r->cp || !r->cq) return -1;
        if (r->cp == r->cq) agree++;
        else if (sd_expr_is_zero(sd_expr_normal(ctx, sd_expr_add(ctx, r->cp, r->cq)))) flip++;
    }
    /* `... = 0` may be written times -1: take the reading that agrees more */
    if (it->homogeneous && flip > agree)
        for (k = 0; k < V->nrows; k++)
            V->rows[k].cp = sd_expr_normal(ctx, sd_expr_neg(ctx, V->rows[k].cp));
    for (k = 0; k < V->nrows; k++) {
        row *r = &V->rows[k];
        if (!r->cp) return -1;
        r->cat = category(V, r, it->i, is_tau);
        if (r->cp == r->cq) r->st = RS_AGREE;
        else if (sd_expr_is_zero(r->cp)) r->st = RS_MISSING;
        else if (sd_expr_is_zero(r->cq)) r->st = RS_EXTRA;
        else if (sd_expr_is_zero(sd_expr_normal(ctx, sd_expr_add(ctx, r->cp, r->cq))))
            r->st = RS_SIGN;
        else {
            /* (m l^2) q_ddot written for (m l^2 + I_m k_r^2) q_ddot is a missing
             * term I_m k_r^2 q_ddot: the written coefficient is part of the
             * derived one (the normal forms have no monomial in common with
             * the rest), or the other way round */
            sd_expr *delta = sd_expr_normal(ctx, sd_expr_sub(ctx, r->cq, r->cp));
            if (!delta) return -1;
            if (nterms(r->cq) == nterms(r->cp) + nterms(delta)) {
                r->cq = delta;
                r->cp = sd_expr_int(ctx, 0);
                r->st = RS_MISSING;
            } else if (nterms(r->cp) == nterms(r->cq) + nterms(delta)) {
                r->cp = sd_expr_normal(ctx, sd_expr_neg(ctx, delta));
                r->cq = sd_expr_int(ctx, 0);
                r->st = RS_EXTRA;
            } else {
                r->st = RS_COEF;
            }
        }
    }
    sd_buf_puts(V->out, ": differs from the derivation\n");
    diagnose(V);
    if (sd_ctx_status(ctx) != SD_OK) return -1;
    return 0;
}

sd_status sd_verify(const sd_dynamics *d, const char *text, size_t len, const sd_verify_opts *opts,
                    sd_buf *report, sd_verify_summary *summary)
{
    hand_list items;
    vr V;
    sd_ctx *ctx;
    const char *path = opts && opts->path ? opts->path : "<hand>";
    sd_status st;
    size_t k, wrong = 0;
    if (summary) memset(summary, 0, sizeof *summary);
    if (!d || !report) return d ? sd_ctx_error(d->ctx, SD_EINVAL, "sd_verify: NULL report") : SD_EINVAL;
    ctx = d->ctx;
    if (sd_ctx_status(ctx) != SD_OK) return sd_ctx_status(ctx);
    st = sd__hand_read(ctx, d->model, path, text, text ? len : 0, &items);
    if (st != SD_OK) return st;
    memset(&V, 0, sizeof V);
    V.d = d;
    V.ctx = ctx;
    V.out = report;
    V.nstate = 3 * d->n;
    V.state = sd_ctx_alloc(ctx, (V.nstate ? V.nstate : 1) * sizeof *V.state);
    if (!V.state) {
        sd__hand_list_free(ctx, &items);
        return SD_ENOMEM;
    }
    for (k = 0; k < d->n; k++) {
        V.state[3 * k] = d->q[k];
        V.state[3 * k + 1] = d->qd[k];
        V.state[3 * k + 2] = d->qdd[k];
    }
    for (k = 0; k < items.n; k++) {
        int r = check_item(&V, path, &items.v[k]);
        if (r < 0) break;
        if (r == 0) wrong++;
    }
    if (sd_ctx_status(ctx) == SD_OK && !report->failed)
        sd_buf_printf(report, "%zu of %zu agree with the derivation of %s\n", items.n - wrong,
                      items.n, sd_model_name(d->model));
    if (summary) {
        summary->checked = items.n;
        summary->wrong = wrong;
    }
    sd_ctx_dealloc(ctx, V.state, (V.nstate ? V.nstate : 1) * sizeof *V.state);
    sd_ctx_dealloc(ctx, V.rows, V.cap * sizeof *V.rows);
    sd__hand_list_free(ctx, &items);
    st = sd_ctx_status(ctx);
    if (st == SD_OK && report->failed) st = SD_ENOMEM;
    return st;
}

sd_status sd_verify_file(const sd_dynamics *d, const char *path, const sd_verify_opts *opts,
                         sd_buf *report, sd_verify_summary *summary)
{
    sd_verify_opts vo;
    size_t len = 0;
    char *text;
    sd_status st;
    if (summary) memset(summary, 0, sizeof *summary);
    if (!d || !path) return d ? sd_ctx_error(d->ctx, SD_EINVAL, "sd_verify_file: NULL path") : SD_EINVAL;
    if (sd_ctx_status(d->ctx) != SD_OK) return sd_ctx_status(d->ctx);
    /* Twice the reader's cap: a text just over it still gets the reader's
     * own positioned message, as sd_verify gives. */
    text = sd__read_file(d->ctx, path, 2 * SD_HAND_MAX_BYTES, &len);
    if (!text) return sd_ctx_status(d->ctx);
    memset(&vo, 0, sizeof vo);
    if (opts) vo = *opts;
    if (!vo.path) vo.path = strcmp(path, "-") == 0 ? "<stdin>" : path;
    st = sd_verify(d, text, len, &vo, report, summary);
    sd_ctx_dealloc(d->ctx, text, len + 1);
    return st;
}
