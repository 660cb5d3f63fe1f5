"""Side-by-side random-forest benchmark: fusemap's forest against scikit-learn's
`RandomForestClassifier` on the same samples, in one run, on three tasks of different
character, at depths 12, 15 and unbounded, over three seeds.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy scikit-learn
    cargo build --release -p fusemap-examples --example forest_benchmark
    cargo run --release -p fusemap-cli -- classify train datasets/room-small \
        --out target/room-small-model.json --samples-out target/simulated_spectra.csv
    bench/.venv/bin/python bench/forest_vs_sklearn.py [TRAIN_SAMPLES]
    bench/.venv/bin/python bench/forest_vs_sklearn.py --fixture datasets/fixtures/forest-overlap

Tasks (each seed draws its own samples and seeds both forests):
- `spectra`: 9-band reflectance spectra of six materials, a smooth mean spectrum per class
  plus correlated per-sample brightness and slope and band noise (classes overlap a little);
- `overlap`: scikit-learn's `make_classification`, six classes of three Gaussian clusters each
  in 9 features (7 informative, 2 redundant), `class_sep = 0.6` and 3 % of labels flipped, so
  classes overlap much and deep trees matter;
- `simulated`: the spectra fusemap's simulator rendered for room-small's first multispectral
  capture, inside its LabelMe polygons and balanced across its four classes (1,728 pixels: the
  CSV `classify train --samples-out` writes; skipped when absent), split 80/20 by seed.

Both forests get 100 trees, sqrt(F) features per split, two threads, and scikit-learn's other
defaults (bootstrap, Gini, `min_samples_leaf = 1`); both are timed training on TRAIN_SAMPLES
(default 100,000) samples and scored on 20,000 held-out ones (SEEDS=1,2,3 in the environment
chooses the seeds); the first seed also times
predicting a cube of W x H pixels (default 1024 x 768) tiled from the test samples.
scikit-learn's timings are in-process; fusemap's come from its example binary (reading the
CSVs excluded). Prints Markdown tables.

`--fixture DIR` writes the small hard task the forest's accuracy test reads instead: 2,000
training and 4,000 test samples of `overlap` (seed 11), and scikit-learn's test accuracy with
100 trees at depth 12 and unbounded for seeds 1-10 (`sklearn.json`).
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
from sklearn.datasets import make_classification
from sklearn.ensemble import RandomForestClassifier

ROOT = Path(__file__).resolve().parent.parent
EXE = ROOT / "target/release/examples/forest_benchmark"
SIMULATED = ROOT / "target/simulated_spectra.csv"
BANDS = np.array([633, 653, 674, 690, 712, 732, 745, 764, 781], float)
TREES = 100
DEPTHS = [12, 15, None]
SEEDS = [int(s) for s in os.environ.get("SEEDS", "1,2,3").split(",")]
W, H = int(os.environ.get("W", "1024")), int(os.environ.get("H", "768"))


def spectra(n, rng):
    t = (BANDS - 700.0) / 80.0
    means = np.array([0.35 + 0.02 * t, 0.25 + 0.15 * t, 0.55 + 0.05 * t**2,
                      0.30 - 0.05 * t, 0.62 + 0.00 * t, 0.40 + 0.10 * np.sin(3 * t)])
    y = rng.integers(0, len(means), n)
    gain = rng.normal(1.0, 0.08, (n, 1))
    slope = rng.normal(0.0, 0.02, (n, 1)) * t
    x = means[y] * gain + slope + rng.normal(0.0, 0.015, (n, len(BANDS)))
    return x.astype(np.float32), y


def task(name, n, seed):
    """(train x, train y, test x, test y) of a task, or None when its data is missing."""
    rng = np.random.default_rng(seed)
    if name == "spectra":
        xtr, ytr = spectra(n, rng)
        xte, yte = spectra(20_000, rng)
        return xtr, ytr, xte, yte
    if name == "overlap":
        x, y = make_classification(n_samples=n + 20_000, n_features=9, n_informative=7,
                                   n_redundant=2, n_classes=6, n_clusters_per_class=3,
                                   class_sep=0.6, flip_y=0.03, random_state=seed)
        x = x.astype(np.float32)
        return x[:n], y[:n], x[n:], y[n:]
    if not SIMULATED.exists():
        return None
    rows = np.genfromtxt(SIMULATED, delimiter=",", skip_header=1, dtype=str)
    names = sorted(set(rows[:, 0]))
    y = np.array([names.index(c) for c in rows[:, 0]])
    x = rows[:, 1:].astype(np.float32)
    order = rng.permutation(len(y))
    cut = int(0.8 * len(y))
    return x[order[:cut]], y[order[:cut]], x[order[cut:]], y[order[cut:]]


def write_csv(path, x, y):
    with open(path, "w") as f:
        f.write("class," + ",".join(f"b{j}" for j in range(x.shape[1])) + "\n")
        for row, c in zip(x, y):
            f.write(f"m{c}," + ",".join(str(np.float32(v)) for v in row) + "\n")


def fusemap(xtr, ytr, xte, yte, depth, seed, cube):
    with tempfile.TemporaryDirectory() as d:
        tr, te = Path(d) / "train.csv", Path(d) / "test.csv"
        write_csv(tr, xtr, ytr)
        write_csv(te, xte, yte)
        w, h = cube
        out = subprocess.run([str(EXE), str(tr), str(te), str(TREES), str(depth or 0), str(w),
                              str(h), str(seed)], check=True, capture_output=True,
                             text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def sklearn_forest(xtr, ytr, xte, yte, depth, seed, cube):
    clf = RandomForestClassifier(n_estimators=TREES, max_depth=depth, max_features="sqrt",
                                 n_jobs=2, random_state=seed)
    start = time.perf_counter()
    clf.fit(xtr, ytr)
    train = time.perf_counter() - start
    acc = float((clf.predict(xte) == yte).mean())
    predict = float("nan")
    if cube[0] * cube[1] > 0:
        pixels = np.resize(xte, (cube[0] * cube[1], xte.shape[1]))
        start = time.perf_counter()
        clf.predict(pixels)
        predict = time.perf_counter() - start
    return {"train_seconds": train, "accuracy": acc, "predict_seconds": predict}


def write_fixture(out):
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    x, y = make_classification(n_samples=6_000, n_features=9, n_informative=7, n_redundant=2,
                               n_classes=6, n_clusters_per_class=3, class_sep=0.6, flip_y=0.03,
                               random_state=11)
    x = x.astype(np.float32)
    xtr, ytr, xte, yte = x[:2_000], y[:2_000], x[2_000:], y[2_000:]
    write_csv(out / "train.csv", xtr, ytr)
    write_csv(out / "test.csv", xte, yte)
    result = {"sklearn": sklearn.__version__, "trees": TREES, "max_features": "sqrt",
              "seeds": list(range(1, 11)), "accuracy": {}}
    for depth in [12, None]:
        accs = []
        for seed in result["seeds"]:
            clf = RandomForestClassifier(n_estimators=TREES, max_depth=depth,
                                         max_features="sqrt", n_jobs=2, random_state=seed)
            accs.append(float((clf.fit(xtr, ytr).predict(xte) == yte).mean()))
        result["accuracy"][str(depth or "none")] = accs
        print(f"depth {depth}: {np.mean(accs):.4f} +- {np.std(accs):.4f}")
    (out / "sklearn.json").write_text(json.dumps(result, indent=1) + "\n")


def main():
    if len(sys.argv) > 2 and sys.argv[1] == "--fixture":
        write_fixture(sys.argv[2])
        return
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
          f"numpy {np.__version__}, scikit-learn {sklearn.__version__}; {n} training samples, "
          f"{TREES} trees, seeds {SEEDS}")
    rows = []
    for name in ["spectra", "overlap", "simulated"]:
        for depth in DEPTHS:
            ours, theirs = [], []
            for k, seed in enumerate(SEEDS):
                data = task(name, n, seed)
                if data is None:
                    break
                cube = (W, H) if k == 0 else (0, 0)
                ours.append(fusemap(*data, depth, seed, cube))
                theirs.append(sklearn_forest(*data, depth, seed, cube))
                print(f"  {name} depth {depth} seed {seed}: fusemap {ours[-1]['accuracy']:.4f} "
                      f"in {ours[-1]['train_seconds']:.2f} s, scikit-learn "
                      f"{theirs[-1]['accuracy']:.4f} in {theirs[-1]['train_seconds']:.2f} s",
                      flush=True)
            if ours:
                rows.append((name, depth, len(data[1]), ours, theirs))
    print()
    print("| task | depth | train samples | fusemap accuracy | scikit-learn accuracy | gap (pp) "
          "| fusemap train | scikit-learn train | train ratio | fusemap predict | "
          "scikit-learn predict | predict ratio |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, depth, count, ours, theirs in rows:
        a = np.array([o["accuracy"] for o in ours]) * 100
        b = np.array([t["accuracy"] for t in theirs]) * 100
        ta = np.mean([o["train_seconds"] for o in ours])
        tb = np.mean([t["train_seconds"] for t in theirs])
        pa, pb = ours[0]["predict_seconds"], theirs[0]["predict_seconds"]
        print(f"| {name} | {depth or 'none'} | {count} | {a.mean():.2f} +- {a.std():.2f} % | "
              f"{b.mean():.2f} +- {b.std():.2f} % | {a.mean() - b.mean():+.2f} | {ta:.2f} s | "
              f"{tb:.2f} s | {tb / ta:.1f}x | {pa:.2f} s | {pb:.2f} s | {pb / pa:.1f}x |")
    print(f"\npredict: a {W} x {H} cube, first seed only")


if __name__ == "__main__":
    main()
