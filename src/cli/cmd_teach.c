/* cmd_teach.c -- `symdyn verify MODEL HAND` (the library does the work,
 * src/teach/; this reads the file and maps the outcome to exit codes). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd_teach.h"

/* Hand files are short; the reader refuses more than 1 MiB anyway. */
#define HAND_FILE_MAX ((size_t)2 << 20)

static char *read_all(FILE *f, size_t *len)
{
    size_t cap = 1 << 14, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
        if (n == cap) {
            char *nb;
            if (cap >= HAND_FILE_MAX) break; /* the reader reports the size */
            nb = realloc(buf, 2 * cap);
            if (!nb) {
                free(buf);
                return NULL;
            }
            buf = nb;
            cap *= 2;
        }
    }
    if (buf && ferror(f)) {
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

int sd_cli_verify(sd_dynamics *d, const char *hand_path, sd_buf *out)
{
    FILE *f = strcmp(hand_path, "-") == 0 ? stdin : fopen(hand_path, "rb");
    sd_verify_opts vo;
    sd_verify_summary sum;
    sd_status st;
    size_t len = 0;
    char *text;
    if (!f) {
        fprintf(stderr, "symdyn: error: %s: %s\n", hand_path, strerror(errno));
        return 1;
    }
    text = read_all(f, &len);
    if (f != stdin) fclose(f);
    if (!text) {
        fprintf(stderr, "symdyn: error: %s: cannot read the file\n", hand_path);
        return 1;
    }
    memset(&vo, 0, sizeof vo);
    vo.path = strcmp(hand_path, "-") == 0 ? "<stdin>" : hand_path;
    st = sd_verify(d, text, len, &vo, out, &sum);
    free(text);
    /* input errors carry "HAND:line:col: error: " (a syntax error, or 1/0,
     * log 0, an overflowing number in HAND) */
    if (st != SD_OK && strncmp(sd_ctx_errmsg(d->ctx), vo.path, strlen(vo.path)) == 0 &&
        sd_ctx_errmsg(d->ctx)[strlen(vo.path)] == ':') {
        fprintf(stderr, "%s\n", sd_ctx_errmsg(d->ctx));
        return 1;
    }
    if (st != SD_OK) return -1;
    return sum.wrong ? 1 : 0;
}
