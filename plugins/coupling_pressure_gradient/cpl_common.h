/* Shared by the two coupling plugins (coupling.pressure_gradient and
 * coupling.pressure_integration): scene checks, the acc_fluid field, the
 * interpenetration diagnosis and the schema keys that control it.
 *
 * Both plugins compute a load per solid particle as an ACCELERATION
 * (F_{F to S} of Eq. 8) into a private buffer while the pressure of this step
 * is known, and copy it into acc_fluid at the COUPLE stage, where the solid
 * integrators pick it up and hold it constant over their sub-steps. */
#ifndef CPL_COMMON_H
#define CPL_COMMON_H

#include "mpsfsi/mpsfsi.h"

/* Schema entries every coupling plugin offers (spliced into each schema). */
#define CPL_COMMON_PARAMS                                                                                         \
    {"ds_reaction", MPS_PARAM_BOOL, "true", 0, 0, MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX, NULL, 0, NULL,             \
     "Give the structure the reaction of the fluid's DS repulsion (Eq. 7) from structure particles, so that "    \
     "fluid and structure exchange equal and opposite momentum. Needs [fluid] ds = true to have any effect."},   \
    {"relaxation", MPS_PARAM_REAL, "1", 0, 1, MPS_PARAM_MIN_OPEN, NULL, 0, "",                                      \
     "Load written at COUPLE = relaxation * this step's load + (1 - relaxation) * the previous one (1: no "        \
     "filter). Below 1 it damps step-to-step pressure noise at a lag of about dt (1 - relaxation)/relaxation."},   \
    {"relaxation_time", MPS_PARAM_REAL, "0", 0, 1, 0, NULL, 0, "s",                                                \
     "The same filter by its time constant tau (0: off, relaxation decides): this step's load has the weight "    \
     "1 - exp(-dt/tau), so the lag is tau whatever the step. A per-step relaxation filters less in time as the "  \
     "step shrinks; on the elastic wedge at dt_max 1.25e-6 s relaxation = 0.5 let the load diverge and 0.1 held "  \
     "it (docs/theory-coupling.md section 11). Leave relaxation at 1 when this is set."},                         \
    {"boundary_pressure", MPS_PARAM_CHOICE, "extrapolated", 0, 0, 0, "extrapolated|ppe|max", 0, NULL,                     \
     "Pressure of structure particles that the fluid's correction sees: 'ppe' keeps the PPE's value; "           \
     "'extrapolated' replaces it by the fluid's pressure carried to the particle hydrostatically (Adami et al. "  \
     "2012), 0 where no fluid is within reach; 'max' takes the larger of the two, so that a dry face behind a "   \
     "thin structure cannot pull the wetted side's pressure down (docs/theory-coupling.md). pressure_gradient's "  \
     "load reads them only with its load_pressure = boundary (default: the PPE's values)."},                     \
    {"check_penetration", MPS_PARAM_BOOL, "true", 0, 0, MPS_PARAM_NO_MIN | MPS_PARAM_NO_MAX, NULL, 0, NULL,       \
     "Stop the run (exit 1, last good state saved) when a fluid particle is found inside the structure."},       \
    {"penetration_distance", MPS_PARAM_REAL, "0.5", 0.05, 1.0, 0, NULL, 0, "",                                   \
     "A fluid particle closer to a solid particle than this fraction of their mean diameter is inside the "      \
     "structure (the fluid's DS keeps pairs at >= alpha_ds of their mean diameter)."},                               \
    {"inside_fraction", MPS_PARAM_REAL, "0.8", 0.5, 1.0, MPS_PARAM_MAX_OPEN, NULL, 0, "",                        \
     "A fluid particle around which the structure's particles give more than this share of a full lattice's "   \
     "kernel weight, and whose centre lies behind the face at its nearest structure particle, is inside the "     \
     "structure (next to a flat wetted face: about 0.3; a lone spray particle pressed against a face can exceed " \
     "1 while outside, hence the face test)."},                                                                 \
    {"added_mass", MPS_PARAM_CHOICE, "none", 0, 0, 0, "none|aitken", 0, NULL,                                   \
     "Added-mass stabilisation of the staggered coupling. none: the explicit scheme (load of this step's "       \
     "pressure, held over the solid step). aitken: interface sub-iterations with Aitken dynamic relaxation "      \
     "(Kuttler & Wall 2008): PRESSURE to SOLID are repeated within the step, the PPE seeing the relaxed "         \
     "structure velocity (aitken_interface), until it agrees with the solid's to aitken_tolerance; with any "    \
     "integrator (load = held). docs/theory-coupling.md section 10."},                                            \
    {"aitken_max_iterations", MPS_PARAM_INT, "10", 2, 100, 0, NULL, 0, "",                                        \
     "added_mass = aitken: most fluid-solid passes per step (the last one is kept, converged or not)."},        \
    {"aitken_tolerance", MPS_PARAM_REAL, "1e-2", 0, 1, MPS_PARAM_MIN_OPEN, NULL, 0, "",                          \
     "added_mass = aitken: converged when |u_solid - u_interface| <= tolerance x |u_solid - u_start| over the "   \
     "structure (the residual relative to the step's velocity change, i.e. to the acceleration)."},            \
    {"aitken_interface", MPS_PARAM_CHOICE, "mean", 0, 0, 0, "mean|end", 0, NULL,                                 \
     "added_mass = aitken: the structure velocity that the PPE sees, iterated to the fixed point. mean: the "    \
     "structure's mean velocity over the step, (x^{n+1} - x^n)/dt, so that fluid and structure move by the same " \
     "displacement; end: its end-of-step velocity u^{n+1}, unstable with the sub-cycled symplectic and the "     \
     "arkode integrators for structure modes that oscillate within a fluid step (stable with newmark only). "     \
     "docs/theory-coupling.md section 10."},                                                                      \
    {"aitken_initial_omega", MPS_PARAM_REAL, "0.5", 0, 1, MPS_PARAM_MIN_OPEN, NULL, 0, "",                       \
     "added_mass = aitken: relaxation of the first sub-iteration of each step (Aitken's omega after it)."}

typedef struct cpl_common {
    const mps_fluid_ops *ops;
    mps_field f_load;       /* acc_fluid */
    mps_field f_p;          /* pressure */
    size_t s0, ns;          /* solid block */
    mps_real *load;         /* [2 ns] acceleration computed this step */
    mps_real *pext;         /* [ns] extrapolated boundary pressure (scratch) */
    mps_real *prev;         /* [2 ns] load written at the previous COUPLE (relaxation) */
    mps_real relax;
    mps_real relax_time; /* [s] time constant of the load filter, 0: per-step relax */
    bool have_prev;
    bool ds_reaction;       /* rebuild the DS reaction (needs the fluid's ds keys) */
    mps_kernel kernel;      /* the fluid's kernel, re ratio and alpha_ds (DS reaction) */
    mps_real re_ratio, alpha_ds;
    mps_real *pos_k;        /* [2n] positions at the start of the step (PREDICT) */
    size_t n;
    int bp_mode;            /* boundary_pressure: 0 extrapolated, 1 ppe, 2 max */
    bool check_penetration;
    mps_real pen_dist, inside_frac;
    mps_real n0w;           /* Wendland n0 of a full lattice (centre excluded) at re_ratio_ops */
    mps_real re_ratio_ops, re_max; /* fluid.ops re over the smallest diameter; largest support */
    mps_real d_min, d_max;  /* smallest (fluid.ops re = re_ratio_ops d_min) and largest diameter */
    int multires;           /* the fluid's multires: 0 off, 1 volume, 2 common, 3 max (MR-6) */
    const char *who;        /* "coupling.pressure_gradient" */
    /* added_mass = aitken */
    bool ait_on, ait_mean;
    int ait_max, iter;
    mps_real ait_tol, ait_omega0, omega;
    mps_real *snap_pos, *snap_vel, *snap_p; /* [2n], [2n], [n] state at the start of PRESSURE */
    mps_real *u_if, *r_prev, *prev_step;   /* [2 ns]: interface velocity, last residual, prev at step start */
    long ait_steps, ait_passes;             /* statistics for the report */
} cpl_common;

/* Validate the scene (a fluid with the fluid.ops service and a structure),
 * register acc_fluid, allocate the load buffer. Bad input: MPS_ERR_INPUT
 * through mps_section_error on the [coupling] section. */
mps_status cpl_common_create(cpl_common *c, mps_core *core, const mps_section *sec, const char *who);
void cpl_common_destroy(cpl_common *c);

/* PREDICT (before the fluid moves): keep r^k for the DS reaction. */
mps_status cpl_keep_positions(cpl_common *c, mps_core *core);
/* Add the reaction of the fluid's DS push (Eq. 7) to the load. */
void cpl_ds_reaction(cpl_common *c, const mps_pview *v, const mps_nlist *nl, mps_real dt);

/* PRESSURE stage, after the solve: boundary_pressure = extrapolated. */
mps_status cpl_extrapolate_pressure(cpl_common *c, mps_core *core);

/* COUPLE stage: acc_fluid = load on solid particles, 0 elsewhere; reports the
 * total force per unit width (coupling_Fx, coupling_Fy) of this step. */
mps_status cpl_write_load(cpl_common *c, mps_core *core);

/* POST_STEP: a fluid particle inside or through the structure stops the run
 * with mps_core_fail_particle (exit 1). */
mps_status cpl_check_penetration(cpl_common *c, mps_core *core);

/* added_mass = aitken: PRESSURE (-100) keeps the state the repeated stages
 * read; SOLID (+10, after the integrator) decides whether to iterate. */
mps_status cpl_iter_begin(cpl_common *c, mps_core *core);
mps_status cpl_iter_end(cpl_common *c, mps_core *core);

/* Checkpoint state beyond fields: the previous load (relaxation). */
mps_status cpl_save(cpl_common *c, mps_blob *b);
mps_status cpl_load(cpl_common *c, mps_blob *b);

/* Outward unit normal n of the open face of solid particle i: from its own
 * body's neighbours (Wendland weights at re), without the part that points into
 * abutting particles of another non-fluid body; false for interior particles (a
 * full lattice: 8 neighbours within 1.5 d) and for faces covered by another body. */
bool cpl_surface_normal(const mps_pview *v, const mps_nlist *nl, mps_real re, size_t i, mps_real n[2]);

/* Density of particle i (mass per unit width / d^2). */
static inline mps_real cpl_rho(const mps_pview *v, size_t i) { return v->mass[i] / (v->diam[i] * v->diam[i]); }
/* The fluid's support diameter of a pair (fmps_support_d): d_max with multires = common,
 * max(d_i, d_j) with max, else (d_i + d_j)/2. */
static inline mps_real cpl_support_d(const cpl_common *c, mps_real di, mps_real dj)
{
    if (c->multires == 2)
        return c->d_max;
    if (c->multires == 3)
        return di > dj ? di : dj;
    return 0.5 * (di + dj);
}
/* MR-6: support of a structure-fluid pair for the coupling's own Shepard sums: fluid.ops re
 * (that of the smallest diameter) with multires = off or where both particles have the
 * smallest diameter, else the fluid's support of the pair. */
static inline mps_real cpl_pair_re(const cpl_common *c, mps_real di, mps_real dj)
{
    if (c->multires == 0 || (di == c->d_min && dj == c->d_min))
        return c->ops->re;
    return c->re_ratio_ops * cpl_support_d(c, di, dj);
}
/* The fluid's volume share of j in a pair weight (fmps_vol_share). */
static inline mps_real cpl_vol_share(const cpl_common *c, mps_real di, mps_real dj)
{
    if (c->multires == 0)
        return 1.0;
    mps_real s = cpl_support_d(c, di, dj);
    if (dj == s)
        return 1.0;
    mps_real q = dj / s;
    return q * q;
}

#endif
