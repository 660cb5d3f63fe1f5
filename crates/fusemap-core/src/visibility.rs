//! Which points a camera sees: every point is moved into the camera frame, projected with the
//! camera model, and kept where it is the surface the camera sees at that pixel. Visibility
//! comes from a z-buffer of the points themselves: each pixel keeps the nearest depth of the
//! points that project into it or its 8 neighbours (points are sparser than pixels), and a
//! point further than that by more than `tolerance_m + relative x depth` is hidden. Used to
//! carry material labels and colours from images onto map points.

use crate::Pose;
use crate::camera::CameraModel;
use nalgebra::Point3;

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

/// What the camera makes of one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Seen {
    /// Behind the camera or outside the image.
    Outside,
    /// Behind a nearer surface.
    Hidden,
    /// Seen at this pixel `(x, y)`.
    At(usize, usize),
}

/// What `camera` at `t_camera_points` makes of each of `positions`.
pub fn visible_pixels(
    positions: &[[f32; 3]],
    t_camera_points: &Pose,
    camera: &CameraModel,
    visibility: Visibility,
) -> Vec<Seen> {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let hits: Vec<Option<(usize, usize, f64)>> = positions
        .iter()
        .map(|p| {
            let q =
                t_camera_points * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            let px = camera.project(&q)?;
            camera
                .contains(&px)
                .then(|| (px.x as usize, px.y as usize, q.z))
        })
        .collect();
    let mut depth = vec![f64::INFINITY; w * h];
    for &(x, y, z) in hits.iter().flatten() {
        for ny in y.saturating_sub(1)..(y + 2).min(h) {
            for nx in x.saturating_sub(1)..(x + 2).min(w) {
                let d = &mut depth[ny * w + nx];
                *d = d.min(z);
            }
        }
    }
    hits.iter()
        .map(|hit| match *hit {
            None => Seen::Outside,
            Some((x, y, z)) => {
                let front = depth[y * w + x];
                if z > front + visibility.tolerance_m + visibility.relative * front {
                    Seen::Hidden
                } else {
                    Seen::At(x, y)
                }
            }
        })
        .collect()
}
