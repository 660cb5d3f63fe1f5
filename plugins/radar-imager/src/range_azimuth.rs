//! Single-snapshot range-azimuth processing (seed 000 section II): range FFT, azimuth FFT over
//! the virtual uniform linear array zero-padded (8 -> 64 bins), intensity `F = |X|^2`, and the
//! peak refined on the bicubic interpolation of `F` (eqs 6-7), mapped to Cartesian (eq 8).
//!
//! The azimuth row of the virtual array must be uniform along y (midpoint spacing `d`). A monostatic element at
//! `y` sees a target at azimuth `theta` (positive towards +y) with phase `-2 k y sin(theta)`, so
//! azimuth bin `q` (signed, of `Q`) is `sin(theta) = -q lambda / (2 d Q)`.

use crate::bicubic::refine_peak;
use crate::frame_angle::Rows;
use crate::params::window;
use crate::range::{RangeCompressor, RangeOptions};
use crate::window::Window;
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::{ArrayGeometry, ChirpConfig, FrameCapture, SarCapture};
use fusemap_core::{CoreError, Result};
use nalgebra::Point3;
use num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Channels of one snapshot ordered along a uniform linear array: `[element][sample]`.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSnapshot {
    /// Element spacing (monostatic midpoints), metres.
    pub spacing: f64,
    /// Phase centre of the array (mean of the row's midpoints, at the scan position), x and y.
    pub centre: [f64; 2],
    pub elements: Vec<Vec<Complex32>>,
    /// Complex (IQ) samples, whose whole range spectrum carries ranges; a real capture's is
    /// mirrored about its middle.
    pub complex: bool,
}

/// The snapshot at scan position `position`: see [`linear_snapshot_of`].
pub fn linear_snapshot(capture: &SarCapture, position: usize) -> Result<LinearSnapshot> {
    capture.validate()?;
    let pos = position.min(capture.aperture.positions.len() - 1);
    linear_snapshot_of(
        &capture.array,
        &capture.chirp,
        capture.aperture.positions[pos],
        !capture.cube.is_real(),
        |t, r| capture.cube.scan_samples(pos, t, r),
    )
}

/// The azimuth row of `array` (its row of most uniformly spaced elements along y; other
/// rows, such as the IWR6843ISK's raised TX2 pairs, are left out) with the radar at `origin`:
/// channels sorted by y, coincident ones averaged; `samples(tx, rx)` gives a pair's fast-time
/// samples. Fails when no row forms a uniform line along y or a pair has no samples.
pub fn linear_snapshot_of<'a>(
    array: &ArrayGeometry,
    chirp: &ChirpConfig,
    origin: Point3<f64>,
    complex: bool,
    samples: impl Fn(usize, usize) -> Option<&'a [Complex32]>,
) -> Result<LinearSnapshot> {
    AzimuthRow::of(array, chirp)?.snapshot(origin, complex, samples)
}

/// The azimuth row of an array, found once for every snapshot taken with it.
struct AzimuthRow {
    rows: Rows,
    virt: Vec<Point3<f64>>,
    rx: usize,
    samples: usize,
}

impl AzimuthRow {
    fn of(array: &ArrayGeometry, chirp: &ChirpConfig) -> Result<Self> {
        Ok(AzimuthRow {
            rows: Rows::of(array, chirp.centre_wavelength_m())?,
            virt: array.virtual_channels(),
            rx: array.rx.len(),
            samples: chirp.samples,
        })
    }

    /// See [`linear_snapshot_of`].
    fn snapshot<'a>(
        &self,
        origin: Point3<f64>,
        complex: bool,
        samples: impl Fn(usize, usize) -> Option<&'a [Complex32]>,
    ) -> Result<LinearSnapshot> {
        let mut elements = Vec::with_capacity(self.rows.azimuth.len());
        let mut centre = [0.0, 0.0];
        let mut used = 0.0;
        for members in &self.rows.azimuth {
            let mut e = vec![Complex32::new(0.0, 0.0); self.samples];
            for &c in members {
                let (t, r) = (c / self.rx, c % self.rx);
                let s = samples(t, r).ok_or_else(|| {
                    CoreError::invalid(
                        "radar cube",
                        format!("no samples for TX {t}, RX {r} in this snapshot"),
                    )
                })?;
                e.iter_mut().zip(s).for_each(|(o, v)| *o += v);
                centre = [centre[0] + self.virt[c].x, centre[1] + self.virt[c].y];
                used += 1.0;
            }
            if members.len() > 1 {
                e.iter_mut().for_each(|v| *v /= members.len() as f32);
            }
            elements.push(e);
        }
        Ok(LinearSnapshot {
            spacing: self.rows.spacing,
            centre: [origin.x + centre[0] / used, origin.y + centre[1] / used],
            elements,
            complex,
        })
    }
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
    /// Elements of the array the map was formed from.
    pub elements: usize,
    /// Formed from complex (IQ) samples: the rows span the whole range axis.
    pub complex: bool,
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
    /// The peak at fractional row `r` and column `c`.
    pub fn peak_at(&self, r: f64, c: f64) -> Peak {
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

/// Range profiles of every element: `[element][bin]`, the whole range FFT of a complex
/// snapshot, its positive half for a real one.
pub fn range_profiles(snapshot: &LinearSnapshot, rc: &RangeCompressor) -> Vec<Vec<Complex32>> {
    let keep = if snapshot.complex {
        rc.bins()
    } else {
        rc.bins() / 2
    };
    snapshot
        .elements
        .iter()
        .map(|e| {
            let mut p = vec![Complex32::new(0.0, 0.0); rc.bins()];
            rc.compress(e, &mut p);
            p.truncate(keep);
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

/// The 2D FFT map of scan position `position` with `angle_bins` azimuth bins (seed 000: 64).
pub fn range_azimuth_map(
    capture: &SarCapture,
    position: usize,
    angle_bins: usize,
    window: Window,
) -> Result<RangeAngleMap> {
    let snap = linear_snapshot(capture, position)?;
    let rc = compressor(&capture.chirp, window)?;
    let fft = angle_fft(angle_bins, snap.elements.len());
    Ok(snapshot_map(
        &snap,
        &rc,
        fft.as_ref(),
        capture.chirp.centre_wavelength_m(),
    ))
}

/// The map of frame `frame` of a frame capture: see [`FrameMaps::map`].
pub fn frame_range_azimuth_map(
    capture: &FrameCapture,
    frame: usize,
    angle_bins: usize,
    window: Window,
) -> Result<RangeAngleMap> {
    FrameMaps::new(capture, angle_bins, window)?.map(frame)
}

/// Range-azimuth maps of a frame capture's frames, set up once: the capture checked, its
/// azimuth row found, the range compressor and the azimuth FFT planned.
pub struct FrameMaps<'a> {
    capture: &'a FrameCapture,
    row: AzimuthRow,
    rc: RangeCompressor,
    fft: Arc<dyn Fft<f32>>,
    complex: bool,
}

impl<'a> FrameMaps<'a> {
    /// Checks `capture` and prepares maps of `angle_bins` azimuth bins under `window`.
    pub fn new(capture: &'a FrameCapture, angle_bins: usize, window: Window) -> Result<Self> {
        capture.validate()?;
        let row = AzimuthRow::of(&capture.array, &capture.chirp)?;
        let fft = angle_fft(angle_bins, row.rows.azimuth.len());
        Ok(FrameMaps {
            capture,
            rc: compressor(&capture.chirp, window)?,
            fft,
            complex: !capture.cube.is_real(),
            row,
        })
    }

    /// The intensity of each chirp loop's map averaged over frame `frame`'s loops
    /// (non-coherent integration: a static scene's map, with the noise's spread down by the
    /// square root of the loop count). Targets moving fast enough to turn the phase between
    /// TX slots are smeared in angle, as TDM-MIMO without Doppler compensation smears them.
    pub fn map(&self, frame: usize) -> Result<RangeAngleMap> {
        let shape = self.capture.cube.layout().shape();
        if frame >= shape[0] {
            return Err(CoreError::invalid(
                "frame capture",
                format!("frame {frame} asked of {} frames", shape[0]),
            ));
        }
        let loops = shape[1];
        let lambda = self.capture.chirp.centre_wavelength_m();
        let mut sum: Option<RangeAngleMap> = None;
        for l in 0..loops {
            let snap = self.row.snapshot(Point3::origin(), self.complex, |t, r| {
                self.capture.cube.frame_samples(frame, l, t, r)
            })?;
            let map = snapshot_map(&snap, &self.rc, self.fft.as_ref(), lambda);
            match &mut sum {
                None => sum = Some(map),
                Some(s) => s
                    .values
                    .iter_mut()
                    .zip(&map.values)
                    .for_each(|(a, b)| *a += b),
            }
        }
        let mut map = sum.ok_or_else(|| CoreError::invalid("frame capture", "no chirp loops"))?;
        map.values.iter_mut().for_each(|v| *v /= loops as f32);
        Ok(map)
    }
}

/// The azimuth FFT: `angle_bins` zero-padded up to a power of two at least the element count.
fn angle_fft(angle_bins: usize, elements: usize) -> Arc<dyn Fft<f32>> {
    FftPlanner::new().plan_fft_forward(angle_bins.max(elements).next_power_of_two())
}

/// The range compressor of the range-azimuth maps: one FFT of the chirp's length, DC removed.
fn compressor(chirp: &ChirpConfig, window: Window) -> Result<RangeCompressor> {
    RangeCompressor::new(
        chirp,
        RangeOptions {
            window,
            upsample: 1,
            remove_dc: true,
        },
    )
}

/// Range FFT of every element, then the zero-padded azimuth FFT `fft` ([`angle_fft`]) of
/// every range bin; intensity `|X|^2`.
fn snapshot_map(
    snap: &LinearSnapshot,
    rc: &RangeCompressor,
    fft: &dyn Fft<f32>,
    lambda: f64,
) -> RangeAngleMap {
    let q = fft.len();
    let profiles = range_profiles(snap, rc);
    let rows = profiles[0].len();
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
    RangeAngleMap {
        centre: snap.centre,
        range_per_bin: rc.path_per_bin() / 2.0,
        sines: angle_sines(q, snap.spacing, lambda),
        rows,
        values,
        elements: snap.elements.len(),
        complex: snap.complex,
    }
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
