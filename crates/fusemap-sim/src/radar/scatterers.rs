//! Point scatterers for the radar: scene surfaces sampled at a spacing tied to the resolution
//! cell, each with a backscatter amplitude from its material and incidence and a random phase
//! (speckle); corner reflectors as strong point targets; moving targets (people) with a
//! velocity. Visibility from the radar is checked by ray casting.

use crate::bvh::Bvh;
use crate::geometry::Geometry;
use crate::radar_material::P2040;
use crate::scene::Scene;
use nalgebra::{Point3, Vector3};
use rand::Rng;

/// One point scatterer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scatterer {
    pub position: Point3<f64>,
    /// Unit surface normal (zero for point targets, which scatter in every direction).
    pub normal: Vector3<f64>,
    /// Radar cross section at normal incidence over the patch it stands for, m^2.
    pub rcs: f64,
    /// RMS surface slope of the patch's material (sets how fast the return falls with incidence).
    pub slope: f64,
    /// Speckle phase, radians.
    pub phase: f64,
    /// Velocity in the map frame, m/s.
    pub velocity: Vector3<f64>,
    /// Material id (0 for point targets without one).
    pub material: u16,
    /// For corner reflectors: the opening direction (the return falls off away from it).
    pub boresight: Option<Vector3<f64>>,
}

impl Scatterer {
    /// Radar cross section seen from `radar`: for surfaces a Gaussian-slope (Kirchhoff,
    /// geometric-optics) backscatter `sigma0(theta) = R0 exp(-tan^2 theta / 2 s^2) / (2 s^2 cos^4 theta)`
    /// plus a small diffuse floor `0.02 R0 cos^2 theta`, times the patch area (folded into
    /// `rcs`); for corner reflectors `sigma cos^2` of the angle off boresight, zero past 45
    /// degrees; other point targets are isotropic.
    pub fn rcs_towards(&self, radar: &Point3<f64>) -> f64 {
        let to_radar = (radar - self.position).normalize();
        if let Some(b) = self.boresight {
            let c = b.dot(&to_radar);
            return if c > std::f64::consts::FRAC_1_SQRT_2 {
                self.rcs * c * c
            } else {
                0.0
            };
        }
        if self.normal.norm() == 0.0 {
            return self.rcs;
        }
        let cos = self.normal.dot(&to_radar);
        if cos <= 0.0 {
            return 0.0;
        }
        let tan2 = (1.0 - cos * cos) / (cos * cos);
        let s2 = self.slope * self.slope;
        self.rcs * ((-tan2 / (2.0 * s2)).exp() / (2.0 * s2 * cos.powi(4)) + 0.02 * cos * cos)
    }
}

/// RMS slope from RMS roughness `h` at wavenumber `k`: smooth surfaces (metal, glass) reflect in
/// a narrow lobe, rough ones (cement) lose intensity more slowly with incidence:
/// `s = 0.08 + 0.25 min(1, k h)`.
pub fn slope(roughness_m: f64, wavelength_m: f64) -> f64 {
    let k = 2.0 * std::f64::consts::PI / wavelength_m;
    0.08 + 0.25 * (k * roughness_m).min(1.0)
}

/// Radar cross section of a triangular trihedral of edge `a`: `4 pi a^4 / (3 lambda^2)`.
pub fn trihedral_rcs(edge: f64, wavelength: f64) -> f64 {
    4.0 * std::f64::consts::PI * edge.powi(4) / (3.0 * wavelength * wavelength)
}

/// Samples the scene's surfaces (except chessboards) every `spacing` metres, within
/// `max_range` of `near`, and adds corner reflectors.
pub fn of_scene(
    scene: &Scene,
    geometry: &Geometry,
    near: &Point3<f64>,
    max_range: f64,
    spacing: f64,
    frequency_hz: f64,
    rng: &mut impl Rng,
) -> Vec<Scatterer> {
    let wavelength = fusemap_core::radar::SPEED_OF_LIGHT / frequency_hz;
    let mut out = Vec::new();
    for tri in &geometry.triangles {
        let Some(m) = scene.materials.iter().find(|m| m.id == tri.material) else {
            continue;
        };
        let radar = m
            .radar
            .as_deref()
            .and_then(P2040::named)
            .unwrap_or(P2040::CONCRETE);
        let r0 = radar.normal_reflectance(frequency_hz / 1e9);
        let s = slope(m.roughness_mm * 1e-3, wavelength);
        let (a, b, c) = (tri.v[0], tri.v[1], tri.v[2]);
        let (e1, e2) = (b - a, c - a);
        let area = 0.5 * e1.cross(&e2).norm();
        if area == 0.0 {
            continue;
        }
        // Uniform points on the triangle, about one per spacing^2.
        let n = ((area / (spacing * spacing)).round() as usize).max(1);
        let cell = area / n as f64;
        let normal = tri.normal();
        for _ in 0..n {
            let (mut u, mut v): (f64, f64) = (rng.r#gen(), rng.r#gen());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let p = a + e1 * u + e2 * v;
            let phase = rng.gen_range(0.0..std::f64::consts::TAU);
            if (p - near).norm() > max_range {
                continue;
            }
            out.push(Scatterer {
                position: p,
                normal,
                rcs: r0 * cell,
                slope: s,
                phase,
                velocity: Vector3::zeros(),
                material: m.id,
                boresight: None,
            });
        }
    }
    for r in &scene.corner_reflectors {
        let f = Vector3::from(r.facing).normalize();
        let id = scene.material(&r.material).map_or(0, |m| m.id);
        let phase = rng.gen_range(0.0..std::f64::consts::TAU);
        out.push(Scatterer {
            position: Point3::from(r.apex),
            normal: Vector3::zeros(),
            rcs: trihedral_rcs(r.edge, wavelength),
            slope: 0.0,
            phase,
            velocity: Vector3::zeros(),
            material: id,
            boresight: Some(f),
        });
    }
    out
}

/// The two-way amplitude factor of the path to a scatterer: 1 when the ray from the radar
/// reaches it unobstructed; 0 when metal is in the way; `(1 - R0)^2` per pass through one
/// dielectric in the way (cardboard, wood, glass); corner-reflector apexes and scatterers within
/// 2 mm of the first hit count as reached.
pub fn visibility(
    bvh: &Bvh,
    scene: &Scene,
    radar: &Point3<f64>,
    s: &Scatterer,
    frequency_hz: f64,
) -> f64 {
    let d = s.position - radar;
    let dist = d.norm();
    if dist < 1e-6 {
        return 0.0;
    }
    let dir = d / dist;
    let Some(hit) = bvh.cast(radar, &dir, dist) else {
        return 1.0;
    };
    if hit.t > dist - 2e-3
        || (s.boresight.is_some() && hit.t > dist - 0.1 && hit.material == s.material)
    {
        return 1.0;
    }
    let Some(m) = scene.materials.iter().find(|m| m.id == hit.material) else {
        return 1.0;
    };
    match m.radar.as_deref().and_then(P2040::named) {
        Some(p) if p == P2040::METAL => 0.0,
        Some(p) => (1.0 - p.normal_reflectance(frequency_hz / 1e9)).powi(2),
        None => 0.0,
    }
}
