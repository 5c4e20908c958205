/* coupling.pressure_integration — the simpler coupling of Hwang et al. (2014),
 * kept for comparison with the paper's pressure-gradient scheme.
 *
 * The fluid still sees the structure as a moving boundary (that part is the
 * fluid plugin's). The load is a surface integral instead of a volume one:
 * each wetted surface particle i of the structure receives
 *
 *     F_i = -pbar_i n_i d_i,   acc_fluid_i = F_i / m_i,
 *
 * where n_i is the structure's outward unit normal at i (minus the weighted
 * sum of the directions to its own body's neighbours), d_i the length of
 * surface it stands for (per unit width) and pbar_i the Wendland-weighted
 * mean pressure of the fluid neighbours on its outer side. Only the fluid's
 * pressures enter, so their noise goes straight into the load: the paper
 * (section 1) calls this scheme sensitive to pressure fluctuations.
 *
 * Surface particles: fewer than 8 neighbours of their own body within 1.5 d
 * (the full square lattice has 8 there). Evaluated at CORRECT (-10), like the
 * pressure-gradient scheme, so that both read the same pressure. */
#include <math.h>
#include <string.h>

#include "coupling_pressure_gradient/cpl_common.h"


typedef struct cpi {
    cpl_common cm;
    size_t wetted; /* surface particles loaded in the last step */
} cpi;

static const mps_param cpi_params[] = {CPL_COMMON_PARAMS, {0}};

static const mps_field_decl cpi_fields[] = {
    {MPS_FIELD_ACC_FLUID, MPS_FIELD_REAL, 2, MPS_CREATE | MPS_WRITE,
     "fluid load on structure particles as an acceleration [m/s^2] (integrated surface pressure)"},
    {MPS_FIELD_PRESSURE, MPS_FIELD_REAL, 1, MPS_READ, "fluid pressure p^{k+1}"},
    {"pos", MPS_FIELD_REAL, 2, MPS_READ, "positions r*"},
    {0}};

static void cpi_destroy(void *ctx)
{
    cpi *c = ctx;
    if (!c)
        return;
    cpl_common_destroy(&c->cm);
    mps_free(c);
}

static mps_status cpi_create(mps_core *core, const mps_section *sec, void **out)
{
    cpi *c = mps_alloc(sizeof *c);
    if (!c)
        return mps_err_set(mps_core_err(core), MPS_ERR_INTERNAL, "coupling.pressure_integration: out of memory");
    mps_status st = cpl_common_create(&c->cm, core, sec, "[coupling] type = pressure_integration");
    if (st != MPS_OK) {
        cpi_destroy(c);
        return st;
    }
    *out = c;
    return MPS_OK;
}

/* A particle of another non-fluid body (wall, dummy, another structure): it may stand between
 * i and a fluid neighbour. */
static bool blocks(const mps_pview *v, size_t i, size_t k)
{
    return v->body[k] != v->body[i] && v->role[k] != MPS_ROLE_FLUID;
}

static bool any_blocker(const mps_pview *v, const mps_nlist *nl, size_t i)
{
    for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++)
        if (blocks(v, i, (size_t)nl->idx[k]))
            return true;
    return false;
}

/* Is fluid particle j seen from i through another body? True when a blocker's
 * disc (radius d_k / 2) among i's neighbours crosses the segment i-j. The
 * support reaches ~3 d, so a face near a thin wall (SG's keel flange lies
 * 0.9-1.6 d0 under the panel's first face particles) otherwise averaged the
 * pressure of the water on the wall's far side into its load: 0.16-0.40 kN/m
 * per particle at 2 ms, SG at delta/d0 = 2 (docs/validation-panels.md). */
static bool seen_through_body(const mps_pview *v, const mps_nlist *nl, size_t i, size_t j)
{
    mps_real ex = v->pos[2 * j] - v->pos[2 * i], ey = v->pos[2 * j + 1] - v->pos[2 * i + 1];
    mps_real ee = ex * ex + ey * ey;
    for (mps_index m = nl->start[i]; m < nl->start[i + 1]; m++) {
        size_t k = (size_t)nl->idx[m];
        if (!blocks(v, i, k))
            continue;
        mps_real kx = v->pos[2 * k] - v->pos[2 * i], ky = v->pos[2 * k + 1] - v->pos[2 * i + 1];
        mps_real t = (kx * ex + ky * ey) / ee;
        if (t <= 0 || t >= 1)
            continue;
        mps_real px = kx - t * ex, py = ky - t * ey, rk = 0.5 * v->diam[k];
        if (px * px + py * py < rk * rk)
            return true;
    }
    return false;
}

/* Weighted mean pressure of the fluid neighbours in front of the face (on
 * the side n points to, not behind another body); false when there is none
 * (a dry face). */
static bool face_pressure(const cpl_common *c, const mps_pview *v, const mps_nlist *nl, const mps_real *p, size_t i,
                          const mps_real n[2], mps_real *pbar)
{
    bool near_body = any_blocker(v, nl, i); /* most face particles: no line-of-sight test */
    mps_real sw = 0, swp = 0;
    for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
        size_t j = (size_t)nl->idx[k];
        if (v->role[j] != MPS_ROLE_FLUID)
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        if (dx * n[0] + dy * n[1] <= 0 || (near_body && seen_through_body(v, nl, i, j)))
            continue;
        /* MR-6: the pair's support and volume share (a fine face reaches the coarse fluid) */
        mps_real re = cpl_pair_re(c, v->diam[i], v->diam[j]);
        mps_real w = mps_kernel_w(MPS_KERNEL_WENDLAND, sqrt(dx * dx + dy * dy), re) * cpl_vol_share(c, v->diam[i], v->diam[j]);
        sw += w;
        swp += w * p[j];
    }
    if (sw <= 0)
        return false;
    *pbar = swp / sw;
    return true;
}

static mps_status cpi_compute(void *ctx, mps_core *core)
{
    cpi *c = ctx;
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    const mps_nlist *nl = mps_core_nlist(core);
    const mps_real *p = mps_field_real(P, c->cm.f_p);
    mps_real re = c->cm.ops->re;
    c->wetted = 0;
    memset(c->cm.load, 0, 2 * c->cm.ns * sizeof(mps_real));
    /* the DS reaction is added below, as in pressure_gradient: the schemes differ in the pressure load only */
    for (size_t k = 0; k < c->cm.ns; k++) {
        size_t i = c->cm.s0 + k;
        mps_real n[2], pbar;
        if (!cpl_surface_normal(&v, nl, re, i, n) || !face_pressure(&c->cm, &v, nl, p, i, n, &pbar))
            continue;
        mps_real f = -pbar * v.diam[i] / v.mass[i]; /* F/m with F = -pbar n d (per unit width) */
        c->cm.load[2 * k] = f * n[0];
        c->cm.load[2 * k + 1] = f * n[1];
        c->wetted++;
    }
    cpl_ds_reaction(&c->cm, &v, nl, mps_core_dt(core));
    mps_core_report(core, "coupling_wetted", (double)c->wetted);
    return MPS_OK;
}

static mps_status cpi_extrapolate(void *ctx, mps_core *core)
{
    return cpl_extrapolate_pressure(&((cpi *)ctx)->cm, core);
}

static mps_status cpi_couple(void *ctx, mps_core *core) { return cpl_write_load(&((cpi *)ctx)->cm, core); }

static mps_status cpi_check(void *ctx, mps_core *core) { return cpl_check_penetration(&((cpi *)ctx)->cm, core); }

static mps_status cpi_save(void *ctx, mps_core *core, mps_blob *b)
{
    (void)core;
    return cpl_save(&((cpi *)ctx)->cm, b);
}

static mps_status cpi_load(void *ctx, mps_core *core, mps_blob *b)
{
    (void)core;
    return cpl_load(&((cpi *)ctx)->cm, b);
}

static mps_status cpi_keep_pos(void *ctx, mps_core *core) { return cpl_keep_positions(&((cpi *)ctx)->cm, core); }

static mps_status cpi_iter_begin(void *ctx, mps_core *core) { return cpl_iter_begin(&((cpi *)ctx)->cm, core); }
static mps_status cpi_iter_end(void *ctx, mps_core *core) { return cpl_iter_end(&((cpi *)ctx)->cm, core); }

static const mps_hook cpi_hooks[] = {
    {MPS_STAGE_PRESSURE, -100, cpi_iter_begin, "coupling_iteration_start"},
    {MPS_STAGE_SOLID, 10, cpi_iter_end, "coupling_iteration"},
    {MPS_STAGE_PREDICT, -10, cpi_keep_pos, "coupling_keep_pos"},
    {MPS_STAGE_CORRECT, -5, cpi_extrapolate, "coupling_boundary_pressure"},
    {MPS_STAGE_CORRECT, -10, cpi_compute, "coupling_load"},
    {MPS_STAGE_COUPLE, 0, cpi_couple, "coupling_write"},
    {MPS_STAGE_POST_STEP, -5, cpi_check, "coupling_penetration"},
    {0}};

static const mps_plugin_desc cpi_desc = {
    MPS_PLUGIN_HEADER,
    .kind = "coupling",
    .name = "pressure_integration",
    .version = "0.1.0",
    .license = "MIT",
    .summary = "Hwang et al. (2014) coupling: mean fluid pressure integrated over each wetted surface particle "
               "(for comparison with pressure_gradient).",
    .params = cpi_params,
    .fields = cpi_fields,
    .hooks = cpi_hooks,
    .create = cpi_create,
    .destroy = cpi_destroy,
    .save = cpi_save,
    .load = cpi_load,
};

MPS_PLUGIN_DEFINE(coupling_pressure_integration, cpi_desc)
