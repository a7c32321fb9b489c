/*
 * src/codegen/codegen_internal.h -- what the files of the C header share
 * (codegen_c.c: the fixed functions, choosing among forms, printing;
 * codegen_extra.c: the optional functions, described by lists of output
 * arrays; codegen_ldl.c: M, the bias and the LDL^T of M; codegen_names.c,
 * codegen_trig.c: renamed names, the sincos kernel).  Private to
 * src/codegen.
 */
#ifndef SYMDYN_CODEGEN_INTERNAL_H
#define SYMDYN_CODEGEN_INTERNAL_H

#include "expr/ptrmap.h"
#include "lagrange/model_build.h"
#include "lower/lower.h"
#include "symdyn/codegen.h"

typedef struct cg_extras cg_extras;

typedef struct gen {
    const sd_dynamics *d;
    sd_ctx *ctx;
    size_t n, np;
    int fl;
    int libm_trig;  /* 1: sin/cos of <math.h>; 0: the header's P_sincos */
    int wrapped;    /* the kernel may assume |angle| <= 2 pi (--assume-wrapped) */
    int target;     /* SD_TARGET_*: the class of the flash and stack estimates */
    size_t max_inline; /* a function of more operations names its temporaries by
                        * reused variables (sd_codegen_opts.max_inline_ops) */
    char prefix[SD__NAME_MAX + 3]; /* every model name fits, with "m_" before a digit */
    char **pname;   /* mangled parameter names */
    size_t *pnamesz;
    sd_memo syms;      /* symbol -> vc * 2^24 + index */
    ir *pool;          /* CG_POOL lowering tables reused from build to build
                        * (codegen_c.c): a small model's lowering costs less
                        * than growing fresh tables for every variant */
} gen;

#define CG_POOL 3

/* One output array of an optional function: rows x cols entries, row-major,
 * printed as `name[i]`.  Entries are expressions of the symbols of the
 * function's argument classes; NULL entries are zeros (structural zeros are
 * written as 0, no work).  symmetric (rows == cols): only the lower half is
 * lowered, the upper half copies it. */
typedef struct cg_array {
    const char *name;
    size_t rows, cols;
    sd_expr *const *e;
    int symmetric;
} cg_array;

struct cg_func;
/* An IR builder instead of lowering the arrays (e.g. a factorisation before
 * them): fills os, returns 0, -1 on error, 1 if the form does not apply. */
typedef int (*cg_build_fn)(const gen *g, const struct cg_func *f, size_t form, ir *r, outs *os);

/* An optional function of the header, NAME_<name>(args..., outputs...).
 * args: 1 << V_P | 1 << V_Q ... (lower.h), printed in the header's order p,
 * q, qd, qdd, tau; a function may take p only, or omit p.  The arrays of
 * form k are out[k * nout .. k * nout + nout); every form is lowered (also
 * with the sums lowered smallest first) and the cheapest is emitted, as the
 * fixed functions choose among theirs.  doc: the comment above the
 * function and its line under FUNCTIONS in the banner (plain text, lines
 * separated by '\n', no comment markers).  status: the function returns
 * int, 0 or 1 where an OP_CHECK of the IR fails; then every output is NaN. */
typedef struct cg_func {
    const char *name;
    int args;
    size_t nout, nforms;
    const cg_array *out;
    const char *doc;
    int status;
    cg_build_fn build; /* NULL: lower the arrays of the form; else it builds
                        * forms 0 .. nforms-1 and out holds the nout arrays
                        * only for their names and sizes */
    const void *ud;    /* the builder's data */
} cg_func;

/* Lowers the arrays of form `form` of f into r/os (the default builder;
 * custom builders call it for the arrays they do not compute otherwise). */
int sd__cg_lower_arrays(const gen *g, const cg_func *f, size_t form, ir *r, outs *os);

/* The optional functions sd_codegen_opts asks for, in header order. */
sd_status sd__cg_extras_new(const gen *g, const sd_codegen_opts *opts, cg_extras **out);
size_t sd__cg_extras_count(const cg_extras *x);
const cg_func *sd__cg_extras_get(const cg_extras *x, size_t i);
void sd__cg_extras_free(const gen *g, cg_extras *x);

/* The optional functions of the derivatives of the dynamics
 * (codegen_deriv.c); appends to the list of codegen_extra.c. */
sd_status sd__cg_derivatives_add(const gen *g, cg_extras *x);
/* Macros of the optional functions (NAME_NSTD, ...): text the header
 * defines after NAME_real, before the functions (sd__cg_extras_defines; ""
 * if none).  -1 on out of memory. */
int sd__cg_extras_define(const gen *g, cg_extras *x, const char *text);
const char *sd__cg_extras_defines(const cg_extras *x);
/* The kinematics and regressor functions opts->frames and ->regressor ask
 * for (codegen_kinreg.c). */
sd_status sd__cg_add_kinreg(const gen *g, const sd_codegen_opts *opts, cg_extras *x);

/* Appends f (copied; its arrays and doc must outlive x).  Returns the copy's
 * index or -1 on out of memory. */
int sd__cg_extras_add(const gen *g, cg_extras *x, const cg_func *f);
/* Memory kept until sd__cg_extras_free (zeroed); NULL on out of memory. */
void *sd__cg_extras_keep(const gen *g, cg_extras *x, size_t size);
/* obj is released by fn(obj) in sd__cg_extras_free (at once, and -1, on out
 * of memory). */
int sd__cg_extras_own(const gen *g, cg_extras *x, void *obj, void (*fn)(void *));

/* Entry i of the compact form where asked for and present, else of the
 * plain one (NULL arrays: NULL). */
sd_expr *sd__cg_pick(sd_expr **plain, sd_expr **compact, size_t i, int compact_form);
/* The LDL^T factorisation of forward_dynamics (codegen_ldl.c), shared by the
 * functions that solve with M: A holds the lower half of M (n x n nodes);
 * X, L (n x n) and inv (n) receive the factor: pivots X[j*n+j], L[i*n+j]
 * below the diagonal, inv[j] = 1/pivot or -1 where the column is empty.
 * Every pivot is checked against n eps tr(M) (OP_CHECK).  Then
 * sd__cg_ldl_solve overwrites y (n nodes) with M^-1 y. */
void sd__cg_ldl_factor(ir *r, size_t n, const int *A, int *X, int *L, int *inv);
void sd__cg_ldl_solve(ir *r, size_t n, const int *X, const int *L, const int *inv, int *y);
/* qdd = M^-1 (tau - V - G - D) by the above, as forward_dynamics (form:
 * plain, or the compact entries where present with `compact`; `reversed`:
 * the coordinates factored in reverse order, no fill-in on a tree numbered
 * parents first): A, X, L (n x n) and inv (n) receive M's lower half and
 * its factor (in the factorisation's order). */
void sd__cg_forward_qdd(const gen *g, int compact, int reversed, ir *r, int *A, int *X, int *L, int *inv, int *qdd);

/* A parameter name that the header renames (codegen_names.c): a C keyword,
 * a name or macro of the C library, a generated name, a macro of prefix P. */
int sd__cg_reserved_name(const char *P, const char *s);
/* NAME_sincos, emitted once before the first function that calls it
 * (codegen_trig.c). */
void sd__cg_emit_sincos_kernel(const gen *g, sd_buf *b);

/* codegen_order.c: the statement order, lifetimes and shared variables of
 * a lowered function. */
/* The order emit_function prints a function in: the sines and cosines,
 * then the other temporaries by id (ord NULL) or in the order ord lists
 * (nord ids), then the stores of the outputs, or where early is set those
 * of early->o right after the temporaries they read (stores_early). */
typedef struct plan {
    const outs *early;
    int *ord;
    size_t nord, ordsz;
    int trig_in_ord; /* ord lists the sines and cosines too, each pair where its
                      * body's block starts (sd__cg_body_order) */
} plan;
/* 1 if temporary id is printed inside its one user instead of as a line */
int sd__cg_is_inlined(const ir *r, const prog *p, int id);
/* forward_dynamics' order: each temporary right before the first test or
 * result that needs it (fills pl->ord); -1 on out of memory */
int sd__cg_dfs_order(const gen *g, const ir *r, const prog *p, const outs *os, plan *pl);
/* a function over the inline budget with its outputs stored at the end: the
 * statements by body (the newest coordinate each reads), sines and cosines
 * included (fills pl->ord); -1 on out of memory */
int sd__cg_body_order(const gen *g, const ir *r, const prog *p, plan *pl);
/* 1 if node i is printed in pass 0 (sines and cosines first) or 1 of pl */
int sd__cg_in_pass(const ir *r, const plan *pl, size_t i, int pass);
/* per output of os, the temporary after which it is stored when stores are
 * early (*nbytes: the array's size for sd_ctx_dealloc); NULL on out of memory */
int *sd__cg_early_anchors(const gen *g, const ir *r, const prog *p, const outs *os, size_t *nbytes);
/* the most temporaries live at once in the order pl */
size_t sd__cg_max_live(const gen *g, const ir *r, const prog *p, const plan *pl);
/* variables shared by temporaries whose lifetimes do not overlap (p's slot
 * of each); returns their number */
size_t sd__cg_assign_slots(const gen *g, const ir *r, const plan *pl, prog *p);

#endif
