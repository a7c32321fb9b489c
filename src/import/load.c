/*
 * src/import/load.c -- sd_model_load, the front door of the readers: it
 * chooses the reader by file name (.urdf) or, for any other name, by the
 * file's first character.  It lives in the import layer because it calls
 * every reader (the .sdm reader below it in lagrange, the URDF one here),
 * and apart from model_file.c so that a program using only sd_model_read
 * does not pull in the URDF importer.
 */
#include "symdyn/model.h"

#include <stdio.h>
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

/* 1 if the file starts (after an optional UTF-8 byte order mark and white
 * space) with '<': XML, hence URDF -- a model file cannot start with '<'.
 * URDF files are often named .xml (or have no extension at all), so the
 * name alone would send them to the model reader.  An unreadable file is
 * left to the model reader, which reports why. */
static int file_looks_like_xml(const char *path)
{
    unsigned char head[512];
    size_t n, i = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    n = fread(head, 1, sizeof head, f);
    fclose(f);
    if (n >= 3 && head[0] == 0xEF && head[1] == 0xBB && head[2] == 0xBF) i = 3;
    while (i < n && (head[i] == ' ' || head[i] == '\t' || head[i] == '\r' || head[i] == '\n')) i++;
    return i < n && head[i] == '<';
}

sd_model *sd_model_load(sd_ctx *ctx, const char *path)
{
    if (!ctx) return NULL;
    if (!path) {
        sd_ctx_error(ctx, SD_EINVAL, "no file name");
        return NULL;
    }
    if (ends_with_urdf(path) || (strcmp(path, "-") != 0 && file_looks_like_xml(path)))
        return sd_model_read_urdf(ctx, path, NULL, 0);
    return sd_model_read(ctx, path, NULL, 0);
}
