#!/usr/bin/env python3
"""Ballistic cloud against the closed form, and restart bit-identity.

usage: check_ballistic.py MPSFSI SCENE WORKDIR
1. A full run: every probe row must match x0 + v0 t, y0 + v0 t - g t^2/2,
   vy = v0y - g t. Velocity Verlet is exact for constant acceleration, so the
   only error is floating-point round-off: ~100 steps of O(1) values with
   eps = 2.2e-16 stay far below 1e-12 m; the CSV is written with 10
   significant digits, so the tolerance is 1e-9 relative to the magnitudes
   involved (|x| <= 2 m). A wrong integrator (symplectic Euler) is off by
   g dt t / 2 ~ 5e-2 m and fails.
2. A run stopped after 50 steps (max_steps) and restarted from its checkpoint
   must end in a final snapshot byte-identical to the uninterrupted run.
"""
import csv, json, os, subprocess, sys

mpsfsi, scene, work = sys.argv[1], sys.argv[2], sys.argv[3]

def run(out, *extra):
    cmd = [mpsfsi, "run", scene, "--out", out, "--quiet"] + list(extra)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {r.returncode}\n{r.stderr}")
    return r

full = os.path.join(work, "full")
run(full)
rows = list(csv.DictReader(open(os.path.join(full, "probes.csv"))))
assert len(rows) >= 100, f"expected >= 100 probe rows, got {len(rows)}"
x0, y0, vx0, vy0, g = 0.005, 0.005, 2.0, 5.0, 9.81
worst = 0.0
for r in rows:
    t = float(r["t"])
    ex = {"x": x0 + vx0 * t, "y": y0 + vy0 * t - 0.5 * g * t * t, "vy": vy0 - g * t}
    for k, v in ex.items():
        err = abs(float(r[k]) - v)
        worst = max(worst, err)
        if err > 1e-9 * max(1.0, abs(v)):
            sys.exit(f"FAIL: t={t} {k}={r[k]} expected {v} (error {err:.3g})")
last_t = float(rows[-1]["t"])
assert abs(last_t - 1.0) < 1e-12, f"run ended at t={last_t}, expected 1.0"
summary = json.load(open(os.path.join(full, "summary.json")))
assert summary["status"] == "ok", summary["status"]
assert summary["particles"]["solid"] == 50, summary["particles"]
names = sorted(p["kind"] + "." + p["name"] for p in summary["plugins"])
assert names == ["effect.gravity", "integrator.symplectic"], f"only the named effects load: {names}"
print(f"closed form: {len(rows)} rows, worst error {worst:.3g}")

part = os.path.join(work, "part")
run(part, "--set", "simulation.max_steps=50")
s2 = json.load(open(os.path.join(part, "summary.json")))
assert s2["steps"] == 50, s2["steps"]
rest = os.path.join(work, "restarted")
run(rest, "--restart", os.path.join(part, "checkpoint.chk"))
snaps = sorted(f for f in os.listdir(full) if f.endswith(".vtp"))
a = open(os.path.join(full, snaps[-1]), "rb").read()
b = open(os.path.join(rest, snaps[-1]), "rb").read()
if a != b:
    sys.exit(f"FAIL: restarted run's {snaps[-1]} differs from the uninterrupted run's")
pa = open(os.path.join(full, "probes.csv")).read()
pb = open(os.path.join(rest, "probes.csv")).read()
if pa != pb:
    sys.exit("FAIL: restarted probes.csv differs from the uninterrupted run's")
print(f"restart: {snaps[-1]} and probes.csv identical")
print("1 passed, 0 failed")
