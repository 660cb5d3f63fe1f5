//! Tests of `fusemap_radar_odometry::twist` (src/twist.rs).

use fusemap_radar_odometry::twist::*;
use nalgebra::Vector2;

/// A quarter circle of radius 2 m at 1 m/s ends at (2, 2), turned 90 deg; going back
/// undoes it; no turn is a straight line.
#[test]
fn an_arc_ends_where_the_circle_does() {
    let w = 0.5;
    let dt = std::f64::consts::FRAC_PI_2 / w;
    let m = se2_exp(Vector2::new(1.0, 0.0), w, dt);
    assert!((m.translation.vector - Vector2::new(2.0, 2.0)).norm() < 1e-12);
    assert!((m.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let back = m * se2_exp(Vector2::new(1.0, 0.0), w, -dt);
    assert!(back.translation.vector.norm() < 1e-12 && back.rotation.angle().abs() < 1e-12);
    let line = se2_exp(Vector2::new(1.0, 0.5), 0.0, 2.0);
    assert!((line.translation.vector - Vector2::new(2.0, 1.0)).norm() < 1e-12);
}
