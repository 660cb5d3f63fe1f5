//! Range-Doppler processing of one frame of TDM-MIMO chirp loops.
//!
//! Each chirp is range-compressed ([`RangeCompressor`]); then, per range bin and virtual
//! channel, the `L` loops are windowed and Fourier transformed (the Doppler FFT), centred so
//! that row `k` holds the signed bin `q = k - L/2`. A target moving away at `v` advances the
//! beat phase by `2 v T / lambda` turns per loop of period `T`, so bin `q` is the radial velocity
//! `v = q lambda / (2 L T)`, unambiguous within `+- lambda / (4 T)`.
//!
//! Time-division MIMO fires TX `t` a fraction `t / N_tx` of the loop after TX 0, so a moving
//! target adds `q t / (L N_tx)` turns to that TX's channels. The correction
//! `exp(-j 2 pi q t / (L N_tx))` removes it bin by bin, which keeps the virtual array coherent
//! for the angle estimate (the usual TDM-MIMO Doppler compensation).

use crate::range::{RangeCompressor, RangeOptions};
use crate::window::Window;
use fusemap_core::radar::FrameCapture;
use fusemap_core::{CoreError, Result};
use num_complex::Complex32;
use rustfft::FftPlanner;

/// The complex range-Doppler cube of one frame, range bin outermost, then Doppler row, then
/// virtual channel (TX-major, as [`fusemap_core::radar::ArrayGeometry::virtual_channels`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RangeDoppler {
    pub range_bins: usize,
    /// The bins run to the top of a complex capture's sampled band, where they meet the
    /// frequencies just below zero.
    pub complex: bool,
    pub doppler_bins: usize,
    pub channels: usize,
    /// Range of range bin `b` is `b * range_per_bin` metres.
    pub range_per_bin: f64,
    /// Radial velocity of Doppler row `k` is `(k - doppler_bins / 2) * velocity_per_bin` m/s.
    pub velocity_per_bin: f64,
    pub data: Vec<Complex32>,
}

impl RangeDoppler {
    /// The virtual channels of one cell.
    pub fn cell(&self, range_bin: usize, doppler_row: usize) -> &[Complex32] {
        let at = (range_bin * self.doppler_bins + doppler_row) * self.channels;
        &self.data[at..at + self.channels]
    }

    /// Non-coherent power summed over the channels, `[range bin][doppler row]`.
    pub fn power(&self) -> Vec<f32> {
        self.data
            .chunks_exact(self.channels)
            .map(|c| c.iter().map(|v| v.norm_sqr()).sum())
            .collect()
    }

    /// Radial velocity of a (fractional) Doppler row.
    pub fn velocity(&self, row: f64) -> f64 {
        (row - (self.doppler_bins / 2) as f64) * self.velocity_per_bin
    }
}

/// Range and Doppler FFTs of frame `frame` of `capture`, the TDM phase corrected; range bins
/// beyond `max_range_m` are dropped. A complex (IQ) capture's beat frequencies span the whole
/// sampled band, `[0, fs)`, so its whole range axis (to `fs c / 2S`) is kept; a real-sampled
/// one's spectrum is mirrored about its middle, so only the first half is.
pub fn range_doppler(
    capture: &FrameCapture,
    frame: usize,
    range: RangeOptions,
    doppler_window: Window,
    max_range_m: f64,
) -> Result<RangeDoppler> {
    capture.validate()?;
    let shape = capture.cube.layout().shape();
    let (frames, loops) = (shape[0], shape[1]);
    if frame >= frames {
        return Err(CoreError::invalid(
            "frame capture",
            format!("frame {frame} asked for but the cube holds {frames}"),
        ));
    }
    let (ntx, nrx) = (capture.array.tx.len(), capture.array.rx.len());
    let channels = ntx * nrx;
    let rc = RangeCompressor::new(&capture.chirp, range)?;
    let range_per_bin = rc.path_per_bin() / 2.0;
    let complex = !capture.cube.is_real();
    let band = if complex { rc.bins() } else { rc.bins() / 2 };
    let keep = ((max_range_m / range_per_bin).floor() as usize + 1).min(band);
    // profiles[(loop * channels + channel) * keep + bin]
    let mut profile = vec![Complex32::new(0.0, 0.0); rc.bins()];
    let mut profiles = vec![Complex32::new(0.0, 0.0); loops * channels * keep];
    for l in 0..loops {
        for t in 0..ntx {
            for r in 0..nrx {
                let samples = capture
                    .cube
                    .frame_samples(frame, l, t, r)
                    .ok_or_else(|| CoreError::invalid("frame capture", "cube index"))?;
                rc.compress(samples, &mut profile);
                let at = (l * channels + t * nrx + r) * keep;
                profiles[at..at + keep].copy_from_slice(&profile[..keep]);
            }
        }
    }
    let fft = FftPlanner::new().plan_fft_forward(loops);
    let w = doppler_window.coefficients(loops);
    let mut data = vec![Complex32::new(0.0, 0.0); keep * loops * channels];
    let mut line = vec![Complex32::new(0.0, 0.0); loops];
    let half = loops / 2;
    for b in 0..keep {
        for ch in 0..channels {
            for (l, v) in line.iter_mut().enumerate() {
                *v = profiles[(l * channels + ch) * keep + b] * w[l];
            }
            fft.process(&mut line);
            let t = (ch / nrx) as f64;
            for row in 0..loops {
                let q = row as f64 - half as f64;
                let (s, c) = (-std::f64::consts::TAU * q * t / (loops * ntx) as f64).sin_cos();
                data[(b * loops + row) * channels + ch] =
                    line[(row + loops - half) % loops] * Complex32::new(c as f32, s as f32);
            }
        }
    }
    let lambda = capture.chirp.centre_wavelength_m();
    Ok(RangeDoppler {
        range_bins: keep,
        complex: complex && keep == band,
        doppler_bins: loops,
        channels,
        range_per_bin,
        velocity_per_bin: lambda / (2.0 * loops as f64 * capture.loop_period_s()),
        data,
    })
}
