//! The first extrinsic of seed 002 section 5.1: the DLT on LiDAR-pixel pairs (marker or
//! target corners picked in both), whose `[R | t]` then starts the edge refinement.
//!
//! The DLT is a pinhole model, so the pixels are first undistorted with the calibrated
//! camera (`x_u = K (x, y, 1)` from [`CameraModel::unproject`]). The DLT's own intrinsics are
//! a check on the pairs, not a result: a focal length far from the calibrated one means
//! mismatched or mislabelled pairs (or a rolling-shutter or time-offset problem), and the
//! pose it decomposes into is then not a starting point to trust.

use crate::Pair;
use crate::dlt::dlt;
use crate::report::{Reprojection, reprojection};
use fusemap_core::camera::CameraModel;
use fusemap_core::{Pose, Result};
use nalgebra::Point2;

/// The DLT's start and how well it agrees with the camera model.
#[derive(Debug, Clone, PartialEq)]
pub struct DltStart {
    /// `T_camera_lidar` from the DLT's decomposition.
    pub pose: Pose,
    pub pairs: usize,
    /// The DLT's focal lengths `fx, fy`, pixels, against the camera model's.
    pub focal_px: [f64; 2],
    pub camera_focal_px: [f64; 2],
    /// The pairs reprojected through the camera model at `pose`.
    pub reprojection: Reprojection,
}

impl DltStart {
    /// The larger relative difference of the DLT's focal lengths from the camera's.
    pub fn focal_disagreement(&self) -> f64 {
        (0..2)
            .map(|i| (self.focal_px[i] / self.camera_focal_px[i] - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// The DLT of `pairs` with `camera`'s distortion removed from their pixels. Fails as the DLT
/// does: fewer than 6 pairs, non-finite values, coplanar or collinear points.
pub fn dlt_start(camera: &CameraModel, pairs: &[Pair]) -> Result<DltStart> {
    let pinhole: Vec<Pair> = pairs
        .iter()
        .map(|p| {
            let (x, y) = camera.unproject(&p.pixel);
            Pair {
                point: p.point,
                pixel: Point2::new(camera.fx * x + camera.cx, camera.fy * y + camera.cy),
            }
        })
        .collect();
    let d = dlt(&pinhole)?;
    let pose = d.pose;
    Ok(DltStart {
        pose,
        pairs: pairs.len(),
        focal_px: [d.k[(0, 0)], d.k[(1, 1)]],
        camera_focal_px: [camera.fx, camera.fy],
        reprojection: reprojection(pairs, |x| camera.project(&(pose * x))),
    })
}
