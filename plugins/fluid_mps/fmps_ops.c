/* fluid.mps — MPS operators: number density, Dn/Dt, viscosity, pressure
 * gradient (standard / GC, Eq. 5-6) and dynamic stabilisation (DS, Eq. 7).
 *
 * Every pair quantity uses the pair's support diameter D_ij (d_ij = (d_i + d_j)/2, or
 * with [fluid] multires = common / max the scene's d_max / max(d_i, d_j)), the support
 * re_ij = re_ratio D_ij and, unless multires = off, the neighbour's volume share
 * (d_j/D_ij)^2 (docs/theory-multiresolution.md, MR-1 ... MR-5), so that particles of
 * different sizes meet with one symmetric weight. Loops write only their
 * own particle's entries: the results do not depend on the thread count. */
#include <math.h>

#include <omp.h>

#include "fmps.h"

#define FMPS_DIM 2.0
/* Pairs closer than this fraction of d_ij are treated as coincident and
 * skipped in operators that divide by r (the DS scheme separates them). */
#define FMPS_R_MIN_FRAC 1e-6

static mps_real pair_re(const fmps_opts *o, mps_real dij) { return o->re_ratio * dij; }

/* The PPE Laplacian's radial profile h(r), dimensionless.
 * Standard MPS: h = w. HL (Khayyer & Gotoh 2010): h = -(1/q) dw/dq, q = r/re,
 * i.e. the Laplacian built from the kernel's derivative. For the classic MPS
 * weight it is (re/r)^3, exactly KG2010's 2D HL shape re/r^3; for the Wendland
 * kernel it is 20 (1-q)^3: positive, largest for close pairs (so a clumping pair
 * raises its own pressure), which keeps the PPE matrix an M-matrix. (The
 * alternatives w'' +- w'/r are negative or vanish for close pairs with a smooth
 * kernel and made the hydrostatic tank unstable.) The constant in front is fixed
 * on the lattice (lap_k1) so that lap(r^2) = 2 D exactly. */
static mps_real hl_profile(mps_kernel k, mps_real r, mps_real re)
{
    if (r >= re)
        return 0.0;
    mps_real q = r / re;
    if (k == MPS_KERNEL_MPS)
        return 1.0 / (q * q * q);
    mps_real a = 1.0 - q;
    return 20.0 * a * a * a;
}

mps_real fmps_lap_weight(const fmps_opts *o, mps_real r, mps_real re)
{
    if (o->laplacian == FMPS_LAP_HL)
        return hl_profile(o->kernel, r, re);
    return mps_kernel_w(o->kernel, r, re);
}

/* Sums over the square lattice of unit spacing (centre excluded) within the support re. */
typedef struct lattice_sums {
    mps_real sw, swr2, shr2, cnt, sdwr;
} lattice_sums;

static lattice_sums lattice_sum(mps_kernel k, mps_real re)
{
    int m = (int)ceil(re) + 1;
    lattice_sums l = {0, 0, 0, 0, 0};
    for (int a = -m; a <= m; a++)
        for (int b = -m; b <= m; b++) {
            if (a == 0 && b == 0)
                continue;
            mps_real r = sqrt((double)(a * a + b * b));
            if (r >= re)
                continue;
            mps_real w = mps_kernel_w(k, r, re);
            l.sw += w;
            l.swr2 += w * r * r;
            l.shr2 += hl_profile(k, r, re) * r * r;
            l.sdwr += mps_kernel_dw(k, r, re) * r;
            l.cnt += 1.0;
        }
    return l;
}

/* MR-3: a row of diameter d under multires = common sees its own lattice with the support
 * re d_max, i.e. re_eff = re d_max/d of its own spacing, and each neighbour of its size with
 * the share (d/d_max)^2. Its sums on that lattice, against the reference lattice's. The
 * Laplacian sums carry (d/d_max)^4: the share, and (d/d_max)^2 from r^2 / D^2 in the 1/D^2 of
 * the pair coefficient (D = d_max). */
static fmps_mr_row mr_row_factors(const fmps_opts *o, mps_real d)
{
    lattice_sums ref = lattice_sum(o->kernel, o->re_ratio);
    lattice_sums own = lattice_sum(o->kernel, o->re_ratio * o->mr_dmax / d);
    mps_real v = (d / o->mr_dmax) * (d / o->mr_dmax), v2 = v * v;
    bool hl = o->laplacian == FMPS_LAP_HL;
    fmps_mr_row f;
    f.d = d;
    f.nd = ref.sw / (v * own.sw);
    f.count = ref.cnt / (v * own.cnt);
    f.div = ref.sdwr / (v * own.sdwr);
    f.lap_inv = hl ? v2 * own.shr2 / ref.shr2 : v2 * own.swr2 / ref.swr2;
    f.visc = ref.swr2 / (v2 * own.swr2);
    return f;
}

mps_status fmps_mr_prepare(fmps_opts *o, const mps_real *diam, size_t n, mps_err *e)
{
    mps_real dmin = INFINITY, dmax = 0.0;
    for (size_t i = 0; i < n; i++)
        if (diam[i] > 0) {
            dmin = fmin(dmin, diam[i]);
            dmax = fmax(dmax, diam[i]);
        }
    o->mr_vref2 = dmax > 0.0 ? dmin * dmin : 0.0;
    o->mr_dmax = dmax;
    o->mr_active = o->multires != FMPS_MR_OFF && dmin < dmax;
    o->one_diam = n > 0;
    for (size_t i = 1; i < n && o->one_diam; i++)
        o->one_diam = diam[i] == diam[0];
    o->mr_nrows = 0;
    if (o->multires != FMPS_MR_COMMON)
        return MPS_OK;
    for (size_t i = 0; i < n; i++) {
        if (!(diam[i] > 0) || diam[i] == dmax || fmps_mr_row_of(o, diam[i]))
            continue;
        if (o->mr_nrows == FMPS_MR_MAX_DIAMETERS)
            return mps_err_set(e, MPS_ERR_INPUT,
                               "fluid.mps: multires = common handles at most %d particle diameters below the "
                               "largest; the scene has more (give fewer [body.*] spacings, or multires = volume)",
                               FMPS_MR_MAX_DIAMETERS);
        o->mr_rows[o->mr_nrows++] = mr_row_factors(o, diam[i]);
    }
    return MPS_OK;
}

mps_status fmps_opts_lattice(fmps_opts *o, mps_err *e)
{
    mps_real re = o->re_ratio; /* unit diameter */
    lattice_sums l = lattice_sum(o->kernel, re);
    mps_real sw = l.sw, swr2 = l.swr2, shr2 = l.shr2, cnt = l.cnt, sdwr = l.sdwr;
    if (sw <= 0 || swr2 <= 0 || shr2 <= 0)
        return mps_err_set(e, MPS_ERR_INPUT, "fluid.mps: influence radius %g d0 holds no lattice neighbour", re);
    o->n0 = sw;
    o->n0_count = cnt;
    /* -(1/n) Dn/Dt is -div u in the continuum, where -sum r w' = D n0; on a coarse
     * lattice the sum differs (by +53 % for Wendland, re = 2.4 d0), and a divergence
     * inconsistent with the lattice-exact Laplacian over-corrects every step. */
    o->n0_div = -sdwr / FMPS_DIM;
    o->lap_std_k1 = 2.0 * FMPS_DIM / swr2; /* = 2 D / (lambda0 n0) */
    o->lap_k1 = o->laplacian == FMPS_LAP_HL ? 2.0 * FMPS_DIM / shr2 : o->lap_std_k1;
    return MPS_OK;
}

void fmps_number_density(const fmps_opts *o, const fmps_view *v, mps_real *nd, mps_real *count)
{
    fmps_pair_sums(o, v, &(fmps_sums){.nd = nd, .count = count});
}

void fmps_dndt(const fmps_opts *o, const fmps_view *v, mps_real *dndt)
{
    fmps_pair_sums(o, v, &(fmps_sums){.dndt = dndt});
}

void fmps_predict_velocity(const fmps_opts *o, const fmps_view *v, mps_real dt, mps_real *lapu)
{
    fmps_pair_sums(o, v, &(fmps_sums){.lapu = lapu});
#pragma omp parallel for schedule(static) if (v->n > FMPS_PAR_MIN)
    for (size_t i = 0; i < v->n; i++) {
        if (v->role[i] == MPS_ROLE_FLUID)
            fmps_predict_particle(v, dt, lapu, i);
    }
}

/* The sums a pass forms (bits of fmps_pair_sums' want). */
#if defined(__GNUC__)
#define FMPS_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define FMPS_ALWAYS_INLINE inline
#endif
enum { SUM_ND = 1, SUM_DNDT = 2, SUM_VISC = 4, SUM_COEF = 8, SUM_GRADW = 16,
       SUM_MR = 32, /* not a sum: the scene has several diameters (fmps_opts.mr_active) */
       SUM_UNI = 64 /* not a sum: one diameter (fmps_opts.one_diam) and the Wendland kernel */ };

/* Constants of a pair of diameters: d_ij (fmps_dij), its support re_ij (pair_re) and the
 * Laplacian normalisations. A row computes them once for the pairs with d_j = d_i (all of
 * them in a single-resolution scene): the same operations on the same values, so the same
 * bits as per pair. */
typedef struct pair_const {
    mps_real dij, re, re2, inv_re, inv_re2, rmin, rlap, k_visc, k_ppe;
    mps_real vol; /* MR-1: (d_j/D_ij)^2, 1 with multires = off or d_j = D_ij */
} pair_const;

static pair_const pair_consts(const fmps_opts *o, mps_real di, mps_real dj)
{
    pair_const pc;
    pc.dij = fmps_support_d(o, di, dj); /* d_ij, or d_max with multires = common */
    pc.re = o->re_ratio * pc.dij;
    pc.re2 = pc.re * pc.re;
    pc.inv_re = 1.0 / pc.re;
    pc.inv_re2 = pc.inv_re * pc.inv_re;
    pc.rmin = FMPS_R_MIN_FRAC * pc.re; /* the kernel's clamp; Dn/Dt and the gradient skip closer pairs */
    pc.rlap = 1e-3 * pc.dij;           /* the PPE profile's clamp */
    pc.k_visc = o->lap_std_k1 / (pc.dij * pc.dij);
    pc.k_ppe = o->lap_k1 / (pc.dij * pc.dij);
    pc.vol = fmps_vol_share(o, di, dj);
    if (o->mr_active && o->mr_vref2 > 0.0) {
        /* MR-4: row i of the PPE times d_i^2/d_min^2, with the pair's volume share
         * (d_j/D_ij)^2: d_i^2 d_j^2 / (D_ij^2 d_min^2), the same for (i, j) and (j, i), so the
         * matrix stays symmetric; exactly 1 when d_i = d_j = d_min. */
        pc.k_ppe *= (di * di) * (dj * dj) / ((pc.dij * pc.dij) * o->mr_vref2);
    }
    return pc;
}

/* Kernel values of one pair inside the support: w (number density, viscosity, gradient),
 * w'/r (Dn/Dt) and the PPE profile h. Both clamps are inactive for all but coincident pairs,
 * and then q = r / re is shared by the three. */
typedef struct pair_k {
    mps_real w, dwr, h;
} pair_k;

/* The Wendland kernel of mps_kernel_w / mps_kernel_dw and hl_profile from q = r / re_ij
 * without a division per pair (q = r * (1/re), and w'/r = -20 (1-q)^3 / re^2 as w' =
 * -20 q (1-q)^3 / re): the same values to a few units of the last place
 * (test_fmps_numerics compares them). The divider (and sqrt) bound these loops. */
static FMPS_ALWAYS_INLINE pair_k wendland_q(const fmps_opts *o, mps_real r, const pair_const *pc, bool want_dw,
                                            bool want_h)
{
    pair_k pk;
    mps_real q = r * pc->inv_re, a = 1.0 - q, a2 = a * a, a3 = a2 * a;
    pk.w = a2 * a2 * (1.0 + 4.0 * q);
    pk.dwr = want_dw ? -20.0 * a3 * pc->inv_re2 : 0.0;
    pk.h = want_h ? (o->laplacian == FMPS_LAP_HL ? 20.0 * a3 : pk.w) : 0.0;
    return pk;
}

static FMPS_ALWAYS_INLINE pair_k pair_kernels(const fmps_opts *o, mps_real r, const pair_const *pc, bool want_dw,
                                              bool want_h)
{
    mps_real re = pc->re, rmin = pc->rmin, rlap = pc->rlap;
    pair_k pk = {0.0, 0.0, 0.0};
    if (r >= rmin && r >= rlap) {
        if (o->kernel == MPS_KERNEL_WENDLAND)
            return wendland_q(o, r, pc, want_dw, want_h);
        pk.w = mps_kernel_w(o->kernel, r, re);
        if (want_dw)
            pk.dwr = mps_kernel_dw(o->kernel, r, re) / r;
        if (want_h)
            pk.h = fmps_lap_weight(o, r, re);
        return pk;
    }
    pk.w = mps_kernel_w(o->kernel, r > rmin ? r : rmin, re);
    if (want_dw && r >= rmin)
        pk.dwr = mps_kernel_dw(o->kernel, r, re) / r;
    if (want_h)
        pk.h = fmps_lap_weight(o, r > rlap ? r : rlap, re);
    return pk;
}

/* Entries of a row that forms no sums (a dummy particle's): no PPE pair, no gradient pair. */
static void pair_row_empty(const fmps_sums *out, mps_index k0, mps_index k1)
{
    for (mps_index k = k0; k < k1; k++) {
        if (out->coef)
            out->coef[k] = -1.0;
        if (out->grad_w)
            out->grad_w[k] = 0.0;
    }
}

/* Row i of the sums in want (see fmps_sums; the formulas are those of KG2009 for Dn/Dt,
 * Eq. 3's viscous term and the PPE coefficient of fmps_ppe.c). Inlined with a constant
 * want for the plugin's passes, so that each loop holds only its own work. */
static FMPS_ALWAYS_INLINE void pair_row(const fmps_opts *o, const fmps_view *v, const fmps_sums *out, size_t i, unsigned want)
{
    const mps_index k0 = v->nl->start[i], k1 = v->nl->start[i + 1], *ix = v->nl->idx;
    const mps_real *pos = v->pos, *vel = v->vel, *diam = v->diam;
    const int32_t *role = v->role;
    int32_t role_i = role[i];
    bool visc = (want & SUM_VISC) && role_i == MPS_ROLE_FLUID, prow = fmps_carries_pressure(role_i);
    bool want_dw = want & SUM_DNDT, want_h = want & SUM_COEF, need_pj = want & (SUM_VISC | SUM_COEF | SUM_GRADW);
    /* Dn/Dt of a structure particle counts its fluid and wall neighbours only: the relative
     * velocity of two structure particles is the structure's own elastic deformation, not a
     * compression of the water, and as a PPE source (Eq. 4) it made pressure out of the
     * solid's particle-scale vibration, which the coupling's load fed back into it (elastic
     * wedge at delta/d0 = 8: |p| 470 MPa from 1.8 ms, docs/validation-wedge.md). A rigid
     * structure, like a wall, has no such relative velocity: nothing changes for it. */
    bool solid_i = role_i == MPS_ROLE_SOLID;
    const bool mr = want & SUM_MR; /* volume shares and row constants (MR-1, MR-3) */
    double *restrict coef = out->coef; /* the outputs alias no input */
    mps_real *restrict grad_w = out->grad_w;
    const bool uni = want & SUM_UNI; /* every pair is a `same` pair and the kernel Wendland's */
    if (want & SUM_VISC)
        out->lapu[2 * i] = out->lapu[2 * i + 1] = 0.0;
    if (role_i == MPS_ROLE_DUMMY) { /* dummies only complete their neighbours' sums */
        if (out->nd)
            out->nd[i] = 0.0;
        if (out->count)
            out->count[i] = 0.0;
        if (want & SUM_DNDT)
            out->dndt[i] = 0.0;
        pair_row_empty(out, k0, k1);
        return;
    }
    mps_real xi = pos[2 * i], yi = pos[2 * i + 1], ui = vel[2 * i], vi = vel[2 * i + 1], di = diam[i];
    const pair_const same = pair_consts(o, di, di);
    const mps_real rclamp = same.rmin > same.rlap ? same.rmin : same.rlap; /* pair_kernels' clamps */
    mps_real s = 0, c = 0, sdn = 0, sx = 0, sy = 0;
    for (mps_index k = k0; k < k1; k++) {
        size_t j = (size_t)ix[k];
        mps_real dx = pos[2 * j] - xi, dy = pos[2 * j + 1] - yi, r2 = dx * dx + dy * dy, r = sqrt(r2);
        pair_const other;
        const pair_const *pc = &same;
        if (!uni && diam[j] != di) {
            other = pair_consts(o, di, diam[j]);
            pc = &other;
        }
        bool pj = need_pj && fmps_carries_pressure(role[j]);
        /* a PPE pair needs r^2 < re^2 (its support test) and gets 0 where r >= re */
        bool ppe_pair = prow && pj && r2 < pc->re2;
        if (r >= pc->re) {
            if (want & SUM_COEF)
                coef[k] = ppe_pair ? 0.0 : -1.0;
            if (want & SUM_GRADW)
                grad_w[k] = 0.0;
            continue;
        }
        /* outside the clamps pair_kernels is wendland_q: called directly, the same bits */
        pair_k pk = uni && r >= rclamp ? wendland_q(o, r, &same, want_dw, want_h) : pair_kernels(o, r, pc, want_dw, want_h);
        bool apart = r >= pc->rmin; /* operators that divide by r skip the rest */
        if (mr && pc->vol != 1.0) { /* MR-1: a neighbour counts with its volume share */
            pk.w *= pc->vol;
            pk.dwr *= pc->vol;
        }
        s += pk.w;
        c += mr ? pc->vol : 1.0;
        if (want_dw && apart && !(solid_i && role[j] == MPS_ROLE_SOLID)) {
            mps_real du = vel[2 * j] - ui, dv = vel[2 * j + 1] - vi;
            /* d/dt w(|r_ij|) = w'(r) (r_ij . u_ij)/r: exact time derivative of n_i (KG2009). */
            sdn += pk.dwr * (dx * du + dy * dv);
        }
        if (visc && pj) {
            /* Standard MPS Laplacian 2D/(lambda0 n0) sum (u_j - u_i) w (Eq. 3's viscous term). */
            mps_real a = pc->k_visc * pk.w;
            sx += a * (vel[2 * j] - ui);
            sy += a * (vel[2 * j + 1] - vi);
        }
        if (want & SUM_COEF)
            coef[k] = ppe_pair ? pc->k_ppe * pk.h : -1.0;
        if (want & SUM_GRADW)
            grad_w[k] = pj && apart ? pk.w : 0.0;
    }
    const fmps_mr_row *row = mr && o->mr_nrows ? fmps_mr_row_of(o, di) : NULL;
    if (row) { /* MR-3: onto the reference lattice's constants */
        s *= row->nd;
        c *= row->count;
        sdn *= row->div;
        sx *= row->visc;
        sy *= row->visc;
    }
    if (out->nd)
        out->nd[i] = s;
    if (out->count)
        out->count[i] = c;
    if (want & SUM_DNDT)
        out->dndt[i] = sdn;
    if (visc) {
        out->lapu[2 * i] = o->nu * sx;
        out->lapu[2 * i + 1] = o->nu * sy;
    }
}

/* The plugin's passes get loops of their own (constant want); other mixes share one. */
#define PASS_K (SUM_ND | SUM_DNDT | SUM_VISC)               /* r^k with ECS */
#define PASS_STAR_HS (SUM_ND | SUM_DNDT | SUM_COEF | SUM_GRADW) /* r* with the HS source */
#define PASS_STAR_STD (SUM_ND | SUM_COEF | SUM_GRADW)        /* r* with the standard source */

static void pair_row_of(const fmps_opts *o, const fmps_view *v, const fmps_sums *out, size_t i, unsigned want)
{
    switch (want) {
    case PASS_K:
        pair_row(o, v, out, i, PASS_K);
        break;
    case PASS_K | SUM_UNI: /* the passes of a single-resolution Wendland scene */
        pair_row(o, v, out, i, PASS_K | SUM_UNI);
        break;
    case PASS_STAR_HS | SUM_UNI:
        pair_row(o, v, out, i, PASS_STAR_HS | SUM_UNI);
        break;
    case SUM_VISC:
        pair_row(o, v, out, i, SUM_VISC);
        break;
    case PASS_STAR_HS:
        pair_row(o, v, out, i, PASS_STAR_HS);
        break;
    case PASS_STAR_STD:
        pair_row(o, v, out, i, PASS_STAR_STD);
        break;
    case PASS_K | SUM_MR: /* the same passes in a multi-resolution scene */
        pair_row(o, v, out, i, PASS_K | SUM_MR);
        break;
    case PASS_STAR_HS | SUM_MR:
        pair_row(o, v, out, i, PASS_STAR_HS | SUM_MR);
        break;
    case PASS_STAR_STD | SUM_MR:
        pair_row(o, v, out, i, PASS_STAR_STD | SUM_MR);
        break;
    default:
        pair_row(o, v, out, i, want);
    }
}

void fmps_pair_sums(const fmps_opts *o, const fmps_view *v, const fmps_sums *out)
{
    /* lapu of a fluid without viscosity is 0: formed by the visc test of pair_row */
    unsigned want = (out->nd || out->count ? SUM_ND : 0u) | (out->dndt ? SUM_DNDT : 0u) |
                    (out->lapu ? SUM_VISC : 0u) | (out->coef ? SUM_COEF : 0u) | (out->grad_w ? SUM_GRADW : 0u);
    if (!(o->nu > 0.0) && (want & SUM_VISC)) {
        for (size_t i = 0; i < 2 * v->n; i++)
            out->lapu[i] = 0.0;
        want &= ~(unsigned)SUM_VISC;
    }
    if (!want)
        return;
    if (o->mr_active)
        want |= SUM_MR;
    else if (o->one_diam && o->kernel == MPS_KERNEL_WENDLAND) /* every pair takes its row's constants */
        want |= SUM_UNI;
#pragma omp parallel if (v->n > FMPS_PAR_MIN)
    {
        size_t lo, hi;
        fmps_thread_rows(v, &lo, &hi); /* BALANCED_ROWS */
        for (size_t i = lo; i < hi; i++)
            pair_row_of(o, v, out, i, want);
    }
}

void fmps_thread_rows(const fmps_view *v, size_t *lo, size_t *hi)
{
    size_t t = (size_t)omp_get_thread_num(), nt = (size_t)omp_get_num_threads();
    size_t fb = v->fluid_begin, nf = v->fluid_end - v->fluid_begin;
    *lo = 0;
    *hi = v->n;
    if (nt <= 1)
        return;
    if (nf < nt) { /* no fluid to share: even index ranges */
        *lo = v->n * t / nt;
        *hi = v->n * (t + 1) / nt;
        return;
    }
    if (t > 0)
        *lo = fb + nf * t / nt;
    if (t + 1 < nt)
        *hi = fb + nf * (t + 1) / nt;
}

/* Standard MPS gradient: (D/n0) sum (p_j - p_hat) r_ij w / r^2, p_hat = min p over i and its
 * pressure-carrying neighbours (Koshizuka & Oka 1996: keeps the pair force repulsive). */
static void grad_standard(const fmps_opts *o, const fmps_view *v, const mps_real *p, size_t i, mps_real g[2])
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real phat = p[i];
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        if (fmps_carries_pressure(v->role[j]))
            phat = fmin(phat, p[j]);
    }
    mps_real gx = 0, gy = 0;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        if (!fmps_carries_pressure(v->role[j]))
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real r2 = dx * dx + dy * dy, re = pair_re(o, fmps_support_d(o, v->diam[i], v->diam[j])), r = sqrt(r2);
        if (r >= re || r < FMPS_R_MIN_FRAC * re)
            continue;
        mps_real w = mps_kernel_w(o->kernel, r, re) * fmps_vol_share(o, v->diam[i], v->diam[j]); /* MR-3 */
        mps_real a = (p[j] - phat) * w / r2;
        gx += a * dx;
        gy += a * dy;
    }
    const fmps_mr_row *mr = fmps_mr_row_of(o, v->diam[i]);
    mps_real k = FMPS_DIM / o->n0 * (mr ? mr->nd : 1.0); /* MR-3: D/n0 of the row's own lattice */
    g[0] = k * gx;
    g[1] = k * gy;
}

/* Relative determinant of V_i sum r (x) r w / r^2 below which C_i is not trusted
 * (a full lattice gives 1/4; a particle with neighbours on one side only tends to 0). */
#define FMPS_GC_MIN_DET (0.1 * 0.25)

/* GC (Eq. 5-6): sum (p_j - p_i) C_i r_ij w / r^2 with C_i the inverse of the
 * corrective matrix M_i = sum r (x) r w / r^2. Eq. 5-6 write the prefactor as
 * (D/n0) (1/D) (V_i M_i)^-1 = (n_i/n0) M_i^-1; we use n_i in place of n0 (equal on a
 * full support), which keeps the gradient exact for linear p also where the support
 * is truncated (free surface) — the point of GC. Falls back to the standard
 * gradient where M_i is ill-conditioned (isolated or one-dimensional neighbourhoods),
 * and, with gc_wall = standard, for fluid particles with a dummy particle and no solid
 * particle in their support (the first fluid row over a wall of one pressure-carrying
 * layer). Dummies carry no pressure, so there C_i is built from the one-sided stencil of
 * fluid + one wall layer, and the (p_j - p_i) form exerts no repulsion from the wall: in
 * the still-water tank the first fluid row sank to 0.8 d0 above the wall layer and the
 * rows above it thinned to n/n0 = 0.91-0.95 (docs/theory-fluid.md). The standard
 * gradient's p_hat keeps the wall repulsive, as without GC. Not the default: it moves
 * the load on a plate clamped into the floor by 0.5-0.7 % (tests/scene/coupling). */
/* A dummy particle in the support of i, and no solid one (see grad_gc). */
static bool beside_fixed_wall(const fmps_opts *o, const fmps_view *v, size_t i)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    bool dummy = false;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        if (v->role[j] != MPS_ROLE_DUMMY && v->role[j] != MPS_ROLE_SOLID)
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real re = pair_re(o, fmps_support_d(o, v->diam[i], v->diam[j]));
        if (dx * dx + dy * dy >= re * re)
            continue;
        if (v->role[j] == MPS_ROLE_SOLID)
            return false;
        dummy = true;
    }
    return dummy;
}

/* Weight w(r_ij) of a pair the gradient sums (j carries pressure, FMPS_R_MIN_FRAC re <= r < re),
 * 0 for the others; from the view's grad_w when it has one. */
static mps_real grad_weight(const fmps_opts *o, const fmps_view *v, size_t i, mps_index k, mps_real r2)
{
    if (v->grad_w)
        return v->grad_w[k];
    size_t j = (size_t)v->nl->idx[k];
    if (!fmps_carries_pressure(v->role[j]))
        return 0.0;
    mps_real re = pair_re(o, fmps_support_d(o, v->diam[i], v->diam[j])), r = sqrt(r2);
    if (r >= re || r < FMPS_R_MIN_FRAC * re)
        return 0.0;
    return mps_kernel_w(o->kernel, r, re) * fmps_vol_share(o, v->diam[i], v->diam[j]); /* MR-3 */
}

static void grad_gc(const fmps_opts *o, const fmps_view *v, const mps_real *p, size_t i, mps_real g[2])
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real sw = 0, mxx = 0, mxy = 0, myy = 0, bx = 0, by = 0, pref = p[i];
    if (o->gc_wall == FMPS_GC_WALL_STANDARD && v->role[i] == MPS_ROLE_FLUID && beside_fixed_wall(o, v, i)) {
        grad_standard(o, v, p, i, g); /* see the comment above: no GC next to a fixed wall */
        return;
    }
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real r2 = dx * dx + dy * dy, w = grad_weight(o, v, i, k, r2);
        if (w == 0.0) /* a pair inside the support has w > 0 (or adds only zeros) */
            continue;
        mps_real a = w / r2;
        sw += w;
        mxx += a * dx * dx;
        mxy += a * dx * dy;
        myy += a * dy * dy;
        bx += (p[j] - pref) * a * dx;
        by += (p[j] - pref) * a * dy;
    }
    if (sw <= 0.0) {
        g[0] = g[1] = 0.0;
        return;
    }
    mps_real det = mxx * myy - mxy * mxy, vi = 1.0 / sw;
    if (det * vi * vi < FMPS_GC_MIN_DET) {
        grad_standard(o, v, p, i, g);
        return;
    }
    mps_real s = 1.0 / det; /* M^-1 = adj(M)/det */
    g[0] = s * (myy * bx - mxy * by);
    g[1] = s * (-mxy * bx + mxx * by);
}

void fmps_grad_p(const fmps_opts *o, const fmps_view *v, const mps_real *p, size_t i, mps_real g[2])
{
    if (o->gradient == FMPS_GRAD_GC)
        grad_gc(o, v, p, i, g);
    else
        grad_standard(o, v, p, i, g);
}

/* Share of the separation a pair's particle i takes: rho_j/(rho_i + rho_j) (Eq. 7);
 * walls and dummies do not move, so a fluid particle takes all of it. */
static mps_real ds_share(const fmps_view *v, size_t i, size_t j)
{
    if (v->role[j] == MPS_ROLE_WALL || v->role[j] == MPS_ROLE_DUMMY)
        return 1.0;
    mps_real ri = v->mass[i] / (v->diam[i] * v->diam[i]), rj = v->mass[j] / (v->diam[j] * v->diam[j]);
    return rj / (ri + rj);
}

/* Whether some pair of i may be closer than its DS range alpha_ds d_ij: squared distances
 * only, with a margin of 1e-9 for the rounding of the square root the exact test takes. Most
 * particles have no such pair, and their DS increment is 0 without the kernel sum. */
static bool ds_candidate(const fmps_opts *o, const fmps_view *v, size_t i)
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real xi = v->pos[2 * i], yi = v->pos[2 * i + 1], scale = o->alpha_ds * o->alpha_ds * (1.0 + 1e-9);
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        mps_real dx = v->pos[2 * j] - xi, dy = v->pos[2 * j + 1] - yi, dij = fmps_dij(v, i, j);
        if (dx * dx + dy * dy < scale * dij * dij)
            return true;
    }
    return false;
}

void fmps_ds_dvel(const fmps_opts *o, const fmps_view *v, const mps_real *pos_k, mps_real dt, size_t i,
                  mps_real du[2])
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    mps_real sw = 0, fx = 0, fy = 0;
    du[0] = du[1] = 0.0;
    if (!ds_candidate(o, v, i))
        return; /* fx = fy = 0 below: du stays 0 */
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real dij = fmps_dij(v, i, j), re = pair_re(o, fmps_support_d(o, v->diam[i], v->diam[j]));
        mps_real r = sqrt(dx * dx + dy * dy);
        if (r >= re)
            continue;
        mps_real rmin = FMPS_R_MIN_FRAC * re;
        /* MR-5: DS's weights carry the volume share as the other sums (A_DS = V_i sum F w) */
        mps_real w = mps_kernel_w(o->kernel, r > rmin ? r : rmin, re) * fmps_vol_share(o, v->diam[i], v->diam[j]);
        sw += w;
        mps_real dsr = o->alpha_ds * dij; /* Eq. 7: d_ij = alpha_DS (d_i + d_j)/2 */
        if (r >= dsr)
            continue;
        /* Split r*_ij into parts parallel and normal to the pair direction at the
         * start of the step; Pi moves the pair apart along it until |r*| = d_ij. */
        mps_real ex = pos_k[2 * j] - pos_k[2 * i], ey = pos_k[2 * j + 1] - pos_k[2 * i + 1];
        mps_real el = sqrt(ex * ex + ey * ey);
        if (el < FMPS_R_MIN_FRAC * re) {
            ex = dx;
            ey = dy;
            el = r;
        }
        if (el < FMPS_R_MIN_FRAC * re)
            continue; /* coincident at both times: no direction to push along */
        ex /= el;
        ey /= el;
        mps_real par = dx * ex + dy * ey, perp2 = r * r - par * par;
        perp2 = perp2 > 0.0 ? perp2 : 0.0; /* fmax(0, .) without the libm call */
        mps_real reach2 = dsr * dsr - perp2;
        mps_real gap = sqrt(reach2 > 0.0 ? reach2 : 0.0) - fabs(par);
        if (gap <= 0.0)
            continue;
        /* Pi_ij dt^2 = share * gap: the velocity that closes the gap in one step, pushing i
         * away from j (the sign is the repulsive one). */
        mps_real a = ds_share(v, i, j) * gap / dt * w;
        mps_real sgn = par >= 0 ? 1.0 : -1.0;
        fx -= a * sgn * ex;
        fy -= a * sgn * ey;
    }
    if (sw > 0) {
        du[0] = fx / sw; /* A_DS = V_i sum F w, V_i = 1/sum w */
        du[1] = fy / sw;
    }
}

/* Velocity change of fluid particle i from its collisions (see fmps_collision). The
 * pair impulse is computed from both sides with the same pre-collision velocities, so
 * it is equal and opposite and the result does not depend on the loop order. */
static void collision_dvel(const fmps_opts *o, const fmps_view *v, size_t i, mps_real du[2])
{
    const mps_index *st = v->nl->start, *ix = v->nl->idx;
    du[0] = du[1] = 0.0;
    for (mps_index k = st[i]; k < st[i + 1]; k++) {
        size_t j = (size_t)ix[k];
        if (j == i)
            continue;
        mps_real dx = v->pos[2 * j] - v->pos[2 * i], dy = v->pos[2 * j + 1] - v->pos[2 * i + 1];
        mps_real dij = fmps_dij(v, i, j), r = sqrt(dx * dx + dy * dy), rc = o->collision_dist * dij;
        if (r >= rc || r < FMPS_R_MIN_FRAC * dij)
            continue;
        mps_real ex = dx / r, ey = dy / r;
        mps_real un = (v->vel[2 * j] - v->vel[2 * i]) * ex + (v->vel[2 * j + 1] - v->vel[2 * i + 1]) * ey;
        if (un >= 0.0)
            continue; /* separating already */
        /* m_j/(m_i + m_j) of the pair's impulse; a boundary particle is infinitely heavy. */
        mps_real share = v->role[j] == MPS_ROLE_FLUID ? v->mass[j] / (v->mass[i] + v->mass[j]) : 1.0;
        mps_real a = (1.0 + o->restitution) * share * un; /* < 0: i is pushed away from j */
        du[0] += a * ex;
        du[1] += a * ey;
    }
}

/* u += du, r += dt du for fluid particles (the collision model). */
static void apply_increment(const fmps_view *v, const mps_real *du, mps_real dt)
{
#pragma omp parallel for schedule(static) if (v->n > FMPS_PAR_MIN)
    for (size_t i = 0; i < v->n; i++) {
        if (v->role[i] == MPS_ROLE_FLUID)
            fmps_increment_particle(v, du, dt, i);
    }
}

void fmps_collision(const fmps_opts *o, const fmps_view *v, mps_real dt, mps_real *du)
{
#pragma omp parallel for schedule(static) if (v->n > FMPS_PAR_MIN)
    for (size_t i = 0; i < v->n; i++) {
        du[2 * i] = du[2 * i + 1] = 0.0;
        if (v->role[i] == MPS_ROLE_FLUID)
            collision_dvel(o, v, i, &du[2 * i]);
    }
    apply_increment(v, du, dt);
}
