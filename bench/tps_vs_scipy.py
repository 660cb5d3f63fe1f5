"""Thin-plate spline, fusemap against scipy, side by side on seed 000 style data.

The workbench set (datasets/workbench): camera markers projected into the plane of the
surface markers (seed 000 eqs 9-17, here in NumPy), radar estimates as sources. One 70 / 30
division (74 / 32 of 106 pairs); a spline with p = 0.934 fitted on the training pairs and
evaluated at the test sources, timed over many runs by fusemap's `tps_timing` example and by
`scipy.interpolate.RBFInterpolator(kernel='thin_plate_spline')`. fusemap fits in standardised
sources (centroid, RMS radius) with smoothing (1 - p) / p on the r^2 ln r^2 basis; scipy gets
the same standardised sources and smoothing (1 - p) / (2 p) on its r^2 ln r basis, so both
fit the same spline and their predictions must agree.

    cargo build --release -p fusemap-radar-lidar --example tps_timing
    bench/.venv/bin/python bench/tps_vs_scipy.py
"""
import subprocess, tempfile, time, os
import numpy as np
from scipy.interpolate import RBFInterpolator

root = os.path.join(os.path.dirname(__file__), "..")
w = os.path.join(root, "datasets/workbench/workbench")
load = lambda f: np.loadtxt(os.path.join(w, f), delimiter=",", comments="#", skiprows=2)
radar, cam, ground = load("radar_estimates.csv"), load("camera_markers.csv"), load("surface_markers.csv")
# Plane frame of the ground markers, normal toward the camera, right-handed.
c = ground[:, 1:].mean(axis=0)
_, _, vt = np.linalg.svd(ground[:, 1:] - c)
axes = vt.T
if axes[:, 2] @ c > 0:
    axes[:, 2] *= -1
if np.linalg.det(axes) < 0:
    axes[:, 1] *= -1
truth = ((cam[:, 1:] - c) @ axes)[:, :2]
x = radar[:, 1:]
rng = np.random.default_rng(1)
idx = rng.permutation(len(x))
train, test = idx[:74], idx[74:]
p = 0.934
lam = (1 - p) / p

with tempfile.TemporaryDirectory() as d:
    tr, te = os.path.join(d, "train.csv"), os.path.join(d, "test.csv")
    np.savetxt(tr, np.hstack([x[train], truth[train]]), delimiter=",", fmt="%.12g")
    np.savetxt(te, x[test], delimiter=",", fmt="%.12g")
    exe = os.path.join(root, "target/release/examples/tps_timing")
    out = subprocess.run([exe, tr, te, str(p), "20000"], capture_output=True, text=True, check=True).stdout.split()
    ours_us = float(out[0])
    ours = np.array([[float(v) for v in r.split(",")] for r in out[1:]])

o = x[train].mean(axis=0)
s = np.sqrt(((x[train] - o) ** 2).sum(axis=1).mean())
std = lambda q: (q - o) / s
def scipy_fit_eval():
    f = RBFInterpolator(std(x[train]), truth[train], kernel="thin_plate_spline", smoothing=lam / 2)
    return f(std(x[test]))
best = float("inf")
for _ in range(5):
    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        theirs = scipy_fit_eval()
    best = min(best, (time.perf_counter() - t0) / n * 1e6)
diff = np.abs(ours - theirs).max()
rmse = lambda pred: np.sqrt(((pred - truth[test]) ** 2).sum(axis=1).mean())
print(f"scipy {__import__('scipy').__version__}; 74 training, 32 test points, p = {p}")
print(f"| | fusemap | scipy |\n|---|---|---|")
print(f"| fit + evaluate | {ours_us:.1f} us | {best:.1f} us (best of 5) |")
print(f"| test RMSE | {1e3 * rmse(ours):.4f} mm | {1e3 * rmse(theirs):.4f} mm |")
print(f"largest prediction difference: {diff:.2e} m; scipy / fusemap time: {best / ours_us:.1f}x")
