"""Shared pieces of the slamming scene checkers (wedge and marine panels):
running the CLI, reading probes/summary/resolved config, Wagner theory, the
interface measures (penetration, gap) computed from the VTP snapshots.
Standard library only."""
import configparser
import csv
import json
import math
import os
import subprocess
import sys

import vtp

FLUID, WALL, DUMMY, SOLID = 0, 1, 2, 3


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def run(exe, ini, outdir, sets, expect_rc=0):
    """Run `mpsfsi run` (one thread: the checks must not depend on the count,
    and a loaded CI machine runs faster without OpenMP spinning)."""
    cmd = [exe, "run", ini, "--out", outdir, "--quiet", "--set", "simulation.threads=1"]
    for s in sets:
        cmd += ["--set", s]
    print("+", " ".join(cmd))
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != expect_rc:
        print(p.stdout[-3000:])
        print(p.stderr[-3000:])
        fail("exit code %d, expected %d" % (p.returncode, expect_rc))
    return p


def read_probes(outdir):
    with open(os.path.join(outdir, "probes.csv")) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def read_summary(outdir):
    with open(os.path.join(outdir, "summary.json")) as f:
        return json.load(f)


def read_resolved(outdir):
    cp = configparser.ConfigParser(inline_comment_prefixes=(";",), strict=False, interpolation=None)
    cp.read(os.path.join(outdir, "resolved.ini"))
    return cp


def vec(cp, sec, key):
    return [float(v) for v in cp.get(sec, key).replace(",", " ").split()]


class Scene:
    """Geometry of the structure and the entry speed, from resolved.ini.
    shape = wedge: both halves are elastic; shape = plate (the marine panels):
    one elastic panel on the right half of a wedge whose keel is at (0, 0),
    the other half being the rigid fixture (a wall body)."""

    def __init__(self, outdir, body="wedge"):
        cp = read_resolved(outdir)
        s = "body." + body
        self.shape = cp.get(s, "shape")
        self.thickness = float(cp.get(s, "thickness"))
        if self.shape == "wedge":
            self.keel = vec(cp, s, "keel")
            self.beta = math.radians(float(cp.get(s, "deadrise")))
            self.half_width = float(cp.get(s, "half_width"))
            self.start = self.keel
            self.halves = (+1, -1)
        else:
            self.keel = [0.0, 0.0]
            self.beta = math.radians(float(cp.get(s, "angle")))
            self.start = vec(cp, s, "start")
            self.half_width = self.start[0] + float(cp.get(s, "length")) * math.cos(self.beta)
            self.halves = (+1,)
        self.d0 = float(cp.get("simulation", "spacing"))
        self.V = vec(cp, "body.water", "velocity")[1]
        self.V_tank = vec(cp, "body.tank", "velocity")[1]
        # every fluid body (the water and an optional refined block under the keel) enters at V
        self.V_fluid = {sec: vec(cp, sec, "velocity")[1] for sec in cp.sections()
                        if sec.startswith("body.") and cp.get(sec, "role").split()[0] == "fluid"}
        self.rho = float(cp.get("body.water", "rho"))

    def cdot(self):
        return math.pi * self.V / (2 * math.tan(self.beta))

    def wagner_c(self, t):
        """Wagner's wetted half-width c = pi V t / (2 tan beta), capped at the chine."""
        return min(self.cdot() * t, self.half_width)

    def wagner_force(self, t, x0=0.0):
        """Vertical force per unit width of Wagner's pressure
        p = rho V dc/dt c / sqrt(c^2 - x^2) (constant V) on the face x0 < x < c
        of one half, times 2 for x0 = 0 on a wedge: pi rho V c dc/dt for
        the whole wedge (the time derivative of the flat-plate added mass
        rho pi c^2 / 2 times V). NaN once c passes the chine."""
        return self._flat_plate_force(self.cdot(), t, x0)

    def _flat_plate_force(self, cdot, t, x0):
        """The flat-plate pressure rho V dc/dt c / sqrt(c^2 - x^2) integrated over the face
        x0 < x < c of one half, for a wetted half-width c = cdot t (both halves for x0 = 0 on
        a wedge); NaN once c passes the chine."""
        c = cdot * t
        if c > self.half_width:
            return float("nan")
        if c <= x0:
            return 0.0
        one_half = self.rho * self.V * cdot * c * (math.pi / 2 - math.asin(x0 / c))
        return 2 * one_half if (x0 == 0.0 and len(self.halves) == 2) else one_half

    def wetting_time(self, x):
        """Time at which Wagner's wetted half-width reaches x."""
        return x / self.cdot()

    def vk_cdot(self):
        """von Karman's (1929) wetted half-width grows as the intersection of the
        face with the undisturbed surface, c = V t / tan beta: no pile-up of the
        water, so it is the slowest wetting of a rigid wedge (Wagner's is pi/2
        times faster)."""
        return self.V / math.tan(self.beta)

    def vk_force(self, t, x0=0.0):
        """von Karman's momentum-theory force, d/dt(rho pi c^2 / 2) V with his c,
        on the face x0 < x < c of one half (the flat-plate pressure integrated as
        in wagner_force, with von Karman's c and dc/dt). Without the pile-up it
        is the lower bound of the rigid wedge's force: (2 / pi)^2 = 0.405 of
        Wagner's for x0 = 0."""
        return self._flat_plate_force(self.vk_cdot(), t, x0)

    def vk_wetting_time(self, x):
        """Time at which von Karman's wetted half-width reaches x."""
        return x / self.vk_cdot()

    def keel_pressure(self):
        """Wagner's keel pressure rho V dc/dt = rho V^2 pi / (2 tan beta)."""
        return self.rho * self.V * self.cdot()

    def normal_coord(self, x, y):
        """Distance from the wetted face of the undeformed structure, inwards."""
        dx, dy = abs(x - self.start[0]) if self.shape == "wedge" else x - self.start[0], y - self.start[1]
        return -dx * math.sin(self.beta) + dy * math.cos(self.beta)


def series_at(t, ts, ys):
    """Linear interpolation of a time series."""
    for k in range(1, len(ts)):
        if ts[k] >= t:
            a = (t - ts[k - 1]) / (ts[k] - ts[k - 1]) if ts[k] > ts[k - 1] else 1.0
            return ys[k - 1] + a * (ys[k] - ys[k - 1])
    return ys[-1]


def mean_over(ts, ys, t0, t1):
    v = [y for t, y in zip(ts, ys) if t0 <= t <= t1]
    if not v:
        fail("no probe sample in [%g, %g] s" % (t0, t1))
    return sum(v) / len(v)


class Grid:
    """Cell hash of 2D points for nearest-neighbour queries."""

    def __init__(self, pts, h):
        self.h, self.cells, self.pts = h, {}, pts
        for i, (x, y) in enumerate(pts):
            self.cells.setdefault((int(math.floor(x / h)), int(math.floor(y / h))), []).append(i)

    def nearest(self, x, y, rings=3):
        cx, cy = int(math.floor(x / self.h)), int(math.floor(y / self.h))
        best = float("inf")
        for i in range(cx - rings, cx + rings + 1):
            for j in range(cy - rings, cy + rings + 1):
                for k in self.cells.get((i, j), ()):
                    px, py = self.pts[k]
                    best = min(best, (px - x) ** 2 + (py - y) ** 2)
        return math.sqrt(best)


def bottom_layer(scene, snap0):
    """Indices (into the snapshot arrays) of the structure's first particle
    layer on the wetted face, per half, sorted by |x - keel| (the solid block
    never moves in memory, so the indices hold for every snapshot)."""
    pts, role = snap0["Points"], snap0["role"]
    halves = {h: [] for h in scene.halves}
    for i, (p, r) in enumerate(zip(pts, role)):
        if r == SOLID and scene.normal_coord(p[0], p[1]) < scene.d0:
            side = +1 if p[0] > scene.keel[0] else -1
            if side in halves:
                halves[side].append(i)
    for s in halves:
        halves[s].sort(key=lambda i: abs(pts[i][0] - scene.keel[0]))
    return halves


def interface_measures(scene, snap, layer, t, gap_x_min=-math.inf):
    """(inside, gap_max, gap_mean, n_wetted) for one snapshot.
    inside: fluid particles lying above the centre line of the structure's
      first particle layer, i.e. at least half a particle deep in the solid
      (or through it), anywhere along the structure (deformed positions).
    gap: distance, in d0, from each first-layer particle inside 0.8 of
      Wagner's wetted half-width c(t) to its nearest fluid particle; on a
      lattice in contact it is about 1.0; a value above 1.5 means a void of
      at least half a particle has opened between fluid and structure.
      Only particles at x > gap_x_min count (a panel's face over the keel
      flange is shielded by the fixture, not separated by the coupling)."""
    pts, role = snap["Points"], snap["role"]
    fluid = [(p[0], p[1]) for p, r in zip(pts, role) if r == FLUID]
    inside = 0
    for s, idx in layer.items():
        line = sorted((pts[i][0], pts[i][1]) for i in idx)
        if len(line) < 2:
            continue
        xs = [p[0] for p in line]
        lo, hi = xs[0], xs[-1]
        for (x, y) in fluid:
            if not (lo < x < hi):
                continue
            k = bisect_right(xs, x)
            x0, y0 = line[k - 1]
            x1, y1 = line[k]
            yb = y0 + (y1 - y0) * (x - x0) / (x1 - x0) if x1 > x0 else y0
            if y > yb:
                inside += 1
    grid = Grid(fluid, scene.d0)
    c = scene.wagner_c(t)
    gaps = []
    for s, idx in layer.items():
        for i in idx:
            if abs(pts[i][0] - scene.keel[0]) <= 0.8 * c and pts[i][0] > gap_x_min:
                gaps.append(grid.nearest(pts[i][0], pts[i][1]) / scene.d0)
    if not gaps:
        return inside, 0.0, 0.0, 0
    return inside, max(gaps), sum(gaps) / len(gaps), len(gaps)


def dry_side_line(scene, snap, layer):
    """The wetted surface of a marine panel's wedge as a polyline y(x), at the
    centres of its first particle layer: the rigid fixture's face (left side
    and keel bar, y = |x| tan b, offset d0/2 inwards as its wall row) up to the
    keel bar's end x_k, then the panel's deformed first layer, sorted by x. A
    keel end that has slid away from x_k leaves a slot between the two: the
    line bridges it straight, so water in the slot counts as dry side."""
    pts = snap["Points"]
    off = 0.5 * scene.d0 / math.cos(scene.beta)
    tb = math.tan(scene.beta)
    x_left = -scene.half_width  # the rigid side mirrors the panel
    rigid = [(x_left, -x_left * tb + off), (0.0, off), (scene.start[0], scene.start[0] * tb + off)]
    panel = sorted((pts[i][0], pts[i][1]) for i in layer[+1])
    return rigid + [p for p in panel if p[0] > scene.start[0]]


def dry_side_fluid(scene, snap, layer, y_top=0.3, chine_margin=3.0):
    """Fluid particles on the dry side of a marine panel's wedge: above the
    line of dry_side_line (through the fixture's wall row, the slot at the keel
    or the panel's first layer), between the two chines less chine_margin d0
    at each (the water that leaves a chine flows past its tip: at 24 ms, SG
    4 m/s, the root of the left chine's jet lies 1.3 mm inside the tip, 1-6 d0
    above it), below y_top (the wedge's interior; the spray leaves the chines
    outwards and gravity is off). Returns [(x, y, vx, vy)]."""
    line = dry_side_line(scene, snap, layer)
    xs = [p[0] for p in line]
    lo, hi = xs[0] + chine_margin * scene.d0, xs[-1] - chine_margin * scene.d0
    out = []
    for p, r, v in zip(snap["Points"], snap["role"], snap["vel"]):
        x, y = p[0], p[1]
        if r != FLUID or not (lo < x < hi) or y > y_top:
            continue
        k = bisect_right(xs, x)
        (x0, y0), (x1, y1) = line[k - 1], line[k]
        yb = y0 + (y1 - y0) * (x - x0) / (x1 - x0) if x1 > x0 else y0
        if y > yb:
            out.append((x, y, v[0], v[1]))
    return out


def bisect_right(xs, x):
    lo, hi = 0, len(xs)
    while lo < hi:
        mid = (lo + hi) // 2
        if x < xs[mid]:
            hi = mid
        else:
            lo = mid + 1
    return min(max(lo, 1), len(xs) - 1)


def all_finite(snap):
    for name, arr in snap.items():
        if name in ("connectivity", "offsets"):
            continue
        for v in arr:
            vals = v if isinstance(v, tuple) else (v,)
            if not all(math.isfinite(x) for x in vals):
                return name
    return None


def check_common(outdir, scene, gap_limit=1.5, gap_after=0.0, gap_x_min=-math.inf):
    """The checks every slamming scene makes: the run completed, probes and
    snapshots are finite, no fluid particle inside or through the structure,
    no gap on the wetted face (from t = gap_after on, at x > gap_x_min). Returns (probes,
    snapshots list)."""
    summ = read_summary(outdir)
    if summ.get("status") not in ("ok", "OK", 0) and summ.get("exit_code", 0) != 0:
        fail("summary status %s" % summ.get("status"))
    if abs(summ["simulated_time"] - summ["end_time"]) > 1e-9 * max(1.0, summ["end_time"]):
        fail("run stopped at t = %g s before end_time %g s" % (summ["simulated_time"], summ["end_time"]))
    for sec, v in scene.V_fluid.items():
        if v != scene.V_tank:
            fail("[%s] velocity (%g) and [body.tank] velocity (%g) differ: the tank must move with the water"
                 % (sec, v, scene.V_tank))
    pr = read_probes(outdir)
    for k, v in pr.items():
        bad = [t for t, y in zip(pr["t"], v) if not math.isfinite(y)]
        if bad:
            fail("probe %s is not finite at t = %g s" % (k, bad[0]))
    snaps = vtp.read_pvd(vtp.find_pvd(outdir))
    if len(snaps) < 3:
        fail("only %d snapshots" % len(snaps))
    _, s0 = vtp.read_vtp(snaps[0][1])
    layer = bottom_layer(scene, s0)
    if min(len(v) for v in layer.values()) < 5:
        fail("could not find the wetted-face particle layer of the structure")
    worst_gap = 0.0
    for t, path in snaps:
        _, s = vtp.read_vtp(path)
        bad = all_finite(s)
        if bad:
            fail("snapshot t = %g s: field %s not finite" % (t, bad))
        inside, gmax, gmean, nw = interface_measures(scene, s, layer, t, gap_x_min)
        print("t = %.5g s: fluid inside structure %d, gap on wetted face max %.2f d0 mean %.2f d0 (%d particles)"
              % (t, inside, gmax, gmean, nw))
        if inside:
            fail("t = %g s: %d fluid particle(s) inside or through the structure" % (t, inside))
        if gmax > gap_limit and t >= gap_after:
            fail("t = %g s: a gap of %.2f d0 (> %.1f d0) opened between fluid and structure" % (t, gmax, gap_limit))
        worst_gap = max(worst_gap, gmax)
    print("interface OK: no penetration, largest gap %.2f d0 over %d snapshots" % (worst_gap, len(snaps)))
    return pr, snaps
