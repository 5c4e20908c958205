/* fluid.mps — internal interface of the projection MPS fluid plugin.
 *
 * The numerics (fmps_ops.c, fmps_ppe.c) work on plain arrays described by an
 * fmps_view, so that unit tests can drive them without a running core; the
 * plugin glue (fmps_plugin.c) fills the view from the core's fields. */
#ifndef FMPS_H
#define FMPS_H

#include <stdbool.h>

#include "mpsfsi/kernels.h"
#include "mpsfsi/neighbours.h"
#include "mpsfsi/particles.h"
#include "mpsfsi/plugin.h"
#include "mpsfsi/types.h"

/* Loops over fewer items run serially: a parallel region costs more than it
 * saves on small problems, and idle OpenMP threads spin on a loaded machine. */
#define FMPS_PAR_MIN 4096

enum fmps_source { FMPS_SOURCE_STANDARD = 0, FMPS_SOURCE_HS = 1 };
enum fmps_laplacian { FMPS_LAP_STANDARD = 0, FMPS_LAP_HL = 1 };
enum fmps_gradient { FMPS_GRAD_STANDARD = 0, FMPS_GRAD_GC = 1 };
enum fmps_solver { FMPS_SOLVER_CHOLMOD = 0, FMPS_SOLVER_PCG = 1 };
enum fmps_precond { FMPS_PRECOND_IC0 = 0, FMPS_PRECOND_SGS = 1, FMPS_PRECOND_AMG = 2 };
enum fmps_gc_wall { FMPS_GC_WALL_GC = 0, FMPS_GC_WALL_STANDARD = 1 };
enum fmps_multires { FMPS_MR_OFF = 0, FMPS_MR_VOLUME = 1, FMPS_MR_COMMON = 2, FMPS_MR_MAX = 3 };
enum fmps_fs_aux { FMPS_FS_SCAN = 0, FMPS_FS_COUNT = 1, FMPS_FS_NONE = 2, FMPS_FS_AUTO = 3 };
/* free-surface test of a candidate with a structure particle in its support */
enum fmps_fs_structure { FMPS_FSS_COUNT = 0, FMPS_FSS_SECTOR = 1 };

/* multires = common: the lattice constants of a row of particles of diameter d < d_max, whose
 * own lattice is seen with the support re d_max = (re d_max/d) d (MR-3), as factors onto the
 * constants of the reference lattice (those of fmps_opts), so that every later comparison with
 * n0, N0 and the source's normalisations stays as it is. */
#define FMPS_MR_MAX_DIAMETERS 8
typedef struct fmps_mr_row {
    mps_real d;       /* the row's diameter */
    mps_real nd;      /* n0 / n0_d: onto n_i */
    mps_real count;   /* N0 / N0_d: onto the neighbour count */
    mps_real div;     /* n0_div / n0_div_d: onto Dn/Dt */
    mps_real lap_inv; /* 1 / L_d: onto the PPE row's source (and compressibility) */
    mps_real visc;    /* L_visc,d: onto nu lap u */
} fmps_mr_row;

/* Scheme switches and constants, resolved once from the [fluid] section. */
typedef struct fmps_opts {
    mps_kernel kernel;
    mps_real re_ratio;      /* influence radius / particle diameter */
    int source, laplacian, gradient, solver;
    int gc_wall;            /* enum fmps_gc_wall: GC or the standard gradient beside fixed walls */
    bool ecs, ds, clamp_negative;
    mps_real source_relax;  /* gamma of the standard (number-density) source */
    mps_real alpha_ds;      /* Eq. 7: active range d_ij = alpha_ds (d_i + d_j)/2 */
    bool collision;         /* standard MPS collision model (the pre-DS pair regulariser) */
    mps_real collision_dist;/* collision when closer than collision_dist d_ij */
    mps_real restitution;   /* coefficient of restitution of the collision model */
    mps_real nu;            /* kinematic viscosity [m^2/s] */
    mps_real rho;           /* fluid density of the PPE [kg/m^3] */
    mps_real beta_fs;       /* free surface: n* < beta n0 */
    int fs_aux;             /* enum fmps_fs_aux: auxiliary free-surface criterion */
    mps_real fs_count_ratio;/* free surface (fs_aux = count): neighbour count < ratio * N0 */
    int fs_structure;       /* enum fmps_fs_structure: the test next to a structure */
    mps_real sound_speed;   /* artificial compressibility of the PPE, 0 = off */
    mps_real courant, courant_speed, visc_number; /* time-step limits */
    mps_real cholmod_switch; /* CHOLMOD's supernodal_switch: supernodal when flops/nnz(L) >= this */
    mps_real pcg_tol;
    long pcg_maxiter;
    int pcg_precond;        /* enum fmps_precond */
    long amg_reuse;         /* AMG hierarchy kept for up to this many further steps (0: rebuilt every step) */
    /* Multi-resolution (docs/theory-multiresolution.md). multires = volume: every pair weight
     * w(r_ij, re d_ij) is multiplied by the neighbour's volume share (d_j/d_ij)^2 (MR-1);
     * common: the support is re d_max for every pair (one domain of influence for all
     * scales, Tsuruta et al. 2016) and the share (d_j/d_max)^2. Either way each PPE row i is
     * multiplied by d_i^2/mr_vref2 to keep the matrix symmetric (MR-4). mr_vref2 = d_min^2
     * and mr_dmax = d_max of the scene: a single-resolution scene multiplies by 1. */
    int multires;           /* enum fmps_multires */
    bool mr_active;         /* multires != off and the scene has more than one diameter */
    bool one_diam;          /* every particle has the same diameter (fmps_mr_prepare) */
    mps_real mr_vref2, mr_dmax;
    fmps_mr_row mr_rows[FMPS_MR_MAX_DIAMETERS]; /* multires = common, diameters < d_max */
    int mr_nrows;
    /* Lattice constants for a unit diameter (scale with d_ij^-2 where noted). */
    mps_real n0;            /* number density of the perfect lattice */
    mps_real n0_count;      /* neighbour count of the perfect lattice */
    mps_real n0_div;        /* -sum r w'(r) / D on the lattice: normalises Dn/Dt into -div u */
    mps_real lap_k1;        /* PPE Laplacian normalisation * d^2 (2 D / sum r^2 h), scheme in force */
    mps_real lap_std_k1;    /* standard MPS Laplacian normalisation * d^2 (viscosity): 2D/(lambda0 n0) */
} fmps_opts;

/* Particle arrays the numerics touch (all length n, pos/vel interleaved). */
typedef struct fmps_view {
    size_t n;
    mps_real *pos, *vel;
    const mps_real *acc, *diam, *mass;
    const int32_t *role;
    const int32_t *id;      /* persistent particle ids in [0, n) (NULL: the index is the id) */
    const mps_nlist *nl;
    /* Optional (NULL: computed per pair): fmps_sums.grad_w formed at exactly these
     * positions and lists; the GC gradient then skips the distance and the kernel. */
    const mps_real *grad_w;
    /* The fluid block [fluid_begin, fluid_end) (the core stores roles in contiguous blocks,
     * fluid first; particles.h); an empty block (e.g. a unit test's cloud): even splits. */
    size_t fluid_begin, fluid_end;
} fmps_view;

/* BALANCED_ROWS: the rows [lo, hi) of the calling thread of a parallel region in the loops
 * over particles whose work is uneven along the index (the pair passes, the free-surface
 * flags, the GC gradient, DS): contiguous ranges holding equal numbers of fluid particles.
 * An even split of the index range gave the first thread 1.6-2.0x the second's work there
 * (the walls and dummies, stored after the fluid, do little or nothing); chunks dealt
 * round-robin or dynamically balanced the work too but were slower over the full Lobovsky
 * run: the later stages read each row's results on another thread (docs/performance-
 * fluid.md, "Seventh round"). Every row writes only its own outputs, so the split changes
 * no bit. Called outside a parallel region: all rows. */
void fmps_thread_rows(const fmps_view *v, size_t *lo, size_t *hi);

/* ---- kernel helpers (fmps_ops.c) ------------------------------------------ */
mps_status fmps_opts_lattice(fmps_opts *o, mps_err *e); /* fills n0, n0_count, lap_k1 */
/* Multi-resolution constants from the scene's diameters (dummies included): mr_vref2 = d_min^2,
 * mr_dmax, and with multires = common the rows' lattice factors (fmps_mr_row). Error when
 * more than FMPS_MR_MAX_DIAMETERS diameters are below d_max. */
mps_status fmps_mr_prepare(fmps_opts *o, const mps_real *diam, size_t n, mps_err *e);
/* The lattice factors of a row of diameter d, NULL where they are all 1. */
static inline const fmps_mr_row *fmps_mr_row_of(const fmps_opts *o, mps_real d)
{
    for (int k = 0; k < o->mr_nrows; k++)
        if (o->mr_rows[k].d == d)
            return &o->mr_rows[k];
    return NULL;
}
static inline mps_real fmps_dij(const fmps_view *v, size_t i, size_t j)
{
    return 0.5 * (v->diam[i] + v->diam[j]); /* d_ij of Eq. 7, the pair's diameter */
}
/* The diameter D_ij whose multiple re D_ij is the pair's support (MR-2): d_ij = (d_i + d_j)/2
 * (off, volume), the scene's d_max (common) or max(d_i, d_j) (max: a particle sees every finer
 * neighbour within its own support). In a single-resolution scene all are d exactly. */
static inline mps_real fmps_support_d(const fmps_opts *o, mps_real di, mps_real dj)
{
    if (!o->mr_active) /* every mode's D_ij, to the bit, when all diameters are equal */
        return 0.5 * (di + dj);
    if (o->multires == FMPS_MR_COMMON)
        return o->mr_dmax;
    if (o->multires == FMPS_MR_MAX)
        return di > dj ? di : dj;
    return 0.5 * (di + dj);
}
/* MR-1: the share (d_j/D_ij)^2 of a pair weight, 1 with multires = off. For d_j = D_ij it is
 * 1 exactly, so a single-resolution scene keeps its bits. */
static inline mps_real fmps_vol_share(const fmps_opts *o, mps_real di, mps_real dj)
{
    if (!o->mr_active)
        return 1.0;
    mps_real s = fmps_support_d(o, di, dj);
    if (dj == s)
        return 1.0;
    mps_real q = dj / s;
    return q * q;
}
/* MR-4: the factor d_i^2 / d_min^2 of PPE row i (1 with multires = off or for d_i = d_min). */
static inline mps_real fmps_row_scale(const fmps_opts *o, mps_real di)
{
    if (!o->mr_active || !(o->mr_vref2 > 0.0))
        return 1.0;
    return di * di / o->mr_vref2;
}
static inline bool fmps_carries_pressure(int32_t role)
{
    return role == MPS_ROLE_FLUID || role == MPS_ROLE_WALL || role == MPS_ROLE_SOLID;
}

/* ---- operators (fmps_ops.c) --------------------------------------------- */
/* Number density n_i and neighbour count (inside the support) at the view's positions
 * (0 for dummy particles, which only complete the sums of others). */
void fmps_number_density(const fmps_opts *o, const fmps_view *v, mps_real *nd, mps_real *count);
/* Dn/Dt_i = sum_j w'(r_ij) (r_ij . u_ij)/|r_ij| (Khayyer & Gotoh 2009). */
void fmps_dndt(const fmps_opts *o, const fmps_view *v, mps_real *dndt);
/* Explicit viscosity + acc: u* = u + dt (nu lap u + acc) for fluid particles. */
void fmps_predict_velocity(const fmps_opts *o, const fmps_view *v, mps_real dt, mps_real *scratch2);
/* <grad p>_i (Eq. 5-6 with GC, or standard MPS with p_hat), without A_DS. */
void fmps_grad_p(const fmps_opts *o, const fmps_view *v, const mps_real *p, size_t i, mps_real g[2]);
/* DS (Eq. 7): velocity increment of particle i from the pairs closer than d_ij.
 * pos_k: positions at the start of the step (for the parallel/normal split). */
void fmps_ds_dvel(const fmps_opts *o, const fmps_view *v, const mps_real *pos_k, mps_real dt,
                  size_t i, mps_real du[2]);
/* Per fluid particle i: u += du, r += dt du (the pressure correction, DS, the collision
 * model), and u* = u + dt (lapu + acc) (the predictor); inline for the loops that fuse them
 * with other per-particle work (fmps_plugin.c). */
static inline void fmps_increment_particle(const fmps_view *v, const mps_real *du, mps_real dt, size_t i)
{
    v->vel[2 * i] += du[2 * i];
    v->vel[2 * i + 1] += du[2 * i + 1];
    v->pos[2 * i] += dt * du[2 * i];
    v->pos[2 * i + 1] += dt * du[2 * i + 1];
}
static inline void fmps_predict_particle(const fmps_view *v, mps_real dt, const mps_real *lapu, size_t i)
{
    v->vel[2 * i] += dt * (lapu[2 * i] + v->acc[2 * i]);
    v->vel[2 * i + 1] += dt * (lapu[2 * i + 1] + v->acc[2 * i + 1]);
}
/* Standard MPS collision model: for every pair closer than collision_dist d_ij that
 * approaches, the normal relative velocity is reversed with the coefficient of
 * restitution (walls, dummies and solid particles do not move: the fluid particle takes
 * it all); r* += dt (u_new - u*). Fluid particles only; scratch2 holds 2 n reals. */
void fmps_collision(const fmps_opts *o, const fmps_view *v, mps_real dt, mps_real *scratch2);
/* Laplacian pair coefficient (without the 1/d_ij^2 normalisation) for r. */
mps_real fmps_lap_weight(const fmps_opts *o, mps_real r, mps_real re);

/* The pair sums of one position state, formed in one pass over the neighbour lists
 * (fmps_pair_sums): each pair's distance and kernel are evaluated once for all of them
 * instead of once per operator. A NULL member is not formed. The single-purpose functions
 * named in brackets are this pass with their members only, so every value is the same to
 * the bit whichever members a pass forms together. */
typedef struct fmps_sums {
    mps_real *nd, *count; /* [n] number density, neighbour count (fmps_number_density) */
    mps_real *dndt;       /* [n] Dn/Dt at the view's velocities (fmps_dndt) */
    mps_real *lapu;       /* [2n] nu lap u on fluid particles, 0 elsewhere (fmps_predict_velocity) */
    double *coef;         /* per neighbour-list entry: the PPE pair coefficient a_ij where i and j
                             carry pressure and r_ij < re_ij, -1 elsewhere (fmps_ppe_assemble;
                             it reads only the rows of its unknowns) */
    mps_real *grad_w;     /* per neighbour-list entry: w(r_ij) where j carries pressure and
                             FMPS_R_MIN_FRAC re_ij <= r_ij < re_ij, 0 elsewhere (fmps_grad_p) */
} fmps_sums;
void fmps_pair_sums(const fmps_opts *o, const fmps_view *v, const fmps_sums *out);

/* ---- pressure Poisson equation (fmps_ppe.c) ------------------------------- */
typedef struct fmps_ppe fmps_ppe;
mps_status fmps_ppe_create(fmps_ppe **out, const fmps_opts *o, mps_err *e);
void fmps_ppe_destroy(fmps_ppe **p);

/* Inputs of one PPE solve. */
typedef struct fmps_ppe_in {
    mps_real dt;
    const mps_real *nd;      /* n* at the PPE positions */
    const mps_real *count;   /* neighbour count */
    const mps_real *dndt;    /* (Dn/Dt)* (HS), may be NULL for the standard source */
    const mps_real *nd_k;    /* n^k (ECS) */
    const mps_real *dndt_k;  /* (Dn/Dt)^k (ECS) */
    const mps_real *p_prev;  /* p^k (compressibility term) */
    const double *coef;      /* fmps_sums.coef at the PPE positions, or NULL (formed here) */
} fmps_ppe_in;

/* Solve statistics. */
typedef struct fmps_ppe_stats {
    size_t unknowns, nnz, dirichlet, isolated;
    long iterations;
    double residual; /* ||A p - b|| / ||b|| */
    bool reused_symbolic;
    bool amg_rebuilt;   /* PCG + AMG: the hierarchy was built for this step's matrix (not reused) */
} fmps_ppe_stats;

/* Flag free-surface particles, assemble A p = b (CSC, symmetric). fs[n] receives 1
 * for Dirichlet particles. */
mps_status fmps_ppe_assemble(fmps_ppe *s, const fmps_view *v, const fmps_ppe_in *in, int32_t *fs,
                             mps_err *e);
/* Solve and scatter into p[n] (warm start from p for PCG); p = 0 on Dirichlet particles. */
mps_status fmps_ppe_solve(fmps_ppe *s, const fmps_view *v, mps_real *p, fmps_ppe_stats *st,
                          mps_err *e);

/* Checkpoint of the solver state a restart needs to continue bit-identically (the
 * AMG hierarchy kept across steps and its rebuild counters). */
mps_status fmps_ppe_save(const fmps_ppe *s, mps_blob *b);
mps_status fmps_ppe_load(fmps_ppe *s, mps_blob *b, mps_err *e);

/* Deterministic dot product (fixed chunks, independent of the thread count). */
double fmps_dot(const double *a, const double *b, size_t n);

#endif
