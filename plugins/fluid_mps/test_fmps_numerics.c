/* Unit test of the fluid.mps numerics without the run loop.
 *  1. PPE Laplacian (standard, HL; both kernels) is exact for p = x^2 + y^2 on a lattice.
 *  2. Standard gradient is exact for linear p on a full lattice; GC also at a
 *     particle with neighbours on one side only (the standard one is not).
 *  2b. The one-pass pair sums agree with per-pair kernels.h sums (see test_pair_sums).
 *  3. PPE: CHOLMOD and PCG give the same solution, and the discrete solution of
 *     -lap p = f converges to the manufactured one as d0 shrinks.
 *  4. A small hydrostatic tank, stepped with the plugin's own operators, gives
 *     p = rho g (H - y) at the bottom.
 *  5. Free surface (fs_aux = scan) in a tank on the lattice with one vacancy inside the
 *     water: exactly the top row is Dirichlet, corner particles against the side walls
 *     included, the vacancy's neighbours (n/n0 = 0.81) are not.
 *  5b. Free surface next to a structure (fs_structure): on particle sets taken from the wedge
 *     and SG scenes the sector test keeps a second-row particle under the wedge's keel as an
 *     unknown and a spray particle on the SG face Dirichlet, as the count test flags both; on a
 *     lattice tank with a plate over the water it never adds a flag and keeps the surface beside
 *     the plate Dirichlet.
 *  6. Collision model: a head-on pair closer than collision_distance d leaves with
 *     restitution times its approach speed and its momentum unchanged; a particle hitting
 *     a wall particle rebounds with restitution times its speed; separating pairs and
 *     pairs beyond the collision distance are untouched.
 *  7. Multi-resolution (docs/theory-multiresolution.md): with fine (d/2) particles below
 *     coarse ones, the PPE pair coefficients of every multires mode are symmetric to the bit
 *     (CHOLMOD and CG need a symmetric matrix); with multires = common a row of fine
 *     particles inside their own lattice, seen with the coarse support, has n = n0 and
 *     lap(r^2) = 4 (its lattice constants, MR-3). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fmps.h"
#include "test_check.h"


typedef struct cloud {
    size_t n, cap;
    mps_real *pos, *vel, *acc, *diam, *mass;
    int32_t *role;
    mps_nlist nl;
} cloud;

static void cloud_add(cloud *c, mps_real x, mps_real y, mps_real d, int role)
{
    if (c->n == c->cap) {
        c->cap = c->cap ? 2 * c->cap : 256;
        c->pos = realloc(c->pos, 2 * c->cap * sizeof(mps_real));
        c->vel = realloc(c->vel, 2 * c->cap * sizeof(mps_real));
        c->acc = realloc(c->acc, 2 * c->cap * sizeof(mps_real));
        c->diam = realloc(c->diam, c->cap * sizeof(mps_real));
        c->mass = realloc(c->mass, c->cap * sizeof(mps_real));
        c->role = realloc(c->role, c->cap * sizeof(int32_t));
    }
    size_t i = c->n++;
    c->pos[2 * i] = x;
    c->pos[2 * i + 1] = y;
    c->vel[2 * i] = c->vel[2 * i + 1] = c->acc[2 * i] = c->acc[2 * i + 1] = 0.0;
    c->diam[i] = d;
    c->mass[i] = 1000.0 * d * d;
    c->role[i] = role;
}

static void cloud_free(cloud *c)
{
    free(c->pos);
    free(c->vel);
    free(c->acc);
    free(c->diam);
    free(c->mass);
    free(c->role);
    mps_nlist_free(&c->nl);
}

static fmps_view cloud_view(cloud *c, const fmps_opts *o)
{
    mps_err e = {0};
    mps_real dmax = 0;
    for (size_t i = 0; i < c->n; i++)
        dmax = fmax(dmax, c->diam[i]);
    mps_nlist_build(&c->nl, c->pos, c->n, NULL, o->re_ratio * dmax, &e);
    return (fmps_view){.n = c->n, .pos = c->pos, .vel = c->vel, .acc = c->acc, .diam = c->diam,
                       .mass = c->mass, .role = c->role, .nl = &c->nl};
}

static fmps_opts base_opts(mps_kernel k, int lap, int grad)
{
    fmps_opts o = {.kernel = k, .re_ratio = 3.1, .laplacian = lap, .gradient = grad, .source = FMPS_SOURCE_HS,
                   .rho = 1000.0, .beta_fs = 0.97, .fs_count_ratio = 0.85, .pcg_tol = 1e-12,
                   .pcg_maxiter = 20000, .alpha_ds = 0.9, .nu = 1e-6, .source_relax = 1.0};
    mps_err e = {0};
    if (fmps_opts_lattice(&o, &e) != MPS_OK)
        printf("lattice: %s\n", e.msg);
    return o;
}

/* The enhanced schemes at the plugin's default support re = 2.4 d. */
static fmps_opts plugin_support_opts(void)
{
    fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, FMPS_LAP_HL, FMPS_GRAD_GC);
    o.re_ratio = 2.4;
    mps_err e = {0};
    if (fmps_opts_lattice(&o, &e) != MPS_OK)
        printf("lattice: %s\n", e.msg);
    return o;
}

/* Square lattice of m x m particles of spacing d, index of the centre one in *centre. */
static void lattice(cloud *c, int m, mps_real d, size_t *centre)
{
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++) {
            if (a == m / 2 && b == m / 2)
                *centre = c->n;
            cloud_add(c, a * d, b * d, d, MPS_ROLE_FLUID);
        }
}

static void test_laplacian(void)
{
    for (int k = 0; k < 2; k++)
        for (int lap = 0; lap < 2; lap++) {
            fmps_opts o = base_opts(k ? MPS_KERNEL_MPS : MPS_KERNEL_WENDLAND, lap, 0);
            cloud c = {0};
            size_t ic = 0;
            mps_real d = 0.01;
            lattice(&c, 11, d, &ic);
            fmps_view v = cloud_view(&c, &o);
            /* lap(x^2 + y^2) = 4 (2 D); sum a_ij (p_j - p_i) on the lattice */
            double s = 0;
            for (mps_index q = v.nl->start[ic]; q < v.nl->start[ic + 1]; q++) {
                size_t j = (size_t)v.nl->idx[q];
                mps_real dx = c.pos[2 * j] - c.pos[2 * ic], dy = c.pos[2 * j + 1] - c.pos[2 * ic + 1];
                mps_real r = sqrt(dx * dx + dy * dy), re = o.re_ratio * d;
                if (r < re)
                    s += o.lap_k1 / (d * d) * fmps_lap_weight(&o, r, re) * (dx * dx + dy * dy);
            }
            /* exact up to round-off: the constant is fixed on this very lattice */
            CHECK(fabs(s - 4.0) < 1e-9, "kernel %d laplacian %d: lap(r^2) = %.12g, want 4", k, lap, s);
            CHECK(fabs(o.n0 - mps_kernel_n0(o.kernel, 3.1, 1.0)) < 1e-12 * o.n0, "n0 %g vs core %g", o.n0,
                  mps_kernel_n0(o.kernel, 3.1, 1.0));
            cloud_free(&c);
        }
}

static void test_gradient(void)
{
    const mps_real gx = 3.0, gy = -2.0, d = 0.01;
    for (int grad = 0; grad < 2; grad++) {
        fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, 0, grad);
        cloud c = {0};
        size_t ic = 0;
        lattice(&c, 11, d, &ic);
        fmps_view v = cloud_view(&c, &o);
        mps_real *p = calloc(c.n, sizeof *p);
        for (size_t i = 0; i < c.n; i++)
            p[i] = 100.0 + gx * c.pos[2 * i] + gy * c.pos[2 * i + 1];
        mps_real g[2];
        fmps_grad_p(&o, &v, p, ic, g);
        /* square-lattice symmetry makes both models exact for linear p (round-off only) */
        CHECK(fabs(g[0] - gx) < 1e-9 && fabs(g[1] - gy) < 1e-9, "grad %d interior: (%g, %g)", grad, g[0], g[1]);
        /* particle on the left edge, row in the middle: one-sided support */
        size_t ie = 5;
        fmps_grad_p(&o, &v, p, ie, g);
        if (grad == FMPS_GRAD_GC)
            CHECK(fabs(g[0] - gx) < 1e-9 && fabs(g[1] - gy) < 1e-9, "GC at the edge: (%g, %g)", g[0], g[1]);
        else /* the standard model halves there: it is known to be inconsistent at boundaries */
            CHECK(fabs(g[0] - gx) > 0.1 * fabs(gx), "standard gradient unexpectedly exact at the edge: %g", g[0]);
        free(p);
        cloud_free(&c);
    }
}

static void build_tank(cloud *c, mps_real d, int nw, int nh, int wall_h);

/* 2c. The single-resolution passes (SUM_UNI: one diameter, Wendland) give the bits of the general
 *    row loop: a jittered tank with moving solid particles (their pairs skip Dn/Dt) and a
 *    coincident pair, once as it is (SUM_UNI) and once with one far particle of another
 *    diameter appended (no pair changes, but the general loop runs): both plugin passes give
 *    identical sums and per-entry values for the tank's particles (memcmp). */
static void test_uniform_pass(void)
{
    fmps_opts oa = plugin_support_opts(), ob = oa;
    const mps_real d = 0.01;
    cloud a = {0}, b = {0};
    build_tank(&a, d, 20, 16, 20);
    unsigned seed = 777;
    for (size_t i = 0; i < a.n; i++) {
        if (a.role[i] != MPS_ROLE_FLUID)
            continue;
        for (int q = 0; q < 2; q++) {
            seed = seed * 1103515245u + 12345u;
            a.pos[2 * i + q] += 0.4 * d * ((double)(seed >> 8 & 0xffff) / 65535.0 - 0.5);
        }
        a.vel[2 * i] = sin(23.0 * a.pos[2 * i + 1]);
        a.vel[2 * i + 1] = cos(13.0 * a.pos[2 * i]);
        if (i % 37 == 5)
            a.role[i] = MPS_ROLE_SOLID;
    }
    a.pos[2 * 100] = a.pos[2 * 101];
    a.pos[2 * 100 + 1] = a.pos[2 * 101 + 1];
    for (size_t i = 0; i < a.n; i++)
        cloud_add(&b, a.pos[2 * i], a.pos[2 * i + 1], a.diam[i], a.role[i]);
    memcpy(b.vel, a.vel, 2 * a.n * sizeof(mps_real));
    cloud_add(&b, 5.0, 5.0, 0.5 * d, MPS_ROLE_FLUID); /* far from all: no pair */
    mps_err e = {0};
    CHECK(fmps_mr_prepare(&oa, a.diam, a.n, &e) == MPS_OK && fmps_mr_prepare(&ob, b.diam, b.n, &e) == MPS_OK,
          "uniform pass: %s", e.msg);
    CHECK(oa.one_diam && !ob.one_diam, "uniform pass: one_diam %d / %d, expected 1 / 0", oa.one_diam, ob.one_diam);
    fmps_view va = cloud_view(&a, &oa), vb = cloud_view(&b, &ob);
    size_t n = a.n, pairs = (size_t)va.nl->start[n];
    CHECK((size_t)vb.nl->start[n] == pairs && !memcmp(va.nl->idx, vb.nl->idx, pairs * sizeof(mps_index)),
          "uniform pass: the far particle changed the lists");
    enum { ND, CNT, DN, GW, COEF, LAP, NARR };
    size_t len[NARR] = {n, n, n, pairs, pairs, 2 * n};
    for (int pass = 0; pass < 2; pass++) {
        mps_real *out[2][NARR];
        for (int h = 0; h < 2; h++) {
            for (int q = 0; q < NARR; q++)
                out[h][q] = calloc(len[q] + 2, sizeof(mps_real)); /* + the far particle's */
            mps_real **x = out[h];
            fmps_sums sm = pass == 0 ? (fmps_sums){.nd = x[ND], .dndt = x[DN], .lapu = x[LAP]}
                                     : (fmps_sums){.nd = x[ND], .count = x[CNT], .dndt = x[DN], .coef = x[COEF],
                                                   .grad_w = x[GW]};
            fmps_pair_sums(h ? &ob : &oa, h ? &vb : &va, &sm);
        }
        bool same = true;
        for (int q = 0; q < NARR; q++) {
            same = same && !memcmp(out[0][q], out[1][q], len[q] * sizeof(mps_real));
            free(out[0][q]);
            free(out[1][q]);
        }
        CHECK(same, "uniform pass %s: not the bits of the general row loop", pass ? "r*" : "r^k");
    }
    cloud_free(&a);
    cloud_free(&b);
}

/* 2b. The one-pass pair sums (fmps_pair_sums) on a disordered tank with a patch of
 *    half-diameter particles (multi-resolution pairs) and one coincident pair:
 *    (a) the plugin's two passes (ECS state r^k: n, Dn/Dt, viscosity; PPE state r*: n,
 *        count, Dn/Dt, a_ij, gradient weights) give the same bits as the single-purpose
 *        functions, each pass having a loop of its own;
 *    (b) every sum equals the same sum formed here from the library's kernels.h (w, w')
 *        and fmps_lap_weight: the passes evaluate the Wendland kernel without a division,
 *        which may change each term by a few units of the last place (~1e-16 relative),
 *        so 1e-12 of the sum of |terms| is a bound with four orders of margin;
 *    (c) the GC gradient from the pass's weights equals the gradient formed per pair,
 *        to the same tolerance. */
static double rel_gap(double a, double b, double scale) { return fabs(a - b) / (scale > 0 ? scale : 1.0); }

static void pair_reference(const fmps_opts *o, const fmps_view *v, size_t i, double out[4], double scale[4])
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    for (int q = 0; q < 4; q++)
        out[q] = scale[q] = 0.0;
    if (v->role[i] == MPS_ROLE_DUMMY)
        return;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        double dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        double r = sqrt(dx * dx + dy * dy), dij = 0.5 * (v->diam[i] + v->diam[j]), re = o->re_ratio * dij;
        if (r >= re)
            continue;
        double w = mps_kernel_w(o->kernel, fmax(r, 1e-6 * re), re);
        out[0] += w;
        scale[0] += w;
        if (r >= 1e-6 * re) {
            double du = v->vel[2 * j] - v->vel[2 * i], dv = v->vel[2 * j + 1] - v->vel[2 * i + 1];
            double t = mps_kernel_dw(o->kernel, r, re) * (dx * du + dy * dv) / r;
            out[1] += t;
            scale[1] += fabs(t);
        }
        if (v->role[i] == MPS_ROLE_FLUID && fmps_carries_pressure(v->role[j])) {
            double a = o->lap_std_k1 / (dij * dij) * w * o->nu;
            out[2] += a * (v->vel[2 * j] - v->vel[2 * i]);
            scale[2] += fabs(a * (v->vel[2 * j] - v->vel[2 * i]));
            out[3] += a * (v->vel[2 * j + 1] - v->vel[2 * i + 1]);
            scale[3] += fabs(a * (v->vel[2 * j + 1] - v->vel[2 * i + 1]));
        }
    }
}

static void test_pair_sums(void)
{
    fmps_opts o = plugin_support_opts();
    const mps_real d = 0.01;
    cloud c = {0};
    build_tank(&c, d, 16, 12, 16);
    unsigned seed = 12345;
    for (size_t i = 0; i < c.n; i++) {
        if (c.role[i] != MPS_ROLE_FLUID)
            continue;
        for (int q = 0; q < 2; q++) { /* +-0.2 d jitter and a swirl of ~1 m/s */
            seed = seed * 1103515245u + 12345u;
            c.pos[2 * i + q] += 0.2 * d * ((double)(seed >> 8 & 0xffff) / 65535.0 - 0.5) * 2.0;
        }
        c.vel[2 * i] = sin(31.0 * c.pos[2 * i + 1]);
        c.vel[2 * i + 1] = cos(17.0 * c.pos[2 * i]);
    }
    for (int a = 0; a < 6; a++) /* half-diameter particles above the water: pairs with d_i != d_j */
        for (int b = 0; b < 4; b++)
            cloud_add(&c, 0.05 + 0.5 * d * a, 0.1225 + 0.5 * d * b, 0.5 * d, MPS_ROLE_FLUID);
    c.pos[2 * 40] = c.pos[2 * 41]; /* a coincident pair: the kernel's clamp */
    c.pos[2 * 40 + 1] = c.pos[2 * 41 + 1];
    fmps_view v = cloud_view(&c, &o);
    size_t n = c.n, pairs = (size_t)v.nl->start[n];
    mps_real *nd1 = calloc(n, sizeof(mps_real)), *cnt1 = calloc(n, sizeof(mps_real)), *dn1 = calloc(n, sizeof(mps_real));
    mps_real *nd2 = calloc(n, sizeof(mps_real)), *cnt2 = calloc(n, sizeof(mps_real)), *dn2 = calloc(n, sizeof(mps_real));
    mps_real *nd3 = calloc(n, sizeof(mps_real)), *dn3 = calloc(n, sizeof(mps_real));
    mps_real *lap1 = calloc(2 * n, sizeof(mps_real)), *lap3 = calloc(2 * n, sizeof(mps_real));
    mps_real *gw = calloc(pairs, sizeof(mps_real)), *gw1 = calloc(pairs, sizeof(mps_real));
    double *coef = calloc(pairs, sizeof(double)), *coef1 = calloc(pairs, sizeof(double));
    fmps_number_density(&o, &v, nd1, cnt1);
    fmps_dndt(&o, &v, dn1);
    fmps_pair_sums(&o, &v, &(fmps_sums){.lapu = lap1});
    fmps_pair_sums(&o, &v, &(fmps_sums){.coef = coef1});
    fmps_pair_sums(&o, &v, &(fmps_sums){.grad_w = gw1});
    fmps_pair_sums(&o, &v, &(fmps_sums){.nd = nd3, .dndt = dn3, .lapu = lap3});                             /* r^k */
    fmps_pair_sums(&o, &v, &(fmps_sums){.nd = nd2, .count = cnt2, .dndt = dn2, .coef = coef, .grad_w = gw}); /* r* */
    size_t nb = n * sizeof(mps_real);
    CHECK(!memcmp(nd1, nd2, nb) && !memcmp(nd1, nd3, nb) && !memcmp(cnt1, cnt2, nb), "pair passes: n or count differ");
    CHECK(!memcmp(dn1, dn2, nb) && !memcmp(dn1, dn3, nb), "pair passes: Dn/Dt differs");
    CHECK(!memcmp(lap1, lap3, 2 * nb), "pair passes: viscous term differs");
    CHECK(!memcmp(coef, coef1, pairs * sizeof(double)) && !memcmp(gw, gw1, pairs * sizeof(mps_real)),
          "pair passes: a_ij or gradient weights differ");
    double worst[6] = {0};
    for (size_t i = 0; i < n; i++) {
        double ref[4], sc[4];
        pair_reference(&o, &v, i, ref, sc);
        worst[0] = fmax(worst[0], rel_gap(nd1[i], ref[0], sc[0]));
        worst[1] = fmax(worst[1], rel_gap(dn1[i], ref[1], sc[1]));
        worst[2] = fmax(worst[2], fmax(rel_gap(lap1[2 * i], ref[2], sc[2]), rel_gap(lap1[2 * i + 1], ref[3], sc[3])));
        for (mps_index k = v.nl->start[i]; k < v.nl->start[i + 1]; k++) {
            size_t j = (size_t)v.nl->idx[k];
            double dx = c.pos[2 * j] - c.pos[2 * i], dy = c.pos[2 * j + 1] - c.pos[2 * i + 1], r = sqrt(dx * dx + dy * dy);
            double dij = 0.5 * (c.diam[i] + c.diam[j]), re = o.re_ratio * dij;
            bool pp = fmps_carries_pressure(c.role[i]) && fmps_carries_pressure(c.role[j]) && r < re;
            double a = pp ? o.lap_k1 / (dij * dij) * fmps_lap_weight(&o, fmax(r, 1e-3 * dij), re) : -1.0;
            /* per entry against the kernel's peak (h(0) = 20, w(0) = 1): near the edge of the
             * support 1 - q cancels, so a tiny term's own relative error is larger */
            worst[3] = fmax(worst[3], rel_gap(coef[k], a, pp ? 20.0 * o.lap_k1 / (dij * dij) : 1.0));
            bool gp = c.role[i] != MPS_ROLE_DUMMY && fmps_carries_pressure(c.role[j]) && r < re && r >= 1e-6 * re;
            double wg = gp ? mps_kernel_w(o.kernel, r, re) : 0.0;
            worst[4] = fmax(worst[4], rel_gap(gw[k], wg, 1.0));
        }
    }
    /* (c) the GC gradient of a linear-plus-quadratic pressure at every fluid particle */
    mps_real *p = calloc(n, sizeof(mps_real));
    for (size_t i = 0; i < n; i++)
        p[i] = 1000.0 * (0.3 - c.pos[2 * i + 1]) + 50.0 * c.pos[2 * i] * c.pos[2 * i];
    fmps_view vw = v;
    vw.grad_w = gw;
    for (size_t i = 0; i < n; i++) {
        if (c.role[i] != MPS_ROLE_FLUID)
            continue;
        mps_real g0[2], g1[2];
        fmps_grad_p(&o, &v, p, i, g0);
        fmps_grad_p(&o, &vw, p, i, g1);
        worst[5] = fmax(worst[5], fmax(rel_gap(g0[0], g1[0], 1e4), rel_gap(g0[1], g1[1], 1e4)));
    }
    printf("pair passes vs per-pair kernels.h sums: n %.2g, Dn/Dt %.2g, viscosity %.2g, a_ij %.2g, w %.2g, GC %.2g\n",
           worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);
    const char *what[6] = {"n", "Dn/Dt", "viscous term", "a_ij", "gradient weight", "GC gradient (of |grad p| ~ 1e4)"};
    for (int q = 0; q < 6; q++)
        CHECK(worst[q] < 1e-12, "pair passes: %s differs from the per-pair kernels.h sum by %.3g (relative)", what[q],
              worst[q]);
    free(p);
    free(nd1), free(cnt1), free(dn1), free(nd2), free(cnt2), free(dn2), free(nd3), free(dn3);
    free(lap1), free(lap3), free(gw), free(gw1), free(coef), free(coef1);
    cloud_free(&c);
}

/* -lap p = f on [0,1]^2, p = sin(pi x) sin(pi y); the band of particles outside is Dirichlet (n = 0). */
static double manufactured(fmps_opts *o, int m, int solver, mps_real *out_p, size_t *n_out)
{
    mps_real d = 1.0 / m;
    cloud c = {0};
    int band = 4;
    for (int a = -band; a <= m + band; a++)
        for (int b = -band; b <= m + band; b++)
            cloud_add(&c, a * d, b * d, d, MPS_ROLE_FLUID);
    fmps_view v = cloud_view(&c, o);
    mps_real *nd = calloc(c.n, sizeof *nd), *cnt = calloc(c.n, sizeof *cnt), *src = calloc(c.n, sizeof *src);
    mps_real *p = calloc(c.n, sizeof *p);
    int32_t *fs = calloc(c.n, sizeof *fs);
    mps_real dt = 1e-3;
    for (size_t i = 0; i < c.n; i++) {
        mps_real x = c.pos[2 * i], y = c.pos[2 * i + 1];
        bool inside = x > 0.5 * d && x < 1 - 0.5 * d && y > 0.5 * d && y < 1 - 0.5 * d;
        nd[i] = inside ? o->n0 : 0.0;
        cnt[i] = inside ? o->n0_count : 0.0;
        /* b = rho/(dt n0_div) Dn/Dt must equal f = 2 pi^2 sin sin */
        src[i] = 2 * M_PI * M_PI * sin(M_PI * x) * sin(M_PI * y) * dt * o->n0_div / o->rho;
    }
    o->solver = solver;
    fmps_ppe *s = NULL;
    mps_err e = {0};
    fmps_ppe_in in = {.dt = dt, .nd = nd, .count = cnt, .dndt = src};
    fmps_ppe_stats st;
    fmps_ppe_create(&s, o, &e);
    mps_status rc = fmps_ppe_assemble(s, &v, &in, fs, &e);
    if (rc == MPS_OK)
        rc = fmps_ppe_solve(s, &v, p, &st, &e);
    CHECK(rc == MPS_OK, "PPE solve: %s", e.msg);
    double err = 0;
    for (size_t i = 0; i < c.n; i++) {
        mps_real x = c.pos[2 * i], y = c.pos[2 * i + 1];
        err = fmax(err, fabs(p[i] - (fs[i] ? 0.0 : sin(M_PI * x) * sin(M_PI * y))));
    }
    if (out_p)
        memcpy(out_p, p, c.n * sizeof *p);
    if (n_out)
        *n_out = c.n;
    fmps_ppe_destroy(&s);
    free(nd);
    free(cnt);
    free(src);
    free(p);
    free(fs);
    cloud_free(&c);
    return err;
}

static void test_ppe(void)
{
    for (int lap = 0; lap < 2; lap++) {
        fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, lap, 0);
        size_t n1 = 0, n2 = 0;
        mps_real *p1 = calloc(40000, sizeof *p1), *p2 = calloc(40000, sizeof *p2);
        double e20 = manufactured(&o, 20, FMPS_SOLVER_CHOLMOD, p1, &n1);
        double e20p = manufactured(&o, 20, FMPS_SOLVER_PCG, p2, &n2);
        double diff = 0;
        for (size_t i = 0; i < n1; i++)
            diff = fmax(diff, fabs(p1[i] - p2[i]));
        /* both solve the same SPD system; PCG to 1e-12 relative residual, cond ~ 1e3 */
        CHECK(n1 == n2 && diff < 1e-7, "lap %d: CHOLMOD vs PCG differ by %g", lap, diff);
        o.pcg_precond = FMPS_PRECOND_AMG; /* the same system through the AMG-preconditioned CG */
        manufactured(&o, 20, FMPS_SOLVER_PCG, p2, &n2);
        double diff_amg = 0;
        for (size_t i = 0; i < n1; i++)
            diff_amg = fmax(diff_amg, fabs(p1[i] - p2[i]));
        CHECK(n1 == n2 && diff_amg < 1e-7, "lap %d: CHOLMOD vs AMG-PCG differ by %g", lap, diff_amg);
        o.pcg_precond = FMPS_PRECOND_IC0;
        double e40 = manufactured(&o, 40, FMPS_SOLVER_CHOLMOD, NULL, NULL);
        printf("laplacian %s: max error %.4g (d0 = 1/20), %.4g (1/40), pcg-cholmod %.2g\n", lap ? "HL" : "standard",
               e20, e40, diff);
        /* the Dirichlet band sits half a spacing off the true boundary: first order, so
         * halving d0 must at least cut the error by a third */
        CHECK(e40 < 0.67 * e20 && e20 < 0.2, "lap %d: no convergence (%g -> %g)", lap, e20, e40);
        (void)e20p;
        free(p1);
        free(p2);
    }
}

/* Hydrostatic tank: nw x nh water particles, one wall layer and 3 dummy layers
 * (every lattice point within 4 d0 outside the inner region; the first layer is wall). */
static void build_tank(cloud *c, mps_real d, int nw, int nh, int wall_h)
{
    for (int a = 0; a < nw; a++)
        for (int b = 0; b < nh; b++)
            cloud_add(c, (a + 0.5) * d, (b + 0.5) * d, d, MPS_ROLE_FLUID);
    for (int a = -4; a < nw + 4; a++)
        for (int b = -4; b < wall_h; b++) {
            if (a >= 0 && a < nw && b >= 0)
                continue; /* inside */
            int dx = a < 0 ? -a - 1 : (a >= nw ? a - nw : 0), dy = b < 0 ? -b - 1 : 0;
            int layer = dx > dy ? dx : dy;
            cloud_add(c, (a + 0.5) * d, (b + 0.5) * d, d, layer == 0 ? MPS_ROLE_WALL : MPS_ROLE_DUMMY);
        }
}

static void test_hydrostatic(int source, int ecs, int lap, int grad, int ds)
{
    fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, lap, grad);
    o.source = source;
    o.ecs = ecs;
    o.ds = ds;
    o.solver = FMPS_SOLVER_CHOLMOD;
    const mps_real d = 0.025, g = 9.81, H = 0.5;
    cloud c = {0};
    build_tank(&c, d, 20, 20, 28);
    size_t n = c.n;
    mps_real *p = calloc(n, sizeof *p), *nd = calloc(n, sizeof *nd), *cnt = calloc(n, sizeof *cnt);
    mps_real *dn = calloc(n, sizeof *dn), *ndk = calloc(n, sizeof *ndk), *dnk = calloc(n, sizeof *dnk);
    mps_real *posk = calloc(2 * n, sizeof *posk), *work = calloc(2 * n, sizeof *work);
    int32_t *fs = calloc(n, sizeof *fs);
    for (size_t i = 0; i < n; i++)
        if (c.role[i] == MPS_ROLE_FLUID)
            c.acc[2 * i + 1] = -g;
    fmps_ppe *s = NULL;
    mps_err e = {0};
    fmps_ppe_create(&s, &o, &e);
    const mps_real dt = 1e-3;
    double psum = 0, pexact = 0;
    long nsamp = 0;
    mps_status rc = MPS_OK;
    for (int step = 0; step < 1000 && rc == MPS_OK; step++) {
        fmps_view v = cloud_view(&c, &o);
        memcpy(posk, c.pos, 2 * n * sizeof(mps_real));
        fmps_number_density(&o, &v, ndk, NULL);
        fmps_dndt(&o, &v, dnk);
        fmps_predict_velocity(&o, &v, dt, work);
        for (size_t i = 0; i < n; i++)
            if (c.role[i] == MPS_ROLE_FLUID) {
                c.pos[2 * i] += dt * c.vel[2 * i];
                c.pos[2 * i + 1] += dt * c.vel[2 * i + 1];
            }
        fmps_number_density(&o, &v, nd, cnt);
        fmps_dndt(&o, &v, dn);
        fmps_ppe_in in = {.dt = dt, .nd = nd, .count = cnt, .dndt = dn, .nd_k = ndk, .dndt_k = dnk, .p_prev = p};
        fmps_ppe_stats st;
        rc = fmps_ppe_assemble(s, &v, &in, fs, &e);
        if (rc == MPS_OK)
            rc = fmps_ppe_solve(s, &v, p, &st, &e);
        for (size_t i = 0; i < n; i++) {
            work[2 * i] = work[2 * i + 1] = 0;
            if (c.role[i] != MPS_ROLE_FLUID)
                continue;
            mps_real gr[2];
            fmps_grad_p(&o, &v, p, i, gr);
            work[2 * i] = -dt / o.rho * gr[0];
            work[2 * i + 1] = -dt / o.rho * gr[1];
        }
        for (size_t i = 0; i < n; i++)
            if (c.role[i] == MPS_ROLE_FLUID) {
                c.vel[2 * i] += work[2 * i];
                c.vel[2 * i + 1] += work[2 * i + 1];
                c.pos[2 * i] += dt * work[2 * i];
                c.pos[2 * i + 1] += dt * work[2 * i + 1];
                work[2 * i] = work[2 * i + 1] = 0.0;
            }
        for (size_t i = 0; i < n && ds; i++) /* DS on the end-of-step positions, as the plugin does */
            if (c.role[i] == MPS_ROLE_FLUID)
                fmps_ds_dvel(&o, &v, posk, dt, i, &work[2 * i]);
        for (size_t i = 0; i < n; i++)
            if (c.role[i] == MPS_ROLE_FLUID) {
                c.vel[2 * i] += work[2 * i];
                c.vel[2 * i + 1] += work[2 * i + 1];
                c.pos[2 * i] += dt * work[2 * i];
                c.pos[2 * i + 1] += dt * work[2 * i + 1];
            }
        if (step % 250 == 0 && getenv("FMPS_TEST_VERBOSE")) {
            double pw = 0, pf = 0; int nw = 0, nf = 0;
            for (size_t i = 0; i < n; i++) {
                if (fabs(c.pos[2 * i] - 0.25) > 0.1) continue;
                if (c.role[i] == MPS_ROLE_WALL && c.pos[2 * i + 1] < 0) { pw += p[i] / (1000 * g * (H - c.pos[2 * i + 1])); nw++; }
                if (c.role[i] == MPS_ROLE_FLUID && c.pos[2 * i + 1] < d) { pf += p[i] / (1000 * g * (H - c.pos[2 * i + 1])); nf++; }
            }
            printf("  step %d: floor wall p ratio %.4f, bottom fluid p ratio %.4f\n", step, nw ? pw / nw : 0, nf ? pf / nf : 0);
        }
        if (step >= 500) /* settled after 0.5 s (the projection's start-up transient lasts ~0.1 s) */
            for (size_t i = 0; i < n; i++)
                if (c.role[i] == MPS_ROLE_WALL && fabs(c.pos[2 * i] - 0.25) < 0.1 && c.pos[2 * i + 1] < 0) {
                    psum += p[i];
                    pexact += 1000.0 * g * (H - c.pos[2 * i + 1]);
                    nsamp++;
                }
    }
    CHECK(rc == MPS_OK, "hydrostatic run failed: %s", e.msg);
    double ratio = nsamp ? psum / pexact : 0;
    printf("hydrostatic (source %d ecs %d lap %d grad %d ds %d): mean floor pressure / rho g (H - y) = %.4f\n",
           source, ecs, lap, grad, ds, ratio);
    /* the surface of a particle column is defined to +-d0/2: 0.5 d0 / H = 2.5 %, plus noise */
    CHECK(fabs(ratio - 1.0) < 0.05, "hydrostatic pressure ratio %.4f", ratio);
    fmps_ppe_destroy(&s);
    free(p); free(nd); free(cnt); free(dn); free(ndk); free(dnk); free(posk); free(work); free(fs);
    cloud_free(&c);
}

/* Flags of fmps_ppe_assemble for the particles of c (fs[n]); with nd_i != SIZE_MAX also the
 * number density (as n/n0) and neighbour count of particle nd_i. */
static void surface_flags_at(const fmps_opts *o, cloud *c, int32_t *fs, size_t nd_i, mps_real *nd_ratio,
                             mps_real *count)
{
    size_t n = c->n;
    mps_real *nd = calloc(n, sizeof *nd), *cnt = calloc(n, sizeof *cnt), *zero = calloc(n, sizeof *zero);
    fmps_view v = cloud_view(c, o);
    fmps_number_density(o, &v, nd, cnt);
    fmps_ppe_in in = {.dt = 1e-3, .nd = nd, .count = cnt, .dndt = zero, .nd_k = nd, .dndt_k = zero};
    fmps_ppe *s = NULL;
    mps_err e = {0};
    fmps_ppe_create(&s, o, &e);
    mps_status rc = fmps_ppe_assemble(s, &v, &in, fs, &e);
    CHECK(rc == MPS_OK, "free-surface tank: assembly failed: %s", e.msg);
    if (nd_i != SIZE_MAX) {
        *nd_ratio = nd[nd_i] / o->n0;
        *count = cnt[nd_i];
    }
    fmps_ppe_destroy(&s);
    free(nd);
    free(cnt);
    free(zero);
}

static void surface_flags(const fmps_opts *o, cloud *c, int32_t *fs)
{
    surface_flags_at(o, c, fs, SIZE_MAX, NULL, NULL);
}

static void test_free_surface(void)
{
    const mps_real d = 0.025;
    const int nw = 20, nh = 12, top = nh - 1;
    {
        fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, FMPS_LAP_HL, FMPS_GRAD_GC);
        o.re_ratio = 2.4; /* the plugin's default support */
        o.fs_aux = FMPS_FS_SCAN;
        mps_err e = {0};
        fmps_opts_lattice(&o, &e);
        cloud c = {0};
        build_tank(&c, d, nw, nh, nh + 8); /* the side walls stand 8 rows above the water */
        /* one vacancy in the middle of the water: remove fluid particle (10, 5) */
        size_t hole = (size_t)(10 * nh + 5), last = c.n - 1;
        c.pos[2 * hole] = c.pos[2 * last];
        c.pos[2 * hole + 1] = c.pos[2 * last + 1];
        c.role[hole] = c.role[last];
        c.n--;
        int32_t *fs = calloc(c.n, sizeof *fs);
        surface_flags(&o, &c, fs);
        int top_flagged = 0, corners = 0, inside_flagged = 0;
        for (size_t i = 0; i < c.n; i++) {
            if (c.role[i] != MPS_ROLE_FLUID)
                continue;
            int a = (int)floor(c.pos[2 * i] / d), b = (int)floor(c.pos[2 * i + 1] / d);
            if (b == top) {
                top_flagged += fs[i];
                corners += fs[i] && (a == 0 || a == nw - 1);
            } else
                inside_flagged += fs[i];
        }
        CHECK(top_flagged == nw, "scan: %d of %d top-row particles are Dirichlet", top_flagged, nw);
        CHECK(corners == 2, "scan: %d of 2 corner particles against the walls are Dirichlet", corners);
        CHECK(inside_flagged == 0, "scan: %d fluid particles below the top row (vacancy neighbours) are Dirichlet",
              inside_flagged);
        free(fs);
        cloud_free(&c);
    }
}

/* 5b. Free surface next to a structure (fs_structure): a tank of water on the lattice with a
 *     3-row solid plate over its middle columns, its lowest row GAP d above the top fluid
 *     row (the 1.2-1.4 d between the first fluid row and a slamming wedge's face particles
 *     of configs/elastic_wedge.ini). On the lattice the top row under the plate is either
 *     full enough for the count test (18 neighbours at 1.25 d) or too sparse for the sector
 *     test's density guard (n/n0 = 0.78 at 1.4 d), so both rules give the same flags there;
 *     what this checks is that the sector test never adds a flag and that the top-row
 *     particles beside the plate (a solid particle in their support, the air above them)
 *     stay Dirichlet. The freed case is the wedge snapshot's particle set below. */
static void structure_surface_flags(mps_real gap, int rule, int *under, int *beside, int *n_under,
                                    int *n_beside, mps_real *nd_under, mps_real *cnt_under)
{
    const mps_real d = 0.01;
    const int nw = 24, nh = 8, p0 = 8, p1 = 16;
    fmps_opts o = plugin_support_opts();
    o.fs_aux = FMPS_FS_SCAN;
    o.fs_count_ratio = 0.8; /* the plugin's defaults */
    o.fs_structure = rule;
    cloud c = {0};
    build_tank(&c, d, nw, nh, nh + 8);
    for (int a = p0; a < p1; a++)
        for (int b = 0; b < 3; b++)
            cloud_add(&c, (a + 0.5) * d, (nh - 0.5 + gap + b) * d, d, MPS_ROLE_SOLID);
    int32_t *fs = calloc(c.n, sizeof *fs);
    /* the fluid particles are the first nw x nh of build_tank, column by column */
    size_t mid = (size_t)((p0 + p1) / 2 * nh + nh - 1);
    surface_flags_at(&o, &c, fs, mid, nd_under, cnt_under);
    *under = *beside = *n_under = *n_beside = 0;
    for (size_t i = 0; i < c.n; i++) {
        int a = (int)floor(c.pos[2 * i] / d), b = (int)floor(c.pos[2 * i + 1] / d);
        if (c.role[i] != MPS_ROLE_FLUID || b != nh - 1)
            continue;
        if (a >= p0 + 1 && a < p1 - 1) { /* under the plate, a column in from its ends */
            *under += fs[i];
            (*n_under)++;
        } else if (a >= p0 - 3 && a < p0 - 1) { /* beside it, the plate's end in their support */
            *beside += fs[i];
            (*n_beside)++;
        }
    }
    free(fs);
    cloud_free(&c);
}

/* Particles (x, y [mm] relative to the flagged one, role) of configs/elastic_wedge.ini at
 * delta/d0 = 5 (d = 8 mm), fs_structure = count, from the snapshots in which the keel probe
 * fell to 1.6-2.5 MPa: a first-row particle 1.2-1.3 d from the face, inside Wagner's wetted
 * half-width (160 us), and a second-row particle under the keel (357 us). */
/* t = 160 us: 33 particles within 26 mm */
static const mps_real keel_160[][3] = {
    {0.00, 0.00, 0},
    {6.68, 3.26, 0},
    {-2.15, -8.00, 0},
    {6.02, -6.19, 0},
    {-5.22, 8.42, 3},
    {-10.13, -0.35, 0},
    {2.66, 9.81, 3},
    {-10.81, -8.64, 0},
    {14.45, 2.42, 0},
    {-13.10, 7.02, 3},
    {13.64, -5.96, 0},
    {10.54, 11.20, 3},
    {-2.86, -15.21, 0},
    {5.28, -14.72, 0},
    {-6.61, 16.29, 3},
    {1.27, 17.69, 3},
    {-19.23, -1.07, 0},
    {-11.29, -15.66, 0},
    {13.14, -14.28, 0},
    {-14.49, 14.90, 3},
    {9.15, 19.08, 3},
    {-19.67, -9.10, 0},
    {-20.98, 5.63, 3},
    {21.31, -5.26, 0},
    {21.97, 3.34, 0},
    {18.42, 12.59, 3},
    {4.82, -22.70, 0},
    {-3.31, -23.11, 0},
    {20.88, -13.92, 0},
    {-8.00, 24.17, 3},
    {-0.12, 25.56, 3},
    {-19.89, -16.07, 0},
    {12.78, -22.36, 0}};
/* t = 357 us: 31 particles within 26 mm */
static const mps_real keel_357[][3] = {
    {0.00, 0.00, 0},
    {-0.33, -6.81, 0},
    {1.33, 6.80, 0},
    {9.63, 1.12, 0},
    {-9.95, 0.00, 0},
    {8.81, -5.93, 0},
    {-9.62, -6.81, 0},
    {-11.28, 6.80, 0},
    {-1.73, 13.14, 3},
    {-0.39, -13.72, 0},
    {10.53, 8.95, 0},
    {-8.22, 13.14, 3},
    {8.60, -13.04, 0},
    {6.15, 14.54, 3},
    {-9.56, -13.72, 0},
    {17.89, -5.46, 0},
    {19.19, 1.52, 0},
    {-19.58, 1.12, 0},
    {-18.76, -5.93, 0},
    {-0.53, -20.72, 0},
    {14.04, 15.94, 3},
    {-3.12, 21.02, 3},
    {17.40, -12.53, 0},
    {-16.10, 14.54, 3},
    {8.25, -20.36, 0},
    {-6.83, 21.02, 3},
    {-20.48, 8.95, 0},
    {-18.54, -13.04, 0},
    {-9.42, -20.72, 0},
    {4.76, 22.42, 3},
    {21.87, 8.09, 0}};

/* A spray particle of configs/panel_sg.ini at delta/d0 = 2 (d = 4.75 mm; the coarse scene test's
 * tank), 30 mm ahead of Wagner's wetted half-width on the panel's face, from a run without the
 * density guard FMPS_FS_SECTOR_DENSE: no empty sector (the face on one side, two fluid
 * neighbours on the other), kept as an unknown, it carried 406-441 kPa for 0.08 ms and made
 * the P1 probe's largest value (the scene test's wetting-time check failed). */
/* t = 1.52 ms: 23 particles within 16 mm */
static const mps_real sg_spray[][3] = {
    {0.00, 0.00, 0},
    {2.23, -3.99, 0},
    {0.87, 4.69, 3},
    {-3.81, 3.86, 3},
    {-1.87, -6.03, 0},
    {5.55, 5.52, 3},
    {6.37, -5.24, 0},
    {-8.48, 3.04, 3},
    {0.05, 9.37, 3},
    {-4.63, 8.54, 3},
    {3.32, -9.71, 0},
    {-1.13, -10.34, 0},
    {4.72, 10.20, 3},
    {10.23, 6.34, 3},
    {-9.31, 7.72, 3},
    {10.75, -6.01, 0},
    {-5.01, -12.30, 0},
    {7.47, -11.04, 0},
    {-13.16, 2.21, 3},
    {9.40, 11.02, 3},
    {-0.08, -15.08, 0},
    {4.39, -14.94, 0},
    {-13.99, 6.89, 3}};

/* Flag of the first particle of a snapshot fixture under the given rule. */
static int fixture_flag(const mps_real (*pts)[3], size_t n, mps_real d, int rule, mps_real *nd0, mps_real *cnt0)
{
    fmps_opts o = plugin_support_opts();
    o.fs_aux = FMPS_FS_SCAN;
    o.fs_count_ratio = 0.8;
    o.fs_structure = rule;
    cloud c = {0};
    for (size_t k = 0; k < n; k++)
        cloud_add(&c, 1e-3 * pts[k][0], 1e-3 * pts[k][1], d, (int)pts[k][2]);
    int32_t *fs = calloc(c.n, sizeof *fs);
    surface_flags_at(&o, &c, fs, 0, nd0, cnt0);
    int flag = fs[0];
    free(fs);
    cloud_free(&c);
    return flag;
}

static void test_structure_surface(void)
{
    struct {
        const char *name;
        const mps_real (*pts)[3];
        size_t n;
        mps_real d;
        int sector_flag; /* expected flag with fs_structure = sector; -1: not asserted */
    } fx[3] = {
        /* at the snapshot's (end-of-step) positions this one has n/n0 = 0.89, just below the
         * guard: both rules flag it; printed, not asserted */
        {"wedge 160 us, first row", keel_160, sizeof keel_160 / sizeof keel_160[0], 0.008, -1},
        {"wedge 357 us, second row under the keel", keel_357, sizeof keel_357 / sizeof keel_357[0], 0.008, 0},
        {"SG 1.52 ms, spray on the face", sg_spray, sizeof sg_spray / sizeof sg_spray[0], 0.00475, 1}};
    for (int k = 0; k < 3; k++) {
        mps_real ndr = 0, cnt = 0;
        int fc = fixture_flag(fx[k].pts, fx[k].n, fx[k].d, FMPS_FSS_COUNT, &ndr, &cnt);
        int fsct = fixture_flag(fx[k].pts, fx[k].n, fx[k].d, FMPS_FSS_SECTOR, &ndr, &cnt);
        printf("%s: n/n0 %.3f, %.0f neighbours; Dirichlet with count %d, with sector %d\n", fx[k].name, ndr, cnt,
               fc, fsct);
        CHECK(fc == 1, "%s: the count test no longer flags it (the fixture lost its meaning)", fx[k].name);
        CHECK(fx[k].sector_flag < 0 || fsct == fx[k].sector_flag, "%s: sector gives %d, expected %d", fx[k].name,
              fsct, fx[k].sector_flag);
    }
    const mps_real gaps[] = {1.25, 1.4};
    for (int g = 0; g < 2; g++) {
        int u[2], b[2], nu = 0, nb = 0;
        mps_real ndu = 0, cntu = 0;
        for (int rule = 0; rule < 2; rule++)
            structure_surface_flags(gaps[g], rule, &u[rule], &b[rule], &nu, &nb, &ndu, &cntu);
        printf("plate %.2f d over the water: under it n/n0 %.3f, %.0f neighbours, Dirichlet %d / %d (count) %d / %d "
               "(sector); beside it %d / %d (count) %d / %d (sector)\n",
               gaps[g], ndu, cntu, u[0], nu, u[1], nu, b[0], nb, b[1], nb);
        /* the sector test only ever removes flags of the count test, and the surface beside the
         * plate (air above, the plate's end in the support) stays Dirichlet */
        CHECK(u[1] <= u[0], "plate %.2f d: sector flags %d under the plate, count %d", gaps[g], u[1], u[0]);
        CHECK(nb == 2 && b[1] == nb, "plate %.2f d: %d of %d surface particles beside the plate are Dirichlet",
              gaps[g], b[1], nb);
    }
}

/* A k x k block of fluid at (x0, y0), closed in by 3 layers of dummy particles: full number
 * density, no free surface, no pressure-carrying neighbour outside (a pocket). Its fluid
 * particles are split between the start of the cloud (the first half, indices from 0) and
 * its end, so that a search split by index ranges meets the pocket in several pieces. */
static void pocket(cloud *c, mps_real d, int k, mps_real x0, mps_real y0, bool first_half)
{
    int half = k * k / 2, m = 0;
    for (int a = -3; a < k + 3; a++)
        for (int b = -3; b < k + 3; b++) {
            bool fluid = a >= 0 && a < k && b >= 0 && b < k;
            if (fluid && (m++ < half) == first_half)
                cloud_add(c, x0 + a * d, y0 + b * d, d, MPS_ROLE_FLUID);
            else if (!fluid && !first_half)
                cloud_add(c, x0 + a * d, y0 + b * d, d, MPS_ROLE_DUMMY);
        }
}

/* Isolated groups (detach_isolated, ISOLATED_PAR), and the team CG on the result: an open tank of 4,000 fluid particles (so
 * that the search runs on a team: > 4,096 particles) with a pocket of k x k fluid particles far
 * from it. A pocket of 9 (at most FMPS_ISOLATED_MAX_SUPPORTS = 2 supports of n0_count = 20) is
 * a detached drop: all its particles, and no others below the tank's top rows, become
 * Dirichlet; one of 49 is a closed region: the assembly fails and names the pocket's lowest
 * index (0) and its size. The same for 1, 2 and 3 threads. */
static void test_isolated(void)
{
    const mps_real d = 0.01;
    const int nw = 80, nh = 50;
    fmps_opts o = plugin_support_opts();
    o.fs_aux = FMPS_FS_NONE; /* n < beta n0 alone: the pocket's fluid has n = n0 */
    o.solver = FMPS_SOLVER_PCG;
    o.pcg_precond = FMPS_PRECOND_AMG;
    o.pcg_tol = 1e-8;
    int ks[2] = {3, 7};
    for (int c_ = 0; c_ < 2; c_++) {
        int k = ks[c_];
        cloud c = {0};
        mps_real x0 = (nw + 20) * d, y0 = 0.2;
        pocket(&c, d, k, x0, y0, true);
        size_t first_tank = c.n;
        build_tank(&c, d, nw, nh, nh + 8);
        pocket(&c, d, k, x0, y0, false);
        size_t n = c.n;
        mps_real *nd = calloc(n, sizeof *nd), *cnt = calloc(n, sizeof *cnt), *zero = calloc(n, sizeof *zero);
        fmps_view v = cloud_view(&c, &o);
        fmps_number_density(&o, &v, nd, cnt);
        mps_real *src = calloc(n, sizeof *src), *p = calloc(n, sizeof *p), *p1 = calloc(n, sizeof *p1);
        for (size_t i = 0; i < n; i++)
            src[i] = sin(0.37 * (double)i); /* a source that varies from row to row */
        fmps_ppe_in in = {.dt = 1e-3, .nd = nd, .count = cnt, .dndt = src, .nd_k = nd, .dndt_k = zero};
        int32_t *fs = calloc(n, sizeof *fs);
#ifdef _OPENMP
        int max_t = omp_get_max_threads();
        for (int nt = 1; nt <= 3; nt++) {
            omp_set_num_threads(nt);
#else
        for (int nt = 1; nt <= 1; nt++) {
#endif
            fmps_ppe *s = NULL;
            mps_err e = {0};
            fmps_ppe_create(&s, &o, &e);
            mps_status rc = fmps_ppe_assemble(s, &v, &in, fs, &e);
            if (k == 3) {
                CHECK(rc == MPS_OK, "isolated, %d threads: assembly failed: %s", nt, e.msg);
                /* The PCG + AMG solve of this system (> 4,096 unknowns: the CG's team region is
                 * active) is the same bit for bit for any thread count (PCG_TEAM, CHUNK_EXACT,
                 * DIRECTION_BY_ALL, TEAM_VCYCLE), from a source that varies from row to row. */
                fmps_ppe_stats st;
                for (size_t i = 0; i < n; i++)
                    p[i] = 0.0;
                rc = fmps_ppe_solve(s, &v, p, &st, &e);
                CHECK(rc == MPS_OK && st.unknowns > 4096 && st.residual <= o.pcg_tol,
                      "isolated, %d threads: solve failed (%zu unknowns, residual %g): %s", nt, st.unknowns, st.residual,
                      e.msg);
                if (nt == 1)
                    memcpy(p1, p, n * sizeof *p);
                else
                    CHECK(memcmp(p1, p, n * sizeof *p) == 0, "isolated: the PCG solve with %d threads differs from one thread's",
                          nt);
                int pocket_fs = 0, tank_inner_fs = 0;
                for (size_t i = 0; i < n; i++) {
                    if (c.role[i] != MPS_ROLE_FLUID)
                        continue;
                    if (i < first_tank || c.pos[2 * i] > nw * d)
                        pocket_fs += fs[i] != 0;
                    else if (c.pos[2 * i + 1] < (nh - 3) * d)
                        tank_inner_fs += fs[i] != 0;
                }
                CHECK(pocket_fs == k * k, "isolated, %d threads: %d of the pocket's %d particles detached", nt,
                      pocket_fs, k * k);
                CHECK(tank_inner_fs == 0, "isolated, %d threads: %d tank particles below the top rows detached", nt,
                      tank_inner_fs);
            } else {
                char want[96];
                snprintf(want, sizeof want, "%d particles around particle index 0 form a closed region", k * k);
                CHECK(rc == MPS_ERR_NUMERIC && strstr(e.msg, want),
                      "closed pocket, %d threads: status %d, message \"%s\" (want \"%s\")", nt, (int)rc, e.msg, want);
            }
            fmps_ppe_destroy(&s);
        }
#ifdef _OPENMP
        omp_set_num_threads(max_t);
#endif
        free(fs);
        free(nd);
        free(cnt);
        free(zero);
        free(src);
        free(p);
        free(p1);
        cloud_free(&c);
    }
}

/* Two particles at separation sep (in d) on the x axis with velocities u0, u1. */
static void collide_pair(mps_real sep, mps_real u0, mps_real u1, int role1, mps_real out[2])
{
    const mps_real d = 0.02, dt = 1e-3;
    fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, 0, 0);
    o.collision = true;
    o.collision_dist = 0.5;
    o.restitution = 0.2;
    cloud c = {0};
    cloud_add(&c, 0.0, 0.0, d, MPS_ROLE_FLUID);
    cloud_add(&c, sep * d, 0.0, d, role1);
    c.vel[0] = u0;
    c.vel[2] = u1;
    fmps_view v = cloud_view(&c, &o);
    mps_real scratch[4];
    fmps_collision(&o, &v, dt, scratch);
    out[0] = c.vel[0];
    out[1] = c.vel[2];
    /* r* moves with the velocity change: dt (u_new - u_old) */
    CHECK(fabs(c.pos[0] - dt * (out[0] - u0)) < 1e-15, "collision: position of particle 0 not moved by dt du");
    cloud_free(&c);
}

static void test_collision(void)
{
    mps_real u[2];
    /* equal masses, approach speed 2: they leave at 0.2 * 2 = 0.4, momentum 0 kept (exact arithmetic) */
    collide_pair(0.4, 1.0, -1.0, MPS_ROLE_FLUID, u);
    CHECK(fabs((u[1] - u[0]) - 0.4) < 1e-12 && fabs(u[0] + u[1]) < 1e-12,
          "collision fluid-fluid: u = (%g, %g), want (-0.2, 0.2)", u[0], u[1]);
    /* against a wall particle (does not move): the fluid one takes all, rebounds at 0.2 */
    collide_pair(0.4, 1.0, 0.0, MPS_ROLE_WALL, u);
    CHECK(fabs(u[0] + 0.2) < 1e-12 && u[1] == 0.0, "collision fluid-wall: u = (%g, %g), want (-0.2, 0)", u[0], u[1]);
    /* separating, or beyond 0.5 d: untouched */
    collide_pair(0.4, -1.0, 1.0, MPS_ROLE_FLUID, u);
    CHECK(u[0] == -1.0 && u[1] == 1.0, "collision: separating pair changed to (%g, %g)", u[0], u[1]);
    collide_pair(0.6, 1.0, -1.0, MPS_ROLE_FLUID, u);
    CHECK(u[0] == 1.0 && u[1] == -1.0, "collision: pair at 0.6 d changed to (%g, %g)", u[0], u[1]);
}

/* Dn/Dt of a structure particle (the HS source of its PPE row, Eq. 4) counts its fluid
 * neighbours only: a structure 4 particles thick under a water layer, with an irregular
 * velocity of up to 1 m/s from particle to particle inside the structure (a particle-scale
 * elastic vibration) and the water at rest. A structure particle with no water in reach must get Dn/Dt = 0 (exactly:
 * no pair contributes), one with water in reach the water pairs' sum (rounding), and a
 * water particle the sum over all its pairs, structure ones included (the structure is a
 * moving boundary for the water). Then a rigid translation: the same rows as the full
 * sum, since structure pairs have no relative velocity. */
static double dndt_pairs(const fmps_opts *o, const fmps_view *v, size_t i, bool fluid_only, double *scale)
{
    double sum = 0.0;
    *scale = 0.0;
    for (mps_index k = v->nl->start[i]; k < v->nl->start[i + 1]; k++) {
        size_t j = (size_t)v->nl->idx[k];
        if (fluid_only && v->role[j] == MPS_ROLE_SOLID)
            continue;
        double dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        double r = sqrt(dx * dx + dy * dy), re = o->re_ratio * 0.5 * (v->diam[i] + v->diam[j]);
        if (r >= re || r < 1e-6 * re)
            continue;
        double du = v->vel[2 * j] - v->vel[2 * i], dv = v->vel[2 * j + 1] - v->vel[2 * i + 1];
        double t = mps_kernel_dw(o->kernel, r, re) * (dx * du + dy * dv) / r;
        sum += t;
        *scale += fabs(t);
    }
    return sum;
}

static void test_structure_dndt(void)
{
    fmps_opts o = plugin_support_opts();
    const mps_real d = 0.01;
    cloud c = {0};
    for (int a = 0; a < 20; a++)
        for (int b = 0; b < 10; b++)
            cloud_add(&c, a * d, b * d, d, b < 4 ? MPS_ROLE_SOLID : MPS_ROLE_FLUID);
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < c.n; i++) {
            int a = (int)lround(c.pos[2 * i] / d), b = (int)lround(c.pos[2 * i + 1] / d);
            bool solid = c.role[i] == MPS_ROLE_SOLID;
            c.vel[2 * i] = !solid ? 0.0 : pass == 0 ? sin(1.7 * a + 0.9 * b * b) : 3.0;
            c.vel[2 * i + 1] = !solid ? 0.0 : pass == 0 ? cos(1.3 * a * b + 0.4 * a) : -2.0;
        }
        fmps_view v = cloud_view(&c, &o);
        mps_real *dn = calloc(c.n, sizeof(mps_real));
        fmps_dndt(&o, &v, dn);
        double worst_dry = 0.0, worst_wet = 0.0, worst_fluid = 0.0, fluid_max = 0.0, dry_all_pairs = 0.0;
        for (size_t i = 0; i < c.n; i++) {
            double sc, ref = dndt_pairs(&o, &v, i, c.role[i] == MPS_ROLE_SOLID && pass == 0, &sc);
            double gap = fabs(dn[i] - ref) / (sc > 0 ? sc : 1.0);
            if (c.role[i] == MPS_ROLE_FLUID) {
                worst_fluid = fmax(worst_fluid, gap);
                fluid_max = fmax(fluid_max, fabs(dn[i]));
            } else if (c.pos[2 * i + 1] + o.re_ratio * d <= 4 * d) { /* no water within re */
                worst_dry = fmax(worst_dry, fabs(dn[i]));
                dry_all_pairs = fmax(dry_all_pairs, fabs(dndt_pairs(&o, &v, i, false, &sc)));
            }
            else
                worst_wet = fmax(worst_wet, gap);
        }
        /* 1e-12: the sums differ only by the order of the additions */
        CHECK(worst_dry == 0.0, "structure Dn/Dt: a row with no water in reach has %g", worst_dry);
        /* the vibration is one the old all-pairs sum saw (|Dn/Dt| of order 1/(d s), here > 10/s) */
        CHECK(pass == 1 || dry_all_pairs > 10.0, "structure Dn/Dt: the test vibration is invisible (%g)", dry_all_pairs);
        CHECK(worst_wet < 1e-12, "structure Dn/Dt (pass %d): a wetted row differs from its water pairs by %g",
              pass, worst_wet);
        CHECK(worst_fluid < 1e-12, "structure Dn/Dt (pass %d): a water row differs from its full sum by %g", pass,
              worst_fluid);
        CHECK(fluid_max > 1.0, "structure Dn/Dt (pass %d): the moving structure left the water's Dn/Dt at %g",
              pass, fluid_max);
        free(dn);
    }
    cloud_free(&c);
}

/* Fine (d/2) lattice below y = 0 (40 x 30), coarse (d) above (20 x 8); *fine_c: the fine
 * particle in the middle of the fine block, 7.5 d below the coarse one (beyond re d = 3.1 d). */
static void mixed_cloud(cloud *c, mps_real d, size_t *fine_c)
{
    for (int a = 0; a < 40; a++)
        for (int b = 0; b < 30; b++) {
            if (a == 20 && b == 15)
                *fine_c = c->n;
            cloud_add(c, (a + 0.25) * 0.5 * d, -(b + 0.5) * 0.5 * d, 0.5 * d, MPS_ROLE_FLUID);
        }
    for (int a = 0; a < 20; a++)
        for (int b = 0; b < 8; b++)
            cloud_add(c, (a + 0.5) * d, (b + 0.5) * d, d, MPS_ROLE_FLUID);
}

static void test_multires(void)
{
    const char *names[] = {"off", "volume", "common", "max"};
    mps_real d = 0.01;
    for (int mode = FMPS_MR_OFF; mode <= FMPS_MR_MAX; mode++) {
        fmps_opts o = base_opts(MPS_KERNEL_WENDLAND, FMPS_LAP_HL, FMPS_GRAD_GC);
        o.multires = mode;
        cloud c = {0};
        size_t ic = 0;
        mixed_cloud(&c, d, &ic);
        mps_err e = {0};
        CHECK(fmps_mr_prepare(&o, c.diam, c.n, &e) == MPS_OK, "multires %s: %s", names[mode], e.msg);
        fmps_view v = cloud_view(&c, &o);
        size_t pairs = (size_t)v.nl->start[v.n];
        double *coef = malloc(pairs * sizeof(double));
        mps_real *nd = malloc(c.n * sizeof(mps_real)), *cnt = malloc(c.n * sizeof(mps_real));
        fmps_pair_sums(&o, &v, &(fmps_sums){.nd = nd, .count = cnt, .coef = coef});
        /* symmetric to the bit: a_ij of row i equals a_ji of row j */
        size_t asym = 0, mixed = 0;
        for (size_t i = 0; i < c.n; i++)
            for (mps_index k = v.nl->start[i]; k < v.nl->start[i + 1]; k++) {
                size_t j = (size_t)v.nl->idx[k];
                for (mps_index q = v.nl->start[j]; q < v.nl->start[j + 1]; q++)
                    if ((size_t)v.nl->idx[q] == i) {
                        asym += coef[k] != coef[q];
                        mixed += c.diam[i] != c.diam[j] && coef[k] > 0.0;
                    }
            }
        CHECK(asym == 0 && mixed > 0, "multires %s: %zu asymmetric PPE pair coefficients (%zu mixed pairs)",
              names[mode], asym, mixed);
        if (mode == FMPS_MR_COMMON) {
            /* fine particle inside its own lattice, support re d_max: exact by MR-3's constants */
            CHECK(fabs(nd[ic] / o.n0 - 1.0) < 1e-12, "multires common: fine n/n0 = %.15g, want 1", nd[ic] / o.n0);
            CHECK(fabs(cnt[ic] / o.n0_count - 1.0) < 1e-12, "multires common: fine count/N0 = %.15g", cnt[ic] / o.n0_count);
            const fmps_mr_row *mr = fmps_mr_row_of(&o, c.diam[ic]);
            double s = 0;
            for (mps_index k = v.nl->start[ic]; k < v.nl->start[ic + 1]; k++) {
                size_t j = (size_t)v.nl->idx[k];
                mps_real dx = c.pos[2 * j] - c.pos[2 * ic], dy = c.pos[2 * j + 1] - c.pos[2 * ic + 1];
                if (coef[k] > 0.0)
                    s += coef[k] * (dx * dx + dy * dy);
            }
            /* the row's equation is sum a_ij (p_i - p_j) = row_scale lap_inv b_i */
            s /= fmps_row_scale(&o, c.diam[ic]) * (mr ? mr->lap_inv : 1.0);
            CHECK(mr && fabs(s - 4.0) < 1e-9, "multires common: fine row lap(r^2) = %.12g, want 4", s);
        }
        free(coef);
        free(nd);
        free(cnt);
        cloud_free(&c);
    }
}

int main(void)
{
    test_laplacian();
    test_gradient();
    test_pair_sums();
    test_uniform_pass();
    test_ppe();
    test_hydrostatic(FMPS_SOURCE_HS, 1, 1, 1, 1);
    test_free_surface();
    test_structure_surface();
    test_isolated();
    test_collision();
    test_structure_dndt();
    test_multires();
    printf("%s (%d failures)\n", failures ? "FAILED" : "ok", failures);
    return failures ? 1 : 0;
}
