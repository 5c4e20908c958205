#!/usr/bin/env python3
"""Tabulate and plot the integrator comparison made by compare.sh.

usage: compare.py OUT_DIR REPO_ROOT [--docs]
Reads OUT_DIR/runs.txt, each run's probes.csv, summary.json and .time file;
writes OUT_DIR/table.md, OUT_DIR/compare.dat, OUT_DIR/compare.png (gnuplot);
with --docs copies the PNG to docs/validation-integrators.png and replaces the
block between the table markers of docs/validation-integrators.md.
"""
import json, os, shutil, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plate_metrics import metrics  # noqa: E402

T_THEORY = 0.2541  # s, linear Euler-Bernoulli theory for H = 0.02 m (refdata README)
out, root = sys.argv[1], sys.argv[2]
docs = len(sys.argv) > 3 and sys.argv[3] == "--docs"

runs = []
for line in open(os.path.join(out, "runs.txt")):
    label = line.split()[0]
    d = os.path.join(out, label)
    period, amp = metrics(os.path.join(d, "probes.csv"))
    user, sys_, wall = (float(x) for x in open(os.path.join(out, label + ".time")).read().split())
    s = json.load(open(os.path.join(d, "summary.json")))
    rep = {k: v["mean"] for k, v in s.get("reports", {}).items()}
    solid = sum(h["wall_time"] for h in s["hooks"] if h["stage"] == "SOLID")
    dt = s["simulated_time"] / s["steps"]
    runs.append(dict(label=label, period=period, amp=amp, cpu=user + sys_, wall=wall, solid=solid,
                     steps=s["steps"], dt=dt, rep=rep))

ref = next(r for r in runs if r["label"] == "symplectic")


def work(r):
    rp = r["rep"]
    if "newmark_newton_iter" in rp:
        return (f"{rp['newmark_newton_iter']:.2f} Newton it., KLU {1e3 * rp['newmark_linsolve_s']:.1f} ms, "
                f"Jacobian {1e3 * rp['newmark_jacobian_s']:.1f} ms")
    if "arkode_steps" in rp:
        s = f"{rp['arkode_steps']:.1f} int. steps, {rp['arkode_rhs_evals']:.0f} RHS"
        if "arkode_newton_iter" in rp:
            s += f", {rp['arkode_newton_iter']:.1f} Newton it., {rp.get('arkode_lin_iter', 0):.0f} lin. it."
        return s
    if "solid_substeps" in rp:
        return f"{rp['solid_substeps']:.0f} sub-steps"
    return ""


lines = ["| run | outer dt [s] | period [s] | period err. vs ref. | amplitude [m] | amplitude err. vs ref. "
         "| period vs theory 0.2541 s | CPU [s] | SOLID stage wall [s] | work per outer step |",
         "|---|---|---|---|---|---|---|---|---|---|"]
dat = []
for r in runs:
    pe = r["period"] / ref["period"] - 1.0
    ae = r["amp"] / ref["amp"] - 1.0
    lines.append(f"| {r['label']} | {r['dt']:.3g} | {r['period']:.5f} | {100 * pe:+.3f}% | {r['amp']:.6f} | "
                 f"{100 * ae:+.3f}% | {100 * (r['period'] / T_THEORY - 1):+.2f}% | {r['cpu']:.1f} | "
                 f"{r['solid']:.1f} | {work(r)} |")
    if r is not ref:
        fam = r["label"].split("_rtol")[0].split("_dt")[0]
        dat.append((fam, r["cpu"], max(abs(pe), 1e-9), max(abs(ae), 1e-9), r["label"]))
table = "\n".join(lines) + "\n"
open(os.path.join(out, "table.md"), "w").write(table)
print(table)

fams = sorted({d[0] for d in dat})
with open(os.path.join(out, "compare.dat"), "w") as f:
    for fam in fams:
        f.write(f"# {fam}\n")
        for d in sorted((d for d in dat if d[0] == fam), key=lambda d: d[1]):
            f.write(f"{d[1]:.4g} {d[2]:.4g} {d[3]:.4g} {d[4]}\n")
        f.write("\n\n")
png = os.path.join(out, "compare.png")
plots = ", ".join(f"'{out}/compare.dat' index {i} using 1:2 with linespoints pt {i + 4} ps 1.5 title '{fam}'"
                  .replace("_", "\\\\_") for i, fam in enumerate(fams))
plots2 = ", ".join(f"'{out}/compare.dat' index {i} using 1:3 with linespoints pt {i + 4} ps 1.5 title '{fam}'"
                   .replace("_", "\\\\_") for i, fam in enumerate(fams))
gp = f"""set terminal pngcairo size 1200,500 noenhanced
set output '{png}'
set multiplot layout 1,2 title 'Gray plate H/d0 = 5, V_f = 0.01: error vs the symplectic reference, against CPU time'
set logscale xy
set grid
set xlabel 'CPU time of the run [s] (1 thread)'
set ylabel '|period error|'
set key bottom left
plot {plots}
set ylabel '|amplitude error|'
plot {plots2}
unset multiplot
"""
subprocess.run(["gnuplot"], input=gp.replace("\\\\_", "_"), text=True, check=True)
print("wrote", png)
if docs:
    shutil.copy(png, os.path.join(root, "docs", "validation-integrators.png"))
    md = os.path.join(root, "docs", "validation-integrators.md")
    text = open(md).read()
    b, e = "<!-- table:begin -->\n", "<!-- table:end -->"
    i, j = text.index(b) + len(b), text.index(e)
    open(md, "w").write(text[:i] + table + text[j:])
    print("updated", md)
