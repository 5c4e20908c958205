/* Test-only plugin effect.fault: at a chosen step it writes NaN into the
 * external acceleration of one particle, so that the run must stop with a
 * diagnosis naming the stage and hook where the state became non-finite. */
#include <math.h>

#include "mpsfsi/mpsfsi.h"

typedef struct fault {
    long step;
    long particle;
} fault;

static const mps_param params[] = {
    {"step", MPS_PARAM_INT, "3", 0, 1e9, 0, NULL, 0, "", "Step at which to inject NaN."},
    {"particle", MPS_PARAM_INT, "0", 0, 1e9, 0, NULL, 0, "", "Store index of the particle to poison."},
    {0}};

static mps_status create(mps_core *core, const mps_section *sec, void **ctx)
{
    fault *f = mps_alloc(sizeof *f);
    if (!f)
        return mps_err_set(mps_core_err(core), MPS_ERR_INTERNAL, "out of memory");
    f->step = mps_param_int(sec, "step");
    f->particle = mps_param_int(sec, "particle");
    *ctx = f;
    return MPS_OK;
}

static void destroy(void *ctx) { mps_free(ctx); }

static mps_status inject(void *ctx, mps_core *core)
{
    fault *f = ctx;
    mps_pview v = mps_particles_view(mps_core_particles(core));
    if (mps_core_step(core) == f->step && (size_t)f->particle < v.n)
        v.acc[2 * f->particle + 1] = NAN;
    return MPS_OK;
}

static const mps_hook hooks[] = {{MPS_STAGE_FORCES, 100, inject, "inject_nan"}, {0}};

static const mps_plugin_desc desc = {
    MPS_PLUGIN_HEADER,
    .kind = "effect",
    .name = "fault",
    .version = "1.0.0",
    .license = "MIT",
    .summary = "Test only: injects NaN into one particle's acceleration at one step.",
    .params = params,
    .hooks = hooks,
    .create = create,
    .destroy = destroy,
};

MPS_PLUGIN_DEFINE(effect_fault, desc)
