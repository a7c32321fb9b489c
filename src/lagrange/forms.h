/*
 * src/lagrange/forms.h -- the choice among a quantity's exact forms
 * (forms.c), private to lagrange: derive.c builds the quantities, forms.c
 * keeps per quantity the form whose generated code has the fewest
 * operations.
 */
#ifndef SYMDYN_LAGRANGE_FORMS_H
#define SYMDYN_LAGRANGE_FORMS_H

#include "expr/ptrmap.h"
#include "lower/lower.h"
#include "lagrange/model_internal.h"

#include <string.h>

/* "simplify": per-entry bound of the normal form of M, C, G, D, V, tau, T,
 * U, L.  An entry whose expansion needs more terms stays a DAG; so does one
 * whose normal form, although within the bound, is a larger DAG than what
 * it replaces (more than SIMPLIFY_SLACK_PCT percent larger): on a 7-joint
 * arm expanded entries are bigger than the shared Jacobian products, on
 * the lecture examples they are smaller.  Measured on the Panda, a bound of
 * 2000 costs ~0.7 s for no gain over 500. */
#define ENTRY_BOUND 500

/* n zeroed expression pointers (at least one) from the context; NULL on
 * out of memory.  sd__exprs_free takes the same n. */
static inline sd_expr **sd__exprs_new(sd_ctx *ctx, size_t n)
{
    sd_expr **v;
    if (n == 0) n = 1;
    v = sd_ctx_alloc(ctx, n * sizeof(sd_expr *));
    if (v) memset(v, 0, n * sizeof(sd_expr *));
    return v;
}

static inline void sd__exprs_free(sd_ctx *ctx, sd_expr **v, size_t n)
{
    if (v) sd_ctx_dealloc(ctx, v, (n ? n : 1) * sizeof(sd_expr *));
}

/* Each sd__choose_* counts with coords (sd__coords of src/lower), so that a
 * form is charged what the header spends on its angle offsets, and the
 * generator later builds only the cheaper order of the forms kept.  Each sd__choose_* with an nf (NULL: not wanted) leaves there the
 * quantity's normal form where one was computed whole, else nf[0] NULL:
 * the quantities made of it take their normal form from it (proxy). */

/* The recursive forms of composite.c that sd__choose_mass builds and
 * sd__choose_coriolis takes (rc: SD__REC_LEN(n) entries): M and C, plane 0
 * then plane 1 (2 n x n each), of the model (who 0) and of its regrouped
 * line frames (who 1); C only where it is a candidate (from 4 joints,
 * forms.c). */
#define SD__REC_LEN(n) (8 * (n) * (n))
#define SD__REC_M(rc, n, who) ((rc) + (size_t)(who) * 4 * (n) * (n))
#define SD__REC_C(rc, n, who) (SD__REC_M(rc, n, who) + 2 * (n) * (n))

/* M (in d->M on entry: the Jacobian form) as the cheapest of its forms,
 * lf: m on frames along its axes or NULL; *alt: the runner-up form where
 * its Christoffel C may still win (n x n), else NULL; nf n x n; rc: see
 * SD__REC_LEN, filled where the recursion applies. */
sd_status sd__choose_mass(sd_model *m, sd_model *lf, sd_dynamics *d, int simplify, int ne, int rec,
                          sd_expr **alt, sd_expr **nf, sd_expr **rc, const sd__coords *coords);
/* d->C and d->V (= C qd) from the cheapest form of C; altM and rc from
 * sd__choose_mass; half the expression 1/2. */
sd_status sd__choose_coriolis(sd_model *m, sd_model *lf, sd_dynamics *d, int simplify, int ne,
                              int rec, sd_expr *half, sd_expr *const *altM, sd_expr **nf,
                              sd_expr *const *rc, const sd__coords *coords);
/* The proxy of sd__choose_normal, made only where it is tried (building
 * it multiplies whole normal forms out: on a 5-link chain more than its
 * normal form saves where it is not tried): count entries into out, 0 if
 * there is none (some part has no whole normal form) or on error. */
typedef int (*sd__proxy_fn)(void *arg, sd_expr **out);
/* v[0..count) replaced by its normal form where that is cheaper; proxy
 * (or NULL) with arg: makes the same quantity of whole normal forms, whose
 * normal form is the cheaper to compute; terms: how many terms that normal
 * form has (sd__normal_terms of its parts), or 0 where not known. */
sd_status sd__choose_normal(sd_ctx *ctx, sd_expr **v, size_t count, sd__proxy_fn proxy, void *arg, size_t terms,
                            sd_expr **nf, const sd__coords *coords);
/* The terms of the normal forms e[0..count) together. */
size_t sd__normal_terms(size_t count, sd_expr *const *e);
/* d->G (dU/dq on entry) as the cheapest of its forms. */
sd_status sd__choose_gravity(sd_model *m, sd_model *lf, sd_dynamics *d, int simplify, int ne, sd_expr **nf,
                             const sd__coords *coords);
/* tau[0..n): the Newton-Euler tau of m, or of lf where that is cheaper. */
sd_status sd__choose_tau(sd_model *m, sd_model *lf, size_t n, sd_expr **tau, const sd__coords *coords);

#endif
