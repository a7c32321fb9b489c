/*
 * src/codegen/codegen_kinreg.c -- the header's kinematics and regressor
 * functions (sd_codegen_opts.frames, .regressor), as optional functions of
 * codegen_extra.c:
 *
 *   NAME_pose_<f>(p, q, T)               world <- f, row-major 4x4
 *   NAME_jacobian_<f>(p, q, J)           6 x n, linear rows then angular, world axes
 *   NAME_jacobian_dot_qd_<f>(p, q, qd, a)  dJ/dt qd (6)
 *   NAME_regressor(p, q, qd, qdd, Y)     n x NAME_NSTD
 *   NAME_regressor_tau0(p, q, qd, qdd, tau0)  tau = Y pi + tau0
 *   NAME_std_params(p, pi)               NAME_NSTD
 *   NAME_base_regressor(p, q, qd, qdd, Yb)  n x NAME_NBASE
 *   NAME_base_params(p, beta)            NAME_NBASE
 *
 * with the macros NAME_NSTD, NAME_NBASE and NAME_FRAMES(X) (X(ident,
 * "frame name") per emitted frame, to loop over them at compile time).
 * docs/generated-code.md describes the contract.
 */
#include <stdio.h>
#include <string.h>

#include "codegen_internal.h"
#include "symdyn/ident.h"
#include "symdyn/kinematics.h"

/* ---- frame names ---------------------------------------------------------- */

/* A frame name as the tail of a C identifier: other characters become '_'.
 * A tail starting with "dot_qd_" is prefixed with "f_": NAME_jacobian_<tail>
 * would otherwise be NAME_jacobian_dot_qd_<rest>, the Jdot qd function of a
 * frame whose tail is <rest>. */
static void mangle(const char *name, char *out, size_t cap)
{
    size_t i, o = 0;
    if (strncmp(name, "dot_qd_", 7) == 0 || !name[0]) {
        out[o++] = 'f';
        out[o++] = '_';
    }
    for (i = 0; name[i] && o + 1 < cap; i++) {
        char c = name[i];
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
        out[o++] = ok ? c : '_';
    }
    out[o] = 0;
}

/* An interned name: symbols' names live as long as the context, so the
 * names of stats (sd_codegen_stats_n) outlive the call. */
static const char *ctx_name(const gen *g, const char *s)
{
    sd_expr *e = sd_expr_sym(g->ctx, s);
    return e ? sd_expr_name(e) : NULL;
}

/* selected[f] = 1 for the frames of opts->frames: "" the leaf frames (no
 * other frame's parent), else the comma-separated names.  An unknown name
 * is an error that lists the model's frames. */
static sd_status select_frames(const gen *g, const sd_model *m, const char *names, unsigned char *sel)
{
    size_t nf = sd_model_nframes(m), f;
    if (!*names) {
        for (f = 0; f < nf; f++) sel[f] = 1;
        for (f = 0; f < nf; f++) {
            int p = sd_model_frame_parent(m, f);
            if (p >= 0) sel[p] = 0;
        }
        return SD_OK;
    }
    while (*names) {
        const char *e = strchr(names, ',');
        size_t len = e ? (size_t)(e - names) : strlen(names);
        int found = 0;
        for (f = 0; f < nf; f++) {
            const char *fn = sd_model_frame_name(m, f);
            if (strlen(fn) == len && strncmp(fn, names, len) == 0) sel[f] = 1, found = 1;
        }
        if (!found) {
            sd_buf b;
            sd_status st;
            sd_buf_init(&b, g->ctx);
            for (f = 0; f < nf; f++) sd_buf_printf(&b, "%s%s", f ? ", " : "", sd_model_frame_name(m, f));
            st = sd_ctx_error(g->ctx, SD_EINVAL, "codegen: no frame '%.*s'; the model's frames: %s",
                              (int)(len > 200 ? 200 : len), names,
                              nf ? (b.data && !b.failed ? b.data : "?") : "none");
            sd_buf_free(&b);
            return st;
        }
        names += len + (e != NULL);
    }
    return SD_OK;
}

/* 1 if a frame selected before f has the tail t */
static int tail_taken(char (*tails)[128], const unsigned char *sel, size_t f, const char *t)
{
    size_t k;
    for (k = 0; k < f; k++)
        if (sel[k] && strcmp(tails[k], t) == 0) return 1;
    return 0;
}

static void kin_free(void *k) { sd_kinematics_free(k); }
static void reg_free(void *r) { sd_regressor_free(r); }
static void base_free(void *b) { sd_base_free(b); }

/* A string kept until the extras are freed. */
static const char *keep_str(const gen *g, cg_extras *x, const char *s)
{
    size_t len = strlen(s);
    char *c = sd__cg_extras_keep(g, x, len + 1);
    if (c) memcpy(c, s, len + 1);
    return c;
}

/* Adds one function of `nforms` forms of one array each. */
static sd_status add_func(const gen *g, cg_extras *x, const char *name, int args, const char *arr,
                          size_t rows, size_t cols, sd_expr *const *const *forms, size_t nforms,
                          const char *doc)
{
    cg_func f;
    cg_array *a = sd__cg_extras_keep(g, x, nforms * sizeof *a);
    size_t k;
    if (!a) return SD_ENOMEM;
    for (k = 0; k < nforms; k++) {
        a[k].name = arr;
        a[k].rows = rows;
        a[k].cols = cols;
        a[k].e = forms[k];
        a[k].symmetric = 0;
    }
    memset(&f, 0, sizeof f);
    f.name = ctx_name(g, name);
    f.args = args;
    f.nout = 1;
    f.nforms = nforms;
    f.out = a;
    f.doc = doc ? keep_str(g, x, doc) : NULL;
    if (!f.name || (doc && !f.doc) || sd__cg_extras_add(g, x, &f) < 0) return SD_ENOMEM;
    return SD_OK;
}

#define A_P (1 << V_P)
#define A_Q (1 << V_Q)
#define A_QD (1 << V_QD)
#define A_QDD (1 << V_QDD)

/* The kinematics of the selected frames.  Two forms each: the entries in
 * the trigonometric normal form (as sd_model_kinematics simplifies them)
 * and as the DAGs of the frame composition; the cheaper is emitted (the
 * normal form wins for J and Jdot qd, the DAG where products of rotations
 * share more). */
static sd_status add_kinematics(const gen *g, const char *names, cg_extras *x)
{
    const sd_model *m = g->d->model;
    size_t nf = sd_model_nframes(m), f, n = g->n, nsel = 0;
    unsigned char *sel = sd__cg_extras_keep(g, x, nf);
    char (*tails)[128] = sd__cg_extras_keep(g, x, (nf ? nf : 1) * sizeof *tails);
    sd_kinematics_opts dag = {1};
    sd_kinematics *ks, *kd;
    sd_buf macro;
    sd_status st;
    if (!sel || !tails) return SD_ENOMEM;
    st = select_frames(g, m, names, sel);
    if (st != SD_OK) return st;
    ks = sd_model_kinematics(m, NULL);
    if (!ks || sd__cg_extras_own(g, x, ks, kin_free)) return ks ? SD_ENOMEM : sd_ctx_status(g->ctx);
    kd = sd_model_kinematics(m, &dag);
    if (!kd || sd__cg_extras_own(g, x, kd, kin_free)) return kd ? SD_ENOMEM : sd_ctx_status(g->ctx);
    sd_buf_init(&macro, g->ctx);
    sd_buf_printf(&macro, "/* the frames with pose, jacobian and jacobian_dot_qd functions:\n"
                          " * X(identifier tail, frame name) */\n#define %s_FRAMES(X)", g->prefix);
    for (f = 0; f < nf && st == SD_OK; f++) {
        const char *fname = sd_model_frame_name(m, f);
        char name[200], doc[400];
        size_t dup = 1;
        const char *s;
        if (!sel[f]) continue;
        /* distinct tails: a second frame mangled alike gets _2, _3, ... */
        mangle(fname, tails[f], sizeof tails[f] - 24);
        if (tail_taken(tails, sel, f, tails[f])) {
            char base[128];
            memcpy(base, tails[f], sizeof base);
            do snprintf(tails[f], sizeof tails[f], "%.100s_%zu", base, ++dup);
            while (tail_taken(tails, sel, f, tails[f]));
        }
        sd_buf_printf(&macro, " \\\n    X(%s, \"", tails[f]);
        for (s = fname; *s; s++) {
            char c = (unsigned char)*s < 32 || *s == 127 ? '?' : *s;
            if (c == '"' || c == '\\') sd_buf_putn(&macro, "\\", 1);
            sd_buf_putn(&macro, &c, 1);
        }
        sd_buf_puts(&macro, "\")");
        nsel++;
        {
            sd_expr *const *fT[2] = {ks->frames[f].T, kd->frames[f].T};
            sd_expr *const *fJ[2] = {ks->frames[f].J, kd->frames[f].J};
            sd_expr *const *fA[2] = {ks->frames[f].Jdqd, kd->frames[f].Jdqd};
            snprintf(name, sizeof name, "pose_%s", tails[f]);
            snprintf(doc, sizeof doc, "T = world <- frame %.200s, row-major 4x4 (R, origin; 0 0 0 1)", fname);
            st = add_func(g, x, name, A_P | A_Q, "T", 4, 4, fT, 2, doc);
            snprintf(name, sizeof name, "jacobian_%s", tails[f]);
            snprintf(doc, sizeof doc,
                     "J (6 x n): (v, w) = J qd, v the velocity of %.200s's origin, w its\n"
                     "angular velocity, both in world axes", fname);
            if (st == SD_OK) st = add_func(g, x, name, A_P | A_Q, "J", 6, n, fJ, 2, doc);
            snprintf(name, sizeof name, "jacobian_dot_qd_%s", tails[f]);
            snprintf(doc, sizeof doc, "a = dJ/dt qd of frame %.200s: (dv/dt, dw/dt) = J qdd + a", fname);
            if (st == SD_OK) st = add_func(g, x, name, A_P | A_Q | A_QD, "a", 6, 1, fA, 2, doc);
        }
    }
    /* defined also when empty (a model without frames): code looping over
     * the frames compiles either way */
    if (st == SD_OK) {
        sd_buf_puts(&macro, "\n");
        if (macro.failed) st = SD_ENOMEM;
        else st = sd__cg_extras_define(g, x, macro.data) ? SD_ENOMEM : SD_OK;
    }
    sd_buf_free(&macro);
    return st;
}

/* The regressor, its base columns, tau0 and the parameter maps.  Y is the
 * Newton-Euler regressor as built (sd_regressor_opts.no_simplify): its
 * entries share the recursion's subexpressions, which the normal form
 * expands away (PUMA base regressor: 1,958 operations as built, 6,600 in
 * the normal form). */
static sd_status add_regressor(const gen *g, cg_extras *x)
{
    const sd_model *m = g->d->model;
    sd_regressor_opts ro = {1};
    sd_regressor *r = sd_model_regressor(m, &ro);
    sd_base *b;
    sd_expr **Yb;
    size_t n = g->n, i, j;
    sd_status st;
    char def[2 * sizeof g->prefix + 160];
    if (!r || sd__cg_extras_own(g, x, r, reg_free)) return r ? SD_ENOMEM : sd_ctx_status(g->ctx);
    b = sd_regressor_base(r, NULL);
    if (!b || sd__cg_extras_own(g, x, b, base_free)) return b ? SD_ENOMEM : sd_ctx_status(g->ctx);
    Yb = sd__cg_extras_keep(g, x, (n * b->nbase > 0 ? n * b->nbase : 1) * sizeof *Yb);
    if (!Yb) return SD_ENOMEM;
    for (i = 0; i < n; i++)
        for (j = 0; j < b->nbase; j++) Yb[i * b->nbase + j] = r->Y[i * r->nstd + b->cols[j]];
    snprintf(def, sizeof def,
             "/* standard and base inertial parameters (regressor, base_regressor) */\n"
             "#define %s_NSTD %zu\n#define %s_NBASE %zu\n",
             g->prefix, r->nstd, g->prefix, b->nbase);
    if (sd__cg_extras_define(g, x, def)) return SD_ENOMEM;
    st = add_func(g, x, "regressor", A_P | A_Q | A_QD | A_QDD, "Y", n, r->nstd,
                  (sd_expr *const *const[]){r->Y}, 1,
                  "Y (n x NSTD, row-major): tau = Y pi + tau0 with pi = std_params(p)\n"
                  "(docs/generated-code.md); p only for the model's geometric parameters");
    if (st == SD_OK)
        st = add_func(g, x, "regressor_tau0", A_P | A_Q | A_QD | A_QDD, "tau0", n, 1,
                      (sd_expr *const *const[]){r->tau0}, 1,
                      "tau0 (n): the terms no standard parameter describes (the model's\n"
                      "general kinetic, potential, dissipation statements; 0 without them)");
    if (st == SD_OK)
        st = add_func(g, x, "std_params", A_P, "pi", r->nstd, 1, (sd_expr *const *const[]){r->pi}, 1,
                      "pi (NSTD): per body m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz about\n"
                      "its frame origin; per point mass m; per coordinate Ia, Fv, Fc");
    if (st == SD_OK)
        st = add_func(g, x, "base_regressor", A_P | A_Q | A_QD | A_QDD, "Yb", n, b->nbase,
                      (sd_expr *const *const[]){Yb}, 1,
                      "Yb (n x NBASE, row-major): tau = Yb beta + tau0, beta = base_params(p)");
    if (st == SD_OK)
        st = add_func(g, x, "base_params", A_P, "beta", b->nbase, 1,
                      (sd_expr *const *const[]){b->beta_model}, 1,
                      "beta (NBASE): the base parameters (symdyn base prints their groupings)");
    return st;
}

sd_status sd__cg_add_kinreg(const gen *g, const sd_codegen_opts *opts, cg_extras *x)
{
    sd_status st = SD_OK;
    if (opts && opts->frames) st = add_kinematics(g, opts->frames, x);
    if (st == SD_OK && opts && opts->regressor) st = add_regressor(g, x);
    return st;
}
