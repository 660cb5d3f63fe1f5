//! Trajectory errors as evo (PyPI `evo`, Grupp 2017) computes them, so that a figure from
//! `fusemap eval` and one from `evo_ape` / `evo_rpe` on the same files are the same number:
//!
//! - association: for each pose of the trajectory with fewer poses (the estimate when both
//!   have as many), the other's pose nearest in time within `max_diff` (evo's
//!   `associate_trajectories` and `matching_time_indices`: the closer of the two neighbours,
//!   the earlier one on a tie; repeated stamps are kept as evo keeps them);
//! - alignment of the estimate's positions onto the reference's by Umeyama's least squares
//!   ([`crate::umeyama`]), with scale for Sim(3);
//! - the absolute pose error on the translation part, `|t(Q_i^-1 P_i)| = |t_P - t_Q|`;
//! - the relative pose error over pairs `(i, i + delta)` taken every `delta` poses,
//!   `E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)`, its translation norm and its rotation angle;
//! - statistics over the errors: RMSE, mean, median, population standard deviation, min, max.

use fusemap_core::{CoreError, Pose, Result, Trajectory, TrajectorySample};
use nalgebra::{Translation3, Vector3};
use serde::Serialize;

/// How the estimate is aligned onto the reference before the errors are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Alignment {
    /// As estimated.
    None,
    /// Rotation and translation (`evo -a`).
    Se3,
    /// Rotation, translation and scale (`evo -as`).
    Sim3,
}

/// Statistics of a set of errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorStats {
    pub count: usize,
    pub rmse: f64,
    pub mean: f64,
    pub median: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
}

impl ErrorStats {
    /// The statistics of `errors` (numpy's median and population standard deviation).
    pub fn of(errors: &[f64]) -> Result<ErrorStats> {
        if errors.is_empty() {
            return Err(CoreError::invalid(
                "trajectory error",
                "no errors to summarise",
            ));
        }
        let n = errors.len() as f64;
        let mean = errors.iter().sum::<f64>() / n;
        let mut sorted = errors.to_vec();
        sorted.sort_by(f64::total_cmp);
        let k = sorted.len();
        let median = if k % 2 == 1 {
            sorted[k / 2]
        } else {
            0.5 * (sorted[k / 2 - 1] + sorted[k / 2])
        };
        Ok(ErrorStats {
            count: k,
            rmse: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
            mean,
            median,
            std: (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt(),
            min: sorted[0],
            max: sorted[k - 1],
        })
    }
}

/// Two trajectories' poses paired by time, reference first.
#[derive(Debug, Clone, PartialEq)]
pub struct Associated {
    pub stamps_ns: Vec<u64>,
    pub reference: Vec<Pose>,
    pub estimate: Vec<Pose>,
}

/// Pairs the poses of the trajectory with fewer poses (the estimate when both have as many)
/// each with the other's pose nearest in time within `max_diff_ns` (evo's association); the
/// stamps must not decrease. Fails when fewer than `min` pairs are found.
pub fn associate(
    reference: &[TrajectorySample],
    estimate: &[TrajectorySample],
    max_diff_ns: u64,
    min: usize,
) -> Result<Associated> {
    let estimate_longer = estimate.len() > reference.len();
    let (short, long) = if estimate_longer {
        (reference, estimate)
    } else {
        (estimate, reference)
    };
    let mut out = Associated {
        stamps_ns: Vec::new(),
        reference: Vec::new(),
        estimate: Vec::new(),
    };
    for q in short {
        let Some(p) = nearest_in_time(long, q.stamp_ns, max_diff_ns) else {
            continue;
        };
        let (r, e) = if estimate_longer { (q, p) } else { (p, q) };
        out.stamps_ns.push(r.stamp_ns);
        out.reference.push(r.pose);
        out.estimate.push(e.pose);
    }
    if out.reference.len() < min {
        return Err(CoreError::invalid(
            "trajectory association",
            format!(
                "{} poses pair within {} ms, at least {min} needed",
                out.reference.len(),
                max_diff_ns as f64 / 1e6
            ),
        ));
    }
    Ok(out)
}

/// The sample of `long` nearest `t` within `max_diff_ns` (evo's `matching_time_indices`: the
/// first stamp after `t` and the one before it, the earlier on a tie).
fn nearest_in_time(
    long: &[TrajectorySample],
    t: u64,
    max_diff_ns: u64,
) -> Option<&TrajectorySample> {
    let above = long.partition_point(|s| s.stamp_ns <= t);
    let up = long.get(above).map(|s| (s.stamp_ns - t, s));
    let down = above
        .checked_sub(1)
        .map(|i| (t - long[i].stamp_ns, &long[i]));
    let best = match (up, down) {
        (Some(u), Some(d)) => {
            if u.0 < d.0 {
                u
            } else {
                d
            }
        }
        (Some(u), None) => u,
        (None, Some(d)) => d,
        (None, None) => return None,
    };
    (best.0 <= max_diff_ns).then_some(best.1)
}

/// The similarity `(R, t, c)` best taking the estimate's positions onto the reference's
/// ([`crate::umeyama`]); `c = 1` unless `alignment` is Sim(3).
pub fn umeyama(a: &Associated, alignment: Alignment) -> Result<(Pose, f64)> {
    if alignment == Alignment::None {
        return Ok((Pose::identity(), 1.0));
    }
    let x: Vec<Vector3<f64>> = a.estimate.iter().map(|p| p.translation.vector).collect();
    let y: Vec<Vector3<f64>> = a.reference.iter().map(|p| p.translation.vector).collect();
    crate::umeyama::umeyama(&x, &y, alignment == Alignment::Sim3, "trajectory alignment")
}

/// The estimate's poses moved by the alignment: `P' = (R, t) P` with its translation scaled.
pub fn aligned(a: &Associated, alignment: Alignment) -> Result<Vec<Pose>> {
    let (t, c) = umeyama(a, alignment)?;
    Ok(a.estimate
        .iter()
        .map(|p| {
            let moved = t.rotation * p.translation.vector * c + t.translation.vector;
            Pose::from_parts(Translation3::from(moved), t.rotation * p.rotation)
        })
        .collect())
}

/// The ATE statistics of `estimate` against `truth`: poses paired by equal stamps, the
/// estimate aligned in SE(3) (`evo_ape -a` on the same files).
pub fn ate(estimate: &Trajectory, truth: &Trajectory) -> Result<ErrorStats> {
    let a = associate(truth.samples(), estimate.samples(), 0, 3)?;
    ErrorStats::of(&ape(&a, Alignment::Se3)?)
}

/// The absolute pose error (translation part) of each associated pose, metres.
pub fn ape(a: &Associated, alignment: Alignment) -> Result<Vec<f64>> {
    let est = aligned(a, alignment)?;
    Ok(a.reference
        .iter()
        .zip(&est)
        .map(|(q, p)| (p.translation.vector - q.translation.vector).norm())
        .collect())
}

/// Relative pose errors over pairs `(i, i + delta)`, `i = 0, delta, 2 delta, ...`: the
/// translation norm (metres) and rotation angle (degrees) of each.
pub fn rpe(a: &Associated, alignment: Alignment, delta: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    if delta == 0 {
        return Err(CoreError::invalid("RPE", "delta must be at least one pose"));
    }
    let est = aligned(a, alignment)?;
    let ids: Vec<usize> = (0..a.reference.len()).step_by(delta).collect();
    let (mut trans, mut rot) = (Vec::new(), Vec::new());
    for w in ids.windows(2) {
        let (i, j) = (w[0], w[1]);
        let q = a.reference[i].inverse() * a.reference[j];
        let p = est[i].inverse() * est[j];
        let e = q.inverse() * p;
        trans.push(e.translation.vector.norm());
        rot.push(e.rotation.angle().to_degrees());
    }
    if trans.is_empty() {
        return Err(CoreError::invalid(
            "RPE",
            format!("{} poses give no pair {delta} apart", a.reference.len()),
        ));
    }
    Ok((trans, rot))
}
