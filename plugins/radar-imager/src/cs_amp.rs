//! Compressed-sensing angle super-resolution by approximate message passing (seed 003 eqs 3-5).
//!
//! The `M` virtual channels of a range (and Doppler) bin are `y = A x + n`, with `x` the
//! reflectivity on an `N`-point angle grid (`N` a power of two, at least `M`) and `A` the first
//! `M` rows of the `N`-point inverse DFT scaled to unit-norm columns, applied by FFT:
//! `A x = (N / sqrt M) ifft(x)[..M]`, `A^H v = fft(pad(v)) / sqrt M`. AMP iterates
//! `v_t = y - A x_t + b_t v_{t-1}`, `x_{t+1} = eta(x_t + A^H v_t; tau_t)` with complex soft
//! thresholding `eta(r; tau) = r max(1 - tau / |r|, 0)`, Onsager term `b_t = ||eta_t||_0 / M`
//! (the support of the thresholded estimate, not of the damped iterate below) and
//! the dynamic threshold `tau_t = kappa ||v_t|| / sqrt M`. Because neighbouring atoms of a
//! finely gridded Fourier dictionary are strongly correlated, plain AMP diverges there; the
//! estimate is damped, `x <- d x_new + (1 - d) x`, which keeps its fixed points. A fixed point
//! solves the LASSO of eq 4 with `epsilon = tau (1 - b)` (tests/angle/l1_reference.rs checks this).

use crate::range::{RangeCompressor, RangeOptions};
use crate::range_azimuth::{
    LinearSnapshot, RangeAngleMap, angle_sines, linear_snapshot, range_profiles,
};
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_core::{CoreError, Result};
use num_complex::Complex32;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// AMP settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AmpSettings {
    /// Threshold factor kappa.
    pub kappa: f32,
    /// Damping d in (0, 1].
    pub damping: f32,
    pub max_iterations: usize,
    /// Stop when the relative change of x falls below this.
    pub tolerance: f32,
}

impl AmpSettings {
    /// Defaults for `m` channels: `kappa = min(3, sqrt(m) / 2)`, damping 0.5, at most 100
    /// iterations, stopping at a relative change of 1e-3 (32 iterations on average on the
    /// benchmark's frame of seed 003's size, against 60 at 1e-4). The first threshold is kappa
    /// times the rms channel while a single target's matched peak is `sqrt(m)` times it (less up to 3.9 dB between atoms), so kappa
    /// must stay well under `sqrt(m)` or a lone target is thresholded away: seed 003's 3 suits
    /// its 86 channels, an 8-channel row gets 1.41.
    pub fn for_channels(m: usize) -> Self {
        AmpSettings {
            kappa: ((m as f32).sqrt() / 2.0).min(3.0),
            damping: 0.5,
            max_iterations: 100,
            tolerance: 1e-3,
        }
    }
}

/// AMP's result for one measurement vector.
#[derive(Debug, Clone, PartialEq)]
pub struct AmpSolution {
    pub x: Vec<Complex32>,
    /// Final threshold and Onsager coefficient.
    pub tau: f32,
    pub onsager: f32,
    pub iterations: usize,
}

/// An AMP solver for `M` measurements on an `N`-point grid; FFT plans made once.
pub struct Amp {
    pub settings: AmpSettings,
    m: usize,
    n: usize,
    fwd: Arc<dyn Fft<f32>>,
    inv: Arc<dyn Fft<f32>>,
}

impl Amp {
    pub fn new(m: usize, n: usize, settings: AmpSettings) -> Result<Self> {
        if m == 0 || n < m || !n.is_power_of_two() {
            return Err(CoreError::invalid(
                "cs-amp",
                format!(
                    "grid of {n} points for {m} channels: need a power of two >= the channel count"
                ),
            ));
        }
        let mut p = FftPlanner::new();
        Ok(Amp {
            settings,
            m,
            n,
            fwd: p.plan_fft_forward(n),
            inv: p.plan_fft_inverse(n),
        })
    }

    /// `A x`, computed in `buf` (length N) and returned as its first M entries.
    pub fn forward<'b>(&self, x: &[Complex32], buf: &'b mut [Complex32]) -> &'b [Complex32] {
        buf.copy_from_slice(x);
        self.inv.process(buf);
        let s = 1.0 / (self.m as f32).sqrt();
        buf[..self.m].iter_mut().for_each(|v| *v *= s);
        &buf[..self.m]
    }

    /// `A^H v`.
    pub fn adjoint(&self, v: &[Complex32], buf: &mut [Complex32]) {
        buf.fill(Complex32::new(0.0, 0.0));
        buf[..self.m].copy_from_slice(v);
        self.fwd.process(buf);
        let s = 1.0 / (self.m as f32).sqrt();
        buf.iter_mut().for_each(|b| *b *= s);
    }

    /// Runs AMP on `y` (length M).
    pub fn solve(&self, y: &[Complex32]) -> AmpSolution {
        let (m, n) = (self.m, self.n);
        let st = self.settings;
        let mut x = vec![Complex32::new(0.0, 0.0); n];
        let mut v = vec![Complex32::new(0.0, 0.0); m];
        let mut buf = vec![Complex32::new(0.0, 0.0); n];
        let (mut b, mut tau, mut it) = (0f32, 0f32, 0);
        while it < st.max_iterations {
            it += 1;
            let ax = self.forward(&x, &mut buf);
            for ((vi, yi), ai) in v.iter_mut().zip(y).zip(ax) {
                *vi = yi - ai + *vi * b;
            }
            tau = st.kappa * (v.iter().map(|z| z.norm_sqr()).sum::<f32>() / m as f32).sqrt();
            self.adjoint(&v, &mut buf);
            let (mut change, mut norm, mut nonzero) = (0f32, 0f32, 0usize);
            let tau2 = tau * tau;
            for (xi, ri) in x.iter_mut().zip(&buf) {
                let r = *xi + ri;
                let mag2 = r.norm_sqr();
                let shrunk = if mag2 > tau2 {
                    r * (1.0 - tau / mag2.sqrt())
                } else {
                    Complex32::new(0.0, 0.0)
                };
                // The Onsager term counts the thresholded estimate's support: the damped
                // iterate keeps a halving remnant of every entry the threshold zeroed, and
                // counting those inflates `b` for some 150 iterations.
                nonzero += usize::from(mag2 > tau2);
                let new = shrunk * st.damping + *xi * (1.0 - st.damping);
                change += (new - *xi).norm_sqr();
                norm += new.norm_sqr();
                *xi = new;
            }
            b = nonzero as f32 / m as f32;
            if norm > 0.0 && change <= st.tolerance * st.tolerance * norm {
                break;
            }
        }
        AmpSolution {
            x,
            tau,
            onsager: b,
            iterations: it,
        }
    }
}

/// AMP over the angle of every range bin of one snapshot; `grid` angle points (power of two).
pub fn cs_map(
    snapshot: &LinearSnapshot,
    rc: &RangeCompressor,
    grid: usize,
    settings: AmpSettings,
    lambda: f64,
) -> Result<RangeAngleMap> {
    let profiles = range_profiles(snapshot, rc);
    let rows = profiles[0].len();
    let m = snapshot.elements.len();
    let amp = Amp::new(m, grid, settings)?;
    let mut values = vec![0f32; rows * grid];
    values
        .par_chunks_mut(grid)
        .enumerate()
        .for_each(|(b, row)| {
            let y: Vec<Complex32> = profiles.iter().map(|p| p[b]).collect();
            let sol = amp.solve(&y);
            for (i, r) in row.iter_mut().enumerate() {
                // Same column order as the FFT map: signed bin Q/2 - 1 - i. The dictionary's atom
                // n, `exp(+j 2 pi n e / N)` (A uses the inverse DFT), is what FFT bin n matches.
                let f = (grid / 2) as isize - 1 - i as isize;
                *r = sol.x[f.rem_euclid(grid as isize) as usize].norm_sqr();
            }
        });
    Ok(RangeAngleMap {
        centre: snapshot.centre,
        range_per_bin: rc.path_per_bin() / 2.0,
        sines: angle_sines(grid, snapshot.spacing, lambda),
        rows,
        values,
        elements: m,
        complex: snapshot.complex,
    })
}

/// The `cs-amp` imager: AMP angle maps of scan position 0 written onto the grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsAmpImager {
    /// Threshold factor; `None` = [`AmpSettings::for_channels`]'s.
    pub kappa: Option<f32>,
    pub damping: f32,
    pub max_iterations: usize,
    /// Angle grid points; 0 = the channel count rounded up to a power of two.
    pub grid: usize,
}

impl CsAmpImager {
    /// Parameters: `kappa`, `damping`, `iterations`, `grid`.
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let mut s = AmpSettings::for_channels(1);
        let mut kappa = None;
        let num = |k: &str| {
            t.get(k)
                .map(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
        };
        if let Some(v) = num("kappa") {
            kappa = Some(
                v.filter(|v| *v > 0.0)
                    .ok_or_else(|| CoreError::invalid("kappa", "must be > 0"))?
                    as f32,
            );
        }
        if let Some(v) = num("damping") {
            s.damping = v
                .filter(|v| *v > 0.0 && *v <= 1.0)
                .ok_or_else(|| CoreError::invalid("damping", "must be in (0, 1]"))?
                as f32;
        }
        if let Some(v) = num("iterations") {
            s.max_iterations = v
                .filter(|v| *v >= 1.0)
                .ok_or_else(|| CoreError::invalid("iterations", "must be >= 1"))?
                as usize;
        }
        let grid = match num("grid") {
            None => 0,
            Some(v) => v
                .filter(|v| *v >= 2.0)
                .ok_or_else(|| CoreError::invalid("grid", "must be a power of two"))?
                as usize,
        };
        Ok(CsAmpImager {
            kappa,
            damping: s.damping,
            max_iterations: s.max_iterations,
            grid,
        })
    }
}

impl RadarImager for CsAmpImager {
    fn image(&self, capture: &SarCapture, grid: &VoxelGrid) -> Result<RadarVolume> {
        let snap = linear_snapshot(capture, 0)?;
        let n = if self.grid == 0 {
            snap.elements.len().next_power_of_two()
        } else {
            self.grid
        };
        let rc = RangeCompressor::new(
            &capture.chirp,
            RangeOptions {
                upsample: 1,
                ..Default::default()
            },
        )?;
        let defaults = AmpSettings::for_channels(snap.elements.len());
        let settings = AmpSettings {
            kappa: self.kappa.unwrap_or(defaults.kappa),
            damping: self.damping,
            max_iterations: self.max_iterations,
            ..defaults
        };
        cs_map(&snap, &rc, n, settings, capture.chirp.centre_wavelength_m())?.to_volume(grid)
    }
}
