/*
 * src/codegen/emit.c -- plain-text (sd_emit_text) and LaTeX (sd_emit_latex)
 * listings of derived dynamics.  Both print the *_compact forms when the
 * derivation made them (they are the readable ones) and the plain forms
 * otherwise; a missing entry prints as 0.
 *
 * Large listings (spatial arms, whose expressions are DAGs with much
 * sharing) print each shared subexpression once, as a temporary w1, w2, ...
 * defined before its first use; see "Shared subexpressions" below.  The
 * LaTeX layout (line breaking, matrices, equations) is latex_lines.c.
 */
#include <stdio.h>
#include <string.h>

#include "codegen/latex_lines.h"
#include "expr/ptrmap.h"
#include "symdyn/emit.h"

static sd_expr *pick1(sd_expr *plain, sd_expr *compact)
{
    return compact ? compact : plain;
}


static sd_status put_text(sd_buf *b, sd_expr *e)
{
    if (!e) {
        sd_buf_puts(b, "0");
        return SD_OK;
    }
    return sd_print_text(e, b);
}

static sd_status check_dyn(const sd_dynamics *d, const sd_buf *out)
{
    if (!d || !d->ctx) return SD_EINVAL;
    if (!out || !d->M || d->n == 0) return sd_ctx_error(d->ctx, SD_EINVAL, "emit: incomplete dynamics");
    return SD_OK;
}
/* ------------------------------------------------------------------------ */
/* Shared subexpressions                                                     */

/* The derived expressions of spatial arms are DAGs with much sharing (the
 * same rotation products and sums in every entry); printed as trees they run
 * to tens or hundreds of MB.  When the listing would be large, every node
 * used more than once whose inline form is not tiny is printed once, as a
 * temporary w1, w2, ..., and the outputs refer to it (docs/output-formats.md).
 * Small listings (all lecture examples) are printed exactly as before. */

/* Tree nodes of the whole listing (numeric coefficients and exponents of sums
 * and products not counted) above which temporaries are introduced. */
#define CSE_TREE_LIMIT 20000
/* A node whose inline form (temporaries below it counted as one node) has at
 * most this many tree nodes is printed inline wherever it is used:
 * sin(q1), q1_dot*q2_dot, m2*a1 stay readable. */
#define CSE_TINY 3
/* LaTeX breaks lines only between the terms of a sum, so with temporaries a
 * sum nested in a product, power or function is named as well (used once or
 * not) when its inline form has more than this many tree nodes: every line
 * then fits a page. */
#define CSE_LATEX_NESTED_SUM 12

typedef struct cse_node {
    sd_expr *e;
    size_t tsize; /* tree size (saturating) */
    size_t psize; /* tree size of the inline form: temporaries count 1 */
    size_t uses;  /* references from parent nodes, one per child slot */
    size_t roots; /* occurrences as an output */
    size_t temp;  /* 1-based temporary number; 0: printed inline */
    size_t mark;  /* stamp of the last frontier walk that reached it */
} cse_node;

typedef struct cse {
    sd_ctx *ctx;
    cse_node *nodes;
    size_t nnodes, cap;
    sd_memo index; /* node -> index into nodes */
    size_t *order; /* node indices in depth-first post-order of the outputs */
    size_t norder, ocap;
    size_t *stack; /* walk stack: pairs (node index, next child) */
    size_t stack_cap;
    size_t *temps; /* node index of temporary k + 1 */
    size_t ntemps;
    sd_expr **wsym;           /* symbol of temporary k + 1 */
    sd_expr **from, **to;     /* frontier of one substitution */
    size_t stamp;
    size_t total;             /* tree size of the listing (saturating) */
    size_t printed;           /* its tree size with the temporaries */
    int active;               /* temporaries are in use */
    char prefix[16];
} cse;

#define CSE_NONE ((size_t)-1)

static size_t sat_add(size_t a, size_t b)
{
    return a > (size_t)-1 - b ? (size_t)-1 : a + b;
}

static int is_leaf(sd_expr *e)
{
    sd_kind k = sd_expr_kind(e);
    return k != SD_FUNC && k != SD_POW && k != SD_MUL && k != SD_ADD;
}

/* Children in the order of the canonical form; the numbers of sums and
 * products (coefficients, exponents) are part of their node, not children. */
static size_t nkids(sd_expr *e)
{
    switch (sd_expr_kind(e)) {
    case SD_FUNC: return 1;
    case SD_POW: return 2;
    case SD_MUL:
    case SD_ADD: return sd_expr_npairs(e);
    default: return 0;
    }
}

static sd_expr *kid(sd_expr *e, size_t i)
{
    switch (sd_expr_kind(e)) {
    case SD_FUNC: return sd_expr_fn_arg(e);
    case SD_POW: return i ? sd_expr_pow_exp(e) : sd_expr_pow_base(e);
    default: return sd_expr_pair_expr(e, i);
    }
}

static size_t cse_find(const cse *c, sd_expr *e)
{
    void *v = sd__memo_get(&c->index, e, NULL);
    return v ? (size_t)(uintptr_t)v - 1 : CSE_NONE;
}

/* Adds a node not yet in the table; returns its index or CSE_NONE. */
static size_t cse_insert(cse *c, sd_expr *e)
{
    if (c->nnodes == c->cap) {
        size_t ncap = c->cap ? 2 * c->cap : 256;
        cse_node *nn = sd_ctx_realloc(c->ctx, c->nodes, c->cap * sizeof *nn, ncap * sizeof *nn);
        size_t *no;
        if (!nn) return CSE_NONE;
        c->nodes = nn;
        c->cap = ncap;
        no = sd_ctx_realloc(c->ctx, c->order, c->ocap * sizeof *no, ncap * sizeof *no);
        if (!no) return CSE_NONE;
        c->order = no;
        c->ocap = ncap;
    }
    if (sd__memo_put(c->ctx, &c->index, e, NULL, (void *)(uintptr_t)(c->nnodes + 1)) != 0)
        return CSE_NONE;
    memset(&c->nodes[c->nnodes], 0, sizeof c->nodes[c->nnodes]);
    c->nodes[c->nnodes].e = e;
    return c->nnodes++;
}

static int cse_push(cse *c, size_t *sp, size_t a, size_t b)
{
    if (*sp + 2 > c->stack_cap) {
        size_t ncap = c->stack_cap ? 2 * c->stack_cap : 256;
        size_t *ns = sd_ctx_realloc(c->ctx, c->stack, c->stack_cap * sizeof *ns, ncap * sizeof *ns);
        if (!ns) return -1;
        c->stack = ns;
        c->stack_cap = ncap;
    }
    c->stack[(*sp)++] = a;
    c->stack[(*sp)++] = b;
    return 0;
}

/* Counts one output: its new nodes (iteratively, depth-first, children in
 * canonical order, so deep expressions cannot overflow the C stack), the
 * references to each node and the tree size. */
static int cse_add_root(cse *c, sd_expr *root)
{
    size_t ix, sp = 0;
    if (!root) return 0;
    ix = cse_find(c, root);
    if (ix == CSE_NONE) {
        if ((ix = cse_insert(c, root)) == CSE_NONE || cse_push(c, &sp, ix, 0) != 0) return -1;
        while (sp) {
            size_t top = c->stack[sp - 2], next = c->stack[sp - 1];
            sd_expr *e = c->nodes[top].e;
            if (next < nkids(e)) {
                sd_expr *ch = kid(e, next);
                size_t cix = cse_find(c, ch);
                c->stack[sp - 1] = next + 1;
                if (cix != CSE_NONE) {
                    c->nodes[cix].uses++;
                    continue;
                }
                if ((cix = cse_insert(c, ch)) == CSE_NONE) return -1;
                c->nodes[cix].uses = 1;
                if (cse_push(c, &sp, cix, 0) != 0) return -1;
            } else {
                size_t i, t = 1;
                for (i = 0; i < nkids(e); i++) t = sat_add(t, c->nodes[cse_find(c, kid(e, i))].tsize);
                c->nodes[top].tsize = t;
                c->order[c->norder++] = top;
                sp -= 2;
            }
        }
    }
    c->nodes[ix].roots++;
    c->total = sat_add(c->total, c->nodes[ix].tsize);
    return 0;
}

static int name_clashes(const char *name, const char *prefix)
{
    size_t pl = strlen(prefix);
    if (strncmp(name, prefix, pl) != 0 || !name[pl]) return 0;
    for (name += pl; *name; name++)
        if (!((*name >= '0' && *name <= '9') || *name == '_')) return 0;
    return 1;
}

/* A prefix whose names prefix1, prefix2, ... (and, as LaTeX prints w_1 like
 * w1, prefix_1, ...) are not names of the model or symbols of the outputs. */
static int cse_pick_prefix(cse *c, const sd_model *m)
{
    static const char *const cand[] = {"w", "z", "tmp", "cse", "cse_tmp"};
    /* then wa..wz, za..zz, waa.., zaa..: a model cannot take all of them
     * without naming thousands of parameters, and without a prefix the
     * listing is printed without sharing (tens of MB for a 7-joint arm) */
    enum { NFIXED = sizeof cand / sizeof cand[0], NGEN = 2 * (26 + 26 * 26) };
    size_t p, i, k;
    for (p = 0; p < NFIXED + NGEN; p++) {
        int bad = 0;
        char cp[8];
        if (p < NFIXED) {
            snprintf(cp, sizeof cp, "%s", cand[p]);
        } else {
            size_t g = p - NFIXED, head = g % 2, r = g / 2;
            if (r < 26) snprintf(cp, sizeof cp, "%c%c", "wz"[head], (char)('a' + r));
            else
                snprintf(cp, sizeof cp, "%c%c%c", "wz"[head], (char)('a' + (r - 26) / 26),
                         (char)('a' + (r - 26) % 26));
        }
        for (i = 0; i < c->nnodes && !bad; i++)
            if (sd_expr_kind(c->nodes[i].e) == SD_SYM)
                bad = name_clashes(sd_expr_name(c->nodes[i].e), cp);
        if (m) {
            for (i = 0; i < sd_model_ncoords(m) && !bad; i++)
                bad = name_clashes(sd_expr_name(sd_model_q(m, i)), cp) ||
                      name_clashes(sd_expr_name(sd_model_qd(m, i)), cp) ||
                      name_clashes(sd_expr_name(sd_model_qdd(m, i)), cp);
            for (i = 0; i < sd_model_nparams(m) && !bad; i++)
                bad = name_clashes(sd_expr_name(sd_model_param(m, i)), cp);
            for (k = 1; k <= c->ntemps && !bad; k++) { /* constants have no symbol */
                char nm[48];
                int len = snprintf(nm, sizeof nm, "%s%zu", cp, k);
                bad = sd_model_lookup(m, nm, (size_t)len) != NULL;
            }
        }
        if (!bad) {
            snprintf(c->prefix, sizeof c->prefix, "%s", cp);
            return 1;
        }
    }
    return 0;
}

static void cse_free(cse *c)
{
    sd_ctx *ctx = c->ctx;
    sd_ctx_dealloc(ctx, c->nodes, c->cap * sizeof *c->nodes);
    sd__memo_free(ctx, &c->index);
    sd_ctx_dealloc(ctx, c->order, c->ocap * sizeof *c->order);
    sd_ctx_dealloc(ctx, c->stack, c->stack_cap * sizeof *c->stack);
    sd_ctx_dealloc(ctx, c->temps, c->ntemps * sizeof *c->temps);
    sd_ctx_dealloc(ctx, c->wsym, c->ntemps * sizeof *c->wsym);
    sd_ctx_dealloc(ctx, c->from, c->ntemps * sizeof *c->from);
    sd_ctx_dealloc(ctx, c->to, c->ntemps * sizeof *c->to);
    memset(c, 0, sizeof *c);
}

static sd_status cse_status(sd_ctx *ctx)
{
    sd_status st = sd_ctx_status(ctx);
    return st != SD_OK ? st : SD_ENOMEM;
}

/* Counts the outputs roots[0..n) (NULL entries allowed) and, when their
 * listing (and `extra` more tree nodes printed with them) would be large,
 * chooses the temporaries: c->active says so.  nested_sum != 0: also every
 * sum inside another node with an inline form of more nodes than that.
 * cse_free(c) afterwards in every case. */
static sd_status cse_plan(cse *c, sd_ctx *ctx, const sd_model *m, size_t n,
                          sd_expr *const *roots, size_t extra, size_t nested_sum)
{
    size_t i, k;
    memset(c, 0, sizeof *c);
    c->ctx = ctx;
    c->total = extra;
    for (i = 0; i < n; i++)
        if (cse_add_root(c, roots[i]) != 0) return cse_status(ctx);
    if (c->total <= CSE_TREE_LIMIT) return SD_OK;
    /* post-order: a node's children are decided before the node, and the
     * temporaries are numbered by their first use in a depth-first walk of
     * the outputs in listing order (never by pointer or hash) */
    for (k = 0; k < c->norder; k++) {
        cse_node *nd = &c->nodes[c->order[k]];
        size_t j, p = 1;
        for (j = 0; j < nkids(nd->e); j++) {
            const cse_node *ch = &c->nodes[cse_find(c, kid(nd->e, j))];
            p = sat_add(p, ch->temp ? 1 : ch->psize);
        }
        nd->psize = p;
        if (!is_leaf(nd->e) && p > CSE_TINY && nd->uses >= 1 &&
            (nd->uses + nd->roots >= 2 ||
             (nested_sum && sd_expr_kind(nd->e) == SD_ADD && p > nested_sum)))
            nd->temp = ++c->ntemps;
    }
    for (k = 0; k < c->norder; k++) {
        const cse_node *nd = &c->nodes[c->order[k]];
        if (nd->temp) c->printed = sat_add(c->printed, nd->psize);
        for (i = 0; i < nd->roots; i++) c->printed = sat_add(c->printed, nd->temp ? 1 : nd->psize);
    }
    if (!c->ntemps) return SD_OK;
    c->temps = sd_ctx_alloc(ctx, c->ntemps * sizeof *c->temps);
    c->wsym = sd_ctx_alloc(ctx, c->ntemps * sizeof *c->wsym);
    c->from = sd_ctx_alloc(ctx, c->ntemps * sizeof *c->from);
    c->to = sd_ctx_alloc(ctx, c->ntemps * sizeof *c->to);
    if (!c->temps || !c->wsym || !c->from || !c->to) return cse_status(ctx);
    for (k = 0; k < c->norder; k++)
        if (c->nodes[c->order[k]].temp) c->temps[c->nodes[c->order[k]].temp - 1] = c->order[k];
    /* no free names (a contrived model): print trees, long but correct */
    if (!cse_pick_prefix(c, m)) return SD_OK;
    for (k = 0; k < c->ntemps; k++) {
        char nm[48];
        snprintf(nm, sizeof nm, "%s%zu", c->prefix, k + 1);
        if (!(c->wsym[k] = sd_expr_sym(ctx, nm))) return cse_status(ctx);
    }
    c->active = 1;
    return SD_OK;
}

/* e with the temporaries below it (not e itself) replaced by their symbols:
 * one substitution of the nearest temporaries, the frontier, found by a walk
 * that stops at them. */
static sd_expr *cse_expand(cse *c, sd_expr *e)
{
    size_t sp = 0, nf = 0, i, ix = cse_find(c, e);
    if (ix == CSE_NONE) return e;
    c->stamp++;
    for (i = nkids(e); i-- > 0;)
        if (cse_push(c, &sp, cse_find(c, kid(e, i)), 0) != 0) return NULL;
    while (sp) {
        cse_node *nd;
        sp -= 2;
        nd = &c->nodes[c->stack[sp]];
        if (nd->mark == c->stamp) continue;
        nd->mark = c->stamp;
        if (nd->temp) {
            c->from[nf] = nd->e;
            c->to[nf] = c->wsym[nd->temp - 1];
            nf++;
            continue;
        }
        for (i = nkids(nd->e); i-- > 0;) {
            if (cse_push(c, &sp, cse_find(c, kid(nd->e, i)), 0) != 0) return NULL;
        }
    }
    return nf ? sd_expr_subs(c->ctx, e, nf, c->from, c->to) : e;
}

/* The printed form of an output: its temporary, or itself with the
 * temporaries below it substituted.  NULL (an absent entry) stays NULL. */
static sd_expr *cse_form(cse *c, sd_expr *e)
{
    size_t ix;
    if (!e || !c->active) return e;
    ix = cse_find(c, e);
    if (ix != CSE_NONE && c->nodes[ix].temp) return c->wsym[c->nodes[ix].temp - 1];
    return cse_expand(c, e);
}

/* Room for the outputs of either listing. */
static size_t max_roots(size_t n)
{
    return 3 + 2 * n * n + 3 * n;
}

/* The outputs of a listing in the order they are printed: for text T, U, L,
 * M, C, G, D, tau; for LaTeX T, U, L, the upper triangle of M, C, G and (if
 * shown) D.  The compact forms where there are some and `compact`. */
static size_t listing_roots(const sd_dynamics *d, int latex, int show_d, int compact,
                            sd_expr **roots)
{
    size_t n = d->n, i, j, k = 0;
    roots[k++] = compact ? pick1(d->T, d->T_compact) : d->T;
    roots[k++] = compact ? pick1(d->U, d->U_compact) : d->U;
    roots[k++] = compact ? pick1(d->L, d->L_compact) : d->L;
    for (i = 0; i < n; i++)
        for (j = latex ? i : 0; j < n; j++)
            roots[k++] = sd__latex_pick(d->M, compact ? d->M_compact : NULL, i * n + j);
    for (i = 0; i < n * n; i++) roots[k++] = sd__latex_pick(d->C, compact ? d->C_compact : NULL, i);
    for (i = 0; i < n; i++) roots[k++] = sd__latex_pick(d->G, compact ? d->G_compact : NULL, i);
    for (i = 0; i < n && (!latex || show_d); i++)
        roots[k++] = sd__latex_pick(d->D, compact ? d->D_compact : NULL, i);
    for (i = 0; i < n && !latex; i++) roots[k++] = sd__latex_pick(d->tau, compact ? d->tau_compact : NULL, i);
    return k;
}

/* Plans a listing (roots: room for max_roots(n)): with the compact forms,
 * the readable ones, unless the listing needs temporaries and the plain
 * forms then print less than half as long -- as for spatial arms, whose
 * compact forms are expanded polynomials with little sharing left while
 * their plain forms share most of their work.  *compact says which. */
static sd_status plan_listing(const sd_dynamics *d, int latex, int show_d, cse *c,
                              sd_expr **roots, size_t *nroots, int *compact)
{
    cse alt;
    sd_expr **r2;
    size_t n2, extra = 0, i, nested = latex ? CSE_LATEX_NESTED_SUM : 0;
    sd_status st;
    *compact = 1;
    *nroots = listing_roots(d, latex, show_d, 1, roots);
    if (latex && d->V) {
        /* the equations print C qd besides the entries */
        memset(&alt, 0, sizeof alt);
        alt.ctx = d->ctx;
        for (i = 0; i < d->n; i++)
            if (cse_add_root(&alt, d->V[i]) != 0) {
                cse_free(&alt);
                memset(c, 0, sizeof *c);
                return cse_status(d->ctx);
            }
        extra = alt.total;
        cse_free(&alt);
    }
    st = cse_plan(c, d->ctx, d->model, *nroots, roots, extra, nested);
    if (st != SD_OK || !c->active || !d->M_compact) return st;
    r2 = sd_ctx_alloc(d->ctx, max_roots(d->n) * sizeof *r2);
    if (!r2) return cse_status(d->ctx);
    n2 = listing_roots(d, latex, show_d, 0, r2);
    st = cse_plan(&alt, d->ctx, d->model, n2, r2, extra, nested);
    if (st == SD_OK && alt.active && alt.printed < c->printed / 2) {
        cse_free(c);
        *c = alt;
        memcpy(roots, r2, n2 * sizeof *roots);
        *nroots = n2;
        *compact = 0;
    } else {
        cse_free(&alt);
    }
    sd_ctx_dealloc(d->ctx, r2, max_roots(d->n) * sizeof *r2);
    return st;
}

/* The name of output r of the text listing: T, U, L, M[i,j], C[i,j], G[i],
 * D[i], tau[i], indices from 1. */
static void text_label(char *lbl, size_t size, size_t n, size_t r)
{
    static const char *const energy[3] = {"T", "U", "L"};
    if (r < 3) {
        snprintf(lbl, size, "%s", energy[r]);
        return;
    }
    r -= 3;
    if (r < 2 * n * n) {
        snprintf(lbl, size, "%s[%zu,%zu]", r < n * n ? "M" : "C", (r % (n * n)) / n + 1, r % n + 1);
        return;
    }
    r -= 2 * n * n;
    snprintf(lbl, size, "%s[%zu]", r < n ? "G" : r < 2 * n ? "D" : "tau", r % n + 1);
}

sd_status sd_emit_text(const sd_dynamics *d, sd_buf *out)
{
    size_t n, i, nroots;
    sd_expr **roots;
    cse c;
    int compact;
    sd_status st = check_dyn(d, out);
    if (st != SD_OK) return st;
    n = d->n;
    roots = sd_ctx_alloc(d->ctx, max_roots(n) * sizeof *roots);
    if (!roots) return cse_status(d->ctx);
    st = plan_listing(d, 0, 0, &c, roots, &nroots, &compact);
    /* the temporaries first, each defined in terms of earlier ones only, so
     * that the listing reads back line by line */
    for (i = 0; st == SD_OK && c.active && i < c.ntemps; i++) {
        sd_expr *def = cse_expand(&c, c.nodes[c.temps[i]].e);
        if (!def) st = cse_status(d->ctx);
        else {
            sd_buf_printf(out, "%s%zu = ", c.prefix, i + 1);
            if ((st = sd_print_text(def, out)) == SD_OK) sd_buf_puts(out, "\n");
        }
    }
    for (i = 0; st == SD_OK && i < nroots; i++) {
        char lbl[64];
        sd_expr *e = c.active ? cse_form(&c, roots[i]) : roots[i];
        if (roots[i] && !e) {
            st = cse_status(d->ctx);
            break;
        }
        text_label(lbl, sizeof lbl, n, i);
        sd_buf_printf(out, "%s = ", lbl);
        if ((st = put_text(out, e)) == SD_OK) sd_buf_puts(out, "\n");
    }
    cse_free(&c);
    sd_ctx_dealloc(d->ctx, roots, max_roots(n) * sizeof *roots);
    if (st != SD_OK) return st;
    return out->failed ? SD_ENOMEM : SD_OK;
}


static int all_zero(sd_expr **v, size_t n)
{
    size_t i;
    if (!v) return 1;
    for (i = 0; i < n; i++)
        if (v[i] && !sd_expr_is_zero(v[i])) return 0;
    return 1;
}

/* The printed forms of the LaTeX listing's outputs: with temporaries when
 * c->active, else the derived expressions themselves. */
typedef struct latex_forms {
    sd_expr *T, *U, *L;
    sd_expr **M, **Mc, **C, **Cc, **G, **Gc, **D, **Dc;
    sd_expr **buf; /* M, C, G, D forms with temporaries: n*n + n*n + n + n */
} latex_forms;

static sd_status latex_definitions(sd_buf *out, cse *c)
{
    size_t k;
    sd_status st = SD_OK;
    sd_buf lhs;
    sd_buf_init(&lhs, c->ctx);
    sd_buf_puts(out, "\\noindent Intermediate quantities, used in the entries below:\n"
                     "\\begin{align*}\n");
    for (k = 0; k < c->ntemps && st == SD_OK; k++) {
        sd_expr *def = cse_expand(c, c->nodes[c->temps[k]].e);
        if (!def) {
            st = cse_status(c->ctx);
            break;
        }
        lhs.len = 0;
        if ((st = sd_print_latex(c->wsym[k], &lhs)) != SD_OK) break;
        if (k) sd_buf_puts(out, " \\\\\n");
        st = sd__latex_row(out, c->ctx, lhs.data, "", def);
    }
    sd_buf_free(&lhs);
    if (st != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{align*}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}

static sd_status latex_body(const sd_dynamics *d, int standalone, sd_buf *out, cse *c,
                            const latex_forms *f, int show_d)
{
    size_t n = d->n;
    sd_status st;
    const char *name = d->model ? sd_model_name(d->model) : NULL;
    const char *force = sd__latex_force(d);
    sd__latex_labels lb;
    char lhs[64];
    sd__latex_labels_of(d, &lb);
    if (standalone) {
        sd_buf_puts(out, "\\documentclass{article}\n\\usepackage{amsmath}\n"
                         "\\allowdisplaybreaks\n");
        if (n > 10) sd_buf_printf(out, "\\setcounter{MaxMatrixCols}{%zu}\n", n);
        sd_buf_puts(out, "\\begin{document}\n\\section*{Dynamics of ");
        sd__latex_text(out, name && name[0] ? name : "the model");
        sd_buf_puts(out, "}\n");
        sd_buf_printf(out, "Equations of motion $%s(q)\\,\\ddot{q} + %s(q,\\dot{q})\\,\\dot{q} + %s(q)"
                           " + %s(q,\\dot{q}) = ", lb.M, lb.C, lb.G, lb.D);
        sd_buf_puts(out, force);
        sd_buf_puts(out, "$, derived by symdyn.\n\n");
    } else if (n > 10) {
        sd_buf_printf(out, "\\setcounter{MaxMatrixCols}{%zu}\n", n);
    }
    if (c->active && (st = latex_definitions(out, c)) != SD_OK) return st;
    /* the Lagrangian */
    sd_buf_puts(out, "\\begin{align*}\n");
    if ((st = sd__latex_row(out, d->ctx, "T", "", f->T)) != SD_OK) return st;
    sd_buf_puts(out, " \\\\\n");
    if ((st = sd__latex_row(out, d->ctx, "U", "", f->U)) != SD_OK) return st;
    sd_buf_puts(out, " \\\\\n");
    if ((st = sd__latex_row(out, d->ctx, "L", "T - U = ", f->L)) != SD_OK) return st;
    sd_buf_puts(out, "\n\\end{align*}\n");
    /* M, C, G (and D) */
    snprintf(lhs, sizeof lhs, "%s(q)", lb.M);
    if ((st = sd__latex_matrix(out, d->ctx, lhs, lb.M, f->M, f->Mc, n, n, 1, c->active)) != SD_OK)
        return st;
    snprintf(lhs, sizeof lhs, "%s(q,\\dot{q})", lb.C);
    if ((st = sd__latex_matrix(out, d->ctx, lhs, lb.C, f->C, f->Cc, n, n, 0, c->active)) != SD_OK)
        return st;
    snprintf(lhs, sizeof lhs, "%s(q)", lb.G);
    if ((st = sd__latex_matrix(out, d->ctx, lhs, lb.G, f->G, f->Gc, n, 1, 0, c->active)) != SD_OK)
        return st;
    snprintf(lhs, sizeof lhs, "%s(q,\\dot{q})", lb.D);
    if (show_d &&
        (st = sd__latex_matrix(out, d->ctx, lhs, lb.D, f->D, f->Dc, n, 1, 0, c->active)) != SD_OK)
        return st;
    /* the equations of motion, one per coordinate, in the textbook form */
    if ((st = sd__latex_equations(out, d, force, c->active, show_d)) != SD_OK) return st;
    if (standalone) sd_buf_puts(out, "\\end{document}\n");
    return out->failed ? SD_ENOMEM : SD_OK;
}

sd_status sd_emit_latex(const sd_dynamics *d, const sd_latex_opts *opts, sd_buf *out)
{
    int standalone = opts && opts->standalone;
    size_t n, i, nroots = 0, nbuf;
    sd_expr **roots;
    latex_forms f;
    cse c;
    int show_d, compact;
    sd_status st = check_dyn(d, out);
    if (st != SD_OK) return st;
    n = d->n;
    show_d = !all_zero(d->D, n) || !all_zero(d->D_compact, n);
    roots = sd_ctx_alloc(d->ctx, max_roots(n) * sizeof *roots);
    if (!roots) return cse_status(d->ctx);
    memset(&f, 0, sizeof f);
    nbuf = 2 * n * n + 2 * n;
    st = plan_listing(d, 1, show_d, &c, roots, &nroots, &compact);
    if (st == SD_OK && c.active) {
        f.buf = sd_ctx_alloc(d->ctx, nbuf * sizeof *f.buf);
        if (!f.buf) st = cse_status(d->ctx);
    }
    if (st == SD_OK && c.active) {
        sd_expr *src;
        f.M = f.buf, f.C = f.buf + n * n, f.G = f.buf + 2 * n * n, f.D = f.buf + 2 * n * n + n;
        f.T = cse_form(&c, roots[0]);
        f.U = cse_form(&c, roots[1]);
        f.L = cse_form(&c, roots[2]);
        for (i = 0; i < nbuf; i++) {
            if (i < n * n && i % n < i / n) continue; /* lower triangle of M: mirrored */
            src = i < n * n ? sd__latex_pick(d->M, compact ? d->M_compact : NULL, i)
                  : i < 2 * n * n ? sd__latex_pick(d->C, compact ? d->C_compact : NULL, i - n * n)
                  : i < 2 * n * n + n ? sd__latex_pick(d->G, compact ? d->G_compact : NULL, i - 2 * n * n)
                  : show_d ? sd__latex_pick(d->D, compact ? d->D_compact : NULL, i - 2 * n * n - n)
                           : NULL;
            f.buf[i] = cse_form(&c, src);
            if (src && !f.buf[i]) break;
        }
        for (i = 0; i < n * n; i++)
            if (i % n < i / n) f.M[i] = f.M[(i % n) * n + i / n];
        if (sd_ctx_status(d->ctx) != SD_OK || (roots[0] && !f.T) || (roots[1] && !f.U) ||
            (roots[2] && !f.L))
            st = cse_status(d->ctx);
    } else if (st == SD_OK) {
        f.T = roots[0], f.U = roots[1], f.L = roots[2];
        f.M = d->M, f.Mc = d->M_compact, f.C = d->C, f.Cc = d->C_compact;
        f.G = d->G, f.Gc = d->G_compact, f.D = d->D, f.Dc = d->D_compact;
    }
    if (st == SD_OK) st = latex_body(d, standalone, out, &c, &f, show_d);
    if (f.buf) sd_ctx_dealloc(d->ctx, f.buf, nbuf * sizeof *f.buf);
    cse_free(&c);
    sd_ctx_dealloc(d->ctx, roots, max_roots(n) * sizeof *roots);
    return st;
}
