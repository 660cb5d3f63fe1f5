//! Tests of `fusemap_core::trajectory` (src/trajectory.rs).

use fusemap_core::Pose;
use fusemap_core::trajectory::*;
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

fn yaw(t: [f64; 3], angle: f64) -> Pose {
    Pose::from_parts(
        Vector3::from(t).into(),
        UnitQuaternion::from_euler_angles(0.0, 0.0, angle),
    )
}

#[test]
fn midpoint_of_a_quarter_turn_is_an_eighth_turn() {
    let mut t = Trajectory::new();
    t.push(0, yaw([0.0; 3], 0.0)).unwrap();
    t.push(1_000, yaw([2.0, 0.0, 0.0], FRAC_PI_2)).unwrap();
    let mid = t.interpolate(500).unwrap();
    assert!((mid.translation.x - 1.0).abs() < 1e-12);
    assert!((mid.rotation.angle() - FRAC_PI_2 / 2.0).abs() < 1e-12);
    assert_eq!(
        t.interpolate(1_000).unwrap(),
        yaw([2.0, 0.0, 0.0], FRAC_PI_2)
    );
}

#[test]
fn out_of_order_and_out_of_range_are_errors() {
    let mut t = Trajectory::new();
    t.push(10, Pose::identity()).unwrap();
    assert!(t.push(10, Pose::identity()).is_err());
    assert!(t.interpolate(11).is_err());
    assert!(Trajectory::new().interpolate(0).is_err());
}

#[test]
fn serde_round_trip() {
    let mut t = Trajectory::new();
    t.push(1, yaw([1.0, 2.0, 3.0], 0.3)).unwrap();
    t.push(2, yaw([1.5, 2.0, 3.0], 0.4)).unwrap();
    let text = serde_json::to_string(&t).unwrap();
    let back: Trajectory = serde_json::from_str(&text).unwrap();
    assert_eq!(back.len(), 2);
    assert!(
        back.samples()[1]
            .pose
            .rotation
            .angle_to(&t.samples()[1].pose.rotation)
            < 1e-12
    );
}
