//! Labels onto the map: each map point the multispectral camera sees (by the z-buffer of
//! [`fusemap_core::visibility`]) takes the material and confidence of its pixel; hidden points
//! and points outside the image keep their label.

use fusemap_core::camera::CameraModel;
use fusemap_core::plugin::MaterialImage;
use fusemap_core::visibility::{Seen, Visibility, visible_pixels};
use fusemap_core::{CoreError, MapPoints, Pose, Result};
use serde::Serialize;

/// What happened to the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LabelStats {
    pub points: usize,
    pub outside: usize,
    pub occluded: usize,
    /// Seen by the camera and labelled (the pixel's material may be 0, unknown).
    pub labelled: usize,
}

/// Writes the labels of `labels` (an image of the camera `camera`) onto the visible points.
pub fn label_points(
    points: &mut MapPoints,
    t_camera_map: &Pose,
    camera: &CameraModel,
    labels: &MaterialImage,
    visibility: Visibility,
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
    for (i, s) in seen.iter().enumerate() {
        match *s {
            Seen::Outside => stats.outside += 1,
            Seen::Hidden => stats.occluded += 1,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seen_points_take_their_pixel_and_sizes_must_agree() {
        let camera = CameraModel {
            width: 4,
            height: 3,
            fx: 4.0,
            fy: 4.0,
            cx: 2.0,
            cy: 1.5,
            distortion: [0.0; 5],
        };
        let mut points =
            MapPoints::from_positions(vec![[0.0, 0.0, 2.0], [0.0, 0.0, 5.0], [9.0, 0.0, 1.0]], "t")
                .unwrap();
        let labels = MaterialImage {
            width: 4,
            height: 3,
            labels: (0..12).collect(),
            confidence: vec![0.5; 12],
        };
        let stats = label_points(
            &mut points,
            &Pose::identity(),
            &camera,
            &labels,
            Visibility::default(),
        )
        .unwrap();
        assert_eq!((stats.labelled, stats.occluded, stats.outside), (1, 1, 1));
        // (0, 0, 2) projects to pixel (2, 1).
        assert_eq!(points.material(), &[6, 0, 0]);
        let wrong = MaterialImage { width: 3, ..labels };
        assert!(
            label_points(
                &mut points,
                &Pose::identity(),
                &camera,
                &wrong,
                Visibility::default()
            )
            .is_err()
        );
    }
}
