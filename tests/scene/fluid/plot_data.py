#!/usr/bin/env python3
"""Turn validation run folders into plain columns for plots.gp.
usage: plot_data.py OUT_DIR   (reads OUT_DIR/{dam_break/d*,lobovsky,lobovsky_courant0.2,hydrostatic}, writes OUT_DIR/plot/*.dat)"""
import glob
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fluidscene as fs  # noqa: E402

A, G = 0.1, 9.81


def write(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write(" ".join("%.6g" % x for x in r) + "\n")


def main():
    out = sys.argv[1]
    pd = os.path.join(out, "plot")
    os.makedirs(pd, exist_ok=True)
    for d in sorted(glob.glob(os.path.join(out, "dam_break", "d*"))):
        if not os.path.exists(os.path.join(d, "probes.csv")):
            continue
        d0 = float(os.path.basename(d)[1:])
        P = fs.probes(d)
        write(os.path.join(pd, "db_front_a%d.dat" % round(A / d0)),
              [(t * math.sqrt(2 * G / A), (x + 0.5 * d0) / A) for t, x in zip(P["t"], P["front"])])
    for run, name in (("lobovsky", "lob_front.dat"), ("lobovsky_courant0.2", "lob_front_courant0.2.dat")):
        lob = os.path.join(out, run)
        if os.path.exists(os.path.join(lob, "probes.csv")):
            P = fs.probes(lob)
            d0 = fs.summary(lob)["spacing"]
            write(os.path.join(pd, name), [(t, x + 0.5 * d0) for t, x in zip(P["t"], P["front"])])
    lob = os.path.join(out, "lobovsky")
    if os.path.exists(os.path.join(lob, "probes.csv")):
        P = fs.probes(lob)
        keys = ["p_3mm", "p_15mm", "p_30mm", "p_80mm"]
        write(os.path.join(pd, "lob_p.dat"), [[P["t"][k]] + [P[c][k] for c in keys] for k in range(len(P["t"]))])
    hs = os.path.join(out, "hydrostatic")
    if os.path.exists(os.path.join(hs, "probes.csv")):
        P = fs.probes(hs)
        keys = sorted(k for k in P if k.startswith("p_y"))
        write(os.path.join(pd, "hs_p.dat"), [[P["t"][k]] + [P[c][k] for c in keys] for k in range(len(P["t"]))])


if __name__ == "__main__":
    main()
