/* mpsfsi — cell-linked-list neighbour search, O(N), with CSR lists.
 * j is a neighbour of i (j != i) when |x_j - x_i| < max(r_i, r_j), where r_i is
 * the particle's search radius (a single global radius when radius == NULL).
 * The symmetric max rule keeps lists symmetric, which multi-resolution
 * (Tsuruta et al. 2016: common domain of influence) needs. Within each list the
 * neighbours are sorted by index so that sums are reproducible whatever the
 * number of threads. */
#ifndef MPSFSI_NEIGHBOURS_H
#define MPSFSI_NEIGHBOURS_H

#include "mpsfsi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mps_nlist {
    size_t n;          /* number of particles */
    mps_index *start;  /* [n+1]: neighbours of i are idx[start[i] .. start[i+1]) */
    mps_index *idx;    /* [start[n]] */
    size_t cap;        /* allocated length of idx */
    mps_real radius;   /* the largest search radius used */
} mps_nlist;

/* Build (or rebuild, reusing memory) the list for n points pos[2n].
 * radius: per-particle search radius [n], or NULL to use r_global for all. */
mps_status mps_nlist_build(mps_nlist *nl, const mps_real *pos, size_t n, const mps_real *radius,
                           mps_real r_global, mps_err *e);
void mps_nlist_free(mps_nlist *nl);

/* Cell ordering of points: perm[k] = index of the k-th point in cell order
 * (cells of size h, row-major, stable within a cell). perm has n entries. */
mps_status mps_cell_order(const mps_real *pos, size_t n, mps_real h, mps_index *perm, mps_err *e);

#ifdef __cplusplus
}
#endif
#endif
