/* Kernels: normalisation (2D integral of the normalised kernel = 1), derivative
 * against central finite differences, and lattice sums against direct sums. */
#include <math.h>
#include <stdio.h>

#include "mpsfsi/kernels.h"

#include "check.h"

/* int_0^re c w(r) 2 pi r dr by composite Simpson with 20000 intervals: the
 * integrand is smooth (Wendland) or bounded (MPS: (re/r - 1) r = re - r), so
 * Simpson's error is far below the 1e-8 tolerance. */
static double integral(mps_kernel k, double re)
{
    const int n = 20000;
    double h = re / n, s = 0.0;
    for (int i = 0; i <= n; i++) {
        double r = i * h, f = r > 0 ? mps_kernel_w(k, r, re) * 2.0 * M_PI * r : (k == MPS_KERNEL_MPS ? 2 * M_PI * re : 0);
        s += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    return s * h / 3.0 * mps_kernel_norm2d(k, re);
}

int main(void)
{
    for (int k = 0; k < 2; k++)
        for (double re = 0.01; re < 2.0; re *= 7.0) {
            double I = integral((mps_kernel)k, re);
            CHECK(fabs(I - 1.0) < 1e-8, "kernel %d re %g: normalised integral %.12g != 1", k, re, I);
        }
    /* dw/dr vs central differences with step h = 1e-6 re: truncation O(h^2 w''') ~ 1e-12/re
     * and round-off ~ eps/h ~ 1e-8/re, both far below the tolerance 1e-6/re, while any
     * wrong factor in dw/dr (whose scale is 1/re) is caught. */
    for (int k = 0; k < 2; k++) {
        double re = 0.031;
        for (double q = 0.05; q < 0.99; q += 0.047) {
            double r = q * re, h = 1e-6 * re;
            double fd = (mps_kernel_w((mps_kernel)k, r + h, re) - mps_kernel_w((mps_kernel)k, r - h, re)) / (2 * h);
            double an = mps_kernel_dw((mps_kernel)k, r, re);
            CHECK(fabs(fd - an) < 1e-6 / re,
                  "kernel %d q %g: dw/dr %.10g vs finite difference %.10g", k, q, an, fd);
        }
        CHECK(mps_kernel_w((mps_kernel)k, 0.031, 0.031) == 0.0, "kernel %d: w(re) must vanish", k);
    }
    /* Wendland at q = 0.5: (0.5)^4 * 3 = 0.1875 exactly. */
    CHECK(fabs(mps_kernel_w(MPS_KERNEL_WENDLAND, 0.5, 1.0) - 0.1875) < 1e-15, "Wendland(0.5) != 0.1875");
    /* n0 on a unit lattice with re = 2.1: 4 neighbours at 1, 4 at sqrt2, 4 at 2. */
    double re = 2.1, n0 = 0.0, l0num = 0.0;
    const double rr[3] = {1.0, sqrt(2.0), 2.0};
    for (int i = 0; i < 3; i++) {
        double w = mps_kernel_w(MPS_KERNEL_MPS, rr[i], re);
        n0 += 4 * w;
        l0num += 4 * w * rr[i] * rr[i];
    }
    CHECK(fabs(mps_kernel_n0(MPS_KERNEL_MPS, re, 1.0) - n0) < 1e-12, "n0 %.15g != %.15g", mps_kernel_n0(MPS_KERNEL_MPS, re, 1.0), n0);
    CHECK(fabs(mps_kernel_lambda0(MPS_KERNEL_MPS, re, 1.0) - l0num / n0) < 1e-12, "lambda0 wrong");
    CHECK(mps_kernel_from_name("wendland") == MPS_KERNEL_WENDLAND && mps_kernel_from_name("gauss") == -1, "names");
    printf("%s\n", check_failures ? "FAILED" : "ok");
    return check_failures ? 1 : 0;
}
