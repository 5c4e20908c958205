/* Minimal assertions for the cfg/loader unit tests: count failures, report each with its line. */
#ifndef CFG_TEST_CHECK_H
#define CFG_TEST_CHECK_H
#include <stdio.h>
#include <string.h>

static int check_failures;

#define CHECK(cond)                                                                          \
    do {                                                                                     \
        if (!(cond)) {                                                                       \
            check_failures++;                                                                \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);         \
        }                                                                                    \
    } while (0)

/* The message must contain the fragment: what the user reads is the behaviour under test. */
#define CHECK_HAS(text, frag)                                                                \
    do {                                                                                     \
        const char *t_ = (text), *f_ = (frag);                                               \
        if (!t_ || !strstr(t_, f_)) {                                                        \
            check_failures++;                                                                \
            fprintf(stderr, "%s:%d: expected \"%s\" in:\n  %s\n", __FILE__, __LINE__, f_,    \
                    t_ ? t_ : "(null)");                                                     \
        }                                                                                    \
    } while (0)

#define CHECK_LACKS(text, frag)                                                              \
    do {                                                                                     \
        const char *t_ = (text), *f_ = (frag);                                               \
        if (t_ && strstr(t_, f_)) {                                                          \
            check_failures++;                                                                \
            fprintf(stderr, "%s:%d: did not expect \"%s\" in:\n  %s\n", __FILE__, __LINE__,  \
                    f_, t_);                                                                 \
        }                                                                                    \
    } while (0)

#define CHECK_REAL(a, b, tol)                                                                \
    do {                                                                                     \
        double a_ = (a), b_ = (b);                                                           \
        if (!(a_ - b_ <= (tol) && b_ - a_ <= (tol))) {                                       \
            check_failures++;                                                                \
            fprintf(stderr, "%s:%d: %s = %.17g, expected %.17g\n", __FILE__, __LINE__, #a,   \
                    a_, b_);                                                                 \
        }                                                                                    \
    } while (0)

#define CHECK_DONE()                                                                         \
    (check_failures ? (fprintf(stderr, "%d check(s) failed\n", check_failures), 1) : 0)

#endif
