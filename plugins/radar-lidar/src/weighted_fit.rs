//! The rigid transform between two sensors' views of the same points when each view is
//! precise across its line of sight and loose along it, as a LiDAR's averaged retroreflector
//! returns and a radar's peaks are: Kabsch weighs every direction alike and lets the range
//! noise tilt the rotation. Here each pair's disagreement `e_i = T r_i - l_i` is weighed by the
//! inverse of `Sigma_i = C_L(l_i) + R C_R(r_i) R^T`, `C(p) = s_along^2 u u^T +
//! s_across^2 (I - u u^T)` with `u` the unit line of sight from the sensor to `p`: the
//! Mahalanobis least squares, solved by Levenberg-Marquardt over the six pose parameters from
//! the Kabsch fit, with the weights taken at the start's rotation.

use crate::association::fit_pairs;
use fusemap_core::least_squares::levenberg_marquardt;
use fusemap_core::pose_vector::{params_of, pose_of};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{DVector, Matrix3, Point3, Vector3};
use serde::Serialize;

/// A detection's standard deviations along its sensor's line of sight and across it, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LineOfSightSigma {
    pub along_m: f64,
    pub across_m: f64,
}

impl LineOfSightSigma {
    /// The covariance of a detection at `p`, seen from its sensor's origin.
    fn covariance(&self, p: &Vector3<f64>) -> Matrix3<f64> {
        let u = p.normalize();
        let along = u * u.transpose();
        along * self.along_m.powi(2) + (Matrix3::identity() - along) * self.across_m.powi(2)
    }
}

/// `T_lidar_radar` from pairs `(lidar index, radar index)` of `lidar` and `radar` points with
/// their uncertainties, and the RMS of the whitened residuals (about 1 when the
/// uncertainties are right).
pub fn fit_weighted(
    lidar: &[(Point3<f64>, LineOfSightSigma)],
    radar: &[(Point3<f64>, LineOfSightSigma)],
    pairs: &[(usize, usize)],
) -> Result<(Pose, f64)> {
    let (l, r): (Vec<Point3<f64>>, Vec<Point3<f64>>) = (
        lidar.iter().map(|p| p.0).collect(),
        radar.iter().map(|p| p.0).collect(),
    );
    let (start, _) = fit_pairs(&l, &r, pairs)?;
    let rot = start.rotation.to_rotation_matrix();
    // Whitening matrices Sigma^-1/2.
    let mut whiten = Vec::with_capacity(pairs.len());
    for &(i, j) in pairs {
        let (li, si) = lidar[i];
        let (rj, sj) = radar[j];
        let c = si.covariance(&li.coords)
            + rot.matrix() * sj.covariance(&rj.coords) * rot.matrix().transpose();
        let eig = c.symmetric_eigen();
        if eig.eigenvalues.iter().any(|v| !(*v > 0.0 && v.is_finite())) {
            return Err(CoreError::invalid(
                "weighted rigid fit",
                format!("pair {i}: its uncertainty is not positive"),
            ));
        }
        let inv_sqrt = Matrix3::from_diagonal(&eig.eigenvalues.map(|v| 1.0 / v.sqrt()));
        whiten.push(eig.eigenvectors * inv_sqrt * eig.eigenvectors.transpose());
    }
    let residuals = |p: &DVector<f64>| {
        let t = pose_of(p);
        let mut out = DVector::zeros(3 * pairs.len());
        for (k, &(i, j)) in pairs.iter().enumerate() {
            let e = whiten[k] * (t * r[j] - l[i]);
            out.fixed_rows_mut::<3>(3 * k).copy_from(&e);
        }
        out
    };
    let p = levenberg_marquardt(params_of(&start), residuals);
    let rms = (residuals(&p).norm_squared() / (3 * pairs.len()) as f64).sqrt();
    Ok((pose_of(&p), rms))
}
