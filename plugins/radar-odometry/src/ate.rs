//! The absolute trajectory error: estimated and true positions associated by timestamp
//! (exactly equal stamps), the estimate aligned onto the truth by the rigid motion that fits
//! them best (Kabsch, as `evo_ape -a`), and the statistics of the remaining distances.

use fusemap_core::{CoreError, Result, Trajectory};
use fusemap_radar_lidar::mapping::SpatialMapping;
use fusemap_radar_lidar::procrustes::rigid_alignment;
use nalgebra::Vector3;

/// ATE statistics, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ate {
    pub pairs: usize,
    pub rmse: f64,
    pub mean: f64,
    pub max: f64,
}

/// The ATE of `estimate` against `truth` after rigid alignment.
pub fn ate(estimate: &Trajectory, truth: &Trajectory) -> Result<Ate> {
    let (mut e, mut t) = (Vec::new(), Vec::new());
    for s in estimate.samples() {
        if let Some(g) = truth.samples().iter().find(|g| g.stamp_ns == s.stamp_ns) {
            e.push(s.pose.translation.vector);
            t.push(g.pose.translation.vector);
        }
    }
    if e.len() < 3 {
        return Err(CoreError::invalid(
            "ATE",
            format!(
                "{} poses share a timestamp with the truth, at least 3 needed",
                e.len()
            ),
        ));
    }
    let fit = rigid_alignment::<3>(&e, &t)?;
    let d: Vec<f64> = e
        .iter()
        .zip(&t)
        .map(|(a, b): (&Vector3<f64>, _)| (fit.map(a) - b).norm())
        .collect();
    let n = d.len() as f64;
    Ok(Ate {
        pairs: d.len(),
        rmse: (d.iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
        mean: d.iter().sum::<f64>() / n,
        max: d.iter().cloned().fold(0.0, f64::max),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::Pose;
    use nalgebra::{Translation3, UnitQuaternion};

    fn path(f: impl Fn(f64) -> Vector3<f64>) -> Trajectory {
        let mut t = Trajectory::new();
        for k in 0..20 {
            let p = f(k as f64);
            t.push(
                k * 100,
                Pose::from_parts(Translation3::from(p), UnitQuaternion::identity()),
            )
            .unwrap();
        }
        t
    }

    #[test]
    fn a_moved_copy_has_no_error_and_a_known_wobble_its_own() {
        let truth = path(|k| Vector3::new(k * 0.3, (0.3 * k).sin(), 0.0));
        let r = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.7);
        let moved = path(|k| {
            r * Vector3::new(k * 0.3, (0.3 * k).sin(), 0.0) + Vector3::new(5.0, -2.0, 1.0)
        });
        assert!(ate(&moved, &truth).unwrap().rmse < 1e-9);
        // Alternating +-5 cm across a straight line: the alignment cannot remove it.
        let line = path(|k| Vector3::new(k, 0.0, 0.0));
        let wobble = path(|k| Vector3::new(k, if k as i64 % 2 == 0 { 0.05 } else { -0.05 }, 0.0));
        let a = ate(&wobble, &line).unwrap();
        assert!((a.rmse - 0.05).abs() < 1e-3 && a.pairs == 20, "{a:?}");
        assert!(ate(&Trajectory::new(), &line).is_err());
    }
}
