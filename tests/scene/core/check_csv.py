#!/usr/bin/env python3
"""CSV particle import: positions and per-particle velocities from the file.
With no force the motion is x0 + v0 t exactly (to round-off, tolerance 1e-12 m
on O(1) values); the relative path of the CSV is resolved against the INI's
folder (the test runs from another working directory)."""
import csv, os, subprocess, sys
mpsfsi, scene, out = (os.path.abspath(a) for a in sys.argv[1:4])
r = subprocess.run([mpsfsi, "run", scene, "--out", out, "--quiet"], capture_output=True, text=True, cwd="/")
if r.returncode != 0:
    sys.exit(f"FAIL: exit {r.returncode}: {r.stderr}")
rows = list(csv.DictReader(open(os.path.join(out, "probes.csv"))))
for row in rows:
    t = float(row["t"])
    expect = {"ax": 0.0 + 1.0 * t, "by": 0.0 + 2.0 * t, "cx": 1.0 - t, "cy": -t}
    for k, v in expect.items():
        if abs(float(row[k]) - v) > 1e-12:
            sys.exit(f"FAIL: t={t} {k}={row[k]} expected {v}")
assert abs(float(rows[-1]["t"]) - 0.5) < 1e-12
print(f"{len(rows)} rows on the straight lines")
print("1 passed, 0 failed")
