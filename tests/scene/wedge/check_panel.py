#!/usr/bin/env python3
"""Scene test: hydroelastic slamming of a marine panel (SG or GM100; Allen
2013, paper 3.2), coarse. usage: check_panel.py MPSFSI INI OUTDIR T0 T1 [--set k=v ...]
T0 T1: window [s] of the force check (after the keel bar is passed, before
the end of the run).

No measured data are public for these tests (refdata/README.md), so the
assertions are against theory (Wagner), besides slam.check_common
(completes, finite, no penetration, no gap):
 1. wetting of P1: the time of the largest p_P1 is within 25% of the time
    Wagner's wetted half-width c = pi V t / (2 tan b) reaches P1. Coarse
    tolerance: Wagner's wedge is rigid (the panel's deflection away from the
    water delays the wetting), the probe kernel (2.1 d0) sees the pressure
    2.1 d0 / (dc/dt) early (7% at P1), and the peak is a few samples wide.
 2. force on the panel, averaged over [T0, T1], within 30% of Wagner's
    pressure integrated over the panel's part of the wetted face,
    rho V dc/dt c (pi/2 - asin(x_k / c)) with x_k the end of the keel bar.
    Coarse tolerance: 3 particles across the thickness, a tank only about
    two wetted half-widths wide, and the flexible panel unloads itself by a
    few percent (Stenius et al. 2013 discuss hydroelastic load reduction).
 3. the panel bends inwards: d_D3 > 0 at the end of the run.
 4. stability (the panel lighter than water is the hard case): no structure
    particle ever moves faster than 3 V in the panel's frame. A deflection of
    a few mm over a few ms means speeds well below V; an added-mass
    instability grows without bound and crosses any such limit.
"""
import math
import sys

import slam
import vtp


def main():
    exe, ini, out = sys.argv[1:4]
    t0, t1 = float(sys.argv[4]), float(sys.argv[5])
    sets = [a for a in sys.argv[6:] if a != "--set"]
    slam.run(exe, ini, out, sets)
    sc = slam.Scene(out, "panel")
    pr, snaps = slam.check_common(out, sc)
    t = pr["t"]

    cp = slam.read_resolved(out)
    x_p1 = slam.vec(cp, "probe.p_p1", "at")[0]
    k = max(range(len(t)), key=lambda i: pr["p_p1"][i])
    tw = sc.wetting_time(x_p1)
    print("P1 (x = %.4f m): largest pressure %.4g Pa at %.3f ms, Wagner wetting at %.3f ms"
          % (x_p1, pr["p_p1"][k], t[k] * 1e3, tw * 1e3))
    if pr["p_p1"][k] <= 0 or abs(t[k] / tw - 1) > 0.25:
        slam.fail("P1 is wetted at %.4g s, not within 25%% of Wagner's %.4g s" % (t[k], tw))

    x_keel_bar = sc.start[0]
    ratios = [f / sc.wagner_force(tt, x_keel_bar) for tt, f in zip(t, pr["f_y"]) if t0 <= tt <= t1]
    fr = sum(ratios) / len(ratios)
    print("force on the panel / Wagner over %.1f-%.1f ms: %.3f" % (t0 * 1e3, t1 * 1e3, fr))
    if abs(fr - 1) > 0.30:
        slam.fail("panel force is %.3f x Wagner's, not within 30%%" % fr)

    print("d_D3 at the end (%.2f ms): %.4g mm, d_D5 %.4g mm" % (t[-1] * 1e3, pr["d_d3"][-1] * 1e3,
                                                               pr["d_d5"][-1] * 1e3))
    if not pr["d_d3"][-1] > 0:
        slam.fail("the panel does not bend inwards at D3 (d_D3 = %g m)" % pr["d_d3"][-1])

    vmax = 0.0
    for tt, path in snaps:
        _, s = vtp.read_vtp(path)
        for v, r in zip(s["vel"], s["role"]):
            if r == slam.SOLID:
                vmax = max(vmax, math.hypot(v[0], v[1]))
    print("largest structure speed %.3g m/s (entry speed %.3g m/s)" % (vmax, sc.V))
    if vmax > 3 * abs(sc.V):
        slam.fail("a structure particle moves at %.3g m/s > 3 V: unstable coupling" % vmax)
    print("PASS")


if __name__ == "__main__":
    main()
