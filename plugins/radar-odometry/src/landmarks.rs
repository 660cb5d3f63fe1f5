//! Landmarks of a radar scan and their descriptors (seed 003, Algorithm 1). The scan's
//! static detections are clustered by DBSCAN ([`crate::dbscan`]); clusters with too few
//! points or too low a mean intensity are dropped, and each that is left is a landmark with
//! - its key: the position of its strongest detection, and the maximum, arithmetic mean and
//!   harmonic mean of its intensities;
//! - its LocalSection: its intensities sorted and shifted to zero mean, the shape of its
//!   intensity distribution whatever the overall gain;
//! - its GlobalSection: the histogram of the distances from its key to the keys of the
//!   scan's other landmarks, `bins` bins over `range_m` metres (bin `floor(d / (r / g))`),
//!   which says where it sits among them.

use crate::dbscan::{DbscanSettings, dbscan};
use fusemap_core::Result;

/// How landmarks are made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkSettings {
    pub dbscan: DbscanSettings,
    /// Fewest detections a landmark has.
    pub min_points: usize,
    /// Lowest mean intensity a landmark has, in the detections' intensity units.
    pub min_mean_intensity: f64,
    /// GlobalSection bins (`g` of Algorithm 1).
    pub bins: usize,
    /// GlobalSection range, metres (`r` of Algorithm 1).
    pub range_m: f64,
}

impl Default for LandmarkSettings {
    fn default() -> Self {
        LandmarkSettings {
            dbscan: DbscanSettings {
                eps: 0.3,
                min_points: 2,
            },
            min_points: 2,
            min_mean_intensity: f64::NEG_INFINITY,
            bins: 12,
            range_m: 12.0,
        }
    }
}

/// One landmark of a scan, in `D` dimensions.
#[derive(Debug, Clone, PartialEq)]
pub struct Landmark<const D: usize> {
    /// Indices of its detections in the scan.
    pub members: Vec<usize>,
    /// The position of its strongest detection.
    pub key: [f64; D],
    /// Maximum, arithmetic mean and harmonic mean of its intensities (the harmonic mean is
    /// NaN unless every intensity is positive).
    pub intensity: [f64; 3],
    /// Its intensities, sorted, less their mean.
    pub local: Vec<f64>,
    /// Counts of the other landmarks' keys by distance from this one's.
    pub global: Vec<f64>,
}

/// The landmarks of the detections at `positions` with `intensities` (one each).
pub fn landmarks<const D: usize>(
    positions: &[[f64; D]],
    intensities: &[f64],
    s: &LandmarkSettings,
) -> Result<Vec<Landmark<D>>> {
    let labels = dbscan(positions, &s.dbscan)?;
    let clusters = labels.iter().flatten().max().map_or(0, |m| m + 1);
    let mut members = vec![Vec::new(); clusters];
    for (i, l) in labels.iter().enumerate() {
        if let Some(c) = l {
            members[*c].push(i);
        }
    }
    let mut out: Vec<Landmark<D>> = members
        .into_iter()
        .filter(|m| m.len() >= s.min_points.max(1))
        .filter_map(|m| {
            let values: Vec<f64> = m.iter().map(|&i| intensities[i]).collect();
            let n = values.len() as f64;
            let mean = values.iter().sum::<f64>() / n;
            if mean < s.min_mean_intensity {
                return None;
            }
            let strongest = m
                .iter()
                .copied()
                .max_by(|&a, &b| intensities[a].total_cmp(&intensities[b]))?;
            let harmonic = if values.iter().all(|v| *v > 0.0) {
                n / values.iter().map(|v| 1.0 / v).sum::<f64>()
            } else {
                f64::NAN
            };
            let mut local: Vec<f64> = values.iter().map(|v| v - mean).collect();
            local.sort_by(f64::total_cmp);
            Some(Landmark {
                key: positions[strongest],
                intensity: [intensities[strongest], mean, harmonic],
                local,
                global: Vec::new(),
                members: m,
            })
        })
        .collect();
    let keys: Vec<[f64; D]> = out.iter().map(|l| l.key).collect();
    let width = s.range_m / s.bins.max(1) as f64;
    for (i, l) in out.iter_mut().enumerate() {
        l.global = vec![0.0; s.bins.max(1)];
        for (j, k) in keys.iter().enumerate() {
            let d = distance(&keys[i], k);
            let bin = (d / width).floor() as usize;
            if j != i && bin < l.global.len() {
                l.global[bin] += 1.0;
            }
        }
    }
    Ok(out)
}

/// Euclidean distance.
pub fn distance<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}
