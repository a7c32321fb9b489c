/*
 * src/lagrange/model_build.h -- what a model reader needs beyond the public
 * builders of symdyn/model.h: the narrow internal interface of lagrange for
 * the readers (model_file.c here, src/import above).  It does not expose the
 * layout of sd_model (that is model_internal.h, for src/lagrange only).
 */
#ifndef SYMDYN_LAGRANGE_MODEL_BUILD_H
#define SYMDYN_LAGRANGE_MODEL_BUILD_H

#include <stddef.h>

#include "symdyn/model.h"

/* Replaces the model's name (the reader's `model NAME` statement). */
sd_status sd__model_set_name(sd_model *m, const char *name, size_t len);
/* Rewrites warnings from index `from` on as "<prefix><warning>". */
void sd__model_prefix_warnings(sd_model *m, size_t from, const char *prefix);
/* 1 if name[0..len) is a valid, non-reserved symbol name. */
int sd__model_valid_name(const char *name, size_t len);

#endif
