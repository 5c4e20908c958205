/* Unit test of the SA-AMG preconditioner (fmps_amg.c) on Poisson problems with
 * a known answer, independent of the particle code:
 *  1. the 5-point Laplacian and a wide MPS-like stencil (all lattice neighbours
 *     within 2.4 h, weight re/r - 1, the PPE's structure) with Dirichlet boundaries;
 *  2. CG preconditioned by one V-cycle recovers the manufactured discrete solution
 *     u = sin(pi x) sin(pi y) (b = A u) to the solver tolerance;
 *  3. the iteration count stays bounded as the grid is refined 4x (what makes
 *     multigrid worth having: IC(0) and Gauss-Seidel grow like 1/h);
 *  4. the preconditioner is symmetric and positive (CG's requirement);
 *  5. one and two OpenMP threads give bit-identical V-cycles and CG solutions (the
 *     smoother's blocks are fixed by the row count, not by the thread count);
 *  6. a hierarchy kept from an earlier matrix (fmps_amg_reuse) preconditions a later
 *     one whose unknowns are renumbered, partly other nodes (Dirichlet set moved) and
 *     whose coefficients changed: CG still recovers the manufactured solution, the
 *     stale V-cycle is symmetric and positive, and it costs few more iterations than a
 *     fresh hierarchy (a wrong row mapping would lose the coarse correction);
 *  7. the team application (fmps_amg_forward_block + fmps_amg_team_finish inside one
 *     parallel region, as the PPE's CG calls it) gives the bits of fmps_amg_apply with
 *     1, 2 and 3 threads, also for a kept hierarchy on a remapped matrix and back (its
 *     per-thread halos and vectors rebuilt for another row count). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fmps_amg.h"
#include "test_check.h"


typedef struct grid_matrix {
    size_t n;
    int *ptr, *idx;
    double *val;
} grid_matrix;

/* m x m interior nodes; neighbours (di, dj) with 0 < r <= radius (in cells), weight w(r);
 * neighbours outside the grid are Dirichlet nodes (they add to the diagonal only). */
static grid_matrix stencil_matrix(int m, double radius, double (*w)(double))
{
    int R = (int)floor(radius);
    size_t n = (size_t)m * (size_t)m, per = (size_t)(2 * R + 1) * (size_t)(2 * R + 1);
    grid_matrix A = {.n = n, .ptr = malloc((n + 1) * sizeof(int)), .idx = malloc(n * per * sizeof(int)),
                     .val = malloc(n * per * sizeof(double))};
    int pos = 0;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            size_t row = (size_t)i * (size_t)m + (size_t)j;
            A.ptr[row] = pos;
            double diag = 0.0;
            int dpos = -1;
            for (int di = -R; di <= R; di++)
                for (int dj = -R; dj <= R; dj++) {
                    double r = sqrt((double)(di * di + dj * dj));
                    if (di == 0 && dj == 0) {
                        dpos = pos;
                        A.idx[pos++] = (int)row;
                        continue;
                    }
                    if (r > radius)
                        continue;
                    double a = w(r);
                    diag += a;
                    int ii = i + di, jj = j + dj;
                    if (ii < 0 || jj < 0 || ii >= m || jj >= m)
                        continue;
                    A.idx[pos] = ii * m + jj;
                    A.val[pos++] = -a;
                }
            A.val[dpos] = diag;
        }
    A.ptr[n] = pos;
    return A;
}

static double w_five_point(double r) { return r < 1.01 ? 1.0 : 0.0; }
static double w_mps(double r) { return 2.4 / r - 1.0; }

static void matvec(const grid_matrix *A, const double *x, double *y)
{
    for (size_t i = 0; i < A->n; i++) {
        double s = 0.0;
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++)
            s += A->val[k] * x[A->idx[k]];
        y[i] = s;
    }
}

static double dot(const double *a, const double *b, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* PCG from x = 0 to ||r|| <= tol ||b||; returns the iteration count (-1: no convergence). */
static int pcg(const grid_matrix *A, fmps_amg *amg, const double *b, double *x, double tol)
{
    size_t n = A->n;
    double *r = malloc(n * sizeof(double)), *z = malloc(n * sizeof(double)), *d = malloc(n * sizeof(double)),
           *q = malloc(n * sizeof(double));
    memset(x, 0, n * sizeof(double));
    memcpy(r, b, n * sizeof(double));
    fmps_amg_apply(amg, r, z);
    memcpy(d, z, n * sizeof(double));
    double rz = dot(r, z, n), bn = sqrt(dot(b, b, n));
    int it = 0;
    while (sqrt(dot(r, r, n)) > tol * bn && it < 500) {
        matvec(A, d, q);
        double alpha = rz / dot(d, q, n);
        for (size_t i = 0; i < n; i++) {
            x[i] += alpha * d[i];
            r[i] -= alpha * q[i];
        }
        fmps_amg_apply(amg, r, z);
        double rz1 = dot(r, z, n);
        for (size_t i = 0; i < n; i++)
            d[i] = z[i] + rz1 / rz * d[i];
        rz = rz1;
        it++;
    }
    free(r);
    free(z);
    free(d);
    free(q);
    return it < 500 ? it : -1;
}

/* z = M^-1 r by a team of nt threads, the way the PPE's one-region CG applies it. */
static void team_apply(fmps_amg *amg, size_t n, const double *r, double *z, int nt)
{
    mps_err e = {0};
    CHECK(fmps_amg_team_reserve(amg, (size_t)nt, &e) == MPS_OK, "team reserve: %s", e.msg);
#ifdef _OPENMP
#pragma omp parallel num_threads(nt)
#else
    (void)nt;
#endif
    {
        size_t lo, hi;
        fmps_amg_team_begin(amg);
        fmps_amg_team_blocks(n, &lo, &hi);
        for (size_t blk = lo; blk < hi; blk++)
            fmps_amg_forward_block(amg, blk, r);
#ifdef _OPENMP
#pragma omp barrier
#endif
        fmps_amg_team_finish(amg, r, z);
    }
}

/* Check 7: the team application against fmps_amg_apply, bit for bit. The team version only
 * regroups the same per-row operations (same summation order in every row), so any
 * difference would be a race or a missing barrier, not rounding: exact equality. */
static void check_team(fmps_amg *amg, size_t n, const double *r, const char *name, int m)
{
    double *z = malloc(n * sizeof(double)), *zt = malloc(n * sizeof(double));
    fmps_amg_apply(amg, r, z);
    for (int nt = 1; nt <= 3; nt++) {
        for (size_t k = 0; k < n; k++)
            zt[k] = -1.0; /* the team must overwrite every entry */
        team_apply(amg, n, r, zt, nt);
        CHECK(memcmp(z, zt, n * sizeof(double)) == 0, "%s m=%d: team V-cycle with %d threads differs from fmps_amg_apply",
              name, m, nt);
    }
    free(z);
    free(zt);
}

/* Solve A u = A u_exact and return the iteration count; checks 2 and 4 on the way. */
static int solve_manufactured(int m, double radius, double (*w)(double), const char *name)
{
    grid_matrix G = stencil_matrix(m, radius, w);
    fmps_csr A = {.n = G.n, .ptr = G.ptr, .idx = G.idx, .val = G.val};
    mps_err e = {0};
    fmps_amg *amg = NULL;
    bool ok = false;
    CHECK(fmps_amg_create(&amg, &e) == MPS_OK, "create: %s", e.msg);
    CHECK(fmps_amg_setup(amg, &A, NULL, 0, &ok, &e) == MPS_OK && ok, "%s m=%d: setup failed (%s)", name, m, e.msg);
    size_t n = G.n;
    double *u = malloc(n * sizeof(double)), *b = malloc(n * sizeof(double)), *x = malloc(n * sizeof(double));
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++)
            u[i * m + j] = sin(M_PI * (i + 1) / (m + 1)) * sin(M_PI * (j + 1) / (m + 1));
    matvec(&G, u, b);
    int it = pcg(&G, amg, b, x, 1e-10);
    double err = 0.0;
    for (size_t k = 0; k < n; k++)
        err = fmax(err, fabs(x[k] - u[k]));
    /* ||x - u|| <= cond(A) * 1e-10 ||u||; cond ~ (m/pi)^2 ~ 2e3 at m = 128, so 1e-6 has a margin of 5x */
    CHECK(it > 0 && err < 1e-6, "%s m=%d: %d iterations, max error %g", name, m, it, err);
    /* Symmetry and positivity of M^-1 on two fixed, unrelated vectors: a non-symmetric V-cycle
     * (e.g. the same sweep direction twice) gives a relative asymmetry of 1e-2 or more. */
    double *r1 = malloc(n * sizeof(double)), *r2 = malloc(n * sizeof(double)), *z1 = malloc(n * sizeof(double)),
           *z2 = malloc(n * sizeof(double));
    for (size_t k = 0; k < n; k++) {
        r1[k] = cos(0.37 * (double)k);
        r2[k] = sin(1.3 * (double)k * (double)k / (double)n);
    }
    fmps_amg_apply(amg, r1, z1);
    fmps_amg_apply(amg, r2, z2);
    double s12 = dot(r1, z2, n), s21 = dot(r2, z1, n);
    CHECK(fabs(s12 - s21) < 1e-10 * sqrt(dot(r1, z1, n) * dot(r2, z2, n)), "%s m=%d: M^-1 not symmetric (%g vs %g)",
          name, m, s12, s21);
    CHECK(dot(r1, z1, n) > 0.0 && dot(r2, z2, n) > 0.0, "%s m=%d: M^-1 not positive", name, m);
    if (fmps_amg_team_ready(amg))
        check_team(amg, n, r2, name, m);
#ifdef _OPENMP
    /* Check 5 on the grids big enough to run the V-cycle's loops in parallel (> 4,096 rows):
     * exact equality, as any thread-dependent splitting of a sum changes the last bits. */
    if (n > 4096) {
        double *z1t = malloc(n * sizeof(double)), *x2 = malloc(n * sizeof(double));
        int nt = omp_get_max_threads();
        omp_set_num_threads(1);
        fmps_amg_apply(amg, r1, z1);
        int it1 = pcg(&G, amg, b, x, 1e-10);
        omp_set_num_threads(2);
        fmps_amg_apply(amg, r1, z1t);
        int it2 = pcg(&G, amg, b, x2, 1e-10);
        omp_set_num_threads(nt);
        CHECK(memcmp(z1, z1t, n * sizeof(double)) == 0, "%s m=%d: V-cycle differs between 1 and 2 threads", name, m);
        CHECK(it1 == it2 && memcmp(x, x2, n * sizeof(double)) == 0,
              "%s m=%d: CG solution differs between 1 and 2 threads (%d vs %d iterations)", name, m, it1, it2);
        free(z1t);
        free(x2);
    }
#endif
    printf("%s m=%d: %d levels (", name, m, fmps_amg_levels(amg));
    for (int l = 0; l < fmps_amg_levels(amg); l++)
        printf("%s%zu", l ? " " : "", fmps_amg_level_size(amg, l));
    printf("), %d iterations, max error %.2g\n", it, err);
    CHECK(m < 64 || fmps_amg_levels(amg) >= 3, "%s m=%d: the hierarchy did not coarsen", name, m);
    fmps_amg_destroy(&amg);
    free(u);
    free(b);
    free(x);
    free(r1);
    free(r2);
    free(z1);
    free(z2);
    free(G.ptr);
    free(G.idx);
    free(G.val);
    return it;
}

/* ---- 6: reuse of a stale hierarchy ------------------------------------------------ */
/* MPS stencil on the active nodes of an m x m grid (inactive and outside nodes are
 * Dirichlet), rows in the order of order[] (row -> node), coefficients scaled by the
 * smooth, pair-symmetric factor 1 + amp sin(2 pi x) cos(pi y) at the pair's midpoint;
 * rows sorted by column, as the PPE assembles them. */
static grid_matrix masked_matrix(int m, const bool *active, const int *order, size_t n, double amp)
{
    const double radius = 2.4;
    const int R = 2;
    int *row_of = malloc((size_t)m * (size_t)m * sizeof(int));
    for (int k = 0; k < m * m; k++)
        row_of[k] = -1;
    for (size_t r = 0; r < n; r++)
        row_of[order[r]] = (int)r;
    size_t per = (size_t)(2 * R + 1) * (size_t)(2 * R + 1);
    grid_matrix A = {.n = n, .ptr = malloc((n + 1) * sizeof(int)), .idx = malloc(n * per * sizeof(int)),
                     .val = malloc(n * per * sizeof(double))};
    int pos = 0;
    for (size_t row = 0; row < n; row++) {
        int i = order[row] / m, j = order[row] % m, start = pos, dpos = pos;
        A.ptr[row] = pos;
        A.idx[pos] = (int)row;
        A.val[pos++] = 0.0;
        double diag = 0.0;
        for (int di = -R; di <= R; di++)
            for (int dj = -R; dj <= R; dj++) {
                double r = sqrt((double)(di * di + dj * dj));
                if (r == 0.0 || r > radius)
                    continue;
                double xm = (j + 0.5 * dj + 1.0) / (m + 1), ym = (i + 0.5 * di + 1.0) / (m + 1);
                double a = w_mps(r) * (1.0 + amp * sin(2.0 * M_PI * xm) * cos(M_PI * ym));
                diag += a;
                int ii = i + di, jj = j + dj;
                if (ii < 0 || jj < 0 || ii >= m || jj >= m || !active[ii * m + jj])
                    continue;
                A.idx[pos] = row_of[ii * m + jj];
                A.val[pos++] = -a;
            }
        A.val[dpos] = diag;
        for (int k = start + 1; k < pos; k++) /* insertion sort by column */
            for (int l = k; l > start && A.idx[l - 1] > A.idx[l]; l--) {
                int ti = A.idx[l];
                double tv = A.val[l];
                A.idx[l] = A.idx[l - 1];
                A.val[l] = A.val[l - 1];
                A.idx[l - 1] = ti;
                A.val[l - 1] = tv;
            }
    }
    A.ptr[n] = pos;
    free(row_of);
    return A;
}

static void free_grid(grid_matrix *G)
{
    free(G->ptr);
    free(G->idx);
    free(G->val);
}

/* Active nodes: all but a 3-node band at the right edge over rows [i0, i1) (a moving
 * free surface). order: row-major, or column-major (a renumbering, as the core's
 * reordering by cell). Returns the unknown count; ids[row] = node. */
static size_t node_set(int m, int i0, int i1, bool colmajor, bool *active, int *order)
{
    size_t n = 0;
    for (int k = 0; k < m * m; k++)
        active[k] = !(k % m >= m - 3 && k / m >= i0 && k / m < i1);
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++) {
            int node = colmajor ? b * m + a : a * m + b;
            if (active[node])
                order[n++] = node;
        }
    return n;
}

static void test_reuse(void)
{
    const int m = 72; /* 5,184 nodes: above the V-cycle's 4,096-row threshold for threads */
    size_t nn = (size_t)m * (size_t)m;
    bool *act1 = malloc(nn), *act2 = malloc(nn);
    int *ord1 = malloc(nn * sizeof(int)), *ord2 = malloc(nn * sizeof(int));
    size_t n1 = node_set(m, 0, m / 2, false, act1, ord1), n2 = node_set(m, m / 4, 3 * m / 4, true, act2, ord2);
    grid_matrix G1 = masked_matrix(m, act1, ord1, n1, 0.0), G2 = masked_matrix(m, act2, ord2, n2, 0.3);
    fmps_csr A1 = {.n = G1.n, .ptr = G1.ptr, .idx = G1.idx, .val = G1.val};
    fmps_csr A2 = {.n = G2.n, .ptr = G2.ptr, .idx = G2.idx, .val = G2.val};
    mps_err e = {0};
    fmps_amg *stale = NULL, *fresh = NULL;
    bool ok = false;
    CHECK(fmps_amg_create(&stale, &e) == MPS_OK && fmps_amg_create(&fresh, &e) == MPS_OK, "create: %s", e.msg);
    CHECK(fmps_amg_setup(stale, &A1, ord1, nn, &ok, &e) == MPS_OK && ok, "reuse: setup on A1 failed (%s)", e.msg);
    CHECK(fmps_amg_setup(fresh, &A2, ord2, nn, &ok, &e) == MPS_OK && ok, "reuse: setup on A2 failed (%s)", e.msg);
    size_t mapped = 0, expect = 0;
    for (size_t r = 0; r < n2; r++)
        expect += act1[ord2[r]];
    CHECK(fmps_amg_reuse(stale, &A2, ord2, &mapped, &ok, &e) == MPS_OK && ok, "reuse: refused (%s)", e.msg);
    /* the band moved by m/4 rows: 3 m/4 nodes of A2 were Dirichlet in A1 */
    CHECK(mapped == expect && expect == n2 - 3 * (size_t)m / 4, "reuse: %zu rows mapped, %zu expected", mapped, expect);
    /* calloc: gcc -O2 with the sanitizers cannot see that the loop below fills u */
    double *u = calloc(n2, sizeof(double)), *b = malloc(n2 * sizeof(double)), *xs = malloc(n2 * sizeof(double)),
           *xf = malloc(n2 * sizeof(double));
    for (size_t r = 0; r < n2; r++) {
        int i = ord2[r] / m, j = ord2[r] % m;
        u[r] = sin(M_PI * (i + 1) / (m + 1)) * sin(M_PI * (j + 1) / (m + 1));
    }
    matvec(&G2, u, b);
    int its = pcg(&G2, stale, b, xs, 1e-10), itf = pcg(&G2, fresh, b, xf, 1e-10);
    double err = 0.0;
    for (size_t r = 0; r < n2; r++)
        err = fmax(err, fabs(xs[r] - u[r]));
    /* the same bound as in solve_manufactured: cond(A) ~ (m/pi)^2 ~ 500 times 1e-10 */
    CHECK(its > 0 && err < 1e-6, "reuse: stale hierarchy: %d iterations, max error %g", its, err);
    /* The hierarchy of A1 (constant coefficients, the band elsewhere) on A2 (coefficients
     * +-30 %) costs a few more iterations than A2's own (measured 20 against 16 with the
     * filtered smoother of fmps_amg.c, 18 against 14 before); 1.5x + 2
     * leaves room for compilers' rounding. */
    CHECK(its > 0 && its <= 3 * itf / 2 + 2, "reuse: %d iterations with the stale hierarchy, %d with a fresh one", its,
          itf);
    double *r1 = malloc(n2 * sizeof(double)), *r2 = malloc(n2 * sizeof(double)), *z1 = malloc(n2 * sizeof(double)),
           *z2 = malloc(n2 * sizeof(double));
    for (size_t k = 0; k < n2; k++) {
        r1[k] = cos(0.37 * (double)k);
        r2[k] = sin(1.3 * (double)k * (double)k / (double)n2);
    }
    fmps_amg_apply(stale, r1, z1);
    fmps_amg_apply(stale, r2, z2);
    double s12 = dot(r1, z2, n2), s21 = dot(r2, z1, n2);
    CHECK(fabs(s12 - s21) < 1e-10 * sqrt(dot(r1, z1, n2) * dot(r2, z2, n2)), "reuse: stale M^-1 not symmetric");
    CHECK(dot(r1, z1, n2) > 0.0 && dot(r2, z2, n2) > 0.0, "reuse: stale M^-1 not positive");
    check_team(stale, n2, r2, "reuse (stale hierarchy)", m); /* the team V-cycle with a remapped finest level */
#ifdef _OPENMP
    int nt = omp_get_max_threads();
    omp_set_num_threads(2);
    double *x2 = malloc(n2 * sizeof(double));
    int it2 = pcg(&G2, stale, b, x2, 1e-10);
    omp_set_num_threads(nt);
    CHECK(it2 == its && memcmp(x2, xs, n2 * sizeof(double)) == 0, "reuse: CG differs between 1 and 2 threads");
    free(x2);
#endif
    /* Control: the same hierarchy with A2's rows mapped by position instead of by id
     * (A2 is numbered column-major, A1 row-major) puts the rows in the wrong aggregates,
     * and CG needs more iterations (measured 25 against 20; 22 against 18 before the
     * filtered smoother): the id remap matters. */
    CHECK(fmps_amg_reuse(stale, &A2, NULL, &mapped, &ok, &e) == MPS_OK && ok, "reuse: positional map refused");
    int itw = pcg(&G2, stale, b, xf, 1e-10);
    CHECK(its < itw, "reuse: %d iterations mapped by id, %d mapped by position", its, itw);
    /* A second reuse of the same hierarchy for the first matrix gives its own V-cycle
     * back bit for bit (the remap does not accumulate anything). */
    fmps_amg *again = NULL;
    CHECK(fmps_amg_create(&again, &e) == MPS_OK, "create: %s", e.msg);
    CHECK(fmps_amg_setup(again, &A1, ord1, nn, &ok, &e) == MPS_OK && ok, "reuse: second setup failed");
    double *q1 = malloc(n1 * sizeof(double)), *y1 = malloc(n1 * sizeof(double)), *y2 = malloc(n1 * sizeof(double));
    for (size_t k = 0; k < n1; k++)
        q1[k] = cos(0.37 * (double)k);
    fmps_amg_apply(again, q1, y1);
    CHECK(fmps_amg_reuse(stale, &A1, ord1, &mapped, &ok, &e) == MPS_OK && ok && mapped == n1, "reuse: back to A1");
    fmps_amg_apply(stale, q1, y2);
    CHECK(memcmp(y1, y2, n1 * sizeof(double)) == 0, "reuse: the hierarchy reused for its own matrix differs");
    check_team(stale, n1, q1, "reuse (back to A1)", m); /* its team vectors and halos now for another row count */
    printf("reuse: %zu of %zu rows mapped, %d iterations with the stale hierarchy (%d mapped by position), %d with "
           "a fresh one, max error %.2g\n",
           expect, n2, its, itw, itf, err);
    fmps_amg_destroy(&again);
    fmps_amg_destroy(&stale);
    fmps_amg_destroy(&fresh);
    free(q1);
    free(y1);
    free(y2);
    free(u);
    free(b);
    free(xs);
    free(xf);
    free(r1);
    free(r2);
    free(z1);
    free(z2);
    free(act1);
    free(act2);
    free(ord1);
    free(ord2);
    free_grid(&G1);
    free_grid(&G2);
}

int main(void)
{
    struct {
        const char *name;
        double radius;
        double (*w)(double);
    } cases[] = {{"5-point", 1.0, w_five_point}, {"MPS re=2.4", 2.4, w_mps}};
    for (int c = 0; c < 2; c++) {
        int it32 = solve_manufactured(32, cases[c].radius, cases[c].w, cases[c].name);
        int it128 = solve_manufactured(128, cases[c].radius, cases[c].w, cases[c].name);
        /* SA-AMG-CG needs ~10-20 iterations for 1e-10 on 2-D Poisson at any size (IC(0)-CG: ~4x more
         * at 128^2 than at 32^2). 30 and a growth of at most 1.6x over a 4x refinement leave room for
         * the aggregation's dependence on the grid edges while catching a loss of h-independence. */
        CHECK(it128 <= 30 && it128 <= 1.6 * it32 + 1, "%s: iterations %d (32^2) -> %d (128^2) not bounded",
              cases[c].name, it32, it128);
    }
    test_reuse();
    if (failures)
        printf("%d failure(s)\n", failures);
    else
        printf("all AMG checks passed\n");
    return failures ? 1 : 0;
}
