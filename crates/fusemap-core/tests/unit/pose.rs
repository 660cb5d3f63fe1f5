//! Tests of `fusemap_core::pose` (src/pose.rs).

use fusemap_core::pose::*;
use nalgebra::Vector3;

#[test]
fn record_round_trip_keeps_the_pose() {
    let pose = Pose::new(Vector3::new(1.0, -2.0, 0.5), Vector3::new(0.1, 0.2, -0.3));
    let back = PoseRecord::from(&pose).to_pose().unwrap();
    assert!((back.translation.vector - pose.translation.vector).norm() < 1e-12);
    assert!(back.rotation.angle_to(&pose.rotation) < 1e-12);
}

#[test]
fn zero_quaternion_is_refused() {
    let rec = PoseRecord {
        translation: [0.0; 3],
        rotation_xyzw: [0.0; 4],
    };
    assert!(rec.to_pose().is_none());
}
