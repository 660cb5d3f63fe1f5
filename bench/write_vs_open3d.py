"""Side-by-side export benchmark: fusemap's .glb, .mcap and .ply writers against Open3D's
`write_point_cloud` to PLY, on the same points, on this machine.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install open3d numpy
    cargo build --release -p fusemap-examples --example write_benchmark
    bench/.venv/bin/python bench/write_vs_open3d.py [POINTS ...]

Each fusemap write runs in its own process (target/release/examples/write_benchmark), which
reports wall time and peak resident memory during the write. Open3D reads fusemap's PLY (x y z,
colour, normals) and writes it back as binary PLY; it is timed without and with an fsync of the
file, since fusemap's atomic writes fsync before renaming. Prints a Markdown table.
"""
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import open3d as o3d

ROOT = Path(__file__).resolve().parent.parent
EXE = ROOT / "target/release/examples/write_benchmark"


def peak_rss_reset():
    Path("/proc/self/clear_refs").write_text("5")


def status(field):
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field):
            return int(line.split()[1]) * 1024
    return 0


def fusemap_write(n, fmt, out):
    res = subprocess.run([str(EXE), str(n), fmt, str(out)], check=True, capture_output=True, text=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def open3d_write(src, out, fsync, repeats):
    pcd = o3d.io.read_point_cloud(str(src))
    best = None
    for _ in range(repeats):
        peak_rss_reset()
        t = time.perf_counter()
        o3d.io.write_point_cloud(str(out), pcd, write_ascii=False, compressed=False)
        if fsync:
            fd = os.open(out, os.O_RDONLY)
            os.fsync(fd)
            os.close(fd)
        dt = time.perf_counter() - t
        best = dt if best is None else min(best, dt)
    return best, len(pcd.points), status("VmHWM:"), out.stat().st_size


def main(sizes):
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"open3d {o3d.__version__}; {time.strftime('%Y-%m-%d')}")
    print()
    print("| points | writer | seconds | vs Open3D PLY | vs Open3D PLY + fsync | file MB | peak RSS / map |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(dir=ROOT / "target") as d:
        d = Path(d)
        for n in sizes:
            repeats = 3 if n <= 2_000_000 else 1
            rows = {}
            for fmt in ["ply", "glb", "mcap"]:
                runs = [fusemap_write(n, fmt, d / f"map.{fmt}") for _ in range(repeats)]
                rows[fmt] = min(runs, key=lambda r: r["seconds"])
            o3d_plain, count, _, o3d_size = open3d_write(d / "map.ply", d / "o3d.ply", False, repeats)
            o3d_sync, _, _, _ = open3d_write(d / "map.ply", d / "o3d.ply", True, repeats)
            assert count == n, (count, n)
            for fmt, r in rows.items():
                print(f"| {n:,} | fusemap .{fmt} | {r['seconds']:.3f} | {o3d_plain / r['seconds']:.2f}x | "
                      f"{o3d_sync / r['seconds']:.2f}x | {r['file_bytes'] / 1e6:.0f} | "
                      f"{r['peak_rss_during_write'] / r['map_bytes']:.2f} |")
            print(f"| {n:,} | Open3D .ply | {o3d_plain:.3f} (fsync {o3d_sync:.3f}) | 1.00x | 1.00x | {o3d_size / 1e6:.0f} | - |")
            for f in d.iterdir():
                f.unlink()
    print()
    print("Ratios above 1 mean fusemap is faster. Peak RSS / map: resident memory during the write over "
          "the bytes of the map's point columns.")


if __name__ == "__main__":
    sizes = [int(a) for a in sys.argv[1:]] or [1_000_000, 12_689_270]
    main(sizes)
