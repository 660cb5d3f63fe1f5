"""DBSCAN: fusemap's grid DBSCAN against scikit-learn's DBSCAN and Open3D's cluster_dbscan,
with linfa-clustering's beside them, on the same points in the same script.

Two sets, both planar (Open3D gets z = 0):
- a radar scan: 500 detections, 12 targets of 30 points (0.1 m spread) and 140 scattered
  clutter points over 12 x 6 m; eps 0.3 m, 4 points;
- dense clusters: 100,000 points in 20 clusters of 5,000 (0.025 m spread); eps 0.05 m,
  10 points (each point has some thousands of neighbours).
Times are medians of five runs (three for the slow ones); labels are compared by the adjusted
Rand index against scikit-learn's.

    cargo build --release -p fusemap-radar-odometry --features linfa-reference --example dbscan_timing
    bench/.venv/bin/python bench/dbscan_vs_sklearn.py
"""
import os, subprocess, tempfile, time
import numpy as np
import open3d as o3d
import sklearn
from sklearn.cluster import DBSCAN
from sklearn.metrics import adjusted_rand_score

root = os.path.join(os.path.dirname(__file__), "..")
exe = os.path.join(root, "target/release/examples/dbscan_timing")
rng = np.random.default_rng(3)
work = tempfile.mkdtemp()

def scan():
    centres = rng.uniform([0, -3], [12, 3], (12, 2))
    pts = np.concatenate([c + rng.normal(0, 0.1, (30, 2)) for c in centres])
    return np.concatenate([pts, rng.uniform([0, -3], [12, 3], (140, 2))]), 0.3, 4

def dense():
    centres = rng.uniform(-20, 20, (20, 2))
    return np.concatenate([c + rng.normal(0, 0.025, (5000, 2)) for c in centres]), 0.05, 10

def median(f, n):
    ts, r = [], None
    for _ in range(n):
        t0 = time.perf_counter(); r = f(); ts.append(time.perf_counter() - t0)
    return sorted(ts)[n // 2], r

print(f"scikit-learn {sklearn.__version__}, open3d {o3d.__version__}")
for name, (pts, eps, k) in [("radar scan, 500 points", scan()), ("dense clusters, 100,000 points", dense())]:
    runs = 5 if len(pts) < 10000 else 3
    t_sk, sk = median(lambda: DBSCAN(eps=eps, min_samples=k).fit_predict(pts), runs)
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.c_[pts, np.zeros(len(pts))]))
    t_o3d, o3 = median(lambda: np.asarray(cloud.cluster_dbscan(eps=eps, min_points=k)), runs)
    src, out = os.path.join(work, "points.bin"), os.path.join(work, "labels.bin")
    pts.astype("<f8").tofile(src)
    lines = subprocess.run([exe, src, "2", str(eps), str(k), out, "linfa"], check=True,
                           capture_output=True, text=True).stdout.split("\n")
    times = {l.split()[0]: float(l.split()[1]) for l in lines if l}
    ours = np.fromfile(out, dtype="<i8")
    n_sk = sk.max() + 1
    print(f"\n{name}: eps {eps}, min points {k}; scikit-learn finds {n_sk} clusters, "
          f"{(sk < 0).sum()} noise points")
    print(f"  {'tool':<14}{'time (ms)':>12}{'vs fusemap':>12}{'ARI vs sklearn':>16}")
    for tool, t, lab in [("fusemap", times["fusemap"], ours), ("scikit-learn", t_sk, sk),
                         ("Open3D", t_o3d, o3), ("linfa", times["linfa"], None)]:
        ari = f"{adjusted_rand_score(sk, lab):.6f}" if lab is not None else "-"
        print(f"  {tool:<14}{t * 1e3:>12.3f}{t / times['fusemap']:>11.1f}x{ari:>16}")
