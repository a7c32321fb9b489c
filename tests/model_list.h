/* tests/model_list.h -- every example and robot model (.sdm and .urdf under
 * examples/, examples/lecture, firmware, control and robots), sorted so
 * that tests drawing random numbers per model are reproducible whatever
 * order the file system lists them in.  For test_linearize.c and
 * test_derivatives.c. */
#ifndef SYMDYN_TEST_MODEL_LIST_H
#define SYMDYN_TEST_MODEL_LIST_H

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "symdyn/symdyn.h"

#define MODEL_LIST_MAX 128

static int model_list_cmp(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Fills names (malloc'ed strings, free each) and returns how many. */
static size_t model_list(char *names[MODEL_LIST_MAX])
{
    static const char *const dirs[] = {"examples", "examples/lecture", "examples/firmware",
                                       "examples/control", "examples/robots"};
    size_t k, nn = 0;
    for (k = 0; k < sizeof dirs / sizeof dirs[0]; k++) {
        DIR *dp = opendir(dirs[k]);
        struct dirent *de;
        while (dp && (de = readdir(dp)) != NULL && nn < MODEL_LIST_MAX) {
            size_t len = strlen(de->d_name);
            if ((len > 4 && strcmp(de->d_name + len - 4, ".sdm") == 0) ||
                (len > 5 && strcmp(de->d_name + len - 5, ".urdf") == 0)) {
                names[nn] = malloc(strlen(dirs[k]) + len + 2);
                if (names[nn])
                    sprintf(names[nn++], "%s/%s", dirs[k], de->d_name);
            }
        }
        if (dp)
            closedir(dp);
    }
    qsort(names, nn, sizeof *names, model_list_cmp);
    return nn;
}

/* fn(name, m, arg) for every model of the list that loads, each in a
 * fresh context; returns how many loaded (one that does not is the
 * caller's to count: some tests skip models). */
typedef void model_list_fn(const char *name, sd_model *m, void *arg);
static inline size_t model_list_each(model_list_fn *fn, void *arg)
{
    char *names[MODEL_LIST_MAX];
    size_t nm = model_list(names), k, loaded = 0;
    for (k = 0; k < nm; k++) {
        sd_ctx *ctx = sd_ctx_new(NULL, NULL);
        sd_model *m = ctx ? sd_model_load(ctx, names[k]) : NULL;
        if (m) fn(names[k], m, arg), loaded++;
        sd_model_free(m);
        sd_ctx_free(ctx);
        free(names[k]);
    }
    return loaded;
}

#endif
