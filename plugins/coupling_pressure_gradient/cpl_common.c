/* Shared coupling machinery: see cpl_common.h. */
#include "cpl_common.h"

#include <math.h>
#include <string.h>

#define CPL_R_MIN_FRAC 1e-6 /* as the fluid: coincident pairs are skipped */

static bool scene_has_role(mps_core *core, mps_role role)
{
    for (int b = 0; b < mps_core_body_count(core); b++)
        if (mps_core_body_role(core, b) == role)
            return true;
    return false;
}

/* Does anything set the coupled scene in motion: a body force ([effect.*]), an
 * initial velocity or velocity profile of a body, or a prescribed-velocity
 * boundary condition? A slamming scene with entry speed 0 and no gravity would
 * run to the end with nothing happening. */
static bool scene_moves(mps_core *core)
{
    if (mps_core_sections(core, "effect.", NULL, 0) > 0)
        return true;
    for (int b = 0; b < mps_core_body_count(core); b++) {
        const mps_section *s = mps_core_body_section(core, b);
        mps_real v[2] = {0, 0};
        mps_param_vec(s, "velocity", v, 2);
        const char *prof = mps_param_str(s, "velocity_profile");
        if (v[0] != 0.0 || v[1] != 0.0 || (prof && *prof))
            return true;
    }
    const mps_section *bcs[256];
    size_t n = mps_core_sections(core, "bc.", bcs, 256);
    for (size_t k = 0; k < n && k < 256; k++) {
        mps_real v[2] = {0, 0};
        const char *type = mps_param_text(bcs[k], "type");
        if (type && strcmp(type, "velocity") == 0 && mps_param_text(bcs[k], "velocity")) {
            mps_param_vec(bcs[k], "velocity", v, 2);
            if (v[0] != 0.0 || v[1] != 0.0)
                return true;
        }
    }
    return false;
}

/* A coupling moves the fluid load onto a structure: both must exist. */
static mps_status check_scene(mps_core *core, const mps_section *sec, const char *who)
{
    mps_err *e = mps_core_err(core);
    if (!mps_core_section(core, "solid") || !scene_has_role(core, MPS_ROLE_SOLID))
        return mps_section_error(e, MPS_ERR_INPUT, sec, "type",
                                 "%s needs a [solid] section and at least one [body.NAME] with role = solid "
                                 "(the structure that receives the fluid load); this scene has %s. Add them, "
                                 "or remove [coupling] to simulate the fluid alone",
                                 who, mps_core_section(core, "solid") ? "no solid body" : "no [solid] section");
    if (!mps_core_section(core, "fluid") || !scene_has_role(core, MPS_ROLE_FLUID))
        return mps_section_error(e, MPS_ERR_INPUT, sec, "type",
                                 "%s needs a [fluid] section and at least one [body.NAME] with role = fluid "
                                 "(the fluid whose pressure loads the structure); this scene has %s. Add them, "
                                 "or remove [coupling] to simulate the structure alone",
                                 who, mps_core_section(core, "fluid") ? "no fluid body" : "no [fluid] section");
    if (!mps_core_service_get(core, MPS_SERVICE_FLUID_OPS))
        return mps_section_error(e, MPS_ERR_INPUT, sec, "type",
                                 "%s needs the '%s' service, which the [fluid] plugin '%s' does not offer; "
                                 "use [fluid] type = mps",
                                 who, MPS_SERVICE_FLUID_OPS,
                                 mps_param_str(mps_core_section(core, "fluid"), "type"));
    if (!scene_moves(core))
        return mps_section_error(e, MPS_ERR_INPUT, sec, "type",
                                 "%s: nothing sets this scene in motion: every body starts at rest, there is no "
                                 "[effect.NAME] (e.g. [effect.gravity]) and no [bc.NAME] with type = velocity and a "
                                 "non-zero velocity. Give the entry speed as the velocity of a body (or of the "
                                 "structure's driven group), or add gravity",
                                 who);
    return MPS_OK;
}

/* The fluid's DS constants: read from its section when it has them. */
static void read_fluid_ds(cpl_common *g, mps_core *core)
{
    const mps_section *fs = mps_core_section(core, "fluid");
    bool has = mps_param_text(fs, "ds") && mps_param_text(fs, "alpha_ds") && mps_param_text(fs, "re") &&
               mps_param_text(fs, "kernel");
    if (!has || !mps_param_bool(fs, "ds")) {
        if (g->ds_reaction && !has)
            mps_log(core, MPS_LOG_WARN, "%s: the fluid has no ds/alpha_ds/re/kernel keys: no DS reaction on the structure", g->who);
        g->ds_reaction = false;
        return;
    }
    g->kernel = mps_kernel_from_name(mps_param_str(fs, "kernel")) == MPS_KERNEL_MPS ? MPS_KERNEL_MPS
                                                                                     : MPS_KERNEL_WENDLAND;
    g->re_ratio = mps_param_real(fs, "re");
    g->alpha_ds = mps_param_real(fs, "alpha_ds");
}

/* The fluid's multires key (MR-6): 0 off, 1 volume, 2 common, 3 max; a fluid plugin without
 * it has the formulation of "off". */
static int fluid_multires(mps_core *core)
{
    const mps_section *fs = mps_core_section(core, "fluid");
    const char *mr = fs ? mps_param_text(fs, "multires") : NULL;
    if (!mr)
        return 0;
    return strcmp(mr, "volume") == 0 ? 1 : strcmp(mr, "common") == 0 ? 2 : strcmp(mr, "max") == 0 ? 3 : 0;
}

/* added_mass = aitken: keys, the integrator check and the state buffers. */
static mps_status aitken_create(cpl_common *c, mps_core *core, const mps_section *sec)
{
    mps_err *e = mps_core_err(core);
    c->ait_on = mps_param_choice(sec, "added_mass") == 1;
    if (!c->ait_on)
        return MPS_OK;
    /* Every integrator can repeat a step: symplectic and newmark start from
     * pos/vel alone (newmark forms a_n from them and the load), arkode resets
     * from them and restores its step-size hint on a repeated pass. */
    const mps_section *is = mps_core_section(core, "solid.integrator");
    const char *ld = is ? mps_param_text(is, "load") : NULL;
    if (ld && strcmp(ld, "linear") == 0)
        return mps_section_error(e, MPS_ERR_INPUT, sec, "added_mass",
                                 "%s: added_mass = aitken repeats the solid step, and [solid.integrator] load = "
                                 "linear keeps the previous step's load as state, which a repeated pass would "
                                 "overwrite. Use load = held (the default) with aitken, or added_mass = none", c->who);
    c->ait_max = (int)mps_param_int(sec, "aitken_max_iterations");
    c->ait_tol = mps_param_real(sec, "aitken_tolerance");
    c->ait_omega0 = mps_param_real(sec, "aitken_initial_omega");
    c->ait_mean = mps_param_choice(sec, "aitken_interface") == 0;
    c->snap_pos = mps_alloc((2 * c->n + 1) * sizeof(mps_real));
    c->snap_vel = mps_alloc((2 * c->n + 1) * sizeof(mps_real));
    c->snap_p = mps_alloc((c->n + 1) * sizeof(mps_real));
    c->u_if = mps_alloc((2 * c->ns + 1) * sizeof(mps_real));
    c->r_prev = mps_alloc((2 * c->ns + 1) * sizeof(mps_real));
    c->prev_step = mps_alloc((2 * c->ns + 1) * sizeof(mps_real));
    if (!c->snap_pos || !c->snap_vel || !c->snap_p || !c->u_if || !c->r_prev || !c->prev_step)
        return mps_err_set(e, MPS_ERR_INTERNAL, "%s: out of memory", c->who);
    mps_log(core, MPS_LOG_INFO, "%s: interface sub-iterations with Aitken relaxation (at most %d passes, tolerance %g)",
            c->who, c->ait_max, c->ait_tol);
    return MPS_OK;
}

mps_status cpl_common_create(cpl_common *c, mps_core *core, const mps_section *sec, const char *who)
{
    mps_err *e = mps_core_err(core);
    c->who = who;
    MPS_TRY(check_scene(core, sec, who));
    c->ops = mps_core_service_get(core, MPS_SERVICE_FLUID_OPS);
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    c->s0 = v.role_begin[MPS_ROLE_SOLID];
    c->ns = v.role_end[MPS_ROLE_SOLID] - c->s0;
    c->bp_mode = mps_param_choice(sec, "boundary_pressure");
    c->check_penetration = mps_param_bool(sec, "check_penetration");
    c->pen_dist = mps_param_real(sec, "penetration_distance");
    c->inside_frac = mps_param_real(sec, "inside_fraction");
    /* fluid.ops gives re for the smallest diameter: keep the ratio, scale per particle */
    mps_real dmin = INFINITY, dmax = 0;
    for (size_t i = 0; i < v.n; i++)
        if (v.role[i] != MPS_ROLE_DUMMY)
            dmin = fmin(dmin, v.diam[i]), dmax = fmax(dmax, v.diam[i]);
    c->re_ratio_ops = c->ops->re / dmin;
    c->d_min = dmin;
    c->d_max = dmax;
    c->multires = fluid_multires(core);
    c->re_max = c->re_ratio_ops * dmax;
    c->n0w = mps_kernel_n0(MPS_KERNEL_WENDLAND, c->re_ratio_ops, 1.0);
    MPS_TRY(mps_field_register(P, MPS_FIELD_ACC_FLUID, MPS_FIELD_REAL, 2, MPS_FIELD_DEFAULT, &c->f_load, e));
    c->f_p = mps_field_find(P, MPS_FIELD_PRESSURE);
    if (c->f_p < 0)
        return mps_err_set(e, MPS_ERR_INTERNAL, "%s: the fluid registered no '%s' field", who, MPS_FIELD_PRESSURE);
    c->load = mps_alloc((2 * c->ns + 1) * sizeof(mps_real));
    c->pext = mps_alloc((c->ns + 1) * sizeof(mps_real));
    c->prev = mps_alloc((2 * c->ns + 1) * sizeof(mps_real));
    c->relax = mps_param_real(sec, "relaxation");
    c->relax_time = mps_param_real(sec, "relaxation_time");
    if (c->relax_time > 0.0 && c->relax < 1.0)
        return mps_section_error(e, MPS_ERR_INPUT, sec, "relaxation_time",
                                 "%s: relaxation_time = %g s and relaxation = %g both set the load filter; "
                                 "give one of them (relaxation = 1 with a time constant, or relaxation_time = 0)",
                                 who, c->relax_time, c->relax);
    c->ds_reaction = mps_param_bool(sec, "ds_reaction");
    read_fluid_ds(c, core);
    c->n = v.n;
    c->pos_k = mps_alloc((2 * c->n + 1) * sizeof(mps_real));
    if (!c->load || !c->pext || !c->prev || !c->pos_k)
        return mps_err_set(e, MPS_ERR_INTERNAL, "%s: out of memory", who);
    return aitken_create(c, core, sec);
}

void cpl_common_destroy(cpl_common *c)
{
    mps_free(c->load);
    mps_free(c->pext);
    mps_free(c->prev);
    mps_free(c->pos_k);
    c->load = c->pext = c->prev = c->pos_k = NULL;
    mps_free(c->snap_pos), mps_free(c->snap_vel), mps_free(c->snap_p);
    mps_free(c->u_if), mps_free(c->r_prev), mps_free(c->prev_step);
    c->snap_pos = c->snap_vel = c->snap_p = c->u_if = c->r_prev = c->prev_step = NULL;
}

#define CPL_SURFACE_RADIUS 1.5 /* in d_i: holds the 8 nearest lattice neighbours */
#define CPL_FULL_NEIGHBOURS 8

/* A face of particle i pressed against another body is not wetted. The outward
 * normal from i's own body, n, is stripped of its component towards the
 * abutting material of other non-fluid bodies (wall, dummy, another structure:
 * their particles within CPL_SURFACE_RADIUS d_i, direction m); what is left is
 * the open part of the face. Without this the panel's keel-end particle, whose
 * end face abuts the fixture's keel bar, had a normal tilted 45 deg along the
 * span and took the pressure of the water beside the bar as a load along the
 * span (GM100 up to 0.8 kN/m; SG 0.36-0.45 kN/m of a 2-10 kN/m load at 2-4 ms,
 * where the keel flange also lies under the first face particles, less than a
 * particle's room away). Other bodies' particles further away are across
 * water, not part of this face. */
#define CPL_OPEN_FACE 0.5 /* |open part of n| below this: the face is covered (corner against a wall: 0.71) */
#define CPL_MAX_ABUTTING 4

typedef struct abutting {
    mps_real m[2]; /* Wendland-weighted sum of the directions to the abutting particles */
    int body[CPL_MAX_ABUTTING], nbody;
} abutting;

static bool abutting_body(const abutting *ab, int body)
{
    for (int b = 0; b < ab->nbody; b++)
        if (ab->body[b] == body)
            return true;
    return false;
}

/* The particles of other non-fluid bodies within CPL_SURFACE_RADIUS d_i of i,
 * and the bodies they belong to. */
static void find_abutting(const mps_pview *v, const mps_nlist *nl, mps_real re, size_t i, abutting *ab)
{
    mps_real rs = CPL_SURFACE_RADIUS * v->diam[i];
    ab->m[0] = ab->m[1] = 0;
    ab->nbody = 0;
    for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
        size_t j = (size_t)nl->idx[k];
        if (v->body[j] == v->body[i] || v->role[j] == MPS_ROLE_FLUID)
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real r = sqrt(dx * dx + dy * dy);
        if (r >= rs)
            continue;
        mps_real w = mps_kernel_w(MPS_KERNEL_WENDLAND, r, re);
        ab->m[0] += w * dx;
        ab->m[1] += w * dy;
        if (!abutting_body(ab, v->body[j]) && ab->nbody < CPL_MAX_ABUTTING)
            ab->body[ab->nbody++] = v->body[j];
    }
}

/* Outward normal of i with its own body and the abutting bodies taken as one
 * piece of material (all their particles within the support): the wetted face
 * of a corner whose end abuts a wall, normal to that face. */
static bool joint_normal(const mps_pview *v, const mps_nlist *nl, mps_real re, size_t i, const abutting *ab,
                         mps_real n[2])
{
    mps_real sx = 0, sy = 0;
    for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
        size_t j = (size_t)nl->idx[k];
        if (v->role[j] == MPS_ROLE_FLUID || (v->body[j] != v->body[i] && !abutting_body(ab, v->body[j])))
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real w = mps_kernel_w(MPS_KERNEL_WENDLAND, sqrt(dx * dx + dy * dy), re);
        sx += w * dx;
        sy += w * dy;
    }
    mps_real len = sqrt(sx * sx + sy * sy);
    if (len <= 0)
        return false;
    n[0] = -sx / len;
    n[1] = -sy / len;
    return true;
}

/* n (from i's own body) is kept when nothing abuts i or the abutting body lies
 * behind the face; the face is covered (false) when less than CPL_OPEN_FACE of
 * n is left after removing its part towards the abutting material (a wall less
 * than a particle's room in front); otherwise the normal of the joint material. */
static bool cpl_open_normal(const mps_pview *v, const mps_nlist *nl, mps_real re, size_t i, mps_real n[2])
{
    abutting ab;
    find_abutting(v, nl, re, i, &ab);
    mps_real len = sqrt(ab.m[0] * ab.m[0] + ab.m[1] * ab.m[1]);
    if (len <= 0)
        return true; /* nothing abuts: n unchanged (bit for bit) */
    mps_real mx = ab.m[0] / len, my = ab.m[1] / len, toward = n[0] * mx + n[1] * my;
    if (toward <= 0)
        return true;
    mps_real ox = n[0] - toward * mx, oy = n[1] - toward * my;
    if (sqrt(ox * ox + oy * oy) < CPL_OPEN_FACE)
        return false;
    return joint_normal(v, nl, re, i, &ab, n);
}

bool cpl_surface_normal(const mps_pview *v, const mps_nlist *nl, mps_real re, size_t i, mps_real n[2])
{
    mps_real sx = 0, sy = 0, rs = CPL_SURFACE_RADIUS * v->diam[i];
    int close = 0;
    for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
        size_t j = (size_t)nl->idx[k];
        if (v->body[j] != v->body[i])
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real r = sqrt(dx * dx + dy * dy), w = mps_kernel_w(MPS_KERNEL_WENDLAND, r, re);
        close += r < rs;
        sx += w * dx;
        sy += w * dy;
    }
    mps_real len = sqrt(sx * sx + sy * sy);
    if (close >= CPL_FULL_NEIGHBOURS || len <= 0)
        return false;
    n[0] = -sx / len;
    n[1] = -sy / len;
    return cpl_open_normal(v, nl, re, i, n);
}


/* Adami, Hu & Adams (2012), Eq. 27, without the wall's own acceleration:
 * p_s = sum_f [p_f + rho_f acc_f . (r_s - r_f)] w_sf / sum_f w_sf over the fluid
 * neighbours f (acc_f = the body force, gravity, that the hydrostatic part of
 * the pressure balances). A structure particle no fluid reaches gets p = 0. */
static mps_real extrapolated(const cpl_common *c, const mps_pview *v, const mps_nlist *nl, const mps_real *p,
                             size_t s)
{
    mps_real sw = 0, swp = 0;
    for (mps_index k = nl->start[s]; k < nl->start[s + 1]; k++) {
        size_t f = (size_t)nl->idx[k];
        if (v->role[f] != MPS_ROLE_FLUID)
            continue;
        mps_real dx = v->pos[2 * f] - v->pos[2 * s], dy = v->pos[2 * f + 1] - v->pos[2 * s + 1];
        /* MR-6: a fine structure particle reaches coarse fluid with the pair's support (re d_min
         * held fewer than one fluid particle at d_F/d_S = 2.5) */
        mps_real re = cpl_pair_re(c, v->diam[s], v->diam[f]);
        mps_real w = mps_kernel_w(MPS_KERNEL_WENDLAND, sqrt(dx * dx + dy * dy), re) * cpl_vol_share(c, v->diam[s], v->diam[f]);
        sw += w;
        swp += w * (p[f] - cpl_rho(v, f) * (v->acc[2 * f] * dx + v->acc[2 * f + 1] * dy)); /* r_s - r_f = -(dx, dy) */
    }
    return sw > 0 ? swp / sw : 0.0;
}

mps_status cpl_extrapolate_pressure(cpl_common *c, mps_core *core)
{
    if (c->bp_mode == 1)
        return MPS_OK;
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    const mps_nlist *nl = mps_core_nlist(core);
    mps_real *p = mps_field_real(P, c->f_p);
    /* values first, then the update: each uses fluid pressures only */
    for (size_t k = 0; k < c->ns; k++)
        c->pext[k] = extrapolated(c, &v, nl, p, c->s0 + k);
    for (size_t k = 0; k < c->ns; k++)
        p[c->s0 + k] = c->bp_mode == 2 ? fmax(p[c->s0 + k], c->pext[k]) : c->pext[k];
    return MPS_OK;
}

mps_status cpl_keep_positions(cpl_common *c, mps_core *core)
{
    memcpy(c->pos_k, mps_particles_view(mps_core_particles(core)).pos, 2 * c->n * sizeof(mps_real));
    return MPS_OK;
}

/* Velocity increment the fluid's DS gives fluid particle i from structure
 * particle j (fmps_ds_dvel's pair term before the division by sum w), or 0. */
static bool ds_pair(const cpl_common *g, const mps_pview *v, size_t i, size_t j, mps_real dt, mps_real f[2])
{
    mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
    mps_real dij = 0.5 * (v->diam[i] + v->diam[j]), r = sqrt(dx * dx + dy * dy);
    mps_real re = g->re_ratio * cpl_support_d(g, v->diam[i], v->diam[j]);
    mps_real dsr = g->alpha_ds * dij;
    if (r >= dsr || r >= re)
        return false;
    mps_real ex = g->pos_k[2 * j] - g->pos_k[2 * i], ey = g->pos_k[2 * j + 1] - g->pos_k[2 * i + 1];
    mps_real el = sqrt(ex * ex + ey * ey);
    if (el < CPL_R_MIN_FRAC * re)
        ex = dx, ey = dy, el = r;
    if (el < CPL_R_MIN_FRAC * re)
        return false;
    ex /= el, ey /= el;
    mps_real par = dx * ex + dy * ey, perp2 = fmax(0.0, r * r - par * par);
    mps_real gap = sqrt(fmax(0.0, dsr * dsr - perp2)) - fabs(par);
    if (gap <= 0.0)
        return false;
    mps_real ri = cpl_rho(v, i), rj = cpl_rho(v, j), share = rj / (ri + rj); /* Eq. 7: rho_j/(rho_i+rho_j) */
    mps_real w = mps_kernel_w(g->kernel, fmax(r, CPL_R_MIN_FRAC * re), re) * cpl_vol_share(g, v->diam[i], v->diam[j]);
    mps_real a = share * gap / dt * w, sgn = par >= 0 ? 1.0 : -1.0;
    f[0] = -a * sgn * ex;
    f[1] = -a * sgn * ey;
    return true;
}

/* Sum of weights over the whole support of fluid particle i: A_DS's V_i = 1/sum w. */
static mps_real ds_weight_sum(const cpl_common *g, const mps_pview *v, const mps_nlist *nl, size_t i)
{
    mps_real sw = 0;
    for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
        size_t j = (size_t)nl->idx[k];
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real re = g->re_ratio * cpl_support_d(g, v->diam[i], v->diam[j]), r = sqrt(dx * dx + dy * dy);
        if (r < re) /* with the fluid DS's volume shares (MR-5) */
            sw += mps_kernel_w(g->kernel, fmax(r, CPL_R_MIN_FRAC * re), re) * cpl_vol_share(g, v->diam[i], v->diam[j]);
    }
    return sw;
}

/* Reaction of the DS push: structure particle j loses the momentum m_i du_ij
 * that fluid particle i gains in this step, i.e. acc_j -= m_i du_ij / (m_j dt).
 * Serial over fluid particles in store order: the sums do not depend on the
 * thread count. */
void cpl_ds_reaction(cpl_common *g, const mps_pview *v, const mps_nlist *nl, mps_real dt)
{
    if (!g->ds_reaction)
        return;
    for (size_t i = v->role_begin[MPS_ROLE_FLUID]; i < v->role_end[MPS_ROLE_FLUID]; i++) {
        mps_real sw = -1.0;
        for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
            size_t j = (size_t)nl->idx[k];
            mps_real f[2];
            if (v->role[j] != MPS_ROLE_SOLID || !ds_pair(g, v, i, j, dt, f))
                continue;
            if (sw < 0)
                sw = ds_weight_sum(g, v, nl, i);
            mps_real s = v->mass[i] / (v->mass[j] * dt * sw);
            g->load[2 * (j - g->s0)] -= s * f[0];
            g->load[2 * (j - g->s0) + 1] -= s * f[1];
        }
    }
}

mps_status cpl_write_load(cpl_common *c, mps_core *core)
{
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    mps_real *a = mps_field_real(P, c->f_load);
    if (c->ait_on) { /* the solid starts from the step's start, whatever the PPE saw */
        memcpy(v.pos + 2 * c->s0, c->snap_pos + 2 * c->s0, 2 * c->ns * sizeof(mps_real));
        memcpy(v.vel + 2 * c->s0, c->snap_vel + 2 * c->s0, 2 * c->ns * sizeof(mps_real));
        memcpy(c->prev, c->prev_step, 2 * c->ns * sizeof(mps_real));
    }
    /* under-relaxed load: a first-order filter in time, per step or by its time constant */
    mps_real w = c->relax_time > 0.0 ? -expm1(-mps_core_dt(core) / c->relax_time) : c->relax;
    if (w < 1.0 && c->have_prev)
        for (size_t k = 0; k < 2 * c->ns; k++)
            c->load[k] = w * c->load[k] + (1.0 - w) * c->prev[k];
    memcpy(c->prev, c->load, 2 * c->ns * sizeof(mps_real));
    c->have_prev = true;
    memset(a, 0, 2 * v.n * sizeof(mps_real));
    memcpy(a + 2 * c->s0, c->load, 2 * c->ns * sizeof(mps_real));
    mps_real fx = 0, fy = 0; /* serial sum: the same whatever the thread count */
    for (size_t k = 0; k < c->ns; k++) {
        fx += v.mass[c->s0 + k] * c->load[2 * k];
        fy += v.mass[c->s0 + k] * c->load[2 * k + 1];
    }
    mps_core_report(core, "coupling_Fx", fx);
    mps_core_report(core, "coupling_Fy", fy);
    return MPS_OK;
}

/* Every pass starts from the state after PREDICT; the PPE sees the structure at
 * x^n with the pass's interface velocity u_if (pass 0: u^n, the staggered
 * scheme). Placing it at x^n + dt u_if instead (the fluid's own r* = r^n + dt u*)
 * was tried on the light plate under water and failed earlier (23 against 50 ms
 * at dt = 2e-4): kept at x^n, as the walls are. */
mps_status cpl_iter_begin(cpl_common *c, mps_core *core)
{
    if (!c->ait_on)
        return MPS_OK;
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    if (c->iter == 0) {
        memcpy(c->snap_pos, v.pos, 2 * v.n * sizeof(mps_real));
        memcpy(c->snap_vel, v.vel, 2 * v.n * sizeof(mps_real));
        memcpy(c->snap_p, mps_field_real(P, c->f_p), v.n * sizeof(mps_real));
        memcpy(c->u_if, v.vel + 2 * c->s0, 2 * c->ns * sizeof(mps_real)); /* pass 0: u^n */
        memcpy(c->prev_step, c->prev, 2 * c->ns * sizeof(mps_real));
    }
    for (size_t k = 0; k < 2 * c->ns; k++) {
        v.pos[2 * c->s0 + k] = c->snap_pos[2 * c->s0 + k];
        v.vel[2 * c->s0 + k] = c->u_if[k];
    }
    return MPS_OK;
}

/* Interface sub-iterations (Kuttler & Wall 2008, Eq. 44-45 of their paper):
 * the fixed point is the structure velocity u that the PPE sees. Pass m: the
 * PPE with u_if^m gives a load, the solid step from the step's start gives
 * u^m = (x^{n+1} - x^n)/dt (aitken_interface = mean) or u^{n+1} (end);
 * residual r^m = u^m - u_if^m; u_if^{m+1} = u_if^m + omega^m r^m with Aitken's
 * omega^m = -omega^{m-1} r^{m-1}.(r^m - r^{m-1}) / |r^m - r^{m-1}|^2
 * (omega^0 = aitken_initial_omega). Pass 0 is the staggered scheme itself.
 * Why mean: a structure mode that oscillates within the step (omega dt > pi)
 * answers a load with an end-of-step velocity of the opposite sign, and the
 * converged step then amplifies it; its displacement over the step always
 * follows the load (docs/theory-coupling.md section 10). */
/* The structure velocity of DOF k that the interface iterates on (aitken_interface). */
static mps_real seen_velocity(const cpl_common *c, const mps_real *x, const mps_real *x0, const mps_real *u,
                              mps_real dt, size_t k)
{
    return c->ait_mean ? (x[k] - x0[k]) / dt : u[k];
}

mps_status cpl_iter_end(cpl_common *c, mps_core *core)
{
    if (!c->ait_on)
        return MPS_OK;
    mps_particles *P = mps_core_particles(core);
    mps_pview v = mps_particles_view(P);
    const mps_real *u = v.vel + 2 * c->s0, *u0 = c->snap_vel + 2 * c->s0;
    const mps_real *x = v.pos + 2 * c->s0, *x0 = c->snap_pos + 2 * c->s0, dt = mps_core_dt(core);
    mps_real rr = 0, du2 = 0, num = 0, den = 0;
    for (size_t k = 0; k < 2 * c->ns; k++) { /* serial sums: the same for any thread count */
        mps_real r = seen_velocity(c, x, x0, u, dt, k) - c->u_if[k], dr = r - c->r_prev[k];
        rr += r * r, du2 += (u[k] - u0[k]) * (u[k] - u0[k]);
        num += c->r_prev[k] * dr, den += dr * dr;
    }
    c->ait_passes++;
    if (rr <= c->ait_tol * c->ait_tol * du2 || c->iter + 1 >= c->ait_max) {
        mps_core_report(core, "coupling_passes", (double)(c->iter + 1));
        mps_core_report(core, "coupling_residual", du2 > 0 ? sqrt(rr / du2) : 0.0);
        c->ait_steps++;
        c->iter = 0;
        return MPS_OK;
    }
    c->omega = c->iter == 0 || den <= 0 ? c->ait_omega0 : -c->omega * num / den;
    for (size_t k = 0; k < 2 * c->ns; k++) {
        mps_real r = seen_velocity(c, x, x0, u, dt, k) - c->u_if[k];
        c->u_if[k] += c->omega * r;
        c->r_prev[k] = r;
    }
    /* back to the start of PRESSURE: fluid r*, u*, walls, p^n (the structure is
     * placed by cpl_iter_begin, restored to x^n, u^n at COUPLE) */
    memcpy(v.pos, c->snap_pos, 2 * v.n * sizeof(mps_real));
    memcpy(v.vel, c->snap_vel, 2 * v.n * sizeof(mps_real));
    memcpy(mps_field_real(P, c->f_p), c->snap_p, v.n * sizeof(mps_real));
    c->iter++;
    mps_core_repeat_stages(core, MPS_STAGE_PRESSURE);
    return MPS_OK;
}

/* Solid particles binned in square cells of size re over their bounding box,
 * rebuilt at POST_STEP: the core's list is from the start of the step and
 * misses a structure that moved far within it. */
typedef struct cpl_grid {
    mps_real lo[2], h;
    long nx, ny;
    mps_index *head, *next; /* head[cell], next[k]: solid k, -1 ends */
} cpl_grid;

static mps_status grid_build(cpl_grid *g, const cpl_common *c, const mps_pview *v, mps_err *e)
{
    mps_real hi[2] = {-INFINITY, -INFINITY};
    g->lo[0] = g->lo[1] = INFINITY;
    g->h = c->re_max;
    for (size_t k = 0; k < c->ns; k++)
        for (int d = 0; d < 2; d++) {
            g->lo[d] = fmin(g->lo[d], v->pos[2 * (c->s0 + k) + d]);
            hi[d] = fmax(hi[d], v->pos[2 * (c->s0 + k) + d]);
        }
    g->nx = (long)((hi[0] - g->lo[0]) / g->h) + 1;
    g->ny = (long)((hi[1] - g->lo[1]) / g->h) + 1;
    g->head = mps_alloc((size_t)(g->nx * g->ny) * sizeof(mps_index));
    g->next = mps_alloc((c->ns + 1) * sizeof(mps_index));
    if (!g->head || !g->next)
        return mps_err_set(e, MPS_ERR_INTERNAL, "%s: out of memory (penetration check)", c->who);
    for (long q = 0; q < g->nx * g->ny; q++)
        g->head[q] = -1;
    for (size_t k = c->ns; k-- > 0;) { /* reverse insertion: cells list solids in store order */
        long cx = (long)((v->pos[2 * (c->s0 + k)] - g->lo[0]) / g->h);
        long cy = (long)((v->pos[2 * (c->s0 + k) + 1] - g->lo[1]) / g->h);
        g->next[k] = g->head[cy * g->nx + cx];
        g->head[cy * g->nx + cx] = (mps_index)k;
    }
    return MPS_OK;
}

static void grid_free(cpl_grid *g)
{
    mps_free(g->head);
    mps_free(g->next);
}

/* Share of the kernel-weighted directions to a structure particle's own-body
 * neighbours below which it counts as interior: a particle on a flat face has
 * |sum w e| / sum w = 0.38 (Wendland, re = 2.1-2.4 d), interior lattice
 * particles (and the middle row of a plate 3 particles thick) 0. */
#define CPL_SURFACE_ASYMMETRY 0.15

/* Is fluid particle i behind the face of the structure at its nearest
 * structure particle j? j's outward normal is minus the kernel-weighted sum of
 * the directions to its own body's neighbours (current positions). An interior
 * j (no face) means i is inside; at a surface j, i is inside when its centre
 * lies behind j's centre along that normal, i.e. deeper than half a particle
 * into the structure - the measure the scene checkers use
 * (tests/scene/wedge/slam.py). */
static bool behind_face(const cpl_common *c, const mps_pview *v, const cpl_grid *g, size_t i, size_t j)
{
    mps_real re = c->re_ratio_ops * v->diam[j], sx = 0, sy = 0, sw = 0;
    long cx = (long)floor((v->pos[2 * j] - g->lo[0]) / g->h), cy = (long)floor((v->pos[2 * j + 1] - g->lo[1]) / g->h);
    for (long y = cy - 1; y <= cy + 1; y++)
        for (long x = cx - 1; x <= cx + 1; x++) {
            if (x < 0 || y < 0 || x >= g->nx || y >= g->ny)
                continue;
            for (mps_index k = g->head[y * g->nx + x]; k >= 0; k = g->next[k]) {
                size_t s = c->s0 + (size_t)k;
                if (s == j || v->body[s] != v->body[j])
                    continue;
                mps_real dx = v->pos[2 * s] - v->pos[2 * j], dy = v->pos[2 * s + 1] - v->pos[2 * j + 1];
                mps_real r = sqrt(dx * dx + dy * dy), w = mps_kernel_w(MPS_KERNEL_WENDLAND, r, re);
                if (w <= 0 || r <= 0)
                    continue;
                sx += w * dx / r, sy += w * dy / r, sw += w;
            }
        }
    mps_real len = sqrt(sx * sx + sy * sy);
    if (sw <= 0 || len < CPL_SURFACE_ASYMMETRY * sw)
        return true;
    /* outward normal -(sx, sy)/len */
    return -(sx * (v->pos[2 * i] - v->pos[2 * j]) + sy * (v->pos[2 * i + 1] - v->pos[2 * j + 1])) < 0;
}

/* Distance test (a fluid particle has entered a solid particle's core) and
 * neighbourhood test (the structure's share of its kernel weights, against
 * the weight of a full lattice, n0: a particle surrounded by structure). The
 * neighbourhood test alone also fires on a lone spray particle sliding along
 * a face - no fluid neighbours, its centre between two face particles less
 * than half a diameter in front of them: up to 1.0-1.3 n0 of structure weight
 * although it is outside. So a particle over inside_fraction counts as inside
 * only if it is also behind the face at its nearest structure particle. */
static mps_status check_one(const cpl_common *c, mps_core *core, const mps_pview *v, const cpl_grid *g, size_t i)
{
    mps_real re = c->re_ratio_ops * v->diam[i], ws = 0, rmin = INFINITY;
    size_t jmin = 0;
    long cx = (long)floor((v->pos[2 * i] - g->lo[0]) / g->h), cy = (long)floor((v->pos[2 * i + 1] - g->lo[1]) / g->h);
    for (long y = cy - 1; y <= cy + 1; y++)
        for (long x = cx - 1; x <= cx + 1; x++) {
            if (x < 0 || y < 0 || x >= g->nx || y >= g->ny)
                continue;
            for (mps_index k = g->head[y * g->nx + x]; k >= 0; k = g->next[k]) {
                size_t j = c->s0 + (size_t)k;
                mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
                mps_real r = sqrt(dx * dx + dy * dy), dij = 0.5 * (v->diam[i] + v->diam[j]);
                /* weight per lattice site of i's size: finer structure particles count by volume */
                ws += mps_kernel_w(MPS_KERNEL_WENDLAND, r, re) * (v->diam[j] * v->diam[j]) / (v->diam[i] * v->diam[i]);
                if (r < rmin)
                    rmin = r, jmin = j;
                if (r < c->pen_dist * dij)
                    return mps_core_fail_particle(
                        core, (mps_index)i,
                        "fluid particle is inside structure body '%s': %.3g m from solid particle id %d, less than "
                        "[coupling] penetration_distance = %g of their mean diameter. The structure moved through the "
                        "fluid faster than the pressure could push it away: lower [fluid] courant or [simulation] dt_max",
                        mps_core_body_name(core, v->body[j]), r, (int)v->id[j], c->pen_dist);
            }
        }
    if (ws > c->inside_frac * c->n0w && behind_face(c, v, g, i, jmin))
        return mps_core_fail_particle(core, (mps_index)i,
                                      "fluid particle is inside structure body '%s': behind its face at solid particle "
                                      "id %d, where the structure's particles give %.0f%% of a full lattice's kernel "
                                      "weight (more than [coupling] inside_fraction = %g). Lower [fluid] courant or "
                                      "[simulation] dt_max",
                                      mps_core_body_name(core, v->body[jmin]), (int)v->id[jmin], 100.0 * ws / c->n0w,
                                      c->inside_frac);
    return MPS_OK;
}

mps_status cpl_check_penetration(cpl_common *c, mps_core *core)
{
    if (!c->check_penetration || c->ns == 0)
        return MPS_OK;
    mps_pview v = mps_particles_view(mps_core_particles(core));
    cpl_grid g = {0};
    mps_status st = grid_build(&g, c, &v, mps_core_err(core));
    for (size_t i = v.role_begin[MPS_ROLE_FLUID]; st == MPS_OK && i < v.role_end[MPS_ROLE_FLUID]; i++)
        st = check_one(c, core, &v, &g, i);
    grid_free(&g);
    return st;
}

mps_status cpl_save(cpl_common *c, mps_blob *b)
{
    uint8_t have = c->have_prev;
    MPS_TRY(mps_blob_put(b, "coupling.have_prev", &have, sizeof have));
    return mps_blob_put(b, "coupling.prev", c->prev, 2 * c->ns * sizeof(mps_real));
}

mps_status cpl_load(cpl_common *c, mps_blob *b)
{
    uint8_t have = 0;
    MPS_TRY(mps_blob_get(b, "coupling.have_prev", &have, sizeof have));
    c->have_prev = have != 0;
    return mps_blob_get(b, "coupling.prev", c->prev, 2 * c->ns * sizeof(mps_real));
}
