/* effect.gravity — a uniform body force g added to the external acceleration
 * field `acc` at the FORCES stage (Eqs. 1 and 8: the +g term). Absent from a
 * scene, it is not loaded and nothing feels gravity. */
#include <stdlib.h>
#include <string.h>

#include "mpsfsi/mpsfsi.h"

typedef struct gravity {
    mps_real g[2];
    bool role_on[MPS_ROLE_COUNT];
} gravity;

static const mps_param params[] = {
    {"g", MPS_PARAM_VEC, "0 -9.81", 0, 0, MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX, NULL, 2, "m/s^2",
     "Gravitational acceleration vector."},
    {"roles", MPS_PARAM_STRING, "fluid solid", 0, 0, MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX, NULL, 0, NULL,
     "Roles that feel gravity, separated by spaces (fluid, solid; walls do not move)."},
    {0}};

static const mps_field_decl fields[] = {{"acc", MPS_FIELD_REAL, 2, MPS_READ | MPS_WRITE, "adds g"}, {0}};

static mps_status parse_roles(gravity *g, mps_core *core, const mps_section *sec)
{
    char buf[256];
    strncpy(buf, mps_param_str(sec, "roles"), sizeof buf - 1);
    buf[sizeof buf - 1] = '\0';
    for (char *sv = NULL, *tok = strtok_r(buf, " ,", &sv); tok; tok = strtok_r(NULL, " ,", &sv)) {
        int r = mps_role_from_name(tok);
        if (r != MPS_ROLE_FLUID && r != MPS_ROLE_SOLID)
            return mps_section_error(mps_core_err(core), MPS_ERR_INPUT, sec, "roles",
                                     "unknown or immovable role '%s'; allowed: fluid, solid", tok);
        g->role_on[r] = true;
    }
    return MPS_OK;
}

static mps_status create(mps_core *core, const mps_section *sec, void **ctx)
{
    gravity *g = mps_alloc(sizeof *g);
    if (!g)
        return mps_err_set(mps_core_err(core), MPS_ERR_INTERNAL, "out of memory");
    mps_param_vec(sec, "g", g->g, 2);
    mps_status st = parse_roles(g, core, sec);
    if (st != MPS_OK) {
        mps_free(g);
        return st;
    }
    *ctx = g;
    return MPS_OK;
}

static void destroy(void *ctx) { mps_free(ctx); }

static mps_status add_gravity(void *ctx, mps_core *core)
{
    const gravity *g = ctx;
    mps_pview v = mps_particles_view(mps_core_particles(core));
    for (int r = 0; r < MPS_ROLE_COUNT; r++) {
        if (!g->role_on[r])
            continue;
        for (size_t i = v.role_begin[r]; i < v.role_end[r]; i++) {
            v.acc[2 * i] += g->g[0];
            v.acc[2 * i + 1] += g->g[1];
        }
    }
    return MPS_OK;
}

static const mps_hook hooks[] = {{MPS_STAGE_FORCES, 0, add_gravity, "gravity"}, {0}};

static const mps_plugin_desc desc = {
    MPS_PLUGIN_HEADER,
    .kind = "effect",
    .name = "gravity",
    .version = "1.0.0",
    .license = "MIT",
    .summary = "Uniform gravitational acceleration added to acc at the FORCES stage.",
    .params = params,
    .fields = fields,
    .hooks = hooks,
    .create = create,
    .destroy = destroy,
};

MPS_PLUGIN_DEFINE(effect_gravity, desc)
