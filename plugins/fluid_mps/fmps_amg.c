/* fluid.mps — smoothed-aggregation AMG preconditioner (see fmps_amg.h).
 *
 * Setup, per level (Vanek, Mandel & Brezina 1996):
 *   strength   j is a strong neighbour of i if |a_ij| >= theta sqrt(a_ii a_jj);
 *   aggregates a node with all its strong neighbours still free seeds an aggregate
 *              of itself and them; the rest join the aggregate of their strongest
 *              aggregated neighbour; nodes with no strong neighbour get no coarse
 *              unknown (the smoother alone treats them: they are diagonal-dominated);
 *   P          the piecewise-constant tentative prolongator smoothed by one damped
 *              Jacobi step, P = (I - omega D_F^-1 A_F) P_tent, omega = (4/3) / rho(D^-1 A)
 *              with rho bounded by Gershgorin, A_F = A with its weakest couplings lumped
 *              into the diagonal;
 *   A_c        the Galerkin product P^T A P (symmetric positive definite when A is).
 * The coarsest level (at most FMPS_AMG_DIRECT unknowns) is solved by a dense
 * Cholesky factorisation. Application: one V-cycle, forward Gauss-Seidel before
 * and backward Gauss-Seidel after the coarse correction, which makes the
 * preconditioner symmetric, as CG requires. On the finest level the smoother (and
 * the first Galerkin product) use A_S = A_F, A with its weak couplings lumped into
 * the diagonal (SMOOTHER_FILTER): a V-cycle for a matrix close to A, 2.3x cheaper to
 * sweep; CG itself always uses A.
 *
 * Threads: the Gauss-Seidel sweeps are "hybrid": rows are cut into fixed blocks of
 * FMPS_AMG_BLOCK consecutive rows, each block is swept by one thread, and couplings
 * to other blocks use the values from before the sweep (Jacobi between blocks). The
 * blocks depend on the row count only, never on the thread count, and every other
 * loop writes each entry from one thread with a fixed summation order, so the
 * V-cycle gives bit-identical results for any OMP_NUM_THREADS. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <omp.h>

#include "fmps_amg.h"

/* The per-row and per-block kernels of the V-cycle are called from the serial and the team
 * versions alike; inlined, so that neither pays a call per row. */
#if defined(__GNUC__)
#define AMG_INLINE inline __attribute__((always_inline))
#else
#define AMG_INLINE inline
#endif
#if defined(__GNUC__)
#define TEAM_PHASE __attribute__((noinline))
#else
#define TEAM_PHASE
#endif

/* FMPS_AMG_BLOCK (fmps_amg.h): the smoother's fixed blocks of rows.
 * BLOCK_SCHEDULE: the block loops are scheduled dynamically: a block reads only its own
 * rows' new values, so which thread sweeps it does not change a bit, and 7,200 rows (14
 * full blocks and a stub) split 3,616 / 3,584 instead of static's 4,096 / 3,104.
 * Against 512-row blocks, blocks of 1,024 and 2,048 rows save 1 and 1.5 % of the CG
 * iterations and a single block (serial Gauss-Seidel) 2.5 % (Lobovsky, first 0.1 s), but
 * 7,200 rows cannot be split evenly into them. */
/* Loops over fewer entries than this run on one thread (fork/join would cost more). The
 * result does not depend on it. */
#define FMPS_AMG_PAR_MIN 4096

#define FMPS_AMG_MAX_LEVELS 12
#define FMPS_AMG_DIRECT 120     /* coarsest level solved directly up to this size */
#define FMPS_AMG_DENSE_MAX 1500 /* a stalled coarsening is still solved densely up to this size */
/* Strength threshold. On the PPE's Wendland stencil (re = 2.4 d0) every value in
 * 0.02-0.04 gives the same hierarchy (7,200 -> 800 -> 98 unknowns on the Lobovsky
 * dam break) and 9.3 CG iterations per solve; 0.08 (the textbook 2-D value) keeps
 * more weak links, coarsens by 6 instead of 9 and makes the Galerkin product 2x
 * dearer for the same iteration count. */
#define FMPS_AMG_THETA 0.03
/* Prolongator filter: couplings below 0.05 sqrt(a_ii a_jj) do not smooth P. On the
 * Lobovsky case this halves P (34,600 -> 19,400 entries at 7,200 unknowns) and the
 * Galerkin cost, for 9.35 instead of 9.31 iterations; 0.08 and 0.1 cost 10.1 and 10.8. */
#define FMPS_AMG_FILTER 0.05

typedef struct amg_mat {
    size_t n, ptr_cap, nnz_cap;
    int *ptr, *idx;
    double *val;
} amg_mat;

typedef struct amg_level {
    fmps_csr A;     /* level matrix: the caller's on level 0, own.* below */
    amg_mat own, P; /* coarse matrix storage; prolongation (rows: this level, columns: next) */
    amg_mat R;      /* restriction P^T (rows: next level), so that restriction is a row-wise gather */
    fmps_csr S;     /* the smoother's matrix: A, or A_S (weak couplings lumped) in own storage sm */
    amg_mat sm;
    amg_mat sm_rows; /* scratch of build_smoother_matrix: each row of A_S at A's row start */
    double *diag, *dinv, *sdinv, *x, *b, *r; /* diagonal of A and its inverse; 1 / diagonal of S */
    double *f; /* the team's forward sweep from zero (TEAM_VCYCLE: no thread overwrites it before the backward sweep) */
    int *agg, *dpos; /* aggregate of each row; position of the diagonal in each (sorted) row */
    int *lpos, *hpos; /* each row's entries of S in its own smoother block: [lpos, hpos); dpos: S's diagonal */
    unsigned char *link; /* per entry: LINK_WEAK, LINK_STRONG or LINK_FILTER (strong and kept in A_F) */
    size_t vcap, link_cap;
    double rho; /* Gershgorin bound of rho(D^-1 A): the largest row sum of |D^-1 A| */
} amg_level;

/* What a hierarchy was built from: the finest matrix (a copy, for checkpoints), its
 * rows' ids, the finest prolongator in the build's row order, and id -> build row. */
typedef struct amg_build {
    amg_mat A, P;
    int32_t *id, *row_of_id; /* build row -> id; id -> build row (-1: not an unknown then) */
    size_t id_cap, row_cap, id_count;
    bool valid;
} amg_build;

/* TEAM_WS: one thread's private vectors of the team V-cycle. y[l]: the prolongated x of a
 * team level on the thread's rows and on its halo (the other rows its backward sweep reads). */
typedef struct amg_team_ws {
    double *y[FMPS_AMG_MAX_LEVELS];
    int *halo[FMPS_AMG_MAX_LEVELS], *mark[FMPS_AMG_MAX_LEVELS]; /* halo rows; row -> stamp of the last listing */
    size_t cap[FMPS_AMG_MAX_LEVELS], halo_n[FMPS_AMG_MAX_LEVELS];
    int stamp; /* of the last listing, only ever incremented: fresh marks (0) are never current */
} amg_team_ws;

struct fmps_amg {
    int nlev;
    amg_team_ws *ws; /* per thread of the team (fmps_amg_team_reserve) */
    size_t ws_count;
    amg_build built;
    amg_level lev[FMPS_AMG_MAX_LEVELS];
    amg_mat AP;            /* setup scratch: A P */
    int *mark;             /* setup scratch: column -> position in the row being built */
    size_t mark_cap;
    double *dense;         /* Cholesky factor of the coarsest level (or NULL: smoother only) */
    size_t dense_cap;
    bool direct;
};

/* ---- storage ----------------------------------------------------------------- */
static bool grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap && *p)
        return true;
    size_t c = need + need / 2 + 16;
    void *q = mps_realloc(*p, c * elem);
    if (!q)
        return false;
    *p = q;
    *cap = c;
    return true;
}

static bool mat_reserve(amg_mat *m, size_t n, size_t nnz)
{
    size_t c1 = m->nnz_cap, c2 = m->nnz_cap;
    bool ok = grow((void **)&m->ptr, &m->ptr_cap, n + 1, sizeof(int)) &&
              grow((void **)&m->idx, &c1, nnz, sizeof(int)) && grow((void **)&m->val, &c2, nnz, sizeof(double));
    m->nnz_cap = c1 < c2 ? c1 : c2;
    m->n = n;
    return ok;
}

static void mat_free(amg_mat *m)
{
    mps_free(m->ptr);
    mps_free(m->idx);
    mps_free(m->val);
    memset(m, 0, sizeof *m);
}

static bool level_vectors(amg_level *L, size_t n)
{
    if (n <= L->vcap && L->x)
        return true;
    double **dv[] = {&L->diag, &L->dinv, &L->sdinv, &L->x, &L->b, &L->r, &L->f};
    for (int k = 0; k < 7; k++) {
        mps_free(*dv[k]);
        if (!(*dv[k] = mps_alloc((n + 1) * sizeof(double))))
            return false;
    }
    int **iv[] = {&L->agg, &L->dpos, &L->lpos, &L->hpos};
    for (int k = 0; k < 4; k++) {
        mps_free(*iv[k]);
        if (!(*iv[k] = mps_alloc((n + 1) * sizeof(int))))
            return false;
    }
    L->vcap = n;
    return true;
}

mps_status fmps_amg_create(fmps_amg **out, mps_err *e)
{
    *out = mps_alloc(sizeof **out);
    if (!*out)
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG)");
    return MPS_OK;
}

void fmps_amg_destroy(fmps_amg **pa)
{
    if (!pa || !*pa)
        return;
    fmps_amg *a = *pa;
    for (int l = 0; l < FMPS_AMG_MAX_LEVELS; l++) {
        amg_level *L = &a->lev[l];
        mat_free(&L->own);
        mat_free(&L->P);
        mat_free(&L->R);
        mat_free(&L->sm);
        mat_free(&L->sm_rows);
        mps_free(L->sdinv);
        mps_free(L->diag);
        mps_free(L->dinv);
        mps_free(L->x);
        mps_free(L->b);
        mps_free(L->r);
        mps_free(L->f);
        mps_free(L->agg);
        mps_free(L->dpos);
        mps_free(L->lpos);
        mps_free(L->hpos);
        mps_free(L->link);
    }
    for (size_t t = 0; t < a->ws_count; t++)
        for (int l = 0; l < FMPS_AMG_MAX_LEVELS; l++) {
            mps_free(a->ws[t].y[l]);
            mps_free(a->ws[t].halo[l]);
            mps_free(a->ws[t].mark[l]);
        }
    mps_free(a->ws);
    mat_free(&a->AP);
    mat_free(&a->built.A);
    mat_free(&a->built.P);
    mps_free(a->built.id);
    mps_free(a->built.row_of_id);
    mps_free(a->mark);
    mps_free(a->dense);
    mps_free(a);
    *pa = NULL;
}

int fmps_amg_levels(const fmps_amg *a) { return a->nlev; }
size_t fmps_amg_level_size(const fmps_amg *a, int l) { return l < a->nlev ? a->lev[l].A.n : 0; }

static bool reset_marks(fmps_amg *a, size_t n)
{
    if (!grow((void **)&a->mark, &a->mark_cap, n, sizeof(int)))
        return false;
    for (size_t k = 0; k < n; k++)
        a->mark[k] = -1;
    return true;
}

/* ---- setup ------------------------------------------------------------------- */
static size_t block_count(size_t n) { return (n + FMPS_AMG_BLOCK - 1) / FMPS_AMG_BLOCK; }

/* Diagonal of A and its inverse; false if a diagonal entry is missing or not positive
 * (rows are sorted by column, with one diagonal entry). Row-parallel: each row is written by
 * one thread, so the result does not depend on the thread count (as for the smoother's
 * matrix and spans below: the per-step part of a kept hierarchy, fmps_amg_reuse). */
static AMG_INLINE bool diag_row(amg_level *L, size_t i)
{
    const int *ptr = L->A.ptr, *idx = L->A.idx;
    const double *val = L->A.val;
    int k = ptr[i], end = ptr[i + 1];
    while (k < end && (size_t)idx[k] < i)
        k++;
    if (k == end || (size_t)idx[k] != i || !(val[k] > 0.0))
        return false;
    L->diag[i] = val[k];
    L->dinv[i] = 1.0 / val[k];
    return true;
}

static bool level_diagonal(amg_level *L)
{
    bool ok = true;
#pragma omp parallel for schedule(static) reduction(&& : ok) if (L->A.n > FMPS_AMG_PAR_MIN)
    for (size_t i = 0; i < L->A.n; i++)
        ok = diag_row(L, i) && ok;
    return ok;
}

/* SMOOTHER_FILTER. The finest level's smoother sweeps A_S: A with the couplings below
 * filter sqrt(a_ii a_jj) lumped into the diagonal (row sums kept, as for the prolongator's
 * A_F; lumping keeps A_S close to A on smooth vectors, where dropping without lumping
 * shifts the diagonal: 20.1 instead of 14.4 CG iterations). On the PPE's HL-Wendland
 * stencil (re = 2.4 d0) the pairs at 2 d0 and sqrt(5) d0 are 12 of a row's 20 couplings but
 * 1.9 % of its weight: each sweep touches 2.3x fewer entries, for 15 % more CG iterations
 * and 15 % fewer instructions in the solve (docs/performance-fluid.md). The V-cycle is then a
 * V-cycle for A_S with A's Galerkin coarse matrices; it stays symmetric positive definite
 * (a valid CG preconditioner for A) because the forward and backward sweeps are each
 * other's transpose, M + M^T - A_S = D_S + |A_S offblock| is positive definite (A_S stays
 * diagonally dominant like A: lumping moves only weight the row sum already holds; a row
 * whose lumped diagonal would not be positive keeps a_ii) and the coarse correction is
 * positive semi-definite. Symmetric: the drop test is symmetric in i, j. */
#define FMPS_AMG_SMOOTH_FILTER FMPS_AMG_FILTER /* the same A_F as the prolongator's */
static double smoother_filter(int level)
{
    /* Coarse levels unfiltered: filtering them too (0.05) saved 0.5 % of the run's
     * instructions, not worth a second rule. */
    return level == 0 ? FMPS_AMG_SMOOTH_FILTER : 0.0;
}

/* A_S, row-parallel in one pass over A: each row is filtered into the scratch at A's row
 * start (a row of A_S is never longer than A's), its length counted, then the rows are
 * moved together behind the row pointers (a serial prefix sum of n lengths). Each row is
 * written by one thread: the same matrix for any thread count. */
static AMG_INLINE void filter_row(amg_level *L, double f2, size_t i)
{
    const int *ap = L->A.ptr, *ai = L->A.idx;
    const double *av = L->A.val, *diag = L->diag;
    int *ti = L->sm_rows.idx;
    double *tv = L->sm_rows.val;
    double f2_di = f2 * diag[i], lumped = 0.0;
    int pos = ap[i], dk = -1;
    for (int k = ap[i]; k < ap[i + 1]; k++) {
        size_t j = (size_t)ai[k];
        double a = av[k];
        if (j != i && a * a < f2_di * diag[j]) {
            lumped += a;
            continue;
        }
        if (j == i)
            dk = pos;
        ti[pos] = (int)j;
        tv[pos++] = a;
    }
    if (tv[dk] + lumped > 0.0)
        tv[dk] += lumped;
    L->sm.ptr[i + 1] = pos - ap[i];
}

static AMG_INLINE void move_row(amg_level *L, size_t i)
{
    const int *sp = L->sm.ptr;
    size_t len = (size_t)(sp[i + 1] - sp[i]), from = (size_t)L->A.ptr[i];
    memcpy(L->sm.idx + sp[i], L->sm_rows.idx + from, len * sizeof(int));
    memcpy(L->sm.val + sp[i], L->sm_rows.val + from, len * sizeof(double));
}

static void prefix_rows(int *sp, size_t n)
{
    sp[0] = 0;
    for (size_t i = 0; i < n; i++)
        sp[i + 1] += sp[i];
}

/* 1 / diagonal of S, position of the diagonal and the span of row i's own smoother block. */
static AMG_INLINE void span_row(amg_level *L, size_t i)
{
    const fmps_csr *S = &L->S;
    size_t lo = i / FMPS_AMG_BLOCK * FMPS_AMG_BLOCK, hi = lo + FMPS_AMG_BLOCK;
    int k = S->ptr[i], end = S->ptr[i + 1];
    while (k < end && (size_t)S->idx[k] < lo)
        k++;
    L->lpos[i] = k;
    while (k < end && (size_t)S->idx[k] < i)
        k++;
    L->dpos[i] = k;
    L->sdinv[i] = 1.0 / S->val[k];
    while (k < end && (size_t)S->idx[k] < hi)
        k++;
    L->hpos[i] = k;
}

static bool reserve_smoother_matrix(amg_level *L)
{
    size_t n = L->A.n, nnz = (size_t)L->A.ptr[n];
    if (!mat_reserve(&L->sm, n, nnz) || !mat_reserve(&L->sm_rows, n, nnz))
        return false;
    L->S = (fmps_csr){.n = n, .ptr = L->sm.ptr, .idx = L->sm.idx, .val = L->sm.val};
    return true;
}

/* A_S's rows (count, prefix, fill) by the threads of the enclosing parallel region
 * (orphaned work-sharing: build_smoother_matrix and refresh_finest each call it from
 * their own region). */
static void fill_smoother_rows(amg_level *L, double f2, size_t n)
{
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; i++)
        filter_row(L, f2, i);
#pragma omp single
    prefix_rows(L->sm.ptr, n);
#pragma omp for schedule(static)
    for (size_t i = 0; i < n; i++)
        move_row(L, i);
}

static bool build_smoother_matrix(amg_level *L, double filter)
{
    if (!(filter > 0.0)) {
        L->S = L->A;
        return true;
    }
    if (!reserve_smoother_matrix(L))
        return false;
    size_t n = L->A.n;
#pragma omp parallel if (n > FMPS_AMG_PAR_MIN)
    fill_smoother_rows(L, filter * filter, n);
    return true;
}

/* The smoother on S: A_S and the rows' spans. */
static bool smoother_setup(amg_level *L, int level)
{
    if (!build_smoother_matrix(L, smoother_filter(level)))
        return false;
#pragma omp parallel for schedule(static) if (L->S.n > FMPS_AMG_PAR_MIN)
    for (size_t i = 0; i < L->S.n; i++)
        span_row(L, i);
    return true;
}

/* REFRESH_FINEST: what a kept hierarchy redoes per step on the finest level (fmps_amg_reuse):
 * the diagonal, A_S and the spans, as level_diagonal and smoother_setup do them, in one
 * parallel region (three forks and joins per step fewer). *ok: a positive diagonal. */
static bool refresh_finest(amg_level *L, bool *ok)
{
    size_t n = L->A.n;
    const double filter = smoother_filter(0), f2 = filter * filter;
    bool filtered = filter > 0.0, diag_ok = true;
    if (filtered && !reserve_smoother_matrix(L))
        return false;
    if (!filtered)
        L->S = L->A;
#pragma omp parallel if (n > FMPS_AMG_PAR_MIN)
    {
#pragma omp for schedule(static) reduction(&& : diag_ok)
        for (size_t i = 0; i < n; i++)
            diag_ok = diag_row(L, i) && diag_ok;
        if (diag_ok && filtered)
            fill_smoother_rows(L, f2, n);
        if (diag_ok) {
#pragma omp for schedule(static)
            for (size_t i = 0; i < n; i++)
                span_row(L, i);
        }
    }
    *ok = diag_ok;
    return true;
}

enum { LINK_WEAK, LINK_STRONG, LINK_FILTER, LINK_DIAG };

/* Classify every entry once per setup (aggregation and the prolongator read the class
 * several times per entry), and take the row sums of |D^-1 A| for omega on the way.
 * FMPS_AMG_FILTER > FMPS_AMG_THETA, so every kept entry of A_F is also strong. */
static bool classify_links(amg_level *L)
{
    const fmps_csr *A = &L->A;
    if (!grow((void **)&L->link, &L->link_cap, (size_t)A->ptr[A->n] + 1, 1))
        return false;
    const double th2 = FMPS_AMG_THETA * FMPS_AMG_THETA, f2 = FMPS_AMG_FILTER * FMPS_AMG_FILTER;
    double rho = 0.0;
    for (size_t i = 0; i < A->n; i++) {
        double abs_sum = 0.0, th2_di = th2 * L->diag[i], f2_di = f2 * L->diag[i];
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++) {
            size_t j = (size_t)A->idx[k];
            double a = A->val[k], a2 = a * a, dj = L->diag[j];
            abs_sum += fabs(a);
            L->link[k] = j == i ? LINK_DIAG : a2 >= f2_di * dj ? LINK_FILTER : a2 >= th2_di * dj ? LINK_STRONG : LINK_WEAK;
        }
        rho = fmax(rho, abs_sum * L->dinv[i]);
    }
    L->rho = rho;
    return true;
}

static bool is_strong(const amg_level *L, size_t i, int k)
{
    (void)i;
    return L->link[k] == LINK_STRONG || L->link[k] == LINK_FILTER;
}

/* Pass 1: seeds whose strong neighbours are all free. Returns the aggregate count. */
static size_t aggregate_seeds(amg_level *L)
{
    const fmps_csr *A = &L->A;
    size_t nc = 0;
    for (size_t i = 0; i < A->n; i++)
        L->agg[i] = -1;
    for (size_t i = 0; i < A->n; i++) {
        if (L->agg[i] != -1)
            continue;
        bool free_nbhd = true, any = false;
        for (int k = A->ptr[i]; k < A->ptr[i + 1] && free_nbhd; k++)
            if (is_strong(L, i, k)) {
                any = true;
                free_nbhd = L->agg[A->idx[k]] == -1;
            }
        if (!any) {
            L->agg[i] = -2; /* no strong neighbour: no coarse unknown */
            continue;
        }
        if (!free_nbhd)
            continue;
        L->agg[i] = (int)nc;
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++)
            if (is_strong(L, i, k))
                L->agg[A->idx[k]] = (int)nc;
        nc++;
    }
    return nc;
}

/* Pass 2: every node left joins the aggregate of its strongest aggregated neighbour
 * (one exists: otherwise pass 1 would have made the node a seed). */
static size_t aggregate(amg_level *L)
{
    const fmps_csr *A = &L->A;
    size_t nc = aggregate_seeds(L);
    for (size_t i = 0; i < A->n; i++) {
        if (L->agg[i] != -1)
            continue;
        double best = -1.0;
        int join = -1;
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++) {
            int g = L->agg[A->idx[k]];
            double s = fabs(A->val[k]);
            if (g >= 0 && is_strong(L, i, k) && s > best) {
                best = s;
                join = g;
            }
        }
        L->agg[i] = join >= 0 ? join : (int)nc++; /* a singleton if no neighbour qualifies */
    }
    return nc;
}

/* omega = (4/3) / rho(D^-1 A), rho bounded above by the largest row sum of |D^-1 A|. */
static double jacobi_omega(const amg_level *L) { return L->rho > 0.0 ? (4.0 / 3.0) / L->rho : 0.0; }

/* P = (I - omega D_F^-1 A_F) P_tent, A_F = A without its weakest couplings, which are
 * lumped into the diagonal (row sums kept, so constants are still interpolated exactly):
 * row i has an entry in its own aggregate and in those of its kept neighbours. omega comes
 * from A's Gershgorin bound, which is never below A_F's for an M-matrix (equal on rows
 * with zero sum), so the smoothing stays damped. */
static bool build_prolongation(fmps_amg *a, amg_level *L, size_t nc)
{
    const fmps_csr *A = &L->A;
    amg_mat *P = &L->P;
    double omega = jacobi_omega(L);
    if (!mat_reserve(P, A->n, (size_t)A->ptr[A->n]) || !reset_marks(a, nc))
        return false;
    int pos = 0;
    for (size_t i = 0; i < A->n; i++) {
        int start = pos;
        P->ptr[i] = pos;
        double dF = 0.0; /* diagonal of A_F: a_ii plus the dropped (negative) couplings */
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++)
            if (L->link[k] != LINK_FILTER)
                dF += A->val[k];
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++) {
            size_t j = (size_t)A->idx[k];
            int g = L->agg[j];
            if (g < 0 || L->link[k] < LINK_FILTER)
                continue;
            double w = j == i ? 1.0 - omega : -omega * A->val[k] / dF;
            if (a->mark[g] < start) {
                a->mark[g] = pos;
                P->idx[pos] = g;
                P->val[pos++] = w;
            } else
                P->val[a->mark[g]] += w;
        }
    }
    P->ptr[A->n] = pos;
    return true;
}

/* R = P^T (nc rows). */
static bool transpose(fmps_amg *a, const amg_mat *P, amg_mat *R, size_t nc)
{
    size_t nnz = (size_t)P->ptr[P->n];
    if (!mat_reserve(R, nc, nnz))
        return false;
    memset(R->ptr, 0, (nc + 1) * sizeof(int));
    for (size_t k = 0; k < nnz; k++)
        R->ptr[P->idx[k] + 1]++;
    for (size_t c = 0; c < nc; c++)
        R->ptr[c + 1] += R->ptr[c];
    int *fill = a->mark; /* nc entries, reset afterwards by the caller */
    for (size_t c = 0; c < nc; c++)
        fill[c] = R->ptr[c];
    for (size_t i = 0; i < P->n; i++)
        for (int k = P->ptr[i]; k < P->ptr[i + 1]; k++) {
            int c = P->idx[k], at = fill[c]++;
            R->idx[at] = (int)i;
            R->val[at] = P->val[k];
        }
    return true;
}

/* C = X Y (X: rows x inner as CSR with column indices into Y's rows; Y: CSR with nc columns). */
static bool sparse_product(fmps_amg *a, size_t rows, const int *xp, const int *xi, const double *xv,
                           const amg_mat *Y, size_t nc, amg_mat *C)
{
    if (!mat_reserve(C, rows, C->nnz_cap > 0 ? C->nnz_cap : 16 * rows + 16) || !reset_marks(a, nc))
        return false;
    const int *yp = Y->ptr, *yi = Y->idx;
    const double *yv = Y->val;
    int *mark = a->mark, pos = 0;
    for (size_t i = 0; i < rows; i++) {
        int start = pos;
        C->ptr[i] = pos;
        if ((size_t)pos + nc > C->nnz_cap && !mat_reserve(C, rows, (size_t)pos + nc)) /* a row has <= nc entries */
            return false;
        /* Locals: the stores into C's arrays could alias Y's and the marks for the compiler,
         * which would reload every loop bound and base pointer after each store. */
        int *ci = C->idx;
        double *cv = C->val;
        for (int k = xp[i], kend = xp[i + 1]; k < kend; k++) {
            int j = xi[k];
            double x = xv[k];
            for (int l = yp[j], lend = yp[j + 1]; l < lend; l++) {
                int c = yi[l], m = mark[c];
                if (m < start) {
                    mark[c] = pos;
                    ci[pos] = c;
                    cv[pos++] = x * yv[l];
                } else
                    cv[m] += x * yv[l];
            }
        }
    }
    C->ptr[rows] = pos;
    return true;
}

/* Insertion sort of each row by column (coarse rows hold a few dozen entries): the
 * smoother's split into lower and upper parts needs sorted rows. */
static void sort_rows(amg_mat *M)
{
    for (size_t i = 0; i < M->n; i++)
        for (int k = M->ptr[i] + 1; k < M->ptr[i + 1]; k++) {
            int c = M->idx[k], l = k - 1;
            double v = M->val[k];
            for (; l >= M->ptr[i] && M->idx[l] > c; l--) {
                M->idx[l + 1] = M->idx[l];
                M->val[l + 1] = M->val[l];
            }
            M->idx[l + 1] = c;
            M->val[l + 1] = v;
        }
}

/* Next level's matrix A_c = P^T (A P). */
static bool galerkin(fmps_amg *a, amg_level *L, amg_level *next, size_t nc)
{
    amg_mat *AP = &a->AP;
    const fmps_csr *G = &L->S; /* the matrix the smoother sweeps: the V-cycle is one for A_S */
    if (!transpose(a, &L->P, &L->R, nc) ||
        !sparse_product(a, L->A.n, G->ptr, G->idx, G->val, &L->P, nc, AP) ||
        !sparse_product(a, nc, L->R.ptr, L->R.idx, L->R.val, AP, nc, &next->own))
        return false;
    sort_rows(&next->own);
    next->A = (fmps_csr){.n = nc, .ptr = next->own.ptr, .idx = next->own.idx, .val = next->own.val};
    return true;
}

/* Dense Cholesky of the coarsest matrix; false if it is not positive definite. */
static bool factor_dense(fmps_amg *a, const fmps_csr *A, bool *ok)
{
    size_t n = A->n;
    if (!grow((void **)&a->dense, &a->dense_cap, n * n, sizeof(double)))
        return false;
    double *M = a->dense;
    memset(M, 0, n * n * sizeof(double));
    for (size_t i = 0; i < n; i++)
        for (int k = A->ptr[i]; k < A->ptr[i + 1]; k++)
            M[i * n + (size_t)A->idx[k]] += A->val[k];
    for (size_t j = 0; j < n; j++) {
        double d = M[j * n + j];
        for (size_t k = 0; k < j; k++)
            d -= M[j * n + k] * M[j * n + k];
        if (!(d > 0.0)) {
            *ok = false;
            return true;
        }
        d = sqrt(d);
        M[j * n + j] = d;
        for (size_t i = j + 1; i < n; i++) {
            double s = M[i * n + j];
            for (size_t k = 0; k < j; k++)
                s -= M[i * n + k] * M[j * n + k];
            M[i * n + j] = s / d;
        }
    }
    return true;
}

static mps_status build_levels(fmps_amg *a, const fmps_csr *A, bool *ok, mps_err *e)
{
    *ok = true;
    a->nlev = 1;
    a->lev[0].A = *A;
    for (int l = 0;; l++) {
        amg_level *L = &a->lev[l];
        size_t n = L->A.n;
        if (!level_vectors(L, n))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG level %d)", l);
        if (!level_diagonal(L)) {
            *ok = false;
            return MPS_OK;
        }
        if (!smoother_setup(L, l) || !classify_links(L))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG level %d)", l);
        size_t nc = n > FMPS_AMG_DIRECT && l + 1 < FMPS_AMG_MAX_LEVELS ? aggregate(L) : 0;
        if (nc == 0 || 10 * nc > 9 * n) { /* small enough, or coarsening stalls: coarsest level */
            a->direct = n <= FMPS_AMG_DENSE_MAX;
            if (a->direct && !factor_dense(a, &L->A, ok))
                return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG coarse factor)");
            return MPS_OK;
        }
        if (!build_prolongation(a, L, nc) || !galerkin(a, L, &a->lev[l + 1], nc))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG level %d)", l + 1);
        a->nlev = l + 2;
    }
}

/* ---- reuse across matrices ----------------------------------------------------- */
static bool copy_mat(amg_mat *dst, const int *ptr, const int *idx, const double *val, size_t n)
{
    size_t nnz = (size_t)ptr[n];
    if (!mat_reserve(dst, n, nnz))
        return false;
    memcpy(dst->ptr, ptr, (n + 1) * sizeof(int));
    memcpy(dst->idx, idx, nnz * sizeof(int));
    memcpy(dst->val, val, nnz * sizeof(double));
    return true;
}

/* Keep the build's finest matrix, ids, prolongator and the id -> row map. */
static bool remember_build(fmps_amg *a, const fmps_csr *A, const int32_t *row_id, size_t id_count)
{
    amg_build *B = &a->built;
    size_t n = A->n, ids = row_id ? id_count : n;
    if (!copy_mat(&B->A, A->ptr, A->idx, A->val, n) || !grow((void **)&B->id, &B->id_cap, n + 1, sizeof(int32_t)) ||
        !grow((void **)&B->row_of_id, &B->row_cap, ids + 1, sizeof(int32_t)))
        return false;
    for (size_t k = 0; k < ids; k++)
        B->row_of_id[k] = -1;
    for (size_t u = 0; u < n; u++) {
        B->id[u] = row_id ? row_id[u] : (int32_t)u;
        if (B->id[u] >= 0 && (size_t)B->id[u] < ids)
            B->row_of_id[B->id[u]] = (int32_t)u;
    }
    B->id_count = ids;
    const amg_mat *P = &a->lev[0].P;
    return a->nlev < 2 || copy_mat(&B->P, P->ptr, P->idx, P->val, P->n);
}

mps_status fmps_amg_setup(fmps_amg *a, const fmps_csr *A, const int32_t *row_id, size_t id_count, bool *ok,
                          mps_err *e)
{
    a->built.valid = false;
    MPS_TRY(build_levels(a, A, ok, e));
    if (!*ok)
        return MPS_OK;
    if (!remember_build(a, A, row_id, id_count))
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG build copy)");
    a->built.valid = true;
    return MPS_OK;
}

/* The finest prolongator for the new rows: row u copies the build row of its id. */
static bool remap_prolongation(fmps_amg *a, const int32_t *row_id, size_t n, size_t *mapped)
{
    const amg_build *B = &a->built;
    amg_mat *P = &a->lev[0].P;
    if (!mat_reserve(P, n, (size_t)B->P.ptr[B->P.n] + 1))
        return false;
    int pos = 0;
    size_t found = 0;
    for (size_t u = 0; u < n; u++) {
        P->ptr[u] = pos;
        int32_t id = row_id ? row_id[u] : (int32_t)u;
        int32_t r = id >= 0 && (size_t)id < B->id_count ? B->row_of_id[id] : -1;
        if (r < 0)
            continue;
        found++;
        int lo = B->P.ptr[r], cnt = B->P.ptr[r + 1] - lo;
        if ((size_t)(pos + cnt) > P->nnz_cap && !mat_reserve(P, n, 2 * ((size_t)pos + (size_t)cnt)))
            return false;
        memcpy(P->idx + pos, B->P.idx + lo, (size_t)cnt * sizeof(int));
        memcpy(P->val + pos, B->P.val + lo, (size_t)cnt * sizeof(double));
        pos += cnt;
    }
    P->ptr[n] = pos;
    *mapped = found;
    return true;
}

mps_status fmps_amg_reuse(fmps_amg *a, const fmps_csr *A, const int32_t *row_id, size_t *mapped, bool *ok,
                          mps_err *e)
{
    *ok = false;
    *mapped = 0;
    if (!a->built.valid || a->nlev < 2)
        return MPS_OK;
    amg_level *L = &a->lev[0];
    L->A = *A;
    if (!level_vectors(L, A->n) || !remap_prolongation(a, row_id, A->n, mapped) ||
        !reset_marks(a, a->lev[1].A.n) || !transpose(a, &L->P, &L->R, a->lev[1].A.n))
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG reuse)");
    if (!refresh_finest(L, ok))
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG reuse)");
    return MPS_OK;
}

/* ---- checkpoint ------------------------------------------------------------------ */
static mps_status put_tagged(mps_blob *b, const char *prefix, const char *name, const void *data, size_t nbytes)
{
    char tag[128];
    snprintf(tag, sizeof tag, "%s.%s", prefix, name);
    return mps_blob_put(b, tag, data, nbytes);
}

static mps_status get_tagged(mps_blob *b, const char *prefix, const char *name, void *data, size_t nbytes)
{
    char tag[128];
    snprintf(tag, sizeof tag, "%s.%s", prefix, name);
    return mps_blob_get(b, tag, data, nbytes);
}

mps_status fmps_amg_save(const fmps_amg *a, mps_blob *b, const char *prefix)
{
    const amg_build *B = &a->built;
    uint64_t size[3] = {B->valid, B->valid ? B->A.n : 0, B->valid ? (uint64_t)B->id_count : 0};
    MPS_TRY(put_tagged(b, prefix, "size", size, sizeof size));
    if (!B->valid)
        return MPS_OK;
    size_t n = B->A.n, nnz = (size_t)B->A.ptr[n];
    MPS_TRY(put_tagged(b, prefix, "ptr", B->A.ptr, (n + 1) * sizeof(int)));
    MPS_TRY(put_tagged(b, prefix, "idx", B->A.idx, nnz * sizeof(int)));
    MPS_TRY(put_tagged(b, prefix, "val", B->A.val, nnz * sizeof(double)));
    return put_tagged(b, prefix, "id", B->id, n * sizeof(int32_t));
}

/* The saved matrix is checked for the structure setup relies on (sorted rows with a
 * diagonal are checked by the setup itself; here: indices in range). */
static bool saved_matrix_sane(const amg_mat *M)
{
    if (M->ptr[0] != 0)
        return false;
    for (size_t i = 0; i < M->n; i++) {
        if (M->ptr[i + 1] < M->ptr[i])
            return false;
        for (int k = M->ptr[i]; k < M->ptr[i + 1]; k++)
            if (M->idx[k] < 0 || (size_t)M->idx[k] >= M->n)
                return false;
    }
    return true;
}

mps_status fmps_amg_load(fmps_amg *a, mps_blob *b, const char *prefix, mps_err *e)
{
    uint64_t size[3];
    a->built.valid = false;
    MPS_TRY(get_tagged(b, prefix, "size", size, sizeof size));
    if (!size[0])
        return MPS_OK;
    size_t n = (size_t)size[1], ids = (size_t)size[2];
    amg_mat M = {0};
    int32_t *id = NULL;
    mps_status st = MPS_OK;
    if (!mat_reserve(&M, n, 1) || !(id = mps_alloc((n + 1) * sizeof(int32_t))))
        st = mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG checkpoint)");
    if (st == MPS_OK)
        st = get_tagged(b, prefix, "ptr", M.ptr, (n + 1) * sizeof(int));
    size_t nnz = st == MPS_OK ? (size_t)M.ptr[n] : 0;
    if (st == MPS_OK && !mat_reserve(&M, n, nnz + 1))
        st = mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG checkpoint)");
    if (st == MPS_OK)
        st = get_tagged(b, prefix, "idx", M.idx, nnz * sizeof(int));
    if (st == MPS_OK)
        st = get_tagged(b, prefix, "val", M.val, nnz * sizeof(double));
    if (st == MPS_OK)
        st = get_tagged(b, prefix, "id", id, n * sizeof(int32_t));
    if (st == MPS_OK && !saved_matrix_sane(&M))
        st = mps_err_set(e, MPS_ERR_INPUT, "fluid.mps: the checkpoint's AMG matrix is corrupt");
    bool ok = true;
    fmps_csr A = {.n = n, .ptr = M.ptr, .idx = M.idx, .val = M.val};
    if (st == MPS_OK)
        st = fmps_amg_setup(a, &A, id, ids, &ok, e); /* copies M and id into the build record */
    if (st == MPS_OK && a->built.valid) { /* the finest level must not point at M, freed below */
        amg_level *L0 = &a->lev[0];
        L0->A = (fmps_csr){.n = n, .ptr = a->built.A.ptr, .idx = a->built.A.idx, .val = a->built.A.val};
        if (L0->S.val == M.val) /* an unfiltered smoother sweeps A itself */
            L0->S = L0->A;
    }
    mat_free(&M);
    mps_free(id);
    return st;
}

/* ---- application ------------------------------------------------------------- */
/* SERIAL_SMALL: a loop of a level of at most FMPS_AMG_PAR_MIN rows, or one inside a team
 * (the coarse levels in the team's single, COARSE_SINGLE), runs as a plain loop: a
 * parallel region with a false if clause still costs libgomp a team of one per loop. */
static bool amg_parallel(size_t n) { return n > FMPS_AMG_PAR_MIN && !omp_in_parallel(); }

/* Forward Gauss-Seidel from x = 0 on one block: x_j = 0 for j > i and outside the
 * block, so only the block's strict lower part is touched: x = (D + L_B)^-1 b. */
static AMG_INLINE void forward_block(const amg_level *L, size_t blk, const double *b, double *x)
{
    const fmps_csr *A = &L->S;
    const int *lpos = L->lpos, *dpos = L->dpos, *idx = A->idx;
    const double *val = A->val, *sdinv = L->sdinv;
    size_t lo = blk * FMPS_AMG_BLOCK, hi = lo + FMPS_AMG_BLOCK < A->n ? lo + FMPS_AMG_BLOCK : A->n;
    for (size_t i = lo; i < hi; i++) {
        double s = b[i];
        for (int k = lpos[i]; k < dpos[i]; k++)
            s -= val[k] * x[idx[k]];
        x[i] = s * sdinv[i];
    }
}

static void gs_forward_from_zero(const amg_level *L, const double *b, double *x)
{
    size_t n = L->S.n, nb = block_count(n);
    if (!amg_parallel(n)) {
        for (size_t blk = 0; blk < nb; blk++)
            forward_block(L, blk, b, x);
        return;
    }
#pragma omp parallel for schedule(dynamic, 1) /* see BLOCK_SCHEDULE */
    for (size_t blk = 0; blk < nb; blk++)
        forward_block(L, blk, b, x);
}

/* r = b - A x after the forward sweep: the block's lower part and diagonal cancel b, so
 * r_i = -(sum over the entries left of the block and right of the diagonal) a_ij x_j. */
static AMG_INLINE void residual_rows(const amg_level *L, const double *x, double *r, size_t lo, size_t hi)
{
    const fmps_csr *A = &L->S;
    for (size_t i = lo; i < hi; i++) {
        double s = 0.0;
        for (int k = A->ptr[i]; k < L->lpos[i]; k++)
            s -= A->val[k] * x[A->idx[k]];
        for (int k = L->dpos[i] + 1; k < A->ptr[i + 1]; k++)
            s -= A->val[k] * x[A->idx[k]];
        r[i] = s;
    }
}

static void residual_after_forward(const amg_level *L, const double *x, double *r)
{
    size_t n = L->S.n;
    if (!amg_parallel(n)) {
        residual_rows(L, x, r, 0, n);
        return;
    }
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
        residual_rows(L, x, r, i, i + 1);
}

/* b_i minus the couplings of row i to other blocks, from the x before the sweep. */
static AMG_INLINE double backward_offblock(const amg_level *L, const double *b, const double *x, size_t i)
{
    const fmps_csr *A = &L->S;
    double s = b[i];
    for (int k = A->ptr[i]; k < L->lpos[i]; k++)
        s -= A->val[k] * x[A->idx[k]];
    for (int k = L->hpos[i]; k < A->ptr[i + 1]; k++)
        s -= A->val[k] * x[A->idx[k]];
    return s;
}

/* The backward sweep of one block: x_i += (t_i - sum over the block a_ij x_j) / a_ii from
 * the last row up (t: backward_offblock of the block's rows, indexed from its first row). */
static AMG_INLINE void backward_block(const amg_level *L, size_t blk, const double *t, double *x)
{
    const fmps_csr *A = &L->S;
    size_t lo = blk * FMPS_AMG_BLOCK, hi = lo + FMPS_AMG_BLOCK < A->n ? lo + FMPS_AMG_BLOCK : A->n;
    for (size_t i = hi; i-- > lo;) {
        double s = t[i - lo];
        for (int k = L->lpos[i]; k < L->hpos[i]; k++)
            s -= A->val[k] * x[A->idx[k]];
        x[i] += s * L->sdinv[i];
    }
}

/* Backward Gauss-Seidel, block by block: x += (D + U_B)^-1 (b - A x), the transpose of
 * the forward sweep (which keeps the V-cycle symmetric). The couplings to other blocks
 * are taken first from the x before the sweep (into t), so no block reads a value
 * another thread is writing. */
static void gs_backward(const amg_level *L, const double *b, double *x, double *t)
{
    size_t n = L->S.n, nb = block_count(n);
    if (!amg_parallel(n)) {
        for (size_t i = 0; i < n; i++)
            t[i] = backward_offblock(L, b, x, i);
        for (size_t blk = 0; blk < nb; blk++)
            backward_block(L, blk, t + blk * FMPS_AMG_BLOCK, x);
        return;
    }
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++)
        t[i] = backward_offblock(L, b, x, i);
#pragma omp parallel for schedule(dynamic, 1) /* see BLOCK_SCHEDULE */
    for (size_t blk = 0; blk < nb; blk++)
        backward_block(L, blk, t + blk * FMPS_AMG_BLOCK, x);
}

static void dense_solve(const fmps_amg *a, size_t n, const double *b, double *x)
{
    const double *M = a->dense;
    for (size_t i = 0; i < n; i++) {
        double s = b[i];
        for (size_t k = 0; k < i; k++)
            s -= M[i * n + k] * x[k];
        x[i] = s / M[i * n + i];
    }
    for (size_t i = n; i-- > 0;) {
        double s = x[i];
        for (size_t k = i + 1; k < n; k++)
            s -= M[k * n + i] * x[k];
        x[i] = s / M[i * n + i];
    }
}

/* Coarse entry c of R r with R = P^T stored by coarse rows: summed over fine rows in
 * ascending order, by one thread. */
static AMG_INLINE double restrict_row(const amg_level *L, const double *r, size_t c)
{
    const amg_mat *R = &L->R;
    double s = 0.0;
    for (int k = R->ptr[c]; k < R->ptr[c + 1]; k++)
        s += R->val[k] * r[R->idx[k]];
    return s;
}

static void restrict_residual(const amg_level *L, const double *r, double *bc)
{
    if (!amg_parallel(L->A.n)) {
        for (size_t c = 0; c < L->R.n; c++)
            bc[c] = restrict_row(L, r, c);
        return;
    }
#pragma omp parallel for schedule(static)
    for (size_t c = 0; c < L->R.n; c++)
        bc[c] = restrict_row(L, r, c);
}

/* Row i of P x_c. */
static AMG_INLINE double prolongate_row(const amg_level *L, const double *xc, size_t i)
{
    const amg_mat *P = &L->P;
    double s = 0.0;
    for (int k = P->ptr[i]; k < P->ptr[i + 1]; k++)
        s += P->val[k] * xc[P->idx[k]];
    return s;
}

static void prolongate_add(const amg_level *L, const double *xc, double *x)
{
    if (!amg_parallel(L->A.n)) {
        for (size_t i = 0; i < L->A.n; i++)
            x[i] += prolongate_row(L, xc, i);
        return;
    }
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < L->A.n; i++)
        x[i] += prolongate_row(L, xc, i);
}

static void vcycle(fmps_amg *a, int l, const double *b, double *x)
{
    amg_level *L = &a->lev[l];
    size_t n = L->A.n;
    if (l == a->nlev - 1 && a->direct) {
        dense_solve(a, n, b, x);
        return;
    }
    gs_forward_from_zero(L, b, x);
    if (l < a->nlev - 1) {
        amg_level *C = &a->lev[l + 1];
        residual_after_forward(L, x, L->r);
        restrict_residual(L, L->r, C->b);
        vcycle(a, l + 1, C->b, C->x);
        prolongate_add(L, C->x, x);
    }
    gs_backward(L, b, x, L->r); /* the residual is consumed: r is the sweep's scratch */
}

void fmps_amg_apply(fmps_amg *a, const double *r, double *z) { vcycle(a, 0, r, z); }

/* ---- application by a team of threads (TEAM_VCYCLE) ---------------------------
 * The same V-cycle, bit for bit, for a caller that keeps one parallel region open
 * around its whole CG iteration: each thread sweeps the same contiguous share of a
 * team level's blocks in every phase, and the phases are separated by barriers instead
 * of a fork and a join per loop. Team levels: the finest, and any other but the last
 * with more than FMPS_AMG_PAR_MIN rows. Per V-cycle on the Lobovsky case (7,200 ->
 * 800 -> 95 rows) there are 4 barriers: after the forward sweep (the caller's), after the
 * residual, after the restriction (split among the threads) and after the coarse levels:
 * * COARSE_SINGLE: the levels below the last team level are run by one thread of the team
 *   (`omp single`). Run by every thread into private vectors instead (no barrier after
 *   them), the Courant-0.4 Lobovsky run with two threads took 13.7-15.7 s against
 *   11.7-15.1 s, with 12 % more CPU time (docs/performance-fluid.md, "Eighth round"); the
 *   whole restriction on every thread (no barrier before them) cost more than it saved.
 * * PROLONG_IN_BACKWARD: the forward sweep's x goes to the level's f, which no thread
 *   overwrites, so each thread forms the prolongated y = f + P x_c itself on the rows its
 *   backward sweep reads (its own and its halo: the other rows its rows of S couple to),
 *   into a private vector (TEAM_WS), and sweeps its blocks at once: no barrier between the
 *   prolongation and the backward sweep. */
void fmps_amg_team_blocks(size_t n, size_t *lo, size_t *hi)
{
    size_t nb = block_count(n), t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
    *lo = t * nb / nt;
    *hi = (t + 1) * nb / nt;
}

bool fmps_amg_team_ready(const fmps_amg *a) { return a->nlev >= 2; }

static bool team_level(const fmps_amg *a, int l)
{
    return l == 0 || (l < a->nlev - 1 && a->lev[l].S.n > FMPS_AMG_PAR_MIN);
}

mps_status fmps_amg_team_reserve(fmps_amg *a, size_t threads, mps_err *e)
{
    if (threads > a->ws_count) {
        amg_team_ws *ws = mps_alloc(threads * sizeof *ws);
        if (!ws)
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG team)");
        if (a->ws_count)
            memcpy(ws, a->ws, a->ws_count * sizeof *ws);
        mps_free(a->ws);
        a->ws = ws;
        a->ws_count = threads;
    }
    for (size_t t = 0; t < a->ws_count; t++)
        for (int l = 0; l < a->nlev && team_level(a, l); l++) {
            amg_team_ws *w = &a->ws[t];
            size_t n = a->lev[l].A.n;
            if (n <= w->cap[l] && w->y[l])
                continue;
            n += n / 8 + 16; /* room to grow: the PPE's row count changes every step */
            mps_free(w->y[l]);
            if (!(w->y[l] = mps_alloc((n + 1) * sizeof(double))))
                return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG team, %zu rows)", n);
            mps_free(w->halo[l]);
            mps_free(w->mark[l]);
            if (!(w->halo[l] = mps_alloc((n + 1) * sizeof(int))) || !(w->mark[l] = mps_alloc((n + 1) * sizeof(int))))
                return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (AMG team, %zu rows)", n);
            w->cap[l] = n;
        }
    return MPS_OK;
}

static amg_team_ws *team_ws(fmps_amg *a) { return &a->ws[omp_get_thread_num()]; }

/* The halo of this thread on each team level: the rows outside its blocks that its rows of
 * S couple to (the backward sweep's off-block reads), each listed once. Only a row's
 * entries outside its own block ([ptr, lpos) and [hpos, end)) can lie outside the thread's
 * rows. */
void fmps_amg_team_begin(fmps_amg *a)
{
    amg_team_ws *w = team_ws(a);
    w->stamp++;
    for (int l = 0; l < a->nlev && team_level(a, l); l++) {
        const amg_level *L = &a->lev[l];
        const int *ptr = L->S.ptr, *idx = L->S.idx, *lpos = L->lpos, *hpos = L->hpos;
        int *mark = w->mark[l], *halo = w->halo[l], stamp = w->stamp;
        size_t n = L->S.n, blo, bhi, nh = 0;
        fmps_amg_team_blocks(n, &blo, &bhi);
        size_t lo = blo * FMPS_AMG_BLOCK, hi = bhi * FMPS_AMG_BLOCK < n ? bhi * FMPS_AMG_BLOCK : n;
        for (size_t i = lo; i < hi; i++)
            for (int part = 0; part < 2; part++)
                for (int k = part ? hpos[i] : ptr[i], k1 = part ? ptr[i + 1] : lpos[i]; k < k1; k++) {
                    size_t c = (size_t)idx[k];
                    if ((c < lo || c >= hi) && mark[c] != stamp) {
                        mark[c] = stamp;
                        halo[nh++] = (int)c;
                    }
                }
        w->halo_n[l] = nh;
    }
}

void fmps_amg_forward_block(const fmps_amg *a, size_t blk, const double *r)
{
    forward_block(&a->lev[0], blk, r, a->lev[0].f);
}

static void team_vcycle(fmps_amg *a, int l, const double *b, double *x);

/* The team's loops over rows [lo, hi) of a level, with the level's arrays in locals: the
 * stores into the vectors could alias the members of the level for the compiler, which
 * then reloads them for every row (+4 % instructions in the V-cycle, callgrind). Each
 * computes exactly what the per-row kernels above compute. */
static TEAM_PHASE void team_residual_rows(const amg_level *L, const double *x, double *r, size_t lo, size_t hi)
{
    const int *ptr = L->S.ptr, *idx = L->S.idx, *lpos = L->lpos, *dpos = L->dpos;
    const double *val = L->S.val;
    for (size_t i = lo; i < hi; i++) {
        double s = 0.0;
        for (int k = ptr[i]; k < lpos[i]; k++)
            s -= val[k] * x[idx[k]];
        for (int k = dpos[i] + 1; k < ptr[i + 1]; k++)
            s -= val[k] * x[idx[k]];
        r[i] = s;
    }
}

/* bc = P^T r on the coarse rows [c0, c1) (restrict_row's operations). */
static TEAM_PHASE void team_restrict_rows(const amg_level *L, const double *r, double *bc, size_t c0, size_t c1)
{
    const int *ptr = L->R.ptr, *idx = L->R.idx;
    const double *val = L->R.val;
    for (size_t c = c0; c < c1; c++) {
        double s = 0.0;
        for (int k = ptr[c]; k < ptr[c + 1]; k++)
            s += val[k] * r[idx[k]];
        bc[c] = s;
    }
}

static TEAM_PHASE void team_restrict(const amg_level *L, const double *r, double *bc)
{
    size_t nc = L->R.n, t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
    team_restrict_rows(L, r, bc, t * nc / nt, (t + 1) * nc / nt);
#pragma omp barrier
}

static AMG_INLINE double prolongated(const int *ptr, const int *idx, const double *val, const double *xc,
                                     const double *x, size_t i)
{
    double s = 0.0;
    for (int k = ptr[i]; k < ptr[i + 1]; k++)
        s += val[k] * xc[idx[k]];
    return x[i] + s;
}

/* y = x + P x_c on rows [lo, hi) and on the halo rows. */
static TEAM_PHASE void team_prolongate(const amg_level *L, const double *xc, const double *x, double *y, size_t lo,
                                       size_t hi, const int *halo, size_t nh)
{
    const int *ptr = L->P.ptr, *idx = L->P.idx;
    const double *val = L->P.val;
    for (size_t i = lo; i < hi; i++)
        y[i] = prolongated(ptr, idx, val, xc, x, i);
    for (size_t h = 0; h < nh; h++)
        y[halo[h]] = prolongated(ptr, idx, val, xc, x, (size_t)halo[h]);
}

/* The backward sweep of blocks [blo, bhi) from the prolongated y into x (gs_backward). */
static TEAM_PHASE void team_backward(const amg_level *L, const double *b, const double *y, double *x, size_t blo,
                                     size_t bhi)
{
    const int *ptr = L->S.ptr, *idx = L->S.idx, *lpos = L->lpos, *hpos = L->hpos;
    const double *val = L->S.val, *sdinv = L->sdinv;
    size_t n = L->S.n;
    double t[FMPS_AMG_BLOCK];
    for (size_t blk = blo; blk < bhi; blk++) {
        size_t b0 = blk * FMPS_AMG_BLOCK, b1 = b0 + FMPS_AMG_BLOCK < n ? b0 + FMPS_AMG_BLOCK : n;
        for (size_t i = b0; i < b1; i++) {
            double s = b[i];
            for (int k = ptr[i]; k < lpos[i]; k++)
                s -= val[k] * y[idx[k]];
            for (int k = hpos[i]; k < ptr[i + 1]; k++)
                s -= val[k] * y[idx[k]];
            t[i - b0] = s;
            x[i] = y[i];
        }
        for (size_t i = b1; i-- > b0;) {
            double s = t[i - b0];
            for (int k = lpos[i]; k < hpos[i]; k++)
                s -= val[k] * x[idx[k]];
            x[i] += s * sdinv[i];
        }
    }
}

/* The coarse correction of team level l below its residual r (complete): the next level's
 * x, by the team (a team level: it ends with a barrier) or by one thread of the team
 * (COARSE_SINGLE). */
static const double *team_coarse(fmps_amg *a, int l, const double *r)
{
    amg_level *L = &a->lev[l], *C = &a->lev[l + 1];
    if (team_level(a, l + 1)) {
        team_restrict(L, r, C->b);
        team_vcycle(a, l + 1, C->b, C->x);
        return C->x;
    }
    team_restrict(L, r, C->b);
#pragma omp single
    vcycle(a, l + 1, C->b, C->x); /* ends with the single's barrier */
    return C->x;
}

/* The V-cycle of team level l after its forward sweep into L->f (all blocks, then a
 * barrier): residual, coarse correction, prolongation and this thread's blocks of the
 * backward sweep into x. */
static void team_after_forward(fmps_amg *a, int l, const double *b, double *x)
{
    amg_level *L = &a->lev[l];
    amg_team_ws *w = team_ws(a);
    size_t n = L->S.n, blo, bhi;
    fmps_amg_team_blocks(n, &blo, &bhi);
    size_t lo = blo * FMPS_AMG_BLOCK, hi = bhi * FMPS_AMG_BLOCK < n ? bhi * FMPS_AMG_BLOCK : n;
    team_residual_rows(L, L->f, L->r, lo, hi);
#pragma omp barrier
    const double *xc = team_coarse(a, l, L->r);
    team_prolongate(L, xc, L->f, w->y[l], lo, hi, w->halo[l], w->halo_n[l]); /* PROLONG_IN_BACKWARD */
    team_backward(L, b, w->y[l], x, blo, bhi);
}

/* The whole V-cycle of team level l > 0 by the team; ends with a barrier. */
static void team_vcycle(fmps_amg *a, int l, const double *b, double *x)
{
    amg_level *L = &a->lev[l];
    size_t blo, bhi;
    fmps_amg_team_blocks(L->S.n, &blo, &bhi);
    for (size_t blk = blo; blk < bhi; blk++)
        forward_block(L, blk, b, L->f);
#pragma omp barrier
    team_after_forward(a, l, b, x);
#pragma omp barrier
}

void fmps_amg_team_finish(fmps_amg *a, const double *r, double *z) { team_after_forward(a, 0, r, z); }
