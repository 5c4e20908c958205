/* Scene builder: [body.NAME] primitives -> particles; [group.NAME] -> index sets.
 * Every primitive samples a square lattice of spacing d (the body's spacing or
 * [simulation] spacing) with particle centres at half-spacing offsets, so that a
 * fluid rectangle and a tank built from the same origin share one lattice. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core_internal.h"

typedef struct body_ctx {
    mps_core *c;
    int b;
    const mps_section *s;
    mps_role role;
    mps_real d, mass;
    mps_real v[2];
    size_t count;
} body_ctx;

static mps_status add(body_ctx *bc, mps_role role, mps_real x, mps_real y)
{
    mps_real p[2] = {x, y};
    bc->count++;
    return mps_particles_add(bc->c->P, role, bc->b, p, bc->v, bc->d, bc->mass, &bc->c->err);
}

static long cells(mps_real len, mps_real d) { return lround(len / d); }

static mps_status need_positive(body_ctx *bc, const char *key, mps_real v)
{
    if (v > 0)
        return MPS_OK;
    return mps_section_error(&bc->c->err, MPS_ERR_INPUT, bc->s, key,
                             "must be > 0 for shape = %s (got %g)", mps_param_str(bc->s, "shape"), v);
}

/* rectangle's cutout box (xmin ymin xmax ymax), or an empty box when not given. */
static mps_status read_cutout(body_ctx *bc, mps_real cut[4])
{
    cut[0] = cut[1] = 1;
    cut[2] = cut[3] = 0;
    if (!mps_param_given(bc->s, "cutout"))
        return MPS_OK;
    if (mps_param_vec(bc->s, "cutout", cut, 4) != 4 || cut[2] <= cut[0] || cut[3] <= cut[1])
        return mps_section_error(&bc->c->err, MPS_ERR_INPUT, bc->s, "cutout",
                                 "must be four numbers xmin ymin xmax ymax with xmax > xmin and ymax > ymin");
    return MPS_OK;
}

static mps_status build_rectangle(body_ctx *bc)
{
    mps_real o[2], sz[2];
    mps_param_vec(bc->s, "origin", o, 2);
    mps_param_vec(bc->s, "size", sz, 2);
    MPS_TRY(need_positive(bc, "size", fmin(sz[0], sz[1])));
    mps_real cut[4];
    MPS_TRY(read_cutout(bc, cut));
    long nx = cells(sz[0], bc->d), ny = cells(sz[1], bc->d);
    mps_role r = bc->role == MPS_ROLE_WALL ? MPS_ROLE_WALL : bc->role;
    for (long j = 0; j < ny; j++)
        for (long i = 0; i < nx; i++) {
            mps_real x = o[0] + (i + 0.5) * bc->d, y = o[1] + (j + 0.5) * bc->d;
            if (x > cut[0] && x < cut[2] && y > cut[1] && y < cut[3])
                continue; /* left to the body that fills the cutout (e.g. a finer fluid block) */
            MPS_TRY(add(bc, r, x, y));
        }
    return MPS_OK;
}

/* Layer index of lattice cell i against an inner range [0, n): -1 inside. */
static long layer_of(long i, long n) { return i < 0 ? -i - 1 : (i >= n ? i - n : -1); }

static mps_status build_tank(body_ctx *bc)
{
    mps_real o[2], sz[2];
    mps_param_vec(bc->s, "origin", o, 2);
    mps_param_vec(bc->s, "size", sz, 2);
    MPS_TRY(need_positive(bc, "size", fmin(sz[0], sz[1])));
    if (bc->role != MPS_ROLE_WALL)
        return mps_section_error(&bc->c->err, MPS_ERR_INPUT, bc->s, "shape", "shape = tank needs role = wall");
    long nw = mps_param_int(bc->s, "wall_layers"), nd = mps_param_int(bc->s, "dummy_layers"), L = nw + nd;
    long nx = cells(sz[0], bc->d), ny = cells(sz[1], bc->d);
    for (long j = -L; j < ny; j++) /* open top: walls rise to the inner height */
        for (long i = -L; i < nx + L; i++) {
            long lx = layer_of(i, nx), ly = j < 0 ? -j - 1 : -1;
            long layer = lx > ly ? lx : ly;
            if (layer < 0)
                continue;
            MPS_TRY(add(bc, layer < nw ? MPS_ROLE_WALL : MPS_ROLE_DUMMY, o[0] + (i + 0.5) * bc->d,
                        o[1] + (j + 0.5) * bc->d));
        }
    return MPS_OK;
}

/* Lattice of a rotated rectangle: along-axis a in [0, len), across n in [0, thick). */
static mps_status plate_points(body_ctx *bc, const mps_real start[2], mps_real len, mps_real thick, mps_real ang_deg,
                               int mirror_side)
{
    mps_real th = ang_deg * M_PI / 180.0, ca = cos(th), sa = sin(th);
    long na = cells(len, bc->d), nn = cells(thick, bc->d);
    if (nn < 1)
        nn = 1;
    for (long j = 0; j < nn; j++)
        for (long i = 0; i < na; i++) {
            mps_real a = (i + 0.5) * bc->d, n = (j + 0.5) * bc->d;
            mps_real x = start[0] + a * ca - n * sa, y = start[1] + a * sa + n * ca;
            /* Wedge halves meet at the keel's vertical plane: keep each half on its side. A point
               of the right half that falls less than d/2 beyond the plane has its mirror image
               (the left half's point) as close on the other side: neither is kept, and the seam
               would be open there (at delta/d = 4 the inner corner lost a whole particle row and
               the keel acted as a hinge, docs/validation-wedge.md "Time step of the impact"). One particle
               on the plane takes the pair's place, made by the right half only. */
            if (mirror_side > 0 && x <= start[0]) {
                if (x <= start[0] - 0.5 * bc->d)
                    continue;
                x = start[0];
            }
            if (mirror_side < 0) {
                x = 2.0 * start[0] - x;
                /* the plane belongs to the right half; the margin drops a left point that
                   rounding put a hair on this side of a right point kept just beyond it */
                if (x >= start[0] - 1e-12 * bc->d)
                    continue;
            }
            MPS_TRY(add(bc, bc->role, x, y));
        }
    return MPS_OK;
}

static mps_status build_plate(body_ctx *bc)
{
    mps_real st[2];
    mps_param_vec(bc->s, "start", st, 2);
    MPS_TRY(need_positive(bc, "length", mps_param_real(bc->s, "length")));
    MPS_TRY(need_positive(bc, "thickness", mps_param_real(bc->s, "thickness")));
    return plate_points(bc, st, mps_param_real(bc->s, "length"), mps_param_real(bc->s, "thickness"),
                        mps_param_real(bc->s, "angle"), 0);
}

static mps_status build_wedge(body_ctx *bc)
{
    mps_real k[2];
    mps_param_vec(bc->s, "keel", k, 2);
    mps_real beta = mps_param_real(bc->s, "deadrise"), hw = mps_param_real(bc->s, "half_width");
    MPS_TRY(need_positive(bc, "half_width", hw));
    MPS_TRY(need_positive(bc, "thickness", mps_param_real(bc->s, "thickness")));
    mps_real len = hw / cos(beta * M_PI / 180.0), t = mps_param_real(bc->s, "thickness");
    MPS_TRY(plate_points(bc, k, len, t, beta, +1));
    return plate_points(bc, k, len, t, beta, -1);
}

static mps_status build_polyline(body_ctx *bc)
{
    mps_real pts[512];
    int np = mps_param_vec(bc->s, "points", pts, 512);
    if (np < 4 || np % 2)
        return mps_section_error(&bc->c->err, MPS_ERR_INPUT, bc->s, "points",
                                 "needs an even number (>= 4) of coordinates x0 y0 x1 y1 ... (got %d)", np);
    long nw = mps_param_int(bc->s, "wall_layers"), nd = mps_param_int(bc->s, "dummy_layers");
    for (int s = 0; s + 3 < np; s += 2) {
        mps_real dx = pts[s + 2] - pts[s], dy = pts[s + 3] - pts[s + 1], len = hypot(dx, dy);
        if (len <= 0)
            continue;
        mps_real tx = dx / len, ty = dy / len, rx = ty, ry = -tx; /* right-hand normal */
        long na = cells(len, bc->d);
        for (long k = 0; k < nw + nd; k++)
            for (long i = 0; i < na; i++) {
                mps_real a = (i + 0.5) * bc->d, n = (k + 0.5) * bc->d;
                MPS_TRY(add(bc, k < nw ? MPS_ROLE_WALL : MPS_ROLE_DUMMY, pts[s] + a * tx + n * rx,
                            pts[s + 1] + a * ty + n * ry));
            }
    }
    return MPS_OK;
}

static char *resolve_path(const char *dir, const char *file)
{
    if (file[0] == '/' || !dir)
        return mps_strdup(file);
    size_t n = strlen(dir) + strlen(file) + 2;
    char *p = mps_alloc(n);
    if (p)
        snprintf(p, n, "%s/%s", dir, file);
    return p;
}

static mps_status build_csv(body_ctx *bc)
{
    const char *file = mps_param_str(bc->s, "file");
    if (!file || !*file)
        return mps_section_error(&bc->c->err, MPS_ERR_INPUT, bc->s, "file", "shape = csv needs a file");
    char *path = resolve_path(bc->c->ini_dir, file);
    FILE *f = path ? fopen(path, "r") : NULL;
    if (!f) {
        mps_status st = mps_section_error(&bc->c->err, MPS_ERR_INPUT, bc->s, "file", "cannot open '%s': %s",
                                          path ? path : file, strerror(errno));
        mps_free(path);
        return st;
    }
    char line[512];
    int lineno = 0;
    mps_status st = MPS_OK;
    while (st == MPS_OK && fgets(line, sizeof line, f)) {
        lineno++;
        if (lineno == 1 || line[0] == '#' || line[0] == '\n')
            continue; /* header x,y[,vx,vy] */
        double x, y, vx = bc->v[0], vy = bc->v[1];
        int k = sscanf(line, "%lf , %lf , %lf , %lf", &x, &y, &vx, &vy);
        if (k != 2 && k != 4) {
            st = mps_err_set(&bc->c->err, MPS_ERR_INPUT, "%s:%d: expected x,y or x,y,vx,vy (file of [%s] file)", path,
                             lineno, mps_section_name(bc->s));
            break;
        }
        mps_real keep[2] = {bc->v[0], bc->v[1]};
        bc->v[0] = vx;
        bc->v[1] = vy;
        st = add(bc, bc->role, x, y);
        bc->v[0] = keep[0];
        bc->v[1] = keep[1];
    }
    fclose(f);
    mps_free(path);
    return st;
}

static mps_status build_body(mps_core *c, int b)
{
    mps_body_info *bi = &c->bodies[b];
    body_ctx bc = {.c = c, .b = b, .s = bi->sec, .role = bi->role, .d = bi->spacing};
    bc.mass = mps_param_real(bi->sec, "rho") * bc.d * bc.d;
    mps_param_vec(bi->sec, "velocity", bc.v, 2);
    static mps_status (*const shapes[])(body_ctx *) = {build_rectangle, build_tank, build_plate,
                                                        build_wedge, build_polyline, build_csv};
    if (mps_param_given(bi->sec, "cutout") && strcmp(mps_param_str(bi->sec, "shape"), "rectangle") != 0)
        return mps_section_error(&c->err, MPS_ERR_INPUT, bi->sec, "cutout", "is only allowed with shape = rectangle");
    MPS_TRY(shapes[mps_param_choice(bi->sec, "shape")](&bc));
    if (bc.count == 0)
        return mps_section_error(&c->err, MPS_ERR_INPUT, bi->sec, "shape",
                                 "the body has no particles (is it smaller than the spacing %g m?)", bc.d);
    return MPS_OK;
}

static mps_status build_group(mps_core *c, const mps_section *s)
{
    const char *bname = mps_param_str(s, "body");
    int b = mps_core_body_find(c, bname);
    if (b < 0)
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "body", "no body named '%s'", bname);
    if (c->bodies[b].role == MPS_ROLE_FLUID)
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "body",
                                 "groups select wall or solid particles; '%s' is a fluid body", bname);
    mps_real r[4];
    mps_param_vec(s, "region", r, 4);
    mps_real turn = mps_param_real(s, "angle") * M_PI / 180.0, ca = cos(turn), sa = sin(turn);
    mps_pview v = mps_particles_view(c->P);
    mps_group_info g = {.name = mps_strdup(mps_section_name(s) + strlen("group."))};
    g.idx = mps_alloc((v.n ? v.n : 1) * sizeof(mps_index));
    if (!g.name || !g.idx)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    for (size_t i = 0; i < v.n; i++) {
        mps_real x = v.pos[2 * i] * ca + v.pos[2 * i + 1] * sa;
        mps_real y = -v.pos[2 * i] * sa + v.pos[2 * i + 1] * ca;
        if (v.body[i] == b && x >= r[0] && x <= r[2] && y >= r[1] && y <= r[3])
            g.idx[g.n++] = (mps_index)i;
    }
    mps_group_info *a = mps_realloc(c->groups, (size_t)(c->ngroups + 1) * sizeof *a);
    if (!a)
        return mps_err_set(&c->err, MPS_ERR_INTERNAL, "out of memory");
    c->groups = a;
    c->groups[c->ngroups++] = g;
    if (g.n == 0)
        return mps_section_error(&c->err, MPS_ERR_INPUT, s, "region",
                                 "selects no particle of body '%s' (region %g %g %g %g, in axes turned by angle = %g deg)",
                                 bname, r[0], r[1], r[2], r[3], mps_param_real(s, "angle"));
    return MPS_OK;
}

mps_status mps_scene_build(mps_core *c)
{
    MPS_TRY(mps_particles_create(&c->P, &c->err));
    for (int b = 0; b < c->nbodies; b++)
        MPS_TRY(build_body(c, b));
    MPS_TRY(mps_particles_finalize(c->P, &c->err));
    const mps_section *gs[256];
    size_t ng = mps_core_sections(c, "group.", gs, 256);
    for (size_t i = 0; i < ng && i < 256; i++)
        MPS_TRY(build_group(c, gs[i]));
    return MPS_OK;
}

/* Two particles of different bodies closer than half their mean diameter
 * overlap: the bodies were placed into each other (bad input, exit 2). */
mps_status mps_scene_check_overlap(mps_core *c)
{
    mps_pview v = mps_particles_view(c->P);
    const mps_nlist *nl = &c->nl;
    for (size_t i = 0; i < v.n; i++)
        for (mps_index k = nl->start[i]; k < nl->start[i + 1]; k++) {
            mps_index j = nl->idx[k];
            if ((size_t)j <= i || v.body[j] == v.body[i])
                continue;
            mps_real dx = v.pos[2 * j] - v.pos[2 * i], dy = v.pos[2 * j + 1] - v.pos[2 * i + 1];
            mps_real lim = 0.25 * (v.diam[i] + v.diam[j]);
            if (dx * dx + dy * dy < lim * lim)
                return mps_section_error(&c->err, MPS_ERR_INPUT, c->bodies[v.body[i]].sec, NULL,
                                         "body '%s' overlaps body '%s' at (%.4g, %.4g) m: particles %.3g m apart "
                                         "(less than half a diameter); move one of them",
                                         c->bodies[v.body[i]].name, c->bodies[v.body[j]].name, v.pos[2 * i],
                                         v.pos[2 * i + 1], sqrt(dx * dx + dy * dy));
        }
    return MPS_OK;
}

void mps_scene_default_domain(mps_core *c)
{
    mps_pview v = mps_particles_view(c->P);
    mps_real lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i < v.n; i++)
        for (int d = 0; d < 2; d++) {
            lo[d] = fmin(lo[d], v.pos[2 * i + d]);
            hi[d] = fmax(hi[d], v.pos[2 * i + d]);
        }
    for (int d = 0; d < 2; d++) {
        mps_real grow = 0.5 * fmax(hi[0] - lo[0], hi[1] - lo[1]) + 10.0 * c->d0;
        c->dom_lo[d] = lo[d] - grow;
        c->dom_hi[d] = hi[d] + grow;
    }
}
