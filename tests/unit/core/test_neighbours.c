/* Neighbour search against brute force (fixed and per-particle radii), list
 * symmetry and sorting, identical results with 1 and 2 OpenMP threads, and
 * cell ordering being a permutation. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "mpsfsi/neighbours.h"

#include "check.h"

static double rnd(unsigned *s)
{
    *s = *s * 1103515245u + 12345u;
    return (double)((*s >> 8) & 0xffffff) / (double)0x1000000;
}

static void brute(const double *pos, size_t n, const double *rad, double rg, size_t i, int *mark)
{
    for (size_t j = 0; j < n; j++) {
        double dx = pos[2 * j] - pos[2 * i], dy = pos[2 * j + 1] - pos[2 * i + 1];
        double r = rad ? fmax(rad[i], rad[j]) : rg;
        mark[j] = j != i && dx * dx + dy * dy < r * r;
    }
}

static void compare(const mps_nlist *nl, const double *pos, size_t n, const double *rad, double rg)
{
    int *mark = calloc(n, sizeof *mark);
    for (size_t i = 0; i < n; i++) {
        brute(pos, n, rad, rg, i, mark);
        size_t cnt = 0;
        for (size_t j = 0; j < n; j++)
            cnt += (size_t)mark[j];
        CHECK((size_t)(nl->start[i + 1] - nl->start[i]) == cnt, "particle %zu: %d neighbours, brute force %zu", i,
              nl->start[i + 1] - nl->start[i], cnt);
        for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
            CHECK(mark[nl->idx[k]], "particle %zu: %d listed but not within radius", i, nl->idx[k]);
            CHECK(k == nl->start[i] || nl->idx[k - 1] < nl->idx[k], "particle %zu: list not sorted", i);
        }
    }
    free(mark);
}

int main(void)
{
    const size_t n = 6000; /* above the serial threshold (4096), so 2 threads really run */
    double *pos = malloc(2 * n * sizeof *pos), *rad = malloc(n * sizeof *rad);
    unsigned seed = 7;
    for (size_t i = 0; i < n; i++) {
        pos[2 * i] = rnd(&seed);
        pos[2 * i + 1] = 0.5 * rnd(&seed);
        rad[i] = 0.02 + 0.02 * rnd(&seed); /* two resolutions' worth of radii */
    }
    pos[0] = 50.0; /* a far-away particle must not blow up the grid */
    mps_nlist a = {0}, b = {0};
    mps_err e = {0};
    CHECK(mps_nlist_build(&a, pos, n, NULL, 0.031, &e) == MPS_OK, "%s", e.msg);
    compare(&a, pos, n, NULL, 0.031);
    CHECK(mps_nlist_build(&a, pos, n, rad, 0.0, &e) == MPS_OK, "%s", e.msg);
    compare(&a, pos, n, rad, 0.0);
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    CHECK(mps_nlist_build(&b, pos, n, rad, 0.0, &e) == MPS_OK, "%s", e.msg);
#ifdef _OPENMP
    omp_set_num_threads(2);
#endif
    CHECK(mps_nlist_build(&a, pos, n, rad, 0.0, &e) == MPS_OK, "%s", e.msg);
    CHECK(a.start[n] == b.start[n] && memcmp(a.idx, b.idx, (size_t)a.start[n] * sizeof(mps_index)) == 0 &&
              memcmp(a.start, b.start, (n + 1) * sizeof(mps_index)) == 0,
          "lists differ between 1 and 2 threads");
    /* An elongated lattice (1.5 m x 0.2 m, d0 = 5 mm, 12,000 points, radius 2.4 d0): the grid
     * keeps cells of half the radius there (a bound on the square of the longer side doubled
     * them), and lists come out of the stencil nearly sorted (the sort's fast path). */
    {
        const size_t nx = 300, ny = 40, nl = nx * ny;
        double *lat = malloc(2 * nl * sizeof *lat);
        for (size_t k = 0; k < nl; k++) {
            lat[2 * k] = 0.005 * (double)(k % nx);
            lat[2 * k + 1] = 0.005 * (double)(k / nx);
        }
        mps_nlist c = {0};
        CHECK(mps_nlist_build(&c, lat, nl, NULL, 0.012, &e) == MPS_OK, "%s", e.msg);
        compare(&c, lat, nl, NULL, 0.012);
        /* a particle inside the lattice has the 20 lattice points within 2.4 d0 */
        size_t mid = 20 * nx + 150;
        CHECK(c.start[mid + 1] - c.start[mid] == 20, "lattice: %d neighbours, want 20",
              (int)(c.start[mid + 1] - c.start[mid]));
        mps_nlist_free(&c);
        free(lat);
    }
    mps_index *perm = malloc(n * sizeof *perm);
    int *seen = calloc(n, sizeof *seen);
    CHECK(mps_cell_order(pos, n, 0.03, perm, &e) == MPS_OK, "%s", e.msg);
    for (size_t k = 0; k < n; k++)
        seen[perm[k]]++;
    for (size_t k = 0; k < n; k++)
        CHECK(seen[k] == 1, "cell order is not a permutation at %zu", k);
    pos[2] = NAN;
    mps_err e2 = {0};
    CHECK(mps_nlist_build(&a, pos, n, NULL, 0.03, &e2) == MPS_ERR_NUMERIC, "NaN position must be reported");
    mps_nlist_free(&a);
    mps_nlist_free(&b);
    free(pos);
    free(rad);
    free(perm);
    free(seen);
    printf("%s\n", check_failures ? "FAILED" : "ok");
    return check_failures ? 1 : 0;
}
