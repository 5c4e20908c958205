#!/usr/bin/env python3
"""Compare tip deflection runs of configs/oscillating_plate.ini (V_f = 0.05)
with Gray et al.'s curve (refdata/oscillating_plate/dineshadepu_pysph_amplitude_gray.csv):
first peak, mean period from downward zero crossings, RMS difference over the
reference's time span. Optionally writes a gnuplot PNG.

Usage: compare_gray.py GRAY_CSV [--png OUT.png] LABEL=probes.csv ...
Used for docs/validation-solid.md (not a test).
"""
import csv
import math
import subprocess
import sys


def load(path, gray=False):
    t, y = [], []
    with open(path) as f:
        rows = csv.reader(f) if gray else csv.DictReader(f)
        for r in rows:
            if gray:
                t.append(float(r[0])), y.append(float(r[1]))
            else:
                t.append(float(r["t"])), y.append(float(r["tip_y"]))
    return t, y


def interp(t, y, s):
    if s <= t[0]:
        return y[0]
    for k in range(1, len(t)):
        if t[k] >= s:
            return y[k - 1] + (y[k] - y[k - 1]) * (s - t[k - 1]) / (t[k] - t[k - 1])
    return y[-1]


def stats(t, y):
    z = [t[k - 1] + (t[k] - t[k - 1]) * y[k - 1] / (y[k - 1] - y[k]) for k in range(1, len(t)) if y[k - 1] > 0 >= y[k]]
    T = (z[-1] - z[0]) / (len(z) - 1) if len(z) > 1 else float("nan")
    quarter = [v for s, v in zip(t, y) if s < 0.15]
    return max(quarter), T


def main():
    args = sys.argv[1:]
    gray = args.pop(0)
    png = None
    if args and args[0] == "--png":
        png = args[1]
        args = args[2:]
    tg, yg = load(gray, gray=True)
    pg, Tg = stats(tg, yg)
    print(f"Gray et al. (2001): first peak {pg:.4f} m, period {Tg:.4f} s")
    for a in args:
        label, path = a.split("=", 1)
        t, y = load(path)
        p, T = stats(t, y)
        rms = math.sqrt(sum((interp(t, y, s) - v) ** 2 for s, v in zip(tg, yg)) / len(tg))
        print(f"{label}: first peak {p:.4f} m ({100 * (p / pg - 1):+.1f}%), period {T:.4f} s "
              f"({100 * (T / Tg - 1):+.1f}%), RMS difference {rms:.4f} m ({100 * rms / pg:.1f}% of Gray's peak)")
    if png:
        plot = [f"'{gray}' u 1:2 w p pt 7 ps 0.8 t 'Gray et al. 2001 (digitised)'"]
        plot += [f"'{a.split('=', 1)[1]}' u 1:2 every ::1 w l lw 2 t '{a.split('=', 1)[0]}'" for a in args]
        script = (f"set terminal pngcairo size 900,500; set output '{png}'; set datafile separator ',';"
                  "set xlabel 't [s]'; set ylabel 'tip deflection [m]'; set grid; set key bottom left;"
                  "set xrange [0:1.05]; plot " + ", ".join(plot))
        subprocess.run(["gnuplot", "-e", script], check=True)


if __name__ == "__main__":
    main()
