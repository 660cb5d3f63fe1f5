"""The map filters: fusemap's voxel filter and statistical outlier removal against Open3D's
`voxel_down_sample` and `remove_statistical_outlier` on the same merged cloud, in one script.

fusemap's `filter_benchmark` example merges a dataset's LiDAR stations (the pipeline's loader),
writes the merged cloud as binary PCD and times its own filters; Open3D then reads that PCD and
runs its filters with the same settings (1 cm voxels; 20 neighbours, 2 standard deviations).

    bench/.venv/bin/pip install open3d-cpu
    cargo run --release -p fusemap-cli -- simulate datasets/room-full/scene.toml --out out/room-full
    cargo build --release -p fusemap-examples --example filter_benchmark
    bench/.venv/bin/python bench/filters_vs_open3d.py out/room-full [VOXEL]
"""
import json, os, subprocess, sys, tempfile, time
import open3d as o3d

root = os.path.join(os.path.dirname(__file__), "..")
dataset = sys.argv[1]
voxel = float(sys.argv[2]) if len(sys.argv) > 2 else 0.01
merged = os.path.join(tempfile.mkdtemp(), "merged.pcd")
exe = os.path.join(root, "target/release/examples/filter_benchmark")
ours = json.loads(subprocess.run([exe, dataset, merged, str(voxel)], check=True,
                                 capture_output=True, text=True).stdout)
cloud = o3d.io.read_point_cloud(merged)
assert len(cloud.points) == ours["points"], (len(cloud.points), ours["points"])
t = time.perf_counter()
down = cloud.voxel_down_sample(voxel)
voxel_s = time.perf_counter() - t
t = time.perf_counter()
kept, _ = down.remove_statistical_outlier(nb_neighbors=20, std_ratio=2.0)
outlier_s = time.perf_counter() - t
print(f"{ours['points']} points, {voxel} m voxels")
print(f"{'':<10} {'voxel s':>9} {'outlier s':>10} {'after voxel':>12} {'kept':>10}")
print(f"{'fusemap':<10} {ours['voxel_s']:>9.3f} {ours['outlier_s']:>10.3f} {ours['after_voxel']:>12} {ours['after_outliers']:>10}")
print(f"{'Open3D':<10} {voxel_s:>9.3f} {outlier_s:>10.3f} {len(down.points):>12} {len(kept.points):>10}")
print(f"Open3D / fusemap: voxel {voxel_s / ours['voxel_s']:.1f}x, outliers {outlier_s / ours['outlier_s']:.1f}x, "
      f"both {(voxel_s + outlier_s) / (ours['voxel_s'] + ours['outlier_s']):.1f}x")
