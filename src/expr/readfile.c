/*
 * src/expr/readfile.c -- sd__read_file (readfile.h).
 */
#include "expr/readfile.h"

#include "expr/diag.h"

#include <stdio.h>
#include <errno.h>
#include <string.h>

/* NULL with *why SD_EIO, SD_EINVAL (over max) or SD_ENOMEM. */
static char *read_stream(sd_ctx *ctx, FILE *f, size_t max, size_t *len, sd_status *why)
{
    char *buf = NULL, *exact = NULL;
    size_t cap = 0, n = 0;
    *why = SD_EIO;
    for (;;) {
        size_t got;
        if (n == cap) {
            size_t ncap = cap ? cap * 2 : 4096;
            char *nb;
            if (cap >= max) {
                /* full: exactly max bytes is fine, one more is not */
                char extra;
                if (fread(&extra, 1, 1, f) == 1) *why = SD_EINVAL;
                break;
            }
            if (ncap > max) ncap = max;
            nb = sd_ctx_realloc(ctx, buf, cap, ncap);
            if (!nb) {
                *why = SD_ENOMEM;
                break;
            }
            buf = nb, cap = ncap;
        }
        got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    if (*why == SD_EIO && !ferror(f)) *why = SD_OK;
    if (*why == SD_OK) {
        exact = sd_ctx_alloc(ctx, n + 1);
        if (exact) {
            if (n) memcpy(exact, buf, n);
            exact[n] = '\0';
            *len = n;
        } else {
            *why = SD_ENOMEM;
        }
    }
    sd_ctx_dealloc(ctx, buf, cap);
    return exact;
}

char *sd__read_file(sd_ctx *ctx, const char *path, size_t max, size_t *len)
{
    int is_stdin = strcmp(path, "-") == 0, errnum;
    FILE *f;
    sd_status why = SD_EIO;
    char *text;
    errno = 0;
    f = is_stdin ? stdin : fopen(path, "rb");
    text = f ? read_stream(ctx, f, max, len, &why) : NULL;
    errnum = errno; /* why fopen or fread failed (EISDIR for a directory) */
    if (f && !is_stdin) fclose(f);
    if (text) return text;
    /* out of memory is the context's error already (its message is fixed:
     * formatting might need memory) */
    if (why == SD_ENOMEM) {
        if (sd_ctx_status(ctx) == SD_OK) sd_ctx_error(ctx, SD_ENOMEM, NULL);
    } else if (why == SD_EINVAL) {
        sd__error_at_path(ctx, SD_EINVAL, path, 1, 1, "file larger than %zu bytes", max);
    } else {
        sd__error_at_path(ctx, SD_EIO, path, 1, 1, "cannot read the file: %s",
                          errnum ? strerror(errnum) : "read error");
    }
    return NULL;
}
