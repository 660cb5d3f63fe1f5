//! Single-snapshot range-azimuth processing (seed 000 section II): range FFT, azimuth FFT over
//! the virtual uniform linear array zero-padded (8 -> 64 bins), intensity `F = |X|^2`, and the
//! peak refined on the bicubic interpolation of `F` (eqs 6-7), mapped to Cartesian (eq 8).
//!
//! The virtual array must be uniform along y (midpoint spacing `d`). A monostatic element at
//! `y` sees a target at azimuth `theta` (positive towards +y) with phase `-2 k y sin(theta)`, so
//! azimuth bin `q` (signed, of `Q`) is `sin(theta) = -q lambda / (2 d Q)`.

use crate::bicubic::refine_peak;
use crate::monostatic::regular_axis;
use crate::params::window;
use crate::range::{RangeCompressor, RangeOptions};
use crate::window::Window;
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_core::{CoreError, Result};
use num_complex::Complex32;
use rustfft::FftPlanner;

/// Channels of one snapshot ordered along a uniform linear array: `[element][sample]`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSnapshot {
    /// Element spacing (monostatic midpoints), metres.
    pub spacing: f64,
    /// Phase centre of the array (mean of the midpoints, at the scan position), x and y.
    pub centre: [f64; 2],
    pub elements: Vec<Vec<Complex32>>,
}

/// The snapshot at scan position `position`: virtual channels sorted by y, coincident ones
/// averaged. Fails when the midpoints are not a uniform line along y.
pub fn linear_snapshot(capture: &SarCapture, position: usize) -> Result<LinearSnapshot> {
    capture.validate()?;
    let a = &capture.array;
    let virt = a.virtual_channels();
    let tol = capture.chirp.centre_wavelength_m() / 20.0;
    let ys: Vec<f64> = virt.iter().map(|v| v.y).collect();
    let (y0, d, n) = regular_axis(&ys, tol)
        .filter(|&(_, _, n)| n > 1)
        .ok_or_else(|| {
            CoreError::invalid(
                "radar array",
                "the virtual channels do not form a uniform line along y",
            )
        })?;
    let z0 = virt[0].z;
    if virt.iter().any(|v| (v.z - z0).abs() > tol) {
        return Err(CoreError::invalid(
            "radar array",
            "the virtual channels are not at one height; use an azimuth-only array",
        ));
    }
    let ns = capture.chirp.samples;
    let n_virt = virt.len() as f64;
    let mut elements = vec![vec![Complex32::new(0.0, 0.0); ns]; n];
    let mut count = vec![0u32; n];
    let pos = position.min(capture.aperture.positions.len() - 1);
    for (t, _) in a.tx.iter().enumerate() {
        for (r, _) in a.rx.iter().enumerate() {
            let e = ((virt[t * a.rx.len() + r].y - y0) / d).round() as usize;
            if let Some(s) = capture.cube.scan_samples(pos, t, r) {
                elements[e].iter_mut().zip(s).for_each(|(o, v)| *o += v);
                count[e] += 1;
            }
        }
    }
    for (e, c) in elements.iter_mut().zip(&count) {
        if *c > 1 {
            e.iter_mut().for_each(|v| *v /= *c as f32);
        }
    }
    let p = capture.aperture.positions[pos];
    let centre = virt.iter().fold([p.x, p.y], |c, v| {
        [c[0] + v.x / n_virt, c[1] + v.y / n_virt]
    });
    Ok(LinearSnapshot {
        spacing: d,
        centre,
        elements,
    })
}

/// A range-angle intensity map: `values[range bin][angle bin]`.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeAngleMap {
    /// The array's phase centre in the radar x-y plane; ranges and angles are taken from it.
    pub centre: [f64; 2],
    /// Range of bin `b` is `b * range_per_bin`.
    pub range_per_bin: f64,
    /// `sin(theta)` of each angle column, increasing.
    pub sines: Vec<f64>,
    pub rows: usize,
    pub values: Vec<f32>,
}

/// A located peak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    pub range: f64,
    pub azimuth: f64,
    /// The array centre plus `(r cos theta, r sin theta)` (eq 8), radar x-y plane.
    pub x: f64,
    pub y: f64,
}

impl RangeAngleMap {
    fn peak_at(&self, r: f64, c: f64) -> Peak {
        let step = self.sines[1] - self.sines[0];
        let s = (self.sines[0] + c * step).clamp(-1.0, 1.0);
        let range = r * self.range_per_bin;
        let az = s.asin();
        Peak {
            range,
            azimuth: az,
            x: self.centre[0] + range * az.cos(),
            y: self.centre[1] + range * az.sin(),
        }
    }

    fn argmax(&self) -> (usize, usize) {
        let cols = self.sines.len();
        let (i, _) = self
            .values
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap_or((0, &0.0));
        (i / cols, i % cols)
    }

    /// The strongest sample, unrefined (the raw FFT peak).
    pub fn raw_peak(&self) -> Peak {
        let (r, c) = self.argmax();
        self.peak_at(r as f64, c as f64)
    }

    /// The strongest point of the bicubic-interpolated map, interpolated in dB: near a peak the
    /// logarithm of a tapered main lobe is close to a parabola, which the cubic follows without
    /// the pull towards samples it has on the linear intensity.
    pub fn bicubic_peak(&self) -> Peak {
        let (r, c) = self.argmax();
        let db: Vec<f32> = self
            .values
            .iter()
            .map(|v| 10.0 * (v + 1e-30).log10())
            .collect();
        let (rf, cf) = refine_peak(&db, self.rows, self.sines.len(), r, c);
        self.peak_at(rf, cf)
    }

    /// Intensity at a point of the x-y plane by bicubic interpolation (0 outside the map).
    pub fn at(&self, x: f64, y: f64) -> f64 {
        let (x, y) = (x - self.centre[0], y - self.centre[1]);
        let r = x.hypot(y);
        if r <= 0.0 {
            return 0.0;
        }
        let s = y / r;
        let step = self.sines[1] - self.sines[0];
        let (fr, fc) = (r / self.range_per_bin, (s - self.sines[0]) / step);
        if fr > (self.rows - 1) as f64 || fc < 0.0 || fc > (self.sines.len() - 1) as f64 {
            return 0.0;
        }
        crate::bicubic::bicubic(&self.values, self.rows, self.sines.len(), fr, fc).max(0.0)
    }

    /// Writes the map onto a voxel grid as magnitudes `sqrt(F)` (elevation is not resolved: every
    /// z slice is the same).
    pub fn to_volume(&self, grid: &VoxelGrid) -> Result<RadarVolume> {
        let [nx, ny, nz] = grid.dims;
        let mut data = Vec::with_capacity(nx * ny * nz);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = grid.centre(i, j, k);
                    data.push(Complex32::new(self.at(p.x, p.y).sqrt() as f32, 0.0));
                }
            }
        }
        RadarVolume::new(*grid, data)
    }
}

/// Range profiles of every element (positive half of the range FFT): `[element][bin]`.
pub fn range_profiles(snapshot: &LinearSnapshot, rc: &RangeCompressor) -> Vec<Vec<Complex32>> {
    snapshot
        .elements
        .iter()
        .map(|e| {
            let mut p = vec![Complex32::new(0.0, 0.0); rc.bins()];
            rc.compress(e, &mut p);
            p.truncate(rc.bins() / 2);
            p
        })
        .collect()
}

/// The `sin(theta)` of each of `q` angle bins, increasing, for element spacing `d`.
pub fn angle_sines(q: usize, d: f64, lambda: f64) -> Vec<f64> {
    // FFT bin f (signed) <-> sin = -f lambda / (2 d Q); listing f from Q/2 - 1 down to -Q/2
    // gives increasing sines.
    (0..q)
        .map(|i| -((q / 2) as f64 - 1.0 - i as f64) * lambda / (2.0 * d * q as f64))
        .collect()
}

/// The 2D FFT map of one snapshot with `angle_bins` azimuth bins (seed 000: 64).
pub fn range_azimuth_map(
    capture: &SarCapture,
    position: usize,
    angle_bins: usize,
    window: Window,
) -> Result<RangeAngleMap> {
    let snap = linear_snapshot(capture, position)?;
    let q = angle_bins.max(snap.elements.len()).next_power_of_two();
    let rc = RangeCompressor::new(
        &capture.chirp,
        RangeOptions {
            window,
            upsample: 1,
            remove_dc: true,
        },
    )?;
    let profiles = range_profiles(&snap, &rc);
    let rows = profiles[0].len();
    let fft = FftPlanner::new().plan_fft_forward(q);
    let mut values = vec![0f32; rows * q];
    let mut line = vec![Complex32::new(0.0, 0.0); q];
    for b in 0..rows {
        line.fill(Complex32::new(0.0, 0.0));
        for (l, p) in line.iter_mut().zip(&profiles) {
            *l = p[b];
        }
        fft.process(&mut line);
        for i in 0..q {
            // Column i holds signed bin f = Q/2 - 1 - i.
            let f = (q / 2) as isize - 1 - i as isize;
            values[b * q + i] = line[f.rem_euclid(q as isize) as usize].norm_sqr();
        }
    }
    Ok(RangeAngleMap {
        centre: snap.centre,
        range_per_bin: rc.path_per_bin() / 2.0,
        sines: angle_sines(q, snap.spacing, capture.chirp.centre_wavelength_m()),
        rows,
        values,
    })
}

/// The `range-azimuth` imager: the map of scan position 0 written onto the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeAzimuth {
    pub angle_bins: usize,
    pub window: Window,
}

impl RangeAzimuth {
    /// Parameters: `angle_bins` (default 64), `window` (default `hann`).
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let angle_bins = match t.get("angle_bins") {
            None => 64,
            Some(v) => v
                .as_integer()
                .filter(|b| (2..=4096).contains(b))
                .ok_or_else(|| CoreError::invalid("angle_bins", "must be an integer in 2..=4096"))?
                as usize,
        };
        let window = window(t, "window")?.unwrap_or(Window::Hann);
        Ok(RangeAzimuth { angle_bins, window })
    }
}

impl RadarImager for RangeAzimuth {
    fn image(&self, capture: &SarCapture, grid: &VoxelGrid) -> Result<RadarVolume> {
        range_azimuth_map(capture, 0, self.angle_bins, self.window)?.to_volume(grid)
    }
}
