//! Labels onto the map: each map point the multispectral camera sees (by the z-buffer of
//! [`fusemap_core::visibility`]) takes the material and confidence of its pixel; hidden points
//! and points outside the image keep their label, as do points the camera sees too obliquely
//! ([`MAX_INCIDENCE_DEG`]).

use fusemap_core::camera::CameraModel;
use fusemap_core::plugin::MaterialImage;
use fusemap_core::visibility::{Seen, Visibility, visible_pixels};
use fusemap_core::{CoreError, MapPoints, Pose, Result};
use nalgebra::{Point3, Vector3};
use serde::Serialize;

/// What happened to the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LabelStats {
    pub points: usize,
    pub outside: usize,
    pub occluded: usize,
    /// Seen, but more than the incidence limit off their normal: left as they were.
    pub oblique: usize,
    /// Seen by the camera and labelled (the pixel's material may be 0, unknown).
    pub labelled: usize,
}

/// The default incidence limit of [`label_points`], degrees. A surface seen at incidence
/// `theta` returns `cos(theta)` of the light it would square on (the white reference, held in
/// its place, dims alike, so the calibrated reflectance is unbiased but noisier) and spreads a
/// pixel's footprint `1 / cos(theta)` along the line of sight (3.9x at 75 degrees). On
/// `room-small` the table top, seen at 71-77 degrees, is where the classifier errs: a strip
/// along its far edge, at 77 degrees, was labelled paint.
pub const MAX_INCIDENCE_DEG: f64 = 75.0;

/// Writes the labels of `labels` (an image of the camera `camera`) onto the visible points.
/// Where the points have normals, a point whose normal lies more than `max_incidence_deg`
/// from its line of sight to the camera keeps what it had (see [`MAX_INCIDENCE_DEG`]; 90
/// turns the check off).
pub fn label_points(
    points: &mut MapPoints,
    t_camera_map: &Pose,
    camera: &CameraModel,
    labels: &MaterialImage,
    visibility: Visibility,
    max_incidence_deg: f64,
) -> Result<LabelStats> {
    let (w, h) = (camera.width as usize, camera.height as usize);
    if labels.width != w || labels.height != h {
        return Err(CoreError::invalid(
            "material labels",
            format!(
                "the label image is {} x {} but the camera {w} x {h}",
                labels.width, labels.height
            ),
        ));
    }
    let seen = visible_pixels(points.positions(), t_camera_map, camera, visibility);
    let mut stats = LabelStats {
        points: seen.len(),
        ..Default::default()
    };
    let mut material = points.material().to_vec();
    let mut confidence = points.confidence().to_vec();
    let camera_centre = t_camera_map.inverse() * Point3::origin();
    let min_cos = max_incidence_deg.to_radians().cos();
    let oblique = |i: usize| {
        let Some(n) = points.normals() else {
            return false;
        };
        let p = Point3::from(points.positions()[i].map(f64::from));
        let n = Vector3::from(n[i].map(f64::from));
        (camera_centre - p)
            .try_normalize(1e-9)
            .is_some_and(|d| n.dot(&d).abs() < min_cos)
    };
    for (i, s) in seen.iter().enumerate() {
        match *s {
            Seen::Outside => stats.outside += 1,
            Seen::Hidden => stats.occluded += 1,
            Seen::At(..) if oblique(i) => stats.oblique += 1,
            Seen::At(x, y) => {
                stats.labelled += 1;
                material[i] = labels.labels[y * w + x];
                confidence[i] = labels.confidence[y * w + x];
            }
        }
    }
    points.material_mut().copy_from_slice(&material);
    points.confidence_mut().copy_from_slice(&confidence);
    Ok(stats)
}
