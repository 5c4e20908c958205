/* Minimal assertion helpers for the unit tests (core, integrators): CHECK reports a failed
 * condition with its file and line and counts it; main returns 1 if check_failures > 0. */
#ifndef UNIT_CHECK_H
#define UNIT_CHECK_H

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
