/* The scheduler: stage loop, time step, checks, output, checkpoints. */
#include <libgen.h>
#include <math.h>
#include <stdlib.h>
#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "io.h"
#include "mps_build_config.h"
#include "run.h"
#include "setup.h"
#include "threads.h"
#ifdef _OPENMP
#include <omp.h>
#endif

static volatile sig_atomic_t stop_signal = 0; /* the one global a signal handler can reach */

static void on_signal(int sig) { stop_signal = sig; }

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the core's own hooks ---- */
typedef struct run_state {
    mps_core *c;
    mps_real *backup; /* pos and vel at the start of the step: the last good state */
    size_t backup_n;
    long snap;        /* snapshots written */
    double next_snap, snap_every, next_probe, probe_every, next_ckpt, ckpt_every;
    double *snap_times;
    size_t snap_cap;
    mps_field *out_fields;
    int nout;
    char *base; /* scene name */
    double wall0, last_progress, last_flush;
    bool tty;
    mps_thread_guard guard; /* fewer threads while other jobs compete for the cores */
} run_state;

static mps_status core_pre_step(void *ctx, mps_core *c)
{
    run_state *rs = ctx;
    mps_pview v = mps_particles_view(c->P);
    memset(v.acc, 0, 2 * v.n * sizeof(mps_real));
    memcpy(rs->backup, v.pos, 2 * v.n * sizeof(mps_real));
    memcpy(rs->backup + 2 * v.n, v.vel, 2 * v.n * sizeof(mps_real));
    return MPS_OK;
}

static mps_status reorder_fluid(mps_core *c)
{
    mps_pview v = mps_particles_view(c->P);
    size_t fb = v.role_begin[MPS_ROLE_FLUID], nf = v.role_end[MPS_ROLE_FLUID] - fb;
    mps_index *perm = mps_alloc((v.n ? v.n : 1) * sizeof *perm);
    if (!perm)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    for (size_t i = 0; i < v.n; i++)
        perm[i] = (mps_index)i;
    mps_status st = mps_cell_order(v.pos + 2 * fb, nf, c->nl.radius > 0 ? c->nl.radius : 2.1 * c->d0, perm + fb, &c->err);
    for (size_t k = 0; st == MPS_OK && k < nf; k++)
        perm[fb + k] += (mps_index)fb;
    if (st == MPS_OK)
        st = mps_particles_permute(c->P, perm, &c->err);
    mps_free(perm);
    return st;
}

static mps_status core_neighbours(void *ctx, mps_core *c)
{
    (void)ctx;
    if (c->reorder_every > 0 && c->step % c->reorder_every == 0)
        MPS_TRY(reorder_fluid(c));
    return mps_core_nlist_rebuild(c);
}

/* Any NaN or infinity among a[0..m): its exponent bits are all set, and only then does
 * adding one unit of the exponent carry into the sign bit. An OR of these sums
 * vectorises (SSE2: and, add, or; no branch per value); isfinite per value, after every
 * hook, was 1.3 % of a Lobovsky step's instructions, all on one thread
 * (docs/performance-fluid.md, "Seventh round"). */
static bool any_not_finite(const mps_real *a, size_t m)
{
    const uint64_t exp_mask = UINT64_C(0x7ff0000000000000), exp_unit = UINT64_C(0x0010000000000000);
    uint64_t acc = 0;
    for (size_t k = 0; k < m; k++) {
        uint64_t u;
        memcpy(&u, &a[k], sizeof u);
        acc |= (u & exp_mask) + exp_unit;
    }
    return (acc >> 63) != 0;
}

static mps_status check_finite(mps_core *c, const char *after)
{
    mps_pview v = mps_particles_view(c->P);
    _Static_assert(sizeof(mps_real) == sizeof(uint64_t), "mps_real is a binary64 double");
    if (!any_not_finite(v.pos, 2 * v.n) && !any_not_finite(v.vel, 2 * v.n))
        return MPS_OK;
    for (size_t i = 0; i < v.n; i++)
        if (!isfinite(v.pos[2 * i]) || !isfinite(v.pos[2 * i + 1]) || !isfinite(v.vel[2 * i]) ||
            !isfinite(v.vel[2 * i + 1]))
            return mps_core_fail_particle(c, (mps_index)i, "position or velocity is not finite after %s", after);
    return MPS_OK;
}

static mps_status core_post_step(void *ctx, mps_core *c)
{
    (void)ctx;
    mps_pview v = mps_particles_view(c->P);
    for (size_t i = 0; i < v.n; i++) {
        mps_real x = v.pos[2 * i], y = v.pos[2 * i + 1];
        if (x < c->dom_lo[0] || x > c->dom_hi[0] || y < c->dom_lo[1] || y > c->dom_hi[1])
            return mps_core_fail_particle(c, (mps_index)i, "left the domain [%g, %g] x [%g, %g] m", c->dom_lo[0],
                                          c->dom_hi[0], c->dom_lo[1], c->dom_hi[1]);
    }
    return MPS_OK;
}

mps_status mps_core_install_core_hooks(mps_core *c)
{
    run_state *rs = c->runner;
    const mps_hook_entry hooks[] = {
        {MPS_STAGE_PRE_STEP, 0, -1, core_pre_step, rs, "zero_acc", 0, 0},
        {MPS_STAGE_NEIGHBOURS, 0, -1, core_neighbours, rs, "neighbour_search", 0, 0},
        {MPS_STAGE_POST_STEP, 0, -1, core_post_step, rs, "domain_check", 0, 0},
    };
    for (size_t i = 0; i < sizeof hooks / sizeof hooks[0]; i++)
        MPS_TRY(mps_core_add_hook(c, &hooks[i]));
    return MPS_OK;
}

/* ---- stages ---- */
static mps_status run_stage(mps_core *c, mps_stage s)
{
    c->stage = s;
    for (int k = 0; k < c->nhooks; k++) {
        mps_hook_entry *h = &c->hooks[k];
        if (h->stage != s)
            continue;
        double t0 = now();
        mps_status st = h->fn(h->ctx, c);
        double dtw = now() - t0;
        h->wall += dtw;
        h->calls++;
        if (h->plugin >= 0)
            c->plugins[h->plugin].wall += dtw;
        if (st != MPS_OK) {
            if (c->err.status == MPS_OK)
                mps_err_set(&c->err, st, "stage %s, hook %s failed (%s)", mps_stage_name(s), h->name, mps_status_name(st));
            return st;
        }
        char after[128];
        snprintf(after, sizeof after, "stage %s hook %s", mps_stage_name(s), h->name);
        MPS_TRY(check_finite(c, after));
    }
    return MPS_OK;
}

static mps_status choose_dt(mps_core *c)
{
    mps_real dt = c->dt_max;
    c->dt_reason = "dt_max";
    for (int i = 0; i < c->nplugins; i++) {
        const mps_plugin_desc *d = c->plugins[i].desc;
        if (!d->dt_limit)
            continue;
        mps_real lim = INFINITY;
        const char *why = NULL;
        MPS_TRY(d->dt_limit(c->plugins[i].ctx, c, &lim, &why));
        if (lim < dt) {
            dt = lim;
            c->dt_reason = why ? why : d->name;
        }
    }
    if (!(dt >= c->dt_min))
        return mps_core_fail(c, "the time step collapsed: %s allows %g s, below [simulation] dt_min = %g s",
                             c->dt_reason, dt, c->dt_min);
    /* Reach end_time without a sliver of a step: a projection method's pressure
     * scales with 1/dt (the PPE source is rho/dt times a divergence), so a last
     * step of a few percent of dt spikes every pressure in the final output row.
     * When the end is more than one but less than two steps away, take half of
     * what is left; the final step is then at least half a step too. */
    mps_real left = c->end_time - c->t;
    if (left <= dt * (1.0 + 1e-9)) {
        dt = left;
        c->dt_reason = "end_time";
    } else if (left < 2.0 * dt) {
        dt = 0.5 * left;
        c->dt_reason = "end_time";
    }
    c->dt = dt;
    return MPS_OK;
}

static mps_status one_step(mps_core *c)
{
    MPS_TRY(choose_dt(c));
    c->repeat_from = MPS_STAGE_SETUP;
    for (mps_stage s = MPS_STAGE_PRE_STEP; s <= MPS_STAGE_POST_STEP; s++) {
        MPS_TRY(run_stage(c, s));
        if (c->repeat_from != MPS_STAGE_SETUP) { /* mps_core_repeat_stages: sub-iteration */
            s = c->repeat_from - 1;
            c->repeat_from = MPS_STAGE_SETUP;
        }
    }
    c->step++;
    c->t += c->dt;
    return MPS_OK;
}

/* ---- output ---- */
static mps_status select_output_fields(run_state *rs, mps_core *c)
{
    const char *spec = mps_param_str(mps_core_section(c, "output"), "fields");
    bool all = strcmp(spec, "all") == 0;
    int nf = mps_field_count(c->P);
    rs->out_fields = mps_alloc((size_t)(nf + 1) * sizeof(mps_field));
    if (!rs->out_fields)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    for (mps_field f = 0; f < nf; f++) {
        const char *name = mps_field_name(c->P, f);
        bool want = all ? (mps_field_flags(c->P, f) & MPS_FIELD_OUTPUT) != 0 : false;
        if (!all) {
            char *copy = mps_strdup(spec);
            for (char *sv = NULL, *tok = strtok_r(copy, " ,", &sv); tok; tok = strtok_r(NULL, " ,", &sv))
                want = want || strcmp(tok, name) == 0;
            mps_free(copy);
        }
        if (want && f != MPS_F_POS)
            rs->out_fields[rs->nout++] = f;
    }
    return MPS_OK;
}

static mps_status write_snapshot(run_state *rs, mps_core *c, const char *fname)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", c->outdir, fname);
    return mps_vtp_write(path, c->P, rs->out_fields, rs->nout, c->t, &c->err);
}

/* A diagnostic snapshot carries every field, whatever [output] fields says. */
static mps_status write_full_snapshot(mps_core *c, const char *fname, double t)
{
    int nf = mps_field_count(c->P), k = 0;
    mps_field *all = mps_alloc((size_t)(nf + 1) * sizeof *all);
    if (!all)
        return MPS_ERR_INTERNAL;
    for (mps_field f = 0; f < nf; f++)
        if (f != MPS_F_POS)
            all[k++] = f;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", c->outdir, fname);
    mps_err e = {0};
    mps_status st = mps_vtp_write(path, c->P, all, k, t, &e);
    mps_free(all);
    return st;
}

static mps_status write_pvd(run_state *rs, mps_core *c)
{
    char path[4096], **names = mps_alloc((size_t)(rs->snap + 1) * sizeof(char *));
    if (!names)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    for (long k = 0; k < rs->snap; k++) {
        names[k] = mps_alloc(512);
        snprintf(names[k], 512, "%s_%06ld.vtp", rs->base, k);
    }
    snprintf(path, sizeof path, "%s/%s.pvd", c->outdir, rs->base);
    mps_status st = mps_pvd_write(path, rs->snap_times, (const char *const *)names, (size_t)rs->snap, &c->err);
    for (long k = 0; k < rs->snap; k++)
        mps_free(names[k]);
    mps_free(names);
    return st;
}

static mps_status output_if_due(run_state *rs, mps_core *c, bool force)
{
    const double eps = 1e-9 * (c->dt > 0 ? c->dt : 1.0);
    bool fresh = mps_probes_last_time(c) < c->t; /* never two rows at one time */
    bool probe_due = rs->probe_every > 0 ? c->t + eps >= rs->next_probe : true;
    if (fresh && (force || probe_due)) {
        MPS_TRY(mps_probes_sample(c));
        while (rs->probe_every > 0 && rs->next_probe <= c->t + eps)
            rs->next_probe += rs->probe_every;
    }
    bool snaps = mps_param_bool(mps_core_section(c, "output"), "snapshots");
    bool last_is_now = rs->snap && rs->snap_times[rs->snap - 1] >= c->t;
    if (last_is_now || !(force || c->t + eps >= rs->next_snap))
        return MPS_OK;
    rs->next_snap = (double)(rs->snap + 1) * rs->snap_every;
    MPS_TRY(run_stage(c, MPS_STAGE_OUTPUT));
    if (!snaps)
        return MPS_OK;
    if ((size_t)rs->snap >= rs->snap_cap) {
        rs->snap_cap = rs->snap_cap ? 2 * rs->snap_cap : 64;
        double *t = mps_realloc(rs->snap_times, rs->snap_cap * sizeof(double));
        if (!t)
            return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
        rs->snap_times = t;
    }
    char fname[512];
    snprintf(fname, sizeof fname, "%s_%06ld.vtp", rs->base, rs->snap);
    MPS_TRY(write_snapshot(rs, c, fname));
    rs->snap_times[rs->snap++] = c->t;
    return write_pvd(rs, c);
}

/* ---- checkpoints ---- */
static mps_status plugin_blobs(mps_core *c, mps_blob *b, bool save)
{
    for (int i = 0; i < c->nplugins; i++) {
        const mps_plugin_desc *d = c->plugins[i].desc;
        if (!(save ? d->save : d->load))
            continue;
        MPS_TRY(save ? d->save(c->plugins[i].ctx, c, b) : d->load(c->plugins[i].ctx, c, b));
    }
    return MPS_OK;
}

static mps_status write_checkpoint(run_state *rs, mps_core *c, const char *name)
{
    mps_blob *b = mps_blob_new();
    if (!b)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    double counters[6] = {c->t, (double)c->step, (double)rs->snap, rs->next_snap, rs->next_probe, rs->next_ckpt};
    mps_status st = mps_blob_put(b, "core.counters", counters, sizeof counters);
    if (st == MPS_OK && rs->snap)
        st = mps_blob_put(b, "core.snap_times", rs->snap_times, (size_t)rs->snap * sizeof(double));
    if (st == MPS_OK)
        st = mps_particles_save(c->P, b, &c->err);
    if (st == MPS_OK)
        st = mps_probes_save(c, b);
    if (st == MPS_OK)
        st = plugin_blobs(c, b, true);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", c->outdir, name);
    if (st == MPS_OK)
        st = mps_checkpoint_write(path, b, &c->err);
    if (st != MPS_OK && c->err.status == MPS_OK)
        mps_err_set(&c->err, st, "writing checkpoint %s: %s", path, mps_blob_error(b) ? mps_blob_error(b) : mps_status_name(st));
    mps_blob_free(&b);
    return st;
}

static mps_status read_checkpoint(run_state *rs, mps_core *c, const char *path)
{
    mps_blob *b = NULL;
    MPS_TRY(mps_checkpoint_read(path, &b, &c->err));
    double counters[6];
    mps_status st = mps_blob_get(b, "core.counters", counters, sizeof counters);
    if (st == MPS_OK) {
        c->t = counters[0];
        c->step = (long)counters[1];
        rs->snap = (long)counters[2];
        rs->next_snap = counters[3];
        rs->next_probe = counters[4];
        rs->next_ckpt = counters[5];
        rs->snap_cap = (size_t)rs->snap + 64;
        rs->snap_times = mps_realloc(rs->snap_times, rs->snap_cap * sizeof(double));
        if (rs->snap)
            st = mps_blob_get(b, "core.snap_times", rs->snap_times, (size_t)rs->snap * sizeof(double));
    }
    if (st == MPS_OK)
        st = mps_particles_load(c->P, b, &c->err);
    if (st == MPS_OK)
        st = mps_probes_load(c, b);
    if (st == MPS_OK)
        st = plugin_blobs(c, b, false);
    if (st != MPS_OK && c->err.status == MPS_OK)
        mps_err_set(&c->err, MPS_ERR_INPUT, "%s: checkpoint does not match this scene (%s)", path,
                    mps_blob_error(b) ? mps_blob_error(b) : "a record is missing or has another size");
    mps_blob_free(&b);
    return st;
}

/* ---- summary ---- */
static void json_sections(mps_json *j, mps_core *c)
{
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (f) {
        mps_print_resolved(c, f);
        fclose(f);
        mps_json_str(j, "resolved_config", text);
        free(text);
    }
}

static mps_status write_summary(run_state *rs, mps_core *c, mps_status st)
{
    mps_json *j = mps_json_new();
    if (!j)
        return MPS_ERR_INTERNAL;
    mps_json_obj_begin(j, NULL);
    mps_json_str(j, "status", st == MPS_OK ? "ok" : mps_status_name(st));
    mps_json_int(j, "exit_code", mps_status_exit_code(st));
    mps_json_str(j, "message", st == MPS_OK ? "" : c->err.msg);
    mps_json_str(j, "mpsfsi_version", MPS_VERSION);
    mps_json_str(j, "scene", mps_cfg_file(c->cfg));
    mps_json_int(j, "steps", c->step);
    mps_json_num(j, "simulated_time", c->t);
    mps_json_num(j, "end_time", c->end_time);
    mps_json_num(j, "wall_time", now() - rs->wall0);
    mps_json_num(j, "spacing", c->d0);
    mps_json_obj_begin(j, "particles");
    mps_pview v = mps_particles_view(c->P);
    for (int r = 0; r < MPS_ROLE_COUNT; r++)
        mps_json_int(j, mps_role_name((mps_role)r), (long long)(v.role_end[r] - v.role_begin[r]));
    mps_json_obj_end(j);
    mps_json_arr_begin(j, "plugins");
    for (int i = 0; i < c->nplugins; i++) {
        const mps_plugin_desc *d = c->plugins[i].desc;
        mps_json_obj_begin(j, NULL);
        mps_json_str(j, "kind", d->kind);
        mps_json_str(j, "name", d->name);
        mps_json_str(j, "version", d->version);
        mps_json_str(j, "path", c->plugins[i].path);
        mps_json_num(j, "wall_time", c->plugins[i].wall);
        mps_json_obj_end(j);
    }
    mps_json_arr_end(j);
    mps_json_obj_begin(j, "threads"); /* the thread guard (threads.h) */
    mps_json_int(j, "configured", rs->guard.full);
    mps_json_str(j, "adapt", rs->guard.on ? "on" : "off");
    mps_json_int(j, "fewest", rs->guard.fewest);
    mps_json_int(j, "reductions", rs->guard.reductions);
    mps_json_int(j, "increases", rs->guard.increases);
    mps_json_num(j, "reduced_wall_time", rs->guard.reduced_seconds);
    mps_json_obj_end(j);
    mps_json_obj_begin(j, "stages"); /* wall time per stage, summed over its hooks */
    for (int sg = 0; sg < MPS_STAGE_COUNT; sg++) {
        double w = 0.0;
        for (int k = 0; k < c->nhooks; k++)
            w += c->hooks[k].stage == (mps_stage)sg ? c->hooks[k].wall : 0.0;
        mps_json_num(j, mps_stage_name((mps_stage)sg), w);
    }
    mps_json_obj_end(j);
    mps_json_arr_begin(j, "hooks");
    for (int k = 0; k < c->nhooks; k++) {
        const mps_hook_entry *h = &c->hooks[k];
        mps_json_obj_begin(j, NULL);
        mps_json_str(j, "stage", mps_stage_name(h->stage));
        mps_json_str(j, "hook", h->name);
        mps_json_str(j, "plugin", h->plugin < 0 ? "core" : c->plugins[h->plugin].desc->name);
        mps_json_int(j, "calls", h->calls);
        mps_json_num(j, "wall_time", h->wall);
        mps_json_obj_end(j);
    }
    mps_json_arr_end(j);
    mps_json_obj_begin(j, "reports");
    for (int k = 0; k < c->nreports; k++) {
        mps_json_obj_begin(j, c->reports[k].key);
        mps_json_num(j, "last", c->reports[k].last);
        mps_json_num(j, "mean", c->reports[k].count ? c->reports[k].sum / (double)c->reports[k].count : 0.0);
        mps_json_int(j, "count", c->reports[k].count);
        mps_json_obj_end(j);
    }
    mps_json_obj_end(j);
    json_sections(j, c);
    mps_json_obj_end(j);
    char path[4096];
    snprintf(path, sizeof path, "%s/summary.json", c->outdir);
    mps_err e2 = {0};
    const char *text = mps_json_text(j);
    mps_status ws = mps_write_file_atomic(path, text, strlen(text), &e2);
    mps_json_free(&j);
    return ws;
}

/* ---- progress ---- */
static void progress(run_state *rs, mps_core *c, bool final)
{
    if (c->quiet)
        return;
    double t = now(), el = t - rs->wall0;
    if (!final && t - rs->last_progress < (rs->tty ? 0.25 : 5.0))
        return;
    rs->last_progress = t;
    double frac = c->end_time > 0 ? c->t / c->end_time : 1.0;
    double eta = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    char threads[64] = "";
    if (rs->guard.current < rs->guard.full)
        snprintf(threads, sizeof threads, "  threads %d of %d (cores busy)", rs->guard.current, rs->guard.full);
    fprintf(stderr, "%st = %.5g / %.5g s  step %ld  dt %.3g (%s)  %.1f steps/s  ETA %.0f s%s%s", rs->tty ? "\r" : "",
            c->t, c->end_time, c->step, c->dt, c->dt_reason ? c->dt_reason : "-", el > 0 ? (double)c->step / el : 0.0,
            eta, threads, rs->tty ? "\033[K" : "\n");
    if (final && rs->tty)
        fputc('\n', stderr);
}

/* ---- the run ---- */
static char *scene_base(const char *ini)
{
    char *copy = mps_strdup(ini), *b = basename(copy), *dot = strrchr(b, '.');
    if (dot)
        *dot = '\0';
    char *r = mps_strdup(b);
    mps_free(copy);
    return r;
}

static mps_status prepare_outdir(mps_core *c, const mps_run_opts *o, run_state *rs)
{
    const char *cfgdir = mps_param_str(mps_core_section(c, "output"), "dir");
    char buf[4096];
    if (o->outdir)
        snprintf(buf, sizeof buf, "%s", o->outdir);
    else if (cfgdir && *cfgdir)
        snprintf(buf, sizeof buf, "%s", cfgdir);
    else
        snprintf(buf, sizeof buf, "out/%s", rs->base);
    c->outdir = mps_strdup(buf);
    MPS_TRY(mps_mkdir_p(c->outdir, &c->err));
    char *text = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&text, &len);
    if (!f)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    mps_print_resolved(c, f);
    fclose(f);
    snprintf(buf, sizeof buf, "%s/resolved.ini", c->outdir);
    mps_status st = mps_write_file_atomic(buf, text, len, &c->err);
    free(text);
    return st;
}

static void schedule(run_state *rs, mps_core *c)
{
    const mps_section *out = mps_core_section(c, "output");
    rs->snap_every = mps_param_real(out, "every") > 0 ? mps_param_real(out, "every") : c->end_time / 20.0;
    rs->probe_every = mps_param_real(out, "probe_every");
    rs->ckpt_every = mps_param_real(out, "checkpoint_every");
    rs->next_snap = 0.0;
    rs->next_probe = 0.0;
    rs->next_ckpt = rs->ckpt_every > 0 ? rs->ckpt_every : INFINITY;
}

static mps_status save_failure(run_state *rs, mps_core *c)
{
    /* The state at the start of the failing step, for inspection: positions and
     * velocities as they were; other fields as at the failure. */
    mps_pview v = mps_particles_view(c->P);
    write_full_snapshot(c, "failure.vtp", c->t);
    memcpy(v.pos, rs->backup, 2 * v.n * sizeof(mps_real));
    memcpy(v.vel, rs->backup + 2 * v.n, 2 * v.n * sizeof(mps_real));
    write_full_snapshot(c, "last_good.vtp", c->t);
    return MPS_OK;
}

/* After a step: the thread guard's window (threads.h). The first reduction is said once;
 * summary.json counts them all. */
static void guard_threads(run_state *rs, mps_core *c)
{
    int change = mps_thread_guard_after_step(&rs->guard, now());
    if (change < 0 && rs->guard.reductions == 1)
        mps_log(c, MPS_LOG_INFO,
                "other jobs are using the cores: %d of %d threads from step %ld (t = %g s) while they do; "
                "results do not depend on the count ([simulation] adapt_threads)",
                rs->guard.current, rs->guard.full, c->step, c->t);
}

static mps_status loop(run_state *rs, mps_core *c)
{
    const double eps = 1e-12 * (c->end_time > 0 ? c->end_time : 1.0);
    while (c->t < c->end_time - eps && (c->max_steps == 0 || c->step < c->max_steps)) {
        if (stop_signal)
            return MPS_STOP;
        MPS_TRY(one_step(c));
        guard_threads(rs, c);
        MPS_TRY(output_if_due(rs, c, false));
        if (c->t + eps >= rs->next_ckpt) {
            MPS_TRY(write_checkpoint(rs, c, "checkpoint.chk"));
            rs->next_ckpt += rs->ckpt_every;
        }
        if (now() - rs->last_flush > 2.0) {
            MPS_TRY(mps_probes_flush(c));
            rs->last_flush = now();
        }
        progress(rs, c, false);
    }
    return MPS_OK;
}

static mps_status start(run_state *rs, mps_core *c, const mps_run_opts *o)
{
    MPS_TRY(select_output_fields(rs, c));
    schedule(rs, c);
    c->stage = MPS_STAGE_SETUP;
    MPS_TRY(run_stage(c, MPS_STAGE_SETUP));
    if (o->restart) {
        MPS_TRY(read_checkpoint(rs, c, o->restart));
        return MPS_OK;
    }
    return output_if_due(rs, c, true);
}

/* The thread guard, when the waits spin and the scene lets it adapt the count. */
static void start_guard(run_state *rs, mps_core *c)
{
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    bool adapt = mps_param_bool(mps_core_section(c, "simulation"), "adapt_threads") && mps_openmp_waits_spin();
    mps_thread_guard_start(&rs->guard, adapt, threads, now());
}

static mps_status finish(run_state *rs, mps_core *c, mps_status st)
{
    if (st == MPS_OK || st == MPS_STOP) {
        /* The end state is always recorded, whatever the sampling intervals. */
        if (st == MPS_OK && mps_probes_last_time(c) < c->t)
            st = mps_probes_sample(c);
        if (st == MPS_OK)
            st = output_if_due(rs, c, !rs->snap || rs->snap_times[rs->snap - 1] < c->t);
        if (st == MPS_OK || st == MPS_STOP) {
            mps_status cs = write_checkpoint(rs, c, "checkpoint.chk");
            st = cs != MPS_OK ? cs : st;
        }
        if (st == MPS_OK)
            st = run_stage(c, MPS_STAGE_FINALIZE);
    } else if (st == MPS_ERR_NUMERIC) {
        save_failure(rs, c);
    }
    mps_err keep = c->err;
    mps_probes_flush(c);
    write_summary(rs, c, st);
    c->err = keep;
    progress(rs, c, true);
    return st;
}

mps_status mps_run(const mps_run_opts *o, mps_err *e)
{
    mps_core *c = NULL;
    if (mps_core_new(&c) != MPS_OK)
        return mps_err_set(e, MPS_ERR_INTERNAL, "out of memory");
    run_state rs = {.c = c, .wall0 = now(), .tty = isatty(2) != 0};
    rs.last_progress = rs.wall0;
    rs.last_flush = rs.wall0;
    rs.base = scene_base(o->ini);
    c->runner = &rs;
    mps_status st = mps_setup(c, o);
    if (st == MPS_OK && o->check_only) {
        mps_print_resolved(c, stdout);
    } else if (st == MPS_OK) {
        size_t n = mps_particles_count(c->P);
        rs.backup = mps_alloc((4 * n + 1) * sizeof(mps_real));
        st = rs.backup ? prepare_outdir(c, o, &rs) : MPS_ERR_INTERNAL;
        struct sigaction sa = {.sa_handler = on_signal};
        sigaction(SIGINT, &sa, NULL);
        sigaction(SIGTERM, &sa, NULL);
        if (st == MPS_OK)
            start_guard(&rs, c); /* before start: summary.json reports the count of a run that stops there */
        if (st == MPS_OK)
            st = start(&rs, c, o);
        if (st == MPS_OK)
            st = loop(&rs, c);
        if (c->outdir)
            st = finish(&rs, c, st);
    }
    if (st != MPS_OK && st != MPS_STOP)
        mps_err_set(e, st, "%s", c->err.status != MPS_OK ? c->err.msg : mps_status_name(st));
    if (st == MPS_STOP)
        mps_err_set(e, st, "stopped by signal %d at t = %g s (step %ld); checkpoint written to %s/checkpoint.chk",
                    (int)stop_signal, c->t, c->step, c->outdir);
    mps_free(rs.backup);
    mps_free(rs.snap_times);
    mps_free(rs.out_fields);
    mps_free(rs.base);
    mps_core_free(&c);
    return st;
}
