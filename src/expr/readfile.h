/*
 * src/expr/readfile.h -- the library's one file reader (readfile.c), shared
 * by every reader of model files (.sdm, URDF), so that each honours "-" as
 * standard input, caps the size and words its errors the same way.
 */
#ifndef SYMDYN_EXPR_READFILE_H
#define SYMDYN_EXPR_READFILE_H

#include <stddef.h>

#include "symdyn/expr.h"

/* The whole of path ("-": standard input) as an exact-size, NUL-terminated
 * block of context memory of *len + 1 bytes (free it with sd_ctx_dealloc).
 * At most max bytes: exactly max is fine, one more is SD_EINVAL.  On failure
 * NULL, and the context's error is set, positioned at 1:1 of path:
 * SD_EIO (cannot open or read), SD_EINVAL (larger than max) or SD_ENOMEM. */
char *sd__read_file(sd_ctx *ctx, const char *path, size_t max, size_t *len);

#endif
