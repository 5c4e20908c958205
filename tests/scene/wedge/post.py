#!/usr/bin/env python3
"""Post-processing for tests/scene/wedge/validate.sh (standard library only).

  post.py snap OUTDIR TIME CSV      particles of the snapshot nearest TIME:
                                    x y value r g b kind (fluid: pressure [MPa],
                                    solid: sigma_xx [MPa]; rgb of a diverging
                                    colour map for the solid, for gnuplot)
  post.py series OUTDIR DAT         probes.csv -> whitespace table for gnuplot,
                                    with t in ms and d_C, d_D* in mm, p in MPa
  post.py summary JSON RUN...       RUN = label:outdir; writes the wall time,
                                    steps, particles and the scene's numbers
                                    (wedge: d_C and p_A against Scolan 2004;
                                    panels: D3, D5, peak P1..P5) of every run
"""
import json
import math
import os
import sys

import slam
import vtp

REF = "/work/shared/refdata/elastic_wedge/fsietvf_zhang_2021_high_speed_water_entry_of_an_elastic_wedge_"


def colour(v, vmax):
    """Blue (compression) - white - red (tension) for sigma_xx."""
    a = max(-1.0, min(1.0, v / vmax)) if vmax > 0 else 0.0
    if a >= 0:
        r, g, b = 255, int(255 * (1 - a)), int(255 * (1 - a))
    else:
        r, g, b = int(255 * (1 + a)), int(255 * (1 + a)), 255
    return r, g, b


def cmd_snap(outdir, time, csvpath):
    snaps = vtp.read_pvd(vtp.find_pvd(outdir))
    t, path = min(snaps, key=lambda s: abs(s[0] - time))
    if abs(t - time) > 0.05 * time:
        print("%s: no snapshot near t = %g s (nearest %g s): skipped" % (outdir, time, t))
        sys.exit(3)
    _, a = vtp.read_vtp(path)
    sig = [s for s, r in zip(a["sigma_xx"], a["role"]) if r == slam.SOLID]
    smax = max(abs(s) for s in sig) if sig else 1.0
    pmax = max([p for p, r in zip(a["pressure"], a["role"]) if r == slam.FLUID] + [1.0])
    with open(csvpath, "w") as f:
        f.write("# snapshot t = %.6g s (asked %.6g s) from %s; |sigma_xx| max %.4g MPa; pmax %.6g MPa\n"
                % (t, time, path, smax / 1e6, pmax / 1e6))
        for p, r, pr, s in zip(a["Points"], a["role"], a["pressure"], a["sigma_xx"]):
            if r == slam.FLUID:
                f.write("%.6g %.6g %.6g 0 0 0 fluid\n" % (p[0], p[1], pr / 1e6))
            elif r == slam.SOLID:
                c = colour(s, smax)
                f.write("%.6g %.6g %.6g %d %d %d solid\n" % (p[0], p[1], s / 1e6, *c))
            elif r == slam.WALL:
                f.write("%.6g %.6g 0 128 128 128 wall\n" % (p[0], p[1]))
    print("%s: t = %.6g s" % (csvpath, t))


def cmd_series(outdir, datpath):
    pr = slam.read_probes(outdir)
    keys = [k for k in pr if k != "t"]
    with open(datpath, "w") as f:
        f.write("t_ms " + " ".join(keys) + "\n# p in MPa, d in mm, F in MN/m\n")
        for i, t in enumerate(pr["t"]):
            vals = []
            for k in keys:
                v = pr[k][i]
                vals.append(v / 1e6 if k.startswith(("p_", "f_")) else v * 1e3)
            f.write("%.6g " % (t * 1e3) + " ".join("%.6g" % v for v in vals) + "\n")


def ref_curve(name):
    path = REF + name + ".csv"
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return [tuple(float(x) for x in line.split(",")) for line in f if line.strip()]


def wedge_numbers(out, pr):
    t = pr["t"]
    sc = slam.Scene(out, "wedge")
    n = {"keel_pressure_0.1_0.4ms_MPa": slam.mean_over(t, pr["p_a"], 1e-4, 4e-4) / 1e6,
         "wagner_keel_pressure_MPa": sc.keel_pressure() / 1e6}
    for tm, ref in ((0.83e-3, 1.7e-3), (1.22e-3, 5.0e-3), (1.67e-3, 8.3e-3), (2.2e-3, 11.1e-3)):
        if t[-1] >= tm:
            d = slam.series_at(tm, t, pr["d_c"])
            n["d_C_%.2fms_mm" % (tm * 1e3)] = d * 1e3
            n["d_C_%.2fms_error_vs_scolan_pct" % (tm * 1e3)] = 100 * (d / ref - 1)
    ref = ref_curve("y_displacement_analytical")
    if ref:
        errs = [slam.series_at(tr, t, pr["d_c"]) - dr for tr, dr in ref if 2e-4 <= tr <= min(2.2e-3, t[-1])]
        n["d_C_rms_diff_0.2_2.2ms_mm"] = 1e3 * math.sqrt(sum(e * e for e in errs) / len(errs))
    refp = ref_curve("pressure_point_A_analytical")
    if refp:
        errs = [slam.series_at(tr, t, pr["p_a"]) - 1e7 * pr_ for tr, pr_ in refp if 2e-4 <= tr <= min(2.2e-3, t[-1])]
        n["p_A_rms_diff_0.2_2.2ms_MPa"] = math.sqrt(sum(e * e for e in errs) / len(errs)) / 1e6
    return n


def panel_numbers(out, pr):
    t = pr["t"]
    n = {}
    for k in ("d_d3", "d_d5"):
        i = max(range(len(t)), key=lambda j: pr[k][j])
        n[k + "_max_mm"] = pr[k][i] * 1e3
        n[k + "_max_time_ms"] = t[i] * 1e3
        n[k + "_end_mm"] = pr[k][-1] * 1e3
    for k in ("p_p1", "p_p2", "p_p3", "p_p4", "p_p5"):
        i = max(range(len(t)), key=lambda j: pr[k][j])
        n[k + "_peak_kPa"] = pr[k][i] / 1e3
        n[k + "_peak_time_ms"] = t[i] * 1e3
    return n


def interface(out, body):
    """Largest number of fluid particles inside the structure and largest gap
    on the wetted face [d0] over all snapshots (measures of slam.py)."""
    sc = slam.Scene(out, body)
    snaps = vtp.read_pvd(vtp.find_pvd(out))
    _, s0 = vtp.read_vtp(snaps[0][1])
    layer = slam.bottom_layer(sc, s0)
    worst_in, worst_gap = 0, 0.0
    for t, path in snaps:
        _, s = vtp.read_vtp(path)
        inside, gmax, _, _ = slam.interface_measures(sc, s, layer, t)
        worst_in, worst_gap = max(worst_in, inside), max(worst_gap, gmax)
    return {"fluid_inside_structure_max": worst_in, "gap_on_wetted_face_max_d0": worst_gap,
            "snapshots": len(snaps)}


def cmd_summary(jsonpath, runs):
    res = {}
    for run in runs:
        label, out = run.split(":", 1)
        entry = {"outdir": out}
        try:
            s = slam.read_summary(out)
            entry.update({k: s.get(k) for k in ("status", "exit_code", "message", "wall_time", "steps",
                                                "simulated_time", "end_time", "spacing", "particles")})
            pr = slam.read_probes(out)
            entry["numbers"] = wedge_numbers(out, pr) if "p_a" in pr else panel_numbers(out, pr)
            entry["interface"] = interface(out, "wedge" if "p_a" in pr else "panel")
        except (OSError, KeyError, ValueError, ZeroDivisionError) as e:
            entry["error"] = str(e)
        res[label] = entry
    with open(jsonpath, "w") as f:
        json.dump(res, f, indent=1, sort_keys=True)
    print(json.dumps(res, indent=1, sort_keys=True))


def main():
    cmd = sys.argv[1]
    if cmd == "snap":
        cmd_snap(sys.argv[2], float(sys.argv[3]), sys.argv[4])
    elif cmd == "series":
        cmd_series(sys.argv[2], sys.argv[3])
    elif cmd == "summary":
        cmd_summary(sys.argv[2], sys.argv[3:])
    else:
        sys.exit("unknown command " + cmd)


if __name__ == "__main__":
    main()
