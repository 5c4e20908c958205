/* A mock "solid.model" for the integrator unit tests: particles joined by
 * linear springs (acceleration = -K (x - X), K given per unit mass), plus an
 * optional cubic (Duffing) term -eps (x - X)^3 per DOF, plus clamped DOFs.
 * Closed-form solutions exist for the linear cases (normal modes). */
#ifndef MOCK_MODEL_H
#define MOCK_MODEL_H

#include "mpsfsi/solid.h"

typedef struct mock_model {
    mps_solid_model iface;
    size_t n;           /* DOFs = 2 ns */
    mps_real *X;        /* reference positions [n] */
    mps_real *K;        /* dense stiffness per unit mass [n*n], row-major */
    mps_real eps;       /* cubic coefficient [1/(m^2 s^2)] */
    uint8_t *mask;      /* clamped DOFs [n] */
    long accel_calls, jac_calls;
} mock_model;

mock_model *mock_create(size_t ns);
void mock_destroy(mock_model *m);
/* Spring of stiffness w2 (= k/m, [1/s^2]) between DOFs a and b (b < 0: to the reference point). */
void mock_spring(mock_model *m, int a, int b, double w2);
/* Hide the Jacobian (for the "model offers none" paths). */
void mock_without_jacobian(mock_model *m);

#endif
