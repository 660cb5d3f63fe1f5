//! Targets of a range-azimuth map (seed 000's detection step on every snapshot or frame):
//! cell-averaging CFAR over the map, each local maximum that passes refined on the bicubic
//! interpolation of the map in dB (eqs 6-7) and placed in the radar's x-y plane (eq 8).
//!
//! The guard cells span the wider of the two main lobes: the azimuth FFT of `N` elements
//! zero-padded to `Q` bins has its first null `Q / N` columns from the peak (no taper across
//! the array), the Hann-windowed range FFT two bins. A target's own lobe then stays out of its
//! noise estimate. Beyond the guard the azimuth sidelobes of a strong target (the untapered
//! 8-element array's lie 12.8 dB and more below its peak) are local maxima far above the
//! noise, so a peak `sidelobe_db` (12 dB) or more below a stronger one within the same range lobe
//! (two bins) is taken for its sidelobe and dropped; a weaker target at that range and
//! another angle is dropped with it, the price of an untapered array. Near zero beat frequency the TX-RX leakage rises, so peaks closer than
//! `min_range_m` are dropped; on a complex (IQ) capture the same leakage also shows just below
//! the top of the range axis (f and f - fs are one frequency), which the same guard covers.

use crate::bicubic::refine_peak;
use crate::cfar::{Threshold, find_peaks};
use crate::params::number;
use crate::range_azimuth::{Peak, RangeAngleMap};
use fusemap_core::{CoreError, Result};

/// A target found on a map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapPeak {
    pub peak: Peak,
    /// Intensity `|X|^2` of the map at the peak's cell.
    pub power: f32,
}

impl MapPeak {
    /// `10 log10` of the intensity (floored at -300 dB).
    pub fn intensity_db(&self) -> f32 {
        10.0 * self.power.max(1e-30).log10()
    }
}

/// How targets are taken from a map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapDetector {
    /// CFAR false-alarm rate per cell.
    pub pfa: f64,
    /// Peaks nearer than this (metres) are leakage.
    pub min_range_m: f64,
    /// A peak this many dB below a stronger one in its range lobe is that one's sidelobe.
    pub sidelobe_db: f64,
    /// At most this many peaks, strongest first.
    pub max_peaks: usize,
}

impl Default for MapDetector {
    fn default() -> Self {
        MapDetector {
            pfa: 1e-4,
            min_range_m: 0.3,
            sidelobe_db: 12.0,
            max_peaks: 256,
        }
    }
}

impl MapDetector {
    /// Parameters: `pfa` (in (0, 1)), `min_range_m`, `sidelobe_db` (>= 0), `max_peaks`
    /// (>= 1); the defaults otherwise.
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let mut d = MapDetector::default();
        if let Some(p) = number(t, "pfa").transpose()? {
            if !(p > 0.0 && p < 1.0) {
                return Err(CoreError::invalid("pfa", "must be in (0, 1)"));
            }
            d.pfa = p;
        }
        if let Some(v) = number(t, "min_range_m").transpose()? {
            d.min_range_m = v.max(0.0);
        }
        if let Some(v) = number(t, "sidelobe_db").transpose()? {
            d.sidelobe_db = v.max(0.0);
        }
        if let Some(v) = number(t, "max_peaks").transpose()? {
            if !(v >= 1.0 && v.fract() == 0.0) {
                return Err(CoreError::invalid("max_peaks", "must be an integer >= 1"));
            }
            d.max_peaks = v as usize;
        }
        Ok(d)
    }

    /// The peaks of `map`, strongest first.
    pub fn detect(&self, map: &RangeAngleMap) -> Result<Vec<MapPeak>> {
        let cols = map.sines.len();
        let lobe = (cols / map.elements.max(1)).max(2);
        let threshold = Threshold::CellAveraging {
            guard: lobe,
            train: (lobe / 2).clamp(2, 8),
            pfa: self.pfa,
        };
        let cells = find_peaks(&map.values, [cols, map.rows, 1], threshold)?;
        let db: Vec<f32> = map
            .values
            .iter()
            .map(|v| 10.0 * (v + 1e-30).log10())
            .collect();
        let top = map.rows as f64 * map.range_per_bin;
        let mut peaks = Vec::new();
        for cell in cells {
            let (c, r) = (
                cell.index[0].round() as usize,
                cell.index[1].round() as usize,
            );
            let (rf, cf) = refine_peak(&db, map.rows, cols, r.min(map.rows - 1), c.min(cols - 1));
            let peak = map.peak_at(rf, cf);
            if peak.range < self.min_range_m || (map.complex && peak.range > top - self.min_range_m)
            {
                continue;
            }
            let ratio = 10f32.powf(self.sidelobe_db as f32 / 10.0);
            let sidelobe = peaks.iter().any(|p: &MapPeak| {
                (p.peak.range - peak.range).abs() <= 2.0 * map.range_per_bin
                    && p.power >= cell.power * ratio
            });
            if sidelobe {
                continue;
            }
            peaks.push(MapPeak {
                peak,
                power: cell.power,
            });
            if peaks.len() == self.max_peaks {
                break;
            }
        }
        Ok(peaks)
    }
}
