/* integrator.newmark — implicit Newmark-beta integrator of the solid block.
 * Takes the outer step whole (step size independent of the solid's wave
 * speed); Newton on the end-of-step positions with KLU sparse solves
 * (newmark.c). Talks to the elastic model through the "solid.model" service. */
#include <string.h>

#include "mpsfsi/core.h"
#include "mpsfsi/plugin.h"
#include "mpsfsi/solid.h"
#include "newmark.h"

typedef struct nm_plugin {
    nm_params params;
    nm_solver *solver;
    const mps_solid_model *model;
    size_t first, ns;   /* solid block */
    mps_real *aext;      /* external load of the step [2 ns] */
} nm_plugin;

static const mps_param nm_schema[] = {
    {.key = "beta", .type = MPS_PARAM_REAL, .def = "0.25", .min = 0.0, .max = 1.0,
     .flags = MPS_PARAM_MIN_OPEN, .unit = "",
     .help = "Newmark beta; unconditionally stable when 2 beta >= gamma (average acceleration: 0.25)"},
    {.key = "gamma", .type = MPS_PARAM_REAL, .def = "0.5", .min = 0.5, .max = 1.0, .unit = "",
     .help = "Newmark gamma in [0.5, 2 beta]; 0.5 has no numerical damping, larger values damp "
             "high frequencies and make the scheme first order"},
    {.key = "tol", .type = MPS_PARAM_REAL, .def = "1e-8", .min = 0.0, .max = 0.1,
     .flags = MPS_PARAM_MIN_OPEN, .unit = "",
     .help = "Newton tolerance: converged when the position residual of every DOF is below "
             "tol x particle spacing d0"},
    {.key = "max_iter", .type = MPS_PARAM_INT, .def = "20", .min = 1, .max = 1000, .unit = "",
     .help = "Newton iterations allowed per step; not converging stops the run (exit 1) with a diagnosis"},
    {.key = "newton", .type = MPS_PARAM_CHOICE, .def = "modified", .choices = "full|modified", .unit = "",
     .help = "modified: model Jacobian and KLU factorisation once per step, refreshed when the residual "
             "falls less than 2x per iteration (1.8-2.5x cheaper on the Gray plate); full: every iteration"},
    {0}};

static const mps_field_decl nm_fields[] = {
    {.name = "pos", .type = MPS_FIELD_REAL, .ncomp = 2, .access = MPS_READ | MPS_WRITE,
     .help = "solid positions advanced by one outer step"},
    {.name = "vel", .type = MPS_FIELD_REAL, .ncomp = 2, .access = MPS_READ | MPS_WRITE,
     .help = "solid velocities advanced by one outer step"},
    {.name = "acc", .type = MPS_FIELD_REAL, .ncomp = 2, .access = MPS_READ,
     .help = "external acceleration (gravity, ...) held constant over the step"},
    {.name = MPS_FIELD_ACC_FLUID, .type = MPS_FIELD_REAL, .ncomp = 2, .access = MPS_READ,
     .help = "fluid load on the structure (Eq. 8) held constant over the step, when a coupling writes it"},
    {0}};

static mps_status nm_plugin_create(mps_core *core, const mps_section *sec, void **ctx)
{
    mps_err *e = mps_core_err(core);
    nm_plugin *pl = mps_alloc(sizeof *pl);
    if (!pl)
        return mps_err_set(e, MPS_ERR_INTERNAL, "integrator.newmark: out of memory");
    pl->params = (nm_params){.beta = mps_param_real(sec, "beta"),
                             .gamma = mps_param_real(sec, "gamma"),
                             .tol = mps_param_real(sec, "tol"),
                             .length = mps_core_spacing(core),
                             .max_iter = (int)mps_param_int(sec, "max_iter"),
                             .modified = mps_param_choice(sec, "newton") == 1};
    *ctx = pl;
    char why[512];
    if (nm_params_check(&pl->params, why, sizeof why) != MPS_OK)
        return mps_section_error(e, MPS_ERR_INPUT, sec,
                                 mps_param_given(sec, "beta") ? "beta" : "gamma", "%s", why);
    return MPS_OK;
}

static void nm_plugin_destroy(void *ctx)
{
    nm_plugin *pl = ctx;
    if (!pl)
        return;
    nm_destroy(&pl->solver);
    mps_free(pl->aext);
    mps_free(pl);
}

/* The model registers its service in its create, so it is known at SETUP. */
static mps_status nm_setup(void *ctx, mps_core *core)
{
    nm_plugin *pl = ctx;
    mps_particles *p = mps_core_particles(core);
    mps_pview v = mps_particles_view(p);
    pl->first = v.role_begin[MPS_ROLE_SOLID];
    pl->ns = v.role_end[MPS_ROLE_SOLID] - pl->first;
    pl->model = mps_core_service_get(core, MPS_SERVICE_SOLID_MODEL);
    pl->aext = mps_alloc((2 * pl->ns + 1) * sizeof(mps_real));
    if (!pl->aext)
        return mps_err_set(mps_core_err(core), MPS_ERR_INTERNAL, "integrator.newmark: out of memory");
    if (!pl->model)
        mps_log(core, MPS_LOG_INFO, "integrator.newmark: no solid.model service: free particles");
    return nm_create(&pl->params, pl->ns, pl->model, &pl->solver, mps_core_err(core));
}

static void gather_load(nm_plugin *pl, mps_core *core) { mps_solid_external_load(core, pl->first, pl->ns, pl->aext); }

static mps_status nm_solid(void *ctx, mps_core *core)
{
    nm_plugin *pl = ctx;
    if (pl->ns == 0)
        return MPS_OK;
    gather_load(pl, core);
    mps_pview v = mps_particles_view(mps_core_particles(core));
    nm_stats st;
    mps_err local = {0};
    mps_status rc = nm_step(pl->solver, core, mps_core_time(core), mps_core_dt(core),
                            v.pos + 2 * pl->first, v.vel + 2 * pl->first, pl->aext, &st, &local);
    if (rc == MPS_ERR_NUMERIC)
        return mps_core_fail(core, "%s", local.msg);
    if (rc != MPS_OK)
        return mps_err_set(mps_core_err(core), rc, "%s", local.msg);
    mps_core_report(core, "newmark_newton_iter", st.newton_iter);
    mps_core_report(core, "newmark_linsolve_s", st.linsolve_s);
    mps_core_report(core, "newmark_jacobian_s", st.jacobian_s);
    return MPS_OK;
}

static const mps_hook nm_hooks[] = {
    {.stage = MPS_STAGE_SETUP, .priority = 0, .fn = nm_setup, .name = "newmark_setup"},
    {.stage = MPS_STAGE_SOLID, .priority = 0, .fn = nm_solid, .name = "newmark_step"},
    {0}};

static const mps_plugin_desc nm_desc = {
    MPS_PLUGIN_HEADER,
    .kind = "integrator",
    .name = "newmark",
    .version = "0.1.0",
    .license = "MIT",
    .summary = "implicit Newmark-beta solid integrator (Newton + KLU), step independent of the wave speed",
    .params = nm_schema,
    .fields = nm_fields,
    .hooks = nm_hooks,
    .create = nm_plugin_create,
    .destroy = nm_plugin_destroy,
};

MPS_PLUGIN_DEFINE(integrator_newmark, nm_desc)
