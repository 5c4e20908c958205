/* fluid.mps — the pressure Poisson equation (Eq. 4): free-surface detection,
 * assembly once per step into a symmetric CSC matrix, and its solution by
 * CHOLMOD (default) or a warm-started CG preconditioned by AMG, IC(0) or symmetric
 * Gauss-Seidel, run in one parallel region per solve (PCG_TEAM).
 *
 * Scaled form solved here (multiply Eq. 4 by -rho/dt):
 *   sum_j a_ij (p_i - p_j) + kappa p_i = b_i,  a_ij = lap_k1 / d_ij^2 h(r_ij),
 * which is symmetric positive definite as long as every connected group of
 * unknowns touches a Dirichlet (free-surface) particle or kappa > 0. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include <cholmod.h>

#include "fmps.h"
#include "fmps_amg.h"

struct fmps_ppe {
    fmps_opts o;
    size_t n_cap, nu, nnz, nnz_cap;
    mps_index *unk;  /* particle -> unknown, -1 when not an unknown */
    mps_index *part; /* unknown -> particle */
    int *colp, *rowi;
    double *val, *b, *x;
    int *comp;       /* BFS scratch: the threads' visit stacks, then the union-find parents */
    /* ISOLATED_PAR (detach_isolated): per particle, for the seeds of the threads' local
     * groups: size and Dirichlet contact; per thread: its seeds and its cross-range edges */
    int *iso_size, *iso_seed, *iso_edge;
    unsigned char *iso_touch;
    size_t iso_edge_cap, *iso_count, iso_count_cap;
    /* symbolic reuse: the pattern the factor L was analysed for */
    int *prev_colp, *prev_rowi;
    size_t prev_nu, prev_nnz, prev_cap;
    cholmod_common cm;
    cholmod_factor *L;
    double *r, *z, *q, *d, *dinv; /* PCG work */
    double **dteam;  /* PCG: thread t's private direction (t >= 1; thread 0 uses d), DIRECTION_BY_ALL */
    size_t dteam_count, dteam_cap;
    double *parts;   /* PCG: the heads of its dot products' chunks (CHUNK_EXACT), 4 sets */
    size_t *part_end;/* ... and the row where each head ends */
    size_t parts_cap;
    double *lval;    /* IC(0) factor on the lower pattern (positions as in val) */
    int *diagpos;    /* position of the diagonal in each row */
    size_t lcap;
    size_t isolated; /* particles of the last assembly set to p = 0 as detached drops */
    fmps_amg *amg;   /* AMG preconditioner hierarchy (pcg_precond = amg) */
    int32_t *row_id; /* unknown -> persistent particle id (maps a kept hierarchy onto new unknowns) */
    size_t id_count;
    /* Rebuild rule of the kept hierarchy (checkpointed with it: see fmps_ppe_save):
     * solves since the build, CG iterations of the build step's solve and of the last. */
    long amg_age, amg_build_iters, amg_last_iters;
    bool amg_built_now;
    double *coef;    /* a_ij per neighbour-list entry of this step, -1 outside the support */
    size_t coef_cap;
    const double *pair_coef; /* the a_ij of this assembly: coef, or fmps_ppe_in.coef */
};

/* Groups of unknowns with no Dirichlet contact and no compressibility make the
 * matrix singular. Up to this many lattice supports' worth of particles they are
 * treated as a detached drop (p = 0); larger ones are a closed region (error). */
#define FMPS_ISOLATED_MAX_SUPPORTS 2.0
#define FMPS_CHOLMOD_MAX_RESIDUAL 1e-6

mps_status fmps_ppe_create(fmps_ppe **out, const fmps_opts *o, mps_err *e)
{
    fmps_ppe *s = mps_alloc(sizeof *s);
    if (!s)
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE)");
    s->o = *o;
    if (o->solver == FMPS_SOLVER_CHOLMOD) {
        cholmod_start(&s->cm);
        s->cm.nmethods = 1; /* AMD only: the analysis is redone whenever the pattern changes */
        s->cm.method[0].ordering = CHOLMOD_AMD;
        s->cm.postorder = 1;
        s->cm.print = 0;
        /* CHOLMOD_SWITCH: simplicial below flops / nnz(L) = cholmod_supernodal_switch (300, not
         * CHOLMOD's 40). The supernodal code of Debian's CHOLMOD forks a fixed 4-thread OpenMP
         * team per supernode loop, whatever [simulation] threads says: on the plate scene (2,500
         * unknowns) 197,000 context switches and 1.5 s of system time in a 6 s run; with the
         * reference BLAS its flops gain only from ~45,000 unknowns on (docs/performance-fluid.md). */
        s->cm.supernodal = CHOLMOD_AUTO;
        s->cm.supernodal_switch = o->cholmod_switch;
    }
    if (o->solver == FMPS_SOLVER_PCG && o->pcg_precond == FMPS_PRECOND_AMG) {
        mps_status st = fmps_amg_create(&s->amg, e);
        if (st != MPS_OK) {
            mps_free(s);
            return st;
        }
    }
    *out = s;
    return MPS_OK;
}

static void free_arrays(fmps_ppe *s)
{
    mps_free(s->unk);
    mps_free(s->part);
    mps_free(s->colp);
    mps_free(s->rowi);
    mps_free(s->val);
    mps_free(s->b);
    mps_free(s->x);
    mps_free(s->comp);
    mps_free(s->iso_size);
    mps_free(s->iso_seed);
    mps_free(s->iso_touch);
    mps_free(s->iso_edge);
    mps_free(s->iso_count);
    mps_free(s->prev_colp);
    mps_free(s->prev_rowi);
    mps_free(s->r);
    mps_free(s->z);
    mps_free(s->q);
    mps_free(s->d);
    mps_free(s->dinv);
    mps_free(s->parts);
    mps_free(s->part_end);
    mps_free(s->lval);
    mps_free(s->diagpos);
    mps_free(s->coef);
    mps_free(s->row_id);
    for (size_t t = 0; t < s->dteam_count; t++)
        mps_free(s->dteam[t]);
    mps_free(s->dteam);
}

void fmps_ppe_destroy(fmps_ppe **p)
{
    if (!p || !*p)
        return;
    fmps_ppe *s = *p;
    if (s->o.solver == FMPS_SOLVER_CHOLMOD) {
        if (s->L)
            cholmod_free_factor(&s->L, &s->cm);
        cholmod_finish(&s->cm);
    }
    fmps_amg_destroy(&s->amg);
    free_arrays(s);
    mps_free(s);
    *p = NULL;
}

static mps_status ensure_n(fmps_ppe *s, size_t n, mps_err *e)
{
    if (n <= s->n_cap)
        return MPS_OK;
    void **arrs[] = {(void **)&s->unk,      (void **)&s->part,     (void **)&s->comp,
                     (void **)&s->iso_size, (void **)&s->iso_seed, (void **)&s->iso_touch};
    size_t sizes[] = {sizeof(mps_index), sizeof(mps_index), sizeof(int), sizeof(int), sizeof(int), 1};
    for (int k = 0; k < 6; k++) {
        mps_free(*arrs[k]);
        *arrs[k] = mps_alloc(n * sizes[k] + 8);
        if (!*arrs[k])
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE, %zu particles)", n);
    }
    mps_free(s->row_id);
    if (!(s->row_id = mps_alloc(n * sizeof(int32_t) + 8)))
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE, %zu particles)", n);
    double **dv[] = {&s->b, &s->x, &s->r, &s->z, &s->q, &s->d, &s->dinv};
    for (int k = 0; k < 7; k++) {
        mps_free(*dv[k]);
        *dv[k] = mps_alloc(n * sizeof(double) + 8);
        if (!*dv[k])
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE, %zu particles)", n);
    }
    mps_free(s->colp);
    s->colp = mps_alloc((n + 1) * sizeof(int));
    if (!s->colp)
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE)");
    s->n_cap = n;
    return MPS_OK;
}

static mps_status ensure_nnz(fmps_ppe *s, size_t nnz, mps_err *e)
{
    if (nnz <= s->nnz_cap)
        return MPS_OK;
    size_t cap = nnz + nnz / 4 + 16;
    mps_free(s->rowi);
    mps_free(s->val);
    s->rowi = mps_alloc(cap * sizeof(int));
    s->val = mps_alloc(cap * sizeof(double));
    if (!s->rowi || !s->val)
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE, %zu non-zeros)", nnz);
    s->nnz_cap = cap;
    return MPS_OK;
}

/* Pair inside the support (where a_ij > 0): a squared-distance test, without the kernel. */
static bool in_support(const fmps_opts *o, const fmps_view *v, size_t i, size_t j)
{
    mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
    mps_real re = o->re_ratio * fmps_support_d(o, v->diam[i], v->diam[j]);
    return dx * dx + dy * dy < re * re;
}

/* Free surface, scan criterion (fs_aux = scan). A candidate (n* < beta n0) is on the
 * surface only if the disc of radius FMPS_FS_SCAN_RADIUS d_ij centred
 * FMPS_FS_SCAN_AHEAD d_i ahead of it along the outward normal -sum e_ij w_ij holds no
 * particle (see scan_blocker). On the lattice the nearest particle to that point is at
 * sqrt(1 + 2^2) = 2.24 d0 for a flat surface's top row but at 0 for a particle next to a
 * one-particle vacancy inside the fluid (the particle two spacings beyond it sits on
 * it): radius 1.0 leaves a margin of 1 d0 either way for disorder. A point 1.5 d ahead
 * missed corner particles whose normal tilts towards the wall column. A number
 * density / neighbour count test alone cannot separate a rough surface from a
 * disordered interior (n/n0 ~ 0.7-0.95 and 12-16 of 20 neighbours in both), and
 * flagging an interior particle pins
 * p = 0 inside the fluid: the pressure around it collapses, the neighbours rush in,
 * and the next step's source makes a spike of several times rho g H (the "bursts" of
 * the hydrostatic tank, docs/validation-fluid.md). A top particle against a wall has
 * the wall column in its neighbour count, so a lowered count limit missed it (a
 * meniscus with a PPE pressure and tension); the scan sees the empty region above it. */
#define FMPS_FS_SCAN_AHEAD 2.0
#define FMPS_FS_SCAN_RADIUS 1.0
/* Candidates whose neighbours surround them evenly (|sum e w| below this share of n0)
 * have no outward direction; they are on the surface only if sparser than half n0. */
#define FMPS_FS_SYMMETRIC 1e-3

/* A candidate with fewer neighbours than this share of the lattice's is on the surface
 * whatever the scan says: a flat surface's top row has 12 of 20, a particle inside the
 * disordered still-water tank at least 15 (measured); the scan alone missed sparse
 * particles of a rough surface, which then carried an unconstrained pressure. */
#define FMPS_FS_SPARSE 0.65
/* ... and with at least this share (17 of 20) it is inside whatever the scan says: the
 * scan alone flagged particles beside transient voids near the floor of the tank when
 * GC was used at the wall (n/n0 0.92-0.96, 17 neighbours); a top-row particle has 12, one in a corner
 * against a wall 15 (the wall column counts). */
#define FMPS_FS_DENSE 0.85

/* Particles that close the scan disc: fluid, solid and dummy particles, and wall
 * particles that are wet (n >= beta n0). A dry wall particle (the wall column above
 * the water line) does not: it stands beside the empty region above a corner
 * particle, not in it. */
static bool scan_blocker(const fmps_opts *o, const fmps_view *v, const fmps_ppe_in *in, size_t j)
{
    return v->role[j] != MPS_ROLE_WALL || in->nd[j] >= o->beta_fs * o->n0;
}

static bool surface_by_scan(const fmps_opts *o, const fmps_view *v, const fmps_ppe_in *in, size_t i)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real nx = 0, ny = 0;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real r = sqrt(dx * dx + dy * dy), re = o->re_ratio * fmps_support_d(o, v->diam[i], v->diam[j]);
        if (r >= re || r <= 0.0)
            continue;
        mps_real w = mps_kernel_w(o->kernel, r, re) * fmps_vol_share(o, v->diam[i], v->diam[j]);
        nx -= w * dx / r;
        ny -= w * dy / r;
    }
    mps_real nn = sqrt(nx * nx + ny * ny);
    if (nn <= FMPS_FS_SYMMETRIC * o->n0)
        return in->nd[i] < 0.5 * o->n0;
    mps_real tx = v->pos[2 * i] + FMPS_FS_SCAN_AHEAD * v->diam[i] * nx / nn;
    mps_real ty = v->pos[2 * i + 1] + FMPS_FS_SCAN_AHEAD * v->diam[i] * ny / nn;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        mps_real dx = v->pos[2 * j] - tx, dy = v->pos[2 * j + 1] - ty, rad = FMPS_FS_SCAN_RADIUS * fmps_dij(v, i, j);
        if (j != i && dx * dx + dy * dy < rad * rad && scan_blocker(o, v, in, j))
            return false;
    }
    return true;
}

/* A structure (solid particles) in the support: contact with a moving body is decided
 * by the neighbour count, as the slamming scenes were validated with (the solid's
 * particles count as neighbours once the body touches the water). The scan there
 * let the body's particles up to 3 d away block it before contact (the HS source of a
 * body approaching at 30 m/s then pushed the water off: a gap of 1.5 d0 under the
 * wedge), or, with a shorter reach, flagged particles at the wetted face: keel
 * pressure 0.62-0.65 of Wagner's instead of 0.71 (tests/scene/wedge). */
static bool near_solid(const fmps_opts *o, const fmps_view *v, size_t i)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        if (v->role[j] == MPS_ROLE_SOLID && in_support(o, v, i, j))
            return true;
    }
    return false;
}

/* Free surface next to a structure, fs_structure = sector. The count test flags fluid
 * particles inside the impact zone of a slamming body: under a wedge's keel the flow
 * stretches the second row (13-16 of 20 neighbours), and at the contact region the first
 * row sits 1.2-1.3 d from the face's particles. One such p = 0 point inside a wetted
 * region a few particles wide pulls the whole region's pressure down (the keel probe of
 * configs/elastic_wedge.ini fell from 5.5-7 MPa to 1.6-2.5 MPa in every snapshot that had
 * one; docs/validation-wedge.md). A surface particle has an empty angular sector on its
 * air side; a particle wedged between the water and a wetted face, or inside a stretched
 * interior, has none. The sector is taken among the neighbours that close it: fluid,
 * dummy and wet wall particles in the support (as scan_blocker), and structure particles
 * only within FMPS_FS_SECTOR_SOLID d_ij, i.e. in contact (DS keeps pairs at >= 0.9 d),
 * so that an approaching body does not hide the surface before it touches (the gap that
 * the scan made, near_solid). A flat surface's top row has a 180 deg sector, a lattice
 * interior 45 deg; 120 deg leaves a margin either way. */
#define FMPS_FS_SECTOR_GAP (2.0 * M_PI / 3.0)
#define FMPS_FS_SECTOR_SOLID 1.5
#define FMPS_FS_SECTOR_MAXN 256
/* Only dense candidates (n* >= 0.9 n0) take the sector test. A spray particle on the SG panel's
 * face, 30 mm ahead of the wetted region (n/n0 0.65-0.69, 11-12 neighbours, 6-7 of them the
 * panel's), had no empty sector (the face on one side, two fluid neighbours on the other); kept
 * as an unknown it took 406-441 kPa and made the P1 probe's largest value (scene test
 * panel_sg_coarse). The particles inside the impact zone have 0.91-0.97 n0. */
#define FMPS_FS_SECTOR_DENSE 0.9

static bool sector_blocker(const fmps_opts *o, const fmps_view *v, const fmps_ppe_in *in, size_t i, size_t j)
{
    if (!in_support(o, v, i, j))
        return false;
    if (v->role[j] != MPS_ROLE_SOLID)
        return scan_blocker(o, v, in, j);
    mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
    mps_real reach = FMPS_FS_SECTOR_SOLID * fmps_dij(v, i, j);
    return dx * dx + dy * dy < reach * reach;
}

static int compare_angles(const void *a, const void *b)
{
    mps_real x = *(const mps_real *)a, y = *(const mps_real *)b;
    return (x > y) - (x < y);
}

static bool surface_by_sector(const fmps_opts *o, const fmps_view *v, const fmps_ppe_in *in, size_t i)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real ang[FMPS_FS_SECTOR_MAXN];
    size_t m = 0;
    for (mps_index k = st[i]; k < st[i + 1] && m < FMPS_FS_SECTOR_MAXN; k++) {
        size_t j = (size_t)ix[k];
        if (j != i && sector_blocker(o, v, in, i, j))
            ang[m++] = atan2(v->pos[2 * j + 1] - v->pos[2 * i + 1], v->pos[2 * j] - v->pos[2 * i]);
    }
    if (m < 2)
        return true;
    qsort(ang, m, sizeof ang[0], compare_angles);
    mps_real widest = 2.0 * M_PI - (ang[m - 1] - ang[0]);
    for (size_t k = 1; k < m; k++)
        widest = fmax(widest, ang[k] - ang[k - 1]);
    return widest > FMPS_FS_SECTOR_GAP;
}

/* The count test; next to a structure (near) refined by the sector test (fs_structure). */
static bool surface_by_count(const fmps_opts *o, const fmps_view *v, const fmps_ppe_in *in, size_t i, bool near)
{
    if (o->fs_count_ratio > 0.0 && in->count[i] >= o->fs_count_ratio * o->n0_count)
        return false;
    if (near && o->fs_structure == FMPS_FSS_SECTOR && v->role[i] == MPS_ROLE_FLUID &&
        in->nd[i] >= FMPS_FS_SECTOR_DENSE * o->n0)
        return surface_by_sector(o, v, in, i);
    return true;
}

/* Free surface (Dirichlet p = 0): n* < beta n0, confirmed by the auxiliary criterion
 * fs_aux: the scan above (default), or "fewer neighbours than fs_count_ratio N0", or
 * none. Splashes and isolated particles pass every test; detached groups are handled
 * by detach_isolated(). */
static void flag_free_surface(const fmps_opts *o, const fmps_view *v, const fmps_ppe_in *in, int32_t *fs)
{
#pragma omp parallel if (v->n > FMPS_PAR_MIN)
    {
        size_t lo, hi;
        fmps_thread_rows(v, &lo, &hi); /* BALANCED_ROWS */
        for (size_t i = lo; i < hi; i++) {
            fs[i] = 0;
            if (!fmps_carries_pressure(v->role[i]) || in->nd[i] >= o->beta_fs * o->n0)
                continue;
            if (o->fs_aux == FMPS_FS_NONE) {
                fs[i] = 1;
                continue;
            }
            bool near = near_solid(o, v, i);
            if (o->fs_aux == FMPS_FS_SCAN && !near)
                fs[i] = in->count[i] < FMPS_FS_SPARSE * o->n0_count ||
                        (in->count[i] < FMPS_FS_DENSE * o->n0_count && surface_by_scan(o, v, in, i));
            else
                fs[i] = surface_by_count(o, v, in, i, near);
        }
    }
}

/* The kernel of every pair is evaluated once per step: a_ij for each neighbour-list
 * entry (-1 where i or j carries no pressure or j lies outside the support), by
 * fmps_pair_sums. The isolated-group search, the row count and the fill read it, in the
 * rows of unknowns only. The fluid plugin forms it in its number-density pass and hands
 * it over in fmps_ppe_in.coef; otherwise it is formed here. */
static mps_status pair_coefficients(fmps_ppe *s, const fmps_view *v, const fmps_ppe_in *in, mps_err *e)
{
    size_t total = (size_t)v->nl->start[v->n];
    if (in->coef) {
        s->pair_coef = in->coef;
        return MPS_OK;
    }
    if (total > s->coef_cap || !s->coef) {
        mps_free(s->coef);
        s->coef_cap = total + total / 4 + 16;
        if (!(s->coef = mps_alloc(s->coef_cap * sizeof(double))))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE pair coefficients)");
    }
    fmps_pair_sums(&s->o, v, &(fmps_sums){.coef = s->coef});
    s->pair_coef = s->coef;
    return MPS_OK;
}

/* ISOLATED_PAR: groups of unknowns without Dirichlet contact (see
 * FMPS_ISOLATED_MAX_SUPPORTS), found in two passes instead of one serial search over all
 * particles (2.2 M instructions per step on the first thread alone, docs/performance-
 * fluid.md, "Seventh round"). (1) Each thread searches its own contiguous range of
 * particles (fmps_thread_rows), following only pairs inside it: local groups, each named
 * by its seed (its lowest index), with their sizes and whether they touch a Dirichlet
 * particle; the pairs that lead into a later range are recorded. (2) One thread joins the
 * local groups along those pairs (union-find, the lowest seed as the root). The groups are
 * the connected components of the same graph as before (a_ij >= 0 between two unknowns,
 * a symmetric relation), so they are the same groups, and a group's lowest index is the
 * seed the serial search met it by: the groups are taken in the same order, with the same
 * sizes and messages. */

/* A thread's local groups in [lo, hi): labels in part[], visit marks in unk (-3), seeds in
 * iso_seed[lo ...], cross-range pairs (label, j) in iso_edge from 2 st[lo]; counts returned. */
static void local_groups(fmps_ppe *s, const fmps_view *v, const int32_t *fs, size_t lo, size_t hi, size_t *nseeds,
                         size_t *nedges)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    const double *coef = s->pair_coef;
    mps_index *unk = s->unk, *label = s->part;
    int *stack = s->comp + lo, *seeds = s->iso_seed + lo, *edge = s->iso_edge + 2 * (size_t)st[lo];
    int *size_of = s->iso_size;
    unsigned char *touch_of = s->iso_touch;
    size_t ns = 0, ne = 0;
    for (size_t i = lo; i < hi; i++)
        unk[i] = (fmps_carries_pressure(v->role[i]) && !fs[i]) ? -1 : -2; /* -1 unvisited unknown */
    for (size_t seed = lo; seed < hi; seed++) {
        if (unk[seed] != -1)
            continue;
        size_t top = 0, size = 0;
        bool touches = false;
        stack[top++] = (int)seed;
        unk[seed] = -3;
        while (top > 0) {
            size_t i = (size_t)stack[--top];
            label[i] = (mps_index)seed;
            size++;
            for (mps_index k = st[i]; k < st[i + 1]; k++) {
                size_t j = (size_t)ix[k];
                if (coef[k] < 0.0) /* no pressure at j, or outside the support */
                    continue;
                if (fs[j])
                    touches = true;
                else if (j < lo || j >= hi) {
                    if (j >= hi) { /* each pair between two ranges once: from the earlier one */
                        edge[2 * ne] = (int)seed;
                        edge[2 * ne + 1] = (int)j;
                        ne++;
                    }
                } else if (unk[j] == -1) {
                    unk[j] = -3;
                    stack[top++] = (int)j;
                }
            }
        }
        seeds[ns++] = (int)seed;
        size_of[seed] = (int)size;
        touch_of[seed] = touches;
    }
    *nseeds = ns;
    *nedges = ne;
}

static int group_root(int *parent, int a)
{
    while (parent[a] != a) {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    return a;
}

static mps_status ensure_iso(fmps_ppe *s, const fmps_view *v, size_t threads, mps_err *e)
{
    size_t need = 2 * (size_t)v->nl->start[v->n] + 2;
    if (need > s->iso_edge_cap || !s->iso_edge) {
        mps_free(s->iso_edge);
        s->iso_edge_cap = need + need / 4;
        if (!(s->iso_edge = mps_alloc(s->iso_edge_cap * sizeof(int))))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE isolated groups)");
    }
    if (3 * threads > s->iso_count_cap) { /* per thread: seeds, pairs, first row */
        mps_free(s->iso_count);
        s->iso_count_cap = 3 * threads;
        if (!(s->iso_count = mps_alloc(s->iso_count_cap * sizeof(size_t))))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE isolated groups)");
    }
    return MPS_OK;
}

/* Groups of unknowns without Dirichlet contact become Dirichlet (p = 0): ISOLATED_PAR. */
static mps_status detach_isolated(fmps_ppe *s, const fmps_view *v, int32_t *fs, size_t *n_isolated,
                                  mps_err *e)
{
    size_t n = v->n, threads = n > FMPS_PAR_MIN ? (size_t)omp_get_max_threads() : 1, nt = 1;
    *n_isolated = 0;
    if (s->o.sound_speed > 0.0) /* artificial compressibility: no group makes the matrix singular */
        return MPS_OK;
    MPS_TRY(ensure_iso(s, v, threads, e));
    size_t *count = s->iso_count, *lo_of = s->iso_count + 2 * threads;
#pragma omp parallel if (n > FMPS_PAR_MIN)
    {
        size_t lo, hi, t = (size_t)omp_get_thread_num();
        fmps_thread_rows(v, &lo, &hi);
        lo_of[t] = lo;
        local_groups(s, v, fs, lo, hi, &count[2 * t], &count[2 * t + 1]);
#pragma omp masked
        nt = (size_t)omp_get_num_threads();
    }
    /* (2) join along the cross-range pairs; parent[] over the seeds (comp, the stacks' space) */
    int *parent = s->comp, *size_of = s->iso_size;
    unsigned char *touch_of = s->iso_touch;
    const mps_index *label = s->part;
    bool joined = false;
    for (size_t t = 0; t < nt; t++)
        for (size_t k = 0; k < count[2 * t]; k++) {
            int seed = s->iso_seed[lo_of[t] + k];
            parent[seed] = seed;
        }
    for (size_t t = 0; t < nt; t++) {
        const int *edge = s->iso_edge + 2 * (size_t)v->nl->start[lo_of[t]];
        for (size_t k = 0; k < count[2 * t + 1]; k++) {
            int a = group_root(parent, edge[2 * k]), b = group_root(parent, (int)label[edge[2 * k + 1]]);
            if (a != b) {
                parent[a > b ? a : b] = a < b ? a : b;
                joined = true;
            }
        }
    }
    /* sizes and contact onto the roots; then the untouched groups in seed order */
    bool any = false;
    for (size_t t = 0; t < nt; t++)
        for (size_t k = 0; k < count[2 * t]; k++) {
            int seed = s->iso_seed[lo_of[t] + k], root = joined ? group_root(parent, seed) : seed;
            parent[seed] = root;
            if (root != seed) {
                size_of[root] += size_of[seed];
                touch_of[root] |= touch_of[seed];
            }
        }
    for (size_t t = 0; t < nt; t++)
        for (size_t k = 0; k < count[2 * t]; k++) {
            int seed = s->iso_seed[lo_of[t] + k];
            if (parent[seed] != seed || touch_of[seed])
                continue;
            size_t size = (size_t)size_of[seed];
            if ((double)size > FMPS_ISOLATED_MAX_SUPPORTS * s->o.n0_count)
                return mps_err_set(e, MPS_ERR_NUMERIC,
                                   "fluid.mps: %zu particles around particle index %d form a closed region "
                                   "with no free surface: the pressure Poisson equation is singular. Give "
                                   "[fluid] sound_speed > 0 (artificial compressibility) for closed tanks",
                                   size, seed);
            *n_isolated += size;
            any = true;
        }
    if (!any)
        return MPS_OK;
    for (size_t i = 0; i < n; i++) /* the members of the untouched groups (parent[]: root of each seed) */
        if (s->unk[i] == -3) {
            int root = parent[label[i]];
            if (!touch_of[root])
                fs[i] = 1;
        }
    return MPS_OK;
}

/* b_i of the scaled Eq. 4 (see the file comment for the sign convention). */
static double source_term(const fmps_opts *o, const fmps_ppe_in *in, size_t i)
{
    double dt = in->dt, rho = o->rho, n0 = o->n0, b;
    if (o->source == FMPS_SOURCE_HS)
        b = rho / (dt * o->n0_div) * in->dndt[i]; /* -(rho/dt) * (-(1/n0) Dn/Dt*), n0 normalised on the lattice */
    else
        b = o->source_relax * rho * (in->nd[i] - n0) / (n0 * dt * dt);
    if (o->ecs) {
        /* A_ECS of Eq. 4: alpha = |n^k - n0|/n0, beta = |dt/n0 (Dn/Dt)^k| */
        double dev = (in->nd_k[i] - n0) / n0, dndt = in->dndt_k[i];
        double alpha = fabs(dev), beta = fabs(dt / n0 * dndt);
        b += rho / dt * (alpha / n0 * dndt + beta / dt * dev);
    }
    if (o->sound_speed > 0.0 && in->p_prev)
        b += in->p_prev[i] / (o->sound_speed * o->sound_speed * dt * dt);
    return b;
}

/* One neighbour of a matrix row: a_ij on the diagonal, -a_ij at column uj if j is an
 * unknown (a Dirichlet j only adds to the diagonal). */
static inline void add_entry(double a, mps_index uj, double *diag, int *rowi, double *val, int *pos)
{
    if (a < 0.0) /* no PPE pair: the same test as the row count */
        return;
    *diag += a;
    if (uj >= 0) {
        rowi[*pos] = (int)uj;
        val[(*pos)++] = -a;
    }
}

/* Row counts, column pointers and the values of the CSC matrix and b (the matrix is
 * symmetric: rows = columns). Array pointers are held in locals: the compiler cannot
 * tell that the stores into the matrix leave the members of s unchanged. */
static mps_status fill_matrix(fmps_ppe *s, const fmps_view *v, const fmps_ppe_in *in, mps_err *e)
{
    const fmps_opts *o = &s->o;
    const mps_index *st = v->nl->start, *ix = v->nl->idx, *unk = s->unk, *part = s->part;
    const double *coef = s->pair_coef;
    size_t nu = s->nu;
    int *colp = s->colp;
#pragma omp parallel for schedule(static) if (nu > FMPS_PAR_MIN)
    for (size_t u = 0; u < nu; u++) {
        size_t i = (size_t)part[u];
        int c = 1;
        for (mps_index k = st[i]; k < st[i + 1]; k++)
            c += unk[ix[k]] >= 0 && coef[k] >= 0.0;
        colp[u + 1] = c;
    }
    colp[0] = 0;
    for (size_t u = 0; u < nu; u++)
        colp[u + 1] += colp[u];
    s->nnz = (size_t)colp[nu];
    MPS_TRY(ensure_nnz(s, s->nnz, e));
    int *rowi = s->rowi;
    double *val = s->val, *b = s->b;
    double kappa0 = o->sound_speed > 0.0 ? 1.0 / (o->sound_speed * o->sound_speed * in->dt * in->dt) : 0.0;
#pragma omp parallel for schedule(static) if (nu > FMPS_PAR_MIN)
    for (size_t u = 0; u < nu; u++) {
        size_t i = (size_t)part[u];
        mps_index k = st[i], k1 = st[i + 1];
        int pos = colp[u];
        const fmps_mr_row *mr = fmps_mr_row_of(o, v->diam[i]);
        /* MR-4: 1 in a single-resolution scene; MR-3: the row's Laplacian normalisation */
        double row_scale = fmps_row_scale(o, v->diam[i]) * (mr ? mr->lap_inv : 1.0);
        double diag = kappa0 * row_scale;
        /* entries in increasing row order: the neighbour list is sorted and the numbering
         * is monotone, so the diagonal goes between the neighbours below and above i */
        for (; k < k1 && (size_t)ix[k] < i; k++)
            add_entry(coef[k], unk[ix[k]], &diag, rowi, val, &pos);
        int dpos = pos;
        rowi[pos++] = (int)u;
        for (; k < k1; k++)
            add_entry(coef[k], unk[ix[k]], &diag, rowi, val, &pos);
        val[dpos] = diag;
        b[u] = row_scale * source_term(o, in, i);
    }
    return MPS_OK;
}

mps_status fmps_ppe_assemble(fmps_ppe *s, const fmps_view *v, const fmps_ppe_in *in, int32_t *fs, mps_err *e)
{
    const fmps_opts *o = &s->o;
    size_t n = v->n, nisol = 0;
    MPS_TRY(ensure_n(s, n, e));
    flag_free_surface(o, v, in, fs);
    MPS_TRY(pair_coefficients(s, v, in, e));
    MPS_TRY(detach_isolated(s, v, fs, &nisol, e));
    s->isolated = nisol;
    size_t nu = 0;
    for (size_t i = 0; i < n; i++) {
        s->unk[i] = (fmps_carries_pressure(v->role[i]) && !fs[i]) ? (mps_index)nu : -1;
        if (s->unk[i] >= 0)
            s->part[nu++] = (mps_index)i;
    }
    s->nu = nu;
    return fill_matrix(s, v, in, e);
}

/* ---- solvers ------------------------------------------------------------ */
#define FMPS_DOT_CHUNK 4096

double fmps_dot(const double *a, const double *b, size_t n)
{
    size_t nc = (n + FMPS_DOT_CHUNK - 1) / FMPS_DOT_CHUNK;
    double part[256], total = 0.0;
    for (size_t c0 = 0; c0 < nc; c0 += 256) {
        size_t c1 = c0 + 256 < nc ? c0 + 256 : nc;
#pragma omp parallel for schedule(static) if (n > 4 * FMPS_PAR_MIN)
        for (size_t c = c0; c < c1; c++) {
            size_t lo = c * FMPS_DOT_CHUNK, hi = lo + FMPS_DOT_CHUNK < n ? lo + FMPS_DOT_CHUNK : n;
            double sum = 0.0;
            for (size_t k = lo; k < hi; k++)
                sum += a[k] * b[k];
            part[c - c0] = sum;
        }
        for (size_t c = c0; c < c1; c++) /* fixed order: same result for any thread count */
            total += part[c - c0];
    }
    return total;
}

static void matvec(const fmps_ppe *s, const double *x, double *y)
{
#pragma omp parallel for schedule(static) if (s->nu > FMPS_PAR_MIN)
    for (size_t u = 0; u < s->nu; u++) {
        double sum = 0.0;
        for (int k = s->colp[u]; k < s->colp[u + 1]; k++)
            sum += s->val[k] * x[s->rowi[k]];
        y[u] = sum;
    }
}

static double residual_norm(fmps_ppe *s, const double *x)
{
    matvec(s, x, s->q);
    for (size_t u = 0; u < s->nu; u++)
        s->q[u] -= s->b[u];
    double bn = sqrt(fmps_dot(s->b, s->b, s->nu)), rn = sqrt(fmps_dot(s->q, s->q, s->nu));
    return bn > 0 ? rn / bn : rn;
}

static bool same_pattern(const fmps_ppe *s)
{
    return s->L && s->prev_nu == s->nu && s->prev_nnz == s->nnz &&
           memcmp(s->prev_colp, s->colp, (s->nu + 1) * sizeof(int)) == 0 &&
           memcmp(s->prev_rowi, s->rowi, s->nnz * sizeof(int)) == 0;
}

static mps_status remember_pattern(fmps_ppe *s, mps_err *e)
{
    if (s->prev_cap < s->nnz || !s->prev_colp || s->prev_nu < s->nu) {
        size_t cap = s->nnz + s->nnz / 4 + 16, ncap = s->n_cap + 1;
        mps_free(s->prev_rowi);
        mps_free(s->prev_colp);
        s->prev_rowi = mps_alloc(cap * sizeof(int));
        s->prev_colp = mps_alloc(ncap * sizeof(int));
        if (!s->prev_rowi || !s->prev_colp)
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PPE pattern)");
        s->prev_cap = cap;
    }
    memcpy(s->prev_colp, s->colp, (s->nu + 1) * sizeof(int));
    memcpy(s->prev_rowi, s->rowi, s->nnz * sizeof(int));
    s->prev_nu = s->nu;
    s->prev_nnz = s->nnz;
    return MPS_OK;
}

static mps_status solve_cholmod(fmps_ppe *s, fmps_ppe_stats *st, mps_err *e)
{
    cholmod_sparse A = {0};
    A.nrow = A.ncol = s->nu;
    A.nzmax = s->nnz;
    A.p = s->colp;
    A.i = s->rowi;
    A.x = s->val;
    A.stype = -1; /* symmetric, lower part used (the full matrix is stored for PCG) */
    A.itype = CHOLMOD_INT;
    A.xtype = CHOLMOD_REAL;
    A.dtype = CHOLMOD_DOUBLE;
    A.sorted = 1;
    A.packed = 1;
    st->reused_symbolic = same_pattern(s);
    if (!st->reused_symbolic) {
        if (s->L)
            cholmod_free_factor(&s->L, &s->cm);
        s->L = cholmod_analyze(&A, &s->cm);
        if (!s->L)
            return mps_err_set(e, MPS_ERR_NUMERIC, "fluid.mps: CHOLMOD analysis failed (status %d)", s->cm.status);
        MPS_TRY(remember_pattern(s, e));
    }
    if (!cholmod_factorize(&A, s->L, &s->cm) || s->cm.status == CHOLMOD_NOT_POSDEF || s->L->minor < s->L->n)
        return mps_err_set(e, MPS_ERR_NUMERIC,
                           "fluid.mps: CHOLMOD: PPE matrix not positive definite (column %zu of %zu, status %d)",
                           (size_t)s->L->minor, s->nu, s->cm.status);
    cholmod_dense B = {0};
    B.nrow = B.d = B.nzmax = s->nu;
    B.ncol = 1;
    B.x = s->b;
    B.xtype = CHOLMOD_REAL;
    B.dtype = CHOLMOD_DOUBLE;
    cholmod_dense *X = cholmod_solve(CHOLMOD_A, s->L, &B, &s->cm);
    if (!X)
        return mps_err_set(e, MPS_ERR_NUMERIC, "fluid.mps: CHOLMOD solve failed (status %d)", s->cm.status);
    memcpy(s->x, X->x, s->nu * sizeof(double));
    cholmod_free_dense(&X, &s->cm);
    st->iterations = 1;
    st->residual = residual_norm(s, s->x);
    if (!(st->residual <= FMPS_CHOLMOD_MAX_RESIDUAL))
        return mps_err_set(e, MPS_ERR_NUMERIC, "fluid.mps: CHOLMOD solution has relative residual %.3g (> %g)",
                           st->residual, FMPS_CHOLMOD_MAX_RESIDUAL);
    return MPS_OK;
}

/* Symmetric Gauss-Seidel preconditioner z = M^-1 r, M = (D + L) D^-1 (D + U):
 * a forward and a backward sweep over the rows (serial, hence thread-count
 * independent); about 2-3 times fewer CG iterations than Jacobi on the PPE. */
static void precond_sgs(const fmps_ppe *s, const double *r, double *z)
{
    const double *dinv = s->dinv;
    for (size_t u = 0; u < s->nu; u++) {
        double acc = r[u];
        for (int k = s->colp[u]; k < s->colp[u + 1] && (size_t)s->rowi[k] < u; k++)
            acc -= s->val[k] * z[s->rowi[k]];
        z[u] = acc * dinv[u];
    }
    for (size_t u = 0; u < s->nu; u++)
        z[u] /= dinv[u]; /* times D */
    for (size_t u = s->nu; u-- > 0;) {
        double acc = z[u];
        for (int k = s->colp[u + 1] - 1; k >= s->colp[u] && (size_t)s->rowi[k] > u; k--)
            acc -= s->val[k] * z[s->rowi[k]];
        z[u] = acc * dinv[u];
    }
}

/* Incomplete Cholesky IC(0) on the lower pattern: L L^T ~ A. The PPE matrix is
 * an M-matrix, for which IC(0) has positive pivots; a non-positive one still falls
 * back to symmetric Gauss-Seidel for that step. */
static mps_status ic0_factor(fmps_ppe *s, bool *ok, mps_err *e)
{
    if (s->lcap < s->nnz_cap || !s->diagpos) {
        mps_free(s->lval);
        mps_free(s->diagpos);
        s->lval = mps_alloc(s->nnz_cap * sizeof(double));
        s->diagpos = mps_alloc((s->n_cap + 1) * sizeof(int));
        if (!s->lval || !s->diagpos)
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (IC(0))");
        s->lcap = s->nnz_cap;
    }
    const int *cp = s->colp, *ri = s->rowi;
    double *L = s->lval;
    for (size_t u = 0; u < s->nu; u++) {
        int k = cp[u];
        while ((size_t)ri[k] < u)
            k++;
        s->diagpos[u] = k;
    }
    *ok = true;
    for (size_t u = 0; u < s->nu; u++) {
        int du = s->diagpos[u];
        double dsum = s->val[du];
        for (int k = cp[u]; k < du; k++) {
            size_t c = (size_t)ri[k];
            double sum = s->val[k];
            int i1 = cp[u], i2 = cp[c], e2 = s->diagpos[c];
            while (i1 < k && i2 < e2) { /* sum over common columns < c of rows u and c */
                if (ri[i1] == ri[i2])
                    sum -= L[i1++] * L[i2++];
                else if (ri[i1] < ri[i2])
                    i1++;
                else
                    i2++;
            }
            L[k] = sum / L[e2];
            dsum -= L[k] * L[k];
        }
        if (!(dsum > 0.0)) {
            *ok = false;
            return MPS_OK;
        }
        L[du] = sqrt(dsum);
    }
    return MPS_OK;
}

static void precond_ic0(const fmps_ppe *s, const double *r, double *z)
{
    const int *cp = s->colp, *ri = s->rowi, *dp = s->diagpos;
    const double *L = s->lval;
    for (size_t u = 0; u < s->nu; u++) { /* L y = r */
        double acc = r[u];
        for (int k = cp[u]; k < dp[u]; k++)
            acc -= L[k] * z[ri[k]];
        z[u] = acc / L[dp[u]];
    }
    for (size_t v = s->nu; v-- > 0;) { /* L^T z = y */
        z[v] /= L[dp[v]];
        for (int k = cp[v]; k < dp[v]; k++)
            z[ri[k]] -= L[k] * z[v];
    }
}

enum precond_kind { PRECOND_SGS, PRECOND_IC0, PRECOND_AMG };

static void precond(const fmps_ppe *s, int kind, const double *r, double *z)
{
    if (kind == PRECOND_AMG)
        fmps_amg_apply(s->amg, r, z);
    else if (kind == PRECOND_IC0)
        precond_ic0(s, r, z);
    else
        precond_sgs(s, r, z);
}

/* AMG_REUSE_RULE. A kept hierarchy serves a step when (1) it has served fewer than
 * amg_reuse steps since its build, (2) the last solve took at most
 * FMPS_AMG_REUSE_SLACK iterations more than the build step's solve (on the Lobovsky
 * case a build costs as much as ~7 CG iterations, 27 M against 3.9 M instructions, so
 * a hierarchy that costs 3 more per step is due; 2 measured the same), and (3) at least
 * FMPS_AMG_REUSE_COVER of this step's unknowns were unknowns at the build (the
 * others get no coarse correction). The rule reads only the counters and the
 * hierarchy, which are checkpointed (fmps_ppe_save), so a restarted run takes the same
 * decisions as an uninterrupted one. */
#define FMPS_AMG_REUSE_SLACK 3
#define FMPS_AMG_REUSE_COVER 0.95

static bool amg_reuse_due(const fmps_ppe *s)
{
    return s->o.amg_reuse > 0 && s->amg_age < s->o.amg_reuse &&
           s->amg_last_iters <= s->amg_build_iters + FMPS_AMG_REUSE_SLACK;
}

static mps_status amg_prepare(fmps_ppe *s, bool *ok, mps_err *e)
{
    fmps_csr A = {.n = s->nu, .ptr = s->colp, .idx = s->rowi, .val = s->val};
    s->amg_built_now = false;
    if (amg_reuse_due(s)) {
        size_t mapped = 0;
        MPS_TRY(fmps_amg_reuse(s->amg, &A, s->row_id, &mapped, ok, e));
        if (*ok && (double)mapped >= FMPS_AMG_REUSE_COVER * (double)s->nu) {
            s->amg_age++;
            return MPS_OK;
        }
    }
    MPS_TRY(fmps_amg_setup(s->amg, &A, s->row_id, s->id_count, ok, e));
    s->amg_built_now = true;
    s->amg_age = 0;
    return MPS_OK;
}

/* Set up the configured preconditioner for this step's matrix; a factorisation
 * that fails (non-positive pivot) falls back to symmetric Gauss-Seidel. */
static mps_status precond_setup(fmps_ppe *s, int *kind, mps_err *e)
{
    bool ok = false;
    *kind = PRECOND_SGS;
    if (s->o.pcg_precond == FMPS_PRECOND_AMG) {
        MPS_TRY(amg_prepare(s, &ok, e));
        if (ok)
            *kind = PRECOND_AMG;
    } else if (s->o.pcg_precond == FMPS_PRECOND_IC0) {
        MPS_TRY(ic0_factor(s, &ok, e));
        if (ok)
            *kind = PRECOND_IC0;
    }
    return MPS_OK;
}

/* ---- PCG in one parallel region (PCG_TEAM) ---------------------------------------
 * The whole CG loop runs inside one parallel region: every vector loop is split into the
 * AMG smoother's fixed blocks of FMPS_AMG_BLOCK rows, each thread takes the same
 * contiguous share of them in every phase (fmps_amg_team_blocks), and the phases are
 * separated by barriers, 6 per iteration with AMG (matrix-vector product and d.Aq; update
 * and ||r||^2 with the V-cycle's first sweep on the same blocks; 3 inside the V-cycle:
 * residual, restriction, coarse levels; the backward sweep with r.z), where a fork and a
 * join per loop cost 18 (docs/performance-fluid.md, "Fifth round"; 8 barriers before the
 * "Eighth round": the new direction has none, DIRECTION_BY_ALL, nor the prolongation,
 * PROLONG_IN_BACKWARD in fmps_amg.c).
 *
 * CHUNK_EXACT: the dot products have the bits of fmps_dot (a sequential sum over each
 * fixed chunk of FMPS_DOT_CHUNK rows, the chunks' sums added in order), whatever the
 * thread count, so that the solve is bit-identical to the loop of one parallel region per
 * kernel it replaces. The thread that owns a chunk's first row forms the chunk's sum over
 * its own rows (the head) inside the phase; after the phase's barrier every thread
 * continues each head over the chunk's remaining rows (those of the next thread: at most
 * a chunk per thread boundary, 512 rows on the Lobovsky case) and adds the chunks up, the
 * same operations in the same order on every thread, which therefore all take the same
 * decisions (convergence, breakdown). */
/* PHASE_NOINLINE: a phase is a function of its own; inlined into the CG loop, its inner
 * loops ran out of registers (the matrix-vector product reloaded its array bases from
 * the stack: +20 % instructions in the solve's vector work, callgrind). */
#if defined(__GNUC__)
#define PHASE_NOINLINE __attribute__((noinline))
#else
#define PHASE_NOINLINE
#endif

typedef struct pcg_outcome {
    long iterations;
    double rn, dq; /* final ||r||; d.Aq of a breakdown (not > 0), else 1 */
    double true_rn; /* ||b - A x|| of the final x, recomputed (residual_norm's bits) */
} pcg_outcome;

_Static_assert(FMPS_DOT_CHUNK % FMPS_AMG_BLOCK == 0, "a dot-product chunk must be whole blocks (CHUNK_EXACT)");

typedef struct chunk_dot {
    double *head; /* per chunk: the sequential sum from its first row ... */
    size_t *end;  /* ... up to this row (exclusive) */
} chunk_dot;

/* Does the block starting at row lo of this thread (whose rows start at row_lo) belong to
 * the head of its chunk? (Its sum then continues the previous block's, or starts at 0.0 at
 * the chunk's first row: chunk_starts.) */
static inline bool head_block(size_t lo, size_t row_lo) { return lo / FMPS_DOT_CHUNK * FMPS_DOT_CHUNK >= row_lo; }
static inline bool chunk_starts(size_t lo) { return lo % FMPS_DOT_CHUNK == 0; }

static void head_store(const chunk_dot *cd, size_t lo, size_t hi, double acc)
{
    cd->head[lo / FMPS_DOT_CHUNK] = acc;
    cd->end[lo / FMPS_DOT_CHUNK] = hi;
}

/* sum_k a_k b_k with fmps_dot's bits, from the heads (after the phase's barrier). */
static double chunk_total(const chunk_dot *cd, const double *a, const double *b, size_t n)
{
    double total = 0.0;
    for (size_t c = 0; c * FMPS_DOT_CHUNK < n; c++) {
        size_t c1 = (c + 1) * FMPS_DOT_CHUNK < n ? (c + 1) * FMPS_DOT_CHUNK : n;
        double sum = cd->head[c];
        for (size_t k = cd->end[c]; k < c1; k++)
            sum += a[k] * b[k];
        total += sum;
    }
    return total;
}

/* The CSR arrays in locals: the compiler cannot tell that the stores of a phase leave the
 * members of the fmps_ppe unchanged, and would reload them for every row. */
typedef struct csr_view {
    const int *ptr, *idx;
    const double *val;
} csr_view;

static inline double matvec_row(csr_view A, const double *x, size_t u)
{
    double sum = 0.0;
    for (int k = A.ptr[u]; k < A.ptr[u + 1]; k++)
        sum += A.val[k] * x[A.idx[k]];
    return sum;
}

static void block_rows(size_t blk, size_t n, size_t *lo, size_t *hi)
{
    *lo = blk * FMPS_AMG_BLOCK;
    *hi = *lo + FMPS_AMG_BLOCK < n ? *lo + FMPS_AMG_BLOCK : n;
}

/* z = M^-1 r on this thread's blocks and r.z: AMG by the team (its first sweep was done
 * with the update of r), IC(0) and SGS by one thread. Ends with a barrier. */
static PHASE_NOINLINE double team_precond(const fmps_ppe *s, int kind, size_t blo, size_t bhi, const chunk_dot *cd)
{
    size_t nu = s->nu, row_lo = blo * FMPS_AMG_BLOCK;
    const double *r = s->r;
    double *z = s->z, acc = 0.0;
    if (kind == PRECOND_AMG)
        fmps_amg_team_finish(s->amg, r, z);
    else {
#pragma omp single
        precond(s, kind, r, z);
    }
    for (size_t blk = blo; blk < bhi; blk++) {
        size_t lo, hi;
        block_rows(blk, nu, &lo, &hi);
        if (!head_block(lo, row_lo))
            continue;
        double sum = chunk_starts(lo) ? 0.0 : acc;
        for (size_t u = lo; u < hi; u++)
            sum += r[u] * z[u];
        head_store(cd, lo, hi, acc = sum);
    }
#pragma omp barrier
    return chunk_total(cd, r, z, nu);
}

/* r = b - A x (or, after the first, r -= alpha q with x += alpha d) on this thread's blocks,
 * ||r||^2, and the V-cycle's forward sweep of the same blocks. Ends with a barrier. */
static PHASE_NOINLINE double team_residual(fmps_ppe *s, int kind, size_t blo, size_t bhi, bool first, double alpha,
                            const double *d, const chunk_dot *cd)
{
    size_t nu = s->nu, row_lo = blo * FMPS_AMG_BLOCK;
    double *x = s->x, *r = s->r, acc = 0.0;
    const double *b = s->b, *q = s->q;
    const csr_view A = {s->colp, s->rowi, s->val};
    for (size_t blk = blo; blk < bhi; blk++) {
        size_t lo, hi;
        block_rows(blk, nu, &lo, &hi);
        double sum = chunk_starts(lo) ? 0.0 : acc;
        if (first)
            for (size_t u = lo; u < hi; u++) {
                r[u] = b[u] - matvec_row(A, x, u);
                sum += r[u] * r[u];
            }
        else
            for (size_t u = lo; u < hi; u++) {
                x[u] += alpha * d[u];
                r[u] -= alpha * q[u];
                sum += r[u] * r[u];
            }
        if (head_block(lo, row_lo))
            head_store(cd, lo, hi, sum);
        acc = sum;
        if (kind == PRECOND_AMG)
            fmps_amg_forward_block(s->amg, blk, r);
    }
#pragma omp barrier
    return chunk_total(cd, r, r, nu);
}

/* q = A x on this thread's blocks, minus b when b is given, with the chunked sum of x.q (no b)
 * or q.q (with b). Ends with a barrier. Inlined into its two callers with b constant, so each
 * keeps its own loop. */
static inline double team_product(fmps_ppe *s, size_t blo, size_t bhi, const chunk_dot *cd, const double *x,
                                  const double *b)
{
    size_t nu = s->nu, row_lo = blo * FMPS_AMG_BLOCK;
    double *q = s->q, acc = 0.0;
    const csr_view A = {s->colp, s->rowi, s->val};
    for (size_t blk = blo; blk < bhi; blk++) {
        size_t lo, hi;
        block_rows(blk, nu, &lo, &hi);
        double sum = chunk_starts(lo) ? 0.0 : acc;
        for (size_t u = lo; u < hi; u++) {
            q[u] = matvec_row(A, x, u);
            if (b) {
                q[u] -= b[u];
                sum += q[u] * q[u];
            } else {
                sum += x[u] * q[u];
            }
        }
        if (head_block(lo, row_lo))
            head_store(cd, lo, hi, sum);
        acc = sum;
    }
#pragma omp barrier
    return b ? chunk_total(cd, q, q, nu) : chunk_total(cd, x, q, nu);
}

/* q = A d and d.q on this thread's blocks (d: its private direction). Ends with a barrier. */
static PHASE_NOINLINE double team_matvec(fmps_ppe *s, size_t blo, size_t bhi, const double *d, const chunk_dot *cd)
{
    return team_product(s, blo, bhi, cd, d, NULL);
}

/* DIRECTION_BY_ALL: d = z + beta d (the first: d = z) on all rows, by every thread into its
 * private d: no barrier between the direction and the matrix-vector product. Every thread
 * forms each row with the same operation, so all copies hold the same bits. All rows, not
 * only those the thread's product reads: d.q's chunks are continued over the next thread's
 * rows (CHUNK_EXACT), and on this case the product's rows span nearly all rows anyway (the
 * walls, stored after the fluid, couple to fluid rows everywhere). (The first direction was
 * z + 0 d; a copy differs only for z = -0.0, where the sign of a zero changes no sum.) */
static PHASE_NOINLINE void team_direction(const fmps_ppe *s, bool first, double beta, double *d)
{
    const double *z = s->z;
    size_t nu = s->nu;
    if (first)
        memcpy(d, z, nu * sizeof(double));
    else
        for (size_t u = 0; u < nu; u++)
            d[u] = z[u] + beta * d[u];
}

/* ||A x - b|| with residual_norm's bits, on the team (the final check of a solve). */
static PHASE_NOINLINE double team_true_residual(fmps_ppe *s, size_t blo, size_t bhi, const chunk_dot *cd)
{
    return sqrt(team_product(s, blo, bhi, cd, s->x, s->b));
}

/* The CG loop, run by every thread of the region (PCG_TEAM). */
static void pcg_team(fmps_ppe *s, int kind, double tol, pcg_outcome *out)
{
    size_t nu = s->nu, nc = (nu + FMPS_DOT_CHUNK - 1) / FMPS_DOT_CHUNK, blo, bhi;
    /* four sets of heads: a phase's heads are read by all threads after its barrier, so the
     * next phase that writes the same set must be at least one barrier later */
    const chunk_dot rr = {s->parts, s->part_end}, rz_dot = {s->parts + nc, s->part_end + nc},
                    dq_dot = {s->parts + 2 * nc, s->part_end + 2 * nc},
                    check = {s->parts + 3 * nc, s->part_end + 3 * nc};
    size_t t = (size_t)omp_get_thread_num();
    double *d = t == 0 ? s->d : s->dteam[t];
    fmps_amg_team_blocks(nu, &blo, &bhi);
    if (kind == PRECOND_AMG)
        fmps_amg_team_begin(s->amg);
    double rn = sqrt(team_residual(s, kind, blo, bhi, true, 0.0, d, &rr));
    double rz = team_precond(s, kind, blo, bhi, &rz_dot), dq = 1.0;
    team_direction(s, true, 0.0, d);
    long it = 0;
    while (rn > tol && it < s->o.pcg_maxiter) {
        dq = team_matvec(s, blo, bhi, d, &dq_dot);
        if (!(dq > 0.0))
            break;
        rn = sqrt(team_residual(s, kind, blo, bhi, false, rz / dq, d, &rr));
        it++;
        if (!(rn > tol)) /* converged: the next direction (one V-cycle) is not needed */
            break;
        double rz1 = team_precond(s, kind, blo, bhi, &rz_dot), beta = rz1 / rz;
        rz = rz1;
        team_direction(s, false, beta, d);
    }
    double true_rn = team_true_residual(s, blo, bhi, &check);
#pragma omp masked
    *out = (pcg_outcome){.iterations = it, .rn = rn, .dq = dq, .true_rn = true_rn};
}

static mps_status ensure_parts(fmps_ppe *s, size_t nc, mps_err *e)
{
    if (4 * nc <= s->parts_cap)
        return MPS_OK;
    mps_free(s->parts);
    mps_free(s->part_end);
    s->parts = mps_alloc(4 * nc * sizeof(double) + 8);
    s->part_end = mps_alloc(4 * nc * sizeof(size_t) + 8);
    if (!s->parts || !s->part_end)
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PCG, %zu unknowns)", s->nu);
    s->parts_cap = 4 * nc;
    return MPS_OK;
}

/* The private directions of threads 1 .. threads-1 (DIRECTION_BY_ALL; thread 0 uses d). */
static mps_status ensure_team(fmps_ppe *s, size_t threads, mps_err *e)
{
    if (threads > s->dteam_count) { /* new slots are NULL (mps_alloc zeroes) */
        double **v = mps_alloc(threads * sizeof *v);
        if (!v)
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PCG team)");
        for (size_t t = 0; t < s->dteam_count; t++)
            v[t] = s->dteam[t];
        mps_free(s->dteam);
        s->dteam = v;
        s->dteam_count = threads;
    }
    if (s->nu > s->dteam_cap || !s->dteam_cap) { /* too short: reallocate all, with room to grow */
        for (size_t t = 0; t < s->dteam_count; t++) {
            mps_free(s->dteam[t]);
            s->dteam[t] = NULL;
        }
        s->dteam_cap = s->nu + s->nu / 4 + 16;
    }
    for (size_t t = 1; t < s->dteam_count; t++)
        if (!s->dteam[t] && !(s->dteam[t] = mps_alloc(s->dteam_cap * sizeof(double))))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory (PCG team, %zu unknowns)", s->nu);
    return MPS_OK;
}

/* Conjugate gradients preconditioned by AMG, IC(0) or symmetric Gauss-Seidel, warm-started
 * from x. Converged when ||b - A x|| <= pcg_tol ||b||. */
static mps_status solve_pcg(fmps_ppe *s, fmps_ppe_stats *st, mps_err *e)
{
    size_t nu = s->nu;
    double *x = s->x, *dinv = s->dinv;
    int kind;
    MPS_TRY(precond_setup(s, &kind, e));
    if (kind == PRECOND_SGS) { /* only SGS reads D^-1 (AMG and IC(0) keep their own) */
#pragma omp parallel for schedule(static) if (nu > FMPS_PAR_MIN)
        for (size_t u = 0; u < nu; u++)
            for (int k = s->colp[u]; k < s->colp[u + 1]; k++)
                if ((size_t)s->rowi[k] == u)
                    dinv[u] = 1.0 / s->val[k];
    }
    if (kind == PRECOND_AMG && !fmps_amg_team_ready(s->amg))
        kind = PRECOND_SGS; /* a one-level hierarchy: never on a PPE of more than a few rows */
    double bn = sqrt(fmps_dot(s->b, s->b, nu));
    st->iterations = 0;
    if (bn == 0.0) {
        memset(x, 0, nu * sizeof(double));
        st->residual = 0.0;
        return MPS_OK;
    }
    MPS_TRY(ensure_parts(s, (nu + FMPS_DOT_CHUNK - 1) / FMPS_DOT_CHUNK, e));
    size_t team = nu > FMPS_PAR_MIN ? (size_t)omp_get_max_threads() : 1;
    MPS_TRY(ensure_team(s, team, e));
    if (kind == PRECOND_AMG)
        MPS_TRY(fmps_amg_team_reserve(s->amg, team, e));
    double tol = s->o.pcg_tol * bn;
    pcg_outcome out = {0};
#pragma omp parallel if (nu > FMPS_PAR_MIN)
    pcg_team(s, kind, tol, &out);
    long it = out.iterations;
    if (!(out.dq > 0.0))
        return mps_err_set(e, MPS_ERR_NUMERIC,
                           "fluid.mps: PCG breakdown at iteration %ld (d.Ad = %g): PPE matrix not positive definite",
                           it, out.dq);
    st->iterations = it;
    if (kind == PRECOND_AMG) {
        st->amg_rebuilt = s->amg_built_now;
        s->amg_last_iters = it;
        if (s->amg_built_now)
            s->amg_build_iters = it;
    }
    st->residual = out.true_rn / bn; /* residual_norm(s, x), formed by the team */
    if (!(out.rn <= tol) || !isfinite(st->residual))
        return mps_err_set(e, MPS_ERR_NUMERIC,
                           "fluid.mps: PCG did not converge: relative residual %.3g after %ld iterations "
                           "(pcg_tol %g, pcg_maxiter %ld). Raise [fluid] pcg_maxiter or use ppe_solver = cholmod",
                           st->residual, it, s->o.pcg_tol, s->o.pcg_maxiter);
    return MPS_OK;
}

mps_status fmps_ppe_solve(fmps_ppe *s, const fmps_view *v, mps_real *p, fmps_ppe_stats *st, mps_err *e)
{
    memset(st, 0, sizeof *st);
    st->unknowns = s->nu;
    st->nnz = s->nnz;
    st->isolated = s->isolated;
    for (size_t u = 0; u < s->nu; u++) {
        s->x[u] = p[s->part[u]]; /* warm start (PCG) */
        s->row_id[u] = v->id ? v->id[s->part[u]] : (int32_t)s->part[u];
    }
    s->id_count = v->n;
    if (s->nu > 0) {
        if (s->o.solver == FMPS_SOLVER_CHOLMOD)
            MPS_TRY(solve_cholmod(s, st, e));
        else
            MPS_TRY(solve_pcg(s, st, e));
    }
    size_t ndir = 0;
    for (size_t i = 0; i < v->n; i++) {
        if (s->unk[i] >= 0)
            p[i] = s->x[s->unk[i]];
        else {
            ndir += fmps_carries_pressure(v->role[i]);
            p[i] = 0.0;
        }
    }
    st->dirichlet = ndir;
    return MPS_OK;
}

/* ---- checkpoint --------------------------------------------------------------- */
mps_status fmps_ppe_save(const fmps_ppe *s, mps_blob *b)
{
    int64_t counters[3] = {s->amg_age, s->amg_build_iters, s->amg_last_iters};
    MPS_TRY(mps_blob_put(b, "fluid.amg.counters", counters, sizeof counters));
    return s->amg ? fmps_amg_save(s->amg, b, "fluid.amg") : MPS_OK;
}

mps_status fmps_ppe_load(fmps_ppe *s, mps_blob *b, mps_err *e)
{
    int64_t counters[3];
    MPS_TRY(mps_blob_get(b, "fluid.amg.counters", counters, sizeof counters));
    s->amg_age = (long)counters[0];
    s->amg_build_iters = (long)counters[1];
    s->amg_last_iters = (long)counters[2];
    return s->amg ? fmps_amg_load(s->amg, b, "fluid.amg", e) : MPS_OK;
}
