/* integrator.newmark — the numerical kernel: one implicit Newmark-beta step of
 * the solid block, Newton iterations on the end-of-step positions, sparse
 * linear solves with SuiteSparse KLU. Independent of the core's run loop so the
 * unit tests drive it with a mock "solid.model" (core may be NULL there). */
#ifndef MPS_NEWMARK_H
#define MPS_NEWMARK_H

#include <stdbool.h>

#include "mpsfsi/solid.h"
#include "mpsfsi/types.h"

typedef struct nm_params {
    double beta, gamma;  /* Newmark parameters; average acceleration: 1/4, 1/2 */
    double tol;          /* Newton: converged when the position residual < tol * length */
    double length;       /* length scale of tol [m] (the particle spacing d0) */
    int max_iter;        /* Newton iterations allowed per step */
    bool modified;       /* true: Jacobian once per step, refreshed when the residual falls < 2x per
                          * iteration (modified Newton); false: every iteration */
} nm_params;

typedef struct nm_stats {
    int newton_iter;     /* linear solves in the last step */
    int jac_evals;       /* model Jacobian evaluations in the last step */
    double residual;     /* final scaled residual [m] */
    double linsolve_s;   /* wall time in KLU (analyze, factor, solve) in the last step [s] */
    double jacobian_s;   /* wall time in the model's Jacobian in the last step [s] */
} nm_stats;

typedef struct nm_solver nm_solver;

/* Ranges that keep Newmark unconditionally stable for linear problems
 * (Hughes 1987, sec. 9.1): gamma >= 1/2 and 2 beta >= gamma. Fills why. */
mps_status nm_params_check(const nm_params *p, char *why, size_t why_len);

/* model may be NULL (free particles: acceleration = aext only). A model must
 * offer a Jacobian (MPS_ERR_INPUT otherwise, with what to use instead). */
mps_status nm_create(const nm_params *p, size_t ns, const mps_solid_model *model, nm_solver **out,
                     mps_err *e);
void nm_destroy(nm_solver **s);

/* Advance pos/vel (solid block, interleaved, 2*ns each) from t to t + dt with
 * the external acceleration aext[2*ns] held constant. Newton failure:
 * MPS_ERR_NUMERIC with a diagnosis in e. */
mps_status nm_step(nm_solver *s, mps_core *core, mps_real t, mps_real dt, mps_real *pos,
                   mps_real *vel, const mps_real *aext, nm_stats *st, mps_err *e);

#endif
