/*
 * src/import/load.c -- sd_model_load, the front door of the readers: it
 * chooses the reader by file name.  It lives in the import layer because it
 * calls every reader (the .sdm reader below it in lagrange, the URDF one
 * here), and apart from model_file.c so that a program using only
 * sd_model_read does not pull in the URDF importer.
 */
#include "symdyn/model.h"

#include <string.h>

static int ends_with_urdf(const char *p)
{
    size_t n = strlen(p), i;
    const char *ext = ".urdf";
    if (n < 5) return 0;
    for (i = 0; i < 5; i++) {
        char c = p[n - 5 + i];
        if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
        if (c != ext[i]) return 0;
    }
    return 1;
}

sd_model *sd_model_load(sd_ctx *ctx, const char *path)
{
    if (!ctx) return NULL;
    if (!path) {
        sd_ctx_error(ctx, SD_EINVAL, "no file name");
        return NULL;
    }
    if (ends_with_urdf(path)) return sd_model_read_urdf(ctx, path, NULL, 0);
    return sd_model_read(ctx, path, NULL, 0);
}
