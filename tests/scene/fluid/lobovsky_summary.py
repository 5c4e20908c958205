#!/usr/bin/env python3
"""Summary of finished Lobovsky runs (configs/dam_break_lobovsky.ini), for comparing time
steps, schemes or builds (docs/validation-fluid.md, section 3, "Time step").

usage: lobovsky_summary.py OUTDIR [OUTDIR ...]

Per run: steps and wall time (summary.json); surge front x = probe + d0/2 at 0.10, 0.20,
0.30, 0.35 s (linear between probe samples) against the five-code consensus; arrival = first
sample with the front at x >= 1.60 m; window means of the four wall probes. If the run wrote
snapshots (output.every of a few ms), also the right-wall impulse (sum over the right wall's
particles of pressure x d0, trapezoid in time) and the change of the fluid's x-momentum over
0.40-0.45, 0.45-0.50 and 0.50-0.60 s. Not a test: it asserts nothing."""
import sys

import check_lobovsky as cl
import fluidscene as fs

WINDOWS = [(0.4, 0.5), (0.5, 0.6), (0.6, 0.8), (0.8, 1.0)]
IMPULSE_WINDOWS = [(0.40, 0.45), (0.45, 0.50), (0.50, 0.60)]
PROBES = ["p_3mm", "p_15mm", "p_30mm", "p_80mm"]
TANK_LENGTH = 1.61


def interp(t, y, x):
    for i in range(1, len(t)):
        if t[i] >= x:
            f = (x - t[i - 1]) / (t[i] - t[i - 1])
            return y[i - 1] + f * (y[i] - y[i - 1])
    return float("nan")


def window_mean(t, y, a, b):
    v = [y[i] for i in range(len(t)) if a <= t[i] < b]
    return sum(v) / len(v) if v else float("nan")


def wall_history(outdir, d0, rho):
    """[(t, fluid x-momentum, right-wall force)] from the run's snapshots."""
    rows = []
    for path in fs.snapshots(outdir):
        s = fs.snapshot(path)
        px = sum(rho * d0 * d0 * u[0] for u, r in zip(s["vel"], s["role"]) if r == 0)
        fx = sum(p * d0 for (x, y), p, r in zip(s["points"], s["pressure"], s["role"])
                 if r == 1 and x > TANK_LENGTH - d0 and 0 < y < 0.6)
        rows.append((fs.snapshot_time(path), px, fx))
    return rows


def print_impulses(rows):
    for a, b in IMPULSE_WINDOWS:
        sel = [r for r in rows if a - 1e-9 <= r[0] <= b + 1e-9]
        if len(sel) < 2:
            continue
        imp = sum(0.5 * (sel[k][2] + sel[k + 1][2]) * (sel[k + 1][0] - sel[k][0])
                  for k in range(len(sel) - 1))
        print("  %.2f-%.2f s: right-wall impulse %.3f N s/m, fluid x-momentum change %+.3f N s/m"
              % (a, b, imp, sel[-1][1] - sel[0][1]))


def main():
    for outdir in sys.argv[1:]:
        s = fs.summary(outdir)
        d0 = s["spacing"]
        P = fs.probes(outdir)
        print("%s: %d steps, %.1f s wall" % (outdir, s["steps"], s["wall_time"]))
        fronts = []
        for t, x in cl.REF:
            xf = interp(P["t"], P["front"], t) + 0.5 * d0
            fronts.append("%.4f m (%+.1f %%)" % (xf, 100 * (xf / x - 1)))
        fronts = " / ".join(fronts)
        print("  front at 0.10 / 0.20 / 0.30 / 0.35 s: " + fronts)
        arrival = next((t for t, f in zip(P["t"], P["front"]) if f + 0.5 * d0 >= 1.60), float("nan"))
        print("  arrival (front >= 1.60 m): %.3f s" % arrival)
        for name in PROBES:
            if name in P:
                means = [window_mean(P["t"], P[name], a, b) for a, b in WINDOWS]
                print("  %-7s means over %s: %s Pa" % (name, " / ".join("%.1f-%.1f" % w for w in WINDOWS),
                                                     " / ".join("%.0f" % m for m in means)))
        if fs.snapshots(outdir):
            print_impulses(wall_history(outdir, d0, 1000.0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
