//! Tests of `fusemap_radar_odometry::ego_velocity` (src/ego_velocity.rs).

use fusemap_radar_odometry::ego_velocity::*;
use fusemap_radar_odometry::frames::Detection;
use nalgebra::Point3;
use nalgebra::Vector3;
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};

/// 40 static points around the radar moving at `v`, 10 of a person walking at 1.5 m/s
/// across, range-rate noise 0.02 m/s.
fn frame(v: Vector3<f64>) -> Vec<Detection> {
    let mut rng = StdRng::seed_from_u64(4);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let person = Vector3::new(0.0, 1.5, 0.0);
    (0..50)
        .map(|i| {
            let t = i as f64 * 0.37;
            let p = Point3::new(
                2.0 + 3.0 * t.cos().abs(),
                4.0 * t.sin(),
                0.3 * (2.0 * t).cos(),
            );
            let u = p.coords.normalize();
            let own = if i < 40 { Vector3::zeros() } else { person };
            Detection::new(p, (own - v).dot(&u) + noise.sample(&mut rng), 20.0)
        })
        .collect()
}

#[test]
fn the_static_points_give_the_velocity_and_the_person_is_moving() {
    let v = Vector3::new(1.2, 0.1, 0.0);
    let d = frame(v);
    let e = ego_velocity(&d, &EgoSettings::default(), 7).unwrap();
    // 40 points with 0.02 m/s noise: a few mm/s; 0.02 allows for the geometry.
    assert!((e.velocity - v).norm() < 0.02, "{:?}", e.velocity);
    assert!(e.is_static[..40].iter().filter(|s| **s).count() >= 38);
    assert!(e.is_static[40..].iter().filter(|s| **s).count() <= 2);
    assert!(e.rms_mps < 0.04);
}

#[test]
fn empty_and_all_moving_frames_are_errors() {
    let e = ego_velocity(&[], &EgoSettings::default(), 3).unwrap_err();
    assert!(e.to_string().contains("frame 3"), "{e}");
    // Every point moving its own way: no consensus.
    let mut rng = StdRng::seed_from_u64(9);
    let d: Vec<Detection> = frame(Vector3::new(1.0, 0.0, 0.0))
        .into_iter()
        .map(|mut x| {
            x.radial_velocity = Normal::new(0.0, 3.0).unwrap().sample(&mut rng);
            x
        })
        .collect();
    let e = ego_velocity(&d, &EgoSettings::default(), 4).unwrap_err();
    assert!(e.to_string().contains("agree"), "{e}");
}

/// A detection at range 0 has no line of sight: it is never static and nothing panics;
/// a frame of only such detections is an error naming the frame.
#[test]
fn a_detection_at_range_zero_is_left_out() {
    let v = Vector3::new(1.2, 0.1, 0.0);
    let mut d = frame(v);
    d.push(Detection::new(Point3::origin(), 0.0, 1.0));
    let e = ego_velocity(&d, &EgoSettings::default(), 7).unwrap();
    assert!(!e.is_static[50]);
    assert!((e.velocity - v).norm() < 0.02);
    let zeros = vec![Detection::new(Point3::origin(), 0.5, 1.0); 10];
    let err = ego_velocity(&zeros, &EgoSettings::default(), 8).unwrap_err();
    assert!(err.to_string().contains("frame 8"), "{err}");
}
