//! Tests of `fusemap_radar_odometry::icp3d_prior` (src/icp3d_prior.rs).

use fusemap_core::Pose;
use fusemap_radar_odometry::icp::IcpSettings;
use fusemap_radar_odometry::icp3d_prior::*;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

/// Points on two walls, a floor and an end wall of a corridor, 10 cm apart (motions
/// under half of that, so each moved point's nearest is itself).
fn corner() -> Vec<Point3<f64>> {
    let mut p = Vec::new();
    for i in 0..40 {
        for k in 0..10 {
            let (a, b) = (i as f64 * 0.1, k as f64 * 0.1);
            p.push(Point3::new(a, 1.2, b));
            p.push(Point3::new(a, -1.2, b));
            p.push(Point3::new(a, b - 0.5, -0.9));
        }
    }
    p.extend((0..10).flat_map(|j| {
        (0..10).map(move |k| Point3::new(4.0, j as f64 * 0.2 - 1.0, k as f64 * 0.1))
    }));
    p
}

#[test]
fn a_known_motion_comes_back_and_the_prior_holds_what_the_scene_cannot() {
    let target = corner();
    let truth = Pose::new(
        Vector3::new(0.02, -0.01, 0.01),
        Vector3::new(0.005, -0.003, 0.008),
    );
    let source: Vec<Point3<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
    let loose = Prior3 {
        pose: Pose::identity(),
        sigma: [1e3; 6],
    };
    let s = IcpSettings::default();
    let t = icp_3d_with_prior(&source, &target, loose, &s).unwrap();
    assert!(
        (t.translation.vector - truth.translation.vector).norm() < 1e-6,
        "{t}"
    );
    assert!(t.rotation.angle_to(&truth.rotation) < 1e-6);
    // Without the end wall, motion along the corridor is the prior's: a prior 3 cm off
    // along x, trusted to 1 mm there, keeps it; the rest comes from the walls and floor.
    let walls: Vec<Point3<f64>> = target.iter().filter(|p| p.x < 3.9).copied().collect();
    let source: Vec<Point3<f64>> = walls
        .iter()
        .filter(|p| p.x > 0.5 && p.x < 3.0)
        .map(|p| truth.inverse() * p)
        .collect();
    let off = Prior3 {
        pose: Pose::from_parts(
            Translation3::new(0.05, 0.0, 0.0),
            UnitQuaternion::identity(),
        ),
        sigma: [1e-3, 1e3, 1e3, 1e3, 1e3, 1e3],
    };
    let t = icp_3d_with_prior(&source, &walls, off, &s).unwrap();
    assert!((t.translation.x - 0.05).abs() < 2e-3, "{t}");
    assert!(
        (t.translation.y + 0.01).abs() < 5e-3 && (t.translation.z - 0.01).abs() < 5e-3,
        "{t}"
    );
    assert!(t.rotation.angle_to(&truth.rotation) < 2e-3);
    // Too few points and NaN are refused.
    assert!(icp_3d_with_prior(&source[..3], &walls, off, &s).is_err());
    let mut bad = source.clone();
    bad[0].x = f64::NAN;
    assert!(icp_3d_with_prior(&bad, &walls, off, &s).is_err());
}
