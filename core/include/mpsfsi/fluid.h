/* mpsfsi — the "fluid.ops" service: what the fluid offers to coupling plugins.
 *
 * The fluid treats every solid particle as a moving boundary: it carries a
 * pressure unknown in the PPE, and its velocity enters the PPE source (paper
 * section 2.3). After the PRESSURE stage the "pressure" field holds p^{k+1} on
 * fluid, wall and solid particles; coupling plugins compute the fluid load on
 * the structure from it. */
#ifndef MPSFSI_FLUID_H
#define MPSFSI_FLUID_H

#include "mpsfsi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mps_core mps_core;

#define MPS_SERVICE_FLUID_OPS "fluid.ops"
#define MPS_FIELD_PRESSURE "pressure"         /* [Pa], 1 comp, on all particles */
#define MPS_FIELD_FREE_SURFACE "free_surface" /* int, 1 = Dirichlet p = 0 this step */

typedef struct mps_fluid_ops {
    void *ctx;
    mps_real rho;    /* fluid density [kg/m^3] */
    mps_real re;     /* influence radius [m] */
    /* <grad p>_i with the fluid's own gradient model (Eq. 5-7 with the scheme
     * keys in force: GC, DS, p_hat), at the current positions, summing over all
     * neighbours j that carry pressure (fluid, wall, solid). */
    mps_status (*pressure_gradient)(void *ctx, mps_core *core, mps_index i, mps_real grad[2]);
    /* Number density n_i and n0 of particle i (for interface diagnostics). */
    mps_real (*number_density)(void *ctx, mps_core *core, mps_index i);
    mps_real n0;
} mps_fluid_ops;

#ifdef __cplusplus
}
#endif
#endif
