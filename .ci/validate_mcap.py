"""Independent check of a fusemap MCAP file with the PyPI `mcap` reader.

Decodes every message with `mcap-protobuf-support` (CRCs validated), checks the channels, their
Foxglove schema names, the `materials` metadata and the config attachment, and compares the decoded
points with the same map's PLY export (read here with numpy) and with metrics.json.

Usage: python validate_mcap.py OUT_DIR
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


def main(out):
    out = Path(out)
    metrics = json.loads((out / "metrics.json").read_text())
    seen, decoded, clouds = {}, 0, []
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
    points = np.concatenate(clouds) if clouds else np.zeros(0)
    if len(points) != metrics["point_count"]:
        problems.append(f"{len(points)} decoded points, metrics.json says {metrics['point_count']}")
    ply = ply_points(out / "map.ply")
    if len(ply) != len(points):
        problems.append(f"PLY has {len(ply)} points, MCAP {len(points)}")
    else:
        for name in ["x", "y", "z", "red", "green", "blue", "material", "sensor", "confidence", "intensity", "incidence"]:
            a, b = points[name], ply[name]
            same = np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
            if not same:
                problems.append(f"field {name} differs between MCAP and PLY")
    print(f"mcap (PyPI): decoded {decoded} messages on {len(seen)} channels; {len(points)} points; "
          f"materials: {len(metadata.get('materials', {}))}; attachments: {attachments}")
    for p in problems:
        print("  problem:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
