//! The scattering-curve library and material identification by curve matching (seed 002,
//! section 7.1): a library holds one named curve per material, in dB; a measured curve is
//! compared with each over the incidence bins both have, by the Euclidean distance of their
//! dB values (as an RMS, so curves over different numbers of bins compare) and by their
//! structural similarity, SSIM = ((2 mu_a mu_b + C1)(2 s_ab + C2)) / ((mu_a^2 + mu_b^2 + C1)
//! (s_a^2 + s_b^2 + C2)) over those bins (Wang et al. 2004, taken whole rather than in windows,
//! with C1 = (0.01 L)^2, C2 = (0.03 L)^2 and L the library's dB span). SSIM's luminance term
//! compares means as fractions of the dynamic range, as pixel values from 0 to L, so both
//! curves are measured from the library's lowest value first; on raw dB values, all far from
//! zero, that term would barely tell a 10 dB difference in level. The best match is the lowest
//! distance, and separately the highest similarity.

use crate::{PipelineError, Result};
use fusemap_core::ScatteringCurve;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One library entry: a material's name and its curve (bin edges in radians, values in dB).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LibraryCurve {
    pub name: String,
    pub bin_edges_rad: Vec<f64>,
    /// Mean intensity per bin, dB; `null` where the bin had no samples.
    pub intensity_db: Vec<Option<f64>>,
}

/// A scattering-curve library (`scattering_library.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct CurveLibrary {
    pub curves: Vec<LibraryCurve>,
}

/// How a measured curve matches one library entry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveMatch {
    pub name: String,
    pub shared_bins: usize,
    pub rms_distance_db: f64,
    pub ssim: f64,
}

/// The matches of one measured curve, and the best by each measure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identification {
    pub matches: Vec<CurveMatch>,
    pub by_distance: Option<String>,
    pub by_ssim: Option<String>,
}

/// Bins need this many samples to count.
const MIN_SAMPLES: u64 = 5;

impl LibraryCurve {
    /// The curve of `c` in dB under `name`; bins with fewer than 5 samples are left empty.
    pub fn of(name: &str, c: &ScatteringCurve) -> Self {
        LibraryCurve {
            name: name.into(),
            bin_edges_rad: c.bin_edges_rad.clone(),
            intensity_db: c
                .mean_intensity
                .iter()
                .zip(&c.count)
                .map(|(&v, &n)| (n >= MIN_SAMPLES && v > 0.0).then(|| 10.0 * v.log10()))
                .collect(),
        }
    }

    /// The bins that end at or below `max_incidence` (radians), each as its two edges and its
    /// value.
    pub fn bins_up_to(&self, max_incidence: f64) -> impl Iterator<Item = (&[f64], Option<f64>)> {
        self.bin_edges_rad
            .windows(2)
            .zip(&self.intensity_db)
            .filter(move |(w, _)| w[1] <= max_incidence + 1e-9)
            .map(|(w, v)| (w, *v))
    }
}

impl CurveLibrary {
    /// Reads a library file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = fusemap_io::input_file::read_text(path)?;
        let lib: CurveLibrary = serde_json::from_str(&text)
            .map_err(|e| PipelineError::Invalid(format!("{}: {e}", path.display())))?;
        for c in &lib.curves {
            if c.bin_edges_rad.len() != c.intensity_db.len() + 1 {
                return Err(PipelineError::Invalid(format!(
                    "{}: curve {}: {} bin edges for {} values",
                    path.display(),
                    c.name,
                    c.bin_edges_rad.len(),
                    c.intensity_db.len()
                )));
            }
        }
        Ok(lib)
    }

    /// Writes the library as JSON.
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::outputs::write_json(path, self)
    }

    /// The lowest library value and the spread of the values (SSIM's dynamic range `L`), dB,
    /// over the bins that end at or below `max_incidence`.
    fn range_db(&self, max_incidence: f64) -> (f64, f64) {
        let values = self
            .curves
            .iter()
            .flat_map(|c| c.bins_up_to(max_incidence).filter_map(|(_, v)| v));
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
        if hi > lo { (lo, hi - lo) } else { (0.0, 1.0) }
    }

    /// Matches `measured` against every entry with the same bins and at least 2 shared
    /// non-empty bins that end at or below `max_incidence` (radians).
    pub fn identify(&self, measured: &LibraryCurve, max_incidence: f64) -> Identification {
        let (lo, l) = self.range_db(max_incidence);
        let (c1, c2) = ((0.01 * l).powi(2), (0.03 * l).powi(2));
        let matches: Vec<CurveMatch> = self
            .curves
            .iter()
            .filter(|c| c.bin_edges_rad == measured.bin_edges_rad)
            .filter_map(|c| {
                // The bins up to a limit are a prefix (the edges increase), so they line up
                // with the entry's first values.
                let pairs: Vec<(f64, f64)> = measured
                    .bins_up_to(max_incidence)
                    .zip(&c.intensity_db)
                    .filter_map(|((_, a), b)| Some((a? - lo, (*b)? - lo)))
                    .collect();
                let n = pairs.len() as f64;
                if pairs.len() < 2 {
                    return None;
                }
                let rms = (pairs.iter().map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
                let (ma, mb) = (
                    pairs.iter().map(|p| p.0).sum::<f64>() / n,
                    pairs.iter().map(|p| p.1).sum::<f64>() / n,
                );
                let var =
                    |f: &dyn Fn(&(f64, f64)) -> f64| pairs.iter().map(f).sum::<f64>() / (n - 1.0);
                let (va, vb) = (var(&|p| (p.0 - ma).powi(2)), var(&|p| (p.1 - mb).powi(2)));
                let cov = var(&|p| (p.0 - ma) * (p.1 - mb));
                let ssim = ((2.0 * ma * mb + c1) * (2.0 * cov + c2))
                    / ((ma * ma + mb * mb + c1) * (va + vb + c2));
                Some(CurveMatch {
                    name: c.name.clone(),
                    shared_bins: pairs.len(),
                    rms_distance_db: rms,
                    ssim,
                })
            })
            .collect();
        let by_distance = matches
            .iter()
            .min_by(|a, b| a.rms_distance_db.total_cmp(&b.rms_distance_db))
            .map(|m| m.name.clone());
        let by_ssim = matches
            .iter()
            .max_by(|a, b| a.ssim.total_cmp(&b.ssim))
            .map(|m| m.name.clone());
        Identification {
            matches,
            by_distance,
            by_ssim,
        }
    }
}
