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
#include <string.h>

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
