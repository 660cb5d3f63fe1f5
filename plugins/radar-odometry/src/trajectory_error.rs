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

#[cfg(test)]
mod tests {
    use super::*;

    fn path(stamps: impl Iterator<Item = u64>, f: impl Fn(f64) -> Pose) -> Trajectory {
        let mut t = Trajectory::new();
        for s in stamps {
            t.push(s, f(s as f64 * 1e-9)).unwrap();
        }
        t
    }

    fn wander(t: f64) -> Pose {
        Pose::new(
            Vector3::new(t, (0.7 * t).sin(), 0.1 * t),
            Vector3::new(0.0, 0.05 * t.cos(), 0.3 * t),
        )
    }

    #[test]
    fn association_takes_the_nearest_stamp_within_the_gap() {
        let truth = path((0..10).map(|k| k * 100_000_000), wander);
        // Estimates 4 ms late, one missing, and one 30 ms off (too far for 10 ms).
        let est = path(
            (0..10)
                .filter(|&k| k != 3)
                .map(|k| k * 100_000_000 + if k == 6 { 30_000_000 } else { 4_000_000 }),
            wander,
        );
        let a = associate(truth.samples(), est.samples(), 10_000_000, 3).unwrap();
        assert_eq!(a.reference.len(), 8);
        assert!(!a.stamps_ns.contains(&300_000_000) && !a.stamps_ns.contains(&600_000_000));
        assert!(associate(truth.samples(), est.samples(), 1_000_000, 3).is_err());
    }

    #[test]
    fn a_moved_and_scaled_copy_aligns_to_nothing() {
        let truth = path((0..30).map(|k| k * 100_000_000), wander);
        let g = Pose::new(Vector3::new(3.0, -1.0, 0.5), Vector3::new(0.1, -0.2, 0.9));
        let scaled = path((0..30).map(|k| k * 100_000_000), |t| {
            let p = g * wander(t);
            Pose::from_parts(Translation3::from(p.translation.vector * 0.5), p.rotation)
        });
        let a = associate(truth.samples(), scaled.samples(), 0, 3).unwrap();
        let sim = ErrorStats::of(&ape(&a, Alignment::Sim3).unwrap()).unwrap();
        assert!(sim.max < 1e-9, "{sim:?}");
        let se3 = ErrorStats::of(&ape(&a, Alignment::Se3).unwrap()).unwrap();
        assert!(se3.rmse > 0.1);
        // The relative errors do not see a rigid motion, only the scale.
        let rigid = path((0..30).map(|k| k * 100_000_000), |t| g * wander(t));
        let b = associate(truth.samples(), rigid.samples(), 0, 3).unwrap();
        let (tr, rot) = rpe(&b, Alignment::None, 5).unwrap();
        assert_eq!(tr.len(), 5);
        assert!(tr.iter().chain(&rot).all(|e| *e < 1e-9));
    }

    #[test]
    fn the_statistics_follow_numpy() {
        let s = ErrorStats::of(&[3.0, 1.0, 4.0, 1.0]).unwrap();
        assert_eq!((s.count, s.median, s.min, s.max), (4, 2.0, 1.0, 4.0));
        assert!((s.mean - 2.25).abs() < 1e-12);
        assert!((s.rmse - (27.0f64 / 4.0).sqrt()).abs() < 1e-12);
        assert!((s.std - (1.6875f64).sqrt()).abs() < 1e-12);
        assert!(ErrorStats::of(&[]).is_err());
    }
}
