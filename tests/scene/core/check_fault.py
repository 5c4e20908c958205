#!/usr/bin/env python3
"""A NaN appearing mid-run stops it with exit 1 and a diagnosis naming the stage
and hook after which the state was first non-finite, the particle id, its
position and the step; summary.json says "numerical failure"; last_good.vtp
holds the finite state at the start of the failing step (the closed-form
ballistic positions at t = 3 dt = 0.03 s: x0 + v0 t + g t^2/2, to 1e-12 m)."""
import json, math, os, subprocess, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vtp
mpsfsi, scene, out = sys.argv[1:4]
r = subprocess.run([mpsfsi, "run", scene, "--out", out, "--quiet"], capture_output=True, text=True)
if r.returncode != 1:
    sys.exit(f"FAIL: expected exit 1, got {r.returncode}: {r.stderr}")
for frag in ("numerical failure", "stage SOLID", "step 3", "particle id", "not finite after stage SOLID hook"):
    if frag not in r.stderr:
        sys.exit(f"FAIL: diagnosis lacks '{frag}': {r.stderr}")
s = json.load(open(os.path.join(out, "summary.json")))
assert s["status"] == "numerical failure" and s["exit_code"] == 1, s["status"]
_, good = vtp.read(os.path.join(out, "last_good.vtp"))
pts, ids = good["Points"], [i[0] for i in good["id"]]
t = 0.03
worst = 0.0
for (x, y, _), pid in zip(pts, ids):
    i, j = pid % 10, pid // 10  # creation order of the 10 x 5 lattice, spacing 0.01
    ex, ey = 0.005 + 0.01 * i + 2 * t, 0.005 + 0.01 * j + 5 * t - 0.5 * 9.81 * t * t
    if not (math.isfinite(x) and math.isfinite(y)):
        sys.exit(f"FAIL: last_good.vtp has a non-finite position for id {pid}")
    worst = max(worst, abs(x - ex), abs(y - ey))
if worst > 1e-12:
    sys.exit(f"FAIL: last_good.vtp is not the state at t = {t} (worst deviation {worst:.3g} m)")
print("diagnosis:", r.stderr.strip().splitlines()[-1][:160])
print("1 passed, 0 failed")
