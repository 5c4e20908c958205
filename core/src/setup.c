/* Setup: configuration -> validated sections -> plugins loaded -> scene ->
 * plugins created. Everything a run needs before its first step, and all that
 * `mpsfsi check` does. */
#include <dlfcn.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core_internal.h"
#include "mps_build_config.h"
#include "run.h"
#include "schema.h"
#include "setup.h"

/* The built-in plugin folder: the build tree's when this library is the one in
 * the build tree (running uninstalled), else the installed one. */
static const int anchor_in_this_library = 0;

static const char *builtin_plugin_dir(void)
{
    Dl_info info;
    if (dladdr(&anchor_in_this_library, &info) && info.dli_fname) {
        char *copy = mps_strdup(info.dli_fname);
        bool in_build = copy && strcmp(dirname(copy), MPS_BUILD_APP_DIR) == 0;
        mps_free(copy);
        if (in_build)
            return MPS_BUILD_PLUGIN_DIR;
    }
    return MPS_PLUGIN_DIR;
}

static size_t split_path(const char *list, const char *base, char **out, size_t k, size_t max)
{
    char *copy = mps_strdup(list ? list : "");
    for (char *save = NULL, *tok = strtok_r(copy, ":", &save); tok && k < max; tok = strtok_r(NULL, ":", &save)) {
        if (!*tok)
            continue;
        if (tok[0] != '/' && base) {
            size_t n = strlen(base) + strlen(tok) + 2;
            out[k] = mps_alloc(n);
            snprintf(out[k], n, "%s/%s", base, tok);
        } else {
            out[k] = mps_strdup(tok);
        }
        k++;
    }
    mps_free(copy);
    return k;
}

size_t mps_default_plugin_dirs(char **out, size_t max)
{
    size_t k = split_path(getenv("MPSFSI_PLUGIN_PATH"), NULL, out, 0, max);
    if (k < max)
        out[k++] = mps_strdup(builtin_plugin_dir());
    return k;
}

static mps_status make_loader(mps_core *c)
{
    char *dirs[64];
    size_t k = split_path(mps_cfg_get(c->cfg, "plugins", "path"), c->ini_dir, dirs, 0, 32);
    k += mps_default_plugin_dirs(dirs + k, 64 - k);
    mps_status st = mps_loader_create((const char *const *)dirs, k, &c->loader, &c->err);
    for (size_t i = 0; i < k; i++)
        mps_free(dirs[i]);
    return st;
}

/* Which role section (index into mps_role_sections) a section name is, or -1. */
static int role_index(const char *sec)
{
    for (size_t r = 0; r < mps_role_section_count; r++) {
        const char *pat = mps_role_sections[r].section;
        size_t lp = strlen(pat);
        if (pat[lp - 1] == '*' ? strncmp(sec, pat, lp - 1) == 0 && sec[lp - 1] : strcmp(sec, pat) == 0)
            return (int)r;
    }
    return -1;
}

static mps_status load_role_plugin(mps_core *c, const char *sec, int r)
{
    const char *type = mps_cfg_get(c->cfg, sec, "type");
    if (!type && strncmp(sec, "effect.", 7) == 0)
        type = sec + 7; /* [effect.gravity] means type = gravity */
    char where[600];
    snprintf(where, sizeof where, "%s:%d: [%s] type", mps_cfg_file(c->cfg), mps_cfg_line(c->cfg, sec, "type"), sec);
    if (!type)
        return mps_err_set(&c->err, MPS_ERR_INPUT,
                           "%s: [%s] needs a 'type' key naming the %s plugin (`mpsfsi plugins` lists them)",
                           mps_cfg_file(c->cfg), sec, mps_role_sections[r].kind);
    mps_plugin_inst pi = {0};
    MPS_TRY(mps_loader_load(c->loader, mps_role_sections[r].kind, type, where, &pi.desc, &pi.path, &c->err));
    for (int i = 0; i < c->nplugins; i++)
        if (c->plugins[i].desc == pi.desc)
            return mps_err_set(&c->err, MPS_ERR_INPUT, "%s: [%s] loads %s.%s a second time", mps_cfg_file(c->cfg), sec,
                               pi.desc->kind, pi.desc->name);
    mps_plugin_inst *a = mps_realloc(c->plugins, (size_t)(c->nplugins + 1) * sizeof *a);
    if (!a)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    c->plugins = a;
    c->plugins[c->nplugins++] = pi;
    return MPS_OK;
}

/* Role sections first (in the fixed role order), so that their plugins'
 * schemas are known when the other sections are validated. */
static mps_status load_plugins(mps_core *c)
{
    MPS_TRY(make_loader(c));
    for (size_t r = 0; r < mps_role_section_count; r++)
        for (size_t i = 0; i < mps_cfg_section_count(c->cfg); i++) {
            const char *sec = mps_cfg_section_name(c->cfg, i);
            if (role_index(sec) == (int)r)
                MPS_TRY(load_role_plugin(c, sec, (int)r));
        }
    return MPS_OK;
}

static mps_plugin_inst *plugin_of_section(mps_core *c, const char *sec)
{
    const char *type = mps_cfg_get(c->cfg, sec, "type");
    if (!type && strncmp(sec, "effect.", 7) == 0)
        type = sec + 7;
    int r = role_index(sec);
    for (int i = 0; r >= 0 && type && i < c->nplugins; i++)
        if (strcmp(c->plugins[i].desc->kind, mps_role_sections[r].kind) == 0 &&
            strcmp(c->plugins[i].desc->name, type) == 0)
            return &c->plugins[i];
    return NULL;
}

static bool pattern_match(const char *pat, const char *sec)
{
    size_t lp = strlen(pat);
    return pat[lp - 1] == '*' ? strncmp(sec, pat, lp - 1) == 0 && sec[lp - 1] != '\0' : strcmp(sec, pat) == 0;
}

/* Collect the schemas that apply to a section; returns how many (0: nobody owns it). */
static size_t schemas_for(mps_core *c, const char *sec, const mps_param **out, size_t max)
{
    size_t k = 0;
    if (strcmp(sec, "simulation") == 0)
        out[k++] = mps_schema_simulation;
    else if (strcmp(sec, "plugins") == 0)
        out[k++] = mps_schema_plugins;
    else if (strcmp(sec, "output") == 0)
        out[k++] = mps_schema_output;
    else if (strncmp(sec, "group.", 6) == 0 && sec[6])
        out[k++] = mps_schema_group;
    else if (strncmp(sec, "probe.", 6) == 0 && sec[6])
        out[k++] = mps_schema_probe;
    else if (strncmp(sec, "body.", 5) == 0 && sec[5])
        out[k++] = mps_schema_body;
    else if (role_index(sec) >= 0) {
        mps_plugin_inst *pi = plugin_of_section(c, sec);
        out[k++] = strncmp(sec, "effect.", 7) == 0 ? mps_schema_effect_type : mps_schema_role_type;
        if (pi && pi->desc->params)
            out[k++] = pi->desc->params;
    }
    const char *role = strncmp(sec, "body.", 5) == 0 ? mps_cfg_get(c->cfg, sec, "role") : NULL;
    for (int i = 0; i < c->nplugins; i++)
        for (const mps_section_decl *d = c->plugins[i].desc->sections; d && d->pattern && k < max; d++) {
            if (!pattern_match(d->pattern, sec))
                continue;
            if (strcmp(d->pattern, "body.*") == 0 && (!d->role || !role || strcmp(d->role, role) != 0))
                continue;
            out[k++] = d->params;
        }
    return k;
}

static mps_status check_known_sections(mps_core *c)
{
    const char *known[96] = {"simulation", "output", "plugins", "body.*", "group.*", "probe.*"};
    size_t n = 6;
    for (size_t r = 0; r < mps_role_section_count && n < 96; r++)
        known[n++] = mps_role_sections[r].section;
    for (int i = 0; i < c->nplugins; i++)
        for (const mps_section_decl *d = c->plugins[i].desc->sections; d && d->pattern && n < 96; d++)
            if (strcmp(d->pattern, "body.*") != 0)
                known[n++] = d->pattern;
    mps_status st = mps_cfg_check_sections(c->cfg, known, n, &c->err);
    if (st != MPS_OK) {
        size_t len = strlen(c->err.msg);
        snprintf(c->err.msg + len, sizeof c->err.msg - len,
                 "\n(sections such as [bc.NAME] belong to the plugin that declares them and exist only when that "
                 "plugin's role is in the scene)");
    }
    return st;
}

static mps_status validate_sections(mps_core *c)
{
    MPS_TRY(check_known_sections(c));
    static const char *const always[] = {"simulation", "output", "plugins"};
    for (size_t a = 0; a < 3; a++) { /* core sections exist even when absent from the file */
        if (mps_cfg_has_section(c->cfg, always[a]))
            continue;
        const mps_param *sch[1];
        schemas_for(c, always[a], sch, 1);
        mps_section *s = NULL;
        MPS_TRY(mps_section_build(c->cfg, always[a], sch, 1, &s, &c->err));
        MPS_TRY(mps_core_add_section(c, s));
    }
    for (size_t i = 0; i < mps_cfg_section_count(c->cfg); i++) {
        const char *sec = mps_cfg_section_name(c->cfg, i);
        const mps_param *sch[16];
        size_t k = schemas_for(c, sec, sch, 16);
        if (k == 0) /* check_known_sections has refused every unclaimed section */
            return mps_err_set(&c->err, MPS_ERR_INTERNAL, "section [%s] passed the section check but has no schema", sec);
        mps_section *s = NULL;
        MPS_TRY(mps_section_build(c->cfg, sec, sch, k, &s, &c->err));
        const char *aside = mps_section_set_aside(s);
        if (aside)
            mps_log(c, MPS_LOG_WARN, "%s: [%s] type = %s comes from --set; the file's keys that it does not have are "
                    "ignored: %s", mps_cfg_file(c->cfg), sec, mps_cfg_get(c->cfg, sec, "type"), aside);
        MPS_TRY(mps_core_add_section(c, s));
        mps_plugin_inst *pi = plugin_of_section(c, sec);
        if (pi)
            pi->sec = s;
    }
    return MPS_OK;
}

static mps_status read_simulation(mps_core *c)
{
    const mps_section *s = mps_core_section(c, "simulation");
    if (!mps_cfg_has_section(c->cfg, "simulation"))
        return mps_err_set(&c->err, MPS_ERR_INPUT, "%s: missing section [simulation] (end_time and spacing are required)",
                           mps_cfg_file(c->cfg));
    c->end_time = mps_param_real(s, "end_time");
    c->d0 = mps_param_real(s, "spacing");
    c->dt_max = mps_param_real(s, "dt_max");
    c->dt_min = mps_param_real(s, "dt_min");
    c->reorder_every = (int)mps_param_int(s, "reorder_every");
    c->max_steps = mps_param_int(s, "max_steps");
    if (c->dt_min > c->dt_max)
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "dt_min", "is larger than dt_max (%g > %g s)", c->dt_min,
                                 c->dt_max);
#ifdef _OPENMP
    if (mps_param_int(s, "threads") > 0)
        omp_set_num_threads((int)mps_param_int(s, "threads"));
#endif
    return MPS_OK;
}

/* A body's diameter: its own spacing, or the scene's divided by refine (a locally refined fluid
 * block that follows --set simulation.spacing). */
static mps_status body_spacing(mps_core *c, const mps_section *s, mps_real *sp)
{
    mps_real own = mps_param_real(s, "spacing");
    long refine = mps_param_int(s, "refine");
    if (own > 0 && mps_param_given(s, "refine"))
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "refine",
                                 "is given together with spacing = %g m: set one of them (refine = %ld means spacing %g m)",
                                 own, refine, c->d0 / (mps_real)refine);
    *sp = own > 0 ? own : c->d0 / (mps_real)refine;
    return MPS_OK;
}

static mps_status collect_bodies(mps_core *c)
{
    static const mps_role roles[] = {MPS_ROLE_FLUID, MPS_ROLE_WALL, MPS_ROLE_SOLID}; /* choice order */
    for (size_t i = 0; i < c->nsecs; i++) {
        const char *name = mps_section_name(c->secs[i]);
        if (strncmp(name, "body.", 5) != 0)
            continue;
        mps_body_info *a = mps_realloc(c->bodies, (size_t)(c->nbodies + 1) * sizeof *a);
        if (!a)
            return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
        c->bodies = a;
        mps_real sp = c->d0;
        MPS_TRY(body_spacing(c, c->secs[i], &sp));
        c->bodies[c->nbodies++] = (mps_body_info){.name = mps_strdup(name + 5), .sec = c->secs[i],
                                                  .role = roles[mps_param_choice(c->secs[i], "role")],
                                                  .spacing = sp};
    }
    if (c->nbodies == 0)
        return mps_err_set(&c->err, MPS_ERR_INPUT, "%s: the scene has no [body.NAME] section: nothing to simulate",
                           mps_cfg_file(c->cfg));
    return MPS_OK;
}

static mps_status read_domain(mps_core *c)
{
    const mps_section *s = mps_core_section(c, "simulation");
    if (!mps_param_given(s, "domain")) {
        mps_scene_default_domain(c);
        return MPS_OK;
    }
    mps_real d[4];
    mps_param_vec(s, "domain", d, 4);
    if (!(d[2] > d[0] && d[3] > d[1]))
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "domain", "needs xmin < xmax and ymin < ymax");
    c->dom_lo[0] = d[0];
    c->dom_lo[1] = d[1];
    c->dom_hi[0] = d[2];
    c->dom_hi[1] = d[3];
    mps_pview v = mps_particles_view(c->P);
    for (size_t i = 0; i < v.n; i++)
        if (v.pos[2 * i] < d[0] || v.pos[2 * i] > d[2] || v.pos[2 * i + 1] < d[1] || v.pos[2 * i + 1] > d[3])
            return mps_section_error(&c->err, MPS_ERR_INPUT, s, "domain",
                                     "body '%s' has a particle at (%g, %g) m outside the domain",
                                     c->bodies[v.body[i]].name, v.pos[2 * i], v.pos[2 * i + 1]);
    return MPS_OK;
}

static mps_status create_plugin(mps_core *c, int i)
{
    mps_plugin_inst *pi = &c->plugins[i];
    mps_status st = pi->desc->create(c, pi->sec, &pi->ctx);
    if (st != MPS_OK) {
        if (c->err.status == MPS_OK)
            mps_err_set(&c->err, st, "%s: plugin %s.%s could not be created (%s)", mps_cfg_file(c->cfg),
                        pi->desc->kind, pi->desc->name, mps_status_name(st));
        return st;
    }
    for (const mps_hook *h = pi->desc->hooks; h && h->fn; h++) {
        mps_hook_entry e = {.stage = h->stage, .priority = h->priority, .plugin = i, .fn = h->fn, .ctx = pi->ctx,
                            .name = h->name ? h->name : mps_stage_name(h->stage)};
        MPS_TRY(mps_core_add_hook(c, &e));
    }
    return MPS_OK;
}

mps_status mps_setup(mps_core *c, const mps_run_opts *o)
{
    char *dir = mps_strdup(o->ini);
    c->ini_dir = mps_strdup(dirname(dir));
    mps_free(dir);
    c->quiet = o->quiet;
    MPS_TRY(mps_cfg_load(o->ini, o->sets, o->nsets, &c->cfg, &c->err));
    MPS_TRY(load_plugins(c));
    MPS_TRY(validate_sections(c));
    MPS_TRY(read_simulation(c));
    MPS_TRY(collect_bodies(c));
    MPS_TRY(mps_scene_build(c));
    MPS_TRY(read_domain(c));
    c->radius_req = 2.1 * c->d0; /* enough for the core's own checks and front probes */
    MPS_TRY(mps_core_install_core_hooks(c));
    for (int i = 0; i < c->nplugins; i++)
        MPS_TRY(create_plugin(c, i));
    mps_core_sort_hooks(c);
    MPS_TRY(mps_core_nlist_rebuild(c));
    MPS_TRY(mps_scene_check_overlap(c));
    MPS_TRY(mps_core_apply_profiles(c));
    MPS_TRY(mps_probes_create(c));
    return MPS_OK;
}

/* The resolved configuration: every section with defaults filled, then derived values. */
void mps_print_resolved(mps_core *c, FILE *f)
{
    fprintf(f, "; resolved configuration of %s (mpsfsi %s)\n", mps_cfg_file(c->cfg), MPS_VERSION);
    for (size_t i = 0; i < c->nsecs; i++) {
        mps_section_print(c->secs[i], f);
        fputc('\n', f);
    }
    mps_pview v = mps_particles_view(c->P);
    fprintf(f, "; derived\n[derived]\n");
    for (int r = 0; r < MPS_ROLE_COUNT; r++)
        fprintf(f, "particles_%s = %zu\n", mps_role_name((mps_role)r), v.role_end[r] - v.role_begin[r]);
    fprintf(f, "domain = %g %g %g %g\nneighbour_radius = %g\n", c->dom_lo[0], c->dom_lo[1], c->dom_hi[0],
            c->dom_hi[1], c->nl.radius);
    for (int i = 0; i < c->nplugins; i++) {
        const mps_plugin_desc *d = c->plugins[i].desc;
        fprintf(f, "plugin = %s.%s %s (%s)\n", d->kind, d->name, d->version, c->plugins[i].path);
        if (d->dt_limit && c->plugins[i].ctx) {
            mps_real dt = 0;
            const char *why = "";
            if (d->dt_limit(c->plugins[i].ctx, c, &dt, &why) == MPS_OK)
                fprintf(f, "dt_limit.%s.%s = %g ; %s\n", d->kind, d->name, dt, why ? why : "");
        }
    }
}
