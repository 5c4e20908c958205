#!/usr/bin/env python3
"""Results must not depend on the number of OpenMP threads: the same scene run
with simulation.threads = 1 and = 2 must give byte-identical probes.csv and
final snapshot (neighbour lists are sorted, reductions are per particle).

usage: check_threads.py MPSFSI SCENE WORKDIR [--set k=v ...]"""
import os, subprocess, sys
mpsfsi, scene, work = sys.argv[1:4]
extra = sys.argv[4:]
outs = []
for n in (1, 2):
    out = os.path.join(work, f"threads{n}")
    cmd = [mpsfsi, "run", scene, "--out", out, "--quiet", "--set", f"simulation.threads={n}"] + extra
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {r.returncode}: {r.stderr}")
    outs.append(out)
a, b = outs
pa, pb = (open(os.path.join(o, "probes.csv"), "rb").read() for o in outs)
if pa != pb:
    sys.exit("FAIL: probes.csv differs between 1 and 2 threads")
snaps = sorted(f for f in os.listdir(a) if f.endswith(".vtp") and f not in ("last_good.vtp", "failure.vtp"))
if not snaps or open(os.path.join(a, snaps[-1]), "rb").read() != open(os.path.join(b, snaps[-1]), "rb").read():
    sys.exit(f"FAIL: final snapshot differs between 1 and 2 threads")
print(f"identical with 1 and 2 threads ({len(pa.splitlines())} probe rows, {snaps[-1]})")
print("1 passed, 0 failed")
