//! Tests of `fusemap_radar_lidar::lidar_reflectors` (src/lidar_reflectors.rs).

use fusemap_radar_lidar::lidar_reflectors::*;
use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// A wall 2 m ahead, and one retroreflector at `apex` whose returns (over a 4 cm
/// aperture) lie at the apex's range along their beams, with 2 cm range noise.
fn scene(apex: Point3<f64>, n: usize) -> (Vec<Point3<f64>>, Vec<f32>) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let mut points = Vec::new();
    let mut intensity = Vec::new();
    for _ in 0..5000 {
        let (y, z): (f64, f64) = (rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let d = Vector3::new(2.0, y, z).normalize();
        points.push(Point3::from(d * (2.0 / d.x + noise.sample(&mut rng))));
        intensity.push(60.0);
    }
    let axis = apex.coords.normalize();
    let (u, v) = (axis.cross(&Vector3::z()).normalize(), Vector3::z());
    for _ in 0..n {
        let q = apex.coords + u * rng.gen_range(-0.02..0.02) + v * rng.gen_range(-0.02..0.02);
        let d = q.normalize();
        points.push(Point3::from(
            d * (apex.coords.dot(&d) + noise.sample(&mut rng)),
        ));
        intensity.push(220.0);
    }
    (points, intensity)
}

#[test]
fn a_retroreflector_gives_its_apex_to_the_range_noise_over_root_n() {
    let apex = Point3::new(1.6, 0.3, -0.2);
    let (points, intensity) = scene(apex, 400);
    let found = lidar_reflectors(&points, &intensity, &ReflectorSettings::default()).unwrap();
    assert_eq!(found.len(), 1, "{found:?}");
    let r = found[0];
    assert_eq!(r.method, ApexMethod::Retro);
    // 2 cm / sqrt(400) = 1 mm along the beam; the lateral mean is tighter still.
    assert!((r.sigma.along_m - 0.001).abs() < 0.0003, "{:?}", r.sigma);
    // The 4 cm aperture's width over 400.
    assert!((r.sigma.across_m - 0.0001).abs() < 0.00005, "{:?}", r.sigma);
    assert!((r.apex - apex).norm() < 3.0 * 0.001, "{:?}", r.apex - apex);
}

#[test]
fn three_perpendicular_faces_give_their_corner() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let noise = Normal::new(0.0, 0.002).unwrap();
    let apex = Point3::new(1.5, -0.2, 0.1);
    // A triad turned away from the axes.
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 0.8);
    let axes = [r * Vector3::x(), r * Vector3::y(), r * Vector3::z()];
    let mut points = Vec::new();
    for k in 0..3 {
        let (a, b) = (axes[(k + 1) % 3], axes[(k + 2) % 3]);
        for _ in 0..150 {
            let (s, t): (f64, f64) = (rng.gen_range(0.0..0.1), rng.gen_range(0.0..0.1));
            if s + t < 0.1 {
                points.push(apex + a * s + b * t + axes[k] * noise.sample(&mut rng));
            }
        }
    }
    let settings = ReflectorSettings {
        face_tolerance_m: 0.008,
        ..ReflectorSettings::default()
    };
    let f = fit_trihedral(&points, &settings).unwrap();
    assert_eq!(f.method, ApexMethod::Faces);
    assert!((f.apex - apex).norm() < 0.002, "{:?}", f.apex - apex);
    // One plane alone is no trihedral.
    let flat: Vec<Point3<f64>> = points
        .iter()
        .filter(|p| axes[0].dot(&(*p - apex)).abs() < 0.005)
        .copied()
        .collect();
    assert!(fit_trihedral(&flat, &settings).is_err());
}

#[test]
fn bad_input_is_refused_or_yields_nothing() {
    let p = vec![Point3::new(1.0, 0.0, 0.0); 3];
    assert!(lidar_reflectors(&p, &[200.0; 2], &ReflectorSettings::default()).is_err());
    assert!(
        lidar_reflectors(&[], &[], &ReflectorSettings::default())
            .unwrap()
            .is_empty()
    );
    let nan = vec![Point3::new(f64::NAN, 0.0, 0.0); 20];
    assert!(
        lidar_reflectors(&nan, &[200.0; 20], &ReflectorSettings::default())
            .unwrap()
            .is_empty()
    );
}
