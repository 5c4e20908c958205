"""Helpers shared by the fluid scene checkers (Python 3 standard library only).

run()       runs `mpsfsi run CONFIG --out DIR [--set ...]` and returns its exit code
probes()    reads DIR/probes.csv into {column: [values]}
snapshot()  reads one VTP snapshot (raw appended binary, UInt64 headers) into
            {"points": [(x, y)], field: [values]} for scalar and vector fields
"""
import csv
import glob
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys


def run(exe, config, outdir, sets, quiet=True):
    if os.path.isdir(outdir):
        shutil.rmtree(outdir)
    cmd = [exe, "run", config, "--out", outdir]
    for s in sets:
        cmd += ["--set", s]
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if not quiet or res.returncode != 0:
        sys.stdout.write(res.stdout[-4000:])
    return res.returncode, res.stdout


def probes(outdir):
    with open(os.path.join(outdir, "probes.csv")) as f:
        rows = list(csv.DictReader(f))
    cols = {k: [] for k in rows[0].keys()}
    for r in rows:
        for k, v in r.items():
            cols[k].append(float(v))
    return cols


def summary(outdir):
    with open(os.path.join(outdir, "summary.json")) as f:
        return json.load(f)


def snapshots(outdir):
    return sorted(glob.glob(os.path.join(outdir, "*_[0-9][0-9][0-9][0-9][0-9][0-9].vtp")))


_TYPES = {"Float64": ("d", 8), "Float32": ("f", 4), "Int32": ("i", 4), "Int64": ("q", 8),
          "UInt8": ("B", 1), "Int8": ("b", 1)}


def snapshot(path):
    data = open(path, "rb").read()
    head_end = data.index(b"<AppendedData")
    head = data[:head_end].decode("utf-8", "replace")
    base = data.index(b"_", head_end) + 1
    out = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)" NumberOfComponents="(\d+)" '
                         r'format="appended" offset="(\d+)"', head):
        typ, name, ncomp, off = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        code, size = _TYPES[typ]
        start = base + off
        nbytes = struct.unpack("<Q", data[start:start + 8])[0]
        vals = struct.unpack("<%d%s" % (nbytes // size, code), data[start + 8:start + 8 + nbytes])
        if ncomp == 1:
            out[name] = list(vals)
        else:
            out[name] = [tuple(vals[k * ncomp:(k + 1) * ncomp]) for k in range(len(vals) // ncomp)]
    out["points"] = [(p[0], p[1]) for p in out.pop("Points")]
    return out


def snapshot_time(path):
    head = open(path, "rb").read(2048).decode("utf-8", "replace")
    m = re.search(r'Name="TimeValue"[^>]*>([^<]+)<', head)
    return float(m.group(1)) if m else 0.0


def mean_std(v):
    m = sum(v) / len(v)
    return m, math.sqrt(max(0.0, sum((x - m) ** 2 for x in v) / len(v)))


class Checker:
    """Collects pass/fail lines; exit status 1 if any assertion failed."""

    def __init__(self, name):
        self.name, self.failed = name, 0

    def check(self, cond, msg):
        print(("PASS " if cond else "FAIL ") + msg)
        if not cond:
            self.failed += 1
        return cond

    def info(self, msg):
        print("INFO " + msg)

    def done(self):
        print("%s: %s" % (self.name, "FAILED (%d)" % self.failed if self.failed else "ok"))
        sys.exit(1 if self.failed else 0)
