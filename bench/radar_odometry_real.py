"""fusemap's radar odometry on a real drive of a car with four radars (RadarScenes layout),
side by side with KISS-ICP (PyPI `kiss-icp`) and a NumPy Doppler dead reckoning, all scored
by evo (PyPI `evo`) on the same truth: ATE RMSE after SE(3) alignment (`evo_ape -a`) and the
drift per 100 m (`evo_rpe -a --delta 100 --delta_unit m`, translation RMSE).

    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy evo kiss-icp
    cargo build --release -p fusemap-cli
    bench/.venv/bin/python bench/radar_odometry_real.py ../shared/real/radarscenes-108 MOUNTS.csv

MOUNTS.csv: `radar,x,y,yaw` (metres, radians), one row a radar folder. The drive's folders
are `radarN/` with index-named scans (`range, azimuth, vr, rcs` and columns derived from the
truth, which nobody here reads) and `timestamp_and_odom.csv`; the truth is the car's pose at
`timestamp_odom` from every radar's file.

The peers, each as its authors would run it:
- KISS-ICP (Vizzo et al. 2023) gets the same platform scans fusemap builds: each radar's
  detections in the car frame, grouped by the rig's cycle (the shortest median interval of
  a radar's frames, at most one frame a radar), every point with its time in the cycle for
  KISS-ICP's own deskewing (normalised to [0, 1] over the cycle; the pose it returns is the
  cycle's middle, so it is stamped there). Its defaults but for the ranges: max_range 100 m
  (the radars' reach), min_range 1 m, voxel 1 m (max_range / 100, its own default rule).
  Its threads are left at its default (all cores), fusemap runs on the same two cores.
- The NumPy dead reckoning is the textbook form, vectorised: per radar scan, RANSAC over
  pairs of detections for the car's (v_x, w) with v_y = 0 at the rear axle (`v_r = -u . (v +
  w z x s)`), a 0.2 m/s inlier gate, least squares on the inliers; the velocities of
  consecutive scans (any radar) averaged and integrated on the arc.
"""
import csv, glob, json, os, subprocess, sys, tempfile, time
import numpy as np

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
exe = os.environ.get("FUSEMAP_BIN", os.path.join(root, "target/release/fusemap"))
drive, mounts_csv = sys.argv[1], sys.argv[2]
work = tempfile.mkdtemp(prefix="radar_odometry_real_")

mounts = {}
for row in csv.DictReader(open(mounts_csv)):
    mounts[row["radar"]] = (float(row["x"]), float(row["y"]), float(row["yaw"]))


def read_drive():
    """Every radar scan: (stamp s, radar, range, azimuth, vr) arrays, read once."""
    scans = []
    for name in sorted(mounts):
        stamps = [float(r["timestamp_rad"]) for r in csv.DictReader(open(f"{drive}/{name}/timestamp_and_odom.csv"))]
        for k, t in enumerate(stamps, start=1):
            with open(f"{drive}/{name}/{k}.csv") as f:
                head = f.readline().strip().split(",")
                a = np.array([l.split(",") for l in f.read().split()], dtype=float).reshape(-1, len(head))
            cols = [head.index(c) for c in ("range", "azimuth", "vr")]
            scans.append((t, name, a[:, cols[0]], a[:, cols[1]], a[:, cols[2]]))
    scans.sort(key=lambda s: s[0])
    return scans


def truth():
    poses = {}
    for name in mounts:
        for r in csv.DictReader(open(f"{drive}/{name}/timestamp_and_odom.csv")):
            poses.setdefault(float(r["timestamp_odom"]), (float(r["x_loc"]), float(r["y_loc"]), float(r["yaw_loc"])))
    return sorted((t, *p) for t, p in poses.items())


def write_tum(path, rows):
    with open(path, "w") as f:
        for t, x, y, yaw in rows:
            f.write(f"{t:.9f} {x:.6f} {y:.6f} 0 0 0 {np.sin(yaw / 2):.9f} {np.cos(yaw / 2):.9f}\n")


def evo(est, ref):
    from evo.core import metrics, sync
    from evo.tools import file_interface
    r, e = file_interface.read_tum_trajectory_file(ref), file_interface.read_tum_trajectory_file(est)
    r, e = sync.associate_trajectories(r, e, max_diff=0.01)
    e.align(r, correct_scale=False)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((r, e))
    rpe = metrics.RPE(metrics.PoseRelation.translation_part, delta=100, delta_unit=metrics.Unit.meters, all_pairs=False)
    rpe.process_data((r, e))
    return ape.get_statistic(metrics.StatisticsType.rmse), rpe.get_statistic(metrics.StatisticsType.rmse)


def numpy_dead_reckoning(scans):
    rng = np.random.default_rng(0)
    out = []
    for t, name, rg, az, vr in scans:
        mx, my, myaw = mounts[name]
        th = az + myaw
        ux, uy = np.cos(th), np.sin(th)
        a = np.stack([-ux, -(uy * mx - ux * my)], 1)
        pick = rng.integers(0, len(vr), (50, 2))
        aa = a[pick]
        det = aa[:, 0, 0] * aa[:, 1, 1] - aa[:, 0, 1] * aa[:, 1, 0]
        ok = np.abs(det) > 1e-9
        x = np.linalg.solve(aa[ok], vr[pick[ok]][..., None])[..., 0]
        inliers = np.abs(a @ x.T - vr[:, None]) < 0.2
        best = inliers[:, np.argmax(inliers.sum(0))]
        v, w = np.linalg.lstsq(a[best], vr[best], rcond=None)[0]
        out.append((t, v, w))
    pose, rows = np.zeros(3), []
    for i, (t, v, w) in enumerate(out):
        if i:
            dt = t - out[i - 1][0]
            vv, ww = 0.5 * (v + out[i - 1][1]), 0.5 * (w + out[i - 1][2])
            pose[2] += 0.5 * ww * dt
            pose[:2] += vv * dt * np.array([np.cos(pose[2]), np.sin(pose[2])])
            pose[2] += 0.5 * ww * dt
        rows.append((t, *pose))
    return rows


def platform_scans(scans):
    """fusemap's grouping: the rig's cycle from the stamps, one frame a radar within it."""
    per = {}
    for s in scans:
        per.setdefault(s[1], []).append(s[0])
    cycle = min(np.median(np.diff(v)) for v in per.values())
    groups, cur = [], []
    for s in scans:
        if cur and (s[0] - cur[0][0] >= cycle or any(c[1] == s[1] for c in cur)):
            groups.append(cur)
            cur = []
        cur.append(s)
    groups.append(cur)
    return groups, cycle


def kiss_icp(scans):
    from kiss_icp.config import KISSConfig
    from kiss_icp.kiss_icp import KissICP
    config = KISSConfig()
    config.data.max_range, config.data.min_range, config.data.deskew = 100.0, 1.0, True
    config.mapping.voxel_size = 1.0
    odometry = KissICP(config)
    groups, cycle = platform_scans(scans)
    rows = []
    start = time.perf_counter()
    for g in groups:
        end = max(s[0] for s in g)
        pts, stamps = [], []
        for t, name, rg, az, vr in g:
            mx, my, myaw = mounts[name]
            th = az + myaw
            pts.append(np.stack([mx + rg * np.cos(th), my + rg * np.sin(th), np.zeros_like(rg)], 1))
            stamps.append(np.full(len(rg), 1.0 + (t - end) / cycle))
        odometry.register_frame(np.concatenate(pts), np.concatenate(stamps))
        p = odometry.last_pose
        rows.append((end - 0.5 * cycle, p[0, 3], p[1, 3], np.arctan2(p[1, 0], p[0, 0])))
    return rows, (time.perf_counter() - start) / len(groups) * 1e3


def main():
    gt = os.path.join(work, "truth.tum")
    write_tum(gt, truth())
    results = []
    for method in ["doppler-window", "landmark-icp", "doppler-icp", "doppler", "icp", "ndt"]:
        out = os.path.join(work, method)
        start = time.perf_counter()
        subprocess.run([exe, "-q", "odometry", drive, "--mounts", mounts_csv, "--method", method,
                        "--nonholonomic", "--out", out], check=True)
        wall = time.perf_counter() - start
        m = json.load(open(os.path.join(out, "metrics.json")))
        ate, drift = evo(os.path.join(out, "trajectory.tum"), gt)
        d = m["divergence"]
        results.append((f"fusemap {method}", ate, drift, m["ms_per_frame"], m["ms_per_frame_with_io"],
                        f"{m['frames']} scans, {m['skipped']} skipped, "
                        f"{len(d['flagged_frames']) if d else 0} flagged as diverging; ATE in metrics.json "
                        f"{m['ate_m']['rmse']:.2f} m; whole command {wall:.1f} s"))
    scans = read_drive()
    start = time.perf_counter()
    rows = numpy_dead_reckoning(scans)
    ms = (time.perf_counter() - start) / len(rows) * 1e3
    path = os.path.join(work, "numpy.tum")
    write_tum(path, rows)
    ate, drift = evo(path, gt)
    results.append(("NumPy Doppler dead reckoning", ate, drift, ms, None, f"{len(rows)} radar scans"))
    try:
        rows, ms = kiss_icp(scans)
        path = os.path.join(work, "kiss.tum")
        write_tum(path, rows)
        ate, drift = evo(path, gt)
        results.append(("KISS-ICP", ate, drift, ms, None, f"{len(rows)} platform scans"))
    except ImportError as e:
        results.append(("KISS-ICP", float("nan"), float("nan"), float("nan"), None, f"not installed: {e}"))
    print("| method | ATE RMSE (m) | drift per 100 m (m) | ms a scan | ms with reading | note |")
    print("|---|---|---|---|---|---|")
    for name, ate, drift, ms, io, note in results:
        io_text = f"{io:.2f}" if io is not None else "-"
        print(f"| {name} | {ate:.2f} | {drift:.3f} | {ms:.2f} | {io_text} | {note} |")
    print(f"(trajectories in {work})")


if __name__ == "__main__":
    main()
