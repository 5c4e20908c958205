#!/usr/bin/env python3
"""The wedge's structure alone converges: configs/elastic_wedge.ini without water
(its [solid], [body.wedge], [group.*], [bc.*] and d_C probe, nothing else) under a
uniform vertical body force on the solid. usage: check_wedge_static.py MPSFSI INI WORKDIR

The normal load q = rho_S h g cos(beta) (g = 10,700 m/s^2: 1.14 MN/m^2, about 1 mm
at C) is compared with a clamped-clamped plane-strain Timoshenko beam of the face's
length L = 0.6 m / cos(beta) at mid-span, q L^4 / (384 EI) + q L^2 / (8 kappa G h)
(kappa = 5/6; EI = E h^3 / (12 (1 - nu^2))). The static value is the mean of d_C
over the whole periods of the undamped response in 20 ms (11-12 periods).

Asserted at delta/d0 = 3, 4, 5: each within 8 % of the beam, and the deflection
does not grow with the resolution (d(3) >= d(4) >= d(5)). Measured -1.7 / -3.1 /
-5.3 %. Why 8 %: the clamps hold the end particle columns, whose centres lie d0/2
inside the face's ends (0.600 m apart: -5.8 % of the bending part at any
resolution), and the midpoint quadrature across 3-5 particles makes bending
1-4 % softer (docs/validation-solid.md section 3). Before the keel seam was closed
(core/src/scene.c, plate_points) delta/d0 = 4 gave +5.6 % between -1.7 and -6.0 %:
the monotonicity catches a keel that acts as a hinge (docs/validation-wedge.md,
"Time step of the impact")."""
import configparser
import csv
import math
import os
import subprocess
import sys

G = 10700.0
KEEP = ("solid", "solid.integrator", "body.wedge", "probe.d_C")


def static_ini(src, path):
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",), strict=False, interpolation=None)
    cp.optionxform = str
    cp.read(src)
    out = configparser.ConfigParser(interpolation=None)
    out.optionxform = str
    out["simulation"] = {"end_time": "0.02", "spacing": cp["simulation"]["spacing"], "dt_max": "1e-5",
                         "domain": "-1.0 -0.5 1.0 1.0", "threads": "1"}
    for sec in cp.sections():
        if sec in KEEP or sec.startswith("group.") or sec.startswith("bc."):
            out[sec] = dict(cp[sec])
    out["effect.gravity"] = {"g": "0 %g" % G, "roles": "solid"}
    out["output"] = {"every": "1"}
    with open(path, "w") as f:
        out.write(f)
    return cp


def beam(cp):
    w = cp["body.wedge"]
    E, nu, h, rho = (float(w[k]) for k in ("e", "nu", "thickness", "rho"))
    b = math.radians(float(w["deadrise"]))
    L = float(w["half_width"]) / math.cos(b)
    q = rho * h * G * math.cos(b)
    EI = E * h ** 3 / (12 * (1 - nu ** 2))
    return q * L ** 4 / (384 * EI) + q * L ** 2 / (8 * (5 / 6) * E / (2 * (1 + nu)) * h)


def static_mean(out):
    r = [(float(a["t"]), float(a["d_c"])) for a in csv.DictReader(open(os.path.join(out, "probes.csv")))]
    m = sum(v for _, v in r) / len(r)
    up = [i for i in range(1, len(r)) if r[i - 1][1] < m <= r[i][1]]
    seg = r[up[0]:up[-1]]
    return sum(v for _, v in seg) / len(seg), len(up) - 1


def main():
    exe, ini, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    path = os.path.join(work, "wedge_static.ini")
    cp = static_ini(ini, path)
    ref = beam(cp)
    fails, d = [], []
    for ratio in (3, 4, 5):
        out = os.path.join(work, "d%d" % ratio)
        sp = "%.9g" % (float(cp["body.wedge"]["thickness"]) / ratio)
        r = subprocess.run([exe, "run", path, "--out", out, "--quiet", "--set", "simulation.spacing=" + sp],
                           capture_output=True, text=True)
        if r.returncode:
            sys.exit("FAIL: delta/d0 = %d: exit %d: %s" % (ratio, r.returncode, r.stderr.strip()))
        w, periods = static_mean(out)
        d.append(w)
        err = w / ref - 1
        print("delta/d0 = %d: static d_C %.4f mm over %d periods, beam %.4f mm, %+.1f %%" % (ratio, w * 1e3, periods, ref * 1e3, 100 * err))
        if abs(err) > 0.08:
            fails.append("delta/d0 = %d: %+.1f %% from the beam (limit 8 %%)" % (ratio, 100 * err))
    if not (d[0] >= d[1] >= d[2]):
        fails.append("the static deflection grows with the resolution: %s mm" % " / ".join("%.4f" % (x * 1e3) for x in d))
    for f in fails:
        print("FAIL:", f)
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
