#!/usr/bin/env python3
"""The thread guard (core/src/threads.h) and thread-count independence, end to end.

Runs the Lobovsky dam break (7,200 fluid particles: above the plugins' 4,096-particle
threshold for parallel loops) for a short time three ways and asserts:
  1. one thread, and two threads with the guard off: the same probes.csv, byte for byte
     (results do not depend on the thread count);
  2. two threads while as many busy processes as the machine has cores run beside them:
     the guard reduces the count (summary.json: threads.reductions >= 1, fewest = 1; with
     every core busy, the run's threads wait for a core for far more than the guard's
     threshold of 0.25 threads' worth of a 0.1 s window), and probes.csv is again the same
     byte for byte, although the count changed during the run.
The runs use the program's own OpenMP wait settings (the variables that would choose a
policy are removed from the environment).

usage: check_thread_guard.py MPSFSI CONFIG OUTDIR [end_time]
"""
import filecmp
import os
import subprocess
import sys

import fluidscene


def run(exe, cfg, out, sets, env):
    cmd = [exe, "run", cfg, "--out", out, "--set", "output.snapshots=false"]
    for s in sets:
        cmd += ["--set", s]
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    if res.returncode != 0:
        sys.stdout.write(res.stdout[-4000:])
        sys.exit("FAIL: %s exited %d" % (" ".join(cmd), res.returncode))
    return res.stdout


def busy_processes(n):
    code = "while True:\n    pass\n"
    return [subprocess.Popen([sys.executable, "-c", code]) for _ in range(n)]


def main():
    exe, cfg, outdir = sys.argv[1:4]
    end = sys.argv[4] if len(sys.argv) > 4 else "0.06"
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    base = ["simulation.end_time=" + end]
    one, off, busy = (os.path.join(outdir, d) for d in ("one", "two_off", "two_busy"))
    run(exe, cfg, one, base + ["simulation.threads=1"], env)
    run(exe, cfg, off, base + ["simulation.threads=2", "simulation.adapt_threads=false"], env)
    procs = busy_processes(os.cpu_count() or 2)
    try:
        log = run(exe, cfg, busy, base + ["simulation.threads=2"], env)
    finally:
        for p in procs:
            p.kill()
            p.wait()
    fails = []
    th = fluidscene.summary(busy)["threads"]
    print("two threads beside %d busy processes: %s" % (os.cpu_count() or 2, th))
    if th["adapt"] != "on" or th["configured"] != 2:
        fails.append("guard not on for two threads: %s" % th)
    if th["reductions"] < 1 or th["fewest"] != 1:
        fails.append("no reduction to one thread with every core busy: %s" % th)
    if "other jobs are using the cores" not in log:
        fails.append("the reduction was not reported on stderr")
    off_th = fluidscene.summary(off)["threads"]
    if off_th["adapt"] != "off" or off_th["reductions"] != 0:
        fails.append("adapt_threads = false still adapted: %s" % off_th)
    for other in (off, busy):
        if not filecmp.cmp(os.path.join(one, "probes.csv"), os.path.join(other, "probes.csv"), shallow=False):
            fails.append("probes.csv of %s differs from the one-thread run's" % os.path.basename(other))
    for f in fails:
        print("FAIL:", f)
    if not fails:
        print("PASS: one thread, two threads, and two threads reduced to one mid-run give the same probes")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
