/* fluid.mps — projection MPS fluid (paper section 2.1, Eqs. 1-7): plugin glue.
 *
 * One outer step:
 *   PREDICT   n^k, (Dn/Dt)^k (for ECS); u* = u + dt (nu lap u + acc); r* = r + dt u*
 *   PRESSURE  n*, free surface, PPE assembly (ppe_assemble) and solve (ppe_solve)
 *   CORRECT   u = u* - dt/rho <grad p> (+ DS); r = r* + dt (u - u*); prescribed walls
 *             move; wall-crossing check.
 * Solid particles are moving boundaries: pressure unknowns whose velocity enters
 * the source; they are never moved here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mpsfsi/core.h"
#include "mpsfsi/fluid.h"
#include "mpsfsi/plugin.h"

#include "fmps.h"

#define NOLIM (MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX)

static const mps_param fmps_params[] = {
    {"kernel", MPS_PARAM_CHOICE, "wendland", 0, 0, 0, "wendland|mps", 0, NULL,
     "Weight function: 5th-order Wendland (the paper's) or the classic MPS weight re/r - 1."},
    {"re", MPS_PARAM_REAL, "2.4", 2.0, 10.0, 0, NULL, 0, "",
     "Influence radius as a multiple of the particle diameter (at least 2)."},
    {"viscosity", MPS_PARAM_REAL, "1e-6", 0.0, 10.0, 0, NULL, 0, "m^2/s",
     "Kinematic viscosity nu (explicit, standard MPS Laplacian)."},
    {"source", MPS_PARAM_CHOICE, "hs", 0, 0, 0, "standard|hs", 0, NULL,
     "PPE source: standard (number-density deviation) or HS (Khayyer & Gotoh 2009, Dn/Dt)."},
    {"source_relax", MPS_PARAM_REAL, "0.2", 0.0, 1.0, MPS_PARAM_MIN_OPEN, NULL, 0, "",
     "Relaxation gamma of the standard source gamma rho (n* - n0)/(n0 dt^2). 0.2 as MPS-Basic's relaxationCoefficientForPressure; the source's pressure per density error scales as gamma/dt^2, so the stable gamma shrinks with dt (still water, d0 = 0.025 m, dt = 1 ms: 0.2 quietest, see docs/validation-fluid.md)."},
    {"ecs", MPS_PARAM_BOOL, "true", 0, 0, NOLIM, NULL, 0, NULL,
     "ECS error-compensating source (Khayyer & Gotoh 2011), A_ECS of Eq. 4."},
    {"laplacian", MPS_PARAM_CHOICE, "hl", 0, 0, 0, "standard|hl", 0, NULL,
     "PPE Laplacian: standard MPS or HL (higher order, Khayyer & Gotoh 2010)."},
    {"gradient", MPS_PARAM_CHOICE, "gc", 0, 0, 0, "standard|gc", 0, NULL,
     "Pressure gradient: standard MPS (p_j - min p) or GC (Eq. 5-6, corrective matrix, p_j - p_i)."},
    {"gc_wall", MPS_PARAM_CHOICE, "gc", 0, 0, 0, "gc|standard", 0, NULL,
     "GC next to fixed walls: gc (also for fluid particles with dummies in their support) or standard (the standard gradient there, repulsive from the wall; quieter still water, see docs/theory-fluid.md)."},
    {"ds", MPS_PARAM_BOOL, "true", 0, 0, NOLIM, NULL, 0, NULL,
     "DS dynamic stabilisation (Tsuruta et al. 2013, Eq. 7)."},
    {"alpha_ds", MPS_PARAM_REAL, "0.9", 0.0, 1.0, MPS_PARAM_MIN_OPEN | MPS_PARAM_MAX_OPEN, NULL, 0, "",
     "DS active range: pairs closer than alpha_ds (d_i + d_j)/2 are pushed apart (Eq. 7). The paper's 0.8 left GC pairing noise in the hydrostatic tank; see docs/theory-fluid.md."},
    {"collision", MPS_PARAM_BOOL, "false", 0, 0, NOLIM, NULL, 0, NULL,
     "Standard MPS collision model (as in MPS-Basic; DS is its enhanced replacement): after the prediction, a fluid particle closer than collision_distance d to another particle and approaching it has the normal relative velocity reversed with the coefficient restitution. Off by default; the standard-scheme rows of docs/validation-fluid.md use it."},
    {"collision_distance", MPS_PARAM_REAL, "0.5", 0.0, 1.0, MPS_PARAM_MIN_OPEN | MPS_PARAM_MAX_OPEN, NULL, 0, "",
     "Collision model: pairs closer than this fraction of the pair diameter collide (MPS-Basic: 0.5)."},
    {"restitution", MPS_PARAM_REAL, "0.2", 0.0, 1.0, 0, NULL, 0, "",
     "Collision model: coefficient of restitution of the normal relative velocity (MPS-Basic: 0.2)."},
    {"courant", MPS_PARAM_REAL, "0.2", 0.0, 1.0, MPS_PARAM_MIN_OPEN, NULL, 0, "",
     "Courant number: dt <= courant d0 / max(u_max, courant_speed)."},
    {"courant_speed", MPS_PARAM_REAL, "0", 0.0, 1e6, 0, NULL, 0, "m/s",
     "The speed the Courant condition assumes at least (0: the fastest particle's alone). For an impact whose fastest flow is thinner than a particle at first: a wedge's spray jet moves at Wagner's 2 dc/dt = pi V / tan(deadrise), ten times the entry speed, long before a coarse fluid shows it, while the wetted edge moves a particle in a few steps. See docs/validation-wedge.md, \"Time step of the impact\"."},
    {"viscous_number", MPS_PARAM_REAL, "0.2", 0.0, 1.0, MPS_PARAM_MIN_OPEN, NULL, 0, "",
     "Viscous limit: dt <= viscous_number d0^2 / nu."},
    {"beta", MPS_PARAM_REAL, "0.97", 0.0, 1.0, MPS_PARAM_MIN_OPEN | MPS_PARAM_MAX_OPEN, NULL, 0, "",
     "Free surface: particles with n* < beta n0 get p = 0."},
    {"fs_aux", MPS_PARAM_CHOICE, "auto", 0, 0, 0, "scan|count|none|auto", 0, NULL,
     "Free surface, auxiliary test for a particle with n* < beta n0: scan (surface if it has fewer than 0.65 N0 neighbours, or fewer than 0.85 N0 and no particle within d of the point 2 d ahead along its outward normal), count (fewer neighbours than fs_count_ratio N0), none (beta alone, the standard MPS rule) or auto (scan with source = hs, none with source = standard: the number-density source of a particle kept as an unknown with n* < beta n0 measures missing neighbours, not compression). See docs/theory-fluid.md."},
    {"fs_count_ratio", MPS_PARAM_REAL, "0.8", 0.0, 1.0, 0, NULL, 0, "",
     "Free surface, fs_aux = count: a particle with n* < beta n0 is a surface one only if it also has fewer neighbours than this share of a full lattice's (0: beta alone decides)."},
    {"fs_structure", MPS_PARAM_CHOICE, "sector", 0, 0, 0, "count|sector", 0, NULL,
     "Free surface of a fluid candidate (n* < beta n0) with a structure particle in its support (fs_aux scan or count): count (fewer neighbours than fs_count_ratio N0) or sector (the count test; a dense candidate, n* >= 0.9 n0, that it flags must also have an empty sector wider than 120 deg among its fluid, wet-wall and dummy neighbours and the structure particles within 1.5 d: a particle in the stretched water under a slamming keel keeps its pressure, a surface or spray particle does not). See docs/theory-fluid.md."},
    {"clamp_negative", MPS_PARAM_BOOL, "false", 0, 0, NOLIM, NULL, 0, NULL,
     "Set negative pressures to 0 after the solve (off by default: it removes tension but is not mass-consistent; standard MPS codes such as MPS-Basic do it, and the standard-scheme rows of docs/validation-fluid.md use it)."},
    {"ppe_solver", MPS_PARAM_CHOICE, "cholmod", 0, 0, 0, "cholmod|pcg", 0, NULL,
     "PPE solver: CHOLMOD sparse Cholesky, or preconditioned CG (pcg_precond) warm-started from the last pressure."},
    {"cholmod_supernodal_switch", MPS_PARAM_REAL, "300", 0.0, 1e12, 0, NULL, 0, "",
     "CHOLMOD: a supernodal factorisation when the analysis' flops / nnz(L) is at least this, a simplicial LDL' one below (CHOLMOD's supernodal_switch, whose own default is 40; 0: always supernodal). The 2-D PPE has a ratio of about 80 / 140 / 250 / 320 / 400 at 2,500 / 7,200 / 28,800 / 45,000 / 80,000 unknowns. On the project's machine (Debian's reference BLAS) simplicial took 0.6-0.8x the wall time of supernodal up to 28,800 unknowns, about the same at 45,000 and 1.6x at 80,000: Debian's CHOLMOD forks a fixed team of 4 OpenMP threads (CHOLMOD_OMP_NUM_THREADS) in its supernodal code whatever [simulation] threads says, and on a small matrix their start and stop cost more than the factorisation gains (docs/performance-fluid.md, \"CHOLMOD\")."},
    {"pcg_tol", MPS_PARAM_REAL, "1e-8", 0.0, 0.1, MPS_PARAM_MIN_OPEN, NULL, 0, "",
     "PCG: converged when ||b - A p|| <= pcg_tol ||b||."},
    {"pcg_maxiter", MPS_PARAM_INT, "5000", 1, 1e7, 0, NULL, 0, "",
     "PCG: iteration cap; not converging is a numerical failure."},
    {"pcg_precond", MPS_PARAM_CHOICE, "amg", 0, 0, 0, "ic0|sgs|amg", 0, NULL,
     "PCG preconditioner: incomplete Cholesky IC(0), symmetric Gauss-Seidel, or one V-cycle of smoothed-aggregation AMG (IC(0) and SGS serial, AMG on threads; all give the same result for any thread count)."},
    {"amg_reuse", MPS_PARAM_INT, "10", 0, 1000, 0, NULL, 0, "",
     "PCG + AMG: keep the AMG hierarchy for up to this many further steps (0: rebuild every step). A kept hierarchy is rebuilt early when the last solve took 3 CG iterations more than the one after its build, or when fewer than 95 % of the unknowns were unknowns at the build. Same pressures to the solver tolerance; restarts stay bit-identical (the hierarchy is checkpointed). 5-20 cost the same on the Lobovsky dam break (docs/performance-fluid.md)."},
    {"multires", MPS_PARAM_CHOICE, "volume", 0, 0, 0, "off|volume|common|max", 0, NULL,
     "Particles of different diameters (a [body.*] spacing of its own): volume (the pair support re (d_i + d_j)/2, every pair weight multiplied by the neighbour's volume share (d_j/d_ij)^2, so that number density, neighbour count, Dn/Dt, the PPE Laplacian and source, the gradient, viscosity and DS see a finer neighbour as the fraction of space it fills; PPE rows scaled by d_i^2 to stay symmetric), common (one support re d_max for every pair, Tsuruta et al. 2016's common domain of influence, with the share (d_j/d_max)^2; rows of finer particles get the constants of their own lattice at that support), max (support re max(d_i, d_j), share (d_j/max(d_i, d_j))^2: every particle sees its finer neighbours within its own support, and particles of one size keep theirs) or off (pair support, every neighbour counts 1: the formulation before 2026-12-14). A single-resolution scene gives the same bits with each. See docs/theory-multiresolution.md."},
    {"sound_speed", MPS_PARAM_REAL, "0", 0.0, 1e6, 0, NULL, 0, "m/s",
     "Artificial compressibility c of the PPE (0: off). Needed for closed tanks with no free surface."},
    {0}};

static const mps_field_decl fmps_fields[] = {
    {"pos", MPS_FIELD_REAL, 2, MPS_READ | MPS_WRITE, "fluid and prescribed-wall particles are moved"},
    {"vel", MPS_FIELD_REAL, 2, MPS_READ | MPS_WRITE, "fluid velocity (projection)"},
    {"acc", MPS_FIELD_REAL, 2, MPS_READ, "external acceleration (gravity, coupling)"},
    {MPS_FIELD_PRESSURE, MPS_FIELD_REAL, 1, MPS_CREATE | MPS_WRITE, "pressure p^{k+1} [Pa] on fluid, wall and solid"},
    {MPS_FIELD_FREE_SURFACE, MPS_FIELD_INT, 1, MPS_CREATE | MPS_WRITE, "1 = Dirichlet p = 0 this step"},
    {"number_density", MPS_FIELD_REAL, 1, MPS_CREATE | MPS_WRITE, "n* / n0 at the PPE positions"},
    {0}};

typedef struct fmps_ctx {
    fmps_opts o;
    const mps_section *sec;
    fmps_ppe *ppe;
    mps_field f_p, f_fs, f_nd;
    size_t n;
    mps_real d_min;
    /* per-step scratch (valid from PREDICT to CORRECT of one step only: the core
     * reorders fluid particles at NEIGHBOURS, before PREDICT) */
    mps_real *nd, *count, *dndt, *nd_k, *dndt_k, *pos_k, *work2;
    /* per neighbour-list entry, formed with n* in ppe_assemble (fmps_sums): the PPE's a_ij
     * and the gradient's w_ij, valid while the positions are those of pair_pos in step pair_step */
    double *pair_coef;
    mps_real *pair_w, *pair_pos;
    size_t pair_cap;
    long pair_step;
    fmps_ppe_stats last;
    mps_fluid_ops ops;
} fmps_ctx;

static fmps_view make_view(fmps_ctx *c, mps_core *core)
{
    mps_pview pv = mps_particles_view(mps_core_particles(core));
    fmps_view v = {.n = pv.n, .pos = pv.pos, .vel = pv.vel, .acc = pv.acc, .diam = pv.diam,
                   .mass = pv.mass, .role = pv.role, .id = pv.id, .nl = mps_core_nlist(core),
                   .fluid_begin = pv.role_begin[MPS_ROLE_FLUID], .fluid_end = pv.role_end[MPS_ROLE_FLUID]};
    (void)c;
    return v;
}

/* ---- fluid.ops service ------------------------------------------------------ */
static mps_status ops_grad(void *ctx, mps_core *core, mps_index i, mps_real g[2])
{
    fmps_ctx *c = ctx;
    fmps_view v = make_view(c, core);
    mps_real *p = mps_field_real(mps_core_particles(core), c->f_p);
    fmps_grad_p(&c->o, &v, p, (size_t)i, g);
    return MPS_OK;
}

static mps_real ops_nd(void *ctx, mps_core *core, mps_index i)
{
    fmps_ctx *c = ctx;
    return mps_field_real(mps_core_particles(core), c->f_nd)[i] * c->o.n0;
}

/* ---- create / destroy ------------------------------------------------------- */
static mps_status read_opts(fmps_opts *o, const mps_section *s)
{
    o->kernel = mps_param_choice(s, "kernel") == 1 ? MPS_KERNEL_MPS : MPS_KERNEL_WENDLAND;
    o->re_ratio = mps_param_real(s, "re");
    o->nu = mps_param_real(s, "viscosity");
    o->source = mps_param_choice(s, "source");
    o->source_relax = mps_param_real(s, "source_relax");
    o->ecs = mps_param_bool(s, "ecs");
    o->laplacian = mps_param_choice(s, "laplacian");
    o->gradient = mps_param_choice(s, "gradient");
    o->gc_wall = mps_param_choice(s, "gc_wall");
    o->ds = mps_param_bool(s, "ds");
    o->alpha_ds = mps_param_real(s, "alpha_ds");
    o->collision = mps_param_bool(s, "collision");
    o->collision_dist = mps_param_real(s, "collision_distance");
    o->restitution = mps_param_real(s, "restitution");
    o->beta_fs = mps_param_real(s, "beta");
    o->fs_aux = mps_param_choice(s, "fs_aux");
    o->multires = mps_param_choice(s, "multires"); /* off|volume|common|max = enum fmps_multires */
    if (o->fs_aux == FMPS_FS_AUTO) /* the standard source needs the standard rule (docs/theory-fluid.md) */
        o->fs_aux = o->source == FMPS_SOURCE_STANDARD ? FMPS_FS_NONE : FMPS_FS_SCAN;
    o->fs_count_ratio = mps_param_real(s, "fs_count_ratio");
    o->fs_structure = mps_param_choice(s, "fs_structure");
    o->clamp_negative = mps_param_bool(s, "clamp_negative");
    o->solver = mps_param_choice(s, "ppe_solver");
    o->pcg_tol = mps_param_real(s, "pcg_tol");
    o->cholmod_switch = mps_param_real(s, "cholmod_supernodal_switch");
    o->pcg_maxiter = mps_param_int(s, "pcg_maxiter");
    o->pcg_precond = mps_param_choice(s, "pcg_precond");
    o->amg_reuse = mps_param_int(s, "amg_reuse");
    o->sound_speed = mps_param_real(s, "sound_speed");
    o->courant = mps_param_real(s, "courant");
    o->courant_speed = mps_param_real(s, "courant_speed");
    o->visc_number = mps_param_real(s, "viscous_number");
    return MPS_OK;
}

static void ctx_free(fmps_ctx *c)
{
    if (!c)
        return;
    fmps_ppe_destroy(&c->ppe);
    mps_real **arr[] = {&c->nd, &c->count, &c->dndt, &c->nd_k, &c->dndt_k, &c->pos_k, &c->work2,
                        &c->pair_w, &c->pair_pos};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        mps_free(*arr[k]);
    mps_free(c->pair_coef);
    mps_free(c);
}

static mps_status alloc_scratch(fmps_ctx *c, mps_err *e)
{
    size_t n = c->n + 1;
    mps_real **one[] = {&c->nd, &c->count, &c->dndt, &c->nd_k, &c->dndt_k};
    for (size_t k = 0; k < sizeof one / sizeof one[0]; k++)
        if (!(*one[k] = mps_alloc(n * sizeof(mps_real))))
            return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory");
    if (!(c->pos_k = mps_alloc(2 * n * sizeof(mps_real))) || !(c->work2 = mps_alloc(2 * n * sizeof(mps_real))) ||
        !(c->pair_pos = mps_alloc(2 * n * sizeof(mps_real))))
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory");
    c->pair_step = -1;
    return MPS_OK;
}

/* Room for the per-pair arrays of this step's neighbour lists (they only grow). */
static mps_status ensure_pair_arrays(fmps_ctx *c, size_t pairs, mps_err *e)
{
    if (pairs <= c->pair_cap && c->pair_coef)
        return MPS_OK;
    mps_free(c->pair_coef);
    mps_free(c->pair_w);
    c->pair_cap = pairs + pairs / 4 + 16;
    c->pair_coef = mps_alloc(c->pair_cap * sizeof(double));
    c->pair_w = mps_alloc(c->pair_cap * sizeof(mps_real));
    if (!c->pair_coef || !c->pair_w) {
        c->pair_cap = 0;
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory for %zu neighbour pairs", pairs);
    }
    return MPS_OK;
}

/* Density of the PPE: that of the fluid particles (mass = rho d^2). */
static mps_status fluid_density(fmps_ctx *c, mps_core *core, const mps_section *s, mps_err *e)
{
    mps_pview pv = mps_particles_view(mps_core_particles(core));
    size_t b = pv.role_begin[MPS_ROLE_FLUID], end = pv.role_end[MPS_ROLE_FLUID];
    if (b >= end)
        return mps_section_error(e, MPS_ERR_INPUT, s, NULL,
                                 "the fluid plugin is loaded but no [body.*] has role = fluid");
    c->o.rho = pv.mass[b] / (pv.diam[b] * pv.diam[b]);
    c->d_min = pv.diam[b];
    for (size_t i = 0; i < pv.n; i++)
        if (pv.diam[i] > 0)
            c->d_min = fmin(c->d_min, pv.diam[i]);
    /* MR constants (before fmps_ppe_create copies o) */
    return fmps_mr_prepare(&c->o, pv.diam, pv.n, e);
}

static mps_status fmps_create(mps_core *core, const mps_section *sec, void **out)
{
    mps_err *e = mps_core_err(core);
    fmps_ctx *c = mps_alloc(sizeof *c);
    if (!c)
        return mps_err_set(e, MPS_ERR_INTERNAL, "fluid.mps: out of memory");
    c->sec = sec;
    mps_status st = read_opts(&c->o, sec);
    if (st == MPS_OK)
        st = fmps_opts_lattice(&c->o, e);
    if (st == MPS_OK)
        st = fluid_density(c, core, sec, e);
    mps_particles *P = mps_core_particles(core);
    c->n = mps_particles_count(P);
    if (st == MPS_OK)
        st = mps_field_register(P, MPS_FIELD_PRESSURE, MPS_FIELD_REAL, 1, MPS_FIELD_DEFAULT, &c->f_p, e);
    if (st == MPS_OK)
        st = mps_field_register(P, MPS_FIELD_FREE_SURFACE, MPS_FIELD_INT, 1, MPS_FIELD_OUTPUT, &c->f_fs, e);
    if (st == MPS_OK)
        st = mps_field_register(P, "number_density", MPS_FIELD_REAL, 1, MPS_FIELD_OUTPUT, &c->f_nd, e);
    if (st == MPS_OK)
        st = alloc_scratch(c, e);
    if (st == MPS_OK)
        st = fmps_ppe_create(&c->ppe, &c->o, e);
    if (st != MPS_OK) {
        ctx_free(c);
        return st;
    }
    mps_pview pv = mps_particles_view(P);
    mps_real dmax = 0;
    for (size_t i = 0; i < pv.n; i++)
        dmax = fmax(dmax, pv.diam[i]);
    mps_core_request_radius(core, c->o.re_ratio * dmax);
    c->ops = (mps_fluid_ops){.ctx = c, .rho = c->o.rho, .re = c->o.re_ratio * c->d_min,
                             .pressure_gradient = ops_grad, .number_density = ops_nd, .n0 = c->o.n0};
    st = mps_core_service_set(core, MPS_SERVICE_FLUID_OPS, &c->ops);
    if (st != MPS_OK) {
        ctx_free(c);
        return st;
    }
    mps_log(core, MPS_LOG_INFO,
            "fluid.mps: rho %g, kernel %s, re %g d, n0 %.6g, source %s%s, laplacian %s, gradient %s, DS %s, solver %s",
            c->o.rho, mps_kernel_name(c->o.kernel), c->o.re_ratio, c->o.n0,
            c->o.source == FMPS_SOURCE_HS ? "HS" : "standard", c->o.ecs ? "+ECS" : "",
            c->o.laplacian == FMPS_LAP_HL ? "HL" : "standard", c->o.gradient == FMPS_GRAD_GC ? "GC" : "standard",
            c->o.ds ? "on" : "off", c->o.solver == FMPS_SOLVER_PCG ? "pcg" : "cholmod");
    *out = c;
    return MPS_OK;
}

static void fmps_destroy(void *ctx) { ctx_free(ctx); }

/* ---- SETUP: a fluid body must not overlap a wall body ---------------------- */
static mps_status fmps_setup(void *ctx, mps_core *core)
{
    fmps_ctx *c = ctx;
    mps_err *e = mps_core_err(core);
    mps_pview pv = mps_particles_view(mps_core_particles(core));
    mps_nlist nl = {0};
    MPS_TRY(mps_nlist_build(&nl, pv.pos, pv.n, NULL, 0.5 * c->d_min, e));
    mps_status st = MPS_OK;
    for (size_t i = pv.role_begin[MPS_ROLE_FLUID]; i < pv.role_end[MPS_ROLE_FLUID] && st == MPS_OK; i++)
        for (mps_index k = nl.start[i]; k < nl.start[i + 1]; k++) {
            size_t j = (size_t)nl.idx[k];
            if (pv.role[j] != MPS_ROLE_WALL && pv.role[j] != MPS_ROLE_DUMMY)
                continue;
            st = mps_section_error(e, MPS_ERR_INPUT, mps_core_body_section(core, pv.body[i]), NULL,
                                   "fluid body '%s' overlaps wall body '%s' near (%g, %g): particles closer "
                                   "than half a diameter. Move or shrink the fluid region (walls are laid "
                                   "outside a tank's inner size)",
                                   mps_core_body_name(core, pv.body[i]), mps_core_body_name(core, pv.body[j]),
                                   pv.pos[2 * i], pv.pos[2 * i + 1]);
            break;
        }
    mps_nlist_free(&nl);
    return st;
}

/* ---- PREDICT ------------------------------------------------------------------ */
static mps_status fmps_predict(void *ctx, mps_core *core)
{
    fmps_ctx *c = ctx;
    fmps_view v = make_view(c, core);
    mps_real dt = mps_core_dt(core);
    memcpy(c->pos_k, v.pos, 2 * v.n * sizeof(mps_real));
    /* n^k and (Dn/Dt)^k for ECS and the viscous term at r^k, u^k: one pair pass */
    fmps_sums at_k = {.lapu = c->work2};
    if (c->o.ecs) {
        at_k.nd = c->nd_k;
        at_k.dndt = c->dndt_k;
    }
    fmps_pair_sums(&c->o, &v, &at_k);
    /* u* = u^k + dt (nu lap u + f), then r* = r^k + dt u*: per particle, so one loop (one
     * fork and join fewer: "Seventh round"). */
#pragma omp parallel for schedule(static) if (v.n > FMPS_PAR_MIN)
    for (size_t i = 0; i < v.n; i++)
        if (v.role[i] == MPS_ROLE_FLUID) {
            fmps_predict_particle(&v, dt, c->work2, i);
            v.pos[2 * i] += dt * v.vel[2 * i];
            v.pos[2 * i + 1] += dt * v.vel[2 * i + 1];
        }
    if (c->o.collision) /* on r*, u* as in standard MPS codes (MPS-Basic: before the number density) */
        fmps_collision(&c->o, &v, dt, c->work2);
    return MPS_OK;
}

/* ---- PRESSURE ----------------------------------------------------------------- */
static mps_status fmps_assemble(void *ctx, mps_core *core)
{
    fmps_ctx *c = ctx;
    fmps_view v = make_view(c, core);
    mps_particles *P = mps_core_particles(core);
    MPS_TRY(ensure_pair_arrays(c, (size_t)v.nl->start[v.n], mps_core_err(core)));
    /* One pair pass at r*, u*: n*, the neighbour count, (Dn/Dt)* (HS), the PPE's a_ij and
     * the weights of the gradient in CORRECT (the positions do not change in between:
     * checked there). */
    fmps_sums at_star = {.nd = c->nd, .count = c->count, .coef = c->pair_coef, .grad_w = c->pair_w};
    if (c->o.source == FMPS_SOURCE_HS)
        at_star.dndt = c->dndt;
    fmps_pair_sums(&c->o, &v, &at_star);
    memcpy(c->pair_pos, v.pos, 2 * v.n * sizeof(mps_real));
    c->pair_step = mps_core_step(core);
    mps_real *ndf = mps_field_real(P, c->f_nd);
    for (size_t i = 0; i < v.n; i++)
        ndf[i] = c->nd[i] / c->o.n0;
    fmps_ppe_in in = {.dt = mps_core_dt(core), .nd = c->nd, .count = c->count, .dndt = c->dndt,
                      .nd_k = c->nd_k, .dndt_k = c->dndt_k, .p_prev = mps_field_real(P, c->f_p),
                      .coef = c->pair_coef};
    mps_status st = fmps_ppe_assemble(c->ppe, &v, &in, mps_field_int(P, c->f_fs), mps_core_err(core));
    if (st == MPS_ERR_NUMERIC)
        return mps_core_fail(core, "%s", mps_core_err(core)->msg);
    return st;
}

/* FMPS_DEBUG=1: one line per step with the PPE statistics, the closest fluid pair
 * (in pair diameters), the largest |p| and the fastest fluid particle. */
static void debug_line(const fmps_ctx *c, mps_core *core, const fmps_view *v, const mps_real *p)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    double rmin = 1e30, pmax = 0.0, u2 = 0.0;
    for (size_t i = 0; i < v->n; i++) {
        if (fmps_carries_pressure(v->role[i]))
            pmax = fmax(pmax, fabs(p[i]));
        if (v->role[i] != MPS_ROLE_FLUID)
            continue;
        u2 = fmax(u2, v->vel[2 * i] * v->vel[2 * i] + v->vel[2 * i + 1] * v->vel[2 * i + 1]);
        for (mps_index k = st[i]; k < st[i + 1]; k++) {
            size_t j = (size_t)ix[k];
            if (j == i || v->role[j] != MPS_ROLE_FLUID)
                continue;
            double dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
            rmin = fmin(rmin, sqrt(dx * dx + dy * dy) / fmps_dij(v, i, j));
        }
    }
    fprintf(stderr, "fluid.mps step %ld: unknowns %zu dirichlet %zu detached %zu nnz %zu symbolic reused %d "
                    "iterations %ld residual %.2g min_pair %.3f p_max %.4g u_max %.4g\n",
            mps_core_step(core), c->last.unknowns, c->last.dirichlet, c->last.isolated, c->last.nnz,
            (int)c->last.reused_symbolic, c->last.iterations, c->last.residual, rmin, pmax, sqrt(u2));
}

static mps_status fmps_solve(void *ctx, mps_core *core)
{
    fmps_ctx *c = ctx;
    fmps_view v = make_view(c, core);
    mps_real *p = mps_field_real(mps_core_particles(core), c->f_p);
    mps_err *e = mps_core_err(core);
    mps_status st = fmps_ppe_solve(c->ppe, &v, p, &c->last, e);
    if (st != MPS_OK) {
        if (st != MPS_ERR_NUMERIC)
            return st;
        char msg[MPS_ERR_MSG_LEN];
        snprintf(msg, sizeof msg, "%s", e->msg);
        mps_err_clear(e);
        return mps_core_fail(core, "%s", msg);
    }
    for (size_t i = 0; i < v.n; i++) {
        if (!isfinite(p[i]))
            return mps_core_fail_particle(core, (mps_index)i, "pressure is not finite after the PPE solve");
        if (c->o.clamp_negative && p[i] < 0.0)
            p[i] = 0.0;
    }
    if (getenv("FMPS_DEBUG")) /* per-step PPE statistics on stderr (debugging aid) */
        debug_line(c, core, &v, p);
    mps_core_report(core, "ppe_iter", (double)c->last.iterations);
    mps_core_report(core, "ppe_residual", c->last.residual);
    if (c->o.solver == FMPS_SOLVER_PCG && c->o.pcg_precond == FMPS_PRECOND_AMG)
        mps_core_report(core, "amg_setup", c->last.amg_rebuilt ? 1.0 : 0.0);
    mps_core_report(core, "ppe_unknowns", (double)c->last.unknowns);
    mps_core_report(core, "free_surface", (double)c->last.dirichlet);
    if (c->last.isolated)
        mps_core_report(core, "ppe_detached", (double)c->last.isolated);
    return MPS_OK;
}

/* ---- CORRECT -------------------------------------------------------------------- */
/* A fluid particle within half a pair diameter of a dummy particle has gone
 * through the wall layer in front of it. What is wrong with particle i, if anything:
 * CROSS_NONE, CROSS_JUMP (moved more than 1.5 diameters in the step) or CROSS_WALL;
 * *dist is the jump or the distance to the dummy. */
enum { CROSS_NONE = 0, CROSS_JUMP = 1, CROSS_WALL = 2 };
static int crossing_of(const fmps_ctx *c, const fmps_view *v, size_t i, mps_real *dist)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real mx = v->pos[2 * i] - c->pos_k[2 * i], my = v->pos[2 * i + 1] - c->pos_k[2 * i + 1];
    if (mx * mx + my * my > 2.25 * v->diam[i] * v->diam[i]) {
        *dist = sqrt(mx * mx + my * my);
        return CROSS_JUMP;
    }
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        if (v->role[j] != MPS_ROLE_DUMMY)
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real h = 0.5 * fmps_dij(v, i, j);
        if (dx * dx + dy * dy < h * h) {
            *dist = sqrt(dx * dx + dy * dy);
            return CROSS_WALL;
        }
    }
    return CROSS_NONE;
}

/* Report the crossing of particle `first` (v->n: none), the lowest-index fluid particle
 * that crossed: the scan in fmps_correct's region is a min reduction, so it is the
 * particle a serial scan would find, for any thread count. */
static mps_status report_crossing(fmps_ctx *c, mps_core *core, const fmps_view *v, size_t first)
{
    if (first == v->n)
        return MPS_OK;
    mps_real d = 0.0;
    if (crossing_of(c, v, first, &d) == CROSS_JUMP)
        return mps_core_fail_particle(core, (mps_index)first,
                                      "fluid particle moved %.3g m in one step (more than 1.5 diameters): "
                                      "it may pass through a wall. Lower [fluid] courant or [simulation] dt_max",
                                      d);
    return mps_core_fail_particle(core, (mps_index)first,
                                  "fluid particle went through the wall (it is %.3g m from a dummy "
                                  "particle, behind the wall layer)",
                                  d);
}

/* The loops of CORRECT, orphaned into its one parallel region (CORRECT_REGION). */
/* du = -dt/rho grad p for the fluid (0 elsewhere); ends with a barrier. */
static void correct_gradient(const fmps_ctx *c, const fmps_view *v, const mps_real *p, mps_real dt, mps_real *du)
{
    size_t lo, hi;
    fmps_thread_rows(v, &lo, &hi); /* BALANCED_ROWS */
    for (size_t i = lo; i < hi; i++) {
        du[2 * i] = du[2 * i + 1] = 0.0;
        if (v->role[i] != MPS_ROLE_FLUID)
            continue;
        mps_real g[2];
        fmps_grad_p(&c->o, v, p, i, g);
        mps_real rho_i = v->mass[i] / (v->diam[i] * v->diam[i]);
        du[2 * i] = -dt / rho_i * g[0];
        du[2 * i + 1] = -dt / rho_i * g[1];
    }
#pragma omp barrier
}

/* du of DS (Eq. 7) on the tentative end-of-step positions r*; ends with a barrier. */
static void correct_ds(const fmps_ctx *c, const fmps_view *v, mps_real dt, mps_real *du)
{
    size_t lo, hi;
    fmps_thread_rows(v, &lo, &hi); /* BALANCED_ROWS */
    for (size_t i = lo; i < hi; i++) {
        du[2 * i] = du[2 * i + 1] = 0.0;
        if (v->role[i] == MPS_ROLE_FLUID)
            fmps_ds_dvel(&c->o, v, c->pos_k, dt, i, &du[2 * i]);
    }
#pragma omp barrier
}

/* u += du, r += dt du for the fluid; with move_walls also the prescribed motion of walls
 * and dummies (no-op at rest): other particles than the fluid's, so one loop does both. */
static void correct_update(const fmps_view *v, const mps_real *du, mps_real dt, bool move_walls)
{
#pragma omp for schedule(static)
    for (size_t i = 0; i < v->n; i++) {
        if (v->role[i] == MPS_ROLE_FLUID) {
            fmps_increment_particle(v, du, dt, i);
        } else if (move_walls && (v->role[i] == MPS_ROLE_WALL || v->role[i] == MPS_ROLE_DUMMY)) {
            v->pos[2 * i] += dt * v->vel[2 * i];
            v->pos[2 * i + 1] += dt * v->vel[2 * i + 1];
        }
    }
}

static mps_status fmps_correct(void *ctx, mps_core *core)
{
    fmps_ctx *c = ctx;
    fmps_view v = make_view(c, core);
    mps_real dt = mps_core_dt(core), *du = c->work2;
    const mps_real *p = mps_field_real(mps_core_particles(core), c->f_p);
    /* The gradient reuses the kernel weights of ppe_assemble if no particle has moved since
     * (a plugin between PRESSURE and CORRECT could move them: the memcmp costs 0.3 % of the
     * gradient pass's instructions). */
    fmps_view vg = v; /* the gradient's view */
    if (c->pair_step == mps_core_step(core) && memcmp(c->pair_pos, v.pos, 2 * v.n * sizeof(mps_real)) == 0)
        vg.grad_w = c->pair_w;
    /* CORRECT_REGION: one parallel region for the stage, its loops separated by the
     * worksharing loops' barriers (a fork and a join per loop cost two synchronisations of
     * a few microseconds each on this VM: docs/performance-fluid.md, "Seventh round").
     * Pressure correction: all increments first (they depend on positions), then the
     * update; DS (Eq. 7) on the tentative end-of-step positions r*: pairs that would end
     * closer than d_ij are pushed apart within this step; the walls' prescribed motion
     * with the last update; then the wall-crossing scan (a min reduction). */
    size_t first = v.n;
    bool ds = c->o.ds;
#pragma omp parallel if (v.n > FMPS_PAR_MIN)
    {
        correct_gradient(c, &vg, p, dt, du);
        correct_update(&v, du, dt, !ds);
        if (ds) {
            correct_ds(c, &v, dt, du);
            correct_update(&v, du, dt, true);
        }
#pragma omp for schedule(static) reduction(min : first)
        for (size_t i = 0; i < v.n; i++) {
            mps_real d;
            if (v.role[i] == MPS_ROLE_FLUID && i < first && crossing_of(c, &v, i, &d) != CROSS_NONE)
                first = i;
        }
    }
    return report_crossing(c, core, &v, first);
}

/* ---- checkpoint ------------------------------------------------------------------ */
static mps_status fmps_save(void *ctx, mps_core *core, mps_blob *b)
{
    (void)core;
    return fmps_ppe_save(((fmps_ctx *)ctx)->ppe, b);
}

static mps_status fmps_load(void *ctx, mps_core *core, mps_blob *b)
{
    return fmps_ppe_load(((fmps_ctx *)ctx)->ppe, b, mps_core_err(core));
}

/* ---- time step ----------------------------------------------------------------- */
static mps_status fmps_dt_limit(void *ctx, mps_core *core, mps_real *dt_max, const char **reason)
{
    fmps_ctx *c = ctx;
    mps_pview pv = mps_particles_view(mps_core_particles(core));
    mps_real u2 = 0;
    for (size_t i = 0; i < pv.n; i++) {
        if (pv.role[i] == MPS_ROLE_DUMMY)
            continue;
        u2 = fmax(u2, pv.vel[2 * i] * pv.vel[2 * i] + pv.vel[2 * i + 1] * pv.vel[2 * i + 1]);
    }
    mps_real u = fmax(sqrt(u2), c->o.courant_speed);
    mps_real dc = u > 0 ? c->o.courant * c->d_min / u : 1e30;
    mps_real dv = c->o.nu > 0 ? c->o.visc_number * c->d_min * c->d_min / c->o.nu : 1e30;
    *dt_max = fmin(dc, dv);
    *reason = dc > dv ? "viscous" : c->o.courant_speed > sqrt(u2) ? "courant_speed" : "courant";
    return MPS_OK;
}

static const mps_hook fmps_hooks[] = {
    {MPS_STAGE_SETUP, 10, fmps_setup, "fluid_setup"},
    {MPS_STAGE_PREDICT, 0, fmps_predict, "fluid_predict"},
    {MPS_STAGE_PRESSURE, 0, fmps_assemble, "ppe_assemble"},
    {MPS_STAGE_PRESSURE, 1, fmps_solve, "ppe_solve"},
    {MPS_STAGE_CORRECT, 0, fmps_correct, "fluid_correct"},
    {0}};

static const mps_plugin_desc fmps_desc = {
    MPS_PLUGIN_HEADER,
    .kind = "fluid",
    .name = "mps",
    .version = "0.1.0",
    .license = "MIT",
    .summary = "Projection MPS fluid with the HS, HL, ECS, GC and DS enhanced schemes (Khayyer & Gotoh; Tsuruta et al.)",
    .params = fmps_params,
    .fields = fmps_fields,
    .hooks = fmps_hooks,
    .create = fmps_create,
    .destroy = fmps_destroy,
    .dt_limit = fmps_dt_limit,
    .save = fmps_save,
    .load = fmps_load,
};

MPS_PLUGIN_DEFINE(fluid_mps, fmps_desc)
