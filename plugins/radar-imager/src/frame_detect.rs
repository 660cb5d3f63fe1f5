//! Detections of one radar frame, the point cloud an odometry front end consumes: range-Doppler
//! cube ([`crate::range_doppler`]), CFAR on the power summed over channels ([`crate::cfar`]),
//! then azimuth and elevation of each detected cell ([`crate::frame_angle`]) by FFT or CS-AMP.

use crate::cfar::{Threshold, find_peaks};
use crate::cs_amp::AmpSettings;
use crate::frame_angle::{AngleEstimator, AngleMethod};
use crate::params::{number, window};
use crate::range::RangeOptions;
use crate::range_doppler::{RangeDoppler, range_doppler};
use crate::window::Window;
use fusemap_core::radar::{Detection, FrameCapture, RadarScan};
use fusemap_core::{CoreError, Result};

/// The frame detector's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameDetector {
    pub range: RangeOptions,
    pub doppler_window: Window,
    pub threshold: Threshold,
    /// `Fft` or `Amp`; `Amp`'s settings default to [`AmpSettings::for_channels`] of the
    /// azimuth row.
    pub angle: AngleChoice,
    /// Cells nearer than this are skipped (the TX-RX leakage and the radome), and on a
    /// complex capture's full range axis as near its top (the same leakage below DC).
    pub min_range_m: f64,
    /// Cells beyond this are skipped (`None`: the chirp's unambiguous range).
    pub max_range_m: Option<f64>,
    /// Directions kept per cell, and how far below the cell's strongest they may be, dB.
    pub angle_peaks: usize,
    pub angle_within_db: f64,
    /// Strongest detections kept per frame.
    pub max_detections: usize,
}

/// The angle method as configured, before the array is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleChoice {
    Fft { bins: usize },
    Amp { grid: usize, kappa: Option<f32> },
}

impl Default for FrameDetector {
    fn default() -> Self {
        FrameDetector {
            range: RangeOptions {
                window: Window::Hann,
                upsample: 1,
                remove_dc: true,
            },
            doppler_window: Window::Hann,
            threshold: Threshold::CellAveraging {
                guard: 2,
                train: 3,
                pfa: 1e-4,
            },
            angle: AngleChoice::Fft { bins: 64 },
            min_range_m: 0.3,
            max_range_m: None,
            angle_peaks: 2,
            angle_within_db: 10.0,
            max_detections: 512,
        }
    }
}

impl FrameDetector {
    /// Reads the settings from a TOML table: `window`, `doppler_window`, `pfa`, `guard`,
    /// `train`, `angle` (`fft` or `cs-amp`), `angle_bins` (FFT, default 64), `grid` (AMP,
    /// default twice the azimuth elements rounded up to a power of two), `kappa`,
    /// `min_range_m`, `max_range_m`, `angle_peaks`, `angle_within_db`, `max_detections`.
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let mut d = FrameDetector::default();
        d.range.window = window(t, "window")?.unwrap_or(d.range.window);
        d.doppler_window = window(t, "doppler_window")?.unwrap_or(d.doppler_window);
        let count = |key: &str, lo: usize, hi: usize| -> Result<Option<usize>> {
            number(t, key)
                .transpose()?
                .map(|v| {
                    (v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64)
                        .then_some(v as usize)
                        .ok_or_else(|| {
                            CoreError::invalid(key, format!("must be an integer in {lo}..={hi}"))
                        })
                })
                .transpose()
        };
        if let Threshold::CellAveraging { guard, train, pfa } = &mut d.threshold {
            *guard = count("guard", 0, 16)?.unwrap_or(*guard);
            *train = count("train", 1, 32)?.unwrap_or(*train);
            if let Some(p) = number(t, "pfa").transpose()? {
                if !(p > 0.0 && p < 1.0) {
                    return Err(CoreError::invalid("pfa", "must be in (0, 1)"));
                }
                *pfa = p;
            }
        }
        let method = t.get("angle").map(|v| v.as_str().unwrap_or("?"));
        d.angle = match method {
            None | Some("fft") => AngleChoice::Fft {
                bins: count("angle_bins", 2, 4096)?.unwrap_or(64),
            },
            Some("cs-amp") => AngleChoice::Amp {
                grid: count("grid", 2, 4096)?.unwrap_or(0),
                kappa: match number(t, "kappa").transpose()? {
                    Some(k) if k <= 0.0 => {
                        return Err(CoreError::invalid("kappa", "must be > 0"));
                    }
                    k => k.map(|k| k as f32),
                },
            },
            Some(other) => {
                return Err(CoreError::invalid(
                    "angle",
                    format!("{other:?}: use \"fft\" or \"cs-amp\""),
                ));
            }
        };
        if let Some(v) = number(t, "min_range_m").transpose()? {
            d.min_range_m = v.max(0.0);
        }
        if let Some(v) = number(t, "max_range_m").transpose()? {
            d.max_range_m = Some(v);
        }
        d.angle_peaks = count("angle_peaks", 1, 16)?.unwrap_or(d.angle_peaks);
        if let Some(v) = number(t, "angle_within_db").transpose()? {
            d.angle_within_db = v.abs();
        }
        d.max_detections = count("max_detections", 1, 1 << 20)?.unwrap_or(d.max_detections);
        Ok(d)
    }

    /// The angle estimator for `capture`'s array.
    pub fn angle_estimator(&self, capture: &FrameCapture) -> Result<AngleEstimator> {
        let lambda = capture.chirp.centre_wavelength_m();
        let method = match self.angle {
            AngleChoice::Fft { bins } => AngleMethod::Fft { bins },
            AngleChoice::Amp { grid, kappa } => {
                let n = AngleEstimator::azimuth_elements(&capture.array, lambda)?;
                let defaults = AmpSettings::for_channels(n);
                AngleMethod::Amp {
                    grid: if grid == 0 {
                        (2 * n).next_power_of_two()
                    } else {
                        grid
                    },
                    settings: AmpSettings {
                        kappa: kappa.unwrap_or(defaults.kappa),
                        ..defaults
                    },
                }
            }
        };
        AngleEstimator::new(&capture.array, lambda, method)
    }

    /// The range-Doppler cube of frame `frame` with this detector's windows and range limits.
    pub fn range_doppler(&self, capture: &FrameCapture, frame: usize) -> Result<RangeDoppler> {
        let max = self
            .max_range_m
            .unwrap_or_else(|| capture.chirp.max_range_m());
        range_doppler(capture, frame, self.range, self.doppler_window, max)
    }

    /// The detections of frame `frame`, strongest first, stamped
    /// [`FrameCapture::frame_stamp_ns`].
    pub fn detect(&self, capture: &FrameCapture, frame: usize) -> Result<RadarScan> {
        let rd = self.range_doppler(capture, frame)?;
        let angles = self.angle_estimator(capture)?;
        self.detect_in(&rd, &angles, capture, frame)
    }

    /// [`Self::detect`] on a range-Doppler cube already formed, with its estimator.
    pub fn detect_in(
        &self,
        rd: &RangeDoppler,
        angles: &AngleEstimator,
        capture: &FrameCapture,
        frame: usize,
    ) -> Result<RadarScan> {
        let power = rd.power();
        let peaks = find_peaks(&power, [rd.doppler_bins, rd.range_bins, 1], self.threshold)?;
        let mut detections = Vec::new();
        for p in peaks {
            let range = p.index[1] * rd.range_per_bin;
            // The leakage near zero beat frequency also shows just below the sampling rate,
            // at the top of a complex capture's range axis (f and f - fs are one frequency):
            // the same guard applies there.
            let top = rd.range_bins as f64 * rd.range_per_bin;
            if range < self.min_range_m || (rd.complex && range > top - self.min_range_m) {
                continue;
            }
            let cell = rd.cell(
                (p.index[1].round() as usize).min(rd.range_bins - 1),
                (p.index[0].round() as usize).min(rd.doppler_bins - 1),
            );
            for d in angles.directions(cell, self.angle_peaks, self.angle_within_db)? {
                detections.push(Detection {
                    range,
                    azimuth: d.azimuth,
                    elevation: d.elevation,
                    radial_velocity: rd.velocity(p.index[0]),
                    intensity: d.power,
                });
            }
            if detections.len() >= self.max_detections {
                detections.truncate(self.max_detections);
                break;
            }
        }
        Ok(RadarScan {
            stamp_ns: capture.frame_stamp_ns(frame),
            frame_id: "radar".into(),
            detections,
        })
    }
}
