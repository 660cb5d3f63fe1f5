//! A LiDAR beam inside a metal trihedral corner reflector. Its faces are mirrors: the beam
//! leaves after one or two bounces in some other direction (no return), or after three bounces
//! exactly reversed, towards the sensor. The three reflections compose to a point reflection
//! through the apex, so every beam that closes the triple bounce travels the same round trip as
//! one reflected at the apex: the LiDAR measures the apex's range over the whole reflecting
//! aperture, with a return far stronger than any diffuse surface gives (Livox reports
//! reflectivities 151-255 for such retroreflective targets).

use crate::bvh::{Bvh, Hit};
use crate::geometry::Geometry;
use crate::scene::Scene;
use nalgebra::{Point3, Vector3};

/// The reflectivity a retroreflected return reports, on the Livox scale (diffuse surfaces
/// give 0-150).
pub const RETRO_REFLECTIVITY: f32 = 220.0;

/// Beams leaving within this angle of the reversed incoming beam reach the receiver, radians.
const RETURN_COS: f64 = 0.999_999;

/// Per object of `geometry`: whether it is a mirror, that is a corner reflector of a `metal`
/// class material.
pub fn mirrors(scene: &Scene, geometry: &Geometry) -> Vec<bool> {
    geometry
        .objects
        .iter()
        .map(|o| {
            o.kind == "corner_reflector"
                && scene
                    .materials
                    .iter()
                    .any(|m| m.id == o.material && m.class == "metal")
        })
        .collect()
}

/// Follows the beam from `origin` along unit `dir`, whose first hit `first` lies on a mirror
/// (`mirror(object)`), through up to three specular bounces among mirrors. The range the LiDAR
/// measures (half the round trip) when the beam leaves reversed; `None` when it escapes
/// elsewhere or meets a non-mirror surface.
pub fn retro_range(
    bvh: &Bvh,
    origin: &Point3<f64>,
    dir: &Vector3<f64>,
    first: &Hit,
    mirror: impl Fn(u32) -> bool,
) -> Option<f64> {
    let (mut hit, mut d, mut path) = (*first, *dir, first.t);
    for bounce in 1..=3 {
        d -= 2.0 * d.dot(&hit.normal) * hit.normal;
        match bvh.cast(&hit.point, &d, 1.0) {
            Some(next) if bounce < 3 && mirror(next.object) => {
                path += next.t;
                hit = next;
            }
            Some(_) => return None,
            // Out of the reflector: back along the beam, the way home is the projection of the
            // exit point on the beam.
            None => {
                return (d.dot(&-dir) > RETURN_COS)
                    .then(|| 0.5 * (path + (hit.point - origin).dot(dir)));
            }
        }
    }
    None
}
