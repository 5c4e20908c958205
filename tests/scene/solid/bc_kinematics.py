#!/usr/bin/env python3
"""Prescribed-velocity, roller and fixation conditions hold exactly: the
pushed particles move by v t in x and not in y (to rounding: 1e-12 m), the
roller row never moves in y (exactly 0) but is dragged along x, the fixation
column (components = y) never moves in y but follows the push in x, and the far
end of the block moves forward (the push propagates through the elastic body)."""
import csv
import os
import subprocess
import sys

exe, ini, out = sys.argv[1:4]
r = subprocess.run([exe, "run", ini, "--out", out, "--quiet"], capture_output=True, text=True)
if r.returncode:
    sys.exit(f"FAIL: exit {r.returncode}: {r.stderr}")
rows = list(csv.DictReader(open(os.path.join(out, "probes.csv"))))
fails = []
for row in rows:
    t = float(row["t"])
    if abs(float(row["push_x"]) - 0.1 * t) > 1e-12 or abs(float(row["push_y"])) > 1e-12:
        fails.append(f"t = {t}: pushed particle at ({row['push_x']}, {row['push_y']}), expected ({0.1 * t}, 0)")
    if float(row["base_y"]) != 0.0:
        fails.append(f"t = {t}: roller particle moved in y by {row['base_y']}")
    if float(row["frame_y"]) != 0.0:
        fails.append(f"t = {t}: fixation particle moved in y by {row['frame_y']}")
last = rows[-1]
# the far end must have moved forward by a good fraction of the push (1 mm of 2 mm here)
if not float(last["base_x"]) > 0 or not float(last["top_x"]) > 0.25 * 0.1 * float(last["t"]) \
        or not float(last["frame_x"]) > 0.25 * 0.1 * float(last["t"]):
    fails.append(f"far end did not follow the push: base_x {last['base_x']}, top_x {last['top_x']}")
print(f"{len(rows)} samples; at t = {last['t']}: push_x {last['push_x']}, base_x {last['base_x']}, "
      f"base_y {last['base_y']}, top_x {last['top_x']}, frame_x {last['frame_x']}, frame_y {last['frame_y']}")
for f in fails[:10]:
    print("FAIL:", f)
sys.exit(1 if fails else 0)
