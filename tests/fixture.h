/* tests/fixture.h -- what the test executables share beyond the assertions
 * of test.h: the planar two-link arm as model text, a derived-model fixture,
 * the list of the lecture examples (read from examples/lecture/examples.txt,
 * the one place they are listed) and a locale switch that builds the
 * locale with localedef where it is not installed.  Tests run from the
 * source root (ctest does). */
#ifndef SYMDYN_TEST_FIXTURE_H
#define SYMDYN_TEST_FIXTURE_H

#include <locale.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "symdyn/symdyn.h"
#include "test.h"

/* The lecture's planar two-link arm (examples/lecture/planar2.sdm) as text,
 * so that a test needs no file. */
static inline const char *test_planar2_src(void)
{
    return "model planar2\n"
           "coord theta1 theta2 revolute\n"
           "param m1 m2 a1 a2 g\n"
           "gravity 0, -g, 0\n"
           "frame link1 parent world : rotz(theta1) transx(a1)\n"
           "frame link2 parent link1 : rotz(theta2) transx(a2)\n"
           "body mass1 frame link1 mass m1\n"
           "body mass2 frame link2 mass m2\n";
}

/* A context with a model read from text and its dynamics (simplified;
 * compact forms if asked), and a buffer for emitters. */
typedef struct test_fixture {
    sd_ctx *ctx;
    sd_model *m;
    sd_dynamics *d;
    sd_buf b;
} test_fixture;

/* 1 when derived; otherwise 0 with the error printed.  src is URDF when it
 * starts with '<'; max_nodes is the node budget (0: the default). */
static inline int test_fixture_open_budget(test_fixture *f, const char *name, const char *src,
                                           int compact, size_t max_nodes)
{
    sd_derive_opts o;
    memset(&o, 0, sizeof o);
    o.compact = compact;
    memset(f, 0, sizeof *f);
    f->ctx = sd_ctx_new(NULL, NULL);
    if (!f->ctx) return 0;
    if (max_nodes) sd_ctx_set_node_budget(f->ctx, max_nodes);
    sd_buf_init(&f->b, f->ctx);
    f->m = src[0] == '<' ? sd_model_read_urdf(f->ctx, name, src, strlen(src))
                         : sd_model_read(f->ctx, name, src, strlen(src));
    f->d = f->m ? sd_model_derive(f->m, &o) : NULL;
    if (!f->d) fprintf(stderr, "model: %s\n", sd_ctx_errmsg(f->ctx));
    return f->d != NULL;
}

static inline int test_fixture_open(test_fixture *f, const char *name, const char *src, int compact)
{
    return test_fixture_open_budget(f, name, src, compact, 0);
}

static inline void test_fixture_close(test_fixture *f)
{
    sd_buf_free(&f->b);
    sd_dynamics_free(f->d);
    sd_model_free(f->m);
    sd_ctx_free(f->ctx);
}

/* The lecture examples in the order of examples/lecture/examples.txt, as
 * paths "examples/lecture/NAME.sdm"; returns how many (at most max). */
#define TEST_MAX_EXAMPLES 64
static inline size_t test_lecture_examples(char paths[][256], size_t max)
{
    FILE *f = fopen("examples/lecture/examples.txt", "r");
    char line[256];
    size_t n = 0;
    if (!f) return 0;
    while (n < max && fgets(line, sizeof line, f)) {
        size_t len = strcspn(line, "\r\n");
        line[len] = '\0';
        if (len == 0 || line[0] == '#' || len > 200) continue;
        snprintf(paths[n++], 256, "examples/lecture/%.200s.sdm", line);
    }
    fclose(f);
    return n;
}

/* check(path) for each lecture example, of which there are at least 8. */
static inline void test_each_lecture_example(void (*check)(const char *path))
{
    char paths[TEST_MAX_EXAMPLES][256];
    size_t n = test_lecture_examples(paths, TEST_MAX_EXAMPLES), i;
    CHECK(n >= 8);
    for (i = 0; i < n; i++) check(paths[i]);
}

#if defined(_POSIX_C_SOURCE) && _POSIX_C_SOURCE >= 200112L
/* (setenv is POSIX: for tests that define _POSIX_C_SOURCE.)
 * Sets LC_NUMERIC to the first of names that is installed and whose
 * decimal point printf("%.1f", 1.5) shows as not "1.5" (that is what the
 * tests need); if none is, compiles `source` (a glibc locale name such as
 * "de_DE") with localedef into dir and tries again.  1 when set. */
static inline int test_set_numeric_locale(const char *dir, const char *const *names, size_t nnames,
                                          const char *source)
{
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < nnames; i++) {
            if (setlocale(LC_NUMERIC, names[i])) {
                char buf[16];
                snprintf(buf, sizeof buf, "%.1f", 1.5);
                if (strcmp(buf, "1.5") != 0) return 1;
                setlocale(LC_NUMERIC, "C");
            }
        }
        if (pass == 0) {
            char cmd[600];
            snprintf(cmd, sizeof cmd, "localedef -i %s -f UTF-8 '%s/%s.UTF-8' >/dev/null 2>&1",
                     source, dir, source);
            if (system(cmd) != 0) return 0;
            setenv("LOCPATH", dir, 1);
        }
    }
    return 0;
}

/* A numeric locale for the length of one test: a scratch folder for
 * localedef, the locale set as by test_set_numeric_locale (1 when set);
 * test_locale_end goes back to "C" and removes the folder. */
typedef struct test_locale {
    char dir[32];
    int made;
} test_locale;

static inline int test_locale_begin(test_locale *l, const char *const *names, size_t nnames,
                                    const char *source)
{
    snprintf(l->dir, sizeof l->dir, "/tmp/symdyn_locale_XXXXXX");
    l->made = mkdtemp(l->dir) != NULL;
    CHECK_MSG(l->made, "mkdtemp failed");
    return l->made && test_set_numeric_locale(l->dir, names, nnames, source);
}

static inline void test_locale_end(test_locale *l)
{
    setlocale(LC_NUMERIC, "C");
    if (!l->made) return;
    CHECK_MSG(test_rmtree(l->dir) == 0, "cannot remove %s", l->dir);
}
#endif

#endif
