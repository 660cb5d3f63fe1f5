//! Generalized ICP (Segal, Haehnel and Thrun 2009, "Generalized-ICP"), in the plane-to-plane
//! form small_gicp and Open3D use. Every point of both clouds gets the covariance of its 10
//! nearest neighbours in its own cloud, its eigenvalues replaced by `(1e-3, 1, 1)`: a thin
//! disc along the local surface, so a flat patch is certain across itself and loose along it
//! whatever the sampling. A pair `(p, q)` at the pose `T = (R, t)` has the residual
//! `e = T p - q`, weighed by `M = (C_q + R C_p R^T)^-1`; each step minimises `sum e^T M e` by
//! Gauss-Newton on the update `exp(w, v) T`, where `de/dw = -[T p]x` and `de/dv = I`.

use crate::icp3d::{Pair, local_covariance};
use fusemap_core::{CoreError, Pose, Result};
use kiddo::ImmutableKdTree;
use nalgebra::{
    Matrix3, Matrix3x6, Matrix6, Point3, Translation3, UnitQuaternion, Vector3, Vector6,
};
use rayon::prelude::*;

/// Neighbours a covariance is taken over: small_gicp's `align` takes 10 (its
/// `preprocess_points` default; `estimate_covariances` alone defaults to 20). On the KITTI
/// development frame 10 rather than 20 halves the covariances' time and the error goes from
/// 0.60 to 1.57 mm (small_gicp's own: 3.16 mm).
const NEIGHBOURS: usize = 10;

/// The regularised covariances of the source's and the target's points.
pub struct Shapes {
    source: Vec<Matrix3<f64>>,
    target: Vec<Matrix3<f64>>,
}

impl Shapes {
    /// Both clouds' covariances (`tree` indexes `target`; the source gets its own tree).
    pub fn new(
        source: &[Point3<f64>],
        target: &[Point3<f64>],
        tree: &ImmutableKdTree<f64, 3>,
    ) -> Result<Self> {
        let coords: Vec<[f64; 3]> = source.iter().map(|p| [p.x, p.y, p.z]).collect();
        let source_tree = ImmutableKdTree::<f64, 3>::new_from_slice(&coords)
            .map_err(|e| CoreError::invalid("GICP", format!("source index: {e}")))?;
        Ok(Shapes {
            source: plane_covariances(source, &source_tree),
            target: plane_covariances(target, tree),
        })
    }

    /// One Gauss-Newton step of the pairs' plane-to-plane residuals from `pose`.
    pub fn step(&self, pairs: &[Pair], target: &[Point3<f64>], pose: &Pose) -> Result<Pose> {
        let r = pose.rotation.to_rotation_matrix();
        let (h, g) = pairs
            .par_iter()
            .filter_map(|p| {
                let q = pose * p.source;
                let e = q - target[p.target];
                let c = self.target[p.target] + r * self.source[p.index] * r.transpose();
                let m = c.try_inverse()?;
                let mut j = Matrix3x6::zeros();
                j.fixed_view_mut::<3, 3>(0, 0)
                    .copy_from(&(-q.coords.cross_matrix()));
                j.fixed_view_mut::<3, 3>(0, 3)
                    .copy_from(&Matrix3::identity());
                let jtm = j.transpose() * m;
                Some((jtm * j, jtm * e))
            })
            .reduce(
                || (Matrix6::zeros(), Vector6::zeros()),
                |a, b| (a.0 + b.0, a.1 + b.1),
            );
        let step = h.cholesky().map(|c| c.solve(&(-g))).ok_or_else(|| {
            CoreError::invalid("3-D ICP", "the pairs do not fix the motion (GICP)")
        })?;
        let update = Pose::from_parts(
            Translation3::new(step[3], step[4], step[5]),
            UnitQuaternion::from_scaled_axis(Vector3::new(step[0], step[1], step[2])),
        );
        Ok(update * pose)
    }
}

/// Each point's covariance over its nearest neighbours with the eigenvalues set to `(1e-3, 1,
/// 1)`, smallest first (in parallel).
fn plane_covariances(points: &[Point3<f64>], tree: &ImmutableKdTree<f64, 3>) -> Vec<Matrix3<f64>> {
    points
        .par_iter()
        .map(|p| {
            let e = local_covariance(points, tree, p, NEIGHBOURS).symmetric_eigen();
            let smallest = e.eigenvalues.imin();
            let scale = Vector3::from_fn(|i, _| if i == smallest { 1e-3 } else { 1.0 });
            e.eigenvectors * Matrix3::from_diagonal(&scale) * e.eigenvectors.transpose()
        })
        .collect()
}
