//! Tests of `fusemap_radar_odometry::ndt` (src/ndt.rs).

use fusemap_radar_odometry::ndt::*;
use nalgebra::{Isometry2, Point2, Vector2};

#[test]
fn a_known_motion_in_front_of_walls_comes_back() {
    // An L of walls and a pillar row, points every 5 cm with a little scatter.
    let mut target = Vec::new();
    for i in 0..200 {
        let s = i as f64 * 0.05;
        let wiggle = 0.01 * (i as f64 * 1.7).sin();
        target.push(Point2::new(s, 3.0 + wiggle));
        target.push(Point2::new(8.0 + wiggle, -2.0 + s * 0.5));
        if i % 40 == 0 {
            for k in 0..8 {
                target.push(Point2::new(s + 0.02 * k as f64, 0.5 + 0.03 * k as f64));
            }
        }
    }
    let truth = Isometry2::new(Vector2::new(0.2, -0.1), 0.04);
    let source: Vec<Point2<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
    let t = ndt(
        &source,
        &target,
        Isometry2::identity(),
        &NdtSettings::default(),
    )
    .unwrap();
    assert!(
        (t.translation.vector - truth.translation.vector).norm() < 0.01,
        "{t}"
    );
    assert!((t.rotation.angle() - 0.04).abs() < 0.002, "{t}");
    let empty = ndt(
        &source,
        &target[..2],
        Isometry2::identity(),
        &NdtSettings::default(),
    );
    assert!(empty.unwrap_err().to_string().contains("three points"));
}

/// Points along one straight wall `y = 3` every 5 cm, 1 cm of scatter across it.
fn wall() -> Vec<Point2<f64>> {
    (0..400)
        .map(|i| Point2::new(-10.0 + i as f64 * 0.05, 3.0 + 0.01 * (i as f64 * 1.7).sin()))
        .collect()
}

/// A start half a cell and 3 deg off still comes back (the 2 x 2 block of cells around
/// each point reaches the distributions it left), to the same 1 cm and 2 mrad.
#[test]
fn a_start_half_a_cell_off_comes_back() {
    let mut target = wall();
    target.extend((0..200).map(|i| Point2::new(4.0, 3.0 - i as f64 * 0.05)));
    let truth = Isometry2::new(Vector2::new(0.3, -0.2), 0.03);
    let source: Vec<Point2<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
    let start = Isometry2::new(Vector2::new(-0.1, 0.2), -0.02);
    let t = ndt(&source, &target, start, &NdtSettings::default()).unwrap();
    assert!(
        (t.translation.vector - truth.translation.vector).norm() < 0.01,
        "{t}"
    );
    assert!((t.rotation.angle() - 0.03).abs() < 0.002, "{t}");
}

/// A single wall fixes the motion across it and the heading, not along it: NDT places the
/// scan across the wall (from 4 cm off: the wall's distributions are about 3 cm thick,
/// a hundredth of their variance along it) and, its steps never lowering the score, does not wander along
/// it further than a cell from the start (plain Gauss-Newton on a nearly singular
/// system could).
#[test]
fn along_a_single_wall_the_motion_stays_near_the_start() {
    let target = wall();
    let source: Vec<Point2<f64>> = target
        .iter()
        .filter(|p| p.x.abs() < 6.0)
        .map(|p| Point2::new(p.x, p.y - 0.04))
        .collect();
    let start = Isometry2::new(Vector2::new(0.4, 0.0), 0.0);
    let t = ndt(&source, &target, start, &NdtSettings::default()).unwrap();
    assert!((t.translation.y - 0.04).abs() < 0.01, "{t}");
    assert!(t.rotation.angle().abs() < 0.002, "{t}");
    assert!((t.translation.x - 0.4).abs() < 1.0, "{t}");
}
