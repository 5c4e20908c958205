/* mpsfsi — weight functions (kernels) shared by every plugin.
 * MPS uses weights unnormalised: number density n_i = sum_j w(r_ij), and every
 * operator divides by n0 of a perfect lattice (mps_kernel_n0). The normalised
 * forms (mps_kernel_w_norm) are used for interpolation at probes. */
#ifndef MPSFSI_KERNELS_H
#define MPSFSI_KERNELS_H

#include "mpsfsi/types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum mps_kernel {
    MPS_KERNEL_WENDLAND = 0, /* 5th-order Wendland (C2): (1-q)^4 (1+4q), q = r/re — the paper's */
    MPS_KERNEL_MPS = 1       /* classic MPS weight re/r - 1 (Koshizuka & Oka 1996) */
} mps_kernel;

/* Unnormalised weight w(r) for support radius re (0 for r >= re). */
static inline mps_real mps_kernel_w(mps_kernel k, mps_real r, mps_real re)
{
    if (r >= re)
        return 0.0;
    if (k == MPS_KERNEL_MPS)
        return r > 0.0 ? re / r - 1.0 : 0.0; /* singular at 0: never evaluated for j == i */
    mps_real q = r / re, a = 1.0 - q, a2 = a * a;
    return a2 * a2 * (1.0 + 4.0 * q);
}

/* dw/dr of the unnormalised weight. */
static inline mps_real mps_kernel_dw(mps_kernel k, mps_real r, mps_real re)
{
    if (r >= re)
        return 0.0;
    if (k == MPS_KERNEL_MPS)
        return r > 0.0 ? -re / (r * r) : 0.0;
    mps_real q = r / re, a = 1.0 - q;
    return -20.0 * q * a * a * a / re; /* d/dq[(1-q)^4(1+4q)] = -20 q (1-q)^3 */
}

/* Normalisation constant so that the 2D integral of c*w over the disc is 1.
 * Wendland: 7/(pi re^2). The MPS weight integrates to pi re^2: 1/(pi re^2). */
mps_real mps_kernel_norm2d(mps_kernel k, mps_real re);

/* Number density n0 of a square lattice of spacing d0 (sum over j != i). */
mps_real mps_kernel_n0(mps_kernel k, mps_real re, mps_real d0);
/* Laplacian coefficient lambda0 = sum_j w r^2 / sum_j w on the same lattice. */
mps_real mps_kernel_lambda0(mps_kernel k, mps_real re, mps_real d0);

/* Name <-> enum, for INI keys ("wendland", "mps"). Returns -1 for unknown. */
int mps_kernel_from_name(const char *name);
const char *mps_kernel_name(mps_kernel k);

#ifdef __cplusplus
}
#endif
#endif
