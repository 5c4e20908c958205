#!/usr/bin/env python3
"""Speed of the fluid.mps plugin (benchmark, never a pass/fail gate on time).

usage: bench_dam_break.py MPSFSI CONFIG OUTBASE [--spacings ...] [--solvers cholmod pcg] [--end T] [--threads N]

Runs the Lobovsky dam break (configs/dam_break_lobovsky.ini; 7,200 fluid
particles at d0 = 5 mm) for a short physical time at each spacing (defaults 6, 3, 1.5 mm: ~5k, 20k, 80k fluid particles) and PPE solver
and prints particle-steps per second and the time split: neighbour search / PPE
assembly / PPE solve / rest, from the run's summary.json (per-hook wall times).
Exits non-zero only if a run fails.
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scene", "fluid"))
import fluidscene as fs  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("config")
    ap.add_argument("outbase")
    ap.add_argument("--spacings", type=float, nargs="+", default=[0.006, 0.003, 0.0015])
    ap.add_argument("--solvers", nargs="+", default=["cholmod", "pcg"])
    ap.add_argument("--end", type=float, default=0.05)
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    print("%-8s %-8s %7s %6s %12s %7s %7s %7s %7s %8s" % ("d0", "solver", "fluid", "steps", "part-steps/s",
                                                         "nbr%", "asm%", "solve%", "rest%", "wall[s]"))
    failed = 0
    for d0 in a.spacings:
        for solver in a.solvers:
            out = os.path.join(a.outbase, "d%g_%s" % (d0, solver))
            sets = ["simulation.spacing=%g" % d0, "simulation.end_time=%g" % a.end, "fluid.ppe_solver=%s" % solver,
                    "output.snapshots=false", "simulation.threads=%d" % a.threads]
            rc, _ = fs.run(a.exe, a.config, out, sets)
            if rc != 0:
                print("%-8g %-8s run failed (exit %d)" % (d0, solver, rc))
                failed += 1
                continue
            s = fs.summary(out)
            hooks = {h["hook"]: h["wall_time"] for h in s["hooks"]}
            total = sum(hooks.values())
            nbr, asm, sol = hooks.get("neighbour_search", 0), hooks.get("ppe_assemble", 0), hooks.get("ppe_solve", 0)
            nf = s["particles"]["fluid"]
            print("%-8g %-8s %7d %6d %12.0f %7.1f %7.1f %7.1f %7.1f %8.2f" % (
                d0, solver, nf, s["steps"], nf * s["steps"] / s["wall_time"], 100 * nbr / total, 100 * asm / total,
                100 * sol / total, 100 * (total - nbr - asm - sol) / total, s["wall_time"]))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
