//! Seed 000's workbench calibration set: a metal cylinder moved over a grid on a 40 x 60 cm
//! table, an overhead camera that locates the marker on its top (about 1 mm noise) and five
//! fixed markers on the table, and a 2 TX x 4 RX radar at table level whose location estimates
//! carry a smooth systematic distortion plus centimetre noise.
//!
//! The radar's error model, in the radar frame: an affine part (anisotropic scale and shear,
//! which a similarity cannot absorb) plus a smooth nonlinear warp (which an affine map cannot
//! absorb) plus isotropic Gaussian noise:
//! `x_hat = A x + b + w(x) + n`, `w(x) = a (sin(2 pi x / L), sin(2 pi y / L + 1) cos(pi x / L))`.
//! So similarity < affine < thin-plate spline in accuracy, as the paper found.

use crate::scene::{WorkbenchDef, body_to_optical};
use fusemap_core::Pose;
use nalgebra::{Matrix2, Point3, Vector2, Vector3};
use rand::Rng;
use rand_distr::Distribution;

/// Amplitude of the nonlinear warp, metres, and its wavelength.
const WARP_M: f64 = 0.012;
const WARP_WAVELENGTH_M: f64 = 0.5;

/// The simulated measurements of one target position.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// True cylinder centre on the table, table frame (z = 0), metres.
    pub truth: Point3<f64>,
    /// The marker on the cylinder top seen by the camera, camera optical frame, with noise.
    pub camera_marker: Point3<f64>,
    /// The radar's 2D location estimate, radar frame (x forward, y left), with distortion and
    /// noise.
    pub radar: Vector2<f64>,
}

/// The whole set.
#[derive(Debug, Clone)]
pub struct Workbench {
    pub targets: Vec<Target>,
    /// The five fixed table markers: truth (table frame) and as the camera sees them.
    pub surface_markers: Vec<(Point3<f64>, Point3<f64>)>,
    pub t_table_radar: Pose,
    /// `T_table_camera`, camera in its optical frame.
    pub t_table_camera: Pose,
}

/// The affine part of the radar's error.
pub fn affine() -> (Matrix2<f64>, Vector2<f64>) {
    (
        Matrix2::new(1.10, 0.05, -0.02, 0.92),
        Vector2::new(0.015, -0.01),
    )
}

/// The distortion-free map from truth to the radar's estimate, before noise: `A x + b + w(x)`.
pub fn radar_distortion(x: &Vector2<f64>) -> Vector2<f64> {
    let (a, b) = affine();
    let k = 2.0 * std::f64::consts::PI / WARP_WAVELENGTH_M;
    let w = Vector2::new(
        (k * x.x).sin(),
        (k * x.y + 1.0).sin() * (0.5 * k * x.x).cos(),
    ) * WARP_M;
    a * x + b + w
}

/// Generates the set.
pub fn generate(def: &WorkbenchDef, rng: &mut impl Rng) -> Workbench {
    let [cols, rows] = def.grid;
    let marker = crate::noise::gaussian(def.marker_noise_m);
    let radar_noise = crate::noise::gaussian(def.radar_noise_m);
    let t_table_radar = def.radar.pose();
    let t_table_camera = def.camera.pose() * body_to_optical();
    let (t_radar_table, t_camera_table) = (t_table_radar.inverse(), t_table_camera.inverse());
    let jitter = |rng: &mut dyn rand::RngCore| {
        Vector3::new(marker.sample(rng), marker.sample(rng), marker.sample(rng))
    };
    let margin = 2.0 * def.cylinder_radius;
    let step = |n: u32, size: f64| {
        if n > 1 {
            (size - 2.0 * margin) / f64::from(n - 1)
        } else {
            0.0
        }
    };
    let (dx, dy) = (step(cols, def.table[0]), step(rows, def.table[1]));
    let mut targets = Vec::new();
    'grid: for r in 0..rows {
        for c in 0..cols {
            if targets.len() as u32 >= def.targets {
                break 'grid;
            }
            let truth = Point3::new(margin + f64::from(c) * dx, margin + f64::from(r) * dy, 0.0);
            let top = truth + Vector3::z() * def.cylinder_height;
            let camera_marker = t_camera_table * top + jitter(rng);
            let in_radar = t_radar_table * truth;
            let d = radar_distortion(&Vector2::new(in_radar.x, in_radar.y));
            let radar = d + Vector2::new(radar_noise.sample(rng), radar_noise.sample(rng));
            targets.push(Target {
                truth,
                camera_marker,
                radar,
            });
        }
    }
    let [w, l] = def.table;
    let surface_markers = [
        [0.02, 0.02],
        [w - 0.02, 0.02],
        [w - 0.02, l - 0.02],
        [0.02, l - 0.02],
        [w / 2.0, l / 2.0],
    ]
    .iter()
    .map(|&[x, y]| {
        let p = Point3::new(x, y, 0.0);
        (p, t_camera_table * p + jitter(rng))
    })
    .collect();
    Workbench {
        targets,
        surface_markers,
        t_table_radar,
        t_table_camera,
    }
}
