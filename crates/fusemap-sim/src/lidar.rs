//! A Livox Mid-70 class LiDAR: a circular field of view swept by a non-repetitive rosette (two
//! counter-rotating Risley prisms), Gaussian range noise, reflectivity from the surface's NIR
//! reflectance and incidence, and dropouts on dark or grazing surfaces.

use crate::bvh::Bvh;
use crate::materials::Optics;
use crate::retroreflector::{RETRO_REFLECTIVITY, retro_range};
use crate::scene::LidarDef;
use fusemap_core::{AttributeColumn, PointCloud, Pose};
use nalgebra::Vector3;
use rand::Rng;
use rand_distr::Distribution;

/// Prism rotation rates, rad/s; their ratio is irrational, so the rosette never repeats.
const PRISM_RAD_S: [f64; 2] = [
    2.0 * std::f64::consts::PI * 108.0,
    -2.0 * std::f64::consts::PI * 108.0 / 1.618_033_988_75,
];
/// Surfaces whose NIR reflectance is below this lose returns in proportion.
const DARK: f64 = 0.05;
/// No returns beyond this incidence angle, degrees.
const GRAZING_DEG: f64 = 85.0;

/// Beam direction at time `t` in the LiDAR frame (x forward): the two prism deflections add to
/// `d = (h / 2) (cos w1 t + cos w2 t, sin w1 t + sin w2 t)`, `|d| <= h` the half field of view;
/// the beam is `(cos |d|, sin |d| dx / |d|, sin |d| dy / |d|)`.
pub fn rosette(t: f64, half_fov: f64) -> Vector3<f64> {
    let (a, b) = (PRISM_RAD_S[0] * t, PRISM_RAD_S[1] * t);
    let (dx, dy) = (
        0.5 * half_fov * (a.cos() + b.cos()),
        0.5 * half_fov * (a.sin() + b.sin()),
    );
    let theta = (dx * dx + dy * dy).sqrt();
    if theta < 1e-12 {
        return Vector3::x();
    }
    Vector3::new(
        theta.cos(),
        theta.sin() * dx / theta,
        theta.sin() * dy / theta,
    )
}

/// One scan from `T_map_lidar`: points in the LiDAR frame with an `intensity` column (Livox
/// reflectivity scale: 0-150 for diffuse 0-100 %, `150 rho cos(theta)`), stamped `stamp_ns`.
/// Objects flagged in `mirrors` (metal corner reflectors) return only beams that they
/// retroreflect, at the apex's range and [`RETRO_REFLECTIVITY`].
pub fn scan(
    bvh: &Bvh,
    optics: &Optics,
    mirrors: &[bool],
    def: &LidarDef,
    t_map_lidar: &Pose,
    stamp_ns: u64,
    rng: &mut impl Rng,
) -> PointCloud {
    let n = (def.points_per_second * def.scan_seconds).round() as usize;
    let half = (def.fov_deg / 2.0).to_radians();
    let noise = crate::noise::gaussian(def.range_noise_m);
    let origin = t_map_lidar * nalgebra::Point3::origin();
    let mut positions = Vec::with_capacity(n);
    let mut intensity = Vec::with_capacity(n);
    for i in 0..n {
        let d_lidar = rosette(i as f64 / def.points_per_second, half);
        let d_map = t_map_lidar.rotation * d_lidar;
        let Some(hit) = bvh.cast(&origin, &d_map, def.max_range_m) else {
            continue;
        };
        let cos = hit.normal.dot(&-d_map).clamp(0.0, 1.0);
        let rho = optics.nir(hit.object, &hit.point);
        let grazing = cos < GRAZING_DEG.to_radians().cos();
        let dark = rng.r#gen::<f64>() > (rho / DARK).min(1.0);
        // Draw the noise for every return so the random stream does not depend on dropouts.
        let jitter = noise.sample(rng);
        if mirrors.get(hit.object as usize) == Some(&true) {
            let mirror = |o: u32| mirrors.get(o as usize) == Some(&true);
            if let Some(r) = retro_range(bvh, &origin, &d_map, &hit, mirror) {
                let p = d_lidar * (r + jitter);
                positions.push([p.x as f32, p.y as f32, p.z as f32]);
                intensity.push(RETRO_REFLECTIVITY);
            }
            continue;
        }
        let r = hit.t + jitter;
        if grazing || dark {
            continue;
        }
        let p = d_lidar * r;
        positions.push([p.x as f32, p.y as f32, p.z as f32]);
        intensity.push((150.0 * rho * cos).clamp(0.0, 255.0) as f32);
    }
    let mut cloud = PointCloud::new(positions, "lidar", stamp_ns);
    // Lengths agree by construction.
    let _ = cloud.add_column("intensity", AttributeColumn::F32(intensity));
    cloud
}
