//! Tests of `fusemap_radar_odometry::icp` (src/icp.rs).

use fusemap_radar_odometry::icp::*;
use nalgebra::{Isometry2, Point2, Vector2};

/// An L of wall points: two walls, so the motion is fixed in every direction.
fn corner() -> Vec<Point2<f64>> {
    let mut p: Vec<Point2<f64>> = (0..40).map(|i| Point2::new(i as f64 * 0.1, 1.5)).collect();
    p.extend((0..20).map(|i| Point2::new(4.0, 1.5 - i as f64 * 0.1)));
    p
}

#[test]
fn a_known_motion_is_recovered() {
    let target = corner();
    // What is left after the Doppler prior: centimetres and a degree.
    let truth = Isometry2::new(Vector2::new(0.06, -0.04), 0.02);
    // Source points are the targets seen from the moved pose.
    let source: Vec<Point2<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
    let t = icp(
        &source,
        &target,
        Isometry2::identity(),
        &IcpSettings::default(),
    )
    .unwrap();
    assert!(
        (t.translation.vector - truth.translation.vector).norm() < 1e-6,
        "{t:?}"
    );
    assert!((t.rotation.angle() - 0.02).abs() < 1e-6);
}

/// A corridor's two walls fix the sideways motion and the heading; the prior, wrong by 5 cm
/// along the corridor and trusted to 1 cm there, sets the motion along it.
#[test]
fn point_to_line_takes_the_walls_and_the_prior() {
    let target: Vec<Point2<f64>> = (0..80)
        .flat_map(|i| {
            let x = i as f64 * 0.1;
            [Point2::new(x, 1.2), Point2::new(x + 0.05, -1.3)]
        })
        .collect();
    let truth = Isometry2::new(Vector2::new(0.24, 0.03), 0.015);
    let source: Vec<Point2<f64>> = target
        .iter()
        .filter(|p| p.x > 1.0 && p.x < 6.0)
        .map(|p| truth.inverse() * p)
        .collect();
    let prior = Prior {
        pose: Isometry2::new(Vector2::new(0.29, 0.0), 0.0),
        sigma: [0.01, 1.0, 1.0],
    };
    let t = icp_with_prior(
        &source,
        &target,
        prior,
        PairMetric::PointToLine,
        &IcpSettings::default(),
    )
    .unwrap();
    // Sideways and heading within 3 mm and 1 mrad: the prior's 5 cm error along walls
    // turned by 15 mrad puts the walls' ends about a millimetre off.
    assert!((t.translation.y - 0.03).abs() < 3e-3, "{t:?}");
    assert!((t.rotation.angle() - 0.015).abs() < 1e-3);
    // Along the walls the prior wins: its 0.29 m.
    assert!((t.translation.x - 0.29).abs() < 0.01);
}

#[test]
fn scans_that_do_not_overlap_are_an_error() {
    let target = corner();
    let far: Vec<Point2<f64>> = target.iter().map(|p| p + Vector2::new(50.0, 0.0)).collect();
    assert!(
        icp(
            &far,
            &target,
            Isometry2::identity(),
            &IcpSettings::default()
        )
        .is_err()
    );
    assert!(
        icp(
            &far[..3],
            &target,
            Isometry2::identity(),
            &IcpSettings::default()
        )
        .is_err()
    );
}
