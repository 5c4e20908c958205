#!/usr/bin/env python3
"""Scene test: free elastic body, spinning and translating, gravity off
(configs/spinning_body.ini). Over >= 10^4 integrator sub-steps the total
linear momentum must stay constant to 1e-12 relative and the angular
momentum about the origin to 1e-10 (the elastic forces are equal-and-opposite
pair terms of a rotation-invariant energy, paper Eq. 11, and velocity Verlet
preserves both momenta exactly; only rounding remains). The mechanical energy
is bounded (symplectic): 1e-3 relative.

Usage: spinning_body.py MPSFSI CONFIG OUTDIR
"""
import csv
import json
import math
import os
import subprocess
import sys


def main():
    exe, cfg, out = sys.argv[1:4]
    cmd = [exe, "run", cfg, "--out", out, "--quiet", "--set", "simulation.threads=1",
           "--set", "output.snapshots=false"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {r.returncode}\n{r.stderr}")
    with open(os.path.join(out, "solid_energy.csv")) as f:
        rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    with open(os.path.join(out, "summary.json")) as f:
        summ = json.load(f)
    sub = summ.get("reports", {}).get("solid_substeps", {})
    nsub = sub.get("mean", 0) * sub.get("count", 0)
    r0 = rows[0]
    p0 = math.hypot(r0["px"], r0["py"])
    dp = max(math.hypot(r["px"] - r0["px"], r["py"] - r0["py"]) for r in rows) / p0
    dl = max(abs(r["lz"] - r0["lz"]) for r in rows) / abs(r0["lz"])
    de = max(abs(r["total"] - r0["total"]) for r in rows) / r0["total"]
    smax = max(r["strain"] for r in rows)
    print(f"{nsub:.0f} sub-steps: max |dP|/|P| = {dp:.3e}, max |dL|/|L| = {dl:.3e}, max |dE|/E = {de:.3e}, "
          f"peak strain energy {smax:.3e} J/m of {r0['total']:.3e}")
    fails = []
    if nsub < 1e4:
        fails.append(f"only {nsub:.0f} sub-steps (need 10^4)")
    if dp >= 1e-12:
        fails.append(f"linear momentum drift {dp:.3e} >= 1e-12")
    if dl >= 1e-10:
        fails.append(f"angular momentum drift {dl:.3e} >= 1e-10")
    if de >= 1e-3:
        fails.append(f"energy drift {de:.3e} >= 1e-3")
    if not smax > 1e-4 * r0["total"]:  # the body must really deform, else the test is empty
        fails.append("the body hardly deforms: the test would not exercise the elastic forces")
    for f in fails:
        print("FAIL:", f)
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
