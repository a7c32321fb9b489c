/*
 * src/codegen/steps.c -- sd_emit_latex_steps: the derivation step by step,
 * in the order a lecture derives by hand (coordinates, each body's position,
 * velocity and energies, the Lagrangian, per coordinate dL/dqd, its time
 * derivative, dL/dq and the equation, then M, the Christoffel symbols, C and
 * G).  Every quantity is the derivation's own (lagrange/energy_parts.h) in
 * its compact form, and every row goes through the LaTeX listing's line
 * breaking (latex_lines.h), so the two documents look alike.
 *
 * An expression too long to read (a spatial arm's velocities, its entries of
 * M) is not printed: the row says what it is in terms of named quantities
 * already shown (v_k, omega_k, M_ij, ...), so that a 7-joint arm still gives
 * a few pages; `symdyn latex` lists those in full.
 */
#include <stdio.h>
#include <string.h>

#include "codegen/latex_lines.h"
#include "codegen/steps.h"
#include "lagrange/energy_parts.h"
#include "symdyn/emit.h"

/* An expression is printed when its DAG has at most LONG_NODES nodes and
 * its LaTeX shows at most LONG_WIDTH characters (about five lines); beyond,
 * it is named.  The lecture examples' largest step (d/dt dL/dqd of the
 * 2-link arm) has about 60 nodes and 200 characters.  A big model (more
 * than BIG_COORDS coordinates, a body with rotational inertia among its
 * masses) has hundreds of such steps: there an expression is printed only
 * when it fits BIG_WIDTH (two lines), a Christoffel symbol one line, so
 * that the PUMA's and the iiwa's documents stay a few pages. */
#define LONG_NODES 150
#define LONG_WIDTH 300
#define BIG_COORDS 4
#define BIG_WIDTH 110
#define BIG_SYMBOL_WIDTH 52
/* The equations of motion, already shown per coordinate, are shown again
 * in full at the end (test_steps reads them back) while they take at most
 * REPEAT_LINES lines per coordinate (the 2-link arm: 5 lines in all, the
 * 3-joint spatial arm 18), else as the matrix equation. */
#define REPEAT_LINES 7

typedef struct steps {
    const sd_dynamics *d;
    sd_ctx *ctx;
    sd_buf *out;
    sd_buf tmp;   /* one block, before numbering */
    sd_buf lbl;   /* labels */
    sd_buf probe; /* width measurements */
    sd_expr **state;
    size_t budget;
    size_t width; /* the widest expression printed (LONG_WIDTH, BIG_WIDTH) */
    int big;
    int rows;     /* rows in the open block */
} steps;

static sd_status st_fail(steps *s)
{
    sd_status st = sd_ctx_status(s->ctx);
    return st != SD_OK ? st : SD_ENOMEM;
}

static sd_expr *form(steps *s, sd_expr *e)
{
    return sd__compact_form(s->ctx, e, 3 * s->d->n, s->state, &s->budget);
}

/* 1 if e is short enough to print (see LONG_NODES). */
static int printable(steps *s, sd_expr *e)
{
    if (!e) return 1;
    if (sd_expr_dag_size(s->ctx, e) > LONG_NODES) return 0;
    s->probe.len = 0;
    if (sd_print_latex(e, &s->probe) != SD_OK || !s->probe.data) return 0;
    return sd__latex_width(s->probe.data) <= s->width;
}

/* The lines of a display: its rows and continuation lines. */
static size_t line_count(const char *text)
{
    size_t n = 1;
    const char *p = text;
    while (p && (p = strstr(p, "\\\\\n")) != NULL) n++, p++;
    return n;
}

static void block_begin(steps *s)
{
    s->tmp.len = 0;
    s->rows = 0;
    sd_buf_puts(&s->tmp, "\\begin{align*}\n");
}

/* Copies text to the output as numbered displays: each row of an align (and
 * each equation) gets a number, its continuation lines none. */
static void put_numbered(steps *s, const char *text)
{
    static const char *const from[] = {"\\begin{align*}", "\\end{align*}", "\\begin{equation*}",
                                       "\\end{equation*}", " \\\\\n&\\quad"};
    static const char *const to[] = {"\\begin{align}", "\\end{align}", "\\begin{equation}",
                                     "\\end{equation}", " \\nonumber \\\\\n&\\quad"};
    const char *p = text;
    while (p && *p) {
        size_t k, best = 0, at = strlen(p);
        for (k = 0; k < sizeof from / sizeof from[0]; k++) {
            const char *h = strstr(p, from[k]);
            if (h && (size_t)(h - p) < at) at = (size_t)(h - p), best = k;
        }
        sd_buf_putn(s->out, p, at);
        if (!p[at]) break;
        sd_buf_puts(s->out, to[best]);
        p += at + strlen(from[best]);
    }
}

static sd_status block_end(steps *s)
{
    if (s->rows) {
        sd_buf_puts(&s->tmp, "\n\\end{align*}\n");
        put_numbered(s, s->tmp.data);
    }
    s->tmp.len = 0;
    return s->tmp.failed || s->out->failed ? SD_ENOMEM : SD_OK;
}

/* A row `lhs = between e`, or `lhs = between ref` where e is too long to
 * read (ref: what it is, in quantities named before). */
static sd_status row(steps *s, const char *lhs, const char *between, sd_expr *e, const char *ref)
{
    if (!e) return st_fail(s);
    if (s->rows++) sd_buf_puts(&s->tmp, " \\\\\n");
    if (ref && !printable(s, e)) {
        sd_buf_printf(&s->tmp, "%s &= %s%s", lhs, between, ref);
        return SD_OK;
    }
    return sd__latex_row(&s->tmp, s->ctx, lhs, between, e);
}

/* The LaTeX of e (a symbol), in s->lbl until the next call. */
static const char *latex_of(steps *s, sd_expr *e)
{
    s->lbl.len = 0;
    if (sd_print_latex(e, &s->lbl) != SD_OK || !s->lbl.data) return "";
    return s->lbl.data;
}

static void put_symbols(steps *s, size_t n, sd_expr *(*get)(const sd_model *, size_t))
{
    size_t i;
    for (i = 0; i < n; i++) {
        sd_buf_puts(s->out, i ? (i + 1 == n ? " and $" : ", $") : "$");
        sd_buf_puts(s->out, latex_of(s, get(s->d->model, i)));
        sd_buf_puts(s->out, "$");
    }
}

static sd_status section_coordinates(steps *s)
{
    const sd_model *m = s->d->model;
    size_t n = s->d->n, i;
    /* long names (a URDF's joints) leave no room to break a line: sloppypar */
    sd_buf_puts(s->out, "\\subsection*{Coordinates and parameters}\n\\begin{sloppypar}\n");
    sd_buf_puts(s->out, n == 1 ? "The generalized coordinate is " : "The generalized coordinates are ");
    for (i = 0; i < n; i++) {
        sd_buf_puts(s->out, i ? (i + 1 == n ? " and $" : ", $") : "$");
        sd_buf_printf(s->out, "q_{%zu}", i + 1);
        {
            char qi[32];
            snprintf(qi, sizeof qi, "q_{%zu}", i + 1);
            if (strcmp(latex_of(s, sd_model_q(m, i)), qi) != 0) {
                sd_buf_puts(s->out, " = ");
                sd_buf_puts(s->out, s->lbl.data);
            }
        }
        sd_buf_puts(s->out, sd_model_coord_kind(m, i) == SD_REVOLUTE ? "$ (an angle)" : "$ (a length)");
    }
    sd_buf_puts(s->out, ".\n");
    if (sd_model_nparams(m)) {
        sd_buf_puts(s->out, "The parameters are ");
        put_symbols(s, sd_model_nparams(m), sd_model_param);
        sd_buf_puts(s->out, ".\n");
    }
    sd_buf_puts(s->out, "\\end{sloppypar}\n\n");
    return s->out->failed ? SD_ENOMEM : SD_OK;
}


static int all_null_or_zero(sd_expr *const *v, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++)
        if (v[i] && !sd_expr_is_zero(v[i])) return 0;
    return 1;
}

/* The nonzero components of a vector of body k as rows (kind 0: the
 * position x_k, y_k, z_k; 1: the velocity; 2: the angular velocity), or one
 * row `name = ref` where a component is too long to read. */
static sd_status vector_rows(steps *s, sd_expr *const v[3], int kind, size_t k, const char *name,
                             const char *ref)
{
    static const char axis[3] = {'x', 'y', 'z'};
    sd_expr *e[3];
    char lhs[64];
    int r;
    size_t total = 0;
    sd_status st = SD_OK;
    for (r = 0; r < 3; r++) {
        if (!(e[r] = form(s, v[r]))) return st_fail(s);
        /* printable() leaves e[r]'s LaTeX in the probe.  On a big model the
         * whole vector must fit BIG_WIDTH: a CAD export's joint names make
         * each component a row of two lines (tests/latex/torso.urdf, 14
         * bodies: nine pages) */
        if (!printable(s, e[r]) ||
            (s->big && (total += sd__latex_width(s->probe.data ? s->probe.data : "")) > s->width)) {
            if (s->rows++) sd_buf_puts(&s->tmp, " \\\\\n");
            sd_buf_printf(&s->tmp, "%s &= %s", name, ref);
            return SD_OK;
        }
    }
    if (all_null_or_zero(e, 3)) return row(s, name, "", e[0], NULL);
    for (r = 0; r < 3 && st == SD_OK; r++) {
        if (sd_expr_is_zero(e[r])) continue;
        if (kind == 0) snprintf(lhs, sizeof lhs, "%c_{%zu}", axis[r], k);
        else if (kind == 1) snprintf(lhs, sizeof lhs, "\\dot{%c}_{%zu}", axis[r], k);
        else snprintf(lhs, sizeof lhs, "\\omega_{%zu,%c}", k, axis[r]);
        st = row(s, lhs, "", e[r], NULL);
    }
    return st;
}

/* Body k (from 1): its centre of mass, velocity, angular velocity, T_k, U_k. */
static sd_status body_steps(steps *s, const sd__mass_part *mp, size_t k)
{
    char name[64], ref[256];
    sd_status st;
    sd_buf_puts(s->out, mp->body ? "\\paragraph{Body " : "\\paragraph{Point mass ");
    sd_buf_puts(s->out, "\\texttt{");
    sd__latex_text(s->out, mp->name ? mp->name : "");
    sd_buf_printf(s->out, "} ($k = %zu$, mass $", k);
    sd_buf_puts(s->out, latex_of(s, mp->mass));
    sd_buf_puts(s->out, "$).}\n");
    block_begin(s);
    snprintf(name, sizeof name, "p_{%zu}", k);
    st = vector_rows(s, mp->pos, 0, k, name, "\\text{(long: \\texttt{symdyn latex --frames} lists the poses)}");
    snprintf(name, sizeof name, "v_{%zu}", k);
    snprintf(ref, sizeof ref, "\\sum_{j} \\frac{\\partial p_{%zu}}{\\partial q_{j}} \\dot{q}_{j}", k);
    if (st == SD_OK) st = vector_rows(s, mp->vel, 1, k, name, ref);
    snprintf(name, sizeof name, "\\omega_{%zu}", k);
    snprintf(ref, sizeof ref, "\\sum_{j} J_{\\omega %zu, j} \\dot{q}_{j}", k);
    if (st == SD_OK && mp->omega[0]) st = vector_rows(s, mp->omega, 2, k, name, ref);
    /* the named forms say "m" for the body's mass, given in the heading */
    if (st == SD_OK) {
        snprintf(name, sizeof name, "T_{%zu}", k);
        if (mp->omega[0])
            snprintf(ref, sizeof ref,
                     "\\frac{1}{2} m v_{%zu}^{T} v_{%zu} + \\frac{1}{2} \\omega_{%zu}^{T} I_{%zu} \\omega_{%zu}", k, k, k,
                     k, k);
        else
            snprintf(ref, sizeof ref, "\\frac{1}{2} m v_{%zu}^{T} v_{%zu}", k, k);
        st = row(s, name, "", form(s, mp->T), ref);
    }
    if (st == SD_OK && !sd_expr_is_zero(mp->U)) {
        snprintf(name, sizeof name, "U_{%zu}", k);
        snprintf(ref, sizeof ref, "-m \\, g^{T} p_{%zu}", k);
        st = row(s, name, "", form(s, mp->U), ref);
    }
    return st == SD_OK ? block_end(s) : st;
}

/* "T_{1} + T_{2} + ... = " into b, the names of the nonzero parts. */
static void parts_sum(sd_buf *b, const char *letter, const sd__energy_parts *p, int kinetic,
                      const char *extra1, sd_expr *e1, const char *extra2, sd_expr *e2)
{
    size_t k, nonzero = 0;
    int any = 0;
    b->len = 0;
    for (k = 0; k < p->n; k++) nonzero += !sd_expr_is_zero(kinetic ? p->v[k].T : p->v[k].U);
    /* a dozen bodies would not fit the line */
    if (nonzero > 6) sd_buf_printf(b, "\\sum_{k} %s_{k}", letter), any = 1;
    for (k = 0; k < p->n && nonzero <= 6; k++) {
        sd_expr *e = kinetic ? p->v[k].T : p->v[k].U;
        if (sd_expr_is_zero(e)) continue;
        sd_buf_printf(b, "%s%s_{%zu}", any ? " + " : "", letter, k + 1);
        any = 1;
    }
    if (e1 && !sd_expr_is_zero(e1)) sd_buf_printf(b, "%s%s", any ? " + " : "", extra1), any = 1;
    if (e2 && !sd_expr_is_zero(e2)) sd_buf_printf(b, "%s%s", any ? " + " : "", extra2), any = 1;
    if (any) sd_buf_puts(b, " = ");
}

static sd_status section_energies(steps *s, const sd__energy_parts *p)
{
    const sd_dynamics *d = s->d;
    size_t k, shown = 0;
    sd_status st = SD_OK;
    sd_buf between;
    for (k = 0; k < p->n; k++) shown += !sd_expr_is_zero(p->v[k].T) || !sd_expr_is_zero(p->v[k].U);
    sd_buf_puts(s->out, shown ? "\\subsection*{Energy of each body}\n" : "\\subsection*{Energies}\n");
    if (shown)
        sd_buf_puts(s->out, "For each body $k$: the position $p_{k} = (x_{k}, y_{k}, z_{k})$ of its centre of mass in "
                        "the world frame (components that are zero left out), its velocity $v_{k}$, its angular "
                        "velocity $\\omega_{k}$ in its own frame where it has rotational inertia, then its "
                        "kinetic energy $T_{k}$ and its potential energy $U_{k}$.\n");
    for (k = 0; k < p->n && st == SD_OK; k++)
        if (!sd_expr_is_zero(p->v[k].T) || !sd_expr_is_zero(p->v[k].U)) st = body_steps(s, &p->v[k], k + 1);
    if (st != SD_OK) return st;
    if (!sd_expr_is_zero(p->T_motors) || !sd_expr_is_zero(p->T_terms) || !sd_expr_is_zero(p->U_terms)) {
        sd_buf_puts(s->out, shown ? "\\paragraph{Further energies.} " : "");
        sd_buf_puts(s->out, "The model gives these energies directly");
        sd_buf_puts(s->out, sd_expr_is_zero(p->T_motors) ? "" : " (the rotors of the motors, geared to their joints)");
        sd_buf_puts(s->out, ":\n");
        block_begin(s);
        if (!sd_expr_is_zero(p->T_motors)) st = row(s, "T_{\\mathrm{m}}", "", form(s, p->T_motors), NULL);
        if (st == SD_OK && !sd_expr_is_zero(p->T_terms))
            st = row(s, "T_{\\mathrm{K}}", "", form(s, p->T_terms), NULL);
        if (st == SD_OK && !sd_expr_is_zero(p->U_terms))
            st = row(s, "U_{\\mathrm{P}}", "", form(s, p->U_terms), NULL);
        if (st == SD_OK) st = block_end(s);
        if (st != SD_OK) return st;
    }
    sd_buf_puts(s->out, "\\subsection*{The Lagrangian}\n"
                        "The kinetic and potential energy of the system are the sums over its parts, and "
                        "$L = T - U$:\n");
    sd_buf_init(&between, s->ctx);
    block_begin(s);
    parts_sum(&between, "T", p, 1, "T_{\\mathrm{m}}", p->T_motors, "T_{\\mathrm{K}}", p->T_terms);
    st = row(s, "T", between.data ? between.data : "", form(s, d->T),
             "\\frac{1}{2} \\dot{q}^{T} M(q) \\, \\dot{q}");
    parts_sum(&between, "U", p, 0, "U_{\\mathrm{P}}", p->U_terms, NULL, NULL);
    if (st == SD_OK) st = row(s, "U", between.data ? between.data : "", form(s, d->U), "\\dots");
    if (st == SD_OK) st = row(s, "L", "T - U = ", form(s, d->L), "\\frac{1}{2} \\dot{q}^{T} M(q) \\, \\dot{q} - U");
    sd_buf_free(&between);
    if (st == SD_OK) st = block_end(s);
    if (st != SD_OK || !d->R || sd_expr_is_zero(d->R)) return st;
    sd_buf_puts(s->out, "Friction enters through the Rayleigh dissipation function $R$, whose "
                        "derivatives $\\partial R / \\partial \\dot{q}_{i}$ are the friction forces:\n");
    block_begin(s);
    st = row(s, "R", "", form(s, d->R), NULL);
    return st == SD_OK ? block_end(s) : st;
}

sd_status sd__steps_el_terms(const sd_dynamics *d, size_t i, sd_expr *const *state, size_t *budget,
                             sd_expr *e[4])
{
    sd_ctx *ctx = d->ctx;
    size_t ns = 3 * d->n;
    sd_expr *dldqd = sd_expr_diff(ctx, d->L, d->qd[i]);
    e[0] = sd__compact_form(ctx, dldqd, ns, state, budget);
    e[1] = sd__compact_form(ctx, sd_expr_dt(ctx, dldqd), ns, state, budget);
    e[2] = sd__compact_form(ctx, sd_expr_diff(ctx, d->L, d->q[i]), ns, state, budget);
    e[3] = sd__compact_form(ctx, d->R ? sd_expr_diff(ctx, d->R, d->qd[i]) : sd_expr_int(ctx, 0), ns, state,
                            budget);
    return sd_ctx_status(ctx);
}

/* The labels of the Euler-Lagrange rows of coordinate q (velocity qd,
 * index idx: "1", or "i" for all), and what each is in terms of M, C, G, D. */
typedef struct el_rows {
    char lhs[5][200], ref[5][200];
} el_rows;

static void el_labels(el_rows *r, const char *q, const char *qd, const char *idx)
{
    snprintf(r->lhs[0], sizeof r->lhs[0], "\\frac{\\partial L}{\\partial %s}", qd);
    snprintf(r->lhs[1], sizeof r->lhs[1], "\\frac{d}{dt} \\frac{\\partial L}{\\partial %s}", qd);
    snprintf(r->lhs[2], sizeof r->lhs[2], "\\frac{\\partial L}{\\partial %s}", q);
    snprintf(r->lhs[3], sizeof r->lhs[3], "\\frac{\\partial R}{\\partial %s}", qd);
    snprintf(r->ref[0], sizeof r->ref[0], "\\sum_{j} M_{%s j} \\dot{q}_{j}", idx);
    snprintf(r->ref[1], sizeof r->ref[1],
             "\\sum_{j} \\bigl(M_{%s j} \\ddot{q}_{j} + \\dot{M}_{%s j} \\dot{q}_{j}\\bigr)", idx, idx);
    snprintf(r->ref[2], sizeof r->ref[2],
             "\\frac{1}{2} \\dot{q}^{T} \\frac{\\partial M}{\\partial q_{%s}} \\dot{q} - G_{%s}", idx, idx);
    snprintf(r->ref[3], sizeof r->ref[3], "D_{%s}", idx);
    snprintf(r->ref[4], sizeof r->ref[4],
             "\\sum_{j} M_{%s j} \\ddot{q}_{j} + \\sum_{j} C_{%s j} \\dot{q}_{j} + G_{%s}", idx, idx, idx);
}

static sd_status section_lagrange(steps *s, const char *force)
{
    const sd_dynamics *d = s->d;
    size_t i, r, n = d->n;
    sd_status st = SD_OK;
    int friction = d->R && !sd_expr_is_zero(d->R);
    /* on a long L the derivatives are long too: named, not computed */
    int long_l = !printable(s, form(s, d->L));
    char q[64], qd[80];
    el_rows er;
    sd_buf_puts(s->out, "\\subsection*{The Euler--Lagrange equations}\n"
                        "For each coordinate $q_{i}$, the derivatives of the Lagrangian give the equation\n"
                        "\\begin{equation*}\n\\frac{d}{dt} \\frac{\\partial L}{\\partial \\dot{q}_{i}} - "
                        "\\frac{\\partial L}{\\partial q_{i}}");
    if (friction) sd_buf_puts(s->out, " + \\frac{\\partial R}{\\partial \\dot{q}_{i}}");
    sd_buf_printf(s->out, " = %s_{i}\n\\end{equation*}\n", force);
    if (long_l) {
        /* the same rows for every coordinate: one block, in terms of M, C, G */
        sd_buf_puts(s->out, "Its terms are long; in terms of the matrices below, for every $i$ "
                            "(the force is 0 where a coordinate is not actuated):\n");
        el_labels(&er, "q_{i}", "\\dot{q}_{i}", "i");
        block_begin(s);
        for (r = 0; r < 3 + (size_t)friction; r++) {
            if (s->rows++) sd_buf_puts(&s->tmp, " \\\\\n");
            sd_buf_printf(&s->tmp, "%s &= %s", er.lhs[r], er.ref[r]);
        }
        sd_buf_printf(&s->tmp, " \\\\\n%s_{i} &= %s%s", force, er.ref[4], friction ? " + D_{i}" : "");
        return block_end(s);
    }
    for (i = 0; i < n && st == SD_OK; i++) {
        sd_expr *e[4];
        char idx[24];
        snprintf(q, sizeof q, "%s", latex_of(s, d->q[i]));
        snprintf(qd, sizeof qd, "%s", latex_of(s, d->qd[i]));
        snprintf(idx, sizeof idx, "%zu", i + 1);
        el_labels(&er, q, qd, idx);
        sd_buf_printf(s->out, "\\paragraph{Coordinate $%s$.}\n", q);
        block_begin(s);
        if ((st = sd__steps_el_terms(d, i, s->state, &s->budget, e)) != SD_OK) break;
        for (r = 0; r < 3 + (size_t)friction && st == SD_OK; r++) st = row(s, er.lhs[r], "", e[r], er.ref[r]);
        if (st != SD_OK) break;
        sd_buf_puts(&s->tmp, " \\\\\n");
        if (!sd_model_is_actuated(d->model, i)) sd_buf_puts(&s->tmp, "0 &= ");
        else sd_buf_printf(&s->tmp, "%s_{%zu} &= ", force, i + 1);
        if ((st = sd__latex_equation(&s->tmp, d, i)) == SD_OK) st = block_end(s);
    }
    return st;
}

/* Entries of a matrix: in full where they fit, else by name (listed). */
static sd_status matrix(steps *s, const char *lhs, const char *name, sd_expr **plain, sd_expr **compact,
                        size_t rows, size_t cols, int symmetric)
{
    size_t i, nlong = 0;
    sd_status st = SD_OK;
    for (i = 0; i < rows * cols; i++) {
        sd_expr *e = compact && compact[i] ? compact[i] : plain[i];
        if (!printable(s, e)) nlong++;
    }
    s->tmp.len = 0;
    if (!nlong) {
        st = sd__latex_matrix(&s->tmp, s->ctx, lhs, name, plain, compact, rows, cols, symmetric, 0);
        if (st == SD_OK) put_numbered(s, s->tmp.data);
        s->tmp.len = 0;
        return st;
    }
    /* a bmatrix of the names, then the short entries */
    sd__latex_name_grid(&s->tmp, lhs, name, plain, compact, rows, cols, symmetric);
    put_numbered(s, s->tmp.data);
    sd_buf_printf(s->out, "Of its entries, %zu are too long to read here (\\texttt{symdyn latex} lists them "
                          "with shared sub-expressions); the others are\n", nlong);
    block_begin(s);
    for (i = 0; i < rows * cols && st == SD_OK; i++) {
        size_t r = i / cols, c = i % cols;
        sd_expr *e = compact && compact[i] ? compact[i] : plain[i];
        char lbl[64];
        if ((symmetric && c < r) || !e || sd_expr_is_zero(e) || !printable(s, e)) continue;
        sd__latex_entry_label(lbl, sizeof lbl, name, r, c, rows, cols);
        st = row(s, lbl, "", e, NULL);
    }
    if (st == SD_OK && !s->rows) sd_buf_puts(s->out, "all zero.\n");
    return st == SD_OK ? block_end(s) : st;
}

static sd_status section_matrices(steps *s, const char *force)
{
    const sd_dynamics *d = s->d;
    size_t n = d->n, i, j, k, nlong = 0, nzero = 0;
    sd_status st;
    int show_d = !all_null_or_zero(d->D, n);
    sd_buf_puts(s->out, "\\subsection*{The standard form}\n"
                        "Collecting the accelerations gives the mass matrix $M(q)$, symmetric "
                        "($\\frac{1}{2} \\dot{q}^{T} M \\dot{q} = T$):\n");
    if ((st = matrix(s, "M(q)", "M", d->M, d->M_compact, n, n, 1)) != SD_OK) return st;
    sd_buf_puts(s->out, "The Christoffel symbols of the first kind, "
                        "$c_{ijk} = \\frac{1}{2} \\bigl(\\frac{\\partial M_{ij}}{\\partial q_{k}} + "
                        "\\frac{\\partial M_{ik}}{\\partial q_{j}} - \\frac{\\partial M_{jk}}{\\partial q_{i}}\\bigr)"
                        " = c_{ikj}$, that are not zero:\n");
    block_begin(s);
    for (i = 0; i < n; i++)
        for (j = 0; j < n; j++)
            for (k = j; k < n; k++) {
                sd_expr *c = form(s, sd__christoffel_symbol(s->ctx, n, d->M, d->q, i, j, k));
                char lbl[64];
                int fits;
                if (!c) return st_fail(s);
                if (sd_expr_is_zero(c)) {
                    nzero++;
                    continue;
                }
                s->width = s->big ? BIG_SYMBOL_WIDTH : LONG_WIDTH;
                fits = printable(s, c);
                s->width = s->big ? BIG_WIDTH : LONG_WIDTH;
                if (!fits) {
                    nlong++;
                    continue;
                }
                snprintf(lbl, sizeof lbl, n < 10 ? "c_{%zu%zu%zu}" : "c_{%zu,%zu,%zu}", i + 1, j + 1, k + 1);
                if ((st = row(s, lbl, "", c, NULL)) != SD_OK) return st;
            }
    if (!s->rows) sd_buf_puts(s->out, nlong ? "" : "(none: $M$ is constant).\n");
    if ((st = block_end(s)) != SD_OK) return st;
    if (nlong) sd_buf_printf(s->out, "and %zu more too long to read here.\n", nlong);
    sd_buf_puts(s->out, "They give the Coriolis and centripetal matrix, $C_{ij} = \\sum_{k} c_{ijk} \\dot{q}_{k}$:\n");
    if ((st = matrix(s, "C(q,\\dot{q})", "C", d->C, d->C_compact, n, n, 0)) != SD_OK) return st;
    sd_buf_puts(s->out, "The gravity vector is $G = \\partial U / \\partial q$:\n");
    if ((st = matrix(s, "G(q)", "G", d->G, d->G_compact, n, 1, 0)) != SD_OK) return st;
    if (show_d) {
        sd_buf_puts(s->out, "The friction forces are $D = \\partial R / \\partial \\dot{q}$:\n");
        if ((st = matrix(s, "D(q,\\dot{q})", "D", d->D, d->D_compact, n, 1, 0)) != SD_OK) return st;
    }
    sd_buf_puts(s->out, show_d ? "The equations of motion, $M(q) \\, \\ddot{q} + C(q,\\dot{q}) \\, \\dot{q} + G(q) + D = "
                               : "The equations of motion, $M(q) \\, \\ddot{q} + C(q,\\dot{q}) \\, \\dot{q} + G(q) = ");
    sd_buf_printf(s->out, "%s$, are the Euler--Lagrange equations above:\n", force);
    s->tmp.len = 0;
    if (!s->big) {
        for (i = 0; i < n * n && !nlong; i++)
            if (!printable(s, d->M_compact && d->M_compact[i] ? d->M_compact[i] : d->M[i])) nlong++;
        if ((st = sd__latex_equations(&s->tmp, d, force, nlong != 0, show_d)) != SD_OK) return st;
    }
    /* each row would repeat the one of its coordinate above: on a big
     * model, or where the repeat is long (planar3 with friction: 24 lines,
     * the document's ninth page) */
    if (s->big || line_count(s->tmp.data) > REPEAT_LINES * n) {
        sd_buf_printf(s->out, "\\begin{equation}\nM(q) \\, \\ddot{q} + C(q,\\dot{q}) \\, \\dot{q} + G(q)%s = %s\n"
                              "\\end{equation}\n", show_d ? " + D" : "", force);
    } else {
        put_numbered(s, s->tmp.data);
    }
    s->tmp.len = 0;
    return s->out->failed ? SD_ENOMEM : SD_OK;
}

sd_status sd_emit_latex_steps(const sd_dynamics *d, const sd_latex_opts *opts, sd_buf *out)
{
    int standalone = opts && opts->standalone;
    steps s;
    sd__energy_parts parts;
    sd_status st;
    size_t i, n;
    const char *force, *name;
    if (!d || !d->ctx) return SD_EINVAL;
    if (!out || !d->M || !d->model || d->n == 0)
        return sd_ctx_error(d->ctx, SD_EINVAL, "emit: incomplete dynamics");
    n = d->n;
    memset(&s, 0, sizeof s);
    memset(&parts, 0, sizeof parts);
    s.d = d;
    s.ctx = d->ctx;
    s.out = out;
    s.budget = SD__COMPACT_WORK_TOTAL;
    s.state = sd_ctx_alloc(d->ctx, 3 * n * sizeof *s.state);
    if (!s.state) return st_fail(&s);
    for (i = 0; i < n; i++) s.state[i] = d->q[i], s.state[n + i] = d->qd[i], s.state[2 * n + i] = d->qdd[i];
    sd_buf_init(&s.tmp, d->ctx);
    sd_buf_init(&s.lbl, d->ctx);
    sd_buf_init(&s.probe, d->ctx);
    force = sd__latex_force(d);
    name = sd_model_name(d->model);
    if (standalone)
        sd_buf_puts(out, "\\documentclass{article}\n\\usepackage{amsmath}\n\\allowdisplaybreaks\n"
                         "\\begin{document}\n");
    if (n > 10) sd_buf_printf(out, "\\setcounter{MaxMatrixCols}{%zu}\n", n);
    /* ragged: a model name is one word that TeX cannot hyphenate */
    sd_buf_puts(out, "\\section*{\\raggedright The dynamics of ");
    sd__latex_text(out, name && name[0] ? name : "the model");
    sd_buf_puts(out, ", step by step}\n"
                     "The equations of motion follow from the Lagrangian $L = T - U$, the kinetic "
                     "minus the potential energy, derived by symdyn.\n\n");
    s.width = LONG_WIDTH;
    st = section_coordinates(&s);
    if (st == SD_OK) st = sd__model_energy_parts(d->model, &parts);
    for (i = 0; st == SD_OK && n > BIG_COORDS && i < parts.n; i++)
        if (parts.v[i].omega[0]) s.big = 1;
    if (s.big) s.width = BIG_WIDTH;
    if (st == SD_OK) st = section_energies(&s, &parts);
    sd__energy_parts_free(d->model, &parts);
    if (st == SD_OK) st = section_lagrange(&s, force);
    if (st == SD_OK) st = section_matrices(&s, force);
    if (st == SD_OK && standalone) sd_buf_puts(out, "\\end{document}\n");
    sd_buf_free(&s.tmp);
    sd_buf_free(&s.lbl);
    sd_buf_free(&s.probe);
    sd_ctx_dealloc(d->ctx, s.state, 3 * n * sizeof *s.state);
    if (st != SD_OK) return st;
    /* a failed allocation while measuring or in a scratch buffer leaves only
     * the context's status behind */
    if ((st = sd_ctx_status(d->ctx)) != SD_OK) return st;
    return out->failed ? SD_ENOMEM : SD_OK;
}
