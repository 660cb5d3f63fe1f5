//! The radar's own velocity from the Doppler of one frame (seed 003 eq 8): a static point seen
//! along the unit direction `u_i` has range rate `v_r,i = -u_i . v`, `v` the radar's velocity
//! in its own frame, so the static points of a frame give `v` by linear least squares.
//! Moving people, multipath ghosts and clutter do not obey it: RANSAC over minimal samples
//! finds the largest consistent set, least squares on it gives `v`, and the points outside
//! it are reported as moving (or wrong). In planar mode the vertical velocity is held at zero
//! (two unknowns), as for a ground robot.

use crate::frames::Detection;
use fusemap_core::{CoreError, Result};
use nalgebra::{DMatrix, DVector, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::seq::index::sample;

/// How the ego-velocity is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EgoSettings {
    /// A point is static within this range-rate error, m/s.
    pub threshold_mps: f64,
    pub iterations: usize,
    /// Hold the vertical velocity at zero.
    pub planar: bool,
    /// Fewest static points an estimate needs.
    pub min_static: usize,
    /// Least share of the frame's detections that must be static (a few random points always
    /// agree on some velocity).
    pub min_static_share: f64,
    pub seed: u64,
}

impl Default for EgoSettings {
    fn default() -> Self {
        EgoSettings {
            threshold_mps: 0.1,
            iterations: 100,
            planar: true,
            min_static: 5,
            min_static_share: 0.3,
            seed: 1,
        }
    }
}

/// The estimate: the radar's velocity in its frame, which detections are static, and the RMS
/// range-rate residual over them.
#[derive(Debug, Clone, PartialEq)]
pub struct EgoVelocity {
    pub velocity: Vector3<f64>,
    pub is_static: Vec<bool>,
    pub rms_mps: f64,
}

/// Least squares of `v_r = -u . v` over `ids` (`k` unknowns: x, y and, unless planar, z).
fn solve(d: &[Detection], ids: &[usize], k: usize) -> Option<Vector3<f64>> {
    let a = DMatrix::from_fn(ids.len(), k, |r, c| -d[ids[r]].direction()[c]);
    let b = DVector::from_fn(ids.len(), |r, _| d[ids[r]].radial_velocity);
    let x = a.svd(true, true).solve(&b, 1e-9).ok()?;
    let mut v = Vector3::zeros();
    for c in 0..k {
        v[c] = x[c];
    }
    v.iter().all(|c| c.is_finite()).then_some(v)
}

/// The ego-velocity of one frame. Fails, naming the frame by `stamp_ns`, when fewer than
/// `min_static` detections, or than `min_static_share` of them, agree on one velocity (an
/// empty frame, or everything moving).
pub fn ego_velocity(d: &[Detection], s: &EgoSettings, stamp_ns: u64) -> Result<EgoVelocity> {
    let what = format!("frame {stamp_ns}");
    let k = if s.planar { 2 } else { 3 };
    let need = s.min_static.max(k + 1);
    if d.len() < need {
        return Err(CoreError::invalid(
            what,
            format!(
                "{} detections, at least {need} needed for the ego-velocity",
                d.len()
            ),
        ));
    }
    let residual =
        |v: &Vector3<f64>, x: &Detection| (x.radial_velocity + x.direction().dot(v)).abs();
    let mut rng = StdRng::seed_from_u64(s.seed ^ stamp_ns);
    let mut best: Vec<usize> = Vec::new();
    for _ in 0..s.iterations {
        let pick: Vec<usize> = sample(&mut rng, d.len(), k).into_vec();
        let Some(v) = solve(d, &pick, k) else {
            continue;
        };
        let inliers: Vec<usize> = (0..d.len())
            .filter(|&i| residual(&v, &d[i]) < s.threshold_mps)
            .collect();
        if inliers.len() > best.len() {
            best = inliers;
        }
    }
    let need = need.max((s.min_static_share * d.len() as f64).ceil() as usize);
    if best.len() < need {
        return Err(CoreError::invalid(
            what,
            format!(
                "only {} of {} detections agree on one velocity (at least {need} needed): \
                 the frame may see only moving things",
                best.len(),
                d.len()
            ),
        ));
    }
    // Refit on the consensus, then take its inliers once more.
    let v = solve(d, &best, k).ok_or_else(|| CoreError::invalid(&what, "the fit is singular"))?;
    let is_static: Vec<bool> = d
        .iter()
        .map(|x| residual(&v, x) < s.threshold_mps)
        .collect();
    let ids: Vec<usize> = (0..d.len()).filter(|&i| is_static[i]).collect();
    let velocity = solve(d, &ids, k).unwrap_or(v);
    let rms_mps = (ids
        .iter()
        .map(|&i| residual(&velocity, &d[i]).powi(2))
        .sum::<f64>()
        / ids.len().max(1) as f64)
        .sqrt();
    Ok(EgoVelocity {
        velocity,
        is_static,
        rms_mps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;
    use rand_distr::{Distribution, Normal};

    /// 40 static points around the radar moving at `v`, 10 of a person walking at 1.5 m/s
    /// across, range-rate noise 0.02 m/s.
    fn frame(v: Vector3<f64>) -> Vec<Detection> {
        let mut rng = StdRng::seed_from_u64(4);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let person = Vector3::new(0.0, 1.5, 0.0);
        (0..50)
            .map(|i| {
                let t = i as f64 * 0.37;
                let p = Point3::new(
                    2.0 + 3.0 * t.cos().abs(),
                    4.0 * t.sin(),
                    0.3 * (2.0 * t).cos(),
                );
                let u = p.coords.normalize();
                let own = if i < 40 { Vector3::zeros() } else { person };
                Detection::new(p, (own - v).dot(&u) + noise.sample(&mut rng), 20.0)
            })
            .collect()
    }

    #[test]
    fn the_static_points_give_the_velocity_and_the_person_is_moving() {
        let v = Vector3::new(1.2, 0.1, 0.0);
        let d = frame(v);
        let e = ego_velocity(&d, &EgoSettings::default(), 7).unwrap();
        // 40 points with 0.02 m/s noise: a few mm/s; 0.02 allows for the geometry.
        assert!((e.velocity - v).norm() < 0.02, "{:?}", e.velocity);
        assert!(e.is_static[..40].iter().filter(|s| **s).count() >= 38);
        assert!(e.is_static[40..].iter().filter(|s| **s).count() <= 2);
        assert!(e.rms_mps < 0.04);
    }

    #[test]
    fn empty_and_all_moving_frames_are_errors() {
        let e = ego_velocity(&[], &EgoSettings::default(), 3).unwrap_err();
        assert!(e.to_string().contains("frame 3"), "{e}");
        // Every point moving its own way: no consensus.
        let mut rng = StdRng::seed_from_u64(9);
        let d: Vec<Detection> = frame(Vector3::new(1.0, 0.0, 0.0))
            .into_iter()
            .map(|mut x| {
                x.radial_velocity = Normal::new(0.0, 3.0).unwrap().sample(&mut rng);
                x
            })
            .collect();
        let e = ego_velocity(&d, &EgoSettings::default(), 4).unwrap_err();
        assert!(e.to_string().contains("agree"), "{e}");
    }
}
