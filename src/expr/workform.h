/*
 * src/expr/workform.h -- the normal and compact forms bounded by work, and
 * bounded normal forms of many entries at once, for the layers above the
 * core (the derivation, its compact forms, the self-check).
 */
#ifndef SYMDYN_EXPR_WORKFORM_H
#define SYMDYN_EXPR_WORKFORM_H

#include <stddef.h>

#include "symdyn/expr.h"

/* Work-bounded forms of sd_expr_normal_bounded and sd_expr_compact
 * (normal.c, compact.c).  *work is a budget shared by any number of calls: the
 * polynomials made and the term insertions of their arithmetic, which
 * their time and memory are proportional to (about a microsecond each);
 * each call subtracts what it used.  work NULL: no bound.  When the budget
 * is spent they give e back unchanged, with no error, so that the callers
 * print or compare the unsimplified form instead.  max_terms as in
 * sd_expr_normal_bounded (0: none). */
sd_expr *sd__normal_work(sd_ctx *ctx, sd_expr *e, size_t max_terms, size_t *work);
/* sd_expr_normal_bounded of each of in[0..count) into out, sharing the
 * work on common subexpressions (normal.c); SD_OK or the error. */
sd_status sd__normal_bounded_n(sd_ctx *ctx, size_t count, sd_expr *const *in, sd_expr **out,
                               size_t max_terms);
/* 1 if a symbol occurs in e: the mask every node carries from its
 * construction (node.c), so no walk; the lowering asks it of every factor. */
int sd__expr_has_symbol(const sd_expr *e);
/* 1 if e is a (bounded) normal form that was computed whole: an entry of
 * sd__normal_bounded_n that gave up at its bound is not. */
int sd__is_normal(const sd_expr *e);
/* 0 where the tests ask for every normal form computed on its own, in
 * full (test_normal_share): then forms.c takes none from another. */
int sd__normal_shared(const sd_ctx *ctx);
sd_expr *sd__compact_work(sd_ctx *ctx, sd_expr *e, size_t nstate, sd_expr *const *state,
                          size_t max_terms, size_t *work);

/* trig_form.c: the sum e with every group k_0 X + k_1 X cos(A)^2 + ... that
 * has fewer terms in sin(A)^2 rewritten that way (1 - cos^2 -> sin^2), so
 * that printed and generated code does not cancel digits near the angles
 * where sin(A) = 0; anything but a sum is returned as it is.  NULL on error.
 * The _vec form rewrites v[0..n) in place.  In expr because the compact
 * printing form makes the same choice inside its factored sums. */
sd_expr *sd__trig_sound(sd_ctx *ctx, sd_expr *e);
sd_status sd__trig_sound_vec(sd_ctx *ctx, sd_expr **v, size_t n);
/* The same with the sum's constant term in the groups (1 - cos^2 -> sin^2):
 * for a factored sum that prints behind its coefficient.  The derived forms
 * keep sd__trig_sound, whose choices the generated code depends on. */
sd_expr *sd__trig_sound_const(sd_ctx *ctx, sd_expr *e);

#endif
