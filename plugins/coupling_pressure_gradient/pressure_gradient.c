/* coupling.pressure_gradient — the paper's fluid-structure coupling (section 2.3).
 *
 * Structure particles are a moving boundary of the fluid: the fluid plugin
 * puts them in the PPE (their positions in n*, their velocities in the HS
 * source). Once p^{k+1} is known, the load on each structure particle is the
 * acceleration due to the pressure gradient, F_{F to S} of Eq. 8, computed
 * with the fluid's own gradient operator (Eq. 5-6, GC) through fluid.ops:
 *
 *     acc_fluid_i = -(V_i / m_i) <grad p>_i = -<grad p>_i / rho_S,i ,  V_i = d_i^2.
 *
 * The STRUCTURE's density scales it: a fluid particle of volume V loses the
 * force V <grad p>; the same force on a structure particle of the same volume
 * has to move mass rho_S V (docs/theory-coupling.md derives why summing
 * -V_i <grad p>_i over the structure gives the surface integral of the
 * pressure, i.e. Eq. 12's equal and opposite traction).
 *
 * Structure particles the fluid flagged free_surface (dry faces, Dirichlet
 * p = 0 at their centres) count with half their volume: the p = 0 line runs
 * through them, and with the full volume the load of a plate N particles thick
 * is N/(N - 1/2) times the wetted pressure times its length.
 *
 * Shared with pressure_integration (cpl_common.c): the DS reaction (Eq. 7's
 * push on fluid particles near the structure, which fluid.ops does not offer,
 * handed back to the structure), the boundary pressure the fluid's correction
 * sees, the relaxation filter and the interpenetration check.
 *
 * Which pressure of the structure particles enters the load's gradient
 * (`load_pressure`): `ppe` (default), the PPE's own values; or `boundary`, the
 * values the fluid's correction reads after `boundary_pressure` has set them,
 * so that fluid and structure exchange momentum through one pressure field.
 * The PPE's values of structure particles carry a part that grows as the step
 * shrinks: with `ppe` the impulse on a rigid wedge at 30 m/s doubled for an
 * 8x smaller step while the fluid's momentum change stayed within 9 %
 * (docs/theory-coupling.md, "Which pressure the load uses").
 *
 * Stages: PREDICT (-10) keeps r^k; CORRECT (-10, load_pressure = ppe) or
 * CORRECT (-4, boundary; after CORRECT -5 sets the boundary pressure) evaluates
 * the load at r*, before the fluid (CORRECT 0) moves its particles, i.e. at the
 * positions where the fluid's correction uses the same pressure; COUPLE writes
 * acc_fluid; POST_STEP checks interpenetration. */
#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "cpl_common.h"


typedef struct cpg {
    cpl_common cm;
    bool load_ppe; /* load_pressure = ppe: the load's gradient reads the PPE's structure pressures */
} cpg;

static const mps_param cpg_params[] = {
    CPL_COMMON_PARAMS,
    {"load_pressure", MPS_PARAM_CHOICE, "ppe", 0, 0, 0, "ppe|boundary", 0, NULL,
     "Pressure of the structure particles in the load's gradient. ppe: the PPE's own values; the load then "
     "grows as the step shrinks below the fluid's Courant step (rigid wedge at 30 m/s, dt 2.5e-6 s: impulse "
     "+102 % of the water's momentum change). boundary: the values the fluid's correction sees "
     "(boundary_pressure), 0 on dry-face particles; it follows the water's momentum at any step (+15 % there) "
     "but reads +2.8 % in the still tank (ppe: -1.4 %). docs/theory-coupling.md section 11."},
    {0}};

static const mps_field_decl cpg_fields[] = {
    {MPS_FIELD_ACC_FLUID, MPS_FIELD_REAL, 2, MPS_CREATE | MPS_WRITE,
     "fluid load on structure particles as an acceleration [m/s^2] (F_{F to S} of Eq. 8)"},
    {MPS_FIELD_PRESSURE, MPS_FIELD_REAL, 1, MPS_READ, "p^{k+1} of the PPE (through fluid.ops)"},
    {"pos", MPS_FIELD_REAL, 2, MPS_READ, "r^k (DS reaction) and r* (load)"},
    {0}};

static void cpg_destroy(void *ctx)
{
    cpg *g = ctx;
    if (!g)
        return;
    cpl_common_destroy(&g->cm);
    mps_free(g);
}

static mps_status cpg_create(mps_core *core, const mps_section *sec, void **out)
{
    cpg *g = mps_alloc(sizeof *g);
    if (!g)
        return mps_err_set(mps_core_err(core), MPS_ERR_INTERNAL, "coupling.pressure_gradient: out of memory");
    g->load_ppe = mps_param_choice(sec, "load_pressure") == 0;
    mps_status st = cpl_common_create(&g->cm, core, sec, "[coupling] type = pressure_gradient");
    if (st != MPS_OK) {
        cpg_destroy(g);
        return st;
    }
    mps_log(core, MPS_LOG_INFO, "coupling.pressure_gradient: %zu structure particles, DS reaction %s", g->cm.ns,
            g->cm.ds_reaction ? "on" : "off");
    *out = g;
    return MPS_OK;
}

static mps_status cpg_keep_pos(void *ctx, mps_core *core) { return cpl_keep_positions(&((cpg *)ctx)->cm, core); }

/* -<grad p>_i / rho_S,i on every structure particle (Eq. 8's F_{F to S}), with
 * the pressure field as it stands (fs: the fluid's free-surface flags, or NULL).
 * The whole structure takes part: the sum of -V <grad p> over it is the surface
 * integral of p only if the interior, where p falls to 0 at dry faces, counts too. */
static mps_status pressure_load(cpg *g, mps_core *core, const mps_pview *v, const int32_t *fs)
{
    const mps_fluid_ops *ops = g->cm.ops;
    for (size_t k = 0; k < g->cm.ns; k++) {
        size_t i = g->cm.s0 + k;
        mps_real grad[2] = {0, 0};
        MPS_TRY(ops->pressure_gradient(ops->ctx, core, (mps_index)i, grad));
        /* p = 0 holds at the centres of Dirichlet (dry-face) particles: half of
         * their volume lies in the pressurised region (docs/theory-coupling.md). */
        mps_real share = fs && fs[i] ? 0.5 : 1.0;
        mps_real rho_s = cpl_rho(v, i);
        g->cm.load[2 * k] = -share * grad[0] / rho_s;
        g->cm.load[2 * k + 1] = -share * grad[1] / rho_s;
    }
    return MPS_OK;
}

/* The load with the PPE's structure pressures (ppe, at CORRECT -10) or with the boundary
 * pressure the fluid's correction reads (boundary, at CORRECT -4). With boundary the
 * dry-face (Dirichlet) particles read their PPE value 0 for the load: the extrapolation
 * gives them the wetted side's pressure when the plate is thinner than the kernel's reach.
 * cm.pext, the extrapolation's scratch (done at CORRECT -5), keeps their boundary values,
 * which are put back before the fluid's CORRECT reads them. */
static mps_status compute_load(cpg *g, mps_core *core)
{
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    mps_field ffs = mps_field_find(P, MPS_FIELD_FREE_SURFACE);
    const int32_t *fs = ffs >= 0 ? mps_field_int(P, ffs) : NULL;
    mps_real *p = mps_field_real(P, g->cm.f_p);
    bool dry_zero = !g->load_ppe && fs;
    if (dry_zero)
        for (size_t k = 0; k < g->cm.ns; k++)
            if (fs[g->cm.s0 + k]) {
                g->cm.pext[k] = p[g->cm.s0 + k];
                p[g->cm.s0 + k] = 0.0;
            }
    mps_status st = pressure_load(g, core, &v, fs);
    if (dry_zero)
        for (size_t k = 0; k < g->cm.ns; k++)
            if (fs[g->cm.s0 + k])
                p[g->cm.s0 + k] = g->cm.pext[k];
    MPS_TRY(st);
    cpl_ds_reaction(&g->cm, &v, mps_core_nlist(core), mps_core_dt(core));
    return MPS_OK;
}

/* CORRECT -10 (load_pressure = ppe) and -4 (boundary): one of the two computes the load. */
static mps_status cpg_compute_ppe(void *ctx, mps_core *core)
{
    cpg *g = ctx;
    return g->load_ppe ? compute_load(g, core) : MPS_OK;
}

static mps_status cpg_compute_boundary(void *ctx, mps_core *core)
{
    cpg *g = ctx;
    return g->load_ppe ? MPS_OK : compute_load(g, core);
}

static mps_status cpg_extrapolate(void *ctx, mps_core *core)
{
    return cpl_extrapolate_pressure(&((cpg *)ctx)->cm, core);
}

static mps_status cpg_couple(void *ctx, mps_core *core) { return cpl_write_load(&((cpg *)ctx)->cm, core); }

static mps_status cpg_check(void *ctx, mps_core *core) { return cpl_check_penetration(&((cpg *)ctx)->cm, core); }

static mps_status cpg_save(void *ctx, mps_core *core, mps_blob *b)
{
    (void)core;
    return cpl_save(&((cpg *)ctx)->cm, b);
}

static mps_status cpg_load(void *ctx, mps_core *core, mps_blob *b)
{
    (void)core;
    return cpl_load(&((cpg *)ctx)->cm, b);
}

static mps_status cpg_iter_begin(void *ctx, mps_core *core) { return cpl_iter_begin(&((cpg *)ctx)->cm, core); }
static mps_status cpg_iter_end(void *ctx, mps_core *core) { return cpl_iter_end(&((cpg *)ctx)->cm, core); }

static const mps_hook cpg_hooks[] = {
    {MPS_STAGE_PRESSURE, -100, cpg_iter_begin, "coupling_iteration_start"},
    {MPS_STAGE_SOLID, 10, cpg_iter_end, "coupling_iteration"},
    {MPS_STAGE_PREDICT, -10, cpg_keep_pos, "coupling_keep_pos"},
    {MPS_STAGE_CORRECT, -5, cpg_extrapolate, "coupling_boundary_pressure"},
    {MPS_STAGE_CORRECT, -10, cpg_compute_ppe, "coupling_load"},
    {MPS_STAGE_CORRECT, -4, cpg_compute_boundary, "coupling_load_boundary"},
    {MPS_STAGE_COUPLE, 0, cpg_couple, "coupling_write"},
    {MPS_STAGE_POST_STEP, -5, cpg_check, "coupling_penetration"},
    {0}};

static const mps_plugin_desc cpg_desc = {
    MPS_PLUGIN_HEADER,
    .kind = "coupling",
    .name = "pressure_gradient",
    .version = "0.1.0",
    .license = "MIT",
    .summary = "Paper's coupling (section 2.3): structure particles are a moving boundary of the PPE; the load is "
               "-<grad p>/rho_S with the fluid's GC gradient, plus the DS reaction.",
    .params = cpg_params,
    .fields = cpg_fields,
    .hooks = cpg_hooks,
    .create = cpg_create,
    .destroy = cpg_destroy,
    .save = cpg_save,
    .load = cpg_load,
};

MPS_PLUGIN_DEFINE(coupling_pressure_gradient, cpg_desc)
