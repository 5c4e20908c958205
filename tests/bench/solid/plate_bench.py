#!/usr/bin/env python3
"""Benchmark: solid particle-steps per second on the Gray oscillating plate
(configs/oscillating_plate.ini, V_f = 0.05). A timing, never a pass/fail on
speed: it fails only if the run itself fails.

Usage: plate_bench.py MPSFSI CONFIG OUTDIR H_OVER_D0 END_TIME [THREADS] [INTEGRATOR]
particle-steps = solid particles x integrator sub-steps; the rate is over the
SOLID stage (the integrator with the model), and the whole run's wall time is
printed too.
"""
import json
import os
import subprocess
import sys
import time


def main():
    exe, cfg, out, nh, end = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), float(sys.argv[5])
    threads = sys.argv[6] if len(sys.argv) > 6 else "1"
    integ = sys.argv[7] if len(sys.argv) > 7 else "symplectic"
    cmd = [exe, "run", cfg, "--out", out, "--quiet",
           "--set", f"simulation.spacing={0.02 / nh}", "--set", f"simulation.end_time={end}",
           "--set", f"simulation.threads={threads}", "--set", "output.snapshots=false",
           "--set", "solid.energy_every=0", "--set", f"solid.integrator.type={integ}"]
    if integ == "symplectic":
        cmd += ["--set", "solid.integrator.safety=0.8"]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode:
        sys.exit(f"run failed ({r.returncode}): {r.stderr}")
    s = json.load(open(os.path.join(out, "summary.json")))
    ns = s["particles"]["solid"]
    sub = s.get("reports", {}).get("solid_substeps", {})
    nsub = sub.get("mean", 1) * sub.get("count", s["steps"])
    solid_wall = sum(h["wall_time"] for h in s["hooks"] if h["stage"] == "SOLID")
    cpu = os.times()
    print(f"plate H/d0 = {nh}: {ns} solid particles, {nsub:.0f} sub-steps over {end} s, {integ}, threads {threads}: "
          f"SOLID stage {solid_wall:.2f} s -> {ns * nsub / solid_wall:.3g} particle-steps/s; "
          f"run wall {s['wall_time']:.2f} s (process {wall:.2f} s); CPU time {cpu.children_user + cpu.children_system:.2f} s "
          f"-> {ns * nsub / (cpu.children_user + cpu.children_system):.3g} particle-steps per CPU-second "
          f"(on a loaded machine the CPU time is the fair figure for 1 thread)")


if __name__ == "__main__":
    main()
