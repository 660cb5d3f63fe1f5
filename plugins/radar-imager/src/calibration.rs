//! Per-channel calibration from a corner reflector at a known position, in the manner of TI's
//! cascade calibration and Yanik's MIMO-SAR toolbox.
//!
//! For every TX-RX pair the range profile of the calibration capture is searched near the
//! reflector's expected bin; the peak's fractional position gives the pair's range offset
//! `delta = (R_measured - R_expected) / 2`, and its value at the expected bin, with the matched
//! phase removed, the spreading `R_tx R_rx` undone and the offset's own phase
//! `2 pi (f0 + S t_c) 2 delta / c` split off, the pair's complex gain. Gains are normalised to the first pair
//! (phase) and the mean magnitude (amplitude): only relative errors matter to an image. Applying
//! the calibration to a later capture removes the extra delay in fast time,
//! `s(t) exp(-j 2 pi (f0 + S t) 2 delta / c)`, and divides by the gain.

use crate::range::{RangeCompressor, RangeOptions, delay_removal};
use fusemap_core::radar::SarCapture;
use fusemap_core::{CoreError, Result};
use nalgebra::Point3;
use num_complex::{Complex32, Complex64};
use serde::{Deserialize, Serialize};

/// One TX-RX pair's correction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ChannelCorrection {
    pub tx: usize,
    pub rx: usize,
    /// Relative amplitude gain (1 = average channel) and phase, degrees.
    pub gain: f64,
    pub phase_deg: f64,
    /// One-way range offset, metres.
    pub range_offset_m: f64,
}

/// A saved calibration (JSON).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelCalibration {
    /// Where the reflector was, in the radar frame of the calibration capture's first position.
    pub reflector: Point3<f64>,
    pub channels: Vec<ChannelCorrection>,
}

impl ChannelCalibration {
    /// Estimates the calibration from a capture of a reflector at `reflector`.
    pub fn estimate(capture: &SarCapture, reflector: &Point3<f64>) -> Result<Self> {
        capture.validate()?;
        if !reflector.coords.iter().all(|v| v.is_finite()) {
            return Err(CoreError::invalid("reflector", "position is not finite"));
        }
        let opts = RangeOptions {
            upsample: 32,
            ..Default::default()
        };
        let rc = RangeCompressor::new(&capture.chirp, opts)?;
        let a = &capture.array;
        let mut profile = vec![Complex32::new(0.0, 0.0); rc.bins()];
        let mut channels = Vec::new();
        let mut sums = Vec::new();
        for (t, tx) in a.tx.iter().enumerate() {
            for (r, rx) in a.rx.iter().enumerate() {
                let (mut gain, mut offset) = (Complex64::new(0.0, 0.0), 0.0);
                // Search +-4 range resolutions around the expected bin.
                let reach = (4.0 * capture.chirp.range_resolution_m() / rc.path_per_bin()) as usize;
                for (k, pos) in capture.aperture.positions.iter().enumerate() {
                    let (rt, rr) = (
                        (reflector - (pos + tx.coords)).norm(),
                        (reflector - (pos + rx.coords)).norm(),
                    );
                    let expected = (rt + rr) / rc.path_per_bin();
                    let lo = (expected as usize).saturating_sub(reach);
                    let hi = (expected as usize + reach).min(rc.bins() / 2);
                    if lo >= hi {
                        return Err(CoreError::invalid(
                            "reflector",
                            format!(
                                "{:.3} m is beyond the capture's unambiguous range",
                                (rt + rr) / 2.0
                            ),
                        ));
                    }
                    let Some(s) = capture.cube.scan_samples(k, t, r) else {
                        continue;
                    };
                    rc.compress(s, &mut profile);
                    let (m, _) = profile[lo..hi]
                        .iter()
                        .enumerate()
                        .max_by(|x, y| x.1.norm().total_cmp(&y.1.norm()))
                        .unwrap_or((0, &Complex32::new(0.0, 0.0)));
                    let m = lo + m;
                    // Parabolic refinement of the magnitude peak.
                    let mag = |i: usize| profile.get(i).map_or(0.0, |v| v.norm() as f64);
                    let (l, c, rr2) = (mag(m.saturating_sub(1)), mag(m), mag(m + 1));
                    let den = l - 2.0 * c + rr2;
                    let frac = if den.abs() > 1e-12 {
                        0.5 * (l - rr2) / den
                    } else {
                        0.0
                    };
                    let path = (m as f64 + frac) * rc.path_per_bin();
                    // The phase is read at the expected bin (inside the flat-phase main lobe);
                    // the range offset's own phase is split off below.
                    let v = crate::range::sample_at(&profile, expected as f32);
                    let ph = -std::f64::consts::TAU * rc.phase_turns(rt + rr).rem_euclid(1.0);
                    gain += Complex64::new(v.re as f64, v.im as f64)
                        * Complex64::from_polar(rt * rr, ph);
                    offset += (path - (rt + rr)) / 2.0;
                }
                let n = capture.aperture.positions.len() as f64;
                // Remove the phase the range offset itself causes at the band centre, which
                // `apply` restores through its delay correction.
                let centre = crate::range::matched_phase_turns(&capture.chirp, 2.0 * offset / n);
                sums.push(gain / n * Complex64::from_polar(1.0, -std::f64::consts::TAU * centre));
                channels.push(ChannelCorrection {
                    tx: t,
                    rx: r,
                    gain: 0.0,
                    phase_deg: 0.0,
                    range_offset_m: offset / n,
                });
            }
        }
        let mean = sums.iter().map(|g| g.norm()).sum::<f64>() / sums.len() as f64;
        let reference = sums[0].arg();
        if !(mean > 0.0 && mean.is_finite()) {
            return Err(CoreError::invalid(
                "calibration capture",
                "no echo found at the reflector",
            ));
        }
        for (c, g) in channels.iter_mut().zip(&sums) {
            c.gain = g.norm() / mean;
            let d = g.arg() - reference;
            c.phase_deg = (d + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                .to_degrees()
                - 180.0;
        }
        Ok(ChannelCalibration {
            reflector: *reflector,
            channels,
        })
    }

    /// Applies the corrections to a capture with the same TX and RX count.
    pub fn apply(&self, capture: &SarCapture) -> Result<SarCapture> {
        capture.validate()?;
        let (nt, nr) = (capture.array.tx.len(), capture.array.rx.len());
        if self.channels.len() != nt * nr {
            return Err(CoreError::invalid(
                "calibration",
                format!(
                    "{} channels, but the capture has {nt} x {nr}",
                    self.channels.len()
                ),
            ));
        }
        let chirp = capture.chirp;
        // One correction per channel: the delay removal divided by the gain.
        let corrections: Vec<Vec<Complex32>> = self
            .channels
            .iter()
            .map(|c| {
                let g = Complex64::from_polar(c.gain.max(1e-12), c.phase_deg.to_radians()).inv();
                delay_removal(&chirp, 2.0 * c.range_offset_m)
                    .map(|w| {
                        let w = g * w;
                        Complex32::new(w.re as f32, w.im as f32)
                    })
                    .collect()
            })
            .collect();
        let mut data = capture.cube.data().to_vec();
        for (idx, block) in data.chunks_exact_mut(chirp.samples).enumerate() {
            for (v, w) in block.iter_mut().zip(&corrections[idx % (nt * nr)]) {
                *v *= w;
            }
        }
        Ok(SarCapture {
            cube: fusemap_core::radar::RadarCube::new(capture.cube.layout(), data)?,
            ..capture.clone()
        })
    }
}
