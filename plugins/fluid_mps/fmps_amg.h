/* fluid.mps — smoothed-aggregation algebraic multigrid (SA-AMG) used as the
 * preconditioner of the PPE's conjugate gradients.
 *
 * The PPE matrix is a graph Laplacian plus a Dirichlet shift (an M-matrix), for
 * which one symmetric V-cycle of SA-AMG is a resolution-independent
 * preconditioner: CG needs about the same number of iterations at any d0,
 * where IC(0) needs O(1/d0). The V-cycle's loops run on OpenMP threads with a
 * work split fixed by the row count (Gauss-Seidel in fixed blocks of rows), so
 * the result does not depend on the thread count; the setup is serial but for the
 * row-parallel diagonal and smoother matrix of each level (one thread per row). The finest
 * level's smoother sweeps A with its weak couplings lumped into the diagonal (CG
 * uses A). A hierarchy may be kept for several steps (fmps_amg_reuse): only the
 * finest level follows the new matrix. */
#ifndef FMPS_AMG_H
#define FMPS_AMG_H

#include <stdbool.h>
#include <stddef.h>

#include <stdint.h>

#include "mpsfsi/plugin.h"
#include "mpsfsi/types.h"

typedef struct fmps_amg fmps_amg;

/* Smoother block: rows are spatially ordered (the core reorders the fluid by cell), so a
 * block of 512 rows is a compact patch whose couplings to other blocks are a small part of
 * its entries; the block-Jacobi coupling then costs little convergence (measured in
 * docs/performance-fluid.md). Callers of the team functions below split their own loops
 * by the same blocks. */
#define FMPS_AMG_BLOCK 512

/* A symmetric matrix in compressed-row storage with both triangles stored
 * (= CSC of the same matrix); the diagonal must be present in every row. */
typedef struct fmps_csr {
    size_t n;
    const int *ptr, *idx;
    const double *val;
} fmps_csr;

mps_status fmps_amg_create(fmps_amg **out, mps_err *e);
void fmps_amg_destroy(fmps_amg **a);

/* Build the hierarchy for A (which must stay alive and unchanged until the last
 * fmps_amg_apply). *ok is false when a coarse matrix turned out not positive
 * definite; the caller then uses another preconditioner for this matrix.
 * row_id[u] names row u persistently (the particle id), ids in [0, id_count); the
 * build keeps a copy of A and of the ids, so that fmps_amg_reuse can map a later
 * matrix onto this hierarchy and fmps_amg_save can checkpoint it. row_id NULL: the
 * row index is the id (id_count is then ignored). */
mps_status fmps_amg_setup(fmps_amg *a, const fmps_csr *A, const int32_t *row_id, size_t id_count, bool *ok,
                          mps_err *e);

/* Reuse the coarse levels of the last setup as the preconditioner of a new matrix A
 * (same rules of lifetime as in setup): A becomes the finest level (its smoother uses
 * A itself), and the finest prolongator is remapped row by row through the ids: a row
 * whose id was an unknown at the build takes that row's prolongator entries, a new
 * row gets none (the smoother alone treats it). The V-cycle stays symmetric positive
 * definite, hence a valid CG preconditioner, for any such mapping: the coarse matrices
 * are SPD and the smoother converges on A. *mapped receives the number of rows of A
 * found in the build. *ok is false when there is no hierarchy to reuse (none built,
 * or a single level) or A has a non-positive diagonal entry; the caller then runs
 * fmps_amg_setup. */
mps_status fmps_amg_reuse(fmps_amg *a, const fmps_csr *A, const int32_t *row_id, size_t *mapped, bool *ok,
                          mps_err *e);

/* Checkpoint: the matrix and ids of the last successful setup, from which load
 * rebuilds a bit-identical hierarchy (the setup is deterministic for any thread count).
 * Tags start with prefix. */
mps_status fmps_amg_save(const fmps_amg *a, mps_blob *b, const char *prefix);
mps_status fmps_amg_load(fmps_amg *a, mps_blob *b, const char *prefix, mps_err *e);

/* z = M^-1 r: one V-cycle from z = 0 (forward Gauss-Seidel before, backward
 * after the coarse correction, so M is symmetric positive definite). */
void fmps_amg_apply(fmps_amg *a, const double *r, double *z);

/* The same V-cycle, bit for bit, applied by a team of threads from inside one parallel
 * region (TEAM_VCYCLE in fmps_amg.c), for a CG that keeps the region open around its whole
 * iteration. Before the region, fmps_amg_team_reserve for its thread count (after the
 * hierarchy's setup or reuse); in it, every thread calls fmps_amg_team_begin once, then per
 * V-cycle: fmps_amg_forward_block for each of its own blocks (fmps_amg_team_blocks(n, ...)
 * of the finest n rows), a barrier, then fmps_amg_team_finish, after which its own blocks
 * of z hold M^-1 r (the others' only after a barrier). The forward sweep goes to the
 * hierarchy's own vector, so z may be read by any thread until that barrier. Outside a
 * parallel region one thread does it all. Only for a hierarchy with at least two levels
 * (fmps_amg_team_ready). */
void fmps_amg_team_blocks(size_t n, size_t *lo, size_t *hi);
bool fmps_amg_team_ready(const fmps_amg *a);
mps_status fmps_amg_team_reserve(fmps_amg *a, size_t threads, mps_err *e);
void fmps_amg_team_begin(fmps_amg *a);
void fmps_amg_forward_block(const fmps_amg *a, size_t blk, const double *r);
void fmps_amg_team_finish(fmps_amg *a, const double *r, double *z);

/* Number of levels and unknowns on level l (for tests and logs). */
int fmps_amg_levels(const fmps_amg *a);
size_t fmps_amg_level_size(const fmps_amg *a, int l);

#endif
