/* tests/test.h -- a tiny assertion header shared by the test executables.
 *
 *   TEST(name) { ... CHECK(cond); CHECK_EQ_INT(a, b); CHECK_NEAR(a, b, tol); ... }
 *   int main(void) { RUN(name); ...; return TEST_REPORT(); }
 *
 * A failed check prints file:line and the expression, counts a failure and
 * goes on; TEST_REPORT prints "N passed, N failed" and returns nonzero on any
 * failure.  Checks count, so a test with no CHECK is visible as 0 checks. */
#ifndef SYMDYN_TEST_H
#define SYMDYN_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_rng.h"

/* The whole file, NUL-terminated (*len, when not NULL, without the NUL), or
 * NULL.  Reads in chunks, so pipes and special files work too.  free() it. */
static inline char *test_read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    size_t cap = 1 << 14, n = 0;
    char *buf;
    if (!f) return NULL;
    buf = malloc(cap + 1);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap) break;
        {
            char *grown = realloc(buf, 2 * cap + 1);
            if (!grown) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = grown;
            cap *= 2;
        }
    }
    fclose(f);
    if (!buf) return NULL;
    buf[n] = 0;
    if (len) *len = n;
    return buf;
}

#if defined(_POSIX_C_SOURCE) && _POSIX_C_SOURCE >= 200112L
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
/* (POSIX: for tests that define _POSIX_C_SOURCE.)  Removes path
 * and, for a folder, everything in it: a test's scratch folder goes with
 * all it wrote, not only when it is empty (rmdir), and without a shell
 * (`rm -rf` in system() breaks on a quote in $TMPDIR).  Symbolic links are
 * removed, never followed.  0 when nothing is left. */
static inline int test_rmtree(const char *path)
{
    struct stat st;
    DIR *d;
    struct dirent *e;
    int rc = 0;
    if (lstat(path, &st) != 0) return -1;
    if (!S_ISDIR(st.st_mode)) return unlink(path);
    if (!(d = opendir(path))) return -1;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(path) + strlen(e->d_name) + 2;
        char *child;
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
        if (!(child = malloc(len))) {
            rc = -1;
            continue;
        }
        snprintf(child, len, "%s/%s", path, e->d_name);
        if (test_rmtree(child) != 0) rc = -1;
        free(child);
    }
    closedir(d);
    return rmdir(path) != 0 ? -1 : rc;
}
#endif

static int test_checks, test_failures, test_passed_tests, test_failed_tests;

#define TEST(name) static void name(void)

#define CHECK(cond)                                                                   \
    do {                                                                              \
        test_checks++;                                                                \
        if (!(cond)) {                                                                \
            test_failures++;                                                          \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);  \
        }                                                                             \
    } while (0)

#define CHECK_MSG(cond, ...)                                                          \
    do {                                                                              \
        test_checks++;                                                                \
        if (!(cond)) {                                                                \
            test_failures++;                                                          \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                             \
            fputc('\n', stderr);                                                      \
        }                                                                             \
    } while (0)

#define CHECK_EQ_INT(a, b)                                                            \
    do {                                                                              \
        long long test_a_ = (long long)(a), test_b_ = (long long)(b);                 \
        CHECK_MSG(test_a_ == test_b_, "%lld != %lld", test_a_, test_b_);              \
    } while (0)

#define CHECK_STR(a, b)                                                               \
    do {                                                                              \
        const char *test_a_ = (a), *test_b_ = (b);                                    \
        CHECK_MSG(test_a_ && test_b_ && strcmp(test_a_, test_b_) == 0,                \
                  "\"%s\" != \"%s\"", test_a_ ? test_a_ : "(null)",                   \
                  test_b_ ? test_b_ : "(null)");                                      \
    } while (0)

/* |a - b| <= tol * max(1, |a|, |b|): relative for large values, absolute near 0 */
#define CHECK_NEAR(a, b, tol)                                                         \
    do {                                                                              \
        double test_a_ = (a), test_b_ = (b), test_s_ = 1.0;                           \
        if (fabs(test_a_) > test_s_) test_s_ = fabs(test_a_);                         \
        if (fabs(test_b_) > test_s_) test_s_ = fabs(test_b_);                         \
        CHECK_MSG(fabs(test_a_ - test_b_) <= (tol) * test_s_, "%.17g vs %.17g",       \
                  test_a_, test_b_);                                                  \
    } while (0)

#define RUN(name)                                                                     \
    do {                                                                              \
        int test_before_ = test_failures;                                             \
        name();                                                                       \
        if (test_failures == test_before_) test_passed_tests++;                       \
        else { test_failed_tests++; fprintf(stderr, "FAILED: %s\n", #name); }        \
    } while (0)

#define TEST_REPORT()                                                                 \
    (printf("%d checks; %d passed, %d failed\n", test_checks, test_passed_tests,      \
            test_failed_tests),                                                       \
     (test_failed_tests != 0 || test_checks == 0) ? 1 : 0)

#endif
