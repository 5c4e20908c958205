/* The core unit tests' check: report a failed condition and count it; main returns 1 if any. */
#ifndef UNIT_CHECK_H
#define UNIT_CHECK_H

#include <stdio.h>

static int fails = 0;
#define CHECK(cond, ...)                  \
    do {                                  \
        if (!(cond)) {                    \
            fprintf(stderr, __VA_ARGS__); \
            fputc('\n', stderr);          \
            fails++;                      \
        }                                 \
    } while (0)

#endif
