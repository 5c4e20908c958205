#!/usr/bin/env python3
"""Scene test: large-amplitude Gray plate (V_f = 0.05) for >= 10 periods.

Checks: the run is stable (exit 0, tip amplitude bounded), the mechanical
energy of the solid (kinetic + strain, solid_energy.csv) drifts by less than
1% (symplectic integrator, no damping, no external work), and the first tip
peak is within 10% of Gray et al.'s 0.110 m
(refdata/oscillating_plate/dineshadepu_pysph_amplitude_gray.csv).

Usage: plate_large.py MPSFSI CONFIG OUTDIR NH END_TIME
"""
import csv
import os
import subprocess
import sys

GRAY_PEAK = 0.110  # m, refdata README (Gray et al. 2001, digitised)


def main():
    exe, cfg, out, nh, end = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
    cmd = [exe, "run", cfg, "--out", out, "--quiet",
           "--set", f"simulation.spacing={0.02 / nh}",
           "--set", f"simulation.end_time={end}",
           "--set", "simulation.threads=1",
           "--set", "body.plate.mode_vf=0.05",
           "--set", "output.snapshots=false",
           "--set", "solid.energy_every=20"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {r.returncode}\n{r.stderr}")
    t, y = [], []
    with open(os.path.join(out, "probes.csv")) as f:
        for row in csv.DictReader(f):
            t.append(float(row["t"]))
            y.append(float(row["tip_y"]))
    with open(os.path.join(out, "solid_energy.csv")) as f:
        en = [(float(r["t"]), float(r["total"])) for r in csv.DictReader(f)]
    e0 = en[0][1]
    drift = max(abs(e - e0) for _, e in en) / e0
    z = [t[k] for k in range(1, len(t)) if y[k - 1] > 0 >= y[k]]
    periods = len(z) - 1 + (1 if z and z[0] > 0 else 0)
    first_peak = max(y[: len(y) // max(1, int(end / 0.25))] or [0])
    amp_late = max(abs(v) for v in y[len(y) // 2:])
    T = (z[-1] - z[0]) / (len(z) - 1) if len(z) > 1 else float("nan")
    print(f"H/d0 = {nh}: {len(z)} downward crossings (mean period {T:.4f} s; Gray 0.277 s), "
          f"first peak {first_peak:.4f} m (Gray {GRAY_PEAK}), late amplitude {amp_late:.4f} m, "
          f"max energy drift {100 * drift:.4f}%")
    fails = []
    if len(z) < 10:
        fails.append(f"fewer than 10 periods simulated ({len(z)} crossings)")
    if drift >= 0.01:  # task bound for the symplectic integrator
        fails.append(f"energy drift {100 * drift:.3f}% >= 1%")
    # Gray's curve is a digitised SPH result (few % scatter) and our H/d0 = 6-10
    # discretisation error is 2-5% in stiffness: 10% on the peak.
    if abs(first_peak / GRAY_PEAK - 1) > 0.10:
        fails.append(f"first peak {first_peak:.4f} m more than 10% from {GRAY_PEAK} m")
    # Stability: without damping the amplitude neither grows nor collapses.
    if not (0.8 * first_peak < amp_late < 1.2 * first_peak):
        fails.append(f"late amplitude {amp_late:.4f} m vs first peak {first_peak:.4f} m")
    for f in fails:
        print("FAIL:", f)
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
