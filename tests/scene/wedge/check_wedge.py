#!/usr/bin/env python3
"""Scene test: elastic aluminium wedge entering water at 30 m/s (Scolan 2004,
paper 3.1), coarse. usage: check_wedge.py MPSFSI INI OUTDIR [--set k=v ...]

Asserts (besides slam.check_common: completes, finite, no penetration, no gap):
 1. keel pressure p_A averaged over 0.1-0.4 ms within 35% of Wagner's
    rho V^2 pi / (2 tan beta) = 8.02 MPa. Tolerance: other particle codes
    give 6.0-7.5 MPa over that window (refdata/elastic_wedge: Khayyer 2018
    SPH about 6.0-6.7, Oger 2010 SPH 6.5-7.5 MPa, i.e. up to 25% below
    Wagner), and at delta/d0 = 4 the probe's kernel (2.1 d0 = 21 mm) covers a
    fair part of the early wetted half-width (27-107 mm). The 10% target of
    the issue is tracked at delta/d0 = 5 by validate.sh (-8% with the config's
    impact step, docs/validation-wedge.md); this test guards against gross errors.
 2. vertical force on the wedge averaged over 0.3-0.8 ms within 30% of Wagner's
    rigid-wedge force pi rho V c dc/dt. An integrated quantity, much less noisy
    than a point pressure. Tolerance: the elastic wedge unloads itself -
    Scolan's keel pressure is 5% below the rigid value at 0.5 ms and 16% at
    0.8 ms (refdata pressure_point_A_analytical) - and the particle codes'
    keel pressures are up to 25% below Wagner (see 1). A guard against gross
    errors (a load scaled by the wrong density is off by 2.7x here); the
    measured value is in docs/validation-wedge.md.
 3. deflection d_C at 0.83 ms within 30% of Scolan's semi-analytical 1.7 mm
    (refdata/elastic_wedge/README: 1.7 mm at 0.83 ms), positive (inwards).
    Coarse tolerance: at 0.83 ms the deflection is 4% of the thickness and
    the full-tank runs at delta/d0 = 3, 4, 5 lie 9%, 2% and 22% below
    Scolan there (docs/validation-wedge.md); the 10% target is at 2.2 ms.
 4. the displacement of C is normal to the panel: d_C (= dy / cos b) and the
    exact normal component cos b dy - sin b dx agree within 5% (so d_C is the
    deflection).
 5. the time step of the impact: [fluid] courant_speed is Wagner's jet speed
    pi V / tan(beta) (to 0.1%: the config states it to 4 digits), and no step
    over 0.1-0.4 ms exceeds courant d0 / courant_speed (to rounding), which
    moves the wetted edge dc/dt dt = courant d0 / 2 per step; without the key
    the particles' own Courant step there is the config's dt_max (about 10x
    longer; docs/validation-wedge.md, "Time step of the impact").
"""
import math
import sys

import slam

REF_DC = (0.83e-3, 1.7e-3)  # Scolan (2004) via refdata/elastic_wedge/README.md


def main():
    exe, ini, out = sys.argv[1:4]
    sets = [a for a in sys.argv[4:] if a != "--set"]
    slam.run(exe, ini, out, sets)
    sc = slam.Scene(out, "wedge")
    pr, _ = slam.check_common(out, sc)
    t = pr["t"]

    pa = slam.mean_over(t, pr["p_a"], 1e-4, 4e-4)
    pw = sc.keel_pressure()
    print("keel pressure 0.1-0.4 ms: %.3f MPa, Wagner %.3f MPa (ratio %.3f)" % (pa / 1e6, pw / 1e6, pa / pw))
    if abs(pa / pw - 1) > 0.35:
        slam.fail("keel pressure %.3g MPa is not within 35%% of Wagner's %.3g MPa" % (pa, pw))

    ratios = [f / sc.wagner_force(tt) for tt, f in zip(t, pr["f_y"]) if 3e-4 <= tt <= 8e-4]
    fr = sum(ratios) / len(ratios)
    print("force / Wagner force over 0.3-0.8 ms: %.3f" % fr)
    if abs(fr - 1) > 0.30:
        slam.fail("vertical force is %.3f x Wagner's, not within 30%%" % fr)

    if t[-1] < REF_DC[0]:
        slam.fail("run ends at %g s, before the deflection check at %g s" % (t[-1], REF_DC[0]))
    dc = slam.series_at(REF_DC[0], t, pr["d_c"])
    print("d_C at %.2f ms: %.3f mm, Scolan %.3f mm" % (REF_DC[0] * 1e3, dc * 1e3, REF_DC[1] * 1e3))
    if not (0.7 * REF_DC[1] <= dc <= 1.3 * REF_DC[1]):
        slam.fail("d_C = %.3g m at %.3g s is not within 30%% of Scolan's %.3g m" % (dc, REF_DC[0], REF_DC[1]))

    b = sc.beta
    dy = dc * math.cos(b)
    dx = slam.series_at(REF_DC[0], t, pr["d_c_dx"])
    w = math.cos(b) * dy - math.sin(b) * dx
    print("exact normal deflection %.3f mm (in-plane part %.1f%%)" % (w * 1e3, 100 * abs(dc - w) / abs(w)))
    if abs(dc - w) > 0.05 * abs(w):
        slam.fail("C moves along the panel too: d_C %.3g m vs normal component %.3g m" % (dc, w))
    check_impact_step(out, sc, t)
    print("PASS")


def check_impact_step(out, sc, t):
    cp = slam.read_resolved(out)
    us = float(cp.get("fluid", "courant_speed").split(";")[0])
    cfl = float(cp.get("fluid", "courant").split(";")[0])
    jet = 2 * sc.cdot()
    print("courant_speed %.1f m/s, Wagner's jet speed %.1f m/s" % (us, jet))
    if abs(us / jet - 1) > 1e-3:
        slam.fail("[fluid] courant_speed %.4g m/s is not Wagner's jet speed %.4g m/s" % (us, jet))
    steps = [b - a for a, b in zip(t, t[1:]) if 1e-4 <= a <= 4e-4]
    bound = cfl * sc.d0 / us
    print("steps over 0.1-0.4 ms: %d, longest %.3g s, bound %.3g s" % (len(steps), max(steps), bound))
    if max(steps) > bound * (1 + 1e-6):
        slam.fail("a step of %.3g s over 0.1-0.4 ms exceeds courant d0 / courant_speed = %.3g s" % (max(steps), bound))


if __name__ == "__main__":
    main()
