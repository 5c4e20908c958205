/* Cell-linked-list neighbour search with CSR output.
 * Two passes over the same cell stencil (count, then fill) keep the lists
 * exactly sized without per-thread buffers; each list is then sorted by index
 * so that every later sum is independent of the thread count. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "mpsfsi/neighbours.h"

typedef struct grid {
    mps_real lo[2], h;
    long nx, ny;
    mps_index *cell_start; /* [nx*ny+1] */
    mps_index *cell_pts;   /* [n] */
} grid;

static long cell_coord(mps_real x, mps_real lo, mps_real h, long nmax)
{
    long c = (long)floor((x - lo) / h);
    return c < 0 ? 0 : (c >= nmax ? nmax - 1 : c);
}

static mps_status grid_build(grid *g, const mps_real *pos, size_t n, mps_real h, mps_err *e)
{
    mps_real lo[2] = {DBL_MAX, DBL_MAX}, hi[2] = {-DBL_MAX, -DBL_MAX};
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < 2; d++) {
            mps_real x = pos[2 * i + d];
            if (!isfinite(x))
                return mps_err_set(e, MPS_ERR_NUMERIC, "neighbour search: particle %zu has a non-finite position", i);
            lo[d] = x < lo[d] ? x : lo[d];
            hi[d] = x > hi[d] ? x : hi[d];
        }
    if (n == 0)
        lo[0] = lo[1] = hi[0] = hi[1] = 0.0;
    /* Keep the grid at most ~4 cells per particle even when a few particles are far away. */
    mps_real span = fmax(hi[0] - lo[0], hi[1] - lo[1]);
    while ((span / h + 1.0) * (span / h + 1.0) > 4.0 * (double)n + 1024.0)
        h *= 2.0;
    g->h = h;
    g->lo[0] = lo[0];
    g->lo[1] = lo[1];
    g->nx = (long)((hi[0] - lo[0]) / h) + 1;
    g->ny = (long)((hi[1] - lo[1]) / h) + 1;
    size_t nc = (size_t)(g->nx * g->ny);
    g->cell_start = mps_alloc((nc + 1) * sizeof(mps_index));
    g->cell_pts = mps_alloc((n ? n : 1) * sizeof(mps_index));
    mps_index *cell_of = mps_alloc((n ? n : 1) * sizeof(mps_index));
    if (!g->cell_start || !g->cell_pts || !cell_of) {
        mps_free(cell_of);
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory in neighbour search");
    }
    for (size_t i = 0; i < n; i++) {
        long cx = cell_coord(pos[2 * i], g->lo[0], h, g->nx), cy = cell_coord(pos[2 * i + 1], g->lo[1], h, g->ny);
        cell_of[i] = (mps_index)(cy * g->nx + cx);
        g->cell_start[cell_of[i] + 1]++;
    }
    for (size_t c = 0; c < nc; c++)
        g->cell_start[c + 1] += g->cell_start[c];
    mps_index *fill = mps_alloc((nc + 1) * sizeof(mps_index));
    if (!fill) {
        mps_free(cell_of);
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory in neighbour search");
    }
    memcpy(fill, g->cell_start, nc * sizeof(mps_index));
    for (size_t i = 0; i < n; i++) /* stable: points of a cell stay in index order */
        g->cell_pts[fill[cell_of[i]]++] = (mps_index)i;
    mps_free(fill);
    mps_free(cell_of);
    return MPS_OK;
}

static void grid_free(grid *g)
{
    mps_free(g->cell_start);
    mps_free(g->cell_pts);
}

/* Visit neighbours of i; count only (out == NULL) or write them. */
static mps_index scan(const grid *g, const mps_real *pos, const mps_real *radius, mps_real rg, size_t i,
                      mps_index *out)
{
    mps_real xi = pos[2 * i], yi = pos[2 * i + 1];
    mps_real ri = radius ? radius[i] : rg;
    long cx = cell_coord(xi, g->lo[0], g->h, g->nx), cy = cell_coord(yi, g->lo[1], g->h, g->ny);
    mps_index k = 0;
    for (long y = cy - 1; y <= cy + 1; y++) {
        if (y < 0 || y >= g->ny)
            continue;
        for (long x = cx - 1; x <= cx + 1; x++) {
            if (x < 0 || x >= g->nx)
                continue;
            long c = y * g->nx + x;
            for (mps_index q = g->cell_start[c]; q < g->cell_start[c + 1]; q++) {
                mps_index j = g->cell_pts[q];
                if ((size_t)j == i)
                    continue;
                mps_real dx = pos[2 * j] - xi, dy = pos[2 * j + 1] - yi;
                mps_real r = radius ? fmax(ri, radius[j]) : rg;
                if (dx * dx + dy * dy < r * r) {
                    if (out)
                        out[k] = j;
                    k++;
                }
            }
        }
    }
    return k;
}

static void sort_small(mps_index *a, mps_index n)
{
    for (mps_index i = 1; i < n; i++) {
        mps_index v = a[i], j = i - 1;
        while (j >= 0 && a[j] > v) {
            a[j + 1] = a[j];
            j--;
        }
        a[j + 1] = v;
    }
}

static mps_real max_radius(const mps_real *radius, size_t n, mps_real rg)
{
    if (!radius)
        return rg;
    mps_real m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = radius[i] > m ? radius[i] : m;
    return m;
}

mps_status mps_nlist_build(mps_nlist *nl, const mps_real *pos, size_t n, const mps_real *radius,
                           mps_real r_global, mps_err *e)
{
    mps_real rmax = max_radius(radius, n, r_global);
    if (!(rmax > 0.0))
        return mps_err_set(e, MPS_ERR_INTERNAL, "neighbour search radius must be positive (got %g)", rmax);
    grid g = {0};
    mps_status st = grid_build(&g, pos, n, rmax, e);
    if (st != MPS_OK) {
        grid_free(&g);
        return st;
    }
    if (nl->n != n || !nl->start) {
        mps_free(nl->start);
        nl->start = mps_alloc((n + 1) * sizeof(mps_index));
        if (!nl->start) {
            grid_free(&g);
            return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory for neighbour lists");
        }
    }
    nl->n = n;
    nl->radius = rmax;
    nl->start[0] = 0;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
        nl->start[i + 1] = scan(&g, pos, radius, r_global, i, NULL);
    for (size_t i = 0; i < n; i++)
        nl->start[i + 1] += nl->start[i];
    size_t total = (size_t)nl->start[n];
    if (total > nl->cap || !nl->idx) {
        mps_free(nl->idx);
        nl->cap = total + total / 4 + 16;
        nl->idx = mps_alloc(nl->cap * sizeof(mps_index));
        if (!nl->idx) {
            grid_free(&g);
            return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory for %zu neighbour pairs", total);
        }
    }
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        mps_index *seg = nl->idx + nl->start[i];
        mps_index k = scan(&g, pos, radius, r_global, i, seg);
        sort_small(seg, k);
    }
    grid_free(&g);
    return MPS_OK;
}

void mps_nlist_free(mps_nlist *nl)
{
    if (!nl)
        return;
    mps_free(nl->start);
    mps_free(nl->idx);
    *nl = (mps_nlist){0};
}

mps_status mps_cell_order(const mps_real *pos, size_t n, mps_real h, mps_index *perm, mps_err *e)
{
    grid g = {0};
    mps_status st = grid_build(&g, pos, n, h, e);
    if (st == MPS_OK)
        memcpy(perm, g.cell_pts, n * sizeof(mps_index));
    grid_free(&g);
    return st;
}
