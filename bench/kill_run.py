#!/usr/bin/env python3
"""Kills `fusemap run` at random moments and checks that its output directory always holds
either the whole old output set or the whole new one (issue 28).

The old set is a run of datasets/room-small with the default configuration (the colour and
materials stages calibrate, so it has a `calibration/` folder); the new set is a run with the
dataset's extrinsics (no `calibration/`, another `pipeline.toml`). Before each trial the
directory is restored to the old set, with a file of the user's beside it. Each trial kills
the run (SIGKILL) at a random moment: most uniformly over the run, some the moment its
staging folder holds the output manifest (the commit has begun). Then:

- the top-level and nested file names are exactly those of the old set or of the new set;
- every file whose bytes do not vary between runs equals that set's (pipeline.toml, the PLY,
  the PNG plots...); the others (metrics with timings, glb and mcap with write times) parse;
- the user's file is still there;
- no staging folder is left once a later run on the directory has finished.

Usage: python3 bench/kill_run.py [--bin target/release/fusemap] [--trials 20] [--seed 28]
"""

import argparse
import hashlib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fusemap_bin import DEFAULT, executable

ROOT = Path(__file__).resolve().parent.parent
DATASET = ROOT / "datasets" / "room-small"
NEW_CONFIG = '[colour]\nextrinsic = "dataset"\n\n[materials]\nextrinsic = "dataset"\n'


def snapshot(d: Path) -> dict:
    """Relative path -> sha256 of every file under d (hidden bookkeeping included)."""
    out = {}
    for p in sorted(d.rglob("*")):
        if p.is_file():
            out[str(p.relative_to(d))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def run(bin_: Path, out: Path, config: Path | None) -> float:
    args = [str(bin_), "-q", "run", str(DATASET), "--out", str(out)]
    if config:
        args += ["--config", str(config)]
    t0 = time.monotonic()
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - t0


def complete(bin_: Path, d: Path, name: str) -> bool:
    """Whether a file whose bytes vary between runs is nevertheless whole."""
    p = d / name
    if name.endswith(".json"):
        try:
            json.loads(p.read_text())
            return True
        except ValueError:
            return False
    if name.endswith((".glb", ".mcap", ".ply")):
        r = subprocess.run([str(bin_), "inspect", str(p)], capture_output=True)
        return r.returncode == 0
    return p.stat().st_size > 0


def which_set(bin_: Path, out: Path, sets: dict, varies: set) -> str | None:
    now = snapshot(out)
    for label, ref in sets.items():
        if set(now) != set(ref):
            continue
        ok = all(
            complete(bin_, out, n) if n in varies else now[n] == ref[n] for n in ref
        )
        if ok:
            return label
    return None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=DEFAULT)
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=28)
    a = ap.parse_args()
    bin_ = executable(a.bin)
    rng = random.Random(a.seed)
    work = Path(tempfile.mkdtemp(prefix="fusemap-kill-"))
    try:
        config = work / "new.toml"
        config.write_text(NEW_CONFIG)
        # Reference sets, and which files vary from run to run.
        old_dir, new_dir, again = work / "old", work / "new", work / "again"
        run(bin_, old_dir, None)
        t_new = run(bin_, new_dir, config)
        run(bin_, again, config)
        new_ref, again_ref = snapshot(new_dir), snapshot(again)
        varies = {n for n in new_ref if again_ref.get(n) != new_ref[n]}
        (old_dir / "notes.txt").write_text("the user's own file\n")
        sets = {"old": snapshot(old_dir), "new": dict(new_ref)}
        sets["new"]["notes.txt"] = sets["old"]["notes.txt"]
        # A file that varies in the new set varies in the old one too (same writers).
        varies |= {n for n in sets["old"] if n.startswith("calibration/") and n.endswith(".json")}
        assert "calibration/lidar-rgb/metrics.json" in sets["old"], "old set lacks calibration/"
        assert not any(n.startswith("calibration/") for n in sets["new"]), "new set calibrates"
        print(f"run with the dataset's extrinsics: {t_new:.1f} s; "
              f"{len(sets['old'])} files old, {len(sets['new'])} new, {len(varies)} vary")

        parent = work / "trials"
        parent.mkdir()
        out = parent / "out"
        seen = {"old": 0, "new": 0}
        failures = 0
        for k in range(a.trials):
            if out.exists():
                shutil.rmtree(out)
            shutil.copytree(old_dir, out, symlinks=True)
            at_commit = k % 4 == 3
            args = [str(bin_), "-q", "run", str(DATASET), "--out", str(out), "--config", str(config)]
            p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            if at_commit:
                manifest = parent / f".out.fusemap-staging-{p.pid}" / ".fusemap-outputs.json"
                while p.poll() is None and not manifest.exists():
                    time.sleep(0.0005)
                time.sleep(rng.uniform(0.0, 0.002))
                moment = "at the commit"
            else:
                delay = rng.uniform(0.0, 1.05 * t_new)
                time.sleep(delay)
                moment = f"at {delay:.2f} s"
            killed = p.poll() is None
            if killed:
                p.send_signal(signal.SIGKILL)
            p.wait()
            label = which_set(bin_, out, sets, varies)
            state = "killed" if killed else "had finished"
            print(f"trial {k + 1:2}: {state} {moment}: directory holds "
                  f"{'the whole ' + label + ' set' if label else 'A MIXTURE'}")
            if label is None:
                failures += 1
                print("  files:", sorted(snapshot(out)))
            else:
                seen[label] += 1
        # A finished run removes what the killed ones left beside the directory.
        run(bin_, out, config)
        left = sorted(p.name for p in parent.iterdir() if p.name != "out")
        if left:
            failures += 1
            print("left beside the output directory after a finished run:", left)
        if which_set(bin_, out, sets, varies) != "new":
            failures += 1
            print("the finished run did not leave the whole new set")
        print(f"{a.trials} trials: old set {seen['old']}, new set {seen['new']}, "
              f"mixtures {a.trials - seen['old'] - seen['new']}; failures {failures}")
        return 1 if failures else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
