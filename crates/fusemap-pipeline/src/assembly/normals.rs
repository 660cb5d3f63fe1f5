//! Surface normals by principal component analysis (Hoppe et al. 1992): the normal at a point
//! is the eigenvector of the smallest eigenvalue of the covariance of its `k` nearest
//! neighbours (widened to every point within `min_radius` when those lie closer, so that a
//! dense cloud's neighbourhoods still span enough surface to average its range noise), turned to face the sensor that saw the point (`n . (s - p) >= 0`), as PCL's
//! `NormalEstimation` with a viewpoint. The curvature `lambda_0 / (lambda_0 + lambda_1 +
//! lambda_2)` comes with it (0 on a plane, 1/3 for isotropic scatter), and so does the point's
//! signed distance from the fitted plane, `(p - mean) . n`: moving the point by minus that
//! along `n` projects it onto the local plane, the first-order case of moving least squares
//! (Alexa et al. 2003; PCL's `MovingLeastSquares` with polynomial order 1), which takes range
//! noise off points on smooth surfaces.

use super::neighbours::Neighbours;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// A point's unit normal and surface variation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normal {
    pub normal: [f32; 3],
    pub curvature: f32,
    /// Signed distance of the point from its neighbours' plane along `normal`, metres.
    pub offset: f32,
}

impl Normal {
    /// The point `p` projected onto its neighbours' plane.
    pub fn project(&self, p: [f32; 3]) -> [f32; 3] {
        [0, 1, 2].map(|a| p[a] - self.offset * self.normal[a])
    }
}

/// The normal of every point of `cloud` from its `k` nearest neighbours (itself included), or
/// from every point within `min_radius` metres when the `k` nearest all lie closer, facing
/// `viewpoint(i)`. A point with fewer than 3 neighbours, or with all of them coincident, gets
/// the unit vector towards its viewpoint and curvature 1.
pub fn estimate_normals(
    cloud: &Neighbours,
    k: usize,
    min_radius: f32,
    viewpoint: impl Fn(usize) -> [f32; 3] + Sync,
) -> Vec<Normal> {
    let points = cloud.points();
    points
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let at = Vector3::from(p.map(f64::from));
            let towards = Vector3::from(viewpoint(i).map(f64::from)) - at;
            // The k nearest lie within `min_radius` exactly when at least k points lie strictly
            // inside it; on a dense cloud the radius search alone then answers.
            let r2 = min_radius * min_radius;
            let mut near = cloud.within(p, min_radius);
            if near.iter().filter(|n| n.1 < r2).count() < k {
                near = cloud.nearest(p, k);
            }
            let fallback = Normal {
                normal: towards
                    .try_normalize(1e-12)
                    .unwrap_or(Vector3::z())
                    .map(|v| v as f32)
                    .into(),
                curvature: 1.0,
                offset: 0.0,
            };
            if near.len() < 3 {
                return fallback;
            }
            let of = |j: usize| Vector3::from(points[j].map(f64::from));
            let mean = near.iter().map(|n| of(n.0)).sum::<Vector3<f64>>() / near.len() as f64;
            let cov = near.iter().fold(Matrix3::zeros(), |c, n| {
                let d = of(n.0) - mean;
                c + d * d.transpose()
            });
            let e = cov.symmetric_eigen();
            let total = e.eigenvalues.sum();
            if total.is_nan() || total <= 0.0 {
                return fallback;
            }
            let smallest = e.eigenvalues.imin();
            let mut n: Vector3<f64> = e.eigenvectors.column(smallest).into();
            if n.dot(&towards) < 0.0 {
                n = -n;
            }
            Normal {
                normal: n.map(|v| v as f32).into(),
                curvature: (e.eigenvalues[smallest] / total) as f32,
                offset: (at - mean).dot(&n) as f32,
            }
        })
        .collect()
}
