"""The one reader of mpsfsi's snapshots for test checkers (standard library only):
VTK XML PolyData, appended raw encoding, UInt64 block headers (core/src/io_vtp.c),
and the .pvd collection.

read(path)     -> (time, {name: list of tuples})            every array as tuples
read_vtp(path) -> (time, {name: list of tuples or scalars}) one-component arrays as scalars
read_pvd(path) -> [(time, vtp path)] in file order
find_pvd(dir)  -> the first .pvd in a folder, or None
'Points' holds (x, y, z)."""
import os
import re
import struct

_TYPES = {"Float64": ("d", 8), "Float32": ("f", 4), "Int32": ("i", 4), "Int64": ("q", 8),
          "UInt8": ("B", 1), "UInt64": ("Q", 8)}


def _arrays(path, scalars):
    with open(path, "rb") as f:
        data = f.read()
    mark = data.index(b"<AppendedData")
    start = data.index(b"_", mark) + 1
    head = data[:mark].decode("utf-8", "replace")
    m = re.search(r'Name="TimeValue"[^>]*>([^<]+)<', head)
    time = float(m.group(1)) if m else float("nan")
    arrays = {}
    for tag in re.finditer(r"<DataArray([^>]*)/?>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', tag.group(1)))
        if attrs.get("format") != "appended":
            continue
        code, size = _TYPES[attrs["type"]]
        off = start + int(attrs["offset"])
        nbytes = struct.unpack_from("<Q", data, off)[0]
        n = nbytes // size
        vals = struct.unpack_from("<%d%s" % (n, code), data, off + 8)
        nc = int(attrs.get("NumberOfComponents", "1"))
        arrays[attrs.get("Name", "")] = list(vals) if (nc == 1 and scalars) else \
            [vals[i:i + nc] for i in range(0, n, nc)]
    return time, arrays


def read(path):
    return _arrays(path, scalars=False)


def read_vtp(path):
    return _arrays(path, scalars=True)


def read_pvd(path):
    with open(path) as f:
        text = f.read()
    base = os.path.dirname(path)
    return [(float(t), os.path.join(base, fn))
            for t, fn in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]


def find_pvd(outdir):
    for fn in sorted(os.listdir(outdir)):
        if fn.endswith(".pvd"):
            return os.path.join(outdir, fn)
    return None
