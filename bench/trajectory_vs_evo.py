"""fusemap eval ate / rpe against evo on the same files: every statistic must agree to 1e-6.

Shared test trajectories: a 3-D wander of 200 poses at 10 Hz as the reference; an estimate
with drift, noise, a 4 ms time offset, missing poses and a scale of 0.9 (TUM), and the same
pair as KITTI pose files (paired by line). evo (PyPI `evo`) computes APE (translation part)
and RPE (translation part and rotation angle in degrees, delta in frames) after its
association (max_diff 0.01 s) and Umeyama alignment; fusemap's `eval` writes the same
statistics to metrics.json.

    bench/.venv/bin/pip install evo
    cargo build --release -p fusemap-cli
    bench/.venv/bin/python bench/trajectory_vs_evo.py
"""
import json, os, subprocess, sys, tempfile
import numpy as np
from scipy.spatial.transform import Rotation
from evo.core import metrics, sync
from evo.core.trajectory import PoseTrajectory3D, PosePath3D
from evo.tools import file_interface

root = os.path.join(os.path.dirname(__file__), "..")
exe = os.path.join(root, "target/release/fusemap")
rng = np.random.default_rng(7)
n = 200
t = np.arange(n) * 0.1 + 1700000000.0
pos = np.stack([np.cos(0.05 * np.arange(n)) * 5, np.sin(0.03 * np.arange(n)) * 3, 0.01 * np.arange(n)], 1)
rot = Rotation.from_euler("zyx", np.stack([0.04 * np.arange(n), 0.1 * np.sin(0.1 * np.arange(n)), 0.05 * np.cos(0.07 * np.arange(n))], 1))
g = Rotation.from_euler("zyx", [0.4, -0.1, 0.2])
drift = np.cumsum(rng.normal(0, 0.01, (n, 3)), 0)
est_pos = 0.9 * g.apply(pos + drift + rng.normal(0, 0.02, (n, 3))) + np.array([1.0, -2.0, 0.5])
est_rot = g * rot * Rotation.from_rotvec(rng.normal(0, 0.01, (n, 3)))
keep = np.ones(n, bool); keep[[5, 17, 60, 61, 150]] = False

def tum(path, stamps, p, r):
    q = r.as_quat()
    with open(path, "w") as f:
        for s, a, b in zip(stamps, p, q):
            f.write(f"{s:.9f} {a[0]:.9f} {a[1]:.9f} {a[2]:.9f} {b[0]:.9f} {b[1]:.9f} {b[2]:.9f} {b[3]:.9f}\n")

def kitti(path, p, r):
    m = r.as_matrix()
    with open(path, "w") as f:
        for a, b in zip(p, m):
            row = np.hstack([b, a[:, None]]).ravel()
            f.write(" ".join(f"{v:.9e}" for v in row) + "\n")

def ours(kind, est, ref, align, delta=None):
    with tempfile.TemporaryDirectory() as d:
        args = [exe, "-q", "eval", kind, est, ref, "--align", align, "--out", d]
        if delta:
            args += ["--delta", str(delta)]
        subprocess.run(args, check=True)
        return json.load(open(os.path.join(d, "metrics.json")))

def theirs(kind, est, ref, align, delta=None, is_kitti=False):
    if is_kitti:
        r, e = file_interface.read_kitti_poses_file(ref), file_interface.read_kitti_poses_file(est)
    else:
        r, e = file_interface.read_tum_trajectory_file(ref), file_interface.read_tum_trajectory_file(est)
        r, e = sync.associate_trajectories(r, e, max_diff=0.01)
    if align != "none":
        e.align(r, correct_scale=(align == "sim3"))
    out = {}
    if kind == "ate":
        m = metrics.APE(metrics.PoseRelation.translation_part)
        m.process_data((r, e))
        out["translation_m"] = m.get_all_statistics()
    else:
        for rel, key in [(metrics.PoseRelation.translation_part, "translation_m"), (metrics.PoseRelation.rotation_angle_deg, "rotation_deg")]:
            m = metrics.RPE(rel, delta, metrics.Unit.frames, all_pairs=False)
            m.process_data((r, e))
            out[key] = m.get_all_statistics()
    return out

worst = 0.0
with tempfile.TemporaryDirectory() as d:
    ref, est = os.path.join(d, "ref.tum"), os.path.join(d, "est.tum")
    tum(ref, t, pos, rot)
    tum(est, (t + 0.004)[keep], est_pos[keep], est_rot[keep])
    kref, kest = os.path.join(d, "ref.txt"), os.path.join(d, "est.txt")
    kitti(kref, pos, rot)
    kitti(kest, est_pos, est_rot)
    cases = [("ate", "se3", None, False), ("ate", "sim3", None, False), ("ate", "none", None, False),
             ("rpe", "se3", 1, False), ("rpe", "sim3", 5, False), ("ate", "se3", None, True), ("rpe", "none", 10, True)]
    print(f"evo {__import__('evo').__version__}")
    print("| case | statistic | fusemap | evo |\n|---|---|---|---|")
    for kind, align, delta, k in cases:
        e, r = (kest, kref) if k else (est, ref)
        a, b = ours(kind, e, r, align, delta), theirs(kind, e, r, align, delta, k)
        for key, stats in b.items():
            for s in ["rmse", "mean", "median", "std", "min", "max"]:
                diff = abs(a[key][s] - stats[s])
                worst = max(worst, diff)
            label = f"{kind} {align}{' delta ' + str(delta) if delta else ''}{' (KITTI)' if k else ''} {key}"
            print(f"| {label} | rmse | {a[key]['rmse']:.9f} | {stats['rmse']:.9f} |")
print(f"largest difference over all statistics: {worst:.2e}")
sys.exit(0 if worst < 1e-6 else 1)
