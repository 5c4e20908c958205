/* Probes: named scalar time series written to probes.csv (header t,NAME,...).
 * Rows are kept in memory and the file is rewritten atomically, so a reader
 * never sees a torn file and an interrupted run keeps every row it had. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core_internal.h"
#include "io.h"
#include "mpsfsi/fluid.h"
#include "mpsfsi/kernels.h"
#include "mpsfsi/solid.h"

enum { P_PRESSURE, P_POINT, P_FORCE, P_FRONT, P_FIELD };
enum { Q_DISP_X, Q_DISP_Y, Q_VEL_X, Q_VEL_Y, Q_X, Q_Y };

typedef struct probe {
    const mps_section *s;
    const char *name;
    int type, quantity, component, body, min_nb;
    bool from_all;
    mps_real at[2], dir[2], radius, scale;
    const char *field;
    mps_index track;  /* point probe: store index (non-fluid) or -1 */
    int32_t track_id; /* point probe on fluid: persistent id */
    mps_real x0[2];   /* point probe: initial position */
} probe;

struct mps_probes {
    probe *p;
    size_t n;
    double *rows; /* nrows x (n + 1) */
    size_t nrows, cap;
};

static mps_status probe_error(mps_core *c, const probe *p, const char *key, const char *msg)
{
    return mps_section_error(&c->err, MPS_ERR_INPUT, p->s, key, "%s", msg);
}

static bool inside_domain(const mps_core *c, const mps_real x[2])
{
    return x[0] >= c->dom_lo[0] && x[0] <= c->dom_hi[0] && x[1] >= c->dom_lo[1] && x[1] <= c->dom_hi[1];
}

static mps_index nearest(mps_core *c, const mps_real at[2], int body, bool nonfluid_only)
{
    mps_pview v = mps_particles_view(c->P);
    mps_index best = -1;
    mps_real bd = INFINITY;
    for (size_t i = 0; i < v.n; i++) {
        if (body >= 0 ? v.body[i] != body : (nonfluid_only && v.role[i] == MPS_ROLE_FLUID))
            continue;
        if (v.role[i] == MPS_ROLE_DUMMY)
            continue;
        mps_real d = hypot(v.pos[2 * i] - at[0], v.pos[2 * i + 1] - at[1]);
        if (d < bd) {
            bd = d;
            best = (mps_index)i;
        }
    }
    return best;
}

static mps_status setup_probe(mps_core *c, probe *p)
{
    const mps_section *s = p->s;
    p->type = mps_param_choice(s, "type");
    mps_param_vec(s, "at", p->at, 2);
    mps_param_vec(s, "direction", p->dir, 2);
    p->quantity = mps_param_choice(s, "quantity");
    p->component = mps_param_choice(s, "component");
    p->field = mps_param_str(s, "field");
    p->radius = mps_param_real(s, "radius") > 0 ? mps_param_real(s, "radius") : 2.1 * c->d0;
    p->from_all = mps_param_choice(s, "from") == 1;
    p->scale = mps_param_real(s, "scale");
    p->min_nb = (int)mps_param_int(s, "min_neighbours");
    const char *bname = mps_param_str(s, "body");
    p->body = bname && *bname ? mps_core_body_find(c, bname) : -1;
    if (bname && *bname && p->body < 0)
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "body", "no body named '%s'", bname);
    bool needs_at = p->type == P_PRESSURE || p->type == P_POINT || p->type == P_FIELD;
    if (needs_at && !inside_domain(c, p->at))
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "at",
                                 "(%g, %g) lies outside the domain [%g, %g] x [%g, %g] m", p->at[0], p->at[1],
                                 c->dom_lo[0], c->dom_hi[0], c->dom_lo[1], c->dom_hi[1]);
    if ((p->type == P_FORCE || p->type == P_FRONT) && p->body < 0)
        return probe_error(c, p, "body", "this probe type needs a body");
    if (p->type == P_FRONT && mps_core_body_role(c, p->body) != MPS_ROLE_FLUID)
        return probe_error(c, p, "body", "a front probe needs a fluid body");
    if (p->type == P_POINT) {
        mps_index i = nearest(c, p->at, p->body, true);
        if (i < 0)
            return probe_error(c, p, "at", "no particle to track");
        mps_pview v = mps_particles_view(c->P);
        p->track = v.role[i] == MPS_ROLE_FLUID ? -1 : i;
        p->track_id = v.id[i];
        p->x0[0] = v.pos[2 * i];
        p->x0[1] = v.pos[2 * i + 1];
    }
    return MPS_OK;
}

mps_status mps_probes_create(mps_core *c)
{
    const mps_section *ss[512];
    size_t n = mps_core_sections(c, "probe.", ss, 512);
    if (n > 512)
        return mps_err_set(&c->err, MPS_ERR_INPUT, "%s: more than 512 probes", mps_cfg_file(c->cfg));
    c->probes = mps_alloc(sizeof *c->probes);
    if (!c->probes || !(c->probes->p = mps_alloc((n ? n : 1) * sizeof(probe))))
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    c->probes->n = n;
    for (size_t k = 0; k < n; k++) {
        probe *p = &c->probes->p[k];
        p->s = ss[k];
        p->name = mps_section_name(ss[k]) + strlen("probe.");
        MPS_TRY(setup_probe(c, p));
    }
    return MPS_OK;
}

double mps_probes_last_time(const mps_core *c)
{
    const mps_probes *ps = c->probes;
    return ps && ps->nrows ? ps->rows[(ps->nrows - 1) * (ps->n + 1)] : -INFINITY;
}

/* Shepard interpolation with the normalised Wendland kernel. Dry points read 0
 * for pressure (atmospheric, gauge) and NaN for other fields. */
static mps_real interpolate(mps_core *c, const probe *p, const char *fname, bool zero_if_dry)
{
    mps_field f = mps_field_find(c->P, fname);
    const mps_real *val = f >= 0 ? mps_field_real(c->P, f) : NULL;
    if (!val)
        return NAN;
    int nc = mps_field_ncomp(c->P, f);
    mps_pview v = mps_particles_view(c->P);
    size_t end = p->from_all ? v.n : v.role_end[MPS_ROLE_FLUID];
    mps_real sw = 0.0, swf = 0.0;
    /* Squared distances first: most particles lie far outside the support, where w = 0 and
     * the sums do not change, so they skip the hypot. The margin 1e-9 covers the rounding
     * of dx^2 + dy^2 against hypot's: every skipped particle has hypot >= radius. */
    mps_real far2 = p->radius * p->radius * (1.0 + 1e-9);
    for (size_t i = 0; i < end; i++) {
        if (v.role[i] == MPS_ROLE_DUMMY)
            continue;
        mps_real dx = v.pos[2 * i] - p->at[0], dy = v.pos[2 * i + 1] - p->at[1];
        if (dx * dx + dy * dy > far2)
            continue;
        mps_real r = hypot(dx, dy);
        mps_real w = mps_kernel_w(MPS_KERNEL_WENDLAND, r, p->radius);
        sw += w;
        swf += w * val[(size_t)nc * i];
    }
    return sw > 0 ? swf / sw : (zero_if_dry ? 0.0 : NAN);
}

static mps_real point_value(mps_core *c, probe *p)
{
    mps_pview v = mps_particles_view(c->P);
    mps_index i = p->track;
    if (i < 0)
        for (size_t k = v.role_begin[MPS_ROLE_FLUID]; k < v.role_end[MPS_ROLE_FLUID]; k++)
            if (v.id[k] == p->track_id) {
                i = (mps_index)k;
                break;
            }
    if (i < 0)
        return NAN;
    switch (p->quantity) {
    case Q_DISP_X: return v.pos[2 * i] - p->x0[0];
    case Q_DISP_Y: return v.pos[2 * i + 1] - p->x0[1];
    case Q_VEL_X: return v.vel[2 * i];
    case Q_VEL_Y: return v.vel[2 * i + 1];
    case Q_X: return v.pos[2 * i];
    default: return v.pos[2 * i + 1];
    }
}

/* Force per unit width on a body: sum of m_i a_i over the named acceleration
 * field (default acc_fluid, the fluid load the coupling computes). */
static mps_real force_value(mps_core *c, const probe *p)
{
    const char *fname = mps_param_given(p->s, "field") ? p->field : MPS_FIELD_ACC_FLUID;
    mps_field f = mps_field_find(c->P, fname);
    const mps_real *a = f >= 0 ? mps_field_real(c->P, f) : NULL;
    if (!a || mps_field_ncomp(c->P, f) != 2)
        return NAN;
    mps_pview v = mps_particles_view(c->P);
    mps_real sum = 0.0;
    for (size_t i = 0; i < v.n; i++)
        if (v.body[i] == p->body)
            sum += v.mass[i] * a[2 * i + p->component];
    return sum;
}

/* Leading edge along 'direction' of a fluid body, ignoring isolated drops. */
static mps_real front_value(mps_core *c, const probe *p)
{
    mps_pview v = mps_particles_view(c->P);
    const mps_nlist *nl = &c->nl;
    mps_real dn = hypot(p->dir[0], p->dir[1]), best = -INFINITY;
    for (size_t i = v.role_begin[MPS_ROLE_FLUID]; i < v.role_end[MPS_ROLE_FLUID]; i++) {
        if (v.body[i] != p->body)
            continue;
        mps_real x = (v.pos[2 * i] * p->dir[0] + v.pos[2 * i + 1] * p->dir[1]) / dn;
        if (!(x > best))
            continue; /* cannot move the front: its neighbours need no count */
        int nb = 0;
        if (nl->start && nl->n == v.n)
            for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++)
                nb += v.body[nl->idx[k]] == p->body;
        if (nb < p->min_nb)
            continue;
        best = x;
    }
    return best;
}

static mps_real probe_value(mps_core *c, probe *p)
{
    switch (p->type) {
    case P_PRESSURE: return interpolate(c, p, MPS_FIELD_PRESSURE, true);
    case P_POINT: return point_value(c, p);
    case P_FORCE: return force_value(c, p);
    case P_FRONT: return front_value(c, p);
    default: return interpolate(c, p, p->field, false);
    }
}

mps_status mps_probes_sample(mps_core *c)
{
    mps_probes *ps = c->probes;
    if (!ps || ps->n == 0)
        return MPS_OK;
    size_t w = ps->n + 1;
    if (ps->nrows == ps->cap) {
        size_t nc = ps->cap ? 2 * ps->cap : 256;
        double *r = mps_realloc(ps->rows, nc * w * sizeof(double));
        if (!r)
            return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory for probe rows");
        ps->rows = r;
        ps->cap = nc;
    }
    double *row = ps->rows + ps->nrows * w;
    row[0] = c->t;
    for (size_t k = 0; k < ps->n; k++)
        row[k + 1] = probe_value(c, &ps->p[k]) * ps->p[k].scale;
    ps->nrows++;
    return MPS_OK;
}

mps_status mps_probes_flush(mps_core *c)
{
    mps_probes *ps = c->probes;
    if (!ps || ps->n == 0)
        return MPS_OK;
    char path[4096];
    snprintf(path, sizeof path, "%s/probes.csv", c->outdir);
    mps_afile a;
    MPS_TRY(mps_afile_open(&a, path, &c->err));
    fputs("t", a.f);
    for (size_t k = 0; k < ps->n; k++)
        fprintf(a.f, ",%s", ps->p[k].name);
    fputc('\n', a.f);
    size_t w = ps->n + 1;
    for (size_t r = 0; r < ps->nrows; r++) {
        for (size_t k = 0; k < w; k++)
            fprintf(a.f, k ? ",%.10g" : "%.10g", ps->rows[r * w + k]);
        fputc('\n', a.f);
    }
    return mps_afile_commit(&a, &c->err);
}

mps_status mps_probes_save(mps_core *c, mps_blob *b)
{
    mps_probes *ps = c->probes;
    uint64_t n = ps ? ps->nrows : 0;
    MPS_TRY(mps_blob_put(b, "probes.nrows", &n, sizeof n));
    if (n)
        MPS_TRY(mps_blob_put(b, "probes.rows", ps->rows, n * (ps->n + 1) * sizeof(double)));
    for (size_t k = 0; ps && k < ps->n; k++) {
        char tag[300];
        snprintf(tag, sizeof tag, "probe.%s.x0", ps->p[k].name);
        MPS_TRY(mps_blob_put(b, tag, ps->p[k].x0, sizeof ps->p[k].x0));
    }
    return MPS_OK;
}

mps_status mps_probes_load(mps_core *c, mps_blob *b)
{
    mps_probes *ps = c->probes;
    uint64_t n = 0;
    MPS_TRY(mps_blob_get(b, "probes.nrows", &n, sizeof n));
    if (!ps || ps->n == 0)
        return MPS_OK;
    size_t w = ps->n + 1;
    double *r = mps_realloc(ps->rows, (n ? n : 1) * w * sizeof(double));
    if (!r)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    ps->rows = r;
    ps->cap = n ? n : 1;
    ps->nrows = n;
    if (n)
        MPS_TRY(mps_blob_get(b, "probes.rows", ps->rows, n * w * sizeof(double)));
    for (size_t k = 0; k < ps->n; k++) {
        char tag[300];
        snprintf(tag, sizeof tag, "probe.%s.x0", ps->p[k].name);
        MPS_TRY(mps_blob_get(b, tag, ps->p[k].x0, sizeof ps->p[k].x0));
    }
    return MPS_OK;
}

void mps_probes_free(mps_core *c)
{
    if (!c->probes)
        return;
    mps_free(c->probes->p);
    mps_free(c->probes->rows);
    mps_free(c->probes);
    c->probes = NULL;
}
