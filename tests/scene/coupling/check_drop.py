#!/usr/bin/env python3
"""Transient momentum balance: tests/scene/coupling/drop_on_plate.ini.

usage: check_drop.py MPSFSI SCENE WORKDIR

A water block moving down at 1 m/s lands on a clamped plate; there are no
walls, so Newton's third law says P_F(T) - P_F(0) = M g T - J, with J the
impulse the coupling gives the plate (J = sum over steps of Fy dt: the load
computed in a step acts over that step, so the rectangle rule over the probe
rows, written at the end of each step, is exact for it). P_F is the water's
vertical momentum (force probe over the field vel: sum m_i v_i).

Tolerance: |residual| <= 12% of |J| for both couplings, and for the default
coupling with each of the three integrators (only [solid.integrator] type
changes). The balance is not
exact by construction: the fluid's pressure gradient (p_j - p_i form, GC) has
no pairwise antisymmetry, so momentum is exchanged consistently only in the
integral sense (docs/theory-coupling.md), and the fluid's correction sees the
extrapolated boundary pressure while the load uses the PPE's. Measured at
d0 = 2.5 mm: 8.2% (pressure_gradient), 6.8% (pressure_integration); without
the DS reaction 59% (the DS push carries most of the impact impulse), so the
test fails if the DS momentum is not handed to the structure. Also: all probe
values finite, no fluid particle closer than 0.5 d0 to a plate particle in any
snapshot, and the horizontal momentum stays ~0 (the scene is symmetric).
"""
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common
import vtp

mpsfsi, scene, work = sys.argv[1:4]
ck = common.Checker(mpsfsi)
M, G, D0 = 1000.0 * 0.06 * 0.04, -9.81, 0.0025

# (label, overrides): both couplings with the default integrator, and the
# default coupling with the two implicit integrators (unchanged scene but the type)
RUNS = [("pressure_gradient", ["coupling.type=pressure_gradient"]),
        ("pressure_integration", ["coupling.type=pressure_integration"]),
        ("pressure_gradient+newmark", ["solid.integrator.type=newmark"]),
        ("pressure_gradient+arkode", ["solid.integrator.type=arkode"])]
for coupling, sets in RUNS:
    out = os.path.join(work, coupling)
    if ck.run(scene, out, sets).returncode != 0:
        continue
    rows = common.probes(out)
    ck.check(common.all_finite(rows), f"{coupling}: {len(rows)} probe rows, all finite")
    J = sum(b["fy"] * (b["t"] - a["t"]) for a, b in zip(rows, rows[1:]))
    T = rows[-1]["t"]
    dP = rows[-1]["py"] - rows[0]["py"]
    res = dP - (M * G * T - J)
    ck.check(abs(res) <= 0.12 * abs(J), f"{coupling}: dP_F = {dP:.4f}, M g T - J = {M * G * T - J:.4f} N s/m, "
                                       f"residual {res:+.4f} = {100 * res / abs(J):+.1f}% of |J| = {abs(J):.4f}")
    px = max(abs(r["px"]) for r in rows)
    ck.check(px < 1e-3 * abs(rows[0]["py"]), f"{coupling}: max |P_x| = {px:.3g} (symmetric scene)")
    inside = sum(len(common.fluid_inside_solid(vtp.read(s)[1], 0.5, D0)) for s in common.snapshots(out))
    ck.check(inside == 0, f"{coupling}: {inside} fluid particles within 0.5 d0 of the plate in the snapshots")
sys.exit(ck.done())
