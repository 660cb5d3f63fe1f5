//! The map against the dataset's ground truth (the scene file it was simulated from and the
//! true head pose of the first station): each point's distance to the nearest true surface,
//! and the true material of each point, read off the first surface the ray from its station's
//! LiDAR through the point meets (what that beam hit). A real recording has no scene file, and
//! the job then reports no truth figures.

use crate::{PipelineError, Result};
use fusemap_core::Pose;
use fusemap_io::manifest::DatasetManifest;
use fusemap_sim::bvh::Bvh;
use fusemap_sim::geometry::{Geometry, Triangle};
use fusemap_sim::scene::Scene;
use nalgebra::Point3;
use rayon::prelude::*;
use std::path::Path;

/// Points the surface distance is measured on, at most (an even stride through the map).
const DISTANCE_SAMPLES: usize = 200_000;

/// The true scene, in the map frame.
pub struct Truth {
    geometry: Geometry,
    bvh: Bvh,
    t_world_map: Pose,
}

impl Truth {
    /// The dataset's truth, when it has a scene file and the true head poses; `stamp_ns` is
    /// the first station's.
    pub fn of_dataset(root: &Path, m: &DatasetManifest, stamp_ns: u64) -> Result<Option<Self>> {
        let (Some(scene), Some(heads)) = (&m.scene, m.truth.get("head_poses")) else {
            return Ok(None);
        };
        let scene = Scene::load(&root.join(scene))
            .map_err(|e| PipelineError::Invalid(format!("truth scene: {e}")))?;
        let heads = fusemap_io::tum::read_tum(&root.join(heads))?;
        let t_world_map = heads
            .interpolate(stamp_ns)
            .map_err(|e| PipelineError::Invalid(format!("truth head pose at {stamp_ns}: {e}")))?;
        let geometry = Geometry::of_scene(&scene);
        let bvh = Bvh::new(&geometry);
        Ok(Some(Truth {
            geometry,
            bvh,
            t_world_map,
        }))
    }

    /// RMS distance of `points` (map frame) to the nearest true surface, metres, over an even
    /// sample of at most 200,000 of them; `None` for no points.
    pub fn rms_surface_distance(&self, points: &[[f32; 3]]) -> Option<f64> {
        let stride = points.len().div_ceil(DISTANCE_SAMPLES).max(1);
        let squared: Vec<f64> = points
            .par_iter()
            .step_by(stride)
            .map(|p| {
                let w = self.t_world_map * Point3::from(p.map(f64::from));
                self.geometry
                    .triangles
                    .iter()
                    .map(|t| (closest_on_triangle(&w, t) - w).norm_squared())
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        (!squared.is_empty()).then(|| (squared.iter().sum::<f64>() / squared.len() as f64).sqrt())
    }

    /// The true material of each point: the first surface the ray from `origin(i)` (the
    /// point's sensor, map frame) through it meets, up to 0.1 m past it; 0 when it meets none.
    pub fn materials(
        &self,
        points: &[[f32; 3]],
        origin: impl Fn(usize) -> Point3<f64> + Sync,
    ) -> Vec<u16> {
        points
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let o = self.t_world_map * origin(i);
                let w = self.t_world_map * Point3::from(p.map(f64::from));
                let d = w - o;
                let Some(dir) = d.try_normalize(1e-9) else {
                    return 0;
                };
                self.bvh
                    .cast(&o, &dir, d.norm() + 0.1)
                    .map_or(0, |h| h.material)
            })
            .collect()
    }
}

/// The point of triangle `t` nearest to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
pub fn closest_on_triangle(p: &Point3<f64>, t: &Triangle) -> Point3<f64> {
    let [a, b, c] = t.v;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}
