#!/usr/bin/env python3
"""Newmark on the coarse Gray plate against the explicit symplectic run.

usage: check_plate.py MPSFSI SCENE WORKDIR
Both runs to 0.15 s (just over half a period) on tests/scene/integrators/plate.ini
(H/d0 = 5, V_f = 0.01). Newmark takes the 1e-3 s outer step whole, ~30x the
explicit limit the symplectic run sub-cycles at. Assertions:
- period within 0.1% of the symplectic run: average-acceleration Newmark's
  period elongation is (w dt)^2/12 = 5e-5 for the plate mode (w = 24.7 rad/s,
  dt = 1e-3 s); the rest of the margin covers the zero-crossing interpolation
  between samples 1e-3 s apart;
- amplitude within 0.5% (no numerical damping; the margin covers the
  parabolic peak estimate from samples 1e-3 s apart);
- total energy (solid_energy.csv) constant to 1e-3 relative: no numerical
  damping, and at V_f = 0.01 the geometric nonlinearity is weak;
- full Newton converges quadratically with the analytic Jacobian: <= 4
  iterations per step on average (measured 2.3), and reaches the same discrete
  solution as the default modified Newton (period equal to 1e-6: both stop
  at 1e-8 d0 per DOF and step);
- one outer step per step: Newmark does not sub-cycle (150 steps);
- an ARKODE (ERK) run restarted from a checkpoint ends byte-identical to an
  uninterrupted one (its internal step size is checkpointed).
"""
import csv, json, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plate_metrics import metrics  # noqa: E402

mpsfsi, scene, work = sys.argv[1], sys.argv[2], sys.argv[3]
fail = []


def run(label, integrator, *extra):
    out = os.path.join(work, label)
    cmd = [mpsfsi, "run", scene, "--out", out, "--quiet", "--set", "simulation.end_time=0.15",
           "--set", f"solid.integrator.type={integrator}"]
    for x in extra:
        cmd += ["--set", x]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=170)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {r.returncode}\n{r.stderr}")
    return out


ref, nm = run("symplectic", "symplectic"), run("newmark", "newmark")
full = run("newmark_full", "newmark", "solid.integrator.newton=full")
(pr, ar), (pn, an) = metrics(os.path.join(ref, "probes.csv")), metrics(os.path.join(nm, "probes.csv"))
print(f"period: symplectic {pr:.6f} s, newmark {pn:.6f} s ({100 * (pn / pr - 1):+.4f}%); "
      f"amplitude {ar:.6f} / {an:.6f} m ({100 * (an / ar - 1):+.4f}%)")
if abs(pn / pr - 1) > 1e-3:
    fail.append(f"Newmark period {pn} vs symplectic {pr}")
if abs(an / ar - 1) > 5e-3:
    fail.append(f"Newmark amplitude {an} vs symplectic {ar}")
energy = [float(r["total"]) for r in csv.DictReader(open(os.path.join(nm, "solid_energy.csv")))]
drift = max(abs(e / energy[0] - 1) for e in energy)
print(f"Newmark energy drift {drift:.3g} over {len(energy)} samples")
if drift > 1e-3:
    fail.append(f"Newmark energy drift {drift:.3g} > 1e-3")
s = json.load(open(os.path.join(nm, "summary.json")))
sf = json.load(open(os.path.join(full, "summary.json")))
it = sf["reports"]["newmark_newton_iter"]["mean"]
pf = metrics(os.path.join(full, "probes.csv"))[0]
print(f"Newmark: {s['steps']} steps; Newton iterations per step: modified "
      f"{s['reports']['newmark_newton_iter']['mean']:.2f}, full {it:.2f}; period full vs modified {pf / pn - 1:.2g}")
if it > 4:
    fail.append(f"full Newton: {it} iterations per step")
if abs(pf / pn - 1) > 1e-6:
    fail.append(f"full and modified Newton periods differ: {pf} vs {pn}")
if s["steps"] != 150:
    fail.append(f"{s['steps']} steps, expected 150 outer steps of 1e-3 s")
# ARKODE (ERK) restart on the plate, where its internal step size matters:
# 20 steps + checkpoint + 20 more must end byte-identical to 40 steps.
erk = ["solid.integrator.type=arkode", "solid.integrator.method=erk", "simulation.end_time=0.04",
       "output.snapshots=true", "output.every=0.02"]


def cli(out, sets, *extra):
    cmd = [mpsfsi, "run", scene, "--out", out, "--quiet"] + list(extra) + sum([["--set", x] for x in sets], [])
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=170)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {r.returncode}\n{r.stderr}")


cli(os.path.join(work, "erk_full"), erk)
cli(os.path.join(work, "erk_part"), erk + ["simulation.max_steps=20"])
cli(os.path.join(work, "erk_rest"), erk, "--restart", os.path.join(work, "erk_part", "checkpoint.chk"))
snaps = sorted(f for f in os.listdir(os.path.join(work, "erk_full")) if f.endswith(".vtp"))
same = open(os.path.join(work, "erk_full", snaps[-1]), "rb").read() == \
    open(os.path.join(work, "erk_rest", snaps[-1]), "rb").read()
print(f"ARKODE ERK restart on the plate: {snaps[-1]} {'identical' if same else 'DIFFERS'}")
if not same:
    fail.append("ARKODE restart on the plate is not byte-identical")
if fail:
    sys.exit("FAIL: " + "; ".join(fail))
print("ok")
