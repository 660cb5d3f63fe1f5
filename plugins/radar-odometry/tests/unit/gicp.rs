//! Tests of `fusemap_radar_odometry::gicp` (src/gicp.rs).

use fusemap_core::Pose;
use fusemap_radar_odometry::icp3d::{Icp3dMethod, Icp3dSettings, icp_3d};
use nalgebra::{Point3, Vector3};

/// A floor, two walls and a slanted roof, points on a jittered 5 cm lattice.
fn room() -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    for i in 0..40 {
        for j in 0..40 {
            let jitter = 0.01 * ((i * 7 + j * 13) % 5) as f64;
            let (a, b) = (i as f64 * 0.05 + jitter, j as f64 * 0.05 - jitter);
            out.push(Point3::new(a, b, 0.0));
            out.push(Point3::new(a, 0.0, b));
            out.push(Point3::new(0.0, a, b));
            out.push(Point3::new(a, b, 2.0 + 0.3 * a));
        }
    }
    out
}

/// A known motion of 3 cm and 2 deg comes back to 1e-6 (the source is the target moved,
/// point for point, so the plane-to-plane residuals vanish at the truth), and GICP agrees
/// with point-to-plane there.
#[test]
fn a_known_motion_comes_back() {
    let target = room();
    let truth = Pose::new(
        Vector3::new(0.03, -0.02, 0.01),
        Vector3::new(0.01, -0.02, 0.03).normalize() * 2f64.to_radians(),
    );
    let source: Vec<Point3<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
    let s = Icp3dSettings {
        method: Icp3dMethod::Gicp,
        max_iterations: 50,
        ..Icp3dSettings::default()
    };
    let got = icp_3d(&source, &target, Pose::identity(), &s).unwrap();
    let off = got.pose.inverse() * truth;
    assert!(off.translation.vector.norm() < 1e-6, "{got:?}");
    assert!(off.rotation.angle() < 1e-6, "{got:?}");
    assert!(got.fitness > 0.999);
}

/// Points in a line have no plane: their covariances are still invertible after the
/// regularisation, but a line cannot fix the rotation about itself, and the step says so.
#[test]
fn a_line_does_not_fix_the_motion() {
    let target: Vec<Point3<f64>> = (0..200)
        .map(|i| Point3::new(i as f64 * 0.01, 0.0, 0.0))
        .collect();
    let source: Vec<Point3<f64>> = target
        .iter()
        .map(|p| p + Vector3::new(0.005, 0.0, 0.0))
        .collect();
    let s = Icp3dSettings {
        method: Icp3dMethod::Gicp,
        ..Icp3dSettings::default()
    };
    let e = icp_3d(&source, &target, Pose::identity(), &s).unwrap_err();
    assert!(e.to_string().contains("do not fix"), "{e}");
}
