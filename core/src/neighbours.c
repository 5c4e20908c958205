/* Cell-linked-list neighbour search with CSR output.
 * One pass over the cell stencil into per-thread buffers (static particle ranges,
 * concatenated in particle order); each list is sorted by index so that every later
 * sum is independent of the thread count. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "mpsfsi/neighbours.h"

#ifdef _OPENMP
#include <omp.h>
#endif

typedef struct grid {
    mps_real lo[2], h;
    long nx, ny;
    long reach; /* stencil half-width in cells: cells of size radius/reach */
    mps_index *cell_start; /* [nx*ny+1] */
    mps_index *cell_pts;   /* [n] */
    mps_index *slot;       /* [n]: where particle i sits in cell_pts */
} grid;

/* Cell index of coordinate x, clamped to [0, nmax). The same value as clamping
 * floor((x - lo) / h), without the libm call: for v >= 1 truncation is floor. */
static long cell_coord(mps_real x, mps_real lo, mps_real h, long nmax)
{
    mps_real v = (x - lo) / h;
    return v < 1.0 ? 0 : (v >= (mps_real)nmax ? nmax - 1 : (long)v);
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
    /* Keep the grid at most ~4 cells per particle even when a few particles are far away.
     * The bound is on the real nx * ny: the square of the larger span doubled h for an
     * elongated domain (the Lobovsky tank, 1.6 m x 0.6 m at d0 = 5 mm), which turned the
     * 5 x 5 stencil of half-radius cells into 3 x 3 of full ones, 1.4x the candidates. */
    while (((hi[0] - lo[0]) / h + 1.0) * ((hi[1] - lo[1]) / h + 1.0) > 4.0 * (double)n + 1024.0)
        h *= 2.0;
    g->h = h;
    g->lo[0] = lo[0];
    g->lo[1] = lo[1];
    g->nx = (long)((hi[0] - lo[0]) / h) + 1;
    g->ny = (long)((hi[1] - lo[1]) / h) + 1;
    size_t nc = (size_t)(g->nx * g->ny);
    g->cell_start = mps_alloc((nc + 1) * sizeof(mps_index));
    g->cell_pts = mps_alloc((n ? n : 1) * sizeof(mps_index));
    g->slot = mps_alloc((n ? n : 1) * sizeof(mps_index));
    mps_index *cell_of = mps_alloc((n ? n : 1) * sizeof(mps_index));
    if (!g->cell_start || !g->cell_pts || !g->slot || !cell_of) {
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
    for (size_t i = 0; i < n; i++) { /* stable: points of a cell stay in index order */
        g->slot[i] = fill[cell_of[i]]++;
        g->cell_pts[g->slot[i]] = (mps_index)i;
    }
    mps_free(fill);
    mps_free(cell_of);
    return MPS_OK;
}

static void grid_free(grid *g)
{
    mps_free(g->cell_start);
    mps_free(g->cell_pts);
    mps_free(g->slot);
}

/* Cell-sorted copies of coordinates (and radii) make the stencil scan walk
 * contiguous memory. */
typedef struct sorted {
    mps_real *x, *y, *r;
} sorted;

static mps_status sorted_build(sorted *s, const grid *g, const mps_real *pos, const mps_real *radius, size_t n,
                               mps_err *e)
{
    s->x = mps_alloc((n + 1) * sizeof(mps_real));
    s->y = mps_alloc((n + 1) * sizeof(mps_real));
    s->r = radius ? mps_alloc((n + 1) * sizeof(mps_real)) : NULL;
    if (!s->x || !s->y || (radius && !s->r))
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory in neighbour search");
    for (size_t q = 0; q < n; q++) {
        mps_index j = g->cell_pts[q];
        s->x[q] = pos[2 * j];
        s->y[q] = pos[2 * j + 1];
        if (radius)
            s->r[q] = radius[j];
    }
    return MPS_OK;
}

static void sorted_free(sorted *s)
{
    mps_free(s->x);
    mps_free(s->y);
    mps_free(s->r);
}

/* A growable per-thread buffer of neighbour indices. */
typedef struct buf {
    mps_index *v;
    size_t n, cap;
    bool oom;
} buf;

static bool buf_reserve(buf *b, size_t extra)
{
    if (b->n + extra <= b->cap)
        return true;
    size_t nc = b->cap ? 2 * b->cap : 4096;
    while (nc < b->n + extra)
        nc *= 2;
    mps_index *v = mps_realloc(b->v, nc * sizeof *v);
    if (!v) {
        b->oom = true;
        return false;
    }
    b->v = v;
    b->cap = nc;
    return true;
}

/* Insertion sort. Most entries already follow their predecessor (the points of a cell
 * are in index order and the fluid is renumbered by cell), so they cost one comparison. */
static void sort_small(mps_index *a, mps_index n)
{
    for (mps_index i = 1; i < n; i++) {
        mps_index v = a[i], j = i - 1;
        if (a[j] <= v)
            continue;
        do {
            a[j + 1] = a[j];
            j--;
        } while (j >= 0 && a[j] > v);
        a[j + 1] = v;
    }
}

/* Append the candidates q0 <= q < q1 within reach of (xi, yi) to out[m...]; return the new m.
 * Branch-free append: about a third of the candidates pass, unpredictably, so a branch here
 * costs more than the distance test itself. */
static size_t append_within(const sorted *s, const mps_index *pts, mps_index q0, mps_index q1, mps_real xi,
                            mps_real yi, mps_real ri, mps_real rg2, bool per_particle, mps_index *out, size_t m)
{
    if (per_particle) {
        for (mps_index q = q0; q < q1; q++) {
            mps_real dx = s->x[q] - xi, dy = s->y[q] - yi, r = ri > s->r[q] ? ri : s->r[q];
            out[m] = pts[q];
            m += dx * dx + dy * dy < r * r;
        }
    } else {
        for (mps_index q = q0; q < q1; q++) {
            mps_real dx = s->x[q] - xi, dy = s->y[q] - yi;
            out[m] = pts[q];
            m += dx * dx + dy * dy < rg2;
        }
    }
    return m;
}

/* Append the sorted neighbours of i to b; return how many. */
static mps_index scan(const grid *g, const sorted *s, const mps_real *pos, const mps_real *radius, mps_real rg, size_t i,
                      buf *b)
{
    mps_real xi = pos[2 * i], yi = pos[2 * i + 1];
    mps_real ri = radius ? radius[i] : rg, rg2 = rg * rg;
    long cx = cell_coord(xi, g->lo[0], g->h, g->nx), cy = cell_coord(yi, g->lo[1], g->h, g->ny);
    size_t first = b->n;
    long R = g->reach;
    mps_index own = g->slot[i];
    for (long y = cy > R ? cy - R : 0; y <= cy + R && y < g->ny; y++) {
        long x0 = cx > R ? cx - R : 0, x1 = cx + R < g->nx ? cx + R : g->nx - 1;
        /* cells x0..x1 of a row are contiguous in the sorted arrays */
        mps_index q0 = g->cell_start[y * g->nx + x0], q1 = g->cell_start[y * g->nx + x1 + 1];
        if (!buf_reserve(b, (size_t)(q1 - q0)))
            return 0;
        /* i itself lies in the row of its own cell, at its slot: the candidates around it are
         * scanned in two pieces (the same entries in the same order as one scan that skips it) */
        if (y == cy) {
            b->n = append_within(s, g->cell_pts, q0, own, xi, yi, ri, rg2, radius != NULL, b->v, b->n);
            b->n = append_within(s, g->cell_pts, own + 1, q1, xi, yi, ri, rg2, radius != NULL, b->v, b->n);
        } else {
            b->n = append_within(s, g->cell_pts, q0, q1, xi, yi, ri, rg2, radius != NULL, b->v, b->n);
        }
    }
    mps_index k = (mps_index)(b->n - first);
    if (!b->oom)
        sort_small(b->v + first, k);
    return k;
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

static mps_status ensure_lists(mps_nlist *nl, size_t n, size_t total, mps_err *e)
{
    if (nl->n != n || !nl->start) {
        mps_free(nl->start);
        nl->start = mps_alloc((n + 1) * sizeof(mps_index));
        if (!nl->start)
            return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory for neighbour lists");
    }
    nl->n = n;
    if (total > nl->cap || !nl->idx) {
        mps_free(nl->idx);
        nl->cap = total + total / 4 + 16;
        nl->idx = mps_alloc(nl->cap * sizeof(mps_index));
        if (!nl->idx)
            return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory for %zu neighbour pairs", total);
    }
    return MPS_OK;
}

/* One pass: each thread scans a static contiguous range of particles into its
 * own buffer; the buffers are then concatenated in thread order, which is
 * particle order, so the result does not depend on the thread count (nor on where
 * the ranges are cut). */
#define MPS_MAX_THREADS 256

/* First particle of thread t's range. BALANCED_SCAN: the ranges hold equal shares of the
 * last build's list entries (the lists change little from step to step) instead of equal
 * particle counts: on the Lobovsky tank the second half of the particles holds the walls
 * and dummies with their shorter lists, and an even count split gave the first thread 1.3x
 * the second's scan (docs/performance-fluid.md, "Seventh round"). */
static size_t range_start(const mps_nlist *nl, size_t n, size_t t, size_t nt)
{
    if (t == 0 || !nl->start || nl->n != n || nl->start[n] <= 0)
        return n * t / nt;
    if (t >= nt)
        return n;
    mps_index goal = (mps_index)((double)nl->start[n] * (double)t / (double)nt);
    size_t lo = 0, hi = n; /* the first i with start[i] >= goal */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (nl->start[mid] < goal)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* After the scans: the total, the list arrays and the start offsets (one thread). */
static mps_status concat_prepare(mps_nlist *nl, const buf *bufs, int nthreads, const mps_index *count, size_t n,
                                 mps_err *e)
{
    size_t total = 0;
    for (int t = 0; t < nthreads; t++) {
        total += bufs[t].n;
        if (bufs[t].oom)
            return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory in neighbour search");
    }
    MPS_TRY(ensure_lists(nl, n, total, e));
    nl->start[0] = 0;
    for (size_t i = 0; i < n; i++)
        nl->start[i + 1] = nl->start[i] + count[i];
    return MPS_OK;
}

static mps_status fill_lists(mps_nlist *nl, const grid *g, const sorted *s, const mps_real *pos,
                             const mps_real *radius, mps_real rg, size_t n, mps_err *e)
{
    buf bufs[MPS_MAX_THREADS] = {{0}};
    size_t lo[MPS_MAX_THREADS + 1] = {0};
    mps_index *count = mps_alloc((n + 1) * sizeof *count);
    if (!count)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory in neighbour search");
    int nthreads = 1;
    mps_status st = MPS_OK;
    /* The last build's total (the lists change little from step to step): each buffer starts at
     * its share of it plus 15 %, so that it is not regrown (and copied) while scanning. */
    size_t last_total = nl->start && nl->n == n ? (size_t)nl->start[n] : 0;
/* Small lists are built serially: entering a parallel region costs more than
     * the whole build below a few thousand particles. */
#pragma omp parallel if (n > 4096)
    {
        int t = 0, nt = 1;
#ifdef _OPENMP
        t = omp_get_thread_num();
        nt = omp_get_num_threads();
#endif
        if (nt > MPS_MAX_THREADS)
            nt = MPS_MAX_THREADS;
        if (t < nt) {
            size_t a = range_start(nl, n, (size_t)t, (size_t)nt), b = range_start(nl, n, (size_t)t + 1, (size_t)nt);
            lo[t] = a;
            if (last_total > 0) /* the same range's entries in the last build */
                buf_reserve(&bufs[t], (size_t)(nl->start[b] - nl->start[a]) * 115 / 100 + 4096);
            /* FALSE_SHARING: scan on a private copy of the buffer's header. bufs[0] and bufs[1]
             * share a cache line, and scan() stores b->n once per stencil row: with the
             * threads writing their own headers in place, the line bounced between the cores
             * and two threads built the lists 1.3x slower than one (bench_core_neighbours). */
            buf mine = bufs[t];
            for (size_t i = a; i < b; i++)
                count[i] = scan(g, s, pos, radius, rg, i, &mine);
            bufs[t] = mine;
        }
#pragma omp barrier
#pragma omp single
        {
            nthreads = nt;
            st = concat_prepare(nl, bufs, nt, count, n, e);
        }
        /* each thread copies its own buffer (after the single's barrier) */
        if (t < nt && st == MPS_OK && bufs[t].n)
            memcpy(nl->idx + nl->start[lo[t]], bufs[t].v, bufs[t].n * sizeof(mps_index));
    }
    for (int t = 0; t < nthreads; t++)
        mps_free(bufs[t].v);
    mps_free(count);
    return st;
}

mps_status mps_nlist_build(mps_nlist *nl, const mps_real *pos, size_t n, const mps_real *radius,
                           mps_real r_global, mps_err *e)
{
    mps_real rmax = max_radius(radius, n, r_global);
    if (!(rmax > 0.0))
        return mps_err_set(e, MPS_ERR_INTERNAL, "neighbour search radius must be positive (got %g)", rmax);
    grid g = {0};
    sorted s = {0};
    /* Cells of half the radius with a 5x5 stencil scan ~30% fewer candidates
     * than radius-sized cells with 3x3 (25/4 vs 9 radius^2 of area). */
    mps_status st = grid_build(&g, pos, n, 0.5 * rmax, e);
    g.reach = (long)ceil(rmax / g.h - 1e-12);
    if (st == MPS_OK)
        st = sorted_build(&s, &g, pos, radius, n, e);
    if (st == MPS_OK)
        st = fill_lists(nl, &g, &s, pos, radius, r_global, n, e);
    nl->radius = rmax;
    sorted_free(&s);
    grid_free(&g);
    return st;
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
