/* Kernel constants: normalisation and lattice sums (n0, lambda0). */
#include <math.h>
#include <string.h>

#include "mpsfsi/kernels.h"

mps_real mps_kernel_norm2d(mps_kernel k, mps_real re)
{
    /* Wendland: 2 pi re^2 * int_0^1 (1-q)^4 (1+4q) q dq = 2 pi re^2 / 14.
     * MPS weight: 2 pi re^2 * int_0^1 (1/q - 1) q dq = pi re^2. */
    if (k == MPS_KERNEL_MPS)
        return 1.0 / (M_PI * re * re);
    return 7.0 / (M_PI * re * re);
}

/* Sum over the square lattice of spacing d0 around the origin (excluding it). */
static void lattice_sums(mps_kernel k, mps_real re, mps_real d0, mps_real *sw, mps_real *swr2)
{
    int m = (int)ceil(re / d0) + 1;
    *sw = 0.0;
    *swr2 = 0.0;
    for (int a = -m; a <= m; a++)
        for (int b = -m; b <= m; b++) {
            if (a == 0 && b == 0)
                continue;
            mps_real r = d0 * sqrt((double)(a * a + b * b));
            mps_real w = mps_kernel_w(k, r, re);
            *sw += w;
            *swr2 += w * r * r;
        }
}

mps_real mps_kernel_n0(mps_kernel k, mps_real re, mps_real d0)
{
    mps_real sw, swr2;
    lattice_sums(k, re, d0, &sw, &swr2);
    return sw;
}

mps_real mps_kernel_lambda0(mps_kernel k, mps_real re, mps_real d0)
{
    mps_real sw, swr2;
    lattice_sums(k, re, d0, &sw, &swr2);
    return sw > 0 ? swr2 / sw : 0.0;
}

int mps_kernel_from_name(const char *name)
{
    if (!name)
        return -1;
    if (strcmp(name, "wendland") == 0)
        return MPS_KERNEL_WENDLAND;
    if (strcmp(name, "mps") == 0)
        return MPS_KERNEL_MPS;
    return -1;
}

const char *mps_kernel_name(mps_kernel k) { return k == MPS_KERNEL_MPS ? "mps" : "wendland"; }
