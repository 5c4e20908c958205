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

out = os.path.join(work, "penetration")
r = ck.run(pen_ini, out, expect=1)
ck.check("inside structure body 'block'" in r.stderr, f"penetration message: {r.stderr.strip()[:200]}")
ck.check(os.path.exists(os.path.join(out, "last_good.vtp")), "penetration: last_good.vtp written")
ck.check(common.summary(out).get("status") == "numerical failure", "penetration: summary.json status")
sys.exit(ck.done())
