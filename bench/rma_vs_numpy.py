"""Side-by-side range-migration benchmark: `fusemap radar image --imager rma` against a
vectorised NumPy implementation of the same algorithm, on the same capture, in one run.

    python3 -m venv bench/.venv && bench/.venv/bin/pip install numpy
    cargo build --release -p fusemap-cli
    bench/.venv/bin/python bench/rma_vs_numpy.py [POSITIONS]

The capture is seed 001's aperture: a rail of POSITIONS (default 325) scan positions 2 mm
apart along y, the IWR6843's two TX and four RX rolled vertical (8 virtual elements along z),
256 samples of seed 001's chirp, three point targets. It is synthesised here with the exact
bistatic FMCW beat model and handed to fusemap as a NumPy cube with its JSON description.

The NumPy imager is the textbook form (seed 001 eq 4.31): TX-RX midpoints as monostatic
elements, conjugation, 2D FFT over the aperture zero-padded to the same periods fusemap uses,
k_z kept over the band that reaches the grid as fusemap keeps it (`grid_band.rs`: the
steepest line from a node to the widened grid, a raised-cosine taper), the Stolt mapping
k_x = sqrt(4k^2 - k_y^2 - k_z^2) over the k_x band those wavenumbers reach by vectorised
linear interpolation along k, evanescent components dropped, inverse 3D FFT (x at the band's
own sampling: fusemap pads x to four samples per voxel, more work than this). fusemap's time is the imaging time it reports
(`image_seconds` in metrics.json: loading and writing excluded); NumPy's covers the same steps.
Both peak positions are printed against the strongest target as a check that both focus.
Prints a Markdown table row.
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

ROOT = Path(__file__).resolve().parent.parent
EXE = ROOT / "target/release/fusemap"
C = 299_792_458.0
CHIRP = dict(start_frequency_hz=60e9, slope_hz_per_s=69.813e12, sample_rate_hz=4.48e6,
             samples=256, idle_time_s=7e-6, ramp_end_time_s=57.26e-6, adc_start_time_s=1e-7)
HALF = C / 62e9 / 4  # half-wavelength spacing of the IWR6843 (as fusemap's simulator uses)
TX = np.array([[0.0, 2 * HALF, 0.0], [0.0, 2 * HALF, 8 * HALF]])
RX = np.array([[0.0, 0.0, k * 2 * HALF] for k in range(4)])
TARGETS = [((0.75, 0.32, 0.0), 1.0), ((0.6, 0.15, 0.02), 0.6), ((0.9, 0.5, -0.02), 0.6)]
# The 3D volume fusemap images: x 0.5-1.0 m, y -0.05-0.70 m, z -4-4 cm, 5 mm voxels.
GRID = "0.5:1.0,-0.05:0.7,-0.04:0.04"
VOXEL = 0.005


def synthesise(positions):
    n = np.arange(CHIRP["samples"])
    t = CHIRP["adc_start_time_s"] + n / CHIRP["sample_rate_hz"]
    ys = np.arange(positions) * 0.002
    cube = np.zeros((positions, 2, 4, CHIRP["samples"]), np.complex128)
    for (p, a) in TARGETS:
        p = np.array(p)
        for ti, tx in enumerate(TX):
            for ri, rx in enumerate(RX):
                at = np.stack([np.zeros_like(ys), ys, np.zeros_like(ys)], 1)
                r1 = np.linalg.norm(p - (at + tx), axis=1)
                r2 = np.linalg.norm(p - (at + rx), axis=1)
                tau = ((r1 + r2) / C)[:, None]
                s = CHIRP["slope_hz_per_s"]
                cycles = CHIRP["start_frequency_hz"] * tau + s * tau * t - 0.5 * s * tau**2
                cube[:, ti, ri, :] += a / (r1 * r2)[:, None] * np.exp(2j * np.pi * (cycles % 1.0))
    return ys, (cube * 1000.0).astype(np.complex64)


def wavenumbers():
    n = np.arange(CHIRP["samples"])
    f = CHIRP["start_frequency_hz"] + CHIRP["slope_hz_per_s"] * (
        CHIRP["adc_start_time_s"] + n / CHIRP["sample_rate_hz"])
    return 2 * np.pi * f / C


def smooth(n):
    m = max(n, 1)
    while True:
        r = m
        for p in (2, 3, 5):
            while r % p == 0:
                r //= p
        if r == 1:
            return m
        m += 1


def grid_band(voxels, nodes, near, k_max, kernels=3.0, taper=1.0):
    """fusemap's AxisBand: (pass, stop) wavenumbers along an aperture axis that reach the grid."""
    visible = 2 * k_max
    base = max(abs(voxels[1] - nodes[0]), abs(nodes[1] - voxels[0]))
    sine = lambda m: (base + m) / np.hypot(base + m, near)
    kernel = lambda m: 2 * np.pi / (taper * visible * sine(m))
    lo, hi = 0.0, max(near, kernels * kernel(near))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid < kernels * kernel(mid) else (lo, mid)
    p = visible * sine(hi)
    return p, min(p * (1 + taper), visible)


def numpy_rma(cube, ys):
    """Textbook planar RMA of the cube; returns (magnitude volume [y][z][x], axes)."""
    k = wavenumbers()
    dk = k[1] - k[0]
    # Monostatic elements: midpoints, sorted by height (8 distinct here).
    mid_z = np.array([(tx[2] + rx[2]) / 2 for tx in TX for rx in RX])
    order = np.argsort(mid_z)
    s = cube.reshape(len(ys), 8, -1)[:, order, :].astype(np.complex64)
    dy, dz = ys[1] - ys[0], np.diff(np.sort(mid_z)).min()
    s = np.conj(s)
    # Periods as fusemap chooses them: aperture + grid + the reach of the sidelobes (the whole
    # arc for the 2 mm rail's grating lobes and the 8-element column's high sidelobes).
    r1 = 1.0 + 0.2
    py = smooth(len(ys) + int(np.ceil((0.75 + 0.65 + r1) / dy)))
    pz = smooth(8 + int(np.ceil((0.08 + 0.0085 + r1) / dz)))
    S = np.fft.fft2(s, (py, pz), axes=(0, 1))  # [ky][kz][k]
    kyv = 2 * np.pi * np.fft.fftfreq(py, dy).astype(np.float32)
    kzv = 2 * np.pi * np.fft.fftfreq(pz, dz).astype(np.float32)
    # k_z over the grid's band, tapered.
    z_nodes = (np.sort(mid_z)[0], np.sort(mid_z)[-1])
    pas, stop = grid_band((-0.04, 0.04), z_nodes, 0.5, k[-1])
    keep = np.abs(kzv) <= stop
    taper = np.where(np.abs(kzv) <= pas, 1.0,
                     0.5 * (1 + np.cos(np.pi * (np.abs(kzv) - pas) / (stop - pas))))
    S = S[:, keep] * taper[keep][None, :, None].astype(np.float32)
    kzv = kzv[keep]
    kx_min = np.sqrt(max(4 * k[0] ** 2 - np.abs(kyv).max() ** 2 - np.abs(kzv).max() ** 2, 0.0))
    kx_max = 2 * k[-1]
    length = 1.25 * (r1 - 0.3)
    dkx = 2 * np.pi / length
    band = int(np.ceil((kx_max - kx_min) / dkx)) + 1
    nx = band
    kx = (kx_min + dkx * np.arange(band)).astype(np.float32)
    out = np.zeros((py, len(kzv), nx), np.complex64)
    x0 = 0.3
    for a in range(0, py, 64):  # rows in chunks, each fully vectorised
        kap2 = kyv[a:a + 64, None, None] ** 2 + kzv[None, :, None] ** 2
        kk = 0.5 * np.sqrt(kx[None, None, :] ** 2 + kap2)
        idx = (kk - k[0]) / dk
        ok = (idx >= 0) & (idx <= len(k) - 1)
        i0 = np.clip(np.floor(idx).astype(np.int64), 0, len(k) - 2)
        w = (idx - i0).astype(np.float32)
        col = S[a:a + 64]
        v0 = np.take_along_axis(col, i0, axis=2)
        v1 = np.take_along_axis(col, i0 + 1, axis=2)
        v = (v0 * (1 - w) + v1 * w) * ok
        out[a:a + 64, :, :band] = v * np.exp(1j * kx * x0).astype(np.complex64)
    img = np.abs(np.fft.ifftn(out))
    xs = x0 + np.arange(nx) * length / nx
    yv = np.arange(py) * dy
    zv = np.sort(mid_z)[0] + np.arange(len(kzv)) * pz * dz / len(kzv)
    return img, (yv, zv, xs)


def run_fusemap(json_path, out):
    subprocess.run([str(EXE), "-q", "radar", "image", str(json_path), "--imager", "rma",
                    "--out", str(out), "--grid", GRID, "--voxel", str(VOXEL)], check=True)
    m = json.loads((out / "metrics.json").read_text())
    return m["image_seconds"], m["peak_position"]


def main():
    positions = int(sys.argv[1]) if len(sys.argv) > 1 else 325
    ys, cube = synthesise(positions)
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        np.save(d / "cube.npy", cube)
        desc = dict(device="iwr6843isk-vertical", chirp=CHIRP,
                    array=dict(tx=TX.tolist(), rx=RX.tolist()),
                    aperture=dict(positions=[[0.0, float(y), 0.0] for y in ys]),
                    layout=dict(Scan=dict(positions=positions, tx=2, rx=4, samples=256)),
                    data="cube.npy", stamp_ns=0)
        (d / "cube.json").write_text(json.dumps(desc))
        runs = [run_fusemap(d / "cube.json", d / f"out{i}") for i in range(3)]
    ours = min(r[0] for r in runs)
    peak = runs[0][1]
    times = []
    for _ in range(2):
        start = time.perf_counter()
        img, (yv, zv, xs) = numpy_rma(cube, ys)
        times.append(time.perf_counter() - start)
    j, kz, i = np.unravel_index(np.argmax(img), img.shape)
    theirs = min(times)
    truth = TARGETS[0][0]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
          f"numpy {np.__version__}")
    print(f"strongest target {truth}; fusemap peak {peak}; numpy peak "
          f"({xs[i]:.3f}, {yv[j]:.3f}, {zv[kz]:.3f})")
    print("| aperture | fusemap rma | NumPy rma | ratio |")
    print("|---|---|---|---|")
    print(f"| {positions} x 8 x 256 | {ours:.2f} s | {theirs:.2f} s | {theirs / ours:.1f}x |")


if __name__ == "__main__":
    main()
