//! Tests of `fusemap_radar_odometry::umeyama` (src/umeyama.rs).

use fusemap_radar_odometry::umeyama::*;
use nalgebra::{UnitQuaternion, Vector3};

/// A half-turn about z (the alignment that once never ended), a reflection-prone planar
/// set and non-finite or degenerate input.
#[test]
fn half_turns_align_and_degenerate_sets_are_refused() {
    let x: Vec<Vector3<f64>> = (0..20)
        .map(|i| {
            let t = i as f64 * 0.3;
            Vector3::new(t.cos() * 3.0 + t, t.sin() * 2.0, 0.0)
        })
        .collect();
    let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    let y: Vec<Vector3<f64>> = x
        .iter()
        .map(|v| turn * v + Vector3::new(5.0, 1.0, 0.0))
        .collect();
    let (pose, c) = umeyama(&x, &y, false, "test").unwrap();
    assert_eq!(c, 1.0);
    assert!(pose.rotation.angle_to(&turn) < 1e-9, "{}", pose.rotation);
    for (a, b) in x.iter().zip(&y) {
        assert!((pose * nalgebra::Point3::from(*a) - nalgebra::Point3::from(*b)).norm() < 1e-9);
    }
    let mut bad = x.clone();
    bad[3].x = f64::NAN;
    assert!(
        umeyama(&bad, &y, false, "test")
            .unwrap_err()
            .to_string()
            .contains("finite")
    );
    let same = vec![Vector3::new(1.0, 2.0, 3.0); 5];
    assert!(
        umeyama(&same, &y[..5], true, "test")
            .unwrap_err()
            .to_string()
            .contains("spread")
    );
    assert!(umeyama(&x, &y[..3], false, "test").is_err());
}
