//! Time-domain back projection (delay and sum), FUSEN's imager (seed 002 section 4.1).
//!
//! Every voxel `p` sums, over all scan positions and TX-RX pairs, the range profile at the exact
//! bistatic path `R = |p - TX| + |RX - p|`, linearly interpolated in the zero-padded profile, with
//! the matched phase `exp(-j 2 pi (f0 tau + S tau t_c - S tau^2 / 2))` removed and, optionally,
//! the spreading loss undone by the weight `|p - TX| |RX - p|`:
//! `I(p) = sum_c w_c(p) X_c(R_c(p) / dR) exp(-j phi(R_c(p)))`.
//! Works for any aperture, irregular ones included. Voxel columns along x run in parallel
//! (rayon); for each channel, a first pass computes paths, bins and phases for the whole column
//! in a form the compiler vectorises, a second gathers and accumulates.

use crate::fastmath::sincos_turns;
use crate::range::{RangeCompressor, RangeOptions, sample_at};
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_core::{CoreError, Result};
use num_complex::Complex32;
use rayon::prelude::*;

/// The `backprojection` imager.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BackProjection {
    pub range: RangeOptions,
    /// Multiply each contribution by `R_tx R_rx` (undo the `1 / (R_tx R_rx)` spreading).
    pub compensate_spreading: bool,
}

impl Default for BackProjection {
    fn default() -> Self {
        BackProjection {
            range: RangeOptions::default(),
            compensate_spreading: true,
        }
    }
}

impl BackProjection {
    /// Parameters: the [`RangeOptions`] keys and `compensate_spreading` (bool).
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let mut b = BackProjection {
            range: RangeOptions::from_params(t)?,
            ..Default::default()
        };
        if let Some(v) = t.get("compensate_spreading") {
            b.compensate_spreading = v.as_bool().ok_or_else(|| {
                CoreError::invalid("compensate_spreading", "must be true or false")
            })?;
        }
        Ok(b)
    }
}

/// One TX-RX pair at one scan position: antenna positions and its range profile.
struct Channel {
    tx: [f32; 3],
    rx: [f32; 3],
    profile: Vec<Complex32>,
}

fn channels(capture: &SarCapture, rc: &RangeCompressor) -> Vec<Channel> {
    let a = &capture.array;
    let mut out = Vec::with_capacity(capture.aperture.positions.len() * a.tx.len() * a.rx.len());
    for (k, pos) in capture.aperture.positions.iter().enumerate() {
        for (t, tx) in a.tx.iter().enumerate() {
            for (r, rx) in a.rx.iter().enumerate() {
                let mut profile = vec![Complex32::new(0.0, 0.0); rc.bins()];
                if let Some(s) = capture.cube.scan_samples(k, t, r) {
                    rc.compress(s, &mut profile);
                }
                let f = |p: nalgebra::Point3<f64>| [p.x as f32, p.y as f32, p.z as f32];
                out.push(Channel {
                    tx: f(pos + tx.coords),
                    rx: f(pos + rx.coords),
                    profile,
                });
            }
        }
    }
    out
}

impl RadarImager for BackProjection {
    fn image(&self, capture: &SarCapture, grid: &VoxelGrid) -> Result<RadarVolume> {
        capture.validate()?;
        let count = grid
            .voxel_count()
            .filter(|&n| n > 0)
            .ok_or_else(|| CoreError::invalid("voxel grid", "empty or overflowing"))?;
        let rc = RangeCompressor::new(&capture.chirp, self.range)?;
        let chans = channels(capture, &rc);
        let [nx, _, _] = grid.dims;
        let bins_per_metre = (1.0 / rc.path_per_bin()) as f32;
        let chirp = capture.chirp;
        let tc =
            chirp.adc_start_time_s + (chirp.samples as f64 - 1.0) / (2.0 * chirp.sample_rate_hz);
        let c = fusemap_core::radar::SPEED_OF_LIGHT;
        // phase(path) = pa path - pb path^2 turns; in f32 a 5 m path rounds to about 1e-4 turns
        // (0.04 degrees).
        let pa = ((chirp.start_frequency_hz + chirp.slope_hz_per_s * tc) / c) as f32;
        let pb = (0.5 * chirp.slope_hz_per_s / (c * c)) as f32;
        let xs: Vec<f32> = (0..nx)
            .map(|i| (grid.origin.x + i as f64 * grid.voxel) as f32)
            .collect();
        let mut data = vec![Complex32::new(0.0, 0.0); count];
        let compensate = self.compensate_spreading;
        data.par_chunks_mut(nx).enumerate().for_each_init(
            || (vec![0f32; nx], vec![0f32; nx], vec![0f32; nx]),
            |(bin, wr, wi), (col, out)| {
                let j = col % grid.dims[1];
                let k = col / grid.dims[1];
                let y = (grid.origin.y + j as f64 * grid.voxel) as f32;
                let z = (grid.origin.z + k as f64 * grid.voxel) as f32;
                for ch in &chans {
                    let (ty, tz) = ((y - ch.tx[1]).powi(2), (z - ch.tx[2]).powi(2));
                    let (ry, rz) = ((y - ch.rx[1]).powi(2), (z - ch.rx[2]).powi(2));
                    // Zipped slices (no bounds checks) and a branch-free body: this pass
                    // vectorises; the gather below cannot.
                    let spread = f32::from(u8::from(compensate));
                    for (((x, b), r), i) in xs
                        .iter()
                        .zip(bin.iter_mut())
                        .zip(wr.iter_mut())
                        .zip(wi.iter_mut())
                    {
                        let dxt = x - ch.tx[0];
                        let dxr = x - ch.rx[0];
                        let rt = (dxt * dxt + ty + tz).sqrt();
                        let rr = (dxr * dxr + ry + rz).sqrt();
                        let path = rt + rr;
                        *b = path * bins_per_metre;
                        let (s, cs) = sincos_turns(-(pa * path - pb * path * path));
                        let w = 1.0 + spread * (rt * rr - 1.0);
                        *r = cs * w;
                        *i = s * w;
                    }
                    for (((o, b), r), i) in
                        out.iter_mut().zip(bin.iter()).zip(wr.iter()).zip(wi.iter())
                    {
                        *o += sample_at(&ch.profile, *b) * Complex32::new(*r, *i);
                    }
                }
            },
        );
        RadarVolume::new(*grid, data)
    }
}
