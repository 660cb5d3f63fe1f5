//! Labels onto the map: every map point is moved into the multispectral camera's frame
//! (`T_camera_map`), projected with the camera model, and takes the material and confidence of
//! the pixel it lands on, provided it is the surface the camera sees there. Visibility comes
//! from a z-buffer of the points themselves: each pixel keeps the nearest depth of the points
//! that project into it or its 8 neighbours (the points are sparser than the pixels), and a
//! point further than that by more than `tolerance_m + relative x depth` is hidden. Hidden
//! points and points outside the image keep their label.

use fusemap_core::camera::CameraModel;
use fusemap_core::plugin::MaterialImage;
use fusemap_core::{CoreError, MapPoints, Pose, Result};
use nalgebra::Point3;
use serde::Serialize;

/// Occlusion tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Visibility {
    pub tolerance_m: f64,
    pub relative: f64,
}

impl Default for Visibility {
    fn default() -> Self {
        Visibility {
            tolerance_m: 0.03,
            relative: 0.02,
        }
    }
}

/// What happened to the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct LabelStats {
    pub points: usize,
    pub outside: usize,
    pub occluded: usize,
    /// Seen by the camera and labelled (the pixel's material may be 0, unknown).
    pub labelled: usize,
}

/// Which pixel each point of `positions` lands on and at what depth, in the camera frame.
fn project(
    positions: &[[f32; 3]],
    t_camera_map: &Pose,
    camera: &CameraModel,
) -> Vec<Option<(usize, usize, f64)>> {
    positions
        .iter()
        .map(|p| {
            let q = t_camera_map * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            let px = camera.project(&q)?;
            camera
                .contains(&px)
                .then(|| (px.x as usize, px.y as usize, q.z))
        })
        .collect()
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
    let hits = project(points.positions(), t_camera_map, camera);
    let mut depth = vec![f64::INFINITY; w * h];
    for &(x, y, z) in hits.iter().flatten() {
        for ny in y.saturating_sub(1)..(y + 2).min(h) {
            for nx in x.saturating_sub(1)..(x + 2).min(w) {
                let d = &mut depth[ny * w + nx];
                *d = d.min(z);
            }
        }
    }
    let mut stats = LabelStats {
        points: hits.len(),
        ..Default::default()
    };
    let mut material = points.material().to_vec();
    let mut confidence = points.confidence().to_vec();
    for (i, hit) in hits.iter().enumerate() {
        let Some((x, y, z)) = *hit else {
            stats.outside += 1;
            continue;
        };
        let front = depth[y * w + x];
        if z > front + visibility.tolerance_m + visibility.relative * front {
            stats.occluded += 1;
            continue;
        }
        stats.labelled += 1;
        material[i] = labels.labels[y * w + x];
        confidence[i] = labels.confidence[y * w + x];
    }
    points.material_mut().copy_from_slice(&material);
    points.confidence_mut().copy_from_slice(&confidence);
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wall_hides_what_is_behind_it() {
        let camera = CameraModel {
            width: 40,
            height: 30,
            fx: 40.0,
            fy: 40.0,
            cx: 20.0,
            cy: 15.0,
            distortion: [0.0; 5],
        };
        // A plate at 2 m, and one at 4 m twice its size exactly behind it (same pixels).
        let mut pos = Vec::new();
        for i in 0..60 {
            for j in 0..40 {
                let (x, y) = (-0.6 + i as f32 * 0.02, -0.4 + j as f32 * 0.02);
                pos.push([x, y, 2.0]);
                pos.push([2.0 * x, 2.0 * y, 4.0]);
            }
        }
        pos.push([100.0, 0.0, 1.0]);
        let mut points = MapPoints::from_positions(pos.clone(), "test").unwrap();
        let labels = MaterialImage {
            width: 40,
            height: 30,
            labels: vec![7; 1200],
            confidence: vec![0.8; 1200],
        };
        let stats = label_points(
            &mut points,
            &Pose::identity(),
            &camera,
            &labels,
            Visibility::default(),
        )
        .unwrap();
        assert_eq!(stats.outside, 1);
        // Every near-plate point is labelled; every far point behind the near plate is hidden.
        for (i, p) in pos.iter().enumerate() {
            if p[2] == 2.0 {
                assert_eq!(points.material()[i], 7);
            }
        }
        assert_eq!(stats.occluded, 2400);
        let wrong = MaterialImage { width: 4, ..labels };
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
