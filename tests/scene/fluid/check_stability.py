#!/usr/bin/env python3
"""Long hydrostatic run with every enhanced scheme on (HS, ECS, HL, GC, DS).

usage: check_stability.py MPSFSI CONFIG OUTDIR --min-steps N [--set k=v ...]

Asserts:
  * exit 0 (no NaN, no particle through a wall or out of the domain) after at least
    N steps (the issue asks for >= 20,000 at a coarse resolution);
  * no particle lost: the fluid particle count of the last snapshot equals the first's
    and every fluid particle is inside the tank;
  * number density bounded: in every snapshot after the first second, over the
    interior fluid particles (not flagged free surface) the mean of |n/n0 - 1| is
    <= 0.05 and its maximum <= 0.30. An incompressible scheme should hold the mean at
    a few percent (5 % is the ECS target band's edge); the maximum sits at the tank's
    bottom corners, where particles pack against two walls (0.2 measured), and 0.3 is
    where a corner particle would be closer than the DS range to its neighbours;
  * kinetic energy bounded: the RMS fluid speed of every snapshot is below
    0.05 sqrt(g H) (~0.11 m/s for H = 0.5 m): still water must stay still, spurious
    currents above a few percent of the gravity-wave speed mean a growing instability.
"""
import argparse
import math
import sys

import fluidscene as fs

G, H, TANK_W = 9.81, 0.5, 1.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("config")
    ap.add_argument("outdir")
    ap.add_argument("--min-steps", type=int, default=20000)
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    c = fs.Checker("stability")
    rc, _ = fs.run(a.exe, a.config, a.outdir, a.set)
    if not c.check(rc == 0, "run exits 0 (got %d)" % rc):
        c.done()
    s = fs.summary(a.outdir)
    c.check(s["steps"] >= a.min_steps, "%d steps >= %d" % (s["steps"], a.min_steps))
    snaps = fs.snapshots(a.outdir)
    first = fs.snapshot(snaps[0])
    n_fluid0 = sum(1 for r in first["role"] if r == 0)
    worst_nd, worst_mean, worst_v, n_last, inside = 0.0, 0.0, 0.0, 0, True
    for f in snaps:
        t = fs.snapshot_time(f)
        snap = fs.snapshot(f)
        v2, nf, dsum, dn = 0.0, 0, 0.0, 0
        for (x, y), r, v, nd, fsf in zip(snap["points"], snap["role"], snap["vel"], snap["number_density"],
                                          snap["free_surface"]):
            if r != 0:
                continue
            nf += 1
            v2 += v[0] ** 2 + v[1] ** 2
            inside = inside and 0.0 < x < TANK_W and y > 0.0
            if t >= 1.0 and not fsf:
                worst_nd = max(worst_nd, abs(nd - 1.0))
                dsum += abs(nd - 1.0)
                dn += 1
        if dn:
            worst_mean = max(worst_mean, dsum / dn)
        worst_v = max(worst_v, math.sqrt(v2 / nf))
        n_last = nf
    c.check(n_last == n_fluid0 and inside, "no particle lost: %d fluid particles at the end, %d at the start, all in the tank"
            % (n_last, n_fluid0))
    c.check(worst_mean <= 0.05 and worst_nd <= 0.30,
            "interior number density over %d snapshots: mean |n/n0 - 1| <= %.3f (limit 0.05), max %.3f (limit 0.30)"
            % (len(snaps), worst_mean, worst_nd))
    vlim = 0.05 * math.sqrt(G * H)
    c.check(worst_v <= vlim, "kinetic energy bounded: max RMS speed %.4f m/s (limit %.3f m/s)" % (worst_v, vlim))
    c.info("%d steps, %.1f s simulated, %.1f s wall" % (s["steps"], s["simulated_time"], s["wall_time"]))
    c.done()


if __name__ == "__main__":
    sys.exit(main())
