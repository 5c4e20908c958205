#!/usr/bin/env python3
"""The load filter by its time constant keeps a small-step impact bounded:
configs/elastic_wedge.ini at delta/d0 = 3 (d0 = 13.3 mm), coupling.load_pressure =
boundary, dt_max = 1.25e-6 s (about 8x below the fluid's Courant step), to 0.6 ms.

usage: check_small_step_filter.py MPSFSI SCENE WORKDIR

Asserted with [coupling] relaxation_time = 1.25e-5 s (relaxation = 1): the run
completes, every probe value is finite, and the mean vertical force over
0.3-0.6 ms is within 35% of Wagner's rigid-wedge force over the same window
(tests/scene/wedge/slam.py). Measured +3%. The band: at this coarse resolution
the same window's mean lies between -19% and +3% of Wagner's over the time
steps and rules measured (config step to 1.25e-6 s, both free-surface rules;
docs/theory-coupling.md section 11), while a diverging
load is an order of magnitude off: with the per-step filter relaxation = 0.5 (the
config's before the fourteenth session) the same run gave a mean of about 19 times
Wagner's (measured 56 MN/m against 3.0), and with the wedge's Courant 0.1 since then it
stops with exit 1 at 0.54 ms (a water particle at 1.4 km/s inside the wedge); printed
here, not asserted. A per-step weight filters less in time
as the step shrinks; the time constant keeps the filter's lag, whatever the step.
"""
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "wedge"))
import common  # noqa: E402
import slam  # noqa: E402

mpsfsi, scene, work = sys.argv[1:4]
ck = common.Checker(mpsfsi)
BASE = ["simulation.spacing=0.013333333", "simulation.end_time=6e-4", "simulation.dt_max=1.25e-6",
        "coupling.load_pressure=boundary", "output.every=3e-4", "simulation.threads=1"]


def mean_force_ratio(out):
    """Mean F_y over 0.3-0.6 ms against Wagner's mean over the same probe rows."""
    sc = slam.Scene(out)
    rows = [r for r in common.probes(out) if 3e-4 <= r["t"] <= 6e-4]
    f = sum(r["f_y"] for r in rows) / len(rows)
    fw = sum(sc.wagner_force(r["t"]) for r in rows) / len(rows)
    return f / fw, f, fw


out = os.path.join(work, "time_constant")
r = ck.run(scene, out, BASE + ["coupling.relaxation=1", "coupling.relaxation_time=1.25e-5"])
if r.returncode == 0:
    rows = common.probes(out)
    ck.check(common.all_finite(rows), f"relaxation_time = 1.25e-5 s: {len(rows)} probe rows, all finite")
    q, f, fw = mean_force_ratio(out)
    ck.check(abs(q - 1.0) <= 0.35, f"relaxation_time = 1.25e-5 s: mean F_y over 0.3-0.6 ms {f / 1e6:.2f} MN/m, "
             f"Wagner {fw / 1e6:.2f} MN/m, ratio {q:.2f}")
out = os.path.join(work, "per_step")
r = ck.run(scene, out, BASE + ["coupling.relaxation=0.5", "coupling.relaxation_time=0"], expect=None)
if r.returncode == 0:
    q, f, fw = mean_force_ratio(out)
    print(f"info: relaxation = 0.5 per step: mean F_y over 0.3-0.6 ms {f / 1e6:.2f} MN/m, ratio {q:.2f}")
else:  # the diverging load can also end in the run's own diagnosis (exit 1)
    last = (r.stderr.strip().splitlines() or [""])[-1]
    print(f"info: relaxation = 0.5 per step: exit {r.returncode}: {last[:300]}")
sys.exit(ck.done())
