#!/usr/bin/env python3
"""Coupling errors: bad input (exit 2) and interpenetration (exit 1).

usage: check_errors.py MPSFSI PENETRATION_INI WORKDIR

* Both couplings in a scene without a structure, and in one without a fluid:
  `mpsfsi run` and `mpsfsi check` exit 2 and name the missing [solid] or
  [fluid] (the message comes from mps_section_error on [coupling] type, so it
  carries the file and line).
* penetration.ini drives a block into the water faster than the fluid can
  move away: exit 1, the message names a fluid particle inside the block,
  last_good.vtp (the state at the start of the failing step) is written and
  summary.json says "numerical failure".
* The neighbourhood test must tell a spray particle pressed against a face
  from one inside the structure (docs/theory-coupling.md, section 8). A
  clamped block (0.05 m x 0.03 m, d0 = 5 mm) and one still fluid particle
  (no gravity, no DS, so it stays where it is put for the one step run),
  midway between two top-face particles:
  - 0.4 d0 in front of the top row's centres: 0.64 d0 from the nearest
    structure particle (beyond penetration_distance 0.5) and 0.89 n0 of
    structure weight (above inside_fraction 0.8; computed on the lattice):
    outside, the run must complete (exit 0);
  - 0.5 d0 behind them (between the first and second rows): 0.71 d0 from the
    nearest and 1.5 n0: inside, exit 1 with the "behind its face" message.
"""
import os
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common

mpsfsi, pen_ini, work = sys.argv[1:4]
ck = common.Checker(mpsfsi)
os.makedirs(work, exist_ok=True)

BASE = """[simulation]
end_time = 0.01
spacing = 0.01
[effect.gravity]
[body.tank]
role = wall
shape = tank
origin = 0 0
size = 0.3 0.2
[coupling]
type = {coupling}
[output]
snapshots = false
"""
NO_SOLID = BASE + """[fluid]
type = mps
[body.water]
role = fluid
shape = rectangle
origin = 0 0
size = 0.1 0.05
"""
NO_FLUID = BASE + """[solid]
type = elastic
[solid.integrator]
type = symplectic
[body.plate]
role = solid
shape = rectangle
origin = 0.1 0.0
size = 0.05 0.02
E = 1e6
nu = 0.3
free = true
"""

for coupling in ("pressure_gradient", "pressure_integration"):
    for name, text, want in (("no_solid", NO_SOLID, "needs a [solid] section"),
                             ("no_fluid", NO_FLUID, "needs a [fluid] section")):
        ini = os.path.join(work, f"{coupling}_{name}.ini")
        open(ini, "w").write(text.format(coupling=coupling))
        for cmd in (["run", ini, "--out", os.path.join(work, f"{coupling}_{name}_out"), "--quiet"], ["check", ini]):
            r = subprocess.run([mpsfsi] + cmd, capture_output=True, text=True, timeout=60)
            ck.check(r.returncode == 2 and want in r.stderr and "[coupling]" in r.stderr,
                     f"{coupling}, {name}, '{cmd[0]}': exit {r.returncode} (want 2), message: {r.stderr.strip()[:160]}")

SIDE = """[simulation]
end_time = 1e-3
spacing = 0.005
dt_max = 1e-3
threads = 1
[fluid]
type = mps
ds = false
[solid]
type = elastic
[solid.integrator]
type = symplectic
[coupling]
type = pressure_gradient
[effect.gravity]
g = 0 0
[body.block]
role = solid
shape = rectangle
origin = 0.1 0.05
size = 0.05 0.03
rho = 1000
E = 1e7
nu = 0.3
[group.all]
body = block
region = 0 0 1 1
[bc.all]
group = all
type = clamped
[body.drop]
role = fluid
shape = csv
file = {csv}
[output]
snapshots = false
"""
TOP_ROW = 0.05 + 0.03 - 0.0025  # centres of the block's top row
for name, y, want_rc in (("spray_outside", TOP_ROW + 0.4 * 0.005, 0), ("inside_rows", TOP_ROW - 0.5 * 0.005, 1)):
    csv_path = os.path.join(work, f"{name}.csv")
    open(csv_path, "w").write(f"x,y\n0.125,{y:.6f}\n")
    ini = os.path.join(work, f"{name}.ini")
    open(ini, "w").write(SIDE.format(csv=csv_path))
    r = ck.run(ini, os.path.join(work, name), expect=want_rc)
    if want_rc == 1:
        ck.check("behind its face" in r.stderr, f"{name}: message: {r.stderr.strip()[:200]}")

out = os.path.join(work, "penetration")
r = ck.run(pen_ini, out, expect=1)
ck.check("inside structure body 'block'" in r.stderr, f"penetration message: {r.stderr.strip()[:200]}")
ck.check(os.path.exists(os.path.join(out, "last_good.vtp")), "penetration: last_good.vtp written")
ck.check(common.summary(out).get("status") == "numerical failure", "penetration: summary.json status")
# added_mass = aitken repeats the solid step from the state at the step's start: every
# integrator can (newmark and arkode restart from pos/vel), but only with the held load
# (load = linear keeps the previous load as state): that refusal is bad input on
# [coupling] added_mass; the three integrators are accepted.
PLATE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "configs", "plate_under_water.ini")
for name, sets, want in (("symplectic", [], None), ("newmark", ["solid.integrator.type=newmark"], None),
                         ("arkode", ["solid.integrator.type=arkode"], None),
                         ("load_linear", ["solid.integrator.load=linear"], "load = held")):
    cmd = ["check", PLATE, "--set", "coupling.added_mass=aitken"]
    for kv in sets:
        cmd += ["--set", kv]
    r = subprocess.run([mpsfsi] + cmd, capture_output=True, text=True, timeout=60)
    if want is None:
        ck.check(r.returncode == 0, f"aitken with {name}: exit {r.returncode} (want 0): {r.stderr.strip()[-200:]}")
    else:
        ck.check(r.returncode == 2 and want in r.stderr and "[coupling] added_mass" in r.stderr,
                 f"aitken with {name}: exit {r.returncode} (want 2), message: {r.stderr.strip()[-200:]}")

# The load filter is set either per step (relaxation) or by its time constant
# (relaxation_time): both at once is bad input on [coupling] relaxation_time, either alone is accepted.
for coupling in ("pressure_gradient", "pressure_integration"):
    for name, sets, ok in (("time constant", ["coupling.relaxation_time=1e-5"], True),
                           ("both", ["coupling.relaxation=0.5", "coupling.relaxation_time=1e-5"], False)):
        cmd = ["check", PLATE, "--set", f"coupling.type={coupling}"]
        for kv in sets:
            cmd += ["--set", kv]
        r = subprocess.run([mpsfsi] + cmd, capture_output=True, text=True, timeout=60)
        if ok:
            ck.check(r.returncode == 0, f"{coupling}, filter {name}: exit {r.returncode} (want 0): {r.stderr.strip()[-200:]}")
        else:
            ck.check(r.returncode == 2 and "[coupling] relaxation_time" in r.stderr and "relaxation = 0.5" in r.stderr,
                     f"{coupling}, filter {name}: exit {r.returncode} (want 2), message: {r.stderr.strip()[-200:]}")

sys.exit(ck.done())
