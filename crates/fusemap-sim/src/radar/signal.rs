//! The FMCW signal model: the dechirped (IF) signal of each TX-RX pair.
//!
//! A chirp `f(t) = f0 + S t` reflected by a scatterer with round-trip delay `tau` mixes down to
//! `s(t) = a exp(j 2 pi (f0 tau + S tau t - S tau^2 / 2))` (seed 001 ch. 2.1): a beat tone at
//! `f_IF = S tau` whose phase carries `f0 tau`. Here `tau = (|TX - p| + |p - RX|) / c` is the exact
//! bistatic path, not the far-field approximation, and `t = t_adc + n / fs` runs over the ADC
//! window. Amplitudes follow the radar equation, `a = A sqrt(sigma) v / (R_tx R_rx)`, with
//! `A = 1000` ADC units for 1 m^2 at 1 m and `v` the visibility factor; thermal noise is complex
//! Gaussian with a per-sample SNR of `snr_db` for that reference target.

use fusemap_core::radar::{ChirpConfig, SPEED_OF_LIGHT};
use nalgebra::Point3;
use num_complex::{Complex32, Complex64};
use rand::Rng;
use rand_distr::Distribution;

/// ADC units of a 1 m^2 target at 1 m.
pub const REFERENCE_AMPLITUDE: f64 = 1000.0;

/// A return to synthesise: where it is, its amplitude before spreading loss, its phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Echo {
    pub position: Point3<f64>,
    /// `A sqrt(sigma) v`, ADC units times metres squared.
    pub strength: f64,
    pub phase: f64,
}

/// Per-channel imperfections that a corner-reflector calibration must remove.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelErrors {
    /// Per TX-RX pair (TX-major): amplitude gain, phase offset (rad), range offset (m).
    pub gain: Vec<f64>,
    pub phase: Vec<f64>,
    pub range: Vec<f64>,
}

impl ChannelErrors {
    /// No errors for `n` channels.
    pub fn none(n: usize) -> Self {
        ChannelErrors {
            gain: vec![1.0; n],
            phase: vec![0.0; n],
            range: vec![0.0; n],
        }
    }

    /// Gaussian errors: gain in dB, phase in degrees, range in metres (standard deviations).
    pub fn random(
        n: usize,
        gain_db: f64,
        phase_deg: f64,
        range_m: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let g = |sd: f64| crate::noise::gaussian(sd);
        let (gd, pd, rd) = (g(gain_db), g(phase_deg), g(range_m));
        ChannelErrors {
            gain: (0..n).map(|_| 10f64.powf(gd.sample(rng) / 20.0)).collect(),
            phase: (0..n).map(|_| pd.sample(rng).to_radians()).collect(),
            range: (0..n).map(|_| rd.sample(rng)).collect(),
        }
    }
}

/// Fast-time samples of one TX-RX pair, added into `out`: every echo's tone by phasor recurrence
/// (one complex multiply per sample), plus an optional TX-RX leakage tone at the direct path.
#[allow(clippy::too_many_arguments)]
pub fn add_pair(
    chirp: &ChirpConfig,
    tx: &Point3<f64>,
    rx: &Point3<f64>,
    echoes: &[Echo],
    gain: f64,
    phase: f64,
    range_offset: f64,
    leakage: f64,
    out: &mut [Complex32],
) {
    let n = out.len().min(chirp.samples);
    // Each tone as its first sample and its per-sample step.
    let tone = |tau: f64, amp: f64, ph: f64| {
        let t0 = chirp.adc_start_time_s;
        // Cycles, reduced before turning into radians to keep f64 precision.
        let cycles = chirp.start_frequency_hz * tau + chirp.slope_hz_per_s * tau * t0
            - 0.5 * chirp.slope_hz_per_s * tau * tau;
        let z = Complex64::from_polar(amp, ph + std::f64::consts::TAU * fraction(cycles));
        let w = Complex64::from_polar(
            1.0,
            std::f64::consts::TAU * chirp.slope_hz_per_s * tau / chirp.sample_rate_hz,
        );
        (z, w)
    };
    let mut tones: Vec<(Complex64, Complex64)> = echoes
        .iter()
        .filter_map(|e| {
            let (r1, r2) = ((e.position - tx).norm(), (rx - e.position).norm());
            if r1 < 1e-6 || r2 < 1e-6 {
                return None;
            }
            let tau = (r1 + r2 + 2.0 * range_offset) / SPEED_OF_LIGHT;
            Some(tone(tau, gain * e.strength / (r1 * r2), phase + e.phase))
        })
        .collect();
    if leakage > 0.0 {
        let tau = ((tx - rx).norm() + 2.0 * range_offset) / SPEED_OF_LIGHT;
        tones.push(tone(tau, leakage, phase));
    }
    let mut acc = vec![Complex64::new(0.0, 0.0); n];
    // Four tones per pass: their recurrences are independent, so they overlap in the CPU where
    // one alone waits on each multiply. Each sample still receives the tones in echo order,
    // so the sums, and the datasets, are the same to the bit as one tone per pass.
    let mut quads = tones.chunks_exact(4);
    for quad in &mut quads {
        let mut z: [Complex64; 4] = std::array::from_fn(|j| quad[j].0);
        let w: [Complex64; 4] = std::array::from_fn(|j| quad[j].1);
        for a in acc.iter_mut() {
            for j in 0..4 {
                *a += z[j];
                z[j] *= w[j];
            }
        }
    }
    for &(mut z, w) in quads.remainder() {
        for a in acc.iter_mut() {
            *a += z;
            z *= w;
        }
    }
    for (o, a) in out.iter_mut().zip(acc) {
        *o += Complex32::new(a.re as f32, a.im as f32);
    }
}

/// `x.rem_euclid(1.0)` without the software `fmod` it calls (an eighth of a simulation's time):
/// `x - trunc(x)` is exact in floating point and, signed as `x` (as `fmod` signs a zero), is
/// `fmod(x, 1)` to the bit.
pub fn fraction(x: f64) -> f64 {
    let r = (x - x.trunc()).copysign(x);
    if r < 0.0 { r + 1.0 } else { r }
}

/// Adds complex Gaussian noise of total standard deviation `sd` to every sample.
pub fn add_noise(out: &mut [Complex32], sd: f64, rng: &mut impl Rng) {
    let n = crate::noise::gaussian(sd / std::f64::consts::SQRT_2);
    for v in out {
        *v += Complex32::new(n.sample(rng) as f32, n.sample(rng) as f32);
    }
}

/// Noise standard deviation for a per-sample SNR (dB) of the reference target.
pub fn noise_sd(snr_db: f64) -> f64 {
    REFERENCE_AMPLITUDE / 10f64.powf(snr_db / 20.0)
}

/// Seed 001's chirp (Table 5.2): 60 GHz start, 69.813 MHz/us, 256 samples at 4.48 Msps
/// (B = 3.99 GHz, c / 2B = 3.76 cm), the rail scans' and the imager tests' reference.
pub fn seed001_chirp() -> ChirpConfig {
    ChirpConfig {
        start_frequency_hz: 60e9,
        slope_hz_per_s: 69.813e12,
        sample_rate_hz: 4.48e6,
        samples: 256,
        idle_time_s: 7e-6,
        ramp_end_time_s: 57.26e-6,
        adc_start_time_s: 1e-7,
    }
}
