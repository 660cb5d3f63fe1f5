#!/usr/bin/env python3
"""Seeded mutation campaign against the `fusemap` command line (issue 28).

For each parser a small valid seed file is made (by hand in the format's published layout, or
by `fusemap convert` from one), then mutated CASES times (default 300) with a seeded RNG: bit
flips, inserted, deleted and duplicated runs, truncation, troublesome tokens (nan, 1e400, -0,
4294967295, ...), 32-bit count fields overwritten with troublesome values, noise. Each mutant
goes through the command a user would run on such a file. A case fails when:

- the command panics (exit 101 or "panicked at" on stderr);
- it runs over 30 s (a hang);
- it needs more than 2 GB (the address space is limited to 2 GB: an abort or "memory
  allocation failed");
- it exits 0 on a corrupted file with a result that differs from the seed's, for formats that
  record their sizes (binary PLY and PCD, glb, MCAP, npy, the DCA1000 .bin against its
  description): "corrupted" means the mutations only moved bytes (insert, delete, duplicate,
  truncate) and changed the file's length, behind any free-text header;
- it refuses the file with an error that does not name it.

It also counts the refusals whose message gives a position (byte offset, line, column, record
or entry index) and reports, per parser, the share.

Usage: python3 bench/fuzz_cli.py [--bin target/release/fusemap] [--cases 300] [--seed 28]
       [--only ply,pcd] [--keep failures/] [--show N]
"""

import argparse
import hashlib
import json
import random
import re
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fusemap_bin import DEFAULT, executable

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "datasets"
TIMEOUT_S = 30
MEMORY_BYTES = 2 << 30

TOKENS = [b"nan", b"-nan", b"inf", b"-inf", b"1e308", b"1e400", b"-0", b"0", b"1e-320",
          b"-1", b"4294967295", b"18446744073709551616", b"999999999999", b"", b"\0",
          "\u00e9".encode(), b"0x10", b"1,5"]
WORDS = [0, 1, 3, 16, 0xFFFF, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF]
POSITION = re.compile(r"byte|line|column|offset|row|record|entry|point \d|pose \d|shape \d|"
                      r"frame \d|chunk|accessor|bufferView|message|index", re.I)


def mutate(rng: random.Random, data: bytes) -> tuple[bytes, bool]:
    """One to three mutations; returns the mutant and whether they only moved bytes."""
    d = bytearray(data)
    moved_only = True
    for _ in range(rng.randint(1, 3)):
        n = len(d)
        at = rng.randint(0, n)
        kind = rng.choice(["flip", "insert", "delete", "truncate", "token", "word", "dup", "noise"])
        if kind in ("flip", "token", "word", "noise"):
            moved_only = False
        if kind == "flip" and n:
            d[at % n] ^= 1 << rng.randrange(8)
        elif kind == "insert":
            d[at:at] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 12)))
        elif kind == "delete":
            del d[at:at + rng.randint(1, 64)]
        elif kind == "truncate":
            del d[at:]
        elif kind == "token":
            s = e = min(at, n)
            word = re.compile(rb"[0-9A-Za-z.+\-_]")
            while s > 0 and word.match(d[s - 1:s]):
                s -= 1
            while e < n and word.match(d[e:e + 1]):
                e += 1
            d[s:e] = rng.choice(TOKENS)
        elif kind == "word" and n >= 4:
            p = min(at, n - 4)
            d[p:p + 4] = struct.pack("<I", rng.choice(WORDS))
        elif kind == "dup" and n:
            p = at % n
            d[p:p] = d[p:p + rng.randint(1, 64)]
        elif kind == "noise":
            d = bytearray(rng.randrange(256) for _ in range(rng.randint(0, 256)))
    return bytes(d), moved_only


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))


class Campaign:
    def __init__(self, bin_: Path, work: Path):
        self.bin = bin_
        self.work = work

    def fusemap(self, args, cwd=None):
        t0 = time.monotonic()
        try:
            p = subprocess.run([str(self.bin), "-q", *args], capture_output=True, cwd=cwd,
                               timeout=TIMEOUT_S, preexec_fn=limit_memory)
            return p.returncode, p.stderr.decode("utf-8", "replace"), time.monotonic() - t0
        except subprocess.TimeoutExpired:
            return None, "", time.monotonic() - t0


def digest(path: Path) -> str | None:
    if not path.exists():
        return None
    if path.is_dir():
        h = hashlib.sha256()
        for p in sorted(path.rglob("*")):
            if p.is_file() and p.name not in ("metrics.json",) and not p.name.startswith("."):
                h.update(p.name.encode())
                h.update(p.read_bytes())
        return h.hexdigest()
    return hashlib.sha256(path.read_bytes()).hexdigest()


# ---------------------------------------------------------------------------- seeds


def ascii_ply(n=48) -> bytes:
    lines = ["ply", "format ascii 1.0", f"element vertex {n}", "property float x",
             "property float y", "property float z", "property uchar red",
             "property uchar green", "property uchar blue", "property ushort material",
             "property float intensity", "end_header"]
    for i in range(n):
        lines.append(f"{0.1 * i:.3f} {0.05 * (i % 7):.3f} {0.02 * (i % 5):.3f} "
                     f"{(i * 5) % 256} {(i * 11) % 256} {(i * 17) % 256} {1 + i % 3} {0.5 + i % 4}")
    return ("\n".join(lines) + "\n").encode()


def npy(shape) -> bytes:
    n = 1
    for s in shape:
        n *= s
    header = "{'descr': '<c8', 'fortran_order': False, 'shape': (%s), }" % (
        ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else ""))
    pad = 64 - (10 + len(header) + 1) % 64
    header = header + " " * pad + "\n"
    body = b"".join(struct.pack("<ff", (i % 17) - 8.0, i % 5) for i in range(n))
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode() + body


def description(data: str, shape) -> bytes:
    d = json.loads((DATA / "corridor-odometry/detections/raw_000.json").read_text())
    frames, chirps, tx, rx, samples = shape
    d["layout"]["Frames"] = {"frames": frames, "chirps": chirps, "tx": tx, "rx": rx,
                             "samples": samples}
    d["chirp"]["samples"] = samples
    d["data"] = data
    return json.dumps(d, indent=2).encode()


CUBE = (2, 16, 3, 4, 32)


def dca1000_bin() -> bytes:
    n = 1
    for s in CUBE:
        n *= s
    return b"".join(struct.pack("<h", ((i * 37) % 200) - 100) for i in range(2 * n))


def velodyne(n=64) -> bytes:
    import math
    return b"".join(struct.pack("<4f", 5 * math.cos(0.3 * i), 5 * math.sin(0.3 * i),
                                -1.5 + 0.01 * i, 0.5) for i in range(n))


KITTI_CALIB = b"""P0: 7.070493e+02 0.0 6.040814e+02 0.0 0.0 7.070493e+02 1.805066e+02 0.0 0.0 0.0 1.0 0.0
P1: 7.070493e+02 0.0 6.040814e+02 -3.797842e+02 0.0 7.070493e+02 1.805066e+02 0.0 0.0 0.0 1.0 0.0
P2: 7.070493e+02 0.0 6.040814e+02 4.575831e+01 0.0 7.070493e+02 1.805066e+02 -3.454157e-01 0.0 0.0 1.0 4.981016e-03
P3: 7.070493e+02 0.0 6.040814e+02 -3.341081e+02 0.0 7.070493e+02 1.805066e+02 2.330660e+00 0.0 0.0 1.0 3.201153e-03
R0_rect: 0.9999128 0.01009263 -0.00851193 -0.01012729 0.9999406 -0.00403767 0.00847068 0.00412352 0.9999556
Tr_velo_to_cam: 0.00069247 -0.9999722 -0.00275776 -0.02457729 -0.00216411 0.00275071 -0.9999938 -0.06127237 0.9999974 0.00069842 -0.00216218 -0.3321029
Tr_imu_to_velo: 0.9999976 0.00075548 -0.00203596 -0.8086759 -0.00078545 0.9998898 -0.01484026 0.3195559 0.00202452 0.01484182 0.9998878 -0.7997231
"""


def kitti_poses(n=30) -> bytes:
    import math
    out = []
    for i in range(n):
        a = 0.02 * i
        c, s = math.cos(a), math.sin(a)
        out.append(f"{c:.6f} {-s:.6f} 0 {0.5 * i:.4f} {s:.6f} {c:.6f} 0 {0.01 * i * i:.4f} 0 0 1 0")
    return ("\n".join(out) + "\n").encode()


def tum(n=30) -> bytes:
    import math
    out = ["# timestamp tx ty tz qx qy qz qw"]
    for i in range(n):
        a = 0.01 * i
        out.append(f"{1700000000 + 0.1 * i:.6f} {0.3 * i:.4f} {0.002 * i * i:.4f} 0 0 0 "
                   f"{math.sin(a / 2):.7f} {math.cos(a / 2):.7f}")
    return ("\n".join(out) + "\n").encode()


# ---------------------------------------------------------------------------- parsers


class Parser:
    """A file to mutate, the folder it lives in, and the command that reads it."""

    def __init__(self, name, file, seed, command, output=None, sized=False, header=None,
                 setup=None):
        self.name, self.file, self.seed, self.command = name, file, seed, command
        self.output, self.sized, self.header, self.setup = output, sized, header, setup


def parsers(c: Campaign) -> list[Parser]:
    seeds = c.work / "seeds"
    seeds.mkdir()
    (seeds / "seed.ply").write_bytes(ascii_ply())
    for ext in ("glb", "mcap", "pcd"):
        rc, err, _ = c.fusemap(["convert", str(seeds / "seed.ply"), str(seeds / f"seed.{ext}")])
        assert rc == 0, err
    rc, err, _ = c.fusemap(["convert", str(seeds / "seed.ply"), str(seeds / "binary.ply")])
    assert rc == 0, err
    after = lambda marker: (lambda s: s.index(marker) + len(marker))
    convert = lambda case: ["convert", case.name, "out.ply"]
    corridor = DATA / "corridor-odometry/detections"

    def frames_dir(d: Path):
        for k in (1, 2, 3):
            shutil.copy(corridor / f"frame_{k:04}.csv", d / f"frame_{k:04}.csv")

    def labelme_dataset(d: Path):
        # room-small by symbolic links, but for the LabelMe file under test.
        room = DATA / "room-small"
        for f in room.iterdir():
            if f.name != "multispectral":
                (d / f.name).symlink_to(f)
        (d / "multispectral").mkdir(exist_ok=True)
        for f in (room / "multispectral").iterdir():
            if f.name != "labels_000.json":
                (d / "multispectral" / f.name).symlink_to(f)

    def kitti_folder(d: Path):
        (d / "in").mkdir(exist_ok=True)
        (d / "in/000000.bin").write_bytes(velodyne())
        shutil.copy(sorted((DATA / "room-small/rgb").glob("*.png"))[0], d / "in/000000.png")

    return [
        Parser("pcd", "case.pcd", (seeds / "seed.pcd").read_bytes(), convert, "out.ply",
               sized=True, header=after(b"\nDATA binary\n")),
        Parser("ply", "case.ply", (seeds / "binary.ply").read_bytes(), convert, "out.ply",
               sized=True, header=after(b"\nend_header\n")),
        Parser("glb", "case.glb", (seeds / "seed.glb").read_bytes(), convert, "out.ply",
               sized=True),
        Parser("mcap", "case.mcap", (seeds / "seed.mcap").read_bytes(), convert, "out.ply",
               sized=True),
        Parser("npy", "case.npy", npy(CUBE),
               lambda case: ["radar", "detect", "capture.json", "--out", "det"], "det",
               sized=True,
               setup=lambda d: (d / "capture.json").write_bytes(description("case.npy", CUBE))),
        Parser("dca1000", "case.bin", dca1000_bin(),
               lambda case: ["radar", "detect", "capture.json", "--out", "det"], "det",
               sized=True,
               setup=lambda d: (d / "capture.json").write_bytes(description("case.bin", CUBE))),
        Parser("dca1000-json", "capture.json", description("case.bin", CUBE),
               lambda case: ["radar", "detect", "capture.json", "--out", "det"],
               setup=lambda d: (d / "case.bin").write_bytes(dca1000_bin())),
        Parser("labelme", "multispectral/labels_000.json",
               (DATA / "room-small/multispectral/labels_000.json").read_bytes(),
               lambda case: ["classify", "train", ".", "--out", "model.json", "--params",
                             "trees = 5"], setup=labelme_dataset),
        Parser("tum", "case.tum", tum(),
               lambda case: ["eval", "ate", case.name, "truth.tum"],
               setup=lambda d: (d / "truth.tum").write_bytes(tum())),
        Parser("csv-frames", "frame_0000.csv", (corridor / "frame_0000.csv").read_bytes(),
               lambda case: ["odometry", ".", "--out", "odo"], setup=frames_dir),
        Parser("kitti-velodyne", "case.bin", velodyne(), convert, "out.ply"),
        Parser("kitti-calib", "in/000000.txt", KITTI_CALIB,
               lambda case: ["import", "kitti", "in", "--out", "ds"], setup=kitti_folder),
        Parser("kitti-poses", "case.txt", kitti_poses(),
               lambda case: ["eval", "rpe", case.name, "truth.txt"],
               setup=lambda d: (d / "truth.txt").write_bytes(kitti_poses())),
        Parser("toml", "case.toml", subprocess.run([str(c.bin), "run", "--print-config"],
                                                   capture_output=True, check=True).stdout,
               lambda case: ["run", str(DATA / "room-small"), "--config", case.name,
                             "--print-config"]),
    ]


def run_case(c: Campaign, p: Parser, data: bytes, k: int):
    d = c.work / f"{p.name}-{k}"
    d.mkdir(parents=True)
    case = d / p.file
    case.parent.mkdir(parents=True, exist_ok=True)
    if p.setup:
        p.setup(d)
    case.write_bytes(data)
    rc, err, seconds = c.fusemap(p.command(Path(p.file)), cwd=d)
    out = digest(d / p.output) if p.output and rc == 0 else None
    shutil.rmtree(d, ignore_errors=True)
    return rc, err, seconds, out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default=DEFAULT)
    ap.add_argument("--cases", type=int, default=300)
    ap.add_argument("--seed", type=int, default=28)
    ap.add_argument("--only", default="")
    ap.add_argument("--keep", default="",
                    help="a folder to save each failing case in, as PARSER-CASE-NAME")
    ap.add_argument("--show", type=int, default=0,
                    help="print this many refusals without a position per parser")
    a = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="fusemap-fuzz-cli-"))
    c = Campaign(executable(a.bin), work)
    failures = []
    rows = []
    try:
        all_parsers = parsers(c)
        only = set(filter(None, a.only.split(",")))
        for p in all_parsers:
            if only and p.name not in only:
                continue
            rng = random.Random(f"{a.seed}-{p.name}")
            rc, err, _, seed_out = run_case(c, p, p.seed, -1)
            if rc != 0:
                failures.append(f"{p.name}: the seed itself fails: {err.strip()}")
                continue
            counts = dict(refused=0, accepted=0, positioned=0, panics=0, hangs=0, memory=0,
                          garbage=0, unnamed=0)
            slowest = 0.0
            shown = 0
            header = p.header(p.seed) if p.header else 0
            for k in range(a.cases):
                data, moved_only = mutate(rng, p.seed)
                corrupt = (p.sized and moved_only and len(data) != len(p.seed)
                           and data.startswith(p.seed[:header]))
                rc, err, seconds, out = run_case(c, p, data, k)
                slowest = max(slowest, seconds)
                problem = None
                if rc is None:
                    counts["hangs"] += 1
                    problem = f"ran over {TIMEOUT_S} s"
                elif rc == 101 or "panicked at" in err:
                    counts["panics"] += 1
                    problem = "panicked: " + err.strip()[-300:]
                elif rc < 0 or rc == 134 or "memory allocation" in err:
                    counts["memory"] += 1
                    problem = f"aborted (exit {rc}): {err.strip()[-200:]}"
                elif rc == 0:
                    counts["accepted"] += 1
                    if corrupt and out != seed_out:
                        counts["garbage"] += 1
                        problem = "exit 0 on a corrupted file, with a result unlike the seed's"
                else:
                    counts["refused"] += 1
                    if Path(p.file).name not in err:
                        counts["unnamed"] += 1
                        problem = "the error does not name the file: " + err.strip()[-300:]
                    if POSITION.search(err):
                        counts["positioned"] += 1
                    elif shown < a.show:
                        shown += 1
                        print(f"  {p.name} (no position): {err.strip()[-240:]}")
                if problem:
                    failures.append(f"{p.name} case {k}: {problem}")
                    if a.keep:
                        Path(a.keep).mkdir(parents=True, exist_ok=True)
                        (Path(a.keep) / f"{p.name}-{k}-{Path(p.file).name}").write_bytes(data)
            rows.append((p.name, counts, slowest))
            share = counts["positioned"] / max(counts["refused"], 1)
            print(f"{p.name:15} refused {counts['refused']:3}  accepted {counts['accepted']:3}  "
                  f"panics {counts['panics']}  hangs {counts['hangs']}  over 2 GB "
                  f"{counts['memory']}  garbage {counts['garbage']}  unnamed "
                  f"{counts['unnamed']}  with a position {100 * share:.0f} %  "
                  f"slowest {slowest:.2f} s", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for f in failures[:40]:
        print("FAIL", f)
    print(f"{sum(r[1]['refused'] + r[1]['accepted'] for r in rows)} cases, "
          f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
