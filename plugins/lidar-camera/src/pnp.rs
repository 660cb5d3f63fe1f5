//! The extrinsic when the intrinsics are known (PnP): a linear start, the DLT on normalised,
//! undistorted image coordinates (`[R | t]` up to scale, `R` projected onto the rotations by
//! SVD), refined by Levenberg-Marquardt on the pixel reprojection error over the pose
//! (rotation vector and translation); inside
//! RANSAC (minimal samples of 6 pairs) so wrong pairs do not pull the fit.

use crate::Pair;
use crate::dlt::dlt;
use fusemap_core::camera::CameraModel;
use fusemap_core::least_squares::levenberg_marquardt;
use fusemap_core::pose_vector::{params_of, pose_of};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{DVector, Matrix3, Point2, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand::seq::index::sample;

/// RANSAC settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ransac {
    pub iterations: usize,
    /// A pair is an inlier within this reprojection error, pixels.
    pub threshold_px: f64,
    pub seed: u64,
}

impl Default for Ransac {
    fn default() -> Self {
        Ransac {
            iterations: 200,
            threshold_px: 4.0,
            seed: 1,
        }
    }
}

/// A PnP result: `T_camera_lidar` and which pairs it explains.
#[derive(Debug, Clone, PartialEq)]
pub struct PnpFit {
    pub pose: Pose,
    pub inliers: Vec<bool>,
}

/// Reprojection residuals `(u - u_obs, v - v_obs)` of every pair; a point behind the camera
/// costs a large constant.
fn residuals(camera: &CameraModel, pose: &Pose, pairs: &[Pair]) -> DVector<f64> {
    let mut r = DVector::zeros(2 * pairs.len());
    for (i, p) in pairs.iter().enumerate() {
        match camera.project(&(pose * p.point)) {
            Some(px) => {
                r[2 * i] = px.x - p.pixel.x;
                r[2 * i + 1] = px.y - p.pixel.y;
            }
            None => {
                r[2 * i] = 1e4;
                r[2 * i + 1] = 1e4;
            }
        }
    }
    r
}

/// Levenberg-Marquardt on the reprojection error, from `start`.
pub fn refine(camera: &CameraModel, start: Pose, pairs: &[Pair]) -> Pose {
    let p = levenberg_marquardt(params_of(&start), |p| residuals(camera, &pose_of(p), pairs));
    pose_of(&p)
}

/// The linear start: DLT on normalised undistorted coordinates, `[R | t]` up to scale.
pub fn linear(camera: &CameraModel, pairs: &[Pair]) -> Result<Pose> {
    let normalised: Vec<Pair> = pairs
        .iter()
        .map(|p| {
            let (x, y) = camera.unproject(&p.pixel);
            Pair {
                point: p.point,
                pixel: Point2::new(x, y),
            }
        })
        .collect();
    let fit = dlt(&normalised)?;
    // P = K [R | t] with K close to the identity here; the rotation part of K^-1 P is
    // projected onto SO(3).
    let m: Matrix3<f64> = fit.p.fixed_view::<3, 3>(0, 0).into_owned();
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.unwrap_or_default(), svd.v_t.unwrap_or_default());
    let mut r = u * v_t;
    if r.determinant() < 0.0 {
        r = -r;
    }
    let scale = svd.singular_values.mean();
    let t = fit.p.column(3) / scale;
    Ok(Pose::from_parts(
        Translation3::from(Vector3::new(t[0], t[1], t[2])),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    ))
}

/// PnP with RANSAC: the best linear fit of random 6-pair samples by inlier count, refined on
/// its inliers. With `initial`, it is tried too (a hand-measured extrinsic, which also covers
/// pairs on one plane, where the linear start is degenerate).
pub fn pnp(
    camera: &CameraModel,
    pairs: &[Pair],
    initial: Option<Pose>,
    ransac: Ransac,
) -> Result<PnpFit> {
    if pairs.len() < 6 {
        return Err(CoreError::invalid(
            "PnP",
            format!("{} point pairs; at least 6 are needed", pairs.len()),
        ));
    }
    let inliers_of = |pose: &Pose| -> Vec<bool> {
        let r = residuals(camera, pose, pairs);
        (0..pairs.len())
            .map(|i| r[2 * i].hypot(r[2 * i + 1]) <= ransac.threshold_px)
            .collect()
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(ransac.seed);
    let mut best: Option<(usize, Pose)> = None;
    let mut consider = |pose: Pose| {
        let pose = refine(camera, pose, pairs);
        let n = inliers_of(&pose).iter().filter(|&&b| b).count();
        if best.as_ref().is_none_or(|(m, _)| n > *m) {
            best = Some((n, pose));
        }
    };
    if let Some(p) = initial {
        consider(p);
    }
    for _ in 0..ransac.iterations {
        let pick: Vec<Pair> = sample(&mut rng, pairs.len(), 6)
            .iter()
            .map(|i| pairs[i])
            .collect();
        if let Ok(pose) = linear(camera, &pick) {
            let n = inliers_of(&pose).iter().filter(|&&b| b).count();
            if best.as_ref().is_none_or(|(m, _)| n > *m) {
                best = Some((n, pose));
            }
        }
    }
    let (n, pose) = best.ok_or_else(|| {
        CoreError::invalid(
            "PnP",
            "no sample gave a camera: the pairs may be coplanar; give an initial extrinsic",
        )
    })?;
    if n < 6 {
        return Err(CoreError::invalid(
            "PnP",
            format!(
                "only {n} pairs agree with any fit within {} px",
                ransac.threshold_px
            ),
        ));
    }
    let mask = inliers_of(&pose);
    let good: Vec<Pair> = pairs
        .iter()
        .zip(&mask)
        .filter(|(_, m)| **m)
        .map(|(p, _)| *p)
        .collect();
    let pose = refine(camera, pose, &good);
    Ok(PnpFit {
        inliers: inliers_of(&pose),
        pose,
    })
}
