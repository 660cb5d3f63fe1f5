"""`fusemap register` side by side with small_gicp (PyPI `small_gicp`, Koide 2024) and Open3D
(PyPI `open3d-cpu`) on a real KITTI velodyne scan, with a known answer: the target is every
other point of the scan, the source the remaining points moved by 2 deg about a tilted axis
and 50 cm, so the two clouds sample the same street differently (as two sweeps do) and the
truth is exact.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy small_gicp open3d-cpu
    cargo build --release -p fusemap-cli
    bench/.venv/bin/python bench/register_vs_peers.py ../shared/real/kitti-object-000000/000000.bin

Both downsample to 0.25 m voxels (small_gicp's default `downsampling_resolution`), pair within
1 m (its default `max_correspondence_distance`) and run on 2 threads; small_gicp stops by its
default tolerances (0.1 deg, 1 mm) or 20 iterations, fusemap by Open3D's (fitness and RMSE
changes under 1e-6) or 30. small_gicp's time is its `align` call (downsampling, covariances,
tree and iterations); fusemap's is the registration in metrics.json (covariances, tree and
iterations; the voxel filter and file reading are outside it) and the whole command.
Open3D runs as its tutorials set it: `voxel_down_sample(0.25)` on both clouds, the target's
normals from its 10 nearest neighbours for point-to-plane (as fusemap's), 1 m correspondence
distance, `ICPConvergenceCriteria(1e-6, 1e-6, 30)` (fusemap's tolerances), 2 OpenMP threads;
its time is downsampling, normals and `registration_icp`.
"""
import json, os, subprocess, sys, tempfile, time
os.environ.setdefault("OMP_NUM_THREADS", "2")
import numpy as np

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
exe = os.environ.get("FUSEMAP_BIN", os.path.join(root, "target/release/fusemap"))
scan = np.fromfile(sys.argv[1], dtype="<f4").reshape(-1, 4)
work = tempfile.mkdtemp(prefix="register_vs_peers_")

axis = np.array([0.2, -0.3, 1.0]) / np.linalg.norm([0.2, -0.3, 1.0])
angle = np.radians(2.0)
k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
motion = np.eye(4)
motion[:3, :3] = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
motion[:3, 3] = [0.3, -0.4, 0.0]
target = scan[0::2, :3].astype(np.float64)
source = (scan[1::2, :3].astype(np.float64) @ motion[:3, :3].T) + motion[:3, 3]
truth = np.linalg.inv(motion)  # T_target_source


def errors(t):
    d = np.linalg.inv(truth) @ t
    rot = np.degrees(np.arccos(np.clip((np.trace(d[:3, :3]) - 1) / 2, -1, 1)))
    return np.linalg.norm(d[:3, 3]), rot


def write_bin(path, pts):
    out = np.zeros((len(pts), 4), dtype="<f4")
    out[:, :3] = pts
    out.tofile(path)


tpath, spath = os.path.join(work, "target.bin"), os.path.join(work, "source.bin")
write_bin(tpath, target)
write_bin(spath, source)
rows = []
for method in ["gicp", "point-to-plane", "point-to-point"]:
    out = os.path.join(work, method)
    start = time.perf_counter()
    subprocess.run([exe, "-q", "register", spath, tpath, "--method", method, "--voxel", "0.25",
                    "--max-distance", "1.0", "--out", out], check=True)
    wall = time.perf_counter() - start
    m = json.load(open(os.path.join(out, "metrics.json")))
    t, r = errors(np.array(m["transform"]))
    rows.append((f"fusemap {method}", t, r, m["seconds"], wall, m["iterations"], m["stopped"]))
try:
    import small_gicp
    for kind in ["GICP", "PLANE_ICP", "ICP"]:
        start = time.perf_counter()
        res = small_gicp.align(target, source, registration_type=kind, downsampling_resolution=0.25,
                               max_correspondence_distance=1.0, num_threads=2)
        secs = time.perf_counter() - start
        t, r = errors(res.T_target_source)
        rows.append((f"small_gicp {kind}", t, r, secs, None, res.iterations,
                     "converged" if res.converged else "not converged"))
except ImportError as e:
    rows.append(("small_gicp", float("nan"), float("nan"), float("nan"), None, 0, f"not installed: {e}"))
try:
    import open3d as o3d
    reg = o3d.pipelines.registration
    for name, estimation in [("point-to-point", reg.TransformationEstimationPointToPoint()),
                             ("point-to-plane", reg.TransformationEstimationPointToPlane())]:
        start = time.perf_counter()
        src = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(source)).voxel_down_sample(0.25)
        tgt = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(target)).voxel_down_sample(0.25)
        if name == "point-to-plane":
            tgt.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(10))
        res = reg.registration_icp(src, tgt, 1.0, np.eye(4), estimation,
                                   reg.ICPConvergenceCriteria(1e-6, 1e-6, 30))
        secs = time.perf_counter() - start
        t, r = errors(np.asarray(res.transformation))
        rows.append((f"Open3D {name}", t, r, secs, None, "-", f"fitness {res.fitness:.3f}"))
except ImportError as e:
    rows.append(("Open3D", float("nan"), float("nan"), float("nan"), None, 0, f"not installed: {e}"))
print(f"{len(source)} source and {len(target)} target points (before the 0.25 m voxels)")
print("| method | translation error (mm) | rotation error (deg) | s registering | s whole command | iterations | stopped |")
print("|---|---|---|---|---|---|---|")
for name, t, r, secs, wall, it, stop in rows:
    wall_text = f"{wall:.3f}" if wall is not None else "-"
    print(f"| {name} | {t * 1e3:.2f} | {r:.4f} | {secs:.3f} | {wall_text} | {it} | {stop} |")
