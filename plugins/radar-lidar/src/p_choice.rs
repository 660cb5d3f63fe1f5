//! The spline's data weight `p` chosen as seed 000 does: for each `p` on a grid over `[0, 1]`
//! (step 0.001), the median squared test error over 30 random divisions; then seed 000's
//! piecewise model of that curve (eq 30),
//!
//! ```text
//! F(p) = alpha + beta / (gamma + p)         for p < q
//! F(p) = F(q) + delta (p - q)               otherwise,
//! ```
//!
//! whose break point `q` is the chosen `p` (the onset of overfitting). `F` is linear in
//! `alpha, beta, delta` once `q` and `gamma` are fixed, so the least-squares fit runs over a
//! grid of `q` (the `p` grid) and of `gamma` (logarithmic), solving the three linear
//! parameters exactly at each: no starting guess, no local minimum. The plain
//! cross-validation minimum is reported beside it.

use crate::evaluation::Splits;
use crate::mapping::SpatialMapping;
use crate::tps::ThinPlateSpline;
use fusemap_core::{CoreError, Result};
use nalgebra::{Matrix3, SVector, Vector3};
use rayon::prelude::*;
use serde::Serialize;

/// How `p` is searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PSearch {
    /// Grid step over `[0, 1]`.
    pub step: f64,
    pub splits: Splits,
}

impl Default for PSearch {
    fn default() -> Self {
        PSearch {
            step: 0.001,
            splits: Splits {
                count: 30,
                ..Splits::default()
            },
        }
    }
}

/// Eq 30 fitted to the cross-validation curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BreakPoint {
    pub q: f64,
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
    pub delta: f64,
}

impl BreakPoint {
    /// `F(p)` of eq 30.
    pub fn value(&self, p: f64) -> f64 {
        let rational = |p: f64| self.alpha + self.beta / (self.gamma + p);
        if p < self.q {
            rational(p)
        } else {
            rational(self.q) + self.delta * (p - self.q)
        }
    }
}

/// The search's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PChoice {
    pub grid: Vec<f64>,
    /// Median squared test error at each grid `p`, square metres.
    pub median_squared_error: Vec<f64>,
    pub break_point: BreakPoint,
    /// The grid `p` of the smallest median squared error.
    pub minimum: f64,
}

/// Searches `p` for the spline mapping `x` onto `y`.
pub fn choose_p<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
    search: &PSearch,
) -> Result<PChoice> {
    if !(search.step > 0.0 && search.step <= 0.5) {
        return Err(CoreError::invalid(
            "p search",
            "the grid step must lie in (0, 0.5]",
        ));
    }
    let steps = (1.0 / search.step).round() as usize;
    let grid: Vec<f64> = (0..=steps).map(|k| k as f64 / steps as f64).collect();
    let divisions: Vec<(Vec<usize>, Vec<usize>)> = (0..search.splits.count)
        .map(|k| search.splits.division(x.len(), k))
        .collect();
    let median_squared_error = grid
        .par_iter()
        .map(|&p| {
            let mut sq = Vec::new();
            for (train, test) in &divisions {
                let xt: Vec<SVector<f64, D>> = train.iter().map(|&i| x[i]).collect();
                let yt: Vec<SVector<f64, D>> = train.iter().map(|&i| y[i]).collect();
                let s = ThinPlateSpline::fit(&xt, &yt, p)?;
                sq.extend(test.iter().map(|&i| (s.map(&x[i]) - y[i]).norm_squared()));
            }
            sq.sort_by(f64::total_cmp);
            Ok(sq[sq.len() / 2])
        })
        .collect::<Result<Vec<f64>>>()?;
    let minimum = grid[median_squared_error
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |m| m.0)];
    let break_point = fit_break_point(&grid, &median_squared_error)?;
    Ok(PChoice {
        grid,
        median_squared_error,
        break_point,
        minimum,
    })
}

/// Least-squares fit of eq 30 to `(p, f)`: grids over `q` and `gamma`, exact linear solve for
/// `alpha, beta, delta`.
pub fn fit_break_point(p: &[f64], f: &[f64]) -> Result<BreakPoint> {
    if p.len() != f.len() || p.len() < 5 {
        return Err(CoreError::invalid(
            "break point",
            "at least 5 points of the curve are needed",
        ));
    }
    let gammas: Vec<f64> = (0..=80)
        .map(|k| 10f64.powf(-4.0 + k as f64 * 0.0625))
        .collect();
    let best = p[1..p.len() - 1]
        .par_iter()
        .flat_map_iter(|&q| gammas.iter().map(move |&g| (q, g)))
        .filter_map(|(q, gamma)| {
            // Basis rows [1, 1 / (gamma + min(p, q)), max(p - q, 0)].
            let row = |x: f64| Vector3::new(1.0, 1.0 / (gamma + x.min(q)), (x - q).max(0.0));
            let (mut ata, mut atb) = (Matrix3::zeros(), Vector3::zeros());
            for (&x, &v) in p.iter().zip(f) {
                let r = row(x);
                ata += r * r.transpose();
                atb += r * v;
            }
            let c = ata.lu().solve(&atb)?;
            let rss: f64 = p
                .iter()
                .zip(f)
                .map(|(&x, &v)| (row(x).dot(&c) - v).powi(2))
                .sum();
            Some((
                rss,
                BreakPoint {
                    q,
                    alpha: c[0],
                    beta: c[1],
                    gamma,
                    delta: c[2],
                },
            ))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    best.map(|b| b.1)
        .ok_or_else(|| CoreError::invalid("break point", "no fit of eq 30 could be solved"))
}
