/* mpsfsi — the "solid.model" service: how solid integrators talk to the
 * elastic solid model without calling the plugin directly.
 *
 * All arrays cover the solid block only, in store order: entry k is particle
 * role_begin[MPS_ROLE_SOLID] + k; positions/velocities interleaved [2*ns].
 * An integrator with no model registered integrates free particles
 * (acceleration = acc + coupling load only). */
#ifndef MPSFSI_SOLID_H
#define MPSFSI_SOLID_H

#include "mpsfsi/core.h"
#include "mpsfsi/particles.h"
#include "mpsfsi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MPS_SERVICE_SOLID_MODEL "solid.model"
/* Field the coupling writes: fluid load on solid particles as acceleration [m/s^2]
 * (F_{F to S} of Eq. 8), 2 comps, held constant over the solid sub-steps. */
#define MPS_FIELD_ACC_FLUID "acc_fluid"

typedef struct mps_solid_model {
    void *ctx;
    size_t ns; /* solid particles */
    /* Internal (elastic) acceleration at the given state, written to acc[2*ns]. */
    mps_status (*accel)(void *ctx, mps_core *core, mps_real t, const mps_real *pos,
                        const mps_real *vel, mps_real *acc);
    /* Optional: sparse Jacobian d(acc)/d(pos) in CSC (2ns x 2ns): fill colptr/rowidx/values
     * (allocated with mps_alloc by the model, owned by the caller afterwards). NULL if not offered. */
    mps_status (*jacobian)(void *ctx, mps_core *core, mps_real t, const mps_real *pos,
                           mps_index **colptr, mps_index **rowidx, mps_real **values);
    /* Boundary conditions: overwrite constrained positions/velocities at time t. */
    mps_status (*constrain)(void *ctx, mps_core *core, mps_real t, mps_real *pos, mps_real *vel);
    /* Which DOFs are constrained: mask[2*ns], 1 = prescribed (for implicit solvers). */
    const uint8_t *(*constrained_mask)(void *ctx);
    /* Stable explicit step of the elastic model [s] (CFL on the P-wave speed). */
    mps_real (*dt_stable)(void *ctx, mps_core *core);
    /* Update derived output fields (strain, stress, von Mises) at the current state. */
    mps_status (*update_outputs)(void *ctx, mps_core *core);
    /* Optional: d(acc)/d(vel) of velocity-dependent internal forces (numerical
     * damping) at pos, in CSC with the same colptr/rowidx as jacobian() at the
     * same pos, so that implicit integrators can combine the two entrywise.
     * Sets all three to NULL when accel does not depend on vel. NULL if not offered. */
    mps_status (*jacobian_vel)(void *ctx, mps_core *core, mps_real t, const mps_real *pos,
                               mps_index **colptr, mps_index **rowidx, mps_real **values);
} mps_solid_model;

/* The external load on the solid block for one outer step, the same for every
 * integrator: aext[2*ns] = acc (effects such as gravity) + acc_fluid (the
 * coupling's F_{F to S}, Eq. 8) when a coupling has created that field. */
static inline void mps_solid_external_load(mps_core *core, size_t first, size_t ns, mps_real *aext)
{
    mps_particles *p = mps_core_particles(core);
    mps_field f = mps_field_find(p, MPS_FIELD_ACC_FLUID);
    const mps_real *acc = mps_field_real(p, MPS_F_ACC) + 2 * first;
    const mps_real *af = f >= 0 ? mps_field_real(p, f) + 2 * first : NULL;
    for (size_t k = 0; k < 2 * ns; k++)
        aext[k] = acc[k] + (af ? af[k] : 0.0);
}

#ifdef __cplusplus
}
#endif
#endif
