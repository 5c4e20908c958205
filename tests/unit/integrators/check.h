/* Minimal assertion helpers for the integrator unit tests. */
#ifndef INTEG_CHECK_H
#define INTEG_CHECK_H

#include <stdio.h>

static int check_failures = 0;

#define CHECK(cond, ...)                                             \
    do {                                                             \
        if (!(cond)) {                                               \
            ++check_failures;                                        \
            fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__);     \
            fprintf(stderr, __VA_ARGS__);                            \
            fputc('\n', stderr);                                     \
        }                                                            \
    } while (0)

#define NOTE(...)                     \
    do {                              \
        fprintf(stdout, __VA_ARGS__); \
        fputc('\n', stdout);          \
    } while (0)

#endif
