/* Benchmark: neighbour-list build time on a square lattice (fluid at rest),
 * re = 3.1 d0 (the fluid's default support), for several particle counts.
 * Prints particles, pairs, milliseconds per build and builds per second. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "mpsfsi/neighbours.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    int sizes[] = {5000, 20000, 80000};
    int nsizes = argc > 1 ? atoi(argv[1]) : 3;
    for (int s = 0; s < nsizes && s < 3; s++) {
        int side = 1;
        while (side * side < sizes[s])
            side++;
        size_t n = (size_t)side * (size_t)side;
        double d0 = 0.005, *pos = malloc(2 * n * sizeof *pos);
        for (size_t i = 0; i < n; i++) {
            pos[2 * i] = d0 * (double)(i % (size_t)side);
            pos[2 * i + 1] = d0 * (double)(i / (size_t)side);
        }
        mps_nlist nl = {0};
        mps_err e = {0};
        int reps = (int)(2e6 / (double)n) + 3;
        mps_nlist_build(&nl, pos, n, NULL, 3.1 * d0, &e);
        double t0 = now();
        for (int r = 0; r < reps; r++)
            mps_nlist_build(&nl, pos, n, NULL, 3.1 * d0, &e);
        double ms = 1e3 * (now() - t0) / reps;
        printf("neighbours: n = %zu, pairs = %d, %.3f ms per build, %.0f particle-builds/s\n", n, nl.start[n], ms,
               (double)n / (ms * 1e-3));
        mps_nlist_free(&nl);
        free(pos);
    }
    return 0;
}
