#!/usr/bin/env python3
"""Momentum balance of a high-speed impact at two time steps:
tests/scene/coupling/rigid_wedge.ini (a rigid 10-degree wedge entering a water
block at 30 m/s, no tank, no gravity).

usage: check_dt_momentum.py MPSFSI SCENE WORKDIR

Nothing but the wedge acts on the water, so P_F(T) - P_F(0) = -J, J = sum of
Fy dt over the steps (the rectangle rule over the probe rows is exact for a load
held over its step, as in check_drop.py; both sums start at the first row).

Asserted for coupling.pressure_gradient with load_pressure = boundary, at
dt_max = 2e-5 s (about the fluid's Courant step here) and at 2.5e-6 s (8x
smaller): |dP_F + J| <= 30% of |dP_F| at each step, and the residual at the
small step exceeds the one at the large step by at most 10 points of |dP_F|.
Measured (delta/d0 = 4, 0.4 ms): +21.0% and +20.1%. 30% leaves room for the
discretisation error of this coarse scene (the drop test, at 1 m/s, closes to
8%); the 10 points separate a load that follows the fluid's momentum from one
that does not: with load_pressure = ppe (the default) the same runs give +31%
and +170%, which this checker prints for the record without asserting
(docs/theory-coupling.md, "Which pressure the load uses"). All probe values
must be finite.
"""
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common

mpsfsi, scene, work = sys.argv[1:4]
ck = common.Checker(mpsfsi)


def balance(load, dt):
    """(residual as a share of |dP_F|, dP_F, J) of one run, or None if it failed."""
    out = os.path.join(work, f"{load}_{dt}")
    if ck.run(scene, out, [f"coupling.load_pressure={load}", f"simulation.dt_max={dt}"]).returncode != 0:
        return None
    rows = common.probes(out)
    ck.check(common.all_finite(rows), f"{load}, dt_max {dt}: {len(rows)} probe rows, all finite")
    J = sum(b["fy"] * (b["t"] - a["t"]) for a, b in zip(rows, rows[1:]))
    dP = rows[-1]["py"] - rows[0]["py"]
    return (dP + J) / abs(dP), dP, J


res = {}
for load in ("boundary", "ppe"):
    for dt in ("2e-5", "2.5e-6"):
        r = balance(load, dt)
        if r is None:
            continue
        res[(load, dt)] = r[0]
        msg = f"{load}, dt_max {dt}: dP_F = {r[1]:.1f}, -J = {-r[2]:.1f} N s/m, residual {100 * r[0]:+.1f}% of |dP_F|"
        if load == "boundary":
            ck.check(abs(r[0]) <= 0.30, msg)
        else:
            print("info: " + msg)
if ("boundary", "2e-5") in res and ("boundary", "2.5e-6") in res:
    grow = abs(res[("boundary", "2.5e-6")]) - abs(res[("boundary", "2e-5")])
    ck.check(grow <= 0.10, f"boundary: the residual grows by {100 * grow:+.1f} points for an 8x smaller step")
sys.exit(ck.done())
