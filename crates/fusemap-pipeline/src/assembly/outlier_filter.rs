//! Statistical outlier removal as PCL's `StatisticalOutlierRemoval`: for each point the mean
//! distance `d_i` to its `mean_k` nearest neighbours (itself left out); over the cloud the mean
//! `mu` and sample standard deviation `sigma` of those `d_i`; a point is kept when
//! `d_i <= mu + std_multiplier * sigma`. Isolated returns (mixed pixels at depth edges, dust)
//! have far larger `d_i` than points on surfaces and go.

use super::neighbours::Neighbours;
use crate::{PipelineError, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The filter's two parameters (PCL's names; Open3D calls them `nb_neighbors` and `std_ratio`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutlierSettings {
    pub mean_k: usize,
    pub std_multiplier: f64,
}

impl Default for OutlierSettings {
    fn default() -> Self {
        OutlierSettings {
            mean_k: 20,
            std_multiplier: 2.0,
        }
    }
}

/// Which points a filter kept (indices into the input, ascending) and the threshold it used.
#[derive(Debug, Clone, PartialEq)]
pub struct Kept {
    pub indices: Vec<usize>,
    pub threshold_m: f64,
}

/// The points of `cloud` that pass the filter. Fails for `mean_k` of 0 or a negative or
/// non-finite multiplier; a cloud of `mean_k` points or fewer is kept whole.
pub fn remove_outliers(cloud: &Neighbours, s: &OutlierSettings, what: &str) -> Result<Kept> {
    if s.mean_k == 0 || !(s.std_multiplier.is_finite() && s.std_multiplier >= 0.0) {
        return Err(PipelineError::Invalid(format!(
            "{what}: outlier removal needs mean_k >= 1 and std_multiplier >= 0, not {} and {}",
            s.mean_k, s.std_multiplier
        )));
    }
    let points = cloud.points();
    if points.len() <= s.mean_k {
        return Ok(Kept {
            indices: (0..points.len()).collect(),
            threshold_m: f64::INFINITY,
        });
    }
    let mean_distance: Vec<f64> = points
        .par_iter()
        .map(|p| {
            let near = cloud.nearest(p, s.mean_k + 1);
            // The nearest is the point itself (or a duplicate of it, equally at distance 0).
            let sum: f64 = near[1..].iter().map(|n| f64::from(n.1).sqrt()).sum();
            sum / (near.len() - 1) as f64
        })
        .collect();
    let n = mean_distance.len() as f64;
    let mu = mean_distance.iter().sum::<f64>() / n;
    let var = mean_distance.iter().map(|d| (d - mu).powi(2)).sum::<f64>() / (n - 1.0);
    let threshold_m = mu + s.std_multiplier * var.sqrt();
    let indices = mean_distance
        .iter()
        .enumerate()
        .filter(|(_, d)| **d <= threshold_m)
        .map(|(i, _)| i)
        .collect();
    Ok(Kept {
        indices,
        threshold_m,
    })
}
