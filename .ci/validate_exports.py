"""Independent checks of fusemap's exports, with readers that share no code with fusemap.

- map.mcap through the PyPI `mcap` reader: every message decoded with `mcap-protobuf-support`
  (CRCs validated); channels, their Foxglove schema names, the `materials` metadata and the
  config attachment present; the radar returns on `/radar/<scan>` as many as metrics.json says
  the run kept.
- map.ply and roundtrip.pcd (made by `fusemap convert map.mcap roundtrip.pcd`) parsed here with
  numpy from their headers, PCL's packed `rgb` unpacked.
- The points of all three, field by field, equal each other, and their count equals metrics.json.

Usage: python validate_exports.py OUT_DIR
"""
import json
import sys
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

EXPECTED = {
    "/map/points": "foxglove.PointCloud",
    "/map/mesh": "foxglove.SceneUpdate",
    "/tf": "foxglove.FrameTransforms",
}
NUMERIC = {1: "u1", 3: "<u2", 7: "<f4"}


def ply_points(path):
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    assert "format binary_little_endian 1.0" in header, header[:3]
    types = {"float": "<f4", "uchar": "u1", "ushort": "<u2"}
    props = [(l.split()[2], types[l.split()[1]]) for l in header if l.startswith("property")]
    return np.frombuffer(data[end:], dtype=np.dtype(props))


def pcd_points(path):
    data = path.read_bytes()
    end = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    header = dict(l.split(" ", 1) for l in data[:end].decode().splitlines() if l and not l.startswith("#"))
    names, sizes, types = header["FIELDS"].split(), header["SIZE"].split(), header["TYPE"].split()
    kinds = {"F": "<f", "U": "<u", "I": "<i"}
    dtype = np.dtype([(n, kinds[t] + s) for n, s, t in zip(names, sizes, types)])
    raw = np.frombuffer(data[end:], dtype=dtype, count=int(header["POINTS"]))
    rgb = raw["rgb"].view("<u4")
    out = {n: raw[n] for n in names if n != "rgb"}
    out.update(red=(rgb >> 16) & 255, green=(rgb >> 8) & 255, blue=rgb & 255)
    return out


def main(out):
    out = Path(out)
    metrics = json.loads((out / "metrics.json").read_text())
    seen, decoded, clouds, radar = {}, 0, [], 0
    with open(out / "map.mcap", "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        for schema, channel, message, proto in reader.iter_decoded_messages():
            decoded += 1
            seen[channel.topic] = schema.name
            if channel.topic == "/map/points":
                dtype = np.dtype({
                    "names": [fl.name for fl in proto.fields],
                    "formats": [NUMERIC[fl.type] for fl in proto.fields],
                    "offsets": [fl.offset for fl in proto.fields],
                    "itemsize": proto.point_stride,
                })
                clouds.append(np.frombuffer(proto.data, dtype=dtype))
            elif channel.topic.startswith("/radar/"):
                names = [fl.name for fl in proto.fields]
                if names != ["x", "y", "z", "power_db"] or len(proto.data) % proto.point_stride:
                    raise SystemExit(f"{channel.topic}: fields {names}, stride {proto.point_stride}")
                radar += len(proto.data) // proto.point_stride
        f.seek(0)
        reader = make_reader(f, validate_crcs=True)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = [a.name for a in reader.iter_attachments()]
    problems = []
    for topic, name in EXPECTED.items():
        if seen.get(topic) != name:
            problems.append(f"channel {topic}: schema {seen.get(topic)!r}, expected {name}")
    if not any(t.startswith("/trajectory/") and s == "foxglove.PosesInFrame" for t, s in seen.items()):
        problems.append("no /trajectory/<name> channel with foxglove.PosesInFrame")
    if "materials" not in metadata:
        problems.append("no 'materials' metadata record")
    if "config.toml" not in attachments:
        problems.append("no config.toml attachment")
    kept = sum(s["radar_points"] for s in (metrics.get("radar") or {}).get("scans", []))
    if radar != kept:
        problems.append(f"{radar} radar returns on /radar/*, metrics.json says {kept}")
    points = np.concatenate(clouds) if clouds else np.zeros(0)
    if len(points) != metrics["point_count"]:
        problems.append(f"{len(points)} decoded points, metrics.json says {metrics['point_count']}")
    fields = ["x", "y", "z", "red", "green", "blue", "material", "sensor", "confidence", "intensity", "incidence"]
    ply_names = {"normal_x": "nx", "normal_y": "ny", "normal_z": "nz"}
    if len(points) and "normal_x" in points.dtype.names:
        fields += list(ply_names)
    for label, other in [("PLY", ply_points(out / "map.ply")), ("PCD", pcd_points(out / "roundtrip.pcd"))]:
        if len(other["x"]) != len(points):
            problems.append(f"{label} has {len(other['x'])} points, MCAP {len(points)}")
            continue
        for name in fields:
            a, b = points[name], other[ply_names.get(name, name) if label == "PLY" else name]
            if not np.array_equal(a.astype(b.dtype), b, equal_nan=a.dtype.kind == "f"):
                problems.append(f"field {name} differs between MCAP and {label}")
    print(f"mcap (PyPI): decoded {decoded} messages on {len(seen)} channels; {len(points)} points; "
          f"{radar} radar returns; "
          f"materials: {len(metadata.get('materials', {}))}; attachments: {attachments}; "
          f"PLY and PCD compared field by field")
    for p in problems:
        print("  problem:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
