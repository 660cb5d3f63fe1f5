//! Tests of `fusemap_radar_odometry::anderson` (src/anderson.rs).

use fusemap_core::Pose;
use fusemap_radar_odometry::anderson::*;
use nalgebra::Vector3;
use nalgebra::{Translation3, UnitQuaternion, Vector6};

/// A linear contraction towards a fixed pose, slow along one axis (factor 0.95): plain
/// iteration needs 360 steps to get within 1e-9, the accelerated one 16 (five remembered
/// differences in six dimensions: not the exact solve six would give, but close).
#[test]
fn a_slow_linear_contraction_is_solved_in_a_few_steps() {
    let fixed = Vector6::new(0.1, -0.05, 0.2, 0.3, -0.2, 0.1);
    let rates = Vector6::new(0.95, 0.5, 0.3, 0.9, 0.6, 0.2);
    let map = |x: &Pose| {
        let v = to_vector(x);
        to_pose(&(fixed + (v - fixed).component_mul(&rates)))
    };
    let start = to_pose(&Vector6::zeros());
    let error = |p: &Pose| (to_vector(p) - fixed).norm();
    let (mut plain, mut plain_steps) = (start, 0);
    while error(&plain) > 1e-9 {
        plain = map(&plain);
        plain_steps += 1;
    }
    let (mut aa, mut x, mut steps) = (Anderson::default(), start, 0);
    while error(&x) > 1e-9 && steps < 50 {
        let g = map(&x);
        x = aa.step(&x, &g);
        steps += 1;
    }
    assert!(error(&x) <= 1e-9, "{}", error(&x));
    assert!(
        plain_steps > 300 && steps <= 20,
        "{plain_steps} plain, {steps} accelerated"
    );
}

#[test]
fn poses_round_trip_through_vectors() {
    let p = Pose::from_parts(
        Translation3::new(0.3, -1.0, 2.0),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.2, -0.1, 0.7)),
    );
    let back = to_pose(&to_vector(&p));
    assert!((back.translation.vector - p.translation.vector).norm() < 1e-12);
    assert!(back.rotation.angle_to(&p.rotation) < 1e-12);
    let mut aa = Anderson::default();
    assert_eq!(aa.step(&p, &back), back, "the first step is the plain one");
    aa.reset();
    assert!(aa.history.is_empty());
}
