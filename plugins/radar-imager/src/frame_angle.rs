//! Azimuth and elevation of a range-Doppler cell from the virtual channels of a MIMO radar
//! that is not scanned (the TI mmWave processing chain's approach).
//!
//! The virtual channels (TX-RX midpoints) are grouped by height. The row with the most
//! elements along a uniform line in y (spacing `d`) is the azimuth array: a target in direction
//! `u = (cos el cos az, cos el sin az, sin el)` gives element `y` the phase `-2 k y u_y`
//! (`k = 2 pi / lambda`), so its angle spectrum, by zero-padded FFT or by AMP
//! ([`crate::cs_amp`]), peaks at `u_y`. Where another row sits `dz` higher with
//! `|dz| <= lambda / 4` (so that the phase `-2 k dz u_z` cannot wrap), both rows are steered to
//! `u_y` and summed, and the phase between the sums gives `u_z = -arg(S_hi S_az^*) / (2 k dz)`.
//! Then `el = asin(u_z)` and `az = asin(u_y / cos el)`.

use crate::cfar::parabola_vertex;
use crate::cs_amp::{Amp, AmpSettings};
use crate::monostatic::regular_axis;
use fusemap_core::radar::ArrayGeometry;
use fusemap_core::{CoreError, Result};
use num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// How the azimuth spectrum is formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleMethod {
    /// Zero-padded FFT with this many bins (a power of two).
    Fft { bins: usize },
    /// AMP on a grid of this many points (a power of two).
    Amp { grid: usize, settings: AmpSettings },
}

/// One direction found in a cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Direction {
    pub azimuth: f64,
    pub elevation: f64,
    /// Spectrum power at the peak (`|sum|^2 / M` for the FFT, `|x|^2` for AMP).
    pub power: f64,
}

struct ElevationRow {
    dz: f64,
    /// `(channel, y relative to the azimuth row's first element)`.
    channels: Vec<(usize, f64)>,
}

/// The azimuth row and the elevation row of an array.
pub(crate) struct Rows {
    /// Spacing of the azimuth row's elements (monostatic midpoints), metres.
    pub(crate) spacing: f64,
    /// The virtual channels (TX-major index) of each azimuth element, by increasing y.
    pub(crate) azimuth: Vec<Vec<usize>>,
    elevation: Option<ElevationRow>,
}

impl Rows {
    /// The row of most distinct uniformly spaced elements along y is the azimuth row; the
    /// fullest row within a quarter wavelength above or below it is the elevation row.
    pub(crate) fn of(array: &ArrayGeometry, lambda: f64) -> Result<Self> {
        let virt = array.virtual_channels();
        let tol = lambda / 20.0;
        let mut rows: Vec<(f64, Vec<usize>)> = Vec::new();
        for (c, v) in virt.iter().enumerate() {
            match rows.iter_mut().find(|(z, _)| (z - v.z).abs() <= tol) {
                Some((_, members)) => members.push(c),
                None => rows.push((v.z, vec![c])),
            }
        }
        let distinct = |members: &[usize]| {
            let ys: Vec<f64> = members.iter().map(|&c| virt[c].y).collect();
            regular_axis(&ys, tol).filter(|&(_, d, n)| n > 1 && d > tol)
        };
        rows.sort_by_key(|(_, m)| std::cmp::Reverse(distinct(m).map_or(0, |(_, _, n)| n)));
        let (z0, members) = rows.first().cloned().unwrap_or_default();
        let (y0, spacing, n) = distinct(&members).ok_or_else(|| {
            CoreError::invalid(
                "radar array",
                "no row of virtual channels forms a uniform line along y",
            )
        })?;
        let mut azimuth = vec![Vec::new(); n];
        for &c in &members {
            azimuth[((virt[c].y - y0) / spacing).round() as usize].push(c);
        }
        let elevation = rows[1..]
            .iter()
            .filter(|(z, _)| (z - z0).abs() <= lambda / 4.0 + tol)
            .max_by_key(|(_, m)| m.len())
            .map(|(z, m)| ElevationRow {
                dz: z - z0,
                channels: m.iter().map(|&c| (c, virt[c].y - y0)).collect(),
            });
        Ok(Rows {
            spacing,
            azimuth,
            elevation,
        })
    }
}

/// The angle estimator of one array; FFT or AMP set up once.
pub struct AngleEstimator {
    k: f64,
    spacing: f64,
    /// Channels averaged into each azimuth element.
    azimuth: Vec<Vec<usize>>,
    elevation: Option<ElevationRow>,
    spectrum: Spectrum,
}

enum Spectrum {
    Fft(Arc<dyn Fft<f32>>),
    Amp(Box<Amp>),
}

impl AngleEstimator {
    /// Sets up the rows of `array` for wavelength `lambda`. Fails when no row of two or more
    /// channels lies on a uniform line along y.
    pub fn new(array: &ArrayGeometry, lambda: f64, method: AngleMethod) -> Result<Self> {
        let Rows {
            spacing,
            azimuth,
            elevation,
        } = Rows::of(array, lambda)?;
        let n = azimuth.len();
        let spectrum = match method {
            AngleMethod::Fft { bins } => {
                if bins < n || !bins.is_power_of_two() {
                    return Err(CoreError::invalid(
                        "angle bins",
                        format!("{bins}: need a power of two >= the {n} azimuth elements"),
                    ));
                }
                Spectrum::Fft(FftPlanner::new().plan_fft_forward(bins))
            }
            AngleMethod::Amp { grid, settings } => {
                Spectrum::Amp(Box::new(Amp::new(n, grid, settings)?))
            }
        };
        Ok(AngleEstimator {
            k: std::f64::consts::TAU / lambda,
            spacing,
            azimuth,
            elevation,
            spectrum,
        })
    }

    /// Elements of `array`'s azimuth row (coincident channels count once).
    pub fn azimuth_elements(array: &ArrayGeometry, lambda: f64) -> Result<usize> {
        Ok(Rows::of(array, lambda)?.azimuth.len())
    }

    /// Whether the array measures elevation.
    pub fn has_elevation(&self) -> bool {
        self.elevation.is_some()
    }

    /// The directions in one cell's virtual channels: peaks of the azimuth spectrum within
    /// `within_db` of the strongest, at most `max_peaks`, strongest first. Fails where AMP
    /// diverges (a dictionary too finely gridded for the threshold).
    pub fn directions(
        &self,
        channels: &[Complex32],
        max_peaks: usize,
        within_db: f64,
    ) -> Result<Vec<Direction>> {
        let m = self.azimuth.len();
        let elements: Vec<Complex32> = self
            .azimuth
            .iter()
            .map(|cs| {
                let n = cs.len().max(1) as f32;
                cs.iter().map(|&c| channels[c]).sum::<Complex32>() / n
            })
            .collect();
        // power[n] is the spectrum at spatial bin n (signed n over N): u_y = n / N * lambda / 2d.
        let power: Vec<f64> = match &self.spectrum {
            Spectrum::Fft(fft) => {
                let mut line = vec![Complex32::new(0.0, 0.0); fft.len()];
                line[..m].copy_from_slice(&elements);
                fft.process(&mut line);
                // FFT bin q is the spatial bin -q.
                let n = line.len();
                (0..n)
                    .map(|i| f64::from(line[(n - i) % n].norm_sqr()) / m as f64)
                    .collect()
            }
            Spectrum::Amp(amp) => {
                // Atom n of the inverse-DFT dictionary is the spatial bin -n.
                let x = amp.solve(&elements).x;
                let n = x.len();
                (0..n)
                    .map(|i| f64::from(x[(n - i) % n].norm_sqr()))
                    .collect()
            }
        };
        if power.iter().any(|p| !p.is_finite()) {
            return Err(CoreError::invalid(
                "cs-amp",
                "AMP diverged on a cell; use a coarser grid or a larger kappa",
            ));
        }
        let n = power.len();
        let strongest = power.iter().cloned().fold(0.0, f64::max);
        if strongest <= 0.0 {
            return Ok(Vec::new());
        }
        let floor = strongest * 10f64.powf(-within_db / 10.0);
        let mut peaks: Vec<(f64, f64)> = (0..n)
            .filter(|&i| {
                let (l, r) = (power[(i + n - 1) % n], power[(i + 1) % n]);
                power[i] >= floor && power[i] > 0.0 && power[i] >= l && power[i] > r
            })
            .map(|i| {
                let (l, c, r) = (power[(i + n - 1) % n], power[i], power[(i + 1) % n]);
                let frac = match self.spectrum {
                    // A sparse AMP solution splits an off-grid target between neighbouring
                    // atoms: their amplitude-weighted centroid.
                    Spectrum::Amp(_) => {
                        let (l, c, r) = (l.sqrt(), c.sqrt(), r.sqrt());
                        (r - l) / (l + c + r)
                    }
                    Spectrum::Fft(_) => parabola_vertex(l, c, r),
                };
                let signed = if i >= n / 2 {
                    i as f64 - n as f64
                } else {
                    i as f64
                };
                (power[i], signed + frac)
            })
            .collect();
        peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
        peaks.truncate(max_peaks);
        Ok(peaks
            .into_iter()
            .map(|(p, bin)| {
                let uy = (bin / n as f64 * std::f64::consts::PI / (self.k * self.spacing))
                    .clamp(-1.0, 1.0);
                let uz = self.elevation_sine(channels, &elements, uy);
                let el = uz.asin();
                let az = (uy / el.cos().max(1e-9)).clamp(-1.0, 1.0).asin();
                Direction {
                    azimuth: az,
                    elevation: el,
                    power: p,
                }
            })
            .collect())
    }

    /// `u_z` from the phase between the elevation row and the azimuth row, both steered to
    /// `uy` (0 without an elevation row).
    fn elevation_sine(&self, channels: &[Complex32], elements: &[Complex32], uy: f64) -> f64 {
        let Some(row) = &self.elevation else {
            return 0.0;
        };
        let steer = |y: f64| {
            let (s, c) = (2.0 * self.k * y * uy).sin_cos();
            Complex32::new(c as f32, s as f32)
        };
        let s_az: Complex32 = elements
            .iter()
            .enumerate()
            .map(|(e, v)| v * steer(e as f64 * self.spacing))
            .sum();
        let s_hi: Complex32 = row
            .channels
            .iter()
            .map(|&(c, y)| channels[c] * steer(y))
            .sum();
        let phase = f64::from((s_hi * s_az.conj()).arg());
        (-phase / (2.0 * self.k * row.dz)).clamp(-1.0, 1.0)
    }
}
