/* Shared helpers of the io unit tests: checks that count failures instead of
 * aborting (so one run reports every broken property), and a scratch folder. */
#ifndef MPS_IO_TEST_H
#define MPS_IO_TEST_H

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io.h"

static int io_failures;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (!(cond)) {                                                       \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
            io_failures++;                                                   \
        }                                                                    \
    } while (0)

/* A status check that prints the error record when it fails. */
#define CHECK_ST(expr, want, err)                                                   \
    do {                                                                            \
        mps_status got_ = (expr);                                                   \
        if (got_ != (want)) {                                                       \
            fprintf(stderr, "%s:%d: %s returned %d, expected %d (%s)\n", __FILE__, __LINE__, \
                    #expr, (int)got_, (int)(want), (err)->msg);                     \
            io_failures++;                                                          \
        }                                                                           \
    } while (0)

#define CHECK_MSG(err, fragment)                                                       \
    do {                                                                               \
        if (!strstr((err)->msg, (fragment))) {                                         \
            fprintf(stderr, "%s:%d: message '%s' lacks '%s'\n", __FILE__, __LINE__, (err)->msg, \
                    (fragment));                                                        \
            io_failures++;                                                             \
        }                                                                              \
    } while (0)

/* A fresh folder under $TMPDIR (or /tmp); the tests leave it for inspection
 * only when they fail. */
static inline char *io_tmpdir(const char *tag)
{
    const char *base = getenv("TMPDIR");
    static char dir[4096];
    snprintf(dir, sizeof dir, "%s/mpsfsi_%s_XXXXXX", base && *base ? base : "/tmp", tag);
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        exit(2);
    }
    return dir;
}

/* Number of entries of dir whose name contains fragment. */
static inline int io_count_entries(const char *dir, const char *fragment)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    int n = 0;
    for (struct dirent *de; (de = readdir(d));)
        if (strstr(de->d_name, fragment))
            n++;
    closedir(d);
    return n;
}

static inline int io_rm_rf(const char *dir)
{
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

static inline int io_finish(const char *name, const char *dir)
{
    if (io_failures) {
        fprintf(stderr, "%s: %d check(s) failed (files kept in %s)\n", name, io_failures, dir);
        return 1;
    }
    io_rm_rf(dir);
    printf("%s: all checks passed\n", name);
    return 0;
}

#endif
