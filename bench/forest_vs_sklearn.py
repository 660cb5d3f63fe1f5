"""Side-by-side random-forest benchmark: fusemap's forest against scikit-learn's
`RandomForestClassifier` on the same samples, in one run.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy scikit-learn
    cargo build --release -p fusemap-examples --example forest_benchmark
    bench/.venv/bin/python bench/forest_vs_sklearn.py [TRAIN_SAMPLES]

The samples are 9-band reflectance spectra of six materials: each class a smooth mean spectrum
plus correlated per-sample variation (brightness, slope) and band noise, so classes overlap a
little and accuracy is below 100 %. Both forests get 100 trees, depth at most 12 (the model
behind fusemap's accuracy figures), sqrt(9) = 3 features per split, two threads; both are
timed training on TRAIN_SAMPLES (default 100,000) samples, scored on 20,000 held-out ones, and
timed predicting a 2048 x 1536 cube (3.1 M pixels). scikit-learn's timings are in-process;
fusemap's come from its example binary (reading the CSVs excluded). DEPTH=N in the environment
changes the depth limit of both. Prints a Markdown table.
"""
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import sklearn
from sklearn.ensemble import RandomForestClassifier

ROOT = Path(__file__).resolve().parent.parent
EXE = ROOT / "target/release/examples/forest_benchmark"
BANDS = np.array([633, 653, 674, 690, 712, 732, 745, 764, 781], float)
TREES, DEPTH, W, H = 100, int(os.environ.get("DEPTH", "12")), 2048, 1536


def samples(n, rng):
    t = (BANDS - 700.0) / 80.0
    means = np.array([0.35 + 0.02 * t, 0.25 + 0.15 * t, 0.55 + 0.05 * t**2,
                      0.30 - 0.05 * t, 0.62 + 0.00 * t, 0.40 + 0.10 * np.sin(3 * t)])
    y = rng.integers(0, len(means), n)
    gain = rng.normal(1.0, 0.08, (n, 1))
    slope = rng.normal(0.0, 0.02, (n, 1)) * t
    x = means[y] * gain + slope + rng.normal(0.0, 0.015, (n, len(BANDS)))
    return x.astype(np.float32), y


def write_csv(path, x, y):
    with open(path, "w") as f:
        f.write("class," + ",".join(f"b{int(b)}" for b in BANDS) + "\n")
        for row, c in zip(x, y):
            f.write(f"m{c}," + ",".join(f"{v:.6f}" for v in row) + "\n")


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    rng = np.random.default_rng(7)
    xtr, ytr = samples(n, rng)
    xte, yte = samples(20_000, rng)
    with tempfile.TemporaryDirectory() as d:
        tr, te = Path(d) / "train.csv", Path(d) / "test.csv"
        write_csv(tr, xtr, ytr)
        write_csv(te, xte, yte)
        out = subprocess.run([str(EXE), str(tr), str(te), str(TREES), str(DEPTH), str(W), str(H)],
                             check=True, capture_output=True, text=True).stdout
    ours = json.loads(out.strip().splitlines()[-1])
    clf = RandomForestClassifier(n_estimators=TREES, max_depth=DEPTH, max_features="sqrt",
                                 n_jobs=2, random_state=1)
    start = time.perf_counter()
    clf.fit(xtr, ytr)
    sk_train = time.perf_counter() - start
    sk_acc = float((clf.predict(xte) == yte).mean())
    cube = np.resize(xte, (W * H, len(BANDS)))
    start = time.perf_counter()
    clf.predict(cube)
    sk_predict = time.perf_counter() - start
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
          f"numpy {np.__version__}, scikit-learn {sklearn.__version__}")
    print("| | fusemap | scikit-learn | scikit-learn / fusemap |")
    print("|---|---|---|---|")
    print(f"| train {n} samples, {TREES} trees, depth <= {DEPTH} | {ours['train_seconds']:.2f} s | "
          f"{sk_train:.2f} s | {sk_train / ours['train_seconds']:.1f}x |")
    print(f"| test accuracy (20,000 samples) | {ours['accuracy'] * 100:.2f} % | {sk_acc * 100:.2f} % | |")
    print(f"| predict {W} x {H} | {ours['predict_seconds']:.2f} s | {sk_predict:.2f} s | "
          f"{sk_predict / ours['predict_seconds']:.1f}x |")


if __name__ == "__main__":
    main()
