#!/usr/bin/env python3
"""Implicit and adaptive solid integrators on free particles, end to end.

usage: check_free_fall.py MPSFSI SCENE WORKDIR
The ballistic cloud (configs/ballistic.ini: solid particles, gravity, no
elastic model) run with [solid.integrator] type = newmark and type = arkode
(ERK; DIRK + KLU; DIRK + SPGMR). With a constant acceleration the exact motion
is a quadratic in t, which Newmark (any beta, gamma = 1/2) and every
Runge-Kutta method of order >= 2 reproduce exactly: only round-off remains
(~100 steps, O(1) values, eps 2.2e-16), and probes.csv carries 10 significant
digits, so the tolerance is 1e-9 relative, as for the symplectic integrator.
Also: the per-step reports exist, restarted Newmark and ARKODE runs end
byte-identical to uninterrupted ones (ARKODE checkpoints its internal step
size), and bad
values stop with exit 2 and a message naming the key.
"""
import csv, json, os, subprocess, sys

mpsfsi, scene, work = sys.argv[1], sys.argv[2], sys.argv[3]
failures = []


def run(out, sets, expect=0):
    cmd = [mpsfsi, "run", scene, "--out", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=150)
    if r.returncode != expect:
        failures.append(f"{' '.join(cmd)} exited {r.returncode}, expected {expect}\n{r.stderr}")
    return r


def closed_form(out, label):
    rows = list(csv.DictReader(open(os.path.join(out, "probes.csv"))))
    x0, y0, vx0, vy0, g = 0.005, 0.005, 2.0, 5.0, 9.81
    worst = 0.0
    for r in rows:
        t = float(r["t"])
        ex = {"x": x0 + vx0 * t, "y": y0 + vy0 * t - 0.5 * g * t * t, "vy": vy0 - g * t}
        for k, v in ex.items():
            err = abs(float(r[k]) - v)
            worst = max(worst, err / max(1.0, abs(v)))
    if len(rows) < 100 or abs(float(rows[-1]["t"]) - 1.0) > 1e-12:
        failures.append(f"{label}: {len(rows)} rows ending at t = {rows[-1]['t']}")
    if worst > 1e-9:
        failures.append(f"{label}: closed-form error {worst:.3g} > 1e-9")
    print(f"{label}: {len(rows)} rows, worst relative error {worst:.3g}")
    return json.load(open(os.path.join(out, "summary.json")))


variants = {
    "newmark": ["solid.integrator.type=newmark"],
    "arkode_erk": ["solid.integrator.type=arkode", "solid.integrator.method=erk"],
    "arkode_dirk_klu": ["solid.integrator.type=arkode", "solid.integrator.method=dirk",
                        "solid.integrator.linear_solver=klu"],
    "arkode_dirk_spgmr": ["solid.integrator.type=arkode", "solid.integrator.method=dirk",
                          "solid.integrator.linear_solver=spgmr"],
}
for label, sets in variants.items():
    out = os.path.join(work, label)
    if run(out, sets).returncode != 0:
        continue
    summary = closed_form(out, label)
    reps = summary.get("reports", {})
    key = "newmark_newton_iter" if label == "newmark" else "arkode_steps"
    if key not in reps:
        failures.append(f"{label}: summary.json lacks the per-step report {key}: {sorted(reps)}")
    elif label == "newmark" and reps[key]["mean"] > 1:
        # the constant-acceleration predictor is exact: at most one Newton solve per step
        failures.append(f"{label}: {reps[key]['mean']} Newton iterations per step on free particles")

# restart: 50 steps, checkpoint, 50 more == 100 uninterrupted (Newmark has
# no state beyond pos/vel; ARKODE checkpoints its internal step size)
for label in ("newmark", "arkode_dirk_klu"):
    sets = variants[label]
    part, rest = os.path.join(work, label + "_part"), os.path.join(work, label + "_rest")
    run(part, sets + ["simulation.max_steps=50"])
    r = subprocess.run([mpsfsi, "run", scene, "--out", rest, "--quiet", "--restart",
                        os.path.join(part, "checkpoint.chk")] + sum([["--set", x] for x in sets], []),
                       capture_output=True, text=True, timeout=150)
    if r.returncode != 0:
        failures.append(f"{label} restart exited {r.returncode}: {r.stderr}")
        continue
    full = os.path.join(work, label)
    snaps = sorted(f for f in os.listdir(full) if f.endswith(".vtp"))
    if open(os.path.join(full, snaps[-1]), "rb").read() != open(os.path.join(rest, snaps[-1]), "rb").read():
        failures.append(f"{label} restart: {snaps[-1]} differs from the uninterrupted run")
    else:
        print(f"{label}: restart from step 50 ends byte-identical ({snaps[-1]})")

bad = {
    "rtol0": (["solid.integrator.type=arkode", "solid.integrator.rtol=0"], "rtol"),
    "atol_neg": (["solid.integrator.type=arkode", "solid.integrator.atol=-1"], "atol"),
    "table": (["solid.integrator.type=arkode", "solid.integrator.method=dirk",
              "solid.integrator.table=ARKODE_NOPE"], "ARKODE_SDIRK_2_1_2"),
    "beta": (["solid.integrator.type=newmark", "solid.integrator.beta=0.2"], "2 beta >= gamma"),
    "gamma": (["solid.integrator.type=newmark", "solid.integrator.gamma=0.4"], "gamma"),
}
for label, (sets, fragment) in bad.items():
    r = run(os.path.join(work, "bad_" + label), sets, expect=2)
    if fragment not in r.stderr:
        failures.append(f"bad {label}: stderr lacks '{fragment}': {r.stderr.strip()}")

if failures:
    sys.exit("FAIL:\n" + "\n".join(failures))
print("ok")
