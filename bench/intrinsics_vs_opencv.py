"""Side-by-side intrinsics benchmark: `fusemap calibrate intrinsics` against OpenCV's
`cv2.calibrateCamera` given the same detected corners, on the `chessboard` dataset.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy opencv-python-headless
    cargo build --release -p fusemap-cli
    bench/.venv/bin/python bench/intrinsics_vs_opencv.py

fusemap detects the corners and calibrates; its JSON report carries the corners, which
OpenCV then calibrates from with the same board geometry and the full 5-coefficient model.
Times are the calibration proper (detection excluded): fusemap's from its report, OpenCV's
in-process (best of three). Prints a Markdown table with the truth the simulator rendered with.
"""
import json
import subprocess
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
EXE = ROOT / "target/release/fusemap"
TRUTH = dict(fx=600.0, fy=598.0, cx=321.7, cy=238.2, k1=-0.21, k2=0.09, p1=0.0011, p2=-0.0007, k3=-0.02)


def main():
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "rgb.yaml"
        subprocess.run([str(EXE), "-q", "calibrate", "intrinsics", str(ROOT / "datasets/chessboard"),
                        "--out", str(out)], check=True)
        ours = json.loads(out.with_suffix(".json").read_text())
    obj = np.array([[0.03 * c, 0.03 * r, 0.0] for r in range(6) for c in range(8)], np.float32)
    corners = [np.array(v, np.float32).reshape(-1, 1, 2) for v in ours["corners"]]
    best = None
    for _ in range(3):
        start = time.perf_counter()
        rms, k, dist, _, _ = cv2.calibrateCamera([obj] * len(corners), corners, (640, 480), None, None)
        t = time.perf_counter() - start
        best = t if best is None else min(best, t)
    d = dist.ravel()
    cv = dict(fx=k[0, 0], fy=k[1, 1], cx=k[0, 2], cy=k[1, 2], k1=d[0], k2=d[1], p1=d[2], p2=d[3], k3=d[4])
    fm = dict(fx=ours["fx"], fy=ours["fy"], cx=ours["cx"], cy=ours["cy"],
              **dict(zip(["k1", "k2", "p1", "p2", "k3"], ours["distortion"])))
    print(f"opencv {cv2.__version__}, {len(corners)} views")
    print("| parameter | truth | fusemap | OpenCV | fusemap - OpenCV |")
    print("|---|---|---|---|---|")
    for name in TRUTH:
        print(f"| {name} | {TRUTH[name]:.4f} | {fm[name]:.4f} | {cv[name]:.4f} | {fm[name] - cv[name]:+.4f} |")
    print(f"| RMS (px) | | {ours['rms_px']:.4f} | {rms:.4f} | {ours['rms_px'] - rms:+.4f} |")
    print(f"| time (s) | | {ours['calibrate_seconds']:.3f} | {best:.3f} | |")


if __name__ == "__main__":
    main()
