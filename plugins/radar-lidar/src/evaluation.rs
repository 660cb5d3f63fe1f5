//! Seed 000's evaluation protocol (Table II): many random divisions of the pairs into
//! training and test sets (70 / 30 by default, without replacement); each model is fitted on
//! the training pairs and its RMS spatial error taken on both; the median and mean over the
//! divisions are reported per model, with every test residual kept for the histograms.

use crate::mapping::Model;
use fusemap_core::{CoreError, Result};
use nalgebra::SVector;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rayon::prelude::*;
use serde::Serialize;

/// How the pairs are divided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Splits {
    pub count: usize,
    pub train_fraction: f64,
    pub seed: u64,
}

impl Default for Splits {
    fn default() -> Self {
        Splits {
            count: 1000,
            train_fraction: 0.7,
            seed: 1,
        }
    }
}

impl Splits {
    /// The `k`-th division: training indices, test indices (its own random stream, so the
    /// divisions do not depend on the thread count).
    pub fn division(&self, n: usize, k: usize) -> (Vec<usize>, Vec<usize>) {
        let mut idx: Vec<usize> = (0..n).collect();
        idx.shuffle(&mut StdRng::seed_from_u64(
            self.seed ^ (k as u64).wrapping_mul(0x9e37_79b9),
        ));
        let train = ((n as f64 * self.train_fraction).round() as usize).clamp(1, n - 1);
        let test = idx.split_off(train);
        (idx, test)
    }
}

/// Median and mean of the per-division RMS errors, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    pub median: f64,
    pub mean: f64,
}

/// One model's row of Table II and its test residuals over all divisions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelScore {
    pub model: Model,
    pub train_rmse: Summary,
    pub test_rmse: Summary,
    #[serde(skip)]
    pub test_residuals: Vec<f64>,
}

/// RMS of `r`.
pub fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|v| v * v).sum::<f64>() / r.len().max(1) as f64).sqrt()
}

/// Median and mean of `v`.
pub fn summary(v: &[f64]) -> Summary {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let median = if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        s[n / 2]
    } else {
        (s[n / 2 - 1] + s[n / 2]) / 2.0
    };
    Summary {
        median,
        mean: s.iter().sum::<f64>() / n.max(1) as f64,
    }
}

/// Evaluates each of `models` mapping `x` onto `y` over the divisions of `splits`.
pub fn evaluate<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
    models: &[Model],
    splits: &Splits,
) -> Result<Vec<ModelScore>> {
    if x.len() != y.len() || x.len() < 2 * (D + 2) {
        return Err(CoreError::invalid(
            "split evaluation",
            format!(
                "{} radar points and {} true points: equal counts of at least {} needed",
                x.len(),
                y.len(),
                2 * (D + 2)
            ),
        ));
    }
    if !(splits.train_fraction > 0.0 && splits.train_fraction < 1.0) || splits.count == 0 {
        return Err(CoreError::invalid(
            "split evaluation",
            "the training fraction must lie in (0, 1) and at least one division is needed",
        ));
    }
    models
        .iter()
        .map(|model| {
            let runs: Vec<(f64, f64, Vec<f64>)> = (0..splits.count)
                .into_par_iter()
                .map(|k| {
                    let (train, test) = splits.division(x.len(), k);
                    let pick = |ids: &[usize], v: &[SVector<f64, D>]| -> Vec<SVector<f64, D>> {
                        ids.iter().map(|&i| v[i]).collect()
                    };
                    let (xt, yt) = (pick(&train, x), pick(&train, y));
                    let (xs, ys) = (pick(&test, x), pick(&test, y));
                    let fit = model.fit(&xt, &yt)?;
                    let test_r = fit.residuals(&xs, &ys);
                    Ok((rms(&fit.residuals(&xt, &yt)), rms(&test_r), test_r))
                })
                .collect::<Result<_>>()?;
            let train: Vec<f64> = runs.iter().map(|r| r.0).collect();
            let test: Vec<f64> = runs.iter().map(|r| r.1).collect();
            Ok(ModelScore {
                model: *model,
                train_rmse: summary(&train),
                test_rmse: summary(&test),
                test_residuals: runs.into_iter().flat_map(|r| r.2).collect(),
            })
        })
        .collect()
}
