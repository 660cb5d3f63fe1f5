//! Point-target captures synthesised with the simulator's exact bistatic FMCW model.
#![allow(dead_code, unused_imports)]

use fusemap_core::plugin::{RadarVolume, VoxelGrid};
use fusemap_core::radar::{
    Aperture, ArrayGeometry, ChirpConfig, CubeLayout, RadarCube, SarCapture,
};
use fusemap_sim::radar::signal::{ChannelErrors, Echo, add_noise, add_pair};
use nalgebra::{Point3, Vector3};
use num_complex::Complex32;
use rand::SeedableRng;

pub use fusemap_sim::radar::signal::seed001_chirp;

/// A rail along y: `steps` positions `step` apart.
pub fn rail(steps: usize, step: f64) -> Aperture {
    Aperture {
        positions: (0..steps)
            .map(|k| Point3::new(0.0, k as f64 * step, 0.0))
            .collect(),
    }
}

/// Point targets `(position, amplitude)` seen over the aperture, with channel errors and
/// complex Gaussian noise of standard deviation `noise_sd` per sample.
pub fn capture(
    chirp: &ChirpConfig,
    array: &ArrayGeometry,
    aperture: &Aperture,
    targets: &[(Point3<f64>, f64)],
    errors: &ChannelErrors,
    noise_sd: f64,
    seed: u64,
) -> SarCapture {
    patterned_capture(chirp, array, aperture, targets, errors, noise_sd, seed, 0.0)
}

/// [`capture`] with elements whose one-way amplitude gain is `cos(theta)^q`, `theta` between
/// boresight (+x) and the target: each echo of a pair weighs `cos(theta_tx)^q cos(theta_rx)^q`.
#[allow(clippy::too_many_arguments)]
pub fn patterned_capture(
    chirp: &ChirpConfig,
    array: &ArrayGeometry,
    aperture: &Aperture,
    targets: &[(Point3<f64>, f64)],
    errors: &ChannelErrors,
    noise_sd: f64,
    seed: u64,
    q: f64,
) -> SarCapture {
    let (nt, nr, ns) = (array.tx.len(), array.rx.len(), chirp.samples);
    let mut data = vec![Complex32::new(0.0, 0.0); aperture.positions.len() * nt * nr * ns];
    let gain = |from: &Point3<f64>, to: &Point3<f64>| {
        let d = to - from;
        (d.x / d.norm()).max(0.0).powf(q)
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    for (k, p) in aperture.positions.iter().enumerate() {
        for t in 0..nt {
            for r in 0..nr {
                let ch = t * nr + r;
                let start = ((k * nt + t) * nr + r) * ns;
                let out = &mut data[start..start + ns];
                let (tx, rx) = (p + array.tx[t].coords, p + array.rx[r].coords);
                let echoes: Vec<Echo> = targets
                    .iter()
                    .map(|&(position, strength)| Echo {
                        position,
                        strength: strength * gain(&tx, &position) * gain(&rx, &position),
                        phase: 0.0,
                    })
                    .collect();
                add_pair(
                    chirp,
                    &tx,
                    &rx,
                    &echoes,
                    errors.gain[ch],
                    errors.phase[ch],
                    errors.range[ch],
                    0.0,
                    out,
                );
                if noise_sd > 0.0 {
                    add_noise(out, noise_sd, &mut rng);
                }
            }
        }
    }
    let layout = CubeLayout::Scan {
        positions: aperture.positions.len(),
        tx: nt,
        rx: nr,
        samples: ns,
    };
    SarCapture {
        chirp: *chirp,
        array: array.clone(),
        aperture: aperture.clone(),
        cube: RadarCube::new(layout, data).unwrap(),
    }
}

/// A grid of `half` voxels either side of `centre` along each axis (one slice where 0).
pub fn grid_around(centre: Point3<f64>, voxel: f64, half: [usize; 3]) -> VoxelGrid {
    VoxelGrid {
        origin: centre - Vector3::new(half[0] as f64, half[1] as f64, half[2] as f64) * voxel,
        voxel,
        dims: [2 * half[0] + 1, 2 * half[1] + 1, 2 * half[2] + 1],
    }
}

/// Index `(i, j, k)` of the largest magnitude.
pub fn peak(v: &RadarVolume) -> [usize; 3] {
    let [nx, ny, _] = v.grid.dims;
    let (n, _) = v
        .data()
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .unwrap();
    [n % nx, (n / nx) % ny, n / (nx * ny)]
}

/// Magnitudes along axis `a` through voxel `at`.
pub fn cut(v: &RadarVolume, at: [usize; 3], a: usize) -> Vec<f64> {
    let [nx, ny, _] = v.grid.dims;
    (0..v.grid.dims[a])
        .map(|t| {
            let mut i = at;
            i[a] = t;
            v.data()[(i[2] * ny + i[1]) * nx + i[0]].norm() as f64
        })
        .collect()
}

/// Width of the main lobe at half power (-3 dB), in samples, by linear interpolation.
pub fn half_power_width(cut: &[f64]) -> f64 {
    let (m, &peak) = cut
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let level = peak / std::f64::consts::SQRT_2;
    let cross = |dir: isize| {
        let mut i = m as isize;
        loop {
            let j = i + dir;
            if j < 0 || j as usize >= cut.len() {
                return f64::NAN;
            }
            if cut[j as usize] < level {
                let (a, b) = (cut[i as usize], cut[j as usize]);
                return i as f64 + dir as f64 * (a - level) / (a - b);
            }
            i = j;
        }
    };
    cross(1) - cross(-1)
}

/// Peak and integrated sidelobe ratios (dB) of a cut: highest sidelobe over the peak, and the
/// energy outside the main lobe (between the first nulls) over the energy inside.
pub fn sidelobe_ratios(cut: &[f64]) -> (f64, f64) {
    let (m, &peak) = cut
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let mut lo = m;
    while lo > 0 && cut[lo - 1] < cut[lo] {
        lo -= 1;
    }
    let mut hi = m;
    while hi + 1 < cut.len() && cut[hi + 1] < cut[hi] {
        hi += 1;
    }
    let side = cut[..lo].iter().chain(&cut[hi + 1..]);
    let pslr = side.clone().fold(0.0f64, |a, &b| a.max(b)) / peak;
    let e_main: f64 = cut[lo..=hi].iter().map(|v| v * v).sum();
    let e_side: f64 = side.map(|v| v * v).sum();
    (20.0 * pslr.log10(), 10.0 * (e_side / e_main).log10())
}

/// Sub-voxel peak position by a parabola through the log magnitudes along each axis.
pub fn refined_peak(v: &RadarVolume) -> Point3<f64> {
    let at = peak(v);
    let mut p = v.grid.centre(at[0], at[1], at[2]);
    for a in 0..3 {
        let c = cut(v, at, a);
        let i = at[a];
        if i == 0 || i + 1 >= c.len() {
            continue;
        }
        let (l, m, r) = (c[i - 1].ln(), c[i].ln(), c[i + 1].ln());
        let d = 0.5 * (l - r) / (l - 2.0 * m + r);
        p[a] += d * v.grid.voxel;
    }
    p
}

pub fn no_errors(array: &ArrayGeometry) -> ChannelErrors {
    ChannelErrors::none(array.tx.len() * array.rx.len())
}

pub fn normalised_correlation(a: &RadarVolume, b: &RadarVolume) -> f64 {
    let (ma, mb) = (a.magnitudes(), b.magnitudes());
    let dot: f64 = ma
        .iter()
        .zip(&mb)
        .map(|(x, y)| (*x as f64) * (*y as f64))
        .sum();
    let na: f64 = ma.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    let nb: f64 = mb.iter().map(|x| (*x as f64).powi(2)).sum::<f64>().sqrt();
    dot / (na * nb)
}

/// One frame of `loops` TDM-MIMO chirp loops of moving point targets `(position, velocity,
/// amplitude)`: chirp `(l, t)` starts `(l N_tx + t)(idle + ramp end)` after the first and sees
/// each target where it is then (the simulator's raw-frame model).
pub fn frame_capture(
    chirp: &ChirpConfig,
    array: &ArrayGeometry,
    loops: usize,
    targets: &[(Point3<f64>, Vector3<f64>, f64)],
    noise_sd: f64,
    seed: u64,
) -> fusemap_core::radar::FrameCapture {
    let (nt, nr, ns) = (array.tx.len(), array.rx.len(), chirp.samples);
    let period = chirp.idle_time_s + chirp.ramp_end_time_s;
    let mut data = vec![Complex32::new(0.0, 0.0); loops * nt * nr * ns];
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    for l in 0..loops {
        for t in 0..nt {
            let time = (l * nt + t) as f64 * period;
            let echoes: Vec<Echo> = targets
                .iter()
                .map(|&(p, v, strength)| Echo {
                    position: p + v * time,
                    strength,
                    phase: 0.0,
                })
                .collect();
            for r in 0..nr {
                let start = ((l * nt + t) * nr + r) * ns;
                let out = &mut data[start..start + ns];
                add_pair(
                    chirp,
                    &array.tx[t],
                    &array.rx[r],
                    &echoes,
                    1.0,
                    0.0,
                    0.0,
                    0.0,
                    out,
                );
                if noise_sd > 0.0 {
                    add_noise(out, noise_sd, &mut rng);
                }
            }
        }
    }
    let layout = CubeLayout::Frames {
        frames: 1,
        chirps: loops,
        tx: nt,
        rx: nr,
        samples: ns,
    };
    fusemap_core::radar::FrameCapture {
        chirp: *chirp,
        array: array.clone(),
        cube: RadarCube::new(layout, data).unwrap(),
        stamp_ns: 0,
        frame_period_s: None,
    }
}
