//! Tests of `fusemap_radar_odometry::icp3d` (src/icp3d.rs).

use fusemap_core::Pose;
use fusemap_radar_odometry::icp3d::*;
use nalgebra::{Point3, Vector3};

/// Three walls and a floor of a room corner, 4 cm apart.
fn corner() -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    for i in 0..50 {
        for j in 0..50 {
            let (a, b) = (i as f64 * 0.04, j as f64 * 0.04);
            out.push(Point3::new(a, b, 0.0));
            out.push(Point3::new(a, 0.0, b));
            out.push(Point3::new(0.0, a, b));
            out.push(Point3::new(a, 2.0, b * 0.5));
        }
    }
    out
}

/// The corner moved by a known motion and seen through every third point, a fifth of them
/// 6-14 cm off the surfaces (so the pairs change as ICP converges): `(source, target)`.
fn corner_with_strays() -> (Vec<Point3<f64>>, Vec<Point3<f64>>) {
    let target = corner();
    let truth = Pose::new(
        Vector3::new(0.04, -0.03, 0.02),
        Vector3::new(0.02, 0.0, -0.03),
    );
    let source = target
        .iter()
        .step_by(3)
        .enumerate()
        .map(|(i, p)| {
            let off = if i % 5 == 0 {
                0.06 + 0.01 * (i % 9) as f64
            } else {
                0.0
            };
            truth.inverse() * (p + Vector3::new(off, off, off))
        })
        .collect();
    (source, target)
}

#[test]
fn a_known_motion_comes_back_and_bad_input_is_refused() {
    let target = corner();
    let truth = Pose::new(
        Vector3::new(0.03, -0.02, 0.015),
        Vector3::new(0.01, -0.02, 0.03),
    );
    let source: Vec<Point3<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
    let r = icp_3d(
        &source,
        &target,
        Pose::identity(),
        &Icp3dSettings::default(),
    )
    .unwrap();
    assert!(
        (r.pose.translation.vector - truth.translation.vector).norm() < 1e-6,
        "{r:?}"
    );
    assert!(r.pose.rotation.angle_to(&truth.rotation) < 1e-6);
    assert!(r.fitness > 0.99 && r.rmse_m < 1e-6);
    let plane = Icp3dSettings {
        method: Icp3dMethod::PointToPlane,
        ..Icp3dSettings::default()
    };
    let r = icp_3d(&source, &target, Pose::identity(), &plane).unwrap();
    assert!(
        (r.pose.translation.vector - truth.translation.vector).norm() < 1e-6,
        "{r:?}"
    );
    assert!(r.pose.rotation.angle_to(&truth.rotation) < 1e-6);
    assert!(
        icp_3d(
            &source[..3],
            &target,
            Pose::identity(),
            &Icp3dSettings::default()
        )
        .is_err()
    );
    let far: Vec<Point3<f64>> = source
        .iter()
        .map(|p| p + Vector3::new(5.0, 0.0, 0.0))
        .collect();
    let e = icp_3d(&far, &target, Pose::identity(), &Icp3dSettings::default()).unwrap_err();
    assert!(e.to_string().contains("pair within"), "{e}");
    let mut nan = source.clone();
    nan[7].x = f64::NAN;
    assert!(icp_3d(&nan, &target, Pose::identity(), &Icp3dSettings::default()).is_err());
}

/// The accelerated iterations settle where the plain ones do: on a corner seen with a
/// fifth of its points 6-14 cm off the surfaces (so the pairs change as it converges),
/// both run until they settle, poses within 1e-6 m and 1e-6 rad (9 accelerated and 8
/// plain iterations: the corner's three walls leave the plain iteration nothing to crawl
/// along; on the benchmark's room scans the accelerated one settles in 20 against 92,
/// docs/benchmarks.md).
#[test]
fn accelerated_iterations_settle_where_plain_ones_do() {
    let (source, target) = corner_with_strays();
    let run = |accelerate: bool| {
        let s = Icp3dSettings {
            max_iterations: 500,
            relative_fitness: 1e-9,
            relative_rmse: 1e-9,
            accelerate,
            ..Icp3dSettings::default()
        };
        icp_3d(&source, &target, Pose::identity(), &s).unwrap()
    };
    let (fast, plain) = (run(true), run(false));
    let moved = fast.pose.inverse() * plain.pose;
    assert!(moved.translation.vector.norm() < 1e-6, "{fast:?} {plain:?}");
    assert!(moved.rotation.angle() < 1e-6);
    assert!(fast.iterations < 500 && plain.iterations < 500);
}

/// The remembered candidates and the skipped queries (for points with nothing within the
/// correspondence distance) give the pairs of a full search at every iteration: the
/// result equals that of the same ICP with each nearest target point found by brute
/// force, on a corner seen with a 20 % share of points 6-14 cm off each axis.
#[test]
fn remembered_candidates_pair_as_a_full_search_does() {
    let (source, target) = corner_with_strays();
    let s = Icp3dSettings::default();
    let got = icp_3d(&source, &target, Pose::identity(), &s).unwrap();
    let max_sq = s.max_correspondence_m.powi(2);
    let brute = |t: &Pose| -> Vec<Pair> {
        source
            .iter()
            .enumerate()
            .filter_map(|(index, p)| {
                let q = t * p;
                let (i, squared) = target
                    .iter()
                    .map(|x| (q - x).norm_squared())
                    .enumerate()
                    .min_by(|a, b| a.1.total_cmp(&b.1))?;
                (squared <= max_sq).then_some(Pair {
                    index,
                    source: *p,
                    target: i,
                    squared,
                })
            })
            .collect()
    };
    let want = iterate(
        brute,
        source.len(),
        &target,
        &Surface::Points,
        Pose::identity(),
        &s,
    )
    .unwrap();
    assert!(want.fitness < 0.95, "some points stay unpaired: {want:?}");
    assert_eq!(
        (got.iterations, got.fitness),
        (want.iterations, want.fitness)
    );
    assert!((got.rmse_m - want.rmse_m).abs() < 1e-12);
    let moved = got.pose.translation.vector - want.pose.translation.vector;
    assert!(moved.norm() < 1e-9);
    assert!(got.pose.rotation.angle_to(&want.pose.rotation) < 1e-9);
}
