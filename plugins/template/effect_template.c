/* effect_template — a documented example plugin to copy.
 *
 * Physics: a linear drag on the particles of chosen roles,
 *     dv/dt = ... - c v ,
 * added to the external acceleration field "acc" at the FORCES stage. Alone
 * (no other force) a free particle then decays as v(t) = v0 exp(-c t).
 *
 * Use in a scene:
 *     [plugins]
 *     path = /where/effect_template.so/lives
 *     [effect.template]      ; 'type' defaults to the NAME after "effect."
 *     c = 2.0                ; drag rate [1/s]
 *     roles = solid fluid    ; which particles feel it
 *
 * To make your own plugin: copy this folder, rename the file and the
 * descriptor to KIND_NAME (e.g. effect_buoyancy), change the schema and the
 * hook. See docs/plugin-guide.md for the whole contract. */
#include <stdio.h>
#include <string.h>

/* The only header a plugin needs: the public API of libmpsfsi. */
#include <mpsfsi/mpsfsi.h>

/* ---- 1. parameter schema ----------------------------------------------------
 * Every key the user may write in [effect.template] is declared here, with
 * type, default, bounds, unit and a one-sentence help (shown by
 * `mpsfsi describe effect.template`). The core validates the section against
 * it before anything runs: unknown keys, bad types and out-of-range values
 * are reported to the user with file, line, key and the allowed range, so the
 * plugin never sees an invalid value. The 'type' key is the core's. */
static const mps_param tpl_schema[] = {
    {.key = "c", .type = MPS_PARAM_REAL, .def = "0", .min = 0.0, .max = 1e6,
     .unit = "1/s", .help = "Drag rate c: acc -= c * vel on the selected particles (c >= 0)."},
    {.key = "roles", .type = MPS_PARAM_STRING, .def = "fluid solid",
     .flags = MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX, .unit = NULL,
     .help = "Particle roles that feel the drag, separated by spaces: fluid, wall, dummy, solid."},
    {0} /* terminator */
};

/* ---- 2. fields ----------------------------------------------------------------
 * Every per-particle field the plugin touches, with its access. The core
 * checks the declarations against the store (a READ of a field nobody
 * creates is an error at start-up) and the conformance tests check that a
 * plugin writes only what it declares. A plugin that needs its own per-particle
 * data declares it with MPS_CREATE and registers it in create(). */
static const mps_field_decl tpl_fields[] = {
    {"vel", MPS_FIELD_REAL, 2, MPS_READ, "velocity the drag opposes"},
    {"acc", MPS_FIELD_REAL, 2, MPS_READ | MPS_WRITE, "external acceleration the drag adds to"},
    {0}};

/* ---- 3. state --------------------------------------------------------------
 * Everything lives in a context allocated in create() and freed in destroy():
 * no global variables, so two instances can coexist. Particle indices are
 * only valid for the role blocks that never move (wall, dummy, solid); the
 * fluid block is reordered, so we store roles, not indices. */
typedef struct tpl_ctx {
    mps_real c;                    /* drag rate [1/s] */
    bool on_role[MPS_ROLE_COUNT];  /* which role blocks feel the drag */
} tpl_ctx;

/* Parse "fluid solid" into on_role[]. An unknown word is the user's mistake:
 * report it through mps_section_error, which prefixes "FILE:LINE: [section] key:"
 * and makes the CLI exit with status 2 (bad input). */
static mps_status parse_roles(tpl_ctx *t, const mps_section *sec, mps_err *e)
{
    const char *s = mps_param_str(sec, "roles"), *sep = " ,\t";
    int n = 0;
    for (s += strspn(s, sep); *s; s += strspn(s, sep)) {
        char word[32];
        size_t len = strcspn(s, sep);
        snprintf(word, sizeof word, "%.*s", (int)len, s);
        int r = mps_role_from_name(word);
        if (r < 0)
            return mps_section_error(e, MPS_ERR_INPUT, sec, "roles",
                                     "unknown role '%s' (allowed: fluid, wall, dummy, solid)", word);
        t->on_role[r] = true;
        n++;
        s += len;
    }
    if (n == 0)
        return mps_section_error(e, MPS_ERR_INPUT, sec, "roles",
                                 "no role given (allowed: fluid, wall, dummy, solid)");
    return MPS_OK;
}

/* ---- 4. create / destroy -----------------------------------------------------
 * create() runs once the particles exist and the section is validated. Read
 * typed values with mps_param_*; register fields, services and the search
 * radius here. On failure fill mps_core_err(core) and return its status. */
static mps_status tpl_create(mps_core *core, const mps_section *sec, void **ctx)
{
    tpl_ctx *t = mps_alloc(sizeof *t);
    if (!t)
        return mps_err_set(mps_core_err(core), MPS_ERR_INTERNAL, "effect.template: out of memory");
    t->c = mps_param_real(sec, "c");
    mps_status st = parse_roles(t, sec, mps_core_err(core));
    if (st != MPS_OK) {
        mps_free(t);
        return st;
    }
    mps_log(core, MPS_LOG_INFO, "effect.template: drag c = %g 1/s", t->c);
    *ctx = t;
    return MPS_OK;
}

/* Frees everything create() allocated. The core calls it once, also after a
 * failed run. */
static void tpl_destroy(void *ctx) { mps_free(ctx); }

/* ---- 5. the stage hook ----------------------------------------------------------
 * FORCES is where explicit accelerations are summed into "acc" (the core
 * zeroes it at PRE_STEP). Each particle is independent, so the loop could be
 * an OpenMP `parallel for` and still give the same result whatever the number
 * of threads (never accumulate into a shared sum in an order-dependent way).
 * A numerical failure would be reported with mps_core_fail_particle(). */
static mps_status tpl_forces(void *ctx, mps_core *core)
{
    const tpl_ctx *t = ctx;
    mps_pview v = mps_particles_view(mps_core_particles(core));
    for (int r = 0; r < MPS_ROLE_COUNT; r++) {
        if (!t->on_role[r])
            continue;
        for (size_t i = v.role_begin[r]; i < v.role_end[r]; i++) {
            v.acc[2 * i] -= t->c * v.vel[2 * i];
            v.acc[2 * i + 1] -= t->c * v.vel[2 * i + 1];
        }
    }
    return MPS_OK;
}

/* Hooks: stage, priority (ascending within the stage; 0 is the core's own
 * work; gravity and other body forces use 0..100), function, a name for
 * the timing table of summary.json. */
static const mps_hook tpl_hooks[] = {
    {MPS_STAGE_FORCES, 50, tpl_forces, "template_drag"},
    {0}};

/* ---- 6. time-step limit ------------------------------------------------------------
 * An explicit integrator applies v_{n+1} = v_n (1 - c dt) for this force: it
 * decays monotonically only for c dt < 1, so we ask for dt <= 0.5/c (the
 * core takes the minimum over all plugins and [simulation] dt_max). */
static mps_status tpl_dt_limit(void *ctx, mps_core *core, mps_real *dt_max, const char **reason)
{
    (void)core; /* unused here; -Wextra would warn */
    const tpl_ctx *t = ctx;
    *dt_max = t->c > 0 ? 0.5 / t->c : 1e30;
    *reason = "template drag";
    return MPS_OK;
}

/* ---- 7. checkpoint / restart -----------------------------------------------------
 * Fields are saved by the core. A plugin saves only state that is not in a
 * field or in its section (e.g. a running integral, a random generator). This
 * one has none, so the functions are empty; they are here to show the shape:
 *     save: return mps_blob_put(b, "effect.template.sum", &t->sum, sizeof t->sum);
 *     load: return mps_blob_get(b, "effect.template.sum", &t->sum, sizeof t->sum);
 * The blob is shared with the core and the other plugins: prefix every tag
 * with KIND.NAME. A missing tag or a size mismatch on load returns
 * MPS_ERR_INPUT (the restart is refused instead of running on garbage).
 * Both may also simply be NULL in the descriptor. */
static mps_status tpl_save(void *ctx, mps_core *core, mps_blob *b)
{
    (void)ctx, (void)core, (void)b;
    return MPS_OK;
}

static mps_status tpl_load(void *ctx, mps_core *core, mps_blob *b)
{
    (void)ctx, (void)core, (void)b;
    return MPS_OK;
}

/* ---- 8. the descriptor -------------------------------------------------------------
 * MPS_PLUGIN_HEADER fills the ABI fields the loader checks (major/minor, the
 * descriptor size, sizeof(mps_real), sizeof(mps_index)). kind and name must
 * match the file name: effect_template.so. */
static const mps_plugin_desc tpl_desc = {
    MPS_PLUGIN_HEADER,
    .kind = "effect",
    .name = "template",
    .version = "1.0.0",
    .license = "MIT",
    .summary = "Linear drag acc -= c*vel on chosen particle roles (example plugin to copy).",
    .params = tpl_schema,
    .sections = NULL,
    .fields = tpl_fields,
    .hooks = tpl_hooks,
    .create = tpl_create,
    .destroy = tpl_destroy,
    .dt_limit = tpl_dt_limit,
    .save = tpl_save,
    .load = tpl_load,
};

/* Exports `const mps_plugin_desc *mps_plugin_effect_template_desc(void)`, the
 * one and only visible symbol (build with -fvisibility=hidden). */
MPS_PLUGIN_DEFINE(effect_template, tpl_desc)
