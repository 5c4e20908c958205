#!/usr/bin/env python3
"""Period and amplitude of the plate tip from probes.csv (column tip_y).

Period: the second zero crossing of the tip displacement (upward, one full
period after the release at y = 0), linearly interpolated between samples;
if the run is shorter, twice the first (downward) crossing. Amplitude: the
first maximum, refined by a parabola through the three samples around it.
usage: plate_metrics.py probes.csv  -> prints "period amplitude"
"""
import csv, sys


def metrics(path):
    rows = list(csv.DictReader(open(path)))
    t = [float(r["t"]) for r in rows]
    y = [float(r["tip_y"]) for r in rows]
    cross = []
    for k in range(1, len(y)):
        if t[k] > 0.01 and (y[k - 1] > 0) != (y[k] > 0):
            cross.append(t[k - 1] + (t[k] - t[k - 1]) * y[k - 1] / (y[k - 1] - y[k]))
    if not cross:
        raise SystemExit(f"{path}: no zero crossing of tip_y")
    period = cross[1] if len(cross) > 1 else 2.0 * cross[0]
    k = max(range(1, len(y) - 1), key=lambda i: y[i] if t[i] < cross[0] else -1e30)
    a, b, c = y[k - 1], y[k], y[k + 1]
    den = a - 2 * b + c
    amp = b - (a - c) ** 2 / (8 * den) if den != 0 else b
    return period, amp


if __name__ == "__main__":
    p, a = metrics(sys.argv[1])
    print(f"{p:.9g} {a:.9g}")
