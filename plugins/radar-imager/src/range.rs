//! Fast-time processing: DC removal, window, zero-padded range FFT (planned once), and the
//! matched phase of the FMCW beat signal.
//!
//! A scatterer at round-trip delay `tau` gives the beat `a exp(j 2 pi (f0 tau + S tau t - S tau^2
//! / 2))` at ADC times `t = t0 + n / fs` (seed 001 ch. 2.1). With time counted from the centre of
//! the ADC window, `t_c = t0 + (N - 1) / (2 fs)`, the zero-padded FFT of length `M = U N` has its
//! peak at bin `m = U S tau N / fs` with phase `2 pi (f0 tau + S tau t_c - S tau^2 / 2)` and a
//! real, smooth main lobe, so profiles can be interpolated between bins.

use crate::params::{flag, window};
use crate::window::Window;
use fusemap_core::radar::{ChirpConfig, SPEED_OF_LIGHT};
use fusemap_core::{CoreError, Result};
use num_complex::{Complex32, Complex64};
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Fast-time options shared by the imagers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeOptions {
    pub window: Window,
    /// Zero-padding factor of the range FFT (1 = none).
    pub upsample: usize,
    /// Subtract each chirp's mean (the DC and slow leakage) before the FFT.
    pub remove_dc: bool,
}

impl Default for RangeOptions {
    fn default() -> Self {
        RangeOptions {
            window: Window::Hann,
            upsample: 8,
            remove_dc: true,
        }
    }
}

impl RangeOptions {
    /// Reads `window`, `upsample` and `remove_dc` from a plug-in's TOML table.
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let mut o = RangeOptions::default();
        o.window = window(t, "window")?.unwrap_or(o.window);
        if let Some(v) = t.get("upsample") {
            o.upsample = v
                .as_integer()
                .filter(|u| (1..=64).contains(u))
                .ok_or_else(|| CoreError::invalid("upsample", "must be an integer in 1..=64"))?
                as usize;
        }
        o.remove_dc = flag(t, "remove_dc")?.unwrap_or(o.remove_dc);
        Ok(o)
    }
}

/// Turns chirps into range profiles; holds the FFT plan and window.
pub struct RangeCompressor {
    pub chirp: ChirpConfig,
    pub options: RangeOptions,
    window: Vec<f32>,
    fft: Arc<dyn Fft<f32>>,
    /// Per-bin phase ramp that moves the time origin to the centre of the ADC window.
    centring: Vec<Complex32>,
}

impl RangeCompressor {
    pub fn new(chirp: &ChirpConfig, options: RangeOptions) -> Result<Self> {
        chirp.validate()?;
        let n = chirp.samples;
        let m = n * options.upsample.max(1);
        let fft = FftPlanner::new().plan_fft_forward(m);
        let half = (n as f64 - 1.0) / 2.0;
        let centring = (0..m)
            .map(|k| {
                let k = if k > m / 2 {
                    k as f64 - m as f64
                } else {
                    k as f64
                };
                let ph = std::f64::consts::TAU * k * half / m as f64;
                Complex32::new(ph.cos() as f32, ph.sin() as f32)
            })
            .collect();
        Ok(RangeCompressor {
            chirp: *chirp,
            options,
            window: options.window.coefficients(n),
            fft,
            centring,
        })
    }

    /// Bins per profile, `M = U N`.
    pub fn bins(&self) -> usize {
        self.centring.len()
    }

    /// Round-trip path length per bin, `c fs / (S M)` metres.
    pub fn path_per_bin(&self) -> f64 {
        SPEED_OF_LIGHT * self.chirp.sample_rate_hz
            / (self.chirp.slope_hz_per_s * self.bins() as f64)
    }

    /// Fills `out` (length [`Self::bins`]) with the centred range profile of `samples`.
    pub fn compress(&self, samples: &[Complex32], out: &mut [Complex32]) {
        let n = samples.len().min(self.window.len());
        let mean = if self.options.remove_dc && n > 0 {
            samples[..n].iter().sum::<Complex32>() / n as f32
        } else {
            Complex32::new(0.0, 0.0)
        };
        out.fill(Complex32::new(0.0, 0.0));
        for ((o, s), w) in out.iter_mut().zip(&samples[..n]).zip(&self.window) {
            *o = (s - mean) * *w;
        }
        self.fft.process(out);
        for (o, c) in out.iter_mut().zip(&self.centring) {
            *o *= c;
        }
    }

    /// Peak of the profile for a target at round-trip `path` metres, in turns: the phase a
    /// matched filter removes, `f0 tau + S tau t_c - S tau^2 / 2` with `tau = path / c`.
    pub fn phase_turns(&self, path: f64) -> f64 {
        matched_phase_turns(&self.chirp, path)
    }
}

/// Instantaneous transmit frequency at (fractional) ADC sample `n`, `f0 + S (t0 + n / fs)`.
pub fn sample_frequency_hz(chirp: &ChirpConfig, n: f64) -> f64 {
    chirp.start_frequency_hz
        + chirp.slope_hz_per_s * (chirp.adc_start_time_s + n / chirp.sample_rate_hz)
}

/// Phasors `exp(-j 2 pi f_n path / c)` that remove an extra round-trip `path` (metres) from each
/// fast-time sample of a beat signal (to first order: the small `S tau^2` term is left).
pub fn delay_removal(chirp: &ChirpConfig, path: f64) -> impl Iterator<Item = Complex64> + '_ {
    (0..chirp.samples).map(move |n| {
        let turns = (sample_frequency_hz(chirp, n as f64) * path / SPEED_OF_LIGHT).rem_euclid(1.0);
        Complex64::from_polar(1.0, -std::f64::consts::TAU * turns)
    })
}

/// `f0 tau + S tau t_c - S tau^2 / 2` for `tau = path / c`, `t_c` the centre of the ADC window.
pub fn matched_phase_turns(chirp: &ChirpConfig, path: f64) -> f64 {
    let tau = path / SPEED_OF_LIGHT;
    let tc = chirp.adc_start_time_s + (chirp.samples as f64 - 1.0) / (2.0 * chirp.sample_rate_hz);
    (chirp.start_frequency_hz + chirp.slope_hz_per_s * tc) * tau
        - 0.5 * chirp.slope_hz_per_s * tau * tau
}

/// Linear interpolation of a profile at fractional bin `b` (zero outside).
#[inline(always)]
pub fn sample_at(profile: &[Complex32], b: f32) -> Complex32 {
    // Inside when 0 <= b < len - 1 (false for NaN). Truncation is then the floor, and a
    // conversion instruction rather than a libm call.
    if !(b >= 0.0 && b < profile.len() as f32 - 1.0) {
        return Complex32::new(0.0, 0.0);
    }
    let i = b as usize;
    match (profile.get(i), profile.get(i + 1)) {
        (Some(&a), Some(&c)) => a + (c - a) * (b - i as f32),
        _ => Complex32::new(0.0, 0.0),
    }
}
