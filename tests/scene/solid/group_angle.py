#!/usr/bin/env python3
"""[group.*] angle selects in turned axes: the clamp group of group_angle.ini
(axes turned by 30 deg, 0 <= x' <= d) must hold exactly the plate's first
particle column, the particles whose coordinate along the plate
x' = x cos 30 + y sin 30 is d/2. Held particles keep a displacement of exactly
0 under gravity; every other particle has moved (the cantilever sags by about
1e-5 m or more in 0.01 s). The column's 4 particles span 5 mm in x, more than
the column spacing along x (2.9 mm): no axis-aligned box selects them alone."""
import math
import os
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import mpsfsi_vtp  # noqa: E402

exe, ini, out = sys.argv[1:4]
r = subprocess.run([exe, "run", ini, "--out", out, "--quiet"], capture_output=True, text=True)
if r.returncode:
    sys.exit(f"FAIL: exit {r.returncode}: {r.stderr}")
t, a = mpsfsi_vtp.read_vtp(mpsfsi_vtp.read_pvd(mpsfsi_vtp.find_pvd(out))[-1][1])
d, ca, sa = 0.0025, math.cos(math.radians(30)), math.sin(math.radians(30))
fails, held, expected = [], 0, 0
for p, u in zip(a["Points"], a["displacement"]):
    x0, y0 = p[0] - u[0], p[1] - u[1]
    first_column = abs(x0 * ca + y0 * sa - d / 2) < 1e-9
    moved = math.hypot(u[0], u[1])
    expected += first_column
    if moved == 0.0:
        held += 1
        if not first_column:
            fails.append(f"particle at ({x0:.5f}, {y0:.5f}) is held but not in the first column")
    elif first_column:
        fails.append(f"first-column particle at ({x0:.5f}, {y0:.5f}) moved by {moved:.3g} m")
print(f"t = {t}: {held} held particles, {expected} in the first column, {len(a['role'])} in all")
if expected != 4:
    fails.append(f"expected a first column of 4 particles, found {expected}")
for f in fails[:10]:
    print("FAIL:", f)
sys.exit(1 if fails else 0)
