"""Reader for the VTP files mpsfsi writes (binary appended, raw, UInt64 headers),
for test checkers: returns {array name: list of tuples} and the point list."""
import re, struct

_TYPES = {"Float64": ("d", 8), "Int32": ("i", 4), "Int64": ("q", 8), "Float32": ("f", 4), "UInt8": ("B", 1)}

def read(path):
    data = open(path, "rb").read()
    start = data.index(b"<AppendedData")
    head = data[:start].decode("utf-8", "replace")
    blob = data[data.index(b"_", start) + 1:]
    arrays = {}
    for m in re.finditer(r"<DataArray([^>]*)/?>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        if "offset" not in attrs:
            continue
        fmt, size = _TYPES[attrs["type"]]
        off = int(attrs["offset"])
        nbytes = struct.unpack_from("<Q", blob, off)[0]
        n = nbytes // size
        vals = struct.unpack_from("<%d%s" % (n, fmt), blob, off + 8)
        nc = int(attrs.get("NumberOfComponents", "1"))
        arrays[attrs.get("Name", "")] = [vals[i:i + nc] for i in range(0, n, nc)]
    return arrays
