//! Tests of `fusemap_lidar_camera::dlt` (src/dlt.rs).

use fusemap_core::Pose;
use fusemap_lidar_camera::Pair;
use fusemap_lidar_camera::dlt::*;
use nalgebra::{Matrix3, Point2, Point3, Rotation3, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

pub fn truth() -> (Matrix3<f64>, Pose) {
    let k = Matrix3::new(900.0, 0.5, 640.0, 0.0, 905.0, 360.0, 0.0, 0.0, 1.0);
    // LiDAR x forward, camera z forward: a rotation of the axes plus a few degrees.
    let axes = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        Matrix3::new(0.0, -1.0, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0),
    ));
    let tweak = UnitQuaternion::from_euler_angles(0.03, -0.02, 0.05);
    (
        k,
        Pose::from_parts(Translation3::new(0.06, -0.04, 0.1), tweak * axes),
    )
}

pub fn pairs(n: usize, noise_px: f64, seed: u64) -> Vec<Pair> {
    let (k, pose) = truth();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let noise = Normal::new(0.0, noise_px.max(1e-12)).unwrap();
    (0..n)
        .map(|_| {
            let x = Point3::new(
                rng.gen_range(2.0..8.0),
                rng.gen_range(-2.0..2.0),
                rng.gen_range(-1.0..1.5),
            );
            let c = pose * x;
            let h = k * c.coords;
            let px = Point2::new(
                h.x / h.z + noise.sample(&mut rng),
                h.y / h.z + noise.sample(&mut rng),
            );
            Pair {
                point: x,
                pixel: px,
            }
        })
        .collect()
}

#[test]
fn exact_pairs_give_back_the_camera() {
    let (k, pose) = truth();
    let d = dlt(&pairs(12, 0.0, 1)).unwrap();
    assert!((d.k - k).abs().max() < 1e-6, "{}", d.k);
    assert!((d.pose.translation.vector - pose.translation.vector).norm() < 1e-9);
    assert!(d.pose.rotation.angle_to(&pose.rotation) < 1e-9);
}

#[test]
fn too_few_coplanar_and_nan_pairs_are_refused() {
    let p = pairs(12, 0.0, 2);
    assert!(dlt(&p[..5]).unwrap_err().to_string().contains("at least 6"));
    let mut flat = p.clone();
    for q in &mut flat {
        q.point.z = 0.3;
    }
    assert!(dlt(&flat).unwrap_err().to_string().contains("coplanar"));
    let mut bad = p;
    bad[3].pixel.x = f64::NAN;
    assert!(dlt(&bad).unwrap_err().to_string().contains("pair 3"));
}

#[test]
fn rq_factors_upper_triangular_times_rotation() {
    let m = Matrix3::new(2.0, 1.0, 0.5, 0.3, 3.0, 0.2, 0.1, 0.4, 1.0);
    let (k, r) = rq(&m);
    assert!((k * r - m).abs().max() < 1e-12);
    assert!(k[(1, 0)].abs() < 1e-12 && k[(2, 0)].abs() < 1e-12 && k[(2, 1)].abs() < 1e-12);
    assert!((r * r.transpose() - Matrix3::identity()).abs().max() < 1e-12);
}
