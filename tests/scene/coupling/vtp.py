"""Reader for mpsfsi's VTP snapshots (VTK XML PolyData, appended raw, UInt64
headers), standard library only: read(path) -> (time, {name: list of tuples})."""
import re
import struct

_TYPES = {"Float64": ("d", 8), "Int32": ("i", 4), "Int64": ("q", 8)}


def read(path):
    data = open(path, "rb").read()
    start = data.index(b"<AppendedData encoding=\"raw\">")
    base = data.index(b"_", start) + 1
    head = data[:start].decode()
    t = float(re.search(r'Name="TimeValue"[^>]*>([^<]+)<', head).group(1))
    arrays = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)" NumberOfComponents="(\d+)" '
                         r'format="appended" offset="(\d+)"', head):
        typ, name, nc, off = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        code, size = _TYPES[typ]
        nbytes = struct.unpack_from("<Q", data, base + off)[0]
        vals = struct.unpack_from("<%d%s" % (nbytes // size, code), data, base + off + 8)
        arrays[name] = [vals[k:k + nc] for k in range(0, len(vals), nc)]
    return t, arrays
