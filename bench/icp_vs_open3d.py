"""3-D point-to-point ICP: fusemap against Open3D's registration_icp, with small_gicp's GICP
beside them, on the same voxel-downsampled clouds in the same script.

The pair: room-small's room (its scene file up to its stations) scanned by the LiDAR (1 s,
100,000 points, 2 cm range noise) from two stations 36 cm apart and turned 12 degrees,
simulated by `fusemap simulate` into a temporary directory, then downsampled by Open3D to a
1 cm voxel grid. The initial pose is the true relative pose moved by 5 cm and 2 degrees. Each
tool registers scan 1 onto scan 0 with a 10 cm correspondence distance and at most 30
iterations (Open3D's relative tolerances 1e-6); the final error is against the truth.

    bench/.venv/bin/pip install open3d-cpu small-gicp
    cargo build --release -p fusemap-cli
    cargo build --release -p fusemap-radar-odometry --example icp_timing
    bench/.venv/bin/python bench/icp_vs_open3d.py
"""
import os, shutil, subprocess, tempfile, time
import numpy as np
import open3d as o3d
import small_gicp
from scipy.spatial.transform import Rotation

root = os.path.join(os.path.dirname(__file__), "..")
work = tempfile.mkdtemp()
scene = open(os.path.join(root, "datasets/room-small/scene.toml")).read().split("[[stations]]")[0]
scene = scene.replace('name = "room-small"', 'name = "icp-pair"')
scene += """
[[stations]]
platform = { translation = [1.5, 2.3, 0.9] }
lidar = true

[[stations]]
platform = { translation = [1.8, 2.1, 0.9] }
turntable_deg = 12.0
lidar = true
"""
open(os.path.join(work, "scene.toml"), "w").write(scene)
data = os.path.join(work, "data")
subprocess.run([os.path.join(root, "target/release/fusemap"), "-q", "simulate", os.path.join(work, "scene.toml"), "--out", data], check=True)
poses = np.loadtxt(os.path.join(data, "truth/lidar_poses.tum"))
def T(row):
    m = np.eye(4); m[:3, :3] = Rotation.from_quat(row[4:8]).as_matrix(); m[:3, 3] = row[1:4]; return m
truth = np.linalg.inv(T(poses[0])) @ T(poses[1])  # scan 1 into scan 0
d = np.eye(4); d[:3, :3] = Rotation.from_euler("zyx", [2.0, 0.5, -0.5], degrees=True).as_matrix(); d[:3, 3] = [0.04, -0.03, 0.0]
init = truth @ d
voxel, max_d = 0.01, 0.1
clouds = [o3d.io.read_point_cloud(os.path.join(data, f"lidar/scan_00{k}.pcd")).voxel_down_sample(voxel) for k in (0, 1)]
target, source = clouds
print(f"open3d {o3d.__version__}; {len(source.points)} source and {len(target.points)} target points after a {voxel * 100:.0f} cm voxel grid")

def err(m):
    e = np.linalg.inv(truth) @ m
    return np.degrees(Rotation.from_matrix(e[:3, :3]).magnitude()), np.linalg.norm(e[:3, 3]) * 1e3

rows = []
def best_of(f, n=5):
    ts = []
    for _ in range(n):
        t0 = time.perf_counter(); r = f(); ts.append(time.perf_counter() - t0)
    return sorted(ts)[n // 2], r

t, r = best_of(lambda: o3d.pipelines.registration.registration_icp(
    source, target, max_d, init, o3d.pipelines.registration.TransformationEstimationPointToPoint(),
    o3d.pipelines.registration.ICPConvergenceCriteria(1e-6, 1e-6, 30)))
rows.append(("Open3D registration_icp (point-to-point)", t, r.fitness, r.inlier_rmse, *err(r.transformation)))

def o3d_plane():
    target.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
    return o3d.pipelines.registration.registration_icp(
        source, target, max_d, init, o3d.pipelines.registration.TransformationEstimationPointToPlane(),
        o3d.pipelines.registration.ICPConvergenceCriteria(1e-6, 1e-6, 30))
t, r = best_of(o3d_plane)
rows.append(("Open3D registration_icp (point-to-plane, normals included)", t, r.fitness, r.inlier_rmse, *err(r.transformation)))

src_np, tgt_np = np.asarray(source.points), np.asarray(target.points)
t, r = best_of(lambda: small_gicp.align(tgt_np, src_np, init_T_target_source=init, registration_type="GICP",
                                        max_correspondence_distance=max_d, num_threads=2, downsampling_resolution=voxel))
rows.append(("small_gicp GICP", t, float("nan"), float("nan"), *err(r.T_target_source)))

with tempfile.TemporaryDirectory() as tmp:
    paths = [os.path.join(tmp, n) for n in ("source.pcd", "target.pcd")]
    o3d.io.write_point_cloud(paths[0], source, write_ascii=False)
    o3d.io.write_point_cloud(paths[1], target, write_ascii=False)
    q = Rotation.from_matrix(init[:3, :3]).as_quat()
    exe = os.path.join(root, "target/release/examples/icp_timing")
    for method, name in [("point", "point-to-point"), ("plane", "point-to-plane, normals included")]:
        out = subprocess.run([exe, method, *paths, str(max_d), *map(str, init[:3, 3]), *map(str, q)], capture_output=True, text=True, check=True).stdout.split("\n")
        secs, fit, rmse, _ = map(float, out[0].split())
        p = list(map(float, out[1].split()))
        m = np.eye(4); m[:3, :3] = Rotation.from_quat(p[3:7]).as_matrix(); m[:3, 3] = p[:3]
        rows.append((f"fusemap icp_3d ({name})", secs, fit, rmse, *err(m)))

# Open3D run until it settles: the point-to-point fixed point that fusemap's accelerated
# iterations reach.
t, r = best_of(lambda: o3d.pipelines.registration.registration_icp(
    source, target, max_d, init, o3d.pipelines.registration.TransformationEstimationPointToPoint(),
    o3d.pipelines.registration.ICPConvergenceCriteria(1e-6, 1e-6, 200)), n=3)
rows.append(("Open3D registration_icp (point-to-point), at most 200 iterations", t, r.fitness, r.inlier_rmse, *err(r.transformation)))

print("| tool | seconds (median of 5) | fitness | inlier RMSE | rotation error | translation error |\n|---|---|---|---|---|---|")
for name, t, f, r, de, te in rows:
    print(f"| {name} | {t:.3f} | {f:.4f} | {r * 1e3:.2f} mm | {de:.3f} deg | {te:.1f} mm |")
print(f"initial error: {err(init)[0]:.2f} deg, {err(init)[1]:.1f} mm")
print(f"Open3D point-to-point / fusemap point-to-point time: {rows[0][1] / rows[3][1]:.2f}x; / fusemap point-to-plane: {rows[0][1] / rows[4][1]:.2f}x")
shutil.rmtree(work)
